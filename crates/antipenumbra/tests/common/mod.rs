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
