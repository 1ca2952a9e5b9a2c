//! Insertion order: a biased randomized insertion order (BRIO, Amenta, Choi
//! and Rote) whose rounds are each sorted along a 3D Hilbert curve, so that
//! consecutive insertions are close in space and the walk from the last
//! inserted tetrahedron is short. Deterministic: the "randomness" is a fixed
//! hash of the point index.

use crate::geom::Point3;

/// Bits per axis of the Hilbert key (3 * 19 = 57 bits, leaving 7 for the
/// round number in a `u64`).
const BITS: u32 = 19;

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

/// Spreads the low 21 bits of `x` so that bit `i` moves to bit `3 i`.
#[inline]
fn spread3(x: u32) -> u64 {
    let mut x = u64::from(x) & 0x1f_ffff;
    x = (x | (x << 32)) & 0x001f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x001f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    x = (x | (x << 2)) & 0x1249_2492_4924_9249;
    x
}

/// Position of the cell `x` (each coordinate below `2^BITS`) along the 3D
/// Hilbert curve (Skilling's transpose algorithm).
#[inline]
pub(crate) fn hilbert_key(mut x: [u32; 3]) -> u64 {
    // Branchless form of the loops (the branches depend on the data and
    // mispredict half of the time).
    let mut bit = BITS - 1;
    while bit > 0 {
        let q = 1u32 << bit;
        let p = q - 1;
        for i in 0..3 {
            let set = 0u32.wrapping_sub((x[i] >> bit) & 1);
            let t = (x[0] ^ x[i]) & p & !set;
            x[0] ^= (p & set) | t;
            x[i] ^= t;
        }
        bit -= 1;
    }
    x[1] ^= x[0];
    x[2] ^= x[1];
    let mut t = 0;
    let mut bit = BITS - 1;
    while bit > 0 {
        let set = 0u32.wrapping_sub((x[2] >> bit) & 1);
        t ^= ((1u32 << bit) - 1) & set;
        bit -= 1;
    }
    for xi in &mut x {
        *xi ^= t;
    }
    (spread3(x[0]) << 2) | (spread3(x[1]) << 1) | spread3(x[2])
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
    fn hilbert_neighbours_are_adjacent_cells() {
        // Consecutive keys of the curve over a small cube are unit steps.
        let side = 1u32 << 3;
        let shift = BITS - 3;
        let mut cells: Vec<(u64, [u32; 3])> = Vec::new();
        for x in 0..side {
            for y in 0..side {
                for z in 0..side {
                    let k = hilbert_key([x << shift, y << shift, z << shift]);
                    cells.push((k, [x, y, z]));
                }
            }
        }
        cells.sort_unstable();
        for w in cells.windows(2) {
            let d: u32 = (0..3).map(|k| w[0].1[k].abs_diff(w[1].1[k])).sum();
            assert_eq!(d, 1, "{:?} -> {:?}", w[0], w[1]);
        }
    }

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
