//! Illumination discontinuities on a receiver plane (paper, section 8 and
//! figure 19).
//!
//! Every extremal swath is a one-parameter family of stabbing lines; cut by a
//! *receiver plane* beyond the last hole it leaves a curve, its *trace*, along
//! which the visible part of the light changes combinatorially: penumbral
//! traces bound the lit region (the antipenumbra's cross-section), internal
//! traces separate regions of different *aspect* (which light and hole edges
//! bound the visible light polygon). [`traces`] computes them all.
//!
//! # The receiver plane
//!
//! A [`ReceiverPlane`] is a point and a normal. It must lie *beyond the last
//! hole*, checked exactly on the `f64` input (big integers):
//!
//! * every vertex of every polygon lies strictly on the back side,
//!   `n · (v − p) < 0`;
//! * every direction from a light vertex `l` to a vertex `h` of the last hole
//!   points through the plane, `n · (h − l) > 0`.
//!
//! A stabbing line runs from a light point to a point of the last hole, both
//! strictly behind the plane, with a direction that is a convex combination
//! of the `h − l`; so it crosses the plane exactly once, beyond the last hole.
//! Every trace is therefore a bounded curve (no point at infinity), and the
//! crossing map below has a positive denominator along every swath.
//!
//! Points of the plane are given in its 2D frame ([`PlaneFrame`]): origin the
//! given point, unit axes `u`, `v` with `u × v = n̂`; `u` is the coordinate axis
//! least aligned with the normal, projected into the plane (for a normal along
//! `+z`, `u = x` and `v = y`).
//!
//! # Traces
//!
//! A line with direction `d` and moment `m_o` about the origin `o` crosses the
//! plane at plane coordinates `(−v · m_o, u · m_o) / (n̂ · d)`: a *linear* map
//! `B` of the Plücker coordinates to homogeneous plane coordinates. Each arc
//! swath carries its lines in closed form ([`SwathArc`]): `Σ w_k(t) c_k` with
//! weights `w = (1, cos θ, sin θ)` (a conic of the face's span, or with
//! `c_0 = 0` a great circle — the pencil of a VE swath) or `w = (1, t, t²)`
//! (swaths of scenes whose polygon planes share a line). So the trace is
//! `W(t) = M w(t)` with the 3×3 matrix `M = [B c_0, B c_1, B c_2]`:
//!
//! * a great circle, `W = cos θ M_1 + sin θ M_2`, is a **segment** (VE swaths
//!   always);
//! * otherwise `w` satisfies `wᵀ K₀ w = 0` (`K₀ = diag(−1, 1, 1)`, or
//!   `w₀w₂ − w₁² = 0`), so the trace lies on the **conic**
//!   `Wᵀ adj(M)ᵀ K₀ adj(M) W = 0`, reported as `(a, b, c, d, e, f)` with
//!   `a x² + b xy + c y² + d x + e y + f = 0` in plane coordinates, scaled to
//!   a largest coefficient of magnitude 1. When `M` is numerically singular
//!   (relative determinant below `1e-12`: the lines of a degenerate swath lie
//!   in one plane) the trace is reported as a segment; an EEE trace (three
//!   pairwise skew generators) is always a conic, however flat.
//!
//! Only the straight traces of VE swaths and pencils are given by their two
//! end points; every other polyline follows the swath's parametrisation.
//!
//! The arc runs between the swath's two end lines, extremal stabbing lines;
//! their crossings are the trace's end points and are used exactly as
//! computed from those lines. The swath is the part of its regulus (or pencil)
//! made of stabbing lines, so no further clipping is needed; the trace of a
//! two-parameter family is the convex hull of its lines' crossings (a
//! segment, or a polygon region for lines through one point).
//!
//! The polyline ([`Trace::points`]) subdivides the arc's own parameter
//! adaptively until the points at a quarter, half and three quarters of every
//! parameter interval lie within half the tolerance of their chord (default
//! tolerance `1e-4` of the scene's size, the diagonal of its bounding box).
//!
//! # What is exact
//!
//! The validation of the plane, and everything inherited from the swaths
//! (which swaths exist, their end lines, kinds and classes). The conic
//! coefficients and all points are `f64` constructions.

use num_bigint::BigInt;
use num_traits::{Signed, Zero};

use crate::kernel::exact::decompose;
use crate::plucker::Plucker;
use crate::scene::{Scene, MAX_COORDINATE, MIN_COORDINATE};
use crate::stabbing::Computation;
use crate::swath::{Swath, SwathArc, SwathClass, SwathKind};
use crate::vec3::{add, cross, dot, norm, scale, sub};

type V3 = [f64; 3];

/// A receiver plane: a point of it and a normal pointing away from the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReceiverPlane {
    /// A point of the plane (the origin of its 2D frame).
    pub point: [f64; 3],
    /// A normal (any nonzero length), pointing away from the light.
    pub normal: [f64; 3],
}

/// The 2D frame of a receiver plane: a point `X` of the plane has plane
/// coordinates `(u · (X − origin), v · (X − origin))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneFrame {
    /// The plane's given point.
    pub origin: [f64; 3],
    /// Unit first axis.
    pub u: [f64; 3],
    /// Unit second axis, `normal × u`.
    pub v: [f64; 3],
    /// The unit normal, `u × v`.
    pub normal: [f64; 3],
}

impl PlaneFrame {
    /// The frame of a plane (see the [module documentation](self)); the normal
    /// must be nonzero and finite.
    pub fn new(plane: &ReceiverPlane) -> PlaneFrame {
        let n = scale(plane.normal, 1.0 / norm(plane.normal));
        let k = (0..3)
            .min_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
            .unwrap_or(0);
        let mut a = [0.0; 3];
        a[k] = 1.0;
        let u = sub(a, scale(n, dot(a, n)));
        let u = scale(u, 1.0 / norm(u));
        let v = cross(n, u);
        PlaneFrame {
            origin: plane.point,
            u,
            v,
            normal: n,
        }
    }

    /// Plane coordinates of a 3D point (projected orthogonally).
    pub fn to_plane(&self, x: [f64; 3]) -> [f64; 2] {
        let r = sub(x, self.origin);
        [dot(r, self.u), dot(r, self.v)]
    }

    /// The 3D point of plane coordinates `p`.
    pub fn to_space(&self, p: [f64; 2]) -> [f64; 3] {
        add(self.origin, add(scale(self.u, p[0]), scale(self.v, p[1])))
    }

    /// The linear map from Plücker coordinates to homogeneous plane
    /// coordinates of the line's crossing, as three rows.
    fn crossing_rows(&self) -> [[f64; 6]; 3] {
        // ℓ = (d, m) packed as in crate::plucker: direction (−x2, x5, −x4),
        // moment (x3, −x1, x0). m_o = m − o × d.
        // W0 = −v · m_o, W1 = u · m_o, W2 = n · d.
        let o = self.origin;
        // m_o · a = m · a − (o × d) · a = m · a − d · (a × o)
        let row_m = |a: V3| -> [f64; 6] {
            let b = cross(a, o); // subtract d · b
                                 // m · a = x3 a0 − x1 a1 + x0 a2 ; d · b = −x2 b0 + x5 b1 − x4 b2
            [a[2], -a[1], b[0], a[0], b[2], -b[1]]
        };
        let rv = row_m(self.v);
        let ru = row_m(self.u);
        let n = self.normal;
        [rv.map(|x| -x), ru, [0.0, 0.0, -n[0], 0.0, -n[2], n[1]]]
    }

    /// Homogeneous plane coordinates of a line's crossing.
    fn crossing_h(&self, rows: &[[f64; 6]; 3], l: &Plucker) -> V3 {
        rows.map(|r| r.iter().zip(&l.0).map(|(a, b)| a * b).sum())
    }
}

/// Options of [`traces`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TraceOptions {
    /// Largest distance between a polyline chord and the true curve, in scene
    /// units; `None` for `1e-4` of the scene's size.
    pub tolerance: Option<f64>,
    /// Clip the traces to this rectangle `[u0, v0, u1, v1]` of plane
    /// coordinates; a curve leaving and re-entering it gives several
    /// [`Trace`]s with the same swath. `None`: no clipping.
    pub extent: Option<[f64; 4]>,
}

/// The shape of a trace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TraceCurve {
    /// A straight segment (VE swaths, pencils, planar families).
    Segment,
    /// An arc of the conic `a x² + b xy + c y² + d x + e y + f = 0` in plane
    /// coordinates, coefficients `[a, b, c, d, e, f]` (largest magnitude 1).
    Conic([f64; 6]),
    /// A two-parameter family of lines through one point: its trace is a
    /// convex region, whose outline (closed) is the polyline.
    Region,
}

/// The trace of one swath on the receiver plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Index of the swath in [`Computation::swaths`].
    pub swath: usize,
    /// The swath's kind.
    pub kind: SwathKind,
    /// The swath's class.
    pub class: SwathClass,
    /// Segment, conic arc or region.
    pub curve: TraceCurve,
    /// The extremal lines at the trace's ends (ids in
    /// [`Computation::extremal_lines`]); `None` for a region or a clipped
    /// piece.
    pub end_lines: Option<[usize; 2]>,
    /// The polyline in 3D, from the crossing of `end_lines[0]` to that of
    /// `end_lines[1]`.
    pub points: Vec<[f64; 3]>,
    /// The same polyline in plane coordinates.
    pub plane_points: Vec<[f64; 2]>,
}

/// Every trace of a computation on one receiver plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Traces {
    /// The receiver plane as given.
    pub plane: ReceiverPlane,
    /// Its 2D frame.
    pub frame: PlaneFrame,
    /// The chord tolerance used (scene units).
    pub tolerance: f64,
    /// The traces, in swath order.
    pub curves: Vec<Trace>,
}

/// Why a receiver plane cannot be used.
#[derive(Debug, Clone, PartialEq)]
pub enum ReceiverError {
    /// A coordinate of the point or of the normal is not finite, or a nonzero
    /// one has magnitude outside `[2^-200, 2^200]`.
    BadCoordinate {
        /// `"point"` or `"normal"`.
        what: &'static str,
        /// 0, 1 or 2 for x, y or z.
        coordinate: usize,
    },
    /// The normal is zero.
    ZeroNormal,
    /// A polygon vertex is not strictly behind the plane.
    NotBeyond {
        /// The polygon.
        polygon: usize,
        /// Its vertex (input index).
        vertex: usize,
        /// Whether the vertex lies in the plane (otherwise in front of it).
        on_plane: bool,
    },
    /// The direction from a light vertex to a last-hole vertex does not point
    /// through the plane (`n · (h − l) ≤ 0`): some stabbing lines could miss it.
    NotFacing {
        /// The light vertex (input index).
        light_vertex: usize,
        /// The last hole's index.
        polygon: usize,
        /// Its vertex (input index).
        vertex: usize,
    },
    /// The tolerance is not a positive finite number.
    BadTolerance,
    /// The extent is not a finite rectangle with `u0 < u1`, `v0 < v1`.
    BadExtent,
}

impl std::fmt::Display for ReceiverError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        const AXES: [&str; 3] = ["x", "y", "z"];
        match self {
            ReceiverError::BadCoordinate { what, coordinate } => write!(
                f,
                "receiver plane: the {} coordinate of the {what} is not finite or out of range \
                 (nonzero magnitudes must lie in [2^-200, 2^200])",
                AXES[*coordinate % 3]
            ),
            ReceiverError::ZeroNormal => write!(f, "receiver plane: the normal is zero"),
            ReceiverError::NotBeyond {
                polygon,
                vertex,
                on_plane,
            } => write!(
                f,
                "the receiver plane is not beyond the last hole: polygon {polygon}, vertex {vertex} \
                 lies {} it (every polygon must lie strictly behind the plane, on the side \
                 opposite to its normal)",
                if *on_plane { "in" } else { "in front of" }
            ),
            ReceiverError::NotFacing {
                light_vertex,
                polygon,
                vertex,
            } => write!(
                f,
                "the receiver plane does not face the light: the direction from light vertex \
                 {light_vertex} to polygon {polygon} (the last hole), vertex {vertex}, does not \
                 point through it (its normal must make an acute angle with every such direction)"
            ),
            ReceiverError::BadTolerance => {
                write!(f, "the trace tolerance must be a positive finite number")
            }
            ReceiverError::BadExtent => write!(
                f,
                "the extent must be a finite rectangle u0,v0,u1,v1 with u0 < u1 and v0 < v1"
            ),
        }
    }
}

impl std::error::Error for ReceiverError {}

/// The exact sign of `a · b − a · c` for `f64` vectors.
fn sign_dot_diff(a: V3, b: V3, c: V3) -> std::cmp::Ordering {
    let mut terms: Vec<(i64, i64, i32, bool)> = Vec::with_capacity(6);
    for k in 0..3 {
        let (ma, ea) = decompose(a[k]);
        let (mb, eb) = decompose(b[k]);
        let (mc, ec) = decompose(c[k]);
        terms.push((ma, mb, ea + eb, false));
        terms.push((ma, mc, ea + ec, true));
    }
    let e0 = terms
        .iter()
        .filter(|t| t.0 != 0 && t.1 != 0)
        .map(|t| t.2)
        .min()
        .unwrap_or(0);
    let mut s = BigInt::zero();
    for (x, y, e, neg) in terms {
        if x == 0 || y == 0 {
            continue;
        }
        let p = (BigInt::from(x) * BigInt::from(y)) << ((e - e0) as usize);
        if neg {
            s -= p;
        } else {
            s += p;
        }
    }
    if s.is_zero() {
        std::cmp::Ordering::Equal
    } else if s.is_positive() {
        std::cmp::Ordering::Greater
    } else {
        std::cmp::Ordering::Less
    }
}

/// Checks that a receiver plane lies beyond the last hole and faces the light
/// (exactly; see the [module documentation](self)).
pub fn validate_plane(scene: &Scene, plane: &ReceiverPlane) -> Result<(), ReceiverError> {
    for (what, x) in [("point", plane.point), ("normal", plane.normal)] {
        for (k, &c) in x.iter().enumerate() {
            if !c.is_finite() || (c != 0.0 && !(MIN_COORDINATE..=MAX_COORDINATE).contains(&c.abs()))
            {
                return Err(ReceiverError::BadCoordinate {
                    what,
                    coordinate: k,
                });
            }
        }
    }
    if plane.normal.iter().all(|&c| c == 0.0) {
        return Err(ReceiverError::ZeroNormal);
    }
    let n = plane.normal;
    for (p, poly) in scene.polygons().iter().enumerate() {
        for (i, &v) in poly.iter().enumerate() {
            match sign_dot_diff(n, v, plane.point) {
                std::cmp::Ordering::Less => {}
                o => {
                    return Err(ReceiverError::NotBeyond {
                        polygon: p,
                        vertex: i,
                        on_plane: o == std::cmp::Ordering::Equal,
                    })
                }
            }
        }
    }
    let last = scene.polygon_count() - 1;
    for (i, &l) in scene.polygons()[0].iter().enumerate() {
        for (j, &h) in scene.polygons()[last].iter().enumerate() {
            if sign_dot_diff(n, h, l) != std::cmp::Ordering::Greater {
                return Err(ReceiverError::NotFacing {
                    light_vertex: i,
                    polygon: last,
                    vertex: j,
                });
            }
        }
    }
    Ok(())
}

/// The diagonal of the scene's bounding box.
pub fn scene_size(scene: &Scene) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in scene.polygons().iter().flatten() {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    let d = norm(sub(hi, lo));
    if d > 0.0 && d.is_finite() {
        d
    } else {
        1.0
    }
}

/// Every swath of `computation` (penumbral and internal) cut by the receiver
/// plane; see the [module documentation](self).
pub fn traces(
    scene: &Scene,
    computation: &Computation,
    plane: &ReceiverPlane,
    opts: &TraceOptions,
) -> Result<Traces, ReceiverError> {
    validate_plane(scene, plane)?;
    let size = scene_size(scene);
    let tolerance = match opts.tolerance {
        None => 1e-4 * size,
        Some(t) if t > 0.0 && t.is_finite() => t,
        Some(_) => return Err(ReceiverError::BadTolerance),
    };
    if let Some(e) = opts.extent {
        if !(e.iter().all(|x| x.is_finite()) && e[0] < e[2] && e[1] < e[3]) {
            return Err(ReceiverError::BadExtent);
        }
    }
    let frame = PlaneFrame::new(plane);
    let rows = frame.crossing_rows();
    let mut curves = Vec::new();
    for (si, sw) in computation.swaths.iter().enumerate() {
        let Some(t) = trace_of(computation, &frame, &rows, si, sw, tolerance, size) else {
            continue;
        };
        match opts.extent {
            None => curves.push(t),
            Some(e) => curves.extend(clip(&frame, t, e)),
        }
    }
    Ok(Traces {
        plane: *plane,
        frame,
        tolerance,
        curves,
    })
}

fn dehom(w: V3) -> [f64; 2] {
    [w[0] / w[2], w[1] / w[2]]
}

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// The adjugate (transposed cofactor matrix) of a 3×3 matrix.
fn adjugate(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let c =
        |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    [
        [c(1, 2, 1, 2), -c(0, 2, 1, 2), c(0, 1, 1, 2)],
        [-c(1, 2, 0, 2), c(0, 2, 0, 2), -c(0, 1, 0, 2)],
        [c(1, 2, 0, 1), -c(0, 2, 0, 1), c(0, 1, 0, 1)],
    ]
}

fn trace_of(
    computation: &Computation,
    frame: &PlaneFrame,
    rows: &[[f64; 6]; 3],
    si: usize,
    sw: &Swath,
    tol: f64,
    size: f64,
) -> Option<Trace> {
    let lines = &computation.extremal_lines;
    let Some(arc) = sw.arc else {
        return family_trace(frame, rows, si, sw, tol);
    };
    // M: columns B c_k
    let (c, _) = arc.basis_weights(0.0);
    let cols: [V3; 3] = c.map(|ck| frame.crossing_h(rows, &Plucker(ck)));
    let m: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| cols[j][i]));
    let circle = matches!(arc, SwathArc::Trig { c, .. } if c[0].iter().all(|&x| x == 0.0));
    let colnorm: f64 = cols.iter().map(|&x| norm(x)).product();
    let singular =
        det3(&m).abs().partial_cmp(&(1e-12 * colnorm)) != Some(std::cmp::Ordering::Greater);
    let straight = circle || sw.kind == SwathKind::VE;
    let curve = if straight || (singular && sw.kind != SwathKind::EEE) {
        TraceCurve::Segment
    } else {
        let adj = adjugate(&m);
        let k0: [[f64; 3]; 3] = match arc {
            SwathArc::Trig { .. } => [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            SwathArc::Quadratic { .. } => [[0.0, 0.0, 0.5], [0.0, -1.0, 0.0], [0.5, 0.0, 0.0]],
        };
        // K = adjᵀ K0 adj
        let ka: [[f64; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..3).map(|l| k0[i][l] * adj[l][j]).sum())
        });
        let k: [[f64; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..3).map(|l| adj[l][i] * ka[l][j]).sum())
        });
        let co = [
            k[0][0],
            k[0][1] + k[1][0],
            k[1][1],
            k[0][2] + k[2][0],
            k[1][2] + k[2][1],
            k[2][2],
        ];
        // The closed form loses accuracy when M is ill-conditioned (a flat
        // regulus, nearly a double line on the plane); a conic through five
        // points of the arc is backward stable there. Keep the better one.
        let at_h = |t: f64| -> V3 {
            let (_, w) = arc.basis_weights(t);
            std::array::from_fn(|i| (0..3).map(|j| m[i][j] * w[j]).sum())
        };
        let fitted = fit_conic(&at_h, size);
        let closed = unit_max(co);
        let best = [closed, fitted]
            .into_iter()
            .flatten()
            .map(|k| (conic_residual(&k, &at_h, size), k))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        match best {
            Some((_, k)) => TraceCurve::Conic(k),
            None => TraceCurve::Segment,
        }
    };
    let ends = [sw.ends[0], sw.ends[1]];
    let p0 = dehom(frame.crossing_h(rows, &lines[ends[0]].plucker));
    let p1 = dehom(frame.crossing_h(rows, &lines[ends[1]].plucker));
    if !(p0.iter().chain(&p1).all(|x| x.is_finite())) {
        return None;
    }
    let mut pts: Vec<[f64; 2]> = vec![p0];
    if !straight {
        let at = |t: f64| -> [f64; 2] {
            let (_, w) = arc.basis_weights(t);
            let h: V3 = std::array::from_fn(|i| (0..3).map(|j| m[i][j] * w[j]).sum());
            dehom(h)
        };
        let a = at(0.0);
        let b = at(1.0);
        subdivide(&at, 0.0, a, 1.0, b, 0.5 * tol, 0, &mut pts);
        pts.pop();
    }
    pts.push(p1);
    Some(Trace {
        swath: si,
        kind: sw.kind,
        class: sw.class,
        curve,
        end_lines: Some(ends),
        points: pts.iter().map(|&p| frame.to_space(p)).collect(),
        plane_points: pts,
    })
}

/// Scales to a largest coefficient of magnitude 1 (`None` if all vanish).
fn unit_max(k: [f64; 6]) -> Option<[f64; 6]> {
    let big = k.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    (big > 0.0 && big.is_finite()).then(|| k.map(|x| x / big))
}

/// The largest algebraic residual of a conic along an arc, in coordinates
/// scaled by `size`, relative to the coefficients.
fn conic_residual(k: &[f64; 6], at_h: &dyn Fn(f64) -> V3, size: f64) -> f64 {
    let ks = scaled_conic(k, size);
    let big = ks.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    (0..=16)
        .map(|i| {
            let h = at_h(i as f64 / 16.0);
            let p = [h[0] / h[2] / size, h[1] / h[2] / size];
            let q = ks[0] * p[0] * p[0]
                + ks[1] * p[0] * p[1]
                + ks[2] * p[1] * p[1]
                + ks[3] * p[0]
                + ks[4] * p[1]
                + ks[5];
            q.abs() / (big * (1.0 + p[0] * p[0] + p[1] * p[1]))
        })
        .fold(0.0, f64::max)
}

/// The conic in coordinates divided by `size`.
fn scaled_conic(k: &[f64; 6], size: f64) -> [f64; 6] {
    let s2 = size * size;
    [
        k[0] * s2,
        k[1] * s2,
        k[2] * s2,
        k[3] * size,
        k[4] * size,
        k[5],
    ]
}

/// The conic through five points of the arc (parameters 0, ¼, ½, ¾, 1), as
/// the null vector of the 5×6 design matrix by Householder QR, in coordinates
/// scaled by `size` and mapped back.
#[allow(clippy::needless_range_loop)]
fn fit_conic(at_h: &dyn Fn(f64) -> V3, size: f64) -> Option<[f64; 6]> {
    // columns of Aᵀ: the design rows
    let mut a = [[0.0f64; 5]; 6];
    for j in 0..5 {
        let h = at_h(j as f64 / 4.0);
        let (x, y, w) = (h[0] / size, h[1] / size, h[2]);
        let n = (x * x + y * y + w * w).sqrt();
        if !(n > 0.0 && n.is_finite()) {
            return None;
        }
        let (x, y, w) = (x / n, y / n, w / n);
        let row = [x * x, x * y, y * y, x * w, y * w, w * w];
        for i in 0..6 {
            a[i][j] = row[i];
        }
    }
    // Householder reflections H_k = I − 2 v vᵀ / vᵀv on columns 0..5
    let mut vs: Vec<[f64; 6]> = Vec::with_capacity(5);
    for k in 0..5 {
        let norm = (k..6).map(|i| a[i][k] * a[i][k]).sum::<f64>().sqrt();
        let mut v = [0.0; 6];
        if norm == 0.0 {
            vs.push(v);
            continue;
        }
        let alpha = if a[k][k] > 0.0 { -norm } else { norm };
        for i in k..6 {
            v[i] = a[i][k];
        }
        v[k] -= alpha;
        let vv: f64 = v.iter().map(|x| x * x).sum();
        if vv > 0.0 {
            for j in k..5 {
                let d: f64 = (k..6).map(|i| v[i] * a[i][j]).sum();
                for i in k..6 {
                    a[i][j] -= 2.0 * d / vv * v[i];
                }
            }
        }
        vs.push(v);
    }
    // null vector = H_0 … H_4 e_5
    let mut z = [0.0; 6];
    z[5] = 1.0;
    for v in vs.iter().rev() {
        let vv: f64 = v.iter().map(|x| x * x).sum();
        if vv > 0.0 {
            let d: f64 = (0..6).map(|i| v[i] * z[i]).sum();
            for i in 0..6 {
                z[i] -= 2.0 * d / vv * v[i];
            }
        }
    }
    // back from scaled coordinates: x̂ = x / size
    let s2 = size * size;
    unit_max([
        z[0] / s2,
        z[1] / s2,
        z[2] / s2,
        z[3] / size,
        z[4] / size,
        z[5],
    ])
}

fn dist_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (qx, qy) = (a[0] + t * dx - p[0], a[1] + t * dy - p[1]);
    (qx * qx + qy * qy).sqrt()
}

/// Appends the polyline of `at` on `(t0, t1]` (without `a`, with `b`).
#[allow(clippy::too_many_arguments)]
fn subdivide(
    at: &dyn Fn(f64) -> [f64; 2],
    t0: f64,
    a: [f64; 2],
    t1: f64,
    b: [f64; 2],
    tol: f64,
    depth: usize,
    out: &mut Vec<[f64; 2]>,
) {
    let tm = 0.5 * (t0 + t1);
    let m = at(tm);
    let ok = depth >= 40
        || [0.25, 0.5, 0.75].iter().all(|&f| {
            let p = if f == 0.5 { m } else { at(t0 + f * (t1 - t0)) };
            dist_to_segment(p, a, b) <= tol
        });
    if ok && depth >= 2 {
        out.push(b);
        return;
    }
    subdivide(at, t0, a, tm, m, tol, depth + 1, out);
    subdivide(at, tm, m, t1, b, tol, depth + 1, out);
}

/// The trace of a two-parameter family: the convex hull of its lines'
/// crossings.
fn family_trace(
    frame: &PlaneFrame,
    rows: &[[f64; 6]; 3],
    si: usize,
    sw: &Swath,
    tol: f64,
) -> Option<Trace> {
    let pts: Vec<[f64; 2]> = sw
        .lines
        .iter()
        .map(|l| dehom(frame.crossing_h(rows, l)))
        .filter(|p| p.iter().all(|x| x.is_finite()))
        .collect();
    let hull = convex_hull(&pts);
    if hull.len() < 2 {
        return None;
    }
    // collinear within the tolerance: a segment between the two farthest points
    let (mut bi, mut bj, mut bd) = (0, 0, -1.0);
    for i in 0..hull.len() {
        for j in i + 1..hull.len() {
            let d = (hull[i][0] - hull[j][0]).hypot(hull[i][1] - hull[j][1]);
            if d > bd {
                (bi, bj, bd) = (i, j, d);
            }
        }
    }
    let flat = hull
        .iter()
        .all(|&p| dist_to_segment(p, hull[bi], hull[bj]) <= 1e-3 * tol);
    let (curve, poly) = if flat {
        (TraceCurve::Segment, vec![hull[bi], hull[bj]])
    } else {
        let mut h = hull.clone();
        h.push(hull[0]);
        (TraceCurve::Region, h)
    };
    Some(Trace {
        swath: si,
        kind: sw.kind,
        class: sw.class,
        curve,
        end_lines: None,
        points: poly.iter().map(|&p| frame.to_space(p)).collect(),
        plane_points: poly,
    })
}

/// Monotone-chain convex hull, counter-clockwise, without repeated points.
fn convex_hull(pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = pts.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut h: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

/// Clips a trace's polyline to a rectangle of plane coordinates, giving its
/// pieces inside.
fn clip(frame: &PlaneFrame, t: Trace, e: [f64; 4]) -> Vec<Trace> {
    let inside = |p: [f64; 2]| p[0] >= e[0] && p[0] <= e[2] && p[1] >= e[1] && p[1] <= e[3];
    if t.plane_points.iter().all(|&p| inside(p)) {
        return vec![t];
    }
    let mut pieces: Vec<Vec<[f64; 2]>> = Vec::new();
    let mut cur: Vec<[f64; 2]> = Vec::new();
    for w in t.plane_points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let Some((t0, t1)) = crate::arrangement::clip_params(a, b, e) else {
            if cur.len() >= 2 {
                pieces.push(std::mem::take(&mut cur));
            }
            cur.clear();
            continue;
        };
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let pa = [a[0] + t0 * dx, a[1] + t0 * dy];
        let pb = [a[0] + t1 * dx, a[1] + t1 * dy];
        if cur.is_empty() || t0 > 0.0 {
            if cur.len() >= 2 {
                pieces.push(std::mem::take(&mut cur));
            }
            cur = vec![pa];
        }
        cur.push(pb);
        if t1 < 1.0 {
            pieces.push(std::mem::take(&mut cur));
        }
    }
    if cur.len() >= 2 {
        pieces.push(cur);
    }
    pieces
        .into_iter()
        .map(|pp| Trace {
            swath: t.swath,
            kind: t.kind,
            class: t.class,
            curve: t.curve,
            end_lines: None,
            points: pp.iter().map(|&p| frame.to_space(p)).collect(),
            plane_points: pp,
        })
        .collect()
}
