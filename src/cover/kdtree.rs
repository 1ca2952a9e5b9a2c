//! A small static kd-tree over points for ball range queries: nodes keep
//! their bounding boxes, so a node entirely inside the query ball is
//! reported without testing its points one by one (large offsets give balls
//! with thousands of points).

#![allow(clippy::needless_range_loop)] // index loops over parallel arrays

use crate::geom::Point3;

const LEAF: usize = 12;
const NONE: u32 = u32::MAX;

#[derive(Clone, Debug)]
struct Node {
    lo: Point3,
    hi: Point3,
    start: u32,
    end: u32,
    left: u32,
    right: u32,
}

/// The tree: a permutation of point indices and nodes covering ranges of it.
#[derive(Clone, Debug)]
pub(crate) struct KdTree<'a> {
    points: &'a [Point3],
    perm: Vec<u32>,
    nodes: Vec<Node>,
}

fn bbox(points: &[Point3], ids: &[u32]) -> (Point3, Point3) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &i in ids {
        let p = points[i as usize];
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

impl<'a> KdTree<'a> {
    /// Builds the tree (`points.len()` must fit in `u32`).
    pub(crate) fn new(points: &'a [Point3]) -> Self {
        let mut t = KdTree {
            points,
            perm: (0..points.len() as u32).collect(),
            nodes: Vec::new(),
        };
        if !points.is_empty() {
            t.build(0, points.len());
        }
        t
    }

    fn build(&mut self, start: usize, end: usize) -> u32 {
        let (lo, hi) = bbox(self.points, &self.perm[start..end]);
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            lo,
            hi,
            start: start as u32,
            end: end as u32,
            left: NONE,
            right: NONE,
        });
        if end - start > LEAF {
            let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
            let k = if ext[0] >= ext[1] && ext[0] >= ext[2] {
                0
            } else if ext[1] >= ext[2] {
                1
            } else {
                2
            };
            let mid = (start + end) / 2;
            let pts = self.points;
            self.perm[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
                pts[a as usize][k].total_cmp(&pts[b as usize][k])
            });
            let l = self.build(start, mid);
            let r = self.build(mid, end);
            self.nodes[id as usize].left = l;
            self.nodes[id as usize].right = r;
        }
        id
    }

    /// Appends to `out` every point `p` with `|p - c|^2 <= r2` (unsorted).
    pub(crate) fn within(&self, c: Point3, r2: f64, out: &mut Vec<u32>) {
        if self.nodes.is_empty() || r2.is_nan() || r2 < 0.0 {
            return;
        }
        // Whole-node acceptance only with a relative margin, so that it
        // never accepts a point that the per-point test would reject.
        let inner = r2 * (1.0 - 1e-9);
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            let (mut dmin, mut dmax) = (0.0, 0.0);
            for k in 0..3 {
                let a = node.lo[k] - c[k];
                let b = c[k] - node.hi[k];
                let d = a.max(b).max(0.0);
                dmin += d * d;
                let f = (c[k] - node.lo[k]).abs().max((node.hi[k] - c[k]).abs());
                dmax += f * f;
            }
            if dmin > r2 {
                continue;
            }
            let range = &self.perm[node.start as usize..node.end as usize];
            if dmax <= inner {
                out.extend_from_slice(range);
            } else if node.left == NONE {
                for &i in range {
                    if crate::geom::dist2(self.points[i as usize], c) <= r2 {
                        out.push(i);
                    }
                }
            } else {
                stack.push(node.right);
                stack.push(node.left);
            }
        }
    }
}
