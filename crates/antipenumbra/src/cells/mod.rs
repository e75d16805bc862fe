//! Cell/portal models and potentially visible sets.
//!
//! Space is divided into convex *cells* joined by convex *portals*; an
//! observer in a source cell sees out only through sequences of portals
//! (Teller 1992, section 1.2). This module holds:
//!
//! * [`Model`]: the cells (a count) and the portals (a polygon and the two
//!   cells it joins), read from JSON ([`Model::from_json`]) or from Quake
//!   portal files ([`Model::from_prt`]: `PRT1`, `PRT2`, `PRT1-AM`), written
//!   back by [`Model::to_json`] and [`Model::to_prt`], with the adjacency
//!   [`Model::neighbors`];
//! * [`building`]: a deterministic generator of axis-aligned buildings
//!   (rooms, doors, courtyards, windows, stairwells) of up to 100,000 rooms;
//! * [`region`]: exact visibility of a box in a cell from a cell (or a box in
//!   it), with witnesses;
//! * [`pvs`]: potentially visible sets, today the conservative Quake-`vis`
//!   style baseline ([`pvs::baseline_pvs`]).
//!
//! # Formats
//!
//! JSON: `{"cells": N, "portals": [{"cells": [a, b], "polygon": [[x, y, z],
//! ...]}, ...]}`, with an optional `"leaf_to_cell": [c0, c1, ...]` (written
//! for models read from clustered portal files). Other top-level keys (for
//! example the `"boxes"` the building generator adds) are ignored.
//!
//! Quake portal files, header first, one item per line:
//!
//! * `PRT1`, numleafs, numportals, then one line per portal
//!   `numpoints leafA leafB (x y z ) (x y z ) ...`: the leaves are the cells;
//! * `PRT2`, numleafs, numclusters, numportals, the portal lines (indices are
//!   clusters), then one list per cluster of its leaves, each ended by `-1`:
//!   the clusters are the cells and [`Model::leaf_to_cell`] maps leaves to them;
//! * `PRT1-AM`, numclusters, numportals, numleafs, the portal lines (indices
//!   are clusters), then the cluster of every leaf in leaf order.
//!
//! The header numbers and the leaf lists are read as whitespace-separated
//! tokens (any layout); every portal must be on one line. Every error names
//! the line (1-based) and, where one is at fault, the portal and the point
//! (0-based), as in `line 17: portal 12: expected 4 points, found 3`.
//!
//! # Portal geometry, and what "convex" means for later exact work
//!
//! A portal's winding is kept exactly as given. Real portal files hold tiny,
//! sliver and nearly coplanar windings that are not exactly planar in `f64`;
//! they are not rejected and no tolerance is applied. Instead each portal
//! records, decided exactly with [`orient3d`]
//! and [`orient2d`]:
//!
//! * [`Portal::planar`]: three of its points are not collinear and every point
//!   lies exactly on their plane;
//! * [`Portal::convex`]: it is planar and, in its plane, a convex polygon in
//!   winding order (repeated points and points exactly between their
//!   neighbours are allowed; reflex turns, spikes and double windings are not).
//!
//! **The region a portal stands for is the convex hull of its points.** That
//! is the conservative replacement for windings that are not exactly planar
//! and convex: it contains every point of the winding (and of every
//! triangulation of it), so treating the portal as its hull can only add
//! sight lines, never remove one. For a portal with `convex == true` the hull
//! is the polygon itself. (Projecting the points onto a best-fit plane would
//! *not* be conservative: it moves the portal.) [`Portal::hull_points`] gives
//! the points of the hull's boundary in a planar projection, for code that
//! wants a polygon; [`pvs`] documents how the baseline treats the hull.
//!
//! Winding orientation follows Quake: the normal `(p0 − p1) × (p2 − p1)`
//! points into the first cell (seen from the first cell the winding turns
//! clockwise). Portals are passable both ways and the PVS code does not rely
//! on the orientation; the building generator and the `.prt` writer keep it.
//!
//! # Limits
//!
//! Coordinates must be finite and zero or of magnitude in `[2^-200, 2^200]`
//! (as for [`crate::Scene`], so that exact predicates never overflow), every
//! portal needs at least 3 points and two different cells, and a model has
//! at most [`MAX_CELLS`] cells.

mod beam;
pub mod building;
mod clip;
mod cone;
mod exact_pvs;
mod json;
mod might;
mod prt;
pub mod pvs;
pub mod region;
mod sight;
mod trace;
mod window;

use std::fmt;
use std::sync::OnceLock;

use crate::kernel::predicates::{orient2d, orient3d, Sign};
use crate::scene::{MAX_COORDINATE, MIN_COORDINATE};

pub use prt::PrtFormat;

/// The most cells a model may have (`2^26`): bounds the memory the adjacency
/// takes whatever a file declares.
pub const MAX_CELLS: usize = 1 << 26;

/// A portal: a polygon on the shared boundary of two cells, passable both ways.
#[derive(Debug, Clone, PartialEq)]
pub struct Portal {
    /// The two cells it joins; the winding's normal points into `cells[0]`.
    pub cells: [usize; 2],
    /// The winding, as given (at least 3 finite points).
    pub polygon: Vec<[f64; 3]>,
    /// Whether the points are exactly coplanar (and not all collinear).
    pub planar: bool,
    /// Whether the winding is exactly planar and convex in winding order.
    pub convex: bool,
}

impl Portal {
    /// A portal joining `cells` through `polygon`, with its [`planar`](Self::planar)
    /// and [`convex`](Self::convex) flags computed exactly. Does not validate:
    /// [`Model::new`] does.
    pub fn new(cells: [usize; 2], polygon: Vec<[f64; 3]>) -> Portal {
        let (planar, convex) = classify(&polygon);
        Portal {
            cells,
            polygon,
            planar,
            convex,
        }
    }

    /// The cell on the other side from `cell` (`cells[0]` unless `cell` is it).
    pub fn other(&self, cell: usize) -> usize {
        if self.cells[0] == cell {
            self.cells[1]
        } else {
            self.cells[0]
        }
    }

    /// The indices of the points on the boundary of the convex hull of the
    /// portal's points projected along the coordinate axis (`axis`, 0 = x) that
    /// the winding's Newell normal is largest along, in hull order, without
    /// collinear points; decided exactly with `orient2d`. For a
    /// [`convex`](Self::convex) portal without repeated or collinear points
    /// this is every index in some cyclic order.
    pub fn hull_points(&self) -> (usize, Vec<usize>) {
        let axis = dominant_axis(&self.polygon);
        (axis, hull_2d(&self.polygon, axis))
    }
}

/// A cell/portal model.
///
/// The fields are public to read. After changing [`portals`](Self::portals)
/// or [`cells`](Self::cells) of a model whose [`neighbors`](Self::neighbors)
/// were already asked for, call [`Model::refresh`] (the adjacency is built on
/// first use and kept).
#[derive(Debug, Clone)]
pub struct Model {
    /// The number of cells; cells are `0..cells`.
    pub cells: usize,
    /// The portals.
    pub portals: Vec<Portal>,
    /// For models read from clustered portal files (`PRT2`, `PRT1-AM`): the
    /// cell (cluster) of every leaf.
    pub leaf_to_cell: Option<Vec<usize>>,
    adjacency: OnceLock<Adjacency>,
}

impl PartialEq for Model {
    fn eq(&self, other: &Model) -> bool {
        self.cells == other.cells
            && self.portals == other.portals
            && self.leaf_to_cell == other.leaf_to_cell
    }
}

/// The adjacency in compressed rows: the neighbours of cell `c` are
/// `entries[offsets[c]..offsets[c + 1]]`.
#[derive(Debug, Clone)]
struct Adjacency {
    cells: usize,
    portals: usize,
    offsets: Vec<usize>,
    entries: Vec<(usize, usize)>,
}

impl Model {
    /// A validated model: every portal joins two different cells below
    /// `cells` and has at least 3 finite points in range; `leaf_to_cell`
    /// entries are cells. Errors name the portal and point (no line).
    pub fn new(
        cells: usize,
        portals: Vec<Portal>,
        leaf_to_cell: Option<Vec<usize>>,
    ) -> Result<Model, ModelError> {
        if cells > MAX_CELLS {
            return Err(ModelError::new(ModelErrorKind::TooManyCells {
                count: cells,
            }));
        }
        for (i, p) in portals.iter().enumerate() {
            check_portal(cells, p.cells, &p.polygon).map_err(|e| e.at_portal(i))?;
        }
        if let Some(map) = &leaf_to_cell {
            for (leaf, &c) in map.iter().enumerate() {
                if c >= cells {
                    return Err(ModelError::new(ModelErrorKind::LeafCellOutOfRange {
                        leaf,
                        cell: c,
                        cells,
                    }));
                }
            }
        }
        Ok(Model {
            cells,
            portals,
            leaf_to_cell,
            adjacency: OnceLock::new(),
        })
    }

    /// Reads the JSON format (see the [module documentation](self)).
    pub fn from_json(text: &str) -> Result<Model, ModelError> {
        json::parse(text)
    }

    /// Writes the JSON format on one line (`leaf_to_cell` only when present).
    pub fn to_json(&self) -> String {
        json::write(self)
    }

    /// Reads a Quake portal file (`PRT1`, `PRT2` or `PRT1-AM`).
    pub fn from_prt(text: &str) -> Result<Model, ModelError> {
        prt::parse(text)
    }

    /// Writes a Quake portal file. `PRT1` writes the cells as leaves (and drops
    /// [`leaf_to_cell`](Self::leaf_to_cell)); `PRT2` and `PRT1-AM` write the
    /// cells as clusters, with one leaf per cell when the model has no
    /// `leaf_to_cell`. Coordinates are written in Rust's shortest round-trip
    /// form, so reading the file back gives the same model.
    pub fn to_prt(&self, format: PrtFormat) -> String {
        prt::write(self, format)
    }

    /// Reads a model from text: a portal file if it starts with `PRT`, JSON
    /// otherwise.
    pub fn parse(text: &str) -> Result<Model, ModelError> {
        if text
            .trim_start_matches('\u{feff}')
            .trim_start()
            .starts_with("PRT")
        {
            Model::from_prt(text)
        } else {
            Model::from_json(text)
        }
    }

    /// Reads a model file: `.json` as JSON, `.prt` as a portal file, anything
    /// else by its first bytes ([`Model::parse`]).
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<Model, ModelError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| {
            ModelError::new(ModelErrorKind::Io(format!(
                "cannot read {}: {e}",
                path.display()
            )))
        })?;
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("json") => Model::from_json(&text),
            Some("prt") => Model::from_prt(&text),
            _ => Model::parse(&text),
        }
    }

    /// The portals of `cell`, as `(portal, other cell)` pairs in portal order.
    ///
    /// # Panics
    ///
    /// If `cell >= self.cells`, or if the portals or the cell count changed
    /// since the adjacency was built without a [`Model::refresh`].
    pub fn neighbors(&self, cell: usize) -> &[(usize, usize)] {
        let adj = self.adjacency.get_or_init(|| self.build_adjacency());
        assert!(
            adj.cells == self.cells && adj.portals == self.portals.len(),
            "Model::neighbors: the model changed since the adjacency was built; call Model::refresh"
        );
        &adj.entries[adj.offsets[cell]..adj.offsets[cell + 1]]
    }

    /// Forgets the adjacency, so that [`Model::neighbors`] rebuilds it.
    pub fn refresh(&mut self) {
        self.adjacency = OnceLock::new();
    }

    /// Whether every cell can reach every other through portals (true for
    /// zero or one cell).
    pub fn is_connected(&self) -> bool {
        if self.cells <= 1 {
            return true;
        }
        let mut seen = vec![false; self.cells];
        let mut stack = vec![0];
        seen[0] = true;
        let mut count = 1;
        while let Some(c) = stack.pop() {
            for &(_, o) in self.neighbors(c) {
                if !seen[o] {
                    seen[o] = true;
                    count += 1;
                    stack.push(o);
                }
            }
        }
        count == self.cells
    }

    fn build_adjacency(&self) -> Adjacency {
        let mut offsets = vec![0usize; self.cells + 1];
        for p in &self.portals {
            offsets[p.cells[0] + 1] += 1;
            offsets[p.cells[1] + 1] += 1;
        }
        for c in 0..self.cells {
            offsets[c + 1] += offsets[c];
        }
        let mut fill = offsets.clone();
        let mut entries = vec![(0usize, 0usize); offsets[self.cells]];
        for (i, p) in self.portals.iter().enumerate() {
            let [a, b] = p.cells;
            entries[fill[a]] = (i, b);
            fill[a] += 1;
            entries[fill[b]] = (i, a);
            fill[b] += 1;
        }
        Adjacency {
            cells: self.cells,
            portals: self.portals.len(),
            offsets,
            entries,
        }
    }
}

/// Checks one portal's cells and points (errors carry the point, not the portal).
fn check_portal(cells: usize, pc: [usize; 2], polygon: &[[f64; 3]]) -> Result<(), ModelError> {
    for &c in &pc {
        if c >= cells {
            return Err(ModelError::new(ModelErrorKind::CellOutOfRange {
                cell: c,
                cells,
            }));
        }
    }
    if pc[0] == pc[1] {
        return Err(ModelError::new(ModelErrorKind::SelfPortal { cell: pc[0] }));
    }
    if polygon.len() < 3 {
        return Err(ModelError::new(ModelErrorKind::TooFewPoints {
            count: polygon.len(),
        }));
    }
    for (j, p) in polygon.iter().enumerate() {
        for &x in p {
            if !x.is_finite() {
                return Err(ModelError::new(ModelErrorKind::NonFinite).at_point(j));
            }
            if !(x == 0.0 || (MIN_COORDINATE..=MAX_COORDINATE).contains(&x.abs())) {
                return Err(ModelError::new(ModelErrorKind::OutOfRange).at_point(j));
            }
        }
    }
    Ok(())
}

/// An error reading or validating a model: what went wrong and where.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError {
    /// The line of the input (1-based), when the input is text.
    pub line: Option<usize>,
    /// The portal (0-based, in input order), when one is at fault.
    pub portal: Option<usize>,
    /// The point of that portal (0-based), when one is at fault.
    pub point: Option<usize>,
    /// What went wrong.
    pub kind: ModelErrorKind,
}

/// What went wrong reading or validating a model.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ModelErrorKind {
    /// The file cannot be read.
    Io(String),
    /// The text does not follow the format; the message says how.
    Syntax(String),
    /// A portal line declares a point count other than the points on it.
    PointCount {
        /// The declared count.
        expected: usize,
        /// The points found on the line.
        found: usize,
    },
    /// A portal has fewer than 3 points.
    TooFewPoints {
        /// Its point count.
        count: usize,
    },
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// A nonzero coordinate has magnitude outside `[2^-200, 2^200]`.
    OutOfRange,
    /// A portal names a cell that does not exist.
    CellOutOfRange {
        /// The cell named.
        cell: usize,
        /// The number of cells.
        cells: usize,
    },
    /// A portal joins a cell to itself.
    SelfPortal {
        /// The cell.
        cell: usize,
    },
    /// More than [`MAX_CELLS`] cells.
    TooManyCells {
        /// The declared count.
        count: usize,
    },
    /// A leaf is mapped to a cell that does not exist.
    LeafCellOutOfRange {
        /// The leaf.
        leaf: usize,
        /// The cell it is mapped to.
        cell: usize,
        /// The number of cells.
        cells: usize,
    },
}

impl ModelError {
    /// An error of `kind` at no particular place.
    pub fn new(kind: ModelErrorKind) -> ModelError {
        ModelError {
            line: None,
            portal: None,
            point: None,
            kind,
        }
    }

    /// A syntax error with a message.
    pub(crate) fn syntax(msg: impl Into<String>) -> ModelError {
        ModelError::new(ModelErrorKind::Syntax(msg.into()))
    }

    /// The same error at `line` (1-based).
    pub fn at_line(mut self, line: usize) -> ModelError {
        self.line = Some(line);
        self
    }

    /// The same error at `portal`.
    pub fn at_portal(mut self, portal: usize) -> ModelError {
        self.portal = Some(portal);
        self
    }

    /// The same error at `point`.
    pub fn at_point(mut self, point: usize) -> ModelError {
        self.point = Some(point);
        self
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(l) = self.line {
            write!(f, "line {l}: ")?;
        }
        if let Some(p) = self.portal {
            write!(f, "portal {p}: ")?;
        }
        if let Some(p) = self.point {
            write!(f, "point {p}: ")?;
        }
        match &self.kind {
            ModelErrorKind::Io(m) | ModelErrorKind::Syntax(m) => f.write_str(m),
            ModelErrorKind::PointCount { expected, found } => {
                write!(f, "expected {expected} points, found {found}")
            }
            ModelErrorKind::TooFewPoints { count } => {
                write!(f, "{count} points, at least 3 needed")
            }
            ModelErrorKind::NonFinite => f.write_str("coordinate is not finite"),
            ModelErrorKind::OutOfRange => f.write_str(
                "coordinate magnitude outside [2^-200, 2^200] (nonzero values must be in range)",
            ),
            ModelErrorKind::CellOutOfRange { cell, cells } => {
                write!(f, "cell {cell} out of range (the model has {cells} cells)")
            }
            ModelErrorKind::SelfPortal { cell } => {
                write!(f, "joins cell {cell} to itself")
            }
            ModelErrorKind::TooManyCells { count } => {
                write!(f, "{count} cells, more than the limit of {MAX_CELLS}")
            }
            ModelErrorKind::LeafCellOutOfRange { leaf, cell, cells } => write!(
                f,
                "leaf {leaf} is mapped to cell {cell}, out of range (the model has {cells} cells)"
            ),
        }
    }
}

impl std::error::Error for ModelError {}

// ---------------------------------------------------------------------------
// Exact classification of windings.

/// The projection dropping `axis`, keeping the other two in cyclic order.
pub(crate) fn project(v: [f64; 3], axis: usize) -> [f64; 2] {
    [v[(axis + 1) % 3], v[(axis + 2) % 3]]
}

/// `(planar, convex)` of a winding, decided exactly.
fn classify(poly: &[[f64; 3]]) -> (bool, bool) {
    let n = poly.len();
    if n < 3 {
        return (false, false);
    }
    // A non-collinear triple (0, j, k).
    let p0 = poly[0];
    let Some(j) = (1..n).find(|&j| poly[j] != p0) else {
        return (false, false);
    };
    let pj = poly[j];
    let mut found = None;
    for (k, &pk) in poly.iter().enumerate().skip(j + 1) {
        if let Some(axis) =
            (0..3).find(|&a| orient2d(project(p0, a), project(pj, a), project(pk, a)) != Sign::Zero)
        {
            found = Some((k, axis));
            break;
        }
    }
    let Some((k, axis)) = found else {
        return (false, false);
    };
    let pk = poly[k];
    if poly.iter().any(|&q| orient3d(p0, pj, pk, q) != Sign::Zero) {
        return (false, false);
    }
    // Planar: the projection dropping `axis` is an affine bijection of the
    // plane, so it keeps convexity.
    let pts: Vec<[f64; 2]> = poly.iter().map(|&v| project(v, axis)).collect();
    (true, convex_2d(&pts))
}

/// Whether a closed 2-D polygon is convex in its vertex order (either
/// orientation), allowing repeated vertices and vertices strictly between
/// their neighbours. Exact.
pub(crate) fn convex_2d(pts: &[[f64; 2]]) -> bool {
    // Drop repeated vertices (cyclically).
    let mut v: Vec<[f64; 2]> = Vec::with_capacity(pts.len());
    for &p in pts {
        if v.last() != Some(&p) {
            v.push(p);
        }
    }
    while v.len() > 1 && v.first() == v.last() {
        v.pop();
    }
    // Drop vertices exactly between their neighbours, until none is left.
    loop {
        let m = v.len();
        if m < 3 {
            return false;
        }
        let mut removed = false;
        for i in 0..m {
            let a = v[(i + m - 1) % m];
            let b = v[i];
            let c = v[(i + 1) % m];
            if orient2d(a, b, c) == Sign::Zero {
                if strictly_between(a, b, c) {
                    v.remove(i);
                    removed = true;
                    break;
                }
                // A spike (or a repeated vertex after removals): not convex.
                return false;
            }
        }
        if !removed {
            break;
        }
    }
    let m = v.len();
    let turn = orient2d(v[m - 1], v[0], v[1]);
    if (0..m).any(|i| orient2d(v[i], v[(i + 1) % m], v[(i + 2) % m]) != turn) {
        return false;
    }
    // All turns one way: convex iff the edge direction turns around once.
    // A direction is in the upper half [0, π) when dy > 0 or (dy = 0, dx > 0);
    // counter-clockwise steps of less than π cross angle 0 exactly when going
    // from the lower half to the upper half.
    let upper = |i: usize| {
        let (a, b) = (v[i], v[(i + 1) % m]);
        b[1] > a[1] || (b[1] == a[1] && b[0] > a[0])
    };
    let mut crossings = 0;
    for i in 0..m {
        let (h0, h1) = (upper(i), upper((i + 1) % m));
        let crossed = if turn == Sign::Positive {
            !h0 && h1
        } else {
            h0 && !h1
        };
        if crossed {
            crossings += 1;
        }
    }
    crossings == 1
}

/// For collinear `a, b, c`: whether `b` lies strictly between `a` and `c`.
fn strictly_between(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> bool {
    let axis = if a[0] != c[0] { 0 } else { 1 };
    if a[axis] == c[axis] {
        return false;
    }
    (a[axis] < b[axis] && b[axis] < c[axis]) || (c[axis] < b[axis] && b[axis] < a[axis])
}

/// The coordinate axis the Newell normal of a winding is largest along
/// (ties to the later axis, 2 when the normal is zero).
pub(crate) fn dominant_axis(poly: &[[f64; 3]]) -> usize {
    let n = newell_normal(poly);
    let a = [n[0].abs(), n[1].abs(), n[2].abs()];
    if a[0] > a[1] && a[0] > a[2] {
        0
    } else if a[1] > a[2] {
        1
    } else {
        2
    }
}

/// Newell's normal of a winding in `f64` (approximate, for choices only).
pub(crate) fn newell_normal(poly: &[[f64; 3]]) -> [f64; 3] {
    let m = poly.len();
    let mut n = [0.0; 3];
    for i in 0..m {
        let a = poly[i];
        let b = poly[(i + 1) % m];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    n
}

/// The indices of the vertices of the convex hull of the points projected
/// along `axis`, in counter-clockwise order of the projection, without
/// collinear points (Andrew's monotone chain with exact `orient2d`). One index
/// for coincident points, two for collinear ones.
pub(crate) fn hull_2d(poly: &[[f64; 3]], axis: usize) -> Vec<usize> {
    let pts: Vec<[f64; 2]> = poly.iter().map(|&v| project(v, axis)).collect();
    let mut idx: Vec<usize> = (0..pts.len()).collect();
    idx.sort_by(|&a, &b| {
        pts[a][0]
            .total_cmp(&pts[b][0])
            .then(pts[a][1].total_cmp(&pts[b][1]))
    });
    idx.dedup_by(|a, b| pts[*a] == pts[*b]);
    if idx.len() <= 2 {
        return idx;
    }
    let mut hull: Vec<usize> = Vec::with_capacity(2 * idx.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &usize>> = if pass == 0 {
            Box::new(idx.iter())
        } else {
            Box::new(idx.iter().rev())
        };
        for &i in iter {
            while hull.len() >= start + 2
                && orient2d(pts[hull[hull.len() - 2]], pts[hull[hull.len() - 1]], pts[i])
                    != Sign::Positive
            {
                hull.pop();
            }
            hull.push(i);
        }
        hull.pop();
    }
    if hull.len() < 2 {
        // All points collinear: the two ends.
        return vec![idx[0], idx[idx.len() - 1]];
    }
    hull
}

/// A shipped portal file of `../shared/data/librequake/`, parsed (tests).
#[cfg(test)]
pub(crate) fn shipped_prt(name: &str) -> Model {
    let text = std::fs::read_to_string(format!(
        "{}/../../../shared/data/librequake/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .or_else(|_| std::fs::read_to_string(format!("/work/shared/data/librequake/{name}")))
    .expect("the shipped portal file");
    Model::from_prt(&text).unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn convexity_cases() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!(convex_2d(&sq));
        let rev: Vec<_> = sq.iter().rev().copied().collect();
        assert!(convex_2d(&rev));
        // Collinear middle vertex and a repeated vertex are fine.
        assert!(convex_2d(&[
            [0.0, 0.0],
            [0.5, 0.0],
            [1.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0]
        ]));
        // Bow tie, reflex, spike, pentagram.
        assert!(!convex_2d(&[
            [0.0, 0.0],
            [1.0, 1.0],
            [1.0, 0.0],
            [0.0, 1.0]
        ]));
        assert!(!convex_2d(&[
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.5],
            [2.0, 2.0],
            [0.0, 2.0]
        ]));
        assert!(!convex_2d(&[
            [0.0, 0.0],
            [3.0, 0.0],
            [2.0, 0.0],
            [1.0, 1.0]
        ]));
        assert!(convex_2d(&[[0.0, 0.0], [2.0, 0.0], [3.0, 0.0], [1.0, 1.0]]));
        let star: Vec<[f64; 2]> = (0..5)
            .map(|i| {
                let a = (i * 2 % 5) as f64 * std::f64::consts::TAU / 5.0;
                [a.cos(), a.sin()]
            })
            .collect();
        assert!(!convex_2d(&star));
    }

    #[test]
    fn classify_tilted_and_bent() {
        let quad = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 0.0],
        ];
        assert_eq!(classify(&quad), (true, true));
        let mut bent = quad.clone();
        bent[2][2] = 1.0 + 1e-12;
        assert_eq!(classify(&bent), (false, false));
        let line = vec![[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]];
        assert_eq!(classify(&line), (false, false));
    }

    #[test]
    fn hull_of_points() {
        let pts = vec![
            [0.0, 0.0, 5.0],
            [2.0, 0.0, 5.0],
            [1.0, 0.0, 5.0],
            [2.0, 2.0, 5.0],
            [1.0, 1.0, 5.0],
            [0.0, 2.0, 5.0],
        ];
        let h = hull_2d(&pts, 2);
        assert_eq!(h, vec![0, 1, 3, 5]);
        let line = vec![[0.0, 0.0, 0.0], [2.0, 2.0, 0.0], [1.0, 1.0, 0.0]];
        assert_eq!(hull_2d(&line, 2), vec![0, 1]);
    }
}
