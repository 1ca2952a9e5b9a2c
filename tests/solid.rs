//! The winding-number solid (issue 15): the fast evaluation against brute
//! force on closed, open, multi-shell, mirrored and messy meshes, at
//! seeded random points near and far from the surface.

#[path = "common/meshes.rs"]
#[allow(dead_code)]
mod meshes;
use ballcover::certify::inside::winding_brute_force;
use ballcover::certify::inside::InsideOracle;
use ballcover::geom::Point3;
use ballcover::mesh::TriMesh;
use ballcover::solid::{Side, WindingNumber};
use ballcover::{mesh, shapes, testdata, Settings};
use meshes::*;

/// A sphere with a few triangles punched out.
fn punched(m: &TriMesh, every: usize) -> TriMesh {
    let tris = (0..m.triangles.len())
        .filter(|t| t % every != 3)
        .map(|t| m.triangles[t])
        .collect();
    TriMesh::from_parts(m.positions.clone(), tris, "punched")
}

/// Compares the fast winding number with brute force at `n` points in the
/// mesh's box grown by a half, and `n` just off the surface (at vertices
/// moved along random directions by 1e-4 of the box); returns how many
/// points were compared.
fn agrees(name: &str, m: &TriMesh, n: usize, seed: u64) -> usize {
    let w = WindingNumber::new(&m.positions, &m.triangles);
    let oracle = InsideOracle::new(&m.positions, &m.triangles);
    let (lo, hi) = ballcover::geom::bounding_box(&m.positions);
    let d = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let mut rng = Rng(seed);
    let mut compared = 0;
    for i in 0..2 * n {
        let q: Point3 = if i < n {
            [0, 1, 2].map(|k| lo[k] - 0.5 * d + rng.next() * 2.0 * d)
        } else {
            let v =
                m.positions[(rng.next() * m.positions.len() as f64) as usize % m.positions.len()];
            [0, 1, 2].map(|k| v[k] + (rng.next() - 0.5) * 2e-4 * d)
        };
        if oracle.distance(q) < 1e-9 * d {
            continue;
        }
        let fast = w.winding(q);
        let brute = winding_brute_force(&m.positions, &m.triangles, q);
        assert!(
            (fast - brute).abs() < 1e-7,
            "{name}: at {q:?} fast {fast} brute {brute}"
        );
        compared += 1;
    }
    compared
}

#[test]
fn fast_winding_number_agrees_with_brute_force() {
    let sphere = shapes::icosphere(1.0, 3);
    let cube = shapes::cuboid([0.0; 3], [1.0; 3]);
    // A mirrored shell faces inward: the raw winding number is -1 inside.
    let mirrored = moved(&sphere, [3.0, 0.0, 0.0], [-1.0, 1.0, 1.0]);
    let w = WindingNumber::new(&mirrored.positions, &mirrored.triangles);
    assert_eq!(w.winding([3.0, 0.0, 0.0]), -1.0);
    let cases: Vec<(&str, TriMesh)> = vec![
        ("sphere", sphere.clone()),
        (
            "two overlapping spheres",
            join(&sphere, &moved(&sphere, [0.8, 0.3, 0.0], [1.0; 3])),
        ),
        ("punched sphere", punched(&sphere, 37)),
        ("open cube", punched(&cube, 6)),
        ("mirrored sphere", mirrored),
        ("torus with a duplicated face", {
            let mut t = shapes::torus(2.0, 0.5, 24, 12);
            let f = t.triangles[5];
            t.triangles.push(f);
            t.triangles.push([f[0], f[2], f[1]]);
            t
        }),
        ("half a sphere", {
            let tris = sphere
                .triangles
                .iter()
                .copied()
                .filter(|t| t.iter().all(|&i| sphere.positions[i as usize][2] >= -1e-9))
                .collect();
            TriMesh::from_parts(sphere.positions.clone(), tris, "half")
        }),
    ];
    for (seed, (name, m)) in cases.iter().enumerate() {
        let n = agrees(name, m, 400, seed as u64 + 1);
        assert!(n > 700, "{name}: only {n} points compared");
    }
}

#[test]
fn fast_winding_number_agrees_on_real_open_and_multi_shell_meshes() {
    let s = Settings::default();
    let mut seen = 0;
    let so101 = testdata::data_dir()
        .join("../robots/example-robot-data/robots/so_arm_description/meshes/so101");
    for (rel, path) in [
        (
            "so101/moving_jaw_so101_v1.stl",
            so101.join("moving_jaw_so101_v1.stl"),
        ),
        (
            "so101/motor_holder_so101_base_v1.stl",
            so101.join("motor_holder_so101_base_v1.stl"),
        ),
        (
            "broken/teapot_open.stl",
            testdata::mesh_path("broken/teapot_open.stl"),
        ),
        (
            "organic/bunny_closed_3485v.off",
            testdata::mesh_path("organic/bunny_closed_3485v.off"),
        ),
    ] {
        let m = mesh::load(&path, None, &s).unwrap_or_else(|e| panic!("{rel}: {e}"));
        agrees(rel, &m, 150, 7);
        seen += 1;
    }
    assert_eq!(seen, 4);
}

#[test]
fn solid_of_overlapping_shells_is_their_union() {
    let a = shapes::cuboid([0.0; 3], [2.0, 1.0, 1.0]);
    let b = shapes::cuboid([1.0, 0.0, 0.0], [3.0, 1.0, 1.0]);
    let m = join(&a, &b);
    let w = WindingNumber::new(&m.positions, &m.triangles);
    assert_eq!(w.winding([1.5, 0.5, 0.5]), 2.0);
    assert_eq!(w.side([1.5, 0.5, 0.5], 1e-3), Side::Inside);
    assert_eq!(w.side([0.5, 0.5, 0.5], 1e-3), Side::Inside);
    assert_eq!(w.side([2.5, 0.5, 0.5], 1e-3), Side::Inside);
    assert_eq!(w.side([3.5, 0.5, 0.5], 1e-3), Side::Outside);
}

/// The certify oracle's winding number (signed crossings and a cone over
/// the boundary) against brute force, on the open and multi-shell cases.
#[test]
fn oracle_winding_number_agrees_with_brute_force() {
    use ballcover::certify::inside::InsideRule;
    let sphere = shapes::icosphere(1.0, 2);
    for (name, m) in [
        ("punched sphere", punched(&sphere, 11)),
        (
            "two spheres",
            join(&sphere, &moved(&sphere, [0.5, 0.5, 0.0], [1.0; 3])),
        ),
    ] {
        let o = InsideOracle::with_rule(&m.positions, &m.triangles, InsideRule::Winding);
        let mut rng = Rng(99);
        let mut compared = 0;
        for _ in 0..500 {
            let q: Point3 = [0, 1, 2].map(|_| -2.0 + 4.0 * rng.next());
            if o.distance(q) < 1e-6 {
                continue;
            }
            let w = o.winding(q).expect("decided");
            let b = winding_brute_force(&m.positions, &m.triangles, q);
            assert!(
                (w - b).abs() < 1e-7,
                "{name}: at {q:?} oracle {w} brute {b}"
            );
            compared += 1;
        }
        assert!(compared > 450, "{name}: {compared}");
    }
}

/// Fuzz find (`winding/found_centre_on_the_line_of_a_boundary_edge`): a
/// point on the line through a boundary edge, beyond it, lies in the plane
/// of that edge's cone triangle for every apex, so moving the apex never
/// helped and the oracle left the point undecided (the pipeline then
/// refused a ball centred there). Off the triangle, the angle is zero and
/// decided.
#[test]
fn oracle_decides_points_on_the_line_of_a_boundary_edge() {
    use ballcover::certify::inside::InsideRule;
    // A tetrahedron without its bottom face: the boundary is the bottom
    // triangle's three edges.
    let positions: Vec<Point3> = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.3, 0.3, 1.0],
    ];
    let triangles = vec![[0, 1, 3], [1, 2, 3], [2, 0, 3]];
    let o = InsideOracle::with_rule(&positions, &triangles, InsideRule::Winding);
    let mut decided = 0;
    for (a, b) in [(0usize, 1usize), (1, 2), (2, 0)] {
        for t in [-2.0, -0.5, 1.5, 3.0] {
            let q: Point3 =
                [0, 1, 2].map(|k| positions[a][k] + t * (positions[b][k] - positions[a][k]));
            let w = o.winding(q).unwrap_or_else(|| panic!("undecided at {q:?}"));
            let brute = winding_brute_force(&positions, &triangles, q);
            assert!(
                (w - brute).abs() < 1e-9,
                "at {q:?}: oracle {w} brute {brute}"
            );
            decided += 1;
        }
    }
    assert_eq!(decided, 12);
}

/// A hole large enough for the caps' far-field tree: `side` (which decides
/// by the tree's bounded estimate where it can) agrees with brute force
/// wherever brute force is clear of the level tolerance.
#[test]
fn far_field_decisions_agree_with_brute_force_near_a_large_hole() {
    let sphere = shapes::icosphere(1.0, 4);
    let tris: Vec<[u32; 3]> = sphere
        .triangles
        .iter()
        .copied()
        .filter(|t| !t.iter().all(|&i| sphere.positions[i as usize][2] > 0.6))
        .collect();
    let m = TriMesh::from_parts(sphere.positions.clone(), tris, "large hole");
    let w = WindingNumber::new(&m.positions, &m.triangles);
    assert!(w.cap_triangles() >= 64, "{}", w.cap_triangles());
    let oracle = InsideOracle::new(&m.positions, &m.triangles);
    let level = 1e-3;
    let mut rng = Rng(5);
    let (mut inside, mut outside) = (0, 0);
    for _ in 0..3000 {
        let q: Point3 = [0, 1, 2].map(|_| -1.5 + 3.0 * rng.next());
        if oracle.distance(q) < 1e-6 {
            continue;
        }
        let b = winding_brute_force(&m.positions, &m.triangles, q);
        if (b - 0.5).abs() <= level + 1e-9 {
            continue;
        }
        let want = if b > 0.5 { Side::Inside } else { Side::Outside };
        assert_eq!(w.side(q, level), want, "at {q:?}: brute force {b}");
        inside += usize::from(want == Side::Inside);
        outside += usize::from(want == Side::Outside);
    }
    assert!(inside > 300 && outside > 300, "{inside} {outside}");
}
