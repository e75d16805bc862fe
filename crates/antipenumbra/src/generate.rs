//! Scene generators for tests, benchmarks and examples.
//!
//! (Skeleton: implemented by the brute-force work package.)
