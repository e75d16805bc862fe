//! Helpers shared by the CLI's integration tests (`mod common;` in each test
//! file). Not every test file uses every helper.
#![allow(dead_code)]

use std::process::{Command, Output, Stdio};

/// The `antipenumbra` binary under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_antipenumbra"))
}

/// Runs the binary with `args` and no standard input.
pub fn run(args: &[&str]) -> Output {
    bin()
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("cannot run the antipenumbra binary")
}

/// `a − b`.
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a × b`.
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a · b`.
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `|a|`.
pub fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
