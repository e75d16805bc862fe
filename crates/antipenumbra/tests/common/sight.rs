//! An independent exact check of sight lines through portal sequences, for
//! the PVS and region tests: `orient3d` for the sides, big-integer fractions
//! for the crossing parameters.

use antipenumbra::cells::Model;
use antipenumbra::kernel::exact::decompose;
use antipenumbra::kernel::predicates::{orient3d, Sign};
use num_bigint::BigInt;
use num_traits::{Signed, Zero};

/// Exact integers for `f64` values: all scaled by one power of two.
pub fn ints(xs: &[f64]) -> Vec<BigInt> {
    let parts: Vec<(i64, i32)> = xs.iter().map(|&x| decompose(x)).collect();
    let e = parts
        .iter()
        .filter(|p| p.0 != 0)
        .map(|p| p.1)
        .min()
        .unwrap_or(0);
    parts
        .iter()
        .map(|&(m, x)| {
            if m == 0 {
                BigInt::zero()
            } else {
                BigInt::from(m) << (x - e) as usize
            }
        })
        .collect()
}

/// A line parameter `num / den`, `den > 0`.
pub type Frac = (BigInt, BigInt);

pub fn le(a: &Frac, b: &Frac) -> bool {
    &a.0 * &b.1 <= &b.0 * &a.1
}

/// The parameters `t` (`a + t (b − a)`) at which the line `a → b` crosses
/// the portals of `seq` (convex windings), checking that it crosses each
/// plane at a point of the closed polygon, in order. Exact.
pub fn crossings(m: &Model, seq: &[usize], line: [[f64; 3]; 2]) -> Result<Vec<Frac>, String> {
    crossings_in(m, seq, line, false)
}

/// [`crossings`], with `open`: at a point of each portal's *relative
/// interior* (strictly inside every edge), strictly in order.
pub fn crossings_in(
    m: &Model,
    seq: &[usize],
    line: [[f64; 3]; 2],
    open: bool,
) -> Result<Vec<Frac>, String> {
    let [a, b] = line;
    let mut out: Vec<Frac> = Vec::new();
    for &q in seq {
        let poly = &m.portals[q].polygon;
        let k = poly.len();
        let sides: Vec<Sign> = (0..k)
            .map(|i| orient3d(a, b, poly[i], poly[(i + 1) % k]))
            .collect();
        let pos = sides.contains(&Sign::Positive);
        let neg = sides.contains(&Sign::Negative);
        if pos && neg {
            return Err(format!("misses portal {q}"));
        }
        if !pos && !neg {
            return Err(format!("lies in the plane of portal {q}"));
        }
        if open && sides.contains(&Sign::Zero) {
            return Err(format!("meets the boundary of portal {q}"));
        }
        let mut all: Vec<f64> = Vec::new();
        for p in [a, b, poly[0], poly[1], poly[2]] {
            all.extend_from_slice(&p);
        }
        let v = ints(&all);
        let pt = |i: usize| -> [BigInt; 3] {
            [v[3 * i].clone(), v[3 * i + 1].clone(), v[3 * i + 2].clone()]
        };
        let (ai, bi, p0, p1, p2) = (pt(0), pt(1), pt(2), pt(3), pt(4));
        let sub = |x: &[BigInt; 3], y: &[BigInt; 3]| -> [BigInt; 3] {
            [&x[0] - &y[0], &x[1] - &y[1], &x[2] - &y[2]]
        };
        let (e1, e2) = (sub(&p1, &p0), sub(&p2, &p0));
        let n = [
            &e1[1] * &e2[2] - &e1[2] * &e2[1],
            &e1[2] * &e2[0] - &e1[0] * &e2[2],
            &e1[0] * &e2[1] - &e1[1] * &e2[0],
        ];
        let dot = |x: &[BigInt; 3]| &n[0] * &x[0] + &n[1] * &x[1] + &n[2] * &x[2];
        let mut num = dot(&sub(&p0, &ai));
        let mut den = dot(&sub(&bi, &ai));
        if den.is_zero() {
            return Err(format!("parallel to portal {q}"));
        }
        if den.is_negative() {
            num = -num;
            den = -den;
        }
        let t = (num, den);
        if let Some(prev) = out.last() {
            if !le(prev, &t) {
                return Err(format!("reaches portal {q} before the previous one"));
            }
            if open && le(&t, prev) {
                return Err(format!(
                    "reaches portal {q} where it meets the previous one"
                ));
            }
        }
        out.push(t);
    }
    Ok(out)
}
