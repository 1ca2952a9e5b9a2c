//! The independent verdict on a set of balls against a mesh: every vertex
//! covered, every centre inside (or on the surface), every ball finite, and
//! with the surface target every triangle inside one ball. Shared by the
//! pipeline's last check (no ball is returned that fails it), `ballcover
//! verify` and the library.
//!
//! Nothing here comes from the pipeline: coverage uses its own uniform grid
//! over the balls (exact in the same sense as the brute force of
//! [`super::coverage`]: a point is covered when its squared distance to a
//! centre is at most the squared radius), centres go to the ray-parity (or
//! winding-number) [`InsideOracle`].

use super::ballgrid::BallGrid;
use super::inside::{InsideOracle, InsideRule, Verdict};
use super::surface::{check_surface, SurfaceCheck};
use crate::geom::{self, Ball, Point3};
use rayon::prelude::*;

/// What to check.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct VerifySettings {
    /// A centre within this fraction of the mesh's bounding-box diagonal
    /// from the surface counts as on it, and so as allowed: the
    /// radius-zero ball of a point without a pole is centred on its vertex,
    /// a surface-cover ball of a lone triangle on that triangle. The
    /// pipeline passes `Tolerances::on_surface_relative`.
    pub on_surface_relative: f64,
    /// Check that every triangle lies in one ball (by its corners), not
    /// only every vertex.
    pub surface: bool,
    /// A ball with a larger radius fails. The pipeline's balls never exceed
    /// the box diagonal plus the offset (a pole ball before the offset is
    /// empty of sample points, so no larger than the diagonal); `None`
    /// checks no radius.
    pub max_radius: Option<f64>,
    /// Which solid the centres must be in: the parity of a closed surface,
    /// or the winding number's (a mesh the pipeline took by the winding
    /// number).
    pub inside: InsideRule,
    /// With `surface`: the spacing the balls were computed at (`--spacing`),
    /// so that the surface check cuts each triangle as the refined mesh did
    /// ([`check_surface`]); `None` for balls of the mesh as it is.
    #[serde(default)]
    pub spacing: Option<f64>,
}

impl Default for VerifySettings {
    fn default() -> Self {
        VerifySettings {
            on_surface_relative: 1e-9,
            surface: false,
            max_radius: None,
            inside: InsideRule::Parity,
            spacing: None,
        }
    }
}

/// The verdict, with the first offender of each kind.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CoverVerdict {
    /// Balls checked (`ball_count` in JSON, where `balls` is a list).
    #[serde(rename = "ball_count")]
    pub balls: usize,
    /// Mesh vertices.
    pub vertices: usize,
    /// Vertices inside no ball.
    pub uncovered_vertices: usize,
    /// The first uncovered vertex.
    pub first_uncovered_vertex: Option<usize>,
    /// Over all vertices, the largest distance beyond the nearest ball's
    /// sphere (`<= 0`: every vertex covered; for covered vertices, among the
    /// balls near them); infinite without balls.
    pub worst_margin: f64,
    /// Balls whose centre or radius is not a finite number (radius >= 0).
    pub not_finite: usize,
    /// The first of those.
    pub first_not_finite: Option<usize>,
    /// Balls centred outside the mesh (and not on its surface).
    pub centres_outside: usize,
    /// The first of those.
    pub first_centre_outside: Option<usize>,
    /// Balls whose centre the oracle could not decide (every ray nearly
    /// degenerate): not verified either way, so counted as failures.
    pub centres_undecided: usize,
    /// Balls above `max_radius`.
    pub oversized: usize,
    /// The first of those.
    pub first_oversized: Option<usize>,
    /// With `surface`: triangles not certified covered (a point in no
    /// ball, or undecided; see `surface_check`).
    pub uncovered_triangles: Option<usize>,
    /// The first of those.
    pub first_uncovered_triangle: Option<usize>,
    /// With `surface`: the whole surface check (triangles held whole, held
    /// after splitting, bare, undecided, the largest gap found).
    pub surface_check: Option<SurfaceCheck>,
    /// Everything holds.
    pub valid: bool,
}

impl CoverVerdict {
    /// What failed, in words, or `None` when the balls are valid.
    pub fn failure(&self) -> Option<String> {
        let mut why = Vec::new();
        if let Some(b) = self.first_not_finite {
            why.push(format!(
                "{} balls are not finite (first: ball {b})",
                self.not_finite
            ));
        }
        if let Some(v) = self.first_uncovered_vertex {
            why.push(format!(
                "{} of {} vertices are in no ball (first: vertex {v}, {:.3e} beyond the nearest sphere)",
                self.uncovered_vertices, self.vertices, self.worst_margin
            ));
        }
        if let Some(b) = self.first_centre_outside {
            why.push(format!(
                "{} balls are centred outside the mesh (first: ball {b})",
                self.centres_outside
            ));
        }
        if self.centres_undecided > 0 {
            why.push(format!(
                "{} centres could not be decided inside or outside",
                self.centres_undecided
            ));
        }
        if let Some(b) = self.first_oversized {
            why.push(format!(
                "{} balls have a radius above the bounding-box diagonal plus the offset (first: ball {b})",
                self.oversized
            ));
        }
        if let Some(c) = &self.surface_check {
            if let Some(t) = c.first_uncovered {
                why.push(format!(
                    "{} triangles have points in no ball (first: triangle {t}; largest gap found {:.3e})",
                    c.uncovered, c.largest_gap
                ));
            }
            if let Some(t) = c.first_undecided {
                why.push(format!(
                    "{} triangles could not be certified covered: no ball holds their parts down to \
                     a millionth of the mesh size (first: triangle {t})",
                    c.undecided
                ));
            }
        }
        (!why.is_empty()).then(|| why.join("; "))
    }
}

/// Checks `balls` against the mesh `positions`, `triangles`.
///
/// ```
/// use ballcover::certify::verify::{verify_cover, VerifySettings};
/// use ballcover::geom::Ball;
/// let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
/// let s = VerifySettings::default();
/// let whole = [Ball { center: [0.5; 3], radius: 0.9 }];
/// assert!(verify_cover(&cube.positions, &cube.triangles, &whole, &s).valid);
/// let outside = [Ball { center: [2.0, 0.5, 0.5], radius: 3.0 }];
/// let v = verify_cover(&cube.positions, &cube.triangles, &outside, &s);
/// assert_eq!((v.valid, v.first_centre_outside), (false, Some(0)));
/// ```
pub fn verify_cover(
    positions: &[Point3],
    triangles: &[[u32; 3]],
    balls: &[Ball],
    settings: &VerifySettings,
) -> CoverVerdict {
    let oracle = InsideOracle::with_rule(positions, triangles, settings.inside);
    verify_cover_with(&oracle, positions, triangles, balls, settings)
}

/// [`verify_cover`] with an oracle already built over the same triangles
/// (the pipeline builds one for the check and the metrics). It decides
/// centres by the oracle's rule, which must be `settings.inside`.
///
/// ```
/// use ballcover::certify::inside::InsideOracle;
/// use ballcover::certify::verify::{verify_cover_with, VerifySettings};
/// use ballcover::geom::Ball;
/// let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
/// let s = VerifySettings::default();
/// let oracle = InsideOracle::with_rule(&cube.positions, &cube.triangles, s.inside);
/// let whole = [Ball { center: [0.5; 3], radius: 0.9 }];
/// assert!(verify_cover_with(&oracle, &cube.positions, &cube.triangles, &whole, &s).valid);
/// ```
pub fn verify_cover_with(
    oracle: &InsideOracle,
    positions: &[Point3],
    triangles: &[[u32; 3]],
    balls: &[Ball],
    settings: &VerifySettings,
) -> CoverVerdict {
    assert_eq!(
        oracle.rule(),
        settings.inside,
        "verify_cover_with: the oracle's rule is not the settings' rule"
    );
    let finite = |b: &Ball| {
        b.radius >= 0.0 && b.radius.is_finite() && b.center.iter().all(|c| c.is_finite())
    };
    let not_finite: Vec<usize> = (0..balls.len()).filter(|&i| !finite(&balls[i])).collect();
    let good: Vec<Ball> = balls.iter().copied().filter(finite).collect();
    let grid = BallGrid::new(&good);
    let covered: Vec<bool> = positions.par_iter().map(|&p| grid.covers(p)).collect();
    let uncovered: Vec<usize> = (0..positions.len()).filter(|&i| !covered[i]).collect();
    // The margin of the worst point: over every ball for the (few)
    // uncovered points, else over the covered ones' grid neighbours.
    let beyond = |p: Point3, among: &mut dyn Iterator<Item = &Ball>| {
        among
            .map(|b| geom::dist2(p, b.center).sqrt() - b.radius)
            .fold(f64::INFINITY, f64::min)
    };
    let worst_margin = if uncovered.is_empty() {
        positions
            .par_iter()
            .map(|&p| beyond(p, &mut grid.near(p)).min(0.0))
            .reduce(|| f64::NEG_INFINITY, f64::max)
    } else {
        uncovered
            .par_iter()
            .map(|&i| beyond(positions[i], &mut good.iter()))
            .reduce(|| f64::NEG_INFINITY, f64::max)
    };

    let near = settings.on_surface_relative * oracle.diagonal();
    let verdicts: Vec<Option<Verdict>> = balls
        .par_iter()
        .map(|b| {
            (finite(b) && oracle.distance_within(b.center, near).is_none())
                .then(|| oracle.classify(b.center))
        })
        .collect();
    let outside: Vec<usize> = (0..balls.len())
        .filter(|&i| verdicts[i] == Some(Verdict::Outside))
        .collect();
    let undecided = verdicts
        .iter()
        .filter(|v| **v == Some(Verdict::Undecided))
        .count();
    let oversized: Vec<usize> = match settings.max_radius {
        Some(r) => (0..balls.len()).filter(|&i| balls[i].radius > r).collect(),
        None => Vec::new(),
    };
    let surface_check = settings
        .surface
        .then(|| check_surface(positions, triangles, &good, settings.spacing));
    let uncovered_triangles = surface_check.as_ref().map(|c| c.uncovered + c.undecided);
    let first_uncovered_triangle =
        surface_check
            .as_ref()
            .and_then(|c| match (c.first_uncovered, c.first_undecided) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            });
    let valid = not_finite.is_empty()
        && uncovered.is_empty()
        && outside.is_empty()
        && undecided == 0
        && oversized.is_empty()
        && uncovered_triangles.is_none_or(|n| n == 0);
    CoverVerdict {
        balls: balls.len(),
        vertices: positions.len(),
        uncovered_vertices: uncovered.len(),
        first_uncovered_vertex: uncovered.first().copied(),
        worst_margin: if positions.is_empty() {
            0.0
        } else {
            worst_margin
        },
        not_finite: not_finite.len(),
        first_not_finite: not_finite.first().copied(),
        centres_outside: outside.len(),
        first_centre_outside: outside.first().copied(),
        centres_undecided: undecided,
        oversized: oversized.len(),
        first_oversized: oversized.first().copied(),
        uncovered_triangles,
        first_uncovered_triangle,
        surface_check,
        valid,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The grid finds exactly the points the brute force finds, on balls
    /// of mixed sizes (some large enough to go to the big list).
    #[test]
    fn grid_coverage_is_the_brute_force_coverage() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
        for round in 0..20 {
            let balls: Vec<Ball> = (0..rng.gen_range(1..300))
                .map(|_| Ball {
                    center: [rng.r#gen(), rng.r#gen(), rng.r#gen()],
                    radius: if rng.gen_bool(0.05) {
                        rng.gen_range(0.3..2.0)
                    } else {
                        rng.gen_range(0.0..0.08)
                    },
                })
                .collect();
            let grid = BallGrid::new(&balls);
            for _ in 0..2000 {
                let p: Point3 = [0, 1, 2].map(|_| rng.gen_range(-0.2..1.2));
                let brute = balls.iter().any(|b| b.contains(p));
                assert_eq!(grid.covers(p), brute, "round {round}, point {p:?}");
                let tri = [p, [p[0] + 0.01, p[1], p[2]], [p[0], p[1] + 0.01, p[2]]];
                let brute = balls.iter().any(|b| tri.iter().all(|&c| b.contains(c)));
                assert_eq!(grid.holds_triangle(tri), brute);
            }
        }
    }

    #[test]
    fn every_failure_is_named() {
        let cube = crate::shapes::cuboid([0.0; 3], [1.0; 3]);
        let (p, t) = (&cube.positions, &cube.triangles);
        let s = VerifySettings {
            surface: true,
            max_radius: Some(1.0),
            ..VerifySettings::default()
        };
        let at_corner = |i: usize| Ball {
            center: p[i],
            radius: 0.1,
        };
        let corners: Vec<Ball> = (0..8).map(at_corner).collect();
        let v = verify_cover(p, t, &corners, &s);
        // On the surface, every vertex covered, but no triangle in one ball.
        assert_eq!((v.centres_outside, v.uncovered_vertices), (0, 0));
        assert_eq!(v.uncovered_triangles, Some(12));
        assert!(!v.valid && v.failure().unwrap().contains("12 triangles"));
        let nan = [Ball {
            center: [f64::NAN, 0.0, 0.0],
            radius: 1.0,
        }];
        let v = verify_cover(p, t, &nan, &s);
        assert_eq!((v.first_not_finite, v.uncovered_vertices), (Some(0), 8));
        let huge = [Ball {
            center: [0.5; 3],
            radius: 1e16,
        }];
        let v = verify_cover(p, t, &huge, &s);
        assert_eq!((v.first_oversized, v.uncovered_vertices), (Some(0), 0));
        assert!(v.failure().unwrap().contains("radius"));
        let empty = verify_cover(p, t, &[], &VerifySettings::default());
        assert_eq!((empty.uncovered_vertices, empty.valid), (8, false));
    }
}
