//! The antiumbra: the points beyond the last hole that see all of the light
//! (paper, sections 1.1 and 1.3).
//!
//! A point `X` strictly beyond the last hole's plane sees the whole light iff
//! every light vertex `v` lies in the cone from `X` over every hole, that is iff
//! `orient3d(v, X, a, b) ≥ 0` for every light vertex `v` and every directed hole
//! edge `a→b` ([`crate::view`]). For fixed `v` and `a→b` this is a closed
//! half-space of `X`, bounded by the plane through `v`, `a` and `b`; the
//! antiumbra is the intersection of these half-spaces with the open half-space
//! beyond the last hole's plane, a convex polyhedron. (No further constraint is
//! needed: a point on the right side of the last hole's planes for one light
//! vertex is on the ray from that vertex through the last hole beyond it, hence
//! strictly in front of every other polygon's plane as well.)
//!
//! # Which half-spaces are listed
//!
//! The planes through one hole edge `a→b` form a pencil, and the intersection of
//! half-spaces bounded by planes of a pencil is a wedge bounded by two of them:
//! here the two planes through `a→b` that touch the light (the light lies in an
//! open half-space of the hole's plane, so it spans less than a half-turn about
//! the line `ab`). [`Antiumbra::halfspaces`] therefore lists, first, the last
//! hole's plane and then, for every hole edge, the planes through it and its two
//! extreme light vertices, chosen by exact `orient3d(a, b, v, v′)` comparisons;
//! every other `(v, a→b)` half-space contains their intersection. That keeps the
//! list at `2n + 1` entries for `n` edges.
//!
//! # Construction
//!
//! The polyhedron is built exactly, in homogeneous coordinates: input points are
//! integers times a common power of two, each plane is the integer 4-vector of
//! its three points, and each vertex is the integer 4-vector common to three
//! planes (the generalised cross product, [`crate::kernel::exact::cross`]).
//! Working in oriented projective space (rays of `R^4`, kept positive on a
//! linear form that is positive on the whole antiumbra and its directions at
//! infinity) lets unbounded antiumbrae be represented exactly. The start is the
//! cone from one light vertex `v0` over the last hole, which contains the
//! antiumbra: its sides are the `(v0, a→b)` half-spaces of the last hole's
//! edges and its base is the plane at infinity. It is clipped by every listed
//! half-space in turn (the last hole's plane first). A
//! clip classifies each vertex by the exact sign of one dot product (a
//! floating-point filter with a proven error bound decides most, big integers
//! the rest), cuts every face Sutherland–Hodgman style, creates each new vertex
//! once per cut edge from its three planes, and closes the cut with a new face
//! whose boundary is read off the cut faces. Vertices exactly on a plane stay
//! where they are, so degenerate configurations (the many planes through one
//! hole edge, parallel edges) give the exact combinatorial polyhedron, not
//! slivers. Only the reported coordinates are rounded (each one from its exact
//! homogeneous value).
//!
//! A half-space is marked [`Halfspace::irredundant`] when it carries a 2-face of
//! the (closed, possibly unbounded) antiumbra, which is exact because the whole
//! antiumbra is represented; of several half-spaces with the same plane only
//! the first one clipped is marked. An antiumbra without interior (empty, or
//! flat) is reported [`Antiumbra::empty`]. The polyhedron is the closure: the
//! last hole's plane itself is excluded from the antiumbra.
//!
//! [`Antiumbra::clipped`] adds one more plane, parallel to the last hole's at a
//! given distance, and returns the bounded convex polyhedron with rounded
//! vertices and outward-oriented faces.
//!
//! ```
//! use antipenumbra::{antiumbra, Scene};
//! let square = |z: f64, lo: f64, hi: f64| {
//!     vec![[lo, lo, z], [hi, lo, z], [hi, hi, z], [lo, hi, z]]
//! };
//! // A 3×3 light under a unit hole: the antiumbra is the pyramid over the
//! // hole with apex (1.5, 1.5, 1.5).
//! let scene = Scene::from_polygons(vec![square(0.0, 0.0, 3.0), square(1.0, 1.0, 2.0)]).unwrap();
//! let a = antiumbra(&scene);
//! assert!(a.bounded && a.contains([1.5, 1.5, 1.25]) && !a.contains([1.5, 1.5, 1.75]));
//! let p = a.clipped(10.0);
//! assert_eq!(p.vertices.len(), 5);
//! assert!((p.volume() - 1.0 / 6.0).abs() < 1e-12);
//! ```

use num_bigint::BigInt;
use num_traits::{One, Zero};
use rustc_hash::FxHashMap as HashMap;

use crate::kernel::exact;
use crate::kernel::predicates::{orient3d, Sign};
use crate::scene::Scene;
use crate::vec3::{cross, dot, sub};
use crate::view::{arith, LightRing};

/// One half-space bounding the antiumbra: the closed set of `x` with
/// `normal · x ≤ offset` (an approximate outward unit normal and offset; the
/// exact half-space is the one described by `light_vertex` and `edge`).
#[derive(Debug, Clone, PartialEq)]
pub struct Halfspace {
    /// Outward unit normal (rounded).
    pub normal: [f64; 3],
    /// Offset along `normal` (rounded).
    pub offset: f64,
    /// Input index of the light vertex the plane passes through; `None` for
    /// the last hole's plane.
    pub light_vertex: Option<usize>,
    /// Global id of the hole edge the plane passes through; `None` for the last
    /// hole's plane.
    pub edge: Option<usize>,
    /// Whether it carries a 2-face of the antiumbra (decided exactly).
    pub irredundant: bool,
}

/// The antiumbra of a scene (see the [module documentation](self)).
#[derive(Debug, Clone)]
pub struct Antiumbra {
    /// The last hole's plane (index 0; the antiumbra lies strictly beyond it),
    /// then, for each hole edge in id order, the planes through it and its
    /// extreme light vertices.
    pub halfspaces: Vec<Halfspace>,
    /// Whether the antiumbra has no interior (it is empty, or flat).
    pub empty: bool,
    /// Whether it is bounded (otherwise it reaches infinity beyond the holes).
    pub bounded: bool,
    cone: Cone,
    /// Exact plane of the last hole (inside: forward).
    last_plane: [BigInt; 4],
    last_points: [[f64; 3]; 3],
    light: Vec<[f64; 3]>,
    hole_edges: Vec<([f64; 3], [f64; 3])>,
}

/// A convex polyhedron with rounded vertices.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Polyhedron {
    /// Vertex coordinates.
    pub vertices: Vec<[f64; 3]>,
    /// Faces as loops of vertex indices, counter-clockwise seen from outside
    /// (outward by the right-hand rule).
    pub faces: Vec<Vec<usize>>,
    /// For each face, the index in [`Antiumbra::halfspaces`] of its plane, or
    /// `None` for the far plane of the slab.
    pub face_halfspaces: Vec<Option<usize>>,
}

impl Polyhedron {
    /// Whether it has no vertices (an empty antiumbra).
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// Its volume (from the rounded vertices, by the divergence theorem).
    pub fn volume(&self) -> f64 {
        let Some(&o) = self.vertices.first() else {
            return 0.0;
        };
        let mut v = 0.0;
        for face in &self.faces {
            let p = |i: usize| sub(self.vertices[face[i]], o);
            for i in 1..face.len().saturating_sub(1) {
                v += dot(p(0), cross(p(i), p(i + 1)));
            }
        }
        v / 6.0
    }

    /// The average of its vertices (an interior point when it has volume).
    pub fn vertex_centroid(&self) -> Option<[f64; 3]> {
        if self.vertices.is_empty() {
            return None;
        }
        let k = self.vertices.len() as f64;
        Some(std::array::from_fn(|j| {
            self.vertices.iter().map(|v| v[j]).sum::<f64>() / k
        }))
    }
}

impl Antiumbra {
    /// Exactly: whether `x` is in the antiumbra (strictly beyond the last hole's
    /// plane, and inside or on every `(light vertex, hole edge)` half-space).
    /// Agrees with [`crate::view::view_from`] returning
    /// [`crate::view::Region::Antiumbra`].
    pub fn contains(&self, x: [f64; 3]) -> bool {
        let [a, b, c] = self.last_points;
        if orient3d(a, b, c, x) != Sign::Positive {
            return false;
        }
        self.hole_edges.iter().all(|&(a, b)| {
            self.light
                .iter()
                .all(|&v| orient3d(v, x, a, b) != Sign::Negative)
        })
    }

    /// The antiumbra clipped to the slab from the last hole's plane to the
    /// parallel plane `depth` beyond it (scene units; the far plane's offset is
    /// rounded once), as a bounded convex polyhedron. Empty when the antiumbra
    /// has no interior or `depth` is not a positive finite number.
    pub fn clipped(&self, depth: f64) -> Polyhedron {
        if self.empty || !(depth > 0.0 && depth.is_finite()) {
            return Polyhedron::default();
        }
        let mut cone = self.cone.clone();
        // Far beyond any scene (coordinates are below 2^200) is far enough.
        let far = far_plane(&self.last_plane, depth.min(MAX_DEPTH));
        let h = cone.add_plane(far, Label::Far);
        if cone.clip(h) == Outcome::Empty {
            return Polyhedron::default();
        }
        cone.polyhedron()
    }
}

/// Depths beyond this are clipped to it (`2^600`).
const MAX_DEPTH: f64 = f64::from_bits((1023 + 600) << 52);

/// The far plane: at distance `depth` beyond the last hole's plane `(G, g)`
/// (inside: `G·x + g ≤ depth |G|`).
fn far_plane(last: &[BigInt; 4], depth: f64) -> [BigInt; 4] {
    let normal = [last[0].clone(), last[1].clone(), last[2].clone()];
    let kg = normal.iter().map(|x| x.bits()).max().unwrap_or(0) as i64;
    let na = arith::approx(&normal);
    // |G| = |na| · 2^kg (rounded); K = depth · |G| as an exact dyadic.
    let k = depth * dot(na, na).sqrt();
    let (mk, ek) = exact::decompose(k);
    let e = ek as i64 + kg;
    let neg: [BigInt; 4] = std::array::from_fn(|i| -&last[i]);
    if e >= 0 {
        let mut p = neg;
        p[3] += BigInt::from(mk) << (e as usize);
        p
    } else {
        let mut p = neg.map(|x| x << ((-e) as usize));
        p[3] += BigInt::from(mk);
        p
    }
}

/// Computes the antiumbra of a scene (see the [module documentation](self)).
pub fn antiumbra(scene: &Scene) -> Antiumbra {
    let m = scene.polygon_count();
    let last = m - 1;
    let light = LightRing::new(scene);
    let lv = &light.vertices;
    let values: Vec<f64> = scene
        .polygons()
        .iter()
        .flatten()
        .flatten()
        .copied()
        .collect();
    let e0 = arith::common_exponent(&values);
    let hom = |p: [f64; 3]| -> [BigInt; 4] {
        [
            arith::to_int(p[0], e0),
            arith::to_int(p[1], e0),
            arith::to_int(p[2], e0),
            BigInt::one() << ((-e0) as usize),
        ]
    };
    let plane = |p: [f64; 3], q: [f64; 3], r: [f64; 3]| -> [BigInt; 4] {
        cross4(&hom(p), &hom(q), &hom(r))
    };

    let last_points = scene.plane_points(last);
    let last_plane = plane(last_points[0], last_points[1], last_points[2]);
    let mut halfspaces = vec![halfspace(&last_plane, None, None)];
    let mut exact_planes = vec![last_plane.clone()];
    // (oriented light vertex, edge id) -> halfspace index
    let mut index: HashMap<(usize, usize), usize> = HashMap::default();
    let mut hole_edges = Vec::new();
    for e in scene.edges().iter().filter(|e| e.polygon > 0) {
        let (a, b) = (e.from, e.to);
        hole_edges.push((a, b));
        let (mut hi, mut lo) = (0, 0);
        for k in 1..lv.len() {
            if orient3d(a, b, lv[hi], lv[k]) == Sign::Negative {
                hi = k;
            }
            if orient3d(a, b, lv[lo], lv[k]) == Sign::Positive {
                lo = k;
            }
        }
        for v in [hi, lo] {
            if index.contains_key(&(v, e.id)) {
                continue;
            }
            let p = plane(lv[v], a, b);
            index.insert((v, e.id), halfspaces.len());
            halfspaces.push(halfspace(&p, Some(light.input_index[v]), Some(e.id)));
            exact_planes.push(p);
        }
    }

    // The start: the cone from light vertex 0 over the last hole, with its
    // base at infinity.
    let hv = scene.oriented_vertices(last);
    let k = hv.len();
    let v0 = lv[0];
    let mut cone = Cone::new(&last_plane, &hom(v0));
    for (i, p) in exact_planes.iter().enumerate() {
        cone.add_plane(p.clone(), Label::Halfspace(i));
    }
    let apex = cone.add_ray(hom(v0));
    let h0 = hom(v0);
    let base: Vec<usize> = hv
        .iter()
        .map(|&h| {
            let hh = hom(h);
            cone.add_ray(std::array::from_fn(|i| {
                if i < 3 {
                    &hh[i] - &h0[i]
                } else {
                    BigInt::zero()
                }
            }))
        })
        .collect();
    let inf = cone.add_plane(
        [
            BigInt::zero(),
            BigInt::zero(),
            BigInt::zero(),
            BigInt::one(),
        ],
        Label::Infinity,
    );
    let side_plane = |cone: &mut Cone, j: usize| -> usize {
        let (a, b) = (hv[j], hv[(j + 1) % k]);
        let id = scene
            .polygon_edges(last)
            .find(|&id| scene.edges()[id].from == a && scene.edges()[id].to == b)
            .expect("oriented hole edges follow the oriented vertices");
        match index.get(&(0, id)) {
            Some(&i) => i,
            None => cone.add_plane(plane(v0, a, b), Label::Start),
        }
    };
    // Orientation: det[apex; b0; b1; interior] > 0 iff (apex, b0, b1) runs
    // counter-clockwise seen from outside.
    let interior: [BigInt; 4] = std::array::from_fn(|i| {
        base.iter().fold(cone.rays[apex].exact[i].clone(), |s, &b| {
            s + &cone.rays[b].exact[i]
        })
    });
    let c = cross4(
        &cone.rays[apex].exact,
        &cone.rays[base[0]].exact,
        &cone.rays[base[1]].exact,
    );
    let ccw = arith::sign(&dot4(&c, &interior)) == Sign::Positive;
    for j in 0..k {
        let p = side_plane(&mut cone, j);
        let (b0, b1) = (base[j], base[(j + 1) % k]);
        let verts = if ccw {
            vec![apex, b0, b1]
        } else {
            vec![apex, b1, b0]
        };
        cone.faces.push(Face { plane: p, verts });
    }
    let mut bottom: Vec<usize> = base.clone();
    if ccw {
        bottom.reverse();
    }
    cone.faces.push(Face {
        plane: inf,
        verts: bottom,
    });

    let mut empty = false;
    for i in 0..halfspaces.len() {
        if cone.clip(i) == Outcome::Empty {
            empty = true;
            cone.faces.clear();
            break;
        }
    }
    if !empty {
        for f in &cone.faces {
            if let Label::Halfspace(i) = cone.planes[f.plane].label {
                halfspaces[i].irredundant = true;
            }
        }
    }
    let bounded = !empty
        && cone
            .faces
            .iter()
            .flat_map(|f| &f.verts)
            .all(|&v| !cone.rays[v].exact[3].is_zero());
    Antiumbra {
        halfspaces,
        empty,
        bounded,
        cone,
        last_plane,
        last_points,
        light: lv.clone(),
        hole_edges,
    }
}

/// The listed form of an exact plane `(G, g)` with inside `G·x + g ≥ 0`.
fn halfspace(p: &[BigInt; 4], light_vertex: Option<usize>, edge: Option<usize>) -> Halfspace {
    let g = [p[0].clone(), p[1].clone(), p[2].clone()];
    let kg = g.iter().map(|x| x.bits()).max().unwrap_or(0);
    let ga = arith::approx(&g);
    let len = dot(ga, ga).sqrt();
    let offset = arith::ratio(&p[3], &(BigInt::one() << (kg as usize))) / len;
    Halfspace {
        normal: ga.map(|c| -c / len),
        offset,
        light_vertex,
        edge,
        irredundant: false,
    }
}

/// `c` with `c · h = det[a; b; c; h]` for every `h`.
fn cross4(a: &[BigInt; 4], b: &[BigInt; 4], c: &[BigInt; 4]) -> [BigInt; 4] {
    let pad = |v: &[BigInt; 4]| -> [BigInt; 6] {
        std::array::from_fn(|i| if i < 4 { v[i].clone() } else { BigInt::zero() })
    };
    let (a, b, c) = (pad(a), pad(b), pad(c));
    let r = exact::cross(&[&a, &b, &c], 4);
    std::array::from_fn(|i| r[i].clone())
}

fn dot4(a: &[BigInt; 4], b: &[BigInt; 4]) -> BigInt {
    exact::dot(a, b, 4)
}

/// What a face's plane is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Label {
    /// Index in the half-space list.
    Halfspace(usize),
    /// A face of the start cone not (yet) identified with a listed half-space.
    Start,
    /// The plane at infinity, `w ≥ 0`.
    Infinity,
    /// The far plane of a slab.
    Far,
}

#[derive(Debug, Clone)]
struct Plane {
    exact: [BigInt; 4],
    approx: [f64; 4],
    label: Label,
}

#[derive(Debug, Clone)]
struct Ray {
    exact: [BigInt; 4],
    approx: [f64; 4],
}

#[derive(Debug, Clone)]
struct Face {
    plane: usize,
    /// Counter-clockwise seen from outside.
    verts: Vec<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    Unchanged,
    Cut,
    Empty,
}

/// A pointed polyhedral cone in `R^4` (a polyhedron in oriented projective
/// 3-space), by its faces.
#[derive(Debug, Clone)]
struct Cone {
    /// Planes through the origin of `R^4`; inside `p · r ≥ 0`. The first ones
    /// are the listed half-spaces, by index.
    planes: Vec<Plane>,
    rays: Vec<Ray>,
    faces: Vec<Face>,
    /// Positive on every ray of the cone: rays are kept with `φ · r > 0`.
    phi: [BigInt; 4],
    phi_approx: [f64; 4],
}

const FILTER_REL: f64 = 1.0 / 562949953421312.0; // 2^-49
const FILTER_ABS: f64 = 1.0 / 144115188075855872.0; // 2^-57

/// The sign of `a · b` for exact vectors known through [`arith::approx`]
/// (scaled by powers of two, entries in `(−1, 1)`, each within
/// `δ = 2^-53 |x̃| + 2^-62` of the scaled exact value), when the approximations
/// decide it. Each product is within `δ_a (|b̃| + δ_b) + |ã| δ_b ≤
/// 2^-51.9 |ã b̃| + 2^-60.9` of the exact one, and the rounded sum of four adds
/// at most `2^-51 Σ |ã b̃|`: below `2^-50 Σ |ã b̃| + 2^-58`, half the bound used.
fn filtered_sign(a: &[f64; 4], b: &[f64; 4]) -> Option<Sign> {
    let mut v = 0.0;
    let mut m = 0.0;
    for i in 0..4 {
        let t = a[i] * b[i];
        v += t;
        m += t.abs();
    }
    crate::kernel::filter::beyond(v, FILTER_REL * m + FILTER_ABS)
}

impl Cone {
    /// An empty cone with `φ(x, w) = G·(x − v0 w)` for the last plane `(G, g)`
    /// and a light vertex `v0` behind it: positive beyond the last plane and on
    /// every direction from `v0` through the last hole.
    fn new(last: &[BigInt; 4], v0: &[BigInt; 4]) -> Cone {
        let lv0 = dot4(last, v0);
        let phi: [BigInt; 4] = std::array::from_fn(|i| {
            let s = &last[i] * &v0[3];
            if i == 3 {
                s - &lv0
            } else {
                s
            }
        });
        let phi_approx = arith::approx(&phi);
        Cone {
            planes: Vec::new(),
            rays: Vec::new(),
            faces: Vec::new(),
            phi,
            phi_approx,
        }
    }

    fn add_plane(&mut self, exact: [BigInt; 4], label: Label) -> usize {
        let approx = arith::approx(&exact);
        self.planes.push(Plane {
            exact,
            approx,
            label,
        });
        self.planes.len() - 1
    }

    fn add_ray(&mut self, exact: [BigInt; 4]) -> usize {
        let approx = arith::approx(&exact);
        self.rays.push(Ray { exact, approx });
        self.rays.len() - 1
    }

    /// The exact sign of `a · b` from their approximations, or exactly.
    fn sign(a: &[f64; 4], b: &[f64; 4], ea: &[BigInt; 4], eb: &[BigInt; 4]) -> Sign {
        filtered_sign(a, b).unwrap_or_else(|| arith::sign(&dot4(ea, eb)))
    }

    fn side(&self, p: usize, r: usize) -> Sign {
        let (p, r) = (&self.planes[p], &self.rays[r]);
        Cone::sign(&p.approx, &r.approx, &p.exact, &r.exact)
    }

    /// The ray common to three planes, oriented by `φ`.
    fn meet(&mut self, a: usize, b: usize, c: usize) -> usize {
        let r = cross4(
            &self.planes[a].exact,
            &self.planes[b].exact,
            &self.planes[c].exact,
        );
        let approx = arith::approx(&r);
        let s = Cone::sign(&self.phi_approx, &approx, &self.phi, &r);
        debug_assert_ne!(s, Sign::Zero, "a cut vertex is a ray of the cone");
        if s == Sign::Negative {
            self.add_ray(r.map(|x| -x))
        } else {
            self.add_ray(r)
        }
    }

    /// Intersects the cone with the half-space of plane `h`.
    fn clip(&mut self, h: usize) -> Outcome {
        // Signs of the live vertices, by vertex id (`None`: not live, or made
        // by this clip, hence on the plane).
        let mut signs: Vec<Option<Sign>> = vec![None; self.rays.len()];
        let (mut any_neg, mut any_pos) = (false, false);
        for f in &self.faces {
            for &v in &f.verts {
                if signs[v].is_none() {
                    let s = self.side(h, v);
                    any_neg |= s == Sign::Negative;
                    any_pos |= s == Sign::Positive;
                    signs[v] = Some(s);
                }
            }
        }
        let sign = |v: usize| signs.get(v).copied().flatten().unwrap_or(Sign::Zero);
        if !any_neg {
            // A face lying in the plane takes the plane's name if it had none.
            for f in &mut self.faces {
                if self.planes[f.plane].label == Label::Start
                    && f.verts.iter().all(|&v| sign(v) == Sign::Zero)
                {
                    f.plane = h;
                }
            }
            return Outcome::Unchanged;
        }
        if !any_pos {
            return Outcome::Empty;
        }
        let mut edge_face: HashMap<(usize, usize), usize> = HashMap::default();
        for (fi, f) in self.faces.iter().enumerate() {
            let k = f.verts.len();
            for i in 0..k {
                edge_face.insert((f.verts[i], f.verts[(i + 1) % k]), fi);
            }
        }
        let mut made: HashMap<(usize, usize), usize> = HashMap::default();
        let faces = std::mem::take(&mut self.faces);
        let mut kept: Vec<Face> = Vec::with_capacity(faces.len() + 1);
        for f in &faces {
            let s: Vec<Sign> = f.verts.iter().map(|&v| sign(v)).collect();
            if !s.contains(&Sign::Negative) {
                kept.push(f.clone());
                continue;
            }
            if !s.contains(&Sign::Positive) {
                continue;
            }
            let k = f.verts.len();
            let mut out = Vec::with_capacity(k + 1);
            for i in 0..k {
                let j = (i + 1) % k;
                let (u, w) = (f.verts[i], f.verts[j]);
                if s[i] != Sign::Negative {
                    out.push(u);
                }
                let crossing = matches!(
                    (s[i], s[j]),
                    (Sign::Positive, Sign::Negative) | (Sign::Negative, Sign::Positive)
                );
                if crossing {
                    let key = (u.min(w), u.max(w));
                    let r = match made.get(&key) {
                        Some(&r) => r,
                        None => {
                            let other = edge_face[&(w, u)];
                            let r = self.meet(f.plane, faces[other].plane, h);
                            made.insert(key, r);
                            r
                        }
                    };
                    out.push(r);
                }
            }
            kept.push(Face {
                plane: f.plane,
                verts: out,
            });
        }
        // The new face: the kept faces' sides lying in the plane, reversed.
        let on = |v: usize| sign(v) == Sign::Zero;
        let mut next: HashMap<usize, usize> = HashMap::default();
        for f in &kept {
            let k = f.verts.len();
            for i in 0..k {
                let (p, q) = (f.verts[i], f.verts[(i + 1) % k]);
                if on(p) && on(q) {
                    next.insert(q, p);
                }
            }
        }
        if let Some(&start) = next.keys().min() {
            let mut cycle = vec![start];
            let mut cur = next[&start];
            while cur != start && cycle.len() <= next.len() {
                cycle.push(cur);
                cur = match next.get(&cur) {
                    Some(&c) => c,
                    None => break,
                };
            }
            debug_assert!(cur == start && cycle.len() == next.len(), "cut face closes");
            if cycle.len() >= 3 {
                kept.push(Face {
                    plane: h,
                    verts: cycle,
                });
            }
        }
        self.faces = kept;
        Outcome::Cut
    }

    /// The faces with rounded, renumbered vertices (all finite).
    fn polyhedron(&self) -> Polyhedron {
        let mut number: HashMap<usize, usize> = HashMap::default();
        let mut vertices = Vec::new();
        let mut faces = Vec::new();
        let mut face_halfspaces = Vec::new();
        for f in &self.faces {
            let loop_: Vec<usize> = f
                .verts
                .iter()
                .map(|&v| {
                    *number.entry(v).or_insert_with(|| {
                        let r = &self.rays[v].exact;
                        debug_assert!(!r[3].is_zero());
                        vertices.push(std::array::from_fn(|i| arith::ratio(&r[i], &r[3])));
                        vertices.len() - 1
                    })
                })
                .collect();
            faces.push(loop_);
            face_halfspaces.push(match self.planes[f.plane].label {
                Label::Halfspace(i) => Some(i),
                _ => None,
            });
        }
        Polyhedron {
            vertices,
            faces,
            face_halfspaces,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view::{view_from, Region};

    fn square(z: f64, lo: f64, hi: f64) -> Vec<[f64; 3]> {
        vec![[lo, lo, z], [hi, lo, z], [hi, hi, z], [lo, hi, z]]
    }

    #[test]
    fn small_light_big_hole_is_unbounded() {
        // A unit light under a 3×3 hole: from far above, the whole light is
        // seen through the hole; the antiumbra widens without end.
        let scene =
            Scene::from_polygons(vec![square(0.0, 1.0, 2.0), square(1.0, 0.0, 3.0)]).unwrap();
        let a = antiumbra(&scene);
        assert!(!a.empty);
        assert!(!a.bounded);
        assert_eq!(a.halfspaces.len(), 1 + 2 * 4);
        let p = a.clipped(2.0);
        assert!(!p.is_empty());
        // From light vertex x = v (v = 1 or 2) the hole x ∈ [0, 3] at z = 1 spans
        // x ∈ [v(1 − z), v + (3 − v) z] at height z; beyond the hole the
        // intersection is [1 − z, 2 + z], of side 1 + 2z (the same in y).
        let exact: f64 = {
            // ∫_1^3 (1 + 2z)² dz
            let f = |z: f64| (1.0 + 2.0 * z).powi(3) / 6.0;
            f(3.0) - f(1.0)
        };
        assert!(
            (p.volume() - exact).abs() < 1e-9 * exact,
            "{} vs {exact}",
            p.volume()
        );
        // Four sides (from x = 1 through the hole edge x = 0, ...), the hole's
        // plane, and the far plane.
        assert!(p.face_halfspaces.iter().filter(|f| f.is_none()).count() == 1);
        let irredundant = a.halfspaces.iter().filter(|h| h.irredundant).count();
        assert_eq!(irredundant, 5, "{:?}", a.halfspaces);
        for x in [[1.5, 1.5, 1.5], [1.5, 1.5, 100.0], [-0.4, 1.5, 1.5]] {
            assert!(a.contains(x));
            assert_eq!(view_from(&scene, x).unwrap().region, Region::Antiumbra);
        }
        assert!(!a.contains([-0.6, 1.5, 1.5]));
    }

    #[test]
    fn big_light_small_hole_is_bounded() {
        // A 3×3 light under a unit hole: the antiumbra is a pyramid beyond the
        // hole, apex where the lines through opposite corners cross.
        let scene =
            Scene::from_polygons(vec![square(0.0, 0.0, 3.0), square(1.0, 1.0, 2.0)]).unwrap();
        let a = antiumbra(&scene);
        assert!(!a.empty);
        assert!(a.bounded);
        let p = a.clipped(10.0);
        // From light vertex x = v (v = 0 or 3) the hole x ∈ [1, 2] spans
        // [v + (1 − v) z, v + (2 − v) z] at height z; beyond the hole the
        // intersection is [z, 3 − z] (side 3 − 2z), vanishing at z = 1.5.
        let exact = {
            let f = |z: f64| -(3.0 - 2.0 * z).powi(3) / 6.0;
            f(1.5) - f(1.0)
        };
        assert!(
            (p.volume() - exact).abs() < 1e-12,
            "{} vs {exact}",
            p.volume()
        );
        assert!(p.face_halfspaces.iter().all(|f| f.is_some()));
        // The four pyramid sides and the hole's plane.
        assert_eq!(p.faces.len(), 5);
        assert_eq!(p.vertices.len(), 5);
        let apex = p
            .vertices
            .iter()
            .copied()
            .fold([0.0; 3], |a, v| if v[2] > a[2] { v } else { a });
        assert_eq!(apex, [1.5, 1.5, 1.5]);
        assert!(a.contains([1.5, 1.5, 1.25]));
        assert!(!a.contains([1.5, 1.5, 1.75]));
        // Apex exactly: the closed antiumbra contains it.
        assert!(a.contains([1.5, 1.5, 1.5]));
    }

    #[test]
    fn blocked_scene_has_empty_antiumbra() {
        let scene = Scene::from_polygons(vec![
            square(0.0, 0.0, 1.0),
            square(1.0, 0.0, 1.0),
            vec![
                [5.0, 0.0, 2.0],
                [6.0, 0.0, 2.0],
                [6.0, 1.0, 2.0],
                [5.0, 1.0, 2.0],
            ],
        ])
        .unwrap();
        let a = antiumbra(&scene);
        assert!(a.empty);
        assert!(a.clipped(5.0).is_empty());
        assert!(a.halfspaces.iter().all(|h| !h.irredundant));
    }

    #[test]
    fn halfspaces_describe_the_exact_ones() {
        let scene =
            Scene::from_polygons(vec![square(0.0, 0.0, 3.0), square(1.0, 1.0, 2.0)]).unwrap();
        let a = antiumbra(&scene);
        let last = &a.halfspaces[0];
        assert_eq!(last.light_vertex, None);
        // Beyond z = 1: outward normal −z, offset −1.
        assert!((last.normal[2] + 1.0).abs() < 1e-15 && (last.offset + 1.0).abs() < 1e-15);
        for h in &a.halfspaces[1..] {
            let v = scene.polygons()[0][h.light_vertex.unwrap()];
            let e = &scene.edges()[h.edge.unwrap()];
            // The plane passes through v, a and b.
            for p in [v, e.from, e.to] {
                assert!((dot(h.normal, p) - h.offset).abs() < 1e-12);
            }
            // The hole's far side is inside.
            let c = [1.5, 1.5, 1.2];
            assert!(dot(h.normal, c) < h.offset);
        }
    }

    #[test]
    fn filter_agrees_with_exact_signs() {
        let mut rng = crate::generate::SplitMix64::new(5);
        let mut big = |bits: u32| -> BigInt {
            let mut x = BigInt::from(rng.next_u64() >> 1);
            for _ in 0..bits / 63 {
                x = (x << 63usize) + BigInt::from(rng.next_u64() >> 1);
            }
            if rng.next_u64() % 2 == 0 {
                -x
            } else {
                x
            }
        };
        let (mut decided, mut declined) = (0, 0);
        for trial in 0..3000 {
            let bits = [60, 200, 700][trial % 3];
            let rows: Vec<[BigInt; 4]> = (0..3)
                .map(|i| std::array::from_fn(|_| big(bits + 40 * i)))
                .collect();
            let r = cross4(&rows[0], &rows[1], &rows[2]);
            // Exactly zero against its rows; nearly zero against a perturbed
            // row; generic against a random one.
            let mut near = rows[trial % 3].clone();
            near[trial % 4] += BigInt::from(1 + (trial as i64 % 5));
            let random: [BigInt; 4] = std::array::from_fn(|_| big(bits));
            for p in [rows[0].clone(), near, random] {
                let exact = arith::sign(&dot4(&p, &r));
                match filtered_sign(&arith::approx(&p), &arith::approx(&r)) {
                    Some(s) => {
                        assert_eq!(s, exact, "trial {trial}");
                        decided += 1;
                    }
                    None => declined += 1,
                }
            }
        }
        assert!(decided > 2500 && declined > 1000, "{decided} {declined}");
    }

    #[test]
    fn degenerate_doorways() {
        // Parallel doorways: many planes through one edge, coplanar light and
        // hole sides. The clipped antiumbra must be a clean convex polyhedron.
        let scene = crate::generate::doorways_parallel(2, 0.25);
        let a = antiumbra(&scene);
        let p = a.clipped(3.0);
        if !a.empty {
            assert!(p.volume() > 0.0);
            for f in &p.faces {
                assert!(f.len() >= 3);
            }
            let c = p.vertex_centroid().unwrap();
            assert!(a.contains(c));
        }
    }
}
