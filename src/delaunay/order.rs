//! Insertion order: a biased randomized insertion order (BRIO, Amenta, Choi
//! and Rote) whose rounds are each sorted along a 3D Hilbert curve, so that
//! consecutive insertions are close in space and the walk from the last
//! inserted tetrahedron is short. Deterministic: the "randomness" is a fixed
//! hash of the point index.

use crate::geom::hilbert::{hilbert_key, BITS};
use crate::geom::Point3;

/// Each BRIO round is about `2^RATIO_BITS` times larger than the previous
/// one (CGAL's multiscale sort uses a ratio of 1/8 too).
const RATIO_BITS: u32 = 3;

/// SplitMix64 finaliser: a fixed, well-mixed hash of `x`.
#[inline]
pub(crate) fn mix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// The insertion order of `points`: BRIO rounds (the first rounds are small
/// random samples, each later round about doubles the set), each sorted by
/// Hilbert key. Returns a permutation of `0..points.len()`.
pub(crate) fn brio_hilbert_order(points: &[Point3]) -> Vec<u32> {
    let n = points.len();
    let (lo, hi) = crate::geom::bounding_box(points);
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max);
    let cells = f64::from((1u32 << BITS) - 1);
    let scale = if extent > 0.0 { cells / extent } else { 0.0 };
    // Rounds: a point goes to level k with probability (1 - r) r^k, with
    // r = 2^-RATIO_BITS (from the trailing zeros of a hash of its index),
    // capped so that the first round keeps at least ~64 points; levels
    // are inserted from the highest down, so each round is about 1/r times
    // the previous one.
    let max_level = {
        let mut l = 0u32;
        while (n >> (RATIO_BITS * (l + 1))) >= 64 && l < 20 {
            l += 1;
        }
        l
    };
    let mut keyed: Vec<(u64, u32)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let level = (mix64(i as u64 ^ 0x5eed).trailing_zeros() / RATIO_BITS).min(max_level);
            let round = u64::from(max_level - level);
            let cell = |k: usize| (((p[k] - lo[k]) * scale) as u32).min((1 << BITS) - 1);
            let h = hilbert_key([cell(0), cell(1), cell(2)]);
            // Odd rounds run the curve backwards so that a round starts
            // where the previous one ended.
            let h = if round % 2 == 1 {
                (1u64 << (3 * BITS)) - 1 - h
            } else {
                h
            };
            ((round << (3 * BITS)) | h, i as u32)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_a_permutation() {
        let pts: Vec<Point3> = (0..1000)
            .map(|i| {
                let h = mix64(i);
                [
                    (h & 0xffff) as f64,
                    ((h >> 16) & 0xffff) as f64,
                    (h >> 48) as f64,
                ]
            })
            .collect();
        let mut o = brio_hilbert_order(&pts);
        o.sort_unstable();
        assert!(o.iter().enumerate().all(|(i, &v)| v as usize == i));
    }
}
