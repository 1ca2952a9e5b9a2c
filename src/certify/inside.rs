//! An inside/outside oracle independent of `label` and `solid`: ray parity
//! (or, for any mesh, the generalized winding number) over a
//! bounding-volume hierarchy of the triangles, in f64, and the distance to
//! the surface.
//!
//! The winding number is the signed count of the ray's crossings with the
//! mesh plus a cone over its boundary chain (every boundary edge `a -> b`
//! closed by the triangle `o, b, a` for a fixed apex `o`, which makes mesh
//! and cone a cycle), less the cone's solid angle. A cone triangle nearly
//! through the query point is avoided by moving the apex: the crossing and
//! the solid angle of each cone triangle are then decided far from their
//! discontinuity, and agree.
//!
//! A ray is cast in one of a few fixed, irrational directions and its
//! crossings are counted with the Möller–Trumbore test. When a crossing
//! comes close to an edge or a vertex, or the ray nearly grazes a triangle's
//! plane, the ray is discarded and the next direction is tried, so that the
//! parity is never decided on a degenerate crossing. The oracle is meant for
//! points that are not on the surface: callers skip points within a small
//! distance of it (see [`InsideOracle::distance`]).

use crate::geom::{self, Point3};

/// Fixed ray directions (generic ratios, far from the axes and diagonals).
const DIRECTIONS: [Point3; 6] = [
    [
        0.539_163_866_017_5,
        0.701_106_781_186_5,
        0.457_495_710_997_8,
    ],
    [
        -0.301_511_344_577_8,
        0.904_534_033_733_2,
        -0.301_511_344_577_8,
    ],
    [
        0.801_783_725_737_3,
        -0.267_261_241_912_4,
        0.534_522_483_824_8,
    ],
    [
        -0.577_350_269_189_6,
        -0.577_350_269_189_6,
        0.577_350_269_189_6,
    ],
    [
        0.235_702_260_395_5,
        -0.942_809_041_582_1,
        -0.235_702_260_395_5,
    ],
    [
        -0.666_666_666_666_7,
        0.333_333_333_333_3,
        -0.666_666_666_666_7,
    ],
];

/// Barycentric and parallelism margin below which a crossing is treated as
/// too close to a degenerate case and the ray is retried.
const MARGIN: f64 = 1e-9;

#[derive(Clone, Debug)]
struct Node {
    lo: Point3,
    hi: Point3,
    /// Leaf: `first..first + count` in `order`; inner: `count == 0` and the
    /// children are `first` and `first + 1`.
    first: u32,
    count: u32,
}

/// Which solid the oracle decides.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InsideRule {
    /// Odd number of crossings: the inside of a closed surface.
    #[default]
    Parity,
    /// Generalized winding number at least 1/2: any mesh.
    Winding,
}

/// Apex offsets from the box centre, in box diagonals, tried in turn.
const APEXES: [Point3; 4] = [
    [0.0, 0.0, 0.0],
    [0.123_7, -0.237_1, 0.312_9],
    [-0.271_3, 0.191_7, -0.141_1],
    [0.331_1, 0.297_3, -0.263_9],
];

/// Ray-parity (or winding-number) inside test and distance queries over a
/// triangle mesh.
#[derive(Clone, Debug)]
pub struct InsideOracle {
    tris: Vec<[Point3; 3]>,
    order: Vec<u32>,
    nodes: Vec<Node>,
    diagonal: f64,
    rule: InsideRule,
    /// The boundary chain: directed edges with their net multiplicity.
    boundary: Vec<(Point3, Point3, f64)>,
    centre: Point3,
}

/// Outcome of an oracle query.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Inside the closed surface.
    Inside,
    /// Outside.
    Outside,
    /// Every ray direction came too close to a degenerate crossing.
    Undecided,
}

impl InsideOracle {
    /// Builds the hierarchy over the triangles of a mesh.
    ///
    /// ```
    /// use ballcover::certify::inside::{InsideOracle, Verdict};
    /// let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
    /// let oracle = InsideOracle::new(&cube.positions, &cube.triangles);
    /// assert_eq!(oracle.classify([0.5, 0.5, 0.5]), Verdict::Inside);
    /// assert_eq!(oracle.classify([1.5, 0.5, 0.5]), Verdict::Outside);
    /// assert!((oracle.distance([0.5, 0.5, 0.9]) - 0.1).abs() < 1e-12);
    /// ```
    pub fn new(positions: &[Point3], triangles: &[[u32; 3]]) -> Self {
        let tris: Vec<[Point3; 3]> = triangles
            .iter()
            .map(|t| t.map(|i| positions[i as usize]))
            .collect();
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for t in &tris {
            for p in t {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        }
        let diagonal = geom::norm(geom::sub(hi, lo));
        let mut oracle = InsideOracle {
            order: (0..tris.len() as u32).collect(),
            tris,
            nodes: Vec::new(),
            diagonal,
            rule: InsideRule::Parity,
            boundary: boundary_chain(positions, triangles),
            centre: [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0),
        };
        if !oracle.tris.is_empty() {
            oracle.nodes.push(Node {
                lo,
                hi,
                first: 0,
                count: 0,
            });
            let centroids: Vec<Point3> = oracle
                .tris
                .iter()
                .map(|t| [0, 1, 2].map(|k| t[0][k] + t[1][k] + t[2][k]))
                .collect();
            oracle.build(&centroids, 0, 0, oracle.tris.len());
        }
        oracle
    }

    /// As [`InsideOracle::new`], deciding by `rule`.
    ///
    /// ```
    /// use ballcover::certify::inside::{InsideOracle, InsideRule, Verdict};
    /// // Two overlapping cubes: parity calls the overlap outside, the
    /// // winding number (2 there) inside.
    /// let a = ballcover::shapes::cuboid([0.0; 3], [2.0, 1.0, 1.0]);
    /// let mut p = a.positions.clone();
    /// p.extend(a.positions.iter().map(|q| [q[0] + 1.0, q[1], q[2]]));
    /// let mut t = a.triangles.clone();
    /// t.extend(a.triangles.iter().map(|f| f.map(|i| i + 8)));
    /// let parity = InsideOracle::new(&p, &t);
    /// let winding = InsideOracle::with_rule(&p, &t, InsideRule::Winding);
    /// assert_eq!(parity.classify([1.5, 0.5, 0.5]), Verdict::Outside);
    /// assert_eq!(winding.classify([1.5, 0.5, 0.5]), Verdict::Inside);
    /// assert_eq!(winding.winding([1.5, 0.5, 0.5]), Some(2.0));
    /// ```
    pub fn with_rule(positions: &[Point3], triangles: &[[u32; 3]], rule: InsideRule) -> Self {
        let mut o = Self::new(positions, triangles);
        o.rule = rule;
        o
    }

    /// The rule [`classify`](Self::classify) decides by.
    pub fn rule(&self) -> InsideRule {
        self.rule
    }

    /// The generalized winding number at `x`, or `None` when every ray
    /// direction and apex came too close to a degenerate crossing.
    pub fn winding(&self, x: Point3) -> Option<f64> {
        for d in DIRECTIONS {
            let Some((_, signed)) = self.crossings(x, d) else {
                continue;
            };
            for off in APEXES {
                let o = [0, 1, 2].map(|k| self.centre[k] + off[k] * self.diagonal);
                if let Some((cross, angle)) = self.cone(x, d, o) {
                    return Some(signed as f64 + cross - angle / (4.0 * std::f64::consts::PI));
                }
            }
        }
        None
    }

    /// The cone's signed crossings with the ray from `x` along `d`, and its
    /// solid angle at `x`; `None` when a cone triangle nearly passes
    /// through `x` (it is near its plane, and not clearly off the triangle).
    fn cone(&self, x: Point3, d: Point3, o: Point3) -> Option<(f64, f64)> {
        let (mut cross, mut angle) = (0.0, 0.0);
        for &(a, b, k) in &self.boundary {
            let t = [o, b, a];
            let [p, q, r] = t.map(|v| geom::sub(v, x));
            let (lp, lq, lr) = (geom::norm(p), geom::norm(q), geom::norm(r));
            let det = geom::dot(p, geom::cross(q, r));
            let denom =
                lp * lq * lr + geom::dot(p, q) * lr + geom::dot(p, r) * lq + geom::dot(q, r) * lp;
            // `x` (nearly) in the cone triangle's plane. Off the triangle the
            // denominator is clearly positive and the angle is (nearly) zero
            // whatever the sign of `det`; only on or near the triangle
            // (a denominator near zero or negative: an angle near ±2π) is
            // the sign of `det` the answer, and too close to trust. Moving
            // the apex cannot help when `x` is on the line of a boundary
            // edge: every apex's triangle over that edge then holds `x` in
            // its plane.
            if det.abs() <= MARGIN * lp * lq * lr && denom <= MARGIN * lp * lq * lr {
                return None;
            }
            angle += k * 2.0 * det.atan2(denom);
            match ray_triangle(x, d, &t) {
                Crossing::Yes(s) => cross += k * f64::from(s),
                Crossing::No => {}
                Crossing::Unsure => return None,
            }
        }
        Some((cross, angle))
    }

    /// Has the mesh no boundary chain (every edge run as often each way)?
    /// Then the winding number is a whole number off the surface and the
    /// parity is the same along every ray: both are constant on any
    /// connected set the surface does not meet.
    ///
    /// ```
    /// use ballcover::certify::inside::InsideOracle;
    /// let mut cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
    /// assert!(InsideOracle::new(&cube.positions, &cube.triangles).closed());
    /// cube.triangles.pop();
    /// assert!(!InsideOracle::new(&cube.positions, &cube.triangles).closed());
    /// ```
    pub fn closed(&self) -> bool {
        self.boundary.is_empty()
    }

    /// Length of the diagonal of the triangles' bounding box.
    pub fn diagonal(&self) -> f64 {
        self.diagonal
    }

    /// `centroids[t]`: the sum of triangle `t`'s corners (three times
    /// its centroid), which orders the triangles along the split axis.
    fn build(&mut self, centroids: &[Point3], node: usize, start: usize, end: usize) {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &t in &self.order[start..end] {
            for p in &self.tris[t as usize] {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        }
        self.nodes[node].lo = lo;
        self.nodes[node].hi = hi;
        if end - start <= 4 {
            self.nodes[node].first = start as u32;
            self.nodes[node].count = (end - start) as u32;
            return;
        }
        let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let axis = (0..3)
            .max_by(|&a, &b| ext[a].total_cmp(&ext[b]))
            .unwrap_or(0);
        let mid = (start + end) / 2;
        let mut order = std::mem::take(&mut self.order);
        order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
            centroids[a as usize][axis]
                .total_cmp(&centroids[b as usize][axis])
                .then(a.cmp(&b))
        });
        self.order = order;
        let left = self.nodes.len();
        let empty = Node {
            lo: [0.0; 3],
            hi: [0.0; 3],
            first: 0,
            count: 0,
        };
        self.nodes.push(empty.clone());
        self.nodes.push(empty);
        self.nodes[node].first = left as u32;
        self.nodes[node].count = 0;
        self.build(centroids, left, start, mid);
        self.build(centroids, left + 1, mid, end);
    }

    /// Inside, outside, or undecided (every direction nearly degenerate).
    pub fn classify(&self, x: Point3) -> Verdict {
        if self.rule == InsideRule::Winding {
            return match self.winding(x) {
                Some(w) if w >= 0.5 => Verdict::Inside,
                Some(_) => Verdict::Outside,
                None => Verdict::Undecided,
            };
        }
        for d in DIRECTIONS {
            if let Some((count, _)) = self.crossings(x, d) {
                return if count % 2 == 1 {
                    Verdict::Inside
                } else {
                    Verdict::Outside
                };
            }
        }
        Verdict::Undecided
    }

    /// Number of triangles crossed by the ray from `x` along `d`, and the
    /// signed number (+1 where the normal points along the ray), or `None`
    /// when a crossing is too close to degenerate to count.
    fn crossings(&self, x: Point3, d: Point3) -> Option<(usize, i64)> {
        if self.nodes.is_empty() {
            return Some((0, 0));
        }
        let inv = d.map(|c| 1.0 / c);
        let (mut count, mut signed) = (0, 0i64);
        let mut stack = Stack::new(0u32);
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if !ray_hits_box(x, inv, node.lo, node.hi) {
                continue;
            }
            if node.count == 0 {
                stack.push(node.first);
                stack.push(node.first + 1);
                continue;
            }
            for &t in &self.order[node.first as usize..(node.first + node.count) as usize] {
                match ray_triangle(x, d, &self.tris[t as usize]) {
                    Crossing::Yes(s) => {
                        count += 1;
                        signed += i64::from(s);
                    }
                    Crossing::No => {}
                    Crossing::Unsure => return None,
                }
            }
        }
        Some((count, signed))
    }

    /// Distance from `x` to the nearest point of the surface.
    pub fn distance(&self, x: Point3) -> f64 {
        self.nearest2(x, f64::INFINITY).sqrt()
    }

    /// [`Self::distance`] when it is at most `limit`, else `None`: the same
    /// number, found by a search that never opens a node farther than
    /// `limit` (a point deep inside asked "is the surface within this
    /// tolerance?" meets only the few boxes around it).
    ///
    /// ```
    /// use ballcover::certify::inside::InsideOracle;
    /// let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
    /// let oracle = InsideOracle::new(&cube.positions, &cube.triangles);
    /// let x = [0.5, 0.5, 0.9];
    /// assert_eq!(oracle.distance_within(x, 0.2), Some(oracle.distance(x)));
    /// assert_eq!(oracle.distance_within(x, 0.05), None);
    /// ```
    pub fn distance_within(&self, x: Point3, limit: f64) -> Option<f64> {
        // Widened by a relative 1e-9 so that the rounding of a box's or a
        // triangle's squared distance never skips a triangle at `limit`;
        // the answer is then decided on the distance itself.
        let d = self.nearest2(x, limit * limit * (1.0 + 1e-9)).sqrt();
        (d <= limit).then_some(d)
    }

    /// The smallest squared distance from `x` to a triangle, exactly as
    /// over all of them when it is at most `cap2`; nodes farther than
    /// `cap2` are not opened (so above it, any value above `cap2`).
    fn nearest2(&self, x: Point3, cap2: f64) -> f64 {
        if self.nodes.is_empty() {
            return f64::INFINITY;
        }
        let mut best2 = f64::INFINITY;
        // Each node with its box's squared distance, found when pushed.
        let mut stack =
            Stack::<(u32, f64)>::new((0, box_dist2(x, self.nodes[0].lo, self.nodes[0].hi)));
        while let Some((n, d2)) = stack.pop() {
            if d2 > best2.min(cap2) {
                continue;
            }
            let node = &self.nodes[n as usize];
            if node.count == 0 {
                let (l, r) = (node.first, node.first + 1);
                let (dl, dr) = (
                    box_dist2(x, self.nodes[l as usize].lo, self.nodes[l as usize].hi),
                    box_dist2(x, self.nodes[r as usize].lo, self.nodes[r as usize].hi),
                );
                // Nearer child last, so it is searched first.
                if dl < dr {
                    stack.push((r, dr));
                    stack.push((l, dl));
                } else {
                    stack.push((l, dl));
                    stack.push((r, dr));
                }
                continue;
            }
            for &t in &self.order[node.first as usize..(node.first + node.count) as usize] {
                let q = closest_on_triangle(x, &self.tris[t as usize]);
                best2 = best2.min(geom::dist2(x, q));
            }
        }
        best2
    }
}

/// The depth-first stack of a search of the hierarchy, with no heap
/// allocation: every split halves its range, so a hierarchy over fewer
/// than 2^32 triangles is under 32 levels deep, and a depth-first search
/// holds at most one pending sibling per level besides the node it opens.
struct Stack<T> {
    items: [T; STACK_DEPTH],
    len: usize,
}

/// Room of [`Stack`]: twice the deepest hierarchy.
const STACK_DEPTH: usize = 64;

impl<T: Copy> Stack<T> {
    fn new(first: T) -> Self {
        Stack {
            items: [first; STACK_DEPTH],
            len: 1,
        }
    }

    fn push(&mut self, x: T) {
        self.items[self.len] = x;
        self.len += 1;
    }

    fn pop(&mut self) -> Option<T> {
        self.len = self.len.checked_sub(1)?;
        Some(self.items[self.len])
    }
}

enum Crossing {
    /// Crossed; +1 where the triangle's normal points along the ray.
    Yes(i8),
    No,
    Unsure,
}

fn ray_hits_box(x: Point3, inv: Point3, lo: Point3, hi: Point3) -> bool {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for k in 0..3 {
        let (a, b) = ((lo[k] - x[k]) * inv[k], (hi[k] - x[k]) * inv[k]);
        let (a, b) = if a < b { (a, b) } else { (b, a) };
        t0 = t0.max(a);
        t1 = t1.min(b);
    }
    // A small widening: a ray along a box face must not skip the box.
    t0 <= t1 * (1.0 + 1e-12) + 1e-300
}

/// Möller–Trumbore, with a margin that reports near-degenerate crossings.
fn ray_triangle(x: Point3, d: Point3, t: &[Point3; 3]) -> Crossing {
    let e1 = geom::sub(t[1], t[0]);
    let e2 = geom::sub(t[2], t[0]);
    let pv = geom::cross(d, e2);
    let det = geom::dot(e1, pv);
    let scale = geom::norm(e1) * geom::norm(e2);
    if det.abs() <= MARGIN * scale {
        // The ray is (nearly) parallel to the plane: only a concern when it
        // (nearly) lies in it, which the distance to the plane tells.
        let n = geom::cross(e1, e2);
        let nn = geom::norm(n);
        let h = geom::dot(geom::sub(x, t[0]), n).abs() / nn.max(f64::MIN_POSITIVE);
        return if nn == 0.0 || h <= MARGIN * scale.sqrt() {
            Crossing::Unsure
        } else {
            Crossing::No
        };
    }
    let inv = 1.0 / det;
    let s = geom::sub(x, t[0]);
    let u = geom::dot(s, pv) * inv;
    let q = geom::cross(s, e1);
    let v = geom::dot(d, q) * inv;
    let dist = geom::dot(e2, q) * inv;
    let w = 1.0 - u - v;
    let near = |c: f64| c.abs() <= MARGIN;
    if near(u) || near(v) || near(w) {
        // Within the margin of an edge: inside or outside is unsure.
        if u >= -MARGIN && v >= -MARGIN && w >= -MARGIN && dist >= -MARGIN * scale.sqrt() {
            return Crossing::Unsure;
        }
        return Crossing::No;
    }
    if u < 0.0 || v < 0.0 || w < 0.0 {
        return Crossing::No;
    }
    let len = scale.sqrt();
    if dist.abs() <= MARGIN * len {
        return Crossing::Unsure; // the start point is (nearly) on the triangle
    }
    if dist > 0.0 {
        // det = e1 . (d x e2) = -d . n
        Crossing::Yes(if det < 0.0 { 1 } else { -1 })
    } else {
        Crossing::No
    }
}

/// The winding number at `q` summed over every triangle, in f64, with no
/// structure: the reference the tests compare `solid::WindingNumber` and
/// [`InsideOracle::winding`] with (it shares no code with either).
pub fn winding_brute_force(positions: &[Point3], triangles: &[[u32; 3]], q: Point3) -> f64 {
    let mut sum = 0.0;
    for t in triangles {
        // A face with no area (a repeated vertex, coincident or collinear
        // corners) subtends no solid angle, but in f64 its formula can come
        // out as atan2(0, -x) and give a whole hemisphere (a query on the
        // degenerate face's line does so).
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            continue;
        }
        let p = t.map(|i| positions[i as usize]);
        if geom::cross(geom::sub(p[1], p[0]), geom::sub(p[2], p[0])) == [0.0; 3] {
            continue;
        }
        let [a, b, c] = p.map(|x| geom::sub(x, q));
        let (la, lb, lc) = (geom::norm(a), geom::norm(b), geom::norm(c));
        let det = geom::dot(a, geom::cross(b, c));
        let denom =
            la * lb * lc + geom::dot(a, b) * lc + geom::dot(a, c) * lb + geom::dot(b, c) * la;
        sum += 2.0 * det.atan2(denom);
    }
    sum / (4.0 * std::f64::consts::PI)
}

/// Every directed edge that the triangles run along more often one way
/// than the other, with the difference: the boundary chain, in the order
/// of the edges' (smaller, larger) vertex indices.
fn boundary_chain(positions: &[Point3], triangles: &[[u32; 3]]) -> Vec<(Point3, Point3, f64)> {
    // Every side of every triangle keyed by its endpoints in order, +1 run
    // along the key and -1 against it: sorted, each key's run sums to the
    // edge's net multiplicity (a sort, not a map: a mesh has 3 sides a
    // triangle).
    let mut sides: Vec<(u64, i64)> = Vec::with_capacity(3 * triangles.len());
    for t in triangles {
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let key = (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
            sides.push((key, if a < b { 1 } else { -1 }));
        }
    }
    sides.sort_unstable_by_key(|s| s.0);
    sides
        .chunk_by(|x, y| x.0 == y.0)
        .filter_map(|run| {
            let n: i64 = run.iter().map(|s| s.1).sum();
            let (a, b) = ((run[0].0 >> 32) as usize, (run[0].0 & 0xFFFF_FFFF) as usize);
            let (pa, pb) = (positions[a], positions[b]);
            match n.cmp(&0) {
                std::cmp::Ordering::Equal => None,
                std::cmp::Ordering::Greater => Some((pa, pb, n as f64)),
                std::cmp::Ordering::Less => Some((pb, pa, -n as f64)),
            }
        })
        .collect()
}

fn box_dist2(x: Point3, lo: Point3, hi: Point3) -> f64 {
    let mut d2 = 0.0;
    for k in 0..3 {
        let d = (lo[k] - x[k]).max(x[k] - hi[k]).max(0.0);
        d2 += d * d;
    }
    d2
}

/// The point of triangle `t` closest to `x` (Ericson, Real-Time Collision
/// Detection, 5.1.5).
fn closest_on_triangle(x: Point3, t: &[Point3; 3]) -> Point3 {
    let [a, b, c] = *t;
    let ab = geom::sub(b, a);
    let ac = geom::sub(c, a);
    let ap = geom::sub(x, a);
    let d1 = geom::dot(ab, ap);
    let d2 = geom::dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = geom::sub(x, b);
    let d3 = geom::dot(ab, bp);
    let d4 = geom::dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return [a[0] + v * ab[0], a[1] + v * ab[1], a[2] + v * ab[2]];
    }
    let cp = geom::sub(x, c);
    let d5 = geom::dot(ab, cp);
    let d6 = geom::dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return [a[0] + w * ac[0], a[1] + w * ac[1], a[2] + w * ac[2]];
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return [
            b[0] + w * (c[0] - b[0]),
            b[1] + w * (c[1] - b[1]),
            b[2] + w * (c[2] - b[2]),
        ];
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    [
        a[0] + ab[0] * v + ac[0] * w,
        a[1] + ab[1] * v + ac[1] * w,
        a[2] + ab[2] * v + ac[2] * w,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The bounded search finds the same distance as the full one when it
    /// is within the limit, and nothing otherwise.
    #[test]
    fn distance_within_is_the_distance_up_to_the_limit() {
        let mesh = crate::shapes::torus(1.0, 0.4, 24, 12);
        let oracle = InsideOracle::new(&mesh.positions, &mesh.triangles);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        for _ in 0..5000 {
            let x: Point3 = [0, 1, 2].map(|_| rng.gen_range(-1.6..1.6));
            let d = oracle.distance(x);
            let limit = rng.gen_range(0.0..1.0);
            let want = (d <= limit).then_some(d);
            assert_eq!(oracle.distance_within(x, limit), want, "{x:?} {limit}");
            assert_eq!(oracle.distance_within(x, d), Some(d));
        }
    }
}
