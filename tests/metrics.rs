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
            assert!(
                q.max_protrusion <= q.certified_protrusion + tol,
                "{rel} {offset} {target:?}: sampled {} > certified {}",
                q.max_protrusion,
                q.certified_protrusion
            );
            assert!(
                q.certified_protrusion >= a.report.eps * 0.999,
                "{rel}: below the offset"
            );
            seen += 1;
        }
    }
    assert_eq!(seen, 15);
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
