//! Stage 1: the input mesh. Reading the supported file formats into a
//! welded [`TriMesh`] ([`read`]), and checking the paper's preconditions
//! with every defect located ([`validate()`]).

mod intersect;
mod merge;
pub mod read;
pub mod repair;
pub mod validate;

use crate::geom::Point3;
use std::fmt;

pub use intersect::self_intersecting_triangles;
pub use merge::{merge_close_vertices, snap_tiny_coordinates, weld_identical};
pub use read::{read_arrays, read_bytes, read_path, At, MeshFormat, ReadError};
pub use repair::{InsideMethod, Repair, RepairKind};
pub use validate::{validate, validate_with, CheckReport, Defect, DefectKind};

use crate::settings::{InsideChoice, Settings};

/// A triangle mesh after reading: welded positions (no two equal, every one
/// referenced by a triangle) and triangles as indices into `positions`,
/// in the winding order of the file.
#[derive(Clone, Debug, Default)]
pub struct TriMesh {
    /// Distinct vertex positions, in order of first appearance in the file.
    pub positions: Vec<Point3>,
    /// Triangles, as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// Where each vertex and triangle came from in the file, for messages.
    pub provenance: Provenance,
}

/// Where the parts of a [`TriMesh`] came from in its source file, so that
/// defects can be reported as a user can find them.
#[derive(Clone, Debug, Default)]
pub struct Provenance {
    /// Display name of the source (a path, or `<stdin>`).
    pub source: String,
    /// Format the file was read as.
    pub format: Option<MeshFormat>,
    /// Number of vertex records stored in the file (before welding).
    pub stored_vertices: usize,
    /// Number of face records stored in the file (before triangulation).
    pub stored_faces: usize,
    /// For each welded vertex, the 0-based index of its first vertex record.
    pub vertex_record: Vec<u32>,
    /// For each triangle, the 0-based index of the face record it came from.
    pub triangle_face: Vec<u32>,
    /// For text formats, the 1-based line of each face record (indexed by
    /// face record); empty for binary formats.
    pub face_line: Vec<u32>,
    /// Vertices merged into an earlier one by [`merge_close_vertices`].
    pub merged_vertices: usize,
    /// Coordinates set to zero by [`snap_tiny_coordinates`].
    pub snapped_coordinates: usize,
}

impl TriMesh {
    /// Builds a mesh from positions and triangles that are already welded,
    /// with a trivial provenance (record `i` is vertex `i`, face `i` is
    /// triangle `i`). Used for meshes generated in code.
    ///
    /// ```
    /// use ballcover::mesh::TriMesh;
    /// let m = TriMesh::from_parts(
    ///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    ///     vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    ///     "tetrahedron",
    /// );
    /// assert_eq!(m.triangles.len(), 4);
    /// ```
    pub fn from_parts(positions: Vec<Point3>, triangles: Vec<[u32; 3]>, source: &str) -> Self {
        let provenance = Provenance {
            source: source.to_string(),
            format: None,
            stored_vertices: positions.len(),
            stored_faces: triangles.len(),
            vertex_record: (0..positions.len() as u32).collect(),
            triangle_face: (0..triangles.len() as u32).collect(),
            face_line: Vec::new(),
            merged_vertices: 0,
            snapped_coordinates: 0,
        };
        TriMesh {
            positions,
            triangles,
            provenance,
        }
    }

    /// The mesh as OFF text (positions printed so that they read back
    /// bit for bit), for handing a generated or refined mesh to the CLI.
    ///
    /// ```
    /// let c = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
    /// assert!(c.to_off().starts_with("OFF\n8 12 0\n"));
    /// ```
    pub fn to_off(&self) -> String {
        let mut s = format!("OFF\n{} {} 0\n", self.positions.len(), self.triangles.len());
        for p in &self.positions {
            s += &format!("{:?} {:?} {:?}\n", p[0], p[1], p[2]);
        }
        for t in &self.triangles {
            s += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
        }
        s
    }

    /// Reverses the winding of every triangle (turns an inward-oriented
    /// surface outward).
    pub fn flip_orientation(&mut self) {
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
    }

    /// Where triangle `t` came from, as a user-facing location.
    pub fn triangle_location(&self, t: usize) -> Location {
        let face = self.provenance.triangle_face.get(t).copied();
        let line = face.and_then(|f| self.provenance.face_line.get(f as usize).copied());
        Location::Face {
            triangle: t,
            face: face.map(|f| f as usize),
            line: line.map(|l| l as usize),
        }
    }

    /// Where vertex `v` came from, as a user-facing location.
    pub fn vertex_location(&self, v: usize) -> Location {
        Location::Vertex {
            vertex: v,
            record: self.provenance.vertex_record.get(v).map(|&r| r as usize),
            position: self.positions[v],
        }
    }

    /// Where the edge `a-b` is, as a user-facing location.
    pub fn edge_location(&self, a: u32, b: u32) -> Location {
        Location::Edge {
            a: a as usize,
            b: b as usize,
            a_position: self.positions[a as usize],
            b_position: self.positions[b as usize],
        }
    }
}

/// A place in a mesh file that a message refers to.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Location {
    /// A triangle: its index after reading, the face record it came from
    /// (0-based), and the line of that record in a text file (1-based).
    Face {
        /// Triangle index in the welded mesh (0-based).
        triangle: usize,
        /// Face record in the file (0-based).
        face: Option<usize>,
        /// Line in a text file (1-based).
        line: Option<usize>,
    },
    /// A vertex: its index after welding, its first record in the file
    /// (0-based), and its position.
    Vertex {
        /// Vertex index in the welded mesh (0-based).
        vertex: usize,
        /// First vertex record in the file (0-based).
        record: Option<usize>,
        /// Position of the vertex.
        position: Point3,
    },
    /// An edge between two welded vertices, with their positions.
    Edge {
        /// First endpoint (welded index).
        a: usize,
        /// Second endpoint (welded index).
        b: usize,
        /// Position of `a`.
        a_position: Point3,
        /// Position of `b`.
        b_position: Point3,
    },
    /// The mesh as a whole.
    Mesh,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Face {
                triangle,
                face,
                line,
            } => {
                write!(f, "triangle {triangle}")?;
                if let Some(face) = face {
                    write!(f, " (face record {face}")?;
                    if let Some(line) = line {
                        write!(f, ", line {line}")?;
                    }
                    write!(f, ")")?;
                }
                Ok(())
            }
            Location::Vertex {
                vertex,
                record,
                position,
            } => {
                write!(
                    f,
                    "vertex {vertex} at ({}, {}, {})",
                    position[0], position[1], position[2]
                )?;
                if let Some(r) = record {
                    write!(f, " (vertex record {r})")?;
                }
                Ok(())
            }
            Location::Edge {
                a,
                b,
                a_position: p,
                b_position: q,
            } => write!(
                f,
                "edge {a}-{b} from ({}, {}, {}) to ({}, {}, {})",
                p[0], p[1], p[2], q[0], q[1], q[2]
            ),
            Location::Mesh => write!(f, "the whole mesh"),
        }
    }
}

/// Reads a mesh file and merges close vertices as `settings` say: the way
/// every command loads its input.
pub fn load(
    path: &std::path::Path,
    format: Option<MeshFormat>,
    settings: &Settings,
) -> Result<TriMesh, ReadError> {
    let mut mesh = read_path(path, format, &settings.limits)?;
    clean(&mut mesh, settings);
    Ok(mesh)
}

/// As [`load`], from bytes already in memory (standard input).
pub fn load_bytes(
    bytes: &[u8],
    format: MeshFormat,
    source_name: &str,
    settings: &Settings,
) -> Result<TriMesh, ReadError> {
    let mut mesh = read_bytes(bytes, format, source_name, &settings.limits)?;
    clean(&mut mesh, settings);
    Ok(mesh)
}

/// As [`load`], from vertex and face arrays in memory ([`read_arrays`]):
/// the Python package's way in, so that a mesh handed over as arrays gets
/// the same scaling, snapping and merging as the same mesh read from a file
/// (and so the same balls).
pub fn load_arrays(
    positions: &[Point3],
    faces: &[[i64; 3]],
    source_name: &str,
    settings: &Settings,
) -> Result<TriMesh, ReadError> {
    let mut mesh = read_arrays(positions, faces, source_name, &settings.limits)?;
    clean(&mut mesh, settings);
    Ok(mesh)
}

/// The repairs every loaded mesh gets, each counted in its provenance.
fn clean(mesh: &mut TriMesh, settings: &Settings) {
    if settings.scale != 1.0 {
        for p in &mut mesh.positions {
            for c in p.iter_mut() {
                *c *= settings.scale;
            }
        }
    }
    snap_tiny_coordinates(mesh, settings.tolerances.snap_relative);
    merge_close_vertices(mesh, settings.tolerances.merge_relative);
}

/// A mesh ballcover accepts: the input of every later stage, with how its
/// inside is decided. The only way to get one is [`ValidMesh::new`], which
/// validates and repairs.
#[derive(Clone, Debug)]
pub struct ValidMesh {
    mesh: TriMesh,
    report: CheckReport,
    /// The method chosen from the mesh's topology; [`ValidMesh::inside`]
    /// turns it to the winding number when `crossings_decide` and the shell
    /// crosses itself.
    inside: InsideMethod,
    /// The exact path was chosen by `--inside auto`, not asked for: a shell
    /// that crosses itself then takes the winding number instead (the ray
    /// shooting assumes the surface bounds a solid; the winding number is
    /// defined across crossings).
    crossings_decide: bool,
    /// Found on first use: `check` does not need them, the labels do (the
    /// exact path searches for them beside Delaunay, so deciding on them
    /// costs no extra time there).
    self_intersections: std::sync::OnceLock<Vec<u32>>,
    /// For a sampled mesh (`sample`): the mesh it refines, which bounds the
    /// same solid with far fewer triangles; its winding number is the
    /// refined one's, and much cheaper where the surface has boundary
    /// (the caps over the holes follow the boundary's vertices).
    solid: Option<std::sync::Arc<TriMesh>>,
}

/// A mesh ballcover refuses, with the full report.
#[derive(Clone, Debug, thiserror::Error)]
#[error("{}", describe_invalid(.report))]
pub struct InvalidMesh {
    /// The check report, with every defect and the reason for refusing.
    pub report: Box<CheckReport>,
}

fn describe_invalid(report: &CheckReport) -> String {
    let mut s = format!(
        "{}: {}",
        report.source,
        report
            .refusal
            .as_deref()
            .unwrap_or("the mesh does not meet ballcover's preconditions")
    );
    for d in &report.defects {
        s.push_str(&format!("\n  {}: {}", d.kind, d.message));
        // A defect of the whole mesh (no faces, zero volume) has no place
        // to point to.
        if d.first != Location::Mesh {
            s.push_str(&format!(" (first at {})", d.first));
        }
    }
    s
}

impl ValidMesh {
    /// Validates `mesh` and, where `settings.inside` allows, repairs it.
    ///
    /// - A valid single closed manifold takes the paper's exact path
    ///   ([`InsideMethod::Exact`]) unless `settings.inside` is `Winding`.
    /// - An inward one is flipped first: always with `--fix-orientation`,
    ///   and as a reported repair under `Auto`; `Exact` refuses it without
    ///   the flag (as before `--inside` existed).
    /// - Any other mesh, under `Auto` or `Winding`, gets the repairs of
    ///   [`repair::repair_for_winding`]; if the result is a valid closed
    ///   manifold it takes the exact path under `Auto`, else the winding
    ///   number's ([`InsideMethod::Winding`]).
    /// - Under `Auto`, an exact-path shell that crosses itself takes the
    ///   winding number too; that is found later (see [`ValidMesh::inside`]). Refused: no faces, non-finite
    ///   coordinates, no face with an area, all vertices in one plane.
    ///
    /// ```
    /// use ballcover::{mesh::{InsideMethod, ValidMesh}, shapes, Settings};
    /// let mut cube = shapes::cuboid([0.0; 3], [1.0; 3]);
    /// cube.flip_orientation();
    /// let exact = Settings { inside: ballcover::settings::InsideChoice::Exact, ..Settings::default() };
    /// assert!(ValidMesh::new(cube.clone(), &exact).is_err());
    /// let fixed = Settings { fix_orientation: true, ..exact };
    /// let v = ValidMesh::new(cube.clone(), &fixed).unwrap();
    /// assert!(v.report().orientation_fixed && v.report().volume > 0.0);
    /// // By default the flip is a reported repair.
    /// let v = ValidMesh::new(cube, &Settings::default()).unwrap();
    /// assert_eq!((v.inside(), v.report().repairs.len()), (InsideMethod::Exact, 1));
    /// ```
    pub fn new(mut mesh: TriMesh, settings: &Settings) -> Result<ValidMesh, InvalidMesh> {
        let tol = &settings.tolerances;
        let mut report = validate_with(&mesh, tol);
        let choice = settings.inside;
        let accept = |mesh: TriMesh, mut report: CheckReport, inside: InsideMethod| {
            report.accepted = true;
            report.inside_method = Some(inside);
            report.refusal = None;
            Ok(ValidMesh {
                mesh,
                report,
                inside,
                crossings_decide: inside == InsideMethod::Exact && choice == InsideChoice::Auto,
                self_intersections: std::sync::OnceLock::new(),
                solid: None,
            })
        };
        let exact_or_winding = if choice == InsideChoice::Winding {
            InsideMethod::Winding
        } else {
            InsideMethod::Exact
        };
        if report.valid {
            return accept(mesh, report, exact_or_winding);
        }
        if report.only_inward() && (settings.fix_orientation || choice != InsideChoice::Exact) {
            mesh.flip_orientation();
            let mut fixed = validate_with(&mesh, tol);
            fixed.orientation_fixed = true;
            let flipped_valid = fixed.valid;
            if !settings.fix_orientation {
                // Not asked for: the file's defect stays on the record.
                fixed.valid = false;
                fixed.defects = report.defects.clone();
                fixed.repairs.push(Repair {
                    kind: RepairKind::InwardFlipped,
                    count: mesh.triangles.len(),
                    message: "the closed surface faced inward: every face flipped".to_string(),
                });
            }
            if flipped_valid {
                return accept(mesh, fixed, exact_or_winding);
            }
            report = fixed;
        }
        let refuse = |mut report: CheckReport, why: String| {
            report.accepted = false;
            report.inside_method = None;
            report.refusal = Some(why);
            Err(InvalidMesh {
                report: Box::new(report),
            })
        };
        if choice == InsideChoice::Exact {
            let why = "the mesh is not one closed, manifold, outward shell, as `--inside exact` \
                       needs (`--inside auto` takes it by the winding number)"
                .to_string();
            return refuse(report, why);
        }
        for kind in [DefectKind::NoFaces, DefectKind::NonFiniteCoordinate] {
            if let Some(d) = report.defect(kind) {
                let why = format!("{}: {}", kind, d.message);
                return refuse(report, why);
            }
        }
        let (repaired, repairs) =
            match repair::repair_for_winding(&mesh, settings.tolerances.winding_level) {
                Ok(r) => r,
                Err(e) => return refuse(report, format!("no solid to cover: {e}")),
            };
        // The file's defects and flags, the repaired mesh's measures (the
        // ones the later stages use).
        let fixed = validate_with(&repaired, tol);
        let now_valid = fixed.valid;
        let mut r = report;
        r.vertices = fixed.vertices;
        r.triangles = fixed.triangles;
        r.edges = fixed.edges;
        r.bbox_min = fixed.bbox_min;
        r.bbox_max = fixed.bbox_max;
        r.bbox_longest_edge = fixed.bbox_longest_edge;
        r.longest_edge = fixed.longest_edge;
        r.surface_area = fixed.surface_area;
        r.volume = fixed.volume;
        r.repairs.extend(repairs);
        let inside = if now_valid && choice == InsideChoice::Auto {
            InsideMethod::Exact
        } else {
            InsideMethod::Winding
        };
        accept(repaired, r, inside)
    }

    /// How this mesh's inside is decided. Under `--inside auto`, a closed
    /// manifold shell that crosses itself takes the winding number: the
    /// first call then runs the self-intersection search (see
    /// [`self_intersections`](Self::self_intersections)).
    ///
    /// ```
    /// use ballcover::{mesh::{InsideMethod, ValidMesh}, shapes, Settings};
    /// let cube = shapes::cuboid([0.0; 3], [1.0; 3]);
    /// let v = ValidMesh::new(cube.clone(), &Settings::default()).unwrap();
    /// assert_eq!(v.inside(), InsideMethod::Exact);
    /// // The corner (1, 1, 1) pushed through the face x = 0: still one
    /// // closed manifold shell, but one that passes through itself.
    /// let mut folded = cube;
    /// folded.positions[7] = [-0.5, 0.6, 0.7];
    /// let v = ValidMesh::new(folded, &Settings::default()).unwrap();
    /// assert_eq!(v.report().inside_method, Some(InsideMethod::Exact));
    /// assert_eq!(v.inside(), InsideMethod::Winding);
    /// assert!(v.final_report(false).self_intersecting_triangles.unwrap() > 0);
    /// ```
    pub fn inside(&self) -> InsideMethod {
        if self.crossings_decide && !self.self_intersections().is_empty() {
            return InsideMethod::Winding;
        }
        self.inside
    }

    /// The method chosen before the self-intersection search: what
    /// [`inside`](Self::inside) returns unless
    /// `--inside auto` chose the exact path and the mesh crosses itself. Lets a stage start the search beside other work.
    pub(crate) fn inside_before_crossings(&self) -> InsideMethod {
        self.inside
    }

    /// The check report with the final inside method (which may run the
    /// self-intersection search, see [`inside`](Self::inside)) and, when
    /// `count_crossings` or the crossings decided the method, the number of
    /// self-intersecting triangles.
    pub fn final_report(&self, count_crossings: bool) -> CheckReport {
        let mut r = self.report.clone();
        let inside = self.inside();
        r.inside_method = Some(inside);
        if count_crossings || inside != self.inside {
            r.self_intersecting_triangles = Some(self.self_intersections().len());
        }
        r
    }

    /// The mesh.
    pub fn mesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// The triangles whose winding number decides inside: the mesh itself,
    /// or for a sampled mesh the one it refines (the same surface, so the
    /// same solid, with fewer triangles).
    pub fn solid_mesh(&self) -> &TriMesh {
        self.solid.as_deref().unwrap_or(&self.mesh)
    }

    /// Marks `self` as a refinement of `coarse` (the same surface, more
    /// vertices): inside is then decided on `coarse`'s triangles.
    pub(crate) fn refining(mut self, coarse: &ValidMesh) -> ValidMesh {
        self.solid = Some(
            coarse
                .solid
                .clone()
                .unwrap_or_else(|| std::sync::Arc::new(coarse.mesh.clone())),
        );
        self
    }

    /// The check report (of the file: its defects, and the repairs made).
    /// Its `inside_method` is the choice before the self-intersection
    /// search; [`final_report`](Self::final_report) has the final one.
    pub fn report(&self) -> &CheckReport {
        &self.report
    }

    /// The triangles that cross another triangle, sorted (usually none);
    /// computed on the first call.
    pub fn self_intersections(&self) -> &[u32] {
        self.self_intersections
            .get_or_init(|| self_intersecting_triangles(&self.mesh))
    }
}
