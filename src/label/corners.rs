//! The corners of every triangle, for Lemma 1's range search with a radius
//! per triangle: each (corner, triangle) pair carries its own squared
//! search radius, and a corner the largest of its triangles'. A query
//! finds, around a point `c`, every triangle with a corner within that
//! triangle's radius of `c`, through a hierarchy of grids (see
//! [`CornerGrid`]): one hashed cell per level, no tree to descend.

use crate::geom::{self, Point3};

/// A corner: a mesh vertex with its triangles.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Corner {
    pub pos: Point3,
    /// The largest squared search radius of its triangles.
    pub r2: f64,
    /// Range in the list of (triangle, squared search radius).
    pub tris: (u32, u32),
}

/// The corners, their triangle lists, and the grid over them, built on
/// first use (or by [`build_grid`](Self::build_grid)).
#[derive(Debug, Default)]
pub(crate) struct Corners {
    corners: Vec<Corner>,
    tris: Vec<(u32, f64)>,
    grid: std::sync::OnceLock<CornerGrid>,
}

impl Corners {
    /// `corners` with their ranges in `tris`. Queries read memory in runs
    /// when corners near in space are near in the list, and so are their
    /// ranges (the caller's order is kept).
    pub(crate) fn new(corners: Vec<Corner>, tris: Vec<(u32, f64)>) -> Self {
        Corners {
            corners,
            tris,
            grid: std::sync::OnceLock::new(),
        }
    }

    /// Builds the grid now rather than at the first query.
    pub(crate) fn build_grid(&self) {
        self.grid();
    }

    fn grid(&self) -> &CornerGrid {
        self.grid.get_or_init(|| CornerGrid::new(&self.corners))
    }

    /// Every corner's triangles, in the order of the list.
    pub(crate) fn triangles(&self) -> impl Iterator<Item = u32> + '_ {
        self.tris.iter().map(|&(t, _)| t)
    }

    /// Renames every triangle `t` to `rename[t]`.
    pub(crate) fn rename_triangles(&mut self, rename: &[u32]) {
        for (t, _) in &mut self.tris {
            *t = rename[*t as usize];
        }
    }

    /// Calls `f` with `|q - c|^2` and the triangle for every (corner `q`,
    /// triangle) pair with `|q - c|^2` at most the pair's squared radius.
    pub(crate) fn for_each_within(&self, c: Point3, mut f: impl FnMut(f64, u32)) {
        self.grid().for_each_corner(c, |i| {
            let e = &self.corners[i as usize];
            let d2 = geom::dist2(e.pos, c);
            if d2 <= e.r2 {
                for &(t, r2) in &self.tris[e.tris.0 as usize..e.tris.1 as usize] {
                    if d2 <= r2 {
                        f(d2, t);
                    }
                }
            }
        });
    }
}

/// Relative growth of the boxes entered in the grid: covers the rounding of
/// their bounds, so that a point within a corner's radius in exact
/// arithmetic always finds the corner in its cell (cell indices are
/// monotone in the coordinate).
const BOX_PAD: f64 = 1e-9;

/// Bits of a cell index per axis in a grid key.
const AXIS_BITS: u32 = 19;

/// A hierarchy of grids over the corners: level `k` has cells of size
/// `g 2^k`, and each corner is entered, at the finest level whose cells
/// are at least its diameter `2 rho` (`rho^2` its largest squared search
/// radius), in the at most 8 cells that meet the box of half-width `rho`
/// around it. A point then finds every corner whose ball contains it in
/// one cell per level, by hashing.
#[derive(Clone, Debug, Default)]
struct CornerGrid {
    origin: Point3,
    /// The cell size of level 0.
    base: f64,
    /// The levels that hold corners: (level, inverse cell size).
    levels: Vec<(u32, f64)>,
    /// Open addressing over the non-empty cells: (key, start, end) into
    /// `members`; `u64::MAX` marks an empty slot.
    slots: Vec<(u64, u32, u32)>,
    shift: u32,
    /// Corner indices, cell after cell.
    members: Vec<u32>,
}

impl CornerGrid {
    fn new(corners: &[Corner]) -> Self {
        if corners.is_empty() {
            return CornerGrid::default();
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        let mut smallest = f64::INFINITY;
        for c in corners {
            let r = c.r2.sqrt();
            for k in 0..3 {
                lo[k] = lo[k].min(c.pos[k] - 2.0 * r);
                hi[k] = hi[k].max(c.pos[k] + 2.0 * r);
            }
            if r > 0.0 {
                smallest = smallest.min(r);
            }
        }
        let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        // Cell indices must fit their bits; finer cells than that hold
        // more corners, which is only slower.
        let floor = extent / f64::from(1u32 << AXIS_BITS) * 2.0;
        let mut g = smallest.max(floor);
        if !(g > 0.0 && g.is_finite()) {
            g = if extent > 0.0 { extent } else { 1.0 };
        }
        let mut grid = CornerGrid {
            origin: lo,
            base: g,
            slots: vec![(u64::MAX, 0, 0); 1024],
            shift: 64 - 10,
            ..CornerGrid::default()
        };
        let mut present: Vec<u32> = corners.iter().map(|c| grid.level_of(c)).collect();
        present.sort_unstable();
        present.dedup();
        grid.levels = present.iter().map(|&k| (k, grid.inverse_size(k))).collect();
        // Bucket the corners by cell through the table itself: count, then
        // place (a cell's corners stay in corner order).
        let mut cells = 0usize;
        for c in corners {
            grid.for_each_cell(c, |grid, key| {
                if 2 * (cells + 1) > grid.slots.len() {
                    grid.grow_table();
                }
                let s = grid.find_or_insert(key);
                cells += usize::from(grid.slots[s].2 == 0);
                grid.slots[s].2 += 1;
            });
        }
        let mut next = 0u32;
        for slot in &mut grid.slots {
            if slot.0 != u64::MAX {
                let count = slot.2;
                (slot.1, slot.2) = (next, next);
                next += count;
            }
        }
        grid.members = vec![0; next as usize];
        for (i, c) in corners.iter().enumerate() {
            grid.for_each_cell(c, |grid, key| {
                let s = grid.find_or_insert(key);
                grid.members[grid.slots[s].2 as usize] = i as u32;
                grid.slots[s].2 += 1;
            });
        }
        grid
    }

    /// The level of a corner: the finest whose cells are at least its
    /// diameter `2 rho` wide (fewer cells to enter than at `rho`, for a few
    /// more corners per query: with the tight free-edge bound, lists are
    /// built for a small share of the points).
    fn level_of(&self, c: &Corner) -> u32 {
        let d = 2.0 * c.r2.sqrt();
        let mut k = 0u32;
        while self.base * f64::powi(2.0, k as i32) < d && k < 60 {
            k += 1;
        }
        k
    }

    fn inverse_size(&self, level: u32) -> f64 {
        1.0 / (self.base * f64::powi(2.0, level as i32))
    }

    /// Calls `f` with the key of every cell of the corner's level that
    /// meets the box of half-width `rho` around it (8, or up to 27 when the
    /// rounding pad crosses a cell boundary).
    fn for_each_cell(&mut self, c: &Corner, mut f: impl FnMut(&mut Self, u64)) {
        let (r, k) = (c.r2.sqrt(), self.level_of(c));
        let inv = self.inverse_size(k);
        let range = |a: usize| {
            let pad = BOX_PAD * (r + c.pos[a].abs() + self.origin[a].abs());
            (
                self.index(inv, a, c.pos[a] - r - pad),
                self.index(inv, a, c.pos[a] + r + pad),
            )
        };
        let (x, y, z) = (range(0), range(1), range(2));
        for ix in x.0..=x.1 {
            for iy in y.0..=y.1 {
                for iz in z.0..=z.1 {
                    f(self, key(k, [ix, iy, iz]));
                }
            }
        }
    }

    /// Doubles the table (counts only: before the corners are placed).
    fn grow_table(&mut self) {
        let bigger = vec![(u64::MAX, 0, 0); 2 * self.slots.len()];
        let old = std::mem::replace(&mut self.slots, bigger);
        self.shift -= 1;
        for (key, _, count) in old.into_iter().filter(|s| s.0 != u64::MAX) {
            let s = self.find_or_insert(key);
            self.slots[s].2 = count;
        }
    }

    /// The cell index of coordinate `x` along axis `a` for inverse cell
    /// size `inv`, clamped (monotone in `x`).
    #[inline]
    fn index(&self, inv: f64, a: usize, x: f64) -> u64 {
        let f = (x - self.origin[a]) * inv;
        if f >= 1.0 {
            (f as u64).min((1 << AXIS_BITS) - 1)
        } else {
            0
        }
    }

    /// The slot of `key`, taken for it if it has none.
    fn find_or_insert(&mut self, key: u64) -> usize {
        let mask = self.slots.len() - 1;
        let mut s = self.slot(key);
        while self.slots[s].0 != key {
            if self.slots[s].0 == u64::MAX {
                self.slots[s].0 = key;
                break;
            }
            s = (s + 1) & mask;
        }
        s
    }

    #[inline]
    fn slot(&self, key: u64) -> usize {
        (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> self.shift) as usize
    }

    /// Calls `f` with every corner entered in a cell containing `c`: every
    /// corner whose ball contains `c`, and some others, each once.
    #[inline]
    fn for_each_corner(&self, c: Point3, mut f: impl FnMut(u32)) {
        let mask = self.slots.len().wrapping_sub(1);
        for &(k, inv) in &self.levels {
            let cell = key(k, [0, 1, 2].map(|a| self.index(inv, a, c[a])));
            let mut s = self.slot(cell);
            loop {
                let (at, start, end) = self.slots[s];
                if at == cell {
                    for &i in &self.members[start as usize..end as usize] {
                        f(i);
                    }
                    break;
                }
                if at == u64::MAX {
                    break;
                }
                s = (s + 1) & mask;
            }
        }
    }
}

/// The grid key of cell `i` at `level`.
#[inline]
fn key(level: u32, i: [u64; 3]) -> u64 {
    (u64::from(level) << (3 * AXIS_BITS)) | (i[0] << (2 * AXIS_BITS)) | (i[1] << AXIS_BITS) | i[2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Corners at random places with radii over four orders of magnitude
    /// (and some zero), their triangle lists with radii up to the corner's.
    fn random_corners(rng: &mut impl Rng, n: usize) -> (Vec<Corner>, Vec<(u32, f64)>) {
        let mut corners = Vec::new();
        let mut tris = Vec::new();
        for i in 0..n {
            let pos = [0; 3].map(|_| rng.gen_range(-1.0..1.0));
            let r = if i % 7 == 0 {
                0.0
            } else {
                10f64.powf(rng.gen_range(-4.0..0.0))
            };
            let start = tris.len() as u32;
            for j in 0..rng.gen_range(1..5) {
                let own = if j == 0 { r } else { r * rng.r#gen::<f64>() };
                tris.push(((i * 8 + j) as u32, own * own));
            }
            corners.push(Corner {
                pos,
                r2: r * r,
                tris: (start, tris.len() as u32),
            });
        }
        (corners, tris)
    }

    #[test]
    fn grid_search_finds_exactly_the_pairs_in_range() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
        let (corners, tris) = random_corners(&mut rng, 2000);
        let index = Corners::new(corners.clone(), tris.clone());
        for q in 0..3000 {
            // Query points anywhere, on corners, and just off their spheres.
            let c = match q % 3 {
                0 => [0; 3].map(|_| rng.gen_range(-1.2..1.2)),
                1 => corners[q % corners.len()].pos,
                _ => {
                    let e = &corners[q % corners.len()];
                    let r = e.r2.sqrt() * (1.0 - 1e-12);
                    [e.pos[0] + r, e.pos[1], e.pos[2]]
                }
            };
            let mut found: Vec<(u32, u64)> = Vec::new();
            index.for_each_within(c, |d2, t| found.push((t, d2.to_bits())));
            found.sort_unstable();
            let mut want: Vec<(u32, u64)> = Vec::new();
            for e in &corners {
                let d2 = geom::dist2(e.pos, c);
                for &(t, r2) in &tris[e.tris.0 as usize..e.tris.1 as usize] {
                    if d2 <= r2 {
                        want.push((t, d2.to_bits()));
                    }
                }
            }
            want.sort_unstable();
            assert_eq!(found, want, "query {q} at {c:?}");
        }
    }

    #[test]
    fn coincident_corners_and_one_corner_work() {
        let one = Corner {
            pos: [1.0, 2.0, 3.0],
            r2: 0.25,
            tris: (0, 1),
        };
        let index = Corners::new(
            vec![
                one,
                Corner {
                    tris: (1, 2),
                    ..one
                },
            ],
            vec![(7, 0.25), (9, 0.0)],
        );
        let mut found = Vec::new();
        index.for_each_within([1.0, 2.0, 3.4], |_, t| found.push(t));
        assert_eq!(found, [7]);
        found.clear();
        index.for_each_within([1.0, 2.0, 3.0], |_, t| found.push(t));
        found.sort_unstable();
        assert_eq!(found, [7, 9]);
        let empty = Corners::new(Vec::new(), Vec::new());
        empty.for_each_within([0.0; 3], |_, _| panic!("nothing to find"));
    }
}
