//! Validation of the paper's preconditions on small meshes built in code:
//! one test per defect kind, plus the shapes the demo relies on.

use ballcover::mesh::{validate, DefectKind, Location, TriMesh, ValidMesh};
use ballcover::{shapes, Settings};

fn kinds(m: &TriMesh) -> Vec<DefectKind> {
    validate(m).defects.iter().map(|d| d.kind).collect()
}

fn cube() -> TriMesh {
    shapes::cuboid([0.0; 3], [1.0; 3])
}

/// Two meshes side by side, as one mesh with two shells.
fn union(a: &TriMesh, b: &TriMesh) -> TriMesh {
    let mut pos = a.positions.clone();
    pos.extend_from_slice(&b.positions);
    let off = a.positions.len() as u32;
    let mut tris = a.triangles.clone();
    tris.extend(b.triangles.iter().map(|t| t.map(|i| i + off)));
    TriMesh::from_parts(pos, tris, "union")
}

#[test]
fn cube_is_valid_with_exact_measures() {
    let r = validate(&cube());
    assert!(r.valid, "{:?}", r.defects);
    assert!(r.closed && r.manifold && r.oriented);
    assert_eq!((r.vertices, r.triangles, r.edges, r.shells), (8, 12, 18, 1));
    assert_eq!(r.genus, Some(0));
    assert!((r.volume - 1.0).abs() < 1e-15);
    assert!((r.surface_area - 6.0).abs() < 1e-12);
    assert!((r.longest_edge - 2f64.sqrt()).abs() < 1e-15);
    assert_eq!(r.bbox_longest_edge, 1.0);
}

#[test]
fn torus_and_knot_have_genus_one() {
    for m in [shapes::torus(3.0, 1.0, 30, 14), shapes::demo_shape()] {
        let r = validate(&m);
        assert!(r.valid, "{}: {:?}", r.source, r.defects);
        assert_eq!(r.genus, Some(1), "{}", r.source);
        assert!(r.volume > 0.0);
    }
}

#[test]
fn demo_shape_is_a_few_thousand_vertices_and_not_convex() {
    let m = shapes::demo_shape();
    assert!((2000..10000).contains(&m.positions.len()));
    // A convex body's volume is that of its hull; the knot fills a small
    // fraction of its bounding box.
    let r = validate(&m);
    let bbox_volume: f64 = (0..3).map(|k| r.bbox_max[k] - r.bbox_min[k]).product();
    assert!(r.volume < 0.3 * bbox_volume);
}

#[test]
fn missing_face_is_a_boundary() {
    let mut m = cube();
    m.triangles.pop();
    let r = validate(&m);
    assert!(!r.valid && !r.closed);
    let d = r
        .defect(DefectKind::BoundaryEdge)
        .expect("boundary reported");
    assert_eq!(d.count, 3);
    assert!(matches!(d.first, Location::Edge { .. }));
    assert_eq!(r.genus, None);
}

#[test]
fn flipped_cube_is_inward_and_fixable_only_on_request() {
    let mut m = cube();
    m.flip_orientation();
    assert_eq!(kinds(&m), vec![DefectKind::InwardOrientation]);
    assert!(validate(&m).only_inward());
    let exact = Settings {
        inside: ballcover::settings::InsideChoice::Exact,
        ..Settings::default()
    };
    let err = ValidMesh::new(m.clone(), &exact).unwrap_err();
    assert!(err.to_string().contains("inward"), "{err}");
    let fix = Settings {
        fix_orientation: true,
        ..exact
    };
    let v = ValidMesh::new(m.clone(), &fix).expect("fixable");
    assert!(v.report().orientation_fixed && v.report().valid);
    // By default the flip is made and reported as a repair.
    let v = ValidMesh::new(m, &Settings::default()).expect("flipped");
    assert_eq!(
        v.report().repairs[0].kind,
        ballcover::mesh::RepairKind::InwardFlipped
    );
}

#[test]
fn one_flipped_triangle_is_inconsistent_winding() {
    let mut m = cube();
    m.triangles[4].swap(1, 2);
    let r = validate(&m);
    let d = r.defect(DefectKind::InconsistentWinding).expect("winding");
    assert_eq!(d.count, 3, "each edge of the flipped triangle");
    assert!(!r.oriented);
    // Inward orientation is only judged on a consistently wound surface.
    assert!(r.defect(DefectKind::InwardOrientation).is_none());
    let fix = Settings {
        fix_orientation: true,
        inside: ballcover::settings::InsideChoice::Exact,
        ..Settings::default()
    };
    assert!(
        ValidMesh::new(m.clone(), &fix).is_err(),
        "fix-orientation never repairs winding"
    );
    // By default the face is turned to agree with its neighbours: then the
    // cube is valid again, and takes the exact path.
    let v = ValidMesh::new(m, &Settings::default()).expect("rewound");
    assert_eq!(v.inside(), ballcover::mesh::InsideMethod::Exact);
    let rep = &v.report().repairs;
    assert_eq!(
        (rep[0].kind, rep[0].count),
        (ballcover::mesh::RepairKind::FacesRewound, 1)
    );
    assert_eq!(v.mesh().triangles[4], cube().triangles[4]);
}

#[test]
fn two_cubes_are_two_shells() {
    let m = union(&cube(), &shapes::cuboid([2.0; 3], [3.0; 3]));
    let r = validate(&m);
    assert_eq!(r.shells, 2);
    assert_eq!(kinds(&m), vec![DefectKind::MultipleShells]);
    let d = r.defect(DefectKind::MultipleShells).unwrap();
    assert!(d.message.contains("2 separate shells"), "{}", d.message);
}

#[test]
fn cubes_sharing_a_corner_are_a_pinched_vertex() {
    // The second cube's corner 0 is the first cube's corner 7: weld them.
    let a = cube();
    let b = shapes::cuboid([1.0; 3], [2.0; 3]);
    let mut pos = a.positions.clone();
    pos.extend_from_slice(&b.positions[1..]);
    let remap = |i: u32| if i == 0 { 7 } else { i + 7 };
    let mut tris = a.triangles.clone();
    tris.extend(b.triangles.iter().map(|t| t.map(remap)));
    let m = TriMesh::from_parts(pos, tris, "pinched");
    let r = validate(&m);
    let d = r.defect(DefectKind::NonManifoldVertex).expect("pinch");
    assert_eq!(d.count, 1);
    assert!(
        matches!(d.first, Location::Vertex { vertex: 7, .. }),
        "{:?}",
        d.first
    );
    assert!(!r.manifold && r.closed);
}

#[test]
fn three_faces_on_an_edge_are_non_manifold() {
    let mut m = cube();
    // A fin on the edge 0-1 of the cube.
    m.positions.push([0.5, -1.0, -1.0]);
    m.triangles.push([0, 1, 8]);
    let r = validate(&m);
    let d = r
        .defect(DefectKind::NonManifoldEdge)
        .expect("non-manifold edge");
    assert_eq!(d.count, 1);
    assert!(d.message.contains("3 faces"), "{}", d.message);
    assert!(!r.manifold);
}

#[test]
fn duplicate_and_degenerate_faces_are_located() {
    let mut m = cube();
    m.triangles.push(m.triangles[0]);
    m.triangles.push([0, 0, 1]);
    m.positions.push([0.5, 0.0, 0.0]);
    m.triangles.push([0, 1, 8]);
    m.provenance.triangle_face = (0..m.triangles.len() as u32).collect();
    let r = validate(&m);
    let dup = r.defect(DefectKind::DuplicateFace).expect("duplicate");
    assert!(matches!(dup.first, Location::Face { triangle: 12, .. }));
    let rep = r
        .defect(DefectKind::RepeatedVertex)
        .expect("repeated vertex");
    assert!(matches!(rep.first, Location::Face { triangle: 13, .. }));
    let zero = r.defect(DefectKind::ZeroArea).expect("zero area");
    assert!(matches!(zero.first, Location::Face { triangle: 14, .. }));
}

#[test]
fn non_finite_coordinates_are_reported() {
    let mut m = cube();
    m.positions[3][1] = f64::NAN;
    m.positions[5][2] = f64::INFINITY;
    let d = validate(&m)
        .defect(DefectKind::NonFiniteCoordinate)
        .cloned()
        .expect("nan");
    assert_eq!(d.count, 2);
    assert!(matches!(d.first, Location::Vertex { vertex: 3, .. }));
}

#[test]
fn no_faces_and_flat_closed_surfaces() {
    let empty = TriMesh::from_parts(vec![[0.0; 3]; 4], vec![], "points");
    assert_eq!(kinds(&empty), vec![DefectKind::NoFaces]);
    // A triangle and its reverse: closed, manifold, zero volume (and a
    // duplicate face).
    let flat = TriMesh::from_parts(
        vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2], [0, 2, 1]],
        "flat",
    );
    let k = kinds(&flat);
    assert!(
        k.contains(&DefectKind::ZeroVolume) && k.contains(&DefectKind::DuplicateFace),
        "{k:?}"
    );
    let single = TriMesh::from_parts(
        vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2]],
        "one",
    );
    assert!(kinds(&single).contains(&DefectKind::BoundaryEdge));
}

#[test]
fn report_is_deterministic() {
    let m = shapes::demo_shape();
    let a = serde_json::to_string(&validate(&m)).unwrap();
    let b = serde_json::to_string(&validate(&m)).unwrap();
    assert_eq!(a, b);
}
