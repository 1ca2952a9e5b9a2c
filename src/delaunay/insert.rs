//! Incremental Bowyer-Watson insertion: find the conflict region (cavity) of
//! the new point by a search from one tetrahedron in conflict, then replace
//! it by the star of the point over the cavity boundary.

use super::locate::Walker;
use super::order::brio_hilbert_order;
use super::tds::{infinite_position, Tds, EDGE, NONE};
use super::{DelaunayError, INFINITE};
use crate::geom::predicates::{
    incircle_coplanar_sos, insphere_sos, orientation, projection_axis, same_point, Sign,
};
use crate::geom::Point3;

/// Does the (perturbed) circumsphere of the tetrahedron `v` contain point
/// `pi`? For an infinite tetrahedron the "circumsphere" is the open half
/// space beyond its finite face, plus the (perturbed) circumdisk of that
/// face in its plane. The tetrahedron must be positively oriented.
#[inline]
pub(crate) fn in_conflict(pts: &[Point3], v: [u32; 4], pi: u32) -> bool {
    let p = pts[pi as usize];
    match infinite_position(&v) {
        None => {
            let q = [
                pts[v[0] as usize],
                pts[v[1] as usize],
                pts[v[2] as usize],
                pts[v[3] as usize],
            ];
            insphere_sos(q, v, p, pi) == Sign::Positive
        }
        Some(k) => {
            let mut q = [p; 4];
            for j in 0..4 {
                if j != k {
                    q[j] = pts[v[j] as usize];
                }
            }
            match orientation(q[0], q[1], q[2], q[3]) {
                Sign::Positive => true,
                Sign::Negative => false,
                Sign::Zero => {
                    let mut tri = [p; 3];
                    let mut ids = [0u32; 3];
                    let mut m = 0;
                    for j in 0..4 {
                        if j != k {
                            tri[m] = pts[v[j] as usize];
                            ids[m] = v[j];
                            m += 1;
                        }
                    }
                    incircle_coplanar_sos(tri, ids, p, pi) == Sign::Positive
                }
            }
        }
    }
}

/// Small open-addressing table from oriented edges to (new tet, face),
/// cleared in O(1) by a generation stamp.
#[derive(Debug, Default)]
struct EdgeTable {
    keys: Vec<u64>,
    vals: Vec<u32>,
    stamps: Vec<u32>,
    stamp: u32,
    shift: u32,
}

impl EdgeTable {
    /// Empties the table, sized for `n` insertions.
    fn reset(&mut self, n: usize) {
        let want = (4 * n).next_power_of_two().max(256);
        if want > self.keys.len() {
            self.keys = vec![0; want];
            self.vals = vec![0; want];
            self.stamps = vec![0; want];
            self.stamp = 0;
            self.shift = 64 - want.trailing_zeros();
        }
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.stamps.iter_mut().for_each(|s| *s = 0);
            self.stamp = 1;
        }
    }

    #[inline]
    fn slot(&self, key: u64) -> usize {
        (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> self.shift) as usize
    }

    /// Looks up `want`; when absent, inserts `key -> val` instead.
    #[inline]
    fn find_or_insert(&mut self, want: u64, key: u64, val: u32) -> Option<u32> {
        let mask = self.keys.len() - 1;
        let mut s = self.slot(want);
        while self.stamps[s] == self.stamp {
            if self.keys[s] == want {
                return Some(self.vals[s]);
            }
            s = (s + 1) & mask;
        }
        let mut s = self.slot(key);
        while self.stamps[s] == self.stamp {
            s = (s + 1) & mask;
        }
        self.stamps[s] = self.stamp;
        self.keys[s] = key;
        self.vals[s] = val;
        None
    }
}

/// Incremental construction state.
pub(crate) struct Builder<'a> {
    pub pts: &'a [Point3],
    pub tds: Tds,
    /// Per-tetrahedron search marks (compared with `stamp`).
    mark: Vec<u32>,
    stamp: u32,
    walker: Walker,
    stack: Vec<u32>,
    cavity: Vec<u32>,
    boundary: Vec<(u32, u8)>,
    outer: Vec<(u32, u8)>,
    slots: Vec<u32>,
    new_v: Vec<[u32; 4]>,
    new_n: Vec<[u32; 4]>,
    edges: EdgeTable,
}

impl<'a> Builder<'a> {
    fn new(pts: &'a [Point3]) -> Self {
        // About 6.7 tetrahedra per point for random points; grows by a
        // quarter when needed.
        let cap = pts.len() * 27 / 4 + 64;
        Builder {
            pts,
            tds: Tds::with_capacity(cap),
            mark: Vec::with_capacity(cap),
            stamp: 0,
            walker: Walker::default(),
            stack: Vec::new(),
            cavity: Vec::new(),
            boundary: Vec::new(),
            outer: Vec::new(),
            slots: Vec::new(),
            new_v: Vec::new(),
            new_n: Vec::new(),
            edges: EdgeTable::default(),
        }
    }

    /// Creates the first finite tetrahedron from four affinely independent
    /// points (positively oriented) and its four infinite neighbours.
    fn init(&mut self, mut s: [u32; 4]) {
        let p = |i: u32| self.pts[i as usize];
        if orientation(p(s[0]), p(s[1]), p(s[2]), p(s[3])) == Sign::Negative {
            s.swap(2, 3);
        }
        let mut ts = vec![self.alloc()];
        self.tds.verts[ts[0] as usize] = s;
        for i in 0..4 {
            let mut v = s;
            v[i] = INFINITE;
            // Replacing vertex i by a point beyond face i flips the sign:
            // swap two finite vertices to make it positive.
            let (a, b) = EDGE[i][(i + 1) % 4];
            v.swap(a, b);
            let t = self.alloc();
            self.tds.verts[t as usize] = v;
            ts.push(t);
        }
        self.tds.link_brute(&ts);
        self.walker.last = ts[0];
    }

    #[inline]
    fn alloc(&mut self) -> u32 {
        let t = self.tds.alloc();
        if t as usize == self.mark.len() {
            if self.mark.len() == self.mark.capacity() {
                self.mark.reserve_exact(self.tds.verts.capacity() - self.mark.len());
            }
            self.mark.push(0);
        }
        t
    }

    /// Inserts point `pi`.
    fn insert(&mut self, pi: u32) -> Result<(), DelaunayError> {
        let t0 = self.walker.locate(self.pts, &self.tds, pi)?;
        self.stamp = self.stamp.wrapping_add(2);
        if self.stamp < 2 {
            self.mark.iter_mut().for_each(|m| *m = 0);
            self.stamp = 2;
        }
        let s_in = self.stamp;
        let s_out = self.stamp + 1;
        let pts = self.pts;

        // 1. The cavity: tetrahedra in conflict, connected to t0.
        self.cavity.clear();
        self.boundary.clear();
        self.stack.clear();
        self.mark[t0 as usize] = s_in;
        self.cavity.push(t0);
        self.stack.push(t0);
        while let Some(c) = self.stack.pop() {
            let nb = self.tds.nbrs[c as usize];
            for (i, &n) in nb.iter().enumerate() {
                let m = self.mark[n as usize];
                if m == s_in {
                    continue;
                }
                if m != s_out {
                    if in_conflict(pts, self.tds.verts[n as usize], pi) {
                        self.mark[n as usize] = s_in;
                        self.cavity.push(n);
                        self.stack.push(n);
                        continue;
                    }
                    self.mark[n as usize] = s_out;
                }
                self.boundary.push((c, i as u8));
            }
        }

        // 2. Slots for the new tetrahedra: the cavity's first, then fresh.
        let nb = self.boundary.len();
        self.slots.clear();
        for j in 0..nb {
            let t = if j < self.cavity.len() {
                self.cavity[j]
            } else {
                self.alloc()
            };
            self.slots.push(t);
        }

        // 3. New tetrahedra (cone from pi over each boundary face), their
        //    outer neighbours and where those point back.
        self.new_v.clear();
        self.new_n.clear();
        self.outer.clear();
        for &(c, i) in &self.boundary {
            let (c, i) = (c as usize, i as usize);
            let mut v = self.tds.verts[c];
            v[i] = pi;
            let out = self.tds.nbrs[c][i];
            let mut n = [NONE; 4];
            n[i] = out;
            let back = self.tds.nbrs[out as usize]
                .iter()
                .position(|&x| x == c as u32)
                .expect("adjacency is symmetric");
            self.outer.push((out, back as u8));
            self.new_v.push(v);
            self.new_n.push(n);
        }

        // 4. Link the new tetrahedra to each other through the edges of the
        //    cavity boundary (each shared by exactly two boundary faces).
        self.edges.reset(nb * 3 / 2);
        for j in 0..nb {
            let i = self.boundary[j].1 as usize;
            let v = self.new_v[j];
            for f in 0..4 {
                if f == i {
                    continue;
                }
                let (ka, kb) = EDGE[i][f];
                let (a, b) = (u64::from(v[ka]), u64::from(v[kb]));
                let key = (a << 32) | b;
                let want = (b << 32) | a;
                let val = ((j as u32) << 2) | f as u32;
                if let Some(other) = self.edges.find_or_insert(want, key, val) {
                    let (j2, f2) = ((other >> 2) as usize, (other & 3) as usize);
                    self.new_n[j][f] = self.slots[j2];
                    self.new_n[j2][f2] = self.slots[j];
                }
            }
        }

        // 5. Write.
        for j in 0..nb {
            let (out, back) = self.outer[j];
            self.tds.nbrs[out as usize][back as usize] = self.slots[j];
        }
        for j in 0..nb {
            let t = self.slots[j] as usize;
            self.tds.verts[t] = self.new_v[j];
            self.tds.nbrs[t] = self.new_n[j];
        }
        for j in nb..self.cavity.len() {
            let t = self.cavity[j];
            self.tds.kill(t);
        }
        // Continue walking from a finite new tetrahedron.
        self.walker.last = self.slots[nb - 1];
        for j in (0..nb).rev() {
            if infinite_position(&self.new_v[j]).is_none() {
                self.walker.last = self.slots[j];
                break;
            }
        }
        Ok(())
    }
}

/// Checks the input, then builds the triangulation. Returns the compacted
/// storage (vertex and neighbour arrays, number of finite tetrahedra).
pub(crate) fn build(pts: &[Point3]) -> Result<(Tds, usize), DelaunayError> {
    validate(pts)?;
    let order = brio_hilbert_order(pts);
    let simplex = initial_simplex(pts, &order)?;
    let mut b = Builder::new(pts);
    b.init(simplex);
    for &pi in &order {
        if simplex.contains(&pi) {
            continue;
        }
        b.insert(pi)?;
    }
    let Builder { mut tds, mark, .. } = b;
    drop(mark);
    drop(order);
    let n_finite = tds.compact();
    Ok((tds, n_finite))
}

/// Largest coordinate magnitude accepted (keeps the exact predicates free
/// of overflow).
pub(crate) const MAX_COORD: f64 = 1.2676506002282294e30; // 2^100
/// Smallest nonzero coordinate magnitude accepted (keeps them free of
/// underflow).
pub(crate) const MIN_COORD: f64 = 7.888609052210118e-31; // 2^-100

fn validate(pts: &[Point3]) -> Result<(), DelaunayError> {
    if pts.len() >= INFINITE as usize - 1 {
        return Err(DelaunayError::TooManyPoints(pts.len()));
    }
    for (i, p) in pts.iter().enumerate() {
        if p.iter().any(|x| !x.is_finite()) {
            return Err(DelaunayError::NonFinite {
                index: i,
                point: *p,
            });
        }
        if p
            .iter()
            .any(|x| x.abs() > MAX_COORD || (*x != 0.0 && x.abs() < MIN_COORD))
        {
            return Err(DelaunayError::OutOfRange {
                index: i,
                point: *p,
            });
        }
    }
    if pts.len() < 4 {
        return Err(DelaunayError::TooFewPoints(pts.len()));
    }
    Ok(())
}

/// Four affinely independent points, the first ones found in `order`.
fn initial_simplex(pts: &[Point3], order: &[u32]) -> Result<[u32; 4], DelaunayError> {
    let p = |i: u32| pts[i as usize];
    let a = order[0];
    let b = order
        .iter()
        .copied()
        .find(|&i| !same_point(p(i), p(a)))
        .ok_or(DelaunayError::AllCoincident)?;
    let c = order
        .iter()
        .copied()
        .find(|&i| projection_axis(p(a), p(b), p(i)).is_some())
        .ok_or(DelaunayError::Collinear)?;
    let d = order
        .iter()
        .copied()
        .find(|&i| orientation(p(a), p(b), p(c), p(i)) != Sign::Zero)
        .ok_or(DelaunayError::Coplanar)?;
    Ok([a, b, c, d])
}
