//! Topology: flat tetrahedron storage (four vertex and four neighbour
//! indices per tetrahedron, `u32`), free-list reuse of dead tetrahedra and
//! the final compaction. Nothing here reads coordinates.

use super::INFINITE;

/// Marks a dead tetrahedron (in its vertex slot 0) while building.
pub(crate) const DEAD: u32 = u32::MAX - 1;
/// A neighbour that is not linked yet.
pub(crate) const NONE: u32 = u32::MAX;

/// For a tetrahedron whose new vertex sits at position `i`, and a face `j`
/// (`j != i`), the two other positions `(k, l)` such that `(i, j, k, l)` is
/// an even permutation of `(0, 1, 2, 3)`. In two positively oriented
/// tetrahedra sharing the face through the new vertex and the edge, the
/// edge appears as `(a, b)` in one and `(b, a)` in the other.
pub(crate) const EDGE: [[(usize, usize); 4]; 4] = {
    let mut t = [[(0usize, 0usize); 4]; 4];
    let mut i = 0;
    while i < 4 {
        let mut j = 0;
        while j < 4 {
            if i != j {
                let mut k = 0;
                while k == i || k == j {
                    k += 1;
                }
                let mut l = k + 1;
                while l == i || l == j {
                    l += 1;
                }
                // Parity of (i, j, k, l): count inversions.
                let p = [i, j, k, l];
                let mut inv = 0;
                let mut a = 0;
                while a < 4 {
                    let mut b = a + 1;
                    while b < 4 {
                        if p[a] > p[b] {
                            inv += 1;
                        }
                        b += 1;
                    }
                    a += 1;
                }
                t[i][j] = if inv % 2 == 0 { (k, l) } else { (l, k) };
            }
            j += 1;
        }
        i += 1;
    }
    t
};

/// Position of the infinite vertex in `v`, if any.
#[inline]
pub(crate) fn infinite_position(v: &[u32; 4]) -> Option<usize> {
    v.iter().position(|&x| x == INFINITE)
}

/// The tetrahedra under construction.
#[derive(Debug, Default)]
pub(crate) struct Tds {
    /// Vertices of each tetrahedron (`[DEAD; 4]` when dead).
    pub verts: Vec<[u32; 4]>,
    /// Neighbour `i` of a tetrahedron is across the face opposite vertex `i`.
    pub nbrs: Vec<[u32; 4]>,
    /// Dead slots to reuse.
    pub free: Vec<u32>,
}

impl Tds {
    /// Storage for about `tets` tetrahedra.
    pub fn with_capacity(tets: usize) -> Tds {
        Tds {
            verts: Vec::with_capacity(tets),
            nbrs: Vec::with_capacity(tets),
            free: Vec::new(),
        }
    }

    /// A slot for a new tetrahedron (reused when possible). The caller must
    /// write it.
    #[inline]
    pub fn alloc(&mut self) -> u32 {
        if let Some(t) = self.free.pop() {
            return t;
        }
        let t = self.verts.len();
        if t == self.verts.capacity() {
            // Grow by a quarter rather than doubling: keeps the peak memory
            // low on large inputs.
            let extra = (t / 4).max(64);
            self.verts.reserve_exact(extra);
            self.nbrs.reserve_exact(extra);
        }
        self.verts.push([DEAD; 4]);
        self.nbrs.push([NONE; 4]);
        t as u32
    }

    /// Marks `t` dead and queues its slot for reuse.
    #[inline]
    pub fn kill(&mut self, t: u32) {
        self.verts[t as usize] = [DEAD; 4];
        self.nbrs[t as usize] = [NONE; 4];
        self.free.push(t);
    }

    /// Links every pair of tetrahedra in `ts` that share a face, by brute
    /// force (for the handful of tetrahedra of the initial simplex).
    pub fn link_brute(&mut self, ts: &[u32]) {
        for &t in ts {
            for &u in ts {
                if t == u {
                    continue;
                }
                let vt = self.verts[t as usize];
                let vu = self.verts[u as usize];
                for i in 0..4 {
                    let face: Vec<u32> = (0..4).filter(|&k| k != i).map(|k| vt[k]).collect();
                    let shared = face.iter().all(|x| vu.contains(x));
                    if shared {
                        self.nbrs[t as usize][i] = u;
                    }
                }
            }
        }
    }

    /// Removes dead tetrahedra and renumbers the rest: finite tetrahedra
    /// first, then infinite ones, each in their current order. In place
    /// (one `u32` per tetrahedron of scratch). Returns the number of finite
    /// tetrahedra.
    pub fn compact(&mut self) -> usize {
        let len = self.verts.len();
        let mut perm: Vec<u32> = Vec::with_capacity(len);
        let mut n_finite = 0u32;
        let mut n_live = 0u32;
        for v in &self.verts {
            if v[0] != DEAD {
                n_live += 1;
                if infinite_position(v).is_none() {
                    n_finite += 1;
                }
            }
        }
        let (mut next_f, mut next_i, mut next_d) = (0u32, n_finite, n_live);
        for v in &self.verts {
            let slot = if v[0] == DEAD {
                &mut next_d
            } else if infinite_position(v).is_none() {
                &mut next_f
            } else {
                &mut next_i
            };
            perm.push(*slot);
            *slot += 1;
        }
        for n in &mut self.nbrs {
            for x in n.iter_mut() {
                if *x != NONE {
                    *x = perm[*x as usize];
                }
            }
        }
        // Apply the permutation in place by following its cycles.
        for i in 0..len {
            while perm[i] as usize != i {
                let j = perm[i] as usize;
                self.verts.swap(i, j);
                self.nbrs.swap(i, j);
                perm.swap(i, j);
            }
        }
        self.verts.truncate(n_live as usize);
        self.nbrs.truncate(n_live as usize);
        self.verts.shrink_to_fit();
        self.nbrs.shrink_to_fit();
        self.free = Vec::new();
        n_finite as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edge_table_is_even() {
        for i in 0..4 {
            for j in 0..4 {
                if i != j {
                    let (k, l) = EDGE[i][j];
                    let mut s = [i, j, k, l];
                    s.sort_unstable();
                    assert_eq!(s, [0, 1, 2, 3]);
                }
            }
        }
        assert_eq!(EDGE[0][1], (2, 3));
        assert_eq!(EDGE[1][0], (3, 2));
    }
}
