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
//! tested (symmetrically for points: only the points of the smallest ball),
//! and only those that are also in the lists of a few spread members.
//! Each test is a sorted-list inclusion with early exit. After identical
//! sets are merged, "strictly contained in some other set" is a strict
//! partial order, so the set removed by one pass (every non-maximal ball,
//! every non-minimal point) does not depend on the order of the tests: the
//! tests run in parallel batches and the result is deterministic.

use rayon::prelude::*;

use super::deadline::Deadline;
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
    let s = reduce_sub(Sub::from_instance(inst), &mut forced, &mut stats, None);
    forced.sort_unstable();
    Reduction {
        forced,
        balls: s.balls,
        points: s.points,
        stats,
    }
}

/// Which balls lost points and which points lost balls since the matrix
/// was last at a fixpoint of rules 2 and 3 (local indices). Only these can
/// newly be dominated (see [`reduce_sub`]).
pub(crate) type Dirty = (Vec<bool>, Vec<bool>);

/// Reduces `s` to a fixpoint, appending forced global ball indices.
///
/// `dirty = None` means everything is new. Otherwise the caller promises
/// that `s` was at a fixpoint except for the flagged elements. This is what
/// makes reducing again after a greedy pick cheap: with the tie-breaking
/// orders `key(ball) = (|ball|, -index)` (a ball is removed if some other
/// ball contains it and has a larger key) and `key(point) = (|point|,
/// index)` (a point is removed if its ball set contains that of a point
/// with a smaller key), sets only shrink, so a pair that is newly in
/// relation always has its smaller side flagged: a clean ball contained in
/// a shrunken ball was already contained in it before. Hence only flagged
/// balls are tested as the contained ball (rule 2) and only flagged points
/// as the contained point (rule 3).
pub(crate) fn reduce_sub<'a>(
    s: Sub<'a>,
    forced: &mut Vec<u32>,
    stats: &mut ReductionStats,
    dirty: Option<Dirty>,
) -> Sub<'a> {
    reduce_sub_until(s, forced, stats, dirty, Deadline::none())
}

/// [`reduce_sub`] that stops at `deadline`: elements not yet tested when
/// it passes are kept (keeping an element is always sound; the result is
/// then a valid instance, not a fixpoint, and later reductions of it with
/// dirty flags may miss relations, never find false ones).
pub(crate) fn reduce_sub_until<'a>(
    s: Sub<'a>,
    forced: &mut Vec<u32>,
    stats: &mut ReductionStats,
    dirty: Option<Dirty>,
    deadline: Deadline,
) -> Sub<'a> {
    let full = dirty.is_none();
    let (mut db, mut dp) = dirty.unwrap_or_else(|| (vec![true; s.nb()], vec![true; s.np()]));
    let mut s = s;
    let mut first = true;
    // One pass evaluates all three rules on the same matrix and then
    // compacts once. This is valid: a relation found by rule 2 or 3 on the
    // matrix of the pass still holds after the other rules removed rows or
    // columns (sets only shrink, a removed ball's set is inside a kept or
    // forced one, a removed point's ball set contains a kept or covered
    // point's), and the elements whose sets changed are flagged dirty for
    // the next pass.
    loop {
        if deadline.passed() {
            return s;
        }
        stats.passes += 1;
        if s.is_empty() {
            return s;
        }
        // Rule 1.
        let mut keep_ball = vec![true; s.nb()];
        let mut keep_point = vec![true; s.np()];
        let mut changed = false;
        for p in 0..s.np() {
            if s.point_len(p) == 1 {
                let b = s.point(p)[0] as usize;
                if keep_ball[b] {
                    keep_ball[b] = false;
                    forced.push(s.balls[b]);
                    stats.forced += 1;
                    for &q in s.ball(b) {
                        keep_point[q as usize] = false;
                    }
                    changed = true;
                }
            }
        }
        // Rule 2. Hashing finds identical sets on the first full pass; later
        // ones are caught by the tie-breaking order.
        let hash = full && first;
        first = false;
        let (ident, dom, removed) = removable(
            s.nb(),
            |b| s.ball(b),
            |p| s.point(p),
            |p| s.point_len(p),
            |b| s.ball_len(b),
            &db,
            hash,
            Direction::RemoveContained,
            deadline,
        );
        if ident + dom > 0 {
            stats.identical_balls += ident;
            stats.dominated_balls += dom;
            for (k, r) in keep_ball.iter_mut().zip(&removed) {
                *k &= !r;
            }
            changed = true;
            if 4 * (ident + dom) > s.nb() {
                // Many balls went (typical of the first pass): compact
                // before rule 3, which then works on a much smaller matrix.
                db.iter_mut().for_each(|d| *d = false);
                (s, db, dp) = s.restrict_tracked(&keep_ball, &keep_point, &db, &dp);
                continue;
            }
        }
        // Rule 3.
        let (ident, dom, removed) = removable(
            s.np(),
            |p| s.point(p),
            |b| s.ball(b),
            |b| s.ball_len(b),
            |p| s.point_len(p),
            &dp,
            hash,
            Direction::RemoveContaining,
            deadline,
        );
        if ident + dom > 0 {
            stats.identical_points += ident;
            stats.dominated_points += dom;
            for (k, r) in keep_point.iter_mut().zip(&removed) {
                *k &= !r;
            }
            changed = true;
        }
        if !changed {
            return s;
        }
        db.iter_mut().for_each(|d| *d = false);
        dp.iter_mut().for_each(|d| *d = false);
        (s, db, dp) = s.restrict_tracked(&keep_ball, &keep_point, &db, &dp);
    }
}

/// How many of an element's members filter the candidate supersets before
/// the full inclusion test (more: fewer inclusion tests, longer merges).
/// Counted instructions of the whole solve at 3% on the bunny: 2, 3 and 4
/// within 0.3% of each other, 6 4% more (and 10 or 16 more still); 2 also
/// had fewer than 4 at 1% on the dragon.
const PIVOTS: usize = 2;

/// Rule 2 tests the balls by decreasing size in about this many batches
/// (more batches: fewer candidates left to test, less parallel work per
/// batch).
const DOMINATION_BATCHES: usize = 32;
/// ... of at least this many balls each.
const MIN_DOMINATION_BATCH: usize = 256;

#[derive(Clone, Copy, PartialEq, Eq)]
enum Direction {
    /// Rule 2: remove `e` if another element contains it and has a larger
    /// key `(len, -index)`.
    RemoveContained,
    /// Rule 3: remove `e` if it contains another element with a smaller key
    /// `(len, index)`.
    RemoveContaining,
}

/// A hash of a sorted list, only used to bring identical lists together
/// (equal lists are then compared in full, so the hash decides nothing).
/// The sum of a mix of each member: the members' terms do not depend on
/// each other, so the processor computes several at once (a chain of
/// multiplications through the list was the cost of the first pass).
fn hash_list(l: &[u32]) -> u64 {
    let mix = |x: u32| {
        let h = (x as u64 ^ 0x9e37_79b9_7f4a_7c15).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h ^ (h >> 31)
    };
    let sum = l.iter().fold(0u64, |a, &x| a.wrapping_add(mix(x)));
    mix(l.len() as u32).wrapping_mul(0x94d0_49bb_1331_11eb) ^ sum
}

/// `small ⊆ big` for sorted lists: a linear merge when the sizes are
/// alike, binary searches when `big` is much longer.
#[inline]
pub(crate) fn is_subset(small: &[u32], big: &[u32]) -> bool {
    let (Some(&s0), Some(&s1)) = (small.first(), small.last()) else {
        return true;
    };
    if small.len() > big.len() || s0 < big[0] || s1 > big[big.len() - 1] {
        return false;
    }
    if big.len() <= 8 * small.len() {
        // One forward scan of `big`: each `x` must be the first entry not
        // below it (an iterator scan, without index bounds checks).
        let mut rest = big.iter();
        small
            .iter()
            .all(|&x| rest.by_ref().find(|&&y| y >= x) == Some(&x))
    } else {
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
}

/// Whether `x` is in the sorted list `l`, for a non-decreasing sequence of
/// queries `x` (`i` is the cursor, advanced past the elements below `x`).
#[inline]
fn in_sorted(l: &[u32], i: &mut usize, x: u32) -> bool {
    while *i < l.len() && l[*i] < x {
        *i += 1;
    }
    *i < l.len() && l[*i] == x
}

/// The elements of one side of the matrix (balls for rule 2, points for
/// rule 3) to remove. `list(e)` is the sorted set of `e`, `other(x)` the
/// sorted set of an element `x` of the other side, `dirty` the elements to
/// test as the contained one. Returns the identical duplicates found by
/// hashing, the other removals, and the removal flags.
#[allow(clippy::too_many_arguments)]
fn removable<'a, F, G, H, L>(
    n: usize,
    list: F,
    other: G,
    other_len: H,
    len: L,
    dirty: &[bool],
    hash: bool,
    dir: Direction,
    deadline: Deadline,
) -> (usize, usize, Vec<bool>)
where
    F: Fn(usize) -> &'a [u32] + Sync,
    G: Fn(usize) -> &'a [u32] + Sync,
    H: Fn(usize) -> usize + Sync,
    L: Fn(usize) -> usize + Sync,
{
    let mut removed = vec![false; n];
    let mut ident = 0;
    if hash {
        // Identical sets: keep the lowest index of each class.
        let hashes: Vec<u64> = (0..n).into_par_iter().map(|e| hash_list(list(e))).collect();
        let mut order: Vec<u32> = (0..n as u32).collect();
        order.par_sort_unstable_by(|&a, &b| {
            hashes[a as usize]
                .cmp(&hashes[b as usize])
                .then_with(|| list(a as usize).cmp(list(b as usize)))
                .then(a.cmp(&b))
        });
        for w in order.windows(2) {
            let (a, b) = (w[0] as usize, w[1] as usize);
            if hashes[a] == hashes[b] && list(a) == list(b) {
                removed[b] = true;
                ident += 1;
            }
        }
    }
    // PIVOTS members of `e`'s set: the one with the shortest list (ties:
    // lowest index) in each of PIVOTS equal slices of the sorted set (spread
    // members exclude many more non-supersets than the overall rarest ones,
    // which tend to be neighbours). Every superset of `e` is in all their
    // lists, so candidates are taken from the shortest and must appear in
    // the others (merges, all lists sorted) before the full inclusion test.
    // The filter only skips candidates that cannot be supersets, so the
    // result is the same as testing every candidate of the shortest list.
    let pivots = |e: usize| -> Option<[&'a [u32]; PIVOTS]> {
        let l = list(e);
        if l.is_empty() {
            return None;
        }
        // The rarest member of each of PIVOTS equal slices of the list, as
        // the smallest key `(length << 32) | member` (one branch-free
        // minimum per member; lengths and members fit in 32 bits).
        let mut top = [u64::MAX; PIVOTS];
        for (k, t) in top.iter_mut().enumerate() {
            let lo = (k * l.len() / PIVOTS).min(l.len() - 1);
            let seg = &l[lo..((k + 1) * l.len() / PIVOTS).max(lo + 1)];
            for &x in seg {
                *t = (*t).min((other_len(x as usize) as u64) << 32 | x as u64);
            }
        }
        top.sort_unstable();
        Some(top.map(|t| other(t as u32 as usize)))
    };
    // Whether candidate `c` (taken in increasing order from the first
    // pivot list) is in all the other pivot lists; `cur` holds the merge
    // cursors.
    let in_pivots = |lists: &[&[u32]; PIVOTS], cur: &mut [usize; PIVOTS], c: u32| {
        (1..PIVOTS).all(|k| in_sorted(lists[k], &mut cur[k], c))
    };
    match dir {
        Direction::RemoveContained => {
            // `e` is removed iff some `c` with a larger key contains it.
            // Containment is transitive, so it suffices to test the `c` that
            // are not removed themselves: elements are taken by decreasing
            // key in batches, each batch tested in parallel against the
            // removal flags of the earlier batches (a candidate of the same
            // batch is tested whatever its fate). The result is the set of
            // non-maximal elements, whatever the batches.
            let mut order: Vec<u32> = (0..n as u32)
                .filter(|&e| dirty[e as usize] && !removed[e as usize])
                .collect();
            order.sort_unstable_by_key(|&e| (std::cmp::Reverse(len(e as usize)), e));
            let batch = (order.len() / DOMINATION_BATCHES).max(MIN_DOMINATION_BATCH);
            let mut dom = 0;
            for part in order.chunks(batch) {
                let hits: Vec<u32> = part
                    .par_iter()
                    .copied()
                    .filter(|&e| {
                        if deadline.passed() {
                            return false;
                        }
                        let e = e as usize;
                        let l = list(e);
                        let Some(piv) = pivots(e) else {
                            return false;
                        };
                        let mut cur = [0; PIVOTS];
                        piv[0].iter().any(|&c| {
                            let c = c as usize;
                            c != e
                                && !removed[c]
                                && (len(c) > l.len() || (len(c) == l.len() && c < e))
                                && in_pivots(&piv, &mut cur, c as u32)
                                && is_subset(l, list(c))
                        })
                    })
                    .collect();
                dom += hits.len();
                for e in hits {
                    removed[e as usize] = true;
                }
            }
            (ident, dom, removed)
        }
        Direction::RemoveContaining => {
            // Smallest keys first: an element not yet removed when its turn
            // comes is minimal, so only minimal elements search for their
            // supersets and removed candidates are skipped. Elements of one
            // size form a batch searched in parallel; removals apply after
            // the batch, so the result does not depend on thread timing.
            let mut by_len: Vec<u32> = (0..n as u32)
                .filter(|&e| dirty[e as usize] && !removed[e as usize])
                .collect();
            by_len.sort_unstable_by_key(|&e| (len(e as usize), e));
            let mut dom = 0;
            let mut i = 0;
            while i < by_len.len() {
                let d = len(by_len[i] as usize);
                let j = i + by_len[i..].partition_point(|&e| len(e as usize) == d);
                let hits: Vec<Vec<u32>> = by_len[i..j]
                    .par_iter()
                    .map(|&e| {
                        let e = e as usize;
                        if removed[e] || deadline.passed() {
                            return Vec::new();
                        }
                        let l = list(e);
                        let Some(piv) = pivots(e) else {
                            return Vec::new();
                        };
                        let mut cur = [0; PIVOTS];
                        piv[0]
                            .iter()
                            .copied()
                            .filter(|&c| {
                                // Cheap tests first; skipping the merges
                                // for some candidates keeps the cursors
                                // valid (the queries still increase).
                                let ci = c as usize;
                                ci != e
                                    && !removed[ci]
                                    && (len(ci) > l.len() || (len(ci) == l.len() && ci > e))
                                    && in_pivots(&piv, &mut cur, c)
                                    && is_subset(l, list(ci))
                            })
                            .collect()
                    })
                    .collect();
                for h in hits.into_iter().flatten() {
                    if !removed[h as usize] {
                        removed[h as usize] = true;
                        dom += 1;
                    }
                }
                i = j;
            }
            (ident, dom, removed)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::cover::Lcg;

    fn random_instance(rng: &mut Lcg) -> Instance {
        let n = 5 + rng.next(60) as u32;
        let m = 3 + rng.next(60) as usize;
        let mut lists: Vec<Vec<u32>> = (0..m)
            .map(|_| {
                let c = rng.next(n as u64) as u32;
                let w = 1 + rng.next(8) as u32;
                (c..(c + w).min(n))
                    .chain((0..rng.next(3)).map(|_| rng.next(n as u64) as u32))
                    .collect()
            })
            .collect();
        for p in 0..n {
            lists.push(vec![p, (p + 1) % n]);
        }
        Instance::from_ball_lists(n as usize, &lists).unwrap()
    }

    fn nothing_fires(s: Sub) {
        let mut forced = Vec::new();
        let mut stats = ReductionStats::default();
        let (nb, np) = (s.nb(), s.np());
        let r = reduce_sub(s, &mut forced, &mut stats, None);
        assert!(forced.is_empty(), "rule 1 fired on a fixpoint");
        assert_eq!((r.nb(), r.np()), (nb, np), "rules 2/3 fired: {stats:?}");
    }

    /// A reduction stopped by its deadline keeps what it did not test: with
    /// the deadline already passed nothing is removed or forced, and with
    /// none it is the full reduction.
    #[test]
    fn a_passed_deadline_keeps_everything() {
        let mut rng = Lcg(777);
        for _ in 0..100 {
            let inst = random_instance(&mut rng);
            let (mut forced, mut stats) = (Vec::new(), ReductionStats::default());
            let past = Deadline::after(std::time::Instant::now(), 0.0);
            let r = reduce_sub_until(
                Sub::from_instance(&inst),
                &mut forced,
                &mut stats,
                None,
                past,
            );
            assert!(forced.is_empty());
            assert_eq!((r.nb(), r.np()), (inst.num_balls(), inst.num_points()));
            let (mut f1, mut s1) = (Vec::new(), ReductionStats::default());
            let a = reduce_sub_until(
                Sub::from_instance(&inst),
                &mut f1,
                &mut s1,
                None,
                Deadline::none(),
            );
            let (mut f2, mut s2) = (Vec::new(), ReductionStats::default());
            let b = reduce_sub(Sub::from_instance(&inst), &mut f2, &mut s2, None);
            assert_eq!((f1, a.balls, a.points), (f2, b.balls, b.points));
        }
    }

    /// The dirty-flag argument: reducing incrementally after a pick reaches
    /// a true fixpoint (a full reduction changes nothing).
    #[test]
    fn incremental_reduction_reaches_a_fixpoint() {
        let mut rng = Lcg(12345);
        for _ in 0..300 {
            let inst = random_instance(&mut rng);
            let mut forced = Vec::new();
            let mut stats = ReductionStats::default();
            let mut s = reduce_sub(Sub::from_instance(&inst), &mut forced, &mut stats, None);
            nothing_fires(s.clone());
            while !s.is_empty() {
                let b = rng.next(s.nb() as u64) as usize;
                let (rest, db, dp) = s.without_ball_and_its_points(b);
                s = reduce_sub(rest, &mut forced, &mut stats, Some((db, dp)));
                nothing_fires(s.clone());
            }
        }
    }

    /// The first pass finds exactly the duplicate balls (lists equal to
    /// one of a lower index), whatever the hash.
    #[test]
    fn hashing_finds_every_duplicate() {
        let mut rng = Lcg(777);
        for _ in 0..200 {
            let n = 3 + rng.next(12) as u32;
            let lists: Vec<Vec<u32>> = (0..2 + rng.next(40))
                .map(|_| {
                    let mut l: Vec<u32> = (0..1 + rng.next(4))
                        .map(|_| rng.next(n as u64) as u32)
                        .collect();
                    l.sort_unstable();
                    l.dedup();
                    l
                })
                .chain((0..n).map(|p| vec![p]))
                .collect();
            let inst = Instance::from_ball_lists(n as usize, &lists).unwrap();
            let dups = |rows: Vec<&[u32]>| {
                (0..rows.len())
                    .filter(|&i| rows[..i].contains(&rows[i]))
                    .count()
            };
            let balls = dups((0..inst.num_balls()).map(|b| inst.ball_points(b)).collect());
            let r = reduce(&inst);
            assert_eq!(r.stats.identical_balls, balls);
        }
    }

    #[test]
    fn subset_test() {
        assert!(is_subset(&[], &[1]));
        assert!(is_subset(&[1, 3], &[0, 1, 2, 3]));
        assert!(!is_subset(&[1, 4], &[0, 1, 2, 3]));
        let big: Vec<u32> = (0..100).collect();
        assert!(is_subset(&[5, 50, 99], &big));
        assert!(!is_subset(&[5, 50, 100], &big));
    }
}
