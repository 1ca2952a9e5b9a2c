//! Incremental Bowyer-Watson insertion: find the conflict region (cavity) of
//! the new point by a search from one tetrahedron in conflict, then replace
//! it by the star of the point over the cavity boundary.

use super::locate::Walker;
use super::order::brio_hilbert_order;
use super::tds::{infinite_position, prefetch, Tds, Tet, DEAD, EDGE, FLAG, IDX, MAX_TETS, NONE};
use super::{DelaunayError, INFINITE};
use crate::geom::predicates::{
    incircle_coplanar_sos, insphere_sos_degenerate, orientation, projection_axis, same_point, Sign,
    StaticFilter,
};
use crate::geom::Point3;

/// Does the (perturbed) circumsphere of the tetrahedron `v` contain point
/// `pi`? For an infinite tetrahedron the "circumsphere" is the open half
/// space beyond its finite face, plus the (perturbed) circumdisk of that
/// face in its plane. The tetrahedron must be positively oriented.
/// `pts` is indexed by the vertex numbers of `v` and `pi`; `ids` maps them
/// to the input indices that rank the symbolic perturbation (`None`: the
/// identity).
#[inline]
pub(crate) fn in_conflict(
    filter: &StaticFilter,
    pts: &[Point3],
    ids: Option<&[u32]>,
    v: [u32; 4],
    pi: u32,
) -> bool {
    let id = |x: u32| ids.map_or(x, |m| m[x as usize]);
    let p = pts[pi as usize];
    match infinite_position(&v) {
        None => {
            let q = [
                pts[v[0] as usize],
                pts[v[1] as usize],
                pts[v[2] as usize],
                pts[v[3] as usize],
            ];
            match filter.insphere(q[0], q[1], q[2], q[3], p) {
                Sign::Positive => true,
                Sign::Negative => false,
                Sign::Zero => insphere_sos_degenerate(q, v.map(id), p, id(pi)) == Sign::Positive,
            }
        }
        Some(k) => {
            let mut q = [p; 4];
            for j in 0..4 {
                if j != k {
                    q[j] = pts[v[j] as usize];
                }
            }
            match filter.orientation(q[0], q[1], q[2], q[3]) {
                Sign::Positive => true,
                Sign::Negative => false,
                Sign::Zero => {
                    let mut tri = [p; 3];
                    let mut tri_ids = [0u32; 3];
                    let mut m = 0;
                    for j in 0..4 {
                        if j != k {
                            tri[m] = pts[v[j] as usize];
                            tri_ids[m] = id(v[j]);
                            m += 1;
                        }
                    }
                    incircle_coplanar_sos(tri, tri_ids, p, id(pi)) == Sign::Positive
                }
            }
        }
    }
}

/// Small open-addressing table from boundary edges to (new tet, face),
/// cleared in O(1) by a generation stamp.
#[derive(Debug, Default)]
struct EdgeTable {
    /// (key, value, stamp) per slot.
    slots: Vec<(u64, u32, u32)>,
    stamp: u32,
    shift: u32,
}

impl EdgeTable {
    /// Empties the table, sized for `n` insertions.
    fn reset(&mut self, n: usize) {
        let want = (4 * n).next_power_of_two().max(128);
        if want > self.slots.len() {
            self.slots = vec![(0, 0, 0); want];
            self.stamp = 0;
            self.shift = 64 - want.trailing_zeros();
        }
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.slots.iter_mut().for_each(|s| s.2 = 0);
            self.stamp = 1;
        }
    }

    /// Inserts `key -> val` (`key` must be absent).
    #[inline]
    fn insert(&mut self, key: u64, val: u32) {
        let mask = self.slots.len() - 1;
        let mut s = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> self.shift) as usize;
        while self.slots[s].2 == self.stamp {
            s = (s + 1) & mask;
        }
        self.slots[s] = (key, val, self.stamp);
    }

    /// The value of `key`, which must be present.
    #[inline]
    fn get(&self, key: u64) -> u32 {
        let mask = self.slots.len() - 1;
        let mut s = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> self.shift) as usize;
        // A present key is found before any slot of an older generation.
        while self.slots[s].0 != key && self.slots[s].2 == self.stamp {
            s = (s + 1) & mask;
        }
        self.slots[s].1
    }
}

/// Position of `x` in `n` (which must contain it), without branches.
#[inline]
fn index_of(n: &[u32; 4], x: u32) -> usize {
    (usize::from(n[1] & IDX == x))
        | (usize::from(n[2] & IDX == x) << 1)
        | (usize::from(n[3] & IDX == x) * 3)
}

/// A face of the cavity boundary, face `i` of a cavity tet, as the new
/// tetrahedron on it: the cavity tet's vertices `v` with the new point at
/// position `i`, the tet `out` beyond the face and the face `back` of
/// `out` that is the same face.
#[derive(Clone, Copy, Debug)]
struct Facet {
    v: [u32; 4],
    out: u32,
    i: u8,
    back: u8,
}

/// Incremental construction state.
pub(crate) struct Builder<'a> {
    /// Points in insertion order (vertex `k` is the `k`-th inserted).
    pub pts: &'a [Point3],
    /// Input index of each vertex.
    pub orig: &'a [u32],
    /// Static filter for the bounding box of the points.
    filter: StaticFilter,
    pub tds: Tds,
    walker: Walker,
    cavity: Vec<u32>,
    boundary: Vec<Facet>,
    slots: Vec<u32>,
    edges: EdgeTable,
}

impl<'a> Builder<'a> {
    fn new(pts: &'a [Point3], orig: &'a [u32]) -> Self {
        // About 6.8 tetrahedra per point for random points and surface
        // samples (more on some surfaces); grows by a quarter when needed.
        let cap = pts.len() * 7 + 64;
        Builder {
            pts,
            orig,
            filter: StaticFilter::new(pts),
            tds: Tds::with_capacity(cap),
            walker: Walker::default(),
            cavity: Vec::new(),
            boundary: Vec::new(),
            slots: Vec::new(),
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
        let mut ts = vec![self.tds.alloc()];
        self.tds.tets[ts[0] as usize].v = s;
        for i in 0..4 {
            let mut v = s;
            v[i] = INFINITE;
            // Replacing vertex i by a point beyond face i flips the sign:
            // swap two finite vertices to make it positive.
            let (a, b) = EDGE[i][(i + 1) % 4];
            v.swap(a, b);
            let t = self.tds.alloc();
            self.tds.tets[t as usize].v = v;
            ts.push(t);
        }
        self.tds.link_brute(&ts);
        self.walker.last = ts[0];
    }

    /// Inserts point `pi`.
    fn insert(&mut self, pi: u32) -> Result<(), DelaunayError> {
        let t0 = self
            .walker
            .locate(&self.filter, self.pts, self.orig, &self.tds, pi)?;
        let pts = self.pts;
        let tets = &mut self.tds.tets;

        // 1. The cavity: tetrahedra in conflict, connected to t0, flagged
        //    in the top bit of n[0] (the flag disappears when they are
        //    overwritten); tetrahedra found not in conflict are flagged in
        //    n[1] until step 3.
        //    Breadth first (the cavity list is the queue): a tetrahedron is
        //    visited long after it was found, when the neighbours prefetched
        //    then have arrived.
        self.cavity.clear();
        self.boundary.clear();
        tets[t0 as usize].n[0] |= FLAG;
        self.cavity.push(t0);
        let mut next = 0;
        while let Some(&c) = self.cavity.get(next) {
            next += 1;
            let Tet { v: cv, n: nb } = tets[c as usize];
            for (i, &n) in nb.iter().enumerate() {
                let n = n & IDX;
                let tn = &mut tets[n as usize];
                if tn.n[0] & FLAG != 0 {
                    continue;
                }
                if tn.n[1] & FLAG == 0 {
                    if in_conflict(&self.filter, pts, Some(self.orig), tn.v, pi) {
                        tn.n[0] |= FLAG;
                        // Its neighbours are tested later: load them now.
                        let nn = tn.n;
                        for &m in &nn {
                            prefetch(tets, m & IDX);
                        }
                        self.cavity.push(n);
                        continue;
                    }
                    tn.n[1] |= FLAG;
                }
                // Element-wise selects rather than a store at a variable
                // index (which stalls store-to-load forwarding of the whole
                // record).
                self.boundary.push(Facet {
                    v: std::array::from_fn(|k| if k == i { pi } else { cv[k] }),
                    out: n,
                    i: i as u8,
                    back: index_of(&tn.n, c) as u8,
                });
            }
        }

        // 2. Slots for the new tetrahedra: the cavity's first, then fresh.
        let nb = self.boundary.len();
        self.slots.clear();
        self.slots
            .extend_from_slice(&self.cavity[..nb.min(self.cavity.len())]);
        for _ in self.cavity.len()..nb {
            let t = self.tds.alloc();
            self.slots.push(t);
        }
        if self.tds.tets.len() > MAX_TETS {
            return Err(DelaunayError::TooManyPoints(pts.len()));
        }
        let tets = &mut self.tds.tets;

        // 3. Write the new tetrahedra (cone from pi over each boundary face;
        //    all cavity data has been read), and link the outer tetrahedra
        //    back to them.
        for (f, &slot) in self.boundary.iter().zip(&self.slots) {
            let i = usize::from(f.i);
            let n = std::array::from_fn(|k| if k == i { f.out } else { NONE });
            tets[slot as usize] = Tet { v: f.v, n };
            let on = &mut tets[f.out as usize].n;
            on[f.back as usize] = slot;
            on[1] &= IDX;
        }

        // 4. Link the new tetrahedra to each other through the edges of the
        //    cavity boundary (each shared by exactly two boundary faces), in
        //    place.
        self.edges.reset(nb * 3);
        // Each face through pi holds a directed boundary edge (a, b); the
        // neighbour across it is the new tetrahedron holding (b, a). Two
        // passes, register all then look up the reverses, rather than one
        // that branches on which of the two comes first (unpredictable).
        for (j, f) in self.boundary.iter().enumerate() {
            let i = usize::from(f.i);
            for (e, &(ka, kb)) in EDGE[i].iter().enumerate() {
                if e != i {
                    let key = (u64::from(f.v[ka]) << 32) | u64::from(f.v[kb]);
                    self.edges.insert(key, self.slots[j]);
                }
            }
        }
        for (f, &slot) in self.boundary.iter().zip(&self.slots) {
            let i = usize::from(f.i);
            let n = &mut tets[slot as usize].n;
            for (e, &(ka, kb)) in EDGE[i].iter().enumerate() {
                if e != i {
                    let key = (u64::from(f.v[kb]) << 32) | u64::from(f.v[ka]);
                    n[e] = self.edges.get(key);
                }
            }
        }
        for j in nb..self.cavity.len() {
            let t = self.cavity[j];
            self.tds.kill(t);
        }
        // Continue walking from a finite new tetrahedron, the first one:
        // it stands on a face of t0 or near, so it is among the small
        // tetrahedra around the point (the last ones found can reach far
        // across a thin shape, and walks from there are long).
        self.walker.last = self.slots[0];
        for (f, &slot) in self.boundary.iter().zip(&self.slots) {
            if infinite_position(&f.v).is_none() {
                self.walker.last = slot;
                break;
            }
        }
        Ok(())
    }
}

/// Checks the input, then builds the triangulation. Returns the compacted
/// storage (with input vertex numbers) and the number of finite
/// tetrahedra.
pub(crate) fn build(input: &[Point3]) -> Result<(Tds, usize), DelaunayError> {
    validate(input)?;
    // Work on a copy of the points in insertion order: neighbours in space
    // are then mostly neighbours in memory.
    let order = brio_hilbert_order(input);
    let pts: Vec<Point3> = order.iter().map(|&i| input[i as usize]).collect();
    let simplex = initial_simplex(&pts)?;
    let mut b = Builder::new(&pts, &order);
    b.init(simplex);
    for pi in 0..pts.len() as u32 {
        if simplex.contains(&pi) {
            continue;
        }
        b.insert(pi)?;
    }
    let Builder { mut tds, .. } = b;
    drop(pts);
    for t in &mut tds.tets {
        if t.v[0] != DEAD {
            for x in &mut t.v {
                if *x != INFINITE {
                    *x = order[*x as usize];
                }
            }
        }
    }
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
        if p.iter()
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

/// Four affinely independent points, the first ones found.
fn initial_simplex(pts: &[Point3]) -> Result<[u32; 4], DelaunayError> {
    let p = |i: u32| pts[i as usize];
    let all = 0..pts.len() as u32;
    let a = 0;
    let b = all
        .clone()
        .find(|&i| !same_point(p(i), p(a)))
        .ok_or(DelaunayError::AllCoincident)?;
    let c = all
        .clone()
        .find(|&i| projection_axis(p(a), p(b), p(i)).is_some())
        .ok_or(DelaunayError::Collinear)?;
    let d = all
        .clone()
        .find(|&i| orientation(p(a), p(b), p(c), p(i)) != Sign::Zero)
        .ok_or(DelaunayError::Coplanar)?;
    Ok([a, b, c, d])
}
