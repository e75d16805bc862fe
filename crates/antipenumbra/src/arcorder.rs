//! The exact pairing of the boundary crossings of a 2-face's curve into arcs
//! (the swaths of the face), by a walk along the face's boundary.
//!
//! A 2-face `F` is a pointed convex cone over a spherical polygon in its
//! 3-dimensional span `W`; the quadric `x ⊙ x` on `W` has a known exact
//! inertia. The *crossings* are the extremal lines at `F`'s vertices and inside
//! its edges: exactly the zeros of `x ⊙ x` on the boundary `∂F` (an edge
//! entirely on the quadric counts by its two vertex lines). Their order along
//! `∂F` is combinatorial: the face's vertex cycle, and on an edge with two
//! crossings the order listed by [`crate::stabbing`] (nearer the edge's first
//! vertex first, decided exactly there). Everything below is decided from that
//! order and exact signs, never from angles.
//!
//! **A proper conic** (inertia (2,1) or (1,2)): the zero set is the boundary of
//! a double cone `{x ⊙ x has the odd sign}` with two convex nappes `N₊`, `N₋`,
//! one loop each. For one nappe `N`, `F ∩ N` is convex; it has interior as soon
//! as two crossings lie on `N`'s loop (the open segment between two boundary
//! rays of a strictly convex cone is interior). Seen from an interior point of
//! `F ∩ N` (in an affine chart where `F` is bounded), every ray meets `∂F` and
//! `∂N` at most once, so the crossings on `N`'s loop have **the same cyclic
//! order along the loop as along `∂F`**. Between two consecutive crossings of
//! the loop, the boundary of `F ∩ N` follows either `∂F` or the loop; so the
//! piece of the loop between them lies inside `F` exactly when the arc of
//! `∂F` between them lies *outside* `N`: when that arc holds a crossing of the
//! other loop, or else when `x ⊙ x` has the even sign on it. That sign is the
//! sign at a vertex of `F` on the arc, or, on an arc inside one edge `[a, b]`,
//! read off the edge's quadratic (`−sgn(a ⊙ a)` between two roots, `sgn(a ⊙ b)`
//! between the edge's two vertex lines). Which loop a crossing is on: each
//! crossing where the sign changes borders an arc of `∂F` with the odd sign,
//! which has an exact rational point `y` (a vertex of `F`, or the extremum of
//! the edge's quadratic, `|b⊙b| a + |a⊙b| b`); a crossing where it does not
//! change is a tangency with a rational line itself (a vertex, or the double
//! root `|a⊙b| a + |a⊙a| b`). Two such witnesses lie on one nappe iff their
//! side product has the odd sign (the reversed Cauchy–Schwarz inequality of a
//! form of inertia (2,1)).
//!
//! **Great circles** (VE faces, rank 2 and rank 1 forms): the zero set is one
//! or two planes of `W`, and a plane `Π` meets the convex `F` in a convex cone:
//! at most one arc, from one crossing to the other, inside the relative
//! interior exactly when the two crossings do not lie on one closed edge of
//! `F`. On a VE face (vertex `v` of polygon `P`, edge `C`) every crossing is on
//! the circle of the lines through `v`: the other circle holds the lines in
//! `P`'s plane, and no line in a polygon's plane stabs the scene. On a rank 2
//! face the two circles are rational (two pencils; see the `containment`
//! module), so the crossings are rational vectors (the edge's quadratic has a
//! square discriminant) and two of them are on one circle iff their side
//! product vanishes (`x ⊙ y = ½(ℓ₁(x)ℓ₂(y) + ℓ₂(x)ℓ₁(y))` for the two linear
//! factors); a crossing with `x ⊙ y = 0` for every `y ∈ W` is the circles'
//! common point and on both.
//!
//! Any inconsistency (which exact reasoning rules out) returns `None`, and the
//! caller falls back to the `f64` angle order (counted).

use std::cell::RefCell;

use num_bigint::BigInt;
use num_traits::{Signed, Zero};
use rustc_hash::FxHashMap as HashMap;

use crate::kernel::{exact, Sign};
use crate::plucker::{side_ball, side_exact};
use crate::polytope::Polytope;

type X6 = [BigInt; 6];

/// The zero set of the quadric on a face's span.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Shape {
    /// A proper conic; `odd` is the sign of the form's odd eigenvalue
    /// (negative for inertia (2,1), positive for (1,2)).
    Conic {
        /// The odd sign.
        odd: Sign,
    },
    /// One great circle carries every crossing (VE faces, rank 1 forms).
    Circle,
    /// Two rational great circles (rank 2 forms of degenerate faces).
    LinePair,
}

/// One arc of the face's curve inside the face.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Piece {
    /// Index into [`Pairing::groups`]: the loop or circle it lies on.
    pub group: usize,
    /// Its two end lines, in the order of the walk along `∂F`.
    pub ends: [usize; 2],
}

/// The exact pairing of a face's crossings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Pairing {
    /// The crossings on each loop (conic) or circle, in the order along `∂F`.
    pub groups: Vec<Vec<usize>>,
    /// The arcs inside the face.
    pub pieces: Vec<Piece>,
}

/// A stop of the walk along `∂F`.
#[derive(Debug, Clone, Copy)]
enum Station {
    /// Vertex `v` of the polytope, with its extremal line if on the quadric.
    Vertex { v: usize, line: Option<usize> },
    /// An extremal line inside the polytope edge `edge` (vertices `(u, w)`,
    /// `u < w`), the `k`-th of `n` listed there (nearer `u` first), on the
    /// cycle's edge `i` (from `cycle[i]` to `cycle[i + 1]`).
    Root {
        line: usize,
        edge: (usize, usize),
        k: usize,
        n: usize,
        i: usize,
    },
}

impl Station {
    fn line(&self) -> Option<usize> {
        match *self {
            Station::Vertex { line, .. } => line,
            Station::Root { line, .. } => Some(line),
        }
    }
}

/// Exact quantities on the polytope's vertices, cached per face.
struct Exact<'a> {
    p: &'a Polytope,
    full: RefCell<HashMap<usize, X6>>,
}

impl<'a> Exact<'a> {
    fn full(&self, v: usize) -> X6 {
        self.full
            .borrow_mut()
            .entry(v)
            .or_insert_with(|| self.p.exact_full(v))
            .clone()
    }

    /// Exact sign of `u ⊙ w`.
    fn side(&self, u: usize, w: usize) -> Sign {
        if let Some(s) = side_ball(&self.p.balls(u), &self.p.balls(w)).sign() {
            return s;
        }
        exact::sign(&side_exact(&self.full(u), &self.full(w)))
    }

    fn value(&self, u: usize, w: usize) -> BigInt {
        side_exact(&self.full(u), &self.full(w))
    }
}

fn comb(a: &BigInt, x: &X6, b: &BigInt, y: &X6) -> X6 {
    std::array::from_fn(|j| a * &x[j] + b * &y[j])
}

/// The roots of `x ⊙ x` strictly inside the polytope edge `(u, w)`, as exact
/// vectors `λu + μw` (`λ, μ > 0`), nearer `u` first; `None` when they are not
/// rational.
fn rational_roots(ex: &Exact<'_>, u: usize, w: usize) -> Option<Vec<X6>> {
    let (a, b, c) = (ex.value(u, u), ex.value(u, w), ex.value(w, w));
    let mut cands: Vec<(BigInt, BigInt)> = Vec::new();
    if a.is_zero() && c.is_zero() {
        // 2λμ·b: no interior root unless the whole edge is on the quadric
    } else if a.is_zero() {
        cands.push((-&c, BigInt::from(2) * &b));
    } else if c.is_zero() {
        cands.push((BigInt::from(-2) * &b, a.clone()));
    } else {
        let d = &b * &b - &a * &c;
        if d.is_negative() {
            return Some(Vec::new());
        }
        let s = d.sqrt();
        if &s * &s != d {
            return None;
        }
        cands.push((-&b + &s, a.clone()));
        if !s.is_zero() {
            cands.push((-&b - &s, a.clone()));
        }
    }
    let mut roots: Vec<(BigInt, BigInt)> = cands
        .into_iter()
        .filter_map(|(l, m)| {
            if l.is_positive() && m.is_positive() {
                Some((l, m))
            } else if l.is_negative() && m.is_negative() {
                Some((-l, -m))
            } else {
                None
            }
        })
        .collect();
    // nearer u: larger λ/μ
    roots.sort_by(|x, y| (&y.0 * &x.1).cmp(&(&x.0 * &y.1)));
    let (fu, fw) = (ex.full(u), ex.full(w));
    Some(roots.iter().map(|(l, m)| comb(l, &fu, m, &fw)).collect())
}

/// The exact pairing of the crossings of a face with vertex cycle `cycle`
/// (polytope vertices in boundary order) whose edge from `cycle[i]` to
/// `cycle[i + 1]` is the polytope edge `cycle_edges[i]`; `by_vertex` and
/// `by_edge` give the extremal lines at a vertex and inside an edge (in the
/// order of [`crate::stabbing::extremal_lines`]). See the module
/// documentation; `None` when something is inconsistent.
pub(crate) fn pair<'a>(
    polytope: &Polytope,
    cycle: &[usize],
    cycle_edges: &[usize],
    by_vertex: &dyn Fn(usize) -> &'a [usize],
    by_edge: &dyn Fn(usize) -> &'a [usize],
    shape: Shape,
) -> Option<Pairing> {
    let m = cycle.len();
    if m < 3 || cycle_edges.len() != m {
        return None;
    }
    let ex = Exact {
        p: polytope,
        full: RefCell::new(HashMap::default()),
    };
    let pe = polytope.edges();
    // the walk
    let mut st: Vec<Station> = Vec::new();
    for i in 0..m {
        let v = cycle[i];
        let at = by_vertex(v);
        if at.len() > 1 {
            return None;
        }
        st.push(Station::Vertex {
            v,
            line: at.first().copied(),
        });
        let e = cycle_edges[i];
        let (u, w) = pe[e];
        let forward = u == cycle[i] && w == cycle[(i + 1) % m];
        let backward = w == cycle[i] && u == cycle[(i + 1) % m];
        if !forward && !backward {
            return None;
        }
        let ls = by_edge(e);
        let n = ls.len();
        if n > 2 {
            return None;
        }
        let mut roots: Vec<Station> = ls
            .iter()
            .enumerate()
            .map(|(k, &line)| Station::Root {
                line,
                edge: (u, w),
                k,
                n,
                i,
            })
            .collect();
        if !forward {
            roots.reverse();
        }
        st.extend(roots);
    }
    // the crossings: indices into st
    let cross: Vec<usize> = (0..st.len()).filter(|&i| st[i].line().is_some()).collect();
    let line_of = |c: usize| st[cross[c]].line().expect("a crossing");
    let k = cross.len();
    if k == 0 {
        return Some(Pairing {
            groups: Vec::new(),
            pieces: Vec::new(),
        });
    }
    // the closed cycle edges a station lies on
    let on_edges = |s: usize| -> [usize; 2] {
        match st[s] {
            Station::Vertex { v, .. } => {
                let i = cycle.iter().position(|&x| x == v).unwrap_or(0);
                [i, (i + m - 1) % m]
            }
            Station::Root { i, .. } => [i, i],
        }
    };
    let share_edge = |a: usize, b: usize| -> bool {
        let (ea, eb) = (on_edges(cross[a]), on_edges(cross[b]));
        ea.iter().any(|x| eb.contains(x))
    };
    let chord_pieces = |members: &[usize], group: usize, out: &mut Vec<Piece>| -> Option<()> {
        match members.len() {
            0 | 1 => Some(()),
            2 => {
                if !share_edge(members[0], members[1]) {
                    out.push(Piece {
                        group,
                        ends: [line_of(members[0]), line_of(members[1])],
                    });
                }
                Some(())
            }
            _ => None,
        }
    };
    match shape {
        Shape::Circle => {
            let all: Vec<usize> = (0..k).collect();
            let mut pieces = Vec::new();
            chord_pieces(&all, 0, &mut pieces)?;
            Some(Pairing {
                groups: vec![all.iter().map(|&c| line_of(c)).collect()],
                pieces,
            })
        }
        Shape::LinePair => {
            // exact rational crossings
            let mut vecs: Vec<X6> = Vec::with_capacity(k);
            let mut roots_of: HashMap<(usize, usize), Vec<X6>> = HashMap::default();
            for &s in &cross {
                match st[s] {
                    Station::Vertex { v, .. } => vecs.push(ex.full(v)),
                    Station::Root { edge, k, n, .. } => {
                        if let std::collections::hash_map::Entry::Vacant(e) = roots_of.entry(edge) {
                            e.insert(rational_roots(&ex, edge.0, edge.1)?);
                        }
                        let r = &roots_of[&edge];
                        if r.len() != n {
                            return None;
                        }
                        vecs.push(r[k].clone());
                    }
                }
            }
            let fulls: Vec<X6> = cycle.iter().map(|&v| ex.full(v)).collect();
            let radical: Vec<bool> = vecs
                .iter()
                .map(|x| fulls.iter().all(|y| side_exact(x, y).is_zero()))
                .collect();
            let mut groups: Vec<Vec<usize>> = Vec::new();
            for c in (0..k).filter(|&c| !radical[c]) {
                let g = groups
                    .iter()
                    .position(|g| side_exact(&vecs[g[0]], &vecs[c]).is_zero());
                match g {
                    Some(g) => groups[g].push(c),
                    None => groups.push(vec![c]),
                }
            }
            if groups.len() > 2 || (groups.is_empty() && radical.iter().any(|&r| r)) {
                return None;
            }
            for g in groups.iter_mut() {
                g.extend((0..k).filter(|&c| radical[c]));
                g.sort_unstable();
            }
            let mut pieces = Vec::new();
            for (gi, g) in groups.iter().enumerate() {
                chord_pieces(g, gi, &mut pieces)?;
            }
            Some(Pairing {
                groups: groups
                    .iter()
                    .map(|g| g.iter().map(|&c| line_of(c)).collect())
                    .collect(),
                pieces,
            })
        }
        Shape::Conic { odd } => conic(&ex, &st, &cross, cycle, odd),
    }
}

/// How to build an exact point of a nappe (built only when two witnesses
/// must be compared).
#[derive(Debug, Clone, Copy)]
enum Witness {
    /// A vertex of the polytope.
    Vertex(usize),
    /// `α a + β b` on the polytope edge between vertices `a` and `b`, with
    /// `(α, β)` = `(1, 1)`, `(|b⊙b|, |a⊙b|)` or `(|a⊙b|, |a⊙a|)`.
    Sum(usize, usize),
    Lower(usize, usize),
    Upper(usize, usize),
    /// The rational double root inside the polytope edge `(u, w)`.
    Tangency(usize, usize),
}

impl Witness {
    fn build(self, ex: &Exact<'_>) -> Option<X6> {
        let one = BigInt::from(1);
        Some(match self {
            Witness::Vertex(v) => ex.full(v),
            Witness::Sum(a, b) => comb(&one, &ex.full(a), &one, &ex.full(b)),
            Witness::Lower(a, b) => comb(
                &ex.value(b, b).abs(),
                &ex.full(a),
                &ex.value(a, b).abs(),
                &ex.full(b),
            ),
            Witness::Upper(a, b) => comb(
                &ex.value(a, b).abs(),
                &ex.full(a),
                &ex.value(a, a).abs(),
                &ex.full(b),
            ),
            Witness::Tangency(u, w) => {
                let r = rational_roots(ex, u, w)?;
                if r.len() != 1 {
                    return None;
                }
                r[0].clone()
            }
        })
    }
}

/// The sign of `x ⊙ x` on the open arc of `∂F` from crossing `c` to the next
/// crossing, and how to build an exact point of the arc where it has that
/// sign (only when it is `odd`).
fn gap(
    ex: &Exact<'_>,
    st: &[Station],
    cross: &[usize],
    cycle: &[usize],
    c: usize,
    odd: Sign,
) -> Option<(Sign, Option<Witness>)> {
    let (s0, s1) = (cross[c], cross[(c + 1) % cross.len()]);
    let n = st.len();
    let mut s = (s0 + 1) % n;
    while s != s1 {
        if let Station::Vertex { v, line: None } = st[s] {
            let q = ex.side(v, v);
            if q == Sign::Zero {
                return None;
            }
            return Some((q, (q == odd).then_some(Witness::Vertex(v))));
        }
        s = (s + 1) % n;
    }
    // adjacent stations: inside one edge of the cycle, from a to b
    let m = cycle.len();
    let i = match st[s0] {
        Station::Vertex { v, .. } => cycle.iter().position(|&x| x == v)?,
        Station::Root { i, .. } => i,
    };
    let (a, b) = (cycle[i], cycle[(i + 1) % m]);
    let first_is_vertex = matches!(st[s0], Station::Vertex { .. });
    let last_is_vertex = matches!(st[s1], Station::Vertex { .. });
    if last_is_vertex && !matches!(st[s1], Station::Vertex { v, .. } if v == b) {
        return None;
    }
    let (sign, wit) = match (first_is_vertex, last_is_vertex) {
        (true, true) => (ex.side(a, b), Witness::Sum(a, b)),
        (true, false) => (ex.side(b, b).negate(), Witness::Lower(a, b)),
        (false, true) => (ex.side(a, a).negate(), Witness::Upper(a, b)),
        (false, false) => {
            let sg = ex.side(a, a).negate();
            if ex.side(b, b).negate() != sg {
                return None;
            }
            (sg, Witness::Lower(a, b))
        }
    };
    if sign == Sign::Zero {
        return None;
    }
    let wit = (sign == odd).then_some(wit);
    Some((sign, wit))
}

trait Negate {
    fn negate(self) -> Self;
}

impl Negate for Sign {
    fn negate(self) -> Sign {
        match self {
            Sign::Positive => Sign::Negative,
            Sign::Negative => Sign::Positive,
            Sign::Zero => Sign::Zero,
        }
    }
}

/// The pairing on a proper conic (module documentation).
fn conic(
    ex: &Exact<'_>,
    st: &[Station],
    cross: &[usize],
    cycle: &[usize],
    odd: Sign,
) -> Option<Pairing> {
    let k = cross.len();
    let line_of = |c: usize| st[cross[c]].line().expect("a crossing");
    if k == 1 {
        return Some(Pairing {
            groups: vec![vec![line_of(0)]],
            pieces: Vec::new(),
        });
    }
    let gaps: Vec<(Sign, Option<Witness>)> = (0..k)
        .map(|c| gap(ex, st, cross, cycle, c, odd))
        .collect::<Option<_>>()?;
    // a witness per crossing: (id, how to build it); ids of gaps are their
    // index, tangencies get k + their index
    let mut wit: Vec<(usize, Witness)> = Vec::with_capacity(k);
    for c in 0..k {
        let prev = (c + k - 1) % k;
        if let Some(w) = gaps[c].1 {
            wit.push((c, w));
        } else if let Some(w) = gaps[prev].1 {
            wit.push((prev, w));
        } else {
            // a tangency: the crossing is a rational line
            let w = match st[cross[c]] {
                Station::Vertex { v, .. } => Witness::Vertex(v),
                Station::Root { edge, n: 1, .. } => Witness::Tangency(edge.0, edge.1),
                Station::Root { .. } => return None,
            };
            wit.push((k + c, w));
        }
    }
    let built: RefCell<HashMap<usize, Option<X6>>> = RefCell::new(HashMap::default());
    let get = |id: usize, w: Witness| -> Option<X6> {
        built
            .borrow_mut()
            .entry(id)
            .or_insert_with(|| {
                let x = w.build(ex)?;
                // an arc's witness really has the odd sign (a consistency check)
                let q = exact::sign(&side_exact(&x, &x));
                (id >= k || q == odd).then_some(x)
            })
            .clone()
    };
    let (id0, w0) = wit[0];
    let same = |id: usize, w: Witness| -> Option<bool> {
        if id == id0 {
            return Some(true);
        }
        match exact::sign(&side_exact(&get(id0, w0)?, &get(id, w)?)) {
            Sign::Zero => None,
            s => Some(s == odd),
        }
    };
    let mut group = vec![0usize; k];
    for c in 0..k {
        let (id, w) = wit[c];
        group[c] = usize::from(!same(id, w)?);
        // a crossing between two odd arcs: both on its nappe
        let prev = (c + k - 1) % k;
        if let (Some(a), Some(b)) = (gaps[c].1, gaps[prev].1) {
            if same(c, a)? != same(prev, b)? {
                return None;
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = vec![Vec::new(), Vec::new()];
    for c in 0..k {
        groups[group[c]].push(c);
    }
    if groups[1].is_empty() {
        groups.pop();
    }
    let mut pieces = Vec::new();
    for (gi, g) in groups.iter().enumerate() {
        let n = g.len();
        if n < 2 {
            continue;
        }
        for j in 0..n {
            let (a, b) = (g[j], g[(j + 1) % n]);
            // crossings of the other loop on the arc of ∂F from a to b
            let between = (b + k - a) % k;
            let inside = if between > 1 { true } else { gaps[a].0 != odd };
            if inside {
                pieces.push(Piece {
                    group: gi,
                    ends: [line_of(a), line_of(b)],
                });
            }
        }
    }
    Some(Pairing {
        groups: groups
            .iter()
            .map(|g| g.iter().map(|&c| line_of(c)).collect())
            .collect(),
        pieces,
    })
}
