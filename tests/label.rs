//! Inside/outside labelling (the paper's ray shooting) against the
//! independent oracle of `certify::inside`, on generic and on degenerate
//! queries.

use ballcover::certify::inside::{InsideOracle, Verdict};
use ballcover::label::Labeller;
use ballcover::mesh::{self, TriMesh};
use ballcover::{shapes, testdata, Settings};
use rand::{Rng, SeedableRng};

fn cases() -> usize {
    std::env::var("BALLCOVER_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000)
}

fn load(rel: &str) -> TriMesh {
    let m = mesh::load(&testdata::mesh_path(rel), None, &Settings::default()).unwrap();
    assert!(mesh::validate(&m).valid, "{rel}");
    m
}

/// Compares the labeller (with every triangle as a candidate, so any `u`
/// works) with the oracle on the given queries, skipping points on the
/// surface (`Tolerances::on_surface_relative` of the box diagonal). Returns
/// how many compared.
fn agree(m: &TriMesh, queries: &[(ballcover::geom::Point3, u32)]) -> usize {
    let lab = Labeller::new(
        &m.positions,
        &m.triangles,
        Settings::default().tolerances.critical_slack,
    );
    let oracle = InsideOracle::new(&m.positions, &m.triangles);
    let near = Settings::default().tolerances.on_surface_relative * oracle.diagonal();
    let mut compared = 0;
    for &(u, p) in queries {
        if oracle.distance(u) <= near {
            continue;
        }
        let want = match oracle.classify(u) {
            Verdict::Inside => true,
            Verdict::Outside => false,
            Verdict::Undecided => continue,
        };
        let got = lab.side_brute_force(u, p);
        assert_eq!(
            got.inside, want,
            "{}: u {u:?} p {p} ({:?})",
            m.provenance.source, got.by
        );
        compared += 1;
    }
    compared
}

fn random_queries(m: &TriMesh, n: usize, seed: u64) -> Vec<([f64; 3], u32)> {
    let r = mesh::validate(m);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let u = [0, 1, 2].map(|k| {
                let pad = 0.1 * (r.bbox_max[k] - r.bbox_min[k]);
                rng.gen_range(r.bbox_min[k] - pad..r.bbox_max[k] + pad)
            });
            (u, rng.gen_range(0..m.positions.len() as u32))
        })
        .collect()
}

#[test]
fn generic_queries_agree_with_the_oracle() {
    let meshes = [
        shapes::demo_shape(),
        shapes::torus(2.0, 0.7, 20, 10),
        load("organic/bunny_closed_453v.obj"),
        load("organic/decimated_knight_502v.off"),
        load("cad/joint_g2.obj"),
        load("robots/ur5e_collision/wrist3.obj"),
        load("genus/torus_576v.ply"),
    ];
    for (i, m) in meshes.iter().enumerate() {
        let q = random_queries(m, cases() / 4, i as u64);
        let n = agree(m, &q);
        assert!(
            n > q.len() / 2,
            "{}: compared only {n}",
            m.provenance.source
        );
    }
}

/// A staircase of unit cubes: every vertex, edge and face lies on the
/// integer lattice, and queries at lattice and half-lattice points send
/// segments exactly through vertices and edges, and start on triangle
/// planes: only the symbolic perturbation decides those.
#[test]
fn lattice_queries_through_vertices_and_edges_agree() {
    let stairs = shapes::voxels([4, 3, 4], |i, j, k| {
        k <= 3 - i && j < 3 && !(i == 1 && j == 1 && k == 0)
    });
    let r = mesh::validate(&stairs);
    assert!(r.valid, "{:?}", r.defects);
    let mut q = Vec::new();
    for x in -1..=9 {
        for y in -1..=7 {
            for z in -1..=9 {
                let u = [x as f64 * 0.5, y as f64 * 0.5, z as f64 * 0.5];
                for p in (0..stairs.positions.len() as u32).step_by(7) {
                    q.push((u, p));
                }
            }
        }
    }
    let n = agree(&stairs, &q);
    assert!(n > 5000, "compared {n}");
}

/// Queries on the far side of a vertex `q` from `p`: the segment from `u`
/// to `p` passes exactly through `q` (`u = 2q - p` is exact in binary for
/// these lattice meshes) or along an edge.
#[test]
fn segments_exactly_through_other_vertices_agree() {
    let block = shapes::voxels([3, 3, 3], |i, j, k| !(i == 1 && k == 2 || j == 2 && k == 0));
    assert!(mesh::validate(&block).valid);
    let mut q = Vec::new();
    let n = block.positions.len();
    for p in 0..n {
        for w in 0..n {
            if p == w {
                continue;
            }
            let (pp, ww) = (block.positions[p], block.positions[w]);
            let u = [0, 1, 2].map(|k| 2.0 * ww[k] - pp[k]);
            q.push((u, p as u32));
            let v = [0, 1, 2].map(|k| 1.5 * ww[k] - 0.5 * pp[k]);
            q.push((v, p as u32));
        }
    }
    let compared = agree(&block, &q);
    assert!(compared > 1000, "compared {compared}");
}

/// Lemma 1 with each triangle's own `R`: at Voronoi vertices (circumcentres
/// of Delaunay tetrahedra, whose balls are empty as the lemma needs), the
/// labeller's range-searched candidates give the label that every triangle
/// as a candidate gives, on meshes whose triangle sizes vary a lot (a CAD
/// part with long thin faces, the adaptive dragon, a thin airplane).
/// Regression guard for the change from size classes to per-triangle radii.
#[test]
fn own_triangle_radii_find_every_crossing() {
    use ballcover::delaunay::Delaunay;
    for (rel, every) in [
        ("cad/fandisk_7229v.off", 23),
        ("organic/dragon_closed_50000v.obj", 97),
        ("thin/airplane_5400v.obj", 29),
    ] {
        let m = load(rel);
        let dt = Delaunay::new(&m.positions).unwrap();
        let lab = Labeller::new(
            &m.positions,
            &m.triangles,
            Settings::default().tolerances.critical_slack,
        );
        let mut scratch = Default::default();
        let (mut compared, mut crossed) = (0, 0);
        for t in (0..dt.num_finite_tets()).step_by(every) {
            let u = dt.circumcenter(t);
            for p in dt.tet_vertices(t) {
                let fast = lab.side(u, p, &mut scratch);
                let all = lab.side_brute_force(u, p);
                assert_eq!(fast.inside, all.inside, "{rel}: tet {t}, point {p}");
                compared += 1;
                crossed += usize::from(all.by == ballcover::label::DecidedBy::HitTriangle);
            }
        }
        assert!(compared > 1000, "{rel}: {compared}");
        // Crossings are rare at Voronoi vertices (the segment lies in p's
        // Voronoi cell); the adaptive dragon has some (54 of these rays).
        if rel.starts_with("organic") {
            assert!(crossed > 10, "{rel}: rays that cross a triangle: {crossed}");
        }
    }
}
