//! Cell/portal models: the portal file and JSON readers and writers on the
//! shipped LibreQuake files, fuzzing of the readers, the building generator,
//! and the baseline PVS (thread independence and conservativeness against
//! sight lines cast through generated buildings).

use antipenumbra::cells::building::{self, Building, BuildingOptions, CellKind, PortalKind};
use antipenumbra::cells::pvs::{baseline_pvs, pvs, Pvs, PvsMethod, PvsOptions};
use antipenumbra::cells::{Model, Portal, PrtFormat};
use antipenumbra::generate::SplitMix64;
use proptest::prelude::*;

const DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/librequake"
);

fn data_file(name: &str) -> Option<String> {
    let candidates = [
        format!("{DATA}/{name}"),
        format!("/work/shared/data/librequake/{name}"),
    ];
    candidates
        .iter()
        .find_map(|p| std::fs::read_to_string(p).ok())
}

fn real(name: &str) -> String {
    data_file(name).unwrap_or_else(|| panic!("cannot find shared/data/librequake/{name}"))
}

// ---------------------------------------------------------------------------
// Portal files.

#[test]
fn shipped_portal_files_parse_with_their_header_counts() {
    for (name, leafs, clusters, portals) in [
        ("start.prt", 567, 216, 656),
        ("lqdm13_a3.prt", 635, 546, 1984),
    ] {
        let text = real(name);
        let m = Model::from_prt(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m.cells, clusters, "{name}");
        assert_eq!(m.portals.len(), portals, "{name}");
        let map = m.leaf_to_cell.as_ref().expect("PRT2 maps leaves");
        assert_eq!(map.len(), leafs, "{name}");
        assert!(map.iter().all(|&c| c < clusters));
        // Every cluster has a leaf; windings are kept as given, flagged.
        let mut has_leaf = vec![false; clusters];
        for &c in map {
            has_leaf[c] = true;
        }
        assert!(has_leaf.iter().all(|&h| h), "{name}");
        let planar = m.portals.iter().filter(|p| p.planar).count();
        let convex = m.portals.iter().filter(|p| p.convex).count();
        assert!(
            convex <= planar && planar < portals && planar > portals / 2,
            "{name}: {planar} planar"
        );
        assert!(m.portals.iter().all(|p| p.polygon.len() >= 3));
        // Model::load picks the format by extension.
        let dir = std::env::temp_dir().join(format!("ap-cells-{}-{name}", std::process::id()));
        std::fs::write(&dir, &text).unwrap();
        assert_eq!(Model::load(&dir).unwrap(), m);
        std::fs::remove_file(&dir).ok();
    }
}

#[test]
fn portal_files_round_trip() {
    for name in ["start.prt", "lqdm13_a3.prt"] {
        let m = Model::from_prt(&real(name)).unwrap();
        for format in [PrtFormat::Prt2, PrtFormat::Prt1Am] {
            let text = m.to_prt(format);
            assert!(text.starts_with(format.header()));
            let back = Model::from_prt(&text).unwrap();
            assert_eq!(back, m, "{name} via {format:?}");
            // Coordinates are bit-identical.
            for (a, b) in back.portals.iter().zip(&m.portals) {
                for (p, q) in a.polygon.iter().zip(&b.polygon) {
                    for k in 0..3 {
                        assert_eq!(p[k].to_bits(), q[k].to_bits());
                    }
                }
            }
        }
        // PRT1: the clusters become the leaves.
        let back = Model::from_prt(&m.to_prt(PrtFormat::Prt1)).unwrap();
        assert_eq!((back.cells, &back.portals), (m.cells, &m.portals));
        assert_eq!(back.leaf_to_cell, None);
        // JSON.
        let back = Model::from_json(&m.to_json()).unwrap();
        assert_eq!(back, m, "{name} via JSON");
    }
    // The writer reproduces start.prt's layout exactly.
    let text = real("start.prt");
    let m = Model::from_prt(&text).unwrap();
    let written = m.to_prt(PrtFormat::Prt2);
    let norm = |s: &str| -> Vec<String> {
        s.lines()
            .map(|l| l.trim_end().to_string())
            .filter(|l| !l.is_empty())
            .collect()
    };
    assert_eq!(norm(&written), norm(&text));
}

/// `tools/bench/tile-prt.sh` (the stand-in for a larger map in
/// BENCHMARKS.md): three copies of `start.prt` parse as one model of three
/// times the size, each copy a bit-identical, renumbered `start.prt`, and
/// the `might` PVS of each copy is the original's, renumbered.
#[test]
fn tiled_portal_files_are_renumbered_copies() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tools/bench/tile-prt.sh");
    let src = std::env::temp_dir().join(format!("ap-tile-{}.prt", std::process::id()));
    std::fs::write(&src, real("start.prt")).unwrap();
    let out = std::process::Command::new("bash")
        .args([script, src.to_str().unwrap(), "3"])
        .output()
        .expect("bash runs");
    std::fs::remove_file(&src).ok();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let m = Model::from_prt(&real("start.prt")).unwrap();
    let t = Model::from_prt(std::str::from_utf8(&out.stdout).unwrap()).unwrap();
    let (n, l) = (m.cells, m.leaf_to_cell.as_ref().unwrap().len());
    assert_eq!((t.cells, t.portals.len()), (3 * n, 3 * m.portals.len()));
    let tmap = t.leaf_to_cell.as_ref().unwrap();
    assert_eq!(tmap.len(), 3 * l);
    for k in 0..3 {
        for (i, p) in m.portals.iter().enumerate() {
            let q = &t.portals[k * m.portals.len() + i];
            assert_eq!(q.cells, p.cells.map(|c| c + k * n));
            let bits = |v: &[[f64; 3]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&q.polygon), bits(&p.polygon));
        }
        for (leaf, &c) in m.leaf_to_cell.as_ref().unwrap().iter().enumerate() {
            assert_eq!(tmap[k * l + leaf], c + k * n);
        }
    }
    let opts = PvsOptions {
        method: PvsMethod::Might,
        threads: Some(2),
        ..PvsOptions::default()
    };
    let (a, b) = (pvs(&m, &opts), pvs(&t, &opts));
    for k in 0..3 {
        for c in 0..n {
            let moved: Vec<usize> = a.visible[c].iter().map(|&x| x + k * n).collect();
            assert_eq!(b.visible[k * n + c], moved, "copy {k}, cell {c}");
        }
    }
}

#[test]
fn portal_file_errors_name_the_line() {
    let text = real("start.prt");
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    // Line 17 holds portal 12; drop its last point.
    let l = &mut lines[16];
    let cut = l.trim_end().rfind('(').unwrap();
    let n: usize = l.split_whitespace().next().unwrap().parse().unwrap();
    l.truncate(cut);
    let bad = lines.join("\n");
    let e = Model::from_prt(&bad).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("line 17: portal 12: expected {n} points, found {}", n - 1)
    );
    // A cluster list that names a leaf twice.
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let last = lines.len() - 1;
    lines[last] = "0 -1".to_string();
    let e = Model::from_prt(&lines.join("\n")).unwrap_err();
    assert_eq!(e.line, Some(last + 1), "{e}");
    assert!(
        e.to_string().contains("leaf 0 is already in cluster 0"),
        "{e}"
    );
    // A truncated file.
    let short: String = text.lines().take(30).collect::<Vec<_>>().join("\n");
    let e = Model::from_prt(&short).unwrap_err();
    assert!(
        e.to_string().contains("declares 656 portals, found 26"),
        "{e}"
    );
}

#[test]
fn slivers_are_kept_and_flagged() {
    // A bent quad and a collinear triple: kept as given, not planar.
    let text = "PRT1\n3\n2\n4 0 1 (0 0 0 ) (0 1 0 ) (1e-9 1 1 ) (0 0 1 ) \n3 1 2 (1 0 0 ) (1 1 0 ) (1 2 0 ) \n";
    let m = Model::from_prt(text).unwrap();
    assert!(!m.portals[0].planar && !m.portals[0].convex);
    assert!(!m.portals[1].planar && !m.portals[1].convex);
    assert_eq!(m.portals[0].polygon[2], [1e-9, 1.0, 1.0]);
    let (axis, hull) = m.portals[0].hull_points();
    assert_eq!(axis, 0);
    assert_eq!(hull.len(), 4);
}

// ---------------------------------------------------------------------------
// Fuzzing the readers.

fn mutate(text: &str, ops: &[(u8, usize, usize, u8)]) -> String {
    const ALPHABET: &[u8] = b"0123456789 ()-+.eE\n\r\txPRT12-AMinfa\"[]{},:";
    let mut b = text.as_bytes().to_vec();
    for &(op, pos, len, ch) in ops {
        if b.is_empty() {
            b.push(b'0');
        }
        let at = pos % b.len();
        let c = ALPHABET[ch as usize % ALPHABET.len()];
        match op % 5 {
            0 => b[at] = c,
            1 => {
                let end = (at + len % 64).min(b.len());
                b.drain(at..end);
            }
            2 => b.insert(at, c),
            3 => {
                // Duplicate the line at `at`.
                let start = b[..at]
                    .iter()
                    .rposition(|&x| x == b'\n')
                    .map_or(0, |i| i + 1);
                let end = b[at..]
                    .iter()
                    .position(|&x| x == b'\n')
                    .map_or(b.len(), |i| at + i + 1);
                let line = b[start..end].to_vec();
                b.splice(start..start, line);
            }
            _ => {
                // Replace a number-ish token by a huge or negative one.
                let s = [
                    "99999999999999999999",
                    "-1",
                    "1e400",
                    "nan",
                    "4294967296",
                    "0",
                ];
                let t = s[len % s.len()].as_bytes();
                let end = (at + 1 + ch as usize % 8).min(b.len());
                b.splice(at..end, t.iter().copied());
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

fn check_reader(text: &str) {
    if let Err(e) = Model::from_prt(text) {
        assert!(e.line.is_some(), "no line in {e}");
        let _ = e.to_string();
    }
    if let Err(e) = Model::from_json(text) {
        let _ = e.to_string();
    }
    let _ = Model::parse(text);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, .. ProptestConfig::default() })]

    #[test]
    fn readers_survive_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400),
                                    prefix in 0usize..5) {
        let head = ["", "PRT1\n", "PRT2\n", "PRT1-AM\n", "{\"cells\": 2, \"portals\": ["][prefix];
        let text = format!("{head}{}", String::from_utf8_lossy(&bytes));
        check_reader(&text);
    }

    #[test]
    fn readers_survive_mutated_real_files(
        ops in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<usize>(), any::<u8>()), 1..6),
        which in 0usize..2,
    ) {
        let name = ["start.prt", "lqdm13_a3.prt"][which];
        let text = real(name);
        check_reader(&mutate(&text, &ops));
    }

    #[test]
    fn json_reader_survives_mutations(
        ops in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<usize>(), any::<u8>()), 1..6),
    ) {
        let b = building::generate(&BuildingOptions { rooms: 12, floors: 2, seed: 3 }).unwrap();
        let text = b.model.to_json();
        check_reader(&mutate(&text, &ops));
    }
}

// ---------------------------------------------------------------------------
// The building generator.

fn build(rooms: usize, floors: usize, seed: u64) -> Building {
    building::generate(&BuildingOptions {
        rooms,
        floors,
        seed,
    })
    .unwrap()
}

/// The axis a portal's plane is perpendicular to and its bounds.
fn rect_of(p: &Portal) -> (usize, f64, [[f64; 2]; 2]) {
    let axis = (0..3)
        .find(|&k| p.polygon.iter().all(|v| v[k] == p.polygon[0][k]))
        .expect("axis-aligned portal");
    let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut r = [[f64::INFINITY, f64::NEG_INFINITY]; 2];
    for v in &p.polygon {
        for (slot, k) in [(0, i), (1, j)] {
            r[slot][0] = r[slot][0].min(v[k]);
            r[slot][1] = r[slot][1].max(v[k]);
        }
    }
    (axis, p.polygon[0][axis], r)
}

fn check_building(b: &Building) {
    let m = &b.model;
    assert_eq!(m.cells, b.boxes.len());
    assert_eq!(m.cells, b.kinds.len());
    assert_eq!(m.portals.len(), b.portal_kinds.len());
    assert_eq!(
        b.kinds
            .iter()
            .filter(|k| matches!(k, CellKind::Room { .. }))
            .count(),
        b.rooms
    );
    // Convex cells: proper boxes with integer coordinates.
    for [lo, hi] in &b.boxes {
        for (l, h) in lo.iter().zip(hi) {
            assert!(l < h);
            assert_eq!((l.fract(), h.fract()), (0.0, 0.0));
        }
    }
    // Disjoint interiors (sweep along x).
    let mut order: Vec<usize> = (0..m.cells).collect();
    order.sort_by(|&a, &c| b.boxes[a][0][0].total_cmp(&b.boxes[c][0][0]));
    for (n, &a) in order.iter().enumerate() {
        for &c in &order[n + 1..] {
            if b.boxes[c][0][0] >= b.boxes[a][1][0] {
                break;
            }
            let overlap = (0..3).all(|k| {
                b.boxes[a][0][k].max(b.boxes[c][0][k]) < b.boxes[a][1][k].min(b.boxes[c][1][k])
            });
            assert!(!overlap, "cells {a} and {c} overlap");
        }
    }
    // Every portal is a rectangle strictly inside the face the two boxes share.
    for (i, p) in m.portals.iter().enumerate() {
        assert!(p.planar && p.convex, "portal {i}");
        assert_eq!(p.polygon.len(), 4);
        let (axis, at, r) = rect_of(p);
        let [a, c] = p.cells;
        let (ba, bc) = (b.boxes[a], b.boxes[c]);
        // Quake orientation: the normal (p0 − p1) × (p2 − p1) points into cells[0].
        let (p0, p1, p2) = (p.polygon[0], p.polygon[1], p.polygon[2]);
        let u = [p0[0] - p1[0], p0[1] - p1[1], p0[2] - p1[2]];
        let v = [p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]];
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let a_low = ba[1][axis] == at && bc[0][axis] == at;
        let a_high = ba[0][axis] == at && bc[1][axis] == at;
        assert!(a_low || a_high, "portal {i} is not on a shared face");
        assert_eq!(n[axis] < 0.0, a_low, "portal {i} orientation");
        let (oi, oj) = ((axis + 1) % 3, (axis + 2) % 3);
        for (slot, k) in [(0, oi), (1, oj)] {
            let lo = ba[0][k].max(bc[0][k]);
            let hi = ba[1][k].min(bc[1][k]);
            assert!(
                lo < r[slot][0] && r[slot][1] < hi,
                "portal {i} not strictly inside the wall"
            );
            assert!(r[slot][0] < r[slot][1]);
        }
        match b.portal_kinds[i] {
            PortalKind::Door => {
                assert!(axis < 2 && matches!(b.kinds[c], CellKind::Room { .. }));
            }
            PortalKind::Window => {
                assert!(axis < 2 && b.kinds[c] == CellKind::Courtyard);
            }
            PortalKind::Stairwell => assert_eq!(axis, 2),
        }
    }
    assert!(m.is_connected(), "the portal graph is not connected");
}

#[test]
fn building_is_deterministic_and_valid() {
    for (rooms, floors, seed) in [
        (10, 1, 1),
        (10, 2, 9),
        (100, 2, 5),
        (1000, 3, 42),
        (2500, 7, 3),
    ] {
        let b = build(rooms, floors, seed);
        check_building(&b);
        let again = build(rooms, floors, seed);
        assert_eq!(again.model, b.model);
        assert_eq!(again.boxes, b.boxes);
        assert_eq!(again.to_json(), b.to_json());
        let other = build(rooms, floors, seed + 1);
        assert_ne!(other.model, b.model);
        // The JSON (with its extra boxes) reads back as the model.
        assert_eq!(Model::from_json(&b.to_json()).unwrap(), b.model);
        if rooms >= 1000 {
            for kind in [PortalKind::Door, PortalKind::Window, PortalKind::Stairwell] {
                assert!(b.portal_kinds.contains(&kind), "{kind:?}");
            }
        }
    }
}

#[test]
fn building_of_100000_rooms() {
    let start = std::time::Instant::now();
    let b = build(100_000, 10, 7);
    let took = start.elapsed().as_secs_f64();
    assert_eq!(b.rooms, 100_000);
    assert!(b.model.is_connected());
    assert!(b.model.portals.len() > 100_000);
    // Release builds take well under a second; allow slow machines.
    assert!(took < 60.0, "{took} s");
}

// ---------------------------------------------------------------------------
// The baseline PVS.

fn options(threads: usize) -> PvsOptions {
    PvsOptions {
        method: PvsMethod::Baseline,
        threads: Some(threads),
        ..PvsOptions::default()
    }
}

fn check_basic(m: &Model, p: &Pvs) {
    assert_eq!(p.visible.len(), m.cells);
    for c in 0..m.cells {
        let v = &p.visible[c];
        assert!(v.windows(2).all(|w| w[0] < w[1]), "sorted");
        assert!(p.sees(c, c));
        for &(_, o) in m.neighbors(c) {
            assert!(p.sees(c, o), "{c} does not see its neighbour {o}");
        }
    }
    let t = p.totals();
    assert_eq!(
        t.pairs,
        p.visible.iter().map(|v| v.len() as u64).sum::<u64>()
    );
    assert!(t.max <= m.cells && t.average >= 1.0);
}

#[test]
fn baseline_is_independent_of_threads() {
    let b = build(300, 2, 11);
    let one = baseline_pvs(&b.model, &options(1));
    check_basic(&b.model, &one);
    for t in [2, 3] {
        let other = pvs(&b.model, &options(t));
        assert_eq!(other.visible, one.visible);
        assert_eq!(other.sequences_explored, one.sequences_explored);
    }
    // Not everything sees everything.
    assert!(one.totals().average < b.model.cells as f64 / 2.0);
}

/// Casts the segment `a + t d`, `0 ≤ t ≤ 1`, from cell `start` through the
/// building, returning the cells it enters through portals. Stops at a wall,
/// at the end, or where the answer is unclear (within `1e-7` of an edge).
fn walk(b: &Building, start: usize, a: [f64; 3], d: [f64; 3]) -> Vec<usize> {
    const EPS: f64 = 1e-7;
    let mut out = Vec::new();
    let mut cur = start;
    let mut visited = vec![start];
    loop {
        let bx = b.boxes[cur];
        let mut t_exit = f64::INFINITY;
        let mut axis = 3;
        let mut second = f64::INFINITY;
        for k in 0..3 {
            if d[k] == 0.0 {
                continue;
            }
            let bound = if d[k] > 0.0 { bx[1][k] } else { bx[0][k] };
            let t = (bound - a[k]) / d[k];
            if t < t_exit {
                second = t_exit;
                t_exit = t;
                axis = k;
            } else if t < second {
                second = t;
            }
        }
        if t_exit >= 1.0 || axis == 3 {
            return out;
        }
        if second - t_exit < EPS {
            return out; // through an edge or corner of the box
        }
        let q = [
            a[0] + t_exit * d[0],
            a[1] + t_exit * d[1],
            a[2] + t_exit * d[2],
        ];
        let face = if d[axis] > 0.0 {
            bx[1][axis]
        } else {
            bx[0][axis]
        };
        let mut next = None;
        for &(p, other) in b.model.neighbors(cur) {
            let (pa, at, r) = rect_of(&b.model.portals[p]);
            if pa != axis || at != face {
                continue;
            }
            let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
            let inside = r[0][0] + EPS < q[i]
                && q[i] < r[0][1] - EPS
                && r[1][0] + EPS < q[j]
                && q[j] < r[1][1] - EPS;
            let near = r[0][0] - EPS <= q[i]
                && q[i] <= r[0][1] + EPS
                && r[1][0] - EPS <= q[j]
                && q[j] <= r[1][1] + EPS;
            if inside {
                next = Some(other);
                break;
            }
            if near {
                return out; // grazing a portal's edge: unclear
            }
        }
        let Some(n) = next else {
            return out; // a wall
        };
        assert!(!visited.contains(&n), "a segment re-entered cell {n}");
        visited.push(n);
        out.push(n);
        cur = n;
    }
}

fn random_point_in(rng: &mut SplitMix64, bx: [[f64; 3]; 2]) -> [f64; 3] {
    let mut p = [0.0; 3];
    for k in 0..3 {
        p[k] = rng.uniform(bx[0][k], bx[1][k]);
    }
    p
}

/// Samples sight lines through `b` (segments that pass from cell to cell
/// through portals only, away from edges) and returns `(start, cells
/// entered)` for each.
fn sample_sight_lines(b: &Building, seed: u64, count: usize) -> Vec<(usize, Vec<usize>)> {
    let mut rng = SplitMix64::new(seed);
    let mut out = Vec::new();
    let mut tries = 0usize;
    while out.len() < count && tries < 100 * count {
        tries += 1;
        let start = rng.range_inclusive(0, b.model.cells - 1);
        let a = random_point_in(&mut rng, b.boxes[start]);
        // Aim through a random portal of the start cell, or one or two
        // cells further on, then beyond.
        let nb = b.model.neighbors(start);
        if nb.is_empty() {
            continue;
        }
        let (mut port, mut via) = nb[rng.range_inclusive(0, nb.len() - 1)];
        for _ in 0..rng.range_inclusive(0, 2) {
            let further = b.model.neighbors(via);
            let (q, o) = further[rng.range_inclusive(0, further.len() - 1)];
            if o != start {
                port = q;
                via = o;
            }
        }
        let poly = &b.model.portals[port].polygon;
        let (s, t) = (rng.next_f64(), rng.next_f64());
        let mut aim = [0.0; 3];
        for k in 0..3 {
            let lo = poly.iter().map(|v| v[k]).fold(f64::INFINITY, f64::min);
            let hi = poly.iter().map(|v| v[k]).fold(f64::NEG_INFINITY, f64::max);
            aim[k] = lo + (hi - lo) * if k % 2 == 0 { s } else { t };
        }
        let reach = rng.uniform(1.0, 30.0);
        let d = [
            (aim[0] - a[0]) * reach,
            (aim[1] - a[1]) * reach,
            (aim[2] - a[2]) * reach,
        ];
        let cells = walk(b, start, a, d);
        if !cells.is_empty() {
            out.push((start, cells));
        }
    }
    out
}

#[test]
fn baseline_sees_every_sampled_sight_line() {
    for (rooms, floors, seed) in [(100, 1, 1), (400, 3, 2), (1000, 2, 3)] {
        let b = build(rooms, floors, seed);
        let p = baseline_pvs(&b.model, &PvsOptions::default());
        check_basic(&b.model, &p);
        let lines = sample_sight_lines(&b, seed * 1000 + 17, 20_000);
        assert!(
            lines.len() >= 5000,
            "only {} sight lines sampled",
            lines.len()
        );
        let deepest = lines.iter().map(|(_, c)| c.len()).max().unwrap();
        assert!(deepest >= 4, "sight lines too short: {deepest}");
        for (start, cells) in &lines {
            for &c in cells {
                assert!(
                    p.sees(*start, c),
                    "building {rooms}/{floors}/{seed}: a segment from cell {start} reaches cell {c} (through {cells:?}), which the baseline says is hidden"
                );
            }
        }
    }
}

/// The model turned by a rotation and shifted: its portals are no longer
/// exactly planar in `f64`.
fn rotated(m: &Model, seed: u64) -> Model {
    let mut rng = SplitMix64::new(seed);
    let mut q = [0.0f64; 4];
    for x in &mut q {
        *x = rng.uniform(-1.0, 1.0);
    }
    let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    let [w, x, y, z] = q.map(|v| v / n);
    let r = [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ];
    let shift = [
        rng.uniform(-100.0, 100.0),
        rng.uniform(-100.0, 100.0),
        rng.uniform(-100.0, 100.0),
    ];
    let portals = m
        .portals
        .iter()
        .map(|p| {
            let poly = p
                .polygon
                .iter()
                .map(|v| {
                    let mut o = [0.0; 3];
                    for i in 0..3 {
                        o[i] = r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2] + shift[i];
                    }
                    o
                })
                .collect();
            Portal::new(p.cells, poly)
        })
        .collect();
    Model::new(m.cells, portals, None).unwrap()
}

#[test]
fn baseline_is_conservative_for_inexact_windings() {
    // The same sight lines, sampled in the axis-aligned building, must be
    // seen in a rotated copy whose windings are only nearly planar (their
    // rounding is far below the margin the sampler keeps from edges).
    let b = build(400, 2, 8);
    let m = rotated(&b.model, 99);
    let bent = m.portals.iter().filter(|p| !p.planar).count();
    assert!(
        bent > m.portals.len() / 4,
        "only {bent} windings are not exactly planar"
    );
    let p = baseline_pvs(&m, &PvsOptions::default());
    check_basic(&m, &p);
    let straight = baseline_pvs(&b.model, &PvsOptions::default());
    let lines = sample_sight_lines(&b, 5, 10_000);
    assert!(lines.len() >= 2000);
    for (start, cells) in &lines {
        for &c in cells {
            assert!(
                p.sees(*start, c),
                "rotated: cell {start} should see {c} (through {cells:?})"
            );
        }
    }
    // The slack of inexact windings costs little precision.
    let (a, r) = (straight.totals().pairs, p.totals().pairs);
    assert!(
        r as f64 <= 1.5 * a as f64,
        "rotated {r} pairs, axis-aligned {a}"
    );
}

/// Three doorways whose only common sight lines graze the plane y = 1.
fn doorways(last: [f64; 2]) -> Model {
    let wall =
        |x: f64, y0: f64, y1: f64| vec![[x, y0, 0.0], [x, y1, 0.0], [x, y1, 1.0], [x, y0, 1.0]];
    let portals = vec![
        Portal::new([0, 1], wall(0.0, 0.0, 1.0)),
        Portal::new([1, 2], wall(1.0, 1.0, 2.0)),
        Portal::new([2, 3], wall(2.0, last[0], last[1])),
    ];
    Model::new(4, portals, None).unwrap()
}

#[test]
fn baseline_keeps_grazing_sight_lines() {
    let m = doorways([0.0, 1.0]);
    let p = baseline_pvs(&m, &PvsOptions::default());
    assert!(p.sees(0, 3) && p.sees(3, 0), "{:?}", p.visible);
    // Shifted down by a clear margin, the last doorway is hidden.
    let m = doorways([-2.0, 0.5]);
    let p = baseline_pvs(&m, &PvsOptions::default());
    assert!(!p.sees(0, 3) && !p.sees(3, 0), "{:?}", p.visible);
    assert!(p.sees(0, 2) && p.sees(1, 3));
}

#[test]
#[ignore = "minutes in release mode; run with --ignored"]
fn baseline_on_shipped_portal_files() {
    for name in ["start.prt", "lqdm13_a3.prt"] {
        let m = Model::from_prt(&real(name)).unwrap();
        let p = baseline_pvs(&m, &PvsOptions::default());
        check_basic(&m, &p);
        println!("{name}: {:?}", p.totals());
    }
}
