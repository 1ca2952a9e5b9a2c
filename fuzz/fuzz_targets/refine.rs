#![no_main]
//! Refined small closed meshes: the pole search against the full labelling
//! and the oracle, and the pipeline's own check (see `checks/refine.rs`,
//! shared with `tests/degenerate.rs`).

use libfuzzer_sys::fuzz_target;

#[path = "checks/refine.rs"]
mod checks;

fuzz_target!(|data: &[u8]| {
    checks::check(data);
});
