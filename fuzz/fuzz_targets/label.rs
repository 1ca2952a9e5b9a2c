#![no_main]
//! `Labeller::side_brute_force` against the independent ray-parity oracle
//! `certify::inside::InsideOracle` on voxel shapes (integer lattice, so
//! everything is coplanar, collinear and cospherical), at query points on
//! the half-integer lattice. Shapes that fail validation are skipped; a
//! query is compared only when the oracle decides and is farther than 1e-9
//! from the surface.
//!
//! Input: byte 0 = dims (nx, ny, nz in 1..=3, from bits), bytes 1..5 = fill
//! bits (cell `i + nx*(j + ny*k)`), then 4 bytes per query: 3 coordinates
//! `b % (2*dim + 5) / 2 - 1` and the sample vertex `b % n`.
//!
//! The check itself is in `checks/label.rs`, shared with `tests/regressions.rs`.

use libfuzzer_sys::fuzz_target;

#[path = "checks/label.rs"]
mod checks;

fuzz_target!(|data: &[u8]| checks::check(data));
