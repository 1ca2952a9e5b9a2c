//! The set-cover solver on small instances (at most 12 balls, 24 points,
//! every point covered), against an exhaustive minimum over all 2^12
//! subsets: `verify` accepts the choice, `lower_bound <= OPT <= count`,
//! `optimal` implies `count == OPT`, every reported overhead bound is at
//! least `count - OPT`, and the same holds for `solve_exact` and `greedy`.
//!
//! Input: byte 0 = points (1..=24), byte 1 = balls (1..=12), byte 2 =
//! settings variant, then 3 bytes per ball (a bit mask over the points).
//! A point no ball lists is added to ball `point % balls`. Variant 0 is
//! `CoverSettings::default()` (always run); the others force the greedy
//! path (`exact_max_balls = 0`), the Lagrangian pick, no LP bound, or a
//! tiny node limit.

use ballcover::cover::{
    greedy, solve, solve_exact, verify, CoverSettings, Instance, PickRule, Status,
};

fn optimum(masks: &[u32], all: u32) -> usize {
    let nb = masks.len();
    let mut best = nb;
    for s in 0u32..(1 << nb) {
        let k = s.count_ones() as usize;
        if k >= best {
            continue;
        }
        let mut cov = 0;
        for (b, &m) in masks.iter().enumerate() {
            if s >> b & 1 == 1 {
                cov |= m;
            }
        }
        if cov == all {
            best = k;
        }
    }
    best
}

fn covered(masks: &[u32], chosen: &[u32], all: u32) -> bool {
    chosen.iter().fold(0, |c, &b| c | masks[b as usize]) == all
}

fn check_solve(
    inst: &Instance,
    masks: &[u32],
    all: u32,
    opt: usize,
    settings: &CoverSettings,
    what: &str,
) {
    let res = solve(inst, settings);
    let ctx = format!("{what}: masks {masks:x?} opt {opt} result {res:?}");
    assert!(verify(inst, &res.chosen).is_ok(), "verify failed: {ctx}");
    assert!(
        covered(masks, &res.chosen, all),
        "brute-force coverage failed: {ctx}"
    );
    assert!(
        res.chosen.windows(2).all(|w| w[0] < w[1]),
        "chosen not sorted/unique: {ctx}"
    );
    assert!(
        res.chosen.iter().all(|&b| (b as usize) < masks.len()),
        "{ctx}"
    );
    assert_eq!(res.count, res.chosen.len(), "{ctx}");
    assert!(
        res.lower_bound <= opt,
        "lower bound above the optimum: {ctx}"
    );
    assert!(opt <= res.count, "count below the optimum: {ctx}");
    if res.optimal {
        assert_eq!(res.count, opt, "claimed optimal: {ctx}");
    }
    assert_eq!(res.optimal, res.status == Status::Optimal, "{ctx}");
    if let Some(g) = res.greedy_count {
        assert!(g >= opt, "{ctx}");
    }
    let over = res.count - opt;
    let b = &res.overhead_bounds;
    for (name, v) in [("lp", b.lp), ("thm3", b.thm3), ("thm4", b.thm4)] {
        if let Some(v) = v {
            assert!(
                v >= over,
                "{name} overhead bound {v} < true overhead {over}: {ctx}"
            );
        }
    }
    assert!(res.count - res.lower_bound >= over, "{ctx}");
}

/// The target's whole check on one input (panics on a failed property).
pub fn check(data: &[u8]) {
    if data.len() < 3 {
        return;
    }
    let np = 1 + (data[0] % 24) as usize;
    let nb = 1 + (data[1] % 12) as usize;
    let variant = data[2];
    let all: u32 = (1u32 << np) - 1;
    let mut masks: Vec<u32> = (0..nb)
        .map(|b| {
            let q = data.get(3 + 3 * b..6 + 3 * b).unwrap_or(&[0, 0, 0]);
            (q[0] as u32 | (q[1] as u32) << 8 | (q[2] as u32) << 16) & all
        })
        .collect();
    for p in 0..np {
        if masks.iter().all(|m| m >> p & 1 == 0) {
            masks[p % nb] |= 1 << p;
        }
    }
    let lists: Vec<Vec<u32>> = masks
        .iter()
        .map(|&m| (0..np as u32).filter(|&p| m >> p & 1 == 1).collect())
        .collect();
    let inst = Instance::from_ball_lists(np, &lists).expect("a valid instance");
    assert_eq!((inst.num_points(), inst.num_balls()), (np, nb));
    let opt = optimum(&masks, all);

    let g = greedy(&inst);
    assert!(
        verify(&inst, &g).is_ok() && covered(&masks, &g, all),
        "greedy: {masks:x?} {g:?}"
    );
    assert!(g.len() >= opt);

    let def = CoverSettings::default();
    check_solve(&inst, &masks, all, opt, &def, "default");

    let ex = solve_exact(&inst, &def);
    assert!(
        verify(&inst, &ex.chosen).is_ok() && covered(&masks, &ex.chosen, all),
        "exact: {masks:x?} {ex:?}"
    );
    assert!(
        ex.lower_bound <= opt && opt <= ex.count,
        "exact: {masks:x?} opt {opt} {ex:?}"
    );
    if ex.proven {
        assert_eq!(ex.count, opt, "exact proven: {masks:x?} {ex:?}");
    }

    let other = match variant % 5 {
        0 => return,
        1 => CoverSettings {
            exact_max_balls: 0,
            ..def
        },
        2 => CoverSettings {
            exact_max_balls: 0,
            pick_rule: PickRule::Lagrangian,
            ..def
        },
        3 => CoverSettings {
            exact_max_balls: 0,
            lp_bound: false,
            remove_redundant: variant & 8 != 0,
            swap_rounds: (variant >> 4) as usize % 3,
            ..def
        },
        _ => CoverSettings {
            exact_node_limit: 1 + (variant >> 3) as u64,
            exact_lp_iterations: (variant >> 4) as usize,
            ..def
        },
    };
    check_solve(&inst, &masks, all, opt, &other, "variant");
}
