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
use crate::cover::{self, CoverError, CoverResult};
use crate::geom::kdtree::KdTree;
use crate::geom::{Ball, Point3};
use crate::settings::Settings;
use rayon::prelude::*;

use super::PipelineError;

/// What the rounds did.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RoundStats {
    /// Set covers solved (the last with the lower bounds).
    pub rounds: usize,
    /// Points of the first round (the thinned subset).
    pub first_points: usize,
    /// Points of the last round (the instance the bounds were proven on).
    pub final_points: usize,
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

/// The first round's points when rounds pay (`Settings::rounds`): the
/// thinned subset, if it holds at most `max_fraction` of the points.
pub fn first_round(points: &[Point3], eps: f64, settings: &Settings) -> Option<Vec<bool>> {
    let r = &settings.rounds;
    let cell = r.cell_of_offset * eps;
    if !(cell > 0.0 && cell.is_finite()) || points.is_empty() {
        return None;
    }
    let s = thinned(points, cell);
    let n = s.iter().filter(|&&b| b).count();
    (n as f64 <= r.max_fraction * points.len() as f64).then_some(s)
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
    let first_idx: Vec<u32> = (0..n as u32).filter(|&i| in_s[i as usize]).collect();
    let first_pts: Vec<Point3> = first_idx.iter().map(|&i| points[i as usize]).collect();
    let sub_tree = KdTree::new(&first_pts);
    let mut lists: Vec<Vec<u32>> = poles
        .par_iter()
        .zip(&generators)
        .map(|(ball, g)| {
            let mut l = Vec::new();
            let r = ball.radius + eps;
            if r.is_finite() && r >= 0.0 {
                sub_tree.within(ball.center, r * r, &mut l);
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
    let centres: Vec<Point3> = poles.iter().map(|b| b.center).collect();
    let centre_tree = KdTree::new(&centres);
    let reach = poles
        .iter()
        .map(|b| b.radius + eps)
        .filter(|r| r.is_finite())
        .fold(0.0, f64::max);
    // Which balls list each point as a generator (for the new points).
    let mut gen_of: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (b, g) in generators.iter().enumerate() {
        for &q in g {
            gen_of[q as usize].push(b as u32);
        }
    }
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
        // Numbering in index order keeps every list sorted.
        let mut off = Vec::with_capacity(lists.len() + 1);
        off.push(0u32);
        let mut idx = Vec::with_capacity(lists.iter().map(Vec::len).sum());
        for l in &lists {
            idx.extend(l.iter().map(|&q| local[q as usize]));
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
        let res = cover::solve(&inst, &cs);
        let covered = covered_by(&tree, n, &poles, &generators, eps, &res.chosen, &mut out);
        let new: Vec<u32> = (0..n as u32).filter(|&i| !covered[i as usize]).collect();
        if new.iter().any(|&q| in_s[q as usize]) {
            return Ok(None);
        }
        if new.is_empty() {
            if with_bounds {
                stats.final_points = m as usize;
                return Ok(Some((res, stats)));
            }
            with_bounds = true;
            continue;
        }
        // The balls holding each new point, by the same rule.
        let found: Vec<Vec<u32>> = new
            .par_iter()
            .map(|&q| {
                let p = points[q as usize];
                let mut near = Vec::new();
                centre_tree.within(p, reach * reach, &mut near);
                near.retain(|&b| {
                    let ball = poles[b as usize];
                    let r = ball.radius + eps;
                    r.is_finite() && r >= 0.0 && crate::geom::dist2(p, ball.center) <= r * r
                });
                near.extend_from_slice(&gen_of[q as usize]);
                near.sort_unstable();
                near.dedup();
                near
            })
            .collect();
        let mut touched = Vec::new();
        for (&q, balls) in new.iter().zip(&found) {
            in_s[q as usize] = true;
            for &b in balls {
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
        let r = ball.radius + eps;
        out.clear();
        if r.is_finite() && r >= 0.0 {
            tree.within(ball.center, r * r, out);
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
            },
            ..Settings::default()
        };
        let mesh = ValidMesh::new(crate::shapes::torus(2.0, 0.5, 48, 24), &settings).unwrap();
        let c = candidates(&mesh, &settings).unwrap();
        let pts = &mesh.mesh().positions;
        let first = first_round(pts, c.stats.eps, &settings).unwrap();
        assert!(first.iter().filter(|&&b| b).count() < pts.len() / 2);
        let (res, stats) = solve_by_rounds(pts, &c, &settings, first).unwrap().unwrap();
        assert!(stats.rounds >= 2 && stats.final_points < pts.len());
        let (poles, gens) = c.pole_balls();
        let tree = KdTree::new(pts);
        let cov = covered_by(
            &tree,
            pts.len(),
            &poles,
            &gens,
            c.stats.eps,
            &res.chosen,
            &mut Vec::new(),
        );
        assert!(cov.iter().all(|&b| b));
        assert!(res.lower_bound <= res.count);
        let (inst, _) = super::super::cover_instance(&mesh, &c, settings.target).unwrap();
        let full = cover::solve(&inst, &settings.cover);
        assert!(res.lower_bound <= full.count);
        assert!(full.lower_bound <= res.count);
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
