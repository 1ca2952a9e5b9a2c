//! Orientation signs with a symbolically perturbed query point.
//!
//! The labelling shoots segments from a Voronoi vertex `u` (a constructed
//! point) to a sample point. Exact predicates can still return 0 when `u`
//! lies exactly on the plane of three sample points; instead of an epsilon,
//! `u` is moved by the infinitesimal `eps * (1, eps, eps^2)` (Simulation of
//! Simplicity). `orient3d(a, b, c, u) = (a - u) . n` with
//! `n = (b - a) x (c - a)`, so at `u + eps e` the sign is that of
//! `-n.x`, then `-n.y`, then `-n.z`; each component of `n` is an exact 2D
//! orientation. The result is 0 only when `a, b, c` are collinear, for
//! which no perturbation of `u` can help.

use crate::geom::predicates::{orient2d_projected, orient3d};
use crate::geom::Point3;

/// Sign (-1, 0, +1) of an f64.
#[inline]
pub(crate) fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// Sign of `orient3d(a, b, c, u)` with `u` perturbed: never 0 unless `a, b,
/// c` are collinear.
#[inline]
pub(crate) fn orient_u(a: Point3, b: Point3, c: Point3, u: Point3) -> i8 {
    let s = sign(orient3d(a, b, c, u));
    if s != 0 {
        return s;
    }
    // n.x, n.y, n.z are the 2D orientations in the planes dropping x, y, z.
    for drop in 0..3 {
        let n = sign(orient2d_projected(a, b, c, drop));
        if n != 0 {
            return -n;
        }
    }
    0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perturbation_matches_a_tiny_real_displacement() {
        // u on the plane z = 0 of a, b, c: the perturbation moves it along
        // +x first, so the sign is that of a real small step along +x when
        // the plane is not parallel to x.
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 1.0, 0.0]);
        let u = [1.0, 1.0, 1.0]; // on the plane x - z = 0? no: check
        let on_plane = [0.5, 0.25, 0.5];
        assert_eq!(orient3d(a, b, c, on_plane), 0.0);
        let moved = [0.5 + 1e-6, 0.25, 0.5];
        assert_eq!(orient_u(a, b, c, on_plane), sign(orient3d(a, b, c, moved)));
        assert_ne!(orient_u(a, b, c, u), 0);
        // A plane parallel to x: the next direction, y, decides.
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 1.0]);
        let q = [3.0, 2.0, 2.0];
        assert_eq!(orient3d(a, b, c, q), 0.0);
        let moved = [3.0, 2.0 + 1e-6, 2.0];
        assert_eq!(orient_u(a, b, c, q), sign(orient3d(a, b, c, moved)));
    }

    #[test]
    fn collinear_triples_stay_degenerate() {
        let (a, b, c) = ([0.0; 3], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]);
        assert_eq!(orient_u(a, b, c, [5.0, -1.0, 0.3]), 0);
    }
}
