//! Balls binned in a uniform grid by their bounding boxes: "which balls
//! may hold this point" in a cell's list, whatever the spread of radii (a
//! kd-tree over centres has to search the largest radius around every
//! point). Shared by the verdict and the metrics.

use crate::geom::{Ball, Point3};

/// Most cells along one axis of [`BallGrid`].
const GRID_CELLS_PER_AXIS: usize = 64;

/// Balls binned by the cells their bounding boxes overlap, so that a point
/// meets only the balls of its cell. A ball that would fill more than an
/// eighth of the cells goes to a list every query reads.
pub(crate) struct BallGrid<'a> {
    balls: &'a [Ball],
    lo: Point3,
    cell: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    members: Vec<u32>,
    big: Vec<u32>,
}

impl<'a> BallGrid<'a> {
    pub(crate) fn new(balls: &'a [Ball]) -> Self {
        let (lo, hi) = Ball::bounding_box(balls);
        let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max);
        // About one ball per cell, within the cap.
        let per_axis = ((balls.len() as f64).cbrt().ceil() as usize).clamp(1, GRID_CELLS_PER_AXIS);
        let cell = if extent > 0.0 {
            extent / per_axis as f64
        } else {
            1.0
        };
        let dims = [0, 1, 2].map(|k| {
            if balls.is_empty() {
                1
            } else {
                (((hi[k] - lo[k]) / cell).floor() as usize + 1).min(per_axis)
            }
        });
        let total = dims[0] * dims[1] * dims[2];
        let mut grid = BallGrid {
            balls,
            lo,
            cell,
            dims,
            start: vec![0; total + 1],
            members: Vec::new(),
            big: Vec::new(),
        };
        let ranges: Vec<Option<[(usize, usize); 3]>> = balls
            .iter()
            .map(|b| {
                let r = [0, 1, 2].map(|k| {
                    (
                        grid.index(b.center[k] - b.radius, k),
                        grid.index(b.center[k] + b.radius, k),
                    )
                });
                let cells: usize = r.iter().map(|(a, z)| z - a + 1).product();
                (cells <= total.div_ceil(8).max(8)).then_some(r)
            })
            .collect();
        let each = |r: &[(usize, usize); 3], f: &mut dyn FnMut(usize)| {
            for i in r[0].0..=r[0].1 {
                for j in r[1].0..=r[1].1 {
                    for k in r[2].0..=r[2].1 {
                        f((i * dims[1] + j) * dims[2] + k);
                    }
                }
            }
        };
        for (b, r) in ranges.iter().enumerate() {
            match r {
                Some(r) => each(r, &mut |c| grid.start[c + 1] += 1),
                None => grid.big.push(b as u32),
            }
        }
        for c in 0..total {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        grid.members = vec![0; grid.start[total] as usize];
        // Largest balls first in every list: a point is most often in one
        // of them, and a search stops at the first ball that holds it.
        let mut by_size: Vec<u32> = (0..balls.len() as u32).collect();
        by_size.sort_by(|&a, &b| {
            balls[b as usize]
                .radius
                .total_cmp(&balls[a as usize].radius)
                .then(a.cmp(&b))
        });
        for &b in &by_size {
            if let Some(r) = &ranges[b as usize] {
                each(r, &mut |c| {
                    grid.members[fill[c] as usize] = b;
                    fill[c] += 1;
                });
            }
        }
        grid.big.sort_by(|&a, &b| {
            balls[b as usize]
                .radius
                .total_cmp(&balls[a as usize].radius)
                .then(a.cmp(&b))
        });
        grid
    }

    /// The cell along axis `k` of coordinate `x`, clamped into the grid.
    fn index(&self, x: f64, k: usize) -> usize {
        let i = ((x - self.lo[k]) / self.cell).floor();
        if i.is_nan() || i < 0.0 {
            0
        } else {
            (i as usize).min(self.dims[k] - 1)
        }
    }

    /// The balls that may hold `p`: its cell's and the big ones; none when
    /// `p` lies outside every ball's bounding box.
    pub(crate) fn near(&self, p: Point3) -> impl Iterator<Item = &Ball> + '_ {
        self.near_indexed(p).map(|(_, b)| b)
    }

    /// As [`Self::near`], with each ball's index.
    pub(crate) fn near_indexed(&self, p: Point3) -> impl Iterator<Item = (u32, &Ball)> + '_ {
        let inside = (0..3)
            .all(|k| p[k] >= self.lo[k] && p[k] <= self.lo[k] + self.cell * self.dims[k] as f64);
        let cell = if inside && !self.balls.is_empty() {
            let [i, j, k] = [0, 1, 2].map(|a| self.index(p[a], a));
            (i * self.dims[1] + j) * self.dims[2] + k
        } else {
            0
        };
        let own: &[u32] = if inside && !self.balls.is_empty() {
            &self.members[self.start[cell] as usize..self.start[cell + 1] as usize]
        } else {
            &[]
        };
        own.iter()
            .chain(&self.big)
            .map(move |&b| (b, &self.balls[b as usize]))
    }

    /// Is `p` in a ball (squared distance at most the squared radius)?
    pub(crate) fn covers(&self, p: Point3) -> bool {
        self.near(p).any(|b| b.contains(p))
    }

    /// Does one ball hold all three corners?
    pub(crate) fn holds_triangle(&self, corners: [Point3; 3]) -> bool {
        self.near(corners[0])
            .any(|b| corners.iter().all(|&c| b.contains(c)))
    }
}
