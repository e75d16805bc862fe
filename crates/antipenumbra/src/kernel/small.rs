//! The exact fast path in fixed-width integers.
//!
//! Architectural input (small integers and binary fractions, axis-aligned
//! polygons) sends many signs to the exact fallback, because they are exactly
//! zero. Its scaled integers are small, so the same exact computations as in
//! [`super::exact`] fit in `i128` with every operation checked; the sums of
//! products whose terms reach beyond `i128` are accumulated exactly in 256
//! bits ([`Wide`]). Every function returns `None` on overflow and the caller
//! falls back to the big integers; where both give an answer they agree (the
//! rows are the very same integers, see the property tests).

use super::exact::decompose;
use super::predicates::Sign;

/// `mant · 2^exp`, checked.
#[derive(Clone, Copy)]
struct Dyadic {
    mant: i128,
    exp: i32,
}

impl Dyadic {
    fn of(x: f64) -> Dyadic {
        let (m, e) = decompose(x);
        Dyadic {
            mant: m as i128,
            exp: e,
        }
    }
    fn mul(self, o: Dyadic) -> Option<Dyadic> {
        Some(Dyadic {
            mant: self.mant.checked_mul(o.mant)?,
            exp: self.exp.checked_add(o.exp)?,
        })
    }
    fn sub(self, o: Dyadic) -> Option<Dyadic> {
        let e = self.exp.min(o.exp);
        let a = shl(self.mant, self.exp - e)?;
        let b = shl(o.mant, o.exp - e)?;
        Some(Dyadic {
            mant: a.checked_sub(b)?,
            exp: e,
        })
    }
}

/// `x · 2^s`, checked.
fn shl(x: i128, s: i32) -> Option<i128> {
    if x == 0 {
        return Some(0);
    }
    if !(0..127).contains(&s) || x.unsigned_abs().leading_zeros() as i32 <= s + 1 {
        return None;
    }
    Some(x << s)
}

/// The exact Plücker hyperplane row of [`super::exact::plucker_row`], the same
/// integers, when each has magnitude below `2⁶²`.
pub fn plucker_row(a: [f64; 3], b: [f64; 3]) -> Option<[i128; 6]> {
    let p = a.map(Dyadic::of);
    let q = b.map(Dyadic::of);
    let pd = |i: usize, j: usize| -> Option<Dyadic> { p[i].mul(q[j])?.sub(q[i].mul(p[j])?) };
    let pi = [
        pd(0, 1)?,
        pd(0, 2)?,
        p[0].sub(q[0])?,
        pd(1, 2)?,
        p[2].sub(q[2])?,
        q[1].sub(p[1])?,
    ];
    let row = [pi[4], pi[5], pi[3], pi[2], pi[0], pi[1]];
    let e = row
        .iter()
        .filter(|x| x.mant != 0)
        .map(|x| x.exp)
        .min()
        .unwrap_or(0);
    let mut out = [0i128; 6];
    for (o, x) in out.iter_mut().zip(&row) {
        *o = shl(x.mant, x.exp - e)?;
        if o.unsigned_abs() >= 1 << 62 {
            return None;
        }
    }
    Some(out)
}

/// The generalised cross product of `d − 1` rows (as [`super::exact::cross`]).
pub fn cross(rows: &[&[i128; 6]], d: usize) -> Option<[i128; 6]> {
    assert!(rows.len() + 1 == d && d <= 6);
    let mut minors = [0i128; 64];
    let k = d - 1;
    // A minor's sub-minors have smaller masks: one pass in increasing order.
    for mask in 1usize..(1 << d) {
        let t = mask.count_ones() as usize;
        if t > k {
            continue;
        }
        let r = rows[k - t];
        if t == 1 {
            minors[mask] = r[mask.trailing_zeros() as usize];
            continue;
        }
        let mut acc: i128 = 0;
        let mut pos = 0;
        let mut bits = mask;
        while bits != 0 {
            let c = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let sub = minors[mask & !(1 << c)];
            if r[c] != 0 && sub != 0 {
                let term = r[c].checked_mul(sub)?;
                acc = if pos % 2 == 0 {
                    acc.checked_add(term)?
                } else {
                    acc.checked_sub(term)?
                };
            }
            pos += 1;
        }
        minors[mask] = acc;
    }
    let full = (1usize << d) - 1;
    let mut out = [0i128; 6];
    for (j, o) in out.iter_mut().enumerate().take(d) {
        let m = minors[full & !(1 << j)];
        *o = if (d - 1 + j) % 2 == 0 {
            m
        } else {
            m.checked_neg()?
        };
    }
    Some(out)
}

/// Rank of rows (first `d` entries) by fraction-free elimination, checked.
pub fn rank(rows: &[&[i128; 6]], d: usize) -> Option<usize> {
    let mut m: Vec<[i128; 6]> = rows.iter().map(|r| **r).collect();
    let mut rank = 0;
    let mut prev: i128 = 1;
    for col in 0..d {
        let Some(p) = (rank..m.len()).find(|&i| m[i][col] != 0) else {
            continue;
        };
        m.swap(rank, p);
        for i in rank + 1..m.len() {
            for j in col + 1..d {
                let v = m[rank][col]
                    .checked_mul(m[i][j])?
                    .checked_sub(m[i][col].checked_mul(m[rank][j])?)?;
                m[i][j] = v / prev; // exact (Bareiss)
            }
            m[i][col] = 0;
        }
        prev = m[rank][col];
        rank += 1;
        if rank == m.len() {
            break;
        }
    }
    Some(rank)
}

/// An exact signed 256-bit integer in two's complement, for sums of a few
/// products of `i128`s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Wide {
    hi: u128,
    lo: u128,
}

/// Operands of [`Wide::mul`] must stay below this magnitude, so that sums of up
/// to eight products fit.
pub const WIDE_LIMIT: u128 = 1 << 124;

impl Wide {
    /// The exact product, for `|a|, |b| < 2^124` (`None` otherwise).
    pub fn mul(a: i128, b: i128) -> Option<Wide> {
        let (ua, ub) = (a.unsigned_abs(), b.unsigned_abs());
        if ua >= WIDE_LIMIT || ub >= WIDE_LIMIT {
            return None;
        }
        const M: u128 = u64::MAX as u128;
        let (a1, a0) = (ua >> 64, ua & M);
        let (b1, b0) = (ub >> 64, ub & M);
        let p00 = a0 * b0;
        let p01 = a0 * b1;
        let p10 = a1 * b0;
        let p11 = a1 * b1;
        let mid = (p00 >> 64) + (p01 & M) + (p10 & M);
        let lo = (p00 & M) | (mid << 64);
        let hi = p11 + (p01 >> 64) + (p10 >> 64) + (mid >> 64);
        let w = Wide { hi, lo };
        Some(if (a < 0) != (b < 0) { w.neg() } else { w })
    }

    fn neg(self) -> Wide {
        let lo = (!self.lo).wrapping_add(1);
        let hi = (!self.hi).wrapping_add(u128::from(lo == 0));
        Wide { hi, lo }
    }

    /// The sum (exact while the true value stays within 255 bits).
    pub fn plus(self, o: Wide) -> Wide {
        let (lo, carry) = self.lo.overflowing_add(o.lo);
        let hi = self.hi.wrapping_add(o.hi).wrapping_add(u128::from(carry));
        Wide { hi, lo }
    }

    /// The difference.
    pub fn minus(self, o: Wide) -> Wide {
        self.plus(o.neg())
    }

    /// Its sign.
    pub fn sign(self) -> Sign {
        if (self.hi as i128) < 0 {
            Sign::Negative
        } else if self.hi == 0 && self.lo == 0 {
            Sign::Zero
        } else {
            Sign::Positive
        }
    }
}

/// Exact sign of `Σ a_i b_i` over the first `d` entries.
pub fn dot_sign(a: &[i128; 6], b: &[i128; 6], d: usize) -> Option<Sign> {
    let mut s = Wide::default();
    for i in 0..d {
        if a[i] != 0 && b[i] != 0 {
            s = s.plus(Wide::mul(a[i], b[i])?);
        }
    }
    Some(s.sign())
}

/// Exact `x ⊙ y` (the side product `x0 y4 + x1 y5 + x2 y3 + x3 y2 + x4 y0 +
/// x5 y1`) when every term fits in an `i128`, else `None`.
pub fn side(x: &[i128; 6], y: &[i128; 6]) -> Option<i128> {
    const P: [usize; 6] = [4, 5, 3, 2, 0, 1];
    let mut s: i128 = 0;
    for i in 0..6 {
        s = s.checked_add(x[i].checked_mul(y[P[i]])?)?;
    }
    Some(s)
}

/// Exact sign of the side product `x ⊙ y`.
pub fn side_sign(x: &[i128; 6], y: &[i128; 6]) -> Option<Sign> {
    const P: [usize; 6] = [4, 5, 3, 2, 0, 1];
    let mut s = Wide::default();
    for i in 0..6 {
        if x[i] != 0 && y[P[i]] != 0 {
            s = s.plus(Wide::mul(x[i], y[P[i]])?);
        }
    }
    Some(s.sign())
}

/// Exact sign of `(u⊙w)² − (u⊙u)(w⊙w)`.
pub fn disc_sign(u: &[i128; 6], w: &[i128; 6]) -> Option<Sign> {
    let b = side(u, w)?;
    let a = side(u, u)?;
    let c = side(w, w)?;
    Some(Wide::mul(b, b)?.minus(Wide::mul(a, c)?).sign())
}

#[cfg(test)]
mod tests {
    use super::super::exact;
    use super::*;
    use num_bigint::BigInt;
    use proptest::prelude::*;

    fn big(x: &[i128; 6]) -> [BigInt; 6] {
        x.map(BigInt::from)
    }

    fn wide_to_big(w: Wide) -> BigInt {
        let u = (BigInt::from(w.hi) << 128) + BigInt::from(w.lo);
        if (w.hi as i128) < 0 {
            u - (BigInt::from(1) << 256)
        } else {
            u
        }
    }

    /// Coordinates of a few bits: small integers and binary fractions.
    fn coord() -> impl Strategy<Value = f64> {
        (-64i32..=64, 0u32..6, any::<bool>()).prop_map(|(m, s, neg)| {
            let x = m as f64 / f64::from(1u32 << s);
            if neg {
                -x
            } else {
                x
            }
        })
    }

    fn point() -> impl Strategy<Value = [f64; 3]> {
        [coord(), coord(), coord()]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        #[test]
        fn rows_equal_the_big_integer_rows(a in point(), b in point()) {
            let s = plucker_row(a, b).expect("small coordinates give small rows");
            prop_assert_eq!(big(&s), exact::plucker_row(a, b));
        }

        #[test]
        fn cross_dot_and_rank_agree_with_big_integers(
            pts in proptest::collection::vec((point(), point()), 6),
            d in 5usize..=6,
        ) {
            let rows: Vec<[i128; 6]> = pts
                .iter()
                .map(|&(a, b)| plucker_row(a, b).unwrap())
                .collect();
            let brows: Vec<[BigInt; 6]> = rows.iter().map(big).collect();
            let r: Vec<&[i128; 6]> = rows[..d - 1].iter().collect();
            let br: Vec<&[BigInt; 6]> = brows[..d - 1].iter().collect();
            let c = cross(&r, d).expect("fits");
            let bc = exact::cross(&br, d);
            prop_assert_eq!(big(&c), bc.clone());
            for (h, bh) in rows.iter().zip(&brows) {
                let bs = exact::sign(&exact::dot(bh, &bc, d));
                prop_assert_eq!(dot_sign(h, &c, d), Some(bs));
            }
            let all: Vec<&[i128; 6]> = rows.iter().collect();
            let ball: Vec<&[BigInt; 6]> = brows.iter().collect();
            // (elimination may overflow where the cross product does not)
            if let Some(k) = rank(&all, d) {
                prop_assert_eq!(k, exact::rank(&ball, d));
            }
            if let Some(k) = rank(&r, d) {
                prop_assert_eq!(k, exact::rank(&br, d));
            }
            // quadric forms of two cross products
            let r2: Vec<&[i128; 6]> = rows[1..d].iter().collect();
            let br2: Vec<&[BigInt; 6]> = brows[1..d].iter().collect();
            let c2 = cross(&r2, d).unwrap();
            let bc2 = exact::cross(&br2, d);
            let (u, w) = (c, c2); // (d = 5 leaves the last entry 0)
            let side_big = |x: &[BigInt; 6], y: &[BigInt; 6]| {
                &x[0] * &y[4] + &x[1] * &y[5] + &x[2] * &y[3] + &x[3] * &y[2]
                    + &x[4] * &y[0] + &x[5] * &y[1]
            };
            if let Some(s) = side_sign(&u, &w) {
                prop_assert_eq!(s, exact::sign(&side_big(&bc, &bc2)));
            }
            if let Some(s) = disc_sign(&u, &w) {
                let b = side_big(&bc, &bc2);
                let want = &b * &b - side_big(&bc, &bc) * side_big(&bc2, &bc2);
                prop_assert_eq!(s, exact::sign(&want));
            }
        }

        #[test]
        fn wide_products_are_exact(a in any::<i128>(), b in any::<i128>(), c in any::<i128>(), e in any::<i128>()) {
            let lim = (WIDE_LIMIT - 1) as i128;
            let (a, b, c, e) = (a % lim, b % lim, c % lim, e % lim);
            let w = Wide::mul(a, b).unwrap().minus(Wide::mul(c, e).unwrap());
            let want = BigInt::from(a) * BigInt::from(b) - BigInt::from(c) * BigInt::from(e);
            prop_assert_eq!(wide_to_big(w), want.clone());
            prop_assert_eq!(w.sign(), exact::sign(&want));
        }
    }

    #[test]
    fn rank_of_integer_rows_fits() {
        // edges of axis-aligned unit doorways: rank 3 per plane, 5 in all
        let door = |x: f64, y0: f64| {
            [
                [x, y0, 0.0],
                [x, y0 + 1.0, 0.0],
                [x, y0 + 1.0, 2.0],
                [x, y0, 2.0],
            ]
        };
        let mut rows = Vec::new();
        for (x, y0) in [(0.0, 0.0), (1.0, 0.5), (2.0, 0.0)] {
            let p = door(x, y0);
            for i in 0..4 {
                rows.push(plucker_row(p[i], p[(i + 1) % 4]).unwrap());
            }
        }
        let r: Vec<&[i128; 6]> = rows.iter().collect();
        let br: Vec<[BigInt; 6]> = rows.iter().map(big).collect();
        let brr: Vec<&[BigInt; 6]> = br.iter().collect();
        assert_eq!(rank(&r[..4], 6), Some(3));
        assert_eq!(rank(&r, 6), Some(exact::rank(&brr, 6)));
        assert_eq!(rank(&r, 6), Some(5));
    }

    #[test]
    fn large_inputs_decline() {
        // 53-bit mantissas at different exponents: moments overflow 2^62
        assert!(plucker_row([0.1, 0.2, 0.3], [0.7, 1e10, -3.3]).is_none());
        assert!(Wide::mul(1 << 125, 3).is_none());
        let big_row = [i128::MAX / 2; 6];
        assert!(cross(&[&big_row, &big_row, &big_row, &big_row, &big_row], 6).is_none());
    }
}
