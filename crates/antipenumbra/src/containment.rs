//! The exact class of a swath by its *probe line* (paper, section 5,
//! generalised to degenerate generators).
//!
//! # The criterion
//!
//! Let `F` be the face of the polytope whose trace is the swath, `W` its
//! linear span (3-dimensional), `G` the generator edges (the constraints tight
//! on `F`, perhaps more than three), and `ℓ` a line of the swath in the
//! relative interior of `F`. Near `ℓ` only the generators are tight, so the
//! stabbing lines near `ℓ`, to first order, are the motions `u` of `ℓ` in the
//! tangent cone `K = {u : u ⊙ Π(e_g) ≥ 0, g ∈ G}` (`W` adds the motions along
//! the swath, which do not leave its surface). Take a point `X` on `ℓ` beyond
//! the last hole. To first order a motion `u` moves the line at `X` across the
//! swath surface by an amount of the sign of `u ⊙ y`, where `y` is the line
//! through `X` that meets every line of `W`: the unique line of `Π_X ∩ W^⊥`
//! (`Π_X` the lines through `X`, `W^⊥ = span{Π(e_g)}` the `⊙`-complement;
//! for a regulus, `y` is the ruling of the other family through `X`). The swath
//! is *internal* iff stabbing lines pass on both sides, that is iff `u ⊙ y`
//! takes both signs on `K`; by Farkas' lemma (the pairing `⊙` is
//! non-degenerate) it is *penumbral* iff
//!
//! ```text
//!     y ∈ cone{Π(e_g)}  or  −y ∈ cone{Π(e_g)}.
//! ```
//!
//! For three skew generators this is the paper's containment function (the
//! `N_i` of section 5.1 are the motions pivoting about the meeting points);
//! unlike it, it stays determinate for coplanar, parallel and concurrent
//! generators and for more than three of them. It does not depend on the
//! choice of `ℓ` and `X`: `y` crosses the boundary of the cone only where it
//! equals a generator line, which needs `X` on a generator, before the last
//! hole.
//!
//! # Exactness
//!
//! The test needs an *exact* pair `(ℓ, X)`. For the degenerate swaths met in
//! practice the quadratic form on `W` has rank 2: `W ∩ Q` is two pencils of
//! lines, and the swath lies in one of them — the lines through a point `p` in
//! a plane `σ`. Both are rational: the radical of `W^⊥` is a line `r` with
//! rational Plücker coordinates (the kernel of the exact Gram matrix of three
//! independent generators), and `σ` is the plane spanned by `r` and a
//! generator of the other pencil (there are exactly two such planes; the one
//! containing the numerical probe sample is tried first). We then
//!
//! 1. take a sample line's point beyond the last hole and project it, in exact
//!    rational arithmetic, onto `σ`: `X`;
//! 2. solve exactly for the line `ℓ` through `X` tight on every generator (the
//!    kernel of `|G|` linear equations in its direction);
//! 3. *certify* `ℓ`: every non-generator side product is strictly positive
//!    (then `ℓ` is a stabbing line in the relative interior of `F`, on the
//!    quadric by construction) and `X` is strictly beyond the last hole's plane;
//! 4. solve exactly for `y ∈ Π_X ∩ W^⊥` and decide `±y ∈ cone{Π(e_g)}` in
//!    coordinates of `W^⊥` by Cramer's rule on every independent triple of
//!    generators (Carathéodory).
//!
//! Everything is done with big integers on the input scaled by one power of
//! two. When no sample certifies (a sliver of a face, a rank-3 face with more
//! than three generators, a rank 0 or 1 face) the function returns `None`;
//! for rank-2 faces [`interval_class`] then builds the probe line from the
//! face's constraints alone (rank-3 faces: the `ruling` module).
//!
//! # Exact lines on a face's curve
//!
//! The same constructions put an exact rational line on a face's curve next to
//! a numerical one ([`exact_inside`]), which decides exactly whether a piece of
//! the curve between two crossings of the face's boundary is inside the face:
//! the regulus of three skew generators `a, b, c` is parametrised by the point
//! `P(t)` of `a` (`t` an `f64`), the line through `P(t)` meeting `b` and `c`
//! being the meet of the planes `(P(t), b)` and `(P(t), c)`; a VE pencil by the
//! line through `v` and a point of `C`; a degenerate rank-2 pencil as above.

use num_bigint::BigInt;
use num_traits::{One, Signed, Zero};

use crate::kernel::exact::{decompose, min_exponent, proportional, to_int};
use crate::kernel::filter::Ball;
use crate::kernel::Sign;
use crate::scene::Scene;
use crate::swath::SwathClass;

type I = BigInt;
type V = [BigInt; 3];

/// A line by direction `d` and moment `m` (`m = p × d` for a point `p` of it).
#[derive(Clone, Debug)]
struct Line {
    d: V,
    m: V,
}

/// A homogeneous point `x / w`.
#[derive(Clone, Debug)]
struct Point {
    x: V,
    w: I,
}

fn zero3() -> V {
    [I::zero(), I::zero(), I::zero()]
}

fn dot(a: &V, b: &V) -> I {
    &a[0] * &b[0] + &a[1] * &b[1] + &a[2] * &b[2]
}

fn cross(a: &V, b: &V) -> V {
    [
        &a[1] * &b[2] - &a[2] * &b[1],
        &a[2] * &b[0] - &a[0] * &b[2],
        &a[0] * &b[1] - &a[1] * &b[0],
    ]
}

fn sub(a: &V, b: &V) -> V {
    [&a[0] - &b[0], &a[1] - &b[1], &a[2] - &b[2]]
}

fn add(a: &V, b: &V) -> V {
    [&a[0] + &b[0], &a[1] + &b[1], &a[2] + &b[2]]
}

fn scale(a: &V, s: &I) -> V {
    [&a[0] * s, &a[1] * s, &a[2] * s]
}

fn is_zero3(a: &V) -> bool {
    a.iter().all(|x| x.is_zero())
}

fn det3(a: &V, b: &V, c: &V) -> I {
    dot(a, &cross(b, c))
}

/// The side product in the crate's convention (`plucker::side`):
/// `a ⊙ b = −(d_a · m_b + m_a · d_b)`.
fn side(a: &Line, b: &Line) -> I {
    -(dot(&a.d, &b.m) + dot(&a.m, &b.d))
}

fn as6(l: &Line) -> [I; 6] {
    [
        l.d[0].clone(),
        l.d[1].clone(),
        l.d[2].clone(),
        l.m[0].clone(),
        l.m[1].clone(),
        l.m[2].clone(),
    ]
}

fn combine(ls: &[&Line], c: &[I]) -> Line {
    let mut d = zero3();
    let mut m = zero3();
    for (l, k) in ls.iter().zip(c) {
        d = add(&d, &scale(&l.d, k));
        m = add(&m, &scale(&l.m, k));
    }
    Line { d, m }
}

/// Three coordinates on which three 6-vectors are independent (fraction-free
/// elimination), or `None` if they are dependent.
fn pivots(a: &[I; 6], b: &[I; 6], c: &[I; 6]) -> Option<[usize; 3]> {
    let i = (0..6).find(|&i| !a[i].is_zero())?;
    let b1: Vec<I> = (0..6).map(|t| &a[i] * &b[t] - &b[i] * &a[t]).collect();
    let c1: Vec<I> = (0..6).map(|t| &a[i] * &c[t] - &c[i] * &a[t]).collect();
    let j = (0..6).find(|&j| !b1[j].is_zero())?;
    let k = (0..6).find(|&k| !(&b1[j] * &c1[k] - &c1[j] * &b1[k]).is_zero())?;
    let mut cols = [i, j, k];
    cols.sort_unstable();
    Some(cols)
}

/// Two vectors proportional (including either being zero).
fn proportional6(a: &[I; 6], b: &[I; 6]) -> bool {
    a.iter().all(Zero::is_zero) || b.iter().all(Zero::is_zero) || proportional(a, b).is_some()
}

/// A non-zero kernel vector of a 3-column matrix given by rows, if its rank
/// is exactly 2.
fn kernel_rank2(rows: &[V]) -> Option<V> {
    let mut k = None;
    'outer: for i in 0..rows.len() {
        for j in i + 1..rows.len() {
            let c = cross(&rows[i], &rows[j]);
            if !is_zero3(&c) {
                k = Some(c);
                break 'outer;
            }
        }
    }
    let k = k?;
    rows.iter().all(|r| dot(r, &k).is_zero()).then_some(k)
}

/// The input, exactly, as integers in units of `2^e`.
pub(crate) struct ExactScene {
    e: i32,
    lines: Vec<Line>,
    /// The last hole's plane `(n, n0)`, `n · x + n0 w` positive forward.
    last: ([I; 3], I),
}

impl ExactScene {
    /// Converts the scene (all coordinates share the smallest exponent).
    pub(crate) fn new(scene: &Scene) -> ExactScene {
        let e = min_exponent(scene.polygons().iter().flatten().flatten().copied());
        let int = |p: [f64; 3]| -> V { p.map(|x| to_int(x, e)) };
        let lines = scene
            .edges()
            .iter()
            .map(|ed| {
                let (a, b) = (int(ed.from), int(ed.to));
                Line {
                    d: sub(&b, &a),
                    m: cross(&a, &b),
                }
            })
            .collect();
        let last = scene.polygon_count() - 1;
        let t = scene.plane_points(last).map(int);
        // plane through three affine points: n = (b − a) × (c − a), n0 = −n · a
        let n = cross(&sub(&t[1], &t[0]), &sub(&t[2], &t[0]));
        let n0 = -dot(&n, &t[0]);
        let light = int(scene.polygons()[0][0]);
        // the light is strictly behind the last hole
        let (n, n0) = if (dot(&n, &light) + &n0).is_positive() {
            (n.map(|x| -x), -n0)
        } else {
            (n, n0)
        };
        ExactScene {
            e,
            lines,
            last: (n, n0),
        }
    }

    /// Whether every stabbing line meeting all the edges `gens` lies in one
    /// plane, decided exactly: two of them are distinct parallel lines (a
    /// line meeting both lies in their plane or is parallel to them, hence to
    /// a polygon's plane, and stabs nothing), or three are coplanar and not
    /// concurrent (independent Plücker coordinates), all in exact integers.
    pub(crate) fn planar_family(&self, gens: &[usize]) -> bool {
        let l = &self.lines;
        for (i, &a) in gens.iter().enumerate() {
            for &b in &gens[i + 1..] {
                if !side(&l[a], &l[b]).is_zero() {
                    continue;
                }
                // parallel and distinct: d_a × d_b = 0, and b's moment not a's
                if is_zero3(&cross(&l[a].d, &l[b].d)) && !proportional6(&as6(&l[a]), &as6(&l[b])) {
                    return true;
                }
            }
        }
        // c in the plane of the intersecting, non-parallel a and b:
        // n = d_a × d_b, n·x = m_a·d_b, and n·p_c |d_c|² = n·(d_c × m_c)
        let coplanar = |a: usize, b: usize, c: usize| {
            let n = cross(&l[a].d, &l[b].d);
            if is_zero3(&n) || !side(&l[a], &l[b]).is_zero() {
                return false;
            }
            let lc = &l[c];
            dot(&n, &lc.d).is_zero()
                && dot(&n, &cross(&lc.d, &lc.m)) == dot(&l[a].m, &l[b].d) * dot(&lc.d, &lc.d)
        };
        for (i, &a) in gens.iter().enumerate() {
            for (j, &b) in gens.iter().enumerate().skip(i + 1) {
                for &c in &gens[j + 1..] {
                    if (coplanar(a, b, c) || coplanar(a, c, b) || coplanar(b, c, a))
                        && pivots(&as6(&l[a]), &as6(&l[b]), &as6(&l[c])).is_some()
                    {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// A finite `f64` point as a homogeneous point in the scene's units.
    fn point(&self, p: [f64; 3]) -> Option<Point> {
        if !p.iter().all(|x| x.is_finite()) {
            return None;
        }
        let parts = p.map(decompose);
        let e0 = parts
            .iter()
            .filter(|(m, _)| *m != 0)
            .map(|&(_, ex)| ex)
            .chain(std::iter::once(self.e))
            .min()
            .unwrap_or(self.e);
        let x = p.map(|c| to_int(c, e0));
        Some(Point {
            x,
            w: I::one() << (self.e - e0) as usize,
        })
    }

    /// The point `a + t (b − a)` exactly (`t` a finite `f64`).
    fn on_segment(&self, a: [f64; 3], b: [f64; 3], t: f64) -> Option<Point> {
        let (pa, pb) = (self.point(a)?, self.point(b)?);
        if !t.is_finite() || !pa.w.is_one() || !pb.w.is_one() {
            return None;
        }
        let (m, e) = decompose(t);
        let (num, den) = if e >= 0 {
            (I::from(m) << e as usize, I::one())
        } else {
            (I::from(m), I::one() << (-e) as usize)
        };
        Some(Point {
            x: add(&scale(&pa.x, &den), &scale(&sub(&pb.x, &pa.x), &num)),
            w: den,
        })
    }

    fn beyond_last(&self, x: &Point) -> bool {
        let (n, n0) = &self.last;
        (dot(n, &x.x) + n0 * &x.w).is_positive()
    }
}

/// Two homogeneous points of a line (both may be at infinity).
fn points_of(l: &Line) -> Vec<Point> {
    let dd = dot(&l.d, &l.d);
    if dd.is_zero() {
        (0..3)
            .map(|k| {
                let mut e = zero3();
                e[k] = I::one();
                Point {
                    x: cross(&l.m, &e),
                    w: I::zero(),
                }
            })
            .filter(|p| !is_zero3(&p.x))
            .collect()
    } else {
        vec![
            Point {
                x: cross(&l.d, &l.m),
                w: dd,
            },
            Point {
                x: l.d.clone(),
                w: I::zero(),
            },
        ]
    }
}

/// The plane `(n, n0)` through three homogeneous points, or `None` when they
/// are collinear.
fn plane3(a: &Point, b: &Point, c: &Point) -> Option<(V, I)> {
    let rows = [
        [&a.x[0], &a.x[1], &a.x[2], &a.w],
        [&b.x[0], &b.x[1], &b.x[2], &b.w],
        [&c.x[0], &c.x[1], &c.x[2], &c.w],
    ];
    let minor = |skip: usize| -> I {
        let cols: Vec<usize> = (0..4).filter(|&j| j != skip).collect();
        let v = |r: usize| -> V {
            cols.iter()
                .map(|&j| rows[r][j].clone())
                .collect::<Vec<_>>()
                .try_into()
                .unwrap()
        };
        det3(&v(0), &v(1), &v(2))
    };
    let p: [I; 4] = std::array::from_fn(|j| if j % 2 == 0 { minor(j) } else { -minor(j) });
    if p.iter().all(|x| x.is_zero()) {
        return None;
    }
    let [a0, a1, a2, a3] = p;
    Some(([a0, a1, a2], a3))
}

fn same_plane(a: &(V, I), b: &(V, I)) -> bool {
    let va = [&a.0[0], &a.0[1], &a.0[2], &a.1];
    let vb = [&b.0[0], &b.0[1], &b.0[2], &b.1];
    (0..4).all(|i| (0..4).all(|j| (va[i] * vb[j] - va[j] * vb[i]).is_zero()))
}

/// Whether `y` is a non-negative combination of `gens` (3-vectors spanning
/// `R³`): some independent triple has Cramer coefficients all `≥ 0`.
fn in_cone(y: &V, gens: &[V]) -> bool {
    let k = gens.len();
    for a in 0..k {
        for b in a + 1..k {
            for c in b + 1..k {
                let d = det3(&gens[a], &gens[b], &gens[c]);
                if d.is_zero() {
                    continue;
                }
                let s = d.signum();
                let la = det3(y, &gens[b], &gens[c]) * &s;
                let lb = det3(&gens[a], y, &gens[c]) * &s;
                let lc = det3(&gens[a], &gens[b], y) * &s;
                if !la.is_negative() && !lb.is_negative() && !lc.is_negative() {
                    return true;
                }
            }
        }
    }
    false
}

/// The exact data of a face whose form has rank 2 (module documentation):
/// three independent generators, coordinates on which they are independent,
/// and the planes spanned by the radical line `r` and a generator.
pub(crate) struct Pencils<'a> {
    gens: Vec<&'a Line>,
    basis: [&'a Line; 3],
    coords: [usize; 3],
    planes: Vec<(V, I)>,
}

impl<'a> Pencils<'a> {
    fn new(scene: &Scene, ex: &'a ExactScene, generators: &[usize]) -> Option<Pencils<'a>> {
        if generators.len() < 3 {
            return None;
        }
        let gens: Vec<&Line> = generators.iter().map(|&g| &ex.lines[g]).collect();
        let g6: Vec<[I; 6]> = gens.iter().map(|l| as6(l)).collect();
        let mut found = None;
        'search: for a in 0..gens.len() {
            for b in a + 1..gens.len() {
                for c in b + 1..gens.len() {
                    if let Some(cols) = pivots(&g6[a], &g6[b], &g6[c]) {
                        found = Some(([a, b, c], cols));
                        break 'search;
                    }
                }
            }
        }
        let (bi, coords) = found?;
        let basis: [&Line; 3] = bi.map(|i| gens[i]);
        let gram: [V; 3] =
            std::array::from_fn(|i| std::array::from_fn(|j| side(basis[i], basis[j])));
        if !det3(&gram[0], &gram[1], &gram[2]).is_zero() {
            return None;
        }
        let k = kernel_rank2(&gram)?;
        let r = combine(&basis, &k);
        let r6 = as6(&r);
        let mut planes: Vec<(V, I)> = Vec::new();
        let rp = points_of(&r);
        for (gi, g) in generators.iter().enumerate() {
            if proportional6(&g6[gi], &r6) {
                continue;
            }
            let e = &scene.edges()[*g];
            let (Some(pa), Some(pb)) = (ex.point(e.from), ex.point(e.to)) else {
                continue;
            };
            if let Some(pl) = rp.iter().find_map(|p| plane3(&pa, &pb, p)) {
                if !planes.iter().any(|q| same_plane(q, &pl)) {
                    planes.push(pl);
                }
            }
        }
        Some(Pencils {
            gens,
            basis,
            coords,
            planes,
        })
    }

    /// The line tight on every generator through the point `x0` projected
    /// onto the plane among [`Pencils::planes`] nearest to the sample line
    /// `p → x0` (tried in that order), directed like it: the line and its
    /// point `X`.
    fn lines_near(&self, x0: &Point, pp: &Point) -> Vec<(Line, Point)> {
        let dist = |pl: &(V, I), pt: &Point| -> f64 {
            let v = dot(&pl.0, &pt.x) + &pl.1 * &pt.w;
            let n = dot(&pl.0, &pl.0);
            (to_f64(&v) / to_f64(&pt.w)).abs() / to_f64(&n).sqrt()
        };
        let mut pls: Vec<&(V, I)> = self.planes.iter().collect();
        pls.sort_by(|a, c| (dist(a, x0) + dist(a, pp)).total_cmp(&(dist(c, x0) + dist(c, pp))));
        let mut out = Vec::new();
        for (n, n0) in pls {
            let nn = dot(n, n);
            let off = dot(n, &x0.x) + n0 * &x0.w;
            let x = Point {
                x: sub(&scale(&x0.x, &nn), &scale(n, &off)),
                w: &x0.w * &nn,
            };
            if !x.w.is_positive() {
                continue;
            }
            // w m_g + d_g × x: the direction is their common kernel
            let rows: Vec<V> = self
                .gens
                .iter()
                .map(|g| add(&scale(&g.m, &x.w), &cross(&g.d, &x.x)))
                .collect();
            let Some(mut d) = kernel_rank2(&rows) else {
                continue;
            };
            let dir = sub(&scale(&x0.x, &pp.w), &scale(&pp.x, &x0.w));
            if dot(&d, &dir).is_negative() {
                d = d.map(|v| -v);
            }
            let ell = Line {
                d: scale(&d, &x.w),
                m: cross(&x.x, &d),
            };
            out.push((ell, x));
        }
        out
    }
}

/// `d · v` for an exact `d` and an `f64` vector, in `f64` (only its sign is
/// used, for vectors within `10⁻⁶` of parallel).
fn dot_f(d: &V, v: [f64; 3]) -> f64 {
    let f = d.clone().map(|x| to_f64(&x));
    let n = f.iter().map(|x| x.abs()).fold(0.0, f64::max);
    if !(n > 0.0 && n.is_finite()) {
        return 0.0;
    }
    (f[0] / n) * v[0] + (f[1] / n) * v[1] + (f[2] / n) * v[2]
}

fn to_f64(x: &I) -> f64 {
    num_traits::ToPrimitive::to_f64(x).unwrap_or(f64::INFINITY)
}

/// `+1` if `ell` is strictly positive on every non-generator constraint,
/// `−1` if strictly negative on all of them (the reversed line is), `0`
/// otherwise; `None` if it is not tight on every generator.
fn strict_sign(ex: &ExactScene, generators: &[usize], ell: &Line) -> Option<i8> {
    let others: Vec<usize> = (0..ex.lines.len())
        .filter(|h| !generators.contains(h))
        .collect();
    strict_sign_on(ex, generators, &others, ell)
}

/// [`strict_sign`] on the constraints `others` only.
fn strict_sign_on(
    ex: &ExactScene,
    generators: &[usize],
    others: &[usize],
    ell: &Line,
) -> Option<i8> {
    if generators
        .iter()
        .any(|&g| !side(ell, &ex.lines[g]).is_zero())
    {
        return None;
    }
    let (mut pos, mut neg) = (true, true);
    for &h in others {
        let s = side(ell, &ex.lines[h]);
        pos &= s.is_positive();
        neg &= s.is_negative();
        if !pos && !neg {
            return Some(0);
        }
    }
    Some(if pos {
        1
    } else if neg {
        -1
    } else {
        0
    })
}

/// The exact class of the swath with generator edges `generators` by the
/// probe-line criterion (module documentation), using the sample lines
/// `samples` (each by two points, from the light towards the last hole) as
/// approximate guides. `facets`, when given, are the face's facet
/// inequalities (see [`exact_inside`]); otherwise every constraint is checked.
/// `None` when no sample certifies.
pub(crate) fn probe_class(
    scene: &Scene,
    ex: &ExactScene,
    generators: &[usize],
    facets: Option<&[usize]>,
    samples: &[[[f64; 3]; 2]],
) -> Option<SwathClass> {
    let pen = Pencils::new(scene, ex, generators)?;
    let proj = |pt: &[I; 6]| -> V { pen.coords.map(|i| pt[i].clone()) };
    let gcoords: Vec<V> = pen.gens.iter().map(|l| proj(&as6(l))).collect();
    // samples from the middle outwards
    let mid = samples.len() / 2;
    let mut order: Vec<usize> = (1..samples.len().saturating_sub(1)).collect();
    order.sort_by_key(|&i| i.abs_diff(mid));
    for si in order {
        let [p, q] = samples[si];
        let x0f = [
            q[0] + 0.25 * (q[0] - p[0]),
            q[1] + 0.25 * (q[1] - p[1]),
            q[2] + 0.25 * (q[2] - p[2]),
        ];
        let (Some(x0), Some(pp)) = (ex.point(x0f), ex.point(p)) else {
            continue;
        };
        for (ell, x) in pen.lines_near(&x0, &pp) {
            // certify: a stabbing line in the relative interior of the face,
            // the point strictly beyond the last hole
            let sign = match facets {
                Some(f) => strict_sign_on(ex, generators, f, &ell),
                None => strict_sign(ex, generators, &ell),
            };
            if sign != Some(1) || !ex.beyond_last(&x) {
                continue;
            }
            if let Some(class) = class_at(&pen, &gcoords, &x) {
                return Some(class);
            }
        }
    }
    None
}

/// The probe-line criterion at a certified point `x` (beyond the last hole,
/// on a certified line of the swath): `y` is the line through `x` in the span
/// of the basis, `Σ c_i (w m_i − x × d_i) = 0`, and the swath is penumbral iff
/// `±y ∈ cone(G)` (`gcoords`: the generators on [`Pencils::coords`]).
fn class_at(pen: &Pencils<'_>, gcoords: &[V], x: &Point) -> Option<SwathClass> {
    let cols: [V; 3] = pen
        .basis
        .map(|l| sub(&scale(&l.m, &x.w), &cross(&x.x, &l.d)));
    let rows_y: Vec<V> = (0..3)
        .map(|t| [cols[0][t].clone(), cols[1][t].clone(), cols[2][t].clone()])
        .collect();
    let c = kernel_rank2(&rows_y)?;
    let y = combine(&pen.basis, &c);
    let yc = pen.coords.map(|i| as6(&y)[i].clone());
    let neg = yc.clone().map(|v| -v);
    let penumbral = in_cone(&yc, gcoords) || in_cone(&neg, gcoords);
    Some(if penumbral {
        SwathClass::Penumbral
    } else {
        SwathClass::Internal
    })
}

/// The probe-line class of a rank-2 degenerate swath without sample lines
/// (for faces too thin for any sample to certify): in each of the pencils'
/// planes, two exact lines `u`, `v` tight on every generator span the pencil;
/// the constraints `h` (the face's `facets`, or every non-generator) cut from
/// it the cone `{λu + μv : λ (u ⊙ h) + μ (v ⊙ h) ≥ 0}`, whose extreme rays are
/// among the constraints' boundary directions; the sum of two distinct
/// extreme rays is a line strictly inside it, certified like a sample's
/// (strictly positive on every constraint), and a point of it beyond the last
/// hole decides. All in big integers; `None` when no pencil has such a line.
pub(crate) fn interval_class(
    scene: &Scene,
    ex: &ExactScene,
    generators: &[usize],
    facets: Option<&[usize]>,
) -> Option<SwathClass> {
    let pen = Pencils::new(scene, ex, generators)?;
    let gcoords: Vec<V> = pen
        .gens
        .iter()
        .map(|l| pen.coords.map(|i| as6(l)[i].clone()))
        .collect();
    let others: Vec<usize> = match facets {
        Some(f) => f.to_vec(),
        None => (0..ex.lines.len())
            .filter(|h| !generators.contains(h))
            .collect(),
    };
    // points to project onto each plane: the generators' endpoints
    let seeds: Vec<Point> = generators
        .iter()
        .flat_map(|&g| [scene.edges()[g].from, scene.edges()[g].to])
        .filter_map(|p| ex.point(p))
        .collect();
    let mut classes: Vec<Option<SwathClass>> = Vec::new();
    for (n, n0) in &pen.planes {
        let nn = dot(n, n);
        // lines of the pencil through projected seeds, two independent ones
        let mut pencil: Vec<Line> = Vec::new();
        for x0 in &seeds {
            let off = dot(n, &x0.x) + n0 * &x0.w;
            let x = Point {
                x: sub(&scale(&x0.x, &nn), &scale(n, &off)),
                w: &x0.w * &nn,
            };
            let rows: Vec<V> = pen
                .gens
                .iter()
                .map(|g| add(&scale(&g.m, &x.w), &cross(&g.d, &x.x)))
                .collect();
            let Some(d) = kernel_rank2(&rows) else {
                continue;
            };
            let ell = Line {
                d: scale(&d, &x.w),
                m: cross(&x.x, &d),
            };
            if pencil.iter().all(|u| !proportional6(&as6(u), &as6(&ell))) {
                pencil.push(ell);
            }
            if pencil.len() == 2 {
                break;
            }
        }
        let [u, v] = match <[Line; 2]>::try_from(pencil) {
            Ok(p) => p,
            Err(_) => {
                // the pencil could not be examined: undecided
                classes.push(None);
                continue;
            }
        };
        let ab: Vec<(I, I)> = others
            .iter()
            .map(|&h| (side(&u, &ex.lines[h]), side(&v, &ex.lines[h])))
            .collect();
        let value =
            |r: &(I, I)| -> Vec<I> { ab.iter().map(|(a, b)| a * &r.0 + b * &r.1).collect() };
        let feasible = |r: &(I, I)| value(r).iter().all(|x| !x.is_negative());
        let mut rays: Vec<(I, I)> = Vec::new();
        for (a, b) in &ab {
            for r in [(b.clone(), -a.clone()), (-b.clone(), a.clone())] {
                if !(r.0.is_zero() && r.1.is_zero()) && feasible(&r) {
                    rays.push(r);
                }
            }
        }
        // directions strictly inside the cone if it has an interior: the sum
        // of its two extreme rays (a pointed cone: every feasible boundary
        // direction is a multiple of one of them), a constraint's normal (a
        // half-plane), a unit direction (no constraint)
        let mut inner: Vec<(I, I)> = Vec::new();
        if let Some(r1) = rays.first() {
            if let Some(r2) = rays[1..]
                .iter()
                .find(|r2| !(&r1.0 * &r2.1 - &r1.1 * &r2.0).is_zero())
            {
                inner.push((&r1.0 + &r2.0, &r1.1 + &r2.1));
            }
        }
        inner.extend(ab.iter().cloned());
        for (a, b) in [(1, 0), (0, 1), (-1, 0), (0, -1)] {
            inner.push((I::from(a), I::from(b)));
        }
        let Some(r) = inner
            .into_iter()
            .find(|r| value(r).iter().all(|x| x.is_positive()))
        else {
            continue;
        };
        {
            let mut ell = combine(&[&u, &v], &[r.0.clone(), r.1.clone()]);
            let sign = strict_sign_on(ex, generators, &others, &ell);
            if sign == Some(-1) {
                ell = Line {
                    d: ell.d.map(|x| -x),
                    m: ell.m.map(|x| -x),
                };
            } else if sign != Some(1) {
                classes.push(None);
                continue;
            }
            if facets.is_some() && strict_sign(ex, generators, &ell) != Some(1) {
                classes.push(None);
                continue;
            }
            // a point of it beyond the last hole: p0 + t d, p0 = d × m / d·d
            let dd = dot(&ell.d, &ell.d);
            if dd.is_zero() {
                classes.push(None);
                continue;
            }
            let (ln, ln0) = &ex.last;
            let p0 = cross(&ell.d, &ell.m);
            let a = dot(ln, &p0) + ln0 * &dd;
            let b = &dd * dot(ln, &ell.d);
            if !b.is_positive() {
                classes.push(None);
                continue;
            }
            let t = if a.is_positive() {
                I::zero()
            } else {
                (-&a) / &b + I::one()
            };
            let x = Point {
                x: add(&p0, &scale(&ell.d, &(&t * &dd))),
                w: dd,
            };
            if !ex.beyond_last(&x) {
                classes.push(None);
                continue;
            }
            // this pencil meets the relative interior of the face
            classes.push(class_at(&pen, &gcoords, &x));
        }
    }
    // the swath lies on a pencil meeting the face's relative interior: if
    // only one does, or all of them give one class, that is its class
    let first = (*classes.first()?)?;
    classes.iter().all(|&c| c == Some(first)).then_some(first)
}

/// How to put an exact rational line on a face's curve next to a numerical
/// one.
pub(crate) enum Curve<'a> {
    /// Three pairwise skew generators: the line through a point of the first
    /// meeting the other two (the regulus, parametrised by the first).
    Regulus([usize; 3]),
    /// A VE face: the line through vertex `v` and a point of edge `c`.
    Pencil {
        /// The vertex.
        v: [f64; 3],
        /// The edge id.
        c: usize,
    },
    /// A degenerate face: the pencils of [`Pencils`], when its form has
    /// rank 2 (built once per face).
    Rank2(Option<Pencils<'a>>),
}

impl<'a> Curve<'a> {
    /// The curve data of a degenerate face.
    pub(crate) fn rank2(scene: &Scene, ex: &'a ExactScene, generators: &[usize]) -> Curve<'a> {
        Curve::Rank2(Pencils::new(scene, ex, generators))
    }
}

/// Whether the point of the face's curve next to the numerical line `through`
/// (two points, from the light on) lies in the relative interior of the face,
/// decided on an exact rational line of the curve within `10⁻⁶` (relative) of
/// it; `None` when no such line is found (then the caller falls back to a
/// numerical test). The exact scene comes from `ex`, called only when the
/// `f64` filter does not decide (most calls never build it). The numerical line is oriented by `direction` (the
/// antipodal point of the curve is the reversed line). `facets` holds one constraint per edge of the face, tight
/// on that edge but not on the face: within the face's span they are its
/// facet inequalities, so a line tight on the generators lies in the relative
/// interior iff it is strictly positive on them.
pub(crate) fn exact_inside<'e>(
    scene: &Scene,
    ex: impl FnOnce() -> &'e ExactScene,
    curve: &Curve<'_>,
    generators: &[usize],
    facets: &[usize],
    through: [[f64; 3]; 2],
    direction: [f64; 3],
) -> Option<bool> {
    let [p, q] = through;
    let dnum = direction;
    let lnum = (dnum[0] * dnum[0] + dnum[1] * dnum[1] + dnum[2] * dnum[2]).sqrt();
    if !(lnum > 0.0 && lnum.is_finite()) {
        return None;
    }
    // the parameter of the point of the line a→b closest to the numerical line
    let closest = |a: [f64; 3], b: [f64; 3]| -> Option<f64> {
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let w0 = [a[0] - p[0], a[1] - p[1], a[2] - p[2]];
        let d3 = |x: [f64; 3], y: [f64; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
        let (aa, bb, cc, dd, ee) = (
            d3(u, u),
            d3(u, dnum),
            d3(dnum, dnum),
            d3(u, w0),
            d3(dnum, w0),
        );
        let den = aa * cc - bb * bb;
        let t = (bb * ee - cc * dd) / den;
        t.is_finite().then_some(t)
    };
    if let Some(b) = filtered_inside(scene, curve, facets, p, dnum, lnum, &closest) {
        return Some(b);
    }
    let ex = ex();
    let candidates: Vec<Line> = match *curve {
        Curve::Regulus([a, b, c]) => {
            let e = scene.edges();
            let t = closest(e[a].from, e[a].to)?;
            let pt = ex.on_segment(e[a].from, e[a].to, t)?;
            let plane_with = |g: usize| -> Option<(V, I)> {
                plane3(&pt, &ex.point(e[g].from)?, &ex.point(e[g].to)?)
            };
            let (n1, c1) = plane_with(b)?;
            let (n2, c2) = plane_with(c)?;
            let d = cross(&n1, &n2);
            let m = sub(&scale(&n2, &c1), &scale(&n1, &c2));
            vec![Line { d, m }]
        }
        Curve::Pencil { v, c } => {
            let e = &scene.edges()[c];
            let t = closest(e.from, e.to)?;
            let pt = ex.on_segment(e.from, e.to, t)?;
            let v = ex.point(v)?;
            // through v (w = 1 after scaling) and pt
            let d = sub(&scale(&pt.x, &v.w), &scale(&v.x, &pt.w));
            let m = cross(&v.x, &pt.x);
            vec![Line { d, m }]
        }
        Curve::Rank2(ref pen) => {
            let pen = pen.as_ref()?;
            // off the polygons (a pencil's centre can be a vertex of one)
            let x0 = ex.point([
                q[0] + 0.25 * (q[0] - p[0]),
                q[1] + 0.25 * (q[1] - p[1]),
                q[2] + 0.25 * (q[2] - p[2]),
            ])?;
            let pp = ex.point(p)?;
            pen.lines_near(&x0, &pp)
                .into_iter()
                .map(|(l, _)| l)
                .collect()
        }
    };
    for ell in candidates {
        if !near(ex, &ell, p, dnum, lnum) {
            continue;
        }
        // orient it like the numerical line
        let along = dot_f(&ell.d, dnum);
        let ell = if along < 0.0 {
            Line {
                d: ell.d.map(|x| -x),
                m: ell.m.map(|x| -x),
            }
        } else {
            ell
        };
        return match strict_sign_on(ex, generators, facets, &ell) {
            Some(s) => Some(s == 1),
            None => continue,
        };
    }
    None
}

/// Whether the exact line is within `10⁻⁶` of the numerical line `p + t d`
/// (directions up to sign, and the distance of `p` from it relative to the
/// scene's size).
fn near(ex: &ExactScene, ell: &Line, p: [f64; 3], d: [f64; 3], len: f64) -> bool {
    let df = ell.d.clone().map(|x| to_f64(&x));
    let mf = ell.m.clone().map(|x| to_f64(&x));
    near_f(df, mf, 2f64.powi(ex.e), p, d, len)
}

/// [`near`] for a line given in `f64` (its foot point times `scale_e` in
/// scene units).
fn near_f(df: [f64; 3], mf: [f64; 3], scale_e: f64, p: [f64; 3], d: [f64; 3], len: f64) -> bool {
    let nd = (df[0] * df[0] + df[1] * df[1] + df[2] * df[2]).sqrt();
    if !(nd > 0.0 && nd.is_finite() && mf.iter().all(|x| x.is_finite())) {
        return false;
    }
    let u = df.map(|x| x / nd);
    let dn = d.map(|x| x / len);
    let c = [
        u[1] * dn[2] - u[2] * dn[1],
        u[2] * dn[0] - u[0] * dn[2],
        u[0] * dn[1] - u[1] * dn[0],
    ];
    let sin = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    // a point of the exact line: d × m / |d|², in scene units
    let foot = [
        (df[1] * mf[2] - df[2] * mf[1]) / (nd * nd) * scale_e,
        (df[2] * mf[0] - df[0] * mf[2]) / (nd * nd) * scale_e,
        (df[0] * mf[1] - df[1] * mf[0]) / (nd * nd) * scale_e,
    ];
    let w = [p[0] - foot[0], p[1] - foot[1], p[2] - foot[2]];
    let off = [
        w[1] * u[2] - w[2] * u[1],
        w[2] * u[0] - w[0] * u[2],
        w[0] * u[1] - w[1] * u[0],
    ];
    let dist = (off[0] * off[0] + off[1] * off[1] + off[2] * off[2]).sqrt();
    sin < 1e-6 && dist < 1e-6 * len.max(1.0)
}

type B3 = [Ball; 3];

fn b3(x: [f64; 3]) -> B3 {
    x.map(Ball::exact)
}

fn bsub(a: &B3, b: &B3) -> B3 {
    std::array::from_fn(|i| a[i].minus(b[i]))
}

fn bcross(a: &B3, b: &B3) -> B3 {
    [
        a[1].times(b[2]).minus(a[2].times(b[1])),
        a[2].times(b[0]).minus(a[0].times(b[2])),
        a[0].times(b[1]).minus(a[1].times(b[0])),
    ]
}

fn bdot(a: &B3, b: &B3) -> Ball {
    a[0].times(b[0])
        .plus(a[1].times(b[1]))
        .plus(a[2].times(b[2]))
}

fn bscale(a: &B3, s: Ball) -> B3 {
    a.map(|x| x.times(s))
}

/// The filter of [`exact_inside`] for the regulus and VE curves: the same
/// line, built in midpoint–radius arithmetic on the input (a positive power
/// of two away from the exact construction, so every sign is the same);
/// `None` when a sign is uncertain (then the big integers decide).
fn filtered_inside(
    scene: &Scene,
    curve: &Curve<'_>,
    facets: &[usize],
    p: [f64; 3],
    dnum: [f64; 3],
    lnum: f64,
    closest: &dyn Fn([f64; 3], [f64; 3]) -> Option<f64>,
) -> Option<bool> {
    let e = scene.edges();
    let on = |a: [f64; 3], b: [f64; 3], t: f64| -> B3 {
        let (a, b) = (b3(a), b3(b));
        let tb = Ball::exact(t);
        std::array::from_fn(|i| a[i].plus(b[i].minus(a[i]).times(tb)))
    };
    let (d, m) = match *curve {
        Curve::Regulus([a, b, c]) => {
            let t = closest(e[a].from, e[a].to)?;
            let pt = on(e[a].from, e[a].to, t);
            let plane_with = |g: usize| -> (B3, Ball) {
                let (u, w) = (b3(e[g].from), b3(e[g].to));
                let n = bcross(&bsub(&u, &pt), &bsub(&w, &pt));
                let c0 = Ball::exact(0.0).minus(bdot(&n, &pt));
                (n, c0)
            };
            let (n1, c1) = plane_with(b);
            let (n2, c2) = plane_with(c);
            let d = bcross(&n1, &n2);
            let m = bsub(&bscale(&n2, c1), &bscale(&n1, c2));
            (d, m)
        }
        Curve::Pencil { v, c } => {
            let t = closest(e[c].from, e[c].to)?;
            let pt = on(e[c].from, e[c].to, t);
            let vb = b3(v);
            (bsub(&pt, &vb), bcross(&vb, &pt))
        }
        Curve::Rank2(_) => return None,
    };
    let mid = |x: &B3| x.map(|b| b.m);
    if !near_f(mid(&d), mid(&m), 1.0, p, dnum, lnum) {
        return None;
    }
    let orient = bdot(&d, &b3(dnum)).sign()?;
    let flip = match orient {
        Sign::Positive => false,
        Sign::Negative => true,
        Sign::Zero => return None,
    };
    let mut certain = true;
    for &h in facets {
        let (hd, hm) = (
            bsub(&b3(e[h].to), &b3(e[h].from)),
            bcross(&b3(e[h].from), &b3(e[h].to)),
        );
        // side = −(d · m_h + m · d_h), negated again for a flipped line
        let s = bdot(&d, &hm).plus(bdot(&m, &hd));
        match s.sign() {
            Some(Sign::Negative) if !flip => {}
            Some(Sign::Positive) if flip => {}
            Some(_) => return Some(false),
            None => certain = false,
        }
    }
    certain.then_some(true)
}
