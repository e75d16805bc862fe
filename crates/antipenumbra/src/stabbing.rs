//! Extremal stabbing lines (paper, section 3) and the stabbing query.
//!
//! (Skeleton: implemented by the core work package.)

use crate::kernel::filter;
use crate::kernel::{exact, predicates, small, Sign};
use crate::plucker::{self, side_ball, side_exact, Plucker};
use crate::polytope::{LazyFaceLattice, Polytope};
use crate::scene::Scene;

/// The generic kinds of extremal stabbing line (paper, section 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LineKind {
    /// Through a vertex of one polygon and a vertex of another (tight on four
    /// edges, two at each vertex).
    VV,
    /// Through a vertex and meeting two further edges.
    VEE,
    /// Meeting four edges of four different polygons, through no vertex.
    FourE,
    /// Tight on more than the generic set of edges, or one of a continuous
    /// family (then it bounds the family).
    Degenerate,
}

impl LineKind {
    /// The name used in JSON output: `VV`, `VEE`, `4E` or `degenerate`.
    pub fn name(self) -> &'static str {
        match self {
            LineKind::VV => "VV",
            LineKind::VEE => "VEE",
            LineKind::FourE => "4E",
            LineKind::Degenerate => "degenerate",
        }
    }
}

/// Where on the polytope an extremal line lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaceRef {
    /// At a vertex of the (reduced) polytope.
    Vertex(usize),
    /// Inside an edge (1-face) of the polytope, given by its index in
    /// [`Polytope::edges`].
    Edge(usize),
}

/// One extremal stabbing line.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtremalLine {
    /// VV, VEE, 4E or degenerate.
    pub kind: LineKind,
    /// Global ids of every edge whose line this line meets (exactly decided),
    /// ascending.
    pub edges: Vec<usize>,
    /// Its Plücker coordinates, unit Euclidean norm, oriented from the light.
    pub plucker: Plucker,
    /// Where it crosses the plane of the first polygon and of the last one.
    pub through: [[f64; 3]; 2],
    /// Whether it bounds a continuous family of extremal lines (degenerate input).
    pub bounds_family: bool,
    /// Where it lies on the polytope. Of the two lines inside one polytope
    /// edge `(u, w)`, the one nearer `u` is listed first (decided exactly).
    pub face: FaceRef,
}

/// Everything [`compute`] finds.
#[derive(Debug, Clone)]
pub struct Computation {
    /// The polytope of stabbing lines.
    pub polytope: Polytope,
    /// Its face lattice (f-vector, 2-faces, incidences), built when first
    /// used (it dereferences to [`crate::polytope::FaceLattice`]; the swaths need only its 1-
    /// and 2-faces).
    pub lattice: LazyFaceLattice,
    /// Its extremal stabbing lines.
    pub extremal_lines: Vec<ExtremalLine>,
    /// Its extremal swaths, classified ([`crate::swath::swaths`]).
    pub swaths: Vec<crate::swath::Swath>,
    /// The connected components of the antipenumbra's boundary: loops of
    /// penumbral swaths ([`crate::swath::components_in`]).
    pub components: Vec<crate::swath::Component>,
}

/// Builds the polytope, its face lattice, its extremal stabbing lines, its
/// extremal swaths and the loops of penumbral swaths.
pub fn compute(scene: &Scene) -> Computation {
    let polytope = Polytope::new(scene);
    let lattice = polytope.lazy_face_lattice();
    let extremal_lines = extremal_lines(scene, &polytope);
    let swaths = crate::swath::swaths_in(scene, &polytope, lattice.faces2(), &extremal_lines);
    let components = crate::swath::components_in(scene, &swaths);
    Computation {
        polytope,
        lattice,
        extremal_lines,
        swaths,
        components,
    }
}

/// Exact sign of `x ⊙ y` for two vertices, with their enclosures `enc`.
fn side_sign_enc(p: &Polytope, enc: &[Enclosure], u: usize, w: usize) -> Sign {
    if let Some(s) = filter::side_sign(&enc[u].0, &enc[u].1, &enc[w].0, &enc[w].1) {
        return s;
    }
    exact_side_sign(p, u, w)
}

/// Exact sign of `x ⊙ y` for two vertices: fixed-width integers first, big
/// integers when they do not fit.
fn exact_side_sign(p: &Polytope, u: usize, w: usize) -> Sign {
    if let (Some(a), Some(b)) = (p.exact_full_small(u), p.exact_full_small(w)) {
        if let Some(s) = small::side_sign(&a, &b) {
            return s;
        }
    }
    let (a, b) = (p.exact_full(u), p.exact_full(w));
    exact::sign(&side_exact(&a, &b))
}

/// Exact sign of `x ⊙ y` for two vertices.
pub(crate) fn side_sign(p: &Polytope, u: usize, w: usize) -> Sign {
    let enc = [enclosure(p, u), enclosure(p, w)];
    if let Some(s) = filter::side_sign(&enc[0].0, &enc[0].1, &enc[1].0, &enc[1].1) {
        return s;
    }
    exact_side_sign(p, u, w)
}

/// Full-space approximate coordinates of a vertex and their error radii.
type Enclosure = ([f64; 6], [f64; 6]);

fn enclosure(p: &Polytope, v: usize) -> Enclosure {
    let b = p.balls(v);
    (b.map(|x| x.m), b.map(|x| x.r))
}

/// Exact sign of `(u⊙w)² − (u⊙u)(w⊙w)`.
fn disc_sign(p: &Polytope, u: usize, w: usize) -> Sign {
    let (a, b) = (p.balls(u), p.balls(w));
    let disc = {
        let bb = side_ball(&a, &b);
        bb.times(bb)
            .minus(side_ball(&a, &a).times(side_ball(&b, &b)))
    };
    if let Some(s) = disc.sign() {
        return s;
    }
    if let (Some(a), Some(b)) = (p.exact_full_small(u), p.exact_full_small(w)) {
        if let Some(s) = small::disc_sign(&a, &b) {
            return s;
        }
    }
    let (a, b) = (p.exact_full(u), p.exact_full(w));
    let bb = side_exact(&a, &b);
    exact::sign(&(&bb * &bb - side_exact(&a, &a) * side_exact(&b, &b)))
}

/// Exact sign of `r ⊙ L` for a vertex and the lineality line.
fn lineality_side_sign(p: &Polytope, u: usize) -> Sign {
    let a = p.balls(u);
    let l = p.lineality_balls().expect("lineality");
    if let Some(s) = side_ball(&a, &l).sign() {
        return s;
    }
    if let (Some(a), Some(l)) = (p.exact_full_small(u), p.lineality_exact_small()) {
        if let Some(s) = small::side_sign(&a, &l) {
            return s;
        }
    }
    let l = p.lineality_exact().expect("lineality");
    exact::sign(&side_exact(&p.exact_full(u), &l))
}

/// Working-scale unit approximations of a vertex's full coordinates.
fn unit(p: &Polytope, v: usize) -> [f64; 6] {
    let b = p.balls(v);
    let x: [f64; 6] = std::array::from_fn(|j| b[j].m);
    let n = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    x.map(|v| v / n)
}

/// The kind of a line from the set of edges it meets.
pub fn classify(scene: &Scene, tight: &[usize]) -> LineKind {
    if tight.len() != 4 {
        return LineKind::Degenerate;
    }
    let edges = scene.edges();
    // (polygon, first index, second index, count) for up to four polygons
    let mut groups = [(usize::MAX, 0usize, 0usize, 0usize); 4];
    let mut ng = 0;
    for &t in tight {
        let e = &edges[t];
        match groups[..ng].iter_mut().find(|g| g.0 == e.polygon) {
            Some(g) => {
                g.2 = e.index;
                g.3 += 1;
            }
            None => {
                groups[ng] = (e.polygon, e.index, 0, 1);
                ng += 1;
            }
        }
    }
    let (mut vertices, mut singles) = (0, 0);
    for &(poly, i, j, count) in &groups[..ng] {
        let k = scene.polygons()[poly].len();
        match count {
            1 => singles += 1,
            2 => {
                let (a, b) = (i.min(j), i.max(j));
                if b == a + 1 || (a == 0 && b == k - 1) {
                    vertices += 1;
                } else {
                    return LineKind::Degenerate;
                }
            }
            _ => return LineKind::Degenerate,
        }
    }
    match (vertices, singles) {
        (2, 0) => LineKind::VV,
        (1, 2) => LineKind::VEE,
        (0, 4) => LineKind::FourE,
        _ => LineKind::Degenerate,
    }
}

fn make_line(
    scene: &Scene,
    polytope: &Polytope,
    x: [f64; 6],
    tight: Vec<usize>,
    face: FaceRef,
) -> ExtremalLine {
    let pl = Plucker(polytope.to_scene(x)).normalized();
    ExtremalLine {
        kind: classify(scene, &tight),
        edges: tight,
        plucker: pl,
        through: through_points(scene, &pl),
        bounds_family: false,
        face,
    }
}

/// Where a line crosses the planes of the first and the last polygon.
pub fn through_points(scene: &Scene, pl: &Plucker) -> [[f64; 3]; 2] {
    let last = scene.polygon_count() - 1;
    let (o0, n0) = scene.plane(0);
    let (o1, n1) = scene.plane(last);
    let fallback = || pl.to_line().map(|(p, _)| p).unwrap_or([f64::NAN; 3]);
    [
        pl.cross_plane(o0, n0).unwrap_or_else(fallback),
        pl.cross_plane(o1, n1).unwrap_or_else(fallback),
    ]
}

/// The points `s u + t w` (s, t ≥ 0) of an edge on the quadric
/// `A s² + 2B st + C t² = 0`, for the number of interior roots `count`
/// decided exactly; returned as combination coefficients.
fn edge_roots(a: f64, b: f64, c: f64, count: usize) -> Vec<(f64, f64)> {
    // Roots ρ = s / t of A ρ² + 2B ρ + C = 0, positive ones wanted.
    let to_coeffs = |rho: f64| -> (f64, f64) {
        if !rho.is_finite() || rho <= 0.0 {
            // The exact analysis found a root; rounding put it at an end.
            if rho.is_finite() {
                (f64::MIN_POSITIVE, 1.0)
            } else {
                (1.0, f64::MIN_POSITIVE)
            }
        } else if rho <= 1.0 {
            (rho, 1.0)
        } else {
            (1.0, 1.0 / rho)
        }
    };
    if a == 0.0 {
        return vec![to_coeffs(-c / (2.0 * b))];
    }
    if c == 0.0 {
        return vec![to_coeffs(-2.0 * b / a)];
    }
    let disc = (b * b - a * c).max(0.0).sqrt();
    let q = -(b + b.signum() * disc);
    let r1 = q / a;
    let r2 = c / q;
    let mut roots: Vec<f64> = vec![r1, r2];
    if count == 1 {
        roots.sort_by(|x, y| y.total_cmp(x));
        roots.truncate(1);
        if disc == 0.0 || roots[0].is_nan() || roots[0] <= 0.0 {
            roots = vec![-b / a];
        }
    }
    roots.into_iter().map(to_coeffs).collect()
}

/// The extremal stabbing lines of an already built polytope.
pub fn extremal_lines(scene: &Scene, polytope: &Polytope) -> Vec<ExtremalLine> {
    let nv = polytope.vertices().len();
    let mut out = Vec::new();
    if nv == 0 {
        return out;
    }
    if polytope.lineality().is_some() {
        // Each vertex r of the pointed part spans, with L, a half-plane of the
        // cone meeting the quadric in exactly one point x = r − (r⊙r)/(2 r⊙L) L
        // (r⊙L ≠ 0 for every genuine line, which never meets L). So with a
        // lineality line there are no continuous families of extremal lines.
        let lb = polytope.lineality_balls().expect("lineality");
        let l: [f64; 6] = std::array::from_fn(|j| lb[j].m);
        for v in 0..nv {
            if lineality_side_sign(polytope, v) == Sign::Zero {
                continue; // no genuine line meets L (see the module docs)
            }
            let r = unit(polytope, v);
            let t = -(plucker::side(&r, &r)) / (2.0 * plucker::side(&r, &l));
            let x: [f64; 6] = std::array::from_fn(|j| r[j] + t * l[j]);
            let tight = polytope.vertices()[v].tight.clone();
            out.push(make_line(scene, polytope, x, tight, FaceRef::Vertex(v)));
        }
        return out;
    }
    let enc: Vec<Enclosure> = (0..nv).map(|v| enclosure(polytope, v)).collect();
    let qs: Vec<Sign> = (0..nv)
        .map(|v| side_sign_enc(polytope, &enc, v, v))
        .collect();
    let mut vertex_line = vec![usize::MAX; nv];
    for v in 0..nv {
        if qs[v] == Sign::Zero {
            vertex_line[v] = out.len();
            let r = unit(polytope, v);
            let tight = polytope.vertices()[v].tight.clone();
            out.push(make_line(scene, polytope, r, tight, FaceRef::Vertex(v)));
        }
    }
    for (ei, &(u, w)) in polytope.edges().iter().enumerate() {
        let (sa, sc) = (qs[u], qs[w]);
        let count = match (sa, sc) {
            (Sign::Zero, Sign::Zero) => {
                if side_sign_enc(polytope, &enc, u, w) == Sign::Zero {
                    // The whole edge is on the quadric: a continuous family of
                    // extremal lines, bounded by the two vertex lines.
                    for l in [vertex_line[u], vertex_line[w]] {
                        out[l].bounds_family = true;
                        out[l].kind = LineKind::Degenerate;
                    }
                }
                0
            }
            (Sign::Zero, s) | (s, Sign::Zero) => {
                let sb = side_sign_enc(polytope, &enc, u, w);
                usize::from(sb != Sign::Zero && sb != s)
            }
            (x, y) if x != y => 1,
            (s, _) => {
                let sb = side_sign_enc(polytope, &enc, u, w);
                if sb == Sign::Zero || sb == s {
                    0
                } else {
                    match disc_sign(polytope, u, w) {
                        Sign::Positive => 2,
                        Sign::Zero => 1,
                        Sign::Negative => 0,
                    }
                }
            }
        };
        if count == 0 {
            continue;
        }
        let (ru, rw) = (unit(polytope, u), unit(polytope, w));
        let a = if sa == Sign::Zero {
            0.0
        } else {
            plucker::side(&ru, &ru)
        };
        let b = plucker::side(&ru, &rw);
        let c = if sc == Sign::Zero {
            0.0
        } else {
            plucker::side(&rw, &rw)
        };
        let tight = intersect_usize(&polytope.vertices()[u].tight, &polytope.vertices()[w].tight);
        let mut roots = edge_roots(a, b, c, count);
        if roots.len() == 2 && (b.signum() > 0.0) == (sa == Sign::Positive) {
            // The first root is `(−B − sgn(b)√D)/A` (`A = u⊙u`, `b` the `f64`
            // value of `B`), the one nearer `u` exactly when `sgn(b) ≠ sgn(A)`:
            // list the root nearer `u` first (the swaths rely on it).
            roots.swap(0, 1);
        }
        for (s, t) in roots {
            let x: [f64; 6] = std::array::from_fn(|j| s * ru[j] + t * rw[j]);
            out.push(make_line(
                scene,
                polytope,
                x,
                tight.clone(),
                FaceRef::Edge(ei),
            ));
        }
    }
    out
}

fn intersect_usize(a: &[usize], b: &[usize]) -> Vec<usize> {
    a.iter()
        .copied()
        .filter(|x| b.binary_search(x).is_ok())
        .collect()
}

/// A line that stabs every polygon of the scene in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Witness {
    /// Its Plücker coordinates, oriented from the light.
    pub plucker: Plucker,
    /// Where it crosses the plane of the first polygon and of the last one.
    pub through: [[f64; 3]; 2],
    /// Whether the witness is strictly inside every polygon (checked exactly
    /// for the two points given); `false` when only grazing lines exist.
    pub strict: bool,
}

/// Why no line stabs the sequence.
#[derive(Debug, Clone, PartialEq)]
pub enum NoStab {
    /// The cone of the constraints is `{0}` (or only its lineality): after
    /// inserting the constraints `edges` (global edge ids), nothing was left.
    EmptyPolytope {
        /// The constraints that together admit no point.
        edges: Vec<usize>,
    },
    /// The polytope is not empty but misses the Plücker quadric: every vertex
    /// has `x ⊙ x` of sign `sign` and no edge reaches the other sign.
    MissesQuadric {
        /// +1 or −1.
        sign: i8,
        /// Vertices of the polytope.
        vertices: usize,
        /// Edges of the polytope.
        edges: usize,
    },
}

/// The answer to the stabbing query.
#[derive(Debug, Clone, PartialEq)]
pub enum StabAnswer {
    /// Some line stabs the sequence; here is one.
    Stabs(Witness),
    /// No line does, and why.
    None(NoStab),
}

/// Does any line stab the whole sequence? With a witness or the reason why not.
///
/// First tries the line through the centroids of the light and of the last
/// hole, checked exactly with `orient3d` side tests; only when that fails is the
/// polytope built. A witness returned with `strict: true` has been verified
/// exactly: the line through its two `through` points passes strictly inside
/// every polygon. When only grazing lines exist the witness is an extremal
/// stabbing line (its existence decided exactly, its coordinates rounded) and
/// `strict` is `false`.
pub fn stab_query(scene: &Scene) -> StabAnswer {
    let m = scene.polygon_count();
    let c0 = centroid(&scene.polygons()[0]);
    let c1 = centroid(&scene.polygons()[m - 1]);
    if let Some(strict) = exact_stabs(scene, c0, c1) {
        if strict {
            return StabAnswer::Stabs(witness(c0, c1, true));
        }
    }
    let polytope = Polytope::new(scene);
    if polytope.is_empty() {
        return StabAnswer::None(NoStab::EmptyPolytope {
            edges: polytope
                .emptied_by()
                .map(|e| e.to_vec())
                .unwrap_or_default(),
        });
    }
    let lines = extremal_lines(scene, &polytope);
    if lines.is_empty() {
        let sign = polytope
            .vertices()
            .first()
            .map(|_| {
                if side_sign(&polytope, 0, 0) == Sign::Negative {
                    -1
                } else {
                    1
                }
            })
            .unwrap_or(1);
        return StabAnswer::None(NoStab::MissesQuadric {
            sign,
            vertices: polytope.vertices().len(),
            edges: polytope.edges().len(),
        });
    }
    // Average the extremal lines' crossings of the first and last planes: a
    // line well inside when the feasible set has room.
    let k = lines.len() as f64;
    let mean = |i: usize| -> [f64; 3] {
        std::array::from_fn(|j| lines.iter().map(|l| l.through[i][j]).sum::<f64>() / k)
    };
    let (p, q) = (mean(0), mean(1));
    if exact_stabs(scene, p, q) == Some(true) {
        return StabAnswer::Stabs(witness(p, q, true));
    }
    for l in &lines {
        let p: [f64; 3] = std::array::from_fn(|j| 0.5 * (l.through[0][j] + mean(0)[j]));
        let q: [f64; 3] = std::array::from_fn(|j| 0.5 * (l.through[1][j] + mean(1)[j]));
        if exact_stabs(scene, p, q) == Some(true) {
            return StabAnswer::Stabs(witness(p, q, true));
        }
    }
    let l = &lines[0];
    let strict = exact_stabs(scene, l.through[0], l.through[1]) == Some(true);
    StabAnswer::Stabs(Witness {
        plucker: l.plucker,
        through: l.through,
        strict,
    })
}

fn witness(p: [f64; 3], q: [f64; 3], strict: bool) -> Witness {
    Witness {
        plucker: Plucker::from_points(p, q).normalized(),
        through: [p, q],
        strict,
    }
}

fn centroid(poly: &[[f64; 3]]) -> [f64; 3] {
    let k = poly.len() as f64;
    std::array::from_fn(|j| poly.iter().map(|v| v[j]).sum::<f64>() / k)
}

/// Exactly: does the directed line through `p` then `q` stab every polygon?
/// `Some(true)` strictly inside all, `Some(false)` touching some boundary,
/// `None` not at all. A line lying in every polygon plane satisfies every side
/// constraint with equality without stabbing anything; it is rejected.
pub fn exact_stabs(scene: &Scene, p: [f64; 3], q: [f64; 3]) -> Option<bool> {
    if p == q {
        return None;
    }
    let mut strict = true;
    let mut light_all_zero = true;
    for e in scene.edges() {
        match predicates::side_sign(p, q, e.from, e.to) {
            Sign::Negative => return None,
            Sign::Zero => strict = false,
            Sign::Positive => {
                if e.polygon == 0 {
                    light_all_zero = false;
                }
            }
        }
    }
    if light_all_zero {
        return None;
    }
    Some(strict)
}

/// Shorthand for [`stab_query`]: a witness line, or `None`.
pub fn stab(scene: &Scene) -> Option<Witness> {
    match stab_query(scene) {
        StabAnswer::Stabs(w) => Some(w),
        StabAnswer::None(_) => None,
    }
}
