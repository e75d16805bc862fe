//! The exact kernel: number types and predicates.
//!
//! (Skeleton: implemented by the core work package.)
pub mod predicates;
