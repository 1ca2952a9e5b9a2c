//! Set-cover benchmark that prints tables in the form of the paper's
//! Tables 1 and 2 (offset %, Greedy, Hybrid, best lower bound, LP / Thm 3 /
//! Thm 4 overhead bounds, nonzeros, seconds for incidence and solve).
//!
//! 1. Synthetic: points on a closed surface (a torus whose tube radius
//!    varies around the ring), one candidate ball per point, tangent inside
//!    the surface at that point.
//! 2. The shared meshes (when found; `BALLCOVER_DATA` or
//!    `../shared/data/meshes`), scaled to a longest bounding-box edge of 1,
//!    with shrinking-ball candidates (one maximal empty ball tangent at each
//!    vertex: a stand-in for the inner poles until the Delaunay stage
//!    exists).
//!
//! `cargo bench --bench cover`. Environment:
//! `BALLCOVER_BENCH_POINTS` (torus points, default 35000),
//! `BALLCOVER_BENCH_OFFSETS` (percent, comma separated, default
//! `0.1,1,2,3`), `BALLCOVER_BENCH_MESHES` (comma separated paths under the
//! data folder, default the 34834-vertex bunny), `BALLCOVER_BENCH_SKIP_TORUS`,
//! `BALLCOVER_BENCH_PICK` (`greedy` | `all` | `lagrangian`),
//! `BALLCOVER_BENCH_PICK_ITERS`, `BALLCOVER_BENCH_PICK_REUSE`,
//! `BALLCOVER_BENCH_EXACT_MAX`, `BALLCOVER_BENCH_LP_ITERS`,
//! `BALLCOVER_BENCH_VERBOSE` (stats and timings per row).

use std::f64::consts::TAU;
use std::time::Instant;

use ballcover::cover::{incidence, solve, verify, CoverSettings, PickRule};
use ballcover::geom::{cross, dist2, dot, sub, Ball, Point3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

struct Shape {
    points: Vec<Point3>,
    balls: Vec<Ball>,
    generators: Vec<Vec<u32>>,
    diag: f64,
}

/// Torus with ring radius 1 and tube radius `a(t) = 0.3 (1 + 0.35 sin 3t)`.
/// Ball `i` touches point `i` from inside: centre `p - r n` with `n` the
/// tube's outward direction at `p` and `r` between 60% and 95% of the
/// local tube radius.
fn bumpy_torus(n: usize, seed: u64) -> Shape {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let a = |t: f64| 0.3 * (1.0 + 0.35 * (3.0 * t).sin());
    let mut points = Vec::with_capacity(n);
    let mut balls = Vec::with_capacity(n);
    while points.len() < n {
        let t = rng.gen_range(0.0..TAU);
        let f = rng.gen_range(0.0..TAU);
        let at = a(t);
        // Area weight of the tube parametrisation: (1 + a cos f) a.
        if rng.gen_range(0.0..1.5 * 0.405) > (1.0 + at * f.cos()) * at {
            continue;
        }
        let n_dir = [t.cos() * f.cos(), t.sin() * f.cos(), f.sin()];
        let c = [t.cos(), t.sin(), 0.0];
        let p = [
            c[0] + at * n_dir[0],
            c[1] + at * n_dir[1],
            c[2] + at * n_dir[2],
        ];
        let r = at * rng.gen_range(0.6..0.95);
        points.push(p);
        balls.push(Ball {
            center: [
                p[0] - r * n_dir[0],
                p[1] - r * n_dir[1],
                p[2] - r * n_dir[2],
            ],
            radius: r,
        });
    }
    let generators = (0..n as u32).map(|i| vec![i]).collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let diag = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    Shape {
        points,
        balls,
        generators,
        diag,
    }
}

/// A kd-tree for nearest-neighbour queries (bench only).
struct Nn<'a> {
    pts: &'a [Point3],
    perm: Vec<u32>,
    // (lo, hi, start, end, left, right)
    nodes: Vec<(Point3, Point3, usize, usize, usize, usize)>,
}

impl<'a> Nn<'a> {
    fn new(pts: &'a [Point3]) -> Self {
        let mut t = Nn {
            pts,
            perm: (0..pts.len() as u32).collect(),
            nodes: Vec::new(),
        };
        t.build(0, pts.len());
        t
    }

    fn build(&mut self, s: usize, e: usize) -> usize {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &i in &self.perm[s..e] {
            for k in 0..3 {
                lo[k] = lo[k].min(self.pts[i as usize][k]);
                hi[k] = hi[k].max(self.pts[i as usize][k]);
            }
        }
        let id = self.nodes.len();
        self.nodes.push((lo, hi, s, e, usize::MAX, usize::MAX));
        if e - s > 8 {
            let k = (0..3)
                .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
                .unwrap();
            let m = (s + e) / 2;
            let pts = self.pts;
            self.perm[s..e].select_nth_unstable_by(m - s, |&a, &b| {
                pts[a as usize][k].total_cmp(&pts[b as usize][k])
            });
            let l = self.build(s, m);
            let r = self.build(m, e);
            self.nodes[id].4 = l;
            self.nodes[id].5 = r;
        }
        id
    }

    /// Nearest point to `c` other than `skip`: (index, squared distance).
    fn nearest(&self, c: Point3, skip: u32) -> (u32, f64) {
        let mut best = (u32::MAX, f64::INFINITY);
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let (lo, hi, s, e, l, r) = self.nodes[n];
            let d: f64 = (0..3)
                .map(|k| {
                    let v = (lo[k] - c[k]).max(c[k] - hi[k]).max(0.0);
                    v * v
                })
                .sum();
            if d >= best.1 {
                continue;
            }
            if l == usize::MAX {
                for &i in &self.perm[s..e] {
                    if i != skip {
                        let d = dist2(self.pts[i as usize], c);
                        if d < best.1 {
                            best = (i, d);
                        }
                    }
                }
            } else {
                stack.push(r);
                stack.push(l);
            }
        }
        best
    }
}

/// Reads the vertices and triangles of an OBJ or OFF file (referenced
/// vertices only). Bench only: the library's readers are another stage.
fn read_mesh(path: &std::path::Path) -> Option<(Vec<Point3>, Vec<[u32; 3]>)> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut v = Vec::new();
    let mut f = Vec::new();
    if path.extension().is_some_and(|e| e == "off") {
        let mut tok = text
            .lines()
            .filter(|l| !l.trim_start().starts_with('#'))
            .flat_map(str::split_whitespace)
            .skip(1);
        let mut next = || tok.next().and_then(|x| x.parse::<f64>().ok());
        let (nv, nf) = (next()? as usize, next()? as usize);
        next()?;
        for _ in 0..nv {
            v.push([next()?, next()?, next()?]);
        }
        for _ in 0..nf {
            let k = next()? as usize;
            let idx: Vec<u32> = (0..k).filter_map(|_| next().map(|x| x as u32)).collect();
            for j in 1..k.saturating_sub(1) {
                f.push([idx[0], idx[j], idx[j + 1]]);
            }
        }
    }
    let is_off = !f.is_empty();
    for line in text.lines().filter(|_| !is_off) {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it.take(3).filter_map(|x| x.parse().ok()).collect();
                v.push([c[0], c[1], c[2]]);
            }
            Some("f") => {
                let idx: Vec<u32> = it
                    .filter_map(|x| x.split('/').next()?.parse::<u32>().ok())
                    .map(|i| i - 1)
                    .collect();
                for k in 1..idx.len().saturating_sub(1) {
                    f.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    let mut map = vec![u32::MAX; v.len()];
    let mut pts = Vec::new();
    for t in &mut f {
        for i in t.iter_mut() {
            if map[*i as usize] == u32::MAX {
                map[*i as usize] = pts.len() as u32;
                pts.push(v[*i as usize]);
            }
            *i = map[*i as usize];
        }
    }
    Some((pts, f))
}

/// Candidate balls for a closed mesh by the shrinking-ball method (an
/// approximation of the paper's inner poles, until the Delaunay stage
/// exists): for each vertex `p` with outward normal `n`, the largest ball
/// tangent at `p` from inside that has no vertex in its interior; its
/// generators are `p` and the vertex that stops it. Scaled to a longest
/// bounding-box edge of 1.
fn shrinking_balls(mut pts: Vec<Point3>, tris: &[[u32; 3]]) -> Shape {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &pts {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let scale = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    for p in &mut pts {
        for k in 0..3 {
            p[k] = (p[k] - lo[k]) / scale;
        }
    }
    let mut normals = vec![[0.0f64; 3]; pts.len()];
    let mut vol = 0.0;
    for t in tris {
        let [a, b, c] = t.map(|i| pts[i as usize]);
        let n = cross(sub(b, a), sub(c, a));
        vol += dot(a, cross(b, c));
        for &i in t {
            for k in 0..3 {
                normals[i as usize][k] += n[k];
            }
        }
    }
    let sign = if vol < 0.0 { -1.0 } else { 1.0 };
    let nn = Nn::new(&pts);
    let mut balls = Vec::with_capacity(pts.len());
    let mut generators = Vec::with_capacity(pts.len());
    for (i, &p) in pts.iter().enumerate() {
        let m = normals[i];
        let len = dot(m, m).sqrt() * sign;
        let n = [m[0] / len, m[1] / len, m[2] / len];
        let mut r = 0.5;
        let mut q = i as u32;
        for _ in 0..60 {
            let c = [p[0] - r * n[0], p[1] - r * n[1], p[2] - r * n[2]];
            let (j, d2) = nn.nearest(c, i as u32);
            if j == u32::MAX || d2.sqrt() >= r * (1.0 - 1e-9) {
                break;
            }
            let pq = sub(p, pts[j as usize]);
            let den = 2.0 * dot(n, pq);
            let r_new = dot(pq, pq) / den;
            if !(den > 0.0 && r_new.is_finite() && r_new < r) {
                break;
            }
            r = r_new;
            q = j;
        }
        balls.push(Ball {
            center: [p[0] - r * n[0], p[1] - r * n[1], p[2] - r * n[2]],
            radius: r,
        });
        generators.push(if q as usize == i {
            vec![q]
        } else {
            vec![i as u32, q]
        });
    }
    Shape {
        points: pts,
        balls,
        generators,
        diag: 1.0,
    }
}

fn table(name: &str, shape: &Shape, offsets: &[f64], settings: &CoverSettings) {
    println!(
        "{name}: {} points, {} candidate balls, longest bbox edge {:.3}",
        shape.points.len(),
        shape.balls.len(),
        shape.diag
    );
    println!(
        "{:>8} {:>7} {:>7} {:>7} {:>5} {:>5} {:>5} {:>6} {:>10} {:>8} {:>8} {:>8} {:>9}",
        "offset%",
        "Greedy",
        "Hybrid",
        "LB",
        "LP",
        "Thm3",
        "Thm4",
        "opt",
        "nonzeros",
        "inc_s",
        "solve_s",
        "total_s",
        "status"
    );
    for &off in offsets {
        let eps = off / 100.0 * shape.diag;
        let t = Instant::now();
        let inst = incidence(&shape.points, &shape.balls, eps, &shape.generators)
            .expect("every point generates its own ball");
        let t_inc = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let r = solve(&inst, settings);
        let t_solve = t.elapsed().as_secs_f64();
        verify(&inst, &r.chosen).expect("hybrid result is a cover");
        let ob = &r.overhead_bounds;
        let show = |o: Option<usize>| o.map_or("-".to_string(), |v| v.to_string());
        println!(
            "{:>8} {:>7} {:>7} {:>7} {:>5} {:>5} {:>5} {:>6} {:>10} {:>8.3} {:>8.3} {:>8.3} {:>9}",
            off,
            show(r.greedy_count),
            r.count,
            r.lower_bound,
            show(ob.lp),
            show(ob.thm3),
            show(ob.thm4),
            r.optimal,
            inst.nonzeros(),
            t_inc,
            t_solve,
            t_inc + t_solve,
            format!("{:?}", r.status)
        );
        if std::env::var_os("BALLCOVER_BENCH_VERBOSE").is_some() {
            println!("    stats {:?}", r.stats);
            println!("    timings {:?}", r.timings);
            println!(
                "    greedy picks {}, forced before greedy {}",
                r.greedy_picks, r.forced_before_greedy
            );
        }
    }
}

fn main() {
    let n: usize = std::env::var("BALLCOVER_BENCH_POINTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(35_000);
    let offsets: Vec<f64> = std::env::var("BALLCOVER_BENCH_OFFSETS")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![0.1, 1.0, 2.0, 3.0]);
    let mut settings = CoverSettings::default();
    if let Some(v) = std::env::var("BALLCOVER_BENCH_LP_ITERS")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        settings.lp_max_iterations = v;
        settings.lp_time_limit_s = 1e6;
    }
    match std::env::var("BALLCOVER_BENCH_PICK").as_deref() {
        Ok("all") => settings.pick_rule = PickRule::GreedyAllUncovered,
        Ok("lagrangian") => settings.pick_rule = PickRule::Lagrangian,
        _ => {}
    }
    if let Some(v) = std::env::var("BALLCOVER_BENCH_PICK_ITERS")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        settings.pick_lp_iterations = v;
    }
    if let Some(v) = std::env::var("BALLCOVER_BENCH_EXACT_MAX")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        settings.exact_max_balls = v;
    }
    if let Some(v) = std::env::var("BALLCOVER_BENCH_PICK_REUSE")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        settings.pick_lp_reuse = v;
    }
    if std::env::var_os("BALLCOVER_BENCH_SKIP_TORUS").is_none() {
        table("bumpy torus", &bumpy_torus(n, 7), &offsets, &settings);
    }
    // The shared meshes, with shrinking-ball candidates, when present.
    let dir = std::env::var_os("BALLCOVER_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/meshes")
        });
    let meshes = std::env::var("BALLCOVER_BENCH_MESHES")
        .unwrap_or_else(|_| "organic/bunny_closed_34834v.obj".to_string());
    for m in meshes.split(',').filter(|m| !m.is_empty()) {
        let Some((pts, tris)) = read_mesh(&dir.join(m)) else {
            println!("{m}: not found under {}, skipped", dir.display());
            continue;
        };
        let t = Instant::now();
        let shape = shrinking_balls(pts, &tris);
        println!(
            "(shrinking-ball candidates in {:.2} s)",
            t.elapsed().as_secs_f64()
        );
        table(m, &shape, &offsets, &settings);
    }
}
