//! Antialiased polylines over an RGB image: the curve overlay of the PNG.
//!
//! A pixel's coverage by a stroke of width `w` is `clamp(w/2 + 1/2 − d, 0, 1)`
//! with `d` the distance from the pixel centre to the stroke's centre line (a
//! box-filter approximation), taken as the maximum over the pieces of one
//! polyline so that joints are not blended twice; the colour is then blended
//! over the pixel with that coverage. Dashes follow the arc length along the
//! polyline.

use rustc_hash::FxHashMap;

use super::curves::{style, TraceCurve};
use super::ShadowImage;

/// Draws every curve over `rgb` (the pixels of `image`, 8-bit RGB, row-major
/// from the top), `line_width` pixels wide, in the curve's [`style`].
/// Internal curves are drawn first, so penumbral ones stay on top.
pub fn draw_curves(rgb: &mut [u8], image: &ShadowImage, curves: &[TraceCurve], line_width: f64) {
    let (w, h) = (image.width(), image.height());
    let mut order: Vec<&TraceCurve> = curves.iter().collect();
    order.sort_by_key(|c| std::cmp::Reverse(c.class));
    for c in order {
        let st = style(c.kind, c.class);
        let pts: Vec<[f64; 2]> = c
            .points
            .iter()
            .map(|&p| image.to_pixel(image.settings.receiver.coords(p)))
            .collect();
        let dash: Vec<f64> = st.dash.iter().map(|&d| d as f64 * line_width).collect();
        draw_polyline(rgb, w, h, &pts, st.rgb, line_width, &dash);
    }
}

/// Draws one polyline (continuous pixel coordinates, `(0, 0)` the top left
/// corner of the image) over `rgb`, with an optional dash pattern (lengths
/// in pixels: on, off, on, ...; empty for solid).
pub fn draw_polyline(
    rgb: &mut [u8],
    width: usize,
    height: usize,
    points: &[[f64; 2]],
    color: [u8; 3],
    line_width: f64,
    dash: &[f64],
) {
    let mut coverage: FxHashMap<usize, f64> = FxHashMap::default();
    let hw = 0.5 * line_width;
    let dash_total: f64 = dash.iter().sum();
    let mut along = 0.0;
    for seg in points.windows(2) {
        let (a, b) = (seg[0], seg[1]);
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        if !len.is_finite() {
            continue;
        }
        for (t0, t1) in on_pieces(along, len, dash, dash_total) {
            let p = lerp(a, b, t0 / len.max(f64::MIN_POSITIVE));
            let q = lerp(a, b, t1 / len.max(f64::MIN_POSITIVE));
            stamp_segment(&mut coverage, width, height, p, q, hw);
        }
        along += len;
    }
    for (idx, cov) in coverage {
        let px = &mut rgb[3 * idx..3 * idx + 3];
        for (c, &target) in px.iter_mut().zip(&color) {
            let v = *c as f64 * (1.0 - cov) + target as f64 * cov;
            *c = v.round().clamp(0.0, 255.0) as u8;
        }
    }
}

/// The parts `[t0, t1]` of a segment of length `len`, starting at arc length
/// `along`, that fall on the "on" dashes.
fn on_pieces(along: f64, len: f64, dash: &[f64], total: f64) -> Vec<(f64, f64)> {
    if dash.is_empty() || total <= 0.0 {
        return vec![(0.0, len)];
    }
    let mut out = Vec::new();
    // Position in the pattern at the segment's start.
    let mut pos = along % total;
    let mut i = 0;
    while pos >= dash[i] {
        pos -= dash[i];
        i = (i + 1) % dash.len();
    }
    let mut t = 0.0;
    while t < len {
        let step = (dash[i] - pos).min(len - t);
        if i % 2 == 0 {
            out.push((t, t + step));
        }
        t += step;
        pos = 0.0;
        i = (i + 1) % dash.len();
    }
    out
}

fn lerp(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

fn stamp_segment(
    coverage: &mut FxHashMap<usize, f64>,
    width: usize,
    height: usize,
    p: [f64; 2],
    q: [f64; 2],
    hw: f64,
) {
    let r = hw + 1.0;
    let x0 = (p[0].min(q[0]) - r).floor().max(0.0);
    let x1 = (p[0].max(q[0]) + r).ceil().min(width as f64);
    let y0 = (p[1].min(q[1]) - r).floor().max(0.0);
    let y1 = (p[1].max(q[1]) + r).ceil().min(height as f64);
    if !(x0 < x1 && y0 < y1) {
        return;
    }
    let d = [q[0] - p[0], q[1] - p[1]];
    let dd = d[0] * d[0] + d[1] * d[1];
    for y in y0 as usize..y1 as usize {
        for x in x0 as usize..x1 as usize {
            let c = [x as f64 + 0.5, y as f64 + 0.5];
            let t = if dd > 0.0 {
                (((c[0] - p[0]) * d[0] + (c[1] - p[1]) * d[1]) / dd).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let e = [c[0] - p[0] - t * d[0], c[1] - p[1] - t * d[1]];
            let dist = (e[0] * e[0] + e[1] * e[1]).sqrt();
            let cov = (hw + 0.5 - dist).clamp(0.0, 1.0);
            if cov > 0.0 {
                let slot = coverage.entry(y * width + x).or_insert(0.0);
                *slot = slot.max(cov);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dash_pieces_follow_the_pattern() {
        // Pattern 2 on, 1 off; a segment of length 5 starting at 0:
        // on [0,2], off [2,3], on [3,5].
        assert_eq!(
            on_pieces(0.0, 5.0, &[2.0, 1.0], 3.0),
            vec![(0.0, 2.0), (3.0, 5.0)]
        );
        // Starting at arc length 2.5 (inside the gap): off until 3, i.e. 0.5.
        assert_eq!(on_pieces(2.5, 2.0, &[2.0, 1.0], 3.0), vec![(0.5, 2.0)]);
        assert_eq!(on_pieces(7.0, 3.0, &[], 0.0), vec![(0.0, 3.0)]);
    }

    #[test]
    fn a_horizontal_line_covers_its_row() {
        let (w, h) = (10, 5);
        let mut rgb = vec![0u8; w * h * 3];
        draw_polyline(
            &mut rgb,
            w,
            h,
            &[[0.0, 2.5], [10.0, 2.5]],
            [255, 0, 0],
            1.0,
            &[],
        );
        for x in 0..w {
            assert_eq!(&rgb[3 * (2 * w + x)..3 * (2 * w + x) + 3], &[255, 0, 0]);
            assert_eq!(rgb[3 * x], 0);
            assert_eq!(rgb[3 * (4 * w + x)], 0);
        }
    }
}
