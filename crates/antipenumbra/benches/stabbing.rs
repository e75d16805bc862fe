//! Benchmarks on the scenes of `generate::scene_with_edges` (a light and three
//! holes, `n` edges in all, always with stabbing lines):
//!
//! * `compute/extremal_lines/n`: `Polytope::new` then `extremal_lines`;
//! * `compute/full/n`: `compute` (the 1- and 2-faces, the swaths and their
//!   loops; the rest of the face lattice is built only when asked for);
//! * `compute/full_with_lattice/n`: `compute`, then its f-vector (which
//!   builds the whole face lattice);
//! * `compute/lattice/n` and `compute/lattice_full/n`: the face lattice of an
//!   already built polytope, fast (`Polytope::face_lattice`) and the top-down
//!   reference (`Polytope::face_lattice_full`), as an in-run baseline;
//! * `stab/n`: the stabbing query;
//! * `brute_force/n`: the `O(n^5)` oracle `brute::extremal_lines`;
//! * `stab_doorways/...`: the stabbing query on degenerate doorway scenes where
//!   the polytope decides, against `brute::stabs`;
//!
//! for `n = 15, 39, 100, 300, 1000` (the brute force for `n ≤ 100`).
//!
//! Run with `cargo bench --bench stabbing`; the whole run stays within about
//! five minutes on the two-core reference machine. To keep it so, every case is
//! first timed once: a case whose single run takes longer than [`BUDGET`] is
//! *reported from that one run* (a line starting `single run:` on stderr) and
//! not sampled by criterion, which needs at least ten runs. Set
//! `ANTIPENUMBRA_BENCH_BUDGET_SECS` to change the budget.

use std::hint::black_box;
use std::time::{Duration, Instant};

use antipenumbra::{brute, compute, extremal_lines, generate, stab, Polytope, Scene};
use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, BenchmarkId, Criterion};

/// Edge counts of the benchmark scenes.
const SIZES: [usize; 5] = [15, 39, 100, 300, 1000];

/// Edge counts for the brute force.
const BRUTE_SIZES: [usize; 3] = [15, 39, 100];

/// Longest single run that criterion samples (see the module docs).
const BUDGET: Duration = Duration::from_secs(3);

fn budget() -> Duration {
    std::env::var("ANTIPENUMBRA_BENCH_BUDGET_SECS")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .map(Duration::from_secs_f64)
        .unwrap_or(BUDGET)
}

/// The benchmark scene with `n` edges (seed `n`).
fn scene(n: usize) -> Scene {
    generate::scene_with_edges(n as u64, n)
}

/// Samples `f` with criterion if one run (`once`) fits in the budget, otherwise
/// reports that run.
fn sample_or_report(
    group: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    id: &str,
    n: usize,
    once: Duration,
    mut f: impl FnMut(),
) {
    if once <= budget() {
        group.bench_function(BenchmarkId::new(id, n), |b| b.iter(&mut f));
    } else {
        eprintln!(
            "single run: {name}/{id}/{n}: {once:.3?} (over the {:?} sampling budget; not sampled)",
            budget()
        );
    }
}

fn bench_compute(c: &mut Criterion) {
    let mut group = c.benchmark_group("compute");
    for n in SIZES {
        let scene = scene(n);
        // One timed run of the phases of `compute`.
        let t = Instant::now();
        let polytope = Polytope::new(&scene);
        let t_polytope = t.elapsed();
        let t = Instant::now();
        black_box(extremal_lines(&scene, &polytope));
        let t_lines = t.elapsed();
        let t = Instant::now();
        black_box(polytope.face_lattice());
        let t_lattice = t.elapsed();
        let t = Instant::now();
        black_box(polytope.face_lattice_full());
        let t_lattice_full = t.elapsed();
        sample_or_report(&mut group, "compute", "lattice", n, t_lattice, || {
            black_box(polytope.face_lattice());
        });
        sample_or_report(
            &mut group,
            "compute",
            "lattice_full",
            n,
            t_lattice_full,
            || {
                black_box(polytope.face_lattice_full());
            },
        );
        drop(polytope);
        sample_or_report(
            &mut group,
            "compute",
            "extremal_lines",
            n,
            t_polytope + t_lines,
            || {
                let p = Polytope::new(&scene);
                black_box(extremal_lines(&scene, &p));
            },
        );
        sample_or_report(
            &mut group,
            "compute",
            "full",
            n,
            t_polytope + t_lines + t_lattice,
            || {
                black_box(compute(&scene));
            },
        );
        // `compute` builds the face lattice above the 2-faces only when asked:
        // this asks for it (the f-vector), as the CLI's reports do
        sample_or_report(
            &mut group,
            "compute",
            "full_with_lattice",
            n,
            t_polytope + t_lines + t_lattice,
            || {
                let c = compute(&scene);
                black_box(c.lattice.f_vector());
                black_box(c);
            },
        );
    }
    group.finish();
}

fn bench_stab(c: &mut Criterion) {
    let mut group = c.benchmark_group("stab");
    for n in SIZES {
        let scene = scene(n);
        let t = Instant::now();
        assert!(
            stab(&scene).is_some(),
            "benchmark scenes admit stabbing lines"
        );
        let once = t.elapsed();
        if once <= budget() {
            group.bench_with_input(BenchmarkId::from_parameter(n), &scene, |b, s| {
                b.iter(|| black_box(stab(s)))
            });
        } else {
            eprintln!("single run: stab/{n}: {once:.3?} (over the sampling budget; not sampled)");
        }
    }
    group.finish();
}

/// The stabbing query where the quick centroid witness fails and the polytope
/// decides: axis-aligned doorways (degenerate input, exact arithmetic busy),
/// with a stabbing line (`shift = 0.75`) and without (`shift = 1.5`), next to
/// the brute force on the same scenes.
fn bench_stab_polytope(c: &mut Criterion) {
    let mut group = c.benchmark_group("stab_doorways");
    for walls in [3usize, 6] {
        for (name, shift) in [("some", 0.75), ("none", 1.5)] {
            let scene = generate::doorways_parallel(walls, shift);
            let id = format!("{name}/walls{walls}");
            group.bench_function(BenchmarkId::new("polytope", &id), |b| {
                b.iter(|| black_box(stab(&scene)))
            });
            group.bench_function(BenchmarkId::new("brute_force", &id), |b| {
                b.iter(|| black_box(brute::stabs(&scene)))
            });
        }
    }
    group.finish();
}

fn bench_brute_force(c: &mut Criterion) {
    let mut group = c.benchmark_group("brute_force");
    for n in BRUTE_SIZES {
        let scene = scene(n);
        let t = Instant::now();
        black_box(brute::extremal_lines(&scene));
        let once = t.elapsed();
        if once <= budget() {
            group.bench_with_input(BenchmarkId::from_parameter(n), &scene, |b, s| {
                b.iter(|| black_box(brute::extremal_lines(s)))
            });
        } else {
            eprintln!(
                "single run: brute_force/{n}: {once:.3?} (over the sampling budget; not sampled)"
            );
        }
    }
    group.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_compute, bench_stab, bench_stab_polytope, bench_brute_force
}
criterion_main!(benches);
