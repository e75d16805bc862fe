//! Scenes: the light polygon and the holes, validated and oriented.
//!
//! (Skeleton: implemented by the scene work package.)

use crate::error::Error;

/// One directed generator edge.
#[derive(Debug, Clone, PartialEq)]
pub struct Edge {
    /// Global id: polygons in input order, edge `index` of a polygon joins its
    /// input vertices `index` and `index + 1` (mod its count).
    pub id: usize,
    /// The polygon (0 is the light).
    pub polygon: usize,
    /// Index of the edge within its polygon.
    pub index: usize,
    /// Start of the directed edge, after orientation.
    pub from: [f64; 3],
    /// End of the directed edge, after orientation.
    pub to: [f64; 3],
}

/// A validated, oriented sequence of convex polygons: the light first, then the
/// holes in traversal order.
#[derive(Debug, Clone)]
pub struct Scene {
    polygons: Vec<Vec<[f64; 3]>>,
    reversed: Vec<bool>,
    edges: Vec<Edge>,
    offsets: Vec<usize>,
}

impl Scene {
    /// Validates and orients polygons given as vertex lists.
    pub fn from_polygons(polygons: Vec<Vec<[f64; 3]>>) -> Result<Scene, Error> {
        let _ = polygons;
        todo!()
    }

    /// Parses `{"polygons": [[[x,y,z], ...], ...]}` and validates it.
    pub fn from_json(text: &str) -> Result<Scene, Error> {
        let _ = text;
        todo!()
    }

    /// The polygons' vertices in input order.
    pub fn polygons(&self) -> &[Vec<[f64; 3]>] {
        &self.polygons
    }

    /// Whether polygon `p`'s input winding was reversed to orient it.
    pub fn is_reversed(&self, p: usize) -> bool {
        self.reversed[p]
    }

    /// All directed edges, by global id.
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// Global ids of polygon `p`'s edges.
    pub fn polygon_edges(&self, p: usize) -> std::ops::Range<usize> {
        self.offsets[p]..self.offsets[p + 1]
    }
}
