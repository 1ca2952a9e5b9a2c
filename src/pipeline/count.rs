//! `--count N`: the smallest offset whose cover has at most `N` balls.

use std::time::Instant;

use super::{remaining_s, verified, Approximation, PipelineError, SharedPoles};
use crate::mesh::ValidMesh;
use crate::sample;
use crate::settings::{Offset, Settings, SettingsError};

/// The smallest offset the search tries, in percent of the longest box
/// edge: below it every pole ball is effectively its own pole (a search
/// limit, not a tolerance; the result is reported whatever it is).
const SMALLEST_PERCENT: f64 = 1e-6;

/// The search stops growing the offset beyond this (percent): a ball grown
/// by the box diagonal (at most sqrt(3) x 100%) already holds every point, so
/// a larger offset cannot lower the count.
const LARGEST_PERCENT: f64 = 400.0;

/// How `--count` found its offset.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CountSearch {
    /// The sphere count asked for.
    pub target: usize,
    /// The offset found, in percent of the longest bounding-box edge: the
    /// smallest tried whose result has at most `target` balls.
    pub offset_percent: f64,
    /// Offsets tried (percent) and the ball count at each, in order.
    pub steps: Vec<(f64, usize)>,
}

/// The smallest offset (within a factor `1 +`
/// [`Settings::count_precision`]) whose result has at most `n` balls, and
/// that result. The poles are computed once; each
/// step of the search is a set cover at another offset (without the
/// greedy baseline, the LP bound and the small-instance search of
/// [`CoverSettings::small_search_max_nonzeros`](crate::cover::CoverSettings::small_search_max_nonzeros),
/// which only the final run computes).
/// The count is not strictly monotone in the offset, so the search keeps
/// the smallest offset it saw meet the target. All the set covers share
/// one time budget, `settings.cover.time_limit_s`: each gets what is left.
///
/// ```
/// use ballcover::{mesh::ValidMesh, pipeline::approx_count, shapes, Settings};
/// let s = Settings { quality: None, ..Settings::default() };
/// let torus = ValidMesh::new(shapes::torus(2.0, 0.5, 24, 12), &s).unwrap();
/// let (a, search) = approx_count(&torus, &Settings { count_precision: 0.05, ..s }, 10).unwrap();
/// assert!(a.report.balls <= 10);
/// assert!(search.offset_percent > 0.0);
/// ```
pub fn approx_count(
    mesh: &ValidMesh,
    settings: &Settings,
    n: usize,
) -> Result<(Approximation, CountSearch), PipelineError> {
    if n == 0 {
        return Err(SettingsError::BadCount.into());
    }
    settings.validate()?;
    let longest = mesh.report().bbox_longest_edge;
    let follows = sample::follows_offset(settings);
    let shared = SharedPoles::new(mesh, settings)?;
    // `factor`: the automatic spacing over the offset, when it follows it.
    let run = |pct: f64, s: &Settings, factor: f64| {
        shared.cover_at(mesh, s, Offset::Percent(pct).length(longest), pct, factor)
    };
    let mut fast = settings.clone();
    fast.quality = None;
    fast.cover.greedy_baseline = false;
    fast.cover.lp_bound = false;
    // The steps are drafts: the small-instance search, like the LP bound,
    // is left to the final run (its fixed cost would be paid per step).
    fast.cover.small_search_node_budget = 0;
    // Fitting and shrinking only ever drop a ball (never add one), and
    // cost a few times a step's set cover at large offsets: the final run's.
    fast.fit = false;
    fast.shrink = false;
    let mut steps = Vec::new();
    let budget = Instant::now();
    let limit = settings.cover.time_limit_s;
    let count_with =
        |pct: f64, factor: f64, steps: &mut Vec<(f64, usize)>| -> Result<usize, PipelineError> {
            let mut fast = fast.clone();
            fast.cover.time_limit_s = remaining_s(budget, limit);
            let k = run(pct, &fast, factor)?.report.balls;
            steps.push((pct, k));
            Ok(k)
        };
    // Following the offset, the bracket is found at the coarse spacing.
    let search_factor = if follows {
        sample::SEARCH_SPACING
    } else {
        sample::AUTO_SPACING
    };
    let count_at = |pct: f64, steps: &mut Vec<(f64, usize)>| count_with(pct, search_factor, steps);
    let finish = |pct: f64, steps: Vec<(f64, usize)>| {
        let mut row = Settings {
            offset: Offset::Percent(pct),
            ..settings.clone()
        };
        row.cover.time_limit_s = remaining_s(budget, limit);
        let a = verified(mesh, settings, run(pct, &row, sample::AUTO_SPACING)?)?;
        Ok((
            a,
            CountSearch {
                target: n,
                offset_percent: pct,
                steps,
            },
        ))
    };
    // A bracket: `lo` too small (more than n balls), `hi` small enough.
    let (mut lo, mut hi);
    if follows {
        // Each step samples anew, and a small offset samples densely: start
        // from 1% and walk out, so that the densest sampling is only tried
        // when the count needs it.
        hi = 1.0;
        if count_at(hi, &mut steps)? <= n {
            lo = hi / 4.0;
            while count_at(lo, &mut steps)? <= n {
                hi = lo;
                lo /= 4.0;
                if lo < SMALLEST_PERCENT {
                    return finish(hi, steps);
                }
            }
        } else {
            lo = hi;
            hi *= 4.0;
            while count_at(hi, &mut steps)? > n {
                lo = hi;
                hi *= 4.0;
                if hi > LARGEST_PERCENT {
                    break;
                }
            }
        }
    } else {
        lo = SMALLEST_PERCENT;
        if count_at(lo, &mut steps)? <= n {
            return finish(lo, steps);
        }
        hi = 1.0;
        // A ball grown by the box diagonal covers every point: at most 200%.
        while count_at(hi, &mut steps)? > n {
            lo = hi;
            hi *= 4.0;
            if hi > LARGEST_PERCENT {
                break;
            }
        }
    }
    let bisect = |mut lo: f64,
                  mut hi: f64,
                  factor: f64,
                  steps: &mut Vec<(f64, usize)>|
     -> Result<f64, PipelineError> {
        while hi / lo > 1.0 + settings.count_precision {
            let mid = (lo * hi).sqrt();
            if count_with(mid, factor, steps)? <= n {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Ok(hi)
    };
    let mut hi = bisect(lo, hi, search_factor, &mut steps)?;
    if follows {
        // Settle at the final spacing, which needs fewer balls at the same
        // offset (better poles) or, rarely, more: walk out from the coarse
        // answer by SETTLE_STEP, then bisect.
        if count_with(hi, sample::AUTO_SPACING, &mut steps)? <= n {
            let mut lo = hi / SETTLE_STEP;
            while count_with(lo, sample::AUTO_SPACING, &mut steps)? <= n {
                hi = lo;
                lo /= SETTLE_STEP;
                if lo < SMALLEST_PERCENT {
                    return finish(hi, steps);
                }
            }
            hi = bisect(lo, hi, sample::AUTO_SPACING, &mut steps)?;
        } else {
            let mut lo = hi;
            hi *= SETTLE_STEP;
            while count_with(hi, sample::AUTO_SPACING, &mut steps)? > n {
                lo = hi;
                hi *= SETTLE_STEP;
                if hi > LARGEST_PERCENT {
                    break;
                }
            }
            hi = bisect(lo, hi, sample::AUTO_SPACING, &mut steps)?;
        }
    }
    finish(hi, steps)
}

/// The factor by which the `--count` search walks the offset out from the
/// coarse spacing's answer when it settles at the final spacing (the two
/// answers differ by a few percent to a few tens of percent).
const SETTLE_STEP: f64 = 1.25;
