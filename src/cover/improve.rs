//! Local improvement of a cover: two chosen balls replaced by one.
//!
//! A point is *unique* to a chosen ball when no other chosen ball covers
//! it. Chosen balls `a`, `b` can be swapped for an unchosen ball `c` when
//! `c` contains every point unique to `a` or to `b`: the other points of
//! `a` and `b` stay covered by the remaining chosen balls, so the result is
//! a cover with one ball less. Only greedy picks leave such slack, so the
//! step runs after the hybrid (the lower bounds are untouched: they bound
//! the optimum, not the cover).

use super::deadline::Deadline;
use super::instance::Instance;
use super::reduce::is_subset;

/// Which points each chosen ball covers alone.
struct Cover<'a> {
    inst: &'a Instance,
    chosen: Vec<bool>,
    /// Chosen balls covering each point.
    cnt: Vec<u32>,
    /// Sum of the indices of the chosen balls covering each point (the
    /// owner of a point with `cnt == 1`).
    owner_sum: Vec<u64>,
    /// Points unique to each ball (0 for unchosen balls).
    unique: Vec<u32>,
}

impl Cover<'_> {
    fn owner(&self, p: usize) -> usize {
        self.owner_sum[p] as usize
    }

    /// Adds (`add`) or removes ball `b`, keeping the counters.
    fn toggle(&mut self, b: usize, add: bool) {
        self.chosen[b] = add;
        for &p in self.inst.ball_points(b) {
            let p = p as usize;
            if self.cnt[p] == 1 {
                let o = self.owner(p);
                self.unique[o] -= 1;
            }
            if add {
                self.cnt[p] += 1;
                self.owner_sum[p] += b as u64;
            } else {
                self.cnt[p] -= 1;
                self.owner_sum[p] -= b as u64;
            }
            if self.cnt[p] == 1 {
                let o = self.owner(p);
                self.unique[o] += 1;
            }
        }
    }

    fn unique_points(&self, a: usize) -> Vec<u32> {
        self.inst
            .ball_points(a)
            .iter()
            .copied()
            .filter(|&p| self.cnt[p as usize] == 1)
            .collect()
    }

    /// Whether `c` contains every point that only `a` and `b` cover
    /// together (the points unique to either are checked by the caller).
    fn shared_kept(&self, a: usize, b: usize, c: usize) -> bool {
        let (pa, pc) = (self.inst.ball_points(a), self.inst.ball_points(c));
        self.inst.ball_points(b).iter().all(|&p| {
            self.cnt[p as usize] != 2
                || pa.binary_search(&p).is_err()
                || pc.binary_search(&p).is_ok()
        })
    }

    /// A swap `(b, c)` for chosen ball `a`: the unchosen `c` with the
    /// lowest index that contains the points unique to `a` and to some other
    /// chosen `b` (the lowest such `b`), and the points that only `a` and
    /// `b` cover. `hits` is scratch, all zero.
    fn find_swap(&self, a: usize, hits: &mut [u32]) -> Option<(usize, usize)> {
        let ua = self.unique_points(a);
        // Every candidate contains the unique point with the fewest balls.
        let pivot = *ua
            .iter()
            .min_by_key(|&&p| (self.inst.point_balls(p as usize).len(), p))?;
        let mut touched = Vec::new();
        for &c in self.inst.point_balls(pivot as usize) {
            let c = c as usize;
            if self.chosen[c] || !is_subset(&ua, self.inst.ball_points(c)) {
                continue;
            }
            // Count, per other chosen ball, its unique points inside `c`.
            let mut full = Vec::new();
            for &q in self.inst.ball_points(c) {
                let q = q as usize;
                if self.cnt[q] != 1 {
                    continue;
                }
                let b = self.owner(q);
                if b == a {
                    continue;
                }
                if hits[b] == 0 {
                    touched.push(b);
                }
                hits[b] += 1;
                if hits[b] == self.unique[b] {
                    full.push(b);
                }
            }
            for &b in &touched {
                hits[b] = 0;
            }
            touched.clear();
            full.sort_unstable();
            if let Some(&b) = full.iter().find(|&&b| self.shared_kept(a, b, c)) {
                return Some((b, c));
            }
        }
        None
    }
}

/// Applies two-for-one swaps (and drops balls that become redundant) until
/// none is left, at most `max_rounds` rounds over the chosen balls, or the
/// deadline. `chosen` must be a cover. Returns the
/// new cover, sorted, and the number of swaps. Deterministic: balls are
/// visited in increasing index order and ties go to the lowest index.
pub(crate) fn two_for_one(
    inst: &Instance,
    chosen: &[u32],
    max_rounds: usize,
    deadline: Deadline,
) -> (Vec<u32>, usize) {
    let mut cv = Cover {
        inst,
        chosen: vec![false; inst.num_balls()],
        cnt: vec![0; inst.num_points()],
        owner_sum: vec![0; inst.num_points()],
        unique: vec![0; inst.num_balls()],
    };
    for &b in chosen {
        cv.toggle(b as usize, true);
    }
    let mut hits = vec![0u32; inst.num_balls()];
    let mut swaps = 0;
    for _ in 0..max_rounds {
        let mut improved = false;
        for a in 0..inst.num_balls() {
            if !cv.chosen[a] {
                continue;
            }
            if deadline.passed() {
                break;
            }
            if cv.unique[a] == 0 {
                // Redundant after earlier swaps.
                cv.toggle(a, false);
                improved = true;
                continue;
            }
            if let Some((b, c)) = cv.find_swap(a, &mut hits) {
                cv.toggle(a, false);
                cv.toggle(b, false);
                cv.toggle(c, true);
                swaps += 1;
                improved = true;
            }
        }
        if !improved || deadline.passed() {
            break;
        }
    }
    let out = (0..inst.num_balls() as u32)
        .filter(|&b| cv.chosen[b as usize])
        .collect();
    (out, swaps)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points 0..6 covered by {0,1}, {2,3}, {4,5}: ball 3 = {0,1,2,3}
    /// replaces the first two.
    #[test]
    fn swaps_two_balls_for_one_and_keeps_a_cover() {
        let lists = vec![vec![0, 1], vec![2, 3], vec![4, 5], vec![0, 1, 2, 3]];
        let inst = Instance::from_ball_lists(6, &lists).unwrap();
        let (out, swaps) = two_for_one(
            &inst,
            &[0, 1, 2],
            10,
            Deadline::after(std::time::Instant::now(), 60.0),
        );
        assert_eq!(swaps, 1);
        assert_eq!(out, vec![2, 3]);
    }

    /// On random instances the result is a cover with at least one ball
    /// fewer per swap.
    #[test]
    fn random_covers_stay_covers() {
        let mut rng = crate::cover::Lcg(1);
        for _ in 0..200 {
            let (n, m, inst) = rng.intervals((5, 3), 40, 10);
            // A poor, overlapping cover: every other interval and every
            // singleton (points covered by exactly two chosen balls are
            // what a swap must not lose).
            let start: Vec<u32> = (0..m as u32)
                .step_by(2)
                .chain(m as u32..m as u32 + n)
                .collect();
            let (out, swaps) = two_for_one(
                &inst,
                &start,
                100,
                Deadline::after(std::time::Instant::now(), 60.0),
            );
            assert!(out.len() + swaps <= start.len());
            assert!(crate::cover::verify(&inst, &out).is_ok());
        }
    }
}
