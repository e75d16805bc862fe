//! Exact illumination: the irradiance at a point from the uniform diffuse
//! polygonal light seen through the holes (paper, section 8).
//!
//! # Model
//!
//! The light (polygon 0) is a Lambertian emitter of uniform radiance `L`
//! (W·m⁻²·sr⁻¹) on its forward side, the side the holes are on. A receiver
//! point `x` with unit normal `n` gets the irradiance
//!
//! ```text
//! E(x, n) = L ∫_V  cos θ_x · cos θ_y / |y − x|²  dA(y)
//! ```
//!
//! over the part `V` of the light that `x` sees through the holes and that lies
//! in front of the receiver (`n · (y − x) ≥ 0`); `θ_x` is the angle between `n`
//! and `y − x`, `θ_y` the angle between the light's normal and `x − y`. The
//! visible part is the exact convex polygon of [`view_from`], and for a
//! polygon the integral has Lambert's closed form (the contour integral of the
//! vector irradiance):
//!
//! ```text
//! E = L/2 · Σ_i  Θ_i · (n · Γ_i),   r_i = v_i − x,
//! Θ_i = ∠(r_i, r_{i+1}) ∈ [0, π],   Γ_i = (r_i × r_{i+1}) / |r_i × r_{i+1}|,
//! ```
//!
//! summed over the sides `v_i → v_{i+1}` of the polygon (cyclically).
//!
//! # Conventions and signs
//!
//! * **Winding.** The formula needs the vertices in the order in which the
//!   polygon runs *counter-clockwise seen from the light's side, looking
//!   towards `x`*: `det(r_i, r_{i+1}, d) > 0` for every direction `d` from `x`
//!   into the polygon. Then every `Γ_i` leans towards the polygon, and
//!   `Σ Θ_i Γ_i` is the vector irradiance (per unit radiance, times two),
//!   pointing from `x` towards the light. [`View::visible`] is in exactly this
//!   order (the light's oriented order, see [`crate::view`]); so are the light's
//!   [`Scene::oriented_vertices`] for a point beyond the last hole.
//!   [`polygon_irradiance`] takes any polygon in that order.
//! * **Receiver side.** `n` is the receiving side's normal. The part of the
//!   polygon behind the receiver (`n · (y − x) < 0`) sends it nothing: it is
//!   clipped away (Sutherland–Hodgman, in `f64`) before the sum, so a receiver
//!   facing away from the light gets `0` and a tilted one only the part above
//!   its horizon. Without clipping the formula would subtract that part.
//! * **Θ_i** is computed as `atan2(|r_i × r_{i+1}|, r_i · r_{i+1})`, which is
//!   accurate for tiny and for nearly opposite angles. A side whose ends
//!   coincide (or are collinear with `x`) contributes nothing.
//! * **Degenerate views.** A grazing view (a visible segment or point,
//!   [`View::fraction`] `0`) has zero area and gives exactly `0`, as does the
//!   umbra. So `E = 0` exactly in the umbra, and `E` is continuous across the
//!   penumbral boundary (the visible polygon shrinks to a segment or a point
//!   there) and across every internal swath (the polygon's corners move
//!   continuously; only the formula's terms change).
//! * In the antiumbra the visible polygon *is* the light (same vertices, same
//!   order), so [`irradiance`] equals [`unoccluded_irradiance`] bit for bit.
//!
//! # Exactness
//!
//! Which part of the light is seen — umbra, antipenumbra, antiumbra, the
//! combinatorial visible polygon — is decided exactly by [`view_from`]. The
//! irradiance itself is a transcendental construction, evaluated in `f64` from
//! the rounded corners; its relative error is a small multiple of the corners'
//! rounding (the tests compare it with fine numerical quadrature at `1e-9`).
//!
//! ```
//! use antipenumbra::illumination::{irradiance, unoccluded_irradiance};
//! use antipenumbra::Scene;
//! let scene = Scene::from_polygons(vec![
//!     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
//!     vec![[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0]],
//! ])
//! .unwrap();
//! // A receiver facing the light, straight above it, sees all of it...
//! let down = [0.0, 0.0, -1.0];
//! let e = irradiance(&scene, [0.5, 0.5, 2.0], down, 1.0).unwrap();
//! assert_eq!(e.value, unoccluded_irradiance(&scene, [0.5, 0.5, 2.0], down, 1.0).unwrap());
//! // ...and far to the side, nothing.
//! assert_eq!(irradiance(&scene, [5.0, 0.5, 2.0], down, 1.0).unwrap().value, 0.0);
//! ```

use crate::kernel::predicates::Sign;
use crate::scene::Scene;
use crate::vec3::{cross, dot, norm, sub};
use crate::view::{view_from, View, ViewError};

/// The irradiance at a point, with the view it was computed from.
#[derive(Debug, Clone, PartialEq)]
pub struct Irradiance {
    /// Irradiance `E` (radiance times the unit-radiance integral; `0` in the
    /// umbra and for grazing views).
    pub value: f64,
    /// What the point sees of the light (exact region and aspect).
    pub view: View,
}

/// Why an irradiance cannot be computed.
#[derive(Debug, Clone, PartialEq)]
pub enum IlluminationError {
    /// The point has no view (not beyond the last hole, not finite, or out of
    /// range).
    View(ViewError),
    /// The receiver normal is zero or not finite.
    BadNormal,
    /// The radiance is negative or not finite.
    BadRadiance,
    /// The point is not strictly in front of the light's plane.
    NotInFrontOfLight,
}

impl std::fmt::Display for IlluminationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            IlluminationError::View(e) => e.fmt(f),
            IlluminationError::BadNormal => {
                f.write_str("the receiver normal must be a finite nonzero vector")
            }
            IlluminationError::BadRadiance => {
                f.write_str("the radiance must be a finite number >= 0")
            }
            IlluminationError::NotInFrontOfLight => {
                f.write_str("the point is not strictly in front of the light's plane (polygon 0)")
            }
        }
    }
}

impl std::error::Error for IlluminationError {}

impl From<ViewError> for IlluminationError {
    fn from(e: ViewError) -> Self {
        IlluminationError::View(e)
    }
}

/// Irradiance at `x` on a receiver with normal `normal` (any length, pointing
/// to the receiving side) from the light of radiance `radiance` seen through
/// the holes: Lambert's formula on the exact visible polygon (see the
/// [module documentation](self)).
pub fn irradiance(
    scene: &Scene,
    x: [f64; 3],
    normal: [f64; 3],
    radiance: f64,
) -> Result<Irradiance, IlluminationError> {
    let n = unit_normal(normal)?;
    check_radiance(radiance)?;
    let view = view_from(scene, x)?;
    let value = radiance * polygon_irradiance(x, n, &view.visible);
    Ok(Irradiance { value, view })
}

/// Irradiance at `x` from the whole light, as if the holes' walls were not
/// there. `x` must be finite and strictly in front of the light's plane (on
/// the side it shines to, decided exactly).
pub fn unoccluded_irradiance(
    scene: &Scene,
    x: [f64; 3],
    normal: [f64; 3],
    radiance: f64,
) -> Result<f64, IlluminationError> {
    let n = unit_normal(normal)?;
    check_radiance(radiance)?;
    if let Some(c) = x.iter().position(|c| !c.is_finite()) {
        return Err(ViewError::NonFinite { coordinate: c }.into());
    }
    if scene.plane_side(0, x) != Sign::Positive {
        return Err(IlluminationError::NotInFrontOfLight);
    }
    Ok(radiance * polygon_irradiance(x, n, &scene.oriented_vertices(0)))
}

/// Lambert's formula for unit radiance: the irradiance at `x` on a receiver of
/// unit normal `n` from a planar convex polygon wound counter-clockwise seen
/// from its far side looking towards `x` (`det(v_i − x, v_{i+1} − x, d) > 0`
/// for directions `d` into it). The part behind the receiver is clipped off.
/// Fewer than three vertices give `0`.
pub fn polygon_irradiance(x: [f64; 3], n: [f64; 3], polygon: &[[f64; 3]]) -> f64 {
    if polygon.len() < 3 {
        return 0.0;
    }
    let rel: Vec<[f64; 3]> = polygon.iter().map(|&v| sub(v, x)).collect();
    let clipped;
    let rel = if rel.iter().any(|&r| dot(n, r) < 0.0) {
        clipped = clip_front(&rel, n);
        &clipped
    } else {
        &rel
    };
    let k = rel.len();
    if k < 3 {
        return 0.0;
    }
    let mut sum = 0.0;
    for i in 0..k {
        let a = rel[i];
        let b = rel[(i + 1) % k];
        let c = cross(a, b);
        let s = norm(c);
        if s == 0.0 {
            continue;
        }
        let theta = s.atan2(dot(a, b));
        sum += theta * dot(n, c) / s;
    }
    (0.5 * sum).max(0.0)
}

/// The part of the polygon (vectors from `x`) with `n · r ≥ 0`.
fn clip_front(rel: &[[f64; 3]], n: [f64; 3]) -> Vec<[f64; 3]> {
    let k = rel.len();
    let mut out = Vec::with_capacity(k + 1);
    for i in 0..k {
        let a = rel[i];
        let b = rel[(i + 1) % k];
        let (da, db) = (dot(n, a), dot(n, b));
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            out.push(std::array::from_fn(|j| a[j] + t * (b[j] - a[j])));
        }
    }
    out
}

fn unit_normal(n: [f64; 3]) -> Result<[f64; 3], IlluminationError> {
    let len = norm(n);
    if !(len > 0.0 && len.is_finite()) {
        return Err(IlluminationError::BadNormal);
    }
    Ok(n.map(|c| c / len))
}

fn check_radiance(radiance: f64) -> Result<(), IlluminationError> {
    if radiance >= 0.0 && radiance.is_finite() {
        Ok(())
    } else {
        Err(IlluminationError::BadRadiance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_square_face_on_is_area_over_distance_squared() {
        // A square of side h at distance d, face on: E ≈ h²/d².
        let (h, d) = (1e-3, 2.0);
        let poly = vec![[0.0, 0.0, 0.0], [h, 0.0, 0.0], [h, h, 0.0], [0.0, h, 0.0]];
        // `poly` runs counter-clockwise seen from above (from x's side); the
        // formula wants counter-clockwise seen from below, looking up at x.
        let mut poly_from_above = poly.clone();
        poly_from_above.reverse();
        let x = [h / 2.0, h / 2.0, d];
        let e = polygon_irradiance(x, [0.0, 0.0, -1.0], &poly_from_above);
        // Relative corrections are of order (h/d)² ≈ 2.5e-7.
        let far = h * h / (d * d);
        assert!((e - far).abs() < 1e-6 * far, "{e} vs {far}");
        // The other winding gives a negative sum, clamped to 0.
        assert_eq!(polygon_irradiance(x, [0.0, 0.0, -1.0], &poly), 0.0);
        // Facing away: nothing.
        assert_eq!(
            polygon_irradiance(x, [0.0, 0.0, 1.0], &poly_from_above),
            0.0
        );
    }

    #[test]
    fn infinite_plane_limit() {
        // A huge square right below x, face on: E → π (unit radiance).
        let s = 1e6;
        let poly = vec![[-s, -s, 0.0], [-s, s, 0.0], [s, s, 0.0], [s, -s, 0.0]];
        let e = polygon_irradiance([0.0, 0.0, 1.0], [0.0, 0.0, -1.0], &poly);
        assert!((e - std::f64::consts::PI).abs() < 1e-5, "{e}");
        // A vertical receiver: the horizon clips the floor to the half x ≥ 0,
        // whose only finite side (the y axis) subtends π with Γ = +x: π/2.
        let e = polygon_irradiance([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], &poly);
        assert!((e - std::f64::consts::FRAC_PI_2).abs() < 1e-5, "{e}");
    }

    #[test]
    fn degenerate_polygons_give_zero() {
        let x = [0.0, 0.0, 1.0];
        let n = [0.0, 0.0, -1.0];
        assert_eq!(polygon_irradiance(x, n, &[]), 0.0);
        assert_eq!(polygon_irradiance(x, n, &[[0.0, 0.0, 0.0]]), 0.0);
        assert_eq!(
            polygon_irradiance(x, n, &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]),
            0.0
        );
    }
}
