//! After a surface cover: each chosen ball shrinks to what its share of the
//! triangles needs.
//!
//! At a fixed count the paper's offset is set by the hardest spot of the
//! mesh, and every ball grows by it. Most balls do not need all of it: a
//! triangle in two chosen balls needs only one of them. Each triangle goes
//! to the chosen ball that holds it with the most room (the largest radius
//! minus the distance of its farthest corner), and each ball shrinks to the
//! farthest corner of the triangles it got. Repeated with the new radii
//! until nothing moves (a triangle only ever goes to a ball that already
//! holds it, so radii never grow and every triangle stays in a ball).
//! Centres do not move, so they stay inside the mesh. The pipeline checks
//! the result again ([`crate::certify::verify`]) as it does every ball set.

use crate::geom::{dist2, Ball, Point3};

/// Passes of reassignment at most: the first does almost all of it, the
/// later ones settle triangles whose best ball shrank (a work limit, not a
/// tolerance: every pass keeps the cover).
pub const MAX_PASSES: usize = 4;

/// What shrinking did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ShrinkStats {
    /// Balls that got smaller.
    pub shrunk: usize,
    /// Sum of the radii before.
    pub radius_sum_before: f64,
    /// Sum of the radii after.
    pub radius_sum_after: f64,
    /// Balls that hold no triangle of their own (kept as they are).
    pub idle: usize,
    /// Passes made.
    pub passes: usize,
}

/// Room added to a shrunk or fitted radius for the rounding of the surface
/// check's part corners (its `corner_error`, at the largest coordinate of
/// the mesh, four times over), so that what shrinking keeps, the check
/// certifies.
pub fn margin(positions: &[Point3]) -> f64 {
    let scale = positions
        .iter()
        .flat_map(|p| p.iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    4.0 * crate::certify::surface::corner_error(scale)
}

/// The smallest f64 radius whose square holds `d2`, plus `margin` (the
/// radius every shrunk or fitted ball gets for the corners it must hold).
pub(crate) fn radius_for(d2: f64, margin: f64) -> f64 {
    let mut r = d2.sqrt();
    while r * r < d2 {
        r = f64::from_bits(r.to_bits() + 1);
    }
    r + margin
}

/// Shrinks `balls` (changing radii only) so that every triangle still lies
/// in one of them by its corners. `holders(t)` lists the indices into
/// `balls` that contain triangle `t`'s three corners (every triangle must
/// have one).
///
/// ```
/// use ballcover::geom::Ball;
/// let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [5.0, 0.0, 0.0]];
/// let t = [[0, 1, 2], [1, 3, 2]];
/// let mut balls = [Ball { center: [0.0; 3], radius: 6.0 }, Ball { center: [0.2, 0.2, 0.0], radius: 1.0 }];
/// let holders = |t: usize| if t == 0 { vec![0, 1] } else { vec![0] };
/// let s = ballcover::shrink::shrink(&p, &t, &mut balls, holders);
/// assert!((balls[0].radius - 5.0).abs() < 1e-12); // its farthest corner
/// // Triangle 0 has more room in ball 0, so ball 1 gets no share and
/// // keeps its radius (idle).
/// assert_eq!((balls[1].radius, s.idle, s.shrunk), (1.0, 1, 1));
/// ```
pub fn shrink<H, I>(
    positions: &[Point3],
    triangles: &[[u32; 3]],
    balls: &mut [Ball],
    holders: H,
) -> ShrinkStats
where
    H: Fn(usize) -> I + Sync,
    I: IntoIterator<Item = usize>,
{
    use rayon::prelude::*;
    let before: Vec<f64> = balls.iter().map(|b| b.radius).collect();
    let margin = margin(positions);
    let far2 = |b: &Ball, t: &[u32; 3]| {
        t.iter()
            .map(|&i| dist2(positions[i as usize], b.center))
            .fold(0.0, f64::max)
    };
    let mut passes = 0;
    let mut need2 = vec![0.0f64; balls.len()];
    let mut owned = vec![false; balls.len()];
    for _ in 0..MAX_PASSES {
        passes += 1;
        let current: &[Ball] = balls;
        let choice: Vec<Option<(usize, f64)>> = triangles
            .par_iter()
            .enumerate()
            .map(|(t, tri)| {
                let mut best: Option<(usize, f64, f64)> = None;
                for h in holders(t) {
                    let b = &current[h];
                    let d2 = far2(b, tri);
                    if d2 > b.radius * b.radius {
                        continue; // shrunk away from it in an earlier pass
                    }
                    let room = b.radius - d2.sqrt();
                    if best.is_none_or(|(bh, br, _)| room > br || (room == br && h < bh)) {
                        best = Some((h, room, d2));
                    }
                }
                best.map(|(h, _, d2)| (h, d2))
            })
            .collect();
        if choice.iter().any(Option::is_none) {
            // A triangle no ball holds (never after the first pass: every
            // triangle keeps the ball it had). Shrinking anything could
            // only make it worse; the final check reports it.
            break;
        }
        need2.iter_mut().for_each(|x| *x = 0.0);
        owned.iter_mut().for_each(|x| *x = false);
        for (h, d2) in choice.into_iter().flatten() {
            need2[h] = need2[h].max(d2);
            owned[h] = true;
        }
        let mut moved = false;
        for (b, (&n2, &own)) in balls.iter_mut().zip(need2.iter().zip(&owned)) {
            if !own {
                continue;
            }
            let r = radius_for(n2, margin);
            if r < b.radius {
                b.radius = r;
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
    ShrinkStats {
        shrunk: balls
            .iter()
            .zip(&before)
            .filter(|(b, r)| b.radius < **r)
            .count(),
        radius_sum_before: before.iter().sum(),
        radius_sum_after: balls.iter().map(|b| b.radius).sum(),
        idle: owned.iter().filter(|&&o| !o).count(),
        passes,
    }
}
