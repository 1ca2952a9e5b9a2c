//! Which points each ball contains, by kd-tree range queries.

use rayon::prelude::*;

use super::instance::{check_u32, Instance};
use super::CoverError;
use crate::geom::kdtree::KdTree;
use crate::geom::{Ball, Point3};

/// Builds the incidence matrix of `balls` grown by `eps` over `points`.
///
/// Ball `i` contains point `j` iff `dist2(center, p) <= (radius + eps)^2`,
/// evaluated in `f64`; in addition the generating points
/// `generators[i]` (the sample points on the ball's sphere) always count as
/// contained, whatever rounding says. `generators` is either empty (no
/// generators) or has one list per ball. Queries run in parallel; every list
/// is sorted, so the result is deterministic. Memory is `O(nonzeros)`: the
/// matrix is sparse (CSR both ways), never dense.
///
/// # Errors
/// [`CoverError::BadInput`] when `generators` has the wrong length or `eps`
/// is negative or not finite, [`CoverError::PointOutOfRange`] for a bad
/// generator index, [`CoverError::Uncovered`] when some point lies in no
/// ball.
///
/// # Example
/// ```
/// use ballcover::cover::incidence;
/// use ballcover::geom::Ball;
/// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [3.0, 0.0, 0.0]];
/// let balls = [
///     Ball { center: [0.5, 0.0, 0.0], radius: 0.5 },
///     Ball { center: [3.0, 0.0, 0.0], radius: 0.0 },
/// ];
/// let inst = incidence(&pts, &balls, 0.01, &[]).unwrap();
/// assert_eq!(inst.ball_points(0), &[0, 1]);
/// assert_eq!(inst.ball_points(1), &[2]);
/// assert_eq!(inst.nonzeros(), 3);
/// ```
pub fn incidence(
    points: &[Point3],
    balls: &[Ball],
    eps: f64,
    generators: &[Vec<u32>],
) -> Result<Instance, CoverError> {
    if !generators.is_empty() && generators.len() != balls.len() {
        return Err(CoverError::BadInput(format!(
            "{} generator lists for {} balls",
            generators.len(),
            balls.len()
        )));
    }
    if !(eps.is_finite() && eps >= 0.0) {
        return Err(CoverError::BadInput(format!(
            "offset {eps} is not a finite number >= 0"
        )));
    }
    check_u32("points", points.len())?;
    check_u32("balls", balls.len())?;
    for (b, g) in generators.iter().enumerate() {
        if let Some(&p) = g.iter().find(|&&p| p as usize >= points.len()) {
            return Err(CoverError::PointOutOfRange {
                ball: b,
                point: p as u64,
                num_points: points.len(),
            });
        }
    }
    let tree = KdTree::new(points);
    let lists: Vec<Vec<u32>> = balls
        .par_iter()
        .enumerate()
        .map(|(i, ball)| {
            let r = ball.radius + eps;
            let mut out = Vec::new();
            if r.is_finite() && r >= 0.0 {
                tree.within(ball.center, r * r, &mut out);
            }
            if let Some(g) = generators.get(i) {
                out.extend_from_slice(g);
            }
            out.sort_unstable();
            out.dedup();
            out
        })
        .collect();
    let total: usize = lists.iter().map(Vec::len).sum();
    check_u32("nonzeros", total)?;
    let mut off = Vec::with_capacity(lists.len() + 1);
    let mut idx = Vec::with_capacity(total);
    off.push(0u32);
    for l in &lists {
        idx.extend_from_slice(l);
        off.push(idx.len() as u32);
    }
    drop(lists);
    Instance::from_sorted_csr(points.len(), off, idx)
}
