//! Independent checks of a cover.

use crate::geom::{dist2, Ball, Point3};

use super::instance::Instance;

/// Why a choice of balls is not a cover.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error, serde::Serialize)]
pub enum VerifyError {
    /// A chosen index is not a ball of the instance.
    #[error("chosen ball {ball} does not exist ({num_balls} balls)")]
    NoSuchBall {
        /// The index.
        ball: u32,
        /// Number of balls.
        num_balls: usize,
    },
    /// Some points are covered by no chosen ball.
    #[error("{count} points uncovered, the first is {first}")]
    Uncovered {
        /// The lowest uncovered point.
        first: usize,
        /// How many are uncovered.
        count: usize,
    },
}

/// Checks on the incidence matrix that `chosen` covers every point.
///
/// # Example
/// ```
/// use ballcover::cover::{verify, Instance, VerifyError};
/// let inst = Instance::from_ball_lists(3, &[vec![0, 1], vec![2]]).unwrap();
/// assert!(verify(&inst, &[0, 1]).is_ok());
/// assert_eq!(verify(&inst, &[0]), Err(VerifyError::Uncovered { first: 2, count: 1 }));
/// ```
pub fn verify(inst: &Instance, chosen: &[u32]) -> Result<(), VerifyError> {
    let mut covered = vec![false; inst.num_points()];
    for &b in chosen {
        if b as usize >= inst.num_balls() {
            return Err(VerifyError::NoSuchBall {
                ball: b,
                num_balls: inst.num_balls(),
            });
        }
        for &p in inst.ball_points(b as usize) {
            covered[p as usize] = true;
        }
    }
    uncovered(&covered)
}

fn uncovered(covered: &[bool]) -> Result<(), VerifyError> {
    let count = covered.iter().filter(|&&c| !c).count();
    match covered.iter().position(|&c| !c) {
        Some(first) => Err(VerifyError::Uncovered { first, count }),
        None => Ok(()),
    }
}

/// Result of [`verify_geometric`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GeometricCheck {
    /// `Ok` when every point is covered.
    pub result: Result<(), VerifyError>,
    /// The worst margin over points: `min over covered-by balls of
    /// |c - p| - (r + eps)`, maximised over points (`<= 0` when all are
    /// covered). `-inf` with no points.
    pub worst_margin: f64,
}

/// Brute force, independent of the kd-tree and the incidence matrix: each
/// point is covered if some chosen ball has `dist2(c, p) <= (r + eps)^2`,
/// or if the point is one of that ball's `generators` (empty slice: none).
///
/// # Example
/// ```
/// use ballcover::cover::verify_geometric;
/// use ballcover::geom::Ball;
/// let pts = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
/// let balls = [Ball { center: [0.0, 0.0, 0.0], radius: 1.0 }];
/// let chk = verify_geometric(&pts, &balls, 0.0, &[], &[0]);
/// assert!(chk.result.is_err());
/// assert_eq!(chk.worst_margin, 1.0);
/// ```
pub fn verify_geometric(
    points: &[Point3],
    balls: &[Ball],
    eps: f64,
    generators: &[Vec<u32>],
    chosen: &[u32],
) -> GeometricCheck {
    for &b in chosen {
        if b as usize >= balls.len() {
            return GeometricCheck {
                result: Err(VerifyError::NoSuchBall {
                    ball: b,
                    num_balls: balls.len(),
                }),
                worst_margin: f64::NAN,
            };
        }
    }
    let mut covered = vec![false; points.len()];
    let mut worst = f64::NEG_INFINITY;
    for (i, &p) in points.iter().enumerate() {
        let mut best = f64::INFINITY;
        for &b in chosen {
            let ball = &balls[b as usize];
            let r = ball.radius + eps;
            let d2 = dist2(ball.center, p);
            if d2 <= r * r {
                covered[i] = true;
            }
            best = best.min(d2.sqrt() - r);
        }
        worst = worst.max(best);
    }
    for &b in chosen {
        if let Some(g) = generators.get(b as usize) {
            for &p in g {
                if let Some(c) = covered.get_mut(p as usize) {
                    *c = true;
                }
            }
        }
    }
    GeometricCheck {
        result: uncovered(&covered),
        worst_margin: worst,
    }
}
