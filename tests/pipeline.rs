//! The whole pipeline: every result covers every vertex with balls centred
//! inside (checked by brute force and the independent oracle), bounds are
//! consistent, output is deterministic.

use ballcover::candidates::candidates;
use ballcover::certify::coverage::coverage;
use ballcover::certify::inside::{InsideOracle, Verdict};
use ballcover::cover::Status;
use ballcover::mesh::{self, TriMesh, ValidMesh};
use ballcover::pipeline::{approx, cover_candidates, cover_instance, Approximation};
use ballcover::settings::{CoverTarget, Offset};
use ballcover::{testdata, Settings};

mod common;

fn settings(offset: &str) -> Settings {
    Settings {
        offset: offset.parse().unwrap(),
        ..Settings::default()
    }
}

fn load_valid(rel: &str) -> ValidMesh {
    let s = Settings::default();
    ValidMesh::new(mesh::load(&testdata::mesh_path(rel), None, &s).unwrap(), &s).unwrap()
}

/// Coverage by brute force, centres inside by the oracle (a radius-zero
/// ball sits on its vertex), and the report's own consistency.
fn assert_certified(name: &str, m: &TriMesh, a: &Approximation) {
    let cov = coverage(&m.positions, &a.balls);
    assert_eq!(
        cov.uncovered, 0,
        "{name}: vertex {:?} uncovered",
        cov.first_uncovered
    );
    let oracle = InsideOracle::new(&m.positions, &m.triangles);
    for b in &a.balls {
        // Radius-zero balls sit on their vertex, and `--cover surface` balls
        // of triangles no candidate contains on their triangle.
        let on_surface = Settings::default().tolerances.on_surface_relative;
        if oracle.distance(b.center) > on_surface * oracle.diagonal() {
            assert_eq!(
                oracle.classify(b.center),
                Verdict::Inside,
                "{name}: centre {:?}",
                b.center
            );
        }
    }
    let r = &a.report;
    assert_eq!(r.balls, a.balls.len());
    assert_eq!(r.error, None, "{name}");
    assert_ne!(r.status, Status::InternalError, "{name}");
    // The bounds are the set cover's; tightening a surface cover may only
    // drop balls from it.
    assert!(r.balls <= r.cover_balls, "{name}: {r:?}");
    assert!(r.cover_balls == r.balls || r.target == CoverTarget::Surface);
    assert!(r.lower_bound <= r.cover_balls, "{name}: {r:?}");
    if let Some(g) = r.greedy_balls {
        assert!(r.lower_bound <= g);
    }
    // Each method's bound is at most the best one.
    let o = &r.overhead_bounds;
    for bound in [o.lp, o.thm3, o.thm4].into_iter().flatten() {
        assert!(r.cover_balls - bound <= r.lower_bound, "{name}: {r:?}");
    }
    assert_eq!(r.optimal, r.lower_bound == r.cover_balls, "{name}");
}

/// The pipeline on `v` at `s`, certified; on meshes of at most 4000
/// vertices its bounds are also checked against the optimum of the same
/// instance found independently of the solver (`tests/common`), when its
/// components are small enough. Returns whether that check ran.
fn approx_checked(name: &str, v: &ValidMesh, s: &Settings) -> (Approximation, bool) {
    if v.mesh().positions.len() > 4000 {
        let a = approx(v, s).unwrap();
        assert_certified(name, v.mesh(), &a);
        return (a, false);
    }
    let c = candidates(v, s).unwrap();
    let a = cover_candidates(v, &c, s).unwrap();
    assert_certified(name, v.mesh(), &a);
    let (inst, _) = cover_instance(v, &c, s.target).unwrap();
    let Some(opt) = common::optimum(&inst, 20) else {
        return (a, false);
    };
    // As given, and with greedy picks forced on every component (exact
    // solving only below 3 balls), so that Theorems 3 and 4 and the LP
    // bound decide the reported bounds.
    let mut picky = s.clone();
    picky.cover.exact_max_balls = 2;
    let p = cover_candidates(v, &c, &picky).unwrap();
    assert_certified(&format!("{name} (picky)"), v.mesh(), &p);
    for (how, r) in [("", &a.report), (" (picky)", &p.report)] {
        assert!(
            r.lower_bound <= opt,
            "{name}{how}: lower bound above the optimum {opt}: {r:?}"
        );
        assert!(
            opt <= r.cover_balls,
            "{name}{how}: fewer balls than the optimum {opt}"
        );
        let o = &r.overhead_bounds;
        for bound in [o.lp, o.thm3, o.thm4].into_iter().flatten() {
            assert!(
                r.cover_balls - bound <= opt,
                "{name}{how}: overhead {bound} claims too much (optimum {opt}): {r:?}"
            );
        }
        if r.optimal {
            assert_eq!(r.cover_balls, opt, "{name}{how}: claimed optimal");
        }
        if let Some(g) = r.greedy_balls {
            assert!(g >= opt, "{name}{how}");
        }
    }
    (a, true)
}

#[test]
fn every_closed_mesh_at_several_offsets_is_certified() {
    let (mut runs, mut against_optimum) = (0, 0);
    for (name, v) in testdata::closed_meshes() {
        let offsets: &[&str] = if v.mesh().positions.len() > 20_000 {
            &["1%", "3%"]
        } else {
            &["0.1%", "1%", "3%"]
        };
        for off in offsets {
            let (_, checked) = approx_checked(&format!("{name} at {off}"), &v, &settings(off));
            runs += 1;
            against_optimum += checked as usize;
        }
    }
    assert!(runs >= 100, "ran {runs}");
    assert!(
        against_optimum >= 40,
        "only {against_optimum} of {runs} runs checked against the optimum"
    );
}

/// The reference: an independent exact integer program over inner
/// pole candidates of this bunny, scaled to a longest box edge of 1, found
/// 79 balls at 2.5% and 231 at 1%. Candidate sets differ a little; the
/// counts are printed, and the lower bound must not exceed the reference
/// by more than the candidate differences could explain.
#[test]
fn bunny_3485_beside_the_reference() {
    let v = load_valid("organic/bunny_closed_3485v.off");
    for (off, reference) in [("2.5%", 79), ("1%", 231)] {
        let a = approx(&v, &settings(off)).unwrap();
        assert_certified("bunny 3485", v.mesh(), &a);
        let r = &a.report;
        eprintln!(
            "bunny 3485 at {off}: hybrid {} greedy {:?} lower bound {} optimal {} (reference optimum {reference})",
            r.balls, r.greedy_balls, r.lower_bound, r.optimal
        );
        assert!(r.lower_bound as f64 <= reference as f64 * 1.1, "{r:?}");
        assert!(r.balls as f64 <= reference as f64 * 1.25, "{r:?}");
    }
}

#[test]
fn deterministic_across_thread_counts() {
    let v = load_valid("organic/bunny_closed_1839v.obj");
    let s = settings("1%");
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let a = approx(&v, &s).unwrap();
            serde_json::to_string(&a.balls).unwrap()
        })
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(2));
}

/// `--cover surface`: on every closed mesh each triangle (each part of it,
/// where the sampling cut it) lies inside one chosen ball (exact corner
/// test, brute force), so the whole surface is covered; the extra balls it
/// costs are printed.
#[test]
fn surface_cover_verifies_on_every_closed_mesh() {
    use ballcover::certify::coverage::triangles_not_in_one_ball;
    let (mut lines, mut against_optimum, mut brute) = (Vec::new(), 0, 0);
    for (name, v) in testdata::closed_meshes() {
        let vert = Settings {
            quality: None,
            ..settings("1%")
        };
        let surf = Settings {
            target: CoverTarget::Surface,
            quality: None,
            ..settings("1%")
        };
        let (a, checked) = approx_checked(&name, &v, &surf);
        against_optimum += checked as usize;
        // With the automatic sampling the input triangles were cut at the
        // spacing, and tightening leaves each triangle of the refined mesh
        // (made again here) held piece by piece: each of its parts after
        // `fit::UNION_LEVELS` midpoint cuts lies inside one ball, by brute
        // force; and the certified check on the mesh as given agrees.
        let m = v.mesh();
        let fine = match a.report.sampling.spacing {
            Some(sp) => ballcover::refine::split_long_edges(m, sp),
            None => m.clone(),
        };
        // (Brute force on the smaller ones: 64 parts a triangle.)
        if fine.triangles.len() <= 20_000 {
            let (pts, tris) = midpoint_parts(&fine, ballcover::fit::UNION_LEVELS);
            assert!(
                triangles_not_in_one_ball(&pts, &tris, &a.balls).is_empty(),
                "{name}"
            );
            brute += 1;
        }
        let c = ballcover::certify::surface::check_surface(
            &m.positions,
            &m.triangles,
            &a.balls,
            a.report.sampling.spacing,
        );
        assert!(c.covered(), "{name}: {c:?}");
        let b = approx(&v, &vert).unwrap();
        lines.push(format!(
            "{name}: vertices {} balls, surface {} balls (+{}), {} extra candidates",
            b.report.balls,
            a.report.balls,
            a.report.balls as i64 - b.report.balls as i64,
            a.report.surface_extra_candidates
        ));
    }
    eprintln!("{}", lines.join("\n"));
    assert!(
        against_optimum >= 15,
        "only {against_optimum} surface covers checked against the optimum"
    );
    assert!(
        brute >= 30,
        "only {brute} surface covers checked part by part"
    );
}

/// Every triangle of `m` cut `levels` times at its edge midpoints, as
/// separate triangles (corners repeated).
fn midpoint_parts(m: &TriMesh, levels: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mid = |p: [f64; 3], q: [f64; 3]| [0, 1, 2].map(|k| 0.5 * (p[k] + q[k]));
    let mut parts: Vec<[[f64; 3]; 3]> = m
        .triangles
        .iter()
        .map(|t| t.map(|i| m.positions[i as usize]))
        .collect();
    for _ in 0..levels {
        parts = parts
            .iter()
            .flat_map(|p| {
                let (ab, bc, ca) = (mid(p[0], p[1]), mid(p[1], p[2]), mid(p[2], p[0]));
                [[p[0], ab, ca], [ab, p[1], bc], [ca, bc, p[2]], [ab, bc, ca]]
            })
            .collect();
    }
    let pts = parts.iter().flatten().copied().collect();
    let tris = (0..parts.len() as u32)
        .map(|k| [3 * k, 3 * k + 1, 3 * k + 2])
        .collect();
    (pts, tris)
}

/// `--count N`: the result has at most N balls, and the search saw a
/// smaller offset (within 1%) with more than N.
#[test]
fn sphere_count_is_reached_on_a_bunny_and_a_robot_link() {
    use ballcover::pipeline::approx_count;
    for (rel, n) in [
        ("organic/bunny_closed_3485v.off", 100),
        ("robots/ur5e_collision/upperarm.obj", 8),
        ("robots/panda_collision/link3.stl", 5),
    ] {
        let v = load_valid(rel);
        let s = Settings {
            quality: None,
            ..Settings::default()
        };
        let (a, search) = approx_count(&v, &s, n).unwrap();
        assert!(a.report.balls <= n, "{rel}: {} balls", a.report.balls);
        assert_certified(rel, v.mesh(), &a);
        let below = search
            .steps
            .iter()
            .filter(|(p, k)| *p < search.offset_percent && *k > n)
            .map(|s| s.0)
            .fold(0.0, f64::max);
        assert!(below * 1.0101 >= search.offset_percent, "{rel}: {search:?}");
        eprintln!(
            "{rel}: at most {n} balls at offset {:.4}% -> {} balls",
            search.offset_percent, a.report.balls
        );
    }
    assert!(approx_count(
        &load_valid("robots/ur5e_collision/upperarm.obj"),
        &Settings::default(),
        0
    )
    .is_err());
}

/// `--time-limit` caps the command: the rows of `table` share one budget.
/// The first row (1%, a large component) spends more than the whole tiny
/// budget, so the second (0.1%, whose small components branch and bound
/// solves in milliseconds with any budget of its own) has none left and
/// solves nothing exactly.
#[test]
fn table_rows_share_one_time_budget() {
    use ballcover::pipeline::table;
    let v = load_valid("organic/bunny_closed_3485v.off");
    let mut s = Settings {
        quality: None,
        ..Settings::default()
    };
    let alone = table(&v, &s, &[Offset::Percent(0.1)]).unwrap();
    assert!(alone.rows[0].result.cover.stats.exact_solved > 0);
    // Well under the first row's cover alone (about 0.05 s on 2 cores).
    s.cover.time_limit_s = 0.01;
    let t = table(&v, &s, &[Offset::Percent(1.0), Offset::Percent(0.1)]).unwrap();
    assert!(
        t.rows[0].cover_seconds > 0.01,
        "{}",
        t.rows[0].cover_seconds
    );
    assert_eq!(t.rows[0].status, Status::TimeLimit);
    let second = &t.rows[1].result.cover;
    assert_eq!(
        second.stats.exact_solved, 0,
        "the second row got a budget of its own: {:?}",
        second.stats
    );
    assert_eq!(second.count, t.rows[1].hybrid);
    assert_eq!(t.rows[1].error, None);
}

/// The rounds over representative candidates (forced: every first round
/// qualifies, and every instance is thinned), on real meshes of several
/// kinds: certified as every result is, with the bound proven over every
/// candidate at most the one-shot solve's count, and the one-shot bound at
/// most the rounds' count (both bound the same optimum); the rounds'
/// report says how many candidates took part. Deterministic.
#[test]
fn rounds_over_representatives_are_certified_and_bound_the_optimum() {
    // Shared meshes, a CAD robot link, and a generated degenerate one: a
    // cube whose faces are refined into coplanar, cocircular lattices.
    // (Not overlapping shells: `assert_certified`'s oracle classifies by
    // ray parity, which calls the overlap outside; the pipeline's is the
    // winding number.)
    let cube =
        ballcover::refine::split_long_edges(&ballcover::shapes::cuboid([0.0; 3], [1.0; 3]), 0.08);
    let s0 = Settings::default();
    let mut cases: Vec<(String, ValidMesh, &str)> = [
        ("organic/bunny_closed_3485v.off", "3%"),
        ("genus/fertility_g4.off", "1%"),
        ("cad/fandisk_7229v.off", "2%"),
        ("thin/airplane_5400v.obj", "1%"),
        ("robots/panda_visual/link1.obj", "3%"),
    ]
    .into_iter()
    .map(|(rel, offset)| (rel.to_string(), load_valid(rel), offset))
    .collect();
    cases.push((
        "refined cube".into(),
        ValidMesh::new(cube, &s0).unwrap(),
        "5%",
    ));
    for (rel, v, offset) in cases {
        let once = approx(&v, &settings(offset)).unwrap();
        assert_certified(&format!("{rel} at {offset} at once"), v.mesh(), &once);
        let mut s = settings(offset);
        s.rounds.max_fraction = 1.0;
        s.rounds.direct_max_nonzeros = 0.0;
        s.rounds.thin_candidates_nonzeros = 0.0;
        let a = approx(&v, &s).unwrap();
        let name = format!("{rel} at {offset} in rounds");
        assert_certified(&name, v.mesh(), &a);
        let rounds = a.report.rounds.as_ref().expect("solved in rounds");
        let used = rounds.candidates.expect("over representatives");
        assert!(used < a.report.candidates, "{name}: {used}");
        assert!(a.report.lower_bound <= once.report.balls, "{name}");
        assert!(once.report.lower_bound <= a.report.balls, "{name}");
        assert_eq!(a.report.overhead_bounds.thm3, None, "{name}");
        let again = approx(&v, &s).unwrap();
        assert_eq!(again.balls, a.balls, "{name}");
        eprintln!(
            "{name}: {} balls (bound {}; once {} / {}), {used} of {} candidates, {:?}",
            a.report.balls,
            a.report.lower_bound,
            once.report.balls,
            once.report.lower_bound,
            a.report.candidates,
            rounds
        );
    }
}

/// The streaming pure greedy picks the balls the pure greedy picks on the
/// whole incidence matrix, on real meshes.
#[test]
fn streaming_greedy_is_the_pure_greedy() {
    for (rel, offset) in [
        ("organic/bunny_closed_3485v.off", "1%"),
        ("genus/fertility_g4.off", "3%"),
        ("cad/fandisk_7229v.off", "0.1%"),
    ] {
        let v = load_valid(rel);
        let s = settings(offset);
        let c = candidates(&v, &s).unwrap();
        let (inst, _) = cover_instance(&v, &c, s.target).unwrap();
        let g = ballcover::pipeline::rounds::streaming_greedy(&v.mesh().positions, &c);
        assert_eq!(g, ballcover::cover::greedy(&inst), "{rel} at {offset}");
    }
}
