//! The degenerate-mesh corpus (issue 14): valid meshes full of coplanar,
//! collinear, cocircular and cospherical vertices, generated in code from
//! the shared meshes and from shapes, as refining a coarse mesh makes them.
//! On each: the pole search's labels are the full labelling's and the
//! oracle's, every centre is inside by the oracle, and the cover verifies.
//!
//! The bug: a nearly flat tetrahedron of a refined flat facet has its
//! circumcentre far beyond the mesh (1e16 on a split bunny), computed with
//! an error larger than the mesh, and the free-edge test, whose round-off
//! grows with that distance, joined it to the inside: a ball of radius
//! 1.5e16 centred outside, and on other meshes thousands of inside vertices
//! labelled outside (points without a pole).

use ballcover::candidates::candidates;
use ballcover::certify::verify::{verify_cover, VerifySettings};
use ballcover::mesh::{self, TriMesh, ValidMesh};
use ballcover::settings::CoverTarget;
use ballcover::{geom, pipeline, refine, shapes, testdata, Settings};

fn load(rel: &str) -> TriMesh {
    mesh::load(&testdata::mesh_path(rel), None, &Settings::default()).unwrap()
}

fn split(m: &TriMesh, times: usize) -> TriMesh {
    (0..times).fold(m.clone(), |m, _| refine::midpoint_split(&m))
}

/// The box `[0,4] x [0,2] x [0,1]` turned about z by `angle` (whose sine
/// is not dyadic, so that midpoints of its flat faces round off the plane)
/// and split `times` at the edge midpoints.
fn rotated_box(angle: f64, times: usize) -> TriMesh {
    let (s, c) = angle.sin_cos();
    let mut b = shapes::cuboid([0.0; 3], [4.0, 2.0, 1.0]);
    for p in &mut b.positions {
        *p = [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]];
    }
    split(&b, times)
}

/// Labels, centres and covers on one mesh: everything issue 14 asks.
fn assert_sound(name: &str, m: TriMesh) {
    let s = Settings {
        check_labels: true,
        ..Settings::default()
    };
    let v = ValidMesh::new(m, &s).unwrap_or_else(|e| panic!("{name}: not valid: {e}"));
    let c = candidates(&v, &s).unwrap();
    let check = c.stats.label_check.as_ref().unwrap();
    assert_eq!(check.search_mismatches, 0, "{name}: {check:?}");
    assert_eq!(check.disagreements, 0, "{name}: {check:?}");
    assert!(check.passed, "{name}");
    let m = v.mesh();
    let r = v.report();
    let diagonal = geom::dist2(r.bbox_min, r.bbox_max).sqrt();
    for target in [CoverTarget::Vertices, CoverTarget::Surface] {
        for offset in ["0.5%", "3%"] {
            let s = Settings {
                offset: offset.parse().unwrap(),
                target,
                quality: None,
                ..Settings::default()
            };
            // The pipeline verifies its balls itself and fails rather than
            // return a wrong one; check again here, with radii.
            let a = pipeline::approx(&v, &s)
                .unwrap_or_else(|e| panic!("{name} at {offset} ({target:?}): {e}"));
            let verdict = verify_cover(
                &m.positions,
                &m.triangles,
                &a.balls,
                &VerifySettings {
                    surface: target == CoverTarget::Surface,
                    max_radius: Some(diagonal + a.report.eps),
                    spacing: a.report.sampling.spacing,
                    ..VerifySettings::default()
                },
            );
            assert!(verdict.valid, "{name} at {offset}: {:?}", verdict.failure());
            // The bound is the set cover's; tightening may only drop balls.
            assert!(a.report.lower_bound <= a.report.cover_balls, "{name}");
            assert!(a.report.balls <= a.report.cover_balls, "{name}");
        }
    }
}

#[test]
fn generated_degenerate_shapes() {
    let boxed = shapes::cuboid([0.0; 3], [4.0, 2.0, 1.0]);
    let lattice = shapes::voxels([3, 3, 2], |i, j, k| !(i == 1 && j == 1) || k == 0);
    let corpus = [
        // A box refined to a regular grid on each face (exact midpoints).
        ("box grid", refine::split_long_edges(&boxed, 0.25)),
        ("box split 3x", split(&boxed, 3)),
        // Vertices on regular rings: cocircular rings, cospherical sphere.
        ("uv sphere", shapes::uv_sphere(1.0, 11, 24)),
        ("cylinder", shapes::cylinder(1.0, 3.0, 24, 12)),
        (
            "cylinder split",
            split(&shapes::cylinder(0.5, 2.0, 16, 4), 1),
        ),
        // Every vertex on the integer (and then half-integer) lattice.
        ("lattice", lattice.clone()),
        ("lattice split 2x", split(&lattice, 2)),
        // Flat facets whose midpoints round off their plane.
        ("rotated box split 2x", rotated_box(0.3, 2)),
        ("rotated box split 3x", rotated_box(1.0, 3)),
    ];
    for (name, m) in corpus {
        assert_sound(name, m);
    }
}

#[test]
fn shared_meshes_split_at_their_midpoints() {
    let corpus = [
        ("organic/bunny_closed_453v.obj", 2),
        ("organic/bunny_closed_3485v.off", 1),
        ("cad/plate_holes_g5.stl", 1),
        ("cad/angle_block_g1.stl", 1),
        ("robots/panda_collision/link1.stl", 2),
        ("robots/ur5e_collision/upperarm.obj", 1),
        ("robots/ur5e_collision/forearm.obj", 1),
        ("genus/torus_576v.ply", 1),
    ];
    for (rel, times) in corpus {
        for k in 1..=times {
            assert_sound(&format!("{rel} split {k}x"), split(&load(rel), k));
        }
    }
}

#[test]
fn shared_robot_links_split_to_four_percent() {
    for rel in [
        "robots/panda_collision/link3.stl",
        "robots/ur5e_collision/wrist1.obj",
    ] {
        let m = load(rel);
        let (lo, hi) = geom::bounding_box(&m.positions);
        let edge = 0.04 * geom::dist2(lo, hi).sqrt();
        assert_sound(
            &format!("{rel} split to 4%"),
            refine::split_long_edges(&m, edge),
        );
    }
}

/// Small fixtures that failed before the fix: the box turned by 0.1 rad and
/// split once (26 vertices; the old pole search labelled 5 Voronoi vertices
/// unlike the full labelling) and turned by 0.3 rad and split twice (98
/// vertices; 127 such labels and 22 points without a pole).
#[test]
fn regression_issue14_coplanar_search_mismatch_rotated_box() {
    let m = rotated_box(0.1, 1);
    assert_eq!(m.positions.len(), 26);
    assert_sound("box turned by 0.1, split once", m);
    let m = rotated_box(0.3, 2);
    assert_eq!(m.positions.len(), 98);
    let s = Settings::default();
    let c = candidates(&ValidMesh::new(m.clone(), &s).unwrap(), &s).unwrap();
    assert_eq!(c.stats.poleless_points, 0);
    assert_sound("box turned by 0.3, split twice", m);
}

/// The report of issue 14: the 3,485-vertex bunny split once gave one ball
/// of radius 1.5e16 centred outside, at every offset, with exit 0.
#[test]
fn regression_issue14_one_huge_ball_on_the_split_bunny() {
    let v = ValidMesh::new(
        split(&load("organic/bunny_closed_3485v.off"), 1),
        &Settings::default(),
    )
    .unwrap();
    let s = Settings {
        offset: "1%".parse().unwrap(),
        ..Settings::default()
    };
    let a = pipeline::approx(&v, &s).unwrap();
    let r = v.report();
    let diagonal = geom::dist2(r.bbox_min, r.bbox_max).sqrt();
    assert!(a.balls.len() > 100, "{} balls", a.balls.len());
    assert!(a.balls.iter().all(|b| b.radius < diagonal));
    let c = candidates(&v, &s).unwrap();
    assert_eq!(c.stats.poleless_points, 0);
}

#[path = "../fuzz/fuzz_targets/checks/refine.rs"]
mod refine_check;

/// The `refine` fuzz target's check on seeded random inputs: every shape
/// kind, with and without rotation, split or refined to a length.
#[test]
fn refine_fuzz_check_on_seeded_inputs() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
    let mut checked = 0;
    for round in 0..60u8 {
        let mut data: Vec<u8> = (0..12).map(|_| rng.r#gen()).collect();
        data[0] = round % 5;
        checked += usize::from(refine_check::check(&data));
    }
    // Invalid voxel shapes and meshes over the size cap are skipped: most
    // inputs must still be checked.
    assert!(checked >= 40, "only {checked} of 60 inputs made a mesh");
}
