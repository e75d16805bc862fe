//! Receiver traces (paper, section 8 and figure 19) checked against the exact
//! view from a point: penumbral traces are unlit with a lit side, internal
//! traces separate different aspects, every change of the lit state or of the
//! aspect on a fine grid lies next to a trace, conic points satisfy their
//! conic, and the polylines follow the swaths' own lines within the tolerance.

use antipenumbra::arrangement::arrangement;
use antipenumbra::receiver::{
    scene_size, traces, validate_plane, ReceiverError, ReceiverPlane, TraceCurve, TraceOptions,
    Traces,
};
use antipenumbra::view::{view_from, Region};
use antipenumbra::{compute, generate, Computation, Scene, SwathClass, SwathKind};

mod common;
use common::{add, dot, example, mul, sub};

/// A receiver plane parallel to the last hole, `depth` scene sizes beyond its
/// farthest vertex.
fn plane_beyond(scene: &Scene, depth: f64) -> ReceiverPlane {
    let m = scene.polygon_count();
    let (_, n) = scene.plane(m - 1);
    let far = scene
        .polygons()
        .iter()
        .flatten()
        .map(|&v| dot(n, v))
        .fold(f64::NEG_INFINITY, f64::max);
    let c = scene.polygons()[m - 1]
        .iter()
        .fold([0.0; 3], |a, &v| add(a, v));
    let c = mul(c, 1.0 / scene.polygons()[m - 1].len() as f64);
    let shift = far - dot(n, c) + depth * scene_size(scene);
    ReceiverPlane {
        point: add(c, mul(n, shift)),
        normal: n,
    }
}

fn dist_seg(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a[0] + t * dx - p[0]).hypot(a[1] + t * dy - p[1])
}

fn dist_polyline(p: [f64; 2], pts: &[[f64; 2]]) -> f64 {
    if pts.len() == 1 {
        return (p[0] - pts[0][0]).hypot(p[1] - pts[0][1]);
    }
    pts.windows(2)
        .map(|w| dist_seg(p, w[0], w[1]))
        .fold(f64::INFINITY, f64::min)
}

/// Distance from `p` to the nearest trace other than `skip`.
fn dist_others(t: &Traces, p: [f64; 2], skip: usize) -> f64 {
    t.curves
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != skip)
        .map(|(_, c)| dist_polyline(p, &c.plane_points))
        .fold(f64::INFINITY, f64::min)
}

/// Lit state and aspect (as a sorted edge set) at a plane point.
fn state(scene: &Scene, t: &Traces, p: [f64; 2]) -> Option<Vec<usize>> {
    let v = view_from(scene, t.frame.to_space(p)).unwrap();
    if v.region == Region::Umbra || v.fraction == 0.0 {
        return None;
    }
    let mut a: Vec<usize> = v.aspect.iter().map(|e| e.edge).collect();
    a.sort_unstable();
    a.dedup();
    Some(a)
}

#[derive(Default, Debug)]
struct Stats {
    penumbral_points: usize,
    internal_points: usize,
    aspect_changes: usize,
    grid_changes: usize,
    conic_points: usize,
    degenerate_points: usize,
}

/// Every check of one scene and plane.
fn check(scene: &Scene, c: &Computation, plane: &ReceiverPlane, grid: usize, stats: &mut Stats) {
    let size = scene_size(scene);
    let t = traces(scene, c, plane, &TraceOptions::default()).unwrap();
    assert!((t.tolerance - 1e-4 * size).abs() <= 1e-12 * size);
    let frame = &t.frame;
    let n_arcs = c.swaths.iter().filter(|s| s.arc.is_some()).count();
    assert!(t.curves.len() >= n_arcs, "an arc swath has no trace");

    for (ci, tr) in t.curves.iter().enumerate() {
        let sw = &c.swaths[tr.swath];
        assert_eq!(tr.kind, sw.kind);
        assert_eq!(tr.class, sw.class);
        assert_eq!(tr.points.len(), tr.plane_points.len());
        for (p3, p2) in tr.points.iter().zip(&tr.plane_points) {
            // in the plane, and the frames agree
            assert!(dot(sub(*p3, plane.point), frame.normal).abs() <= 1e-9 * size);
            let q = frame.to_plane(*p3);
            assert!((q[0] - p2[0]).hypot(q[1] - p2[1]) <= 1e-9 * size);
        }
        // end points are the crossings of the end lines
        if let Some([l0, l1]) = tr.end_lines {
            for (l, p) in [(l0, tr.points[0]), (l1, tr.points[tr.points.len() - 1])] {
                let x = c.extremal_lines[l]
                    .plucker
                    .cross_plane(plane.point, plane.normal)
                    .unwrap();
                assert!(
                    (0..3).all(|k| (x[k] - p[k]).abs() <= 1e-9 * size),
                    "end of trace {ci}"
                );
            }
        }
        // the kind decides the shape: VE swaths give segments
        if sw.kind == SwathKind::VE {
            assert_eq!(tr.curve, TraceCurve::Segment);
        }
        if sw.kind == SwathKind::EEE {
            assert!(
                matches!(tr.curve, TraceCurve::Conic(_)),
                "EEE trace {ci}: {:?} {:?}",
                tr.curve,
                tr.plane_points
            );
        }
        // conic points satisfy their conic: the algebraic residual in
        // coordinates scaled by the scene size, coefficients of unit maximum
        if let TraceCurve::Conic(k) = tr.curve {
            let sc = [size * size, size * size, size * size, size, size, 1.0];
            let kk: Vec<f64> = k.iter().zip(&sc).map(|(a, b)| a * b).collect();
            let big = kk.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for p in &tr.plane_points {
                let (x, y) = (p[0] / size, p[1] / size);
                let q =
                    (kk[0] * x * x + kk[1] * x * y + kk[2] * y * y + kk[3] * x + kk[4] * y + kk[5])
                        / big;
                assert!(
                    q.abs() <= 1e-9 * (1.0 + x * x + y * y),
                    "trace {ci}: point off its conic, residual {q}"
                );
                stats.conic_points += 1;
            }
        }
        // chords follow the swath's own lines within the tolerance
        if let (Some(arc), Some(_)) = (sw.arc, tr.end_lines) {
            for k in 0..=400 {
                let l = arc.line_at(k as f64 / 400.0);
                let x = l.cross_plane(plane.point, plane.normal).unwrap();
                let d = dist_polyline(frame.to_plane(x), &tr.plane_points);
                assert!(
                    d <= 1.01 * t.tolerance,
                    "trace {ci}: swath line {k} crosses {d} from the polyline (tolerance {})",
                    t.tolerance
                );
            }
            // every such line stabs the scene (in one of its orientations)
            for k in 1..8 {
                let l = arc.line_at(k as f64 / 8.0).normalized();
                let (p, dir) = l.to_line().unwrap();
                assert!(
                    scene.stabs_closed(p, dir, 1e-7) || scene.stabs_closed(p, mul(dir, -1.0), 1e-7),
                    "trace {ci}: swath line at {k}/8 does not stab"
                );
            }
        }
    }

    // penumbral: unlit on the trace, lit just beside it on one side; internal:
    // lit on both sides with different aspects. The points are the crossings
    // of the swath's own lines (not the polyline), the sides across the
    // local tangent; points closer than twice the tolerance (plus the
    // displacement) to another trace are skipped.
    let delta = 1e-6 * size;
    for (ci, tr) in t.curves.iter().enumerate() {
        let Some(arc) = c.swaths[tr.swath].arc else {
            continue;
        };
        if tr.end_lines.is_none() {
            continue;
        }
        let cross = |u: f64| {
            frame.to_plane(
                arc.line_at(u)
                    .cross_plane(plane.point, plane.normal)
                    .unwrap(),
            )
        };
        for k in 1..24 {
            let u = k as f64 / 24.0;
            let on = cross(u);
            let (p0, p1) = (cross(u - 1e-4), cross(u + 1e-4));
            let (dx, dy) = (p1[0] - p0[0], p1[1] - p0[1]);
            let len = dx.hypot(dy);
            if len.is_nan() || len <= 0.0 {
                continue;
            }
            let nrm = [-dy / len, dx / len];
            if dist_others(&t, on, ci) < 2.0 * t.tolerance + 10.0 * delta {
                continue;
            }
            let side = |s: f64| [on[0] + s * delta * nrm[0], on[1] + s * delta * nrm[1]];
            let (sp, sm) = (state(scene, &t, side(1.0)), state(scene, &t, side(-1.0)));
            match tr.class {
                SwathClass::Penumbral => {
                    let v = view_from(scene, frame.to_space(on)).unwrap();
                    assert!(
                        v.fraction <= 1e-7,
                        "penumbral trace {ci} (swath {}) lit at {on:?}: {}",
                        tr.swath,
                        v.fraction
                    );
                    assert!(
                        sp.is_some() || sm.is_some(),
                        "penumbral trace {ci} (swath {}): no lit side at {on:?}",
                        tr.swath
                    );
                    stats.penumbral_points += 1;
                }
                SwathClass::Internal => {
                    assert!(
                        sp.is_some() && sm.is_some(),
                        "internal trace {ci} (swath {}, {:?}): a side is unlit at {on:?}",
                        tr.swath,
                        tr.kind
                    );
                    assert_ne!(
                        sp, sm,
                        "internal trace {ci} (swath {}, {:?}): same aspect on both sides",
                        tr.swath, tr.kind
                    );
                    stats.aspect_changes += 1;
                    if tr.kind == SwathKind::Degenerate {
                        stats.degenerate_points += 1;
                    }
                    stats.internal_points += 1;
                }
            }
        }
    }

    // completeness: every change between neighbouring grid points lies within
    // reach of a trace
    if t.curves.is_empty() || grid == 0 {
        return;
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in t.curves.iter().flat_map(|c| &c.plane_points) {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let pad = [0.1 * (hi[0] - lo[0]), 0.1 * (hi[1] - lo[1])];
    let (lo, hi) = (
        [lo[0] - pad[0], lo[1] - pad[1]],
        [hi[0] + pad[0], hi[1] + pad[1]],
    );
    let at = |i: usize, j: usize| {
        [
            lo[0] + (hi[0] - lo[0]) * (i as f64 + 0.37) / grid as f64,
            lo[1] + (hi[1] - lo[1]) * (j as f64 + 0.61) / grid as f64,
        ]
    };
    let states: Vec<Vec<Option<Vec<usize>>>> = (0..grid)
        .map(|i| (0..grid).map(|j| state(scene, &t, at(i, j))).collect())
        .collect();
    for i in 0..grid {
        for j in 0..grid {
            for (di, dj) in [(1, 0), (0, 1)] {
                let (i2, j2) = (i + di, j + dj);
                if i2 >= grid || j2 >= grid || states[i][j] == states[i2][j2] {
                    continue;
                }
                let (a, b) = (at(i, j), at(i2, j2));
                let d = t
                    .curves
                    .iter()
                    .flat_map(|c| c.plane_points.windows(2).map(|w| (w[0], w[1])))
                    .map(|(p, q)| seg_seg(a, b, p, q))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    d <= 2.0 * t.tolerance,
                    "state changes between grid points {a:?} and {b:?} ({:?} vs {:?}) but no \
                     trace is within {d}",
                    states[i][j],
                    states[i2][j2]
                );
                stats.grid_changes += 1;
            }
        }
    }
}

/// Distance between two segments in the plane.
fn seg_seg(a: [f64; 2], b: [f64; 2], p: [f64; 2], q: [f64; 2]) -> f64 {
    let o = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    let (d1, d2, d3, d4) = (o(a, b, p), o(a, b, q), o(p, q, a), o(p, q, b));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return 0.0;
    }
    dist_seg(a, p, q)
        .min(dist_seg(b, p, q))
        .min(dist_seg(p, a, b))
        .min(dist_seg(q, a, b))
}

#[test]
fn fig16() {
    let scene = generate::teller_fig16();
    let c = compute(&scene);
    let mut stats = Stats::default();
    for depth in [0.5, 2.0] {
        check(&scene, &c, &plane_beyond(&scene, depth), 60, &mut stats);
    }
    println!("{stats:?}");
    assert!(stats.penumbral_points > 0 && stats.internal_points > 0 && stats.grid_changes > 0);
    assert!(stats.conic_points > 0);
}

#[test]
fn random_generic_scenes() {
    let mut stats = Stats::default();
    let mut scenes = 0;
    for seed in 0..40u64 {
        let polygons = 3 + (seed % 3) as usize;
        let scene = generate::random_scene(seed, polygons, 5);
        let c = compute(&scene);
        if c.swaths.is_empty() {
            continue;
        }
        scenes += 1;
        let grid = if seed < 8 { 40 } else { 0 };
        check(&scene, &c, &plane_beyond(&scene, 1.0), grid, &mut stats);
    }
    println!("{scenes} scenes: {stats:?}");
    assert!(scenes >= 20);
}

#[test]
fn examples_and_doorways() {
    let mut stats = Stats::default();
    for name in [
        "fig16-triangle-three-quads.json",
        "nine-polygons.json",
        "three-slits.json",
        "doorways-parallel.json",
        "doorways-perpendicular.json",
    ] {
        let scene = example(name);
        let c = compute(&scene);
        check(&scene, &c, &plane_beyond(&scene, 1.0), 50, &mut stats);
    }
    for scene in [
        generate::doorways_parallel(1, 0.0),
        generate::doorways_parallel(3, 0.5),
        generate::doorways_perpendicular(0.5),
    ] {
        let c = compute(&scene);
        check(&scene, &c, &plane_beyond(&scene, 0.7), 50, &mut stats);
    }
    println!("{stats:?}");
}

#[test]
fn bad_planes_are_rejected() {
    let scene = generate::teller_fig16();
    let c = compute(&scene);
    let cut = ReceiverPlane {
        point: [0.0, 0.0, 4.0],
        normal: [0.0, 0.0, 1.0],
    };
    assert!(matches!(
        traces(&scene, &c, &cut, &TraceOptions::default()),
        Err(ReceiverError::NotBeyond { polygon: 3, .. })
    ));
    let backwards = ReceiverPlane {
        point: [0.0, 0.0, 9.0],
        normal: [0.0, 0.0, -1.0],
    };
    assert!(matches!(
        validate_plane(&scene, &backwards),
        Err(ReceiverError::NotBeyond { .. })
    ));
    let zero = ReceiverPlane {
        point: [0.0, 0.0, 9.0],
        normal: [0.0, 0.0, 0.0],
    };
    assert_eq!(
        validate_plane(&scene, &zero),
        Err(ReceiverError::ZeroNormal)
    );
    let nan = ReceiverPlane {
        point: [0.0, f64::NAN, 9.0],
        normal: [0.0, 0.0, 1.0],
    };
    assert!(matches!(
        validate_plane(&scene, &nan),
        Err(ReceiverError::BadCoordinate {
            what: "point",
            coordinate: 1
        })
    ));
    // doorways along x: a plane z = 8 is beyond every vertex only if it is
    // above them, and then it does not face the light
    let doors = generate::doorways_parallel(2, 0.0);
    let floor = ReceiverPlane {
        point: [0.0, 0.0, 8.0],
        normal: [0.0, 0.0, 1.0],
    };
    assert!(matches!(
        validate_plane(&doors, &floor),
        Err(ReceiverError::NotFacing { .. })
    ));
    // exactly in the plane of a vertex
    let touching = ReceiverPlane {
        point: [2.0, 7.0, -3.0],
        normal: [1.0, 0.0, 0.0],
    };
    assert!(matches!(
        validate_plane(&doors, &touching),
        Err(ReceiverError::NotBeyond { on_plane: true, .. })
    ));
    let bad_tol = TraceOptions {
        tolerance: Some(-1.0),
        extent: None,
    };
    assert_eq!(
        traces(&scene, &c, &plane_beyond(&scene, 1.0), &bad_tol),
        Err(ReceiverError::BadTolerance)
    );
}

#[test]
fn extent_clips() {
    let scene = generate::teller_fig16();
    let c = compute(&scene);
    let plane = plane_beyond(&scene, 1.0);
    let full = traces(&scene, &c, &plane, &TraceOptions::default()).unwrap();
    let e = [-0.5, -0.5, 0.5, 0.5];
    let clipped = traces(
        &scene,
        &c,
        &plane,
        &TraceOptions {
            tolerance: None,
            extent: Some(e),
        },
    )
    .unwrap();
    for tr in &clipped.curves {
        for p in &tr.plane_points {
            assert!(p[0] >= e[0] - 1e-12 && p[0] <= e[2] + 1e-12);
            assert!(p[1] >= e[1] - 1e-12 && p[1] <= e[3] + 1e-12);
            // on the unclipped curve of the same swath
            let d = full
                .curves
                .iter()
                .filter(|f| f.swath == tr.swath)
                .map(|f| dist_polyline(*p, &f.plane_points))
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 1e-9);
        }
    }
    // every unclipped point inside the extent is covered by a clipped piece
    for f in &full.curves {
        for p in &f.plane_points {
            if p[0] > e[0] && p[0] < e[2] && p[1] > e[1] && p[1] < e[3] {
                assert!(clipped
                    .curves
                    .iter()
                    .any(|tr| tr.swath == f.swath && dist_polyline(*p, &tr.plane_points) <= 1e-9));
            }
        }
    }
}

/// The arrangement's faces agree with the exact view at the centroid of every
/// triangle (away from the traces), every trace chord is made of constraint
/// edges, and the triangles tile the extent.
fn check_arrangement(scene: &Scene, c: &Computation, plane: &ReceiverPlane) -> (usize, usize) {
    let t = traces(scene, c, plane, &TraceOptions::default()).unwrap();
    let arr = arrangement(scene, &t, None).unwrap();
    let e = arr.extent;
    let total: f64 = arr.faces.iter().map(|f| f.area).sum();
    let want = (e[2] - e[0]) * (e[3] - e[1]);
    assert!(
        (total - want).abs() <= 1e-9 * want,
        "faces cover {total} of {want}"
    );
    assert_eq!(arr.triangle_face.len(), arr.triangles.len());
    let mut checked = 0;
    for (ti, tri) in arr.triangles.iter().enumerate() {
        let [a, b, cc] = tri.map(|i| arr.plane_vertices[i]);
        let m = [(a[0] + b[0] + cc[0]) / 3.0, (a[1] + b[1] + cc[1]) / 3.0];
        let clear = t
            .curves
            .iter()
            .map(|cv| dist_polyline(m, &cv.plane_points))
            .fold(f64::INFINITY, f64::min);
        if clear <= 2.0 * t.tolerance {
            continue;
        }
        let f = &arr.faces[arr.triangle_face[ti]];
        let s = state(scene, &t, m);
        let want = if f.lit() { Some(f.aspect_set()) } else { None };
        assert_eq!(s, want, "triangle {ti} at {m:?} disagrees with its face");
        checked += 1;
    }
    // the boundary loops enclose exactly the face's area (signed shoelace)
    for (fi, f) in arr.faces.iter().enumerate() {
        let signed: f64 = f
            .boundary
            .iter()
            .map(|lp| {
                (0..lp.len())
                    .map(|i| {
                        let (p, q) = (
                            arr.plane_vertices[lp[i]],
                            arr.plane_vertices[lp[(i + 1) % lp.len()]],
                        );
                        0.5 * (p[0] * q[1] - p[1] * q[0])
                    })
                    .sum::<f64>()
            })
            .sum();
        assert!(
            (signed - f.area).abs() <= 1e-9 * want.max(1.0),
            "face {fi}: boundary encloses {signed}, area {}",
            f.area
        );
    }
    // every chord's midpoint lies on a constraint edge
    for cv in &t.curves {
        for w in cv.plane_points.windows(2) {
            let m = [0.5 * (w[0][0] + w[1][0]), 0.5 * (w[0][1] + w[1][1])];
            let d = arr
                .constraint_edges
                .iter()
                .map(|&[i, j]| dist_seg(m, arr.plane_vertices[i], arr.plane_vertices[j]))
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= 1e-9 * scene_size(scene),
                "chord midpoint {m:?} off the constraints by {d}"
            );
        }
    }
    // the further samples of every face agree with its first; the clearance
    // really bounds the sample's distance to the traces from below
    let inconsistent = arr.faces.iter().filter(|f| !f.consistent).count();
    assert_eq!(inconsistent, 0, "{inconsistent} inconsistent faces");
    for f in &arr.faces {
        let m = t.frame.to_plane(f.sample);
        let d = t
            .curves
            .iter()
            .map(|cv| dist_polyline(m, &cv.plane_points))
            .fold(f64::INFINITY, f64::min);
        assert!(
            d >= f.sample_clearance * (1.0 - 1e-9) - 1e-12 * scene_size(scene),
            "clearance {} > {d}",
            f.sample_clearance
        );
    }
    // the OBJ mesh has every lit triangle
    let obj = arr.lit_mesh_obj();
    let lit = arr.lit_triangles().count();
    assert_eq!(obj.lines().filter(|l| l.starts_with("f ")).count(), lit);
    assert!(lit > 0);
    (arr.faces.len(), checked)
}

#[test]
fn arrangements_agree_with_the_view() {
    let mut faces = 0;
    let mut checked = 0;
    let mut scenes: Vec<Scene> = vec![
        generate::teller_fig16(),
        example("three-slits.json"),
        example("doorways-parallel.json"),
        example("doorways-perpendicular.json"),
        example("nine-polygons.json"),
    ];
    scenes.extend((0..6u64).map(|s| generate::random_scene(100 + s, 3 + (s % 2) as usize, 5)));
    for scene in &scenes {
        let c = compute(scene);
        if c.swaths.is_empty() {
            continue;
        }
        let (f, k) = check_arrangement(scene, &c, &plane_beyond(scene, 1.0));
        faces += f;
        checked += k;
    }
    println!("{faces} faces, {checked} triangles checked");
    assert!(faces > 50 && checked > 1000);
}

/// A plane through the point of [`plane_beyond`] with its normal tilted by
/// `tilt` (radians) about a horizontal axis, moved further out so that the
/// whole scene stays behind it.
fn tilted_plane(scene: &Scene, depth: f64, tilt: f64) -> Option<ReceiverPlane> {
    let base = plane_beyond(scene, depth);
    let n = base.normal;
    // an axis orthogonal to n
    let a = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let ax = sub(a, mul(n, dot(a, n)));
    let ax = mul(ax, 1.0 / dot(ax, ax).sqrt());
    let n2 = add(mul(n, tilt.cos()), mul(ax, tilt.sin()));
    let far = scene
        .polygons()
        .iter()
        .flatten()
        .map(|&v| dot(n2, sub(v, base.point)))
        .fold(f64::NEG_INFINITY, f64::max);
    let p = if far >= 0.0 {
        add(base.point, mul(n2, far + 0.5 * scene_size(scene)))
    } else {
        base.point
    };
    let plane = ReceiverPlane {
        point: p,
        normal: n2,
    };
    validate_plane(scene, &plane).ok().map(|()| plane)
}

#[test]
fn tilted_planes() {
    let mut stats = Stats::default();
    let mut planes = 0;
    for seed in 0..24u64 {
        let scene = generate::random_scene(500 + seed, 3 + (seed % 2) as usize, 5);
        let c = compute(&scene);
        if c.swaths.is_empty() {
            continue;
        }
        let tilt = 0.1 + 0.05 * (seed % 6) as f64;
        if let Some(plane) = tilted_plane(&scene, 1.0, tilt) {
            let grid = if seed < 4 { 30 } else { 0 };
            check(&scene, &c, &plane, grid, &mut stats);
            planes += 1;
        }
    }
    println!("{planes} tilted planes: {stats:?}");
    assert!(planes >= 10);
}

#[test]
#[ignore = "stress: cargo test --release --test receiver -- --ignored"]
fn stress() {
    let mut stats = Stats::default();
    for seed in 1000..1300u64 {
        let scene = generate::random_scene(seed, 3 + (seed % 4) as usize, 6);
        let c = compute(&scene);
        if c.swaths.is_empty() {
            continue;
        }
        let depth = 0.3 + (seed % 5) as f64 * 0.5;
        check(&scene, &c, &plane_beyond(&scene, depth), 0, &mut stats);
        if let Some(p) = tilted_plane(&scene, depth, 0.3) {
            check(&scene, &c, &p, 0, &mut stats);
        }
        if seed % 5 == 0 {
            check_arrangement(&scene, &c, &plane_beyond(&scene, depth));
        }
    }
    println!("{stats:?}");
}

#[test]
fn degenerate_doorways() {
    let mut stats = Stats::default();
    let mut n = 0;
    for walls in 1..=4 {
        for shift in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let scene = generate::doorways_parallel(walls, shift);
            let c = compute(&scene);
            if c.swaths.is_empty() {
                continue;
            }
            check(&scene, &c, &plane_beyond(&scene, 0.5), 24, &mut stats);
            if let Some(p) = tilted_plane(&scene, 0.5, 0.2) {
                check(&scene, &c, &p, 0, &mut stats);
            }
            n += 1;
        }
    }
    for shift in [-0.5, 0.0, 0.5, 1.0] {
        let scene = generate::doorways_perpendicular(shift);
        let c = compute(&scene);
        if c.swaths.is_empty() {
            continue;
        }
        check(&scene, &c, &plane_beyond(&scene, 0.5), 24, &mut stats);
        n += 1;
    }
    println!("{n} doorway scenes: {stats:?}");
    assert!(n >= 15 && stats.grid_changes > 0);
}
