#![no_main]
//! The set-cover solver on small instances (at most 12 balls, 24 points,
//! every point covered), against an exhaustive minimum over all 2^12
//! subsets: `verify` accepts the choice, `lower_bound <= OPT <= count`,
//! `optimal` implies `count == OPT`, every reported overhead bound is at
//! least `count - OPT`, and the same holds for `solve_exact` and `greedy`.
//!
//! Input: byte 0 = points (1..=24), byte 1 = balls (1..=12), byte 2 =
//! settings variant, then 3 bytes per ball (a bit mask over the points).
//! A point no ball lists is added to ball `point % balls`. Variant 0 is
//! `CoverSettings::default()` (always run); the others force the greedy
//! path (`exact_max_balls = 0`), the Lagrangian pick, no LP bound, or a
//! tiny node limit.
//!
//! The check itself is in `checks/cover.rs`, shared with `tests/regressions.rs`.

use libfuzzer_sys::fuzz_target;

#[path = "checks/cover.rs"]
mod checks;

fuzz_target!(|data: &[u8]| checks::check(data));
