//! Stage 4: the candidate balls `B_eps` (Section 2 of the paper).
//!
//! The inner pole of a sample point `p` is the vertex of `p`'s Voronoi
//! cell that lies inside the object and is farthest from `p`; its ball is
//! centred there with radius `|p - pole|`. A point whose cell has no vertex
//! inside gets a radius-zero ball at `p`. Every radius then grows by the
//! offset `eps`.
//!
//! Only the labels the pole search needs are computed: each point looks at
//! its cell's vertices from the farthest down, and stops at the first one
//! inside. The search runs in rounds; in each, every unresolved point asks
//! for the label of its farthest vertex not yet known to be outside, the
//! requested vertices are labelled in parallel (each once, however many
//! cells share it), by Lemma 2 from a neighbour labelled in an earlier round
//! when it applies, else by ray shooting. The result does not depend on the
//! number of threads.

mod free_edges;
mod winding;

use crate::certify::inside::{InsideOracle, Verdict};
use crate::delaunay::{Delaunay, DelaunayError};
use crate::geom::{self, Ball, Point3};
use crate::label::{DecidedBy, Label, Labeller, Scratch};
use crate::mesh::{InsideMethod, ValidMesh};
use crate::settings::Settings;
use crate::solid::WindingNumber;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Why the candidates could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum CandidatesError {
    /// The Delaunay tetrahedralization of the vertices failed.
    #[error("Delaunay tetrahedralization of the mesh vertices: {0}")]
    Delaunay(#[from] DelaunayError),
    /// Invalid settings.
    #[error(transparent)]
    Settings(#[from] crate::settings::SettingsError),
    /// No Voronoi vertex of the points lies in the solid: nothing to centre
    /// a ball on (a flat or nearly flat sheet, or a soup whose winding
    /// number stays below 1/2).
    #[error(
        "the solid is empty: no Voronoi vertex of the {points} points has a winding number of at \
         least 1/2 ({near} within the tolerance of 1/2); an open sheet bounds no solid"
    )]
    EmptySolid {
        /// Sample points.
        points: usize,
        /// Voronoi vertices labelled within the level tolerance.
        near: usize,
    },
}

/// How many labels each rule decided.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct LabelCounts {
    /// Outside the bounding box.
    pub bounding_box: usize,
    /// Beyond a face of the convex hull.
    pub convex_hull: usize,
    /// By the triangles at the sample point (no crossing).
    pub at_point: usize,
    /// By a crossing triangle.
    pub hit_triangle: usize,
    /// By Lemma 2.
    pub lemma2: usize,
    /// Through Voronoi edges that no triangle can meet, from a vertex
    /// labelled otherwise.
    pub free_edges: usize,
    /// By the generalized winding number (the winding path).
    pub winding: usize,
    /// Of those, within `Tolerances::winding_level` of 1/2: on the solid's
    /// boundary as far as the input tells (a hole's closing sheet),
    /// labelled outside.
    pub winding_near_level: usize,
}

/// The comparison of every Voronoi vertex's label with the independent
/// oracle (`--check-labels`).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct LabelCheck {
    /// Vertices compared (farther than the margin from the surface).
    pub compared: usize,
    /// Vertices within `Tolerances::on_surface_relative` of the box
    /// diagonal from the surface, skipped.
    pub near_surface: usize,
    /// Vertices the oracle could not decide (every ray nearly degenerate).
    pub undecided: usize,
    /// Vertices where the two disagree.
    pub disagreements: usize,
    /// Of those, vertices we call inside and the oracle outside (the
    /// dangerous kind: a ball could be centred there).
    pub inside_but_oracle_outside: usize,
    /// Of the disagreements, those next to a self-intersecting triangle,
    /// where inside and outside are not well defined.
    pub near_self_intersection: usize,
    /// The first disagreement: tet index, centre, our label.
    pub first_disagreement: Option<(usize, Point3, bool)>,
    /// Vertices where the pole search's label differs from the full one.
    pub search_mismatches: usize,
    /// No disagreement with the oracle and no search mismatch: the check
    /// passed (`ballcover candidates --check-labels` exits 1 otherwise).
    pub passed: bool,
}

/// Time spent per stage, in milliseconds.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Timings {
    /// Delaunay tetrahedralization.
    pub delaunay: f64,
    /// The labeller's preparation: the mesh's self-intersection search
    /// (once per mesh; cached in [`ValidMesh`]) and the corner index. It
    /// runs on another thread while the Delaunay tetrahedralization (single
    /// threaded) is built, so it adds to `total` only when it takes longer.
    pub prepare: f64,
    /// The Voronoi cells: circumcentres, and each point's Voronoi vertices
    /// sorted by distance.
    pub voronoi: f64,
    /// Labels (ray shooting, Lemma 2) and the pole search.
    pub label: f64,
    /// Building the balls.
    pub candidates: f64,
    /// The independent label check, when asked for.
    pub check: f64,
    /// Wall time of the whole stage without the check.
    pub total: f64,
}

/// Statistics of the candidate stage, as `ballcover candidates` prints them.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct CandidateStats {
    /// Sample points |P| (mesh vertices).
    pub points: usize,
    /// Finite Voronoi vertices (finite Delaunay tetrahedra).
    pub voronoi_vertices: usize,
    /// Voronoi vertices labelled (all of them with `--check-labels`).
    pub labelled_vertices: usize,
    /// Labelled Voronoi vertices that lie inside.
    pub inside_vertices: usize,
    /// How the labels were decided.
    pub labels: LabelCounts,
    /// Labels given by Lemma 2 (also in `labels`).
    pub lemma2_labels: usize,
    /// Rounds of the pole search.
    pub rounds: usize,
    /// Sample points whose Lemma-1 candidate triangles were gathered (the
    /// targets of rays).
    pub ray_targets: usize,
    /// Voronoi edges that no triangle can meet (their ends share a label).
    pub free_edges: usize,
    /// Points without a pole (radius-zero balls).
    pub poleless_points: usize,
    /// Candidate balls |B_eps|.
    pub candidates: usize,
    /// The offset, in mesh units.
    pub eps: f64,
    /// The offset, in percent of the longest bounding-box edge.
    pub offset_percent: f64,
    /// The label check, with `--check-labels`.
    pub label_check: Option<LabelCheck>,
    /// Triangles that cross another triangle (labels near them need all
    /// four rays to agree).
    pub self_intersecting_triangles: usize,
    /// Time per stage.
    pub timings_ms: Timings,
}

/// The candidate balls and where they came from.
#[derive(Clone, Debug)]
pub struct Candidates {
    /// The balls, radius grown by `eps`, in order of their first point.
    pub balls: Vec<Ball>,
    /// For each ball, its radius before the offset.
    pub pole_radius: Vec<f64>,
    /// The sample points on each ball's sphere before the offset: the four
    /// vertices of its Delaunay tetrahedron (or the point itself for a
    /// radius-zero ball), sorted: `generators[generators_start[b]..generators_start[b + 1]]`.
    pub generators_start: Vec<u32>,
    /// See `generators_start`.
    pub generators: Vec<u32>,
    /// For each sample point, the ball of its pole (or its radius-zero ball).
    pub ball_of_point: Vec<u32>,
    /// Whether each ball is a radius-zero ball of a point without a pole.
    pub zero_radius: Vec<bool>,
    /// Statistics.
    pub stats: CandidateStats,
}

impl Candidates {
    /// The same poles with another offset: every radius is the pole radius
    /// plus `eps` (the poles do not depend on the offset, so a table of
    /// offsets computes them once).
    pub fn with_offset(&self, eps: f64, offset_percent: f64) -> Candidates {
        let mut c = self.clone();
        for (b, &r) in c.balls.iter_mut().zip(&c.pole_radius) {
            b.radius = r + eps;
        }
        c.stats.eps = eps;
        c.stats.offset_percent = offset_percent;
        c
    }

    /// The sample points on ball `b`'s sphere before the offset.
    pub fn generators_of(&self, b: usize) -> &[u32] {
        &self.generators[self.generators_start[b] as usize..self.generators_start[b + 1] as usize]
    }

    /// Every ball before the offset (its centre and pole radius), and each
    /// one's generating points: what [`crate::cover::incidence`] takes,
    /// growing the radii by the offset itself.
    ///
    /// ```
    /// use ballcover::{candidates::candidates, mesh::ValidMesh, shapes, Settings};
    /// let s = Settings::default();
    /// let c = candidates(&ValidMesh::new(shapes::torus(2.0, 0.5, 24, 12), &s).unwrap(), &s).unwrap();
    /// let (poles, generators) = c.pole_balls();
    /// assert_eq!(poles.len(), generators.len());
    /// assert!(poles.iter().zip(&c.balls).all(|(p, b)| p.radius + c.stats.eps == b.radius));
    /// ```
    pub fn pole_balls(&self) -> (Vec<Ball>, Vec<Vec<u32>>) {
        let generators = (0..self.balls.len())
            .map(|b| self.generators_of(b).to_vec())
            .collect();
        (self.poles(), generators)
    }

    /// The pole balls of [`pole_balls`](Self::pole_balls) alone, without
    /// their generators (enough to count the points they hold).
    ///
    /// ```
    /// use ballcover::{candidates::candidates, mesh::ValidMesh, shapes, Settings};
    /// let s = Settings::default();
    /// let c = candidates(&ValidMesh::new(shapes::torus(2.0, 0.5, 24, 12), &s).unwrap(), &s).unwrap();
    /// assert_eq!(c.poles(), c.pole_balls().0);
    /// ```
    pub fn poles(&self) -> Vec<Ball> {
        self.balls
            .iter()
            .zip(&self.pole_radius)
            .map(|(b, &r)| Ball {
                center: b.center,
                radius: r,
            })
            .collect()
    }
}

const UNKNOWN: u8 = 0;
const OUTSIDE: u8 = 1;
const INSIDE: u8 = 2;

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Computes the candidate balls of a valid mesh.
///
/// ```
/// use ballcover::{candidates::candidates, mesh::ValidMesh, shapes, Settings};
/// let s = Settings::default();
/// let mesh = ValidMesh::new(shapes::torus(2.0, 0.5, 24, 12), &s).unwrap();
/// let c = candidates(&mesh, &s).unwrap();
/// assert_eq!(c.stats.points, 288);
/// assert_eq!(c.ball_of_point.len(), 288);
/// // Every pole of a torus lies near its core circle, at radius about 2.
/// for b in &c.balls {
///     let rho = (b.center[0].powi(2) + b.center[1].powi(2)).sqrt();
///     assert!((rho - 2.0).abs() < 0.5, "{b:?}");
/// }
/// ```
pub fn candidates(mesh: &ValidMesh, settings: &Settings) -> Result<Candidates, CandidatesError> {
    settings.validate()?;
    let m = mesh.mesh();
    let report = mesh.report();
    let eps = settings.offset.length(report.bbox_longest_edge);
    let mut stats = CandidateStats {
        points: m.positions.len(),
        eps,
        offset_percent: settings.offset.percent(report.bbox_longest_edge),
        ..CandidateStats::default()
    };

    let t0 = Instant::now();
    if mesh.inside_before_crossings() == InsideMethod::Winding {
        return winding_candidates(mesh, settings, stats, t0, None);
    }
    let (dt, labeller) = delaunay_beside(m, &mut stats, || {
        // The self-intersection search last: most of it is a parallel
        // self-join, which takes the other core too once Delaunay is done.
        let labeller = Labeller::new(
            &m.positions,
            &m.triangles,
            settings.tolerances.critical_slack,
        );
        labeller.with_self_intersections(mesh.self_intersections())
    });
    let dt = dt?;
    stats.self_intersecting_triangles = mesh.self_intersections().len();
    if mesh.inside() == InsideMethod::Winding {
        // `--inside auto` and a shell that crosses itself (found beside
        // Delaunay): the winding number, on the same tetrahedralization.
        return winding_candidates(mesh, settings, stats, t0, Some(dt));
    }
    stats.voronoi_vertices = dt.num_finite_tets();

    let t1 = Instant::now();
    // A Voronoi vertex outside the points' bounding box is outside the
    // object. Those that certainly are (many, far beyond the mesh, where
    // flat regions give nearly flat tetrahedra) keep their floating-point
    // estimate, which only orders the cells; they are labelled outside
    // before the search, join no free-edge component and pass nothing on by
    // Lemma 2, so no decision depends on where exactly they are.
    let (centres, (radii2, far)) = voronoi_vertices(&dt);
    let cells = cells_by_distance(&dt, &centres);
    stats.timings_ms.voronoi = ms(t1);
    let t1 = Instant::now();
    let components = free_edges::free_edge_components(
        &dt,
        &labeller,
        &centres,
        &far,
        settings.tolerances.critical_slack,
    );
    stats.free_edges = components.free_edges;
    let voronoi = Voronoi::new(&dt, &centres, &radii2, &far, &labeller);
    let search = pole_search(&voronoi, &labeller, &cells, &components.root);
    stats.timings_ms.label = ms(t1);
    stats.rounds = search.rounds;
    stats.ray_targets = labeller.candidate_lists();
    for (&l, &by) in search.labels.iter().zip(&search.by) {
        if l == UNKNOWN {
            continue;
        }
        stats.labelled_vertices += 1;
        stats.inside_vertices += usize::from(l == INSIDE);
        match by {
            DecidedBy::BoundingBox => stats.labels.bounding_box += 1,
            DecidedBy::ConvexHull => stats.labels.convex_hull += 1,
            DecidedBy::AtPoint => stats.labels.at_point += 1,
            DecidedBy::HitTriangle => stats.labels.hit_triangle += 1,
            DecidedBy::Lemma2 => stats.labels.lemma2 += 1,
            DecidedBy::FreeEdges => stats.labels.free_edges += 1,
        }
    }

    stats.lemma2_labels = stats.labels.lemma2;
    if settings.check_labels {
        let t3 = Instant::now();
        stats.label_check = Some(check_labels(
            m,
            &voronoi,
            &labeller,
            &search.labels,
            settings.tolerances.on_surface_relative,
        ));
        stats.timings_ms.check = ms(t3);
    }

    Ok(finish(&dt, &m.positions, &centres, &search.pole, stats, t0))
}

/// The balls of the poles found, with the statistics completed: the last
/// step of both labelling paths.
fn finish(
    dt: &Delaunay,
    positions: &[Point3],
    centres: &[Point3],
    pole: &[Option<u32>],
    mut stats: CandidateStats,
    t0: Instant,
) -> Candidates {
    let t2 = Instant::now();
    let mut c = build_balls(dt, positions, centres, pole, stats.eps);
    stats.poleless_points = pole.iter().filter(|p| p.is_none()).count();
    stats.candidates = c.balls.len();
    stats.timings_ms.candidates = ms(t2);
    stats.timings_ms.total = ms(t0) - stats.timings_ms.check;
    c.stats = stats;
    c
}

/// The Delaunay tetrahedralization of `m`'s vertices (single threaded) and,
/// on the other core meanwhile, the labeller's preparation `prepare`; both
/// times go into `stats`.
fn delaunay_beside<T: Send>(
    m: &crate::mesh::TriMesh,
    stats: &mut CandidateStats,
    prepare: impl FnOnce() -> T + Send,
) -> (Result<Delaunay, DelaunayError>, T) {
    let ((dt, delaunay_ms), (prepared, prepare_ms)) = rayon::join(
        || {
            let t = Instant::now();
            (Delaunay::new(&m.positions), ms(t))
        },
        || {
            let t = Instant::now();
            (prepare(), ms(t))
        },
    );
    stats.timings_ms.delaunay = delaunay_ms;
    stats.timings_ms.prepare = prepare_ms;
    (dt, prepared)
}

/// The Voronoi vertices of `dt`: each circumcentre, its squared radius,
/// and whether it is certainly outside the points' bounding box (then the
/// centre is an estimate, which only orders the cells).
fn voronoi_vertices(dt: &Delaunay) -> (Vec<Point3>, (Vec<f64>, Vec<bool>)) {
    (0..dt.num_finite_tets())
        .into_par_iter()
        .map(|t| match dt.circumsphere_near(t) {
            Ok((c, r2)) => (c, (r2, false)),
            Err(c) => (
                c,
                (
                    geom::dist2(c, dt.points()[dt.tet_vertices(t)[0] as usize]),
                    true,
                ),
            ),
        })
        .unzip()
}

/// [`candidates`] on the winding-number path; `built` is the
/// tetrahedralization when the exact path had made it before turning here.
fn winding_candidates(
    mesh: &ValidMesh,
    settings: &Settings,
    mut stats: CandidateStats,
    t0: Instant,
    built: Option<Delaunay>,
) -> Result<Candidates, CandidatesError> {
    let m = mesh.mesh();
    // A sampled mesh's solid is its coarse mesh's: one winding number.
    let solid = mesh.solid_mesh();
    let (dt, wn) = match built {
        Some(dt) => {
            let t = Instant::now();
            let wn = WindingNumber::new(&solid.positions, &solid.triangles);
            stats.timings_ms.prepare += ms(t);
            (dt, wn)
        }
        None => {
            let (dt, wn) = delaunay_beside(m, &mut stats, || {
                WindingNumber::new(&solid.positions, &solid.triangles)
            });
            (dt?, wn)
        }
    };
    stats.voronoi_vertices = dt.num_finite_tets();
    let t1 = Instant::now();
    let (centres, (_, far)) = voronoi_vertices(&dt);
    stats.timings_ms.voronoi = ms(t1);
    let t1 = Instant::now();
    let level = settings.tolerances.winding_level;
    let search = winding::pole_search(&dt, &centres, &far, &wn, level, &mut stats);
    stats.timings_ms.label = ms(t1);
    stats.rounds = search.rounds;
    stats.labels.winding_near_level = search.near_level;
    stats.labelled_vertices = search.labels.iter().filter(|&&l| l != UNKNOWN).count();
    stats.inside_vertices = search.labels.iter().filter(|&&l| l == INSIDE).count();
    if stats.inside_vertices == 0 {
        return Err(CandidatesError::EmptySolid {
            points: m.positions.len(),
            near: search.near_level,
        });
    }
    if settings.check_labels {
        let t3 = Instant::now();
        stats.label_check = Some(check_winding_labels(
            solid,
            &centres,
            &far,
            &wn,
            &search.labels,
            settings,
        ));
        stats.timings_ms.check = ms(t3);
    }
    Ok(finish(&dt, &m.positions, &centres, &search.pole, stats, t0))
}

/// Every Voronoi vertex by the winding number, against the independent
/// oracle's winding number (`certify::inside`, rule `Winding`) and the
/// pole search's labels.
fn check_winding_labels(
    m: &crate::mesh::TriMesh,
    centres: &[Point3],
    far: &[bool],
    wn: &WindingNumber,
    search_labels: &[u8],
    settings: &Settings,
) -> LabelCheck {
    use crate::certify::inside::InsideRule;
    let oracle = InsideOracle::with_rule(&m.positions, &m.triangles, InsideRule::Winding);
    let margin = settings.tolerances.on_surface_relative * oracle.diagonal();
    let level = settings.tolerances.winding_level;
    let rows: Vec<(bool, Option<Option<f64>>)> = (0..centres.len())
        .into_par_iter()
        .map(|t| {
            let ours = !far[t] && wn.side(centres[t], level) == crate::solid::Side::Inside;
            let theirs = (!far[t] && oracle.distance_within(centres[t], margin).is_none())
                .then(|| oracle.winding(centres[t]));
            (ours, theirs)
        })
        .collect();
    let mut check = LabelCheck::default();
    for (t, (ours, theirs)) in rows.into_iter().enumerate() {
        let known = search_labels[t];
        if known != UNKNOWN && (known == INSIDE) != ours {
            check.search_mismatches += 1;
        }
        match theirs {
            None => check.near_surface += 1,
            Some(None) => check.undecided += 1,
            // Within the level tolerance the two may differ by design: ours
            // says outside there.
            Some(Some(w)) if (w - 0.5).abs() < level && !ours => check.near_surface += 1,
            Some(Some(w)) => {
                check.compared += 1;
                if (w >= 0.5) != ours {
                    check.disagreements += 1;
                    check.inside_but_oracle_outside += usize::from(ours);
                    check
                        .first_disagreement
                        .get_or_insert((t, centres[t], ours));
                }
            }
        }
    }
    check.passed = check.disagreements == 0 && check.search_mismatches == 0;
    check
}

/// Fewest items of a round's bookkeeping (a few nanoseconds each) that a
/// thread takes on: splitting the late rounds' short lists costs more than
/// it saves.
const BOOKKEEPING_CHUNK: usize = 4096;

/// Sorts `v`, on all threads when it is long enough to pay.
fn sort_in_parallel_if_long<T: Ord + Send>(v: &mut [T]) {
    if v.len() > 4 * BOOKKEEPING_CHUNK {
        v.par_sort_unstable();
    } else {
        v.sort_unstable();
    }
}

/// The first-asker key of point `p` in search round `round`: a later
/// round's keys are all smaller than an earlier one's, so a minimum over a
/// component's askers needs no reset between rounds.
fn asker_stamp(round: usize, p: u32) -> u64 {
    (u64::from(u32::MAX - round as u32) << 32) | u64::from(p)
}

/// An open point's step in a round of the pole search: its next vertex `t`
/// not known to be outside (at place `c` of its row), the vertex's
/// component `r` and label so far.
struct Advance {
    p: u32,
    c: u32,
    t: u32,
    r: u32,
    label: u8,
}

/// Labels and poles found by the search.
struct Search {
    labels: Vec<u8>,
    by: Vec<DecidedBy>,
    /// For each point, its pole tetrahedron.
    pole: Vec<Option<u32>>,
    rounds: usize,
}

/// For each point, the finite tetrahedra around it (the vertices of its
/// Voronoi cell) from the farthest circumcentre to the nearest, ties broken
/// by tetrahedron index, in compressed rows.
fn cells_by_distance(dt: &Delaunay, centres: &[Point3]) -> (Vec<u32>, Vec<u32>) {
    let n = dt.num_vertices();
    let rows: Vec<Vec<u32>> = (0..n)
        .into_par_iter()
        .map_init(Vec::new, |keys: &mut Vec<u128>, p| {
            let pp = dt.points()[p];
            // Farthest first, then by tetrahedron: one integer key (squared
            // distances are >= 0, so their bits order like the values).
            keys.clear();
            keys.extend(dt.incident_finite_tets(p).iter().map(|&t| {
                let d2 = geom::dist2(centres[t as usize], pp);
                (u128::from(!d2.to_bits()) << 32) | u128::from(t)
            }));
            keys.sort_unstable();
            keys.iter().map(|&k| k as u32).collect()
        })
        .collect();
    let mut start = Vec::with_capacity(n + 1);
    let mut tets = Vec::with_capacity(rows.iter().map(Vec::len).sum());
    start.push(0);
    for r in rows {
        tets.extend(r);
        start.push(tets.len() as u32);
    }
    (start, tets)
}

/// The labels known so far: each Voronoi vertex's own, and each free-edge
/// component's, which a member takes when it is looked at.
struct LabelBook<'r> {
    labels: Vec<u8>,
    by: Vec<DecidedBy>,
    /// The label of each component (by its root), once a member has one.
    component: Vec<u8>,
    root: &'r [u32],
}

impl<'r> LabelBook<'r> {
    /// No labels yet but the vertices certainly outside the bounding box
    /// (`far`), which are outside, and so are their components.
    fn new(root: &'r [u32], far: &[bool]) -> Self {
        let mut book = LabelBook {
            labels: vec![UNKNOWN; root.len()],
            by: vec![DecidedBy::AtPoint; root.len()],
            component: vec![UNKNOWN; root.len()],
            root,
        };
        for t in (0..far.len()).filter(|&t| far[t]) {
            book.set(t, OUTSIDE, DecidedBy::BoundingBox, true);
        }
        book
    }

    /// `t`'s label, or its component's when it has none yet.
    fn label(&self, t: usize) -> u8 {
        match self.labels[t] {
            UNKNOWN => self.component[self.root[t] as usize],
            l => l,
        }
    }

    /// Gives every vertex without a label its component's.
    fn take_component_labels(&mut self) {
        for t in 0..self.labels.len() {
            if self.labels[t] == UNKNOWN {
                let c = self.component[self.root[t] as usize];
                if c != UNKNOWN {
                    self.labels[t] = c;
                    self.by[t] = DecidedBy::FreeEdges;
                }
            }
        }
    }

    /// Labels `t`, and its component unless the label must not travel.
    fn set(&mut self, t: usize, label: u8, by: DecidedBy, travels: bool) {
        self.labels[t] = label;
        self.by[t] = by;
        let c = &mut self.component[self.root[t] as usize];
        if travels && *c == UNKNOWN {
            *c = label;
        }
    }
}

fn pole_search(
    voronoi: &Voronoi<'_>,
    labeller: &Labeller<'_>,
    (start, order): &(Vec<u32>, Vec<u32>),
    root: &[u32],
) -> Search {
    let (dt, centres) = (voronoi.dt, voronoi.centres);
    let n = dt.num_vertices();
    let mut book = LabelBook::new(root, voronoi.far);
    // Per component, the smallest open point asking for one of its
    // vertices in the latest round that had one, under the round's stamp
    // (see [`asker_stamp`]): one ray per component and round.
    let first_asker: Vec<AtomicU64> = (0..dt.num_finite_tets())
        .map(|_| AtomicU64::new(u64::MAX))
        .collect();
    // Sample points that have been the target of a ray.
    let mut targeted = vec![false; n];
    // Per sample point, how many of this round's rays could go to it.
    let mut shared = vec![0u32; n];
    let mut pole: Vec<Option<u32>> = vec![None; n];
    // The open points, each with its place in its row: the farthest vertex
    // not yet known to be outside. Along the labeller's curve, so that
    // points looked at one after another share tetrahedra in cache.
    let mut open: Vec<(u32, u32)> = (0..n as u32).map(|p| (p, start[p as usize])).collect();
    open.sort_unstable_by_key(|&(p, _)| labeller.curve_rank(p));
    let mut rounds = 0;
    while !open.is_empty() {
        // Each open point's next vertex not known to be outside, with its
        // label and component, in parallel.
        let moved: Vec<Advance> = open
            .par_iter()
            .with_min_len(BOOKKEEPING_CHUNK)
            .map(|&(p, cursor)| {
                let (mut c, end) = (cursor, start[p as usize + 1]);
                while c < end {
                    let t = order[c as usize];
                    let label = book.label(t as usize);
                    if label != OUTSIDE {
                        let r = root[t as usize];
                        if label == UNKNOWN {
                            first_asker[r as usize]
                                .fetch_min(asker_stamp(rounds, p), Ordering::Relaxed);
                        }
                        return Advance { p, c, t, r, label };
                    }
                    c += 1;
                }
                // No vertex inside: a point without a pole.
                Advance {
                    p,
                    c,
                    t: u32::MAX,
                    r: 0,
                    label: OUTSIDE,
                }
            })
            .collect();
        for m in moved.iter().filter(|m| m.label == INSIDE) {
            pole[m.p as usize] = Some(m.t);
        }
        // When another member of t's component asked this round, its label
        // will be t's.
        let (still_open, asked): (Vec<(u32, u32)>, Vec<Option<u32>>) = moved
            .par_iter()
            .with_min_len(BOOKKEEPING_CHUNK)
            .filter(|m| m.label == UNKNOWN)
            .map(|m| {
                let first =
                    first_asker[m.r as usize].load(Ordering::Relaxed) == asker_stamp(rounds, m.p);
                ((m.p, m.c), first.then_some(m.t))
            })
            .unzip();
        open = still_open;
        let mut requests: Vec<u32> = asked.into_iter().flatten().collect();
        if requests.is_empty() {
            continue;
        }
        rounds += 1;
        sort_in_parallel_if_long(&mut requests);
        requests.dedup();
        // Each ray goes to a vertex of its tetrahedron (all four lie on the
        // empty sphere around u): one that has been a target before if
        // any, so that its Lemma-1 list is reused.
        let vertices: Vec<[u32; 4]> = requests
            .par_iter()
            .with_min_len(BOOKKEEPING_CHUNK)
            .map(|&t| {
                let mut vs = dt.tet_vertices(t as usize);
                vs.sort_unstable();
                vs
            })
            .collect();
        let targets = choose_targets(&vertices, &mut targeted, &mut shared);
        // Rays to one target one after the other, and targets along a
        // space-filling curve: a list and a fan stay in cache for the next
        // ray, the memory around a point for the next point's list.
        let mut by_target: Vec<(u32, u32, u32)> = targets
            .iter()
            .zip(&requests)
            .map(|(&p, &t)| (labeller.curve_rank(p), p, t))
            .collect();
        sort_in_parallel_if_long(&mut by_target);
        let (targets, requests): (Vec<u32>, Vec<u32>) =
            by_target.into_iter().map(|(_, p, t)| (p, t)).unzip();
        // Each label, with the squared radius of its Lemma-2 sphere.
        let decided: Vec<(Label, f64)> = requests
            .par_iter()
            .zip(&targets)
            .map(|(&t, &p)| {
                let label =
                    with_scratch(|s| label_tet(voronoi, labeller, &book.labels, t as usize, p, s));
                (label, voronoi.lemma2[t as usize])
            })
            .collect();
        // An inside label next to a self-intersection is not passed on:
        // only the four rays of its own tetrahedron vouch for it.
        let travels = |l: &Label| !(l.inside && l.near_self_intersection);
        for (&t, (l, _)) in requests.iter().zip(&decided) {
            let label = if l.inside { INSIDE } else { OUTSIDE };
            book.set(t as usize, label, l.by, travels(l));
        }
        // Lemma 2 forwards: the Voronoi vertices inside S'_u of a vertex u
        // labelled this round take u's label, found by a walk over
        // neighbouring tetrahedra from u's. In request order, so the result
        // does not depend on threads.
        let mut stack = Vec::new();
        for (&t, &(ref l, l2)) in requests.iter().zip(&decided) {
            if travels(l) && l2 > 0.0 {
                spread_by_lemma2(dt, centres, t, l2, &mut book, &mut stack);
            }
        }
    }
    book.take_component_labels();
    Search {
        labels: book.labels,
        by: book.by,
        pole,
        rounds,
    }
}

/// The target of each ray: a vertex of its tetrahedron (`vertices`, sorted)
/// that has been a target before if any, so that its Lemma-1 list is
/// reused; otherwise the vertex the most of this round's new rays could go
/// to (the smallest on ties), so that few new lists are built. Marks the
/// targets in `targeted`; `shared` is zero before and after.
fn choose_targets(vertices: &[[u32; 4]], targeted: &mut [bool], shared: &mut [u32]) -> Vec<u32> {
    let is_new = |vs: &[u32; 4], targeted: &[bool]| vs.iter().all(|&v| !targeted[v as usize]);
    for vs in vertices.iter().filter(|vs| is_new(vs, targeted)) {
        for &v in vs {
            shared[v as usize] += 1;
        }
    }
    let targets = vertices
        .iter()
        .map(|vs| {
            let p = match vs.iter().find(|&&v| targeted[v as usize]) {
                Some(&v) => v,
                // max_by_key keeps the last maximum: scan from the largest.
                None => *vs
                    .iter()
                    .rev()
                    .max_by_key(|&&v| shared[v as usize])
                    .unwrap_or(&vs[0]),
            };
            targeted[p as usize] = true;
            p
        })
        .collect();
    for &v in vertices.iter().flatten() {
        shared[v as usize] = 0;
    }
    targets
}

/// Most Voronoi vertices one Lemma-2 walk labels: the walk is cheap, but
/// S'_u can hold thousands of vertices far from any point still looking
/// for its pole.
const SPREAD_LIMIT: usize = 64;

/// Gives `t`'s label to unlabelled Voronoi vertices inside its Lemma-2
/// sphere (of squared radius `l2`) that a walk over neighbouring
/// tetrahedra reaches.
fn spread_by_lemma2(
    dt: &Delaunay,
    centres: &[Point3],
    t: u32,
    l2: f64,
    book: &mut LabelBook<'_>,
    stack: &mut Vec<u32>,
) {
    let u = centres[t as usize];
    let label = book.labels[t as usize];
    let mut budget = SPREAD_LIMIT;
    stack.clear();
    stack.push(t);
    while let Some(c) = stack.pop() {
        for nb in dt.tet_neighbors(c as usize) {
            let n = nb as usize;
            if !dt.is_finite(n) || book.labels[n] != UNKNOWN || geom::dist2(centres[n], u) >= l2 {
                continue;
            }
            book.set(n, label, DecidedBy::Lemma2, true);
            budget -= 1;
            if budget == 0 {
                return;
            }
            stack.push(nb);
        }
    }
}

thread_local! {
    /// The labeller's buffers, one per thread for the life of the thread:
    /// they are as long as the mesh has triangles, too long to set up per
    /// parallel job.
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

fn with_scratch<R>(f: impl FnOnce(&mut Scratch) -> R) -> R {
    SCRATCH.with(|s| f(&mut s.borrow_mut()))
}

/// The Voronoi vertices: the tetrahedra, their circumcentres, and the
/// squared radius of each one's Lemma-2 sphere (0 where the lemma does not
/// apply, as for most).
struct Voronoi<'a> {
    dt: &'a Delaunay,
    centres: &'a [Point3],
    lemma2: Vec<f64>,
    /// Vertices certainly outside the bounding box, whose centres are
    /// estimates only (see `Delaunay::circumsphere_in_box`).
    far: &'a [bool],
}

impl<'a> Voronoi<'a> {
    /// The Voronoi vertices of `dt`: `centres` and their squared radii.
    fn new(
        dt: &'a Delaunay,
        centres: &'a [Point3],
        radii2: &[f64],
        far: &'a [bool],
        labeller: &Labeller<'_>,
    ) -> Self {
        let lemma2 = radii2
            .par_iter()
            .zip(far)
            .map(|(&r2, &f)| {
                if f {
                    0.0
                } else {
                    labeller.lemma2_radius2(r2).unwrap_or(0.0)
                }
            })
            .collect();
        Voronoi {
            dt,
            centres,
            lemma2,
            far,
        }
    }
}

/// The label of tetrahedron `t`'s circumcentre: by Lemma 2 from a neighbour
/// labelled in an earlier round when it applies, else by ray shooting
/// towards its vertex `p`.
fn label_tet(
    v: &Voronoi<'_>,
    labeller: &Labeller<'_>,
    labels: &[u8],
    t: usize,
    p: u32,
    s: &mut Scratch,
) -> Label {
    let (dt, centres) = (v.dt, v.centres);
    let u = centres[t];
    let vs = dt.tet_vertices(t);
    let nbs = dt.tet_neighbors(t);
    for (i, &nb) in nbs.iter().enumerate() {
        if dt.is_finite(nb as usize) {
            continue;
        }
        // Face i is a hull face: beyond its plane is outside the hull, and
        // so outside the object.
        let pts = dt.points();
        let f = [0, 1, 2, 3].map(|k| pts[vs[k] as usize]);
        let face: Vec<Point3> = (0..4).filter(|&k| k != i).map(|k| f[k]).collect();
        let side = |x: Point3| crate::label::orient_sign(face[0], face[1], face[2], x);
        if side(u) != 0 && side(u) == -side(f[i]) {
            return Label {
                inside: false,
                by: DecidedBy::ConvexHull,
                near_self_intersection: false,
            };
        }
    }
    for &nb in &nbs {
        let nb = nb as usize;
        if !dt.is_finite(nb) || labels[nb] == UNKNOWN {
            continue;
        }
        let l2 = v.lemma2[nb];
        if l2 > 0.0 && geom::dist2(u, centres[nb]) < l2 {
            return Label {
                inside: labels[nb] == INSIDE,
                by: DecidedBy::Lemma2,
                near_self_intersection: false,
            };
        }
    }
    let mut label = labeller.side(u, p, s);
    // Near a self-intersection the rays to different sample points may
    // disagree: a ball is only ever centred where all four agree. Whether
    // any ray from u could come near one does not depend on the ray shot,
    // so neither does the label.
    label.near_self_intersection |= vs.iter().any(|&v| labeller.near_self_intersection(v));
    if label.inside && label.near_self_intersection {
        label.inside = vs.iter().all(|&q| q == p || labeller.side(u, q, s).inside);
    }
    label
}

/// Labels every Voronoi vertex by ray shooting and compares with the
/// oracle and with the pole search's labels.
fn check_labels(
    m: &crate::mesh::TriMesh,
    voronoi: &Voronoi<'_>,
    labeller: &Labeller<'_>,
    search_labels: &[u8],
    on_surface_relative: f64,
) -> LabelCheck {
    let (dt, centres) = (voronoi.dt, voronoi.centres);
    let oracle = InsideOracle::new(&m.positions, &m.triangles);
    let margin = on_surface_relative * oracle.diagonal();
    // Every vertex by ray shooting: no labels to take Lemma 2 from.
    let unknown = vec![UNKNOWN; dt.num_finite_tets()];
    let rows: Vec<(Label, Option<Verdict>)> = (0..dt.num_finite_tets())
        .into_par_iter()
        .map(|t| {
            let p = *dt.tet_vertices(t).iter().min().expect("four vertices");
            let ours = with_scratch(|s| label_tet(voronoi, labeller, &unknown, t, p, s));
            let theirs = oracle
                .distance_within(centres[t], margin)
                .is_none()
                .then(|| oracle.classify(centres[t]));
            (ours, theirs)
        })
        .collect();
    let mut check = LabelCheck::default();
    for (t, (label, theirs)) in rows.into_iter().enumerate() {
        let ours = label.inside;
        let known = search_labels[t];
        if known != UNKNOWN && (known == INSIDE) != ours {
            check.search_mismatches += 1;
        }
        match theirs {
            None => check.near_surface += 1,
            Some(Verdict::Undecided) => check.undecided += 1,
            Some(v) => {
                check.compared += 1;
                if (v == Verdict::Inside) != ours {
                    check.disagreements += 1;
                    check.inside_but_oracle_outside += usize::from(ours);
                    check.near_self_intersection += usize::from(label.near_self_intersection);
                    check
                        .first_disagreement
                        .get_or_insert((t, centres[t], ours));
                }
            }
        }
    }
    check.passed = check.disagreements == 0 && check.search_mismatches == 0;
    check
}

fn build_balls(
    dt: &Delaunay,
    positions: &[Point3],
    centres: &[Point3],
    pole: &[Option<u32>],
    eps: f64,
) -> Candidates {
    let mut ball_of_tet: std::collections::HashMap<u32, u32> = std::collections::HashMap::new();
    let mut balls = Vec::new();
    let mut pole_radius = Vec::new();
    let mut generators_start = vec![0u32];
    let mut generators = Vec::new();
    let mut zero_radius = Vec::new();
    let mut ball_of_point = Vec::with_capacity(positions.len());
    for (p, pt) in pole.iter().enumerate() {
        let b = match pt {
            Some(t) => *ball_of_tet.entry(*t).or_insert_with(|| {
                let mut gens = dt.tet_vertices(*t as usize);
                gens.sort_unstable();
                let c = centres[*t as usize];
                // Every generator inside by the one definition every check
                // uses (see `Ball::contains`), also once grown by `eps`.
                let r = Ball::around(c, gens.iter().map(|&g| positions[g as usize])).radius;
                balls.push(Ball {
                    center: c,
                    radius: r + eps,
                });
                pole_radius.push(r);
                generators.extend_from_slice(&gens);
                generators_start.push(generators.len() as u32);
                zero_radius.push(false);
                (balls.len() - 1) as u32
            }),
            None => {
                balls.push(Ball {
                    center: positions[p],
                    radius: eps,
                });
                pole_radius.push(0.0);
                generators.push(p as u32);
                generators_start.push(generators.len() as u32);
                zero_radius.push(true);
                (balls.len() - 1) as u32
            }
        };
        ball_of_point.push(b);
    }
    Candidates {
        balls,
        pole_radius,
        generators_start,
        generators,
        ball_of_point,
        zero_radius,
        stats: CandidateStats::default(),
    }
}
