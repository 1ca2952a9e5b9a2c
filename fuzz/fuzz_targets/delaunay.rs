#![no_main]
//! `Delaunay::new` on small point sets: on Ok, `sanity_check()` passes and
//! an independent brute-force check (the `robust` crate directly) finds no
//! point strictly inside any finite tetrahedron's circumsphere, no flat or
//! negatively oriented tetrahedron, and no point beyond a hull face; on Err,
//! the error is a documented input error that is true of the input.
//!
//! Input: byte 0 = mode, byte 1 = parameter, then point data (at most 64
//! points). Modes (mode % 4): 0 integer grid `b % 4`; 1 grid `b % 3` scaled
//! by `2^(param % 41 - 20)`; 2 raw f64 bits (non-finite dropped, out of
//! range kept only when mode bit 3 is set); 3 grid `b % 4` plus a tiny
//! signed offset `(i8) * 2^-(30 + param % 24)`. Unless mode bit 2 is set,
//! duplicate points are dropped.
//!
//! The check itself is in `checks/delaunay.rs`, shared with `tests/regressions.rs`.

use libfuzzer_sys::fuzz_target;

#[path = "checks/delaunay.rs"]
mod checks;

fuzz_target!(|data: &[u8]| checks::check(data));
