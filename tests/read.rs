//! Mesh readers: every shared mesh against its MANIFEST row, small fixtures
//! per format, bad input, welding.

use ballcover::mesh::read::At;
use ballcover::mesh::{read_bytes, read_path, MeshFormat, ReadError, TriMesh};
use ballcover::settings::Limits;
use ballcover::testdata::data_dir;
use std::path::{Path, PathBuf};

fn read(bytes: &[u8], format: MeshFormat) -> Result<TriMesh, ReadError> {
    read_bytes(
        bytes,
        format,
        &format!("fixture.{format}"),
        &Limits::default(),
    )
}

fn ok(bytes: &[u8], format: MeshFormat) -> TriMesh {
    match read(bytes, format) {
        Ok(m) => m,
        Err(e) => panic!("{format} fixture failed: {e}"),
    }
}

fn err(bytes: &[u8], format: MeshFormat) -> ReadError {
    match read(bytes, format) {
        Ok(m) => panic!(
            "{format} fixture should fail, read {} vertices, {} triangles",
            m.positions.len(),
            m.triangles.len()
        ),
        Err(e) => e,
    }
}

/// The error is at this place, and its message says so.
fn assert_at(e: &ReadError, at: At) {
    assert_eq!(e.at(), Some(at), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains(&at.to_string()),
        "message `{msg}` does not name {at}"
    );
    assert!(
        msg.starts_with("fixture."),
        "message `{msg}` does not name the file"
    );
}

// ---------------------------------------------------------------- data folder

struct Row {
    file: String,
    stored: Option<usize>,
    used: usize,
    faces: usize,
}

fn manifest(dir: &Path) -> Vec<Row> {
    let text = std::fs::read_to_string(dir.join("MANIFEST.md")).expect("MANIFEST.md");
    let mut rows = Vec::new();
    for line in text.lines() {
        let cols: Vec<&str> = line.split('|').map(str::trim).collect();
        // | file | set | format | KiB | V (stored→used) | F | ...
        if cols.len() < 7 || cols[1] == "file" || cols[1].starts_with("---") {
            continue;
        }
        let v = cols[5];
        let (stored, used) = match v.split_once('→') {
            Some((s, u)) => (Some(s.trim().parse().unwrap()), u.trim().parse().unwrap()),
            None => (None, v.parse().unwrap_or_else(|_| panic!("V column `{v}`"))),
        };
        rows.push(Row {
            file: cols[1].to_string(),
            stored,
            used,
            faces: cols[6]
                .parse()
                .unwrap_or_else(|_| panic!("F column `{}`", cols[6])),
        });
    }
    rows
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            walk(&p, out);
        } else if p
            .extension()
            .and_then(|e| e.to_str())
            .and_then(MeshFormat::from_extension)
            .is_some()
        {
            out.push(p);
        }
    }
}

#[test]
fn every_data_mesh_matches_the_manifest() {
    let dir = data_dir();
    let rows = manifest(&dir);
    assert!(rows.len() >= 50, "parsed only {} manifest rows", rows.len());
    let mut files = Vec::new();
    walk(&dir, &mut files);
    assert_eq!(files.len(), rows.len(), "mesh files vs manifest rows");
    let mut failures = Vec::new();
    for path in &files {
        let rel = path
            .strip_prefix(&dir)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let row = rows
            .iter()
            .find(|r| r.file == rel)
            .unwrap_or_else(|| panic!("{rel} is not in MANIFEST.md"));
        let mesh = match read_path(path, None, &Limits::default()) {
            Ok(m) => m,
            Err(e) => {
                failures.push(format!("{rel}: {e}"));
                continue;
            }
        };
        let p = &mesh.provenance;
        // A file without faces has no used vertices; the manifest counts the
        // stored ones.
        let used = if row.faces == 0 {
            p.stored_vertices
        } else {
            mesh.positions.len()
        };
        // Two CAD exports hold coordinates like 2.4e-18 and -2.7e-16 next to
        // 0.0 for the same corner; the manifest's counts for them come from a
        // tolerance merge, but the reader welds bit-identical positions only.
        let row_used = match rel.as_str() {
            "cad/angle_block_g1.stl" => 398,  // manifest: 352
            "cad/featuretype_g9.stl" => 2010, // manifest: 1722
            _ => row.used,
        };
        if used != row_used || mesh.triangles.len() != row.faces {
            failures.push(format!(
                "{rel}: read {} vertices, {} triangles; manifest says {}, {}",
                used,
                mesh.triangles.len(),
                row_used,
                row.faces
            ));
        }
        if let Some(stored) = row.stored {
            if p.stored_vertices != stored {
                failures.push(format!(
                    "{rel}: {} vertex records; manifest says {stored}",
                    p.stored_vertices
                ));
            }
        }
        // Provenance is complete and consistent.
        assert_eq!(p.vertex_record.len(), mesh.positions.len(), "{rel}");
        assert_eq!(p.triangle_face.len(), mesh.triangles.len(), "{rel}");
        assert!(
            p.face_line.is_empty() || p.face_line.len() == p.stored_faces,
            "{rel}"
        );
        assert!(
            p.vertex_record.windows(2).all(|w| w[0] < w[1]),
            "{rel}: first-appearance order"
        );
        assert!(p.triangle_face.windows(2).all(|w| w[0] <= w[1]), "{rel}");
        let n = mesh.positions.len() as u32;
        assert!(mesh.triangles.iter().flatten().all(|&i| i < n), "{rel}");
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn data_meshes_read_the_same_twice() {
    let path = ballcover::testdata::mesh_path("thin/quadknot_g1.obj");
    let a = read_path(&path, None, &Limits::default()).unwrap();
    let b = read_path(&path, Some(MeshFormat::Obj), &Limits::default()).unwrap();
    assert_eq!(a.triangles, b.triangles);
    assert_eq!(
        a.positions
            .iter()
            .flatten()
            .map(|x| x.to_bits())
            .collect::<Vec<_>>(),
        b.positions
            .iter()
            .flatten()
            .map(|x| x.to_bits())
            .collect::<Vec<_>>()
    );
}

// ---------------------------------------------------------------- OBJ

const TET: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";

#[test]
fn obj_index_forms() {
    for faces in [
        "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
        "f 1/1 3/3 2/2\nf 1/1 2/2 4/4\nf 1/1 4/4 3/3\nf 2/2 3/3 4/4\n",
        "f 1//1 3//1 2//1\nf 1//2 2//2 4//2\nf 1//3 4//3 3//3\nf 2//4 3//4 4//4\n",
        "f 1/1/1 3/3/1 2/2/1\nf 1/1/2 2/2/2 4/4/2\nf 1/1/3 4/4/3 3/3/3\nf 2/2/4 3/3/4 4/4/4\n",
        "f -4 -2 -3\nf -4 -3 -1\nf -4 -1 -2\nf -3 -2 -1\n",
    ] {
        let src = format!(
            "# tet\nmtllib missing.mtl\no tet\ng g\ns 1\nusemtl m\n{TET}vt 0 0\nvn 0 0 1\n{faces}"
        );
        let m = ok(src.as_bytes(), MeshFormat::Obj);
        assert_eq!(m.positions.len(), 4, "{faces}");
        assert_eq!(
            m.triangles,
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
            "{faces}"
        );
        assert_eq!(m.provenance.face_line, vec![13, 14, 15, 16]);
        assert_eq!(m.provenance.triangle_face, vec![0, 1, 2, 3]);
        assert_eq!(m.provenance.format, Some(MeshFormat::Obj));
    }
}

#[test]
fn obj_relative_indices_are_relative_to_the_vertices_so_far() {
    let src = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\nv 6 5 5\nv 5 6 5\nf -3 -2 -1\n";
    let m = ok(src.as_bytes(), MeshFormat::Obj);
    assert_eq!(m.triangles, vec![[0, 1, 2], [3, 4, 5]]);
}

#[test]
fn obj_extra_values_crlf_continuation_and_comments() {
    let src = "v 0 0 0 1 0.5 0.5 0.5\r\nv 1 0 0 1\r\nv 1 1 0 # comment\r\nv 0 1 0\r\n\
               f 1 2 \\\r\n 3 4\r\n# f 9 9 9\r\n";
    let m = ok(src.as_bytes(), MeshFormat::Obj);
    assert_eq!(m.positions.len(), 4);
    assert_eq!(m.triangles.len(), 2);
    assert_eq!(m.provenance.face_line, vec![5]);
}

#[test]
fn obj_non_convex_l_hexagon_is_triangulated_inside() {
    // An L: the square [1,2]x[1,2] is cut out of [0,2]x[0,2]; area 3.
    let l = [
        [0.0, 0.0],
        [2.0, 0.0],
        [2.0, 1.0],
        [1.0, 1.0],
        [1.0, 2.0],
        [0.0, 2.0],
    ];
    let inside = |x: f64, y: f64| {
        (0.0..=2.0).contains(&x) && (0.0..=2.0).contains(&y) && !(x > 1.0 && y > 1.0)
    };
    // Every starting vertex, both windings, in three planes.
    for start in 0..6 {
        for reverse in [false, true] {
            for plane in 0..3 {
                let mut order: Vec<usize> = (0..6).map(|i| (i + start) % 6).collect();
                if reverse {
                    order.reverse();
                }
                let mut src = String::new();
                for p in &l {
                    let v = match plane {
                        0 => [p[0], p[1], 0.5],
                        1 => [p[1], 0.5, p[0]],
                        _ => [0.5, p[0], p[1]],
                    };
                    src += &format!("v {} {} {}\n", v[0], v[1], v[2]);
                }
                src += "f";
                for i in &order {
                    src += &format!(" {}", i + 1);
                }
                src += "\n";
                let m = ok(src.as_bytes(), MeshFormat::Obj);
                assert_eq!(m.triangles.len(), 4);
                let uv = |i: u32| {
                    let v = m.positions[i as usize];
                    match plane {
                        0 => [v[0], v[1]],
                        1 => [v[2], v[0]],
                        _ => [v[1], v[2]],
                    }
                };
                let mut total = 0.0;
                for t in &m.triangles {
                    let (a, b, c) = (uv(t[0]), uv(t[1]), uv(t[2]));
                    let area =
                        0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
                    // Same winding as the polygon: positive for CCW input.
                    let signed = if reverse { -area } else { area };
                    assert!(
                        signed > 0.0,
                        "start {start} rev {reverse} plane {plane}: {t:?}"
                    );
                    total += signed;
                    let cx = (a[0] + b[0] + c[0]) / 3.0;
                    let cy = (a[1] + b[1] + c[1]) / 3.0;
                    assert!(inside(cx, cy), "triangle {t:?} outside the L");
                }
                assert_eq!(total, 3.0);
                assert_eq!(m.provenance.triangle_face, vec![0; 4]);
            }
        }
    }
}

#[test]
fn nan_infinite_and_negative_zero() {
    let src = "v 0 0 0\nv -0 -0.0 0\nv nan 1 0\nv inf 0 1\nf 1 3 4\nf 2 4 3\n";
    let m = ok(src.as_bytes(), MeshFormat::Obj);
    assert_eq!(m.positions.len(), 3, "-0.0 welds with 0.0");
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 1]]);
    assert!(m.positions[1][0].is_nan());
    assert_eq!(m.positions[2][0], f64::INFINITY);
    assert_eq!(m.provenance.vertex_record, vec![0, 2, 3]);
}

#[test]
fn repeated_vertex_faces_are_kept() {
    let m = ok(
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2\nf 1 2 3\n",
        MeshFormat::Obj,
    );
    assert_eq!(m.triangles, vec![[0, 1, 1], [0, 1, 2]]);
}

#[test]
fn coordinates_are_correctly_rounded_f64() {
    let m = ok(
        b"v 0.1 2.2250738585072014e-308 1e23\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        MeshFormat::Obj,
    );
    assert_eq!(m.positions[0], [0.1, 2.2250738585072014e-308, 1e23]);
}

// ---------------------------------------------------------------- STL

fn binary_stl(header: &[u8], tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut b = vec![b' '; 80];
    b[..header.len()].copy_from_slice(header);
    b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in tris {
        b.extend_from_slice(&[0u8; 12]);
        for v in t {
            for c in v {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}

/// The 12 outward triangles of the unit cube.
fn cube_triangles() -> Vec<[[f32; 3]; 3]> {
    let v = |i: usize| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32];
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut t = Vec::new();
    for q in quads {
        t.push([v(q[0]), v(q[1]), v(q[2])]);
        t.push([v(q[0]), v(q[2]), v(q[3])]);
    }
    t
}

fn ascii_stl(tris: &[[[f32; 3]; 3]]) -> String {
    let mut s = String::from("solid cube\n");
    for t in tris {
        s += "  facet normal 0 0 0\n    outer loop\n";
        for v in t {
            s += &format!("      vertex {} {} {}\n", v[0], v[1], v[2]);
        }
        s += "    endloop\n  endfacet\n";
    }
    s + "endsolid cube\n"
}

#[test]
fn stl_cube_welds_36_records_to_8_vertices() {
    let tris = cube_triangles();
    for (bytes, text) in [
        (binary_stl(b"binary cube", &tris), false),
        (binary_stl(b"solid cube, but binary", &tris), false),
        (ascii_stl(&tris).into_bytes(), true),
    ] {
        let m = ok(&bytes, MeshFormat::Stl);
        assert_eq!(m.provenance.stored_vertices, 36);
        assert_eq!(m.provenance.stored_faces, 12);
        assert_eq!(m.positions.len(), 8);
        assert_eq!(m.triangles.len(), 12);
        assert_eq!(m.provenance.face_line.is_empty(), !text);
        if text {
            assert_eq!(m.provenance.face_line[..2], [2, 9]);
        }
        // Winding is kept: every triangle's vertices in file order.
        let first = m.triangles[0].map(|i| m.positions[i as usize]);
        assert_eq!(first, [[0.0; 3], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]]);
    }
}

#[test]
fn stl_ascii_uppercase_and_empty_solid() {
    let s = "SOLID x\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 0 0 0\nVERTEX 1 0 0\nVERTEX 0 1 0\nENDLOOP\nENDFACET\nENDSOLID x\n";
    assert_eq!(ok(s.as_bytes(), MeshFormat::Stl).triangles.len(), 1);
    let m = ok(b"solid Empty\nendsolid Empty", MeshFormat::Stl);
    assert_eq!((m.positions.len(), m.triangles.len()), (0, 0));
}

// ---------------------------------------------------------------- PLY

const PLY_HEADER: &str = "element vertex 4\n\
    property float x\nproperty double y\nproperty int z\n\
    property float nx\nproperty uchar red\nproperty list uchar int extra\n\
    element material 2\nproperty uchar r\nproperty float shine\n\
    element face 2\nproperty int flags\nproperty list uchar uint vertex_indices\n\
    element edge 1\nproperty list ushort short vertex_pair\nproperty uchar c\n\
    end_header\n";

fn ply_binary(big: bool) -> Vec<u8> {
    let fmt = if big {
        "binary_big_endian"
    } else {
        "binary_little_endian"
    };
    let mut b = format!("ply\nformat {fmt} 1.0\ncomment test\n{PLY_HEADER}").into_bytes();
    macro_rules! put {
        ($v:expr_2021) => {
            if big {
                b.extend_from_slice(&$v.to_be_bytes())
            } else {
                b.extend_from_slice(&$v.to_le_bytes())
            }
        };
    }
    let verts: [[f64; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    for (i, v) in verts.iter().enumerate() {
        put!(v[0] as f32);
        put!(v[1]);
        put!(v[2] as i32);
        put!(0.5f32);
        put!(200u8);
        put!(i as u8); // list of i ints
        for _ in 0..i {
            put!(7i32);
        }
    }
    for _ in 0..2 {
        put!(9u8);
        put!(0.25f32);
    }
    put!(1i32);
    put!(3u8);
    for i in [0u32, 1, 2] {
        put!(i);
    }
    put!(2i32);
    put!(4u8);
    for i in [0u32, 1, 2, 3] {
        put!(i);
    }
    put!(2u16);
    put!(0i16);
    put!(1i16);
    put!(5u8);
    b
}

fn ply_ascii() -> String {
    format!(
        "ply\nformat ascii 1.0\n{PLY_HEADER}\
         0 0 0 0.5 200 0\n1 0 0 0.5 200 1 7\n1 1 0 0.5 200 2 7 7\n0 1 0 0.5 200 3 7 7 7\n\
         9 0.25\n9 0.25\n1 3 0 1 2\n2 4 0 1 2 3\n2 0 1 5\n"
    )
}

#[test]
fn ply_three_encodings_with_extra_properties_and_elements() {
    for (bytes, text) in [
        (ply_ascii().into_bytes(), true),
        (ply_binary(false), false),
        (ply_binary(true), false),
    ] {
        let m = ok(&bytes, MeshFormat::Ply);
        assert_eq!(
            m.positions,
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0]
            ]
        );
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.provenance.stored_faces, 2);
        assert_eq!(m.provenance.triangle_face, vec![0, 1, 1]);
        if text {
            assert_eq!(m.provenance.face_line, vec![26, 27]);
        } else {
            assert!(m.provenance.face_line.is_empty());
        }
    }
}

#[test]
fn ply_vertex_index_name_and_crlf_header() {
    let s = "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty float y\r\n\
             property float z\r\nelement face 1\r\nproperty list uchar int vertex_index\r\nend_header\r\n\
             0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n";
    let m = ok(s.as_bytes(), MeshFormat::Ply);
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert_eq!(m.provenance.face_line, vec![13]);
}

// ---------------------------------------------------------------- OFF

#[test]
fn off_with_colours_polygons_and_comments() {
    let s = "COFF\n# a square and a triangle\n5 2 0\n\
             0 0 0 255 0 0 255\n1 0 0 255 0 0 255\n1 1 0 0 255 0 255\n0 1 0 0 0 255 255\n9 9 9 0 0 0 0\n\
             4 0 1 2 3 255 0 0\n3 0 1 2\n";
    let m = ok(s.as_bytes(), MeshFormat::Off);
    assert_eq!(m.positions.len(), 4, "the unreferenced vertex is dropped");
    assert_eq!(m.provenance.stored_vertices, 5);
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
    assert_eq!(m.provenance.face_line, vec![9, 10]);
    // Counts on the header line; NOFF; 4OFF.
    let m = ok(
        b"OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        MeshFormat::Off,
    );
    assert_eq!(m.triangles.len(), 1);
    let m = ok(
        b"NOFF\n3 1 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n",
        MeshFormat::Off,
    );
    assert_eq!(m.triangles.len(), 1);
    let m = ok(
        b"4OFF\n3 1 3\n0 0 0 2\n2 0 0 2\n0 2 0 2\n3 0 1 2\n",
        MeshFormat::Off,
    );
    assert_eq!(m.positions[1], [1.0, 0.0, 0.0]);
}

// ---------------------------------------------------------------- empty files

#[test]
fn empty_and_vertex_only_files() {
    for format in MeshFormat::ALL {
        for bytes in [&b""[..], b"  \n\t\r\n"] {
            let m = ok(bytes, format);
            assert_eq!((m.positions.len(), m.triangles.len()), (0, 0));
            assert_eq!(m.provenance.stored_vertices, 0);
        }
    }
    let cases: [(&[u8], MeshFormat); 3] = [
        (b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", MeshFormat::Obj),
        (b"OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", MeshFormat::Off),
        (
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n",
            MeshFormat::Ply,
        ),
    ];
    for (bytes, format) in cases {
        let m = ok(bytes, format);
        assert_eq!((m.positions.len(), m.triangles.len()), (0, 0));
        assert_eq!(m.provenance.stored_vertices, 3, "{format}");
    }
}

// ---------------------------------------------------------------- bad input

#[test]
fn obj_bad_indices_and_faces() {
    let e = err(format!("{TET}f 0 1 2\n").as_bytes(), MeshFormat::Obj);
    assert!(
        matches!(e, ReadError::IndexOutOfRange { index: 0, .. }),
        "{e}"
    );
    assert_at(&e, At::Line(5));
    let e = err(
        format!("{TET}f 1 2 3\nf 1 2 5\n").as_bytes(),
        MeshFormat::Obj,
    );
    assert!(
        matches!(
            e,
            ReadError::IndexOutOfRange {
                index: 5,
                vertices: 4,
                ..
            }
        ),
        "{e}"
    );
    assert_at(&e, At::Line(6));
    let e = err(format!("{TET}f -5 1 2\n").as_bytes(), MeshFormat::Obj);
    assert!(
        matches!(e, ReadError::IndexOutOfRange { index: -5, .. }),
        "{e}"
    );
    assert_at(&e, At::Line(5));
    let e = err(
        format!("{TET}f 1 99999999999999999999 2\n").as_bytes(),
        MeshFormat::Obj,
    );
    assert!(matches!(e, ReadError::BadNumber { .. }), "{e}");
    let e = err(format!("{TET}\nf 1 2\n").as_bytes(), MeshFormat::Obj);
    assert!(
        matches!(e, ReadError::TooFewVertices { count: 2, .. }),
        "{e}"
    );
    assert_at(&e, At::Line(6));
    let e = err(b"v 1 2\n", MeshFormat::Obj);
    assert!(matches!(e, ReadError::Malformed { .. }), "{e}");
    assert_at(&e, At::Line(1));
    let e = err(b"v 1 2 x3\n", MeshFormat::Obj);
    assert!(matches!(e, ReadError::BadNumber { .. }), "{e}");
    assert!(e.to_string().contains("x3"));
    let e = err(b"v 1 2 3\nvertex 1 2 3\n", MeshFormat::Obj);
    assert!(matches!(e, ReadError::Malformed { .. }), "{e}");
    assert_at(&e, At::Line(2));
}

#[test]
fn off_bad_input() {
    let good = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    let e = err(b"OF\n3 1 0\n", MeshFormat::Off);
    assert!(matches!(e, ReadError::BadHeader { .. }), "{e}");
    assert_at(&e, At::Line(1));
    let e = err(
        good.replace("3 0 1 2", "3 0 1 3").as_bytes(),
        MeshFormat::Off,
    );
    assert!(
        matches!(e, ReadError::IndexOutOfRange { index: 3, .. }),
        "{e}"
    );
    assert_at(&e, At::Line(6));
    let e = err(good.replace("3 0 1 2", "2 0 1").as_bytes(), MeshFormat::Off);
    assert!(
        matches!(e, ReadError::TooFewVertices { count: 2, .. }),
        "{e}"
    );
    assert_at(&e, At::Line(6));
    let e = err(
        good.replace("3 0 1 2", "4 0 1 2").as_bytes(),
        MeshFormat::Off,
    );
    assert!(matches!(e, ReadError::Malformed { .. }), "{e}");
    assert_at(&e, At::Line(6));
    // Truncated: a missing face, a missing vertex.
    let e = err(&good.as_bytes()[..good.len() - 8], MeshFormat::Off);
    assert!(matches!(e, ReadError::UnexpectedEof { .. }), "{e}");
    assert_at(&e, At::Line(5));
    let e = err(b"OFF\n3 1 0\n0 0 0\n", MeshFormat::Off);
    assert!(matches!(e, ReadError::UnexpectedEof { .. }), "{e}");
    assert_at(&e, At::Line(3));
    let e = err(b"OFF\n1000000000000 1 0\n", MeshFormat::Off);
    assert!(
        matches!(
            e,
            ReadError::CountExceedsLimit {
                what: "vertices",
                ..
            }
        ),
        "{e}"
    );
    assert_at(&e, At::Line(2));
    let e = err(b"OFF\n3 x 0\n", MeshFormat::Off);
    assert!(matches!(e, ReadError::BadNumber { .. }), "{e}");
}

#[test]
fn stl_bad_input() {
    let tris = cube_triangles();
    // Truncated binary, with and without a `solid` header.
    for header in [&b"binary"[..], b"solid but binary"] {
        let b = binary_stl(header, &tris);
        let e = err(&b[..b.len() - 7], MeshFormat::Stl);
        match &e {
            ReadError::SizeMismatch {
                triangles: 12,
                expected,
                actual,
                ..
            } => {
                assert_eq!((*expected, *actual), (684, 677));
                let msg = e.to_string();
                assert!(msg.contains("684") && msg.contains("677"), "{msg}");
            }
            _ => panic!("{e}"),
        }
        assert_at(&e, At::Offset(80));
    }
    let e = err(b"\x01\x02garbage", MeshFormat::Stl);
    assert!(matches!(e, ReadError::UnexpectedEof { .. }), "{e}");
    assert!(e.to_string().contains("byte offset 9"), "{e}");
    // Truncated ASCII.
    let s = ascii_stl(&tris);
    let e = err(&s.as_bytes()[..s.len() / 2], MeshFormat::Stl);
    assert!(
        matches!(
            e,
            ReadError::UnexpectedEof { .. } | ReadError::BadNumber { .. }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("line "), "{e}");
    let e = err(s.replace("endsolid cube\n", "").as_bytes(), MeshFormat::Stl);
    assert!(matches!(e, ReadError::UnexpectedEof { .. }), "{e}");
    assert_at(&e, At::Line(85));
    let e = err(
        s.replacen("      vertex 0 1 0\n", "", 1).as_bytes(),
        MeshFormat::Stl,
    );
    assert!(
        matches!(e, ReadError::TooFewVertices { count: 2, .. }),
        "{e}"
    );
    assert_at(&e, At::Line(2));
    let e = err(
        s.replacen("outer loop", "inner loop", 1).as_bytes(),
        MeshFormat::Stl,
    );
    assert!(matches!(e, ReadError::Malformed { .. }), "{e}");
    assert_at(&e, At::Line(3));
}

fn ply_header(format: &str, body: &str) -> String {
    format!("ply\nformat {format} 1.0\n{body}end_header\n")
}

const XYZ_FACE: &str = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
                        element face 1\nproperty list uchar int vertex_indices\n";

#[test]
fn ply_bad_input() {
    let e = err(b"plx\nformat ascii 1.0\nend_header\n", MeshFormat::Ply);
    assert!(matches!(e, ReadError::BadHeader { .. }), "{e}");
    assert_at(&e, At::Line(1));
    let e = err(
        ply_header("binary_middle_endian", XYZ_FACE).as_bytes(),
        MeshFormat::Ply,
    );
    assert!(matches!(e, ReadError::BadHeader { .. }), "{e}");
    assert_at(&e, At::Line(2));
    let e = err(
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n",
        MeshFormat::Ply,
    );
    assert!(matches!(e, ReadError::UnexpectedEof { .. }), "{e}");
    assert!(e.to_string().contains("end_header"), "{e}");
    let e = err(
        ply_header(
            "ascii",
            &XYZ_FACE.replace("property float y", "property int64 y"),
        )
        .as_bytes(),
        MeshFormat::Ply,
    );
    assert!(matches!(e, ReadError::UnsupportedPlyType { .. }), "{e}");
    assert_at(&e, At::Line(5));
    assert!(e.to_string().contains("int64"), "{e}");
    let e = err(
        ply_header("ascii", &XYZ_FACE.replace("property float z\n", "")).as_bytes(),
        MeshFormat::Ply,
    );
    assert!(matches!(e, ReadError::BadHeader { .. }), "{e}");
    assert_at(&e, At::Line(3));

    // ASCII: truncated, bad number, out of range, two indices.
    let ascii = ply_header("ascii", XYZ_FACE) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    assert_eq!(ok(ascii.as_bytes(), MeshFormat::Ply).triangles.len(), 1);
    let e = err(&ascii.as_bytes()[..ascii.len() - 3], MeshFormat::Ply);
    assert!(matches!(e, ReadError::UnexpectedEof { .. }), "{e}");
    assert_at(&e, At::Line(13));
    let e = err(
        ascii.replace("1 0 0\n", "1 zero 0\n").as_bytes(),
        MeshFormat::Ply,
    );
    assert!(matches!(e, ReadError::BadNumber { .. }), "{e}");
    assert_at(&e, At::Line(11));
    let e = err(
        ascii.replace("3 0 1 2", "3 0 1 3").as_bytes(),
        MeshFormat::Ply,
    );
    assert!(
        matches!(e, ReadError::IndexOutOfRange { index: 3, .. }),
        "{e}"
    );
    assert_at(&e, At::Line(13));
    let e = err(
        ascii.replace("3 0 1 2", "3 0 -1 2").as_bytes(),
        MeshFormat::Ply,
    );
    assert!(
        matches!(e, ReadError::IndexOutOfRange { index: -1, .. }),
        "{e}"
    );
    let e = err(
        ascii.replace("3 0 1 2", "2 0 1").as_bytes(),
        MeshFormat::Ply,
    );
    assert!(
        matches!(e, ReadError::TooFewVertices { count: 2, .. }),
        "{e}"
    );
    assert_at(&e, At::Line(13));

    // Binary: truncated in the face list, out of range, two indices.
    let mut bin = ply_header("binary_little_endian", XYZ_FACE).into_bytes();
    let data_start = bin.len();
    for v in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]] {
        for c in v {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    let face_at = bin.len() as u64;
    bin.push(3);
    for i in [0i32, 1, 2] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    assert_eq!(ok(&bin, MeshFormat::Ply).triangles.len(), 1);
    let e = err(&bin[..bin.len() - 2], MeshFormat::Ply);
    assert!(matches!(e, ReadError::UnexpectedEof { .. }), "{e}");
    assert!(
        e.to_string().contains(&format!("byte offset {face_at}")),
        "{e}"
    );
    let e = err(&bin[..data_start + 10], MeshFormat::Ply);
    assert!(matches!(e, ReadError::CountExceedsData { .. }), "{e}");
    assert_at(&e, At::Line(3));
    let mut oob = bin.clone();
    let n = oob.len();
    oob[n - 4..].copy_from_slice(&7i32.to_le_bytes());
    let e = err(&oob, MeshFormat::Ply);
    assert!(
        matches!(e, ReadError::IndexOutOfRange { index: 7, .. }),
        "{e}"
    );
    assert_at(&e, At::Offset(face_at));
    let mut two = bin.clone();
    two[face_at as usize] = 2;
    let e = err(&two, MeshFormat::Ply);
    assert!(
        matches!(e, ReadError::TooFewVertices { count: 2, .. }),
        "{e}"
    );
    assert_at(&e, At::Offset(face_at));
    // A list length the rest of the file cannot hold.
    let mut long = bin.clone();
    long[face_at as usize] = 255;
    let e = err(&long, MeshFormat::Ply);
    assert!(matches!(e, ReadError::UnexpectedEof { .. }), "{e}");
}

#[test]
fn ply_huge_declared_counts_fail_fast_without_allocating() {
    let huge = XYZ_FACE.replace("element vertex 3", "element vertex 1000000000000");
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let bytes = ply_header(format, &huge) + "0 0 0\n";
        let e = err(bytes.as_bytes(), MeshFormat::Ply);
        assert!(
            matches!(
                e,
                ReadError::CountExceedsLimit {
                    what: "vertices",
                    count: 1_000_000_000_000,
                    ..
                }
            ),
            "{e}"
        );
        assert_at(&e, At::Line(3));
        // Within the limit, the data bound stops it.
        let bytes = bytes.replace("1000000000000", "4000000000");
        let limits = Limits {
            max_vertices: u64::MAX,
            ..Limits::default()
        };
        let e = read_bytes(bytes.as_bytes(), MeshFormat::Ply, "fixture.ply", &limits).unwrap_err();
        assert!(
            matches!(
                e,
                ReadError::CountExceedsData {
                    count: 4_000_000_000,
                    ..
                }
            ),
            "{e}"
        );
        assert_at(&e, At::Line(3));
    }
    // A skipped element with a huge count and no properties costs nothing;
    // one with properties is bounded by the data.
    let body = format!("element blob 1000000000000\n{XYZ_FACE}");
    let bytes = ply_header("binary_little_endian", &body);
    let e = err(bytes.as_bytes(), MeshFormat::Ply);
    assert!(matches!(e, ReadError::CountExceedsData { .. }), "{e}");
    let body = format!("element blob 1000000000000\nproperty uchar a\n{XYZ_FACE}");
    let e = err(
        ply_header("binary_little_endian", &body).as_bytes(),
        MeshFormat::Ply,
    );
    assert!(matches!(e, ReadError::CountExceedsData { .. }), "{e}");
    assert_at(&e, At::Line(3));
}

/// Deterministic garbage (a small LCG), with and without a valid-looking
/// first line, never panics and never reads as a mesh with faces.
#[test]
fn binary_garbage_is_an_error_not_a_panic() {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) as u8
    };
    for len in [1usize, 7, 83, 84, 85, 134, 1000, 4096] {
        let garbage: Vec<u8> = (0..len).map(|_| next()).collect();
        for format in MeshFormat::ALL {
            for prefix in [
                &b""[..],
                b"solid x\n",
                b"ply\nformat binary_little_endian 1.0\n",
                b"OFF\n",
                b"v 1 2 3\n",
            ] {
                let mut bytes = prefix.to_vec();
                bytes.extend_from_slice(&garbage);
                if let Ok(m) = read(&bytes, format) {
                    panic!(
                        "{format} garbage of {len} bytes read as {} triangles",
                        m.triangles.len()
                    );
                }
            }
        }
    }
}

#[test]
fn truncating_real_files_never_panics() {
    let dir = data_dir();
    for rel in [
        "thin/bone_1513v.ply",
        "genus/torus_576v.ply",
        "cad/angle_block_g1.stl",
        "robots/panda_collision/finger.stl",
        "organic/bunny_closed_453v.obj",
        "organic/decimated_knight_502v.off",
        "multibody/multibody_2bodies.stl",
    ] {
        let path = dir.join(rel);
        let bytes = std::fs::read(&path).unwrap();
        let format =
            MeshFormat::from_extension(path.extension().unwrap().to_str().unwrap()).unwrap();
        let step = (bytes.len() / 200).max(1);
        for cut in (0..bytes.len()).step_by(step) {
            // Most cuts fail; OBJ cuts at a line end read fine. None may panic.
            let _ = read_bytes(&bytes[..cut], format, rel, &Limits::default());
        }
        if format != MeshFormat::Obj {
            let e = read_bytes(
                &bytes[..bytes.len() * 2 / 3],
                format,
                rel,
                &Limits::default(),
            )
            .unwrap_err();
            assert!(e.at().is_some(), "{rel}: {e}");
            assert!(e.to_string().starts_with(rel), "{e}");
        }
    }
}

// ---------------------------------------------------------------- paths

fn temp_file(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ballcover-read-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn format_from_extension_or_option() {
    let tri = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let p = temp_file("tri.OBJ", tri);
    assert_eq!(
        read_path(&p, None, &Limits::default())
            .unwrap()
            .triangles
            .len(),
        1
    );
    let p = temp_file("tri.gltf", tri);
    let e = read_path(&p, None, &Limits::default()).unwrap_err();
    assert!(
        matches!(&e, ReadError::UnknownFormat { extension: Some(x), .. } if x == "gltf"),
        "{e}"
    );
    assert!(e.to_string().contains("--format"), "{e}");
    assert_eq!(
        read_path(&p, Some(MeshFormat::Obj), &Limits::default())
            .unwrap()
            .triangles
            .len(),
        1
    );
    let p = temp_file("tri", tri);
    let e = read_path(&p, None, &Limits::default()).unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::UnknownFormat {
                extension: None,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("--format"), "{e}");
    let small = Limits {
        max_file_bytes: 10,
        ..Limits::default()
    };
    let p = temp_file("big.obj", tri);
    let e = read_path(&p, None, &small).unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::FileTooLarge {
                size: 32,
                limit: 10,
                ..
            }
        ),
        "{e}"
    );
    let e = read_path(Path::new("/nonexistent/x.obj"), None, &Limits::default()).unwrap_err();
    assert!(matches!(e, ReadError::Io { .. }), "{e}");
    assert!(e.to_string().contains("/nonexistent/x.obj"));

    assert_eq!("PLY".parse::<MeshFormat>().unwrap(), MeshFormat::Ply);
    assert!("gltf".parse::<MeshFormat>().is_err());
    assert_eq!(MeshFormat::Off.to_string(), "off");
}

#[test]
fn vertex_and_face_limits() {
    let limits = Limits {
        max_vertices: 3,
        max_faces: 1,
        ..Limits::default()
    };
    let e = read_bytes(TET.as_bytes(), MeshFormat::Obj, "fixture.obj", &limits).unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::CountExceedsLimit {
                what: "vertices",
                count: 4,
                limit: 3,
                ..
            }
        ),
        "{e}"
    );
    assert_at(&e, At::Line(4));
    let s = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 3 2\n";
    let e = read_bytes(s.as_bytes(), MeshFormat::Obj, "fixture.obj", &limits).unwrap_err();
    assert!(
        matches!(e, ReadError::CountExceedsLimit { what: "faces", .. }),
        "{e}"
    );
    assert_at(&e, At::Line(5));
    let b = binary_stl(b"", &cube_triangles());
    let e = read_bytes(&b, MeshFormat::Stl, "fixture.stl", &limits).unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::CountExceedsLimit {
                what: "faces",
                count: 12,
                ..
            }
        ),
        "{e}"
    );
}

/// Deterministic mutations of small valid files in every format (byte
/// flips, truncations, insertions, digit runs) never panic, and whatever
/// reads is consistent. `BALLCOVER_READ_CASES` sets the cases per fixture.
#[test]
fn mutated_fixtures_never_panic() {
    let cases: usize = std::env::var("BALLCOVER_READ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(150);
    let tris = cube_triangles();
    let fixtures: Vec<(Vec<u8>, MeshFormat)> = vec![
        (ply_ascii().into_bytes(), MeshFormat::Ply),
        (ply_binary(false), MeshFormat::Ply),
        (ply_binary(true), MeshFormat::Ply),
        (binary_stl(b"solid x", &tris[..3]), MeshFormat::Stl),
        (ascii_stl(&tris[..2]).into_bytes(), MeshFormat::Stl),
        (
            format!("{TET}vt 0 0\nf 1/1 3/1 2/1\nf -4 -3 -1\nf 1 4 3 2\n").into_bytes(),
            MeshFormat::Obj,
        ),
        (
            b"COFF\n5 2 0\n0 0 0 1 1 1 1\n1 0 0\n1 1 0\n0 1 0\n2 2 2\n4 0 1 2 3 9 9 9\n3 0 1 4\n"
                .to_vec(),
            MeshFormat::Off,
        ),
    ];
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = move |n: usize| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 33) as usize) % n.max(1)
    };
    for (original, format) in &fixtures {
        for _ in 0..cases {
            let mut b = original.clone();
            for _ in 0..1 + rnd(3) {
                let at = rnd(b.len() + 1);
                match rnd(6) {
                    0 if !b.is_empty() => {
                        let i = at.min(b.len() - 1);
                        b[i] = rnd(256) as u8;
                    }
                    1 => b.truncate(at),
                    2 => b.insert(at, rnd(256) as u8),
                    3 => {
                        let digits = b"4294967295999".repeat(1 + rnd(2));
                        b.splice(at..at, digits);
                    }
                    4 if !b.is_empty() => {
                        let end = (at + rnd(40)).min(b.len());
                        let chunk = b[at.min(end)..end].to_vec();
                        b.splice(at..at, chunk);
                    }
                    _ => {
                        for k in [b' ', b'\n', b'-', b'0', b'/', b'#', b'\\'] {
                            if rnd(7) == 0 {
                                b.insert(at, k);
                            }
                        }
                    }
                }
            }
            if let Ok(m) = read(&b, *format) {
                let n = m.positions.len() as u32;
                assert!(m.triangles.iter().flatten().all(|&i| i < n));
                assert_eq!(m.provenance.triangle_face.len(), m.triangles.len());
                assert_eq!(m.provenance.vertex_record.len(), m.positions.len());
            }
        }
    }
}

/// Huge polygons: a convex 100 000-gon triangulates into k - 2 triangles;
/// a comb of 20 000 teeth exceeds the ear-clipping work budget (linear in
/// the polygon size), which is a clear error at the face's line rather
/// than a hang or a fan with triangles outside the polygon.
#[test]
fn huge_polygons_triangulate_or_fail_clearly() {
    let k = 100_000;
    let mut src = String::new();
    for i in 0..k {
        let a = i as f64 / k as f64 * std::f64::consts::TAU;
        src += &format!("v {} {} 0\n", a.cos(), a.sin());
    }
    src += "f";
    for i in 1..=k {
        src += &format!(" {i}");
    }
    let m = ok(src.as_bytes(), MeshFormat::Obj);
    assert_eq!(m.triangles.len(), k - 2);

    // A comb: the bottom edge, then teeth of height 10 and width 1.
    let teeth = 20_000;
    let mut src = String::from("v 0 -1 0\n");
    src += &format!("v {} -1 0\n", 2 * teeth);
    for j in (0..teeth).rev() {
        let x = 2.0 * j as f64;
        src += &format!(
            "v {} 10 0\nv {} 10 0\nv {} 0 0\nv {} 0 0\n",
            x + 2.0,
            x + 1.0,
            x + 1.0,
            x
        );
    }
    let n = 2 + 4 * teeth;
    src += "f";
    for i in 1..=n {
        src += &format!(" {i}");
    }
    let e = err(src.as_bytes(), MeshFormat::Obj);
    assert!(matches!(e, ReadError::Malformed { .. }), "{e}");
    assert!(e.to_string().contains("work budget"), "{e}");
    assert_at(&e, At::Line(n as u64 + 1));
}
