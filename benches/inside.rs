//! Inside/outside by the paper's exact ray shooting against the generalized
//! winding number (issue 15): on each mesh, the labelling time of both
//! methods (the pole search, and the preparation beyond the Delaunay
//! construction it runs beside), their ratio against the goal (winding at
//! most 2x exact on the bunny and the dragon), and the ball counts at 1%
//! (they should agree closely on a valid mesh). The last rows are meshes
//! only the winding path takes. Prints a table; `BALLCOVER_BENCH_RUNS` sets
//! the runs per cell (the median by labelling time is shown).

use ballcover::candidates::{candidates, CandidateStats};
use ballcover::mesh::{self, InsideMethod, ValidMesh};
use ballcover::settings::InsideChoice;
use ballcover::{pipeline, testdata, Settings};

/// The labelling cost: the pole search plus what its preparation adds
/// beyond the Delaunay construction it runs beside.
fn labelling_ms(st: &CandidateStats) -> f64 {
    let t = &st.timings_ms;
    t.label + (t.prepare - t.delaunay).max(0.0)
}

fn run(m: &mesh::TriMesh, choice: InsideChoice, runs: usize) -> Option<(CandidateStats, usize)> {
    let s = Settings {
        inside: choice,
        ..Settings::default()
    };
    let mut all: Vec<CandidateStats> = (0..runs)
        .map(|_| {
            let v = ValidMesh::new(m.clone(), &s).ok()?;
            Some(candidates(&v, &s).expect("candidates").stats)
        })
        .collect::<Option<_>>()?;
    all.sort_by(|a, b| labelling_ms(a).total_cmp(&labelling_ms(b)));
    let v = ValidMesh::new(m.clone(), &s).ok()?;
    let s = Settings { quality: None, ..s };
    let balls = pipeline::approx(&v, &s).expect("approx").report.balls;
    Some((all.swap_remove(runs / 2), balls))
}

fn main() {
    let runs: usize = std::env::var("BALLCOVER_BENCH_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    println!(
        "{:<46} {:>7} {:>9} {:>11} {:>9} {:>11} {:>7} {:>6} {:>11} {:>11}",
        "mesh",
        "points",
        "exact ms",
        "(search ms)",
        "wind. ms",
        "(search ms)",
        "ratio",
        "goal",
        "balls exact",
        "balls wind."
    );
    let s = Settings::default();
    let robots = testdata::data_dir().join("../robots/example-robot-data/robots");
    let so101 = robots.join("so_arm_description/meshes/so101");
    let mut rows: Vec<(String, std::path::PathBuf, bool)> = [
        "organic/bunny_closed_34834v.obj",
        "organic/dragon_closed_50000v.obj",
        "robots/panda_visual/link1.obj",
        "cad/adis16480_g24.stl",
    ]
    .iter()
    .map(|r| (r.to_string(), testdata::mesh_path(r), true))
    .collect();
    rows.extend(
        [
            "multibody/duck_vhacd_5hulls.obj",
            "broken/teapot_open.stl",
            "broken/cow_nonmanifold_edge.off",
        ]
        .iter()
        .map(|r| (r.to_string(), testdata::mesh_path(r), false)),
    );
    rows.push((
        "so101/moving_jaw_so101_v1.stl".into(),
        so101.join("moving_jaw_so101_v1.stl"),
        false,
    ));
    for (name, path, goal) in rows {
        let m = mesh::load(&path, None, &s).unwrap_or_else(|e| panic!("{name}: {e}"));
        let exact = run(&m, InsideChoice::Exact, runs);
        let winding = run(&m, InsideChoice::Winding, runs).expect("the winding path takes it");
        let v = ValidMesh::new(m.clone(), &s).expect("accepted");
        assert_eq!(v.inside() == InsideMethod::Exact, exact.is_some(), "{name}");
        let (w, wb) = &winding;
        let cell = |x: &Option<(CandidateStats, usize)>,
                    f: &dyn Fn(&CandidateStats, usize) -> String| {
            x.as_ref().map_or("-".to_string(), |(st, b)| f(st, *b))
        };
        let ratio = exact
            .as_ref()
            .map(|(e, _)| labelling_ms(w) / labelling_ms(e));
        println!(
            "{:<46} {:>7} {:>9} {:>11} {:>9.1} {:>11.1} {:>7} {:>6} {:>11} {:>11}",
            name,
            w.points,
            cell(&exact, &|st, _| format!("{:.1}", labelling_ms(st))),
            cell(&exact, &|st, _| format!("{:.1}", st.timings_ms.label)),
            labelling_ms(w),
            w.timings_ms.label,
            ratio.map_or("-".into(), |r| format!("{r:.2}x")),
            match (goal, ratio) {
                (true, Some(r)) if r <= 2.0 => "met",
                (true, Some(_)) => "MISSED",
                _ => "-",
            },
            cell(&exact, &|_, b| b.to_string()),
            wb
        );
    }
}
