//! Every way `Scene::from_polygons` / `Scene::from_json` rejects input, and the
//! polygon and vertex each rejection names.

use antipenumbra::scene::{MAX_COORDINATE, MIN_COORDINATE};
use antipenumbra::{Error, ErrorKind, Scene};

type Polygons = Vec<Vec<[f64; 3]>>;

fn at(z: f64, xy: &[[f64; 2]]) -> Vec<[f64; 3]> {
    xy.iter().map(|p| [p[0], p[1], z]).collect()
}

fn square(z: f64) -> Vec<[f64; 3]> {
    at(z, &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
}

fn light() -> Vec<[f64; 3]> {
    at(0.0, &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
}

/// The crate-level doc example: a triangle and two unit squares above it.
fn scene() -> Polygons {
    vec![light(), square(1.0), square(2.0)]
}

fn kind(polygons: Polygons) -> ErrorKind {
    match Scene::from_polygons(polygons) {
        Ok(_) => panic!("expected a rejection"),
        Err(e) => {
            // Every error has a readable message.
            assert!(!e.to_string().is_empty());
            e.kind
        }
    }
}

#[test]
fn accepted() {
    Scene::from_polygons(scene()).unwrap();
    Scene::from_polygons(vec![light(), square(1.0)]).unwrap();
}

#[test]
fn too_few_polygons() {
    assert_eq!(kind(vec![]), ErrorKind::TooFewPolygons { count: 0 });
    assert_eq!(kind(vec![light()]), ErrorKind::TooFewPolygons { count: 1 });
}

#[test]
fn too_few_vertices() {
    let mut s = scene();
    s[1].truncate(2);
    assert_eq!(
        kind(s),
        ErrorKind::TooFewVertices {
            polygon: 1,
            count: 2
        }
    );
    let mut s = scene();
    s[2].clear();
    assert_eq!(
        kind(s),
        ErrorKind::TooFewVertices {
            polygon: 2,
            count: 0
        }
    );
}

#[test]
fn non_finite() {
    let mut s = scene();
    s[1][2][0] = f64::NAN;
    assert_eq!(
        kind(s),
        ErrorKind::NonFinite {
            polygon: 1,
            vertex: 2
        }
    );
    let mut s = scene();
    s[0][1][2] = f64::NEG_INFINITY;
    s[2][0][1] = f64::INFINITY;
    assert_eq!(
        kind(s),
        ErrorKind::NonFinite {
            polygon: 0,
            vertex: 1
        }
    );
}

#[test]
fn out_of_range() {
    let mut s = scene();
    s[1][3][1] = MAX_COORDINATE * 2.0;
    assert_eq!(
        kind(s),
        ErrorKind::OutOfRange {
            polygon: 1,
            vertex: 3
        }
    );
    let mut s = scene();
    s[2][1][0] = MIN_COORDINATE / 2.0;
    assert_eq!(
        kind(s),
        ErrorKind::OutOfRange {
            polygon: 2,
            vertex: 1
        }
    );
    let mut s = scene();
    s[0][2][0] = -5e-324; // subnormal
    assert_eq!(
        kind(s),
        ErrorKind::OutOfRange {
            polygon: 0,
            vertex: 2
        }
    );
    // The bounds themselves are allowed.
    let mut s = scene();
    s[0][0][0] = MIN_COORDINATE;
    Scene::from_polygons(s).unwrap();
}

#[test]
fn repeated_vertex() {
    let mut s = scene();
    s[1].insert(2, [1.0, 0.0, 1.0]);
    assert_eq!(
        kind(s),
        ErrorKind::RepeatedVertex {
            polygon: 1,
            vertex: 2
        }
    );
    // Cyclically: the last vertex repeats as the first.
    let mut s = scene();
    s[2].insert(0, [0.0, 1.0, 2.0]);
    assert_eq!(
        kind(s),
        ErrorKind::RepeatedVertex {
            polygon: 2,
            vertex: 0
        }
    );
}

#[test]
fn collinear() {
    let mut s = scene();
    s[1] = at(1.0, &[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.5, 0.0]]);
    assert_eq!(kind(s), ErrorKind::Collinear { polygon: 1 });
    let mut s = scene();
    s[0] = vec![[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [3.0, 3.0, 3.0]];
    assert_eq!(kind(s), ErrorKind::Collinear { polygon: 0 });
}

#[test]
fn non_planar() {
    let mut s = scene();
    s[2][3][2] = 2.0 + 2.0 * f64::EPSILON;
    assert_eq!(
        kind(s),
        ErrorKind::NonPlanar {
            polygon: 2,
            vertex: 3
        }
    );
    // The plane is that of vertices 0, 1 and the first vertex off their line.
    let mut s = scene();
    s[1] = vec![
        [0.0, 0.0, 1.0],
        [0.5, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
        [0.5, 1.0, 1.0 + 1e-9],
        [0.0, 1.0, 1.0],
    ];
    assert_eq!(
        kind(s),
        ErrorKind::NonPlanar {
            polygon: 1,
            vertex: 4
        }
    );
}

#[test]
fn collinear_vertices_are_normal_input() {
    let mut s = scene();
    s[1] = at(
        1.0,
        &[
            [0.5, 0.0],
            [1.0, 0.0],
            [1.0, 0.25],
            [1.0, 0.5],
            [1.0, 1.0],
            [0.5, 1.0],
            [0.0, 1.0],
            [0.0, 0.0],
            [0.25, 0.0],
        ],
    );
    let scene = Scene::from_polygons(s).unwrap();
    assert_eq!(scene.polygon_edges(1), 3..12);
}

#[test]
fn non_convex_reflex() {
    let mut s = scene();
    s[1] = at(
        1.0,
        &[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, 0.5], [0.0, 2.0]],
    );
    assert_eq!(
        kind(s),
        ErrorKind::NonConvex {
            polygon: 1,
            vertex: 3
        }
    );
    // The reflex vertex is named even when it is in the first vertex triple.
    let mut s = scene();
    s[2] = at(
        2.0,
        &[[0.0, 0.0], [1.0, 0.5], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]],
    );
    assert_eq!(
        kind(s),
        ErrorKind::NonConvex {
            polygon: 2,
            vertex: 1
        }
    );
}

#[test]
fn non_convex_self_intersecting() {
    // A bow-tie: two turns each way.
    let mut s = scene();
    s[1] = at(1.0, &[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]);
    assert!(matches!(kind(s), ErrorKind::NonConvex { polygon: 1, .. }));
}

#[test]
fn non_convex_spike() {
    // Out along the bottom edge to x = 3, then back to 2.5: a zero turn that
    // reverses at vertex 2.
    let mut s = scene();
    s[1] = at(
        1.0,
        &[
            [0.0, 0.0],
            [2.0, 0.0],
            [3.0, 0.0],
            [2.5, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
        ],
    );
    assert_eq!(
        kind(s),
        ErrorKind::NonConvex {
            polygon: 1,
            vertex: 2
        }
    );
    // A spike going straight back through the previous vertex.
    let mut s = scene();
    s[1] = at(
        1.0,
        &[
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [1.0, 0.5],
            [0.0, 1.0],
        ],
    );
    assert_eq!(
        kind(s),
        ErrorKind::NonConvex {
            polygon: 1,
            vertex: 3
        }
    );
}

#[test]
fn non_convex_winding_more_than_once() {
    // A regular pentagon visited in the order 0, 2, 4, 1, 3: a pentagram.
    let pentagon: Vec<[f64; 2]> = (0..5)
        .map(|j| {
            let a = 0.3 + std::f64::consts::TAU * j as f64 / 5.0;
            [a.cos(), a.sin()]
        })
        .collect();
    let star: Vec<[f64; 2]> = [0, 2, 4, 1, 3].iter().map(|&j| pentagon[j]).collect();
    let big_light = at(0.0, &[[-2.0, -2.0], [2.0, -2.0], [0.0, 2.0]]);
    Scene::from_polygons(vec![big_light.clone(), at(1.0, &pentagon)]).unwrap();
    assert_eq!(
        kind(vec![big_light.clone(), at(1.0, &star)]),
        ErrorKind::NonConvex {
            polygon: 1,
            vertex: 4
        }
    );
    // A square traversed twice.
    let mut twice = square(1.0);
    twice.extend(square(1.0));
    assert!(matches!(
        kind(vec![big_light, twice]),
        ErrorKind::NonConvex { polygon: 1, .. }
    ));
}

#[test]
fn not_separated_later_polygon_touches_plane() {
    // Hole 1 tilted down to touch the light's plane at vertices 1 and 2.
    let mut s = scene();
    s[1] = vec![
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 1.0],
    ];
    assert_eq!(
        kind(s),
        ErrorKind::NotSeparated {
            plane_of: 0,
            polygon: 1,
            vertex: 1
        }
    );
    // Hole 2 touches the plane of hole 1 at its vertex 0.
    let mut s = scene();
    s[2] = vec![
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 2.0],
        [1.0, 1.0, 2.0],
        [0.0, 1.0, 1.0],
    ];
    assert_eq!(
        kind(s),
        ErrorKind::NotSeparated {
            plane_of: 1,
            polygon: 2,
            vertex: 0
        }
    );
}

#[test]
fn not_separated_later_polygon_behind() {
    // Hole 2 behind the light.
    let mut s = scene();
    s[2] = square(-1.0);
    assert_eq!(
        kind(s),
        ErrorKind::NotSeparated {
            plane_of: 0,
            polygon: 2,
            vertex: 0
        }
    );
    // Hole 2 between the light and hole 1: on the light's side of hole 1.
    let mut s = scene();
    s[2] = square(0.5);
    assert_eq!(
        kind(s),
        ErrorKind::NotSeparated {
            plane_of: 1,
            polygon: 2,
            vertex: 0
        }
    );
    // Hole 1 crossing the light's plane.
    let mut s = scene();
    s[1] = vec![
        [0.0, 0.0, 1.0],
        [1.0, 0.0, -1.0],
        [1.0, 1.0, -1.0],
        [0.0, 1.0, 1.0],
    ];
    assert_eq!(
        kind(s),
        ErrorKind::NotSeparated {
            plane_of: 0,
            polygon: 1,
            vertex: 1
        }
    );
}

#[test]
fn not_separated_light_crosses_hole_plane() {
    // The light's vertex 2 reaches beyond the plane z = 1 of hole 1 (while the
    // holes stay on one side of the light's plane -2y - z = 0).
    let mut s = scene();
    s[0] = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, -1.0, 2.0]];
    assert_eq!(
        kind(s),
        ErrorKind::NotSeparated {
            plane_of: 1,
            polygon: 0,
            vertex: 2
        }
    );
    // The light straddles the plane z = 1 - 2x of the last hole.
    let hole = vec![
        [0.0, 0.0, 1.0],
        [0.25, 0.0, 0.5],
        [0.25, 1.0, 0.5],
        [0.0, 1.0, 1.0],
    ];
    assert_eq!(
        kind(vec![light(), hole]),
        ErrorKind::NotSeparated {
            plane_of: 1,
            polygon: 0,
            vertex: 1
        }
    );
}

fn parse_error(text: &str) -> String {
    match Scene::from_json(text) {
        Err(Error {
            kind: ErrorKind::Parse { message },
        }) => message,
        other => panic!("expected a parse error for {text:?}, got {other:?}"),
    }
}

#[test]
fn malformed_json() {
    let m = parse_error("{\"polygons\": [\n  [[0, 0, 0], [1, 0, 0], [0, 1 0]]\n]}");
    assert!(m.contains("line 2 column"), "{m}");
    let m = parse_error("not json");
    assert!(m.contains("line 1"), "{m}");
    let m = parse_error(
        r#"{"polygons": [[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 1], [1, 0], [1, 1, 1]]]}"#,
    );
    assert!(
        m.contains("polygon 1, vertex 1 has 2 coordinate(s), expected 3"),
        "{m}"
    );
    let m = parse_error(r#"{"lights": []}"#);
    assert!(m.contains("polygons"), "{m}");
    parse_error("{\"polygons\": [[[0, 0, 0], [1, 0, 0], [0, 1, null]]]}");
    parse_error("{\"polygons\": [[[0, 0, 0], [1, 0, 0], [0, 1, 0, 5]]]}");
    parse_error("{\"polygons\": [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]]");
    parse_error("[]");
    parse_error("\u{0}");
}

#[test]
fn json_validation_errors_are_not_parse_errors() {
    let text = r#"{"name": "bad", "polygons": [[[0, 0, 0], [1, 0, 0], [0, 1, 0]],
        [[0, 0, 1], [1, 0, 1], [1, 1, 1], [1, 1, 1]]]}"#;
    assert_eq!(
        Scene::from_json(text).unwrap_err().kind,
        ErrorKind::RepeatedVertex {
            polygon: 1,
            vertex: 3
        }
    );
}

#[test]
fn messages_name_polygon_and_vertex() {
    let mut s = scene();
    s[2][1][0] = f64::NAN;
    let text = Scene::from_polygons(s).unwrap_err().to_string();
    assert!(
        text.contains("polygon 2") && text.contains("vertex 1"),
        "{text}"
    );
    let mut s = scene();
    s[2] = square(-1.0);
    let text = Scene::from_polygons(s).unwrap_err().to_string();
    assert!(
        text.contains("polygon 2") && text.contains("polygon 0"),
        "{text}"
    );
}
