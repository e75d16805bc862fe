//! `antipenumbra export`: the binary writes the files the extension asks for
//! (the library's tests validate their contents), prints a summary, and
//! rejects bad arguments with exit status 2.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::run;

/// No two planes parallel, no common line.
const GENERIC: &str = r#"{"polygons": [
  [[0, 0, 0], [2, 0, 0], [0, 2, 0]],
  [[1, 0, 1], [2, 1, 1], [1, 2, 1], [0, 1, 1]],
  [[0, 0, 2], [2, 0, 2.5], [2, 2, 2.5], [0, 2, 2]]
]}"#;

fn dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("antipenumbra-export-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn scene(dir: &Path) -> String {
    let path = dir.join("generic.json");
    std::fs::write(&path, GENERIC).unwrap();
    path.to_str().unwrap().to_string()
}

fn ok(out: &Output) -> String {
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).unwrap()
}

#[test]
fn export_writes_glb_gltf_and_obj() {
    let d = dir();
    let s = scene(&d);
    let p = |name: &str| d.join(name).to_str().unwrap().to_string();

    let summary = ok(&run(&["export", &s, "-o", &p("a.glb")]));
    let glb = std::fs::read(p("a.glb")).unwrap();
    assert_eq!(&glb[0..4], b"glTF");
    assert_eq!(
        u32::from_le_bytes(glb[8..12].try_into().unwrap()) as usize,
        glb.len()
    );
    assert!(summary.contains("3 polygons"), "{summary}");
    assert!(summary.contains("a.glb"), "{summary}");

    ok(&run(&[
        "export",
        &s,
        "-o",
        &p("b.gltf"),
        "--depth",
        "2",
        "--strips",
        "4",
    ]));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p("b.gltf")).unwrap()).unwrap();
    assert_eq!(doc["asset"]["version"], "2.0");
    assert!(doc["buffers"][0]["uri"]
        .as_str()
        .unwrap()
        .starts_with("data:application/octet-stream;base64,"));

    ok(&run(&[
        "export",
        &s,
        "-o",
        &p("c.gltf"),
        "--buffer",
        "separate",
    ]));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p("c.gltf")).unwrap()).unwrap();
    assert_eq!(doc["buffers"][0]["uri"], "c.bin");
    let bin = std::fs::metadata(p("c.bin")).unwrap().len();
    assert_eq!(doc["buffers"][0]["byteLength"].as_u64().unwrap(), bin);

    ok(&run(&["export", &s, "-o", &p("d.obj"), "--behind", "0.5"]));
    let obj = std::fs::read_to_string(p("d.obj")).unwrap();
    assert!(obj.contains("mtllib d.mtl"));
    assert!(obj.lines().any(|l| l == "o light"));
    assert!(obj.lines().any(|l| l == "o hole 2"));
    assert!(obj.lines().any(|l| l.starts_with("o swath 0 ")));
    let mtl = std::fs::read_to_string(p("d.mtl")).unwrap();
    assert!(mtl.contains("newmtl light"));
}

#[test]
fn bad_export_arguments_are_input_errors() {
    let d = dir();
    let s = scene(&d);
    let png = d.join("x.png").to_str().unwrap().to_string();
    let out = run(&["export", &s, "-o", &png]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("x.png") && err.contains(".glb"), "{err}");
    assert!(!Path::new(&png).exists());

    let glb = d.join("y.glb").to_str().unwrap().to_string();
    for bad in [
        vec!["--depth", "0"],
        vec!["--behind", "-1"],
        vec!["--strips", "0"],
        vec!["--line-width", "nan"],
    ] {
        let mut args = vec!["export", s.as_str(), "-o", glb.as_str()];
        args.extend(bad.iter().copied());
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
    }
    let out = run(&["export", "/nonexistent/s.json", "-o", &glb]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/s.json"));
    assert!(!Path::new(&glb).exists());
}
