//! The exact PVS: witnesses checked exactly and independently, sight lines
//! sampled through generated buildings are all reported visible, the exact
//! PVS lies inside the baseline's, is symmetric, and does not depend on the
//! thread count, the baseline pruning or the run.

mod common;

use antipenumbra::cells::building::{self, Building, BuildingOptions};
use antipenumbra::cells::pvs::{
    baseline_pvs, exact_pvs, exact_pvs_of, might_pvs, Lines, Prune, Pvs, PvsMethod, PvsOptions,
};
use antipenumbra::cells::{Model, Portal};
use antipenumbra::generate::SplitMix64;
use common::sight::crossings;
use common::{data_file, orient_toward, sub_model};

fn build(rooms: usize, floors: usize, seed: u64) -> Building {
    building::generate(&BuildingOptions {
        rooms,
        floors,
        seed,
    })
    .unwrap()
}

fn exact(threads: usize, prune: bool) -> PvsOptions {
    PvsOptions {
        method: PvsMethod::Exact,
        threads: Some(threads),
        prune: if prune { Prune::Might } else { Prune::None },
        lines: Lines::Closed,
    }
}

/// `o` with the open sight-line convention.
fn open_lines(o: PvsOptions) -> PvsOptions {
    PvsOptions {
        lines: Lines::Open,
        ..o
    }
}

// ---------------------------------------------------------------------------
// An independent exact check of a witness line.

/// Whether the line `a → b` meets every portal of `seq` (convex windings)
/// in order, crossing each plane (not lying in it) at a point of the closed
/// polygon, with non-decreasing line parameters (`common::sight`).
fn line_passes(m: &Model, seq: &[usize], line: [[f64; 3]; 2]) -> Result<(), String> {
    crossings(m, seq, line).map(|_| ())
}

fn check_witnesses(m: &Model, p: &Pvs) -> (usize, usize) {
    let mut exact = 0;
    let mut pairs = 0;
    for (a, vis) in p.visible.iter().enumerate() {
        pairs += vis.len() - 1;
        let _ = a;
    }
    assert_eq!(p.witnesses.len(), pairs, "one witness per visible pair");
    for w in &p.witnesses {
        assert!(p.sees(w.from, w.to) && w.from != w.to);
        // The portals form a chain of distinct cells from `from` to `to`.
        let mut cell = w.from;
        let mut cells = vec![cell];
        for &q in &w.portals {
            let c = m.portals[q].cells;
            assert!(c.contains(&cell), "portal {q} does not touch cell {cell}");
            cell = m.portals[q].other(cell);
            assert!(!cells.contains(&cell), "a cell repeats");
            cells.push(cell);
        }
        assert_eq!(cell, w.to);
        if w.exact {
            exact += 1;
            if let Err(e) = line_passes(m, &w.portals, w.line) {
                panic!("witness {} -> {} via {:?}: {e}", w.from, w.to, w.portals);
            }
        }
    }
    (exact, pairs)
}

fn check_pvs(m: &Model, p: &Pvs) {
    assert_eq!(p.visible.len(), m.cells);
    for c in 0..m.cells {
        let v = &p.visible[c];
        assert!(v.windows(2).all(|w| w[0] < w[1]));
        assert!(p.sees(c, c));
        for &(_, o) in m.neighbors(c) {
            assert!(p.sees(c, o));
        }
        for &o in v {
            assert!(p.sees(o, c), "{c} sees {o} but not the other way round");
        }
    }
}

#[test]
fn witnesses_pass_their_portals_exactly_and_pvs_is_symmetric() {
    for (rooms, floors, seed) in [(120, 2, 1), (200, 3, 5)] {
        let b = build(rooms, floors, seed);
        let p = exact_pvs(&b.model, &exact(2, true));
        check_pvs(&b.model, &p);
        let (ex, pairs) = check_witnesses(&b.model, &p);
        // Nearly every witness is an exact line.
        assert!(ex * 100 >= pairs * 95, "{ex} of {pairs} witnesses exact");
        let base = baseline_pvs(&b.model, &PvsOptions::default());
        for c in 0..b.model.cells {
            for &o in &p.visible[c] {
                assert!(
                    base.sees(c, o),
                    "exact sees {c} -> {o}, the baseline does not"
                );
            }
        }
        assert!(p.totals().pairs <= base.totals().pairs);
    }
}

#[test]
fn exact_is_inside_the_baseline_without_pruning() {
    let b = build(150, 2, 3);
    let p = exact_pvs(&b.model, &exact(2, false));
    let q = exact_pvs(&b.model, &exact(1, true));
    assert_eq!(p.visible, q.visible, "pruning changes nothing");
    let full = PvsOptions {
        prune: Prune::Baseline,
        ..exact(2, true)
    };
    let (r, base) = exact_pvs_of(&b.model, &full, &(0..b.model.cells).collect::<Vec<_>>());
    assert_eq!(
        p.visible, r.visible,
        "pruning with the full baseline changes nothing"
    );
    assert!(base.is_some());
    let base = baseline_pvs(&b.model, &PvsOptions::default());
    for c in 0..b.model.cells {
        for &o in &p.visible[c] {
            assert!(
                base.sees(c, o),
                "exact sees {c} -> {o}, the baseline does not"
            );
        }
    }
    // And the exact PVS is strictly smaller somewhere.
    assert!(p.totals().pairs < base.totals().pairs);
}

/// Every `--prune` choice gives the same visible sets, and witnesses that
/// pass the independent check (they may differ: each walk's sampled lines
/// are aimed at the cells of its bound); the default is `Auto`.
fn check_prune_choices(m: &Model, name: &str) {
    assert_eq!(PvsOptions::default().prune, Prune::Auto);
    let all: Vec<usize> = (0..m.cells).collect();
    let none = exact_pvs(m, &exact(2, false));
    for prune in [Prune::Might, Prune::Baseline, Prune::Auto] {
        let opts = PvsOptions {
            prune,
            ..exact(2, false)
        };
        let (p, base) = exact_pvs_of(m, &opts, &all);
        assert_eq!(p.visible, none.visible, "{name}: {prune:?}");
        // (Windings that are not exactly convex stand for their hull,
        // which the independent check does not know.)
        for w in p.witnesses.iter().filter(|w| w.exact) {
            if w.portals.iter().all(|&q| m.portals[q].convex) {
                if let Err(e) = line_passes(m, &w.portals, w.line) {
                    panic!("{name}: {prune:?}: witness {} -> {}: {e}", w.from, w.to);
                }
            }
        }
        assert_eq!(p.witnesses.len(), none.witnesses.len(), "{name}: {prune:?}");
        assert_eq!(base.is_some(), prune == Prune::Baseline);
    }
}

#[test]
fn every_prune_choice_gives_the_same_pvs() {
    let b = build(150, 2, 8);
    check_prune_choices(&b.model, "building 150/2/8");
    // (Around cell 300 of lqdm13_a3.prt the witnesses differ: a known cone
    // bug, see `cone_of_a_grazing_chain_is_visible` in `exact_pvs.rs`.)
    for (name, start, cells) in [("lqdm13_a3.prt", 0, 30), ("start.prt", 40, 14)] {
        let text = data_file(name).unwrap_or_else(|| panic!("cannot find {name}"));
        let m = Model::from_prt(&text).unwrap();
        check_prune_choices(
            &sub_model(&m, start, cells),
            &format!("{name} around {start}"),
        );
    }
}

#[test]
fn results_do_not_depend_on_threads_or_runs() {
    let b = build(150, 2, 4);
    let one = exact_pvs(&b.model, &exact(1, true));
    let two = exact_pvs(&b.model, &exact(2, true));
    let again = exact_pvs(&b.model, &exact(2, true));
    for other in [&two, &again] {
        assert_eq!(other.visible, one.visible);
        assert_eq!(other.witnesses, one.witnesses);
        assert_eq!(other.sequences_explored, one.sequences_explored);
    }
    // Sources computed in shards give the same lists.
    let sources: Vec<usize> = (0..b.model.cells).filter(|c| c % 3 == 1).collect();
    let (part, _) = exact_pvs_of(&b.model, &exact(2, true), &sources);
    for (i, &c) in sources.iter().enumerate() {
        assert_eq!(part.visible[i], one.visible[c]);
    }
}

// ---------------------------------------------------------------------------
// Conservativeness: sampled sight lines.

/// The cells a segment `a + t d` (`0 ≤ t ≤ 1`) from `start` enters through
/// portal interiors (stops at walls, the end, or within `1e-7` of an edge).
fn walk(b: &Building, start: usize, a: [f64; 3], d: [f64; 3]) -> Vec<usize> {
    const EPS: f64 = 1e-7;
    let mut out = Vec::new();
    let mut cur = start;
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
        if t_exit >= 1.0 || axis == 3 || second - t_exit < EPS {
            return out;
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
            let poly = &b.model.portals[p].polygon;
            if poly.iter().any(|v| v[axis] != face) {
                continue;
            }
            let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
            let lo = |k: usize| poly.iter().map(|v| v[k]).fold(f64::INFINITY, f64::min);
            let hi = |k: usize| poly.iter().map(|v| v[k]).fold(f64::NEG_INFINITY, f64::max);
            let inside = lo(i) + EPS < q[i]
                && q[i] < hi(i) - EPS
                && lo(j) + EPS < q[j]
                && q[j] < hi(j) - EPS;
            let near = lo(i) - EPS <= q[i]
                && q[i] <= hi(i) + EPS
                && lo(j) - EPS <= q[j]
                && q[j] <= hi(j) + EPS;
            if inside {
                next = Some(other);
                break;
            }
            if near {
                return out;
            }
        }
        let Some(n) = next else {
            return out;
        };
        out.push(n);
        cur = n;
    }
}

fn sample_sight_lines(b: &Building, seed: u64, count: usize) -> Vec<(usize, Vec<usize>)> {
    let mut rng = SplitMix64::new(seed);
    let mut out = Vec::new();
    let mut tries = 0usize;
    while out.len() < count && tries < 100 * count {
        tries += 1;
        let start = rng.range_inclusive(0, b.model.cells - 1);
        let bx = b.boxes[start];
        let a: [f64; 3] = std::array::from_fn(|k| rng.uniform(bx[0][k], bx[1][k]));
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
        let d: [f64; 3] = std::array::from_fn(|k| (aim[k] - a[k]) * reach);
        let cells = walk(b, start, a, d);
        if !cells.is_empty() {
            out.push((start, cells));
        }
    }
    out
}

#[test]
fn every_sampled_sight_line_is_visible() {
    for (rooms, floors, seed) in [(100, 1, 1), (250, 3, 2)] {
        let b = build(rooms, floors, seed);
        let p = exact_pvs(&b.model, &exact(2, true));
        // The segments cross portal interiors, strictly in order: visible
        // under the open convention too.
        let open = exact_pvs(&b.model, &open_lines(exact(2, true)));
        let lines = sample_sight_lines(&b, seed * 1000 + 17, 20_000);
        assert!(lines.len() >= 5000, "only {} sight lines", lines.len());
        assert!(lines.iter().map(|(_, c)| c.len()).max().unwrap() >= 4);
        for (start, cells) in &lines {
            for &c in cells {
                assert!(
                    p.sees(*start, c),
                    "building {rooms}/{floors}/{seed}: a segment from {start} reaches {c} through {cells:?}; exact says hidden"
                );
                assert!(
                    open.sees(*start, c),
                    "building {rooms}/{floors}/{seed}: a segment from {start} reaches {c} through {cells:?}; open lines say hidden"
                );
            }
        }
    }
}

/// Three doorways whose only common sight lines lie in the plane y = 1.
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
fn grazing_lines_through_aligned_doorways_count() {
    let m = doorways([0.0, 1.0]);
    let p = exact_pvs(&m, &exact(1, true));
    assert!(p.sees(0, 3) && p.sees(3, 0), "{:?}", p.visible);
    check_witnesses(&m, &p);
    // Touching only at y = 1 from below: still the plane y = 1.
    let m = doorways([0.5, 1.0]);
    assert!(exact_pvs(&m, &exact(1, false)).sees(0, 3));
    // Moved below y = 1 by any amount: hidden (the baseline keeps slack).
    let m = doorways([0.0, 0.999_999]);
    let p = exact_pvs(&m, &exact(1, false));
    assert!(!p.sees(0, 3) && !p.sees(3, 0), "{:?}", p.visible);
    assert!(p.sees(0, 2) && p.sees(1, 3));
}

#[test]
fn coplanar_doors_of_one_wall_do_not_see_through_each_other() {
    // Cells 0 and 2 both open into cell 1 through doors in the wall x = 0.
    let door = |y0: f64, y1: f64| {
        vec![
            [0.0, y0, 0.0],
            [0.0, y1, 0.0],
            [0.0, y1, 1.0],
            [0.0, y0, 1.0],
        ]
    };
    let m = Model::new(
        3,
        vec![
            Portal::new([1, 0], door(0.0, 1.0)),
            Portal::new([1, 2], door(2.0, 3.0)),
        ],
        None,
    )
    .unwrap();
    let p = exact_pvs(&m, &exact(1, false));
    assert!(!p.sees(0, 2), "{:?}", p.visible);
    assert!(p.sees(0, 1) && p.sees(2, 1));
}

// ---------------------------------------------------------------------------
// The shipped portal files (whole runs are far too slow for a test; see
// BENCHMARKS.md): a few cheap source cells, witnesses checked exactly where
// every portal of the sequence is an exactly planar convex winding.

#[test]
fn exact_pvs_runs_on_the_shipped_portal_files() {
    for (name, sources) in [("start.prt", vec![0usize]), ("lqdm13_a3.prt", vec![0, 7])] {
        let text = data_file(name).unwrap_or_else(|| panic!("cannot find {name}"));
        let m = Model::from_prt(&text).unwrap();
        let (p, _) = exact_pvs_of(&m, &exact(2, false), &sources);
        let mut checked = 0;
        for (i, &s) in sources.iter().enumerate() {
            let v = &p.visible[i];
            assert!(v.binary_search(&s).is_ok());
            for &(_, o) in m.neighbors(s) {
                assert!(
                    v.binary_search(&o).is_ok(),
                    "{name}: {s} misses its neighbour {o}"
                );
            }
        }
        for w in &p.witnesses {
            assert!(
                w.exact,
                "{name}: {} -> {} has no exact witness",
                w.from, w.to
            );
            if w.portals.iter().all(|&q| m.portals[q].convex) {
                line_passes(&m, &w.portals, w.line)
                    .unwrap_or_else(|e| panic!("{name}: {} -> {}: {e}", w.from, w.to));
                checked += 1;
            }
        }
        assert!(checked > 0 || p.witnesses.is_empty());
        // Deeper than the neighbours somewhere.
        assert!(p.witnesses.iter().any(|w| w.portals.len() >= 2) || name == "start.prt");
    }
}

/// The model turned by a rotation and shifted: its windings are no longer
/// exactly planar in `f64`, so the ideal polygons and clipping are used.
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
    let portals = m
        .portals
        .iter()
        .map(|p| {
            let poly = p
                .polygon
                .iter()
                .map(|v| {
                    std::array::from_fn(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2] + 10.0)
                })
                .collect();
            Portal::new(p.cells, poly)
        })
        .collect();
    Model::new(m.cells, portals, None).unwrap()
}

#[test]
fn rotated_buildings_keep_every_sampled_sight_line() {
    let b = build(100, 2, 3);
    let m = rotated(&b.model, 5);
    assert!(m.portals.iter().filter(|p| !p.convex).count() > m.portals.len() / 4);
    let p = exact_pvs(&m, &exact(2, false));
    check_pvs(&m, &p);
    let open = exact_pvs(&m, &open_lines(exact(2, true)));
    check_pvs(&m, &open);
    let base = baseline_pvs(&m, &PvsOptions::default());
    for c in 0..m.cells {
        for &o in &p.visible[c] {
            assert!(
                base.sees(c, o),
                "rotated: exact sees {c} -> {o}, the baseline does not"
            );
        }
    }
    // Sight lines sampled in the axis-aligned building stay clear of edges
    // by far more than the rotation's rounding.
    let lines = sample_sight_lines(&b, 77, 5000);
    assert!(lines.len() >= 1000);
    for (start, cells) in &lines {
        for &c in cells {
            assert!(
                p.sees(*start, c),
                "rotated: {start} should see {c} (through {cells:?})"
            );
            assert!(
                open.sees(*start, c),
                "rotated, open lines: {start} should see {c} (through {cells:?})"
            );
        }
    }
}

// ---------------------------------------------------------------------------
// The cheap bound `might`: might ⊇ baseline ⊇ exact (unpruned), everywhere.

fn might(threads: usize) -> PvsOptions {
    PvsOptions {
        method: PvsMethod::Might,
        threads: Some(threads),
        prune: Prune::None,
        lines: Lines::Closed,
    }
}

fn assert_contains(outer: &Pvs, inner: &Pvs, what: &str) {
    assert_eq!(outer.visible.len(), inner.visible.len());
    for (c, v) in inner.visible.iter().enumerate() {
        for &o in v {
            assert!(outer.sees(c, o), "{what}: {c} -> {o} missing");
        }
    }
}

/// `might ⊇ baseline ⊇ exact` (the exact PVS without pruning, so that it
/// does not depend on the bounds it is checked against).
fn check_chain(m: &Model, name: &str) -> (Pvs, Pvs, Pvs) {
    let mi = might_pvs(m, &might(2));
    let base = baseline_pvs(m, &PvsOptions::default());
    let ex = exact_pvs(m, &exact(2, false));
    check_basic_bound(m, &mi);
    assert_contains(&mi, &base, &format!("{name}: might ⊇ baseline"));
    assert_contains(&base, &ex, &format!("{name}: baseline ⊇ exact"));
    assert_contains(&mi, &ex, &format!("{name}: might ⊇ exact"));
    (mi, base, ex)
}

fn check_basic_bound(m: &Model, p: &Pvs) {
    assert_eq!(p.visible.len(), m.cells);
    for c in 0..m.cells {
        assert!(p.visible[c].windows(2).all(|w| w[0] < w[1]));
        assert!(p.sees(c, c));
        for &(_, o) in m.neighbors(c) {
            assert!(p.sees(c, o), "{c} does not see its neighbour {o}");
        }
    }
}

#[test]
fn might_holds_the_baseline_and_the_exact_pvs_on_buildings() {
    for (rooms, floors, seed) in [(120, 2, 7), (150, 3, 9)] {
        let b = build(rooms, floors, seed);
        let (mi, base, ex) = check_chain(&b.model, &format!("building {rooms}/{floors}/{seed}"));
        // A real bound: not everything, and the baseline is tighter.
        assert!(mi.totals().average < 0.9 * b.model.cells as f64);
        assert!(base.totals().pairs <= mi.totals().pairs);
        assert!(ex.totals().pairs <= base.totals().pairs);
        // Same answer on any number of threads.
        for t in [1, 3] {
            let other = might_pvs(&b.model, &might(t));
            assert_eq!(other.visible, mi.visible);
            assert_eq!(other.sequences_explored, mi.sequences_explored);
        }
        // Every sampled sight line is kept by the bound.
        for (start, cells) in &sample_sight_lines(&b, seed * 31 + 5, 5000) {
            for &c in cells {
                assert!(
                    mi.sees(*start, c),
                    "might: {start} should see {c} ({cells:?})"
                );
            }
        }
    }
}

#[test]
fn might_holds_every_sight_line_of_a_rotated_building() {
    let b = build(100, 2, 6);
    let m = rotated(&b.model, 11);
    assert!(m.portals.iter().filter(|p| !p.convex).count() > m.portals.len() / 4);
    let (mi, _, _) = check_chain(&m, "rotated building");
    for (start, cells) in &sample_sight_lines(&b, 91, 5000) {
        for &c in cells {
            assert!(mi.sees(*start, c), "rotated might: {start} should see {c}");
        }
    }
}

#[test]
fn might_keeps_grazing_and_corner_lines() {
    // Aligned doorways whose only sight lines lie in the plane y = 1.
    let m = doorways([0.0, 1.0]);
    let mi = might_pvs(&m, &might(1));
    assert!(mi.sees(0, 3) && mi.sees(3, 0), "{:?}", mi.visible);
    // Four wedge cells around the z axis' origin: a (x ≤ 0, z ≤ 0),
    // b (x ≤ 0, z ≥ 0), c1 (x ≥ 0, y ≤ 0), c2 (x ≥ 0, y ≥ 0), joined only
    // by S = a|b, P1 = b|c1 and P2 = c1|c2. The only lines from a through
    // S, P1, P2 pass through the origin; P2 lies behind S's plane.
    let s = vec![
        [-1.0, -1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ];
    let p1 = vec![
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, -1.0, 1.0],
    ];
    let p2 = vec![
        [0.0, 0.0, -1.0],
        [1.0, 0.0, -1.0],
        [1.0, 0.0, 0.0],
        [0.0, 0.0, 0.0],
    ];
    // Orient each winding so that its normal points into its first cell.
    let orient = |poly: Vec<[f64; 3]>, into_first: [f64; 3]| {
        let n = {
            let (a, b, c) = (poly[0], poly[1], poly[2]);
            let u = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
            let v = [c[0] - b[0], c[1] - b[1], c[2] - b[2]];
            [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ]
        };
        if n[0] * into_first[0] + n[1] * into_first[1] + n[2] * into_first[2] > 0.0 {
            poly
        } else {
            poly.into_iter().rev().collect()
        }
    };
    let m = Model::new(
        4,
        vec![
            Portal::new([0, 1], orient(s, [0.0, 0.0, -1.0])),
            Portal::new([1, 2], orient(p1, [-1.0, 0.0, 0.0])),
            Portal::new([2, 3], orient(p2, [0.0, -1.0, 0.0])),
        ],
        None,
    )
    .unwrap();
    let (mi, base, ex) = check_chain(&m, "wedges");
    let _ = (&base, &ex);
    assert!(mi.sees(0, 3), "{:?}", mi.visible);
}

#[test]
fn might_holds_the_baseline_and_the_exact_pvs_on_portal_file_pieces() {
    let text = data_file("start.prt").expect("start.prt");
    let m = Model::from_prt(&text).unwrap();
    // The whole file: might ⊇ baseline, one answer for any thread count.
    let mi = might_pvs(&m, &might(2));
    check_basic_bound(&m, &mi);
    assert_eq!(might_pvs(&m, &might(1)).visible, mi.visible);
    let mut inexact = 0;
    for start in [0usize, 40, 120] {
        let sub = sub_model(&m, start, 14);
        inexact += sub.portals.iter().filter(|p| !p.convex).count();
        check_chain(&sub, &format!("start.prt around {start}"));
    }
    assert!(inexact > 0, "the pieces hold no inexact winding");
}

// ---------------------------------------------------------------------------
// Chains whose crossings can all be one point: the separating-plane
// argument needs the source and the pass met at distinct points, so these
// are where a baseline could lose lines.

/// `k` wedge cells around the z axis, cell `i` between the vertical
/// half-planes at angles `angles[i]` and `angles[i + 1]`, joined by the
/// portals on those half-planes (portal `i` between cells `i` and
/// `i + 1`, its normal into cell `i`). `edge`: each portal is a rectangle
/// on the axis segment `0 ≤ z ≤ 1` (all share that edge); otherwise a
/// triangle touching the axis only at the origin.
fn fan(angles: &[f64], edge: bool) -> Model {
    let portals = angles[1..angles.len() - 1]
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            let (c, s) = (t.cos(), t.sin());
            let poly = if edge {
                vec![[0.0, 0.0, 0.0], [c, s, 0.0], [c, s, 1.0], [0.0, 0.0, 1.0]]
            } else {
                vec![[0.0, 0.0, 0.0], [c, s, -1.0], [c, s, 1.0]]
            };
            // Into cell i: towards smaller angles, (sin t, −cos t, 0).
            let poly = orient_toward(poly, [s, -c, 0.0]);
            Portal::new([i, i + 1], poly)
        })
        .collect();
    Model::new(angles.len() - 1, portals, None).unwrap()
}

#[test]
fn baseline_keeps_chains_that_meet_in_one_point_or_edge() {
    let mut rng = SplitMix64::new(23);
    let mut through_all = 0;
    let mut models = 0;
    for round in 0..12 {
        // 4 or 5 wedges; total turn below or above half a turn.
        let k = 4 + round % 2;
        let spread = if round % 3 == 2 { 4.5 } else { 2.8 };
        let mut angles = vec![0.0];
        for _ in 0..k {
            let step = spread / k as f64 * (0.6 + 0.8 * rng.next_f64());
            angles.push(angles.last().unwrap() + step);
        }
        for edge in [true, false] {
            let m = fan(&angles, edge);
            models += 1;
            let (_, base, ex) = check_chain(&m, &format!("fan {round} edge {edge}"));
            // Sampled lines through the shared point (on the axis, in the
            // shared range of z) and, for contrast, through nearby points.
            for sample in 0..400 {
                let z = if edge { rng.next_f64() } else { 0.0 };
                let off = if sample % 4 == 3 { 1e-3 } else { 0.0 };
                let x = [off * rng.next_f64(), off * rng.next_f64(), z];
                let d = [
                    rng.next_f64() * 2.0 - 1.0,
                    rng.next_f64() * 2.0 - 1.0,
                    rng.next_f64() * 2.0 - 1.0,
                ];
                let line = [
                    [x[0] - d[0], x[1] - d[1], x[2] - d[2]],
                    [x[0] + d[0], x[1] + d[1], x[2] + d[2]],
                ];
                // Forward through portal i (cell i into i + 1): along
                // (−sin, cos, 0) of its angle, by a clear margin.
                let forward = |i: usize| {
                    let t: f64 = angles[i + 1];
                    -t.sin() * d[0] + t.cos() * d[1] > 1e-9
                };
                for a in 0..m.cells {
                    for b in a + 1..m.cells {
                        let seq: Vec<usize> = (a..b).collect();
                        if seq.iter().all(|&i| forward(i)) && line_passes(&m, &seq, line).is_ok() {
                            if a == 0 && b + 1 == m.cells && off == 0.0 {
                                through_all += 1;
                            }
                            assert!(
                                base.sees(a, b) && base.sees(b, a),
                                "fan {round} edge {edge}: {a} -> {b} lost ({line:?})"
                            );
                            assert!(
                                ex.sees(a, b),
                                "fan {round} edge {edge}: exact loses {a} -> {b} ({line:?})"
                            );
                        }
                    }
                }
            }
        }
    }
    assert_eq!(models, 24);
    // Lines through the shared point see along the whole fan (turns under
    // half a turn), so the test is not vacuous.
    assert!(through_all > 0, "no sampled line passes a whole fan");
}
