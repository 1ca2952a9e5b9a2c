//! The greedy algorithm: repeatedly take the ball that covers the most
//! uncovered points (ties: lowest index).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::instance::Instance;
use super::sub::Sub;

/// Pure greedy cover (the paper's Greedy column): returns the chosen balls,
/// sorted. Lazy evaluation with a max-heap; counts only decrease, so a
/// popped entry whose count is current is the true maximum, and among equal
/// counts the lowest index is popped first.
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
    let mut heap: BinaryHeap<(u32, Reverse<u32>)> = (0..inst.num_balls())
        .map(|b| (inst.ball_points(b).len() as u32, Reverse(b as u32)))
        .filter(|e| e.0 > 0)
        .collect();
    let mut left = inst.num_points();
    let mut chosen = Vec::new();
    while left > 0 {
        let Some((c, Reverse(b))) = heap.pop() else {
            break;
        };
        let now = inst
            .ball_points(b as usize)
            .iter()
            .filter(|&&p| !covered[p as usize])
            .count() as u32;
        if now == c {
            chosen.push(b);
            for &p in inst.ball_points(b as usize) {
                if !covered[p as usize] {
                    covered[p as usize] = true;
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

/// Greedy cover of a subproblem, as local ball indices.
pub(crate) fn greedy_sub(s: &Sub) -> Vec<u32> {
    let mut covered = vec![false; s.np()];
    let mut heap: BinaryHeap<(u32, Reverse<u32>)> = (0..s.nb())
        .map(|b| (s.ball_len(b) as u32, Reverse(b as u32)))
        .collect();
    let mut left = s.np();
    let mut chosen = Vec::new();
    while left > 0 {
        let Some((c, Reverse(b))) = heap.pop() else {
            break;
        };
        let now = s
            .ball(b as usize)
            .iter()
            .filter(|&&p| !covered[p as usize])
            .count() as u32;
        if now == c {
            chosen.push(b);
            for &p in s.ball(b as usize) {
                if !covered[p as usize] {
                    covered[p as usize] = true;
                    left -= 1;
                }
            }
        } else if now > 0 {
            heap.push((now, Reverse(b)));
        }
    }
    chosen
}
