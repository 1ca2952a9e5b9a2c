//! A subproblem: a compact incidence matrix over a subset of the balls and
//! points, with local indices mapped to the instance's global ones. Local
//! order follows global order, so "lowest local index" is "lowest global
//! index" and every tie-break is deterministic.
//!
//! Each direction is a list of rows over one entry buffer: row `r` is
//! `idx[rows[r][0]..rows[r][1]]`, rows in increasing order, possibly with
//! gaps between them. The buffers are copy-on-write: the subproblem of a
//! whole instance borrows the instance's arrays (at large offsets they hold
//! tens of millions of entries, and the first reduction removes most of
//! them); a restriction keeps borrowing a side none of whose entries
//! changes (only rows go) and owns the others. A restriction of an owned
//! subproblem filters the rows where they are (each row shrinks towards its
//! start): a side whose entries all stay costs one step per row, not one
//! per entry, and nothing is allocated or concatenated. The reductions
//! restrict dozens of times while removing only a few rows each time, so
//! this halves their cost; the buffer is compacted when it is mostly gaps.

#![allow(clippy::needless_range_loop)] // index loops over parallel arrays

use std::borrow::Cow;

use rayon::prelude::*;

use super::instance::{transpose, Instance};

const NONE: u32 = u32::MAX;

/// Restrictions with at least this many entries filter their rows in
/// parallel (below it the threads cost more than they save).
const PARALLEL_NNZ: usize = 1 << 18;

/// A row's range `[start, end)` in its entry buffer.
type Range = [u32; 2];

#[derive(Clone, Debug, Default)]
pub(crate) struct Sub<'a> {
    /// Global ball index of each local ball, ascending.
    pub balls: Vec<u32>,
    /// Global point index of each local point, ascending.
    pub points: Vec<u32>,
    b_rows: Vec<Range>,
    b_idx: Cow<'a, [u32]>,
    p_rows: Vec<Range>,
    p_idx: Cow<'a, [u32]>,
    /// Entries of the matrix (the buffers may be longer).
    nnz: usize,
}

fn row_len(r: Range) -> usize {
    (r[1] - r[0]) as usize
}

/// The rows of CSR offsets.
fn ranges_of(off: &[u32]) -> Vec<Range> {
    off.windows(2).map(|w| [w[0], w[1]]).collect()
}

/// The consecutive ranges of rows with lengths `lens`.
fn ranges_of_lens(lens: &[u32]) -> Vec<Range> {
    let mut at = 0u32;
    lens.iter()
        .map(|&l| {
            at += l;
            [at - l, at]
        })
        .collect()
}

/// The rows `rows` of `idx`, each entry mapped through `map` and dropped
/// when it maps to `NONE` (`map = None`: every entry kept as it is, a plain
/// copy), into a new buffer: the buffer and the new rows' ranges in it.
/// Large inputs are filtered in parallel chunks of rows, each writing to
/// the start of its own part of the one output buffer, a part as long as
/// the chunk's input (known from the row lengths alone), so the rows are in
/// order with a gap after each chunk's entries. This reads every entry
/// once: counting the kept entries first, to place the chunks without
/// gaps, read them all twice (at large offsets the first restriction reads
/// tens of millions of them through `map` at random). The gaps cost
/// nothing: the buffer is zeroed lazily by the system, so memory that is
/// never written is never touched, and a later restriction of the owned
/// buffer compacts it. The result does not depend on the number of
/// threads.
fn filter_rows(rows: &[Range], idx: &[u32], map: Option<&[u32]>) -> (Vec<u32>, Vec<Range>) {
    let nnz: usize = rows.iter().map(|&r| row_len(r)).sum();
    if nnz < PARALLEL_NNZ {
        let (mut out, mut lens) = (vec![0u32; nnz], vec![0u32; rows.len()]);
        let w = fill_rows(rows, idx, map, &mut out, &mut lens);
        out.truncate(w);
        return (out, ranges_of_lens(&lens));
    }
    let chunk = rows.len().div_ceil(4 * rayon::current_num_threads()).max(1);
    let mut out = vec![0u32; nnz];
    let mut jobs = Vec::with_capacity(rows.len().div_ceil(chunk));
    let (mut o, mut base) = (&mut out[..], 0u32);
    for part in rows.chunks(chunk) {
        let n: usize = part.iter().map(|&r| row_len(r)).sum();
        let (po, ro) = std::mem::take(&mut o).split_at_mut(n);
        jobs.push((part, po, base));
        (o, base) = (ro, base + n as u32);
    }
    let ranges: Vec<Vec<Range>> = jobs
        .into_par_iter()
        .map(|(part, po, base)| {
            let mut lens = vec![0u32; part.len()];
            fill_rows(part, idx, map, po, &mut lens);
            let mut r = ranges_of_lens(&lens);
            r.iter_mut().for_each(|r| *r = [r[0] + base, r[1] + base]);
            r
        })
        .collect();
    (out, ranges.concat())
}

/// Writes the kept, mapped entries of the rows `rows` of `idx` to the
/// start of `out` (which has room for at least all kept entries) and each
/// row's new length to `lens`; returns the number of entries written.
fn fill_rows(
    rows: &[Range],
    idx: &[u32],
    map: Option<&[u32]>,
    out: &mut [u32],
    lens: &mut [u32],
) -> usize {
    let mut w = 0;
    for (&r, len) in rows.iter().zip(lens.iter_mut()) {
        let row = &idx[r[0] as usize..r[1] as usize];
        let start = w;
        match map {
            None => {
                out[w..w + row.len()].copy_from_slice(row);
                w += row.len();
            }
            Some(map) => {
                // Branch-free: each entry is stored, and the cursor only
                // advances over kept ones (a dropped entry's store is
                // overwritten by the next kept one, or lies past the end).
                for &x in row {
                    let y = map[x as usize];
                    if w < out.len() {
                        out[w] = y;
                    }
                    w += (y != NONE) as usize;
                }
            }
        }
        *len = (w - start) as u32;
    }
    w
}

/// Maps the entries of the rows `rows` of `idx` through `map` where they
/// are, dropping those that map to `NONE`: each row keeps its start and
/// its end moves down. `rows` must be increasing and disjoint. Large inputs
/// are filtered in parallel chunks of rows (each owns a disjoint slice of
/// `idx`); every row's result is the same on any number of threads.
///
/// `map` is order-preserving (a renumbering of the kept entries), so it is
/// the identity below its first change: the entries of a row below that are
/// skipped (found by binary search; a restriction that removes a few
/// elements changes the numbers of only the higher ones).
fn filter_rows_in_place(rows: &mut [Range], idx: &mut [u32], map: &[u32]) {
    let same = map
        .iter()
        .enumerate()
        .position(|(i, &m)| m as usize != i)
        .unwrap_or(map.len()) as u32;
    // `buf` is `idx` from `base` on.
    let one = |rows: &mut [Range], buf: &mut [u32], base: usize| {
        for r in rows.iter_mut() {
            let row = &mut buf[r[0] as usize - base..r[1] as usize - base];
            // Branch-free as in `filter_rows`; the cursor never passes the
            // entry being read.
            let skip = row.partition_point(|&x| x < same);
            let mut w = skip;
            for i in skip..row.len() {
                let y = map[row[i] as usize];
                row[w] = y;
                w += (y != NONE) as usize;
            }
            r[1] = r[0] + w as u32;
        }
    };
    let nnz: usize = rows.iter().map(|&r| row_len(r)).sum();
    if nnz < PARALLEL_NNZ {
        one(rows, idx, 0);
        return;
    }
    let chunk = rows.len().div_ceil(4 * rayon::current_num_threads()).max(1);
    let mut jobs = Vec::with_capacity(rows.len().div_ceil(chunk));
    let (mut rest, mut base) = (idx, 0usize);
    for part in rows.chunks_mut(chunk) {
        let (lo, hi) = (part[0][0] as usize, part[part.len() - 1][1] as usize);
        let (_, tail) = std::mem::take(&mut rest).split_at_mut(lo - base);
        let (mine, tail) = tail.split_at_mut(hi - lo);
        jobs.push((part, mine, lo));
        (rest, base) = (tail, hi);
    }
    jobs.into_par_iter()
        .for_each(|(part, buf, lo)| one(part, buf, lo));
}

/// One side of a restriction: the kept rows `rows` (old ranges, increasing)
/// of `idx`, entries mapped through `map` as in [`filter_rows`]. A borrowed
/// buffer stays borrowed when no entry changes (`map = None`: only the kept
/// rows' ranges are taken; after the first reduction pass removes most
/// balls but no point, this saves copying the kept balls' lists, tens of
/// megabytes at large offsets) and is copied otherwise (into a new buffer,
/// with a gap after each parallel chunk); an owned one is filtered in
/// place, and compacted when fewer than half its entries are live.
fn restrict_side<'a>(
    idx: Cow<'a, [u32]>,
    mut rows: Vec<Range>,
    map: Option<&[u32]>,
) -> (Cow<'a, [u32]>, Vec<Range>) {
    let mut idx = match (idx, map) {
        (Cow::Borrowed(idx), None) => return (Cow::Borrowed(idx), rows),
        (Cow::Borrowed(idx), Some(map)) => {
            let (out, rows) = filter_rows(&rows, idx, Some(map));
            return (Cow::Owned(out), rows);
        }
        (Cow::Owned(idx), _) => idx,
    };
    if let Some(map) = map {
        filter_rows_in_place(&mut rows, &mut idx, map);
    }
    let live: usize = rows.iter().map(|&r| row_len(r)).sum();
    if 2 * live < idx.len() {
        // Rows only move down, in order.
        let mut w = 0u32;
        for r in rows.iter_mut() {
            let len = r[1] - r[0];
            idx.copy_within(r[0] as usize..r[1] as usize, w as usize);
            *r = [w, w + len];
            w += len;
        }
        idx.truncate(w as usize);
    }
    (Cow::Owned(idx), rows)
}

impl<'a> Sub<'a> {
    /// The whole instance, borrowing its arrays (balls without points are
    /// dropped, which needs a copy).
    pub(crate) fn from_instance(inst: &'a Instance) -> Sub<'a> {
        let (off, idx) = inst.ball_csr();
        let (p_off, p_idx) = inst.point_csr();
        let s = Sub {
            balls: (0..inst.num_balls() as u32).collect(),
            points: (0..inst.num_points() as u32).collect(),
            b_rows: ranges_of(off),
            b_idx: Cow::Borrowed(idx),
            p_rows: ranges_of(p_off),
            p_idx: Cow::Borrowed(p_idx),
            nnz: idx.len(),
        };
        if (0..s.nb()).any(|b| s.ball_len(b) == 0) {
            // Drop empty balls, so that every ball has a point.
            let (nb, np) = (s.nb(), s.np());
            s.restrict(&vec![true; nb], &vec![true; np])
        } else {
            s
        }
    }

    fn from_parts(
        balls: Vec<u32>,
        points: Vec<u32>,
        b_off: Vec<u32>,
        b_idx: Vec<u32>,
    ) -> Sub<'static> {
        let (p_off, p_idx) = transpose(points.len(), &b_off, &b_idx);
        Sub {
            balls,
            points,
            b_rows: ranges_of(&b_off),
            nnz: b_idx.len(),
            b_idx: Cow::Owned(b_idx),
            p_rows: ranges_of(&p_off),
            p_idx: Cow::Owned(p_idx),
        }
    }

    pub(crate) fn nb(&self) -> usize {
        self.balls.len()
    }

    pub(crate) fn np(&self) -> usize {
        self.points.len()
    }

    pub(crate) fn nnz(&self) -> usize {
        self.nnz
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Local points of local ball `b`, sorted.
    #[inline]
    pub(crate) fn ball(&self, b: usize) -> &[u32] {
        let [s, e] = self.b_rows[b];
        &self.b_idx[s as usize..e as usize]
    }

    /// Local balls of local point `p`, sorted.
    #[inline]
    pub(crate) fn point(&self, p: usize) -> &[u32] {
        let [s, e] = self.p_rows[p];
        &self.p_idx[s as usize..e as usize]
    }

    #[inline]
    pub(crate) fn ball_len(&self, b: usize) -> usize {
        row_len(self.b_rows[b])
    }

    #[inline]
    pub(crate) fn point_len(&self, p: usize) -> usize {
        row_len(self.p_rows[p])
    }

    /// The submatrix of kept balls and kept points; balls left without
    /// points are dropped (an empty ball is dominated by any other).
    pub(crate) fn restrict(self, keep_ball: &[bool], keep_point: &[bool]) -> Sub<'a> {
        self.restrict_impl(keep_ball, keep_point, None).0
    }

    /// As [`restrict`](Self::restrict), also mapping the dirty flags of the
    /// survivors and flagging every ball that lost points and every point
    /// that lost balls.
    pub(crate) fn restrict_tracked(
        self,
        keep_ball: &[bool],
        keep_point: &[bool],
        db: &[bool],
        dp: &[bool],
    ) -> (Sub<'a>, Vec<bool>, Vec<bool>) {
        let (s, d) = self.restrict_impl(keep_ball, keep_point, Some((db, dp)));
        let (db, dp) = d.expect("tracked");
        (s, db, dp)
    }

    #[allow(clippy::type_complexity)]
    fn restrict_impl(
        self,
        keep_ball: &[bool],
        keep_point: &[bool],
        flags: Option<(&[bool], &[bool])>,
    ) -> (Sub<'a>, Option<(Vec<bool>, Vec<bool>)>) {
        let Sub {
            balls: old_balls,
            points: old_points,
            b_rows,
            b_idx,
            p_rows,
            p_idx,
            nnz: _,
        } = self;
        let (nb, np) = (old_balls.len(), old_points.len());
        let mut map = vec![NONE; np];
        let mut kept_points = Vec::new();
        for p in 0..np {
            if keep_point[p] {
                map[p] = kept_points.len() as u32;
                kept_points.push(p as u32);
            }
        }
        let kept_balls: Vec<u32> = (0..nb as u32).filter(|&b| keep_ball[b as usize]).collect();
        // When every point stays, the ball lists are kept as they are.
        let all_points = kept_points.len() == np;
        let (b_idx, kb_rows) = restrict_side(
            b_idx,
            kept_balls.iter().map(|&b| b_rows[b as usize]).collect(),
            (!all_points).then_some(&map[..]),
        );
        // Balls left without points are dropped; they add no entries.
        let mut balls = Vec::with_capacity(kept_balls.len());
        let mut new_b_rows = Vec::with_capacity(kept_balls.len());
        let mut new_db = Vec::new();
        let mut bmap = vec![NONE; nb];
        for (&b, &r) in kept_balls.iter().zip(&kb_rows) {
            let len = row_len(r);
            if len == 0 {
                continue;
            }
            let b = b as usize;
            bmap[b] = balls.len() as u32;
            balls.push(old_balls[b]);
            new_b_rows.push(r);
            if let Some((db, _)) = flags {
                new_db.push(db[b] || len < row_len(b_rows[b]));
            }
        }
        // The other direction by filtering (order-preserving), not by
        // transposing.
        let all_balls = balls.len() == nb;
        let (p_idx, new_p_rows) = restrict_side(
            p_idx,
            kept_points.iter().map(|&p| p_rows[p as usize]).collect(),
            (!all_balls).then_some(&bmap[..]),
        );
        let s = Sub {
            balls,
            points: kept_points
                .iter()
                .map(|&p| old_points[p as usize])
                .collect(),
            nnz: new_b_rows.iter().map(|&r| row_len(r)).sum(),
            b_rows: new_b_rows,
            b_idx,
            p_rows: new_p_rows,
            p_idx,
        };
        debug_assert_eq!(s.nnz, s.p_rows.iter().map(|&r| row_len(r)).sum::<usize>());
        debug_assert!((0..s.np()).all(|p| s.point_len(p) > 0));
        let flags = flags.map(|(_, dp)| {
            let new_dp = (0..s.np())
                .map(|q| {
                    let p = kept_points[q] as usize;
                    dp[p] || s.point_len(q) < row_len(p_rows[p])
                })
                .collect();
            (new_db, new_dp)
        });
        (s, flags)
    }

    /// Removes local ball `b` together with every point it covers (a
    /// greedy pick), flagging what changed for the next reduction.
    pub(crate) fn without_ball_and_its_points(self, b: usize) -> (Sub<'a>, Vec<bool>, Vec<bool>) {
        self.without_balls_and_their_points(&[b])
    }

    /// Removes the local balls `picked` together with every point they
    /// cover (a batch of greedy picks), flagging what changed for the next
    /// reduction.
    pub(crate) fn without_balls_and_their_points(
        self,
        picked: &[usize],
    ) -> (Sub<'a>, Vec<bool>, Vec<bool>) {
        let mut keep_ball = vec![true; self.nb()];
        let mut keep_point = vec![true; self.np()];
        for &b in picked {
            keep_ball[b] = false;
            for &p in self.ball(b) {
                keep_point[p as usize] = false;
            }
        }
        let (nb, np) = (self.nb(), self.np());
        self.restrict_tracked(&keep_ball, &keep_point, &vec![false; nb], &vec![false; np])
    }

    /// Connected components of the bipartite ball-point graph, each as its
    /// own subproblem, ordered by their lowest global ball index.
    pub(crate) fn split(self) -> Vec<Sub<'a>> {
        let nb = self.nb();
        let mut comp_b = vec![NONE; nb];
        let mut comp_p = vec![NONE; self.np()];
        let mut ncomp = 0u32;
        let mut stack = Vec::new();
        for s in 0..nb {
            if comp_b[s] != NONE {
                continue;
            }
            comp_b[s] = ncomp;
            stack.push(s as u32);
            while let Some(b) = stack.pop() {
                for &p in self.ball(b as usize) {
                    if comp_p[p as usize] != NONE {
                        continue;
                    }
                    comp_p[p as usize] = ncomp;
                    for &c in self.point(p as usize) {
                        if comp_b[c as usize] == NONE {
                            comp_b[c as usize] = ncomp;
                            stack.push(c);
                        }
                    }
                }
            }
            ncomp += 1;
        }
        if ncomp <= 1 {
            return if self.is_empty() {
                Vec::new()
            } else {
                vec![self]
            };
        }
        let nc = ncomp as usize;
        let mut local = vec![0u32; self.np()];
        type Part = (Vec<u32>, Vec<u32>, Vec<u32>, Vec<u32>);
        let mut parts: Vec<Part> = (0..nc)
            .map(|_| (Vec::new(), Vec::new(), vec![0u32], Vec::new()))
            .collect();
        for p in 0..self.np() {
            let c = comp_p[p] as usize;
            local[p] = parts[c].1.len() as u32;
            parts[c].1.push(self.points[p]);
        }
        for b in 0..nb {
            let c = comp_b[b] as usize;
            let part = &mut parts[c];
            part.0.push(self.balls[b]);
            part.3
                .extend(self.ball(b).iter().map(|&p| local[p as usize]));
            part.2.push(part.3.len() as u32);
        }
        parts
            .into_iter()
            .map(|(balls, points, off, idx)| Sub::from_parts(balls, points, off, idx))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The parallel filter (above `PARALLEL_NNZ` entries, rows in chunks
    /// with gaps between them) gives every row the entries of a plain
    /// per-row filter, in order, on any number of threads.
    #[test]
    fn filtered_rows_are_the_plain_filter() {
        let mut rng = crate::cover::Lcg(31);
        let (cols, nrows) = (4000u32, 6000usize);
        let mut idx = Vec::new();
        let mut rows = Vec::new();
        for _ in 0..nrows {
            let mut row: Vec<u32> = (0..rng.next(400))
                .map(|_| rng.next(cols as u64) as u32)
                .collect();
            row.sort_unstable();
            row.dedup();
            let at = idx.len() as u32;
            idx.extend(&row);
            // Every third row is left out, so the kept rows have gaps.
            if rng.next(3) != 0 {
                rows.push([at, idx.len() as u32]);
            }
        }
        assert!(rows.iter().map(|&r| row_len(r)).sum::<usize>() > 2 * PARALLEL_NNZ);
        let mut next = 0u32;
        let map: Vec<u32> = (0..cols)
            .map(|_| {
                if rng.next(4) == 0 {
                    NONE
                } else {
                    next += 1;
                    next - 1
                }
            })
            .collect();
        for m in [None, Some(&map[..])] {
            let want: Vec<Vec<u32>> = rows
                .iter()
                .map(|&r| {
                    idx[r[0] as usize..r[1] as usize]
                        .iter()
                        .map(|&x| m.map_or(x, |m| m[x as usize]))
                        .filter(|&y| y != NONE)
                        .collect()
                })
                .collect();
            for threads in [1, 3] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let (out, got) = pool.install(|| filter_rows(&rows, &idx, m));
                assert_eq!(got.len(), rows.len());
                assert!(got.windows(2).all(|w| w[0][1] <= w[1][0]), "rows in order");
                for (r, w) in got.iter().zip(&want) {
                    assert_eq!(
                        &out[r[0] as usize..r[1] as usize],
                        &w[..],
                        "{threads} threads"
                    );
                }
            }
        }
    }

    /// Restricting an owned subproblem in place (parallel above
    /// `PARALLEL_NNZ` entries, with and without compaction) gives the same
    /// matrix as restricting a borrowed one into fresh arrays, on any number
    /// of threads.
    #[test]
    fn in_place_restriction_is_the_fresh_one() {
        let (nb, np) = (3000usize, 2000usize);
        let mut rng = crate::cover::Lcg(5);
        let mut next = |n: u64| rng.next(n);
        let lists: Vec<Vec<u32>> = (0..nb)
            .map(|_| (0..200).map(|_| next(np as u64) as u32).collect())
            .chain((0..np as u32).map(|p| vec![p]))
            .collect();
        let inst = Instance::from_ball_lists(np, &lists).unwrap();
        assert!(inst.nonzeros() > 2 * PARALLEL_NNZ);
        let masks: Vec<(Vec<bool>, Vec<bool>)> = [(50, 1000), (1000, 3), (2, 2)]
            .iter()
            .map(|&(kb, kp)| {
                (
                    // The singleton balls stay, so every point keeps a ball.
                    (0..nb + np).map(|b| b >= nb || next(kb) != 0).collect(),
                    (0..np).map(|_| next(kp) != 0).collect(),
                )
            })
            .collect();
        let rows = |s: &Sub| -> Vec<Vec<u32>> {
            (0..s.nb())
                .map(|b| s.ball(b).to_vec())
                .chain((0..s.np()).map(|p| s.point(p).to_vec()))
                .collect()
        };
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut s =
                    Sub::from_instance(&inst).restrict(&vec![true; nb + np], &vec![true; np]);
                for (kb, kp) in &masks {
                    let (kb, kp) = (&kb[..s.nb()], &kp[..s.np()]);
                    let fresh = Sub {
                        b_idx: Cow::Borrowed(&s.b_idx),
                        p_idx: Cow::Borrowed(&s.p_idx),
                        ..s.clone()
                    }
                    .restrict(kb, kp);
                    let want = (rows(&fresh), fresh.balls, fresh.points, fresh.nnz);
                    s = s.restrict(kb, kp);
                    assert_eq!(rows(&s), want.0, "{threads} threads");
                    assert_eq!((&s.balls, &s.points), (&want.1, &want.2));
                    assert_eq!(s.nnz(), want.3);
                }
            });
        }
    }
}
