//! A subproblem: a compact incidence matrix over a subset of the balls and
//! points, with local indices mapped to the instance's global ones. Local
//! order follows global order, so "lowest local index" is "lowest global
//! index" and every tie-break is deterministic.

#![allow(clippy::needless_range_loop)] // index loops over parallel arrays

use super::instance::{transpose, Instance};

const NONE: u32 = u32::MAX;

#[derive(Clone, Debug, Default)]
pub(crate) struct Sub {
    /// Global ball index of each local ball, ascending.
    pub balls: Vec<u32>,
    /// Global point index of each local point, ascending.
    pub points: Vec<u32>,
    b_off: Vec<u32>,
    b_idx: Vec<u32>,
    p_off: Vec<u32>,
    p_idx: Vec<u32>,
}

impl Sub {
    pub(crate) fn from_instance(inst: &Instance) -> Sub {
        let (off, idx) = inst.ball_csr();
        let (p_off, p_idx) = inst.point_csr();
        // Both directions are copied, not rebuilt (no transpose).
        let s = Sub {
            balls: (0..inst.num_balls() as u32).collect(),
            points: (0..inst.num_points() as u32).collect(),
            b_off: off.to_vec(),
            b_idx: idx.to_vec(),
            p_off: p_off.to_vec(),
            p_idx: p_idx.to_vec(),
        };
        if (0..s.nb()).any(|b| s.ball_len(b) == 0) {
            // Drop empty balls, so that every ball has a point.
            s.restrict(&vec![true; s.nb()], &vec![true; s.np()])
        } else {
            s
        }
    }

    fn from_parts(balls: Vec<u32>, points: Vec<u32>, b_off: Vec<u32>, b_idx: Vec<u32>) -> Sub {
        let (p_off, p_idx) = transpose(points.len(), &b_off, &b_idx);
        Sub {
            balls,
            points,
            b_off,
            b_idx,
            p_off,
            p_idx,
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
    pub(crate) fn restrict(&self, keep_ball: &[bool], keep_point: &[bool]) -> Sub {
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
    ) -> (Sub, Vec<bool>, Vec<bool>) {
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
    ) -> (Sub, Option<(Vec<bool>, Vec<bool>)>) {
        let mut map = vec![NONE; self.np()];
        let mut points = Vec::new();
        let mut old_point = Vec::new();
        for p in 0..self.np() {
            if keep_point[p] {
                map[p] = points.len() as u32;
                points.push(self.points[p]);
                old_point.push(p as u32);
            }
        }
        let mut balls = Vec::new();
        let mut b_off = vec![0u32];
        let mut b_idx = Vec::with_capacity(self.nnz());
        let mut new_db = Vec::new();
        let mut bmap = vec![NONE; self.nb()];
        for b in 0..self.nb() {
            if !keep_ball[b] {
                continue;
            }
            let start = b_idx.len();
            b_idx.extend(
                self.ball(b)
                    .iter()
                    .map(|&p| map[p as usize])
                    .filter(|&q| q != NONE),
            );
            if b_idx.len() > start {
                bmap[b] = balls.len() as u32;
                balls.push(self.balls[b]);
                b_off.push(b_idx.len() as u32);
                if let Some((db, _)) = flags {
                    new_db.push(db[b] || b_idx.len() - start < self.ball_len(b));
                }
            }
        }
        // The other direction by filtering (sequential, order-preserving),
        // not by transposing.
        let mut p_off = Vec::with_capacity(points.len() + 1);
        p_off.push(0u32);
        let mut p_idx = Vec::with_capacity(b_idx.len());
        for &p in &old_point {
            p_idx.extend(
                self.point(p as usize)
                    .iter()
                    .map(|&b| bmap[b as usize])
                    .filter(|&c| c != NONE),
            );
            p_off.push(p_idx.len() as u32);
        }
        let s = Sub {
            balls,
            points,
            b_off,
            b_idx,
            p_off,
            p_idx,
        };
        debug_assert_eq!(s.p_idx.len(), s.b_idx.len());
        debug_assert!((0..s.np()).all(|p| s.point_len(p) > 0));
        let flags = flags.map(|(_, dp)| {
            let new_dp = (0..s.np())
                .map(|q| {
                    let p = old_point[q] as usize;
                    dp[p] || s.point_len(q) < self.point_len(p)
                })
                .collect();
            (new_db, new_dp)
        });
        (s, flags)
    }

    /// Removes local ball `b` together with every point it covers (a
    /// greedy pick), flagging what changed for the next reduction.
    pub(crate) fn without_ball_and_its_points(&self, b: usize) -> (Sub, Vec<bool>, Vec<bool>) {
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
    pub(crate) fn split(self) -> Vec<Sub> {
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
