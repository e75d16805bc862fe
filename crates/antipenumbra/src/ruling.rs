//! The exact class of a swath on a regulus with any number of generators,
//! by the *other ruling* (paper, section 5; the probe-line criterion of the
//! `containment` module without a probe line).
//!
//! # The criterion
//!
//! With `W` the span of the swath's face and `G` its generators, the swath is
//! penumbral iff `y` or `−y` lies in `cone{Π(e_g) : g ∈ G}`, where `y` is the
//! line through a point `X` of a swath line `ℓ`, beyond the last hole, that
//! meets every line of `W` (`containment`, module documentation). When the
//! form `x ⊙ x` on `W` has rank 3 (a proper conic: the swath is a piece of a
//! regulus) the same holds on `W^⊥ = span(G)`: `C' = W^⊥ ∩ Q` is a proper
//! conic, the *other ruling* of the regulus, and it holds every generator
//! (each meets every line of the swath) and every `y`. Distinct points of a
//! proper conic have a non-zero side product, so the generators are pairwise
//! skew, from distinct polygons (two edges of one polygon meet).
//!
//! A plane `span(g_i, g_j)` meets `C'` only at `±g_i`, `±g_j`, so as `y` moves
//! on `C'` its membership in `±cone(G)` changes only at generators. The map
//! sending a point of `ℓ` to the line of the other ruling through it is a
//! projective bijection from `ℓ` onto `C'` (as unoriented lines, a circle
//! `RP¹`); `ℓ` meets the generator of polygon `k` at its crossing of `k`'s
//! plane, so along `ℓ` the generators come in polygon order, and the points
//! beyond the last hole (through infinity back to the light) map to the arc
//! of `C'` between the generators of the last and of the first polygon that
//! holds no other generator. The class is therefore decided at **any**
//! point of that open arc, independently of `ℓ`, and the arc is found
//! combinatorially.
//!
//! # Exactness
//!
//! Everything is rational. Take three generators `g_1, g_2, g_3` as a basis of
//! `W^⊥` (big integers from the input scaled by one power of two) with
//! `G_ij = g_i ⊙ g_j ≠ 0`; `C'` is `G_12 ab + G_13 ac + G_23 bc = 0` in
//! coordinates `(a, b, c)`, which has the rational parametrisation
//! `(a, b, c) = (G_23 βγ, G_13 αγ, G_12 αβ)`, `α + β + γ = 0`, by
//! `(α : β) ∈ RP¹` (the three basis points at `(0 : 1)`, `(1 : 0)`,
//! `(1 : −1)`). Every other generator is solved for in the basis (Cramer;
//! checked on all six coordinates), its parameter read off and checked; the
//! parameters are sorted exactly in the affine chart `α/β`, the arc between
//! the last and the first polygon's generators is checked to be between
//! neighbours in the cyclic order (and the whole order to follow the
//! polygons), a rational parameter strictly inside it gives `y`, and cone
//! membership is Cramer's rule on every independent triple. Anything
//! unexpected (fewer than three independent generators, a generator outside
//! the span, a zero `G_ij`, an order that does not follow the polygons)
//! returns `None`.
//!
//! For three skew generators this is the paper's EEE test; the tests check
//! that it agrees with it on every EEE swath of the random suites.

use num_bigint::BigInt;
use num_traits::{Signed, Zero};

use crate::kernel::exact::{min_exponent, to_int};
use crate::scene::Scene;
use crate::swath::SwathClass;

type I = BigInt;
/// A line as `(d, m)`: direction `b − a`, moment `a × b`.
type L6 = [I; 6];
type V3 = [I; 3];

fn det3(a: &V3, b: &V3, c: &V3) -> I {
    &a[0] * (&b[1] * &c[2] - &b[2] * &c[1]) - &a[1] * (&b[0] * &c[2] - &b[2] * &c[0])
        + &a[2] * (&b[0] * &c[1] - &b[1] * &c[0])
}

fn cross(a: &V3, b: &V3) -> V3 {
    [
        &a[1] * &b[2] - &a[2] * &b[1],
        &a[2] * &b[0] - &a[0] * &b[2],
        &a[0] * &b[1] - &a[1] * &b[0],
    ]
}

/// The side product in the crate's convention: `−(d_a · m_b + m_a · d_b)`.
fn side(a: &L6, b: &L6) -> I {
    let mut s = I::zero();
    for k in 0..3 {
        s += &a[k] * &b[k + 3] + &a[k + 3] * &b[k];
    }
    -s
}

/// The generator edges as exact integer lines (the input scaled by one power
/// of two).
fn exact_lines(scene: &Scene, generators: &[usize]) -> Vec<L6> {
    let edges = scene.edges();
    let pts: Vec<[f64; 3]> = generators
        .iter()
        .flat_map(|&g| [edges[g].from, edges[g].to])
        .collect();
    let e = min_exponent(pts.iter().flatten().copied());
    let int = |p: [f64; 3]| -> V3 { p.map(|x| to_int(x, e)) };
    generators
        .iter()
        .map(|&g| {
            let (a, b) = (int(edges[g].from), int(edges[g].to));
            let m = cross(&a, &b);
            [
                &b[0] - &a[0],
                &b[1] - &a[1],
                &b[2] - &a[2],
                m[0].clone(),
                m[1].clone(),
                m[2].clone(),
            ]
        })
        .collect()
}

/// Whether `y` is a non-negative combination of `gens` (Cramer's rule on
/// every independent triple, Carathéodory).
fn in_cone(y: &V3, gens: &[V3]) -> bool {
    let k = gens.len();
    for a in 0..k {
        for b in a + 1..k {
            for c in b + 1..k {
                let d = det3(&gens[a], &gens[b], &gens[c]);
                if d.is_zero() {
                    continue;
                }
                let s = I::from(d.signum());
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

/// A point `(α : β)` of `RP¹` normalised to `β > 0`, or `(1 : 0)` (infinity).
#[derive(Clone, Debug)]
struct Param {
    a: I,
    b: I,
}

impl Param {
    fn new(a: I, b: I) -> Option<Param> {
        if b.is_zero() {
            return (!a.is_zero()).then(|| Param {
                a: I::from(1),
                b: I::zero(),
            });
        }
        Some(if b.is_negative() {
            Param { a: -a, b: -b }
        } else {
            Param { a, b }
        })
    }

    fn is_inf(&self) -> bool {
        self.b.is_zero()
    }

    fn same(&self, o: &Param) -> bool {
        &self.a * &o.b == &o.a * &self.b
    }

    /// The order of the affine chart `α/β`, infinity last.
    fn cmp(&self, o: &Param) -> std::cmp::Ordering {
        match (self.is_inf(), o.is_inf()) {
            (true, true) => std::cmp::Ordering::Equal,
            (true, false) => std::cmp::Ordering::Greater,
            (false, true) => std::cmp::Ordering::Less,
            (false, false) => (&self.a * &o.b).cmp(&(&o.a * &self.b)),
        }
    }
}

/// The exact class of a swath whose face has a form of rank 3 with
/// generator edges `generators` (module documentation); `None` when the
/// generators do not span a proper conic or their order along it does not
/// follow the polygons.
pub(crate) fn ruling_class(scene: &Scene, generators: &[usize]) -> Option<SwathClass> {
    let lines = exact_lines(scene, generators);
    let polys: Vec<usize> = generators
        .iter()
        .map(|&g| scene.edges()[g].polygon)
        .collect();
    // a basis: the first independent triple, and three columns where it is
    let n = lines.len();
    let cols_of = |i: usize, j: usize, k: usize| -> Option<([usize; 3], I)> {
        for c0 in 0..6 {
            for c1 in c0 + 1..6 {
                for c2 in c1 + 1..6 {
                    let r = |l: &L6| -> V3 { [l[c0].clone(), l[c1].clone(), l[c2].clone()] };
                    let d = det3(&r(&lines[i]), &r(&lines[j]), &r(&lines[k]));
                    if !d.is_zero() {
                        return Some(([c0, c1, c2], d));
                    }
                }
            }
        }
        None
    };
    let mut found = None;
    'search: for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                if let Some((cols, d)) = cols_of(i, j, k) {
                    found = Some(([i, j, k], cols, d));
                    break 'search;
                }
            }
        }
    }
    let ([i1, i2, i3], cols, d) = found?;
    let basis = [&lines[i1], &lines[i2], &lines[i3]];
    let g12 = side(basis[0], basis[1]);
    let g13 = side(basis[0], basis[2]);
    let g23 = side(basis[1], basis[2]);
    if g12.is_zero() || g13.is_zero() || g23.is_zero() {
        return None;
    }
    let r = |l: &L6| -> V3 { cols.map(|c| l[c].clone()) };
    let rb = basis.map(r);
    // coordinates of every generator in the basis, scaled by d (Cramer),
    // checked on all six coordinates
    let mut coords: Vec<V3> = Vec::with_capacity(n);
    for l in &lines {
        let t = r(l);
        let c: V3 = [
            det3(&t, &rb[1], &rb[2]),
            det3(&rb[0], &t, &rb[2]),
            det3(&rb[0], &rb[1], &t),
        ];
        let ok = (0..6).all(|k| {
            &c[0] * &basis[0][k] + &c[1] * &basis[1][k] + &c[2] * &basis[2][k] == &d * &l[k]
        });
        if !ok {
            return None;
        }
        coords.push(c);
    }
    let point = |p: &Param| -> V3 {
        let g = -(&p.a + &p.b);
        [&g23 * &p.b * &g, &g13 * &p.a * &g, &g12 * &p.a * &p.b]
    };
    // the parameter of each generator, checked to give its point
    let mut params: Vec<Param> = Vec::with_capacity(n);
    for c in &coords {
        let p = if c[0].is_zero() && c[1].is_zero() {
            Param::new(I::from(1), I::from(-1))?
        } else {
            Param::new(&g23 * &c[1], &g13 * &c[0])?
        };
        if cross(&point(&p), c).iter().any(|x| !x.is_zero()) {
            return None;
        }
        params.push(p);
    }
    // distinct points with their polygons, in the cyclic order of RP¹
    let mut pts: Vec<(Param, Vec<usize>)> = Vec::new();
    for (p, &k) in params.iter().zip(&polys) {
        match pts.iter_mut().find(|(q, _)| q.same(p)) {
            Some((_, ks)) => ks.push(k),
            None => pts.push((p.clone(), vec![k])),
        }
    }
    pts.sort_by(|x, y| x.0.cmp(&y.0));
    let m = pts.len();
    if m < 3 {
        return None;
    }
    let lo = *polys.iter().min()?;
    let hi = *polys.iter().max()?;
    let first = pts.iter().position(|(_, ks)| ks.contains(&lo))?;
    let last = pts.iter().position(|(_, ks)| ks.contains(&hi))?;
    // from the first polygon's point away from the last one's, the polygons
    // must increase all the way round to the last
    let step = if (first + 1) % m == last {
        m - 1
    } else if (last + 1) % m == first {
        1
    } else {
        return None;
    };
    let mut at = first;
    for _ in 0..m - 1 {
        let next = (at + step) % m;
        let prev_max = pts[at].1.iter().max()?;
        let next_min = pts[next].1.iter().min()?;
        if prev_max >= next_min {
            return None;
        }
        at = next;
    }
    if at != last {
        return None;
    }
    // a parameter strictly inside the arc between the two neighbours
    let (u, v) = (first.min(last), first.max(last));
    let (pu, pv) = (&pts[u].0, &pts[v].0);
    let t = if v == u + 1 && m > 2 && !(u == 0 && v == m - 1) {
        if pv.is_inf() {
            Param::new(&pu.a + &pu.b, pu.b.clone())?
        } else {
            Param::new(&pu.a * &pv.b + &pv.a * &pu.b, I::from(2) * &pu.b * &pv.b)?
        }
    } else if pv.is_inf() {
        // the arc from the largest point (infinity) round to the smallest
        Param::new(&pu.a - &pu.b, pu.b.clone())?
    } else {
        Param::new(I::from(1), I::zero())?
    };
    let y = point(&t);
    let neg = y.clone().map(|x| -x);
    Some(if in_cone(&y, &coords) || in_cone(&neg, &coords) {
        SwathClass::Penumbral
    } else {
        SwathClass::Internal
    })
}
