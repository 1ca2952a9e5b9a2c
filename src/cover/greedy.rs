//! The greedy algorithm: repeatedly take the ball that covers the most
//! uncovered points (ties: lowest index).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::instance::Instance;
use super::sub::Sub;

/// Pure greedy cover (the paper's Greedy column): returns the chosen balls,
/// sorted. Lazy evaluation with a max-heap; counts only decrease, so a
/// popped entry whose count is current is the true maximum, and among equal
/// counts the lowest index is popped first. The current counts are kept
/// exact as points get covered (each covered point decrements the balls
/// containing it, one step per nonzero in all), so checking an entry costs
/// one lookup instead of a recount of its ball.
///
/// # Example
/// ```
/// use ballcover::cover::{greedy, Instance};
/// let inst = Instance::from_ball_lists(4, &[vec![0, 1], vec![1, 2], vec![2, 3], vec![0, 1, 2]])
///     .unwrap();
/// assert_eq!(greedy(&inst), vec![2, 3]);
/// ```
pub fn greedy(inst: &Instance) -> Vec<u32> {
    let mut covered = vec![false; inst.num_points()];
    let mut count: Vec<u32> = (0..inst.num_balls())
        .map(|b| inst.ball_points(b).len() as u32)
        .collect();
    let mut heap: BinaryHeap<(u32, Reverse<u32>)> = count
        .iter()
        .enumerate()
        .map(|(b, &c)| (c, Reverse(b as u32)))
        .filter(|e| e.0 > 0)
        .collect();
    let mut left = inst.num_points();
    let mut chosen = Vec::new();
    while left > 0 {
        let Some((c, Reverse(b))) = heap.pop() else {
            break;
        };
        let now = count[b as usize];
        if now == c {
            chosen.push(b);
            for &p in inst.ball_points(b as usize) {
                if !covered[p as usize] {
                    covered[p as usize] = true;
                    left -= 1;
                    for &d in inst.point_balls(p as usize) {
                        count[d as usize] -= 1;
                    }
                }
            }
        } else if now > 0 {
            heap.push((now, Reverse(b)));
        }
    }
    chosen.sort_unstable();
    chosen
}

/// The local ball of `s` covering the most points (ties: lowest index).
pub(crate) fn best_ball(s: &Sub) -> usize {
    let mut best = 0;
    for b in 1..s.nb() {
        if s.ball_len(b) > s.ball_len(best) {
            best = b;
        }
    }
    best
}

/// Greedy cover of a subproblem, as local ball indices, in pick order
/// (exact counts as in [`greedy`]).
pub(crate) fn greedy_sub(s: &Sub) -> Vec<u32> {
    let mut covered = vec![false; s.np()];
    let mut count: Vec<u32> = (0..s.nb()).map(|b| s.ball_len(b) as u32).collect();
    let mut heap: BinaryHeap<(u32, Reverse<u32>)> = count
        .iter()
        .enumerate()
        .map(|(b, &c)| (c, Reverse(b as u32)))
        .collect();
    let mut left = s.np();
    let mut chosen = Vec::new();
    while left > 0 {
        let Some((c, Reverse(b))) = heap.pop() else {
            break;
        };
        let now = count[b as usize];
        if now == c {
            chosen.push(b);
            for &p in s.ball(b as usize) {
                if !covered[p as usize] {
                    covered[p as usize] = true;
                    left -= 1;
                    for &d in s.point(p as usize) {
                        count[d as usize] -= 1;
                    }
                }
            }
        } else if now > 0 {
            heap.push((now, Reverse(b)));
        }
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The greedy of the paper, recounting a popped ball's uncovered
    /// points (the reference for [`greedy`]).
    fn greedy_recount(inst: &Instance) -> Vec<u32> {
        let mut covered = vec![false; inst.num_points()];
        let mut heap: BinaryHeap<(u32, Reverse<u32>)> = (0..inst.num_balls())
            .map(|b| (inst.ball_points(b).len() as u32, Reverse(b as u32)))
            .filter(|e| e.0 > 0)
            .collect();
        let mut chosen = Vec::new();
        while covered.iter().any(|&c| !c) {
            let (c, Reverse(b)) = heap.pop().unwrap();
            let pts = inst.ball_points(b as usize);
            let now = pts.iter().filter(|&&p| !covered[p as usize]).count() as u32;
            if now == c {
                chosen.push(b);
                pts.iter().for_each(|&p| covered[p as usize] = true);
            } else if now > 0 {
                heap.push((now, Reverse(b)));
            }
        }
        chosen.sort_unstable();
        chosen
    }

    /// Exact counts pick the same balls as recounting, on random instances
    /// with many ties, for instances and subproblems.
    #[test]
    fn counts_pick_as_recounting() {
        let mut rng = crate::cover::Lcg(4242);
        for _ in 0..300 {
            let n = 2 + rng.next(80) as u32;
            let lists: Vec<Vec<u32>> = (0..1 + rng.next(60))
                .map(|_| {
                    (0..rng.next(12))
                        .map(|_| rng.next(n as u64) as u32)
                        .collect()
                })
                .chain((0..n).map(|p| vec![p]))
                .collect();
            let inst = Instance::from_ball_lists(n as usize, &lists).unwrap();
            let want = greedy_recount(&inst);
            assert_eq!(greedy(&inst), want);
            // The subproblem of the whole instance picks the same balls
            // (its local indices are the global ones of the non-empty
            // balls).
            let s = Sub::from_instance(&inst);
            let mut sub: Vec<u32> = greedy_sub(&s)
                .iter()
                .map(|&b| s.balls[b as usize])
                .collect();
            sub.sort_unstable();
            assert_eq!(sub, want);
        }
    }
}
