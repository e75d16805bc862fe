//! Times the phases of `compute` on the benchmark scenes, for profiling
//! (`valgrind --tool=callgrind target/release/examples/profile_compute 15 200`).
//!
//! Usage: `profile_compute N|doorsW [REPEATS] [PHASES]` (`doorsW`: the
//! doorways in `W` parallel walls, shift 0.75), where `PHASES` is a subset of
//! `p` (polytope), `l` (extremal lines), `f` (face lattice), `s` (swaths), `F` (the
//! reference face lattice instead of the fast one), `x` (vertex statistics
//! only), `c` (the whole `compute`, with the loops, timed as one), `C` (the
//! same, then its f-vector, which builds the rest of the face lattice),
//! default `plfs`.

use std::hint::black_box;
use std::time::Instant;

use antipenumbra::{extremal_lines, generate, swath, Polytope};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).cloned().unwrap_or_else(|| "15".into());
    // `doorsW` for `generate::doorways_parallel(W, 0.75)`, a number for the
    // benchmark scene with that many edges
    let door: Option<usize> = which.strip_prefix("doors").and_then(|w| w.parse().ok());
    let n: usize = which.parse().unwrap_or(0);
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let phases = args.get(3).cloned().unwrap_or_else(|| "plfs".into());
    let scene = match door {
        Some(w) => generate::doorways_parallel(w, 0.75),
        None => generate::scene_with_edges(n as u64, n),
    };
    if phases.contains('x') {
        let p = Polytope::new(&scene);
        let mut deg = vec![0usize; p.vertices().len()];
        for &(a, b) in p.edges() {
            deg[a] += 1;
            deg[b] += 1;
        }
        let mut th = std::collections::BTreeMap::new();
        let mut dh = std::collections::BTreeMap::new();
        for (v, d) in p.vertices().iter().zip(&deg) {
            *th.entry(v.tight.len()).or_insert(0) += 1;
            *dh.entry(*d).or_insert(0) += 1;
        }
        println!("tight sizes {th:?}\ndegrees {dh:?}");
        return;
    }
    if phases.contains('c') || phases.contains('C') {
        let s = Instant::now();
        for _ in 0..reps {
            let c = antipenumbra::compute(black_box(&scene));
            if phases.contains('C') {
                // the whole face lattice too (built when first asked for)
                black_box(c.lattice.f_vector());
            }
            black_box(c);
        }
        println!(
            "{which}: compute {:.1} us",
            s.elapsed().as_secs_f64() / reps as f64 * 1e6
        );
        return;
    }
    let mut t = [0f64; 4];
    for _ in 0..reps {
        let s = Instant::now();
        let p = Polytope::new(&scene);
        t[0] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        let lines = if phases.contains('l') || phases.contains('s') {
            extremal_lines(&scene, &p)
        } else {
            Vec::new()
        };
        t[1] += s.elapsed().as_secs_f64();
        if phases.contains('f') || phases.contains('s') {
            let s = Instant::now();
            let lat = if phases.contains('F') {
                p.face_lattice_full()
            } else {
                p.face_lattice()
            };
            t[2] += s.elapsed().as_secs_f64();
            if phases.contains('s') {
                let s = Instant::now();
                black_box(swath::swaths(&scene, &p, &lat, &lines));
                t[3] += s.elapsed().as_secs_f64();
            }
            black_box(&lat);
        }
        black_box(&lines);
    }
    let r = reps as f64;
    println!(
        "{which}: polytope {:.1} us, lines {:.1} us, lattice {:.1} us, swaths {:.1} us",
        t[0] / r * 1e6,
        t[1] / r * 1e6,
        t[2] / r * 1e6,
        t[3] / r * 1e6
    );
}
