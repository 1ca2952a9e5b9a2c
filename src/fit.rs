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
//! cover the surface, and the summed cap never grows.
//!
//! Two stages follow, on the union rather than on whole triangles:
//! [`shrink_union`] shrinks each ball to the parts (triangles cut at their
//! edge midpoints [`UNION_LEVELS`] times) that no other ball holds, and
//! drops the balls that need none; [`descend`] moves each ball again, to
//! the pole whose radius for those parts leaves the least of the union
//! outside the solid. After them every finest part lies in one ball, which
//! the certified surface check confirms by cutting the same way. The
//! pipeline checks the result again ([`crate::certify::verify`]) as it does
//! every ball set.

use crate::geom::kdtree::{BallIndex, KdTree};
use crate::geom::{dist2, Ball, Point3};

/// Rounds of assign and move at most (a work limit, not a tolerance: every
/// round keeps the cover; on the shared robot links it settles in 2 to 4).
pub const MAX_ROUNDS: usize = 6;

/// Parts [`fit`] hands out at most, about: [`split_shared`] cuts shared
/// triangles less finely past it (a work limit; each round of `fit` looks
/// at every part's holders).
pub const FIT_PARTS: usize = 200_000;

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

use crate::shrink::radius_for;

/// Moves and resizes `balls`, each at candidate centre `at[k]`, so that
/// every part (a triangle, or a piece of one cut at edge midpoints) still
/// lies in one of them by its corners (every part must lie in one on
/// entry). `margin` is added to every radius (room for the rounding the
/// surface check allows its part corners).
///
/// ```
/// use ballcover::fit::{fit, Centres};
/// use ballcover::geom::Ball;
/// // A thin slab's top face, two triangles, held by a ball far too deep.
/// let p = [[0.0, 0.0, 1.0], [2.0, 0.0, 1.0], [0.0, 2.0, 1.0], [2.0, 2.0, 1.0]];
/// let t = [[p[0], p[1], p[2]], [p[1], p[3], p[2]]];
/// let centres = [[1.0, 1.0, -3.0], [1.0, 1.0, 0.5]];
/// let depth = [0.5, 0.5];
/// let mut balls = [Ball { center: centres[0], radius: 4.5 }];
/// let mut at = [0u32];
/// let s = fit(&t, Centres { centres: &centres, depth: &depth }, &mut balls, &mut at, 0.0);
/// assert_eq!((at[0], s.moved), (1, 1));
/// assert!((balls[0].radius - (2.0f64 + 0.25).sqrt()).abs() < 1e-12);
/// assert!(s.cap_after < s.cap_before);
/// ```
pub fn fit(
    parts: &[[Point3; 3]],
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
    let far2 = |c: Point3, t: &[Point3; 3]| t.iter().map(|&x| dist2(x, c)).fold(0.0, f64::max);
    let mut rounds = 0;
    for _ in 0..MAX_ROUNDS {
        rounds += 1;
        // Assign: the holder where the triangle needs the least protrusion.
        let index = BallIndex::new(balls, 0.0);
        let owner: Vec<Option<u32>> = parts
            .par_iter()
            .map_init(Vec::new, |near, tri| {
                near.clear();
                index.holding(tri[0], near);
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
        let mut corners: Vec<Vec<Point3>> = vec![Vec::new(); balls.len()];
        for (tri, k) in parts.iter().zip(owner.into_iter().flatten()) {
            corners[k as usize].extend_from_slice(tri);
        }
        for c in corners.iter_mut() {
            c.sort_unstable_by_key(|p| p.map(f64::to_bits));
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
                let need2 = |c: Point3, stop2: f64| farthest2(cs, c, stop2);
                let d0 = pool.depth[j0 as usize];
                let r0 = radius_for(need2(b.center, f64::INFINITY), 0.0);
                let mut best = (cap(r0, d0), j0, r0);
                for &j in near.iter() {
                    if j == j0 {
                        continue;
                    }
                    let d = pool.depth[j as usize];
                    // The whole scan: a partial farthest corner once won a
                    // tie here (`1002_tray_bottom_g23` at 3%, kept as a
                    // regression test).
                    let r = radius_for(need2(pool.centres[j as usize], f64::INFINITY), 0.0);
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

/// Midpoint levels below a triangle that two or more balls hold that
/// [`fit`] hands out piece by piece (at most [`UNION_LEVELS`], so that the
/// union stages find every finest part in one ball): the balls meeting
/// over a long triangle can split it between them.
pub const FIT_LEVELS: u32 = 2;

/// The parts [`fit`] hands out: each triangle that at most one of `balls`
/// holds by its corners whole, each other one cut at its edge midpoints
/// `levels` times (the same cuts, to the bit, as the union stages and the
/// certified surface check make).
///
/// ```
/// use ballcover::fit::split_shared;
/// use ballcover::geom::Ball;
/// let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
/// let one = [Ball { center: [0.3, 0.3, 0.0], radius: 1.0 }];
/// assert_eq!(split_shared(&p, &[[0, 1, 2]], &one, 2).len(), 1);
/// let two = [one[0], one[0]];
/// assert_eq!(split_shared(&p, &[[0, 1, 2]], &two, 2).len(), 16);
/// ```
pub fn split_shared(
    positions: &[Point3],
    triangles: &[[u32; 3]],
    balls: &[Ball],
    levels: u32,
) -> Vec<[Point3; 3]> {
    let index = BallIndex::new(balls, 0.0);
    let mut near = Vec::new();
    let holders: Vec<usize> = triangles
        .iter()
        .map(|t| {
            let p = t.map(|i| positions[i as usize]);
            near.clear();
            index.holding(p[0], &mut near);
            near.iter()
                .filter(|&&k| {
                    let b = &balls[k as usize];
                    p.iter().all(|&x| dist2(x, b.center) <= b.radius * b.radius)
                })
                .count()
        })
        .collect();
    // Fewer cuts where there are many shared triangles, so that `fit`
    // hands out at most FIT_PARTS parts.
    let shared = holders.iter().filter(|&&h| h > 1).count();
    let mut levels = levels;
    while levels > 0 && (triangles.len() - shared) + (shared << (2 * levels)) > FIT_PARTS {
        levels -= 1;
    }
    let mut out = Vec::new();
    for (t, &h) in triangles.iter().zip(&holders) {
        let p = t.map(|i| positions[i as usize]);
        if h <= 1 {
            out.push(p);
        } else {
            cut(p, levels, &mut out);
        }
    }
    out
}

/// The parts of `t` after `levels` rounds of cuts at its edge midpoints,
/// in the order the union stages and the surface check cut them.
fn cut(t: [Point3; 3], levels: u32, out: &mut Vec<[Point3; 3]>) {
    if levels == 0 {
        out.push(t);
        return;
    }
    let (ab, bc, ca) = (mid(t[0], t[1]), mid(t[1], t[2]), mid(t[2], t[0]));
    for q in [[t[0], ab, ca], [ab, t[1], bc], [ca, bc, t[2]], [ab, bc, ca]] {
        cut(q, levels - 1, out);
    }
}

/// The midpoint `0.5 (p + q)`, as the surface check computes it.
fn mid(p: Point3, q: Point3) -> Point3 {
    [0, 1, 2].map(|k| 0.5 * (p[k] + q[k]))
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

/// The triangles near a ball, and the parts of them that only it holds.
struct Parts<'a> {
    positions: &'a [Point3],
    triangles: &'a [[u32; 3]],
    centroids: Vec<Point3>,
    reach: Vec<f64>,
    reach_max: f64,
    tree: KdTree,
}

impl<'a> Parts<'a> {
    fn new(positions: &'a [Point3], triangles: &'a [[u32; 3]]) -> Self {
        let centroids: Vec<Point3> = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| positions[i as usize]);
                [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0)
            })
            .collect();
        let reach: Vec<f64> = triangles
            .iter()
            .zip(&centroids)
            .map(|(t, &c)| {
                t.iter()
                    .map(|&i| dist2(positions[i as usize], c))
                    .fold(0.0, f64::max)
                    .sqrt()
            })
            .collect();
        let reach_max = reach.iter().copied().fold(0.0, f64::max);
        let tree = KdTree::new(&centroids);
        Parts {
            positions,
            triangles,
            centroids,
            reach,
            reach_max,
            tree,
        }
    }

    /// The corners of the parts, [`UNION_LEVELS`] midpoint cuts down, of
    /// the triangles ball `k` meets that no other live ball holds whole
    /// (with half of `margin` to spare), appended to `out`; whether there
    /// was any.
    fn needed(
        &self,
        k: usize,
        balls: &[Ball],
        alive: &[bool],
        margin: f64,
        out: &mut Vec<Point3>,
    ) -> bool {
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
        let apart = |c: Point3, reach: f64| dist2(c, bk.center).sqrt() - reach > bk.radius + margin;
        let mut near = Vec::new();
        let q = bk.radius + self.reach_max;
        self.tree.within(bk.center, q * q, &mut near);
        near.sort_unstable();
        let mut needed = false;
        let mut stack: Vec<([Point3; 3], u32)> = Vec::new();
        for &t in &near {
            let t = t as usize;
            if apart(self.centroids[t], self.reach[t]) {
                continue;
            }
            stack.push((self.triangles[t].map(|i| self.positions[i as usize]), 0));
            while let Some((p, level)) = stack.pop() {
                let c = [0, 1, 2].map(|a| (p[0][a] + p[1][a] + p[2][a]) / 3.0);
                let r = p.iter().map(|&x| dist2(x, c)).fold(0.0, f64::max).sqrt();
                if apart(c, r) || held_by_other(&p) {
                    continue; // others hold it
                }
                // No other ball meets it: every finer part needs this one,
                // and the farthest point of any of them is one of its corners.
                let alone = !others.iter().any(|b| {
                    let q = b.radius + r;
                    dist2(c, b.center) <= q * q
                });
                if level == UNION_LEVELS || alone {
                    out.extend_from_slice(&p);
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
        needed
    }
}

/// The farthest of `points` from `c`, squared, stopping early once past
/// `stop2`.
fn farthest2(points: &[Point3], c: Point3, stop2: f64) -> f64 {
    let mut m = 0.0f64;
    for &p in points {
        m = m.max(dist2(p, c));
        if m > stop2 {
            break;
        }
    }
    m
}

/// Balls in order of decreasing radius (ties by index): the order in which
/// the union stages visit them, so that the largest give up the most.
fn largest_first(balls: &[Ball]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..balls.len()).collect();
    order.sort_by(|&a, &b| balls[b].radius.total_cmp(&balls[a].radius).then(a.cmp(&b)));
    order
}

/// Removes the balls (and their entries of `at`) that are not `alive`,
/// keeping the order of the rest.
fn keep_alive(balls: &mut Vec<Ball>, at: &mut Vec<u32>, alive: &[bool]) {
    let mut k = 0;
    balls.retain(|_| {
        k += 1;
        alive[k - 1]
    });
    let mut k = 0;
    at.retain(|_| {
        k += 1;
        alive[k - 1]
    });
}

/// Shrinks each ball in turn (largest first) to the parts of the triangles
/// it meets that no other ball holds whole, where a part is a triangle cut
/// at its edge midpoints up to [`UNION_LEVELS`] times. On entry, every
/// triangle must lie in one ball by its corners; on return, every part at
/// the finest level lies in one ball by its corners (with `margin` of room),
/// so the union still covers the surface, which the certified surface check
/// confirms by splitting the same way. Balls that need no part are dropped
/// (removed from `balls` and `at`, the order of the rest kept).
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
/// let mut at = vec![7, 9];
/// let s = shrink_union(&p, &t, &mut balls, &mut at, 0.0);
/// assert_eq!((balls.len(), s.dropped, at), (1, 1, vec![7]));
/// // And the first shrinks to its farthest corner, (1, 0, 0).
/// assert!((balls[0].radius - 0.58f64.sqrt()).abs() < 1e-12);
/// ```
pub fn shrink_union(
    positions: &[Point3],
    triangles: &[[u32; 3]],
    balls: &mut Vec<Ball>,
    at: &mut Vec<u32>,
    margin: f64,
) -> UnionStats {
    assert_eq!(balls.len(), at.len());
    let before: f64 = balls.iter().map(|b| b.radius).sum();
    let n_before = balls.len();
    let parts = Parts::new(positions, triangles);
    let mut alive = vec![true; balls.len()];
    let mut shrunk = 0;
    let mut corners = Vec::new();
    for k in largest_first(balls) {
        corners.clear();
        if !parts.needed(k, balls, &alive, margin, &mut corners) {
            alive[k] = false;
            continue;
        }
        let r = radius_for(farthest2(&corners, balls[k].center, f64::INFINITY), margin);
        if r < balls[k].radius {
            balls[k].radius = r;
            shrunk += 1;
        }
    }
    keep_alive(balls, at, &alive);
    UnionStats {
        shrunk,
        dropped: n_before - balls.len(),
        radius_sum_before: before,
        radius_sum_after: balls.iter().map(|b| b.radius).sum(),
    }
}

/// Lattice points over the balls' bounding box that [`descend`] counts the
/// union's outside volume on, about (a work limit: the figure the descent
/// lowers is this estimate; the balls' validity does not depend on it).
pub const DESCENT_SAMPLES: usize = 100_000;

/// Candidate centres per ball whose outside volume [`descend`] counts: the
/// ones with the smallest outside cap (a work limit: each count is a range
/// query over the lattice).
pub const DESCENT_CANDIDATES: usize = 8;

/// Rounds of [`descend`] over every ball at most (a work limit).
pub const DESCENT_ROUNDS: usize = 2;

/// What the descent on the outside volume did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct DescentStats {
    /// Balls whose centre moved.
    pub moved: usize,
    /// Balls dropped: every part they held is held by others.
    pub dropped: usize,
    /// Rounds made.
    pub rounds: usize,
    /// Lattice points outside the solid that the estimate counts.
    pub samples: usize,
    /// The union's volume outside the solid, estimated on the lattice
    /// (mesh units cubed), before and after.
    pub outside_before: f64,
    /// See `outside_before`.
    pub outside_after: f64,
}

/// Coordinate descent on the union's volume outside the solid: each ball
/// in turn (largest first) moves to the candidate centre near it, or stays,
/// whose smallest radius holding the parts only it holds (as in
/// [`shrink_union`]) leaves the least of the union outside, counted on a
/// lattice of about [`DESCENT_SAMPLES`] points over the balls' box
/// (`inside` labels them). A move is taken only if it lowers the count,
/// and never past the largest protrusion bound of the set on entry
/// (radius less depth), so the largest protrusion does not grow. The
/// finest parts stay held as on entry, so the surface stays covered.
#[allow(clippy::too_many_arguments)]
pub fn descend(
    positions: &[Point3],
    triangles: &[[u32; 3]],
    pool: Centres<'_>,
    balls: &mut Vec<Ball>,
    at: &mut Vec<u32>,
    margin: f64,
    inside: impl Fn(&[Point3]) -> Vec<bool>,
) -> DescentStats {
    assert_eq!(balls.len(), at.len());
    let n_before = balls.len();
    let start: Vec<Point3> = balls.iter().map(|b| b.center).collect();
    let (lo, hi) = Ball::bounding_box(balls);
    let size = [0, 1, 2].map(|k| (hi[k] - lo[k]).max(0.0));
    let volume = size[0] * size[1] * size[2];
    if balls.is_empty() || volume <= 0.0 {
        return DescentStats::default();
    }
    let h = (volume / DESCENT_SAMPLES as f64).cbrt();
    let n = size.map(|s| ((s / h).ceil() as usize).max(1));
    let mut lattice = Vec::with_capacity(n[0] * n[1] * n[2]);
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                let ijk = [i, j, k];
                lattice.push([0, 1, 2].map(|a| lo[a] + (ijk[a] as f64 + 0.5) * h));
            }
        }
    }
    let labels = inside(&lattice);
    let outside: Vec<Point3> = lattice
        .into_iter()
        .zip(labels)
        .filter(|(_, i)| !i)
        .map(|(p, _)| p)
        .collect();
    let cell = h * h * h;
    let tree = KdTree::new(&outside);
    let mut count = vec![0u32; outside.len()];
    let mut list = Vec::new();
    for b in balls.iter() {
        list.clear();
        tree.within(b.center, b.radius * b.radius, &mut list);
        for &p in &list {
            count[p as usize] += 1;
        }
    }
    let covered = |count: &[u32]| count.iter().filter(|&&c| c > 0).count() as f64 * cell;
    let outside_before = covered(&count);
    let protrusion_cap = balls
        .iter()
        .zip(at.iter())
        .map(|(b, &j)| b.radius - pool.depth[j as usize])
        .fold(f64::NEG_INFINITY, f64::max);
    let parts = Parts::new(positions, triangles);
    let pool_tree = KdTree::new(pool.centres);
    let mut alive = vec![true; balls.len()];
    let (mut corners, mut near, mut old, mut new) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut tried: Vec<(f64, u32, f64)> = Vec::new();
    let mut rounds = 0;
    for _ in 0..DESCENT_ROUNDS {
        rounds += 1;
        let mut changed = false;
        for k in largest_first(balls) {
            if !alive[k] {
                continue;
            }
            corners.clear();
            let b = balls[k];
            old.clear();
            tree.within(b.center, b.radius * b.radius, &mut old);
            if !parts.needed(k, balls, &alive, margin, &mut corners) {
                alive[k] = false;
                for &p in &old {
                    count[p as usize] -= 1;
                }
                changed = true;
                continue;
            }
            // Points only this ball covers now: lost unless the new ball
            // keeps them.
            old.sort_unstable();
            let gain = |c: Point3, r: f64, new: &mut Vec<u32>| -> i64 {
                new.clear();
                tree.within(c, r * r, new);
                let mut d = 0i64;
                for &p in new.iter() {
                    if count[p as usize] == 0 {
                        d += 1;
                    }
                }
                for &p in &old {
                    if count[p as usize] == 1 && dist2(outside[p as usize], c) > r * r {
                        d -= 1;
                    }
                }
                d
            };
            let j0 = at[k];
            let r0 = radius_for(farthest2(&corners, b.center, f64::INFINITY), margin);
            let mut best = (gain(b.center, r0, &mut new), j0, r0);
            near.clear();
            pool_tree.within(b.center, b.radius * b.radius, &mut near);
            near.sort_unstable();
            // The candidates within the protrusion bound, with their
            // radius; only the few with the smallest outside cap are
            // counted on the lattice (each count is a range query).
            tried.clear();
            for &j in &near {
                if j == j0 {
                    continue;
                }
                let d = pool.depth[j as usize];
                let stop = protrusion_cap + d - margin;
                if stop <= 0.0 {
                    continue;
                }
                let f2 = farthest2(&corners, pool.centres[j as usize], stop * stop);
                if f2 <= stop * stop {
                    let r = radius_for(f2, margin);
                    tried.push((cap(r, d), j, r));
                }
            }
            tried.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(_, j, r) in tried.iter().take(DESCENT_CANDIDATES) {
                let g = gain(pool.centres[j as usize], r, &mut new);
                if g < best.0 || (g == best.0 && r < best.2) {
                    best = (g, j, r);
                }
            }
            let (_, j, r) = best;
            if j == j0 && r >= b.radius {
                continue;
            }
            for &p in &old {
                count[p as usize] -= 1;
            }
            let c = if j == j0 {
                b.center
            } else {
                pool.centres[j as usize]
            };
            new.clear();
            tree.within(c, r * r, &mut new);
            for &p in &new {
                count[p as usize] += 1;
            }
            changed |= j != j0;
            balls[k] = Ball {
                center: c,
                radius: r,
            };
            at[k] = j;
        }
        if !changed {
            break;
        }
    }
    let moved = balls
        .iter()
        .zip(&alive)
        .zip(&start)
        .filter(|((b, a), s)| **a && b.center != **s)
        .count();
    keep_alive(balls, at, &alive);
    DescentStats {
        moved,
        dropped: n_before - balls.len(),
        rounds,
        samples: outside.len(),
        outside_before,
        outside_after: covered(&count),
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

    /// Candidate centres: the balls' own (depth 0), then the inner points
    /// of an `n`-lattice over the unit cube, each with its true depth.
    fn pool_with_lattice(balls: &[Ball], n: usize) -> (Vec<Point3>, Vec<f64>) {
        let mut centres: Vec<Point3> = balls.iter().map(|b| b.center).collect();
        let mut depth: Vec<f64> = vec![0.0; centres.len()];
        for i in 1..n {
            for j in 1..n {
                for k in 1..n {
                    let c = [i, j, k].map(|x| x as f64 / n as f64);
                    depth.push(c.iter().map(|&x| x.min(1.0 - x)).fold(1.0, f64::min));
                    centres.push(c);
                }
            }
        }
        (centres, depth)
    }

    fn whole(balls: &[Ball], p: &[Point3; 3]) -> bool {
        balls.iter().any(|b| p.iter().all(|&x| b.contains(x)))
    }

    #[test]
    fn union_shrinking_keeps_every_finest_part_in_one_ball() {
        for seed in 1..=20 {
            let (p, t, mut balls) = covered_cube(seed);
            let before = balls.clone();
            let mut at: Vec<u32> = (0..balls.len() as u32).collect();
            let s = shrink_union(&p, &t, &mut balls, &mut at, 0.0);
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
            let mut at: Vec<u32> = (0..again.len() as u32).collect();
            assert_eq!(shrink_union(&p, &t, &mut again, &mut at, 0.0), s);
            assert_eq!(again, balls, "seed {seed}: not deterministic");
        }
    }

    #[test]
    fn fitting_keeps_every_triangle_in_one_ball_and_never_grows_the_cap() {
        for seed in 1..=20 {
            let (p, t, balls0) = covered_cube(seed);
            // Candidate centres: the balls' own, and a lattice inside the
            // cube with its true depth.
            let (centres, depth) = pool_with_lattice(&balls0, 8);
            let mut balls = balls0.clone();
            let mut at: Vec<u32> = (0..balls.len() as u32).collect();
            let parts = split_shared(&p, &t, &balls, FIT_LEVELS);
            let s = fit(
                &parts,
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
            // Every finest part in one ball (the parts of a triangle two
            // balls held were fitted one by one).
            let mut leaves_of = Vec::new();
            for tri in &t {
                leaves_of.clear();
                leaves(tri.map(|i| p[i as usize]), FIT_LEVELS, &mut leaves_of);
                for q in &leaves_of {
                    assert!(whole(&balls, q), "seed {seed}");
                }
            }
        }
    }

    #[test]
    fn the_descent_lowers_the_outside_count_and_keeps_every_finest_part() {
        for seed in 1..=10 {
            let (p, t, mut balls) = covered_cube(seed);
            let (centres, depth) = pool_with_lattice(&balls, 6);
            let mut at: Vec<u32> = (0..balls.len() as u32).collect();
            shrink_union(&p, &t, &mut balls, &mut at, 0.0);
            let inside = |qs: &[Point3]| -> Vec<bool> {
                qs.iter()
                    .map(|q| q.iter().all(|&x| (0.0..=1.0).contains(&x)))
                    .collect()
            };
            let run = |balls: &mut Vec<Ball>, at: &mut Vec<u32>| {
                descend(
                    &p,
                    &t,
                    Centres {
                        centres: &centres,
                        depth: &depth,
                    },
                    balls,
                    at,
                    0.0,
                    inside,
                )
            };
            let (mut again, mut at2) = (balls.clone(), at.clone());
            let s = run(&mut balls, &mut at);
            assert!(s.outside_after <= s.outside_before, "seed {seed}: {s:?}");
            assert!(s.samples > 0);
            let mut parts = Vec::new();
            for tri in &t {
                parts.clear();
                leaves(tri.map(|i| p[i as usize]), UNION_LEVELS, &mut parts);
                for q in &parts {
                    assert!(whole(&balls, q), "seed {seed}: a part no ball holds");
                }
            }
            for (b, &j) in balls.iter().zip(&at) {
                assert_eq!(b.center, centres[j as usize]);
            }
            assert_eq!(run(&mut again, &mut at2), s);
            assert_eq!(again, balls, "seed {seed}: not deterministic");
        }
    }
}
