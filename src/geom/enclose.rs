//! The smallest ball that holds a set of balls (VAMP's coarse level of a
//! robot: one ball per link that holds all of its balls).
//!
//! The radius `f(c) = max_i |c - c_i| + r_i` of the ball centred at `c`
//! that holds them all is a convex function of `c`; its minimum is the
//! smallest enclosing ball. [`enclosing_ball`] minimises it by the
//! Bădoiu–Clarkson iteration for balls (step towards the farthest point of
//! the farthest ball, by `1/(k+1)`), which approaches the optimum within a
//! factor `1 + O(1/sqrt(k))`, and keeps the best centre seen; the radius
//! is then computed at that centre, with a margin for its f64 rounding, so
//! containment is certain whatever the convergence. [`EnclosingBall`]
//! reports a proven lower bound on the optimal radius beside it (half the
//! largest "diameter" `|c_i - c_j| + r_i + r_j` of a pair), so the excess
//! over the optimum is bounded, not guessed.

use super::{dist2, Ball, Point3};

/// Iterations of the Bădoiu–Clarkson step. Fixed: the count only changes
/// how close to the smallest radius the ball comes, never whether it holds
/// every ball (the radius is measured at the end).
pub const ENCLOSE_ITERATIONS: usize = 20_000;

/// The enclosing ball and how far from the smallest it can be.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnclosingBall {
    /// A ball holding every input ball.
    pub ball: Ball,
    /// A proven lower bound on the smallest enclosing radius.
    pub lower_bound: f64,
}

/// The radius of the ball centred at `c` that holds every ball, as
/// computed in f64 (no margin).
fn reach(c: Point3, balls: &[Ball]) -> (f64, usize) {
    let mut best = (f64::NEG_INFINITY, 0);
    for (i, b) in balls.iter().enumerate() {
        let r = dist2(c, b.center).sqrt() + b.radius;
        if r > best.0 {
            best = (r, i);
        }
    }
    best
}

/// A near-smallest ball holding every ball of `balls` (module docs); `None`
/// for no balls or a non-finite one. Holding is certain: for every input
/// ball, `|c - c_i| + r_i <= R` holds exactly for the real numbers, not only
/// as computed (the radius carries a margin of a few units in the last
/// place of the magnitudes involved).
///
/// ```
/// use ballcover::geom::{enclose::enclosing_ball, Ball};
/// let balls = [
///     Ball { center: [0.0, 0.0, 0.0], radius: 1.0 },
///     Ball { center: [4.0, 0.0, 0.0], radius: 1.0 },
/// ];
/// let e = enclosing_ball(&balls).unwrap();
/// assert!((e.ball.radius - 3.0).abs() < 1e-3 && (e.ball.center[0] - 2.0).abs() < 1e-3);
/// assert!(e.lower_bound <= e.ball.radius && (e.lower_bound - 3.0).abs() < 1e-12);
/// ```
pub fn enclosing_ball(balls: &[Ball]) -> Option<EnclosingBall> {
    if balls.is_empty()
        || balls
            .iter()
            .any(|b| !(b.center.iter().all(|x| x.is_finite()) && b.radius.is_finite()))
    {
        return None;
    }
    // Start at the middle of the balls' box.
    let (lo, hi) = Ball::bounding_box(balls);
    let mut c: Point3 = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
    let (mut best_r, _) = reach(c, balls);
    let mut best_c = c;
    for k in 1..=ENCLOSE_ITERATIONS {
        let (r, i) = reach(c, balls);
        if r < best_r {
            best_r = r;
            best_c = c;
        }
        let b = balls[i];
        let d = super::sub(b.center, c);
        let len = super::norm(d);
        // The farthest point of the farthest ball from c.
        let far: Point3 = if len > 0.0 {
            std::array::from_fn(|j| b.center[j] + b.radius * d[j] / len)
        } else {
            [b.center[0] + b.radius, b.center[1], b.center[2]]
        };
        let step = 1.0 / (k as f64 + 1.0);
        c = std::array::from_fn(|j| c[j] + step * (far[j] - c[j]));
    }
    let (r, _) = reach(c, balls);
    if r < best_r {
        best_c = c;
    }
    let (r, _) = reach(best_c, balls);
    // Each `|c - c_i| + r_i` is computed with a relative error of a few
    // units in the last place of the coordinates' and radii's magnitudes.
    let scale = balls
        .iter()
        .map(|b| b.center.iter().fold(b.radius, |m, x| m.max(x.abs())))
        .fold(best_c.iter().fold(r, |m, x| m.max(x.abs())), f64::max);
    let radius = r + 16.0 * f64::EPSILON * scale;
    // Any enclosing ball holds the two balls of a pair, so its diameter is
    // at least `|c_i - c_j| + r_i + r_j`.
    let mut lower = balls.iter().map(|b| b.radius).fold(0.0, f64::max);
    for (i, a) in balls.iter().enumerate() {
        for b in &balls[i + 1..] {
            lower = lower.max(0.5 * (dist2(a.center, b.center).sqrt() + a.radius + b.radius));
        }
    }
    Some(EnclosingBall {
        ball: Ball {
            center: best_c,
            radius,
        },
        lower_bound: lower.min(radius),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn holds(e: &Ball, b: &Ball) -> bool {
        dist2(e.center, b.center).sqrt() + b.radius <= e.radius
    }

    /// Cases with a known smallest ball: two balls, a ball inside another,
    /// balls at the vertices of an octahedron, one ball.
    #[test]
    fn known_optima() {
        let b = |c: Point3, r: f64| Ball {
            center: c,
            radius: r,
        };
        let cases: Vec<(Vec<Ball>, Point3, f64)> = vec![
            (vec![b([1.0, 2.0, 3.0], 0.5)], [1.0, 2.0, 3.0], 0.5),
            (
                vec![b([0.0; 3], 1.0), b([0.0, 6.0, 0.0], 2.0)],
                [0.0, 3.5, 0.0],
                4.5,
            ),
            (
                vec![b([0.0; 3], 3.0), b([1.0, 0.0, 0.0], 1.0)],
                [0.0; 3],
                3.0,
            ),
            (
                [
                    [1.0, 0.0, 0.0],
                    [-1.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0],
                    [0.0, -1.0, 0.0],
                    [0.0, 0.0, 1.0],
                    [0.0, 0.0, -1.0],
                ]
                .into_iter()
                .map(|c| b(c, 0.25))
                .collect(),
                [0.0; 3],
                1.25,
            ),
        ];
        for (balls, centre, radius) in cases {
            let e = enclosing_ball(&balls).unwrap();
            assert!(balls.iter().all(|x| holds(&e.ball, x)));
            assert!(
                (e.ball.radius - radius).abs() <= 2e-3 * radius,
                "{} for {radius}",
                e.ball.radius
            );
            assert!(
                dist2(e.ball.center, centre).sqrt() <= 0.05 * radius,
                "{:?} {} for {centre:?} {radius}",
                e.ball.center,
                e.ball.radius
            );
            assert!(e.lower_bound <= radius * (1.0 + 1e-12));
        }
    }

    /// Random balls: every one held, the radius at most that of the box
    /// centre's ball, and above the lower bound by at most Jung's factor.
    #[test]
    fn random_balls_are_held() {
        let mut state = 11u64;
        let mut rng = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in [2usize, 3, 7, 40, 300] {
            let balls: Vec<Ball> = (0..n)
                .map(|_| Ball {
                    center: std::array::from_fn(|_| rng() * 0.3 - 0.1),
                    radius: rng() * 0.02,
                })
                .collect();
            let e = enclosing_ball(&balls).unwrap();
            assert!(balls.iter().all(|x| holds(&e.ball, x)), "{n} balls");
            let (lo, hi) = Ball::bounding_box(&balls);
            let mid: Point3 = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
            assert!(e.ball.radius <= reach(mid, &balls).0 * (1.0 + 1e-9));
            assert!(e.ball.radius <= e.lower_bound * 1.2248 * (1.0 + 2e-3));
        }
    }

    #[test]
    fn none_for_nothing_or_non_finite() {
        assert!(enclosing_ball(&[]).is_none());
        let nan = Ball {
            center: [f64::NAN, 0.0, 0.0],
            radius: 1.0,
        };
        assert!(enclosing_ball(&[nan]).is_none());
    }
}
