//! The pole search on the winding-number path (`--inside winding`, and
//! `auto` for a mesh that is not one closed manifold shell): every label
//! is the generalized winding number's ([`crate::solid`]), decided at the
//! Voronoi vertex itself, so no label is passed on (no Lemma 2, no free
//! edges: across a hole the winding number changes without a crossing).
//!
//! Each point looks at its cell's vertices from the farthest down and stops
//! at the first inside; in each round the vertices asked for are labelled
//! in parallel, each once. A vertex within `Tolerances::winding_level` of
//! the level 1/2 is labelled outside (never a centre) and counted.

use super::{cells_by_distance, ms, CandidateStats, INSIDE, OUTSIDE, UNKNOWN};
use crate::delaunay::Delaunay;
use crate::geom::Point3;
use crate::solid::{Side, WindingNumber};
use rayon::prelude::*;
use std::time::Instant;

/// Labels and poles found by the search.
pub(super) struct WindingSearch {
    pub labels: Vec<u8>,
    pub pole: Vec<Option<u32>>,
    pub rounds: usize,
    /// Labelled vertices within the level tolerance of 1/2.
    pub near_level: usize,
}

/// The pole search over `dt`'s Voronoi vertices `centres` (`far`: certainly
/// outside the box, labelled outside without a query).
pub(super) fn pole_search(
    dt: &Delaunay,
    centres: &[Point3],
    far: &[bool],
    winding: &WindingNumber,
    level: f64,
    stats: &mut CandidateStats,
) -> WindingSearch {
    let t = Instant::now();
    let (start, order) = cells_by_distance(dt, centres);
    stats.timings_ms.voronoi += ms(t);
    let n = dt.num_vertices();
    let mut labels: Vec<u8> = far
        .iter()
        .map(|&f| if f { OUTSIDE } else { UNKNOWN })
        .collect();
    stats.labels.bounding_box = far.iter().filter(|&&f| f).count();
    let mut pole = vec![None; n];
    let mut cursor: Vec<u32> = start[..n].to_vec();
    let mut open: Vec<u32> = (0..n as u32).collect();
    let (mut rounds, mut near_level) = (0, 0);
    while !open.is_empty() {
        let mut requests = Vec::new();
        open.retain(|&p| {
            let (c, end) = (&mut cursor[p as usize], start[p as usize + 1]);
            while *c < end {
                let t = order[*c as usize];
                match labels[t as usize] {
                    OUTSIDE => *c += 1,
                    INSIDE => {
                        pole[p as usize] = Some(t);
                        return false;
                    }
                    _ => {
                        requests.push(t);
                        return true;
                    }
                }
            }
            false // no vertex inside: a point without a pole
        });
        if requests.is_empty() {
            break;
        }
        rounds += 1;
        requests.par_sort_unstable();
        requests.dedup();
        let sides: Vec<Side> = requests
            .par_iter()
            .map(|&t| winding.side(centres[t as usize], level))
            .collect();
        for (&t, &s) in requests.iter().zip(&sides) {
            labels[t as usize] = if s == Side::Inside { INSIDE } else { OUTSIDE };
            near_level += usize::from(s == Side::NearLevel);
        }
        stats.labels.winding += requests.len();
    }
    WindingSearch {
        labels,
        pole,
        rounds,
        near_level,
    }
}
