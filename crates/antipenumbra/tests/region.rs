//! Cell-to-region visibility: witnesses checked exactly and independently
//! (portals in order, then the box), whole-cell boxes agree with the exact
//! PVS, sampled sight segments ending in a box are reported visible, hidden
//! boxes (also in visible cells) are never hit by sampled segments, answers
//! do not depend on pruning or threads, and bad queries are rejected.

mod common;

use antipenumbra::cells::building::{self, Building, BuildingOptions};
use antipenumbra::cells::pvs::{exact_pvs, Lines, Prune, Pvs, PvsMethod, PvsOptions};
use antipenumbra::cells::region::{
    region_visibility, Aabb, Contact, RegionAnswer, RegionErrorKind, RegionOptions, RegionQuery,
};
use antipenumbra::cells::{Model, Portal};
use antipenumbra::generate::SplitMix64;
use common::data_file;
use common::sight::{crossings, ints, le, Frac};
use num_traits::{Signed, Zero};

fn build(rooms: usize, floors: usize, seed: u64) -> Building {
    building::generate(&BuildingOptions {
        rooms,
        floors,
        seed,
    })
    .unwrap()
}

fn opts(prune: Prune, threads: usize) -> RegionOptions {
    RegionOptions {
        threads: Some(threads),
        prune,
        lines: Lines::Closed,
    }
}

/// [`opts`] for open sight lines.
fn opts_open(prune: Prune, threads: usize) -> RegionOptions {
    RegionOptions {
        lines: Lines::Open,
        ..opts(prune, threads)
    }
}

fn run_open(m: &Model, qs: &[RegionQuery], prune: Prune) -> Vec<RegionAnswer> {
    region_visibility(m, qs, &opts_open(prune, 2))
        .unwrap()
        .answers
}

fn run(m: &Model, qs: &[RegionQuery], prune: Prune) -> Vec<RegionAnswer> {
    region_visibility(m, qs, &opts(prune, 2)).unwrap().answers
}

fn exact_pvs_of_model(m: &Model) -> Pvs {
    exact_pvs_with(m, Lines::Closed)
}

fn exact_pvs_with(m: &Model, lines: Lines) -> Pvs {
    exact_pvs(
        m,
        &PvsOptions {
            method: PvsMethod::Exact,
            threads: Some(2),
            prune: Prune::Might,
            lines,
        },
    )
}

// ---------------------------------------------------------------------------
// An independent exact check of a witness.

/// The parameter interval of the line `a → b` inside the closed box, if it
/// meets it. Exact.
fn box_interval(line: [[f64; 3]; 2], bx: &Aabb) -> Option<(Frac, Frac)> {
    let mut all: Vec<f64> = Vec::new();
    for p in [line[0], line[1], bx.min, bx.max] {
        all.extend_from_slice(&p);
    }
    let v = ints(&all);
    let (a, b, lo, hi) = (&v[0..3], &v[3..6], &v[6..9], &v[9..12]);
    let mut t0: Option<Frac> = None;
    let mut t1: Option<Frac> = None;
    for k in 0..3 {
        let d = &b[k] - &a[k];
        if d.is_zero() {
            if a[k] < lo[k] || a[k] > hi[k] {
                return None;
            }
            continue;
        }
        let mut e0: Frac = (&lo[k] - &a[k], d.clone());
        let mut e1: Frac = (&hi[k] - &a[k], d.clone());
        if d.is_negative() {
            e0 = (-e0.0, -e0.1);
            e1 = (-e1.0, -e1.1);
            std::mem::swap(&mut e0, &mut e1);
        }
        if t0.as_ref().is_none_or(|t| le(t, &e0)) {
            t0 = Some(e0);
        }
        if t1.as_ref().is_none_or(|t| le(&e1, t)) {
            t1 = Some(e1);
        }
    }
    let (t0, t1) = (t0?, t1?);
    le(&t0, &t1).then_some((t0, t1))
}

/// Checks a visible answer's witness exactly: a chain of distinct cells
/// from `from` to `cell`, the line through its portals in order, meeting
/// the target box at or after the last crossing (and the source box at or
/// before the first). Returns whether the witness was exact.
fn check_witness(m: &Model, q: &RegionQuery, a: &RegionAnswer) -> bool {
    assert!(a.visible);
    let w = a.witness.as_ref().expect("a visible answer has a witness");
    let mut cell = q.from;
    let mut cells = vec![cell];
    for &p in &w.portals {
        assert!(
            m.portals[p].cells.contains(&cell),
            "portal {p} not at cell {cell}"
        );
        cell = m.portals[p].other(cell);
        assert!(!cells.contains(&cell), "a cell repeats");
        cells.push(cell);
    }
    assert_eq!(cell, q.cell, "the chain ends in the target cell");
    assert_eq!(w.portals.is_empty(), q.from == q.cell);
    assert_eq!(w.exit.is_some(), q.from_box.is_some());
    if !w.exact {
        return false;
    }
    let ts = crossings(m, &w.portals, w.line)
        .unwrap_or_else(|e| panic!("query {q:?}: witness {w:?}: {e}"));
    let (_, out) = box_interval(w.line, &q.region)
        .unwrap_or_else(|| panic!("query {q:?}: witness {w:?} misses the box"));
    if let Some(last) = ts.last() {
        assert!(
            le(last, &out),
            "query {q:?}: witness {w:?} meets the box only before the last portal"
        );
    }
    if let Some(s) = &q.from_box {
        let (into, _) = box_interval(w.line, s)
            .unwrap_or_else(|| panic!("query {q:?}: witness {w:?} misses the source box"));
        if let Some(first) = ts.first() {
            assert!(
                le(&into, first),
                "query {q:?}: witness {w:?} meets the source box only after the first portal"
            );
        }
    }
    true
}

// ---------------------------------------------------------------------------
// A hand-made corridor: A | C | B, doorways low in the first wall and high
// in the second, so every sight line through both rises.

fn rect_x(x: f64, y: [f64; 2], z: [f64; 2]) -> Vec<[f64; 3]> {
    vec![
        [x, y[0], z[0]],
        [x, y[1], z[0]],
        [x, y[1], z[1]],
        [x, y[0], z[1]],
    ]
}

const DOOR1: ([f64; 2], [f64; 2]) = ([1.0, 3.0], [2.0, 8.0]);
const DOOR2: ([f64; 2], [f64; 2]) = ([7.0, 9.0], [2.0, 8.0]);

fn corridor() -> Model {
    Model::new(
        3,
        vec![
            Portal::new([0, 1], rect_x(10.0, DOOR1.0, DOOR1.1)),
            Portal::new([1, 2], rect_x(20.0, DOOR2.0, DOOR2.1)),
        ],
        None,
    )
    .unwrap()
}

fn bx(min: [f64; 3], max: [f64; 3]) -> Aabb {
    Aabb::new(min, max)
}

/// Whether some of `samples` sight lines from door 1 through door 2 meets
/// `target` after door 2 (and `source` before door 1).
fn sampled_hit(target: &Aabb, source: Option<&Aabb>, samples: usize, seed: u64) -> bool {
    let mut rng = SplitMix64::new(seed);
    let seg = |lo: f64, hi: f64, t: f64| lo + (hi - lo) * t;
    for _ in 0..samples {
        let p = [
            10.0,
            seg(DOOR1.0[0], DOOR1.0[1], rng.next_f64()),
            seg(DOOR1.1[0], DOOR1.1[1], rng.next_f64()),
        ];
        let q = [
            20.0,
            seg(DOOR2.0[0], DOOR2.0[1], rng.next_f64()),
            seg(DOOR2.1[0], DOOR2.1[1], rng.next_f64()),
        ];
        let hit = |b: &Aabb, after: bool| -> bool {
            // The line p + t (q − p): t ≥ 1 after door 2, t ≤ 0 before door 1.
            let (mut t0, mut t1) = if after {
                (1.0f64, f64::INFINITY)
            } else {
                (f64::NEG_INFINITY, 0.0f64)
            };
            for k in 0..3 {
                let d = q[k] - p[k];
                if d == 0.0 {
                    if p[k] < b.min[k] || p[k] > b.max[k] {
                        return false;
                    }
                    continue;
                }
                let (a, c) = ((b.min[k] - p[k]) / d, (b.max[k] - p[k]) / d);
                t0 = t0.max(a.min(c));
                t1 = t1.min(a.max(c));
            }
            t0 <= t1
        };
        if hit(target, true) && source.is_none_or(|s| hit(s, false)) {
            return true;
        }
    }
    false
}

#[test]
fn corridor_boxes_hidden_and_visible_against_sampling() {
    let m = corridor();
    let pvs = exact_pvs_of_model(&m);
    assert!(pvs.sees(0, 2), "the far room is visible");
    let hidden = bx([22.0, 0.5, 1.0], [29.0, 5.0, 9.0]); // low corner of B
    let visible = bx([21.0, 8.5, 4.0], [23.0, 9.8, 6.0]);
    // Touched only by the grazing line through (10, 3) and (20, 7).
    let graze = bx([25.0, 8.0, 0.0], [26.0, 9.0, 10.0]);
    let below_graze = bx([25.0, 8.0, 0.0], [26.0, 8.999, 10.0]);
    let src_low = bx([0.5, 0.0, 0.0], [9.0, 2.0, 10.0]);
    let src_high = bx([1.0, 8.0, 4.0], [2.0, 9.0, 6.0]);
    // A box flush against the second doorway's wall, covering it: lines meet
    // it where they cross the doorway.
    let flush = bx([20.0, 6.0, 0.0], [21.0, 10.0, 10.0]);
    // A box straddling the second wall (not inside B): only its part after
    // the doorway counts.
    let straddle = bx([18.0, 0.0, 0.0], [22.0, 4.0, 10.0]);
    let q = |from_box: Option<Aabb>, region: Aabb| RegionQuery {
        from: 0,
        from_box,
        cell: 2,
        region,
    };
    let cases = [
        (q(None, hidden), false),
        (q(None, visible), true),
        (q(None, graze), true),
        (q(None, below_graze), false),
        (q(Some(src_low), visible), true),
        (q(Some(src_high), visible), false),
        (q(None, flush), true),
        (q(None, straddle), false),
    ];
    let qs: Vec<RegionQuery> = cases.iter().map(|c| c.0).collect();
    for prune in [Prune::None, Prune::Might] {
        let ans = run(&m, &qs, prune);
        for (i, (qq, want)) in cases.iter().enumerate() {
            assert_eq!(ans[i].visible, *want, "case {i}: {qq:?} ({prune:?})");
            if *want {
                let exact = check_witness(&m, qq, &ans[i]);
                // Only the grazing case may lack an exact line.
                assert!(exact || i == 2, "case {i}: inexact witness");
            }
        }
        // Sampling agrees: hidden boxes are never hit, visible ones with
        // room to spare are.
        for (i, (qq, want)) in cases.iter().enumerate() {
            if i == 2 {
                continue;
            }
            let hit = sampled_hit(&qq.region, qq.from_box.as_ref(), 20_000, i as u64 + 1);
            if !*want {
                assert!(!hit, "case {i}: a sampled sight line hits a hidden box");
            } else {
                assert!(hit, "case {i}: sampling finds no line to a visible box");
            }
        }
        // The flush box is met where lines cross the doorway: at the portal,
        // or on its face `x = 20`, which lies in the doorway's plane (a face
        // in the last portal's plane, facing the same way, is kept whole).
        let entry = ans[6].witness.as_ref().unwrap().entry;
        assert!(
            entry == Contact::AtPortal || entry == Contact::Face(0),
            "flush box entered at {entry:?}"
        );
    }
}

/// Open sight lines in the corridor: the box touched only by the grazing
/// line is hidden, so is a box touching the doorway's wall from inside
/// the source room only along a face, and every other answer is the
/// closed one, with an exact witness.
#[test]
fn corridor_boxes_with_open_lines() {
    let m = corridor();
    let q = |from_box: Option<Aabb>, region: Aabb| RegionQuery {
        from: 0,
        from_box,
        cell: 2,
        region,
    };
    let visible = bx([21.0, 8.5, 4.0], [23.0, 9.8, 6.0]);
    let graze = bx([25.0, 8.0, 0.0], [26.0, 9.0, 10.0]);
    let cases = [
        (q(None, bx([22.0, 0.5, 1.0], [29.0, 5.0, 9.0])), false),
        (q(None, visible), true),
        // Only the grazing line through (10, 3) and (20, 7) touches it.
        (q(None, graze), false),
        // Just past the grazing line: lines near it reach the box.
        (q(None, bx([25.0, 8.0, 0.0], [26.0, 9.001, 10.0])), true),
        (
            q(Some(bx([0.5, 0.0, 0.0], [9.0, 2.0, 10.0])), visible),
            true,
        ),
        (
            q(Some(bx([1.0, 8.0, 4.0], [2.0, 9.0, 6.0])), visible),
            false,
        ),
        // Flush against the second doorway, covering it.
        (q(None, bx([20.0, 6.0, 0.0], [21.0, 10.0, 10.0])), true),
        // Meeting the second doorway only along its edge `y = 7`: the box's
        // interior starts past the doorway's.
        (q(None, bx([20.0, 5.0, 0.0], [21.0, 7.0, 10.0])), false),
        // A source box touching the first doorway's plane only at its
        // face, beside the doorway.
        (
            q(Some(bx([9.0, 3.0, 0.0], [10.0, 5.0, 10.0])), visible),
            false,
        ),
        // A source box meeting the first doorway only along its edge
        // `y = 3` (closed lines leave it there).
        (
            q(Some(bx([9.0, 3.0, 2.0], [10.0, 4.0, 8.0])), visible),
            false,
        ),
    ];
    let qs: Vec<RegionQuery> = cases.iter().map(|c| c.0).collect();
    let closed = run(&m, &qs, Prune::None);
    for prune in [Prune::None, Prune::Might] {
        let ans = run_open(&m, &qs, prune);
        for (i, (qq, want)) in cases.iter().enumerate() {
            assert_eq!(ans[i].visible, *want, "case {i}: {qq:?} ({prune:?})");
            assert!(
                !ans[i].visible || closed[i].visible,
                "case {i}: open visible, closed hidden"
            );
            if *want {
                assert!(check_witness(&m, qq, &ans[i]), "case {i}: inexact witness");
            }
        }
    }
    assert!(
        closed[2].visible && closed[7].visible && closed[9].visible,
        "closed lines graze"
    );
}

/// Open sight lines on a building: whole-cell boxes agree with the open
/// exact PVS, answers are a subset of the closed ones, sampled sight
/// segments (through portal interiors) into boxes are visible, and
/// neither pruning nor threads change an answer.
#[test]
fn open_lines_agree_with_the_open_pvs_and_sampling() {
    let b = build(100, 2, 3);
    let open_pvs = exact_pvs_with(&b.model, Lines::Open);
    let closed_pvs = exact_pvs_of_model(&b.model);
    let mut rng = SplitMix64::new(17);
    let mut qs = Vec::new();
    for _ in 0..200 {
        let from = rng.range_inclusive(0, b.model.cells - 1);
        let v = &closed_pvs.visible[from];
        let cell = v[rng.range_inclusive(0, v.len() - 1)];
        qs.push(RegionQuery {
            from,
            from_box: None,
            cell,
            region: cell_box(&b, cell),
        });
    }
    let ans = run_open(&b.model, &qs, Prune::Might);
    let one = region_visibility(&b.model, &qs, &opts_open(Prune::Baseline, 1))
        .unwrap()
        .answers;
    assert_eq!(ans, one, "the bounds' pruning and threads change nothing");
    let unpruned = run_open(&b.model, &qs, Prune::None);
    let mut differ = 0;
    for ((q, a), u) in qs.iter().zip(&ans).zip(&unpruned) {
        assert_eq!(a.visible, u.visible, "{q:?}: pruning changes the answer");
        assert_eq!(
            a.visible,
            open_pvs.sees(q.from, q.cell),
            "the whole cell {} as a box from {}, open lines",
            q.cell,
            q.from
        );
        if a.visible {
            assert!(check_witness(&b.model, q, a), "{q:?}: inexact witness");
        }
        if a.visible != closed_pvs.sees(q.from, q.cell) {
            differ += 1;
        }
    }
    let sampled = sampled_queries(&build(120, 2, 7), 99, 300);
    let b7 = build(120, 2, 7);
    let open = run_open(&b7.model, &sampled, Prune::None);
    let closed = run(&b7.model, &sampled, Prune::None);
    for (q, (o, c)) in sampled.iter().zip(open.iter().zip(&closed)) {
        assert!(
            o.visible,
            "a sampled sight segment reaches {q:?}; open lines say hidden"
        );
        assert!(c.visible);
        check_witness(&b7.model, q, o);
    }
    // Closed-only pairs exist in this building (doorways meeting at edges).
    let pairs = |p: &Pvs| p.visible.iter().map(|v| v.len()).sum::<usize>();
    assert!(pairs(&open_pvs) <= pairs(&closed_pvs));
    assert!(differ > 0, "no whole-cell box seen by closed lines only");
}

#[test]
fn bad_queries_are_rejected_with_the_query_named() {
    let m = corridor();
    let good = RegionQuery {
        from: 0,
        from_box: None,
        cell: 2,
        region: bx([21.0, 1.0, 1.0], [22.0, 2.0, 2.0]),
    };
    let cases: Vec<(RegionQuery, &str)> = vec![
        (RegionQuery { cell: 3, ..good }, "cell: cell 3 out of range"),
        (RegionQuery { from: 9, ..good }, "from: cell 9 out of range"),
        (
            RegionQuery {
                region: bx([23.0, 1.0, 1.0], [22.0, 2.0, 2.0]),
                ..good
            },
            "box: min x 23 > max x 22",
        ),
        (
            RegionQuery {
                region: bx([21.0, 1.0, 2.0], [22.0, 2.0, 2.0]),
                ..good
            },
            "positive extent",
        ),
        (
            RegionQuery {
                region: bx([21.0, f64::NAN, 1.0], [22.0, 2.0, 2.0]),
                ..good
            },
            "box: coordinate is not finite",
        ),
        (
            RegionQuery {
                from_box: Some(bx([1.0, 1.0, 1.0], [2.0, f64::INFINITY, 2.0])),
                ..good
            },
            "from_box: coordinate is not finite",
        ),
        (
            RegionQuery {
                region: bx([21.0, 1.0, 1.0], [1e300, 2.0, 2.0]),
                ..good
            },
            "box: coordinate magnitude",
        ),
    ];
    for (q, msg) in cases {
        let err = region_visibility(&m, &[good, q], &RegionOptions::default()).unwrap_err();
        assert_eq!(err.query, 1);
        let text = err.to_string();
        assert!(text.starts_with("query 1: "), "{text}");
        assert!(text.contains(msg), "{text} lacks {msg:?}");
    }
    let err = region_visibility(
        &m,
        &[RegionQuery {
            region: bx([1.0, 1.0, 1.0], [0.0, 2.0, 2.0]),
            ..good
        }],
        &RegionOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err.kind, RegionErrorKind::Empty { axis: 0, .. }));
}

// ---------------------------------------------------------------------------
// Generated buildings.

/// The cells a segment `a + t d` (`0 ≤ t ≤ 1`) from `start` passes through
/// portal interiors, with the parameter where it enters each; and whether
/// it ends (at `t = 1`) inside the last of them rather than at a wall or
/// within `1e-7` of an edge.
fn walk(b: &Building, start: usize, a: [f64; 3], d: [f64; 3]) -> (Vec<(usize, f64)>, bool) {
    const EPS: f64 = 1e-7;
    let mut out = Vec::new();
    let mut cur = start;
    loop {
        let bxc = b.boxes[cur];
        let mut t_exit = f64::INFINITY;
        let mut axis = 3;
        let mut second = f64::INFINITY;
        for k in 0..3 {
            if d[k] == 0.0 {
                continue;
            }
            let bound = if d[k] > 0.0 { bxc[1][k] } else { bxc[0][k] };
            let t = (bound - a[k]) / d[k];
            if t < t_exit {
                second = t_exit;
                t_exit = t;
                axis = k;
            } else if t < second {
                second = t;
            }
        }
        if t_exit >= 1.0 + EPS {
            return (out, true);
        }
        if t_exit >= 1.0 - EPS || axis == 3 || second - t_exit < EPS {
            return (out, false);
        }
        let q = [
            a[0] + t_exit * d[0],
            a[1] + t_exit * d[1],
            a[2] + t_exit * d[2],
        ];
        let face = if d[axis] > 0.0 {
            bxc[1][axis]
        } else {
            bxc[0][axis]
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
                return (out, false);
            }
        }
        let Some(n) = next else {
            return (out, false);
        };
        out.push((n, t_exit));
        cur = n;
    }
}

fn point_in(rng: &mut SplitMix64, bxc: &Aabb) -> [f64; 3] {
    std::array::from_fn(|k| rng.uniform(bxc.min[k], bxc.max[k]))
}

fn cell_box(b: &Building, c: usize) -> Aabb {
    Aabb::new(b.boxes[c][0], b.boxes[c][1])
}

/// A box of random size (at most `size`) around `p`, inside `within`.
fn box_around(rng: &mut SplitMix64, p: [f64; 3], within: &Aabb, size: f64) -> Aabb {
    let mut min = [0.0; 3];
    let mut max = [0.0; 3];
    for k in 0..3 {
        min[k] = (p[k] - rng.uniform(0.01, size)).max(within.min[k]);
        max[k] = (p[k] + rng.uniform(0.01, size)).min(within.max[k]);
    }
    Aabb::new(min, max)
}

/// Sight segments: from a random point of a random cell through a random
/// portal nearby, cut at a random point inside a cell they reach; each
/// gives a query (target box around the end point, and a source box around
/// the start point every other time) that must be visible.
fn sampled_queries(b: &Building, seed: u64, count: usize) -> Vec<RegionQuery> {
    let mut rng = SplitMix64::new(seed);
    let mut out = Vec::new();
    let mut tries = 0;
    while out.len() < count && tries < 200 * count {
        tries += 1;
        let start = rng.range_inclusive(0, b.model.cells - 1);
        let a = point_in(&mut rng, &cell_box(b, start));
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
        let mut aim = [0.0; 3];
        let (s, t) = (rng.next_f64(), rng.next_f64());
        for k in 0..3 {
            let lo = poly.iter().map(|v| v[k]).fold(f64::INFINITY, f64::min);
            let hi = poly.iter().map(|v| v[k]).fold(f64::NEG_INFINITY, f64::max);
            aim[k] = lo + (hi - lo) * if k % 2 == 0 { s } else { t };
        }
        let reach = rng.uniform(1.0, 30.0);
        let d: [f64; 3] = std::array::from_fn(|k| (aim[k] - a[k]) * reach);
        let (cells, _) = walk(b, start, a, d);
        if cells.is_empty() {
            continue;
        }
        let i = rng.range_inclusive(0, cells.len() - 1);
        let (cell, t_in) = cells[i];
        let t_out = cells.get(i + 1).map_or(1.0, |c| c.1);
        let t = rng.uniform(t_in, t_out);
        let p: [f64; 3] = std::array::from_fn(|k| a[k] + t * d[k]);
        let within = cell_box(b, cell);
        if !within.contains(p) {
            continue;
        }
        let region = box_around(&mut rng, p, &within, 2.0);
        let from_box = if out.len() % 2 == 1 {
            Some(box_around(&mut rng, a, &cell_box(b, start), 2.0))
        } else {
            None
        };
        if !region.contains(p) || from_box.is_some_and(|s| !s.contains(a)) {
            continue;
        }
        out.push(RegionQuery {
            from: start,
            from_box,
            cell,
            region,
        });
    }
    out
}

#[test]
fn sampled_sight_segments_into_boxes_are_visible() {
    let b = build(120, 2, 7);
    let qs = sampled_queries(&b, 99, 600);
    assert!(qs.len() >= 500, "only {} queries", qs.len());
    let ans = run(&b.model, &qs, Prune::Might);
    let pvs = exact_pvs_of_model(&b.model);
    let mut exact = 0;
    for (q, a) in qs.iter().zip(&ans) {
        assert!(
            a.visible,
            "a sampled sight segment reaches {q:?}; reported hidden"
        );
        assert!(pvs.sees(q.from, q.cell));
        if check_witness(&b.model, q, a) {
            exact += 1;
        }
    }
    assert!(
        exact * 100 >= qs.len() * 95,
        "{exact} of {} witnesses exact",
        qs.len()
    );
}

#[test]
fn whole_cell_boxes_agree_with_the_exact_pvs() {
    let b = build(100, 2, 3);
    let pvs = exact_pvs_of_model(&b.model);
    let mut rng = SplitMix64::new(5);
    let mut qs = Vec::new();
    for _ in 0..300 {
        let from = rng.range_inclusive(0, b.model.cells - 1);
        // Half from the PVS, half anywhere.
        let cell = if rng.next_f64() < 0.5 {
            let v = &pvs.visible[from];
            v[rng.range_inclusive(0, v.len() - 1)]
        } else {
            rng.range_inclusive(0, b.model.cells - 1)
        };
        qs.push(RegionQuery {
            from,
            from_box: None,
            cell,
            region: cell_box(&b, cell),
        });
    }
    let with = run(&b.model, &qs, Prune::Might);
    let without = run(&b.model, &qs, Prune::None);
    let one = region_visibility(&b.model, &qs, &opts(Prune::Baseline, 1))
        .unwrap()
        .answers;
    assert_eq!(with, one, "pruning and threads change nothing");
    let mut hidden = 0;
    for (i, q) in qs.iter().enumerate() {
        assert_eq!(with[i].visible, without[i].visible, "{q:?}");
        assert_eq!(
            with[i].visible,
            pvs.sees(q.from, q.cell),
            "the whole cell {} as a box from {}",
            q.cell,
            q.from
        );
        if with[i].visible {
            check_witness(&b.model, q, &with[i]);
        } else {
            hidden += 1;
        }
    }
    assert!(hidden > 0 && hidden < qs.len());
}

/// Whether some of `samples` segments from a random point of the source
/// (box or cell) to a random point of the target box runs through portal
/// interiors and ends in the target cell.
fn sampled_reaches(b: &Building, q: &RegionQuery, samples: usize, seed: u64) -> bool {
    let mut rng = SplitMix64::new(seed);
    let src = q.from_box.unwrap_or_else(|| cell_box(b, q.from));
    for _ in 0..samples {
        let a = point_in(&mut rng, &src);
        let r = point_in(&mut rng, &q.region);
        let d: [f64; 3] = std::array::from_fn(|k| r[k] - a[k]);
        let (cells, ended) = walk(b, q.from, a, d);
        if ended && cells.last().is_some_and(|c| c.0 == q.cell) {
            return true;
        }
    }
    false
}

#[test]
fn hidden_boxes_in_visible_cells_are_never_hit_by_sampled_segments() {
    let b = build(100, 1, 11);
    let pvs = exact_pvs_of_model(&b.model);
    let mut rng = SplitMix64::new(3);
    // Small boxes in the corners of cells the source sees (not neighbours).
    let mut qs = Vec::new();
    while qs.len() < 400 {
        let from = rng.range_inclusive(0, b.model.cells - 1);
        let v = &pvs.visible[from];
        let cell = v[rng.range_inclusive(0, v.len() - 1)];
        if cell == from || b.model.neighbors(from).iter().any(|n| n.1 == cell) {
            continue;
        }
        let cb = cell_box(&b, cell);
        let corner: [f64; 3] = std::array::from_fn(|k| {
            if rng.next_f64() < 0.5 {
                cb.min[k]
            } else {
                cb.max[k]
            }
        });
        let region = box_around(&mut rng, corner, &cb, 2.5);
        let from_box = if qs.len() % 4 == 3 {
            let sb = cell_box(&b, from);
            let c = point_in(&mut rng, &sb);
            Some(box_around(&mut rng, c, &sb, 3.0))
        } else {
            None
        };
        qs.push(RegionQuery {
            from,
            from_box,
            cell,
            region,
        });
    }
    let ans = run(&b.model, &qs, Prune::Might);
    let none = region_visibility(&b.model, &qs, &opts(Prune::None, 1))
        .unwrap()
        .answers;
    for (i, (a, n)) in ans.iter().zip(&none).enumerate() {
        assert_eq!(
            a.visible, n.visible,
            "query {i}: pruning changes the answer"
        );
    }
    let mut hidden = 0;
    let mut visible = 0;
    for (i, (q, a)) in qs.iter().zip(&ans).enumerate() {
        if a.visible {
            visible += 1;
            check_witness(&b.model, q, a);
        } else {
            hidden += 1;
            assert!(
                !sampled_reaches(&b, q, 3000, i as u64),
                "a sampled segment reaches the hidden box of {q:?}"
            );
        }
    }
    assert!(hidden >= 20, "only {hidden} hidden boxes in visible cells");
    assert!(visible >= 20, "only {visible} visible corner boxes");
}

// ---------------------------------------------------------------------------
// A shipped Quake portal file (windings not all exactly planar and convex).

#[test]
fn boxes_on_exact_pvs_witness_lines_of_a_portal_file_are_visible() {
    let text = data_file("lqdm13_a3.prt").expect("cannot find lqdm13_a3.prt");
    let m = Model::from_prt(&text).unwrap();
    let sources = [0usize, 7];
    let opts_none = PvsOptions {
        method: PvsMethod::Exact,
        threads: Some(2),
        prune: Prune::None,
        lines: Lines::Closed,
    };
    let (p, _) = antipenumbra::cells::pvs::exact_pvs_of(&m, &opts_none, &sources);
    let unit = |v: [f64; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|x| x / l)
    };
    // Where the line a → b crosses the plane of a portal's first three points.
    let crossing = |q: usize, a: [f64; 3], b: [f64; 3]| -> [f64; 3] {
        let poly = &m.portals[q].polygon;
        let (p0, p1, p2) = (poly[0], poly[1], poly[2]);
        let e1: [f64; 3] = std::array::from_fn(|k| p1[k] - p0[k]);
        let e2: [f64; 3] = std::array::from_fn(|k| p2[k] - p0[k]);
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let d: [f64; 3] = std::array::from_fn(|k| b[k] - a[k]);
        let t = (0..3).map(|k| n[k] * (p0[k] - a[k])).sum::<f64>()
            / (0..3).map(|k| n[k] * d[k]).sum::<f64>();
        std::array::from_fn(|k| a[k] + t * d[k])
    };
    let around = |c: [f64; 3]| Aabb::new(c.map(|x| x - 0.5), c.map(|x| x + 0.5));
    let mut qs = Vec::new();
    for w in p.witnesses.iter().filter(|w| w.exact) {
        let [a, b] = w.line;
        let u = unit(std::array::from_fn(|k| b[k] - a[k]));
        let x_last = crossing(*w.portals.last().unwrap(), a, b);
        let x_first = crossing(w.portals[0], a, b);
        let target = around(std::array::from_fn(|k| x_last[k] + 2.0 * u[k]));
        let source = around(std::array::from_fn(|k| x_first[k] - 2.0 * u[k]));
        for from_box in [None, Some(source)] {
            qs.push(RegionQuery {
                from: w.from,
                from_box,
                cell: w.to,
                region: target,
            });
        }
    }
    assert!(qs.len() >= 20, "only {} queries", qs.len());
    let ans = region_visibility(&m, &qs, &opts(Prune::None, 2))
        .unwrap()
        .answers;
    for (q, a) in qs.iter().zip(&ans) {
        assert!(
            a.visible,
            "a box on a witness line is reported hidden: {q:?}"
        );
        let w = a.witness.as_ref().unwrap();
        let mut cell = q.from;
        for &pp in &w.portals {
            cell = m.portals[pp].other(cell);
        }
        assert_eq!(cell, q.cell);
        if w.exact && w.portals.iter().all(|&pp| m.portals[pp].convex) {
            check_witness(&m, q, a);
        }
    }
}
