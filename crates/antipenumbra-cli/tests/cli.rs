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
use std::process::{Command, Output, Stdio};

use serde::Deserialize;
use serde_json::Value;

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

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_antipenumbra"))
}

/// Runs the binary with no standard input.
fn run(args: &[&str]) -> Output {
    bin()
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("cannot run the antipenumbra binary")
}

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

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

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
