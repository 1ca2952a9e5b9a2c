//! Tight, whole covers of coarse meshes (issue 22): surface sampling
//! (`--spacing`), the certified surface check, and shrinking the balls of
//! a surface cover to their share.

use ballcover::certify::surface::check_surface;
use ballcover::certify::verify::{verify_cover, VerifySettings};
use ballcover::geom::{Ball, Point3};
use ballcover::mesh::{self, ValidMesh};
use ballcover::settings::{CoverTarget, Spacing};
use ballcover::{pipeline, refine, sample, shapes, testdata, Settings};
use rand::{Rng, SeedableRng};

fn load(rel: &str) -> ValidMesh {
    let s = Settings::default();
    let m = mesh::load(&testdata::mesh_path(rel), None, &s).unwrap();
    ValidMesh::new(m, &s).unwrap()
}

/// The independent verdict on the mesh as given, cutting triangles by the
/// spacing the balls were computed at.
fn certified(v: &ValidMesh, a: &pipeline::Approximation) -> bool {
    let m = v.mesh();
    let verdict = verify_cover(
        &m.positions,
        &m.triangles,
        &a.balls,
        &VerifySettings {
            surface: true,
            inside: pipeline::inside_rule(v),
            spacing: a.report.sampling.spacing,
            ..VerifySettings::default()
        },
    );
    let c = verdict.surface_check.as_ref().unwrap();
    verdict.valid && c.covered() && c.triangles == m.triangles.len()
}

/// Coarse robot links at a sphere count: the surface is sampled (points
/// added, reported), every point of every input triangle is certified
/// covered, the count is met, and the certified protrusion is far below
/// the unsampled surface cover's.
#[test]
fn counted_surface_covers_of_robot_links_are_certified() {
    for rel in [
        "robots/panda_collision/link3.stl",
        "robots/panda_collision/finger.stl",
        "robots/ur5e_collision/wrist3.obj",
    ] {
        let v = load(rel);
        let s = Settings {
            target: CoverTarget::Surface,
            ..Settings::default()
        };
        let (a, search) = pipeline::approx_count(&v, &s, 8).unwrap();
        assert!(a.report.balls <= 8, "{rel}: {} balls", a.report.balls);
        assert!(search.steps.len() >= 2);
        let sm = &a.report.sampling;
        assert!(sm.added > 0 && sm.spacing.is_some(), "{rel}: {sm:?}");
        assert_eq!(a.report.points, sm.vertices + sm.added);
        assert_eq!(sm.vertices, v.mesh().positions.len());
        assert!(certified(&v, &a), "{rel}");
        // The same count without sampling: the balls wrap whole triangles.
        let coarse = Settings {
            spacing: Spacing::Off,
            ..s.clone()
        };
        let (b, _) = pipeline::approx_count(&v, &coarse, 8).unwrap();
        let (qa, qb) = (
            a.report.quality.as_ref().unwrap(),
            b.report.quality.as_ref().unwrap(),
        );
        assert!(
            qa.certified_protrusion.unwrap() < qb.certified_protrusion.unwrap(),
            "{rel}: sampled {} vs unsampled {}",
            qa.certified_protrusion.unwrap(),
            qb.certified_protrusion.unwrap()
        );
    }
}

/// Shrinking (centres fixed: no fitting) never adds or grows a ball, and
/// keeps the cover certified; the paper's radii (no shrinking) are pole
/// radius + offset.
#[test]
fn shrinking_keeps_the_cover_and_never_grows_a_ball() {
    let v = load("robots/panda_collision/hand.stl");
    let base = Settings {
        target: CoverTarget::Surface,
        offset: "6%".parse().unwrap(),
        fit: false,
        ..Settings::default()
    };
    let plain = pipeline::approx(
        &v,
        &Settings {
            shrink: false,
            ..base.clone()
        },
    )
    .unwrap();
    let shrunk = pipeline::approx(&v, &base).unwrap();
    assert!(plain.report.shrink.is_none() && plain.report.united.is_none());
    let k = shrunk.report.shrink.as_ref().unwrap();
    let u = shrunk.report.united.as_ref().unwrap();
    assert_eq!(plain.balls.len(), shrunk.balls.len() + u.dropped);
    assert_eq!(shrunk.report.balls, shrunk.balls.len());
    // The kept balls in order, each at its old centre and no larger.
    let mut old = plain.balls.iter();
    for s in &shrunk.balls {
        let p = old.find(|p| p.center == s.center).expect("an old centre");
        assert!(s.radius <= p.radius);
    }
    assert!(k.shrunk > 0 && k.radius_sum_after < k.radius_sum_before);
    assert!(u.radius_sum_after < u.radius_sum_before);
    assert!(certified(&v, &shrunk) && certified(&v, &plain));
}

/// Fitting and shrinking against the union, on robot links, a CAD part
/// and a refined cube (coplanar, cocircular points): the cover stays
/// certified on the mesh as given, every centre is an inner pole of the
/// cover's candidates, and the balls hold less outside the part than the
/// same cover's balls kept at their poles.
#[test]
fn fitted_balls_stay_certified_and_hold_less_outside() {
    let cube = ValidMesh::new(
        refine::split_long_edges(&shapes::cuboid([0.0; 3], [1.0, 2.0, 0.5]), 0.2),
        &Settings::default(),
    )
    .unwrap();
    let meshes = [
        (
            "robots/panda_collision/link1.stl",
            load("robots/panda_collision/link1.stl"),
            "4%",
        ),
        (
            "robots/ur5e_collision/forearm.obj",
            load("robots/ur5e_collision/forearm.obj"),
            "5%",
        ),
        (
            "cad/angle_block_g1.stl",
            load("cad/angle_block_g1.stl"),
            "4%",
        ),
        ("a refined box", cube, "10%"),
    ];
    for (name, v, offset) in meshes {
        let s = Settings {
            target: CoverTarget::Surface,
            offset: offset.parse().unwrap(),
            ..Settings::default()
        };
        let fitted = pipeline::approx(&v, &s).unwrap();
        let kept = pipeline::approx(
            &v,
            &Settings {
                fit: false,
                ..s.clone()
            },
        )
        .unwrap();
        assert!(certified(&v, &fitted), "{name}");
        let f = fitted.report.fit.as_ref().unwrap();
        assert!(f.cap_after <= f.cap_before, "{name}: {f:?}");
        assert!(fitted.balls.len() <= kept.balls.len(), "{name}");
        let (qf, qk) = (
            fitted.report.quality.as_ref().unwrap(),
            kept.report.quality.as_ref().unwrap(),
        );
        // Sampled volumes: a little room for the sampling's noise.
        assert!(
            qf.excess_volume <= qk.excess_volume * 1.02,
            "{name}: fitted {} vs kept {}",
            qf.excess_volume,
            qk.excess_volume
        );
        // Every centre is an inner pole of the candidates at this offset.
        let (work, _) = sample::sample(&v, &s, fitted.report.eps).unwrap();
        let c = ballcover::candidates::candidates(&work, &s).unwrap();
        for b in &fitted.balls {
            assert!(
                c.balls.iter().any(|p| p.center == b.center),
                "{name}: a centre that is no pole"
            );
        }
    }
}

/// Vertex covers keep the paper's problem: no sampling by default.
#[test]
fn vertex_covers_are_not_sampled_by_default() {
    let v = load("robots/panda_collision/link1.stl");
    let a = pipeline::approx(&v, &Settings::default()).unwrap();
    assert_eq!(a.report.sampling.spacing, None);
    assert_eq!(a.report.points, v.mesh().positions.len());
    // Asked for, it samples, and the vertices of the input stay covered.
    let s = Settings {
        spacing: "3%".parse().unwrap(),
        ..Settings::default()
    };
    let b = pipeline::approx(&v, &s).unwrap();
    assert!(b.report.sampling.added > 0);
    assert!(
        b.report.quality.as_ref().unwrap().surface_coverage
            >= a.report.quality.as_ref().unwrap().surface_coverage
    );
}

/// A spacing that would pass the point limit is refused up front with the
/// spacing that fits; the automatic spacing grows instead (reported).
#[test]
fn too_fine_a_spacing_is_refused_and_auto_grows() {
    let v = load("robots/panda_collision/link1.stl");
    let s = Settings {
        spacing: "0.001%".parse().unwrap(),
        ..Settings::default()
    };
    let e = pipeline::approx(&v, &s).unwrap_err().to_string();
    assert!(
        e.contains("max_sample_points") && e.contains("or more fits"),
        "{e}"
    );
    let mut tiny = Settings {
        target: CoverTarget::Surface,
        offset: "0.01%".parse().unwrap(),
        ..Settings::default()
    };
    tiny.limits.auto_sample_points = 2_000;
    let (fine, sm) = sample::sample(&v, &tiny, 0.0001 * v.report().bbox_longest_edge).unwrap();
    assert!(sm.coarsened);
    let n = fine.mesh().positions.len() as u64;
    assert!(n < 4 * tiny.limits.auto_sample_points, "{n} points");
}

/// The count the limits use is the real count on closed meshes (Euler's
/// formula), on real meshes and spacings.
#[test]
fn the_point_count_is_exact_on_closed_meshes() {
    for rel in [
        "robots/panda_collision/link0.stl",
        "robots/ur5e_collision/forearm.obj",
        "cad/angle_block_g1.stl",
    ] {
        let v = load(rel);
        for pct in [2.0, 5.0] {
            let s = pct / 100.0 * v.report().bbox_longest_edge;
            let est = sample::estimate_points(&v, s, u64::MAX);
            let real = refine::split_long_edges(v.mesh(), s).positions.len() as u64;
            assert_eq!(est, real, "{rel} at {pct}%");
            // Stopped early, it says only that the limit is passed.
            assert!(sample::estimate_points(&v, s, real / 2) > real / 2);
        }
    }
}

fn random_triangle(rng: &mut impl Rng) -> [Point3; 3] {
    [0, 1, 2].map(|_| [0, 1, 2].map(|_| rng.gen_range(-1.0..1.0)))
}

/// Differential against dense sampling: a triangle certified covered has
/// every sample point in some ball; one found bare has a witness outside
/// every ball at the reported gap.
#[test]
fn surface_check_agrees_with_dense_sampling() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
    let (mut covered, mut bare) = (0, 0);
    for round in 0..300 {
        let t = random_triangle(&mut rng);
        let balls: Vec<Ball> = (0..rng.gen_range(1..12))
            .map(|_| {
                let (u, w) = (rng.r#gen::<f64>(), rng.r#gen::<f64>());
                let (u, w) = if u + w > 1.0 {
                    (1.0 - u, 1.0 - w)
                } else {
                    (u, w)
                };
                Ball {
                    center: [0, 1, 2].map(|k| {
                        t[0][k]
                            + u * (t[1][k] - t[0][k])
                            + w * (t[2][k] - t[0][k])
                            + rng.gen_range(-0.1..0.1)
                    }),
                    radius: rng.gen_range(0.2..1.2),
                }
            })
            .collect();
        let c = check_surface(&t, &[[0, 1, 2]], &balls, None);
        let inside = |x: Point3| balls.iter().any(|b| b.contains(x));
        let samples = (0..4000).map(|_| {
            let (u, w) = (rng.r#gen::<f64>(), rng.r#gen::<f64>());
            let (u, w) = if u + w > 1.0 {
                (1.0 - u, 1.0 - w)
            } else {
                (u, w)
            };
            [0, 1, 2].map(|k| t[0][k] + u * (t[1][k] - t[0][k]) + w * (t[2][k] - t[0][k]))
        });
        if c.covered() {
            covered += 1;
            for x in samples {
                assert!(
                    inside(x),
                    "round {round}: certified, but {x:?} is in no ball"
                );
            }
        } else if c.uncovered == 1 {
            bare += 1;
            assert!(c.largest_gap > 0.0, "round {round}");
        }
    }
    assert!(covered > 30 && bare > 30, "covered {covered}, bare {bare}");
}

/// Cutting by the spacing reproduces the refined mesh's triangles: balls
/// that each hold one refined triangle (and nothing of its neighbours)
/// certify the input triangle part by part, which midpoint splitting
/// alone could not.
#[test]
fn surface_check_cuts_like_the_refinement() {
    let cube = shapes::cuboid([0.0; 3], [1.0, 0.3, 0.2]);
    let spacing = 0.17;
    let fine = refine::split_long_edges(&cube, spacing);
    let balls: Vec<Ball> = fine
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| fine.positions[i as usize]);
            let centre = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
            let mut ball = Ball::around(centre, [a, b, c].into_iter());
            ball.radius *= 1.0 + 1e-9;
            ball
        })
        .collect();
    let with = check_surface(&cube.positions, &cube.triangles, &balls, Some(spacing));
    assert!(with.covered(), "{with:?}");
    assert_eq!(with.split, cube.triangles.len());
    // A coarser guess cuts differently, and the check says it could not
    // tell (or finds no cover), never that the surface is covered wrongly.
    let balls_shrunk: Vec<Ball> = balls
        .iter()
        .map(|b| Ball {
            center: b.center,
            radius: b.radius * 0.999,
        })
        .collect();
    let without = check_surface(
        &cube.positions,
        &cube.triangles,
        &balls_shrunk,
        Some(spacing),
    );
    assert!(!without.covered());
    assert!(without.uncovered > 0);
}

/// Regression (`broken/not_convex.obj` at 1% with `--cover surface`:
/// "points 9703 and 10984 coincide", exit 2): where a mesh crosses itself,
/// two split edges can share a midpoint, and Delaunay refuses coincident
/// points. The sampling welds them; the cover is certified on the mesh as
/// given.
#[test]
fn crossing_edges_give_one_sample_point_at_their_shared_midpoint() {
    // A cube whose top face is triangulated both ways: its diagonals 4-7
    // and 5-6 cross at their midpoints.
    let mut m = shapes::cuboid([0.0; 3], [1.0; 3]);
    m.triangles.extend([[4, 5, 6], [5, 7, 6]]);
    let shared = testdata::mesh_path("broken/not_convex.obj");
    let s0 = Settings::default();
    let not_convex = mesh::load(&shared, None, &s0).unwrap();
    for (name, m, offset) in [("doubled top", m, "10%"), ("not_convex", not_convex, "1%")] {
        let s = Settings {
            offset: offset.parse().unwrap(),
            target: CoverTarget::Surface,
            ..Settings::default()
        };
        let v = ValidMesh::new(m, &s).unwrap();
        let eps = s.offset.length(v.report().bbox_longest_edge);
        let (fine, sampling) = sample::sample(&v, &s, eps).unwrap();
        let p = &fine.mesh().positions;
        let distinct: std::collections::HashSet<[u64; 3]> =
            p.iter().map(|q| q.map(|c| (c + 0.0).to_bits())).collect();
        assert_eq!(distinct.len(), p.len(), "{name}: coincident sample points");
        assert_eq!(p.len(), sampling.vertices + sampling.added, "{name}");
        let a = pipeline::approx(&v, &s).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(certified(&v, &a), "{name}: not certified");
    }
}

/// Regression (`broken/soup.stl` with `--cover surface`: over 20 minutes at
/// 1%): the winding number of the sampled mesh was built on the refined
/// triangles, whose caps over the holes follow every added boundary vertex.
/// A sampled mesh now decides inside on the mesh it refines (the same
/// surface, so the same solid, and the one the final check certifies
/// against): every pole's centre has a brute-force winding number of at
/// least 1/2 on the accepted coarse triangles.
#[test]
fn a_sampled_open_mesh_decides_inside_on_its_coarse_triangles() {
    use ballcover::certify::inside::{winding_brute_force, InsideOracle};
    for rel in ["broken/soup.stl", "broken/teapot_open.stl"] {
        let s = Settings {
            offset: "3%".parse().unwrap(),
            target: CoverTarget::Surface,
            ..Settings::default()
        };
        let v = load(rel);
        let eps = s.offset.length(v.report().bbox_longest_edge);
        let (fine, sampling) = sample::sample(&v, &s, eps).unwrap();
        assert!(sampling.added > 0, "{rel}");
        assert_eq!(fine.solid_mesh().triangles, v.mesh().triangles, "{rel}");
        assert!(fine.mesh().triangles.len() > v.mesh().triangles.len());
        let c = ballcover::candidates::candidates(&fine, &s).unwrap();
        assert!(!c.balls.is_empty());
        let m = v.mesh();
        let oracle = InsideOracle::new(&m.positions, &m.triangles);
        let near = s.tolerances.on_surface_relative * oracle.diagonal();
        for b in c.balls.iter().step_by(7) {
            if oracle.distance(b.center) <= near {
                continue;
            }
            let w = winding_brute_force(&m.positions, &m.triangles, b.center);
            assert!(w >= 0.5 - 1e-9, "{rel}: a pole at winding number {w}");
        }
    }
}

/// Regression: a mesh with more vertices than `limits.auto_sample_points`
/// got no sampling at all, so the pole balls saw through its long
/// triangles (the closed bunny's patched bottom: max protrusion 2.5 times
/// the offset at 3%). The limit counts the points added.
#[test]
fn auto_spacing_samples_a_mesh_with_more_vertices_than_its_limit() {
    let v = load("robots/panda_collision/link1.stl");
    let vertices = v.mesh().positions.len() as u64;
    let mut s = Settings {
        target: CoverTarget::Surface,
        offset: "1%".parse().unwrap(),
        ..Settings::default()
    };
    s.limits.auto_sample_points = vertices / 2;
    let eps = 0.01 * v.report().bbox_longest_edge;
    let (fine, sm) = sample::sample(&v, &s, eps).unwrap();
    assert!(sm.coarsened && sm.added > 0, "{sm:?}");
    assert!(sm.added as u64 <= s.limits.auto_sample_points, "{sm:?}");
    assert_eq!(fine.mesh().positions.len(), sm.vertices + sm.added);
}

/// Regression: fitting moved a ball to a pole whose radius came from a
/// farthest-corner scan stopped early, and the final check refused the
/// cover (2 triangles bare, gap 0.10) on this CAD part at 3%.
#[test]
fn fitting_a_cad_tray_keeps_every_triangle() {
    let v = load("cad/1002_tray_bottom_g23.stl");
    let s = Settings {
        target: CoverTarget::Surface,
        offset: "3%".parse().unwrap(),
        ..Settings::default()
    };
    let a = pipeline::approx(&v, &s).unwrap();
    assert!(a.report.fit.is_some());
    assert!(certified(&v, &a));
}
