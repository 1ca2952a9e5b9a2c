//! The solid of any triangle mesh: the points where the generalized winding
//! number of its triangles (Jacobson, Kavan and Sorkine-Hornung 2013) is at
//! least 1/2.
//!
//! For a closed, outward surface this is its inside; for overlapping shells
//! it is their union; small holes are closed across; a face and its reverse
//! cancel; duplicate and degenerate faces change nothing.
//!
//! # How it is evaluated: an exact integer and a small correction
//!
//! Let `M` be the triangles. Its boundary chain `∂M` (every directed edge
//! counted by how many more triangles run along it one way than the
//! other) is a set of closed loops: holes, odd non-manifold edges, edges
//! where the winding flips. Closing each loop by a fan `C` (the cap)
//! makes `M + C` a cycle, whose winding number is an integer that changes
//! only across its triangles, and equals the signed number of crossings of
//! any ray to infinity. By additivity of solid angles
//!
//! `w_M(q) = W_{M+C}(q) - w_C(q)`.
//!
//! The caps' solid angle is summed exactly near the query and by its
//! dipole far from it, in a bounding-sphere tree with a proven error bound
//! (the far field of Barill et al. 2018, applied to the caps only); a
//! decision the bound leaves open is taken on the exact sum.
//!
//! The integer `W` is counted along the ray `q + t (1, 0, 0)`, `t > 0`,
//! with exact predicates on the input coordinates (which triangles contain
//! `q` in the yz projection, and on which side of its plane `q` lies);
//! ties are broken by Simulation of Simplicity with `q` moved to
//! `q + (δ³, δ, δ²)`, so every decision is that of one nearby point and
//! the count is consistent across shared edges and vertices. The cap's
//! `w_C` is a sum of triangle solid angles (Van Oosterom and Strackee) in
//! f64, with the sign of each taken from the same exact decision as the
//! crossing, so that the jumps of `W` and of `w_C` across a cap triangle
//! cancel exactly. A closed mesh has no cap: its winding number is exact.
//!
//! The triangles sit in a uniform grid over their yz projection, so a query
//! reads one cell: the triangles the ray may cross, about the depth
//! complexity of the mesh along the ray.
//!
//! This is an alternative to the hierarchical dipole approximation of
//! Barill et al. 2018: it needs no far-field error control, because the
//! only approximate part is the cap, which holes make, not the whole mesh.

use crate::geom::{self, predicates, Point3};
use rayon::prelude::*;

/// Where a point lies with respect to the solid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Winding number at least `1/2 + level`.
    Inside,
    /// Winding number below `1/2 - level`.
    Outside,
    /// Within `level` of 1/2: on the boundary of the solid, as far as f64
    /// can tell, or in a hole's closing sheet. Callers treat it as outside
    /// and report it.
    NearLevel,
}

/// One triangle of `M + C` as the grid stores it.
#[derive(Clone, Copy, Debug)]
struct Tri {
    p: [Point3; 3],
    /// Largest x of the corners: a ray starting beyond it cannot cross.
    x_max: f64,
    /// Sign of the yz-projected orientation (the sign of the normal's x).
    s2: i8,
    /// Part of the cap (its solid angle is subtracted).
    cap: bool,
}

/// The generalized winding number of a triangle mesh, with the data for
/// fast queries.
///
/// ```
/// use ballcover::solid::{Side, WindingNumber};
/// let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
/// let w = WindingNumber::new(&cube.positions, &cube.triangles);
/// assert_eq!(w.winding([0.5; 3]), 1.0);
/// assert_eq!(w.winding([1.5, 0.5, 0.5]), 0.0);
/// // Without its top face the cube is open: from its centre the hole
/// // covers a sixth of the view, and just below the hole half of it.
/// let open: Vec<[u32; 3]> = cube.triangles.iter().copied()
///     .filter(|t| !t.iter().all(|&i| cube.positions[i as usize][2] == 1.0))
///     .collect();
/// let w = WindingNumber::new(&cube.positions, &open);
/// assert!(w.cap_triangles() > 0);
/// assert!((w.winding([0.5; 3]) - 5.0 / 6.0).abs() < 1e-12);
/// assert_eq!(w.side([0.5, 0.5, 1.0 - 1e-9], 1e-3), Side::NearLevel);
/// assert_eq!(w.side([0.5, 0.5, 0.2], 1e-3), Side::Inside);
/// assert_eq!(w.side([0.5, 0.5, 3.0], 1e-3), Side::Outside);
/// ```
#[derive(Clone, Debug)]
pub struct WindingNumber {
    tris: Vec<Tri>,
    /// Indices into `tris` of the cap triangles (for the correction sum).
    caps: Vec<u32>,
    /// The caps in a bounding-sphere tree with dipole moments, when there
    /// are enough of them to pay.
    cap_tree: Option<CapTree>,
    lo: [f64; 2],
    hi: [f64; 2],
    cell: f64,
    dims: [usize; 2],
    start: Vec<u32>,
    members: Vec<u32>,
}

/// Most grid entries per triangle before the cells are made coarser (long
/// thin CAD triangles span many cells).
const ENTRIES_PER_TRIANGLE: usize = 12;

impl WindingNumber {
    /// Prepares the queries for the triangles `triangles` over `positions`
    /// (triangles with a repeated vertex are ignored: they have no area and
    /// no boundary).
    pub fn new(positions: &[Point3], triangles: &[[u32; 3]]) -> Self {
        let mut tris: Vec<Tri> = Vec::with_capacity(triangles.len());
        let push = |p: [Point3; 3], cap: bool, tris: &mut Vec<Tri>| {
            let s2 = predicates::orient2d_projected(p[0], p[1], p[2], 0);
            tris.push(Tri {
                p,
                x_max: p[0][0].max(p[1][0]).max(p[2][0]),
                s2: sign(s2),
                cap,
            });
        };
        for t in triangles {
            if t[0] == t[1] || t[1] == t[2] || t[2] == t[0] {
                continue;
            }
            push(t.map(|i| positions[i as usize]), false, &mut tris);
        }
        for lp in boundary_loops(triangles) {
            // A balanced triangulation of the loop (split at the middle of
            // each chord's arc), reversed, so that mesh + cap is a cycle:
            // most of its triangles are small and near the rim, which the
            // far-field tree needs (a fan from one vertex is all slivers).
            let mut stack = vec![(0usize, lp.len() - 1)];
            while let Some((i, j)) = stack.pop() {
                if j - i < 2 {
                    continue;
                }
                let m = (i + j) / 2;
                let [a, b, c] = [lp[i], lp[j], lp[m]].map(|v| positions[v as usize]);
                push([a, b, c], true, &mut tris);
                stack.push((i, m));
                stack.push((m, j));
            }
        }
        let caps: Vec<u32> = (0..tris.len() as u32)
            .filter(|&i| tris[i as usize].cap)
            .collect();
        let cap_tree = (caps.len() >= CAP_TREE_MIN).then(|| CapTree::new(&tris, &caps));
        let mut w = WindingNumber {
            tris,
            caps,
            cap_tree,
            lo: [0.0; 2],
            hi: [f64::NEG_INFINITY; 2],
            cell: 1.0,
            dims: [1, 1],
            start: vec![0, 0],
            members: Vec::new(),
        };
        w.build_grid();
        w
    }

    /// How many triangles close the holes (zero for a closed mesh).
    pub fn cap_triangles(&self) -> usize {
        self.caps.len()
    }

    fn build_grid(&mut self) {
        let live: Vec<u32> = (0..self.tris.len() as u32)
            .filter(|&i| self.tris[i as usize].s2 != 0)
            .collect();
        if live.is_empty() {
            return;
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for &i in &live {
            for p in &self.tris[i as usize].p {
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k + 1]);
                    hi[k] = hi[k].max(p[k + 1]);
                }
            }
        }
        let ext = [hi[0] - lo[0], hi[1] - lo[1]];
        let area = (ext[0] * ext[1]).max(ext[0].max(ext[1]).powi(2) * 1e-6);
        let mut cell = (area / live.len() as f64).sqrt().max(f64::MIN_POSITIVE);
        let span = |v: f64, k: usize, cell: f64, dim: usize| -> usize {
            (((v - lo[k]) / cell).floor().max(0.0) as usize).min(dim - 1)
        };
        loop {
            let dims = [0, 1].map(|k| ((ext[k] / cell).floor() as usize + 1).clamp(1, 1 << 14));
            let cell_of = |i: u32| -> [usize; 4] {
                let t = &self.tris[i as usize];
                let (mut a, mut b) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
                for p in &t.p {
                    for k in 0..2 {
                        a[k] = a[k].min(p[k + 1]);
                        b[k] = b[k].max(p[k + 1]);
                    }
                }
                [
                    span(a[0], 0, cell, dims[0]),
                    span(b[0], 0, cell, dims[0]),
                    span(a[1], 1, cell, dims[1]),
                    span(b[1], 1, cell, dims[1]),
                ]
            };
            let entries: usize = live
                .iter()
                .map(|&i| {
                    let c = cell_of(i);
                    (c[1] - c[0] + 1) * (c[3] - c[2] + 1)
                })
                .sum();
            if entries > ENTRIES_PER_TRIANGLE * live.len() + 4096 {
                cell *= 2.0;
                continue;
            }
            let total = dims[0] * dims[1];
            let mut count = vec![0u32; total + 1];
            for &i in &live {
                let c = cell_of(i);
                for y in c[0]..=c[1] {
                    for z in c[2]..=c[3] {
                        count[y * dims[1] + z + 1] += 1;
                    }
                }
            }
            for k in 0..total {
                count[k + 1] += count[k];
            }
            let mut fill = count.clone();
            let mut members = vec![0u32; entries];
            for &i in &live {
                let c = cell_of(i);
                for y in c[0]..=c[1] {
                    for z in c[2]..=c[3] {
                        let at = &mut fill[y * dims[1] + z];
                        members[*at as usize] = i;
                        *at += 1;
                    }
                }
            }
            self.lo = lo;
            self.hi = hi;
            self.cell = cell;
            self.dims = dims;
            self.start = count;
            self.members = members;
            return;
        }
    }

    /// The triangles whose yz projection may contain `q`'s.
    fn cell_members(&self, q: Point3) -> &[u32] {
        // The same rounding as the triangles' boxes got, so a point on a
        // cell boundary finds every triangle whose box holds it.
        if !(0..2).all(|k| q[k + 1] >= self.lo[k] && q[k + 1] <= self.hi[k]) {
            return &[];
        }
        let [y, z] = [0, 1].map(|k| {
            (((q[k + 1] - self.lo[k]) / self.cell).floor() as usize).min(self.dims[k] - 1)
        });
        let cell = y * self.dims[1] + z;
        &self.members[self.start[cell] as usize..self.start[cell + 1] as usize]
    }

    /// The signed crossings of the ray from `q` along +x with mesh and cap.
    fn whole(&self, q: Point3) -> i64 {
        let mut whole = 0i64;
        for &i in self.cell_members(q) {
            let t = &self.tris[i as usize];
            if t.x_max < q[0] {
                continue;
            }
            if let Some(s) = crossing(t, q) {
                whole += i64::from(s);
            }
        }
        whole
    }

    /// The caps' solid angle at `q`, summed exactly (in f64); `None` when
    /// `q` lies on a cap triangle (its plane, inside or on its edges),
    /// where the split into crossings and caps is singular.
    fn cap_angle(&self, q: Point3) -> Option<f64> {
        self.caps
            .iter()
            .map(|&i| cap_solid_angle(self.tris[i as usize].p, q))
            .sum()
    }

    /// The mesh triangles' solid angles at `q`, summed directly: the
    /// winding number where a cap passes through `q` (the mesh itself is
    /// smooth there, unless `q` is on it).
    fn direct(&self, q: Point3) -> f64 {
        let sum: f64 = self
            .tris
            .iter()
            // A face without area subtends nothing, but its f64 formula
            // can give a hemisphere from a query on its line.
            .filter(|t| {
                !t.cap
                    && geom::cross(geom::sub(t.p[1], t.p[0]), geom::sub(t.p[2], t.p[0])) != [0.0; 3]
            })
            .map(|t| {
                let [a, b, c] = t.p.map(|p| geom::sub(p, q));
                let (la, lb, lc) = (geom::norm(a), geom::norm(b), geom::norm(c));
                let det = geom::dot(a, geom::cross(b, c));
                let denom = la * lb * lc
                    + geom::dot(a, b) * lc
                    + geom::dot(a, c) * lb
                    + geom::dot(b, c) * la;
                2.0 * det.atan2(denom)
            })
            .sum();
        sum / (4.0 * std::f64::consts::PI)
    }

    /// The winding number at `q` (for a closed mesh an exact integer; else
    /// the integer less the caps' solid angles, in f64).
    pub fn winding(&self, q: Point3) -> f64 {
        match self.cap_angle(q) {
            Some(a) => self.whole(q) as f64 - a / (4.0 * std::f64::consts::PI),
            None => self.direct(q),
        }
    }

    /// Which side of the level 1/2 `q` is on, with `level` the margin
    /// within which it is [`Side::NearLevel`].
    pub fn side(&self, q: Point3, level: f64) -> Side {
        let whole = self.whole(q) as f64;
        let four_pi = 4.0 * std::f64::consts::PI;
        // First the caps' far field, with a proven error bound: it decides
        // all but the points near the level.
        if let Some((angle, err)) = self.cap_tree.as_ref().and_then(|t| t.angle(&self.tris, q)) {
            let (w, e) = (whole - angle / four_pi, err / four_pi + 1e-12);
            if w - e >= 0.5 + level {
                return Side::Inside;
            }
            if w + e < 0.5 - level {
                return Side::Outside;
            }
        }
        let w = match self.cap_angle(q) {
            Some(a) => whole - a / four_pi,
            None => self.direct(q),
        };
        if w >= 0.5 + level {
            Side::Inside
        } else if w < 0.5 - level {
            Side::Outside
        } else {
            Side::NearLevel
        }
    }

    /// [`Self::side`] of many points, in parallel.
    pub fn sides(&self, qs: &[Point3], level: f64) -> Vec<Side> {
        qs.par_iter().map(|&q| self.side(q, level)).collect()
    }
}

/// Fewest cap triangles for which [`CapTree`] is built.
const CAP_TREE_MIN: usize = 32;

/// Cap triangles per leaf of [`CapTree`].
const CAP_LEAF: usize = 8;

/// Error budget of [`CapTree::angle`], in steradians, over all its far
/// nodes together (0.04 of a winding number). The bound is proven, so a
/// decision the estimate takes is the exact sum's whatever the budget;
/// the budget only sets how many points near the level 1/2 fall back to
/// the exact sum (those within 0.04 plus the level tolerance of it), and
/// a loose one lets the far field start a few node radii away.
const CAP_BUDGET: f64 = 0.5;

/// One node of [`CapTree`].
#[derive(Clone, Debug)]
struct CapNode {
    centre: Point3,
    radius: f64,
    /// Sum of the triangles' area vectors (half the cross product of two
    /// edges, pointing where the triangle's normal points).
    moment: Point3,
    /// Sum of their areas.
    area: f64,
    /// Leaf: `first..first + count` in `order`; inner: `count == 0`, the
    /// children are `first` and `second`.
    first: u32,
    count: u32,
    second: u32,
}

/// The far field of the caps (Barill et al. 2018, first order): a node
/// seen from `q` at distance `d > r` contributes its dipole
/// `moment . (centre - q) / d^3` within `2 area r / (d - r)^3`, since the
/// field `x / |x|^3` has a derivative of norm at most `2 / |x|^3`. Nodes
/// are taken far when their bound is within their share (by area) of
/// [`CAP_BUDGET`]; the rest are summed exactly.
#[derive(Clone, Debug)]
struct CapTree {
    nodes: Vec<CapNode>,
    order: Vec<u32>,
    total_area: f64,
}

impl CapTree {
    fn new(tris: &[Tri], caps: &[u32]) -> Self {
        let mut tree = CapTree {
            nodes: Vec::new(),
            order: caps.to_vec(),
            total_area: 0.0,
        };
        tree.build(tris, 0, caps.len());
        tree.total_area = tree.nodes[0].area;
        tree
    }

    fn build(&mut self, tris: &[Tri], start: usize, end: usize) -> usize {
        let node = self.nodes.len();
        let items = &self.order[start..end];
        let centroid = |i: u32| -> Point3 {
            let p = &tris[i as usize].p;
            [0, 1, 2].map(|k| (p[0][k] + p[1][k] + p[2][k]) / 3.0)
        };
        let (mut moment, mut area, mut weighted) = ([0.0; 3], 0.0, [0.0; 3]);
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &i in items {
            let p = &tris[i as usize].p;
            let n = geom::cross(geom::sub(p[1], p[0]), geom::sub(p[2], p[0]));
            let a = geom::norm(n) / 2.0;
            let c = centroid(i);
            for k in 0..3 {
                moment[k] += n[k] / 2.0;
                weighted[k] += a * c[k];
                for v in p {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
            }
            area += a;
        }
        let centre = if area > 0.0 {
            weighted.map(|x| x / area)
        } else {
            [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0)
        };
        let radius = items
            .iter()
            .flat_map(|&i| tris[i as usize].p)
            .map(|v| geom::dist2(v, centre).sqrt())
            .fold(0.0, f64::max);
        self.nodes.push(CapNode {
            centre,
            radius,
            moment,
            area,
            first: start as u32,
            count: (end - start) as u32,
            second: 0,
        });
        if end - start > CAP_LEAF {
            let axis = (0..3)
                .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
                .unwrap_or(0);
            let mid = (start + end) / 2;
            let mut order = std::mem::take(&mut self.order);
            order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
                centroid(a)[axis]
                    .total_cmp(&centroid(b)[axis])
                    .then(a.cmp(&b))
            });
            self.order = order;
            let left = self.build(tris, start, mid);
            let right = self.build(tris, mid, end);
            self.nodes[node].first = left as u32;
            self.nodes[node].second = right as u32;
            self.nodes[node].count = 0;
        }
        node
    }

    /// The caps' solid angle at `q` and a bound on its error; `None` when
    /// `q` lies on a cap triangle.
    fn angle(&self, tris: &[Tri], q: Point3) -> Option<(f64, f64)> {
        let (mut angle, mut err) = (0.0, 0.0);
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            let d = geom::dist2(node.centre, q).sqrt();
            if d > 2.0 * node.radius {
                let bound = 2.0 * node.area * node.radius / (d - node.radius).powi(3);
                if bound * self.total_area <= CAP_BUDGET * node.area.max(f64::MIN_POSITIVE) {
                    angle += geom::dot(node.moment, geom::sub(node.centre, q)) / (d * d * d);
                    err += bound;
                    continue;
                }
            }
            if node.count == 0 {
                stack.push(node.first as usize);
                stack.push(node.second as usize);
                continue;
            }
            for &i in &self.order[node.first as usize..(node.first + node.count) as usize] {
                angle += cap_solid_angle(tris[i as usize].p, q)?;
            }
        }
        Some((angle, err))
    }
}

fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// The sign of the yz orientation of edge `a -> b` and `q`, with `q` at
/// `q + (0, δ, δ²)` when it is exactly on the edge's line.
fn edge_side(a: Point3, b: Point3, q: Point3) -> i8 {
    let s = sign(predicates::orient2d_projected(a, b, q, 0));
    if s != 0 {
        return s;
    }
    // orient2d_yz(a, b, q) = (by-ay)(qz-az) - (bz-az)(qy-ay): the δ term
    // is -(bz-az), the δ² term (by-ay).
    if b[2] != a[2] {
        return if a[2] > b[2] { 1 } else { -1 };
    }
    sign(b[1] - a[1])
}

/// The side of `t`'s plane that `q` (perturbed as in [`edge_side`], and by
/// `δ³` in x) lies on: positive below (on the side the normal points away
/// from), as `orient3d(a, b, c, q)`.
fn plane_side(t: [Point3; 3], q: Point3) -> i8 {
    let s = sign(predicates::orient3d(t[0], t[1], t[2], q));
    if s != 0 {
        return s;
    }
    // orient3d(a, b, c, q) = -(q - a) . n: the perturbation's terms are
    // -n_y δ, -n_z δ², -n_x δ³.
    for drop in [1, 2, 0] {
        let n = sign(predicates::orient2d_projected(t[0], t[1], t[2], drop));
        if n != 0 {
            return -n;
        }
    }
    0 // a degenerate triangle: no area, no crossing, no solid angle
}

/// The crossing of the ray from `q` along +x with `t`: its sign (the sign
/// of the normal's x), or `None`.
fn crossing(t: &Tri, q: Point3) -> Option<i8> {
    let s2 = t.s2;
    if s2 == 0 {
        return None;
    }
    let [a, b, c] = t.p;
    // Quick yz box rejection (non-strict, so ties reach the exact tests).
    for k in 1..3 {
        if q[k] < a[k].min(b[k]).min(c[k]) || q[k] > a[k].max(b[k]).max(c[k]) {
            return None;
        }
    }
    if edge_side(a, b, q) != s2 || edge_side(b, c, q) != s2 || edge_side(c, a, q) != s2 {
        return None;
    }
    // The crossing is ahead (t > 0) when q is below a plane whose normal
    // points along +x, or above one pointing along -x.
    (plane_side(t.p, q) == s2).then_some(s2)
}

/// The solid angle of cap triangle `t` at `q` with the sign of the exact
/// crossing decision, or `None` when `q` lies on the closed triangle: the
/// limit the perturbed crossing stands for is not what f64 gives on an
/// edge or a vertex there.
fn cap_solid_angle(t: [Point3; 3], q: Point3) -> Option<f64> {
    if predicates::orient3d(t[0], t[1], t[2], q) == 0.0 && on_closed_triangle(t, q) {
        return None;
    }
    // Within rounding of the closed triangle (a query rounded onto a cap's
    // chord, as a fuzz input had), the f64 formula divides noise by noise:
    // both its numerator and its denominator vanish there.
    let [a, b, c] = t.map(|p| geom::sub(p, q));
    let scale = geom::norm(a) * geom::norm(b) * geom::norm(c);
    let det = geom::dot(a, geom::cross(b, c));
    let denom = scale
        + geom::dot(a, b) * geom::norm(c)
        + geom::dot(a, c) * geom::norm(b)
        + geom::dot(b, c) * geom::norm(a);
    if det.abs() <= CAP_ILL_CONDITIONED * scale && denom <= CAP_ILL_CONDITIONED * scale {
        return None;
    }
    Some(solid_angle(t, q, plane_side(t, q)))
}

/// A cap triangle's f64 solid angle is not used (the mesh's solid angles
/// are summed directly instead, [`WindingNumber::winding`]) where both the
/// formula's numerator and its denominator are within this fraction of
/// `|a| |b| |c|` of zero (or the denominator is negative): the query is
/// then within rounding of the closed triangle. Not a tolerance of the
/// result: it chooses between two evaluations of the same winding number,
/// the direct one being the well-conditioned one there.
const CAP_ILL_CONDITIONED: f64 = 1e-9;

/// `q`, known to lie in `t`'s plane, is inside `t` or on its boundary
/// (exact: in a coordinate plane where `t` does not project flat).
fn on_closed_triangle(t: [Point3; 3], q: Point3) -> bool {
    let Some(drop) = (0..3).find(|&d| predicates::orient2d_projected(t[0], t[1], t[2], d) != 0.0)
    else {
        return false; // no area
    };
    let s = [0, 1, 2].map(|k| {
        sign(predicates::orient2d_projected(
            t[k],
            t[(k + 1) % 3],
            q,
            drop,
        ))
    });
    !(s.contains(&1) && s.contains(&-1))
}

/// The signed solid angle of `t` seen from `q` (positive from below), with
/// the sign `side` decided exactly.
fn solid_angle(t: [Point3; 3], q: Point3, side: i8) -> f64 {
    if side == 0 {
        return 0.0;
    }
    let [a, b, c] = t.map(|p| geom::sub(p, q));
    let (la, lb, lc) = (geom::norm(a), geom::norm(b), geom::norm(c));
    let det = geom::dot(a, geom::cross(b, c)).abs() * f64::from(side);
    let denom = la * lb * lc + geom::dot(a, b) * lc + geom::dot(a, c) * lb + geom::dot(b, c) * la;
    2.0 * det.atan2(denom)
}

/// The boundary chain of `triangles` as closed loops of vertex indices:
/// every directed edge `a -> b` that triangles traverse more often forward
/// than backward, as many times as the difference, chained into loops
/// (in-degree equals out-degree at every vertex, since the boundary of a
/// surface has no boundary). Deterministic: loops start at their smallest
/// unused edge.
pub fn boundary_loops(triangles: &[[u32; 3]]) -> Vec<Vec<u32>> {
    let mut net: std::collections::BTreeMap<(u32, u32), i64> = std::collections::BTreeMap::new();
    for t in triangles {
        if t[0] == t[1] || t[1] == t[2] || t[2] == t[0] {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a < b {
                *net.entry((a, b)).or_default() += 1;
            } else {
                *net.entry((b, a)).or_default() -= 1;
            }
        }
    }
    // Outgoing boundary edges per vertex, in a fixed order.
    let mut out: std::collections::BTreeMap<u32, Vec<u32>> = std::collections::BTreeMap::new();
    for (&(a, b), &n) in &net {
        let (from, to) = if n > 0 { (a, b) } else { (b, a) };
        for _ in 0..n.unsigned_abs() {
            out.entry(from).or_default().push(to);
        }
    }
    for v in out.values_mut() {
        v.sort_unstable();
        v.reverse(); // pop() takes the smallest
    }
    let mut loops = Vec::new();
    while let Some((&start, _)) = out.iter().find(|(_, v)| !v.is_empty()) {
        let mut lp = vec![start];
        let mut at = start;
        loop {
            let next = out
                .get_mut(&at)
                .and_then(Vec::pop)
                .expect("a boundary chain is closed: every vertex has an outgoing edge");
            if next == start {
                break;
            }
            lp.push(next);
            at = next;
        }
        if lp.len() >= 3 {
            loops.push(lp);
        }
    }
    loops
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn closed_shapes_have_integer_winding_numbers() {
        let m = shapes::icosphere(1.0, 2);
        let w = WindingNumber::new(&m.positions, &m.triangles);
        assert_eq!(w.cap_triangles(), 0);
        assert_eq!(w.winding([0.1, 0.2, 0.3]), 1.0);
        assert_eq!(w.winding([0.0, 0.0, 1.5]), 0.0);
        // Through a vertex and along an edge: Simulation of Simplicity.
        let v = m.positions[0];
        assert_eq!(w.winding([v[0] * 0.5, v[1] * 0.5, v[2] * 0.5]), 1.0);
        assert_eq!(w.winding([v[0] - 3.0, v[1], v[2]]), 0.0);
    }

    #[test]
    fn a_loop_that_revisits_a_vertex_is_closed() {
        // Two triangles meeting at one vertex: the boundary is a figure 8.
        let tris = [[0, 1, 2], [0, 3, 4]];
        let loops = boundary_loops(&tris);
        assert_eq!(loops.iter().map(Vec::len).sum::<usize>(), 6);
    }
}
