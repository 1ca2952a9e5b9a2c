//! Stage 2: the 3D Delaunay tetrahedralization of the sample points (the
//! dual of their Voronoi diagram).
//!
//! [`Delaunay::new`] builds it by incremental Bowyer-Watson insertion in a
//! BRIO + Hilbert order, with a visibility walk for point location. The hull
//! is represented by infinite tetrahedra: one per convex-hull face, whose
//! fourth vertex is [`INFINITE`]. All decisions use exact predicates
//! ([`crate::geom::predicates`]); degenerate input (cospherical or coplanar
//! points: grids, sphere samples, CAD parts) is resolved by symbolic
//! perturbation by point index, so the result is always a valid
//! triangulation without flat tetrahedra and is a deterministic function of
//! the input.
//!
//! Storage is 32 bytes per tetrahedron (4 vertex and 4 neighbour `u32`).
//! Random points and mesh vertices give about 6.8 tetrahedra per point
//! (about 250 bytes per point at peak during [`Delaunay::new`], including
//! the structure's copy of the points; about 360 once the vertex-star table
//! of [`Delaunay::incident_finite_tets`] exists). Dense samples of thin
//! curved surfaces can have far more: 1M points on a torus give 19 per
//! point (about 700 bytes per point), which is the size of the answer, not
//! of the method. `cargo bench --bench delaunay` prints the current
//! numbers.
//!
//! Modules: `tds` (topology, never reads coordinates), `order` (insertion
//! order), `locate` (walk), `insert` (cavity), `query` (circumcentres,
//! vertex stars), `sanity` (the checker that tests call).
//!
//! # Example
//! ```
//! use ballcover::delaunay::Delaunay;
//! let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]];
//! let dt = Delaunay::new(&pts).unwrap();
//! assert_eq!(dt.num_finite_tets(), 2);
//! dt.sanity_check().unwrap();
//! ```

mod insert;
mod locate;
mod order;
mod query;
mod sanity;
mod tds;

use std::sync::OnceLock;

use crate::geom::Point3;

pub use sanity::SanityError;

/// The vertex index that stands for the point at infinity in
/// [`Delaunay::tet_vertices`]. A tetrahedron with this vertex is *infinite*:
/// its other three vertices form a convex-hull face.
///
/// # Example
/// ```
/// use ballcover::delaunay::{Delaunay, INFINITE};
/// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// let dt = Delaunay::new(&pts).unwrap();
/// let hull_faces = (0..dt.num_tets()).filter(|&t| dt.tet_vertices(t).contains(&INFINITE)).count();
/// assert_eq!(hull_faces, 4);
/// ```
pub const INFINITE: u32 = u32::MAX;

/// Why a Delaunay tetrahedralization could not be built.
///
/// # Example
/// ```
/// use ballcover::delaunay::{Delaunay, DelaunayError};
/// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]];
/// let err = Delaunay::new(&pts).unwrap_err();
/// assert!(matches!(err, DelaunayError::Coincident { first: 1, second: 4, .. }));
/// assert_eq!(err.to_string(), "points 1 and 4 coincide at [1.0, 0.0, 0.0]");
/// ```
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DelaunayError {
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate: {point:?}")]
    NonFinite {
        /// Index of the point.
        index: usize,
        /// Its coordinates.
        point: Point3,
    },
    /// A coordinate's magnitude is above 2^100, or nonzero and below
    /// 2^-100 (the exact predicates would overflow or underflow).
    #[error("point {index} has a coordinate outside the supported range [2^-100, 2^100] in magnitude: {point:?}")]
    OutOfRange {
        /// Index of the point.
        index: usize,
        /// Its coordinates.
        point: Point3,
    },
    /// Fewer than four points.
    #[error("a tetrahedralization needs at least 4 points, got {0}")]
    TooFewPoints(usize),
    /// More points than `u32` indices can address.
    #[error("too many points: {0} (at most 2^32 - 2)")]
    TooManyPoints(usize),
    /// All points are the same point.
    #[error("all points coincide")]
    AllCoincident,
    /// All points lie on one line.
    #[error("all points are collinear")]
    Collinear,
    /// All points lie in one plane.
    #[error("all points are coplanar")]
    Coplanar,
    /// Two input points are equal (mesh vertices should be welded first).
    #[error("points {first} and {second} coincide at {point:?}")]
    Coincident {
        /// The smaller index.
        first: usize,
        /// The larger index.
        second: usize,
        /// The shared coordinates.
        point: Point3,
    },
    /// A bug: an invariant of the construction failed.
    #[error("internal error in the Delaunay construction: {0}")]
    Internal(&'static str),
}

/// The Delaunay tetrahedralization of a point set, with the hull closed by
/// infinite tetrahedra.
///
/// Tetrahedra are numbered `0..num_tets()`: the finite ones first
/// (`0..num_finite_tets()`), then the infinite ones. Every finite
/// tetrahedron is positively oriented: `det[b - a, c - a, d - a] > 0` for
/// vertices `[a, b, c, d]` (see [`crate::geom::predicates::orientation`]).
/// Neighbour `i` of a tetrahedron is across the face opposite its vertex
/// `i`. Vertex `i` is the input point `i`.
pub struct Delaunay {
    points: Vec<Point3>,
    tets: Vec<tds::Tet>,
    n_finite: usize,
    star: OnceLock<query::Star>,
    /// The points' bounding box (see [`Delaunay::circumsphere_near`]).
    bbox: (Point3, Point3),
}

impl std::fmt::Debug for Delaunay {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Delaunay")
            .field("vertices", &self.points.len())
            .field("tets", &self.tets.len())
            .field("finite_tets", &self.n_finite)
            .finish()
    }
}

impl Delaunay {
    /// Builds the Delaunay tetrahedralization of `points` (vertex `i` is
    /// `points[i]`; the structure keeps its own copy).
    ///
    /// # Errors
    /// Non-finite or out-of-range coordinates, fewer than 4 points, all
    /// points coincident, collinear or coplanar, or two equal points (see
    /// [`DelaunayError`]).
    ///
    /// # Example
    /// ```
    /// use ballcover::delaunay::{Delaunay, DelaunayError};
    /// let cube: Vec<[f64; 3]> = (0..8)
    ///     .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, (i >> 2) as f64])
    ///     .collect();
    /// let dt = Delaunay::new(&cube).unwrap(); // cospherical: resolved by perturbation
    /// assert!(dt.num_finite_tets() >= 5);
    /// let flat = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
    /// assert_eq!(Delaunay::new(&flat).unwrap_err(), DelaunayError::Coplanar);
    /// ```
    pub fn new(points: &[Point3]) -> Result<Delaunay, DelaunayError> {
        let (tds, n_finite) = insert::build(points)?;
        Ok(Delaunay {
            points: points.to_vec(),
            tets: tds.tets,
            n_finite,
            star: OnceLock::new(),
            bbox: crate::geom::bounding_box(points),
        })
    }

    /// The input points (vertex `i` is `points()[i]`).
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// assert_eq!(Delaunay::new(&pts).unwrap().points(), &pts);
    /// ```
    pub fn points(&self) -> &[Point3] {
        &self.points
    }

    /// Number of vertices (input points).
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// assert_eq!(Delaunay::new(&pts).unwrap().num_vertices(), 4);
    /// ```
    pub fn num_vertices(&self) -> usize {
        self.points.len()
    }

    /// Number of tetrahedra, finite and infinite.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// assert_eq!(Delaunay::new(&pts).unwrap().num_tets(), 5);
    /// ```
    pub fn num_tets(&self) -> usize {
        self.tets.len()
    }

    /// Number of finite tetrahedra; they are numbered `0..num_finite_tets()`.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// assert_eq!(Delaunay::new(&pts).unwrap().num_finite_tets(), 1);
    /// ```
    pub fn num_finite_tets(&self) -> usize {
        self.n_finite
    }

    /// The four vertices of tetrahedron `t` (one may be [`INFINITE`]).
    ///
    /// # Panics
    /// When `t >= num_tets()`.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// let mut v = Delaunay::new(&pts).unwrap().tet_vertices(0);
    /// v.sort();
    /// assert_eq!(v, [0, 1, 2, 3]);
    /// ```
    #[inline]
    pub fn tet_vertices(&self, t: usize) -> [u32; 4] {
        self.tets[t].v
    }

    /// The four neighbours of tetrahedron `t`: neighbour `i` shares the
    /// face opposite vertex `i` of `t`. Every tetrahedron has four (the
    /// infinite ones close the hull).
    ///
    /// # Panics
    /// When `t >= num_tets()`.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// let dt = Delaunay::new(&pts).unwrap();
    /// // The single finite tetrahedron is surrounded by infinite ones.
    /// assert!(dt.tet_neighbors(0).iter().all(|&n| !dt.is_finite(n as usize)));
    /// ```
    #[inline]
    pub fn tet_neighbors(&self, t: usize) -> [u32; 4] {
        self.tets[t].n
    }

    /// Whether tetrahedron `t` is finite (has no [`INFINITE`] vertex).
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// let dt = Delaunay::new(&pts).unwrap();
    /// assert!(dt.is_finite(0) && !dt.is_finite(1));
    /// ```
    #[inline]
    pub fn is_finite(&self, t: usize) -> bool {
        t < self.n_finite
    }
}
