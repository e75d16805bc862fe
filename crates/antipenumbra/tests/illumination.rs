//! Exact irradiance (Lambert's formula on the exact visible polygon) against
//! independent numerical integration, on random scenes.
//!
//! * (a) against fine quadrature of `cos θ_x cos θ_y / r²` over the visible
//!   polygon (fan triangles, each split into 12² sub-triangles with the
//!   degree-5 seven-point rule): relative error below `1e-9`;
//! * (b) against quadrature over the *whole* light with the exact visibility
//!   of each quadrature point ([`exact_stabs`] from the light point to the
//!   receiver point), independent of the view: within 2% of the unoccluded
//!   irradiance (the step at the visible polygon's edge limits quadrature);
//! * (c) `0` exactly in the umbra, the unoccluded value (bit for bit) in the
//!   antiumbra, and the unoccluded value agrees with quadrature over the light;
//! * (d) continuity: bisecting a segment between points of different regions,
//!   or of different aspects, down to `2⁻⁴⁵` of its length, the irradiance on
//!   the two sides agrees within `1e-7` of the unoccluded value (it tends to
//!   `0` at the umbra and to the unoccluded value at the antiumbra);
//! * (e) a receiver tilted so that its horizon cuts the light: quadrature with
//!   the integrand clamped at the horizon;
//! * (f) degenerate input (axis-aligned doorways in parallel and in
//!   perpendicular walls) against the same quadrature as (a).

use antipenumbra::antiumbra::antiumbra;
use antipenumbra::generate::{self, SplitMix64};
use antipenumbra::illumination::{
    irradiance, polygon_irradiance, unoccluded_irradiance, IlluminationError,
};
use antipenumbra::stabbing::exact_stabs;
use antipenumbra::view::{view_from, Region, ViewError};
use antipenumbra::Scene;

mod common;
use common::{cross, dot, norm, sub, unit};

fn lerp(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    std::array::from_fn(|i| a[i] + t * (b[i] - a[i]))
}

/// The light's unit normal pointing forward (towards the holes).
fn light_normal(scene: &Scene) -> [f64; 3] {
    scene.plane(0).1
}

/// Quadrature of `∫ w(y) cos θ_x cos θ_y / r² dA(y)` over the convex polygon,
/// with `cos θ_x` clamped at 0 (the receiver's horizon): fan triangles, each
/// split into `k²` similar sub-triangles, seven-point degree-5 rule on each.
fn quadrature(
    x: [f64; 3],
    n: [f64; 3],
    light_n: [f64; 3],
    poly: &[[f64; 3]],
    k: usize,
    weight: &dyn Fn([f64; 3]) -> f64,
) -> f64 {
    // Dunavant's degree-5 rule: (barycentric, weight).
    let a1 = 0.059_715_871_789_770;
    let b1 = 0.470_142_064_105_115;
    let a2 = 0.797_426_985_353_087;
    let b2 = 0.101_286_507_323_456;
    let w0 = 0.225;
    let w1 = 0.132_394_152_788_506;
    let w2 = 0.125_939_180_544_827;
    let rule: [([f64; 3], f64); 7] = [
        ([1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0], w0),
        ([a1, b1, b1], w1),
        ([b1, a1, b1], w1),
        ([b1, b1, a1], w1),
        ([a2, b2, b2], w2),
        ([b2, a2, b2], w2),
        ([b2, b2, a2], w2),
    ];
    let f = |y: [f64; 3]| -> f64 {
        let r = sub(y, x);
        let d2 = dot(r, r);
        let cx = (dot(n, r) / d2.sqrt()).max(0.0);
        let cy = (-dot(light_n, r) / d2.sqrt()).max(0.0);
        weight(y) * cx * cy / d2
    };
    let mut total = 0.0;
    for i in 1..poly.len().saturating_sub(1) {
        let (p0, p1, p2) = (poly[0], poly[i], poly[i + 1]);
        let area = 0.5 * norm(cross(sub(p1, p0), sub(p2, p0)));
        let sub_area = area / (k * k) as f64;
        // Sub-triangle vertices on the grid point(i, j) = p0 + i/k (p1-p0) + j/k (p2-p0).
        let at = |i: usize, j: usize| -> [f64; 3] {
            let (s, t) = (i as f64 / k as f64, j as f64 / k as f64);
            std::array::from_fn(|c| p0[c] + s * (p1[c] - p0[c]) + t * (p2[c] - p0[c]))
        };
        for i in 0..k {
            for j in 0..k - i {
                let mut tris = vec![[at(i, j), at(i + 1, j), at(i, j + 1)]];
                if i + j + 1 < k {
                    tris.push([at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
                }
                for [a, b, c] in tris {
                    for (bc, w) in rule {
                        let y = std::array::from_fn(|m| bc[0] * a[m] + bc[1] * b[m] + bc[2] * c[m]);
                        total += w * sub_area * f(y);
                    }
                }
            }
        }
    }
    total
}

/// Observers: points beyond the last hole near the swaths' sample lines (the
/// antipenumbra's boundary and its internal surfaces), nudged at random, and
/// points further out.
fn observers(scene: &Scene, rng: &mut SplitMix64, count: usize) -> Vec<[f64; 3]> {
    let comp = antipenumbra::compute(scene);
    let m = scene.polygon_count();
    let lines: Vec<[[f64; 3]; 2]> = comp
        .swaths
        .iter()
        .flat_map(|s| s.samples.iter().copied())
        .chain(comp.extremal_lines.iter().map(|l| l.through))
        .collect();
    let mut out = Vec::new();
    if lines.is_empty() {
        return out;
    }
    let s = scene.scale();
    let mut tries = 0;
    while out.len() < count && tries < 50 * count {
        tries += 1;
        let [a, b] = lines[(rng.next_u64() % lines.len() as u64) as usize];
        let t = rng.uniform(1.05, 2.5);
        let j = rng.uniform(0.0, 0.08) * s;
        let p0 = lerp(a, b, t);
        let p: [f64; 3] = std::array::from_fn(|i| p0[i] + j * rng.uniform(-1.0, 1.0));
        if scene.plane_side(m - 1, p) == antipenumbra::kernel::predicates::Sign::Positive {
            out.push(p);
        }
    }
    out
}

/// A receiver normal facing the light with every light vertex strictly in
/// front of it: the direction to the light's centroid, tilted at random.
fn facing_normal(scene: &Scene, x: [f64; 3], rng: &mut SplitMix64) -> Option<[f64; 3]> {
    let light = scene.oriented_vertices(0);
    let k = light.len() as f64;
    let c: [f64; 3] = std::array::from_fn(|j| light.iter().map(|v| v[j]).sum::<f64>() / k);
    let d = sub(c, x);
    let dn = norm(d);
    let n: [f64; 3] = std::array::from_fn(|i| d[i] / dn + rng.uniform(-0.3, 0.3));
    light
        .iter()
        .all(|&v| dot(n, sub(v, x)) > 1e-3 * norm(n) * norm(sub(v, x)))
        .then_some(n)
}

#[test]
fn lambert_agrees_with_quadrature_over_the_visible_polygon() {
    let mut rng = SplitMix64::new(0x11u64);
    let (mut partial, mut checked) = (0, 0);
    for seed in 0..24u64 {
        let scene = generate::random_scene(seed, 2 + (seed % 4) as usize, 6);
        let ln = light_normal(&scene);
        for x in observers(&scene, &mut rng, 12) {
            let Some(n) = facing_normal(&scene, x, &mut rng) else {
                continue;
            };
            let e = irradiance(&scene, x, n, 1.0).unwrap();
            let unocc = unoccluded_irradiance(&scene, x, n, 1.0).unwrap();
            let q = quadrature(x, unit(n), ln, &e.view.visible, 12, &|_| 1.0);
            assert!(
                (e.value - q).abs() <= 1e-9 * unocc,
                "seed {seed}, x {x:?}: Lambert {} vs quadrature {q} (unoccluded {unocc})",
                e.value
            );
            assert!(e.value >= 0.0 && e.value <= unocc * (1.0 + 1e-12));
            if e.view.region == Region::Antipenumbra && e.view.fraction > 0.0 {
                partial += 1;
            }
            // The radiance scales it.
            let e3 = irradiance(&scene, x, n, 3.0).unwrap().value;
            assert!((e3 - 3.0 * e.value).abs() <= 1e-12 * e3.abs().max(1e-300));
            checked += 1;
        }
    }
    assert!(
        checked > 150 && partial > 80,
        "checked {checked}, partial views {partial}"
    );
}

#[test]
fn lambert_agrees_with_quadrature_of_exact_visibility_over_the_light() {
    let mut rng = SplitMix64::new(0x22u64);
    let mut checked = 0;
    for seed in 0..10u64 {
        let scene = generate::random_scene(100 + seed, 3 + (seed % 2) as usize, 5);
        let ln = light_normal(&scene);
        let light = scene.oriented_vertices(0);
        for x in observers(&scene, &mut rng, 3) {
            let Some(n) = facing_normal(&scene, x, &mut rng) else {
                continue;
            };
            let e = irradiance(&scene, x, n, 1.0).unwrap().value;
            let unocc = unoccluded_irradiance(&scene, x, n, 1.0).unwrap();
            let seen = |y: [f64; 3]| -> f64 {
                if exact_stabs(&scene, y, x).is_some() {
                    1.0
                } else {
                    0.0
                }
            };
            let q = quadrature(x, unit(n), ln, &light, 40, &seen);
            assert!(
                (e - q).abs() <= 0.02 * unocc,
                "seed {seed}, x {x:?}: Lambert {e} vs visibility quadrature {q} (unoccluded {unocc})"
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked}");
}

#[test]
fn umbra_is_zero_and_antiumbra_is_unoccluded() {
    let mut rng = SplitMix64::new(0x33u64);
    let (mut umbra, mut anti) = (0, 0);
    for seed in 0..30u64 {
        let scene = if seed % 2 == 0 {
            generate::random_scene(200 + seed, 2 + (seed % 3) as usize, 5)
        } else {
            generate::scene_with_edges(seed, 12 + seed as usize)
        };
        let ln = light_normal(&scene);
        let light = scene.oriented_vertices(0);
        let mut xs = observers(&scene, &mut rng, 10);
        // Points inside the antiumbra, clipped to a slab beyond the last hole.
        let clipped = antiumbra(&scene).clipped(2.0 * scene.scale());
        if !clipped.is_empty() {
            for _ in 0..5 {
                let w: Vec<f64> = clipped.vertices.iter().map(|_| rng.next_f64()).collect();
                let total: f64 = w.iter().sum();
                let p: [f64; 3] = std::array::from_fn(|i| {
                    clipped
                        .vertices
                        .iter()
                        .zip(&w)
                        .map(|(v, wi)| v[i] * wi)
                        .sum::<f64>()
                        / total
                });
                xs.push(p);
            }
        }
        for x in xs {
            let Some(n) = facing_normal(&scene, x, &mut rng) else {
                continue;
            };
            let e = irradiance(&scene, x, n, 2.0).unwrap();
            let unocc = unoccluded_irradiance(&scene, x, n, 2.0).unwrap();
            match e.view.region {
                Region::Umbra => {
                    assert_eq!(e.value, 0.0);
                    umbra += 1;
                }
                Region::Antiumbra => {
                    assert_eq!(e.value, unocc, "seed {seed}, x {x:?}");
                    let q = 2.0 * quadrature(x, unit(n), ln, &light, 12, &|_| 1.0);
                    assert!((unocc - q).abs() <= 1e-9 * unocc, "{unocc} vs {q}");
                    anti += 1;
                }
                Region::Antipenumbra => {
                    assert!(e.value < unocc || e.view.fraction > 1.0 - 1e-9);
                }
            }
        }
    }
    assert!(umbra > 20 && anti > 20, "umbra {umbra}, antiumbra {anti}");
}

/// Key of a view's combinatorial state: region and aspect.
fn state(scene: &Scene, x: [f64; 3]) -> (Region, Vec<usize>) {
    let v = view_from(scene, x).unwrap();
    let mut a: Vec<usize> = v.aspect.iter().map(|a| a.edge).collect();
    a.sort_unstable();
    a.dedup();
    (v.region, a)
}

#[test]
fn irradiance_is_continuous_across_region_and_aspect_changes() {
    let mut rng = SplitMix64::new(0x44u64);
    let (mut region_changes, mut aspect_changes) = (0, 0);
    for seed in 0..16u64 {
        let scene = generate::random_scene(300 + seed, 3 + (seed % 2) as usize, 5);
        let xs = observers(&scene, &mut rng, 20);
        for pair in xs.chunks(2) {
            let [a, b] = [pair[0], *pair.get(1).unwrap_or(&pair[0])];
            let Some(n) = facing_normal(&scene, a, &mut rng) else {
                continue;
            };
            // The segment must stay beyond the last hole (its ends are, and
            // the region is convex) and keep the light in front of the receiver.
            let (sa, sb) = (state(&scene, a), state(&scene, b));
            if sa == sb {
                continue;
            }
            let (mut lo, mut hi) = (a, b);
            for _ in 0..45 {
                let m = lerp(lo, hi, 0.5);
                if state(&scene, m) == sa {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            let el = irradiance(&scene, lo, n, 1.0).unwrap().value;
            let eh = irradiance(&scene, hi, n, 1.0).unwrap().value;
            let unocc = unoccluded_irradiance(&scene, lo, n, 1.0).unwrap();
            assert!(
                (el - eh).abs() <= 1e-7 * unocc,
                "seed {seed}: {el} vs {eh} across {:?} -> {:?}",
                state(&scene, lo),
                state(&scene, hi)
            );
            if state(&scene, lo).0 != state(&scene, hi).0 {
                region_changes += 1;
            } else {
                aspect_changes += 1;
            }
        }
    }
    assert!(
        region_changes > 10 && aspect_changes > 10,
        "region changes {region_changes}, aspect changes {aspect_changes}"
    );
}

#[test]
fn a_tilted_receiver_sees_only_what_is_above_its_horizon() {
    // A unit-square light below a big hole; the receiver at (0.5, 0.5, 1)
    // looks sideways, so its horizon plane x = 0.5 cuts the light in half.
    let scene = Scene::from_polygons(vec![
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ],
        vec![
            [-2.0, -2.0, 0.5],
            [3.0, -2.0, 0.5],
            [3.0, 3.0, 0.5],
            [-2.0, 3.0, 0.5],
        ],
    ])
    .unwrap();
    let x = [0.5, 0.5, 1.0];
    let ln = light_normal(&scene);
    for n in [[1.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.3, -0.2, -1.0]] {
        let e = irradiance(&scene, x, n, 1.0).unwrap();
        assert_eq!(e.view.region, Region::Antiumbra);
        let q = quadrature(x, unit(n), ln, &e.view.visible, 200, &|_| 1.0);
        assert!(
            (e.value - q).abs() <= 2e-4 * q.max(1e-300),
            "{n:?}: {} vs {q}",
            e.value
        );
    }
    // Facing straight up, away from the light: nothing.
    assert_eq!(
        irradiance(&scene, x, [0.0, 0.0, 1.0], 1.0).unwrap().value,
        0.0
    );
    // Polygons of the wrong winding are rejected as negative (clamped to 0).
    let mut rev = scene.oriented_vertices(0);
    rev.reverse();
    assert_eq!(polygon_irradiance(x, [0.0, 0.0, -1.0], &rev), 0.0);
}

#[test]
fn bad_arguments_are_named() {
    let scene = generate::teller_fig16();
    let x = [0.0, 0.0, 7.0];
    assert_eq!(
        irradiance(&scene, x, [0.0, 0.0, 0.0], 1.0),
        Err(IlluminationError::BadNormal)
    );
    assert_eq!(
        irradiance(&scene, x, [0.0, f64::NAN, 1.0], 1.0),
        Err(IlluminationError::BadNormal)
    );
    assert_eq!(
        irradiance(&scene, x, [0.0, 0.0, 1.0], -1.0),
        Err(IlluminationError::BadRadiance)
    );
    assert!(matches!(
        irradiance(&scene, [0.0, 0.0, 1.0], [0.0, 0.0, 1.0], 1.0),
        Err(IlluminationError::View(ViewError::NotBeyondLastHole { .. }))
    ));
    assert_eq!(
        unoccluded_irradiance(&scene, [0.0, 0.0, -1.0], [0.0, 0.0, 1.0], 1.0),
        Err(IlluminationError::NotInFrontOfLight)
    );
    let msg = IlluminationError::BadNormal.to_string();
    assert!(msg.contains("normal"), "{msg}");
}

#[test]
fn degenerate_doorways_agree_with_quadrature() {
    // Axis-aligned doorways in parallel walls (all planes share the line at
    // infinity) and in perpendicular walls: coplanar and parallel edges.
    let mut rng = SplitMix64::new(0x55u64);
    let mut checked = 0;
    let scenes = [
        generate::doorways_parallel(2, 0.25),
        generate::doorways_parallel(3, 0.5),
        generate::doorways_perpendicular(0.25),
    ];
    for (si, scene) in scenes.iter().enumerate() {
        let ln = light_normal(scene);
        for x in observers(scene, &mut rng, 15) {
            let Some(n) = facing_normal(scene, x, &mut rng) else {
                continue;
            };
            let e = irradiance(scene, x, n, 1.0).unwrap();
            let unocc = unoccluded_irradiance(scene, x, n, 1.0).unwrap();
            let q = quadrature(x, unit(n), ln, &e.view.visible, 12, &|_| 1.0);
            assert!(
                (e.value - q).abs() <= 1e-9 * unocc,
                "scene {si}, x {x:?}: Lambert {} vs quadrature {q}",
                e.value
            );
            if e.view.region == Region::Umbra {
                assert_eq!(e.value, 0.0);
            }
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked}");
}
