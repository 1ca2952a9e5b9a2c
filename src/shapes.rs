//! Closed meshes generated in code: the demo shape and test fixtures that
//! need no file.

use crate::geom::{self, Point3};
use crate::mesh::TriMesh;
use std::collections::HashMap;
use std::f64::consts::TAU;

/// Triangles of a closed `nu x nv` grid on a torus-like surface: vertex
/// `(i, j)` is `i * nv + j`, both directions wrap around. The winding is
/// outward when the parametrisation `(u, v)` has an outward normal
/// `d/du x d/dv`.
fn wrapped_grid_triangles(nu: usize, nv: usize) -> Vec<[u32; 3]> {
    let id = |i: usize, j: usize| ((i % nu) * nv + (j % nv)) as u32;
    let mut tris = Vec::with_capacity(2 * nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            tris.push([a, b, c]);
            tris.push([a, c, d]);
        }
    }
    tris
}

/// A torus around the z axis with major radius `major`, minor radius
/// `minor`, `nu` segments around the axis and `nv` around the tube.
///
/// ```
/// let t = ballcover::shapes::torus(2.0, 0.5, 24, 12);
/// let r = ballcover::mesh::validate(&t);
/// assert!(r.valid && r.genus == Some(1));
/// ```
pub fn torus(major: f64, minor: f64, nu: usize, nv: usize) -> TriMesh {
    let mut pos = Vec::with_capacity(nu * nv);
    for i in 0..nu {
        let u = TAU * i as f64 / nu as f64;
        for j in 0..nv {
            let v = TAU * j as f64 / nv as f64;
            let rho = major + minor * v.cos();
            pos.push([rho * u.cos(), rho * u.sin(), minor * v.sin()]);
        }
    }
    TriMesh::from_parts(pos, wrapped_grid_triangles(nu, nv), "torus")
}

/// A tube of radius `tube` around the `(p, q)` torus knot (winding `p`
/// times around the axis and `q` times through the hole), with `nu`
/// segments along the knot and `nv` around the tube. Closed, genus 1 and
/// far from convex: the demo shape.
///
/// ```
/// let k = ballcover::shapes::torus_knot_tube(2, 3, 0.35, 180, 16);
/// let r = ballcover::mesh::validate(&k);
/// assert!(r.valid, "{:?}", r.defects);
/// assert_eq!(r.genus, Some(1));
/// ```
pub fn torus_knot_tube(p: u32, q: u32, tube: f64, nu: usize, nv: usize) -> TriMesh {
    let (pf, qf) = (f64::from(p), f64::from(q));
    let curve = |t: f64| -> Point3 {
        let r = 2.0 + (qf * t).cos();
        [r * (pf * t).cos(), r * (pf * t).sin(), -(qf * t).sin()]
    };
    let mut pos = Vec::with_capacity(nu * nv);
    for i in 0..nu {
        let t = TAU * i as f64 / nu as f64;
        let h = 1e-4;
        let c = curve(t);
        let tangent = normalized(geom::sub(curve(t + h), curve(t - h)));
        let accel = geom::sub(geom::sub(curve(t + h), c), geom::sub(c, curve(t - h)));
        // Frenet frame: a torus knot has no inflection points, so the
        // normal is defined everywhere and the frame closes up smoothly.
        let binormal = normalized(geom::cross(tangent, accel));
        let normal = geom::cross(binormal, tangent);
        for j in 0..nv {
            let v = TAU * j as f64 / nv as f64;
            let (s, co) = v.sin_cos();
            pos.push([
                c[0] + tube * (co * normal[0] + s * binormal[0]),
                c[1] + tube * (co * normal[1] + s * binormal[1]),
                c[2] + tube * (co * normal[2] + s * binormal[2]),
            ]);
        }
    }
    let mut mesh = TriMesh::from_parts(pos, wrapped_grid_triangles(nu, nv), "torus knot");
    let report = crate::mesh::validate(&mesh);
    if report.volume < 0.0 {
        mesh.flip_orientation();
    }
    mesh
}

fn normalized(v: Point3) -> Point3 {
    let n = geom::norm(v);
    [v[0] / n, v[1] / n, v[2] / n]
}

/// The closed shape `ballcover demo` runs on: a (2, 3) torus-knot tube
/// (a trefoil) with 4,320 vertices.
pub fn demo_shape() -> TriMesh {
    let mut m = torus_knot_tube(2, 3, 0.4, 270, 16);
    m.provenance.source = "demo: trefoil knot tube".to_string();
    m
}

/// An axis-aligned box with corners `lo` and `hi`, 8 vertices and 12
/// outward-facing triangles.
///
/// ```
/// let b = ballcover::shapes::cuboid([0.0; 3], [1.0, 2.0, 3.0]);
/// assert!((ballcover::mesh::validate(&b).volume - 6.0).abs() < 1e-12);
/// ```
pub fn cuboid(lo: Point3, hi: Point3) -> TriMesh {
    let pos: Vec<Point3> = (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { lo[0] } else { hi[0] },
                if i & 2 == 0 { lo[1] } else { hi[1] },
                if i & 4 == 0 { lo[2] } else { hi[2] },
            ]
        })
        .collect();
    let tris = vec![
        [0, 2, 3],
        [0, 3, 1], // z = lo
        [4, 5, 7],
        [4, 7, 6], // z = hi
        [0, 1, 5],
        [0, 5, 4], // y = lo
        [2, 6, 7],
        [2, 7, 3], // y = hi
        [0, 4, 6],
        [0, 6, 2], // x = lo
        [1, 3, 7],
        [1, 7, 5], // x = hi
    ];
    TriMesh::from_parts(pos, tris, "cuboid")
}

/// The boundary of a union of unit cubes: cube `(i, j, k)` for `0 <= i <
/// nx`, ... is filled when `filled(i, j, k)`. Every exposed unit square
/// becomes two triangles on the integer lattice, outward-facing, so the
/// mesh is full of coplanar, collinear and cospherical vertices (a stress
/// test for exact predicates). The caller keeps the union face-connected
/// (cubes meeting only along an edge or a corner give a non-manifold
/// surface, which validation reports).
///
/// ```
/// let l = ballcover::shapes::voxels([2, 2, 1], |i, j, _| i == 0 || j == 0);
/// let r = ballcover::mesh::validate(&l);
/// assert!(r.valid, "{:?}", r.defects);
/// assert_eq!(r.volume, 3.0);
/// ```
pub fn voxels(dims: [usize; 3], filled: impl Fn(usize, usize, usize) -> bool) -> TriMesh {
    let [nx, ny, nz] = dims;
    let is = |i: isize, j: isize, k: isize| {
        i >= 0
            && j >= 0
            && k >= 0
            && (i as usize) < nx
            && (j as usize) < ny
            && (k as usize) < nz
            && filled(i as usize, j as usize, k as usize)
    };
    let id = |i: usize, j: usize, k: usize| (i * (ny + 1) + j) * (nz + 1) + k;
    let mut used = vec![u32::MAX; (nx + 1) * (ny + 1) * (nz + 1)];
    let mut pos = Vec::new();
    let mut tris = Vec::new();
    let mut vertex = |c: [usize; 3], pos: &mut Vec<Point3>| -> u32 {
        let slot = &mut used[id(c[0], c[1], c[2])];
        if *slot == u32::MAX {
            *slot = pos.len() as u32;
            pos.push([c[0] as f64, c[1] as f64, c[2] as f64]);
        }
        *slot
    };
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                if !filled(i, j, k) {
                    continue;
                }
                let c = [i as isize, j as isize, k as isize];
                for axis in 0..3 {
                    for dir in [-1isize, 1] {
                        let mut n = c;
                        n[axis] += dir;
                        if is(n[0], n[1], n[2]) {
                            continue;
                        }
                        // The square on the face: corners in counter-
                        // clockwise order seen from outside.
                        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                        let base = {
                            let mut b = [i, j, k];
                            if dir > 0 {
                                b[axis] += 1;
                            }
                            b
                        };
                        let corner = |du: usize, dv: usize| {
                            let mut q = base;
                            q[u] += du;
                            q[v] += dv;
                            q
                        };
                        let mut quad = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                        if dir < 0 {
                            quad.reverse();
                        }
                        let q = quad.map(|c| vertex(c, &mut pos));
                        tris.push([q[0], q[1], q[2]]);
                        tris.push([q[0], q[2], q[3]]);
                    }
                }
            }
        }
    }
    TriMesh::from_parts(pos, tris, "voxels")
}

/// A sphere of radius `radius` around the origin: an icosahedron whose
/// faces are split `subdivisions` times into four, with the new vertices
/// pushed onto the sphere (`10 * 4^s + 2` vertices).
///
/// ```
/// let s = ballcover::shapes::icosphere(1.0, 2);
/// assert_eq!(s.positions.len(), 162);
/// assert!(ballcover::mesh::validate(&s).valid);
/// ```
pub fn icosphere(radius: f64, subdivisions: u32) -> TriMesh {
    let (unit, tris) = unit_icosphere(subdivisions);
    let pos = unit.iter().map(|p| p.map(|c| c * radius)).collect();
    TriMesh::from_parts(pos, tris, "icosphere")
}

/// The unit icosphere: `10 * 4^s + 2` vertices, `20 * 4^s` triangles.
pub(crate) fn unit_icosphere(subdivisions: u32) -> (Vec<Point3>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut pos: Vec<Point3> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for p in &mut pos {
        let n = geom::norm(*p);
        *p = p.map(|c| c / n);
    }
    for _ in 0..subdivisions {
        // Looked up only, never iterated: the vertex order is that of the triangles.
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(tris.len() * 4);
        for &[a, b, c] in &tris {
            let mut m = |a: u32, b: u32| -> u32 {
                *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    let (p, q) = (pos[a as usize], pos[b as usize]);
                    let s = [p[0] + q[0], p[1] + q[1], p[2] + q[2]];
                    let n = geom::norm(s);
                    pos.push(s.map(|c| c / n));
                    (pos.len() - 1) as u32
                })
            };
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    (pos, tris)
}

/// A sphere of radius `radius` around the origin with its vertices on
/// `rings` circles of latitude, `segments` equally spaced on each, plus the
/// two poles: every ring is cocircular and all vertices cospherical, the
/// degenerate input that Delaunay perturbation and the labels must survive.
///
/// ```
/// let s = ballcover::shapes::uv_sphere(1.0, 5, 12);
/// assert_eq!(s.positions.len(), 5 * 12 + 2);
/// let r = ballcover::mesh::validate(&s);
/// assert!(r.valid, "{:?}", r.defects);
/// ```
pub fn uv_sphere(radius: f64, rings: usize, segments: usize) -> TriMesh {
    assert!(
        rings >= 1 && segments >= 3,
        "uv_sphere needs a ring and 3 segments"
    );
    let mut pos = vec![[0.0, 0.0, -radius]];
    for i in 0..rings {
        let theta = std::f64::consts::PI * (i + 1) as f64 / (rings + 1) as f64;
        let (s, c) = theta.sin_cos();
        for j in 0..segments {
            let phi = TAU * j as f64 / segments as f64;
            pos.push([radius * s * phi.cos(), radius * s * phi.sin(), -radius * c]);
        }
    }
    pos.push([0.0, 0.0, radius]);
    let tris = capped_rings(rings, segments);
    TriMesh::from_parts(pos, tris, "uv sphere")
}

/// A closed cylinder around the z axis, radius `radius`, from `z = 0` to
/// `height`, with `segments` vertices on each of `rings + 1` equally spaced
/// circles and each cap a fan around its centre: cocircular rings, coplanar
/// caps, and side quads whose four corners are cocircular.
///
/// ```
/// let c = ballcover::shapes::cylinder(1.0, 3.0, 16, 6);
/// let r = ballcover::mesh::validate(&c);
/// assert!(r.valid, "{:?}", r.defects);
/// assert_eq!(c.positions.len(), 16 * 7 + 2);
/// ```
pub fn cylinder(radius: f64, height: f64, segments: usize, rings: usize) -> TriMesh {
    assert!(
        rings >= 1 && segments >= 3,
        "cylinder needs a ring and 3 segments"
    );
    let mut pos = vec![[0.0, 0.0, 0.0]];
    for i in 0..=rings {
        let z = height * i as f64 / rings as f64;
        for j in 0..segments {
            let phi = TAU * j as f64 / segments as f64;
            pos.push([radius * phi.cos(), radius * phi.sin(), z]);
        }
    }
    pos.push([0.0, 0.0, height]);
    let tris = capped_rings(rings + 1, segments);
    TriMesh::from_parts(pos, tris, "cylinder")
}

/// The triangles of `rings` circles of `segments` vertices each, stacked
/// from bottom to top, joined by quads (two triangles each) and closed by a
/// fan around a bottom vertex 0 and a top vertex after the rings: vertex
/// `j` of ring `i` is `1 + i * segments + j`. Outward for rings that run
/// counter-clockwise seen from above.
fn capped_rings(rings: usize, segments: usize) -> Vec<[u32; 3]> {
    let ring = |i: usize, j: usize| (1 + i * segments + j % segments) as u32;
    let top = (1 + rings * segments) as u32;
    let mut tris = Vec::new();
    for j in 0..segments {
        tris.push([0, ring(0, j + 1), ring(0, j)]);
        tris.push([top, ring(rings - 1, j), ring(rings - 1, j + 1)]);
    }
    for i in 0..rings - 1 {
        for j in 0..segments {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j + 1),
                ring(i + 1, j),
            );
            tris.push([a, b, c]);
            tris.push([a, c, d]);
        }
    }
    tris
}
