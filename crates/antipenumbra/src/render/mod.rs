//! Exact soft-shadow images of a receiver plane (paper, section 8 and
//! figure 19).
//!
//! [`render`] evaluates the exact irradiance ([`crate::illumination`]) at the
//! centre of every pixel of a rectangle of a receiver plane beyond the last
//! hole, in parallel over rows. [`ShadowImage::to_rgb`] tone-maps it,
//! [`raster::draw_curves`] overlays the discontinuity curves (the swaths'
//! traces on the plane, [`curves`]), [`encode_png`] writes a PNG, and
//! [`svg::curves_svg`] writes the curves and the outline of the lit region
//! ([`outline::lit_outline`]) as vector art.
//!
//! # The receiver and its frame
//!
//! A [`Receiver`] is a plane through `point` with normal `normal` (any
//! nonzero length; the picture is seen from the side it points to). Plane
//! coordinates `(u, v)` are measured from `point` along the orthonormal
//! vectors [`Receiver::u`] and [`Receiver::v`]: with `a` the coordinate axis
//! least aligned with the normal (`x` first on ties), `u` is `a` with its
//! normal component removed, normalised, and `v = n̂ × u`. For the plane
//! `z = c` with normal `+z`, `u` is `+x` and `v` is `+y`. The picture has `u`
//! to the right and `v` upwards.
//!
//! The *receiving side* (the normal used for the irradiance) is the side facing
//! the light: the given normal, or its opposite when it points away from the
//! light's centroid ([`Receiver::facing`]).
//!
//! # Pixels
//!
//! An [`Extent`] `[u_min, u_max] × [v_min, v_max]` is divided into
//! `width × height` pixels; pixel `(col, row)` (row 0 at the top, `v_max`) is
//! the irradiance at its centre ([`ShadowImage::pixel_uv`]), not an average
//! over its area. Every corner of the extent must lie strictly beyond the last
//! hole's plane (checked exactly on the `f64` corners; the region beyond is
//! convex, so then every pixel centre is too).
//!
//! # Tone mapping
//!
//! [`ShadowImage::to_rgb`] maps irradiance linearly to `[0, 1]` by the
//! *exposure* (by default the largest irradiance in the image, so the
//! brightest pixel is white; the largest unoccluded irradiance when nothing is
//! lit), clamps, and encodes with the sRGB transfer function into 8-bit grey.
//! The umbra is exactly black (irradiance exactly `0`), and a pixel in the
//! antiumbra has the value of the unoccluded light there.

pub mod curves;
pub mod outline;
pub mod raster;
pub mod svg;

use rayon::prelude::*;

use crate::illumination::{polygon_irradiance, unoccluded_irradiance};
use crate::kernel::predicates::Sign;
use crate::scene::Scene;
use crate::vec3::{cross, dot, norm, sub};
use crate::view::{view_from, Region};

/// The largest width or height accepted by [`render`].
pub const MAX_SIDE: usize = 16_384;

/// The largest number of pixels accepted by [`render`] (`2²⁴`, 4096 × 4096;
/// [`ShadowImage`] holds 9 bytes per pixel).
pub const MAX_PIXELS: usize = 1 << 24;

/// A receiver plane with its `(u, v)` frame (see the [module
/// documentation](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Receiver {
    /// The origin of the plane coordinates.
    pub point: [f64; 3],
    /// Unit normal, as given (the picture is seen from this side).
    pub normal: [f64; 3],
    /// Unit vector of the `u` axis (to the right in pictures).
    pub u: [f64; 3],
    /// Unit vector of the `v` axis (upwards in pictures), `normal × u`.
    pub v: [f64; 3],
}

impl Receiver {
    /// The plane through `point` with normal `normal`; `None` if a coordinate
    /// is not finite or the normal is zero.
    pub fn new(point: [f64; 3], normal: [f64; 3]) -> Option<Receiver> {
        if !point.iter().chain(&normal).all(|c| c.is_finite()) {
            return None;
        }
        let len = norm(normal);
        if !(len > 0.0 && len.is_finite()) {
            return None;
        }
        let n = normal.map(|c| c / len);
        let mut axis = 0;
        for i in 1..3 {
            if n[i].abs() < n[axis].abs() {
                axis = i;
            }
        }
        let mut a = [0.0; 3];
        a[axis] = 1.0;
        let t = dot(a, n);
        let u0 = [a[0] - t * n[0], a[1] - t * n[1], a[2] - t * n[2]];
        let ul = norm(u0);
        let u = u0.map(|c| c / ul);
        let v = cross(n, u);
        Some(Receiver {
            point,
            normal: n,
            u,
            v,
        })
    }

    /// The point with plane coordinates `uv`.
    pub fn at(&self, uv: [f64; 2]) -> [f64; 3] {
        std::array::from_fn(|i| self.point[i] + uv[0] * self.u[i] + uv[1] * self.v[i])
    }

    /// The plane coordinates of `p` (its orthogonal projection onto the plane).
    pub fn coords(&self, p: [f64; 3]) -> [f64; 2] {
        let d = sub(p, self.point);
        [dot(d, self.u), dot(d, self.v)]
    }

    /// Where the line through `a` and `b` crosses the plane, with its
    /// parameter `t` (`a + t (b − a)`); `None` if parallel or degenerate.
    pub fn crossing(&self, a: [f64; 3], b: [f64; 3]) -> Option<([f64; 3], f64)> {
        let d = sub(b, a);
        let den = dot(self.normal, d);
        if den == 0.0 || !den.is_finite() {
            return None;
        }
        let t = dot(self.normal, sub(self.point, a)) / den;
        let p = std::array::from_fn(|i| a[i] + t * d[i]);
        t.is_finite().then_some((p, t))
    }

    /// The normal of the receiving side: the unit normal or its opposite,
    /// whichever points towards the light's centroid (the given one if the
    /// plane is perpendicular to that direction).
    pub fn facing(&self, scene: &Scene) -> [f64; 3] {
        let light = scene.oriented_vertices(0);
        let k = light.len() as f64;
        let c: [f64; 3] = std::array::from_fn(|j| light.iter().map(|v| v[j]).sum::<f64>() / k);
        if dot(self.normal, sub(c, self.point)) < 0.0 {
            self.normal.map(|x| -x)
        } else {
            self.normal
        }
    }
}

/// A rectangle of plane coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extent {
    /// `(u_min, v_min)`.
    pub min: [f64; 2],
    /// `(u_max, v_max)`.
    pub max: [f64; 2],
}

impl Extent {
    /// Whether the bounds are finite and `min < max` in both coordinates.
    pub fn is_valid(&self) -> bool {
        (0..2).all(|i| self.min[i].is_finite() && self.max[i].is_finite())
            && (0..2).all(|i| self.min[i] < self.max[i])
    }

    /// The four corners (counter-clockwise from `min`).
    pub fn corners(&self) -> [[f64; 2]; 4] {
        [
            self.min,
            [self.max[0], self.min[1]],
            self.max,
            [self.min[0], self.max[1]],
        ]
    }

    /// The same centre, widened in one direction so that
    /// `width / height` of the extent equals `aspect`.
    pub fn with_aspect(&self, aspect: f64) -> Extent {
        let (w, h) = (self.max[0] - self.min[0], self.max[1] - self.min[1]);
        let (cu, cv) = (
            0.5 * (self.min[0] + self.max[0]),
            0.5 * (self.min[1] + self.max[1]),
        );
        let (w, h) = if w / h < aspect {
            (h * aspect, h)
        } else {
            (w, w / aspect)
        };
        Extent {
            min: [cu - 0.5 * w, cv - 0.5 * h],
            max: [cu + 0.5 * w, cv + 0.5 * h],
        }
    }
}

/// Why an image cannot be rendered.
#[derive(Debug, Clone, PartialEq)]
pub enum RenderError {
    /// Width or height is 0 or above [`MAX_SIDE`], or there are more than
    /// [`MAX_PIXELS`] pixels.
    BadSize {
        /// Requested width.
        width: usize,
        /// Requested height.
        height: usize,
    },
    /// The extent is not a finite rectangle with `min < max`.
    BadExtent,
    /// The radiance is negative or not finite.
    BadRadiance,
    /// A corner of the extent is not strictly beyond the last hole's plane.
    NotBeyondLastHole {
        /// The last polygon's index.
        polygon: usize,
        /// The offending corner, in plane coordinates.
        uv: [f64; 2],
        /// The same corner in space.
        point: [f64; 3],
    },
    /// A pixel centre had no view (rounding put it off the allowed side).
    Pixel {
        /// Column.
        col: usize,
        /// Row.
        row: usize,
        /// What the view said.
        reason: String,
    },
    /// The PNG encoder failed.
    Png(String),
}

impl std::fmt::Display for RenderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RenderError::BadSize { width, height } => write!(
                f,
                "bad image size {width}x{height}: width and height must be between 1 and \
                 {MAX_SIDE}, and there may be at most {MAX_PIXELS} pixels"
            ),
            RenderError::BadExtent => f.write_str(
                "bad extent: expected finite UMIN,VMIN,UMAX,VMAX with UMIN < UMAX and VMIN < VMAX",
            ),
            RenderError::BadRadiance => f.write_str("the radiance must be a finite number >= 0"),
            RenderError::NotBeyondLastHole { polygon, uv, point } => write!(
                f,
                "the receiver is not beyond the last hole: the extent's corner (u, v) = ({}, {}), \
                 at ({}, {}, {}), is not strictly on the forward side of the plane of polygon \
                 {polygon} (the last hole); move the plane or give a smaller --extent",
                uv[0], uv[1], point[0], point[1], point[2]
            ),
            RenderError::Pixel { col, row, reason } => {
                write!(f, "pixel ({col}, {row}): {reason}")
            }
            RenderError::Png(e) => write!(f, "cannot encode the PNG: {e}"),
        }
    }
}

impl std::error::Error for RenderError {}

/// What to render.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderSettings {
    /// The receiver plane.
    pub receiver: Receiver,
    /// The rectangle of plane coordinates shown.
    pub extent: Extent,
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
    /// Radiance of the light.
    pub radiance: f64,
}

/// The irradiance at every pixel centre, with each pixel's exact region.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadowImage {
    /// The settings it was rendered with.
    pub settings: RenderSettings,
    /// The receiving side's unit normal ([`Receiver::facing`]).
    pub facing: [f64; 3],
    /// Irradiance, row-major, row 0 at the top (`v_max`).
    pub irradiance: Vec<f64>,
    /// The region of each pixel centre, decided exactly.
    pub regions: Vec<Region>,
}

impl ShadowImage {
    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.settings.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.settings.height
    }

    /// Plane coordinates of the centre of pixel `(col, row)`.
    pub fn pixel_uv(&self, col: usize, row: usize) -> [f64; 2] {
        pixel_uv(&self.settings, col as f64 + 0.5, row as f64 + 0.5)
    }

    /// The point of space at the centre of pixel `(col, row)`.
    pub fn pixel_point(&self, col: usize, row: usize) -> [f64; 3] {
        self.settings.receiver.at(self.pixel_uv(col, row))
    }

    /// Continuous pixel coordinates `(x, y)` of plane coordinates `uv`
    /// (`(0, 0)` is the top left corner of the image, pixel centres are at
    /// half-integers).
    pub fn to_pixel(&self, uv: [f64; 2]) -> [f64; 2] {
        let e = &self.settings.extent;
        [
            (uv[0] - e.min[0]) / (e.max[0] - e.min[0]) * self.width() as f64,
            (e.max[1] - uv[1]) / (e.max[1] - e.min[1]) * self.height() as f64,
        ]
    }

    /// The default exposure: the largest irradiance in the image, or, when
    /// nothing is lit, the largest unoccluded irradiance (so the image is
    /// black), or 1 when that is 0 too.
    pub fn exposure(&self, scene: &Scene) -> f64 {
        let max = self.irradiance.iter().copied().fold(0.0, f64::max);
        if max > 0.0 {
            return max;
        }
        let s = &self.settings;
        let mut unoccluded: f64 = 0.0;
        for row in (0..s.height).step_by((s.height / 16).max(1)) {
            for col in (0..s.width).step_by((s.width / 16).max(1)) {
                let p = self.pixel_point(col, row);
                if let Ok(e) = unoccluded_irradiance(scene, p, self.facing, s.radiance) {
                    unoccluded = unoccluded.max(e);
                }
            }
        }
        if unoccluded > 0.0 {
            unoccluded
        } else {
            1.0
        }
    }

    /// Tone-mapped 8-bit RGB pixels (grey), row-major from the top, with the
    /// given exposure (see the [module documentation](self)).
    pub fn to_rgb(&self, exposure: f64) -> Vec<u8> {
        self.irradiance
            .iter()
            .flat_map(|&e| {
                let g = tone_map(e, exposure);
                [g, g, g]
            })
            .collect()
    }
}

/// The tone map: `e / exposure` clamped to `[0, 1]`, sRGB-encoded to 8 bits
/// (0 maps to 0, `exposure` and above to 255).
pub fn tone_map(e: f64, exposure: f64) -> u8 {
    let x = if exposure > 0.0 { e / exposure } else { 0.0 };
    let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
    let s = if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round().clamp(0.0, 255.0) as u8
}

fn pixel_uv(s: &RenderSettings, x: f64, y: f64) -> [f64; 2] {
    let e = &s.extent;
    let fu = x / s.width as f64;
    let fv = y / s.height as f64;
    [
        e.min[0] + fu * (e.max[0] - e.min[0]),
        e.max[1] - fv * (e.max[1] - e.min[1]),
    ]
}

/// Checks the settings: sizes, extent, radiance, and that every corner of the
/// extent is strictly beyond the last hole (exact on the `f64` corners).
pub fn check_settings(scene: &Scene, s: &RenderSettings) -> Result<(), RenderError> {
    if !(1..=MAX_SIDE).contains(&s.width)
        || !(1..=MAX_SIDE).contains(&s.height)
        || s.width * s.height > MAX_PIXELS
    {
        return Err(RenderError::BadSize {
            width: s.width,
            height: s.height,
        });
    }
    if !s.extent.is_valid() {
        return Err(RenderError::BadExtent);
    }
    if !(s.radiance >= 0.0 && s.radiance.is_finite()) {
        return Err(RenderError::BadRadiance);
    }
    let last = scene.polygon_count() - 1;
    for uv in s.extent.corners() {
        let p = s.receiver.at(uv);
        if !p.iter().all(|c| c.is_finite()) || scene.plane_side(last, p) != Sign::Positive {
            return Err(RenderError::NotBeyondLastHole {
                polygon: last,
                uv,
                point: p,
            });
        }
    }
    Ok(())
}

/// Renders the exact irradiance at every pixel centre, in parallel over rows;
/// `on_row` is called (from worker threads) once per finished row.
pub fn render(
    scene: &Scene,
    settings: &RenderSettings,
    on_row: &(dyn Fn() + Sync),
) -> Result<ShadowImage, RenderError> {
    check_settings(scene, settings)?;
    let receiver = &settings.receiver;
    let facing = receiver.facing(scene);
    let n = settings.width * settings.height;
    let mut irradiance = vec![0.0; n];
    let mut regions = vec![Region::Umbra; n];
    irradiance
        .par_chunks_mut(settings.width)
        .zip(regions.par_chunks_mut(settings.width))
        .enumerate()
        .try_for_each(|(row, (e_row, r_row))| {
            for (col, (e_out, r_out)) in e_row.iter_mut().zip(r_row.iter_mut()).enumerate() {
                let uv = pixel_uv(settings, col as f64 + 0.5, row as f64 + 0.5);
                let p = receiver.at(uv);
                let view = view_from(scene, p).map_err(|e| RenderError::Pixel {
                    col,
                    row,
                    reason: e.to_string(),
                })?;
                *e_out = settings.radiance * polygon_irradiance(p, facing, &view.visible);
                *r_out = view.region;
            }
            on_row();
            Ok::<(), RenderError>(())
        })?;
    Ok(ShadowImage {
        settings: *settings,
        facing,
        irradiance,
        regions,
    })
}

/// Encodes 8-bit RGB pixels (row-major from the top) as a PNG.
pub fn encode_png(width: usize, height: usize, rgb: &[u8]) -> Result<Vec<u8>, RenderError> {
    use image::ImageEncoder as _;
    let (w, h) = (
        u32::try_from(width).map_err(|e| RenderError::Png(e.to_string()))?,
        u32::try_from(height).map_err(|e| RenderError::Png(e.to_string()))?,
    );
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| RenderError::Png(e.to_string()))?;
    Ok(out)
}

/// A default extent: the bounding box of where the swaths' sample lines and
/// the extremal stabbing lines cross the receiver beyond the last hole, with
/// a margin of 10% of its larger side all round, widened to the aspect
/// `width / height`. When no such line crosses it (nothing is lit), the box
/// of the last hole's vertices projected orthogonally onto the plane, with
/// the same margin.
pub fn default_extent(
    scene: &Scene,
    computation: &crate::stabbing::Computation,
    receiver: &Receiver,
    aspect: f64,
) -> Extent {
    let lines = computation.extremal_lines.iter().map(|l| l.through).chain(
        computation
            .swaths
            .iter()
            .flat_map(|s| s.samples.iter().copied()),
    );
    let mut uvs: Vec<[f64; 2]> = lines
        .filter_map(|[a, b]| curves::crossing_beyond(scene, receiver, a, b))
        .collect();
    if uvs.is_empty() {
        let last = scene.polygon_count() - 1;
        uvs = scene.polygons()[last]
            .iter()
            .map(|&p| receiver.coords(p))
            .collect();
    }
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for uv in uvs {
        for i in 0..2 {
            lo[i] = lo[i].min(uv[i]);
            hi[i] = hi[i].max(uv[i]);
        }
    }
    let size = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let pad = if size > 0.0 {
        0.1 * size
    } else {
        0.1 * scene.scale()
    };
    let e = Extent {
        min: [lo[0] - pad, lo[1] - pad],
        max: [hi[0] + pad, hi[1] + pad],
    };
    e.with_aspect(aspect)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_orthonormal_and_right_handed() {
        let r = Receiver::new([0.0, 0.0, 5.0], [0.0, 0.0, 2.0]).unwrap();
        assert_eq!(r.u, [1.0, 0.0, 0.0]);
        assert_eq!(r.v, [0.0, 1.0, 0.0]);
        for n in [[1.0, 2.0, 3.0], [-0.3, 0.0, 1.0], [0.0, -1.0, 0.0]] {
            let r = Receiver::new([1.0, 2.0, 3.0], n).unwrap();
            assert!(dot(r.u, r.v).abs() < 1e-15);
            assert!(dot(r.u, r.normal).abs() < 1e-15);
            assert!((norm(r.u) - 1.0).abs() < 1e-15 && (norm(r.v) - 1.0).abs() < 1e-15);
            let c = cross(r.u, r.v);
            assert!((0..3).all(|i| (c[i] - r.normal[i]).abs() < 1e-15));
            let p = r.at([0.25, -1.5]);
            let uv = r.coords(p);
            assert!((uv[0] - 0.25).abs() < 1e-14 && (uv[1] + 1.5).abs() < 1e-14);
        }
        assert!(Receiver::new([0.0; 3], [0.0; 3]).is_none());
        assert!(Receiver::new([f64::NAN, 0.0, 0.0], [0.0, 0.0, 1.0]).is_none());
    }

    #[test]
    fn tone_map_ends() {
        assert_eq!(tone_map(0.0, 1.0), 0);
        assert_eq!(tone_map(1.0, 1.0), 255);
        assert_eq!(tone_map(7.0, 1.0), 255);
        assert_eq!(tone_map(0.5, 0.0), 0);
        // sRGB of linear 0.5 is 0.7354.
        assert_eq!(tone_map(0.5, 1.0), 188);
        let mut last = 0;
        for i in 0..=1000 {
            let g = tone_map(i as f64 / 1000.0, 1.0);
            assert!(g >= last);
            last = g;
        }
    }

    #[test]
    fn aspect_widening_keeps_the_centre() {
        let e = Extent {
            min: [0.0, 0.0],
            max: [2.0, 1.0],
        };
        let w = e.with_aspect(1.0);
        assert_eq!(w.min, [0.0, -0.5]);
        assert_eq!(w.max, [2.0, 1.5]);
        let w = e.with_aspect(4.0);
        assert_eq!(w.min, [-1.0, 0.0]);
        assert_eq!(w.max, [3.0, 1.0]);
    }
}
