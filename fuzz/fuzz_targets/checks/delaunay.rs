//! `Delaunay::new` on small point sets: on Ok, `sanity_check()` passes and
//! an independent brute-force check (the `robust` crate directly) finds no
//! point strictly inside any finite tetrahedron's circumsphere, no flat or
//! negatively oriented tetrahedron, and no point beyond a hull face; on Err,
//! the error is a documented input error that is true of the input.
//!
//! Input: byte 0 = mode, byte 1 = parameter, then point data (at most 64
//! points). Modes (mode % 4): 0 integer grid `b % 4`; 1 grid `b % 3` scaled
//! by `2^(param % 41 - 20)`; 2 raw f64 bits (non-finite dropped, out of
//! range kept only when mode bit 3 is set); 3 grid `b % 4` plus a tiny
//! signed offset `(i8) * 2^-(30 + param % 24)`. Unless mode bit 2 is set,
//! duplicate points are dropped.

use ballcover::delaunay::{Delaunay, DelaunayError, INFINITE};

type P = [f64; 3];

fn c(p: P) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

fn orient(a: P, b: P, c_: P, d: P) -> f64 {
    robust::orient3d(c(a), c(b), c(c_), c(d))
}

fn collinear(a: P, b: P, p: P) -> bool {
    let pr = |q: P, i: usize, j: usize| robust::Coord { x: q[i], y: q[j] };
    [(0, 1), (1, 2), (2, 0)]
        .iter()
        .all(|&(i, j)| robust::orient2d(pr(a, i, j), pr(b, i, j), pr(p, i, j)) == 0.0)
}

fn in_range(x: f64) -> bool {
    x == 0.0 || (x.abs() >= 2f64.powi(-100) && x.abs() <= 2f64.powi(100))
}

fn points(data: &[u8]) -> Vec<P> {
    if data.len() < 2 {
        return Vec::new();
    }
    let (mode, param, rest) = (data[0], data[1], &data[2..]);
    let mut pts: Vec<P> = match mode % 4 {
        0 => rest
            .chunks_exact(3)
            .map(|q| [q[0], q[1], q[2]].map(|b| (b % 4) as f64))
            .collect(),
        1 => {
            let s = 2f64.powi((param % 41) as i32 - 20);
            rest.chunks_exact(3)
                .map(|q| [q[0], q[1], q[2]].map(|b| (b % 3) as f64 * s))
                .collect()
        }
        2 => rest
            .chunks_exact(24)
            .map(|q| {
                let mut p = [0.0; 3];
                for k in 0..3 {
                    p[k] = f64::from_le_bytes(q[8 * k..8 * k + 8].try_into().unwrap());
                }
                p
            })
            .filter(|p| p.iter().all(|x| x.is_finite()))
            .filter(|p| mode & 8 != 0 || p.iter().all(|&x| in_range(x)))
            .collect(),
        _ => {
            let s = 2f64.powi(-30 - (param % 24) as i32);
            rest.chunks_exact(6)
                .map(|q| [0, 1, 2].map(|k| (q[k] % 4) as f64 + (q[k + 3] as i8) as f64 * s))
                .collect()
        }
    };
    pts.truncate(64);
    if mode & 4 == 0 {
        let mut out: Vec<P> = Vec::with_capacity(pts.len());
        for p in pts {
            if !out.contains(&p) {
                out.push(p);
            }
        }
        pts = out;
    }
    pts
}

fn check_error(pts: &[P], e: &DelaunayError) {
    let n = pts.len();
    match *e {
        DelaunayError::TooFewPoints(k) => assert!(k == n && n < 4, "{e:?} for {n} points"),
        DelaunayError::NonFinite { index, point } => {
            assert!(index < n && pts[index] == point && point.iter().any(|x| !x.is_finite()))
        }
        DelaunayError::OutOfRange { index, point } => {
            assert!(index < n && pts[index] == point && point.iter().any(|&x| !in_range(x)))
        }
        DelaunayError::AllCoincident => assert!(pts.iter().all(|&p| p == pts[0])),
        DelaunayError::Coincident {
            first,
            second,
            point,
        } => {
            assert!(first < second && second < n, "{e:?}");
            assert!(pts[first] == point && pts[second] == point, "{e:?}");
        }
        DelaunayError::Collinear => {
            let b = *pts
                .iter()
                .find(|&&p| p != pts[0])
                .expect("collinear but coincident");
            for &p in pts {
                assert!(
                    collinear(pts[0], b, p),
                    "reported collinear, but {p:?} is off the line"
                );
            }
        }
        DelaunayError::Coplanar => {
            let b = *pts
                .iter()
                .find(|&&p| p != pts[0])
                .expect("coplanar but coincident");
            let c_ = *pts
                .iter()
                .find(|&&p| !collinear(pts[0], b, p))
                .expect("coplanar but collinear");
            for &p in pts {
                assert!(
                    orient(pts[0], b, c_, p) == 0.0,
                    "reported coplanar, but {p:?} is off the plane"
                );
            }
        }
        _ => panic!("undocumented error {e:?} on {pts:?}"),
    }
}

/// The target's whole check on one input (panics on a failed property).
pub fn check(data: &[u8]) {
    let pts = points(data);
    let dt = match Delaunay::new(&pts) {
        Ok(dt) => dt,
        Err(e) => return check_error(&pts, &e),
    };
    if let Err(e) = dt.sanity_check() {
        panic!("sanity_check failed: {e:?} on {pts:?}");
    }
    assert_eq!(dt.num_vertices(), pts.len());
    assert_eq!(dt.points(), &pts[..]);
    let mut used = vec![false; pts.len()];
    for t in 0..dt.num_tets() {
        let v = dt.tet_vertices(t);
        if dt.is_finite(t) {
            assert!(t < dt.num_finite_tets());
            let [a, b, c_, d] = v.map(|i| pts[i as usize]);
            let o = orient(a, b, c_, d);
            // Positive orientation in ballcover's sense: det[b-a, c-a, d-a] > 0,
            // i.e. Shewchuk's orient3d < 0.
            assert!(o < 0.0, "tet {t} {v:?} flat or inverted (orient3d {o})");
            for (e, &p) in pts.iter().enumerate() {
                if v.contains(&(e as u32)) {
                    continue;
                }
                // Shewchuk's insphere is positive inside for orient3d > 0
                // tets, so negative inside for ours.
                let s = robust::insphere(c(a), c(b), c(c_), c(d), c(p));
                assert!(
                    s >= 0.0,
                    "point {e} strictly inside the circumsphere of tet {t} {v:?} on {pts:?}"
                );
            }
            for &i in &v {
                used[i as usize] = true;
            }
        } else {
            assert!(t >= dt.num_finite_tets());
            let k = v
                .iter()
                .position(|&i| i == INFINITE)
                .expect("infinite tet without INFINITE");
            let face: Vec<u32> = v.iter().copied().filter(|&i| i != INFINITE).collect();
            assert_eq!(face.len(), 3, "infinite tet {t} {v:?}");
            // Replacing INFINITE by the inner apex gives a negatively oriented
            // tet (as `sanity_check` says): every point must be on that side
            // of the hull face or on its plane (Shewchuk's orient3d >= 0).
            let mut w = v.map(|i| {
                if i == INFINITE {
                    P::default()
                } else {
                    pts[i as usize]
                }
            });
            for (e, &p) in pts.iter().enumerate() {
                if face.contains(&(e as u32)) {
                    continue;
                }
                w[k] = p;
                let o = orient(w[0], w[1], w[2], w[3]);
                assert!(
                    o >= 0.0,
                    "point {e} beyond hull face of tet {t} {v:?} on {pts:?}"
                );
            }
        }
    }
    assert!(used.iter().all(|&u| u), "a point is in no finite tet");
}
