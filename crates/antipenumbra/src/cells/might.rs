//! The cheap bound `might(S)`: Quake vis's base pass, decided exactly.
//!
//! For a directed portal `S` (from cell `a` into cell `b`), `might(S)` is the
//! set of cells a flood from `b` reaches through directed portals `T` that
//! are *in front* of `S`; it holds every cell that a sight line through `S`
//! can reach ([`super::pvs`]: the crate's convention, with closed portals).
//!
//! # In front
//!
//! Portals stand for the polygons of the exact PVS ([`super::sight`]): a
//! [`convex`](super::Portal::convex) winding itself, any other winding its *ideal polygon*
//! (its 2-D hull along the dominant axis, projected onto the fitted plane;
//! [`super::clip`]). A sight line crosses every portal of its chain
//! forward, at a point of the closed polygon, at non-decreasing parameters
//! `t_S ≤ t_1 ≤ … ≤ t_k`. For a later portal `T = P_i`:
//!
//! * if `t_i > t_S`, the line's point on `T` lies strictly in front of `S`'s
//!   plane (the line crosses that plane forward at `t_S`), and its point on
//!   `S` strictly behind `T`'s plane: **`T` has a point strictly in front of
//!   `S` and `S` a point strictly behind `T`** (Quake's `portalfront` test,
//!   here without an epsilon);
//! * if `t_i = t_S`, every crossing up to `P_i` is the same point of `S`:
//!   `T` **touches** `S`. These portals form a prefix of the chain.
//!
//! So the flood has two phases: from `b`, first through portals touching `S`
//! (their boxes, which surely hold the polygons, meet `S`'s box; a portal
//! coplanar with `S` and facing the other way is excluded, since no line
//! crosses both forward at one point), then, from any cell reached, only
//! through portals in front of `S`. A chain never enters `a` again, so the
//! flood does not either. The flood does not depend on how a cell was
//! reached within a phase, so each cell is visited once per phase.
//!
//! # Exactness
//!
//! Points are tested against planes without any tolerance:
//!
//! * both portals exactly planar and convex: the exact sign of `orient3d`
//!   on the `f64` points (the plane is the one through three vertices of
//!   `S` in winding order, whose normal is a positive multiple of the
//!   winding's Newell normal);
//! * otherwise (a fitted plane, or the vertices of an ideal polygon, which
//!   are not `f64` points): midpoint-radius intervals
//!   ([`crate::kernel::filter::Ball`]); an interval that holds zero counts
//!   as both sides, which can only keep more.
//!
//! The front side of a portal entered into `cells[1]` is the side its
//! winding's Newell normal points to (the exact walk's orientation). For a
//! fitted plane it is decided with intervals; when that fails, or for
//! windings with no plane (all points collinear), both sides count as
//! front.

use rayon::prelude::*;

use super::clip::{fitted_plane, Winding};
use super::{hull_2d, Model};
use crate::kernel::filter::Ball;
use crate::kernel::predicates::{orient2d, orient3d, Sign};

/// The plane of a portal's polygon, as a function `g` whose sign sides
/// points.
#[derive(Debug, Clone)]
enum PlaneOf {
    /// `g(x) = N · (x − a)`, `N = (b − a) × (c − a)`, for three vertices
    /// `a, b, c` of an exactly planar convex winding in winding order.
    /// `axis_sign[k]` is the exact sign of `N_k`; `aligned` the axis `k`
    /// when `N` is parallel to it (the plane is `x_k = a_k`).
    Points {
        a: [f64; 3],
        b: [f64; 3],
        c: [f64; 3],
        n: [Ball; 3],
        axis_sign: [Sign; 3],
        aligned: Option<usize>,
    },
    /// The fitted plane `g(x) = x_k − β x_(k+1) − γ x_(k+2) − α`.
    Fitted {
        k: usize,
        alpha: f64,
        beta: f64,
        gamma: f64,
    },
    /// No plane: every point may lie on either side.
    Unknown,
}

/// The points whose convex hull is a portal's polygon.
#[derive(Debug, Clone)]
enum Points {
    /// Exact `f64` points (a convex winding).
    Exact(Vec<[f64; 3]>),
    /// Intervals around the vertices of an ideal polygon.
    Balls(Vec<[Ball; 3]>),
}

/// What [`fronts`] needs of one portal.
#[derive(Debug, Clone)]
pub(crate) struct PortalFront {
    plane: PlaneOf,
    /// `+1`/`−1`: the front of the portal entered into `cells[1]` is where
    /// `g > 0` / `g < 0`; `0`: unknown (both sides count).
    front: i8,
    points: Points,
    /// A box surely holding the polygon.
    bbox: [[f64; 3]; 2],
}

/// Which sides of a plane a point set may have points strictly on.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Sides {
    /// Possibly a point with `g > 0`.
    pub pos: bool,
    /// Possibly a point with `g < 0`.
    pub neg: bool,
}

impl Sides {
    const BOTH: Sides = Sides {
        pos: true,
        neg: true,
    };

    fn add(&mut self, s: Option<Sign>) {
        match s {
            Some(Sign::Positive) => self.pos = true,
            Some(Sign::Negative) => self.neg = true,
            Some(Sign::Zero) => {}
            None => *self = Sides::BOTH,
        }
    }

    /// Whether a point may lie strictly on the side `s` (`±1`; `0`: either).
    fn strictly(self, s: i8) -> bool {
        match s {
            1 => self.pos,
            -1 => self.neg,
            _ => self.pos || self.neg,
        }
    }
}

fn flip(s: Sign) -> Sign {
    match s {
        Sign::Positive => Sign::Negative,
        Sign::Negative => Sign::Positive,
        Sign::Zero => Sign::Zero,
    }
}

fn ball(x: f64) -> Ball {
    Ball::exact(x)
}

fn ball_dot(n: &[Ball; 3], x: [Ball; 3]) -> Ball {
    n[0].times(x[0])
        .plus(n[1].times(x[1]))
        .plus(n[2].times(x[2]))
}

impl PortalFront {
    /// The plane, orientation, points and box of portal `p` of `model`.
    pub fn of(model: &Model, p: usize) -> PortalFront {
        let portal = &model.portals[p];
        let poly = &portal.polygon;
        let bbox = Winding::of_portal(portal).bbox();
        if portal.convex {
            let plane = points_plane(poly);
            let front = if matches!(plane, PlaneOf::Unknown) {
                0
            } else {
                1
            };
            return PortalFront {
                plane,
                front,
                points: Points::Exact(poly.clone()),
                bbox,
            };
        }
        let (k, alpha, beta, gamma) = fitted_plane(poly);
        let (j, l) = ((k + 1) % 3, (k + 2) % 3);
        let hull = hull_2d(poly, k);
        let pts: Vec<[Ball; 3]> = hull
            .iter()
            .map(|&i| {
                let v = poly[i];
                let mut q = [ball(v[0]), ball(v[1]), ball(v[2])];
                q[k] = ball(alpha)
                    .plus(ball(beta).times(ball(v[j])))
                    .plus(ball(gamma).times(ball(v[l])));
                q
            })
            .collect();
        // The exact walk passes no line through a polygon of fewer than 3
        // vertices; keep it anyway (both sides), which only keeps more.
        if hull.len() < 3 {
            return PortalFront {
                plane: PlaneOf::Unknown,
                front: 0,
                points: Points::Balls(pts),
                bbox,
            };
        }
        // The front: the sign of N_fit · Newell(winding), N_fit = e_k − β e_j − γ e_l.
        let mut newell = [ball(0.0); 3];
        let m = poly.len();
        for i in 0..m {
            let (u, w) = (poly[i], poly[(i + 1) % m]);
            for (a, (y, z)) in [(0usize, (1usize, 2usize)), (1, (2, 0)), (2, (0, 1))] {
                let t = ball(u[y])
                    .minus(ball(w[y]))
                    .times(ball(u[z]).plus(ball(w[z])));
                newell[a] = newell[a].plus(t);
            }
        }
        let mut nfit = [ball(0.0); 3];
        nfit[k] = ball(1.0);
        nfit[j] = ball(-beta);
        nfit[l] = ball(-gamma);
        let front = match ball_dot(&nfit, newell).sign() {
            Some(Sign::Positive) => 1,
            Some(Sign::Negative) => -1,
            _ => 0,
        };
        PortalFront {
            plane: PlaneOf::Fitted {
                k,
                alpha,
                beta,
                gamma,
            },
            front,
            points: Points::Balls(pts),
            bbox,
        }
    }

    /// The front side (`±1` for `g`'s sign, `0` unknown) of this portal
    /// entered into `cells[1]` (`into_second`) or `cells[0]`.
    fn side(&self, into_second: bool) -> i8 {
        if into_second {
            self.front
        } else {
            -self.front
        }
    }

    /// The sign of `g` at an exact point (`None`: unknown).
    fn sign_at(&self, x: [f64; 3]) -> Option<Sign> {
        match &self.plane {
            PlaneOf::Points {
                a,
                b,
                c,
                axis_sign,
                aligned,
                ..
            } => {
                if let Some(k) = *aligned {
                    // g(x) = N_k (x_k − a_k): a comparison.
                    let s = Sign::of(x[k] - a[k]);
                    return Some(if axis_sign[k] == Sign::Negative {
                        flip(s)
                    } else {
                        s
                    });
                }
                // The interval first; `orient3d` (adaptive, exact) when it
                // holds zero.
                if let Some(s) = self.ball_at([ball(x[0]), ball(x[1]), ball(x[2])]) {
                    if s != Sign::Zero {
                        return Some(s);
                    }
                }
                Some(flip(orient3d(*a, *b, *c, x)))
            }
            PlaneOf::Fitted { .. } => self.ball_at([ball(x[0]), ball(x[1]), ball(x[2])]),
            PlaneOf::Unknown => None,
        }
    }

    /// The sign of `g` at an interval point (`None`: unknown).
    fn ball_at(&self, x: [Ball; 3]) -> Option<Sign> {
        match &self.plane {
            PlaneOf::Points { a, n, .. } => ball_dot(
                n,
                [
                    x[0].minus(ball(a[0])),
                    x[1].minus(ball(a[1])),
                    x[2].minus(ball(a[2])),
                ],
            )
            .sign(),
            PlaneOf::Fitted {
                k,
                alpha,
                beta,
                gamma,
            } => {
                let (j, l) = ((k + 1) % 3, (k + 2) % 3);
                x[*k]
                    .minus(ball(*beta).times(x[j]))
                    .minus(ball(*gamma).times(x[l]))
                    .minus(ball(*alpha))
                    .sign()
            }
            PlaneOf::Unknown => None,
        }
    }

    /// The sides of this portal's plane that `other`'s polygon may have
    /// points strictly on.
    pub fn sides_of(&self, other: &PortalFront) -> Sides {
        if matches!(self.plane, PlaneOf::Unknown) {
            return Sides::BOTH;
        }
        let mut s = Sides::default();
        match &other.points {
            Points::Exact(pts) => {
                for &x in pts {
                    s.add(self.sign_at(x));
                    if s == Sides::BOTH {
                        break;
                    }
                }
            }
            Points::Balls(pts) => {
                for &x in pts {
                    s.add(self.ball_at(x));
                    if s == Sides::BOTH {
                        break;
                    }
                }
            }
        }
        s
    }

    /// Whether the boxes of the two polygons meet (closed).
    fn boxes_meet(&self, other: &PortalFront) -> bool {
        (0..3).all(|k| self.bbox[0][k] <= other.bbox[1][k] && other.bbox[0][k] <= self.bbox[1][k])
    }
}

/// The plane through three vertices of an exactly planar convex winding, in
/// winding order, chosen for the largest `f64` normal.
fn points_plane(poly: &[[f64; 3]]) -> PlaneOf {
    let m = poly.len();
    let approx = |i: usize, j: usize, k: usize| {
        let (a, b, c) = (poly[i], poly[j], poly[k]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        (u[1] * v[2] - u[2] * v[1]).abs()
            + (u[2] * v[0] - u[0] * v[2]).abs()
            + (u[0] * v[1] - u[1] * v[0]).abs()
    };
    // Candidate triples: all of them for small windings, fans otherwise.
    let mut best: Option<(f64, usize, usize, usize)> = None;
    let firsts: Vec<usize> = if m <= 12 { (0..m).collect() } else { vec![0] };
    for &i in &firsts {
        for j in i + 1..m {
            for k in j + 1..m {
                let s = approx(i, j, k);
                if s.is_finite() && best.is_none_or(|b| s > b.0) {
                    best = Some((s, i, j, k));
                }
            }
        }
    }
    let proj = |v: [f64; 3], k: usize| [v[(k + 1) % 3], v[(k + 2) % 3]];
    let signs = |i: usize, j: usize, k: usize| -> [Sign; 3] {
        std::array::from_fn(|ax| orient2d(proj(poly[i], ax), proj(poly[j], ax), proj(poly[k], ax)))
    };
    let mut chosen = None;
    if let Some((_, i, j, k)) = best {
        let s = signs(i, j, k);
        if s.iter().any(|&x| x != Sign::Zero) {
            chosen = Some((i, j, k, s));
        }
    }
    if chosen.is_none() {
        // A sliver whose best f64 triple is exactly collinear: any other.
        'outer: for i in 0..m {
            for j in i + 1..m {
                for k in j + 1..m {
                    let s = signs(i, j, k);
                    if s.iter().any(|&x| x != Sign::Zero) {
                        chosen = Some((i, j, k, s));
                        break 'outer;
                    }
                }
            }
        }
    }
    let Some((i, j, k, axis_sign)) = chosen else {
        return PlaneOf::Unknown;
    };
    let (a, b, c) = (poly[i], poly[j], poly[k]);
    let u: [Ball; 3] = std::array::from_fn(|t| ball(b[t]).minus(ball(a[t])));
    let v: [Ball; 3] = std::array::from_fn(|t| ball(c[t]).minus(ball(a[t])));
    let n = [
        u[1].times(v[2]).minus(u[2].times(v[1])),
        u[2].times(v[0]).minus(u[0].times(v[2])),
        u[0].times(v[1]).minus(u[1].times(v[0])),
    ];
    let zeros: Vec<usize> = (0..3).filter(|&t| axis_sign[t] == Sign::Zero).collect();
    let aligned = (zeros.len() == 2).then(|| 3 - zeros[0] - zeros[1]);
    PlaneOf::Points {
        a,
        b,
        c,
        n,
        axis_sign,
        aligned,
    }
}

/// The per-portal data of a model.
pub(crate) fn fronts(model: &Model) -> Vec<PortalFront> {
    (0..model.portals.len())
        .into_par_iter()
        .map(|p| PortalFront::of(model, p))
        .collect()
}

/// Per-source scratch space, reused across sources.
pub(crate) struct Scratch {
    /// For every portal `q`: the sides of `S`'s plane that `q` has points
    /// on, and of `q`'s plane that `S` has points on (cached per source
    /// portal, valid when `stamp[q]` is the current stamp).
    sides: Vec<(Sides, Option<Sides>)>,
    stamp: Vec<u32>,
    current: u32,
    /// Cells visited in phase 0 and 1 (by stamp).
    seen0: Vec<u32>,
    seen1: Vec<u32>,
    visit: u32,
    queue: Vec<(usize, bool)>,
}

impl Scratch {
    pub fn new(model: &Model) -> Scratch {
        Scratch {
            sides: vec![(Sides::default(), None); model.portals.len()],
            stamp: vec![0; model.portals.len()],
            current: 0,
            seen0: vec![0; model.cells],
            seen1: vec![0; model.cells],
            visit: 0,
            queue: Vec::new(),
        }
    }

    /// Starts a new source portal (invalidates the cached sides).
    fn next_source(&mut self) {
        self.current = self.current.wrapping_add(1);
        if self.current == 0 {
            self.stamp.fill(0);
            self.current = 1;
        }
    }
}

/// `might` of both directions of portal `p`: `(into cells[1], into
/// cells[0])`, each sorted with its far cell, and the number of portals the
/// two floods passed.
pub(crate) fn might_of_portal(
    model: &Model,
    fronts: &[PortalFront],
    p: usize,
    scratch: &mut Scratch,
) -> ([Vec<u32>; 2], u64) {
    let ([a, b], passed) = capped_might_of_portal(model, fronts, p, scratch, usize::MAX);
    (
        [
            a.expect("no cap: every flood finishes"),
            b.expect("no cap: every flood finishes"),
        ],
        passed,
    )
}

/// [`might_of_portal`], giving up on a flood (`None`: no bound) as soon as
/// it has reached more than `cap` cells, so that its cost and its size stay
/// below `cap` (see [`super::pvs::Prune::Auto`]). A flood that finishes is
/// the same set as without a cap.
pub(crate) fn capped_might_of_portal(
    model: &Model,
    fronts: &[PortalFront],
    p: usize,
    scratch: &mut Scratch,
    cap: usize,
) -> ([Option<Vec<u32>>; 2], u64) {
    scratch.next_source();
    let cells = model.portals[p].cells;
    let mut passed = 0;
    let out = [true, false].map(|into_second| {
        let (from, to) = if into_second {
            (cells[0], cells[1])
        } else {
            (cells[1], cells[0])
        };
        let (v, n) = flood(model, fronts, p, into_second, from, to, scratch, cap);
        passed += n;
        v
    });
    (out, passed)
}

/// The two-phase flood of the [module documentation](self) for source
/// portal `p` entered from `from` into `to`; `None` once it reaches more
/// than `cap` cells.
#[allow(clippy::too_many_arguments)]
fn flood(
    model: &Model,
    fronts: &[PortalFront],
    p: usize,
    into_second: bool,
    from: usize,
    to: usize,
    sc: &mut Scratch,
    cap: usize,
) -> (Option<Vec<u32>>, u64) {
    sc.visit = sc.visit.wrapping_add(1);
    if sc.visit == 0 {
        sc.seen0.fill(0);
        sc.seen1.fill(0);
        sc.visit = 1;
    }
    let v = sc.visit;
    let fs = &fronts[p];
    let s_side = fs.side(into_second);
    let mut out = vec![to as u32];
    sc.queue.clear();
    sc.queue.push((to, false));
    sc.seen0[to] = v;
    sc.seen1[to] = v;
    let mut passed = 0u64;
    while let Some((x, past)) = sc.queue.pop() {
        for &(q, y) in model.neighbors(x) {
            // Phase 0 at a cell allows everything phase 1 does.
            if y == from || sc.seen0[y] == v || (past && sc.seen1[y] == v) {
                continue;
            }
            let ft = &fronts[q];
            if sc.stamp[q] != sc.current {
                sc.stamp[q] = sc.current;
                sc.sides[q] = (fs.sides_of(ft), None);
            }
            let t_wrt_s = sc.sides[q].0;
            let t_side = ft.side(model.portals[q].cells[1] == y);
            let fresh = sc.seen1[y] != v;
            // `S` behind `T`, computed only when needed (and kept).
            let mut s_behind_t = || {
                let s_wrt_t = *sc.sides[q].1.get_or_insert_with(|| ft.sides_of(fs));
                s_wrt_t.strictly(-t_side)
            };
            if !past && touches(fs, s_side, ft, t_side, t_wrt_s) {
                sc.seen0[y] = v;
                sc.queue.push((y, false));
            } else if fresh && t_wrt_s.strictly(s_side) && s_behind_t() {
                sc.seen1[y] = v;
                sc.queue.push((y, true));
            } else {
                continue;
            }
            passed += 1;
            if fresh {
                out.push(y as u32);
                if out.len() > cap {
                    return (None, passed);
                }
            }
        }
    }
    if out.len() * 16 > model.cells {
        // Dense: read the visited cells off in order.
        out.clear();
        out.extend(
            (0..model.cells)
                .filter(|&c| sc.seen0[c] == v || sc.seen1[c] == v)
                .map(|c| c as u32),
        );
    } else {
        out.sort_unstable();
    }
    (Some(out), passed)
}

/// Whether a sight line may cross portal `a` and later portal `b`, each
/// forward (`*_into_second`: entered into `cells[1]`), by the test of the
/// [module documentation](self) for a source and a later portal: the two
/// touch, or `b` has a point strictly in front of `a` and `a` a point
/// strictly behind `b`. It holds for any two portals of a chain, `a` before
/// `b`, not only for the source: a forward line crosses `a`'s plane once.
pub(crate) fn in_order(
    fronts: &[PortalFront],
    a: usize,
    a_into_second: bool,
    b: usize,
    b_into_second: bool,
) -> bool {
    let (fa, fb) = (&fronts[a], &fronts[b]);
    let a_side = fa.side(a_into_second);
    let b_side = fb.side(b_into_second);
    let b_wrt_a = fa.sides_of(fb);
    touches(fa, a_side, fb, b_side, b_wrt_a)
        || (b_wrt_a.strictly(a_side) && fb.sides_of(fa).strictly(-b_side))
}

/// Whether a line may cross `S` and `T` forward at one common point: their
/// boxes meet, unless they are exactly coplanar with opposite fronts.
fn touches(fs: &PortalFront, s_side: i8, ft: &PortalFront, t_side: i8, t_wrt_s: Sides) -> bool {
    if !fs.boxes_meet(ft) {
        return false;
    }
    if t_wrt_s != Sides::default() || s_side == 0 || t_side == 0 {
        return true;
    }
    // `T` lies exactly in `S`'s plane: parallel normals, compared on an
    // axis where both are nonzero.
    if let (PlaneOf::Points { axis_sign: sa, .. }, PlaneOf::Points { axis_sign: ta, .. }) =
        (&fs.plane, &ft.plane)
    {
        if let Some(k) = (0..3).find(|&k| sa[k] != Sign::Zero && ta[k] != Sign::Zero) {
            let sd = s_side * sa[k] as i8;
            let td = t_side * ta[k] as i8;
            return sd == td;
        }
    }
    true
}

/// Tightens `reach` (per directed portal `d`, `2 p`: into `cells[1]`) by
/// symmetry, until nothing changes: a cell `c` reached through `d` out of
/// cell `a` is kept only if `a` is in `c`'s bound `M(c)` (itself and what
/// its portals reach). Sound because a sight line through a chain, reversed,
/// is a sight line through the reversed chain (every portal crossed
/// forward the other way, in reverse order), so what `a` sees sees `a`.
/// Returns the number of rounds that changed something.
pub(crate) fn symmetrize(model: &Model, reach: &mut [Vec<u32>]) -> usize {
    let mut some: Vec<Option<Vec<u32>>> =
        reach.iter_mut().map(|r| Some(std::mem::take(r))).collect();
    let rounds = symmetrize_some(model, &mut some);
    for (r, s) in reach.iter_mut().zip(some) {
        *r = s.expect("bounded in, bounded out");
    }
    rounds
}

/// [`symmetrize`] for bounds of which some are missing (`None`: every
/// cell). A cell with a portal without a bound has no bound `M(c)` and
/// keeps whatever reaches it; a missing bound stays missing.
pub(crate) fn symmetrize_some(model: &Model, reach: &mut [Option<Vec<u32>>]) -> usize {
    let from = |d: usize| model.portals[d / 2].cells[d % 2];
    let mut rounds = 0;
    for _ in 0..8 {
        // M(c), or `None` when one of `c`'s portals has no bound.
        let bound: Vec<Option<Vec<u32>>> = (0..model.cells)
            .into_par_iter()
            .map(|c| {
                let mut v = vec![c as u32];
                for &(p, other) in model.neighbors(c) {
                    let d = if model.portals[p].cells[1] == other {
                        2 * p
                    } else {
                        2 * p + 1
                    };
                    v.extend_from_slice(reach[d].as_ref()?);
                }
                v.sort_unstable();
                v.dedup();
                Some(v)
            })
            .collect();
        // seen_by[a]: the cells whose bound holds `a`, sorted.
        let mut seen_by: Vec<Vec<u32>> = vec![Vec::new(); model.cells];
        for (c, v) in bound.iter().enumerate() {
            for &a in v.iter().flatten() {
                seen_by[a as usize].push(c as u32);
            }
        }
        let unbounded: Vec<bool> = bound.iter().map(Option::is_none).collect();
        let changed: usize = reach
            .par_iter_mut()
            .enumerate()
            .map(|(d, r)| {
                let Some(r) = r.as_mut() else {
                    return 0;
                };
                let t = &seen_by[from(d)];
                let before = r.len();
                let mut j = 0;
                r.retain(|&c| {
                    while j < t.len() && t[j] < c {
                        j += 1;
                    }
                    unbounded[c as usize] || (j < t.len() && t[j] == c)
                });
                before - r.len()
            })
            .sum();
        if changed == 0 {
            break;
        }
        rounds += 1;
    }
    rounds
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cells::Portal;

    #[test]
    fn orient3d_sign_convention() {
        // g(x) = N · (x − a) with N = (b − a) × (c − a) = +z here.
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert_eq!(orient3d(a, b, c, [0.0, 0.0, -1.0]), Sign::Positive);
        let poly = vec![a, b, [1.0, 1.0, 0.0], c];
        let PlaneOf::Points { axis_sign, .. } = points_plane(&poly) else {
            panic!("a square has a plane");
        };
        assert_eq!(axis_sign, [Sign::Zero, Sign::Zero, Sign::Positive]);
        let m = Model::new(2, vec![Portal::new([0, 1], poly.clone())], None).unwrap();
        let f = PortalFront::of(&m, 0);
        assert_eq!(f.sign_at([0.5, 0.5, 2.0]), Some(Sign::Positive));
        assert_eq!(f.sign_at([0.5, 0.5, 0.0]), Some(Sign::Zero));
        // Newell's normal of the square is +z: entered into cells[1], the
        // front is g > 0.
        assert_eq!(f.side(true), 1);
    }

    #[test]
    fn fitted_planes_agree_on_orientation() {
        // A slightly bent square (not exactly planar): same front as the flat one.
        let poly = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 1e-12],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let m = Model::new(2, vec![Portal::new([0, 1], poly)], None).unwrap();
        assert!(!m.portals[0].convex);
        let f = PortalFront::of(&m, 0);
        assert_eq!(f.side(true), 1);
        assert_eq!(f.sign_at([0.5, 0.5, 1.0]), Some(Sign::Positive));
        assert_eq!(f.sign_at([0.5, 0.5, -1.0]), Some(Sign::Negative));
        // The fitted plane passes through the mean point (z = 2.5e-13):
        // points just off it are told apart.
        assert_eq!(f.sign_at([0.5, 0.5, 1e-12]), Some(Sign::Positive));
        assert_eq!(f.sign_at([0.5, 0.5, -1e-12]), Some(Sign::Negative));
    }
}
