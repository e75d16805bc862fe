//! Exact integer arithmetic for the fallback path.
//!
//! Every finite `f64` is a dyadic rational `m · 2^e`. A Plücker row of an edge
//! through two `f64` points is a vector of sums of products of such numbers; we
//! compute it exactly as integers times one power of two per row. Positive
//! scaling of a row never changes the sign of a determinant, of a dot product
//! with a ray, or of the quadric forms used by the algorithms, so the power of
//! two is dropped.

use num_bigint::BigInt;
use num_traits::{Signed, Zero};

use super::predicates::Sign;

/// `x = m · 2^e` exactly, with `m` an odd integer (or 0).
pub fn decompose(x: f64) -> (i64, i32) {
    if x == 0.0 {
        return (0, 0);
    }
    let bits = x.to_bits();
    let sign = if bits >> 63 == 1 { -1i64 } else { 1 };
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = (bits & ((1u64 << 52) - 1)) as i64;
    let (mut m, mut e) = if exp == 0 {
        (frac, -1074)
    } else {
        (frac | (1i64 << 52), exp - 1075)
    };
    let tz = m.trailing_zeros();
    m >>= tz;
    e += tz as i32;
    (sign * m, e)
}

/// The smallest exponent `e` of the nonzero values' decompositions ([`decompose`]),
/// or 0 when all are zero: every value is then an integer times `2^e`.
pub fn min_exponent(values: impl IntoIterator<Item = f64>) -> i32 {
    values
        .into_iter()
        .filter(|&x| x != 0.0)
        .map(|x| decompose(x).1)
        .min()
        .unwrap_or(0)
}

/// `x / 2^e` as an integer; exact when `e` is at most `x`'s exponent (for
/// example `e = min_exponent(..)` over values including `x`).
pub fn to_int(x: f64, e: i32) -> BigInt {
    let (m, ex) = decompose(x);
    if m == 0 {
        return BigInt::zero();
    }
    debug_assert!(ex >= e, "{x} is not a multiple of 2^{e}");
    BigInt::from(m) << (ex - e) as usize
}

/// An exact dyadic number `mant · 2^exp`.
#[derive(Debug, Clone)]
struct Dyadic {
    mant: BigInt,
    exp: i32,
}

impl Dyadic {
    fn of(x: f64) -> Dyadic {
        let (m, e) = decompose(x);
        Dyadic {
            mant: BigInt::from(m),
            exp: e,
        }
    }
    fn mul(&self, o: &Dyadic) -> Dyadic {
        Dyadic {
            mant: &self.mant * &o.mant,
            exp: self.exp + o.exp,
        }
    }
    fn sub(&self, o: &Dyadic) -> Dyadic {
        let e = self.exp.min(o.exp);
        let a = &self.mant << (self.exp - e) as usize;
        let b = &o.mant << (o.exp - e) as usize;
        Dyadic {
            mant: a - b,
            exp: e,
        }
    }
}

/// The exact Plücker hyperplane row `J Π(a→b)` (so that `x · row = x ⊙ Π`), as
/// integers times a positive power of two that is dropped.
pub fn plucker_row(a: [f64; 3], b: [f64; 3]) -> [BigInt; 6] {
    let p = a.map(Dyadic::of);
    let q = b.map(Dyadic::of);
    let pi = [
        p[0].mul(&q[1]).sub(&q[0].mul(&p[1])),
        p[0].mul(&q[2]).sub(&q[0].mul(&p[2])),
        p[0].sub(&q[0]),
        p[1].mul(&q[2]).sub(&q[1].mul(&p[2])),
        p[2].sub(&q[2]),
        q[1].sub(&p[1]),
    ];
    let row = [
        pi[4].clone(),
        pi[5].clone(),
        pi[3].clone(),
        pi[2].clone(),
        pi[0].clone(),
        pi[1].clone(),
    ];
    let e = row
        .iter()
        .filter(|x| !x.mant.is_zero())
        .map(|x| x.exp)
        .min()
        .unwrap_or(0);
    row.map(|x| {
        if x.mant.is_zero() {
            BigInt::zero()
        } else {
            x.mant << (x.exp - e) as usize
        }
    })
}

/// Sign of a big integer.
pub fn sign(x: &BigInt) -> Sign {
    if x.is_positive() {
        Sign::Positive
    } else if x.is_negative() {
        Sign::Negative
    } else {
        Sign::Zero
    }
}

/// Exact dot product of the first `d` entries.
pub fn dot(a: &[BigInt], b: &[BigInt], d: usize) -> BigInt {
    let mut s = BigInt::zero();
    for i in 0..d {
        if !a[i].is_zero() && !b[i].is_zero() {
            s += &a[i] * &b[i];
        }
    }
    s
}

/// Whether `a = λ b` for some `λ ≠ 0`, and then whether `λ > 0` (`None`:
/// not proportional, or either vector is zero).
pub fn proportional(a: &[BigInt], b: &[BigInt]) -> Option<bool> {
    if a.len() != b.len() {
        return None;
    }
    let i = a.iter().position(|x| !x.is_zero())?;
    if b[i].is_zero() {
        return None;
    }
    for j in 0..a.len() {
        if a[j].is_zero() != b[j].is_zero() {
            return None;
        }
        if j != i && !a[j].is_zero() && &a[j] * &b[i] != &b[j] * &a[i] {
            return None;
        }
    }
    Some(a[i].is_positive() == b[i].is_positive())
}

/// The generalised cross product of `d − 1` rows of length `d` (`d ≤ 6`): the
/// vector `c` with `h · c = det[rows; h]` for every `h`.
pub fn cross(rows: &[&[BigInt; 6]], d: usize) -> [BigInt; 6] {
    assert!(rows.len() + 1 == d && d <= 6);
    // minors[mask] = determinant of the last |mask| rows on the columns of mask.
    let mut minors: Vec<BigInt> = vec![BigInt::zero(); 1 << d];
    let k = d - 1;
    for c in 0..d {
        minors[1 << c] = rows[k - 1][c].clone();
    }
    for t in 2..=k {
        let r = &rows[k - t];
        for mask in 0usize..(1 << d) {
            if mask.count_ones() as usize != t {
                continue;
            }
            let mut acc = BigInt::zero();
            let mut pos = 0;
            for c in 0..d {
                if mask & (1 << c) == 0 {
                    continue;
                }
                let sub = &minors[mask & !(1 << c)];
                if !r[c].is_zero() && !sub.is_zero() {
                    let term = &r[c] * sub;
                    if pos % 2 == 0 {
                        acc += term;
                    } else {
                        acc -= term;
                    }
                }
                pos += 1;
            }
            minors[mask] = acc;
        }
    }
    let full = (1usize << d) - 1;
    std::array::from_fn(|j| {
        if j >= d {
            return BigInt::zero();
        }
        let m = &minors[full & !(1 << j)];
        // cofactor of (row d−1, column j): (−1)^(d−1+j)
        if (d - 1 + j) % 2 == 0 {
            m.clone()
        } else {
            -m.clone()
        }
    })
}

/// Rank of a set of rows (first `d` entries), by fraction-free elimination.
pub fn rank(rows: &[&[BigInt; 6]], d: usize) -> usize {
    let mut m: Vec<Vec<BigInt>> = rows.iter().map(|r| r[..d].to_vec()).collect();
    let mut rank = 0;
    let mut prev = BigInt::from(1);
    for col in 0..d {
        let Some(p) = (rank..m.len()).find(|&i| !m[i][col].is_zero()) else {
            continue;
        };
        m.swap(rank, p);
        for i in rank + 1..m.len() {
            for j in col + 1..d {
                let v = (&m[rank][col] * &m[i][j] - &m[i][col] * &m[rank][j]) / &prev;
                m[i][j] = v;
            }
            m[i][col] = BigInt::zero();
        }
        prev = m[rank][col].clone();
        rank += 1;
        if rank == m.len() {
            break;
        }
    }
    rank
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proportional_tells_the_sign_of_the_factor() {
        let v = |x: [i64; 6]| x.map(BigInt::from);
        let a = v([0, 3, -6, 0, 9, 1]);
        assert_eq!(proportional(&a, &v([0, 6, -12, 0, 18, 2])), Some(true));
        assert_eq!(proportional(&a, &v([0, -3, 6, 0, -9, -1])), Some(false));
        // a zero in a different place, or a different ratio
        assert_eq!(proportional(&a, &v([1, 3, -6, 0, 9, 1])), None);
        assert_eq!(proportional(&a, &v([0, 3, -6, 0, 9, 2])), None);
        assert_eq!(proportional(&a, &v([0; 6])), None);
        assert_eq!(proportional(&v([0; 6]), &a), None);
    }

    #[test]
    fn decompose_is_exact() {
        for x in [1.0, -3.5, 0.1, 1e-300, 5e-324, f64::MAX, 123456.789] {
            let (m, e) = decompose(x);
            assert_eq!((m as f64) * 2f64.powi(e), x, "{x}");
        }
    }

    #[test]
    fn cross_product_is_orthogonal_to_its_rows() {
        let rows: Vec<[BigInt; 6]> = (0..5)
            .map(|i| std::array::from_fn(|j| BigInt::from(((i * 7 + j * 3) % 11) as i64 - 5)))
            .collect();
        let refs: Vec<&[BigInt; 6]> = rows.iter().collect();
        let c = cross(&refs, 6);
        for r in &rows {
            assert!(dot(r, &c, 6).is_zero());
        }
        assert_eq!(rank(&refs, 6), 5);
    }

    #[test]
    fn plucker_row_matches_f64_for_small_integers() {
        let r = plucker_row([1.0, 2.0, 3.0], [4.0, -1.0, 0.5]);
        // π = (1·−1 − 4·2, 1·0.5 − 4·3, 1 − 4, 2·0.5 − (−1)·3, 3 − 0.5, −1 − 2)
        //   = (−9, −11.5, −3, 4, 2.5, −3); row = (π4, π5, π3, π2, π0, π1), ×2
        let expect = [5, -6, 8, -6, -18, -23];
        for i in 0..6 {
            assert_eq!(r[i], BigInt::from(expect[i]));
        }
    }
}
