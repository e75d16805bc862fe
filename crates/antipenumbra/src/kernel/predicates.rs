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
    if coplanar_by_coordinates([a, b, c, d]) {
        return Sign::Zero;
    }
    let c3 = |p: [f64; 3]| robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    };
    Sign::of(robust::orient3d(c3(a), c3(b), c3(c), c3(d)))
}

/// Whether equal coordinates alone show the four points coplanar: all four
/// share one coordinate (a plane `x_k = const`), or two of the six pairs of
/// points each differ in the same single coordinate, or some pair is equal
/// (two parallel lines, or three collinear points, or at most three
/// distinct points). Equal `f64` coordinates are equal numbers, so this is
/// exact; finite coordinates only. These are the zeros that axis-aligned
/// walls and vertical edges give all the time on non-integer coordinates
/// (on `start.prt`, 96% of the zeros left to the adaptive predicate, whose
/// exact stage is its slowest).
fn coplanar_by_coordinates(p: [[f64; 3]; 4]) -> bool {
    if !p.iter().flatten().all(|x| x.is_finite()) {
        return false;
    }
    if (0..3).any(|k| p[0][k] == p[1][k] && p[1][k] == p[2][k] && p[2][k] == p[3][k]) {
        return true;
    }
    // Per pair: the one coordinate it differs in, 3 when equal, 4 when
    // it differs in more.
    let mut seen = [false; 4];
    for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
        let mut axis = 3;
        for (k, (x, y)) in p[i].iter().zip(&p[j]).enumerate() {
            if x != y {
                axis = if axis == 3 { k } else { 4 };
            }
        }
        match axis {
            3 => return true,
            4 => {}
            k if seen[k] => return true,
            k => seen[k] = true,
        }
    }
    false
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

/// `orient3d(a, b, c, ·)` for one plane through `a, b, c`, tested against
/// many points: the plane's normal and the magnitudes of its products are
/// computed once, so that each point costs one filtered dot product
/// (Shewchuk's first error bound, here with `a` as the pivot), and only the
/// points the filter leaves open (exact zeros, near-zeros) go to
/// [`orient3d`]. The sign is always the exact one.
#[derive(Debug, Clone, Copy)]
pub struct Orient3dPlane {
    pts: [[f64; 3]; 3],
    /// `(c − a) × (b − a)`, rounded: `orient3d(a, b, c, w) = n · (w − a)`.
    n: [f64; 3],
    /// `|(c − a)_j (b − a)_k| + |(c − a)_k (b − a)_j|` for each component.
    m: [f64; 3],
}

/// The filter's relative bound: the rounding error of `n · (w − a)`
/// evaluated as [`Orient3dPlane`] does is below `(7 + 56u)u` times the
/// permanent `Σ |w − a|_i m_i` (`u = 2⁻⁵³`; Shewchuk 1997, `o3derrboundA`,
/// the same Laplace expansion along another row); `2⁻⁴⁹ = 16u` leaves
/// room.
const ORIENT_PLANE_BOUND: f64 = 1.0 / (1u64 << 49) as f64;

/// Absolute slack for underflow: each of the few products may lose up to
/// `2⁻¹⁰⁷⁵` when it underflows, and a lost product in `n` is multiplied by
/// `|w − a|_i`.
const ORIENT_PLANE_TINY: f64 = 1e-300;

impl Orient3dPlane {
    /// The plane through `a, b, c` (any three points; collinear ones give
    /// the zero sign everywhere, as [`orient3d`] does).
    pub fn new(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Orient3dPlane {
        let ba: [f64; 3] = std::array::from_fn(|k| b[k] - a[k]);
        let ca: [f64; 3] = std::array::from_fn(|k| c[k] - a[k]);
        let n = std::array::from_fn(|i| {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            ca[j] * ba[k] - ca[k] * ba[j]
        });
        let m = std::array::from_fn(|i| {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            (ca[j] * ba[k]).abs() + (ca[k] * ba[j]).abs()
        });
        Orient3dPlane {
            pts: [a, b, c],
            n,
            m,
        }
    }

    /// The sign of `orient3d(a, b, c, w)` when the filter decides it;
    /// `None` otherwise (never a wrong sign; NaN and overflow decline).
    #[inline]
    pub fn filtered(&self, w: [f64; 3]) -> Option<Sign> {
        let a = self.pts[0];
        let wa: [f64; 3] = std::array::from_fn(|k| w[k] - a[k]);
        let det = self.n[0] * wa[0] + self.n[1] * wa[1] + self.n[2] * wa[2];
        let perm = self.m[0] * wa[0].abs() + self.m[1] * wa[1].abs() + self.m[2] * wa[2].abs();
        let slack = (wa[0].abs() + wa[1].abs() + wa[2].abs() + 1.0) * ORIENT_PLANE_TINY;
        super::filter::beyond(det, perm * ORIENT_PLANE_BOUND + slack)
    }

    /// The exact sign of `orient3d(a, b, c, w)`.
    #[inline]
    pub fn sign(&self, w: [f64; 3]) -> Sign {
        self.filtered(w).unwrap_or_else(|| {
            let [a, b, c] = self.pts;
            orient3d(a, b, c, w)
        })
    }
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

    /// The plane filter never contradicts [`orient3d`], on random points,
    /// on points exactly in the plane (sums of dyadic steps along two edge
    /// vectors), just off it by one unit in the last place, and on tiny,
    /// huge and non-finite coordinates; and it decides nearly all random
    /// points at ordinary scales.
    #[test]
    fn plane_filter_agrees_with_orient3d() {
        let mut rng = SplitMix64::new(23);
        let mut unit = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        let (mut decided, mut zeros, mut plain) = (0usize, 0usize, 0usize);
        for round in 0..40_000 {
            let scale = [1.0, 1e-3, 4096.0, 1e-150, 1e150][round % 5];
            let mut p = || -> [f64; 3] { std::array::from_fn(|_| unit() * scale) };
            let (a, b, c) = (p(), p(), p());
            let plane = Orient3dPlane::new(a, b, c);
            let mut w = p();
            let ordinary = round % 3 != 0 && round % 5 < 3;
            if round % 3 == 0 {
                // In the plane: `a + s (b − a) + t (c − a)` with dyadic
                // `s`, `t`, when every operation happens to be exact.
                let (s, t) = ((round % 7) as f64 / 4.0, (round % 5) as f64 / 8.0);
                w = std::array::from_fn(|k| a[k] + s * (b[k] - a[k]) + t * (c[k] - a[k]));
                if round % 2 == 0 {
                    w[round % 3] = f64::from_bits(w[round % 3].to_bits() + 1);
                }
            }
            let exact = orient3d(a, b, c, w);
            plain += usize::from(ordinary);
            zeros += usize::from(exact == Sign::Zero);
            if let Some(s) = plane.filtered(w) {
                decided += usize::from(ordinary);
                assert_eq!(s, exact, "{a:?} {b:?} {c:?} {w:?}");
            }
            assert_eq!(plane.sign(w), exact);
        }
        assert!(zeros > 100, "in-plane cases tried: {zeros}");
        assert!(decided * 100 > plain * 99, "decided {decided} of {plain}");
        let o = [0.0, 0.0, 0.0];
        let plane = Orient3dPlane::new(o, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert_eq!(plane.filtered([0.0, 0.0, f64::NAN]), None);
        assert_eq!(plane.filtered([0.0, 0.0, f64::INFINITY]), None);
        let big = Orient3dPlane::new(o, [1e300, 0.0, 0.0], [0.0, 1e300, 0.0]);
        assert_eq!(big.filtered([0.0, 0.0, 1e300]), None);
    }

    /// The coordinate test finds only true zeros, and finds the structured
    /// ones: points drawn from a few non-integer values per axis (so that
    /// coordinates repeat), checked against the adaptive predicate.
    #[test]
    fn coordinate_zeros_are_true_zeros() {
        let mut rng = SplitMix64::new(29);
        let vals = [-3.7, -0.1, 0.3, 1.9, 2.25, 1e-7, 5e3 + 0.5];
        let (mut found, mut zeros) = (0, 0);
        for _ in 0..200_000 {
            let mut p = || -> [f64; 3] {
                std::array::from_fn(|_| vals[(rng.next_u64() % vals.len() as u64) as usize])
            };
            let pts = [p(), p(), p(), p()];
            let exact = adaptive(pts[0], pts[1], pts[2], pts[3]);
            zeros += usize::from(exact == Sign::Zero);
            if coplanar_by_coordinates(pts) {
                found += 1;
                assert_eq!(exact, Sign::Zero, "{pts:?}");
            }
            assert_eq!(orient3d(pts[0], pts[1], pts[2], pts[3]), exact);
        }
        assert!(found * 10 > zeros * 9, "{found} of {zeros} zeros found");
        let o = [0.5, 0.5, 0.5];
        let nan = [f64::NAN, 0.5, 0.5];
        // An equal pair would do, but a NaN coordinate declines.
        assert!(!coplanar_by_coordinates([o, o, nan, [1.5, 0.5, 0.5]]));
        assert!(!coplanar_by_coordinates([
            nan,
            nan,
            [1.5, 2.5, 0.5],
            [0.5, 1.5, 3.5]
        ]));
        assert!(!coplanar_by_coordinates([
            [f64::INFINITY, 0.5, 0.5],
            [f64::INFINITY, 0.5, 0.5],
            [1.5, 2.5, 0.5],
            [0.5, 1.5, 3.5]
        ]));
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
