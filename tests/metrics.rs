//! The quality metrics (issue 22, first step): the certified protrusion
//! bound holds against the sampled protrusion, and a vertex cover that
//! leaves the surface bare says so.

use ballcover::mesh::{self, ValidMesh};
use ballcover::settings::CoverTarget;
use ballcover::{pipeline, testdata, Settings};

#[test]
fn certified_protrusion_bounds_the_sampled_one() {
    let mut seen = 0;
    for rel in [
        "organic/bunny_closed_3485v.off",
        "robots/ur5e_collision/forearm.obj",
        "robots/panda_collision/link1.stl",
        "cad/angle_block_g1.stl",
        "multibody/duck_vhacd_5hulls.obj",
    ] {
        let s0 = Settings::default();
        let m = mesh::load(&testdata::mesh_path(rel), None, &s0).unwrap();
        for (offset, target) in [
            ("0.5%", CoverTarget::Vertices),
            ("3%", CoverTarget::Vertices),
            ("3%", CoverTarget::Surface),
        ] {
            let s = Settings {
                offset: offset.parse().unwrap(),
                target,
                ..Settings::default()
            };
            let v = ValidMesh::new(m.clone(), &s).unwrap();
            let a = pipeline::approx(&v, &s).unwrap();
            let q = a.report.quality.as_ref().unwrap();
            // Samples on the spheres lie on them: within round-off of the
            // bound, never above it.
            let tol = 1e-9 * v.report().bbox_longest_edge;
            let certified = q
                .certified_protrusion
                .expect("closed meshes have the bound");
            assert!(
                q.max_protrusion <= certified + tol,
                "{rel} {offset} {target:?}: sampled {} > certified {certified}",
                q.max_protrusion,
            );
            assert!(certified >= a.report.eps * 0.999, "{rel}: below the offset");
            // The cuRobo-named figures are ordered as their definitions say.
            assert!(
                q.mean_protrusion <= q.p95_protrusion + tol && q.p95_protrusion <= q.max_protrusion
            );
            assert!(
                q.mean_surface_gap <= q.p95_surface_gap + tol
                    && q.p95_surface_gap <= q.max_surface_gap
            );
            assert!(
                (0.0..=1.0).contains(&q.protrusion_fraction)
                    && (0.0..=1.0).contains(&q.solid_coverage)
            );
            if q.surface_coverage == 1.0 {
                assert_eq!(
                    q.max_surface_gap, 0.0,
                    "{rel} {offset}: no sample uncovered"
                );
            } else {
                assert!(
                    q.max_surface_gap > 0.0,
                    "{rel} {offset}: uncovered samples have a gap"
                );
            }
            seen += 1;
        }
    }
    assert_eq!(seen, 15);
}

/// The cuRobo-named figures on cases worked by hand: the unit cube with
/// one ball at its centre, inside it (radius 0.3) and around it (radius 1).
#[test]
fn named_metrics_match_closed_forms_on_a_cube() {
    use ballcover::certify::metrics::MetricSettings;
    // The closed forms are checked to 0.01: the cube's 8 vertices would
    // get the fewest samples, whose errors are about that.
    let s = MetricSettings {
        min_samples: 200_000,
        ..MetricSettings::default()
    };
    let q = |radius: f64| unit_cube_quality([0.5; 3], radius, &s);
    let inner = q(0.3);
    assert_eq!(inner.surface_coverage, 0.0);
    assert_eq!(inner.protrusion_fraction, 0.0);
    assert_eq!(inner.max_protrusion, 0.0);
    // The ball holds 4/3 pi 0.3^3 = 0.1131 of the cube.
    let solid = 4.0 / 3.0 * std::f64::consts::PI * 0.027;
    assert!(
        (inner.solid_coverage - solid).abs() < 0.01,
        "{}",
        inner.solid_coverage
    );
    // Gaps run from 0.2 (face centres) to sqrt(3)/2 - 0.3 (corners).
    let corner = 3f64.sqrt() / 2.0 - 0.3;
    assert!(inner.max_surface_gap <= corner + 1e-12 && inner.max_surface_gap > corner - 0.02);
    assert!(inner.mean_surface_gap > 0.2 && inner.mean_surface_gap < inner.p95_surface_gap);
    let outer = q(1.0);
    assert_eq!(outer.surface_coverage, 1.0);
    assert_eq!((outer.mean_surface_gap, outer.max_surface_gap), (0.0, 0.0));
    assert_eq!(outer.protrusion_fraction, 1.0);
    assert_eq!(outer.solid_coverage, 1.0);
    // Every point of the sphere is 1 from the centre; the cube's surface
    // is at most sqrt(3)/2 from it, at least 0.5.
    assert!(outer.max_protrusion <= 0.5 + 1e-9 && outer.mean_protrusion > 1.0 - corner - 0.3);
    // The volumes (one ball: its inner ball, out to the faces at 0.5,
    // answers the samples near the centre without a ray). The union is
    // 4/3 pi, all of it but the cube outside; the sampling errors (200 000
    // samples in the union's box of 8, 1 in 4 of those in the union
    // classified) are about 0.009 and 0.011, so 0.05 is over 4 of them.
    let ball = 4.0 / 3.0 * std::f64::consts::PI;
    assert!(
        (outer.volume_ratio - ball).abs() < 0.05,
        "{}",
        outer.volume_ratio
    );
    assert!(
        (outer.excess_volume - (ball - 1.0)).abs() < 0.05,
        "{}",
        outer.excess_volume
    );
    // A ball inside the cube has no part outside it, exactly.
    assert_eq!(inner.excess_volume, 0.0);
}

#[test]
fn a_vertex_cover_that_leaves_the_surface_bare_warns() {
    let s = Settings::default();
    let m = mesh::load(
        &testdata::mesh_path("robots/ur5e_collision/forearm.obj"),
        None,
        &s,
    )
    .unwrap();
    let v = ValidMesh::new(m, &s).unwrap();
    let a = pipeline::approx(&v, &s).unwrap();
    assert_eq!(a.report.warnings.len(), 1, "{:?}", a.report.warnings);
    assert!(a.report.warnings[0].contains("--cover surface"));
    let surface = Settings {
        target: CoverTarget::Surface,
        ..Settings::default()
    };
    let a = pipeline::approx(&v, &surface).unwrap();
    assert!(a.report.warnings.is_empty(), "{:?}", a.report.warnings);
    // From the command line: on stderr, and in the JSON report.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ballcover"))
        .args([
            "approx",
            &testdata::mesh_path("robots/ur5e_collision/forearm.obj").to_string_lossy(),
            "--json",
            "-q",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning: the balls cover every vertex"));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["warnings"].as_array().unwrap().len(), 1);
    assert!(r["quality"]["certified_protrusion"].as_f64().unwrap() > 0.0);
}

/// Regression: on an open mesh the solid ends across the holes, away from
/// every triangle, so `r - d` bounds nothing there (the half tunnel's balls
/// reached 2.5 beyond its triangles against a "certified" 0.21). The bound
/// is withheld on meshes with a boundary, and given on closed ones.
#[test]
fn no_certified_protrusion_on_a_mesh_with_holes() {
    let s = Settings {
        offset: "1%".parse().unwrap(),
        ..Settings::default()
    };
    let m = mesh::load(&testdata::mesh_path("broken/halftunnel_open.off"), None, &s).unwrap();
    let v = ValidMesh::new(m, &s).unwrap();
    let a = pipeline::approx(&v, &s).unwrap();
    let q = a.report.quality.as_ref().unwrap();
    assert_eq!(q.certified_protrusion, None);
    // The reason it cannot hold: balls reach far beyond every triangle.
    assert!(q.max_protrusion > 2.0 * a.report.eps, "{q:?}");
    let m = mesh::load(
        &testdata::mesh_path("organic/bunny_closed_453v.obj"),
        None,
        &s,
    )
    .unwrap();
    let a = pipeline::approx(&ValidMesh::new(m, &s).unwrap(), &s).unwrap();
    assert!(a.report.quality.unwrap().certified_protrusion.is_some());
}

/// The metrics of one ball against the unit cube (parity inside rule).
fn unit_cube_quality(
    center: [f64; 3],
    radius: f64,
    s: &ballcover::certify::metrics::MetricSettings,
) -> ballcover::certify::metrics::Quality {
    let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
    let b = [ballcover::geom::Ball { center, radius }];
    let parity = ballcover::certify::inside::InsideRule::Parity;
    ballcover::certify::metrics::quality(&cube.positions, &cube.triangles, 1.0, &b, s, parity)
}

/// The default sampling follows the mesh (a cube has 8 vertices, so it
/// gets the fewest samples), and the solid coverage is exactly 1 for a
/// ball that holds the solid, and below 1 for one that leaves a corner
/// bare, whatever the sampling error.
#[test]
fn solid_coverage_is_one_exactly_when_the_union_holds_the_solid() {
    use ballcover::certify::metrics::MetricSettings;
    let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
    let s = MetricSettings::default();
    assert_eq!(s.samples(s.volume_samples, cube.positions.len()), 20_000);
    let q = |center: [f64; 3], radius: f64| unit_cube_quality(center, radius, &s);
    // Half the diagonal, 0.866, reaches the corners.
    assert_eq!(q([0.5; 3], 0.87).solid_coverage, 1.0);
    // Moved off the centre, it leaves the far corner's region bare.
    let off = q([0.45; 3], 0.87).solid_coverage;
    assert!(off < 1.0 && off > 0.9, "{off}");
}
