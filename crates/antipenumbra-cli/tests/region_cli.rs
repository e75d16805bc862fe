//! `antipenumbra region`: single queries and query files, text and JSON,
//! the answers against the library's, and bad input (exit status 2, the
//! query and field named).

mod common;

use std::path::{Path, PathBuf};

use antipenumbra::cells::region::{region_visibility, Aabb, RegionOptions, RegionQuery};
use antipenumbra::cells::Model;
use common::run;
use serde_json::Value;

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("antipenumbra-region-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(format!("{}-{name}", std::process::id()))
}

/// Three rooms in a row; the doorways are low in the first wall and high
/// in the second, so sight lines through both rise.
const CORRIDOR: &str = r#"{"cells": 3, "portals": [
  {"cells": [0, 1], "polygon": [[10, 1, 2], [10, 3, 2], [10, 3, 8], [10, 1, 8]]},
  {"cells": [1, 2], "polygon": [[20, 7, 2], [20, 9, 2], [20, 9, 8], [20, 7, 8]]}
]}"#;

/// The corridor model in a file of its own per test (tests run in parallel
/// threads of one process, so a shared name would race).
fn model_file(test: &str) -> PathBuf {
    let p = tmp(&format!("{test}-corridor.json"));
    std::fs::write(&p, CORRIDOR).unwrap();
    p
}

fn stdout(o: &std::process::Output) -> String {
    assert!(
        o.status.success(),
        "status {:?}, stderr {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout.clone()).unwrap()
}

#[test]
fn single_queries_in_text_and_json() {
    let m = model_file("single_queries_in_text_and_json");
    let m = m.to_str().unwrap();
    let hidden = stdout(&run(&[
        "region",
        m,
        "--from",
        "0",
        "--cell",
        "2",
        "--box",
        "22,0.5,1,29,5,9",
    ]));
    assert!(hidden.contains("hidden"), "{hidden}");
    let vis = stdout(&run(&[
        "region",
        m,
        "--from",
        "0",
        "--cell",
        "2",
        "--box",
        "21,8.5,4,23,9.8,6",
    ]));
    assert!(vis.contains("visible through portals [0, 1]"), "{vis}");
    assert!(vis.contains("checked exactly"), "{vis}");
    let json = stdout(&run(&[
        "region",
        m,
        "--from",
        "0",
        "--cell",
        "2",
        "--box",
        "21,8.5,4,23,9.8,6",
        "--from-box",
        "0.5,0,0,9,2,10",
        "--format",
        "json",
        "--prune",
        "none",
    ]));
    let d: Value = serde_json::from_str(&json).unwrap();
    let q = &d["queries"][0];
    assert_eq!(q["visible"], true);
    assert_eq!(
        q["from_box"],
        serde_json::json!([0.5, 0.0, 0.0, 9.0, 2.0, 10.0])
    );
    let w = &q["witness"];
    assert_eq!(w["portals"], serde_json::json!([0, 1]));
    assert_eq!(w["exact"], true);
    assert!(w["entry"].is_string() && w["exit"].is_string());
    assert_eq!(d["totals"]["queries"], 1);
    assert_eq!(d["totals"]["visible"], 1);
}

/// `--lines open`: the box that only the grazing line through the
/// doorways' edges touches is hidden, a box with room to spare stays
/// visible, and the JSON names the convention.
#[test]
fn open_lines_drop_grazing_contact() {
    let m = model_file("open_lines_drop_grazing_contact");
    let m = m.to_str().unwrap();
    let ask = |bx: &str, lines: &str| -> Value {
        let json = stdout(&run(&[
            "region", m, "--from", "0", "--cell", "2", "--box", bx, "--lines", lines, "--format",
            "json",
        ]));
        serde_json::from_str(&json).unwrap()
    };
    let graze = "25,8,0,26,9,10";
    let closed = ask(graze, "closed");
    assert_eq!(closed["lines"], "closed");
    assert_eq!(closed["queries"][0]["visible"], true);
    let open = ask(graze, "open");
    assert_eq!(open["lines"], "open");
    assert_eq!(open["queries"][0]["visible"], false);
    let roomy = ask("21,8.5,4,23,9.8,6", "open");
    assert_eq!(roomy["queries"][0]["visible"], true);
    assert_eq!(roomy["queries"][0]["witness"]["exact"], true);
}

#[test]
fn query_files_match_the_library() {
    let m = model_file("query_files_match_the_library");
    let boxes = [
        ([22.0, 0.5, 1.0], [29.0, 5.0, 9.0]),
        ([21.0, 8.5, 4.0], [23.0, 9.8, 6.0]),
        ([25.0, 8.0, 0.0], [26.0, 9.0, 10.0]),
        ([12.0, 1.0, 1.0], [13.0, 2.0, 2.0]),
    ];
    let mut qs = Vec::new();
    let mut docs = Vec::new();
    for (i, (lo, hi)) in boxes.iter().enumerate() {
        let cell = if i == 3 { 1 } else { 2 };
        qs.push(RegionQuery {
            from: 0,
            from_box: None,
            cell,
            region: Aabb::new(*lo, *hi),
        });
        docs.push(serde_json::json!({"from": 0, "cell": cell,
            "box": [lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]]}));
    }
    let qf = tmp("queries.json");
    std::fs::write(&qf, serde_json::json!({ "queries": docs }).to_string()).unwrap();
    let bare = tmp("bare.json");
    std::fs::write(&bare, Value::Array(docs.clone()).to_string()).unwrap();
    let model = Model::from_json(CORRIDOR).unwrap();
    let want = region_visibility(&model, &qs, &RegionOptions::default()).unwrap();
    for f in [&qf, &bare] {
        let out = stdout(&run(&[
            "region",
            m.to_str().unwrap(),
            "--queries",
            f.to_str().unwrap(),
            "--format",
            "json",
        ]));
        let d: Value = serde_json::from_str(&out).unwrap();
        let got = d["queries"].as_array().unwrap();
        assert_eq!(got.len(), qs.len());
        for (g, a) in got.iter().zip(&want.answers) {
            assert_eq!(g["visible"], a.visible);
            match &a.witness {
                Some(w) => {
                    assert_eq!(g["witness"]["portals"], serde_json::json!(w.portals));
                    assert_eq!(g["witness"]["exact"], w.exact);
                }
                None => assert!(g.get("witness").is_none()),
            }
        }
        assert_eq!(
            d["totals"]["visible"],
            want.answers.iter().filter(|a| a.visible).count()
        );
    }
}

#[test]
fn bad_input_exits_2_and_names_the_query() {
    let m = model_file("bad_input_exits_2_and_names_the_query");
    let m = m.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--from", "0", "--cell", "7", "--box", "21,1,1,22,2,2"],
            "query 0: cell: cell 7 out of range",
        ),
        (
            vec!["--from", "0", "--cell", "2", "--box", "23,1,1,22,2,2"],
            "query 0: box: min x 23 > max x 22",
        ),
        (
            vec!["--from", "0", "--cell", "2", "--box", "21,NaN,1,22,2,2"],
            "query 0: box: coordinate is not finite",
        ),
        (
            vec!["--from", "0", "--cell", "2", "--box", "21,1,1"],
            "6 numbers",
        ),
    ];
    for (args, msg) in cases {
        let mut all = vec!["region", m];
        all.extend(args);
        let o = run(&all);
        assert_eq!(o.status.code(), Some(2), "{all:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(msg), "{all:?}: {err}");
    }
    let qf = tmp("bad-queries.json");
    std::fs::write(
        &qf,
        r#"{"queries": [{"from": 0, "cell": 2, "box": [21, 1, 1, 22, 2, 2]}, {"from": 0, "cell": 2}]}"#,
    )
    .unwrap();
    let o = run(&["region", m, "--queries", qf.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("query 1") && err.contains("box"), "{err}");
}
