//! Checking the paper's preconditions on a [`TriMesh`]: a bounded,
//! interior-connected solid whose boundary is one closed, edge- and
//! vertex-manifold, consistently and outwardly oriented triangle surface.
//!
//! Every defect is reported with its kind, how often it occurs and where it
//! first occurs, so that a user can find it in the file.

use super::{Location, TriMesh};
use crate::geom::{self, predicates, Point3};
use crate::settings::Tolerances;
use std::fmt;

/// The kinds of defect the checker reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DefectKind {
    /// The mesh has no triangles at all.
    NoFaces,
    /// A vertex has a NaN or infinite coordinate.
    NonFiniteCoordinate,
    /// A triangle uses the same vertex twice.
    RepeatedVertex,
    /// A triangle has three distinct but collinear vertices (exactly zero
    /// area).
    ZeroArea,
    /// Two triangles have the same three vertices.
    DuplicateFace,
    /// An edge belongs to one triangle only: the surface has a hole.
    BoundaryEdge,
    /// An edge belongs to more than two triangles.
    NonManifoldEdge,
    /// The triangles around a vertex form more than one fan (a pinch).
    NonManifoldVertex,
    /// Two triangles that share an edge traverse it in the same direction.
    InconsistentWinding,
    /// The surface is closed and consistently wound but its signed volume is
    /// negative: the triangles face inward.
    InwardOrientation,
    /// The closed surface encloses (numerically) no volume.
    ZeroVolume,
    /// The mesh consists of more than one connected shell.
    MultipleShells,
}

impl DefectKind {
    /// The snake-case name used in JSON and messages.
    pub fn name(self) -> &'static str {
        match self {
            DefectKind::NoFaces => "no_faces",
            DefectKind::NonFiniteCoordinate => "non_finite_coordinate",
            DefectKind::RepeatedVertex => "repeated_vertex",
            DefectKind::ZeroArea => "zero_area",
            DefectKind::DuplicateFace => "duplicate_face",
            DefectKind::BoundaryEdge => "boundary_edge",
            DefectKind::NonManifoldEdge => "non_manifold_edge",
            DefectKind::NonManifoldVertex => "non_manifold_vertex",
            DefectKind::InconsistentWinding => "inconsistent_winding",
            DefectKind::InwardOrientation => "inward_orientation",
            DefectKind::ZeroVolume => "zero_volume",
            DefectKind::MultipleShells => "multiple_shells",
        }
    }
}

impl fmt::Display for DefectKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One kind of defect, how often it occurs and where it first occurs.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Defect {
    /// What is wrong.
    pub kind: DefectKind,
    /// How many instances (edges, vertices, triangles, pairs or shells).
    pub count: usize,
    /// The first instance.
    pub first: Location,
    /// A sentence that says what is wrong at `first`.
    pub message: String,
}

impl fmt::Display for Defect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (x{}): {}", self.kind, self.count, self.message)
    }
}

/// Everything `ballcover check` reports about a mesh.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CheckReport {
    /// Display name of the source.
    pub source: String,
    /// Vertex records in the file, before welding.
    pub stored_vertices: usize,
    /// Face records in the file, before triangulation.
    pub stored_faces: usize,
    /// Vertices merged into a close earlier one after reading (see
    /// `Tolerances::merge_relative`).
    pub merged_vertices: usize,
    /// Coordinates set to zero after reading (see
    /// `Tolerances::snap_relative`).
    pub snapped_coordinates: usize,
    /// Distinct referenced vertices.
    pub vertices: usize,
    /// Triangles.
    pub triangles: usize,
    /// Distinct undirected edges.
    pub edges: usize,
    /// Lower corner of the axis-aligned bounding box.
    pub bbox_min: Point3,
    /// Upper corner of the axis-aligned bounding box.
    pub bbox_max: Point3,
    /// Longest edge of the bounding box (the unit of `--offset` percentages).
    pub bbox_longest_edge: f64,
    /// Longest mesh edge `L` (the paper's critical-sphere radius is `L/sqrt(3)`).
    pub longest_edge: f64,
    /// Total surface area.
    pub surface_area: f64,
    /// Signed enclosed volume (positive for outward orientation).
    pub volume: f64,
    /// Genus, when the mesh is a closed manifold single shell.
    pub genus: Option<i64>,
    /// Connected shells (components connected through shared vertices).
    pub shells: usize,
    /// No boundary edges.
    pub closed: bool,
    /// At least one face, and no non-manifold edges or vertices.
    pub manifold: bool,
    /// Consistently wound with positive volume.
    pub oriented: bool,
    /// The orientation was inward and has been flipped on request.
    pub orientation_fixed: bool,
    /// The mesh meets every precondition (no defects).
    pub valid: bool,
    /// Triangles that cross another triangle, when looked for (`check
    /// --self-intersections`, and always by the later stages): a warning,
    /// since inside and outside are ill-defined near them.
    pub self_intersecting_triangles: Option<usize>,
    /// Every defect found, in a fixed order of kinds.
    pub defects: Vec<Defect>,
    /// ballcover takes the mesh (after `repairs`); set by
    /// [`super::ValidMesh::new`].
    pub accepted: bool,
    /// How the inside is decided, when accepted.
    pub inside_method: Option<super::InsideMethod>,
    /// What was repaired on the way in, and what the winding number makes
    /// acceptable (shells, holes, non-manifold edges).
    pub repairs: Vec<super::Repair>,
    /// Why the mesh is refused, when it is.
    pub refusal: Option<String>,
}

impl CheckReport {
    /// The defect of the given kind, if present.
    pub fn defect(&self, kind: DefectKind) -> Option<&Defect> {
        self.defects.iter().find(|d| d.kind == kind)
    }

    /// True when the only defect is inward orientation, which
    /// `--fix-orientation` may repair.
    pub fn only_inward(&self) -> bool {
        self.defects.len() == 1 && self.defects[0].kind == DefectKind::InwardOrientation
    }
}

/// Counts and the first instance of one defect kind while scanning.
struct Tally {
    kind: DefectKind,
    count: usize,
    first: Option<(Location, String)>,
}

impl Tally {
    fn new(kind: DefectKind) -> Self {
        Tally {
            kind,
            count: 0,
            first: None,
        }
    }

    fn hit(&mut self, at: impl FnOnce() -> (Location, String)) {
        if self.count == 0 {
            self.first = Some(at());
        }
        self.count += 1;
    }

    fn into_defect(self) -> Option<Defect> {
        let (first, message) = self.first?;
        Some(Defect {
            kind: self.kind,
            count: self.count,
            first,
            message,
        })
    }
}

/// One directed use of an undirected edge by a triangle.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct HalfEdge {
    /// `min << 32 | max` of the endpoints.
    key: u64,
    tri: u32,
    /// The triangle traverses the edge from the smaller to the larger index.
    forward: bool,
}

impl HalfEdge {
    fn endpoints(self) -> (u32, u32) {
        ((self.key >> 32) as u32, self.key as u32)
    }
}

/// Every half-edge, sorted so that the uses of one edge are adjacent (and in
/// triangle order, for deterministic reports).
fn sorted_half_edges(tris: &[[u32; 3]]) -> Vec<HalfEdge> {
    let mut hes = Vec::with_capacity(tris.len() * 3);
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if a == b {
                continue; // a repeated vertex is its own defect, not an edge
            }
            let (lo, hi) = if a < b { (a, b) } else { (b, a) };
            hes.push(HalfEdge {
                key: (u64::from(lo) << 32) | u64::from(hi),
                tri: t as u32,
                forward: a < b,
            });
        }
    }
    hes.sort_unstable();
    hes
}

/// Groups of half-edges with the same undirected edge.
fn edge_groups(hes: &[HalfEdge]) -> impl Iterator<Item = &[HalfEdge]> {
    hes.chunk_by(|a, b| a.key == b.key)
}

/// A minimal union-find over `0..n`, with path halving.
struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n as u32).collect(),
        }
    }

    fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let g = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = g;
            x = g;
        }
        x
    }

    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            // The smaller root wins, so the structure does not depend on call order.
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi as usize] = lo;
        }
    }
}

/// For each vertex, the number of fans (classes of corners joined across
/// manifold edges) around it; 1 for a manifold vertex, 0 for an unused one.
fn count_fans(tris: &[[u32; 3]], corners: &mut UnionFind, n_vertices: usize) -> Vec<u32> {
    let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(tris.len() * 3);
    for (t, tri) in tris.iter().enumerate() {
        for (k, &v) in tri.iter().enumerate() {
            pairs.push((v, corners.find((t * 3 + k) as u32)));
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    let mut fans = vec![0u32; n_vertices];
    for (v, _) in pairs {
        fans[v as usize] += 1;
    }
    fans
}

/// Size measures of a mesh that do not depend on its topology.
struct Measures {
    bbox_min: Point3,
    bbox_max: Point3,
    longest_edge: f64,
    surface_area: f64,
    volume: f64,
}

fn measures(mesh: &TriMesh) -> Measures {
    let (mut lo, mut hi) = crate::geom::bounding_box(&mesh.positions);
    if mesh.positions.is_empty() {
        lo = [0.0; 3];
        hi = [0.0; 3];
    }
    // Volume relative to the box centre: the terms stay small, so large
    // coordinates far from the origin do not cancel catastrophically.
    let o = [
        (lo[0] + hi[0]) / 2.0,
        (lo[1] + hi[1]) / 2.0,
        (lo[2] + hi[2]) / 2.0,
    ];
    let (mut longest2, mut area, mut vol6) = (0.0f64, 0.0f64, 0.0f64);
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        longest2 = longest2
            .max(geom::dist2(a, b))
            .max(geom::dist2(b, c))
            .max(geom::dist2(c, a));
        let n = geom::cross(geom::sub(b, a), geom::sub(c, a));
        area += geom::norm(n) / 2.0;
        vol6 += geom::dot(
            geom::sub(a, o),
            geom::cross(geom::sub(b, o), geom::sub(c, o)),
        );
    }
    Measures {
        bbox_min: lo,
        bbox_max: hi,
        longest_edge: longest2.sqrt(),
        surface_area: area,
        volume: vol6 / 6.0,
    }
}

fn fmt_point(p: Point3) -> String {
    format!("({}, {}, {})", p[0], p[1], p[2])
}

/// Checks the paper's preconditions with the default tolerances.
///
/// ```
/// use ballcover::mesh::{validate, TriMesh};
/// let tet = TriMesh::from_parts(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///     vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
///     "tetrahedron",
/// );
/// let report = validate(&tet);
/// assert!(report.valid, "{:?}", report.defects);
/// assert_eq!(report.genus, Some(0));
/// assert!((report.volume - 1.0 / 6.0).abs() < 1e-12);
/// ```
pub fn validate(mesh: &TriMesh) -> CheckReport {
    validate_with(mesh, &Tolerances::default())
}

/// Checks the paper's preconditions with the given tolerances.
pub fn validate_with(mesh: &TriMesh, tol: &Tolerances) -> CheckReport {
    let tris = &mesh.triangles;
    let pos = &mesh.positions;
    let m = measures(mesh);
    let bbox_longest_edge = (0..3)
        .map(|k| m.bbox_max[k] - m.bbox_min[k])
        .fold(0.0, f64::max);

    let mut no_faces = Tally::new(DefectKind::NoFaces);
    if tris.is_empty() {
        no_faces.hit(|| {
            let msg = format!(
                "the file has no faces ({} vertex records, {} face records)",
                mesh.provenance.stored_vertices, mesh.provenance.stored_faces
            );
            (Location::Mesh, msg)
        });
    }

    let mut non_finite = Tally::new(DefectKind::NonFiniteCoordinate);
    for (v, p) in pos.iter().enumerate() {
        if !p.iter().all(|c| c.is_finite()) {
            non_finite.hit(|| {
                (
                    mesh.vertex_location(v),
                    format!("vertex {v} has coordinates {}", fmt_point(*p)),
                )
            });
        }
    }

    let mut repeated = Tally::new(DefectKind::RepeatedVertex);
    let mut zero_area = Tally::new(DefectKind::ZeroArea);
    for (t, &[a, b, c]) in tris.iter().enumerate() {
        if a == b || b == c || c == a {
            repeated.hit(|| {
                (
                    mesh.triangle_location(t),
                    format!("triangle {t} has vertices {a}, {b}, {c}"),
                )
            });
        } else if predicates::collinear(pos[a as usize], pos[b as usize], pos[c as usize]) {
            zero_area.hit(|| {
                (
                    mesh.triangle_location(t),
                    format!("triangle {t} (vertices {a}, {b}, {c}) has collinear corners"),
                )
            });
        }
    }

    let mut duplicate = Tally::new(DefectKind::DuplicateFace);
    let mut keyed: Vec<([u32; 3], u32)> = tris
        .iter()
        .enumerate()
        .map(|(t, tri)| {
            let mut k = *tri;
            k.sort_unstable();
            (k, t as u32)
        })
        .collect();
    keyed.sort_unstable();
    for w in keyed.windows(2) {
        if w[0].0 == w[1].0 && w[0].0[0] != w[0].0[1] && w[0].0[1] != w[0].0[2] {
            let (t0, t1) = (w[0].1 as usize, w[1].1 as usize);
            duplicate.hit(|| {
                (
                    mesh.triangle_location(t1),
                    format!(
                        "{} has the same vertices as {}",
                        mesh.triangle_location(t1),
                        mesh.triangle_location(t0)
                    ),
                )
            });
        }
    }

    let hes = sorted_half_edges(tris);
    let mut boundary = Tally::new(DefectKind::BoundaryEdge);
    let mut non_manifold_edge = Tally::new(DefectKind::NonManifoldEdge);
    let mut winding = Tally::new(DefectKind::InconsistentWinding);
    let mut edges = 0usize;
    let mut on_nonmanifold_edge = vec![false; pos.len()];
    // Corner (t, k) is the k-th corner of triangle t; corners of one vertex
    // are joined across each manifold edge at that vertex, so a vertex whose
    // corners fall into more than one class has more than one fan.
    let mut corners = UnionFind::new(tris.len() * 3);
    let corner = |t: u32, v: u32| -> u32 {
        let k = tris[t as usize]
            .iter()
            .position(|&x| x == v)
            .expect("edge endpoint is a corner");
        t * 3 + k as u32
    };
    for group in edge_groups(&hes) {
        edges += 1;
        let (a, b) = group[0].endpoints();
        match group.len() {
            1 => boundary.hit(|| {
                let t = group[0].tri as usize;
                (
                    mesh.edge_location(a, b),
                    format!(
                        "edge {a}-{b} of {} has no second face",
                        mesh.triangle_location(t)
                    ),
                )
            }),
            2 => {
                let (h0, h1) = (group[0], group[1]);
                if h0.forward == h1.forward {
                    winding.hit(|| {
                        (
                            mesh.edge_location(a, b),
                            format!(
                                "edge {a}-{b} is traversed in the same direction by {} and {}",
                                mesh.triangle_location(h0.tri as usize),
                                mesh.triangle_location(h1.tri as usize)
                            ),
                        )
                    });
                }
                corners.union(corner(h0.tri, a), corner(h1.tri, a));
                corners.union(corner(h0.tri, b), corner(h1.tri, b));
            }
            n => {
                on_nonmanifold_edge[a as usize] = true;
                on_nonmanifold_edge[b as usize] = true;
                non_manifold_edge.hit(|| {
                    let faces: Vec<String> = group.iter().map(|h| h.tri.to_string()).collect();
                    (
                        mesh.edge_location(a, b),
                        format!(
                            "edge {a}-{b} has {n} faces (triangles {})",
                            faces.join(", ")
                        ),
                    )
                });
            }
        }
    }

    let mut pinched = Tally::new(DefectKind::NonManifoldVertex);
    let fan_count = count_fans(tris, &mut corners, pos.len());
    for v in 0..pos.len() {
        if fan_count[v] > 1 && !on_nonmanifold_edge[v] {
            pinched.hit(|| {
                (
                    mesh.vertex_location(v),
                    format!(
                        "the triangles around vertex {v} form {} separate fans",
                        fan_count[v]
                    ),
                )
            });
        }
    }

    let mut vertices_uf = UnionFind::new(pos.len());
    for tri in tris {
        vertices_uf.union(tri[0], tri[1]);
        vertices_uf.union(tri[1], tri[2]);
    }
    let shell_of: Vec<u32> = (0..pos.len() as u32).map(|v| vertices_uf.find(v)).collect();
    let mut used = vec![false; pos.len()];
    for &v in tris.iter().flatten() {
        used[v as usize] = true;
    }
    let shells = (0..pos.len())
        .filter(|&v| used[v] && shell_of[v] as usize == v)
        .count();
    let mut multiple_shells = Tally::new(DefectKind::MultipleShells);
    if shells > 1 {
        multiple_shells.hit(|| {
            let first = used.iter().position(|&u| u).expect("a used vertex");
            let second = (0..pos.len())
                .find(|&v| used[v] && shell_of[v] != shell_of[first])
                .expect("two shells");
            let msg = format!(
                "the mesh has {shells} separate shells; vertex {second} is not connected to \
                 vertex {first} (the paper's method needs one connected surface; by default ballcover takes the union by the winding number)"
            );
            (mesh.vertex_location(second), msg)
        });
    }

    let closed = !tris.is_empty() && boundary.count == 0 && non_manifold_edge.count == 0;
    // A mesh without faces is no surface at all, so not a manifold one.
    let manifold = !tris.is_empty() && non_manifold_edge.count == 0 && pinched.count == 0;
    let consistent = winding.count == 0;
    let mut inward = Tally::new(DefectKind::InwardOrientation);
    let mut zero_volume = Tally::new(DefectKind::ZeroVolume);
    let judge_orientation = closed && consistent && non_finite.count == 0;
    if judge_orientation {
        let scale = bbox_longest_edge.powi(3);
        if m.volume.abs() <= tol.zero_volume_relative * scale {
            zero_volume.hit(|| {
                (
                    Location::Mesh,
                    format!(
                        "the closed surface encloses volume {} (box edge {bbox_longest_edge})",
                        m.volume
                    ),
                )
            });
        } else if m.volume < 0.0 {
            inward.hit(|| {
                (
                    Location::Mesh,
                    format!("signed volume is {} < 0: every triangle faces inward (pass --fix-orientation to flip them)", m.volume),
                )
            });
        }
    }
    let oriented = judge_orientation && m.volume > 0.0 && zero_volume.count == 0;

    let euler = pos.len() as i64 - edges as i64 + tris.len() as i64;
    let genus =
        (closed && manifold && shells == 1 && (2 - euler) % 2 == 0).then_some((2 - euler) / 2);

    let defects: Vec<Defect> = [
        no_faces,
        non_finite,
        repeated,
        zero_area,
        duplicate,
        boundary,
        non_manifold_edge,
        pinched,
        winding,
        inward,
        zero_volume,
        multiple_shells,
    ]
    .into_iter()
    .filter_map(Tally::into_defect)
    .collect();

    CheckReport {
        source: mesh.provenance.source.clone(),
        stored_vertices: mesh.provenance.stored_vertices,
        stored_faces: mesh.provenance.stored_faces,
        merged_vertices: mesh.provenance.merged_vertices,
        snapped_coordinates: mesh.provenance.snapped_coordinates,
        vertices: pos.len(),
        triangles: tris.len(),
        edges,
        bbox_min: m.bbox_min,
        bbox_max: m.bbox_max,
        bbox_longest_edge,
        longest_edge: m.longest_edge,
        surface_area: m.surface_area,
        volume: m.volume,
        genus,
        shells,
        closed,
        manifold,
        oriented,
        orientation_fixed: false,
        valid: defects.is_empty(),
        self_intersecting_triangles: None,
        defects,
        accepted: false,
        inside_method: None,
        repairs: Vec::new(),
        refusal: None,
    }
}
