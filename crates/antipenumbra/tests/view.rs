//! The view from a point (paper, figure 18) and the antiumbra, checked against
//! independent numerical evidence on generated and hand-made scenes.
//!
//! For random points beyond the last hole (on lines through the holes, in a box
//! beyond the last hole, and inside the clipped antiumbra):
//!
//! * (a) a nonempty view's centroid, joined to the point, stabs every polygon
//!   (exactly, with [`exact_stabs`]); every visible corner does up to rounding;
//!   each side lies on the plane of the generator the aspect names;
//! * (b) an umbra point sees no light point of a dense grid ([`Scene::stabs_closed`]);
//! * (c) antiumbra ⇔ fraction 1 ⇔ [`Antiumbra::contains`]; points inside the
//!   clipped antiumbra are antiumbra points;
//! * (d) the fraction is in `[0, 1]` and agrees with a Monte-Carlo estimate
//!   (uniform light points, exact visibility tests) within 5σ per point and 3σ
//!   summed over a scene;
//! * (e) a scene without stabbing lines has only umbra points;
//! * the region agrees with an independent brute-force exact oracle (big
//!   integers, every pair of generator planes) on points near the umbra
//!   boundary: beyond the last hole on extremal stabbing lines, nudged;
//! * the clipped antiumbra contains exactly the sampled slab points that
//!   [`Antiumbra::contains`] accepts (away from its boundary).

use antipenumbra::antiumbra::{antiumbra, Antiumbra, Polyhedron};
use antipenumbra::generate::{self, SplitMix64};
use antipenumbra::kernel::exact::decompose;
use antipenumbra::kernel::predicates::{orient3d, Sign};
use antipenumbra::stabbing::exact_stabs;
use antipenumbra::view::{view_from, Corner, Region, View};
use antipenumbra::{stab, Scene};
use num_bigint::BigInt;

mod common;
use common::{add, cross, dot, norm, sub};

fn scale(s: f64, a: [f64; 3]) -> [f64; 3] {
    [s * a[0], s * a[1], s * a[2]]
}

fn mean(points: &[[f64; 3]]) -> [f64; 3] {
    let k = points.len() as f64;
    std::array::from_fn(|j| points.iter().map(|p| p[j]).sum::<f64>() / k)
}

/// A uniform random point of a convex polygon (fan triangulation).
fn sample_polygon(rng: &mut SplitMix64, poly: &[[f64; 3]]) -> [f64; 3] {
    let o = poly[0];
    let areas: Vec<f64> = (1..poly.len() - 1)
        .map(|i| norm(cross(sub(poly[i], o), sub(poly[i + 1], o))))
        .collect();
    let total: f64 = areas.iter().sum();
    let mut t = rng.next_f64() * total;
    let mut i = 0;
    while i + 1 < areas.len() && t > areas[i] {
        t -= areas[i];
        i += 1;
    }
    let (a, b) = (sub(poly[i + 1], o), sub(poly[i + 2], o));
    let (mut u, mut v) = (rng.next_f64(), rng.next_f64());
    if u + v > 1.0 {
        u = 1.0 - u;
        v = 1.0 - v;
    }
    add(o, add(scale(u, a), scale(v, b)))
}

/// Whether the light point `l` is seen from `x`: the line `l → x` is on the
/// inner side of every hole edge (exact for the points as given).
fn sees(scene: &Scene, l: [f64; 3], x: [f64; 3]) -> bool {
    scene
        .edges()
        .iter()
        .filter(|e| e.polygon > 0)
        .all(|e| orient3d(l, x, e.from, e.to) != Sign::Negative)
}

/// The extent of the scene along the last plane's normal.
fn extent(scene: &Scene) -> f64 {
    let n = scene.plane(scene.polygon_count() - 1).1;
    let d: Vec<f64> = scene
        .polygons()
        .iter()
        .flatten()
        .map(|&p| dot(n, p))
        .collect();
    d.iter().copied().fold(f64::MIN, f64::max) - d.iter().copied().fold(f64::MAX, f64::min)
}

fn beyond(scene: &Scene, x: [f64; 3]) -> bool {
    scene.plane_side(scene.polygon_count() - 1, x) == Sign::Positive
}

/// Points beyond the last hole: on stabbing lines, in a box, and inside the
/// clipped antiumbra (flagged `true`).
fn sample_points(
    rng: &mut SplitMix64,
    scene: &Scene,
    clipped: &Polyhedron,
    count: usize,
) -> Vec<([f64; 3], bool)> {
    let m = scene.polygon_count();
    let light = scene.polygons()[0].clone();
    let last = scene.polygons()[m - 1].clone();
    let (c, n) = (mean(&last), scene.plane(m - 1).1);
    let ext = extent(scene);
    let size = last
        .iter()
        .chain(&light)
        .map(|&p| norm(sub(p, c)))
        .fold(0.0, f64::max);
    let mut out = Vec::new();
    let mut tries = 0;
    while out.len() < count && tries < 40 * count {
        tries += 1;
        let inside = tries % 3 == 2;
        let x = match tries % 3 {
            // Along a line through a light point and a last-hole point that
            // stabs everything.
            0 => {
                let l = sample_polygon(rng, &light);
                let h = sample_polygon(rng, &last);
                if exact_stabs(scene, l, h).is_none() {
                    continue;
                }
                let t = rng.uniform(0.02, 2.0);
                add(h, scale(t, sub(h, l)))
            }
            // In a box beyond the last hole.
            1 => {
                let r = [
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                ];
                add(
                    add(c, scale(rng.uniform(0.01, 2.0) * ext, n)),
                    scale(size, r),
                )
            }
            // Inside the clipped antiumbra.
            _ => {
                if clipped.is_empty() {
                    continue;
                }
                let w: Vec<f64> = clipped
                    .vertices
                    .iter()
                    .map(|_| -rng.next_f64().max(1e-300).ln())
                    .collect();
                let total: f64 = w.iter().sum();
                let mut q = [0.0; 3];
                for (v, wi) in clipped.vertices.iter().zip(&w) {
                    q = add(q, scale(wi / total, *v));
                }
                // Away from the boundary: towards the vertex centroid.
                let c = clipped.vertex_centroid().unwrap();
                add(c, scale(0.98, sub(q, c)))
            }
        };
        if beyond(scene, x) {
            out.push((x, inside));
        }
    }
    out
}

/// A barycentric grid over the light's fan triangles.
fn light_grid(scene: &Scene, steps: usize) -> Vec<[f64; 3]> {
    let poly = scene.oriented_vertices(0);
    let o = poly[0];
    let mut out = Vec::new();
    for i in 1..poly.len() - 1 {
        let (a, b) = (sub(poly[i], o), sub(poly[i + 1], o));
        for p in 0..=steps {
            for q in 0..=steps - p {
                let (u, v) = (p as f64 / steps as f64, q as f64 / steps as f64);
                out.push(add(o, add(scale(u, a), scale(v, b))));
            }
        }
    }
    out
}

/// Relative distance of `p` from the plane through `x`, `a`, `b`.
fn off_plane(x: [f64; 3], a: [f64; 3], b: [f64; 3], p: [f64; 3]) -> f64 {
    let (u, v, w) = (sub(a, x), sub(b, x), sub(p, x));
    dot(cross(u, v), w).abs() / (norm(u) * norm(v) * norm(w))
}

#[derive(Default)]
struct Tally {
    views: usize,
    umbra: usize,
    antipenumbra: usize,
    antiumbra: usize,
    apparent_crossings: usize,
    /// Σ (hits − N f) and Σ N f (1 − f) over the scene.
    deviation: f64,
    variance: f64,
}

/// Checks (a)–(d) for one view.
fn check_view(
    scene: &Scene,
    au: &Antiumbra,
    v: &View,
    rng: &mut SplitMix64,
    t: &mut Tally,
    what: &str,
) {
    let x = v.point;
    let tol = 1e-9;
    t.views += 1;
    assert!(
        (0.0..=1.0).contains(&v.fraction),
        "{what}: fraction {}",
        v.fraction
    );
    assert_eq!(v.visible.len(), v.corners.len(), "{what}");
    // (c) antiumbra <=> fraction 1 <=> the antiumbra's exact membership.
    assert_eq!(
        v.region == Region::Antiumbra,
        v.fraction == 1.0,
        "{what}: {v:?}"
    );
    assert_eq!(
        v.region == Region::Antiumbra,
        (v.fraction - 1.0).abs() <= 1e-12,
        "{what}: {v:?}"
    );
    assert_eq!(
        v.region == Region::Antiumbra,
        au.contains(x),
        "{what}: {v:?}"
    );
    match v.region {
        Region::Umbra => {
            t.umbra += 1;
            assert!(v.visible.is_empty() && v.fraction == 0.0, "{what}");
            // (b) no grid light point is seen.
            for l in light_grid(scene, 10) {
                assert!(
                    !scene.stabs_closed(l, sub(x, l), 0.0),
                    "{what}: umbra point sees light point {l:?}"
                );
            }
        }
        Region::Antipenumbra => t.antipenumbra += 1,
        Region::Antiumbra => t.antiumbra += 1,
    }
    if !v.visible.is_empty() {
        // (a) the centroid's line stabs everything, exactly (allowing for the
        // rounding of constructed corners only on slivers).
        let c = mean(&v.visible);
        let exact = exact_stabs(scene, c, x).is_some();
        let sliver = v.fraction < 1e-9;
        assert!(
            exact || (sliver && scene.stabs_closed(c, sub(x, c), tol)),
            "{what}: centroid {c:?} of {v:?} does not see x"
        );
        for &p in &v.visible {
            assert!(
                scene.stabs_closed(p, sub(x, p), tol),
                "{what}: corner {p:?} of {v:?} does not see x"
            );
        }
        // Each side lies on its generator's plane through x (or light edge).
        let k = v.visible.len();
        for (i, a) in v.aspect.iter().enumerate() {
            let e = &scene.edges()[a.edge];
            assert_eq!(e.polygon, a.polygon, "{what}");
            for p in [v.visible[i], v.visible[(i + 1) % k]] {
                let d = off_plane(x, e.from, e.to, p);
                assert!(
                    d < 1e-8,
                    "{what}: side {i} off the plane of edge {}: {d}",
                    a.edge
                );
            }
        }
        // In the light's oriented order: counter-clockwise seen looking from the
        // light towards x, so det[b − a, c − a, x − a] ≤ 0.
        if k >= 3 {
            let area: f64 = (1..k - 1)
                .map(|i| {
                    dot(
                        cross(
                            sub(v.visible[i], v.visible[0]),
                            sub(v.visible[i + 1], v.visible[0]),
                        ),
                        sub(x, v.visible[0]),
                    )
                })
                .sum();
            assert!(area <= 0.0, "{what}: wrong orientation {v:?}");
        }
        for c in &v.corners {
            if let Corner::Meet { edges } = c {
                let (p, q) = (
                    scene.edges()[edges[0]].polygon,
                    scene.edges()[edges[1]].polygon,
                );
                if p > 0 && q > 0 && p != q {
                    t.apparent_crossings += 1;
                }
            }
        }
    }
    // (d) Monte Carlo.
    let light = scene.polygons()[0].clone();
    let n = 400;
    let hits = (0..n)
        .filter(|_| sees(scene, sample_polygon(rng, &light), x))
        .count() as f64;
    let f = v.fraction;
    let nf = n as f64;
    let sigma = (f * (1.0 - f) / nf).sqrt();
    assert!(
        (hits / nf - f).abs() <= 5.0 * sigma + 1.0 / nf,
        "{what}: Monte Carlo {} vs fraction {f}",
        hits / nf
    );
    if v.region == Region::Umbra {
        assert_eq!(hits, 0.0, "{what}");
    }
    t.deviation += hits - nf * f;
    t.variance += nf * f * (1.0 - f);
}

/// Runs every check on one scene; returns the tally.
fn check_scene(scene: &Scene, name: &str, seed: u64, count: usize) -> Tally {
    let mut rng = SplitMix64::new(seed);
    let au = antiumbra(scene);
    let depth = 2.0 * extent(scene);
    let clipped = au.clipped(depth);
    check_antiumbra(scene, &au, &clipped, name);
    let points = sample_points(&mut rng, scene, &clipped, count);
    let mut t = Tally::default();
    let stabbing = stab(scene).is_some();
    for (i, &(x, inside)) in points.iter().enumerate() {
        let what = format!("{name} point {i} {x:?}");
        let v = view_from(scene, x).unwrap_or_else(|e| panic!("{what}: {e}"));
        check_view(scene, &au, &v, &mut rng, &mut t, &what);
        if inside {
            assert_eq!(
                v.region,
                Region::Antiumbra,
                "{what}: inside the clipped antiumbra"
            );
        }
        // (e)
        if !stabbing {
            assert_eq!(v.region, Region::Umbra, "{what}: no line stabs the scene");
        }
    }
    // Inside the clipped antiumbra (shrunk towards its centre): antiumbra.
    if let Some(c) = clipped.vertex_centroid() {
        for (i, &q) in clipped.vertices.iter().enumerate() {
            let x = add(c, scale(0.9, sub(q, c)));
            let v = view_from(scene, x).unwrap();
            assert_eq!(
                v.region,
                Region::Antiumbra,
                "{name}: shrunk vertex {i} {x:?}"
            );
        }
    }
    eprintln!(
        "{name}: {} views: {} umbra, {} antipenumbra, {} antiumbra, {} apparent crossings",
        t.views, t.umbra, t.antipenumbra, t.antiumbra, t.apparent_crossings
    );
    if t.variance > 0.0 {
        let z = t.deviation / t.variance.sqrt();
        assert!(
            z.abs() <= 3.0,
            "{name}: summed Monte Carlo deviation {z} sigma"
        );
    }
    t
}

/// The clipped antiumbra is a convex polyhedron inside the listed half-spaces,
/// its faces on their planes and outward.
fn check_antiumbra(scene: &Scene, au: &Antiumbra, p: &Polyhedron, name: &str) {
    let s = scene.scale().max(1.0);
    assert_eq!(au.empty, p.is_empty(), "{name}");
    assert!(!au.halfspaces.is_empty());
    if p.is_empty() {
        return;
    }
    assert!(p.volume() > 0.0, "{name}: volume {}", p.volume());
    let c = p.vertex_centroid().unwrap();
    assert!(au.contains(c), "{name}: centroid outside");
    for v in &p.vertices {
        for h in &au.halfspaces {
            assert!(
                dot(h.normal, *v) <= h.offset + 1e-9 * s,
                "{name}: vertex {v:?} outside {h:?}"
            );
        }
    }
    for (f, face) in p.faces.iter().enumerate() {
        assert!(face.len() >= 3, "{name}: face {f}");
        // Newell normal, outward.
        let mut nn = [0.0; 3];
        for i in 0..face.len() {
            let (a, b) = (p.vertices[face[i]], p.vertices[face[(i + 1) % face.len()]]);
            nn = add(nn, cross(a, b));
        }
        assert!(
            dot(nn, sub(p.vertices[face[0]], c)) > 0.0,
            "{name}: face {f} inward"
        );
        if let Some(h) = p.face_halfspaces[f] {
            let h = &au.halfspaces[h];
            assert!(
                h.irredundant,
                "{name}: face {f} from a redundant half-space"
            );
            for &v in face {
                let d = (dot(h.normal, p.vertices[v]) - h.offset).abs();
                assert!(
                    d <= 1e-9 * s,
                    "{name}: face {f} vertex {v} off its plane by {d}"
                );
            }
        }
    }
    // Sampled points of the bounding box: inside the polyhedron (by its faces,
    // with a margin) iff the antiumbra contains them, unless only the far
    // plane separates them.
    let planes: Vec<([f64; 3], f64, bool)> = p
        .faces
        .iter()
        .zip(&p.face_halfspaces)
        .map(|(face, h)| {
            let mut nn = [0.0; 3];
            for i in 0..face.len() {
                nn = add(
                    nn,
                    cross(p.vertices[face[i]], p.vertices[face[(i + 1) % face.len()]]),
                );
            }
            let nn = scale(1.0 / norm(nn), nn);
            let offset =
                face.iter().map(|&v| dot(nn, p.vertices[v])).sum::<f64>() / face.len() as f64;
            (nn, offset, h.is_none())
        })
        .collect();
    let lo: [f64; 3] =
        std::array::from_fn(|j| p.vertices.iter().map(|v| v[j]).fold(f64::MAX, f64::min));
    let hi: [f64; 3] =
        std::array::from_fn(|j| p.vertices.iter().map(|v| v[j]).fold(f64::MIN, f64::max));
    let mut rng = SplitMix64::new(p.vertices.len() as u64);
    let margin = 1e-7 * s;
    let (mut inside, mut outside) = (0, 0);
    for _ in 0..400 {
        let x: [f64; 3] = std::array::from_fn(|j| {
            let w = hi[j] - lo[j];
            rng.uniform(lo[j] - 0.1 * w, hi[j] + 0.1 * w)
        });
        let d: Vec<f64> = planes.iter().map(|(n, o, _)| dot(*n, x) - o).collect();
        if d.iter().all(|&d| d < -margin) {
            inside += 1;
            assert!(
                au.contains(x),
                "{name}: {x:?} inside the polyhedron, not in the antiumbra"
            );
        } else if planes
            .iter()
            .zip(&d)
            .any(|((_, _, far), &d)| !far && d > margin)
        {
            outside += 1;
            assert!(
                !au.contains(x),
                "{name}: {x:?} outside the polyhedron, in the antiumbra"
            );
        }
    }
    assert!(inside > 0 && outside > 0, "{name}: {inside} {outside}");
    // Every irredundant half-space has a face (within the slab used here or
    // beyond it; the slab is deep enough for these scenes except unbounded ones).
    if au.bounded {
        for (i, h) in au.halfspaces.iter().enumerate() {
            if h.irredundant {
                assert!(
                    p.face_halfspaces.contains(&Some(i)),
                    "{name}: half-space {i} has no face"
                );
            }
        }
    }
}

#[test]
fn figure_scenes() {
    let mut crossings = 0;
    for (name, scene, seed) in [
        ("teller_fig16", generate::teller_fig16(), 1),
        ("nine_polygons", generate::nine_polygons(), 2),
    ] {
        let t = check_scene(&scene, name, seed, 300);
        assert!(t.views >= 250, "{name}: only {} points", t.views);
        assert!(
            t.antipenumbra > 10,
            "{name}: {} antipenumbra points",
            t.antipenumbra
        );
        crossings += t.apparent_crossings;
    }
    // Figure 18 (iii): corners where edges of two different holes cross.
    assert!(crossings > 0);
}

#[test]
fn doorways() {
    let scenes = [
        ("parallel(1, 0)", generate::doorways_parallel(1, 0.0)),
        ("parallel(2, 0.25)", generate::doorways_parallel(2, 0.25)),
        ("parallel(3, 0.5)", generate::doorways_parallel(3, 0.5)),
        ("parallel(2, 1.5)", generate::doorways_parallel(2, 1.5)),
        ("perpendicular(0)", generate::doorways_perpendicular(0.0)),
        ("perpendicular(1)", generate::doorways_perpendicular(1.0)),
        ("perpendicular(6)", generate::doorways_perpendicular(6.0)),
    ];
    for (i, (name, scene)) in scenes.iter().enumerate() {
        check_scene(scene, name, 100 + i as u64, 120);
    }
    // One aligned doorway as big as the light: from beyond it, the cone through
    // the door widens backwards, so the antiumbra is the unbounded prism
    // x > 1, y ∈ [0, 1], z ∈ [0, 2].
    let a = antiumbra(&generate::doorways_parallel(1, 0.0));
    assert!(!a.empty && !a.bounded);
    let p = a.clipped(2.0);
    assert!((p.volume() - 4.0).abs() < 1e-12, "{}", p.volume());
    assert_eq!(p.faces.len(), 6);
    assert_eq!(a.halfspaces.iter().filter(|h| h.irredundant).count(), 5);
}

#[test]
fn random_scenes() {
    let mut regions = [0usize; 3];
    for seed in 0..60u64 {
        let polygons = 2 + (seed % 5) as usize;
        let scene = generate::random_scene(seed, polygons, 6);
        let t = check_scene(
            &scene,
            &format!("random_scene({seed}, {polygons}, 6)"),
            seed,
            80,
        );
        regions[0] += t.umbra;
        regions[1] += t.antipenumbra;
        regions[2] += t.antiumbra;
    }
    assert!(regions.iter().all(|&r| r > 20), "{regions:?}");
}

#[test]
fn blocked_scenes_are_all_umbra() {
    // (e) on scenes without stabbing lines, generated and hand-made.
    let mut found = 0;
    for seed in 0..200u64 {
        let scene = generate::random_scene(seed, 6, 5);
        if stab(&scene).is_some() {
            continue;
        }
        found += 1;
        let t = check_scene(&scene, &format!("random_scene({seed}, 6, 5)"), seed, 20);
        assert_eq!(t.umbra, t.views);
        if found == 5 {
            break;
        }
    }
    let shifted = generate::doorways_parallel(2, 3.0);
    assert!(stab(&shifted).is_none());
    let t = check_scene(&shifted, "doorways_parallel(2, 3)", 7, 40);
    assert_eq!(t.umbra, t.views);
    assert!(found > 0, "no blocked random scene found");
}

#[test]
fn grazing_views_on_the_doorways() {
    // Points exactly on clipping planes of the axis-aligned doorways: no panic,
    // the closed view (a segment or point of the light) or the full light.
    let scene = generate::doorways_parallel(1, 0.0);
    // The light is the door x = 0, y ∈ [0, 1], z ∈ [0, 2]; the hole the same at
    // x = 1. From (2, 2, 1) the plane through the hole edge y = 1 meets x = 0
    // at y = 0 (the cone spans y ∈ [−2, 0] there): only the light's side y = 0
    // is seen.
    let v = view_from(&scene, [2.0, 2.0, 1.0]).unwrap();
    assert_eq!(v.region, Region::Antipenumbra, "{v:?}");
    assert_eq!(v.fraction, 0.0);
    assert_eq!(v.visible.len(), 2);
    for p in &v.visible {
        assert_eq!(p[1], 0.0);
        assert_eq!(p[0], 0.0);
    }
    // At y = 1 (the plane of the hole edge and the light edge y = 1): all.
    let v = view_from(&scene, [2.0, 1.0, 1.0]).unwrap();
    assert_eq!(v.region, Region::Antiumbra);
    // From (2, 2, 4) the cone spans y ∈ [−2, 0] and z ∈ [−4, 0] at x = 0: only
    // the light's corner (0, 0, 0); a hair further, nothing.
    let v = view_from(&scene, [2.0, 2.0, 4.0]).unwrap();
    assert_eq!(v.region, Region::Antipenumbra, "{v:?}");
    assert_eq!(v.visible, vec![[0.0, 0.0, 0.0]]);
    let v = view_from(&scene, [2.0, 2.0 + 1e-12, 4.0]).unwrap();
    assert_eq!(v.region, Region::Umbra);
}

/// An independent exact oracle for the region: big-integer normals
/// `n_e = (a − X) × (b − X)` of every generator plane; the cone of visible
/// directions `{d : n_e · d ≥ 0 for all e}` is pointed, so it is not `{0}` iff
/// one of its extreme rays, `±(n_i × n_j)` for some pair of planes, satisfies
/// every constraint. `O(n³)` per point.
fn oracle_region(scene: &Scene, x: [f64; 3]) -> Region {
    let m = scene.polygon_count();
    if (0..m).any(|p| scene.plane_side(p, x) != Sign::Positive) {
        return Region::Umbra;
    }
    let values: Vec<f64> = scene
        .polygons()
        .iter()
        .flatten()
        .flatten()
        .copied()
        .chain(x)
        .filter(|&v| v != 0.0)
        .collect();
    let e0 = values.iter().map(|&v| decompose(v).1).min().unwrap_or(0);
    let int = |v: f64| -> BigInt {
        let (mm, e) = decompose(v);
        BigInt::from(mm) << ((e - e0) as usize)
    };
    let xi = x.map(int);
    let rel = |p: [f64; 3]| -> [BigInt; 3] { std::array::from_fn(|i| int(p[i]) - &xi[i]) };
    let cross = |a: &[BigInt; 3], b: &[BigInt; 3]| -> [BigInt; 3] {
        [
            &a[1] * &b[2] - &a[2] * &b[1],
            &a[2] * &b[0] - &a[0] * &b[2],
            &a[0] * &b[1] - &a[1] * &b[0],
        ]
    };
    let dot = |a: &[BigInt; 3], b: &[BigInt; 3]| -> BigInt {
        &a[0] * &b[0] + &a[1] * &b[1] + &a[2] * &b[2]
    };
    let zero = BigInt::from(0);
    let normals: Vec<[BigInt; 3]> = scene
        .edges()
        .iter()
        .map(|e| cross(&rel(e.from), &rel(e.to)))
        .collect();
    let holes: Vec<usize> = scene
        .edges()
        .iter()
        .filter(|e| e.polygon > 0)
        .map(|e| e.id)
        .collect();
    let all = scene.polygons()[0]
        .iter()
        .all(|&v| holes.iter().all(|&e| dot(&normals[e], &rel(v)) >= zero));
    if all {
        return Region::Antiumbra;
    }
    let n = normals.len();
    for i in 0..n {
        for j in i + 1..n {
            let c = cross(&normals[i], &normals[j]);
            if c.iter().all(|v| *v == zero) {
                continue;
            }
            for d in [c.clone(), c.map(|v| -v)] {
                if normals.iter().all(|ne| dot(ne, &d) >= zero) {
                    return Region::Antipenumbra;
                }
            }
        }
    }
    Region::Umbra
}

#[test]
fn regions_agree_with_a_brute_force_oracle_near_the_umbra_boundary() {
    let mut scenes = vec![
        ("teller_fig16".to_string(), generate::teller_fig16()),
        (
            "doorways_parallel(2, 0.25)".to_string(),
            generate::doorways_parallel(2, 0.25),
        ),
        (
            "doorways_perpendicular(1)".to_string(),
            generate::doorways_perpendicular(1.0),
        ),
    ];
    for seed in [1u64, 3, 6, 11, 13] {
        scenes.push((
            format!("random_scene({seed}, 4, 5)"),
            generate::random_scene(seed, 4, 5),
        ));
    }
    let mut counts = [0usize; 3];
    let mut rng = SplitMix64::new(99);
    for (name, scene) in &scenes {
        let lines = antipenumbra::compute(scene).extremal_lines;
        let mut points = Vec::new();
        for l in lines.iter().take(40) {
            let [a, b] = l.through;
            for t in [0.25, 1.0] {
                let x = add(b, scale(t, sub(b, a)));
                points.push(x);
                // Nudged by a few units in the last place, and a little more.
                for nudge in [1e-15, 1e-9] {
                    let r: [f64; 3] = std::array::from_fn(|_| rng.uniform(-1.0, 1.0));
                    points.push(add(x, scale(nudge * scene.scale(), r)));
                }
            }
        }
        for (i, &x) in points.iter().enumerate() {
            if !beyond(scene, x) {
                continue;
            }
            let v = view_from(scene, x).unwrap();
            let expected = oracle_region(scene, x);
            assert_eq!(v.region, expected, "{name}: point {i} {x:?}: {v:?}");
            counts[match expected {
                Region::Umbra => 0,
                Region::Antipenumbra => 1,
                Region::Antiumbra => 2,
            }] += 1;
        }
    }
    // Both sides of the boundary are exercised.
    assert!(counts[0] > 20 && counts[1] > 20, "{counts:?}");
}

#[test]
fn grid_points_on_degenerate_doorways_agree_with_the_oracle() {
    // Axis-aligned doors and observers on a grid of quarter units: many
    // observers lie exactly on clipping planes, so views graze, corners
    // coincide and planes coincide; every decision must still be exact.
    let mut grazing = 0;
    let mut counts = [0usize; 3];
    for scene in [
        generate::doorways_parallel(1, 0.0),
        generate::doorways_parallel(2, 0.5),
        generate::doorways_perpendicular(0.0),
    ] {
        let au = antiumbra(&scene);
        let m = scene.polygon_count();
        let (o, n) = scene.plane(m - 1);
        for a in 1..=4 {
            for b in -8..=12 {
                for c in -4..=12 {
                    // Along the last door's normal by a/2, across it by
                    // quarter units.
                    let along = 0.5 * a as f64;
                    let across = [0.25 * b as f64, 0.5 * c as f64];
                    let x = if n[0].abs() > 0.5 {
                        [o[0] + along * n[0].signum(), across[0], across[1]]
                    } else {
                        [across[0], o[1] + along * n[1].signum(), across[1]]
                    };
                    let v = view_from(&scene, x).unwrap();
                    assert_eq!(v.region, oracle_region(&scene, x), "{x:?}: {v:?}");
                    assert_eq!(v.region == Region::Antiumbra, au.contains(x), "{x:?}");
                    if v.region == Region::Antipenumbra && v.visible.len() < 3 {
                        grazing += 1;
                    }
                    counts[match v.region {
                        Region::Umbra => 0,
                        Region::Antipenumbra => 1,
                        Region::Antiumbra => 2,
                    }] += 1;
                }
            }
        }
    }
    assert!(grazing > 10, "{grazing} grazing views");
    assert!(counts.iter().all(|&c| c > 10), "{counts:?}");
}
