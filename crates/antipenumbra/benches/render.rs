//! Benchmarks of exact illumination on the figure-16 scene
//! (`generate::teller_fig16`, `n = 15`) and the receiver plane `z = 6`:
//!
//! * `irradiance/view+lambert`: [`illumination::irradiance`] at 1024 points of
//!   the receiver (a 32 × 32 grid over the default extent): the exact view of
//!   the light, then Lambert's formula on it;
//! * `irradiance/view_only`: [`view_from`] at the same points (baseline: the
//!   cost of deciding what is seen);
//! * `irradiance/lambert_unoccluded`: Lambert's formula on the whole light at
//!   the same points (baseline: the cost of the formula alone);
//! * `render/256x256`: [`render::render`], all pixels, parallel over rows.
//!
//! Run with `cargo bench --bench render -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;

use antipenumbra::generate;
use antipenumbra::illumination::{irradiance, unoccluded_irradiance};
use antipenumbra::render::{self, Receiver, RenderSettings};
use antipenumbra::view::view_from;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let scene = generate::teller_fig16();
    let comp = antipenumbra::compute(&scene);
    let receiver = Receiver::new([0.0, 0.0, 6.0], [0.0, 0.0, 1.0]).unwrap();
    let extent = render::default_extent(&scene, &comp, &receiver, 1.0);
    let facing = receiver.facing(&scene);
    let points: Vec<[f64; 3]> = (0..32)
        .flat_map(|i| (0..32).map(move |j| (i, j)))
        .map(|(i, j)| {
            let u = extent.min[0] + (i as f64 + 0.5) / 32.0 * (extent.max[0] - extent.min[0]);
            let v = extent.min[1] + (j as f64 + 0.5) / 32.0 * (extent.max[1] - extent.min[1]);
            receiver.at([u, v])
        })
        .collect();
    let mut g = c.benchmark_group("irradiance");
    g.bench_function("view+lambert", |b| {
        b.iter(|| {
            for &p in &points {
                black_box(irradiance(&scene, p, facing, 1.0).unwrap().value);
            }
        })
    });
    g.bench_function("view_only", |b| {
        b.iter(|| {
            for &p in &points {
                black_box(view_from(&scene, p).unwrap().visible.len());
            }
        })
    });
    g.bench_function("lambert_unoccluded", |b| {
        b.iter(|| {
            for &p in &points {
                black_box(unoccluded_irradiance(&scene, p, facing, 1.0).unwrap());
            }
        })
    });
    g.finish();
    let settings = RenderSettings {
        receiver,
        extent,
        width: 256,
        height: 256,
        radiance: 1.0,
    };
    let mut g = c.benchmark_group("render");
    g.sample_size(10);
    g.bench_function("256x256", |b| {
        b.iter(|| {
            black_box(
                render::render(&scene, &settings, &|| {})
                    .unwrap()
                    .irradiance
                    .len(),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
