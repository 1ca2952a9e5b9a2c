//! Which points each ball contains, by kd-tree range queries.

use rayon::prelude::*;

use super::instance::{check_u32, Instance};
use super::CoverError;
use crate::geom::kdtree::KdTree;
use crate::geom::{Ball, Point3};

/// Builds the incidence matrix of `balls` grown by `eps` over `points`.
///
/// Ball `i` contains point `j` iff `dist2(center, p) <= (radius + eps)^2`,
/// evaluated in `f64`; in addition the generating points
/// `generators[i]` (the sample points on the ball's sphere) always count as
/// contained, whatever rounding says. `generators` is either empty (no
/// generators) or has one list per ball. Queries run in parallel; every list
/// is sorted, so the result is deterministic. Memory is `O(nonzeros)`: the
/// matrix is sparse (CSR both ways), never dense.
///
/// # Errors
/// [`CoverError::BadInput`] when `generators` has the wrong length or `eps`
/// is negative or not finite, [`CoverError::PointOutOfRange`] for a bad
/// generator index, [`CoverError::Uncovered`] when some point lies in no
/// ball.
///
/// # Example
/// ```
/// use ballcover::cover::incidence;
/// use ballcover::geom::Ball;
/// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [3.0, 0.0, 0.0]];
/// let balls = [
///     Ball { center: [0.5, 0.0, 0.0], radius: 0.5 },
///     Ball { center: [3.0, 0.0, 0.0], radius: 0.0 },
/// ];
/// let inst = incidence(&pts, &balls, 0.01, &[]).unwrap();
/// assert_eq!(inst.ball_points(0), &[0, 1]);
/// assert_eq!(inst.ball_points(1), &[2]);
/// assert_eq!(inst.nonzeros(), 3);
/// ```
pub fn incidence(
    points: &[Point3],
    balls: &[Ball],
    eps: f64,
    generators: &[Vec<u32>],
) -> Result<Instance, CoverError> {
    if !generators.is_empty() && generators.len() != balls.len() {
        return Err(CoverError::BadInput(format!(
            "{} generator lists for {} balls",
            generators.len(),
            balls.len()
        )));
    }
    if !(eps.is_finite() && eps >= 0.0) {
        return Err(CoverError::BadInput(format!(
            "offset {eps} is not a finite number >= 0"
        )));
    }
    check_u32("points", points.len())?;
    check_u32("balls", balls.len())?;
    for (b, g) in generators.iter().enumerate() {
        if let Some(&p) = g.iter().find(|&&p| p as usize >= points.len()) {
            return Err(CoverError::PointOutOfRange {
                ball: b,
                point: p as u64,
                num_points: points.len(),
            });
        }
    }
    let tree = KdTree::new(points);
    // Balls in chunks: each chunk fills one flat buffer (no per-ball
    // allocation), then the chunks are copied into place in parallel.
    const CHUNK: usize = 128;
    let chunks: Vec<(Vec<u32>, Vec<u32>)> = balls
        .par_chunks(CHUNK)
        .enumerate()
        .map(|(ci, part)| {
            let mut flat = Vec::new();
            let mut lens = Vec::with_capacity(part.len());
            let mut bits = BitSort::new(points.len());
            for (k, ball) in part.iter().enumerate() {
                let i = ci * CHUNK + k;
                let start = flat.len();
                let r = ball.radius + eps;
                if r.is_finite() && r >= 0.0 {
                    tree.within(ball.center, r * r, &mut flat);
                }
                if let Some(g) = generators.get(i) {
                    flat.extend_from_slice(g);
                }
                let w = bits.sort_dedup(&mut flat[start..]);
                flat.truncate(start + w);
                lens.push(w as u32);
                if k == 0 {
                    // Balls of nearby indices hold similar numbers of
                    // points: size the buffer for the chunk at once rather
                    // than copying it on every doubling.
                    flat.reserve((w + w / 4) * (part.len() - 1));
                }
            }
            (flat, lens)
        })
        .collect();
    let total: usize = chunks.iter().map(|c| c.0.len()).sum();
    check_u32("nonzeros", total)?;
    let mut off = Vec::with_capacity(balls.len() + 1);
    off.push(0u32);
    let mut acc = 0u32;
    for (_, lens) in &chunks {
        for &l in lens {
            acc += l;
            off.push(acc);
        }
    }
    let mut idx = vec![0u32; total];
    let mut slices = Vec::with_capacity(chunks.len());
    let mut rest: &mut [u32] = &mut idx;
    for (flat, _) in &chunks {
        let (head, tail) = rest.split_at_mut(flat.len());
        slices.push((head, flat));
        rest = tail;
    }
    slices
        .into_par_iter()
        .for_each(|(dst, src)| dst.copy_from_slice(src));
    drop(chunks);
    Instance::from_sorted_csr(points.len(), off, idx)
}

/// Sorts and deduplicates lists of point indices below a fixed bound.
/// Long lists go through a bitmap (set one bit per entry, then read the
/// words between the smallest and largest entry back in order), which is
/// several times faster than a comparison sort for the hundreds of points
/// a ball holds at large offsets; short or widely spread lists are sorted.
struct BitSort {
    words: Vec<u64>,
}

impl BitSort {
    /// Lists shorter than this are always comparison-sorted.
    const MIN_LEN: usize = 32;

    fn new(bound: usize) -> BitSort {
        BitSort {
            words: vec![0; bound.div_ceil(64)],
        }
    }

    /// Sorts `l` ascending with duplicates moved out: returns the number
    /// `w` of distinct values, which are `l[..w]`.
    fn sort_dedup(&mut self, l: &mut [u32]) -> usize {
        let (lo, hi) = l
            .iter()
            .fold((u32::MAX, 0), |(lo, hi), &x| (lo.min(x), hi.max(x)));
        let (wlo, whi) = (lo as usize / 64, hi as usize / 64);
        // The bitmap costs one step per word of the span, a sort about
        // log2(len) per entry.
        if l.len() < Self::MIN_LEN || whi - wlo > 8 * l.len() {
            l.sort_unstable();
            let mut w = 0;
            for j in 0..l.len() {
                if j == 0 || l[j] != l[w - 1] {
                    l[w] = l[j];
                    w += 1;
                }
            }
            return w;
        }
        for &x in l.iter() {
            self.words[x as usize / 64] |= 1 << (x % 64);
        }
        let mut w = 0;
        for (k, word) in self.words[wlo..=whi].iter_mut().enumerate() {
            let mut bitsleft = *word;
            *word = 0;
            while bitsleft != 0 {
                let t = bitsleft.trailing_zeros();
                l[w] = ((wlo + k) * 64) as u32 + t;
                w += 1;
                bitsleft &= bitsleft - 1;
            }
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::BitSort;

    /// Both paths of the bitmap sort give the sorted distinct values.
    #[test]
    fn bitsort_sorts_and_dedups() {
        let mut bits = BitSort::new(5000);
        let mut rng = crate::cover::Lcg(7);
        for len in [0, 1, 5, 31, 32, 33, 100, 1000, 3000] {
            for spread in [40u64, 5000] {
                let mut l: Vec<u32> = (0..len).map(|_| rng.next(spread) as u32).collect();
                let mut want = l.clone();
                want.sort_unstable();
                want.dedup();
                let w = bits.sort_dedup(&mut l);
                assert_eq!(&l[..w], &want[..], "len {len} spread {spread}");
                assert!(bits.words.iter().all(|&w| w == 0));
            }
        }
    }
}
