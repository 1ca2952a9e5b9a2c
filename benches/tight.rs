//! Tight, whole covers of coarse robot links (issue 22): on the 17 shared
//! collision links at 8 and 20 balls, `--cover surface` with the default
//! sampling and shrinking, beside SphereTree's figures from the issue
//! (`makeTreeMedial`, its README's settings, measured with
//! `shared/tools/quality.py`). Prints per row: the surface check on the
//! mesh as given (certified, not sampled), the max protrusion and the
//! excess volume (our own sampled metrics, lengths in % of the link's
//! bounding-box diagonal), the time, and whether the row is at most
//! SphereTree's on both. Then the goals: rows at most SphereTree's on both
//! (goal: 30 of 34), lower on average, every row under 1 s.
//! Run with `cargo bench --bench tight`.

use std::time::Instant;

use ballcover::certify::verify::{verify_cover, VerifySettings};
use ballcover::mesh::{self, ValidMesh};
use ballcover::settings::CoverTarget;
use ballcover::{pipeline, testdata, Settings};

/// SphereTree's (max protrusion % of the diagonal, excess) on one link at
/// 8 and at 20 balls; `None` where it crashed.
type Figures = [Option<(f64, f64)>; 2];

/// SphereTree on each link, from the table.
const SPHERETREE: [(&str, Figures); 17] = [
    (
        "panda_collision/finger.stl",
        [Some((9.6, 0.83)), Some((6.5, 0.61))],
    ),
    (
        "panda_collision/hand.stl",
        [Some((7.2, 0.77)), Some((4.3, 0.39))],
    ),
    (
        "panda_collision/link0.stl",
        [Some((10.2, 0.81)), Some((6.1, 0.48))],
    ),
    (
        "panda_collision/link1.stl",
        [Some((6.6, 0.45)), Some((3.9, 0.24))],
    ),
    (
        "panda_collision/link2.stl",
        [Some((6.2, 0.53)), Some((4.1, 0.27))],
    ),
    (
        "panda_collision/link3.stl",
        [Some((6.2, 0.43)), Some((3.9, 0.25))],
    ),
    (
        "panda_collision/link4.stl",
        [Some((5.9, 0.43)), Some((3.9, 0.27))],
    ),
    (
        "panda_collision/link5.stl",
        [Some((6.1, 0.58)), Some((3.7, 0.29))],
    ),
    (
        "panda_collision/link6.stl",
        [Some((7.3, 0.54)), Some((4.6, 0.30))],
    ),
    ("panda_collision/link7.stl", [None, None]),
    (
        "ur5e_collision/base.obj",
        [Some((11.0, 0.93)), Some((6.6, 0.51))],
    ),
    (
        "ur5e_collision/forearm.obj",
        [Some((6.1, 0.95)), Some((4.5, 0.61))],
    ),
    (
        "ur5e_collision/shoulder.obj",
        [Some((9.3, 0.54)), Some((5.6, 0.36))],
    ),
    (
        "ur5e_collision/upperarm.obj",
        [Some((6.0, 0.68)), Some((4.6, 0.53))],
    ),
    (
        "ur5e_collision/wrist1.obj",
        [Some((7.9, 0.53)), Some((4.9, 0.32))],
    ),
    (
        "ur5e_collision/wrist2.obj",
        [Some((8.7, 0.51)), Some((5.0, 0.30))],
    ),
    (
        "ur5e_collision/wrist3.obj",
        [Some((9.2, 0.68)), Some((6.0, 0.39))],
    ),
];

fn main() {
    println!(
        "| link | balls | SphereTree protr / excess | ballcover balls | surface (certified) | protr max | excess | points | s | at most SphereTree |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let (mut rows, mut met, mut under_1s) = (0, 0, 0);
    let (mut sum_ours, mut sum_st) = ([0.0; 2], [0.0; 2]);
    for (rel, st) in SPHERETREE {
        let s0 = Settings::default();
        let path = testdata::mesh_path(&format!("robots/{rel}"));
        let m = mesh::load(&path, None, &s0).expect("a shared link");
        let v = ValidMesh::new(m, &s0).expect("an accepted link");
        let r = v.report();
        let diag = ballcover::geom::dist2(r.bbox_min, r.bbox_max).sqrt();
        for (k, n) in [8usize, 20].into_iter().enumerate() {
            let s = Settings {
                target: CoverTarget::Surface,
                ..Settings::default()
            };
            let t = Instant::now();
            let (a, _) = pipeline::approx_count(&v, &s, n).expect("a cover");
            let secs = t.elapsed().as_secs_f64();
            let mm = v.mesh();
            let verdict = verify_cover(
                &mm.positions,
                &mm.triangles,
                &a.balls,
                &VerifySettings {
                    surface: true,
                    inside: pipeline::inside_rule(&v),
                    spacing: a.report.sampling.spacing,
                    ..VerifySettings::default()
                },
            );
            let c = verdict.surface_check.as_ref().expect("a surface check");
            let q = a.report.quality.as_ref().expect("metrics");
            let protr = 100.0 * q.max_protrusion / diag;
            let beside = match st[k] {
                Some((p, e)) => {
                    rows += 1;
                    sum_ours[0] += protr;
                    sum_ours[1] += q.excess_volume;
                    sum_st[0] += p;
                    sum_st[1] += e;
                    let ok = protr <= p && q.excess_volume <= e;
                    met += ok as usize;
                    (format!("{p:.1} / {e:.2}"), if ok { "yes" } else { "no" })
                }
                None => ("crashed".to_string(), "-"),
            };
            under_1s += (secs < 1.0) as usize;
            println!(
                "| {rel} | {n} | {} | {} | {} | {protr:.1} | {:.2} | {} | {secs:.2} | {} |",
                beside.0,
                a.report.balls,
                if verdict.valid && c.covered() {
                    "100%".to_string()
                } else {
                    format!("NOT ({} bare, {} undecided)", c.uncovered, c.undecided)
                },
                q.excess_volume,
                a.report.points,
                beside.1,
            );
        }
    }
    let avg = |x: f64| x / rows.max(1) as f64;
    println!();
    println!(
        "rows at most SphereTree on both: {met} of {rows} (goal 30 of 34): {}",
        if met >= 30 { "ok" } else { "MISSED" }
    );
    println!(
        "average protrusion {:.2} vs SphereTree {:.2}, excess {:.3} vs {:.3}: {}",
        avg(sum_ours[0]),
        avg(sum_st[0]),
        avg(sum_ours[1]),
        avg(sum_st[1]),
        if sum_ours[0] < sum_st[0] && sum_ours[1] < sum_st[1] {
            "ok"
        } else {
            "MISSED"
        }
    );
    println!(
        "rows under 1 s: {under_1s} of 34: {}",
        if under_1s == 34 { "ok" } else { "MISSED" }
    );
}
