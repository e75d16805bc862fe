//! The JSON wire format of the command-line tool.
//!
//! These types exist only to be serialised. They are kept apart from the
//! library's types so that the library can change its internals without
//! changing what other tools read, and so that the format is written down in
//! one place: here.
//!
//! Every document is one JSON object on one line, followed by a newline
//! (pipe it through `jq .` to read it). Fields may be
//! added in later versions; fields are never renamed or removed without a
//! version bump. Readers should ignore fields they do not know.
//!
//! Coordinates are JSON numbers printed from `f64` (shortest round-trip form).
//! Polygons and edges are numbered from 0 in input order; polygon 0 is the
//! light source, the last polygon is the last hole.
//!
//! # `antipenumbra compute --format json`
//!
//! ```text
//! {
//!   "scene": {
//!     "polygons": m,              // number of polygons (light + holes)
//!     "edges": n                  // total number of polygon edges
//!   },
//!   "edges": [                    // the n directed generator edges, by id
//!     {
//!       "id": 0,                  // global edge id (polygons in input order)
//!       "polygon": 0,             // the polygon it belongs to (0 = light)
//!       "index": 0,               // edge `index` joins input vertices
//!                                 // `index` and `index + 1` (mod count)
//!       "from": [x, y, z],        // start, after orientation
//!       "to": [x, y, z]           // end, after orientation
//!     }, ...
//!   ],
//!   "polytope": {                 // the polytope of stabbing lines in
//!                                 // oriented projective Plücker 5-space
//!     "f_vector": [f0, f1, ...],  // faces per dimension, vertices first,
//!                                 // up to the facets
//!     "vertices": V,              // number of vertices (extreme rays)
//!     "edges": E,                 // number of edges (1-faces)
//!     "euler_characteristic": k,  // f0 - f1 + f2 - ... over "f_vector"
//!     "lineality": null           // or [p0, ..., p5]: when all polygon
//!                                 // planes share a line L, the cone is
//!                                 // C' + R·Π(L); these are Π(L)'s unit
//!                                 // Plücker coordinates, and the counts
//!                                 // above are those of the pointed part C'
//!   },
//!   "extremal_lines": [           // the extremal stabbing lines
//!     {
//!       "id": 0,                  // index in this list
//!       "kind": "VV",             // "VV", "VEE", "4E" or "degenerate"
//!       "edges": [0, 5, ...],     // ids of every edge whose line it meets,
//!                                 // ascending (decided exactly)
//!       "through": [[x, y, z],    // where it crosses the plane of the light
//!                   [x, y, z]],   // and the plane of the last hole
//!       "bounds_family": false,   // it bounds a continuous family of
//!                                 // extremal lines (degenerate input)
//!       "plucker": [p0, ..., p5], // Plücker coordinates, unit norm,
//!                                 // oriented from the light
//!       "face": {"vertex": i}     // where it lies on the polytope: a vertex
//!               | {"edge": i}     // or inside an edge, by index
//!     }, ...
//!   ],
//!   "summary": {                  // number of extremal lines of each kind
//!     "VV": a, "VEE": b, "4E": c, "degenerate": d
//!   },
//!   "swaths": [                   // the extremal swaths: traces of the
//!                                 // polytope's 2-faces on the quadric
//!     {
//!       "id": 0,                  // index in this list
//!       "kind": "VE",             // "VE" (planar), "EEE" (regulus) or
//!                                 // "degenerate"
//!       "edges": [a, b, c],       // its generator edges (the constraints
//!                                 // tight on its face; more if degenerate)
//!       "class": "penumbral",     // "penumbral" (bounds the antipenumbra)
//!                                 // or "internal"
//!       "exact_class": true,      // whether the class was decided exactly
//!                                 // (false: numerically, see swath.rs)
//!       "ends": [i, j],           // ids of its end extremal lines, in the
//!                                 // order of "samples" (a two-parameter
//!                                 // family lists all its corner lines)
//!       "samples": [              // stabbing lines along it, ends included,
//!         [[x, y, z], [x, y, z]], // each by its crossings of the planes of
//!         ...                     // the light and of the last hole
//!       ]
//!     }, ...
//!   ],
//!   "components": [               // one per connected component of the
//!     {"swaths": [i, j, ...],     // antipenumbra's boundary: its penumbral
//!      "closed": true,            // swaths in loop order (closed: false
//!      "inner": [k, ...]}, ...    // when degenerate input defeats the walk);
//!   ],                            // inner: the other half of a ring around
//!                                 // a planar piece, not walked
//!                                 // `antipenumbra::compute` (not parsing)
//!   "antiumbra": {                // the points that see all of the light
//!     "halfspaces": [             // it is the intersection of these (index
//!                                 // 0: the last hole's plane, open; then
//!                                 // per hole edge the planes through it and
//!                                 // its two extreme light vertices)
//!       {
//!         "normal": [x, y, z],    // the closed half-space normal·x ≤ offset
//!         "offset": c,            // (unit outward normal, rounded)
//!         "light_vertex": i,      // input index of the light vertex the
//!                                 // plane passes through (null: last plane)
//!         "edge": id,             // the hole edge it passes through (null:
//!                                 // last plane)
//!         "irredundant": true     // it carries a 2-face of the antiumbra
//!       }, ...
//!     ],
//!     "empty": false,             // no interior (empty or flat)
//!     "bounded": true,            // bounded (else it reaches infinity)
//!     "depth": d,                 // the slab the polyhedron is clipped to:
//!                                 // from the last hole's plane to d beyond
//!     "vertices": [[x, y, z], ...],  // the clipped polyhedron (rounded)
//!     "faces": [[i, j, k, ...], ...],// vertex loops, counter-clockwise seen
//!                                    // from outside
//!     "face_halfspaces": [h, ...]    // each face's index in "halfspaces", or
//!                                    // null for the far plane of the slab
//!   }
//! }
//! ```
//!
//! # `antipenumbra stab --format json`
//!
//! ```text
//! {
//!   "stabs": true,                // does some line stab every polygon in order?
//!   "witness": {                  // one such line, or null
//!     "through": [[x, y, z],      // where it crosses the plane of the light
//!                 [x, y, z]],     // and the plane of the last hole
//!     "strict": true,             // strictly inside every polygon (false when
//!                                 // only grazing lines exist)
//!     "plucker": [p0, ..., p5]    // its Plücker coordinates
//!   },
//!   "reason": null,               // when "stabs" is false: "empty-polytope"
//!                                 // or "misses-quadric"; otherwise null
//!   "detail": null                // when "stabs" is false, why in numbers:
//!                                 // {"edges": [...]} for "empty-polytope" (the
//!                                 // constraints that together admit nothing),
//!                                 // {"sign": ±1, "vertices": V, "edges": E} for
//!                                 // "misses-quadric" (every vertex of the
//!                                 // V-vertex, E-edge polytope has x⊙x of that
//!                                 // sign)
//! }
//! ```
//!
//! # `antipenumbra view --format json`
//!
//! ```text
//! {
//!   "views": [                    // one per point, in the order given
//!     {
//!       "point": [x, y, z],       // the observer
//!       "region": "antipenumbra", // "umbra", "antipenumbra" or "antiumbra"
//!                                 // (decided exactly)
//!       "fraction": f,            // visible area / light area: 1 exactly in
//!                                 // the antiumbra, 0 in the umbra
//!       "visible": [[x, y, z], ...], // the visible part of the light, a convex
//!                                 // polygon in its plane, in the light's
//!                                 // oriented order; [] in the umbra, one or
//!                                 // two points for a grazing view
//!       "aspect": [               // per side i (vertex i to i + 1), the
//!         {"edge": id,            // generator edge whose plane with the
//!          "polygon": p}, ...     // observer bounds it (polygon 0: a light
//!       ],                        // edge)
//!       "corners": [              // per vertex, what it is:
//!         {"light_vertex": i}     // a light vertex (input index), or
//!         | {"meet": [g, h]}, ... // where the planes of edges g and h meet
//!       ]                         // (same hole: a hole vertex; two holes:
//!     }, ...                      // an apparent crossing)
//!   ]
//! }
//! ```

use antipenumbra::antiumbra::{Antiumbra, Polyhedron};
use antipenumbra::stabbing::FaceRef;
use antipenumbra::view::{Corner, View};
use antipenumbra::{Computation, ExtremalLine, LineKind, NoStab, Scene, StabAnswer};
use serde::Serialize;

/// The document printed by `compute --format json`.
#[derive(Debug, Serialize)]
pub struct ComputeDoc {
    /// Counts of the input.
    pub scene: SceneSummary,
    /// Every directed edge, by id.
    pub edges: Vec<EdgeDoc>,
    /// The polytope of stabbing lines.
    pub polytope: PolytopeDoc,
    /// The extremal stabbing lines.
    pub extremal_lines: Vec<LineDoc>,
    /// Counts of extremal lines by kind.
    pub summary: KindSummary,
    /// The extremal swaths.
    pub swaths: Vec<SwathDoc>,
    /// The loops of penumbral swaths.
    pub components: Vec<ComponentDoc>,
    /// Milliseconds spent in the computation.
    pub timing_ms: f64,
    /// The antiumbra (set by the caller; absent when not computed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub antiumbra: Option<AntiumbraDoc>,
}

/// `"scene"`: polygon and edge counts.
#[derive(Debug, Serialize)]
pub struct SceneSummary {
    /// Number of polygons, light included.
    pub polygons: usize,
    /// Number of edges.
    pub edges: usize,
}

/// One entry of `"edges"`.
#[derive(Debug, Serialize)]
pub struct EdgeDoc {
    /// Global edge id.
    pub id: usize,
    /// Its polygon.
    pub polygon: usize,
    /// Its index within the polygon.
    pub index: usize,
    /// Start point after orientation.
    pub from: [f64; 3],
    /// End point after orientation.
    pub to: [f64; 3],
}

/// `"polytope"`: the size of the polytope.
#[derive(Debug, Serialize)]
pub struct PolytopeDoc {
    /// Faces per dimension, vertices first.
    pub f_vector: Vec<usize>,
    /// Number of vertices.
    pub vertices: usize,
    /// Number of edges.
    pub edges: usize,
    /// Alternating sum of the f-vector.
    pub euler_characteristic: i64,
    /// Plücker coordinates of the common line of all polygon planes, if any.
    pub lineality: Option<[f64; 6]>,
}

/// One entry of `"extremal_lines"`.
#[derive(Debug, Serialize)]
pub struct LineDoc {
    /// Index in the list.
    pub id: usize,
    /// `VV`, `VEE`, `4E` or `degenerate`.
    pub kind: &'static str,
    /// Ids of the edges it meets.
    pub edges: Vec<usize>,
    /// Crossings with the first and last polygon planes.
    pub through: [[f64; 3]; 2],
    /// Whether it bounds a continuous family.
    pub bounds_family: bool,
    /// Plücker coordinates.
    pub plucker: [f64; 6],
    /// Where it lies on the polytope.
    pub face: FaceDoc,
}

/// `"face"` of an extremal line.
#[derive(Debug, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FaceDoc {
    /// At a vertex of the polytope.
    Vertex(usize),
    /// Inside an edge of the polytope.
    Edge(usize),
}

/// `"summary"`: extremal lines per kind.
#[derive(Debug, Default, Serialize)]
pub struct KindSummary {
    /// Vertex–vertex lines.
    #[serde(rename = "VV")]
    pub vv: usize,
    /// Vertex–edge–edge lines.
    #[serde(rename = "VEE")]
    pub vee: usize,
    /// Lines meeting four edges.
    #[serde(rename = "4E")]
    pub four_e: usize,
    /// Degenerate lines.
    pub degenerate: usize,
}

impl KindSummary {
    /// Counts the lines of each kind.
    pub fn of(lines: &[ExtremalLine]) -> KindSummary {
        let mut s = KindSummary::default();
        for line in lines {
            match line.kind {
                LineKind::VV => s.vv += 1,
                LineKind::VEE => s.vee += 1,
                LineKind::FourE => s.four_e += 1,
                LineKind::Degenerate => s.degenerate += 1,
            }
        }
        s
    }
}

/// One entry of `"swaths"`.
#[derive(Debug, Serialize)]
pub struct SwathDoc {
    /// Index in the list.
    pub id: usize,
    /// `VE`, `EEE` or `degenerate`.
    pub kind: &'static str,
    /// Its generator edges.
    pub edges: Vec<usize>,
    /// `penumbral` or `internal`.
    pub class: &'static str,
    /// Whether `class` was decided exactly ([`antipenumbra::Swath::exact_class`]).
    pub exact_class: bool,
    /// Ids of its end extremal lines.
    pub ends: Vec<usize>,
    /// Sample stabbing lines, each by two points.
    pub samples: Vec<[[f64; 3]; 2]>,
}

/// One entry of `"components"`.
#[derive(Debug, Serialize)]
pub struct ComponentDoc {
    /// Its penumbral swaths in loop order.
    pub swaths: Vec<usize>,
    /// Whether `swaths` is a closed walk (each consecutive pair and the last
    /// and first share an extremal line); `false` only in degenerate input
    /// the walk cannot close (then `swaths` is in breadth-first order).
    pub closed: bool,
    /// Penumbral swaths of the component the walk does not follow: the
    /// second half of a ring of pencils around a planar piece of the
    /// boundary, covering the same piece as swaths of the walk. Usually
    /// empty.
    pub inner: Vec<usize>,
}

/// The alternating sum `f0 − f1 + f2 − …`.
pub fn euler_characteristic(f_vector: &[usize]) -> i64 {
    f_vector
        .iter()
        .enumerate()
        .map(|(i, &f)| if i % 2 == 0 { f as i64 } else { -(f as i64) })
        .sum()
}

impl ComputeDoc {
    /// Builds the document from a scene and what was computed for it.
    pub fn new(scene: &Scene, result: &Computation, timing_ms: f64) -> ComputeDoc {
        let f_vector = result.lattice.f_vector();
        ComputeDoc {
            scene: SceneSummary {
                polygons: scene.polygons().len(),
                edges: scene.edges().len(),
            },
            edges: scene
                .edges()
                .iter()
                .map(|e| EdgeDoc {
                    id: e.id,
                    polygon: e.polygon,
                    index: e.index,
                    from: e.from,
                    to: e.to,
                })
                .collect(),
            polytope: PolytopeDoc {
                euler_characteristic: euler_characteristic(&f_vector),
                f_vector,
                vertices: result.polytope.vertices().len(),
                edges: result.polytope.edges().len(),
                lineality: result.polytope.lineality(),
            },
            extremal_lines: result
                .extremal_lines
                .iter()
                .enumerate()
                .map(|(id, line)| LineDoc {
                    id,
                    kind: line.kind.name(),
                    edges: line.edges.clone(),
                    through: line.through,
                    bounds_family: line.bounds_family,
                    plucker: line.plucker.0,
                    face: match line.face {
                        FaceRef::Vertex(i) => FaceDoc::Vertex(i),
                        FaceRef::Edge(i) => FaceDoc::Edge(i),
                    },
                })
                .collect(),
            summary: KindSummary::of(&result.extremal_lines),
            swaths: result
                .swaths
                .iter()
                .enumerate()
                .map(|(id, s)| SwathDoc {
                    id,
                    kind: s.kind.name(),
                    edges: s.edges.clone(),
                    class: s.class.name(),
                    exact_class: s.exact_class,
                    ends: s.ends.clone(),
                    samples: s.samples.clone(),
                })
                .collect(),
            components: result
                .components
                .iter()
                .map(|k| ComponentDoc {
                    swaths: k.swaths.clone(),
                    closed: k.closed,
                    inner: k.inner.clone(),
                })
                .collect(),
            timing_ms,
            antiumbra: None,
        }
    }
}

/// The document printed by `stab --format json`.
#[derive(Debug, Serialize)]
pub struct StabDoc {
    /// Whether some line stabs the sequence.
    pub stabs: bool,
    /// One stabbing line, if any.
    pub witness: Option<WitnessDoc>,
    /// Why none does, if none does.
    pub reason: Option<&'static str>,
    /// The numbers behind `reason`.
    pub detail: Option<DetailDoc>,
}

/// `"witness"` of a stab document.
#[derive(Debug, Serialize)]
pub struct WitnessDoc {
    /// Crossings with the first and last polygon planes.
    pub through: [[f64; 3]; 2],
    /// Strictly inside every polygon.
    pub strict: bool,
    /// Plücker coordinates.
    pub plucker: [f64; 6],
}

/// `"detail"` of a stab document without a stabbing line.
#[derive(Debug, Serialize)]
#[serde(untagged)]
pub enum DetailDoc {
    /// For `empty-polytope`.
    EmptyPolytope {
        /// The constraints that admit no point.
        edges: Vec<usize>,
    },
    /// For `misses-quadric`.
    MissesQuadric {
        /// The sign of `x ⊙ x` over the whole polytope.
        sign: i8,
        /// Vertices of the polytope.
        vertices: usize,
        /// Edges of the polytope.
        edges: usize,
    },
}

/// The `"reason"` string of a [`NoStab`].
pub fn reason_name(reason: &NoStab) -> &'static str {
    match reason {
        NoStab::EmptyPolytope { .. } => "empty-polytope",
        NoStab::MissesQuadric { .. } => "misses-quadric",
    }
}

impl StabDoc {
    /// Builds the document from the answer to the stabbing query.
    pub fn new(answer: &StabAnswer) -> StabDoc {
        match answer {
            StabAnswer::Stabs(w) => StabDoc {
                stabs: true,
                witness: Some(WitnessDoc {
                    through: w.through,
                    strict: w.strict,
                    plucker: w.plucker.0,
                }),
                reason: None,
                detail: None,
            },
            StabAnswer::None(why) => StabDoc {
                stabs: false,
                witness: None,
                reason: Some(reason_name(why)),
                detail: Some(match why {
                    NoStab::EmptyPolytope { edges } => DetailDoc::EmptyPolytope {
                        edges: edges.clone(),
                    },
                    NoStab::MissesQuadric {
                        sign,
                        vertices,
                        edges,
                    } => DetailDoc::MissesQuadric {
                        sign: *sign,
                        vertices: *vertices,
                        edges: *edges,
                    },
                }),
            },
        }
    }
}

/// `"antiumbra"` of a compute document.
#[derive(Debug, Serialize)]
pub struct AntiumbraDoc {
    /// The half-spaces it is the intersection of.
    pub halfspaces: Vec<HalfspaceDoc>,
    /// No interior.
    pub empty: bool,
    /// Bounded.
    pub bounded: bool,
    /// Depth of the slab the polyhedron is clipped to.
    pub depth: f64,
    /// Vertices of the clipped polyhedron.
    pub vertices: Vec<[f64; 3]>,
    /// Its faces, as outward vertex loops.
    pub faces: Vec<Vec<usize>>,
    /// Each face's half-space (`null`: the far plane).
    pub face_halfspaces: Vec<Option<usize>>,
}

/// One entry of `"halfspaces"`.
#[derive(Debug, Serialize)]
pub struct HalfspaceDoc {
    /// Unit outward normal.
    pub normal: [f64; 3],
    /// `normal · x ≤ offset`.
    pub offset: f64,
    /// The light vertex the plane passes through (`null`: the last plane).
    pub light_vertex: Option<usize>,
    /// The hole edge the plane passes through (`null`: the last plane).
    pub edge: Option<usize>,
    /// Carries a 2-face.
    pub irredundant: bool,
}

impl AntiumbraDoc {
    /// Builds the document from the antiumbra and its clipped polyhedron.
    pub fn new(a: &Antiumbra, clipped: &Polyhedron, depth: f64) -> AntiumbraDoc {
        AntiumbraDoc {
            halfspaces: a
                .halfspaces
                .iter()
                .map(|h| HalfspaceDoc {
                    normal: h.normal,
                    offset: h.offset,
                    light_vertex: h.light_vertex,
                    edge: h.edge,
                    irredundant: h.irredundant,
                })
                .collect(),
            empty: a.empty,
            bounded: a.bounded,
            depth,
            vertices: clipped.vertices.clone(),
            faces: clipped.faces.clone(),
            face_halfspaces: clipped.face_halfspaces.clone(),
        }
    }
}

/// The document printed by `view --format json`.
#[derive(Debug, Serialize)]
pub struct ViewsDoc {
    /// One view per point.
    pub views: Vec<ViewDoc>,
}

/// One entry of `"views"`.
#[derive(Debug, Serialize)]
pub struct ViewDoc {
    /// The observer.
    pub point: [f64; 3],
    /// `umbra`, `antipenumbra` or `antiumbra`.
    pub region: &'static str,
    /// Visible area over light area.
    pub fraction: f64,
    /// The visible polygon.
    pub visible: Vec<[f64; 3]>,
    /// The generator of each side.
    pub aspect: Vec<AspectDoc>,
    /// What each vertex is.
    pub corners: Vec<CornerDoc>,
}

/// One entry of `"aspect"`.
#[derive(Debug, Serialize)]
pub struct AspectDoc {
    /// Global edge id.
    pub edge: usize,
    /// Its polygon.
    pub polygon: usize,
}

/// One entry of `"corners"`.
#[derive(Debug, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CornerDoc {
    /// A light vertex, by input index.
    LightVertex(usize),
    /// Where the planes of two generator edges meet.
    Meet([usize; 2]),
}

impl ViewsDoc {
    /// Builds the document from the views.
    pub fn new(views: &[View]) -> ViewsDoc {
        ViewsDoc {
            views: views
                .iter()
                .map(|v| ViewDoc {
                    point: v.point,
                    region: v.region.name(),
                    fraction: v.fraction,
                    visible: v.visible.clone(),
                    aspect: v
                        .aspect
                        .iter()
                        .map(|a| AspectDoc {
                            edge: a.edge,
                            polygon: a.polygon,
                        })
                        .collect(),
                    corners: v
                        .corners
                        .iter()
                        .map(|c| match *c {
                            Corner::LightVertex { vertex } => CornerDoc::LightVertex(vertex),
                            Corner::Meet { edges } => CornerDoc::Meet(edges),
                        })
                        .collect(),
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_characteristic_alternates() {
        assert_eq!(euler_characteristic(&[]), 0);
        assert_eq!(euler_characteristic(&[5, 8, 5]), 2);
        assert_eq!(euler_characteristic(&[4, 4]), 0);
    }

    #[test]
    fn summary_names_match_the_library() {
        let v = serde_json::to_value(KindSummary {
            vv: 1,
            vee: 2,
            four_e: 3,
            degenerate: 4,
        })
        .unwrap();
        for (kind, n) in [
            (LineKind::VV, 1),
            (LineKind::VEE, 2),
            (LineKind::FourE, 3),
            (LineKind::Degenerate, 4),
        ] {
            assert_eq!(v[kind.name()], n);
        }
    }

    #[test]
    fn stab_document_shapes() {
        use antipenumbra::{Plucker, Witness};
        let yes = StabAnswer::Stabs(Witness {
            plucker: Plucker::from_points([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            through: [[0.0, 0.0, 0.0], [0.0, 0.0, 2.0]],
            strict: true,
        });
        let v = serde_json::to_value(StabDoc::new(&yes)).unwrap();
        assert_eq!(v["stabs"], true);
        assert_eq!(v["witness"]["strict"], true);
        assert_eq!(v["witness"]["through"][1][2], 2.0);
        assert!(v["reason"].is_null());
        assert!(v["detail"].is_null());

        let no = StabAnswer::None(NoStab::EmptyPolytope { edges: vec![1, 4] });
        let v = serde_json::to_value(StabDoc::new(&no)).unwrap();
        assert_eq!(v["stabs"], false);
        assert!(v["witness"].is_null());
        assert_eq!(v["reason"], "empty-polytope");
        assert_eq!(v["detail"]["edges"], serde_json::json!([1, 4]));

        let no = StabAnswer::None(NoStab::MissesQuadric {
            sign: 1,
            vertices: 5,
            edges: 9,
        });
        let v = serde_json::to_value(StabDoc::new(&no)).unwrap();
        assert_eq!(v["reason"], "misses-quadric");
        assert_eq!(v["detail"]["sign"], 1);
    }

    #[test]
    fn view_document_shape() {
        let scene = antipenumbra::Scene::from_polygons(vec![
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            vec![
                [0.0, 0.0, 1.0],
                [1.0, 0.0, 1.0],
                [1.0, 1.0, 1.0],
                [0.0, 1.0, 1.0],
            ],
        ])
        .unwrap();
        let v = antipenumbra::view::view_from(&scene, [1.5, 0.5, 2.0]).unwrap();
        let doc = serde_json::to_value(ViewsDoc::new(&[v])).unwrap();
        let view = &doc["views"][0];
        assert_eq!(view["region"], "antipenumbra");
        assert_eq!(view["point"], serde_json::json!([1.5, 0.5, 2.0]));
        assert_eq!(view["visible"].as_array().unwrap().len(), 4);
        assert!(view["aspect"][0]["edge"].is_u64() && view["aspect"][0]["polygon"].is_u64());
        assert!(view["corners"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["meet"].is_array()));
        assert!(view["corners"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["light_vertex"].is_u64()));
    }

    #[test]
    fn face_and_detail_shapes() {
        assert_eq!(
            serde_json::to_string(&FaceDoc::Vertex(3)).unwrap(),
            r#"{"vertex":3}"#
        );
        assert_eq!(
            serde_json::to_string(&FaceDoc::Edge(7)).unwrap(),
            r#"{"edge":7}"#
        );
        let d = DetailDoc::MissesQuadric {
            sign: -1,
            vertices: 4,
            edges: 6,
        };
        assert_eq!(
            serde_json::to_string(&d).unwrap(),
            r#"{"sign":-1,"vertices":4,"edges":6}"#
        );
    }

    #[test]
    fn swaths_and_components_are_written() {
        let scene = antipenumbra::generate::teller_fig16();
        let result = antipenumbra::compute(&scene);
        let v = serde_json::to_value(ComputeDoc::new(&scene, &result, 0.0)).unwrap();
        let swaths = v["swaths"].as_array().unwrap();
        assert_eq!(swaths.len(), result.swaths.len());
        for (i, s) in swaths.iter().enumerate() {
            assert_eq!(s["id"], i);
            assert!(["VE", "EEE", "degenerate"].contains(&s["kind"].as_str().unwrap()));
            assert!(["penumbral", "internal"].contains(&s["class"].as_str().unwrap()));
            assert_eq!(
                s["exact_class"],
                serde_json::json!(result.swaths[i].exact_class)
            );
            assert_eq!(s["edges"].as_array().unwrap().len(), 3);
            assert_eq!(s["ends"].as_array().unwrap().len(), 2);
            let samples = s["samples"].as_array().unwrap();
            assert!(samples.len() >= 8);
            assert_eq!(samples[0].as_array().unwrap().len(), 2);
            assert_eq!(samples[0][1].as_array().unwrap().len(), 3);
        }
        let comps = v["components"].as_array().unwrap();
        assert_eq!(comps.len(), 1);
        assert!(!comps[0]["swaths"].as_array().unwrap().is_empty());
        assert_eq!(comps[0]["closed"], serde_json::json!(true));
        assert_eq!(comps[0]["inner"], serde_json::json!([]));
    }
}
