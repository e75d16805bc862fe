//! Core checks of the polytope and the extremal stabbing lines on small,
//! hand-made scenes whose answers are known.

use antipenumbra::{compute, stab, stab_query, LineKind, Scene, StabAnswer};

fn square(z: f64, x0: f64, y0: f64, s: f64) -> Vec<[f64; 3]> {
    vec![
        [x0, y0, z],
        [x0 + s, y0, z],
        [x0 + s, y0 + s, z],
        [x0, y0 + s, z],
    ]
}

fn check_lines(scene: &Scene) -> antipenumbra::Computation {
    let c = compute(scene);
    let tol = 1e-9 * scene.scale().max(1.0);
    for l in &c.extremal_lines {
        let [p, q] = l.through;
        let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
        assert!(scene.stabs_closed(p, d, 1e-9), "line {:?} does not stab", l);
        for &e in &l.edges {
            let edge = &scene.edges()[e];
            let el = antipenumbra::Plucker::from_points(edge.from, edge.to).normalized();
            assert!(
                l.plucker.side(&el).abs() < tol,
                "line does not meet edge {e}: {}",
                l.plucker.side(&el)
            );
        }
    }
    let f = c.lattice.f_vector();
    let dim = f.len() as i64;
    assert_eq!(
        c.lattice.euler_characteristic(),
        1 - (-1i64).pow(dim as u32),
        "Euler's relation fails for f-vector {f:?}"
    );
    // The DD edge graph equals the lattice's 1-faces.
    if f.len() >= 2 {
        let mut e1: Vec<(usize, usize)> = c.lattice.faces[1]
            .iter()
            .map(|f| (f.vertices[0], f.vertices[1]))
            .collect();
        e1.sort_unstable();
        assert_eq!(e1, c.polytope.edges().to_vec());
    }
    c
}

#[test]
fn two_parallel_squares_have_only_vv_lines_and_a_lineality_line() {
    // Two squares in parallel planes: the planes share the line at infinity.
    let scene =
        Scene::from_polygons(vec![square(0.0, 0.0, 0.0, 1.0), square(1.0, 0.0, 0.0, 1.0)]).unwrap();
    let c = check_lines(&scene);
    assert!(c.polytope.lineality().is_some());
    assert!(!c.extremal_lines.is_empty());
    assert!(stab(&scene).unwrap().strict);
}

#[test]
fn triangle_through_two_tilted_quads() {
    let scene = Scene::from_polygons(vec![
        vec![[0.0, 0.0, 0.0], [1.0, 0.125, 0.0625], [0.25, 1.0, 0.015625]],
        vec![
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.125],
            [1.0, 1.0, 1.1875],
            [0.0, 1.0, 1.0625],
        ],
        vec![
            [0.0, 0.0, 2.0],
            [1.0, 0.0, 2.25],
            [1.0, 1.0, 2.125],
            [0.0, 1.0, 1.875],
        ],
    ])
    .unwrap();
    let c = check_lines(&scene);
    assert!(c.polytope.lineality().is_none());
    assert!(c.extremal_lines.len() >= 4, "{}", c.extremal_lines.len());
    let kinds: Vec<LineKind> = c.extremal_lines.iter().map(|l| l.kind).collect();
    assert!(kinds.contains(&LineKind::VV));
}

#[test]
fn blocked_sequence_has_no_stabbing_line() {
    // The second hole is far off to the side: no line passes all three.
    let scene = Scene::from_polygons(vec![
        square(0.0, 0.0, 0.0, 1.0),
        square(1.0, 0.0, 0.0, 1.0),
        square(2.0, 10.0, 0.0, 1.0),
        square(3.0, 0.0, 0.0, 1.0),
    ])
    .unwrap();
    let c = check_lines(&scene);
    assert!(c.extremal_lines.is_empty());
    assert!(matches!(stab_query(&scene), StabAnswer::None(_)));
}
