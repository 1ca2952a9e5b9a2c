//! Covering the vertices in rounds of sample points (row generation), for
//! offsets so large against the point spacing that the whole incidence
//! matrix would be huge (a detailed CAD part at a few millimetres: each
//! ball holds thousands of vertices, tens of millions of nonzeros).
//!
//! The first round covers a thinned subset `S` of the points (the first
//! point, by index, of each cell of a grid whose cells are a fraction of
//! the offset wide); every point the chosen balls leave uncovered joins `S`
//! and the set cover is solved again, until the balls cover every point.
//! The candidates are the same in every round; only the points differ.
//!
//! Every bound stays proven for the whole point set: a cover of all points
//! covers `S`, so the optimum over `S` is at most the optimum over all
//! points, and each lower bound on the first is one on the second; the
//! overhead bounds (`count - bound`) of the same balls only grow with a
//! smaller optimum. The pure greedy baseline over all points is not run
//! (it would need the whole matrix).

use crate::candidates::Candidates;
use crate::cover::{self, estimate_nonzeros, CoverError, CoverResult};
use crate::geom::kdtree::KdTree;
use crate::geom::{dist2, Ball, Point3};
use crate::settings::Settings;
use rayon::prelude::*;

use super::PipelineError;

/// Over representatives, the factor by which both grids (points and
/// centres) grow at a time while the instance is estimated above
/// `RoundSettings::thin_candidates_nonzeros`, and the most they grow: a
/// coarser grid of points leaves wider slivers between them for the later
/// rounds and the patch to cover. Not tolerances: they trade the rounds'
/// time against their count, never validity.
const CELL_SCALE_STEP: f64 = 1.25;
const MAX_CELL_SCALE: f64 = 4.0;

/// What the rounds did.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RoundStats {
    /// Set covers solved (the last with the lower bounds).
    pub rounds: usize,
    /// Points of the first round (the thinned subset).
    pub first_points: usize,
    /// Points of the last round (the instance the bounds were proven on).
    pub final_points: usize,
    /// With representative candidates
    /// (`RoundSettings::thin_candidates_nonzeros`): how many the last round
    /// solved over (the representatives and the balls added for points
    /// that lay in none); `None` when every candidate took part.
    #[serde(default)]
    pub candidates: Option<usize>,
    /// Balls added after the last round over representatives for the
    /// points it left uncovered (`RoundSettings::max_rounds`).
    #[serde(default)]
    pub patched: usize,
}

/// The points of the first round: for each cell of a grid with cells
/// `cell` wide, its first point by index. Deterministic (the hash map only
/// answers whether a cell was seen).
pub fn thinned(points: &[Point3], cell: f64) -> Vec<bool> {
    let mut seen = std::collections::HashSet::with_capacity(points.len() / 4);
    points
        .iter()
        .map(|p| {
            // A coordinate beyond i64's range saturates: cells merge, and
            // the later rounds add whatever that leaves uncovered.
            let key = p.map(|x| (x / cell).floor() as i64);
            seen.insert(key)
        })
        .collect()
}

/// The representative candidates: of the balls whose centres fall in one
/// cell of a grid with cells `cell` wide, the one with the largest radius
/// (the lowest index among equals). Balls with a non-finite centre or
/// radius are left out (the rounds add a ball where a point needs one).
/// Sorted; deterministic (the hash map only finds a cell's best so far).
pub fn representatives(poles: &[Ball], cell: f64) -> Vec<u32> {
    let mut best: std::collections::HashMap<[i64; 3], u32> =
        std::collections::HashMap::with_capacity(poles.len() / 8);
    for (b, ball) in poles.iter().enumerate() {
        if !(ball.radius.is_finite() && ball.center.iter().all(|x| x.is_finite())) {
            continue;
        }
        let key = ball.center.map(|x| (x / cell).floor() as i64);
        let e = best.entry(key).or_insert(b as u32);
        if poles[*e as usize].radius < ball.radius {
            *e = b as u32;
        }
    }
    let mut out: Vec<u32> = best.into_values().collect();
    out.sort_unstable();
    out
}

/// The first round's points when rounds pay (`Settings::rounds`): the
/// thinned subset, if it holds at most `max_fraction` of the points, or
/// if it is any smaller than all of them and the incidence over all
/// points is estimated at more than `direct_max_nonzeros`.
pub fn first_round(points: &[Point3], c: &Candidates, settings: &Settings) -> Option<Vec<bool>> {
    first_round_estimated(
        points,
        c,
        settings,
        &super::memory::Estimate::new(points, c),
    )
}

/// [`first_round`] with the whole incidence's estimate `est`, which the
/// memory check reuses.
pub(crate) fn first_round_estimated(
    points: &[Point3],
    c: &Candidates,
    settings: &Settings,
    est: &super::memory::Estimate,
) -> Option<Vec<bool>> {
    let r = &settings.rounds;
    let eps = c.stats.eps;
    let cell = r.cell_of_offset * eps;
    if !(cell > 0.0 && cell.is_finite()) || points.is_empty() {
        return None;
    }
    let s = thinned(points, cell);
    let n = s.iter().filter(|&&b| b).count();
    if n as f64 <= r.max_fraction * points.len() as f64 {
        return Some(s);
    }
    if r.direct_max_nonzeros > 0.0 && n < points.len() && est.nonzeros() > r.direct_max_nonzeros {
        return Some(s);
    }
    None
}

/// The square of `ball`'s radius grown by `eps`, or `None` when that is
/// not a finite number `>= 0` (such a ball holds only its generators): the
/// distance rule of the incidence, `dist2(p, centre) <= r2`.
fn grown_r2(ball: Ball, eps: f64) -> Option<f64> {
    let r = ball.radius + eps;
    (r.is_finite() && r >= 0.0).then_some(r * r)
}

/// The points of the ball `ball` (grown by `eps`) with generators `g` that
/// are marked in `in_s`, by the incidence's rule, from a tree over all
/// points; sorted.
fn ball_points(tree: &KdTree, ball: Ball, g: &[u32], eps: f64, in_s: &[bool]) -> Vec<u32> {
    let mut l = Vec::new();
    if let Some(r2) = grown_r2(ball, eps) {
        tree.within(ball.center, r2, &mut l);
    }
    l.retain(|&q| in_s[q as usize]);
    l.extend(g.iter().filter(|&&q| in_s[q as usize]));
    l.sort_unstable();
    l.dedup();
    l
}

/// Solves the vertex cover of `points` by the candidates `c` in rounds,
/// starting from the points marked in `first`. Returns the last round's
/// result: its `chosen` (indices into `c.balls`) cover every point by the
/// incidence's rule (a generator of the ball, or `dist2(p, centre) <=
/// (r + eps)^2` in f64, the test [`KdTree::within`] makes point by point);
/// its bounds hold for all points (module docs). `Ok(None)` if a round
/// adds no point (the solver's cover of its points would then disagree
/// with that rule, which cannot happen): the caller solves all points at
/// once.
///
/// When the first round's incidence over every candidate is estimated
/// above `RoundSettings::thin_candidates_nonzeros`, the rounds solve over
/// [`representatives`] instead, and a point the chosen balls leave
/// uncovered that lies in no ball of the round also brings in the largest
/// candidate holding it. The solver's bounds then speak of the
/// representatives only; the lower bound reported is that of their
/// Lagrangian multipliers made feasible over every candidate
/// ([`feasible_over_all`]), and the overheads are
/// `count - bound` (Theorems 3 and 4 are not claimed).
pub fn solve_by_rounds(
    points: &[Point3],
    c: &Candidates,
    settings: &Settings,
    first: Vec<bool>,
) -> Result<Option<(CoverResult, RoundStats)>, PipelineError> {
    let start = std::time::Instant::now();
    let eps = c.stats.eps;
    let (poles, generators) = c.pole_balls();
    let n = points.len();
    let tree = KdTree::new(points);
    let mut in_s = first;
    let mut stats = RoundStats {
        first_points: in_s.iter().filter(|&&b| b).count(),
        ..RoundStats::default()
    };
    // Each ball's points of the current round (indices into `points`,
    // sorted): the first round by range queries over its points, later
    // ones add the new points by a search over the balls' centres.
    let sample = |in_s: &[bool]| {
        let idx: Vec<u32> = (0..n as u32).filter(|&i| in_s[i as usize]).collect();
        let pts: Vec<Point3> = idx.iter().map(|&i| points[i as usize]).collect();
        let tree = KdTree::new(&pts);
        (idx, tree)
    };
    let (mut first_idx, mut sub_tree) = sample(&in_s);
    let r = &settings.rounds;
    let target = r.thin_candidates_nonzeros;
    let thin = estimate_nonzeros(&sub_tree, &poles, eps, super::memory::SAMPLE_BALLS) > target;
    // The balls of the rounds, and whether each takes part.
    let mut active = vec![!thin; poles.len()];
    if thin {
        // Both grids coarser by one factor until the representatives'
        // instance is estimated at the target.
        let mut scale = 1.0;
        let reps = loop {
            let reps = representatives(&poles, scale * r.candidate_cell_of_offset * eps);
            let picked: Vec<Ball> = reps.iter().map(|&b| poles[b as usize]).collect();
            let est = estimate_nonzeros(&sub_tree, &picked, eps, super::memory::SAMPLE_BALLS);
            if est <= target || scale >= MAX_CELL_SCALE {
                break reps;
            }
            scale = (scale * CELL_SCALE_STEP).min(MAX_CELL_SCALE);
            in_s = thinned(points, scale * r.cell_of_offset * eps);
            (first_idx, sub_tree) = sample(&in_s);
        };
        stats.first_points = first_idx.len();
        for b in reps {
            active[b as usize] = true;
        }
    }
    let mut lists: Vec<Vec<u32>> = poles
        .par_iter()
        .zip(&generators)
        .zip(&active)
        .map(|((ball, g), &on)| {
            let mut l = Vec::new();
            if !on {
                return l;
            }
            if let Some(r2) = grown_r2(*ball, eps) {
                sub_tree.within(ball.center, r2, &mut l);
            }
            for x in &mut l {
                *x = first_idx[*x as usize];
            }
            l.extend(g.iter().filter(|&&q| in_s[q as usize]));
            l.sort_unstable();
            l.dedup();
            l
        })
        .collect();
    drop(sub_tree);
    let index = crate::geom::kdtree::BallIndex::new(&poles, eps);
    // Which balls list each point as a generator (for the new points).
    let mut gen_of: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (b, g) in generators.iter().enumerate() {
        for &q in g {
            gen_of[q as usize].push(b as u32);
        }
    }
    // The balls holding each of the points `new`, by the incidence's rule.
    let found_balls = |new: &[u32]| -> Vec<Vec<u32>> {
        new.par_iter()
            .map(|&q| {
                let mut near = Vec::new();
                index.holding(points[q as usize], &mut near);
                near.extend_from_slice(&gen_of[q as usize]);
                near.sort_unstable();
                near.dedup();
                near
            })
            .collect()
    };
    // The rounds before the balls first cover everything skip the lower
    // bounds; the round after that proves them on the same points (the
    // choice does not depend on them, so it covers everything again; if it
    // did not, the rounds would go on with the bounds on).
    let mut with_bounds = !settings.cover.lp_bound;
    let mut local = vec![u32::MAX; n];
    let mut unsorted = vec![false; poles.len()];
    let mut out = Vec::new();
    loop {
        stats.rounds += 1;
        let mut m = 0u32;
        for (l, &s) in local.iter_mut().zip(&in_s) {
            *l = if s {
                m += 1;
                m - 1
            } else {
                u32::MAX
            };
        }
        if thin {
            // A point of the round in no ball of the round brings in the
            // largest ball holding it (the lowest index among equals; a
            // vertex's own pole ball holds it as a generator, so there is
            // one unless it has no candidate at all), with all the round's
            // points in it.
            let mut held = vec![false; n];
            for (l, _) in lists.iter().zip(&active).filter(|e| *e.1) {
                for &q in l {
                    held[q as usize] = true;
                }
            }
            let missing: Vec<u32> = (0..n as u32)
                .filter(|&q| in_s[q as usize] && !held[q as usize])
                .collect();
            let mut brought = Vec::new();
            for (&q, balls) in missing.iter().zip(found_balls(&missing)) {
                if balls.iter().any(|&b| active[b as usize]) {
                    continue;
                }
                let Some(pick) = balls.iter().copied().max_by(|&a, &b| {
                    poles[a as usize]
                        .radius
                        .total_cmp(&poles[b as usize].radius)
                        .then(b.cmp(&a))
                }) else {
                    // Not even a whole incidence would cover it.
                    return Err(CoverError::Uncovered { point: q as usize }.into());
                };
                active[pick as usize] = true;
                brought.push(pick);
            }
            let filled: Vec<Vec<u32>> = brought
                .par_iter()
                .map(|&b| {
                    let b = b as usize;
                    ball_points(&tree, poles[b], &generators[b], eps, &in_s)
                })
                .collect();
            for (&b, l) in brought.iter().zip(filled) {
                lists[b as usize] = l;
            }
        }
        // The instance's columns: the active balls, in index order.
        let columns: Vec<u32> = (0..poles.len() as u32)
            .filter(|&b| active[b as usize])
            .collect();
        // Numbering in index order keeps every list sorted.
        let mut off = Vec::with_capacity(columns.len() + 1);
        off.push(0u32);
        let mut idx = Vec::with_capacity(columns.iter().map(|&b| lists[b as usize].len()).sum());
        for &b in &columns {
            idx.extend(lists[b as usize].iter().map(|&q| local[q as usize]));
            let end = u32::try_from(idx.len()).map_err(|_| CoverError::TooLarge {
                what: "nonzeros",
                value: idx.len() as u64,
            })?;
            off.push(end);
        }
        let inst = cover::Instance::from_sorted_csr(m as usize, off, idx)?;
        let mut cs = settings.cover.clone();
        cs.greedy_baseline = false;
        cs.lp_bound = with_bounds && settings.cover.lp_bound;
        // No small-instance search (`CoverSettings::small_search_max_nonzeros`):
        // the rounds are for large point sets, whose thinned instances only
        // look small, and the search's fixed cost per solve would be paid
        // per round and per link (the SO-ARM101 at 5 mm: 3.9 s -> 8.9 s).
        cs.small_search_node_budget = 0;
        cs.time_limit_s = super::remaining_s(start, settings.cover.time_limit_s);
        let mut res = cover::solve(&inst, &cs);
        for b in &mut res.chosen {
            *b = columns[*b as usize];
        }
        let covered = covered_by(&tree, n, &poles, &generators, eps, &res.chosen, &mut out);
        let new: Vec<u32> = (0..n as u32).filter(|&i| !covered[i as usize]).collect();
        if new.iter().any(|&q| in_s[q as usize]) {
            return Ok(None);
        }
        if thin && (new.is_empty() || stats.rounds >= r.max_rounds) {
            // Over representatives the solver's bounds do not count (they
            // speak of the representatives only): the bound comes from
            // this round's instance, made feasible over every candidate,
            // on its points (a subset of all: the uncovered ones are left
            // out, which keeps it a bound).
            let mut chosen = std::mem::take(&mut res.chosen);
            let found = found_balls(&new);
            if let Some(k) = found.iter().position(Vec::is_empty) {
                return Err(CoverError::Uncovered {
                    point: new[k] as usize,
                }
                .into());
            }
            let patched = patch(&new, &found);
            chosen.extend(&patched);
            chosen.sort_unstable();
            chosen.dedup();
            stats.final_points = m as usize;
            stats.candidates = Some(columns.len());
            stats.patched = patched.len();
            let s_idx: Vec<u32> = (0..n as u32).filter(|&i| in_s[i as usize]).collect();
            let iterations = if settings.cover.lp_bound {
                settings.cover.lp_max_iterations
            } else {
                // The shares alone (no ascent): Theorem 4's multipliers.
                0
            };
            let limit = settings
                .cover
                .lp_time_limit_s
                .min(super::remaining_s(start, settings.cover.time_limit_s));
            let u = cover::lagrangian_multipliers(&inst, chosen.len(), iterations, limit);
            let value: f64 = feasible_over_all(points, &s_idx, &u, &poles, &generators, eps)
                .iter()
                .sum();
            res.count = chosen.len();
            res.chosen = chosen;
            res.lower_bound =
                cover::ceil_bound(value, settings.cover.bound_tolerance).min(res.count);
            res.optimal = res.lower_bound == res.count;
            res.overhead_bounds = cover::OverheadBounds {
                lp: Some(res.count - res.lower_bound),
                thm3: None,
                thm4: None,
            };
            return Ok(Some((res, stats)));
        }
        if new.is_empty() {
            if with_bounds {
                stats.final_points = m as usize;
                return Ok(Some((res, stats)));
            }
            with_bounds = true;
            continue;
        }
        let found = found_balls(&new);
        for &q in &new {
            in_s[q as usize] = true;
        }
        let mut touched = Vec::new();
        for (&q, balls) in new.iter().zip(&found) {
            for &b in balls {
                if !active[b as usize] {
                    continue;
                }
                let l = &mut lists[b as usize];
                if l.last().is_some_and(|&last| last > q) && !unsorted[b as usize] {
                    unsorted[b as usize] = true;
                    touched.push(b);
                }
                l.push(q);
            }
        }
        for b in touched {
            unsorted[b as usize] = false;
            lists[b as usize].sort_unstable();
        }
    }
}

/// The pure greedy cover of `points` by the candidates `c` (the paper's
/// Greedy column: the ball holding the most uncovered points first, the
/// lowest index among equals), without the incidence matrix: each ball's
/// uncovered points are recounted by a range query when it reaches the top
/// of a heap of upper bounds (lazy evaluation; counts only fall, so a
/// recount equal to its bound is the true maximum), in a kd-tree that
/// keeps the live count of each node (`KdTree::live`). The same balls as
/// [`cover::greedy`] on the whole instance, in memory linear in the
/// points and balls, for the instances the rounds solve without it.
/// Sorted indices into `c.balls`.
///
/// ```
/// use ballcover::{candidates::candidates, cover, mesh::ValidMesh, pipeline, shapes, Settings};
/// let s = Settings::default();
/// let mesh = ValidMesh::new(shapes::torus(2.0, 0.5, 24, 12), &s).unwrap();
/// let c = candidates(&mesh, &s).unwrap();
/// let (inst, _) = pipeline::cover_instance(&mesh, &c, s.target).unwrap();
/// let g = pipeline::rounds::streaming_greedy(&mesh.mesh().positions, &c);
/// assert_eq!(g, cover::greedy(&inst));
/// ```
pub fn streaming_greedy(points: &[Point3], c: &Candidates) -> Vec<u32> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let eps = c.stats.eps;
    let (poles, generators) = c.pole_balls();
    let tree = KdTree::new(points);
    let mut live = tree.live();
    // A ball's points by the incidence's rule: those within the grown
    // radius (counted in the tree, which skips covered subtrees) and its
    // generators beyond it (made once: mostly none, as a generator lies on
    // the pole's sphere).
    let beyond: Vec<Vec<u32>> = poles
        .par_iter()
        .zip(&generators)
        .map(|(&ball, g)| {
            let r2 = grown_r2(ball, eps);
            let mut g: Vec<u32> = g
                .iter()
                .copied()
                .filter(|&q| r2.is_none_or(|r2| dist2(points[q as usize], ball.center) > r2))
                .collect();
            g.sort_unstable();
            g.dedup();
            g
        })
        .collect();
    let count = |b: usize, live: &crate::geom::kdtree::Live| -> u32 {
        let ball = poles[b];
        let within =
            grown_r2(ball, eps).map_or(0, |r2| tree.count_live_within(live, ball.center, r2));
        (within + beyond[b].iter().filter(|&&q| live.is_alive(q)).count()) as u32
    };
    let first: Vec<u32> = (0..poles.len())
        .into_par_iter()
        .map(|b| count(b, &live))
        .collect();
    let mut heap: BinaryHeap<(u32, Reverse<u32>)> = first
        .iter()
        .enumerate()
        .filter(|e| *e.1 > 0)
        .map(|(b, &n)| (n, Reverse(b as u32)))
        .collect();
    let mut left = points.len();
    let mut chosen = Vec::new();
    let mut out = Vec::new();
    while left > 0 {
        let Some((n, Reverse(b))) = heap.pop() else {
            break;
        };
        let now = count(b as usize, &live);
        if now == n {
            chosen.push(b);
            out.clear();
            let ball = poles[b as usize];
            if let Some(r2) = grown_r2(ball, eps) {
                tree.within(ball.center, r2, &mut out);
            }
            out.extend(&beyond[b as usize]);
            for &q in &out {
                if live.is_alive(q) {
                    tree.kill(&mut live, q);
                    left -= 1;
                }
            }
        } else if now > 0 {
            heap.push((now, Reverse(b)));
        }
    }
    chosen.sort_unstable();
    chosen
}

/// Balls that cover the points whose holders are `found` (each point's
/// balls, by index): greedily, the ball holding most of the points not yet
/// covered first (the lowest index among equals). Sorted.
fn patch(new: &[u32], found: &[Vec<u32>]) -> Vec<u32> {
    let mut holders: std::collections::BTreeMap<u32, Vec<usize>> = Default::default();
    for (k, balls) in found.iter().enumerate() {
        for &b in balls {
            holders.entry(b).or_default().push(k);
        }
    }
    let mut done = vec![false; new.len()];
    let mut left = new.len();
    let mut out = Vec::new();
    while left > 0 {
        let Some((&b, _)) = holders
            .iter()
            .map(|(b, ks)| (b, ks.iter().filter(|&&k| !done[k]).count()))
            .max_by(|x, y| x.1.cmp(&y.1).then(y.0.cmp(x.0)))
            .filter(|&(_, c)| c > 0)
        else {
            break;
        };
        for &k in &holders[&b] {
            if !done[k] {
                done[k] = true;
                left -= 1;
            }
        }
        holders.remove(&b);
        out.push(b);
    }
    out.sort_unstable();
    out
}

/// Multipliers `u >= 0` on the points `s_idx` (a subset of `points`;
/// `u[k]` belongs to `points[s_idx[k]]`) made dual feasible over every one
/// of the balls `poles` (grown by `eps`, with their `generators`): their
/// sum is then a lower bound, before rounding, on the fewest of the balls
/// that cover `points`, however `u` was found.
///
/// Each ball's
/// load `sum_{p in b} u_p` (over the points of `s_idx` it holds, by the
/// incidence's rule) is computed in one pass over the balls, and each
/// `u_p` divided by the largest load of a ball holding it (when above 1).
/// Every ball then holds at most 1, so `sum_p u_p` bounds the LP over the
/// subset from below, hence the optimum over the subset and so over all
/// points. One range query per ball, over the points with a positive
/// multiplier only; nothing of size nonzeros is kept.
pub fn feasible_over_all(
    points: &[Point3],
    s_idx: &[u32],
    u: &[f64],
    poles: &[Ball],
    generators: &[Vec<u32>],
    eps: f64,
) -> Vec<f64> {
    use std::sync::atomic::{AtomicU64, Ordering};
    // Only the points with a positive multiplier load a ball (a zero, or
    // anything not a finite positive number, is taken as zero): the tree
    // and the queries are over them alone.
    let positive: Vec<u32> = (0..s_idx.len() as u32)
        .filter(|&k| u[k as usize] > 0.0 && u[k as usize].is_finite())
        .collect();
    let mut local = vec![u32::MAX; points.len()];
    for (j, &k) in positive.iter().enumerate() {
        local[s_idx[k as usize] as usize] = j as u32;
    }
    let pos_pts: Vec<Point3> = positive
        .iter()
        .map(|&k| points[s_idx[k as usize] as usize])
        .collect();
    let w: Vec<f64> = positive.iter().map(|&k| u[k as usize]).collect();
    let tree = KdTree::new(&pos_pts);
    let held = |b: usize, l: &mut Vec<u32>| {
        l.clear();
        let ball = poles[b];
        if let Some(r2) = grown_r2(ball, eps) {
            tree.within(ball.center, r2, l);
        }
        l.extend(
            generators[b]
                .iter()
                .map(|&q| local[q as usize])
                .filter(|&j| j != u32::MAX),
        );
        l.sort_unstable();
        l.dedup();
    };
    // The largest load over the balls holding each point, as the bits of
    // a non-negative f64 (which order as the values do).
    let most: Vec<AtomicU64> = (0..positive.len()).map(|_| AtomicU64::new(0)).collect();
    (0..poles.len())
        .into_par_iter()
        .for_each_init(Vec::new, |l, b| {
            held(b, l);
            let load: f64 = l.iter().map(|&j| w[j as usize]).sum();
            if load > 1.0 {
                for &j in l.iter() {
                    most[j as usize].fetch_max(load.to_bits(), Ordering::Relaxed);
                }
            }
        });
    let mut out = vec![0.0; s_idx.len()];
    for (j, &k) in positive.iter().enumerate() {
        out[k as usize] = w[j] / f64::from_bits(most[j].load(Ordering::Relaxed)).max(1.0);
    }
    out
}

/// Which of the points the balls `chosen` of `poles` (grown by `eps`) hold,
/// by the incidence's own rule.
fn covered_by(
    tree: &KdTree,
    n: usize,
    poles: &[Ball],
    generators: &[Vec<u32>],
    eps: f64,
    chosen: &[u32],
    out: &mut Vec<u32>,
) -> Vec<bool> {
    let mut covered = vec![false; n];
    for &b in chosen {
        let ball = poles[b as usize];
        out.clear();
        if let Some(r2) = grown_r2(ball, eps) {
            tree.within(ball.center, r2, out);
        }
        for &q in out.iter().chain(&generators[b as usize]) {
            covered[q as usize] = true;
        }
    }
    covered
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::candidates::candidates;
    use crate::mesh::ValidMesh;
    use crate::settings::{Offset, RoundSettings};

    /// The rounds' result `res` covers every point by the incidence's rule,
    /// its bound is at most its count and the one-shot count `full`, and
    /// the one-shot bound at most its count (both bound one optimum).
    fn assert_covers_and_bounds(
        pts: &[Point3],
        c: &Candidates,
        res: &CoverResult,
        full: &CoverResult,
    ) {
        let (poles, gens) = c.pole_balls();
        let tree = KdTree::new(pts);
        let eps = c.stats.eps;
        let cov = covered_by(
            &tree,
            pts.len(),
            &poles,
            &gens,
            eps,
            &res.chosen,
            &mut Vec::new(),
        );
        assert!(cov.iter().all(|&b| b));
        assert!(res.lower_bound <= res.count);
        assert!(
            res.lower_bound <= full.count,
            "{} > {}",
            res.lower_bound,
            full.count
        );
        assert!(full.lower_bound <= res.count);
    }

    /// The rounds' balls cover every vertex, and their lower bound is at
    /// most the count of the one-shot solve over all points (both bound the
    /// same optimum from below).
    #[test]
    fn rounds_cover_every_point_and_bound_the_optimum() {
        let settings = Settings {
            offset: Offset::Percent(20.0),
            rounds: RoundSettings {
                cell_of_offset: 0.5,
                max_fraction: 1.0,
                ..RoundSettings::default()
            },
            ..Settings::default()
        };
        let mesh = ValidMesh::new(crate::shapes::torus(2.0, 0.5, 48, 24), &settings).unwrap();
        let c = candidates(&mesh, &settings).unwrap();
        let pts = &mesh.mesh().positions;
        let first = first_round(pts, &c, &settings).unwrap();
        assert!(first.iter().filter(|&&b| b).count() < pts.len() / 2);
        let (res, stats) = solve_by_rounds(pts, &c, &settings, first).unwrap().unwrap();
        assert!(stats.rounds >= 2 && stats.final_points < pts.len());
        let (inst, _) = super::super::cover_instance(&mesh, &c, settings.target).unwrap();
        let full = cover::solve(&inst, &settings.cover);
        assert_covers_and_bounds(pts, &c, &res, &full);
    }

    /// Over representative candidates (always thinned, coarse cells, the
    /// grids made coarser to their limit), stopping after one round (the
    /// patch covers what it leaves) or after eight: fewer balls take part,
    /// the balls still cover every vertex, and the bound, proven over every
    /// candidate, is at most the one-shot solve's count over all of them;
    /// the one-shot bound is at most the rounds' count. Deterministic.
    #[test]
    fn rounds_over_representatives_cover_every_point_and_bound_the_optimum() {
        let mut settings = Settings {
            offset: Offset::Percent(20.0),
            rounds: RoundSettings {
                cell_of_offset: 0.5,
                max_fraction: 1.0,
                thin_candidates_nonzeros: 0.0,
                candidate_cell_of_offset: 0.25,
                ..RoundSettings::default()
            },
            ..Settings::default()
        };
        let mesh = ValidMesh::new(crate::shapes::torus(2.0, 0.5, 48, 24), &settings).unwrap();
        let c = candidates(&mesh, &settings).unwrap();
        let pts = &mesh.mesh().positions;
        let (inst, _) = super::super::cover_instance(&mesh, &c, settings.target).unwrap();
        let full = cover::solve(&inst, &settings.cover);
        let mut patched = 0;
        for max_rounds in [1, 8] {
            settings.rounds.max_rounds = max_rounds;
            let first = first_round(pts, &c, &settings).unwrap();
            let (res, stats) = solve_by_rounds(pts, &c, &settings, first.clone())
                .unwrap()
                .unwrap();
            let used = stats.candidates.unwrap();
            assert!(used < c.balls.len() / 2, "{used} of {}", c.balls.len());
            assert!(stats.rounds <= max_rounds);
            patched += stats.patched;
            assert_covers_and_bounds(pts, &c, &res, &full);
            assert_eq!(res.count, res.chosen.len());
            assert!(res.lower_bound >= 1);
            assert_eq!(res.overhead_bounds.thm3, None);
            let again = solve_by_rounds(pts, &c, &settings, first).unwrap().unwrap();
            assert_eq!(again.0.chosen, res.chosen);
            assert_eq!(again.0.lower_bound, res.lower_bound);
        }
        // The coarse grids leave slivers: the patch runs.
        assert!(patched > 0);
    }

    /// The repaired multipliers hold at most 1 in every ball, by a brute
    /// force over the pairs with the incidence's rule, for random
    /// multipliers on a random subset of the points; and the repair
    /// changes nothing that is feasible already (all zero but one point).
    #[test]
    fn multipliers_made_feasible_over_all_balls_hold_at_most_one_in_each() {
        let settings = Settings {
            offset: Offset::Percent(10.0),
            ..Settings::default()
        };
        let mesh = ValidMesh::new(crate::shapes::torus(2.0, 0.5, 24, 12), &settings).unwrap();
        let c = candidates(&mesh, &settings).unwrap();
        let pts = &mesh.mesh().positions;
        let (poles, gens) = c.pole_balls();
        let eps = c.stats.eps;
        let mut rng = crate::geom::TestRng(7);
        let mut next = || rng.unit();
        for _ in 0..5 {
            let s_idx: Vec<u32> = (0..pts.len() as u32).filter(|_| next() < 0.4).collect();
            let u: Vec<f64> = s_idx.iter().map(|_| 2.0 * next()).collect();
            let v = feasible_over_all(pts, &s_idx, &u, &poles, &gens, eps);
            assert!(v.iter().zip(&u).all(|(&a, &b)| a >= 0.0 && a <= b));
            for (b, ball) in poles.iter().enumerate() {
                let r = ball.radius + eps;
                let load: f64 = s_idx
                    .iter()
                    .zip(&v)
                    .filter(|&(&q, _)| {
                        gens[b].contains(&q)
                            || crate::geom::dist2(pts[q as usize], ball.center) <= r * r
                    })
                    .map(|(_, &x)| x)
                    .sum();
                assert!(load <= 1.0 + 1e-12, "ball {b} holds {load}");
            }
            let mut one = vec![0.0; s_idx.len()];
            one[0] = 1.0;
            assert_eq!(
                feasible_over_all(pts, &s_idx, &one, &poles, &gens, eps),
                one
            );
        }
    }

    #[test]
    fn representatives_keep_the_largest_ball_of_each_cell() {
        let ball = |x: f64, r: f64| Ball {
            center: [x, 0.0, 0.0],
            radius: r,
        };
        let poles = [
            ball(0.1, 1.0),
            ball(0.2, 2.0),
            ball(0.3, 2.0),
            ball(1.5, 0.5),
            ball(f64::NAN, 9.0),
        ];
        assert_eq!(representatives(&poles, 1.0), vec![1, 3]);
    }

    #[test]
    fn thinning_keeps_the_first_point_of_each_cell() {
        let pts = [
            [0.1, 0.1, 0.1],
            [0.2, 0.2, 0.2],
            [1.5, 0.0, 0.0],
            [-0.1, 0.0, 0.0],
        ];
        assert_eq!(thinned(&pts, 1.0), vec![true, false, true, true]);
    }
}
