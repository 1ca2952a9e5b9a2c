//! The candidate stage (Delaunay, labelling, poles, balls) on the bunny and
//! the dragon: prints a table. Goals (Poles issue): at most 0.3 s for the
//! bunny and 0.5 s for the dragon on 2 cores, labelling at most 30% of it.
//! Columns: `delaunay` (single threaded); `prepare`, the self-intersection
//! search and corner index, which run on the other core meanwhile;
//! `voronoi`, circumcentres and each point's Voronoi vertices by distance;
//! `labels` (free Voronoi edges, ray shooting, Lemma 2, pole search);
//! `balls`; `total`, the wall time of the stage; `label%` = labels / total;
//! `+prep%` also counts the time `prepare` outlasts Delaunay (the
//! labeller's preparation then delays the stage); then the rays shot, the sample points they went to, and the labels given
//! by Lemma 2 and along free Voronoi edges.
//! `BALLCOVER_BENCH_RUNS` sets the runs per mesh (the table shows the
//! median run by total time).

use ballcover::candidates::{candidates, CandidateStats};
use ballcover::mesh::{self, ValidMesh};
use ballcover::{testdata, Settings};

fn main() {
    let runs: usize = std::env::var("BALLCOVER_BENCH_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let s = Settings::default();
    println!(
        "{:<34} {:>7} {:>8} {:>6} {:>9} {:>8} {:>8} {:>9} {:>8} {:>9} {:>7} {:>7} {:>7} {:>8} {:>7} {:>9} {:>6}",
        "mesh",
        "points",
        "voronoi",
        "v/pt",
        "delaunay",
        "prepare",
        "voronoi",
        "labels",
        "balls",
        "total ms",
        "label%",
        "+prep%",
        "rays",
        "targets",
        "lemma2",
        "free-edge",
        "rounds"
    );
    for rel in [
        "organic/bunny_closed_34834v.obj",
        "organic/dragon_closed_50000v.obj",
        "robots/panda_visual/link1.obj",
        "cad/adis16480_g24.stl",
    ] {
        let m = mesh::load(&testdata::mesh_path(rel), None, &s).expect("readable");
        // A fresh `ValidMesh` per run: it caches the self-intersection
        // search, which a real run pays once.
        let mut all: Vec<CandidateStats> = (0..runs)
            .map(|_| {
                let v = ValidMesh::new(m.clone(), &s).expect("valid");
                candidates(&v, &s).expect("candidates").stats
            })
            .collect();
        let total = |st: &CandidateStats| st.timings_ms.total;
        all.sort_by(|a, b| total(a).total_cmp(&total(b)));
        let st = &all[all.len() / 2];
        let t = &st.timings_ms;
        println!(
            "{:<34} {:>7} {:>8} {:>6.2} {:>9.1} {:>8.1} {:>8.1} {:>9.1} {:>8.1} {:>9.1} {:>6.0}% {:>6.0}% {:>7} {:>8} {:>7} {:>9} {:>6}",
            rel,
            st.points,
            st.voronoi_vertices,
            st.voronoi_vertices as f64 / st.points as f64,
            t.delaunay,
            t.prepare,
            t.voronoi,
            t.label,
            t.candidates,
            total(st),
            100.0 * t.label / total(st),
            100.0 * (t.label + (t.prepare - t.delaunay).max(0.0)) / total(st),
            st.labels.at_point + st.labels.hit_triangle,
            st.ray_targets,
            st.lemma2_labels,
            st.labels.free_edges,
            st.rounds
        );
    }
    println!("threads: {}", rayon::current_num_threads());
}
