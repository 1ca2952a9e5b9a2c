//! The readers' shared back end: vertex records and polygon faces in,
//! a welded, triangulated [`TriMesh`] out.

use super::{triangulate, At, Ctx, MeshFormat, ReadError};
use crate::geom::Point3;
use crate::mesh::{Provenance, TriMesh};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// What a reader produces: the file's records, before welding.
#[derive(Debug, Default)]
pub(crate) struct Raw {
    /// Vertex records, in file order.
    pub positions: Vec<[f64; 3]>,
    /// Vertex indices of all faces (0-based record numbers), concatenated.
    pub indices: Vec<u32>,
    /// Start of each face in `indices`.
    pub face_start: Vec<usize>,
    /// Where each face is: a 1-based line for text, a byte offset for binary.
    pub face_at: Vec<u64>,
    /// Whether `face_at` holds lines (text) or byte offsets (binary).
    pub text: bool,
    /// The first valid index as written in the file (1 for OBJ, else 0),
    /// for messages.
    pub index_base: i64,
}

impl Raw {
    pub fn new(text: bool) -> Self {
        Raw {
            text,
            ..Raw::default()
        }
    }

    /// Where face `f` is.
    pub fn at(&self, f: usize) -> At {
        if self.text {
            At::Line(self.face_at[f])
        } else {
            At::Offset(self.face_at[f])
        }
    }

    /// Starts a face at `at` (a line or byte offset).
    #[inline]
    pub fn begin_face(&mut self, at: u64) {
        self.face_start.push(self.indices.len());
        self.face_at.push(at);
    }

    /// Number of vertices of the face begun last.
    #[inline]
    pub fn current_face_len(&self) -> usize {
        self.indices.len() - self.face_start.last().copied().unwrap_or(0)
    }

    fn face(&self, f: usize) -> &[u32] {
        let end = self
            .face_start
            .get(f + 1)
            .copied()
            .unwrap_or(self.indices.len());
        &self.indices[self.face_start[f]..end]
    }
}

/// A small deterministic hasher for position keys (FxHash-style); the maps
/// it serves are used for lookup only, never iterated.
#[derive(Default)]
pub(crate) struct KeyHasher(u64);

impl Hasher for KeyHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut b = [0u8; 8];
            b[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(b));
        }
    }

    #[inline]
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
}

/// `-0.0` becomes `0.0`; everything else (NaN and infinities included) is
/// kept as it is.
#[inline]
fn canonical(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x
    }
}

/// The weld key of a position: its coordinates' bits, `-0.0` as `0.0`.
/// Two positions weld exactly when their keys are equal.
pub(crate) fn weld_key(p: Point3) -> [u64; 3] {
    p.map(|c| canonical(c).to_bits())
}

/// Checks the indices, welds, triangulates and fills the provenance.
pub(crate) fn finish(
    raw: Raw,
    format: Option<MeshFormat>,
    ctx: &Ctx,
) -> Result<TriMesh, ReadError> {
    let n = raw.positions.len();
    // Indices: every reader stores 0-based record numbers; check the range here.
    if let Some(pos) = raw.indices.iter().position(|&i| i as usize >= n) {
        let f = raw.face_start.partition_point(|&s| s <= pos) - 1;
        let base = raw.index_base;
        let expected = if n == 0 {
            "no face before a vertex is defined".to_string()
        } else if base == 1 {
            format!("1..={n} (or -{n}..=-1 relative to the last vertex)")
        } else {
            format!("0..={}", n - 1)
        };
        return Err(ReadError::IndexOutOfRange {
            source_name: ctx.src(),
            at: raw.at(f),
            index: raw.indices[pos] as i64 + base,
            vertices: n as u64,
            expected,
        });
    }

    // Weld: group records by canonical bit pattern, groups numbered in order
    // of their first record.
    let mut map: HashMap<[u64; 3], u32, BuildHasherDefault<KeyHasher>> =
        HashMap::with_capacity_and_hasher(n, Default::default());
    let mut group = Vec::with_capacity(n);
    let mut first_record: Vec<u32> = Vec::new();
    for (r, p) in raw.positions.iter().enumerate() {
        let key = weld_key(*p);
        let next = first_record.len() as u32;
        let g = *map.entry(key).or_insert(next);
        if g == next {
            first_record.push(r as u32);
        }
        group.push(g);
    }
    drop(map);
    let mut used = vec![false; first_record.len()];
    for &i in &raw.indices {
        used[group[i as usize] as usize] = true;
    }
    let mut new_index = vec![u32::MAX; first_record.len()];
    let mut positions = Vec::new();
    let mut vertex_record = Vec::new();
    for (g, &r) in first_record.iter().enumerate() {
        if used[g] {
            new_index[g] = positions.len() as u32;
            let p = raw.positions[r as usize];
            positions.push([canonical(p[0]), canonical(p[1]), canonical(p[2])]);
            vertex_record.push(r);
        }
    }

    // Triangulate, face by face, in file order.
    let faces = raw.face_start.len();
    let mut triangles = Vec::with_capacity(raw.indices.len().saturating_sub(2 * faces));
    let mut triangle_face = Vec::with_capacity(triangles.capacity());
    let mut poly = Vec::new();
    let mut scratch = triangulate::Scratch::default();
    for f in 0..faces {
        poly.clear();
        poly.extend(
            raw.face(f)
                .iter()
                .map(|&i| new_index[group[i as usize] as usize]),
        );
        let before = triangles.len();
        if let Err(failure) =
            triangulate::triangulate(&poly, &positions, &mut triangles, &mut scratch)
        {
            let problem = match failure {
                triangulate::PolygonFailure::NotSimple => format!(
                    "polygon with {} vertices crosses itself: no ear can be cut",
                    poly.len()
                ),
                triangulate::PolygonFailure::TooComplex => format!(
                    "non-convex polygon with {} vertices is beyond the ear-clipping work budget",
                    poly.len()
                ),
            };
            return Err(ReadError::Malformed {
                source_name: ctx.src(),
                at: raw.at(f),
                problem,
                expected: "a simple polygon (triangulate it before loading)".to_string(),
            });
        }
        triangle_face.resize(triangles.len(), f as u32);
        debug_assert_eq!(triangles.len() - before, poly.len().saturating_sub(2));
    }

    let face_line = if raw.text {
        raw.face_at
            .iter()
            .map(|&l| l.min(u32::MAX as u64) as u32)
            .collect()
    } else {
        Vec::new()
    };
    Ok(TriMesh {
        positions,
        triangles,
        provenance: Provenance {
            source: ctx.src(),
            format,
            stored_vertices: n,
            stored_faces: faces,
            vertex_record,
            triangle_face,
            face_line,
            merged_vertices: 0,
            snapped_coordinates: 0,
        },
    })
}
