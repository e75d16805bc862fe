//! The discontinuity curves drawn over a shadow image, and how each is drawn.
//!
//! [`TraceCurve`] is what the renderer draws: one swath's trace on the
//! receiver as a polyline in space, with the swath's kind and class.
//! [`traces_on`] is the single place where the renderer gets them: the
//! receiver traces of [`crate::receiver::traces`] (VE segments and EEE conic
//! arcs, polylines within `1e-4` of the scene's size of the true curve), or,
//! for a plane that module does not accept, [`sample_traces`].
//! [`style`] gives the colour (by class) and the dash pattern (by kind).

use crate::receiver::{self, PlaneFrame, ReceiverError, ReceiverPlane, TraceOptions};
use crate::scene::Scene;
use crate::stabbing::Computation;
use crate::swath::{SwathClass, SwathKind};

use super::{Extent, Receiver};

/// One swath's trace on the receiver plane.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceCurve {
    /// Index of the swath in [`Computation::swaths`].
    pub swath: usize,
    /// VE (a segment), EEE (a conic arc) or degenerate.
    pub kind: SwathKind,
    /// Penumbral (bounds the lit region) or internal.
    pub class: SwathClass,
    /// Points of the curve on the plane, in order along the swath (closed,
    /// first point repeated, for the region a two-parameter family covers).
    pub points: Vec<[f64; 3]>,
}

/// The curves to draw on the receiver, clipped to `extent` if given, and, if
/// the exact traces were not available, why.
///
/// The curves are those of [`crate::receiver::traces`], asked for with the
/// receiver's normal turned away from the light (as that module wants). It
/// requires the whole scene strictly behind the plane; a plane it rejects
/// (tilted through the scene, while the rendered extent is still beyond the
/// last hole) gets [`sample_traces`] instead, and the error is returned with
/// them.
pub fn traces_on(
    scene: &Scene,
    computation: &Computation,
    receiver: &Receiver,
    extent: Option<&Extent>,
) -> (Vec<TraceCurve>, Option<ReceiverError>) {
    let away = receiver.facing(scene).map(|c| -c);
    let plane = ReceiverPlane {
        point: receiver.point,
        normal: away,
    };
    // The extent in the receiver module's frame (same u; v possibly reversed).
    let clip = extent.map(|e| {
        let frame = PlaneFrame::new(&plane);
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for c in e.corners() {
            let q = frame.to_plane(receiver.at(c));
            for i in 0..2 {
                lo[i] = lo[i].min(q[i]);
                hi[i] = hi[i].max(q[i]);
            }
        }
        [lo[0], lo[1], hi[0], hi[1]]
    });
    let opts = TraceOptions {
        tolerance: None,
        extent: clip,
    };
    match receiver::traces(scene, computation, &plane, &opts) {
        Ok(t) => {
            let curves = t
                .curves
                .into_iter()
                .filter(|c| c.points.len() >= 2)
                .map(|c| {
                    let mut points = c.points;
                    if c.curve == receiver::TraceCurve::Region && points.first() != points.last() {
                        points.push(points[0]);
                    }
                    TraceCurve {
                        swath: c.swath,
                        kind: c.kind,
                        class: c.class,
                        points,
                    }
                })
                .collect();
            (curves, None)
        }
        Err(e) => (sample_traces(scene, computation, receiver), Some(e)),
    }
}

/// Approximate traces from the swaths' own sample lines, for planes
/// [`crate::receiver::traces`] does not accept: every swath except
/// two-parameter families, each sample line ([`crate::swath::SAMPLES`] per
/// swath, ends included) crossing the plane at one point of the trace, the
/// polyline joining them in order. VE traces are segments, so their polyline
/// is exact up to rounding; an EEE trace is a conic arc and its polyline a
/// coarse chord approximation. Crossings not strictly beyond the last hole
/// are dropped.
pub fn sample_traces(
    scene: &Scene,
    computation: &Computation,
    receiver: &Receiver,
) -> Vec<TraceCurve> {
    computation
        .swaths
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.family)
        .filter_map(|(i, s)| {
            let points: Vec<[f64; 3]> = s
                .samples
                .iter()
                .filter_map(|&[a, b]| {
                    crossing_beyond(scene, receiver, a, b).map(|uv| receiver.at(uv))
                })
                .collect();
            let enough = points.len() >= 2;
            enough.then_some(TraceCurve {
                swath: i,
                kind: s.kind,
                class: s.class,
                points,
            })
        })
        .collect()
}

/// Plane coordinates of the crossing of the line through `a` and `b` with the
/// receiver, if it lies beyond the last hole (a numeric test on the rounded
/// crossing, with a relative margin of `1e-12` of the scene's scale).
pub fn crossing_beyond(
    scene: &Scene,
    receiver: &Receiver,
    a: [f64; 3],
    b: [f64; 3],
) -> Option<[f64; 2]> {
    let (p, _) = receiver.crossing(a, b)?;
    let (o, n) = scene.plane(scene.polygon_count() - 1);
    let h = (0..3).map(|i| n[i] * (p[i] - o[i])).sum::<f64>();
    (h > 1e-12 * scene.scale()).then(|| receiver.coords(p))
}

/// How a curve is drawn: colour by class, dash pattern by kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CurveStyle {
    /// sRGB colour.
    pub rgb: [u8; 3],
    /// Dash pattern in multiples of the line width (on, off, ...); empty for a
    /// solid line.
    pub dash: &'static [u8],
    /// A label for legends, such as `penumbral VE`.
    pub label: &'static str,
}

/// The style of a curve of this kind and class: penumbral curves in warm
/// colours (red VE, orange EEE, magenta degenerate), internal ones in cool
/// colours (blue VE, cyan EEE, violet degenerate); VE solid, EEE dashed,
/// degenerate dotted.
pub fn style(kind: SwathKind, class: SwathClass) -> CurveStyle {
    const DASHED: &[u8] = &[5, 3];
    const DOTTED: &[u8] = &[1, 2];
    let (rgb, dash, label) = match (class, kind) {
        (SwathClass::Penumbral, SwathKind::VE) => ([220, 38, 38], &[][..], "penumbral VE"),
        (SwathClass::Penumbral, SwathKind::EEE) => ([255, 140, 0], DASHED, "penumbral EEE"),
        (SwathClass::Penumbral, SwathKind::Degenerate) => {
            ([214, 51, 160], DOTTED, "penumbral degenerate")
        }
        (SwathClass::Internal, SwathKind::VE) => ([37, 99, 235], &[][..], "internal VE"),
        (SwathClass::Internal, SwathKind::EEE) => ([0, 184, 200], DASHED, "internal EEE"),
        (SwathClass::Internal, SwathKind::Degenerate) => {
            ([130, 90, 220], DOTTED, "internal degenerate")
        }
    };
    CurveStyle { rgb, dash, label }
}

/// Every (class, kind) pair, in legend order.
pub const ALL_STYLES: [(SwathClass, SwathKind); 6] = [
    (SwathClass::Penumbral, SwathKind::VE),
    (SwathClass::Penumbral, SwathKind::EEE),
    (SwathClass::Penumbral, SwathKind::Degenerate),
    (SwathClass::Internal, SwathKind::VE),
    (SwathClass::Internal, SwathKind::EEE),
    (SwathClass::Internal, SwathKind::Degenerate),
];
