//! Extremal swaths and the boundary of the antipenumbra (paper, sections 4–6).
//!
//! A *swath* is a one-parameter family of stabbing lines tight on three
//! generator edges: the trace of a 2-face of the polytope `∩ h_k⁺` on the
//! Plücker quadric, a conic arc in 5D and a planar (VE) or regulus (EEE) patch
//! in 3D. Its two ends are extremal stabbing lines. [`swaths`] finds every swath
//! and classifies it as *penumbral* (on the boundary of the antipenumbra) or
//! *internal*; [`components`] links the penumbral swaths, across the extremal
//! lines they share, into closed loops, one per connected component of the
//! antipenumbra's boundary.
//!
//! # Arcs of a 2-face
//!
//! A 2-face `F` is the cone over a convex spherical polygon with vertices `r_i`
//! spanning a 3-dimensional subspace `W`. The quadric `x ⊙ x` restricted to `W`
//! is a ternary quadratic form whose inertia is known **exactly**: (1,1) for a
//! VE face; for an EEE face, from the generators' side signs (`W` is the
//! `⊙`-complement of the span of the generator lines, see `eee_inertia`); for
//! a degenerate face, by Descartes' rule of signs on the characteristic
//! polynomial of the Gram matrix `G_ij = r_i ⊙ r_j` of three vertices (ball
//! arithmetic with a big-integer fallback). The inertia picks the shape of the
//! zero set in the sphere of `W`:
//!
//! * inertia (2,1) or (1,2): a proper conic, two antipodal loops. With `W`'s
//!   orthonormal eigenbasis `e_o` (the eigenvalue of odd sign), `e_1`, `e_2`, a
//!   loop is `u(θ) = σ e_o/√|λ_o| + cos θ e_1/√|λ_1| + sin θ e_2/√|λ_2|`,
//!   `σ = ±1` (EEE faces);
//! * inertia (1,1): a line pair, two great circles (VE faces: the lines through
//!   the vertex `v` meeting edge `C`, and the lines in `v`'s polygon plane; the
//!   latter hold no stabbing line, see below);
//! * inertia (1,0) or (0,1): one great circle;
//! * definite, or rank 2 semidefinite: at most one point, no arc;
//! * rank 0: all of `W` is on the quadric — a two-parameter family (all lines in
//!   one plane, or all through one point). It is reported as one `degenerate`
//!   swath whose ends are the extremal lines at `F`'s vertices, classified
//!   exactly by the `family` module (the plane `V` of its generators and the
//!   sides of `V` the tight polygons lie on; the point type cannot occur).
//!
//! The curve crosses the boundary of `F` exactly at the extremal lines on `F`'s
//! edges ([`FaceRef::Edge`]) and at `F`'s vertices on the quadric
//! ([`FaceRef::Vertex`]); those crossings were decided exactly by
//! [`crate::stabbing::extremal_lines`]. Which crossings bound an arc inside
//! `F` is decided **exactly** by a walk along the boundary of `F` (the private
//! `arcorder` module, documented there): the crossings' order along `∂F` is
//! combinatorial (the face's vertex cycle; on an edge with two crossings,
//! `stabbing` lists the one nearer the edge's first vertex first), and for a
//! proper conic the crossings of one loop have the same cyclic order along the
//! loop as along `∂F` (both bound the convex set `F ∩ N`, `N` the loop's
//! nappe); the piece of the loop between two consecutive crossings is inside
//! `F` exactly when the arc of `∂F` between them is outside `N` (it holds a
//! crossing of the other loop, or `x ⊙ x` has the even sign there, read off a
//! vertex or the edge's quadratic), and two crossings are on one loop when
//! exact rational points of their nappes (vertices, extrema of an edge's
//! quadratic, tangencies) have a side product of the odd sign. A great circle
//! (VE faces: only the circle of lines through `v` holds stabbing lines; rank 2
//! faces: two rational circles, told apart by `x ⊙ y = 0` on their rational
//! crossings; rank 1) meets the convex `F` in one arc at most, inside exactly
//! when its two crossings are not on one closed edge of `F`. The `f64` angles
//! `θ` only parametrise the arcs (constructions): of the two arcs of the curve
//! between an exact pair, the one containing no other crossing of its loop (a
//! circle: the one under `π`; two crossings: the one whose midpoint is deeper
//! inside `F`). If the walk meets an inconsistency it rules out, the old
//! numerical pairing decides (sorted angles, each piece's midpoint tested
//! exactly on a rational line *of the curve* next to it: for EEE the regulus
//! parametrised by a point of the first generator, for VE the pencil through
//! `v`, for degenerate rank-2 faces the pencil of the `containment` module);
//! counted by [`arc_order_stats`], and never seen in the tests.
//! A face can thus carry
//! several arcs (a conic crossing it more than once), arcs meeting at a shared
//! vertex line, or none. A closed loop cannot lie inside a face: its lines would
//! have to meet every point of a generator edge's line.
//!
//! A polytope *edge* `(u, w)` entirely on the quadric (`r_u ⊙ r_w = 0` with
//! both vertex lines on it; degenerate input) is a pencil of lines through a
//! point `v` in a plane `V`, `(1 − t) r_u + t r_w`. It is one swath
//! ([`SwathFace::Edge`]) between its two vertex lines, classified exactly by
//! the sides of `V` the polygons tight on it lie on (see `pencil_class`), so
//! the walk of [`components_in`] passes through it like through any swath.
//!
//! With a lineality line `L` (all polygon planes share one line) the swaths are
//! the *edges* `[r_1, r_2]` of the pointed part: each `x = λ_1 r_1 + λ_2 r_2`
//! gives the single real line `x + t L`, `t = −(x ⊙ x)/(2 x ⊙ L)`, so the whole
//! edge is one arc between the extremal lines at `r_1` and `r_2`. An edge with
//! `x ⊙ L = 0` at an end has no line there and is skipped.
//!
//! # Kind and class
//!
//! The generators are the constraints tight on the face ([`swath_kind`]): `VE`
//! when two are adjacent edges of one polygon `P` (at vertex `v`) and the third
//! an edge `C` of another polygon `Q`; `EEE` when they are three edges of three
//! polygons, pairwise skew (exact `orient3d`); otherwise `degenerate`.
//!
//! *VE* (paper 5.2), exact: with `S` the plane through `C` and `v`, oriented so
//! that `Q` is above it, the swath is penumbral iff no vertex of `P` lies
//! strictly above `S` (`orient3d` on input points). A vertex of `P` *on* `S`
//! happens when `C` is coplanar with `A` or `B`; the closed test is still
//! right, since every stabbing line then meets `P` in the closed lower side and
//! `Q` in the closed upper side.
//!
//! *EEE* (paper 5.1), exact and independent of the sample line: at a line `ℓ`
//! with direction `d` meeting the generators `e_a, e_b, e_c` (polygons
//! `a < b < c`), the vectors are `N_i = ε_i d × e_i`, and the orientation of the
//! polygons makes `ε_i = −1` for every edge (`(e_i × w_i) · d < 0` for `w_i`
//! pointing into the polygon). By `(d × e_i) × (d × e_j) = det(d, e_i, e_j) d`
//! the three `N_i` positively span the plane — cannot be contained — iff
//! `det(d, e_a, e_b)`, `det(d, e_b, e_c)` and `det(d, e_c, e_a)` have one sign.
//! `ℓ` reaches `e_i` before `e_j` when `i < j`, so `d` is a positive multiple of
//! the vector between the meeting points and
//! `sign det(d, e_i, e_j) = orient3d(e_i.from, e_i.to, e_j.from, e_j.to)`, a
//! constant of the generators (this is the paper's observation that containment
//! is constant along the swath, section 5.3). So the swath is penumbral iff
//! `S(a,b) = S(b,c) = −S(a,c)` with `S` that exact sign.
//!
//! *Degenerate* swaths (coplanar, parallel or concurrent generators, more
//! than three tight constraints), where the containment function is
//! indeterminate, are classified **exactly** by the probe-line criterion of
//! the `containment` module: with `W` the face's span and `X` a point beyond
//! the last hole on a line of the swath, the line `y` through `X` meeting every
//! line of `W` (the other ruling) measures to first order on which side of the
//! swath surface a motion of the line passes, and the swath is penumbral iff
//! `±y` lies in the cone spanned by the generators' Plücker points (Farkas).
//! It reduces to the paper's test for three skew edges and stays determinate
//! for any generators. The probe `(ℓ, X)` is built in exact rational
//! arithmetic (the degenerate faces met have a rank-2 form: two pencils with
//! rational centre and plane) and *certified* (`ℓ` strictly positive on every
//! non-generator constraint, `X` strictly beyond the last hole); the test
//! cross-checks it against the separating-plane test on every VE swath.
//! A rank-3 face with four or more skew generators (on one regulus) has no
//! rational probe line; it is classified exactly by the other ruling (the
//! `ruling` module: the probe's `y` lives on the conic `W^⊥ ∩ Q` through the
//! generators, and its arc beyond the last hole is found combinatorially).
//! A rank-2 face no sample certifies gets a probe line built from its
//! constraints alone (`containment::interval_class`, decided when every
//! pencil through the face's interior gives one class). Only when none of
//! this applies — a rank-1 face, or a rank-2 face with two pencils of
//! different classes through it and no certified sample; never seen in the
//! tests — is the class still numerical: at three lines along the
//! swath a point `X` beyond the last hole is displaced by `±10⁻⁶`, `±10⁻⁸` and
//! `±10⁻¹⁰` of the line's length across the swath surface, each displaced point
//! is tested for seeing a positive area of the light, lit on both sides at some
//! displacement means internal, and the majority of the three lines decides
//! (penumbral on a tie); [`Swath::exact_class`] is then `false`.
//!
//! # What is exact
//!
//! Exact: which faces, vertices and edges exist and are tight where
//! ([`crate::polytope`]); which extremal lines exist and where
//! ([`crate::stabbing`]); the inertia of each face's conic; the kind; the class
//! of VE, EEE and degenerate swaths; which crossings of a face's curve bound an
//! arc inside the face, on which loop or circle, and in which order (the
//! boundary walk above, with its counts in [`arc_order_stats`]). Approximate:
//! the parametrisation of each arc (`f64` angles from rounded coordinates and
//! an `f64` eigen-decomposition; `ArcOrderStats::f64_differs` counts the curves
//! where those angles disagree with the exact order), the sample lines, and the
//! class of a degenerate swath no probe certifies (flagged by
//! [`Swath::exact_class`]; none in the tests). Two-parameter families are
//! classified exactly (`family`).

use rustc_hash::FxHashMap as HashMap;
use smallvec::SmallVec;

use num_bigint::BigInt;

use crate::arcorder::{self, Shape};
use crate::containment::{exact_inside, probe_class, Curve as ExactCurve, ExactScene};
use crate::kernel::filter::Ball;
use crate::kernel::predicates::{orient3d, side_sign};
use crate::kernel::{exact, Sign};
use crate::lattice::Faces2;
use crate::plucker::{self, side_ball, side_exact, Plucker};
use crate::polytope::{FaceLattice, Polytope};
use crate::scene::Scene;
use crate::stabbing::{through_points, ExtremalLine, FaceRef};
use crate::vec3::{add, cross, dot, norm, scale, sub, unit};

/// Number of sample lines reported along each swath (both ends included).
pub const SAMPLES: usize = 9;

/// Relative margin of the strict "inside the face" test of an arc's midpoint.
const INSIDE_MARGIN: f64 = 1e-11;

/// The kind of a swath, from its generator edges (paper, section 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SwathKind {
    /// Planar: lines through a vertex of one polygon meeting an edge of another.
    VE,
    /// A regulus patch: lines meeting three pairwise skew edges of three
    /// polygons.
    EEE,
    /// Anything else: coplanar or parallel generators, more than three tight
    /// constraints, a two-parameter family.
    Degenerate,
}

impl SwathKind {
    /// The name used in JSON output: `VE`, `EEE` or `degenerate`.
    pub fn name(self) -> &'static str {
        match self {
            SwathKind::VE => "VE",
            SwathKind::EEE => "EEE",
            SwathKind::Degenerate => "degenerate",
        }
    }
}

/// Whether a swath bounds the antipenumbra (paper, section 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SwathClass {
    /// On the boundary: stabbing lines exist on one side only.
    Penumbral,
    /// Inside: stabbing lines exist on both sides.
    Internal,
}

impl SwathClass {
    /// The name used in JSON output: `penumbral` or `internal`.
    pub fn name(self) -> &'static str {
        match self {
            SwathClass::Penumbral => "penumbral",
            SwathClass::Internal => "internal",
        }
    }
}

/// Where on the polytope a swath lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SwathFace {
    /// A 2-face: index into `lattice.faces[2]`.
    Face(usize),
    /// With a lineality line: an edge of the pointed part, index into
    /// [`Polytope::edges`] (its span with `L` is a 2-face of the full cone).
    /// Without one: a polytope edge lying entirely on the quadric (a pencil of
    /// stabbing lines, see [`swaths`]).
    Edge(usize),
}

/// One extremal swath.
#[derive(Debug, Clone, PartialEq)]
pub struct Swath {
    /// VE, EEE or degenerate.
    pub kind: SwathKind,
    /// Penumbral or internal.
    pub class: SwathClass,
    /// Whether `class` was decided exactly (VE and EEE swaths by the paper's
    /// tests, degenerate ones by a certified probe line, pencils and
    /// two-parameter families by the sides of their plane, swaths on a
    /// regulus with many generators by the other ruling) rather than
    /// numerically (degenerate swaths of rank 1, or of rank 2 with no
    /// certified probe; none in the tests).
    pub exact_class: bool,
    /// The face of the polytope whose trace it is.
    pub face: SwathFace,
    /// The generator edges: global ids of the constraints tight on the face,
    /// ascending (three unless degenerate).
    pub edges: Vec<usize>,
    /// Ids of its end lines in [`crate::stabbing::Computation::extremal_lines`]:
    /// the two ends of the arc, in the order of [`Swath::samples`]; for a
    /// two-parameter family, the lines at the face's vertices in cyclic order.
    pub ends: Vec<usize>,
    /// Whether the whole face lies on the quadric (a two-parameter family).
    pub family: bool,
    /// Stabbing lines along the swath, each as its crossings of the first and
    /// the last polygon planes. For an arc: [`SAMPLES`] lines from `ends[0]` to
    /// `ends[1]`, both ends included. For a family: its vertex lines, points
    /// between them on its boundary and points inside.
    pub samples: Vec<[[f64; 3]; 2]>,
    /// The same lines as unit Plücker coordinates in scene units.
    pub lines: Vec<Plucker>,
    /// The swath's lines as a one-parameter family (see [`SwathArc`]); `None`
    /// for a two-parameter family.
    pub arc: Option<SwathArc>,
}

/// The lines of an arc swath as a closed-form family in scene Plücker
/// coordinates (not normalised; orientation may flip along the family), from
/// the end line `ends[0]` (parameter 0) to `ends[1]` (parameter 1). The
/// coordinates are `f64` constructions of the exact curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SwathArc {
    /// `c[0] + cos θ c[1] + sin θ c[2]` for `θ` from `from` to `to`: a conic
    /// of the face's span when `c[0] ≠ 0`, a great circle (a pencil of lines
    /// through a point in a plane) when `c[0] = 0`.
    Trig {
        /// The three coefficient six-tuples.
        c: [[f64; 6]; 3],
        /// `θ` at parameter 0.
        from: f64,
        /// `θ` at parameter 1.
        to: f64,
    },
    /// `c[0] + t c[1] + t² c[2]` for `t ∈ [0, 1]` (swaths on the edges of
    /// the pointed part when all polygon planes share a line).
    Quadratic {
        /// The three coefficient six-tuples.
        c: [[f64; 6]; 3],
    },
}

impl SwathArc {
    /// The homogeneous line at parameter `t ∈ [0, 1]`.
    pub fn line_at(&self, t: f64) -> Plucker {
        let (c, w) = self.basis_weights(t);
        Plucker(std::array::from_fn(|j| {
            w[0] * c[0][j] + w[1] * c[1][j] + w[2] * c[2][j]
        }))
    }

    /// The coefficients and the weights `w(t)` with `line_at(t) = Σ w_k c_k`:
    /// `(1, cos θ, sin θ)` or `(1, t, t²)`.
    pub fn basis_weights(&self, t: f64) -> ([[f64; 6]; 3], [f64; 3]) {
        match *self {
            SwathArc::Trig { c, from, to } => {
                let th = from + (to - from) * t;
                (c, [1.0, th.cos(), th.sin()])
            }
            SwathArc::Quadratic { c } => (c, [1.0, t, t * t]),
        }
    }
}

impl Swath {
    /// The stabbing line of the swath at parameter `t ∈ [0, 1]` along its arc
    /// (see [`SwathArc`]; `t = 0` at `ends[0]`, `t = 1` at `ends[1]`): unit
    /// Plücker coordinates oriented from the light forward, and its crossings
    /// of the first and last polygon planes. `None` for a two-parameter
    /// family, for `t` outside `[0, 1]`, or where the construction fails (a
    /// line parallel to the first or last polygon plane). An `f64`
    /// construction: use it for dense drawing, not for decisions.
    pub fn line_at(&self, scene: &Scene, t: f64) -> Option<(Plucker, [[f64; 3]; 2])> {
        if !(0.0..=1.0).contains(&t) {
            return None;
        }
        let pl = self.arc.as_ref()?.line_at(t);
        if pl.0.iter().all(|&v| v == 0.0) || pl.0.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let through = through_points(scene, &pl);
        if !through.iter().flatten().all(|v| v.is_finite()) || through[0] == through[1] {
            return None;
        }
        Some((
            Plucker::from_points(through[0], through[1]).normalized(),
            through,
        ))
    }
}

/// One connected component of the antipenumbra's boundary.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Component {
    /// Its penumbral swaths (indices into the swath list), in loop order: each
    /// consecutive pair (and the last with the first) shares an end line.
    pub swaths: Vec<usize>,
    /// Whether they form a closed loop in which each end line is shared by
    /// exactly two consecutive swaths; when `false` (degenerate input) the
    /// order is breadth-first and only connectivity is meaningful.
    pub closed: bool,
    /// Penumbral swaths of the component that the walk does not follow: the
    /// second half of the ring of pencils around a planar piece of the
    /// boundary (see [`components_in`]), which covers the same piece as the
    /// half in [`Component::swaths`]. Empty for generic input.
    pub inner: Vec<usize>,
}

// ---------------------------------------------------------------------------
// small vector helpers

type V3 = [f64; 3];

fn dot6(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn unit6(a: [f64; 6]) -> [f64; 6] {
    let n = dot6(&a, &a).sqrt();
    if n > 0.0 {
        a.map(|x| x / n)
    } else {
        a
    }
}

/// Direction `q − p` of a Plücker six-tuple.
fn direction(x: &[f64; 6]) -> V3 {
    [-x[2], x[5], -x[4]]
}

/// Moment `p × q` of a Plücker six-tuple.
fn moment(x: &[f64; 6]) -> V3 {
    [x[3], -x[1], x[0]]
}

fn pack(d: V3, m: V3) -> [f64; 6] {
    [m[2], -m[1], -d[0], m[0], -d[2], d[1]]
}

// ---------------------------------------------------------------------------
// a well-conditioned frame

/// Plücker coordinates relative to the scene's centre `c` and half-size `s`:
/// the line through `c + s p̂` with direction `d̂` has `d̂ = d/s`,
/// `m̂ = (m − c × d)/s²`. The map is linear, keeps orientation and multiplies
/// every side product by `1/s³`.
struct Frame {
    c: V3,
    s: f64,
    /// The input in exact integers, built on first use (degenerate swaths).
    exact: std::cell::OnceCell<ExactScene>,
}

impl Frame {
    fn new(scene: &Scene) -> Frame {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for poly in scene.polygons() {
            for v in poly {
                for j in 0..3 {
                    lo[j] = lo[j].min(v[j]);
                    hi[j] = hi[j].max(v[j]);
                }
            }
        }
        let c: V3 = std::array::from_fn(|j| 0.5 * (lo[j] + hi[j]));
        let s = (0..3).map(|j| 0.5 * (hi[j] - lo[j])).fold(0.0, f64::max);
        Frame {
            c,
            s: if s > 0.0 && s.is_finite() { s } else { 1.0 },
            exact: std::cell::OnceCell::new(),
        }
    }

    fn exact(&self, scene: &Scene) -> &ExactScene {
        self.exact.get_or_init(|| ExactScene::new(scene))
    }

    fn to_local(&self, x: &[f64; 6]) -> [f64; 6] {
        let d = direction(x);
        let m = sub(moment(x), cross(self.c, d));
        pack(scale(d, 1.0 / self.s), scale(m, 1.0 / (self.s * self.s)))
    }

    /// The inverse of [`Frame::to_local`] (linear).
    fn to_scene(&self, x: &[f64; 6]) -> [f64; 6] {
        let d = scale(direction(x), self.s);
        let m = add(scale(moment(x), self.s * self.s), cross(self.c, d));
        pack(d, m)
    }

    /// The scene line of local coordinates `x`: a point and a direction.
    fn line(&self, x: &[f64; 6]) -> Option<(V3, V3)> {
        let (p, d) = Plucker(*x).to_line()?;
        Some((add(self.c, scale(p, self.s)), d))
    }

    /// The scene line of local coordinates `x` as unit Plücker coordinates and
    /// its crossings of the first and last polygon planes.
    fn sample(&self, scene: &Scene, x: &[f64; 6]) -> Option<(Plucker, [[f64; 3]; 2])> {
        let (p, d) = self.line(x)?;
        let q = add(p, scale(unit(d), self.s));
        let pl = Plucker::from_points(p, q).normalized();
        let through = through_points(scene, &pl);
        if through.iter().flatten().all(|v| v.is_finite()) {
            Some((pl, through))
        } else {
            None
        }
    }
}

// ---------------------------------------------------------------------------
// exact inertia of the quadric on a face

/// Signs of the invariants `c1 = tr G`, `c2` (sum of principal 2-minors) and
/// `c3 = det G` of a symmetric 3×3 matrix, generic over the number type.
macro_rules! invariants {
    ($g:expr, $add:expr, $sub:expr, $mul:expr) => {{
        let g = $g;
        let c1 = $add($add(g[0][0].clone(), g[1][1].clone()), g[2][2].clone());
        let m01 = $sub(
            $mul(g[0][0].clone(), g[1][1].clone()),
            $mul(g[0][1].clone(), g[0][1].clone()),
        );
        let m02 = $sub(
            $mul(g[0][0].clone(), g[2][2].clone()),
            $mul(g[0][2].clone(), g[0][2].clone()),
        );
        let m12 = $sub(
            $mul(g[1][1].clone(), g[2][2].clone()),
            $mul(g[1][2].clone(), g[1][2].clone()),
        );
        let c2 = $add($add(m01, m02), m12.clone());
        let t1 = $mul(g[0][0].clone(), m12);
        let t2 = $mul(
            g[0][1].clone(),
            $sub(
                $mul(g[0][1].clone(), g[2][2].clone()),
                $mul(g[1][2].clone(), g[0][2].clone()),
            ),
        );
        let t3 = $mul(
            g[0][2].clone(),
            $sub(
                $mul(g[0][1].clone(), g[1][2].clone()),
                $mul(g[1][1].clone(), g[0][2].clone()),
            ),
        );
        let c3 = $add($sub(t1, t2), t3);
        (c1, c2, c3)
    }};
}

/// The exact inertia `(positive, negative)` of `x ⊙ x` on the span of three
/// independent vertices (Sylvester: the Gram matrix in any basis has it).
fn inertia(polytope: &Polytope, vs: [usize; 3]) -> (usize, usize) {
    let b = vs.map(|v| polytope.balls(v));
    let g: [[Ball; 3]; 3] =
        std::array::from_fn(|i| std::array::from_fn(|j| side_ball(&b[i], &b[j])));
    let (c1, c2, c3) = invariants!(
        g,
        |x: Ball, y| x.plus(y),
        |x: Ball, y| x.minus(y),
        |x: Ball, y| x.times(y)
    );
    let signs = match (c1.sign(), c2.sign(), c3.sign()) {
        (Some(a), Some(b), Some(c)) => [a, b, c],
        _ => {
            let e = vs.map(|v| polytope.exact_full(v));
            let g: [[BigInt; 3]; 3] =
                std::array::from_fn(|i| std::array::from_fn(|j| side_exact(&e[i], &e[j])));
            let (c1, c2, c3) = invariants!(
                g,
                |x: BigInt, y: BigInt| x + y,
                |x: BigInt, y: BigInt| x - y,
                |x: BigInt, y: BigInt| x * y
            );
            [exact::sign(&c1), exact::sign(&c2), exact::sign(&c3)]
        }
    };
    // Characteristic polynomial t³ − c1 t² + c2 t − c3 has real roots only:
    // Descartes' rule counts them exactly.
    let changes = |seq: [i8; 4]| -> usize {
        let nz: Vec<i8> = seq.into_iter().filter(|&s| s != 0).collect();
        nz.windows(2).filter(|w| w[0] != w[1]).count()
    };
    let s = signs.map(|x| x as i8);
    let pos = changes([1, -s[0], s[1], -s[2]]);
    let neg = changes([1, s[0], s[1], s[2]]);
    (pos, neg)
}

/// The inertia of `x ⊙ x` on the face of three pairwise skew generators
/// `a, b, c`, exactly from their side signs. The face spans the
/// `⊙`-orthogonal complement `W` of `U = span(a, b, c)`; the Gram matrix of
/// `U` has zero diagonal and determinant `2 (a⊙b)(b⊙c)(a⊙c) ≠ 0`, so the form is
/// non-degenerate on `U` with inertia (1,2) when that is positive and (2,1)
/// when negative (zero trace), and `W` has the complement in (3,3).
fn eee_inertia(scene: &Scene, generators: &[usize]) -> (usize, usize) {
    let e = scene.edges();
    let s = |i: usize, j: usize| {
        let (a, b) = (&e[generators[i]], &e[generators[j]]);
        side_sign(a.from, a.to, b.from, b.to) as i8
    };
    if s(0, 1) * s(1, 2) * s(0, 2) > 0 {
        (2, 1)
    } else {
        (1, 2)
    }
}

// ---------------------------------------------------------------------------
// symmetric 3×3 eigen-decomposition (cyclic Jacobi)

/// Eigenvalues (descending) and unit eigenvectors of a symmetric 3×3 matrix.
fn eigen_sym3(m: [[f64; 3]; 3]) -> ([f64; 3], [V3; 3]) {
    let mut a = m;
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let scale: f64 = m.iter().flatten().map(|x| x * x).sum::<f64>();
    for _ in 0..64 {
        let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        if off <= 1e-36 * scale || off == 0.0 {
            break;
        }
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = if theta.is_finite() {
                theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
            } else {
                0.0
            };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // rotation R = I with R[p][p] = R[q][q] = c, R[p][q] = s, R[q][p] = −s;
            // a ← Rᵀ a R, v ← v R, applied to the two affected columns and
            // rows only (the same roundings as the full products)
            rotate_columns(&mut a, p, q, c, s);
            rotate_rows(&mut a, p, q, c, s);
            rotate_columns(&mut v, p, q, c, s);
        }
    }
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&i, &j| a[j][j].total_cmp(&a[i][i]));
    let vals = idx.map(|i| a[i][i]);
    let vecs = idx.map(|i| [v[0][i], v[1][i], v[2][i]]);
    (vals, vecs)
}

/// `m ← m R` for the rotation `R` of [`eigen_sym3`] in the plane `(p, q)`.
fn rotate_columns(m: &mut [[f64; 3]; 3], p: usize, q: usize, c: f64, s: f64) {
    for row in m.iter_mut() {
        let (x, y) = (row[p], row[q]);
        row[p] = x * c + y * -s;
        row[q] = x * s + y * c;
    }
}

/// `m ← Rᵀ m` for the rotation `R` of [`eigen_sym3`] in the plane `(p, q)`.
fn rotate_rows(m: &mut [[f64; 3]; 3], p: usize, q: usize, c: f64, s: f64) {
    let (rp, rq) = (m[p], m[q]);
    m[p] = std::array::from_fn(|j| c * rp[j] + -s * rq[j]);
    m[q] = std::array::from_fn(|j| s * rp[j] + c * rq[j]);
}

// ---------------------------------------------------------------------------
// curves in the sphere of a face's span

/// A closed curve of the quadric's zero set in the unit sphere of a face's
/// 3-dimensional span (coordinates in its orthonormal basis).
#[derive(Debug, Clone, Copy)]
enum Curve {
    /// `σ o + cos θ a + sin θ b`; a point `u` is on it when `u · ô` has the sign
    /// `σ`, at `θ = atan2(u · b̂ …, u · â …)`.
    Conic {
        o: V3,
        a: V3,
        b: V3,
        /// unit eigenvectors and `√|λ|` for the parameter.
        eo: V3,
        ea: V3,
        eb: V3,
        ro: f64,
        ra: f64,
        rb: f64,
        sigma: f64,
    },
    /// The great circle `cos φ g1 + sin φ g2` (unit normal `n`).
    Circle { g1: V3, g2: V3, n: V3 },
}

impl Curve {
    /// `point(θ) = k[0] + cos θ k[1] + sin θ k[2]`.
    fn coefficients(&self) -> [V3; 3] {
        match *self {
            Curve::Conic { o, a, b, sigma, .. } => [scale(o, sigma), a, b],
            Curve::Circle { g1, g2, .. } => [[0.0; 3], g1, g2],
        }
    }

    fn point(&self, t: f64) -> V3 {
        match *self {
            Curve::Conic { o, a, b, sigma, .. } => {
                add(scale(o, sigma), add(scale(a, t.cos()), scale(b, t.sin())))
            }
            Curve::Circle { g1, g2, .. } => add(scale(g1, t.cos()), scale(g2, t.sin())),
        }
    }

    /// The parameter of a unit vector `u` assumed on (or next to) the curve,
    /// and how far off the curve it is (0 on it).
    fn locate(&self, u: V3) -> (f64, f64) {
        match *self {
            Curve::Conic {
                eo,
                ea,
                eb,
                ro,
                ra,
                rb,
                sigma,
                ..
            } => {
                let al = dot(u, eo) * ro;
                let be = dot(u, ea) * ra;
                let ga = dot(u, eb) * rb;
                let off = if al * sigma > 0.0 { 0.0 } else { 1.0 };
                (ga.atan2(be), off)
            }
            Curve::Circle { g1, g2, n } => (dot(u, g2).atan2(dot(u, g1)), dot(u, n).abs()),
        }
    }
}

// ---------------------------------------------------------------------------
// the swaths

/// Extremal lines by vertex and by polytope edge (indexed directly: most
/// entries are empty and cost no allocation).
struct Incidence {
    by_vertex: Vec<Vec<usize>>,
    by_edge: Vec<Vec<usize>>,
}

impl Incidence {
    fn new(lines: &[ExtremalLine], vertices: usize, edges: usize) -> Incidence {
        let mut by_vertex: Vec<Vec<usize>> = vec![Vec::new(); vertices];
        let mut by_edge: Vec<Vec<usize>> = vec![Vec::new(); edges];
        for (i, l) in lines.iter().enumerate() {
            match l.face {
                FaceRef::Vertex(v) => by_vertex[v].push(i),
                FaceRef::Edge(e) => by_edge[e].push(i),
            }
        }
        Incidence { by_vertex, by_edge }
    }

    /// The extremal lines at vertex `v` (empty when none).
    fn vertex(&self, v: usize) -> &[usize] {
        self.by_vertex.get(v).map_or(&[], |l| l.as_slice())
    }

    /// The extremal lines inside polytope edge `e` (empty when none).
    fn edge(&self, e: usize) -> &[usize] {
        self.by_edge.get(e).map_or(&[], |l| l.as_slice())
    }
}

/// Every extremal swath of a computed polytope, classified; see the
/// [module documentation](self). `lines` must be
/// [`crate::stabbing::extremal_lines`]`(scene, polytope)` and `lattice`
/// `polytope.face_lattice()`.
pub fn swaths(
    scene: &Scene,
    polytope: &Polytope,
    lattice: &FaceLattice,
    lines: &[ExtremalLine],
) -> Vec<Swath> {
    swaths_in(scene, polytope, lattice, lines)
}

/// [`swaths`] reading the 1- and 2-faces from `lattice` (a whole lattice, or
/// the part [`crate::compute`] builds before the rest is asked for).
pub(crate) fn swaths_in(
    scene: &Scene,
    polytope: &Polytope,
    lattice: &dyn Faces2,
    lines: &[ExtremalLine],
) -> Vec<Swath> {
    if lines.is_empty() || polytope.is_empty() {
        return Vec::new();
    }
    let frame = Frame::new(scene);
    let inc = Incidence::new(lines, polytope.vertices().len(), polytope.edges().len());
    if let Some(l) = polytope.lineality() {
        return lineality_swaths(scene, polytope, lines, &inc, &frame, l);
    }
    let Some(faces2) = lattice.two_face_count() else {
        return Vec::new();
    };
    // the polytope edge of each lattice 1-face (the edge list is sorted)
    let pedges = polytope.edges();
    let lattice_edges: Vec<Option<usize>> = (0..lattice.edge_count())
        .map(|s| {
            let [u, w] = lattice.edge_vertices(s);
            pedges.binary_search(&(u.min(w), u.max(w))).ok()
        })
        .collect();
    let mut out = Vec::new();
    let mut ends: Vec<usize> = Vec::new();
    let mut edges: Vec<(usize, usize)> = Vec::new();
    for fi in 0..faces2 {
        let face = lattice.two_face(fi);
        // most faces miss the quadric: count their crossings before collecting
        let crossings: usize = face
            .vertices
            .iter()
            .map(|&v| inc.vertex(v).len())
            .chain(
                face.subfaces
                    .iter()
                    .map(|&s| lattice_edges[s].map_or(0, |e| inc.edge(e).len())),
            )
            .sum();
        if crossings < 2 || face.vertices.len() < 3 {
            continue;
        }
        ends.clear();
        for &v in face.vertices {
            ends.extend_from_slice(inc.vertex(v));
        }
        edges.clear();
        edges.extend(
            face.subfaces
                .iter()
                .filter_map(|&s| Some((s, lattice_edges[s]?))),
        );
        for &(_, e) in &edges {
            ends.extend_from_slice(inc.edge(e));
        }
        face_swaths(
            scene, polytope, lattice, lines, &frame, &inc, fi, &edges, &ends, &mut out,
        );
    }
    // polytope edges entirely on the quadric: pencils (one-parameter families
    // on a 1-face), unless a two-parameter family already covers them
    for (ei, &(u, w)) in pedges.iter().enumerate() {
        let (Some(&a), Some(&b)) = (inc.vertex(u).first(), inc.vertex(w).first()) else {
            continue;
        };
        if !lines[a].bounds_family || !lines[b].bounds_family {
            continue;
        }
        if out
            .iter()
            .any(|s| s.family && s.ends.contains(&a) && s.ends.contains(&b))
        {
            continue;
        }
        if crate::stabbing::side_sign(polytope, u, w) != Sign::Zero {
            continue;
        }
        if let Some(sw) = edge_family_swath(scene, polytope, lines, &frame, ei, [a, b]) {
            out.push(sw);
        }
    }
    out
}

/// The swath of a polytope edge `ei = (u, w)` entirely on the quadric, with
/// the vertex lines `ends`: a pencil of lines through a point `v` in a plane
/// `V`, `x(t) = (1 − t) r_u + t r_w` (every combination is a line, as
/// `r_u ⊙ r_u = r_w ⊙ r_w = r_u ⊙ r_w = 0`). Built only when the tight
/// constraints hold two adjacent edges of one polygon meeting at `v` (an input
/// vertex) and an edge `C` of another polygon whose line misses `v`, so that
/// `V` is the plane through `C` and `v`, exact in input points; `None`
/// otherwise, or when the class is not decided (see [`pencil_class`]).
fn edge_family_swath(
    scene: &Scene,
    polytope: &Polytope,
    lines: &[ExtremalLine],
    frame: &Frame,
    ei: usize,
    ends: [usize; 2],
) -> Option<Swath> {
    let pv = polytope.vertices();
    let (u, w) = polytope.edges()[ei];
    let generators: Vec<usize> = pv[u]
        .tight
        .iter()
        .copied()
        .filter(|c| pv[w].tight.binary_search(c).is_ok())
        .collect();
    let class = pencil_class(scene, &generators)?;
    let (ru, rw) = (
        unit6(frame.to_local(&pv[u].approx)),
        unit6(frame.to_local(&pv[w].approx)),
    );
    let at = |t: f64| -> [f64; 6] { std::array::from_fn(|j| (1.0 - t) * ru[j] + t * rw[j]) };
    let d: [f64; 6] = std::array::from_fn(|j| rw[j] - ru[j]);
    let arc = SwathArc::Quadratic {
        c: [frame.to_scene(&ru), frame.to_scene(&d), [0.0; 6]],
    };
    let kind = swath_kind(scene, &generators);
    let mut sw = arc_swath(
        scene,
        lines,
        frame,
        SwathFace::Edge(ei),
        kind,
        generators,
        ends,
        None,
        &at,
        arc,
        Some(class),
    )?;
    sw.exact_class = true;
    Some(sw)
}

/// The exact class of a pencil swath (lines through `v` in the plane `V`, see
/// [`edge_family_swath`]). Along a stabbing line near the pencil the signed
/// distance `f` to `V` is affine, and each polygon with a constraint tight on
/// the pencil forces, near its crossing, `f ≥ 0` or `f ≤ 0`: the closed side of
/// `V` the polygon lies on (an edge in `V`, or the vertex `v`; exact
/// `orient3d` on input points). A polygon straddling `V` whose tight edges all
/// pass through `v` forces no sign: its wedge or half-plane at `v` holds
/// crossings on both sides of `V`. The other constraints are strict there. The
/// lines cross the polygons in order, so a non-constant `f` with these signs
/// exists increasing (every `−` polygon before every `+` one) or decreasing
/// (the reverse), and points just beyond the last polygon on the `+` side,
/// resp. the `−` side, are lit. Lit on one side only: penumbral; on both:
/// internal. When neither order is possible, `f` is constant, so every
/// stabbing line near the pencil lies in `V`: the pencil bounds a flat piece
/// (the whole stabbing set, or a planar piece inside a 3-face it rings) and
/// is penumbral, dark on both sides. `None` (no swath is made) when `V` is
/// not given by input points, or a tight polygon lies in `V` or straddles it
/// with an edge missing `v`.
fn pencil_class(scene: &Scene, generators: &[usize]) -> Option<SwathClass> {
    let edges = scene.edges();
    let polys = scene.polygons();
    // the polygon P with two tight edges meeting at its vertex v
    let g: Vec<&crate::scene::Edge> = generators.iter().map(|&i| &edges[i]).collect();
    let (v, p) = g.iter().find_map(|a| {
        g.iter()
            .find(|b| b.polygon == a.polygon && b.id != a.id && a.to == b.from)
            .map(|_| (a.to, a.polygon))
    })?;
    // an edge C of another polygon whose line misses v, giving V
    let all: Vec<[f64; 3]> = polys.iter().flatten().copied().collect();
    let c = g.iter().find(|c| {
        c.polygon != p
            && all
                .iter()
                .any(|&x| orient3d(c.from, c.to, v, x) != Sign::Zero)
    })?;
    let mut neg: Vec<usize> = Vec::new();
    let mut pos: Vec<usize> = Vec::new();
    let mut tight_polys: Vec<usize> = g.iter().map(|e| e.polygon).collect();
    tight_polys.sort_unstable();
    tight_polys.dedup();
    for &k in &tight_polys {
        let signs: Vec<Sign> = polys[k]
            .iter()
            .map(|&x| orient3d(c.from, c.to, v, x))
            .collect();
        let up = signs.contains(&Sign::Positive);
        let down = signs.contains(&Sign::Negative);
        match (up, down) {
            (true, false) => pos.push(k),
            (false, true) => neg.push(k),
            (true, true)
                if g.iter().filter(|e| e.polygon == k).all(|e| {
                    all.iter()
                        .all(|&x| orient3d(e.from, e.to, v, x) == Sign::Zero)
                }) => {}
            _ => return None,
        }
    }
    let before = |a: &[usize], b: &[usize]| a.iter().all(|&i| b.iter().all(|&j| i < j));
    let (increasing, decreasing) = (before(&neg, &pos), before(&pos, &neg));
    match (increasing, decreasing) {
        (true, true) => Some(SwathClass::Internal),
        // neither: every stabbing line near the pencil lies in V (f ≡ 0), so
        // no point off V near it sees any area; the pencil bounds a flat
        // piece (the whole stabbing set, or a planar piece it rings)
        (true, false) | (false, true) | (false, false) => Some(SwathClass::Penumbral),
    }
}

/// The polygon of a 2-face in its span's orthonormal basis.
struct FaceGeom {
    basis: [[f64; 6]; 3],
    /// Unit vertex vectors (basis coordinates), in the face's vertex order.
    verts: SmallVec<[V3; 8]>,
    /// Inward unit normals of its edges.
    halfplanes: SmallVec<[V3; 8]>,
}

impl FaceGeom {
    fn coords(&self, x: &[f64; 6]) -> V3 {
        self.basis.map(|b| dot6(&b, x))
    }

    fn embed(&self, u: V3) -> [f64; 6] {
        std::array::from_fn(|j| (0..3).map(|k| u[k] * self.basis[k][j]).sum())
    }

    /// The smallest edge-half-plane value at the unit vector `u`.
    fn inside(&self, u: V3) -> f64 {
        self.halfplanes
            .iter()
            .map(|n| dot(*n, u))
            .fold(f64::INFINITY, f64::min)
    }
}

#[allow(clippy::too_many_arguments)]
fn face_swaths(
    scene: &Scene,
    polytope: &Polytope,
    lattice: &dyn Faces2,
    lines: &[ExtremalLine],
    frame: &Frame,
    inc: &Incidence,
    fi: usize,
    edges: &[(usize, usize)],
    ends: &[usize],
    out: &mut Vec<Swath>,
) {
    let face = lattice.two_face(fi);
    let pv = polytope.vertices();
    let local: SmallVec<[[f64; 6]; 8]> = face
        .vertices
        .iter()
        .map(|&v| unit6(frame.to_local(&pv[v].approx)))
        .collect();
    // three well-spread vertices and an orthonormal basis
    let i0 = 0;
    let b0 = local[i0]; // already unit
    let resid = |x: &[f64; 6], bs: &[[f64; 6]]| -> [f64; 6] {
        let mut r = *x;
        for b in bs {
            let d = dot6(&r, b);
            for j in 0..6 {
                r[j] -= d * b[j];
            }
        }
        r
    };
    let (i1, _) = (0..local.len())
        .map(|i| {
            let r = resid(&local[i], &[b0]);
            (i, dot6(&r, &r))
        })
        .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a });
    let b1 = unit6(resid(&local[i1], &[b0]));
    let (i2, _) = (0..local.len())
        .map(|i| {
            let r = resid(&local[i], &[b0, b1]);
            (i, dot6(&r, &r))
        })
        .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a });
    let b2 = unit6(resid(&local[i2], &[b0, b1]));
    if i1 == i0 || i2 == i0 || i2 == i1 {
        return;
    }
    let basis = [b0, b1, b2];
    let verts: SmallVec<[V3; 8]> = local
        .iter()
        .map(|x| unit(basis.map(|b| dot6(&b, x))))
        .collect();
    let centre = unit(verts.iter().fold([0.0; 3], |a, &v| add(a, v)));
    let pos = |v: usize| face.vertices.binary_search(&v).ok();
    let mut halfplanes: SmallVec<[V3; 8]> = SmallVec::new();
    for &(s, _) in edges {
        let ev = lattice.edge_vertices(s);
        let (Some(a), Some(b)) = (pos(ev[0]), pos(ev[1])) else {
            continue;
        };
        let mut n = unit(cross(verts[a], verts[b]));
        if dot(n, centre) < 0.0 {
            n = scale(n, -1.0);
        }
        halfplanes.push(n);
    }
    let geom = FaceGeom {
        basis,
        verts,
        halfplanes,
    };
    let generators = face.tight.to_vec();
    let kind = swath_kind(scene, &generators);
    let (p, q) = match kind {
        SwathKind::VE => (1, 1),
        SwathKind::EEE => eee_inertia(scene, &generators),
        SwathKind::Degenerate => inertia(
            polytope,
            [face.vertices[i0], face.vertices[i1], face.vertices[i2]],
        ),
    };
    if p + q == 0 {
        family_swath(
            scene,
            lines,
            frame,
            fi,
            &geom,
            face.vertices,
            ends,
            kind,
            generators,
            out,
        );
        return;
    }
    let m: [[f64; 3]; 3] =
        std::array::from_fn(|i| std::array::from_fn(|j| plucker::side(&basis[i], &basis[j])));
    let (mut vals, vecs) = eigen_sym3(m);
    // impose the exact inertia: the p largest positive, the q smallest negative
    for (k, val) in vals.iter_mut().enumerate() {
        if k >= p && k < 3 - q {
            *val = 0.0;
        }
    }
    let curves: SmallVec<[Curve; 2]> = match (p, q) {
        (2, 1) | (1, 2) => {
            let (o, a, b) = if q == 1 { (2, 0, 1) } else { (0, 1, 2) };
            if vals[o] == 0.0 || vals[a] == 0.0 || vals[b] == 0.0 {
                return;
            }
            let r = |k: usize| vals[k].abs().sqrt();
            [1.0, -1.0]
                .iter()
                .map(|&sigma| Curve::Conic {
                    o: scale(vecs[o], 1.0 / r(o)),
                    a: scale(vecs[a], 1.0 / r(a)),
                    b: scale(vecs[b], 1.0 / r(b)),
                    eo: vecs[o],
                    ea: vecs[a],
                    eb: vecs[b],
                    ro: r(o),
                    ra: r(a),
                    rb: r(b),
                    sigma,
                })
                .collect()
        }
        (1, 1) => {
            let (lp, ln) = (vals[0].sqrt(), (-vals[2]).sqrt());
            let (ep, e0, en) = (vecs[0], vecs[1], vecs[2]);
            [1.0, -1.0]
                .iter()
                .map(|&k| {
                    let n = unit(sub(scale(ep, lp), scale(en, k * ln)));
                    let g2 = unit(add(scale(ep, ln), scale(en, k * lp)));
                    Curve::Circle { g1: e0, g2, n }
                })
                .collect()
        }
        (1, 0) | (0, 1) => {
            let k = if p == 1 { 0 } else { 2 };
            let others: Vec<usize> = (0..3).filter(|&j| j != k).collect();
            smallvec::smallvec![Curve::Circle {
                g1: vecs[others[0]],
                g2: vecs[others[1]],
                n: vecs[k],
            }]
        }
        _ => return, // definite or semidefinite of rank 2: no arc
    };
    // how to put exact lines on the curve, and the face's facet inequalities
    let curve_kind = match kind {
        SwathKind::EEE => {
            let g = &generators;
            ExactCurve::Regulus([g[0], g[1], g[2]])
        }
        SwathKind::VE => match ve_parts(scene, &generators) {
            Some((v, _, c)) => ExactCurve::Pencil { v, c },
            None => ExactCurve::rank2(scene, frame.exact(scene), &generators),
        },
        SwathKind::Degenerate => ExactCurve::rank2(scene, frame.exact(scene), &generators),
    };
    let facets: SmallVec<[usize; 8]> = face
        .subfaces
        .iter()
        .filter_map(|&s| {
            lattice
                .edge_tight(s)
                .iter()
                .copied()
                .find(|h| generators.binary_search(h).is_err())
        })
        .collect();
    let us: SmallVec<[(usize, V3); 8]> = ends
        .iter()
        .map(|&l| {
            (
                l,
                unit(geom.coords(&unit6(frame.to_local(&lines[l].plucker.0)))),
            )
        })
        .collect();
    let u_of = |l: usize| -> V3 {
        us.iter().find(|x| x.0 == l).map_or_else(
            || unit(geom.coords(&unit6(frame.to_local(&lines[l].plucker.0)))),
            |x| x.1,
        )
    };
    let build = |curve: &Curve, [la, lb]: [usize; 2], ta: f64, tb: f64, out: &mut Vec<Swath>| {
        let curve = *curve;
        let at = |t: f64| -> [f64; 6] { geom.embed(curve.point(ta + (tb - ta) * t)) };
        let arc = SwathArc::Trig {
            c: curve.coefficients().map(|k| frame.to_scene(&geom.embed(k))),
            from: ta,
            to: tb,
        };
        if let Some(sw) = arc_swath(
            scene,
            lines,
            frame,
            SwathFace::Face(fi),
            kind,
            generators.clone(),
            [la, lb],
            Some(&facets),
            &at,
            arc,
            None,
        ) {
            out.push(sw);
        }
    };
    // the exact pairing by the walk along the face's boundary
    let shape = match (kind, p, q) {
        (SwathKind::VE, _, _) | (_, 1, 0) | (_, 0, 1) => Some(Shape::Circle),
        (_, 2, 1) => Some(Shape::Conic {
            odd: Sign::Negative,
        }),
        (_, 1, 2) => Some(Shape::Conic {
            odd: Sign::Positive,
        }),
        (_, 1, 1) => Some(Shape::LinePair),
        _ => None,
    };
    let pairing = shape
        .zip(face_cycle(polytope, face.vertices, edges))
        .and_then(|(sh, (cyc, ce))| {
            arcorder::pair(
                polytope,
                &cyc,
                &ce,
                &|v| inc.vertex(v),
                &|e| inc.edge(e),
                sh,
            )
        })
        .filter(|pg| {
            // every crossing placed
            let mut got: SmallVec<[usize; 8]> = pg.groups.iter().flatten().copied().collect();
            got.sort_unstable();
            got.dedup();
            let mut want: SmallVec<[usize; 8]> = ends.iter().copied().collect();
            want.sort_unstable();
            want.dedup();
            got == want
        });
    if let Some(pairing) = pairing {
        let mut stats = ArcOrderStats::default();
        // each loop or circle on one of the f64 curves (a construction)
        let mut curve_of = Vec::with_capacity(pairing.groups.len());
        let mut taken = vec![false; curves.len()];
        for g in &pairing.groups {
            let located: SmallVec<[Located; 4]> = g
                .iter()
                .map(|&l| {
                    let u = u_of(l);
                    curves.iter().map(|c| c.locate(u)).collect()
                })
                .collect();
            let score = |ci: usize| -> f64 { located.iter().map(|x| x[ci].1).sum() };
            let best = (0..curves.len())
                .filter(|&ci| !taken[ci] || taken.iter().all(|&t| t))
                .min_by(|&a, &b| score(a).total_cmp(&score(b)))
                .unwrap_or(0);
            taken[best] = true;
            curve_of.push(best);
            if g.len() >= 2 {
                stats.exact += 1;
                stats.exact_four_or_more += usize::from(g.len() >= 4);
                // the f64 angles in the exact order, up to rotation and reversal
                let th: SmallVec<[f64; 4]> = located.iter().map(|x| x[best].0).collect();
                let tau = 2.0 * std::f64::consts::PI;
                let wind = |sgn: f64| -> f64 {
                    (0..th.len())
                        .map(|i| (sgn * (th[(i + 1) % th.len()] - th[i])).rem_euclid(tau))
                        .sum()
                };
                let off = located.iter().any(|x| x[best].1 > 1e-7);
                if off || (th.len() >= 3 && wind(1.0).min(wind(-1.0)) > 1.5 * tau) {
                    stats.f64_differs += 1;
                }
            }
        }
        let tau = 2.0 * std::f64::consts::PI;
        for piece in &pairing.pieces {
            let g = &pairing.groups[piece.group];
            let curve = &curves[curve_of[piece.group]];
            let [a, b] = piece.ends;
            let (ta, tb) = (curve.locate(u_of(a)).0, curve.locate(u_of(b)).0);
            let fwd = (ta, ta + (tb - ta).rem_euclid(tau));
            let bwd = (tb, tb + (ta - tb).rem_euclid(tau));
            let within = |(lo, hi): (f64, f64), t: f64| {
                let x = lo + (t - lo).rem_euclid(tau);
                x > lo && x < hi
            };
            let others: SmallVec<[f64; 4]> = g
                .iter()
                .filter(|&&l| l != a && l != b)
                .map(|&l| curve.locate(u_of(l)).0)
                .collect();
            let count = |arc: (f64, f64)| others.iter().filter(|&&t| within(arc, t)).count();
            let depth = |(lo, hi): (f64, f64)| geom.inside(unit(curve.point(0.5 * (lo + hi))));
            let both = g.len() == 2
                && pairing
                    .pieces
                    .iter()
                    .filter(|p| p.group == piece.group)
                    .count()
                    == 2;
            let use_fwd = match curve {
                // the arc inside the face is the cone over its ends: under π
                Curve::Circle { .. } => fwd.1 - fwd.0 < bwd.1 - bwd.0,
                Curve::Conic { .. } if both => true,
                Curve::Conic { .. } => match (count(fwd), count(bwd)) {
                    (0, n) if n > 0 => true,
                    (n, 0) if n > 0 => false,
                    _ => depth(fwd) > depth(bwd),
                },
            };
            let (from, to, ends2) = if use_fwd {
                (fwd.0, fwd.1, [a, b])
            } else {
                (bwd.0, bwd.1, [b, a])
            };
            build(curve, ends2, from, to, out);
        }
        add_stats(stats);
        return;
    }
    // no exact pairing (never expected): the f64 angle order
    add_stats(ArcOrderStats {
        fallback: 1,
        ..Default::default()
    });
    let mut on: Vec<Vec<(f64, usize)>> = vec![Vec::with_capacity(ends.len()); curves.len()];
    for &l in ends {
        let u = u_of(l);
        let located: SmallVec<[(f64, f64); 2]> = curves.iter().map(|c| c.locate(u)).collect();
        let best = located.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
        for (ci, &(t, off)) in located.iter().enumerate() {
            if off <= best || off < 1e-7 {
                on[ci].push((t, l));
            }
        }
    }
    for (ci, pts) in on.iter_mut().enumerate() {
        if pts.len() < 2 {
            continue;
        }
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let k = pts.len();
        for i in 0..k {
            let (ta, la) = pts[i];
            let (mut tb, lb) = pts[(i + 1) % k];
            if la == lb {
                continue;
            }
            if i + 1 == k {
                tb += 2.0 * std::f64::consts::PI;
            }
            let mid = unit(curves[ci].point(0.5 * (ta + tb)));
            // exactly on a rational line of the curve next to the midpoint;
            // the margin only when none is found
            let inside = frame
                .sample(scene, &geom.embed(mid))
                .and_then(|(pl, th)| {
                    exact_inside(
                        scene,
                        || frame.exact(scene),
                        &curve_kind,
                        &generators,
                        &facets,
                        th,
                        pl.direction(),
                    )
                })
                .unwrap_or_else(|| geom.inside(mid) > INSIDE_MARGIN);
            if inside {
                build(&curves[ci], [la, lb], ta, tb, out);
            }
        }
    }
}

/// A few polytope ids (vertices, edges) of one face, without allocating.
type Ids = SmallVec<[usize; 8]>;

/// One vertex of a face's boundary with its (neighbour, edge) pairs and how
/// many of them are filled.
type Adjacent = (usize, [(usize, usize); 2], usize);

/// Where one crossing lies on each f64 curve of a face (angle, distance).
type Located = SmallVec<[(f64, f64); 2]>;

/// The vertex cycle of a 2-face (polytope vertices in boundary order) and the
/// polytope edge from each to the next; `None` if `edges` is not one cycle
/// through `vertices`.
fn face_cycle(
    polytope: &Polytope,
    vertices: &[usize],
    edges: &[(usize, usize)],
) -> Option<(Ids, Ids)> {
    let pe = polytope.edges();
    // each vertex with its (neighbour, edge) pairs in the order of `edges`;
    // a vertex on more than two of them fails
    let mut adj: SmallVec<[Adjacent; 8]> = SmallVec::new();
    for &(_, e) in edges {
        let (u, w) = pe[e];
        for (a, b) in [(u, w), (w, u)] {
            match adj.iter_mut().find(|x| x.0 == a) {
                Some(x) => {
                    if x.2 >= 2 {
                        return None;
                    }
                    x.1[x.2] = (b, e);
                    x.2 += 1;
                }
                None => adj.push((a, [(b, e), (usize::MAX, usize::MAX)], 1)),
            }
        }
    }
    if adj.len() != vertices.len() || adj.iter().any(|x| x.2 != 2) {
        return None;
    }
    let start = *vertices.first()?;
    let (mut cyc, mut ce): (Ids, Ids) = (smallvec::smallvec![start], SmallVec::new());
    let (mut prev, mut cur) = (usize::MAX, start);
    loop {
        let &(next, e) = adj
            .iter()
            .find(|x| x.0 == cur)?
            .1
            .iter()
            .find(|&&(_, e)| e != prev)?;
        ce.push(e);
        if next == start {
            break;
        }
        if cyc.len() >= vertices.len() {
            return None;
        }
        cyc.push(next);
        prev = e;
        cur = next;
    }
    (cyc.len() == vertices.len()).then_some((cyc, ce))
}

// ---------------------------------------------------------------------------
// statistics of the exact pairing (see "What is exact")

/// How the crossings of the faces' curves were paired by [`swaths`] on this
/// thread (see the module documentation, "What is exact"): counts of loops or
/// great circles carrying at least two crossings, and of faces.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ArcOrderStats {
    /// Curves whose crossings were paired exactly by the walk along the
    /// face's boundary (`arcorder`).
    pub exact: usize,
    /// Of those, curves with four or more crossings.
    pub exact_four_or_more: usize,
    /// Of those, curves on which the `f64` angles of the crossings disagree
    /// with the exact order or loop (the old numerical pairing would have
    /// differed there; the swaths follow the exact one).
    pub f64_differs: usize,
    /// Faces the exact walk declined (an inconsistency it rules out), where
    /// the `f64` angle order and the midpoint test decided.
    pub fallback: usize,
}

thread_local! {
    static ORDER_STATS: std::cell::Cell<ArcOrderStats> =
        const { std::cell::Cell::new(ArcOrderStats { exact: 0, exact_four_or_more: 0, f64_differs: 0, fallback: 0 }) };
}

/// The [`ArcOrderStats`] accumulated by [`swaths`] on the calling thread
/// since it started (or since the last [`reset_arc_order_stats`]).
pub fn arc_order_stats() -> ArcOrderStats {
    ORDER_STATS.with(|c| c.get())
}

/// Resets this thread's [`ArcOrderStats`] to zero.
pub fn reset_arc_order_stats() {
    ORDER_STATS.with(|c| c.set(ArcOrderStats::default()));
}

fn add_stats(d: ArcOrderStats) {
    ORDER_STATS.with(|c| {
        let s = c.get();
        c.set(ArcOrderStats {
            exact: s.exact + d.exact,
            exact_four_or_more: s.exact_four_or_more + d.exact_four_or_more,
            f64_differs: s.f64_differs + d.f64_differs,
            fallback: s.fallback + d.fallback,
        });
    });
}

/// Builds the swath of an arc `at(t)`, `t ∈ [0, 1]` (local coordinates) from
/// line `ends[0]` to line `ends[1]`.
#[allow(clippy::too_many_arguments)]
fn arc_swath(
    scene: &Scene,
    lines: &[ExtremalLine],
    frame: &Frame,
    face: SwathFace,
    kind: SwathKind,
    generators: Vec<usize>,
    ends: [usize; 2],
    facets: Option<&[usize]>,
    at: &dyn Fn(f64) -> [f64; 6],
    arc: SwathArc,
    known: Option<SwathClass>,
) -> Option<Swath> {
    let mut samples = Vec::with_capacity(SAMPLES);
    let mut pls = Vec::with_capacity(SAMPLES);
    samples.push(lines[ends[0]].through);
    pls.push(lines[ends[0]].plucker);
    for k in 1..SAMPLES - 1 {
        let (pl, th) = frame.sample(scene, &at(k as f64 / (SAMPLES - 1) as f64))?;
        samples.push(th);
        pls.push(pl);
    }
    samples.push(lines[ends[1]].through);
    pls.push(lines[ends[1]].plucker);
    let probed = || probe_class(scene, frame.exact(scene), &generators, facets, &samples);
    // no sample certifies: rank 2, a probe line from the face's constraints
    // alone; rank 3, the other ruling (`ruling`)
    let on_face = matches!(face, SwathFace::Face(_));
    let unsampled = || {
        on_face
            .then(|| {
                crate::containment::interval_class(scene, frame.exact(scene), &generators, facets)
            })
            .flatten()
    };
    let ruled = || {
        on_face
            .then(|| crate::ruling::ruling_class(scene, &generators))
            .flatten()
    };
    let (class, exact_class) = match known
        .or_else(|| exact_class(scene, kind, &generators))
        .or_else(probed)
        .or_else(unsampled)
        .or_else(ruled)
    {
        Some(c) => (c, true),
        None => {
            let line_at = |t: f64| -> Option<(V3, V3)> {
                let (_, th) = frame.sample(scene, &at(t))?;
                Some((th[0], th[1]))
            };
            (numeric_class(scene, &line_at), false)
        }
    };
    Some(Swath {
        kind,
        class,
        exact_class,
        face,
        edges: generators,
        ends: ends.to_vec(),
        family: false,
        samples,
        lines: pls,
        arc: Some(arc),
    })
}

/// A face entirely on the quadric: one two-parameter swath.
#[allow(clippy::too_many_arguments)]
fn family_swath(
    scene: &Scene,
    lines: &[ExtremalLine],
    frame: &Frame,
    fi: usize,
    geom: &FaceGeom,
    face_vertices: &[usize],
    ends: &[usize],
    kind: SwathKind,
    generators: Vec<usize>,
    out: &mut Vec<Swath>,
) {
    // vertices in cyclic order around the centre
    let centre = unit(geom.verts.iter().fold([0.0; 3], |a, &v| add(a, v)));
    let e1 = unit(sub(
        geom.verts[0],
        scale(centre, dot(geom.verts[0], centre)),
    ));
    let e2 = cross(centre, e1);
    let mut order: Vec<usize> = (0..geom.verts.len()).collect();
    let ang = |i: usize| dot(geom.verts[i], e2).atan2(dot(geom.verts[i], e1));
    order.sort_by(|&a, &b| ang(a).total_cmp(&ang(b)));
    // the vertex line of each vertex (every vertex of such a face is on the quadric)
    let vertex_line = |v: usize| -> Option<usize> {
        ends.iter()
            .copied()
            .find(|&l| lines[l].face == FaceRef::Vertex(v))
    };
    let mut ring: Vec<usize> = Vec::new();
    let mut samples = Vec::new();
    let mut pls = Vec::new();
    let k = order.len();
    for (j, &i) in order.iter().enumerate() {
        let next = order[(j + 1) % k];
        if let Some(l) = vertex_line(face_vertices[i]) {
            ring.push(l);
            samples.push(lines[l].through);
            pls.push(lines[l].plucker);
        }
        let mid = geom.embed(unit(add(geom.verts[i], geom.verts[next])));
        if let Some((pl, th)) = frame.sample(scene, &mid) {
            samples.push(th);
            pls.push(pl);
        }
        let inner = geom.embed(unit(add(geom.verts[i], centre)));
        if let Some((pl, th)) = frame.sample(scene, &inner) {
            samples.push(th);
            pls.push(pl);
        }
    }
    if let Some((pl, th)) = frame.sample(scene, &geom.embed(centre)) {
        samples.push(th);
        pls.push(pl);
    }
    if ring.len() < 2 {
        return;
    }
    // classify across the sub-family through the centre (a pencil sweeping the
    // family's plane when its lines are coplanar)
    let a = unit(add(geom.verts[order[0]], centre));
    let b = unit(add(geom.verts[order[k / 2]], centre));
    let line_at = |t: f64| -> Option<(V3, V3)> {
        let u = unit(add(scale(a, 1.0 - t), scale(b, t)));
        let (_, th) = frame.sample(scene, &geom.embed(u))?;
        Some((th[0], th[1]))
    };
    // exact: the sides of the family's plane the tight polygons lie on
    let (class, exact_class) = match crate::family::family_class(scene, &generators) {
        Some(c) => (c, true),
        None => (numeric_class(scene, &line_at), false),
    };
    out.push(Swath {
        kind,
        class,
        exact_class,
        face: SwathFace::Face(fi),
        edges: generators,
        ends: ring,
        family: true,
        samples,
        lines: pls,
        arc: None,
    });
}

/// With a lineality line: every edge of the pointed part is one swath.
fn lineality_swaths(
    scene: &Scene,
    polytope: &Polytope,
    lines: &[ExtremalLine],
    inc: &Incidence,
    frame: &Frame,
    l: [f64; 6],
) -> Vec<Swath> {
    let pv = polytope.vertices();
    let ll = frame.to_local(&l);
    let mut out = Vec::new();
    for (ei, &(u, w)) in polytope.edges().iter().enumerate() {
        let (lu, lw) = (inc.vertex(u), inc.vertex(w));
        if lu.is_empty() || lw.is_empty() {
            continue;
        }
        let (ru, rw) = (
            unit6(frame.to_local(&pv[u].approx)),
            unit6(frame.to_local(&pv[w].approx)),
        );
        let at = |t: f64| -> [f64; 6] {
            let x: [f64; 6] = std::array::from_fn(|j| (1.0 - t) * ru[j] + t * rw[j]);
            let s = -plucker::side(&x, &x) / (2.0 * plucker::side(&x, &ll));
            std::array::from_fn(|j| x[j] + s * ll[j])
        };
        let generators: Vec<usize> = pv[u]
            .tight
            .iter()
            .copied()
            .filter(|c| pv[w].tight.binary_search(c).is_ok())
            .collect();
        let kind = swath_kind(scene, &generators);
        // at(t) ∝ 2 (x⊙L) x − (x⊙x) L with x = ru + t (rw − ru): quadratic in t
        let x1: [f64; 6] = std::array::from_fn(|j| rw[j] - ru[j]);
        let (a0, a1) = (plucker::side(&ru, &ll), plucker::side(&x1, &ll));
        let (b0, b01, b11) = (
            plucker::side(&ru, &ru),
            plucker::side(&ru, &x1),
            plucker::side(&x1, &x1),
        );
        let c: [[f64; 6]; 3] = [
            std::array::from_fn(|j| 2.0 * a0 * ru[j] - b0 * ll[j]),
            std::array::from_fn(|j| 2.0 * a0 * x1[j] + 2.0 * a1 * ru[j] - 2.0 * b01 * ll[j]),
            std::array::from_fn(|j| 2.0 * a1 * x1[j] - b11 * ll[j]),
        ];
        let arc = SwathArc::Quadratic {
            c: c.map(|k| frame.to_scene(&k)),
        };
        // the facet inequalities of the 2-face `[r_u, r_w] + ℝL`: one constraint
        // tight at each end but not on the edge
        let facets: Vec<usize> = [u, w]
            .iter()
            .filter_map(|&x| {
                pv[x]
                    .tight
                    .iter()
                    .copied()
                    .find(|c| generators.binary_search(c).is_err())
            })
            .collect();
        if let Some(sw) = arc_swath(
            scene,
            lines,
            frame,
            SwathFace::Edge(ei),
            kind,
            generators,
            [lu[0], lw[0]],
            Some(&facets),
            &at,
            arc,
            None,
        ) {
            out.push(sw);
        }
    }
    out
}

// ---------------------------------------------------------------------------
// kind and class

/// The kind of a swath from its generator edges (the constraints tight on its
/// face): VE, EEE (three pairwise skew edges of three polygons, decided with
/// exact `orient3d`) or degenerate.
pub fn swath_kind(scene: &Scene, generators: &[usize]) -> SwathKind {
    if generators.len() != 3 {
        return SwathKind::Degenerate;
    }
    let edges = scene.edges();
    let g: [&crate::scene::Edge; 3] = [
        &edges[generators[0]],
        &edges[generators[1]],
        &edges[generators[2]],
    ];
    let polys = [g[0].polygon, g[1].polygon, g[2].polygon];
    if polys[0] != polys[1] && polys[1] != polys[2] && polys[0] != polys[2] {
        let skew = (0..3).all(|i| {
            let (a, b) = (g[i], g[(i + 1) % 3]);
            side_sign(a.from, a.to, b.from, b.to) != Sign::Zero
        });
        return if skew {
            SwathKind::EEE
        } else {
            SwathKind::Degenerate
        };
    }
    match ve_parts(scene, generators) {
        Some(_) => SwathKind::VE,
        None => SwathKind::Degenerate,
    }
}

/// For VE generators: (the vertex `v`, polygon `P` of the two edges, the edge
/// `C`).
fn ve_parts(scene: &Scene, generators: &[usize]) -> Option<(V3, usize, usize)> {
    let edges = scene.edges();
    for k in 0..3 {
        let (a, b, c) = (
            &edges[generators[(k + 1) % 3]],
            &edges[generators[(k + 2) % 3]],
            &edges[generators[k]],
        );
        if a.polygon != b.polygon || c.polygon == a.polygon {
            continue;
        }
        let v = if a.to == b.from {
            a.to
        } else if b.to == a.from {
            b.to
        } else {
            return None;
        };
        return Some((v, a.polygon, c.id));
    }
    None
}

/// The exact class of a VE or EEE swath (see the module documentation);
/// `None` for a degenerate one.
fn exact_class(scene: &Scene, kind: SwathKind, generators: &[usize]) -> Option<SwathClass> {
    let edges = scene.edges();
    match kind {
        SwathKind::VE => {
            let (v, p, c) = ve_parts(scene, generators)?;
            let c = &edges[c];
            let q = c.polygon;
            let sq = scene.polygons()[q]
                .iter()
                .map(|&x| orient3d(c.from, c.to, v, x))
                .find(|&s| s != Sign::Zero)?;
            let above = scene.polygons()[p]
                .iter()
                .any(|&x| orient3d(c.from, c.to, v, x) == sq);
            Some(if above {
                SwathClass::Internal
            } else {
                SwathClass::Penumbral
            })
        }
        SwathKind::EEE => {
            let mut g: Vec<&crate::scene::Edge> = generators.iter().map(|&i| &edges[i]).collect();
            g.sort_by_key(|e| e.polygon);
            let s = |i: usize, j: usize| side_sign(g[i].from, g[i].to, g[j].from, g[j].to) as i8;
            let (ab, bc, ac) = (s(0, 1), s(1, 2), s(0, 2));
            Some(if ab == bc && bc == -ac && ab != 0 {
                SwathClass::Penumbral
            } else {
                SwathClass::Internal
            })
        }
        SwathKind::Degenerate => None,
    }
}

/// Numerical class of a swath given as scene lines `line_at(t)`, `t ∈ [0, 1]`
/// (each by its crossings of the first and last polygon planes): displaced
/// points beyond the last hole on both sides of the swath surface, tested for
/// seeing the light (see the module documentation).
fn numeric_class(scene: &Scene, line_at: &dyn Fn(f64) -> Option<(V3, V3)>) -> SwathClass {
    let (mut pen, mut int) = (0, 0);
    for &t in &[0.3, 0.5, 0.7] {
        let h = 1e-3;
        let (Some(l0), Some(lm), Some(l1)) = (line_at(t - h), line_at(t), line_at(t + h)) else {
            continue;
        };
        let beyond = |(p0, p1): (V3, V3)| add(p1, scale(sub(p1, p0), 0.25));
        let d = sub(lm.1, lm.0);
        let n = cross(d, sub(beyond(l1), beyond(l0)));
        let len = norm(n);
        if len.is_nan() || len <= 0.0 {
            continue;
        }
        let n = scale(n, 1.0 / len);
        let x = beyond(lm);
        // Both sides lit at some displacement: internal; otherwise (one side
        // or neither side lit: on the boundary) penumbral. Several sizes,
        // because the lit side of an internal swath can be very thin near the
        // holes.
        let both = [1e-6, 1e-8, 1e-10].iter().any(|rel| {
            let delta = rel * norm(d);
            lit_fraction(scene, add(x, scale(n, delta))) > 0.0
                && lit_fraction(scene, sub(x, scale(n, delta))) > 0.0
        });
        if both {
            int += 1;
        } else {
            pen += 1;
        }
    }
    if pen >= int {
        SwathClass::Penumbral
    } else {
        SwathClass::Internal
    }
}

/// The fraction of the light seen from `x` (beyond the last hole), in `f64`:
/// the light clipped by the half-spaces `((a − x) × (b − x)) · (ℓ − x) ≥ 0` of
/// every directed hole edge `a → b`.
fn lit_fraction(scene: &Scene, x: V3) -> f64 {
    let light = scene.oriented_vertices(0);
    // relative to the first vertex, so that tiny slivers keep their area
    let area = |poly: &[V3]| -> f64 {
        let mut s = [0.0; 3];
        for i in 1..poly.len().saturating_sub(1) {
            s = add(s, cross(sub(poly[i], poly[0]), sub(poly[i + 1], poly[0])));
        }
        0.5 * norm(s)
    };
    let total = area(&light);
    let mut poly = light;
    for e in &scene.edges()[scene.polygon_edges(1).start..] {
        let n = cross(sub(e.from, x), sub(e.to, x));
        let f = |p: V3| dot(n, sub(p, x));
        let mut next = Vec::with_capacity(poly.len() + 1);
        for i in 0..poly.len() {
            let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
            let (fp, fq) = (f(p), f(q));
            if fp >= 0.0 {
                next.push(p);
            }
            if (fp >= 0.0) != (fq >= 0.0) {
                let t = fp / (fp - fq);
                next.push(add(p, scale(sub(q, p), t)));
            }
        }
        poly = next;
        if poly.len() < 3 {
            return 0.0;
        }
    }
    area(&poly) / total
}

// ---------------------------------------------------------------------------
// components

/// Links the penumbral swaths into the connected components of the
/// antipenumbra's boundary, without the scene: as [`components_in`], but an
/// end line shared by more than two penumbral swaths leaves its component
/// open (`closed: false`, breadth-first order).
pub fn components(swaths: &[Swath]) -> Vec<Component> {
    link(None, swaths)
}

/// Links the penumbral swaths into the connected components of the
/// antipenumbra's boundary: two penumbral swaths are joined when they share an
/// end line. A component is listed as one closed walk (each consecutive pair,
/// and the last with the first, sharing an end line, every swath once) when
/// every end line in it is shared by an even number of its swaths and, where
/// more than two meet (degenerate input: lit lobes touching along a line),
/// they can be paired by their cyclic order around the line: seen in the
/// plane through a point `X` of the line beyond the last hole, normal to it,
/// the swaths leave `X` in distinct directions whose sectors alternate between
/// lit and dark (each sector decided exactly by [`crate::view::view_from`] at a
/// point on its bisector), and the two swaths bounding each dark sector are
/// paired, so that the walk follows the outline of the lit set. Closed walks
/// of one component that meet at a line are spliced there.
///
/// *Planar pieces.* Where the stabbing lines in one plane `V` form a
/// two-parameter family (three collinear-in-plan doorway jambs, two parallel
/// edges: `V` is forced by edges every line of the family meets), the boundary
/// contains a planar piece of `V`, and the family's boundary in line space is a
/// ring of penumbral pencils lying in `V` that covers the piece **twice** (on
/// any receiver plane, the two halves of the ring trace the same segment). The
/// rest of the boundary attaches at the two lines where the halves meet, which
/// then end three penumbral swaths: no closed walk can use every swath once.
/// The walk crosses the piece once, along one half of the ring (the one with
/// the smaller least swath index); the other half is listed in
/// [`Component::inner`]. Rings are recognised exactly: two chains of swaths
/// between the same two lines where more than two penumbral swaths meet
/// (odd degree, or even where two rings meet), through lines of degree two,
/// whose swaths all meet two distinct parallel edges, three coplanar,
/// non-concurrent ones (exact integers), or two coplanar edges of different
/// polygons whose lines cross outside one of them (no stabbing line can then
/// pass through the crossing; exact `orient3d`).
///
/// *Two-parameter families in a walk.* A family (a 2-face on the quadric)
/// covers a planar piece of the boundary; the walk crosses it between the
/// two lines of its ring at which other penumbral swaths end (its other ring
/// lines end nothing else). A family attached at other than two lines leaves
/// its component open.
///
/// *Flat antipenumbra.* When the stabbing lines are one pencil (the
/// polytope is a single edge lying on the quadric) or one two-parameter
/// family, the lit set has no volume: the one swath is the whole boundary,
/// covering its planar piece from both sides, and no other penumbral swath
/// shares its end lines. Such a component is one swath, `closed: true`, its
/// walk going along the swath and back.
///
/// Otherwise (an odd number left, for instance a line bounding a
/// one-parameter family on a polytope edge that lies entirely on the quadric,
/// which is not made a swath, or directions that cannot be told apart) the
/// component is `closed: false` and listed breadth-first. A scene without
/// stabbing lines has none.
pub fn components_in(scene: &Scene, swaths: &[Swath]) -> Vec<Component> {
    link(Some(scene), swaths)
}

fn link(scene: Option<&Scene>, swaths: &[Swath]) -> Vec<Component> {
    let pen: Vec<usize> = (0..swaths.len())
        .filter(|&s| swaths[s].class == SwathClass::Penumbral)
        .collect();
    let mut at: HashMap<usize, Vec<usize>> = HashMap::default();
    for &s in &pen {
        let mut ends = swaths[s].ends.clone();
        ends.sort_unstable();
        ends.dedup();
        for l in ends {
            at.entry(l).or_default().push(s);
        }
    }
    let mut seen = vec![false; swaths.len()];
    let mut out = Vec::new();
    for &s0 in &pen {
        if seen[s0] {
            continue;
        }
        // breadth-first over shared ends
        let mut comp = vec![s0];
        seen[s0] = true;
        let mut i = 0;
        while i < comp.len() {
            let s = comp[i];
            i += 1;
            for l in &swaths[s].ends {
                for &t in &at[l] {
                    if !seen[t] {
                        seen[t] = true;
                        comp.push(t);
                    }
                }
            }
        }
        // a two-parameter family is walked across, between the two lines of
        // its ring where the rest of the boundary attaches
        let attached = attach_families(swaths, &at, &comp);
        let (swaths, at) = match &attached {
            Some((sw, at2)) => (sw.as_slice(), at2),
            None => (swaths, &at),
        };
        let mut looped = loop_order(scene, swaths, at, &comp).map(|o| (o, Vec::new()));
        if looped.is_none() {
            if let Some(scene) = scene {
                // planar pieces: walk one half of each ring of pencils
                let inner = planar_rings(scene, swaths, at, &comp);
                if !inner.is_empty() {
                    let walk: Vec<usize> = comp
                        .iter()
                        .copied()
                        .filter(|s| !inner.contains(s))
                        .collect();
                    let mut at2 = at.clone();
                    for v in at2.values_mut() {
                        v.retain(|s| !inner.contains(s));
                    }
                    looped = loop_order(Some(scene), swaths, &at2, &walk).map(|o| (o, inner));
                }
            }
        }
        if looped.is_none() && lone_swath(swaths, at, &comp) {
            // a flat antipenumbra: the whole stabbing set is this one swath
            looped = Some((comp.clone(), Vec::new()));
        }
        out.push(match looped {
            Some((order, inner)) => Component {
                swaths: order,
                closed: true,
                inner,
            },
            None => Component {
                swaths: comp,
                closed: false,
                inner: Vec::new(),
            },
        });
    }
    out
}

/// The swaths with each two-parameter family of `comp` replaced by one
/// whose ends are the two lines of its ring that other swaths of `comp` end
/// at (the family's planar piece is crossed between them; its other ring
/// lines end no other penumbral swath), and the lines' swaths recounted;
/// `None` when `comp` has no family or a family attaches at other than two
/// lines.
#[allow(clippy::type_complexity)]
fn attach_families(
    swaths: &[Swath],
    at: &HashMap<usize, Vec<usize>>,
    comp: &[usize],
) -> Option<(Vec<Swath>, HashMap<usize, Vec<usize>>)> {
    if comp.len() < 2 || !comp.iter().any(|&s| swaths[s].family) {
        return None;
    }
    let mut out = swaths.to_vec();
    for &f in comp.iter().filter(|&&s| swaths[s].family) {
        let ends: Vec<usize> = swaths[f]
            .ends
            .iter()
            .copied()
            .filter(|l| at[l].iter().any(|&t| t != f))
            .collect();
        if ends.len() != 2 {
            return None;
        }
        out[f].ends = ends;
    }
    let mut at2: HashMap<usize, Vec<usize>> = HashMap::default();
    for (l, ss) in at {
        let v: Vec<usize> = ss
            .iter()
            .copied()
            .filter(|&s| out[s].ends.contains(l))
            .collect();
        if !v.is_empty() {
            at2.insert(*l, v);
        }
    }
    Some((out, at2))
}

/// Whether a component is one swath whose end lines no other penumbral swath
/// has (see [`components_in`], *flat antipenumbra*).
fn lone_swath(swaths: &[Swath], at: &HashMap<usize, Vec<usize>>, comp: &[usize]) -> bool {
    let [s] = comp else {
        return false;
    };
    let mut ends = swaths[*s].ends.clone();
    ends.sort_unstable();
    ends.dedup();
    ends.len() >= 2 && ends.iter().all(|l| at.get(l).is_some_and(|v| v.len() == 1))
}

/// The swaths of a component to leave off its walk at planar pieces of the
/// boundary (see [`components_in`]): between two lines of degree more than
/// two, two chains of penumbral swaths through lines of degree two whose
/// swaths all meet edges that force their lines into one plane
/// (`ExactScene::planar_family`, [`crossing_pair_plane`]); the chain with the
/// larger least swath index is returned. Empty when there is none.
fn planar_rings(
    scene: &Scene,
    swaths: &[Swath],
    at: &HashMap<usize, Vec<usize>>,
    comp: &[usize],
) -> Vec<usize> {
    if comp
        .iter()
        .any(|&s| swaths[s].ends.len() != 2 || swaths[s].ends[0] == swaths[s].ends[1])
    {
        return Vec::new();
    }
    let degree = |l: usize| at.get(&l).map_or(0, |v| v.len());
    let other = |s: usize, l: usize| {
        let e = &swaths[s].ends;
        if e[0] == l {
            e[1]
        } else {
            e[0]
        }
    };
    let mut lines: Vec<usize> = comp.iter().flat_map(|&s| swaths[s].ends.clone()).collect();
    lines.sort_unstable();
    lines.dedup();
    // branch lines: where more than two penumbral swaths meet (a ring's two
    // halves meet at lines of odd degree, or of even degree where two rings
    // or a ring and a crossing meet)
    let branch: Vec<usize> = lines.iter().copied().filter(|&l| degree(l) > 2).collect();
    // chains (a, b, swaths) from each branch line, a < b
    let mut chains: Vec<(usize, usize, Vec<usize>)> = Vec::new();
    for &a in &branch {
        for &s0 in &at[&a] {
            let (mut path, mut cur) = (vec![s0], other(s0, a));
            while degree(cur) == 2 && cur != a && path.len() <= comp.len() {
                let last = *path.last().expect("non-empty");
                let Some(&next) = at[&cur].iter().find(|&&t| t != last) else {
                    break;
                };
                path.push(next);
                cur = other(next, cur);
            }
            if cur != a && a < cur && degree(cur) > 2 {
                chains.push((a, cur, path));
            }
        }
    }
    // built only if two chains need the planar-family test
    let ex = std::cell::OnceCell::new();
    let ex = || ex.get_or_init(|| ExactScene::new(scene));
    let mut inner: Vec<usize> = Vec::new();
    let mut used = vec![false; chains.len()];
    for i in 0..chains.len() {
        for j in i + 1..chains.len() {
            if used[i] || used[j] || chains[i].0 != chains[j].0 || chains[i].1 != chains[j].1 {
                continue;
            }
            let mut common: Vec<usize> = swaths[chains[i].2[0]].edges.clone();
            for &s in chains[i].2.iter().chain(&chains[j].2) {
                common.retain(|g| swaths[s].edges.contains(g));
            }
            if !ex().planar_family(&common) && !crossing_pair_plane(scene, &common) {
                continue;
            }
            used[i] = true;
            used[j] = true;
            let min = |k: usize| chains[k].2.iter().copied().min().unwrap_or(usize::MAX);
            let k = if min(i) < min(j) { j } else { i };
            inner.extend_from_slice(&chains[k].2);
        }
    }
    inner.sort_unstable();
    inner
}

/// Whether every stabbing line meeting all the edges `gens` lies in one
/// plane because two of them, `a` and `b` of different polygons, are coplanar
/// and their lines meet at a point `X` outside one of the two closed edges: a
/// line meeting both lines either lies in their plane `Π` or passes through
/// `X`, and one through `X` (not in a polygon's plane, where no line stabs)
/// crosses `a`'s polygon's plane only at `X`, so it misses that polygon when
/// `X` is not on the edge `a` (likewise `b`). Parallel distinct edges
/// (`X` at infinity) pass too. Exact: `orient3d` on input points, the side
/// of a point of `Π` with respect to a line of `Π` read against a point `q`
/// off `Π`.
fn crossing_pair_plane(scene: &Scene, gens: &[usize]) -> bool {
    let edges = scene.edges();
    let points: Vec<[f64; 3]> = scene.polygons().iter().flatten().copied().collect();
    let forced = |a: &crate::scene::Edge, b: &crate::scene::Edge| -> bool {
        if a.polygon == b.polygon || orient3d(a.from, a.to, b.from, b.to) != Sign::Zero {
            return false;
        }
        // q off Π (none: all four points on one line)
        let Some(q) = [b.from, b.to].iter().find_map(|&p| {
            points
                .iter()
                .copied()
                .find(|&q| orient3d(a.from, a.to, p, q) != Sign::Zero)
        }) else {
            return false;
        };
        // the sides of a line's edge points with respect to the other line
        let straddles = |l: &crate::scene::Edge, e: &crate::scene::Edge| {
            let s0 = orient3d(l.from, l.to, q, e.from) as i8;
            let s1 = orient3d(l.from, l.to, q, e.to) as i8;
            s0 * s1 <= 0
        };
        !(straddles(b, a) && straddles(a, b))
    };
    gens.iter()
        .enumerate()
        .any(|(i, &a)| gens[i + 1..].iter().any(|&b| forced(&edges[a], &edges[b])))
}

/// The partner of each swath at each end line of a component: `(line, swath)
/// → swath`.
fn transitions(
    scene: Option<&Scene>,
    swaths: &[Swath],
    at: &HashMap<usize, Vec<usize>>,
    comp: &[usize],
) -> Option<HashMap<(usize, usize), usize>> {
    let mut lines: Vec<usize> = comp.iter().flat_map(|&s| swaths[s].ends.clone()).collect();
    lines.sort_unstable();
    lines.dedup();
    let mut next: HashMap<(usize, usize), usize> = HashMap::default();
    for l in lines {
        let here = &at[&l];
        let pairs = match here.len() {
            2 => vec![(here[0], here[1])],
            n if n % 2 == 0 && n > 2 => cyclic_pairs(scene?, swaths, l, here)?,
            _ => return None,
        };
        for (a, b) in pairs {
            next.insert((l, a), b);
            next.insert((l, b), a);
        }
    }
    Some(next)
}

/// Pairs the `ss` (an even number, more than two) meeting at end line `l`
/// across the dark sectors of their cyclic order around `l` (see
/// [`components_in`]); `None` when the order or the sectors are ambiguous.
fn cyclic_pairs(
    scene: &Scene,
    swaths: &[Swath],
    l: usize,
    ss: &[usize],
) -> Option<Vec<(usize, usize)>> {
    // the end sample of a swath at l and its neighbour along the swath
    let near = |s: usize| -> ([[f64; 3]; 2], [[f64; 3]; 2]) {
        let sw = &swaths[s];
        let n = sw.samples.len();
        if sw.ends[0] == l {
            (sw.samples[0], sw.samples[1])
        } else {
            (sw.samples[n - 1], sw.samples[n - 2])
        }
    };
    let ([p, q], _) = near(ss[0]);
    let d = unit(sub(q, p));
    let x = add(q, scale(sub(q, p), 0.25));
    let helper = if d[0].abs() < 0.6 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = unit(cross(d, helper));
    let e2 = cross(d, e1);
    let mut dirs: Vec<(f64, f64, usize)> = Vec::with_capacity(ss.len());
    for &s in ss {
        let (_, [a, b]) = near(s);
        let dir = sub(b, a);
        let den = dot(dir, d);
        if den.abs() <= 0.0 || !den.is_finite() {
            return None;
        }
        let y = add(a, scale(dir, dot(sub(x, a), d) / den));
        let v = sub(y, x);
        let r = norm(v);
        if !(r > 0.0 && r.is_finite()) {
            return None;
        }
        dirs.push((dot(v, e2).atan2(dot(v, e1)), r, s));
    }
    dirs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    // bundles of swaths leaving in the same direction (coplanar pencils that
    // overlap near the line), each sorted by how far its neighbour sample is
    let mut bundles: Vec<Vec<(f64, f64, usize)>> = Vec::new();
    for dv in dirs {
        match bundles.last_mut() {
            Some(b) if dv.0 - b[0].0 < 1e-9 => b.push(dv),
            _ => bundles.push(vec![dv]),
        }
    }
    if bundles.len() > 1 {
        let first = bundles[0][0].0 + 2.0 * std::f64::consts::PI;
        if first - bundles[bundles.len() - 1][0].0 < 1e-9 {
            let last = bundles.pop()?;
            bundles[0].extend(last);
        }
    }
    for b in &mut bundles {
        b.sort_by(|x, y| x.1.total_cmp(&y.1));
    }
    let k = bundles.len();
    if k < 2 {
        return None;
    }
    let mut dark = Vec::with_capacity(k);
    for i in 0..k {
        let (a0, r0) = (bundles[i][0].0, bundles[i][0].1);
        let (mut a1, r1) = (bundles[(i + 1) % k][0].0, bundles[(i + 1) % k][0].1);
        if a1 <= a0 {
            a1 += 2.0 * std::f64::consts::PI;
        }
        let mid = 0.5 * (a0 + a1);
        let rho = 0.1 * r0.min(r1);
        let z = add(
            x,
            add(scale(e1, rho * mid.cos()), scale(e2, rho * mid.sin())),
        );
        let v = crate::view::view_from(scene, z).ok()?;
        dark.push(v.region == crate::view::Region::Umbra);
    }
    if (0..k).any(|i| dark[i] == dark[(i + 1) % k]) {
        return None;
    }
    let mut pairs = Vec::with_capacity(ss.len() / 2);
    for i in (0..k).filter(|&i| dark[i]) {
        let (b0, b1) = (&bundles[i], &bundles[(i + 1) % k]);
        if b0.len() != b1.len() {
            return None;
        }
        pairs.extend(b0.iter().zip(b1).map(|(p, q)| (p.2, q.2)));
    }
    Some(pairs)
}

/// The closed walk of a component, if its swaths can be paired at every end
/// line (see [`components_in`]).
fn loop_order(
    scene: Option<&Scene>,
    swaths: &[Swath],
    at: &HashMap<usize, Vec<usize>>,
    comp: &[usize],
) -> Option<Vec<usize>> {
    for &s in comp {
        let e = &swaths[s].ends;
        if e.len() != 2 || e[0] == e[1] {
            return None;
        }
    }
    let next = transitions(scene, swaths, at, comp)?;
    // closed walks of (swath, the line it is left by)
    let mut used: HashMap<usize, bool> = comp.iter().map(|&s| (s, false)).collect();
    let mut walks: Vec<Vec<(usize, usize)>> = Vec::new();
    for &s0 in comp {
        if used[&s0] {
            continue;
        }
        let mut walk = Vec::new();
        let (mut cur, mut from) = (s0, swaths[s0].ends[0]);
        loop {
            if used[&cur] {
                return None;
            }
            used.insert(cur, true);
            let e = &swaths[cur].ends;
            let to = if e[0] == from { e[1] } else { e[0] };
            walk.push((cur, to));
            let nxt = *next.get(&(to, cur))?;
            if nxt == s0 {
                if to != swaths[s0].ends[0] {
                    return None;
                }
                break;
            }
            cur = nxt;
            from = to;
        }
        walks.push(walk);
    }
    // splice walks that meet at a line into one
    while walks.len() > 1 {
        let b = walks.pop()?;
        let mut spliced = false;
        for a in walks.iter_mut() {
            let hit = a
                .iter()
                .enumerate()
                .find_map(|(i, &(_, la))| b.iter().position(|&(_, lb)| lb == la).map(|j| (i, j)));
            if let Some((i, j)) = hit {
                let mut merged: Vec<(usize, usize)> = a[..=i].to_vec();
                merged.extend_from_slice(&b[j + 1..]);
                merged.extend_from_slice(&b[..=j]);
                merged.extend_from_slice(&a[i + 1..]);
                *a = merged;
                spliced = true;
                break;
            }
        }
        if !spliced {
            return None;
        }
    }
    let order: Vec<usize> = walks.pop()?.into_iter().map(|(s, _)| s).collect();
    (order.len() == comp.len()).then_some(order)
}

/// The class of a swath by the exact probe-line criterion of the
/// `containment` module (its documentation is in ARCHITECTURE.md): `None`
/// when no sample line of the swath certifies an exact probe (faces of rank
/// other than 2, slivers). For VE swaths it must agree with the separating
/// plane test; tests use it as a second, independent exact classifier.
pub fn probe_class_of(scene: &Scene, swath: &Swath) -> Option<SwathClass> {
    let ex = ExactScene::new(scene);
    probe_class(scene, &ex, &swath.edges, None, &swath.samples)
}

/// The class of a swath by the other ruling of its regulus (the private
/// `ruling` module, documented in ARCHITECTURE.md): `None` unless its face's
/// form has rank 3 (EEE swaths, and degenerate swaths with four or more
/// generators on one regulus). For EEE swaths it must agree with the paper's
/// test; tests use it as a second, independent exact classifier.
pub fn ruling_class_of(scene: &Scene, swath: &Swath) -> Option<SwathClass> {
    crate::ruling::ruling_class(scene, &swath.edges)
}

/// The class of a swath by the probe-line criterion with a probe line built
/// from the face's constraints alone, without sample lines (the fallback for
/// rank-2 faces too thin for any sample; `containment::interval_class`):
/// `None` unless the face's form has rank 2. Tests compare it with the class.
pub fn interval_class_of(scene: &Scene, swath: &Swath) -> Option<SwathClass> {
    let ex = ExactScene::new(scene);
    crate::containment::interval_class(scene, &ex, &swath.edges, None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_diagonalises() {
        let m = [[2.0, 1.0, 0.5], [1.0, -1.0, 0.25], [0.5, 0.25, 0.0]];
        let (vals, vecs) = eigen_sym3(m);
        for k in 0..3 {
            let mv: V3 = std::array::from_fn(|i| (0..3).map(|j| m[i][j] * vecs[k][j]).sum());
            for i in 0..3 {
                assert!((mv[i] - vals[k] * vecs[k][i]).abs() < 1e-12);
            }
        }
        assert!(vals[0] >= vals[1] && vals[1] >= vals[2]);
    }

    #[test]
    fn frame_keeps_side_products() {
        let f = Frame {
            c: [3.0, -2.0, 5.0],
            s: 4.0,
            exact: std::cell::OnceCell::new(),
        };
        let a = Plucker::from_points([1.0, 2.0, 3.0], [0.5, -1.0, 7.0]);
        let b = Plucker::from_points([-1.0, 0.0, 2.0], [2.0, 1.0, -3.0]);
        let (la, lb) = (f.to_local(&a.0), f.to_local(&b.0));
        assert!((plucker::side(&la, &lb) * 64.0 - a.side(&b)).abs() < 1e-9);
        let (p, d) = f.line(&la).unwrap();
        let back = Plucker::from_points(p, add(p, d));
        assert!(back.side(&a).abs() < 1e-9);
        assert!(dot(d, a.direction()) > 0.0);
    }
}
