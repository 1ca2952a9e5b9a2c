//! A subproblem: a compact incidence matrix over a subset of the balls and
//! points, with local indices mapped to the instance's global ones. Local
//! order follows global order, so "lowest local index" is "lowest global
//! index" and every tie-break is deterministic.
//!
//! The CSR arrays are copy-on-write: the subproblem of a whole instance
//! borrows the instance's arrays (at large offsets they hold tens of
//! millions of entries, and the first reduction removes most of them), every
//! restriction owns its (smaller) arrays.

#![allow(clippy::needless_range_loop)] // index loops over parallel arrays

use std::borrow::Cow;

use rayon::prelude::*;

use super::instance::{transpose, Instance};

const NONE: u32 = u32::MAX;

/// Restrictions with at least this many entries filter their rows in
/// parallel (below it the threads cost more than they save).
const PARALLEL_NNZ: usize = 1 << 18;

#[derive(Clone, Debug, Default)]
pub(crate) struct Sub<'a> {
    /// Global ball index of each local ball, ascending.
    pub balls: Vec<u32>,
    /// Global point index of each local point, ascending.
    pub points: Vec<u32>,
    b_off: Cow<'a, [u32]>,
    b_idx: Cow<'a, [u32]>,
    p_off: Cow<'a, [u32]>,
    p_idx: Cow<'a, [u32]>,
}

/// The rows `rows` of the CSR matrix `(off, idx)`, each entry mapped
/// through `map` and dropped when it maps to `NONE` (`map = None`: every
/// entry kept as it is, a plain copy): the concatenated entries and the
/// length of each new row. Large inputs are filtered in parallel chunks of
/// rows and concatenated in order, so the result does not depend on the
/// number of threads.
fn filter_rows(
    rows: &[u32],
    off: &[u32],
    idx: &[u32],
    map: Option<&[u32]>,
) -> (Vec<u32>, Vec<u32>) {
    let row = |r: u32| &idx[off[r as usize] as usize..off[r as usize + 1] as usize];
    let one = |rows: &[u32]| {
        let total: usize = rows.iter().map(|&r| row(r).len()).sum();
        let mut lens = Vec::with_capacity(rows.len());
        let Some(map) = map else {
            let mut out = Vec::with_capacity(total);
            for &r in rows {
                out.extend_from_slice(row(r));
                lens.push(row(r).len() as u32);
            }
            return (out, lens);
        };
        // Written branch-free into a buffer sized for every entry: each
        // entry is stored, and the cursor only advances over kept ones.
        let mut out = vec![0u32; total];
        let mut w = 0;
        for &r in rows {
            let start = w;
            for &x in row(r) {
                let y = map[x as usize];
                out[w] = y;
                w += (y != NONE) as usize;
            }
            lens.push((w - start) as u32);
        }
        out.truncate(w);
        (out, lens)
    };
    let nnz: usize = rows.iter().map(|&r| row(r).len()).sum();
    if nnz < PARALLEL_NNZ {
        return one(rows);
    }
    let chunk = rows.len().div_ceil(4 * rayon::current_num_threads()).max(1);
    let parts: Vec<(Vec<u32>, Vec<u32>)> = rows.par_chunks(chunk).map(one).collect();
    let mut out = Vec::with_capacity(parts.iter().map(|p| p.0.len()).sum());
    let mut lens = Vec::with_capacity(rows.len());
    for (o, l) in parts {
        out.extend_from_slice(&o);
        lens.extend_from_slice(&l);
    }
    (out, lens)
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
            b_off: Cow::Borrowed(off),
            b_idx: Cow::Borrowed(idx),
            p_off: Cow::Borrowed(p_off),
            p_idx: Cow::Borrowed(p_idx),
        };
        if (0..s.nb()).any(|b| s.ball_len(b) == 0) {
            // Drop empty balls, so that every ball has a point.
            s.restrict(&vec![true; s.nb()], &vec![true; s.np()])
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
            b_off: Cow::Owned(b_off),
            b_idx: Cow::Owned(b_idx),
            p_off: Cow::Owned(p_off),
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
        self.b_idx.len()
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Local points of local ball `b`, sorted.
    #[inline]
    pub(crate) fn ball(&self, b: usize) -> &[u32] {
        &self.b_idx[self.b_off[b] as usize..self.b_off[b + 1] as usize]
    }

    /// Local balls of local point `p`, sorted.
    #[inline]
    pub(crate) fn point(&self, p: usize) -> &[u32] {
        &self.p_idx[self.p_off[p] as usize..self.p_off[p + 1] as usize]
    }

    #[inline]
    pub(crate) fn ball_len(&self, b: usize) -> usize {
        (self.b_off[b + 1] - self.b_off[b]) as usize
    }

    #[inline]
    pub(crate) fn point_len(&self, p: usize) -> usize {
        (self.p_off[p + 1] - self.p_off[p]) as usize
    }

    /// The submatrix of kept balls and kept points; balls left without
    /// points are dropped (an empty ball is dominated by any other).
    pub(crate) fn restrict(&self, keep_ball: &[bool], keep_point: &[bool]) -> Sub<'static> {
        self.restrict_impl(keep_ball, keep_point, None).0
    }

    /// As [`restrict`](Self::restrict), also mapping the dirty flags of the
    /// survivors and flagging every ball that lost points and every point
    /// that lost balls.
    pub(crate) fn restrict_tracked(
        &self,
        keep_ball: &[bool],
        keep_point: &[bool],
        db: &[bool],
        dp: &[bool],
    ) -> (Sub<'static>, Vec<bool>, Vec<bool>) {
        let (s, d) = self.restrict_impl(keep_ball, keep_point, Some((db, dp)));
        let (db, dp) = d.expect("tracked");
        (s, db, dp)
    }

    #[allow(clippy::type_complexity)]
    fn restrict_impl(
        &self,
        keep_ball: &[bool],
        keep_point: &[bool],
        flags: Option<(&[bool], &[bool])>,
    ) -> (Sub<'static>, Option<(Vec<bool>, Vec<bool>)>) {
        let mut map = vec![NONE; self.np()];
        let mut kept_points = Vec::new();
        for p in 0..self.np() {
            if keep_point[p] {
                map[p] = kept_points.len() as u32;
                kept_points.push(p as u32);
            }
        }
        let kept_balls: Vec<u32> = (0..self.nb() as u32)
            .filter(|&b| keep_ball[b as usize])
            .collect();
        // When every point stays, the ball lists are copied, not mapped.
        let all_points = kept_points.len() == self.np();
        let (b_idx, b_lens) = filter_rows(
            &kept_balls,
            &self.b_off,
            &self.b_idx,
            (!all_points).then_some(&map[..]),
        );
        // Balls left without points are dropped; they add no entries.
        let mut balls = Vec::with_capacity(kept_balls.len());
        let mut b_off = Vec::with_capacity(kept_balls.len() + 1);
        b_off.push(0u32);
        let mut new_db = Vec::new();
        let mut bmap = vec![NONE; self.nb()];
        for (&b, &len) in kept_balls.iter().zip(&b_lens) {
            if len == 0 {
                continue;
            }
            let b = b as usize;
            bmap[b] = balls.len() as u32;
            balls.push(self.balls[b]);
            b_off.push(b_off.last().unwrap() + len);
            if let Some((db, _)) = flags {
                new_db.push(db[b] || (len as usize) < self.ball_len(b));
            }
        }
        // The other direction by filtering (order-preserving), not by
        // transposing.
        let all_balls = balls.len() == self.nb();
        let (p_idx, p_lens) = filter_rows(
            &kept_points,
            &self.p_off,
            &self.p_idx,
            (!all_balls).then_some(&bmap[..]),
        );
        let mut p_off = Vec::with_capacity(kept_points.len() + 1);
        p_off.push(0u32);
        for &len in &p_lens {
            p_off.push(p_off.last().unwrap() + len);
        }
        let s = Sub {
            balls,
            points: kept_points
                .iter()
                .map(|&p| self.points[p as usize])
                .collect(),
            b_off: Cow::Owned(b_off),
            b_idx: Cow::Owned(b_idx),
            p_off: Cow::Owned(p_off),
            p_idx: Cow::Owned(p_idx),
        };
        debug_assert_eq!(s.p_idx.len(), s.b_idx.len());
        debug_assert!((0..s.np()).all(|p| s.point_len(p) > 0));
        let flags = flags.map(|(_, dp)| {
            let new_dp = (0..s.np())
                .map(|q| {
                    let p = kept_points[q] as usize;
                    dp[p] || s.point_len(q) < self.point_len(p)
                })
                .collect();
            (new_db, new_dp)
        });
        (s, flags)
    }

    /// Removes local ball `b` together with every point it covers (a
    /// greedy pick), flagging what changed for the next reduction.
    pub(crate) fn without_ball_and_its_points(
        &self,
        b: usize,
    ) -> (Sub<'static>, Vec<bool>, Vec<bool>) {
        let mut keep_ball = vec![true; self.nb()];
        keep_ball[b] = false;
        let mut keep_point = vec![true; self.np()];
        for &p in self.ball(b) {
            keep_point[p as usize] = false;
        }
        self.restrict_tracked(
            &keep_ball,
            &keep_point,
            &vec![false; self.nb()],
            &vec![false; self.np()],
        )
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
