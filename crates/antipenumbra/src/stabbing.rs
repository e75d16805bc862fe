//! Extremal stabbing lines (paper, section 3) and the stabbing query.
//!
//! (Skeleton: implemented by the core work package.)

use crate::plucker::Plucker;
use crate::polytope::{FaceLattice, Polytope};
use crate::scene::Scene;

/// The generic kinds of extremal stabbing line (paper, section 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LineKind {
    /// Through a vertex of one polygon and a vertex of another (tight on four
    /// edges, two at each vertex).
    VV,
    /// Through a vertex and meeting two further edges.
    VEE,
    /// Meeting four edges of four different polygons, through no vertex.
    FourE,
    /// Tight on more than the generic set of edges, or one of a continuous
    /// family (then it bounds the family).
    Degenerate,
}

impl LineKind {
    /// The name used in JSON output: `VV`, `VEE`, `4E` or `degenerate`.
    pub fn name(self) -> &'static str {
        match self {
            LineKind::VV => "VV",
            LineKind::VEE => "VEE",
            LineKind::FourE => "4E",
            LineKind::Degenerate => "degenerate",
        }
    }
}

/// Where on the polytope an extremal line lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaceRef {
    /// At a vertex of the (reduced) polytope.
    Vertex(usize),
    /// Inside an edge (1-face) of the polytope, given by its index in
    /// [`Polytope::edges`].
    Edge(usize),
}

/// One extremal stabbing line.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtremalLine {
    /// VV, VEE, 4E or degenerate.
    pub kind: LineKind,
    /// Global ids of every edge whose line this line meets (exactly decided),
    /// ascending.
    pub edges: Vec<usize>,
    /// Its Plücker coordinates, unit Euclidean norm, oriented from the light.
    pub plucker: Plucker,
    /// Where it crosses the plane of the first polygon and of the last one.
    pub through: [[f64; 3]; 2],
    /// Whether it bounds a continuous family of extremal lines (degenerate input).
    pub bounds_family: bool,
    /// Where it lies on the polytope.
    pub face: FaceRef,
}

/// Everything [`compute`] finds.
#[derive(Debug, Clone)]
pub struct Computation {
    /// The polytope of stabbing lines.
    pub polytope: Polytope,
    /// Its face lattice (f-vector, 2-faces, incidences).
    pub lattice: FaceLattice,
    /// Its extremal stabbing lines.
    pub extremal_lines: Vec<ExtremalLine>,
}

/// Builds the polytope, its face lattice and its extremal stabbing lines.
pub fn compute(scene: &Scene) -> Computation {
    let _ = scene;
    todo!()
}

/// The extremal stabbing lines of an already built polytope.
pub fn extremal_lines(scene: &Scene, polytope: &Polytope) -> Vec<ExtremalLine> {
    let _ = (scene, polytope);
    todo!()
}

/// A line that stabs every polygon of the scene in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Witness {
    /// Its Plücker coordinates, oriented from the light.
    pub plucker: Plucker,
    /// Where it crosses the plane of the first polygon and of the last one.
    pub through: [[f64; 3]; 2],
    /// Whether the witness is strictly inside every polygon (checked exactly
    /// for the two points given); `false` when only grazing lines exist.
    pub strict: bool,
}

/// Why no line stabs the sequence.
#[derive(Debug, Clone, PartialEq)]
pub enum NoStab {
    /// The cone of the constraints is `{0}` (or only its lineality): after
    /// inserting the constraints `edges` (global edge ids), nothing was left.
    EmptyPolytope {
        /// The constraints that together admit no point.
        edges: Vec<usize>,
    },
    /// The polytope is not empty but misses the Plücker quadric: every vertex
    /// has `x ⊙ x` of sign `sign` and no edge reaches the other sign.
    MissesQuadric {
        /// +1 or −1.
        sign: i8,
        /// Vertices of the polytope.
        vertices: usize,
        /// Edges of the polytope.
        edges: usize,
    },
}

/// The answer to the stabbing query.
#[derive(Debug, Clone, PartialEq)]
pub enum StabAnswer {
    /// Some line stabs the sequence; here is one.
    Stabs(Witness),
    /// No line does, and why.
    None(NoStab),
}

/// Does any line stab the whole sequence? With a witness or the reason why not.
pub fn stab_query(scene: &Scene) -> StabAnswer {
    let _ = scene;
    todo!()
}

/// Shorthand for [`stab_query`]: a witness line, or `None`.
pub fn stab(scene: &Scene) -> Option<Witness> {
    match stab_query(scene) {
        StabAnswer::Stabs(w) => Some(w),
        StabAnswer::None(_) => None,
    }
}
