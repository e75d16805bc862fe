//! Cell-to-region visibility: does a source cell (or a box in it) see any
//! point of an axis-aligned box in another cell?
//!
//! # What "visible" means
//!
//! A query names a source cell `A`, a target cell `B` and a closed
//! axis-aligned box `R` (positive extent along every axis) that the user
//! places in `B`; optionally a source box `S` in `A`. Cells of a model have
//! no geometry of their own, so the boxes are not checked against their
//! cells; instead the order along the line is part of the definition. `R`
//! is *visible* from `A` when some line crosses the portals `P_1 … P_k` of a
//! chain of distinct cells from `A` to `B` in order, each forward, at points
//! of the closed polygons (the convention of `cells::exact_pvs`: grazing
//! counts, lines lying in a portal's plane do not pass it), and then meets
//! `R` at a point at or after its crossing of `P_k`. With a source box, the
//! line must also meet `S` at a point at or before its crossing of `P_1`.
//! When `A = B` the answer is visible with no portals (a convex cell sees
//! all of itself). For a box that really lies in `B`, every point of it that
//! a line meets after entering `B` qualifies, so this is the plain question
//! "does some sight line from `A` into `B` hit `R`".
//!
//! # Open sight lines ([`RegionOptions::lines`])
//!
//! With [`Lines::Open`] the line must cross the portals' *relative
//! interiors*, each forward, strictly in order (the convention of
//! `cells::exact_pvs`), and then meet the box's *interior* at points
//! strictly after its crossing of `P_k` (with a source box, meet its
//! interior strictly before the crossing of `P_1`). Those lines form an
//! open set: grazing contact (a line along a box's face or a portal's
//! edge, through a corner) does not count, and a visible answer has a
//! full-dimensional family of sight lines. It is decided by the same
//! alternatives with every inequality strict: a box face's relative
//! interior strictly in front of `H` (a line of the open set can be moved
//! to enter the box through a face's relative interior), or `P_k`'s
//! crossing point in the box's interior; a one-plane sequence has an
//! interior point iff the centroid of three feasible vertices not on one
//! line satisfies every constraint strictly. A portal with no vertex
//! strictly in front of the previous portal's plane is not passed. The
//! answers are a subset of the closed ones.
//!
//! # The decision, exact
//!
//! A forward line meets the closed box after a point `x` of the plane `H`
//! of `P_k` iff its first point in `R ∩ H⁺` (`H⁺` the closed front side)
//! is either on a face of `R` that it crosses inward (the face whose slab
//! it enters last; it crosses the face's plane there at a point of the
//! closed face, in front of `H`), or on `H` itself (the line crosses `P_k`
//! at a point of `R`). So the target adds, to the sequence, either
//!
//! * a face of `R`, oriented inward and clipped to the front of `H` with
//!   `sight::clip_step`, as one more portal, or
//! * the constraints `n_G · X ≥ c_G` of the six face planes `G` on the
//!   crossing point `X` of `P_k`'s plane, merged into `P_k`'s step: for a
//!   forward line `(u, m)` and plane `n · X = c`, `(n · u)(n_G · X − c_G) =
//!   m · (n_G × n) + u · (c n_G − c_G n)`, a linear form in Plücker
//!   coordinates (the Plücker row of the line where the planes meet).
//!
//! and the source box adds, before `P_1`, a face of `S` oriented outward
//! (the line's last point in `S` is on a face it crosses outward), with
//! `P_1` clipped to the front of that face, or the constraints of `S` merged
//! into `P_1`. Each alternative is a sequence of convex polygons decided
//! exactly by the exact walk's machinery: the parent's witness line, cheap
//! candidate lines checked exactly (`sight::passes_in`), then the
//! cone (`cone::Cone`). A sequence of one plane only (a merged
//! first portal) is decided in the plane: the candidate vertices, where two
//! constraint lines meet, are exact rational points, and the set is
//! non-empty iff one of them satisfies every constraint.
//!
//! # The walk and its bounds
//!
//! From `A`, a depth-first walk over chains of distinct cells, as in the
//! exact PVS, ends every chain at `B` (a chain cannot come back to `B`) and
//! stops at the first visible alternative. A chain is not extended once the
//! box is out of its reach: when the box lies strictly behind the plane of
//! its last portal, or strictly behind a *separating plane* of its first
//! and last portals (through an edge of one and a vertex of the other,
//! with the first on its closed back side and the last on its closed front
//! side: every point of a line through both, from its crossing of the
//! last on, is in front; decided with exact `orient3d`, for portals with
//! exact `f64` vertices). Optionally ([`RegionOptions::prune`]) the exact
//! PVS of each distinct target cell is computed first and the walk keeps
//! to it, since every cell `c` of a chain sees `B` (the suffix of the
//! line from `c`); a source outside it is hidden at once. That pass costs a
//! whole exact PVS walk per target, so it pays only for many queries per
//! target. The answers do not depend on the pruning or the number of
//! threads.
//!
//! # Witnesses
//!
//! A visible answer carries the portals crossed, how the line meets the
//! boxes (through which face, or at the portal), and two points of the
//! line, directed from the source to the box. `exact` says whether this
//! `f64` line was checked exactly against every polygon of the sequence
//! (clipped portals and faces included); otherwise the answer is visible all
//! the same and the line is a construction near such lines.

use std::fmt;
use std::sync::Arc;
use std::time::Instant;

use num_bigint::BigInt;
use num_traits::{Signed, Zero};
use rayon::prelude::*;

use super::cone::{Cone, Decision};
use super::exact_pvs::build_cone;
use super::pvs::{exact_pvs_of, Lines, Prune, PvsMethod, PvsOptions};
use super::sight::{self, centroid, clip_step, line_points, passes_in, Geometry, Row, Step, V3};
use super::{Model, Portal};
use crate::kernel::exact::{self, decompose};
use crate::kernel::predicates::orient3d;
use crate::kernel::Sign;
use crate::scene::{MAX_COORDINATE, MIN_COORDINATE};

/// A closed axis-aligned box `[min, max]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// The smallest corner.
    pub min: [f64; 3],
    /// The largest corner.
    pub max: [f64; 3],
}

impl Aabb {
    /// The box `[min, max]` (not validated; queries are).
    pub fn new(min: [f64; 3], max: [f64; 3]) -> Aabb {
        Aabb { min, max }
    }

    /// The centre (a construction; inside the box).
    pub fn center(&self) -> [f64; 3] {
        std::array::from_fn(|k| {
            let c = self.min[k] + (self.max[k] - self.min[k]) / 2.0;
            c.clamp(self.min[k], self.max[k])
        })
    }

    /// Whether a point lies in the closed box (exact comparisons).
    pub fn contains(&self, p: [f64; 3]) -> bool {
        (0..3).all(|k| self.min[k] <= p[k] && p[k] <= self.max[k])
    }

    /// The corners of face `f` (`0`: `x = min x`, `1`: `x = max x`, `2`, `3`:
    /// `y`, `4`, `5`: `z`), turning counter-clockwise seen from outside.
    pub fn face(&self, f: usize) -> [[f64; 3]; 4] {
        let a = f / 2;
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        let v = if f % 2 == 0 { self.min[a] } else { self.max[a] };
        let pt = |pb: f64, pc: f64| {
            let mut p = [0.0; 3];
            p[a] = v;
            p[b] = pb;
            p[c] = pc;
            p
        };
        let (lb, hb, lc, hc) = (self.min[b], self.max[b], self.min[c], self.max[c]);
        // Counter-clockwise about +e_a (e_b × e_c = e_a).
        let ccw = [pt(lb, lc), pt(hb, lc), pt(hb, hc), pt(lb, hc)];
        if f % 2 == 1 {
            ccw
        } else {
            [ccw[0], ccw[3], ccw[2], ccw[1]]
        }
    }
}

/// One question: does cell `from` (or the box `from_box` in it) see any
/// point of `region`, a box in cell `cell`?
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionQuery {
    /// The source cell.
    pub from: usize,
    /// A box in the source cell the line must meet first (`None`: any
    /// point of the cell).
    pub from_box: Option<Aabb>,
    /// The target cell.
    pub cell: usize,
    /// The target box, in `cell`.
    pub region: Aabb,
}

/// How a witness line meets a box.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// It crosses face `f` of the box ([`Aabb::face`] numbering): inward for
    /// the target box after the last portal, outward for the source box
    /// before the first.
    Face(usize),
    /// It meets the box where it crosses the last (for the source box: the
    /// first) portal.
    AtPortal,
    /// No portal is crossed (source and target cell are the same).
    SameCell,
}

/// The witness of a visible answer.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionWitness {
    /// The portals crossed, in order (ids in input order).
    pub portals: Vec<usize>,
    /// Two points of the line, directed from the source to the box.
    pub line: [[f64; 3]; 2],
    /// Whether this line was checked exactly (see the [module docs](self)).
    pub exact: bool,
    /// How the line meets the target box.
    pub entry: Contact,
    /// How the line meets the source box (`None` without one).
    pub exit: Option<Contact>,
}

/// The answer to one [`RegionQuery`].
#[derive(Debug, Clone, PartialEq)]
pub struct RegionAnswer {
    /// Whether some point of the box is visible.
    pub visible: bool,
    /// A witness when visible.
    pub witness: Option<RegionWitness>,
    /// The portal sequences (and box alternatives) decided.
    pub sequences: u64,
}

/// Options of [`region_visibility`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RegionOptions {
    /// Worker threads (`None`: rayon's default); answers do not depend on it.
    pub threads: Option<usize>,
    /// [`Prune::None`] (the default): walk from the source, bounded by the
    /// box only; otherwise first compute the exact PVS of every distinct
    /// target cell, pruned this way, and keep the walks inside it.
    pub prune: Prune,
    /// Which sight lines count ([`Lines::Closed`], the default, or
    /// [`Lines::Open`]: see the module documentation).
    pub lines: Lines,
}

impl Default for RegionOptions {
    fn default() -> RegionOptions {
        RegionOptions {
            threads: None,
            prune: Prune::None,
            lines: Lines::Closed,
        }
    }
}

/// The answers of a batch of queries.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionRun {
    /// One answer per query, in order.
    pub answers: Vec<RegionAnswer>,
    /// Wall-clock seconds of the pruning pass (exact PVS of the targets).
    pub bound_seconds: f64,
    /// Wall-clock seconds in all.
    pub seconds: f64,
}

/// What is wrong with a query.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionError {
    /// The query (0-based, in the order given).
    pub query: usize,
    /// What is wrong.
    pub kind: RegionErrorKind,
}

/// What is wrong with a query.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum RegionErrorKind {
    /// A cell that the model does not have.
    CellOutOfRange {
        /// `"from"` or `"cell"`.
        field: &'static str,
        /// The cell named.
        cell: usize,
        /// The model's number of cells.
        cells: usize,
    },
    /// A coordinate that is NaN or infinite.
    NonFinite {
        /// `"box"` or `"from_box"`.
        field: &'static str,
    },
    /// A nonzero coordinate of magnitude outside `[2^-200, 2^200]`.
    OutOfRange {
        /// `"box"` or `"from_box"`.
        field: &'static str,
    },
    /// More queries than the model's cell limit leaves room for (each box
    /// becomes a cell internally; reported for the first query too many).
    TooMany {
        /// The limit on queries for this model.
        limit: usize,
    },
    /// `min ≥ max` along an axis (boxes need positive extent).
    Empty {
        /// `"box"` or `"from_box"`.
        field: &'static str,
        /// The axis (0 = x).
        axis: usize,
        /// The minimum given.
        min: f64,
        /// The maximum given.
        max: f64,
    },
}

impl fmt::Display for RegionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "query {}: ", self.query)?;
        match &self.kind {
            RegionErrorKind::CellOutOfRange { field, cell, cells } => write!(
                f,
                "{field}: cell {cell} out of range (the model has {cells} cells)"
            ),
            RegionErrorKind::TooMany { limit } => {
                write!(f, "too many queries for this model (at most {limit})")
            }
            RegionErrorKind::NonFinite { field } => {
                write!(f, "{field}: coordinate is not finite")
            }
            RegionErrorKind::OutOfRange { field } => write!(
                f,
                "{field}: coordinate magnitude outside [2^-200, 2^200] (nonzero values must be in range)"
            ),
            RegionErrorKind::Empty {
                field,
                axis,
                min,
                max,
            } => {
                let name = ["x", "y", "z"][*axis];
                if min > max {
                    write!(f, "{field}: min {name} {min} > max {name} {max}")
                } else {
                    write!(
                        f,
                        "{field}: min {name} = max {name} = {min}: a box needs positive extent along every axis"
                    )
                }
            }
        }
    }
}

impl std::error::Error for RegionError {}

fn check_box(query: usize, field: &'static str, b: &Aabb) -> Result<(), RegionError> {
    let err = |kind| Err(RegionError { query, kind });
    for &x in b.min.iter().chain(b.max.iter()) {
        if !x.is_finite() {
            return err(RegionErrorKind::NonFinite { field });
        }
        if !(x == 0.0 || (MIN_COORDINATE..=MAX_COORDINATE).contains(&x.abs())) {
            return err(RegionErrorKind::OutOfRange { field });
        }
    }
    for axis in 0..3 {
        if b.min[axis] >= b.max[axis] {
            return err(RegionErrorKind::Empty {
                field,
                axis,
                min: b.min[axis],
                max: b.max[axis],
            });
        }
    }
    Ok(())
}

/// Checks every query (cells in range, boxes finite, in range, not empty).
pub fn validate(model: &Model, queries: &[RegionQuery]) -> Result<(), RegionError> {
    let limit = (super::MAX_CELLS - model.cells) / 2;
    if queries.len() > limit {
        return Err(RegionError {
            query: limit,
            kind: RegionErrorKind::TooMany { limit },
        });
    }
    for (i, q) in queries.iter().enumerate() {
        for (field, cell) in [("from", q.from), ("cell", q.cell)] {
            if cell >= model.cells {
                return Err(RegionError {
                    query: i,
                    kind: RegionErrorKind::CellOutOfRange {
                        field,
                        cell,
                        cells: model.cells,
                    },
                });
            }
        }
        check_box(i, "box", &q.region)?;
        if let Some(s) = &q.from_box {
            check_box(i, "from_box", s)?;
        }
    }
    Ok(())
}

/// Answers every query exactly (see the [module documentation](self)).
pub fn region_visibility(
    model: &Model,
    queries: &[RegionQuery],
    opts: &RegionOptions,
) -> Result<RegionRun, RegionError> {
    validate(model, queries)?;
    let start = Instant::now();
    let run = || answer_all(model, queries, opts.prune, opts.lines);
    let (answers, bound_seconds) = match opts.threads {
        Some(t) => match rayon::ThreadPoolBuilder::new()
            .num_threads(t.max(1))
            .build()
        {
            Ok(pool) => pool.install(run),
            Err(_) => run(),
        },
        None => run(),
    };
    Ok(RegionRun {
        answers,
        bound_seconds,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// The model with one extra cell per box and its six faces as portals:
/// target boxes' windings face inward (into the box cell), source boxes'
/// outward (into the source cell), so that the exact geometry orients
/// them as needed. Returns it and, per query, the first face portal of its
/// target box and of its source box.
fn augmented(model: &Model, queries: &[RegionQuery]) -> (Model, Vec<(usize, Option<usize>)>) {
    let mut portals = model.portals.clone();
    let mut cells = model.cells;
    let mut firsts = Vec::with_capacity(queries.len());
    for q in queries {
        // Target: the face turning counter-clockwise from outside has its
        // Newell normal outward; reversed, inward into cells[1] = the box.
        let t = portals.len();
        for f in 0..6 {
            let mut w = q.region.face(f).to_vec();
            w.reverse();
            portals.push(Portal::new([q.cell, cells], w));
        }
        cells += 1;
        let s = q.from_box.map(|b| {
            let s = portals.len();
            for f in 0..6 {
                portals.push(Portal::new([cells, q.from], b.face(f).to_vec()));
            }
            s
        });
        if s.is_some() {
            cells += 1;
        }
        firsts.push((t, s));
    }
    let m = Model::new(cells, portals, None).expect("validated boxes and model");
    (m, firsts)
}

fn answer_all(
    model: &Model,
    queries: &[RegionQuery],
    prune: Prune,
    lines: Lines,
) -> (Vec<RegionAnswer>, f64) {
    let t = Instant::now();
    // Bounds: the exact PVS of every distinct target cell.
    let mut allowed: Vec<Option<Arc<Vec<bool>>>> = vec![None; queries.len()];
    if prune != Prune::None {
        let mut targets: Vec<usize> = queries
            .iter()
            .filter(|q| q.from != q.cell)
            .map(|q| q.cell)
            .collect();
        targets.sort_unstable();
        targets.dedup();
        if !targets.is_empty() {
            let opts = PvsOptions {
                method: PvsMethod::Exact,
                threads: None,
                prune,
                lines,
            };
            let (p, _) = exact_pvs_of(model, &opts, &targets);
            let sets: Vec<Arc<Vec<bool>>> = p
                .visible
                .iter()
                .map(|v| {
                    let mut s = vec![false; model.cells];
                    for &c in v {
                        s[c] = true;
                    }
                    Arc::new(s)
                })
                .collect();
            for (i, q) in queries.iter().enumerate() {
                if let Ok(k) = targets.binary_search(&q.cell) {
                    allowed[i] = Some(sets[k].clone());
                }
            }
        }
    }
    let bound_seconds = t.elapsed().as_secs_f64();
    let (aug, firsts) = augmented(model, queries);
    let geom = Geometry::new(&aug);
    let ctx = Ctx {
        model,
        aug: &aug,
        geom: &geom,
        lines,
    };
    let answers = queries
        .par_iter()
        .enumerate()
        .map(|(i, q)| {
            let (t, s) = firsts[i];
            ctx.answer(q, t, s, allowed[i].as_deref().map(|v| v.as_slice()))
        })
        .collect();
    (answers, bound_seconds)
}

// ---------------------------------------------------------------------------
// Exact helpers.

fn cross(a: &V3, b: &V3) -> V3 {
    [
        &a[1] * &b[2] - &a[2] * &b[1],
        &a[2] * &b[0] - &a[0] * &b[2],
        &a[0] * &b[1] - &a[1] * &b[0],
    ]
}

/// An `f64` coordinate in grid units (exact; the grid covers every box).
fn grid_int(x: f64, grid: i64) -> BigInt {
    let (m, e) = decompose(x);
    if m == 0 {
        return BigInt::zero();
    }
    let s = e as i64 + grid;
    debug_assert!(s >= 0, "the grid covers the boxes");
    BigInt::from(m) << s as usize
}

/// A box on the grid: its inward half-spaces `n · X ≥ c` and corners.
struct GridBox {
    planes: Vec<(V3, BigInt)>,
    corners: Vec<V3>,
}

impl GridBox {
    fn new(b: &Aabb, grid: i64) -> GridBox {
        let lo = b.min.map(|x| grid_int(x, grid));
        let hi = b.max.map(|x| grid_int(x, grid));
        let mut planes = Vec::with_capacity(6);
        for a in 0..3 {
            let mut n: V3 = [BigInt::zero(), BigInt::zero(), BigInt::zero()];
            n[a] = BigInt::from(1);
            planes.push((n.clone(), lo[a].clone()));
            planes.push((n.map(|v| -v), -&hi[a]));
        }
        let corners = (0..8)
            .map(|i| {
                std::array::from_fn(|k| {
                    if i >> k & 1 == 1 {
                        hi[k].clone()
                    } else {
                        lo[k].clone()
                    }
                })
            })
            .collect();
        GridBox { planes, corners }
    }

    /// Whether the box meets the plane of `step` (for [`Lines::Open`],
    /// its interior does: corners strictly on both sides).
    fn meets_plane(&self, step: &Step, lines: Lines) -> bool {
        let s: Vec<Sign> = self
            .corners
            .iter()
            .map(|v| exact::sign(&(sight::dot3(&step.n, v) - &step.c)))
            .collect();
        match lines {
            Lines::Closed => {
                !s.iter().all(|&x| x == Sign::Positive) && !s.iter().all(|&x| x == Sign::Negative)
            }
            Lines::Open => s.contains(&Sign::Positive) && s.contains(&Sign::Negative),
        }
    }
}

/// `step` with the box's constraints on its crossing point added (the line
/// crosses the step's polygon at a point of the box, for [`Lines::Open`]
/// of its interior: the decision then takes every row strictly); `None`
/// when the plane misses the box (its interior).
fn merge(step: &Step, b: &GridBox, grid: i64, lines: Lines) -> Option<Step> {
    if !b.meets_plane(step, lines) {
        return None;
    }
    let (n, c) = (&step.n, &step.c);
    let nn = sight::dot3(n, n);
    let mut out = step.clone();
    for (ng, cg) in &b.planes {
        let a = cross(ng, n);
        if a.iter().all(Zero::is_zero) {
            // Parallel: n_G · X − c_G is constant on the plane.
            let v = sight::dot3(ng, n) * c - cg * &nn;
            if v.is_negative() || (lines == Lines::Open && v.is_zero()) {
                return None;
            }
            continue;
        }
        let bb: V3 = std::array::from_fn(|k| c * &ng[k] - cg * &n[k]);
        let row = [
            a[2].clone(),
            -&a[1],
            -&bb[0],
            a[0].clone(),
            -&bb[2],
            bb[1].clone(),
        ];
        out.rows.push(Arc::new(Row::of_row(row, grid)));
        out.edge_of.push(None);
    }
    Some(out)
}

/// Real coordinates of a grid point `x / w` (`w > 0`), approximately.
fn real_point(x: &V3, w: &BigInt, grid: i64) -> [f64; 3] {
    std::array::from_fn(|k| {
        let q: BigInt = (&x[k] << 80usize) / w;
        sight::scaled_f64(&q, 80 + grid)
    })
}

fn det3(m: &[V3; 3]) -> BigInt {
    sight::dot3(&m[0], &cross(&m[1], &m[2]))
}

/// The exact decision for a sequence of one step: the rows as affine
/// constraints on the crossing point; a point satisfying all of them, as
/// exact homogeneous grid coordinates, at a vertex of the feasible polygon,
/// for every vertex found (empty: no line). For [`Lines::Open`] one point
/// satisfying all of them strictly, or none: the centroid of three
/// feasible vertices not on one line lies inside the feasible polygon,
/// where every constraint that does not vanish on the whole plane is
/// strictly positive, and without three such vertices the polygon has no
/// interior.
fn plane_vertices(step: &Step, grid: i64, lines: Lines) -> Vec<(V3, BigInt)> {
    let n = &step.n;
    let zero = || BigInt::zero();
    // Row · Π(probe through X/w along n) = α · X + β w.
    let unit = |i: usize| -> V3 {
        let mut e: V3 = [zero(), zero(), zero()];
        e[i] = BigInt::from(1);
        e
    };
    let zero3: V3 = [zero(), zero(), zero()];
    let forms: Vec<(V3, BigInt)> = step
        .rows
        .iter()
        .map(|r| {
            let alpha: V3 = std::array::from_fn(|i| {
                // Rows are in real units ([`sight::real_units`]): the
                // probes too, scaled alike (one positive factor per row).
                let probe = sight::pi_of(&zero3, &cross(&unit(i), n));
                exact::dot(&r.exact, &sight::real_units_unreduced(&probe, grid), 6)
            });
            let probe = sight::pi_of(n, &zero3);
            let beta = exact::dot(&r.exact, &sight::real_units_unreduced(&probe, grid), 6);
            (alpha, beta)
        })
        .collect();
    let mut out = Vec::new();
    for i in 0..forms.len() {
        for j in i + 1..forms.len() {
            let m = [n.clone(), forms[i].0.clone(), forms[j].0.clone()];
            let mut d = det3(&m);
            if d.is_zero() {
                continue;
            }
            let rhs = [step.c.clone(), -&forms[i].1, -&forms[j].1];
            let mut x: V3 = std::array::from_fn(|col| {
                let mut mm = m.clone();
                for (row, r) in mm.iter_mut().zip(&rhs) {
                    row[col] = r.clone();
                }
                det3(&mm)
            });
            if d.is_negative() {
                d = -d;
                x = x.map(|v| -v);
            }
            let ok = forms
                .iter()
                .all(|(a, b)| !(sight::dot3(a, &x) + b * &d).is_negative());
            if ok {
                out.push((x, d));
            }
        }
    }
    if lines == Lines::Closed {
        return out;
    }
    let strict = |(x, d): &(V3, BigInt)| {
        forms
            .iter()
            .all(|(a, b)| (sight::dot3(a, x) + b * d).is_positive())
    };
    // Differences `p_j − p_0` scaled by `d_0 d_j > 0`.
    let diff = |j: usize| -> V3 {
        let ((x0, d0), (xj, dj)) = (&out[0], &out[j]);
        std::array::from_fn(|k| &xj[k] * d0 - &x0[k] * dj)
    };
    for j in 1..out.len() {
        let u = diff(j);
        for k in j + 1..out.len() {
            if cross(&u, &diff(k)).iter().all(Zero::is_zero) {
                continue;
            }
            let (x0, d0) = &out[0];
            let (xj, dj) = &out[j];
            let (xk, dk) = &out[k];
            let x: V3 =
                std::array::from_fn(|c| &x0[c] * dj * dk + &xj[c] * d0 * dk + &xk[c] * d0 * dj);
            let p = (x, BigInt::from(3) * d0 * dj * dk);
            return if strict(&p) { vec![p] } else { Vec::new() };
        }
    }
    Vec::new()
}

/// Whether every line through the closed polygons `first` then `cur` (in
/// that order) is, from its crossing of `cur` on, strictly away from the
/// box with corners `corners`: a plane through an edge of one polygon and a
/// vertex of the other with `first` on its closed back side and `cur` on
/// its closed front side has every later point of such a line in front
/// (`g(p + μ (p − s)) = g(p) + μ (g(p) − g(s)) ≥ 0`), so the box is out of
/// reach when all its corners lie strictly behind. Exact (`orient3d` on
/// exact `f64` vertices).
fn separated(first: &[[f64; 3]], cur: &[[f64; 3]], corners: &[[f64; 3]]) -> bool {
    let side_of = |pts: &[[f64; 3]], a, b, c| -> Option<Sign> {
        // The common non-zero sign of the points (Zero if all are on the
        // plane), or None when they are on both sides.
        let mut s = Sign::Zero;
        for &x in pts {
            match (orient3d(a, b, c, x), s) {
                (Sign::Zero, _) => {}
                (t, Sign::Zero) => s = t,
                (t, u) if t != u => return None,
                _ => {}
            }
        }
        Some(s)
    };
    for (src, dst) in [(first, cur), (cur, first)] {
        let m = src.len();
        for i in 0..m {
            let (a, b) = (src[i], src[(i + 1) % m]);
            for &c in dst {
                let (Some(fs), Some(cs)) = (side_of(first, a, b, c), side_of(cur, a, b, c)) else {
                    continue;
                };
                // `first` on the closed back side, `cur` on the closed front.
                let front = match (fs, cs) {
                    (Sign::Zero, Sign::Zero) => continue,
                    (f, c) if f == c => continue,
                    (_, Sign::Zero) if fs == Sign::Positive => Sign::Negative,
                    (_, Sign::Zero) => Sign::Positive,
                    (_, c) => c,
                };
                if corners.iter().all(|&x| {
                    let t = orient3d(a, b, c, x);
                    t != Sign::Zero && t != front
                }) {
                    return true;
                }
            }
        }
    }
    false
}

// ---------------------------------------------------------------------------
// The walk.

type Found = ([[f64; 3]; 2], [BigInt; 6], bool);

/// One step of a start: the step, its model portal, how it meets the source box.
type StartStep = (Step, Option<usize>, Option<Contact>);

struct Level {
    step: Step,
    /// The model portal, `None` for a box face.
    portal: Option<usize>,
    line: [[f64; 3]; 2],
    pi: [BigInt; 6],
    exact: bool,
    cone: Option<Cone>,
}

struct Ctx<'a> {
    model: &'a Model,
    aug: &'a Model,
    geom: &'a Geometry,
    lines: Lines,
}

/// A query's boxes on the grid and their face steps.
struct Prepared {
    target: GridBox,
    /// The target box's corners in real coordinates (exact).
    corners: Vec<[f64; 3]>,
    target_faces: Vec<Option<Step>>,
    source: Option<(GridBox, Vec<Option<Step>>)>,
}

impl Ctx<'_> {
    fn check_all(&self, levels: &[Level], step: &Step, line: [[f64; 3]; 2]) -> Option<[BigInt; 6]> {
        sight::line_through_in(
            self.geom,
            levels.iter().map(|l| &l.step).chain([step]),
            line,
            self.lines,
        )
    }

    /// A sequence of the single step `step`.
    fn single(&self, step: &Step) -> Option<Found> {
        let verts = plane_vertices(step, self.geom.grid, self.lines);
        if verts.is_empty() {
            return None;
        }
        let pts: Vec<[f64; 3]> = verts
            .iter()
            .map(|(x, w)| real_point(x, w, self.geom.grid))
            .collect();
        let n = step.nf;
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let scale = step
            .verts
            .iter()
            .flat_map(|v| v.iter())
            .fold(1.0f64, |m, &x| m.max(x.abs()));
        let s = scale / len;
        let along = |c: [f64; 3]| {
            [
                [c[0] - n[0] * s, c[1] - n[1] * s, c[2] - n[2] * s],
                [c[0] + n[0] * s, c[1] + n[1] * s, c[2] + n[2] * s],
            ]
        };
        let mean = centroid(&pts);
        let mut fallback = None;
        for c in std::iter::once(mean).chain(pts.iter().copied()) {
            let line = along(c);
            fallback.get_or_insert(line);
            if let Some(pi) = self.check_all(&[], step, line) {
                return Some((line, pi, true));
            }
        }
        let line = fallback.expect("a vertex");
        Some((line, self.geom.pi_real(line[0], line[1]), false))
    }

    /// Decides `levels` followed by `step` (as in the exact walk).
    fn extend(&self, levels: &mut [Level], step: &Step) -> Option<Found> {
        if levels.is_empty() {
            return self.single(step);
        }
        let last = levels.last().expect("non-empty");
        if last.exact && passes_in(&last.pi, step, self.lines) {
            return Some((last.line, last.pi.clone(), true));
        }
        let c_new = centroid(&step.verts);
        let first = &levels[0].step;
        for a in [centroid(&first.verts), last.line[0]] {
            let line = [a, c_new];
            if let Some(pi) = self.check_all(levels, step, line) {
                return Some((line, pi, true));
            }
        }
        let n = levels.len();
        if levels[n - 1].cone.is_none() && n >= 2 {
            let steps: Vec<&Step> = levels.iter().map(|l| &l.step).collect();
            levels[n - 1].cone = build_cone(&steps, self.geom.grid);
        }
        let cone = match levels[n - 1].cone.as_ref() {
            Some(parent) if !parent.has_lineality() => parent.extended(&step.rows, n as u16),
            _ => {
                let mut steps: Vec<&Step> = levels.iter().map(|l| &l.step).collect();
                steps.push(step);
                build_cone(&steps, self.geom.grid)?
            }
        };
        match cone.decide(self.lines) {
            Decision::Hidden => None,
            Decision::Visible(points, _) => {
                let first = &levels[0].step;
                let mut fallback = None;
                for x in &points {
                    if let Some(line) = line_points(x, first, step) {
                        if let Some(pi) = self.check_all(levels, step, line) {
                            return Some((line, pi, true));
                        }
                        fallback.get_or_insert(line);
                    }
                }
                let line = fallback.unwrap_or([centroid(&first.verts), c_new]);
                let pi = self.geom.pi_real(line[0], line[1]);
                Some((line, pi, false))
            }
        }
    }

    /// Pushes `step` onto `levels` if a line passes; whether it did.
    fn push(&self, levels: &mut Vec<Level>, step: Step, portal: Option<usize>) -> bool {
        match self.extend(levels, &step) {
            Some((line, pi, exact)) => {
                levels.push(Level {
                    step,
                    portal,
                    line,
                    pi,
                    exact,
                    cone: None,
                });
                true
            }
            None => false,
        }
    }

    /// Whether no line through `levels` can meet the target box after the
    /// last level: the box lies strictly behind the last portal's plane,
    /// or beyond a separating plane of the first and last model portals
    /// ([`separated`], when both have exact `f64` vertices).
    fn excluded(&self, levels: &[Level], prep: &Prepared) -> bool {
        let last = &levels.last().expect("a level").step;
        if prep
            .target
            .corners
            .iter()
            .all(|v| (sight::dot3(&last.n, v) - &last.c).is_negative())
        {
            return true;
        }
        let Some(first) = levels.iter().find_map(|l| l.portal) else {
            return false;
        };
        if first == last.portal {
            return false;
        }
        let (g0, g1) = (&self.geom.portals[first], &self.geom.portals[last.portal]);
        g0.exact_f64 && g1.exact_f64 && separated(&g0.approx, &g1.approx, &prep.corners)
    }

    fn prepare(&self, t: usize, s: Option<usize>, q: &RegionQuery) -> Prepared {
        let grid = self.geom.grid;
        let faces = |first: usize, into: usize| -> Vec<Option<Step>> {
            (0..6)
                .map(|f| self.geom.step(self.aug, first + f, into).cloned())
                .collect()
        };
        let box_cell = self.aug.portals[t].cells[1];
        Prepared {
            target: GridBox::new(&q.region, grid),
            corners: (0..8)
                .map(|i| {
                    std::array::from_fn(|k| {
                        if i >> k & 1 == 1 {
                            q.region.max[k]
                        } else {
                            q.region.min[k]
                        }
                    })
                })
                .collect(),
            target_faces: faces(t, box_cell),
            source: s.map(|s| {
                (
                    GridBox::new(q.from_box.as_ref().expect("source box"), grid),
                    faces(s, q.from),
                )
            }),
        }
    }

    fn answer(
        &self,
        q: &RegionQuery,
        t: usize,
        s: Option<usize>,
        allowed: Option<&[bool]>,
    ) -> RegionAnswer {
        if q.from == q.cell {
            let a = q.from_box.map_or(q.region.center(), |b| b.center());
            let mut b = q.region.center();
            if a == b {
                b[0] = q.region.max[0];
            }
            return RegionAnswer {
                visible: true,
                witness: Some(RegionWitness {
                    portals: Vec::new(),
                    line: [a, b],
                    exact: q.from_box.is_none_or(|fb| fb.contains(a)) && q.region.contains(b),
                    entry: Contact::SameCell,
                    exit: q.from_box.map(|_| Contact::SameCell),
                }),
                sequences: 0,
            };
        }
        if allowed.is_some_and(|al| !al[q.from]) {
            return RegionAnswer {
                visible: false,
                witness: None,
                sequences: 0,
            };
        }
        let prep = self.prepare(t, s, q);
        let mut count = 0u64;
        let mut on_path = vec![false; self.model.cells];
        on_path[q.from] = true;
        for &(p0, c1) in self.model.neighbors(q.from) {
            if allowed.is_some_and(|al| !al[c1]) {
                continue;
            }
            let Some(base) = self.geom.step(self.aug, p0, c1) else {
                continue;
            };
            // The starts: the portal, or a source box face then the
            // portal clipped to its front, or the portal met inside the box.
            let mut starts: Vec<Vec<StartStep>> = Vec::new();
            match &prep.source {
                None => starts.push(vec![(base.clone(), Some(p0), None)]),
                Some((gb, faces)) => {
                    for (f, face) in faces.iter().enumerate() {
                        let Some(face) = face else { continue };
                        if let Some(clipped) = clip_step(self.geom, face, base) {
                            starts.push(vec![
                                (face.clone(), None, Some(Contact::Face(f))),
                                (clipped, Some(p0), None),
                            ]);
                        }
                    }
                    if let Some(m) = merge(base, gb, self.geom.grid, self.lines) {
                        starts.push(vec![(m, Some(p0), Some(Contact::AtPortal))]);
                    }
                }
            }
            for start in starts {
                let exit = start.iter().find_map(|x| x.2);
                let mut levels: Vec<Level> = Vec::new();
                let mut ok = true;
                for (step, portal, _) in start {
                    count += 1;
                    if !self.push(&mut levels, step, portal) {
                        ok = false;
                        break;
                    }
                }
                if !ok || self.excluded(&levels, &prep) {
                    continue;
                }
                if let Some(w) = self.walk(&mut levels, q, &prep, allowed, &mut on_path, &mut count)
                {
                    return RegionAnswer {
                        visible: true,
                        witness: Some(RegionWitness { exit, ..w }),
                        sequences: count,
                    };
                }
            }
        }
        RegionAnswer {
            visible: false,
            witness: None,
            sequences: count,
        }
    }

    /// The depth-first walk below the start `levels` (whose last step
    /// enters a neighbour of the source); the first witness found.
    fn walk(
        &self,
        levels: &mut Vec<Level>,
        q: &RegionQuery,
        prep: &Prepared,
        allowed: Option<&[bool]>,
        on_path: &mut [bool],
        count: &mut u64,
    ) -> Option<RegionWitness> {
        let base_len = levels.len();
        let first_cell = levels.last().expect("start").step.into;
        if first_cell == q.cell {
            return self.finish(levels, prep, count);
        }
        on_path[first_cell] = true;
        // cursor[i]: the next neighbour to try from levels[base_len - 1 + i].
        let mut cursor: Vec<usize> = vec![0];
        let mut found = None;
        while let Some(top) = cursor.last_mut() {
            let cur = levels.last().expect("level").step.into;
            let nb = self.model.neighbors(cur);
            if *top == nb.len() {
                cursor.pop();
                if cursor.is_empty() {
                    break;
                }
                let l = levels.pop().expect("level");
                on_path[l.step.into] = false;
                continue;
            }
            let (p, next) = nb[*top];
            *top += 1;
            if on_path[next] || allowed.is_some_and(|al| !al[next]) {
                continue;
            }
            let Some(base) = self.geom.step(self.aug, p, next) else {
                continue;
            };
            let prev = &levels.last().expect("level").step;
            // Open lines cross each portal strictly after the previous
            // one, so some of it must lie strictly in front of that
            // plane (a portal in the plane is kept whole by the clip).
            if self.lines == Lines::Open
                && !self.geom.portals[p]
                    .verts
                    .iter()
                    .any(|v| (sight::dot3(&prev.n, v) - &prev.c).is_positive())
            {
                continue;
            }
            let Some(step) = clip_step(self.geom, prev, base) else {
                continue;
            };
            *count += 1;
            if !self.push(levels, step, Some(p)) {
                continue;
            }
            if self.excluded(levels, prep) {
                levels.pop();
                continue;
            }
            if next == q.cell {
                found = self.finish(levels, prep, count);
                levels.pop();
                if found.is_some() {
                    break;
                }
                continue;
            }
            on_path[next] = true;
            cursor.push(0);
        }
        for l in &levels[base_len - 1..] {
            on_path[l.step.into] = false;
        }
        on_path[q.from] = true;
        found
    }

    /// The alternatives for the target box after `levels` (ending in the
    /// target cell).
    fn finish(
        &self,
        levels: &mut [Level],
        prep: &Prepared,
        count: &mut u64,
    ) -> Option<RegionWitness> {
        let portals =
            |levels: &[Level]| -> Vec<usize> { levels.iter().filter_map(|l| l.portal).collect() };
        let n = levels.len();
        let last_verts = &self.geom.portals[levels[n - 1].step.portal].verts;
        for (f, face) in prep.target_faces.iter().enumerate() {
            let Some(face) = face else { continue };
            // The line is on the closed outer side of the face's plane
            // until it crosses it, so where it crosses the last portal
            // too: skip faces with the whole portal strictly inside.
            let (ng, cg) = &prep.target.planes[f];
            if last_verts
                .iter()
                .all(|v| (sight::dot3(ng, v) - cg).is_positive())
            {
                continue;
            }
            let Some(clipped) = clip_step(self.geom, &levels[n - 1].step, face) else {
                continue;
            };
            *count += 1;
            if let Some((line, _, exact)) = self.extend(levels, &clipped) {
                return Some(RegionWitness {
                    portals: portals(levels),
                    line,
                    exact,
                    entry: Contact::Face(f),
                    exit: None,
                });
            }
        }
        let merged = merge(
            &levels[n - 1].step,
            &prep.target,
            self.geom.grid,
            self.lines,
        )?;
        *count += 1;
        let (line, _, exact) = self.extend(&mut levels[..n - 1], &merged)?;
        Some(RegionWitness {
            portals: portals(levels),
            line,
            exact,
            entry: Contact::AtPortal,
            exit: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_turn_counter_clockwise_from_outside() {
        let b = Aabb::new([0.0, 1.0, 2.0], [3.0, 5.0, 7.0]);
        for f in 0..6 {
            let w = b.face(f);
            let n = super::super::newell_normal(&w);
            let a = f / 2;
            let out = if f % 2 == 1 { 1.0 } else { -1.0 };
            assert!(n[a] * out > 0.0, "face {f}: {n:?}");
            assert_eq!(n[(a + 1) % 3], 0.0);
            assert_eq!(n[(a + 2) % 3], 0.0);
        }
    }
}
