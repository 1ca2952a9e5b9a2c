//! Topology: flat tetrahedron storage (four vertex and four neighbour
//! indices per tetrahedron, `u32`), free-list reuse of dead tetrahedra and
//! the final compaction. Nothing here reads coordinates.

use super::INFINITE;

/// Marks a dead tetrahedron (in its vertex slot 0) while building.
pub(crate) const DEAD: u32 = u32::MAX - 1;
/// Mask of the neighbour index bits; the top bit of `n[0]` flags a
/// tetrahedron of the current cavity while inserting.
pub(crate) const IDX: u32 = 0x7fff_ffff;
/// The cavity flag (top bit of `n[0]`).
pub(crate) const FLAG: u32 = !IDX;
/// A neighbour that is not linked yet.
pub(crate) const NONE: u32 = IDX;
/// Most tetrahedra the storage can index.
pub(crate) const MAX_TETS: usize = IDX as usize - 1;

/// One tetrahedron: four vertices and four neighbours (neighbour `i` is
/// across the face opposite vertex `i`), in half a cache line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C, align(32))]
pub(crate) struct Tet {
    /// Vertex indices (`INFINITE` for the point at infinity).
    pub v: [u32; 4],
    /// Neighbour indices.
    pub n: [u32; 4],
}

/// A dead tetrahedron.
pub(crate) const DEAD_TET: Tet = Tet {
    v: [DEAD; 4],
    n: [NONE; 4],
};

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

/// Asks the processor to start loading tetrahedron `t` into the cache: the
/// cavity search and the walk jump between tetrahedra far apart in memory,
/// and each visit would otherwise stall on a cache miss. A hint only (no
/// effect elsewhere than x86_64).
#[inline(always)]
pub(crate) fn prefetch(tets: &[Tet], t: u32) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        // Wrapping arithmetic: a hint for an index out of range is harmless
        // and computing its address must not be undefined behaviour.
        let p = tets.as_ptr().wrapping_add(t as usize);
        // SAFETY: a prefetch never faults and does not access memory
        // architecturally; SSE is part of the x86_64 baseline.
        unsafe { _mm_prefetch::<_MM_HINT_T0>(p.cast()) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (tets, t);
}

/// Position of the infinite vertex in `v`, if any.
#[inline]
pub(crate) fn infinite_position(v: &[u32; 4]) -> Option<usize> {
    v.iter().position(|&x| x == INFINITE)
}

/// The tetrahedra under construction.
#[derive(Debug, Default)]
pub(crate) struct Tds {
    /// All slots, live and dead.
    pub tets: Vec<Tet>,
    /// Dead slots to reuse.
    pub free: Vec<u32>,
}

impl Tds {
    /// Storage for about `tets` tetrahedra.
    pub fn with_capacity(tets: usize) -> Tds {
        Tds {
            tets: Vec::with_capacity(tets),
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
        let t = self.tets.len();
        if t == self.tets.capacity() {
            // Grow by a quarter rather than doubling: keeps the peak memory
            // low on large inputs.
            self.tets.reserve_exact((t / 4).max(64));
        }
        self.tets.push(DEAD_TET);
        t as u32
    }

    /// Marks `t` dead and queues its slot for reuse.
    #[inline]
    pub fn kill(&mut self, t: u32) {
        self.tets[t as usize] = DEAD_TET;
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
                let vt = self.tets[t as usize].v;
                let vu = self.tets[u as usize].v;
                for i in 0..4 {
                    let shared = (0..4).filter(|&k| k != i).all(|k| vu.contains(&vt[k]));
                    if shared {
                        self.tets[t as usize].n[i] = u;
                    }
                }
            }
        }
    }

    /// Moves the live tetrahedron `from` to the dead slot `to`, relinking
    /// its neighbours; `from` becomes dead.
    fn move_tet(&mut self, from: u32, to: u32) {
        let t = self.tets[from as usize];
        self.tets[to as usize] = t;
        for &nb in &t.n {
            let nn = &mut self.tets[nb as usize].n;
            if let Some(x) = nn.iter_mut().find(|x| **x == from) {
                *x = to;
            }
        }
        self.tets[from as usize] = DEAD_TET;
    }

    /// Removes dead tetrahedra and renumbers the rest: finite tetrahedra
    /// first, then infinite ones. Only the infinite tetrahedra and the
    /// finite ones that fill holes move (few), each with its neighbours'
    /// links. Returns the number of finite tetrahedra.
    pub fn compact(&mut self) -> usize {
        let len = self.tets.len();
        let infinite: Vec<u32> = (0..len as u32)
            .filter(|&t| {
                let v = &self.tets[t as usize].v;
                v[0] != DEAD && infinite_position(v).is_some()
            })
            .collect();
        let n_finite = self
            .tets
            .iter()
            .filter(|t| t.v[0] != DEAD && infinite_position(&t.v).is_none())
            .count();
        // 1. Infinite tetrahedra to fresh slots at the end.
        self.tets.reserve_exact(infinite.len());
        for &t in &infinite {
            let to = self.tets.len() as u32;
            self.tets.push(DEAD_TET);
            self.move_tet(t, to);
        }
        // 2. Holes below n_finite filled from the top of [n_finite, len).
        let mut src = len;
        for h in 0..n_finite {
            if self.tets[h].v[0] == DEAD {
                loop {
                    src -= 1;
                    if self.tets[src].v[0] != DEAD {
                        break;
                    }
                }
                self.move_tet(src as u32, h as u32);
            }
        }
        // 3. Infinite tetrahedra down to [n_finite, n_finite + h).
        for k in 0..infinite.len() {
            self.move_tet((len + k) as u32, (n_finite + k) as u32);
        }
        self.tets.truncate(n_finite + infinite.len());
        // Give back large slack only (shrinking may copy the whole array).
        if self.tets.capacity() > self.tets.len() + self.tets.len() / 8 {
            self.tets.shrink_to_fit();
        }
        self.free = Vec::new();
        n_finite
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edge_table_is_even() {
        for (i, row) in EDGE.iter().enumerate() {
            for (j, &(k, l)) in row.iter().enumerate() {
                if i != j {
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
