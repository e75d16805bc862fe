//! Human-readable reports, in the paper's terms.
//!
//! The text format is for people and may change between versions; tools
//! should read `--format json` instead (see [`crate::json`]).

use std::fmt::Write as _;

use crate::json::{euler_characteristic, reason_name, KindSummary};
use antipenumbra::antiumbra::{Antiumbra, Polyhedron};
use antipenumbra::view::{Corner, Region, View};
use antipenumbra::{Computation, NoStab, Scene, StabAnswer};

/// The report of `compute`.
pub fn compute_report(name: &str, scene: &Scene, result: &Computation, timing_ms: f64) -> String {
    let mut out = String::new();
    let m = scene.polygons().len();
    let n = scene.edges().len();
    let _ = writeln!(out, "Scene {name}");
    let holes = match m {
        0 | 1 => "no holes".to_string(),
        2 => "1 hole (polygon 1)".to_string(),
        _ => format!("{} holes (polygons 1 to {})", m - 1, m - 1),
    };
    let _ = writeln!(
        out,
        "  {m} polygons: the light source (polygon 0) and {holes}"
    );
    let _ = writeln!(out, "  n = {n} edges in total");

    let f = result.lattice.f_vector();
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "Polytope of stabbing lines (intersection of the n edge half-spaces in Plücker 5-space)"
    );
    let named: Vec<String> = f
        .iter()
        .enumerate()
        .map(|(d, count)| format!("{count} {}", face_name(d)))
        .collect();
    let _ = writeln!(
        out,
        "  f-vector: {f:?}{}",
        if named.is_empty() {
            String::new()
        } else {
            format!(" ({})", named.join(", "))
        }
    );
    let _ = writeln!(
        out,
        "  {} vertices, {} edges, Euler characteristic {}",
        result.polytope.vertices().len(),
        result.polytope.edges().len(),
        euler_characteristic(&f)
    );
    if let Some(l) = result.polytope.lineality() {
        let coords: Vec<String> = l.iter().map(|&x| num(x)).collect();
        let _ = writeln!(
            out,
            "  all polygon planes share one line L, Plücker ({}): the cone is C' + R·Π(L), counts are of C'",
            coords.join(", ")
        );
    }

    let lines = &result.extremal_lines;
    let s = KindSummary::of(lines);
    let size = scene_size(scene);
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "Extremal stabbing lines: {} (VV {}, VEE {}, 4E {}, degenerate {})",
        lines.len(),
        s.vv,
        s.vee,
        s.four_e,
        s.degenerate
    );
    if !lines.is_empty() {
        let mut rows = vec![[
            "id".to_string(),
            "kind".to_string(),
            "edges met (polygon:edge)".to_string(),
            "through (plane of light)".to_string(),
            "through (plane of last hole)".to_string(),
            "bounds family".to_string(),
        ]];
        for (id, line) in lines.iter().enumerate() {
            rows.push([
                id.to_string(),
                line.kind.name().to_string(),
                line.edges
                    .iter()
                    .map(|&e| edge_label(scene, e))
                    .collect::<Vec<_>>()
                    .join(" "),
                point(line.through[0], size),
                point(line.through[1], size),
                if line.bounds_family { "yes" } else { "" }.to_string(),
            ]);
        }
        let _ = writeln!(out);
        table(&mut out, &rows);
    }
    swath_summary(&mut out, result);
    let _ = writeln!(out);
    let _ = writeln!(out, "Computed in {timing_ms:.3} ms");
    out
}

/// The extremal swaths and the loops they form, counted in the paper's terms
/// (section 7: "of the 186 triangles, 78 induce traces on the Plücker
/// surface …").
fn swath_summary(out: &mut String, result: &Computation) {
    use antipenumbra::swath::SwathFace;
    use antipenumbra::{SwathClass, SwathKind};
    let swaths = &result.swaths;
    let count = |class: SwathClass, kind: Option<SwathKind>| {
        swaths
            .iter()
            .filter(|s| s.class == class && kind.is_none_or(|k| s.kind == k))
            .count()
    };
    let lineality = result.polytope.lineality().is_some();
    let (faces, what) = if lineality {
        (
            result.polytope.edges().len(),
            "edges of the pointed part C'",
        )
    } else {
        (
            result.lattice.faces.get(2).map_or(0, |l| l.len()),
            "2-faces",
        )
    };
    // without a lineality line, a swath on a polytope edge is a pencil: the
    // whole edge lies on the quadric
    let pencil = |f: &SwathFace| !lineality && matches!(f, SwathFace::Edge(_));
    let mut traced: Vec<SwathFace> = swaths
        .iter()
        .map(|s| s.face)
        .filter(|f| !pencil(f))
        .collect();
    traced.sort_unstable_by_key(|f| match *f {
        SwathFace::Face(i) | SwathFace::Edge(i) => i,
    });
    traced.dedup();
    let pencils = swaths.iter().filter(|s| pencil(&s.face)).count();
    let _ = writeln!(out);
    let _ = write!(
        out,
        "Extremal swaths: of the {faces} {what}, {} meet the Plücker quadric",
        traced.len()
    );
    if pencils > 0 {
        let _ = write!(
            out,
            " and {pencils} polytope edges lie on it (pencils of lines)"
        );
    }
    let _ = writeln!(out, ", giving {} swaths", swaths.len());
    for (class, name) in [
        (SwathClass::Internal, "internal"),
        (SwathClass::Penumbral, "penumbral"),
    ] {
        let _ = writeln!(
            out,
            "  {} {name}: {} VE (planar), {} EEE (regulus), {} degenerate",
            count(class, None),
            count(class, Some(SwathKind::VE)),
            count(class, Some(SwathKind::EEE)),
            count(class, Some(SwathKind::Degenerate))
        );
    }
    let numeric = swaths.iter().filter(|s| !s.exact_class).count();
    let _ = writeln!(
        out,
        "  {} classes decided exactly, {numeric} numerically{}",
        swaths.len() - numeric,
        if numeric > 0 {
            " (exact_class: false)"
        } else {
            ""
        }
    );
    let seams: std::collections::BTreeSet<usize> = swaths
        .iter()
        .filter(|s| s.class == SwathClass::Penumbral)
        .flat_map(|s| s.ends.iter().copied())
        .collect();
    let _ = writeln!(
        out,
        "  {} extremal lines, {} of them seams between penumbral swaths",
        result.extremal_lines.len(),
        seams.len()
    );
    let k = result.components.len();
    let sizes: Vec<String> = result
        .components
        .iter()
        .map(|c| c.swaths.len().to_string())
        .collect();
    let open = result.components.iter().filter(|c| !c.closed).count();
    let _ = writeln!(
        out,
        "  antipenumbra boundary: {k} connected component{}{}",
        if k == 1 { "" } else { "s" },
        if k == 0 {
            String::new()
        } else if open == 0 {
            format!(" (loops of {} penumbral swaths)", sizes.join(", "))
        } else {
            format!(
                " (of {} penumbral swaths; {open} not a simple loop: degenerate input)",
                sizes.join(", ")
            )
        }
    );
}

/// The report of `stab`.
pub fn stab_report(name: &str, scene: &Scene, answer: &StabAnswer) -> String {
    let mut out = String::new();
    let m = scene.polygons().len();
    let size = scene_size(scene);
    match answer {
        StabAnswer::Stabs(w) => {
            let _ = writeln!(
                out,
                "A line stabs all {m} polygons of {name} in order{}.",
                if w.strict {
                    " (strictly inside every polygon)"
                } else {
                    " (only grazing lines exist: it touches some polygon's boundary)"
                }
            );
            let _ = writeln!(
                out,
                "  through {} on the plane of the light (polygon 0)",
                point(w.through[0], size)
            );
            let _ = writeln!(
                out,
                "  and     {} on the plane of the last hole (polygon {})",
                point(w.through[1], size),
                m.saturating_sub(1)
            );
        }
        StabAnswer::None(why) => {
            let _ = writeln!(
                out,
                "No line stabs the {m} polygons of {name} in order ({}).",
                reason_name(why)
            );
            match why {
                NoStab::EmptyPolytope { edges } => {
                    let ids: Vec<String> = edges.iter().map(|&e| edge_label(scene, e)).collect();
                    let _ = writeln!(
                        out,
                        "  The polytope of stabbing lines is empty: the half-spaces of edges {} \
                         (polygon:edge) admit no common point.",
                        ids.join(", ")
                    );
                }
                NoStab::MissesQuadric {
                    sign,
                    vertices,
                    edges,
                } => {
                    let _ = writeln!(
                        out,
                        "  The polytope ({vertices} vertices, {edges} edges) misses the Plücker quadric: \
                         x ⊙ x is {} on all of it, so it holds no real line.",
                        if *sign > 0 { "positive" } else { "negative" }
                    );
                }
            }
        }
    }
    out
}

/// The antiumbra section of the `compute` report.
pub fn antiumbra_report(scene: &Scene, a: &Antiumbra, clipped: &Polyhedron, depth: f64) -> String {
    let mut out = String::new();
    let m = scene.polygons().len();
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "Antiumbra (the points beyond the last hole that see all of the light)"
    );
    if a.empty {
        let _ = writeln!(
            out,
            "  empty: no point beyond the last hole sees all of the light"
        );
        return out;
    }
    let irredundant: Vec<&antipenumbra::antiumbra::Halfspace> =
        a.halfspaces.iter().filter(|h| h.irredundant).collect();
    let _ = writeln!(
        out,
        "  {}; {} of the {} listed half-spaces carry its faces:",
        if a.bounded {
            "bounded"
        } else {
            "unbounded (it reaches infinity beyond the holes)"
        },
        irredundant.len(),
        a.halfspaces.len()
    );
    for h in irredundant {
        let _ = match (h.light_vertex, h.edge) {
            (Some(v), Some(e)) => writeln!(
                out,
                "    the plane through light vertex {v} and edge {}",
                edge_label(scene, e)
            ),
            _ => writeln!(
                out,
                "    the plane of the last hole (polygon {})",
                m.saturating_sub(1)
            ),
        };
    }
    let _ = writeln!(
        out,
        "  clipped to {} beyond the last hole: {} vertices, {} faces, volume {}",
        num(depth),
        clipped.vertices.len(),
        clipped.faces.len(),
        num(clipped.volume())
    );
    out
}

/// The report of `view`.
pub fn view_report(name: &str, scene: &Scene, views: &[View]) -> String {
    let mut out = String::new();
    let size = scene_size(scene);
    let _ = writeln!(
        out,
        "Scene {name}: the light (polygon 0) seen through {} hole(s) from {} point(s)",
        scene.polygons().len().saturating_sub(1),
        views.len()
    );
    for (i, v) in views.iter().enumerate() {
        let _ = writeln!(out);
        let what = match v.region {
            Region::Umbra => "umbra, sees none of the light".to_string(),
            Region::Antiumbra => "antiumbra, sees all of the light".to_string(),
            Region::Antipenumbra if v.visible.len() < 3 => format!(
                "antipenumbra, sees only {} of the light (grazing)",
                if v.visible.len() == 1 {
                    "a point"
                } else {
                    "a segment"
                }
            ),
            Region::Antipenumbra => format!(
                "antipenumbra, sees {}% of the light",
                num(100.0 * v.fraction)
            ),
        };
        let _ = writeln!(out, "Point {i} {}: {what}", point(v.point, size));
        if v.visible.is_empty() {
            continue;
        }
        let _ = writeln!(
            out,
            "  visible part: {} corner(s), in the light's oriented order; each side lies on \
             the plane through the point and the edge named",
            v.visible.len()
        );
        let mut rows = vec![[
            "corner".to_string(),
            "at".to_string(),
            "what".to_string(),
            "next side on".to_string(),
        ]];
        for (j, (&p, c)) in v.visible.iter().zip(&v.corners).enumerate() {
            let what = match *c {
                Corner::LightVertex { vertex } => format!("light vertex {vertex}"),
                Corner::Meet { edges: [g, h] } => {
                    let (pg, ph) = (scene.edges()[g].polygon, scene.edges()[h].polygon);
                    let kind = if pg == 0 || ph == 0 {
                        "on a light side"
                    } else if pg == ph {
                        "a hole vertex"
                    } else {
                        "apparent crossing"
                    };
                    format!(
                        "edges {} and {} ({kind})",
                        edge_label(scene, g),
                        edge_label(scene, h)
                    )
                }
            };
            let side = v
                .aspect
                .get(j)
                .map(|a| {
                    format!(
                        "{} ({})",
                        edge_label(scene, a.edge),
                        if a.polygon == 0 { "light" } else { "hole" }
                    )
                })
                .unwrap_or_default();
            rows.push([j.to_string(), point(p, size), what, side]);
        }
        table(&mut out, &rows);
    }
    out
}

/// An edge as `polygon:index`.
fn edge_label(scene: &Scene, id: usize) -> String {
    match scene.edges().get(id) {
        Some(e) => format!("{}:{}", e.polygon, e.index),
        None => format!("#{id}"),
    }
}

/// The name of the faces of dimension `d`.
fn face_name(d: usize) -> String {
    match d {
        0 => "vertices".to_string(),
        1 => "edges".to_string(),
        d => format!("{d}-faces"),
    }
}

/// The largest absolute input coordinate.
fn scene_size(scene: &Scene) -> f64 {
    scene
        .polygons()
        .iter()
        .flatten()
        .flatten()
        .fold(0.0f64, |m, x| m.max(x.abs()))
}

/// `(x, y, z)` with each coordinate to six significant digits; coordinates
/// below `1e-12 * size` (rounding noise of constructed points in a scene of
/// that size) print as 0.
fn point(p: [f64; 3], size: f64) -> String {
    let c = |x: f64| {
        if x.abs() <= 1e-12 * size {
            "0".to_string()
        } else {
            num(x)
        }
    };
    format!("({}, {}, {})", c(p[0]), c(p[1]), c(p[2]))
}

/// A number to six significant digits, without trailing zeros.
fn num(x: f64) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    if !x.is_finite() {
        return x.to_string();
    }
    let exp = x.abs().log10().floor() as i32;
    if (-4..6).contains(&exp) {
        let decimals = (5 - exp).max(0) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        if s == "-0" {
            "0".to_string()
        } else {
            s
        }
    } else {
        format!("{x:.5e}")
    }
}

/// Writes rows as aligned columns: the first is right-aligned, the rest left.
fn table<const N: usize>(out: &mut String, rows: &[[String; N]]) {
    let mut width = [0usize; N];
    for row in rows {
        for (w, cell) in width.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    for row in rows {
        let mut line = String::from("  ");
        for (i, cell) in row.iter().enumerate() {
            let pad = width[i] - cell.chars().count();
            if i == 0 {
                line.push_str(&" ".repeat(pad));
                line.push_str(cell);
            } else {
                line.push_str("  ");
                line.push_str(cell);
                line.push_str(&" ".repeat(pad));
            }
        }
        let _ = writeln!(out, "{}", line.trim_end());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(num(0.0), "0");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(1.0), "1");
        assert_eq!(num(0.5), "0.5");
        assert_eq!(num(-2.25), "-2.25");
        assert_eq!(num(1.0 / 3.0), "0.333333");
        assert_eq!(num(123456.0), "123456");
        assert_eq!(num(1234567.0), "1.23457e6");
        assert_eq!(num(12345.6), "12345.6");
        assert_eq!(num(1e-7), "1.00000e-7");
        assert_eq!(point([1.0, 0.0, 2.5], 3.0), "(1, 0, 2.5)");
        assert_eq!(point([1.0, -1.1e-16, 2.5], 3.0), "(1, 0, 2.5)");
        assert_eq!(point([1.0, -1.1e-16, 2.5], 1e-6), "(1, -1.10000e-16, 2.5)");
    }

    #[test]
    fn tables_align() {
        let mut out = String::new();
        table(
            &mut out,
            &[
                ["id".to_string(), "kind".to_string()],
                ["10".to_string(), "VEE".to_string()],
                ["3".to_string(), "4E".to_string()],
            ],
        );
        assert_eq!(out, "  id  kind\n  10  VEE\n   3  4E\n");
    }
}
