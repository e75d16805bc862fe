//! Exact portal geometry for the exact PVS: portals as exact convex polygons
//! on an integer grid, oriented crossings, clipping by the previous portal's
//! plane, Plücker rows of their edges, and exact checks of witness lines.
//!
//! # The grid
//!
//! Every coordinate of a model (its `f64` points, and the vertices of the
//! ideal polygons of windings that are not exactly planar and convex, which
//! are dyadic rationals) is an integer after multiplying by one power of two
//! `2^E`; all exact work happens on these integers ([`Geometry::grid`]).
//!
//! # The polygon of a portal
//!
//! A [`Portal::convex`] portal is its own polygon: the vertices of its 2-D
//! hull along the dominant axis (repeated and collinear points dropped). Any
//! other portal stands for the *ideal polygon* the baseline uses
//! ([`super::clip`]): its 2-D hull along the dominant axis `k`, projected
//! along `k` onto the fitted plane `x_k = α + β x_j + γ x_l` (exact: `α, β, γ`
//! are `f64`). It lies within the winding's non-planarity of every point of
//! the winding; the baseline's region contains it, so the exact PVS stays
//! inside the baseline's. A portal whose hull has fewer than 3 points (all
//! points collinear) has zero area and passes no line.
//!
//! # Orientation
//!
//! The normal into `cells[0]` is the opposite of the winding's Newell normal
//! (Quake's convention, `(p0 − p1) × (p2 − p1)` for a convex winding), with
//! the Newell normal computed exactly on the grid. Crossing a portal into
//! cell `c` means moving along the normal that points into `c`.
//!
//! # Rows
//!
//! A directed line `x` (Plücker coordinates `Π`, the paper's order) meets the
//! closed polygon crossing its plane forward exactly when its direction has
//! a positive dot product with the forward normal and `x · a_e ≥ 0` for the
//! row `a_e = J Π(e)` of every edge `e`, the edges oriented so that a forward
//! line through the polygon's interior is positive on them. (Proof: such a
//! line meets the plane once, at a point on the inner side of every edge
//! line in the plane.) Rows are exact big integers (any positive multiple);
//! an `f64` copy with a magnitude bound feeds the filters of
//! [`crate::kernel::filter`]. Rows, and every line vector dotted with them,
//! are in *real units* ([`real_units`]): the Plücker vector of the real
//! line, scaled to integers and stripped of common powers of two, so rows
//! of edges with short coordinates stay short whatever the grid exponent
//! (the grid is for points and planes). Rows below `2^384` also carry a
//! fixed-width copy for the cone's exact path ([`crate::kernel::fixed`]).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use num_bigint::BigInt;
use num_traits::{Signed, ToPrimitive, Zero};
use rustc_hash::FxHashMap;

use super::clip::fitted_plane;
use super::pvs::Lines;
use super::{hull_2d, Model, Portal};
use crate::kernel::exact::{self, decompose};
use crate::kernel::fixed::{self, Entry};
use crate::kernel::predicates::Orient3dPlane;
use crate::kernel::Sign;

/// An exact vector of three big integers.
pub(crate) type V3 = [BigInt; 3];

/// A constraint row `J Π(e)`: exact, and an `f64` copy `approx` of a positive
/// multiple with `|approx − exact · 2^-s| ≤ u · mag` entrywise.
#[derive(Debug, Clone)]
pub(crate) struct Row {
    pub exact: [BigInt; 6],
    pub approx: [f64; 6],
    /// The rounding of what `approx` leaves out: `approx + lo` is within
    /// `2⁻¹⁰⁴ · mag` of `exact · 2^-s` (a double-double copy, for the
    /// cone's second filter tier; zero when `filter` is false).
    pub lo: [f64; 6],
    pub mag: [f64; 6],
    /// Whether `approx`/`mag` may be used by the filters (no entry too small
    /// after scaling).
    pub filter: bool,
    /// `exact` as fixed-width entries when every entry is below
    /// `2^ENTRY_BITS` in magnitude (the cone's fixed-width exact path).
    pub ent: Option<[Entry; 6]>,
    /// `approx` scaled to unit length (zero when it has none), for the
    /// cone's quick look for proportional rows (a guess, confirmed
    /// exactly).
    pub unit: [f64; 6],
}

/// `2^k` as an `f64` (0 or infinity out of range).
pub(crate) fn pow2(k: i64) -> f64 {
    if k > 1023 {
        f64::INFINITY
    } else if k >= -1022 {
        f64::from_bits(((k + 1023) as u64) << 52)
    } else if k >= -1074 {
        f64::from_bits(1u64 << (k + 1074))
    } else {
        0.0
    }
}

/// `x · 2^-s` approximately, with relative error below `2^-52.9`.
pub(crate) fn scaled_f64(x: &BigInt, s: i64) -> f64 {
    if x.is_zero() {
        return 0.0;
    }
    let bits = x.bits() as i64;
    let (top, shift) = if bits > 64 {
        (x >> (bits - 64) as usize, bits - 64)
    } else {
        (x.clone(), 0)
    };
    let t = top.to_i128().expect("at most 64 bits");
    scale_top(t, shift - s)
}

/// The rounding `lo` of `x · 2^-s − hi` for `hi = scaled_f64(x, s)`. The
/// remainder is computed exactly in big integers; it is below
/// `2⁻⁵² |x · 2^-s|` (the relative error of `hi`), and its rounding adds
/// at most `2⁻⁵²` of it, so `hi + lo` is within `2⁻¹⁰⁴ |x · 2^-s|`.
pub(crate) fn low_word(x: &BigInt, hi: f64, s: i64) -> f64 {
    if x.is_zero() || hi == 0.0 || !hi.is_finite() {
        return 0.0;
    }
    let (m, e) = decompose(hi);
    // hi = m · 2^e, e = t − s
    let t = i64::from(e) + s;
    let (r, shift) = if t >= 0 {
        (x - (BigInt::from(m) << t as usize), s)
    } else {
        ((x << (-t) as usize) - BigInt::from(m), s - t)
    };
    scaled_f64(&r, shift)
}

/// `t · 2^e` for the top bits `t` of a scaled value ([`scaled_f64`]):
/// `t` rounded to `f64`, then scaled.
pub(crate) fn scale_top(t: i128, e: i64) -> f64 {
    let t = t as f64;
    // Split the power so that neither factor overflows.
    if e.abs() > 1000 {
        t * pow2(e / 2) * pow2(e - e / 2)
    } else {
        t * pow2(e)
    }
}

/// Row entries that pair with a line's moment (`J Π` puts the moment in
/// entries 2, 4, 5; `Π` puts the direction in entries 2, 4, 5).
pub(crate) const MOMENT_ENTRIES: [usize; 3] = [2, 4, 5];

/// A Plücker vector in grid units (`Π` order: direction `u` and moment
/// `m = p × u` of grid points) as a positive multiple in real units:
/// directions times `2^E` (a grid point is a real one times `2^E`, so the
/// grid moment is `2^E` times the real moment of the same `u`), common
/// powers of two removed. Every Plücker vector the exact walk dots with a
/// row is in real units: there, a line between integer points has small
/// integer coordinates whatever `E` is (some windings of real portal files
/// need `E` above 140, which made every row several hundred bits long).
pub(crate) fn real_units(pi: &[BigInt; 6], grid: i64) -> [BigInt; 6] {
    reduce2(real_units_unreduced(pi, grid))
}

/// [`real_units`] without the common powers of two removed (the same
/// factor for every vector: for affine forms of one row).
pub(crate) fn real_units_unreduced(pi: &[BigInt; 6], grid: i64) -> [BigInt; 6] {
    std::array::from_fn(|i| {
        if MOMENT_ENTRIES.contains(&i) && grid > 0 {
            &pi[i] << grid as usize
        } else {
            pi[i].clone()
        }
    })
}

/// `x / 2^k` for the largest `k` that keeps every entry an integer.
fn reduce2(x: [BigInt; 6]) -> [BigInt; 6] {
    let k = x
        .iter()
        .filter_map(|v| v.trailing_zeros())
        .min()
        .unwrap_or(0);
    if k == 0 {
        x
    } else {
        x.map(|v| v >> k as usize)
    }
}

/// `x` divided by the greatest common divisor of its entries (`x` when
/// that is 0 or 1). An edge's row is a multiple of its direction's
/// content, and on the shipped maps 25,000 of `start.prt`'s 32,000 rows
/// had an odd common factor (64 of their 156 bits on average), which the
/// exact rays' widths pay for five times over.
pub(crate) fn primitive<const N: usize>(x: [BigInt; N]) -> [BigInt; N] {
    use num_integer::Integer;
    use num_traits::One;
    let g = x.iter().fold(BigInt::zero(), |g, v| g.gcd(v));
    if g.is_zero() || g.is_one() {
        x
    } else {
        x.map(|v| v / &g)
    }
}

/// The entries as fixed-width [`Entry`]s when each is below
/// `2^ENTRY_BITS` in magnitude.
pub(crate) fn entries(x: &[BigInt; 6]) -> Option<[Entry; 6]> {
    let mut out = [Entry::default(); 6];
    for (o, v) in out.iter_mut().zip(x) {
        *o = Entry::of(v)?;
    }
    Some(out)
}

impl Row {
    /// The row of a Plücker vector `pi` (in `Π` order, grid units): `J Π`
    /// of its [`real_units`] multiple.
    pub fn of_pi(pi: &[BigInt; 6], grid: i64) -> Row {
        Row::of_real(jmap(&real_units(pi, grid)))
    }

    /// A row `J Π` given directly, `Π` in grid units (exponent `grid`; 0
    /// for rows that are already in real units).
    pub fn of_row(exact: [BigInt; 6], grid: i64) -> Row {
        Row::of_pi(&jmap(&exact), grid)
    }

    /// A row in real units (as given: [`primitive`] shortens rows that
    /// are built once, such as a portal's edges).
    pub(crate) fn of_real(exact: [BigInt; 6]) -> Row {
        let top = (0..6)
            .filter(|&i| !exact[i].is_zero())
            .map(|i| exact[i].bits() as i64)
            .max()
            .unwrap_or(0);
        let s = top - 1;
        let approx: [f64; 6] = std::array::from_fn(|i| scaled_f64(&exact[i], s));
        let mag = approx.map(|v| 2.0 * v.abs());
        let filter = exact
            .iter()
            .zip(&approx)
            .all(|(e, a)| e.is_zero() || (a.abs() >= pow2(-200) && a.is_finite()));
        let ent = entries(&exact);
        let lo = if filter {
            std::array::from_fn(|i| low_word(&exact[i], approx[i], s))
        } else {
            [0.0; 6]
        };
        let n = approx.iter().map(|v| v * v).sum::<f64>().sqrt();
        let unit = if n > 0.0 && n.is_finite() {
            approx.map(|v| v / n)
        } else {
            [0.0; 6]
        };
        Row {
            exact,
            approx,
            lo,
            mag,
            filter,
            ent,
            unit,
        }
    }

    /// The `f64` copy of a vector of the cone's space (`Π` order, real
    /// units), scaled so that its largest entry is about 1.
    pub fn approx_point(x: &[BigInt; 6]) -> [f64; 6] {
        let top = (0..6)
            .filter(|&i| !x[i].is_zero())
            .map(|i| x[i].bits() as i64)
            .max()
            .unwrap_or(0);
        std::array::from_fn(|i| scaled_f64(&x[i], top - 1))
    }

    /// The same row negated.
    pub fn negated(&self) -> Row {
        Row {
            exact: self.exact.clone().map(|v| -v),
            approx: self.approx.map(|v| -v),
            lo: self.lo.map(|v| -v),
            mag: self.mag,
            filter: self.filter,
            ent: self.ent.map(|v| v.map(|x| x.negated())),
            unit: self.unit.map(|v| -v),
        }
    }

    /// The exact sign of `x · row` for a Plücker vector `x` (Π order).
    pub fn side(&self, x: &[BigInt; 6]) -> Sign {
        exact::sign(&exact::dot(&self.exact, x, 6))
    }

    /// [`Row::side`], in fixed width when both the row and `x` have
    /// fixed-width copies (`xe`: [`entries`] of `x`).
    pub fn side_with(&self, x: &[BigInt; 6], xe: Option<&[Entry; 6]>) -> Sign {
        if let (Some(a), Some(b)) = (&self.ent, xe) {
            return fixed::dot_entries_sign(a, b);
        }
        self.side(x)
    }
}

/// `J x`: `(x4, x5, x3, x2, x0, x1)`, so that `y · J x = y ⊙ x`.
pub(crate) fn jmap<T: Clone>(x: &[T; 6]) -> [T; 6] {
    [
        x[4].clone(),
        x[5].clone(),
        x[3].clone(),
        x[2].clone(),
        x[0].clone(),
        x[1].clone(),
    ]
}

fn sub3(a: &V3, b: &V3) -> V3 {
    [&a[0] - &b[0], &a[1] - &b[1], &a[2] - &b[2]]
}

fn cross3(a: &V3, b: &V3) -> V3 {
    [
        &a[1] * &b[2] - &a[2] * &b[1],
        &a[2] * &b[0] - &a[0] * &b[2],
        &a[0] * &b[1] - &a[1] * &b[0],
    ]
}

pub(crate) fn dot3(a: &V3, b: &V3) -> BigInt {
    &a[0] * &b[0] + &a[1] * &b[1] + &a[2] * &b[2]
}

fn neg3(a: &V3) -> V3 {
    [-&a[0], -&a[1], -&a[2]]
}

/// Plücker coordinates `Π` of the line with direction `u` and moment
/// `m = p × u` (`p` any point of it).
pub(crate) fn pi_of(u: &V3, m: &V3) -> [BigInt; 6] {
    [
        m[2].clone(),
        -&m[1],
        -&u[0],
        m[0].clone(),
        -&u[2],
        u[1].clone(),
    ]
}

/// The direction `u` of a Plücker vector (Π order).
pub(crate) fn direction(pi: &[BigInt; 6]) -> V3 {
    [-&pi[2], pi[5].clone(), -&pi[4]]
}

/// `Π` of the directed line through grid points `a → b`.
fn pi_points(a: &V3, b: &V3) -> [BigInt; 6] {
    pi_of(&sub3(b, a), &cross3(a, b))
}

/// A dyadic number `m · 2^e`.
type Dy = (BigInt, i64);

fn dy(x: f64) -> Dy {
    let (m, e) = decompose(x);
    (BigInt::from(m), e as i64)
}

fn dy_mul(a: &Dy, b: &Dy) -> Dy {
    (&a.0 * &b.0, a.1 + b.1)
}

fn dy_add(a: &Dy, b: &Dy) -> Dy {
    if a.0.is_zero() {
        return b.clone();
    }
    if b.0.is_zero() {
        return a.clone();
    }
    let e = a.1.min(b.1);
    (
        (&a.0 << (a.1 - e) as usize) + (&b.0 << (b.1 - e) as usize),
        e,
    )
}

fn lsb_exp(d: &Dy) -> Option<i64> {
    if d.0.is_zero() {
        None
    } else {
        let tz = d.0.trailing_zeros().unwrap_or(0) as i64;
        Some(d.1 + tz)
    }
}

/// The exact polygon of one portal on the grid.
#[derive(Debug, Clone)]
pub(crate) struct Geom {
    /// Vertices (grid), convex, in cyclic order, no three consecutive collinear.
    pub verts: Vec<V3>,
    /// The same vertices in real coordinates (exact when `exact_f64`).
    pub approx: Vec<[f64; 3]>,
    /// Whether `approx` holds the exact vertices (a convex input winding).
    pub exact_f64: bool,
    /// Normal into `cells[0]` (grid).
    pub n0: V3,
    /// Whether the portal has positive area (and an orientation).
    pub usable: bool,
    /// `verts` rounded to `f64` ([`scaled_f64`]), for [`side_grid`].
    pub verts_f: Vec<[f64; 3]>,
}

/// A portal crossed in one direction, possibly clipped: the polygon a
/// sight line must cross forward.
#[derive(Debug, Clone)]
pub(crate) struct Step {
    pub portal: usize,
    /// The cell entered.
    pub into: usize,
    /// Forward normal and plane `n · X = c` (grid).
    pub n: V3,
    pub c: BigInt,
    /// Oriented edge rows; `vertex_rows[i]` says which original vertex row
    /// `i` starts at when the edge is an original edge (for witness snapping).
    pub rows: Vec<Arc<Row>>,
    /// Vertices (real, approximate) of the polygon, for constructions.
    pub verts: Vec<[f64; 3]>,
    /// For each row: `Some(i)` when the row is the original edge from
    /// vertex `i` to `i + 1` of a portal with exact `f64` vertices.
    pub edge_of: Vec<Option<usize>>,
    /// Approximate plane in real coordinates: `nf · x = cf`.
    pub nf: [f64; 3],
    pub cf: f64,
    /// The plane, filtered, when the portal has exact `f64` vertices: its
    /// [`Plane3::side`] is the sign of `n · X − c`.
    pub plane: Option<Plane3>,
    /// `n` and `c` rounded to `f64` ([`scaled_f64`]), for [`side_grid`].
    pub n_f: [f64; 3],
    pub c_f: f64,
}

/// The exact geometry of a model.
#[derive(Debug)]
pub(crate) struct Geometry {
    /// The grid exponent `E`: grid coordinates are real ones times `2^E`.
    pub grid: i64,
    pub portals: Vec<Geom>,
    /// The unclipped steps: `steps[2 p]` into `cells[1]`, `steps[2 p + 1]`
    /// into `cells[0]` (`None` for unusable portals).
    pub steps: Vec<Option<Arc<Step>>>,
}

/// A polygon's exact dyadic vertices, their `f64` values, and whether those are exact.
type DyPolygon = (Vec<[Dy; 3]>, Vec<[f64; 3]>, bool);

/// The vertices of a portal's polygon as exact dyadic points, and whether
/// they are its `f64` points.
fn polygon_dyadic(p: &Portal) -> DyPolygon {
    let (axis, hull) = p.hull_points();
    if p.convex {
        let pts: Vec<[f64; 3]> = hull.iter().map(|&i| p.polygon[i]).collect();
        let d = pts.iter().map(|v| v.map(dy)).collect();
        return (d, pts, true);
    }
    let (k, alpha, beta, gamma) = fitted_plane(&p.polygon);
    let (j, l) = ((k + 1) % 3, (k + 2) % 3);
    // The hull along the fitted plane's axis (the baseline's ideal polygon).
    let hull = if k == axis {
        hull
    } else {
        hull_2d(&p.polygon, k)
    };
    let (a, b, g) = (dy(alpha), dy(beta), dy(gamma));
    let mut d = Vec::new();
    let mut approx = Vec::new();
    for &i in &hull {
        let v = p.polygon[i];
        let xk = dy_add(&dy_add(&a, &dy_mul(&b, &dy(v[j]))), &dy_mul(&g, &dy(v[l])));
        let mut q: [Dy; 3] = [dy(v[0]), dy(v[1]), dy(v[2])];
        q[k] = xk;
        let mut w = v;
        w[k] = alpha + beta * v[j] + gamma * v[l];
        d.push(q);
        approx.push(w);
    }
    (d, approx, false)
}

/// Points whose convex hull holds portal `g`'s polygon: its vertices when
/// they are exact `f64`, else, around each vertex, the corners of the
/// smallest box of `f64` values that holds it (each coordinate between the
/// largest `f64` at or below the exact one and the smallest at or above).
/// A plane with every point strictly behind has the whole polygon strictly
/// behind, exactly. `None` when a vertex is not within a few `f64` steps
/// of its rounding (or out of `f64`'s range).
pub(crate) fn enclosing_points(g: &Geom, grid: i64) -> Option<Vec<[f64; 3]>> {
    if g.exact_f64 {
        return Some(g.approx.clone());
    }
    let mut out = Vec::new();
    for (v, w) in g.verts.iter().zip(&g.approx) {
        let range = [
            bracket(w[0], &v[0], grid)?,
            bracket(w[1], &v[1], grid)?,
            bracket(w[2], &v[2], grid)?,
        ];
        for bits in 0..8 {
            let p: [f64; 3] = std::array::from_fn(|k| range[k][(bits >> k) & 1]);
            if !out.contains(&p) {
                out.push(p);
            }
        }
    }
    Some(out)
}

/// The exact side of the `f64` point `w` of the grid plane `n · X = c`
/// (`X = w · 2^grid`): positive where `n` points.
pub(crate) fn side_of_point(n: &V3, c: &BigInt, w: [f64; 3], grid: i64) -> Sign {
    let parts = w.map(decompose);
    // Everything times `2^-low`, `low` the smallest exponent (and `-grid`).
    let low = parts
        .iter()
        .filter(|(m, _)| *m != 0)
        .map(|&(_, e)| e as i64)
        .chain([-grid])
        .min()
        .expect("nonempty");
    let mut sum = -(c << (-grid - low) as usize);
    for (ni, (m, e)) in n.iter().zip(parts) {
        if m != 0 {
            sum += ni * (BigInt::from(m) << (e as i64 - low) as usize);
        }
    }
    exact::sign(&sum)
}

/// The `f64` values next to `x · 2^-grid` (an integer `x` on the grid) at
/// or below and at or above it (one value when it is exact), searched from
/// `near`, its rounding, in at most 128 steps.
pub(crate) fn bracket(near: f64, x: &BigInt, grid: i64) -> Option<[f64; 2]> {
    // The sign of `f − x · 2^-grid` for a finite `f`: the side of
    // `(f, 0, 0)` of the grid plane `X_0 = x`.
    let axis: V3 = [BigInt::from(1), BigInt::zero(), BigInt::zero()];
    let cmp = |f: f64| side_of_point(&axis, x, [f, 0.0, 0.0], grid);
    // The neighbouring `f64` in the direction `up`.
    let step = |f: f64, up: bool| {
        if f == 0.0 {
            let tiny = f64::from_bits(1);
            return if up { tiny } else { -tiny };
        }
        let b = f.to_bits();
        f64::from_bits(if (f > 0.0) == up { b + 1 } else { b - 1 })
    };
    // `lo`: the largest `f64` at or below; then `hi`, the next one unless
    // `lo` is exact.
    let mut lo = near;
    for _ in 0..128 {
        if !lo.is_finite() {
            return None;
        }
        match cmp(lo) {
            Sign::Positive => {
                lo = step(lo, false);
                continue;
            }
            Sign::Zero => return Some([lo, lo]),
            Sign::Negative => {}
        }
        let hi = step(lo, true);
        if !hi.is_finite() {
            return None;
        }
        match cmp(hi) {
            Sign::Positive => return Some([lo, hi]),
            Sign::Zero => return Some([hi, hi]),
            Sign::Negative => lo = hi,
        }
    }
    None
}

fn to_grid(d: &Dy, grid: i64) -> BigInt {
    if d.0.is_zero() {
        BigInt::zero()
    } else {
        let s = d.1 + grid;
        debug_assert!(s >= 0);
        &d.0 << s as usize
    }
}

impl Geometry {
    /// The geometry of every portal of `model`.
    pub fn new(model: &Model) -> Geometry {
        let polys: Vec<DyPolygon> = model.portals.iter().map(polygon_dyadic).collect();
        let mut low = 0i64;
        for (d, _, _) in &polys {
            for v in d {
                for c in v {
                    if let Some(e) = lsb_exp(c) {
                        low = low.min(e);
                    }
                }
            }
        }
        for p in &model.portals {
            for v in &p.polygon {
                for &c in v {
                    if let Some(e) = lsb_exp(&dy(c)) {
                        low = low.min(e);
                    }
                }
            }
        }
        let grid = -low;
        let portals: Vec<Geom> = polys
            .into_iter()
            .zip(&model.portals)
            .map(|((d, approx, exact_f64), p)| {
                let verts: Vec<V3> = d
                    .iter()
                    .map(|v| {
                        [
                            to_grid(&v[0], grid),
                            to_grid(&v[1], grid),
                            to_grid(&v[2], grid),
                        ]
                    })
                    .collect();
                make_geom(p, verts, approx, exact_f64, grid)
            })
            .collect();
        let mut steps = Vec::with_capacity(2 * portals.len());
        for (i, g) in portals.iter().enumerate() {
            let cells = model.portals[i].cells;
            for (into, n) in [(cells[1], neg3(&g.n0)), (cells[0], g.n0.clone())] {
                steps.push(if g.usable {
                    Some(Arc::new(base_step(g, i, into, n, grid)))
                } else {
                    None
                });
            }
        }
        Geometry {
            grid,
            portals,
            steps,
        }
    }

    /// The unclipped step through portal `p` into cell `into`.
    pub fn step(&self, model: &Model, p: usize, into: usize) -> Option<&Step> {
        let k = if model.portals[p].cells[1] == into {
            2 * p
        } else {
            2 * p + 1
        };
        self.steps[k].as_deref()
    }

    /// The exact Plücker vector (Π, real units, see [`real_units`]) of the
    /// line through real points `a → b`, a positive multiple.
    pub fn pi_real(&self, a: [f64; 3], b: [f64; 3]) -> [BigInt; 6] {
        let da = a.map(dy);
        let db = b.map(dy);
        let emin = da
            .iter()
            .chain(db.iter())
            .filter(|d| !d.0.is_zero())
            .map(|d| d.1)
            .min()
            .unwrap_or(0);
        let int = |d: &Dy| -> BigInt {
            if d.0.is_zero() {
                BigInt::zero()
            } else {
                &d.0 << (d.1 - emin) as usize
            }
        };
        let ai: V3 = [int(&da[0]), int(&da[1]), int(&da[2])];
        let bi: V3 = [int(&db[0]), int(&db[1]), int(&db[2])];
        let mut u = sub3(&bi, &ai);
        let mut m = cross3(&ai, &bi);
        // True u = u·2^emin, m = m·2^(2 emin); scale both by 2^(−2 emin).
        if emin <= 0 {
            u = u.map(|v| v << (-emin) as usize);
        } else {
            m = m.map(|v| v << emin as usize);
        }
        reduce2(pi_of(&u, &m))
    }
}

fn make_geom(
    p: &Portal,
    verts: Vec<V3>,
    approx: Vec<[f64; 3]>,
    exact_f64: bool,
    grid: i64,
) -> Geom {
    let zero = || [BigInt::zero(), BigInt::zero(), BigInt::zero()];
    let unusable = |verts: Vec<V3>, approx| Geom {
        verts_f: rounded(&verts),
        verts,
        approx,
        exact_f64,
        n0: zero(),
        usable: false,
    };
    if verts.len() < 3 {
        return unusable(verts, approx);
    }
    let nh = cross3(&sub3(&verts[1], &verts[0]), &sub3(&verts[2], &verts[0]));
    if nh.iter().all(|v| v.is_zero()) {
        return unusable(verts, approx);
    }
    // Exact Newell normal of the winding as given.
    let w: Vec<V3> = p
        .polygon
        .iter()
        .map(|v| v.map(|c| to_grid(&dy(c), grid)))
        .collect();
    let mut newell = zero();
    for i in 0..w.len() {
        let c = cross3(&w[i], &w[(i + 1) % w.len()]);
        for a in 0..3 {
            newell[a] += &c[a];
        }
    }
    let s = dot3(&nh, &newell);
    if s.is_zero() {
        return unusable(verts, approx);
    }
    // Only the normal's direction counts: divided by the entries' common
    // divisor, the planes' `c` and the clip rows built from them are
    // shorter (an axis-aligned portal's normal becomes a unit vector).
    let nh = primitive(nh);
    let n0 = if s.is_negative() { nh } else { neg3(&nh) };
    Geom {
        verts_f: rounded(&verts),
        verts,
        approx,
        exact_f64,
        n0,
        usable: true,
    }
}

/// Grid points rounded to `f64` (relative error below `2⁻⁵²` per
/// coordinate; infinite past the `f64` range).
fn rounded(verts: &[V3]) -> Vec<[f64; 3]> {
    verts
        .iter()
        .map(|v| std::array::from_fn(|k| scaled_f64(&v[k], 0)))
        .collect()
}

/// The exact sign of `n · w − c` for the plane of `step` and the grid point
/// `w` (`wf` its rounding, [`Geom::verts_f`]): an `f64` filter on the
/// roundings, else big integers. With every rounding within `ε = 2⁻⁵²`
/// of its value, each product is within `2.6 ε` of the exact one, and the
/// three additions add at most `1.5 ε` of `Σ |tᵢ| + |c|`: `2⁻⁴⁸ (Σ |tᵢ| +
/// |c|)` bounds the error with room. Exact zeros (a vertex in the plane)
/// and non-finite roundings take the big integers.
pub(crate) fn side_grid(step: &Step, w: &V3, wf: &[f64; 3]) -> Sign {
    filtered_side(step, wf).unwrap_or_else(|| exact::sign(&(dot3(&step.n, w) - &step.c)))
}

/// The filter of [`side_grid`]: the sign of `n · w − c` from the
/// roundings of `step`'s plane and of the grid point `w` (each within
/// `2⁻⁵²` of its value, or exact), `None` when it is too close to call.
fn filtered_side(step: &Step, wf: &[f64; 3]) -> Option<Sign> {
    let (nf, cf) = (&step.n_f, step.c_f);
    let t = [nf[0] * wf[0], nf[1] * wf[1], nf[2] * wf[2]];
    let v = t[0] + t[1] + t[2] - cf;
    let bound = (t[0].abs() + t[1].abs() + t[2].abs() + cf.abs()) * (1.0 / (1u64 << 48) as f64);
    if !bound.is_finite() {
        return None;
    }
    crate::kernel::filter::beyond(v, bound)
}

/// [`side_of_point`] for the plane of `step`: [`side_grid`]'s filter on
/// the grid point `w · 2^grid` (exact in `f64` when the scaling neither
/// overflows nor loses bits, else the big integers decide).
pub(crate) fn side_of_step(step: &Step, w: [f64; 3], grid: i64) -> Sign {
    let k = pow2(grid);
    let wf = w.map(|x| x * k);
    if wf
        .iter()
        .zip(&w)
        .all(|(&g, &x)| g.is_finite() && g / k == x)
    {
        if let Some(s) = filtered_side(step, &wf) {
            return s;
        }
    }
    side_of_point(&step.n, &step.c, w, grid)
}

/// Approximate real plane of a grid plane.
fn real_plane(n: &V3, c: &BigInt, grid: i64) -> ([f64; 3], f64) {
    let bits = n.iter().map(|v| v.bits() as i64).max().unwrap_or(0);
    let s = bits - 1;
    let nf = [
        scaled_f64(&n[0], s),
        scaled_f64(&n[1], s),
        scaled_f64(&n[2], s),
    ];
    // n·X = c with X = x 2^grid: n·x = c 2^-grid.
    let cf = scaled_f64(c, s + grid);
    (nf, cf)
}

/// A probe line through grid point `p / k` along `n`: `Π` of a positive
/// multiple.
fn probe(p: &V3, k: u32, n: &V3) -> [BigInt; 6] {
    let u: V3 = n.clone().map(|v| v * k);
    let m = cross3(p, n);
    pi_of(&u, &m)
}

/// A plane through three exact `f64` points with the sign that its front
/// side has under `orient3d(a, b, c, ·)` (filtered once per plane:
/// [`Orient3dPlane`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Plane3 {
    o: Orient3dPlane,
    front: Sign,
}

impl Plane3 {
    /// The plane through `pts` whose front side has sign `front`.
    pub fn new(pts: [[f64; 3]; 3], front: Sign) -> Plane3 {
        let [a, b, c] = pts;
        Plane3 {
            o: Orient3dPlane::new(a, b, c),
            front,
        }
    }

    /// The exact sign of the plane's function at `w`: positive in front.
    pub fn side(&self, w: [f64; 3]) -> Sign {
        match self.o.sign(w) {
            Sign::Zero => Sign::Zero,
            s if s == self.front => Sign::Positive,
            _ => Sign::Negative,
        }
    }

    /// Whether every point of `pts` lies strictly behind the plane
    /// ([`Lines::Closed`]), or on its closed back side ([`Lines::Open`]).
    /// One filtered pass first: a point certainly in front settles it.
    pub fn all_behind(&self, pts: &[[f64; 3]], lines: Lines) -> bool {
        let mut unsure = false;
        for &w in pts {
            match self.o.filtered(w) {
                Some(s) if s == self.front => return false,
                Some(_) => {}
                None => unsure = true,
            }
        }
        !unsure
            || pts.iter().all(|&w| {
                let s = self.o.sign(w);
                s != self.front && (s != Sign::Zero || lines == Lines::Open)
            })
    }
}

/// The plane of a portal crossed forward along `n` (grid), when its polygon
/// has exact `f64` vertices: front is where `n` points.
fn portal_plane(g: &Geom, n: &V3) -> Option<Plane3> {
    if !g.exact_f64 || !g.usable {
        return None;
    }
    let (a, b, c) = (&g.verts[0], &g.verts[1], &g.verts[2]);
    let nn = cross3(&sub3(b, a), &sub3(c, a));
    // orient3d(a, b, c, w) = −((b − a) × (c − a)) · (w − a).
    let front = match exact::sign(&dot3(&nn, n)) {
        Sign::Positive => Sign::Negative,
        Sign::Negative => Sign::Positive,
        Sign::Zero => return None,
    };
    Some(Plane3::new([g.approx[0], g.approx[1], g.approx[2]], front))
}

fn base_step(g: &Geom, portal: usize, into: usize, n: V3, grid: i64) -> Step {
    let m = g.verts.len();
    let mut rows: Vec<Row> = (0..m)
        .map(|i| {
            Row::of_real(primitive(jmap(&real_units(
                &pi_points(&g.verts[i], &g.verts[(i + 1) % m]),
                grid,
            ))))
        })
        .collect();
    // Orient: a forward line through the centroid of the first three
    // vertices (strictly inside the polygon) is positive on every edge.
    let gsum: V3 = [
        &g.verts[0][0] + &g.verts[1][0] + &g.verts[2][0],
        &g.verts[0][1] + &g.verts[1][1] + &g.verts[2][1],
        &g.verts[0][2] + &g.verts[1][2] + &g.verts[2][2],
    ];
    let pr = real_units(&probe(&gsum, 3, &n), grid);
    if rows[0].side(&pr) == Sign::Negative {
        rows = rows.iter().map(Row::negated).collect();
    }
    debug_assert!(rows.iter().all(|r| r.side(&pr) == Sign::Positive));
    let c = dot3(&n, &g.verts[0]);
    let (nf, cf) = real_plane(&n, &c, grid);
    let plane = portal_plane(g, &n);
    let n_f = std::array::from_fn(|k| scaled_f64(&n[k], 0));
    let c_f = scaled_f64(&c, 0);
    Step {
        portal,
        into,
        n,
        c,
        rows: rows.into_iter().map(Arc::new).collect(),
        verts: g.approx.clone(),
        edge_of: (0..m)
            .map(|i| if g.exact_f64 { Some(i) } else { None })
            .collect(),
        nf,
        cf,
        plane,
        n_f,
        c_f,
    }
}

/// The step `next` restricted to the part in front of `prev`'s plane
/// (`n_prev · X ≥ c_prev`). `None` when no line crosses `prev` and then
/// `next` forward in order: every vertex strictly behind, or both portals
/// in one plane facing opposite ways (a portal in `prev`'s plane facing
/// the same way is kept whole: a line crosses both at one point). A portal
/// touching the plane along the planes' common line `ℓ` with no vertex
/// strictly in front keeps its part on `ℓ`: lines crossing both planes at
/// one point of it cross in order (at the same point), as they do for a
/// portal with a part in front; its rows and the clip row leave exactly
/// those crossings. (Either way round the same lines pass: visibility
/// through a sequence is symmetric.) The open convention counts neither
/// (no crossing strictly after the previous one): the walk's side tests
/// drop a portal on the closed back side of an earlier plane under it, and
/// the clip row of a touching portal is zero on every line that passes.
pub(crate) fn clip_step(geom: &Geometry, prev: &Step, next: &Step) -> Option<Step> {
    match clip(geom, prev, next) {
        Clip::Hidden => None,
        Clip::Whole => Some(next.clone()),
        Clip::Part(s) => Some(*s),
    }
}

/// What [`clip_step`] makes of a step.
pub(crate) enum Clip {
    /// No line crosses the two portals in order.
    Hidden,
    /// The step as it is.
    Whole,
    /// The clipped step.
    Part(Box<Step>),
}

/// Pairs a [`ClipCache`] holds at most; past it, clips are computed again.
const CLIP_CACHE_ITEMS: usize = 1 << 22;

/// The clipped steps of pairs of directed portals met one after the other
/// (the step of one clipped by the plane of the other, [`clip`]), shared by
/// every walk and sampled line of a run: a clip depends on the pair only,
/// so it is computed once. Steps kept whole are the model's own.
pub(crate) struct ClipCache {
    /// Per previous directed portal: the next directed portal's step
    /// clipped (`None`: no line crosses the two in order).
    per: Vec<Mutex<FxHashMap<u32, Option<Arc<Step>>>>>,
    /// Pairs held, for the cap.
    items: AtomicUsize,
}

impl ClipCache {
    /// An empty cache for the directed portals of `geom`.
    pub fn new(geom: &Geometry) -> ClipCache {
        ClipCache {
            per: (0..geom.steps.len()).map(|_| Mutex::default()).collect(),
            items: AtomicUsize::new(0),
        }
    }

    /// The step of directed portal `dn` clipped by the plane of `prev`, a
    /// step (clipped or not) of directed portal `prev_d`: [`clip_step`].
    /// `None` also when `dn` has no step.
    pub fn get(&self, geom: &Geometry, prev_d: usize, prev: &Step, dn: usize) -> Option<Arc<Step>> {
        let next = geom.steps[dn].as_ref()?;
        let slot = &self.per[prev_d];
        if let Some(v) = slot.lock().expect("clip cache").get(&(dn as u32)) {
            return v.clone();
        }
        let v = match clip(geom, prev, next) {
            Clip::Hidden => None,
            Clip::Whole => Some(next.clone()),
            Clip::Part(s) => Some(Arc::new(*s)),
        };
        if self.items.load(Ordering::Relaxed) < CLIP_CACHE_ITEMS {
            let mut map = slot.lock().expect("clip cache");
            if map.insert(dn as u32, v.clone()).is_none() {
                self.items.fetch_add(1, Ordering::Relaxed);
            }
        }
        v
    }
}

/// [`clip_step`], telling apart the steps kept whole.
pub(crate) fn clip(geom: &Geometry, prev: &Step, next: &Step) -> Clip {
    let g = &geom.portals[next.portal];
    let s: Vec<Sign> = match &prev.plane {
        Some(pl) if g.exact_f64 => g.approx.iter().map(|&w| pl.side(w)).collect(),
        _ => g
            .verts
            .iter()
            .zip(&g.verts_f)
            .map(|(v, vf)| side_grid(prev, v, vf))
            .collect(),
    };
    let touching = !s.contains(&Sign::Positive);
    if touching && !s.contains(&Sign::Zero) {
        return Clip::Hidden;
    }
    if !s.contains(&Sign::Negative) {
        // In `prev`'s plane when touching.
        return if !touching || dot3(&prev.n, &next.n).is_positive() {
            Clip::Whole
        } else {
            Clip::Hidden
        };
    }
    let m = g.verts.len();
    let mut out = next.clone();
    let mut rows = Vec::new();
    let mut edge_of = Vec::new();
    for i in 0..m {
        if touching || s[i] == Sign::Positive || s[(i + 1) % m] == Sign::Positive {
            rows.push(next.rows[i].clone());
            edge_of.push(next.edge_of[i]);
        }
    }
    // The new edge on plane(prev) ∩ plane(next), positive on the front
    // side: at a vertex strictly in front, or negative at one strictly
    // behind.
    let u = cross3(&prev.n, &next.n);
    let mo: V3 = [
        &next.c * &prev.n[0] - &prev.c * &next.n[0],
        &next.c * &prev.n[1] - &prev.c * &next.n[1],
        &next.c * &prev.n[2] - &prev.c * &next.n[2],
    ];
    let mut row = Row::of_pi(&pi_of(&u, &mo), geom.grid);
    let (at, want) = match s.iter().position(|&x| x == Sign::Positive) {
        Some(i) => (i, Sign::Positive),
        None => (
            s.iter()
                .position(|&x| x == Sign::Negative)
                .expect("checked"),
            Sign::Negative,
        ),
    };
    let pr = real_units(&probe(&g.verts[at], 1, &next.n), geom.grid);
    match row.side(&pr) {
        Sign::Zero => unreachable!("a vertex off the plane is off the clip line"),
        side if side != want => row = row.negated(),
        _ => {}
    }
    rows.push(Arc::new(row));
    edge_of.push(None);
    out.rows = rows;
    out.edge_of = edge_of;
    // Approximate clipped vertices (constructions only).
    let (pn, pc) = (prev.nf, prev.cf);
    let val = |v: [f64; 3]| pn[0] * v[0] + pn[1] * v[1] + pn[2] * v[2] - pc;
    let mut verts = Vec::new();
    for i in 0..m {
        let (a, b) = (next.verts[i], next.verts[(i + 1) % m]);
        if s[i] != Sign::Negative {
            verts.push(a);
        }
        if (s[i] == Sign::Positive && s[(i + 1) % m] == Sign::Negative)
            || (s[i] == Sign::Negative && s[(i + 1) % m] == Sign::Positive)
        {
            let (fa, fb) = (val(a), val(b));
            let t = if fa != fb { fa / (fa - fb) } else { 0.5 };
            let t = t.clamp(0.0, 1.0);
            verts.push([
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ]);
        }
    }
    out.verts = verts;
    Clip::Part(Box::new(out))
}

/// Whether the line with exact Plücker vector `pi` (real units) crosses
/// `step`'s plane forward at a point of its closed polygon
/// ([`Lines::Closed`]), or for [`Lines::Open`] of the open polygon (every
/// row strictly positive; for a clipped step, strictly in front of the
/// previous portal's plane too).
pub(crate) fn passes_in(pi: &[BigInt; 6], step: &Step, lines: Lines) -> bool {
    passes_with(pi, entries(pi).as_ref(), step, lines)
}

/// [`passes_in`] with the fixed-width copy `pe` of `pi` ([`entries`]) for
/// the row signs.
fn passes_with(pi: &[BigInt; 6], pe: Option<&[Entry; 6]>, step: &Step, lines: Lines) -> bool {
    let u = direction(pi);
    if !dot3(&u, &step.n).is_positive() {
        return false;
    }
    match lines {
        Lines::Closed => step
            .rows
            .iter()
            .all(|r| r.side_with(pi, pe) != Sign::Negative),
        Lines::Open => step
            .rows
            .iter()
            .all(|r| r.side_with(pi, pe) == Sign::Positive),
    }
}

/// The `f64` Plücker vector of a line between two `f64` points, with
/// entrywise error bounds, for filtering [`passes_in`] (see
/// [`passes_filtered`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LineF {
    /// `Π(a → b)` in real coordinates, rounded.
    pi: [f64; 6],
    /// `M` with `|pi − Π| ≤ u · M` entrywise ([`crate::kernel::filter::row`]).
    mag: [f64; 6],
}

impl LineF {
    /// The filtered line `a → b`; `None` when a coordinate is not finite or
    /// so large or small (beyond `2^±400`) that products could overflow or
    /// underflow.
    pub(crate) fn of(a: [f64; 3], b: [f64; 3]) -> Option<LineF> {
        let ok = |x: f64| x == 0.0 || (x.abs() < 2f64.powi(400) && x.abs() > 2f64.powi(-400));
        if !a.iter().chain(&b).all(|&x| ok(x)) {
            return None;
        }
        let (r, m) = crate::kernel::filter::row(a, b);
        // `row` gives `J Π`; `J` is an involution.
        Some(LineF {
            pi: jmap(&r),
            mag: jmap(&m),
        })
    }
}

/// [`passes_in`] decided by the `f64` filter when it can: `Some(false)` if
/// some row is certainly negative (closed lines: the line misses the
/// polygon; open lines too), `Some(true)` if every row is certainly
/// positive, `None` otherwise. A line positive on every row crosses the
/// plane forward: the rows of a (clipped) portal are positive multiples of
/// its boundary edges' Plücker vectors, whose sum is `(0, 2A n)` (area `A`,
/// normal `n`), so the row values sum with positive weights to
/// `2A n · u` for the line's direction `u`.
///
/// Error bound: rows carry `|ã − a| ≤ u·mag` (relative error below
/// `2^-52.9`, `mag = 2|ã|`), the line `|π̃ − π| ≤ u·M`; the products' and
/// the sum's rounding add at most `7u Σ|ã π̃|`, so the error is below
/// `6u Σ mag·M`, far inside `K Σ mag·M + TINY` (`K = 2^-45`).
pub(crate) fn passes_filtered(l: &LineF, step: &Step) -> Option<bool> {
    use crate::kernel::filter::{K, TINY};
    let mut all_pos = true;
    for r in &step.rows {
        if !r.filter {
            all_pos = false;
            continue;
        }
        let mut v = 0.0;
        let mut b = 0.0;
        for j in 0..6 {
            v += r.approx[j] * l.pi[j];
            b += r.mag[j] * l.mag[j];
        }
        let bound = K * b + TINY;
        if v < -bound {
            return Some(false);
        }
        if v <= bound {
            all_pos = false;
        }
    }
    all_pos.then_some(true)
}

/// [`passes_in`] for the line through the `f64` points `line`, whose exact
/// Plücker vector (real units) is `pi`: filtered first ([`passes_filtered`]).
pub(crate) fn passes_line(
    line: [[f64; 3]; 2],
    pi: &[BigInt; 6],
    step: &Step,
    lines: Lines,
) -> bool {
    if let Some(l) = LineF::of(line[0], line[1]) {
        if let Some(d) = passes_filtered(&l, step) {
            debug_assert_eq!(d, passes_in(pi, step, lines), "filtered pass");
            return d;
        }
    }
    passes_in(pi, step, lines)
}

/// A mean point of a polygon (construction).
pub(crate) fn centroid(pts: &[[f64; 3]]) -> [f64; 3] {
    let m = pts.len().max(1) as f64;
    let mut c = [0.0; 3];
    for v in pts {
        for a in 0..3 {
            c[a] += v[a] / m;
        }
    }
    c
}

/// The exact Plücker vector of the real line `a → b` if it is a proper line
/// that passes every one of `steps` with closed polygons ([`passes_in`]);
/// `None` otherwise (also for equal or non-finite points).
#[cfg(test)]
pub(crate) fn line_through<'s>(
    geom: &Geometry,
    steps: impl IntoIterator<Item = &'s Step>,
    line: [[f64; 3]; 2],
) -> Option<[BigInt; 6]> {
    line_through_in(geom, steps, line, Lines::Closed)
}

/// The exact Plücker vector of the real line `a → b` if it is a proper line
/// that passes every one of `steps` under the convention `lines`
/// ([`passes_in`]); `None` otherwise (also for equal or non-finite
/// points). The one exact check of every candidate witness line.
pub(crate) fn line_through_in<'s>(
    geom: &Geometry,
    steps: impl IntoIterator<Item = &'s Step>,
    [a, b]: [[f64; 3]; 2],
    lines: Lines,
) -> Option<[BigInt; 6]> {
    if a == b || !a.iter().chain(&b).all(|v| v.is_finite()) {
        return None;
    }
    // The filter first: most candidates miss some portal clearly.
    let lf = LineF::of(a, b);
    let mut all: smallvec::SmallVec<[(&Step, bool); 8]> = smallvec::SmallVec::new();
    for s in steps {
        match lf.as_ref().and_then(|l| passes_filtered(l, s)) {
            Some(false) => return None,
            Some(true) => all.push((s, true)),
            None => all.push((s, false)),
        }
    }
    let pi = geom.pi_real(a, b);
    if is_point(&pi) {
        return None;
    }
    let pe = entries(&pi);
    debug_assert!(
        all.iter()
            .all(|(s, sure)| !sure || passes_with(&pi, pe.as_ref(), s, lines)),
        "filtered pass"
    );
    all.iter()
        .all(|(s, sure)| *sure || passes_with(&pi, pe.as_ref(), s, lines))
        .then_some(pi)
}

/// Whether a line's direction `u` (grid) is zero.
pub(crate) fn is_point(pi: &[BigInt; 6]) -> bool {
    direction(pi).iter().all(|v| v.is_zero())
}

/// Converts an approximate Plücker vector (Π, real units: the cone's scaled
/// coordinates) into two real points of its line near the planes of `first`
/// and `last`.
pub(crate) fn line_points(x: &[f64; 6], first: &Step, last: &Step) -> Option<[[f64; 3]; 2]> {
    let u = [-x[2], x[5], -x[4]];
    let m = [x[3], -x[1], x[0]];
    let uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    if uu.is_nan() || uu <= 0.0 || !uu.is_finite() {
        return None;
    }
    let c = [
        u[1] * m[2] - u[2] * m[1],
        u[2] * m[0] - u[0] * m[2],
        u[0] * m[1] - u[1] * m[0],
    ];
    let p = c.map(|v| v / uu);
    let at = |st: &Step| -> [f64; 3] {
        let nu = st.nf[0] * u[0] + st.nf[1] * u[1] + st.nf[2] * u[2];
        let np = st.nf[0] * p[0] + st.nf[1] * p[1] + st.nf[2] * p[2];
        let t = (st.cf - np) / nu;
        if t.is_finite() {
            [p[0] + t * u[0], p[1] + t * u[1], p[2] + t * u[2]]
        } else {
            p
        }
    };
    let a = at(first);
    let mut b = at(last);
    if a == b {
        b = [a[0] + u[0], a[1] + u[1], a[2] + u[2]];
    }
    if a.iter().chain(b.iter()).all(|v| v.is_finite()) && a != b {
        Some([a, b])
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_integer::Integer;
    use num_traits::One;

    fn content<const N: usize>(x: &[BigInt; N]) -> BigInt {
        x.iter().fold(BigInt::zero(), |g, v| g.gcd(v))
    }

    /// `primitive` divides by the entries' greatest common divisor, keeps
    /// every sign (a positive factor) and leaves zero and primitive vectors
    /// alone.
    #[test]
    fn primitive_divides_by_the_content() {
        let mut next = crate::test_stream(0x9e37_79b9_7f4a_7c15);
        for case in 0..2000 {
            let v: [BigInt; 6] = std::array::from_fn(|_| {
                let x = BigInt::from(next() % 1000) - 500;
                if case % 3 == 0 {
                    x * BigInt::from(next() >> 1) // long entries
                } else {
                    x
                }
            });
            let g = (BigInt::from(next() % 100_000 + 1) << (next() % 70) as usize)
                * BigInt::from(next() % 7 + 1);
            let scaled: [BigInt; 6] = std::array::from_fn(|i| &v[i] * &g);
            let p = primitive(scaled.clone());
            let c = content(&scaled);
            if c.is_zero() {
                assert!(p.iter().all(Zero::is_zero), "case {case}");
                continue;
            }
            assert!(content(&p).is_one(), "case {case}: not primitive");
            for i in 0..6 {
                assert_eq!(&p[i] * &c, scaled[i], "case {case}: not a division");
                assert_eq!(p[i].sign(), scaled[i].sign(), "case {case}: a sign moved");
            }
            assert_eq!(primitive(p.clone()), p, "case {case}: not idempotent");
        }
    }

    /// On both shipped maps every portal's normal and every unclipped
    /// edge row is primitive (`base_step` orients the rows afterwards and
    /// checks them on a forward line; the walk's tests check the rest).
    #[test]
    fn portal_normals_and_edge_rows_are_primitive() {
        for name in ["start.prt", "lqdm13_a3.prt"] {
            let model = crate::cells::shipped_prt(name);
            let geom = Geometry::new(&model);
            let mut rows = 0;
            for (d, st) in geom.steps.iter().enumerate() {
                let Some(st) = st else { continue };
                let g = &geom.portals[d / 2];
                assert!(content(&g.n0).is_one(), "{name}: portal {} normal", d / 2);
                for r in &st.rows {
                    assert!(content(&r.exact).is_one(), "{name}: portal {} row", d / 2);
                    rows += 1;
                }
            }
            assert!(rows > 1000, "{name}: {rows} rows");
        }
    }
}
