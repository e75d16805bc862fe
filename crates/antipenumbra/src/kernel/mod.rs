//! The exact kernel: number types and predicates, kept apart from
//! constructions and from I/O.
//!
//! * [`predicates`]: exact signs on `f64` input points (orientation, side).
//! * [`filter`]: semi-static floating-point filters with derived error bounds,
//!   and a small ball (midpoint–radius) arithmetic for secondary predicates.
//! * [`exact`]: the exact fallback: `f64` values are dyadic rationals, turned
//!   into integers and evaluated with arbitrary-precision integers.
//! * [`small`]: the same exact computations in checked fixed-width integers
//!   (`i128`, sums of products in 256 bits), tried first; on overflow the
//!   caller falls back to [`exact`].
//! * [`fixed`]: wrapping multi-limb integers on the stack (`N` × 64 bits),
//!   for exact computations whose size a bound proves beforehand (the
//!   cells' cone); when no width is enough the caller uses [`exact`].
//!
//! Every decision the algorithms take goes through a function here that returns
//! a [`predicates::Sign`]; a filter either decides for certain or declines, and a
//! declined case is recomputed exactly.
pub mod exact;
pub mod filter;
pub mod fixed;
pub mod predicates;
pub mod small;

pub use predicates::Sign;
