//! The open sight-line convention of the exact PVS (`Lines::Open`): only
//! lines through the portals' relative interiors, strictly in order, count.
//! Checked here: open ⊆ closed ⊆ baseline on buildings and on pieces of the
//! shipped portal files, the open PVS is symmetric, every exact open witness
//! crosses the relative interiors strictly in order (an independent exact
//! check, `common::sight::crossings_in`), hand-built scenes whose only sight
//! lines lie in a plane or pass through one point are hidden (and scenes
//! with an open set of lines are not), and the result does not depend on
//! threads, pruning or shards. Sampled segments through portal interiors
//! are checked in `tests/pvs.rs` (`every_sampled_sight_line_is_visible`).

mod common;

use antipenumbra::cells::building::{self, BuildingOptions};
use antipenumbra::cells::pvs::{
    baseline_pvs, exact_pvs, exact_pvs_of, Lines, Prune, Pvs, PvsMethod, PvsOptions,
};
use antipenumbra::cells::{Model, Portal};
use common::sight::crossings_in;
use common::{data_file, orient_toward, sub_model};

fn opts(lines: Lines, threads: usize, prune: bool) -> PvsOptions {
    PvsOptions {
        method: PvsMethod::Exact,
        threads: Some(threads),
        prune: if prune { Prune::Might } else { Prune::None },
        lines,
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

fn check_symmetric(m: &Model, p: &Pvs, what: &str) {
    for c in 0..m.cells {
        let v = &p.visible[c];
        assert!(v.windows(2).all(|w| w[0] < w[1]));
        assert!(p.sees(c, c));
        for &(q, o) in m.neighbors(c) {
            // A neighbour is seen unless the portal has no area.
            if m.portals[q].polygon.len() >= 3 {
                assert!(p.sees(c, o) || !p.sees(o, c), "{what}: {c} / {o}");
            }
        }
        for &o in v {
            assert!(p.sees(o, c), "{what}: {c} sees {o} but not back");
        }
    }
}

/// Checks every witness of the open run: a chain of distinct cells, and, if
/// exact and every portal is an exactly planar convex winding, a line
/// through the relative interiors strictly in order. Returns (exact,
/// checked geometrically, pairs).
fn check_open_witnesses(m: &Model, p: &Pvs, what: &str) -> (usize, usize, usize) {
    let pairs: usize = p.visible.iter().map(|v| v.len() - 1).sum();
    assert_eq!(p.witnesses.len(), pairs, "{what}: one witness per pair");
    let (mut exact, mut checked) = (0, 0);
    for w in &p.witnesses {
        let mut cell = w.from;
        let mut cells = vec![cell];
        for &q in &w.portals {
            assert!(m.portals[q].cells.contains(&cell));
            cell = m.portals[q].other(cell);
            assert!(!cells.contains(&cell), "{what}: a cell repeats");
            cells.push(cell);
        }
        assert_eq!(cell, w.to);
        if w.exact {
            exact += 1;
            if w.portals.iter().all(|&q| m.portals[q].convex) {
                checked += 1;
                if let Err(e) = crossings_in(m, &w.portals, w.line, true) {
                    panic!(
                        "{what}: open witness {} -> {} via {:?}: {e}",
                        w.from, w.to, w.portals
                    );
                }
            }
        }
    }
    (exact, checked, pairs)
}

/// open ⊆ closed ⊆ baseline (exact runs unpruned, so that they do not
/// depend on the bounds checked against), pruning changes no visible set, the
/// open PVS is symmetric and its witnesses strict. Returns (open, closed)
/// and the witness counts of the open run.
fn check_nesting(m: &Model, what: &str) -> (Pvs, Pvs, (usize, usize, usize)) {
    let open = exact_pvs(m, &opts(Lines::Open, 2, false));
    let closed = exact_pvs(m, &opts(Lines::Closed, 2, false));
    let base = baseline_pvs(m, &PvsOptions::default());
    assert_contains(&closed, &open, &format!("{what}: closed ⊇ open"));
    assert_contains(&base, &closed, &format!("{what}: baseline ⊇ closed"));
    let pruned = exact_pvs(m, &opts(Lines::Open, 2, true));
    assert_eq!(pruned.visible, open.visible, "{what}: pruning changes open");
    // (The witnesses may differ: the walks' sampled lines are aimed at
    // their bounds' cells. Both sets are checked.)
    check_open_witnesses(m, &pruned, &format!("{what}, pruned"));
    check_symmetric(m, &open, what);
    let counts = check_open_witnesses(m, &open, what);
    (open, closed, counts)
}

#[test]
fn open_nests_in_closed_and_the_baseline_on_buildings() {
    for (rooms, floors, seed) in [(100, 1, 1), (150, 2, 3)] {
        let b = building::generate(&BuildingOptions {
            rooms,
            floors,
            seed,
        })
        .unwrap();
        let what = format!("building {rooms}/{floors}/{seed}");
        let (open, closed, (exact, checked, pairs)) = check_nesting(&b.model, &what);
        // Every witness exact and checked: the open set of lines of a
        // visible pair is full-dimensional.
        assert_eq!(
            exact, pairs,
            "{what}: {exact} of {pairs} open witnesses exact"
        );
        assert_eq!(checked, pairs);
        // Generated buildings have aligned doorways seen only by grazing
        // lines: the open PVS is strictly smaller.
        assert!(
            open.totals().pairs < closed.totals().pairs,
            "{what}: {} vs {}",
            open.totals().pairs,
            closed.totals().pairs
        );
    }
}

#[test]
fn open_nests_in_closed_and_the_baseline_on_portal_file_pieces() {
    let mut totals = [0usize; 3];
    let mut smaller = 0;
    for (name, starts, size) in [
        ("start.prt", [0usize, 40, 120], 16),
        ("lqdm13_a3.prt", [0, 7, 60], 24),
    ] {
        let text = data_file(name).unwrap_or_else(|| panic!("cannot find {name}"));
        let m = Model::from_prt(&text).unwrap();
        for start in starts {
            let sub = sub_model(&m, start, size);
            let what = format!("{name} around {start}");
            let (open, closed, (e, c, p)) = check_nesting(&sub, &what);
            if open.totals().pairs < closed.totals().pairs {
                smaller += 1;
            }
            for (t, x) in totals.iter_mut().zip([e, c, p]) {
                *t += x;
            }
        }
    }
    let [exact, checked, pairs] = totals;
    eprintln!("open witnesses on portal file pieces: {exact} exact of {pairs}, {checked} checked");
    // Nearly every open witness exact (start.prt around 40 has one pair,
    // through a non-planar winding and a small triangle with an edge along
    // the two planes' common line, where no `f64` candidate line passes
    // strictly; the pair is visible by the cone's exact decision).
    assert!(
        exact * 100 >= pairs * 99,
        "{exact} of {pairs} open witnesses exact"
    );
    assert!(checked > 0);
    eprintln!("pieces where the open PVS is smaller: {smaller}");
}

/// Three doorways in the walls `x = 0, 1, 2`: `y ∈ [0, 1]`, `[1, 2]` and
/// `last`, `z ∈ [0, 1]`.
fn doorways(last: [f64; 2], middle_z: [f64; 2]) -> Model {
    let wall = |x: f64, y: [f64; 2], z: [f64; 2]| {
        vec![
            [x, y[0], z[0]],
            [x, y[1], z[0]],
            [x, y[1], z[1]],
            [x, y[0], z[1]],
        ]
    };
    let portals = vec![
        Portal::new([0, 1], wall(0.0, [0.0, 1.0], [0.0, 1.0])),
        Portal::new([1, 2], wall(1.0, [1.0, 2.0], middle_z)),
        Portal::new([2, 3], wall(2.0, last, [0.0, 1.0])),
    ];
    Model::new(4, portals, None).unwrap()
}

/// Cells `0..=k` around the z axis: cell `i` between the vertical
/// half-planes at angles `angles[i]` and `angles[i + 1]`, portal `i` on the
/// half-plane at `angles[i + 1]` between cells `i` and `i + 1`. `shape`:
/// `None`, a rectangle on the axis segment `0 ≤ z ≤ 1` (all portals share
/// that edge); `Some(up)`, a triangle with its apex at the origin opening
/// upwards (`0 ≤ z ≤ r` at distance `r`) or downwards, per portal.
fn fan(angles: &[f64], shape: Option<&[bool]>) -> Model {
    let portals = angles[1..angles.len() - 1]
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            let (c, s) = (t.cos(), t.sin());
            let poly = match shape {
                None => vec![[0.0, 0.0, 0.0], [c, s, 0.0], [c, s, 1.0], [0.0, 0.0, 1.0]],
                Some(up) => {
                    let h = if up[i] { 1.0 } else { -1.0 };
                    vec![[0.0, 0.0, 0.0], [c, s, 0.0], [c, s, h]]
                }
            };
            // Into cell i: towards smaller angles, (sin t, −cos t, 0), the
            // opposite of the Newell normal.
            let poly = orient_toward(poly, [s, -c, 0.0]);
            Portal::new([i, i + 1], poly)
        })
        .collect();
    Model::new(angles.len() - 1, portals, None).unwrap()
}

fn both(m: &Model) -> (Pvs, Pvs) {
    let closed = exact_pvs(m, &opts(Lines::Closed, 1, false));
    let open = exact_pvs(m, &opts(Lines::Open, 1, false));
    assert_contains(&closed, &open, "closed ⊇ open");
    check_symmetric(m, &open, "hand-built");
    let (exact, _, pairs) = check_open_witnesses(m, &open, "hand-built");
    assert_eq!(exact, pairs);
    (closed, open)
}

#[test]
fn pairs_seen_only_along_a_plane_or_through_a_point_are_hidden_with_open_lines() {
    // Only lines in the plane y = 1 pass all three doorways.
    let (closed, open) = both(&doorways([0.0, 1.0], [0.0, 1.0]));
    assert!(
        closed.sees(0, 3) && closed.sees(3, 0),
        "{:?}",
        closed.visible
    );
    assert!(!open.sees(0, 3) && !open.sees(3, 0), "{:?}", open.visible);
    assert!(open.sees(0, 2) && open.sees(1, 3));
    // The last doorway widened to y ≤ 1.5: an open set of lines.
    let (closed, open) = both(&doorways([0.0, 1.5], [0.0, 1.0]));
    assert!(closed.sees(0, 3) && open.sees(0, 3), "{:?}", open.visible);
    // The middle doorway moved up to z ∈ [1, 2]: only lines through the
    // corner (1, 1, 1).
    let (closed, open) = both(&doorways([0.0, 1.0], [1.0, 2.0]));
    assert!(closed.sees(0, 3), "{:?}", closed.visible);
    assert!(!open.sees(0, 3), "{:?}", open.visible);
    // A fan of wedges around one shared point, the triangular portals
    // opening alternately up and down: a line crossing them in order near
    // the point would have a height of sign +, −, + at three points, so only
    // lines in the plane z = 0 (through the portals' edges) pass.
    let angles = [0.0, 0.5, 1.1, 1.6, 2.2];
    let (closed, open) = both(&fan(&angles, Some(&[true, false, true])));
    assert!(closed.sees(0, 3), "{:?}", closed.visible);
    assert!(!open.sees(0, 3), "{:?}", open.visible);
    assert!(open.sees(0, 1) && open.sees(0, 2) && open.sees(1, 3));
    // All opening upwards: lines just above z = 0 pass.
    let (closed, open) = both(&fan(&angles, Some(&[true, true, true])));
    assert!(closed.sees(0, 3) && open.sees(0, 3), "{:?}", open.visible);
}

#[test]
fn fans_around_a_shared_edge_stay_visible_with_open_lines() {
    // Portals sharing the edge 0 ≤ z ≤ 1 of the z axis, turning by less
    // than half a turn: lines through a point of the edge pass them all
    // (closed), and so do lines passing the edge at a small distance,
    // crossing the half-planes in turn (open). Beyond half a turn neither.
    let (closed, open) = both(&fan(&[0.0, 0.7, 1.3, 2.0, 2.6], None));
    assert!(closed.sees(0, 3) && open.sees(0, 3), "{:?}", open.visible);
    let far = [0.0, 1.2, 2.4, 3.6, 4.8, 6.0];
    let (closed, open) = both(&fan(&far, None));
    assert!(
        !closed.sees(0, 4) && !open.sees(0, 4),
        "{:?}",
        closed.visible
    );
    assert!(open.sees(0, 3), "{:?}", open.visible);
}

#[test]
fn open_results_do_not_depend_on_threads_pruning_or_shards() {
    let b = building::generate(&BuildingOptions {
        rooms: 120,
        floors: 2,
        seed: 4,
    })
    .unwrap();
    let m = &b.model;
    let one = exact_pvs(m, &opts(Lines::Open, 1, true));
    let two = exact_pvs(m, &opts(Lines::Open, 2, true));
    assert_eq!(one.visible, two.visible);
    assert_eq!(one.witnesses, two.witnesses);
    assert_eq!(one.sequences_explored, two.sequences_explored);
    let full = PvsOptions {
        prune: Prune::Baseline,
        ..opts(Lines::Open, 2, true)
    };
    let all: Vec<usize> = (0..m.cells).collect();
    let (r, _) = exact_pvs_of(m, &full, &all);
    assert_eq!(r.visible, one.visible, "pruning with the baseline");
    let sources: Vec<usize> = (0..m.cells).filter(|c| c % 3 == 2).collect();
    let (part, _) = exact_pvs_of(m, &opts(Lines::Open, 2, true), &sources);
    for (i, &c) in sources.iter().enumerate() {
        assert_eq!(part.visible[i], one.visible[c]);
    }
}
