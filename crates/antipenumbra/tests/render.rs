//! Shadow images of a receiver plane: pixels against the irradiance at their
//! centres, the umbra black and the antiumbra at the unoccluded value, the
//! curve overlay, PNG and SVG output, the lit outline, and errors.

use antipenumbra::generate;
use antipenumbra::illumination::{irradiance, unoccluded_irradiance};
use antipenumbra::render::{
    self, curves, outline, raster, svg, Extent, Receiver, RenderError, RenderSettings,
};
use antipenumbra::view::Region;
use antipenumbra::{Scene, SwathClass};

fn fig16_settings(scene: &Scene, w: usize, h: usize) -> RenderSettings {
    let comp = antipenumbra::compute(scene);
    let receiver = Receiver::new([0.0, 0.0, 6.0], [0.0, 0.0, 1.0]).unwrap();
    let extent = render::default_extent(scene, &comp, &receiver, w as f64 / h as f64);
    RenderSettings {
        receiver,
        extent,
        width: w,
        height: h,
        radiance: 1.0,
    }
}

/// Distance from `p` to the polyline, in plane coordinates.
fn distance_to_polyline(p: [f64; 2], line: &[[f64; 2]]) -> f64 {
    line.windows(2)
        .map(|s| {
            let (a, b) = (s[0], s[1]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let dd = d[0] * d[0] + d[1] * d[1];
            let t = if dd > 0.0 {
                (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / dd).clamp(0.0, 1.0)
            } else {
                0.0
            };
            ((p[0] - a[0] - t * d[0]).powi(2) + (p[1] - a[1] - t * d[1]).powi(2)).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn pixels_are_the_irradiance_at_their_centres() {
    let scene = generate::teller_fig16();
    let settings = fig16_settings(&scene, 48, 40);
    let rows = std::sync::atomic::AtomicUsize::new(0);
    let image = render::render(&scene, &settings, &|| {
        rows.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(rows.into_inner(), 40);
    assert_eq!(image.irradiance.len(), 48 * 40);
    let exposure = image.exposure(&scene);
    let rgb = image.to_rgb(exposure);
    assert_eq!(rgb.len(), 48 * 40 * 3);
    let mut counts = [0usize; 3];
    for row in 0..40 {
        for col in 0..48 {
            let i = row * 48 + col;
            let p = image.pixel_point(col, row);
            let e = irradiance(&scene, p, image.facing, 1.0).unwrap();
            assert_eq!(image.irradiance[i], e.value, "pixel ({col}, {row})");
            assert_eq!(image.regions[i], e.view.region);
            let g = rgb[3 * i];
            match e.view.region {
                Region::Umbra => {
                    assert_eq!(g, 0, "umbra pixel ({col}, {row}) is not black");
                    counts[0] += 1;
                }
                Region::Antiumbra => {
                    let unocc = unoccluded_irradiance(&scene, p, image.facing, 1.0).unwrap();
                    assert_eq!(image.irradiance[i], unocc);
                    assert_eq!(g, render::tone_map(unocc, exposure));
                    counts[2] += 1;
                }
                Region::Antipenumbra => counts[1] += 1,
            }
        }
    }
    assert!(counts.iter().all(|&c| c > 5), "regions {counts:?}");
    // The brightest pixel is white.
    assert_eq!(rgb.iter().copied().max(), Some(255));
    // The receiving side faces the light (below the plane z = 6).
    assert!(image.facing[2] < 0.0);
}

#[test]
fn curves_overlay_leaves_far_pixels_alone_and_the_png_round_trips() {
    let scene = generate::teller_fig16();
    let comp = antipenumbra::compute(&scene);
    let settings = fig16_settings(&scene, 96, 80);
    let image = render::render(&scene, &settings, &|| {}).unwrap();
    let (traces, fallback) =
        curves::traces_on(&scene, &comp, &settings.receiver, Some(&settings.extent));
    assert_eq!(fallback, None);
    assert!(traces.iter().any(|t| t.class == SwathClass::Penumbral));
    assert!(traces.iter().any(|t| t.class == SwathClass::Internal));
    let base = image.to_rgb(image.exposure(&scene));
    let mut drawn = base.clone();
    let lw = 2.0;
    raster::draw_curves(&mut drawn, &image, &traces, lw);
    let px: Vec<Vec<[f64; 2]>> = traces
        .iter()
        .map(|t| {
            t.points
                .iter()
                .map(|&p| image.to_pixel(settings.receiver.coords(p)))
                .collect()
        })
        .collect();
    let (mut changed, mut far_umbra) = (0, 0);
    for row in 0..80 {
        for col in 0..96 {
            let i = row * 96 + col;
            let c = [col as f64 + 0.5, row as f64 + 0.5];
            let d = px
                .iter()
                .map(|l| distance_to_polyline(c, l))
                .fold(f64::INFINITY, f64::min);
            let same = drawn[3 * i..3 * i + 3] == base[3 * i..3 * i + 3];
            if d > 0.5 * lw + 1.0 {
                assert!(
                    same,
                    "pixel ({col}, {row}) at {d} px from every curve changed"
                );
                if image.regions[i] == Region::Umbra {
                    assert_eq!(&drawn[3 * i..3 * i + 3], &[0, 0, 0]);
                    far_umbra += 1;
                }
            }
            if !same {
                changed += 1;
            }
        }
    }
    assert!(changed > 200 && far_umbra > 100, "{changed} {far_umbra}");
    // The PNG decodes to the same pixels.
    let png = render::encode_png(96, 80, &drawn).unwrap();
    let decoded = image::load_from_memory_with_format(&png, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8();
    assert_eq!(decoded.dimensions(), (96, 80));
    assert_eq!(decoded.into_raw(), drawn);
}

#[test]
fn svg_is_well_formed_and_lists_every_curve() {
    let scene = generate::teller_fig16();
    let comp = antipenumbra::compute(&scene);
    let settings = fig16_settings(&scene, 120, 100);
    let image = render::render(&scene, &settings, &|| {}).unwrap();
    let (traces, _) = curves::traces_on(&scene, &comp, &settings.receiver, Some(&settings.extent));
    let loops = outline::lit_outline(&scene, &image);
    let doc = svg::curves_svg(&image, &traces, &loops, "fig <16> & \"friends\"");
    let xml = roxmltree::Document::parse(&doc).expect("the SVG is well-formed XML");
    let root = xml.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(
        root.tag_name().namespace(),
        Some("http://www.w3.org/2000/svg")
    );
    assert_eq!(root.attribute("width"), Some("120"));
    assert_eq!(root.attribute("height"), Some("100"));
    let title = root
        .children()
        .find(|n| n.has_tag_name("title"))
        .and_then(|n| n.text());
    assert_eq!(title, Some("fig <16> & \"friends\""));
    let polylines: Vec<_> = xml
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .collect();
    assert_eq!(polylines.len(), traces.len());
    for (n, t) in polylines.iter().zip({
        let mut v: Vec<_> = traces.iter().collect();
        v.sort_by_key(|c| std::cmp::Reverse(c.class));
        v
    }) {
        assert_eq!(
            n.attribute("data-swath"),
            Some(t.swath.to_string().as_str())
        );
        assert_eq!(n.attribute("data-class"), Some(t.class.name()));
        assert_eq!(n.attribute("data-kind"), Some(t.kind.name()));
        let pts = n.attribute("points").unwrap().split_whitespace().count();
        assert_eq!(pts, t.points.len());
        let dashed = n.attribute("stroke-dasharray").is_some();
        assert_eq!(dashed, t.kind != antipenumbra::SwathKind::VE);
    }
    let lit = xml
        .descendants()
        .find(|n| n.attribute("id") == Some("lit-region"))
        .expect("lit region");
    assert_eq!(lit.tag_name().name(), "path");
    assert_eq!(
        lit.attribute("d").unwrap().matches('Z').count(),
        loops.len()
    );
    let legend = xml
        .descendants()
        .find(|n| n.attribute("id") == Some("legend"))
        .expect("legend");
    let labels: Vec<&str> = legend
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .collect();
    assert!(labels.contains(&"lit region"), "{labels:?}");
    assert!(labels.contains(&"internal VE"), "{labels:?}");
    assert!(labels.contains(&"penumbral VE"), "{labels:?}");
}

#[test]
fn the_lit_outline_follows_the_penumbral_curves() {
    let scene = generate::teller_fig16();
    let comp = antipenumbra::compute(&scene);
    let settings = fig16_settings(&scene, 100, 100);
    let image = render::render(&scene, &settings, &|| {}).unwrap();
    let loops = outline::lit_outline(&scene, &image);
    // Fig. 16's receiver is lit in one piece, inside the extent.
    assert_eq!(loops.len(), 1, "{} loops", loops.len());
    let (traces, fallback) = curves::traces_on(&scene, &comp, &settings.receiver, None);
    assert_eq!(fallback, None);
    let penumbral: Vec<Vec<[f64; 2]>> = traces
        .into_iter()
        .filter(|t| t.class == SwathClass::Penumbral)
        .map(|t| {
            t.points
                .iter()
                .map(|&p| settings.receiver.coords(p))
                .collect()
        })
        .collect();
    let e = settings.extent;
    let pixel = (e.max[0] - e.min[0]) / 100.0;
    let mut worst: f64 = 0.0;
    for &p in &loops[0] {
        // Each outline vertex is a bisected boundary point: on a penumbral
        // trace up to the bisection's precision and the traces' chord
        // tolerance (1e-4 of the scene's size), far below a pixel here.
        let d = penumbral
            .iter()
            .map(|l| distance_to_polyline(p, l))
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(d);
    }
    assert!(
        worst < 0.05 * pixel,
        "outline {worst} from the penumbral traces (pixel {pixel})"
    );
    // And the lit region is lit: the outline's vertices moved a little towards
    // the inside are lit... every pixel flagged lit lies inside the outline.
    for row in 0..100 {
        for col in 0..100 {
            let uv = image.pixel_uv(col, row);
            let inside = winding(uv, &loops[0]) != 0;
            let lit = image.regions[row * 100 + col] != Region::Umbra;
            assert_eq!(inside, lit, "pixel ({col}, {row})");
        }
    }
}

/// Winding number of the closed polygon around `p`.
fn winding(p: [f64; 2], ring: &[[f64; 2]]) -> i32 {
    let mut w = 0;
    for i in 0..ring.len() {
        let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
        let cross = (b[0] - a[0]) * (p[1] - a[1]) - (p[0] - a[0]) * (b[1] - a[1]);
        if a[1] <= p[1] && b[1] > p[1] && cross > 0.0 {
            w += 1;
        } else if a[1] > p[1] && b[1] <= p[1] && cross < 0.0 {
            w -= 1;
        }
    }
    w
}

#[test]
fn bad_settings_are_named() {
    let scene = generate::teller_fig16();
    let mut s = fig16_settings(&scene, 8, 8);
    s.width = 0;
    assert_eq!(
        render::render(&scene, &s, &|| {}),
        Err(RenderError::BadSize {
            width: 0,
            height: 8
        })
    );
    s.width = render::MAX_SIDE + 1;
    assert!(matches!(
        render::render(&scene, &s, &|| {}),
        Err(RenderError::BadSize { .. })
    ));
    let mut s = fig16_settings(&scene, 8, 8);
    s.extent = Extent {
        min: [1.0, 0.0],
        max: [0.0, 1.0],
    };
    assert_eq!(
        render::render(&scene, &s, &|| {}),
        Err(RenderError::BadExtent)
    );
    // A plane through the last hole's region: z = 4.5 cuts the tilted last hole.
    let mut s = fig16_settings(&scene, 8, 8);
    s.receiver = Receiver::new([0.0, 0.0, 4.5], [0.0, 0.0, 1.0]).unwrap();
    let err = render::render(&scene, &s, &|| {}).unwrap_err();
    assert!(
        matches!(err, RenderError::NotBeyondLastHole { polygon: 3, .. }),
        "{err:?}"
    );
    assert!(
        err.to_string().contains("not beyond the last hole"),
        "{err}"
    );
    // A plane crossing the last hole's plane inside the extent.
    let mut s = fig16_settings(&scene, 8, 8);
    s.receiver = Receiver::new([0.0, 0.0, 6.0], [1.0, 0.0, 0.3]).unwrap();
    s.extent = Extent {
        min: [-20.0, -1.0],
        max: [20.0, 1.0],
    };
    assert!(matches!(
        render::render(&scene, &s, &|| {}),
        Err(RenderError::NotBeyondLastHole { .. })
    ));
}

#[test]
fn the_overlay_uses_the_receiver_traces_and_falls_back_for_tilted_planes() {
    use antipenumbra::receiver::{traces, ReceiverPlane, TraceOptions};
    let scene = generate::teller_fig16();
    let comp = antipenumbra::compute(&scene);
    let receiver = Receiver::new([0.0, 0.0, 6.0], [0.0, 0.0, 1.0]).unwrap();
    let (drawn, fallback) = curves::traces_on(&scene, &comp, &receiver, None);
    assert_eq!(fallback, None);
    let exact = traces(
        &scene,
        &comp,
        &ReceiverPlane {
            point: [0.0, 0.0, 6.0],
            normal: [0.0, 0.0, 1.0],
        },
        &TraceOptions::default(),
    )
    .unwrap();
    let exact: Vec<_> = exact
        .curves
        .iter()
        .filter(|c| c.points.len() >= 2)
        .collect();
    assert_eq!(drawn.len(), exact.len());
    for (d, e) in drawn.iter().zip(&exact) {
        assert_eq!((d.swath, d.kind, d.class), (e.swath, e.kind, e.class));
        assert_eq!(d.points[..e.points.len()], e.points[..]);
    }
    // EEE traces follow the conic: more points than the two ends.
    assert!(drawn
        .iter()
        .any(|c| c.kind == antipenumbra::SwathKind::EEE && c.points.len() > 2));
    // The normal given towards the light draws the same curves.
    let flipped = Receiver::new([0.0, 0.0, 6.0], [0.0, 0.0, -1.0]).unwrap();
    let (again, fallback) = curves::traces_on(&scene, &comp, &flipped, None);
    assert_eq!(fallback, None);
    assert_eq!(again, drawn);
    // A plane tilted through the scene: the receiver module rejects it, and
    // the overlay falls back to the swaths' sample lines.
    let tilted = Receiver::new([0.0, 0.0, 6.0], [1.0, 0.0, 0.2]).unwrap();
    let (coarse, fallback) = curves::traces_on(&scene, &comp, &tilted, None);
    assert!(fallback.is_some());
    assert_eq!(coarse, curves::sample_traces(&scene, &comp, &tilted));
    assert!(!coarse.is_empty());
}
