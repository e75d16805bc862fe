//! Golden dump for performance work: prints everything `compute` returns on
//! 200 fixed scenes (random generic, benchmark, doorways, the examples,
//! random axis-aligned doorways, near-copies), bit for bit (`{:?}` of an
//! `f64` round-trips): the f-vector, every lattice face, vertex, edge,
//! extremal line, swath and component. Run it before and after a change and
//! compare the outputs (`cmp`); `big` adds the n = 100 benchmark scene.
//!
//! `cargo run --release -p antipenumbra --example golden_dump > before.txt`
use antipenumbra::generate::{self, SplitMix64};
use antipenumbra::{compute, Scene};
use std::fmt::Write;

fn near_copy(seed: u64, polygons: usize, turn: f64, dz: f64) -> Option<Scene> {
    let base = generate::random_scene(seed, polygons, 3);
    let mut polys = base.polygons().to_vec();
    let i = 1 + (seed as usize) % (polys.len() - 1);
    let n = polys[i].len() as f64;
    let mut c = [0.0; 3];
    for p in &polys[i] {
        for k in 0..3 {
            c[k] += p[k] / n;
        }
    }
    let (s, co) = turn.sin_cos();
    let copy: Vec<[f64; 3]> = polys[i]
        .iter()
        .map(|p| {
            let (x, y) = (p[0] - c[0], p[1] - c[1]);
            [c[0] + co * x - s * y, c[1] + s * x + co * y, p[2] + dz]
        })
        .collect();
    polys.insert(i + 1, copy);
    Scene::from_polygons(polys).ok()
}

fn main() {
    let big = std::env::args().nth(1).map(|s| s == "big").unwrap_or(false);
    let mut scenes: Vec<(String, Scene)> = Vec::new();
    for seed in 0..110u64 {
        let polygons = 2 + (seed % 8) as usize;
        let maxv = 3 + (seed % 5) as usize;
        scenes.push((
            format!("random {seed}"),
            generate::random_scene(seed * 7919 + 3, polygons, maxv),
        ));
    }
    for n in [15usize, 20, 39, 60] {
        scenes.push((
            format!("edges {n}"),
            generate::scene_with_edges(n as u64, n),
        ));
    }
    if big {
        scenes.push(("edges 100".into(), generate::scene_with_edges(100, 100)));
    }
    for w in 1..=4 {
        for shift in [0.0, 0.25, 0.5, 0.75, 1.0, 2.0] {
            scenes.push((
                format!("doors {w} {shift}"),
                generate::doorways_parallel(w, shift),
            ));
        }
    }
    for shift in [0.0, 0.25, 0.5, 1.0, 2.0] {
        scenes.push((
            format!("perp {shift}"),
            generate::doorways_perpendicular(shift),
        ));
    }
    scenes.push(("fig16".into(), generate::teller_fig16()));
    scenes.push(("nine".into(), generate::nine_polygons()));
    for e in [
        "doorways-parallel",
        "doorways-perpendicular",
        "fig16-triangle-three-quads",
        "nine-polygons",
        "three-slits",
    ] {
        let text = std::fs::read_to_string(format!(
            "{}/../../examples/{e}.json",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap();
        scenes.push((e.into(), Scene::from_json(&text).unwrap()));
    }
    let mut rng = SplitMix64::new(0xD00B);
    for k in 0..40 {
        scenes.push((format!("rdoors {k}"), generate::random_doorways(&mut rng)));
    }
    for seed in 0..10u64 {
        if let Some(s) = near_copy(
            seed,
            3 + (seed % 3) as usize,
            1e-3 * (1 + seed) as f64,
            0.05,
        ) {
            scenes.push((format!("near {seed}"), s));
        }
    }
    let mut count = 0;
    for (name, scene) in &scenes {
        let c = compute(scene);
        let mut o = String::new();
        writeln!(o, "== {name}").unwrap();
        writeln!(
            o,
            "fvec {:?} euler {}",
            c.lattice.f_vector(),
            c.lattice.euler_characteristic()
        )
        .unwrap();
        for (d, level) in c.lattice.faces.iter().enumerate() {
            for f in level {
                writeln!(o, "F{d} {:?} {:?} {:?}", f.vertices, f.tight, f.subfaces).unwrap();
            }
        }
        writeln!(o, "verts {}", c.polytope.vertices().len()).unwrap();
        for v in c.polytope.vertices() {
            writeln!(o, "V {:?}", v).unwrap();
        }
        writeln!(o, "edges {:?}", c.polytope.edges()).unwrap();
        for l in &c.extremal_lines {
            writeln!(o, "L {:?}", l).unwrap();
        }
        for s in &c.swaths {
            writeln!(o, "S {:?}", s).unwrap();
        }
        for k in &c.components {
            writeln!(o, "C {:?}", k).unwrap();
        }
        print!("{o}");
        count += 1;
    }
    eprintln!("{count} scenes");
}
