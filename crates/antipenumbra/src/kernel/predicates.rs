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
    let c3 = |p: [f64; 3]| robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    };
    Sign::of(robust::orient3d(c3(a), c3(b), c3(c), c3(d)))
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
