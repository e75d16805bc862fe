//! 3D export of a computed scene: the polygons, the extremal stabbing lines
//! and the extremal swaths as triangle meshes, written as glTF 2.0 (`.glb`,
//! `.gltf`, see [`gltf`]) or Wavefront OBJ with a material library (see
//! [`obj`]).
//!
//! [`Model::build`] turns a scene and its [`Computation`] into named
//! [`Part`]s, each a triangle mesh with one [`Material`]:
//!
//! * `light` (polygon 0) and `hole i` (polygon `i`): fans over the polygons'
//!   vertices;
//! * `line i KIND` (for example `line 7 VEE`): each extremal stabbing line as
//!   a thin triangular prism ([`ExportOptions::line_width`]);
//! * `swath i KIND CLASS` (for example `swath 12 EEE penumbral`): each swath as
//!   a ruled strip, triangulated between consecutive stabbing lines along the
//!   swath ([`crate::Swath::line_at`], [`ExportOptions::strips`] of them), from
//!   its first end line to its last. A two-parameter family (degenerate input)
//!   has no arc; its strip runs around the ring of its vertex lines.
//!
//! Lines and strips are truncated to a depth range: from
//! [`ExportOptions::behind`] before the light's plane to
//! [`ExportOptions::depth`] beyond the last hole's plane (distances along the
//! planes' normals, in scene units).
//!
//! Materials distinguish the light from the holes, the kinds of extremal line
//! (VV, VEE, 4E, degenerate), and the swaths by class (penumbral: warm
//! colours; internal: cool colours) and kind (VE, EEE, degenerate). Every
//! surface is meant to be seen from both sides (glTF `doubleSided`).
//!
//! Coordinates are the scene's, converted to `f32` (glTF's vertex type); the
//! geometry is an `f64` construction for viewing, not for decisions.
//!
//! ```
//! use antipenumbra::export::{gltf, obj, ExportOptions, Model};
//! use antipenumbra::{compute, Scene};
//! let scene = Scene::from_polygons(vec![
//!     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
//!     vec![[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0]],
//! ])
//! .unwrap();
//! let computation = compute(&scene);
//! let options = ExportOptions { depth: Some(2.0), ..ExportOptions::default() };
//! let model = Model::build(&scene, &computation, &options).unwrap();
//! assert_eq!(model.parts[0].name, "light");
//! let glb: Vec<u8> = gltf::to_glb(&model);
//! assert_eq!(&glb[0..4], b"glTF");
//! let (obj_text, mtl_text) = obj::to_obj(&model, "scene.mtl");
//! assert!(obj_text.contains("o hole 1") && mtl_text.contains("newmtl light"));
//! ```

pub mod gltf;
pub mod obj;

use std::fmt;

use crate::scene::Scene;
use crate::stabbing::{Computation, LineKind};
use crate::swath::{Swath, SwathClass, SwathKind};
use crate::vec3::{add, cross, dot, scale, sub, unit};

/// Options of the export; [`ExportOptions::default`] gives the documented
/// defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOptions {
    /// How far beyond the last hole's plane lines and swaths are drawn (scene
    /// units, positive). `None`: twice the scene's extent along the last
    /// hole's normal, as the antiumbra of `antipenumbra compute`.
    pub depth: Option<f64>,
    /// How far before the light's plane lines and swaths start (scene units,
    /// non-negative; default 0: they start on the light).
    pub behind: f64,
    /// Width of the prisms drawn for extremal lines (scene units, positive).
    /// `None`: 0.3% of the scene's size.
    pub line_width: Option<f64>,
    /// Number of strips (quads between consecutive stabbing lines) per swath,
    /// at least 1 (default 32).
    pub strips: usize,
    /// Number of quads along each line of a strip, at least 1 (default 4).
    pub segments: usize,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            depth: None,
            behind: 0.0,
            line_width: None,
            strips: 32,
            segments: 4,
        }
    }
}

/// Bad export options or a model too large for 32-bit indices.
#[derive(Debug, Clone, PartialEq)]
pub enum ExportError {
    /// An option is out of range: its name and what is wrong.
    Option(&'static str, String),
    /// More than `u32::MAX` vertices in one part.
    TooLarge(String),
}

impl fmt::Display for ExportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExportError::Option(name, what) => write!(f, "export option {name}: {what}"),
            ExportError::TooLarge(part) => {
                write!(f, "part {part:?} has too many vertices for 32-bit indices")
            }
        }
    }
}

impl std::error::Error for ExportError {}

/// What a part shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PartKind {
    /// The light source, polygon 0.
    Light,
    /// Hole `i` (polygon `i ≥ 1`).
    Hole(usize),
    /// Extremal stabbing line `id` (index into
    /// [`Computation::extremal_lines`]).
    Line {
        /// Index of the line.
        id: usize,
        /// Its kind.
        kind: LineKind,
    },
    /// Swath `id` (index into [`Computation::swaths`]).
    Swath {
        /// Index of the swath.
        id: usize,
        /// Its kind.
        kind: SwathKind,
        /// Its class.
        class: SwathClass,
    },
}

/// A material: a name (no spaces) and an RGBA colour (linear, alpha < 1 for
/// see-through surfaces), with an emissive colour for the light.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name, unique within a model, without spaces (for OBJ/MTL).
    pub name: &'static str,
    /// Base colour, linear RGBA in `[0, 1]`.
    pub color: [f32; 4],
    /// Emitted colour, linear RGB (black except for the light).
    pub emissive: [f32; 3],
}

/// The fixed palette; [`material_of`] picks from it.
pub const MATERIALS: [Material; 15] = [
    mat("light", [1.0, 0.78, 0.15, 1.0], [1.0, 0.75, 0.1]),
    mat("hole", [0.45, 0.6, 0.85, 0.45], [0.0; 3]),
    mat("line_VV", [0.8, 0.05, 0.05, 1.0], [0.0; 3]),
    mat("line_VEE", [0.08, 0.08, 0.12, 1.0], [0.0; 3]),
    mat("line_4E", [0.6, 0.0, 0.7, 1.0], [0.0; 3]),
    mat("line_degenerate", [0.45, 0.45, 0.45, 1.0], [0.0; 3]),
    mat("swath_penumbral_VE", [0.95, 0.55, 0.2, 0.8], [0.0; 3]),
    mat("swath_penumbral_EEE", [0.85, 0.2, 0.25, 0.8], [0.0; 3]),
    mat(
        "swath_penumbral_degenerate",
        [0.75, 0.6, 0.45, 0.8],
        [0.0; 3],
    ),
    mat("swath_internal_VE", [0.3, 0.7, 0.6, 0.5], [0.0; 3]),
    mat("swath_internal_EEE", [0.25, 0.4, 0.85, 0.5], [0.0; 3]),
    mat("swath_internal_degenerate", [0.55, 0.6, 0.7, 0.5], [0.0; 3]),
    // spare entries for callers that recolour parts (figures by component)
    mat("component_a", [0.9, 0.35, 0.2, 0.85], [0.0; 3]),
    mat("component_b", [0.2, 0.5, 0.9, 0.85], [0.0; 3]),
    mat("component_c", [0.3, 0.75, 0.3, 0.85], [0.0; 3]),
];

const fn mat(name: &'static str, color: [f32; 4], emissive: [f32; 3]) -> Material {
    Material {
        name,
        color,
        emissive,
    }
}

/// The index into [`MATERIALS`] of a part of the given kind.
pub fn material_of(kind: PartKind) -> usize {
    match kind {
        PartKind::Light => 0,
        PartKind::Hole(_) => 1,
        PartKind::Line { kind, .. } => match kind {
            LineKind::VV => 2,
            LineKind::VEE => 3,
            LineKind::FourE => 4,
            LineKind::Degenerate => 5,
        },
        PartKind::Swath { kind, class, .. } => {
            let k = match kind {
                SwathKind::VE => 0,
                SwathKind::EEE => 1,
                SwathKind::Degenerate => 2,
            };
            match class {
                SwathClass::Penumbral => 6 + k,
                SwathClass::Internal => 9 + k,
            }
        }
    }
}

/// The human-readable name of a part: `light`, `hole 2`, `line 7 VEE`,
/// `swath 12 EEE penumbral`.
pub fn part_name(kind: PartKind) -> String {
    match kind {
        PartKind::Light => "light".to_string(),
        PartKind::Hole(i) => format!("hole {i}"),
        PartKind::Line { id, kind } => format!("line {id} {}", kind.name()),
        PartKind::Swath { id, kind, class } => {
            format!("swath {id} {} {}", kind.name(), class.name())
        }
    }
}

/// One named triangle mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Its name ([`part_name`]).
    pub name: String,
    /// What it shows.
    pub kind: PartKind,
    /// Index into [`MATERIALS`].
    pub material: usize,
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Triangles as indices into `positions`; none has zero area in `f32`.
    pub triangles: Vec<[u32; 3]>,
}

/// The exported scene: parts in the order light, holes, lines (by id),
/// swaths (by id). Parts without triangles are left out.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The parts.
    pub parts: Vec<Part>,
}

impl Model {
    /// Builds the model of `scene` and its computation (see the [module
    /// documentation](self)). `computation` must be
    /// [`crate::compute`]`(scene)`.
    pub fn build(
        scene: &Scene,
        computation: &Computation,
        options: &ExportOptions,
    ) -> Result<Model, ExportError> {
        let range = Range::new(scene, options)?;
        let width = match options.line_width {
            None => 0.003 * scene_size(scene),
            Some(w) if w > 0.0 && w.is_finite() => w,
            Some(w) => {
                return Err(ExportError::Option(
                    "line_width",
                    format!("{w} is not a positive finite width"),
                ))
            }
        };
        if options.strips == 0 {
            return Err(ExportError::Option("strips", "must be at least 1".into()));
        }
        if options.segments == 0 {
            return Err(ExportError::Option("segments", "must be at least 1".into()));
        }
        let mut parts = Vec::new();
        for p in 0..scene.polygon_count() {
            let kind = if p == 0 {
                PartKind::Light
            } else {
                PartKind::Hole(p)
            };
            let mut mesh = Mesh::default();
            let vs = scene.oriented_vertices(p);
            let first = mesh.vertex(vs[0]);
            let mut prev = mesh.vertex(vs[1]);
            for &v in &vs[2..] {
                let cur = mesh.vertex(v);
                mesh.triangle(first, prev, cur);
                prev = cur;
            }
            push(&mut parts, kind, mesh)?;
        }
        for (id, line) in computation.extremal_lines.iter().enumerate() {
            let kind = PartKind::Line {
                id,
                kind: line.kind,
            };
            let mut mesh = Mesh::default();
            if let Some([a, b]) = range.segment(line.through) {
                mesh.prism(a, b, width);
            }
            push(&mut parts, kind, mesh)?;
        }
        for (id, swath) in computation.swaths.iter().enumerate() {
            let kind = PartKind::Swath {
                id,
                kind: swath.kind,
                class: swath.class,
            };
            let rulings = swath_rulings(scene, computation, swath, options.strips);
            let mut mesh = Mesh::default();
            let segs: Vec<[[f64; 3]; 2]> =
                rulings.iter().filter_map(|&th| range.segment(th)).collect();
            mesh.ruled_strip(&segs, options.segments, swath.family);
            push(&mut parts, kind, mesh)?;
        }
        Ok(Model { parts })
    }

    /// The indices into [`MATERIALS`] used by some part, ascending.
    pub fn used_materials(&self) -> Vec<usize> {
        let mut used: Vec<usize> = self.parts.iter().map(|p| p.material).collect();
        used.sort_unstable();
        used.dedup();
        used
    }

    /// The numbers of vertices and of triangles over all parts.
    pub fn counts(&self) -> (usize, usize) {
        self.parts.iter().fold((0, 0), |(v, t), p| {
            (v + p.positions.len(), t + p.triangles.len())
        })
    }

    /// The smallest box holding every vertex: `(min, max)`, or `None` for an
    /// empty model.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let mut it = self.parts.iter().flat_map(|p| p.positions.iter());
        let first = *it.next()?;
        Some(it.fold((first, first), |(lo, hi), p| {
            (
                std::array::from_fn(|j| lo[j].min(p[j])),
                std::array::from_fn(|j| hi[j].max(p[j])),
            )
        }))
    }
}

fn push(parts: &mut Vec<Part>, kind: PartKind, mesh: Mesh) -> Result<(), ExportError> {
    if mesh.triangles.is_empty() {
        return Ok(());
    }
    let name = part_name(kind);
    if mesh.positions.len() > u32::MAX as usize {
        return Err(ExportError::TooLarge(name));
    }
    parts.push(Part {
        name,
        kind,
        material: material_of(kind),
        positions: mesh.positions,
        triangles: mesh.triangles,
    });
    Ok(())
}

/// The stabbing lines along a swath, as crossings of the first and last
/// polygon planes: `strips + 1` lines from `ends[0]` to `ends[1]` for an arc
/// (the ends are the exact extremal lines' points); the ring of vertex lines
/// for a two-parameter family.
pub fn swath_rulings(
    scene: &Scene,
    computation: &Computation,
    swath: &Swath,
    strips: usize,
) -> Vec<[[f64; 3]; 2]> {
    let lines = &computation.extremal_lines;
    if swath.arc.is_none() {
        return swath.ends.iter().map(|&l| lines[l].through).collect();
    }
    let strips = strips.max(1);
    let mut out = Vec::with_capacity(strips + 1);
    out.push(lines[swath.ends[0]].through);
    for k in 1..strips {
        if let Some((_, th)) = swath.line_at(scene, k as f64 / strips as f64) {
            out.push(th);
        }
    }
    out.push(lines[swath.ends[swath.ends.len() - 1]].through);
    out
}

/// The largest extent of the scene's bounding box.
fn scene_size(scene: &Scene) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in scene.polygons().iter().flatten() {
        for j in 0..3 {
            lo[j] = lo[j].min(v[j]);
            hi[j] = hi[j].max(v[j]);
        }
    }
    let s = (0..3).map(|j| hi[j] - lo[j]).fold(0.0, f64::max);
    if s > 0.0 && s.is_finite() {
        s
    } else {
        1.0
    }
}

/// The default depth: twice the scene's extent along the last hole's normal.
pub fn default_depth(scene: &Scene) -> f64 {
    let n = unit(scene.plane(scene.polygon_count() - 1).1);
    let (lo, hi) = scene
        .polygons()
        .iter()
        .flatten()
        .map(|p| dot(n, *p))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
            (lo.min(d), hi.max(d))
        });
    let extent = hi - lo;
    if extent > 0.0 && extent.is_finite() {
        2.0 * extent
    } else {
        1.0
    }
}

/// The depth range: unit normals of the light's and the last hole's planes.
struct Range {
    n0: [f64; 3],
    nl: [f64; 3],
    behind: f64,
    depth: f64,
}

impl Range {
    fn new(scene: &Scene, options: &ExportOptions) -> Result<Range, ExportError> {
        let depth = match options.depth {
            None => default_depth(scene),
            Some(d) if d > 0.0 && d.is_finite() => d,
            Some(d) => {
                return Err(ExportError::Option(
                    "depth",
                    format!("{d} is not a positive finite depth"),
                ))
            }
        };
        let behind = options.behind;
        if !(behind >= 0.0 && behind.is_finite()) {
            return Err(ExportError::Option(
                "behind",
                format!("{behind} is not a non-negative finite distance"),
            ));
        }
        Ok(Range {
            n0: unit(scene.plane(0).1),
            nl: unit(scene.plane(scene.polygon_count() - 1).1),
            behind,
            depth,
        })
    }

    /// The drawn segment of the line through `a` (on the light's plane) and
    /// `b` (on the last hole's plane).
    fn segment(&self, [a, b]: [[f64; 3]; 2]) -> Option<[[f64; 3]; 2]> {
        let d = sub(b, a);
        let (s0, sl) = (dot(self.n0, d).abs(), dot(self.nl, d).abs());
        if !(s0 > 0.0 && sl > 0.0) {
            return None;
        }
        let (t0, t1) = (-self.behind / s0, 1.0 + self.depth / sl);
        let p = |t: f64| add(a, scale(d, t));
        let seg = [p(t0), p(t1)];
        seg.iter().flatten().all(|x| x.is_finite()).then_some(seg)
    }
}

/// A triangle mesh under construction.
#[derive(Default)]
struct Mesh {
    positions: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
}

impl Mesh {
    fn vertex(&mut self, p: [f64; 3]) -> u32 {
        self.positions.push(p.map(|x| x as f32));
        (self.positions.len() - 1) as u32
    }

    /// Adds a triangle unless it has zero area in `f32` coordinates.
    fn triangle(&mut self, a: u32, b: u32, c: u32) {
        let p = |i: u32| self.positions[i as usize].map(f64::from);
        let n = cross(sub(p(b), p(a)), sub(p(c), p(a)));
        if n != [0.0; 3] && n.iter().all(|x| x.is_finite()) {
            self.triangles.push([a, b, c]);
        }
    }

    /// A triangular prism of width `w` around the segment `a`–`b`.
    fn prism(&mut self, a: [f64; 3], b: [f64; 3], w: f64) {
        let d = unit(sub(b, a));
        // a unit vector perpendicular to d
        let k = (0..3)
            .min_by(|&i, &j| d[i].abs().total_cmp(&d[j].abs()))
            .unwrap_or(0);
        let mut e = [0.0; 3];
        e[k] = 1.0;
        let u = unit(cross(d, e));
        let v = cross(d, u);
        let r = 0.5 * w;
        let ring: Vec<[f64; 3]> = (0..3)
            .map(|i| {
                let ang = i as f64 * std::f64::consts::TAU / 3.0;
                add(scale(u, r * ang.cos()), scale(v, r * ang.sin()))
            })
            .collect();
        let base = self.positions.len() as u32;
        for o in &ring {
            self.vertex(add(a, *o));
        }
        for o in &ring {
            self.vertex(add(b, *o));
        }
        for i in 0..3u32 {
            let j = (i + 1) % 3;
            self.triangle(base + i, base + j, base + 3 + j);
            self.triangle(base + i, base + 3 + j, base + 3 + i);
        }
        self.triangle(base, base + 2, base + 1);
        self.triangle(base + 3, base + 4, base + 5);
    }

    /// Quads between consecutive segments, `segments` of them along each;
    /// `closed` joins the last segment to the first.
    fn ruled_strip(&mut self, segs: &[[[f64; 3]; 2]], segments: usize, closed: bool) {
        if segs.len() < 2 {
            return;
        }
        let m = segments;
        let base = self.positions.len() as u32;
        for [a, b] in segs {
            for j in 0..=m {
                self.vertex(add(*a, scale(sub(*b, *a), j as f64 / m as f64)));
            }
        }
        let at = |k: usize, j: usize| base + (k * (m + 1) + j) as u32;
        let n = segs.len();
        let quads = if closed && n > 2 { n } else { n - 1 };
        for k in 0..quads {
            let k1 = (k + 1) % n;
            for j in 0..m {
                self.triangle(at(k, j), at(k1, j), at(k1, j + 1));
                self.triangle(at(k, j), at(k1, j + 1), at(k, j + 1));
            }
        }
    }
}
