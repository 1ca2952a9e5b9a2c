//! Exact branch and bound for small components (step 3 of Figure 2).
//!
//! Points and balls are bitsets. A node branches on the uncovered point with
//! the fewest allowed balls, over those balls (most newly covered first);
//! after a branch on ball `b` returns, `b` is forbidden in the later
//! siblings, so no cover is enumerated twice. A node is pruned when
//! `chosen + lower bound >= best`, with the lower bound the larger of
//! * a packing bound: uncovered points no two of which share an allowed
//!   ball each need their own ball;
//! * the share bound of Theorem 4 on the node: `ceil(sum over uncovered p of
//!   1 / max |b ∩ uncovered|)` over allowed balls `b` containing `p`;
//! * the Lagrangian bound of the node, `L(u)` restricted to the uncovered
//!   points and allowed balls, with the multipliers `u` of a subgradient
//!   ascent at the root ([`CoverSettings::exact_lp_iterations`] steps).
//!
//! The incumbent starts as the greedy cover. Node and time limits end the
//! search early with the incumbent and `proven == false`.

use std::time::Instant;

use super::bounds::{ceil_bound, shares, subgradient};
use super::deadline::Deadline;
use super::greedy::greedy_sub;
use super::instance::Instance;
use super::reduce::{reduce_sub, ReductionStats};
use super::settings::CoverSettings;
use super::sub::Sub;

/// Outcome of branch and bound on one subproblem (local ball indices).
#[derive(Clone, Debug)]
pub(crate) struct Bnb {
    pub chosen: Vec<u32>,
    pub proven: bool,
    /// A valid lower bound on the subproblem's optimum.
    pub lower: usize,
    pub nodes: u64,
}

struct Search<'a> {
    s: &'a Sub<'a>,
    w: usize,
    bits: Vec<u64>,
    allowed: Vec<bool>,
    chosen: Vec<u32>,
    best: Vec<u32>,
    /// Only covers with fewer balls than this are of interest (the
    /// incumbent's size, or less when the caller knows a better cover).
    cap: usize,
    nodes: u64,
    limit: u64,
    deadline: Deadline,
    aborted: bool,
    tol: f64,
    /// Root Lagrangian multipliers per local point (empty: not used).
    u: Vec<f64>,
    /// Reduced costs at the last bound computation, per local ball.
    rc: Vec<f64>,
    /// `L(u)` at the last bound computation.
    lagr: f64,
    // scratch
    cnt: Vec<u32>,
    used: Vec<u32>,
    stamp: u32,
}

impl Search<'_> {
    fn ball_bits(&self, b: usize) -> &[u64] {
        &self.bits[b * self.w..(b + 1) * self.w]
    }

    /// Lower bound for covering `unc` with allowed balls; `None` if some
    /// uncovered point has no allowed ball. Also returns the branching point.
    fn bound(&mut self, unc: &[u64]) -> Option<(usize, usize)> {
        let s = self.s;
        let mut pts: Vec<(u32, u32)> = Vec::new();
        for (wi, &word) in unc.iter().enumerate() {
            let mut x = word;
            while x != 0 {
                let p = wi * 64 + x.trailing_zeros() as usize;
                x &= x - 1;
                let d = s
                    .point(p)
                    .iter()
                    .filter(|&&b| self.allowed[b as usize])
                    .count();
                if d == 0 {
                    return None;
                }
                pts.push((d as u32, p as u32));
            }
        }
        pts.sort_unstable();
        for b in 0..s.nb() {
            self.cnt[b] = if self.allowed[b] {
                self.ball_bits(b)
                    .iter()
                    .zip(unc)
                    .map(|(a, u)| (a & u).count_ones())
                    .sum()
            } else {
                0
            };
        }
        self.stamp += 1;
        let stamp = self.stamp;
        let mut packing = 0;
        let mut share = 0.0;
        for &(_, p) in &pts {
            let balls = s.point(p as usize);
            let mut m = 0;
            let mut free = true;
            for &b in balls {
                if self.allowed[b as usize] {
                    m = m.max(self.cnt[b as usize]);
                    free &= self.used[b as usize] != stamp;
                }
            }
            share += 1.0 / m as f64;
            if free {
                packing += 1;
                for &b in balls {
                    self.used[b as usize] = stamp;
                }
            }
        }
        let mut lb = packing.max((share - self.tol).ceil().max(0.0) as usize);
        if !self.u.is_empty() {
            // Lagrangian bound of the node with the root's multipliers:
            // valid for any u >= 0 (see the bounds module).
            let mut l: f64 = pts.iter().map(|&(_, p)| self.u[p as usize]).sum();
            for b in 0..s.nb() {
                if self.allowed[b] && self.cnt[b] > 0 {
                    let r = 1.0
                        - s.ball(b)
                            .iter()
                            .filter(|&&p| unc[p as usize / 64] >> (p % 64) & 1 == 1)
                            .map(|&p| self.u[p as usize])
                            .sum::<f64>();
                    self.rc[b] = r;
                    if r < 0.0 {
                        l += r;
                    }
                }
            }
            self.lagr = l;
            lb = lb.max(ceil_bound(l, self.tol));
        }
        Some((lb, pts[0].1 as usize))
    }

    fn node(&mut self, unc: &[u64]) {
        if unc.iter().all(|&x| x == 0) {
            if self.chosen.len() < self.cap {
                self.best = self.chosen.clone();
                self.cap = self.best.len();
            }
            return;
        }
        if self.chosen.len() + 1 >= self.cap {
            return;
        }
        self.nodes += 1;
        if self.nodes > self.limit || (self.nodes % 256 == 0 && self.deadline.passed()) {
            self.aborted = true;
            return;
        }
        let Some((lb, p)) = self.bound(unc) else {
            return;
        };
        if self.chosen.len() + lb >= self.cap {
            return;
        }
        // Children: the allowed balls of `p`, each with the bound of the
        // covers that contain it (`L + max(0, reduced cost)`, see below),
        // most promising first.
        let lagr = self.lagr;
        let use_u = !self.u.is_empty();
        let mut kids: Vec<(f64, u32, u32)> = self
            .s
            .point(p)
            .iter()
            .filter(|&&b| self.allowed[b as usize])
            .map(|&b| {
                let rc = if use_u { self.rc[b as usize] } else { 0.0 };
                (rc, u32::MAX - self.cnt[b as usize], b)
            })
            .collect();
        kids.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut next = vec![0u64; self.w];
        for &(rc, _, b) in &kids {
            // Reduced-cost test: a cover of the node containing `b` has at
            // least `L(u) + max(0, rc_b)` balls (the Lagrangian with `x_b`
            // fixed to 1), so `b` cannot lead to a better cover here, nor in
            // a later sibling (whose covers are covers of this node).
            if use_u && self.chosen.len() + ceil_bound(lagr + rc.max(0.0), self.tol) >= self.cap {
                self.allowed[b as usize] = false;
                continue;
            }
            let bits = self.ball_bits(b as usize);
            for i in 0..self.w {
                next[i] = unc[i] & !bits[i];
            }
            self.chosen.push(b);
            self.node(&next);
            self.chosen.pop();
            self.allowed[b as usize] = false;
            if self.aborted {
                break;
            }
        }
        for &(_, _, b) in &kids {
            self.allowed[b as usize] = true;
        }
    }
}

/// Branch and bound on `s`. Never fails: on a limit, returns the incumbent
/// (at least as good as greedy) with `proven == false`.
pub(crate) fn bnb(
    s: &Sub,
    node_limit: u64,
    deadline: Deadline,
    tol: f64,
    lp_iterations: usize,
) -> Bnb {
    bnb_below(s, node_limit, deadline, tol, lp_iterations, usize::MAX)
}

/// [`bnb`] for covers of fewer than `cap` balls only: the search prunes at
/// `min(cap, greedy)`. The result is the best cover found; when no cover
/// below `cap` exists (or none was found within the limits) it is the
/// greedy cover, which may have `cap` balls or more. With `proven`, the
/// result is optimal, or no cover of fewer than `cap` balls exists.
pub(crate) fn bnb_below(
    s: &Sub,
    node_limit: u64,
    deadline: Deadline,
    tol: f64,
    lp_iterations: usize,
    cap: usize,
) -> Bnb {
    let w = s.np().div_ceil(64);
    let mut bits = vec![0u64; s.nb() * w];
    for b in 0..s.nb() {
        for &p in s.ball(b) {
            bits[b * w + p as usize / 64] |= 1u64 << (p % 64);
        }
    }
    let mut unc = vec![0u64; w];
    for p in 0..s.np() {
        unc[p / 64] |= 1u64 << (p % 64);
    }
    let best = greedy_sub(s);
    let mut search = Search {
        s,
        w,
        bits,
        allowed: vec![true; s.nb()],
        chosen: Vec::new(),
        cap: cap.min(best.len()),
        best,
        nodes: 0,
        limit: node_limit,
        deadline,
        aborted: false,
        tol,
        u: Vec::new(),
        rc: vec![0.0; s.nb()],
        lagr: 0.0,
        cnt: vec![0; s.nb()],
        used: vec![0; s.nb()],
        stamp: 0,
    };
    let mut root_lb = if s.np() == 0 {
        0
    } else {
        search.bound(&unc).map_or(0, |(lb, _)| lb)
    };
    if root_lb < search.cap && lp_iterations > 0 {
        let mut u = shares(s);
        let l = subgradient(s, &mut u, search.cap as f64, lp_iterations, deadline, None);
        root_lb = root_lb.max(ceil_bound(l, tol));
        search.u = u;
    }
    search.node(&unc);
    let mut best = search.best;
    best.sort_unstable();
    let proven = !search.aborted;
    Bnb {
        lower: if proven && best.len() <= cap {
            best.len()
        } else if proven {
            // No cover below `cap`: the optimum is at least `cap`.
            root_lb.max(cap).min(best.len())
        } else {
            root_lb.min(best.len())
        },
        chosen: best,
        proven,
        nodes: search.nodes,
    }
}

/// Outcome of [`solve_exact`].
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct ExactResult {
    /// Chosen balls, sorted.
    pub chosen: Vec<u32>,
    /// `chosen.len()`.
    pub count: usize,
    /// Whether optimality was proven (no limit hit).
    pub proven: bool,
    /// A valid lower bound on the optimum (`count` when proven).
    pub lower_bound: usize,
    /// Branch-and-bound nodes, over all components.
    pub nodes: u64,
}

/// Exact solution of a whole instance: reductions, components, then branch
/// and bound on every component regardless of size, with
/// [`CoverSettings::solve_exact_node_limit`] per component and
/// [`CoverSettings::time_limit_s`] overall. Meant for small instances and
/// tests; on a limit the result is feasible but not proven.
///
/// # Example
/// ```
/// use ballcover::cover::{solve_exact, CoverSettings, Instance};
/// let inst = Instance::from_ball_lists(4, &[vec![0, 1], vec![1, 2], vec![2, 3], vec![0, 3]])
///     .unwrap();
/// let r = solve_exact(&inst, &CoverSettings::default());
/// assert_eq!((r.count, r.proven), (2, true));
/// ```
pub fn solve_exact(inst: &Instance, settings: &CoverSettings) -> ExactResult {
    let deadline = Deadline::after(Instant::now(), settings.time_limit_s);
    let mut chosen = Vec::new();
    let mut stats = ReductionStats::default();
    let s = reduce_sub(Sub::from_instance(inst), &mut chosen, &mut stats, None);
    let mut proven = true;
    let mut lower = chosen.len();
    let mut nodes = 0;
    for comp in s.split() {
        let r = bnb(
            &comp,
            settings.solve_exact_node_limit,
            deadline,
            settings.bound_tolerance,
            settings.exact_lp_iterations,
        );
        proven &= r.proven;
        lower += r.lower;
        nodes += r.nodes;
        chosen.extend(r.chosen.iter().map(|&b| comp.balls[b as usize]));
    }
    chosen.sort_unstable();
    ExactResult {
        count: chosen.len(),
        chosen,
        proven,
        lower_bound: lower,
        nodes,
    }
}
