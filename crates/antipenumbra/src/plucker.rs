//! Plücker coordinates of directed lines (paper, section 2).
//!
//! A directed line through `p` then `q` maps to the six-tuple of 2×2 minors of
//! `[[px, py, pz, 1], [qx, qy, qz, 1]]` in the paper's order:
//!
//! ```text
//! π0 = px qy − qx py    π1 = px qz − qx pz    π2 = px − qx
//! π3 = py qz − qy pz    π4 = pz − qz          π5 = qy − py
//! ```
//!
//! and the side relation is the permuted inner product
//! `a ⊙ b = a0 b4 + a1 b5 + a2 b3 + a4 b0 + a5 b1 + a3 b2`.
//! Positive means `b` passes `a` with the fingers of a right hand whose thumb
//! points along `a`; zero means the lines are coplanar (meet or are parallel).
//! A six-tuple `x` is a real line exactly when `x ⊙ x = 0` (the Plücker quadric).
//!
//! Types here are `f64` *constructions*. Exact signs of side products of lines
//! given by `f64` points are [`crate::kernel::predicates::side_sign`].

use crate::vec3::{cross, dot};

/// A point of oriented projective five-space: the Plücker coordinates of a
/// directed line (if on the quadric) or of an imaginary line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plucker(pub [f64; 6]);

impl Plucker {
    /// The directed line through `p` then `q`.
    pub fn from_points(p: [f64; 3], q: [f64; 3]) -> Plucker {
        Plucker([
            p[0] * q[1] - q[0] * p[1],
            p[0] * q[2] - q[0] * p[2],
            p[0] - q[0],
            p[1] * q[2] - q[1] * p[2],
            p[2] - q[2],
            q[1] - p[1],
        ])
    }

    /// The permuted inner product `self ⊙ other` (paper, equation 2).
    pub fn side(&self, other: &Plucker) -> f64 {
        side(&self.0, &other.0)
    }

    /// `self ⊙ self`: zero exactly for real lines.
    pub fn quadric(&self) -> f64 {
        2.0 * (self.0[0] * self.0[4] + self.0[1] * self.0[5] + self.0[2] * self.0[3])
    }

    /// Direction `q − p` of the line (for a point built by [`Plucker::from_points`]).
    pub fn direction(&self) -> [f64; 3] {
        [-self.0[2], self.0[5], -self.0[4]]
    }

    /// Moment `p × q` of the line.
    pub fn moment(&self) -> [f64; 3] {
        [self.0[3], -self.0[1], self.0[0]]
    }

    /// The hyperplane coefficients `a` with `x · a = x ⊙ self` for every `x`.
    pub fn hyperplane(&self) -> [f64; 6] {
        permute(&self.0)
    }

    /// Reconstructs the 3D line of a point on (or near) the quadric: the point of
    /// the line closest to the origin and its direction. `None` when the
    /// direction vanishes (a line at infinity).
    pub fn to_line(&self) -> Option<([f64; 3], [f64; 3])> {
        let d = self.direction();
        let m = self.moment();
        let dd = dot(d, d);
        if !(dd.is_finite() && dd > 0.0) {
            return None;
        }
        // m = p × d for any point p of the line; d × m / |d|² is the foot of the
        // perpendicular from the origin.
        let c = cross(d, m);
        Some(([c[0] / dd, c[1] / dd, c[2] / dd], d))
    }

    /// Where the line crosses the plane `n · x = n · o`; `None` when parallel.
    pub fn cross_plane(&self, o: [f64; 3], n: [f64; 3]) -> Option<[f64; 3]> {
        let (p, d) = self.to_line()?;
        let nd = dot(n, d);
        if nd == 0.0 || !nd.is_finite() {
            return None;
        }
        let s = (dot(n, o) - dot(n, p)) / nd;
        Some([p[0] + s * d[0], p[1] + s * d[1], p[2] + s * d[2]])
    }

    /// Scales to unit Euclidean norm (the same oriented projective point).
    pub fn normalized(&self) -> Plucker {
        let n = self.0.iter().map(|v| v * v).sum::<f64>().sqrt();
        if n > 0.0 {
            Plucker(self.0.map(|v| v / n))
        } else {
            *self
        }
    }
}

/// `a ⊙ b` on raw six-tuples.
pub fn side(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a[0] * b[4] + a[1] * b[5] + a[2] * b[3] + a[4] * b[0] + a[5] * b[1] + a[3] * b[2]
}

/// `a ⊙ b` on interval six-tuples (a filter for the exact sign).
pub(crate) fn side_ball(
    a: &[crate::kernel::filter::Ball; 6],
    b: &[crate::kernel::filter::Ball; 6],
) -> crate::kernel::filter::Ball {
    a[0].times(b[4])
        .plus(a[1].times(b[5]))
        .plus(a[2].times(b[3]))
        .plus(a[4].times(b[0]))
        .plus(a[5].times(b[1]))
        .plus(a[3].times(b[2]))
}

/// `a ⊙ b` on integer six-tuples, exactly.
pub(crate) fn side_exact(
    a: &[num_bigint::BigInt; 6],
    b: &[num_bigint::BigInt; 6],
) -> num_bigint::BigInt {
    &a[0] * &b[4] + &a[1] * &b[5] + &a[2] * &b[3] + &a[4] * &b[0] + &a[5] * &b[1] + &a[3] * &b[2]
}

/// The permutation `J` with `x ⊙ y = x · J y`.
pub fn permute(p: &[f64; 6]) -> [f64; 6] {
    [p[4], p[5], p[3], p[2], p[0], p[1]]
}

/// Index `j` such that the permutation `J` maps coordinate `i` to `PERM[i]`:
/// `(J y)[i] = y[PERM[i]]`.
pub const PERM: [usize; 6] = [4, 5, 3, 2, 0, 1];

/// What [`lines_through_four`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum FourLines {
    /// No real transversal.
    None,
    /// One (tangent) or two transversals, each as Plücker coordinates.
    Lines(Vec<Plucker>),
    /// The four lines have infinitely many transversals (they are linearly
    /// dependent in Plücker space, or the quadric vanishes on their common
    /// transversal pencil). The vectors span the null space of the constraints.
    Family(Vec<Plucker>),
}

/// The real lines meeting four given lines, in `f64` (a construction; the
/// brute-force reference uses it). Each transversal is returned in one
/// orientation; its negation is the same undirected line.
pub fn lines_through_four(lines: [&Plucker; 4]) -> FourLines {
    // Rows a_k = J Π_k; the transversals x satisfy a_k · x = 0 and x ⊙ x = 0.
    let mut m = [[0.0f64; 6]; 4];
    for (k, l) in lines.iter().enumerate() {
        m[k] = l.hyperplane();
    }
    let null = null_space(&m);
    match null.len() {
        0 | 1 => {
            // rank > 4 is impossible for 4 rows; an empty null space cannot occur.
            if let Some(x) = null.first() {
                let p = Plucker(*x);
                if p.quadric().abs() <= 1e-12 * norm2(x) {
                    return FourLines::Lines(vec![p.normalized()]);
                }
            }
            FourLines::None
        }
        2 => {
            let (u, v) = (Plucker(null[0]), Plucker(null[1]));
            // (s u + t v) ⊙ (s u + t v) = s² A + 2 s t B + t² C
            let a = u.quadric() / 2.0;
            let b = u.side(&v) / 2.0;
            let c = v.quadric() / 2.0;
            let scale = (a.abs() + b.abs() + c.abs()).max(f64::MIN_POSITIVE);
            // u and v are orthonormal, so a, b and c are O(1) for a pencil that is
            // not on the quadric; a pencil of real lines computes as rounding
            // noise. (A test relative to `scale` itself could never succeed
            // unless all three were exactly zero.)
            if a.abs().max(b.abs()).max(c.abs()) <= FAMILY_TOL {
                return FourLines::Family(vec![u, v]);
            }
            let disc = b * b - a * c;
            if disc < -1e-14 * scale * scale {
                return FourLines::None;
            }
            let disc = disc.max(0.0).sqrt();
            let mut out = Vec::new();
            // roots of A s² + 2 B s t + C t² = 0, numerically stable
            let roots: Vec<(f64, f64)> = if a.abs() >= c.abs() {
                // s/t = (−B ± √disc)/A
                let q = -b - b.signum() * disc;
                if q != 0.0 {
                    vec![(q, a), (c, q)]
                } else {
                    vec![(0.0, 1.0), (1.0, 0.0)]
                }
            } else {
                let q = -b - b.signum() * disc;
                if q != 0.0 {
                    vec![(c, q), (q, a)]
                } else {
                    vec![(1.0, 0.0), (0.0, 1.0)]
                }
            };
            for (s, t) in roots {
                let x = Plucker(std::array::from_fn(|i| s * u.0[i] + t * v.0[i])).normalized();
                if !out.iter().any(|y: &Plucker| same_point(y, &x)) {
                    out.push(x);
                }
            }
            if disc == 0.0 {
                out.truncate(1);
            }
            FourLines::Lines(out)
        }
        _ => FourLines::Family(null.into_iter().map(Plucker).collect()),
    }
}

/// How many real lines meet four given lines, decided exactly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TransversalCount {
    /// No real transversal.
    None,
    /// Exactly one (the quadric is tangent to the pencil of solutions).
    One,
    /// Exactly two.
    Two,
    /// Infinitely many.
    Family,
}

/// The number of real lines meeting the four lines through the given pairs of
/// `f64` points, decided exactly: the four Plücker rows (exact integers) span
/// a null space of dimension `6 − rank`; for rank 4 it is spanned by two
/// generalised cross products `u`, `w` of the rows with two unit vectors, and
/// the transversals are the real roots of `(su + tw) ⊙ (su + tw) = 0`, counted
/// with the exact signs of `u⊙u`, `u⊙w`, `w⊙w` and the discriminant. Each
/// transversal counts once (not once per orientation).
pub fn count_lines_through_four(lines: [([f64; 3], [f64; 3]); 4]) -> TransversalCount {
    use crate::kernel::exact;
    use crate::kernel::Sign;
    use num_bigint::BigInt;
    use num_traits::{One, Zero};
    let rows: Vec<[BigInt; 6]> = lines
        .iter()
        .map(|(p, q)| exact::plucker_row(*p, *q))
        .collect();
    let refs: Vec<&[BigInt; 6]> = rows.iter().collect();
    if exact::rank(&refs, 6) < 4 {
        return TransversalCount::Family;
    }
    // rows are J·Π; null vectors x of the rows are Plücker points with
    // x ⊙ Π_k = 0.
    let unit = |i: usize| -> [BigInt; 6] {
        std::array::from_fn(|j| {
            if i == j {
                BigInt::one()
            } else {
                BigInt::zero()
            }
        })
    };
    let mut basis: Vec<[BigInt; 6]> = Vec::new();
    'outer: for i in 0..6 {
        for j in i + 1..6 {
            let (ei, ej) = (unit(i), unit(j));
            let mut r5: Vec<&[BigInt; 6]> = refs.clone();
            r5.push(&ei);
            let u = exact::cross(&r5, 6);
            r5.pop();
            r5.push(&ej);
            let w = exact::cross(&r5, 6);
            let uw = [&u, &w];
            if u.iter().any(|v| !v.is_zero())
                && w.iter().any(|v| !v.is_zero())
                && exact::rank(&uw, 6) == 2
            {
                basis = vec![u, w];
                break 'outer;
            }
        }
    }
    let (u, w) = (&basis[0], &basis[1]);
    let side = side_exact;
    let (a, b, c) = (side(u, u), side(u, w), side(w, w));
    if a.is_zero() && b.is_zero() && c.is_zero() {
        return TransversalCount::Family;
    }
    match exact::sign(&(&b * &b - &a * &c)) {
        Sign::Positive => TransversalCount::Two,
        Sign::Zero => TransversalCount::One,
        Sign::Negative => TransversalCount::None,
    }
}

fn norm2(x: &[f64; 6]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>()
}

fn same_point(a: &Plucker, b: &Plucker) -> bool {
    let d1: f64 = (0..6).map(|i| (a.0[i] - b.0[i]).abs()).sum();
    let d2: f64 = (0..6).map(|i| (a.0[i] + b.0[i]).abs()).sum();
    d1.min(d2) < 1e-9
}

/// Absolute tolerance on the quadric restricted to an orthonormal null-space
/// basis below which the transversal pencil counts as a family of real lines.
const FAMILY_TOL: f64 = 1e-12;

/// Orthonormal basis of the null space of a 4×6 matrix (SVD-free: Gram–Schmidt
/// on the complement of the row space, with a relative rank threshold). Rows are
/// normalised first (the null space does not change), and the complement is
/// completed greedily from the unit vector with the largest residual, so every
/// null vector is normalised from a residual of length at least `1/√6` and keeps
/// full accuracy.
fn null_space(m: &[[f64; 6]; 4]) -> Vec<[f64; 6]> {
    let project_out = |v: &mut [f64; 6], basis: &[[f64; 6]]| {
        for _ in 0..2 {
            for b in basis {
                let d: f64 = (0..6).map(|i| v[i] * b[i]).sum();
                for i in 0..6 {
                    v[i] -= d * b[i];
                }
            }
        }
    };
    // Orthonormalise the (normalised) rows.
    let mut basis: Vec<[f64; 6]> = Vec::new();
    for r in m {
        let n = norm2(r).sqrt();
        if !(n.is_finite() && n > 0.0) {
            continue;
        }
        let mut v = r.map(|x| x / n);
        project_out(&mut v, &basis);
        let n = norm2(&v).sqrt();
        if n > 1e-10 {
            basis.push(v.map(|x| x / n));
        }
    }
    let row_rank = basis.len();
    let mut used = [false; 6];
    while basis.len() < 6 {
        let mut best: Option<(usize, [f64; 6], f64)> = None;
        for (j, &taken) in used.iter().enumerate() {
            if taken {
                continue;
            }
            let mut v = [0.0; 6];
            v[j] = 1.0;
            project_out(&mut v, &basis);
            let n = norm2(&v).sqrt();
            if best.as_ref().is_none_or(|b| n > b.2) {
                best = Some((j, v, n));
            }
        }
        let Some((j, v, n)) = best else { break };
        if n.is_nan() || n <= 1e-6 {
            break;
        }
        used[j] = true;
        basis.push(v.map(|x| x / n));
    }
    basis.split_off(row_rank)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_count_agrees_with_the_f64_construction_on_random_lines() {
        let mut z: u64 = 7;
        let mut next = || {
            z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((x ^ (x >> 31)) >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
        };
        let mut seen = [0usize; 3];
        for _ in 0..2000 {
            let four: [([f64; 3], [f64; 3]); 4] =
                std::array::from_fn(|_| ([next(), next(), next()], [next(), next(), next()]));
            let exact = count_lines_through_four(four);
            let pl = four.map(|(p, q)| Plucker::from_points(p, q).normalized());
            let approx = lines_through_four([&pl[0], &pl[1], &pl[2], &pl[3]]);
            let n = match approx {
                FourLines::None => 0,
                FourLines::Lines(v) => v.len(),
                FourLines::Family(_) => 99,
            };
            match exact {
                TransversalCount::None => assert_eq!(n, 0),
                TransversalCount::Two => assert_eq!(n, 2),
                other => panic!("generic lines gave {other:?}"),
            }
            seen[n.min(2)] += 1;
        }
        assert!(seen[0] > 100 && seen[2] > 100, "{seen:?}");
    }

    #[test]
    fn exact_transversal_counts() {
        // One ruling of the saddle z = x·y: the lines x = a, z = a·y, exact in
        // f64 for small integers a. Four of them have the whole other ruling
        // (y = b, z = b·x) as transversals.
        let ruling = |a: f64| ([a, 0.0, 0.0], [a, 1.0, a]);
        let four = [0.0, 1.0, 2.0, 3.0].map(ruling);
        assert_eq!(count_lines_through_four(four), TransversalCount::Family);
        // Three lines of the ruling and a fourth line: the transversals are the
        // lines of the other ruling through the fourth line's points on the
        // saddle. The line x = y = t, z = c meets it where t² = c.
        let mut l = four;
        l[3] = ([0.0, 0.0, 1.0], [1.0, 1.0, 1.0]);
        assert_eq!(count_lines_through_four(l), TransversalCount::Two);
        l[3] = ([0.0, 0.0, 0.0], [1.0, 1.0, 0.0]);
        assert_eq!(count_lines_through_four(l), TransversalCount::One);
        l[3] = ([0.0, 0.0, -1.0], [1.0, 1.0, -1.0]);
        assert_eq!(count_lines_through_four(l), TransversalCount::None);
        // Four lines through one point: a family (all lines through it).
        let o = [1.0, 2.0, 3.0];
        let star = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
        ]
        .map(|d| (o, [o[0] + d[0], o[1] + d[1], o[2] + d[2]]));
        assert_eq!(count_lines_through_four(star), TransversalCount::Family);
    }

    #[test]
    fn real_lines_lie_on_the_quadric() {
        let l = Plucker::from_points([1.0, 2.0, 3.0], [-4.0, 0.5, 7.0]);
        assert_eq!(l.quadric(), 0.0);
    }

    #[test]
    fn side_is_zero_for_meeting_lines_and_antisymmetric_in_direction() {
        let a = Plucker::from_points([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        let b = Plucker::from_points([0.0, 0.0, 0.0], [0.0, 1.0, 3.0]);
        assert_eq!(a.side(&b), 0.0);
        let c = Plucker::from_points([0.0, 1.0, 1.0], [0.0, 2.0, 1.0]);
        let c_rev = Plucker::from_points([0.0, 2.0, 1.0], [0.0, 1.0, 1.0]);
        assert!(a.side(&c) != 0.0);
        assert_eq!(a.side(&c), -a.side(&c_rev));
        assert_eq!(a.side(&c), c.side(&a));
    }

    #[test]
    fn reconstruction_returns_the_line() {
        let p = [1.0, 2.0, 3.0];
        let q = [-4.0, 0.5, 7.0];
        let l = Plucker::from_points(p, q);
        let (o, d) = l.to_line().unwrap();
        // o is on the line: (o − p) × d = 0
        let op = [o[0] - p[0], o[1] - p[1], o[2] - p[2]];
        let c = cross(op, d);
        assert!(c.iter().all(|v| v.abs() < 1e-9));
        let dir = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
        assert!(dot(d, dir) > 0.0);
        let x = l.cross_plane([0.0, 0.0, 7.0], [0.0, 0.0, 1.0]).unwrap();
        assert!((x[0] + 4.0).abs() < 1e-12 && (x[1] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn four_skew_lines_have_up_to_two_transversals() {
        // Four lines of one ruling of the hyperboloid x² + y² − z² = 1 have the
        // whole other ruling as transversals; perturb the fourth to get two.
        let gen = |t: f64, z0: f64| {
            let p = [t.cos(), t.sin(), 0.0];
            let d = [-t.sin(), t.cos(), 1.0];
            let _ = z0;
            Plucker::from_points(p, [p[0] + d[0], p[1] + d[1], p[2] + d[2]])
        };
        let l: Vec<Plucker> = [0.0, 1.0, 2.0, 3.5].iter().map(|&t| gen(t, 0.0)).collect();
        match lines_through_four([&l[0], &l[1], &l[2], &l[3]]) {
            FourLines::Family(_) => {}
            other => panic!("expected a family, got {other:?}"),
        }
        // The fourth line must cross the hyperboloid x² + y² − z² = 1 (the line
        // from (0, 0, −5) to (1, 0.3, 5) misses it: no transversal at all).
        // This one runs from inside (the origin) to outside, crossing it twice.
        let l4 = Plucker::from_points([0.0, 0.0, 0.0], [3.0, 0.5, 0.2]);
        match lines_through_four([&l[0], &l[1], &l[2], &l4]) {
            FourLines::Lines(v) => {
                assert_eq!(v.len(), 2);
                for x in &v {
                    assert!(x.quadric().abs() < 1e-9);
                    for y in [&l[0], &l[1], &l[2], &l4] {
                        assert!(x.side(&y.normalized()).abs() < 1e-9);
                    }
                }
            }
            other => panic!("expected lines, got {other:?}"),
        }
        let miss = Plucker::from_points([0.0, 0.0, -5.0], [1.0, 0.3, 5.0]);
        assert_eq!(
            lines_through_four([&l[0], &l[1], &l[2], &miss]),
            FourLines::None
        );
    }

    #[test]
    fn a_pencil_of_real_transversals_is_a_family() {
        // Three sides of a triangle in z = 0 and a line piercing that plane at
        // (0.3, 0.2, 0): the transversals are the lines of z = 0 through the
        // piercing point, a pencil on the quadric. Rounding makes the restricted
        // quadric tiny but not exactly zero.
        let a = [0.1, 0.0, 0.0];
        let b = [1.3, 0.1, 0.0];
        let c = [0.2, 0.9, 0.0];
        let l = [
            Plucker::from_points(a, b),
            Plucker::from_points(b, c),
            Plucker::from_points(c, a),
            Plucker::from_points([0.3, 0.2, 0.0], [0.7, -0.1, 1.3]),
        ];
        match lines_through_four([&l[0], &l[1], &l[2], &l[3]]) {
            FourLines::Family(basis) => {
                assert_eq!(basis.len(), 2);
                for x in &basis {
                    assert!(x.quadric().abs() < 1e-12);
                    for y in &l {
                        assert!(x.side(&y.normalized()).abs() < 1e-12);
                    }
                }
            }
            other => panic!("expected a family, got {other:?}"),
        }
    }

    #[test]
    fn null_vectors_are_accurate_for_unbalanced_rows() {
        // Rows of very different lengths (a short edge far away, a long one near
        // the origin) must not lose accuracy in the null vectors.
        let l = [
            Plucker::from_points([0.0, 0.0, 0.0], [1e3, 1.0, 2.0]),
            Plucker::from_points([5.0, 7.0, 1.0], [5.001, 7.0, 1.002]),
            Plucker::from_points([-1.0, 2.0, 3.0], [2.0, -1.0, 0.5]),
            Plucker::from_points([0.5, 0.5, -2.0], [0.25, 1.5, 4.0]),
        ];
        let m: [[f64; 6]; 4] = std::array::from_fn(|k| l[k].normalized().hyperplane());
        let null = null_space(&m);
        assert_eq!(null.len(), 2);
        for x in &null {
            assert!((norm2(x) - 1.0).abs() < 1e-14);
            for r in &m {
                let d: f64 = (0..6).map(|i| r[i] * x[i]).sum();
                assert!(d.abs() < 1e-14, "{d}");
            }
        }
    }
}
