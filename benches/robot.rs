//! Whole robots (issue 17): the per-link table of the shared Panda
//! (collision meshes, at 5 mm and at a budget of 100 balls) and of the
//! SO-ARM101 (5 mm), with wall times against the goals (Panda under 2 s,
//! SO-ARM101 under 5 s). Run with `cargo bench --bench robot`.

use std::path::PathBuf;
use std::time::Instant;

use ballcover::robot::{self, RobotSettings};
use ballcover::{testdata, Settings};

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
    let cases = [
        ("Panda, collision, --offset 5mm", &panda, None, 2.0),
        ("Panda, collision, --count 100", &panda, Some(100), 2.0),
        ("SO-ARM101, --offset 5mm", &so101, None, 5.0),
    ];
    for (what, path, count, goal) in cases {
        let settings = RobotSettings {
            count,
            packages: vec![package.clone()],
            pipeline: Settings {
                offset: five_mm,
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
        println!();
    }
}
