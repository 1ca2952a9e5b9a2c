//! `ballcover batch` (issue 19, "Many meshes in one run"): the summary
//! against single `approx` runs on shared meshes, bad meshes reported while
//! the rest are done, resuming, unique output names, and the same summary
//! whatever `--jobs` is.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use ballcover::export::read_json;
use ballcover::testdata;
use serde_json::Value;

fn ballcover(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ballcover"))
        .args(args)
        .output()
        .expect("runs the binary")
}

fn text(p: &Path) -> &str {
    p.to_str().expect("temporary paths are UTF-8")
}

/// A fresh temporary folder for one test.
fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ballcover-batch-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Small shared meshes of different formats, as `(relative path, file)`.
const SMALL: [&str; 4] = [
    "organic/bunny_closed_453v.obj",
    "genus/torus_576v.ply",
    "cad/joint_g2.obj",
    "robots/ur5e_collision/wrist3.obj",
];

/// Copies a shared mesh to `to` (folders created).
fn copy(shared: &str, to: &Path) {
    std::fs::create_dir_all(to.parent().unwrap()).unwrap();
    std::fs::copy(testdata::mesh_path(shared), to).unwrap();
}

/// The rows of `summary.jsonl` in `out`.
fn rows(out: &Path) -> Vec<Value> {
    let text = std::fs::read_to_string(out.join("summary.jsonl")).expect("summary.jsonl");
    text.lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect()
}

fn statuses(rows: &[Value]) -> Vec<&str> {
    rows.iter().map(|r| r["status"].as_str().unwrap()).collect()
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn summary_matches_single_approx_runs_on_shared_meshes() {
    let dir = temp("single");
    let meshes: Vec<PathBuf> = SMALL.iter().map(|m| testdata::mesh_path(m)).collect();
    let out = dir.join("out");
    let mut args = vec!["batch", "-q", "--offset", "2%", "-j", "2", "-o", text(&out)];
    args.extend(meshes.iter().map(|p| text(p)));
    let o = ballcover(&args);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let rows = rows(&out);
    assert_eq!(rows.len(), SMALL.len());
    assert_eq!(statuses(&rows), vec!["ok"; SMALL.len()]);
    // The CSV has a header and one line per mesh, in the same order.
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), SMALL.len() + 1);
    assert!(lines[0].starts_with("mesh,output,status,"));
    for (k, (row, mesh)) in rows.iter().zip(&meshes).enumerate() {
        assert_eq!(row["mesh"], text(mesh));
        assert!(lines[k + 1].starts_with(&format!("{},", text(mesh))));
        let single = dir.join(format!("single-{k}.json"));
        let a = ballcover(&["approx", text(mesh), "--offset", "2%", "-o", text(&single)]);
        assert_eq!(code(&a), 0, "{}", stderr(&a));
        let file: Value = serde_json::from_slice(&std::fs::read(&single).unwrap()).unwrap();
        let report = &file["report"];
        assert_eq!(row["balls"], report["ball_count"], "{}", text(mesh));
        assert_eq!(row["lower_bound"], report["lower_bound"]);
        assert_eq!(row["points"], report["points"]);
        assert_eq!(row["candidates"], report["candidates"]);
        assert_eq!(row["greedy"], report["greedy_balls"]);
        assert_eq!(
            row["surface_coverage"],
            report["quality"]["surface_coverage"]
        );
        // The same balls, bit for bit, and the same provenance.
        let batch_file = out.join(row["output"].as_str().unwrap());
        let mine = read_json(std::fs::File::open(&batch_file).unwrap()).unwrap();
        let theirs = read_json(std::fs::File::open(&single).unwrap()).unwrap();
        assert!(!mine.is_empty());
        assert_eq!(mine, theirs, "{}", text(mesh));
        let b: Value = serde_json::from_slice(&std::fs::read(&batch_file).unwrap()).unwrap();
        assert_eq!(b["source"]["fnv1a64"], file["source"]["fnv1a64"]);
        assert_eq!(b["settings"], file["settings"]);
    }
    // The outputs mirror the meshes' folders below their common folder.
    let names: Vec<&str> = rows.iter().map(|r| r["output"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "organic/bunny_closed_453v.json",
            "genus/torus_576v.json",
            "cad/joint_g2.json",
            "robots/ur5e_collision/wrist3.json"
        ]
    );
}

#[test]
fn a_bad_mesh_is_reported_and_the_rest_are_done() {
    let dir = temp("bad");
    let input = dir.join("in");
    copy(SMALL[0], &input.join("a_bunny.obj"));
    copy("broken/empty.obj", &input.join("b_empty.obj"));
    // Garbage: a face record on line 3 that names no vertex.
    std::fs::write(input.join("c_garbage.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 zz\n").unwrap();
    std::fs::write(input.join("d_binary.stl"), [0xffu8; 40]).unwrap();
    copy(SMALL[3], &input.join("e_wrist.obj"));
    // Not a mesh extension: not picked up by the folder search.
    std::fs::write(input.join("notes.md"), "not a mesh").unwrap();
    let out = dir.join("out");
    let missing = input.join("missing.off");
    let o = ballcover(&[
        "batch",
        "-q",
        text(&input),
        text(&missing),
        "-o",
        text(&out),
    ]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    let rows = rows(&out);
    assert_eq!(rows.len(), 6, "{rows:?}");
    assert_eq!(
        statuses(&rows),
        ["ok", "failed", "failed", "failed", "ok", "failed"]
    );
    for r in &rows {
        let mesh = r["mesh"].as_str().unwrap();
        if r["status"] == "failed" {
            let e = r["error"].as_str().unwrap();
            assert!(e.contains(mesh), "the error names the file: {e}");
            assert!(r["output"].is_null() && r["balls"].is_null());
            assert!(stderr(&o).contains(e.lines().next().unwrap()));
        } else {
            assert!(r["balls"].as_u64().unwrap() > 0);
            assert!(out.join(r["output"].as_str().unwrap()).is_file());
        }
    }
    assert_eq!(rows[1]["error_kind"], "invalid");
    // The refusal's text has several lines; the CSV row stays one line.
    assert!(rows[1]["error"].as_str().unwrap().contains('\n'));
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(csv.lines().count(), rows.len() + 1);
    let garbage = rows[2]["error"].as_str().unwrap();
    assert!(garbage.contains("line 3"), "names the line: {garbage}");
    assert_eq!(rows[2]["error_kind"], "read");
    assert!(rows[5]["error"].as_str().unwrap().contains("missing.off"));
    // Nothing is written for the failed meshes.
    for stem in ["b_empty", "c_garbage", "d_binary", "missing"] {
        assert!(!out.join(format!("{stem}.json")).exists(), "{stem}");
    }
}

/// Modification times, sizes and bytes of every file below `dir`.
fn snapshot(dir: &Path) -> Vec<(PathBuf, std::time::SystemTime, Vec<u8>)> {
    let mut v = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if !p.ends_with("summary.csv") && !p.ends_with("summary.jsonl") {
                let m = std::fs::metadata(&p).unwrap().modified().unwrap();
                v.push((p.clone(), m, std::fs::read(&p).unwrap()));
            }
        }
    }
    v.sort();
    v
}

#[test]
fn resume_skips_up_to_date_outputs_and_redoes_a_changed_input() {
    let dir = temp("resume");
    let input = dir.join("in");
    for (k, m) in SMALL.iter().enumerate() {
        copy(m, &input.join(format!("m{k}.{}", &m[m.len() - 3..])));
    }
    let out = dir.join("out");
    let run = |extra: &[&str]| {
        let mut args = vec!["batch", "-q", text(&input), "-o", text(&out)];
        args.extend_from_slice(extra);
        let o = ballcover(&args);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        rows(&out)
    };
    let first = run(&[]);
    assert_eq!(statuses(&first), ["ok"; 4]);
    let before = snapshot(&out);
    // Outputs and their stamps.
    assert_eq!(before.len(), 8);
    let second = run(&[]);
    assert_eq!(statuses(&second), ["skipped"; 4]);
    assert_eq!(snapshot(&out), before, "a skipped output is not touched");
    for (a, b) in first.iter().zip(&second) {
        for key in ["mesh", "output", "balls", "lower_bound", "points", "eps"] {
            assert_eq!(a[key], b[key], "{key}");
        }
    }
    // A changed input (another mesh's content) is redone; the rest are not.
    let m1 = input.join("m1.ply");
    std::thread::sleep(std::time::Duration::from_millis(20));
    std::fs::copy(testdata::mesh_path("thin/bone_1513v.ply"), &m1).unwrap();
    let third = run(&[]);
    assert_eq!(statuses(&third), ["skipped", "ok", "skipped", "skipped"]);
    assert_ne!(third[1]["points"], first[1]["points"]);
    assert_eq!(third[1]["points"], 1513);
    // Only m1's output and stamp changed.
    let after = snapshot(&out);
    let changed: Vec<&PathBuf> = after
        .iter()
        .zip(&before)
        .filter(|(a, b)| a != b)
        .map(|(a, _)| &a.0)
        .collect();
    assert_eq!(changed.len(), 2, "{changed:?}");
    assert!(changed
        .iter()
        .all(|p| p.to_string_lossy().contains("m1.json")));
    // An output edited by hand is redone.
    std::fs::write(out.join("m2.json"), "{\"balls\": []}").unwrap();
    assert_eq!(statuses(&run(&[])), ["skipped", "skipped", "ok", "skipped"]);
    // Other settings redo every mesh; --force too.
    assert_eq!(statuses(&run(&["--offset", "3%"])), ["ok"; 4]);
    assert_eq!(statuses(&run(&["--offset", "3%"])), ["skipped"; 4]);
    assert_eq!(statuses(&run(&["--offset", "3%", "--force"])), ["ok"; 4]);
}

#[test]
fn same_names_in_two_folders_give_two_outputs() {
    let dir = temp("names");
    let input = dir.join("in");
    copy(SMALL[0], &input.join("x/part.obj"));
    copy(SMALL[2], &input.join("y/part.obj"));
    // Same stem in one folder, two formats.
    copy(SMALL[1], &input.join("y/ring.ply"));
    copy(
        "organic/decimated_knight_502v.off",
        &input.join("y/ring.off"),
    );
    let out = dir.join("out");
    let o = ballcover(&[
        "batch",
        "-q",
        text(&input.join("x")),
        text(&input.join("y")),
        "--to",
        "sph",
        "-o",
        text(&out),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let rows = rows(&out);
    let names: Vec<&str> = rows.iter().map(|r| r["output"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "x/part.sph",
            "y/part.sph",
            "y/ring.off.sph",
            "y/ring.ply.sph"
        ]
    );
    let read = |n: &str| ballcover::export::read_balls(&out.join(n)).unwrap();
    let balls: Vec<_> = names.iter().map(|n| read(n)).collect();
    for (b, r) in balls.iter().zip(&rows) {
        assert_eq!(b.len() as u64, r["balls"].as_u64().unwrap());
    }
    assert_ne!(balls[0], balls[1], "two meshes, two different outputs");
    assert_ne!(balls[2], balls[3]);
}

#[test]
fn jobs_do_not_change_the_summary() {
    let dir = temp("jobs");
    let input = dir.join("in");
    for (k, m) in SMALL.iter().enumerate() {
        copy(m, &input.join(format!("m{k}.{}", &m[m.len() - 3..])));
    }
    copy("thin/bone_1513v.ply", &input.join("m4.ply"));
    std::fs::write(input.join("m5.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n").unwrap();
    let run = |jobs: &str| {
        let out = dir.join(format!("out-{jobs}"));
        let o = ballcover(&["batch", "-q", text(&input), "-j", jobs, "-o", text(&out)]);
        assert_eq!(code(&o), 1, "m5 is bad: {}", stderr(&o));
        let mut r = rows(&out);
        for row in &mut r {
            row.as_object_mut().unwrap().remove("seconds");
        }
        (out, r)
    };
    let (out1, one) = run("1");
    let (out2, two) = run("2");
    assert_eq!(one.len(), 6);
    assert_eq!(statuses(&one), ["ok", "ok", "ok", "ok", "ok", "failed"]);
    assert_eq!(one, two);
    for r in &one[..5] {
        let n = r["output"].as_str().unwrap();
        let a = read_json(std::fs::File::open(out1.join(n)).unwrap()).unwrap();
        let b = read_json(std::fs::File::open(out2.join(n)).unwrap()).unwrap();
        assert_eq!(a, b, "{n}");
    }
    // The CSVs agree too, but for the seconds column.
    let csv = |out: &Path| -> Vec<Vec<String>> {
        let t = std::fs::read_to_string(out.join("summary.csv")).unwrap();
        let header: Vec<&str> = t.lines().next().unwrap().split(',').collect();
        let sec = header.iter().position(|&c| c == "seconds").unwrap();
        t.lines()
            .skip(1)
            .map(|l| {
                let mut cells: Vec<String> = l.split(',').map(str::to_string).collect();
                cells.remove(sec);
                cells
            })
            .collect()
    };
    let (c1, c2) = (csv(&out1), csv(&out2));
    assert_eq!(c1.len(), 6);
    assert_eq!(c1, c2);
}

#[test]
fn list_files_keep_their_order_and_paths_are_relative_to_them() {
    let dir = temp("list");
    let input = dir.join("in");
    copy(SMALL[0], &input.join("a.obj"));
    copy(SMALL[3], &input.join("sub/b.obj"));
    copy(SMALL[2], &input.join("c.obj"));
    std::fs::write(
        input.join("todo.txt"),
        "# meshes for the test\nsub/b.obj\n\n  a.obj  \nsub\n",
    )
    .unwrap();
    let out = dir.join("out");
    let list = format!("@{}", text(&input.join("todo.txt")));
    let o = ballcover(&[
        "batch",
        "-q",
        &list,
        text(&input.join("c.obj")),
        "-o",
        text(&out),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let rows = rows(&out);
    let meshes: Vec<PathBuf> = rows
        .iter()
        .map(|r| PathBuf::from(r["mesh"].as_str().unwrap()))
        .collect();
    // `sub` names b.obj again: covered once, in its first place.
    assert_eq!(
        meshes,
        [
            input.join("sub/b.obj"),
            input.join("a.obj"),
            input.join("c.obj")
        ]
    );
    assert!(stderr(&o).contains("more than once"));
    assert_eq!(statuses(&rows), ["ok"; 3]);
    // A .lst file is a list without `@`; a list naming a list is refused.
    std::fs::write(input.join("more.lst"), "c.obj\n").unwrap();
    let o = ballcover(&[
        "batch",
        "-q",
        text(&input.join("more.lst")),
        "-o",
        text(&out),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(rows_len(&out), 1);
    std::fs::write(input.join("nested.lst"), "# x\nmore.lst\n").unwrap();
    let o = ballcover(&["batch", text(&input.join("nested.lst")), "-o", text(&out)]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("nested.lst:2"), "{}", stderr(&o));
    // Nothing to do is a usage error.
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = ballcover(&["batch", text(&empty), "-o", text(&out)]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("no meshes found"), "{}", stderr(&o));
}

fn rows_len(out: &Path) -> usize {
    rows(out).len()
}

#[test]
fn the_output_folder_is_not_searched_and_inputs_are_never_overwritten() {
    let dir = temp("inside");
    copy(SMALL[0], &dir.join("a.obj"));
    // Outputs in OBJ inside the input folder: a second run must not take
    // them for meshes, and no output may replace an input.
    let out = dir.join("out");
    for _ in 0..2 {
        let o = ballcover(&["batch", "-q", text(&dir), "--to", "obj", "-o", text(&out)]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        assert_eq!(rows_len(&out), 1);
    }
    // The output folder is the input folder: `a.obj` would be its own
    // output, which is refused, and the mesh is left as it was.
    let before = std::fs::read(dir.join("a.obj")).unwrap();
    let o = ballcover(&[
        "batch",
        "-q",
        text(&dir.join("a.obj")),
        "--to",
        "obj",
        "-o",
        text(&dir),
    ]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("refusing to overwrite"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read(dir.join("a.obj")).unwrap(), before);
}
