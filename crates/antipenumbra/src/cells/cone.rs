//! The cone of lines through a portal sequence, and the exact decision
//! whether a real line crosses every portal of the sequence.
//!
//! [`Cone`] is a small, cloneable double description of
//! `C = {x ∈ R⁶ : x · a_k ≥ 0}` for the rows `a_k` of a sequence's (clipped)
//! portals ([`super::sight`]): extreme rays with exact tight sets, built by
//! inserting rows one at a time into a simplicial start cone, with the
//! combinatorial adjacency test; of the rows left, the one that the most
//! rays are negative on (by their `f64` values) goes first, which keeps
//! the intermediate cones small (`Cone::insert_all`). A row that is an
//! exact multiple of an inserted one (portals of a cell share edges, and clip edges often lie on
//! them: half the exact signs on `start.prt` came from such rows) is
//! inserted without arithmetic: it is zero exactly where the earlier row
//! is, and a negative multiple cuts the cone down to that row's face. A new
//! ray between adjacent rays takes four rows of either one's basis that are
//! tight on both, when there are four, with the new row as its basis: they
//! are independent and the new row is not zero on the old ray, so no rank
//! test is needed. Every sign is exact: `f64` filters
//! ([`crate::kernel::filter`]), an exact zero with no arithmetic when each
//! term of the product has an exactly zero factor (a row's zero entries, a
//! ray's zero permanents: sparse rows of axis-aligned portals), then the
//! ray's cross product in
//! double-double ([`filter::cross6_dd`], from each row's two words
//! [`Row::lo`]; on `start.prt` it decides 88% of the 3.3M signs the `f64`
//! filter leaves open, and most of the rest are exact zeros), then the
//! exact ray's `f64` rounding once the exact ray is known, with an exact
//! fallback in stack-allocated
//! fixed-width integers ([`crate::kernel::fixed`], widths chosen from bit
//! bounds of the rows), and big integers for rows of `2^384` or more. Each
//! ray's exact vector is computed at most once and shared by clones. Rows may be any
//! exact big-integer vectors (edges from points, or lines where two planes
//! meet), so clipped portals need no rounded vertices. Clones share rows.
//!
//! When every portal plane contains one line `L` (two portals; doorways in
//! parallel walls) the rows have rank 5 and `C = C' ⊕ ℝ Π(L)`. The caller
//! passes `Π(L)`, and the cone adds the artificial rows `±e_j` (with
//! `Π(L)_j ≠ 0`) so that its rays are those of the pointed part `C'`. A
//! later portal whose plane does not hold `L` extends such a cone without
//! a new search ([`Cone::extended_past_lineality`]).
//!
//! # The decision ([`Cone::decide`])
//!
//! A real line crosses every portal forward inside its closed polygon iff it
//! is a point `x` of `C` on the Plücker quadric `q(x) = x ⊙ x = 0` that lies
//! in no portal's plane; a line in portal `j`'s plane is exactly a real point
//! of `C` tight on every row of portal `j` (the rows of a portal sum, with
//! positive weights, to a multiple of the portal's normal paired with the
//! line's direction). Call such points *genuine*. The cases, all decided
//! exactly:
//!
//! 1. `C = {0}`: hidden.
//! 2. Some portal has all its rows tight on all of `C` (implicit equalities):
//!    every real point of `C` lies in that portal's plane: hidden.
//! 3. With a lineality line `L`: if some ray `r` of `C'` has `r ⊙ L ≠ 0`,
//!    points `x + tL` with `x` in the relative interior of `C'` are real
//!    lines for one `t` each, and genuine by 2: visible. Otherwise every
//!    `x + tL` has `q = q(x)` and we go on with `C'`.
//! 4. If `q` takes both signs on `C` (at rays, or inside an edge, from the
//!    exact signs of `q(u)`, `u ⊙ w` and `(u ⊙ w)² − q(u) q(w)`), it vanishes
//!    somewhere in the relative interior, where points are genuine by 2:
//!    visible.
//! 5. Otherwise `q ≥ 0` (or `≤ 0`) on `C` and real lines are zeros of `q`:
//!    a ray with `q = 0`, or an edge touching the quadric (a double root or
//!    the whole edge), is genuine when its tight set misses a row of every
//!    portal: visible. Failing that, a set `S` of rays with `q = 0` and
//!    pairwise `r ⊙ s = 0` (a face part spanning a totally isotropic space,
//!    all on the quadric) whose common tight set is genuine: `Σ_S r` is a
//!    genuine real line, visible. If no such zero is found, hidden.
//!
//! That `q` is semidefinite on `C` when case 4 finds no sign change is
//! proved in the next section (the proof needs only that every face of
//! dimension at most 4 is tight on a real row, which holds for any `C`:
//! a cone of lower dimension has real implicit equalities). Case 5 then
//! finds every zero, because a semidefinite `q` can vanish only at rays,
//! inside edges, or inside faces that span a totally isotropic space:
//!
//! *Claim.* Let `q ≤ 0` on `C` (the case `q ≥ 0` is the same with `−q`),
//! and let `x ≠ 0` with `q(x) = 0` lie in the relative interior of a face
//! `F` of `C` with span `W`. Then `dim W ≤ 2` (for a pointed `C`: `F` is a
//! ray or an edge), or `dim W = 3` and `W` is totally isotropic
//! (`r ⊙ s = 0` for all `r, s ∈ W`).
//!
//! *Proof.* For `y ∈ W` and small `t` of both signs `x + t y ∈ F`, so
//! `q(x + t y) = 2 t x ⊙ y + t² q(y) ≤ 0`: `x ⊙ y = 0` and `q(y) ≤ 0`, i.e.
//! `q|W` is negative semidefinite. `W` is the set where the rows tight on
//! `F` vanish, and row `a_k = J Π(e_k)` vanishes at `y` iff
//! `Π(e_k) ⊙ y = 0`: `W = U^⊙` for `U`, the span of the Plücker vectors
//! `Π(e_k)` of the tight rows' real lines (portal edges and clip edges).
//! `q` is non-degenerate of signature `(3, 3)` on `R⁶`. Let `R = W ∩ U`,
//! the radical of `q|W` (dimension `z`), `w = dim W`, and `W = R ⊕ W₁`:
//! `q|W₁` is negative definite, so `N = W₁^⊙` is non-degenerate of
//! signature `(3, 3 − w + z)`; `R` is totally isotropic in `N` and
//! `U = R^⊙ ∩ N`, so `q` on `U / R` has signature `(3 − z, 3 − w)`. So
//! `w ≤ 3`, and for `w = 3` `q|U` is positive semidefinite. A
//! positive semidefinite form's isotropic vectors lie in its radical, and
//! `U` is spanned by isotropic vectors (real lines have `q = 0`), so
//! `U = R`, `dim U = 6 − w = 3 = z`, and `W = R = U`: totally isotropic. ∎
//!
//! With a lineality line `L` case 5 is reached only when every ray `r` of
//! `C'` has `r ⊙ L = 0`; then `q(x + tL) = q(x)` and the claim applied to
//! the face `F' ⊕ ℝL` of `C` (dimension `≤ 3`) puts every zero of `C'` at a
//! ray or inside an edge of `C'`. A zero inside a face has the face's tight
//! set, so case 5's ray, edge and totally isotropic tests (maximal cliques
//! of pairwise orthogonal zero rays; a totally isotropic face's rays are
//! such a clique, and a larger clique's common tight set is smaller, so
//! genuine too) see a genuine zero whenever one exists: the closed decision
//! has no gap. A totally isotropic face did carry the only genuine zeros
//! in one case (a 3-ray face, on a piece of `lqdm13_a3.prt`: test
//! `cone_of_a_grazing_chain_is_visible` in `exact_pvs.rs`; it said hidden
//! before the isotropic search).
//!
//! # The open convention ([`Lines::Open`])
//!
//! Under the open convention a line counts only if it crosses the
//! *relative interior* of every portal, forward, strictly in order: it is a
//! real point of `int C = {x : x · a_k > 0 for every real row}` (a line
//! strictly positive on a portal's edge rows crosses its plane forward — the
//! rows sum, with positive weights, to a multiple of the normal paired with
//! the direction — at a point of the open polygon; strict clip rows put that
//! point strictly in front of the previous portal's plane, i.e. strictly
//! after the previous crossing). Such lines form an open set, and the
//! decision is exact with no gap:
//!
//! * `int C ∩ {q = 0} ≠ ∅` iff `int C ≠ ∅` and `q` takes both strict signs on
//!   `C`. (⇐: `int C` is open, convex and connected, and `C` is its closure,
//!   so `q` takes both signs on `int C`. ⇒: at a zero `x ≠ 0` of `q` in
//!   `int C` the gradient `2Jx` is not zero, so `q` takes both signs on a
//!   ball around `x` inside `C`.) `int C ≠ ∅` iff no real row is an
//!   implicit equality: the intersection of all rays' tight sets holds no
//!   real row (with a lineality line: the pointed part is full-dimensional
//!   in its hyperplane; the artificial rows are tight everywhere).
//! * If `C` is full-dimensional and `q > 0` somewhere on `C`, then `q > 0`
//!   at a ray or inside an edge (likewise for `q < 0`), so the walk of
//!   case 4 sees both signs whenever they exist. Proof: let `G` be a face of
//!   `C` of least dimension with a point of `q > 0`, and `W` its span. On
//!   the relative boundary of `G` `q ≤ 0`, so in a slice `w · x = 1` (`w`
//!   positive on `C ∖ {0}`) the set `{q > 0}` has a component inside the
//!   bounded polygon of `G`: bounded, which for a quadratic function needs a
//!   negative definite quadratic part, `q` on `V = W ∩ ker w`. Then `q|W` is
//!   non-degenerate of signature `(1, dim G − 1)`, and `V` negative definite
//!   in a form of signature `(3, 3)` gives `dim G ≤ 4`. `G` is a proper face
//!   (`C` has dimension 6, or 5 ⊕ `L`; for the closed decision, a `C` of
//!   lower dimension has real implicit equalities), so it is tight on some
//!   real row
//!   `a_t = J Π(e_t)`, the row of a real line (a portal edge, or a clip
//!   edge); `U = W^⊙` (spanned by the tight rows' lines, holding `L` too
//!   when there is one) has signature `(2, 4 − dim G)`. For `dim G = 4`, `U`
//!   is definite and holds the non-zero `Π(e_t)` with `q = 0`: impossible.
//!   For `dim G = 3` the real points of `W` and of `U` are the two rulings
//!   of one ruled quadric surface, and the whole conic `W ∩ {q = 0}` lies in
//!   `G` (`q < 0` on `V ∖ {0}`, so every line of it has a representative in
//!   the slice, on the boundary of the ellipse `{q > 0}`, which lies in
//!   `G`). All but at most one of those lines per portal lie outside that
//!   portal's plane (the lines of a plane span a totally isotropic space,
//!   and `q|W` has no isotropic plane), and such a real point of `C`
//!   crosses every portal forward in its closed polygon, tight on `a_t`:
//!   at a point of the bounded segment `e_t`. But the lines of one ruling
//!   meet a line of the other at *every* one of its points, the point at
//!   infinity included. So no such `G` exists.
//!
//! So the open decision is: cases 1 and 2 with any implicit equality of a
//! real row meaning hidden; case 3 (`r ⊙ L ≠ 0` at some ray: visible, the
//! points `x + tL`, `x` in the relative interior of `C'`, are in `int C`);
//! case 4 (both signs at rays or inside edges: visible); otherwise hidden
//! (case 5's zeros at rays and edges are on the boundary of `C`). The
//! candidate points of a visible decision are roots of `q` on segments
//! from the rays' mean (an interior point) and so lie in `int C` up to
//! rounding.

use std::cell::OnceCell;
use std::sync::{Arc, OnceLock};

use num_bigint::BigInt;
use smallvec::SmallVec;

use super::pvs::Lines;
use super::sight::{jmap, Row};
use crate::kernel::exact;
use crate::kernel::filter::{self, Ball};
use crate::kernel::fixed::{self, Fixed};
use crate::kernel::Sign;
use crate::sorted::{intersect_with, is_subset};

/// A sorted set of row indices.
type Tight = SmallVec<[u32; 12]>;

/// Words of the tight sets' bit sets in [`Cone::insert`]'s adjacency test
/// (cones with more rows use the sorted sets).
const BITS_WORDS: usize = 4;
type Bits = [u64; BITS_WORDS];

/// Which pairs of the cone's extreme rays span an edge (a 2-face): rays
/// `a`, `b` whose common tight rows lie in no other ray's tight set
/// (the combinatorial test), with a shortcut: four common rows from either
/// ray's basis are independent, so the common rows have rank 4, the most
/// two distinct rays allow, and the face they cut out is the edge. The
/// rays' tight sets and bases as bit sets, for cones whose rows fit
/// (below `64 · BITS_WORDS`; [`Cone::adjacent_sorted`] otherwise).
struct Adjacency {
    /// Words of the bit sets in use.
    words: usize,
    tight: SmallVec<[Bits; 64]>,
    bases: SmallVec<[Bits; 64]>,
}

impl Adjacency {
    /// Whether rays `a` and `b` are adjacent.
    #[inline(always)]
    fn test(&self, a: usize, b: usize) -> bool {
        let (nw, tight, bases) = (self.words, &self.tight, &self.bases);
        let c: Bits = std::array::from_fn(|w| tight[a][w] & tight[b][w]);
        let count =
            |x: &Bits, y: &Bits| -> u32 { (0..nw).map(|w| (x[w] & y[w]).count_ones()).sum() };
        if count(&c, &c) < 4 {
            return false;
        }
        if count(&c, &bases[a]) >= 4 || count(&c, &bases[b]) >= 4 {
            return true;
        }
        !tight
            .iter()
            .enumerate()
            .any(|(i, r)| i != a && i != b && (0..nw).all(|w| c[w] & !r[w] == 0))
    }
}

/// The tag of the artificial rows.
pub(crate) const ARTIFICIAL: u16 = u16::MAX;

#[derive(Debug, Clone)]
struct Ray {
    basis: [u32; 5],
    negate: bool,
    approx: [f64; 6],
    perm: [f64; 6],
    filter: bool,
    tight: Tight,
    /// The exact ray, in fixed width when its rows allow ([`Exact`]),
    /// with its rounding ([`ExactRay`]).
    exact: OnceLock<Arc<ExactRay>>,
    /// The cross product in double-double ([`filter::cross6_dd`]), oriented
    /// like the ray, when the `f64` one was too coarse for a sign.
    dd: OnceLock<Arc<[(f64, f64); 6]>>,
    /// The exact ray as big integers (for `f64` roundings and the rare
    /// products that need them), converted once.
    big: OnceLock<Arc<[BigInt; 6]>>,
}

/// An exact ray and its `f64` rounding `fine` ([`Exact::approx_point`]:
/// scaled by a power of two so that its largest entry is in `[1, 2)`, each
/// entry within `2^-52` of its own magnitude, or below `2^-1000`). The
/// rounding decides the signs of row products that the permanent bound of
/// the ray's `f64` cross product leaves open ([`filter::sign_dot_fine`]):
/// with cancellation in the ray's minors that bound is loose, and most
/// signs the filter declined were not zero.
#[derive(Debug)]
struct ExactRay {
    v: Exact,
    fine: [f64; 6],
}

impl ExactRay {
    fn new(v: Exact) -> ExactRay {
        let fine = v.approx_point();
        ExactRay { v, fine }
    }
}

/// An exact ray vector: in `N` limbs of [`Fixed`] when the rows it comes
/// from have fixed-width copies ([`Row::ent`]), with the bound `B` of
/// [`fixed::cross_bits`] (every entry below `2^B`, `B + 1 ≤ 64N`; rows
/// below `2^384` give `B ≤ 5 · 384 + 7`, at most 31 limbs); else big
/// integers. Dot products with rows are taken in `N + 7` limbs
/// (room for any row entry below `2^ENTRY_BITS`).
#[derive(Debug)]
enum Exact {
    F4(u32, [Fixed<4>; 6]),
    F6(u32, [Fixed<6>; 6]),
    F8(u32, [Fixed<8>; 6]),
    F12(u32, [Fixed<12>; 6]),
    F16(u32, [Fixed<16>; 6]),
    F20(u32, [Fixed<20>; 6]),
    F24(u32, [Fixed<24>; 6]),
    F28(u32, [Fixed<28>; 6]),
    F32(u32, [Fixed<32>; 6]),
    Big([BigInt; 6]),
}

/// Applies `$body` to the bound and fixed-width vector of an [`Exact`]
/// (with `$m` the accumulator width `N + 7` as a constant), or `$big` to
/// the big-integer one.
macro_rules! on_exact {
    ($e:expr, ($b:ident, $x:ident, $m:ident) => $body:expr, $g:ident => $big:expr) => {
        match $e {
            Exact::F4($b, $x) => {
                const $m: usize = 11;
                $body
            }
            Exact::F6($b, $x) => {
                const $m: usize = 13;
                $body
            }
            Exact::F8($b, $x) => {
                const $m: usize = 15;
                $body
            }
            Exact::F12($b, $x) => {
                const $m: usize = 19;
                $body
            }
            Exact::F16($b, $x) => {
                const $m: usize = 23;
                $body
            }
            Exact::F20($b, $x) => {
                const $m: usize = 27;
                $body
            }
            Exact::F24($b, $x) => {
                const $m: usize = 31;
                $body
            }
            Exact::F28($b, $x) => {
                const $m: usize = 35;
                $body
            }
            Exact::F32($b, $x) => {
                const $m: usize = 39;
                $body
            }
            Exact::Big($g) => $big,
        }
    };
}

impl Exact {
    /// The cross product of five rows (see [`exact::cross`]), in the
    /// narrowest width the bound allows.
    fn cross(rows: &[&Row; 5]) -> Exact {
        if let (Some(a), Some(b), Some(c), Some(d), Some(e)) = (
            &rows[0].ent,
            &rows[1].ent,
            &rows[2].ent,
            &rows[3].ent,
            &rows[4].ent,
        ) {
            let ents = [a, b, c, d, e];
            let bound = fixed::cross_bits(&ents);
            match fixed::limbs_for(bound + 1) {
                0..=4 => return Exact::F4(bound, fixed::cross(&ents)),
                5..=6 => return Exact::F6(bound, fixed::cross(&ents)),
                7..=8 => return Exact::F8(bound, fixed::cross(&ents)),
                9..=12 => return Exact::F12(bound, fixed::cross(&ents)),
                13..=16 => return Exact::F16(bound, fixed::cross(&ents)),
                17..=20 => return Exact::F20(bound, fixed::cross(&ents)),
                21..=24 => return Exact::F24(bound, fixed::cross(&ents)),
                25..=28 => return Exact::F28(bound, fixed::cross(&ents)),
                29..=32 => return Exact::F32(bound, fixed::cross(&ents)),
                _ => {}
            }
        }
        let refs: [&[BigInt; 6]; 5] = std::array::from_fn(|i| &rows[i].exact);
        Exact::Big(exact::cross(&refs, 6))
    }

    /// A cross product given in 32 limbs, with its bound `B`, in the width
    /// [`Exact::cross`] would pick.
    fn of_wide(bound: u32, x: &[Fixed<32>; 6]) -> Exact {
        match fixed::limbs_for(bound + 1) {
            0..=4 => Exact::F4(bound, x.map(|v| v.resize())),
            5..=6 => Exact::F6(bound, x.map(|v| v.resize())),
            7..=8 => Exact::F8(bound, x.map(|v| v.resize())),
            9..=12 => Exact::F12(bound, x.map(|v| v.resize())),
            13..=16 => Exact::F16(bound, x.map(|v| v.resize())),
            17..=20 => Exact::F20(bound, x.map(|v| v.resize())),
            21..=24 => Exact::F24(bound, x.map(|v| v.resize())),
            25..=28 => Exact::F28(bound, x.map(|v| v.resize())),
            _ => Exact::F32(bound, *x),
        }
    }

    fn negated(&self) -> Exact {
        match self {
            Exact::F4(b, x) => Exact::F4(*b, x.map(|v| v.neg())),
            Exact::F6(b, x) => Exact::F6(*b, x.map(|v| v.neg())),
            Exact::F8(b, x) => Exact::F8(*b, x.map(|v| v.neg())),
            Exact::F12(b, x) => Exact::F12(*b, x.map(|v| v.neg())),
            Exact::F16(b, x) => Exact::F16(*b, x.map(|v| v.neg())),
            Exact::F20(b, x) => Exact::F20(*b, x.map(|v| v.neg())),
            Exact::F24(b, x) => Exact::F24(*b, x.map(|v| v.neg())),
            Exact::F28(b, x) => Exact::F28(*b, x.map(|v| v.neg())),
            Exact::F32(b, x) => Exact::F32(*b, x.map(|v| v.neg())),
            Exact::Big(x) => Exact::Big(x.clone().map(|v| -v)),
        }
    }

    fn is_zero(&self) -> bool {
        on_exact!(self, (_b, x, _M) => x.iter().all(|v| v.is_zero()),
                  g => g.iter().all(num_traits::Zero::is_zero))
    }

    /// The exact sign of `row · self`.
    fn dot_sign(&self, row: &Row) -> Sign {
        if let Some(a) = &row.ent {
            // the accumulator leaves room for any row entry
            if let Some(s) =
                on_exact!(self, (b, x, M) => fixed::dot_sign::<_, M>(a, x, *b), _g => None)
            {
                return s;
            }
        }
        exact::sign(&exact::dot(&row.exact, &self.to_big(), 6))
    }

    fn to_big(&self) -> [BigInt; 6] {
        on_exact!(self, (_b, x, _M) => x.map(|v| v.to_bigint()), g => g.clone())
    }

    /// [`Row::approx_point`] of the vector, without big integers for the
    /// fixed widths (the same `f64` values).
    fn approx_point(&self) -> [f64; 6] {
        on_exact!(self, (_b, x, _M) => {
            let top = x.iter().map(|v| v.bits()).max().unwrap_or(0) as i64;
            x.map(|v| {
                if v.is_zero() {
                    0.0
                } else {
                    let (t, k) = v.top64();
                    super::sight::scale_top(t, k as i64 - (top - 1))
                }
            })
        }, g => Row::approx_point(g))
    }

    /// The exact sign of `self ⊙ o`, `None` for big integers.
    fn side_sign(&self, o: &Exact) -> Option<Sign> {
        on_exact!(self, (_b, x, _M) => on_exact!(o, (_c, y, _L) => fixed::side_sign(x, y), _g => None), _g => None)
    }
}

/// The cone of a sequence's rows (see the module documentation).
#[derive(Debug, Clone)]
pub(crate) struct Cone {
    rows: Vec<Arc<Row>>,
    tags: Vec<u16>,
    rays: Vec<Ray>,
    lineality: Option<Arc<[BigInt; 6]>>,
    empty: bool,
}

/// What [`Cone::decide`] found.
#[derive(Debug, Clone)]
pub(crate) enum Decision {
    /// No genuine line.
    Hidden,
    /// Genuine lines exist; approximate Plücker points near them (grid
    /// units), best first, and portal-vertex hints for exact witnesses.
    Visible(Vec<[f64; 6]>, Vec<Tight2>),
}

/// The tight set of a candidate point (for snapping witnesses to vertices).
pub(crate) type Tight2 = Vec<u32>;

fn intersect(a: &[u32], b: &[u32]) -> Tight {
    let mut out = Tight::new();
    intersect_with(a, b, |x| out.push(x));
    out
}

/// Row indices (below `64 · BITS_WORDS`) as a bit set.
fn bits_of(rows: &[u32]) -> Bits {
    let mut b = [0u64; BITS_WORDS];
    for &t in rows {
        b[t as usize / 64] |= 1 << (t % 64);
    }
    b
}

fn insert_sorted(v: &mut Tight, x: u32) {
    if let Err(p) = v.binary_search(&x) {
        v.insert(p, x);
    }
}

fn norm(x: &[f64; 6]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn q_approx(x: &[f64; 6]) -> f64 {
    2.0 * (x[0] * x[4] + x[1] * x[5] + x[2] * x[3])
}

fn side_approx(x: &[f64; 6], y: &[f64; 6]) -> f64 {
    x[0] * y[4] + x[1] * y[5] + x[2] * y[3] + x[3] * y[2] + x[4] * y[0] + x[5] * y[1]
}

impl Cone {
    /// The cone of `rows` (tagged by portal position), with the lineality
    /// line `Π(L)` when all portal planes contain one line. `None` if the
    /// rows do not have the rank this implies (6, or 5 with `lineality`).
    pub fn build(
        rows: Vec<Arc<Row>>,
        tags: Vec<u16>,
        lineality: Option<[BigInt; 6]>,
    ) -> Option<Cone> {
        let mut cone = Cone {
            rows,
            tags,
            rays: Vec::new(),
            lineality: lineality.map(Arc::new),
            empty: false,
        };
        let real = cone.rows.len();
        let want = if cone.lineality.is_some() { 5 } else { 6 };
        let mut basis = cone.independent(0..real as u32, want)?;
        if let Some(l) = cone.lineality.clone() {
            let j = (0..6)
                .filter(|&j| !num_traits::Zero::is_zero(&l[j]))
                .max_by_key(|&j| l[j].bits())
                .expect("lineality vector is non-zero");
            let mut e: [BigInt; 6] = Default::default();
            e[j] = BigInt::from(1);
            let f = Row::of_row(e, 0);
            let g = f.negated();
            cone.rows.push(Arc::new(f));
            cone.rows.push(Arc::new(g));
            cone.tags.push(ARTIFICIAL);
            cone.tags.push(ARTIFICIAL);
            basis.push(real as u32);
        }
        // The simplicial start cone: ray i tight on basis \ {i}.
        for i in 0..6 {
            let others: Vec<u32> = (0..6).filter(|&t| t != i).map(|t| basis[t]).collect();
            let mut tight: Tight = others.iter().copied().collect();
            tight.sort_unstable();
            let b: [u32; 5] = others.try_into().expect("five");
            let ray = cone.make_ray(b, &[basis[i]], tight, None);
            cone.rays.push(ray);
        }
        let mut inserted = vec![false; cone.rows.len()];
        for &b in &basis {
            inserted[b as usize] = true;
        }
        cone.insert_all(
            (0..cone.rows.len() as u32)
                .filter(|&h| !inserted[h as usize])
                .collect(),
        );
        Some(cone)
    }

    /// Whether the cone has lineality.
    pub fn has_lineality(&self) -> bool {
        self.lineality.is_some()
    }

    /// A clone with `rows` (tagged `tag`) inserted; only for cones without
    /// lineality (whose rows have full rank, so the result is pointed too).
    pub fn extended(&self, rows: &[Arc<Row>], tag: u16) -> Cone {
        debug_assert!(self.lineality.is_none());
        let mut c = self.clone();
        let first = c.rows.len() as u32;
        for r in rows {
            c.rows.push(r.clone());
            c.tags.push(tag);
        }
        c.insert_all((first..c.rows.len() as u32).collect());
        c
    }

    /// Inserts the rows `left`, the one that cuts off the most rays first
    /// (by the signs of the rays' `f64` values, a heuristic; any order
    /// gives the same cone), until none is left or the cone is empty.
    /// Cutting rays off early keeps the intermediate cones small: on
    /// shards of the shipped portal files this order tests 25–30% fewer
    /// pairs of rays and computes 14–17% fewer signs than the rows' own
    /// order (sorting once by the first cone's rays saves less).
    fn insert_all(&mut self, mut left: SmallVec<[u32; 16]>) {
        while !left.is_empty() && !self.empty {
            let k = self.next_to_insert(&left);
            let h = left.remove(k);
            self.insert(h, &left);
        }
    }

    /// Which of the rows `left` to insert next (an index into it): the one
    /// most rays are negative on by their `f64` values, of those the one
    /// fewest are positive on.
    fn next_to_insert(&self, left: &[u32]) -> usize {
        if left.len() == 1 {
            return 0;
        }
        let cost = |&h: &u32| {
            let a = &self.rows[h as usize].approx;
            let (mut pos, mut neg) = (0u64, 0u64);
            for r in &self.rays {
                let v: f64 = (0..6).map(|j| a[j] * r.approx[j]).sum();
                if v > 0.0 {
                    pos += 1;
                } else if v < 0.0 {
                    neg += 1;
                }
            }
            (u64::MAX - neg, pos)
        };
        (0..left.len())
            .min_by_key(|&i| cost(&left[i]))
            .expect("rows left")
    }

    /// A clone with `rows` (tagged `tag`) inserted, for a cone with a
    /// lineality line `L` when some new row `h` has `h · L ≠ 0` (the
    /// first two portals in parallel planes, say, and a third that is
    /// not): the lineality goes, and `C ∩ {h ≥ 0}` is pointed with extreme
    /// rays `|h · L| r − sgn(h · L) (h · r) L` for the rays `r` of the
    /// pointed part (tight on `r`'s real rows and on `h`; their bases are
    /// `r`'s with the artificial row replaced by `h`) and `sgn(h · L) L`
    /// (tight on every earlier row). The other new rows are then inserted
    /// as usual. `None` when every new row vanishes on `L` (the lineality
    /// stays: build the cone again) or the pointed part is empty.
    pub fn extended_past_lineality(&self, rows: &[Arc<Row>], tag: u16) -> Option<Cone> {
        let l = self.lineality.as_ref()?;
        if self.empty {
            return None;
        }
        let hk = rows
            .iter()
            .position(|r| !num_traits::Zero::is_zero(&exact::dot(&r.exact, &l[..], 6)))?;
        // the artificial rows are the last ones
        let real = self
            .tags
            .iter()
            .position(|&t| t == ARTIFICIAL)
            .unwrap_or(self.rows.len());
        debug_assert!(self.tags[real..].iter().all(|&t| t == ARTIFICIAL));
        let mut c = Cone {
            rows: self.rows[..real].to_vec(),
            tags: self.tags[..real].to_vec(),
            rays: Vec::with_capacity(self.rays.len() + 1),
            lineality: None,
            empty: false,
        };
        for r in rows {
            c.rows.push(r.clone());
            c.tags.push(tag);
        }
        let h = (real + hk) as u32;
        for r in &self.rays {
            // `h` comes after every earlier row: the set stays sorted
            let mut tight: Tight = r
                .tight
                .iter()
                .copied()
                .filter(|&t| (t as usize) < real)
                .collect();
            tight.push(h);
            let basis = r.basis.map(|b| if b as usize >= real { h } else { b });
            let refs: SmallVec<[u32; 8]> = (0..real as u32)
                .filter(|k| r.tight.binary_search(k).is_err())
                .take(8)
                .collect();
            assert!(
                !refs.is_empty(),
                "a ray of the pointed part is tight on a real row of rank 5"
            );
            c.rays.push(c.make_ray(basis, &refs, tight, None));
        }
        let basis: [u32; 5] = c
            .independent(0..real as u32, 5)
            .expect("the rows of a cone with lineality have rank 5")
            .try_into()
            .expect("five");
        c.rays
            .push(c.make_ray(basis, &[h], (0..real as u32).collect(), None));
        c.insert_all(
            (0..rows.len())
                .filter(|&k| k != hk)
                .map(|k| (real + k) as u32)
                .collect(),
        );
        Some(c)
    }

    /// Up to `want` independent rows among `cands` (guided by `f64`
    /// Gram–Schmidt, verified exactly). `None` if the rank is smaller.
    fn independent(
        &self,
        cands: impl Iterator<Item = u32> + Clone,
        want: usize,
    ) -> Option<Vec<u32>> {
        let guess = {
            let mut chosen: Vec<u32> = Vec::new();
            let mut q: Vec<[f64; 6]> = Vec::new();
            // Largest residual first, greedily.
            let all: Vec<u32> = cands.clone().collect();
            let mut res: Vec<[f64; 6]> = all
                .iter()
                .map(|&i| {
                    let a = self.rows[i as usize].approx;
                    let n = norm(&a);
                    if n > 0.0 {
                        a.map(|v| v / n)
                    } else {
                        a
                    }
                })
                .collect();
            let _ = &mut q;
            for _ in 0..want {
                let best = (0..all.len())
                    .filter(|&i| !chosen.contains(&all[i]))
                    .max_by(|&a, &b| norm(&res[a]).total_cmp(&norm(&res[b])))?;
                let nb = norm(&res[best]);
                if nb.is_nan() || nb <= 1e-12 {
                    break;
                }
                chosen.push(all[best]);
                let qv = res[best].map(|v| v / nb);
                for r in res.iter_mut() {
                    let d: f64 = r.iter().zip(&qv).map(|(a, b)| a * b).sum();
                    for k in 0..6 {
                        r[k] -= d * qv[k];
                    }
                }
            }
            chosen
        };
        if guess.len() == want && self.rank_is_full(&guess) {
            let mut g = guess;
            g.sort_unstable();
            return Some(g);
        }
        // Exact greedy.
        if let Some((k, _)) = self.greedy_fixed(cands.clone(), 0, want) {
            return (k.len() == want).then_some(k);
        }
        let mut chosen: Vec<u32> = Vec::new();
        for i in cands {
            chosen.push(i);
            if !self.exact_independent(&chosen) {
                chosen.pop();
            }
            if chosen.len() == want {
                return Some(chosen);
            }
        }
        None
    }

    /// The exact greedy choice of independent rows among `cands` (the first
    /// `forced` kept untested) in fixed width ([`fixed::greedy_independent`]),
    /// when every candidate has a fixed-width copy.
    fn greedy_fixed(
        &self,
        cands: impl Iterator<Item = u32>,
        forced: usize,
        want: usize,
    ) -> Option<(Vec<u32>, Option<Exact>)> {
        let ids: SmallVec<[u32; 16]> = cands.collect();
        let ents: SmallVec<[&[fixed::Entry; 6]; 16]> = ids
            .iter()
            .map(|&k| self.rows[k as usize].ent.as_ref())
            .collect::<Option<_>>()?;
        let (kept, cross) = fixed::greedy_independent(&ents, forced, want)?;
        let exact = cross.map(|x| {
            let basis: [&[fixed::Entry; 6]; 5] = std::array::from_fn(|i| ents[kept[i]]);
            Exact::of_wide(fixed::cross_bits(&basis), &x)
        });
        Some((kept.into_iter().map(|i| ids[i]).collect(), exact))
    }

    /// Whether the given rows (at most 6) are linearly independent, exactly.
    fn rank_is_full(&self, rows_: &[u32]) -> bool {
        if rows_.len() == 5 {
            return self.cross_nonzero(rows_);
        }
        if rows_.len() == 6 {
            // det ≠ 0 iff cross of the first five is non-zero and the sixth is
            // not orthogonal to it.
            if !self.cross_nonzero(&rows_[..5]) {
                return self.exact_independent(rows_);
            }
            let b: [u32; 5] = rows_[..5].try_into().expect("five");
            let (c, p, filt) = self.approx_cross(&b);
            let k = &self.rows[rows_[5] as usize];
            if filt && k.filter {
                if let Some(s) = filter::sign_dot(&k.approx, &k.mag, &c, &p, 6) {
                    return s != Sign::Zero;
                }
            }
            return self.exact_independent(rows_);
        }
        self.exact_independent(rows_)
    }

    fn exact_rank(&self, rows_: &[u32]) -> usize {
        let rows: Vec<&[BigInt; 6]> = rows_
            .iter()
            .map(|&k| &self.rows[k as usize].exact)
            .collect();
        exact::rank(&rows, 6)
    }

    /// Whether the given rows (at most 6) are linearly independent,
    /// exactly: in fixed width ([`fixed::independent`]) when every row has
    /// a fixed-width copy, else by the big-integer rank.
    fn exact_independent(&self, rows_: &[u32]) -> bool {
        let ents: Option<SmallVec<[&[fixed::Entry; 6]; 6]>> = rows_
            .iter()
            .map(|&k| self.rows[k as usize].ent.as_ref())
            .collect();
        if let Some(ind) = ents.and_then(|e| fixed::independent(&e)) {
            return ind;
        }
        self.exact_rank(rows_) == rows_.len()
    }

    fn cross_nonzero(&self, rows_: &[u32]) -> bool {
        self.cross_check(rows_).0
    }

    /// Whether the cross product of five rows is non-zero, and the exact
    /// product when the filter could not tell (for reuse).
    fn cross_check(&self, rows_: &[u32]) -> (bool, Option<Exact>) {
        let b: [u32; 5] = rows_.try_into().expect("five");
        let (c, p, filt) = self.approx_cross(&b);
        if filt && (0..6).any(|j| c[j].abs() > filter::K * p[j] + filter::TINY) {
            return (true, None);
        }
        let e = self.raw_exact(&b);
        (!e.is_zero(), Some(e))
    }

    fn approx_cross(&self, b: &[u32; 5]) -> ([f64; 6], [f64; 6], bool) {
        let rows: [&[f64; 6]; 5] = std::array::from_fn(|k| &self.rows[b[k] as usize].approx);
        let mags: [&[f64; 6]; 5] = std::array::from_fn(|k| &self.rows[b[k] as usize].mag);
        let filt = b.iter().all(|&i| self.rows[i as usize].filter);
        let (c, p) = filter::cross(&rows, &mags, 6);
        (c, p, filt)
    }

    /// The exact cross product of the rows `b` (not oriented).
    fn raw_exact(&self, b: &[u32; 5]) -> Exact {
        Exact::cross(&std::array::from_fn(|i| &*self.rows[b[i] as usize]))
    }

    /// The ray with tight rows `basis` (five independent rows), oriented so
    /// that it is positive on the rows `refs` (all strictly positive on the
    /// ray; the first one decided by the filter orients it, else `refs[0]`
    /// exactly).
    fn make_ray(&self, basis: [u32; 5], refs: &[u32], tight: Tight, pre: Option<Exact>) -> Ray {
        self.make_ray_oriented(basis, refs, tight, pre, None)
    }

    /// [`Cone::make_ray`], with the orientation given (`Some(negate)`: the
    /// ray is `−cross(basis)` when `negate`) instead of tested.
    fn make_ray_oriented(
        &self,
        basis: [u32; 5],
        refs: &[u32],
        tight: Tight,
        pre: Option<Exact>,
        known: Option<bool>,
    ) -> Ray {
        let (c, p, filt) = self.approx_cross(&basis);
        let k = &self.rows[refs[0] as usize];
        // an exact product already computed is kept whoever orients the ray
        let mut exact_c = pre;
        let s = if let Some(negate) = known {
            Some(if negate {
                Sign::Negative
            } else {
                Sign::Positive
            })
        } else if filt {
            refs.iter().find_map(|&i| {
                let k = &self.rows[i as usize];
                if k.filter {
                    filter::sign_dot(&k.approx, &k.mag, &c, &p, 6)
                } else {
                    None
                }
            })
        } else {
            None
        };
        let s = s.unwrap_or_else(|| {
            let e = exact_c.take().unwrap_or_else(|| self.raw_exact(&basis));
            let s = e.dot_sign(k);
            exact_c = Some(e);
            s
        });
        debug_assert!(s != Sign::Zero, "reference row vanishes on a new ray");
        let negate = s == Sign::Negative;
        let finite = c.iter().chain(p.iter()).all(|v| v.is_finite());
        let ray = Ray {
            basis,
            negate,
            approx: if negate { c.map(|v| -v) } else { c },
            perm: p,
            filter: filt && finite,
            tight,
            exact: OnceLock::new(),
            dd: OnceLock::new(),
            big: OnceLock::new(),
        };
        if let Some(e) = exact_c {
            let _ = ray.exact.set(Arc::new(ExactRay::new(if negate {
                e.negated()
            } else {
                e
            })));
        }
        ray
    }

    /// The exact ray (computed once).
    fn ray_exact<'a>(&self, r: &'a Ray) -> &'a Exact {
        &self.ray_exact_fine(r).v
    }

    /// The exact ray with its rounding (computed once).
    fn ray_exact_fine<'a>(&self, r: &'a Ray) -> &'a ExactRay {
        r.exact.get_or_init(|| {
            let e = self.raw_exact(&r.basis);
            Arc::new(ExactRay::new(if r.negate { e.negated() } else { e }))
        })
    }

    /// The exact ray as big integers (converted once).
    fn ray_big<'a>(&self, r: &'a Ray) -> &'a [BigInt; 6] {
        r.big.get_or_init(|| Arc::new(self.ray_exact(r).to_big()))
    }

    /// The exact sign of `a ⊙ b` for two rays: the ball filter, else fixed
    /// width ([`fixed::side_sign`]), else big integers.
    fn rays_side(&self, a: &Ray, b: &Ray) -> Sign {
        if let (Some(x), Some(y)) = (self.balls(a), self.balls(b)) {
            if let Some(s) = ball_side(&x, &y).sign() {
                return s;
            }
        }
        if let Some(s) = self.ray_exact(a).side_sign(self.ray_exact(b)) {
            return s;
        }
        exact::sign(&Self::side_value_exact(self.ray_big(a), self.ray_big(b)))
    }

    /// The ray's cross product in double-double (computed once; only for
    /// rays with `filter`, whose basis rows all have it).
    fn ray_dd<'a>(&self, r: &'a Ray) -> &'a [(f64, f64); 6] {
        r.dd.get_or_init(|| {
            let hi: [&[f64; 6]; 5] =
                std::array::from_fn(|k| &self.rows[r.basis[k] as usize].approx);
            let lo: [&[f64; 6]; 5] = std::array::from_fn(|k| &self.rows[r.basis[k] as usize].lo);
            let c = filter::cross6_dd(&hi, &lo);
            Arc::new(if r.negate {
                c.map(|(h, l)| (-h, -l))
            } else {
                c
            })
        })
    }

    /// The exact sign of `row_k · r`: the filter of the ray's `f64` cross
    /// product, then of its double-double one, else of the exact ray's
    /// rounding (computing the exact ray once), else the exact product.
    /// Once the exact ray is known its rounding comes first.
    fn sign(&self, k: u32, r: &Ray) -> Sign {
        let row = &self.rows[k as usize];
        if row.filter && r.filter && r.exact.get().is_none() {
            if let Some(s) = filter::sign_dot(&row.approx, &row.mag, &r.approx, &r.perm, 6) {
                return s;
            }
            // A structural zero: each term of `row · r` has an exactly zero
            // factor. A filtered row's magnitude is zero only at its zero
            // entries, and a ray's permanent (sums of products of those
            // magnitudes, at least `2⁻⁹⁹⁵` each, so no underflow) only at
            // entries whose every expansion term has one (1 in 6 of the
            // exact zeros on `start.prt`).
            if (0..6).all(|j| row.mag[j] == 0.0 || r.perm[j] == 0.0) {
                return Sign::Zero;
            }
            let d = self.ray_dd(r);
            if let Some(s) = filter::sign_dot_dd(&row.approx, &row.lo, &row.mag, d, &r.perm) {
                return s;
            }
        }
        let e = self.ray_exact_fine(r);
        if row.filter {
            if let Some(s) = filter::sign_dot_fine(&row.approx, &row.mag, &e.fine) {
                return s;
            }
        }
        e.v.dot_sign(row)
    }

    /// A basis of 5 independent rows among `common ∪ {h}`, containing `h`.
    fn choose_basis(&self, common: &[u32], h: u32) -> ([u32; 5], Option<Exact>) {
        // Numerically guided greedy choice.
        let unit = |i: u32| {
            let a = self.rows[i as usize].approx;
            let n = norm(&a);
            if n > 0.0 {
                a.map(|v| v / n)
            } else {
                a
            }
        };
        let mut chosen: SmallVec<[u32; 5]> = SmallVec::new();
        chosen.push(h);
        let mut qs: SmallVec<[[f64; 6]; 5]> = SmallVec::new();
        qs.push(unit(h));
        for &c in common {
            if chosen.len() == 5 {
                break;
            }
            let mut r = unit(c);
            for qv in &qs {
                let d: f64 = r.iter().zip(qv).map(|(a, b)| a * b).sum();
                for k in 0..6 {
                    r[k] -= d * qv[k];
                }
            }
            let n = norm(&r);
            if n > 1e-9 {
                chosen.push(c);
                qs.push(r.map(|v| v / n));
            }
        }
        if chosen.len() == 5 {
            if let (true, e) = self.cross_check(&chosen) {
                return (chosen[..].try_into().expect("five"), e);
            }
        }
        // Exact greedy.
        if let Some((k, e)) =
            self.greedy_fixed(std::iter::once(h).chain(common.iter().copied()), 1, 5)
        {
            return (
                k.try_into()
                    .expect("an edge's tight rows and h have rank 5"),
                e,
            );
        }
        let mut chosen: Vec<u32> = vec![h];
        for &c in common {
            chosen.push(c);
            if !self.exact_independent(&chosen) {
                chosen.pop();
            }
            if chosen.len() == 5 {
                break;
            }
        }
        (
            chosen
                .try_into()
                .expect("an edge's tight rows and h have rank 5"),
            None,
        )
    }

    /// An inserted real row (any but `h` and the rows `pending` insertion)
    /// that is a multiple of real row `h`, and whether the factor is
    /// positive (exactly; rows of one line are common: portals of a cell
    /// share edges, and a clip edge often lies on one).
    fn duplicate_of(&self, h: u32, pending: &[u32]) -> Option<(u32, bool)> {
        if self.tags[h as usize] == ARTIFICIAL {
            return None;
        }
        let row = &self.rows[h as usize];
        let u = row.unit;
        if u == [0.0; 6] {
            return None;
        }
        (0..self.rows.len() as u32).find_map(|k| {
            if k == h || self.tags[k as usize] == ARTIFICIAL {
                return None;
            }
            let o = &self.rows[k as usize].unit;
            let d: f64 = (0..6).map(|j| (o[j] - u[j]).abs()).sum();
            let e: f64 = (0..6).map(|j| (o[j] + u[j]).abs()).sum();
            if !(d < 1e-6 || e < 1e-6) || pending.contains(&k) {
                return None;
            }
            exact::proportional(&row.exact, &self.rows[k as usize].exact)
                .map(|positive| (k, positive))
        })
    }

    /// Inserts row `h`.
    fn insert(&mut self, h: u32, pending: &[u32]) {
        if let Some((k, positive)) = self.duplicate_of(h, pending) {
            // `h = λ a_k`: zero exactly where `a_k` is; for `λ > 0` nothing
            // else changes, for `λ < 0` the cone shrinks to its face tight
            // on `a_k` (every other ray is strictly negative on `h`).
            self.rays.retain_mut(|r| {
                if r.tight.binary_search(&k).is_ok() {
                    insert_sorted(&mut r.tight, h);
                    true
                } else {
                    positive
                }
            });
            if self.rays.is_empty() {
                self.empty = true;
            }
            return;
        }
        let signs: SmallVec<[Sign; 64]> = self.rays.iter().map(|r| self.sign(h, r)).collect();
        if !signs.contains(&Sign::Negative) {
            for (r, &s) in self.rays.iter_mut().zip(&signs) {
                if s == Sign::Zero {
                    insert_sorted(&mut r.tight, h);
                }
            }
            return;
        }
        let pos: SmallVec<[usize; 64]> = (0..signs.len())
            .filter(|&i| signs[i] == Sign::Positive)
            .collect();
        let neg: SmallVec<[usize; 64]> = (0..signs.len())
            .filter(|&i| signs[i] == Sign::Negative)
            .collect();
        let mut created = Vec::new();
        let adjacent = self.adjacency();
        for &p in &pos {
            for &m in &neg {
                if !self.adjacent(&adjacent, p, m) {
                    continue;
                }
                let common = intersect(&self.rays[p].tight, &self.rays[m].tight);
                // Rows tight on exactly one of the two rays are strictly
                // positive on the new one (`α p + β m`, `α, β > 0`).
                let mut refs: SmallVec<[u32; 8]> = SmallVec::new();
                for (a, b) in [(p, m), (m, p)] {
                    for &t in &self.rays[a].tight {
                        if refs.len() < 8 && self.rays[b].tight.binary_search(&t).is_err() {
                            refs.push(t);
                        }
                    }
                }
                assert!(
                    !refs.is_empty(),
                    "adjacent extreme rays have incomparable tight sets"
                );
                // Four rows of either ray's basis tight on both are
                // independent and zero on both rays, and `h` is not zero on
                // them: a basis of the new ray with no test.
                //
                // Its orientation follows with no arithmetic either. Say
                // `a`'s basis is `(b_0, …, b_4)`, `t = b_j` the row not tight
                // on the other ray, `B` the other four in order, and the new
                // basis `(B, h)`; `cross(rows) · x = det[rows; x]`. Then
                // `cross(B, h) · t = det[B, h, t] = −det[B, t, h]
                // = (−1)^(j+1) cross(b) · h`, where `cross(b) = ±a` by `a`'s
                // orientation and `a · h` is positive for `p`, negative for
                // `m`; and `t` is positive on the new ray (`t · a = 0`, `t`
                // positive on the other ray).
                let within = |a: &Ray, a_sign: i32| -> Option<([u32; 5], bool)> {
                    let mut b = [h; 5];
                    let mut n = 0;
                    let mut j = 0;
                    for (i, &t) in a.basis.iter().enumerate() {
                        if common.binary_search(&t).is_ok() {
                            if n < 4 {
                                b[n] = t;
                            }
                            n += 1;
                        } else {
                            j = i;
                        }
                    }
                    let s =
                        if j % 2 == 0 { -1 } else { 1 } * if a.negate { -1 } else { 1 } * a_sign;
                    (n == 4).then_some((b, s < 0))
                };
                let ray = match within(&self.rays[p], 1).or_else(|| within(&self.rays[m], -1)) {
                    Some((basis, negate)) => {
                        let mut tight = common;
                        insert_sorted(&mut tight, h);
                        self.make_ray_oriented(basis, &refs, tight, None, Some(negate))
                    }
                    None => {
                        let (basis, pre) = self.choose_basis(&common, h);
                        let mut tight = common;
                        insert_sorted(&mut tight, h);
                        self.make_ray(basis, &refs, tight, pre)
                    }
                };
                debug_assert!(
                    self.sign(refs[0], &ray) == Sign::Positive,
                    "a new ray is positive on the rows tight on one end only"
                );
                created.push(ray);
            }
        }
        // In place: the rays not cut off, in order, then the new ones.
        let mut signs = signs.into_iter();
        self.rays
            .retain_mut(|r| match signs.next().expect("a sign per ray") {
                Sign::Negative => false,
                Sign::Zero => {
                    insert_sorted(&mut r.tight, h);
                    true
                }
                Sign::Positive => true,
            });
        self.rays.extend(created);
        if self.rays.is_empty() {
            self.empty = true;
        }
    }

    fn balls(&self, r: &Ray) -> Option<[Ball; 6]> {
        if !r.filter {
            return None;
        }
        Some(std::array::from_fn(|j| Ball {
            m: r.approx[j],
            r: filter::K * r.perm[j] + filter::TINY,
        }))
    }

    /// Exact sign of `x ⊙ y` for rays (or the lineality vector).
    fn side_sign(
        &self,
        a: Option<[Ball; 6]>,
        b: Option<[Ball; 6]>,
        ea: &dyn Fn() -> [BigInt; 6],
        eb: &dyn Fn() -> [BigInt; 6],
    ) -> Sign {
        if let (Some(x), Some(y)) = (a, b) {
            if let Some(s) = ball_side(&x, &y).sign() {
                return s;
            }
        }
        let (x, y) = (ea(), eb());
        exact::sign(&exact::dot(&x, &jmap(&y), 6))
    }

    fn side_value_exact(x: &[BigInt; 6], y: &[BigInt; 6]) -> BigInt {
        exact::dot(x, &jmap(y), 6)
    }

    /// Decides whether a genuine line exists under the convention `lines`
    /// (see the module documentation).
    pub fn decide(&self, lines: Lines) -> Decision {
        self.decide_with(lines, true)
    }

    /// [`Cone::decide`], with candidate points built from the rays' `f64`
    /// cross products as they are when `precise` is false (cheaper: no
    /// exact vector is rounded; the decision itself is the same, only the
    /// candidates may be poorer, so callers retry with `precise` when none
    /// of them gives an exact witness).
    pub fn decide_with(&self, lines: Lines, precise: bool) -> Decision {
        if self.empty || self.rays.is_empty() {
            return Decision::Hidden;
        }
        let open = lines == Lines::Open;
        let ntags = self
            .tags
            .iter()
            .filter(|&&t| t != ARTIFICIAL)
            .map(|&t| t as usize + 1)
            .max()
            .unwrap_or(0);
        let mut per_tag = vec![0usize; ntags];
        for &t in &self.tags {
            if t != ARTIFICIAL {
                per_tag[t as usize] += 1;
            }
        }
        let genuine = |tight: &[u32]| -> bool {
            let mut c = vec![0usize; ntags];
            for &k in tight {
                let t = self.tags[k as usize];
                if t != ARTIFICIAL {
                    c[t as usize] += 1;
                }
            }
            c.iter().zip(&per_tag).all(|(a, b)| a < b)
        };
        // 2. implicit equalities
        let mut implicit: Tight = self.rays[0].tight.clone();
        for r in &self.rays[1..] {
            implicit = intersect(&implicit, &r.tight);
        }
        if !genuine(&implicit) {
            return Decision::Hidden;
        }
        // Open: any implicit equality (of a real row) leaves `int C` empty.
        if open
            && implicit
                .iter()
                .any(|&k| self.tags[k as usize] != ARTIFICIAL)
        {
            return Decision::Hidden;
        }
        // The rays as unit `f64` vectors and their mean, for candidate
        // points only (rounding a ray from its exact vector is costly, and
        // hidden cones need none).
        let lazy_units: OnceCell<(Vec<[f64; 6]>, [f64; 6])> = OnceCell::new();
        let units_mean = || {
            lazy_units.get_or_init(|| {
                let units: Vec<[f64; 6]> = self
                    .rays
                    .iter()
                    .map(|r| {
                        if precise {
                            self.unit(r)
                        } else {
                            Self::unit_fast(r).unwrap_or_else(|| self.unit(r))
                        }
                    })
                    .collect();
                let mut mean = [0.0; 6];
                for u in &units {
                    for k in 0..6 {
                        mean[k] += u[k] / units.len() as f64;
                    }
                }
                (units, mean)
            })
        };
        // 3. lineality
        if let Some(l) = &self.lineality {
            let lapprox = Row::approx_point(l);
            let lb: [Ball; 6] = std::array::from_fn(|j| Ball {
                m: lapprox[j],
                r: lapprox[j].abs() * (4.0 / 9007199254740992.0),
            });
            let any = self.rays.iter().any(|r| {
                self.side_sign(
                    self.balls(r),
                    Some(lb),
                    &|| self.ray_big(r).clone(),
                    &|| (**l).clone(),
                ) != Sign::Zero
            });
            if any {
                // x + t L with q = 0: t = −q(x) / (2 x⊙L), for x the mean
                // and (open lines) as further candidates for thin cones
                // the points halfway from it to each ray (all in the
                // relative interior of `C'`).
                let (units, mean) = units_mean();
                let mean = *mean;
                let mut xs = Vec::new();
                let halfway = units
                    .iter()
                    .filter(|_| open)
                    .map(|u| -> [f64; 6] { std::array::from_fn(|k| 0.5 * (mean[k] + u[k])) });
                for y in std::iter::once(mean).chain(halfway) {
                    let sl = side_approx(&y, &lapprox);
                    let t = -q_approx(&y) / (2.0 * sl);
                    if t.is_finite() {
                        xs.push(std::array::from_fn(|k| y[k] + t * lapprox[k]));
                    }
                }
                return Decision::Visible(xs, Vec::new());
            }
        }
        // 4. signs of q at rays and inside edges; the filtered signs first
        // (both signs among them settle it with no exact vector)
        let qf: SmallVec<[Option<Sign>; 32]> = self
            .rays
            .iter()
            .map(|r| self.balls(r).and_then(|b| ball_side(&b, &b).sign()))
            .collect();
        let pf = qf.iter().position(|&s| s == Some(Sign::Positive));
        let mf = qf.iter().position(|&s| s == Some(Sign::Negative));
        if let (Some(p), Some(m)) = (pf, mf) {
            let (units, mean) = units_mean();
            let mut xs = interior_roots(mean, units);
            xs.push(crossing(&units[p], &units[m], mean));
            return Decision::Visible(xs, Vec::new());
        }
        let qs: Vec<Sign> = self
            .rays
            .iter()
            .zip(&qf)
            .map(|(r, s)| s.unwrap_or_else(|| self.rays_side(r, r)))
            .collect();
        let posv = (0..qs.len()).find(|&i| qs[i] == Sign::Positive);
        let negv = (0..qs.len()).find(|&i| qs[i] == Sign::Negative);
        if let (Some(p), Some(m)) = (posv, negv) {
            let (units, mean) = units_mean();
            let mut xs = interior_roots(mean, units);
            xs.push(crossing(&units[p], &units[m], mean));
            return Decision::Visible(xs, Vec::new());
        }
        // Edges: interior signs and zeros.
        let mut zeros: Vec<([f64; 6], Tight2)> = Vec::new();
        for (i, &s) in qs.iter().enumerate() {
            if s == Sign::Zero && genuine(&self.rays[i].tight) {
                zeros.push((units_mean().0[i], self.rays[i].tight.to_vec()));
            }
        }
        // A point of each sign of `q`: a ray's when there is one, else the
        // first found inside an edge, as the edge's rays `a`, `b` and the
        // rule for `t` in `u_a + t u_b` (see `edge_point`; built only when
        // both signs are found).
        type TOf = fn(f64, f64, f64) -> f64;
        let edge_point = |a: usize, b: usize, t_of: TOf| -> [f64; 6] {
            let units = &units_mean().0;
            let (ua, ub) = (&units[a], &units[b]);
            let t = t_of(q_approx(ua), q_approx(ub), side_approx(ua, ub));
            std::array::from_fn(|k| ua[k] + t * ub[k])
        };
        let mut pos_at: Option<(usize, usize, TOf)> = None;
        let mut neg_at: Option<(usize, usize, TOf)> = None;
        let n = self.rays.len();
        let adjacent = self.adjacency();
        for a in 0..n {
            for b in a + 1..n {
                if !self.adjacent(&adjacent, a, b) {
                    continue;
                }
                let common = intersect(&self.rays[a].tight, &self.rays[b].tight);
                let (ra, rb) = (&self.rays[a], &self.rays[b]);
                let bs = self.rays_side(ra, rb);
                // q(u + t w) = q(u) + 2 t (u⊙w) + t² q(w) for t > 0: which
                // signs it takes inside the edge, a sample point (the rule
                // for `t` from approximate q(u), q(w), u⊙w), and whether it
                // touches zero there.
                let mut inside: Option<(Sign, TOf)> = None;
                let mut touch = false;
                match (qs[a], qs[b]) {
                    (Sign::Zero, Sign::Zero) => {
                        if bs == Sign::Zero {
                            touch = true;
                        } else {
                            inside = Some((bs, |_, _, _| 1.0));
                        }
                    }
                    (Sign::Zero, s) => {
                        if bs != Sign::Zero && bs != s {
                            inside = Some((bs, |_, qub, sab| (-sab / qub).abs().max(1e-300)));
                        }
                    }
                    (s, Sign::Zero) => {
                        if bs != Sign::Zero && bs != s {
                            // near w: u + t w with t large
                            inside = Some((bs, |qua, _, sab| (-2.0 * qua / sab).abs() * 4.0 + 1.0));
                        }
                    }
                    (s, _) => {
                        if bs != Sign::Zero && bs != s {
                            match self.disc_sign(ra, rb) {
                                Sign::Positive => {
                                    inside = Some((bs, |_, qub, sab| (-sab / qub).abs()));
                                }
                                Sign::Zero => touch = true,
                                Sign::Negative => {}
                            }
                        }
                    }
                }
                if let Some((s, t_of)) = inside {
                    match s {
                        Sign::Positive => {
                            pos_at.get_or_insert((a, b, t_of));
                        }
                        Sign::Negative => {
                            neg_at.get_or_insert((a, b, t_of));
                        }
                        Sign::Zero => {}
                    }
                    let found = |v: Option<usize>, at: Option<(usize, usize, TOf)>| {
                        v.is_some() || at.is_some()
                    };
                    if found(posv, pos_at) && found(negv, neg_at) {
                        let point = |v: Option<usize>, at: Option<(usize, usize, TOf)>| match v {
                            Some(i) => units_mean().0[i],
                            None => {
                                let (a, b, t_of) = at.expect("found");
                                edge_point(a, b, t_of)
                            }
                        };
                        let (p, m) = (point(posv, pos_at), point(negv, neg_at));
                        let mean = &units_mean().1;
                        let mut xs = interior_roots(mean, &[p, m]);
                        xs.push(crossing(&p, &m, mean));
                        return Decision::Visible(xs, Vec::new());
                    }
                }
                if touch && genuine(&common) {
                    let units = &units_mean().0;
                    zeros.push((edge_root(&units[a], &units[b]), common.to_vec()));
                }
            }
        }
        // 5. Open: no sign change on the skeleton, so none on `C`.
        if open {
            return Decision::Hidden;
        }
        if zeros.is_empty() {
            // A genuine zero strictly inside a totally isotropic face.
            if let Some(z) = self.isotropic_zero(&qs, &units_mean().0, &genuine) {
                zeros.push(z);
            }
        }
        if zeros.is_empty() {
            Decision::Hidden
        } else {
            let (xs, ts): (Vec<[f64; 6]>, Vec<Tight2>) = zeros.into_iter().unzip();
            Decision::Visible(xs, ts)
        }
    }

    /// The bit sets of the combinatorial adjacency test ([`Adjacency`]),
    /// `None` when the rows do not fit.
    fn adjacency(&self) -> Option<Adjacency> {
        (self.rows.len() <= 64 * BITS_WORDS).then(|| Adjacency {
            words: self.rows.len().div_ceil(64).max(1),
            tight: self.rays.iter().map(|r| bits_of(&r.tight)).collect(),
            bases: self.rays.iter().map(|r| bits_of(&r.basis)).collect(),
        })
    }

    /// Whether rays `a` and `b` are adjacent ([`Adjacency`]), by `bits`
    /// when given, else by the sorted tight sets.
    #[inline(always)]
    fn adjacent(&self, bits: &Option<Adjacency>, a: usize, b: usize) -> bool {
        match bits {
            Some(bits) => bits.test(a, b),
            None => self.adjacent_sorted(a, b),
        }
    }

    /// [`Cone::adjacent`] by the sorted tight sets.
    fn adjacent_sorted(&self, a: usize, b: usize) -> bool {
        let common = intersect(&self.rays[a].tight, &self.rays[b].tight);
        common.len() >= 4
            && !self
                .rays
                .iter()
                .enumerate()
                .any(|(i, r)| i != a && i != b && is_subset(&common, &r.tight))
    }

    /// The ray's `f64` cross product as a unit vector, however many digits
    /// cancellation left it ([`Cone::unit`] rounds from the exact vector
    /// when they are too few); `None` if it is not usable.
    fn unit_fast(r: &Ray) -> Option<[f64; 6]> {
        let n = norm(&r.approx);
        (r.filter && n.is_finite() && n > 0.0).then(|| r.approx.map(|x| x / n))
    }

    /// The ray's direction as a unit `f64` vector in the filters' scaled
    /// coordinates, accurate to a few units in the last place: its `f64`
    /// cross product when the error bound allows, else rounded from the
    /// exact vector (the `f64` product can lose every digit to
    /// cancellation, and candidate witness lines built from it then miss
    /// the cone).
    fn unit(&self, r: &Ray) -> [f64; 6] {
        let n = norm(&r.approx);
        let err = r
            .perm
            .iter()
            .map(|p| filter::K * p + filter::TINY)
            .fold(0.0f64, f64::max);
        let v = if r.filter && n.is_finite() && err <= 1e-12 * n {
            r.approx
        } else {
            self.ray_exact_fine(r).fine
        };
        let n = norm(&v);
        v.map(|x| x / n)
    }

    /// Case 5's search for a genuine zero of `q` strictly inside a face of
    /// `C` whose rays span a totally isotropic space (see the module
    /// documentation): a set `S` of rays with `q = 0` and pairwise
    /// `r ⊙ s = 0` whose common tight set is genuine. Then `x = Σ_S r` has
    /// `q(x) = Σ 2 r ⊙ s = 0`, is not zero (`C` is pointed), and is tight on
    /// exactly the rows tight on every ray of `S` (every row is `≥ 0` on
    /// every ray): a genuine real line. Common tight sets shrink as `S`
    /// grows and genuineness only needs them small, so the maximal such
    /// sets (maximal cliques of the orthogonality graph on the zero rays,
    /// Bron–Kerbosch with pivoting) are the ones to test. Returns the
    /// point (approximate) and its tight set.
    fn isotropic_zero(
        &self,
        qs: &[Sign],
        units: &[[f64; 6]],
        genuine: &dyn Fn(&[u32]) -> bool,
    ) -> Option<([f64; 6], Tight2)> {
        let z: Vec<usize> = (0..qs.len()).filter(|&i| qs[i] == Sign::Zero).collect();
        if z.len() < 3 {
            // Rays and edges were tested already.
            return None;
        }
        let n = z.len();
        let mut adj = vec![vec![false; n]; n];
        for a in 0..n {
            for b in a + 1..n {
                let (ra, rb) = (&self.rays[z[a]], &self.rays[z[b]]);
                let s = self.rays_side(ra, rb);
                adj[a][b] = s == Sign::Zero;
                adj[b][a] = adj[a][b];
            }
        }
        let mut found: Option<Vec<usize>> = None;
        bron_kerbosch(
            &adj,
            &mut Vec::new(),
            (0..n).collect(),
            Vec::new(),
            &mut |clique| {
                if clique.len() < 3 {
                    return false;
                }
                let mut t = self.rays[z[clique[0]]].tight.clone();
                for &c in &clique[1..] {
                    t = intersect(&t, &self.rays[z[c]].tight);
                }
                if genuine(&t) {
                    found = Some(clique.to_vec());
                    true
                } else {
                    false
                }
            },
        );
        let clique = found?;
        let mut x = [0.0; 6];
        let mut t = self.rays[z[clique[0]]].tight.clone();
        for &c in &clique {
            for k in 0..6 {
                x[k] += units[z[c]][k];
            }
            t = intersect(&t, &self.rays[z[c]].tight);
        }
        Some((x, t.to_vec()))
    }

    fn disc_sign(&self, a: &Ray, b: &Ray) -> Sign {
        if let (Some(x), Some(y)) = (self.balls(a), self.balls(b)) {
            let side = |x: &[Ball; 6], y: &[Ball; 6]| {
                let j = jmap(y);
                let mut acc = Ball::exact(0.0);
                for i in 0..6 {
                    acc = acc.plus(x[i].times(j[i]));
                }
                acc
            };
            let uw = side(&x, &y);
            let uu = side(&x, &x);
            let ww = side(&y, &y);
            if let Some(s) = uw.times(uw).minus(uu.times(ww)).sign() {
                return s;
            }
        }
        let (x, y) = (self.ray_big(a), self.ray_big(b));
        let uw = Self::side_value_exact(x, y);
        let uu = Self::side_value_exact(x, x);
        let ww = Self::side_value_exact(y, y);
        exact::sign(&(&uw * &uw - uu * ww))
    }
}

/// `x ⊙ y` in ball arithmetic (the filter of the side signs).
fn ball_side(x: &[Ball; 6], y: &[Ball; 6]) -> Ball {
    let j = jmap(y);
    let mut acc = Ball::exact(0.0);
    for i in 0..6 {
        acc = acc.plus(x[i].times(j[i]));
    }
    acc
}

/// Bron–Kerbosch with pivoting over the graph `adj`: calls `visit` on
/// every maximal clique until it returns true (then returns true).
fn bron_kerbosch(
    adj: &[Vec<bool>],
    r: &mut Vec<usize>,
    p: Vec<usize>,
    x: Vec<usize>,
    visit: &mut dyn FnMut(&[usize]) -> bool,
) -> bool {
    if p.is_empty() && x.is_empty() {
        return visit(r);
    }
    let pivot = p
        .iter()
        .chain(&x)
        .copied()
        .max_by_key(|&u| p.iter().filter(|&&v| adj[u][v]).count())
        .expect("p or x is not empty");
    let mut p = p;
    let mut x = x;
    let cands: Vec<usize> = p.iter().copied().filter(|&v| !adj[pivot][v]).collect();
    for v in cands {
        let np: Vec<usize> = p.iter().copied().filter(|&w| adj[v][w]).collect();
        let nx: Vec<usize> = x.iter().copied().filter(|&w| adj[v][w]).collect();
        r.push(v);
        if bron_kerbosch(adj, r, np, nx, visit) {
            return true;
        }
        r.pop();
        p.retain(|&w| w != v);
        x.push(v);
    }
    false
}

/// A point where `q` vanishes between `p` (q > 0) and `m` (q < 0), nudged
/// toward `mean` (construction).
fn crossing(p: &[f64; 6], m: &[f64; 6], mean: &[f64; 6]) -> [f64; 6] {
    let nudge = |x: &[f64; 6]| -> [f64; 6] { std::array::from_fn(|k| x[k] + 1e-3 * mean[k]) };
    let (mut a, mut b) = (nudge(p), nudge(m));
    if !(q_approx(&a) > 0.0 && q_approx(&b) < 0.0) {
        a = *p;
        b = *m;
    }
    let (qa, qb) = (q_approx(&a), q_approx(&b));
    if qa < 0.0 && qb > 0.0 {
        std::mem::swap(&mut a, &mut b);
    }
    let mut lo = 0.0f64;
    let mut hi = 1.0f64;
    for _ in 0..80 {
        let t = 0.5 * (lo + hi);
        let x: [f64; 6] = std::array::from_fn(|k| a[k] + t * (b[k] - a[k]));
        if q_approx(&x) > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
    }
    let t = 0.5 * (lo + hi);
    std::array::from_fn(|k| a[k] + t * (b[k] - a[k]))
}

/// Points where `q` vanishes on the segments from `mean` (a point of the
/// cone's relative interior) to those of `targets` where `q` has the other
/// sign, nearest `mean` first (constructions: their segments lie in the
/// relative interior but for the far end, so these points are as deep in
/// the cone as the segments allow). Empty when `q(mean)` is zero or no
/// target has the other sign; `mean` itself first when `q(mean)` is tiny.
fn interior_roots(mean: &[f64; 6], targets: &[[f64; 6]]) -> Vec<[f64; 6]> {
    let qm = q_approx(mean);
    let mut out: Vec<(f64, [f64; 6])> = Vec::new();
    if qm == 0.0 {
        return vec![*mean];
    }
    for r in targets {
        let qr = q_approx(r);
        if qr * qm >= 0.0 || qr.is_nan() {
            continue;
        }
        // q(mean + t (r − mean)) for t in [0, 1]: bisection.
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..80 {
            let t = 0.5 * (lo + hi);
            let x: [f64; 6] = std::array::from_fn(|k| mean[k] + t * (r[k] - mean[k]));
            if (q_approx(&x) > 0.0) == (qm > 0.0) {
                lo = t;
            } else {
                hi = t;
            }
        }
        let t = 0.5 * (lo + hi);
        out.push((t, std::array::from_fn(|k| mean[k] + t * (r[k] - mean[k]))));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.truncate(6);
    out.into_iter().map(|(_, x)| x).collect()
}

/// The root of `q` on the edge `[u, w]` (construction; a double root or any
/// point when the edge lies on the quadric).
fn edge_root(u: &[f64; 6], w: &[f64; 6]) -> [f64; 6] {
    let (qu, qw, b) = (q_approx(u), q_approx(w), side_approx(u, w));
    // q(u + t w) = qu + 2 t b + t² qw; double root t = −b / qw.
    let t = if qw != 0.0 { -b / qw } else { 1.0 };
    let t = if t.is_finite() && t > 0.0 { t } else { 1.0 };
    let _ = qu;
    std::array::from_fn(|k| u[k] + t * w[k])
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::test_stream as stream;

    /// A random big-integer row with entries of `bits` bits (or zero).
    fn row_of(next: &mut impl FnMut() -> u64, bits: u32) -> Row {
        let e: [BigInt; 6] = std::array::from_fn(|_| {
            if next() % 5 == 0 {
                return BigInt::from(0);
            }
            let mut v = BigInt::from(1);
            for _ in 0..bits.saturating_sub(1) {
                v = (v << 1usize) + BigInt::from(next() % 2);
            }
            if next() % 2 == 0 {
                -v
            } else {
                v
            }
        });
        Row::of_real(e)
    }

    /// The extreme rays of `{x : a_k · x ≥ 0}` by brute force: every
    /// 5-subset of rows with a non-zero cross product, oriented both ways,
    /// kept when every row is `≥ 0` on it (distinct up to positive scale).
    fn brute_rays(rows: &[Arc<Row>]) -> Vec<[BigInt; 6]> {
        let n = rows.len();
        let mut out: Vec<[BigInt; 6]> = Vec::new();
        for mask in 0u32..(1 << n) {
            if mask.count_ones() != 5 {
                continue;
            }
            let pick: Vec<&[BigInt; 6]> = (0..n)
                .filter(|&i| mask >> i & 1 == 1)
                .map(|i| &rows[i].exact)
                .collect();
            let c = exact::cross(&pick, 6);
            if c.iter().all(num_traits::Zero::is_zero) {
                continue;
            }
            for v in [c.clone(), c.map(|x| -x)] {
                let inside = rows
                    .iter()
                    .all(|r| exact::sign(&exact::dot(&r.exact, &v, 6)) != Sign::Negative);
                if inside && !out.iter().any(|o| exact::proportional(o, &v) == Some(true)) {
                    out.push(v);
                }
            }
        }
        out
    }

    /// Asserts that `cone` (of `rows`) has exactly the extreme rays of
    /// brute force and their exact tight sets; the number of rays.
    fn assert_brute_rays(cone: &Cone, rows: &[Arc<Row>], case: usize) -> usize {
        let want = brute_rays(rows);
        let got: Vec<[BigInt; 6]> = if cone.empty {
            Vec::new()
        } else {
            cone.rays.iter().map(|r| cone.ray_big(r).clone()).collect()
        };
        assert_eq!(got.len(), want.len(), "case {case}");
        for (r, g) in cone.rays.iter().zip(&got) {
            assert!(
                want.iter().any(|w| exact::proportional(w, g) == Some(true)),
                "case {case}: ray not extreme"
            );
            let tight: Vec<u32> = (0..rows.len() as u32)
                .filter(|&k| num_traits::Zero::is_zero(&exact::dot(&rows[k as usize].exact, g, 6)))
                .collect();
            assert_eq!(r.tight.to_vec(), tight, "case {case}");
        }
        want.len()
    }

    /// Cones whose rows repeat earlier ones (positive multiples: the same
    /// half-space; negative multiples: the cone shrinks to a face) have
    /// exactly the extreme rays and tight sets of brute force, as do cones
    /// without repeats.
    #[test]
    fn repeated_rows_keep_the_exact_rays_and_tight_sets() {
        let mut next = stream(0x2545_f491_4f6c_dd1d);
        let x0: [BigInt; 6] = std::array::from_fn(|i| BigInt::from(3 + i as i64));
        let mut shrunk = 0;
        for case in 0..120 {
            let bits = [4u32, 12, 40][case % 3];
            let mut rows: Vec<Arc<Row>> = Vec::new();
            while rows.len() < 8 {
                let r = row_of(&mut next, bits);
                let s = exact::sign(&exact::dot(&r.exact, &x0, 6));
                if s == Sign::Zero {
                    continue;
                }
                rows.push(Arc::new(if s == Sign::Negative { r.negated() } else { r }));
            }
            // repeats of earlier rows, scaled by ±2 or 1
            for j in 0..3 {
                if (case + j) % 2 == 0 {
                    let k = (next() % rows.len() as u64) as usize;
                    let f = [
                        BigInt::from(2),
                        BigInt::from(-1),
                        BigInt::from(1),
                        BigInt::from(-2),
                    ][(next() % 4) as usize]
                        .clone();
                    let e = rows[k].exact.clone().map(|v| v * &f);
                    rows.push(Arc::new(Row::of_real(e)));
                }
            }
            let tags: Vec<u16> = (0..rows.len() as u16).collect();
            let Some(cone) = Cone::build(rows.clone(), tags, None) else {
                panic!("case {case}: rows of full rank");
            };
            let want = assert_brute_rays(&cone, &rows, case);
            if want < 6 {
                shrunk += 1;
            }
        }
        // some cones shrank to a face of fewer rays (or to the origin)
        assert!(shrunk > 0);
    }

    /// A cone with a lineality line `L`, extended past it by rows with
    /// `h · L ≠ 0` ([`Cone::extended_past_lineality`]), has exactly the
    /// extreme rays and tight sets of brute force, as does the cone built
    /// from all the rows; with new rows that all vanish on `L` there is no
    /// such extension.
    #[test]
    fn cones_extended_past_their_lineality_keep_the_exact_rays() {
        let mut next = stream(0x51_7cc1_b727_220a);
        let mut extended = 0;
        for case in 0..150 {
            let bits = [4u32, 12, 30][case % 3];
            let l: [BigInt; 6] = std::array::from_fn(|_| BigInt::from((next() % 9) as i64 - 4));
            let ll = exact::dot(&l, &l, 6);
            if num_traits::Zero::is_zero(&ll) {
                continue;
            }
            let x0: [BigInt; 6] = std::array::from_fn(|i| BigInt::from(3 + i as i64));
            // rows vanishing on `L` (projected: `(L·L) r − (r·L) L`), then
            // new rows of either kind
            let oriented = |r: Row| -> Option<Arc<Row>> {
                match exact::sign(&exact::dot(&r.exact, &x0, 6)) {
                    Sign::Zero => None,
                    Sign::Negative => Some(Arc::new(r.negated())),
                    Sign::Positive => Some(Arc::new(r)),
                }
            };
            let mut old: Vec<Arc<Row>> = Vec::new();
            while old.len() < 7 {
                let r = row_of(&mut next, bits);
                let rl = exact::dot(&r.exact, &l, 6);
                let e: [BigInt; 6] = std::array::from_fn(|j| &ll * &r.exact[j] - &rl * &l[j]);
                if let Some(r) = oriented(Row::of_real(e)) {
                    old.push(r);
                }
            }
            let mut new: Vec<Arc<Row>> = Vec::new();
            while new.len() < 3 {
                if let Some(r) = oriented(row_of(&mut next, bits)) {
                    new.push(r);
                }
            }
            let tags: Vec<u16> = vec![0; old.len()];
            let Some(parent) = Cone::build(old.clone(), tags, Some(l.clone())) else {
                continue;
            };
            // new rows on `L`: the lineality stays
            let on_l: Vec<Arc<Row>> = old[..2].to_vec();
            assert!(
                parent.extended_past_lineality(&on_l, 1).is_none(),
                "case {case}"
            );
            let Some(cone) = parent.extended_past_lineality(&new, 1) else {
                assert!(parent.empty, "case {case}: a new row off `L`");
                continue;
            };
            extended += 1;
            let all: Vec<Arc<Row>> = old.iter().chain(&new).cloned().collect();
            assert_brute_rays(&cone, &all, case);
        }
        assert!(extended > 50, "{extended} cones extended");
    }

    /// Rows of axis-aligned portals are sparse, and so are the rays they
    /// make: every sign [`Cone::sign`] gives on cones of sparse rows (half
    /// the entries exactly zero) agrees with the big integers, the
    /// structural zeros (each term with an exactly zero factor, decided
    /// with no arithmetic) among them.
    #[test]
    fn signs_on_sparse_rows_agree_with_big_integers() {
        let mut next = stream(0x9e37_79b9_7f4a_7c15);
        // entries of a few bits, or of 30 to 60 bits (rounded in `f64`)
        let sparse = |next: &mut dyn FnMut() -> u64| -> Row {
            let wide = next() % 2 == 0;
            let e: [BigInt; 6] = std::array::from_fn(|_| {
                if next() % 2 == 0 {
                    BigInt::from(0)
                } else if wide {
                    let b = 30 + next() % 31;
                    BigInt::from((next() >> (64 - b)) as i64 | 1) * (1 - 2 * (next() % 2) as i64)
                } else {
                    BigInt::from((next() % 7) as i64 - 3)
                }
            });
            Row::of_real(e)
        };
        let (mut structural, mut zeros, mut signs) = (0, 0, 0);
        for case in 0..300 {
            let x0: [BigInt; 6] = std::array::from_fn(|i| BigInt::from(5 + (i + case) as i64 % 4));
            let mut rows: Vec<Arc<Row>> = Vec::new();
            while rows.len() < 7 {
                let r = sparse(&mut next);
                match exact::sign(&exact::dot(&r.exact, &x0, 6)) {
                    Sign::Zero => continue,
                    Sign::Negative => rows.push(Arc::new(r.negated())),
                    Sign::Positive => rows.push(Arc::new(r)),
                }
            }
            let tags: Vec<u16> = (0..rows.len() as u16).collect();
            let Some(cone) = Cone::build(rows.clone(), tags, None) else {
                continue;
            };
            // fresh rays (no exact vector yet), and the rows again
            let probe: Vec<Row> = (0..6).map(|_| sparse(&mut next)).collect();
            let mut cone = cone;
            for r in probe {
                cone.rows.push(Arc::new(r));
                cone.tags.push(cone.tags.len() as u16);
            }
            for ray in &cone.rays {
                let fresh = Cone {
                    rays: vec![Ray {
                        exact: OnceLock::new(),
                        dd: OnceLock::new(),
                        big: OnceLock::new(),
                        ..ray.clone()
                    }],
                    ..cone.clone()
                };
                let r = &fresh.rays[0];
                let v = cone.ray_big(ray).clone();
                for k in 0..cone.rows.len() as u32 {
                    let row = &cone.rows[k as usize];
                    let want = exact::sign(&exact::dot(&row.exact, &v, 6));
                    let fast = r.filter
                        && row.filter
                        && r.exact.get().is_none()
                        && (0..6).all(|j| row.mag[j] == 0.0 || r.perm[j] == 0.0);
                    assert_eq!(fresh.sign(k, r), want, "case {case}, row {k}");
                    signs += 1;
                    if want == Sign::Zero {
                        zeros += 1;
                        if fast {
                            structural += 1;
                        }
                    }
                }
            }
        }
        assert!(signs > 5000 && zeros > 500, "{signs} signs, {zeros} zeros");
        assert!(structural > 100, "{structural} structural zeros of {zeros}");
    }

    /// The cone's exact rays, in whatever width [`Exact::cross`] picks,
    /// agree with the big integers: the vector, its negation, dot signs
    /// against rows on both sides of the fixed-width cut (`2^384`), and side
    /// signs; with dependent rows (exact zeros) and row sizes across every
    /// width and past them (big-integer fallback).
    /// A random combination of `rows` (an exact zero on their cross
    /// product), nudged when `spread` is given by a random row 0 to
    /// `spread` bits smaller than `2^(bits + 10)`.
    fn near_zero_row(
        next: &mut impl FnMut() -> u64,
        rows: &[Row],
        bits: u32,
        spread: Option<u64>,
    ) -> Row {
        let c: [i64; 5] = std::array::from_fn(|_| (next() % 2001) as i64 - 1000);
        let mut h: [BigInt; 6] =
            std::array::from_fn(|j| (0..5).map(|i| &rows[i].exact[j] * c[i]).sum::<BigInt>());
        if let Some(spread) = spread {
            let pb = (bits + 10).saturating_sub((next() % spread) as u32).max(1);
            let d = row_of(next, pb);
            for (x, y) in h.iter_mut().zip(&d.exact) {
                *x += y;
            }
        }
        Row::of_real(h)
    }

    /// The rounding of an exact ray decides signs of row products only
    /// correctly, down to products a few hundred bits below the sizes of
    /// the row and the ray, and leaves exact zeros open.
    #[test]
    fn fine_filter_signs_agree_with_big_integers_near_zero() {
        let mut next = stream(0x2545_f491_4f6c_dd1d);
        let (mut decided, mut open) = (0usize, 0usize);
        for case in 0..3000 {
            let bits = [20u32, 53, 64, 110, 160, 250, 384, 385][case % 8];
            let rows: Vec<Row> = (0..5).map(|_| row_of(&mut next, bits)).collect();
            let refs: [&Row; 5] = std::array::from_fn(|i| &rows[i]);
            let big_refs: Vec<&[BigInt; 6]> = rows.iter().map(|r| &r.exact).collect();
            let want = exact::cross(&big_refs, 6);
            let e = ExactRay::new(Exact::cross(&refs));
            if want.iter().all(num_traits::Zero::is_zero) {
                continue;
            }
            for k in 0..4 {
                let h = near_zero_row(&mut next, &rows, bits, (k > 0).then_some(80));
                if !h.filter {
                    continue;
                }
                let exact_sign = exact::sign(&exact::dot(&h.exact, &want, 6));
                match filter::sign_dot_fine(&h.approx, &h.mag, &e.fine) {
                    Some(s) => {
                        assert_eq!(s, exact_sign, "case {case}, perturbation {k}");
                        decided += 1;
                    }
                    None => open += 1,
                }
                if k == 0 {
                    assert_eq!(exact_sign, Sign::Zero);
                }
            }
        }
        assert!(
            decided > 4000 && open > 4000,
            "{decided} decided, {open} open"
        );
    }

    use num_traits::Signed;

    /// `x = m · 2^e` for an `f64`, as a big integer shifted by `shift`:
    /// `x · 2^shift` (exact when `e + shift ≥ 0`).
    fn f64_times_pow2(x: f64, shift: i64) -> BigInt {
        let (m, e) = exact::decompose(x);
        let t = i64::from(e) + shift;
        assert!(t >= 0, "exact for the shifts used");
        BigInt::from(m) << t as usize
    }

    /// The double-double tier: a row's two words are within `2^-104` of
    /// the scaled exact row, and the double-double cross product decides
    /// signs of near-zero row products only correctly, also where the
    /// `f64` filter gives up.
    #[test]
    fn double_double_signs_agree_with_big_integers_near_zero() {
        let mut next = stream(0x5851_f42d_4c95_7f2d);
        let (mut decided, mut open, mut beyond_f64) = (0usize, 0usize, 0usize);
        for case in 0..2000 {
            let bits = [20u32, 53, 64, 110, 160, 250, 384][case % 7];
            let rows: Vec<Row> = (0..5).map(|_| row_of(&mut next, bits)).collect();
            if !rows.iter().all(|r| r.filter) {
                continue;
            }
            // the words of each entry: |(hi + lo) 2^s − x| ≤ 2^-104 |x|,
            // checked at the scale 2^(s + 1200) where both words are integers
            for r in &rows {
                let top = r.exact.iter().map(|v| v.bits() as i64).max().unwrap_or(0);
                let s = top - 1;
                for j in 0..6 {
                    let x = &r.exact[j] << 1200usize;
                    let sum =
                        f64_times_pow2(r.approx[j], s + 1200) + f64_times_pow2(r.lo[j], s + 1200);
                    let err: BigInt = (&sum - &x).abs();
                    assert!(err << 104usize <= x.abs(), "case {case}, entry {j}");
                }
            }
            let hi: [&[f64; 6]; 5] = std::array::from_fn(|k| &rows[k].approx);
            let lo: [&[f64; 6]; 5] = std::array::from_fn(|k| &rows[k].lo);
            let mags: [&[f64; 6]; 5] = std::array::from_fn(|k| &rows[k].mag);
            let (c, perm) = filter::cross(&hi, &mags, 6);
            let d = filter::cross6_dd(&hi, &lo);
            let big_refs: Vec<&[BigInt; 6]> = rows.iter().map(|r| &r.exact).collect();
            let want = exact::cross(&big_refs, 6);
            for k in 0..4 {
                let h = near_zero_row(&mut next, &rows, bits, (k > 0).then_some(110));
                if !h.filter {
                    continue;
                }
                let exact_sign = exact::sign(&exact::dot(&h.exact, &want, 6));
                match filter::sign_dot_dd(&h.approx, &h.lo, &h.mag, &d, &perm) {
                    Some(s) => {
                        assert_eq!(s, exact_sign, "case {case}, perturbation {k}");
                        decided += 1;
                        if filter::sign_dot(&h.approx, &h.mag, &c, &perm, 6).is_none() {
                            beyond_f64 += 1;
                        }
                    }
                    None => open += 1,
                }
            }
        }
        assert!(
            decided > 2000 && open > 1000 && beyond_f64 > 1000,
            "{decided} decided ({beyond_f64} beyond the f64 filter), {open} open"
        );
    }

    #[test]
    fn fixed_width_rays_agree_with_big_integers() {
        let mut next = stream(0x9e37_79b9_7f4a_7c15);
        let mut kinds = [0usize; 10];
        for case in 0..900 {
            // even cases have five rows this long (340 bits: 28 limbs),
            // odd ones one (the row bound then narrows the width)
            let bits = [3u32, 25, 340, 64, 100, 130, 190, 250, 300, 40, 384, 385][case % 12];
            let mut rows: Vec<Row> = (0..5)
                .map(|k| {
                    let b = if k == case % 5 || case % 2 == 0 {
                        bits
                    } else {
                        1 + (next() % bits as u64) as u32
                    };
                    row_of(&mut next, b)
                })
                .collect();
            if case % 6 == 0 {
                // a dependent row: the product vanishes
                let e = std::array::from_fn(|c| &rows[0].exact[c] - &rows[1].exact[c]);
                rows[4] = Row::of_real(e);
            }
            let refs: [&Row; 5] = std::array::from_fn(|i| &rows[i]);
            let big_refs: Vec<&[BigInt; 6]> = rows.iter().map(|r| &r.exact).collect();
            let want = exact::cross(&big_refs, 6);
            let e = Exact::cross(&refs);
            kinds[match &e {
                Exact::F4(..) => 0,
                Exact::F6(..) => 1,
                Exact::F8(..) => 2,
                Exact::F12(..) => 3,
                Exact::F16(..) => 4,
                Exact::F20(..) => 5,
                Exact::F24(..) => 6,
                Exact::F28(..) => 7,
                Exact::F32(..) => 8,
                Exact::Big(_) => 9,
            }] += 1;
            assert_eq!(e.to_big(), want, "case {case}");
            let (got, exp) = (e.approx_point(), Row::approx_point(&want));
            assert_eq!(got.map(f64::to_bits), exp.map(f64::to_bits), "case {case}");
            assert_eq!(e.is_zero(), want.iter().all(num_traits::Zero::is_zero));
            let neg = e.negated();
            assert_eq!(neg.to_big(), want.clone().map(|v| -v));
            for hb in [1u32, 30, 100, 200, 384, 385] {
                let h = row_of(&mut next, hb);
                let d = exact::dot(&h.exact, &want, 6);
                assert_eq!(e.dot_sign(&h), exact::sign(&d), "case {case}, {hb} bits");
                assert_eq!(neg.dot_sign(&h), exact::sign(&-d));
                // a row tight on the ray: an exact zero
                let t = &rows[case % 5];
                assert_eq!(e.dot_sign(t), Sign::Zero, "case {case}");
            }
            // side signs against a second ray
            let other: Vec<Row> = (0..5).map(|_| row_of(&mut next, bits.min(384))).collect();
            let oref: [&Row; 5] = std::array::from_fn(|i| &other[i]);
            let f = Exact::cross(&oref);
            let fb = f.to_big();
            for (u, v, ub, vb) in [(&e, &f, &want, &fb), (&e, &e, &want, &want)] {
                let sb = exact::sign(&Cone::side_value_exact(ub, vb));
                match u.side_sign(v) {
                    Some(s) => assert_eq!(s, sb, "case {case}"),
                    None => assert!(matches!((u, v), (Exact::Big(_), _) | (_, Exact::Big(_)))),
                }
            }
        }
        assert!(kinds.iter().all(|&k| k > 0), "{kinds:?}");
    }
}
