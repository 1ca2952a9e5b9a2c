//! The wall-clock budget that every part of the solver shares (the hybrid,
//! branch and bound, the bounds, the swaps): its own module, so that they
//! all import it from here and none from another.

use std::time::{Duration, Instant};

/// An optional wall-clock deadline.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Deadline(Option<Instant>);

impl Deadline {
    /// No deadline.
    pub(crate) fn none() -> Deadline {
        Deadline(None)
    }

    pub(crate) fn after(start: Instant, seconds: f64) -> Deadline {
        Deadline(
            Duration::try_from_secs_f64(seconds)
                .ok()
                .and_then(|d| start.checked_add(d)),
        )
    }

    pub(crate) fn passed(&self) -> bool {
        self.0.is_some_and(|d| Instant::now() >= d)
    }

    /// Seconds left (infinite without a deadline).
    pub(crate) fn remaining_s(&self) -> f64 {
        self.0.map_or(f64::INFINITY, |d| {
            d.saturating_duration_since(Instant::now()).as_secs_f64()
        })
    }
}
