//! `antipenumbra receiver`: the traces of every extremal swath on a receiver
//! plane beyond the last hole (the library's [`antipenumbra::receiver`]).
//!
//! ```text
//! antipenumbra receiver SCENE.json --plane X,Y,Z,NX,NY,NZ [--extent U0,V0,U1,V1]
//!                       [--tolerance T] [--arrangement] [--mesh OUT.obj]
//!                       [--format text|json]
//! ```
//!
//! `--extent` clips the traces, and bounds the arrangement, to a rectangle of
//! plane coordinates. `--arrangement` adds the faces of constant aspect
//! ([`antipenumbra::arrangement`]); `--mesh` writes the lit region's
//! conforming triangle mesh as OBJ, one group `face_<id>` per face.
//!
//! `--format json` prints one document:
//!
//! ```text
//! {"plane":  {"point": [x, y, z], "normal": [nx, ny, nz],
//!             "frame": {"origin": [x, y, z], "u": [..], "v": [..], "normal": [..]}},
//!  "tolerance": t,
//!  "curves": [{"swath": id, "kind": "VE" | "EEE" | "degenerate",
//!              "class": "penumbral" | "internal",
//!              "conic": [a, b, c, d, e, f] | "segment" | "region",
//!              "ends": [line id, line id] | null,
//!              "points": [[x, y, z], ...], "plane_points": [[x, y], ...]}, ...],
//!  "summary": {"curves": k, "segments": s, "conics": c, "regions": r,
//!              "penumbral": p, "internal": i, "points": total},
//!  "arrangement": {"extent": [u0, v0, u1, v1],
//!                  "faces": [{"id": 0, "region": "umbra" | "antipenumbra" | "antiumbra",
//!                             "lit": true, "aspect": [{"edge": e, "polygon": p}, ...],
//!                             "fraction": f, "sample": [x, y, z], "area": a,
//!                             "triangles": t, "consistent": true, "sample_clearance": c,
//!                             "boundary": [[[x, y, z], ...], ...]}, ...],
//!                  "vertices": V, "triangles": T, "lit_triangles": L,
//!                  "constraint_edges": C}}      (with --arrangement or --mesh)
//! ```
//!
//! * `aspect`: the generator edges bounding the visible light polygon at the
//!   face's `sample` point, in the polygon's order (as in `view`); `consistent`
//!   tells whether further sample points of the face agree; `sample_clearance`
//!   bounds the sample's distance to the face's boundary from below (beyond
//!   `tolerance`, the sample is on the right side of every true curve). `boundary` gives
//!   the face's outline as closed loops (first point not repeated),
//!   counter-clockwise around the face in plane coordinates, holes clockwise.
//!
//! * `frame`: plane coordinates of a point `X` are `(u · (X − origin), v · (X −
//!   origin))`; `conic` is `a x² + b xy + c y² + d x + e y + f = 0` in them.
//! * `ends`: the extremal stabbing lines (ids as in `compute`) whose crossings
//!   are the first and last points; `null` for a region or a clipped piece.
//! * `points`: a polyline within `tolerance` (scene units; default `1e-4` of the
//!   scene's bounding-box diagonal) of the true curve.

use std::path::PathBuf;

use antipenumbra::arrangement::{arrangement, Arrangement};
use antipenumbra::receiver::{traces, ReceiverPlane, TraceCurve, TraceOptions, Traces};
use anyhow::Context as _;
use serde::Serialize;

use crate::{load_scene, to_json, Format, InputError};

/// Arguments of `receiver`.
#[derive(Debug, clap::Args)]
pub struct ReceiverArgs {
    /// Scene file, `{"polygons": [[[x, y, z], ...], ...]}` with the light
    /// source first; `-` reads standard input.
    #[arg(value_name = "SCENE.json")]
    pub scene: PathBuf,

    /// The receiver plane: a point and a normal pointing away from the light,
    /// six comma-separated numbers.
    #[arg(long, value_name = "X,Y,Z,NX,NY,NZ", value_parser = parse_plane, allow_hyphen_values = true)]
    pub plane: ReceiverPlane,

    /// Clip the traces to this rectangle of plane coordinates.
    #[arg(long, value_name = "U0,V0,U1,V1", value_parser = parse_extent, allow_hyphen_values = true)]
    pub extent: Option<[f64; 4]>,

    /// Largest distance of a polyline chord from its curve (scene units).
    #[arg(long, value_name = "T")]
    pub tolerance: Option<f64>,

    /// Also compute the arrangement of the traces: its faces of constant
    /// aspect (inside the extent, by default the traces' bounding box padded
    /// by a tenth).
    #[arg(long)]
    pub arrangement: bool,

    /// Write the lit region's triangle mesh, conforming to every trace, as
    /// Wavefront OBJ (implies `--arrangement`).
    #[arg(long, value_name = "OUT.obj")]
    pub mesh: Option<PathBuf>,

    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

fn parse_numbers<const N: usize>(s: &str, what: &str, example: &str) -> Result<[f64; N], String> {
    let bad = || {
        format!(
            "{s:?} is not {what}: expected {N} comma-separated finite numbers, such as {example}"
        )
    };
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(bad());
    }
    let mut out = [0.0; N];
    for (c, part) in out.iter_mut().zip(&parts) {
        *c = part.parse::<f64>().map_err(|_| bad())?;
        if !c.is_finite() {
            return Err(bad());
        }
    }
    Ok(out)
}

/// Parses `X,Y,Z,NX,NY,NZ`.
pub fn parse_plane(s: &str) -> Result<ReceiverPlane, String> {
    let v: [f64; 6] = parse_numbers(s, "a plane", "0,0,5,0,0,1")?;
    Ok(ReceiverPlane {
        point: [v[0], v[1], v[2]],
        normal: [v[3], v[4], v[5]],
    })
}

/// Parses `U0,V0,U1,V1`.
pub fn parse_extent(s: &str) -> Result<[f64; 4], String> {
    parse_numbers(s, "an extent", "-2,-2,2,2")
}

#[derive(Serialize)]
struct FrameDoc {
    origin: [f64; 3],
    u: [f64; 3],
    v: [f64; 3],
    normal: [f64; 3],
}

#[derive(Serialize)]
struct PlaneDoc {
    point: [f64; 3],
    normal: [f64; 3],
    frame: FrameDoc,
}

#[derive(Serialize)]
#[serde(untagged)]
enum ConicDoc {
    Conic([f64; 6]),
    Named(&'static str),
}

#[derive(Serialize)]
struct CurveDoc {
    swath: usize,
    kind: &'static str,
    class: &'static str,
    conic: ConicDoc,
    ends: Option<[usize; 2]>,
    points: Vec<[f64; 3]>,
    plane_points: Vec<[f64; 2]>,
}

#[derive(Serialize, Default)]
struct SummaryDoc {
    curves: usize,
    segments: usize,
    conics: usize,
    regions: usize,
    penumbral: usize,
    internal: usize,
    points: usize,
}

#[derive(Serialize)]
struct ReceiverDoc {
    plane: PlaneDoc,
    tolerance: f64,
    curves: Vec<CurveDoc>,
    summary: SummaryDoc,
    #[serde(skip_serializing_if = "Option::is_none")]
    arrangement: Option<ArrangementDoc>,
}

#[derive(Serialize)]
struct AspectDoc {
    edge: usize,
    polygon: usize,
}

#[derive(Serialize)]
struct FaceDoc {
    id: usize,
    region: &'static str,
    lit: bool,
    aspect: Vec<AspectDoc>,
    fraction: f64,
    sample: [f64; 3],
    area: f64,
    triangles: usize,
    consistent: bool,
    sample_clearance: f64,
    boundary: Vec<Vec<[f64; 3]>>,
}

#[derive(Serialize)]
struct ArrangementDoc {
    extent: [f64; 4],
    faces: Vec<FaceDoc>,
    vertices: usize,
    triangles: usize,
    lit_triangles: usize,
    constraint_edges: usize,
}

fn arrangement_doc(a: &Arrangement) -> ArrangementDoc {
    ArrangementDoc {
        extent: a.extent,
        faces: a
            .faces
            .iter()
            .enumerate()
            .map(|(id, f)| FaceDoc {
                id,
                region: f.region.name(),
                lit: f.lit(),
                aspect: f
                    .aspect
                    .iter()
                    .map(|e| AspectDoc {
                        edge: e.edge,
                        polygon: e.polygon,
                    })
                    .collect(),
                fraction: f.fraction,
                sample: f.sample,
                area: f.area,
                triangles: f.triangles.len(),
                consistent: f.consistent,
                sample_clearance: f.sample_clearance,
                boundary: f
                    .boundary
                    .iter()
                    .map(|l| l.iter().map(|&v| a.vertices[v]).collect())
                    .collect(),
            })
            .collect(),
        vertices: a.vertices.len(),
        triangles: a.triangles.len(),
        lit_triangles: a.lit_triangles().count(),
        constraint_edges: a.constraint_edges.len(),
    }
}

fn summary(t: &Traces) -> SummaryDoc {
    let mut s = SummaryDoc {
        curves: t.curves.len(),
        ..SummaryDoc::default()
    };
    for c in &t.curves {
        match c.curve {
            TraceCurve::Segment => s.segments += 1,
            TraceCurve::Conic(_) => s.conics += 1,
            TraceCurve::Region => s.regions += 1,
        }
        match c.class {
            antipenumbra::SwathClass::Penumbral => s.penumbral += 1,
            antipenumbra::SwathClass::Internal => s.internal += 1,
        }
        s.points += c.points.len();
    }
    s
}

fn doc(t: &Traces, a: Option<&Arrangement>) -> ReceiverDoc {
    ReceiverDoc {
        plane: PlaneDoc {
            point: t.plane.point,
            normal: t.plane.normal,
            frame: FrameDoc {
                origin: t.frame.origin,
                u: t.frame.u,
                v: t.frame.v,
                normal: t.frame.normal,
            },
        },
        tolerance: t.tolerance,
        curves: t
            .curves
            .iter()
            .map(|c| CurveDoc {
                swath: c.swath,
                kind: c.kind.name(),
                class: c.class.name(),
                conic: match c.curve {
                    TraceCurve::Segment => ConicDoc::Named("segment"),
                    TraceCurve::Region => ConicDoc::Named("region"),
                    TraceCurve::Conic(k) => ConicDoc::Conic(k),
                },
                ends: c.end_lines,
                points: c.points.clone(),
                plane_points: c.plane_points.clone(),
            })
            .collect(),
        summary: summary(t),
        arrangement: a.map(arrangement_doc),
    }
}

fn g(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    if s == "-0" {
        "0".to_string()
    } else {
        s
    }
}

fn arrangement_report(a: &Arrangement) -> String {
    use std::collections::BTreeSet;
    let lit = a.faces.iter().filter(|f| f.lit()).count();
    let aspects: BTreeSet<Vec<usize>> = a
        .faces
        .iter()
        .filter(|f| f.lit())
        .map(|f| f.aspect_set())
        .collect();
    let inconsistent = a.faces.iter().filter(|f| !f.consistent).count();
    format!(
        "\nArrangement in u ∈ [{}, {}], v ∈ [{}, {}]\n  {} faces: {} lit ({} distinct aspects), {} unlit; {} inconsistent\n  \
         conforming mesh: {} vertices, {} triangles ({} lit), {} constraint edges\n",
        g(a.extent[0]),
        g(a.extent[2]),
        g(a.extent[1]),
        g(a.extent[3]),
        a.faces.len(),
        lit,
        aspects.len(),
        a.faces.len() - lit,
        inconsistent,
        a.vertices.len(),
        a.triangles.len(),
        a.lit_triangles().count(),
        a.constraint_edges.len()
    )
}

fn text_report(name: &str, t: &Traces) -> String {
    use std::fmt::Write as _;
    let s = summary(t);
    let mut out = String::new();
    let f = &t.frame;
    let v3 = |v: [f64; 3]| format!("({}, {}, {})", g(v[0]), g(v[1]), g(v[2]));
    let _ = writeln!(
        out,
        "Receiver traces of {name} on the plane through {} with normal {}",
        v3(t.plane.point),
        v3(t.plane.normal)
    );
    let _ = writeln!(
        out,
        "  plane coordinates: origin {}, u = {}, v = {}",
        v3(f.origin),
        v3(f.u),
        v3(f.v)
    );
    let _ = writeln!(
        out,
        "  {} curves: {} penumbral, {} internal; {} segments, {} conic arcs, {} regions",
        s.curves, s.penumbral, s.internal, s.segments, s.conics, s.regions
    );
    let _ = writeln!(
        out,
        "  {} polyline points in all (chords within {} of the curves)",
        s.points,
        g(t.tolerance)
    );
    if !t.curves.is_empty() {
        let _ = writeln!(out);
        let _ = writeln!(
            out,
            "  swath  kind        class      shape    points  from (u, v)              to (u, v)"
        );
    }
    for c in &t.curves {
        let a = c.plane_points[0];
        let b = c.plane_points[c.plane_points.len() - 1];
        let shape = match c.curve {
            TraceCurve::Segment => "segment",
            TraceCurve::Conic(_) => "conic",
            TraceCurve::Region => "region",
        };
        let from = format!("({}, {})", g(a[0]), g(a[1]));
        let to = format!("({}, {})", g(b[0]), g(b[1]));
        let _ = writeln!(
            out,
            "  {:>5}  {:<10}  {:<9}  {:<7}  {:>6}  {from:<23}  {to}",
            c.swath,
            c.kind.name(),
            c.class.name(),
            shape,
            c.points.len(),
        );
    }
    out
}

/// Runs `receiver`: the bytes to print.
pub fn run(args: &ReceiverArgs) -> anyhow::Result<Vec<u8>> {
    let (name, scene) = load_scene(&args.scene)?;
    let computation = antipenumbra::compute(&scene);
    let opts = TraceOptions {
        tolerance: args.tolerance,
        extent: args.extent,
    };
    let t = traces(&scene, &computation, &args.plane, &opts)
        .map_err(|e| InputError(format!("{name}: {e}")))?;
    let arr = if args.arrangement || args.mesh.is_some() {
        Some(arrangement(&scene, &t, args.extent).map_err(|e| InputError(format!("{name}: {e}")))?)
    } else {
        None
    };
    if let (Some(path), Some(a)) = (&args.mesh, &arr) {
        std::fs::write(path, a.lit_mesh_obj())
            .with_context(|| format!("cannot write the mesh to {}", path.display()))?;
    }
    Ok(match args.format {
        Format::Text => {
            let mut r = text_report(&name, &t);
            if let Some(a) = &arr {
                r.push_str(&arrangement_report(a));
            }
            if let Some(path) = &args.mesh {
                r.push_str(&format!("  mesh written to {}\n", path.display()));
            }
            r.into_bytes()
        }
        Format::Json => to_json(&doc(&t, arr.as_ref()))?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planes_parse() {
        let p = parse_plane("0, 0,5,0,0,1").unwrap();
        assert_eq!(p.point, [0.0, 0.0, 5.0]);
        assert_eq!(p.normal, [0.0, 0.0, 1.0]);
        assert!(parse_plane("0,0,5").is_err());
        assert!(parse_plane("0,0,5,0,0,inf").is_err());
        assert_eq!(parse_extent("-1,-2,3,4").unwrap(), [-1.0, -2.0, 3.0, 4.0]);
    }
}
