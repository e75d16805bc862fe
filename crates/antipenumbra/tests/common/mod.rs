//! Helpers shared by the integration tests (`mod common;` in each test file).
//! Not every test file uses every helper.
#![allow(dead_code)]

use antipenumbra::cells::{Model, Portal};
use antipenumbra::Scene;

pub mod sight;

/// `a − b`.
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + b`.
pub fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `s·a`.
pub fn mul(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `a · b`.
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a × b`.
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `|a|`.
pub fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// `a / |a|` (componentwise division).
pub fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    a.map(|c| c / n)
}

/// The scene `examples/<name>` of the repository.
pub fn example(name: &str) -> Scene {
    let path = format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"));
    Scene::from_json(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The first `cells` cells of `m` in breadth-first order from `start` and
/// the portals among them, renumbered: a small real sub-model.
pub fn sub_model(m: &Model, start: usize, cells: usize) -> Model {
    let mut index = vec![usize::MAX; m.cells];
    let mut order = vec![start];
    index[start] = 0;
    let mut i = 0;
    while i < order.len() && order.len() < cells {
        for &(_, o) in m.neighbors(order[i]) {
            if index[o] == usize::MAX && order.len() < cells {
                index[o] = order.len();
                order.push(o);
            }
        }
        i += 1;
    }
    let portals = m
        .portals
        .iter()
        .filter(|p| p.cells.iter().all(|&c| index[c] != usize::MAX))
        .map(|p| Portal::new([index[p.cells[0]], index[p.cells[1]]], p.polygon.clone()))
        .collect();
    Model::new(order.len(), portals, None).unwrap()
}

/// The text of a shipped Quake portal file (`shared/data/librequake`), if
/// it can be found.
pub fn data_file(name: &str) -> Option<String> {
    let dir = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/librequake"
    );
    [
        format!("{dir}/{name}"),
        format!("/work/shared/data/librequake/{name}"),
    ]
    .iter()
    .find_map(|p| std::fs::read_to_string(p).ok())
}

/// `poly` or its reverse, whichever has the normal `(p0 − p1) × (p2 − p1)`
/// pointing along `dir` (a portal's winding, normal into the second cell).
pub fn orient_toward(poly: Vec<[f64; 3]>, dir: [f64; 3]) -> Vec<[f64; 3]> {
    let (a, b, q) = (poly[0], poly[1], poly[2]);
    let u = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let v = [q[0] - b[0], q[1] - b[1], q[2] - b[2]];
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    if n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2] > 0.0 {
        poly
    } else {
        poly.into_iter().rev().collect()
    }
}
