//! The arrangement of the receiver traces (paper, figure 19) and a triangle
//! mesh conforming to it: the input of a discontinuity mesher.
//!
//! The traces ([`crate::receiver`]) split the receiver plane into *faces* on
//! which the view of the light is combinatorially constant: the same light and
//! hole edges bound the visible light polygon (its *aspect*), or the light is
//! not seen at all (umbra). [`arrangement`] computes those faces inside a
//! rectangle of the plane, with their aspect, and triangulates them so that
//! every trace is a union of triangle edges.
//!
//! # Method
//!
//! Every trace polyline ([`crate::receiver::Trace::points`], within the chord
//! tolerance of its curve) is inserted as a chain of constraint edges into a
//! constrained Delaunay triangulation (the `spade` crate), which splits
//! crossing constraints at their intersection points; the rectangle's sides
//! are constraints too. The faces of the arrangement are the classes of
//! triangles connected across non-constraint edges (flood fill). Each face's
//! aspect is the exact view ([`crate::view::view_from`]) at the centroid of its
//! triangle whose centroid is farthest from that triangle's sides (so away
//! from the traces); [`Face::consistent`] records whether the centroids of
//! the [`CHECK_SAMPLES`] next such triangles see the same aspect (those
//! clear of the face's boundary by more than the chord tolerance).
//! A centroid's distance to its triangle's sides bounds its distance to the
//! face's boundary from below ([`Face::sample_clearance`]); beyond the chord
//! tolerance the point is on the right side of every true curve. The views (most of the cost) run in parallel over the faces
//! (rayon); the result does not depend on the thread count.
//!
//! # What is exact
//!
//! The aspect and region of each face at its sample point (exact view). The
//! arrangement's geometry follows the polylines, so it is exact up to the
//! chord tolerance: a triangle thinner than the tolerance next to a conic arc
//! may lie on the other side of the true curve.

use rayon::prelude::*;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use crate::receiver::Traces;
use crate::scene::Scene;
use crate::view::{view_from, AspectEdge, Region};

/// How many triangles besides the sample's are checked per face
/// ([`Face::consistent`]).
pub const CHECK_SAMPLES: usize = 2;

/// One face of the arrangement.
#[derive(Debug, Clone, PartialEq)]
pub struct Face {
    /// Umbra, antipenumbra or antiumbra at the sample point.
    pub region: Region,
    /// The aspect at the sample point: the generator edges bounding the
    /// visible light polygon, in its order (empty in the umbra).
    pub aspect: Vec<AspectEdge>,
    /// The visible fraction of the light at the sample point.
    pub fraction: f64,
    /// The sample point (3D, on the plane): the centroid of the face's
    /// triangle whose centroid is farthest from that triangle's sides.
    pub sample: [f64; 3],
    /// The face's area (plane units²).
    pub area: f64,
    /// Indices of its triangles in [`Arrangement::triangles`].
    pub triangles: Vec<usize>,
    /// Whether further sample points of the face see the same aspect set and
    /// region.
    pub consistent: bool,
    /// A lower bound on the distance from the sample point to the face's
    /// boundary (the distance to the nearest side of its triangle). When it
    /// exceeds the traces' chord tolerance, the sample lies on the right side
    /// of every true curve, so its aspect is the face's.
    pub sample_clearance: f64,
    /// Its boundary as closed loops of vertex indices (into
    /// [`Arrangement::vertices`]), each counter-clockwise in plane coordinates
    /// around the face (holes clockwise), the first vertex not repeated.
    pub boundary: Vec<Vec<usize>>,
}

impl Face {
    /// Whether the face sees part of the light (a positive visible area).
    pub fn lit(&self) -> bool {
        self.region != Region::Umbra && self.fraction > 0.0
    }

    /// The aspect as a sorted set of edge ids.
    pub fn aspect_set(&self) -> Vec<usize> {
        let mut a: Vec<usize> = self.aspect.iter().map(|e| e.edge).collect();
        a.sort_unstable();
        a.dedup();
        a
    }
}

/// The arrangement of the traces in a rectangle of the receiver plane, and its
/// conforming triangulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Arrangement {
    /// The rectangle `[u0, v0, u1, v1]` of plane coordinates.
    pub extent: [f64; 4],
    /// Triangulation vertices in plane coordinates.
    pub plane_vertices: Vec<[f64; 2]>,
    /// The same vertices in 3D.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles (vertex indices, counter-clockwise in plane coordinates).
    pub triangles: Vec<[usize; 3]>,
    /// The face of each triangle (index into [`Arrangement::faces`]).
    pub triangle_face: Vec<usize>,
    /// Which triangle edges are constraints (trace pieces or the rectangle's
    /// sides), as vertex pairs `(a, b)` with `a < b`.
    pub constraint_edges: Vec<[usize; 2]>,
    /// The faces.
    pub faces: Vec<Face>,
}

impl Arrangement {
    /// The triangles of the lit faces (the lit region's mesh).
    pub fn lit_triangles(&self) -> impl Iterator<Item = &[usize; 3]> + '_ {
        self.triangles
            .iter()
            .zip(&self.triangle_face)
            .filter(|(_, &f)| self.faces[f].lit())
            .map(|(t, _)| t)
    }

    /// The lit region's mesh as Wavefront OBJ text: one group per face
    /// (`face_<id>`), vertices in 3D. Unlit faces are left out.
    pub fn lit_mesh_obj(&self) -> String {
        use std::fmt::Write as _;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "# antipenumbra: lit region of the receiver, conforming to every trace"
        );
        for v in &self.vertices {
            let _ = writeln!(out, "v {} {} {}", v[0], v[1], v[2]);
        }
        for (fi, f) in self.faces.iter().enumerate() {
            if !f.lit() {
                continue;
            }
            let _ = writeln!(out, "g face_{fi}");
            for &t in &f.triangles {
                let [a, b, c] = self.triangles[t];
                let _ = writeln!(out, "f {} {} {}", a + 1, b + 1, c + 1);
            }
        }
        out
    }
}

/// Why an arrangement could not be built.
#[derive(Debug, Clone, PartialEq)]
pub enum ArrangementError {
    /// The rectangle is not finite with `u0 < u1` and `v0 < v1`.
    BadExtent,
    /// The triangulation rejected a point (not finite or too large).
    Insertion(String),
}

impl std::fmt::Display for ArrangementError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ArrangementError::BadExtent => write!(
                f,
                "the arrangement's extent must be a finite rectangle u0,v0,u1,v1 with u0 < u1 and v0 < v1"
            ),
            ArrangementError::Insertion(e) => {
                write!(f, "the triangulation rejected a trace point: {e}")
            }
        }
    }
}

impl std::error::Error for ArrangementError {}

/// The bounding rectangle of every trace point, padded by a tenth of its size
/// on each side (plane coordinates); `None` without traces.
pub fn default_extent(traces: &Traces) -> Option<[f64; 4]> {
    let mut e = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in traces.curves.iter().flat_map(|c| &c.plane_points) {
        e[0] = e[0].min(p[0]);
        e[1] = e[1].min(p[1]);
        e[2] = e[2].max(p[0]);
        e[3] = e[3].max(p[1]);
    }
    if !e.iter().all(|x| x.is_finite()) {
        return None;
    }
    let pad = 0.1 * (e[2] - e[0]).max(e[3] - e[1]).max(traces.tolerance);
    Some([e[0] - pad, e[1] - pad, e[2] + pad, e[3] + pad])
}

/// The arrangement of `traces` inside `extent` (plane coordinates; `None`: the
/// [`default_extent`], or a unit square around the origin without traces),
/// with each face's aspect from the exact view of `scene`.
pub fn arrangement(
    scene: &Scene,
    traces: &Traces,
    extent: Option<[f64; 4]>,
) -> Result<Arrangement, ArrangementError> {
    let e = extent
        .or_else(|| default_extent(traces))
        .unwrap_or([-1.0, -1.0, 1.0, 1.0]);
    if !(e.iter().all(|x| x.is_finite()) && e[0] < e[2] && e[1] < e[3]) {
        return Err(ArrangementError::BadExtent);
    }
    let ins = |e: spade::InsertionError| ArrangementError::Insertion(format!("{e:?}"));
    let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
        ConstrainedDelaunayTriangulation::new();
    let corners = [[e[0], e[1]], [e[2], e[1]], [e[2], e[3]], [e[0], e[3]]];
    let hs = corners
        .iter()
        .map(|c| cdt.insert(Point2::new(c[0], c[1])))
        .collect::<Result<Vec<_>, _>>()
        .map_err(ins)?;
    for k in 0..4 {
        cdt.add_constraint_and_split(hs[k], hs[(k + 1) % 4], |p| p);
    }
    for tr in &traces.curves {
        // each chord, clipped to the rectangle
        let mut prev: Option<(spade::handles::FixedVertexHandle, [f64; 2])> = None;
        for w in tr.plane_points.windows(2) {
            let Some((p, q)) = clip_chord(w[0], w[1], e) else {
                prev = None;
                continue;
            };
            let hp = match prev {
                Some((h, at)) if at == p => h,
                _ => cdt.insert(Point2::new(p[0], p[1])).map_err(ins)?,
            };
            let hq = cdt.insert(Point2::new(q[0], q[1])).map_err(ins)?;
            if hp != hq {
                cdt.add_constraint_and_split(hp, hq, |x| x);
            }
            prev = Some((hq, q));
        }
    }

    // vertices
    let plane_vertices: Vec<[f64; 2]> = cdt
        .vertices()
        .map(|v| {
            let p = v.position();
            [p.x, p.y]
        })
        .collect();
    let vertices: Vec<[f64; 3]> = plane_vertices
        .iter()
        .map(|&p| traces.frame.to_space(p))
        .collect();
    // triangles, and the flood fill over non-constraint edges
    let nf = cdt.num_all_faces();
    let mut tri_of_face = vec![usize::MAX; nf];
    let mut triangles = Vec::new();
    for f in cdt.inner_faces() {
        tri_of_face[f.fix().index()] = triangles.len();
        triangles.push(f.vertices().map(|v| v.fix().index()));
    }
    let mut comp = vec![usize::MAX; triangles.len()];
    let mut ncomp = 0;
    let faces_vec: Vec<_> = cdt.inner_faces().collect();
    for start in 0..triangles.len() {
        if comp[start] != usize::MAX {
            continue;
        }
        comp[start] = ncomp;
        let mut stack = vec![start];
        while let Some(t) = stack.pop() {
            for edge in faces_vec[t].adjacent_edges() {
                if edge.is_constraint_edge() {
                    continue;
                }
                if let Some(nb) = edge.rev().face().as_inner() {
                    let u = tri_of_face[nb.fix().index()];
                    if u != usize::MAX && comp[u] == usize::MAX {
                        comp[u] = ncomp;
                        stack.push(u);
                    }
                }
            }
        }
        ncomp += 1;
    }
    let mut constraint_edges: Vec<[usize; 2]> = cdt
        .undirected_edges()
        .filter(|ed| ed.is_constraint_edge())
        .map(|ed| {
            let [a, b] = ed.vertices().map(|v| v.fix().index());
            [a.min(b), a.max(b)]
        })
        .collect();
    constraint_edges.sort_unstable();

    // faces: aspect at the centroid of the largest triangle
    let area_of = |t: &[usize; 3]| {
        let [a, b, c] = t.map(|i| plane_vertices[i]);
        0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    };
    // distance from a triangle's centroid to its nearest side: 2A / (3 ℓ_max)
    let clearance = |t: &[usize; 3]| {
        let [a, b, c] = t.map(|i| plane_vertices[i]);
        let l = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]);
        let lmax = l(a, b).max(l(b, c)).max(l(c, a));
        if lmax > 0.0 {
            2.0 * area_of(t) / (3.0 * lmax)
        } else {
            0.0
        }
    };
    let centroid = |t: &[usize; 3]| {
        let [a, b, c] = t.map(|i| plane_vertices[i]);
        [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0]
    };
    let key = |region: Region, fraction: f64, aspect: &[AspectEdge]| {
        let mut a: Vec<usize> = aspect.iter().map(|e| e.edge).collect();
        a.sort_unstable();
        a.dedup();
        (region == Region::Umbra || fraction == 0.0, a)
    };
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); ncomp];
    for (t, &c) in comp.iter().enumerate() {
        members[c].push(t);
    }
    let faces: Vec<Face> = members
        .into_par_iter()
        .map(|tris| {
            let area: f64 = tris.iter().map(|&t| area_of(&triangles[t])).sum();
            // triangles by the clearance of their centroid from their own
            // edges, best first: the sample and the checks stay away from the
            // traces (slivers along a curve come last)
            let mut ranked: Vec<(f64, usize)> = tris
                .iter()
                .map(|&t| (clearance(&triangles[t]), t))
                .collect();
            ranked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            let best = ranked.first().map_or(0, |r| r.1);
            let sample = traces.frame.to_space(centroid(&triangles[best]));
            let (region, aspect, fraction) = match view_from(scene, sample) {
                Ok(v) => (v.region, v.aspect, v.fraction),
                Err(_) => (Region::Umbra, Vec::new(), 0.0),
            };
            let k0 = key(region, fraction, &aspect);
            // the next best triangles, if their centroids are clear of the
            // face's boundary by more than the chord tolerance
            let consistent = ranked
                .iter()
                .skip(1)
                .take(CHECK_SAMPLES)
                .filter(|r| r.0 > traces.tolerance)
                .map(|r| r.1)
                .collect::<Vec<usize>>()
                .iter()
                .all(
                    |&t| match view_from(scene, traces.frame.to_space(centroid(&triangles[t]))) {
                        Ok(v) => key(v.region, v.fraction, &v.aspect) == k0,
                        Err(_) => false,
                    },
                );
            let boundary = boundary_loops(&triangles, &tris);
            let sample_clearance = ranked.first().map_or(0.0, |r| r.0);
            Face {
                region,
                aspect,
                fraction,
                sample,
                area,
                triangles: tris,
                consistent,
                boundary,
                sample_clearance,
            }
        })
        .collect();
    Ok(Arrangement {
        extent: e,
        plane_vertices,
        vertices,
        triangles,
        triangle_face: comp,
        constraint_edges,
        faces,
    })
}

/// The boundary loops of a set of counter-clockwise triangles: the directed
/// edges whose reverse is not in the set, chained head to tail.
fn boundary_loops(triangles: &[[usize; 3]], tris: &[usize]) -> Vec<Vec<usize>> {
    use std::collections::{BTreeMap, HashSet};
    let mut directed: HashSet<(usize, usize)> = HashSet::new();
    for &t in tris {
        let [a, b, c] = triangles[t];
        directed.extend([(a, b), (b, c), (c, a)]);
    }
    let mut next: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for &(a, b) in &directed {
        if !directed.contains(&(b, a)) {
            next.entry(a).or_default().push(b);
        }
    }
    for v in next.values_mut() {
        v.sort_unstable();
    }
    let mut loops = Vec::new();
    while let Some((&start, _)) = next.iter().find(|(_, v)| !v.is_empty()) {
        let mut lp = vec![start];
        let mut cur = start;
        while let Some(b) = next.get_mut(&cur).and_then(|v| v.pop()) {
            if b == start {
                break;
            }
            lp.push(b);
            cur = b;
        }
        loops.push(lp);
    }
    loops
}

/// The parameter range `[t0, t1] ⊆ [0, 1]` of the chord `a + t (b − a)` inside
/// the closed rectangle `e = [xmin, ymin, xmax, ymax]` (Liang–Barsky), if any.
pub(crate) fn clip_params(a: [f64; 2], b: [f64; 2], e: [f64; 4]) -> Option<(f64, f64)> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a[0] - e[0]),
        (dx, e[2] - a[0]),
        (-dy, a[1] - e[1]),
        (dy, e[3] - a[1]),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// The part of the chord `a b` inside the closed rectangle (Liang–Barsky);
/// end points inside are kept exactly.
fn clip_chord(a: [f64; 2], b: [f64; 2], e: [f64; 4]) -> Option<([f64; 2], [f64; 2])> {
    let (t0, t1) = clip_params(a, b, e)?;
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let at = |t: f64| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            [a[0] + t * dx, a[1] + t * dy]
        }
    };
    Some((at(t0), at(t1)))
}
