//! The view of the light from a point beyond the last hole (paper, section 8
//! and figure 18).
//!
//! An observer at `X` looks back through the holes at the light. Each hole
//! edge `a→b` and `X` span a plane; the half-space on the hole's side of it
//! "clips" the light, and what remains is a convex polygon of the light's
//! plane: the part of the light that `X` sees. Its edges come from light edges
//! and hole edges, its corners from light vertices, hole vertices and apparent
//! crossings of two hole edges ([`Corner`]). [`view_from`] computes it, which
//! generator edge bounds each of its sides ([`View::aspect`]), its area as a
//! fraction of the light's, and the region of `X` ([`Region`]): *antiumbra*
//! (sees all of the light), *antipenumbra* (sees part of it) or *umbra* (sees
//! none of it).
//!
//! # Semantics
//!
//! Polygons are closed: a light point `L` is seen from `X` when the segment from
//! `L` to `X` meets every closed hole. Equivalently, the directed line from `L`
//! to `X` satisfies `side(L→X, e) ≥ 0` for every directed hole edge `e` (the
//! library's stabbing condition, [`crate::stabbing::exact_stabs`]). A point that
//! sees only a segment or a single point of the light (a grazing view) is in the
//! antipenumbra with fraction `0`; its [`View::visible`] has two or one
//! vertices.
//!
//! # Exactness
//!
//! Every combinatorial decision is an exact sign of a polynomial in the input
//! coordinates and `X`, so the region, the number of visible corners and the
//! aspect (which planes bound the visible polygon, including degenerate views)
//! are exact for the `f64` input as given. Only the reported coordinates of
//! constructed corners and the area fraction are rounded.
//!
//! *Where `X` is.* `X` must lie strictly on the forward side of the last hole's
//! plane ([`ViewError::NotBeyondLastHole`] otherwise, decided by
//! [`Scene::plane_side`]). If `X` is not also strictly forward of every other
//! polygon's plane it sees nothing: every light point is strictly behind that
//! plane `Π`, the last hole strictly in front of it, and `X` on or behind it, so
//! by convexity of the half-space the segment from a light point to `X` cannot
//! reach the last hole. Otherwise the segment from any light point crosses every
//! hole plane exactly once, and it does so inside the hole exactly when the light
//! point lies in the cone from `X` over the hole.
//!
//! *Directions.* Work with directions `d = L − X` from `X`. For every directed
//! generator edge `e = a→b` (light or hole) let `n_e = (a − X) × (b − X)`; the
//! cone from `X` over a polygon is `{d : n_e · d ≥ 0}` over its edges (for a hole
//! edge, `n_e · (L − X) = orient3d(a, b, L, X)`, the sign of `side(L→X, e)`). The
//! cone over the light is pointed (`X` is off the light's plane), so the visible
//! part of the light is empty exactly when the cone
//! `C = {d : n_e · d ≥ 0 for every edge e}` is `{0}`.
//!
//! *The antiumbra test* needs only `orient3d` on input points and `X`: `X` sees
//! all of the light iff every light vertex `v` satisfies `orient3d(a, b, v, X) ≥
//! 0` for every hole edge `a→b` (the constraint is linear in `v`, and the light
//! is the convex hull of its vertices).
//!
//! *The umbra test and the visible polygon.* `C` is computed by clipping the
//! light, as a cyclic list of *symbolic* corners, by the hole-edge half-spaces
//! one after another (Sutherland–Hodgman on the sphere of directions). A corner
//! is a light vertex (direction `v − X`, exact input) or the meeting of two
//! generator planes `g`, `h`, with direction `n_g × n_h` — never a rounded point.
//! The corners run in the light's oriented order (counter-clockwise seen along
//! the lines of sight from the light towards `X`: `det[d_i, d_i+1, d] > 0` for
//! `d` inside), and every side `p→q` lies on a
//! generator plane `g` with `n_g` a positive multiple of `d_p × d_q`. Under that
//! invariant the corner created where a clipping plane `e` crosses the side `p→q`
//! is exactly `n_g × n_e` when leaving the half-space and `n_e × n_g` when
//! entering it (from `(A×B)×C = (A·C)B − (B·C)A`), so no orientation needs to be
//! computed. Clipping needs two predicates:
//!
//! * a light vertex against a plane: `orient3d(a, b, v, X)`, exact (`robust`);
//! * a meeting corner against a plane: the sign of `n_e · (n_g × n_h)`, a
//!   polynomial of degree 6. It is evaluated in midpoint–radius arithmetic
//!   ([`crate::kernel::filter::Ball`]) on differences scaled by a power of two,
//!   and, when the ball contains zero, recomputed exactly with big integers
//!   (every `f64` is an integer times a common power of two).
//!
//! Zero signs are kept (closed semantics). When a clip leaves only corners *on*
//! the clipping plane, the polygon collapses to a segment or a point; both are
//! represented with the same invariant (a segment is a two-sided polygon) and
//! clipped on exactly. `X` is in the umbra iff the clipping leaves nothing.
//!
//! *Why this is exact.* Each step intersects the current cone with one
//! half-space through `X`; on the sphere of directions this is the intersection
//! of a convex spherical polygon (inside an open hemisphere) with a hemisphere,
//! and Sutherland–Hodgman computes it correctly from the signs of its corners
//! alone. The corners are exact symbolic objects and their signs are exact, so
//! the final polygon — in particular whether it is empty — is the exact cone
//! `C`. Rounding enters only (1) inside the filter, whose ball radii bound the
//! error rigorously, so a sign is either certain or recomputed exactly, and
//! (2) in the output: corner coordinates (the point of the light's plane on the
//! corner's direction, or on a light edge) and the area fraction, which are
//! computed after all decisions and never fed back. (`tests/view.rs` checks
//! the region against an independent brute-force oracle: `C ≠ {0}` iff one of
//! the rays `±(n_i × n_j)` over all pairs of planes satisfies every
//! constraint, since a nonzero pointed cone has an extreme ray.)
//!
//! ```
//! use antipenumbra::view::{view_from, Region};
//! use antipenumbra::Scene;
//! let scene = Scene::from_polygons(vec![
//!     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
//!     vec![[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0]],
//! ])
//! .unwrap();
//! // Straight above the middle: the hole's cone covers the whole light.
//! assert_eq!(view_from(&scene, [0.5, 0.5, 2.0]).unwrap().region, Region::Antiumbra);
//! // Off to the side: the plane through X and the hole edge x = 1 cuts the
//! // light at x = 0.5.
//! let v = view_from(&scene, [1.5, 0.5, 2.0]).unwrap();
//! assert_eq!(v.region, Region::Antipenumbra);
//! assert!((v.fraction - 0.5).abs() < 1e-12);
//! assert!(v.aspect.iter().any(|a| a.polygon == 1));
//! ```

use num_bigint::BigInt;

use crate::kernel::filter::Ball;
use crate::kernel::predicates::{orient3d, Sign};
use crate::scene::{Scene, MAX_COORDINATE, MIN_COORDINATE};
use crate::vec3::{cross, dot, sub};

/// Where a point lies with respect to the light seen through the holes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Region {
    /// Sees none of the light.
    Umbra,
    /// Sees part, but not all, of the light.
    Antipenumbra,
    /// Sees all of the light.
    Antiumbra,
}

impl Region {
    /// The name used in JSON output: `umbra`, `antipenumbra` or `antiumbra`.
    pub fn name(self) -> &'static str {
        match self {
            Region::Umbra => "umbra",
            Region::Antipenumbra => "antipenumbra",
            Region::Antiumbra => "antiumbra",
        }
    }
}

/// The generator edge bounding one side of the visible polygon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct AspectEdge {
    /// Global edge id ([`crate::Edge::id`]).
    pub edge: usize,
    /// The edge's polygon: 0 for a light edge, otherwise the hole whose edge,
    /// with the observer, spans the clipping plane.
    pub polygon: usize,
}

/// What a corner of the visible polygon is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Corner {
    /// A vertex of the light, by its input index in polygon 0.
    LightVertex {
        /// Input index of the vertex in polygon 0.
        vertex: usize,
    },
    /// Where two generator planes (each through the observer and a generator
    /// edge) meet the light's plane: `edges` are the global ids of the edges
    /// of the side arriving at the corner and of the side leaving it, in the
    /// polygon's order, when the corner was made (in a degenerate view further
    /// planes may pass through it exactly, and the sides next to it may then
    /// be named by those). Two consecutive edges of one hole meet at a hole
    /// vertex; edges of different holes at an apparent crossing (paper,
    /// figure 18 (iii)); a light edge and a hole edge on the light's boundary.
    Meet {
        /// Global ids of the two generator edges.
        edges: [usize; 2],
    },
}

/// What a point beyond the last hole sees of the light.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// The observer.
    pub point: [f64; 3],
    /// Umbra, antipenumbra or antiumbra (decided exactly).
    pub region: Region,
    /// The visible part of the light: a convex polygon in the light's plane,
    /// vertices in the light's oriented order ([`Scene::oriented_vertices`]).
    /// Empty in the umbra; one or two vertices for a grazing view (a point or
    /// a segment of the light). Constructed corners are rounded.
    pub visible: Vec<[f64; 3]>,
    /// What each vertex of `visible` is, exactly.
    pub corners: Vec<Corner>,
    /// For each side of `visible`, from vertex `i` to vertex `i + 1` (cyclically),
    /// the generator edge whose plane with the observer bounds it. A segment has
    /// two sides (there and back), a point none. When several generator planes
    /// coincide, the earliest is named: light edges first (the light is the
    /// starting polygon), then hole edges by id.
    pub aspect: Vec<AspectEdge>,
    /// Visible area over light area, in `[0, 1]`: exactly `1` in the antiumbra,
    /// exactly `0` in the umbra, strictly below `1` in the antipenumbra
    /// (rounded).
    pub fraction: f64,
}

/// Why a point has no view.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ViewError {
    /// A coordinate is NaN or infinite.
    NonFinite {
        /// 0, 1 or 2 for x, y or z.
        coordinate: usize,
    },
    /// A nonzero coordinate has magnitude outside `[2^-200, 2^200]` (the range
    /// scenes are held to, [`crate::scene::MIN_COORDINATE`]).
    OutOfRange {
        /// 0, 1 or 2 for x, y or z.
        coordinate: usize,
    },
    /// The point is not strictly on the forward side of the last hole's plane.
    NotBeyondLastHole {
        /// The last polygon's index.
        polygon: usize,
        /// Whether it lies exactly in the plane (otherwise behind it).
        on_plane: bool,
    },
}

impl std::fmt::Display for ViewError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        const AXES: [&str; 3] = ["x", "y", "z"];
        match self {
            ViewError::NonFinite { coordinate } => write!(
                f,
                "the {} coordinate of the point is not a finite number",
                AXES[*coordinate % 3]
            ),
            ViewError::OutOfRange { coordinate } => write!(
                f,
                "the {} coordinate of the point is out of range (nonzero magnitudes must lie in [2^-200, 2^200])",
                AXES[*coordinate % 3]
            ),
            ViewError::NotBeyondLastHole { polygon, on_plane } => write!(
                f,
                "the point is not beyond the last hole: it lies {} the plane of polygon {polygon} \
                 (the last hole); views are defined only strictly on its forward side",
                if *on_plane { "in" } else { "behind" }
            ),
        }
    }
}

impl std::error::Error for ViewError {}

/// The view of the light from `x`: the visible polygon, its aspect, the visible
/// fraction and the region, decided exactly (see the [module documentation](self)).
///
/// `x` must be finite, in the scenes' coordinate range and strictly beyond the
/// last hole's plane; otherwise a [`ViewError`] says why.
pub fn view_from(scene: &Scene, x: [f64; 3]) -> Result<View, ViewError> {
    for (c, &v) in x.iter().enumerate() {
        if !v.is_finite() {
            return Err(ViewError::NonFinite { coordinate: c });
        }
        if v != 0.0 && !(MIN_COORDINATE..=MAX_COORDINATE).contains(&v.abs()) {
            return Err(ViewError::OutOfRange { coordinate: c });
        }
    }
    let m = scene.polygon_count();
    match scene.plane_side(m - 1, x) {
        Sign::Positive => {}
        s => {
            return Err(ViewError::NotBeyondLastHole {
                polygon: m - 1,
                on_plane: s == Sign::Zero,
            })
        }
    }
    let umbra = View {
        point: x,
        region: Region::Umbra,
        visible: Vec::new(),
        corners: Vec::new(),
        aspect: Vec::new(),
        fraction: 0.0,
    };
    if (0..m - 1).any(|p| scene.plane_side(p, x) != Sign::Positive) {
        return Ok(umbra);
    }

    let light = LightRing::new(scene);
    let holes: Vec<usize> = scene
        .edges()
        .iter()
        .filter(|e| e.polygon > 0)
        .map(|e| e.id)
        .collect();
    // Exact signs of every light vertex against every hole-edge plane.
    let k = light.vertices.len();
    let light_signs: Vec<Vec<Sign>> = holes
        .iter()
        .map(|&e| {
            let edge = &scene.edges()[e];
            light
                .vertices
                .iter()
                .map(|&v| orient3d(edge.from, edge.to, v, x))
                .collect()
        })
        .collect();
    if light_signs.iter().flatten().all(|&s| s != Sign::Negative) {
        return Ok(View {
            point: x,
            region: Region::Antiumbra,
            visible: light.vertices.clone(),
            corners: light
                .input_index
                .iter()
                .map(|&vertex| Corner::LightVertex { vertex })
                .collect(),
            aspect: light
                .out_edge
                .iter()
                .map(|&edge| AspectEdge { edge, polygon: 0 })
                .collect(),
            fraction: 1.0,
        });
    }

    let frame = Frame::new(scene, x);
    let mut shape = Shape::Polygon(
        (0..k)
            .map(|i| Vert {
                dir: Dir::Light(i),
                out: light.out_edge[i],
            })
            .collect(),
    );
    for (hi, &e) in holes.iter().enumerate() {
        let verts = match &shape {
            Shape::Polygon(v) | Shape::Degenerate(v) => v,
            Shape::Empty => break,
        };
        let signs: Vec<Sign> = verts
            .iter()
            .map(|v| match v.dir {
                Dir::Light(i) => light_signs[hi][i],
                Dir::Meet { g, h, ball } => frame.meet_sign(g, h, &ball, e),
            })
            .collect();
        shape = clip(&frame, shape, e, &signs);
    }
    let verts = match shape {
        Shape::Empty => return Ok(umbra),
        Shape::Polygon(v) | Shape::Degenerate(v) => v,
    };
    let degenerate = verts.len() < 3;
    let visible: Vec<[f64; 3]> = verts
        .iter()
        .map(|v| frame.position(&light, v.dir))
        .collect();
    let corners = verts
        .iter()
        .map(|v| match v.dir {
            Dir::Light(i) => Corner::LightVertex {
                vertex: light.input_index[i],
            },
            Dir::Meet { g, h, .. } => Corner::Meet { edges: [g, h] },
        })
        .collect();
    let aspect = if verts.len() == 1 {
        Vec::new()
    } else {
        verts
            .iter()
            .map(|v| AspectEdge {
                edge: v.out,
                polygon: scene.edges()[v.out].polygon,
            })
            .collect()
    };
    let fraction = if degenerate {
        0.0
    } else {
        let n = scene.plane(0).1;
        let ratio = signed_area(&visible, n) / signed_area(&light.vertices, n);
        ratio.clamp(0.0, BELOW_ONE)
    };
    Ok(View {
        point: x,
        region: Region::Antipenumbra,
        visible,
        corners,
        aspect,
        fraction,
    })
}

/// The largest `f64` below 1.
const BELOW_ONE: f64 = 1.0 - f64::EPSILON / 2.0;

/// `2^-53`.
const U: f64 = 1.0 / 9007199254740992.0;

/// The light's oriented vertices with, for each, the id of the edge leaving it
/// and its input index.
pub(crate) struct LightRing {
    /// Oriented vertices.
    pub(crate) vertices: Vec<[f64; 3]>,
    /// Global id of the edge from vertex `i` to vertex `i + 1`.
    pub(crate) out_edge: Vec<usize>,
    /// Input index of oriented vertex `i`.
    pub(crate) input_index: Vec<usize>,
}

impl LightRing {
    pub(crate) fn new(scene: &Scene) -> LightRing {
        let vertices = scene.oriented_vertices(0);
        let k = vertices.len();
        let reversed = scene.is_reversed(0);
        let input_index = (0..k)
            .map(|i| if reversed { k - 1 - i } else { i })
            .collect();
        let edges = &scene.edges()[scene.polygon_edges(0)];
        let out_edge = (0..k)
            .map(|i| {
                let (a, b) = (vertices[i], vertices[(i + 1) % k]);
                edges
                    .iter()
                    .find(|e| e.from == a && e.to == b)
                    .map(|e| e.id)
                    .expect("oriented light edges follow the oriented vertices")
            })
            .collect();
        LightRing {
            vertices,
            out_edge,
            input_index,
        }
    }
}

/// A corner's direction from the observer, symbolically.
#[derive(Debug, Clone, Copy)]
enum Dir {
    /// Oriented light vertex `i`: direction `v_i − X`.
    Light(usize),
    /// Direction `n_g × n_h` (a positive multiple of the corner's direction),
    /// with its ball approximation.
    Meet { g: usize, h: usize, ball: [Ball; 3] },
}

/// A corner and the generator of the side leaving it.
#[derive(Debug, Clone, Copy)]
struct Vert {
    dir: Dir,
    out: usize,
}

/// The current visible set.
enum Shape {
    /// A convex polygon of positive area, in the light's oriented order.
    Polygon(Vec<Vert>),
    /// A segment (two corners, two sides) or a point (one corner).
    Degenerate(Vec<Vert>),
    /// Nothing.
    Empty,
}

/// Per-observer data: approximate generator normals and, when needed, exact
/// ones.
struct Frame<'a> {
    scene: &'a Scene,
    x: [f64; 3],
    /// Balls of `n_e = (from − X) × (to − X)` with differences scaled by `2^-k`.
    normal: Vec<[Ball; 3]>,
    exact: std::cell::RefCell<Option<ExactFrame>>,
}

/// Exact integer data: every coordinate is `int · 2^e0`.
struct ExactFrame {
    e0: i32,
    x: [BigInt; 3],
    normal: Vec<Option<[BigInt; 3]>>,
}

impl<'a> Frame<'a> {
    fn new(scene: &'a Scene, x: [f64; 3]) -> Frame<'a> {
        let spread = scene
            .polygons()
            .iter()
            .flatten()
            .flat_map(|p| (0..3).map(move |i| (p[i] - x[i]).abs()))
            .fold(0.0f64, f64::max);
        let scale = arith::pow2(-arith::exponent(spread));
        let diff = |p: [f64; 3]| -> [Ball; 3] {
            std::array::from_fn(|i| {
                let m = (p[i] - x[i]) * scale;
                Ball {
                    m,
                    r: 2.0 * U * m.abs(),
                }
            })
        };
        let normal = scene
            .edges()
            .iter()
            .map(|e| cross_ball(&diff(e.from), &diff(e.to)))
            .collect();
        Frame {
            scene,
            x,
            normal,
            exact: std::cell::RefCell::new(None),
        }
    }

    /// The exact sign of `n_e · (n_g × n_h)`.
    fn meet_sign(&self, g: usize, h: usize, ball: &[Ball; 3], e: usize) -> Sign {
        if let Some(s) = dot_ball(&self.normal[e], ball).sign() {
            return s;
        }
        let [ne, ng, nh] = [e, g, h].map(|i| self.exact_normal(i));
        arith::sign(&arith::dot3(&ne, &arith::cross3(&ng, &nh)))
    }

    /// The exact `n_e`, as integers times `2^(2 e0)`.
    fn exact_normal(&self, e: usize) -> [BigInt; 3] {
        let mut cell = self.exact.borrow_mut();
        let ex = cell.get_or_insert_with(|| {
            let values: Vec<f64> = self
                .scene
                .polygons()
                .iter()
                .flatten()
                .flatten()
                .copied()
                .chain(self.x)
                .collect();
            let e0 = arith::common_exponent(&values);
            ExactFrame {
                e0,
                x: self.x.map(|c| arith::to_int(c, e0)),
                normal: vec![None; self.scene.edge_count()],
            }
        });
        if ex.normal[e].is_none() {
            let edge = &self.scene.edges()[e];
            let d = |p: [f64; 3]| -> [BigInt; 3] {
                std::array::from_fn(|i| arith::to_int(p[i], ex.e0) - &ex.x[i])
            };
            ex.normal[e] = Some(arith::cross3(&d(edge.from), &d(edge.to)));
        }
        ex.normal[e].clone().expect("just computed")
    }

    /// The rounded position of a corner in the light's plane.
    fn position(&self, light: &LightRing, dir: Dir) -> [f64; 3] {
        let (g, h, ball) = match dir {
            Dir::Light(i) => return light.vertices[i],
            Dir::Meet { g, h, ball } => (g, h, ball),
        };
        let edges = self.scene.edges();
        let x = self.x;
        // On a light edge: interpolate along it, where the other plane crosses.
        let on_light = [(g, h), (h, g)]
            .into_iter()
            .find(|&(l, _)| edges[l].polygon == 0);
        if let Some((l, c)) = on_light {
            let (u, w) = (edges[l].from, edges[l].to);
            let n = self.normal[c].map(|b| b.m);
            let f = |p: [f64; 3]| dot(n, sub(p, x));
            let (fu, fw) = (f(u), f(w));
            let lambda = if fu == fw {
                0.5
            } else {
                (fu / (fu - fw)).clamp(0.0, 1.0)
            };
            return std::array::from_fn(|i| u[i] + lambda * (w[i] - u[i]));
        }
        // Two hole planes: follow their common direction to the light's plane.
        let mut d = ball.map(|b| b.m);
        let radius = ball.iter().map(|b| b.r).fold(0.0, f64::max);
        let size = d.iter().map(|c| c.abs()).fold(0.0, f64::max);
        if radius.is_nan() || radius > 1e-9 * size {
            let exact = arith::cross3(&self.exact_normal(g), &self.exact_normal(h));
            d = arith::approx(&exact);
        }
        let (o, n) = self.scene.plane(0);
        let t = dot(n, sub(o, x)) / dot(n, d);
        std::array::from_fn(|i| x[i] + t * d[i])
    }
}

/// One clipping step by the plane of hole edge `e`, given the exact signs of
/// the corners (see the module documentation for the invariant).
fn clip(frame: &Frame, shape: Shape, e: usize, signs: &[Sign]) -> Shape {
    use Sign::{Negative, Positive, Zero};
    let meet = |g: usize, h: usize| -> Dir {
        Dir::Meet {
            g,
            h,
            ball: cross_ball(&frame.normal[g], &frame.normal[h]),
        }
    };
    let any_neg = signs.contains(&Negative);
    let any_pos = signs.contains(&Positive);
    match shape {
        Shape::Empty => Shape::Empty,
        s if !any_neg => s,
        // A point with a negative sign.
        Shape::Degenerate(v) if v.len() == 1 => Shape::Empty,
        Shape::Degenerate(v) => {
            let (a, b) = (v[0], v[1]);
            match (signs[0], signs[1]) {
                (Positive, Negative) => Shape::Degenerate(vec![
                    a,
                    Vert {
                        dir: meet(a.out, e),
                        out: b.out,
                    },
                ]),
                (Negative, Positive) => Shape::Degenerate(vec![
                    Vert {
                        dir: meet(e, a.out),
                        out: a.out,
                    },
                    b,
                ]),
                (Zero, Negative) => Shape::Degenerate(vec![a]),
                (Negative, Zero) => Shape::Degenerate(vec![b]),
                _ => Shape::Empty,
            }
        }
        Shape::Polygon(v) if !any_pos => {
            // Everything on or outside the plane: the corners on it form one
            // run along a side (convexity); the polygon collapses onto it.
            let k = v.len();
            let Some(start) = (0..k).find(|&i| signs[i] == Zero && signs[(i + k - 1) % k] != Zero)
            else {
                return Shape::Empty;
            };
            let mut end = start;
            while signs[(end + 1) % k] == Zero {
                end = (end + 1) % k;
            }
            if end == start {
                Shape::Degenerate(vec![v[start]])
            } else {
                Shape::Degenerate(vec![
                    v[start],
                    Vert {
                        dir: v[end].dir,
                        out: e,
                    },
                ])
            }
        }
        Shape::Polygon(v) => {
            let k = v.len();
            let mut out = Vec::with_capacity(k + 1);
            for i in 0..k {
                let j = (i + 1) % k;
                let (si, sj) = (signs[i], signs[j]);
                if si != Negative {
                    let o = if si == Zero && sj == Negative {
                        e
                    } else {
                        v[i].out
                    };
                    out.push(Vert {
                        dir: v[i].dir,
                        out: o,
                    });
                    if si == Positive && sj == Negative {
                        out.push(Vert {
                            dir: meet(v[i].out, e),
                            out: e,
                        });
                    }
                } else if sj == Positive {
                    out.push(Vert {
                        dir: meet(e, v[i].out),
                        out: v[i].out,
                    });
                }
            }
            Shape::Polygon(out)
        }
    }
}

fn cross_ball(a: &[Ball; 3], b: &[Ball; 3]) -> [Ball; 3] {
    [
        a[1].times(b[2]).minus(a[2].times(b[1])),
        a[2].times(b[0]).minus(a[0].times(b[2])),
        a[0].times(b[1]).minus(a[1].times(b[0])),
    ]
}

fn dot_ball(a: &[Ball; 3], b: &[Ball; 3]) -> Ball {
    a[0].times(b[0])
        .plus(a[1].times(b[1]))
        .plus(a[2].times(b[2]))
}

/// The area of a planar polygon with unit normal `n`.
fn signed_area(poly: &[[f64; 3]], n: [f64; 3]) -> f64 {
    let Some(&o) = poly.first() else {
        return 0.0;
    };
    let mut s = [0.0; 3];
    for i in 1..poly.len().saturating_sub(1) {
        let c = cross(sub(poly[i], o), sub(poly[i + 1], o));
        s = [s[0] + c[0], s[1] + c[1], s[2] + c[2]];
    }
    0.5 * dot(s, n).abs()
}

/// Exact integer helpers shared with [`crate::antiumbra`](mod@crate::antiumbra).
pub(crate) mod arith {
    use num_bigint::BigInt;
    use num_traits::{Signed, ToPrimitive, Zero};

    use crate::kernel::exact;
    pub(crate) use crate::kernel::exact::to_int;
    use crate::kernel::predicates::Sign;

    /// `2^e` for `|e| ≤ 1000`.
    pub(crate) fn pow2(e: i32) -> f64 {
        2f64.powi(e.clamp(-1000, 1000))
    }

    /// `x · 2^e`, without intermediate overflow or underflow for the results
    /// in range.
    pub(crate) fn ldexp(mut x: f64, mut e: i64) -> f64 {
        while e > 1000 {
            x *= pow2(1000);
            e -= 1000;
        }
        while e < -1000 {
            x *= pow2(-1000);
            e += 1000;
        }
        x * pow2(e as i32)
    }

    /// The exponent `k` with `2^(k−1) ≤ |x| < 2^k` for normal nonzero `x`, 0
    /// otherwise.
    pub(crate) fn exponent(x: f64) -> i32 {
        if x == 0.0 || !x.is_finite() {
            return 0;
        }
        let bits = ((x.to_bits() >> 52) & 0x7ff) as i32;
        if bits == 0 {
            -1022
        } else {
            bits - 1022
        }
    }

    /// The smallest exponent `e` such that every value is an integer times
    /// `2^e`, and at most 0.
    pub(crate) fn common_exponent(values: &[f64]) -> i32 {
        exact::min_exponent(values.iter().copied()).min(0)
    }

    /// The exact sign.
    pub(crate) fn sign(x: &BigInt) -> Sign {
        if x.is_positive() {
            Sign::Positive
        } else if x.is_negative() {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }

    pub(crate) fn cross3(a: &[BigInt; 3], b: &[BigInt; 3]) -> [BigInt; 3] {
        [
            &a[1] * &b[2] - &a[2] * &b[1],
            &a[2] * &b[0] - &a[0] * &b[2],
            &a[0] * &b[1] - &a[1] * &b[0],
        ]
    }

    pub(crate) fn dot3(a: &[BigInt; 3], b: &[BigInt; 3]) -> BigInt {
        &a[0] * &b[0] + &a[1] * &b[1] + &a[2] * &b[2]
    }

    /// The vector divided by `2^k`, `k` the bit length of its largest entry,
    /// rounded: entries in `(−1, 1)` with absolute error at most
    /// `2^-53 |x̃| + 2^-62` each.
    pub(crate) fn approx<const N: usize>(v: &[BigInt; N]) -> [f64; N] {
        let k = v.iter().map(|x| x.bits()).max().unwrap_or(0) as i64;
        let t = (k - 62).max(0);
        std::array::from_fn(|i| {
            let q: BigInt = &v[i] >> (t as usize);
            let f = q.to_i64().map(|x| x as f64).unwrap_or(0.0);
            ldexp(f, t - k)
        })
    }

    /// `num / den` rounded to `f64` (relative error a few units of `2^-53`).
    pub(crate) fn ratio(num: &BigInt, den: &BigInt) -> f64 {
        if num.is_zero() {
            return 0.0;
        }
        if den.is_zero() {
            return f64::NAN;
        }
        let negative = num.is_negative() != den.is_negative();
        let (a, b) = (num.abs(), den.abs());
        let s = 64 + b.bits() as i64 - a.bits() as i64;
        let q = if s >= 0 {
            (a << (s as usize)) / b
        } else {
            a / (b << ((-s) as usize))
        };
        let f = ldexp(q.to_f64().unwrap_or(f64::NAN), -s);
        if negative {
            -f
        } else {
            f
        }
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        #[test]
        fn conversions() {
            let e0 = common_exponent(&[0.75, 3.0, -0.125, 0.0]);
            assert_eq!(e0, -3);
            assert_eq!(to_int(0.75, e0), BigInt::from(6));
            assert_eq!(to_int(-0.125, e0), BigInt::from(-1));
            assert_eq!(ratio(&BigInt::from(1), &BigInt::from(3)), 1.0 / 3.0);
            assert_eq!(ratio(&BigInt::from(-7), &BigInt::from(2)), -3.5);
            let big = BigInt::from(3) << 2000usize;
            assert_eq!(ratio(&big, &(BigInt::from(6) << 2000usize)), 0.5);
            let a = approx(&[BigInt::from(1) << 100usize, BigInt::from(-3)]);
            assert_eq!(a[0], 0.5);
            assert!(a[1].abs() <= 2f64.powi(-62));
            assert_eq!(exponent(1.0), 1);
            assert_eq!(exponent(0.75), 0);
            assert_eq!(ldexp(1.0, -1074), 5e-324);
            assert_eq!(ldexp(1.0, 1023), 2f64.powi(1023));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(z: f64, lo: f64, hi: f64) -> Vec<[f64; 3]> {
        vec![[lo, lo, z], [hi, lo, z], [hi, hi, z], [lo, hi, z]]
    }

    fn two_squares() -> Scene {
        Scene::from_polygons(vec![square(0.0, 0.0, 1.0), square(1.0, 0.0, 1.0)]).unwrap()
    }

    fn near(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < 1e-12)
    }

    #[test]
    fn straight_above_sees_everything() {
        let scene = two_squares();
        let v = view_from(&scene, [0.5, 0.5, 2.0]).unwrap();
        assert_eq!(v.region, Region::Antiumbra);
        assert_eq!(v.fraction, 1.0);
        assert_eq!(v.visible, scene.oriented_vertices(0));
        assert!(v.aspect.iter().all(|a| a.polygon == 0));
    }

    #[test]
    fn half_of_the_light() {
        let scene = two_squares();
        let v = view_from(&scene, [1.5, 0.5, 2.0]).unwrap();
        assert_eq!(v.region, Region::Antipenumbra);
        assert!((v.fraction - 0.5).abs() < 1e-12, "{}", v.fraction);
        assert_eq!(v.visible.len(), 4);
        let cut: Vec<_> = v.aspect.iter().filter(|a| a.polygon == 1).collect();
        assert_eq!(cut.len(), 1);
        let e = &scene.edges()[cut[0].edge];
        assert!(e.from[0] == 1.0 && e.to[0] == 1.0, "{e:?}");
        for p in &v.visible {
            assert!(p[0] <= 0.5 + 1e-12 && p[2] == 0.0);
        }
    }

    #[test]
    fn clipping_plane_through_a_light_side_is_still_antiumbra() {
        // The plane through X and the hole edge x = 1 contains the light side
        // x = 1: every light vertex is inside or on every clipping plane.
        let scene = two_squares();
        let v = view_from(&scene, [1.0, 0.5, 2.0]).unwrap();
        assert_eq!(v.region, Region::Antiumbra);
        assert_eq!(v.fraction, 1.0);
    }

    #[test]
    fn grazing_segment_and_point() {
        let scene = two_squares();
        // The plane through X and the hole edge x = 1 meets z = 0 at x = 0: only
        // the light side x = 0 is seen.
        let v = view_from(&scene, [2.0, 0.5, 2.0]).unwrap();
        assert_eq!(v.region, Region::Antipenumbra);
        assert_eq!(v.fraction, 0.0);
        assert_eq!(v.visible.len(), 2, "{v:?}");
        for p in &v.visible {
            assert_eq!(p[0], 0.0);
        }
        assert_eq!(v.aspect.len(), 2);
        // Diagonally: only the corner (0, 0) is seen.
        let v = view_from(&scene, [2.0, 2.0, 2.0]).unwrap();
        assert_eq!(v.region, Region::Antipenumbra);
        assert_eq!(v.visible, vec![[0.0, 0.0, 0.0]]);
        assert_eq!(v.corners, vec![Corner::LightVertex { vertex: 0 }]);
        assert!(v.aspect.is_empty());
        // A little further: nothing.
        let v = view_from(&scene, [2.5, 0.5, 2.0]).unwrap();
        assert_eq!(v.region, Region::Umbra);
        assert!(v.visible.is_empty());
        let v = view_from(&scene, [2.0, 2.0 + 1e-15, 2.0]).unwrap();
        assert_eq!(v.region, Region::Umbra);
    }

    #[test]
    fn two_holes_and_a_grazing_side() {
        let scene = Scene::from_polygons(vec![
            square(0.0, 0.0, 2.0),
            square(1.0, 0.0, 2.0),
            square(2.0, 0.5, 1.5),
        ])
        .unwrap();
        // From (1, 1, 3): the last hole [0.5, 1.5]² at z = 2 seen from height 1
        // projects to z = 0 (distance 3) as [−0.5, 2.5]²: everything.
        let v = view_from(&scene, [1.0, 1.0, 3.0]).unwrap();
        assert_eq!(v.region, Region::Antiumbra);
        // From (4, 1, 3): the last hole's edges x = 0.5 and x = 1.5 project to
        // x = 4 + (0.5 − 4)·3 = −6.5 and −3.5: nothing.
        let v = view_from(&scene, [4.0, 1.0, 3.0]).unwrap();
        assert_eq!(v.region, Region::Umbra);
        // From (2, 1, 3): edges x = 0.5 → 2 − 4.5 = −2.5 and x = 1.5 → 0.5;
        // hole 1's edge x = 2 at z = 1 → 2. Visible: x ∈ [0, 0.5].
        let v = view_from(&scene, [2.0, 1.0, 3.0]).unwrap();
        assert_eq!(v.region, Region::Antipenumbra);
        assert!((v.fraction - 0.25).abs() < 1e-12, "{}", v.fraction);
        // From (2.5, 1, 3): the last hole's edge x = 1.5 projects to
        // x = 2.5 − 3 = −0.5 < 0: nothing.
        let v = view_from(&scene, [2.5, 1.0, 3.0]).unwrap();
        assert_eq!(v.region, Region::Umbra);
        // From (2.25, 1, 3) it projects exactly to x = 0: the light's side x = 0
        // is all that is seen (a grazing view).
        let v = view_from(&scene, [2.25, 1.0, 3.0]).unwrap();
        assert_eq!(v.region, Region::Antipenumbra);
        assert_eq!(v.fraction, 0.0);
        let mut seen = v.visible.clone();
        seen.sort_by(|a, b| a[1].total_cmp(&b[1]));
        assert_eq!(seen, vec![[0.0, 0.0, 0.0], [0.0, 2.0, 0.0]]);
        // y clipping planes pass exactly through the light corners' lines too.
        let v = view_from(&scene, [1.0, 4.0, 3.0]).unwrap();
        assert_eq!(v.region, Region::Umbra);
    }

    #[test]
    fn exactly_on_two_clipping_planes() {
        // A triangle light and a hole whose two clipping planes, seen from X,
        // meet exactly on the light's plane at a light vertex.
        let light = vec![[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0]];
        let hole = vec![[1.0, 1.0, 1.0], [3.0, 1.0, 1.0], [1.0, 3.0, 1.0]];
        let scene = Scene::from_polygons(vec![light, hole]).unwrap();
        // From (2, 2, 2), the hole projects from height 1 to height 0 scaled by
        // 2 about (2, 2): (0, 0), (4, 0), (0, 4): the light exactly.
        let v = view_from(&scene, [2.0, 2.0, 2.0]).unwrap();
        assert_eq!(v.region, Region::Antiumbra);
        // From (2, 2, 3): scaled by 1.5: (0.5, 0.5), (3.5, 0.5), (0.5, 3.5).
        let v = view_from(&scene, [2.0, 2.0, 3.0]).unwrap();
        assert_eq!(v.region, Region::Antipenumbra);
        assert!((v.fraction - 9.0 / 16.0).abs() < 1e-12, "{}", v.fraction);
        // The hole's hypotenuse and X span the plane x + y = 4, which also holds
        // the light's hypotenuse: that side is named by the light edge (the
        // earliest generator of a plane is the one reported).
        let by_polygon = |p: usize| v.aspect.iter().filter(|a| a.polygon == p).count();
        assert_eq!((by_polygon(0), by_polygon(1)), (1, 2), "{v:?}");
        assert!(v.corners.iter().all(|c| matches!(c, Corner::Meet { .. })));
        assert!(v.visible.iter().any(|&p| near(p, [0.5, 0.5, 0.0])));
        assert!(v.visible.iter().any(|&p| near(p, [3.5, 0.5, 0.0])));
        // Shifted so that the projected hole has its corner exactly at the
        // light vertex (4, 0) and overlaps the light in a sliver-free triangle.
        let v = view_from(&scene, [3.0, 1.0, 2.0]).unwrap();
        // The hole scaled by 2 about (3, 1): (−1, 1), (3, 1), (−1, 5): clipped to
        // the light, the triangle (0, 1), (3, 1), (0, 4).
        assert_eq!(v.region, Region::Antipenumbra);
        assert_eq!(v.visible.len(), 3, "{v:?}");
        assert!((v.fraction - 4.5 / 8.0).abs() < 1e-12, "{}", v.fraction);
        // A light side on the hypotenuse x + y = 4 is met exactly by the
        // clipping plane of the hole's hypotenuse.
        assert!(v.visible.iter().any(|&p| near(p, [3.0, 1.0, 0.0])));
        assert!(v.visible.iter().any(|&p| near(p, [0.0, 4.0, 0.0])));
    }

    #[test]
    fn errors_name_the_problem() {
        let scene = two_squares();
        assert_eq!(
            view_from(&scene, [0.5, 0.5, 1.0]),
            Err(ViewError::NotBeyondLastHole {
                polygon: 1,
                on_plane: true
            })
        );
        assert_eq!(
            view_from(&scene, [0.5, 0.5, 0.5]),
            Err(ViewError::NotBeyondLastHole {
                polygon: 1,
                on_plane: false
            })
        );
        assert_eq!(
            view_from(&scene, [0.5, f64::NAN, 2.0]),
            Err(ViewError::NonFinite { coordinate: 1 })
        );
        assert_eq!(
            view_from(&scene, [1e-300, 0.5, 2.0]),
            Err(ViewError::OutOfRange { coordinate: 0 })
        );
        let msg = view_from(&scene, [0.5, 0.5, 0.5]).unwrap_err().to_string();
        assert!(msg.contains("behind the plane of polygon 1"), "{msg}");
    }

    #[test]
    fn behind_an_earlier_hole_plane_is_umbra() {
        // Hole 1 is tilted; the last hole stands upright at x = 3. A point
        // beyond x = 3 but below hole 1's plane z = 1 + x/2 sees nothing.
        let light = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let hole1 = vec![
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.5],
            [1.0, 1.0, 1.5],
            [0.0, 1.0, 1.0],
        ];
        let hole2 = vec![
            [3.0, 0.0, 3.0],
            [3.0, 1.0, 3.0],
            [3.0, 1.0, 4.0],
            [3.0, 0.0, 4.0],
        ];
        let scene = Scene::from_polygons(vec![light, hole1, hole2]).unwrap();
        let v = view_from(&scene, [10.0, 0.5, 0.0]).unwrap();
        assert_eq!(v.region, Region::Umbra);
        // On hole 1's plane: also nothing.
        let v = view_from(&scene, [4.0, 0.5, 3.0]).unwrap();
        assert_eq!(v.region, Region::Umbra);
    }

    #[test]
    fn ball_signs_agree_with_exact_ones() {
        let (mut decided, mut zeros) = (0, 0);
        for seed in 0..12u64 {
            let scene = crate::generate::random_scene(seed, 3 + (seed % 3) as usize, 6);
            let m = scene.polygon_count();
            let (o, n) = scene.plane(m - 1);
            let x = std::array::from_fn(|i| o[i] + 0.7 * n[i] + 0.05 * i as f64);
            assert_eq!(scene.plane_side(m - 1, x), Sign::Positive);
            let frame = Frame::new(&scene, x);
            let k = scene.edge_count();
            for g in 0..k {
                for h in (0..k).filter(|&h| h != g) {
                    let ball = cross_ball(&frame.normal[g], &frame.normal[h]);
                    for e in [g, h, (g + h) % k, (7 * g + 3) % k] {
                        let exact = arith::sign(&arith::dot3(
                            &frame.exact_normal(e),
                            &arith::cross3(&frame.exact_normal(g), &frame.exact_normal(h)),
                        ));
                        if let Some(s) = dot_ball(&frame.normal[e], &ball).sign() {
                            assert_eq!(s, exact, "seed {seed}: {g} {h} {e}");
                            decided += 1;
                        }
                        assert_eq!(frame.meet_sign(g, h, &ball, e), exact);
                        if e == g || e == h {
                            assert_eq!(exact, Sign::Zero);
                            zeros += 1;
                        }
                    }
                }
            }
        }
        assert!(decided > 5_000 && zeros > 5_000, "{decided} {zeros}");
    }

    #[test]
    fn exact_fallback_agrees_with_the_filter() {
        // Huge and tiny coordinates force the exact path for some signs.
        for s in [2f64.powi(-150), 1.0, 2f64.powi(150)] {
            let sc = |p: Vec<[f64; 3]>| -> Vec<[f64; 3]> {
                p.into_iter().map(|v| v.map(|c| c * s)).collect()
            };
            let light = vec![[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0]];
            let hole = vec![[1.0, 1.0, 1.0], [3.0, 1.0, 1.0], [1.0, 3.0, 1.0]];
            let scene = Scene::from_polygons(vec![sc(light), sc(hole)]).unwrap();
            let v = view_from(&scene, [3.0 * s, 1.0 * s, 2.0 * s]).unwrap();
            assert_eq!(v.region, Region::Antipenumbra);
            assert_eq!(v.visible.len(), 3);
            assert!((v.fraction - 4.5 / 8.0).abs() < 1e-12);
        }
    }
}
