//! Exact geometric predicates. This module is the only caller of the
//! `robust` crate: every decision the pipeline takes from coordinates goes
//! through a function here, so callers see signs, never raw determinants.

use super::Point3;

fn coord(p: Point3) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// Orientation determinant of `a, b, c, d` with an exact sign (Shewchuk's
/// convention): positive when `d` lies below the plane through `a, b, c`,
/// where "above" is the side from which `a, b, c` appear counter-clockwise;
/// negative above; zero exactly when the four points are coplanar.
#[inline]
pub fn orient3d(a: Point3, b: Point3, c: Point3, d: Point3) -> f64 {
    robust::orient3d(coord(a), coord(b), coord(c), coord(d))
}

/// Sign of the 2D orientation of `a, b, c` in the coordinate plane that
/// drops axis `drop` (0, 1 or 2), exactly.
#[inline]
pub fn orient2d_projected(a: Point3, b: Point3, c: Point3, drop: usize) -> f64 {
    let (i, j) = match drop {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    robust::orient2d(
        robust::Coord { x: a[i], y: a[j] },
        robust::Coord { x: b[i], y: b[j] },
        robust::Coord { x: c[i], y: c[j] },
    )
}

/// True when `a, b, c` are exactly collinear (the triangle has zero area),
/// decided exactly: three points are collinear iff all three coordinate
/// projections of the triangle are degenerate.
pub fn collinear(a: Point3, b: Point3, c: Point3) -> bool {
    (0..3).all(|drop| orient2d_projected(a, b, c, drop) == 0.0)
}

/// The sign of a determinant, as the predicates below report it.
///
/// # Example
/// ```
/// use ballcover::geom::predicates::Sign;
/// assert_eq!(Sign::of(-2.5), Sign::Negative);
/// assert_eq!(Sign::of(-0.0), Sign::Zero);
/// assert_eq!(Sign::Negative.flip(), Sign::Positive);
/// assert_eq!(Sign::Negative.times(Sign::Negative), Sign::Positive);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sign {
    /// The determinant is negative.
    Negative,
    /// The determinant is exactly zero (a degenerate configuration).
    Zero,
    /// The determinant is positive.
    Positive,
}

impl Sign {
    /// The sign of `x` (`Zero` for `0.0` and `-0.0`).
    #[inline]
    pub fn of(x: f64) -> Sign {
        if x > 0.0 {
            Sign::Positive
        } else if x < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }

    /// The opposite sign.
    #[inline]
    pub fn flip(self) -> Sign {
        match self {
            Sign::Negative => Sign::Positive,
            Sign::Zero => Sign::Zero,
            Sign::Positive => Sign::Negative,
        }
    }

    /// The product of two signs.
    #[inline]
    pub fn times(self, other: Sign) -> Sign {
        match other {
            Sign::Positive => self,
            Sign::Zero => Sign::Zero,
            Sign::Negative => self.flip(),
        }
    }
}

/// Orientation of the tetrahedron `a, b, c, d` in the right-handed
/// convention used by the Delaunay module: the exact sign of
/// `det[b - a, c - a, d - a]`. `Positive` when `d` lies on the side of the
/// plane through `a, b, c` from which `a, b, c` appear counter-clockwise
/// (for example `a = 0, b = e_x, c = e_y, d = e_z`). This is the opposite
/// sign of [`orient3d`] (Shewchuk's convention).
///
/// # Example
/// ```
/// use ballcover::geom::predicates::{orientation, Sign};
/// let o = [0.0; 3];
/// assert_eq!(orientation(o, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]), Sign::Positive);
/// assert_eq!(orientation(o, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [3.0, 5.0, 0.0]), Sign::Zero);
/// ```
#[inline]
pub fn orientation(a: Point3, b: Point3, c: Point3, d: Point3) -> Sign {
    orientation_filtered(a, b, c, d, f64::INFINITY)
}

/// [`orientation`] with a first, static error bound `bound` (valid for the
/// caller's points, or infinite) tried before the semi-static one. One
/// function so that both filters share the determinant.
#[inline(always)]
fn orientation_filtered(a: Point3, b: Point3, c: Point3, d: Point3, bound: f64) -> Sign {
    let (bx, by, bz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    let (cx, cy, cz) = (c[0] - a[0], c[1] - a[1], c[2] - a[2]);
    let (dx, dy, dz) = (d[0] - a[0], d[1] - a[1], d[2] - a[2]);
    let det = bx * (cy * dz - cz * dy) - by * (cx * dz - cz * dx) + bz * (cx * dy - cy * dx);
    if det > bound {
        return Sign::Positive;
    }
    if det < -bound {
        return Sign::Negative;
    }
    // Semi-static filter: Shewchuk's stage-A bound (7 + 56u) u times the
    // permanent, with the permanent bounded by 6 mx my mz (the largest
    // absolute coordinate differences per axis). Input coordinates are
    // range-checked by the callers that need the filter to be sound
    // (no overflow or underflow); otherwise the exact path decides.
    let mx = bx.abs().max(cx.abs()).max(dx.abs());
    let my = by.abs().max(cy.abs()).max(dy.abs());
    let mz = bz.abs().max(cz.abs()).max(dz.abs());
    let eps = ORIENT_FILTER * (mx * my * mz);
    // Outside the range where the bound is sound (underflow, overflow,
    // NaN), or too close to call: exact.
    if !(eps > FILTER_MIN && eps < FILTER_MAX) {
        return orientation_exact(a, b, c, d);
    }
    if det > eps {
        Sign::Positive
    } else if det < -eps {
        Sign::Negative
    } else {
        orientation_exact(a, b, c, d)
    }
}

/// Error-bound constant of the [`orientation`] filter: 42u (u = 2^-53)
/// rounded up with a margin.
const ORIENT_FILTER: f64 = 1.0e-14;
/// Smallest error bound for which the filters are trusted: below it the
/// computation may have underflowed.
const FILTER_MIN: f64 = 1e-250;
/// Largest error bound for which the filters are trusted.
const FILTER_MAX: f64 = 1e250;
/// Error-bound constant of the [`insphere`] filter: 384u rounded up with
/// a margin.
const INSPHERE_FILTER: f64 = 9.0e-14;

/// The [`Sign`] of -1, 0 or +1.
fn sign_of(s: i8) -> Sign {
    match s {
        1 => Sign::Positive,
        -1 => Sign::Negative,
        _ => Sign::Zero,
    }
}

#[cold]
#[inline(never)]
fn orientation_exact(a: Point3, b: Point3, c: Point3, d: Point3) -> Sign {
    if let Some(ints) = to_ints(&[a, b, c, d]) {
        let dif = |p: [i64; 3]| p.map(i128::from);
        let [a, b, c, d] = ints.map(dif);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let w = [d[0] - a[0], d[1] - a[1], d[2] - a[2]];
        // With differences below 2^40 every term stays under 2^123.
        if u.iter().chain(&v).chain(&w).all(|x| x.abs() < 1 << 40) {
            let det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
                + u[2] * (v[0] * w[1] - v[1] * w[0]);
            return Sign::of(det as f64);
        }
        // Wider coordinates: 384-bit integers.
        let [a, b, c, d] = ints;
        return sign_of(super::wide::orientation_sign(a, b, c, d));
    }
    Sign::of(orient3d(a, b, c, d)).flip()
}

/// Splits a nonzero finite `x` into an odd integer mantissa `m >= 1` and an
/// exponent `e` with `|x| = m * 2^e`.
#[inline]
fn odd_mantissa(x: f64) -> (u64, i32) {
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    let (m, e) = if exp == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), exp - 1075)
    };
    let tz = m.trailing_zeros();
    (m >> tz, e + tz as i32)
}

/// The coordinates as integers in a common power-of-two unit (the finest
/// one among them), when they all fit in 62 bits: then coordinate
/// differences, and polynomials of small enough ones, are exact in `i128`.
/// This is the fast exact path for grids, lattices and other inputs with
/// few significant bits, which are exactly the degenerate ones.
fn to_ints<const N: usize>(pts: &[Point3; N]) -> Option<[[i64; 3]; N]> {
    let mut unit = i32::MAX;
    for p in pts {
        for &x in p {
            if x != 0.0 {
                if !x.is_finite() {
                    return None;
                }
                unit = unit.min(odd_mantissa(x).1);
            }
        }
    }
    let mut out = [[0i64; 3]; N];
    for (o, p) in out.iter_mut().zip(pts) {
        for (ok, &x) in o.iter_mut().zip(p) {
            if x == 0.0 {
                continue;
            }
            let (m, e) = odd_mantissa(x);
            let shift = e - unit;
            let bits = 64 - m.leading_zeros() as i32;
            if bits + shift > 62 {
                return None;
            }
            let v = (m << shift) as i64;
            *ok = if x < 0.0 { -v } else { v };
        }
    }
    Some(out)
}

/// Static filters: error bounds of [`orientation`] and [`insphere`] valid
/// for all points inside one bounding box, computed once, so that a test
/// costs just its determinant when the answer is clear (the common case).
/// Unclear cases fall back to the per-call (semi-static) filters, then to
/// exact arithmetic: the answers are always exact.
///
/// # Example
/// ```
/// use ballcover::geom::predicates::{orientation, Sign, StaticFilter};
/// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// let f = StaticFilter::new(&pts);
/// assert_eq!(f.orientation(pts[0], pts[1], pts[2], pts[3]), Sign::Positive);
/// assert_eq!(f.insphere(pts[0], pts[1], pts[2], pts[3], [1.0, 1.0, 1.0]), Sign::Zero);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct StaticFilter {
    orient: f64,
    insphere: f64,
}

impl StaticFilter {
    /// Filters for points inside the bounding box of `points` (only such
    /// points may be passed to the methods).
    pub fn new(points: &[Point3]) -> StaticFilter {
        let (lo, hi) = super::bounding_box(points);
        // Coordinate differences are at most the extents (rounded up by
        // at most one ulp, which the margins of the constants cover).
        let e: Vec<f64> = (0..3).map(|k| (hi[k] - lo[k]).max(0.0)).collect();
        let volume = e[0] * e[1] * e[2];
        let orient = ORIENT_FILTER * volume;
        let insphere = INSPHERE_FILTER * volume * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        let usable = |b: f64| {
            if b > FILTER_MIN && b < FILTER_MAX {
                b
            } else {
                f64::INFINITY
            }
        };
        StaticFilter {
            orient: usable(orient),
            insphere: usable(insphere),
        }
    }

    /// A filter that always defers to the per-call filters.
    pub fn disabled() -> StaticFilter {
        StaticFilter {
            orient: f64::INFINITY,
            insphere: f64::INFINITY,
        }
    }

    /// [`orientation`], exactly.
    #[inline(always)]
    pub fn orientation(&self, a: Point3, b: Point3, c: Point3, d: Point3) -> Sign {
        orientation_filtered(a, b, c, d, self.orient)
    }

    /// [`orientation`] of the tetrahedron `f` with its vertex `i` replaced
    /// by the point it is seen from, exactly. Translated to that point the
    /// replaced vertex is the origin, and the determinant is the one of the
    /// three other relative vectors, with the sign of the permutation.
    #[inline(always)]
    pub fn replaced(&self, f: &Facing, i: usize) -> Sign {
        let r = &f.r;
        // Cofactor expansion along the replaced vertex: +, -, +, -.
        let det = match i & 3 {
            0 => det3(r[1], r[2], r[3]),
            1 => -det3(r[0], r[2], r[3]),
            2 => det3(r[0], r[1], r[3]),
            _ => -det3(r[0], r[1], r[2]),
        };
        // The differences to `p` are single roundings of input coordinate
        // differences, as in [`orientation_filtered`]: the static bound
        // holds as is.
        if det > self.orient {
            return Sign::Positive;
        }
        if det < -self.orient {
            return Sign::Negative;
        }
        let mut q = f.q;
        q[i & 3] = f.p;
        orientation(q[0], q[1], q[2], q[3])
    }

    /// [`insphere`], exactly.
    #[inline(always)]
    pub fn insphere(&self, a: Point3, b: Point3, c: Point3, d: Point3, e: Point3) -> Sign {
        insphere_filtered(a, b, c, d, e, self.insphere)
    }
}

/// A value whose sign is exactly that of `det[b - a, c - a, d - a]` (six
/// times the signed volume of the tetrahedron), and whose magnitude is a
/// close approximation of it: nonzero exactly when the four points are not
/// coplanar. Used as the denominator of circumcentre formulas.
///
/// # Example
/// ```
/// use ballcover::geom::predicates::signed_volume6;
/// let v = signed_volume6([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
/// assert!((v - 1.0).abs() < 1e-15);
/// ```
#[inline]
pub fn signed_volume6(a: Point3, b: Point3, c: Point3, d: Point3) -> f64 {
    -orient3d(a, b, c, d)
}

/// A tetrahedron seen from a point `p`: its vertices relative to `p`,
/// computed once for the up to four tests of a walk step
/// ([`StaticFilter::replaced`]).
#[derive(Clone, Copy, Debug)]
pub struct Facing {
    q: [Point3; 4],
    r: [[f64; 3]; 4],
    p: Point3,
}

impl Facing {
    /// The tetrahedron `q` seen from `p`.
    #[inline(always)]
    pub fn new(q: [Point3; 4], p: Point3) -> Facing {
        let r = q.map(|x| [x[0] - p[0], x[1] - p[1], x[2] - p[2]]);
        Facing { q, r, p }
    }
}

impl Facing {
    /// How far beyond face `i` (the face opposite vertex `i`) the point
    /// seen from lies, roughly: the floating-point determinant of
    /// [`StaticFilter::replaced`] over the face's area, squared, with its
    /// sign. A heuristic for choosing among faces, never a decision.
    #[inline(always)]
    pub fn depth(&self, i: usize) -> f64 {
        let r = &self.r;
        let (det, [a, b, c]) = match i & 3 {
            0 => (det3(r[1], r[2], r[3]), [r[1], r[2], r[3]]),
            1 => (-det3(r[0], r[2], r[3]), [r[0], r[2], r[3]]),
            2 => (det3(r[0], r[1], r[3]), [r[0], r[1], r[3]]),
            _ => (-det3(r[0], r[1], r[2]), [r[0], r[1], r[2]]),
        };
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let area2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
        det * det.abs() / area2
    }
}

/// `det[x, y, z]` in plain floating point, as [`orientation_filtered`]
/// evaluates it (the same rounding, so the same error bounds).
#[inline(always)]
fn det3(x: [f64; 3], y: [f64; 3], z: [f64; 3]) -> f64 {
    x[0] * (y[1] * z[2] - y[2] * z[1]) - x[1] * (y[0] * z[2] - y[2] * z[0])
        + x[2] * (y[0] * z[1] - y[1] * z[0])
}

/// Exact side of `e` with respect to the sphere through `a, b, c, d`, which
/// must be positively oriented in the sense of [`orientation`]: `Positive`
/// when `e` is strictly inside, `Negative` strictly outside, `Zero` when
/// the five points are cospherical. When `a, b, c, d` are negatively
/// oriented the sign is reversed; when they are coplanar the result is
/// meaningless.
///
/// # Example
/// ```
/// use ballcover::geom::predicates::{insphere, Sign};
/// let (a, b, c, d) = ([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
/// assert_eq!(insphere(a, b, c, d, [0.2, 0.2, 0.2]), Sign::Positive);
/// assert_eq!(insphere(a, b, c, d, [1.0, 1.0, 1.0]), Sign::Zero);
/// assert_eq!(insphere(a, b, c, d, [2.0, 2.0, 2.0]), Sign::Negative);
/// ```
#[inline]
pub fn insphere(a: Point3, b: Point3, c: Point3, d: Point3, e: Point3) -> Sign {
    insphere_filtered(a, b, c, d, e, f64::INFINITY)
}

/// [`insphere`] with a first, static error bound `bound` (valid for the
/// caller's points, or infinite) tried before the semi-static one. One
/// function so that both filters share the determinant.
#[inline(always)]
fn insphere_filtered(a: Point3, b: Point3, c: Point3, d: Point3, e: Point3, bound: f64) -> Sign {
    // Shewchuk's stage-A determinant (relative to e).
    let (aex, aey, aez) = (a[0] - e[0], a[1] - e[1], a[2] - e[2]);
    let (bex, bey, bez) = (b[0] - e[0], b[1] - e[1], b[2] - e[2]);
    let (cex, cey, cez) = (c[0] - e[0], c[1] - e[1], c[2] - e[2]);
    let (dex, dey, dez) = (d[0] - e[0], d[1] - e[1], d[2] - e[2]);
    let ab = aex * bey - bex * aey;
    let bc = bex * cey - cex * bey;
    let cd = cex * dey - dex * cey;
    let da = dex * aey - aex * dey;
    let ac = aex * cey - cex * aey;
    let bd = bex * dey - dex * bey;
    let abc = aez * bc - bez * ac + cez * ab;
    let bcd = bez * cd - cez * bd + dez * bc;
    let cda = cez * da + dez * ac + aez * cd;
    let dab = dez * ab + aez * bd + bez * da;
    let alift = aex * aex + aey * aey + aez * aez;
    let blift = bex * bex + bey * bey + bez * bez;
    let clift = cex * cex + cey * cey + cez * cez;
    let dlift = dex * dex + dey * dey + dez * dez;
    let det = (dlift * abc - clift * dab) + (blift * cda - alift * bcd);
    // Shewchuk's sign is positive inside for his positive orientation,
    // which is our negative one.
    if det > bound {
        return Sign::Negative;
    }
    if det < -bound {
        return Sign::Positive;
    }
    // Semi-static error bound: (16 + 224u) u times the permanent, which
    // is at most 24 mx my mz (mx^2 + my^2 + mz^2).
    let mx = aex.abs().max(bex.abs()).max(cex.abs()).max(dex.abs());
    let my = aey.abs().max(bey.abs()).max(cey.abs()).max(dey.abs());
    let mz = aez.abs().max(bez.abs()).max(cez.abs()).max(dez.abs());
    let eps = INSPHERE_FILTER * (mx * my * mz) * (mx * mx + my * my + mz * mz);
    if !(eps > FILTER_MIN && eps < FILTER_MAX) {
        return insphere_exact(a, b, c, d, e);
    }
    if det > eps {
        Sign::Negative
    } else if det < -eps {
        Sign::Positive
    } else {
        insphere_exact(a, b, c, d, e)
    }
}

#[cold]
#[inline(never)]
fn insphere_exact(a: Point3, b: Point3, c: Point3, d: Point3, e: Point3) -> Sign {
    if let Some(ints) = to_ints(&[a, b, c, d, e]) {
        let [a, b, c, d, e] = ints;
        let rel = |p: [i64; 3]| {
            [
                i128::from(p[0]) - i128::from(e[0]),
                i128::from(p[1]) - i128::from(e[1]),
                i128::from(p[2]) - i128::from(e[2]),
            ]
        };
        let (a, b, c, d) = (rel(a), rel(b), rel(c), rel(d));
        // With differences below 2^22 every term below stays under 2^117.
        if [a, b, c, d].iter().flatten().all(|x| x.abs() < 1 << 22) {
            let ab = a[0] * b[1] - b[0] * a[1];
            let bc = b[0] * c[1] - c[0] * b[1];
            let cd = c[0] * d[1] - d[0] * c[1];
            let da = d[0] * a[1] - a[0] * d[1];
            let ac = a[0] * c[1] - c[0] * a[1];
            let bd = b[0] * d[1] - d[0] * b[1];
            let abc = a[2] * bc - b[2] * ac + c[2] * ab;
            let bcd = b[2] * cd - c[2] * bd + d[2] * bc;
            let cda = c[2] * da + d[2] * ac + a[2] * cd;
            let dab = d[2] * ab + a[2] * bd + b[2] * da;
            let lift = |p: [i128; 3]| p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
            let det = (lift(d) * abc - lift(c) * dab) + (lift(b) * cda - lift(a) * bcd);
            // Shewchuk's sign convention, as in the robust path below.
            return Sign::of(det as f64).flip();
        }
        // Wider coordinates: 384-bit integers.
        let [a, b, c, d, e] = ints;
        return sign_of(super::wide::insphere_sign(a, b, c, d, e)).flip();
    }
    robust_insphere(a, b, c, d, e)
}

/// [`insphere`]'s sign by Shewchuk's expansion arithmetic alone.
fn robust_insphere(a: Point3, b: Point3, c: Point3, d: Point3, e: Point3) -> Sign {
    Sign::of(robust::insphere(
        coord(a),
        coord(b),
        coord(c),
        coord(d),
        coord(e),
    ))
    .flip()
}

/// [`insphere`] made total by symbolic perturbation (Devillers and
/// Teillaud's scheme, as in CGAL's `Delaunay_triangulation_3`): point `k`
/// is lifted to `|p|^2 + eps^(N - rank)` where the rank orders points by
/// their index `ids` (larger index, larger perturbation). Never returns
/// `Zero` for distinct points; `Positive` means "inside". `a, b, c, d`
/// (`pts`) must be positively oriented; `ids` must be pairwise distinct.
///
/// # Example
/// ```
/// use ballcover::geom::predicates::{insphere_sos, Sign};
/// // Eight vertices of a cube are cospherical; the perturbation decides.
/// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// let s = insphere_sos(pts, [0, 1, 2, 3], [1.0, 1.0, 1.0], 4);
/// assert_ne!(s, Sign::Zero);
/// ```
pub fn insphere_sos(pts: [Point3; 4], ids: [u32; 4], e: Point3, eid: u32) -> Sign {
    let s = insphere(pts[0], pts[1], pts[2], pts[3], e);
    if s != Sign::Zero {
        return s;
    }
    insphere_sos_degenerate(pts, ids, e, eid)
}

/// The symbolic perturbation's answer for [`insphere_sos`] when
/// [`insphere`] is exactly zero (for callers that already know it).
#[cold]
#[inline(never)]
pub(crate) fn insphere_sos_degenerate(
    pts: [Point3; 4],
    ids: [u32; 4],
    e: Point3,
    eid: u32,
) -> Sign {
    // Sort the five points by perturbation order (index), then look at the
    // coefficients of the perturbation polynomial from the leading one:
    // each is an orientation with one point replaced by `e`.
    let mut order = [0usize, 1, 2, 3, 4];
    let key = |k: usize| if k == 4 { eid } else { ids[k] };
    order.sort_unstable_by_key(|&k| key(k));
    for &who in order[2..].iter().rev() {
        if who == 4 {
            return Sign::Negative;
        }
        let mut q = pts;
        q[who] = e;
        let o = orientation(q[0], q[1], q[2], q[3]);
        if o != Sign::Zero {
            return o;
        }
    }
    // Unreachable for distinct points with a non-degenerate tetrahedron.
    Sign::Negative
}

/// The coordinate axis to drop so that the projection of the triangle
/// `a, b, c` onto the other two axes is non-degenerate, or `None` when the
/// three points are collinear (exactly).
///
/// # Example
/// ```
/// use ballcover::geom::predicates::projection_axis;
/// // A triangle in a plane x = const: only dropping x keeps it a triangle.
/// let (a, b, c) = ([2.0, 0.0, 0.0], [2.0, 1.0, 0.0], [2.0, 0.0, 1.0]);
/// assert_eq!(projection_axis(a, b, c), Some(0));
/// assert_eq!(projection_axis(a, b, [2.0, 2.0, 0.0]), None);
/// ```
#[inline]
pub fn projection_axis(a: Point3, b: Point3, c: Point3) -> Option<usize> {
    (0..3).find(|&drop| orient2d_projected(a, b, c, drop) != 0.0)
}

/// Exact side of `e` with respect to the circle through `a, b, c`, for four
/// coplanar points with `a, b, c` not collinear: `Positive` strictly
/// inside, `Negative` strictly outside, `Zero` on the circle. The answer
/// does not depend on the order of `a, b, c`.
///
/// # Example
/// ```
/// use ballcover::geom::predicates::{incircle_coplanar, Sign};
/// let (a, b, c) = ([0.0, 0.0, 5.0], [2.0, 0.0, 5.0], [0.0, 2.0, 5.0]);
/// assert_eq!(incircle_coplanar(a, b, c, [0.5, 0.5, 5.0]), Sign::Positive);
/// assert_eq!(incircle_coplanar(a, b, c, [2.0, 2.0, 5.0]), Sign::Zero);
/// assert_eq!(incircle_coplanar(a, b, c, [3.0, 3.0, 5.0]), Sign::Negative);
/// ```
pub fn incircle_coplanar(a: Point3, b: Point3, c: Point3, e: Point3) -> Sign {
    let Some(axis) = projection_axis(a, b, c) else {
        return Sign::Zero;
    };
    // Any sphere through the circle meets the plane in that circle: lift
    // `a` off the plane along the dropped axis (exactly representable,
    // and exactly off the plane since the projection is non-degenerate).
    let mut q = a;
    let x = a[axis];
    q[axis] = x + if x.abs() < 1.0 { 1.0 } else { x.abs() };
    let o = orientation(a, b, c, q);
    insphere(a, b, c, q, e).times(o)
}

/// [`incircle_coplanar`] made total by the same symbolic perturbation as
/// [`insphere_sos`] restricted to the plane: never `Zero` for distinct
/// points; `Positive` means inside. `ids` are the indices of `a, b, c`
/// (pairwise distinct and distinct from `eid`).
///
/// # Example
/// ```
/// use ballcover::geom::predicates::{incircle_coplanar_sos, Sign};
/// let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
/// let s = incircle_coplanar_sos(tri, [0, 1, 2], [1.0, 1.0, 0.0], 3);
/// assert_ne!(s, Sign::Zero);
/// ```
pub fn incircle_coplanar_sos(tri: [Point3; 3], ids: [u32; 3], e: Point3, eid: u32) -> Sign {
    let s = incircle_coplanar(tri[0], tri[1], tri[2], e);
    if s != Sign::Zero {
        return s;
    }
    let Some(axis) = projection_axis(tri[0], tri[1], tri[2]) else {
        return Sign::Negative;
    };
    let o2 = |a: Point3, b: Point3, c: Point3| Sign::of(orient2d_projected(a, b, c, axis));
    let local = o2(tri[0], tri[1], tri[2]);
    let mut order = [0usize, 1, 2, 3];
    let key = |k: usize| if k == 3 { eid } else { ids[k] };
    order.sort_unstable_by_key(|&k| key(k));
    for &who in order[1..].iter().rev() {
        if who == 3 {
            return Sign::Negative;
        }
        let mut q = tri;
        q[who] = e;
        let o = o2(q[0], q[1], q[2]);
        if o != Sign::Zero {
            return o.times(local);
        }
    }
    Sign::Negative
}

/// True when `a` and `b` are the same point (exact comparison; `-0.0`
/// equals `0.0`).
///
/// # Example
/// ```
/// use ballcover::geom::predicates::same_point;
/// assert!(same_point([0.0, 1.0, 2.0], [-0.0, 1.0, 2.0]));
/// assert!(!same_point([0.0, 1.0, 2.0], [0.0, 1.0, 2.0 + 1e-15]));
/// ```
#[inline]
pub fn same_point(a: Point3, b: Point3) -> bool {
    a == b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collinear_detects_exact_degeneracy() {
        assert!(collinear([0.0; 3], [1.0, 1.0, 1.0], [3.0, 3.0, 3.0]));
        assert!(!collinear(
            [0.0; 3],
            [1.0, 1.0, 1.0],
            [3.0, 3.0, 3.0 + 1e-12]
        ));
        assert!(collinear([0.1, 0.2, 0.3], [0.1, 0.2, 0.3], [5.0, 1.0, 2.0]));
    }

    /// A small deterministic generator for the tests.
    fn rng(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Nudges `x` by `k` ulps.
    fn ulps(x: f64, k: i64) -> f64 {
        if x == 0.0 {
            return k as f64 * 1e-30;
        }
        f64::from_bits((x.to_bits() as i64 + k) as u64)
    }

    #[test]
    fn filtered_predicates_agree_with_exact_ones_near_degeneracy() {
        let mut st = 0x9e37_79b9_7f4a_7c15u64;
        for round in 0..20_000 {
            // Points nearly on a plane and nearly on a sphere, a few ulps off,
            // at various scales and offsets.
            let scale = [1e-20, 1e-3, 1.0, 1e3, 1e20][round % 5];
            let off = [0.0, 1.0, -1e5, 3e7][(round / 5) % 4] * scale;
            let mut p = [[0.0; 3]; 5];
            for q in &mut p {
                let (u, v) = (rng(&mut st) * 6.3, rng(&mut st) * 3.1);
                *q = [
                    off + scale * u.cos() * v.sin(),
                    off + scale * u.sin() * v.sin(),
                    off + scale * v.cos(),
                ];
            }
            // Make p[3] nearly coplanar with p[0..3].
            let t = rng(&mut st);
            let mut flat = [0.0; 3];
            for k in 0..3 {
                flat[k] = p[0][k] + t * (p[1][k] - p[0][k]) + (1.0 - t) * (p[2][k] - p[0][k]);
            }
            for k in 0..3 {
                let d = (rng(&mut st) * 7.0) as i64 - 3;
                flat[k] = ulps(flat[k], d);
                p[4][k] = ulps(p[4][k], (rng(&mut st) * 7.0) as i64 - 3);
            }
            let (a, b, c, d, e) = (p[0], p[1], p[2], p[3], p[4]);
            assert_eq!(orientation(a, b, c, flat), orientation_exact(a, b, c, flat));
            assert_eq!(orientation(a, b, c, d), orientation_exact(a, b, c, d));
            assert_eq!(insphere(a, b, c, d, e), insphere_exact(a, b, c, d, e));
            assert_eq!(insphere(a, b, c, flat, e), insphere_exact(a, b, c, flat, e));
        }
        // Exactly cospherical and coplanar integer points.
        let (a, b, c, d) = (
            [3.0, 0.0, 0.0],
            [0.0, 3.0, 0.0],
            [0.0, 0.0, 3.0],
            [-3.0, 0.0, 0.0],
        );
        assert_eq!(insphere(a, b, c, d, [1.0, 2.0, 2.0]), Sign::Zero);
        assert_eq!(
            insphere(a, b, c, d, [1.0, 2.0, 2.0 + 1e-15]).flip(),
            insphere(a, b, c, d, [1.0, 2.0, 2.0 - 1e-15])
        );
        assert_eq!(
            orientation(a, b, [1.5, 1.5, 0.0], [7.0, -4.0, 0.0]),
            Sign::Zero
        );
    }

    #[test]
    fn wide_integer_path_agrees_with_expansions() {
        // Coordinates with many significant bits in a common unit (beyond
        // the i128 paths), and exactly coplanar and cospherical sets built
        // from them.
        let mut st = 0x0bad_cafe_f00d_1234u64;
        let mut zeros = (0, 0);
        let mut wide_cases = 0;
        for round in 0..20_000 {
            // Integers of up to 47 bits in a power-of-two unit: too wide
            // for the i128 paths, narrow enough for the 384-bit one.
            let f32ish = |st: &mut u64| {
                let unit = [1.0, 1.0 / 1_073_741_824.0, 1.0 / 1024.0, 4096.0][round % 4];
                ((rng(st) - 0.5) * 140_737_488_355_328.0).floor() * unit
            };
            let mut p = [[0.0; 3]; 5];
            for q in &mut p {
                for x in q.iter_mut() {
                    *x = f32ish(&mut st);
                }
            }
            match round % 3 {
                // e on the plane z = a.z of a, b, c, d.
                1 => {
                    for k in 1..5 {
                        p[k][2] = p[0][2];
                    }
                }
                // Cospherical: the eight corners of a box are on a sphere.
                2 => {
                    let (lo, hi) = (p[0], p[1]);
                    let corner =
                        |m: usize| [0, 1, 2].map(|k| if m >> k & 1 == 1 { hi[k] } else { lo[k] });
                    p = [corner(0), corner(3), corner(5), corner(6), corner(7)];
                }
                _ => {}
            }
            let (a, b, c, d, e) = (p[0], p[1], p[2], p[3], p[4]);
            let o = orientation_exact(a, b, c, d);
            assert_eq!(o, Sign::of(orient3d(a, b, c, d)).flip(), "{p:?}");
            let robust_sign = robust_insphere(a, b, c, d, e);
            let i = insphere_exact(a, b, c, d, e);
            assert_eq!(i, robust_sign, "{p:?}");
            zeros.0 += usize::from(o == Sign::Zero);
            zeros.1 += usize::from(i == Sign::Zero);
            // Integers too wide for the i128 path: the 384-bit one decides.
            if let Some(q) = to_ints(&p) {
                let wide = q
                    .iter()
                    .flatten()
                    .zip(q[4].iter().cycle())
                    .any(|(x, y)| (i128::from(*x) - i128::from(*y)).abs() >= 1 << 40);
                wide_cases += usize::from(wide);
            }
        }
        // The degenerate cases and the wide path were exercised.
        assert!(zeros.0 > 1000 && zeros.1 > 1000, "{zeros:?}");
        assert!(wide_cases > 5000, "{wide_cases}");
    }

    #[test]
    fn integer_exact_path_agrees_with_expansions() {
        let mut st = 0x1234_5678_9abc_def1u64;
        for round in 0..20_000 {
            // Small integer (and dyadic) coordinates: many exact zeros.
            let unit = [1.0, 0.25, 1024.0, 1.0 / 65536.0][round % 4];
            let span = [3.0, 40.0, 3000.0][round % 3];
            let mut p = [[0.0; 3]; 5];
            for q in &mut p {
                for x in q.iter_mut() {
                    *x = ((rng(&mut st) * span).floor() - span / 2.0) * unit;
                }
            }
            let (a, b, c, d, e) = (p[0], p[1], p[2], p[3], p[4]);
            assert_eq!(
                orientation_exact(a, b, c, d),
                Sign::of(orient3d(a, b, c, d)).flip()
            );
            let robust_sign = robust_insphere(a, b, c, d, e);
            assert_eq!(insphere_exact(a, b, c, d, e), robust_sign);
        }
        assert_eq!(odd_mantissa(12.0), (3, 2));
        assert_eq!(odd_mantissa(-0.375), (3, -3));
        assert_eq!(to_ints(&[[0.5, -1.0, 0.0]]), Some([[1, -2, 0]]));
        assert_eq!(to_ints(&[[1e300, 1e-300, 0.0]]), None);
    }

    #[test]
    fn static_filter_agrees_with_exact_predicates() {
        let mut st = 0x0bad_cafe_u64;
        for scale in [1e-6, 1.0, 1e6] {
            let pts: Vec<Point3> = (0..64)
                .map(|i| {
                    let g = [(i % 4) as f64, ((i / 4) % 4) as f64, (i / 16) as f64];
                    // Half on a grid (degenerate), half random.
                    if i % 2 == 0 {
                        g.map(|x| x * scale)
                    } else {
                        g.map(|x| (x + rng(&mut st) * 0.5) * scale)
                    }
                })
                .collect();
            let f = StaticFilter::new(&pts);
            for _ in 0..20_000 {
                let mut pick = || pts[(rng(&mut st) * 64.0) as usize];
                let (a, b, c, d, e) = (pick(), pick(), pick(), pick(), pick());
                assert_eq!(f.orientation(a, b, c, d), orientation_exact(a, b, c, d));
                let seen = Facing::new([a, b, c, d], e);
                for (i, want) in [
                    orientation_exact(e, b, c, d),
                    orientation_exact(a, e, c, d),
                    orientation_exact(a, b, e, d),
                    orientation_exact(a, b, c, e),
                ]
                .into_iter()
                .enumerate()
                {
                    assert_eq!(f.replaced(&seen, i), want);
                }
                let o = orientation_exact(a, b, c, d);
                if o != Sign::Zero {
                    assert_eq!(f.insphere(a, b, c, d, e), insphere_exact(a, b, c, d, e));
                }
            }
        }
    }

    #[test]
    fn symbolic_perturbation_is_total_and_antisymmetric() {
        // The 8 corners of a cube are cospherical: every test is degenerate.
        let cube: Vec<Point3> = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, (i >> 2) as f64])
            .collect();
        for a in 0..8u32 {
            for b in 0..8u32 {
                for c in 0..8u32 {
                    for d in 0..8u32 {
                        let ids = [a, b, c, d];
                        let q = ids.map(|i| cube[i as usize]);
                        if orientation(q[0], q[1], q[2], q[3]) != Sign::Positive {
                            continue;
                        }
                        for e in (0..8u32).filter(|e| !ids.contains(e)) {
                            let s = insphere_sos(q, ids, cube[e as usize], e);
                            assert_ne!(s, Sign::Zero);
                            // An even permutation gives the same answer.
                            let ids2 = [b, c, a, d];
                            let q2 = ids2.map(|i| cube[i as usize]);
                            assert_eq!(s, insphere_sos(q2, ids2, cube[e as usize], e));
                        }
                    }
                }
            }
        }
        let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let s1 = incircle_coplanar_sos(tri, [0, 1, 2], [1.0, 1.0, 0.0], 3);
        let s2 = incircle_coplanar_sos([tri[1], tri[0], tri[2]], [1, 0, 2], [1.0, 1.0, 0.0], 3);
        assert_ne!(s1, Sign::Zero);
        assert_eq!(s1, s2);
    }

    #[test]
    fn orient3d_sign_is_exact_for_tiny_offsets() {
        let a = [0.0, 0.0, 0.0];
        let b = [1.0, 0.0, 0.0];
        let c = [0.0, 1.0, 0.0];
        assert_eq!(orient3d(a, b, c, [0.3, 0.3, 0.0]), 0.0);
        let up = orient3d(a, b, c, [0.3, 0.3, 1e-300]);
        let down = orient3d(a, b, c, [0.3, 0.3, -1e-300]);
        assert!(up != 0.0 && down != 0.0 && up.signum() != down.signum());
        assert!(
            orient3d(a, b, c, [0.0, 0.0, -1.0]) > 0.0,
            "below is positive"
        );
    }
}
