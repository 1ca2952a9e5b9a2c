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
