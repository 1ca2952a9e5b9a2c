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
    // allocation), then the chunks are transposed and copied into place in
    // parallel.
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
    // `idx` first holds the chunks' entries by bucket, for the transpose,
    // then the ball lists.
    let mut idx = vec![0u32; total];
    let (point_off, point_idx) = transpose_chunks(points.len(), &chunks, &mut idx);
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
    Instance::from_sorted_csr_both(points.len(), off, idx, point_off, point_idx)
}

/// An estimate of the nonzeros of [`incidence`]`(points, balls, eps, _)`
/// from `tree` (a [`KdTree`] of `points`): the points of `sample` balls
/// spread evenly over the list (every k-th, so deterministic) are counted,
/// not listed, and their mean taken for every ball. Exact when `sample`
/// is at least the number of balls (generators aside, which lie on their
/// ball's sphere and so are counted already but for rounding).
///
/// ```
/// use ballcover::cover::{estimate_nonzeros, incidence};
/// use ballcover::geom::{kdtree::KdTree, Ball};
/// let pts: Vec<[f64; 3]> = (0..50).map(|i| [i as f64, 0.0, 0.0]).collect();
/// let balls: Vec<Ball> = (0..50).map(|i| Ball { center: [i as f64, 0.0, 0.0], radius: 1.0 }).collect();
/// let exact = incidence(&pts, &balls, 0.5, &[]).unwrap().nonzeros();
/// assert_eq!(estimate_nonzeros(&KdTree::new(&pts), &balls, 0.5, 100), exact as f64);
/// ```
pub fn estimate_nonzeros(tree: &KdTree, balls: &[Ball], eps: f64, sample: usize) -> f64 {
    if balls.is_empty() {
        return 0.0;
    }
    let step = balls.len().div_ceil(sample.max(1));
    let picked: Vec<&Ball> = balls.iter().step_by(step).collect();
    let total: usize = picked
        .par_iter()
        .map(|b| {
            let r = b.radius + eps;
            if r.is_finite() && r >= 0.0 {
                tree.count_within(b.center, r * r)
            } else {
                0
            }
        })
        .sum();
    total as f64 / picked.len() as f64 * balls.len() as f64
}

/// Balls per chunk of the incidence queries.
const CHUNK: usize = 128;

/// Bits of a ball's number within its chunk (`CHUNK <= 1 << ROW_BITS`).
const ROW_BITS: u32 = 7;

/// The transpose works on buckets of `1 << BUCKET_BITS` consecutive points:
/// a bucket's point lists, the only memory its second pass writes, span a
/// few megabytes at large offsets, so the writes stay within the cache and
/// the address translation buffer (scattering into the lists of all the
/// points at once, tens of megabytes, missed both on most writes).
const BUCKET_BITS: u32 = 11;

const _: () = assert!(CHUNK <= 1 << ROW_BITS && ROW_BITS + BUCKET_BITS <= 32);

/// The point-to-ball CSR of the balls in `chunks` (chunk `k` holds balls
/// `k * CHUNK ..`, as its concatenated sorted point lists and their
/// lengths) over `cols` points; `scratch` has room for all the entries.
/// Two passes, both parallel: each chunk writes its entries to its own part
/// of `scratch`, grouped by bucket of points (each entry packed as its
/// point within the bucket and its ball within the chunk); then each bucket
/// reads its groups, chunk by chunk, counts its points' balls and places
/// them. Balls are met in increasing order, so every list is sorted, and
/// the result does not depend on the number of threads. The same result
/// as `instance::transpose` of the concatenated chunks.
fn transpose_chunks(
    cols: usize,
    chunks: &[(Vec<u32>, Vec<u32>)],
    scratch: &mut [u32],
) -> (Vec<u32>, Vec<u32>) {
    let buckets = (cols >> BUCKET_BITS) + 1;
    let low = (1u32 << BUCKET_BITS) - 1;
    // Pass 1: each chunk's entries by bucket, and where each bucket's group
    // starts in the chunk's part.
    let mut parts = Vec::with_capacity(chunks.len());
    let mut rest: &mut [u32] = scratch;
    for (flat, lens) in chunks {
        let (head, tail) = rest.split_at_mut(flat.len());
        parts.push((flat, lens, head));
        rest = tail;
    }
    let groups: Vec<Vec<u32>> = parts
        .into_par_iter()
        .map(|(flat, lens, part)| {
            let mut start = vec![0u32; buckets + 1];
            for &p in flat {
                start[(p >> BUCKET_BITS) as usize + 1] += 1;
            }
            for k in 0..buckets {
                start[k + 1] += start[k];
            }
            let mut at = start.clone();
            let mut entries = flat.iter();
            for (row, &len) in lens.iter().enumerate() {
                for &p in entries.by_ref().take(len as usize) {
                    let k = (p >> BUCKET_BITS) as usize;
                    part[at[k] as usize] = (p & low) << ROW_BITS | row as u32;
                    at[k] += 1;
                }
            }
            start
        })
        .collect();
    let chunk_start: Vec<usize> = std::iter::once(0)
        .chain(chunks.iter().scan(0, |a, c| {
            *a += c.0.len();
            Some(*a)
        }))
        .collect();
    let scratch = &*scratch;
    let group = |c: usize, k: usize| {
        &scratch[chunk_start[c] + groups[c][k] as usize..chunk_start[c] + groups[c][k + 1] as usize]
    };
    // Pass 2: each bucket's lists, in its own part of the output.
    let sizes: Vec<usize> = (0..buckets)
        .map(|k| (0..chunks.len()).map(|c| group(c, k).len()).sum())
        .collect();
    let mut toff = vec![0u32; cols + 1];
    let mut tidx = vec![0u32; chunk_start[chunks.len()]];
    let mut jobs = Vec::with_capacity(buckets);
    let (mut out, mut offs, mut base) = (&mut tidx[..], &mut toff[1..], 0usize);
    for (k, &size) in sizes.iter().enumerate() {
        let width = ((k + 1) << BUCKET_BITS).min(cols) - (k << BUCKET_BITS).min(cols);
        let (o, ro) = std::mem::take(&mut out).split_at_mut(size);
        let (f, rf) = std::mem::take(&mut offs).split_at_mut(width);
        jobs.push((k, o, f, base));
        (out, offs, base) = (ro, rf, base + size);
    }
    jobs.into_par_iter().for_each(|(k, out, offs, base)| {
        let mut pos = vec![0u32; offs.len() + 1];
        for c in 0..chunks.len() {
            for &e in group(c, k) {
                pos[(e >> ROW_BITS) as usize + 1] += 1;
            }
        }
        for i in 0..offs.len() {
            pos[i + 1] += pos[i];
            offs[i] = (base + pos[i + 1] as usize) as u32;
        }
        for c in 0..chunks.len() {
            let first = (c * CHUNK) as u32;
            for &e in group(c, k) {
                let q = (e >> ROW_BITS) as usize;
                out[pos[q] as usize] = first + (e & ((1 << ROW_BITS) - 1));
                pos[q] += 1;
            }
        }
    });
    (toff, tidx)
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
    use super::{transpose_chunks, BitSort, CHUNK};
    use crate::cover::instance::transpose;

    /// The bucketed transpose of the chunks equals the plain transpose of
    /// their concatenation, with empty rows, a last partial chunk and a
    /// last partial bucket, on any number of threads.
    #[test]
    fn chunk_transpose_is_the_transpose() {
        let mut rng = crate::cover::Lcg(2024);
        for (cols, rows, len) in [(1usize, 3usize, 2u64), (5000, 1000, 300), (9000, 777, 40)] {
            let lists: Vec<Vec<u32>> = (0..rows)
                .map(|_| {
                    let mut l: Vec<u32> = (0..rng.next(len))
                        .map(|_| rng.next(cols as u64) as u32)
                        .collect();
                    l.sort_unstable();
                    l.dedup();
                    l
                })
                .collect();
            let chunks: Vec<(Vec<u32>, Vec<u32>)> = lists
                .chunks(CHUNK)
                .map(|c| (c.concat(), c.iter().map(|l| l.len() as u32).collect()))
                .collect();
            let idx = lists.concat();
            let mut off = vec![0u32];
            for l in &lists {
                off.push(off.last().unwrap() + l.len() as u32);
            }
            let want = transpose(cols, &off, &idx);
            for threads in [1, 3] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let mut scratch = vec![0u32; idx.len()];
                let got = pool.install(|| transpose_chunks(cols, &chunks, &mut scratch));
                assert_eq!(got, want, "{cols} columns, {threads} threads");
            }
        }
    }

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
