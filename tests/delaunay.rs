//! Tests of the Delaunay tetrahedralization: sanity checks on random and
//! degenerate input and on real meshes, brute-force comparison on small
//! inputs, determinism, errors and queries.

use std::collections::BTreeSet;

use ballcover::delaunay::{Delaunay, DelaunayError, INFINITE};
use ballcover::geom::predicates::{insphere_sos, orientation, Sign};
use ballcover::geom::{dist2, Point3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_cube(n: usize, seed: u64) -> Vec<Point3> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| [rng.r#gen(), rng.r#gen(), rng.r#gen()])
        .collect()
}

/// Lattice points with `x^2 + y^2 + z^2 = r^2` exactly: all cospherical.
fn lattice_sphere(r: i64) -> Vec<Point3> {
    let mut pts = Vec::new();
    for x in -r..=r {
        for y in -r..=r {
            let z2 = r * r - x * x - y * y;
            if z2 < 0 {
                continue;
            }
            let z = (z2 as f64).sqrt().round() as i64;
            if z * z == z2 {
                pts.push([x as f64, y as f64, z as f64]);
                if z != 0 {
                    pts.push([x as f64, y as f64, -z as f64]);
                }
            }
        }
    }
    pts
}

fn grid(m: usize) -> Vec<Point3> {
    let mut pts = Vec::with_capacity(m * m * m);
    for x in 0..m {
        for y in 0..m {
            for z in 0..m {
                pts.push([x as f64, y as f64, z as f64]);
            }
        }
    }
    pts
}

/// Random integer points on a few exact planes: z = 0, z = 40, x = 0 and
/// the oblique x + y + z = 100.
fn planes(per_plane: usize, seed: u64) -> Vec<Point3> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut set = BTreeSet::new();
    for plane in 0..4 {
        let mut k = 0;
        while k < per_plane {
            let a = rng.gen_range(0..200i64) as f64;
            let b = rng.gen_range(0..200i64) as f64;
            let p = match plane {
                0 => [a, b, 0.0],
                1 => [a, b, 40.0],
                2 => [0.0, a, b],
                _ => [a, b, 100.0 - a - b],
            };
            if set.insert(p.map(f64::to_bits)) {
                k += 1;
            }
        }
    }
    set.into_iter().map(|p| p.map(f64::from_bits)).collect()
}

/// The vertices of a shared mesh, read as the pipeline reads them.
fn obj_vertices(relative: &str) -> Vec<Point3> {
    let path = ballcover::testdata::mesh_path(relative);
    ballcover::mesh::load(&path, None, &ballcover::Settings::default())
        .expect("readable")
        .positions
}

fn sorted_finite_tets(dt: &Delaunay) -> BTreeSet<[u32; 4]> {
    (0..dt.num_finite_tets())
        .map(|t| {
            let mut v = dt.tet_vertices(t);
            v.sort_unstable();
            v
        })
        .collect()
}

/// All 4-subsets, not coplanar, whose (perturbed) circumsphere contains no
/// other point: the Delaunay tetrahedra, independently of the incremental
/// code (same predicates and perturbation rule).
fn brute_force(pts: &[Point3]) -> BTreeSet<[u32; 4]> {
    let n = pts.len() as u32;
    let mut out = BTreeSet::new();
    for a in 0..n {
        for b in a + 1..n {
            for c in b + 1..n {
                for d in c + 1..n {
                    let mut ids = [a, b, c, d];
                    let p = |i: u32| pts[i as usize];
                    match orientation(p(a), p(b), p(c), p(d)) {
                        Sign::Zero => continue,
                        Sign::Negative => ids.swap(2, 3),
                        Sign::Positive => {}
                    }
                    let q = ids.map(p);
                    let empty = (0..n)
                        .filter(|e| !ids.contains(e))
                        .all(|e| insphere_sos(q, ids, p(e), e) != Sign::Positive);
                    if empty {
                        out.insert([a, b, c, d]);
                    }
                }
            }
        }
    }
    out
}

fn check(pts: &[Point3]) -> Delaunay {
    let dt = Delaunay::new(pts).unwrap();
    dt.sanity_check().unwrap();
    dt
}

fn compare_with_brute_force(pts: &[Point3], what: &str) {
    let dt = check(pts);
    let fast = sorted_finite_tets(&dt);
    let slow = brute_force(pts);
    assert_eq!(fast, slow, "{what}: incremental and brute force differ");
}

#[test]
fn small_random_matches_brute_force() {
    for seed in 0..20 {
        let n = 5 + (seed as usize) % 26;
        compare_with_brute_force(&random_cube(n, seed), "random cube");
    }
}

#[test]
fn small_degenerate_matches_brute_force() {
    compare_with_brute_force(&grid(3), "3x3x3 grid");
    compare_with_brute_force(&lattice_sphere(3), "30 cospherical points");
    let cube: Vec<Point3> = grid(2);
    compare_with_brute_force(&cube, "cube corners");
    let mut cube_c = cube.clone();
    cube_c.push([0.5, 0.5, 0.5]);
    compare_with_brute_force(&cube_c, "cube corners and centre");
    compare_with_brute_force(&planes(6, 1), "points on four planes");
    // Random subsets of a tiny integer grid: degenerate everywhere. A
    // subset may only be refused when it really is flat (all in one plane,
    // checked with the exact orientation test); every refusal is counted.
    let (mut built, mut flat) = (0, 0);
    for seed in 0..15 {
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        let mut set = BTreeSet::new();
        let want = rng.gen_range(8..=30);
        while set.len() < want {
            set.insert([
                rng.gen_range(0..4i64),
                rng.gen_range(0..4),
                rng.gen_range(0..3),
            ]);
        }
        let pts: Vec<Point3> = set.into_iter().map(|p| p.map(|x| x as f64)).collect();
        match Delaunay::new(&pts) {
            Ok(_) => {
                compare_with_brute_force(&pts, "random integer subset");
                built += 1;
            }
            Err(e) => {
                let solid = (0..pts.len()).any(|i| {
                    (0..i).any(|j| {
                        (0..j).any(|k| {
                            (0..k)
                                .any(|l| orientation(pts[i], pts[j], pts[k], pts[l]) != Sign::Zero)
                        })
                    })
                });
                assert!(
                    !solid,
                    "seed {seed}: refused ({e}) though not flat: {pts:?}"
                );
                flat += 1;
            }
        }
    }
    assert_eq!(built + flat, 15);
    assert!(
        built >= 12,
        "only {built} of 15 integer subsets built ({flat} flat)"
    );
    // Same points, shuffled: different indices, still equal to brute force.
    let mut pts = grid(3);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for i in (1..pts.len()).rev() {
        pts.swap(i, rng.gen_range(0..=i));
    }
    compare_with_brute_force(&pts, "shuffled grid");
}

#[test]
fn random_cube_sanity() {
    for (n, seed) in [(10, 1), (100, 2), (1000, 3), (30_000, 4)] {
        let dt = check(&random_cube(n, seed));
        assert_eq!(dt.num_vertices(), n);
    }
}

#[test]
fn random_sphere_sanity() {
    // Nearly cospherical floating-point points (stress the filters).
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let pts: Vec<Point3> = (0..20_000)
        .map(|_| loop {
            let p: Point3 = [
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            ];
            let r = dist2(p, [0.0; 3]).sqrt();
            if r > 0.1 && r < 1.0 {
                break p.map(|x| x / r);
            }
        })
        .collect();
    check(&pts);
}

#[test]
fn exactly_cospherical_sanity() {
    for r in [5, 65, 1105] {
        let pts = lattice_sphere(r);
        let dt = check(&pts);
        // All points are on the hull.
        let hull_vertices: BTreeSet<u32> = (dt.num_finite_tets()..dt.num_tets())
            .flat_map(|t| dt.tet_vertices(t))
            .filter(|&v| v != INFINITE)
            .collect();
        assert_eq!(hull_vertices.len(), pts.len(), "r = {r}");
    }
}

#[test]
fn grid_40_sanity() {
    let dt = check(&grid(40));
    // At least 5 tetrahedra per unit cube.
    assert!(dt.num_finite_tets() >= 5 * 39 * 39 * 39);
}

#[test]
fn torus_surface_sanity() {
    // Surface samples: the hard case for walks and cavities.
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let pts: Vec<Point3> = (0..20_000)
        .map(|_| {
            let (u, v) = (
                rng.gen_range(0.0..std::f64::consts::TAU),
                rng.gen_range(0.0..std::f64::consts::TAU),
            );
            let r = 1.0 + 0.35 * v.cos();
            [r * u.cos(), r * u.sin(), 0.35 * v.sin()]
        })
        .collect();
    check(&pts);
}

#[test]
fn far_from_origin_sanity() {
    // Large offsets leave few significant bits for the differences: the
    // filters must hand over to the exact predicates.
    let mut pts = random_cube(3000, 17);
    for p in &mut pts {
        for x in p.iter_mut() {
            *x = 1e7 + *x * 1e-3;
        }
    }
    check(&pts);
    let shifted: Vec<Point3> = grid(8)
        .into_iter()
        .map(|p| p.map(|x| 4096.0 + x / 1024.0))
        .collect();
    compare_small_or_sanity(&shifted);
}

/// Brute force on small inputs, sanity check on larger ones.
fn compare_small_or_sanity(pts: &[Point3]) {
    if pts.len() <= 30 {
        compare_with_brute_force(pts, "small input");
    } else {
        check(pts);
    }
}

#[test]
fn cad_like_box_surface_sanity() {
    // A box surface sampled on a decimal grid (0.1 is not dyadic, so the
    // degenerate predicates go through expansion arithmetic), plus a
    // cylinder-like ring of coplanar, cocircular-ish points.
    let mut pts = Vec::new();
    let m = 12;
    for i in 0..=m {
        for j in 0..=m {
            let (a, b) = (i as f64 * 0.1, j as f64 * 0.1 * 0.7);
            let (lo, hi) = (0.0, m as f64 * 0.1);
            pts.push([a, b, lo]);
            pts.push([a, b, hi]);
            if b > 0.0 && b < hi * 0.7 {
                pts.push([a, lo, b]);
                pts.push([a, hi * 0.7 + 0.3, b]);
            }
        }
    }
    let mut set = BTreeSet::new();
    pts.retain(|p| set.insert(p.map(f64::to_bits)));
    check(&pts);
}

#[test]
fn many_small_degenerate_sets_sanity() {
    for seed in 0..40 {
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + seed);
        let side = rng.gen_range(3..8i64);
        let mut set = BTreeSet::new();
        let want = rng.gen_range(10..(side * side * side) as usize);
        while set.len() < want {
            set.insert([
                rng.gen_range(0..side),
                rng.gen_range(0..side),
                rng.gen_range(0..side),
            ]);
        }
        let scale = [1.0, 0.1, 1e-3, 12345.678][seed as usize % 4];
        let pts: Vec<Point3> = set
            .into_iter()
            .map(|p| p.map(|x| x as f64 * scale))
            .collect();
        match Delaunay::new(&pts) {
            Ok(dt) => dt.sanity_check().unwrap(),
            Err(e) => assert!(matches!(
                e,
                DelaunayError::Coplanar | DelaunayError::Collinear
            )),
        }
    }
}

#[test]
fn planes_sanity() {
    check(&planes(3000, 5));
}

#[test]
fn bunny_vertices_sanity() {
    let pts = obj_vertices("organic/bunny_closed_34834v.obj");
    assert_eq!(pts.len(), 34834);
    let dt = check(&pts);
    let per_point = dt.num_finite_tets() as f64 / pts.len() as f64;
    assert!(per_point < 9.0, "{per_point} finite tets per point");
}

#[test]
fn dragon_vertices_sanity() {
    let pts = obj_vertices("organic/dragon_closed_50000v.obj");
    assert_eq!(pts.len(), 50000);
    let dt = check(&pts);
    let per_point = dt.num_finite_tets() as f64 / pts.len() as f64;
    assert!(per_point < 9.0, "{per_point} finite tets per point");
}

#[test]
fn deterministic() {
    for pts in [random_cube(5000, 11), grid(12), lattice_sphere(65)] {
        let a = Delaunay::new(&pts).unwrap();
        let b = Delaunay::new(&pts).unwrap();
        assert_eq!(a.num_tets(), b.num_tets());
        for t in 0..a.num_tets() {
            assert_eq!(a.tet_vertices(t), b.tet_vertices(t));
            assert_eq!(a.tet_neighbors(t), b.tet_neighbors(t));
        }
    }
}

#[test]
fn errors() {
    let ok = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let mut bad = ok.to_vec();
    bad[2][1] = f64::NAN;
    assert!(matches!(
        Delaunay::new(&bad),
        Err(DelaunayError::NonFinite { index: 2, .. })
    ));
    bad[2][1] = f64::INFINITY;
    assert!(matches!(
        Delaunay::new(&bad),
        Err(DelaunayError::NonFinite { index: 2, .. })
    ));
    assert_eq!(
        Delaunay::new(&ok[..3]).unwrap_err(),
        DelaunayError::TooFewPoints(3)
    );
    assert_eq!(
        Delaunay::new(&[[1.0, 2.0, 3.0]; 5]).unwrap_err(),
        DelaunayError::AllCoincident
    );
    let line: Vec<Point3> = (0..6).map(|i| [i as f64, 2.0 * i as f64, 1.0]).collect();
    assert_eq!(Delaunay::new(&line).unwrap_err(), DelaunayError::Collinear);
    let plane: Vec<Point3> = (0..20)
        .map(|i| [(i % 5) as f64, (i / 5) as f64, 3.0])
        .collect();
    assert_eq!(Delaunay::new(&plane).unwrap_err(), DelaunayError::Coplanar);
    let mut dup = random_cube(100, 3);
    dup[70] = dup[12];
    assert_eq!(
        Delaunay::new(&dup).unwrap_err(),
        DelaunayError::Coincident {
            first: 12,
            second: 70,
            point: dup[12]
        }
    );
    let mut dup = grid(4);
    dup.push(dup[5]);
    assert!(matches!(
        Delaunay::new(&dup),
        Err(DelaunayError::Coincident {
            first: 5,
            second: 64,
            ..
        })
    ));
}

#[test]
fn circumcenters_and_stars() {
    let pts = random_cube(2000, 21);
    let dt = check(&pts);
    for t in 0..dt.num_finite_tets() {
        let c = dt.circumcenter(t);
        let r = dt.circumradius(t);
        assert!(c.iter().all(|x| x.is_finite()));
        for v in dt.tet_vertices(t) {
            let d = dist2(c, pts[v as usize]).sqrt();
            assert!((d - r).abs() <= 1e-9 * (1.0 + r), "tet {t}: {d} vs {r}");
        }
    }
    let mut count = vec![0usize; pts.len()];
    for t in 0..dt.num_finite_tets() {
        for v in dt.tet_vertices(t) {
            count[v as usize] += 1;
        }
    }
    for (v, &c) in count.iter().enumerate() {
        let star = dt.incident_finite_tets(v);
        assert_eq!(star.len(), c);
        assert!(star.windows(2).all(|w| w[0] < w[1]));
        assert!(star.iter().all(
            |&t| dt.is_finite(t as usize) && dt.tet_vertices(t as usize).contains(&(v as u32))
        ));
    }
    // Hull vertices: exactly those of infinite tetrahedra.
    let on_hull: BTreeSet<u32> = (dt.num_finite_tets()..dt.num_tets())
        .flat_map(|t| dt.tet_vertices(t))
        .filter(|&v| v != INFINITE)
        .collect();
    for v in 0..pts.len() {
        assert_eq!(dt.is_hull_vertex(v), on_hull.contains(&(v as u32)));
    }
    // Tetrahedra of a grid (many nearly flat slivers are avoided, but the
    // perturbation may pick flat-ish ones) have finite circumcentres.
    let dt = check(&grid(6));
    for t in 0..dt.num_finite_tets() {
        assert!(dt.circumcenter(t).iter().all(|x| x.is_finite()));
    }
}
