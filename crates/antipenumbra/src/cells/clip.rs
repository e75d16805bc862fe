//! Conservative `f64` clipping of portal windings by separating planes, for
//! the baseline PVS. See [`super::pvs`] for the argument; this file holds
//! the arithmetic.
//!
//! A [`Winding`] `(pts, slack, thick)` stands for an *ideal* planar convex
//! polygon `Q` (possibly degenerate: a segment or a point) whose vertices
//! `q_i`, in order, satisfy `|q_i − pts_i|∞ ≤ slack`. The true region of
//! interest is always contained in `Q + C(thick)`, `C(r)` being the cube
//! `|x|∞ ≤ r` (`thick` is zero except for portals that are not exactly
//! planar and convex, whose hull is only near `Q`). Every bound below holds for all of `Q`, with the
//! rounding of every `f64` operation accounted for by generous error terms.

use smallvec::SmallVec;

use super::{dominant_axis, hull_2d, newell_normal, Portal};

/// `2^-1000`: covers any absolute (underflow) error; far below the
/// coordinates allowed (`≥ 2^-200`) and their products.
pub(crate) const TINY: f64 = f64::from_bits((1023 - 1000) << 52);
/// `2^-52 = 2ε`; multiples of it bound relative rounding errors.
const E: f64 = f64::EPSILON;

/// `x` rounded away from zero by a safe margin (upper bound of `x ≥ 0`).
fn up(x: f64) -> f64 {
    x + (x.abs() * (2.0 * E) + TINY)
}

/// `x` lowered by a safe margin.
fn down(x: f64) -> f64 {
    x - (x.abs() * (2.0 * E) + TINY)
}

pub(crate) type Pts = SmallVec<[[f64; 3]; 8]>;

/// A conservative stand-in for a portal region (see the module docs).
#[derive(Debug, Clone)]
pub(crate) struct Winding {
    pub pts: Pts,
    pub slack: f64,
    pub thick: f64,
}

impl Winding {
    /// The winding of a portal. A [`Portal::convex`] winding is its own ideal
    /// polygon (slack 0). Otherwise the ideal polygon is the convex hull of
    /// the points projected along the dominant axis `k` onto the plane
    /// `x_k = α + β x_(k+1) + γ x_(k+2)` (an `f64` fit, whatever its quality):
    /// it is convex and planar, its vertices are the projections of the 2-D
    /// hull points (kept here unprojected), and every point of the winding —
    /// hence its convex hull — lies within the largest projection distance,
    /// the slack, of it.
    pub fn of_portal(p: &Portal) -> Winding {
        if p.convex {
            return Winding {
                pts: p.polygon.iter().copied().collect(),
                slack: 0.0,
                thick: 0.0,
            };
        }
        let poly = &p.polygon;
        let (k, alpha, beta, gamma) = fitted_plane(poly);
        let (j, l) = ((k + 1) % 3, (k + 2) % 3);
        let mut slack: f64 = 0.0;
        for v in poly {
            let b = beta * v[j];
            let g = gamma * v[l];
            let val = alpha + b + g;
            let err = (alpha.abs() + b.abs() + g.abs()) * (4.0 * E) + TINY;
            let d = (v[k] - val).abs();
            slack = slack.max(up(up(d) + err));
        }
        let hull = hull_2d(poly, k);
        // The hull points lie within `slack` of the vertices of `Q`, and every
        // point of the winding within `slack` of `Q`.
        Winding {
            pts: hull.iter().map(|&i| poly[i]).collect(),
            slack,
            thick: slack,
        }
    }

    /// The largest absolute coordinate (for scale-relative tolerances).
    pub fn scale(&self) -> f64 {
        self.pts
            .iter()
            .flat_map(|p| p.iter())
            .fold(self.slack + self.thick, |a, &x| a.max(x.abs()))
    }

    /// The axis-aligned box `[lo, hi]` surely containing the ideal polygon.
    pub fn bbox(&self) -> [[f64; 3]; 2] {
        let mut b = [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]];
        for p in &self.pts {
            for a in 0..3 {
                b[0][a] = b[0][a].min(p[a]);
                b[1][a] = b[1][a].max(p[a]);
            }
        }
        let r = self.slack + self.thick;
        if r > 0.0 {
            let r = up(r);
            let [lo, hi] = &mut b;
            for x in lo.iter_mut() {
                *x = down(*x - r);
            }
            for x in hi.iter_mut() {
                *x = up(*x + r);
            }
        }
        b
    }

    /// The mean of the points (approximate).
    pub fn centroid(&self) -> [f64; 3] {
        let m = self.pts.len() as f64;
        let mut c = [0.0; 3];
        for v in &self.pts {
            for a in 0..3 {
                c[a] += v[a] / m;
            }
        }
        c
    }
}

/// The plane `x_k = α + β x_(k+1) + γ x_(k+2)` fitted to a winding that is
/// not exactly planar and convex: `k` is the dominant axis of its Newell
/// normal, the plane passes through the mean of the points with the Newell
/// normal's slopes. Returns `(k, α, β, γ)`; the ideal polygon of such a
/// portal is its 2-D hull along `k` projected onto this plane (shared by the
/// baseline and the exact PVS).
pub(crate) fn fitted_plane(poly: &[[f64; 3]]) -> (usize, f64, f64, f64) {
    let k = dominant_axis(poly);
    let (j, l) = ((k + 1) % 3, (k + 2) % 3);
    let n = newell_normal(poly);
    let m = poly.len() as f64;
    let mut c = [0.0; 3];
    for v in poly {
        for a in 0..3 {
            c[a] += v[a] / m;
        }
    }
    let (beta, gamma) = if n[k] != 0.0 && (n[j] / n[k]).is_finite() && (n[l] / n[k]).is_finite() {
        (-n[j] / n[k], -n[l] / n[k])
    } else {
        (0.0, 0.0)
    };
    let mut alpha = c[k] - beta * c[j] - gamma * c[l];
    if !alpha.is_finite() {
        alpha = c[k];
    }
    (k, alpha, beta, gamma)
}

/// The plane function `g(x) = n·x − c`, with `n1 ≥ |n|₁`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Plane {
    pub n: [f64; 3],
    pub c: f64,
    pub n1: f64,
}

impl Plane {
    pub fn new(n: [f64; 3], c: f64) -> Plane {
        Plane {
            n,
            c,
            n1: up(n[0].abs() + n[1].abs() + n[2].abs()),
        }
    }

    pub fn flipped(self) -> Plane {
        Plane {
            n: [-self.n[0], -self.n[1], -self.n[2]],
            c: -self.c,
            n1: self.n1,
        }
    }

    /// `g(x)` in `f64` and a bound on its error.
    #[inline]
    fn eval(&self, x: [f64; 3]) -> (f64, f64) {
        let t0 = self.n[0] * x[0];
        let t1 = self.n[1] * x[1];
        let t2 = self.n[2] * x[2];
        let v = t0 + t1 + t2 - self.c;
        let mag = t0.abs() + t1.abs() + t2.abs() + self.c.abs();
        (v, mag * (4.0 * E) + TINY)
    }

    /// A margin such that `[v − m, v + m]` holds `g(q)` for every point `q`
    /// within `slack` of `x`, where `(v, err) = eval(x)`.
    #[inline]
    fn margin(&self, v: f64, err: f64, slack: f64) -> f64 {
        let ns = if slack == 0.0 {
            0.0
        } else {
            up(self.n1 * slack)
        };
        let sum = err + ns;
        sum + ((v.abs() + sum) * (4.0 * E) + TINY)
    }

    /// Bounds `(lo, hi)` of `g` over the region of `w` (`Q + C(thick)`).
    pub fn bounds(&self, w: &Winding) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let r = w.slack + w.thick;
        for &p in &w.pts {
            let (v, err) = self.eval(p);
            let m = self.margin(v, err, r);
            lo = lo.min(v - m);
            hi = hi.max(v + m);
        }
        (lo, hi)
    }

    /// A winding whose region contains the part of `w`'s region where
    /// `g ≥ theta`; `None` if that part is certainly empty. (A point `x + e`
    /// of `Q + C(thick)` with `g ≥ theta` has `g(x) ≥ theta − |n|₁ thick`, so
    /// `Q` is clipped at that lower threshold and `thick` kept.)
    #[cfg(test)]
    pub fn clip(&self, w: &Winding, theta: f64) -> Option<Winding> {
        self.clip_owned(w.clone(), theta)
    }

    /// A winding whose region contains the part of `w`'s region where
    /// `g ≥ theta` (see the tests' `clip`, which borrows); `None` if that
    /// part is certainly empty. Takes the winding by value, so that a
    /// winding kept whole is returned without a copy.
    pub fn clip_owned(&self, w: Winding, theta: f64) -> Option<Winding> {
        let theta = if w.thick == 0.0 {
            theta
        } else {
            down(theta - up(self.n1 * w.thick))
        };
        let n = w.pts.len();
        let mut upper: SmallVec<[f64; 16]> = SmallVec::with_capacity(n);
        let mut kept = 0;
        for &p in &w.pts {
            let (v, err) = self.eval(p);
            let u = v + self.margin(v, err, w.slack);
            if u >= theta {
                kept += 1;
            }
            upper.push(u);
        }
        if kept == 0 {
            return None;
        }
        if kept == n {
            return Some(w);
        }
        let keep = |i: usize| upper[i] >= theta;
        // The kept vertices must form one cyclic run; else keep everything.
        let starts: SmallVec<[usize; 4]> = (0..n)
            .filter(|&i| keep(i) && !keep((i + n - 1) % n))
            .collect();
        if starts.len() != 1 {
            return Some(w);
        }
        let s = starts[0];
        let mut out = Pts::new();
        let mut i = s;
        while keep(i) {
            out.push(w.pts[i]);
            i = (i + 1) % n;
        }
        let e = (i + n - 1) % n; // last kept
        let after = i; // first dropped after the run
        let before = (s + n - 1) % n; // last dropped before the run
        let mut r_max: f64 = 0.0;
        for (a, b) in [(e, after), (s, before)] {
            let (pa, pb) = (w.pts[a], w.pts[b]);
            let (ga, gb) = (upper[a], upper[b]);
            let num = (ga - theta) * (1.0 + 2.0 * E);
            let den = (ga - gb) * (1.0 - 2.0 * E);
            let t = if den > 0.0 {
                (num / den) * (1.0 + 2.0 * E) + TINY
            } else {
                1.0
            };
            if t >= 1.0 {
                out.push(pb);
            } else {
                let y = [
                    pa[0] + t * (pb[0] - pa[0]),
                    pa[1] + t * (pb[1] - pa[1]),
                    pa[2] + t * (pb[2] - pa[2]),
                ];
                let mag = (0..3)
                    .map(|k| pa[k].abs() + pb[k].abs())
                    .fold(0.0, f64::max);
                r_max = r_max.max(mag * (4.0 * E) + TINY);
                out.push(y);
            }
        }
        Some(Winding {
            pts: out,
            slack: if r_max == 0.0 {
                w.slack
            } else {
                up(w.slack + r_max)
            },
            thick: w.thick,
        })
    }
}

/// A separating plane for a source and a pass: the source lies where
/// `g ≤ m_p + overlap` and the pass where `g ≥ m_p`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Separator {
    pub plane: Plane,
    pub m_p: f64,
    pub overlap: f64,
}

/// A direction `u` along which the pass lies strictly beyond the source:
/// `u·p − u·s ≥ gap > 0`, with `u·p ≥ min_p`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Direction {
    pub plane: Plane,
    pub gap: f64,
    pub min_p: f64,
}

/// The separators and directions of a source and a pass.
#[derive(Debug, Clone, Default)]
pub(crate) struct Separation {
    pub separators: Vec<Separator>,
    pub directions: SmallVec<[Direction; 3]>,
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Relative tolerance for accepting a plane whose verified bounds overlap by
/// rounding only (the overlap is then paid for through a [`Direction`]).
const ACCEPT: f64 = 1e-9;

impl Separation {
    /// The separators of `source` and `pass` (Quake's: planes through an
    /// edge of one and a vertex of the other, plus the planes of both), each
    /// verified with bounds, and up to three separating directions.
    pub fn new(source: &Winding, pass: &Winding) -> Separation {
        Separation::build(source, pass, true)
    }

    /// The planes of `source` and `pass` only (when they separate), and the
    /// directions: Quake's cheap clip, valid in the same way.
    pub fn planes(source: &Winding, pass: &Winding) -> Separation {
        Separation::build(source, pass, false)
    }

    fn build(source: &Winding, pass: &Winding, edges: bool) -> Separation {
        let scale = source.scale().max(pass.scale()).max(TINY);
        let mut out = Separation::default();
        let try_plane = |n: [f64; 3], c: f64, out: &mut Separation| {
            if n == [0.0; 3] || !(n[0].is_finite() && n[1].is_finite() && n[2].is_finite()) {
                return;
            }
            let plane = Plane::new(n, c);
            if !plane.c.is_finite() || plane.n1 == 0.0 || !plane.n1.is_finite() {
                return;
            }
            let tol = ACCEPT * plane.n1 * scale;
            // A quick test on the raw values, stopping as soon as neither
            // order can hold (rejecting a plane only keeps more; the
            // verified bounds below decide acceptance).
            let raw = |p: [f64; 3]| dot(plane.n, p) - plane.c;
            let (mut rls, mut rhs) = (f64::INFINITY, f64::NEG_INFINITY);
            for &p in &source.pts {
                let v = raw(p);
                rls = rls.min(v);
                rhs = rhs.max(v);
            }
            let (mut below, mut above) = (true, true);
            for &p in &pass.pts {
                let v = raw(p);
                below &= rhs <= v + tol;
                above &= rls >= v - tol;
                if !(below || above) {
                    return;
                }
            }
            let (ls, hs) = plane.bounds(source);
            let (lp, hp) = plane.bounds(pass);
            let (plane, m_s, m_p) = if hs <= lp + tol {
                (plane, hs, lp)
            } else if ls >= hp - tol {
                (plane.flipped(), -ls, -hp)
            } else {
                return;
            };
            let overlap = if m_s >= m_p { up(m_s - m_p) } else { 0.0 };
            out.separators.push(Separator {
                plane,
                m_p,
                overlap,
            });
        };
        if edges {
            for (a, b) in [(source, pass), (pass, source)] {
                let n = a.pts.len();
                if n < 2 {
                    continue;
                }
                for i in 0..n {
                    let p0 = a.pts[i];
                    let p1 = a.pts[(i + 1) % n];
                    if p0 == p1 {
                        continue;
                    }
                    let e = sub(p1, p0);
                    for &v in &b.pts {
                        let nrm = cross(e, sub(v, p0));
                        try_plane(nrm, dot(nrm, p0), &mut out);
                    }
                }
            }
        }
        let ns = newell_normal(&source.pts);
        let np = newell_normal(&pass.pts);
        for (nrm, w) in [(ns, source), (np, pass)] {
            let c = dot(nrm, w.centroid());
            try_plane(nrm, c, &mut out);
        }
        let d = sub(pass.centroid(), source.centroid());
        for u in [ns, np, d] {
            if u == [0.0; 3] || !u.iter().all(|x| x.is_finite()) {
                continue;
            }
            let plane = Plane::new(u, 0.0);
            let (ls, hs) = plane.bounds(source);
            let (lp, hp) = plane.bounds(pass);
            let dir = if lp > hs {
                Direction {
                    plane,
                    gap: down(lp - hs),
                    min_p: lp,
                }
            } else if ls > hp {
                Direction {
                    plane: plane.flipped(),
                    gap: down(ls - hp),
                    min_p: -hp,
                }
            } else {
                continue;
            };
            if dir.gap > 0.0 && dir.gap.is_finite() {
                out.directions.push(dir);
            }
        }
        out
    }

    /// Clips `target` to where sight lines through the source and then the
    /// pass can meet it; `None` if nowhere.
    pub fn clip(&self, target: &Winding) -> Option<Winding> {
        // μ bound: t − p = μ (p − s) with μ ≤ (max_T u − min_P u) / gap.
        let mut mu = f64::INFINITY;
        for d in &self.directions {
            let (_, ht) = d.plane.bounds(target);
            let num = up(ht - d.min_p);
            if num < 0.0 {
                // The target lies before the pass along u: no sight line.
                return None;
            }
            mu = mu.min(up(num / d.gap));
        }
        let mut w = target.clone();
        for s in &self.separators {
            let theta = if s.overlap == 0.0 {
                s.m_p
            } else if mu.is_finite() {
                down(s.m_p - up(mu * s.overlap))
            } else {
                continue;
            };
            if !theta.is_finite() {
                continue;
            }
            w = s.plane.clip_owned(w, theta)?;
        }
        Some(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y0: f64, y1: f64, z0: f64, z1: f64) -> Winding {
        Winding {
            pts: [[x, y0, z0], [x, y1, z0], [x, y1, z1], [x, y0, z1]]
                .into_iter()
                .collect(),
            slack: 0.0,
            thick: 0.0,
        }
    }

    #[test]
    fn aligned_doorways_keep_the_grazing_line() {
        // Three doorways whose only common sight lines lie in y = 1.
        let s = square(0.0, 0.0, 1.0, 0.0, 1.0);
        let p = square(1.0, 1.0, 2.0, 0.0, 1.0);
        let t = square(2.0, 0.0, 1.0, 0.0, 1.0);
        let sep = Separation::new(&s, &p);
        let r = sep.clip(&t).expect("the plane y = 1 still sees through");
        // The clipped target hugs y = 1.
        for q in &r.pts {
            assert!(q[1] >= 1.0 - 1e-9, "{q:?}");
        }
        // A target beyond the plane y = 1 by a clear margin is cut.
        let t2 = square(2.0, -2.0, 0.5, 0.0, 1.0);
        assert!(sep.clip(&t2).is_none());
    }

    #[test]
    fn clip_half() {
        let w = square(0.0, 0.0, 2.0, 0.0, 2.0);
        let pl = Plane::new([0.0, 1.0, 0.0], 1.0);
        let c = pl.clip(&w, 0.0).unwrap();
        let (lo, hi) = pl.bounds(&c);
        assert!(lo >= -1e-12 && hi <= 1.0 + 1e-12, "{lo} {hi}");
        assert!(pl.clip(&w, 1.5).is_none());
    }
}
