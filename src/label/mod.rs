//! Stage 3: is a Voronoi vertex inside the object? The paper's ray
//! shooting (Section 2, Lemmas 1 and 2), decided by exact predicates.
//!
//! To label a Voronoi vertex `u` of the cell of sample point `p`, look at
//! the segment from `u` to `p`. By Lemma 1 every boundary triangle that
//! crosses it has a corner inside the critical sphere `S_p`, so the
//! triangles incident to the points that a range query (a grid of levels
//! over the corners, `corners`) finds in `S_p` are all the candidates. The label is then
//!
//! * the side of `A` just next to `p` along the segment, decided from the
//!   triangles incident to `p` (the paper's "first hit is `p`" case), and
//! * flipped once for each candidate triangle, not incident to `p`, that the
//!   open segment crosses (the paper's "hit triangle" case: the first
//!   crossing decides, and every further one flips; counting them needs no
//!   ordering of the crossing points along the segment, which would be a
//!   constructed-value comparison).
//!
//! Every crossing and side decision is an exact orientation test. The
//! segment through an edge or a vertex, or `u` on a triangle's plane, is
//! resolved by Simulation of Simplicity: `u` is moved by an infinitesimal
//! `eps * (1, eps, eps^2)` (see `sos`). The side next to `p` is found on the
//! sphere of directions around `p`: the walk from direction `u - p` to a
//! reference direction just inside one incident triangle `T`, which ends on
//! the known side of `T`, counts the incident wedges it crosses; the
//! reference is perturbed from `T`'s corner `a` towards its corner `b`.
//!
//! A Voronoi vertex outside the mesh's bounding box is outside without a
//! ray (an exact coordinate comparison).

mod corners;
mod reach;
mod sos;

use corners::{Corner, Corners};

/// The exact sign (-1, 0, +1) of `orient3d(a, b, c, d)`.
pub fn orient_sign(a: Point3, b: Point3, c: Point3, d: Point3) -> i8 {
    sign(crate::geom::predicates::orient3d(a, b, c, d))
}

use crate::geom::{self, Point3};
use sos::{orient_u, sign};
use std::sync::OnceLock;

/// How a label was decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DecidedBy {
    /// The vertex lies outside the mesh's bounding box.
    BoundingBox,
    /// The vertex lies beyond a face of the convex hull of the sample
    /// points (which contains the object).
    ConvexHull,
    /// No triangle crosses the segment to `p`: the triangles at `p` decide.
    AtPoint,
    /// At least one triangle crosses the segment: the first one decides.
    HitTriangle,
    /// Lemma 2: inside the sphere `S'_u` of an already labelled vertex.
    Lemma2,
    /// Joined to a labelled vertex by Voronoi edges that no triangle can
    /// meet (far from their nearest sample points compared with the
    /// triangles near those).
    FreeEdges,
}

/// An inside/outside label and how it was decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Label {
    /// The vertex lies inside the object.
    pub inside: bool,
    /// How that was decided.
    pub by: DecidedBy,
    /// A triangle that crosses another one was among those consulted: near
    /// a self-intersection, inside and outside are not well defined, and the
    /// caller should confirm the label with other rays.
    pub near_self_intersection: bool,
}

/// Reusable buffers for [`Labeller::side`]; one per thread.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    /// Per triangle, its place in the near list being built (`u32::MAX`:
    /// not in it); reset after each list.
    seen: Vec<u32>,
    /// The near list being built.
    near: Vec<Near>,
}

/// A triangle near a sample point `p`: its index, the squared distance
/// from `p` to its nearest corner rounded down, and the square of its own
/// `R` rounded up (so that filtering by them keeps a superset of Lemma 1's
/// candidates).
#[derive(Clone, Copy, Debug)]
struct Near {
    tri: u32,
    d2: f32,
    r2: f32,
}

/// The plane of a fan triangle `(p, a, b)` at `p`, for a filtered
/// orientation test: `n = (a - p) x (b - p)` and the magnitudes of its
/// terms, so that `orient3d(p, a, b, u) = -n . (u - p)` with Shewchuk's
/// error bound from the permanent.
#[derive(Clone, Copy, Debug)]
struct FanPlane {
    n: Point3,
    n_abs: Point3,
}

/// Shewchuk's `o3derrboundA`, `(7 + 56 eps) eps` with `eps = 2^-53`: the
/// floating-point orientation of rounded differences is exact in sign when
/// its magnitude exceeds this times the permanent.
const ORIENT_ERROR_BOUND: f64 = (7.0 + 56.0 * f64::EPSILON / 2.0) * (f64::EPSILON / 2.0);

impl FanPlane {
    fn new(p: Point3, a: Point3, b: Point3) -> Self {
        let (x, y) = (geom::sub(a, p), geom::sub(b, p));
        FanPlane {
            n: geom::cross(x, y),
            n_abs: [
                (x[1] * y[2]).abs() + (x[2] * y[1]).abs(),
                (x[2] * y[0]).abs() + (x[0] * y[2]).abs(),
                (x[0] * y[1]).abs() + (x[1] * y[0]).abs(),
            ],
        }
    }

    /// The sign of `orient3d(p, a, b, u)` for `w = u - p` (rounded) when
    /// the filter can tell it, else `None`.
    #[inline]
    fn orient(&self, w: Point3) -> Option<i8> {
        let det = -geom::dot(self.n, w);
        let permanent =
            self.n_abs[0] * w[0].abs() + self.n_abs[1] * w[1].abs() + self.n_abs[2] * w[2].abs();
        let bound = ORIENT_ERROR_BOUND * permanent;
        if det > bound {
            Some(1)
        } else if det < -bound {
            Some(-1)
        } else {
            None
        }
    }
}

/// What the labeller keeps for a sample point once a ray has gone to it:
/// its Lemma-1 candidates and its fan's planes.
#[derive(Debug)]
struct PointData {
    near: Box<[Near]>,
    fan: Box<[FanPlane]>,
}

/// `x` rounded down to an `f32`.
fn f32_below(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x {
        f32_step(f, false)
    } else {
        f
    }
}

/// `x` rounded up to an `f32`.
fn f32_above(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x {
        f32_step(f, true)
    } else {
        f
    }
}

/// Relative margin on the cached candidates' radius: a few hundred ulps,
/// more than the rounding error of any critical radius computed for a ray,
/// so that the cached list is a superset of every ray's candidates.
const ROUNDING_MARGIN: f64 = 1e-13;

/// The square of each triangle's own `R`: its longest edge over `sqrt(3)`,
/// at least the radius of its smallest enclosing disk. Lemma 1 holds
/// triangle by triangle (its proof only uses that the crossing triangle's
/// smallest disk has radius at most `R`), so each triangle is searched with
/// its own `R`, and a mesh with large triangles somewhere (filled holes,
/// adaptive meshes) does not make every query large.
fn own_r2(positions: &[Point3], triangles: &[[u32; 3]]) -> Vec<f64> {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            geom::dist2(a, b)
                .max(geom::dist2(b, c))
                .max(geom::dist2(c, a))
                / 3.0
        })
        .collect()
}

/// The corner index: each vertex with its triangles, in the order `curve`
/// (a space-filling curve through the vertices), each triangle searched
/// within its largest critical sphere (`2 R^2`, reached at `|p - u| = R`),
/// grown by `grow`.
fn corner_index(
    positions: &[Point3],
    curve: &[u32],
    (vt_start, vt_tris): (&[u32], &[u32]),
    r2: &[f64],
    grow: f64,
) -> Corners {
    let mut corners = Vec::with_capacity(positions.len());
    let mut list = Vec::with_capacity(vt_tris.len());
    for &v in curve {
        let (v, pos) = (v as usize, positions[v as usize]);
        let start = list.len() as u32;
        let mut largest = 0.0f64;
        for &t in &vt_tris[vt_start[v] as usize..vt_start[v + 1] as usize] {
            let search = 2.0 * r2[t as usize] * grow;
            largest = largest.max(search);
            list.push((t, search));
        }
        if list.len() as u32 > start {
            corners.push(Corner {
                pos,
                r2: largest,
                tris: (start, list.len() as u32),
            });
        }
    }
    Corners::new(corners, list)
}

/// The labeller's triangle order: each triangle at its first appearance in
/// the corner index's lists (a space-filling-curve order). Returns the new
/// index of each mesh triangle and the mesh index of each new one.
fn spatial_order(tree: &Corners, num_triangles: usize) -> (Vec<u32>, Vec<u32>) {
    let mut local_of = vec![u32::MAX; num_triangles];
    let mut mesh_of = Vec::with_capacity(num_triangles);
    // A triangle without a corner in the index cannot occur (each has
    // three), but appending all of them makes the map total whatever the
    // input.
    for t in tree.triangles().chain(0..num_triangles as u32) {
        if local_of[t as usize] == u32::MAX {
            local_of[t as usize] = mesh_of.len() as u32;
            mesh_of.push(t);
        }
    }
    (local_of, mesh_of)
}

/// Labels points of space against a closed, outward-oriented triangle
/// surface whose vertices are the sample points.
#[derive(Debug)]
pub struct Labeller<'a> {
    positions: &'a [Point3],
    /// The mesh's triangles in the labeller's own order, that of the corner
    /// tree, so that the triangles near a point are near each other in
    /// memory. Every triangle index below is into this list.
    triangles: Vec<[u32; 3]>,
    /// The mesh's index of each triangle of the labeller's order, and the
    /// inverse.
    local_of: Vec<u32>,
    /// Triangles incident to each vertex: `vt_tris[vt_start[v]..vt_start[v + 1]]`.
    vt_start: Vec<u32>,
    vt_tris: Vec<u32>,
    /// The corners of every triangle.
    corners: Corners,
    /// Each triangle's own `R^2` (see [`own_r2`]), rounded up.
    tri_r2: Vec<f32>,
    /// Per sample point, the bound of [`Labeller::triangle_size_bound`].
    size_bound: Vec<f32>,
    /// Per sample point (empty when none is): a triangle that crosses
    /// another one may come within the reach of that bound.
    near_crossing: Vec<bool>,
    /// For each sample point, once asked for: the triangles with a corner
    /// inside the largest critical sphere any ray to it can have (see
    /// [`Labeller::near_triangles`]). A pole search shoots several rays to
    /// the same point (five on average on the dragon), and each then only
    /// filters this list.
    near: Vec<OnceLock<PointData>>,
    /// Each sample point's place in a Morton order of them all.
    curve_rank: Vec<u32>,
    /// `R = L / sqrt(3)`, `L` the longest mesh edge.
    r_crit: f64,
    /// Relative growth of the critical sphere's radius.
    slack: f64,
    lo: Point3,
    hi: Point3,
    /// Triangles that cross another triangle.
    suspect: Vec<bool>,
    /// Each triangle's bounding box, rounded outwards to `f32` (half the
    /// memory; only ever used to skip a triangle strictly beside a box).
    tri_box: Vec<([f32; 3], [f32; 3])>,
}

/// The next `f32` after the finite `f` upwards or downwards (what
/// `f32::next_up` and `next_down` do from Rust 1.86 on).
fn f32_step(f: f32, upwards: bool) -> f32 {
    if f == 0.0 {
        let tiny = f32::from_bits(1);
        return if upwards { tiny } else { -tiny };
    }
    let bits = f.to_bits();
    // Away from zero is one more in the magnitude bits.
    if (f > 0.0) == upwards {
        f32::from_bits(bits + 1)
    } else {
        f32::from_bits(bits - 1)
    }
}

/// The bounding box of a triangle, rounded outwards to `f32`.
fn outward_box(a: Point3, b: Point3, c: Point3) -> ([f32; 3], [f32; 3]) {
    (
        [0, 1, 2].map(|k| f32_below(a[k].min(b[k]).min(c[k]))),
        [0, 1, 2].map(|k| f32_above(a[k].max(b[k]).max(c[k]))),
    )
}

impl<'a> Labeller<'a> {
    /// Prepares the labeller: the vertex-to-triangle incidence, the corner
    /// index over the vertices, the longest edge `L` and the bounding box.
    /// `slack` grows the critical sphere's radius by that fraction, so that
    /// round-off in the constructed Voronoi vertex can never drop a
    /// crossing triangle from Lemma 1's candidates.
    ///
    /// ```
    /// use ballcover::label::Labeller;
    /// let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
    /// let lab = Labeller::new(&cube.positions, &cube.triangles, 1e-6);
    /// let mut scratch = Default::default();
    /// assert!(lab.side([0.5, 0.5, 0.5], 0, &mut scratch).inside);
    /// assert!(!lab.side([-0.5, 0.5, 0.5], 0, &mut scratch).inside);
    /// ```
    pub fn new(positions: &'a [Point3], triangles: &'a [[u32; 3]], slack: f64) -> Self {
        let n = positions.len();
        let mut vt_start = vec![0u32; n + 1];
        for t in triangles {
            for &v in t {
                vt_start[v as usize + 1] += 1;
            }
        }
        for v in 0..n {
            vt_start[v + 1] += vt_start[v];
        }
        let mut fill = vt_start.clone();
        let mut vt_tris = vec![0u32; triangles.len() * 3];
        for (i, t) in triangles.iter().enumerate() {
            for &v in t {
                vt_tris[fill[v as usize] as usize] = i as u32;
                fill[v as usize] += 1;
            }
        }
        let r2 = own_r2(positions, triangles);
        let longest2 = 3.0 * r2.iter().fold(0.0f64, |m, &x| m.max(x));
        let (lo, hi) = crate::geom::bounding_box(positions);
        // A triangle's largest critical sphere grown by the slack and by a
        // margin that covers the rounding of `critical_radius2_for` at any
        // distance.
        let grow = (1.0 + slack) * (1.0 + slack) * (1.0 + ROUNDING_MARGIN);
        let curve = crate::geom::hilbert::morton_order(positions);
        let mut corners = corner_index(positions, &curve, (&vt_start, &vt_tris), &r2, grow);
        let (local_of, mesh_of) = spatial_order(&corners, triangles.len());
        corners.rename_triangles(&local_of);
        for t in &mut vt_tris {
            *t = local_of[*t as usize];
        }
        let triangles: Vec<[u32; 3]> = mesh_of.iter().map(|&t| triangles[t as usize]).collect();
        // Triangles in the space-filling order: the points near one are
        // near the last one's in the grid.
        let local_r2: Vec<f64> = mesh_of.iter().map(|&t| r2[t as usize]).collect();
        let size_bound =
            reach::cell_reach_bound(positions, &triangles, &local_r2, 1.0 + slack, slack);
        Labeller {
            positions,
            local_of,
            vt_start,
            vt_tris,
            corners,
            tri_r2: mesh_of.iter().map(|&t| f32_above(r2[t as usize])).collect(),
            size_bound,
            near_crossing: Vec::new(),
            near: (0..n).map(|_| OnceLock::new()).collect(),
            curve_rank: {
                let mut rank = vec![0u32; n];
                for (k, &v) in curve.iter().enumerate() {
                    rank[v as usize] = k as u32;
                }
                rank
            },
            r_crit: longest2.sqrt() / 3f64.sqrt(),
            slack,
            lo,
            hi,
            suspect: vec![false; triangles.len()],
            tri_box: triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| positions[i as usize]);
                    outward_box(a, b, c)
                })
                .collect(),
            triangles,
        }
    }

    /// Marks the triangles that cross other triangles (see
    /// `mesh::self_intersecting_triangles`): labels that consult them say
    /// so in [`Label::near_self_intersection`].
    pub fn with_self_intersections(mut self, triangles: &[u32]) -> Self {
        for &t in triangles {
            self.suspect[self.local_of[t as usize] as usize] = true;
        }
        if !triangles.is_empty() {
            let r2: Vec<f64> = self.tri_r2.iter().map(|&x| f64::from(x)).collect();
            let bound = reach::triangle_size_bound(
                self.positions,
                &self.triangles,
                &r2,
                |t| self.suspect[t],
                1.0 + self.slack,
            );
            self.near_crossing = bound.iter().map(|&b| b > 0.0).collect();
        }
        self
    }

    /// May a triangle that crosses another one contain a point whose
    /// nearest sample point is `v` (see
    /// [`triangle_size_bound`](Self::triangle_size_bound))? Never without
    /// [`with_self_intersections`](Self::with_self_intersections).
    pub fn near_self_intersection(&self, v: u32) -> bool {
        self.near_crossing.get(v as usize).copied().unwrap_or(false)
    }

    /// Does any triangle cross another one (as marked by
    /// [`with_self_intersections`](Self::with_self_intersections))?
    pub fn has_self_intersections(&self) -> bool {
        !self.near_crossing.is_empty()
    }

    /// An upper bound, grown by the slack, on `R_T` (longest edge over
    /// `sqrt(3)`) over every triangle `T` that contains a point whose
    /// nearest sample point is `v`: such a point lies within `R_T` of `v`,
    /// so a point farther than this from its nearest sample points lies on
    /// no triangle.
    ///
    /// ```
    /// use ballcover::label::Labeller;
    /// let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
    /// let lab = Labeller::new(&cube.positions, &cube.triangles, 1e-6);
    /// // The faces' diagonals are the longest edges.
    /// assert!(lab.triangle_size_bound(0) >= (2.0f64 / 3.0).sqrt());
    /// ```
    pub fn triangle_size_bound(&self, v: u32) -> f64 {
        f64::from(self.size_bound[v as usize])
    }

    /// Sample point `v`'s place along a space-filling curve through them
    /// all: rays to points in this order find the memory of the last ones'
    /// lists still in cache.
    pub fn curve_rank(&self, v: u32) -> u32 {
        self.curve_rank[v as usize]
    }

    /// Builds the index of Lemma 1's range search now (otherwise the first
    /// ray builds it): for a caller with a core to spare before the rays.
    pub fn build_index(&self) {
        self.corners.build_grid();
    }

    /// How many sample points have had their Lemma-1 candidate list built
    /// (the first ray to each builds it).
    pub fn candidate_lists(&self) -> usize {
        self.near.iter().filter(|l| l.get().is_some()).count()
    }

    /// `R = L / sqrt(3)`, the paper's bound on the radius of the smallest
    /// disk around any mesh triangle.
    pub fn critical_r(&self) -> f64 {
        self.r_crit
    }

    /// Squared radius of the critical sphere `S_p` for `|p - u|^2 = d2`
    /// (Lemma 1), grown by the slack. For `d >= R`, `S_p` meets the sphere
    /// `S_u` (centre `u`, radius `d`) in a circle of radius `R`:
    /// `rho^2 = 2 d (d - sqrt(d^2 - R^2))`, written without cancellation;
    /// otherwise `rho^2 = d^2 + R^2`.
    pub fn critical_radius2(&self, d2: f64) -> f64 {
        self.critical_radius2_for(d2, self.r_crit * self.r_crit)
    }

    /// [`critical_radius2`](Self::critical_radius2) for `R^2 = r2`.
    fn critical_radius2_for(&self, d2: f64, r2: f64) -> f64 {
        let rho2 = if d2 >= r2 {
            let d = d2.sqrt();
            2.0 * d * r2 / (d + (d2 - r2).sqrt())
        } else {
            d2 + r2
        };
        rho2 * (1.0 + self.slack) * (1.0 + self.slack)
    }

    /// Squared radius of Lemma 2's sphere `S'_u` for a Voronoi vertex at
    /// squared distance `d2` from its sample points: `d^2 - R^2` (the sphere
    /// through the centre of the circle `S_u ∩ S_p`), or `None` when
    /// `d < R`, where the lemma does not apply. Shrunk by the slack.
    pub fn lemma2_radius2(&self, d2: f64) -> Option<f64> {
        let r2 = self.r_crit * self.r_crit;
        (d2 > r2).then_some((d2 - r2) * (1.0 - self.slack) * (1.0 - self.slack))
    }

    /// Is `u` inside the object? `p` is a sample point whose Voronoi cell
    /// has `u` as a vertex, so that the Delaunay ball `S_u` through `p` is
    /// empty (Lemma 1's precondition). `u == p` is reported outside.
    pub fn side(&self, u: Point3, p: u32, s: &mut Scratch) -> Label {
        if (0..3).any(|k| !(u[k] >= self.lo[k] && u[k] <= self.hi[k])) {
            return Label {
                inside: false,
                by: DecidedBy::BoundingBox,
                near_self_intersection: false,
            };
        }
        let pp = self.positions[p as usize];
        let d2 = geom::dist2(u, pp);
        let grow = (1.0 + self.slack) * (1.0 + self.slack);
        let data = self.point_data(p, s);
        // A triangle's critical radius^2 lies between R^2 and 2 R^2 (times
        // the growth), so only those between need the formula.
        let candidates = data
            .near
            .iter()
            .filter(move |n| {
                let (dn, r2) = (f64::from(n.d2), f64::from(n.r2));
                dn <= r2 * grow
                    || (dn <= 2.0 * r2 * grow && dn <= self.critical_radius2_for(d2, r2))
            })
            .map(|n| n.tri);
        self.side_among(u, p, candidates, Some(&data.fan))
    }

    /// As [`side`](Self::side), but with every triangle of the mesh as a
    /// candidate: correct for any `u`, whether or not `S_u` is empty. For
    /// tests and for checking Lemma 1.
    pub fn side_brute_force(&self, u: Point3, p: u32) -> Label {
        let all: Vec<u32> = (0..self.triangles.len() as u32).collect();
        self.side_among(u, p, all.into_iter(), None)
    }

    /// Every triangle not incident to `p` (those are the side test's) with
    /// a corner inside its own largest critical sphere around `p` (radius
    /// `sqrt(2) R`, reached at `|p - u| = R`), each once, in the corner
    /// tree's order; computed on first use.
    fn point_data(&self, p: u32, s: &mut Scratch) -> &PointData {
        self.near[p as usize].get_or_init(|| {
            let Scratch { seen, near } = s;
            let c = self.positions[p as usize];
            if seen.len() != self.triangles.len() {
                *seen = vec![u32::MAX; self.triangles.len()];
            }
            const FAN: u32 = u32::MAX - 1;
            for &t in self.incident(p) {
                seen[t as usize] = FAN;
            }
            near.clear();
            self.corners.for_each_within(c, |d2, tri| {
                let d2 = f32_below(d2);
                // A triangle is found once per corner in range: keep it
                // once, with its nearest corner.
                let slot = &mut seen[tri as usize];
                if *slot == FAN {
                    return;
                }
                if *slot == u32::MAX {
                    *slot = near.len() as u32;
                    let r2 = self.tri_r2[tri as usize];
                    near.push(Near { tri, d2, r2 });
                } else {
                    let e = &mut near[*slot as usize];
                    e.d2 = e.d2.min(d2);
                }
            });
            for t in near
                .iter()
                .map(|n| n.tri)
                .chain(self.incident(p).iter().copied())
            {
                seen[t as usize] = u32::MAX;
            }
            PointData {
                near: Box::from(&near[..]),
                fan: self.fan_planes(p),
            }
        })
    }

    /// The planes of `p`'s fan, in [`incident`](Self::incident) order.
    fn fan_planes(&self, p: u32) -> Box<[FanPlane]> {
        let pp = self.positions[p as usize];
        self.incident(p)
            .iter()
            .map(|&t| {
                let (a, b) = self.fan_corners(t, p);
                FanPlane::new(pp, a, b)
            })
            .collect()
    }

    fn incident(&self, v: u32) -> &[u32] {
        &self.vt_tris[self.vt_start[v as usize] as usize..self.vt_start[v as usize + 1] as usize]
    }

    /// The label from the side next to `p` and the parity of crossings with
    /// `candidates` (which must include every triangle crossing the segment).
    fn side_among(
        &self,
        u: Point3,
        p: u32,
        candidates: impl Iterator<Item = u32>,
        fan: Option<&[FanPlane]>,
    ) -> Label {
        let pp = self.positions[p as usize];
        if u == pp {
            return Label {
                inside: false,
                by: DecidedBy::AtPoint,
                near_self_intersection: false,
            };
        }
        let mut crossings = 0usize;
        let mut suspect = self.incident(p).iter().any(|&t| self.suspect[t as usize]);
        // The segment's box: a triangle strictly beside it cannot cross it
        // (strict comparisons, so the infinitesimal perturbation of `u`
        // cannot matter).
        let lo = [0, 1, 2].map(|k| u[k].min(pp[k]));
        let hi = [0, 1, 2].map(|k| u[k].max(pp[k]));
        for t in candidates {
            suspect |= self.suspect[t as usize];
            let (blo, bhi) = &self.tri_box[t as usize];
            let beside = (0..3).any(|k| f64::from(bhi[k]) < lo[k] || f64::from(blo[k]) > hi[k]);
            if beside {
                continue;
            }
            let tri = self.triangles[t as usize];
            if tri.contains(&p) {
                continue;
            }
            let [a, b, c] = tri.map(|i| self.positions[i as usize]);
            if segment_crosses_triangle(u, pp, a, b, c) {
                crossings += 1;
            }
        }
        let inside = self.inside_next_to_vertex(u, p, fan) ^ (crossings % 2 == 1);
        let by = if crossings == 0 {
            DecidedBy::AtPoint
        } else {
            DecidedBy::HitTriangle
        };
        Label {
            inside,
            by,
            near_self_intersection: suspect,
        }
    }

    /// The corners `a, b` of triangle `t` at `p`, so that it reads
    /// `(p, a, b)` in its own winding.
    #[inline]
    fn fan_corners(&self, t: u32, p: u32) -> (Point3, Point3) {
        let tri = self.triangles[t as usize];
        let k = tri.iter().position(|&v| v == p).expect("incident triangle");
        (
            self.positions[tri[(k + 1) % 3] as usize],
            self.positions[tri[(k + 2) % 3] as usize],
        )
    }

    /// Is the object on the `u` side of vertex `p`, just next to `p` along
    /// the segment from `p` towards `u`?
    /// `planes`, when given, are the fan's (see [`FanPlane`]): a filtered
    /// first try of each orientation.
    fn inside_next_to_vertex(&self, u: Point3, p: u32, planes: Option<&[FanPlane]>) -> bool {
        let pp = self.positions[p as usize];
        let fan = self.incident(p);
        let corners = |t: u32| self.fan_corners(t, p);
        let w = geom::sub(u, pp);
        let orient = |k: usize, t: u32| {
            planes
                .and_then(|planes| planes[k].orient(w))
                .unwrap_or_else(|| {
                    let (a, b) = corners(t);
                    orient_u(pp, a, b, u)
                })
        };
        // On the inner side of every fan triangle's plane: inside; on the
        // outer side of all: outside. (A direction outside the cone of the
        // object at p reaches one inside it by crossing some wedge from
        // its outer to its inner side, so it lies on that plane's outer
        // side; symmetrically for the complement.) Decides most rays with
        // one orientation per fan triangle; mixed sides take the walk.
        let (mut all_in, mut all_out) = (true, true);
        for (k, &t) in fan.iter().enumerate() {
            match orient(k, t) {
                1 => all_out = false,
                -1 => all_in = false,
                _ => (all_in, all_out) = (false, false),
            }
            if !all_in && !all_out {
                break;
            }
        }
        if !fan.is_empty() && (all_in || all_out) {
            return all_in;
        }
        self.inside_by_walk(u, p)
    }

    /// [`inside_next_to_vertex`](Self::inside_next_to_vertex) by the walk
    /// on the sphere of directions alone.
    fn inside_by_walk(&self, u: Point3, p: u32) -> bool {
        let pp = self.positions[p as usize];
        let fan = self.incident(p);
        let corners = |t: u32| self.fan_corners(t, p);
        // The reference triangle: one whose corner `a` is not on the line
        // through u and p, so that the walk is well defined before any
        // perturbation is needed.
        let reference = fan
            .iter()
            .position(|&t| !crate::geom::predicates::collinear(pp, u, corners(t).0))
            .unwrap_or(0);
        let (ra, rb) = corners(fan[reference]);
        // Just inside T, next to its edge p-a: on T's inner side iff u is.
        let mut inside = orient_u(pp, ra, rb, u) > 0;
        for (j, &t) in fan.iter().enumerate() {
            if j == reference {
                continue;
            }
            let (a, b) = corners(t);
            if walk_crosses_wedge(u, (ra, rb), pp, a, b) {
                inside = !inside;
            }
        }
        inside
    }
}

/// Does the open segment from `u` (perturbed) to `p` cross the triangle
/// `a, b, c`? A segment that ends on the triangle's plane at `p` does not
/// cross it there (the end point is the vertex case's business).
fn segment_crosses_triangle(u: Point3, p: Point3, a: Point3, b: Point3, c: Point3) -> bool {
    // The line through u and p passes through the triangle's interior iff
    // it turns the same way around all three edges. orient3d(u, p, x, y) =
    // -orient3d(p, x, y, u) (an odd permutation). Tested first: the line
    // misses almost every candidate (they lie around p), and these
    // determinants are well conditioned, unlike p's side of a nearby
    // triangle's plane.
    let e1 = -orient_u(p, a, b, u);
    let e2 = -orient_u(p, b, c, u);
    if e1 == 0 || e1 != e2 {
        return false;
    }
    if -orient_u(p, c, a, u) != e1 {
        return false;
    }
    let sp = sign(crate::geom::predicates::orient3d(a, b, c, p));
    if sp == 0 {
        return false;
    }
    let su = orient_u(a, b, c, u);
    su != sp && su != 0
}

/// On the sphere of directions around `p`: does the walk from direction
/// `u - p` to the reference direction `r` cross the wedge of the incident
/// triangle `(p, a, b)`? `r` points at `ra` moved infinitesimally towards
/// `rb` (inside the reference triangle `(p, ra, rb)`), and `u` carries the
/// usual perturbation, with `u`'s infinitesimal the larger one. In 3D: does
/// the segment from `u` to `r` cross the infinite wedge
/// `p + s (a - p) + t (b - p)`, `s, t >= 0`?
fn walk_crosses_wedge(
    u: Point3,
    (ra, rb): (Point3, Point3),
    p: Point3,
    a: Point3,
    b: Point3,
) -> bool {
    use crate::geom::predicates::orient3d;
    // Side of u and of r against the wedge's plane.
    let o1 = orient_u(p, a, b, u);
    let mut o2 = sign(orient3d(p, a, b, ra));
    if o2 == 0 {
        o2 = sign(orient3d(p, a, b, rb));
    }
    if o2 == 0 || o1 == o2 || o1 == 0 {
        // r on the wedge's plane even after perturbation: the reference
        // triangle lies in that plane, so r is on the plane but (for a
        // manifold fan) not on the wedge, and the walk meets the plane only
        // at r.
        return false;
    }
    // The segment's line passes through the wedge iff orient3d(u, r, p, a),
    // orient3d(u, r, b, p) and the sign of the edge at infinity, -o1, agree.
    // Both are odd permutations of orient3d(r, x, y, u).
    let sigma = -o1;
    let e1 = -orient_r_u(ra, rb, p, a, u);
    let e2 = -orient_r_u(ra, rb, b, p, u);
    e1 == sigma && e2 == sigma
}

/// Sign of `orient3d(r, x, y, u)` with `r = ra + delta (rb - ra)` and `u`
/// perturbed, `u`'s infinitesimal dominating `delta`.
fn orient_r_u(ra: Point3, rb: Point3, x: Point3, y: Point3, u: Point3) -> i8 {
    let s = orient_u(ra, x, y, u);
    if s != 0 {
        s
    } else {
        orient_u(rb, x, y, u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn random_point(rng: &mut impl Rng) -> Point3 {
        [
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        ]
    }

    /// Floating-point reference for the wedge walk at generic positions.
    fn wedge_reference(u: Point3, r: Point3, p: Point3, a: Point3, b: Point3) -> bool {
        // Solve u + t (r - u) = p + s (a - p) + w (b - p) by Cramer's rule.
        let (d, ea, eb, rhs) = (
            geom::sub(r, u),
            geom::sub(a, p),
            geom::sub(b, p),
            geom::sub(u, p),
        );
        // t d - s ea - w eb = -rhs
        let m = [
            [d[0], -ea[0], -eb[0]],
            [d[1], -ea[1], -eb[1]],
            [d[2], -ea[2], -eb[2]],
        ];
        let det3 = |m: [[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let det = det3(m);
        let col = |k: usize| {
            let mut mm = m;
            for (i, row) in mm.iter_mut().enumerate() {
                row[k] = -rhs[i];
            }
            det3(mm) / det
        };
        let (t, s, w) = (col(0), col(1), col(2));
        (0.0..=1.0).contains(&t) && s >= 0.0 && w >= 0.0
    }

    #[test]
    fn wedge_walk_agrees_with_floating_point_at_generic_positions() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut hits = 0;
        for _ in 0..20000 {
            let [u, ra, p, a, b] = [0; 5].map(|_| random_point(&mut rng));
            let got = walk_crosses_wedge(u, (ra, b), p, a, b);
            // rb = b keeps r = ra + delta (b - ra): generic, so delta -> 0.
            assert_eq!(
                got,
                wedge_reference(u, ra, p, a, b),
                "u {u:?} r {ra:?} p {p:?} a {a:?} b {b:?}"
            );
            hits += got as usize;
        }
        assert!(hits > 1000, "the test exercises crossings ({hits})");
    }

    #[test]
    fn segment_crossing_agrees_with_floating_point_at_generic_positions() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let mut hits = 0;
        for _ in 0..20000 {
            let [u, p, a, b, c] = [0; 5].map(|_| random_point(&mut rng));
            let n = geom::cross(geom::sub(b, a), geom::sub(c, a));
            let (du, dp) = (geom::dot(geom::sub(u, a), n), geom::dot(geom::sub(p, a), n));
            let expect = if du * dp >= 0.0 {
                false
            } else {
                let t = du / (du - dp);
                let x = [0, 1, 2].map(|k| u[k] + t * (p[k] - u[k]));
                let e = |q: Point3, r: Point3| {
                    geom::dot(geom::cross(geom::sub(r, q), geom::sub(x, q)), n)
                };
                e(a, b) > 0.0 && e(b, c) > 0.0 && e(c, a) > 0.0
            };
            assert_eq!(segment_crosses_triangle(u, p, a, b, c), expect);
            hits += expect as usize;
        }
        assert!(hits > 500, "the test exercises crossings ({hits})");
    }

    #[test]
    fn half_space_shortcut_agrees_with_the_walk_at_every_vertex() {
        // Saddle vertices (inside of the tori), convex and concave ones;
        // directions at random, some exactly along fan edges.
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for m in [
            crate::shapes::torus(1.0, 0.4, 16, 9),
            crate::shapes::torus_knot_tube(2, 3, 0.2, 60, 8),
            crate::shapes::demo_shape(),
        ] {
            let lab = Labeller::new(&m.positions, &m.triangles, 1e-6);
            for p in 0..m.positions.len() as u32 {
                let pp = m.positions[p as usize];
                for k in 0..12 {
                    let u = if k < 10 {
                        let d = random_point(&mut rng);
                        [pp[0] + d[0], pp[1] + d[1], pp[2] + d[2]]
                    } else {
                        // Along (or opposite) a neighbour: on two planes.
                        let q = m.positions[lab.triangles[lab.incident(p)[0] as usize]
                            .into_iter()
                            .find(|&v| v != p)
                            .unwrap() as usize];
                        let s = if k == 10 { 2.0 } else { -1.0 };
                        [0, 1, 2].map(|i| pp[i] + s * (q[i] - pp[i]))
                    };
                    let quick = lab.inside_next_to_vertex(u, p, None);
                    let planes = lab.fan_planes(p);
                    let filtered = lab.inside_next_to_vertex(u, p, Some(&planes));
                    assert_eq!(quick, filtered, "vertex {p}, u {u:?}");
                    let walk = lab.inside_by_walk(u, p);
                    assert_eq!(quick, walk, "vertex {p}, u {u:?}");
                }
            }
        }
    }

    #[test]
    fn filtered_fan_orientation_agrees_with_the_exact_one() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let (mut decided, mut undecided) = (0, 0);
        for i in 0..50_000 {
            let [p, a, b, mut u] = [0; 4].map(|_| random_point(&mut rng));
            if i % 3 == 0 {
                // u (nearly) on the plane of p, a, b.
                let (s, t): (f64, f64) = (rng.r#gen(), rng.r#gen());
                u = [0, 1, 2].map(|k| p[k] + s * (a[k] - p[k]) + t * (b[k] - p[k]));
                if i % 6 == 0 {
                    u[0] += 1e-17;
                }
            }
            match FanPlane::new(p, a, b).orient(geom::sub(u, p)) {
                Some(sign) => {
                    assert_eq!(sign, orient_u(p, a, b, u), "{p:?} {a:?} {b:?} {u:?}");
                    decided += 1;
                }
                None => undecided += 1,
            }
        }
        assert!(
            decided > 30_000 && undecided > 1_000,
            "{decided} {undecided}"
        );
    }

    #[test]
    fn outward_f32_boxes_contain_the_triangle() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        for i in 0..10_000 {
            let scale = [1e-30, 1e-3, 1.0, 7e5, 3e38][i % 5];
            let mut p = || [0; 3].map(|_| (rng.r#gen::<f64>() - 0.5) * scale);
            let (a, b, c) = (p(), p(), p());
            let (lo, hi) = outward_box(a, b, c);
            for q in [a, b, c] {
                for k in 0..3 {
                    assert!(
                        f64::from(lo[k]) <= q[k] && q[k] <= f64::from(hi[k]),
                        "{q:?}"
                    );
                }
            }
        }
        assert_eq!(f32_step(0.0, true), f32::from_bits(1));
        assert_eq!(f32_step(-1.0, true), -f32_step(1.0, false));
        assert!(f32_step(1.0, true) > 1.0 && f32_step(1.0, false) < 1.0);
    }

    #[test]
    fn cube_corner_cone() {
        let cube = crate::shapes::cuboid([0.0; 3], [1.0; 3]);
        let lab = Labeller::new(&cube.positions, &cube.triangles, 1e-6);
        // Vertex 0 is the corner (0, 0, 0): the octant x, y, z > 0 is inside.
        for (u, inside) in [
            ([0.2, 0.3, 0.4], true),
            ([0.2, 0.3, -0.4], false),
            ([-0.2, 0.3, 0.4], false),
            ([0.9, 0.9, 0.9], true),
            ([0.5, 0.5, 0.0], false), // on a face: the perturbation decides, +x then +y: ... (z = 0 face)
        ] {
            let got = lab.inside_next_to_vertex(u, 0, None);
            if u[2] != 0.0 {
                assert_eq!(got, inside, "{u:?}");
            }
        }
    }
}
