//! `antipenumbra render`: run the binary, decode what it writes, and check
//! the pixels against the library's irradiance.

use std::path::{Path, PathBuf};
use std::process::Output;

use antipenumbra::illumination::unoccluded_irradiance;
use antipenumbra::render::{self, Extent, Receiver, RenderSettings};
use antipenumbra::view::Region;
use antipenumbra::Scene;

mod common;
use common::run;

const EXTENT: [f64; 4] = [-1.5, -1.5, 1.6, 1.6];

fn fig16() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/fig16-triangle-three-quads.json")
}

fn out_path(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("antipenumbra-render-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(format!("{}-{name}", std::process::id()))
}

fn stderr(out: &Output) -> &str {
    std::str::from_utf8(&out.stderr).unwrap()
}

fn assert_success(out: &Output) {
    assert_eq!(out.status.code(), Some(0), "stderr:\n{}", stderr(out));
}

fn decode(path: &Path) -> image::RgbImage {
    let bytes = std::fs::read(path).unwrap();
    image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .expect("a PNG")
        .to_rgb8()
}

#[test]
fn bare_shadow_is_black_in_the_umbra_and_unoccluded_in_the_antiumbra() {
    let png = out_path("bare.png");
    let extent = EXTENT.map(|x| x.to_string()).join(",");
    let out = run(&[
        "render",
        fig16().to_str().unwrap(),
        "--plane",
        "0,0,6,0,0,1",
        "--extent",
        &extent,
        "--size",
        "64x56",
        "--no-curves",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_success(&out);
    // The progress bar stays off when standard error is not a terminal.
    assert_eq!(stderr(&out), "");
    let img = decode(&png);
    assert_eq!(img.dimensions(), (64, 56));

    // The same settings through the library, for the exposure and the regions.
    let scene = Scene::from_json(&std::fs::read_to_string(fig16()).unwrap()).unwrap();
    let settings = RenderSettings {
        receiver: Receiver::new([0.0, 0.0, 6.0], [0.0, 0.0, 1.0]).unwrap(),
        extent: Extent {
            min: [EXTENT[0], EXTENT[1]],
            max: [EXTENT[2], EXTENT[3]],
        },
        width: 64,
        height: 56,
        radiance: 1.0,
    };
    let lib = render::render(&scene, &settings, &|| {}).unwrap();
    let exposure = lib.exposure(&scene);
    let (mut umbra, mut anti) = (0, 0);
    for row in 0..56 {
        for col in 0..64 {
            let px = img.get_pixel(col as u32, row as u32).0;
            match lib.regions[row * 64 + col] {
                Region::Umbra => {
                    assert_eq!(px, [0, 0, 0], "umbra pixel ({col}, {row})");
                    umbra += 1;
                }
                Region::Antiumbra => {
                    let p = lib.pixel_point(col, row);
                    let e = unoccluded_irradiance(&scene, p, [0.0, 0.0, -1.0], 1.0).unwrap();
                    let g = render::tone_map(e, exposure);
                    assert_eq!(px, [g, g, g], "antiumbra pixel ({col}, {row})");
                    anti += 1;
                }
                Region::Antipenumbra => {
                    assert!(px[0] == px[1] && px[1] == px[2]);
                }
            }
        }
    }
    assert!(umbra > 100 && anti > 5, "umbra {umbra}, antiumbra {anti}");
}

#[test]
fn curves_go_into_the_png_and_the_svg() {
    let png = out_path("curves.png");
    let svg = out_path("curves.svg");
    let out = run(&[
        "render",
        fig16().to_str().unwrap(),
        "--plane",
        "0,0,6,0,0,1",
        "--size",
        "80x60",
        "-o",
        png.to_str().unwrap(),
        "--output",
        svg.to_str().unwrap(),
    ]);
    assert_success(&out);
    let report = String::from_utf8(out.stdout).unwrap();
    assert!(report.contains("80x60 pixels"), "{report}");
    assert!(
        report.contains("penumbral") && report.contains("internal"),
        "{report}"
    );
    let img = decode(&png);
    assert_eq!(img.dimensions(), (80, 60));
    // Curves are coloured; the shadow alone is grey.
    let coloured = img.pixels().filter(|p| p.0[0] != p.0[2]).count();
    assert!(coloured > 50, "{coloured} coloured pixels");
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed SVG");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    assert_eq!(doc.root_element().attribute("viewBox"), Some("0 0 80 60"));
    let classes: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter_map(|n| n.attribute("data-class"))
        .collect();
    assert!(classes.contains(&"penumbral") && classes.contains(&"internal"));
    assert!(doc
        .descendants()
        .any(|n| n.attribute("id") == Some("lit-region")));
    assert!(doc
        .descendants()
        .any(|n| n.attribute("id") == Some("legend")));
}

#[test]
fn bad_input_is_named() {
    let scene = fig16();
    let scene = scene.to_str().unwrap();
    let png = out_path("never.png");
    let png = png.to_str().unwrap();
    let cases: [(&[&str], &str); 6] = [
        (
            &["--plane", "0,0,4,0,0,1", "-o", png],
            "is not beyond the last hole",
        ),
        (
            &["--plane", "0,0,6,0,0,1", "--size", "0x10", "-o", png],
            "WxH",
        ),
        (&["--plane", "0,0,6", "-o", png], "X,Y,Z,NX,NY,NZ"),
        (
            &["--plane", "0,0,6,0,0,1", "-o", "shadow.jpg"],
            ".png or .svg",
        ),
        (
            &["--plane", "0,0,6,0,0,1", "--extent", "1,1,0,0", "-o", png],
            "UMIN < UMAX",
        ),
        (
            // Tilted so that the far corners of the extent are behind the
            // last hole's plane.
            &[
                "--plane",
                "0,0,6,1,0,0.2",
                "--extent",
                "-40,-1,40,1",
                "-o",
                png,
            ],
            "not beyond the last hole",
        ),
    ];
    for (args, message) in cases {
        let mut full = vec!["render", scene];
        full.extend_from_slice(args);
        let out = run(&full);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains(message),
            "{args:?}: expected {message:?} in {}",
            stderr(&out)
        );
    }
    assert!(!Path::new(png).exists(), "nothing is written on bad input");
    // An output that cannot be written: exit status 1, naming it.
    let out = run(&[
        "render",
        scene,
        "--plane",
        "0,0,6,0,0,1",
        "--size",
        "8x8",
        "-o",
        "/nonexistent-dir/shadow.png",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("cannot write output file /nonexistent-dir/shadow.png"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_plane_tilted_through_the_scene_gets_approximate_curves() {
    let png = out_path("tilted.png");
    let out = run(&[
        "render",
        fig16().to_str().unwrap(),
        "--plane",
        "0,0,6,1,0,0.2",
        "--extent",
        "-0.5,-0.5,0.5,0.5",
        "--size",
        "16x16",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_success(&out);
    let report = String::from_utf8(out.stdout).unwrap();
    assert!(report.contains("approximate"), "{report}");
    assert_eq!(decode(&png).dimensions(), (16, 16));
}
