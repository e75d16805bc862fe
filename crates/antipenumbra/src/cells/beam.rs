//! Beams from sample points of a walk's first portal: cheap candidate
//! witness lines for the exact walk ([`super::exact_pvs`]).
//!
//! Fix a point `a` strictly inside the first portal `P_0` of a sequence.
//! The lines through `a` that pass a later portal `P_i` form the cone from
//! `a` over `P_i`; the lines through `a` that pass every portal of the
//! sequence are the intersection of those cones, the *beam* of `a`. In the
//! chart `x ↦ ((x − a) · u, (x − a) · v) / ((x − a) · n)` (`n` the forward
//! unit normal of `P_0`, `u`, `v` spanning its plane) every line through
//! `a` that crosses `P_0` forward is a point, each cone is the convex
//! polygon of `P_i`'s projected vertices, and a beam is a convex polygon:
//! the parent's beam clipped by the new portal's projection, a few dozen
//! flops per extension. A line through `a` and the beam's centre is a
//! candidate, deep inside every cone when the beam is wide: it is the
//! point-to-area visibility of the paper's figure 1 (the light from a
//! point, clipped by the cone through each hole), sampled at a few points.
//!
//! Nothing here decides anything. Beams are `f64` constructions, and the
//! walk checks each candidate exactly on every portal of the sequence
//! (ordering included) before it uses it; an empty beam only means that
//! the sample sees nothing, and the walk goes on to its exact tests.

use smallvec::SmallVec;

use super::sight::{centroid, Step};
use crate::vec3::{cross, dot, norm, sub};

/// A convex polygon in a sample's chart, counter-clockwise.
pub(crate) type Beam = SmallVec<[[f64; 2]; 12]>;

/// A sample point of the first portal and its chart.
#[derive(Debug, Clone)]
pub(crate) struct Chart {
    a: [f64; 3],
    u: [f64; 3],
    v: [f64; 3],
    n: [f64; 3],
}

fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let l = norm(a);
    (l > 0.0 && l.is_finite()).then(|| a.map(|x| x / l))
}

/// How many sample points a walk uses: the centre and points towards up
/// to four vertices.
pub(crate) const SAMPLES: usize = 5;

/// The charts of the sample points of `first` (its centre, then points
/// two thirds of the way to vertices spread around it); none when its
/// plane is degenerate in `f64`.
pub(crate) fn charts(first: &Step) -> SmallVec<[Chart; SAMPLES]> {
    let verts = &first.verts;
    let c = centroid(verts);
    let k = verts.len();
    let picks = (SAMPLES - 1).min(k);
    std::iter::once(c)
        .chain((0..picks).map(|i| {
            let p = &verts[i * k / picks];
            std::array::from_fn(|j| c[j] + (p[j] - c[j]) * 2.0 / 3.0)
        }))
        .map_while(|a| chart_at(first, a))
        .collect()
}

/// The chart of a sample point `a` of `first`: `n` its plane's forward
/// unit normal, `u` along the longest direction from its centre to a
/// vertex, `v = n × u` (the frame of every sample of `first`); `None` when
/// the plane is degenerate in `f64`. The walk also samples the point of a
/// parent witness on `first` (`exact_pvs::Ctx::witness_beam`).
pub(crate) fn chart_at(first: &Step, a: [f64; 3]) -> Option<Chart> {
    let n = unit(first.nf)?;
    let c = centroid(&first.verts);
    let far = first
        .verts
        .iter()
        .map(|p| sub(*p, c))
        .max_by(|x, y| dot(*x, *x).total_cmp(&dot(*y, *y)))?;
    let u = unit(sub(far, n.map(|x| x * dot(far, n))))?;
    Some(Chart {
        a,
        u,
        v: cross(n, u),
        n,
    })
}

/// Twice the signed area of a polygon.
fn area2(p: &[[f64; 2]]) -> f64 {
    let m = p.len();
    (0..m)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % m]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum()
}

impl Chart {
    /// The projection of the polygon `verts` (the part in front of the
    /// sample's plane), counter-clockwise; `None` when it is empty or
    /// degenerate.
    fn project(&self, verts: &[[f64; 3]]) -> Option<Beam> {
        let z: SmallVec<[f64; 12]> = verts.iter().map(|p| dot(sub(*p, self.a), self.n)).collect();
        let zmax = z.iter().copied().fold(0.0f64, f64::max);
        if zmax <= 0.0 {
            return None;
        }
        // Cut off what lies behind (or nearly on) the sample's plane.
        let zmin = zmax * 1e-9;
        let m = verts.len();
        let mut out = Beam::new();
        let mut put = |p: [f64; 3]| {
            let d = sub(p, self.a);
            let w = dot(d, self.n);
            out.push([dot(d, self.u) / w, dot(d, self.v) / w]);
        };
        for i in 0..m {
            let j = (i + 1) % m;
            let (p, q, zp, zq) = (&verts[i], &verts[j], z[i], z[j]);
            if zp >= zmin {
                put(*p);
            }
            if (zp >= zmin) != (zq >= zmin) {
                let t = (zmin - zp) / (zq - zp);
                put(std::array::from_fn(|k| p[k] + (q[k] - p[k]) * t));
            }
        }
        if out.len() < 3 {
            return None;
        }
        let a = area2(&out);
        if !(a.abs() > 0.0 && a.is_finite()) {
            return None;
        }
        if a < 0.0 {
            out.reverse();
        }
        Some(out)
    }

    /// The beam through the parent's beam `parent` (`None`: the sequence
    /// is the first portal alone) and the polygon `verts`; `None` when it
    /// is empty.
    pub(crate) fn through(&self, parent: Option<&Beam>, verts: &[[f64; 3]]) -> Option<Beam> {
        let q = self.project(verts)?;
        let Some(w) = parent else {
            return Some(q);
        };
        let mut cur: Beam = w.clone();
        let m = q.len();
        for i in 0..m {
            let (e0, e1) = (q[i], q[(i + 1) % m]);
            let side =
                |p: &[f64; 2]| (e1[0] - e0[0]) * (p[1] - e0[1]) - (e1[1] - e0[1]) * (p[0] - e0[0]);
            let mut next = Beam::new();
            let k = cur.len();
            for j in 0..k {
                let (p, r) = (cur[j], cur[(j + 1) % k]);
                let (sp, sr) = (side(&p), side(&r));
                if sp >= 0.0 {
                    next.push(p);
                }
                if (sp >= 0.0) != (sr >= 0.0) {
                    let t = sp / (sp - sr);
                    next.push([p[0] + (r[0] - p[0]) * t, p[1] + (r[1] - p[1]) * t]);
                }
            }
            if next.len() < 3 {
                return None;
            }
            cur = next;
        }
        let a = area2(&cur);
        (a > 0.0 && a.is_finite()).then_some(cur)
    }

    /// The candidate line of a beam: through the sample point and the
    /// beam's centre, its second point near the portal `verts` (whose
    /// projection bounds the beam).
    pub(crate) fn line(&self, beam: &Beam, verts: &[[f64; 3]]) -> [[f64; 3]; 2] {
        let k = beam.len() as f64;
        let (x, y) = beam
            .iter()
            .fold((0.0, 0.0), |(x, y), p| (x + p[0] / k, y + p[1] / k));
        let z = verts
            .iter()
            .map(|p| dot(sub(*p, self.a), self.n))
            .fold(0.0f64, f64::max);
        let d: [f64; 3] = std::array::from_fn(|j| self.u[j] * x + self.v[j] * y + self.n[j]);
        [self.a, std::array::from_fn(|j| self.a[j] + d[j] * z)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart() -> Chart {
        Chart {
            a: [0.0, 0.0, 0.0],
            u: [1.0, 0.0, 0.0],
            v: [0.0, 1.0, 0.0],
            n: [0.0, 0.0, 1.0],
        }
    }

    fn square(z: f64, x0: f64, x1: f64) -> Vec<[f64; 3]> {
        vec![[x0, x0, z], [x1, x0, z], [x1, x1, z], [x0, x1, z]]
    }

    #[test]
    fn beams_of_nested_squares_shrink_to_the_narrowest_cone() {
        let c = chart();
        // cones of half-angle 1 (at z = 1) and 0.5 (at z = 4, half-width 2)
        let b1 = c.through(None, &square(1.0, -1.0, 1.0)).expect("a square");
        let b2 = c
            .through(Some(&b1), &square(4.0, -2.0, 2.0))
            .expect("overlap");
        let a = area2(&b2) / 2.0;
        assert!((a - 1.0).abs() < 1e-12, "area {a}");
        let line = c.line(&b2, &square(4.0, -2.0, 2.0));
        assert_eq!(line[0], [0.0, 0.0, 0.0]);
        assert!(line[1].iter().take(2).all(|x| x.abs() < 1e-12), "{line:?}");
        // a square beside the cone: empty
        assert!(c.through(Some(&b2), &square(4.0, 3.0, 5.0)).is_none());
        // a square behind the sample: empty
        assert!(c.through(None, &square(-1.0, -1.0, 1.0)).is_none());
    }

    #[test]
    fn a_polygon_straddling_the_sample_plane_keeps_its_front_part() {
        let c = chart();
        // a wall x = 1 from z = -1 to z = 1: its front part projects to x ≥ 1
        let wall = vec![
            [1.0, -1.0, -1.0],
            [1.0, 1.0, -1.0],
            [1.0, 1.0, 1.0],
            [1.0, -1.0, 1.0],
        ];
        let b = c.through(None, &wall).expect("the front part");
        assert!(b.iter().all(|p| p[0] >= 1.0 - 1e-9), "{b:?}");
        // a polygon in a plane through the sample is seen edge-on: empty
        let edge_on = vec![
            [-1.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 0.0, 2.0],
            [-1.0, 0.0, 2.0],
        ];
        assert!(c.through(None, &edge_on).is_none());
    }
}
