//! After a surface cover: each chosen ball moves to the candidate centre
//! that holds its share of the surface with the least of it outside.
//!
//! At a fixed count the paper's uniform offset is set by the hardest spot,
//! so every ball grows by it, and the pole a ball was grown from is seldom
//! the best centre for the triangles it ends up holding. This stage runs a
//! Lloyd-style descent over the candidate centres (the inner poles, whose
//! labels are exact, so every centre stays inside):
//!
//! - **assign:** every triangle goes to the ball, among those that hold all
//!   three of its corners, where it needs the least protrusion (the distance
//!   of its farthest corner less the centre's depth);
//! - **move:** every ball moves to the candidate centre near it whose
//!   smallest radius holding the corners it got has the smallest
//!   outside cap (`h^2 (3R - h)` for a radius `R` at depth `d`, `h = R - d`:
//!   the volume beyond a flat surface at that depth, up to `pi / 3`),
//!   and takes that radius.
//!
//! Every triangle keeps a ball that holds it through both steps (a ball's
//! new radius holds every corner it was assigned), so the balls always
//! cover the surface, and the summed cap never grows. The pipeline checks
//! the result again ([`crate::certify::verify`]) as it does every ball set.

use crate::geom::kdtree::KdTree;
use crate::geom::{dist2, Ball, Point3};

/// Rounds of assign and move at most (a work limit, not a tolerance: every
/// round keeps the cover; on the shared robot links the descent settles in
/// 3 to 8).
pub const MAX_ROUNDS: usize = 12;

/// What fitting did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct FitStats {
    /// Balls whose centre moved.
    pub moved: usize,
    /// Rounds of assign and move made.
    pub rounds: usize,
    /// The summed outside cap (see the module) before and after, in cubed
    /// mesh units.
    pub cap_before: f64,
    /// See `cap_before`.
    pub cap_after: f64,
}

/// The candidate centres a ball may move to: each with its depth (the
/// radius of its pole ball before the offset, the distance to the nearest
/// sample point).
pub struct Centres<'a> {
    /// The centres.
    pub centres: &'a [Point3],
    /// Their depths.
    pub depth: &'a [f64],
}

fn cap(radius: f64, depth: f64) -> f64 {
    let h = (radius - depth).max(0.0);
    h * h * (3.0 * radius - h)
}

/// The smallest f64 radius whose square holds `d2`, plus `margin`.
fn radius_for(d2: f64, margin: f64) -> f64 {
    let mut r = d2.sqrt();
    while r * r < d2 {
        r = f64::from_bits(r.to_bits() + 1);
    }
    r + margin
}

/// Moves and resizes `balls`, each at candidate centre `at[k]`, so that
/// every triangle still lies in one of them by its corners (every triangle
/// must lie in one on entry). `margin` is added to every radius (room for
/// the rounding the surface check allows its part corners).
///
/// ```
/// use ballcover::fit::{fit, Centres};
/// use ballcover::geom::Ball;
/// // A thin slab's top face, two triangles, held by a ball far too deep.
/// let p = [[0.0, 0.0, 1.0], [2.0, 0.0, 1.0], [0.0, 2.0, 1.0], [2.0, 2.0, 1.0]];
/// let t = [[0, 1, 2], [1, 3, 2]];
/// let centres = [[1.0, 1.0, -3.0], [1.0, 1.0, 0.5]];
/// let depth = [0.5, 0.5];
/// let mut balls = [Ball { center: centres[0], radius: 4.5 }];
/// let mut at = [0u32];
/// let s = fit(&p, &t, Centres { centres: &centres, depth: &depth }, &mut balls, &mut at, 0.0);
/// assert_eq!((at[0], s.moved), (1, 1));
/// assert!((balls[0].radius - (2.0f64 + 0.25).sqrt()).abs() < 1e-12);
/// assert!(s.cap_after < s.cap_before);
/// ```
pub fn fit(
    positions: &[Point3],
    triangles: &[[u32; 3]],
    pool: Centres<'_>,
    balls: &mut [Ball],
    at: &mut [u32],
    margin: f64,
) -> FitStats {
    use rayon::prelude::*;
    assert_eq!(balls.len(), at.len());
    let start: Vec<u32> = at.to_vec();
    let cap_of = |balls: &[Ball], at: &[u32]| -> f64 {
        balls
            .iter()
            .zip(at)
            .map(|(b, &j)| cap(b.radius, pool.depth[j as usize]))
            .sum()
    };
    let cap_before = cap_of(balls, at);
    let pool_tree = KdTree::new(pool.centres);
    let far2 = |c: Point3, t: &[u32; 3]| {
        t.iter()
            .map(|&i| dist2(positions[i as usize], c))
            .fold(0.0, f64::max)
    };
    let mut rounds = 0;
    for _ in 0..MAX_ROUNDS {
        rounds += 1;
        // Assign: the holder where the triangle needs the least protrusion.
        let tree = KdTree::new(&balls.iter().map(|b| b.center).collect::<Vec<_>>());
        let r_max = balls.iter().map(|b| b.radius).fold(0.0, f64::max);
        let owner: Vec<Option<u32>> = triangles
            .par_iter()
            .map_init(Vec::new, |near, tri| {
                near.clear();
                tree.within(positions[tri[0] as usize], r_max * r_max, near);
                let mut best: Option<(f64, u32)> = None;
                for &k in near.iter() {
                    let b = &balls[k as usize];
                    let d2 = far2(b.center, tri);
                    if d2 > b.radius * b.radius {
                        continue;
                    }
                    let need = d2.sqrt() - pool.depth[at[k as usize] as usize];
                    if best.is_none_or(|(bn, bk)| need < bn || (need == bn && k < bk)) {
                        best = Some((need, k));
                    }
                }
                best.map(|(_, k)| k)
            })
            .collect();
        if owner.iter().any(Option::is_none) {
            // A triangle no ball holds: the input was not a cover. Leave
            // the balls as they are; the final check reports it.
            break;
        }
        let mut corners: Vec<Vec<u32>> = vec![Vec::new(); balls.len()];
        for (tri, k) in triangles.iter().zip(owner.into_iter().flatten()) {
            corners[k as usize].extend_from_slice(tri);
        }
        for c in corners.iter_mut() {
            c.sort_unstable();
            c.dedup();
        }
        // Move: the candidate near the ball with the smallest cap.
        let moves: Vec<Option<(u32, f64)>> = balls
            .par_iter()
            .zip(at.par_iter())
            .zip(corners.par_iter())
            .map_init(Vec::new, |near, ((b, &j0), cs)| {
                if cs.is_empty() {
                    return None;
                }
                near.clear();
                pool_tree.within(b.center, b.radius * b.radius, near);
                near.sort_unstable();
                let need2 = |c: Point3, stop2: f64| {
                    let mut m = 0.0f64;
                    for &i in cs {
                        m = m.max(dist2(positions[i as usize], c));
                        if m > stop2 {
                            break;
                        }
                    }
                    m
                };
                let d0 = pool.depth[j0 as usize];
                let r0 = radius_for(need2(b.center, f64::INFINITY), 0.0);
                let mut best = (cap(r0, d0), j0, r0);
                for &j in near.iter() {
                    if j == j0 {
                        continue;
                    }
                    let d = pool.depth[j as usize];
                    // A radius whose cap at depth d reaches the best so
                    // far cannot win: stop the farthest-corner scan there.
                    let stop = cap_radius(best.0, d);
                    let r = radius_for(need2(pool.centres[j as usize], stop * stop), 0.0);
                    let c = cap(r, d);
                    if c < best.0 || (c == best.0 && j < best.1) {
                        best = (c, j, r);
                    }
                }
                Some((best.1, best.2))
            })
            .collect();
        let mut changed = false;
        for ((b, j), m) in balls.iter_mut().zip(at.iter_mut()).zip(moves) {
            let Some((nj, r)) = m else { continue };
            changed |= nj != *j;
            *j = nj;
            b.center = pool.centres[nj as usize];
            b.radius = r;
        }
        if !changed {
            break;
        }
    }
    // The radii as the last assignment needs them, with the margin; every
    // assigned corner is within the exact square of the new radius.
    for b in balls.iter_mut() {
        b.radius = radius_for(b.radius * b.radius, margin);
    }
    FitStats {
        moved: at.iter().zip(&start).filter(|(a, b)| a != b).count(),
        rounds,
        cap_before,
        cap_after: cap_of(balls, at),
    }
}

/// The radius at which the cap at `depth` reaches `c` (the inverse of
/// [`cap`] in the radius, by bisection: it is increasing there).
fn cap_radius(c: f64, depth: f64) -> f64 {
    if !c.is_finite() {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (depth, depth.max(1e-300) * 2.0 + c.cbrt());
    while cap(hi, depth) < c {
        hi *= 2.0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if cap(mid, depth) < c {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// Midpoint levels below a triangle that [`shrink_union`] looks at: a
/// ball's new radius need only reach the parts, an eighth of a triangle
/// across, that no other ball holds (a work limit, not a tolerance: every
/// part kept is held whole).
pub const UNION_LEVELS: u32 = 3;

/// What shrinking against the union did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct UnionStats {
    /// Balls that got smaller.
    pub shrunk: usize,
    /// Balls dropped: every part they held is held by others.
    pub dropped: usize,
    /// Sum of the radii before.
    pub radius_sum_before: f64,
    /// Sum of the radii after.
    pub radius_sum_after: f64,
}

/// Shrinks each ball in turn (largest first) to the parts of the triangles
/// it meets that no other ball holds whole, where a part is a triangle cut
/// at its edge midpoints up to [`UNION_LEVELS`] times. On entry, every
/// triangle must lie in one ball by its corners; on return, every part at
/// the finest level lies in one ball by its corners (with `margin` of room),
/// so the union still covers the surface, which the certified surface check
/// confirms by splitting the same way. Balls that need no part are dropped
/// (removed from `balls`, the order of the rest kept).
///
/// ```
/// use ballcover::fit::shrink_union;
/// use ballcover::geom::Ball;
/// // One triangle held whole by each of two balls: the second is not needed.
/// let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
/// let t = [[0, 1, 2]];
/// let mut balls = vec![
///     Ball { center: [0.3, 0.3, 0.0], radius: 1.0 },
///     Ball { center: [0.3, 0.3, 0.0], radius: 2.0 },
/// ];
/// let s = shrink_union(&p, &t, &mut balls, 0.0);
/// assert_eq!((balls.len(), s.dropped), (1, 1));
/// assert_eq!(balls[0].radius, 1.0);
/// ```
pub fn shrink_union(
    positions: &[Point3],
    triangles: &[[u32; 3]],
    balls: &mut Vec<Ball>,
    margin: f64,
) -> UnionStats {
    let before: f64 = balls.iter().map(|b| b.radius).sum();
    let n_before = balls.len();
    let centroid = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0)
    };
    let centroids: Vec<Point3> = triangles.iter().map(centroid).collect();
    let reach2: Vec<f64> = triangles
        .iter()
        .zip(&centroids)
        .map(|(t, &c)| {
            t.iter()
                .map(|&i| dist2(positions[i as usize], c))
                .fold(0.0, f64::max)
        })
        .collect();
    let reach_max = reach2.iter().copied().fold(0.0, f64::max).sqrt();
    let tri_tree = KdTree::new(&centroids);
    let mut order: Vec<usize> = (0..balls.len()).collect();
    order.sort_by(|&a, &b| balls[b].radius.total_cmp(&balls[a].radius).then(a.cmp(&b)));
    let mut alive = vec![true; balls.len()];
    let mut shrunk = 0;
    let mut near = Vec::new();
    let mut stack: Vec<([Point3; 3], u32)> = Vec::new();
    let mid = |p: Point3, q: Point3| [0, 1, 2].map(|k| 0.5 * (p[k] + q[k]));
    for &k in &order {
        let bk = balls[k];
        // The balls that may hold a part of a triangle this one meets.
        let others: Vec<Ball> = balls
            .iter()
            .enumerate()
            .filter(|&(j, b)| {
                j != k && alive[j] && {
                    let r = b.radius + bk.radius;
                    dist2(b.center, bk.center) <= r * r
                }
            })
            .map(|(_, b)| *b)
            .collect();
        let held_by_other = |p: &[Point3; 3]| {
            others.iter().any(|b| {
                let r = b.radius - 0.5 * margin;
                r >= 0.0 && p.iter().all(|&c| dist2(c, b.center) <= r * r)
            })
        };
        near.clear();
        let q = bk.radius + reach_max;
        tri_tree.within(bk.center, q * q, &mut near);
        let mut need2 = 0.0f64;
        let mut needed = false;
        for &t in near.iter() {
            let t = t as usize;
            let reach = reach2[t].sqrt();
            if dist2(centroids[t], bk.center).sqrt() - reach > bk.radius + margin {
                continue;
            }
            stack.clear();
            stack.push((triangles[t].map(|i| positions[i as usize]), 0));
            while let Some((p, level)) = stack.pop() {
                let c = [0, 1, 2].map(|a| (p[0][a] + p[1][a] + p[2][a]) / 3.0);
                let r2 = p.iter().map(|&x| dist2(x, c)).fold(0.0, f64::max);
                if dist2(c, bk.center).sqrt() - r2.sqrt() > bk.radius + margin {
                    continue; // apart from this ball: others hold it
                }
                if held_by_other(&p) {
                    continue;
                }
                if level == UNION_LEVELS {
                    let far = p.iter().map(|&x| dist2(x, bk.center)).fold(0.0, f64::max);
                    need2 = need2.max(far);
                    needed = true;
                    continue;
                }
                let (ab, bc, ca) = (mid(p[0], p[1]), mid(p[1], p[2]), mid(p[2], p[0]));
                stack.extend(
                    [[p[0], ab, ca], [ab, p[1], bc], [ca, bc, p[2]], [ab, bc, ca]]
                        .map(|q| (q, level + 1)),
                );
            }
        }
        if !needed {
            alive[k] = false;
            continue;
        }
        let r = radius_for(need2, margin);
        if r < bk.radius {
            balls[k].radius = r;
            shrunk += 1;
        }
    }
    let mut k = 0;
    balls.retain(|_| {
        k += 1;
        alive[k - 1]
    });
    UnionStats {
        shrunk,
        dropped: n_before - balls.len(),
        radius_sum_before: before,
        radius_sum_after: balls.iter().map(|b| b.radius).sum(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::TestRng;

    /// A refined cube's faces (flat, so every part is coplanar with its
    /// neighbours) and balls that hold every triangle by its corners: random
    /// ones, then one around each triangle none holds.
    fn covered_cube(seed: u64) -> (Vec<Point3>, Vec<[u32; 3]>, Vec<Ball>) {
        let cube = crate::shapes::cuboid([0.0; 3], [1.0; 3]);
        let m = crate::refine::split_long_edges(&cube, 0.3);
        let mut rng = TestRng(seed);
        let mut balls: Vec<Ball> = (0..12)
            .map(|_| Ball {
                center: [rng.unit(), rng.unit(), rng.unit()],
                radius: 0.3 + 0.5 * rng.unit(),
            })
            .collect();
        for t in &m.triangles {
            let pts = t.map(|i| m.positions[i as usize]);
            if !balls.iter().any(|b| pts.iter().all(|&p| b.contains(p))) {
                let c = [0, 1, 2].map(|k| (pts[0][k] + pts[1][k] + pts[2][k]) / 3.0);
                balls.push(Ball::around(c, pts.into_iter()));
            }
        }
        (m.positions, m.triangles, balls)
    }

    /// Every part of `t` after `levels` midpoint cuts, by brute force.
    fn leaves(t: [Point3; 3], levels: u32, out: &mut Vec<[Point3; 3]>) {
        if levels == 0 {
            out.push(t);
            return;
        }
        let mid = |p: Point3, q: Point3| [0, 1, 2].map(|k| 0.5 * (p[k] + q[k]));
        let (ab, bc, ca) = (mid(t[0], t[1]), mid(t[1], t[2]), mid(t[2], t[0]));
        for q in [[t[0], ab, ca], [ab, t[1], bc], [ca, bc, t[2]], [ab, bc, ca]] {
            leaves(q, levels - 1, out);
        }
    }

    fn whole(balls: &[Ball], p: &[Point3; 3]) -> bool {
        balls.iter().any(|b| p.iter().all(|&x| b.contains(x)))
    }

    #[test]
    fn union_shrinking_keeps_every_finest_part_in_one_ball() {
        for seed in 1..=20 {
            let (p, t, mut balls) = covered_cube(seed);
            let before = balls.clone();
            let s = shrink_union(&p, &t, &mut balls, 0.0);
            assert!(s.radius_sum_after <= s.radius_sum_before, "seed {seed}");
            assert!(s.shrunk + s.dropped > 0, "seed {seed}: nothing to gain?");
            // Kept balls are the old ones, in order, no larger.
            let mut j = 0;
            for b in &balls {
                while before[j].center != b.center {
                    j += 1;
                }
                assert!(b.radius <= before[j].radius);
                j += 1;
            }
            let mut parts = Vec::new();
            for tri in &t {
                parts.clear();
                leaves(tri.map(|i| p[i as usize]), UNION_LEVELS, &mut parts);
                for q in &parts {
                    assert!(whole(&balls, q), "seed {seed}: a part no ball holds");
                }
            }
            let mut again = before.clone();
            assert_eq!(shrink_union(&p, &t, &mut again, 0.0), s);
            assert_eq!(again, balls, "seed {seed}: not deterministic");
        }
    }

    #[test]
    fn fitting_keeps_every_triangle_in_one_ball_and_never_grows_the_cap() {
        for seed in 1..=20 {
            let (p, t, balls0) = covered_cube(seed);
            // Candidate centres: the balls' own, and a lattice inside the
            // cube with its true depth.
            let mut centres: Vec<Point3> = balls0.iter().map(|b| b.center).collect();
            let mut depth: Vec<f64> = vec![0.0; centres.len()];
            for i in 1..8 {
                for j in 1..8 {
                    for k in 1..8 {
                        let c = [i, j, k].map(|x| x as f64 / 8.0);
                        depth.push(c.iter().map(|&x| x.min(1.0 - x)).fold(1.0, f64::min));
                        centres.push(c);
                    }
                }
            }
            let mut balls = balls0.clone();
            let mut at: Vec<u32> = (0..balls.len() as u32).collect();
            let s = fit(
                &p,
                &t,
                Centres {
                    centres: &centres,
                    depth: &depth,
                },
                &mut balls,
                &mut at,
                0.0,
            );
            assert!(
                s.cap_after <= s.cap_before * (1.0 + 1e-12),
                "seed {seed}: {s:?}"
            );
            for (b, &j) in balls.iter().zip(&at) {
                assert_eq!(b.center, centres[j as usize]);
            }
            for tri in &t {
                assert!(whole(&balls, &tri.map(|i| p[i as usize])), "seed {seed}");
            }
        }
    }
}
