//! The polytope `∩ h_k⁺` of stabbing lines in oriented projective 5-space.
//!
//! (Skeleton: implemented by the core work package.)

use crate::scene::Scene;

/// One vertex (extreme ray) of the polytope.
#[derive(Debug, Clone)]
pub struct Vertex {
    /// Global ids of the constraints (edges) tight at this vertex, ascending.
    pub tight: Vec<usize>,
    /// Approximate coordinates in R⁶ (unit norm).
    pub approx: [f64; 6],
}

/// One face of the face lattice.
#[derive(Debug, Clone)]
pub struct Face {
    /// Its vertices (indices into [`Polytope::vertices`]), ascending.
    pub vertices: Vec<usize>,
    /// The constraints tight on the whole face, ascending.
    pub tight: Vec<usize>,
    /// Its facets: indices into the level one dimension lower.
    pub subfaces: Vec<usize>,
}

/// The face lattice: `faces[j]` are the faces of projective dimension `j`.
#[derive(Debug, Clone, Default)]
pub struct FaceLattice {
    /// Faces by dimension, from vertices (`faces[0]`) to the polytope itself.
    pub faces: Vec<Vec<Face>>,
}

impl FaceLattice {
    /// Number of faces of each dimension, from vertices up to facets (the
    /// polytope itself is not counted).
    pub fn f_vector(&self) -> Vec<usize> {
        let n = self.faces.len();
        self.faces[..n.saturating_sub(1)].iter().map(|l| l.len()).collect()
    }
}

/// The polyhedral cone of Plücker points on or above every edge hyperplane.
#[derive(Debug, Clone)]
pub struct Polytope {
    vertices: Vec<Vertex>,
    edges: Vec<(usize, usize)>,
}

impl Polytope {
    /// Builds the polytope of a scene.
    pub fn new(scene: &Scene) -> Polytope {
        let _ = scene;
        todo!()
    }

    /// Its vertices.
    pub fn vertices(&self) -> &[Vertex] {
        &self.vertices
    }

    /// Its edges (1-faces) as pairs of vertex indices.
    pub fn edges(&self) -> &[(usize, usize)] {
        &self.edges
    }

    /// Its face lattice.
    pub fn face_lattice(&self) -> FaceLattice {
        todo!()
    }
}
