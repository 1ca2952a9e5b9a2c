//! The sampling stage (`--spacing`): more sample points on the same
//! surface before the poles are computed.
//!
//! The paper's balls cover sample points; on a coarse collision mesh the
//! vertices are far apart, the inner poles of so few points miss the medial
//! axis, and a surface cover must wrap whole long triangles. Splitting
//! every edge longer than the spacing at its midpoint ([`refine`]) keeps
//! the surface where it is and a closed manifold closed and manifold, so
//! every later stage (exact labels included) runs unchanged on the refined
//! mesh, and the final check still runs on the mesh the user gave.
//!
//! With [`Spacing::Auto`] and `--cover surface`, the spacing follows the
//! offset ([`AUTO_SPACING`] times it). At a spacing of the offset itself
//! every corner of a triangle is within the offset of each other corner,
//! so lies in that corner's pole ball grown by the offset, and every
//! triangle is in the grown pole ball of any of its corners; a little
//! coarser, a few triangles get a ball of their own.

use crate::mesh::ValidMesh;
use crate::refine;
use crate::settings::{CoverTarget, InsideChoice, Settings, Spacing};

/// Why the surface could not be sampled as asked.
#[derive(Debug, thiserror::Error)]
pub enum SampleError {
    /// The spacing asked for would make more points than
    /// `limits.max_sample_points`.
    #[error(
        "a spacing of {spacing:.4e} would make more than {limit} sample points (the limit \
         `limits.max_sample_points`; counted {estimate} before stopping): a spacing of \
         {fits:.4e} or more fits"
    )]
    TooFine {
        /// The spacing asked for, in mesh units.
        spacing: f64,
        /// The estimated number of points.
        estimate: u64,
        /// The limit.
        limit: u64,
        /// The smallest spacing whose estimate fits the limit.
        fits: f64,
    },
    /// The refined mesh was not accepted again (a bug: refinement keeps a
    /// valid mesh valid).
    #[error("internal error: the refined mesh was refused: {0}")]
    Refused(String),
}

/// What the sampling stage did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Sampling {
    /// The spacing used, in mesh units (`None`: the vertices as they are).
    pub spacing: Option<f64>,
    /// `Spacing::Auto` grew its spacing beyond the offset to stay within
    /// `limits.auto_sample_points`.
    pub coarsened: bool,
    /// Vertices of the mesh.
    pub vertices: usize,
    /// Points added on its edges and triangles (distinct: copies at one
    /// position, where the mesh crosses itself, are one point).
    pub added: usize,
}

/// [`Spacing::Auto`] with `--cover surface` splits edges longer than this
/// times the offset. At 1 every triangle lies in the grown pole ball of
/// each of its corners (see the module); at 1.5 a few do not and get a
/// ball of their own, but on the shared robot links the protrusion stays
/// within a few percent of the spacing-1 result, with 2 to 3 times fewer
/// points (so a set cover 4 to 9 times smaller). A sampling choice, not a
/// tolerance: every spacing gives a certified cover.
pub const AUTO_SPACING: f64 = 1.5;

/// [`Spacing::Auto`]'s final spacing is no coarser than what makes about
/// this many points (where the offset alone would leave fewer): on the
/// shared robot links at 8 balls, 500 points gave protrusions of 9.8% of
/// the diagonal where 5 000 gave 7.0%.
pub const AUTO_MIN_POINTS: u64 = 3_000;

/// The `--count` search brackets the offset with this coarser spacing
/// (times the offset), then settles it at [`AUTO_SPACING`]: each step of
/// the search is a whole run, and at twice the spacing it is about a
/// sixteenth of the work.
pub const SEARCH_SPACING: f64 = 3.0;

/// The number of points after refining to `spacing`: the vertices plus
/// half a point per new triangle (Euler's formula for a closed mesh; near
/// it for others), from an exact count of the triangles
/// ([`refine::count_long_edge_split`]) that stops past `stop_at` points.
///
/// ```
/// let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
/// let s = ballcover::Settings::default();
/// let m = ballcover::mesh::ValidMesh::new(cube, &s).unwrap();
/// let est = ballcover::sample::estimate_points(&m, 0.1, u64::MAX);
/// let real = ballcover::refine::split_long_edges(m.mesh(), 0.1).positions.len() as u64;
/// assert_eq!(est, real);
/// ```
pub fn estimate_points(mesh: &ValidMesh, spacing: f64, stop_at: u64) -> u64 {
    let m = mesh.mesh();
    let (v, t) = (m.positions.len() as u64, m.triangles.len() as u64);
    let stop_triangles = stop_at
        .saturating_sub(v)
        .saturating_mul(2)
        .saturating_add(t);
    let triangles = refine::count_long_edge_split(m, spacing, stop_triangles);
    if triangles > stop_triangles {
        return stop_at.saturating_add(1);
    }
    v + triangles.saturating_sub(t) / 2
}

/// The smallest spacing, by bisection over factors of two and then of
/// 1.1, whose point count is at most `points` (`None` when even the
/// vertices as they are exceed it).
fn spacing_for_points(mesh: &ValidMesh, points: u64) -> Option<f64> {
    let fits = |s: f64| estimate_points(mesh, s, points) <= points;
    let mut s = mesh.report().longest_edge;
    if !fits(s) {
        return None;
    }
    while fits(s / 2.0) {
        s /= 2.0;
        if s == 0.0 {
            return None;
        }
    }
    while fits(s / 1.1) {
        s /= 1.1;
    }
    Some(s)
}

/// Whether the spacing depends on the offset ([`Spacing::Auto`] with
/// `--cover surface`): then every offset tried needs its own sampling and
/// poles.
///
/// ```
/// use ballcover::settings::{CoverTarget, Settings};
/// assert!(!ballcover::sample::follows_offset(&Settings::default()));
/// let s = Settings { target: CoverTarget::Surface, ..Settings::default() };
/// assert!(ballcover::sample::follows_offset(&s));
/// ```
pub fn follows_offset(settings: &Settings) -> bool {
    settings.spacing == Spacing::Auto && settings.target == CoverTarget::Surface
}

/// The spacing `settings` ask for at offset `eps` (mesh units), in mesh
/// units, and whether [`Spacing::Auto`] had to grow it; `None` keeps the
/// vertices as they are.
///
/// ```
/// use ballcover::settings::{CoverTarget, Settings, Spacing};
/// let s = Settings::default();
/// let m = ballcover::mesh::ValidMesh::new(ballcover::shapes::cuboid([0.0; 3], [1.0; 3]), &s).unwrap();
/// assert_eq!(ballcover::sample::spacing(&m, &s, 0.1).unwrap(), None);
/// let surface = Settings { target: CoverTarget::Surface, ..s };
/// let (spacing, grown) = ballcover::sample::spacing(&m, &surface, 0.1).unwrap().unwrap();
/// // 1.5 times the offset, or finer where that leaves few points (here).
/// assert!(spacing <= 0.1 * ballcover::sample::AUTO_SPACING && !grown);
/// ```
pub fn spacing(
    mesh: &ValidMesh,
    settings: &Settings,
    eps: f64,
) -> Result<Option<(f64, bool)>, SampleError> {
    spacing_at(mesh, settings, eps, AUTO_SPACING)
}

/// [`spacing`] with `auto_factor` in place of [`AUTO_SPACING`].
pub(crate) fn spacing_at(
    mesh: &ValidMesh,
    settings: &Settings,
    eps: f64,
    auto_factor: f64,
) -> Result<Option<(f64, bool)>, SampleError> {
    let longest = mesh.report().bbox_longest_edge;
    match settings.spacing {
        Spacing::Off => Ok(None),
        Spacing::Auto if settings.target == CoverTarget::Vertices => Ok(None),
        Spacing::Auto => {
            let s = eps * auto_factor;
            // Points added, not points in all: a mesh with more vertices
            // than the limit still gets its long edges split (a closed
            // scan's patched holes are long triangles the poles see through).
            let vertices = mesh.mesh().positions.len() as u64;
            let limit = vertices.saturating_add(settings.limits.auto_sample_points);
            let n = estimate_points(mesh, s, limit);
            if n > limit {
                return Ok(spacing_for_points(mesh, limit).map(|t| (t.max(s), true)));
            }
            // At a large offset the spacing above leaves few points, whose
            // poles follow the medial axis poorly: the final spacing is
            // finer there, down to about AUTO_MIN_POINTS points.
            if auto_factor == AUTO_SPACING && n < AUTO_MIN_POINTS {
                if let Some(t) = spacing_for_points(mesh, AUTO_MIN_POINTS) {
                    return Ok(Some((t.min(s), false)));
                }
            }
            Ok(Some((s, false)))
        }
        Spacing::Max(o) => {
            let s = o.length(longest);
            let limit = settings.limits.max_sample_points;
            let estimate = estimate_points(mesh, s, limit);
            if estimate > limit {
                return Err(SampleError::TooFine {
                    spacing: s,
                    estimate,
                    limit,
                    fits: spacing_for_points(mesh, limit).unwrap_or(f64::INFINITY),
                });
            }
            Ok(Some((s, false)))
        }
    }
}

/// The mesh the later stages sample: `mesh` itself when `settings` ask for
/// no spacing at offset `eps`, else `mesh` with every edge longer than the
/// spacing split ([`refine::split_long_edges`]), accepted again with the
/// same way of deciding inside.
///
/// ```
/// use ballcover::settings::{CoverTarget, Settings};
/// let s = Settings { target: CoverTarget::Surface, ..Settings::default() };
/// let m = ballcover::mesh::ValidMesh::new(ballcover::shapes::cuboid([0.0; 3], [1.0; 3]), &s).unwrap();
/// let (fine, sampling) = ballcover::sample::sample(&m, &s, 0.25).unwrap();
/// assert_eq!(sampling.vertices, 8);
/// assert_eq!(fine.mesh().positions.len(), 8 + sampling.added);
/// assert!(sampling.added > 0);
/// ```
pub fn sample<'m>(
    mesh: &'m ValidMesh,
    settings: &Settings,
    eps: f64,
) -> Result<(std::borrow::Cow<'m, ValidMesh>, Sampling), SampleError> {
    sample_at(mesh, settings, eps, AUTO_SPACING)
}

/// [`sample`] with [`Spacing::Auto`]'s spacing `auto_factor` times the
/// offset (the `--count` search steps sample at [`SEARCH_SPACING`]).
pub fn sample_at<'m>(
    mesh: &'m ValidMesh,
    settings: &Settings,
    eps: f64,
    auto_factor: f64,
) -> Result<(std::borrow::Cow<'m, ValidMesh>, Sampling), SampleError> {
    let vertices = mesh.mesh().positions.len();
    let Some((s, coarsened)) = spacing_at(mesh, settings, eps, auto_factor)? else {
        return Ok((
            std::borrow::Cow::Borrowed(mesh),
            Sampling {
                vertices,
                ..Sampling::default()
            },
        ));
    };
    let mut fine = refine::split_long_edges(mesh.mesh(), s);
    // Where the mesh crosses itself, two split edges can share a midpoint
    // (or a midpoint can fall on a vertex): one point, as Delaunay needs.
    crate::mesh::weld_identical(&mut fine);
    let added = fine.positions.len().saturating_sub(vertices);
    let sampling = Sampling {
        spacing: Some(s),
        coarsened,
        vertices,
        added,
    };
    if added == 0 {
        return Ok((std::borrow::Cow::Borrowed(mesh), sampling));
    }
    let same = Settings {
        inside: match mesh.inside() {
            crate::mesh::InsideMethod::Exact => InsideChoice::Exact,
            crate::mesh::InsideMethod::Winding => InsideChoice::Winding,
        },
        fix_orientation: false,
        ..settings.clone()
    };
    let fine = ValidMesh::new(fine, &same)
        .map_err(|e| SampleError::Refused(e.to_string()))?
        .refining(mesh);
    Ok((std::borrow::Cow::Owned(fine), sampling))
}
