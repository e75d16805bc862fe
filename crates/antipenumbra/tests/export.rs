//! 3D export: the glTF output passes the Khronos glTF validator (npm package
//! `gltf-validator`, run through `tools/gltf-validate/validate.js`), the GLB
//! container and accessors are checked against the buffer by an independent
//! reader here, the OBJ output parses back with the right counts, and the
//! geometry is made of stabbing lines truncated to the requested depth range.
//!
//! The validator needs Node.js and `npm ci` in `tools/gltf-validate` (which
//! `.ci/run` does). Without them the validator tests are skipped with a
//! message, except under `CI=true`, where they fail.

use std::path::{Path, PathBuf};
use std::process::Command;

use antipenumbra::export::gltf::{self, Buffer};
use antipenumbra::export::{obj, ExportOptions, Model, PartKind};
use antipenumbra::{compute, generate, Computation, Plucker, Scene, SwathClass};
use base64::Engine as _;

mod common;
use common::{dot, sub, unit};

fn examples() -> Vec<(&'static str, Scene)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    [
        "fig16-triangle-three-quads",
        "nine-polygons",
        "three-slits",
        "doorways-parallel",
        "doorways-perpendicular",
    ]
    .into_iter()
    .map(|name| {
        let text = std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap();
        (name, Scene::from_json(&text).unwrap())
    })
    .collect()
}

fn out_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("export-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn build(scene: &Scene, c: &Computation) -> Model {
    Model::build(scene, c, &ExportOptions::default()).unwrap()
}

// ---------------------------------------------------------------------------
// the Khronos validator

fn validator_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/gltf-validate")
}

/// Whether the validator can run; when it cannot, skips outside CI and fails
/// under `CI=true`.
fn validator_available() -> bool {
    let node = Command::new("node").arg("--version").output();
    let installed = validator_dir()
        .join("node_modules/gltf-validator/package.json")
        .exists();
    let problem = match (&node, installed) {
        (Err(e), _) => Some(format!("Node.js (`node`) cannot be run: {e}")),
        (Ok(o), _) if !o.status.success() => Some("`node --version` failed".to_string()),
        (_, false) => Some(format!(
            "the npm package gltf-validator is not installed in {}",
            validator_dir().display()
        )),
        _ => None,
    };
    let Some(problem) = problem else {
        return true;
    };
    let help = "install Node.js (18 or later) and run `npm ci` in tools/gltf-validate \
                (.ci/run does this)";
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("the glTF validator is required in CI: {problem}; {help}");
    }
    eprintln!("SKIPPED glTF validation: {problem}; {help}");
    false
}

/// Runs the validator on files; returns one JSON report per file.
fn validate(files: &[PathBuf]) -> Vec<serde_json::Value> {
    let out = Command::new("node")
        .arg(validator_dir().join("validate.js"))
        .args(files)
        .output()
        .expect("node runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.code() == Some(0) || out.status.code() == Some(1),
        "the validator failed: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    let reports: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON report per line"))
        .collect();
    assert_eq!(reports.len(), files.len(), "{stdout}");
    reports
}

fn write_all_formats(dir: &Path, name: &str, model: &Model) -> Vec<PathBuf> {
    let glb = dir.join(format!("{name}.glb"));
    std::fs::write(&glb, gltf::to_glb(model)).unwrap();
    let embedded = dir.join(format!("{name}.gltf"));
    std::fs::write(&embedded, gltf::to_gltf(model, Buffer::Embedded).0).unwrap();
    let separate = dir.join(format!("{name}-separate.gltf"));
    let bin_name = format!("{name}-separate.bin");
    let (text, bin) = gltf::to_gltf(model, Buffer::External(&bin_name));
    std::fs::write(&separate, text).unwrap();
    std::fs::write(dir.join(&bin_name), bin).unwrap();
    vec![glb, embedded, separate]
}

#[test]
fn exported_gltf_passes_the_khronos_validator() {
    if !validator_available() {
        return;
    }
    let dir = out_dir();
    let mut files = Vec::new();
    for (name, scene) in examples() {
        let c = compute(&scene);
        files.extend(write_all_formats(&dir, name, &build(&scene, &c)));
    }
    // non-default options: deeper, behind the light, few strips
    let scene = generate::teller_fig16();
    let c = compute(&scene);
    let options = ExportOptions {
        depth: Some(10.0),
        behind: 0.5,
        line_width: Some(0.05),
        strips: 1,
        segments: 1,
    };
    let model = Model::build(&scene, &c, &options).unwrap();
    files.extend(write_all_formats(&dir, "fig16-options", &model));
    let reports = validate(&files);
    let mut failures = Vec::new();
    for r in &reports {
        let (errors, warnings) = (
            r["errors"].as_u64().unwrap(),
            r["warnings"].as_u64().unwrap(),
        );
        if errors > 0 || warnings > 0 {
            failures.push(format!(
                "{}: {errors} errors, {warnings} warnings: {}",
                r["file"], r["messages"]
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The harness sees errors: a GLB with a wrong accessor bound and one with a
/// truncated binary chunk are rejected.
#[test]
fn the_validator_harness_reports_errors() {
    if !validator_available() {
        return;
    }
    let dir = out_dir();
    let scene = generate::teller_fig16();
    let model = build(&scene, &compute(&scene));
    let mut bad = model.clone();
    // a vertex outside the accessor's min/max: positions moved after bounds
    let glb = gltf::to_glb(&bad);
    let (mut doc, bin) = split_glb(&glb);
    doc["accessors"][0]["max"][0] = serde_json::json!(-1e6);
    let wrong_bound = dir.join("bad-bound.glb");
    std::fs::write(&wrong_bound, join_glb(&doc, &bin)).unwrap();
    bad.parts.truncate(1);
    let mut short = gltf::to_glb(&bad);
    short.truncate(short.len() - 8);
    let len = short.len() as u32;
    short[8..12].copy_from_slice(&len.to_le_bytes());
    let truncated = dir.join("bad-truncated.glb");
    std::fs::write(&truncated, short).unwrap();
    let reports = validate(&[wrong_bound, truncated]);
    for r in &reports {
        assert!(r["errors"].as_u64().unwrap() > 0, "not rejected: {r}");
    }
    let codes = reports[0]["messages"].to_string();
    assert!(codes.contains("ACCESSOR_MAX_MISMATCH"), "{codes}");
}

// ---------------------------------------------------------------------------
// an independent reader of the GLB container

fn split_glb(glb: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let u32_at = |i: usize| u32::from_le_bytes(glb[i..i + 4].try_into().unwrap()) as usize;
    assert_eq!(&glb[0..4], b"glTF");
    assert_eq!(u32_at(4), 2, "version");
    assert_eq!(u32_at(8), glb.len(), "total length");
    let json_len = u32_at(12);
    assert_eq!(&glb[16..20], b"JSON");
    assert_eq!(json_len % 4, 0, "JSON chunk padded to 4 bytes");
    let doc: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let b = 20 + json_len;
    let bin_len = u32_at(b);
    assert_eq!(&glb[b + 4..b + 8], b"BIN\0");
    assert_eq!(bin_len % 4, 0, "BIN chunk padded to 4 bytes");
    assert_eq!(b + 8 + bin_len, glb.len());
    (doc, glb[b + 8..].to_vec())
}

fn join_glb(doc: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    let mut json = serde_json::to_vec(doc).unwrap();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out
}

/// Reads every mesh back from the document and buffer: (name, positions,
/// triangles, material name).
type ReadMesh = (String, Vec<[f32; 3]>, Vec<[u32; 3]>, String);

fn read_meshes(doc: &serde_json::Value, bin: &[u8]) -> Vec<ReadMesh> {
    let buffer_len = doc["buffers"][0]["byteLength"].as_u64().unwrap() as usize;
    assert!(buffer_len <= bin.len() && bin.len() - buffer_len < 4);
    let views = doc["bufferViews"].as_array().unwrap();
    for v in views {
        let end = v["byteOffset"].as_u64().unwrap_or(0) + v["byteLength"].as_u64().unwrap();
        assert!(end as usize <= buffer_len, "view beyond the buffer: {v}");
    }
    let accessor = |i: u64| -> (Vec<u8>, u64, &serde_json::Value) {
        let a = &doc["accessors"][i as usize];
        let v = &views[a["bufferView"].as_u64().unwrap() as usize];
        let start = v["byteOffset"].as_u64().unwrap_or(0) + a["byteOffset"].as_u64().unwrap_or(0);
        let count = a["count"].as_u64().unwrap();
        let size = match a["type"].as_str().unwrap() {
            "VEC3" => 12,
            "SCALAR" => 4,
            t => panic!("unexpected type {t}"),
        };
        assert_eq!(start % 4, 0, "accessor aligned");
        let end = start + count * size;
        let view_end = v["byteOffset"].as_u64().unwrap_or(0) + v["byteLength"].as_u64().unwrap();
        assert!(end <= view_end, "accessor beyond its view");
        (bin[start as usize..end as usize].to_vec(), count, a)
    };
    let f32s = |b: &[u8]| -> Vec<f32> {
        b.chunks(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect()
    };
    let mut out = Vec::new();
    for m in doc["meshes"].as_array().unwrap() {
        let p = &m["primitives"][0];
        assert_eq!(p["mode"].as_u64().unwrap_or(4), 4, "TRIANGLES");
        let (pb, count, pa) = accessor(p["attributes"]["POSITION"].as_u64().unwrap());
        assert_eq!(pa["componentType"], 5126);
        let pos: Vec<[f32; 3]> = f32s(&pb).chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        assert_eq!(pos.len() as u64, count);
        for j in 0..3 {
            let lo = pos.iter().map(|v| v[j]).fold(f32::INFINITY, f32::min);
            let hi = pos.iter().map(|v| v[j]).fold(f32::NEG_INFINITY, f32::max);
            assert_eq!(pa["min"][j].as_f64().unwrap(), lo as f64, "exact min");
            assert_eq!(pa["max"][j].as_f64().unwrap(), hi as f64, "exact max");
        }
        let (ib, _, ia) = accessor(p["indices"].as_u64().unwrap());
        assert_eq!(ia["componentType"], 5125);
        let idx: Vec<u32> = ib
            .chunks(4)
            .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert!(idx.iter().all(|&i| (i as usize) < pos.len()));
        let tris = idx.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        let mat = &doc["materials"][p["material"].as_u64().unwrap() as usize];
        assert_eq!(mat["doubleSided"], true);
        out.push((
            m["name"].as_str().unwrap().to_string(),
            pos,
            tris,
            mat["name"].as_str().unwrap().to_string(),
        ));
    }
    out
}

/// The GLB, the embedded `.gltf` and the separate `.gltf` carry the model
/// exactly: same names, positions, triangles and materials, and every node
/// reachable from the scene.
#[test]
fn glb_and_gltf_read_back_to_the_model() {
    for (name, scene) in examples() {
        let c = compute(&scene);
        let model = build(&scene, &c);
        let (doc, bin) = split_glb(&gltf::to_glb(&model));
        let (text, external) = gltf::to_gltf(&model, Buffer::Embedded);
        let embedded: serde_json::Value = serde_json::from_str(&text).unwrap();
        let uri = embedded["buffers"][0]["uri"].as_str().unwrap();
        let data = base64::engine::general_purpose::STANDARD
            .decode(
                uri.strip_prefix("data:application/octet-stream;base64,")
                    .unwrap(),
            )
            .unwrap();
        assert_eq!(data, external);
        let (text, ext2) = gltf::to_gltf(&model, Buffer::External("x.bin"));
        let separate: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(separate["buffers"][0]["uri"], "x.bin");
        assert_eq!(ext2, external);
        for (d, b) in [(&doc, &bin), (&embedded, &data), (&separate, &ext2)] {
            let meshes = read_meshes(d, b);
            assert_eq!(meshes.len(), model.parts.len(), "{name}");
            for (m, part) in meshes.iter().zip(&model.parts) {
                assert_eq!(m.0, part.name);
                assert_eq!(m.1, part.positions);
                assert_eq!(m.2, part.triangles);
                assert_eq!(m.3, antipenumbra::export::MATERIALS[part.material].name);
            }
            // every mesh node reachable from the scene, with the part's name
            let nodes = d["nodes"].as_array().unwrap();
            let mut seen = vec![false; nodes.len()];
            let mut stack: Vec<usize> = d["scenes"][0]["nodes"]
                .as_array()
                .unwrap()
                .iter()
                .map(|n| n.as_u64().unwrap() as usize)
                .collect();
            while let Some(n) = stack.pop() {
                assert!(!seen[n], "node {n} reached twice");
                seen[n] = true;
                if let Some(ch) = nodes[n]["children"].as_array() {
                    stack.extend(ch.iter().map(|x| x.as_u64().unwrap() as usize));
                }
                if let Some(m) = nodes[n]["mesh"].as_u64() {
                    assert_eq!(nodes[n]["name"], d["meshes"][m as usize]["name"]);
                }
            }
            assert!(seen.iter().all(|&s| s), "{name}: unreachable nodes");
        }
    }
}

// ---------------------------------------------------------------------------
// OBJ

/// Own minimal OBJ/MTL reader: objects with their material, vertex count and
/// triangles (global 1-based indices).
struct ObjRead {
    mtllib: String,
    objects: Vec<(String, String, usize)>,
    vertices: usize,
    faces: Vec<[usize; 3]>,
}

fn parse_obj(text: &str) -> ObjRead {
    let mut r = ObjRead {
        mtllib: String::new(),
        objects: Vec::new(),
        vertices: 0,
        faces: Vec::new(),
    };
    for line in text.lines() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (key, rest) = line.split_once(' ').unwrap_or((line, ""));
        match key {
            "mtllib" => r.mtllib = rest.to_string(),
            "o" => r.objects.push((rest.to_string(), String::new(), 0)),
            "usemtl" => r.objects.last_mut().unwrap().1 = rest.to_string(),
            "v" => {
                let xs: Vec<f32> = rest.split(' ').map(|x| x.parse().unwrap()).collect();
                assert_eq!(xs.len(), 3, "{line}");
                assert!(xs.iter().all(|x| x.is_finite()));
                r.vertices += 1;
                r.objects.last_mut().unwrap().2 += 1;
            }
            "f" => {
                let is: Vec<usize> = rest.split(' ').map(|x| x.parse().unwrap()).collect();
                assert_eq!(is.len(), 3, "{line}");
                r.faces.push([is[0], is[1], is[2]]);
            }
            other => panic!("unexpected OBJ statement {other:?}"),
        }
    }
    r
}

#[test]
fn obj_parses_back_with_the_right_counts() {
    for (name, scene) in examples() {
        let c = compute(&scene);
        let model = build(&scene, &c);
        let (obj_text, mtl) = obj::to_obj(&model, "scene.mtl");
        let r = parse_obj(&obj_text);
        assert_eq!(r.mtllib, "scene.mtl");
        let (nv, nt) = model.counts();
        assert_eq!(r.vertices, nv, "{name}");
        assert_eq!(r.faces.len(), nt, "{name}");
        assert!(r.faces.iter().flatten().all(|&i| i >= 1 && i <= nv));
        // one object per polygon, extremal line and swath, with readable names
        let count = |prefix: &str| r.objects.iter().filter(|o| o.0.starts_with(prefix)).count();
        assert_eq!(count("light"), 1);
        assert_eq!(count("hole "), scene.polygon_count() - 1, "{name}");
        assert_eq!(count("line "), c.extremal_lines.len(), "{name}");
        assert_eq!(count("swath "), c.swaths.len(), "{name}");
        assert_eq!(r.objects.len(), model.parts.len());
        for (id, l) in c.extremal_lines.iter().enumerate() {
            let want = format!("line {id} {}", l.kind.name());
            assert!(r.objects.iter().any(|o| o.0 == want), "{want}");
        }
        for (id, s) in c.swaths.iter().enumerate() {
            let want = format!("swath {id} {} {}", s.kind.name(), s.class.name());
            assert!(r.objects.iter().any(|o| o.0 == want), "{want}");
        }
        // every material is defined in the library, exactly once
        let defined: Vec<&str> = mtl
            .lines()
            .filter_map(|l| l.strip_prefix("newmtl "))
            .collect();
        for o in &r.objects {
            assert_eq!(defined.iter().filter(|&&d| d == o.1).count(), 1, "{}", o.1);
        }
        // faces of each object use its own vertices
        let mut start = 1;
        let mut f = 0;
        for (o, part) in r.objects.iter().zip(&model.parts) {
            for _ in 0..part.triangles.len() {
                assert!(r.faces[f].iter().all(|&i| i >= start && i < start + o.2));
                f += 1;
            }
            start += o.2;
        }
    }
}

// ---------------------------------------------------------------------------
// geometry

/// `Swath::line_at` reproduces the stored samples and gives, at dense
/// parameters, stabbing lines that meet every generator.
#[test]
fn line_at_gives_stabbing_lines_on_the_generators() {
    let mut scenes: Vec<Scene> = examples().into_iter().map(|(_, s)| s).collect();
    scenes.extend((0..40).map(|seed| generate::random_scene(seed, 3 + (seed % 4) as usize, 6)));
    let mut checked = 0;
    for scene in &scenes {
        let c = compute(scene);
        let edge_lines: Vec<Plucker> = scene
            .edges()
            .iter()
            .map(|e| Plucker::from_points(e.from, e.to).normalized())
            .collect();
        for (si, s) in c.swaths.iter().enumerate() {
            if s.family {
                assert!(s.arc.is_none() && s.line_at(scene, 0.5).is_none());
                continue;
            }
            let n = antipenumbra::swath::SAMPLES;
            for k in 1..n - 1 {
                let (_, th) = s.line_at(scene, k as f64 / (n - 1) as f64).unwrap();
                // Same curve, evaluated in scene coordinates: equal up to rounding.
                for (a, b) in th.iter().zip(&s.samples[k]) {
                    let d = sub(*a, *b);
                    let size = 1.0 + a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs()));
                    assert!(
                        d.iter().all(|v| v.abs() <= 1e-9 * size),
                        "swath {si} sample {k}: {th:?} vs {:?}",
                        s.samples[k]
                    );
                }
            }
            for k in 0..=64 {
                let t = k as f64 / 64.0;
                let Some((pl, [p, q])) = s.line_at(scene, t) else {
                    panic!("swath {si}: no line at {t}");
                };
                assert!(scene.stabs_closed(p, sub(q, p), 1e-7), "swath {si} at {t}");
                for &e in &s.edges {
                    assert!(pl.side(&edge_lines[e]).abs() < 1e-7, "swath {si} at {t}");
                }
                checked += 1;
            }
            assert!(s.line_at(scene, -0.1).is_none() && s.line_at(scene, 1.1).is_none());
        }
    }
    assert!(checked > 10_000, "{checked}");
}

/// Every strip vertex lies on a stabbing line of its swath (the segment
/// between two consecutive vertices along a ruling stays on one line), lines
/// and strips end on the planes `behind` before the light and `depth` beyond
/// the last hole, and polygons are where the scene puts them.
#[test]
fn strips_and_lines_are_truncated_to_the_depth_range() {
    for (name, scene) in examples() {
        let c = compute(&scene);
        let (depth, behind) = (3.0, 0.25);
        let options = ExportOptions {
            depth: Some(depth),
            behind,
            strips: 8,
            segments: 2,
            ..ExportOptions::default()
        };
        let model = Model::build(&scene, &c, &options).unwrap();
        let m = scene.polygon_count() - 1;
        let (a0, n0) = scene.plane(0);
        let (al, nl) = scene.plane(m);
        let (n0, nl) = (unit(n0), unit(nl));
        // signed distances: behind the light (away from the holes) and beyond
        // the last hole (away from the light)
        let toward = dot(n0, sub(scene.polygons()[m][0], a0)).signum();
        let away = dot(nl, sub(al, scene.polygons()[0][0])).signum();
        let before_light = |p: [f64; 3]| -toward * dot(n0, sub(p, a0));
        let beyond_last = |p: [f64; 3]| away * dot(nl, sub(p, al));
        let size = (0..3)
            .map(|j| {
                let xs = scene.polygons().iter().flatten().map(|v| v[j]);
                xs.clone().fold(f64::NEG_INFINITY, f64::max) - xs.fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        let tol = 1e-5 * (size + depth);
        for part in &model.parts {
            let ps: Vec<[f64; 3]> = part.positions.iter().map(|p| p.map(f64::from)).collect();
            match part.kind {
                PartKind::Light | PartKind::Hole(_) => {
                    let i = match part.kind {
                        PartKind::Hole(i) => i,
                        _ => 0,
                    };
                    assert_eq!(ps.len(), scene.polygons()[i].len());
                    for p in &ps {
                        assert!(scene.polygons()[i]
                            .iter()
                            .any(|v| sub(*p, *v).iter().all(|x| x.abs() < tol)));
                    }
                }
                PartKind::Swath { id, .. } => {
                    let s = &c.swaths[id];
                    let per = options.segments + 1;
                    assert_eq!(ps.len() % per, 0);
                    for ruling in ps.chunks(per) {
                        let (first, last) = (ruling[0], ruling[per - 1]);
                        assert!(
                            (before_light(first) - behind).abs() < tol,
                            "{name} {}",
                            part.name
                        );
                        assert!(
                            (beyond_last(last) - depth).abs() < tol,
                            "{name} {}",
                            part.name
                        );
                        // the ruling is a stabbing line meeting the generators
                        let d = sub(last, first);
                        if !s.family {
                            assert!(
                                scene.stabs_closed(first, d, 1e-4),
                                "{name} {}: ruling does not stab",
                                part.name
                            );
                        }
                        let pl = Plucker::from_points(first, last).normalized();
                        for &e in &s.edges {
                            let ed = &scene.edges()[e];
                            let el = Plucker::from_points(ed.from, ed.to).normalized();
                            assert!(pl.side(&el).abs() < 1e-4, "{name} {}", part.name);
                        }
                        for p in &ruling[1..per - 1] {
                            let off = sub(*p, first);
                            let along = dot(off, unit(d));
                            let perp = dot(off, off) - along * along;
                            assert!(perp.max(0.0).sqrt() < tol);
                        }
                    }
                    assert!(ps.len() / per >= 2);
                    if !s.family {
                        assert_eq!(ps.len() / per, options.strips + 1, "{name} {}", part.name);
                    }
                }
                PartKind::Line { id, .. } => {
                    // the prism's six vertices: three at each end, within
                    // the line width of the line
                    let [p, q] = c.extremal_lines[id].through;
                    let d = unit(sub(q, p));
                    let w = 0.003 * size;
                    for (k, v) in ps.iter().enumerate() {
                        let off = sub(*v, p);
                        let along = dot(off, d);
                        let perp = (dot(off, off) - along * along).max(0.0).sqrt();
                        assert!(perp < w, "{name} {}", part.name);
                        let x = [
                            p[0] + along * d[0],
                            p[1] + along * d[1],
                            p[2] + along * d[2],
                        ];
                        if k < 3 {
                            assert!((before_light(x) - behind).abs() < tol);
                        } else {
                            assert!((beyond_last(x) - depth).abs() < tol);
                        }
                    }
                }
            }
        }
    }
}

/// Every swath and every extremal line becomes a part with its class and
/// kind's material; penumbral and internal swaths get different materials.
#[test]
fn parts_are_named_and_coloured_by_class_and_kind() {
    let scene = generate::teller_fig16();
    let c = compute(&scene);
    let model = build(&scene, &c);
    let names: Vec<&str> = model.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names[0], "light");
    assert_eq!(names[1], "hole 1");
    let pen = c
        .swaths
        .iter()
        .position(|s| s.class == SwathClass::Penumbral)
        .unwrap();
    let int = c
        .swaths
        .iter()
        .position(|s| s.class == SwathClass::Internal)
        .unwrap();
    let mat = |id: usize| {
        model
            .parts
            .iter()
            .find(|p| matches!(p.kind, PartKind::Swath { id: i, .. } if i == id))
            .unwrap()
            .material
    };
    assert_ne!(mat(pen), mat(int));
    assert_ne!(model.parts[0].material, model.parts[1].material);
    for p in &model.parts {
        assert_eq!(p.material, antipenumbra::export::material_of(p.kind));
        assert_eq!(p.name, antipenumbra::export::part_name(p.kind));
        assert!(!p.triangles.is_empty());
    }
}

#[test]
fn bad_options_are_errors_naming_the_option() {
    let scene = generate::teller_fig16();
    let c = compute(&scene);
    let cases = [
        ExportOptions {
            depth: Some(0.0),
            ..ExportOptions::default()
        },
        ExportOptions {
            depth: Some(f64::NAN),
            ..ExportOptions::default()
        },
        ExportOptions {
            behind: -1.0,
            ..ExportOptions::default()
        },
        ExportOptions {
            line_width: Some(-0.1),
            ..ExportOptions::default()
        },
        ExportOptions {
            strips: 0,
            ..ExportOptions::default()
        },
        ExportOptions {
            segments: 0,
            ..ExportOptions::default()
        },
    ];
    let names = [
        "depth",
        "depth",
        "behind",
        "line_width",
        "strips",
        "segments",
    ];
    for (o, want) in cases.iter().zip(names) {
        let err = Model::build(&scene, &c, o).unwrap_err();
        assert!(err.to_string().contains(want), "{err}");
    }
}
