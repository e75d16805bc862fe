//! The fast face lattice (`Polytope::face_lattice`: vertices, edges and 2-faces
//! bottom up from the edge graph) against the reference built top down through
//! every level (`Polytope::face_lattice_full`), on random generic scenes, the
//! benchmark scenes, the shipped examples and degenerate architectural scenes
//! (doorways in parallel and perpendicular walls, random axis-aligned doorways
//! with small integer coordinates); with Euler's relation and the lattice's
//! 1-faces equal to the double description's edge graph; the lazy lattice that
//! `compute` keeps counts the same f-vector before it is built and builds the
//! same lattice.

use antipenumbra::generate::{self, SplitMix64};
use antipenumbra::{Polytope, Scene};

fn check(what: &str, scene: &Scene) -> Vec<usize> {
    let p = Polytope::new(scene);
    let fast = p.face_lattice();
    let full = p.face_lattice_full();
    assert_eq!(fast.f_vector(), full.f_vector(), "{what}: f-vectors differ");
    for (j, (a, b)) in fast.faces.iter().zip(&full.faces).enumerate() {
        assert_eq!(a.len(), b.len(), "{what}: level {j} sizes differ");
        for (i, (fa, fb)) in a.iter().zip(b).enumerate() {
            assert_eq!(fa, fb, "{what}: face {i} of level {j} differs");
        }
    }
    assert_eq!(fast, full, "{what}: lattices differ");
    // the lattice `compute` keeps: counted before it is built, then built
    let lazy = p.lazy_face_lattice();
    assert_eq!(lazy.f_vector(), full.f_vector(), "{what}: lazy f-vector");
    assert_eq!(lazy.dimension(), full.dimension(), "{what}: lazy dimension");
    assert_eq!(
        lazy.euler_characteristic(),
        full.euler_characteristic(),
        "{what}: lazy Euler characteristic"
    );
    assert_eq!(*lazy.get(), full, "{what}: lazy lattice differs");
    assert_eq!(
        lazy.f_vector(),
        full.f_vector(),
        "{what}: f-vector once built"
    );
    let f = fast.f_vector();
    let chi = fast.euler_characteristic();
    let want = if f.len() % 2 == 0 { 0 } else { 2 };
    assert_eq!(chi, want, "{what}: Euler's relation fails for {f:?}");
    if f.len() >= 2 {
        let e1: Vec<(usize, usize)> = fast.faces[1]
            .iter()
            .map(|f| (f.vertices[0], f.vertices[1]))
            .collect();
        assert_eq!(e1, p.edges(), "{what}: 1-faces are not the edge graph");
    }
    f
}

#[test]
fn random_generic_scenes() {
    let mut dims = [0usize; 7];
    for seed in 0..300u64 {
        let polys = 2 + (seed % 8) as usize;
        let scene = generate::random_scene(seed ^ 0x1A77, polys, 3 + (seed % 5) as usize);
        let f = check(&format!("random scene {seed}"), &scene);
        dims[f.len()] += 1;
    }
    // most random scenes have a full-dimensional polytope
    assert!(dims[5] + dims[4] > 200, "dimensions {dims:?}");
}

#[test]
fn benchmark_and_example_scenes() {
    for n in [15, 39, 100] {
        check(
            &format!("benchmark n={n}"),
            &generate::scene_with_edges(n as u64, n),
        );
    }
    check("fig16", &generate::teller_fig16());
    check("nine polygons", &generate::nine_polygons());
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).expect("examples directory") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "json") {
            let text = std::fs::read_to_string(&path).expect("readable");
            let scene = Scene::from_json(&text).expect("valid example");
            check(&path.display().to_string(), &scene);
            n += 1;
        }
    }
    assert!(n >= 5, "only {n} examples");
}

#[test]
fn doorways() {
    for walls in 1..=6 {
        for shift in [0.0, 0.25, 0.5, 0.75, 1.0, 1.5, -0.5, -1.0] {
            check(
                &format!("doorways_parallel({walls}, {shift})"),
                &generate::doorways_parallel(walls, shift),
            );
        }
    }
    for shift in [-1.0, -0.5, 0.0, 0.5, 1.0, 2.0] {
        check(
            &format!("doorways_perpendicular({shift})"),
            &generate::doorways_perpendicular(shift),
        );
    }
}

#[test]
fn random_axis_aligned_doorways() {
    let mut rng = SplitMix64::new(0xD00D);
    let mut sizes = std::collections::BTreeMap::new();
    for k in 0..300 {
        let scene = generate::random_doorways(&mut rng);
        let f = check(&format!("random doorways {k}"), &scene);
        *sizes.entry(f.len()).or_insert(0) += 1;
    }
    eprintln!("random doorways: dimensions {sizes:?}");
    assert!(sizes.len() >= 3, "too few kinds of polytope: {sizes:?}");
}
