//! Exact predicates on `f64` input.

/// The sign of a quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sign {
    /// Below zero.
    Negative = -1,
    /// Exactly zero.
    Zero = 0,
    /// Above zero.
    Positive = 1,
}

impl Sign {
    /// The sign of an `f64` (exact for the value as given).
    pub fn of(x: f64) -> Sign {
        if x > 0.0 {
            Sign::Positive
        } else if x < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }
}

/// The exact sign of `orient3d(a, b, c, d) = det[a−d; b−d; c−d]`: positive when
/// `d` lies below the plane through `a, b, c` seen counter-clockwise from above.
pub fn orient3d(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Sign {
    if let Some(s) = orient3d_integers(a, b, c, d) {
        return s;
    }
    let c3 = |p: [f64; 3]| robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    };
    Sign::of(robust::orient3d(c3(a), c3(b), c3(c), c3(d)))
}

/// Below this magnitude an integer `f64` coordinate takes the `i128` path
/// of [`orient3d`]: differences stay below `2^41`, the 2×2 minors below
/// `2^83`, each of the three products below `2^124` and their sum below
/// `2^126`, so nothing overflows.
const SMALL_INTEGER: f64 = (1u64 << 40) as f64;

/// [`orient3d`] in `i128` when every coordinate is an integer of magnitude
/// below [`SMALL_INTEGER`] (generated buildings, many portal files): exact,
/// and much cheaper than the adaptive path on the exact zeros that
/// axis-aligned input produces all the time. `None` otherwise.
fn orient3d_integers(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Option<Sign> {
    let int = |p: [f64; 3]| -> Option<[i64; 3]> {
        let mut out = [0i64; 3];
        for k in 0..3 {
            let x = p[k];
            // NaN and infinities fail the first test; `as` is exact on
            // such integers.
            if x.is_nan() || x.abs() >= SMALL_INTEGER || x != (x as i64) as f64 {
                return None;
            }
            out[k] = x as i64;
        }
        Some(out)
    };
    let (a, b, c, d) = (int(a)?, int(b)?, int(c)?, int(d)?);
    let diff =
        |p: [i64; 3]| -> [i128; 3] { std::array::from_fn(|k| i128::from(p[k]) - i128::from(d[k])) };
    let (ad, bd, cd) = (diff(a), diff(b), diff(c));
    let det = ad[0] * (bd[1] * cd[2] - bd[2] * cd[1])
        + bd[0] * (cd[1] * ad[2] - cd[2] * ad[1])
        + cd[0] * (ad[1] * bd[2] - ad[2] * bd[1]);
    Some(match det.cmp(&0) {
        std::cmp::Ordering::Greater => Sign::Positive,
        std::cmp::Ordering::Less => Sign::Negative,
        std::cmp::Ordering::Equal => Sign::Zero,
    })
}

/// The exact sign of `side(p→q, a→b)` for directed lines through `f64` points.
/// Equals the sign of `orient3d(p, q, a, b)`.
pub fn side_sign(p: [f64; 3], q: [f64; 3], a: [f64; 3], b: [f64; 3]) -> Sign {
    orient3d(p, q, a, b)
}

/// The exact sign of `orient2d(a, b, c)` (positive for a counter-clockwise turn).
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Sign {
    let c2 = |p: [f64; 2]| robust::Coord { x: p[0], y: p[1] };
    Sign::of(robust::orient2d(c2(a), c2(b), c2(c)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::SplitMix64;

    fn adaptive(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Sign {
        let c3 = |p: [f64; 3]| robust::Coord3D {
            x: p[0],
            y: p[1],
            z: p[2],
        };
        Sign::of(robust::orient3d(c3(a), c3(b), c3(c), c3(d)))
    }

    /// The `i128` path agrees with Shewchuk's adaptive predicate on small
    /// grids (mostly exact zeros and near-zeros), on coordinates just below
    /// the limit, and declines everything else.
    #[test]
    fn integer_orient3d_agrees_with_the_adaptive_predicate() {
        let mut rng = SplitMix64::new(17);
        let mut zeros = 0;
        for (span, count) in [
            (4i64, 20_000),
            (1 << 20, 20_000),
            ((1i64 << 40) - 1, 20_000),
        ] {
            for _ in 0..count {
                let mut p = || -> [f64; 3] {
                    std::array::from_fn(|_| {
                        let r = (rng.next_u64() % (2 * span as u64 + 1)) as i64 - span;
                        r as f64
                    })
                };
                let (a, b, c, mut d) = (p(), p(), p(), p());
                if span > 4 && rng.next_u64() % 2 == 0 {
                    // A fourth point on the line through two others (coplanar).
                    let t = (rng.next_u64() % 3) as f64;
                    d = std::array::from_fn(|k| a[k] + t * (b[k] - a[k]));
                    if !d.iter().all(|x| x.abs() < SMALL_INTEGER) {
                        continue;
                    }
                }
                let fast = orient3d_integers(a, b, c, d).expect("small integers");
                assert_eq!(fast, adaptive(a, b, c, d), "{a:?} {b:?} {c:?} {d:?}");
                zeros += usize::from(fast == Sign::Zero);
            }
        }
        assert!(zeros > 1_000, "degenerate cases tried: {zeros}");
        let o = [0.0, 0.0, 0.0];
        let (x, y) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        for bad in [
            [0.5, 0.0, 1.0],
            [SMALL_INTEGER, 0.0, 1.0],
            [f64::NAN, 0.0, 1.0],
            [f64::INFINITY, 0.0, 1.0],
            [-SMALL_INTEGER, 0.0, 1.0],
        ] {
            assert_eq!(orient3d_integers(o, x, y, bad), None, "{bad:?}");
        }
        assert_eq!(
            orient3d(o, x, y, [0.5, 0.25, -1.0]),
            adaptive(o, x, y, [0.5, 0.25, -1.0])
        );
    }
}
