//! One kd-tree over the corners of every triangle, where each corner entry
//! carries its triangles' size class: a node is pruned against the
//! critical radius of the largest class below it, an entry is tested
//! against its own class's radius. One traversal per label instead of one
//! per class.

use crate::geom::{self, Point3};

const LEAF: usize = 8;
const NONE: u32 = u32::MAX;

#[derive(Clone, Debug)]
struct Node {
    lo: Point3,
    hi: Point3,
    start: u32,
    end: u32,
    left: u32,
    right: u32,
    /// The smallest class index below (the largest triangles: classes are
    /// numbered from the largest).
    class: u8,
}

/// A corner: a mesh vertex with the triangles of one size class at it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Corner {
    pub pos: Point3,
    pub class: u8,
    /// Range in the tree's triangle list.
    pub tris: (u32, u32),
}

#[derive(Clone, Debug, Default)]
pub(crate) struct CornerTree {
    corners: Vec<Corner>,
    tris: Vec<u32>,
    nodes: Vec<Node>,
}

impl CornerTree {
    /// `entries`: (vertex position, class, triangles of that class at it).
    pub(crate) fn new(mut corners: Vec<Corner>, tris: Vec<u32>) -> Self {
        let mut nodes = Vec::new();
        if !corners.is_empty() {
            build(&mut corners, 0, &mut nodes);
        }
        // The triangle lists in the corners' (tree) order, so that a query
        // reads them from a few runs of memory.
        let mut in_tree_order = Vec::with_capacity(tris.len());
        for c in &mut corners {
            let start = in_tree_order.len() as u32;
            in_tree_order.extend_from_slice(&tris[c.tris.0 as usize..c.tris.1 as usize]);
            c.tris = (start, in_tree_order.len() as u32);
        }
        CornerTree {
            corners,
            tris: in_tree_order,
            nodes,
        }
    }

    /// Every corner's triangles, corner after corner in tree order.
    pub(crate) fn triangles(&self) -> &[u32] {
        &self.tris
    }

    /// Renames every triangle `t` to `rename[t]`.
    pub(crate) fn rename_triangles(&mut self, rename: &[u32]) {
        for t in &mut self.tris {
            *t = rename[*t as usize];
        }
    }

    /// Calls `f` with `|q - c|^2`, the class `k` and the triangles of every
    /// corner `q` of class `k` with `|q - c|^2 <= rho2[k]`. `rho2` must not
    /// decrease towards class 0.
    pub(crate) fn for_each_within(
        &self,
        c: Point3,
        rho2: &[f64],
        mut f: impl FnMut(f64, u8, &[u32]),
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0u32; 64];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            let mut dmin = 0.0;
            for ((&lo, &hi), &ck) in node.lo.iter().zip(&node.hi).zip(&c) {
                let d = (lo - ck).max(ck - hi).max(0.0);
                dmin += d * d;
            }
            if dmin > rho2[node.class as usize] {
                continue;
            }
            if node.left == NONE {
                for e in &self.corners[node.start as usize..node.end as usize] {
                    let d2 = geom::dist2(e.pos, c);
                    if d2 <= rho2[e.class as usize] {
                        f(
                            d2,
                            e.class,
                            &self.tris[e.tris.0 as usize..e.tris.1 as usize],
                        );
                    }
                }
            } else {
                stack[top] = node.right;
                stack[top + 1] = node.left;
                top += 2;
            }
        }
    }
}

fn build(corners: &mut [Corner], offset: usize, nodes: &mut Vec<Node>) -> u32 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut class = u8::MAX;
    for e in corners.iter() {
        for k in 0..3 {
            lo[k] = lo[k].min(e.pos[k]);
            hi[k] = hi[k].max(e.pos[k]);
        }
        class = class.min(e.class);
    }
    let id = nodes.len() as u32;
    let n = corners.len();
    nodes.push(Node {
        lo,
        hi,
        start: offset as u32,
        end: (offset + n) as u32,
        left: NONE,
        right: NONE,
        class,
    });
    if n > LEAF {
        let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let k = if ext[0] >= ext[1] && ext[0] >= ext[2] {
            0
        } else if ext[1] >= ext[2] {
            1
        } else {
            2
        };
        let mid = n / 2;
        // Ties broken by the corner's unique triangle-list start: a total
        // order, so the tree does not depend on the input order.
        corners.select_nth_unstable_by_key(mid, |c| (geom::ordered_bits(c.pos[k]), c.tris.0));
        let (left, right) = corners.split_at_mut(mid);
        let l = build(left, offset, nodes);
        let r = build(right, offset + mid, nodes);
        nodes[id as usize].left = l;
        nodes[id as usize].right = r;
    }
    id
}
