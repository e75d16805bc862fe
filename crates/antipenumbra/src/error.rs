//! Errors reported by the library.
//!
//! Every rejection of input names the polygon (0-based, in input order) and, where
//! one vertex is at fault, the vertex (0-based, in input order).

use std::fmt;

/// An error from the library: a kind plus a readable message.
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    /// What went wrong, machine-readable.
    pub kind: ErrorKind,
}

/// What went wrong.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The scene has fewer than two polygons (a light and at least one hole).
    TooFewPolygons {
        /// How many polygons the scene has.
        count: usize,
    },
    /// A polygon has fewer than three vertices.
    TooFewVertices {
        /// The polygon.
        polygon: usize,
        /// How many vertices it has.
        count: usize,
    },
    /// A coordinate is NaN or infinite.
    NonFinite {
        /// The polygon.
        polygon: usize,
        /// The vertex.
        vertex: usize,
    },
    /// A coordinate is outside the supported magnitude range: nonzero values
    /// must lie in `[2^-200, 2^200]` so that exact predicates never overflow or
    /// underflow.
    OutOfRange {
        /// The polygon.
        polygon: usize,
        /// The vertex.
        vertex: usize,
    },
    /// A vertex repeats the one before it (cyclically).
    RepeatedVertex {
        /// The polygon.
        polygon: usize,
        /// The vertex equal to its predecessor.
        vertex: usize,
    },
    /// All vertices of a polygon lie on one line: it has no area.
    Collinear {
        /// The polygon.
        polygon: usize,
    },
    /// A vertex is not exactly in the plane of the polygon's other vertices.
    NonPlanar {
        /// The polygon.
        polygon: usize,
        /// The first vertex off the plane.
        vertex: usize,
    },
    /// The polygon is not convex (or not simple) at a vertex.
    NonConvex {
        /// The polygon.
        polygon: usize,
        /// The vertex where it turns the wrong way.
        vertex: usize,
    },
    /// The sequence is not separated: a polygon touches or crosses the plane of
    /// another polygon that must separate them.
    NotSeparated {
        /// The polygon whose plane must separate.
        plane_of: usize,
        /// The polygon that is on the wrong side of (or touches) that plane.
        polygon: usize,
        /// A vertex of `polygon` on the wrong side or in the plane.
        vertex: usize,
    },
    /// The input could not be parsed.
    Parse {
        /// The parser's message, with line and column.
        message: String,
    },
}

impl Error {
    /// Wraps a kind.
    pub fn new(kind: ErrorKind) -> Self {
        Error { kind }
    }
}

impl From<ErrorKind> for Error {
    fn from(kind: ErrorKind) -> Self {
        Error { kind }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use ErrorKind::*;
        match &self.kind {
            TooFewPolygons { count } => write!(
                f,
                "the scene has {count} polygon(s): it needs a light and at least one hole"
            ),
            TooFewVertices { polygon, count } => write!(
                f,
                "polygon {polygon} has {count} vertex/vertices: a polygon needs at least 3"
            ),
            NonFinite { polygon, vertex } => write!(
                f,
                "polygon {polygon}, vertex {vertex}: a coordinate is NaN or infinite"
            ),
            OutOfRange { polygon, vertex } => write!(
                f,
                "polygon {polygon}, vertex {vertex}: a coordinate's magnitude is outside [2^-200, 2^200]"
            ),
            RepeatedVertex { polygon, vertex } => write!(
                f,
                "polygon {polygon}, vertex {vertex}: repeats the previous vertex"
            ),
            Collinear { polygon } => write!(
                f,
                "polygon {polygon}: all vertices lie on one line (the polygon has no area)"
            ),
            NonPlanar { polygon, vertex } => write!(
                f,
                "polygon {polygon}, vertex {vertex}: not in the plane of the polygon's first three non-collinear vertices (planarity is checked exactly)"
            ),
            NonConvex { polygon, vertex } => write!(
                f,
                "polygon {polygon}, vertex {vertex}: the polygon is not convex there"
            ),
            NotSeparated { plane_of, polygon, vertex } => write!(
                f,
                "polygon {polygon}, vertex {vertex}: not strictly on the required side of the plane of polygon {plane_of} (the sequence must be separated by the polygons' planes)"
            ),
            Parse { message } => write!(f, "malformed scene: {message}"),
        }
    }
}

impl std::error::Error for Error {}
