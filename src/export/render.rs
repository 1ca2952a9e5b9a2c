//! A small deterministic ray caster for pictures like the paper's Figures 3
//! and 4: the mesh shaded light grey, the balls shaded in colour over it
//! (semi-transparent) or beside it. Bounding-volume hierarchies over the
//! triangles and over the balls; rows in parallel.

use super::atomic::write_atomic;
use super::{check_balls, ExportError};
use crate::geom::Aabb;
use crate::geom::{cross, dot, norm, sub, Ball, Point3};
use crate::mesh::TriMesh;
use rayon::prelude::*;
use std::io::Write;
use std::path::Path;

/// Which axis of the mesh points up in the picture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Up {
    /// Chosen from the mesh by [`Up::choose`] (the default).
    #[default]
    Auto,
    /// `+x` up.
    X,
    /// `+y` up (common for graphics models: the dragon, most bunnies).
    Y,
    /// `+z` up (robots, CAD, the full-resolution bunny of the data folder).
    Z,
}

impl std::fmt::Display for Up {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Up::Auto => "auto",
            Up::X => "x",
            Up::Y => "y",
            Up::Z => "z",
        })
    }
}

/// [`Up::choose`]: the share of the surface area that a flat base must have.
const BASE_SHARE: f64 = 0.02;
/// [`Up::choose`]: how much larger than any other axis's a base must be.
const BASE_LEAD: f64 = 2.0;

impl Up {
    /// The up axis of `mesh` by a fixed rule, for pictures that stand
    /// upright without options (a presentation choice, not a measurement):
    ///
    /// 1. A flat base: the triangles facing down along an axis (unit normal
    ///    below -0.9 on it) with their centroid within 2% of the bottom of
    ///    the bounding box. If those of one axis make at least 2% of the
    ///    surface area and twice as much as any other axis's, that axis is
    ///    up (a statue on its plinth, the bunny on its base, a chess piece).
    /// 2. Otherwise the axis of the middle bounding-box extent: a model is
    ///    usually longer (head to tail) than tall, and taller than deep
    ///    (the dragon, a cow).
    ///
    /// Of the shared meshes, the dragon, the cow and the low-resolution
    /// bunnies come out `y`, the full-resolution bunny `z`.
    ///
    /// ```
    /// use ballcover::export::Up;
    /// // A box 4 by 1 by 2 rests on its largest faces, the 4 x 2 ones.
    /// let b = ballcover::shapes::cuboid([0.0; 3], [4.0, 1.0, 2.0]);
    /// assert_eq!(Up::choose(&b), Up::Y);
    /// ```
    pub fn choose(mesh: &TriMesh) -> Up {
        let p = &mesh.positions;
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for q in p {
            for k in 0..3 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
        let mut total = 0.0;
        let mut base = [0.0f64; 3];
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| p[i as usize]);
            let n = cross(sub(b, a), sub(c, a));
            let l = norm(n);
            if l.is_nan() || l <= 0.0 {
                continue;
            }
            total += l / 2.0;
            for k in 0..3 {
                let centroid = (a[k] + b[k] + c[k]) / 3.0;
                if n[k] / l < -0.9 && centroid - lo[k] < 0.02 * (hi[k] - lo[k]) {
                    base[k] += l / 2.0;
                }
            }
        }
        let axes = [Up::X, Up::Y, Up::Z];
        let best = (0..3).fold(0, |m, k| if base[k] > base[m] { k } else { m });
        let lead = (0..3)
            .filter(|&k| k != best)
            .all(|k| base[best] >= BASE_LEAD * base[k]);
        if total > 0.0 && base[best] >= BASE_SHARE * total && lead {
            return axes[best];
        }
        let mut order = [0, 1, 2];
        order.sort_by(|&i, &j| (hi[i] - lo[i]).total_cmp(&(hi[j] - lo[j])).then(i.cmp(&j)));
        axes[order[1]]
    }

    /// `self`, or for [`Up::Auto`] the axis [`Up::choose`] picks.
    pub fn resolve(self, mesh: &TriMesh) -> Up {
        match self {
            Up::Auto => Up::choose(mesh),
            up => up,
        }
    }
}

/// Options of [`render`].
#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Image width in pixels (default 1024).
    pub width: u32,
    /// Image height in pixels (default 768).
    pub height: u32,
    /// Degrees around the up axis from the front view, positive to the
    /// right (default 35: a 3/4 view from the front right).
    pub azimuth: f64,
    /// Degrees above the horizon (default 25).
    pub elevation: f64,
    /// The up axis (default [`Up::Auto`]: [`Up::choose`]). The front view
    /// looks along `+y` for `z` up, along `-z` for `y` up and along `+z`
    /// for `x` up.
    pub up: Up,
    /// Draw the balls beside the mesh (two panels of the same view, mesh on
    /// the left) instead of over it.
    pub side_by_side: bool,
    /// Opacity of the balls drawn over the mesh, in `[0, 1]` (default
    /// 0.5). Side-by-side panels draw the balls opaque.
    pub ball_opacity: f64,
    /// Supersampling: `samples x samples` rays per pixel (default 2).
    pub samples: u32,
    /// Vertical field of view in degrees (default 30).
    pub fov: f64,
}

impl std::str::FromStr for Up {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "auto" => Ok(Up::Auto),
            "x" => Ok(Up::X),
            "y" => Ok(Up::Y),
            "z" => Ok(Up::Z),
            _ => Err(format!("unknown up axis `{s}`: expected auto, x, y or z")),
        }
    }
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 1024,
            height: 768,
            azimuth: 35.0,
            elevation: 25.0,
            up: Up::Auto,
            side_by_side: false,
            ball_opacity: 0.5,
            samples: 2,
            fov: 30.0,
        }
    }
}

/// An 8-bit RGB picture, rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 3` bytes, RGB, row-major from the top.
    pub rgb: Vec<u8>,
}

impl Image {
    /// A picture filled with one colour.
    pub fn new(width: u32, height: u32, fill: [u8; 3]) -> Image {
        let rgb = fill
            .iter()
            .copied()
            .cycle()
            .take(width as usize * height as usize * 3)
            .collect();
        Image { width, height, rgb }
    }

    /// The colour at column `x`, row `y` (from the top).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = (y as usize * self.width as usize + x as usize) * 3;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// Sets the colour at column `x`, row `y`; outside the picture, nothing.
    pub fn set(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && x < i64::from(self.width) && y < i64::from(self.height) {
            let i = (y as usize * self.width as usize + x as usize) * 3;
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    /// Encodes the picture as PNG (8-bit RGB, deterministic bytes).
    pub fn encode_png<W: Write>(&self, w: W) -> Result<(), ExportError> {
        let mut enc = png::Encoder::new(w, self.width, self.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        writer.write_image_data(&self.rgb)?;
        writer.finish()?;
        Ok(())
    }
}

/// Writes `image` as a PNG file, whole or not at all; errors when `path`
/// is one of `protect` or does not end in `.png` (PNG bytes under another
/// image extension would mislead every viewer).
pub fn write_png(path: &Path, image: &Image, protect: &[&Path]) -> Result<(), ExportError> {
    super::atomic::checked_target(path, protect)?;
    super::check_png_name(path)?;
    write_atomic(path, protect, |w| image.encode_png(w))
}

// ---------------------------------------------------------------- BVH

impl Aabb {
    /// Entry distance of the ray into the box within `[0, tmax]`, if any.
    #[inline]
    fn hit(&self, o: &Point3, inv: &Point3, tmax: f64) -> Option<f64> {
        let mut t0 = 0.0f64;
        let mut t1 = tmax;
        for k in 0..3 {
            let a = (self.lo[k] - o[k]) * inv[k];
            let b = (self.hi[k] - o[k]) * inv[k];
            let (a, b) = if a < b { (a, b) } else { (b, a) };
            t0 = if a > t0 { a } else { t0 };
            t1 = if b < t1 { b } else { t1 };
            if t0 > t1 {
                return None;
            }
        }
        Some(t0)
    }
}

#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    /// Leaf: first primitive; inner: index of the second child (the first is next).
    index: u32,
    /// Leaf: number of primitives (> 0); inner: 0.
    count: u32,
}

/// A BVH over primitives given by their boxes; `order` lists primitive
/// indices leaf by leaf.
struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

const LEAF: usize = 4;

impl Bvh {
    fn new(boxes: &[Aabb]) -> Bvh {
        let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * boxes.len() / LEAF + 1);
        if !boxes.is_empty() {
            nodes.push(Node {
                bounds: Aabb::EMPTY,
                index: 0,
                count: 0,
            });
            Self::build_rec(&mut nodes, &mut order, boxes, 0, 0, boxes.len());
        }
        Bvh { nodes, order }
    }

    /// Builds the subtree of `order[s..e]` into the already allocated node `ni`.
    fn build_rec(
        nodes: &mut Vec<Node>,
        order: &mut [u32],
        boxes: &[Aabb],
        ni: usize,
        s: usize,
        e: usize,
    ) {
        let centre = |i: u32, k: usize| {
            let b = &boxes[i as usize];
            b.lo[k] + b.hi[k]
        };
        let mut bounds = Aabb::EMPTY;
        let mut cb = Aabb::EMPTY;
        for &i in &order[s..e] {
            bounds.grow(&boxes[i as usize]);
            let c: Point3 = std::array::from_fn(|k| centre(i, k));
            cb.grow(&Aabb { lo: c, hi: c });
        }
        nodes[ni].bounds = bounds;
        let ext: Point3 = std::array::from_fn(|k| cb.hi[k] - cb.lo[k]);
        if e - s <= LEAF || ext.iter().all(|&x| x <= 0.0) {
            nodes[ni].index = s as u32;
            nodes[ni].count = (e - s) as u32;
            return;
        }
        let axis = (0..3)
            .max_by(|&a, &b| ext[a].total_cmp(&ext[b]).then(b.cmp(&a)))
            .unwrap_or(0);
        let mid = s + (e - s) / 2;
        order[s..e].select_nth_unstable_by(mid - s, |&a, &b| {
            centre(a, axis).total_cmp(&centre(b, axis)).then(a.cmp(&b))
        });
        let left = nodes.len();
        nodes.push(Node {
            bounds: Aabb::EMPTY,
            index: 0,
            count: 0,
        });
        Self::build_rec(nodes, order, boxes, left, s, mid);
        let right = nodes.len();
        nodes.push(Node {
            bounds: Aabb::EMPTY,
            index: 0,
            count: 0,
        });
        nodes[ni].index = right as u32;
        Self::build_rec(nodes, order, boxes, right, mid, e);
    }

    /// Nearest hit: `test(primitive, tmax)` returns a hit distance below
    /// `tmax`, if any; returns the nearest primitive and its distance.
    #[inline]
    fn nearest(
        &self,
        o: &Point3,
        d: &Point3,
        mut tmax: f64,
        mut test: impl FnMut(u32, f64) -> Option<f64>,
    ) -> Option<(u32, f64)> {
        if self.nodes.is_empty() {
            return None;
        }
        let inv: Point3 = std::array::from_fn(|k| 1.0 / d[k]);
        let mut best = None;
        let mut stack = [0u32; 64];
        let mut sp = 0usize;
        self.nodes[0].bounds.hit(o, &inv, tmax)?;
        let mut cur = 0usize;
        loop {
            let n = &self.nodes[cur];
            if n.count > 0 {
                for &p in &self.order[n.index as usize..(n.index + n.count) as usize] {
                    if let Some(t) = test(p, tmax) {
                        if t < tmax {
                            tmax = t;
                            best = Some((p, t));
                        }
                    }
                }
            } else {
                let (a, b) = (cur + 1, n.index as usize);
                let ha = self.nodes[a].bounds.hit(o, &inv, tmax);
                let hb = self.nodes[b].bounds.hit(o, &inv, tmax);
                match (ha, hb) {
                    (Some(ta), Some(tb)) => {
                        let (near, far) = if ta <= tb { (a, b) } else { (b, a) };
                        if sp < stack.len() {
                            stack[sp] = far as u32;
                            sp += 1;
                        }
                        cur = near;
                        continue;
                    }
                    (Some(_), None) => {
                        cur = a;
                        continue;
                    }
                    (None, Some(_)) => {
                        cur = b;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the next node whose box is still in reach.
            loop {
                if sp == 0 {
                    return best;
                }
                sp -= 1;
                let c = stack[sp] as usize;
                if self.nodes[c].bounds.hit(o, &inv, tmax).is_some() {
                    cur = c;
                    break;
                }
            }
        }
    }
}

// ---------------------------------------------------------------- scene

fn normalize(a: Point3) -> Point3 {
    let n = norm(a);
    if n > 0.0 {
        a.map(|c| c / n)
    } else {
        a
    }
}

fn add(a: Point3, b: Point3) -> Point3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(a: Point3, s: f64) -> Point3 {
    a.map(|c| c * s)
}

/// Triangles laid out for intersection, in BVH order.
struct Tri {
    v0: Point3,
    e1: Point3,
    e2: Point3,
    /// Corner normals (smooth where the surface is smooth, flat at creases).
    n: [Point3; 3],
}

struct Scene {
    tris: Vec<Tri>,
    tri_bvh: Bvh,
    balls: Vec<Ball>,
    ball_bvh: Bvh,
}

impl Scene {
    fn new(mesh: &TriMesh, balls: &[Ball]) -> Scene {
        let p = &mesh.positions;
        let face_n: Vec<Point3> = mesh
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| p[i as usize]);
                cross(sub(b, a), sub(c, a))
            })
            .collect();
        let mut vn = vec![[0.0; 3]; p.len()];
        for (t, n) in mesh.triangles.iter().zip(&face_n) {
            for &i in t {
                vn[i as usize] = add(vn[i as usize], *n);
            }
        }
        let vn: Vec<Point3> = vn.into_iter().map(normalize).collect();
        let boxes: Vec<Aabb> = mesh
            .triangles
            .iter()
            .map(|t| {
                let mut b = Aabb::EMPTY;
                for &i in t {
                    let q = p[i as usize];
                    b.grow(&Aabb { lo: q, hi: q });
                }
                b
            })
            .collect();
        let mut tri_bvh = Bvh::new(&boxes);
        let tris: Vec<Tri> = tri_bvh
            .order
            .iter()
            .map(|&ti| {
                let t = mesh.triangles[ti as usize];
                let [a, b, c] = t.map(|i| p[i as usize]);
                let fnrm = normalize(face_n[ti as usize]);
                let n = t.map(|i| {
                    let v = vn[i as usize];
                    if dot(v, fnrm) > 0.8 {
                        v
                    } else {
                        fnrm
                    }
                });
                Tri {
                    v0: a,
                    e1: sub(b, a),
                    e2: sub(c, a),
                    n,
                }
            })
            .collect();
        // Triangles are stored in leaf order: the order is now the identity.
        tri_bvh.order = (0..tris.len() as u32).collect();
        let ball_boxes: Vec<Aabb> = balls
            .iter()
            .map(|b| Aabb {
                lo: b.center.map(|c| c - b.radius),
                hi: b.center.map(|c| c + b.radius),
            })
            .collect();
        let ball_bvh = Bvh::new(&ball_boxes);
        Scene {
            tris,
            tri_bvh,
            balls: balls.to_vec(),
            ball_bvh,
        }
    }

    /// Nearest triangle hit: distance and shading normal.
    fn hit_mesh(&self, o: &Point3, d: &Point3) -> Option<(f64, Point3)> {
        let mut best_uv = (0.0, 0.0);
        let hit = self.tri_bvh.nearest(o, d, f64::INFINITY, |i, tmax| {
            let t = &self.tris[i as usize];
            let pv = cross(*d, t.e2);
            let det = dot(t.e1, pv);
            if det.abs() < 1e-300 {
                return None;
            }
            let inv = 1.0 / det;
            let tv = sub(*o, t.v0);
            let u = dot(tv, pv) * inv;
            if !(0.0..=1.0).contains(&u) {
                return None;
            }
            let qv = cross(tv, t.e1);
            let v = dot(*d, qv) * inv;
            if v < 0.0 || u + v > 1.0 {
                return None;
            }
            let dist = dot(t.e2, qv) * inv;
            if dist > 0.0 && dist < tmax {
                best_uv = (u, v);
                Some(dist)
            } else {
                None
            }
        });
        hit.map(|(i, dist)| {
            let t = &self.tris[i as usize];
            let (u, v) = best_uv;
            let w = 1.0 - u - v;
            let n = normalize(add(
                add(scale(t.n[0], w), scale(t.n[1], u)),
                scale(t.n[2], v),
            ));
            (dist, n)
        })
    }

    /// Nearest entry into a ball: distance, ball index, outward normal.
    fn hit_balls(&self, o: &Point3, d: &Point3) -> Option<(f64, u32, Point3)> {
        let hit = self.ball_bvh.nearest(o, d, f64::INFINITY, |i, tmax| {
            let b = &self.balls[i as usize];
            let oc = sub(*o, b.center);
            let bq = dot(oc, *d);
            let c = dot(oc, oc) - b.radius * b.radius;
            let disc = bq * bq - c;
            if disc < 0.0 {
                return None;
            }
            let t = -bq - disc.sqrt();
            (t > 0.0 && t < tmax).then_some(t)
        });
        hit.map(|(i, t)| {
            let b = &self.balls[i as usize];
            let p = add(*o, scale(*d, t));
            (t, i, normalize(sub(p, b.center)))
        })
    }
}

// ---------------------------------------------------------------- camera

struct Camera {
    eye: Point3,
    fwd: Point3,
    right: Point3,
    up: Point3,
    tan_h: f64,
    tan_v: f64,
}

/// The camera basis for a view direction; `offset` points from the target
/// to the eye.
fn view_basis(opts: &RenderOptions) -> (Point3, Point3, Point3) {
    let (right, front, up): (Point3, Point3, Point3) = match opts.up {
        // `render` resolves `Auto` first.
        Up::Z | Up::Auto => ([1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]),
        Up::Y => ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        Up::X => ([0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]),
    };
    let (az, el) = (opts.azimuth.to_radians(), opts.elevation.to_radians());
    let offset = normalize(add(
        add(
            scale(right, az.sin() * el.cos()),
            scale(front, az.cos() * el.cos()),
        ),
        scale(up, el.sin()),
    ));
    let fwd = scale(offset, -1.0);
    let mut r = cross(fwd, up);
    if norm(r) < 1e-9 {
        // Looking straight down or up: any right vector across the up axis.
        r = right;
    }
    let r = normalize(r);
    let u = cross(r, fwd);
    (fwd, r, u)
}

/// A camera that sees every vertex and ball, centred, with a margin.
fn fit_camera(mesh: &TriMesh, balls: &[Ball], opts: &RenderOptions, aspect: f64) -> Camera {
    let (fwd, right, up) = view_basis(opts);
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut grow = |p: Point3, r: f64| {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k] - r);
            hi[k] = hi[k].max(p[k] + r);
        }
    };
    for &p in &mesh.positions {
        grow(p, 0.0);
    }
    for b in balls {
        grow(b.center, b.radius);
    }
    if !lo[0].is_finite() {
        lo = [-1.0; 3];
        hi = [1.0; 3];
    }
    let centre: Point3 = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
    let tan_v = (opts.fov.to_radians() / 2.0).tan();
    let tan_h = tan_v * aspect;
    let margin = 0.88;
    // Camera coordinates of the points: (x right, y up, z toward the eye).
    let mut pts: Vec<(Point3, f64)> = mesh.positions.iter().map(|&p| (p, 0.0)).collect();
    pts.extend(balls.iter().map(|b| (b.center, b.radius)));
    if pts.is_empty() {
        pts.push((lo, 0.0));
        pts.push((hi, 0.0));
    }
    let cam: Vec<(f64, f64, f64, f64)> = pts
        .iter()
        .map(|(p, r)| {
            let q = sub(*p, centre);
            (dot(q, right), dot(q, up), -dot(q, fwd), *r)
        })
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y, _, r) in &cam {
        x0 = x0.min(x - r);
        x1 = x1.max(x + r);
        y0 = y0.min(y - r);
        y1 = y1.max(y + r);
    }
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (th, tv) = (tan_h * margin, tan_v * margin);
    let mut dist: f64 = 0.0;
    for &(x, y, z, r) in &cam {
        let need = z + r + ((x - cx).abs() + r) / th;
        let need_v = z + r + ((y - cy).abs() + r) / tv;
        dist = dist.max(need).max(need_v);
    }
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max).max(1e-12);
    dist = dist.max(extent * 1e-3);
    let mut target = add(add(centre, scale(right, cx)), scale(up, cy));
    // Perspective shifts the picture of the object off centre: centre its
    // projected extent (a few fixed-point steps at the same distance).
    for _ in 0..3 {
        let eye = add(target, scale(fwd, -dist));
        let (mut sx0, mut sx1, mut sy0, mut sy1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (p, r) in &pts {
            let q = sub(*p, eye);
            let z = dot(q, fwd);
            if z <= 0.0 {
                continue;
            }
            let (x, y) = (dot(q, right) / z, dot(q, up) / z);
            let e = r / z;
            sx0 = sx0.min(x - e);
            sx1 = sx1.max(x + e);
            sy0 = sy0.min(y - e);
            sy1 = sy1.max(y + e);
        }
        if !(sx0.is_finite() && sy0.is_finite()) {
            break;
        }
        let (mx, my) = (0.5 * (sx0 + sx1), 0.5 * (sy0 + sy1));
        target = add(add(target, scale(right, mx * dist)), scale(up, my * dist));
    }
    Camera {
        eye: add(target, scale(fwd, -dist)),
        fwd,
        right,
        up,
        tan_h,
        tan_v,
    }
}

// ---------------------------------------------------------------- shading

const MESH_RGB: Point3 = [0.80, 0.80, 0.78];

/// A pleasant colour per ball: hues spaced by the golden ratio.
fn ball_colour(i: u32) -> Point3 {
    let h = (f64::from(i) * 0.618_033_988_749_895).fract() * 6.0;
    let (s, v) = (0.55, 0.95);
    let c = v * s;
    let x = c * (1.0 - ((h % 2.0) - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    [r + m, g + m, b + m]
}

struct Light {
    key: Point3,
    half: Point3,
    view: Point3,
}

fn lambert(n: Point3, light: &Light, base: Point3, spec: f64) -> Point3 {
    let diff = dot(n, light.key).max(0.0);
    let fill = dot(n, light.view).max(0.0);
    let k = 0.22 + 0.63 * diff + 0.2 * fill;
    let s = spec * dot(n, light.half).max(0.0).powi(40);
    base.map(|c| (c * k + s).min(1.0))
}

fn background(v: f64) -> Point3 {
    // v in [0, 1] from top to bottom.
    let top = [1.0, 1.0, 1.0];
    let bottom = [0.88, 0.9, 0.93];
    std::array::from_fn(|k| top[k] * (1.0 - v) + bottom[k] * v)
}

#[derive(Clone, Copy, PartialEq)]
enum Panel {
    /// Mesh with the balls over it.
    Overlay,
    /// The mesh alone.
    Mesh,
    /// The balls alone, opaque.
    Balls,
}

fn shade(
    scene: &Scene,
    light: &Light,
    o: &Point3,
    d: &Point3,
    panel: Panel,
    alpha: f64,
    bg: Point3,
) -> Point3 {
    let mesh_hit = if panel != Panel::Balls {
        scene.hit_mesh(o, d)
    } else {
        None
    };
    let mesh_col = mesh_hit.map(|(_, n)| {
        let n = if dot(n, *d) > 0.0 { scale(n, -1.0) } else { n };
        lambert(n, light, MESH_RGB, 0.08)
    });
    let ball_hit = if panel != Panel::Mesh {
        scene.hit_balls(o, d)
    } else {
        None
    };
    match ball_hit {
        Some((tb, i, n)) if mesh_hit.is_none_or(|(tm, _)| tb < tm) => {
            let facing = (-dot(n, *d)).clamp(0.0, 1.0);
            let rim = if facing < 0.3 {
                0.55 + 1.5 * facing
            } else {
                1.0
            };
            let c = lambert(n, light, ball_colour(i), 0.35).map(|c| c * rim.min(1.0));
            let a = if panel == Panel::Balls { 1.0 } else { alpha };
            let under = mesh_col.unwrap_or(bg);
            std::array::from_fn(|k| a * c[k] + (1.0 - a) * under[k])
        }
        _ => mesh_col.unwrap_or(bg),
    }
}

/// The largest picture width or height [`render`] accepts, in pixels: a
/// size limit (an RGB picture of 16384 x 16384 is 768 MiB), not a
/// tolerance; larger requests are an option error before anything is
/// allocated.
pub const MAX_PICTURE_SIDE: u32 = 16384;

/// Renders the mesh with the balls (over it, or beside it with
/// `side_by_side`). Deterministic: the same input gives the same pixels.
///
/// ```
/// use ballcover::export::{render, RenderOptions};
/// use ballcover::geom::Ball;
/// let mesh = ballcover::mesh::TriMesh::from_parts(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///     vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
///     "tetrahedron",
/// );
/// let balls = [Ball { center: [0.25, 0.25, 0.25], radius: 0.5 }];
/// let opts = RenderOptions { width: 64, height: 48, ..Default::default() };
/// let img = render(&mesh, &balls, &opts).unwrap();
/// assert_eq!(img.rgb.len(), 64 * 48 * 3);
/// ```
pub fn render(mesh: &TriMesh, balls: &[Ball], opts: &RenderOptions) -> Result<Image, ExportError> {
    check_balls(balls)?;
    let resolved = RenderOptions {
        up: opts.up.resolve(mesh),
        ..opts.clone()
    };
    let opts = &resolved;
    let max = MAX_PICTURE_SIDE;
    if opts.width == 0 || opts.height == 0 || opts.width > max || opts.height > max {
        return Err(ExportError::Option(format!(
            "picture size {}x{} must be between 1x1 and {max}x{max}",
            opts.width, opts.height
        )));
    }
    if !(0.0..=1.0).contains(&opts.ball_opacity) {
        return Err(ExportError::Option(format!(
            "ball opacity {} must be in [0, 1]",
            opts.ball_opacity
        )));
    }
    let angles_ok = opts.azimuth.is_finite() && opts.elevation.is_finite();
    if !(angles_ok && opts.fov > 1.0 && opts.fov < 150.0) {
        return Err(ExportError::Option(
            "field of view must be in (1, 150) degrees and the angles finite".to_string(),
        ));
    }
    if opts.samples == 0 || opts.samples > 8 {
        return Err(ExportError::Option(format!(
            "samples {} must be in 1..=8",
            opts.samples
        )));
    }
    if let Some(i) = mesh
        .triangles
        .iter()
        .position(|t| t.iter().any(|&v| v as usize >= mesh.positions.len()))
    {
        return Err(ExportError::Option(format!(
            "triangle {i} refers to a vertex beyond the {} positions",
            mesh.positions.len()
        )));
    }
    let scene = Scene::new(mesh, balls);
    let (w, h) = (opts.width as usize, opts.height as usize);
    let panels: Vec<(Panel, usize, usize)> = if opts.side_by_side {
        vec![(Panel::Mesh, 0, w / 2), (Panel::Balls, w / 2, w)]
    } else {
        vec![(Panel::Overlay, 0, w)]
    };
    let cams: Vec<Camera> = panels
        .iter()
        .map(|&(_, x0, x1)| fit_camera(mesh, balls, opts, (x1 - x0).max(1) as f64 / h as f64))
        .collect();
    let s = opts.samples as usize;
    let rows: Vec<Vec<u8>> = (0..h)
        .into_par_iter()
        .map(|y| {
            let mut row = vec![0u8; w * 3];
            for (pi, &(panel, x0, x1)) in panels.iter().enumerate() {
                let cam = &cams[pi];
                let key = normalize(add(
                    add(scale(cam.fwd, -0.55), scale(cam.up, 0.65)),
                    scale(cam.right, -0.5),
                ));
                let view = scale(cam.fwd, -1.0);
                let light = Light {
                    key,
                    half: normalize(add(key, view)),
                    view,
                };
                let pw = (x1 - x0).max(1) as f64;
                for x in x0..x1 {
                    let mut acc = [0.0; 3];
                    for sy in 0..s {
                        for sx in 0..s {
                            let fx = ((x - x0) as f64 + (sx as f64 + 0.5) / s as f64) / pw;
                            let fy = (y as f64 + (sy as f64 + 0.5) / s as f64) / h as f64;
                            let px = (2.0 * fx - 1.0) * cam.tan_h;
                            let py = (1.0 - 2.0 * fy) * cam.tan_v;
                            let d = normalize(add(
                                add(cam.fwd, scale(cam.right, px)),
                                scale(cam.up, py),
                            ));
                            let c = shade(
                                &scene,
                                &light,
                                &cam.eye,
                                &d,
                                panel,
                                opts.ball_opacity,
                                background(fy),
                            );
                            for k in 0..3 {
                                acc[k] += c[k];
                            }
                        }
                    }
                    let n = (s * s) as f64;
                    for k in 0..3 {
                        row[x * 3 + k] = (acc[k] / n * 255.0).round().clamp(0.0, 255.0) as u8;
                    }
                }
            }
            if opts.side_by_side && w >= 2 {
                // A thin separator between the panels.
                let x = w / 2;
                row[x * 3..x * 3 + 3].copy_from_slice(&[200, 200, 205]);
            }
            row
        })
        .collect();
    Ok(Image {
        width: opts.width,
        height: opts.height,
        rgb: rows.concat(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (no dependency for unit tests).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn point(&mut self, s: f64) -> Point3 {
            [
                s * (2.0 * self.next() - 1.0),
                s * (2.0 * self.next() - 1.0),
                s * (2.0 * self.next() - 1.0),
            ]
        }
    }

    #[test]
    fn bvh_hits_match_brute_force() {
        let mut rng = Lcg(7);
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for t in 0..300u32 {
            let c = rng.point(2.0);
            for _ in 0..3 {
                positions.push(add(c, rng.point(0.3)));
            }
            triangles.push([3 * t, 3 * t + 1, 3 * t + 2]);
        }
        let mesh = TriMesh::from_parts(positions, triangles, "soup");
        let balls: Vec<Ball> = (0..200)
            .map(|_| Ball {
                center: rng.point(2.0),
                radius: 0.05 + 0.2 * rng.next(),
            })
            .collect();
        let scene = Scene::new(&mesh, &balls);
        let (mut tri_hits, mut ball_hits) = (0, 0);
        for _ in 0..3000 {
            let o = add(rng.point(1.0), [0.0, 0.0, 6.0]);
            let d = normalize(sub(rng.point(2.0), o));
            // Brute force over the triangles (stored in BVH order).
            let mut best = f64::INFINITY;
            for t in &scene.tris {
                let pv = cross(d, t.e2);
                let det = dot(t.e1, pv);
                if det.abs() < 1e-300 {
                    continue;
                }
                let tv = sub(o, t.v0);
                let u = dot(tv, pv) / det;
                let qv = cross(tv, t.e1);
                let v = dot(d, qv) / det;
                let dist = dot(t.e2, qv) / det;
                if (0.0..=1.0).contains(&u) && v >= 0.0 && u + v <= 1.0 && dist > 0.0 {
                    best = best.min(dist);
                }
            }
            match scene.hit_mesh(&o, &d) {
                Some((t, _)) => {
                    tri_hits += 1;
                    assert!((t - best).abs() <= 1e-9 * best, "{t} vs {best}");
                }
                None => assert!(best.is_infinite()),
            }
            let mut bb = f64::INFINITY;
            for b in &balls {
                let oc = sub(o, b.center);
                let bq = dot(oc, d);
                let disc = bq * bq - (dot(oc, oc) - b.radius * b.radius);
                if disc >= 0.0 && -bq - disc.sqrt() > 0.0 {
                    bb = bb.min(-bq - disc.sqrt());
                }
            }
            match scene.hit_balls(&o, &d) {
                Some((t, _, _)) => {
                    ball_hits += 1;
                    assert!((t - bb).abs() <= 1e-12 * bb, "{t} vs {bb}");
                }
                None => assert!(bb.is_infinite()),
            }
        }
        assert!(tri_hits > 300 && ball_hits > 300, "{tri_hits} {ball_hits}");
    }
}
