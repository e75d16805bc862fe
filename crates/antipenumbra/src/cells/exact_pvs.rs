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
//! # The open convention ([`Lines::Open`])
//!
//! With `lines = Open`, `B` is visible from `A` when some line crosses the
//! *relative interiors* of the portals of such a chain, each forward,
//! strictly in order (each crossing strictly after the previous one). The
//! set of such lines is open, so a visible pair always has a
//! full-dimensional family of sight lines, as a renderer sees: pairs seen
//! only along lines in one plane (three aligned doorways), through one
//! point (doorways meeting at a corner) or along a portal's edge are
//! hidden. It is a subset of the closed PVS; a segment through portal
//! interiors (the sampled sight lines) is such a line. A fan of portals
//! around one shared edge, turning by less than half a turn, stays visible:
//! lines passing near the edge cross the portals in turn; what the open
//! convention drops are chains that only lines through the edge (or a
//! point, or in a plane) pass, which no nearby line follows.
//!
//! Every step below becomes strict: the rows of a (clipped) portal are
//! strictly positive on a line through its relative interior; a clip row
//! strictly positive puts the crossing strictly in front of the previous
//! portal's plane, i.e. strictly after the previous crossing (for real
//! portal files the new portal may straddle that plane, and then a
//! closed line may cross both at one point of the planes' common line;
//! the open convention does not count it). The decision is the cone's
//! open decision, exact with no gap ([`super::cone`]). Because the visible
//! sets are open, every visible pair should get an exact witness (a line
//! checked with strict inequalities); `AP_EXACT_STATS` counts those that
//! do not.
//!
//! # Ordering
//!
//! The Plücker constraints of a portal only say that the line crosses its
//! plane forward inside the polygon; they do not order the crossings. A
//! forward line crosses each portal's plane once. Its crossing `x_(i+1)` of
//! `P_(i+1)` comes at or after its crossing `x_i` of `P_i` iff `x_(i+1)` lies
//! in the closed front half-space of `P_i`'s plane (the plane's function is
//! zero at `x_i` and grows along the line). So each new portal is clipped to
//! the front of the previous portal's plane ([`super::sight::clip_step`];
//! the clip depends only on the two directed portals, so a run computes it
//! once per pair: [`super::sight::ClipCache`]); consecutive crossings are
//! then ordered, hence all of them. The clip adds
//! one edge on the line where the two planes meet, whose Plücker row is
//! exact in big integers from the two planes. (A cell is convex and both
//! portals lie on its boundary, so for exact input the clip removes
//! nothing; real portal files are not exact.) A portal with no vertex
//! strictly in front of the previous plane but touching it along the
//! planes' common line keeps its part on that line: lines crossing both
//! planes at one point of it cross them in order (doorways meeting at a
//! corner), and the portal's rows with the clip row leave exactly those.
//! A portal wholly behind, or in the same plane facing the other way, is
//! not passed. So the same lines pass a sequence and, run backwards, its
//! reversal: visibility through a sequence is symmetric (test
//! `visibility_through_sequences_is_symmetric` checks every visible
//! sequence of pieces of both portal files reversed), which the walk uses
//! below.
//!
//! # The walk
//!
//! Walks start at *directed portals* (a portal entered into one of its two
//! cells, as the baseline's floods do): the walk from `d` finds its
//! *reach* `R(d)`, every cell some line through `d` gets to, with a witness
//! each. A source cell `A` sees itself and `⋃ R(d)` over its portals; the
//! witness of a pair is the first exact one over `A`'s portals in
//! neighbour order (else the first).
//!
//! Before it searches, a walk with a bound follows *sampled lines*
//! ([`super::trace`]): two lines from random points of `d` to random
//! points of every portal into every cell of its bound (near cells first,
//! until too many of the lines have found nothing), each taken through
//! the cells exactly for as long as it leaves one through a portal. Every
//! cell such a line enters is settled with it as the witness, so the
//! search below only has to find the rest and prove the hidden ones
//! hidden: on `start.prt` the lines settle 87% of what the walks reach and
//! the sequences explored fall from 217,139 to 98,630.
//!
//! A sequence is extended through each
//! portal of its last cell into a cell not yet on it, while a line passes
//! every portal so far in order. The decision for an extension, cheapest
//! first:
//!
//! 1. the parent's witness line, if it also passes the new portal (checked
//!    exactly: [`super::sight::passes_in`]; strictly for open lines);
//! 2. the lines through the centres of the sequence's beams ([`beam`]:
//!    for five sample points of the first portal, the convex polygon of
//!    directions through every portal so far, kept per level and clipped
//!    by the new portal's projection), each checked exactly on every
//!    portal of the sequence (strictly for open lines). They find a line
//!    deep inside wide sequences, which the parent's witness, running
//!    near an edge of the parent's portals, often misses;
//! 3. exact side tests (`orient3d` on exact `f64` points — the vertices,
//!    or for windings without exact `f64` vertices the corners of the
//!    tightest `f64` boxes around the exact ones, [`Ctx::pts`] — each plane
//!    filtered once: [`Orient3dPlane`]) that prove no
//!    line passes: the new portal lies strictly behind the plane of a
//!    portal crossed before, or behind a separating plane of two portals
//!    crossed before (planes through an edge of one and a vertex of the
//!    other, the earlier one on the closed back side, the later one on the
//!    closed front side; used only when the later portal is strictly in
//!    front of the earlier one's plane, so that the two polygons are
//!    disjoint and every line crosses the plane forward in between, or
//!    lies in it: either way it is on the closed front side from its
//!    crossing of the later portal on, where the new portal comes). This
//!    is Quake's separator test, decided exactly, for every pair of the
//!    sequence; it needs no cone. For open lines: on the closed back side
//!    of an earlier portal's plane, or of a separating plane that neither
//!    polygon lies in (then the relative interiors lie strictly on its two
//!    sides, and a line through them is strictly in front of it after the
//!    later portal). The separating planes of a directed portal and a
//!    later portal depend on nothing else, so all walks share them through
//!    a cache in the run's context (capped at `SEP_CACHE_ITEMS` entries
//!    and planes; past it they are computed again), and each walk level
//!    keeps its planes with their filters;
//! 4. two cheap candidate lines (through the first portal's centre, or the
//!    parent witness's point on it, and the new portal's centre), checked
//!    exactly on every portal of the sequence (strictly for open lines);
//!    then the line through the centre of the beam from the parent
//!    witness's point on the first portal ([`Ctx::witness_beam`]: that
//!    point sees through the parent's portals when the fixed samples'
//!    beams are empty; built afresh, one clip per level), checked the
//!    same way;
//! 5. the cone of the sequence ([`super::cone::Cone`]): the parent's cone
//!    with the new rows inserted (past the parent's lineality line when a
//!    new row is not zero on it, [`super::cone::Cone::extended_past_lineality`];
//!    built from all rows when every new row is), then
//!    [`super::cone::Cone::decide`]. Every
//!    level keeps its cone, so a sequence's cone costs the insertion of
//!    its last portal's rows; a level decided without one gets it on
//!    demand, the same way from its parent's ([`Ctx::ensure_cone`]), so the
//!    cone of a sequence never depends on what was built before. Its
//!    candidate points give witness lines, checked exactly; when none
//!    passes (thin cones, whose lines a rounded construction rarely hits),
//!    the witness is kept as an `f64` construction and marked inexact (the
//!    pair is visible by the cone's exact decision). The candidates are
//!    roots of `q` on segments from the cone's mean (so inside it), built
//!    first from the rays' `f64` cross products as they are (cheap); when
//!    none of those passes, again from ray directions rounded from the
//!    exact rays where the `f64` ones lost their digits (on `start.prt`
//!    10% of the visible cones need the second round, and 2,100 of 69,535
//!    stay without an exact line; the beams take most of the wide cones
//!    first).
//!
//! # Bounds and reuse
//!
//! Every subtree of the walk from `d` carries a sorted bound of the cells it
//! may reach: a line through a sequence passes every suffix of it, so the
//! subtree below portal `e` sees only cells of `R(e)`. The bound below `e`
//! is the parent's cut by `R(e)` when the walk from `e` has finished, else
//! by the baseline's cheap superset of it (`might`, with pruning: see
//! [`super::pvs::Prune`]; with [`super::pvs::Prune::Auto`] a portal whose
//! `might` flood grew past the cap has none), else it is the parent's. The walk does not enter
//! a cell outside its bound, does not enter a portal whose bound holds no
//! cell without an exact witness yet (and whose cell has one), and stops
//! when its whole root bound has exact witnesses. Every bound contains
//! everything truly reachable, so this prunes only hidden cells or cells
//! already witnessed, and the walk discovers every cell first at the same
//! sequence as without any bound below its root (the sampled lines, aimed
//! at the root bound's cells, settle the same cells first): visible sets
//! do not depend on the bounds, the schedule, the sources asked for or the
//! number of threads, and the witnesses depend on none of them but the
//! root bounds, through the sampled lines' targets (tests that compare
//! witnesses across root bounds turn the lines off). Only the count of
//! sequences explored depends on more. (This
//! relies on every decision being right: a cone that says hidden where a
//! line passes makes a walk's reach miss a cell, and then the bounds can
//! change which witness comes first — as a case on a piece of
//! `lqdm13_a3.prt` did before [`Cone::decide`] searched totally isotropic
//! faces: test `cone_of_a_grazing_chain_is_visible`.)
//!
//! *Cells out of reach.* Each new level also drops from its subtree's
//! bound the cells still sought whose every portal lies behind one of its
//! side-test planes (its portal's plane, or a separating plane of an
//! earlier portal and its own: [`Ctx::out_of_reach`]). A line through the
//! sequence is on the closed front side of each such plane from its
//! crossing of the level's portal on, so it enters no such cell at any
//! depth below. The cell's portals are tested as one point set (exact
//! vertices, or for windings without exact `f64` vertices the corners of
//! tight `f64` boxes around each exact vertex: [`sight::enclosing_points`]),
//! so a plane must hold them all. Without it, a walk went on through every
//! visible sequence towards cells it could never reach until each was
//! proven hidden extension by extension; with it (and the separating
//! planes of inexact windings, from the same point sets) the whole
//! `lqdm13_a3` explores 4.6 M sequences instead of 16.0 M, and `start.prt`
//! 217k instead of 642k, with the same output (tests
//! `cells_out_of_reach_are_not_entered`,
//! `dropping_cells_out_of_reach_keeps_results`).
//!
//! A finished walk also keeps its *pair reach*: for each portal `e` entered
//! first, a superset of the cells that lines through `d` and then `e` reach
//! (the cells found below `e`, and the bounds of subtrees below `e` skipped
//! as settled; none for a subtree the walk left unfinished). A sequence
//! `…, e, f, …` passes `e` then `f`, so a walk that meets `f` after `e`
//! enters the next cell only if the finished walk of `e` lists it for `f`,
//! and cuts the bound below `f` by that list. On `start.prt` this removes
//! a quarter of the sequences with the same output (test
//! `pair_and_suffix_reach_bounds_hold_the_exact_reach` checks the lists against
//! walks on their own).
//!
//! A finished walk also keeps its *tree* ([`Trie`]): every visible
//! sequence it went through, with the cells entered below each one. A
//! line through a sequence `…, e_1, …, e_k, …` passes the suffix
//! `e_1, …, e_k`, so a walk that has `e_1, …, e_k` as consecutive portals
//! follows the node of that suffix in `e_1`'s finished tree (for every
//! `e_1` on its path whose walk is finished, longest suffix first). An
//! extension that the finished walk tried and that is not a child there
//! (and was not skipped as settled) is passed by no line: it is dropped
//! with no test at all. And when every cell entered below the node is
//! settled (for nodes whose subtree was finished and skipped nothing) the
//! subtree is skipped. The finished walk from the reverse of the new
//! portal serves too: if its tree excludes a prefix of the reversed
//! sequence (a suffix of this one, reversed), no line passes. The pair
//! reach is the trees' first level; on `start.prt` the trees drop 291,054
//! extensions untested by suffixes and 120,299 by reversals, and cut the
//! sequences from 1,065,370 to 642,027; they drop only extensions no line
//! passes and subtrees with nothing new, so the output does not change. Skipped
//! subtrees are not kept (only a bit in their parent), so the trees cost
//! one node per visible sequence (test
//! `pair_and_suffix_reach_bounds_hold_the_exact_reach` checks them against
//! the trees of walks on their own).
//!
//! Walks with small bounds go first (the baseline's order), and the walk at
//! position `i` uses exactly the reach of the walks at positions below
//! `i − WINDOW` (it waits for them), so the sequence counts are the same for
//! any number of threads. Shards of sources reuse only their own walks and
//! explore at least as many sequences as one run. A run has one
//! convention, so the reach it reuses is always of that convention; the
//! baseline's and `might`'s bounds contain the closed reach, hence the open
//! one, and prune both. Setting the environment variable `AP_EXACT_STATS`
//! prints how the extensions were decided.

use std::rc::Rc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use num_bigint::BigInt;
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use smallvec::SmallVec;

use super::beam::{self, Beam, Chart};
use super::cone::{Cone, Decision};
use super::pvs::Lines;
use super::sight::Plane3;
use super::sight::{self, centroid, line_points, passes_in, ClipCache, Geometry, Row, Step, V3};
use super::trace::{self, Sink, Tracer};
use super::window;
use super::Model;
use crate::kernel::predicates::Orient3dPlane;
use crate::kernel::Sign;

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

/// Conservative bounds used for pruning (the baseline's, or the cheap
/// `might` sets).
pub(crate) struct Bounds {
    /// Per directed portal (`2 p`: into `cells[1]`; `2 p + 1`: into
    /// `cells[0]`): a superset of the cells lines through it reach, sorted;
    /// `None`: no bound (every cell; [`super::pvs::Prune::Auto`] drops the
    /// bounds too loose to pay).
    pub reach: Vec<Option<Vec<u32>>>,
}

impl Bounds {
    /// The bound of directed portal `d`, if it has one.
    fn of(&self, d: usize) -> Option<&[u32]> {
        self.reach[d].as_deref()
    }
}

struct Ctx<'a> {
    model: &'a Model,
    geom: &'a Geometry,
    bounds: Option<&'a Bounds>,
    /// Which lines count.
    lines: Lines,
    /// Per directed portal `a`, the separating planes of `a` and each
    /// portal `b` met after it (`None`: they do not apply), shared by all
    /// walks: see [`Ctx::separators_of`].
    seps: Vec<Mutex<SepCache>>,
    /// Entries plus planes held in `seps`, to cap its memory.
    sep_items: AtomicUsize,
    /// Pairs whose separating planes were computed but not kept (the
    /// cache full), for `AP_EXACT_STATS`.
    sep_uncached: AtomicUsize,
    /// Cones extended from their parent's and built from all rows, for
    /// `AP_EXACT_STATS`.
    cones: [AtomicUsize; 2],
    /// Per portal, points whose convex hull holds it: its vertices when
    /// they are exact `f64`, else corners of boxes around them
    /// ([`sight::enclosing_points`]; `None`: too far from their roundings,
    /// or not usable).
    pts: Vec<Option<Vec<[f64; 3]>>>,
    /// Per cell, points whose convex hull holds every portal of the cell
    /// that a line can cross (`None`: some portal has vertices too far
    /// from their `f64` roundings): see [`Ctx::out_of_reach`].
    cell_pts: Vec<Option<Vec<[f64; 3]>>>,
    /// Whether walks drop cells out of reach from their bounds (on; tests
    /// compare with walks that do not).
    drop_cells: bool,
    /// Whether walks first follow sampled lines ([`super::trace`]; on;
    /// tests that compare witnesses across bounds turn it off, as the
    /// lines are aimed at the bounds' cells).
    sample: bool,
    /// Per cell, where the sampled lines take it to be
    /// ([`trace::cell_centres`]).
    centres: Vec<[f64; 3]>,
    /// The clipped steps of pairs of directed portals, shared by the
    /// walks and their sampled lines.
    clips: ClipCache,
}

/// One directed portal's cached separating planes, by later portal
/// (`None`: none apply).
type SepCache = FxHashMap<u32, Option<Arc<[Sep]>>>;

/// The separator cache holds at most this many entries plus planes; past
/// it, separating planes are computed again when needed. On `lqdm13_a3`
/// an item costs about 18 bytes with the table's overhead (the whole map's
/// peak memory grew by 115 MB for 6.3 M more items), so the cap is about
/// 150 MB; at the
/// earlier cap of `2^21` the whole map computed most pairs again (a
/// twentieth of its sources alone needs 3 M items).
const SEP_CACHE_ITEMS: usize = 1 << 23;

impl<'a> Ctx<'a> {
    /// The walk's context: the portal planes of `geom`'s directed portals.
    fn new(
        model: &'a Model,
        geom: &'a Geometry,
        bounds: Option<&'a Bounds>,
        lines: Lines,
    ) -> Ctx<'a> {
        let pts: Vec<Option<Vec<[f64; 3]>>> = geom
            .portals
            .iter()
            .map(|g| {
                g.usable
                    .then(|| sight::enclosing_points(g, geom.grid))
                    .flatten()
            })
            .collect();
        Ctx {
            model,
            geom,
            bounds,
            lines,
            seps: (0..geom.steps.len()).map(|_| Mutex::default()).collect(),
            sep_items: AtomicUsize::new(0),
            sep_uncached: AtomicUsize::new(0),
            cones: Default::default(),
            cell_pts: (0..model.cells)
                .map(|c| {
                    let mut cell: Vec<[f64; 3]> = Vec::new();
                    for &(p, _) in model.neighbors(c) {
                        if !geom.portals[p].usable {
                            // (Never crossed: the walk has no step for it.)
                            continue;
                        }
                        for &v in pts[p].as_ref()? {
                            if !cell.contains(&v) {
                                cell.push(v);
                            }
                        }
                    }
                    Some(cell)
                })
                .collect(),
            pts,
            drop_cells: true,
            sample: true,
            centres: trace::cell_centres(model),
            clips: ClipCache::new(geom),
        }
    }

    /// The separating planes of directed portal `a` (crossed first) and
    /// portal `b` (crossed later), of their point sets [`Ctx::pts`], when
    /// `b`'s lie strictly in front of `a`'s plane ([`separators`]); cached.
    fn separators_of(&self, a: usize, b: usize) -> Option<Arc<[Sep]>> {
        if let Some(hit) = self.seps[a].lock().expect("no panics").get(&(b as u32)) {
            return hit.clone();
        }
        let (ga, gb) = (&self.geom.portals[a / 2], &self.geom.portals[b]);
        let apart = match (&self.geom.steps[a], &self.pts[a / 2], &self.pts[b]) {
            (Some(st), Some(_), Some(pb)) => pb.iter().all(|&w| {
                let side = match &st.plane {
                    Some(pl) => pl.side(w),
                    None => sight::side_of_step(st, w, self.geom.grid),
                };
                side == Sign::Positive
            }),
            _ => false,
        };
        let planar = ga.exact_f64 && gb.exact_f64;
        let planes: Option<Arc<[Sep]>> = apart
            .then(|| {
                let (pa, pb) = (&self.pts[a / 2], &self.pts[b]);
                Some(separators(
                    pa.as_deref()?,
                    pb.as_deref()?,
                    planar,
                    self.lines,
                ))
            })
            .flatten()
            .filter(|v| !v.is_empty())
            .map(Arc::from);
        let n = 1 + planes.as_ref().map_or(0, |v| v.len());
        if self.sep_items.load(Ordering::Relaxed) + n <= SEP_CACHE_ITEMS {
            self.sep_items.fetch_add(n, Ordering::Relaxed);
            self.seps[a]
                .lock()
                .expect("no panics")
                .insert(b as u32, planes.clone());
        } else {
            self.sep_uncached.fetch_add(1, Ordering::Relaxed);
        }
        planes
    }
}

/// A decided extension: the witness line, its exact Plücker vector,
/// whether it was checked exactly, the cone when one was built, and the
/// beams of the sequence.
type Extension = ([[f64; 3]; 2], [BigInt; 6], bool, Option<Cone>, Beams);

/// The beams of a sequence, one per sample point of its first portal
/// ([`beam`]; `None`: empty).
type Beams = SmallVec<[Option<Beam>; beam::SAMPLES]>;

/// One level of the walk.
struct Level {
    step: Arc<Step>,
    /// The witness line through the sequence up to here, and its exact
    /// Plücker vector, and whether it was verified.
    line: [[f64; 3]; 2],
    pi: [BigInt; 6],
    exact: bool,
    /// The cone of the sequence up to here, built on demand
    /// ([`Ctx::ensure_cone`]; `Some(None)`: its rows lack the rank).
    cone: Option<Option<Cone>>,
    /// The cells the subtree below may reach, sorted (`None`: unbounded).
    bound: Option<Rc<[u32]>>,
    /// The separating planes of each earlier portal and this one, built
    /// on demand with their filters (see [`separators`]; none for pairs
    /// where they do not apply).
    seps: Option<Vec<Plane3>>,
    /// The beams of the sequence up to here (none at the first portal,
    /// whose beams are unbounded).
    beams: Beams,
}

/// A separating plane of two portals `a`, `b` by indices into their point
/// sets ([`Ctx::pts`]): through points `i`, `i + 1` (an edge, for exact
/// vertices) of `a`'s (`of_a`) or of `b`'s, and point `v` of the other's;
/// `front` as in [`Plane3`]. (Twelve bytes where the
/// filtered plane takes 128: the run caches many; walk levels keep the
/// planes of their own pairs.)
#[derive(Debug, Clone, Copy)]
struct Sep {
    i: u32,
    v: u32,
    of_a: bool,
    front: Sign,
}

impl Sep {
    /// The plane, from the two portals' point sets.
    fn plane(&self, a: &[[f64; 3]], b: &[[f64; 3]]) -> Plane3 {
        let (e, o) = if self.of_a { (a, b) } else { (b, a) };
        let i = self.i as usize;
        Plane3::new([e[i], e[(i + 1) % e.len()], o[self.v as usize]], self.front)
    }
}

/// The separating planes of portals `a` (crossed first) and `b` (crossed
/// later), given as point sets whose convex hulls hold them ([`Ctx::pts`]:
/// the vertices, exact `f64`, or corners of boxes around them), with `b`'s
/// points strictly in front of `a`'s plane (so the closed polygons are
/// disjoint): planes through two points of one set and a point of the
/// other (consecutive points of a polygon's set: an edge, or near one) with
/// all of `a`'s points on the closed back side and all of `b`'s on the
/// closed front side, one of them strictly in front. A line crossing `a`
/// and then `b` is in front of each of them (closed) from its crossing of
/// `b` on: its plane function is `≤ 0` at the first crossing and `≥ 0` at
/// the second, which comes strictly later because the polygons are
/// disjoint. For [`Lines::Open`] `a` must also have a point strictly
/// behind: then neither polygon lies in the plane (a box around a vertex
/// in the plane has corners on both sides of it, or on it), so their
/// relative interiors lie strictly on the two sides, and a line through
/// them is *strictly* in front from its crossing of `b` on. `planar`: both
/// sets are exact planar polygons, whose zeros in each other's planes are
/// known without a test.
fn separators(a: &[[f64; 3]], b: &[[f64; 3]], planar: bool, lines: Lines) -> Vec<Sep> {
    // Which signs `orient3d(e0, e1, v, ·)` takes on `poly`: (some
    // positive, some negative), stopping once both occur. Points known to
    // lie in the plane (`zero`) are not tested.
    let signs = |plane: &Orient3dPlane, poly: &[[f64; 3]], zero: &dyn Fn(usize) -> bool| {
        let (mut pos, mut neg) = (false, false);
        for (k, &w) in poly.iter().enumerate() {
            if zero(k) {
                continue;
            }
            match plane.sign(w) {
                Sign::Positive => pos = true,
                Sign::Negative => neg = true,
                Sign::Zero => {}
            }
            if pos && neg {
                break;
            }
        }
        (pos, neg)
    };
    // Which vertices of each polygon lie in the other's plane (exactly
    // planar polygons, so the plane of their first three vertices). A
    // candidate plane through an edge of one and a vertex in that one's
    // plane is that plane (or degenerate): every vertex of the edge's
    // polygon, and every vertex of the other one in that plane, is a zero
    // there. Those are the exact zeros real maps are full of (portals
    // sharing edges and planes), each of which the filter would send to
    // the adaptive predicate.
    let in_plane_of = |p: &[[f64; 3]], q: &[[f64; 3]]| -> SmallVec<[bool; 16]> {
        if !planar {
            return q.iter().map(|_| false).collect();
        }
        let plane = Orient3dPlane::new(p[0], p[1], p[2]);
        q.iter().map(|&w| plane.sign(w) == Sign::Zero).collect()
    };
    let (b_in_a, a_in_b) = (in_plane_of(a, b), in_plane_of(b, a));
    let mut out = Vec::new();
    for (of_a, edge_of, other, other_in) in [(true, a, b, &b_in_a), (false, b, a, &a_in_b)] {
        let m = edge_of.len();
        for i in 0..m {
            let (e0, e1) = (edge_of[i], edge_of[(i + 1) % m]);
            for (vi, &v) in other.iter().enumerate() {
                let plane = Orient3dPlane::new(e0, e1, v);
                let own = other_in[vi];
                let edge_zero = |k: usize| own || k == i || k == (i + 1) % m;
                let other_zero = |k: usize| k == vi || (own && other_in[k]);
                let (zero_a, zero_b): (&dyn Fn(usize) -> bool, &dyn Fn(usize) -> bool) = if of_a {
                    (&edge_zero, &other_zero)
                } else {
                    (&other_zero, &edge_zero)
                };
                // For exactly planar polygons (strictly convex, in cyclic
                // order, no three vertices collinear) and a vertex off the
                // edge's polygon's plane, each polygon's signs follow from
                // one or two of its vertices: the edge's polygon lies in
                // its plane on one side of the edge's line, which is where
                // the candidate meets that plane, so its other vertices
                // are all strictly on one side (the next one tells which);
                // the vertex's polygon lies in the angle its two
                // neighbours span at the vertex, so its other vertices
                // take exactly the signs the neighbours take (a neighbour
                // in the plane leaves the other strictly off it; both in
                // it, the plane is that polygon's and all are zeros).
                let quick = planar && !own;
                let pattern = |poly: &[[f64; 3]], zero: &dyn Fn(usize) -> bool, edge: bool| {
                    if !quick {
                        return signs(&plane, poly, zero);
                    }
                    let n = poly.len();
                    let ks = if edge {
                        [(i + 2) % n, (i + 2) % n]
                    } else {
                        [(vi + n - 1) % n, (vi + 1) % n]
                    };
                    let (mut pos, mut neg) = (false, false);
                    for k in ks {
                        match plane.sign(poly[k]) {
                            Sign::Positive => pos = true,
                            Sign::Negative => neg = true,
                            Sign::Zero => {}
                        }
                    }
                    (pos, neg)
                };
                let (a_pos, a_neg) = pattern(a, zero_a, of_a);
                if a_pos && a_neg {
                    continue;
                }
                let (b_pos, b_neg) = pattern(b, zero_b, !of_a);
                // `a` on the closed back side (strictly, some vertex, for
                // open lines), `b` on the closed front side and not in
                // the plane.
                for (front, a_front, a_back, b_front, b_back) in [
                    (Sign::Positive, a_pos, a_neg, b_pos, b_neg),
                    (Sign::Negative, a_neg, a_pos, b_neg, b_pos),
                ] {
                    if !a_front && !b_back && b_front && (lines == Lines::Closed || a_back) {
                        out.push(Sep {
                            i: i as u32,
                            v: vi as u32,
                            of_a,
                            front,
                        });
                    }
                }
            }
        }
    }
    out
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
    let lineality = common_line(steps).map(|l| sight::real_units(&l, grid));
    Cone::build(rows, tags, lineality)
}

/// A directed portal: `2 p` is portal `p` entered into `cells[1]`, `2 p + 1`
/// into `cells[0]` (the order of [`Bounds::reach`] and [`Geometry::steps`]).
pub(super) fn directed(model: &Model, p: usize, into: usize) -> usize {
    if model.portals[p].cells[1] == into {
        2 * p
    } else {
        2 * p + 1
    }
}

/// The position of directed portal `dp` among the neighbours of `cell`
/// (the index the trees' [`TNode::excludes`] takes).
fn neighbor_index(model: &Model, cell: usize, dp: usize) -> Option<u32> {
    model
        .neighbors(cell)
        .iter()
        .position(|&(p, o)| directed(model, p, o) == dp)
        .map(|i| i as u32)
}

/// What the walk from one directed portal found.
struct PortalRun {
    stats: Stats,
    /// The cells some line through the portal reaches, sorted (the cell
    /// entered included, unless the portal has no area).
    reach: Vec<u32>,
    /// A witness for each of them, by cell.
    witnesses: Vec<Witness>,
    sequences: u64,
    /// Per directed portal `e` entered first from the cell behind this
    /// one, sorted by `e`: a superset of the cells that lines through
    /// this portal and then `e` reach (the cells found in the subtree
    /// below `e`, and the bounds of its subtrees skipped because all their
    /// cells were settled). Missing for subtrees the walk left unfinished.
    pairs: Vec<(u32, Vec<u32>)>,
    /// The tree of the walk's visible sequences ([`Trie`]).
    trie: Trie,
}

/// No node.
const NO_NODE: u32 = u32::MAX;

/// A node of a [`Trie`]: the sequence of its parent extended by directed
/// portal `dp`, which some line passes.
#[derive(Debug, Clone, Copy)]
struct TNode {
    dp: u32,
    first_child: u32,
    next_sibling: u32,
    /// The cells entered in the subtree: `events[k..end]` of the trie, for
    /// node `k` (each node adds its own cell, in walk order).
    end: u32,
    /// How many neighbours of the node's cell the walk tried (all of them
    /// unless the walk stopped inside the subtree). A tried extension that
    /// is not a child is passed by no line, unless it was skipped.
    tried: u32,
    /// The tried extensions skipped as settled (bit `i`: neighbour `i`;
    /// `skipped_far`: some neighbour from 64 on), which may be passed.
    skipped: u64,
    skipped_far: bool,
    /// Whether the cells are a superset of what lines through the sequence
    /// reach: nothing in the subtree was skipped, and (once the walk is
    /// over) the subtree was finished.
    cells_hold: bool,
}

impl TNode {
    /// Whether extension `index` (a neighbour of the node's cell), not
    /// being a child, is passed by no line.
    fn excludes(&self, index: u32) -> bool {
        index < self.tried
            && if index < 64 {
                self.skipped & (1 << index) == 0
            } else {
                !self.skipped_far
            }
    }
}

/// The visible sequences of a finished walk from `d`, as a tree rooted at
/// `d` (node 0), with the cells entered below each node. A later walk
/// whose sequence holds `d, e_1, …, e_k` as consecutive portals follows
/// the node of that suffix: lines through its sequence pass the suffix, so
/// an extension the node [excludes](TNode::excludes) is passed by no line,
/// and cells of a node that hold bound the subtree.
///
/// Skipped subtrees are not recorded (they would cost memory in
/// proportion to their bounds): they only mark their parent's bit and make
/// the cells of their ancestors not hold.
#[derive(Debug, Default)]
struct Trie {
    nodes: Vec<TNode>,
    events: Vec<u32>,
}

impl Trie {
    /// A new open node below `parent` (`NO_NODE` for the root), entering
    /// `cell` through `dp`.
    fn push_node(&mut self, parent: u32, dp: u32, cell: u32) -> u32 {
        let k = self.nodes.len() as u32;
        debug_assert_eq!(self.events.len(), self.nodes.len());
        let next_sibling = if parent == NO_NODE {
            NO_NODE
        } else {
            std::mem::replace(&mut self.nodes[parent as usize].first_child, k)
        };
        self.nodes.push(TNode {
            dp,
            first_child: NO_NODE,
            next_sibling,
            end: k + 1,
            tried: 0,
            skipped: 0,
            skipped_far: false,
            cells_hold: true,
        });
        self.events.push(cell);
        k
    }

    /// The children of `node`, last pushed first.
    fn children(&self, node: u32) -> impl Iterator<Item = u32> + '_ {
        let first = self.nodes[node as usize].first_child;
        std::iter::successors((first != NO_NODE).then_some(first), |&c| {
            let next = self.nodes[c as usize].next_sibling;
            (next != NO_NODE).then_some(next)
        })
    }

    fn child(&self, node: u32, dp: u32) -> Option<u32> {
        self.children(node)
            .find(|&c| self.nodes[c as usize].dp == dp)
    }

    /// The cells of `node`, when they hold.
    fn cells(&self, node: u32) -> Option<&[u32]> {
        let n = &self.nodes[node as usize];
        n.cells_hold
            .then(|| &self.events[node as usize..n.end as usize])
    }
}

impl PortalRun {
    /// The pair reach through this portal and then directed portal `e`,
    /// when the walk finished that subtree.
    fn pair(&self, e: usize) -> Option<&[u32]> {
        self.pairs
            .binary_search_by_key(&(e as u32), |(k, _)| *k)
            .ok()
            .map(|i| self.pairs[i].1.as_slice())
    }
}

/// How extensions were decided: by the parent's witness, a cheap
/// candidate, the cone (hidden), the cone (visible), of those the ones
/// without an exact witness, by side tests (hidden); and the visible cones
/// whose cheap candidates all failed (built again from precise roundings);
/// the extensions dropped with no test by a suffix's node in a finished
/// walk's tree, and by the reversal's ([`Ctx::reversal_hidden`]); by a
/// beam's line ([`beam`]); the cells dropped from subtrees' bounds as
/// out of reach ([`Ctx::out_of_reach`]); by the line of the beam from
/// the parent witness's point ([`Ctx::witness_beam`]); and the sampled
/// lines followed and the cells they found ([`super::trace`]).
type Stats = [u64; 14];

/// The walks of finished directed portals (`None`: not available to this
/// walk).
type Done<'a> = dyn Fn(usize) -> Option<&'a PortalRun> + 'a;

/// Records that the extension through neighbour `index` of the last node
/// of `stack` was skipped as settled: its bit, and the cells of every node
/// on the stack no longer hold.
fn skip_in(trie: &mut Trie, stack: &[u32], index: u32) {
    let top = *stack.last().expect("a node per level");
    let n = &mut trie.nodes[top as usize];
    if index < 64 {
        n.skipped |= 1 << index;
    } else {
        n.skipped_far = true;
    }
    for &k in stack.iter().rev() {
        let n = &mut trie.nodes[k as usize];
        if !n.cells_hold {
            break;
        }
        n.cells_hold = false;
    }
}

/// The members of a bit set, ascending.
fn bits_to_sorted(bits: &[u64]) -> Vec<u32> {
    let mut out = Vec::new();
    for (i, &w) in bits.iter().enumerate() {
        let mut w = w;
        while w != 0 {
            out.push((64 * i) as u32 + w.trailing_zeros());
            w &= w - 1;
        }
    }
    out
}

/// `a ∩ b` of sorted lists.
fn intersect_sorted(a: &[u32], b: &[u32]) -> Vec<u32> {
    let mut out = Vec::with_capacity(a.len().min(b.len()));
    crate::sorted::intersect_with(a, b, |x| out.push(x));
    out
}

impl Ctx<'_> {
    /// Whether exact side tests show that no line through `levels` passes
    /// `step`: its whole portal lies strictly behind the plane of a portal
    /// crossed before (a forward line is in front of each plane after
    /// crossing it), or behind a separating plane of two portals crossed
    /// before ([`separators`]). For [`Lines::Open`], on the closed
    /// back side (a line through the relative interiors, strictly in order,
    /// is strictly in front of each plane after crossing it).
    fn hidden(&self, levels: &mut [Level], step: &Step) -> bool {
        let g = &self.geom.portals[step.portal];
        let lines = self.lines;
        for l in levels.iter() {
            let behind = match &l.step.plane {
                Some(pl) if g.exact_f64 => pl.all_behind(&g.approx, lines),
                // Polygons without exact `f64` vertices: the same test on
                // the grid, in big integers.
                _ => g.verts.iter().zip(&g.verts_f).all(|(w, wf)| {
                    let s = sight::side_grid(&l.step, w, wf);
                    s == Sign::Negative || (s == Sign::Zero && lines == Lines::Open)
                }),
            };
            if behind {
                return true;
            }
        }
        let Some(pts) = self.pts[step.portal].as_deref() else {
            return false;
        };
        let n = levels.len();
        if n < 2 {
            return false;
        }
        // Separating planes of each pair of portals crossed so far, the
        // last one's pairs first (they are the tightest most often).
        for j in (1..n).rev() {
            self.ensure_seps(levels, j);
            let behind = levels[j]
                .seps
                .as_ref()
                .expect("built")
                .iter()
                .any(|sp| sp.all_behind(pts, lines));
            if behind {
                return true;
            }
        }
        false
    }

    /// Makes sure `levels[j].seps` holds the separating planes of each
    /// earlier portal and level `j`'s, with their filters.
    fn ensure_seps(&self, levels: &mut [Level], j: usize) {
        if levels[j].seps.is_some() {
            return;
        }
        let seps = self.seps_before(levels[..j].iter().map(|l| &*l.step), levels[j].step.portal);
        levels[j].seps = Some(seps);
    }

    /// The separating planes of each portal crossed in `earlier` and
    /// portal `later` ([`Ctx::separators_of`]), with their filters.
    fn seps_before<'s>(
        &self,
        earlier: impl Iterator<Item = &'s Step>,
        later: usize,
    ) -> Vec<Plane3> {
        let Some(vb) = self.pts[later].as_deref() else {
            return Vec::new();
        };
        earlier
            .filter_map(|st| {
                let d = directed(self.model, st.portal, st.into);
                let va = self.pts[st.portal].as_deref()?;
                let seps = self.separators_of(d, later)?;
                Some(seps.iter().map(|sp| sp.plane(va, vb)).collect::<Vec<_>>())
            })
            .flatten()
            .collect()
    }

    /// Whether no line through a sequence gets to `cell` after crossing
    /// its last portal: every portal of the cell lies strictly behind (for
    /// [`Lines::Open`], on the closed back side of) that portal's `plane`
    /// or one of its separating planes `seps` with an earlier portal
    /// ([`Ctx::seps_before`]). These are the side tests of
    /// [`Ctx::hidden`]: a line through the sequence is on the closed front
    /// side of each of them from its crossing of the level's portal on, so
    /// it crosses no portal behind one later, at any depth — and a cell is
    /// entered only through one of its portals. One plane must hold all
    /// of the cell's portals (the hull of [`Ctx::cell_pts`]); a portal
    /// hidden by one plane and another by a second keep the cell (on
    /// `lqdm13_a3`, testing portal by portal dropped no more).
    fn out_of_reach(&self, plane: Option<&Plane3>, seps: &[Plane3], cell: u32) -> bool {
        let Some(pts) = &self.cell_pts[cell as usize] else {
            return false;
        };
        let lines = self.lines;
        plane
            .into_iter()
            .chain(seps)
            .any(|pl| pl.all_behind(pts, lines))
    }

    fn check_all(&self, levels: &[Level], step: &Step, line: [[f64; 3]; 2]) -> Option<[BigInt; 6]> {
        sight::line_through_in(
            self.geom,
            levels.iter().map(|l| &*l.step).chain([step]),
            line,
            self.lines,
        )
    }

    /// Decides the extension of `levels` by `step`; on success the witness.
    fn extend(
        &self,
        levels: &mut [Level],
        charts: &[Chart],
        step: &Step,
        stats: &mut Stats,
    ) -> Option<Extension> {
        let last = levels.last().expect("a sequence has a first portal");
        let at_first = levels.len() == 1;
        let beams: Beams = charts
            .iter()
            .enumerate()
            .map(|(i, c)| {
                if at_first {
                    c.through(None, &step.verts)
                } else {
                    c.through(Some(last.beams[i].as_ref()?), &step.verts)
                }
            })
            .collect();
        // 1. the parent's witness
        if last.exact && sight::passes_line(last.line, &last.pi, step, self.lines) {
            stats[0] += 1;
            return Some((last.line, last.pi.clone(), true, None, beams));
        }
        // 2. the lines through the beams' centres
        for (c, b) in charts.iter().zip(&beams) {
            if let Some(b) = b {
                let line = c.line(b, &step.verts);
                if let Some(pi) = self.check_all(levels, step, line) {
                    stats[9] += 1;
                    return Some((line, pi, true, None, beams));
                }
            }
        }
        // 3. cheap proofs that no line passes
        if self.hidden(levels, step) {
            stats[5] += 1;
            return None;
        }
        let last = levels.last().expect("a sequence has a first portal");
        // 4. cheap candidates
        let c_new = centroid(&step.verts);
        let first = &levels[0].step;
        for a in [centroid(&first.verts), last.line[0]] {
            let line = [a, c_new];
            if let Some(pi) = self.check_all(levels, step, line) {
                stats[1] += 1;
                return Some((line, pi, true, None, beams));
            }
        }
        // 4b. the beam from the parent witness's point
        if let Some((line, pi)) = self.witness_beam(levels, step) {
            stats[11] += 1;
            return Some((line, pi, true, None, beams));
        }
        // 5. the cone
        let n = levels.len();
        if n >= 2 {
            self.ensure_cone(levels, n - 1);
        }
        let parent = if n >= 2 {
            levels[n - 1].cone.as_ref().and_then(Option::as_ref)
        } else {
            None
        };
        let cone = self.child_cone(parent, &step.rows, n as u16, || {
            levels.iter().map(|l| &*l.step).chain([step]).collect()
        })?;
        let first = &levels[0].step;
        match cone.decide_with(self.lines, false) {
            Decision::Hidden => {
                stats[2] += 1;
                None
            }
            Decision::Visible(points, _) => {
                stats[3] += 1;
                // The first candidate whose line passes exactly; the first
                // line built goes to `fallback`.
                let passing = |points: &[[f64; 6]], fallback: &mut Option<[[f64; 3]; 2]>| {
                    points.iter().find_map(|x| {
                        let line = line_points(x, first, step)?;
                        fallback.get_or_insert(line);
                        Some((line, self.check_all(levels, step, line)?))
                    })
                };
                if let Some((line, pi)) = passing(&points, &mut None) {
                    return Some((line, pi, true, Some(cone), beams));
                }
                stats[6] += 1;
                let Decision::Visible(points, tights) = cone.decide(self.lines) else {
                    unreachable!("the same decision")
                };
                let mut fallback = None;
                if let Some((line, pi)) = passing(&points, &mut fallback) {
                    return Some((line, pi, true, Some(cone), beams));
                }
                // Snap to portal vertices met by a candidate.
                for t in &tights {
                    if let Some(line) = self.snap(levels, step, t) {
                        if let Some(pi) = self.check_all(levels, step, line) {
                            return Some((line, pi, true, Some(cone), beams));
                        }
                    }
                }
                stats[4] += 1;
                let line = fallback.unwrap_or([centroid(&first.verts), c_new]);
                let pi = self.geom.pi_real(line[0], line[1]);
                Some((line, pi, false, Some(cone), beams))
            }
        }
    }

    /// The line through the parent witness's point `a` on the first portal
    /// and the centre of the beam from `a` through every later portal of
    /// the sequence and `step`, if it passes (checked exactly). The fixed
    /// samples' beams ([`beam::charts`]) are often empty deep in a walk,
    /// while `a` sees through the parent's portals; on `start.prt` this
    /// decides a quarter of the extensions that went on to the cone as
    /// visible. The beam is built afresh (one clip per level), only for
    /// extensions that reach this step.
    fn witness_beam(&self, levels: &[Level], step: &Step) -> Option<([[f64; 3]; 2], [BigInt; 6])> {
        let last = levels.last()?;
        if levels.len() < 2 || !last.exact {
            return None;
        }
        let chart = beam::chart_at(&levels[0].step, last.line[0])?;
        let mut b: Option<Beam> = None;
        for st in levels[1..].iter().map(|l| &*l.step).chain([step]) {
            b = Some(chart.through(b.as_ref(), &st.verts)?);
        }
        let line = chart.line(b.as_ref()?, &step.verts);
        Some((line, self.check_all(levels, step, line)?))
    }

    /// The cone of a sequence whose last portal has `rows` (tagged `tag`),
    /// from its parent's (`None`: none), made the same way wherever it is
    /// needed: the parent's extended by `rows` (past its lineality line
    /// when it has one and a new row is not zero on it), else built from
    /// all rows of the sequence's `steps`; `None` when those lack the rank.
    fn child_cone<'s>(
        &self,
        parent: Option<&Cone>,
        rows: &[Arc<Row>],
        tag: u16,
        steps: impl FnOnce() -> Vec<&'s Step>,
    ) -> Option<Cone> {
        let extended = match parent {
            Some(p) if !p.has_lineality() => Some(p.extended(rows, tag)),
            Some(p) => p.extended_past_lineality(rows, tag),
            None => None,
        };
        if extended.is_some() {
            self.cones[0].fetch_add(1, Ordering::Relaxed);
            return extended;
        }
        self.cones[1].fetch_add(1, Ordering::Relaxed);
        build_cone(&steps(), self.geom.grid)
    }

    /// Makes sure `levels[i].cone` is set (`i ≥ 1`): the cone of the
    /// sequence up to level `i`, always made the same way whatever was
    /// built before (so witnesses do not depend on the walk's history): the
    /// cone of level `i − 1` with level `i`'s rows inserted, or built from
    /// all rows when that cone has lineality or does not exist.
    fn ensure_cone(&self, levels: &mut [Level], i: usize) {
        if levels[i].cone.is_some() {
            return;
        }
        if i >= 2 {
            self.ensure_cone(levels, i - 1);
        }
        let parent = if i >= 2 {
            levels[i - 1].cone.as_ref().and_then(Option::as_ref)
        } else {
            None
        };
        let cone = self.child_cone(parent, &levels[i].step.rows, i as u16, || {
            levels[..=i].iter().map(|l| &*l.step).collect()
        });
        levels[i].cone = Some(cone);
    }

    /// Whether the finished walk from the reverse of directed portal `dn`
    /// shows that no line passes the sequence of `levels` (through the
    /// cells `path_cells`) extended by `dn`. Visibility through a sequence
    /// is symmetric: a line crossing the portals forward in order, run
    /// backwards, crosses the reversed portals forward in the reverse
    /// order (the clip of each portal to the front of the one before
    /// keeps exactly the lines crossing in order, either way). So if that
    /// walk's tree excludes a prefix of the reversed sequence — a suffix
    /// of this one, reversed — no line passes this sequence.
    fn reversal_hidden(
        &self,
        done: &Done<'_>,
        levels: &[Level],
        path_cells: &[usize],
        dn: usize,
    ) -> bool {
        let Some(rev) = done(dn ^ 1) else {
            return false;
        };
        let t = &rev.trie;
        let mut node = 0u32;
        // The node after `rev(ds[i + 1])` lies in `path_cells[i + 1]`; its
        // child `rev(ds[i])` enters `path_cells[i]`.
        for (i, l) in levels.iter().enumerate().rev() {
            let dp = directed(self.model, l.step.portal, l.step.into) ^ 1;
            match t.child(node, dp as u32) {
                Some(c) => node = c,
                None => {
                    let index = neighbor_index(self.model, path_cells[i + 1], dp)
                        .expect("a portal of the path leaves its cell");
                    return t.nodes[node as usize].excludes(index);
                }
            }
        }
        false
    }

    /// A line through two exact portal vertices that a candidate with tight
    /// rows `tight` passes (both edges at the vertex tight).
    fn snap(&self, levels: &[Level], step: &Step, tight: &[u32]) -> Option<[[f64; 3]; 2]> {
        let mut pts: Vec<[f64; 3]> = Vec::new();
        let mut offset = 0u32;
        let steps = levels.iter().map(|l| &*l.step).chain(std::iter::once(step));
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

    /// The walk from directed portal `d` (see [`directed`]): every cell a
    /// line through `d` reaches, with witnesses. `done` gives the exact
    /// reach of finished directed portals, which bounds every subtree below
    /// them (a line through a sequence passes each of its suffixes).
    fn portal_walk(&self, d: usize, done: &Done<'_>) -> PortalRun {
        let p0 = d / 2;
        let portal = &self.model.portals[p0];
        let c1 = if d % 2 == 0 {
            portal.cells[1]
        } else {
            portal.cells[0]
        };
        let a = portal.other(c1);
        let mut out = PortalRun {
            reach: Vec::new(),
            witnesses: Vec::new(),
            sequences: 0,
            stats: [0; 14],
            pairs: Vec::new(),
            trie: Trie::default(),
        };
        let Some(step0) = self.geom.steps[d].as_ref() else {
            return out;
        };
        let words = self.model.cells.div_ceil(64);
        let root_bound: Option<Rc<[u32]>> = self.bounds.and_then(|b| b.of(d)).map(Rc::from);
        let mut found = Found::new(a, words, root_bound.as_deref());
        let mut count = 1u64;
        let (line, pi) = first_line(self.geom, step0);
        let w_exact = passes_in(&pi, step0, self.lines);
        let mut path_portals: Vec<usize> = vec![p0];
        found.note(c1, &path_portals, line, w_exact);
        // Sampled lines first: the cells they reach need no search. (Not
        // for walks without a bound: aimed at every cell, the lines would
        // cost more than the search they save.)
        if let Some(targets) = root_bound.as_deref().filter(|_| self.sample) {
            let before = found.map.len();
            let mut tracer = Tracer::new(
                self.model,
                self.geom,
                &self.clips,
                self.lines,
                &self.centres,
            );
            out.stats[12] += tracer.aim(d, targets, &mut found) as u64;
            out.stats[13] += (found.map.len() - before) as u64;
        }
        let mut path_cells: Vec<usize> = vec![a, c1];
        let mut levels = vec![Level {
            step: step0.clone(),
            line,
            pi,
            exact: w_exact,
            cone: None,
            bound: root_bound,
            seps: None,
            beams: Beams::new(),
        }];
        let charts = beam::charts(step0);
        // The pair reach of the first portals entered (see
        // [`PortalRun::pairs`]): the child of the root being explored, with
        // the cells of its subtree so far as a bit set.
        let mut pairs: Vec<(u32, Vec<u32>)> = Vec::new();
        let mut child: Option<(u32, Vec<u64>)> = None;
        let add = |acc: &mut Vec<u64>, c: u32| acc[c as usize / 64] |= 1u64 << (c % 64);
        // This walk's tree, and for each level its node and the nodes of
        // its suffixes in finished walks' trees (longest suffix first).
        let mut trie = Trie::default();
        trie.push_node(NO_NODE, d as u32, c1 as u32);
        let mut tnode: Vec<u32> = vec![0];
        type Cursors = SmallVec<[(u32, u32); 6]>;
        let mut cursors: Vec<Cursors> = vec![Cursors::new()];
        // Explicit stack of neighbour cursors.
        let mut cursor: Vec<usize> = vec![0];
        while let Some(top) = cursor.last_mut() {
            if found.remaining == Some(0) {
                break;
            }
            let cur = levels.last().expect("in step").step.into;
            let nb = self.model.neighbors(cur);
            if *top == nb.len() {
                cursor.pop();
                let k = tnode.pop().expect("a node per level");
                cursors.pop();
                let end = trie.events.len() as u32;
                let node = &mut trie.nodes[k as usize];
                node.end = end;
                node.tried = nb.len() as u32;
                levels.pop();
                path_cells.pop();
                path_portals.pop();
                if levels.len() == 1 {
                    let (e, acc) = child.take().expect("a child of the root");
                    pairs.push((e, bits_to_sorted(&acc)));
                }
                continue;
            }
            let (p, next) = nb[*top];
            let index = *top as u32;
            *top += 1;
            let at_root = levels.len() == 1;
            let dn = directed(self.model, p, next);
            // No line through the root portal and then `p`.
            let none_here = |pairs: &mut Vec<(u32, Vec<u32>)>| {
                if at_root {
                    pairs.push((dn as u32, Vec::new()));
                }
            };
            if path_cells.contains(&next) {
                none_here(&mut pairs);
                continue;
            }
            let parent = levels.last().expect("level");
            if let Some(b) = &parent.bound {
                if b.binary_search(&(next as u32)).is_err() {
                    none_here(&mut pairs);
                    continue;
                }
            }
            // What lines through the parent's portal and then `p` reach, from
            // the finished walk of the parent's portal.
            let pair: Option<&[u32]> = if at_root {
                None
            } else {
                let de = directed(self.model, parent.step.portal, parent.step.into);
                done(de).and_then(|r| r.pair(dn))
            };
            if let Some(pb) = pair {
                if pb.binary_search(&(next as u32)).is_err() {
                    continue;
                }
            }
            // A subtree skipped as settled: everything it may reach counts
            // for the pair reach.
            let skip_reach = |cells: &[u32],
                              pairs: &mut Vec<(u32, Vec<u32>)>,
                              child: &mut Option<(u32, Vec<u64>)>| {
                if at_root {
                    let mut all: Vec<u32> = cells.to_vec();
                    all.push(next as u32);
                    all.sort_unstable();
                    all.dedup();
                    pairs.push((dn as u32, all));
                } else if let Some((_, acc)) = child.as_mut() {
                    add(acc, next as u32);
                    for &c in cells {
                        add(acc, c);
                    }
                }
            };
            // The suffixes' nodes one portal further; a node that excludes
            // this extension means no line passes.
            let mut below = Cursors::new();
            let mut passed = true;
            for &(w, node) in cursors.last().expect("cursors per level") {
                let t = &done(w as usize)
                    .expect("a finished walk stays finished")
                    .trie;
                match t.child(node, dn as u32) {
                    Some(c) => below.push((w, c)),
                    None if t.nodes[node as usize].excludes(index) => {
                        passed = false;
                        break;
                    }
                    None => {}
                }
            }
            if !passed {
                out.stats[7] += 1;
                none_here(&mut pairs);
                continue;
            }
            if done(dn).is_some() {
                below.push((dn as u32, 0));
            }
            // The cells of the longest suffix that knows them.
            let known: Option<&[u32]> = below.iter().find_map(|&(w, c)| {
                let t = &done(w as usize).expect("finished").trie;
                t.cells(c)
            });
            if let Some(cells) = known {
                if cells.iter().all(|&c| found.settled(c)) && found.settled(next as u32) {
                    skip_in(&mut trie, &tnode, index);
                    skip_reach(cells, &mut pairs, &mut child);
                    continue;
                }
            }
            // The bound of the subtree below `p`: the parent's, cut by what
            // `p` reaches as a source portal (exactly when finished) and by
            // the pair reach.
            let own: Option<&[u32]> = done(dn)
                .map(|r| r.reach.as_slice())
                .or(self.bounds.and_then(|b| b.of(dn)));
            let mut bound: Option<Rc<[u32]>> = match (&parent.bound, own) {
                (Some(b), Some(o)) => Some(Rc::from(intersect_sorted(b, o))),
                (Some(b), None) => Some(b.clone()),
                (None, Some(o)) => Some(Rc::from(o)),
                (None, None) => None,
            };
            if let Some(pb) = pair {
                bound = Some(match &bound {
                    Some(b) => Rc::from(intersect_sorted(b, pb)),
                    None => Rc::from(pb),
                });
            }
            if let Some(b) = &bound {
                if found.settled(next as u32) && b.iter().all(|&c| found.settled(c)) {
                    skip_in(&mut trie, &tnode, index);
                    skip_reach(b, &mut pairs, &mut child);
                    continue;
                }
            }
            if self.reversal_hidden(done, &levels, &path_cells, dn) {
                out.stats[8] += 1;
                none_here(&mut pairs);
                continue;
            }
            let prev_d = directed(self.model, parent.step.portal, parent.step.into);
            let Some(step) = self.clips.get(self.geom, prev_d, &parent.step, dn) else {
                none_here(&mut pairs);
                continue;
            };
            count += 1;
            let Some((line, pi, exact, cone, beams)) =
                self.extend(&mut levels, &charts, &step, &mut out.stats)
            else {
                none_here(&mut pairs);
                continue;
            };
            if at_root {
                child = Some((dn as u32, vec![0u64; words]));
            }
            if let Some((_, acc)) = child.as_mut() {
                add(acc, next as u32);
            }
            path_portals.push(p);
            let k = trie.push_node(*tnode.last().expect("node"), dn as u32, next as u32);
            tnode.push(k);
            cursors.push(below);
            found.note(next, &path_portals, line, exact);
            path_cells.push(next);
            levels.push(Level {
                step,
                line,
                pi,
                exact,
                cone: cone.map(Some),
                bound,
                seps: None,
                beams,
            });
            cursor.push(0);
            // The cells still sought below the new level that its side
            // tests put out of reach leave its bound, so that the walk stops
            // once the rest is settled (settled cells stay: the walk must
            // still enter them to get further).
            let j = levels.len() - 1;
            let bound = levels[j].bound.clone();
            let sought = |b: &[u32]| b.iter().any(|&c| !found.settled(c));
            if let Some(b) = bound.filter(|b| self.drop_cells && j >= 1 && sought(b)) {
                self.ensure_seps(&mut levels, j);
                let (plane, seps) = (levels[j].step.plane.as_ref(), levels[j].seps.as_deref());
                let seps = seps.expect("built");
                let out_of_reach = |c: u32| !found.settled(c) && self.out_of_reach(plane, seps, c);
                if let Some(first) = b.iter().position(|&c| out_of_reach(c)) {
                    let mut keep: Vec<u32> = b[..first].to_vec();
                    keep.extend(b[first + 1..].iter().copied().filter(|&c| !out_of_reach(c)));
                    out.stats[10] += (b.len() - keep.len()) as u64;
                    levels[j].bound = Some(Rc::from(keep));
                }
            }
        }
        pairs.sort_unstable_by_key(|(e, _)| *e);
        out.pairs = pairs;
        // Nodes left on the stack by an early stop keep how many
        // neighbours they tried; their cells do not hold.
        let end = trie.events.len() as u32;
        for (&k, &tried) in tnode.iter().zip(&cursor) {
            let n = &mut trie.nodes[k as usize];
            n.end = end;
            n.tried = tried as u32;
            n.cells_hold = false;
        }
        out.trie = trie;
        let mut ws: Vec<Witness> = found.map.into_values().collect();
        ws.sort_by_key(|w| w.to);
        out.reach = ws.iter().map(|w| w.to as u32).collect();
        out.witnesses = ws;
        out.sequences = count;
        out
    }
}

/// The cells a walk has found, with their witnesses, and which of them
/// need no further search.
struct Found {
    /// The walk's source cell.
    source: usize,
    /// The first witness of each cell found, or the first exact one.
    map: FxHashMap<u32, Witness>,
    /// Cells that need no further search, as a bit set: the source, and
    /// cells with an exact witness (inexact ones may still be improved).
    settled: Vec<u64>,
    /// How many cells of the root bound are not settled (`None`: no bound).
    remaining: Option<usize>,
}

impl Found {
    fn new(source: usize, words: usize, root_bound: Option<&[u32]>) -> Found {
        let mut settled = vec![0u64; words];
        settled[source / 64] |= 1u64 << (source % 64);
        Found {
            source,
            map: FxHashMap::default(),
            settled,
            remaining: root_bound.map(|b| b.iter().filter(|&&c| c as usize != source).count()),
        }
    }

    fn settled(&self, c: u32) -> bool {
        self.settled[c as usize / 64] >> (c % 64) & 1 == 1
    }

    /// Records a witness of cell `c` (portals crossed, line; whether the
    /// line was checked exactly).
    fn note(&mut self, c: usize, portals: &[usize], line: [[f64; 3]; 2], exact: bool) {
        let was = self.settled(c as u32);
        record(&mut self.map, self.source, c, portals, line, exact);
        if !was && exact {
            self.settled[c / 64] |= 1u64 << (c % 64);
            if let Some(r) = self.remaining.as_mut() {
                *r = r.saturating_sub(1);
            }
        }
    }
}

impl Sink for Found {
    fn sought(&self, cell: usize) -> bool {
        !self.settled(cell as u32)
    }

    fn found(&mut self, cell: usize, portals: &[usize], line: [[f64; 3]; 2]) -> bool {
        let sought = !self.settled(cell as u32);
        self.note(cell, portals, line, true);
        sought
    }
}

/// Keeps the first witness of a pair, or the first exact one.
fn record(
    witness: &mut FxHashMap<u32, Witness>,
    a: usize,
    b: usize,
    portals: &[usize],
    line: [[f64; 3]; 2],
    exact: bool,
) {
    let better = match witness.get(&(b as u32)) {
        None => true,
        Some(w) => !w.exact && exact,
    };
    if better {
        witness.insert(
            b as u32,
            Witness {
                from: a,
                to: b,
                portals: portals.to_vec(),
                line,
                exact,
            },
        );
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

/// How far behind the walks whose results a walk may use are (fixed, so
/// that sequence counts do not depend on the number of threads; the
/// visible sets and witnesses do not depend on it at all).
const WINDOW: usize = 8;

/// The exact PVS of `sources`.
pub(crate) fn run(
    model: &Model,
    bounds: Option<&Bounds>,
    sources: &[usize],
    progress: Option<&(dyn Fn() + Sync)>,
    lines: Lines,
) -> ExactRun {
    run_with(
        model,
        bounds,
        sources,
        progress,
        Some(WINDOW),
        lines,
        Tweaks::ALL,
    )
}

/// Parts of the walk that tests turn off to compare with.
#[derive(Debug, Clone, Copy)]
struct Tweaks {
    /// Drop cells out of reach from the bounds ([`Ctx::out_of_reach`]).
    drop_cells: bool,
    /// Follow sampled lines first ([`super::trace`]).
    sample: bool,
}

impl Tweaks {
    /// Everything on, as [`run`] has it.
    const ALL: Tweaks = Tweaks {
        drop_cells: true,
        sample: true,
    };
}

/// [`run`] with the reuse of finished walks' reach behind `window`
/// positions, or without any reuse (`None`), and with the parts of the
/// walk that `tweaks` names on or off.
fn run_with(
    model: &Model,
    bounds: Option<&Bounds>,
    sources: &[usize],
    progress: Option<&(dyn Fn() + Sync)>,
    window: Option<usize>,
    lines: Lines,
    tweaks: Tweaks,
) -> ExactRun {
    let geom = Geometry::new(model);
    let mut ctx = Ctx::new(model, &geom, bounds, lines);
    ctx.drop_cells = tweaks.drop_cells;
    ctx.sample = tweaks.sample;
    // The directed portals out of the sources, small bounds first (so that
    // the walks with large ones can prune with finished reach).
    let mut wanted = vec![false; 2 * model.portals.len()];
    let mut pending: Vec<AtomicUsize> = (0..model.cells).map(|_| AtomicUsize::new(0)).collect();
    let mut is_source = vec![0usize; model.cells];
    for &a in sources {
        is_source[a] += 1;
        if is_source[a] > 1 {
            continue;
        }
        for &(p, other) in model.neighbors(a) {
            let d = directed(model, p, other);
            if !wanted[d] {
                wanted[d] = true;
                *pending[a].get_mut() += 1;
            }
        }
    }
    if let Some(f) = progress {
        for &a in sources {
            if *pending[a].get_mut() == 0 {
                f();
            }
        }
    }
    let mut order: Vec<usize> = (0..wanted.len()).filter(|&d| wanted[d]).collect();
    // (Directed portals without a bound go last.)
    order.sort_by_key(|&d| {
        (
            bounds.map_or(0, |b| b.of(d).map_or(usize::MAX, <[u32]>::len)),
            d,
        )
    });
    let mut position = vec![usize::MAX; wanted.len()];
    for (i, &d) in order.iter().enumerate() {
        position[d] = i;
    }
    let runs: Vec<PortalRun> = window::run_windowed(
        order.len(),
        window,
        |i, finished: &window::Finished<'_, PortalRun>| {
            let done = |e: usize| -> Option<&PortalRun> { finished.get(position[e]) };
            let d = order[i];
            let r = ctx.portal_walk(d, &done);
            let from = model.portals[d / 2].cells[d % 2];
            if pending[from].fetch_sub(1, Ordering::AcqRel) == 1 {
                if let Some(f) = progress {
                    for _ in 0..is_source[from] {
                        f();
                    }
                }
            }
            r
        },
    );
    let sequences = runs.iter().map(|r| r.sequences).sum();
    if std::env::var_os("AP_EXACT_STATS").is_some() {
        let mut t: Stats = [0; 14];
        for r in &runs {
            for (a, b) in t.iter_mut().zip(&r.stats) {
                *a += b;
            }
        }
        eprintln!(
            "exact walk: {} sequences; by parent witness {}, beam {}, candidate {}, witness's \
             beam {}, side tests (hidden) {}, cone hidden {}, cone visible {} (of which inexact \
             {}, precise retries {})",
            sequences, t[0], t[9], t[1], t[11], t[5], t[2], t[3], t[4], t[6]
        );
        eprintln!(
            "exact walk: extensions dropped untested by finished walks' trees: {} by a suffix, \
             {} by the reversal",
            t[7], t[8]
        );
        eprintln!(
            "exact walk: cells dropped from subtrees' bounds as out of reach: {}",
            t[10]
        );
        eprintln!(
            "exact walk: sampled lines followed {}, cells they found {}",
            t[12], t[13]
        );
        let nodes: usize = runs.iter().map(|r| r.trie.nodes.len()).sum();
        eprintln!("exact walk: {nodes} visible sequences kept for later walks");
        eprintln!(
            "exact walk: cones extended {}, built from all rows {}",
            ctx.cones[0].load(Ordering::Relaxed),
            ctx.cones[1].load(Ordering::Relaxed)
        );
        eprintln!(
            "exact walk: separator cache holds {} entries and planes (cap {SEP_CACHE_ITEMS}); \
             {} pairs computed past it",
            ctx.sep_items.load(Ordering::Relaxed),
            ctx.sep_uncached.load(Ordering::Relaxed)
        );
    }
    // Per source: itself and the union of its portals' reach; the witness
    // of a pair is the first exact one over the portals in neighbour order,
    // else the first.
    let per: Vec<(Vec<usize>, Vec<Witness>)> = sources
        .par_iter()
        .map(|&a| {
            let mut best: FxHashMap<usize, &Witness> = FxHashMap::default();
            for &(p, other) in model.neighbors(a) {
                let pos = position[directed(model, p, other)];
                for w in &runs[pos].witnesses {
                    let e = best.entry(w.to).or_insert(w);
                    if !e.exact && w.exact {
                        *e = w;
                    }
                }
            }
            let mut ws: Vec<Witness> = best.into_values().cloned().collect();
            ws.sort_by_key(|w| w.to);
            let mut visible: Vec<usize> = ws.iter().map(|w| w.to).collect();
            visible.push(a);
            visible.sort_unstable();
            (visible, ws)
        })
        .collect();
    if std::env::var_os("AP_EXACT_STATS").is_some() {
        let pairs: usize = per.iter().map(|(_, ws)| ws.len()).sum();
        let inexact: usize = per
            .iter()
            .map(|(_, ws)| ws.iter().filter(|w| !w.exact).count())
            .sum();
        eprintln!(
            "exact walk ({} lines): {pairs} visible pairs (sources to other cells), {inexact} without an exact witness",
            lines.name()
        );
    }
    let (visible, witnesses) = per.into_iter().unzip();
    ExactRun {
        visible,
        witnesses,
        sequences,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cells::building::{self, BuildingOptions};
    use crate::cells::shipped_prt;
    use crate::cells::Portal;
    use crate::kernel::exact;

    /// The separating planes of exactly planar polygons, found from one or
    /// two vertices of each polygon per candidate, are those of testing
    /// every vertex with `orient3d`, on random strictly convex lattice
    /// polygons in shared, parallel, axis-aligned and general planes,
    /// sharing edges and vertices.
    #[test]
    fn separators_of_planar_polygons_agree_with_testing_every_vertex() {
        use crate::kernel::predicates::orient3d;
        let mut next = crate::test_stream(0x2545_f491_4f6c_dd1d);
        // A strictly convex lattice octagon; every subset of it in order
        // is strictly convex with no three vertices collinear.
        const OCT: [(i64, i64); 8] = [
            (1, 0),
            (2, 0),
            (3, 1),
            (3, 2),
            (2, 3),
            (1, 3),
            (0, 2),
            (0, 1),
        ];
        let axes: [[i64; 3]; 3] = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
        let polygon = |next: &mut dyn FnMut() -> u64| -> Vec<[f64; 3]> {
            let pick = |next: &mut dyn FnMut() -> u64| -> [i64; 3] {
                if next() % 2 == 0 {
                    axes[(next() % 3) as usize].map(|c| c * (1 + (next() % 2) as i64))
                } else {
                    std::array::from_fn(|_| (next() % 5) as i64 - 2)
                }
            };
            loop {
                let (u, w) = (pick(next), pick(next));
                let n = [
                    u[1] * w[2] - u[2] * w[1],
                    u[2] * w[0] - u[0] * w[2],
                    u[0] * w[1] - u[1] * w[0],
                ];
                if n == [0, 0, 0] {
                    continue;
                }
                let o: [i64; 3] = std::array::from_fn(|_| (next() % 4) as i64 - 1);
                let mut pts: Vec<[f64; 3]> = OCT
                    .iter()
                    .filter(|_| next() % 3 != 0)
                    .map(|&(a, b)| std::array::from_fn(|k| (o[k] + a * u[k] + b * w[k]) as f64))
                    .collect();
                if pts.len() < 3 {
                    continue;
                }
                if next() % 2 == 0 {
                    pts.reverse();
                }
                let r = (next() as usize) % pts.len();
                pts.rotate_left(r);
                return pts;
            }
        };
        let brute = |a: &[[f64; 3]], b: &[[f64; 3]], lines: Lines| -> Vec<(bool, u32, u32, Sign)> {
            let mut out = Vec::new();
            for (of_a, edge_of, other) in [(true, a, b), (false, b, a)] {
                let m = edge_of.len();
                for i in 0..m {
                    for (vi, &v) in other.iter().enumerate() {
                        let (e0, e1) = (edge_of[i], edge_of[(i + 1) % m]);
                        let pattern = |poly: &[[f64; 3]]| {
                            let sg: Vec<Sign> =
                                poly.iter().map(|&w| orient3d(e0, e1, v, w)).collect();
                            (sg.contains(&Sign::Positive), sg.contains(&Sign::Negative))
                        };
                        let ((a_pos, a_neg), (b_pos, b_neg)) = (pattern(a), pattern(b));
                        for (front, a_front, a_back, b_front, b_back) in [
                            (Sign::Positive, a_pos, a_neg, b_pos, b_neg),
                            (Sign::Negative, a_neg, a_pos, b_neg, b_pos),
                        ] {
                            if !a_front && !b_back && b_front && (lines == Lines::Closed || a_back)
                            {
                                out.push((of_a, i as u32, vi as u32, front));
                            }
                        }
                    }
                }
            }
            out
        };
        let key = |v: Vec<Sep>| -> Vec<(bool, u32, u32, Sign)> {
            v.into_iter()
                .map(|sp| (sp.of_a, sp.i, sp.v, sp.front))
                .collect()
        };
        let (mut found, mut shared) = (0, 0);
        for case in 0..3000 {
            let a = polygon(&mut next);
            let b = match case % 3 {
                // the same plane, or sharing a vertex or an edge with `a`
                0 => polygon(&mut next),
                1 => {
                    let mut b = polygon(&mut next);
                    let d: [f64; 3] = std::array::from_fn(|k| a[0][k] - b[0][k]);
                    b.iter_mut().for_each(|p| (0..3).for_each(|k| p[k] += d[k]));
                    b
                }
                _ => {
                    // `a` moved along a lattice vector, or an edge of `a`
                    // with a point off it (degenerate triangles are
                    // dropped below)
                    let t: [f64; 3] = std::array::from_fn(|_| (next() % 5) as f64 - 2.0);
                    if next() % 2 == 0 {
                        a.iter()
                            .map(|p| std::array::from_fn(|k| p[k] + t[k]))
                            .collect()
                    } else {
                        let c: [f64; 3] = std::array::from_fn(|k| a[1][k] + t[k]);
                        vec![a[1], a[0], c]
                    }
                }
            };
            if b.iter().any(|p| a.contains(p)) {
                shared += 1;
            }
            // Only exactly planar, strictly convex polygons qualify.
            let planar = |p: &[[f64; 3]]| {
                let n = p.len();
                (3..n).all(|k| orient3d(p[0], p[1], p[2], p[k]) == Sign::Zero)
                    && (0..n).all(|k| {
                        let (x, y, z) = (p[k], p[(k + 1) % n], p[(k + 2) % n]);
                        (0..3).any(|c| {
                            (y[c] - x[c]) * (z[(c + 1) % 3] - x[(c + 1) % 3])
                                != (z[c] - x[c]) * (y[(c + 1) % 3] - x[(c + 1) % 3])
                        })
                    })
            };
            if !planar(&a) || !planar(&b) {
                continue;
            }
            for lines in [Lines::Closed, Lines::Open] {
                let want = brute(&a, &b, lines);
                found += want.len();
                assert_eq!(
                    key(separators(&a, &b, true, lines)),
                    want,
                    "case {case}: {a:?} {b:?}"
                );
                assert_eq!(key(separators(&a, &b, false, lines)), want, "case {case}");
            }
        }
        assert!(
            found > 1000 && shared > 300,
            "found {found}, shared {shared}"
        );
    }

    /// The first `count` cells of `m` in breadth-first order from cell
    /// `start`, and the portals among them, renumbered.
    fn sub_model(m: &Model, start: usize, count: usize) -> Model {
        let mut id = vec![usize::MAX; m.cells];
        let mut queue = vec![start];
        id[start] = 0;
        let mut head = 0;
        let mut n = 1;
        while head < queue.len() && n < count {
            let c = queue[head];
            head += 1;
            for &(_, o) in m.neighbors(c) {
                if id[o] == usize::MAX && n < count {
                    id[o] = n;
                    n += 1;
                    queue.push(o);
                }
            }
        }
        let portals = m
            .portals
            .iter()
            .filter(|p| id[p.cells[0]] != usize::MAX && id[p.cells[1]] != usize::MAX)
            .map(|p| Portal::new([id[p.cells[0]], id[p.cells[1]]], p.polygon.clone()))
            .collect();
        Model::new(n, portals, None).unwrap()
    }

    /// Reusing finished walks changes how much is explored, never the
    /// visible sets or the witnesses; more reuse explores no more.
    fn check_reuse(m: &Model, lines: Lines) {
        let all: Vec<usize> = (0..m.cells).collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let go =
            |window| pool.install(|| run_with(m, None, &all, None, window, lines, Tweaks::ALL));
        let (none, some, most) = (go(None), go(Some(WINDOW)), go(Some(0)));
        for r in [&some, &most] {
            assert_eq!(r.visible, none.visible);
            assert_eq!(r.witnesses, none.witnesses);
        }
        assert!(most.sequences <= some.sequences && some.sequences <= none.sequences);
        assert!(
            most.sequences < none.sequences,
            "reuse prunes something: {} vs {}",
            most.sequences,
            none.sequences
        );
        // Sources in another order and a subset: the same lists.
        let odd: Vec<usize> = all.iter().rev().copied().filter(|c| c % 2 == 1).collect();
        let part = pool.install(|| run(m, None, &odd, None, lines));
        for (i, &c) in odd.iter().enumerate() {
            assert_eq!(part.visible[i], none.visible[c]);
            assert_eq!(part.witnesses[i], none.witnesses[c]);
        }
    }

    /// Whether witness `w`'s line crosses its portals forward in order,
    /// each clipped to the front of the one before, checked exactly.
    fn passes_exactly(m: &Model, geom: &Geometry, w: &Witness, lines: Lines) -> bool {
        let mut cell = w.from;
        let mut steps: Vec<Step> = Vec::new();
        for &p in &w.portals {
            let next = m.portals[p].other(cell);
            let Some(base) = geom.step(m, p, next) else {
                return false;
            };
            let step = match steps.last() {
                None => base.clone(),
                Some(prev) => match sight::clip_step(geom, prev, base) {
                    Some(s) => s,
                    None => return false,
                },
            };
            steps.push(step);
            cell = next;
        }
        cell == w.to && sight::line_through_in(geom, &steps, w.line, lines).is_some()
    }

    /// The pair reach ([`PortalRun::pairs`]) and trees ([`check_trie`]) of walks that reuse finished
    /// walks (their reach and their own pair reach) holds the exact pair
    /// reach of walks on their own, and the reuse changes no reach (nor
    /// witnesses, but for cells that the reusing walks' sampled lines,
    /// aimed at their bounds' cells, reach first). The walks on their own split their reach exactly: the
    /// cell behind the portal and the union of their pair reach. Walks run
    /// in increasing and then decreasing portal order, so that each finds
    /// the other's finished walks. Returns the sequences explored on their
    /// own and with reuse.
    fn check_pairs(m: &Model, lines: Lines) -> (u64, u64) {
        let geom = Geometry::new(m);
        let mut ctx = Ctx::new(m, &geom, None, lines);
        ctx.sample = false;
        let n = 2 * m.portals.len();
        let truth: Vec<PortalRun> = (0..n).map(|d| ctx.portal_walk(d, &|_| None)).collect();
        for (d, t) in truth.iter().enumerate() {
            let into = m.portals[d / 2].cells[1 - d % 2] as u32;
            let mut union: Vec<u32> = t.pairs.iter().flat_map(|(_, c)| c.clone()).collect();
            if !t.reach.is_empty() {
                union.push(into);
            }
            union.sort_unstable();
            union.dedup();
            assert_eq!(union, t.reach, "portal {d}: reach is the pairs' union");
            for (e, _) in &t.pairs {
                let (p, to) = (
                    *e as usize / 2,
                    m.portals[*e as usize / 2].cells[1 - *e as usize % 2],
                );
                assert!(
                    m.neighbors(into as usize).contains(&(p, to)),
                    "portal {d}: pair {e} leaves the cell entered"
                );
            }
        }
        // The reusing walks also prune with `might` bounds, so that they stop
        // early and leave open nodes.
        let might = super::super::pvs::might_bounds(m);
        let pruned = Ctx::new(m, &geom, Some(&might), lines);
        check_symmetric(&truth);
        let mut reused: Vec<Option<PortalRun>> = (0..n).map(|_| None).collect();
        let mut sequences = (0, 0);
        for d in (0..n).chain((0..n).rev()) {
            let r = {
                let done = |e: usize| reused[e].as_ref();
                pruned.portal_walk(d, &done)
            };
            let t = &truth[d];
            assert_eq!(r.reach, t.reach, "portal {d}");
            for (w, tw) in r.witnesses.iter().zip(&t.witnesses) {
                assert!(
                    w == tw || passes_exactly(m, &geom, w, lines),
                    "portal {d}: {w:?}"
                );
            }
            check_trie(m, &t.trie, &r.trie);
            for (e, cells) in &t.pairs {
                if let Some(b) = r.pair(*e as usize) {
                    assert!(
                        contained(cells, b),
                        "portal {d} then {e}: reach {cells:?}, bound {b:?}"
                    );
                }
            }
            sequences.0 += t.sequences;
            sequences.1 += r.sequences;
            reused[d] = Some(r);
        }
        sequences.0 /= 2;
        sequences.1 /= 2;
        sequences
    }

    #[test]
    fn pair_and_suffix_reach_bounds_hold_the_exact_reach() {
        let b = building::generate(&BuildingOptions {
            rooms: 60,
            floors: 2,
            seed: 11,
        })
        .unwrap();
        let (own, reuse) = check_pairs(&b.model, Lines::Closed);
        assert!(reuse < own, "reuse prunes something: {reuse} vs {own}");
        check_pairs(&b.model, Lines::Open);
        for (name, start, cells) in [("lqdm13_a3.prt", 0, 30), ("start.prt", 40, 14)] {
            let m = sub_model(&shipped_prt(name), start, cells);
            let (own, reuse) = check_pairs(&m, Lines::Closed);
            assert!(reuse <= own, "{name}: {reuse} vs {own}");
        }
    }

    /// Every cell that [`Ctx::out_of_reach`] puts out of reach below a
    /// sequence is one that no line through the sequence enters: checked at
    /// every visible sequence of walks on their own (no bounds, so nothing
    /// is dropped or skipped, and their trees hold every visible sequence
    /// with the cells entered below it), for every cell of the model.
    /// Returns how many (sequence, cell) pairs were put out of reach, and
    /// how many were tested.
    fn check_out_of_reach(m: &Model, lines: Lines) -> (usize, usize) {
        let geom = Geometry::new(m);
        let ctx = Ctx::new(m, &geom, None, lines);
        let (mut out, mut all) = (0, 0);
        for d in 0..2 * m.portals.len() {
            let Some(first) = geom.steps[d].as_ref() else {
                continue;
            };
            let t = ctx.portal_walk(d, &|_| None).trie;
            let mut stack: Vec<(u32, Vec<&Step>)> = vec![(0, vec![first])];
            while let Some((k, path)) = stack.pop() {
                if let [earlier @ .., last] = path.as_slice() {
                    if !earlier.is_empty() {
                        let seps = ctx.seps_before(earlier.iter().copied(), last.portal);
                        let end = t.nodes[k as usize].end as usize;
                        let below = &t.events[k as usize + 1..end];
                        for c in 0..m.cells as u32 {
                            all += 1;
                            if ctx.out_of_reach(last.plane.as_ref(), &seps, c) {
                                out += 1;
                                assert!(
                                    !below.contains(&c),
                                    "walk {d}, sequence {:?}: cell {c} is entered below it",
                                    path.iter().map(|s| s.portal).collect::<Vec<_>>()
                                );
                            }
                        }
                    }
                }
                for c in t.children(k) {
                    let dp = t.nodes[c as usize].dp as usize;
                    let mut p = path.clone();
                    p.push(geom.steps[dp].as_ref().expect("a visible step"));
                    stack.push((c, p));
                }
            }
        }
        (out, all)
    }

    #[test]
    fn cells_out_of_reach_are_not_entered() {
        for (name, start, cells) in [("lqdm13_a3.prt", 0, 30), ("start.prt", 40, 20)] {
            let m = sub_model(&shipped_prt(name), start, cells);
            for lines in [Lines::Closed, Lines::Open] {
                let (out, all) = check_out_of_reach(&m, lines);
                assert!(out > 0 && out < all, "{name}, {lines:?}: {out} of {all}");
            }
        }
    }

    /// The boxes around inexact vertices ([`sight::bracket`]) hold the exact
    /// grid vertex between two neighbouring `f64` values (or on one), checked
    /// in big integers on every inexact portal of `start.prt`; exact
    /// portals keep their vertices.
    #[test]
    fn brackets_hold_the_exact_vertices() {
        let m = shipped_prt("start.prt");
        let geom = Geometry::new(&m);
        let mut inexact = 0;
        for g in &geom.portals {
            let pts = sight::enclosing_points(g, geom.grid).expect("near their roundings");
            if g.exact_f64 {
                assert_eq!(pts, g.approx);
                continue;
            }
            inexact += 1;
            for (v, w) in g.verts.iter().zip(&g.approx) {
                for k in 0..3 {
                    let [lo, hi] = sight::bracket(w[k], &v[k], geom.grid).expect("near");
                    let e = -(geom.grid as i32);
                    let (a, b) = (exact::to_int(lo, e), exact::to_int(hi, e));
                    assert!(a <= v[k] && v[k] <= b, "{lo} ≤ {} ≤ {hi}", w[k]);
                    let next = f64::from_bits(if lo >= 0.0 {
                        lo.to_bits() + 1
                    } else {
                        lo.to_bits() - 1
                    });
                    assert!(lo == hi || (a < v[k] && v[k] < b && next == hi));
                    for corner in [lo, hi] {
                        assert!(pts.iter().any(|p| p[k] == corner));
                    }
                }
            }
        }
        assert!(inexact > 0);
    }

    /// The grid planes' side of `f64` points ([`sight::side_of_point`],
    /// big integers) agrees with the filtered `orient3d` planes of exact
    /// portals ([`Plane3::side`]), on other portals' vertices, points
    /// between them, and points with tiny and zero coordinates.
    #[test]
    fn grid_plane_sides_agree_with_orient3d() {
        for name in ["start.prt", "lqdm13_a3.prt"] {
            let m = shipped_prt(name);
            let geom = Geometry::new(&m);
            let mut pts: Vec<[f64; 3]> = Vec::new();
            for g in geom.portals.iter().step_by(7) {
                for (k, &w) in g.approx.iter().enumerate() {
                    let u = g.approx[(k + 1) % g.approx.len()];
                    pts.push(w);
                    pts.push([
                        (w[0] + u[0]) / 2.0,
                        (w[1] + u[1]) / 2.0,
                        (w[2] + u[2]) / 2.0,
                    ]);
                    pts.push([w[0], 1e-300, 0.0]);
                }
            }
            let (mut zero, mut tested) = (0, 0);
            for st in geom.steps.iter().flatten().step_by(5) {
                let Some(pl) = &st.plane else { continue };
                for &w in &pts {
                    let s = sight::side_of_point(&st.n, &st.c, w, geom.grid);
                    assert_eq!(s, pl.side(w), "{name}: portal {} at {w:?}", st.portal);
                    let f = sight::side_of_step(st, w, geom.grid);
                    assert_eq!(f, s, "{name}: portal {} at {w:?} (filtered)", st.portal);
                    tested += 1;
                    zero += usize::from(s == Sign::Zero);
                }
            }
            assert!(zero > 0 && zero < tested, "{name}: {zero} of {tested}");
        }
    }

    /// The filtered side of grid points ([`sight::side_grid`]) agrees with
    /// big integers on every portal's grid vertices against every fifth
    /// step's plane (vertices in the plane, on either side, and portals
    /// without exact `f64` vertices, whose grid points are long), and on
    /// points one grid unit off those vertices (the filter must decline).
    #[test]
    fn filtered_grid_sides_agree_with_big_integers() {
        for name in ["start.prt", "lqdm13_a3.prt"] {
            let m = shipped_prt(name);
            let geom = Geometry::new(&m);
            let (mut zero, mut near, mut tested) = (0, 0, 0);
            for st in geom.steps.iter().flatten().step_by(5) {
                for g in geom.portals.iter().step_by(3) {
                    for w in &g.verts {
                        let want = exact::sign(&(sight::dot3(&st.n, w) - &st.c));
                        let wf = w.clone().map(|x| sight::scaled_f64(&x, 0));
                        assert_eq!(sight::side_grid(st, w, &wf), want, "{name}: {w:?}");
                        zero += usize::from(want == Sign::Zero);
                        tested += 1;
                        if want == Sign::Zero {
                            // one grid unit off the plane along each axis
                            for k in 0..3 {
                                let mut u = w.clone();
                                u[k] += 1;
                                let want = exact::sign(&(sight::dot3(&st.n, &u) - &st.c));
                                let uf = u.clone().map(|x| sight::scaled_f64(&x, 0));
                                assert_eq!(sight::side_grid(st, &u, &uf), want, "{name}: {u:?}");
                                near += usize::from(want != Sign::Zero);
                            }
                        }
                    }
                }
            }
            assert!(
                zero > 100 && near > 100 && tested > 10 * zero,
                "{name}: {zero}, {near} of {tested}"
            );
        }
    }

    /// Dropping cells out of reach from the bounds changes no visible set
    /// or witness, only the sequences explored (fewer).
    #[test]
    fn dropping_cells_out_of_reach_keeps_results() {
        for (name, start, cells) in [("lqdm13_a3.prt", 0, 40), ("start.prt", 40, 30)] {
            let m = sub_model(&shipped_prt(name), start, cells);
            let might = super::super::pvs::might_bounds(&m);
            let all: Vec<usize> = (0..m.cells).collect();
            for lines in [Lines::Closed, Lines::Open] {
                // (Without sampled lines, which leave these pieces little
                // to search.)
                let go = |drop_cells| {
                    let tweaks = Tweaks {
                        drop_cells,
                        sample: false,
                    };
                    run_with(&m, Some(&might), &all, None, Some(WINDOW), lines, tweaks)
                };
                let (on, off) = (go(true), go(false));
                assert_eq!(on.visible, off.visible, "{name}, {lines:?}");
                assert_eq!(on.witnesses, off.witnesses, "{name}, {lines:?}");
                assert!(
                    on.sequences < off.sequences,
                    "{name}, {lines:?}: {} vs {}",
                    on.sequences,
                    off.sequences
                );
            }
        }
    }

    /// The cells below each node of `t`, a walk's tree on its own (no bounds,
    /// no reuse: every visible sequence is a complete node), sorted.
    fn subtree_cells(t: &Trie, k: u32) -> Vec<u32> {
        let mut c = t
            .cells(k)
            .expect("a walk on its own skips nothing")
            .to_vec();
        c.sort_unstable();
        c.dedup();
        c
    }

    /// `r`, the tree of a walk that reused finished walks, against `t`, the
    /// same walk's on its own: the same visible sequences where `r` went, no
    /// extension of `t` excluded by `r`, and cells of `r` that hold contain
    /// the exact cells of their sequence.
    fn check_trie(m: &Model, t: &Trie, r: &Trie) {
        // (node of r, node of t, cell of the node)
        let mut stack = vec![(0u32, 0u32, t.events[0])];
        while let Some((a, b, cell)) = stack.pop() {
            let (na, nb) = (&r.nodes[a as usize], &t.nodes[b as usize]);
            assert_eq!(na.dp, nb.dp);
            assert_eq!(nb.tried as usize, m.neighbors(cell as usize).len());
            let exact = subtree_cells(t, b);
            if let Some(cells) = r.cells(a) {
                let mut bound = cells.to_vec();
                bound.sort_unstable();
                assert!(
                    contained(&exact, &bound),
                    "node {a}: cells {exact:?} not within {bound:?}"
                );
            }
            for c in t.children(b) {
                let dp = t.nodes[c as usize].dp;
                let to = m.portals[dp as usize / 2].cells[1 - dp as usize % 2];
                let index =
                    neighbor_index(m, cell as usize, dp as usize).expect("a child leaves the cell");
                match r.child(a, dp) {
                    Some(ca) => stack.push((ca, c, to as u32)),
                    None => assert!(!na.excludes(index), "node {a}: child {dp} excluded"),
                }
            }
            for c in r.children(a) {
                let dp = r.nodes[c as usize].dp;
                assert!(t.child(b, dp).is_some(), "node {a}: an extra child {dp}");
            }
        }
    }

    #[test]
    fn visibility_through_sequences_is_symmetric() {
        let b = building::generate(&BuildingOptions {
            rooms: 40,
            floors: 2,
            seed: 5,
        })
        .unwrap();
        let mut pieces = vec![b.model];
        for (name, start, cells) in [
            // (Two portals touching along their planes' line: asymmetric
            // before `clip_step` kept such touching parts.)
            ("start.prt", 40, 14),
            ("start.prt", 0, 40),
            ("start.prt", 100, 40),
            ("start.prt", 160, 40),
            ("lqdm13_a3.prt", 0, 40),
            ("lqdm13_a3.prt", 300, 40),
        ] {
            pieces.push(sub_model(&shipped_prt(name), start, cells));
        }
        for m in &pieces {
            let geom = Geometry::new(m);
            for lines in [Lines::Closed, Lines::Open] {
                let ctx = Ctx::new(m, &geom, None, lines);
                let truth: Vec<PortalRun> = (0..2 * m.portals.len())
                    .map(|d| ctx.portal_walk(d, &|_| None))
                    .collect();
                check_symmetric(&truth);
            }
        }
    }

    /// Every visible sequence of the walks on their own is visible reversed:
    /// the walk from the reverse of its last portal has the reversed
    /// sequence as a node (what [`Ctx::reversal_hidden`] relies on).
    fn check_symmetric(truth: &[PortalRun]) {
        let mut checked = 0;
        for (d, run) in truth.iter().enumerate() {
            // (node, directed portals from the root to it)
            let mut stack = vec![(0u32, vec![d as u32])];
            while let Some((k, path)) = stack.pop() {
                let last = *path.last().expect("a path") as usize;
                let rev = &truth[last ^ 1].trie;
                if !rev.nodes.is_empty() {
                    let mut node = 0u32;
                    for &dp in path.iter().rev().skip(1) {
                        node = rev.child(node, dp ^ 1).unwrap_or_else(|| {
                            panic!("sequence {path:?} is visible, its reversal is not")
                        });
                    }
                    checked += 1;
                }
                for c in run.trie.children(k) {
                    let mut p = path.clone();
                    p.push(run.trie.nodes[c as usize].dp);
                    stack.push((c, p));
                }
            }
        }
        assert!(checked > 0);
    }

    /// The exact reach of every directed portal, each walk on its own (no
    /// bounds, no reuse): the independent truth the bounds must hold.
    fn exact_reach(m: &Model) -> Vec<Vec<u32>> {
        let geom = Geometry::new(m);
        let ctx = Ctx::new(m, &geom, None, Lines::Closed);
        (0..2 * m.portals.len())
            .map(|d| ctx.portal_walk(d, &|_| None).reach)
            .collect()
    }

    /// `inner ⊆ outer`, both sorted.
    fn contained(inner: &[u32], outer: &[u32]) -> bool {
        inner.iter().all(|c| outer.binary_search(c).is_ok())
    }

    /// The capped `might` bounds ([`super::super::pvs::Prune::Auto`]) hold
    /// the exact reach of every directed portal they bound (and so the
    /// exact PVS of every cell whose portals are all bounded), no cap gives
    /// the full `might` sets, and the walk pruned with them finds the same
    /// visible sets and witnesses as without bounds. (A capped set can be
    /// larger than the full `might` set: the symmetric tightening has fewer
    /// bounds to go by.) Returns how many directed portals the smallest cap
    /// left bounded and unbounded.
    fn check_capped(m: &Model, caps: &[usize]) -> (usize, usize) {
        use crate::cells::pvs::{capped_might_bounds, might_bounds};
        let truth = exact_reach(m);
        let full = might_bounds(m);
        let all: Vec<usize> = (0..m.cells).collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        // Sampled lines are aimed at the bounds' cells, so their witnesses
        // differ with the bounds: compare without them.
        let tweaks = Tweaks {
            sample: false,
            ..Tweaks::ALL
        };
        let plain =
            pool.install(|| run_with(m, None, &all, None, Some(WINDOW), Lines::Closed, tweaks));
        // The exact PVS of a cell, from the independent walks.
        let pvs_of = |a: usize| -> Vec<u32> {
            let mut v = vec![a as u32];
            for &(p, o) in m.neighbors(a) {
                v.extend_from_slice(&truth[directed(m, p, o)]);
            }
            v.sort_unstable();
            v.dedup();
            v
        };
        for a in 0..m.cells {
            let v: Vec<u32> = plain.visible[a].iter().map(|&c| c as u32).collect();
            assert_eq!(
                v,
                pvs_of(a),
                "cell {a}: the walks agree with the per-portal truth"
            );
        }
        let mut counts = (0, 0);
        for (k, &cap) in caps.iter().enumerate() {
            let b = capped_might_bounds(m, cap);
            let mut bounded = 0;
            for (d, r) in b.reach.iter().enumerate() {
                let Some(r) = r else { continue };
                bounded += 1;
                assert!(r.len() <= cap, "cap {cap}: bound {d} has {} cells", r.len());
                assert!(
                    contained(&truth[d], r),
                    "cap {cap}: directed portal {d} reaches {:?}, bound {:?}",
                    truth[d],
                    r
                );
            }
            for a in 0..m.cells {
                let mut v = vec![a as u32];
                let mut all_bounded = true;
                for &(p, o) in m.neighbors(a) {
                    match b.of(directed(m, p, o)) {
                        Some(r) => v.extend_from_slice(r),
                        None => all_bounded = false,
                    }
                }
                if all_bounded {
                    v.sort_unstable();
                    v.dedup();
                    assert!(contained(&pvs_of(a), &v), "cap {cap}: cell {a}");
                }
            }
            if k == 0 {
                counts = (bounded, b.reach.len() - bounded);
            }
            let pruned = pool
                .install(|| run_with(m, Some(&b), &all, None, Some(WINDOW), Lines::Closed, tweaks));
            assert_eq!(pruned.visible, plain.visible, "cap {cap}");
            assert_eq!(pruned.witnesses, plain.witnesses, "cap {cap}");
        }
        // Without a cap: the full might sets, which hold the truth too.
        let b = capped_might_bounds(m, usize::MAX);
        assert_eq!(b.reach, full.reach);
        for (d, t) in truth.iter().enumerate() {
            let f = full.of(d).expect("the full might bounds every portal");
            assert!(contained(t, f), "might of {d}: {t:?} not in {f:?}");
        }
        let with_full = |tweaks| {
            pool.install(|| {
                let closed = Lines::Closed;
                run_with(m, Some(&full), &all, None, Some(WINDOW), closed, tweaks)
            })
        };
        let pruned = with_full(tweaks);
        assert_eq!(pruned.visible, plain.visible, "full might");
        let sampled = with_full(Tweaks::ALL);
        assert_eq!(sampled.visible, plain.visible, "full might, sampled lines");
        assert!(
            sampled.witnesses.iter().flatten().all(|w| w.exact || {
                plain.witnesses[w.from]
                    .iter()
                    .any(|p| p.to == w.to && !p.exact)
            }),
            "sampled lines lose no exact witness"
        );
        for (a, b) in pruned.witnesses.iter().zip(&plain.witnesses) {
            assert_eq!(a, b, "full might (left), none (right)");
        }
        counts
    }

    #[test]
    fn capped_might_bounds_hold_the_exact_reach_on_a_building() {
        let b = building::generate(&BuildingOptions {
            rooms: 120,
            floors: 2,
            seed: 3,
        })
        .unwrap();
        let (bounded, unbounded) = check_capped(&b.model, &[24, 60, 200]);
        // The small cap leaves some portals bounded and drops others.
        assert!(bounded > 0 && unbounded > 0, "{bounded} / {unbounded}");
    }

    #[test]
    fn capped_might_bounds_hold_the_exact_reach_on_portal_file_pieces() {
        // (Pieces kept small: the unbounded walks on start.prt are slow.)
        for (name, start, cells) in [("lqdm13_a3.prt", 0, 30), ("start.prt", 40, 14)] {
            let m = sub_model(&shipped_prt(name), start, cells);
            let (bounded, unbounded) = check_capped(&m, &[6, 12]);
            assert!(
                bounded > 0 && unbounded > 0,
                "{name}: {bounded} / {unbounded}"
            );
        }
    }

    /// The baseline with capped `might` bounds (some directed portals
    /// left with none) holds the exact PVS and does not depend on the
    /// number of threads, on a building and a piece of `start.prt`.
    #[test]
    fn baseline_with_capped_bounds_holds_the_exact_pvs() {
        let b = building::generate(&BuildingOptions {
            rooms: 120,
            floors: 2,
            seed: 3,
        })
        .unwrap();
        let piece = sub_model(&shipped_prt("start.prt"), 40, 30);
        for (name, m) in [("building", &b.model), ("start.prt piece", &piece)] {
            let all: Vec<usize> = (0..m.cells).collect();
            let exact = run_with(
                m,
                None,
                &all,
                None,
                Some(WINDOW),
                Lines::Closed,
                Tweaks::ALL,
            )
            .visible;
            for cap in [Some(4), Some(16), None] {
                if let Some(cap) = cap {
                    let r = super::super::pvs::capped_might_bounds(m, cap).reach;
                    assert!(
                        r.iter().any(Option::is_none) && r.iter().any(Option::is_some),
                        "{name}, cap {cap}: some portals bounded, some not"
                    );
                }
                let runs: Vec<_> = [1, 2]
                    .iter()
                    .map(|&t| {
                        rayon::ThreadPoolBuilder::new()
                            .num_threads(t)
                            .build()
                            .expect("a pool")
                            .install(|| super::super::pvs::baseline_inner(m, cap))
                    })
                    .collect();
                assert_eq!(runs[0].0, runs[1].0, "{name}, cap {cap:?}: threads");
                assert_eq!(runs[0].1, runs[1].1, "{name}, cap {cap:?}: sequences");
                for (c, (e, v)) in exact.iter().zip(&runs[0].0).enumerate() {
                    assert!(
                        e.iter().all(|x| v.binary_search(x).is_ok()),
                        "{name}, cap {cap:?}: cell {c} sees {e:?} ⊄ {v:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn reuse_keeps_results_on_a_building() {
        let b = building::generate(&BuildingOptions {
            rooms: 80,
            floors: 2,
            seed: 7,
        })
        .unwrap();
        check_reuse(&b.model, Lines::Closed);
        check_reuse(&b.model, Lines::Open);
    }

    #[test]
    fn reuse_keeps_results_on_a_portal_file() {
        let sub = sub_model(&shipped_prt("lqdm13_a3.prt"), 0, 40);
        check_reuse(&sub, Lines::Closed);
        check_reuse(&sub, Lines::Open);
    }

    /// Regression: on this piece of `lqdm13_a3.prt` the chain of portals
    /// 2, 0, 22 (cells 15 → 14 → 2 → 8) is passed by an exact line through
    /// a vertex of each portal, `x = (−2400, 11520, 15, −3392, −2, 4)`
    /// (checked with [`sight::line_through`]). Its cone has 11 rows
    /// (portals of 4, 3, 4 rows) and 5 rays; `q ≤ 0` on it (one ray with
    /// `q < 0`, four with `q = 0`). `x` is tight on rows 0, 1, 5, 6, 8, 9:
    /// it lies strictly inside the 3-dimensional face spanned by rays 0, 1,
    /// 4, whose Gram matrix `r_i ⊙ r_j` is zero (a totally isotropic
    /// face: all of it is on the quadric). Each of those rays lies in one
    /// portal's plane, and so does each of the face's edges, so case 5
    /// found no genuine zero at rays or edges and said `Hidden`: the gap its
    /// documentation named. Fixed by [`Cone::decide`]'s search of totally
    /// isotropic faces.
    #[test]
    fn cone_of_a_grazing_chain_is_visible() {
        let m = sub_model(&shipped_prt("lqdm13_a3.prt"), 300, 24);
        let geom = Geometry::new(&m);
        let line = [[480.0, -288.0, 704.0], [0.0, -160.0, 768.0]];
        let mut steps: Vec<Step> = Vec::new();
        for (p, into) in [(2usize, 14usize), (0, 2), (22, 8)] {
            let base = geom.step(&m, p, into).expect("a step").clone();
            let st = match steps.last() {
                None => base,
                Some(prev) => sight::clip_step(&geom, prev, &base).expect("not clipped away"),
            };
            steps.push(st);
        }
        let refs: Vec<&Step> = steps.iter().collect();
        assert!(
            sight::line_through(&geom, refs.iter().copied(), line).is_some(),
            "the line passes every portal exactly"
        );
        let cone = build_cone(&refs, geom.grid).expect("rank");
        assert!(
            matches!(cone.decide(Lines::Closed), Decision::Visible(..)),
            "the cone says hidden"
        );
    }

    /// Every portal chain of up to `depth` portals from every directed
    /// portal of `m` (no cell twice), clipped as the walk clips them: calls
    /// `f` on each chain's steps.
    fn each_chain(m: &Model, geom: &Geometry, depth: usize, f: &mut dyn FnMut(&[Step])) {
        fn go(
            m: &Model,
            geom: &Geometry,
            depth: usize,
            seen: &mut Vec<usize>,
            steps: &mut Vec<Step>,
            f: &mut dyn FnMut(&[Step]),
        ) {
            f(steps);
            if steps.len() == depth {
                return;
            }
            let at = *seen.last().expect("a cell");
            for &(p, o) in m.neighbors(at) {
                if seen.contains(&o) {
                    continue;
                }
                let Some(base) = geom.step(m, p, o) else {
                    continue;
                };
                let st = match steps.last() {
                    None => base.clone(),
                    Some(prev) => match sight::clip_step(geom, prev, base) {
                        Some(s) => s,
                        None => continue,
                    },
                };
                steps.push(st);
                seen.push(o);
                go(m, geom, depth, seen, steps, f);
                seen.pop();
                steps.pop();
            }
        }
        for c in 0..m.cells {
            go(m, geom, depth, &mut vec![c], &mut Vec::new(), f);
        }
    }

    /// The run's clip cache gives what clipping afresh gives, whether the
    /// previous step was itself clipped or not, and whichever previous
    /// step of a directed portal filled the entry: on every chain of up to
    /// four portals of pieces of both portal files (rows exactly equal).
    #[test]
    fn clip_cache_matches_clipping_afresh() {
        let same = |a: &Step, b: &Step| {
            a.portal == b.portal
                && a.into == b.into
                && a.verts == b.verts
                && a.edge_of == b.edge_of
                && a.rows.len() == b.rows.len()
                && a.rows.iter().zip(&b.rows).all(|(x, y)| x.exact == y.exact)
        };
        let (mut checked, mut clipped_prev, mut clipped_next) = (0usize, 0usize, 0usize);
        for (name, start) in [("lqdm13_a3.prt", 300), ("start.prt", 150)] {
            let m = sub_model(&shipped_prt(name), start, 24);
            let geom = Geometry::new(&m);
            let cache = ClipCache::new(&geom);
            each_chain(&m, &geom, 4, &mut |steps| {
                let Some(prev) = steps.last() else {
                    return;
                };
                let prev_d = directed(&m, prev.portal, prev.into);
                clipped_prev +=
                    usize::from(prev.rows.len() != geom.steps[prev_d].as_ref().unwrap().rows.len());
                for &(p, o) in m.neighbors(prev.into) {
                    let Some(base) = geom.step(&m, p, o) else {
                        continue;
                    };
                    let dn = directed(&m, p, o);
                    let fresh = sight::clip_step(&geom, prev, base);
                    let cached = cache.get(&geom, prev_d, prev, dn);
                    match (&fresh, &cached) {
                        (None, None) => {}
                        (Some(a), Some(b)) => {
                            assert!(same(a, b), "{name}: portals {} then {p}", prev.portal);
                            clipped_next += usize::from(a.rows.len() != base.rows.len());
                        }
                        _ => panic!(
                            "{name}: portals {} then {p}: {fresh:?} against {cached:?}",
                            prev.portal
                        ),
                    }
                    checked += 1;
                }
            });
        }
        eprintln!("clip cache: {checked} pairs, {clipped_prev} clipped previous steps, {clipped_next} clipped");
        assert!(
            checked > 1_000 && clipped_prev > 0 && clipped_next > 0,
            "{checked} {clipped_prev} {clipped_next}"
        );
    }

    /// Independent check of [`Cone::decide`]'s visible side: on every
    /// short chain of some models, every line through two vertices of the
    /// chain's portals (clipped or not) that passes the chain exactly
    /// ([`sight::line_through`]) means the cone must say visible. Such
    /// grazing lines are where the decision's zeros lie on faces of the
    /// cone. (It does not include the grazing-chain regression's line,
    /// which passes through no two of the vertices tried; that chain is
    /// tested on its own below.)
    fn check_vertex_lines(m: &Model, depth: usize) -> (usize, usize) {
        let geom = Geometry::new(m);
        let (mut chains, mut passed) = (0usize, 0usize);
        each_chain(m, &geom, depth, &mut |steps| {
            if steps.len() < 2 {
                return;
            }
            let refs: Vec<&Step> = steps.iter().collect();
            let Some(cone) = build_cone(&refs, geom.grid) else {
                return;
            };
            chains += 1;
            // The clipped polygons' vertices and the portals' own.
            let verts: Vec<[f64; 3]> = steps
                .iter()
                .flat_map(|s| s.verts.iter().chain(&m.portals[s.portal].polygon).copied())
                .collect();
            let mut line = None;
            'outer: for (i, a) in verts.iter().enumerate() {
                for b in &verts[i + 1..] {
                    for l in [[*a, *b], [*b, *a]] {
                        if sight::line_through(&geom, refs.iter().copied(), l).is_some() {
                            line = Some(l);
                            break 'outer;
                        }
                    }
                }
            }
            if let Some(l) = line {
                passed += 1;
                let portals: Vec<usize> = steps.iter().map(|s| s.portal).collect();
                assert!(
                    matches!(cone.decide(Lines::Closed), Decision::Visible(..)),
                    "chain {portals:?}: the line {l:?} passes it, the cone says hidden"
                );
            }
        });
        (chains, passed)
    }

    #[test]
    fn cones_of_chains_with_vertex_lines_are_visible() {
        let mut total = (0, 0);
        let mut add = |r: (usize, usize)| {
            total.0 += r.0;
            total.1 += r.1;
        };
        // (file, BFS start, cells, chain length): the second piece holds
        // the grazing-chain regression's chain.
        for (name, start, count, depth) in [
            ("lqdm13_a3.prt", 0, 16, 4),
            ("lqdm13_a3.prt", 300, 24, 3),
            ("start.prt", 0, 16, 4),
            ("start.prt", 150, 16, 4),
        ] {
            add(check_vertex_lines(
                &sub_model(&shipped_prt(name), start, count),
                depth,
            ));
        }
        let b = building::generate(&BuildingOptions {
            rooms: 24,
            floors: 2,
            seed: 3,
        })
        .unwrap();
        add(check_vertex_lines(&b.model, 4));
        eprintln!("chains {} with vertex lines {}", total.0, total.1);
        assert!(total.1 >= 100, "{total:?}");
    }
}
