//! Export: every format written for a few balls and read back or checked
//! structurally; atomic writes; deterministic, non-blank pictures that
//! decode as PNG.

use ballcover::export::{
    self, read_balls, read_json, read_sph, read_txt, render, render_counts, write, write_atomic,
    write_file, CountRow, ExportError, ExportOptions, Format, PlyEncoding, RenderOptions, Up,
};
use ballcover::geom::Ball;
use ballcover::mesh::{self, TriMesh, ValidMesh};
use ballcover::{candidates, cover, shapes, testdata, Settings};
use std::path::{Path, PathBuf};

/// Eight balls along the core circle of `shapes::torus(2.0, 0.5, ..)`.
fn torus_balls() -> Vec<Ball> {
    (0..8)
        .map(|i| {
            let a = std::f64::consts::TAU * f64::from(i) / 8.0;
            Ball {
                center: [2.0 * a.cos(), 2.0 * a.sin(), 0.0],
                radius: 0.75,
            }
        })
        .collect()
}

/// Balls whose coordinates are awkward to print and parse.
fn awkward_balls() -> Vec<Ball> {
    vec![
        Ball {
            center: [0.1, -0.2, 0.30000000000000004],
            radius: 1.0 / 3.0,
        },
        Ball {
            center: [1e-300, -0.0, 5e-324],
            radius: 0.0,
        },
        Ball {
            center: [1.7976931348623157e308, -2.5e-8, 123456789.125],
            radius: 1e300,
        },
        Ball {
            center: [std::f64::consts::PI, std::f64::consts::E, -1.0],
            radius: 2.0f64.sqrt(),
        },
    ]
}

fn bits(balls: &[Ball]) -> Vec<[u64; 4]> {
    balls
        .iter()
        .map(|b| {
            [
                b.center[0].to_bits(),
                b.center[1].to_bits(),
                b.center[2].to_bits(),
                b.radius.to_bits(),
            ]
        })
        .collect()
}

fn written(format: Format, balls: &[Ball], opts: &ExportOptions) -> Vec<u8> {
    let mut out = Vec::new();
    write(&mut out, format, balls, opts).unwrap();
    out
}

fn text(format: Format, balls: &[Ball], opts: &ExportOptions) -> String {
    String::from_utf8(written(format, balls, opts)).unwrap()
}

/// A fresh empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ballcover-export-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn dir_names(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn formats_from_extension_and_name() {
    for f in Format::ALL {
        assert_eq!(Format::from_extension(f.extension()), Some(f));
        assert_eq!(f.extension().parse::<Format>().unwrap(), f);
        assert_eq!(f.to_string().parse::<Format>().unwrap(), f);
    }
    assert_eq!(Format::from_extension("YML"), Some(Format::Yaml));
    assert_eq!(Format::from_path(Path::new("a/b.GLB")), Some(Format::Glb));
    assert_eq!(Format::from_path(Path::new("noext")), None);
    assert!(matches!(
        "stl".parse::<Format>(),
        Err(ExportError::UnknownFormat { .. })
    ));
}

#[test]
fn json_round_trip_is_bit_identical_and_keeps_extra_fields() {
    let balls = awkward_balls();
    let opts = ExportOptions {
        extra: Some(serde_json::json!({"settings": {"offset": "1%"}, "report": {"count": 4}})),
        ..Default::default()
    };
    let out = written(Format::Json, &balls, &opts);
    let back = read_json(&out[..]).unwrap();
    assert_eq!(bits(&back), bits(&balls));
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(v["balls"].as_array().unwrap().len(), 4);
    assert_eq!(v["settings"]["offset"], "1%");
    assert_eq!(v["report"]["count"], 4);
    // "balls" comes first in the file.
    assert!(String::from_utf8(out)
        .unwrap()
        .starts_with("{\n  \"balls\": ["));
    // A bare list reads too; extra keys inside balls are ignored.
    let bare = br#"[{"center": [1, 2, 3], "radius": 0.5, "note": "x"}]"#;
    assert_eq!(
        read_json(&bare[..]).unwrap(),
        vec![Ball {
            center: [1.0, 2.0, 3.0],
            radius: 0.5
        }]
    );
    // Extra fields that are not an object are refused.
    let bad = ExportOptions {
        extra: Some(serde_json::json!([1, 2])),
        ..Default::default()
    };
    let mut sink = Vec::new();
    assert!(matches!(
        write(&mut sink, Format::Json, &balls, &bad),
        Err(ExportError::Option(_))
    ));
}

#[test]
fn sph_round_trip_and_structure() {
    let balls = awkward_balls()
        .into_iter()
        .filter(|b| b.radius < 1e100)
        .collect::<Vec<_>>();
    let s = text(Format::Sph, &balls, &ExportOptions::default());
    let lines: Vec<&str> = s.lines().collect();
    assert_eq!(lines[0], format!("2 {}", balls.len()));
    assert_eq!(lines.len(), 2 + balls.len());
    for l in &lines[1..] {
        assert_eq!(l.split_whitespace().count(), 5, "{l}");
    }
    // The root encloses every ball.
    let root: Vec<f64> = lines[1]
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    for b in &balls {
        let d = ballcover::geom::dist2(b.center, [root[0], root[1], root[2]]).sqrt();
        assert!(d + b.radius <= root[3] * (1.0 + 1e-12));
    }
    assert_eq!(bits(&read_sph(s.as_bytes()).unwrap()), bits(&balls));
    // Empty set: the root slot is unused.
    let e = text(Format::Sph, &[], &ExportOptions::default());
    assert!(read_sph(e.as_bytes()).unwrap().is_empty());
}

#[test]
fn sph_reader_reads_toolkit_trees() {
    // Three levels, branching 2: 1 + 2 + 4 slots, one unused (negative r).
    let tree = "3 2\n0 0 0 10 1\n\n-1 0 0 5 0.5\n1 0 0 5 0.5\n\
                -1.5 0 0 2 0\n-0.5 0 0 2 0\n0.5 0 0 -1 0\n1.5 0 0 2.5 0\n";
    let b = read_sph(tree.as_bytes()).unwrap();
    assert_eq!(b.len(), 3);
    assert_eq!(b[2].center, [1.5, 0.0, 0.0]);
    assert_eq!(b[2].radius, 2.5);
    // A truncated file is an error with a line.
    assert!(matches!(
        read_sph("2 3\n0 0 0 1 0\n1 1 1 1 0\n".as_bytes()),
        Err(ExportError::Parse { .. })
    ));
}

#[test]
fn txt_and_csv_round_trip() {
    let balls = awkward_balls();
    let t = text(Format::Txt, &balls, &ExportOptions::default());
    assert_eq!(t.lines().count(), balls.len());
    assert!(t.lines().all(|l| l.split(' ').count() == 4));
    assert_eq!(bits(&read_txt(t.as_bytes()).unwrap()), bits(&balls));
    let c = text(Format::Csv, &balls, &ExportOptions::default());
    assert_eq!(c.lines().next(), Some("x,y,z,r"));
    assert_eq!(c.lines().count(), balls.len() + 1);
    assert_eq!(bits(&read_txt(c.as_bytes()).unwrap()), bits(&balls));
}

#[test]
fn yaml_is_curobo_collision_spheres() {
    let balls = awkward_balls();
    let opts = ExportOptions {
        link: "panda_link0".into(),
        ..Default::default()
    };
    let y = text(Format::Yaml, &balls, &opts);
    let lines: Vec<&str> = y.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(lines[0], "collision_spheres:");
    assert_eq!(lines[1], "  panda_link0:");
    assert_eq!(lines.len(), 2 + 2 * balls.len());
    for (i, b) in balls.iter().enumerate() {
        let c = lines[2 + 2 * i];
        let r = lines[3 + 2 * i];
        let inner = c
            .strip_prefix("    - center: [")
            .and_then(|s| s.strip_suffix(']'))
            .unwrap();
        let xyz: Vec<f64> = inner.split(", ").map(|t| t.parse().unwrap()).collect();
        assert_eq!(xyz, b.center.to_vec());
        let rv: f64 = r.strip_prefix("      radius: ").unwrap().parse().unwrap();
        assert_eq!(rv.to_bits(), b.radius.to_bits());
        // Floats in the form YAML 1.1 readers take as floats.
        for tok in inner.split(", ").chain([r.rsplit(' ').next().unwrap()]) {
            assert!(tok.contains('.'), "{tok}");
            if let Some((_, e)) = tok.split_once('e') {
                assert!(e.starts_with('+') || e.starts_with('-'), "{tok}");
            }
        }
    }
    // A link name that YAML would misread is quoted.
    let q = text(
        Format::Yaml,
        &balls,
        &ExportOptions {
            link: "link: 1".into(),
            ..Default::default()
        },
    );
    assert!(q.contains("\n  \"link: 1\":\n"));
    assert!(text(Format::Yaml, &[], &opts).contains("  panda_link0: []"));
}

/// A tiny XML check: tags balance, attributes are quoted, counts `<name`.
fn xml_count(xml: &str, name: &str) -> usize {
    let mut stack: Vec<String> = Vec::new();
    let mut count = 0;
    let mut rest = xml;
    while let Some(i) = rest.find('<') {
        assert!(!rest[..i].contains('>'), "stray '>'");
        let j = rest[i..].find('>').expect("unclosed tag") + i;
        let tag = &rest[i + 1..j];
        rest = &rest[j + 1..];
        if tag.starts_with('?') || tag.starts_with("!--") {
            continue;
        }
        assert_eq!(
            tag.matches('"').count() % 2,
            0,
            "unbalanced quotes in <{tag}>"
        );
        assert!(!tag.contains('&') || tag.contains("&amp;") || tag.contains("&quot;"));
        if let Some(close) = tag.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(close), "mismatched </{close}>");
            continue;
        }
        let tname = tag
            .trim_end_matches('/')
            .split_whitespace()
            .next()
            .unwrap()
            .to_string();
        if tname == name {
            count += 1;
        }
        if !tag.ends_with('/') {
            stack.push(tname);
        }
    }
    assert!(stack.is_empty(), "unclosed {stack:?}");
    count
}

#[test]
fn urdf_is_well_formed_with_one_collision_per_ball() {
    let balls = torus_balls();
    let opts = ExportOptions {
        link: "part<1>&\"x\"".into(),
        ..Default::default()
    };
    let u = text(Format::Urdf, &balls, &opts);
    assert!(u.starts_with("<?xml"));
    assert_eq!(xml_count(&u, "robot"), 1);
    assert_eq!(xml_count(&u, "link"), 1);
    assert_eq!(xml_count(&u, "collision"), balls.len());
    assert_eq!(xml_count(&u, "sphere"), balls.len());
    assert!(u.contains("<link name=\"part&lt;1&gt;&amp;&quot;x&quot;\">"));
    assert!(u.contains("<origin xyz=\"2.0 0.0 0.0\" rpy=\"0 0 0\"/>"));
    assert!(u.contains("<sphere radius=\"0.75\"/>"));
    assert_eq!(xml_count(&text(Format::Urdf, &[], &opts), "collision"), 0);
}

#[test]
fn ply_and_obj_have_icosphere_counts() {
    let balls = torus_balls();
    let n = balls.len();
    for s in [0u32, 1, 2] {
        let (v, f) = (10 * 4usize.pow(s) + 2, 20 * 4usize.pow(s));
        for enc in [PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian] {
            let opts = ExportOptions {
                subdivisions: s,
                ply: enc,
                ..Default::default()
            };
            let bytes = written(Format::Ply, &balls, &opts);
            let end = bytes
                .windows(11)
                .position(|w| w == b"end_header\n")
                .unwrap()
                + 11;
            let header = std::str::from_utf8(&bytes[..end]).unwrap();
            assert!(header.contains(&format!("element vertex {}\n", n * v)));
            assert!(header.contains(&format!("element face {}\n", n * f)));
            let body = &bytes[end..];
            match enc {
                PlyEncoding::Ascii => {
                    let lines: Vec<&str> = std::str::from_utf8(body).unwrap().lines().collect();
                    assert_eq!(lines.len(), n * (v + f));
                    assert!(lines[n * v..].iter().all(|l| l.starts_with("3 ")));
                }
                PlyEncoding::BinaryLittleEndian => {
                    assert_eq!(body.len(), n * v * 24 + n * f * 13);
                    // The last face's indices are in range.
                    let last = &body[body.len() - 12..];
                    for k in 0..3 {
                        let i = i32::from_le_bytes(last[4 * k..4 * k + 4].try_into().unwrap());
                        assert!((0..(n * v) as i32).contains(&i));
                    }
                }
            }
            let obj = text(Format::Obj, &balls, &opts);
            assert_eq!(obj.lines().filter(|l| l.starts_with("v ")).count(), n * v);
            assert_eq!(obj.lines().filter(|l| l.starts_with("vn ")).count(), n * v);
            assert_eq!(obj.lines().filter(|l| l.starts_with("f ")).count(), n * f);
            assert_eq!(obj.lines().filter(|l| l.starts_with("o ")).count(), n);
            let max_index = obj
                .lines()
                .filter_map(|l| l.strip_prefix("f "))
                .flat_map(|l| {
                    l.split(' ')
                        .map(|t| t.split("//").next().unwrap().parse::<usize>().unwrap())
                })
                .max()
                .unwrap();
            assert_eq!(max_index, n * v);
        }
    }
    // Every vertex of ball 0 lies on its sphere.
    let m = export::ball_mesh(&balls, 1).unwrap();
    for p in &m.positions[..m.vertices_per_ball] {
        let d = ballcover::geom::dist2(*p, balls[0].center).sqrt();
        assert!((d - 0.75).abs() < 1e-12);
    }
}

fn u32_at(b: &[u8], i: usize) -> u32 {
    u32::from_le_bytes(b[i..i + 4].try_into().unwrap())
}

fn check_gltf_doc(doc: &serde_json::Value, n: usize, s: u32) {
    let (v, f) = (10 * 4usize.pow(s) + 2, 20 * 4usize.pow(s));
    assert_eq!(doc["asset"]["version"], "2.0");
    let acc = doc["accessors"].as_array().unwrap();
    let prim = &doc["meshes"][0]["primitives"][0];
    let pos = &acc[prim["attributes"]["POSITION"].as_u64().unwrap() as usize];
    let nrm = &acc[prim["attributes"]["NORMAL"].as_u64().unwrap() as usize];
    let idx = &acc[prim["indices"].as_u64().unwrap() as usize];
    assert_eq!(pos["count"], n * v);
    assert_eq!(nrm["count"], n * v);
    assert_eq!(idx["count"], n * f * 3);
    assert_eq!(pos["min"].as_array().unwrap().len(), 3);
    let views = doc["bufferViews"].as_array().unwrap();
    let total: u64 = views
        .iter()
        .map(|bv| bv["byteLength"].as_u64().unwrap())
        .sum();
    assert_eq!(doc["buffers"][0]["byteLength"].as_u64().unwrap(), total);
    for bv in views {
        assert_eq!(bv["byteOffset"].as_u64().unwrap() % 4, 0);
    }
}

#[test]
fn glb_container_is_aligned_and_consistent() {
    let balls = torus_balls();
    for s in [0u32, 2] {
        let opts = ExportOptions {
            subdivisions: s,
            ..Default::default()
        };
        let b = written(Format::Glb, &balls, &opts);
        assert_eq!(&b[0..4], b"glTF");
        assert_eq!(u32_at(&b, 4), 2);
        assert_eq!(u32_at(&b, 8) as usize, b.len());
        assert_eq!(b.len() % 4, 0);
        let jlen = u32_at(&b, 12) as usize;
        assert_eq!(&b[16..20], b"JSON");
        assert_eq!(jlen % 4, 0);
        let doc: serde_json::Value = serde_json::from_slice(&b[20..20 + jlen]).unwrap();
        assert!(doc["buffers"][0].get("uri").is_none());
        check_gltf_doc(&doc, balls.len(), s);
        let bin_at = 20 + jlen;
        let blen = u32_at(&b, bin_at) as usize;
        assert_eq!(&b[bin_at + 4..bin_at + 8], b"BIN\0");
        assert_eq!(blen % 4, 0);
        assert_eq!(bin_at + 8 + blen, b.len());
        assert!(doc["buffers"][0]["byteLength"].as_u64().unwrap() as usize <= blen);
    }
    // No balls: a valid container with an empty scene and no BIN chunk.
    let e = written(Format::Glb, &[], &ExportOptions::default());
    assert_eq!(u32_at(&e, 8) as usize, e.len());
    let doc: serde_json::Value = serde_json::from_slice(&e[20..]).unwrap();
    assert!(doc["scenes"][0].get("nodes").is_none());
    assert!(doc.get("accessors").is_none());
}

#[test]
fn gltf_embeds_the_buffer_as_base64() {
    let balls = torus_balls();
    let g = written(Format::Gltf, &balls, &ExportOptions::default());
    let doc: serde_json::Value = serde_json::from_slice(&g).unwrap();
    check_gltf_doc(&doc, balls.len(), 2);
    let uri = doc["buffers"][0]["uri"].as_str().unwrap();
    let data = uri
        .strip_prefix("data:application/octet-stream;base64,")
        .unwrap();
    let len = doc["buffers"][0]["byteLength"].as_u64().unwrap() as usize;
    assert_eq!(data.len(), len.div_ceil(3) * 4);
}

#[test]
fn every_format_writes_no_balls_and_refuses_bad_balls() {
    let bad = [Ball {
        center: [0.0, f64::NAN, 0.0],
        radius: 1.0,
    }];
    let neg = [Ball {
        center: [0.0; 3],
        radius: -1.0,
    }];
    for f in Format::ALL {
        let _ = written(f, &[], &ExportOptions::default());
        let mut sink = Vec::new();
        for b in [&bad[..], &neg[..]] {
            assert!(matches!(
                write(&mut sink, f, b, &ExportOptions::default()),
                Err(ExportError::BadBall { index: 0, .. })
            ));
        }
    }
}

#[test]
fn write_file_is_atomic_and_replaces_whole() {
    let d = scratch("atomic");
    let out = d.join("balls.json");
    std::fs::write(&out, "x".repeat(100_000)).unwrap();
    let balls = torus_balls();
    write_file(&out, None, &balls, &ExportOptions::default(), &[]).unwrap();
    assert_eq!(read_balls(&out).unwrap(), balls);
    assert_eq!(dir_names(&d), vec!["balls.json".to_string()]);
    // Every format by extension, and read back unless it holds a mesh of
    // the balls (issue 16: yaml and urdf too).
    for f in Format::ALL {
        let p = d.join(format!("b.{}", f.extension()));
        write_file(&p, None, &balls, &ExportOptions::default(), &[]).unwrap();
        if !matches!(f, Format::Ply | Format::Obj | Format::Gltf | Format::Glb) {
            assert_eq!(read_balls(&p).unwrap(), balls, "{f}");
        }
    }
    assert_eq!(dir_names(&d).len(), 1 + Format::ALL.len());
    // A failing writer leaves the old file and no temporary file.
    let before = std::fs::read(&out).unwrap();
    let r = write_atomic(&out, &[], |w| {
        w.write_all(b"partial")?;
        Err(ExportError::Option("stop".into()))
    });
    assert!(r.is_err());
    assert_eq!(std::fs::read(&out).unwrap(), before);
    assert_eq!(dir_names(&d).len(), 1 + Format::ALL.len());
    // No extension: no format.
    assert!(matches!(
        write_file(
            &d.join("noext"),
            None,
            &balls,
            &ExportOptions::default(),
            &[]
        ),
        Err(ExportError::NoFormat { .. })
    ));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn write_file_refuses_to_overwrite_the_input() {
    let d = scratch("protect");
    let input = d.join("part.obj");
    let content = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    std::fs::write(&input, content).unwrap();
    let balls = torus_balls();
    let opts = ExportOptions::default();
    let r = write_file(&input, None, &balls, &opts, &[&input]);
    assert!(matches!(r, Err(ExportError::Protected { .. })), "{r:?}");
    // The same file by another spelling of its path.
    let other = d
        .join(".")
        .join("..")
        .join(d.file_name().unwrap())
        .join("part.obj");
    let r = write_file(&other, Some(Format::Obj), &balls, &opts, &[&input]);
    assert!(matches!(r, Err(ExportError::Protected { .. })), "{r:?}");
    #[cfg(unix)]
    {
        let link = d.join("link.obj");
        std::os::unix::fs::symlink(&input, &link).unwrap();
        let r = write_file(&link, None, &balls, &opts, &[&input]);
        assert!(matches!(r, Err(ExportError::Protected { .. })), "{r:?}");
    }
    assert_eq!(std::fs::read_to_string(&input).unwrap(), content);
    // Other paths are fine.
    write_file(&d.join("out.obj"), None, &balls, &opts, &[&input]).unwrap();
    let png = d.join("pic.png");
    let img = render_counts(&[], 200, 150).unwrap();
    assert!(matches!(
        export::write_png(&input, &img, &[&input]),
        Err(ExportError::Protected { .. })
    ));
    export::write_png(&png, &img, &[&input]).unwrap();
    std::fs::remove_dir_all(&d).unwrap();
}

fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

fn variance(rgb: &[u8]) -> f64 {
    let n = rgb.len() as f64;
    let mean = rgb.iter().map(|&c| f64::from(c)).sum::<f64>() / n;
    rgb.iter()
        .map(|&c| (f64::from(c) - mean).powi(2))
        .sum::<f64>()
        / n
}

#[test]
fn render_is_deterministic_centred_and_decodes() {
    let sphere = shapes::icosphere(1.0, 3);
    let opts = RenderOptions {
        width: 160,
        height: 120,
        ..Default::default()
    };
    let a = render(&sphere, &[], &opts).unwrap();
    let b = render(&sphere, &[], &opts).unwrap();
    assert_eq!(a, b);
    // The centre pixel is the grey mesh, a corner the (near-white) background.
    let c = a.pixel(80, 60);
    assert!(
        c[0].abs_diff(c[1]) < 10 && c[1].abs_diff(c[2]) < 12,
        "{c:?}"
    );
    assert!(c[0] > 60 && c[0] < 250, "{c:?}");
    let corner = a.pixel(0, 0);
    assert!(corner.iter().all(|&v| v > 240), "{corner:?}");
    assert!(variance(&a.rgb) > 100.0);
    // A ball over the sphere tints the centre.
    let balls = [Ball {
        center: [0.0; 3],
        radius: 1.1,
    }];
    let t = render(&sphere, &balls, &opts).unwrap();
    assert_ne!(t.pixel(80, 60), c);
    assert_eq!(t, render(&sphere, &balls, &opts).unwrap());
    // PNG bytes decode to the same picture, and are deterministic.
    let mut p1 = Vec::new();
    t.encode_png(&mut p1).unwrap();
    let mut p2 = Vec::new();
    t.encode_png(&mut p2).unwrap();
    assert_eq!(p1, p2);
    let (w, h, rgb) = decode_png(&p1);
    assert_eq!((w, h), (160, 120));
    assert_eq!(rgb, t.rgb);
}

#[test]
fn render_side_by_side_and_views() {
    let torus = shapes::torus(2.0, 0.5, 48, 24);
    let balls = torus_balls();
    let opts = RenderOptions {
        width: 240,
        height: 100,
        side_by_side: true,
        up: Up::Z,
        ..Default::default()
    };
    let img = render(&torus, &balls, &opts).unwrap();
    // Left panel: grey mesh only; right panel: coloured balls.
    let sat = |p: [u8; 3]| p.iter().max().unwrap() - p.iter().min().unwrap();
    let (mut left_col, mut right_col) = (0, 0);
    for y in 0..100 {
        for x in 0..120 {
            if sat(img.pixel(x, y)) > 40 {
                left_col += 1;
            }
            if sat(img.pixel(x + 120, y)) > 40 {
                right_col += 1;
            }
        }
    }
    assert_eq!(left_col, 0);
    assert!(right_col > 500, "{right_col}");
    // Other views differ and are still deterministic; bad options are errors.
    let top = RenderOptions {
        width: 120,
        height: 100,
        azimuth: 0.0,
        elevation: 90.0,
        ..Default::default()
    };
    let a = render(&torus, &balls, &top).unwrap();
    assert_eq!(a, render(&torus, &balls, &top).unwrap());
    // From straight above, the hole of the torus shows the background.
    assert!(
        a.pixel(60, 50).iter().all(|&v| v > 200),
        "{:?}",
        a.pixel(60, 50)
    );
    for bad in [
        RenderOptions {
            width: 0,
            ..Default::default()
        },
        RenderOptions {
            ball_opacity: 1.5,
            ..Default::default()
        },
        RenderOptions {
            samples: 0,
            ..Default::default()
        },
    ] {
        assert!(matches!(
            render(&torus, &balls, &bad),
            Err(ExportError::Option(_))
        ));
    }
    // An empty scene renders the background.
    let empty = render(&TriMesh::default(), &[], &top).unwrap();
    assert!(variance(&empty.rgb) < 100.0);
}

#[test]
fn count_plot_draws_three_series() {
    let rows: Vec<CountRow> = [
        (0.00001, 410usize, 395usize, 380.0),
        (0.1, 300, 290, 280.0),
        (1.0, 120, 112, 104.0),
        (3.0, 52, 48, 45.0),
    ]
    .into_iter()
    .map(CountRow::from)
    .collect();
    let img = render_counts(&rows, 800, 500).unwrap();
    let has = |c: [u8; 3]| img.rgb.chunks(3).any(|p| p == c);
    assert!(has([230, 120, 30]) && has([40, 100, 200]) && has([40, 150, 70]));
    let d = scratch("plot");
    let p = d.join("counts.png");
    export::plot_counts(&rows, &p, &[]).unwrap();
    let (w, h, rgb) = decode_png(&std::fs::read(&p).unwrap());
    assert_eq!((w, h), (800, 500));
    assert_eq!(rgb, img.rgb);
    std::fs::remove_dir_all(&d).unwrap();
}

/// Candidate balls of a data mesh and a cover of them at `percent`.
fn covered(rel: &str, percent: f64) -> (TriMesh, Vec<Ball>, Vec<Ball>) {
    let s = Settings {
        offset: ballcover::settings::Offset::Percent(percent),
        ..Settings::default()
    };
    let m = mesh::load(&testdata::mesh_path(rel), None, &s).unwrap();
    let v = ValidMesh::new(m, &s).unwrap();
    let c = candidates::candidates(&v, &s).unwrap();
    // The candidates are already grown by eps: the incidence grows the pole balls.
    let (poles, gens) = c.pole_balls();
    let inst = cover::incidence(&v.mesh().positions, &poles, c.stats.eps, &gens).unwrap();
    let r = cover::solve(&inst, &cover::CoverSettings::default());
    let chosen = r.chosen.iter().map(|&i| c.balls[i as usize]).collect();
    (v.mesh().clone(), c.balls, chosen)
}

#[test]
fn render_small_bunny_with_its_cover() {
    let (m, _, chosen) = covered("organic/bunny_closed_453v.obj", 3.0);
    assert!(!chosen.is_empty());
    // The cover holds every vertex (the pictures show real covers).
    for p in &m.positions {
        assert!(chosen
            .iter()
            .any(|b| ballcover::geom::dist2(*p, b.center).sqrt() <= b.radius * (1.0 + 1e-9)));
    }
    let opts = RenderOptions {
        width: 200,
        height: 150,
        up: Up::Y,
        ..Default::default()
    };
    let img = render(&m, &chosen, &opts).unwrap();
    assert!(variance(&img.rgb) > 200.0);
    assert_eq!(img, render(&m, &chosen, &opts).unwrap());
}
