//! Candidate balls (inner poles): on every closed mesh of the data folder
//! every centre is inside by the independent oracle and every point lies on
//! its own ball; poles sit where geometry puts them; labels agree with the
//! oracle and Lemma 1's candidates suffice; results are deterministic.

use ballcover::candidates::{candidates, Candidates};
use ballcover::certify::inside::{InsideOracle, Verdict};
use ballcover::geom;
use ballcover::mesh::{self, ValidMesh};
use ballcover::{shapes, testdata, Settings};

fn valid(rel: &str) -> ValidMesh {
    let s = Settings::default();
    ValidMesh::new(mesh::load(&testdata::mesh_path(rel), None, &s).unwrap(), &s).unwrap()
}

/// Every closed mesh of the data folder (those that pass `check`).
fn closed_meshes() -> Vec<(String, ValidMesh)> {
    let out = testdata::closed_meshes();
    assert!(
        out.len() >= 38,
        "expected the shared closed meshes, found {}",
        out.len()
    );
    out
}

/// The properties every candidate set must have.
fn assert_sound(name: &str, v: &ValidMesh, c: &Candidates) {
    let m = v.mesh();
    let oracle = InsideOracle::new(&m.positions, &m.triangles);
    assert_eq!(c.ball_of_point.len(), m.positions.len(), "{name}");
    for (b, ball) in c.balls.iter().enumerate() {
        assert!(
            (ball.radius - c.pole_radius[b] - c.stats.eps).abs() <= 1e-12 * ball.radius.max(1.0),
            "{name}"
        );
        if c.zero_radius[b] {
            continue;
        }
        assert_eq!(
            oracle.classify(ball.center),
            Verdict::Inside,
            "{name}: ball {b} centre {:?} is not inside",
            ball.center
        );
        for &g in c.generators_of(b) {
            let d = geom::dist2(ball.center, m.positions[g as usize]).sqrt();
            assert!(
                d <= c.pole_radius[b],
                "{name}: generator {g} outside ball {b}"
            );
            // Slivers (nearly flat tetrahedra of CAD meshes) have circumcentres
            // accurate to about 1e-9 of their radius, not to the last bit.
            assert!(
                d >= c.pole_radius[b] * (1.0 - 1e-6),
                "{name}: generator {g} not on the sphere of ball {b}: {d} vs {} (centre {:?})",
                c.pole_radius[b],
                ball.center
            );
        }
    }
    for (p, &b) in c.ball_of_point.iter().enumerate() {
        assert!(
            c.generators_of(b as usize).contains(&(p as u32)),
            "{name}: point {p} is not on its own ball"
        );
    }
    assert_eq!(c.stats.candidates, c.balls.len());
    assert_eq!(
        c.stats.poleless_points,
        c.zero_radius.iter().filter(|&&z| z).count()
    );
}

#[test]
fn every_closed_mesh_has_inside_centres_and_points_on_their_balls() {
    let s = Settings::default();
    let mut lines = Vec::new();
    for (name, v) in closed_meshes() {
        let c = candidates(&v, &s).unwrap();
        assert_sound(&name, &v, &c);
        lines.push(format!(
            "{name}: {} points, {} Voronoi vertices, {} labelled, {} candidates, {} without pole",
            c.stats.points,
            c.stats.voronoi_vertices,
            c.stats.labelled_vertices,
            c.stats.candidates,
            c.stats.poleless_points
        ));
    }
    eprintln!("{}", lines.join("\n"));
}

#[test]
fn labels_agree_with_the_oracle_and_lemma_1_suffices() {
    let s = Settings {
        check_labels: true,
        ..Settings::default()
    };
    for rel in [
        "organic/bunny_closed_3485v.off",
        "genus/3holes_g3.off",
        "genus/fertility_g4.off",
        "cad/fandisk_7229v.off",
        "cad/featuretype_g9.stl",
        "thin/airplane_5400v.obj",
        "robots/panda_visual/link2.obj",
    ] {
        let v = valid(rel);
        let c = candidates(&v, &s).unwrap();
        let ch = c.stats.label_check.clone().unwrap();
        assert!(ch.compared > c.stats.voronoi_vertices / 2, "{rel}: {ch:?}");
        assert_eq!(ch.inside_but_oracle_outside, 0, "{rel}: {ch:?}");
        assert_eq!(ch.disagreements, ch.near_self_intersection, "{rel}: {ch:?}");
        assert_eq!(ch.search_mismatches, 0, "{rel}: {ch:?}");
    }
}

#[test]
fn sphere_poles_are_near_the_centre() {
    let s = Settings::default();
    let v = ValidMesh::new(shapes::icosphere(1.0, 3), &s).unwrap();
    let c = candidates(&v, &s).unwrap();
    assert_sound("icosphere", &v, &c);
    assert_eq!(c.stats.poleless_points, 0);
    for (i, b) in c.balls.iter().enumerate() {
        assert!(geom::norm(b.center) < 0.1, "{b:?}");
        assert!(
            (c.pole_radius[i] - 1.0).abs() < 0.1,
            "ball {i}: {}",
            c.pole_radius[i]
        );
    }
}

#[test]
fn box_poles_lie_on_the_medial_axis() {
    // A 4 x 2 x 2 box of unit cubes: its medial axis is the segment
    // y = z = 1, 1 <= x <= 3, and the planes bisecting the corners.
    let s = Settings::default();
    let v = ValidMesh::new(shapes::voxels([4, 2, 2], |_, _, _| true), &s).unwrap();
    let c = candidates(&v, &s).unwrap();
    assert_sound("box", &v, &c);
    for (b, ball) in c.balls.iter().enumerate() {
        let [x, y, z] = ball.center;
        // Distances to the six faces; on the medial axis the two smallest are equal.
        let mut d = [x, 4.0 - x, y, 2.0 - y, z, 2.0 - z];
        d.sort_by(f64::total_cmp);
        assert!(
            (d[0] - d[1]).abs() < 1e-9,
            "ball {b} at {:?} is off the medial axis",
            ball.center
        );
        // The pole ball passes through its generating points (the vertices
        // of its Delaunay tetrahedron), and no vertex lies inside it: an
        // empty ball through surface points, so at least as large as the
        // largest ball inside the box at that centre.
        let pos = &v.mesh().positions;
        let r = c.pole_radius[b];
        for &g in c.generators_of(b) {
            let dg = geom::dist2(ball.center, pos[g as usize]).sqrt();
            assert!(
                (dg - r).abs() < 1e-9,
                "ball {b}: generator {g} at {dg}, radius {r}"
            );
        }
        for (i, &p) in pos.iter().enumerate() {
            assert!(
                geom::dist2(ball.center, p).sqrt() >= r - 1e-9,
                "ball {b}: vertex {i} inside its pole ball"
            );
        }
        assert!(r >= d[0] - 1e-9, "ball {b}: radius {r} below {}", d[0]);
    }
}

#[test]
fn meshes_with_tunnels() {
    let s = Settings::default();
    for rel in [
        "genus/torus_576v.ply",
        "genus/fertility_g4.off",
        "genus/3holes_g3.off",
        "thin/tube_60v.obj",
    ] {
        let v = valid(rel);
        let c = candidates(&v, &s).unwrap();
        assert_sound(rel, &v, &c);
        assert!(
            c.stats.poleless_points * 20 < c.stats.points,
            "{rel}: too many points without a pole"
        );
    }
}

#[test]
fn deterministic_across_runs_and_thread_counts() {
    let v = valid("organic/bunny_closed_3485v.off");
    let s = Settings::default();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let c = pool.install(|| candidates(&v, &s).unwrap());
        (
            c.balls,
            c.generators,
            c.stats.labels,
            c.stats.labelled_vertices,
        )
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(2));
}

#[test]
fn offset_grows_every_radius() {
    let v = valid("organic/bunny_closed_453v.obj");
    let eps_abs = Settings {
        offset: "0.002".parse().unwrap(),
        ..Settings::default()
    };
    let c = candidates(&v, &eps_abs).unwrap();
    assert_eq!(c.stats.eps, 0.002);
    for (b, ball) in c.balls.iter().enumerate() {
        assert_eq!(ball.radius, c.pole_radius[b] + 0.002);
    }
    let pct = Settings {
        offset: "3%".parse().unwrap(),
        ..Settings::default()
    };
    let c3 = candidates(&v, &pct).unwrap();
    assert!((c3.stats.eps - 0.03 * v.report().bbox_longest_edge).abs() < 1e-15);
    assert_eq!(
        c3.balls.len(),
        c.balls.len(),
        "the offset does not change the poles"
    );
}

/// Regression: nearly flat tetrahedra of exactly symmetric meshes (a torus
/// of revolution, the demo's knot tube) had floating-point circumcentres
/// wrong in every digit, so their Delaunay balls were not empty, Lemma 1
/// missed crossing triangles, and poles were labelled inside while outside.
/// Circumcentres are now checked and recomputed exactly when needed.
#[test]
fn regression_sliver_circumcentres_of_generated_shapes() {
    let s = Settings {
        check_labels: true,
        ..Settings::default()
    };
    for (name, m) in [
        ("torus", shapes::torus(2.0, 0.5, 60, 16)),
        ("demo knot", shapes::demo_shape()),
        ("fine knot", shapes::torus_knot_tube(2, 3, 0.4, 400, 24)),
        ("box", shapes::voxels([5, 3, 2], |_, _, _| true)),
    ] {
        let v = ValidMesh::new(m, &s).unwrap();
        let c = candidates(&v, &s).unwrap();
        assert_sound(name, &v, &c);
        let ch = c.stats.label_check.clone().unwrap();
        assert_eq!(ch.disagreements, 0, "{name}: {ch:?}");
        assert_eq!(ch.search_mismatches, 0, "{name}: {ch:?}");
    }
}

/// The independent cross-check on every closed mesh of the data folder:
/// every Voronoi vertex farther than 1e-9 of the box diagonal from the
/// surface gets the oracle's label, except next to triangles that cross
/// other triangles (the dragon has some), where inside is ill-defined and
/// the labeller only ever errs towards outside. The pole search's labels
/// equal every vertex's own: this caught free-edge components carrying a
/// label to tets next to the dragon's self-intersections (5 mismatches),
/// which now join no component.
#[test]
fn every_closed_mesh_labels_agree_with_the_oracle() {
    let s = Settings {
        check_labels: true,
        ..Settings::default()
    };
    let mut lines = Vec::new();
    for (name, v) in closed_meshes() {
        let c = candidates(&v, &s).unwrap();
        let ch = c.stats.label_check.clone().unwrap();
        assert_eq!(ch.inside_but_oracle_outside, 0, "{name}: {ch:?}");
        assert_eq!(
            ch.disagreements, ch.near_self_intersection,
            "{name}: {ch:?}"
        );
        assert_eq!(ch.search_mismatches, 0, "{name}: {ch:?}");
        lines.push(format!(
            "{name}: {} compared, {} near the surface, {} undecided, {} disagreements (all next to self-intersections)",
            ch.compared, ch.near_surface, ch.undecided, ch.disagreements
        ));
    }
    eprintln!("{}", lines.join("\n"));
}
