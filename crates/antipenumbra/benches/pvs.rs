//! The exact PVS against the conservative baseline on generated buildings
//! (`cells::building`, 2 floors, seed 1) of 100 and 300 rooms: `pvs/exact/N`
//! and `pvs/baseline/N` in the same run. Larger models (1,000 and 10,000
//! rooms, the portal files) are timed with single CLI runs; see
//! BENCHMARKS.md.
//!
//! Run with `cargo bench --bench pvs -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;

use antipenumbra::cells::building::{self, BuildingOptions};
use antipenumbra::cells::pvs::{baseline_pvs, exact_pvs, PvsMethod, PvsOptions};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

fn pvs(c: &mut Criterion) {
    let mut g = c.benchmark_group("pvs");
    g.sample_size(10);
    for rooms in [100usize, 300] {
        let b = building::generate(&BuildingOptions {
            rooms,
            floors: 2,
            seed: 1,
        })
        .expect("valid options");
        let exact = PvsOptions {
            method: PvsMethod::Exact,
            ..PvsOptions::default()
        };
        g.bench_with_input(BenchmarkId::new("exact", rooms), &b.model, |bch, m| {
            bch.iter(|| black_box(exact_pvs(m, &exact)))
        });
        g.bench_with_input(BenchmarkId::new("baseline", rooms), &b.model, |bch, m| {
            bch.iter(|| black_box(baseline_pvs(m, &PvsOptions::default())))
        });
    }
    g.finish();
}

criterion_group!(benches, pvs);
criterion_main!(benches);
