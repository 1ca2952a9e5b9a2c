//! A static kd-tree over points for ball range queries. Points are stored
//! in tree order (a leaf's points are contiguous), and nodes keep their
//! bounding boxes, so a node entirely inside the query ball is reported
//! without testing its points one by one (large offsets give balls with
//! thousands of points).

use crate::geom::{Ball, Point3};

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

/// A static kd-tree over a copy of a point set. Queries report the points'
/// original indices.
#[derive(Clone, Debug, Default)]
pub struct KdTree {
    /// The points, permuted into tree order.
    points: Vec<Point3>,
    /// `ids[i]` is the original index of `points[i]`.
    ids: Vec<u32>,
    nodes: Vec<Node>,
}

fn bbox_of(entries: &[(Point3, u32)]) -> (Point3, Point3) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (p, _) in entries {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

impl KdTree {
    /// Builds the tree over a copy of `points` (at most `u32::MAX` of them).
    pub fn new(points: &[Point3]) -> Self {
        let mut order: Vec<(Point3, u32)> = points
            .iter()
            .enumerate()
            .map(|(i, &p)| (p, i as u32))
            .collect();
        let mut nodes = Vec::new();
        if !order.is_empty() {
            build(&mut order, 0, &mut nodes);
        }
        KdTree {
            points: order.iter().map(|e| e.0).collect(),
            ids: order.iter().map(|e| e.1).collect(),
            nodes,
        }
    }

    /// Number of points in the tree.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the tree holds no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Appends to `out` the original index of every point `p` with
    /// `|p - c|^2 <= r2`, in tree order (deterministic).
    ///
    /// ```
    /// use ballcover::geom::kdtree::KdTree;
    /// let pts: Vec<[f64; 3]> = (0..100).map(|i| [i as f64, 0.0, 0.0]).collect();
    /// let tree = KdTree::new(&pts);
    /// let mut out = Vec::new();
    /// tree.within([10.0, 0.0, 0.0], 4.0, &mut out);
    /// out.sort();
    /// assert_eq!(out, vec![8, 9, 10, 11, 12]);
    /// ```
    pub fn within(&self, c: Point3, r2: f64, out: &mut Vec<u32>) {
        self.visit(c, r2, |ids| out.extend_from_slice(ids));
    }

    /// The number of points `p` with `|p - c|^2 <= r2`: what
    /// [`KdTree::within`] would append, counted without listing them (a
    /// node inside the ball adds its size at once), for estimating the
    /// size of an incidence matrix before building it.
    ///
    /// ```
    /// use ballcover::geom::kdtree::KdTree;
    /// let pts: Vec<[f64; 3]> = (0..100).map(|i| [i as f64, 0.0, 0.0]).collect();
    /// let tree = KdTree::new(&pts);
    /// assert_eq!(tree.count_within([10.0, 0.0, 0.0], 4.0), 5);
    /// assert_eq!(tree.count_within([50.0, 0.0, 0.0], 1e6), 100);
    /// ```
    pub fn count_within(&self, c: Point3, r2: f64) -> usize {
        let mut n = 0;
        self.visit(c, r2, |ids| n += ids.len());
        n
    }

    /// The traversal of [`KdTree::within`]: `take` gets the ids of a node
    /// inside the ball at once, and each point of a leaf that passes the
    /// per-point test alone.
    #[inline]
    fn visit(&self, c: Point3, r2: f64, mut take: impl FnMut(&[u32])) {
        self.visit_where(
            c,
            r2,
            |_| true,
            |found| match found {
                Found::Node(_, ids) => take(ids),
                Found::Point(q) => take(std::slice::from_ref(&self.ids[q])),
            },
        );
    }

    /// The traversal behind every query: nodes for which `enter` is false
    /// are skipped; `report` gets each node inside the ball and the tree
    /// position of each leaf point that passes the per-point test.
    #[inline]
    fn visit_where(
        &self,
        c: Point3,
        r2: f64,
        enter: impl Fn(u32) -> bool,
        mut report: impl FnMut(Found<'_>),
    ) {
        if self.nodes.is_empty() || r2.is_nan() || r2 < 0.0 {
            return;
        }
        // Whole-node acceptance only with a relative margin, so that it
        // never accepts a point that the per-point test would reject.
        let inner = r2 * (1.0 - 1e-9);
        // Depth-first with the right child pushed first: the stack never
        // holds more than one entry per level (the tree is balanced, so a
        // few dozen levels cover any u32 point count).
        let mut stack = [0u32; 64];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let id = stack[top];
            if !enter(id) {
                continue;
            }
            let node = &self.nodes[id as usize];
            let (mut dmin, mut dmax) = (0.0, 0.0);
            for ((&lo, &hi), &ck) in node.lo.iter().zip(&node.hi).zip(&c) {
                let d = max(max(lo - ck, ck - hi), 0.0);
                dmin += d * d;
                let f = max((ck - lo).abs(), (hi - ck).abs());
                dmax += f * f;
            }
            if dmin > r2 {
                continue;
            }
            let (s, e) = (node.start as usize, node.end as usize);
            if dmax <= inner {
                report(Found::Node(id, &self.ids[s..e]));
            } else if node.left == NONE {
                for i in s..e {
                    if crate::geom::dist2(self.points[i], c) <= r2 {
                        report(Found::Point(i));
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

/// What a traversal reports: a node inside the ball (its index and its
/// points' ids), or the tree position of a leaf point inside it.
enum Found<'a> {
    Node(u32, &'a [u32]),
    Point(usize),
}

/// Which points of a [`KdTree`] are still live, with the live count of
/// every node, so that counting the live points in a ball skips dead
/// subtrees and adds live nodes inside the ball at once (the streaming
/// greedy's recounts, over balls of thousands of points that are mostly
/// covered already). Made by [`KdTree::live`].
#[derive(Clone, Debug)]
pub struct Live {
    /// Live points under each node.
    counts: Vec<u32>,
    /// Per tree position: live.
    alive: Vec<bool>,
    /// Per original index: its tree position.
    position: Vec<u32>,
    /// Per tree position: the leaf holding it.
    leaf: Vec<u32>,
    /// Per node: its parent (`NONE` for the root).
    parent: Vec<u32>,
}

impl KdTree {
    /// Every point live.
    ///
    /// ```
    /// use ballcover::geom::kdtree::KdTree;
    /// let pts: Vec<[f64; 3]> = (0..100).map(|i| [i as f64, 0.0, 0.0]).collect();
    /// let tree = KdTree::new(&pts);
    /// let mut live = tree.live();
    /// assert_eq!(tree.count_live_within(&live, [10.0, 0.0, 0.0], 4.0), 5);
    /// tree.kill(&mut live, 9);
    /// tree.kill(&mut live, 9);
    /// assert_eq!(tree.count_live_within(&live, [10.0, 0.0, 0.0], 4.0), 4);
    /// assert!(!live.is_alive(9) && live.is_alive(10));
    /// ```
    pub fn live(&self) -> Live {
        let mut parent = vec![NONE; self.nodes.len()];
        let mut leaf = vec![0u32; self.points.len()];
        for (i, n) in self.nodes.iter().enumerate() {
            if n.left == NONE {
                for q in n.start..n.end {
                    leaf[q as usize] = i as u32;
                }
            } else {
                parent[n.left as usize] = i as u32;
                parent[n.right as usize] = i as u32;
            }
        }
        let mut position = vec![0u32; self.points.len()];
        for (q, &id) in self.ids.iter().enumerate() {
            position[id as usize] = q as u32;
        }
        Live {
            counts: self.nodes.iter().map(|n| n.end - n.start).collect(),
            alive: vec![true; self.points.len()],
            position,
            leaf,
            parent,
        }
    }

    /// Marks the point with original index `id` dead (nothing if it is
    /// already).
    pub fn kill(&self, live: &mut Live, id: u32) {
        let q = live.position[id as usize] as usize;
        if !std::mem::replace(&mut live.alive[q], false) {
            return;
        }
        let mut node = live.leaf[q];
        while node != NONE {
            live.counts[node as usize] -= 1;
            node = live.parent[node as usize];
        }
    }

    /// The number of live points `p` with `|p - c|^2 <= r2`, by the test of
    /// [`KdTree::within`].
    pub fn count_live_within(&self, live: &Live, c: Point3, r2: f64) -> usize {
        let mut n = 0;
        self.visit_where(
            c,
            r2,
            |node| live.counts[node as usize] > 0,
            |found| match found {
                Found::Node(node, _) => n += live.counts[node as usize] as usize,
                Found::Point(q) => n += usize::from(live.alive[q]),
            },
        );
        n
    }
}

impl Live {
    /// Whether the point with original index `id` is live.
    pub fn is_alive(&self, id: u32) -> bool {
        self.alive[self.position[id as usize] as usize]
    }
}

/// The larger of `a` and `b` by one comparison (one instruction, where
/// `f64::max` also orders NaN). Only for the node bounds of
/// [`KdTree::within`]: with a NaN centre every bound is NaN or 0 either
/// way, and the per-point test rejects every point, as before.
#[inline]
fn max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Builds the subtree over `order[..]`, whose first element is at `offset`
/// in the whole array; returns the node's index.
fn build(order: &mut [(Point3, u32)], offset: usize, nodes: &mut Vec<Node>) -> u32 {
    let (lo, hi) = bbox_of(order);
    let id = nodes.len() as u32;
    let n = order.len();
    nodes.push(Node {
        lo,
        hi,
        start: offset as u32,
        end: (offset + n) as u32,
        left: NONE,
        right: NONE,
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
        // Ties broken by index, so the tree is a function of the input.
        order.select_nth_unstable_by(mid, |a, b| a.0[k].total_cmp(&b.0[k]).then(a.1.cmp(&b.1)));
        let (left, right) = order.split_at_mut(mid);
        let l = build(left, offset, nodes);
        let r = build(right, offset + mid, nodes);
        nodes[id as usize].left = l;
        nodes[id as usize].right = r;
    }
    id
}

/// The balls (grown by an offset) that hold a point: `|p - c|^2 <= (r +
/// eps)^2`, the incidence's distance rule. Their centres are in one kd-tree per class of grown
/// radius (a factor of two wide), each searched to its largest radius: a
/// single tree searched to the largest radius of all would list every
/// centre near a point whenever one ball is huge (the scale bench's five
/// million vertices: 25 s a round for a few thousand points).
pub struct BallIndex<'a> {
    poles: &'a [Ball],
    eps: f64,
    /// `(largest grown radius, the class's balls, a tree over their centres)`.
    classes: Vec<(f64, Vec<u32>, KdTree)>,
}

impl<'a> BallIndex<'a> {
    /// Indexes `balls`, each grown by `eps`.
    pub fn new(poles: &'a [Ball], eps: f64) -> BallIndex<'a> {
        let mut by_class: std::collections::BTreeMap<i32, Vec<u32>> = Default::default();
        for (b, ball) in poles.iter().enumerate() {
            let r = ball.radius + eps;
            if r.is_finite() && r >= 0.0 && ball.center.iter().all(|x| x.is_finite()) {
                // Radii at or below the smallest positive f64 share a class.
                let class = r.max(f64::MIN_POSITIVE).log2().floor() as i32;
                by_class.entry(class).or_default().push(b as u32);
            }
        }
        let classes = by_class
            .into_values()
            .map(|balls| {
                let reach = balls
                    .iter()
                    .map(|&b| poles[b as usize].radius + eps)
                    .fold(0.0, f64::max);
                let centres: Vec<Point3> =
                    balls.iter().map(|&b| poles[b as usize].center).collect();
                (reach, balls, KdTree::new(&centres))
            })
            .collect();
        BallIndex {
            poles,
            eps,
            classes,
        }
    }

    /// Appends the balls holding `p` to `out`, in no particular order.
    ///
    /// ```
    /// use ballcover::geom::{kdtree::BallIndex, Ball};
    /// let balls = [
    ///     Ball { center: [0.0; 3], radius: 100.0 },
    ///     Ball { center: [5.0, 0.0, 0.0], radius: 1.0 },
    ///     Ball { center: [9.0, 0.0, 0.0], radius: 1.0 },
    /// ];
    /// let index = BallIndex::new(&balls, 0.5);
    /// let mut out = Vec::new();
    /// index.holding([6.4, 0.0, 0.0], &mut out);
    /// out.sort();
    /// assert_eq!(out, vec![0, 1]);
    /// ```
    pub fn holding(&self, p: Point3, out: &mut Vec<u32>) {
        let mut near = Vec::new();
        for (reach, balls, tree) in &self.classes {
            near.clear();
            tree.within(p, reach * reach, &mut near);
            out.extend(near.iter().map(|&k| balls[k as usize]).filter(|&b| {
                let ball = self.poles[b as usize];
                let r = ball.radius + self.eps;
                super::dist2(p, ball.center) <= r * r
            }));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Live counts after random kills match a brute force over the live
    /// points, for random balls.
    #[test]
    fn live_counts_match_brute_force() {
        let mut rng = crate::geom::TestRng(777);
        let mut next = || rng.unit();
        let pts: Vec<Point3> = (0..3000).map(|_| [next(), next(), next()]).collect();
        let tree = KdTree::new(&pts);
        let mut live = tree.live();
        let mut alive = vec![true; pts.len()];
        for round in 0..6 {
            for _ in 0..400 {
                let q = (next() * pts.len() as f64) as usize % pts.len();
                tree.kill(&mut live, q as u32);
                alive[q] = false;
            }
            for k in 0..50 {
                let c = [next(), next(), next()];
                let r2 = ((k + round) as f64 / 50.0).powi(2) * 0.5;
                let want = (0..pts.len())
                    .filter(|&i| alive[i] && crate::geom::dist2(pts[i], c) <= r2)
                    .count();
                assert_eq!(tree.count_live_within(&live, c, r2), want);
            }
            assert!((0..pts.len()).all(|i| live.is_alive(i as u32) == alive[i]));
        }
    }

    #[test]
    fn within_matches_brute_force() {
        let mut x = 12345u64;
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let pts: Vec<Point3> = (0..2000).map(|_| [next(), next(), next()]).collect();
        let tree = KdTree::new(&pts);
        assert_eq!(tree.len(), 2000);
        for q in 0..200 {
            let c = [next(), next(), next()];
            let r2 = (q as f64 / 200.0).powi(2) * 0.3;
            let mut got = Vec::new();
            tree.within(c, r2, &mut got);
            got.sort_unstable();
            let want: Vec<u32> = (0..pts.len() as u32)
                .filter(|&i| crate::geom::dist2(pts[i as usize], c) <= r2)
                .collect();
            assert_eq!(got, want);
            assert_eq!(tree.count_within(c, r2), want.len());
        }
    }
}
