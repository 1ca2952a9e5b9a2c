#![no_main]
//! `mesh::validate` and `ValidMesh::new` on small meshes over a few
//! vertices with small integer coordinates (so that zero-area triangles,
//! coplanar faces, duplicate faces and non-manifold edges are frequent).
//!
//! Input: byte 0 = flags (bit 0: `fix_orientation`, bit 1: negate the first
//! x coordinate, a `-0.0` that must weld with `0.0`),
//! byte 1 = vertex count (4..=10), then 3 bytes per vertex (coordinates
//! `b % 4`), then 3 bytes per triangle (indices `b % n`), at most 16.
//!
//! The check itself is in `checks/validate.rs`, shared with `tests/regressions.rs`.

use libfuzzer_sys::fuzz_target;

#[path = "checks/validate.rs"]
mod checks;

fuzz_target!(|data: &[u8]| checks::check(data));
