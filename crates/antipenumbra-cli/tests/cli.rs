//! Integration tests: run the built `antipenumbra` binary and read what it
//! prints.
//!
//! The JSON documents are read into this file's own structs (not the CLI's
//! wire types), so a renamed or retyped field fails here. Unknown fields are
//! allowed, so that fields can be added; fields that may be `null` are checked
//! for presence separately, since serde treats a missing `Option` as `None`.
//!
//! Beyond the schema, the tests check that the numbers mean what the schema
//! says: the edges are the input's, the counts agree with each other, and each
//! extremal line and witness is a line that (up to rounding) meets the edges it
//! names and passes through every polygon.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};

use serde::Deserialize;
use serde_json::Value;

mod common;
use common::{bin, cross, dot, norm, run, sub};

// ---------------------------------------------------------------------------
// Scenes made here, so the tests do not depend on anyone else's files.

/// A triangle light and two unit squares above it: lines stab it (the library
/// docs' example).
const STACK: &str = r#"{"polygons": [
  [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
  [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],
  [[0, 0, 2], [1, 0, 2], [1, 1, 2], [0, 1, 2]]
]}"#;

/// Two unit squares, then a square far to the side: lines through the first
/// two reach `z = 2` at `x` in `[-1, 2]`, so none reaches `x` in `[5, 6]`.
const BLOCKED: &str = r#"{"polygons": [
  [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
  [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],
  [[5, 0, 2], [6, 0, 2], [6, 1, 2], [5, 1, 2]]
]}"#;

/// No two planes parallel, no common line: generic VV and VEE lines.
const GENERIC: &str = r#"{"polygons": [
  [[0, 0, 0], [2, 0, 0], [0, 2, 0]],
  [[1, 0, 1], [2, 1, 1], [1, 2, 1], [0, 1, 1]],
  [[0, 0, 2], [2, 0, 2.5], [2, 2, 2.5], [0, 2, 2]]
]}"#;

/// Polygon 1 has a dent at vertex 3, its only reflex vertex.
const NON_CONVEX: &str = r#"{"polygons": [
  [[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]],
  [[0, 0, 1], [2, 0, 1], [2, 2, 1], [1, 0.5, 1], [0, 2, 1]],
  [[0, 0, 2], [2, 0, 2], [2, 2, 2], [0, 2, 2]]
]}"#;

/// Cut off in the middle.
/// The README's tilted scene: pencils on polytope edges, degenerate swaths.
const TILTED: &str = r#"{"polygons": [
  [[0, 0, 0], [2, 0, 0], [0, 2, 0]],
  [[1, 0, 1], [2, 1, 1], [1, 2, 1], [0, 1, 1]],
  [[0, 0, 2], [2, 0, 2.5], [2, 2, 2.5], [0, 2, 2]]
]}"#;

const MALFORMED: &str = r#"{"polygons": [[[0, 0, 0], [1, 0, 0], [0, 1"#;

/// The examples the README and the docs refer to.
const EXAMPLES: [&str; 4] = [
    "fig16-triangle-three-quads.json",
    "nine-polygons.json",
    "doorways-parallel.json",
    "doorways-perpendicular.json",
];

// ---------------------------------------------------------------------------
// Running the binary.

/// Runs the binary with `input` on standard input.
fn run_with_stdin(args: &[&str], input: &str) -> Output {
    let mut child = bin()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cannot run the antipenumbra binary");
    let mut stdin = child.stdin.take().unwrap();
    stdin.write_all(input.as_bytes()).unwrap();
    drop(stdin);
    child.wait_with_output().unwrap()
}

/// Writes a scene into this test target's temporary directory.
fn scene_file(name: &str, contents: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("antipenumbra-cli-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{}-{name}", std::process::id()));
    std::fs::write(&path, contents).unwrap();
    path
}

fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// Every `*.json` in the examples folder (sorted), if any.
fn example_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = match std::fs::read_dir(examples_dir()) {
        Ok(dir) => dir
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect(),
        Err(_) => Vec::new(),
    };
    files.sort();
    files
}

fn stdout(out: &Output) -> &str {
    std::str::from_utf8(&out.stdout).expect("stdout is not UTF-8")
}

fn stderr(out: &Output) -> &str {
    std::str::from_utf8(&out.stderr).expect("stderr is not UTF-8")
}

/// Asserts a zero exit status, showing stderr otherwise.
fn assert_success(out: &Output, what: &str) {
    assert_eq!(
        out.status.code(),
        Some(0),
        "{what}: exit status {:?}\nstderr:\n{}",
        out.status,
        stderr(out)
    );
}

/// Asserts exit status 2 with one `error: ...` message and nothing on stdout.
fn assert_input_error(out: &Output, what: &str) -> String {
    assert_eq!(
        out.status.code(),
        Some(2),
        "{what}: exit status {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status,
        stdout(out),
        stderr(out)
    );
    assert!(out.stdout.is_empty(), "{what}: printed {:?}", stdout(out));
    let err = stderr(out).to_string();
    assert!(err.starts_with("error: "), "{what}: stderr {err:?}");
    err
}

// ---------------------------------------------------------------------------
// The documents, as this test reads them.

#[derive(Debug, Deserialize)]
struct ComputeOut {
    scene: SceneOut,
    edges: Vec<EdgeOut>,
    polytope: PolytopeOut,
    extremal_lines: Vec<LineOut>,
    summary: SummaryOut,
    timing_ms: f64,
}

#[derive(Debug, Deserialize)]
struct SceneOut {
    polygons: usize,
    edges: usize,
}

#[derive(Debug, Deserialize)]
struct EdgeOut {
    id: usize,
    polygon: usize,
    index: usize,
    from: [f64; 3],
    to: [f64; 3],
}

#[derive(Debug, Deserialize)]
struct PolytopeOut {
    f_vector: Vec<usize>,
    vertices: usize,
    edges: usize,
    euler_characteristic: i64,
    /// Required, may be `null` (presence checked in [`check_scene`]).
    lineality: Option<[f64; 6]>,
}

#[derive(Debug, Deserialize)]
struct LineOut {
    id: usize,
    kind: String,
    edges: Vec<usize>,
    through: [[f64; 3]; 2],
    /// Read only to check that it is there and a boolean.
    #[allow(dead_code)]
    bounds_family: bool,
}

#[derive(Debug, Deserialize)]
struct SummaryOut {
    #[serde(rename = "VV")]
    vv: usize,
    #[serde(rename = "VEE")]
    vee: usize,
    #[serde(rename = "4E")]
    four_e: usize,
    degenerate: usize,
}

#[derive(Debug, Deserialize)]
struct StabOut {
    stabs: bool,
    witness: Option<WitnessOut>,
    reason: Option<String>,
}

#[derive(Debug, Deserialize)]
struct WitnessOut {
    through: [[f64; 3]; 2],
    strict: bool,
}

#[derive(Debug, Deserialize)]
struct SceneIn {
    polygons: Vec<Vec<[f64; 3]>>,
}

/// Parses stdout as one JSON document and checks that `keys` are present
/// (even when `null`).
fn parse<T: for<'de> Deserialize<'de>>(out: &Output, keys: &[&str], what: &str) -> T {
    let text = stdout(out);
    assert!(
        text.ends_with('\n'),
        "{what}: output does not end in a newline"
    );
    let value: Value = serde_json::from_str(text)
        .unwrap_or_else(|e| panic!("{what}: output is not one JSON document: {e}\n{text}"));
    for key in keys {
        assert!(
            value.get(key).is_some(),
            "{what}: no field {key:?} in {text}"
        );
    }
    serde_json::from_value(value)
        .unwrap_or_else(|e| panic!("{what}: output does not match the schema: {e}\n{text}"))
}

// ---------------------------------------------------------------------------
// Geometry for checking what the documents say.

/// A unit normal of a (planar, non-degenerate) polygon, by Newell's method.
fn normal(poly: &[[f64; 3]]) -> [f64; 3] {
    let mut n = [0.0; 3];
    for (i, &a) in poly.iter().enumerate() {
        let b = poly[(i + 1) % poly.len()];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    let l = norm(n);
    [n[0] / l, n[1] / l, n[2] / l]
}

/// Plücker coordinates of the directed line through `p` then `q`, in the
/// paper's order (the library's documented convention).
fn plucker(p: [f64; 3], q: [f64; 3]) -> [f64; 6] {
    [
        p[0] * q[1] - q[0] * p[1],
        p[0] * q[2] - q[0] * p[2],
        p[0] - q[0],
        p[1] * q[2] - q[1] * p[2],
        p[2] - q[2],
        q[1] - p[1],
    ]
}

/// The permuted inner product `a ⊙ b` (paper, equation 2).
fn side(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a[0] * b[4] + a[1] * b[5] + a[2] * b[3] + a[4] * b[0] + a[5] * b[1] + a[3] * b[2]
}

/// The size of a scene, for relative tolerances.
fn scale(scene: &SceneIn) -> f64 {
    scene
        .polygons
        .iter()
        .flatten()
        .flat_map(|p| p.iter())
        .fold(1.0f64, |m, &c| m.max(c.abs()))
}

const TOL: f64 = 1e-7;

/// Whether `x` lies on the plane of `poly`, up to `TOL * size`.
fn on_plane(x: [f64; 3], poly: &[[f64; 3]], size: f64) -> bool {
    dot(normal(poly), sub(x, poly[0])).abs() <= TOL * size
}

/// Where the line through `p`, `q` crosses the plane of `poly`.
fn cross_plane(p: [f64; 3], q: [f64; 3], poly: &[[f64; 3]]) -> [f64; 3] {
    let n = normal(poly);
    let d = sub(q, p);
    let t = dot(n, sub(poly[0], p)) / dot(n, d);
    [p[0] + t * d[0], p[1] + t * d[1], p[2] + t * d[2]]
}

/// Whether `x` (in the plane of the convex `poly`) lies in the closed polygon,
/// up to `TOL * size`.
fn in_polygon(x: [f64; 3], poly: &[[f64; 3]], size: f64) -> bool {
    let n = normal(poly);
    let sides: Vec<f64> = (0..poly.len())
        .map(|i| {
            let a = poly[i];
            let b = poly[(i + 1) % poly.len()];
            let e = sub(b, a);
            dot(n, cross(e, sub(x, a))) / norm(e)
        })
        .collect();
    let tol = TOL * size;
    sides.iter().all(|&s| s >= -tol) || sides.iter().all(|&s| s <= tol)
}

/// Whether the line through `p`, `q` meets the line through `a`, `b` (they
/// are coplanar), up to rounding.
fn meets(p: [f64; 3], q: [f64; 3], a: [f64; 3], b: [f64; 3], size: f64) -> bool {
    let d = sub(q, p);
    let e = sub(b, a);
    let triple = dot(cross(d, e), sub(a, p));
    triple.abs() <= TOL * norm(d) * norm(e) * size
}

/// Checks that the line through `through` passes through every polygon.
fn assert_stabs(through: [[f64; 3]; 2], scene: &SceneIn, what: &str) {
    let size = scale(scene);
    let first = &scene.polygons[0];
    let last = scene.polygons.last().unwrap();
    assert!(
        on_plane(through[0], first, size),
        "{what}: {:?} is not on the plane of the light",
        through[0]
    );
    assert!(
        on_plane(through[1], last, size),
        "{what}: {:?} is not on the plane of the last polygon",
        through[1]
    );
    for (k, poly) in scene.polygons.iter().enumerate() {
        let x = cross_plane(through[0], through[1], poly);
        assert!(
            in_polygon(x, poly, size),
            "{what}: the line {through:?} crosses the plane of polygon {k} at {x:?}, outside it"
        );
    }
}

// ---------------------------------------------------------------------------
// Checks of whole documents.

/// Runs `compute --format json` and `stab --format json` on a scene file and
/// checks both documents against the input and against each other.
fn check_scene(path: &Path) {
    let what = path.display().to_string();
    let input: SceneIn = serde_json::from_str(&std::fs::read_to_string(path).unwrap())
        .unwrap_or_else(|e| panic!("{what}: not a scene: {e}"));
    let path_arg = path.to_str().unwrap();

    let out = run(&["compute", path_arg, "--format", "json"]);
    assert_success(&out, &what);
    let doc: ComputeOut = parse(
        &out,
        &[
            "scene",
            "edges",
            "polytope",
            "extremal_lines",
            "summary",
            "timing_ms",
        ],
        &what,
    );

    // The scene and its edges are the input's.
    let m = input.polygons.len();
    let n: usize = input.polygons.iter().map(Vec::len).sum();
    assert_eq!(doc.scene.polygons, m, "{what}: polygon count");
    assert_eq!(doc.scene.edges, n, "{what}: edge count");
    assert_eq!(doc.edges.len(), n, "{what}: edges listed");
    let mut expected = Vec::new();
    for (p, poly) in input.polygons.iter().enumerate() {
        for i in 0..poly.len() {
            expected.push((p, i, poly[i], poly[(i + 1) % poly.len()]));
        }
    }
    for (id, (edge, &(p, i, a, b))) in doc.edges.iter().zip(&expected).enumerate() {
        assert_eq!((edge.id, edge.polygon, edge.index), (id, p, i), "{what}");
        assert!(
            (edge.from, edge.to) == (a, b) || (edge.from, edge.to) == (b, a),
            "{what}: edge {id} runs {:?} -> {:?}, not between input vertices {i} and {} of polygon {p}",
            edge.from,
            edge.to,
            (i + 1) % input.polygons[p].len()
        );
    }

    // The polytope's counts agree with each other.
    let f = &doc.polytope.f_vector;
    if let Some(&f0) = f.first() {
        assert_eq!(f0, doc.polytope.vertices, "{what}: f0 is the vertex count");
    }
    if let Some(&f1) = f.get(1) {
        assert_eq!(f1, doc.polytope.edges, "{what}: f1 is the edge count");
    }
    let euler: i64 = f
        .iter()
        .enumerate()
        .map(|(i, &x)| if i % 2 == 0 { x as i64 } else { -(x as i64) })
        .sum();
    assert_eq!(doc.polytope.euler_characteristic, euler, "{what}");
    let polytope_keys = serde_json::from_str::<Value>(stdout(&out)).unwrap()["polytope"].clone();
    for key in [
        "f_vector",
        "vertices",
        "edges",
        "euler_characteristic",
        "lineality",
    ] {
        assert!(
            polytope_keys.get(key).is_some(),
            "{what}: no polytope.{key}"
        );
    }
    if let Some(l) = doc.polytope.lineality {
        // A unit point of the quadric (a real line) that every edge
        // hyperplane contains.
        let norm2: f64 = l.iter().map(|x| x * x).sum();
        assert!(
            (norm2 - 1.0).abs() < 1e-9,
            "{what}: lineality {l:?} not unit"
        );
        assert!(
            side(&l, &l).abs() < 1e-9,
            "{what}: lineality {l:?} off the quadric"
        );
        for edge in &doc.edges {
            let e = plucker(edge.from, edge.to);
            let en = e.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!(
                side(&l, &e).abs() <= 1e-9 * en,
                "{what}: lineality {l:?} is not on the hyperplane of edge {}",
                edge.id
            );
        }
    }
    assert!(doc.timing_ms >= 0.0 && doc.timing_ms.is_finite(), "{what}");

    // Every extremal line is a stabbing line meeting the edges it names.
    let size = scale(&input);
    let mut counts = [0usize; 4];
    for (k, line) in doc.extremal_lines.iter().enumerate() {
        let lw = format!("{what}: extremal line {k} ({})", line.kind);
        assert_eq!(line.id, k, "{lw}: id");
        let slot = ["VV", "VEE", "4E", "degenerate"]
            .iter()
            .position(|&s| s == line.kind)
            .unwrap_or_else(|| panic!("{lw}: unknown kind"));
        counts[slot] += 1;
        assert!(
            line.edges.windows(2).all(|w| w[0] < w[1]),
            "{lw}: edges {:?} not ascending",
            line.edges
        );
        assert!(
            line.edges.iter().all(|&e| e < n),
            "{lw}: edge id out of range"
        );
        assert_stabs(line.through, &input, &lw);
        let [p, q] = line.through;
        for &e in &line.edges {
            let edge = &doc.edges[e];
            assert!(
                meets(p, q, edge.from, edge.to, size),
                "{lw}: does not meet edge {e}"
            );
        }
        // The generic kinds are tight on exactly four edges, spread over the
        // polygons as the names say (paper, section 4). (They may still bound a
        // family: a VV line ends a family of VE lines when a polytope edge lies
        // in the quadric.)
        if line.kind != "degenerate" {
            let mut per_polygon: Vec<usize> = (0..m)
                .map(|poly| {
                    line.edges
                        .iter()
                        .filter(|&&e| doc.edges[e].polygon == poly)
                        .count()
                })
                .filter(|&c| c > 0)
                .collect();
            per_polygon.sort_unstable();
            let expected: &[usize] = match line.kind.as_str() {
                "VV" => &[2, 2],
                "VEE" => &[1, 1, 2],
                _ => &[1, 1, 1, 1],
            };
            assert_eq!(
                per_polygon, expected,
                "{lw}: edges {:?} per polygon",
                line.edges
            );
        }
    }
    let s = &doc.summary;
    assert_eq!(
        [s.vv, s.vee, s.four_e, s.degenerate],
        counts,
        "{what}: summary"
    );

    // The stabbing query agrees.
    let out = run(&["stab", path_arg, "--format", "json"]);
    assert_success(&out, &what);
    let stab = check_stab_doc(&out, &input, &what);
    assert_eq!(
        stab.stabs,
        !doc.extremal_lines.is_empty(),
        "{what}: a stabbing line exists exactly when an extremal one does"
    );
}

/// Parses and checks a `stab --format json` document.
fn check_stab_doc(out: &Output, input: &SceneIn, what: &str) -> StabOut {
    let doc: StabOut = parse(out, &["stabs", "witness", "reason"], what);
    if doc.stabs {
        let w = doc
            .witness
            .as_ref()
            .unwrap_or_else(|| panic!("{what}: stabs without a witness"));
        assert!(doc.reason.is_none(), "{what}: a reason although it stabs");
        assert_stabs(w.through, input, &format!("{what}: witness"));
    } else {
        assert!(
            doc.witness.is_none(),
            "{what}: a witness although none stabs"
        );
        let reason = doc.reason.as_deref();
        assert!(
            matches!(reason, Some("empty-polytope" | "misses-quadric")),
            "{what}: reason {reason:?}"
        );
    }
    doc
}

// ---------------------------------------------------------------------------
// The tests.

#[test]
fn compute_json_on_a_made_scene() {
    check_scene(&scene_file("stack.json", STACK));
}

#[test]
fn compute_json_on_a_generic_scene() {
    check_scene(&scene_file("generic.json", GENERIC));
}

#[test]
fn compute_json_on_a_blocked_scene() {
    check_scene(&scene_file("blocked.json", BLOCKED));
}

#[test]
fn compute_json_on_every_example() {
    let files = example_files();
    for name in EXAMPLES {
        if !files.iter().any(|f| f.ends_with(name)) {
            eprintln!("note: example {name} is not there yet");
        }
    }
    for path in &files {
        check_scene(path);
    }
}

/// Every swath class of the shipped examples (the perpendicular doorways:
/// two two-parameter families) and of the README's tilted scene (pencils,
/// degenerate swaths) is decided exactly:
/// `exact_class` is true in the JSON, and the text summary counts no class
/// decided numerically.
#[test]
fn compute_reports_every_class_exact() {
    let mut files = example_files();
    files.push(scene_file("tilted-classes.json", TILTED));
    let mut swaths = 0;
    for path in &files {
        let what = path.display().to_string();
        let out = run(&["compute", path.to_str().unwrap(), "--format", "json"]);
        assert_success(&out, &what);
        let doc: Value = serde_json::from_str(stdout(&out)).unwrap();
        for s in doc["swaths"].as_array().unwrap() {
            assert_eq!(s["exact_class"], Value::Bool(true), "{what}: {s}");
            swaths += 1;
        }
        let out = run(&["compute", path.to_str().unwrap()]);
        assert_success(&out, &what);
        let n = doc["swaths"].as_array().unwrap().len();
        let line = format!("{n} classes decided exactly, 0 numerically");
        assert!(stdout(&out).contains(&line), "{what}: no {line:?}");
    }
    assert!(swaths > 0);
}

#[test]
fn the_readme_command_runs_on_the_shipped_example() {
    let path = examples_dir().join(EXAMPLES[0]);
    assert!(path.exists(), "{} is missing", path.display());
    let out = run(&["compute", path.to_str().unwrap()]);
    assert_success(&out, "compute (text)");
    let text = stdout(&out);
    for needle in ["polygons", "edges", "f-vector", "Extremal stabbing lines"] {
        assert!(text.contains(needle), "no {needle:?} in\n{text}");
    }
}

#[test]
fn compute_text_reports_in_the_papers_terms() {
    let path = scene_file("stack-text.json", STACK);
    let out = run(&["compute", path.to_str().unwrap(), "--format", "text"]);
    assert_success(&out, "compute --format text");
    let text = stdout(&out);
    for needle in [
        "3 polygons",
        "n = 11 edges",
        "f-vector",
        "Extremal stabbing lines",
        "VV",
        "VEE",
        "4E",
        "degenerate",
        "through",
    ] {
        assert!(text.contains(needle), "no {needle:?} in\n{text}");
    }
    // The default format is text.
    let default = run(&["compute", path.to_str().unwrap()]);
    assert_success(&default, "compute");
    assert!(stdout(&default).contains("Extremal stabbing lines"));
}

#[test]
fn stab_finds_a_witness() {
    let path = scene_file("stack-stab.json", STACK);
    let input: SceneIn = serde_json::from_str(STACK).unwrap();
    let out = run(&["stab", path.to_str().unwrap(), "--format", "json"]);
    assert_success(&out, "stab");
    let doc = check_stab_doc(&out, &input, "stab");
    assert!(doc.stabs);
    assert!(doc.witness.unwrap().strict, "the stack has interior lines");

    let out = run(&["stab", path.to_str().unwrap()]);
    assert_success(&out, "stab (text)");
    assert!(stdout(&out).contains("A line stabs"), "{}", stdout(&out));
}

#[test]
fn stab_without_a_line_succeeds_and_says_why() {
    let path = scene_file("blocked-stab.json", BLOCKED);
    let input: SceneIn = serde_json::from_str(BLOCKED).unwrap();
    let out = run(&["stab", path.to_str().unwrap(), "--format", "json"]);
    assert_success(&out, "stab");
    let doc = check_stab_doc(&out, &input, "stab");
    assert!(!doc.stabs);

    let out = run(&["stab", path.to_str().unwrap()]);
    assert_success(&out, "stab (text)");
    let text = stdout(&out);
    assert!(text.contains("No line stabs"), "{text}");
    assert!(
        text.contains("empty-polytope") || text.contains("misses-quadric"),
        "{text}"
    );
}

#[test]
fn scene_from_standard_input() {
    let out = run_with_stdin(&["compute", "-", "--format", "json"], STACK);
    assert_success(&out, "compute -");
    let doc: ComputeOut = parse(&out, &["scene"], "compute -");
    assert_eq!(doc.scene.polygons, 3);

    let out = run_with_stdin(&["stab", "-", "--format", "json"], STACK);
    assert_success(&out, "stab -");
    let doc: StabOut = parse(&out, &["stabs", "witness", "reason"], "stab -");
    assert!(doc.stabs);
}

#[test]
fn malformed_json_is_an_input_error() {
    let path = scene_file("malformed.json", MALFORMED);
    for command in ["compute", "stab"] {
        let out = run(&[command, path.to_str().unwrap(), "--format", "json"]);
        let err = assert_input_error(&out, command);
        assert!(err.contains("malformed.json"), "names the file: {err}");
        assert!(err.contains("line"), "gives the position: {err}");
    }
    let out = run_with_stdin(&["compute", "-"], MALFORMED);
    let err = assert_input_error(&out, "compute -");
    assert!(err.contains("<stdin>"), "{err}");
}

#[test]
fn non_convex_polygon_is_an_input_error_naming_polygon_and_vertex() {
    let path = scene_file("non-convex.json", NON_CONVEX);
    for command in ["compute", "stab"] {
        let out = run(&[command, path.to_str().unwrap()]);
        let err = assert_input_error(&out, command);
        assert!(err.contains("non-convex.json"), "names the file: {err}");
        assert!(err.contains("polygon 1"), "names the polygon: {err}");
        assert!(err.contains("vertex 3"), "names the vertex: {err}");
        assert!(err.contains("convex"), "says what is wrong: {err}");
    }
}

#[test]
fn missing_file_is_an_input_error_naming_it() {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("no-such-dir/no-such-scene.json");
    for command in ["compute", "stab"] {
        let out = run(&[command, path.to_str().unwrap()]);
        let err = assert_input_error(&out, command);
        assert!(
            err.contains(path.to_str().unwrap()),
            "names the file: {err}"
        );
        assert!(err.contains("cannot read"), "{err}");
    }
}

#[test]
fn usage_errors_exit_with_status_2() {
    let out = run(&["compute", "x.json", "--format", "xml"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let out = run(&["compute"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let out = run(&["frobnicate"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let out = run(&["--help"]);
    assert_success(&out, "--help");
    assert!(stdout(&out).contains("compute") && stdout(&out).contains("stab"));
}

#[test]
fn closed_standard_output_is_not_an_error() {
    let path = scene_file("stack-pipe.json", STACK);
    let mut child = bin()
        .args(["compute", path.to_str().unwrap(), "--format", "json"])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Close the reading end at once: the binary finds a broken pipe when it
    // writes (or, if it was quicker, wrote into the pipe's buffer): both are
    // success.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_success(&out, "compute with stdout closed");
    assert!(out.stderr.is_empty(), "{}", stderr(&out));
}

// ---------------------------------------------------------------------------
// `view` and the antiumbra of `compute`.

#[derive(Debug, Deserialize)]
struct ViewsOut {
    views: Vec<ViewOut>,
}

#[derive(Debug, Deserialize)]
struct ViewOut {
    point: [f64; 3],
    region: String,
    fraction: f64,
    visible: Vec<[f64; 3]>,
    aspect: Vec<AspectOut>,
    corners: Vec<Value>,
}

#[derive(Debug, Deserialize)]
struct AspectOut {
    edge: usize,
    polygon: usize,
}

#[derive(Debug, Deserialize)]
struct ComputeWithAntiumbra {
    edges: Vec<EdgeOut>,
    antiumbra: AntiumbraOut,
}

#[derive(Debug, Deserialize)]
struct AntiumbraOut {
    halfspaces: Vec<HalfspaceOut>,
    empty: bool,
    bounded: bool,
    depth: f64,
    vertices: Vec<[f64; 3]>,
    faces: Vec<Vec<usize>>,
    face_halfspaces: Vec<Option<usize>>,
}

#[derive(Debug, Deserialize)]
struct HalfspaceOut {
    normal: [f64; 3],
    offset: f64,
    light_vertex: Option<usize>,
    edge: Option<usize>,
    irredundant: bool,
}

/// The centroid and the forward unit normal of the last polygon.
fn last_frame(scene: &SceneIn) -> ([f64; 3], [f64; 3]) {
    let last = scene.polygons.last().unwrap();
    let k = last.len() as f64;
    let c: [f64; 3] = std::array::from_fn(|j| last.iter().map(|p| p[j]).sum::<f64>() / k);
    let mut n = normal(last);
    if dot(n, sub(scene.polygons[0][0], c)) > 0.0 {
        n = [-n[0], -n[1], -n[2]];
    }
    (c, n)
}

/// Observers beyond the last hole of a scene: along its normal and around it.
fn observers(scene: &SceneIn) -> Vec<[f64; 3]> {
    let (c, n) = last_frame(scene);
    let size = scale(scene);
    let mut out = Vec::new();
    for t in [0.05, 0.3, 1.0, 3.0] {
        for (dx, dy, dz) in [
            (0.0, 0.0, 0.0),
            (0.4, 0.0, 0.1),
            (0.0, -0.3, 0.2),
            (0.7, 0.7, -0.7),
        ] {
            let p = [
                c[0] + t * size * n[0] + dx * size,
                c[1] + t * size * n[1] + dy * size,
                c[2] + t * size * n[2] + dz * size,
            ];
            if dot(sub(p, c), n) > 1e-9 * size {
                out.push(p);
            }
        }
    }
    out
}

/// Checks a `view --format json` document against the scene and its edges.
fn check_views(
    doc: &ViewsOut,
    points: &[[f64; 3]],
    scene: &SceneIn,
    edges: &[EdgeOut],
    what: &str,
) {
    let size = scale(scene);
    assert_eq!(doc.views.len(), points.len(), "{what}: one view per point");
    for (v, p) in doc.views.iter().zip(points) {
        assert_eq!(&v.point, p, "{what}");
        assert!((0.0..=1.0).contains(&v.fraction), "{what}: {v:?}");
        match v.region.as_str() {
            "umbra" => assert!(v.visible.is_empty() && v.fraction == 0.0, "{what}: {v:?}"),
            "antiumbra" => assert_eq!(v.fraction, 1.0, "{what}: {v:?}"),
            "antipenumbra" => assert!(!v.visible.is_empty() && v.fraction < 1.0, "{what}: {v:?}"),
            other => panic!("{what}: region {other:?}"),
        }
        assert_eq!(v.corners.len(), v.visible.len(), "{what}");
        for c in &v.corners {
            assert!(
                c.get("light_vertex").is_some_and(Value::is_u64)
                    || c.get("meet")
                        .is_some_and(|m| m.as_array().is_some_and(|a| a.len() == 2)),
                "{what}: corner {c}"
            );
        }
        let light = &scene.polygons[0];
        for &q in &v.visible {
            assert!(
                on_plane(q, light, size),
                "{what}: {q:?} off the light's plane"
            );
            assert!(
                in_polygon(q, light, size),
                "{what}: {q:?} outside the light"
            );
        }
        if v.visible.len() >= 2 {
            assert_eq!(v.aspect.len(), v.visible.len(), "{what}");
        }
        for (i, a) in v.aspect.iter().enumerate() {
            let e = &edges[a.edge];
            assert_eq!(e.polygon, a.polygon, "{what}");
            // Both ends of side i lie on the plane through the point and the edge.
            let k = v.visible.len();
            for q in [v.visible[i], v.visible[(i + 1) % k]] {
                let (u, w, z) = (sub(e.from, v.point), sub(e.to, v.point), sub(q, v.point));
                let d = dot(cross(u, w), z).abs() / (norm(u) * norm(w) * norm(z));
                assert!(
                    d < TOL,
                    "{what}: side {i} is off the plane of edge {}",
                    a.edge
                );
            }
        }
    }
}

#[test]
fn view_json_on_every_example() {
    let files = example_files();
    assert!(!files.is_empty());
    for path in files {
        let what = path.display().to_string();
        let input: SceneIn =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let compute = run(&["compute", path.to_str().unwrap(), "--format", "json"]);
        assert_success(&compute, &what);
        let doc: ComputeWithAntiumbra = parse(&compute, &["antiumbra"], &what);
        let points = observers(&input);
        let list = serde_json::to_string(&points).unwrap();
        let file = scene_file(
            &format!(
                "points-{}.json",
                path.file_stem().unwrap().to_str().unwrap()
            ),
            &list,
        );
        let out = run(&[
            "view",
            path.to_str().unwrap(),
            "--points",
            file.to_str().unwrap(),
            "--format",
            "json",
        ]);
        assert_success(&out, &what);
        let views: ViewsOut = parse(&out, &["views"], &what);
        check_views(&views, &points, &input, &doc.edges, &what);
        // The same through --point, one by one, in text.
        let p = points[0];
        let arg = format!("{},{},{}", p[0], p[1], p[2]);
        let out = run(&["view", path.to_str().unwrap(), "--point", &arg]);
        assert_success(&out, &what);
        assert!(stdout(&out).contains("Point 0"), "{what}: {}", stdout(&out));
        assert!(
            stdout(&out).contains(views.views[0].region.as_str()),
            "{what}"
        );
    }
}

#[test]
fn view_regions_on_a_made_scene() {
    // A unit light square under a unit hole at z = 1.
    let scene = r#"{"polygons": [
      [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
      [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
    ]}"#;
    let path = scene_file("view-squares.json", scene);
    let input: SceneIn = serde_json::from_str(scene).unwrap();
    let out = run(&[
        "view",
        path.to_str().unwrap(),
        "--point",
        "0.5,0.5,2",
        "--point",
        "1.5,0.5,2",
        "--point",
        "-3,0.5,2",
        "--point",
        "2,2,2",
        "--format",
        "json",
    ]);
    assert_success(&out, "view");
    let doc: ViewsOut = parse(&out, &["views"], "view");
    let regions: Vec<&str> = doc.views.iter().map(|v| v.region.as_str()).collect();
    assert_eq!(
        regions,
        ["antiumbra", "antipenumbra", "umbra", "antipenumbra"]
    );
    assert!((doc.views[1].fraction - 0.5).abs() < 1e-12);
    // From (2, 2, 2) only the light's corner (0, 0, 0) is seen: a grazing view.
    assert_eq!(doc.views[3].visible, vec![[0.0, 0.0, 0.0]]);
    assert!(doc.views[1].aspect.iter().any(|a| a.polygon == 1));
    let compute = run(&["compute", path.to_str().unwrap(), "--format", "json"]);
    let edges: ComputeWithAntiumbra = parse(&compute, &["antiumbra"], "compute");
    let points = [
        [0.5, 0.5, 2.0],
        [1.5, 0.5, 2.0],
        [-3.0, 0.5, 2.0],
        [2.0, 2.0, 2.0],
    ];
    check_views(&doc, &points, &input, &edges.edges, "view");
    // Text names the regions; the scene may come from standard input.
    let out = run_with_stdin(
        &["view", "-", "--point", "-3,0.5,2", "--point", "0.5,0.5,2"],
        scene,
    );
    assert_success(&out, "view -");
    let text = stdout(&out);
    assert!(text.contains("umbra, sees none of the light"), "{text}");
    assert!(text.contains("antiumbra, sees all of the light"), "{text}");
}

#[test]
fn view_bad_points_are_input_errors() {
    let path = scene_file("view-bad.json", STACK);
    let p = path.to_str().unwrap();
    for (args, needle) in [
        (vec!["view", p, "--point", "1,2"], "X,Y,Z"),
        (vec!["view", p, "--point", "a,b,c"], "X,Y,Z"),
        (
            vec!["view", p, "--point", "0.2,0.2,1.5"],
            "not beyond the last hole",
        ),
        (
            vec!["view", p, "--point", "0.2,0.2,2"],
            "not beyond the last hole",
        ),
        (
            vec!["view", p, "--point", "0.2,0.2,3", "--point", "0.2,0.2,-1"],
            "point 1",
        ),
        (vec!["view", p], "--point"),
    ] {
        let out = run(&args);
        let err = assert_input_error(&out, &format!("{args:?}"));
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let bad = scene_file("view-bad-points.json", "[[0, 0], [1, 2, 3]]");
    let out = run(&["view", p, "--points", bad.to_str().unwrap()]);
    let err = assert_input_error(&out, "bad points file");
    assert!(
        err.contains(bad.to_str().unwrap()) && err.contains("array of points"),
        "{err}"
    );
    let out = run(&["view", p, "--points", "/nonexistent/points.json"]);
    let err = assert_input_error(&out, "missing points file");
    assert!(err.contains("/nonexistent/points.json"), "{err}");
    // Refused before anything is read.
    let out = run(&["view", "-", "--points", "-"]);
    let err = assert_input_error(&out, "both from stdin");
    assert!(err.contains("standard input"), "{err}");
}

#[test]
fn compute_json_reports_the_antiumbra() {
    // A 3×3 light under a unit hole: the antiumbra is the pyramid over the hole
    // with apex (1.5, 1.5, 1.5), of volume 1/6.
    let scene = r#"{"polygons": [
      [[0, 0, 0], [3, 0, 0], [3, 3, 0], [0, 3, 0]],
      [[1, 1, 1], [2, 1, 1], [2, 2, 1], [1, 2, 1]]
    ]}"#;
    let path = scene_file("antiumbra-pyramid.json", scene);
    let out = run(&["compute", path.to_str().unwrap(), "--format", "json"]);
    assert_success(&out, "compute");
    let doc: ComputeWithAntiumbra = parse(&out, &["antiumbra"], "compute");
    let a = &doc.antiumbra;
    assert!(!a.empty && a.bounded);
    // Default depth: twice the extent along the normal (1).
    assert_eq!(a.depth, 2.0);
    assert_eq!(a.halfspaces.len(), 1 + 2 * 4);
    assert!(a.halfspaces[0].light_vertex.is_none() && a.halfspaces[0].edge.is_none());
    assert_eq!(a.halfspaces.iter().filter(|h| h.irredundant).count(), 5);
    for h in &a.halfspaces[1..] {
        assert!(h.light_vertex.unwrap() < 4 && doc.edges[h.edge.unwrap()].polygon == 1);
        assert!((norm(h.normal) - 1.0).abs() < 1e-12);
    }
    assert_eq!(a.vertices.len(), 5);
    assert_eq!(a.faces.len(), 5);
    assert_eq!(a.face_halfspaces.len(), a.faces.len());
    assert!(a.vertices.contains(&[1.5, 1.5, 1.5]));
    for v in &a.vertices {
        for h in &a.halfspaces {
            assert!(dot(h.normal, *v) <= h.offset + 1e-12, "{v:?} outside {h:?}");
        }
    }
    let mut volume = 0.0;
    for f in &a.faces {
        let o = a.vertices[f[0]];
        for i in 1..f.len() - 1 {
            let (p, q) = (sub(a.vertices[f[i]], o), sub(a.vertices[f[i + 1]], o));
            volume += dot(sub(o, a.vertices[0]), cross(p, q));
        }
    }
    assert!((volume / 6.0 - 1.0 / 6.0).abs() < 1e-12, "{}", volume / 6.0);

    // --depth clips the slab; a bad depth is an input error.
    let out = run(&[
        "compute",
        path.to_str().unwrap(),
        "--format",
        "json",
        "--depth",
        "0.25",
    ]);
    assert_success(&out, "compute --depth");
    let doc: ComputeWithAntiumbra = parse(&out, &["antiumbra"], "compute --depth");
    assert_eq!(doc.antiumbra.depth, 0.25);
    assert_eq!(doc.antiumbra.vertices.len(), 8);
    assert!(doc.antiumbra.face_halfspaces.contains(&None));
    assert!(doc.antiumbra.vertices.iter().all(|v| v[2] <= 1.25 + 1e-12));
    for bad in ["-1", "0", "x"] {
        let out = run(&["compute", path.to_str().unwrap(), "--depth", bad]);
        assert_eq!(
            out.status.code(),
            Some(2),
            "--depth {bad}: {}",
            stderr(&out)
        );
    }
    // Text mentions it.
    let out = run(&["compute", path.to_str().unwrap()]);
    assert!(stdout(&out).contains("Antiumbra"), "{}", stdout(&out));
    // A blocked scene's antiumbra is empty.
    let path = scene_file("antiumbra-blocked.json", BLOCKED);
    let out = run(&["compute", path.to_str().unwrap(), "--format", "json"]);
    let doc: ComputeWithAntiumbra = parse(&out, &["antiumbra"], "compute blocked");
    assert!(doc.antiumbra.empty && doc.antiumbra.vertices.is_empty());
}
