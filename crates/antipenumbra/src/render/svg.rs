//! The discontinuity curves as an SVG drawing, written by hand.
//!
//! The drawing has the size of the image and the same pixel coordinates
//! (`viewBox="0 0 width height"`, `y` downwards, so it overlays the PNG). It
//! holds, in order: a dark background (the umbra), the lit region
//! (`<path id="lit-region">`, filled, even-odd rule, with its outline), one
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
        for (i, &uv) in ring.iter().enumerate() {
            let q = image.to_pixel(uv);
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
    fn numbers_and_escapes() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(0.12345), "0.123");
        assert_eq!(num(-0.0001), "0");
        assert_eq!(num(f64::NAN), "0");
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
        assert_eq!(hex([255, 0, 16]), "#ff0010");
    }
}
