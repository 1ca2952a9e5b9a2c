//! The up-front memory estimate of a set cover (`--memory-limit`): the
//! incidence matrix's nonzeros dominate the peak, and their number grows
//! with the offset (each grown pole ball holds more points), so it is
//! estimated from a sample of the candidate balls before the matrix is
//! built, and a job above the limit is refused with the offset that would
//! fit, instead of being killed by the kernel half-way.

use super::PipelineError;
use crate::candidates::Candidates;
use crate::cover::estimate_nonzeros;
use crate::geom::kdtree::KdTree;
use crate::geom::Point3;
use crate::settings::{display_bytes, display_number, CoverTarget, Settings};

/// Bytes of peak memory per incidence nonzero, beyond what the process
/// holds when the estimate is made: the ball lists and the point lists
/// (4 bytes each per entry), the chunks they are built from, and the copies
/// the reductions and the components make. Measured with `/usr/bin/time
/// -v ballcover approx` on the shared dragon, bunny (34,834 vertices) and
/// fertility at 1% and 3%: (peak - resident at the estimate) / nonzeros
/// was 8.9 to 13.5 bytes; on the scale bench's million-vertex bunny at
/// 0.1% (166 million nonzeros, whose first reduction keeps a large
/// component, copied by the batches and by the bound beside them) 22.3.
/// 24 errs on the high side (see the README's "Limits" for the estimates
/// against the peaks).
pub const BYTES_PER_NONZERO: f64 = 24.0;

/// Bytes of peak memory per point beyond the estimate's moment, whatever
/// the nonzeros: the final check and the metrics on the mesh as given
/// (the inside oracle over its triangles, the ball grids, about one ball
/// per three points at the smallest offsets), on top of the peak before
/// it. On the scale bench at 0.00001%, where the nonzeros are few, the
/// peak was 620 bytes per point above the peak before the estimate at a
/// million points (2.01 against 1.39 GB) and 480 at half a million.
pub const BYTES_PER_POINT: f64 = 700.0;

/// With `--cover surface` the triangle instance is built from the vertex
/// incidence and held with it; a triangle lies in a ball when its three
/// corners do, and a closed mesh has about two triangles per vertex, so it
/// has at most about twice the vertex instance's nonzeros: the two
/// together about three times (not measured; an upper estimate).
pub const SURFACE_NONZERO_FACTOR: f64 = 3.0;

/// Candidate balls whose points are counted for the estimate (spread
/// evenly over the list); the count costs a few milliseconds.
pub const SAMPLE_BALLS: usize = 4096;

/// The estimate, as the report carries it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MemoryEstimate {
    /// Estimated nonzeros of the (vertex) incidence matrix.
    pub nonzeros: f64,
    /// Resident memory of the process when the estimate was made.
    pub resident_bytes: u64,
    /// The estimated peak: the resident memory plus
    /// [`BYTES_PER_NONZERO`] per nonzero (times
    /// [`SURFACE_NONZERO_FACTOR`] for a surface cover) or the peak so far
    /// if that is larger, plus [`BYTES_PER_POINT`] per point.
    pub peak_bytes: u64,
    /// The limit it was checked against (`None`: no limit).
    pub limit_bytes: Option<u64>,
    /// Time the estimate took, in milliseconds (part of the incidence's
    /// time in the report).
    pub estimate_ms: f64,
}

/// `(resident, peak so far)` of this process, in bytes, from
/// `/proc/self/status` (`0` where that cannot be read).
fn resident() -> (u64, u64) {
    let Ok(status) = std::fs::read_to_string("/proc/self/status") else {
        return (0, 0);
    };
    let field = |name: &str| {
        status
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|r| r.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            .map_or(0, |kb| kb * 1024)
    };
    (field("VmRSS:"), field("VmHWM:"))
}

/// The vertex incidence's nonzeros over all points, estimated from a
/// sample of [`SAMPLE_BALLS`] candidate balls, with the tree and the
/// balls behind it: made once, for both the rounds' decision
/// (`pipeline::rounds`) and the memory check.
pub(crate) struct Estimate<'a> {
    points: &'a [Point3],
    c: &'a Candidates,
    tree: std::cell::OnceCell<KdTree>,
    poles: std::cell::OnceCell<Vec<crate::geom::Ball>>,
    nonzeros: std::cell::OnceCell<f64>,
}

impl<'a> Estimate<'a> {
    pub(crate) fn new(points: &'a [Point3], c: &'a Candidates) -> Estimate<'a> {
        Estimate {
            points,
            c,
            tree: Default::default(),
            poles: Default::default(),
            nonzeros: Default::default(),
        }
    }

    fn tree(&self) -> &KdTree {
        self.tree.get_or_init(|| KdTree::new(self.points))
    }

    /// The pole balls alone (the generators are not needed to count).
    fn poles(&self) -> &[crate::geom::Ball] {
        self.poles.get_or_init(|| self.c.poles())
    }

    /// The estimate at the candidates' own offset.
    pub(crate) fn nonzeros(&self) -> f64 {
        *self.nonzeros.get_or_init(|| {
            estimate_nonzeros(self.tree(), self.poles(), self.c.stats.eps, SAMPLE_BALLS)
        })
    }
}

/// Estimates the peak memory of the set cover of the points of `est` by
/// its candidates and refuses it ([`PipelineError::MemoryLimit`]) when
/// that is above `settings.limits.memory_limit`.
pub(crate) fn check(est: &Estimate, settings: &Settings) -> Result<MemoryEstimate, PipelineError> {
    let t = std::time::Instant::now();
    let (points, c) = (est.points, est.c);
    let eps = c.stats.eps;
    let poles = est.poles();
    let tree = est.tree();
    let (rss, hwm) = resident();
    let factor = match settings.target {
        CoverTarget::Vertices => BYTES_PER_NONZERO,
        CoverTarget::Surface => BYTES_PER_NONZERO * SURFACE_NONZERO_FACTOR,
    };
    // The final check runs on what is resident then, at most the larger
    // of the peak so far and the cover's.
    let later = BYTES_PER_POINT * points.len() as f64;
    let peak = |nnz: f64| ((rss as f64 + factor * nnz).max(hwm as f64) + later) as u64;
    let nonzeros = est.nonzeros();
    let limit = settings.limits.memory_limit.bytes();
    let estimate = MemoryEstimate {
        nonzeros,
        resident_bytes: rss,
        peak_bytes: peak(nonzeros),
        limit_bytes: limit,
        estimate_ms: t.elapsed().as_secs_f64() * 1e3,
    };
    let Some(limit) = limit.filter(|&l| estimate.peak_bytes > l) else {
        return Ok(estimate);
    };
    // The nonzeros grow with the offset: the largest offset that fits, by
    // bisection on the same sample. None when not even a vanishing offset
    // fits (the points alone are too many).
    let fits = |e: f64| peak(estimate_nonzeros(tree, poles, e, SAMPLE_BALLS)) <= limit;
    let fitting = fits(0.0).then(|| {
        let (mut lo, mut hi) = (0.0, eps);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if fits(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    });
    let pct = |e: f64| {
        if eps > 0.0 {
            e * c.stats.offset_percent / eps
        } else {
            0.0
        }
    };
    Err(PipelineError::MemoryLimit {
        estimate: estimate.peak_bytes,
        limit,
        nonzeros,
        points: points.len(),
        balls: poles.len(),
        offset_percent: c.stats.offset_percent,
        fitting_offset_percent: fitting.map(pct),
    })
}

/// The text of [`PipelineError::MemoryLimit`].
pub(crate) fn refusal(
    estimate: u64,
    limit: u64,
    nonzeros: f64,
    points: usize,
    balls: usize,
    offset_percent: f64,
    fitting: Option<f64>,
) -> String {
    let fit = match fitting {
        Some(f) if f > 0.0 => format!(
            "an offset of at most {}% (the estimate grows with the offset)",
            display_number(f)
        ),
        _ => "no offset at this number of points".to_string(),
    };
    format!(
        "refused before the set cover: at offset {}% it needs an estimated {} of memory \
         (about {} incidence nonzeros over {points} points and {balls} candidate balls), \
         above the memory limit of {} (--memory-limit). What would fit: {fit}; or fewer sample \
         points (a coarser --spacing, where --spacing added points); or a larger --memory-limit",
        display_number(offset_percent),
        display_bytes(estimate),
        display_number(nonzeros.round()),
        display_bytes(limit),
    )
}
