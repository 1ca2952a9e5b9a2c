//! Quality of a ball set against its mesh, measured by sampling: surface
//! coverage, protrusion (how far the union of balls reaches outside the
//! mesh) and the volume ratio. Independent of the pipeline: it uses only
//! the mesh, the balls, and the [`InsideOracle`].

use super::ballgrid::CoverGrid;
use super::inside::{InsideOracle, InsideRule, Verdict};
use crate::geom::{self, Ball, Point3};
use rayon::prelude::*;

/// Sampling effort of [`quality`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MetricSettings {
    /// Most sample points on the surface, spread over the triangles by
    /// area (at least one per triangle): the count follows the mesh, see
    /// [`samples_per_vertex`](Self::samples_per_vertex). Default 200 000.
    pub surface_samples: usize,
    /// Sample directions on each ball's sphere for the protrusion. Default
    /// 64, fewer when there are many balls: about as many in all as
    /// surface samples, and at least [`MIN_SPHERE_SAMPLES`] per ball (so that the metrics
    /// stay a small part of a run with tens of thousands of balls).
    pub sphere_samples: usize,
    /// Most sample points in the union's bounding box for the volume
    /// ratio (the count follows the mesh, as the surface samples' does).
    /// Default 200 000.
    pub volume_samples: usize,
    /// Most uncovered surface samples whose distance to the balls is
    /// measured for the surface gap (evenly spread over all uncovered
    /// ones), and at most a tenth of the surface samples. Default 20 000.
    #[serde(default = "default_gap_samples")]
    pub gap_samples: usize,
    /// Surface and volume samples per vertex of the mesh, between
    /// [`min_samples`](Self::min_samples) and the caps above. A run's cost
    /// grows with the vertices and the metrics' with the samples, so a
    /// fixed count would be most of a small mesh's run (the metrics are
    /// to cost at most a tenth of it); the standard error of a fraction
    /// sampled `n` times is at most `0.5 / sqrt(n)` (0.35% at the least,
    /// 20 000, the count `quality.py` uses). Default 2.
    #[serde(default = "default_samples_per_vertex")]
    pub samples_per_vertex: usize,
    /// Fewest surface and volume samples (unless a cap above is lower).
    /// Default 20 000.
    #[serde(default = "default_min_samples")]
    pub min_samples: usize,
}

fn default_gap_samples() -> usize {
    MetricSettings::default().gap_samples
}

fn default_samples_per_vertex() -> usize {
    MetricSettings::default().samples_per_vertex
}

fn default_min_samples() -> usize {
    MetricSettings::default().min_samples
}

impl MetricSettings {
    /// The samples of a kind whose most is `cap` on a mesh of `vertices`
    /// vertices: `samples_per_vertex` per vertex, at least `min_samples`,
    /// at most `cap`.
    ///
    /// ```
    /// use ballcover::certify::metrics::MetricSettings;
    /// let s = MetricSettings::default();
    /// assert_eq!(s.samples(s.surface_samples, 8), 20_000);
    /// assert_eq!(s.samples(s.surface_samples, 34_834), 69_668);
    /// assert_eq!(s.samples(s.surface_samples, 1_000_000), 200_000);
    /// ```
    pub fn samples(&self, cap: usize, vertices: usize) -> usize {
        cap.min(
            self.min_samples
                .max(self.samples_per_vertex.saturating_mul(vertices)),
        )
    }
}

impl Default for MetricSettings {
    fn default() -> Self {
        MetricSettings {
            surface_samples: 200_000,
            sphere_samples: 64,
            volume_samples: 200_000,
            gap_samples: 20_000,
            samples_per_vertex: 2,
            min_samples: 20_000,
        }
    }
}

/// The excess volume classifies one volume sample in this many against the
/// mesh (a quarter of the volume samples): the inside test costs far more
/// than the ball test, and the estimate's sampling error stays well under
/// a percent of the union.
pub const EXCESS_STRIDE: usize = 4;

/// Fewest protrusion samples per ball, however many balls there are.
pub const MIN_SPHERE_SAMPLES: usize = 8;

/// The quality figures of a ball set.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Quality {
    /// Fraction of the vertices inside some ball (must be 1).
    pub vertex_coverage: f64,
    /// Fraction of the surface samples inside some ball.
    pub surface_coverage: f64,
    /// Largest distance from the mesh surface of a sample on the union's
    /// boundary that lies outside the mesh, in mesh units.
    pub max_protrusion: f64,
    /// Mean of that distance over the union-boundary samples outside the
    /// mesh (0 when none is outside).
    pub mean_protrusion: f64,
    /// 95th percentile of that distance (0 when none is outside).
    pub p95_protrusion: f64,
    /// Fraction of the samples on the union's boundary that lie outside
    /// the mesh (cuRobo's "protrusion").
    pub protrusion_fraction: f64,
    /// Fraction of the mesh's solid inside the union (cuRobo's
    /// "coverage"): one less the sampled volume of the solid outside every
    /// ball over the mesh volume (exactly 1 when no sample of the solid is
    /// bare, as when the union holds the mesh).
    pub solid_coverage: f64,
    /// Mean distance from the surface samples outside every ball to the
    /// nearest ball (0 when all are covered).
    pub mean_surface_gap: f64,
    /// 95th percentile of that distance.
    pub p95_surface_gap: f64,
    /// Largest of that distance: the largest uncovered gap, sampled (the
    /// certified check of a surface cover reports its own).
    pub max_surface_gap: f64,
    /// Volume of the union of balls over the volume of the mesh.
    pub volume_ratio: f64,
    /// Volume of the union of balls outside the mesh over the volume of
    /// the mesh (SphereTree's and the issues' "excess").
    #[serde(default)]
    pub excess_volume: f64,
    /// A proven bound on how far the union reaches beyond the surface:
    /// the largest `r - d` over the balls, with `d` the distance from the
    /// centre to the surface (a ball centred inside sticks out by at most
    /// that), in mesh units; not sampled. `None` for a mesh with a
    /// boundary (holes, odd non-manifold edges): there the solid ends
    /// across the holes, away from every triangle, and no such bound holds.
    #[serde(default)]
    pub certified_protrusion: Option<f64>,
}

/// A deterministic generator (SplitMix64), so the figures are repeatable.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Measures a ball set against a mesh (`volume` is the mesh's enclosed
/// volume, as `check` reports it; `rule` decides what is inside).
///
/// ```
/// use ballcover::certify::metrics::{quality, MetricSettings};
/// use ballcover::geom::Ball;
/// let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
/// let big = [Ball { center: [0.5; 3], radius: 0.9 }];
/// let rule = ballcover::certify::inside::InsideRule::Parity;
/// let q = quality(&cube.positions, &cube.triangles, 1.0, &big, &MetricSettings::default(), rule);
/// assert_eq!(q.vertex_coverage, 1.0);
/// assert_eq!(q.surface_coverage, 1.0);
/// assert!((q.max_protrusion - 0.4).abs() < 0.01); // the sphere reaches 0.4 beyond a face
/// assert!(q.volume_ratio > 2.5);
/// ```
pub fn quality(
    positions: &[Point3],
    triangles: &[[u32; 3]],
    volume: f64,
    balls: &[Ball],
    s: &MetricSettings,
    rule: InsideRule,
) -> Quality {
    let oracle = InsideOracle::with_rule(positions, triangles, rule);
    quality_with(&oracle, positions, triangles, volume, balls, s)
}

/// [`quality`] with an oracle already built over the same triangles (and
/// with the rule to decide by): the pipeline builds one for the final
/// check and the metrics.
///
/// ```
/// use ballcover::certify::inside::InsideOracle;
/// use ballcover::certify::metrics::{quality_with, MetricSettings};
/// use ballcover::geom::Ball;
/// let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
/// let oracle = InsideOracle::new(&cube.positions, &cube.triangles);
/// let ball = [Ball { center: [0.5; 3], radius: 0.9 }];
/// let q = quality_with(&oracle, &cube.positions, &cube.triangles, 1.0, &ball, &MetricSettings::default());
/// assert_eq!(q.surface_coverage, 1.0);
/// ```
pub fn quality_with(
    oracle: &InsideOracle,
    positions: &[Point3],
    triangles: &[[u32; 3]],
    volume: f64,
    balls: &[Ball],
    s: &MetricSettings,
) -> Quality {
    let grid = CoverGrid::new(balls);
    let surface_samples = s.samples(s.surface_samples, positions.len());
    let volume_samples = s.samples(s.volume_samples, positions.len());
    let gap_samples = s.gap_samples.min(surface_samples / 10);
    let covers = |x: Point3, skip: Option<usize>| grid.covers_except(x, skip.map(|i| i as u32));
    let vertex_coverage = fraction(positions.par_iter().map(|&p| covers(p, None)));

    // Surface samples, by area, at least one per triangle.
    let areas: Vec<f64> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            geom::norm(geom::cross(geom::sub(b, a), geom::sub(c, a))) / 2.0
        })
        .collect();
    let total_area: f64 = areas.iter().sum();
    // The surface samples, each with whether a ball holds it.
    let samples: Vec<(Point3, bool)> = (0..triangles.len())
        .into_par_iter()
        .flat_map_iter(|t| {
            let n = ((areas[t] / total_area.max(f64::MIN_POSITIVE)) * surface_samples as f64)
                .ceil()
                .max(1.0) as usize;
            let [a, b, c] = triangles[t].map(|i| positions[i as usize]);
            let mut rng = Rng(t as u64);
            (0..n).map(move |_| {
                let (mut u, mut v) = (rng.next(), rng.next());
                if u + v > 1.0 {
                    u = 1.0 - u;
                    v = 1.0 - v;
                }
                let x = [0, 1, 2].map(|k| a[k] + u * (b[k] - a[k]) + v * (c[k] - a[k]));
                (x, covers(x, None))
            })
        })
        .collect();
    let surface_coverage = fraction(samples.par_iter().map(|s| s.1));
    // The gaps of at most `gap_samples` of the uncovered samples, evenly
    // spread over them.
    let uncovered = samples.iter().filter(|s| !s.1).count();
    let stride = uncovered.div_ceil(gap_samples.max(1)).max(1);
    let picked: Vec<Point3> = samples
        .iter()
        .filter(|s| !s.1)
        .step_by(stride)
        .map(|s| s.0)
        .collect();
    let mut gap: Vec<f64> = if picked.is_empty() {
        Vec::new()
    } else {
        picked.par_iter().map(|&x| grid.gap(x)).collect()
    };
    let (mean_surface_gap, p95_surface_gap, max_surface_gap) = mean_p95_max(&mut gap);

    // Protrusion: samples on each sphere that are on the union's boundary
    // (in no other ball) and outside the mesh.
    let per_ball = s
        .sphere_samples
        .min((surface_samples / balls.len().max(1)).max(MIN_SPHERE_SAMPLES));
    let dirs = sphere_directions(per_ball);
    // Per sample on the union's boundary: its ball, and `None` inside the
    // mesh, else its distance to the surface.
    let covers = &covers;
    let boundary: Vec<(u32, Option<f64>)> = (0..balls.len())
        .into_par_iter()
        .flat_map_iter(|i| {
            let ball = balls[i];
            dirs.iter().filter_map(move |d| {
                let x = [0, 1, 2].map(|k| ball.center[k] + ball.radius * d[k]);
                if covers(x, Some(i)) {
                    return None;
                }
                let out = (oracle.classify(x) != Verdict::Inside).then(|| oracle.distance(x));
                Some((i as u32, out))
            })
        })
        .collect();
    let protrusion_fraction = 1.0 - fraction(boundary.par_iter().map(|b| b.1.is_none()));
    let mut outside: Vec<f64> = boundary.iter().filter_map(|b| b.1).collect();
    let (mean_protrusion, p95_protrusion, max_protrusion) = mean_p95_max(&mut outside);

    // The volumes by sampling a box holding the union and the mesh.
    let (mut lo, mut hi) = Ball::bounding_box(balls);
    let (mesh_lo, mesh_hi) = geom::bounding_box(positions);
    if balls.is_empty() {
        (lo, hi) = (mesh_lo, mesh_hi);
    }
    for k in 0..3 {
        lo[k] = lo[k].min(mesh_lo[k]);
        hi[k] = hi[k].max(mesh_hi[k]);
    }
    let in_mesh_box = |x: Point3| (0..3).all(|k| x[k] >= mesh_lo[k] && x[k] <= mesh_hi[k]);
    let box_volume: f64 = (0..3).map(|k| (hi[k] - lo[k]).max(0.0)).product();
    let chunks = 64usize;
    let per = volume_samples.div_ceil(chunks);
    // Per chunk: the samples in the union; one sample in `EXCESS_STRIDE`
    // to classify against the mesh, if it is in the union (for the
    // excess) or else in the mesh's box (for the solid left bare).
    let chunked: Vec<(usize, Vec<Point3>, Vec<Point3>)> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let mut rng = Rng(0x5EED ^ c as u64);
            let (mut inside, mut probes, mut bare) = (0, Vec::new(), Vec::new());
            for i in 0..per {
                let x = [0, 1, 2].map(|k| lo[k] + rng.next() * (hi[k] - lo[k]));
                let covered = covers(x, None);
                inside += usize::from(covered);
                if i % EXCESS_STRIDE == 0 {
                    if covered {
                        probes.push(x);
                    } else if in_mesh_box(x) {
                        bare.push(x);
                    }
                }
            }
            (inside, probes, bare)
        })
        .collect();
    let inside: usize = chunked.iter().map(|c| c.0).sum();
    let bare: Vec<Point3> = chunked.iter().flat_map(|c| c.2.iter().copied()).collect();
    let probes: Vec<Point3> = chunked.into_iter().flat_map(|c| c.1).collect();
    let inner = inner_balls(balls, oracle, probes.len());
    let outside_mesh = probes
        .par_iter()
        .filter(|&&x| {
            !inner.as_ref().is_some_and(|g| g.covers_except(x, None))
                && oracle.classify(x) == Verdict::Outside
        })
        .count();
    let bare_solid = bare
        .par_iter()
        .filter(|&&x| oracle.classify(x) == Verdict::Inside)
        .count();
    let per_sample = box_volume / (per * chunks) as f64;
    let union_volume = per_sample * inside as f64;
    let excess_volume = per_sample * (EXCESS_STRIDE * outside_mesh) as f64 / volume;
    let certified_protrusion = oracle
        .closed()
        .then(|| certified_protrusion(balls, oracle, &boundary));
    let volume_ratio = union_volume / volume;
    Quality {
        certified_protrusion,
        vertex_coverage,
        surface_coverage,
        max_protrusion,
        mean_protrusion,
        p95_protrusion,
        protrusion_fraction,
        // The volume is exact and the bare part an estimate, which can
        // exceed it by chance.
        solid_coverage: (1.0 - per_sample * (EXCESS_STRIDE * bare_solid) as f64 / volume)
            .clamp(0.0, 1.0),
        mean_surface_gap,
        p95_surface_gap,
        max_surface_gap,
        volume_ratio,
        excess_volume,
    }
}

/// [`inner_balls`] is worth building when the samples to classify are at
/// least this many times the balls: each ball costs a ray and a distance
/// query (about two rays), each sample it answers saves a ray.
pub const INNER_BALLS_PER_PROBE: usize = 2;

/// Balls inside the mesh, for the excess volume's inside test: around
/// each ball's centre that is inside, out to just under its distance from
/// the surface. No surface passes through one, so on a closed mesh
/// (no boundary chain: parity and winding number are the same on both
/// sides of nothing) every point of it is on the centre's side, inside,
/// and needs no ray. `None` on a mesh with a boundary (the winding number
/// varies away from the surface) and when there are not
/// [`INNER_BALLS_PER_PROBE`] times more samples than balls.
fn inner_balls(balls: &[Ball], oracle: &InsideOracle, probes: usize) -> Option<CoverGrid> {
    if !oracle.closed() || balls.len() * INNER_BALLS_PER_PROBE > probes {
        return None;
    }
    let inner: Vec<Ball> = balls
        .par_iter()
        .filter(|b| oracle.classify(b.center) == Verdict::Inside)
        .map(|b| Ball {
            center: b.center,
            // Shrunk by a relative 1e-9: a point the ball contains (its
            // squared distance rounded) is then strictly nearer than the
            // surface.
            radius: oracle.distance(b.center) * (1.0 - 1e-9),
        })
        .collect();
    Some(CoverGrid::new(&inner))
}

/// Balls whose bound is computed first in [`certified_protrusion`]: those
/// whose sphere samples reach farthest outside (a ball centred inside
/// has a bound at least its reach, so these are likely the largest). Any
/// number gives the same maximum; a good first one prunes the rest.
const CERTIFIED_SEEDS: usize = 16;

/// The largest `r - d` over the balls (at least 0), `d` the distance from
/// the centre to the surface. Exactly the maximum over every ball, found
/// without every distance: the balls with the farthest sampled protrusion
/// (`boundary`: ball and outside distance per sample) give a first
/// maximum `m`; any other ball can only raise it if its surface is within
/// `r - m` of its centre, and a search bounded by that opens few nodes
/// (none when `r <= m`).
fn certified_protrusion(
    balls: &[Ball],
    oracle: &InsideOracle,
    boundary: &[(u32, Option<f64>)],
) -> f64 {
    let bound = |b: &Ball| b.radius - oracle.distance(b.center);
    let mut reach: Vec<(f64, u32)> = boundary
        .iter()
        .filter_map(|&(b, out)| out.map(|d| (d, b)))
        .collect();
    reach.sort_unstable_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
    let mut seeds: Vec<u32> = Vec::new();
    for (_, b) in reach {
        if !seeds.contains(&b) {
            seeds.push(b);
            if seeds.len() == CERTIFIED_SEEDS {
                break;
            }
        }
    }
    let first = seeds
        .par_iter()
        .map(|&b| bound(&balls[b as usize]))
        .reduce(|| 0.0, f64::max);
    balls
        .par_iter()
        .filter(|b| b.radius > first)
        .filter_map(|b| {
            oracle
                .distance_within(b.center, b.radius - first)
                .map(|d| b.radius - d)
        })
        .reduce(|| first, f64::max)
}

/// Mean, 95th percentile (nearest rank) and largest value; zeros for none.
/// Sorts `v`.
fn mean_p95_max(v: &mut [f64]) -> (f64, f64, f64) {
    if v.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    v.sort_unstable_by(f64::total_cmp);
    let n = v.len();
    let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
    (v.iter().sum::<f64>() / n as f64, v[rank - 1], v[n - 1])
}

fn fraction(it: impl ParallelIterator<Item = bool>) -> f64 {
    let (yes, all) = it
        .map(|b| (usize::from(b), 1usize))
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    if all == 0 {
        1.0
    } else {
        yes as f64 / all as f64
    }
}

/// `n` nearly uniform unit directions (a Fibonacci sphere).
fn sphere_directions(n: usize) -> Vec<Point3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64;
            [r * phi.cos(), r * phi.sin(), z]
        })
        .collect()
}
