//! The discontinuity curves as an SVG drawing, written by hand.
//!
//! The drawing has the size of the image and the same pixel coordinates
//! (`viewBox="0 0 width height"`, `y` downwards, so it overlays the PNG). It
//! holds, in order: a dark background (the umbra), the lit region
//! (`<path id="lit-region">`, filled, even-odd rule, with its outline,
//! nearly collinear vertices dropped to within 0.05 pixel), one
//! `<polyline>` per curve in `<g id="curves">` (stroke colour by class, dash
//! pattern by kind, as in [`super::curves::style`]; attributes `data-swath`,
//! `data-kind` and `data-class`, and a `<title>`), and a legend
//! (`<g id="legend">`) listing the styles present. Text is XML-escaped.

use std::fmt::Write as _;

use super::curves::{style, TraceCurve, ALL_STYLES};
use super::ShadowImage;

/// The SVG document (UTF-8 text). `outline` is the lit region in plane
/// coordinates ([`super::outline::lit_outline`]); `title` goes into
/// `<title>`.
pub fn curves_svg(
    image: &ShadowImage,
    curves: &[TraceCurve],
    outline: &[Vec<[f64; 2]>],
    title: &str,
) -> String {
    let (w, h) = (image.width(), image.height());
    let s = &image.settings;
    let lw = line_width(w, h);
    let mut out = String::new();
    let _ = writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">"#
    );
    let _ = writeln!(out, "<title>{}</title>", escape(title));
    let p = s.receiver.point;
    let n = s.receiver.normal;
    let _ = writeln!(
        out,
        "<desc>Receiver plane through ({}, {}, {}) with normal ({}, {}, {}); u = ({}, {}, {}) \
         to the right, v = ({}, {}, {}) up; extent u in [{}, {}], v in [{}, {}].</desc>",
        p[0],
        p[1],
        p[2],
        n[0],
        n[1],
        n[2],
        s.receiver.u[0],
        s.receiver.u[1],
        s.receiver.u[2],
        s.receiver.v[0],
        s.receiver.v[1],
        s.receiver.v[2],
        s.extent.min[0],
        s.extent.max[0],
        s.extent.min[1],
        s.extent.max[1],
    );
    let _ = writeln!(
        out,
        r##"<rect id="umbra" x="0" y="0" width="{w}" height="{h}" fill="#1e1e1e"/>"##
    );
    let mut d = String::new();
    for ring in outline {
        let px: Vec<[f64; 2]> = ring.iter().map(|&uv| image.to_pixel(uv)).collect();
        for (i, &q) in simplify_ring(&px, OUTLINE_TOLERANCE).iter().enumerate() {
            let _ = write!(
                d,
                "{}{} {} ",
                if i == 0 { "M" } else { "L" },
                num(q[0]),
                num(q[1])
            );
        }
        d.push_str("Z ");
    }
    let _ = writeln!(
        out,
        r##"<path id="lit-region" d="{}" fill="#f3e6b3" fill-rule="evenodd" stroke="#7a5c00" stroke-width="{}"/>"##,
        d.trim_end(),
        num(0.75 * lw)
    );
    let _ = writeln!(
        out,
        r#"<g id="curves" fill="none" stroke-width="{}" stroke-linecap="round">"#,
        num(lw)
    );
    let mut order: Vec<&TraceCurve> = curves.iter().collect();
    order.sort_by_key(|c| std::cmp::Reverse(c.class));
    for c in order {
        let st = style(c.kind, c.class);
        let mut pts = String::new();
        for &p in &c.points {
            let q = image.to_pixel(s.receiver.coords(p));
            let _ = write!(pts, "{},{} ", num(q[0]), num(q[1]));
        }
        let dash = if st.dash.is_empty() {
            String::new()
        } else {
            let v: Vec<String> = st.dash.iter().map(|&x| num(x as f64 * lw)).collect();
            format!(r#" stroke-dasharray="{}""#, v.join(" "))
        };
        let _ = writeln!(
            out,
            r#"<polyline points="{}" stroke="{}"{dash} data-swath="{}" data-kind="{}" data-class="{}"><title>swath {}: {}</title></polyline>"#,
            pts.trim_end(),
            hex(st.rgb),
            c.swath,
            c.kind.name(),
            c.class.name(),
            c.swath,
            st.label
        );
    }
    let _ = writeln!(out, "</g>");
    // Legend: the styles present, and the lit region.
    let present: Vec<_> = ALL_STYLES
        .iter()
        .filter(|&&(class, kind)| curves.iter().any(|c| c.class == class && c.kind == kind))
        .collect();
    let font = (w.min(h) as f64 / 45.0).clamp(9.0, 18.0);
    let row = 1.5 * font;
    let lh = row * (present.len() + 1) as f64 + 0.6 * font;
    let lwid = 12.0 * font;
    let _ = writeln!(
        out,
        r##"<g id="legend" font-family="sans-serif" font-size="{}"><rect x="{}" y="{}" width="{}" height="{}" fill="#ffffff" fill-opacity="0.85" stroke="#444444"/>"##,
        num(font),
        num(0.5 * font),
        num(0.5 * font),
        num(lwid),
        num(lh)
    );
    let x0 = font;
    let mut y = 0.5 * font + row;
    let _ = writeln!(
        out,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="#f3e6b3" stroke="#7a5c00"/><text x="{}" y="{}">lit region</text>"##,
        num(x0),
        num(y - 0.75 * font),
        num(2.5 * font),
        num(0.8 * font),
        num(x0 + 3.2 * font),
        num(y)
    );
    for &&(class, kind) in &present {
        y += row;
        let st = style(kind, class);
        let dash = if st.dash.is_empty() {
            String::new()
        } else {
            let v: Vec<String> = st.dash.iter().map(|&x| num(x as f64 * 2.0)).collect();
            format!(r#" stroke-dasharray="{}""#, v.join(" "))
        };
        let _ = writeln!(
            out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="2.5"{dash}/><text x="{}" y="{}">{}</text>"#,
            num(x0),
            num(y - 0.35 * font),
            num(x0 + 2.5 * font),
            num(y - 0.35 * font),
            hex(st.rgb),
            num(x0 + 3.2 * font),
            num(y),
            escape(st.label)
        );
    }
    let _ = writeln!(out, "</g>");
    out.push_str("</svg>\n");
    out
}

/// How far (pixels) the drawn outline may stray from the computed one: its
/// nearly collinear vertices are dropped (Ramer–Douglas–Peucker).
const OUTLINE_TOLERANCE: f64 = 0.05;

/// A closed ring with the vertices dropped that lie within `tol` of the
/// simplified ring (Ramer–Douglas–Peucker on the two chains between vertex 0
/// and the vertex farthest from it).
fn simplify_ring(ring: &[[f64; 2]], tol: f64) -> Vec<[f64; 2]> {
    if ring.len() <= 4 {
        return ring.to_vec();
    }
    let d2 = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
    let far = (1..ring.len())
        .max_by(|&i, &j| d2(ring[0], ring[i]).total_cmp(&d2(ring[0], ring[j])))
        .unwrap_or(1);
    let mut keep = vec![false; ring.len() + 1];
    keep[0] = true;
    keep[far] = true;
    let closed: Vec<[f64; 2]> = ring.iter().copied().chain([ring[0]]).collect();
    rdp(&closed, 0, far, tol, &mut keep);
    rdp(&closed, far, ring.len(), tol, &mut keep);
    (0..ring.len())
        .filter(|&i| keep[i])
        .map(|i| ring[i])
        .collect()
}

fn rdp(p: &[[f64; 2]], a: usize, b: usize, tol: f64, keep: &mut [bool]) {
    if b <= a + 1 {
        return;
    }
    let (pa, pb) = (p[a], p[b]);
    let d = [pb[0] - pa[0], pb[1] - pa[1]];
    let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
    let dist = |q: [f64; 2]| -> f64 {
        if len > 0.0 {
            ((q[0] - pa[0]) * d[1] - (q[1] - pa[1]) * d[0]).abs() / len
        } else {
            ((q[0] - pa[0]).powi(2) + (q[1] - pa[1]).powi(2)).sqrt()
        }
    };
    let (mut best, mut worst) = (a + 1, -1.0);
    for (i, &q) in p.iter().enumerate().take(b).skip(a + 1) {
        let e = dist(q);
        if e > worst {
            best = i;
            worst = e;
        }
    }
    if worst > tol {
        keep[best] = true;
        rdp(p, a, best, tol, keep);
        rdp(p, best, b, tol, keep);
    }
}

/// The stroke width used for curves on an image of this size (pixels).
pub fn line_width(width: usize, height: usize) -> f64 {
    (width.max(height) as f64 / 400.0).max(1.5)
}

fn num(x: f64) -> String {
    if x.is_finite() {
        let s = format!("{x:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_string()
        } else {
            s.to_string()
        }
    } else {
        "0".to_string()
    }
}

fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Escapes `&`, `<`, `>`, `"` and `'`.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_lose_only_collinear_vertices() {
        // A square with extra points on its sides, and one bump.
        let mut ring = Vec::new();
        for i in 0..10 {
            ring.push([i as f64, 0.0]);
        }
        for i in 0..10 {
            ring.push([10.0, i as f64]);
        }
        for i in 0..10 {
            ring.push([10.0 - i as f64, 10.0 + if i == 5 { 0.5 } else { 0.0 }]);
        }
        for i in 0..10 {
            ring.push([0.0, 10.0 - i as f64]);
        }
        let s = simplify_ring(&ring, 0.05);
        for c in [
            [0.0, 0.0],
            [10.0, 0.0],
            [10.0, 10.0],
            [0.0, 10.0],
            [5.0, 10.5],
        ] {
            assert!(s.contains(&c), "{c:?} dropped: {s:?}");
        }
        assert!(s.len() <= 9, "{s:?}");
        // Every dropped vertex is within the tolerance of the kept ring.
        for q in &ring {
            let near = (0..s.len()).any(|i| {
                let (a, b) = (s[i], s[(i + 1) % s.len()]);
                let d = [b[0] - a[0], b[1] - a[1]];
                let t = (((q[0] - a[0]) * d[0] + (q[1] - a[1]) * d[1])
                    / (d[0] * d[0] + d[1] * d[1]))
                    .clamp(0.0, 1.0);
                ((q[0] - a[0] - t * d[0]).powi(2) + (q[1] - a[1] - t * d[1]).powi(2)).sqrt() <= 0.05
            });
            assert!(near, "{q:?}");
        }
    }

    #[test]
    fn numbers_and_escapes() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(0.12345), "0.123");
        assert_eq!(num(-0.0001), "0");
        assert_eq!(num(f64::NAN), "0");
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
        assert_eq!(hex([255, 0, 16]), "#ff0010");
    }
}
