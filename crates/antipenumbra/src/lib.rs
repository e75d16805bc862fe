//! # antipenumbra
//!
//! Exact visibility through a sequence of convex portals, after Seth Teller,
//! *Computing the Antipenumbra of an Area Light Source* (SIGGRAPH 1992).
//!
//! A convex area light `P1` shines through convex holes `P2..Pm`. Every directed
//! polygon edge becomes a hyperplane in the five-dimensional oriented projective
//! space of Plücker coordinates; the lines that stab the whole sequence are the
//! points of the polyhedral cone bounded by those hyperplanes that lie on the
//! Plücker quadric. This crate builds that cone exactly ([`polytope`]), finds its
//! extremal stabbing lines ([`stabbing`]) and answers the stabbing query
//! ([`stab`]).
//!
//! Every combinatorial decision (the sign of a side product, which constraints are
//! tight at a vertex, how many times an edge of the polytope meets the quadric) is
//! taken exactly for the `f64` input as given: floating-point filters decide the
//! easy cases and an exact integer fallback ([`kernel`]) decides the rest.
//!
//! ```
//! use antipenumbra::{Scene, compute};
//! let scene = Scene::from_polygons(vec![
//!     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
//!     vec![[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0]],
//!     vec![[0.0, 0.0, 2.0], [1.0, 0.0, 2.0], [1.0, 1.0, 2.0], [0.0, 1.0, 2.0]],
//! ])
//! .unwrap();
//! let result = compute(&scene);
//! assert!(!result.extremal_lines.is_empty());
//! assert!(antipenumbra::stab(&scene).is_some());
//! ```
#![deny(missing_docs)]

pub mod antiumbra;
mod arcorder;
pub mod arrangement;
pub mod brute;
pub mod cells;
mod containment;
pub mod error;
pub mod export;
mod family;
pub mod generate;
pub mod illumination;
pub mod kernel;
mod lattice;
pub mod plucker;
pub mod polytope;
pub mod receiver;
pub mod render;
mod ruling;
pub mod scene;
mod sorted;
pub mod stabbing;
pub mod swath;
mod vec3;
pub mod view;

pub use antiumbra::{antiumbra, Antiumbra, Halfspace, Polyhedron};
pub use error::{Error, ErrorKind};
pub use plucker::Plucker;
pub use polytope::Polytope;
pub use receiver::{traces, ReceiverError, ReceiverPlane, Trace, TraceCurve, TraceOptions, Traces};
pub use scene::{Edge, Scene};
pub use stabbing::{
    compute, extremal_lines, stab, stab_query, Computation, ExtremalLine, LineKind, NoStab,
    StabAnswer, Witness,
};
pub use swath::{Component, Swath, SwathArc, SwathClass, SwathKind};
pub use view::{view_from, AspectEdge, Corner, Region, View, ViewError};

/// A deterministic pseudo-random stream for tests (xorshift64 from seed
/// `s`, which must not be zero).
#[cfg(test)]
pub(crate) fn test_stream(mut s: u64) -> impl FnMut() -> u64 {
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    }
}
