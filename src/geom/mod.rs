//! Geometric primitives shared by every stage: points, balls, and (in
//! [`predicates`]) the exact predicates that are the only place where
//! coordinates turn into decisions.

pub mod enclose;
pub mod exact_circumcenter;
pub(crate) mod hilbert;
pub mod kdtree;
pub mod predicates;
mod wide;

/// A point or vector in 3D, as `[x, y, z]`. Coordinates are always `f64`.
pub type Point3 = [f64; 3];

/// A closed ball: every point `q` with `|q - center| <= radius`.
///
/// Contains, in the one sense every stage and check uses: `dist2(q,
/// center) <= radius * radius`, evaluated in `f64` ([`Ball::contains`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ball {
    /// Centre of the ball.
    pub center: Point3,
    /// Radius of the ball, in mesh units (never negative).
    pub radius: f64,
}

impl Ball {
    /// Does the ball contain `q` (`dist2(q, center) <= radius^2` in f64)?
    ///
    /// ```
    /// let b = ballcover::geom::Ball { center: [0.0; 3], radius: 1.0 };
    /// assert!(b.contains([1.0, 0.0, 0.0]) && !b.contains([1.0, 1e-7, 0.0]));
    /// ```
    #[inline]
    pub fn contains(&self, q: Point3) -> bool {
        dist2(q, self.center) <= self.radius * self.radius
    }

    /// The bounding box of the balls `(lower, upper)`; `([inf; 3], [-inf;
    /// 3])` for none.
    ///
    /// ```
    /// use ballcover::geom::Ball;
    /// let b = [Ball { center: [0.0; 3], radius: 1.0 }, Ball { center: [3.0, 0.0, 0.0], radius: 0.5 }];
    /// assert_eq!(Ball::bounding_box(&b), ([-1.0, -1.0, -1.0], [3.5, 1.0, 1.0]));
    /// ```
    pub fn bounding_box(balls: &[Ball]) -> (Point3, Point3) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for b in balls {
            for k in 0..3 {
                lo[k] = lo[k].min(b.center[k] - b.radius);
                hi[k] = hi[k].max(b.center[k] + b.radius);
            }
        }
        (lo, hi)
    }

    /// The smallest ball around `center` that [`contains`](Self::contains)
    /// every point of `points`: the largest distance, raised by an ulp or
    /// two where its square rounds below the squared distance. Rounding is
    /// monotone, so the ball grown by any offset still contains them.
    ///
    /// ```
    /// use ballcover::geom::Ball;
    /// let pts = [[0.1, 0.2, 0.3], [-0.7, 0.11, 0.05]];
    /// let b = Ball::around([0.013, -0.02, 0.4], pts.iter().copied());
    /// assert!(pts.iter().all(|&p| b.contains(p)));
    /// let grown = Ball { radius: b.radius + 1e-20, ..b };
    /// assert!(pts.iter().all(|&p| grown.contains(p)));
    /// ```
    pub fn around(center: Point3, points: impl Iterator<Item = Point3>) -> Ball {
        let d2 = points.map(|p| dist2(p, center)).fold(0.0, f64::max);
        let mut radius = d2.sqrt();
        while radius * radius < d2 {
            radius = f64::from_bits(radius.to_bits() + 1);
        }
        Ball { center, radius }
    }
}

/// An integer with the order of `f64::total_cmp` on `x` (cheap integer
/// keys for sorting and selecting by a coordinate).
#[inline]
pub(crate) fn ordered_bits(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | (1 << 63)
    }
}

/// An axis-aligned box (closed); `EMPTY` is the identity of `grow`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Aabb {
    pub(crate) lo: Point3,
    pub(crate) hi: Point3,
}

impl Aabb {
    pub(crate) const EMPTY: Aabb = Aabb {
        lo: [f64::INFINITY; 3],
        hi: [f64::NEG_INFINITY; 3],
    };

    /// Grows `self` to contain `o`.
    #[inline]
    pub(crate) fn grow(&mut self, o: &Aabb) {
        for k in 0..3 {
            self.lo[k] = self.lo[k].min(o.lo[k]);
            self.hi[k] = self.hi[k].max(o.hi[k]);
        }
    }

    /// Do the closed boxes meet?
    #[inline]
    pub(crate) fn overlaps(&self, other: &Aabb) -> bool {
        (0..3).all(|k| self.lo[k] <= other.hi[k] && other.lo[k] <= self.hi[k])
    }
}

/// A tiny deterministic generator for the unit tests (no dev-dependency
/// needed): `unit()` is uniform enough in `[0, 1)`.
#[cfg(test)]
pub(crate) struct TestRng(pub(crate) u64);

#[cfg(test)]
impl TestRng {
    pub(crate) fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `a - b`.
#[inline]
pub fn sub(a: Point3, b: Point3) -> Point3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Dot product.
#[inline]
pub fn dot(a: Point3, b: Point3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product `a x b`.
#[inline]
pub fn cross(a: Point3, b: Point3) -> Point3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Squared Euclidean distance.
#[inline]
pub fn dist2(a: Point3, b: Point3) -> f64 {
    let d = sub(a, b);
    dot(d, d)
}

/// Euclidean length of a vector.
#[inline]
pub fn norm(a: Point3) -> f64 {
    dot(a, a).sqrt()
}

/// The axis-aligned bounding box of `points` as `(lower, upper)` corners;
/// `([inf; 3], [-inf; 3])` for no points.
///
/// ```
/// let (lo, hi) = ballcover::geom::bounding_box(&[[0.0, 2.0, 1.0], [1.0, -1.0, 3.0]]);
/// assert_eq!((lo, hi), ([0.0, -1.0, 1.0], [1.0, 2.0, 3.0]));
/// ```
pub fn bounding_box(points: &[Point3]) -> (Point3, Point3) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}
