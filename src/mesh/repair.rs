//! Repairs that make any mesh with a non-empty solid acceptable: the
//! solid is where the generalized winding number is at least 1/2
//! ([`crate::solid`]), and these repairs only remove what changes nothing
//! (faces without area, repeated copies of a face) or turn shells that
//! face inward outward.
//!
//! Topology (which faces share an edge, how they traverse it) is decided
//! on indices; the only geometric decisions are exact (collinearity,
//! coplanarity) or a shell's orientation, from its signed volume and, for
//! a shell that faces inward, from the winding number of the others at
//! its first triangle (a cavity of another shell keeps its orientation).

use super::TriMesh;
use crate::geom::{self, predicates};
use crate::solid::{Side, WindingNumber};

/// How a mesh's inside is decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InsideMethod {
    /// The paper's ray shooting with exact predicates (a valid single
    /// closed manifold).
    Exact,
    /// The generalized winding number (any other mesh, or on request).
    Winding,
}

impl InsideMethod {
    /// The name used in JSON and messages.
    pub fn name(self) -> &'static str {
        match self {
            InsideMethod::Exact => "exact",
            InsideMethod::Winding => "winding",
        }
    }
}

/// The kinds of repair a mesh can get on its way in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RepairKind {
    /// A closed surface that faced inward was flipped.
    InwardFlipped,
    /// Faces with a repeated vertex or collinear corners were dropped (they
    /// have no area and change no winding number).
    DegenerateRemoved,
    /// Copies of a face with the same vertices and orientation were dropped.
    DuplicatesRemoved,
    /// Faces wound against their neighbours were turned to agree.
    FacesRewound,
    /// Shells that faced inward (winding number -1 inside) were flipped.
    ShellsFlipped,
    /// Several shells: the solid is their union.
    ShellsMerged,
    /// Boundary edges (holes) remain; the winding number closes them.
    HolesClosed,
    /// Edges with more than two faces remain; the winding number is
    /// defined across them.
    NonManifoldEdges,
}

/// One repair, how often, in a sentence.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Repair {
    /// What was done.
    pub kind: RepairKind,
    /// How many faces, shells or edges.
    pub count: usize,
    /// What was done, in a sentence.
    pub message: String,
}

/// Why a mesh has no solid to cover.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Refusal {
    /// No face has an area.
    #[error("no face has an area (every face has a repeated vertex or collinear corners)")]
    NoArea,
    /// Every vertex lies in one plane.
    #[error("all {0} vertices lie in one plane: a flat sheet bounds no solid")]
    Flat(usize),
}

/// Keeps the triangles marked in `keep` and the vertices they use, in
/// order, with the provenance that locates them in the file.
pub fn retain_triangles(mesh: &TriMesh, keep: &[bool]) -> TriMesh {
    // Vertices keep their order (and so their numbers, when all are used).
    let mut used = vec![false; mesh.positions.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if keep[t] {
            for &v in tri {
                used[v as usize] = true;
            }
        }
    }
    let mut new_index = vec![u32::MAX; mesh.positions.len()];
    let mut positions = Vec::new();
    let mut vertex_record = Vec::new();
    for v in (0..mesh.positions.len()).filter(|&v| used[v]) {
        new_index[v] = positions.len() as u32;
        positions.push(mesh.positions[v]);
        vertex_record.push(
            mesh.provenance
                .vertex_record
                .get(v)
                .copied()
                .unwrap_or(v as u32),
        );
    }
    let mut triangles = Vec::new();
    let mut triangle_face = Vec::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if !keep[t] {
            continue;
        }
        triangles.push(tri.map(|v| new_index[v as usize]));
        triangle_face.push(
            mesh.provenance
                .triangle_face
                .get(t)
                .copied()
                .unwrap_or(t as u32),
        );
    }
    let mut provenance = mesh.provenance.clone();
    provenance.vertex_record = vertex_record;
    provenance.triangle_face = triangle_face;
    TriMesh {
        positions,
        triangles,
        provenance,
    }
}

/// The repairs for the winding-number path: drops faces without area and
/// repeated copies, makes each shell's faces agree across its manifold
/// edges and face outward (unless it is a cavity of the others), and says
/// what remains (shells, holes, non-manifold edges).
pub fn repair_for_winding(mesh: &TriMesh, level: f64) -> Result<(TriMesh, Vec<Repair>), Refusal> {
    let mut repairs = Vec::new();
    let pos = &mesh.positions;
    let degenerate: Vec<bool> = mesh
        .triangles
        .iter()
        .map(|&[a, b, c]| {
            a == b
                || b == c
                || c == a
                || predicates::collinear(pos[a as usize], pos[b as usize], pos[c as usize])
        })
        .collect();
    let n_degenerate = degenerate.iter().filter(|&&d| d).count();
    if n_degenerate == mesh.triangles.len() {
        return Err(Refusal::NoArea);
    }
    if n_degenerate > 0 {
        repairs.push(Repair {
            kind: RepairKind::DegenerateRemoved,
            count: n_degenerate,
            message: format!(
                "{n_degenerate} faces without area (a repeated vertex or collinear corners) dropped"
            ),
        });
    }
    // Same vertices, same orientation: one rotation of the triple that
    // starts at its smallest index.
    let mut keyed: Vec<([u32; 3], u32)> = (0..mesh.triangles.len())
        .filter(|&t| !degenerate[t])
        .map(|t| {
            let tri = mesh.triangles[t];
            let k = (0..3).min_by_key(|&k| tri[k]).expect("three corners");
            ([tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]], t as u32)
        })
        .collect();
    keyed.sort_unstable();
    let mut keep: Vec<bool> = degenerate.iter().map(|&d| !d).collect();
    let mut duplicates = 0;
    for w in keyed.windows(2) {
        if w[0].0 == w[1].0 {
            keep[w[1].1 as usize] = false;
            duplicates += 1;
        }
    }
    if duplicates > 0 {
        repairs.push(Repair {
            kind: RepairKind::DuplicatesRemoved,
            count: duplicates,
            message: format!(
                "{duplicates} repeated copies of a face (same vertices, same orientation) dropped"
            ),
        });
    }
    let mut m = retain_triangles(mesh, &keep);
    if is_flat(&m.positions) {
        return Err(Refusal::Flat(m.positions.len()));
    }
    orient_shells(&mut m, level, &mut repairs);

    let shells = vertex_shells(&m);
    if shells > 1 {
        repairs.push(Repair {
            kind: RepairKind::ShellsMerged,
            count: shells,
            message: format!("{shells} shells: the solid is their union"),
        });
    }
    let (boundary, non_manifold) = edge_counts(&m.triangles);
    if boundary > 0 {
        repairs.push(Repair {
            kind: RepairKind::HolesClosed,
            count: boundary,
            message: format!("{boundary} boundary edges closed by the winding number"),
        });
    }
    if non_manifold > 0 {
        repairs.push(Repair {
            kind: RepairKind::NonManifoldEdges,
            count: non_manifold,
            message: format!(
                "{non_manifold} edges with more than two faces, across which the winding number is defined"
            ),
        });
    }
    Ok((m, repairs))
}

/// Every point in one plane (or fewer than four points), exactly.
fn is_flat(pos: &[geom::Point3]) -> bool {
    let Some(&a) = pos.first() else {
        return true;
    };
    let Some(&b) = pos.iter().find(|&&p| !predicates::same_point(p, a)) else {
        return true;
    };
    let Some(&c) = pos.iter().find(|&&p| !predicates::collinear(a, b, p)) else {
        return true;
    };
    pos.iter().all(|&d| predicates::orient3d(a, b, c, d) == 0.0)
}

/// Edges with one net use (holes, and edges where the winding flips) and
/// edges with more than two faces.
fn edge_counts(tris: &[[u32; 3]]) -> (usize, usize) {
    let mut uses: Vec<(u64, i32)> = Vec::with_capacity(tris.len() * 3);
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let (lo, hi, s) = if a < b { (a, b, 1) } else { (b, a, -1) };
            uses.push(((u64::from(lo) << 32) | u64::from(hi), s));
        }
    }
    uses.sort_unstable();
    let (mut boundary, mut non_manifold) = (0, 0);
    for g in uses.chunk_by(|x, y| x.0 == y.0) {
        if g.iter().map(|x| x.1).sum::<i32>() != 0 {
            boundary += 1;
        }
        if g.len() > 2 {
            non_manifold += 1;
        }
    }
    (boundary, non_manifold)
}

/// Shells connected through shared vertices.
fn vertex_shells(m: &TriMesh) -> usize {
    let mut parent: Vec<u32> = (0..m.positions.len() as u32).collect();
    fn find(p: &mut [u32], mut x: u32) -> u32 {
        while p[x as usize] != x {
            p[x as usize] = p[p[x as usize] as usize];
            x = p[x as usize];
        }
        x
    }
    for t in &m.triangles {
        for k in 1..3 {
            let (a, b) = (find(&mut parent, t[0]), find(&mut parent, t[k]));
            if a != b {
                parent[a.max(b) as usize] = a.min(b);
            }
        }
    }
    (0..m.positions.len() as u32)
        .filter(|&v| find(&mut parent, v) == v)
        .count()
}

/// Makes the faces of each edge-connected shell agree across its manifold
/// edges (keeping the orientation most of its faces had), then flips each
/// shell of negative volume that is not a cavity of the others.
fn orient_shells(m: &mut TriMesh, level: f64, repairs: &mut Vec<Repair>) {
    let n = m.triangles.len();
    // Manifold edges: (key, triangle, forward) in pairs.
    let mut hes: Vec<(u64, u32, bool)> = Vec::with_capacity(n * 3);
    for (t, tri) in m.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let (lo, hi) = (a.min(b), a.max(b));
            hes.push(((u64::from(lo) << 32) | u64::from(hi), t as u32, a < b));
        }
    }
    hes.sort_unstable();
    let mut adj: Vec<Vec<(u32, bool)>> = vec![Vec::new(); n];
    for g in hes.chunk_by(|x, y| x.0 == y.0) {
        if let [h0, h1] = g {
            // Same direction: one of the two must turn.
            let same = h0.2 == h1.2;
            adj[h0.1 as usize].push((h1.1, same));
            adj[h1.1 as usize].push((h0.1, same));
        }
    }
    let mut flip = vec![false; n];
    let mut component = vec![u32::MAX; n];
    let mut components: Vec<Vec<u32>> = Vec::new();
    for root in 0..n {
        if component[root] != u32::MAX {
            continue;
        }
        let c = components.len() as u32;
        let mut members = vec![root as u32];
        component[root] = c;
        let mut i = 0;
        while i < members.len() {
            let f = members[i] as usize;
            i += 1;
            for &(g, same) in &adj[f] {
                if component[g as usize] == u32::MAX {
                    component[g as usize] = c;
                    flip[g as usize] = flip[f] ^ same;
                    members.push(g);
                }
            }
        }
        // Keep the orientation most faces had.
        let turned = members.iter().filter(|&&f| flip[f as usize]).count();
        if 2 * turned > members.len() {
            for &f in &members {
                flip[f as usize] = !flip[f as usize];
            }
        }
        components.push(members);
    }
    let rewound = flip.iter().filter(|&&f| f).count();
    for (t, &f) in flip.iter().enumerate() {
        if f {
            m.triangles[t].swap(1, 2);
        }
    }
    if rewound > 0 {
        repairs.push(Repair {
            kind: RepairKind::FacesRewound,
            count: rewound,
            message: format!("{rewound} faces wound against their neighbours turned to agree"),
        });
    }

    // Each shell's signed volume, relative to its own box centre.
    let volume = |members: &[u32], m: &TriMesh| -> f64 {
        let pts: Vec<geom::Point3> = members
            .iter()
            .flat_map(|&f| m.triangles[f as usize].map(|v| m.positions[v as usize]))
            .collect();
        let (lo, hi) = geom::bounding_box(&pts);
        let o = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
        members
            .iter()
            .map(|&f| {
                let [a, b, c] =
                    m.triangles[f as usize].map(|v| geom::sub(m.positions[v as usize], o));
                geom::dot(a, geom::cross(b, c))
            })
            .sum::<f64>()
    };
    let negative: Vec<usize> = (0..components.len())
        .filter(|&c| volume(&components[c], m) < 0.0)
        .collect();
    if negative.is_empty() {
        return;
    }
    let positive_tris: Vec<[u32; 3]> = (0..components.len())
        .filter(|c| !negative.contains(c))
        .flat_map(|c| components[c].iter().map(|&f| m.triangles[f as usize]))
        .collect();
    let others = WindingNumber::new(&m.positions, &positive_tris);
    let mut flipped = 0;
    for &c in &negative {
        let [a, b, d] = m.triangles[components[c][0] as usize].map(|v| m.positions[v as usize]);
        let centroid = [0, 1, 2].map(|k| (a[k] + b[k] + d[k]) / 3.0);
        if others.side(centroid, level) == Side::Inside {
            continue; // a cavity: the solid is hollow there
        }
        for &f in &components[c] {
            m.triangles[f as usize].swap(1, 2);
        }
        flipped += 1;
    }
    if flipped > 0 {
        repairs.push(Repair {
            kind: RepairKind::ShellsFlipped,
            count: flipped,
            message: format!(
                "{flipped} of {} shells faced inward (winding number -1 inside) and were flipped",
                components.len()
            ),
        });
    }
}
