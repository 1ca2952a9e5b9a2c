//! Whole robots (issue 17): the per-link table of the shared Panda
//! (collision meshes, at 5 mm and at a budget of 100 balls) and of the
//! SO-ARM101 (5 mm), with wall times against the goals (Panda under 2 s,
//! SO-ARM101 under 5 s), and for the SO-ARM101 the same run with the set
//! cover solved once over all points (`Settings::rounds` off), with where
//! the time goes. Run with `cargo bench --bench robot`.

use std::path::PathBuf;
use std::time::Instant;

use ballcover::robot::{self, RobotResult, RobotSettings};
use ballcover::settings::RoundSettings;
use ballcover::{testdata, Settings};

/// The pipeline's stage times summed over the links (each link's own wall
/// time: links run two at a time, so the sums exceed the robot's wall).
fn stages(result: &RobotResult) -> String {
    let mut sums = [0.0f64; 9];
    for l in &result.links {
        sums[0] += 1e3 * l.prepare_seconds;
        if let Some(t) = &l.timings_ms {
            for (k, v) in [
                t.delaunay,
                t.voronoi,
                t.label,
                t.candidates,
                t.incidence,
                t.cover,
                t.quality,
                t.verify,
            ]
            .into_iter()
            .enumerate()
            {
                sums[k + 1] += v;
            }
        }
    }
    let names = [
        "read+check",
        "delaunay",
        "voronoi",
        "label",
        "candidates",
        "incidence",
        "cover",
        "quality",
        "verify",
    ];
    names
        .iter()
        .zip(sums)
        .map(|(n, v)| format!("{n} {:.2} s", v / 1e3))
        .collect::<Vec<_>>()
        .join(", ")
}

fn main() {
    let robots = testdata::data_dir().join("../robots");
    let package = (
        "example-robot-data".to_string(),
        robots.join("example-robot-data"),
    );
    let panda: PathBuf = robots.join("example-robot-data/robots/panda_description/urdf/panda.urdf");
    let so101: PathBuf =
        robots.join("example-robot-data/robots/so_arm_description/urdf/so101.urdf");
    let five_mm = robot::parse_length("5mm").expect("a length");
    let once = RoundSettings {
        cell_of_offset: 0.0,
        ..RoundSettings::default()
    };
    let cases = [
        ("Panda, collision, --offset 5mm", &panda, None, 2.0, None),
        (
            "Panda, collision, --count 100",
            &panda,
            Some(100),
            2.0,
            None,
        ),
        ("SO-ARM101, --offset 5mm", &so101, None, 5.0, None),
        (
            "SO-ARM101, --offset 5mm, one set cover over all points (rounds off)",
            &so101,
            None,
            5.0,
            Some(once),
        ),
    ];
    for (what, path, count, goal, rounds) in cases {
        let settings = RobotSettings {
            count,
            packages: vec![package.clone()],
            pipeline: Settings {
                offset: five_mm,
                rounds: rounds.unwrap_or_default(),
                ..Settings::default()
            },
            ..RobotSettings::default()
        };
        let t = Instant::now();
        let (_, result) = robot::spherize_file(path, &settings).expect("the robot is covered");
        let wall = t.elapsed().as_secs_f64();
        println!(
            "== {what}: {wall:.2} s wall (goal {goal} s: {})",
            if wall < goal { "met" } else { "missed" }
        );
        print!("{}", robot::write::table(&result));
        let bound: usize = result.links.iter().map(|l| l.lower_bound).sum();
        println!(
            "lower bounds sum to {bound}; per-link stage times summed: {}",
            stages(&result)
        );
        for l in &result.links {
            if let Some(r) = &l.rounds {
                println!(
                    "  {}: {} rounds, {} then {} of {} points",
                    l.name, r.rounds, r.first_points, r.final_points, l.points
                );
            }
        }
        println!();
    }
}
