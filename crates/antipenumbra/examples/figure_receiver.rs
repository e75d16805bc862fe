//! Reproduces the paper's figure 19: the curves of discontinuous illumination
//! of the figure-16 scene (a triangular light through three holes, `n = 15`)
//! on a receiver plane beyond the last hole, over the exact soft shadow.
//!
//! ```text
//! cargo run --release -p antipenumbra --example figure_receiver [OUT_DIR]
//! ```
//!
//! Writes `fig19-receiver.png` (and `fig19-receiver.svg`) into `OUT_DIR`,
//! by default `docs/figures` of the workspace. The same picture comes from
//! `antipenumbra render examples/fig16-triangle-three-quads.json
//! --plane 0,0,6,0,0,1 --size 800x800 -o fig19-receiver.png`.

use std::path::PathBuf;
use std::time::Instant;

use antipenumbra::render::{self, curves, outline, raster, svg, Receiver, RenderSettings};

fn main() {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/figures"));
    std::fs::create_dir_all(&dir).expect("cannot create the output directory");
    let dir = dir.canonicalize().unwrap_or(dir);
    let scene = antipenumbra::generate::teller_fig16();
    let computation = antipenumbra::compute(&scene);
    let receiver = Receiver::new([0.0, 0.0, 6.0], [0.0, 0.0, 1.0]).unwrap();
    let (w, h) = (800, 800);
    let extent = render::default_extent(&scene, &computation, &receiver, w as f64 / h as f64);
    let settings = RenderSettings {
        receiver,
        extent,
        width: w,
        height: h,
        radiance: 1.0,
    };
    let start = Instant::now();
    let image = render::render(&scene, &settings, &|| {}).expect("render");
    let render_s = start.elapsed().as_secs_f64();
    let (traces, fallback) = curves::traces_on(&scene, &computation, &receiver, Some(&extent));
    if let Some(e) = fallback {
        eprintln!("note: exact traces unavailable ({e}); curves from the swaths' sample lines");
    }
    let mut rgb = image.to_rgb(image.exposure(&scene));
    raster::draw_curves(&mut rgb, &image, &traces, svg::line_width(w, h));
    let png = render::encode_png(w, h, &rgb).expect("png");
    std::fs::write(dir.join("fig19-receiver.png"), png).expect("cannot write the PNG");
    let loops = outline::lit_outline(&scene, &image);
    let doc = svg::curves_svg(
        &image,
        &traces,
        &loops,
        "Figure 19: curves of discontinuous illumination on a receiver plane",
    );
    std::fs::write(dir.join("fig19-receiver.svg"), doc).expect("cannot write the SVG");
    let count = |c| traces.iter().filter(|t| t.class == c).count();
    println!(
        "wrote {} ({w}x{h}, rendered in {render_s:.2} s): {} penumbral and {} internal curves",
        dir.join("fig19-receiver.png").display(),
        count(antipenumbra::SwathClass::Penumbral),
        count(antipenumbra::SwathClass::Internal),
    );
}
