//! A kd-tree over the corners of every triangle, for Lemma 1's range
//! search with a radius per triangle: each (corner, triangle) pair carries
//! its own squared search radius, a corner the largest of its triangles',
//! and a node the largest below it, against which it is pruned. One
//! traversal finds, around a point `c`, every triangle with a corner
//! within that triangle's radius of `c`.

use crate::geom::{self, Aabb, Point3};

const LEAF: usize = 8;
const NONE: u32 = u32::MAX;

#[derive(Clone, Debug)]
struct Node {
    bounds: Aabb,
    /// The largest squared radius of a corner below.
    r2: f64,
    start: u32,
    end: u32,
    left: u32,
    right: u32,
}

/// A corner: a mesh vertex with its triangles.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Corner {
    pub pos: Point3,
    /// The largest squared search radius of its triangles.
    pub r2: f64,
    /// Range in the tree's list of (triangle, squared search radius).
    pub tris: (u32, u32),
}

#[derive(Clone, Debug, Default)]
pub(crate) struct CornerTree {
    corners: Vec<Corner>,
    tris: Vec<(u32, f64)>,
    nodes: Vec<Node>,
}

impl CornerTree {
    /// `corners` with their ranges in `tris`.
    pub(crate) fn new(mut corners: Vec<Corner>, tris: Vec<(u32, f64)>) -> Self {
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
    pub(crate) fn triangles(&self) -> impl Iterator<Item = u32> + '_ {
        self.tris.iter().map(|&(t, _)| t)
    }

    /// Renames every triangle `t` to `rename[t]`.
    pub(crate) fn rename_triangles(&mut self, rename: &[u32]) {
        for (t, _) in &mut self.tris {
            *t = rename[*t as usize];
        }
    }

    /// Calls `f` with `|q - c|^2` and the triangle for every (corner `q`,
    /// triangle) pair with `|q - c|^2` at most the pair's squared radius.
    pub(crate) fn for_each_within(&self, c: Point3, mut f: impl FnMut(f64, u32)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0u32; 64];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if node.bounds.distance2(c) > node.r2 {
                continue;
            }
            if node.left == NONE {
                for e in &self.corners[node.start as usize..node.end as usize] {
                    let d2 = geom::dist2(e.pos, c);
                    if d2 <= e.r2 {
                        for &(t, r2) in &self.tris[e.tris.0 as usize..e.tris.1 as usize] {
                            if d2 <= r2 {
                                f(d2, t);
                            }
                        }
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
    let mut bounds = Aabb::EMPTY;
    let mut r2 = 0.0f64;
    for e in corners.iter() {
        bounds.grow(&Aabb::point(e.pos));
        r2 = r2.max(e.r2);
    }
    let id = nodes.len() as u32;
    let n = corners.len();
    nodes.push(Node {
        bounds,
        r2,
        start: offset as u32,
        end: (offset + n) as u32,
        left: NONE,
        right: NONE,
    });
    if n > LEAF {
        let k = bounds.longest_axis();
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
