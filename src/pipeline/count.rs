//! `--count N`: the smallest offset whose cover has at most `N` balls.

use std::time::Instant;

use super::{cover_candidates, remaining_s, verified, Approximation, PipelineError};
use crate::candidates::{candidates, Candidates};
use crate::mesh::ValidMesh;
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
/// greedy baseline and the LP bound, which only the final run computes).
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
    let poles = candidates(mesh, settings)?;
    let longest = mesh.report().bbox_longest_edge;
    let mut fast = settings.clone();
    fast.quality = None;
    fast.cover.greedy_baseline = false;
    fast.cover.lp_bound = false;
    let mut steps = Vec::new();
    let budget = Instant::now();
    let limit = settings.cover.time_limit_s;
    let count_at = |pct: f64, steps: &mut Vec<(f64, usize)>| -> Result<usize, PipelineError> {
        let c = poles.with_offset(Offset::Percent(pct).length(longest), pct);
        let mut fast = fast.clone();
        fast.cover.time_limit_s = remaining_s(budget, limit);
        let k = cover_candidates(mesh, &c, &fast)?.report.balls;
        steps.push((pct, k));
        Ok(k)
    };
    // A bracket: `lo` too small (more than n balls), `hi` small enough.
    let mut lo = SMALLEST_PERCENT;
    if count_at(lo, &mut steps)? <= n {
        return finish(
            mesh,
            &poles,
            settings,
            remaining_s(budget, limit),
            lo,
            n,
            steps,
        );
    }
    let mut hi = 1.0;
    // A ball grown by the box diagonal covers every point: at most 200%.
    while count_at(hi, &mut steps)? > n {
        lo = hi;
        hi *= 4.0;
        if hi > LARGEST_PERCENT {
            break;
        }
    }
    while hi / lo > 1.0 + settings.count_precision {
        let mid = (lo * hi).sqrt();
        if count_at(mid, &mut steps)? <= n {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let left = remaining_s(budget, limit);
    finish(mesh, &poles, settings, left, hi, n, steps)
}

fn finish(
    mesh: &ValidMesh,
    poles: &Candidates,
    settings: &Settings,
    time_left_s: f64,
    pct: f64,
    n: usize,
    steps: Vec<(f64, usize)>,
) -> Result<(Approximation, CountSearch), PipelineError> {
    let longest = mesh.report().bbox_longest_edge;
    let c = poles.with_offset(Offset::Percent(pct).length(longest), pct);
    let mut row = Settings {
        offset: Offset::Percent(pct),
        ..settings.clone()
    };
    row.cover.time_limit_s = time_left_s;
    let a = verified(mesh, settings, cover_candidates(mesh, &c, &row)?)?;
    Ok((
        a,
        CountSearch {
            target: n,
            offset_percent: pct,
            steps,
        },
    ))
}
