//! Brute-force coverage: every sample point against every ball, with no
//! index structure, so that nothing the pipeline built is trusted.

use crate::geom::{self, Ball, Point3};
use rayon::prelude::*;

/// How well a set of balls covers a set of points.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Coverage {
    /// Points checked.
    pub points: usize,
    /// Points inside no ball.
    pub uncovered: usize,
    /// The first uncovered point, if any.
    pub first_uncovered: Option<usize>,
    /// Over all points, the largest `min over balls of (|p - c| - r)`:
    /// negative when every point is strictly inside some ball, positive by
    /// how far the worst point is from being covered.
    pub worst_margin: f64,
    /// The point with the worst margin.
    pub worst_point: Option<usize>,
}

/// Checks every point against every ball (`O(points * balls)`, parallel).
///
/// ```
/// use ballcover::certify::coverage::coverage;
/// use ballcover::geom::Ball;
/// let balls = [Ball { center: [0.0; 3], radius: 1.0 }];
/// let c = coverage(&[[0.5, 0.0, 0.0], [0.0, 2.0, 0.0]], &balls);
/// assert_eq!((c.uncovered, c.first_uncovered), (1, Some(1)));
/// assert_eq!(c.worst_margin, 1.0);
/// ```
pub fn coverage(points: &[Point3], balls: &[Ball]) -> Coverage {
    // Covered in the one sense every check uses (`Ball::contains`); the
    // margin is reported beside it, and never says covered alone (a square
    // root can round a point just outside onto the sphere).
    let (margins, covered): (Vec<f64>, Vec<bool>) = points
        .par_iter()
        .map(|&p| {
            let margin = balls
                .iter()
                .map(|b| geom::dist2(p, b.center).sqrt() - b.radius)
                .fold(f64::INFINITY, f64::min);
            (margin, balls.iter().any(|b| b.contains(p)))
        })
        .unzip();
    let uncovered: Vec<usize> = (0..points.len()).filter(|&i| !covered[i]).collect();
    let worst =
        (0..points.len()).max_by(|&a, &b| margins[a].total_cmp(&margins[b]).then(b.cmp(&a)));
    Coverage {
        points: points.len(),
        uncovered: uncovered.len(),
        first_uncovered: uncovered.first().copied(),
        worst_margin: worst.map_or(f64::NEG_INFINITY, |w| margins[w]),
        worst_point: worst,
    }
}

/// Triangles of a mesh that no single ball contains whole (all three
/// corners in one ball, which contains the triangle by convexity). Brute
/// force, parallel. Returns the uncovered triangles, sorted.
///
/// ```
/// use ballcover::certify::coverage::triangles_not_in_one_ball;
/// use ballcover::geom::Ball;
/// let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
/// let all = [Ball { center: [0.5; 3], radius: 0.9 }];
/// assert!(triangles_not_in_one_ball(&cube.positions, &cube.triangles, &all).is_empty());
/// let small = [Ball { center: [0.0; 3], radius: 1.0 }];
/// assert_eq!(triangles_not_in_one_ball(&cube.positions, &cube.triangles, &small).len(), 12);
/// ```
pub fn triangles_not_in_one_ball(
    positions: &[Point3],
    triangles: &[[u32; 3]],
    balls: &[Ball],
) -> Vec<u32> {
    (0..triangles.len() as u32)
        .into_par_iter()
        .filter(|&t| {
            let corners = triangles[t as usize].map(|i| positions[i as usize]);
            !balls.iter().any(|b| corners.iter().all(|&c| b.contains(c)))
        })
        .collect()
}
