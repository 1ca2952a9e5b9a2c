//! Large-neighbourhood search on a cover (the anytime mode): free the
//! chosen balls of a region and re-solve the region exactly.
//!
//! A *region* is a set `F` of chosen balls grown breadth first from a seed
//! (two chosen balls are neighbours when they share a point, or when a
//! candidate ball holds a point of each). The points that only balls of `F` cover are the region's
//! points `U`; every other point stays covered by a chosen ball outside `F`.
//! The candidates are all the balls of the instance restricted to `U`. That
//! subproblem is reduced, split, and solved by branch and bound for covers
//! of at most `|F|` balls ([`bnb_below`]); a cover of fewer balls replaces
//! `F` (an improvement), one of `|F|` different balls replaces it too (a
//! plateau move, which moves the search). The result is always a cover of
//! the whole instance: `U`'s points are covered by the new balls, the
//! others as before.
//!
//! The region size adapts: it grows by one after a run of neighbourhoods
//! that branch and bound settled within its node limit, shrinks after a
//! run where most hit it, and grows by two after a whole pass over the
//! seeds without a change; at the largest size such a pass that hit the
//! node limit quadruples it (up to 1024 times the setting). The search ends
//! at the deadline, the node budget, the lower bound, or after two passes
//! without a change at the largest size and node limit. Seeds are visited in an order
//! drawn by a fixed-seed generator, so a run that ends by its node budget
//! (or finds nothing more) is deterministic; a run ended by the deadline
//! depends on the machine's speed.

use super::deadline::Deadline;
use super::exact::bnb_below;
use super::instance::Instance;
use super::reduce::{reduce_sub, ReductionStats};
use super::sub::Sub;

/// What [`lns`] did.
#[derive(Clone, Debug, Default)]
pub(crate) struct LnsOutcome {
    /// The cover, sorted.
    pub chosen: Vec<u32>,
    /// Branch-and-bound nodes spent.
    pub nodes: u64,
    /// Neighbourhoods solved.
    pub neighbourhoods: usize,
    /// Neighbourhoods re-covered with fewer balls.
    pub improvements: usize,
    /// Whether the node budget ended the search.
    pub budget_hit: bool,
}

/// Limits of one [`lns`] run.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LnsLimits {
    /// Chosen balls freed per neighbourhood at the start.
    pub free_balls: usize,
    /// Node limit of one neighbourhood.
    pub node_limit: u64,
    /// Total nodes (0: none).
    pub node_budget: u64,
    /// Stop when the cover reaches this size (a proven lower bound).
    pub lower_bound: usize,
    /// Rounding tolerance of the branch and bound's bounds.
    pub tol: f64,
    /// Subgradient steps at the root of each branch and bound.
    pub lp_iterations: usize,
}

/// A small deterministic generator (SplitMix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self, n: usize) -> usize {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z % n.max(1) as u64) as usize
    }
}

/// The cover and, per point, the chosen balls containing it.
struct State<'a> {
    inst: &'a Instance,
    chosen: Vec<bool>,
    owners: Vec<Vec<u32>>,
    count: usize,
}

impl State<'_> {
    fn add(&mut self, b: u32) {
        debug_assert!(!self.chosen[b as usize]);
        self.chosen[b as usize] = true;
        self.count += 1;
        for &p in self.inst.ball_points(b as usize) {
            self.owners[p as usize].push(b);
        }
    }

    fn remove(&mut self, b: u32) {
        debug_assert!(self.chosen[b as usize]);
        self.chosen[b as usize] = false;
        self.count -= 1;
        for &p in self.inst.ball_points(b as usize) {
            let o = &mut self.owners[p as usize];
            if let Some(i) = o.iter().position(|&x| x == b) {
                o.swap_remove(i);
            }
        }
    }
}

/// Scratch marks with a generation counter.
struct Marks {
    stamp: Vec<u32>,
    val: Vec<u32>,
    now: u32,
}

impl Marks {
    fn new(n: usize) -> Marks {
        Marks {
            stamp: vec![0; n],
            val: vec![0; n],
            now: 0,
        }
    }

    fn clear(&mut self) {
        self.now += 1;
        if self.now == u32::MAX {
            self.stamp.iter_mut().for_each(|g| *g = 0);
            self.now = 1;
        }
    }

    fn get(&self, i: usize) -> Option<u32> {
        (self.stamp[i] == self.now).then(|| self.val[i])
    }

    fn set(&mut self, i: usize, v: u32) {
        self.stamp[i] = self.now;
        self.val[i] = v;
    }
}

/// Runs the search from the cover `chosen` until the deadline, the node
/// budget, the lower bound, or a whole pass over the seeds at the largest
/// region size without a change. `on_improve(count)` is called after each
/// improvement with the new cover size.
pub(crate) fn lns(
    inst: &Instance,
    chosen: &[u32],
    limits: LnsLimits,
    deadline: Deadline,
    on_improve: &mut dyn FnMut(usize),
) -> LnsOutcome {
    /// Neighbourhoods per adaptation of the region size.
    const ADAPT_EVERY: usize = 16;
    /// The region never frees more chosen balls than this.
    const MAX_FREE: usize = 40;
    let mut st = State {
        inst,
        chosen: vec![false; inst.num_balls()],
        owners: vec![Vec::new(); inst.num_points()],
        count: 0,
    };
    for &b in chosen {
        st.add(b);
    }
    let mut out = LnsOutcome::default();
    let mut rng = Rng(0x5EED_1234_ABCD_0001);
    let mut k = limits.free_balls.clamp(2, MAX_FREE);
    let (mut hard, mut easy) = (0usize, 0usize);
    let mut ball_mark = Marks::new(inst.num_balls());
    let mut point_mark = Marks::new(inst.num_points());
    let mut cand_mark = Marks::new(inst.num_balls());
    // Neighbourhoods since the last change or adaptation.
    let mut idle = 0usize;
    let mut node_limit = limits.node_limit;
    // Whether a neighbourhood of the current pass hit the node limit.
    let mut pass_aborted = false;
    loop {
        if st.count <= limits.lower_bound || deadline.passed() {
            break;
        }
        if limits.node_budget > 0 && out.nodes >= limits.node_budget {
            out.budget_hit = true;
            break;
        }
        let current: Vec<u32> = (0..inst.num_balls() as u32)
            .filter(|&b| st.chosen[b as usize])
            .collect();
        if idle > 2 * current.len() + ADAPT_EVERY && k >= MAX_FREE.min(st.count) {
            break;
        }
        let seed = current[rng.next(current.len())];
        // The region: breadth first from the seed. The neighbours of a
        // chosen ball are the chosen balls that share a point with it or
        // with one of the candidate balls through its points (a reduced
        // matrix has few shared points); closer ones (more such links)
        // first, ties in a random order.
        ball_mark.clear();
        let mut region = vec![seed];
        ball_mark.set(seed as usize, u32::MAX);
        let mut head = 0;
        while head < region.len() && region.len() < k {
            let b = region[head];
            head += 1;
            let mut nb: Vec<u32> = Vec::new();
            let link = |o: u32, nb: &mut Vec<u32>, ball_mark: &mut Marks| match ball_mark
                .get(o as usize)
            {
                None => {
                    ball_mark.set(o as usize, 1);
                    nb.push(o);
                }
                Some(u32::MAX) => {}
                Some(h) => ball_mark.set(o as usize, h + 1),
            };
            cand_mark.clear();
            for &p in inst.ball_points(b as usize) {
                for &o in &st.owners[p as usize] {
                    link(o, &mut nb, &mut ball_mark);
                }
                for &c in inst.point_balls(p as usize) {
                    if cand_mark.get(c as usize).is_some() {
                        continue;
                    }
                    cand_mark.set(c as usize, 0);
                    for &q in inst.ball_points(c as usize) {
                        for &o in &st.owners[q as usize] {
                            link(o, &mut nb, &mut ball_mark);
                        }
                    }
                }
            }
            nb.sort_unstable();
            let mut keyed: Vec<(std::cmp::Reverse<u32>, usize, u32)> = nb
                .iter()
                .map(|&o| {
                    let h = ball_mark.get(o as usize).unwrap_or(0);
                    (std::cmp::Reverse(h), rng.next(1 << 30), o)
                })
                .collect();
            keyed.sort_unstable();
            for (_, _, o) in keyed {
                if region.len() < k {
                    region.push(o);
                    ball_mark.set(o as usize, u32::MAX);
                } else {
                    // Not taken: unmark, so it counts as outside.
                    ball_mark.stamp[o as usize] = 0;
                }
            }
        }
        // The region's points: every owner in the region.
        point_mark.clear();
        let mut pts: Vec<u32> = Vec::new();
        for &b in &region {
            for &p in inst.ball_points(b as usize) {
                if point_mark.get(p as usize).is_some() {
                    continue;
                }
                if st.owners[p as usize]
                    .iter()
                    .all(|&o| ball_mark.get(o as usize) == Some(u32::MAX))
                {
                    point_mark.set(p as usize, pts.len() as u32);
                    pts.push(p);
                } else {
                    point_mark.set(p as usize, u32::MAX);
                }
            }
        }
        let kf = region.len();
        // Candidates restricted to the region's points.
        cand_mark.clear();
        let mut cands: Vec<u32> = Vec::new();
        for &p in &pts {
            for &c in inst.point_balls(p as usize) {
                if cand_mark.get(c as usize).is_none() {
                    cand_mark.set(c as usize, 0);
                    cands.push(c);
                }
            }
        }
        cands.sort_unstable();
        let lists: Vec<Vec<u32>> = cands
            .iter()
            .map(|&c| {
                inst.ball_points(c as usize)
                    .iter()
                    .filter_map(|&p| point_mark.get(p as usize).filter(|&v| v != u32::MAX))
                    .collect()
            })
            .collect();
        let Ok(local) = Instance::from_ball_lists(pts.len(), &lists) else {
            // Cannot happen: every region point is in some ball of the
            // region.
            idle += 1;
            continue;
        };
        let mut forced = Vec::new();
        let mut rs = ReductionStats::default();
        let s = reduce_sub(Sub::from_instance(&local), &mut forced, &mut rs, None);
        let mut new: Vec<u32> = forced.clone();
        let mut ok = new.len() <= kf;
        let mut aborted = false;
        let mut nodes_here = 0u64;
        if ok {
            let comps = s.split();
            let n_comps = comps.len();
            for (i, c) in comps.iter().enumerate() {
                // Each later component needs at least one ball.
                let left = (kf + 1).saturating_sub(new.len() + (n_comps - i - 1));
                if left == 0 {
                    ok = false;
                    break;
                }
                let r = bnb_below(
                    c,
                    node_limit.saturating_sub(nodes_here).max(1),
                    deadline,
                    limits.tol,
                    limits.lp_iterations,
                    left,
                );
                nodes_here += r.nodes;
                aborted |= !r.proven;
                if r.chosen.len() >= left {
                    ok = false;
                    break;
                }
                new.extend(r.chosen.iter().map(|&b| c.balls[b as usize]));
            }
        }
        out.nodes += nodes_here;
        out.neighbourhoods += 1;
        if aborted {
            hard += 1;
        } else {
            easy += 1;
        }
        let mut changed = false;
        if ok && new.len() <= kf {
            let mut new_global: Vec<u32> = new.iter().map(|&b| cands[b as usize]).collect();
            new_global.sort_unstable();
            let mut old = region.clone();
            old.sort_unstable();
            if new_global != old {
                for &b in &old {
                    st.remove(b);
                }
                for &b in &new_global {
                    st.add(b);
                }
                changed = true;
                if new_global.len() < kf {
                    out.improvements += 1;
                    on_improve(st.count);
                }
            }
        }
        if changed {
            idle = 0;
        } else {
            idle += 1;
        }
        // A whole pass over the seeds without a change: larger regions,
        // and at the largest, a larger node limit if the pass hit it.
        let largest = MAX_FREE.min(st.count);
        pass_aborted |= aborted;
        if idle > current.len() {
            if k < largest {
                k = (k + 2).min(largest);
                idle = 0;
            } else if pass_aborted && node_limit < limits.node_limit.saturating_mul(1 << 10) {
                node_limit = node_limit.saturating_mul(4);
                idle = 0;
            }
            pass_aborted = false;
        }
        if hard + easy >= ADAPT_EVERY {
            if hard * 2 > hard + easy {
                k = (k - 1).max(2);
            } else if hard * 8 < hard + easy {
                k = (k + 1).min(MAX_FREE);
            }
            hard = 0;
            easy = 0;
        }
    }
    out.chosen = (0..inst.num_balls() as u32)
        .filter(|&b| st.chosen[b as usize])
        .collect();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cover::verify;

    /// On random interval instances the search keeps a cover, never grows
    /// it, and a node budget makes it deterministic.
    #[test]
    fn keeps_a_cover_and_is_deterministic_with_a_node_budget() {
        let mut rng = crate::cover::Lcg(5);
        for _ in 0..40 {
            let (n, m, inst) = rng.intervals((30, 20), 200, 12);
            // A poor start: every singleton.
            let start: Vec<u32> = (m as u32..m as u32 + n).collect();
            let limits = LnsLimits {
                free_balls: 6,
                node_limit: 500,
                node_budget: 20_000,
                lower_bound: 0,
                tol: 1e-6,
                lp_iterations: 20,
            };
            let mut seen = Vec::new();
            let a = lns(&inst, &start, limits, Deadline::none(), &mut |c| {
                seen.push(c)
            });
            assert!(verify(&inst, &a.chosen).is_ok());
            assert!(a.chosen.len() <= start.len());
            assert!(seen.windows(2).all(|w| w[1] < w[0]), "{seen:?}");
            assert_eq!(seen.last().copied().unwrap_or(start.len()), a.chosen.len());
            let b = lns(&inst, &start, limits, Deadline::none(), &mut |_| {});
            assert_eq!(a.chosen, b.chosen);
        }
    }
}
