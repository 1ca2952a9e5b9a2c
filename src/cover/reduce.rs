//! The reduction rules of Section 3, applied until none fires:
//! 1. a point covered by exactly one ball forces that ball (the ball and
//!    every point it covers leave the matrix);
//! 2. a ball whose point set is contained in another ball's is removed
//!    (identical sets: the lowest index stays);
//! 3. a point whose ball set contains another point's ball set is removed
//!    (identical sets: the lowest index stays).
//!
//! Identical rows and columns are found by hashing the sorted lists and
//! sorting by (hash, list). Strict containment is tested only between
//! candidates that share an element: a superset of ball `b` must contain
//! the point of `b` with the fewest balls, so only that point's balls are
//! tested (symmetrically for points: only the points of the smallest ball).
//! Each test is a sorted-list inclusion with early exit. After identical
//! sets are merged, "strictly contained in some other set" is a strict
//! partial order, so the set removed by one pass (every non-maximal ball,
//! every non-minimal point) does not depend on the order of the tests: the
//! tests run in parallel and the result is deterministic.

use rayon::prelude::*;

use super::instance::Instance;
use super::sub::Sub;

/// How often each rule fired.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct ReductionStats {
    /// Balls forced by rule 1.
    pub forced: usize,
    /// Balls removed by rule 2 because another ball had the same set.
    pub identical_balls: usize,
    /// Balls removed by rule 2 because strictly contained in another.
    pub dominated_balls: usize,
    /// Points removed by rule 3 because another point had the same set.
    pub identical_points: usize,
    /// Points removed by rule 3 because their ball set strictly contains
    /// another point's.
    pub dominated_points: usize,
    /// Passes over all three rules.
    pub passes: usize,
}

impl ReductionStats {
    pub(crate) fn add(&mut self, o: &ReductionStats) {
        self.forced += o.forced;
        self.identical_balls += o.identical_balls;
        self.dominated_balls += o.dominated_balls;
        self.identical_points += o.identical_points;
        self.dominated_points += o.dominated_points;
        self.passes += o.passes;
    }
}

/// The outcome of [`reduce`]: forced balls and what is left of the matrix.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Reduction {
    /// Balls forced by rule 1, sorted.
    pub forced: Vec<u32>,
    /// Balls still in the reduced matrix, sorted.
    pub balls: Vec<u32>,
    /// Points still in the reduced matrix, sorted.
    pub points: Vec<u32>,
    /// How often each rule fired.
    pub stats: ReductionStats,
}

/// Applies the three reduction rules to `inst` until none fires.
///
/// An optimal cover of the reduced matrix plus `forced` is an optimal cover
/// of `inst`.
///
/// # Example
/// ```
/// use ballcover::cover::{reduce, Instance};
/// // Point 2 is only in ball 1: ball 1 is forced, it covers everything.
/// let inst = Instance::from_ball_lists(3, &[vec![0, 1], vec![0, 1, 2]]).unwrap();
/// let r = reduce(&inst);
/// assert_eq!(r.forced, vec![1]);
/// assert!(r.balls.is_empty() && r.points.is_empty());
/// ```
pub fn reduce(inst: &Instance) -> Reduction {
    let mut forced = Vec::new();
    let mut stats = ReductionStats::default();
    let s = reduce_sub(Sub::from_instance(inst), &mut forced, &mut stats);
    forced.sort_unstable();
    Reduction {
        forced,
        balls: s.balls,
        points: s.points,
        stats,
    }
}

/// Reduces `s` to a fixpoint, appending forced global ball indices.
pub(crate) fn reduce_sub(mut s: Sub, forced: &mut Vec<u32>, stats: &mut ReductionStats) -> Sub {
    loop {
        stats.passes += 1;
        let mut changed = false;
        // Rule 1.
        let mut force = vec![false; s.nb()];
        let mut any = false;
        for p in 0..s.np() {
            if s.point_len(p) == 1 {
                let b = s.point(p)[0] as usize;
                if !force[b] {
                    force[b] = true;
                    any = true;
                }
            }
        }
        if any {
            let mut keep_point = vec![true; s.np()];
            let mut keep_ball = vec![true; s.nb()];
            for b in 0..s.nb() {
                if force[b] {
                    keep_ball[b] = false;
                    forced.push(s.balls[b]);
                    stats.forced += 1;
                    for &p in s.ball(b) {
                        keep_point[p as usize] = false;
                    }
                }
            }
            s = s.restrict(&keep_ball, &keep_point);
            changed = true;
        }
        if s.is_empty() {
            return s;
        }
        // Rule 2.
        let (ident, dom) = removable(s.nb(), |b| s.ball(b), |p| s.point(p), |p| s.point_len(p), |b| s.ball_len(b), Direction::Superset);
        if ident + dom.1 > 0 {
            stats.identical_balls += ident;
            stats.dominated_balls += dom.1;
            s = s.restrict(&dom.0.iter().map(|r| !r).collect::<Vec<_>>(), &vec![true; s.np()]);
            changed = true;
        }
        // Rule 3.
        let (ident, dom) = removable(s.np(), |p| s.point(p), |b| s.ball(b), |b| s.ball_len(b), |p| s.point_len(p), Direction::Subset);
        if ident + dom.1 > 0 {
            stats.identical_points += ident;
            stats.dominated_points += dom.1;
            s = s.restrict(&vec![true; s.nb()], &dom.0.iter().map(|r| !r).collect::<Vec<_>>());
            changed = true;
        }
        if !changed || s.is_empty() {
            return s;
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Direction {
    /// Remove an element whose set is strictly contained in another's
    /// (balls, rule 2).
    Superset,
    /// Remove an element whose set strictly contains another's (points,
    /// rule 3).
    Subset,
}

fn hash_list(l: &[u32]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ l.len() as u64;
    for &x in l {
        h = (h ^ x as u64).wrapping_mul(0x1000_0000_01b3);
        h ^= h >> 29;
    }
    h
}

/// `small ⊆ big` for sorted lists.
#[inline]
pub(crate) fn is_subset(small: &[u32], big: &[u32]) -> bool {
    if small.len() > big.len() {
        return false;
    }
    let mut rest = big;
    for &x in small {
        let i = rest.partition_point(|&y| y < x);
        if i == rest.len() || rest[i] != x {
            return false;
        }
        rest = &rest[i + 1..];
    }
    true
}

/// Elements (rows of one side of the matrix) to remove under rule 2
/// (`Superset`: remove `e` if its set is inside another's) or rule 3
/// (`Subset`: remove `e` if its set contains another's). Returns the number
/// of identical duplicates, and the removal flags with the number of strict
/// removals.
fn removable<'a, F, G, H, L>(
    n: usize,
    list: F,
    other: G,
    other_len: H,
    len: L,
    dir: Direction,
) -> (usize, (Vec<bool>, usize))
where
    F: Fn(usize) -> &'a [u32] + Sync,
    G: Fn(usize) -> &'a [u32] + Sync,
    H: Fn(usize) -> usize + Sync,
    L: Fn(usize) -> usize + Sync,
{
    // Identical sets: keep the lowest index of each class.
    let hashes: Vec<u64> = (0..n).into_par_iter().map(|e| hash_list(list(e))).collect();
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.par_sort_unstable_by(|&a, &b| {
        hashes[a as usize]
            .cmp(&hashes[b as usize])
            .then_with(|| list(a as usize).cmp(list(b as usize)))
            .then(a.cmp(&b))
    });
    let mut removed = vec![false; n];
    let mut ident = 0;
    for w in order.windows(2) {
        let (a, b) = (w[0] as usize, w[1] as usize);
        if hashes[a] == hashes[b] && list(a) == list(b) {
            removed[b] = true;
            ident += 1;
        }
    }
    // Strict containment, among the class representatives.
    let strict: Vec<u32> = match dir {
        Direction::Superset => (0..n)
            .into_par_iter()
            .filter(|&e| {
                if removed[e] {
                    return false;
                }
                let l = list(e);
                let Some(&pivot) = l.iter().min_by_key(|&&x| (other_len(x as usize), x)) else {
                    return false;
                };
                other(pivot as usize).iter().any(|&c| {
                    let c = c as usize;
                    c != e && len(c) > l.len() && is_subset(l, list(c))
                })
            })
            .map(|e| e as u32)
            .collect(),
        Direction::Subset => {
            let hits: Vec<Vec<u32>> = (0..n)
                .into_par_iter()
                .map(|e| {
                    if removed[e] {
                        return Vec::new();
                    }
                    let l = list(e);
                    let Some(&pivot) = l.iter().min_by_key(|&&x| (other_len(x as usize), x))
                    else {
                        return Vec::new();
                    };
                    other(pivot as usize)
                        .iter()
                        .copied()
                        .filter(|&c| {
                            let c = c as usize;
                            c != e && !removed[c] && len(c) > l.len() && is_subset(l, list(c))
                        })
                        .collect()
                })
                .collect();
            hits.into_iter().flatten().collect()
        }
    };
    let mut dom = 0;
    for e in strict {
        if !removed[e as usize] {
            removed[e as usize] = true;
            dom += 1;
        }
    }
    (ident, (removed, dom))
}
