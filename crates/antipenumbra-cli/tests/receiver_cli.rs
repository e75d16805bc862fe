//! Integration tests of `antipenumbra receiver`: the JSON document read into
//! this file's own structs (so a renamed field fails here), checked against
//! `compute --format json` of the same scene, the OBJ mesh, and bad planes.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde_json::Value;

mod common;
use common::{dot, run};

fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
        .display()
        .to_string()
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("antipenumbra-receiver-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(format!("{}-{name}", std::process::id()))
}

#[derive(Deserialize)]
struct Doc {
    plane: PlaneDoc,
    tolerance: f64,
    curves: Vec<Curve>,
    summary: Summary,
    arrangement: Option<Arr>,
}

#[derive(Deserialize)]
struct PlaneDoc {
    point: [f64; 3],
    normal: [f64; 3],
    frame: FrameDoc,
}

#[derive(Deserialize)]
struct FrameDoc {
    origin: [f64; 3],
    u: [f64; 3],
    v: [f64; 3],
    normal: [f64; 3],
}

#[derive(Deserialize)]
struct Curve {
    swath: usize,
    kind: String,
    class: String,
    conic: Value,
    ends: Option<[usize; 2]>,
    points: Vec<[f64; 3]>,
}

#[derive(Deserialize)]
struct Summary {
    curves: usize,
    segments: usize,
    conics: usize,
    penumbral: usize,
    internal: usize,
}

#[derive(Deserialize)]
struct Arr {
    faces: Vec<FaceDoc>,
    lit_triangles: usize,
}

#[derive(Deserialize)]
struct FaceDoc {
    region: String,
    lit: bool,
    aspect: Vec<AspectDoc>,
    consistent: bool,
}

#[derive(Deserialize)]
struct AspectDoc {
    edge: usize,
    polygon: usize,
}

#[test]
fn json_matches_compute() {
    let scene = example("fig16-triangle-three-quads.json");
    let mesh = tmp("fig16.obj");
    let out = run(&[
        "receiver",
        &scene,
        "--plane",
        "0,0,8,0,0,1",
        "--format",
        "json",
        "--mesh",
        mesh.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Doc = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc.plane.point, [0.0, 0.0, 8.0]);
    assert_eq!(doc.plane.normal, [0.0, 0.0, 1.0]);
    assert_eq!(doc.plane.frame.origin, [0.0, 0.0, 8.0]);
    assert_eq!(doc.plane.frame.normal, [0.0, 0.0, 1.0]);
    assert!((dot(doc.plane.frame.u, doc.plane.frame.v)).abs() < 1e-15);
    assert!(doc.tolerance > 0.0);

    let compute = run(&["compute", &scene, "--format", "json"]);
    assert!(compute.status.success());
    let c: Value = serde_json::from_slice(&compute.stdout).unwrap();
    let swaths = c["swaths"].as_array().unwrap();
    let lines = c["extremal_lines"].as_array().unwrap();
    assert_eq!(doc.curves.len(), swaths.len(), "one trace per swath");
    assert_eq!(doc.summary.curves, doc.curves.len());
    assert_eq!(doc.summary.segments + doc.summary.conics, doc.curves.len());
    assert_eq!(
        doc.summary.penumbral + doc.summary.internal,
        doc.curves.len()
    );
    for cv in &doc.curves {
        let s = &swaths[cv.swath];
        assert_eq!(s["kind"], cv.kind.as_str());
        assert_eq!(s["class"], cv.class.as_str());
        match cv.kind.as_str() {
            "VE" => assert_eq!(cv.conic, "segment"),
            "EEE" => assert_eq!(cv.conic.as_array().map(|a| a.len()), Some(6)),
            _ => {}
        }
        assert!(cv.points.len() >= 2);
        for p in &cv.points {
            assert!((p[2] - 8.0).abs() < 1e-12);
        }
        // the ends are the swath's end lines, and the first point is on the
        // first one (the line through its two reported points)
        let ends = cv.ends.expect("arc swaths have end lines");
        assert_eq!(s["ends"][0], ends[0]);
        assert_eq!(s["ends"][1], ends[1]);
        let th = &lines[ends[0]]["through"];
        let (a, b): ([f64; 3], [f64; 3]) = (
            serde_json::from_value(th[0].clone()).unwrap(),
            serde_json::from_value(th[1].clone()).unwrap(),
        );
        let t = (8.0 - a[2]) / (b[2] - a[2]);
        let x = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        assert!((x[0] - cv.points[0][0]).abs() < 1e-9 && (x[1] - cv.points[0][1]).abs() < 1e-9);
    }

    let arr = doc.arrangement.expect("--mesh implies the arrangement");
    assert!(arr.faces.iter().all(|f| f.consistent));
    assert!(arr.faces.iter().any(|f| f.region == "umbra" && !f.lit));
    for f in arr.faces.iter().filter(|f| f.lit) {
        assert!(f.aspect.len() >= 3);
        assert!(f.aspect.iter().all(|e| e.polygon <= 3 && e.edge < 15));
    }
    let obj = std::fs::read_to_string(&mesh).unwrap();
    let nv = obj.lines().filter(|l| l.starts_with("v ")).count();
    let faces: Vec<Vec<usize>> = obj
        .lines()
        .filter(|l| l.starts_with("f "))
        .map(|l| l[2..].split(' ').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(faces.len(), arr.lit_triangles);
    assert!(faces.iter().flatten().all(|&i| i >= 1 && i <= nv));
}

#[test]
fn text_report_counts() {
    let out = run(&[
        "receiver",
        &example("doorways-parallel.json"),
        "--plane",
        "5,0,0,1,0,0",
        "--arrangement",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("curves:") && text.contains("penumbral"),
        "{text}"
    );
    assert!(text.contains("Arrangement in"), "{text}");
}

#[test]
fn bad_planes_exit_2_naming_the_vertex() {
    let scene = example("fig16-triangle-three-quads.json");
    let out = run(&["receiver", &scene, "--plane", "0,0,4,0,0,1"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("polygon 3, vertex 0") && err.contains("not beyond the last hole"),
        "{err}"
    );
    let out = run(&[
        "receiver",
        &example("doorways-parallel.json"),
        "--plane",
        "0,0,8,0,0,1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("does not face the light"));
    let out = run(&["receiver", &scene, "--plane", "0,0,8"]);
    assert_eq!(out.status.code(), Some(2));
    let out = run(&["receiver", &scene, "--plane", "0,0,8,0,0,0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("normal is zero"));
}
