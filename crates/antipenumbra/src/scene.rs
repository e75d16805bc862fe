//! Scenes: the light polygon and the holes, validated and oriented.
//!
//! A [`Scene`] is the paper's input (section 3): a sequence `P_0 … P_{m−1}` of
//! convex polygons, `P_0` the light source and the others the holes in the order a
//! stabbing line traverses them. [`Scene::from_polygons`] checks every assumption
//! the algorithm relies on, exactly, and orients the polygons; every rejection is an
//! [`Error`] naming the polygon (0-based, input order) and, where one vertex is at
//! fault, the vertex (0-based, input order).
//!
//! # Validation
//!
//! For each polygon, in input order:
//!
//! 1. at least three vertices ([`ErrorKind::TooFewVertices`]);
//! 2. every coordinate finite ([`ErrorKind::NonFinite`]) and either zero or of
//!    magnitude in `[2^-200, 2^200]` ([`ErrorKind::OutOfRange`], see
//!    [`MIN_COORDINATE`], [`MAX_COORDINATE`]);
//! 3. no vertex equal to its cyclic predecessor ([`ErrorKind::RepeatedVertex`]);
//! 4. some three vertices not on one line ([`ErrorKind::Collinear`]); the *plane
//!    triple* is vertices `0`, `1` and the first vertex `c ≥ 2` not on the line
//!    through vertices `0` and `1`;
//! 5. every vertex exactly in the plane of the plane triple
//!    ([`ErrorKind::NonPlanar`], naming the first vertex off it);
//! 6. convex and simple ([`ErrorKind::NonConvex`]): projected exactly onto a
//!    coordinate plane, every turn is weakly the same way, a vertex with a zero
//!    turn (in the middle of a straight side: allowed) continues forward, and the
//!    boundary turns exactly once around. This is `O(k)` for `k` vertices.
//!
//! Then the sequence must be *separated* ([`ErrorKind::NotSeparated`]): for each
//! polygon `P_i`, all vertices of all later polygons lie strictly on one side of
//! the plane of `P_i` (the *forward* side) and, for holes (`i ≥ 1`), every vertex of
//! the light lies strictly on the other (*backward*) side. For the light the
//! forward side is the side of polygon 1; for a hole it is the side away from the
//! light. At least two polygons are required ([`ErrorKind::TooFewPolygons`]).
//!
//! Every geometric decision uses the exact predicates
//! [`crate::kernel::predicates`]; the only approximate quantities are the normals
//! and tolerances reported for convenience ([`Scene::plane`], [`Scene::scale`],
//! [`Scene::stabs_closed`]).
//!
//! # Orientation
//!
//! Each polygon is oriented so that, for a point `B` strictly on the backward side
//! of its plane and a vertex triple `a, b, c` in oriented cyclic order,
//! `orient3d(a, b, c, B) < 0`: seen by an observer looking along a stabbing line
//! from the light, the vertices run counter-clockwise (paper, section 3). Then
//! `side(s, e) ≥ 0` for every stabbing line `s` and every directed edge line `e`.
//! When the input winding is the other way the polygon is reversed
//! ([`Scene::is_reversed`]); edges keep their input numbering, only their
//! direction changes ([`Edge`]).
//!
//! # JSON
//!
//! [`Scene::from_json`] reads `{"polygons": [[[x, y, z], ...], ...]}` (further
//! top-level fields are ignored); [`Scene::to_json`] writes the same format. The
//! coordinates are read *exactly*: each number is converted with correct rounding
//! (the same value Rust's `str::parse::<f64>` gives), so a scene written by
//! [`Scene::to_json`] reads back bit for bit.

use std::cmp::Ordering;

use serde::Deserialize;

use crate::error::{Error, ErrorKind};
use crate::kernel::predicates::{orient2d, orient3d, Sign};
use crate::vec3::{cross, dot, sub};

/// The largest allowed coordinate magnitude, `2^200`.
pub const MAX_COORDINATE: f64 = f64::from_bits((1023 + 200) << 52);

/// The smallest allowed nonzero coordinate magnitude, `2^-200`.
pub const MIN_COORDINATE: f64 = f64::from_bits((1023 - 200) << 52);

/// One directed generator edge.
#[derive(Debug, Clone, PartialEq)]
pub struct Edge {
    /// Global id: polygons in input order, edge `index` of a polygon joins its
    /// input vertices `index` and `index + 1` (mod its count).
    pub id: usize,
    /// The polygon (0 is the light).
    pub polygon: usize,
    /// Index of the edge within its polygon.
    pub index: usize,
    /// Start of the directed edge, after orientation.
    pub from: [f64; 3],
    /// End of the directed edge, after orientation.
    pub to: [f64; 3],
}

/// A validated, oriented sequence of convex polygons: the light first, then the
/// holes in traversal order.
#[derive(Debug, Clone)]
pub struct Scene {
    polygons: Vec<Vec<[f64; 3]>>,
    reversed: Vec<bool>,
    edges: Vec<Edge>,
    offsets: Vec<usize>,
    /// Input indices `[0, 1, c]` of each polygon's plane triple.
    triples: Vec<[usize; 3]>,
    /// Unit normals pointing forward (approximate).
    normals: Vec<[f64; 3]>,
    /// The largest absolute coordinate.
    scale: f64,
}

/// What the per-polygon checks found out about a valid polygon.
struct Shape {
    /// Input indices of the plane triple.
    triple: [usize; 3],
    /// Approximate vector area in input winding (twice the area, pointing to the
    /// side from which the input winding looks counter-clockwise).
    area: [f64; 3],
}

/// The JSON file format.
#[derive(Deserialize)]
struct SceneFile {
    polygons: Vec<Vec<[f64; 3]>>,
}

impl Scene {
    /// Validates and orients polygons given as vertex lists: the light first, then
    /// the holes in traversal order. See the [module documentation](self) for the
    /// checks; every failure is an [`Error`], never a panic.
    pub fn from_polygons(polygons: Vec<Vec<[f64; 3]>>) -> Result<Scene, Error> {
        let m = polygons.len();
        if m < 2 {
            return Err(ErrorKind::TooFewPolygons { count: m }.into());
        }
        let mut shapes = Vec::with_capacity(m);
        for (p, poly) in polygons.iter().enumerate() {
            shapes.push(check_polygon(p, poly)?);
        }
        let triples: Vec<[usize; 3]> = shapes.iter().map(|s| s.triple).collect();
        let reversed = check_separation(&polygons, &triples)?;

        let normals = shapes
            .iter()
            .zip(&reversed)
            .map(|(s, &rev)| {
                // The input-winding area vector points backward exactly when the
                // input winding is already the oriented one.
                let a = if rev { s.area } else { neg3(s.area) };
                unit3(a)
            })
            .collect();

        let mut edges = Vec::new();
        let mut offsets = Vec::with_capacity(m + 1);
        for (p, poly) in polygons.iter().enumerate() {
            offsets.push(edges.len());
            let k = poly.len();
            for j in 0..k {
                let (a, b) = (poly[j], poly[(j + 1) % k]);
                let (from, to) = if reversed[p] { (b, a) } else { (a, b) };
                edges.push(Edge {
                    id: edges.len(),
                    polygon: p,
                    index: j,
                    from,
                    to,
                });
            }
        }
        offsets.push(edges.len());

        let scale = polygons
            .iter()
            .flatten()
            .flatten()
            .fold(0.0f64, |s, x| s.max(x.abs()));

        Ok(Scene {
            polygons,
            reversed,
            edges,
            offsets,
            triples,
            normals,
            scale,
        })
    }

    /// Parses `{"polygons": [[[x,y,z], ...], ...]}` and validates it with
    /// [`Scene::from_polygons`]. Unknown top-level fields are ignored.
    ///
    /// Malformed text or a document of the wrong shape gives
    /// [`ErrorKind::Parse`] with the parser's message (line and column) and, for a
    /// wrong shape, which polygon, vertex or coordinate is wrong. Coordinates are
    /// converted exactly (correctly rounded).
    pub fn from_json(text: &str) -> Result<Scene, Error> {
        let file: SceneFile = match serde_json::from_str(text) {
            Ok(file) => file,
            Err(e) => {
                let mut message = e.to_string();
                if e.is_data() {
                    if let Some(hint) = shape_hint(text) {
                        message = format!("{hint} ({message})");
                    }
                }
                return Err(ErrorKind::Parse { message }.into());
            }
        };
        if !text.trim_start().starts_with('{') {
            return Err(ErrorKind::Parse {
                message: "the top level must be an object with a \"polygons\" field".into(),
            }
            .into());
        }
        // serde_json's default float parsing is not always correctly rounded;
        // re-read the (now validated) number lexemes exactly.
        let polygons = match exact::polygons(text) {
            Some(exact) if same_shape(&exact, &file.polygons) => exact,
            _ => {
                return Err(ErrorKind::Parse {
                    message: "could not re-read the coordinates exactly".into(),
                }
                .into())
            }
        };
        Scene::from_polygons(polygons)
    }

    /// Writes the input polygons (input order, input winding) in the format
    /// [`Scene::from_json`] reads, one polygon per line. Numbers are written in
    /// the shortest form that reads back to the same `f64`.
    pub fn to_json(&self) -> String {
        let num = |x: f64| serde_json::to_string(&x).unwrap_or_else(|_| "null".to_string());
        let mut out = String::from("{\"polygons\": [\n");
        for (p, poly) in self.polygons.iter().enumerate() {
            out.push_str("  [");
            for (i, v) in poly.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                out.push_str(&format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2])));
            }
            out.push(']');
            if p + 1 < self.polygons.len() {
                out.push(',');
            }
            out.push('\n');
        }
        out.push_str("]}\n");
        out
    }

    /// The polygons' vertices in input order.
    pub fn polygons(&self) -> &[Vec<[f64; 3]>] {
        &self.polygons
    }

    /// The number of polygons (the light and the holes).
    pub fn polygon_count(&self) -> usize {
        self.polygons.len()
    }

    /// Whether polygon `p`'s input winding was reversed to orient it.
    pub fn is_reversed(&self, p: usize) -> bool {
        self.reversed[p]
    }

    /// All directed edges, by global id.
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// The total number of edges.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// Global ids of polygon `p`'s edges.
    pub fn polygon_edges(&self, p: usize) -> std::ops::Range<usize> {
        self.offsets[p]..self.offsets[p + 1]
    }

    /// A point of polygon `p`'s plane (its vertex 0) and an approximate unit
    /// normal pointing *forward*: the direction in which stabbing lines cross the
    /// plane (towards the later polygons; for the last polygon, away from the
    /// light). Panics if `p >= self.polygon_count()`.
    pub fn plane(&self, p: usize) -> ([f64; 3], [f64; 3]) {
        (self.polygons[p][0], self.normals[p])
    }

    /// Three non-collinear vertices of polygon `p`, exactly, in oriented order:
    /// `orient3d(t[0], t[1], t[2], x)` is positive for `x` on the forward side of
    /// the plane, negative on the backward side. Panics if `p` is out of range.
    pub fn plane_points(&self, p: usize) -> [[f64; 3]; 3] {
        let v = &self.polygons[p];
        let [a, b, c] = self.triples[p];
        if self.reversed[p] {
            [v[c], v[b], v[a]]
        } else {
            [v[a], v[b], v[c]]
        }
    }

    /// The exact side of polygon `p`'s plane on which `x` lies: positive forward,
    /// negative backward (towards the light), zero in the plane.
    pub fn plane_side(&self, p: usize, x: [f64; 3]) -> Sign {
        let [a, b, c] = self.plane_points(p);
        orient3d(a, b, c, x)
    }

    /// Polygon `p`'s vertices in oriented order: the input order, or its reverse
    /// (last input vertex first) when [`Scene::is_reversed`].
    pub fn oriented_vertices(&self, p: usize) -> Vec<[f64; 3]> {
        let mut v = self.polygons[p].clone();
        if self.reversed[p] {
            v.reverse();
        }
        v
    }

    /// The largest absolute value of any coordinate (a length scale for
    /// tolerances).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// A numeric check, for testing approximate constructions: whether the line
    /// `o + t·d` crosses the plane of every polygon, in order of increasing `t`
    /// (polygon 0 first), at a point within distance `tol · self.scale()` of the
    /// closed polygon. Crossings may be out of order by at most that distance
    /// along the line. A line parallel to a polygon's plane, a zero or non-finite
    /// direction, or a non-finite `tol` gives `false`.
    pub fn stabs_closed(&self, o: [f64; 3], d: [f64; 3], tol: f64) -> bool {
        let len = norm3(d);
        let tol = tol * self.scale;
        if !(len > 0.0 && len.is_finite() && tol.is_finite() && tol >= 0.0) {
            return false;
        }
        if !o.iter().all(|x| x.is_finite()) {
            return false;
        }
        let mut previous: Option<f64> = None;
        for p in 0..self.polygons.len() {
            let (a, n) = self.plane(p);
            let nd = dot(n, d);
            if nd == 0.0 {
                return false;
            }
            let t = dot(n, sub(a, o)) / nd;
            if !t.is_finite() {
                return false;
            }
            if let Some(prev) = previous {
                if (t - prev) * len < -tol {
                    return false;
                }
            }
            previous = Some(t);
            let x = [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
            let distance = self.distance_to_polygon(p, x);
            if distance.is_nan() || distance > tol {
                return false;
            }
        }
        true
    }

    /// Approximate Euclidean distance from `x` to the closed polygon `p`.
    fn distance_to_polygon(&self, p: usize, x: [f64; 3]) -> f64 {
        let v = self.oriented_vertices(p);
        let n = self.normals[p];
        let k = v.len();
        // Oriented vertices run counter-clockwise around the backward normal −n,
        // so the inside of edge a→b is towards (b − a) × n.
        let mut inside = true;
        for j in 0..k {
            let (a, b) = (v[j], v[(j + 1) % k]);
            let w = cross(sub(b, a), n);
            if dot(sub(x, a), w) < 0.0 {
                inside = false;
                break;
            }
        }
        if inside {
            return dot(sub(x, v[0]), n).abs();
        }
        (0..k)
            .map(|j| segment_distance(x, v[j], v[(j + 1) % k]))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Whether a coordinate is zero or of allowed magnitude (assumes it is finite).
fn in_range(x: f64) -> bool {
    x == 0.0 || (MIN_COORDINATE..=MAX_COORDINATE).contains(&x.abs())
}

/// The projection dropping `axis`; the kept coordinates are in cyclic order, so
/// `orient2d` of a projected triangle has the sign of component `axis` of its
/// normal `(b − a) × (c − a)`.
fn project(v: [f64; 3], axis: usize) -> [f64; 2] {
    [v[(axis + 1) % 3], v[(axis + 2) % 3]]
}

/// The per-polygon checks (see the module documentation), in order.
fn check_polygon(p: usize, v: &[[f64; 3]]) -> Result<Shape, Error> {
    let k = v.len();
    if k < 3 {
        return Err(ErrorKind::TooFewVertices {
            polygon: p,
            count: k,
        }
        .into());
    }
    for (i, x) in v.iter().enumerate() {
        if !x.iter().all(|c| c.is_finite()) {
            return Err(ErrorKind::NonFinite {
                polygon: p,
                vertex: i,
            }
            .into());
        }
        if !x.iter().all(|&c| in_range(c)) {
            return Err(ErrorKind::OutOfRange {
                polygon: p,
                vertex: i,
            }
            .into());
        }
    }
    for i in 0..k {
        if v[i] == v[(i + k - 1) % k] {
            return Err(ErrorKind::RepeatedVertex {
                polygon: p,
                vertex: i,
            }
            .into());
        }
    }

    // The plane triple: vertices 0, 1 and the first vertex off their line. A
    // triangle is degenerate exactly when all three coordinate projections are.
    let mut found = None;
    for (i, &x) in v.iter().enumerate().skip(2) {
        let signs: [Sign; 3] =
            std::array::from_fn(|a| orient2d(project(v[0], a), project(v[1], a), project(x, a)));
        if signs.iter().any(|&s| s != Sign::Zero) {
            found = Some((i, signs));
            break;
        }
    }
    let Some((c, signs)) = found else {
        return Err(ErrorKind::Collinear { polygon: p }.into());
    };
    let triple = [0, 1, c];

    for (i, &x) in v.iter().enumerate().skip(2) {
        if i != c && orient3d(v[0], v[1], v[c], x) != Sign::Zero {
            return Err(ErrorKind::NonPlanar {
                polygon: p,
                vertex: i,
            }
            .into());
        }
    }

    // Approximate vector area (fan from vertex 0; for a convex polygon every
    // term points the same way, so there is no cancellation between terms).
    let mut area = [0.0f64; 3];
    for i in 1..k - 1 {
        let t = cross(sub(v[i], v[0]), sub(v[i + 1], v[0]));
        for a in 0..3 {
            area[a] += t[a];
        }
    }

    // Drop the axis where the normal is largest among the axes whose projection
    // of the plane triple is exactly non-degenerate (so the projection is an
    // exact affine bijection of the plane onto a coordinate plane).
    let mut axis = (0..3).find(|&a| signs[a] != Sign::Zero).unwrap_or(0);
    for a in 0..3 {
        if signs[a] != Sign::Zero && area[a].abs() > area[axis].abs() {
            axis = a;
        }
    }
    let q: Vec<[f64; 2]> = v.iter().map(|&x| project(x, axis)).collect();
    check_convex(p, v, &q, signs[axis])?;

    // For a convex polygon the exact sign of the projected area is that of the
    // plane triple; make the approximate vector agree.
    if Sign::of(area[axis]) != signs[axis] {
        area = [0.0; 3];
        area[axis] = if signs[axis] == Sign::Positive {
            1.0
        } else {
            -1.0
        };
    }
    Ok(Shape { triple, area })
}

/// Whether the collinear turn `a → b → c` (with `a ≠ b ≠ c`) reverses direction:
/// some coordinate strictly increases on one step and strictly decreases on the
/// other. Exact: only comparisons.
fn backtracks(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    (0..3).any(|i| {
        let first = a[i].partial_cmp(&b[i]);
        let second = b[i].partial_cmp(&c[i]);
        matches!(
            (first, second),
            (Some(Ordering::Less), Some(Ordering::Greater))
                | (Some(Ordering::Greater), Some(Ordering::Less))
        )
    })
}

/// Convexity of a planar polygon `v` through its exact projection `q` (a bijection
/// of the polygon's plane onto a coordinate plane). `reference` is the orientation
/// of the projected plane triple.
///
/// A closed polygon is convex (weakly: vertices inside straight sides allowed) and
/// simple exactly when every turn is weakly the same way, no zero turn reverses
/// direction, and its edge directions wind around exactly once. With turns of
/// less than a half-turn each, the directions wind `w` times exactly when the
/// signs of the edges' first projected coordinate differences (ignoring zeros)
/// change `2w` times cyclically.
fn check_convex(p: usize, v: &[[f64; 3]], q: &[[f64; 2]], reference: Sign) -> Result<(), Error> {
    let k = q.len();
    let non_convex = |vertex| -> Error { ErrorKind::NonConvex { polygon: p, vertex }.into() };
    let turns: Vec<Sign> = (0..k)
        .map(|i| orient2d(q[(i + k - 1) % k], q[i], q[(i + 1) % k]))
        .collect();
    // For a convex polygon every nonzero turn has the reference orientation; for
    // a non-convex one, blame the turns in the minority (ties: against the
    // reference), which are the reflex vertices of a simple polygon with fewer
    // reflex than convex vertices.
    let positive = turns.iter().filter(|&&t| t == Sign::Positive).count();
    let negative = turns.iter().filter(|&&t| t == Sign::Negative).count();
    let expected = match positive.cmp(&negative) {
        Ordering::Greater => Sign::Positive,
        Ordering::Less => Sign::Negative,
        Ordering::Equal => reference,
    };
    for (i, &t) in turns.iter().enumerate() {
        let wrong = match t {
            Sign::Zero => backtracks(v[(i + k - 1) % k], v[i], v[(i + 1) % k]),
            t => t != expected,
        };
        if wrong {
            return Err(non_convex(i));
        }
    }

    // Winding number through the sign changes of the first coordinate's
    // differences: `(edge start, sign)` for the edges that are not vertical.
    let steps: Vec<(usize, Ordering)> = (0..k)
        .filter_map(|i| {
            let o = q[(i + 1) % k][0].partial_cmp(&q[i][0])?;
            (o != Ordering::Equal).then_some((i, o))
        })
        .collect();
    let mut changes = 0;
    let mut third = None;
    for w in steps.windows(2) {
        if w[0].1 != w[1].1 {
            changes += 1;
            if changes == 3 && third.is_none() {
                third = Some(w[1].0);
            }
        }
    }
    if let (Some(first), Some(last)) = (steps.first(), steps.last()) {
        if first.1 != last.1 {
            changes += 1;
        }
    }
    if changes != 2 {
        // More than once around (fewer than two changes cannot happen for a
        // closed polygon whose projection is not degenerate): name the vertex by
        // which the boundary has turned through more than a full turn.
        return Err(non_convex(third.unwrap_or(0)));
    }
    Ok(())
}

/// The separation checks; returns which polygons to reverse.
fn check_separation(
    polygons: &[Vec<[f64; 3]>],
    triples: &[[usize; 3]],
) -> Result<Vec<bool>, Error> {
    let m = polygons.len();
    let side = |i: usize, x: [f64; 3]| {
        let v = &polygons[i];
        let [a, b, c] = triples[i];
        orient3d(v[a], v[b], v[c], x)
    };
    let not_separated = |plane_of, polygon, vertex| -> Error {
        ErrorKind::NotSeparated {
            plane_of,
            polygon,
            vertex,
        }
        .into()
    };
    let mut reversed = Vec::with_capacity(m);
    for i in 0..m {
        // `forward`: the sign (against the input-order plane triple) of the side
        // the later polygons must be on.
        let forward = if i == 0 {
            match side(0, polygons[1][0]) {
                Sign::Zero => return Err(not_separated(0, 1, 0)),
                s => s,
            }
        } else {
            let back = match side(i, polygons[0][0]) {
                Sign::Zero => return Err(not_separated(i, 0, 0)),
                s => s,
            };
            for (vertex, &x) in polygons[0].iter().enumerate() {
                if side(i, x) != back {
                    return Err(not_separated(i, 0, vertex));
                }
            }
            flip(back)
        };
        for (j, poly) in polygons.iter().enumerate().skip(i + 1) {
            for (vertex, &x) in poly.iter().enumerate() {
                if side(i, x) != forward {
                    return Err(not_separated(i, j, vertex));
                }
            }
        }
        // Oriented: orient3d(triple, backward point) < 0, i.e. forward positive.
        reversed.push(forward == Sign::Negative);
    }
    Ok(reversed)
}

fn flip(s: Sign) -> Sign {
    match s {
        Sign::Positive => Sign::Negative,
        Sign::Negative => Sign::Positive,
        Sign::Zero => Sign::Zero,
    }
}

fn same_shape(a: &[Vec<[f64; 3]>], b: &[Vec<[f64; 3]>]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.len() == y.len())
}

/// Describes the first structural problem of a JSON document that parses but
/// does not have the scene's shape.
fn shape_hint(text: &str) -> Option<String> {
    use serde_json::Value;
    let value: Value = serde_json::from_str(text).ok()?;
    let Value::Object(map) = &value else {
        return Some("the top level must be an object with a \"polygons\" field".into());
    };
    let polygons = match map.get("polygons") {
        None => return Some("there is no \"polygons\" field".into()),
        Some(Value::Array(a)) => a,
        Some(_) => return Some("\"polygons\" must be an array of polygons".into()),
    };
    for (p, poly) in polygons.iter().enumerate() {
        let Value::Array(vertices) = poly else {
            return Some(format!(
                "polygon {p} must be an array of vertices [x, y, z]"
            ));
        };
        for (i, vertex) in vertices.iter().enumerate() {
            let Value::Array(coords) = vertex else {
                return Some(format!(
                    "polygon {p}, vertex {i} must be an array of 3 numbers"
                ));
            };
            if coords.len() != 3 {
                return Some(format!(
                    "polygon {p}, vertex {i} has {} coordinate(s), expected 3",
                    coords.len()
                ));
            }
            if let Some(c) = coords.iter().position(|c| !c.is_number()) {
                return Some(format!(
                    "polygon {p}, vertex {i}, coordinate {c} is not a number"
                ));
            }
        }
    }
    None
}

/// Exact re-reading of the coordinates of a document serde has already accepted.
mod exact {
    /// The polygons of a valid scene document, each number converted with
    /// correct rounding. `None` if the text is not of the expected form.
    pub(super) fn polygons(text: &str) -> Option<Vec<Vec<[f64; 3]>>> {
        let mut s = Scanner {
            b: text.as_bytes(),
            i: 0,
        };
        let mut result = None;
        s.ws();
        s.expect(b'{')?;
        s.ws();
        if s.peek() == Some(b'}') {
            return None;
        }
        loop {
            s.ws();
            let key = s.string()?;
            s.ws();
            s.expect(b':')?;
            s.ws();
            if key == "polygons" {
                result = Some(s.polygons()?);
            } else {
                s.skip_value(0)?;
            }
            s.ws();
            match s.next()? {
                b',' => continue,
                b'}' => break,
                _ => return None,
            }
        }
        result
    }

    struct Scanner<'a> {
        b: &'a [u8],
        i: usize,
    }

    impl<'a> Scanner<'a> {
        fn peek(&self) -> Option<u8> {
            self.b.get(self.i).copied()
        }

        fn next(&mut self) -> Option<u8> {
            let c = self.peek()?;
            self.i += 1;
            Some(c)
        }

        fn expect(&mut self, c: u8) -> Option<()> {
            (self.next()? == c).then_some(())
        }

        fn ws(&mut self) {
            while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
                self.i += 1;
            }
        }

        /// A `[...]` list of items separated by commas.
        fn list<T>(&mut self, mut item: impl FnMut(&mut Self) -> Option<T>) -> Option<Vec<T>> {
            self.expect(b'[')?;
            let mut out = Vec::new();
            self.ws();
            if self.peek() == Some(b']') {
                self.i += 1;
                return Some(out);
            }
            loop {
                self.ws();
                out.push(item(self)?);
                self.ws();
                match self.next()? {
                    b',' => continue,
                    b']' => return Some(out),
                    _ => return None,
                }
            }
        }

        fn polygons(&mut self) -> Option<Vec<Vec<[f64; 3]>>> {
            self.list(|s| {
                s.list(|s| {
                    let c = s.list(|s| s.number())?;
                    <[f64; 3]>::try_from(c).ok()
                })
            })
        }

        /// A JSON number, converted with correct rounding.
        fn number(&mut self) -> Option<f64> {
            let start = self.i;
            while matches!(
                self.peek(),
                Some(b'-' | b'+' | b'.' | b'e' | b'E' | b'0'..=b'9')
            ) {
                self.i += 1;
            }
            let lexeme = std::str::from_utf8(&self.b[start..self.i]).ok()?;
            if lexeme.is_empty() {
                return None;
            }
            lexeme.parse::<f64>().ok()
        }

        /// A JSON string, escapes decoded.
        fn string(&mut self) -> Option<String> {
            self.expect(b'"')?;
            let mut bytes = Vec::new();
            loop {
                match self.next()? {
                    b'"' => break,
                    b'\\' => match self.next()? {
                        b'"' => bytes.push(b'"'),
                        b'\\' => bytes.push(b'\\'),
                        b'/' => bytes.push(b'/'),
                        b'b' => bytes.push(8),
                        b'f' => bytes.push(12),
                        b'n' => bytes.push(b'\n'),
                        b'r' => bytes.push(b'\r'),
                        b't' => bytes.push(b'\t'),
                        b'u' => {
                            let mut units = vec![self.hex4()?];
                            if (0xD800..0xDC00).contains(&units[0])
                                && self.b.get(self.i..self.i + 2) == Some(b"\\u")
                            {
                                self.i += 2;
                                units.push(self.hex4()?);
                            }
                            let decoded = String::from_utf16_lossy(&units);
                            bytes.extend_from_slice(decoded.as_bytes());
                        }
                        _ => return None,
                    },
                    c => bytes.push(c),
                }
            }
            Some(String::from_utf8_lossy(&bytes).into_owned())
        }

        fn hex4(&mut self) -> Option<u16> {
            let digits = self.b.get(self.i..self.i + 4)?;
            self.i += 4;
            u16::from_str_radix(std::str::from_utf8(digits).ok()?, 16).ok()
        }

        /// Skips any JSON value.
        fn skip_value(&mut self, depth: usize) -> Option<()> {
            if depth > 1000 {
                return None;
            }
            match self.peek()? {
                b'"' => self.string().map(|_| ()),
                b'[' => self.list(|s| s.skip_value(depth + 1)).map(|_| ()),
                b'{' => {
                    self.i += 1;
                    self.ws();
                    if self.peek() == Some(b'}') {
                        self.i += 1;
                        return Some(());
                    }
                    loop {
                        self.ws();
                        self.string()?;
                        self.ws();
                        self.expect(b':')?;
                        self.ws();
                        self.skip_value(depth + 1)?;
                        self.ws();
                        match self.next()? {
                            b',' => continue,
                            b'}' => return Some(()),
                            _ => return None,
                        }
                    }
                }
                b't' | b'f' | b'n' => {
                    while matches!(self.peek(), Some(b'a'..=b'z')) {
                        self.i += 1;
                    }
                    Some(())
                }
                _ => self.number().map(|_| ()),
            }
        }
    }
}

fn neg3(a: [f64; 3]) -> [f64; 3] {
    [-a[0], -a[1], -a[2]]
}

/// Euclidean norm without overflow or underflow for finite input.
fn norm3(a: [f64; 3]) -> f64 {
    let m = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    let s = a.map(|x| x / m);
    m * dot(s, s).sqrt()
}

/// `a / |a|` (zero stays zero).
fn unit3(a: [f64; 3]) -> [f64; 3] {
    let n = norm3(a);
    if n > 0.0 && n.is_finite() {
        a.map(|x| x / n)
    } else {
        a
    }
}

/// Distance from `x` to the segment `[a, b]`.
fn segment_distance(x: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let e = sub(b, a);
    let ee = dot(e, e);
    let t = if ee > 0.0 {
        (dot(sub(x, a), e) / ee).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let y = [a[0] + t * e[0], a[1] + t * e[1], a[2] + t * e[2]];
    norm3(sub(x, y))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plucker::Plucker;
    use proptest::prelude::*;

    fn square(z: f64) -> Vec<[f64; 3]> {
        vec![[0.0, 0.0, z], [1.0, 0.0, z], [1.0, 1.0, z], [0.0, 1.0, z]]
    }

    /// The scene of the crate-level doc example.
    fn doc_scene() -> Vec<Vec<[f64; 3]>> {
        vec![
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            square(1.0),
            square(2.0),
        ]
    }

    fn kind(polygons: Vec<Vec<[f64; 3]>>) -> ErrorKind {
        Scene::from_polygons(polygons).unwrap_err().kind
    }

    fn centroid(v: &[[f64; 3]]) -> [f64; 3] {
        let n = v.len() as f64;
        let s = v
            .iter()
            .fold([0.0; 3], |s, x| [s[0] + x[0], s[1] + x[1], s[2] + x[2]]);
        s.map(|c| c / n)
    }

    /// Every edge line is on the non-negative side of the line through the
    /// centroids of the first and last polygons.
    fn centroid_line_sides_ok(scene: &Scene) -> bool {
        let m = scene.polygon_count();
        let p = centroid(&scene.polygons()[0]);
        let q = centroid(&scene.polygons()[m - 1]);
        let s = Plucker::from_points(p, q);
        scene.edges().iter().all(|e| {
            let line = Plucker::from_points(e.from, e.to);
            s.side(&line) >= 0.0 && orient3d(p, q, e.from, e.to) != Sign::Negative
        })
    }

    #[test]
    fn doc_example_accepted() {
        let scene = Scene::from_polygons(doc_scene()).unwrap();
        assert_eq!(scene.polygon_count(), 3);
        assert_eq!(scene.edge_count(), 11);
        assert_eq!(scene.polygon_edges(0), 0..3);
        assert_eq!(scene.polygon_edges(1), 3..7);
        assert_eq!(scene.polygon_edges(2), 7..11);
        assert_eq!(scene.scale(), 2.0);
        // Counter-clockwise from above, the light below: all reversed.
        assert!((0..3).all(|p| scene.is_reversed(p)));
        let e = &scene.edges()[3];
        assert_eq!((e.id, e.polygon, e.index), (3, 1, 0));
        assert_eq!((e.from, e.to), ([1.0, 0.0, 1.0], [0.0, 0.0, 1.0]));
        let e = &scene.edges()[6];
        assert_eq!((e.from, e.to), ([0.0, 0.0, 1.0], [0.0, 1.0, 1.0]));
        for (id, e) in scene.edges().iter().enumerate() {
            assert_eq!(e.id, id);
        }
        assert!(centroid_line_sides_ok(&scene));
        for p in 0..3 {
            let (o, n) = scene.plane(p);
            assert_eq!(o, scene.polygons()[p][0]);
            assert!((n[2] - 1.0).abs() < 1e-15 && n[0] == 0.0 && n[1] == 0.0);
            let [a, b, c] = scene.plane_points(p);
            assert_eq!(orient3d(a, b, c, [0.5, 0.5, 10.0]), Sign::Positive);
            assert_eq!(orient3d(a, b, c, [0.5, 0.5, -10.0]), Sign::Negative);
            assert_eq!(scene.plane_side(p, [0.0, 0.0, 5.0]), Sign::Positive);
            assert_eq!(scene.plane_side(p, scene.polygons()[p][1]), Sign::Zero);
        }
        assert_eq!(
            scene.oriented_vertices(1),
            vec![
                [0.0, 1.0, 1.0],
                [1.0, 1.0, 1.0],
                [1.0, 0.0, 1.0],
                [0.0, 0.0, 1.0]
            ]
        );
    }

    #[test]
    fn both_windings_oriented_identically() {
        let base = doc_scene();
        let reference = Scene::from_polygons(base.clone()).unwrap();
        for mask in 0..8u32 {
            let polygons: Vec<Vec<[f64; 3]>> = base
                .iter()
                .enumerate()
                .map(|(p, v)| {
                    let mut v = v.clone();
                    if mask & (1 << p) != 0 {
                        v.reverse();
                    }
                    v
                })
                .collect();
            let scene = Scene::from_polygons(polygons).unwrap();
            assert!(centroid_line_sides_ok(&scene), "mask {mask}");
            for p in 0..3 {
                assert_eq!(scene.is_reversed(p), mask & (1 << p) == 0, "mask {mask}");
                assert_eq!(scene.oriented_vertices(p), reference.oriented_vertices(p));
                assert_eq!(scene.plane(p).1, reference.plane(p).1);
                let [a, b, c] = scene.plane_points(p);
                assert_eq!(orient3d(a, b, c, [0.3, 0.3, 9.0]), Sign::Positive);
            }
        }
    }

    #[test]
    fn tilted_scene_oriented() {
        // Planes not parallel to each other nor to coordinate planes.
        let light = vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.5], [0.0, 2.0, 0.25]];
        let hole1 = vec![
            [0.0, 0.0, 2.0],
            [1.0, 0.0, 2.5],
            [1.0, 1.0, 3.0],
            [0.0, 1.0, 2.5],
        ];
        let hole2 = vec![
            [0.0, 0.0, 5.0],
            [0.0, 1.0, 5.0],
            [1.0, 1.0, 4.5],
            [1.0, 0.0, 4.5],
        ];
        for flip in [false, true] {
            let mut polygons = vec![light.clone(), hole1.clone(), hole2.clone()];
            if flip {
                polygons.iter_mut().for_each(|v| v.reverse());
            }
            let scene = Scene::from_polygons(polygons).unwrap();
            assert!(centroid_line_sides_ok(&scene));
            for p in 0..3 {
                let (o, n) = scene.plane(p);
                let ahead = [o[0] + n[0], o[1] + n[1], o[2] + n[2]];
                assert_eq!(scene.plane_side(p, ahead), Sign::Positive);
                assert!(n[2] > 0.0);
            }
        }
    }

    #[test]
    fn every_projection_axis() {
        // The doc scene with its axes permuted: planes x = const, y = const, z = const.
        for shift in 0..3 {
            let polygons: Vec<Vec<[f64; 3]>> = doc_scene()
                .into_iter()
                .map(|v| {
                    v.into_iter()
                        .map(|x| std::array::from_fn(|a| x[(a + shift) % 3]))
                        .collect()
                })
                .collect();
            let scene = Scene::from_polygons(polygons).unwrap();
            assert!(centroid_line_sides_ok(&scene));
            let mut d = [0.0; 3];
            d[(5 - shift) % 3] = 1.0;
            let mut o = [0.25; 3];
            o[(5 - shift) % 3] = -1.0;
            assert!(scene.stabs_closed(o, d, 1e-12), "shift {shift}");
            let mut bowtie = scene.polygons()[1].clone();
            bowtie.swap(1, 2);
            let mut polygons = scene.polygons().to_vec();
            polygons[1] = bowtie;
            assert!(matches!(
                kind(polygons),
                ErrorKind::NonConvex { polygon: 1, .. }
            ));
        }
    }

    #[test]
    fn collinear_vertices_accepted() {
        // Midpoints on every side; vertices 0, 1, 2 collinear.
        let hole = vec![
            [0.5, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 0.5, 1.0],
            [1.0, 1.0, 1.0],
            [0.5, 1.0, 1.0],
            [0.0, 1.0, 1.0],
            [0.0, 0.5, 1.0],
            [0.0, 0.0, 1.0],
        ];
        let start_mid = vec![
            [0.0, 0.0, 2.0],
            [0.25, 0.0, 2.0],
            [0.5, 0.0, 2.0],
            [1.0, 0.0, 2.0],
            [1.0, 1.0, 2.0],
        ];
        let light = doc_scene()[0].clone();
        let scene = Scene::from_polygons(vec![light, hole, start_mid]).unwrap();
        assert_eq!(scene.triples[2], [0, 1, 4]);
        assert_eq!(scene.triples[1], [0, 1, 2]);
        assert!(centroid_line_sides_ok(&scene));
    }

    #[test]
    fn large_convex_polygon_accepted() {
        let k = 300;
        let circle: Vec<[f64; 3]> = (0..k)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / k as f64;
                [3.0 * a.cos(), 3.0 * a.sin(), 1.0]
            })
            .collect();
        let mut twice = circle.clone();
        twice.extend(circle.iter().map(|v| [v[0], v[1], 2.0]));
        let light = doc_scene()[0].clone();
        let scene = Scene::from_polygons(vec![light.clone(), circle.clone()]).unwrap();
        assert!(scene.is_reversed(1));
        let top: Vec<[f64; 3]> = circle.iter().map(|v| [v[0], v[1], 2.0]).collect();
        let mut two_laps = top.clone();
        two_laps.extend(top.iter().copied());
        assert!(matches!(
            kind(vec![light, circle, two_laps]),
            ErrorKind::NonConvex { polygon: 2, .. }
        ));
    }

    #[test]
    fn scaled_scenes_accepted() {
        for e in [-150, -100, 100, 150] {
            let s = 2f64.powi(e);
            let polygons: Vec<Vec<[f64; 3]>> = doc_scene()
                .into_iter()
                .map(|v| v.into_iter().map(|x| x.map(|c| c * s)).collect())
                .collect();
            let scene = Scene::from_polygons(polygons).unwrap();
            assert!((0..3).all(|p| scene.is_reversed(p)));
            assert!(scene.stabs_closed([0.25 * s, 0.25 * s, 0.0], [0.0, 0.0, 1.0], 1e-12));
        }
        // The smallest allowed magnitude is accepted.
        let mut polygons = doc_scene();
        polygons[0][0] = [MIN_COORDINATE, 0.0, 0.0];
        Scene::from_polygons(polygons).unwrap();
    }

    #[test]
    fn coordinate_range() {
        assert_eq!(MAX_COORDINATE, 2f64.powi(200));
        assert_eq!(MIN_COORDINATE, 2f64.powi(-200));
        assert!(in_range(0.0) && in_range(-0.0) && in_range(1.0));
        assert!(in_range(MAX_COORDINATE) && in_range(-MIN_COORDINATE));
        assert!(!in_range(MAX_COORDINATE * 2.0) && !in_range(MIN_COORDINATE / 2.0));
        assert!(!in_range(f64::MIN_POSITIVE) && !in_range(5e-324) && !in_range(f64::MAX));
    }

    #[test]
    fn rejections_name_polygon_and_vertex() {
        assert_eq!(kind(vec![]), ErrorKind::TooFewPolygons { count: 0 });
        let mut bad = doc_scene();
        bad[1][3] = [0.0, 1.0, 1.0 + f64::EPSILON];
        assert_eq!(
            kind(bad),
            ErrorKind::NonPlanar {
                polygon: 1,
                vertex: 3
            }
        );
        // Off the plane of vertices 0, 1, 2 is vertex 3, not the moved vertex 2.
        let mut bad = doc_scene();
        bad[1][2] = [1.0, 1.0, 1.0 + f64::EPSILON];
        assert_eq!(
            kind(bad),
            ErrorKind::NonPlanar {
                polygon: 1,
                vertex: 3
            }
        );
        let mut bad = doc_scene();
        bad[2].insert(2, [1.0, 0.0, 2.0]);
        assert_eq!(
            kind(bad),
            ErrorKind::RepeatedVertex {
                polygon: 2,
                vertex: 2
            }
        );
        let mut bad = doc_scene();
        bad[2][3][2] = f64::NAN;
        assert_eq!(
            kind(bad),
            ErrorKind::NonFinite {
                polygon: 2,
                vertex: 3
            }
        );
    }

    #[test]
    fn backtracking_detection() {
        assert!(backtracks(
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [1.0, 0.0, 0.0]
        ));
        assert!(!backtracks(
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0]
        ));
        assert!(!backtracks(
            [0.0, 5.0, 0.0],
            [0.0, 4.0, 0.0],
            [0.0, 3.0, 0.0]
        ));
        assert!(backtracks(
            [1.0, 1.0, 1.0],
            [2.0, 2.0, 2.0],
            [0.0, 0.0, 0.0]
        ));
    }

    #[test]
    fn pentagram_rejected() {
        let pentagon: Vec<[f64; 3]> = (0..5)
            .map(|j| {
                let a = 0.3 + std::f64::consts::TAU * j as f64 / 5.0;
                [a.cos(), a.sin(), 1.0]
            })
            .collect();
        let light = vec![[-2.0, -2.0, 0.0], [2.0, -2.0, 0.0], [0.0, 2.0, 0.0]];
        Scene::from_polygons(vec![light.clone(), pentagon.clone()]).unwrap();
        let star: Vec<[f64; 3]> = [0, 2, 4, 1, 3].iter().map(|&j| pentagon[j]).collect();
        // x-coordinates of the star's vertices: 0.955, -0.947, 0.578, 0.014,
        // -0.596; the edges' x-differences run -, +, -, -, +: their sign changes a
        // third time at the edge leaving vertex 4, after more than a full turn.
        assert_eq!(
            kind(vec![light, star]),
            ErrorKind::NonConvex {
                polygon: 1,
                vertex: 4
            }
        );
    }

    #[test]
    fn stabs_closed_checks() {
        let scene = Scene::from_polygons(doc_scene()).unwrap();
        assert!(scene.stabs_closed([0.2, 0.2, -1.0], [0.0, 0.0, 1.0], 1e-12));
        assert!(scene.stabs_closed([0.2, 0.2, -1.0], [0.1, 0.2, 3.0], 1e-12));
        // Through a light vertex and hole corners: closed polygons.
        assert!(scene.stabs_closed([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.0));
        assert!(scene.stabs_closed([1.0, 0.0, 0.0], [0.0, 0.5, 1.0], 1e-12));
        // Wrong direction, missing polygon 0, parallel, degenerate input.
        assert!(!scene.stabs_closed([0.2, 0.2, -1.0], [0.0, 0.0, -1.0], 1e-12));
        assert!(!scene.stabs_closed([0.8, 0.8, 0.0], [0.0, 0.0, 1.0], 1e-3));
        assert!(scene.stabs_closed([0.5 + 1e-13, 0.5, 0.0], [0.0, 0.0, 1.0], 1e-12));
        assert!(!scene.stabs_closed([0.2, 0.2, 0.0], [1.0, 0.0, 0.0], 1e-12));
        assert!(!scene.stabs_closed([0.2, 0.2, 0.0], [0.0, 0.0, 0.0], 1e-12));
        assert!(!scene.stabs_closed([0.2, 0.2, 0.0], [0.0, 0.0, 1.0], f64::NAN));
        assert!(!scene.stabs_closed([f64::NAN, 0.2, 0.0], [0.0, 0.0, 1.0], 1.0));
        // Missing the last hole.
        assert!(!scene.stabs_closed([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], 1e-6));
    }

    #[test]
    fn json_round_trip_is_exact() {
        let xs = [
            -25.493450077642386,
            -14.377424323693013,
            9.853_000_000_000_001,
            2.5849999466993177e-54,
            1.848575324628245e-57,
        ];
        let ys = [0.1, 0.30000000000000004, 7.0e-3];
        let quad = |z: f64| {
            vec![
                [xs[0], ys[0], z],
                [xs[2], ys[0], z],
                [xs[2], ys[1] + 1.0, z],
                [xs[0] + xs[3], ys[2] + 1.5, z],
            ]
        };
        let light = vec![[-30.0, -1.0, xs[4]], [20.0, -1.0, xs[4]], [0.0, 5.0, xs[4]]];
        let polygons = vec![light, quad(1.0), quad(-14.377424323693013 + 20.0)];
        let scene = Scene::from_polygons(polygons.clone()).unwrap();
        let text = scene.to_json();
        let back = Scene::from_json(&text).unwrap();
        assert_eq!(back.polygons(), &polygons[..]);
        assert_eq!(back.to_json(), text);
        // Plain numbers in a hand-written file are read with correct rounding.
        let text = r#"{"polygons": [[[-25.493450077642386, 0, 0], [1, 0, 0], [0, 1, 0]],
            [[0,0,1],[1,0,1],[1,1,1],[0,1,1]]]}"#;
        let scene = Scene::from_json(text).unwrap();
        assert_eq!(
            scene.polygons()[0][0][0],
            "-25.493450077642386".parse::<f64>().unwrap()
        );
    }

    #[test]
    fn json_format_variants() {
        let doc = r#"{"polygons": [[[0,0,0],[1,0,0],[0,1,0]],[[0,0,1],[1,0,1],[1,1,1],[0,1,1]],
            [[0,0,2],[1,0,2],[1,1,2],[0,1,2]]]}"#;
        let scene = Scene::from_json(doc).unwrap();
        assert_eq!(scene.polygons(), &doc_scene()[..]);
        let extra = r#" { "name": "a \"]\" [", "meta": {"x": [1, -2.5e3, true, null, {}], "y": []},
            "\u0070olygons" : [ [ [ 0 , 0 , 0 ] , [ 1E0 , 0 , 0 ] , [ 0 , 1 , -0 ] ] ,
            [[0,0,1],[1,0,1],[1,1,1],[0,1,1]] ] , "after": "\ud83d\ude00" } "#;
        let scene = Scene::from_json(extra).unwrap();
        assert_eq!(scene.polygon_count(), 2);
        assert_eq!(scene.polygons()[0][1], [1.0, 0.0, 0.0]);
        assert!(scene.polygons()[0][2][2].is_sign_negative());
    }

    #[test]
    fn malformed_json_rejected() {
        let parse = |text: &str| match Scene::from_json(text) {
            Err(Error {
                kind: ErrorKind::Parse { message },
            }) => message,
            other => panic!("expected a parse error for {text:?}, got {other:?}"),
        };
        let m = parse("{\"polygons\": [[[0,0,0],\n [1,0");
        assert!(m.contains("line 2"), "{m}");
        let m = parse("");
        assert!(m.contains("line 1"), "{m}");
        let m = parse(r#"{"polygons": [[[0,0,0],[1,0],[0,1,0]]]}"#);
        assert!(
            m.contains("polygon 0, vertex 1 has 2 coordinate(s), expected 3"),
            "{m}"
        );
        assert!(m.contains("column"), "{m}");
        let m = parse(r#"{"polygons": [[[0,0,0],[1,0,0],[0,"1",0]]]}"#);
        assert!(
            m.contains("polygon 0, vertex 2, coordinate 1 is not a number"),
            "{m}"
        );
        let m = parse(r#"{"polygons": [[[0,0,0],[1,0,0],[0,1,0]], 7]}"#);
        assert!(m.contains("polygon 1 must be an array"), "{m}");
        let m = parse(r#"{"polygons": 3}"#);
        assert!(m.contains("\"polygons\" must be an array"), "{m}");
        let m = parse(r#"{"polygon": []}"#);
        assert!(m.contains("polygons"), "{m}");
        let m = parse(r#"[[[[0,0,0],[1,0,0],[0,1,0]]]]"#);
        assert!(m.contains("object"), "{m}");
        let m = parse(r#"{"polygons": [[[0,0,0],[1,0,0],[0,1,1e999]]]}"#);
        assert!(m.contains("line 1"), "{m}");
        let m = parse(r#"{"polygons": [], "polygons": []}"#);
        assert!(m.contains("duplicate"), "{m}");
        parse("{\"polygons\": [[[0,0,0]]]} trailing");
        // Valid JSON, invalid scene: a validation error, not a parse error.
        assert_eq!(
            Scene::from_json(r#"{"polygons": []}"#).unwrap_err().kind,
            ErrorKind::TooFewPolygons { count: 0 }
        );
    }

    fn coordinate() -> impl Strategy<Value = f64> {
        prop_oneof![
            4 => (-3i32..4).prop_map(f64::from),
            2 => -10.0f64..10.0,
            1 => any::<f64>(),
            1 => prop_oneof![
                Just(f64::NAN),
                Just(f64::INFINITY),
                Just(f64::NEG_INFINITY),
                Just(f64::MAX),
                Just(5e-324),
                Just(MAX_COORDINATE),
                Just(-MIN_COORDINATE),
                Just(1e300),
            ],
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        #[test]
        fn from_polygons_never_panics(
            polygons in prop::collection::vec(
                prop::collection::vec([coordinate(), coordinate(), coordinate()], 0..7),
                0..5,
            )
        ) {
            if let Ok(scene) = Scene::from_polygons(polygons) {
                prop_assert!(scene.edge_count() >= 6);
                let text = scene.to_json();
                let back = Scene::from_json(&text).unwrap();
                prop_assert_eq!(back.polygons(), scene.polygons());
            }
        }

        #[test]
        fn perturbed_scenes_never_panic(
            z in prop::collection::vec(coordinate(), 11),
            hole in prop::collection::vec([coordinate(), coordinate()], 3..8),
        ) {
            // Mostly valid structure with random heights and a random hole.
            let mut polygons = doc_scene();
            let mut k = 0;
            for poly in polygons.iter_mut() {
                for v in poly.iter_mut() {
                    // Small values nudge the height (often breaking planarity),
                    // others replace it (NaN, infinities, huge, tiny).
                    if z[k].is_finite() && z[k].abs() < 10.0 {
                        v[2] += z[k] * 1e-3;
                    } else {
                        v[2] = z[k];
                    }
                    k += 1;
                }
            }
            polygons.push(hole.iter().map(|h| [h[0], h[1], 3.0]).collect());
            let _ = Scene::from_polygons(polygons);
        }

        #[test]
        fn from_json_never_panics(text in "\\PC{0,60}") {
            let _ = Scene::from_json(&text);
            let wrapped = format!("{{\"polygons\": [{text}]}}");
            let _ = Scene::from_json(&wrapped);
        }
    }
}
