//! Potentially visible sets of cell/portal models.
//!
//! A cell `B` is visible from a cell `A` when some line meets the portals of a
//! chain of cells from `A` to `B` in order along the line (the portal regions
//! being closed: grazing lines count). [`pvs`] computes a superset with the
//! method chosen by [`PvsOptions::method`]: [`PvsMethod::Baseline`], the
//! conservative portal flood of Quake's `vis` ([`baseline_pvs`]),
//! [`PvsMethod::Exact`] ([`exact_pvs`]), or [`PvsMethod::Might`], the cheap
//! bound that prunes both ([`might_pvs`]).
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
//! * first a cheap superset `might(S)` of every `vis(S)` is computed: Quake
//!   vis's base pass, a plain flood from `b` through the portals *in front*
//!   of `S`, decided exactly (`cells::might`; [`might_pvs`] gives it as a
//!   PVS), then tightened by symmetry (a cell that `a` sees sees `a` back).
//!   As for the exact walk's [`Prune::Auto`], the flood of a directed
//!   portal is given up past 512 cells and that portal has no `might`
//!   bound (only finished floods' `vis`): on buildings the full sets grow
//!   with the square of the size (10,000 rooms: 110 s of CPU and 1.5 GB
//!   with them, 4.5 s and 32 MB without, 28.02 and 28.29 cells on average);
//!   `--prune might` ([`Prune::Might`]) keeps them all, as Quake's `vis`
//!   does. The portal files keep every set either way. A subtree with no
//!   bound is cut only by the tests below, and the stall cap never stops
//!   it;
//! * the floods then run in parallel in order of increasing `might`; the
//!   flood at position `i` waits for the floods at positions below `i − 16`
//!   and may use their results, never others'. It bounds what the subtree
//!   below a portal `e` can reach by `vis(e)` if `e` is one of those, by
//!   `might(e)` otherwise, intersected along the path (a line through a chain
//!   passes through every suffix of it, so the subtree below `e` sees only
//!   cells of `vis(e)`), skips portals into cells outside the bound and
//!   subtrees that can add nothing, and starts from the cells of `might(S)`
//!   that can still see `a` back through one of their portals (by those
//!   portals' bounds).
//! * Before any clipping, a new portal `T` must be *in order* after every
//!   portal `P` of the path, the source included (`cells::might`'s test
//!   for a source, which holds for any earlier portal since a forward line
//!   crosses `P`'s plane once): `T` touches `P`, or `T` has a point strictly
//!   in front of `P` and `P` a point strictly behind `T` (decided exactly,
//!   cached per pair). This removes chains that only limit lines lying in
//!   portal planes pass, which the closed separator clips keep (a line
//!   along an edge shared by many portals touches all of them).
//! * A flood that follows `STALL` (1,000) sequences in a row without reaching a
//!   new cell may no longer grow paths past the current depth (minus one;
//!   again after each further stall, down to the first portal beyond the
//!   source): an extension that would go deeper is not followed, and the
//!   cells of its bound, which hold every cell its subtree can reach, are
//!   taken as reached. This keeps fans of cells around a shared edge (many
//!   orders of portals pass lines near the edge) from exploding; it can
//!   only add cells. `AP_BASELINE_STALL=N` sets the limit (diagnostics;
//!   `AP_BASELINE_STATS=1` prints every flood).
//! * Per step the target is clipped by all separators of the source and
//!   the pass (cached per pass); a target that survives marks its cell
//!   seen, and only if something beyond may be new is the source clipped,
//!   by the planes of the target and the pass (Quake's cheap source clip),
//!   and the path extended.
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
//! 5. *Crossings at one point.* The identity needs `s ≠ p`: a line through
//!    a point that the source and the pass share (portals with a common
//!    vertex or edge, common in `.prt` files) may leave it in any forward
//!    direction, so no plane bounds where it meets the target. Such a
//!    point `x` gives every candidate plane bounds with `max_S g ≥ g(x) ≥
//!    min_P g`, so the plane counts as tight (its overlap is at least the
//!    smallest positive margin, also when the two bounds are equal), and a
//!    tight plane is used only with a direction `u` that puts the pass
//!    strictly beyond the source, which a common point rules out. So when
//!    the source and the pass may touch, only their non-tight planes clip
//!    (there are none: every separator passes through `x`), and the target
//!    is kept whole. The same holds for the source clip (target and pass
//!    sharing a point). Test: fans of portals sharing an edge or only a
//!    point, with sampled lines through it (`tests/pvs.rs`).
//!
//! Every decision thus errs towards keeping a portal, so the baseline never
//! drops a cell that a line sees, grazing lines through exactly aligned
//! doorways included.

use std::time::Instant;

use rayon::prelude::*;

use super::clip::{Separation, Winding};
use super::exact_pvs::Bounds;
pub use super::exact_pvs::Witness;
use super::might;
use super::window;
use super::Model;

/// How to compute a PVS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum PvsMethod {
    /// The conservative Quake-`vis` style flood with separating planes
    /// ([`baseline_pvs`]).
    Baseline,
    /// The exact PVS: a depth-first walk over portal sequences, each decided
    /// exactly in Plücker space ([`exact_pvs`]; see `cells::exact_pvs`).
    Exact,
    /// The cheap conservative bound `might` that prunes the other two
    /// ([`might_pvs`]; see `cells::might`).
    Might,
}

impl PvsMethod {
    /// The method's name, as written in output files.
    pub fn name(self) -> &'static str {
        match self {
            PvsMethod::Baseline => "baseline",
            PvsMethod::Exact => "exact",
            PvsMethod::Might => "might",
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
    /// For [`PvsMethod::Exact`]: which sight lines count (the baseline and
    /// `might` are supersets under both conventions).
    pub lines: Lines,
}

/// Which lines the exact PVS counts as sight lines ([`PvsOptions::lines`];
/// see `cells::exact_pvs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Lines {
    /// Lines crossing every portal of a chain, in order, each forward, at a
    /// point of the *closed* polygon: grazing lines count (three doorways
    /// that only lines in one plane pass see each other). The default.
    #[default]
    Closed,
    /// Lines crossing the *relative interior* of every portal of a chain,
    /// strictly in order, each forward. Such lines form an open set, so a
    /// visible pair always has a full-dimensional family of sight lines;
    /// pairs seen only along a measure-zero set of lines (through a shared
    /// edge or vertex, or in one plane) are hidden. A subset of
    /// [`Lines::Closed`].
    Open,
}

impl Lines {
    /// The convention's name, as written in output files (`"closed"`,
    /// `"open"`).
    pub fn name(self) -> &'static str {
        match self {
            Lines::Closed => "closed",
            Lines::Open => "open",
        }
    }
}

/// Conservative bounds that prune the exact walk ([`PvsOptions::prune`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Prune {
    /// No pruning: every sequence a line passes is followed.
    None,
    /// The cheap superset `might(S)` of what each directed portal reaches
    /// (Quake vis's base pass, exact; see `cells::might`). With
    /// [`PvsMethod::Baseline`] it bounds every flood by the full sets, as
    /// Quake's `vis` does; otherwise the baseline bounds its floods as
    /// [`Prune::Auto`] does (a flood with no bound is cut only by its
    /// separating planes, so the baseline may come out a little larger: on
    /// 10,000 rooms 28.29 cells on average instead of 28.02, in 4.5 s of
    /// CPU instead of 110 s).
    Might,
    /// The full baseline (tighter than `Might`; on generated buildings
    /// cheaper overall, on real portal files its floods can cost more than
    /// the exact walk; its PVS comes back from [`exact_pvs_of`]).
    Baseline,
    /// The `might` sets where they are small enough to pay (the default):
    /// the flood of a directed portal that reaches more than 512 cells is
    /// given up and that portal is bounded only by the exact reach of
    /// finished walks, as with [`Prune::None`]. On large buildings `might`
    /// grows with the square of the size while what a room sees does not,
    /// so the full sets cost more time and memory than they save; on the
    /// portal files every set stays (the largest has a few hundred cells).
    Auto,
}

impl Default for PvsOptions {
    fn default() -> PvsOptions {
        PvsOptions {
            method: PvsMethod::Baseline,
            threads: None,
            prune: Prune::Auto,
            lines: Lines::Closed,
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
        PvsMethod::Might => might_pvs(model, opts),
    }
}

/// The exact PVS of every cell (see `cells::exact_pvs`); `opts.method`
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
            Prune::Auto => (Some(capped_might_bounds(model, auto_cap())), None),
            Prune::Baseline => {
                let t = Instant::now();
                let (visible, sequences, reach) = baseline_inner(model, Some(auto_cap()));
                let pvs = Pvs {
                    method: PvsMethod::Baseline,
                    visible,
                    sequences_explored: sequences,
                    seconds: t.elapsed().as_secs_f64(),
                    witnesses: Vec::new(),
                };
                let b = Bounds {
                    reach: reach.into_iter().map(Some).collect(),
                };
                (Some(b), Some(pvs))
            }
        };
        let r = super::exact_pvs::run(model, bounds.as_ref(), sources, Some(done), opts.lines);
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

/// A flood that follows this many sequences in a row without reaching a
/// new cell caps the depth of its paths (see the [module
/// documentation](self); a count, so that results do not depend on
/// timing or threads).
const STALL: u64 = 1_000;

fn stall_limit() -> u64 {
    static S: std::sync::OnceLock<u64> = std::sync::OnceLock::new();
    *S.get_or_init(|| {
        std::env::var("AP_BASELINE_STALL")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(STALL)
    })
}

/// The conservative baseline PVS (see the [module documentation](self));
/// `opts.method` is ignored, and `opts.prune` only says whether the floods
/// keep every `might` set ([`Prune::Might`]) or the capped ones (any other
/// value).
pub fn baseline_pvs(model: &Model, opts: &PvsOptions) -> Pvs {
    let start = Instant::now();
    let cap = (opts.prune != Prune::Might).then(auto_cap);
    let run = || baseline_inner(model, cap);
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

/// `might(d)` for every directed portal `d` (`2 p`: into `cells[1]`), each
/// sorted and holding its far cell, and the number of portals the floods
/// passed (see `cells::might`).
fn might_sets(model: &Model) -> (Vec<Vec<u32>>, u64) {
    let fronts = might::fronts(model);
    let per: Vec<([Vec<u32>; 2], u64)> = (0..model.portals.len())
        .into_par_iter()
        .map_init(
            || might::Scratch::new(model),
            |sc, p| might::might_of_portal(model, &fronts, p, sc),
        )
        .collect();
    let mut passed = 0;
    let mut reach = Vec::with_capacity(2 * per.len());
    for ([a, b], n) in per {
        reach.push(a);
        reach.push(b);
        passed += n;
    }
    might::symmetrize(model, &mut reach);
    (reach, passed)
}

/// Per cell: itself and the cells of `reach` over its portals, sorted.
fn cell_sets(model: &Model, reach: &[Vec<u32>]) -> Vec<Vec<usize>> {
    (0..model.cells)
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
        .collect()
}

/// The cheap `might` supersets as pruning bounds, per directed portal.
pub(crate) fn might_bounds(model: &Model) -> Bounds {
    let (reach, _) = might_sets(model);
    Bounds {
        reach: reach.into_iter().map(Some).collect(),
    }
}

/// [`Prune::Auto`]'s limit on a `might` bound: a flood that reaches more
/// cells is dropped. `AP_MIGHT_CAP=N` overrides it (diagnostics).
pub(crate) const AUTO_CAP: usize = 512;

fn auto_cap() -> usize {
    static S: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *S.get_or_init(|| {
        std::env::var("AP_MIGHT_CAP")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(AUTO_CAP)
    })
}

/// The `might` bounds of at most `cap` cells (see [`Prune::Auto`]): every
/// flood that reaches more is given up (no bound), the others are tightened
/// by symmetry as far as the missing bounds allow.
pub(crate) fn capped_might_bounds(model: &Model, cap: usize) -> Bounds {
    let fronts = might::fronts(model);
    let per: Vec<([Option<Vec<u32>>; 2], u64)> = (0..model.portals.len())
        .into_par_iter()
        .map_init(
            || might::Scratch::new(model),
            |sc, p| might::capped_might_of_portal(model, &fronts, p, sc, cap),
        )
        .collect();
    let mut reach = Vec::with_capacity(2 * per.len());
    for ([a, b], _) in per {
        reach.push(a);
        reach.push(b);
    }
    might::symmetrize_some(model, &mut reach);
    if std::env::var_os("AP_EXACT_STATS").is_some() {
        let kept: Vec<usize> = reach.iter().flatten().map(Vec::len).collect();
        eprintln!(
            "auto bounds: cap {cap}; {} of {} directed portals bounded, {} cells in all",
            kept.len(),
            reach.len(),
            kept.iter().sum::<usize>()
        );
    }
    Bounds { reach }
}

/// The cheap conservative bound `might` as a PVS: every cell sees itself
/// and the cells of `might(S)` for its portals `S` (see `cells::might`);
/// `opts.method` is ignored. [`Pvs::sequences_explored`] counts the portals
/// the floods passed.
pub fn might_pvs(model: &Model, opts: &PvsOptions) -> Pvs {
    let start = Instant::now();
    let run = || might_sets(model);
    let (reach, passed) = with_threads(opts.threads, run);
    Pvs {
        method: PvsMethod::Might,
        visible: cell_sets(model, &reach),
        sequences_explored: passed,
        seconds: start.elapsed().as_secs_f64(),
        witnesses: Vec::new(),
    }
}

/// Runs `f` on a pool of `threads` workers (`None`: the current pool).
fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> T {
    match threads {
        Some(t) => match rayon::ThreadPoolBuilder::new()
            .num_threads(t.max(1))
            .build()
        {
            Ok(pool) => pool.install(f),
            Err(_) => f(),
        },
        None => f(),
    }
}

/// The baseline: every cell's PVS, the sequences followed, and the cells
/// reached through every directed portal (`2 p`: into `cells[1]`); the
/// floods bounded by the `might` sets of at most `cap` cells (`None`: all).
pub(crate) fn baseline_inner(
    model: &Model,
    cap: Option<usize>,
) -> (Vec<Vec<usize>>, u64, Vec<Vec<u32>>) {
    let windings: Vec<Winding> = model.portals.iter().map(Winding::of_portal).collect();
    let fronts = might::fronts(model);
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
    // A cheap superset of vis for every directed portal, for pruning; as
    // for the exact walk's `Prune::Auto`, given up past `cap` cells (on
    // buildings the full sets grow with the square of the size).
    let might = match cap {
        None => might_sets(model).0.into_iter().map(Some).collect(),
        Some(cap) => capped_might_bounds(model, cap).reach,
    };
    // Small floods first, so that big ones can prune with finished sets.
    let mut order: Vec<usize> = (0..directed.len()).collect();
    order.sort_by_key(|&d| (might[d].as_ref().map_or(usize::MAX, Vec::len), d));
    let mut position = vec![0usize; directed.len()];
    for (i, &d) in order.iter().enumerate() {
        position[d] = i;
    }
    // The flood at position i may use exactly the results at positions
    // below i − WINDOW: it waits for them, and ignores any later ones.
    let results = window::run_windowed(
        order.len(),
        Some(WINDOW),
        |i, finished: &window::Finished<'_, (Vec<u32>, u64)>| {
            let done =
                |e: usize| -> Option<&[u32]> { finished.get(position[e]).map(|r| r.0.as_slice()) };
            let t0 = Instant::now();
            let r = flood(model, &fronts, &windings, &done, &might, directed[order[i]]);
            if std::env::var_os("AP_BASELINE_STATS").is_some() {
                let d = directed[order[i]];
                eprintln!(
                    "flood {i} portal {} {}->{} might {} vis {} seq {} {:.3} s",
                    d.portal,
                    d.from,
                    d.to,
                    might[order[i]].as_ref().map_or(usize::MAX, Vec::len),
                    r.0.len(),
                    r.1,
                    t0.elapsed().as_secs_f64()
                );
            }
            r
        },
    );
    let mut sequences = 0u64;
    let mut vis: Vec<Option<Vec<u32>>> = vec![None; directed.len()];
    for (i, (v, s)) in results.into_iter().enumerate() {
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
    /// The cells the subtree may still reach: `arena[might.0..might.1]`
    /// (`None`: no bound, every cell).
    might: Option<(usize, usize)>,
    next: usize,
}

/// `vis(d)`: the cells reached through directed portal `d` (its far cell
/// included), and the number of sequences followed.
fn flood<'a>(
    model: &Model,
    fronts: &[might::PortalFront],
    windings: &[Winding],
    done: &dyn Fn(usize) -> Option<&'a [u32]>,
    might_sets: &[Option<Vec<u32>>],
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
    // Symmetry: a cell `c` seen from `d.from` sees `d.from` back through one
    // of its portals `t`, so `d.from` is in `t`'s bound (its finished vis,
    // or its might). Drop the cells for which no such portal is left.
    // A portal with no bound may reach `d.from`.
    let from = d.from as u32;
    let bound_of = |e: usize| -> Option<&[u32]> { done(e).or(might_sets[e].as_deref()) };
    let root = might_sets[directed_index(model, d.portal, d.to)].as_deref();
    let mut arena: Vec<u32> = root
        .unwrap_or(&[])
        .iter()
        .copied()
        .filter(|&c| {
            c as usize == d.to
                || model.neighbors(c as usize).iter().any(|&(q, y)| {
                    bound_of(directed_index(model, q, y))
                        .is_none_or(|b| b.binary_search(&from).is_ok())
                })
        })
        .collect();
    let mut last_new = sequences;
    let mut depth_cap = usize::MAX;
    let mut stalls = 0u32;
    // The directed portals of the path, and whether a line may cross one
    // and then another (cached per ordered pair).
    let mut path_dir: Vec<u32> = vec![directed_index(model, d.portal, d.to) as u32];
    let mut order_cache: rustc_hash::FxHashMap<(u32, u32), bool> = Default::default();
    let mut stack = vec![Frame {
        source: windings[d.portal].clone(),
        cell: d.to,
        pass: None,
        separation: None,
        might: root.map(|_| (0, arena.len())),
        next: 0,
    }];
    while let Some(top) = stack.last_mut() {
        let nb = model.neighbors(top.cell);
        if top.next == nb.len() {
            let c = top.cell;
            if let Some((start, _)) = top.might {
                arena.truncate(start);
            }
            stack.pop();
            path_dir.pop();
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
        let bound = bound_of(e);
        let base = arena.len();
        // The subtree's bound, `arena[base..]` when there is one, and
        // whether it holds a cell not yet seen (with none, every cell may
        // be new).
        let unseen = |cells: &[u32]| cells.iter().any(|&c| !get(&seen, c as usize));
        let (bounded, fresh) = match (top.might, bound) {
            (Some((mut i, end)), Some(bound)) => {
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
                (true, fresh)
            }
            (Some((i, end)), None) => {
                arena.extend_from_within(i..end);
                (true, unseen(&arena[base..]))
            }
            (None, Some(bound)) => {
                arena.extend_from_slice(bound);
                (true, unseen(bound))
            }
            (None, None) => (false, true),
        };
        if !fresh && get(&seen, next) {
            // Nothing new to find (Quake's test).
            arena.truncate(base);
            continue;
        }
        if bounded && arena[base..].binary_search(&(next as u32)).is_err() {
            // `next` itself is outside the bound: no line reaches it.
            arena.truncate(base);
            continue;
        }
        // A forward line crosses every portal of the path, then this one.
        let in_order = path_dir.iter().all(|&a| {
            *order_cache.entry((a, e as u32)).or_insert_with(|| {
                let a = a as usize;
                might::in_order(fronts, a / 2, a % 2 == 0, p, e % 2 == 0)
            })
        });
        if !in_order {
            arena.truncate(base);
            continue;
        }
        let target = &windings[p];
        let clipped = match &top.pass {
            None => Some(target.clone()),
            Some(pass) => top
                .separation
                .get_or_insert_with(|| Separation::new(&top.source, pass))
                .clip(target),
        };
        let Some(clipped) = clipped else {
            arena.truncate(base);
            continue;
        };
        sequences += 1;
        if !get(&seen, next) {
            set(&mut seen, next);
            last_new = sequences;
        } else if sequences - last_new >= stall_limit() {
            // A long search without a new cell: paths may no longer grow
            // past the current depth.
            depth_cap = depth_cap.min(path_dir.len()).saturating_sub(1).max(1);
            last_new = sequences;
            stalls += 1;
        }
        if bounded && path_dir.len() >= depth_cap {
            // Not followed: every cell its subtree reaches is in its
            // bound, which is taken as reached. (A subtree with no bound
            // is followed whatever the cap.)
            for &c in &arena[base..] {
                set(&mut seen, c as usize);
            }
            arena.truncate(base);
            continue;
        }
        if bounded && !arena[base..].iter().any(|&c| !get(&seen, c as usize)) {
            // Nothing beyond can be new: no need to go on (or to clip the
            // source).
            arena.truncate(base);
            continue;
        }
        // Lines meet the target, the pass and the source in the reverse
        // order too: clip the source the same way (with the planes of the
        // target and the pass only, as Quake does; cheap).
        let source = match &top.pass {
            None => Some(top.source.clone()),
            Some(pass) => Separation::planes(&clipped, pass).clip(&top.source),
        };
        let Some(source) = source else {
            arena.truncate(base);
            continue;
        };
        set(&mut on_path, next);
        let top_end = arena.len();
        path_dir.push(e as u32);
        stack.push(Frame {
            source,
            cell: next,
            pass: Some(clipped),
            separation: None,
            might: bounded.then_some((base, top_end)),
            next: 0,
        });
    }
    if stalls > 0 && std::env::var_os("AP_BASELINE_STATS").is_some() {
        eprintln!(
            "flood of portal {} into {} stalled {stalls}",
            d.portal, d.to
        );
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
