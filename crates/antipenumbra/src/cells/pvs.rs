//! Potentially visible sets of cell/portal models.
//!
//! A cell `B` is visible from a cell `A` when some line meets the portals of a
//! chain of cells from `A` to `B` in order along the line (the portal regions
//! being closed: grazing lines count). [`pvs`] computes a superset with the
//! method chosen by [`PvsOptions::method`]; today that is
//! [`PvsMethod::Baseline`], the conservative portal flood of Quake's `vis`
//! ([`baseline_pvs`]). Other methods plug in as further [`PvsMethod`] variants.
//!
//! # The baseline
//!
//! For every directed portal `S` (from cell `a` into cell `b`), a depth-first
//! flood through the portals beyond `b` keeps the current *pass* portal (the
//! last portal, clipped) and clips each next portal `T` against the
//! *separating planes* of `S` and the pass: the planes through an edge of
//! one and a vertex of the other that have `S` on one side and the pass on
//! the other, plus the planes of `S` and of the pass when they separate. A
//! branch ends when `T` is clipped away. The cells reached through `S`,
//! `vis(S)`, give `PVS(A) = {A} ∪ ⋃ vis(S)` over the portals `S` of `A`.
//!
//! A path never enters a cell twice (a line meets a convex cell in one
//! segment; a chain that comes back can be shortened, with the same line).
//! Quake's "nothing new can be seen" pruning is kept, in a form that does not
//! depend on timing:
//!
//! * first a cheap superset `might(S)` of every `vis(S)` is computed by the
//!   same flood with one state per directed portal instead of one per path,
//!   the state's pass and source being boxes that hold everything any path
//!   brings there (separators verified against a box hold for all it
//!   contains);
//! * the floods then run in parallel in order of increasing `might`; the
//!   flood at position `i` waits for the floods at positions below `i − 16`
//!   and may use their results, never others'. It bounds what the subtree
//!   below a portal `e` can reach by `vis(e)` if `e` is one of those, by
//!   `might(e)` otherwise, intersected along the path (a line through a chain
//!   passes through every suffix of it, so the subtree below `e` sees only
//!   cells of `vis(e)`), and skips portals and subtrees that can add nothing.
//!
//! The result and [`Pvs::sequences_explored`] are therefore the same for any
//! number of threads.
//!
//! # Why it is conservative, in `f64`
//!
//! *Any* plane with the source region on its closed back side and the pass
//! region on its closed front side is a valid separator: a line meets the
//! source at `s`, the pass at `p` and the target at `t = p + μ (p − s)` with
//! `μ ≥ 0`, so `g(t) = g(p) + μ (g(p) − g(s)) ≥ g(p)`. No plane needs to be
//! computed exactly; it only needs to be *verified*:
//!
//! 1. Every region is kept as a *winding* `(points, slack, thick)`: an ideal
//!    planar convex polygon `Q` whose vertices lie within `slack` (max-norm)
//!    of the points, the region lying within `thick` of `Q`. A portal with
//!    [`convex`](super::Portal::convex) set is its own ideal polygon (both
//!    zero). Any other portal is treated as the convex hull of its points
//!    (see [`super`]): `Q` is the convex hull of the points projected along a
//!    coordinate axis onto a fitted plane, and `slack = thick` bounds the
//!    projection distance, so the hull lies within `thick` of `Q`.
//! 2. A candidate plane `g(x) = n·x − c` (any `f64` numbers) is evaluated at
//!    every point with a rigorous bound on the rounding error plus
//!    `|n|₁ · slack`, giving intervals that surely hold `g` over the ideal
//!    polygons. It is oriented so the source is behind; it is kept if the
//!    bounds show `max_S g ≤ min_P g` up to a relative `1e-9` (otherwise it
//!    is skipped, which can only keep more).
//! 3. Planes through a vertex of both regions are tight, so the verified
//!    bounds overlap by the rounding error `δ`. Then `g(t) ≥ m_p − μ δ`, and
//!    `μ` is bounded with a direction `u` along which the pass lies strictly
//!    beyond the source (`u·p − u·s ≥ gap > 0`): `μ ≤ (max_T u − min_P u) /
//!    gap`. The target is clipped to `g ≥ m_p − μ δ` (the threshold rounded
//!    down); with no such direction the plane is skipped. If the target lies
//!    wholly before the pass along `u` it is dropped, which is valid by the
//!    same identity.
//! 4. Clipping keeps every vertex whose *upper* bound reaches the threshold
//!    and puts each new vertex on the dropped side of the true crossing
//!    (the crossing parameter is bounded from above, with the rounding of
//!    the new point added to the slack). If the kept vertices do not form one
//!    run the winding is left whole.
//!
//! Every decision thus errs towards keeping a portal, so the baseline never
//! drops a cell that a line sees, grazing lines through exactly aligned
//! doorways included.

use std::sync::{Condvar, Mutex, OnceLock};
use std::time::Instant;

use rayon::prelude::*;
use rustc_hash::FxHashMap;

use super::clip::{Separation, Winding};
use super::exact_pvs::Bounds;
pub use super::exact_pvs::Witness;
use super::Model;

/// How to compute a PVS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum PvsMethod {
    /// The conservative Quake-`vis` style flood with separating planes
    /// ([`baseline_pvs`]).
    Baseline,
    /// The exact PVS: a depth-first walk over portal sequences, each decided
    /// exactly in Plücker space ([`exact_pvs`]; see [`super::exact_pvs`]).
    Exact,
}

impl PvsMethod {
    /// The method's name, as written in output files.
    pub fn name(self) -> &'static str {
        match self {
            PvsMethod::Baseline => "baseline",
            PvsMethod::Exact => "exact",
        }
    }
}

/// Options of [`pvs`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PvsOptions {
    /// The method.
    pub method: PvsMethod,
    /// Worker threads (`None`: rayon's default). The result does not depend
    /// on it.
    pub threads: Option<usize>,
    /// For [`PvsMethod::Exact`]: how to prune the walk (the result is the
    /// same either way; only the time differs).
    pub prune: Prune,
}

/// Conservative bounds that prune the exact walk ([`PvsOptions::prune`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Prune {
    /// No pruning: every sequence a line passes is followed.
    None,
    /// The baseline's cheap superset `might(S)` of what each directed
    /// portal reaches (one flood state per directed portal).
    Might,
    /// The full baseline (tighter, but its floods can cost more than the
    /// exact walk; its PVS comes back from [`exact_pvs_of`]).
    Baseline,
}

impl Default for PvsOptions {
    fn default() -> PvsOptions {
        PvsOptions {
            method: PvsMethod::Baseline,
            threads: None,
            prune: Prune::Might,
        }
    }
}

/// A potentially visible set for every cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Pvs {
    /// The method that computed it.
    pub method: PvsMethod,
    /// For every cell, the cells it may see, sorted; every cell sees itself.
    pub visible: Vec<Vec<usize>>,
    /// The number of portal sequences the method followed (for the baseline:
    /// the directed portal chains whose clipped last portal was not empty).
    pub sequences_explored: u64,
    /// Wall-clock seconds spent.
    pub seconds: f64,
    /// For [`PvsMethod::Exact`]: a witness for every visible pair `a ≠ b`
    /// of the sources computed, by source then target (empty otherwise).
    pub witnesses: Vec<Witness>,
}

/// Summary numbers of a [`Pvs`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PvsTotals {
    /// The mean number of visible cells per cell (itself included).
    pub average: f64,
    /// The largest number of cells visible from one cell.
    pub max: usize,
    /// The number of (cell, visible cell) pairs, `Σ |visible|`.
    pub pairs: u64,
    /// [`Pvs::sequences_explored`].
    pub sequences: u64,
    /// [`Pvs::seconds`].
    pub seconds: f64,
}

impl Pvs {
    /// Whether `from` may see `to`.
    pub fn sees(&self, from: usize, to: usize) -> bool {
        self.visible[from].binary_search(&to).is_ok()
    }

    /// The summary numbers.
    pub fn totals(&self) -> PvsTotals {
        let pairs: u64 = self.visible.iter().map(|v| v.len() as u64).sum();
        let n = self.visible.len();
        PvsTotals {
            average: if n == 0 { 0.0 } else { pairs as f64 / n as f64 },
            max: self.visible.iter().map(Vec::len).max().unwrap_or(0),
            pairs,
            sequences: self.sequences_explored,
            seconds: self.seconds,
        }
    }
}

/// The PVS of every cell by `opts.method`.
pub fn pvs(model: &Model, opts: &PvsOptions) -> Pvs {
    match opts.method {
        PvsMethod::Baseline => baseline_pvs(model, opts),
        PvsMethod::Exact => exact_pvs(model, opts),
    }
}

/// The exact PVS of every cell (see [`super::exact_pvs`]); `opts.method`
/// is ignored.
pub fn exact_pvs(model: &Model, opts: &PvsOptions) -> Pvs {
    let sources: Vec<usize> = (0..model.cells).collect();
    exact_pvs_of(model, opts, &sources).0
}

/// The exact PVS of the cells `sources` (in that order: `visible[i]` is
/// what `sources[i]` sees), and the baseline PVS of every cell when the
/// walk was pruned with it (`opts.prune`).
pub fn exact_pvs_of(model: &Model, opts: &PvsOptions, sources: &[usize]) -> (Pvs, Option<Pvs>) {
    exact_pvs_progress(model, opts, sources, &|| {})
}

/// [`exact_pvs_of`], calling `done` once per finished source cell (from
/// worker threads), for progress reports.
pub fn exact_pvs_progress(
    model: &Model,
    opts: &PvsOptions,
    sources: &[usize],
    done: &(dyn Fn() + Sync),
) -> (Pvs, Option<Pvs>) {
    let start = Instant::now();
    let run = || {
        let (bounds, base) = match opts.prune {
            Prune::None => (None, None),
            Prune::Might => (Some(might_bounds(model)), None),
            Prune::Baseline => {
                let t = Instant::now();
                let (visible, sequences, reach) = baseline_inner(model);
                let pvs = Pvs {
                    method: PvsMethod::Baseline,
                    visible,
                    sequences_explored: sequences,
                    seconds: t.elapsed().as_secs_f64(),
                    witnesses: Vec::new(),
                };
                let b = Bounds {
                    pvs: pvs.visible.clone(),
                    reach,
                };
                (Some(b), Some(pvs))
            }
        };
        let r = super::exact_pvs::run(model, bounds.as_ref(), sources, Some(done));
        (r, base)
    };
    let (r, base) = match opts.threads {
        Some(t) => match rayon::ThreadPoolBuilder::new()
            .num_threads(t.max(1))
            .build()
        {
            Ok(pool) => pool.install(run),
            Err(_) => run(),
        },
        None => run(),
    };
    let witnesses = r.witnesses.into_iter().flatten().collect();
    (
        Pvs {
            method: PvsMethod::Exact,
            visible: r.visible,
            sequences_explored: r.sequences,
            seconds: start.elapsed().as_secs_f64(),
            witnesses,
        },
        base,
    )
}

/// How far behind the floods whose results a flood may use are (fixed, so
/// that results do not depend on the number of threads).
const WINDOW: usize = 16;

/// The scheduling state of the floods.
struct Progress {
    /// The next position to claim.
    next: usize,
    /// Every position below it is finished.
    prefix: usize,
    finished: Vec<bool>,
}

/// The conservative baseline PVS (see the [module documentation](self));
/// `opts.method` is ignored.
pub fn baseline_pvs(model: &Model, opts: &PvsOptions) -> Pvs {
    let start = Instant::now();
    let run = || baseline_inner(model);
    let (visible, sequences, _) = match opts.threads {
        Some(t) => match rayon::ThreadPoolBuilder::new()
            .num_threads(t.max(1))
            .build()
        {
            Ok(pool) => pool.install(run),
            Err(_) => run(),
        },
        None => run(),
    };
    Pvs {
        method: PvsMethod::Baseline,
        visible,
        sequences_explored: sequences,
        seconds: start.elapsed().as_secs_f64(),
        witnesses: Vec::new(),
    }
}

/// A directed portal: portal `portal` entered from `from` into `to`.
#[derive(Debug, Clone, Copy)]
struct Directed {
    portal: usize,
    from: usize,
    to: usize,
}

/// The cheap `might` supersets as pruning bounds: per cell the union over
/// its portals (and itself), per directed portal its set.
fn might_bounds(model: &Model) -> Bounds {
    let windings: Vec<Winding> = model.portals.iter().map(Winding::of_portal).collect();
    let mut directed = Vec::with_capacity(2 * model.portals.len());
    for (i, p) in model.portals.iter().enumerate() {
        directed.push(Directed {
            portal: i,
            from: p.cells[0],
            to: p.cells[1],
        });
        directed.push(Directed {
            portal: i,
            from: p.cells[1],
            to: p.cells[0],
        });
    }
    let reach: Vec<Vec<u32>> = (0..directed.len())
        .into_par_iter()
        .map(|d| {
            let mut v = might_flood(model, &windings, directed[d]);
            v.push(directed[d].to as u32);
            v.sort_unstable();
            v.dedup();
            v
        })
        .collect();
    let pvs = (0..model.cells)
        .into_par_iter()
        .map(|c| {
            let mut v = vec![c];
            for &(p, other) in model.neighbors(c) {
                v.extend(
                    reach[directed_index(model, p, other)]
                        .iter()
                        .map(|&x| x as usize),
                );
            }
            v.sort_unstable();
            v.dedup();
            v
        })
        .collect();
    Bounds { pvs, reach }
}

/// The baseline: every cell's PVS, the sequences followed, and the cells
/// reached through every directed portal (`2 p`: into `cells[1]`).
fn baseline_inner(model: &Model) -> (Vec<Vec<usize>>, u64, Vec<Vec<u32>>) {
    let windings: Vec<Winding> = model.portals.iter().map(Winding::of_portal).collect();
    let mut directed = Vec::with_capacity(2 * model.portals.len());
    for (i, p) in model.portals.iter().enumerate() {
        directed.push(Directed {
            portal: i,
            from: p.cells[0],
            to: p.cells[1],
        });
        directed.push(Directed {
            portal: i,
            from: p.cells[1],
            to: p.cells[0],
        });
    }
    // A cheap superset of vis for every directed portal, for pruning.
    let might: Vec<Vec<u32>> = (0..directed.len())
        .into_par_iter()
        .map(|d| might_flood(model, &windings, directed[d]))
        .collect();
    // Small floods first, so that big ones can prune with finished sets.
    let mut order: Vec<usize> = (0..directed.len()).collect();
    order.sort_by_key(|&d| (might[d].len(), d));
    let mut position = vec![0usize; directed.len()];
    for (i, &d) in order.iter().enumerate() {
        position[d] = i;
    }
    // The flood at position i may use exactly the results at positions
    // below i − WINDOW: it waits for them, and ignores any later ones.
    let n = order.len();
    let results: Vec<OnceLock<(Vec<u32>, u64)>> = (0..n).map(|_| OnceLock::new()).collect();
    let progress = Mutex::new(Progress {
        next: 0,
        prefix: 0,
        finished: vec![false; n],
    });
    let changed = Condvar::new();
    let worker = || loop {
        let i = {
            let mut g = progress.lock().expect("no worker panics");
            let i = g.next;
            g.next += 1;
            i
        };
        if i >= n {
            return;
        }
        let need = i.saturating_sub(WINDOW);
        {
            let mut g = progress.lock().expect("no worker panics");
            while g.prefix < need {
                g = changed.wait(g).expect("no worker panics");
            }
        }
        let done = |e: usize| -> Option<&[u32]> {
            let p = position[e];
            if p < need {
                results[p].get().map(|r| r.0.as_slice())
            } else {
                None
            }
        };
        let r = flood(model, &windings, &done, &might, directed[order[i]]);
        let _ = results[i].set(r);
        let mut g = progress.lock().expect("no worker panics");
        g.finished[i] = true;
        while g.prefix < n && g.finished[g.prefix] {
            g.prefix += 1;
        }
        changed.notify_all();
    };
    let workers = rayon::current_num_threads().max(1);
    rayon::scope(|s| {
        for _ in 0..workers {
            s.spawn(|_| worker());
        }
    });
    let mut sequences = 0u64;
    let mut vis: Vec<Option<Vec<u32>>> = vec![None; directed.len()];
    for (i, r) in results.into_iter().enumerate() {
        let (v, s) = r.into_inner().expect("every flood ran");
        vis[order[i]] = Some(v);
        sequences += s;
    }
    let visible: Vec<Vec<usize>> = (0..model.cells)
        .into_par_iter()
        .map(|c| {
            let mut v: Vec<usize> = vec![c];
            for &(p, other) in model.neighbors(c) {
                let d = if model.portals[p].cells[0] == c {
                    2 * p
                } else {
                    2 * p + 1
                };
                debug_assert_eq!(directed[d].to, other);
                v.extend(
                    vis[d]
                        .as_ref()
                        .expect("all floods done")
                        .iter()
                        .map(|&x| x as usize),
                );
            }
            v.sort_unstable();
            v.dedup();
            v
        })
        .collect();
    let reach = vis
        .into_iter()
        .map(|v| v.expect("all floods done"))
        .collect();
    (visible, sequences, reach)
}

/// The directed-portal index of portal `p` entered into `to`.
fn directed_index(model: &Model, p: usize, to: usize) -> usize {
    if model.portals[p].cells[1] == to {
        2 * p
    } else {
        2 * p + 1
    }
}

struct Frame {
    cell: usize,
    /// The source, clipped to what lines through this chain can meet.
    source: Winding,
    /// The clipped portal into `cell` (`None` for the first cell, whose
    /// portal is the source itself).
    pass: Option<Winding>,
    separation: Option<Separation>,
    /// The cells the subtree may still reach: `arena[might.0..might.1]`.
    might: (usize, usize),
    next: usize,
}

/// `vis(d)`: the cells reached through directed portal `d` (its far cell
/// included), and the number of sequences followed.
fn flood<'a>(
    model: &Model,
    windings: &[Winding],
    done: &dyn Fn(usize) -> Option<&'a [u32]>,
    might_sets: &[Vec<u32>],
    d: Directed,
) -> (Vec<u32>, u64) {
    let words = model.cells.div_ceil(64);
    let mut seen = vec![0u64; words];
    let mut on_path = vec![0u64; words];
    let set = |bits: &mut [u64], c: usize| bits[c / 64] |= 1 << (c % 64);
    let get = |bits: &[u64], c: usize| bits[c / 64] >> (c % 64) & 1 == 1;
    set(&mut seen, d.to);
    set(&mut on_path, d.from);
    set(&mut on_path, d.to);
    let mut sequences = 1u64;
    // The might lists of the frames, stacked.
    let mut arena: Vec<u32> = might_sets[directed_index(model, d.portal, d.to)].clone();
    let mut stack = vec![Frame {
        source: windings[d.portal].clone(),
        cell: d.to,
        pass: None,
        separation: None,
        might: (0, arena.len()),
        next: 0,
    }];
    while let Some(top) = stack.last_mut() {
        let nb = model.neighbors(top.cell);
        if top.next == nb.len() {
            let c = top.cell;
            arena.truncate(top.might.0);
            stack.pop();
            on_path[c / 64] &= !(1 << (c % 64));
            continue;
        }
        let (p, next) = nb[top.next];
        top.next += 1;
        if get(&on_path, next) {
            continue;
        }
        // What the subtree beyond `next` may reach: the frame's bound and
        // that of portal `e` (its finished vis, or its cheap superset).
        let e = directed_index(model, p, next);
        let bound: &[u32] = done(e).unwrap_or(&might_sets[e]);
        let base = arena.len();
        let (mut i, end) = top.might;
        let mut j = 0;
        let mut fresh = false;
        while i < end && j < bound.len() {
            let c = arena[i];
            match c.cmp(&bound[j]) {
                std::cmp::Ordering::Less => i += 1,
                std::cmp::Ordering::Greater => j += 1,
                std::cmp::Ordering::Equal => {
                    fresh |= !get(&seen, c as usize);
                    arena.push(c);
                    i += 1;
                    j += 1;
                }
            }
        }
        if !fresh && get(&seen, next) {
            // Nothing new to find (Quake's test).
            arena.truncate(base);
            continue;
        }
        let target = &windings[p];
        let (clipped, source) = match &top.pass {
            None => (Some(target.clone()), Some(top.source.clone())),
            Some(pass) => {
                let sep = top
                    .separation
                    .get_or_insert_with(|| Separation::new(&top.source, pass));
                match sep.clip(target) {
                    None => (None, None),
                    // Lines meet the target, the pass and the source in the
                    // reverse order too: clip the source the same way.
                    Some(t) => {
                        let s = Separation::new(&t, pass).clip(&top.source);
                        (Some(t), s)
                    }
                }
            }
        };
        let (Some(clipped), Some(source)) = (clipped, source) else {
            arena.truncate(base);
            continue;
        };
        sequences += 1;
        set(&mut seen, next);
        if !arena[base..].iter().any(|&c| !get(&seen, c as usize)) {
            arena.truncate(base);
            continue;
        }
        set(&mut on_path, next);
        let top_end = arena.len();
        stack.push(Frame {
            source,
            cell: next,
            pass: Some(clipped),
            separation: None,
            might: (base, top_end),
            next: 0,
        });
    }
    let mut out = Vec::new();
    for (w, &bits) in seen.iter().enumerate() {
        let mut b = bits;
        while b != 0 {
            let t = b.trailing_zeros() as usize;
            out.push((w * 64 + t) as u32);
            b &= b - 1;
        }
    }
    (out, sequences)
}

/// How often the region of a state may grow before it is widened to the
/// whole portal (which bounds the work of [`merged_flood`]).
const MAX_GROWTH: u8 = 16;

/// A superset of `vis(d)`, cheap to compute: [`merged_flood`] from the
/// portals out of `d`'s far cell.
fn might_flood(model: &Model, windings: &[Winding], d: Directed) -> Vec<u32> {
    let mut seeds = Vec::new();
    for &(p, y) in model.neighbors(d.to) {
        if y != d.from && p != d.portal {
            seeds.push(Seed {
                state: directed_index(model, p, y),
                source: SourceRegion::Original,
                pass: windings[p].bbox(),
            });
        }
    }
    let mut cells = merged_flood(model, windings, d, &seeds);
    cells.push(d.to as u32);
    cells.sort_unstable();
    cells.dedup();
    cells
}

/// The source of a merged state: the source portal itself, or a box that
/// holds every clipped source brought to the state.
#[derive(Debug, Clone, Copy, PartialEq)]
enum SourceRegion {
    Original,
    Box([[f64; 3]; 2]),
}

/// A starting state of [`merged_flood`]: directed portal `state`, reached by
/// lines through `source` and then through the box `pass` (on the portal).
#[derive(Debug, Clone, Copy)]
struct Seed {
    state: usize,
    source: SourceRegion,
    pass: [[f64; 3]; 2],
}

fn box_union(a: [[f64; 3]; 2], b: [[f64; 3]; 2]) -> [[f64; 3]; 2] {
    let mut u = a;
    for k in 0..3 {
        u[0][k] = u[0][k].min(b[0][k]);
        u[1][k] = u[1][k].max(b[1][k]);
    }
    u
}

/// The flood of [`flood`] with one state per directed portal `e` instead of
/// one per path: the state's pass is a box holding every clipped `e` that
/// any path brings, its source a box holding every clipped source (or the
/// source portal itself). Sound because separators verified for a box hold
/// for every region inside it; a state is expanded again whenever it grows,
/// until nothing grows (after [`MAX_GROWTH`] growths it is widened to the
/// whole portal and the whole source, and stops growing). Returns the cells
/// of the states reached (not necessarily sorted).
fn merged_flood(model: &Model, windings: &[Winding], d: Directed, seeds: &[Seed]) -> Vec<u32> {
    let original = &windings[d.portal];
    let original_box = original.bbox();
    let mut st = MergedState {
        states: FxHashMap::default(),
        queue: std::collections::VecDeque::new(),
    };
    for s in seeds {
        st.grow(s.state, s.source, s.pass, windings, original_box);
    }
    while let Some(e) = st.queue.pop_front() {
        let entry = st.states.get_mut(&e).expect("queued states exist");
        entry.queued = false;
        let (src, pass_box) = (entry.source, entry.pass);
        let p = e / 2;
        let x = far_cell(model, e);
        let source = match src {
            SourceRegion::Original => original.clone(),
            SourceRegion::Box(b) => Winding::of_box(b),
        };
        let pass = Winding::of_box(pass_box);
        let sep = Separation::new(&source, &pass);
        for &(q, y) in model.neighbors(x) {
            if q == p || y == d.from || y == d.to {
                continue;
            }
            let f = directed_index(model, q, y);
            if st.states.get(&f).is_some_and(|s| s.growth > MAX_GROWTH) {
                // Widened for good: `grow` would ignore whatever the clip gives.
                continue;
            }
            if let Some(t) = sep.clip(&windings[q]) {
                st.grow(f, src, t.bbox(), windings, original_box);
            }
        }
    }
    st.states
        .keys()
        .map(|&e| far_cell(model, e) as u32)
        .collect()
}

/// The cell directed portal `e` leads into.
fn far_cell(model: &Model, e: usize) -> usize {
    model.portals[e / 2].cells[1 - e % 2]
}

struct MergedState {
    states: FxHashMap<usize, MergedEntry>,
    queue: std::collections::VecDeque<usize>,
}

struct MergedEntry {
    source: SourceRegion,
    pass: [[f64; 3]; 2],
    growth: u8,
    queued: bool,
}

impl MergedState {
    /// Adds a source and a pass box to state `e`, queueing `e` if it grew.
    fn grow(
        &mut self,
        e: usize,
        src: SourceRegion,
        b: [[f64; 3]; 2],
        windings: &[Winding],
        original_box: [[f64; 3]; 2],
    ) {
        let entry = match self.states.entry(e) {
            std::collections::hash_map::Entry::Vacant(v) => {
                v.insert(MergedEntry {
                    source: src,
                    pass: b,
                    growth: 0,
                    queued: true,
                });
                self.queue.push_back(e);
                return;
            }
            std::collections::hash_map::Entry::Occupied(o) => o.into_mut(),
        };
        if entry.growth > MAX_GROWTH {
            return;
        }
        let new_pass = box_union(entry.pass, b);
        let new_src = match (entry.source, src) {
            (SourceRegion::Original, SourceRegion::Original) => SourceRegion::Original,
            (SourceRegion::Box(a), SourceRegion::Box(b)) => SourceRegion::Box(box_union(a, b)),
            (SourceRegion::Box(a), SourceRegion::Original)
            | (SourceRegion::Original, SourceRegion::Box(a)) => {
                SourceRegion::Box(box_union(a, original_box))
            }
        };
        if entry.pass == new_pass && entry.source == new_src {
            return;
        }
        entry.growth += 1;
        if entry.growth > MAX_GROWTH {
            entry.pass = windings[e / 2].bbox();
            entry.source = SourceRegion::Original;
        } else {
            entry.pass = new_pass;
            entry.source = new_src;
        }
        if !entry.queued {
            entry.queued = true;
            self.queue.push_back(e);
        }
    }
}
