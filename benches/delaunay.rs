//! Throughput and memory of `Delaunay::new` on the five cases (and a CAD part).
//! Prints a table: wall-clock and CPU-time throughput (the machine may be
//! shared), tetrahedra, finite tetrahedra per point, peak heap bytes per
//! point during `new` ("B/pt peak", including the structure's own copy of
//! the points), the time to build the vertex-star table on first use, and
//! the peak including that table ("B/pt +st"). `cargo bench --bench delaunay`; set
//! `BALLCOVER_BENCH_N` (default 1000000) for the size of the synthetic
//! cube and torus cases, and `BALLCOVER_BENCH_CASES` (comma-separated name
//! prefixes, e.g. `cube,grid`) to run only some cases.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use ballcover::delaunay::Delaunay;
use ballcover::geom::Point3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Counts live heap bytes and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grow(by: usize) {
    let now = LIVE.fetch_add(by, Ordering::Relaxed) + by;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        unsafe {
            let p = System.alloc(l);
            if !p.is_null() {
                grow(l.size());
            }
            p
        }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe {
            System.dealloc(p, l);
            LIVE.fetch_sub(l.size(), Ordering::Relaxed);
        }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        unsafe {
            let p = System.alloc_zeroed(l);
            if !p.is_null() {
                grow(l.size());
            }
            p
        }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        unsafe {
            let q = System.realloc(p, l, new);
            if !q.is_null() {
                if new >= l.size() {
                    grow(new - l.size());
                } else {
                    LIVE.fetch_sub(l.size() - new, Ordering::Relaxed);
                }
            }
            q
        }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// CPU time of this thread, in seconds (wall time is noisy on a shared
/// machine).
fn cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec we own.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn cube(n: usize) -> Vec<Point3> {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    (0..n)
        .map(|_| [rng.r#gen(), rng.r#gen(), rng.r#gen()])
        .collect()
}

/// Area-uniform random points on a torus (radii 1 and 0.35).
fn torus(n: usize) -> Vec<Point3> {
    let (big, small) = (1.0f64, 0.35f64);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut pts = Vec::with_capacity(n);
    while pts.len() < n {
        let u: f64 = rng.r#gen::<f64>() * std::f64::consts::TAU;
        let v: f64 = rng.r#gen::<f64>() * std::f64::consts::TAU;
        // Accept with probability proportional to the area element.
        if rng.r#gen::<f64>() * (big + small) > big + small * v.cos() {
            continue;
        }
        let r = big + small * v.cos();
        pts.push([r * u.cos(), r * u.sin(), small * v.sin()]);
    }
    pts
}

fn grid(m: usize) -> Vec<Point3> {
    let mut pts = Vec::with_capacity(m * m * m);
    for x in 0..m {
        for y in 0..m {
            for z in 0..m {
                pts.push([x as f64, y as f64, z as f64]);
            }
        }
    }
    pts
}

/// The vertices of a shared mesh, read as the pipeline reads them.
fn obj_vertices(relative: &str) -> Vec<Point3> {
    let path = ballcover::testdata::mesh_path(relative);
    ballcover::mesh::load(&path, None, &ballcover::Settings::default())
        .expect("readable")
        .positions
}

fn run(name: &str, pts: &[Point3]) {
    if let Ok(only) = std::env::var("BALLCOVER_BENCH_CASES") {
        if !only.split(',').any(|c| name.starts_with(c.trim())) {
            return;
        }
    }
    let n = pts.len();
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let start = Instant::now();
    let cpu0 = cpu_seconds();
    let dt = Delaunay::new(pts).expect("valid input");
    let cpu = cpu_seconds() - cpu0;
    let secs = start.elapsed().as_secs_f64();
    let peak_build = PEAK.load(Ordering::Relaxed) - base;
    let start = Instant::now();
    let _ = dt.incident_finite_tets(0);
    let star_secs = start.elapsed().as_secs_f64();
    let peak_all = PEAK.load(Ordering::Relaxed) - base;
    println!(
        "| {:<16} | {:>9} | {:>7.3} | {:>10.0} | {:>10.0} | {:>9} | {:>9} | {:>6.2} | {:>9.0} | {:>7.3} | {:>9.0} |",
        name,
        n,
        secs,
        n as f64 / secs,
        n as f64 / cpu,
        dt.num_tets(),
        dt.num_finite_tets(),
        dt.num_finite_tets() as f64 / n as f64,
        peak_build as f64 / n as f64,
        star_secs,
        peak_all as f64 / n as f64,
    );
    drop(dt);
}

fn main() {
    let n: usize = std::env::var("BALLCOVER_BENCH_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    println!(
        "| {:<16} | {:>9} | {:>7} | {:>10} | {:>10} | {:>9} | {:>9} | {:>6} | {:>9} | {:>7} | {:>9} |",
        "case",
        "points",
        "build s",
        "points/s",
        "pts/cpu-s",
        "tets",
        "finite",
        "fin/pt",
        "B/pt peak",
        "stars s",
        "B/pt +st"
    );
    println!(
        "|{:-<18}|{:-<11}|{:-<9}|{:-<12}|{:-<12}|{:-<11}|{:-<11}|{:-<8}|{:-<11}|{:-<9}|{:-<11}|",
        "", "", "", "", "", "", "", "", "", "", ""
    );
    run("cube uniform", &cube(n));
    run("torus surface", &torus(n));
    run(
        "bunny vertices",
        &obj_vertices("organic/bunny_closed_34834v.obj"),
    );
    run(
        "dragon vertices",
        &obj_vertices("organic/dragon_closed_50000v.obj"),
    );
    run("grid 40^3", &grid(40));
    // Not one of the five: a CAD part, full of coplanar and
    // cospherical vertices (the exact predicates' worst case).
    run("cad part", &obj_vertices("cad/adis16480_g24.stl"));
}
