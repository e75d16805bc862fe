//! Receiver traces and their arrangement on the benchmark scenes of
//! `generate::scene_with_edges` (a light and three holes, `n` edges), for
//! `n = 15` and `n = 100`, on the plane `z = 8` (parallel to the holes, beyond
//! the last one at `z ≈ 4.5`):
//!
//! * `receiver/compute/n`: `compute` (polytope, lattice, extremal lines,
//!   swaths), the in-run baseline the traces are built from;
//! * `receiver/traces/n`: `receiver::traces` from a finished computation
//!   (every swath's segment or conic arc, adaptive polylines at the default
//!   tolerance);
//! * `receiver/arrangement/n`: `arrangement::arrangement` of those traces
//!   (constrained Delaunay triangulation, flood fill, exact views per face).
//!
//! Run with `cargo bench --bench receiver -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;

use antipenumbra::arrangement::arrangement;
use antipenumbra::receiver::{traces, ReceiverPlane, TraceOptions};
use antipenumbra::{compute, generate};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("receiver");
    group.sample_size(10);
    let plane = ReceiverPlane {
        point: [0.0, 0.0, 8.0],
        normal: [0.0, 0.0, 1.0],
    };
    for n in [15usize, 100] {
        let scene = generate::scene_with_edges(n as u64, n);
        let comp = compute(&scene);
        let t = traces(&scene, &comp, &plane, &TraceOptions::default()).unwrap();
        let a = arrangement(&scene, &t, None).unwrap();
        eprintln!(
            "n = {n}: {} swaths, {} traces, {} polyline points, {} faces, {} triangles",
            comp.swaths.len(),
            t.curves.len(),
            t.curves.iter().map(|c| c.points.len()).sum::<usize>(),
            a.faces.len(),
            a.triangles.len()
        );
        group.bench_function(BenchmarkId::new("compute", n), |b| {
            b.iter(|| black_box(compute(black_box(&scene))))
        });
        group.bench_function(BenchmarkId::new("traces", n), |b| {
            b.iter(|| {
                black_box(traces(
                    &scene,
                    black_box(&comp),
                    &plane,
                    &TraceOptions::default(),
                ))
            })
        });
        group.bench_function(BenchmarkId::new("arrangement", n), |b| {
            b.iter(|| black_box(arrangement(&scene, black_box(&t), None)))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
