//! The exact PVS against the conservative baseline on generated buildings
//! (`cells::building`, 2 floors, seed 1) of 100 and 300 rooms: `pvs/exact/N`
//! and `pvs/baseline/N` in the same run; and the cheap bound `might` (Quake
//! vis's base pass) against the baseline on a 1,000-room building and on the
//! shipped portal files (`pvs/might/...`, `pvs/baseline/...`; the baseline of
//! the portal files only with `PVS_BENCH_PRT_BASELINE=1`, it takes seconds to
//! minutes per run). Larger models (10,000 rooms) are timed with single CLI
//! runs; see BENCHMARKS.md.
//!
//! Run with `cargo bench --bench pvs -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;

use antipenumbra::cells::building::{self, BuildingOptions};
use antipenumbra::cells::pvs::{baseline_pvs, exact_pvs, might_pvs, PvsMethod, PvsOptions};
use antipenumbra::cells::Model;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

fn building_of(rooms: usize) -> Model {
    building::generate(&BuildingOptions {
        rooms,
        floors: 2,
        seed: 1,
    })
    .expect("valid options")
    .model
}

fn portal_file(name: &str) -> Option<Model> {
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
    .and_then(|t| Model::from_prt(&t).ok())
}

fn pvs(c: &mut Criterion) {
    let mut g = c.benchmark_group("pvs");
    g.sample_size(10);
    for rooms in [100usize, 300] {
        let m = building_of(rooms);
        let exact = PvsOptions {
            method: PvsMethod::Exact,
            ..PvsOptions::default()
        };
        g.bench_with_input(BenchmarkId::new("exact", rooms), &m, |bch, m| {
            bch.iter(|| black_box(exact_pvs(m, &exact)))
        });
        g.bench_with_input(BenchmarkId::new("baseline", rooms), &m, |bch, m| {
            bch.iter(|| black_box(baseline_pvs(m, &PvsOptions::default())))
        });
    }
    let might = PvsOptions {
        method: PvsMethod::Might,
        ..PvsOptions::default()
    };
    let mut models = vec![("1000 rooms".to_string(), building_of(1000), true)];
    let prt_baseline = std::env::var_os("PVS_BENCH_PRT_BASELINE").is_some();
    for name in ["start.prt", "lqdm13_a3.prt"] {
        if let Some(m) = portal_file(name) {
            models.push((name.to_string(), m, prt_baseline));
        }
    }
    for (name, m, with_baseline) in &models {
        g.bench_with_input(BenchmarkId::new("might", name), m, |bch, m| {
            bch.iter(|| black_box(might_pvs(m, &might)))
        });
        if *with_baseline {
            g.bench_with_input(BenchmarkId::new("baseline", name), m, |bch, m| {
                bch.iter(|| black_box(baseline_pvs(m, &PvsOptions::default())))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, pvs);
criterion_main!(benches);
