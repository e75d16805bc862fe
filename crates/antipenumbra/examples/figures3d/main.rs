//! Regenerates the 3D figures of the README under `docs/figures/`, after
//! Teller's Figures 9, 16-ii, 17 and 20, from the library's export model
//! ([`antipenumbra::export::Model`]) drawn by a small z-buffered rasteriser
//! (`raster.rs`, part of this example only):
//!
//! ```text
//! cargo run --release -p antipenumbra --example figures3d
//! ```
//!
//! * `fig09-nine-polygons-lines.png`: the extremal stabbing lines of the
//!   nine-polygon scene, coloured by kind (VV red, VEE dark, 4E purple,
//!   degenerate grey);
//! * `fig16-swaths.png`: the penumbral swaths of the `n = 15` scene (a
//!   triangle and three quadrilaterals), VE orange, EEE red;
//! * `fig17-seams.png`: the same swaths with the extremal lines at their ends
//!   drawn as seams;
//! * `fig20-three-slits.png`: the penumbral swaths of the three-slit scene,
//!   coloured by connected component of the antipenumbra's boundary.

mod raster;

use std::path::{Path, PathBuf};

use antipenumbra::export::{ExportOptions, Model, PartKind, MATERIALS};
use antipenumbra::{compute, Computation, Scene, SwathClass};
use raster::{add, cross, norm, sub, unit, Camera, Tri};

const SUPERSAMPLE: usize = 3;

fn load(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    Scene::from_json(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn out_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/figures");
    std::fs::create_dir_all(&dir).expect("cannot create docs/figures");
    dir
}

/// What to draw of a part, and in which colour (`None`: leave it out).
type Style<'a> = dyn Fn(&PartKind) -> Option<[f32; 4]> + 'a;

fn triangles(model: &Model, style: &Style<'_>) -> Vec<Tri> {
    let mut out = Vec::new();
    for part in &model.parts {
        let Some(color) = style(&part.kind) else {
            continue;
        };
        let emissive = matches!(part.kind, PartKind::Light);
        for t in &part.triangles {
            out.push(Tri {
                p: t.map(|i| part.positions[i as usize].map(f64::from)),
                color,
                emissive,
            });
        }
    }
    out
}

/// Thin prisms along every polygon's edges (outlines of the light and holes).
fn outlines(scene: &Scene, width: f64) -> Vec<Tri> {
    let mut out = Vec::new();
    for e in scene.edges() {
        let color = if e.polygon == 0 {
            [0.6, 0.4, 0.0, 1.0]
        } else {
            [0.1, 0.2, 0.45, 1.0]
        };
        prism(e.from, e.to, width, color, &mut out);
    }
    out
}

fn prism(a: [f64; 3], b: [f64; 3], w: f64, color: [f32; 4], out: &mut Vec<Tri>) {
    let d = sub(b, a);
    let n = norm(d);
    let d = [d[0] / n, d[1] / n, d[2] / n];
    let k = (0..3)
        .min_by(|&i, &j| d[i].abs().total_cmp(&d[j].abs()))
        .unwrap();
    let mut e = [0.0; 3];
    e[k] = 1.0;
    let u = unit(cross(d, e));
    let v = cross(d, u);
    let ring: Vec<[f64; 3]> = (0..4)
        .map(|i| {
            let t = i as f64 * std::f64::consts::FRAC_PI_2;
            let (c, s) = (0.5 * w * t.cos(), 0.5 * w * t.sin());
            [
                u[0] * c + v[0] * s,
                u[1] * c + v[1] * s,
                u[2] * c + v[2] * s,
            ]
        })
        .collect();
    for i in 0..4 {
        let j = (i + 1) % 4;
        let (p0, p1) = (add(a, ring[i]), add(a, ring[j]));
        let (q0, q1) = (add(b, ring[i]), add(b, ring[j]));
        for p in [[p0, p1, q1], [p0, q1, q0]] {
            out.push(Tri {
                p,
                color,
                emissive: false,
            });
        }
    }
}

/// A camera looking at the triangles' bounding box centre from direction
/// `dir` (from the target towards the eye), at `dist` times the box's
/// half-diagonal, with `+z` up.
fn camera(tris: &[Tri], dir: [f64; 3], dist: f64) -> Camera {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for t in tris {
        for p in &t.p {
            for j in 0..3 {
                lo[j] = lo[j].min(p[j]);
                hi[j] = hi[j].max(p[j]);
            }
        }
    }
    let c = [0, 1, 2].map(|j| 0.5 * (lo[j] + hi[j]));
    let dist = dist * 0.5 * norm(sub(hi, lo));
    let d = unit(dir);
    Camera {
        eye: [c[0] + dist * d[0], c[1] + dist * d[1], c[2] + dist * d[2]],
        target: c,
        up: [0.0, 0.0, 1.0],
    }
}

fn save(name: &str, tris: &[Tri], cam: &Camera, size: (usize, usize)) {
    let img = raster::render(tris, cam, size, SUPERSAMPLE);
    let path = out_dir().join(name);
    raster::write_png(&path, &img).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    println!(
        "wrote {} ({size} bytes, {} triangles)",
        path.display(),
        tris.len()
    );
}

fn color(i: usize) -> [f32; 4] {
    MATERIALS[i].color
}

fn polygon_style(kind: &PartKind) -> Option<[f32; 4]> {
    match kind {
        PartKind::Light => Some(color(0)),
        PartKind::Hole(_) => Some([0.55, 0.7, 0.95, 0.35]),
        _ => None,
    }
}

fn build(scene: &Scene, c: &Computation, options: &ExportOptions) -> Model {
    Model::build(scene, c, options).expect("valid export options")
}

/// Fig. 9: the extremal stabbing lines of nine polygons.
fn fig09() {
    let scene = load("nine-polygons.json");
    let c = compute(&scene);
    let options = ExportOptions {
        depth: Some(1.5),
        behind: 1.0,
        line_width: Some(0.025),
        ..ExportOptions::default()
    };
    let model = build(&scene, &c, &options);
    let mut tris = triangles(&model, &|k| match k {
        PartKind::Line { .. } => Some(MATERIALS[antipenumbra::export::material_of(*k)].color),
        k => polygon_style(k),
    });
    tris.extend(outlines(&scene, 0.02));
    let cam = camera(&tris, [1.0, -1.25, 0.5], 2.5);
    save("fig09-nine-polygons-lines.png", &tris, &cam, (560, 800));
    println!("  nine polygons: {} extremal lines", c.extremal_lines.len());
}

fn penumbral_style(kind: &PartKind) -> Option<[f32; 4]> {
    match kind {
        PartKind::Swath {
            class: SwathClass::Penumbral,
            ..
        } => {
            let mut col = MATERIALS[antipenumbra::export::material_of(*kind)].color;
            col[3] = 1.0;
            Some(col)
        }
        k => polygon_style(k),
    }
}

/// Figs. 16-ii and 17: the antipenumbra of a triangle and three quads.
fn fig16_17() {
    let scene = load("fig16-triangle-three-quads.json");
    let c = compute(&scene);
    let options = ExportOptions {
        depth: Some(4.0),
        line_width: Some(0.035),
        strips: 48,
        segments: 8,
        ..ExportOptions::default()
    };
    let model = build(&scene, &c, &options);
    let mut tris = triangles(&model, &penumbral_style);
    tris.extend(outlines(&scene, 0.025));
    let cam = camera(&tris, [1.0, -1.1, 0.45], 2.5);
    save("fig16-swaths.png", &tris, &cam, (640, 720));
    let pen = c
        .swaths
        .iter()
        .filter(|s| s.class == SwathClass::Penumbral)
        .count();
    println!(
        "  n = {}: {} swaths, {pen} penumbral",
        scene.edge_count(),
        c.swaths.len()
    );

    // Fig. 17: the extremal lines ending penumbral swaths are their seams
    let mut seams = vec![false; c.extremal_lines.len()];
    for s in c.swaths.iter().filter(|s| s.class == SwathClass::Penumbral) {
        for &l in &s.ends {
            seams[l] = true;
        }
    }
    let mut tris = triangles(&model, &|k| match k {
        PartKind::Swath {
            class: SwathClass::Penumbral,
            ..
        } => {
            let mut col = MATERIALS[antipenumbra::export::material_of(*k)].color;
            col = [
                0.35 + 0.65 * col[0],
                0.35 + 0.65 * col[1],
                0.35 + 0.65 * col[2],
                1.0,
            ];
            Some(col)
        }
        PartKind::Line { id, .. } if seams[*id] => Some([0.05, 0.05, 0.1, 1.0]),
        k => polygon_style(k),
    });
    tris.extend(outlines(&scene, 0.025));
    let cam = camera(&tris, [-0.9, -1.2, 0.35], 2.5);
    save("fig17-seams.png", &tris, &cam, (640, 720));
    println!(
        "  {} of {} extremal lines are seams",
        seams.iter().filter(|&&s| s).count(),
        seams.len()
    );
}

/// Fig. 20: the disconnected antipenumbra of three slits.
fn fig20() {
    let scene = load("three-slits.json");
    let c = compute(&scene);
    let options = ExportOptions {
        depth: Some(2.5),
        line_width: Some(0.03),
        strips: 48,
        segments: 8,
        ..ExportOptions::default()
    };
    let model = build(&scene, &c, &options);
    let mut component = vec![None; c.swaths.len()];
    for (i, comp) in c.components.iter().enumerate() {
        for &s in &comp.swaths {
            component[s] = Some(i);
        }
    }
    let mut tris = triangles(&model, &|k| match k {
        PartKind::Swath { id, .. } => component[*id].map(|i| {
            let mut col = MATERIALS[12 + i % 3].color;
            col[3] = 1.0;
            col
        }),
        k => polygon_style(k),
    });
    tris.extend(outlines(&scene, 0.03));
    let cam = camera(&tris, [0.35, -1.0, 0.45], 2.5);
    save("fig20-three-slits.png", &tris, &cam, (800, 640));
    println!("  three slits: {} components", c.components.len());
}

fn main() {
    fig09();
    fig16_17();
    fig20();
}
