//! `antipenumbra pvs --lines closed|open` through the built binary: the
//! option parses, the output names its convention, the open PVS lies inside
//! the closed one, and bad values or combinations exit with status 2.

use serde_json::Value;

mod common;
use common::run;

fn visible(doc: &Value) -> Vec<Vec<u64>> {
    serde_json::from_value(doc["visible"].clone()).expect("visible lists")
}

#[test]
fn pvs_lines_open_through_the_binary() {
    let dir = std::env::temp_dir().join(format!("ap-pvs-lines-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("b.json");
    let model_s = model.to_str().unwrap();
    let out = run(&[
        "generate", "building", "--rooms", "40", "--seed", "2", "-o", model_s,
    ]);
    assert_eq!(out.status.code(), Some(0), "generate");
    let pvs = |extra: &[&str]| -> Value {
        let mut args = vec!["pvs", model_s, "--witnesses", "--threads", "1"];
        args.extend_from_slice(extra);
        let out = run(&args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "pvs {extra:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).expect("a JSON document")
    };
    let closed = pvs(&[]);
    let explicit = pvs(&["--lines", "closed"]);
    let open = pvs(&["--lines", "open"]);
    assert_eq!(closed["lines"], "closed");
    assert_eq!(explicit["lines"], "closed");
    assert_eq!(open["lines"], "open");
    assert_eq!(visible(&closed), visible(&explicit));
    for (c, (o, k)) in visible(&open).iter().zip(visible(&closed)).enumerate() {
        assert!(o.iter().all(|x| k.contains(x)), "cell {c}: open ⊄ closed");
    }
    for w in open["witnesses"].as_array().unwrap() {
        assert_eq!(w["exact"], true, "{w}");
    }
    // A bad value, and a convention for a method without one.
    let bad = run(&["pvs", model_s, "--lines", "half-open"]);
    assert_eq!(bad.status.code(), Some(2));
    let base = run(&["pvs", model_s, "--baseline", "--lines", "open"]);
    assert_eq!(base.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&base.stderr).contains("--lines open"),
        "{}",
        String::from_utf8_lossy(&base.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}
