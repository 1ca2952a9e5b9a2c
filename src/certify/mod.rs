//! Independent certification of results: checks that share no code or data
//! structures with the pipeline, so that a bug in a stage cannot hide
//! itself. [`inside::InsideOracle`] decides inside/outside by ray parity
//! over its own bounding-volume hierarchy, in plain floating point with
//! retries on near-degenerate rays, and measures the distance to the
//! surface; [`coverage::coverage`] checks every point against every ball by
//! brute force.

mod ballgrid;
pub mod coverage;
pub mod inside;
pub mod metrics;
pub mod surface;
pub mod verify;
