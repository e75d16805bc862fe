//! The exact PVS: a depth-first walk over portal sequences per source cell.
//!
//! # What "visible" means
//!
//! Cell `B` is visible from cell `A` when some line crosses the portals of a
//! chain of distinct cells `A = c_0, c_1, …, c_k = B` — portal `P_i` between
//! `c_i` and `c_(i+1)` — *in order*, each one *forward* (from `c_i`'s side of
//! its plane to `c_(i+1)`'s) at a point of the closed polygon. This is the
//! closed-set convention: lines grazing portal edges count (three doorways
//! aligned so that only lines in one plane pass see each other), lines that
//! lie in a portal's plane do not pass through it (they run along the wall;
//! the baseline may keep them). A segment between two points of `A` and `B`
//! that leaves and enters cells only through portal interiors is such a
//! line, so every sampled sight line is reported visible.
//!
//! # Ordering
//!
//! The Plücker constraints of a portal only say that the line crosses its
//! plane forward inside the polygon; they do not order the crossings. A
//! forward line crosses each portal's plane once. Its crossing `x_(i+1)` of
//! `P_(i+1)` comes at or after its crossing `x_i` of `P_i` iff `x_(i+1)` lies
//! in the closed front half-space of `P_i`'s plane (the plane's function is
//! zero at `x_i` and grows along the line). So each new portal is clipped to
//! the front of the previous portal's plane ([`super::sight::clip_step`]);
//! consecutive crossings are then ordered, hence all of them. The clip adds
//! one edge on the line where the two planes meet, whose Plücker row is
//! exact in big integers from the two planes. (A cell is convex and both
//! portals lie on its boundary, so for exact input the clip removes
//! nothing; real portal files are not exact.) A portal with no vertex
//! strictly in front of the previous plane (coplanar portals of one wall,
//! or portals touching along the planes' common line) is not passed: a line
//! would have to cross both planes at one point of that line.
//!
//! # The walk
//!
//! For a source cell, every portal of it starts a sequence; a sequence is
//! extended through each portal of its last cell into a cell not yet on it,
//! while a line passes every portal so far in order. The decision for an
//! extension, cheapest first:
//!
//! 1. the parent's witness line, if it also passes the new portal (checked
//!    exactly: [`super::sight::passes`]);
//! 2. two cheap candidate lines (through the first portal's centre, or the
//!    parent witness's point on it, and the new portal's centre), checked
//!    exactly on every portal of the sequence;
//! 3. the cone of the sequence ([`super::cone::Cone`]): the parent's cone,
//!    built once per parent and shared by its children, cloned with the
//!    new rows inserted (rebuilt when the parent's cone has a lineality
//!    line), then [`super::cone::Cone::decide`]. Its candidate points give
//!    witness lines, checked exactly; when none passes (cones of lower
//!    dimension, whose lines a rounded construction rarely hits), the
//!    witness is kept as an `f64` construction and marked inexact.
//!
//! With pruning ([`super::pvs::Prune`]; by default the baseline's cheap
//! per-portal supersets `might`, or the full baseline) the walk never
//! enters a cell outside the bound of `A`, never enters a portal whose
//! bound adds no cell not yet found (a line through a sequence passes every
//! suffix of it, so the subtree below a portal sees only what the portal
//! reaches as a source), and stops when every cell of `A`'s bound is found.
//! The bounds are conservative, so this prunes only what is truly hidden;
//! the result is the same without it, only slower.
//!
//! Sources run in parallel (rayon); each source's walk is sequential and
//! deterministic, so the result (and every witness) does not depend on the
//! number of threads.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use num_bigint::BigInt;
use rayon::prelude::*;

use super::cone::{Cone, Decision};
use super::sight::{self, centroid, line_points, passes, Geometry, Row, Step, V3};
use super::Model;

/// A witness of a visible pair: the portal sequence and a line through it.
#[derive(Debug, Clone, PartialEq)]
pub struct Witness {
    /// The source cell.
    pub from: usize,
    /// The visible cell.
    pub to: usize,
    /// The portals crossed, in order (ids in input order).
    pub portals: Vec<usize>,
    /// Two points of the line, directed from `from` to `to`.
    pub line: [[f64; 3]; 2],
    /// Whether the line was checked exactly to cross every portal forward,
    /// in order (false: an `f64` construction near such lines; the pair is
    /// visible all the same).
    pub exact: bool,
}

/// The exact PVS of some source cells.
#[derive(Debug, Clone)]
pub(crate) struct ExactRun {
    /// Per source (in the order given): the visible cells, sorted.
    pub visible: Vec<Vec<usize>>,
    /// Per source: witnesses for every visible cell but itself, by cell.
    pub witnesses: Vec<Vec<Witness>>,
    pub sequences: u64,
}

/// Baseline bounds used for pruning.
pub(crate) struct Bounds {
    /// Per cell: the baseline PVS (sorted).
    pub pvs: Vec<Vec<usize>>,
    /// Per directed portal (`2 p`: into `cells[1]`; `2 p + 1`: into
    /// `cells[0]`): the cells the baseline reaches through it, sorted.
    pub reach: Vec<Vec<u32>>,
}

struct Ctx<'a> {
    model: &'a Model,
    geom: &'a Geometry,
    bounds: Option<&'a Bounds>,
}

/// One level of the walk.
struct Level {
    step: Step,
    /// The witness line through the sequence up to here, and its exact
    /// Plücker vector, and whether it was verified.
    line: [[f64; 3]; 2],
    pi: [BigInt; 6],
    exact: bool,
    /// The cone of the sequence up to here, built on demand.
    cone: Option<Cone>,
}

/// Whether all planes of `steps` contain one line (possibly at infinity,
/// for parallel planes); its Plücker vector. A line `(u, m)` lies in the
/// plane `n · x = c` iff `n · u = 0` and `n × m + c u = 0`.
fn common_line(steps: &[&Step]) -> Option<[BigInt; 6]> {
    let (a, b) = (steps[0], steps[1]);
    let u: V3 = cross(&a.n, &b.n);
    let m: V3 = [
        &b.c * &a.n[0] - &a.c * &b.n[0],
        &b.c * &a.n[1] - &a.c * &b.n[1],
        &b.c * &a.n[2] - &a.c * &b.n[2],
    ];
    if u.iter().chain(m.iter()).all(num_traits::Zero::is_zero) {
        return None;
    }
    for s in &steps[2..] {
        if !num_traits::Zero::is_zero(&sight::dot3(&s.n, &u)) {
            return None;
        }
        let nm = cross(&s.n, &m);
        if (0..3).any(|k| !num_traits::Zero::is_zero(&(&nm[k] + &s.c * &u[k]))) {
            return None;
        }
    }
    Some(sight::pi_of(&u, &m))
}

fn cross(a: &V3, b: &V3) -> V3 {
    [
        &a[1] * &b[2] - &a[2] * &b[1],
        &a[2] * &b[0] - &a[0] * &b[2],
        &a[0] * &b[1] - &a[1] * &b[0],
    ]
}

pub(crate) fn build_cone(steps: &[&Step], grid: i64) -> Option<Cone> {
    let mut rows: Vec<Arc<Row>> = Vec::new();
    let mut tags = Vec::new();
    for (i, s) in steps.iter().enumerate() {
        for r in &s.rows {
            rows.push(r.clone());
            tags.push(i as u16);
        }
    }
    Cone::build(rows, tags, common_line(steps), grid)
}

impl Ctx<'_> {
    fn check_all(&self, levels: &[Level], step: &Step, line: [[f64; 3]; 2]) -> Option<[BigInt; 6]> {
        if line[0] == line[1] || !line.iter().flatten().all(|v| v.is_finite()) {
            return None;
        }
        let pi = self.geom.pi_real(line[0], line[1]);
        if sight::is_point(&pi) {
            return None;
        }
        if levels.iter().all(|l| passes(&pi, &l.step)) && passes(&pi, step) {
            Some(pi)
        } else {
            None
        }
    }

    /// Decides the extension of `levels` by `step`; on success the witness.
    fn extend(
        &self,
        levels: &mut [Level],
        step: &Step,
    ) -> Option<([[f64; 3]; 2], [BigInt; 6], bool)> {
        let last = levels.last().expect("a sequence has a first portal");
        // 1. the parent's witness
        if last.exact && passes(&last.pi, step) {
            return Some((last.line, last.pi.clone(), true));
        }
        // 2. cheap candidates
        let c_new = centroid(&step.verts);
        let first = &levels[0].step;
        for a in [centroid(&first.verts), last.line[0]] {
            let line = [a, c_new];
            if let Some(pi) = self.check_all(levels, step, line) {
                return Some((line, pi, true));
            }
        }
        // 3. the cone
        let n = levels.len();
        if levels[n - 1].cone.is_none() && n >= 2 {
            let steps: Vec<&Step> = levels.iter().map(|l| &l.step).collect();
            levels[n - 1].cone = build_cone(&steps, self.geom.grid);
        }
        let cone = match levels[n - 1].cone.as_ref() {
            Some(parent) if !parent.has_lineality() => parent.extended(&step.rows, n as u16),
            _ => {
                let mut steps: Vec<&Step> = levels.iter().map(|l| &l.step).collect();
                steps.push(step);
                build_cone(&steps, self.geom.grid)?
            }
        };
        match cone.decide() {
            Decision::Hidden => None,
            Decision::Visible(points, tights) => {
                let mut fallback = None;
                for x in &points {
                    if let Some(line) = line_points(x, first, step) {
                        if let Some(pi) = self.check_all(levels, step, line) {
                            return Some((line, pi, true));
                        }
                        fallback.get_or_insert(line);
                    }
                }
                // Snap to portal vertices met by a candidate.
                for t in &tights {
                    if let Some(line) = self.snap(levels, step, t) {
                        if let Some(pi) = self.check_all(levels, step, line) {
                            return Some((line, pi, true));
                        }
                    }
                }
                let line = fallback.unwrap_or([centroid(&first.verts), c_new]);
                let pi = self.geom.pi_real(line[0], line[1]);
                Some((line, pi, false))
            }
        }
    }

    /// A line through two exact portal vertices that a candidate with tight
    /// rows `tight` passes (both edges at the vertex tight).
    fn snap(&self, levels: &[Level], step: &Step, tight: &[u32]) -> Option<[[f64; 3]; 2]> {
        let mut pts: Vec<[f64; 3]> = Vec::new();
        let mut offset = 0u32;
        let steps = levels.iter().map(|l| &l.step).chain(std::iter::once(step));
        for s in steps {
            let m = s.rows.len();
            let is_tight = |i: usize| tight.binary_search(&(offset + i as u32)).is_ok();
            for i in 0..m {
                let j = (i + 1) % m;
                if let (Some(a), Some(b)) = (s.edge_of[i], s.edge_of[j]) {
                    if is_tight(i)
                        && is_tight(j)
                        && (a + 1) % self.geom.portals[s.portal].verts.len() == b
                    {
                        let v = self.geom.portals[s.portal].approx[b];
                        if !pts.contains(&v) {
                            pts.push(v);
                        }
                    }
                }
            }
            offset += m as u32;
        }
        if pts.len() >= 2 {
            Some([pts[0], pts[pts.len() - 1]])
        } else {
            None
        }
    }

    /// The walk from one source cell.
    fn source(&self, a: usize, sequences: &AtomicU64) -> (Vec<usize>, Vec<Witness>) {
        let cells = self.model.cells;
        let mut seen = vec![false; cells];
        let mut on_path = vec![false; cells];
        let mut witness: Vec<Option<Witness>> = vec![None; cells];
        seen[a] = true;
        on_path[a] = true;
        let allowed: Option<Vec<bool>> = self.bounds.map(|b| {
            let mut v = vec![false; cells];
            for &c in &b.pvs[a] {
                v[c] = true;
            }
            v
        });
        let mut remaining = self.bounds.map(|b| b.pvs[a].len() - 1);
        let mut count = 0u64;
        let mut path_portals: Vec<usize> = Vec::new();
        for &(p0, c1) in self.model.neighbors(a) {
            if remaining == Some(0) {
                break;
            }
            let Some(step0) = self.geom.step(self.model, p0, c1) else {
                continue;
            };
            count += 1;
            let (line, pi) = first_line(self.geom, step0);
            path_portals.clear();
            path_portals.push(p0);
            let w_exact = passes(&pi, step0);
            if !seen[c1] {
                seen[c1] = true;
                if let Some(r) = remaining.as_mut() {
                    *r -= 1;
                }
            }
            record(&mut witness, a, c1, &path_portals, line, w_exact);
            let mut levels = vec![Level {
                step: step0.clone(),
                line,
                pi,
                exact: w_exact,
                cone: None,
            }];
            on_path[c1] = true;
            // Explicit stack of neighbour cursors.
            let mut cursor: Vec<usize> = vec![0];
            while let Some(top) = cursor.last_mut() {
                if remaining == Some(0) {
                    break;
                }
                let cur = levels.last().expect("in step").step.into;
                let nb = self.model.neighbors(cur);
                if *top == nb.len() {
                    cursor.pop();
                    let l = levels.pop().expect("level");
                    on_path[l.step.into] = false;
                    path_portals.pop();
                    continue;
                }
                let (p, next) = nb[*top];
                *top += 1;
                if on_path[next] {
                    continue;
                }
                if let Some(al) = &allowed {
                    if !al[next] {
                        continue;
                    }
                    let b = self.bounds.expect("bounds");
                    let d = if self.model.portals[p].cells[1] == next {
                        2 * p
                    } else {
                        2 * p + 1
                    };
                    let fresh = !seen[next]
                        || b.reach[d]
                            .iter()
                            .any(|&c| al[c as usize] && !seen[c as usize]);
                    if !fresh {
                        continue;
                    }
                }
                let Some(base) = self.geom.step(self.model, p, next) else {
                    continue;
                };
                let prev = &levels.last().expect("level").step;
                let Some(step) = sight::clip_step(self.geom, prev, base) else {
                    continue;
                };
                count += 1;
                let Some((line, pi, exact)) = self.extend(&mut levels, &step) else {
                    continue;
                };
                path_portals.push(p);
                if !seen[next] {
                    seen[next] = true;
                    if let Some(r) = remaining.as_mut() {
                        *r -= 1;
                    }
                }
                record(&mut witness, a, next, &path_portals, line, exact);
                on_path[next] = true;
                levels.push(Level {
                    step,
                    line,
                    pi,
                    exact,
                    cone: None,
                });
                cursor.push(0);
            }
            for l in levels.drain(..) {
                on_path[l.step.into] = false;
            }
            on_path[a] = true;
        }
        sequences.fetch_add(count, Ordering::Relaxed);
        let visible: Vec<usize> = (0..cells).filter(|&c| seen[c]).collect();
        let ws: Vec<Witness> = witness.into_iter().flatten().collect();
        (visible, ws)
    }
}

/// Keeps the first witness of a pair, or the first exact one.
fn record(
    witness: &mut [Option<Witness>],
    a: usize,
    b: usize,
    portals: &[usize],
    line: [[f64; 3]; 2],
    exact: bool,
) {
    let better = match &witness[b] {
        None => true,
        Some(w) => !w.exact && exact,
    };
    if better {
        witness[b] = Some(Witness {
            from: a,
            to: b,
            portals: portals.to_vec(),
            line,
            exact,
        });
    }
}

/// A line through the first portal: through a vertex along the normal,
/// slightly turned toward the centre (construction; checked by the caller).
fn first_line(geom: &Geometry, step: &Step) -> ([[f64; 3]; 2], [BigInt; 6]) {
    let c = centroid(&step.verts);
    let n = step.nf;
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let scale = step
        .verts
        .iter()
        .flat_map(|v| v.iter())
        .fold(1.0f64, |m, &x| m.max(x.abs()));
    let s = scale / len;
    let line = [
        [c[0] - n[0] * s, c[1] - n[1] * s, c[2] - n[2] * s],
        [c[0] + n[0] * s, c[1] + n[1] * s, c[2] + n[2] * s],
    ];
    let pi = geom.pi_real(line[0], line[1]);
    (line, pi)
}

/// The exact PVS of `sources` (all cells when `None`).
pub(crate) fn run(
    model: &Model,
    bounds: Option<&Bounds>,
    sources: &[usize],
    progress: Option<&(dyn Fn() + Sync)>,
) -> ExactRun {
    let geom = Geometry::new(model);
    let ctx = Ctx {
        model,
        geom: &geom,
        bounds,
    };
    let sequences = AtomicU64::new(0);
    let out: Vec<(Vec<usize>, Vec<Witness>)> = sources
        .par_iter()
        .map(|&a| {
            let r = ctx.source(a, &sequences);
            if let Some(f) = progress {
                f();
            }
            r
        })
        .collect();
    let (visible, witnesses) = out.into_iter().unzip();
    ExactRun {
        visible,
        witnesses,
        sequences: sequences.into_inner(),
    }
}
