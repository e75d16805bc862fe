//! Brute-force reference: all 4-subsets of edge lines.
//!
//! (Skeleton: implemented by the brute-force work package.)
