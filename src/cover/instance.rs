//! The incidence matrix, stored both ways as CSR with `u32` indices.

use super::CoverError;

/// A set-cover instance: which points each ball covers, and which balls
/// cover each point. Both directions are CSR with sorted, duplicate-free
/// `u32` lists. Every point is covered by at least one ball (checked at
/// construction), so every instance has a solution.
///
/// # Example
/// ```
/// use ballcover::cover::Instance;
/// let inst = Instance::from_ball_lists(3, &[vec![2, 0], vec![1, 2]]).unwrap();
/// assert_eq!(inst.ball_points(0), &[0, 2]);
/// assert_eq!(inst.point_balls(2), &[0, 1]);
/// assert_eq!(inst.nonzeros(), 4);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Instance {
    num_points: usize,
    ball_off: Vec<u32>,
    ball_idx: Vec<u32>,
    point_off: Vec<u32>,
    point_idx: Vec<u32>,
}

pub(crate) fn check_u32(what: &'static str, value: usize) -> Result<(), CoverError> {
    if value > u32::MAX as usize {
        return Err(CoverError::TooLarge {
            what,
            value: value as u64,
        });
    }
    Ok(())
}

/// Transposes a CSR matrix with `rows` rows over `cols` columns; each row
/// must be sorted. The result's lists are sorted because rows are visited in
/// order. Large matrices are transposed in parallel: each task owns a range
/// of columns (a disjoint slice of the output) and visits all rows, so the
/// result does not depend on the number of threads. A task finds its part
/// of a row by binary search, so every entry is read once in all.
pub(crate) fn transpose(cols: usize, off: &[u32], idx: &[u32]) -> (Vec<u32>, Vec<u32>) {
    use rayon::prelude::*;
    let toff = column_offsets(cols, idx);
    let mut tidx = vec![0u32; idx.len()];
    let rows = off.len() - 1;
    let parts = if idx.len() >= 1 << 20 {
        rayon::current_num_threads().clamp(1, 8)
    } else {
        1
    };
    // Column ranges with about equal numbers of entries.
    let mut bounds = vec![0usize];
    for k in 1..parts {
        let target = (idx.len() * k / parts) as u32;
        let c = toff.partition_point(|&o| o < target).min(cols);
        bounds.push(c.max(*bounds.last().unwrap()));
    }
    bounds.push(cols);
    let mut slices = Vec::with_capacity(parts);
    let mut rest: &mut [u32] = &mut tidx;
    for w in bounds.windows(2) {
        let len = (toff[w[1]] - toff[w[0]]) as usize;
        let (head, tail) = rest.split_at_mut(len);
        slices.push((w[0], w[1], head));
        rest = tail;
    }
    let fill = |(lo, hi, out): (usize, usize, &mut [u32])| {
        let base = toff[lo];
        let mut pos: Vec<u32> = toff[lo..hi].iter().map(|&o| o - base).collect();
        for r in 0..rows {
            let row = &idx[off[r] as usize..off[r + 1] as usize];
            debug_assert!(row.windows(2).all(|w| w[0] < w[1]));
            let a = row.partition_point(|&c| (c as usize) < lo);
            let b = a + row[a..].partition_point(|&c| (c as usize) < hi);
            for &c in &row[a..b] {
                let k = c as usize - lo;
                out[pos[k] as usize] = r as u32;
                pos[k] += 1;
            }
        }
    };
    if parts == 1 {
        slices.into_iter().for_each(fill);
    } else {
        slices.into_par_iter().for_each(fill);
    }
    (toff, tidx)
}

/// The CSR offsets of the transpose: entries per column, summed. Large
/// inputs are counted in two halves at once (integer counts, the same
/// result).
fn column_offsets(cols: usize, idx: &[u32]) -> Vec<u32> {
    let count = |part: &[u32]| {
        let mut c = vec![0u32; cols + 1];
        for &x in part {
            c[x as usize + 1] += 1;
        }
        c
    };
    let mut toff = if idx.len() >= 1 << 20 {
        let (a, b) = idx.split_at(idx.len() / 2);
        let (mut ca, cb) = rayon::join(|| count(a), || count(b));
        ca.iter_mut().zip(&cb).for_each(|(x, &y)| *x += y);
        ca
    } else {
        count(idx)
    };
    for i in 0..cols {
        toff[i + 1] += toff[i];
    }
    toff
}

impl Instance {
    /// Builds an instance from one point list per ball. Lists need not be
    /// sorted; duplicates are removed.
    ///
    /// # Errors
    /// [`CoverError::PointOutOfRange`], [`CoverError::Uncovered`] or
    /// [`CoverError::TooLarge`].
    ///
    /// ```
    /// use ballcover::cover::{CoverError, Instance};
    /// let e = Instance::from_ball_lists(3, &[vec![0, 1]]).unwrap_err();
    /// assert_eq!(e, CoverError::Uncovered { point: 2 });
    /// ```
    pub fn from_ball_lists(num_points: usize, lists: &[Vec<u32>]) -> Result<Self, CoverError> {
        let mut off = Vec::with_capacity(lists.len() + 1);
        off.push(0u32);
        let total: usize = lists.iter().map(Vec::len).sum();
        check_u32("nonzeros", total)?;
        let mut idx = Vec::with_capacity(total);
        for l in lists {
            let start = idx.len();
            idx.extend_from_slice(l);
            let s = &mut idx[start..];
            s.sort_unstable();
            let mut w = start;
            for r in start..idx.len() {
                if r == start || idx[r] != idx[w - 1] {
                    idx[w] = idx[r];
                    w += 1;
                }
            }
            idx.truncate(w);
            off.push(idx.len() as u32);
        }
        Self::from_sorted_csr(num_points, off, idx)
    }

    /// Builds an instance from CSR arrays (ball `b` covers
    /// `idx[off[b]..off[b + 1]]`). Each list is sorted and deduplicated here.
    ///
    /// # Errors
    /// As [`from_ball_lists`](Self::from_ball_lists), plus
    /// [`CoverError::BadOffsets`].
    ///
    /// ```
    /// use ballcover::cover::Instance;
    /// let inst = Instance::from_csr(2, vec![0, 1, 3], vec![0, 1, 0]).unwrap();
    /// assert_eq!(inst.ball_points(1), &[0, 1]);
    /// ```
    pub fn from_csr(num_points: usize, off: Vec<u32>, idx: Vec<u32>) -> Result<Self, CoverError> {
        if off.first() != Some(&0) || *off.last().unwrap() as usize != idx.len() {
            return Err(CoverError::BadOffsets(
                "must start at 0 and end at the number of entries".into(),
            ));
        }
        if off.windows(2).any(|w| w[0] > w[1]) {
            return Err(CoverError::BadOffsets("must be non-decreasing".into()));
        }
        let lists: Vec<Vec<u32>> = off
            .windows(2)
            .map(|w| idx[w[0] as usize..w[1] as usize].to_vec())
            .collect();
        Self::from_ball_lists(num_points, &lists)
    }

    /// `off`/`idx` with sorted, duplicate-free rows.
    pub(crate) fn from_sorted_csr(
        num_points: usize,
        off: Vec<u32>,
        idx: Vec<u32>,
    ) -> Result<Self, CoverError> {
        Self::check_rows(num_points, &off, &idx)?;
        let (point_off, point_idx) = transpose(num_points, &off, &idx);
        Self::from_sorted_csr_both(num_points, off, idx, point_off, point_idx)
    }

    /// As [`from_sorted_csr`](Self::from_sorted_csr), with the transpose
    /// `point_off`/`point_idx` of `off`/`idx` already computed.
    pub(crate) fn from_sorted_csr_both(
        num_points: usize,
        off: Vec<u32>,
        idx: Vec<u32>,
        point_off: Vec<u32>,
        point_idx: Vec<u32>,
    ) -> Result<Self, CoverError> {
        Self::check_rows(num_points, &off, &idx)?;
        debug_assert_eq!(
            (point_off.len(), point_idx.len()),
            (num_points + 1, idx.len())
        );
        if let Some(p) = (0..num_points).find(|&p| point_off[p] == point_off[p + 1]) {
            return Err(CoverError::Uncovered { point: p });
        }
        Ok(Instance {
            num_points,
            ball_off: off,
            ball_idx: idx,
            point_off,
            point_idx,
        })
    }

    /// The sizes fit in `u32` and every (sorted) row's points are below
    /// `num_points`.
    fn check_rows(num_points: usize, off: &[u32], idx: &[u32]) -> Result<(), CoverError> {
        check_u32("points", num_points)?;
        check_u32("balls", off.len() - 1)?;
        check_u32("nonzeros", idx.len())?;
        for b in 0..off.len() - 1 {
            if let Some(&p) = idx[off[b] as usize..off[b + 1] as usize].last() {
                if p as usize >= num_points {
                    return Err(CoverError::PointOutOfRange {
                        ball: b,
                        point: p as u64,
                        num_points,
                    });
                }
            }
        }
        Ok(())
    }

    /// Number of points.
    ///
    /// ```
    /// # use ballcover::cover::Instance;
    /// assert_eq!(Instance::from_ball_lists(1, &[vec![0]]).unwrap().num_points(), 1);
    /// ```
    pub fn num_points(&self) -> usize {
        self.num_points
    }

    /// Number of balls (candidate sets).
    ///
    /// ```
    /// # use ballcover::cover::Instance;
    /// assert_eq!(Instance::from_ball_lists(1, &[vec![0], vec![]]).unwrap().num_balls(), 2);
    /// ```
    pub fn num_balls(&self) -> usize {
        self.ball_off.len() - 1
    }

    /// Number of nonzeros of the incidence matrix (ball-point pairs).
    ///
    /// ```
    /// # use ballcover::cover::Instance;
    /// assert_eq!(Instance::from_ball_lists(2, &[vec![0, 1], vec![1]]).unwrap().nonzeros(), 3);
    /// ```
    pub fn nonzeros(&self) -> usize {
        self.ball_idx.len()
    }

    /// The sorted points covered by ball `b`.
    ///
    /// ```
    /// # use ballcover::cover::Instance;
    /// let inst = Instance::from_ball_lists(2, &[vec![1, 0]]).unwrap();
    /// assert_eq!(inst.ball_points(0), &[0, 1]);
    /// ```
    pub fn ball_points(&self, b: usize) -> &[u32] {
        &self.ball_idx[self.ball_off[b] as usize..self.ball_off[b + 1] as usize]
    }

    /// The sorted balls that cover point `p`.
    ///
    /// ```
    /// # use ballcover::cover::Instance;
    /// let inst = Instance::from_ball_lists(2, &[vec![1, 0], vec![1]]).unwrap();
    /// assert_eq!(inst.point_balls(1), &[0, 1]);
    /// ```
    pub fn point_balls(&self, p: usize) -> &[u32] {
        &self.point_idx[self.point_off[p] as usize..self.point_off[p + 1] as usize]
    }

    /// The ball-to-point CSR arrays `(offsets, indices)`.
    ///
    /// ```
    /// # use ballcover::cover::Instance;
    /// let inst = Instance::from_ball_lists(2, &[vec![1, 0]]).unwrap();
    /// assert_eq!(inst.ball_csr(), (&[0u32, 2][..], &[0u32, 1][..]));
    /// ```
    pub fn ball_csr(&self) -> (&[u32], &[u32]) {
        (&self.ball_off, &self.ball_idx)
    }

    /// The point-to-ball CSR arrays `(offsets, indices)`.
    pub(crate) fn point_csr(&self) -> (&[u32], &[u32]) {
        (&self.point_off, &self.point_idx)
    }
}

#[cfg(test)]
mod tests {
    use super::transpose;

    /// The parallel transpose (above 2^20 entries) equals the sequential
    /// one, on any number of threads.
    #[test]
    fn parallel_transpose_is_the_sequential_one() {
        let (rows, cols) = (5000usize, 3001usize);
        let mut rng = crate::cover::Lcg(99);
        let mut off = vec![0u32];
        let mut idx = Vec::new();
        for _ in 0..rows {
            let mut row: Vec<u32> = (0..300).map(|_| rng.next(cols as u64) as u32).collect();
            row.sort_unstable();
            row.dedup();
            idx.extend(row);
            off.push(idx.len() as u32);
        }
        assert!(idx.len() >= 1 << 20);
        // The sequential reference.
        let mut want: Vec<Vec<u32>> = vec![Vec::new(); cols];
        for r in 0..rows {
            for &c in &idx[off[r] as usize..off[r + 1] as usize] {
                want[c as usize].push(r as u32);
            }
        }
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let (toff, tidx) = pool.install(|| transpose(cols, &off, &idx));
            for c in 0..cols {
                assert_eq!(
                    &tidx[toff[c] as usize..toff[c + 1] as usize],
                    &want[c][..],
                    "column {c}, {threads} threads"
                );
            }
        }
    }
}
