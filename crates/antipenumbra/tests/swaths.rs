//! Extremal swaths and the loops of penumbral swaths (paper, sections 4–6),
//! checked on random and hand-made scenes: every sample is a stabbing line
//! tight on the generators, ends agree with the face lattice, every extremal
//! line ends some swath, loops close, and the class agrees with what points
//! beyond the last hole see on either side of the swath.

use antipenumbra::stabbing::FaceRef;
use antipenumbra::swath::{interval_class_of, probe_class_of, ruling_class_of, SwathFace};
use antipenumbra::view::{view_from, Region};
use antipenumbra::{
    compute, generate, Component, Computation, Plucker, Scene, SwathClass, SwathKind,
};

mod common;
use common::{add, cross, dot, example, mul, norm, sub};

/// How strictly to check a scene.
#[derive(Clone, Copy, PartialEq)]
enum Mode {
    /// Generic input: also closed loops, four swaths at every extremal line,
    /// no degenerate swath.
    Generic,
    /// Degenerate input: the sample, incidence, coverage and view checks.
    Degenerate,
    /// Generic input with features far below the view test's displacements
    /// (near-copies): the generic structural checks, no view check.
    NearTie,
}

/// Statistics of the view test.
#[derive(Default, Debug)]
struct ViewStats {
    checked: usize,
    skipped: usize,
    /// Points beside internal swaths whose two sides were seen to differ in aspect.
    aspect: usize,
}

/// The structural checks shared by every scene.
fn check(scene: &Scene, mode: Mode, stats: &mut ViewStats) -> Computation {
    let c = compute(scene);
    let tol = 1e-7;
    let lines = &c.extremal_lines;
    let f = c.lattice.f_vector();
    assert_eq!(
        c.lattice.euler_characteristic(),
        1 - (-1i64).pow(f.len() as u32),
        "Euler's relation fails for {f:?}"
    );
    let edge_lines: Vec<Plucker> = scene
        .edges()
        .iter()
        .map(|e| Plucker::from_points(e.from, e.to).normalized())
        .collect();
    // polytope edge index of each lattice 1-face
    let edge_of = |s: usize| -> usize {
        let v = &c.lattice.faces[1][s].vertices;
        let key = (v[0].min(v[1]), v[0].max(v[1]));
        c.polytope
            .edges()
            .iter()
            .position(|&(a, b)| (a.min(b), a.max(b)) == key)
            .expect("lattice edge is a polytope edge")
    };
    let mut ends_at = vec![0usize; lines.len()];
    for (si, s) in c.swaths.iter().enumerate() {
        assert!(
            s.samples.len() >= 8,
            "swath {si} has {} samples",
            s.samples.len()
        );
        assert_eq!(s.samples.len(), s.lines.len());
        for (k, [p, q]) in s.samples.iter().enumerate() {
            assert!(
                scene.stabs_closed(*p, sub(*q, *p), tol),
                "sample {k} of swath {si} ({:?}) does not stab",
                s.kind
            );
            let pl = Plucker::from_points(*p, *q).normalized();
            for &e in &s.edges {
                let side = pl.side(&edge_lines[e]);
                assert!(
                    side.abs() < tol,
                    "sample {k} of swath {si} misses generator {e}: {side}"
                );
            }
        }
        if !s.family {
            assert_eq!(s.ends.len(), 2);
            assert_eq!(s.samples[0], lines[s.ends[0]].through);
            assert_eq!(s.samples[s.samples.len() - 1], lines[s.ends[1]].through);
        }
        for &l in &s.ends {
            ends_at[l] += 1;
            match s.face {
                SwathFace::Face(fi) => {
                    let face = &c.lattice.faces[2][fi];
                    match lines[l].face {
                        FaceRef::Vertex(v) => assert!(face.vertices.contains(&v)),
                        FaceRef::Edge(e) => assert!(
                            face.subfaces.iter().any(|&sf| edge_of(sf) == e),
                            "end {l} of swath {si} is on an edge outside its face"
                        ),
                    }
                    // the generators are tight on the end line
                    for g in &s.edges {
                        assert!(lines[l].edges.contains(g));
                    }
                }
                SwathFace::Edge(e) => {
                    let (a, b) = c.polytope.edges()[e];
                    assert!(
                        lines[l].face == FaceRef::Vertex(a) || lines[l].face == FaceRef::Vertex(b)
                    );
                }
            }
        }
        if s.kind == SwathKind::VE {
            // two independent exact classifiers: the separating plane and the
            // certified probe line
            assert_eq!(
                probe_class_of(scene, s),
                Some(s.class),
                "VE swath {si}: the probe line disagrees with the separating plane"
            );
        }
        // the other ruling (rank-3 faces): the paper's EEE test, and any
        // degenerate swath on a regulus
        match (s.kind, ruling_class_of(scene, s)) {
            (SwathKind::EEE, r) => assert_eq!(
                r,
                Some(s.class),
                "EEE swath {si}: the other ruling disagrees with the paper's test"
            ),
            (_, Some(r)) => assert_eq!(r, s.class, "swath {si}: the other ruling disagrees"),
            (_, None) => {}
        }
        // the probe line from the face's constraints alone (no samples)
        if s.kind == SwathKind::Degenerate {
            if let Some(r) = interval_class_of(scene, s) {
                assert_eq!(r, s.class, "swath {si}: the sample-free probe disagrees");
            }
        }
        assert!(
            s.exact_class,
            "swath {si} ({:?}, edges {:?}, family {}) is not classified exactly",
            s.kind, s.edges, s.family
        );
    }
    for (l, line) in lines.iter().enumerate() {
        assert!(
            ends_at[l] > 0 || line.bounds_family || isolated(scene, line.through),
            "extremal line {l} ({:?}) ends no swath",
            line.kind
        );
    }
    // components
    let penumbral: Vec<usize> = (0..c.swaths.len())
        .filter(|&s| c.swaths[s].class == SwathClass::Penumbral)
        .collect();
    let mut listed: Vec<usize> = c
        .components
        .iter()
        .flat_map(|k| k.swaths.iter().chain(&k.inner).copied())
        .collect();
    listed.sort_unstable();
    assert_eq!(
        listed, penumbral,
        "every penumbral swath in exactly one component"
    );
    if lines.is_empty() {
        assert!(c.swaths.is_empty() && c.components.is_empty());
    }
    for k in &c.components {
        // every walk closes (a pencil on a polytope edge entirely on the
        // quadric is a swath, so no line ends an odd number of them)
        assert!(
            k.closed,
            "open component {:?} of {:?}",
            k.swaths,
            scene.polygons()
        );
        if k.swaths.len() == 1 {
            // a lone swath is a flat antipenumbra: no point near it sees any area
            let s = &c.swaths[k.swaths[0]];
            assert!(
                isolated(scene, s.samples[s.samples.len() / 2]),
                "lone swath {:?} is not flat",
                k.swaths
            );
        }
        check_walk(&c, k);
        check_inner(scene, &c, k);
    }
    if mode == Mode::Generic || mode == Mode::NearTie {
        assert!(lines.iter().all(|l| !l.bounds_family));
        for (l, &n) in ends_at.iter().enumerate() {
            assert_eq!(n, 4, "extremal line {l} ends {n} swaths, not 4");
        }
        assert_eq!(c.swaths.len(), 2 * lines.len());
        for k in &c.components {
            assert!(k.closed);
            check_loop(&c, &k.swaths);
        }
        for (si, s) in c.swaths.iter().enumerate() {
            assert_ne!(s.kind, SwathKind::Degenerate, "generic scene, swath {si}");
        }
    }
    for (si, s) in c.swaths.iter().enumerate() {
        if !s.family && mode != Mode::NearTie {
            view_check(scene, &c, si, stats);
        }
    }
    c
}

/// Whether the stabbing line through `[p, q]` (its crossings of the first and
/// last polygon planes) is isolated: points beyond the last hole just off it,
/// in eight directions at three distances, see none of the light.
fn isolated(scene: &Scene, [p, q]: [[f64; 3]; 2]) -> bool {
    let d = sub(q, p);
    let helper = if d[0].abs() < 0.6 * norm(d) {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = cross(d, helper);
    let e1 = mul(e1, 1.0 / norm(e1));
    let e2 = cross(d, e1);
    let e2 = mul(e2, 1.0 / norm(e2));
    let x = add(q, mul(d, 0.25));
    (0..8).all(|k| {
        let a = k as f64 * std::f64::consts::FRAC_PI_4;
        [1e-3, 1e-6, 1e-9].iter().all(|&r| {
            let y = add(x, mul(add(mul(e1, a.cos()), mul(e2, a.sin())), r * norm(d)));
            view_from(scene, y).unwrap().fraction == 0.0
        })
    })
}

/// A closed component is a closed walk: consecutive swaths (and the last
/// with the first) share an end line, the walk passes each line of the
/// component as often as half the number of its penumbral swaths. An open one
/// has an end line shared by an odd number of penumbral swaths.
fn check_walk(c: &Computation, k: &Component) {
    // the swaths walked (a planar piece's second half-ring is left off)
    let inner: Vec<usize> = c.components.iter().flat_map(|k| k.inner.clone()).collect();
    let walked: Vec<usize> = (0..c.swaths.len())
        .filter(|i| !inner.contains(i) && c.swaths[*i].class == SwathClass::Penumbral)
        .collect();
    // the ends a swath is walked between: a two-parameter family (in a walk
    // with other swaths) is crossed between the lines of its ring that other
    // swaths end at
    let ends_of = |s: usize| -> Vec<usize> {
        let w = &c.swaths[s];
        if !w.family || k.swaths.len() == 1 {
            return w.ends.clone();
        }
        w.ends
            .iter()
            .copied()
            .filter(|l| {
                walked
                    .iter()
                    .any(|&t| t != s && c.swaths[t].ends.contains(l))
            })
            .collect()
    };
    let degree = |l: usize| walked.iter().filter(|&&i| ends_of(i).contains(&l)).count();
    let mut lines: Vec<usize> = k.swaths.iter().flat_map(|&s| ends_of(s)).collect();
    lines.sort_unstable();
    lines.dedup();
    if !k.closed {
        assert!(
            lines.iter().any(|&l| degree(l) % 2 == 1),
            "component {:?} is open although every line has even degree",
            k.swaths
        );
        return;
    }
    let n = k.swaths.len();
    if n == 1 && lines.iter().all(|&l| degree(l) == 1) {
        // a flat antipenumbra, walked along its one swath and back
        return;
    }
    // the lines passed: from the first swath's entry onwards
    let mut passed: Vec<usize> = Vec::new();
    let first = &ends_of(k.swaths[0]);
    let last = &ends_of(k.swaths[n - 1]);
    let mut from = *first
        .iter()
        .find(|l| last.contains(l))
        .expect("the walk closes");
    for i in 0..n {
        let e = &ends_of(k.swaths[i]);
        assert_eq!(e.len(), 2, "swath {} walked between two lines", k.swaths[i]);
        assert!(e.contains(&from), "walk {:?} broken at {i}", k.swaths);
        let to = if e[0] == from { e[1] } else { e[0] };
        passed.push(to);
        from = to;
    }
    assert!(first.contains(&from), "walk {:?} does not close", k.swaths);
    for l in lines {
        let times = passed.iter().filter(|&&x| x == l).count();
        assert_eq!(times * 2, degree(l), "line {l} in walk {:?}", k.swaths);
    }
}

/// The swaths a closed walk leaves off (the second half of the ring around a
/// planar piece of the boundary) cover, on a receiver plane beyond the last
/// hole, only what the walked swaths cover: every sample of an inner swath
/// lies on the trace polyline of some walked swath (pencils in one plane give
/// straight traces, so the polylines through the samples are exact up to
/// rounding).
fn check_inner(scene: &Scene, c: &Computation, k: &Component) {
    if k.inner.is_empty() {
        return;
    }
    assert!(k.closed);
    let last = scene.polygon_count() - 1;
    let (o, nrm) = scene.plane(last);
    let (o0, _) = scene.plane(0);
    let gap = dot(sub(o, o0), nrm).abs();
    let origin = add(o, mul(nrm, 0.5 * gap));
    let hit = |[p, q]: [[f64; 3]; 2]| {
        let d = sub(q, p);
        add(p, mul(d, dot(sub(origin, p), nrm) / dot(d, nrm)))
    };
    let walked: Vec<Vec<[f64; 3]>> = k
        .swaths
        .iter()
        .map(|&s| c.swaths[s].samples.iter().map(|&sm| hit(sm)).collect())
        .collect();
    let tol = 1e-7 * gap.max(1.0);
    for &s in &k.inner {
        assert_eq!(c.swaths[s].class, SwathClass::Penumbral);
        for &sm in &c.swaths[s].samples {
            let x = hit(sm);
            let on = walked.iter().any(|poly| {
                poly.windows(2).any(|w| {
                    let (a, b) = (w[0], w[1]);
                    let ab = sub(b, a);
                    let len2 = dot(ab, ab);
                    let t = if len2 > 0.0 {
                        (dot(sub(x, a), ab) / len2).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    norm(sub(x, add(a, mul(ab, t)))) <= tol
                })
            });
            assert!(on, "inner swath {s} leaves the walked traces at {x:?}");
        }
    }
}

/// Each end of a loop's swath is shared with exactly the neighbouring swath of
/// the loop, and with no other penumbral swath.
fn check_loop(c: &Computation, order: &[usize]) {
    let k = order.len();
    let shared = |a: usize, b: usize| -> Vec<usize> {
        c.swaths[a]
            .ends
            .iter()
            .copied()
            .filter(|l| c.swaths[b].ends.contains(l))
            .collect()
    };
    for i in 0..k {
        let (s, t) = (order[i], order[(i + 1) % k]);
        if k > 2 {
            assert_eq!(shared(s, t).len(), 1, "loop {order:?} broken at {s}, {t}");
        }
        for &l in &c.swaths[s].ends {
            let n = c
                .swaths
                .iter()
                .filter(|w| w.class == SwathClass::Penumbral && w.ends.contains(&l))
                .count();
            assert_eq!(n, 2, "line {l} is shared by {n} penumbral swaths");
        }
    }
}

/// The class against what points just beyond the last hole see: a point on
/// a middle sample line, beyond the last hole, displaced across the swath
/// surface both ways. Penumbral: one side in the umbra, the other lit; internal:
/// both lit.
///
/// The lit side of an internal swath can be extremely thin when the whole
/// stabbing set is (in crowded random scenes the visible fraction can be
/// 1e-11): close to the last hole, reaching it means pivoting about a nearby
/// generator, which soon violates the other constraints. So the displacement
/// is tried at 1e-7, 1e-9 and 1e-11 of the line's length: both sides lit at
/// some size means internal, one side dark (exactly, `Region::Umbra`) and the
/// other lit at every size means penumbral.
fn view_check(scene: &Scene, c: &Computation, si: usize, stats: &mut ViewStats) {
    let s = &c.swaths[si];
    let n = s.samples.len();
    let mut verdicts = Vec::new();
    for k in [n / 2 - 1, n / 2, n / 2 + 1] {
        let beyond = |j: usize, kappa: f64| {
            let [p, q] = s.samples[j];
            add(q, mul(sub(q, p), kappa))
        };
        for kappa in [0.1, 0.5] {
            let d = sub(s.samples[k][1], s.samples[k][0]);
            let normal = cross(d, sub(beyond(k + 1, kappa), beyond(k - 1, kappa)));
            let len = norm(normal);
            assert!(len > 0.0);
            let normal = mul(normal, 1.0 / len);
            let x = beyond(k, kappa);
            let (mut both, mut one, mut differs) = (false, true, false);
            for rel in [1e-7, 1e-9, 1e-11] {
                let delta = rel * norm(d);
                let va = view_from(scene, add(x, mul(normal, delta))).unwrap();
                let vb = view_from(scene, sub(x, mul(normal, delta))).unwrap();
                let (la, lb) = (va.region != Region::Umbra, vb.region != Region::Umbra);
                // both sides see a positive area of the light
                let area = |v: &antipenumbra::View| v.visible.len() >= 3 && v.fraction > 0.0;
                if area(&va) && area(&vb) {
                    both = true;
                    let edges = |v: &antipenumbra::View| {
                        let mut e: Vec<usize> = v.aspect.iter().map(|a| a.edge).collect();
                        e.sort_unstable();
                        e.dedup();
                        e
                    };
                    differs |= edges(&va) != edges(&vb);
                }
                one &= la != lb;
            }
            if both && s.class == SwathClass::Internal {
                // crossing an internal swath changes which edges bound the view
                assert!(
                    differs,
                    "internal swath {si} ({:?}, edges {:?}): the same aspect on both sides",
                    s.kind, s.edges
                );
                stats.aspect += 1;
            }
            verdicts.push(if both {
                Some(SwathClass::Internal)
            } else if one {
                Some(SwathClass::Penumbral)
            } else {
                None
            });
        }
    }
    // A point can sit where another swath crosses this one; demand that most
    // points agree and none contradicts.
    let agree = verdicts.iter().filter(|v| **v == Some(s.class)).count();
    let against = verdicts
        .iter()
        .filter(|v| v.is_some() && **v != Some(s.class))
        .count();
    if agree * 2 > verdicts.len() && against == 0 {
        stats.checked += 1;
    } else if against == 0 {
        stats.skipped += 1;
    } else {
        panic!(
            "swath {si} ({:?}, {:?}, edges {:?}) is classified {:?} but the views say {verdicts:?}",
            s.kind, s.face, s.edges, s.class
        );
    }
}

/// Boundary curves of the lit set on a receiver plane parallel to the last
/// hole, `depth` times the distance from the light's plane beyond it: an
/// `n × n` grid over the box of the swath samples' crossings (enlarged by
/// 30%), each point tested exactly with `view_from`; lit points are
/// flood-filled with 8-connectivity (pieces), unlit ones with 4-connectivity
/// (holes: unlit pieces not touching the grid's border). Returns `(pieces,
/// holes, lit points)`; the number of boundary curves is `pieces + holes`.
fn receiver_curves(scene: &Scene, c: &Computation, depth: f64, n: usize) -> (usize, usize, usize) {
    let last = scene.polygon_count() - 1;
    let (o, nrm) = scene.plane(last);
    let (o0, _) = scene.plane(0);
    let gap = dot(sub(o, o0), nrm).abs();
    let origin = add(o, mul(nrm, depth * gap));
    let helper = if nrm[0].abs() < 0.6 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let u = cross(nrm, helper);
    let u = mul(u, 1.0 / norm(u));
    let v = cross(nrm, u);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for [p, q] in c.swaths.iter().flat_map(|s| s.samples.iter()) {
        let d = sub(*q, *p);
        let t = dot(sub(origin, *p), nrm) / dot(d, nrm);
        let x = sub(add(*p, mul(d, t)), origin);
        let (a, b) = (dot(x, u), dot(x, v));
        lo = [lo[0].min(a), lo[1].min(b)];
        hi = [hi[0].max(a), hi[1].max(b)];
    }
    assert!(lo[0].is_finite() && hi[0].is_finite());
    let w = [(hi[0] - lo[0]) * 1.3, (hi[1] - lo[1]) * 1.3];
    let c0 = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    let lit: Vec<Vec<bool>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let a = c0[0] + w[0] * ((i as f64 + 0.5) / n as f64 - 0.5);
                    let b = c0[1] + w[1] * ((j as f64 + 0.5) / n as f64 - 0.5);
                    let x = add(origin, add(mul(u, a), mul(v, b)));
                    view_from(scene, x).unwrap().region != Region::Umbra
                })
                .collect()
        })
        .collect();
    let cells = lit.iter().flatten().filter(|&&x| x).count();
    let count = |want: bool, eight: bool, border_counts: bool| -> usize {
        let mut seen = vec![vec![false; n]; n];
        let mut k = 0;
        for i in 0..n {
            for j in 0..n {
                if lit[i][j] != want || seen[i][j] {
                    continue;
                }
                let mut stack = vec![(i, j)];
                seen[i][j] = true;
                let mut border = false;
                while let Some((x, y)) = stack.pop() {
                    border |= x == 0 || y == 0 || x == n - 1 || y == n - 1;
                    for dx in -1i64..=1 {
                        for dy in -1i64..=1 {
                            if !eight && dx != 0 && dy != 0 {
                                continue;
                            }
                            let (p, q) = (x as i64 + dx, y as i64 + dy);
                            if p < 0 || q < 0 || p >= n as i64 || q >= n as i64 {
                                continue;
                            }
                            let (p, q) = (p as usize, q as usize);
                            if lit[p][q] == want && !seen[p][q] {
                                seen[p][q] = true;
                                stack.push((p, q));
                            }
                        }
                    }
                }
                if border_counts || !border {
                    k += 1;
                }
            }
        }
        k
    };
    (count(true, true, true), count(false, false, false), cells)
}

#[test]
fn random_scenes() {
    let start = std::time::Instant::now();
    let mut stats = ViewStats::default();
    let (mut with_lines, mut swaths, mut loops, mut received) = (0, 0, 0, 0);
    let mut eee = 0;
    for seed in 0..600u64 {
        let polygons = 2 + (seed % 5) as usize;
        let max_vertices = 3 + (seed / 5 % 4) as usize;
        let scene = generate::random_scene(seed, polygons, max_vertices);
        let c = check(&scene, Mode::Generic, &mut stats);
        if !c.extremal_lines.is_empty() {
            with_lines += 1;
            assert!(!c.components.is_empty(), "seed {seed}: lines but no loop");
            // independently: the boundary curves of the lit set on a receiver
            // plane (when the grid resolves it)
            let (pieces, holes, cells) = receiver_curves(&scene, &c, 0.5, 32);
            if cells >= 40 {
                assert_eq!(
                    pieces + holes,
                    c.components.len(),
                    "seed {seed}: {pieces} lit pieces, {holes} holes"
                );
                received += 1;
            }
        }
        swaths += c.swaths.len();
        eee += c.swaths.iter().filter(|s| s.kind == SwathKind::EEE).count();
        loops += c.components.len();
    }
    println!(
        "600 random scenes: {with_lines} with stabbing lines, {swaths} swaths ({eee} EEE, each also classified by the other ruling), {loops} loops, {received} checked on a receiver plane, view test {stats:?}, {:?}",
        start.elapsed()
    );
    assert!(
        received * 10 >= with_lines * 9,
        "{received} of {with_lines}"
    );
    assert!(stats.skipped * 20 <= stats.checked, "{stats:?}");
}

#[test]
fn fig16_has_one_loop() {
    let mut stats = ViewStats::default();
    let c = check(&generate::teller_fig16(), Mode::Generic, &mut stats);
    assert_eq!(c.components.len(), 1);
    let pen: Vec<_> = c
        .swaths
        .iter()
        .filter(|s| s.class == SwathClass::Penumbral)
        .collect();
    assert!(pen.iter().any(|s| s.kind == SwathKind::VE));
    assert!(pen.iter().any(|s| s.kind == SwathKind::EEE));
    assert!(c.swaths.iter().any(|s| s.class == SwathClass::Internal));
    println!("fig16: {stats:?}");
}

#[test]
fn nine_polygons_have_one_loop() {
    let mut stats = ViewStats::default();
    let c = check(&generate::nine_polygons(), Mode::Generic, &mut stats);
    assert_eq!(c.components.len(), 1);
    println!("nine polygons: {stats:?}");
}

/// Connected pieces of the lit region on the plane `z = z0` beyond the last
/// hole of the three-slit scene, over a grid of points aligned with the last
/// slit (`du` along it, `dv` across), each tested with `view_from`. The lit
/// set tapers to thin slivers at its tips, which a grid can cut apart, so the
/// lit grid points are first dilated by two cells (the genuine pieces are
/// units apart) and then flood-filled with 8-connectivity. Returns the number
/// of pieces and of lit grid points.
fn receiver_components(scene: &Scene, z0: f64, du: f64, dv: f64) -> (usize, usize) {
    let last = &scene.polygons()[scene.polygon_count() - 1];
    let (a, b) = (last[0], last[1]);
    let len = norm(sub(b, a));
    let u = mul(sub(b, a), 1.0 / len);
    let v = [-u[1], u[0], 0.0];
    let (nu, nv) = (((len + 4.0) / du) as usize, (3.0 / dv) as usize);
    let at = |i: usize, j: usize| {
        let p = add(
            add(a, mul(u, i as f64 * du - 2.0)),
            mul(v, j as f64 * dv - 1.5),
        );
        [p[0], p[1], z0]
    };
    let lit: Vec<Vec<bool>> = (0..nu)
        .map(|i| {
            (0..nv)
                .map(|j| view_from(scene, at(i, j)).unwrap().region != Region::Umbra)
                .collect()
        })
        .collect();
    let cells = lit.iter().flatten().filter(|&&x| x).count();
    // the grid must not cut the lit region off at its border
    for row in &lit {
        assert!(!row[0] && !row[nv - 1]);
    }
    assert!(lit[0].iter().chain(&lit[nu - 1]).all(|&x| !x));
    let r = 2i64;
    let near = |i: usize, j: usize| -> bool {
        (-r..=r).any(|di| {
            (-r..=r).any(|dj| {
                let (p, q) = (i as i64 + di, j as i64 + dj);
                p >= 0 && q >= 0 && p < nu as i64 && q < nv as i64 && lit[p as usize][q as usize]
            })
        })
    };
    let grown: Vec<Vec<bool>> = (0..nu)
        .map(|i| (0..nv).map(|j| near(i, j)).collect())
        .collect();
    let mut seen = vec![vec![false; nv]; nu];
    let mut pieces = 0;
    for i in 0..nu {
        for j in 0..nv {
            if !grown[i][j] || seen[i][j] {
                continue;
            }
            pieces += 1;
            let mut stack = vec![(i, j)];
            seen[i][j] = true;
            while let Some((x, y)) = stack.pop() {
                for dx in -1i64..=1 {
                    for dy in -1i64..=1 {
                        let (p, q) = (x as i64 + dx, y as i64 + dy);
                        if p < 0 || q < 0 || p >= nu as i64 || q >= nv as i64 {
                            continue;
                        }
                        let (p, q) = (p as usize, q as usize);
                        if grown[p][q] && !seen[p][q] {
                            seen[p][q] = true;
                            stack.push((p, q));
                        }
                    }
                }
            }
        }
    }
    (pieces, cells)
}

#[test]
fn three_slits_have_two_loops() {
    // Paper, figure 20: a light and two thin skew slits admit a fattened
    // regulus (one loop); a third slit cuts it in two (two loops).
    let scene = example("three-slits.json");
    let mut stats = ViewStats::default();
    let c = check(&scene, Mode::Generic, &mut stats);
    assert_eq!(c.components.len(), 2, "{:?}", c.components);
    let two = Scene::from_polygons(scene.polygons()[..3].to_vec()).unwrap();
    let c2 = check(&two, Mode::Generic, &mut stats);
    assert_eq!(c2.components.len(), 1, "{:?}", c2.components);
    // Independently of the swaths: the lit region on receiver planes beyond
    // the last slit has two pieces.
    for (z, du, dv) in [(3.75, 0.02, 0.01), (4.0, 0.02, 0.01), (4.5, 0.05, 0.02)] {
        let (pieces, cells) = receiver_components(&scene, z, du, dv);
        assert_eq!(
            pieces, 2,
            "z = {z}: {pieces} lit pieces ({cells} lit grid points)"
        );
    }
    // Moved towards the middle of the band, the third slit no longer cuts it
    // in two: one loop, one lit piece.
    let mut polys = scene.polygons().to_vec();
    polys[3] = vec![
        [5.171875, -3.703125, 3.5],
        [-6.5, 4.140625, 3.5],
        [-6.5, 4.203125, 3.5],
        [5.171875, -3.640625, 3.5],
    ];
    let shifted = Scene::from_polygons(polys).unwrap();
    let c3 = check(&shifted, Mode::Generic, &mut stats);
    assert_eq!(c3.components.len(), 1, "{:?}", c3.components);
    assert_eq!(receiver_components(&shifted, 4.0, 0.02, 0.01).0, 1);
    println!("three slits: {stats:?}");
}

/// The third slit moved across the band in steps of 1/32: two components
/// while it cuts the band, one when it no longer does; the count must match
/// the lit pieces on two receiver planes wherever both planes agree (near the
/// transition the pieces can join between the planes).
#[test]
fn slit_offsets_match_receivers() {
    let scene = example("three-slits.json");
    let mut seen = [0usize; 3];
    for k in -4i32..=4 {
        let dy = k as f64 / 32.0;
        let mut polys = scene.polygons().to_vec();
        for v in polys[3].iter_mut() {
            v[1] += dy;
        }
        let moved = Scene::from_polygons(polys).unwrap();
        let mut stats = ViewStats::default();
        let c = check(&moved, Mode::Generic, &mut stats);
        let a = receiver_components(&moved, 3.75, 0.05, 0.025).0;
        let b = receiver_components(&moved, 4.5, 0.05, 0.025).0;
        if a == b {
            assert_eq!(c.components.len(), a, "dy = {dy}");
            seen[a.min(2)] += 1;
        }
    }
    assert!(seen[1] >= 2 && seen[2] >= 2, "{seen:?}");
}

#[test]
fn doorways() {
    let mut stats = ViewStats::default();
    for scene in [
        generate::doorways_parallel(1, 0.0),
        generate::doorways_parallel(3, 0.5),
        generate::doorways_parallel(4, 1.0),
        generate::doorways_parallel(2, 2.0),
        generate::doorways_perpendicular(0.0),
        generate::doorways_perpendicular(0.5),
        generate::doorways_perpendicular(2.0),
    ] {
        let c = check(&scene, Mode::Degenerate, &mut stats);
        if !c.extremal_lines.is_empty() {
            assert!(!c.components.is_empty());
        }
        if !c.extremal_lines.is_empty() {
            for depth in [0.25, 1.0] {
                let (pieces, holes, cells) = receiver_curves(&scene, &c, depth, 48);
                assert!(cells >= 100);
                assert_eq!(pieces + holes, c.components.len(), "depth {depth}");
            }
        }
        // parallel walls: four VE swaths meet at VV lines (two coplanar pairs),
        // paired by their cyclic order into one closed walk
        if c.polytope.lineality().is_some() {
            assert!(c.components.iter().all(|k| k.closed), "{:?}", c.components);
        }
        // perpendicular walls: planar pieces of the boundary (their rings of
        // pencils cover them twice) are crossed once by a closed walk
        assert!(c.components.iter().all(|k| k.closed), "{:?}", c.components);
    }
    println!("doorways: {stats:?}");
    assert!(stats.skipped * 10 <= stats.checked, "{stats:?}");
}

#[test]
fn no_stabbing_line_no_swath() {
    let scene = generate::doorways_parallel(2, 2.0);
    let c = compute(&scene);
    assert!(c.extremal_lines.is_empty());
    assert!(c.swaths.is_empty() && c.components.is_empty());
}
/// The generic checks on 3000 more random scenes (2 to 10 polygons, up to 8
/// vertices) and 60 `scene_with_edges` scenes; about a minute in release:
/// `cargo test --release --test swaths -- --ignored`.
#[test]
#[ignore]
fn stress() {
    use antipenumbra::swath::{arc_order_stats, reset_arc_order_stats};
    reset_arc_order_stats();
    let mut stats = ViewStats::default();
    for seed in 1000..4000u64 {
        let polygons = 2 + (seed % 9) as usize;
        let max_vertices = 3 + (seed / 9 % 6) as usize;
        check(
            &generate::random_scene(seed, polygons, max_vertices),
            Mode::Generic,
            &mut stats,
        );
    }
    for seed in 0..20u64 {
        for n in [15usize, 40, 80] {
            check(
                &generate::scene_with_edges(seed, n),
                Mode::Generic,
                &mut stats,
            );
        }
    }
    let order = arc_order_stats();
    println!("stress: {stats:?}, pairing {order:?}");
    assert_eq!(stats.skipped, 0);
    assert_eq!(order.fallback, 0, "{order:?}");
}

/// A random triangle scene with a near-copy of one hole inserted just behind
/// it (turned by `turn` about the `z` axis through its centroid, moved by
/// `dz`): the copy's edges are almost those of the original, so extremal lines
/// on a face's curve crowd together in near-ties.
fn near_copy(seed: u64, polygons: usize, turn: f64, dz: f64) -> Option<Scene> {
    let base = generate::random_scene(seed, polygons, 3);
    let mut polys = base.polygons().to_vec();
    let i = 1 + (seed as usize) % (polys.len() - 1);
    let n = polys[i].len() as f64;
    let c = polys[i]
        .iter()
        .fold([0.0; 3], |a, p| add(a, mul(*p, 1.0 / n)));
    let (s, co) = turn.sin_cos();
    let copy: Vec<[f64; 3]> = polys[i]
        .iter()
        .map(|p| {
            let (x, y) = (p[0] - c[0], p[1] - c[1]);
            [c[0] + co * x - s * y, c[1] + s * x + co * y, p[2] + dz]
        })
        .collect();
    polys.insert(i + 1, copy);
    Scene::from_polygons(polys).ok()
}

/// Near-ties in the order of the crossings along a face's curve: scenes with
/// near-copies of a hole, the doorways and the examples. Every structural and
/// view check of `check` holds (in generic scenes every extremal line ends
/// four swaths); the separation check of the crossing order is counted.
#[test]
fn near_ties_in_the_crossing_order() {
    use antipenumbra::swath::{arc_order_stats, reset_arc_order_stats};
    reset_arc_order_stats();
    let mut stats = ViewStats::default();
    let mut scenes = 0;
    for seed in 0..40u64 {
        for (turn, dz) in [(1e-3, 1e-3), (1e-4, 1e-4), (1e-4, 1e-3)] {
            if let Some(scene) = near_copy(seed, 2 + (seed % 4) as usize, turn, dz) {
                check(&scene, Mode::NearTie, &mut stats);
                scenes += 1;
            }
        }
    }
    let generic = arc_order_stats();
    for name in [
        "doorways-parallel.json",
        "doorways-perpendicular.json",
        "fig16-triangle-three-quads.json",
        "nine-polygons.json",
        "three-slits.json",
    ] {
        check(&example(name), Mode::Degenerate, &mut stats);
    }
    for scene in [
        generate::doorways_parallel(3, 0.5),
        generate::doorways_perpendicular(0.0),
        generate::doorways_perpendicular(0.5),
    ] {
        check(&scene, Mode::Degenerate, &mut stats);
    }
    let all = arc_order_stats();
    println!("near ties: {scenes} near-copy scenes, order {generic:?}; with examples and doorways {all:?}; view {stats:?}");
    assert!(scenes >= 60, "{scenes} near-copy scenes");
    // every curve paired by the exact walk along its face's boundary
    assert!(generic.exact > 0 && all.exact_four_or_more > 0, "{all:?}");
    assert_eq!(all.fallback, 0, "{all:?}");
}

/// Axis-aligned squares `[x0, x1] × [y0, y1]` at height `z`, counter-clockwise
/// seen from below.
fn square(x0: f64, x1: f64, y0: f64, y1: f64, z: f64) -> Vec<[f64; 3]> {
    vec![[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]]
}

/// The (numerical) class of a planar two-parameter family against the view
/// from points beyond the last hole just off its plane, on the line through
/// its centre: 0 agree, 1 not planar or undecided, 2 disagree.
fn family_view(scene: &Scene, s: &antipenumbra::Swath) -> usize {
    let centre = *s.samples.last().expect("samples");
    let d0 = sub(centre[1], centre[0]);
    // the plane of the family: the centre line and another sample line
    let Some(normal) = s.samples.iter().find_map(|[p, q]| {
        let n = cross(d0, sub(*q, *p));
        let n = if norm(n) > 1e-9 * norm(d0) * norm(sub(*q, *p)) {
            n
        } else {
            cross(d0, sub(*p, centre[0]))
        };
        (norm(n) > 1e-9 * norm(d0)).then(|| mul(n, 1.0 / norm(n)))
    }) else {
        return 1;
    };
    let planar = s.samples.iter().all(|[p, q]| {
        dot(sub(*p, centre[0]), normal).abs() < 1e-9 * norm(d0)
            && dot(sub(*q, centre[0]), normal).abs() < 1e-9 * norm(d0)
    });
    if !planar {
        return 1;
    }
    let x = add(centre[1], mul(d0, 0.5));
    let mut verdict = None;
    for rel in [1e-7, 1e-9] {
        let delta = rel * norm(d0);
        let lit = |y: [f64; 3]| view_from(scene, y).unwrap().region != Region::Umbra;
        let (a, b) = (
            lit(add(x, mul(normal, delta))),
            lit(sub(x, mul(normal, delta))),
        );
        let v = match (a, b) {
            (true, true) => Some(SwathClass::Internal),
            (true, false) | (false, true) => Some(SwathClass::Penumbral),
            (false, false) => None,
        };
        if v.is_some() && verdict.is_some() && v != verdict {
            return 1;
        }
        verdict = verdict.or(v);
    }
    match verdict {
        None => 1,
        Some(v) if v == s.class => 0,
        Some(_) => 2,
    }
}

/// The degenerate architectural scenes: doorways in parallel walls (1 to 4
/// walls, four shifts: shared sill and lintel heights, coplanar jambs),
/// perpendicular doorways (five shifts: jambs collinear in plan, sills in one
/// floor plane), a corridor of identical doorways, shared-edge stacks, a
/// narrowing stack and the README's tilted scene.
fn architectural_scenes() -> Vec<Scene> {
    let mut scenes: Vec<Scene> = Vec::new();
    for walls in 1..=4 {
        for shift in [0.0, 0.25, 0.5, 1.0] {
            scenes.push(generate::doorways_parallel(walls, shift));
        }
    }
    for shift in [0.0, 0.25, 0.5, 1.0, 1.5] {
        scenes.push(generate::doorways_perpendicular(shift));
    }
    let stacks: Vec<Vec<Vec<[f64; 3]>>> = vec![
        // a corridor of identical doorways (every edge coplanar with three others)
        vec![
            square(0.0, 1.0, 0.0, 1.0, 0.0),
            square(0.0, 1.0, 0.0, 1.0, 1.0),
            square(0.0, 1.0, 0.0, 1.0, 2.0),
        ],
        // shared x and y edges, shifted doorways
        vec![
            square(0.0, 2.0, 0.0, 1.0, 0.0),
            square(0.5, 2.0, 0.0, 1.0, 1.0),
            square(1.0, 2.5, 0.0, 1.0, 2.0),
            square(1.0, 3.0, 0.5, 1.0, 3.0),
        ],
        // a narrowing stack, all edges parallel to the axes
        vec![
            square(0.0, 4.0, 0.0, 4.0, 0.0),
            square(1.0, 3.0, 1.0, 3.0, 1.0),
            square(1.5, 2.5, 0.5, 3.5, 2.0),
        ],
        // the README's tilted scene
        vec![
            vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]],
            vec![
                [1.0, 0.0, 1.0],
                [2.0, 1.0, 1.0],
                [1.0, 2.0, 1.0],
                [0.0, 1.0, 1.0],
            ],
            vec![
                [0.0, 0.0, 2.0],
                [2.0, 0.0, 2.5],
                [2.0, 2.0, 2.5],
                [0.0, 2.0, 2.0],
            ],
        ],
    ];
    for polys in stacks {
        scenes.push(Scene::from_polygons(polys).unwrap());
    }
    scenes
}

/// Degenerate architectural scenes (doorways in parallel and perpendicular
/// walls, shared heights, coplanar and parallel edges, identical holes, a
/// tilted hole): every face's crossings are paired by the exact boundary
/// walk (no `f64` fallback), and the swaths pass every structural and view
/// check; where the receiver grid resolves the lit set, the components match
/// its boundary curves.
#[test]
fn exact_pairing_on_architectural_scenes() {
    use antipenumbra::swath::{arc_order_stats, reset_arc_order_stats};
    reset_arc_order_stats();
    let scenes = architectural_scenes();
    let mut stats = ViewStats::default();
    let (mut with_lines, mut received, mut open, mut rings) = (0, 0, 0, 0);
    let (mut families, mut numeric, mut pencils) = (0, 0, 0);
    // family classes against the view: [agree, not planar or undecided, disagree]
    let mut family_views = [0usize; 3];
    for scene in &scenes {
        let c = check(scene, Mode::Degenerate, &mut stats);
        if c.extremal_lines.is_empty() {
            continue;
        }
        open += c.components.iter().filter(|k| !k.closed).count();
        families += c.swaths.iter().filter(|s| s.family).count();
        numeric += c.swaths.iter().filter(|s| !s.exact_class).count();
        for s in c.swaths.iter().filter(|s| s.family) {
            family_views[family_view(scene, s)] += 1;
        }
        // a pencil on a polytope edge entirely on the quadric is a swath too,
        // so every walk closes
        for k in &c.components {
            assert!(
                k.closed,
                "open component {:?} of {:?}",
                k.swaths,
                scene.polygons()
            );
        }
        if c.polytope.lineality().is_none() {
            pencils += c
                .swaths
                .iter()
                .filter(|s| matches!(s.face, SwathFace::Edge(_)))
                .count();
        }
        rings += c.components.iter().filter(|k| !k.inner.is_empty()).count();
        with_lines += 1;
        assert!(!c.components.is_empty());
        let (pieces, holes, cells) = receiver_curves(scene, &c, 0.5, 40);
        if cells >= 100 {
            assert_eq!(pieces + holes, c.components.len(), "{:?}", scene.polygons());
            received += 1;
        }
    }
    let order = arc_order_stats();
    println!(
        "architectural: {} scenes, {with_lines} with lines, {received} on a receiver, {open} open components, {rings} walked across planar pieces, {pencils} pencils on polytope edges, {families} two-parameter families (views agree / undecided / disagree {family_views:?}), {numeric} classes not exact, pairing {order:?}, view {stats:?}",
        scenes.len()
    );
    assert_eq!(order.fallback, 0, "{order:?}");
    assert!(order.exact > 100, "{order:?}");
    assert_eq!(open, 0);
    assert_eq!(numeric, 0, "classes decided numerically");
    assert!(families > 0, "no two-parameter family met");
    assert!(pencils > 0, "no pencil on a polytope edge met");
    assert!(
        family_views[0] > 0 && family_views[2] == 0,
        "{family_views:?}"
    );
    assert!(received * 2 >= with_lines, "{received} of {with_lines}");
    assert!(stats.skipped * 10 <= stats.checked, "{stats:?}");
}

/// The README's tilted scene has polytope edges entirely on the quadric: the
/// pencil through the last hole's corner `(0,0,2)` in the plane of the
/// light's edge 1 (which holds an edge of the middle hole too), and the pencil
/// through the middle hole's corner `(1,0,1)` in the plane `y = 0`. Each is one
/// swath: its sample lines pass through one input vertex and lie in one plane,
/// it ends at the two lines bounding the family, and its class agrees with the
/// view from points just off that plane beyond the last hole (dark on one
/// side: penumbral; lit on both: internal).
#[test]
fn pencils_on_polytope_edges_are_swaths() {
    let scene = Scene::from_polygons(vec![
        vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]],
        vec![
            [1.0, 0.0, 1.0],
            [2.0, 1.0, 1.0],
            [1.0, 2.0, 1.0],
            [0.0, 1.0, 1.0],
        ],
        vec![
            [0.0, 0.0, 2.0],
            [2.0, 0.0, 2.5],
            [2.0, 2.0, 2.5],
            [0.0, 2.0, 2.0],
        ],
    ])
    .unwrap();
    let mut stats = ViewStats::default();
    let c = check(&scene, Mode::Degenerate, &mut stats);
    assert!(c.polytope.lineality().is_none());
    let pencils: Vec<usize> = (0..c.swaths.len())
        .filter(|&s| matches!(c.swaths[s].face, SwathFace::Edge(_)))
        .collect();
    let (mut pen, mut int) = (0, 0);
    for &si in &pencils {
        let s = &c.swaths[si];
        assert!(s.exact_class && !s.family);
        assert!(s.ends.iter().all(|&l| c.extremal_lines[l].bounds_family));
        // the common point: an input vertex on every sample line
        let on = |x: [f64; 3], [p, q]: [[f64; 3]; 2]| {
            let d = sub(q, p);
            norm(cross(sub(x, p), d)) <= 1e-9 * norm(d)
        };
        let v = scene
            .polygons()
            .iter()
            .flatten()
            .copied()
            .find(|&x| s.samples.iter().all(|&sm| on(x, sm)))
            .expect("the pencil's lines pass through an input vertex");
        // the plane: spanned by v and two sample directions, holding every sample
        let n = s.samples.len();
        let dir = |k: usize| sub(s.samples[k][1], s.samples[k][0]);
        let normal = cross(dir(0), dir(n - 1));
        let normal = mul(normal, 1.0 / norm(normal));
        for sm in &s.samples {
            for p in sm {
                assert!(dot(sub(*p, v), normal).abs() < 1e-9);
            }
        }
        // the view from points just off the plane, beyond the last hole
        let [p, q] = s.samples[n / 2];
        let x = add(q, mul(sub(q, p), 0.25));
        let lit = |side: f64| {
            let f = view_from(&scene, add(x, mul(normal, side * 1e-6)))
                .unwrap()
                .fraction;
            f > 0.0
        };
        let (a, b) = (lit(1.0), lit(-1.0));
        assert!(a || b, "pencil {si}: dark on both sides");
        let want = if a && b {
            SwathClass::Internal
        } else {
            SwathClass::Penumbral
        };
        assert_eq!(s.class, want, "pencil {si} (edges {:?})", s.edges);
        match s.class {
            SwathClass::Penumbral => pen += 1,
            SwathClass::Internal => int += 1,
        }
    }
    assert_eq!((pen, int), (1, 1), "pencils {pencils:?}");
    // the boundary is one closed walk through the penumbral pencil
    assert_eq!(c.components.len(), 1);
    let k = &c.components[0];
    assert!(k.closed);
    assert!(pencils.iter().any(|p| k.swaths.contains(p)));
}

/// Small scenes on an integer grid, some planes tilted, full of coplanar and
/// parallel edges: the valid scenes among `draws` random draws (3000 draws
/// give 1,894 scenes).
fn grid_scenes(draws: usize) -> Vec<Scene> {
    let mut state = 0x9e3779b97f4a7c15u64;
    let mut next = |m: u64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state % m
    };
    let mut out = Vec::new();
    for _ in 0..draws {
        let k = 3 + next(2) as usize;
        let mut polys = Vec::new();
        for layer in 0..k {
            let tilt = next(3) as f64 / 4.0;
            let z = |x: f64| layer as f64 + tilt * x;
            let (x0, y0) = (next(3) as f64, next(3) as f64);
            let (x1, y1) = (x0 + 1.0 + next(2) as f64, y0 + 1.0 + next(2) as f64);
            let p: Vec<[f64; 3]> = match next(3) {
                0 => vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
                1 => vec![[x0, y0], [x1, y0], [x0, y1]],
                _ => vec![
                    [(x0 + x1) / 2.0, y0],
                    [x1, (y0 + y1) / 2.0],
                    [(x0 + x1) / 2.0, y1],
                    [x0, (y0 + y1) / 2.0],
                ],
            }
            .into_iter()
            .map(|[x, y]| [x, y, z(x)])
            .collect();
            polys.push(p);
        }
        if let Ok(scene) = Scene::from_polygons(polys) {
            out.push(scene);
        }
    }
    out
}

/// Harsh degenerate input, classes only: 300 random axis-aligned doorway
/// scenes and the first 600 draws of the integer-grid scenes. Every swath's
/// class is exact (no numerical fallback), and at interior lines of every
/// two-parameter family the exact view from both sides of its plane agrees
/// with its class.
#[test]
fn degenerate_suites_classify_exactly() {
    let mut rng = generate::SplitMix64::new(0xD00D);
    let mut scenes: Vec<Scene> = (0..300)
        .map(|_| generate::random_doorways(&mut rng))
        .collect();
    scenes.extend(grid_scenes(600));
    let (mut swaths, mut degenerate, mut families, mut ruled) = (0, 0, 0, 0);
    let mut lines = [0usize; 3];
    // VE and degenerate swaths: the sample-free probe [agrees, undecided]
    let mut unsampled = [0usize; 2];
    for (k, scene) in scenes.iter().enumerate() {
        let c = compute(scene);
        for s in &c.swaths {
            assert!(
                s.exact_class,
                "scene {k}: swath {:?} ({:?}, family {}) not exact: {:?}",
                s.edges,
                s.kind,
                s.family,
                scene.polygons()
            );
            swaths += 1;
            degenerate += (s.kind == SwathKind::Degenerate) as usize;
            // rank-3 degenerate faces (four or more generators on a regulus)
            ruled +=
                (s.kind == SwathKind::Degenerate && ruling_class_of(scene, s).is_some()) as usize;
            // the sample-free probe on rank-2 faces (VE and degenerate)
            if s.kind != SwathKind::EEE && !s.family {
                match interval_class_of(scene, s) {
                    Some(r) => {
                        assert_eq!(
                            r, s.class,
                            "scene {k}: sample-free probe, swath {:?}",
                            s.edges
                        );
                        unsampled[0] += 1;
                    }
                    None => unsampled[1] += 1,
                }
            }
            if s.family {
                families += 1;
                let v = family_views(scene, &c, s);
                assert_eq!(v[2], 0, "scene {k}: family {:?} against the view", s.edges);
                for i in 0..3 {
                    lines[i] += v[i];
                }
            }
        }
    }
    println!(
        "degenerate suites: {} scenes, {swaths} swaths ({degenerate} degenerate, {ruled} of them on a regulus), {families} families, interior lines agree/undecided/disagree {lines:?}, sample-free probe on VE and degenerate swaths agrees/undecided {unsampled:?}",
        scenes.len()
    );
    assert!(families > 0 && lines[0] > 0);
    assert!(lines[1] * 10 <= lines[0]);
    assert!(unsampled[0] > 0);
}

/// Every check on the grid scenes: `check` (samples, incidence, every
/// extremal line ending a swath or isolated, closed walks, classes against
/// the view), every pencil swath (a polytope edge on the quadric) against the
/// view from points just off its plane, and the component count against the
/// receiver flood fill where the grid resolves the lit set. Returns
/// `(scenes, pencils, on a receiver, lone swaths, lines ending no swath)`.
fn grid_run(scenes: &[Scene]) -> (usize, usize, usize, usize, usize) {
    let (mut pencils, mut received, mut lone, mut isolated_lines) = (0, 0, 0, 0);
    for scene in scenes {
        let mut stats = ViewStats::default();
        let c = check(scene, Mode::Degenerate, &mut stats);
        for s in c.swaths.iter().filter(|s| s.family) {
            let v = family_views(scene, &c, s);
            assert_eq!(
                v[2],
                0,
                "family {:?} against the view: {:?}",
                s.edges,
                scene.polygons()
            );
        }
        if c.polytope.lineality().is_none() {
            for si in 0..c.swaths.len() {
                if matches!(c.swaths[si].face, SwathFace::Edge(_)) {
                    view_check(scene, &c, si, &mut stats);
                    pencils += 1;
                }
            }
        }
        lone += c.components.iter().filter(|k| k.swaths.len() == 1).count();
        isolated_lines += (0..c.extremal_lines.len())
            .filter(|&l| c.swaths.iter().all(|s| !s.ends.contains(&l)))
            .count();
        if !c.swaths.is_empty() {
            let (pieces, holes, cells) = receiver_curves(scene, &c, 0.5, 40);
            if cells >= 100 {
                assert_eq!(
                    pieces + holes,
                    c.components.len(),
                    "{:?}: {pieces} lit pieces, {holes} holes",
                    scene.polygons()
                );
                received += 1;
            }
        }
    }
    (scenes.len(), pencils, received, lone, isolated_lines)
}

/// The first 500 grid scenes (see [`grid_scenes`]) pass every check.
#[test]
fn grid_scenes_pass_check() {
    let scenes: Vec<Scene> = grid_scenes(3000).into_iter().take(500).collect();
    let r = grid_run(&scenes);
    println!("grid: (scenes, pencils, on a receiver, lone swaths, lines ending no swath) = {r:?}");
    assert_eq!(r.0, 500);
    assert!(r.1 > 20 && r.2 > 100 && r.3 > 0 && r.4 > 0, "{r:?}");
}

/// All 1,894 grid scenes: `cargo test --release --test swaths grid_stress --
/// --ignored --nocapture`.
#[test]
#[ignore = "stress: 1,894 grid scenes"]
fn grid_stress() {
    let scenes = grid_scenes(3000);
    assert_eq!(scenes.len(), 1894);
    let r = grid_run(&scenes);
    println!("grid: (scenes, pencils, on a receiver, lone swaths, lines ending no swath) = {r:?}");
}

/// The smallest grid scene of each kind that used to fail `check`, by name.
fn grid_regression(name: &str) -> Scene {
    let polys: Vec<Vec<[f64; 3]>> = match name {
        // the stabbing lines are one line (the polytope is one edge crossing
        // the quadric once): it ends no swath
        "isolated line" => vec![
            vec![[0.0, 0.0, 0.0], [2.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
            vec![[2.0, 0.0, 2.0], [4.0, 0.0, 3.0], [2.0, 2.0, 2.0]],
            vec![[1.0, 2.0, 2.25], [2.0, 2.0, 2.5], [1.0, 4.0, 2.25]],
        ],
        // the stabbing lines are one pencil (the polytope is one edge on the
        // quadric): a flat antipenumbra, one swath
        "lone pencil" => vec![
            vec![[0.0, 2.0, 0.0], [2.0, 2.0, 1.0], [0.0, 3.0, 0.0]],
            vec![[1.0, 0.0, 1.5], [3.0, 0.0, 2.5], [1.0, 2.0, 1.5]],
            vec![[0.0, 2.0, 2.0], [1.0, 2.0, 2.5], [0.0, 4.0, 2.0]],
        ],
        // the stabbing lines are one pencil through (1, 2, 1) in y = 2, the
        // plane of a light edge and a last hole edge with the middle polygon
        // on the other side: no stabbing line near it leaves the plane
        // (neither crossing order is possible)
        "pencil in a plane" => vec![
            vec![[1.0, 2.0, 0.0], [2.0, 2.0, 0.0], [1.0, 4.0, 0.0]],
            vec![[1.0, 0.0, 1.0], [2.0, 0.0, 1.0], [1.0, 2.0, 1.0]],
            vec![[0.0, 2.0, 2.0], [2.0, 2.0, 2.5], [0.0, 3.0, 2.0]],
        ],
        // the stabbing lines are one two-parameter family in the plane y = 2
        "lone family" => vec![
            vec![
                [0.0, 2.0, 0.0],
                [2.0, 2.0, 0.5],
                [2.0, 4.0, 0.5],
                [0.0, 4.0, 0.0],
            ],
            vec![
                [2.0, 1.0, 2.0],
                [3.0, 1.0, 2.5],
                [3.0, 2.0, 2.5],
                [2.0, 2.0, 2.0],
            ],
            vec![[2.0, 2.0, 3.0], [3.0, 2.0, 3.5], [2.0, 4.0, 3.0]],
        ],
        // a planar piece in 2z = x + y, the plane of a light edge and a last
        // hole edge whose lines cross outside both: a ring of three pencils
        "ring of crossing edges" => vec![
            vec![[2.0, 0.0, 1.0], [3.0, 0.0, 1.5], [2.0, 1.0, 1.0]],
            vec![[2.0, 0.0, 1.5], [3.0, 0.0, 1.75], [2.0, 2.0, 1.5]],
            vec![[2.0, 2.0, 2.5], [4.0, 2.0, 3.0], [2.0, 3.0, 2.5]],
        ],
        // two planar pieces (x = 2, and the plane of two parallel edges)
        // whose rings meet at one line of degree four (parallel planes: a
        // lineality line)
        "rings meeting at a line" => vec![
            vec![
                [1.0, 1.0, 0.25],
                [2.0, 1.0, 0.5],
                [2.0, 3.0, 0.5],
                [1.0, 3.0, 0.25],
            ],
            vec![[2.0, 2.0, 1.5], [4.0, 2.0, 2.0], [2.0, 4.0, 1.5]],
            vec![[2.0, 0.0, 2.5], [3.0, 0.0, 2.75], [2.0, 2.0, 2.5]],
        ],
        // a two-parameter family (a 2-face on the quadric) on the boundary,
        // crossed by the walk between the two lines the other swaths meet it at
        "family in a walk" => vec![
            vec![[0.0, 2.0, 0.0], [2.0, 2.0, 0.5], [0.0, 3.0, 0.0]],
            vec![
                [2.0, 2.0, 1.0],
                [3.0, 2.0, 1.0],
                [3.0, 3.0, 1.0],
                [2.0, 3.0, 1.0],
            ],
            vec![
                [2.0, 0.0, 3.0],
                [4.0, 0.0, 4.0],
                [4.0, 2.0, 4.0],
                [2.0, 2.0, 3.0],
            ],
        ],
        // a degenerate swath with four generators (edges 3, 5, 7, 10) on one
        // regulus whose sample lines certify no probe: found with another
        // seed of the grid generator, classified only by the other ruling
        "four generators on a regulus" => vec![
            vec![
                [2.0, 0.0, 0.0],
                [3.0, 0.0, 0.0],
                [3.0, 1.0, 0.0],
                [2.0, 1.0, 0.0],
            ],
            vec![[1.0, 0.0, 1.5], [2.0, 0.0, 2.0], [1.0, 2.0, 1.5]],
            vec![[1.0, 1.0, 2.5], [2.0, 1.0, 3.0], [1.0, 2.0, 2.5]],
            vec![
                [1.0, 1.0, 3.5],
                [2.0, 2.0, 4.0],
                [1.0, 3.0, 3.5],
                [0.0, 2.0, 3.0],
            ],
        ],
        _ => unreachable!("no scene {name}"),
    };
    Scene::from_polygons(polys).expect("a valid scene")
}

#[test]
fn grid_regressions() {
    let mut stats = ViewStats::default();
    // isolated line: no swath, no component, the views around it dark
    // (asserted by `check`)
    let scene = grid_regression("isolated line");
    let c = check(&scene, Mode::Degenerate, &mut stats);
    assert_eq!(c.extremal_lines.len(), 1);
    assert!(c.swaths.is_empty() && c.components.is_empty());
    // flat antipenumbrae: one swath, one closed component; no point near
    // any of its lines sees any area
    for (name, family) in [
        ("lone pencil", false),
        ("pencil in a plane", false),
        ("lone family", true),
    ] {
        let scene = grid_regression(name);
        let c = check(&scene, Mode::Degenerate, &mut stats);
        assert_eq!(c.components.len(), 1, "{name}");
        let k = &c.components[0];
        assert!(
            k.closed && k.swaths.len() == 1 && k.inner.is_empty(),
            "{name}"
        );
        let s = &c.swaths[k.swaths[0]];
        assert_eq!(s.family, family, "{name}");
        assert_eq!(s.class, SwathClass::Penumbral, "{name}");
        if !family {
            assert!(matches!(s.face, SwathFace::Edge(_)), "{name}");
        }
        for &sm in &s.samples {
            assert!(
                isolated(&scene, sm),
                "{name}: a point near the swath sees area"
            );
        }
    }
    // planar pieces and families: one closed walk, matching the receiver
    for (name, rings, family) in [
        ("ring of crossing edges", 1, false),
        ("rings meeting at a line", 2, false),
        ("family in a walk", 1, true),
    ] {
        let scene = grid_regression(name);
        let c = check(&scene, Mode::Degenerate, &mut stats);
        assert_eq!(c.components.len(), 1, "{name}");
        let k = &c.components[0];
        assert!(k.closed, "{name}");
        // the half rings left off: each lies in one plane with its other half
        let planes = if family {
            assert!(
                k.swaths.iter().any(|&s| c.swaths[s].family),
                "{name}: the walk crosses the family"
            );
            k.inner.len()
        } else {
            assert!(!k.inner.is_empty(), "{name}");
            rings
        };
        assert!(planes >= rings, "{name}: {:?}", k.inner);
        for depth in [0.25, 0.5, 1.0] {
            let (pieces, holes, cells) = receiver_curves(&scene, &c, depth, 48);
            assert!(cells >= 100, "{name}: {cells} lit points");
            assert_eq!(pieces + holes, 1, "{name}, depth {depth}");
        }
    }
    // four generators on a regulus: every check (classes exact, against the
    // view) and the class from the other ruling
    let scene = grid_regression("four generators on a regulus");
    let c = check(&scene, Mode::Degenerate, &mut stats);
    let s = c
        .swaths
        .iter()
        .find(|s| s.edges == [3, 5, 7, 10])
        .expect("the four-generator swath");
    assert!(s.exact_class);
    assert_eq!(ruling_class_of(&scene, s), Some(s.class));
    println!("grid regressions: {stats:?}");
}

/// Small explicit scenes with two-parameter families (2-faces on the
/// quadric: every generator edge in one plane `V`, three of them not
/// concurrent). A floor `z = 0` shared by the sills of a light in the wall
/// `x = 0`, a doorway in a wall turned in plan (`x = 1 + y/2`) and one in the
/// wall `x = 5/2`, with each hole above (`z ∈ [0, 2]`) or below
/// (`z ∈ [−1, 0]`) the floor: every polygon on one side (internal), the
/// light above and the holes below or the last hole alone below
/// (penumbral), and above–below–above (only lines in `V` pass: dark on both
/// sides). And jambs collinear in plan: a light tilted in the plane
/// `x = −z/2` and two doorways in the walls `x = 1`, `x = 2`, all with an
/// edge in `y = 0`, the last one on either side of that plane.
fn family_scenes() -> Vec<(&'static str, Scene)> {
    let door = |x: [f64; 2], z: [f64; 2]| -> Vec<[f64; 3]> {
        // a doorway y ∈ [0, 1] in the wall through x[0] (y = 0) and x[1] (y = 1)
        vec![
            [x[0], 0.0, z[0]],
            [x[1], 1.0, z[0]],
            [x[1], 1.0, z[1]],
            [x[0], 0.0, z[1]],
        ]
    };
    let (up, down) = ([0.0, 2.0], [-1.0, 0.0]);
    let floor = |h1: [f64; 2], h2: [f64; 2]| {
        Scene::from_polygons(vec![
            door([0.0, 0.0], up),
            door([1.0, 1.5], h1),
            door([2.5, 2.5], h2),
        ])
        .unwrap()
    };
    let jambs = |y: [f64; 2]| {
        Scene::from_polygons(vec![
            vec![
                [0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [-1.0, 1.0, 2.0],
                [-1.0, 0.0, 2.0],
            ],
            door([1.0, 1.0], [0.0, 2.0]),
            vec![
                [2.0, y[0], 0.5],
                [2.0, y[1], 0.5],
                [2.0, y[1], 1.5],
                [2.0, y[0], 1.5],
            ],
        ])
        .unwrap()
    };
    vec![
        ("floor: all above", floor(up, up)),
        ("floor: holes below", floor(down, down)),
        ("floor: last hole below", floor(up, down)),
        ("floor: above, below, above", floor(down, up)),
        ("jambs collinear in plan", jambs([0.0, 0.5])),
        (
            "jambs collinear in plan, last hole beside",
            jambs([-0.5, 0.0]),
        ),
    ]
}

/// The class of a two-parameter family `s` against the exact view from
/// points just off its plane on both sides: at six lines in the relative
/// interior of its face (positive combinations of its corner lines), a point
/// beyond the last hole is displaced by `±10⁻⁷` and `±10⁻⁹` of the line's
/// length along the normal of the plane through its generator edges (input
/// points). Lit on both sides: internal; on one side or neither: penumbral.
/// Returns the lines `[agreeing, undecided (the two sizes differ),
/// disagreeing]`.
fn family_views(scene: &Scene, c: &Computation, s: &antipenumbra::Swath) -> [usize; 3] {
    let edges = scene.edges();
    // the plane of the generator edges, from input points
    let a = &edges[s.edges[0]];
    let normal = s
        .edges
        .iter()
        .flat_map(|&g| [edges[g].from, edges[g].to])
        .map(|x| cross(sub(a.to, a.from), sub(x, a.from)))
        .find(|n| norm(*n) > 0.0)
        .expect("the generators span a plane");
    let normal = mul(normal, 1.0 / norm(normal));
    for &g in &s.edges {
        for x in [edges[g].from, edges[g].to] {
            assert!(dot(sub(x, a.from), normal).abs() < 1e-12);
        }
    }
    // lines in the relative interior: positive combinations of corners
    let corners: Vec<[f64; 6]> = s
        .ends
        .iter()
        .map(|&l| c.extremal_lines[l].plucker.0)
        .collect();
    assert!(corners.len() >= 3, "{} corners", corners.len());
    let mut counts = [0usize; 3];
    for trial in 0..6u64 {
        let w: Vec<f64> = (0..corners.len())
            .map(|i| 1.0 + ((trial * 7 + i as u64 * 3) % 5) as f64)
            .collect();
        let pl = Plucker(std::array::from_fn(|j| {
            corners.iter().zip(&w).map(|(x, w)| w * x[j]).sum()
        }));
        let [p, q] = antipenumbra::stabbing::through_points(scene, &pl);
        let d = sub(q, p);
        assert!(
            scene.stabs_closed(p, d, 1e-9),
            "interior line does not stab"
        );
        let x = add(q, mul(d, 0.25));
        let mut verdict = None;
        let mut consistent = true;
        for rel in [1e-7, 1e-9] {
            let delta = rel * norm(d);
            let lit = |y: [f64; 3]| view_from(scene, y).unwrap().region != Region::Umbra;
            let v = if lit(add(x, mul(normal, delta))) && lit(sub(x, mul(normal, delta))) {
                SwathClass::Internal
            } else {
                SwathClass::Penumbral
            };
            consistent &= verdict.is_none_or(|u| u == v);
            verdict = Some(v);
        }
        counts[if !consistent {
            1
        } else if verdict == Some(s.class) {
            0
        } else {
            2
        }] += 1;
    }
    counts
}

/// Every two-parameter family of the architectural and explicit family
/// scenes is classified exactly, and its class agrees with the exact view
/// from points just off its plane on both sides: at lines in the relative
/// interior of its face (positive combinations of its corner lines), a point
/// beyond the last hole is displaced by `±10⁻⁷` and `±10⁻⁹` of the line's
/// length along the normal of the plane through its generator edges (input
/// points). Lit on both sides: internal; on one side or neither: penumbral.
#[test]
fn families_agree_with_the_view_on_both_sides() {
    let mut scenes: Vec<(String, Scene)> = architectural_scenes()
        .into_iter()
        .enumerate()
        .map(|(i, s)| (format!("architectural {i}"), s))
        .collect();
    for shift in [-0.5, 2.0, 6.0] {
        scenes.push((
            format!("perpendicular({shift})"),
            generate::doorways_perpendicular(shift),
        ));
    }
    for name in [
        "doorways-parallel",
        "doorways-perpendicular",
        "fig16-triangle-three-quads",
        "nine-polygons",
        "three-slits",
    ] {
        scenes.push((name.to_string(), example(&format!("{name}.json"))));
    }
    let explicit = family_scenes();
    let n_explicit = explicit.len();
    scenes.extend(explicit.into_iter().map(|(n, s)| (n.to_string(), s)));
    let mut stats = ViewStats::default();
    let (mut families, mut lines_checked, mut undecided) = (0, 0, 0);
    let mut classes = [0usize; 2];
    let mut explicit_families = 0;
    let mut open = 0;
    for (si, (name, scene)) in scenes.iter().enumerate() {
        // the explicit scenes get the class checks only (some of their
        // components do not close yet: the walk, not the classes)
        let c = if si + n_explicit >= scenes.len() {
            let c = compute(scene);
            open += c.components.iter().filter(|k| !k.closed).count();
            for s in &c.swaths {
                assert!(s.exact_class, "{name}: swath {:?} not exact", s.edges);
            }
            c
        } else {
            check(scene, Mode::Degenerate, &mut stats)
        };
        if si + n_explicit >= scenes.len() {
            assert!(c.swaths.iter().any(|s| s.family), "{name}: no family");
        }
        for s in c.swaths.iter().filter(|s| s.family) {
            families += 1;
            if si + n_explicit >= scenes.len() {
                explicit_families += 1;
            }
            assert!(s.exact_class, "{name}: family {:?} not exact", s.edges);
            classes[(s.class == SwathClass::Internal) as usize] += 1;
            let [agree, undecided_here, disagree] = family_views(scene, &c, s);
            assert_eq!(
                disagree, 0,
                "{name}: family {:?} classified {:?}, the view disagrees",
                s.edges, s.class
            );
            lines_checked += agree + undecided_here;
            undecided += undecided_here;
            assert!(agree > 0, "{name}: family {:?} never decided", s.edges);
        }
    }
    println!(
        "families: {families} in {} scenes ({explicit_families} in the explicit ones, {open} open components there), penumbral/internal {classes:?}, {lines_checked} interior lines, {undecided} undecided; view {stats:?}",
        scenes.len()
    );
    assert!(families > 0 && explicit_families >= n_explicit);
    assert!(classes[0] > 0 && classes[1] > 0, "{classes:?}");
    assert!(undecided * 10 <= lines_checked);
}

/// Four or five holes each with an edge on one ruling of the hyperbolic
/// paraboloid `z = xy` (the lines `x = k`, `z = k y`), in planes
/// `z = k y + μ_k (x − k)` that share no line, each hole on either side of
/// its edge: the swath of the lines `y = c`, `z = c x` meeting all of them
/// lies on a regulus with four or more generators (a degenerate rank-3 face,
/// which the probe line cannot certify). Every such swath is classified
/// exactly by the other ruling, and every class agrees with the view from
/// both sides (`view_check`).
#[test]
fn regulus_with_many_generators() {
    let mut stats = ViewStats::default();
    let (mut ruled, mut unprobed, mut classes) = (0, 0, [0usize; 2]);
    for polygons in [4usize, 5] {
        for sides in 0..1u32 << polygons {
            let polys: Vec<Vec<[f64; 3]>> = (0..polygons)
                .map(|k| {
                    let kf = k as f64;
                    let mu = -0.25 * (k as f64 + 1.0);
                    let w = if sides >> k & 1 == 1 { 0.25 } else { -0.25 };
                    let at = |x: f64, y: f64| [x, y, kf * y + mu * (x - kf)];
                    vec![at(kf, 0.0), at(kf, 1.0), at(kf + w, 1.0), at(kf + w, 0.0)]
                })
                .collect();
            let Ok(scene) = Scene::from_polygons(polys) else {
                continue;
            };
            // classes only (some components of these scenes do not close
            // yet: the walk, not the classes)
            let c = compute(&scene);
            for (si, s) in c.swaths.iter().enumerate() {
                assert!(s.exact_class, "swath {si} {:?} not exact", s.edges);
                if !s.family {
                    view_check(&scene, &c, si, &mut stats);
                }
                if s.kind == SwathKind::Degenerate && s.edges.len() >= 4 {
                    if let Some(r) = ruling_class_of(&scene, s) {
                        assert!(s.exact_class);
                        assert_eq!(r, s.class);
                        ruled += 1;
                        unprobed += probe_class_of(&scene, s).is_none() as usize;
                        classes[(s.class == SwathClass::Internal) as usize] += 1;
                    }
                }
            }
        }
    }
    println!("regulus: {ruled} swaths with four or more generators on a regulus ({unprobed} with no probe line), penumbral/internal {classes:?}, view {stats:?}");
    assert!(ruled > 0 && classes[0] > 0 && classes[1] > 0);
    assert!(stats.skipped * 10 <= stats.checked, "{stats:?}");
}
