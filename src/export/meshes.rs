//! Meshes of the balls for any viewer: every ball becomes an icosphere, in
//! PLY, OBJ, glTF (embedded base64 buffer) or GLB.

use super::text::num;
use super::{check_balls, ExportError};
use crate::geom::{Ball, Point3};
use std::io::Write;

/// The largest subdivision level accepted (20 * 4^7 triangles per ball).
const MAX_SUBDIVISIONS: u32 = 7;

/// PLY encoding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlyEncoding {
    /// `format binary_little_endian 1.0`.
    BinaryLittleEndian,
    /// `format ascii 1.0`.
    Ascii,
}

/// A triangle mesh of the balls: ball `i` owns vertices
/// `i * V .. (i + 1) * V` and triangles `i * F .. (i + 1) * F`, where
/// `V = 10 * 4^s + 2` and `F = 20 * 4^s` for subdivision level `s`.
#[derive(Clone, Debug, Default)]
pub struct BallMesh {
    /// Vertex positions.
    pub positions: Vec<Point3>,
    /// Unit outward normals, one per vertex.
    pub normals: Vec<Point3>,
    /// Triangles (counter-clockwise seen from outside).
    pub triangles: Vec<[u32; 3]>,
    /// Vertices per ball.
    pub vertices_per_ball: usize,
    /// Triangles per ball.
    pub triangles_per_ball: usize,
}

/// One icosphere of subdivision level `subdivisions` per ball.
pub fn ball_mesh(balls: &[Ball], subdivisions: u32) -> Result<BallMesh, ExportError> {
    check_balls(balls)?;
    if subdivisions > MAX_SUBDIVISIONS {
        return Err(ExportError::Option(format!(
            "subdivision level {subdivisions} is above the limit {MAX_SUBDIVISIONS}"
        )));
    }
    let (unit, tris) = crate::shapes::unit_icosphere(subdivisions);
    let (nv, nf) = (unit.len(), tris.len());
    if (balls.len() as u64) * (nv as u64) > u64::from(u32::MAX) / 2 {
        return Err(ExportError::Option(format!(
            "{} balls of {nv} vertices each are too many for one mesh",
            balls.len()
        )));
    }
    let mut m = BallMesh {
        positions: Vec::with_capacity(balls.len() * nv),
        normals: Vec::with_capacity(balls.len() * nv),
        triangles: Vec::with_capacity(balls.len() * nf),
        vertices_per_ball: nv,
        triangles_per_ball: nf,
    };
    for (i, b) in balls.iter().enumerate() {
        let base = (i * nv) as u32;
        for u in &unit {
            m.positions.push([
                b.center[0] + b.radius * u[0],
                b.center[1] + b.radius * u[1],
                b.center[2] + b.radius * u[2],
            ]);
            m.normals.push(*u);
        }
        m.triangles
            .extend(tris.iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
    }
    Ok(m)
}

/// Writes the balls as a PLY mesh of icospheres (float positions and
/// normals, `uchar int` face lists).
pub fn write_ply<W: Write>(
    mut w: W,
    balls: &[Ball],
    subdivisions: u32,
    encoding: PlyEncoding,
) -> Result<(), ExportError> {
    let m = ball_mesh(balls, subdivisions)?;
    let format = match encoding {
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
        PlyEncoding::Ascii => "ascii",
    };
    write!(
        w,
        "ply\nformat {format} 1.0\ncomment ballcover: {} balls as icospheres of subdivision {subdivisions}\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         property float nx\nproperty float ny\nproperty float nz\n\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        balls.len(),
        m.positions.len(),
        m.triangles.len()
    )?;
    match encoding {
        PlyEncoding::BinaryLittleEndian => {
            let mut buf = Vec::with_capacity(m.positions.len() * 24 + m.triangles.len() * 13);
            for (p, n) in m.positions.iter().zip(&m.normals) {
                for c in p.iter().chain(n) {
                    buf.extend_from_slice(&(*c as f32).to_le_bytes());
                }
            }
            for t in &m.triangles {
                buf.push(3);
                for &v in t {
                    buf.extend_from_slice(&(v as i32).to_le_bytes());
                }
            }
            w.write_all(&buf)?;
        }
        PlyEncoding::Ascii => {
            for (p, n) in m.positions.iter().zip(&m.normals) {
                let f = |c: f64| format!("{:?}", c as f32);
                writeln!(
                    w,
                    "{} {} {} {} {} {}",
                    f(p[0]),
                    f(p[1]),
                    f(p[2]),
                    f(n[0]),
                    f(n[1]),
                    f(n[2])
                )?;
            }
            for t in &m.triangles {
                writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
            }
        }
    }
    Ok(())
}

/// Writes the balls as a Wavefront OBJ mesh of icospheres: one object
/// `ball_I` per ball, `v` and `vn` lines, faces `f a//a b//b c//c`.
pub fn write_obj<W: Write>(mut w: W, balls: &[Ball], subdivisions: u32) -> Result<(), ExportError> {
    let m = ball_mesh(balls, subdivisions)?;
    writeln!(
        w,
        "# ballcover: {} balls as icospheres of subdivision {subdivisions}",
        balls.len()
    )?;
    for i in 0..balls.len() {
        writeln!(w, "o ball_{i}")?;
        let vs = i * m.vertices_per_ball..(i + 1) * m.vertices_per_ball;
        for p in &m.positions[vs.clone()] {
            writeln!(w, "v {} {} {}", num(p[0]), num(p[1]), num(p[2]))?;
        }
        for n in &m.normals[vs] {
            writeln!(w, "vn {} {} {}", num(n[0]), num(n[1]), num(n[2]))?;
        }
        for t in &m.triangles[i * m.triangles_per_ball..(i + 1) * m.triangles_per_ball] {
            let (a, b, c) = (t[0] + 1, t[1] + 1, t[2] + 1);
            writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
        }
    }
    Ok(())
}

/// The glTF JSON document and its binary buffer (positions, normals,
/// indices; every part 4-byte aligned). `uri` is the buffer's URI (`None`
/// in a GLB).
fn gltf_parts(
    balls: &[Ball],
    subdivisions: u32,
    name: &str,
    uri: impl FnOnce(&[u8]) -> Option<String>,
) -> Result<(serde_json::Value, Vec<u8>), ExportError> {
    use serde_json::json;
    let m = ball_mesh(balls, subdivisions)?;
    let asset = json!({"version": "2.0", "generator": "ballcover"});
    if balls.is_empty() {
        // Accessors may not be empty: a scene without meshes.
        let doc = json!({"asset": asset, "scene": 0, "scenes": [{}]});
        return Ok((doc, Vec::new()));
    }
    let nv = m.positions.len();
    let ni = m.triangles.len() * 3;
    let mut bin = Vec::with_capacity(nv * 24 + ni * 4);
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in &m.positions {
        for k in 0..3 {
            let c = p[k] as f32;
            lo[k] = lo[k].min(c);
            hi[k] = hi[k].max(c);
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for n in &m.normals {
        for c in n {
            bin.extend_from_slice(&(*c as f32).to_le_bytes());
        }
    }
    for t in &m.triangles {
        for v in t {
            bin.extend_from_slice(&v.to_le_bytes());
        }
    }
    let mut buffer = json!({"byteLength": bin.len()});
    if let Some(u) = uri(&bin) {
        buffer["uri"] = json!(u);
    }
    let doc = json!({
        "asset": asset,
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": name}],
        "meshes": [{
            "name": format!("{name} balls"),
            "primitives": [{
                "attributes": {"POSITION": 0, "NORMAL": 1},
                "indices": 2,
                "material": 0,
                "mode": 4
            }]
        }],
        "materials": [{
            "name": "ball",
            "pbrMetallicRoughness": {
                "baseColorFactor": [0.25, 0.55, 0.9, 1.0],
                "metallicFactor": 0.0,
                "roughnessFactor": 0.6
            }
        }],
        "buffers": [buffer],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": nv * 12, "target": 34962},
            {"buffer": 0, "byteOffset": nv * 12, "byteLength": nv * 12, "target": 34962},
            {"buffer": 0, "byteOffset": nv * 24, "byteLength": ni * 4, "target": 34963}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": nv, "type": "VEC3",
             "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5126, "count": nv, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": ni, "type": "SCALAR"}
        ]
    });
    Ok((doc, bin))
}

/// Standard base64 with padding.
fn base64(data: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for chunk in data.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(A[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Writes the balls as a glTF 2.0 JSON file of icospheres with the buffer
/// embedded as a base64 data URI.
pub fn write_gltf<W: Write>(
    mut w: W,
    balls: &[Ball],
    subdivisions: u32,
    name: &str,
) -> Result<(), ExportError> {
    let (doc, _) = gltf_parts(balls, subdivisions, name, |bin| {
        Some(format!(
            "data:application/octet-stream;base64,{}",
            base64(bin)
        ))
    })?;
    serde_json::to_writer(&mut w, &doc)?;
    writeln!(w)?;
    Ok(())
}

/// Writes the balls as a binary glTF 2.0 (GLB) file: a 12-byte header, a
/// JSON chunk padded with spaces and a BIN chunk padded with zeros to
/// 4-byte boundaries.
pub fn write_glb<W: Write>(
    mut w: W,
    balls: &[Ball],
    subdivisions: u32,
    name: &str,
) -> Result<(), ExportError> {
    let (doc, mut bin) = gltf_parts(balls, subdivisions, name, |_| None)?;
    let mut json = serde_json::to_vec(&doc)?;
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let bin_chunk = if bin.is_empty() { 0 } else { 8 + bin.len() };
    let total = 12 + 8 + json.len() + bin_chunk;
    let total = u32::try_from(total)
        .map_err(|_| ExportError::Option("the GLB file would exceed 4 GiB".to_string()))?;
    w.write_all(b"glTF")?;
    w.write_all(&2u32.to_le_bytes())?;
    w.write_all(&total.to_le_bytes())?;
    w.write_all(&(json.len() as u32).to_le_bytes())?;
    w.write_all(b"JSON")?;
    w.write_all(&json)?;
    if !bin.is_empty() {
        w.write_all(&(bin.len() as u32).to_le_bytes())?;
        w.write_all(b"BIN\0")?;
        w.write_all(&bin)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_known_values() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn icosphere_counts_and_outward_winding() {
        for s in 0..3 {
            let (p, t) = crate::shapes::unit_icosphere(s);
            assert_eq!(p.len(), 10 * 4usize.pow(s) + 2);
            assert_eq!(t.len(), 20 * 4usize.pow(s));
            for tri in &t {
                let [a, b, c] = tri.map(|i| p[i as usize]);
                let n = crate::geom::cross(crate::geom::sub(b, a), crate::geom::sub(c, a));
                assert!(crate::geom::dot(n, a) > 0.0);
            }
        }
    }
}
