//! Sampled sight lines, followed through the cells exactly.
//!
//! The exact walk ([`super::exact_pvs`]) from a directed portal `d` stops
//! searching once every cell its bound allows has an exact witness, so
//! the sooner the reachable cells have one, the less it searches: on
//! `lqdm13_a3.prt`, with every reachable cell known in advance, it explores
//! 37% fewer sequences, and on `start.prt` 76% fewer. Before the walk
//! starts, [`Tracer::aim`] draws lines from random points of `d` to random
//! points of every portal into every cell still sought (near ones first,
//! until too many lines find nothing: [`MISSES`]), and [`Tracer::follow`] takes each
//! line through the cells: in each cell it finds the portal the line leaves
//! by, forward, at a point of its polygon clipped to the front of the
//! previous portal's plane (the walk's [`sight::clip_step`], so the
//! crossings come in order), decided exactly (the `f64` filter
//! [`sight::passes_filtered`], then [`sight::passes_in`] in big integers). A
//! cell is convex, so a line leaves it once: the first portal that passes
//! is the only one (real portal files are not exactly convex; any portal
//! that passes gives a valid sequence all the same). Every cell entered gets
//! an exact witness: the portals so far and the line.
//!
//! The lines depend only on `d`, the targets (the cells of the walk's root
//! bound) and a seed from `d`, so the witnesses they give do not depend on
//! threads, schedule or shards.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::Arc;

use num_bigint::BigInt;

use super::exact_pvs::directed;
use super::pvs::Lines;
use super::sight::{self, passes_in, ClipCache, Geometry, LineF, Step};
use super::Model;
use crate::generate::SplitMix64;

/// What the tracer reports to, and asks of, the walk it serves.
pub(crate) trait Sink {
    /// Whether `cell` still wants a witness.
    fn sought(&self, cell: usize) -> bool;
    /// `cell` is entered by the line through `line`, crossing `portals`
    /// (ids, in order) forward in order (checked exactly). Returns whether
    /// the cell was sought.
    fn found(&mut self, cell: usize, portals: &[usize], line: [[f64; 3]; 2]) -> bool;
}

/// Lines drawn to each portal of each cell sought.
const LINES_PER_PORTAL: usize = 2;

/// A walk stops drawing lines once more than `MISSES + MISSES_PER_HIT ·
/// hits` of them found no cell sought (`hits`: those that did). Near
/// targets come first and are mostly visible; where the bounds are loose
/// (generated buildings: 230 cells bound a reach of 25 on average), most
/// far targets are hidden, and the lines would cost more than the search
/// they save.
const MISSES: usize = 32;
/// See [`MISSES`].
const MISSES_PER_HIT: usize = 32;

/// Follows sampled lines through a model's cells (one per walk; the
/// clipped portals come from the run's [`ClipCache`]).
pub(crate) struct Tracer<'a> {
    model: &'a Model,
    geom: &'a Geometry,
    lines: Lines,
    /// The run's clipped steps.
    clips: &'a ClipCache,
    /// Per cell, a point to order targets by ([`cell_centres`]).
    centres: &'a [[f64; 3]],
    portals: Vec<usize>,
    cells: Vec<usize>,
}

/// A random point of the convex polygon `verts`: uniform in a random
/// triangle of the fan from the first vertex (so uniform over
/// rectangles); the centroid of fewer than three vertices.
fn point_in(verts: &[[f64; 3]], rng: &mut SplitMix64) -> [f64; 3] {
    let n = verts.len();
    if n < 3 {
        return sight::centroid(verts);
    }
    let i = rng.range_inclusive(1, n - 2);
    let (mut s, mut t) = (rng.next_f64(), rng.next_f64());
    if s + t > 1.0 {
        (s, t) = (1.0 - s, 1.0 - t);
    }
    let (o, a, b) = (verts[0], verts[i], verts[i + 1]);
    [0, 1, 2].map(|k| o[k] + s * (a[k] - o[k]) + t * (b[k] - o[k]))
}

/// Per cell, the mean of its portals' vertex means (the origin for a cell
/// without portals): where [`Tracer::aim`] takes a cell to be.
pub(crate) fn cell_centres(model: &Model) -> Vec<[f64; 3]> {
    let mut sum = vec![([0.0; 3], 0usize); model.cells];
    for p in &model.portals {
        let c = sight::centroid(&p.polygon);
        for &cell in &p.cells {
            let (s, n) = &mut sum[cell];
            for k in 0..3 {
                s[k] += c[k];
            }
            *n += 1;
        }
    }
    sum.into_iter()
        .map(|(s, n)| s.map(|x| x / n.max(1) as f64))
        .collect()
}

fn dist2(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]) * (a[k] - b[k])).sum()
}

impl<'a> Tracer<'a> {
    /// A tracer for walks on `model` under convention `lines`, clipping
    /// with `clips`; `centres` are the cells' [`cell_centres`].
    pub(crate) fn new(
        model: &'a Model,
        geom: &'a Geometry,
        clips: &'a ClipCache,
        lines: Lines,
        centres: &'a [[f64; 3]],
    ) -> Tracer<'a> {
        Tracer {
            model,
            geom,
            lines,
            clips,
            centres,
            portals: Vec::new(),
            cells: Vec::new(),
        }
    }

    /// Draws [`LINES_PER_PORTAL`] lines from random points of directed
    /// portal `d` to random points of each usable portal into each of
    /// `targets` (cells near `d` first) and follows them
    /// ([`Tracer::follow`]), until the budget of lines that find nothing
    /// ([`MISSES`]) is spent. A target that `sink` no longer seeks when its
    /// turn comes is skipped. Returns how many lines were followed.
    pub(crate) fn aim(&mut self, d: usize, targets: &[u32], sink: &mut dyn Sink) -> usize {
        let geom = self.geom;
        let Some(first) = geom.steps[d].as_ref() else {
            return 0;
        };
        let from = sight::centroid(&first.verts);
        let (into, behind) = {
            let c = self.model.portals[d / 2].cells;
            if d % 2 == 0 {
                (c[1], c[0])
            } else {
                (c[0], c[1])
            }
        };
        // Nearest first, by the squared distance to the cells' centres (as
        // bits: the order of non-negative `f64`s), then by cell: a total
        // order. A heap, as the budget often ends the lines early.
        let mut near: BinaryHeap<Reverse<(u64, u32)>> = targets
            .iter()
            .filter(|&&c| c as usize != into && c as usize != behind)
            .map(|&c| Reverse((dist2(from, self.centres[c as usize]).to_bits(), c)))
            .collect();
        let mut rng = SplitMix64::new(0xA076_1D64_78BD_642F ^ d as u64);
        let nf = first.nf;
        let (mut followed, mut hits) = (0, 0);
        while let Some(Reverse((_, c))) = near.pop() {
            for &(q, _) in self.model.neighbors(c as usize) {
                let Some(to) = geom.steps[directed(self.model, q, c as usize)].as_ref() else {
                    continue;
                };
                let to = &to.verts;
                for _ in 0..LINES_PER_PORTAL {
                    if !sink.sought(c as usize) {
                        break;
                    }
                    if followed - hits > MISSES + MISSES_PER_HIT * hits {
                        return followed;
                    }
                    let a = point_in(&first.verts, &mut rng);
                    let b = point_in(to, &mut rng);
                    let forward = (0..3).map(|k| (b[k] - a[k]) * nf[k]).sum::<f64>() > 0.0;
                    if forward {
                        followed += 1;
                        hits += usize::from(self.follow(d, [a, b], sink) > 0);
                    }
                }
            }
        }
        followed
    }

    /// Follows the line through `line` (two distinct finite points) from
    /// directed portal `d` through the cells, while it passes a portal of
    /// the cell it is in into a cell not yet on its path, and reports each
    /// cell entered after `d`'s to `sink` ([`Sink::found`]). Returns how
    /// many of them `sink` sought.
    pub(crate) fn follow(&mut self, d: usize, line: [[f64; 3]; 2], sink: &mut dyn Sink) -> usize {
        let (geom, lines) = (self.geom, self.lines);
        let Some(first) = geom.steps[d].as_ref() else {
            return 0;
        };
        let Some(lf) = LineF::of(line[0], line[1]) else {
            return 0;
        };
        let mut pi: Option<[BigInt; 6]> = None;
        let passes =
            |step: &Step, pi: &mut Option<[BigInt; 6]>| match sight::passes_filtered(&lf, step) {
                Some(v) => v,
                None => passes_in(
                    pi.get_or_insert_with(|| geom.pi_real(line[0], line[1])),
                    step,
                    lines,
                ),
            };
        if !passes(first, &mut pi) {
            return 0;
        }
        let behind = self.model.portals[d / 2].other(first.into);
        self.portals.clear();
        self.portals.push(d / 2);
        self.cells.clear();
        self.cells.extend([behind, first.into]);
        let mut prev_d = d;
        let mut prev: Arc<Step> = first.clone();
        let mut sought = 0;
        loop {
            let cur = *self.cells.last().expect("a cell");
            let mut next = None;
            for &(p, c) in self.model.neighbors(cur) {
                if self.cells.contains(&c) {
                    continue;
                }
                let dn = directed(self.model, p, c);
                let Some(base) = geom.steps[dn].as_ref() else {
                    continue;
                };
                // The clipped polygon lies in the portal's.
                if sight::passes_filtered(&lf, base) == Some(false) {
                    continue;
                }
                let Some(step) = self.clips.get(geom, prev_d, &prev, dn) else {
                    continue;
                };
                if passes(&step, &mut pi) {
                    next = Some((p, c, dn, step));
                    break;
                }
            }
            let Some((p, c, dn, step)) = next else {
                return sought;
            };
            self.portals.push(p);
            self.cells.push(c);
            sought += usize::from(sink.found(c, &self.portals, line));
            prev_d = dn;
            prev = step;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cells::building::{self, Building, BuildingOptions};

    /// Collects what a tracer reports.
    #[derive(Default)]
    struct Log(Vec<(usize, Vec<usize>)>);

    impl Sink for Log {
        fn sought(&self, _: usize) -> bool {
            true
        }
        fn found(&mut self, cell: usize, portals: &[usize], _: [[f64; 3]; 2]) -> bool {
            self.0.push((cell, portals.to_vec()));
            true
        }
    }

    /// The cells the ray from `a` along `u` enters after `start`, through
    /// portal interiors, walking the building's boxes; `None` when it comes
    /// within `1e-9` of a box edge or a portal's edge.
    fn box_walk(b: &Building, start: usize, mut a: [f64; 3], u: [f64; 3]) -> Option<Vec<usize>> {
        const EPS: f64 = 1e-9;
        let mut cur = start;
        let mut out = Vec::new();
        loop {
            let bx = b.boxes[cur];
            let mut ts: Vec<(f64, usize)> = (0..3)
                .filter(|&k| u[k] != 0.0)
                .map(|k| {
                    let face = if u[k] > 0.0 { bx[1][k] } else { bx[0][k] };
                    ((face - a[k]) / u[k], k)
                })
                .collect();
            ts.sort_by(|x, y| x.0.total_cmp(&y.0));
            let (t, axis) = ts[0];
            if ts.len() > 1 && ts[1].0 - t < EPS {
                return None;
            }
            let q = [a[0] + t * u[0], a[1] + t * u[1], a[2] + t * u[2]];
            let mut next = None;
            for &(p, c) in b.model.neighbors(cur) {
                let poly = &b.model.portals[p].polygon;
                if poly.iter().any(|v| v[axis] != q[axis]) && (poly[0][axis] - q[axis]).abs() > EPS
                {
                    continue;
                }
                let inside = (0..3).filter(|&k| k != axis).all(|k| {
                    let lo = poly.iter().map(|v| v[k]).fold(f64::INFINITY, f64::min);
                    let hi = poly.iter().map(|v| v[k]).fold(f64::NEG_INFINITY, f64::max);
                    q[k] > lo && q[k] < hi
                });
                let near = (0..3)
                    .filter(|&k| k != axis)
                    .any(|k| poly.iter().any(|v| (v[k] - q[k]).abs() < EPS));
                if near {
                    return None;
                }
                if inside && !out.contains(&c) && c != start {
                    next = Some(c);
                }
            }
            let Some(c) = next else {
                return Some(out);
            };
            out.push(c);
            cur = c;
            a = q;
        }
    }

    /// Lines followed through a generated building enter exactly the cells
    /// that walking its boxes finds, and every one is reported with the
    /// portals it crossed. (Random lines miss portal edges, so both
    /// conventions agree with the boxes.)
    #[test]
    fn followed_lines_enter_the_cells_the_boxes_give() {
        let b = building::generate(&BuildingOptions {
            rooms: 40,
            floors: 2,
            seed: 11,
        })
        .unwrap();
        let m = &b.model;
        let geom = Geometry::new(m);
        let centres = cell_centres(m);
        let mut rng = SplitMix64::new(3);
        let (mut compared, mut long) = (0, 0);
        for d in 0..2 * m.portals.len() {
            let Some(first) = geom.steps[d].as_ref() else {
                continue;
            };
            let lines = if d % 2 == 0 {
                Lines::Closed
            } else {
                Lines::Open
            };
            let clips = ClipCache::new(&geom);
            let mut tracer = Tracer::new(m, &geom, &clips, lines, &centres);
            // Portals two cells on, to aim at.
            let mut aims = Vec::new();
            for &(_, c) in m.neighbors(first.into) {
                aims.extend(m.neighbors(c).iter().map(|&(q, _)| q));
            }
            for i in 0..40 {
                let a = point_in(&first.verts, &mut rng);
                let mut u = [0.0; 3];
                if i % 2 == 0 {
                    let q = aims[rng.range_inclusive(0, aims.len() - 1)];
                    let t = point_in(&m.portals[q].polygon, &mut rng);
                    u = [t[0] - a[0], t[1] - a[1], t[2] - a[2]];
                } else {
                    for x in &mut u {
                        *x = rng.uniform(-1.0, 1.0);
                    }
                }
                if (0..3).map(|k| u[k] * first.nf[k]).sum::<f64>() < 0.0 {
                    u = u.map(|x| -x);
                }
                let Some(truth) = box_walk(&b, first.into, a, u) else {
                    continue;
                };
                let mut log = Log::default();
                let far = [
                    a[0] + 100.0 * u[0],
                    a[1] + 100.0 * u[1],
                    a[2] + 100.0 * u[2],
                ];
                tracer.follow(d, [a, far], &mut log);
                let cells: Vec<usize> = log.0.iter().map(|(c, _)| *c).collect();
                assert_eq!(cells, truth, "portal {d}, line {a:?} {u:?}");
                for (i, (c, portals)) in log.0.iter().enumerate() {
                    assert_eq!(portals.len(), i + 2);
                    assert_eq!(portals[0], d / 2);
                    assert!(m.portals[*portals.last().unwrap()].cells.contains(c));
                }
                compared += 1;
                long += usize::from(cells.len() >= 2);
            }
        }
        assert!(
            compared > 300 && long > 100,
            "{compared} lines, {long} long"
        );
    }
}
