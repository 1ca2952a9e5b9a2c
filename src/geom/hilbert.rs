//! Space-filling curves over a grid of cells: the 3D Hilbert curve
//! (`2^BITS` cells per axis), whose consecutive cells are adjacent, for the
//! Delaunay insertion order, and the cheaper Morton curve for the
//! labeller's corner order.

/// Bits per axis of the Hilbert key (3 * 19 = 57 bits, leaving 7 for the
/// round number in a `u64`).
pub(crate) const BITS: u32 = 19;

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

/// The indices of `points` in Morton order over their bounding box (ties,
/// such as equal points, by index): points near in space come near in the
/// order.
pub(crate) fn morton_order(points: &[super::Point3]) -> Vec<u32> {
    let (lo, hi) = super::bounding_box(points);
    let scale = [0, 1, 2].map(|k| {
        let e = hi[k] - lo[k];
        if e > 0.0 {
            f64::from((1u32 << BITS) - 1) / e
        } else {
            0.0
        }
    });
    let mut keyed: Vec<(u64, u32)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let cell = [0, 1, 2].map(|k| ((p[k] - lo[k]) * scale[k]) as u32);
            (morton_key(cell), i as u32)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// Position of the cell `x` (each coordinate below `2^21`) along the
/// Morton (Z-order) curve: cheaper than the Hilbert key, with jumps.
#[inline]
pub(crate) fn morton_key(x: [u32; 3]) -> u64 {
    (spread3(x[0]) << 2) | (spread3(x[1]) << 1) | spread3(x[2])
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
}
