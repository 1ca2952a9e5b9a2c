//! The certified surface check: every point of every triangle lies in some
//! ball.
//!
//! A triangle whose three corners lie in one ball lies in it (a ball is
//! convex). A triangle that no single ball holds is split at its edge
//! midpoints, and each part is tried again, down to parts a millionth of
//! the mesh's size; a part's corner or centre that lies in no ball is a
//! witness that the surface is bare there, and its distance to the nearest
//! ball is the gap. So a surface cover found on a refined mesh (`--spacing`)
//! is certified on the mesh the user gave, and a foreign ball set (SphereTree,
//! cuRobo) gets a verdict and its largest gap found.
//!
//! The parts' corners are computed in f64 from the triangle's corners, so
//! they may lie off the exact midpoints by a few units in the last place;
//! a part counts as held only if its corners lie in the ball shrunk by
//! [`corner_error`], which covers that.

use super::ballgrid::BallGrid;
use crate::geom::{self, Ball, Point3};
use rayon::prelude::*;

/// Parts no smaller than this fraction of the bounding-box diagonal are
/// split further; a smaller part that no ball holds, with every corner and
/// its centre covered, is undecided (two balls meet along it too tightly to
/// tell at this resolution). A resolution, not a tolerance: nothing is
/// counted covered below it.
pub const SPLIT_RESOLUTION: f64 = 1e-6;

/// Parts examined per triangle at most (a work limit): a triangle that
/// needs more is undecided.
pub const PARTS_PER_TRIANGLE: usize = 1 << 16;

/// What the surface check found.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct SurfaceCheck {
    /// Triangles checked.
    pub triangles: usize,
    /// Triangles held by one ball by their corners.
    pub whole: usize,
    /// Triangles certified only after splitting.
    pub split: usize,
    /// Triangles with a point in no ball.
    pub uncovered: usize,
    /// The first of those.
    pub first_uncovered: Option<usize>,
    /// Triangles neither certified nor shown uncovered (resolution or work
    /// limit reached).
    pub undecided: usize,
    /// The first of those.
    pub first_undecided: Option<usize>,
    /// The largest distance found from an uncovered point of the surface
    /// to the nearest ball (0 when none was found): a lower bound on the
    /// largest gap.
    pub largest_gap: f64,
}

impl SurfaceCheck {
    /// Every triangle certified.
    pub fn covered(&self) -> bool {
        self.uncovered == 0 && self.undecided == 0
    }
}

/// How far a part corner computed from corners of magnitude up to `scale`
/// (coordinates) may lie from its exact position: a midpoint of midpoints
/// is a sum and a halving per level, each rounding by half an ulp of the
/// largest coordinate; 64 levels of that stay below this.
pub fn corner_error(scale: f64) -> f64 {
    64.0 * f64::EPSILON * scale
}

enum Part {
    Whole,
    Split,
    Bare(f64),
    Undecided,
}

/// The parts of triangle `t` after splitting, pass by pass, every edge
/// longer than `spacing` at its midpoint `0.5 (p + q)`: the triangles a
/// mesh refined to that spacing has inside `t`, computed here on their own
/// (1, 2 or 3 split edges make 2, 3 or 4 parts; with two, the corner
/// between them is cut off and the rest split along its shorter diagonal,
/// ties from the corner before the first split edge). The decisions depend
/// on `t`'s own edges only, and the same expressions round alike, so the
/// parts are those of the refined mesh to the bit.
fn spacing_parts(t: [Point3; 3], spacing2: f64, out: &mut Vec<[Point3; 3]>) {
    let long = |p: Point3, q: Point3| geom::dist2(p, q) > spacing2;
    let mid = |p: Point3, q: Point3| {
        [
            0.5 * (p[0] + q[0]),
            0.5 * (p[1] + q[1]),
            0.5 * (p[2] + q[2]),
        ]
    };
    let split: [bool; 3] = [0, 1, 2].map(|k| long(t[k], t[(k + 1) % 3]));
    let n = split.iter().filter(|&&x| x).count();
    if n == 0 {
        out.push(t);
        return;
    }
    let mut children = Vec::with_capacity(4);
    if n == 3 {
        let (ab, bc, ca) = (mid(t[0], t[1]), mid(t[1], t[2]), mid(t[2], t[0]));
        children.extend([[t[0], ab, ca], [t[1], bc, ab], [t[2], ca, bc], [ab, bc, ca]]);
    } else {
        // Rotate so that the split edges come first.
        let r = (0..3)
            .find(|&r| (0..n).all(|k| split[(r + k) % 3]) && (n..3).all(|k| !split[(r + k) % 3]))
            .expect("a rotation puts the split edges first");
        let [a, b, c] = [t[r], t[(r + 1) % 3], t[(r + 2) % 3]];
        let m0 = mid(a, b);
        if n == 1 {
            children.extend([[a, m0, c], [m0, b, c]]);
        } else {
            let m1 = mid(b, c);
            children.push([m0, b, m1]);
            if geom::dist2(a, m1) <= geom::dist2(m0, c) {
                children.extend([[a, m0, m1], [a, m1, c]]);
            } else {
                children.extend([[a, m0, c], [m0, m1, c]]);
            }
        }
    }
    for c in children {
        spacing_parts(c, spacing2, out);
    }
}

fn check_triangle(
    grid: &BallGrid<'_>,
    balls: &[Ball],
    t: [Point3; 3],
    min_size: f64,
    spacing: Option<f64>,
) -> Part {
    if grid.holds_triangle(t) {
        return Part::Whole;
    }
    let scale = t
        .iter()
        .flat_map(|p| p.iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let margin = corner_error(scale);
    let holds_part = |p: [Point3; 3]| {
        grid.near(p[0]).any(|b| {
            let r = b.radius - margin;
            r >= 0.0 && p.iter().all(|&c| geom::dist2(c, b.center) <= r * r)
        })
    };
    let gap = |x: Point3| {
        balls
            .iter()
            .map(|b| geom::dist2(x, b.center).sqrt() - b.radius)
            .fold(f64::INFINITY, f64::min)
            .max(0.0)
    };
    let mid = |p: Point3, q: Point3| [0, 1, 2].map(|k| 0.5 * (p[k] + q[k]));
    let mut stack = Vec::new();
    match spacing {
        Some(s) => spacing_parts(t, s * s, &mut stack),
        None => stack.push(t),
    }
    let mut parts = 0usize;
    let mut undecided = false;
    while let Some(p) = stack.pop() {
        parts += 1;
        if holds_part(p) {
            continue;
        }
        let centre = [0, 1, 2].map(|k| (p[0][k] + p[1][k] + p[2][k]) / 3.0);
        if let Some(&x) = [p[0], p[1], p[2], centre]
            .iter()
            .find(|&&x| !grid.covers(x))
        {
            return Part::Bare(gap(x));
        }
        let size = (0..3)
            .map(|k| geom::dist2(p[k], p[(k + 1) % 3]))
            .fold(0.0f64, f64::max)
            .sqrt();
        if size < min_size || parts + stack.len() + 4 > PARTS_PER_TRIANGLE {
            // Keep looking for a bare point elsewhere in the triangle.
            undecided = true;
            continue;
        }
        let (ab, bc, ca) = (mid(p[0], p[1]), mid(p[1], p[2]), mid(p[2], p[0]));
        stack.extend([[p[0], ab, ca], [ab, p[1], bc], [ca, bc, p[2]], [ab, bc, ca]]);
    }
    if undecided {
        Part::Undecided
    } else {
        Part::Split
    }
}

/// Checks that the balls cover every point of every triangle. With
/// `spacing` (the spacing a ball set was computed at), each triangle is
/// first cut as a mesh refined to that spacing is (see `--spacing`), so
/// that a surface cover of the refined mesh is certified part by part; any
/// part no ball holds is then split at its midpoints, as every triangle is
/// without `spacing`.
///
/// ```
/// use ballcover::certify::surface::check_surface;
/// use ballcover::geom::Ball;
/// let p = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]];
/// let t = [[0, 1, 2]];
/// // Two balls, each holding one half (split along x = y), neither the whole.
/// let two = [
///     Ball { center: [0.9, 0.1, 0.0], radius: 1.15 },
///     Ball { center: [0.1, 0.9, 0.0], radius: 1.15 },
/// ];
/// let c = check_surface(&p, &t, &two, None);
/// assert!(c.covered() && c.split == 1);
/// // Without the second, the far corners are bare.
/// let c = check_surface(&p, &t, &two[..1], None);
/// assert_eq!((c.uncovered, c.first_uncovered), (1, Some(0)));
/// assert!(c.largest_gap > 0.0);
/// ```
pub fn check_surface(
    positions: &[Point3],
    triangles: &[[u32; 3]],
    balls: &[Ball],
    spacing: Option<f64>,
) -> SurfaceCheck {
    let good: Vec<Ball> = balls
        .iter()
        .copied()
        .filter(|b| {
            b.radius >= 0.0 && b.radius.is_finite() && b.center.iter().all(|c| c.is_finite())
        })
        .collect();
    let grid = BallGrid::new(&good);
    let (lo, hi) = positions.iter().fold(
        ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
        |(lo, hi), p| {
            (
                [0, 1, 2].map(|k| lo[k].min(p[k])),
                [0, 1, 2].map(|k| hi[k].max(p[k])),
            )
        },
    );
    let min_size = SPLIT_RESOLUTION * geom::dist2(lo, hi).sqrt();
    let verdicts: Vec<Part> = triangles
        .par_iter()
        .map(|t| {
            check_triangle(
                &grid,
                &good,
                t.map(|i| positions[i as usize]),
                min_size,
                spacing,
            )
        })
        .collect();
    let mut c = SurfaceCheck {
        triangles: triangles.len(),
        ..SurfaceCheck::default()
    };
    for (t, v) in verdicts.iter().enumerate() {
        match v {
            Part::Whole => c.whole += 1,
            Part::Split => c.split += 1,
            Part::Bare(g) => {
                c.uncovered += 1;
                c.first_uncovered.get_or_insert(t);
                c.largest_gap = c.largest_gap.max(*g);
            }
            Part::Undecided => {
                c.undecided += 1;
                c.first_undecided.get_or_insert(t);
            }
        }
    }
    c
}
