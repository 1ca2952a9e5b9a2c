#![no_main]
//! The winding-number solid on small soups (see `checks/winding.rs`,
//! shared with `tests/regressions.rs`).

use libfuzzer_sys::fuzz_target;

#[path = "checks/winding.rs"]
mod checks;

fuzz_target!(|data: &[u8]| checks::check(data));
