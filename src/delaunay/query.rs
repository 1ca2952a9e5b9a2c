//! Queries for the next stages: vertex stars (the Voronoi cell of a vertex
//! has the circumcentres of its incident finite tetrahedra as vertices) and
//! circumcentres.

use super::Delaunay;
use crate::geom::{cross, dot, norm, Point3};

/// Finite tetrahedra incident to each vertex, in compressed rows.
#[derive(Debug)]
pub(crate) struct Star {
    offsets: Vec<u32>,
    tets: Vec<u32>,
    /// Whether each vertex is on the convex hull (its Voronoi cell is
    /// unbounded).
    hull: Vec<bool>,
}

impl Star {
    fn build(dt: &Delaunay) -> Star {
        let n = dt.points.len();
        let mut offsets = vec![0u32; n + 1];
        for tet in &dt.tets[..dt.n_finite] {
            for &w in &tet.v {
                offsets[w as usize + 1] += 1;
            }
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill: Vec<u32> = offsets[..n].to_vec();
        let mut tets = vec![0u32; 4 * dt.n_finite];
        for (t, tet) in dt.tets[..dt.n_finite].iter().enumerate() {
            for &w in &tet.v {
                let f = &mut fill[w as usize];
                tets[*f as usize] = t as u32;
                *f += 1;
            }
        }
        let mut hull = vec![false; n];
        for tet in &dt.tets[dt.n_finite..] {
            for &w in &tet.v {
                if w != super::INFINITE {
                    hull[w as usize] = true;
                }
            }
        }
        Star {
            offsets,
            tets,
            hull,
        }
    }
}

/// The accuracy every circumcentre is delivered with, relative to its
/// circumradius: when the floating-point construction cannot be shown to
/// be this close (its a-priori error bound, see `Delaunay::circumsphere`),
/// the circumcentre is computed exactly and rounded once. Far below the
/// labeller's `critical_slack` (1e-6 by default), which is the margin that
/// Lemmas 1 and 2 and the free Voronoi edges leave for a constructed centre:
/// a fixed property of the construction, not a tolerance of the input.
pub const CIRCUMCENTER_ACCURACY: f64 = 1e-10;

/// A bound, in units of `f64::EPSILON`, on the round-off of each term of
/// the circumcentre formula relative to its magnitude (a handful of
/// products and sums each; twice that for room).
const CIRCUMCENTER_ROUNDINGS: f64 = 16.0;

impl Delaunay {
    /// The finite tetrahedra incident to vertex `v`, in increasing order:
    /// their circumcentres are the vertices of the Voronoi cell of `v`. The
    /// table for all vertices is built on the first call (about
    /// `16 * num_finite_tets() + 5 * num_vertices()` bytes), then shared.
    ///
    /// # Panics
    /// When `v >= num_vertices()`.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]];
    /// let dt = Delaunay::new(&pts).unwrap();
    /// for t in dt.incident_finite_tets(4) {
    ///     assert!(dt.tet_vertices(*t as usize).contains(&4));
    /// }
    /// assert_eq!(dt.incident_finite_tets(4).len(), 1);
    /// ```
    pub fn incident_finite_tets(&self, v: usize) -> &[u32] {
        let star = self.star.get_or_init(|| Star::build(self));
        &star.tets[star.offsets[v] as usize..star.offsets[v + 1] as usize]
    }

    /// Whether vertex `v` lies on the convex hull of the points (a vertex
    /// of an infinite tetrahedron): then its Voronoi cell is unbounded and
    /// [`Delaunay::incident_finite_tets`] lists only its finite vertices.
    /// Uses the table built on the first call of either method.
    ///
    /// # Panics
    /// When `v >= num_vertices()`.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let mut pts = vec![[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 4.0]];
    /// pts.push([0.5, 0.5, 0.5]);
    /// let dt = Delaunay::new(&pts).unwrap();
    /// assert!(dt.is_hull_vertex(0) && !dt.is_hull_vertex(4));
    /// ```
    pub fn is_hull_vertex(&self, v: usize) -> bool {
        self.star.get_or_init(|| Star::build(self)).hull[v]
    }

    /// The circumcentre of the finite tetrahedron `t` (a vertex of the
    /// Voronoi diagram), computed relative to its first vertex `a` as
    /// `a + (|u|^2 (v x w) + |v|^2 (w x u) + |w|^2 (u x v)) / (2 det[u, v, w])`
    /// with `u, v, w` its edge vectors from `a`. The determinant has an
    /// exactly correct sign and is never zero (tetrahedra are never flat),
    /// so the result is finite unless it overflows; for nearly flat
    /// tetrahedra it is far away (and less accurate, relative to its
    /// distance).
    ///
    /// # Panics
    /// When `t` is not a finite tetrahedron.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]];
    /// let dt = Delaunay::new(&pts).unwrap();
    /// let c = dt.circumcenter(0);
    /// assert!(c.iter().all(|x| (x - 1.0).abs() < 1e-15));
    /// ```
    pub fn circumcenter(&self, t: usize) -> Point3 {
        let (a, off) = self.circum_offset(t);
        [a[0] + off[0], a[1] + off[1], a[2] + off[2]]
    }

    /// The circumradius of the finite tetrahedron `t`: the length of the
    /// offset from its first vertex computed in [`Delaunay::circumcenter`].
    ///
    /// # Panics
    /// When `t` is not a finite tetrahedron.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]];
    /// let dt = Delaunay::new(&pts).unwrap();
    /// assert!((dt.circumradius(0) - 3f64.sqrt()).abs() < 1e-15);
    /// ```
    pub fn circumradius(&self, t: usize) -> f64 {
        norm(self.circum_offset(t).1)
    }

    /// [`circumcenter`](Self::circumcenter) and the square of
    /// [`circumradius`](Self::circumradius) of the finite tetrahedron `t`,
    /// from one construction.
    ///
    /// # Panics
    /// When `t` is not a finite tetrahedron.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]];
    /// let dt = Delaunay::new(&pts).unwrap();
    /// let (c, r2) = dt.circumsphere(0);
    /// assert_eq!(c, dt.circumcenter(0));
    /// assert!((r2 - 3.0).abs() < 1e-14);
    /// ```
    pub fn circumsphere(&self, t: usize) -> (Point3, f64) {
        let (a, off) = self.circum_offset(t);
        ([a[0] + off[0], a[1] + off[1], a[2] + off[2]], dot(off, off))
    }

    /// [`circumsphere`](Self::circumsphere), unless the circumcentre lies
    /// certainly outside the points' bounding box, as far as the
    /// floating-point construction's error bound can tell: then `Err` with
    /// that estimate, which may be far from the true centre. Such a centre
    /// is never computed exactly, so a caller that only needs to know it is
    /// outside (a Voronoi vertex outside the bounding box of the sample
    /// points is outside the object) is spared the exact construction that
    /// nearly flat tetrahedra, with centres far beyond the points, would
    /// otherwise need.
    ///
    /// # Panics
    /// When `t` is not a finite tetrahedron.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// // A nearly flat tetrahedron on top of a regular one: its
    /// // circumcentre lies far below the points.
    /// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.5, 0.5, 1e-9]];
    /// let dt = Delaunay::new(&pts).unwrap();
    /// assert!(dt.circumsphere_near(0).is_err());
    /// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// let dt = Delaunay::new(&pts).unwrap();
    /// assert_eq!(dt.circumsphere_near(0), Ok(dt.circumsphere(0)));
    /// ```
    pub fn circumsphere_near(&self, t: usize) -> Result<(Point3, f64), Point3> {
        let (a, off, (num_error, den_error, den)) = self.circum_estimate(t);
        let c = [a[0] + off[0], a[1] + off[1], a[2] + off[2]];
        let r = dot(off, off).sqrt();
        let (lo, hi) = self.bbox;
        // A ball centred in the box whose radius exceeds the box diagonal
        // holds every point inside: an empty circumsphere that large is
        // centred outside the box. The radius is |num| / |den|, bounded
        // below by the error bounds of both (the denominator's dominates
        // for nearly flat tetrahedra, where the centre itself is unknown).
        let r_low = (r * den.abs() - num_error) / (den.abs() + den_error);
        if r_low > crate::geom::dist2(lo, hi).sqrt() {
            return Err(c);
        }
        // Otherwise: outside the box even by the centre's error bound (and
        // the rounding of a + off).
        let error = (num_error + r * den_error) / den.abs();
        let slop = |k: usize| error + f64::EPSILON * c[k].abs();
        if (0..3).any(|k| c[k] + slop(k) < lo[k] || c[k] - slop(k) > hi[k]) {
            return Err(c);
        }
        Ok(self.circumsphere(t))
    }

    fn circum_offset(&self, t: usize) -> (Point3, Point3) {
        let (a, off, (num_error, den_error, den)) = self.circum_estimate(t);
        let r = dot(off, off).sqrt();
        let error = (num_error + r * den_error) / den.abs();
        if !(r.is_finite() && error <= CIRCUMCENTER_ACCURACY * r) {
            let v = self.tets[t].v.map(|k| self.points[k as usize]);
            if let Some(exact) =
                crate::geom::exact_circumcenter::circumcenter_offset_exact(v[0], v[1], v[2], v[3])
            {
                return (a, exact);
            }
        }
        (a, off)
    }

    /// The floating-point circumcentre of `t` as an offset `num / den` from
    /// its first vertex `a`, with a priori bounds on the round-off of the
    /// numerator's length and of the denominator: `(a, offset, (num_error,
    /// den_error, den))`.
    fn circum_estimate(&self, t: usize) -> (Point3, Point3, (f64, f64, f64)) {
        assert!(
            self.is_finite(t),
            "circumcenter of tetrahedron {t}, which is not finite"
        );
        let v = self.tets[t].v;
        let p = |k: usize| self.points[v[k] as usize];
        let (a, b, c, d) = (p(0), p(1), p(2), p(3));
        let u = crate::geom::sub(b, a);
        let w1 = crate::geom::sub(c, a);
        let w2 = crate::geom::sub(d, a);
        let (lu, l1, l2) = (dot(u, u), dot(w1, w1), dot(w2, w2));
        let c12 = cross(w1, w2);
        // The volume from the same differences as the numerator, so that
        // its round-off is bounded by theirs (an adaptive orientation
        // returns a value accurate in sign only).
        let den = 2.0 * dot(u, c12);
        let c2u = cross(w2, u);
        let cu1 = cross(u, w1);
        let off = [
            (lu * c12[0] + l1 * c2u[0] + l2 * cu1[0]) / den,
            (lu * c12[1] + l1 * c2u[1] + l2 * cu1[1]) / den,
            (lu * c12[2] + l1 * c2u[2] + l2 * cu1[2]) / den,
        ];
        // A nearly flat tetrahedron's floating-point circumcentre can be
        // wrong in every digit, and then no residual shows it (moving the
        // centre along the normal of a flat tetrahedron changes its four
        // distances alike). So bound the error a priori: the numerator is
        // off by at most a few roundings of its terms' magnitudes, the
        // denominator by a few of the volume's (the offset's error is then
        // at most `(num_error + |offset| den_error) / |den|`; infinite or
        // NaN for a zero computed volume).
        let (nu, n1, n2) = (lu.sqrt(), l1.sqrt(), l2.sqrt());
        let terms = lu * n1 * n2 + l1 * n2 * nu + l2 * nu * n1;
        let rounding = CIRCUMCENTER_ROUNDINGS * f64::EPSILON;
        (
            a,
            off,
            (rounding * terms, rounding * 2.0 * nu * n1 * n2, den),
        )
    }
}
