//! Cell-to-region visibility on a generated building (`cells::building`,
//! 300 rooms, 2 floors, seed 1): 100 queries, each a box of side up to 2
//! around a random point of a random cell in the exact PVS of a random
//! source cell, answered with `Prune::None` (walks from the sources only)
//! and `Prune::Might` (first the exact PVS of the target cells); in the same
//! run, as the baseline, the exact cell-to-cell PVS of the same source
//! cells (`exact_pvs_of`, `might` pruning).
//!
//! Run with `cargo bench --bench region -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;

use antipenumbra::cells::building::{self, BuildingOptions};
use antipenumbra::cells::pvs::{exact_pvs, exact_pvs_of, Prune, PvsMethod, PvsOptions};
use antipenumbra::cells::region::{region_visibility, Aabb, RegionOptions, RegionQuery};
use antipenumbra::generate::SplitMix64;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

fn region(c: &mut Criterion) {
    let rooms = 300;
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
    let pvs = exact_pvs(&b.model, &exact);
    let mut rng = SplitMix64::new(42);
    let mut queries = Vec::new();
    while queries.len() < 100 {
        let from = rng.range_inclusive(0, b.model.cells - 1);
        let v = &pvs.visible[from];
        let cell = v[rng.range_inclusive(0, v.len() - 1)];
        if cell == from {
            continue;
        }
        let [lo, hi] = b.boxes[cell];
        let p: [f64; 3] = std::array::from_fn(|k| rng.uniform(lo[k], hi[k]));
        let min = std::array::from_fn(|k| (p[k] - rng.uniform(0.1, 1.0)).max(lo[k]));
        let max = std::array::from_fn(|k| (p[k] + rng.uniform(0.1, 1.0)).min(hi[k]));
        queries.push(RegionQuery {
            from,
            from_box: None,
            cell,
            region: Aabb::new(min, max),
        });
    }
    let mut sources: Vec<usize> = queries.iter().map(|q| q.from).collect();
    sources.sort_unstable();
    sources.dedup();
    let visible = region_visibility(&b.model, &queries, &RegionOptions::default())
        .expect("valid queries")
        .answers
        .iter()
        .filter(|a| a.visible)
        .count();
    eprintln!(
        "region bench: {} queries, {visible} visible, {} distinct sources",
        queries.len(),
        sources.len()
    );
    let mut g = c.benchmark_group("region");
    g.sample_size(10);
    for (name, prune) in [("none", Prune::None), ("might", Prune::Might)] {
        let opts = RegionOptions {
            threads: None,
            prune,
            ..RegionOptions::default()
        };
        g.bench_with_input(BenchmarkId::new(name, rooms), &queries, |bch, qs| {
            bch.iter(|| black_box(region_visibility(&b.model, qs, &opts).expect("valid")))
        });
    }
    g.bench_with_input(
        BenchmarkId::new("cell_pvs_of_sources", rooms),
        &sources,
        |bch, s| bch.iter(|| black_box(exact_pvs_of(&b.model, &exact, s))),
    );
    g.finish();
}

criterion_group!(benches, region);
criterion_main!(benches);
