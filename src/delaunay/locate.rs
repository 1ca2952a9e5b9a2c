//! Point location: a visibility walk from the last inserted tetrahedron,
//! with exact orientation tests. The face to try first is chosen by a
//! fixed-seed pseudo-random generator, which makes the walk terminate even
//! on degenerate input; a linear scan backs it up should it ever run long.

use super::tds::{infinite_position, Tds, Tet, DEAD};
use super::DelaunayError;
use crate::geom::predicates::{same_point, Facing, Sign, StaticFilter};
use crate::geom::Point3;

/// Steps after which the walk chooses its faces by depth.
const DEEP_AFTER: usize = 8;

/// Walk state: where to start and the generator for face choice.
#[derive(Debug)]
pub(crate) struct Walker {
    /// The tetrahedron to start the next walk from.
    pub last: u32,
    rng: u64,
}

impl Default for Walker {
    fn default() -> Self {
        Walker {
            last: 0,
            rng: 0x2545_F491_4F6C_DD1D,
        }
    }
}

/// The orientation of tetrahedron `v` with vertex `i` replaced by `p`
/// (`v` finite).
#[inline]
fn orient_replaced(f: &StaticFilter, pts: &[Point3], v: [u32; 4], i: usize, p: Point3) -> Sign {
    let mut q = [p; 4];
    for j in 0..4 {
        if j != i {
            q[j] = pts[v[j] as usize];
        }
    }
    f.orientation(q[0], q[1], q[2], q[3])
}

impl Walker {
    #[inline]
    fn next(&mut self) -> u64 {
        // xorshift64
        let mut x = self.rng;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.rng = x;
        x
    }

    /// A tetrahedron in conflict with point `pi` (its circumsphere contains
    /// the point): a finite one containing the point in its closure, or an
    /// infinite one whose finite face the point sees strictly from outside.
    /// Fails when the point coincides with a vertex (reported with the
    /// input indices `orig`).
    pub fn locate(
        &mut self,
        filter: &StaticFilter,
        pts: &[Point3],
        orig: &[u32],
        tds: &Tds,
        pi: u32,
    ) -> Result<u32, DelaunayError> {
        let p = pts[pi as usize];
        let mut t = self.last;
        let tv = tds.tets[t as usize].v;
        if let Some(k) = infinite_position(&tv) {
            if orient_replaced(filter, pts, tv, k, p) == Sign::Positive {
                return Ok(t);
            }
            t = tds.tets[t as usize].n[k];
        }
        let mut prev = u32::MAX;
        let mut steps = 0usize;
        let limit = 64 + 4 * tds.tets.len();
        'walk: loop {
            steps += 1;
            if steps > limit {
                t = scan(filter, pts, tds, p)?;
                break;
            }
            let Tet { v, n: nb } = tds.tets[t as usize];
            // The vertices relative to p, once for the (up to) four tests.
            let seen = Facing::new(v.map(|x| pts[x as usize]), p);
            // Cross the first face (in a random order) that p lies beyond.
            // Once the walk is long, cross the one it lies deepest beyond
            // instead (ties to the first): among the thin tetrahedra of
            // surface samples a walk through any such face wanders; short
            // walks do not pay for the extra tests.
            let deep = steps > DEEP_AFTER;
            let r = (self.next() >> 32) as usize;
            let mut best: Option<(usize, f64)> = None;
            for kk in 0..4 {
                let i = (r + kk) & 3;
                if nb[i] == prev || filter.replaced(&seen, i) != Sign::Negative {
                    continue;
                }
                if !deep {
                    best = Some((i, 0.0));
                    break;
                }
                let d = seen.depth(i);
                if best.is_none_or(|(_, bd)| d < bd) {
                    best = Some((i, d));
                }
            }
            if let Some((i, _)) = best {
                let n = nb[i];
                prev = t;
                t = n;
                if infinite_position(&tds.tets[n as usize].v).is_some() {
                    return Ok(n);
                }
                continue 'walk;
            }
            break;
        }
        let v = tds.tets[t as usize].v;
        if infinite_position(&v).is_none() {
            for &w in &v {
                if same_point(pts[w as usize], p) {
                    let (a, b) = (orig[w as usize], orig[pi as usize]);
                    return Err(DelaunayError::Coincident {
                        first: a.min(b) as usize,
                        second: a.max(b) as usize,
                        point: p,
                    });
                }
            }
        }
        Ok(t)
    }
}

/// Linear scan for the tetrahedron the walk looks for (a safety net that
/// the visibility walk, which terminates on Delaunay triangulations, should
/// never need).
#[cold]
fn scan(filter: &StaticFilter, pts: &[Point3], tds: &Tds, p: Point3) -> Result<u32, DelaunayError> {
    for (t, tet) in tds.tets.iter().enumerate() {
        let v = tet.v;
        if v[0] == DEAD {
            continue;
        }
        match infinite_position(&v) {
            Some(k) => {
                if orient_replaced(filter, pts, v, k, p) == Sign::Positive {
                    return Ok(t as u32);
                }
            }
            None => {
                if (0..4).all(|i| orient_replaced(filter, pts, v, i, p) != Sign::Negative) {
                    return Ok(t as u32);
                }
            }
        }
    }
    Err(DelaunayError::Internal(
        "point location found no tetrahedron",
    ))
}
