//! Tests of the set-cover stage: exact solver against exhaustive search,
//! bounds against the optimum, reductions, incidence against brute force,
//! determinism. Case counts: `BALLCOVER_CASES` (default 200).

use ballcover::cover::{
    greedy, incidence, reduce, solve, solve_exact, solve_with_progress, verify, verify_geometric,
    CoverError, CoverResult, CoverSettings, Instance, PickRule, Progress, Status,
};
use ballcover::geom::{dist2, Ball, Point3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod common;

fn cases() -> usize {
    std::env::var("BALLCOVER_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200)
}

/// Minimum cover size by trying every subset (m <= 20).
fn exhaustive(inst: &Instance) -> usize {
    let m = inst.num_balls();
    assert!(m <= 20 && inst.num_points() <= 64);
    let masks: Vec<u64> = (0..m)
        .map(|b| inst.ball_points(b).iter().fold(0u64, |a, &p| a | 1 << p))
        .collect();
    let all = if inst.num_points() == 64 {
        u64::MAX
    } else {
        (1u64 << inst.num_points()) - 1
    };
    let mut best = m;
    for s in 0u32..(1 << m) {
        let k = s.count_ones() as usize;
        if k >= best {
            continue;
        }
        let mut u = 0;
        for (b, mask) in masks.iter().enumerate() {
            if s >> b & 1 == 1 {
                u |= mask;
            }
        }
        if u == all {
            best = k;
        }
    }
    best
}

fn random_instance(rng: &mut ChaCha8Rng) -> Instance {
    let n = rng.gen_range(1..=24);
    let m = rng.gen_range(1..=14);
    let density = rng.gen_range(0.05..0.5);
    let mut lists: Vec<Vec<u32>> = (0..m)
        .map(|_| (0..n).filter(|_| rng.gen_bool(density)).collect())
        .collect();
    for p in 0..n {
        if !lists.iter().any(|l| l.contains(&p)) {
            let b = rng.gen_range(0..m);
            lists[b as usize].push(p);
        }
    }
    Instance::from_ball_lists(n as usize, &lists).unwrap()
}

fn random_unit(rng: &mut ChaCha8Rng) -> Point3 {
    loop {
        let v: Point3 = [
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        ];
        let n2 = dist2(v, [0.0; 3]);
        if n2 > 1e-6 && n2 <= 1.0 {
            let n = n2.sqrt();
            return [v[0] / n, v[1] / n, v[2] / n];
        }
    }
}

/// Points on a unit sphere (or a patch of it), balls tangent inside at some
/// of them, generators = the tangent point; points covered by none dropped.
struct Geo {
    points: Vec<Point3>,
    balls: Vec<Ball>,
    generators: Vec<Vec<u32>>,
    eps: f64,
}

/// The geometric instances (120 points, 400 balls) of the first
/// `cases().min(n)` draws from `seed` whose exact optimum is proven, with
/// their draw number and optimum; draw `i` is patchy when `i % 2 ==
/// patch_parity`.
fn proven_geometric(seed: u64, n: usize, patch_parity: usize) -> Vec<(usize, Instance, usize)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..cases().min(n))
        .filter_map(|i| {
            let g = random_geometric(&mut rng, 120, 400, i % 2 == patch_parity);
            let inst = incidence(&g.points, &g.balls, g.eps, &g.generators).unwrap();
            let exact = solve_exact(&inst, &CoverSettings::default());
            exact.proven.then_some((i, inst, exact.count))
        })
        .collect()
}

fn random_geometric(rng: &mut ChaCha8Rng, m: usize, n: usize, patch: bool) -> Geo {
    let mut pts: Vec<Point3> = Vec::new();
    while pts.len() < n {
        let p = random_unit(rng);
        if !patch || p[2] > 0.3 {
            pts.push(p);
        }
    }
    let m = m.min(n);
    let balls: Vec<Ball> = (0..m)
        .map(|i| {
            let r = rng.gen_range(0.2..0.8);
            let p = pts[i];
            Ball {
                center: [p[0] * (1.0 - r), p[1] * (1.0 - r), p[2] * (1.0 - r)],
                radius: r,
            }
        })
        .collect();
    let eps = rng.gen_range(0.0..0.1);
    // Keep points covered by some ball, with generator indices remapped.
    let keep: Vec<bool> = (0..n)
        .map(|j| {
            j < m
                || balls
                    .iter()
                    .any(|b| dist2(b.center, pts[j]) <= (b.radius + eps) * (b.radius + eps))
        })
        .collect();
    let points: Vec<Point3> = (0..n).filter(|&j| keep[j]).map(|j| pts[j]).collect();
    // The first m points are kept, so their new index is their old one.
    let generators = (0..m as u32).map(|i| vec![i]).collect();
    Geo {
        points,
        balls,
        generators,
        eps,
    }
}

fn check_result(inst: &Instance, r: &CoverResult, opt: usize, what: &str) {
    verify(inst, &r.chosen).unwrap_or_else(|e| panic!("{what}: not a cover: {e}"));
    assert_ne!(r.status, Status::InternalError, "{what}: {:?}", r.error);
    assert_eq!(r.error, None, "{what}");
    assert_eq!(r.count, r.chosen.len());
    assert!(
        r.chosen.windows(2).all(|w| w[0] < w[1]),
        "{what}: not sorted"
    );
    assert!(r.count >= opt, "{what}: count {} < optimum {opt}", r.count);
    assert!(
        r.lower_bound <= opt,
        "{what}: lower bound {} > optimum {opt}",
        r.lower_bound
    );
    let ob = &r.overhead_bounds;
    for (name, b) in [("lp", ob.lp), ("thm3", ob.thm3), ("thm4", ob.thm4)] {
        if let Some(b) = b {
            assert!(
                r.count - b <= opt,
                "{what}: {name} overhead {b} claims optimum >= {} > {opt}",
                r.count - b
            );
        }
    }
    if r.optimal {
        assert_eq!(r.count, opt, "{what}: claimed optimal");
        assert_eq!(r.status, Status::Optimal);
    }
    if let Some(g) = r.greedy_count {
        assert!(g >= opt);
    }
}

/// Settings that force greedy picks on tiny instances, so that the bounds
/// of Theorems 3 and 4 and the LP bound are exercised.
fn picky() -> CoverSettings {
    CoverSettings {
        exact_max_balls: 2,
        ..CoverSettings::default()
    }
}

/// As [`picky`], with Lagrangian picks reusing each solve for two picks.
fn picky_lagrangian() -> CoverSettings {
    CoverSettings {
        pick_rule: PickRule::Lagrangian,
        pick_lp_reuse: 2,
        ..picky()
    }
}

/// As [`picky`], in the anytime mode with a node budget (deterministic):
/// the interior-point LP bound and the large-neighbourhood search run on
/// every component the hybrid left with a gap.
fn picky_anytime() -> CoverSettings {
    CoverSettings {
        anytime: true,
        anytime_node_budget: 20_000,
        lns_free_balls: 3,
        ..picky()
    }
}

/// Solves in the anytime mode, collecting the progress reports, and checks
/// them: never a count below its bound, bounds at most the optimum, counts
/// never rising, and the result at most the last report.
fn solve_anytime(inst: &Instance, settings: &CoverSettings, opt: usize, what: &str) -> CoverResult {
    let reports = std::sync::Mutex::new(Vec::<Progress>::new());
    let r = solve_with_progress(inst, settings, &|p| reports.lock().unwrap().push(*p));
    let reports = reports.into_inner().unwrap();
    for p in &reports {
        assert!(p.count >= p.lower_bound, "{what}: report {p:?}");
        assert!(
            p.lower_bound <= opt,
            "{what}: report {p:?} above optimum {opt}"
        );
        assert!(p.count >= opt, "{what}: report {p:?} below optimum {opt}");
    }
    assert!(
        reports.windows(2).all(|w| w[1].count <= w[0].count),
        "{what}: {reports:?}"
    );
    if let Some(last) = reports.last() {
        assert!(r.count <= last.count, "{what}: {} after {last:?}", r.count);
    }
    check_result(inst, &r, opt, what);
    r
}

/// The anytime mode (issue 21) against exhaustive search: valid covers,
/// bounds (the interior-point LP among them) at most the optimum, reports
/// never below their bound, and with a node budget the same result twice.
#[test]
fn anytime_matches_exhaustive_random() {
    let mut rng = ChaCha8Rng::seed_from_u64(2121);
    let mut searched = 0;
    for i in 0..cases() {
        let inst = random_instance(&mut rng);
        let opt = exhaustive(&inst);
        let what = format!("case {i}");
        let a = solve_anytime(&inst, &picky_anytime(), opt, &what);
        let b = solve(&inst, &picky_anytime());
        assert_eq!(a.chosen, b.chosen, "{what}: not deterministic");
        assert_eq!(a.lower_bound, b.lower_bound, "{what}");
        searched += usize::from(a.stats.lns_neighbourhoods > 0);
    }
    assert!(searched > 0, "the search never ran");
}

/// The anytime mode on geometric instances, a few hundred balls: reports
/// and result checked as above against the exact optimum; its count is
/// never above the default run's.
#[test]
fn anytime_on_geometric_instances() {
    for (i, inst, exact) in proven_geometric(77, 20, 0) {
        let what = format!("geometric case {i}");
        let s = CoverSettings {
            anytime: true,
            anytime_node_budget: 50_000,
            exact_max_balls: 8,
            ..CoverSettings::default()
        };
        let a = solve_anytime(&inst, &s, exact, &what);
        let d = solve(
            &inst,
            &CoverSettings {
                exact_max_balls: 8,
                ..CoverSettings::default()
            },
        );
        assert!(
            a.count <= d.count,
            "{what}: {} > default {}",
            a.count,
            d.count
        );
        assert!(a.lower_bound >= d.lower_bound.min(a.count), "{what}");
    }
}

/// The first-order LP bound (forced onto small instances by
/// `ipm_max_nonzeros = 0`), in the anytime mode and in the default run:
/// the bounds stay at most the exact optimum and the runs are
/// deterministic with a node budget.
#[test]
fn first_order_bound_is_valid() {
    let mut solves = 0;
    for (i, inst, exact) in proven_geometric(2121, 16, 1) {
        let what = format!("geometric case {i}");
        let base = CoverSettings {
            exact_max_balls: 8,
            ipm_max_nonzeros: 0,
            small_search_node_budget: 0,
            pdlp_default_iterations: 256,
            ..CoverSettings::default()
        };
        let anytime = CoverSettings {
            anytime: true,
            anytime_node_budget: 2000,
            ..base.clone()
        };
        for s in [&base, &anytime] {
            let a = solve(&inst, s);
            check_result(&inst, &a, exact, &what);
            let b = solve(&inst, s);
            assert_eq!(a.chosen, b.chosen, "{what}: not deterministic");
            assert_eq!(a.lower_bound, b.lower_bound, "{what}");
            assert_eq!(a.stats.ipm_solves, 0, "{what}");
            solves += a.stats.pdlp_solves;
        }
    }
    assert!(solves > 0, "the first-order bound never ran");
}

/// The default small-instance search (`small_search_*`): it runs only
/// within both size limits and with a node budget, reports nothing, is
/// deterministic, and never gives more balls or a lower bound than the
/// hybrid alone; the bounds stay at most the exact optimum.
#[test]
fn small_search_follows_its_limits() {
    let mut searched = 0;
    for (i, inst, exact) in proven_geometric(2122, 20, 1) {
        let what = format!("geometric case {i}");
        let on = CoverSettings {
            exact_max_balls: 8,
            ..CoverSettings::default()
        };
        let reports = std::sync::Mutex::new(0usize);
        let a = solve_with_progress(&inst, &on, &|_| *reports.lock().unwrap() += 1);
        assert_eq!(
            *reports.lock().unwrap(),
            0,
            "{what}: reports without --time-limit"
        );
        check_result(&inst, &a, exact, &what);
        let b = solve(&inst, &on);
        assert_eq!(a.chosen, b.chosen, "{what}: not deterministic");
        assert_eq!(a.lower_bound, b.lower_bound, "{what}");
        assert!(
            a.stats.lns_nodes <= on.small_search_node_budget + on.lns_node_limit,
            "{what}: {} nodes",
            a.stats.lns_nodes
        );
        searched += usize::from(a.stats.lns_neighbourhoods > 0);
        let off = [
            CoverSettings {
                small_search_node_budget: 0,
                ..on.clone()
            },
            CoverSettings {
                small_search_max_balls: a.stats.reduced_balls.saturating_sub(1),
                ..on.clone()
            },
            CoverSettings {
                small_search_max_nonzeros: a.stats.reduced_nonzeros.saturating_sub(1),
                ..on.clone()
            },
        ];
        for s in &off {
            let h = solve(&inst, s);
            check_result(&inst, &h, exact, &what);
            if a.stats.reduced_balls > 0 {
                assert_eq!(h.stats.lns_nodes, 0, "{what}: searched beyond the limits");
                assert_eq!(h.stats.ipm_solves, 0, "{what}");
            }
            assert!(a.count <= h.count, "{what}: {} > {}", a.count, h.count);
            assert!(a.lower_bound >= h.lower_bound, "{what}");
        }
    }
    assert!(searched > 0, "the small search never ran");
}

#[test]
fn exact_matches_exhaustive_random() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut worse = 0;
    let mut swapped = 0;
    for case in 0..cases() {
        let inst = random_instance(&mut rng);
        let opt = exhaustive(&inst);
        let ex = solve_exact(&inst, &CoverSettings::default());
        assert!(ex.proven);
        assert_eq!(ex.count, opt, "case {case}");
        verify(&inst, &ex.chosen).unwrap();
        let r = solve(&inst, &CoverSettings::default());
        check_result(&inst, &r, opt, &format!("random case {case}"));
        assert!(r.optimal, "case {case}: small instance solved exactly");
        let p = solve(&inst, &picky());
        check_result(&inst, &p, opt, &format!("random case {case} (picky)"));
        let l = solve(&inst, &picky_lagrangian());
        check_result(
            &inst,
            &l,
            opt,
            &format!("random case {case} (Lagrangian picks)"),
        );
        let a = solve(
            &inst,
            &CoverSettings {
                pick_rule: PickRule::GreedyAllUncovered,
                ..picky()
            },
        );
        check_result(
            &inst,
            &a,
            opt,
            &format!("random case {case} (all-uncovered picks)"),
        );
        // The two-for-one swaps only ever shrink the cover and leave the
        // lower bounds alone (compared without the small-instance search,
        // which starts from either cover).
        let quiet = CoverSettings {
            small_search_node_budget: 0,
            ..picky()
        };
        let q = solve(&inst, &quiet);
        check_result(&inst, &q, opt, &format!("random case {case} (no search)"));
        let n = solve(
            &inst,
            &CoverSettings {
                swap_rounds: 0,
                ..quiet
            },
        );
        check_result(&inst, &n, opt, &format!("random case {case} (no swaps)"));
        assert!(
            q.count + q.stats.swaps <= n.count,
            "case {case}: at least one ball fewer per swap"
        );
        assert_eq!(q.lower_bound, n.lower_bound, "case {case}");
        swapped += q.stats.swaps;
        if p.count > p.greedy_count.unwrap() {
            worse += 1;
        }
    }
    println!("{swapped} two-for-one swaps in {} picky cases", cases());
    println!(
        "picky hybrid worse than greedy in {worse} of {} cases",
        cases()
    );
}

#[test]
fn exact_matches_exhaustive_geometric() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for case in 0..cases() {
        let m = rng.gen_range(1..=16);
        let n = rng.gen_range(m..=40);
        let g = random_geometric(&mut rng, m, n, case % 2 == 1);
        let inst = incidence(&g.points, &g.balls, g.eps, &g.generators).unwrap();
        if inst.num_points() > 64 {
            continue;
        }
        let opt = exhaustive(&inst);
        let ex = solve_exact(&inst, &CoverSettings::default());
        assert_eq!(ex.count, opt, "geometric case {case}");
        for settings in [CoverSettings::default(), picky(), picky_lagrangian()] {
            let r = solve(&inst, &settings);
            check_result(&inst, &r, opt, &format!("geometric case {case}"));
            let chk = verify_geometric(&g.points, &g.balls, g.eps, &g.generators, &r.chosen);
            assert_eq!(chk.result, Ok(()), "geometric case {case}");
        }
    }
}

#[test]
fn hybrid_versus_greedy_report() {
    // Larger random instances: report (do not assert) where hybrid loses.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut worse = Vec::new();
    let mut checked = 0;
    let n_cases = cases() / 4 + 1;
    for case in 0..n_cases {
        let n = rng.gen_range(50..300);
        let m = rng.gen_range(20..200);
        let mut lists: Vec<Vec<u32>> = (0..m)
            .map(|_| {
                let c = rng.gen_range(0..n);
                let w = rng.gen_range(1..15);
                (c..(c + w).min(n))
                    .chain((0..3).map(|_| rng.gen_range(0..n)))
                    .collect()
            })
            .collect();
        for p in 0..n {
            lists.push(vec![p, (p + 1) % n]);
        }
        let inst = Instance::from_ball_lists(n as usize, &lists).unwrap();
        let r = solve(&inst, &picky());
        verify(&inst, &r.chosen).unwrap();
        // The bounds against an independent exact solve, where its
        // components are small enough.
        if let Some(opt) = common::optimum(&inst, 22) {
            check_result(&inst, &r, opt, &format!("larger case {case}"));
            checked += 1;
        }
        let g = r.greedy_count.unwrap();
        if r.count > g {
            worse.push((case, r.count, g));
        }
    }
    assert!(
        checked * 4 >= n_cases,
        "only {checked} of {n_cases} bounds checked against the optimum"
    );
    println!("hybrid worse than greedy (case, hybrid, greedy): {worse:?} of {n_cases}");
}

#[test]
fn output_is_deterministic() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..cases() / 10 + 1 {
        let g = random_geometric(&mut rng, 200, 600, false);
        let a = incidence(&g.points, &g.balls, g.eps, &g.generators).unwrap();
        let b = incidence(&g.points, &g.balls, g.eps, &g.generators).unwrap();
        assert_eq!(a, b);
        for s in [CoverSettings::default(), picky(), picky_lagrangian()] {
            let (x, y) = (solve(&a, &s), solve(&b, &s));
            assert_eq!(x.chosen, y.chosen);
            assert_eq!(x.lower_bound, y.lower_bound);
            assert_eq!(x.overhead_bounds, y.overhead_bounds);
            assert_eq!(greedy(&a), greedy(&b));
        }
    }
}

#[test]
fn incidence_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..cases() / 10 + 1 {
        let n = rng.gen_range(1..2000);
        let pts: Vec<Point3> = (0..n)
            .map(|_| {
                [
                    rng.gen_range(0.0..1.0),
                    rng.gen_range(0.0..1.0),
                    rng.gen_range(0.0..1.0),
                ]
            })
            .collect();
        let m = rng.gen_range(1..100);
        let mut balls: Vec<Ball> = (0..m)
            .map(|_| Ball {
                center: [
                    rng.gen_range(0.0..1.0),
                    rng.gen_range(0.0..1.0),
                    rng.gen_range(0.0..1.0),
                ],
                radius: rng.gen_range(0.0..0.5),
            })
            .collect();
        // Make sure every point is covered: a zero-radius ball on it.
        balls.extend(pts.iter().map(|&p| Ball {
            center: p,
            radius: 0.0,
        }));
        let gens: Vec<Vec<u32>> = (0..balls.len())
            .map(|_| (0..2).map(|_| rng.gen_range(0..n as u32)).collect())
            .collect();
        let eps = rng.gen_range(0.0..0.05);
        let inst = incidence(&pts, &balls, eps, &gens).unwrap();
        let mut nnz = 0;
        for (i, b) in balls.iter().enumerate() {
            let r = b.radius + eps;
            let mut want: Vec<u32> = (0..n as u32)
                .filter(|&j| dist2(b.center, pts[j as usize]) <= r * r || gens[i].contains(&j))
                .collect();
            want.sort_unstable();
            assert_eq!(inst.ball_points(i), &want[..], "ball {i}");
            nnz += want.len();
        }
        assert_eq!(inst.nonzeros(), nnz);
    }
}

#[test]
fn generators_count_whatever_rounding_says() {
    let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    // Ball at the origin that by radius misses point 1, but point 1
    // generates it.
    let balls = [Ball {
        center: [0.0, 0.0, 0.0],
        radius: 1.0 - 1e-12,
    }];
    let inst = incidence(&pts, &balls, 0.0, &[vec![1]]).unwrap();
    assert_eq!(inst.ball_points(0), &[0, 1]);
}

#[test]
fn instance_errors() {
    assert_eq!(
        Instance::from_ball_lists(2, &[vec![0, 5]]),
        Err(CoverError::PointOutOfRange {
            ball: 0,
            point: 5,
            num_points: 2
        })
    );
    assert_eq!(
        Instance::from_ball_lists(3, &[vec![0], vec![2]]),
        Err(CoverError::Uncovered { point: 1 })
    );
    assert!(matches!(
        Instance::from_csr(2, vec![0, 3], vec![0, 1]),
        Err(CoverError::BadOffsets(_))
    ));
    let pts = [[0.0; 3]];
    let balls = [Ball {
        center: [5.0, 0.0, 0.0],
        radius: 1.0,
    }];
    assert_eq!(
        incidence(&pts, &balls, 0.0, &[]).unwrap_err(),
        CoverError::Uncovered { point: 0 }
    );
    assert!(matches!(
        incidence(&pts, &balls, -1.0, &[]),
        Err(CoverError::BadInput(_))
    ));
    assert!(matches!(
        incidence(&pts, &balls, 0.0, &[vec![], vec![]]),
        Err(CoverError::BadInput(_))
    ));
}

#[test]
fn rule1_point_in_one_ball_forces_it() {
    // Point 3 is only in ball 2.
    let inst = Instance::from_ball_lists(4, &[vec![0, 1], vec![1, 2], vec![2, 3]]).unwrap();
    let r = reduce(&inst);
    assert!(r.forced.contains(&2));
    assert!(r.stats.forced >= 1);
    assert!(!r.points.contains(&3) && !r.points.contains(&2));
}

#[test]
fn rule2_contained_ball_is_removed() {
    // Ball 0 = {0,1} inside ball 1 = {0,1,2}; ball 2 = {2,3}, ball 3 = {3, 0}
    // keep the rest from being forced right away... ball 0 must go.
    let inst =
        Instance::from_ball_lists(4, &[vec![0, 1], vec![0, 1, 2], vec![2, 3], vec![3, 0]]).unwrap();
    let r = reduce(&inst);
    assert!(r.stats.dominated_balls >= 1);
    assert!(!r.balls.contains(&0) && !r.forced.contains(&0));
}

#[test]
fn rule2_identical_balls_keep_lowest() {
    // Balls 1 and 3 have the same set; balls 0 and 2 as well.
    let inst =
        Instance::from_ball_lists(3, &[vec![0, 1], vec![1, 2], vec![0, 1], vec![2, 1]]).unwrap();
    let r = reduce(&inst);
    assert_eq!(r.stats.identical_balls, 2);
    // After merging, points 0 and 2 are each in one ball: both forced.
    assert_eq!(r.forced, vec![0, 1]);
}

#[test]
fn rule3_dominating_point_is_removed() {
    // A 4-cycle of pair balls plus point 4 in balls 0 and 1, whose ball set
    // {0,1} contains that of point 1 ({0,1})... make it strict: point 4 in
    // balls 0, 1, 2 contains point 1's {0, 1}.
    let inst = Instance::from_ball_lists(
        5,
        &[vec![0, 1, 4], vec![1, 2, 4], vec![2, 3, 4], vec![3, 0]],
    )
    .unwrap();
    let r = reduce(&inst);
    assert!(r.stats.dominated_points >= 1);
    assert!(!r.points.contains(&4));
    assert_eq!(r.forced, Vec::<u32>::new());
    assert_eq!(r.points, vec![0, 1, 2, 3]);
}

#[test]
fn rule3_identical_points_keep_lowest() {
    // Points 0 and 1 are in the same balls {0, 1}: point 1 goes.
    let inst = Instance::from_ball_lists(4, &[vec![0, 1, 2], vec![0, 1, 3], vec![2, 3]]).unwrap();
    let r = reduce(&inst);
    assert_eq!(r.stats.identical_points, 1);
    assert_eq!(r.points, vec![0, 2, 3]);
    assert_eq!(r.balls, vec![0, 1, 2]);
}

#[test]
fn settings_validate() {
    assert!(CoverSettings::default().validate().is_ok());
    let bad = CoverSettings {
        exact_node_limit: 0,
        ..CoverSettings::default()
    };
    assert!(bad.validate().is_err());
    let bad = CoverSettings {
        time_limit_s: f64::NAN,
        ..CoverSettings::default()
    };
    assert!(bad.validate().is_err());
}

/// Real instances whose components are small enough for the independent
/// exact solve: a node limit of 1 cuts branch and bound short there, so the
/// status must say so; a zero time budget likewise. The cover stays valid
/// and the bounds sound.
#[test]
fn limits_are_a_status_not_an_error() {
    use ballcover::settings::CoverTarget;
    use ballcover::{candidates::candidates, pipeline::cover_instance, testdata, Settings};
    for rel in [
        "robots/panda_collision/link2.stl",
        "robots/panda_collision/link5.stl",
    ] {
        let s = Settings {
            offset: "0.1%".parse().unwrap(),
            ..Settings::default()
        };
        let m = ballcover::mesh::load(&testdata::mesh_path(rel), None, &s).unwrap();
        let v = ballcover::mesh::ValidMesh::new(m, &s).unwrap();
        let c = candidates(&v, &s).unwrap();
        let (inst, _) = cover_instance(&v, &c, CoverTarget::Vertices).unwrap();
        let opt =
            common::optimum(&inst, 22).expect("components small enough to solve exhaustively");
        let tight = CoverSettings {
            exact_node_limit: 1,
            ..CoverSettings::default()
        };
        let r = solve(&inst, &tight);
        check_result(&inst, &r, opt, &format!("{rel}, node limit 1"));
        assert_eq!(r.status, Status::NodeLimit, "{rel}: {:?}", r.stats);
        assert!(r.stats.node_limit_hits > 0, "{rel}");
        assert!(!r.optimal, "{rel}");
        let zero = CoverSettings {
            time_limit_s: 0.0,
            ..CoverSettings::default()
        };
        let r = solve(&inst, &zero);
        check_result(&inst, &r, opt, &format!("{rel}, time limit 0"));
        assert!(
            matches!(r.status, Status::TimeLimit | Status::Optimal),
            "{rel}: {:?}",
            r.status
        );
    }
}

/// Real instances: the candidate balls of shared meshes at several offsets.
/// Every component the independent reductions leave with at most 20 balls
/// (and at least 3) is solved alone with each of `component_settings`, and
/// its bounds are checked against its exhaustive optimum; where every
/// component is that small, the whole instance is solved with each of
/// `whole_settings` and checked against the independent optimum too.
/// Returns the numbers of components and whole instances checked.
fn bounds_on_real_meshes(
    component_settings: &[CoverSettings],
    whole_settings: &[CoverSettings],
) -> (usize, usize) {
    use ballcover::settings::CoverTarget;
    use ballcover::{candidates::candidates, pipeline::cover_instance, testdata, Settings};
    let (mut components, mut whole) = (0, 0);
    for (name, v) in testdata::closed_meshes() {
        if v.mesh().positions.len() > 4000 {
            continue;
        }
        for off in ["0.1%", "1%", "3%"] {
            let s = Settings {
                offset: off.parse().unwrap(),
                quality: None,
                ..Settings::default()
            };
            let c = candidates(&v, &s).unwrap();
            for target in [CoverTarget::Vertices, CoverTarget::Surface] {
                let what = format!("{name} at {off} ({target:?})");
                let (inst, _) = cover_instance(&v, &c, target).unwrap();
                let split = common::reduce_and_split(&inst);
                let mut opt = Some(split.forced);
                for (k, comp) in split.components.iter().enumerate() {
                    let o = common::exhaustive(comp.points.len(), &comp.lists, 20);
                    opt = opt.zip(o).map(|(a, b)| a + b);
                    let (Some(o), true) = (o, comp.balls.len() >= 3) else {
                        continue;
                    };
                    let ci = comp.instance();
                    for settings in component_settings {
                        let r = solve(&ci, settings);
                        check_result(&ci, &r, o, &format!("{what}, component {k}"));
                    }
                    components += 1;
                }
                if let Some(opt) = opt {
                    for settings in whole_settings {
                        check_result(&inst, &solve(&inst, settings), opt, &what);
                    }
                    whole += 1;
                }
            }
        }
    }
    println!("{components} components and {whole} whole instances checked");
    (components, whole)
}

#[test]
fn bounds_hold_on_real_mesh_components() {
    let (components, whole) = bounds_on_real_meshes(
        &[picky(), picky_lagrangian(), picky_anytime()],
        &[CoverSettings::default(), picky()],
    );
    assert!(components >= 50, "only {components} components checked");
    assert!(whole >= 40, "only {whole} whole instances checked");
}

/// The same with the HiGHS engine: exact on the components, and with
/// greedy picks forced (`highs_max_balls: 2`) its LP bound from the duals.
#[cfg(feature = "highs")]
#[test]
fn highs_bounds_hold_on_real_mesh_components() {
    use ballcover::cover::Engine;
    let hs = CoverSettings {
        engine: Engine::Highs,
        ..CoverSettings::default()
    };
    let picky_hs = CoverSettings {
        highs_max_balls: 2,
        ..hs.clone()
    };
    let (components, whole) =
        bounds_on_real_meshes(&[hs.clone(), picky_hs.clone()], &[hs, picky_hs]);
    assert!(components >= 50, "only {components} components checked");
    assert!(whole >= 40, "only {whole} whole instances checked");
}

#[test]
fn six_cycle_lp_bound() {
    // Pairs around a 6-cycle: LP = 3 = optimum; with greedy picks forced,
    // the LP bound still proves the count.
    let lists: Vec<Vec<u32>> = (0..6).map(|i| vec![i, (i + 1) % 6]).collect();
    let inst = Instance::from_ball_lists(6, &lists).unwrap();
    let r = solve(&inst, &picky());
    assert!(r.greedy_picks >= 1);
    assert_eq!(r.count, 3);
    assert_eq!(r.lower_bound, 3);
    assert!(r.optimal);
    assert_eq!(r.overhead_bounds.lp, Some(0));
}

#[test]
fn empty_instances() {
    for inst in [
        Instance::from_ball_lists(0, &[]).unwrap(),
        Instance::from_ball_lists(0, &[vec![], vec![]]).unwrap(),
    ] {
        let r = solve(&inst, &CoverSettings::default());
        assert_eq!(r.count, 0);
        assert!(r.optimal);
        assert_eq!(solve_exact(&inst, &CoverSettings::default()).count, 0);
        assert!(greedy(&inst).is_empty());
    }
    let inst = incidence(&[], &[], 0.0, &[]).unwrap();
    assert_eq!(inst.nonzeros(), 0);
}

#[test]
fn result_serializes_with_report_keys() {
    let inst = Instance::from_ball_lists(3, &[vec![0, 1], vec![1, 2], vec![2]]).unwrap();
    let r = solve(&inst, &CoverSettings::default());
    let v = serde_json::to_value(&r).unwrap();
    for key in [
        "chosen",
        "count",
        "greedy_count",
        "greedy_picks",
        "forced_before_greedy",
        "lower_bound",
        "optimal",
        "status",
        "nonzeros",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    for key in ["lp", "thm3", "thm4"] {
        assert!(v["overhead_bounds"].get(key).is_some(), "missing {key}");
    }
}

#[test]
fn verify_geometric_margin() {
    let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    let balls = [Ball {
        center: [0.5, 0.0, 0.0],
        radius: 0.4,
    }];
    let chk = verify_geometric(&pts, &balls, 0.2, &[], &[0]);
    assert_eq!(chk.result, Ok(()));
    assert!((chk.worst_margin + 0.1).abs() < 1e-12);
    assert!(verify_geometric(&pts, &balls, 0.05, &[], &[0])
        .result
        .is_err());
    assert!(verify_geometric(&pts, &balls, 0.05, &[], &[3])
        .result
        .is_err());
}

#[test]
fn deterministic_on_a_larger_instance() {
    // Large enough for the parallel paths (incidence, reductions, the
    // Lagrangian evaluation above 100k nonzeros).
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let g = random_geometric(&mut rng, 3000, 3000, false);
    let inst = incidence(&g.points, &g.balls, 0.02, &g.generators).unwrap();
    assert!(inst.nonzeros() > 100_000, "{}", inst.nonzeros());
    for s in [
        CoverSettings::default(),
        CoverSettings {
            pick_rule: PickRule::Lagrangian,
            ..CoverSettings::default()
        },
    ] {
        let a = solve(&inst, &s);
        let b = solve(&inst, &s);
        verify(&inst, &a.chosen).unwrap();
        assert_eq!(a.chosen, b.chosen);
        assert_eq!(a.lower_bound, b.lower_bound);
        assert!(a.lower_bound <= a.count);
        let chk = verify_geometric(&g.points, &g.balls, 0.02, &g.generators, &a.chosen);
        assert_eq!(chk.result, Ok(()));
    }
}

/// Same instance and result on 1 and 2 threads, on an instance large enough
/// for every parallel path (chunked incidence, parallel transpose above 2^20
/// nonzeros, reductions, the Lagrangian evaluation).
#[test]
fn deterministic_across_thread_counts() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let g = random_geometric(&mut rng, 4000, 6000, false);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let inst = incidence(&g.points, &g.balls, 0.08, &g.generators).unwrap();
            let r = solve(&inst, &CoverSettings::default());
            (inst, r.chosen, r.lower_bound, r.overhead_bounds)
        })
    };
    let one = run(1);
    assert!(one.0.nonzeros() > 1 << 20, "{}", one.0.nonzeros());
    verify(&one.0, &one.1).unwrap();
    let two = run(2);
    assert!(one.0 == two.0, "instances differ");
    assert_eq!((&one.1, one.2, &one.3), (&two.1, two.2, &two.3));
}

/// The HiGHS engine: exact on small instances, every bound valid, picky
/// settings exercise the LP bound from HiGHS's duals.
#[cfg(feature = "highs")]
#[test]
fn highs_engine_matches_exhaustive() {
    use ballcover::cover::Engine;
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let hs = CoverSettings {
        engine: Engine::Highs,
        ..CoverSettings::default()
    };
    assert!(hs.validate().is_ok());
    for case in 0..cases() / 4 + 1 {
        let inst = random_instance(&mut rng);
        let opt = exhaustive(&inst);
        let r = solve(&inst, &hs);
        check_result(&inst, &r, opt, &format!("highs case {case}"));
        assert!(r.optimal, "case {case}: HiGHS solves small instances");
        let p = solve(
            &inst,
            &CoverSettings {
                highs_max_balls: 2,
                ..hs.clone()
            },
        );
        check_result(&inst, &p, opt, &format!("highs picky case {case}"));
    }
}

/// The HiGHS engine is there exactly in a build with the feature (CI runs
/// this file's `highs` tests in both builds).
#[test]
fn highs_engine_availability_follows_the_feature() {
    use ballcover::cover::Engine;
    assert!(Engine::BranchAndBound.available());
    assert_eq!(Engine::Highs.available(), cfg!(feature = "highs"));
    let s = CoverSettings {
        engine: Engine::Highs,
        ..CoverSettings::default()
    };
    assert_eq!(s.validate().is_ok(), cfg!(feature = "highs"));
}

#[cfg(not(feature = "highs"))]
#[test]
fn highs_engine_is_rejected_without_the_feature() {
    use ballcover::cover::Engine;
    let hs = CoverSettings {
        engine: Engine::Highs,
        ..CoverSettings::default()
    };
    assert!(hs.validate().is_err());
    // solve falls back to branch and bound.
    let inst = Instance::from_ball_lists(3, &[vec![0, 1], vec![1, 2], vec![2]]).unwrap();
    let r = solve(&inst, &hs);
    assert_eq!(r.count, 2);
    assert!(r.optimal);
}

/// On a real mesh at a large offset (the parallel, bucketed transpose with
/// many buckets), the incidence matrix equals the one built from its ball
/// lists by the plain constructor.
#[test]
fn incidence_on_a_mesh_matches_the_plain_construction() {
    use ballcover::mesh::{self, ValidMesh};
    use ballcover::settings::Offset;
    use ballcover::{testdata, Settings};
    let s = Settings::default();
    let m = mesh::load(
        &testdata::mesh_path("organic/bunny_closed_34834v.obj"),
        None,
        &s,
    )
    .unwrap();
    let v = ValidMesh::new(m, &s).unwrap();
    let c = ballcover::candidates::candidates(&v, &s).unwrap();
    let eps = Offset::Percent(2.0).length(v.report().bbox_longest_edge);
    let (balls, gens) = c.pole_balls();
    let inst = incidence(&v.mesh().positions, &balls, eps, &gens).unwrap();
    assert!(inst.nonzeros() > 1 << 22, "{}", inst.nonzeros());
    let lists: Vec<Vec<u32>> = (0..inst.num_balls())
        .map(|b| inst.ball_points(b).to_vec())
        .collect();
    let plain = Instance::from_ball_lists(inst.num_points(), &lists).unwrap();
    assert!(inst == plain);
}

/// The 3x3 windows of an `m` x `m` torus of points, one ball per point
/// (no reduction applies; with `m` a multiple of 3 the optimum is `m²/9`).
fn torus_windows(m: usize) -> Instance {
    let id = |i: usize, j: usize| ((i % m) * m + (j % m)) as u32;
    let lists: Vec<Vec<u32>> = (0..m * m)
        .map(|b| {
            let (i, j) = (b / m, b % m);
            let mut l: Vec<u32> = (0..9)
                .map(|k| id(i + m - 1 + k / 3, j + m - 1 + k % 3))
                .collect();
            l.sort_unstable();
            l
        })
        .collect();
    Instance::from_ball_lists(m * m, &lists).unwrap()
}

/// Regression (the scale bench: a million-point bunny at 0.00001% ran past
/// five minutes with the default 60 s limit): past the time limit, the
/// hybrid finished its large components pick by pick, each pick copying,
/// reducing and splitting the whole component. It now finishes what is
/// left with the plain greedy in one pass. Here on one component that no
/// reduction touches (3x3 windows on a torus of points, optimum m²/9):
/// with no time at all, and with a little, the result is a cover with
/// sound bounds, reported as a time limit (or proven optimal), the same on
/// a second run, and the greedy picks account for every ball (Theorem 3).
/// The time it saves is the scale bench's to show.
#[test]
fn a_time_limit_finishes_a_large_component_with_the_plain_greedy() {
    let m = 150usize;
    let inst = torus_windows(m);
    let opt = m * m / 9;
    for limit in [0.0, 0.02] {
        let s = CoverSettings {
            time_limit_s: limit,
            ..CoverSettings::default()
        };
        let r = solve(&inst, &s);
        let what = format!("torus {m}x{m}, time limit {limit} s");
        check_result(&inst, &r, opt, &what);
        // The plain greedy tiles this torus perfectly, and the share bound
        // proves it: optimal is the better status then.
        assert!(
            matches!(r.status, Status::TimeLimit | Status::Optimal),
            "{what}: {:?}",
            r.status
        );
        assert_eq!(r.stats.components, 1, "{what}: one component");
        assert!(
            r.greedy_picks + r.forced_before_greedy >= r.count - r.stats.swaps,
            "{what}"
        );
        assert_eq!(solve(&inst, &s).chosen.len(), r.count, "{what}");
    }
}

/// A component of at least `batch_min_balls` balls takes its greedy picks
/// in batches (issue 19: one pick at a time, each with a reduction and a
/// split of the whole component, is quadratic on a million points). On
/// the torus of 3x3 windows (no reduction applies), batched and one at a
/// time both give valid covers with sound bounds, the same on a second
/// run, and here both tile the torus: the optimum.
#[test]
fn a_large_component_takes_its_greedy_picks_in_batches() {
    let m = 90usize;
    let inst = torus_windows(m);
    let opt = m * m / 9;
    // The largest limits never batch (and do not overflow).
    for (batch_min_balls, batch_min_cover, batched) in
        [(0, 0, true), (usize::MAX, 0, false), (0, usize::MAX, false)]
    {
        let s = CoverSettings {
            batch_min_balls,
            batch_min_cover,
            ..CoverSettings::default()
        };
        let r = solve(&inst, &s);
        let what = format!("torus {m}x{m}, batch limits {batch_min_balls} {batch_min_cover}");
        check_result(&inst, &r, opt, &what);
        assert_eq!(r.count, opt, "{what}");
        assert_eq!(r.stats.batches > 0, batched, "{what}");
        assert_eq!(solve(&inst, &s).chosen, r.chosen, "{what}");
    }
}
