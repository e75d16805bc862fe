//! The polytope `∩ h_k⁺` of stabbing lines in oriented projective 5-space.
//!
//! Each directed edge `e_k` gives the halfspace `{x : x ⊙ Π(e_k) ≥ 0}` of R⁶; their
//! intersection is a polyhedral cone `C` whose rays are the oriented projective
//! points of the paper's polytope. We build `C` exactly with the double
//! description method:
//!
//! 1. **Lineality.** The constraint rows have rank 6, or rank 5 exactly when all
//!    polygon planes contain one common line `L` (doorways in parallel walls: the
//!    line at infinity of the walls; two polygons: the line where their planes
//!    meet). Then `±Π(L)` satisfy every constraint with equality, `C = C' ⊕ ℝ·Π(L)`
//!    and we work with the pointed cone `C'` in the coordinate hyperplane that
//!    drops one coordinate where `Π(L)` is non-zero. `±Π(L)` lie on the quadric
//!    but do not stab the polygons (the separation assumption keeps the polygons
//!    off each other's planes), so they are never reported.
//! 2. **Double description.** Start from the simplicial cone of `d` independent
//!    constraints and insert the others one at a time, keeping the extreme rays
//!    with their exact tight sets and the edge graph. A ray is stored by a basis of
//!    `d − 1` tight constraints; its coordinates are the generalised cross product
//!    of their rows, approximated in `f64` with a derived error bound and computed
//!    with big integers only when a filter declines
//!    ([`crate::kernel::filter`], [`crate::kernel::exact`]). New edges on the
//!    inserted hyperplane are found with the combinatorial adjacency test (two rays
//!    are adjacent iff no third ray is tight on everything both are tight on), so
//!    degenerate vertices (tight on more than five constraints) are handled
//!    exactly.
//! 3. **Face lattice** ([`Polytope::face_lattice_full`], the reference), from
//!    the vertex–constraint incidences, top down: the facets of a face `H` are
//!    the maximal sets `H ∩ V(c)`; a candidate `G` is maximal exactly when every
//!    constraint tight on `G` but not on `H` produces `G` itself.
//!    [`Polytope::face_lattice`] gives the same lattice faster, building the
//!    vertices, edges and 2-faces bottom up from the edge graph.
//!
//! Dimensions are projective: vertices are 0-faces, the edges meeting the
//! quadric give the extremal stabbing lines, 2-faces give the swaths.

use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};
use smallvec::SmallVec;
use std::sync::{Arc, OnceLock};

use num_bigint::BigInt;
use num_traits::Zero;

use crate::kernel::exact;
use crate::kernel::filter::{self, Ball};
use crate::kernel::small;
use crate::kernel::Sign;
use crate::scene::Scene;
use crate::sorted::{intersect_with, is_subset};

/// One vertex (extreme ray) of the polytope.
#[derive(Debug, Clone)]
pub struct Vertex {
    /// Global ids of the constraints (edges) tight at this vertex, ascending.
    pub tight: Vec<usize>,
    /// Approximate Plücker coordinates in scene units (unit norm). With a
    /// lineality line, the representative with one coordinate fixed at 0.
    pub approx: [f64; 6],
}

/// One face of the face lattice.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Face {
    /// Its vertices (indices into [`Polytope::vertices`]), ascending.
    pub vertices: Vec<usize>,
    /// The constraints tight on the whole face, ascending.
    pub tight: Vec<usize>,
    /// Its facets: indices into the level one dimension lower.
    pub subfaces: Vec<usize>,
}

/// The face lattice: `faces[j]` are the faces of projective dimension `j`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FaceLattice {
    /// Faces by dimension, from vertices (`faces[0]`, in the order of
    /// [`Polytope::vertices`]) to the polytope itself (the last level).
    pub faces: Vec<Vec<Face>>,
}

impl FaceLattice {
    /// Number of faces of each dimension, from vertices up to facets (the
    /// polytope itself is not counted; empty for an empty or 0-dimensional
    /// polytope).
    pub fn f_vector(&self) -> Vec<usize> {
        let n = self.faces.len();
        self.faces[..n.saturating_sub(1)]
            .iter()
            .map(|l| l.len())
            .collect()
    }

    /// Projective dimension of the polytope (−1 when empty).
    pub fn dimension(&self) -> isize {
        self.faces.len() as isize - 1
    }

    /// `Σ (−1)^j f_j`, which Euler's relation says is `1 − (−1)^D` for a
    /// polytope of dimension `D`.
    pub fn euler_characteristic(&self) -> i64 {
        euler(&self.f_vector())
    }
}

/// `Σ (−1)^j f_j`.
fn euler(f: &[usize]) -> i64 {
    f.iter()
        .enumerate()
        .map(|(j, &f)| if j % 2 == 0 { f as i64 } else { -(f as i64) })
        .sum()
}

/// The face lattice of a polytope, built when first used: dereferences to
/// the [`FaceLattice`] of [`Polytope::face_lattice`] (the same faces in the
/// same order). [`crate::compute`] keeps one, so that the extremal swaths,
/// which need only the 1- and 2-faces, do not wait for the faces of
/// dimension three and more, nor pay for the whole lattice's layout.
#[derive(Clone)]
pub struct LazyFaceLattice {
    cell: OnceLock<FaceLattice>,
    plan: Option<Arc<crate::lattice::Plan>>,
}

impl LazyFaceLattice {
    /// The lattice (built now if not yet built).
    pub fn get(&self) -> &FaceLattice {
        self.cell.get_or_init(|| {
            self.plan
                .as_ref()
                .expect("a lattice without a plan is built at once")
                .build()
        })
    }

    /// [`FaceLattice::f_vector`] of the lattice; when it is not yet built,
    /// counted without building it (the faces of dimension three and more are
    /// found, the others are counted where they were found).
    pub fn f_vector(&self) -> Vec<usize> {
        match (self.cell.get(), &self.plan) {
            (None, Some(p)) => p.f_vector(),
            _ => self.get().f_vector(),
        }
    }

    /// [`FaceLattice::dimension`] of the lattice, without building it.
    pub fn dimension(&self) -> isize {
        match (self.cell.get(), &self.plan) {
            (None, Some(p)) => p.dim() as isize,
            _ => self.get().dimension(),
        }
    }

    /// [`FaceLattice::euler_characteristic`] of the lattice, from
    /// [`LazyFaceLattice::f_vector`].
    pub fn euler_characteristic(&self) -> i64 {
        euler(&self.f_vector())
    }

    /// The 1- and 2-faces, without building the rest when it is not built.
    pub(crate) fn faces2(&self) -> &dyn crate::lattice::Faces2 {
        match (self.cell.get(), &self.plan) {
            (Some(l), _) => l,
            (None, Some(p)) => &**p,
            (None, None) => self.get(),
        }
    }
}

impl std::ops::Deref for LazyFaceLattice {
    type Target = FaceLattice;
    fn deref(&self) -> &FaceLattice {
        self.get()
    }
}

impl std::fmt::Debug for LazyFaceLattice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self.get(), f)
    }
}

/// The constraint hyperplanes of a scene in the working coordinates.
#[derive(Debug)]
pub(crate) struct Space {
    /// Working dimension: 6, or 5 with a lineality line.
    pub d: usize,
    /// The coordinate dropped when `d = 5`.
    pub drop: Option<usize>,
    rows: Vec<[f64; 6]>,
    mags: Vec<[f64; 6]>,
    filter_ok: bool,
    /// The power of two the scene was scaled by for the filters.
    scale: f64,
    ends: Vec<([f64; 3], [f64; 3])>,
    exact_rows: OnceLock<Vec<[BigInt; 6]>>,
    /// The same exact rows in `i128` where they fit ([`small`]).
    small_rows: Vec<Option<[i128; 6]>>,
    /// Per constraint: the first id and the number of edges of its polygon
    /// when that polygon is strictly convex (no three vertices on a line), else
    /// `(0, 0)`; see [`Space::in_plane`].
    polygon: Vec<(u32, u32)>,
}

/// Exact coordinates of a ray (a positive multiple of the true ones): in
/// `i128` when the fixed-width fast path computed them, else big integers.
#[derive(Debug, Clone)]
pub(crate) enum Exact6 {
    Small([i128; 6]),
    Big([BigInt; 6]),
}

impl Exact6 {
    fn to_big(&self) -> [BigInt; 6] {
        match self {
            Exact6::Small(x) => x.map(BigInt::from),
            Exact6::Big(x) => x.clone(),
        }
    }

    fn neg(self) -> Exact6 {
        match self {
            Exact6::Small(x) if x.iter().all(|&v| v != i128::MIN) => Exact6::Small(x.map(|v| -v)),
            e => Exact6::Big(e.to_big().map(|v| -v)),
        }
    }

    fn is_zero(&self, j: usize) -> bool {
        match self {
            Exact6::Small(x) => x[j] == 0,
            Exact6::Big(x) => x[j].is_zero(),
        }
    }
}

impl Space {
    fn new(scene: &Scene) -> Space {
        let edges = scene.edges();
        let mut max = 0.0f64;
        for e in edges {
            for v in e.from.iter().chain(e.to.iter()) {
                max = max.max(v.abs());
            }
        }
        // Scale by a power of two so the largest coordinate is in [1, 2); exact
        // because validated coordinates lie in [2^-200, 2^200].
        let scale = if max > 0.0 {
            2f64.powi(-(max.log2().floor() as i32))
        } else {
            1.0
        };
        let mut filter_ok = true;
        let mut rows = Vec::with_capacity(edges.len());
        let mut mags = Vec::with_capacity(edges.len());
        let mut ends = Vec::with_capacity(edges.len());
        let mut small_rows = Vec::with_capacity(edges.len());
        for e in edges {
            let a = e.from.map(|v| v * scale);
            let b = e.to.map(|v| v * scale);
            for v in a.iter().chain(b.iter()) {
                if *v != 0.0 && v.abs() < 1e-60 {
                    filter_ok = false;
                }
            }
            let (r, m) = filter::row(a, b);
            small_rows.push(small::plucker_row(e.from, e.to));
            rows.push(r);
            mags.push(m);
            ends.push((e.from, e.to));
        }
        Space {
            d: 6,
            drop: None,
            rows,
            mags,
            filter_ok,
            scale,
            ends,
            exact_rows: OnceLock::new(),
            small_rows,
            polygon: strict_polygons(scene),
        }
    }

    /// Whether a ray tight on the constraints `tight` is certainly tight on
    /// `k` because it lies in the plane of `k`'s polygon: it is tight on three
    /// edges of that polygon whose lines are not concurrent. The rows of the
    /// lines of a plane span a 3-space, which three such rows span. Two
    /// adjacent edges and a third one qualify without computation: in a
    /// strictly convex polygon the third edge's line misses the corner of the
    /// other two. Otherwise the rank of three of the rows is computed exactly
    /// (far cheaper than the ray's exact coordinates).
    fn in_plane(&self, k: usize, tight: &[u32]) -> bool {
        let (first, count) = self.polygon[k];
        if count < 3 {
            return false;
        }
        let lo = tight.partition_point(|&c| c < first);
        let hi = tight.partition_point(|&c| c < first + count);
        let mine = &tight[lo..hi];
        if mine.len() < 3 {
            return false;
        }
        mine.windows(2).any(|w| w[1] == w[0] + 1)
            || (mine[0] == first && mine[mine.len() - 1] == first + count - 1)
            || self.three_independent([mine[0], mine[1], mine[2]])
    }

    /// Whether three rows are linearly independent: some 3 × 3 minor certainly
    /// non-zero by the filter (its error is below `K` times the permanent of
    /// magnitudes), else exactly.
    fn three_independent(&self, r: [u32; 3]) -> bool {
        if self.filter_ok {
            let [a, b, c] = r.map(|i| &self.rows[i as usize]);
            let [ma, mb, mc] = r.map(|i| &self.mags[i as usize]);
            let d = self.d;
            for i in 0..d {
                for j in i + 1..d {
                    for k in j + 1..d {
                        let det = a[i] * (b[j] * c[k] - b[k] * c[j])
                            - a[j] * (b[i] * c[k] - b[k] * c[i])
                            + a[k] * (b[i] * c[j] - b[j] * c[i]);
                        let per = ma[i] * (mb[j] * mc[k] + mb[k] * mc[j])
                            + ma[j] * (mb[i] * mc[k] + mb[k] * mc[i])
                            + ma[k] * (mb[i] * mc[j] + mb[j] * mc[i]);
                        if det.abs() > filter::K * per + filter::TINY {
                            return true;
                        }
                    }
                }
            }
        }
        self.independent(&r)
    }

    fn n(&self) -> usize {
        self.rows.len()
    }

    fn exact_rows(&self) -> &[[BigInt; 6]] {
        self.exact_rows.get_or_init(|| {
            self.ends
                .iter()
                .map(|(a, b)| {
                    let r = exact::plucker_row(*a, *b);
                    self.reduce_exact(r)
                })
                .collect()
        })
    }

    fn reduce_exact(&self, r: [BigInt; 6]) -> [BigInt; 6] {
        match self.drop {
            None => r,
            Some(j) => {
                let mut out: [BigInt; 6] = Default::default();
                let mut t = 0;
                for (i, v) in r.into_iter().enumerate() {
                    if i != j {
                        out[t] = v;
                        t += 1;
                    }
                }
                out
            }
        }
    }

    fn reduce(&mut self, j: usize) {
        self.drop = Some(j);
        self.d = 5;
        for r in self.rows.iter_mut().chain(self.mags.iter_mut()) {
            let mut out = [0.0; 6];
            let mut t = 0;
            for (i, v) in r.iter().enumerate() {
                if i != j {
                    out[t] = *v;
                    t += 1;
                }
            }
            *r = out;
        }
        for r in self.small_rows.iter_mut().flatten() {
            let mut out = [0; 6];
            let mut t = 0;
            for (i, v) in r.iter().enumerate() {
                if i != j {
                    out[t] = *v;
                    t += 1;
                }
            }
            *r = out;
        }
    }

    /// Plücker coordinates in scene units of a full-space vector computed from
    /// the scaled rows (moments are divided by the scale).
    pub fn to_scene(&self, x: [f64; 6]) -> [f64; 6] {
        let s = self.scale;
        [x[0] / s, x[1] / s, x[2], x[3] / s, x[4], x[5]]
    }

    /// Coordinates in R⁶ of a working-space vector.
    pub fn full<T: Clone + Default>(&self, x: &[T; 6]) -> [T; 6] {
        match self.drop {
            None => x.clone(),
            Some(j) => {
                let mut out: [T; 6] = Default::default();
                let mut t = 0;
                for (i, o) in out.iter_mut().enumerate() {
                    if i != j {
                        *o = x[t].clone();
                        t += 1;
                    }
                }
                out
            }
        }
    }

    /// A ray from `d − 1` basis constraints, oriented so that constraint `kref`
    /// is positive on it.
    fn make_ray(&self, basis: &[u32], kref: u32, tight: Tight) -> Ray {
        let d = self.d;
        let rows: SmallVec<[&[f64; 6]; 5]> =
            basis.iter().map(|&b| &self.rows[b as usize]).collect();
        let mags: SmallVec<[&[f64; 6]; 5]> =
            basis.iter().map(|&b| &self.mags[b as usize]).collect();
        let (c, p) = filter::cross(&rows, &mags, d);
        let mut b = [u32::MAX; 5];
        b[..basis.len()].copy_from_slice(basis);
        let k = kref as usize;
        let mut raw_exact = None;
        let s = if self.filter_ok {
            filter::sign_dot(&self.rows[k], &self.mags[k], &c, &p, d)
        } else {
            None
        };
        let s = s.unwrap_or_else(|| {
            let e = self.raw_exact(basis);
            let s = self.exact_sign(k, &e);
            raw_exact = Some(e);
            s
        });
        debug_assert!(
            s != Sign::Zero,
            "reference constraint vanishes on a new ray"
        );
        let negative = s == Sign::Negative;
        let ray = Ray {
            basis: b,
            negative,
            kref: u32::MAX,
            approx: if negative { c.map(|v| -v) } else { c },
            perm: p,
            tight,
            exact: OnceLock::new(),
        };
        if let Some(mut e) = raw_exact {
            if negative {
                e = e.neg();
            }
            let _ = ray.exact.set(Box::new(e));
        }
        ray
    }

    /// The ray on `h` between `rp` (where `h` is positive) and `rm` (negative),
    /// as the positive combination `(h·rp) rm − (h·rm) rp`, with a rigorous
    /// error radius carried over from both ends. `None` when the filter cannot
    /// certify the two signs or the radius grows too large; the caller then
    /// builds the ray from its basis.
    fn combine_ray(
        &self,
        h: usize,
        rp: &Ray,
        rm: &Ray,
        basis: &[u32],
        kref: u32,
        tight: Tight,
    ) -> Result<Ray, Tight> {
        if !self.filter_ok {
            return Err(tight);
        }
        let d = self.d;
        let (row, mag) = (&self.rows[h], &self.mags[h]);
        let ball = |r: &Ray| {
            let mut v = 0.0;
            let mut b = 0.0;
            for j in 0..d {
                v += row[j] * r.approx[j];
                b += mag[j] * r.perm[j];
            }
            (v, filter::K * b + filter::TINY)
        };
        let (a, ea) = ball(rp);
        let (b, eb) = ball(rm);
        let certain = a > ea && -b > eb;
        if !certain {
            return Err(tight);
        }
        let b = -b;
        const U: f64 = 1.0 / 9007199254740992.0;
        let mut w = [0.0f64; 6];
        let mut rho = [0.0f64; 6];
        let mut big = 0.0f64;
        for j in 0..d {
            let (xm, xp) = (rm.approx[j], rp.approx[j]);
            let (qm, qp) = (filter::K * rm.perm[j], filter::K * rp.perm[j]);
            w[j] = a * xm + b * xp;
            rho[j] = (a * qm
                + ea * (xm.abs() + qm)
                + b * qp
                + eb * (xp.abs() + qp)
                + 2.0 * U * (a * xm.abs() + b * xp.abs()))
                * (1.0 + 4.0 * U)
                + filter::TINY;
            big = big.max(w[j].abs());
        }
        let rmax = rho.iter().fold(0.0f64, |m, &v| m.max(v));
        // (written so that NaN also fails)
        let fine = big > 0.0 && big.is_finite() && rmax < big * 1e-6;
        if !fine {
            return Err(tight);
        }
        // Rescale by a power of two (exact) so coordinates stay near 1.
        let s = 2f64.powi(-(big.log2().floor() as i32));
        let mut perm = [0.0f64; 6];
        for j in 0..d {
            w[j] *= s;
            let r = rho[j] * s;
            // The sign test bound K·Σ M_h,j perm_j must cover
            // Σ M_h,j [ρ_j (1 + u) + (u + γ₆) |w̃_j|].
            perm[j] = (r * (1.0 + 2.0 * U) + 8.0 * U * w[j].abs()) / filter::K * (1.0 + 4.0 * U);
        }
        let mut bs = [u32::MAX; 5];
        bs[..basis.len()].copy_from_slice(basis);
        Ok(Ray {
            basis: bs,
            negative: false,
            kref,
            approx: w,
            perm,
            tight,
            exact: OnceLock::new(),
        })
    }

    /// The exact cross product of a basis (unoriented): in `i128` when the
    /// rows and every minor fit, else with big integers.
    fn raw_exact(&self, basis: &[u32]) -> Exact6 {
        let small: Option<Vec<&[i128; 6]>> = basis
            .iter()
            .map(|&i| self.small_rows[i as usize].as_ref())
            .collect();
        if let Some(c) = small.and_then(|r| small::cross(&r, self.d)) {
            return Exact6::Small(c);
        }
        let rows = self.exact_rows();
        let b: Vec<&[BigInt; 6]> = basis.iter().map(|&i| &rows[i as usize]).collect();
        Exact6::Big(exact::cross(&b, self.d))
    }

    /// Exact sign of constraint `k` at exact coordinates `e`.
    fn exact_sign(&self, k: usize, e: &Exact6) -> Sign {
        if let (Exact6::Small(c), Some(r)) = (e, &self.small_rows[k]) {
            if let Some(s) = small::dot_sign(r, c, self.d) {
                return s;
            }
        }
        let row = &self.exact_rows()[k];
        match e {
            Exact6::Big(c) => exact::sign(&exact::dot(row, c, self.d)),
            small => exact::sign(&exact::dot(row, &small.to_big(), self.d)),
        }
    }

    /// The exact coordinates of a ray (a positive multiple of the true ones).
    fn exact_cross<'a>(&self, ray: &'a Ray) -> &'a Exact6 {
        ray.exact.get_or_init(|| {
            let c = self.raw_exact(&ray.basis[..self.d - 1]);
            let negative = if ray.kref == u32::MAX {
                ray.negative
            } else {
                self.exact_sign(ray.kref as usize, &c) == Sign::Negative
            };
            Box::new(if negative { c.neg() } else { c })
        })
    }

    fn filter_sign(&self, k: usize, ray: &Ray) -> Option<Sign> {
        if !self.filter_ok {
            return None;
        }
        filter::sign_dot(&self.rows[k], &self.mags[k], &ray.approx, &ray.perm, self.d)
    }

    /// Exact sign of constraint `k` at `ray`.
    fn sign(&self, k: usize, ray: &Ray) -> Sign {
        if let Some(s) = self.filter_sign(k, ray) {
            return s;
        }
        if self.in_plane(k, &ray.tight) {
            return Sign::Zero;
        }
        self.exact_sign(k, self.exact_cross(ray))
    }

    /// The rank of `rows` in `i128`, when everything fits.
    fn small_rank(&self, rows: &[u32]) -> Option<usize> {
        let r: Option<Vec<&[i128; 6]>> = rows
            .iter()
            .map(|&i| self.small_rows[i as usize].as_ref())
            .collect();
        small::rank(&r?, self.d)
    }

    /// The rank of `rows`, exactly.
    fn rank(&self, rows: &[u32]) -> usize {
        if let Some(r) = self.small_rank(rows) {
            return r;
        }
        let ex = self.exact_rows();
        let r: Vec<&[BigInt; 6]> = rows.iter().map(|&i| &ex[i as usize]).collect();
        exact::rank(&r, self.d)
    }

    /// Whether `rows` (fewer than `d`) are linearly independent, exactly.
    fn independent(&self, rows: &[u32]) -> bool {
        if let Some(r) = self.small_rank(rows) {
            return r == rows.len();
        }
        let ex = self.exact_rows();
        let r: Vec<&[BigInt; 6]> = rows.iter().map(|&i| &ex[i as usize]).collect();
        exact::rank(&r, self.d) == rows.len()
    }
}

/// Per edge, `(first edge id, edge count)` of its polygon when no three
/// consecutive vertices of the polygon are collinear (decided exactly; for a
/// convex polygon that means no three vertices at all), else `(0, 0)`.
fn strict_polygons(scene: &Scene) -> Vec<(u32, u32)> {
    let mut out = vec![(0, 0); scene.edge_count()];
    for (p, v) in scene.polygons().iter().enumerate() {
        let k = v.len();
        let collinear = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
            let pr = |x: [f64; 3], i: usize, j: usize| [x[i], x[j]];
            [(0, 1), (1, 2), (2, 0)].iter().all(|&(i, j)| {
                crate::kernel::predicates::orient2d(pr(a, i, j), pr(b, i, j), pr(c, i, j))
                    == Sign::Zero
            })
        };
        let strict = (0..k).all(|i| !collinear(v[i], v[(i + 1) % k], v[(i + 2) % k]));
        if strict {
            let r = scene.polygon_edges(p);
            for e in r.clone() {
                out[e] = (r.start as u32, k as u32);
            }
        }
    }
    out
}

/// A sorted set of constraint indices.
pub(crate) type Tight = SmallVec<[u32; 7]>;

/// A ray of the working cone.
#[derive(Debug, Clone)]
pub(crate) struct Ray {
    basis: [u32; 5],
    /// Whether the ray is the negated cross product of its basis.
    negative: bool,
    /// When not `u32::MAX`: the orientation is not yet known relative to the
    /// basis (the ray was built as a positive combination of two rays); it is
    /// the one on which constraint `kref` is positive.
    kref: u32,
    /// Approximate coordinates (working space), correctly oriented.
    pub approx: [f64; 6],
    /// Permanents of magnitudes: `|approx − exact| ≤ K · perm` coordinatewise.
    pub perm: [f64; 6],
    /// Tight constraints, ascending.
    pub tight: Tight,
    exact: OnceLock<Box<Exact6>>,
}

/// The polyhedral cone of Plücker points on or above every edge hyperplane.
#[derive(Debug, Clone)]
pub struct Polytope {
    space: Arc<Space>,
    rays: Vec<Ray>,
    vertices: Vec<Vertex>,
    edges: Vec<(usize, usize)>,
    lineality: Option<Ray>,
    emptied_by: Option<Vec<usize>>,
}

fn intersect(a: &[u32], b: &[u32]) -> Tight {
    let mut out = Tight::new();
    intersect_with(a, b, |x| out.push(x));
    out
}

fn insert_sorted(v: &mut Tight, x: u32) {
    if let Err(p) = v.binary_search(&x) {
        v.insert(p, x);
    }
}

/// Calls `f` on every `t`-subset of `items` (ascending).
/// (`t ≤ 6`: the index and subset buffers live on the stack.)
fn for_subsets(items: &[u32], t: usize, f: &mut impl FnMut(&[u32])) {
    assert!(t <= 6, "subsets of at most six constraints");
    let mut idx = [0usize; 6];
    for (j, x) in idx.iter_mut().enumerate() {
        *x = j;
    }
    let idx = &mut idx[..t];
    let n = items.len();
    if t > n {
        return;
    }
    let mut buf = [0u32; 6];
    let buf = &mut buf[..t];
    loop {
        for (b, &i) in buf.iter_mut().zip(idx.iter()) {
            *b = items[i];
        }
        f(buf);
        // next combination
        let mut i = t;
        loop {
            if i == 0 {
                return;
            }
            i -= 1;
            if idx[i] != i + n - t {
                break;
            }
            if i == 0 {
                return;
            }
        }
        if idx[i] == i + n - t {
            return;
        }
        idx[i] += 1;
        for j in i + 1..t {
            idx[j] = idx[j - 1] + 1;
        }
    }
}

impl Polytope {
    /// Builds the polytope of a scene.
    pub fn new(scene: &Scene) -> Polytope {
        let mut space = Space::new(scene);
        let n = space.n();
        // --- choose an initial basis and detect lineality -----------------
        let order = greedy_order(&space.rows);
        let first5: Vec<u32> = order[..5.min(order.len())]
            .iter()
            .map(|&i| i as u32)
            .collect();
        let first5 = if first5.len() == 5 && cross_nonzero(&space, &first5) {
            first5
        } else {
            exact_greedy(&space, 5)
        };
        assert!(
            first5.len() == 5,
            "constraint rank below 5: impossible for a validated scene"
        );
        // L = cross(first5) as a "ray" in R⁶; any constraint non-zero on it
        // completes a basis.
        let l_ray = {
            let rows: Vec<&[f64; 6]> = first5.iter().map(|&b| &space.rows[b as usize]).collect();
            let mags: Vec<&[f64; 6]> = first5.iter().map(|&b| &space.mags[b as usize]).collect();
            let (c, p) = filter::cross(&rows, &mags, 6);
            let mut b = [u32::MAX; 5];
            b.copy_from_slice(&first5);
            Ray {
                basis: b,
                negative: false,
                kref: u32::MAX,
                approx: c,
                perm: p,
                tight: Tight::new(),
                exact: OnceLock::new(),
            }
        };
        let sixth = order[5..]
            .iter()
            .copied()
            .chain(0..n)
            .find(|&k| !first5.contains(&(k as u32)) && space.sign(k, &l_ray) != Sign::Zero);
        let mut lineality = None;
        let basis: Vec<u32> = match sixth {
            Some(k) => {
                let mut b = first5.clone();
                b.push(k as u32);
                b
            }
            None => {
                // Rank 5: every constraint vanishes on L.
                let ex = space.exact_cross(&l_ray).clone();
                let j = (0..6)
                    .filter(|&j| !ex.is_zero(j))
                    .max_by(|&a, &b| l_ray.approx[a].abs().total_cmp(&l_ray.approx[b].abs()))
                    .expect("lineality vector is non-zero");
                let mut lr = l_ray.clone();
                let norm = lr.approx.iter().map(|v| v * v).sum::<f64>().sqrt();
                lr.approx = lr.approx.map(|v| v / norm);
                lr.perm = lr.perm.map(|v| v / norm);
                lineality = Some(lr);
                // The exact rows must be reduced too: reset the cache.
                space.reduce(j);
                space.exact_rows = OnceLock::new();
                first5.clone()
            }
        };
        let d = space.d;
        let space = Arc::new(space);
        let mut inserted = vec![false; n];
        for &b in &basis {
            inserted[b as usize] = true;
        }
        // Initial simplicial cone: ray i tight on basis \ {i}, positive on i.
        let rays: Vec<Ray> = (0..d)
            .map(|i| {
                let others: Vec<u32> = basis
                    .iter()
                    .enumerate()
                    .filter(|&(t, _)| t != i)
                    .map(|(_, &b)| b)
                    .collect();
                let mut tight: Tight = others.iter().copied().collect();
                tight.sort_unstable();
                space.make_ray(&others, basis[i], tight)
            })
            .collect();
        let mut dd = Dd::new(&space, rays, &basis);
        let mut emptied_by = None;
        let mut done: Vec<usize> = basis.iter().map(|&b| b as usize).collect();
        for h in insertion_order(n) {
            let ins = &mut inserted[h];
            if *ins {
                continue;
            }
            *ins = true;
            done.push(h);
            if !dd.insert(h as u32) {
                done.sort_unstable();
                emptied_by = Some(done.clone());
                break;
            }
        }
        let (rays, edges) = if emptied_by.is_some() {
            (Vec::new(), Vec::new())
        } else {
            dd.finish()
        };
        let vertices = rays
            .iter()
            .map(|r| {
                let full = space.to_scene(space.full(&r.approx));
                let norm = full.iter().map(|v| v * v).sum::<f64>().sqrt();
                Vertex {
                    tight: r.tight.iter().map(|&t| t as usize).collect::<Vec<usize>>(),
                    approx: full.map(|v| v / norm),
                }
            })
            .collect();
        Polytope {
            space,
            rays,
            vertices,
            edges,
            lineality,
            emptied_by,
        }
    }

    /// Its vertices (extreme rays).
    pub fn vertices(&self) -> &[Vertex] {
        &self.vertices
    }

    /// Its edges (1-faces) as pairs of vertex indices, ascending.
    pub fn edges(&self) -> &[(usize, usize)] {
        &self.edges
    }

    /// Whether the cone has no point besides its lineality: no line satisfies
    /// every constraint.
    pub fn is_empty(&self) -> bool {
        self.rays.is_empty()
    }

    /// When empty: the constraints (global edge ids) whose halfspaces already
    /// had no common point when the cone became empty.
    pub fn emptied_by(&self) -> Option<&[usize]> {
        self.emptied_by.as_deref()
    }

    /// The common line of all polygon planes, when there is one, as approximate
    /// unit Plücker coordinates. Then the cone is `C' ⊕ ℝ·Π(L)` and the vertices,
    /// edges and face lattice are those of the pointed part `C'`.
    pub fn lineality(&self) -> Option<[f64; 6]> {
        self.lineality.as_ref().map(|l| {
            let x = self.space.to_scene(l.approx);
            let n = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            x.map(|v| v / n)
        })
    }

    /// Number of constraints (edges of the scene).
    pub fn constraint_count(&self) -> usize {
        self.space.n()
    }

    /// Converts working-scale full coordinates to scene Plücker coordinates.
    pub(crate) fn to_scene(&self, x: [f64; 6]) -> [f64; 6] {
        self.space.to_scene(x)
    }

    /// Ball enclosures of the full R⁶ coordinates of vertex `v`.
    pub(crate) fn balls(&self, v: usize) -> [Ball; 6] {
        ray_balls(&self.space, &self.rays[v])
    }

    /// Exact full R⁶ coordinates of vertex `v` (a positive multiple).
    pub(crate) fn exact_full(&self, v: usize) -> [BigInt; 6] {
        self.space
            .full(&self.space.exact_cross(&self.rays[v]).to_big())
    }

    /// Exact full R⁶ coordinates of vertex `v` (a positive multiple) in
    /// `i128`, when the fixed-width fast path computed them.
    pub(crate) fn exact_full_small(&self, v: usize) -> Option<[i128; 6]> {
        match self.space.exact_cross(&self.rays[v]) {
            Exact6::Small(x) => Some(self.space.full(x)),
            Exact6::Big(_) => None,
        }
    }

    pub(crate) fn lineality_balls(&self) -> Option<[Ball; 6]> {
        self.lineality.as_ref().map(|l| {
            let a = l.approx;
            let p = l.perm;
            // (computed in R⁶ before the reduction)
            std::array::from_fn(|j| Ball {
                m: a[j],
                r: filter::K * p[j] + filter::TINY,
            })
        })
    }

    /// The lineality vector's exact coordinates in `i128`, when the
    /// fixed-width fast path computed them.
    pub(crate) fn lineality_exact_small(&self) -> Option<[i128; 6]> {
        match &**self.lineality.as_ref()?.exact.get()? {
            Exact6::Small(x) => Some(*x),
            Exact6::Big(_) => None,
        }
    }

    pub(crate) fn lineality_exact(&self) -> Option<[BigInt; 6]> {
        self.lineality.as_ref().map(|l| {
            // The lineality vector was computed before the reduction, in R⁶.
            l.exact
                .get()
                .expect("lineality computed exactly during construction")
                .to_big()
        })
    }

    /// Its face lattice, from the vertex–constraint incidences and the edge
    /// graph: vertices, edges and 2-faces bottom up, the few higher faces top
    /// down (see the `lattice` module's docs in the source). Equal to
    /// [`Polytope::face_lattice_full`], only faster.
    pub fn face_lattice(&self) -> FaceLattice {
        match self.lattice_plan() {
            Ok(plan) => plan.build(),
            Err(lattice) => lattice,
        }
    }

    /// The face lattice, built when first used (see [`LazyFaceLattice`]).
    pub fn lazy_face_lattice(&self) -> LazyFaceLattice {
        match self.lattice_plan() {
            Ok(plan) => LazyFaceLattice {
                cell: OnceLock::new(),
                plan: Some(Arc::new(plan)),
            },
            Err(lattice) => LazyFaceLattice {
                cell: OnceLock::from(lattice),
                plan: None,
            },
        }
    }

    /// The bottom-up plan of the lattice (dimension three or more), or the
    /// whole lattice of a smaller polytope.
    fn lattice_plan(&self) -> Result<crate::lattice::Plan, FaceLattice> {
        if self.vertices.is_empty() {
            return Err(FaceLattice::default());
        }
        let all: Vec<usize> = (0..self.vertices.len()).collect();
        let top_tight = closure(&self.vertices, &all);
        let rank = if top_tight.is_empty() {
            0
        } else {
            let rows: Vec<u32> = top_tight.iter().map(|&c| c as u32).collect();
            self.space.rank(&rows)
        };
        let dim = self.space.d - 1 - rank;
        if dim < 3 {
            return Err(face_lattice(&self.vertices));
        }
        Ok(crate::lattice::Plan::new(
            &self.vertices,
            &self.edges,
            self.space.n(),
            dim,
            top_tight,
        ))
    }

    /// The face lattice computed top down through every level from the
    /// vertex–constraint incidences alone: the facets of a face `H` are the
    /// maximal sets `H ∩ V(c)`. The reference for [`Polytope::face_lattice`].
    pub fn face_lattice_full(&self) -> FaceLattice {
        face_lattice(&self.vertices)
    }
}

fn ray_balls(space: &Space, r: &Ray) -> [Ball; 6] {
    let a = space.full(&r.approx);
    let p = space.full(&r.perm);
    std::array::from_fn(|j| Ball {
        m: a[j],
        r: filter::K * p[j] + filter::TINY,
    })
}

/// The order in which constraints are inserted: a fixed pseudo-random
/// permutation (deterministic). Random insertion keeps the intermediate
/// polytopes small (Clarkson–Shor); in input order, the edges of one polygon
/// arrive together and the rays lying in its plane — tight on all of its edges,
/// so with huge tight sets — stay alive for long.
fn insertion_order(n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    // Fisher–Yates with a fixed splitmix64 stream.
    for i in (1..n).rev() {
        let x = mix64(i as u64 ^ 0x5EED);
        order.swap(i, (x % (i as u64 + 1)) as usize);
    }
    order
}

/// Order the rows by a Gram–Schmidt pass that picks the largest residual first
/// (a numerical guess of an independent set; verified exactly afterwards).
fn greedy_order(rows: &[[f64; 6]]) -> Vec<usize> {
    let n = rows.len();
    let mut res: Vec<[f64; 6]> = rows
        .iter()
        .map(|r| {
            let nr = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            if nr > 0.0 {
                r.map(|v| v / nr)
            } else {
                *r
            }
        })
        .collect();
    let mut used = vec![false; n];
    let mut order = Vec::with_capacity(n);
    for _ in 0..6.min(n) {
        let best = (0..n)
            .filter(|&i| !used[i])
            .max_by(|&a, &b| {
                let na: f64 = res[a].iter().map(|v| v * v).sum();
                let nb: f64 = res[b].iter().map(|v| v * v).sum();
                na.total_cmp(&nb)
            })
            .unwrap();
        used[best] = true;
        order.push(best);
        let q = res[best];
        let nq = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if nq == 0.0 {
            continue;
        }
        let q = q.map(|v| v / nq);
        for (i, r) in res.iter_mut().enumerate() {
            if used[i] {
                continue;
            }
            let dq: f64 = r.iter().zip(&q).map(|(a, b)| a * b).sum();
            for j in 0..6 {
                r[j] -= dq * q[j];
            }
        }
    }
    for (i, u) in used.iter().enumerate() {
        if !u {
            order.push(i);
        }
    }
    order
}

/// Whether `d − 1` rows are independent (their cross product is non-zero),
/// exactly.
fn cross_nonzero(space: &Space, rows_: &[u32]) -> bool {
    let d = rows_.len() + 1;
    let rows: Vec<&[f64; 6]> = rows_.iter().map(|&b| &space.rows[b as usize]).collect();
    let mags: Vec<&[f64; 6]> = rows_.iter().map(|&b| &space.mags[b as usize]).collect();
    let (c, p) = filter::cross(&rows, &mags, d);
    if space.filter_ok && (0..d).any(|j| c[j].abs() > filter::K * p[j] + filter::TINY) {
        return true;
    }
    space.independent(rows_)
}

/// Exact greedy choice of up to `want` independent rows.
fn exact_greedy(space: &Space, want: usize) -> Vec<u32> {
    let mut chosen: Vec<u32> = Vec::new();
    for k in 0..space.n() as u32 {
        chosen.push(k);
        if !space.independent(&chosen) {
            chosen.pop();
        }
        if chosen.len() == want {
            break;
        }
    }
    chosen
}

/// The incremental double-description engine.
///
/// Rays live in a slab (dead slots are reused) with adjacency lists, so an
/// insertion costs in proportion to the part of the polytope it changes: a
/// simplex-style walk on the graph finds a ray minimising the new constraint
/// relative to a positive functional `w` (the sum of the initial basis rows);
/// if that minimum is negative or zero, a breadth-first search from it visits
/// exactly the rays on or beyond the new hyperplane (they induce a connected
/// subgraph) and their neighbours. Where the walk cannot certify that the
/// minimum is positive (ties, rounding), every ray is scanned instead. All
/// signs that decide anything are exact; the walk only chooses where to look.
struct Dd<'s> {
    space: &'s Space,
    rays: Vec<Ray>,
    alive: Vec<bool>,
    adj: Vec<SmallVec<[u32; 8]>>,
    free: Vec<u32>,
    n_alive: usize,
    /// Approximate `w · ray` per ray, for the walk.
    wval: Vec<f64>,
    w: [f64; 6],
    wm: [f64; 6],
    last: u32,
    /// Exact signs of the constraint being inserted, by ray (valid where
    /// `stamp == epoch`).
    sign: Vec<Sign>,
    stamp: Vec<u32>,
    /// Breadth-first search marks (by epoch).
    visit: Vec<u32>,
    epoch: u32,
    /// Scratch space reused by every insertion (no allocation per insert).
    scratch: Scratch,
}

/// Buffers of [`Dd::insert`], kept between insertions.
#[derive(Default)]
struct Scratch {
    neg: Vec<u32>,
    zero: Vec<u32>,
    queue: Vec<u32>,
    created: Vec<(Ray, u32, u32)>,
    on_h: Vec<u32>,
    rest: Vec<u32>,
    /// Rays removed by the current insertion (by epoch).
    removed: Vec<u32>,
    seen: HashSet<(u32, u32)>,
}

impl<'s> Dd<'s> {
    fn new(space: &'s Space, rays: Vec<Ray>, basis: &[u32]) -> Dd<'s> {
        let d = space.d;
        let mut w = [0.0; 6];
        let mut wm = [0.0; 6];
        for &b in basis {
            for j in 0..d {
                w[j] += space.rows[b as usize][j];
                wm[j] += space.mags[b as usize][j];
            }
        }
        // |w̃ − w| ≤ u·(d + 1)·Σ M_b: widen the magnitudes accordingly.
        for v in wm.iter_mut() {
            *v *= (d + 2) as f64;
        }
        let n = rays.len();
        let adj = (0..n as u32)
            .map(|i| (0..n as u32).filter(|&j| j != i).collect())
            .collect();
        let mut dd = Dd {
            space,
            rays: Vec::new(),
            alive: Vec::new(),
            adj,
            free: Vec::new(),
            n_alive: n,
            wval: Vec::new(),
            w,
            wm,
            last: 0,
            sign: vec![Sign::Zero; n],
            stamp: vec![0; n],
            visit: vec![0; n],
            epoch: 0,
            scratch: Scratch::default(),
        };
        for r in rays {
            dd.wval.push(dot6(&dd.w, &r.approx));
            dd.rays.push(r);
            dd.alive.push(true);
        }
        dd
    }

    fn sign_of(&mut self, h: usize, x: u32) -> Sign {
        let i = x as usize;
        if self.stamp[i] != self.epoch {
            self.stamp[i] = self.epoch;
            self.sign[i] = self.space.sign(h, &self.rays[i]);
        }
        self.sign[i]
    }

    fn ratio(&self, h: usize, x: u32) -> f64 {
        let r = &self.rays[x as usize];
        dot6(&self.space.rows[h], &r.approx) / self.wval[x as usize].max(f64::MIN_POSITIVE)
    }

    /// Ball enclosure of `row · ray` from the filter's error bound.
    fn ball(&self, row: &[f64; 6], mag: &[f64; 6], x: u32) -> Ball {
        let r = &self.rays[x as usize];
        let d = self.space.d;
        let mut v = 0.0;
        let mut b = 0.0;
        for j in 0..d {
            v += row[j] * r.approx[j];
            b += mag[j] * r.perm[j];
        }
        Ball {
            m: v,
            r: filter::K * b + filter::TINY,
        }
    }

    /// Whether `x` certainly minimises `h` over the polytope (relative to
    /// `w`): no neighbour is better, checked with rigorous error bounds.
    fn certainly_optimal(&self, h: usize, x: u32) -> bool {
        if !self.space.filter_ok {
            return false;
        }
        let (hr, hm) = (&self.space.rows[h], &self.space.mags[h]);
        let hx = self.ball(hr, hm, x);
        let wx = self.ball(&self.w, &self.wm, x);
        self.adj[x as usize].iter().all(|&y| {
            let hy = self.ball(hr, hm, y);
            let wy = self.ball(&self.w, &self.wm, y);
            // h(y)/w(y) ≥ h(x)/w(x)  ⟺  h(y) w(x) − h(x) w(y) ≥ 0
            hy.times(wx).minus(hx.times(wy)).sign() == Some(Sign::Positive)
        })
    }

    /// Inserts constraint `h`; returns `false` when the cone becomes `{0}`.
    fn insert(&mut self, h: u32) -> bool {
        let mut scratch = std::mem::take(&mut self.scratch);
        let ok = self.insert_with(h, &mut scratch);
        self.scratch = scratch;
        ok
    }

    fn insert_with(&mut self, h: u32, sc: &mut Scratch) -> bool {
        let hu = h as usize;
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.iter_mut().for_each(|s| *s = u32::MAX);
            self.visit.iter_mut().for_each(|s| *s = u32::MAX);
            sc.removed.iter_mut().for_each(|s| *s = u32::MAX);
            self.epoch = 1;
        }
        // Walk to a minimiser of h / w.
        let mut cur = if self.alive.get(self.last as usize) == Some(&true) {
            self.last
        } else {
            self.alive.iter().position(|&a| a).unwrap() as u32
        };
        let mut cur_val = self.ratio(hu, cur);
        loop {
            let mut best = cur;
            let mut best_val = cur_val;
            for &y in &self.adj[cur as usize] {
                let v = self.ratio(hu, y);
                if v < best_val {
                    best = y;
                    best_val = v;
                }
            }
            if best == cur {
                break;
            }
            cur = best;
            cur_val = best_val;
        }
        // Collect the rays on or beyond h.
        let neg = &mut sc.neg;
        let zero = &mut sc.zero;
        neg.clear();
        zero.clear();
        if self.sign_of(hu, cur) == Sign::Positive {
            if self.certainly_optimal(hu, cur) {
                return true; // every ray is strictly inside: h is redundant
            }
            for x in 0..self.rays.len() as u32 {
                if self.alive[x as usize] {
                    match self.sign_of(hu, x) {
                        Sign::Negative => neg.push(x),
                        Sign::Zero => zero.push(x),
                        Sign::Positive => {}
                    }
                }
            }
        } else {
            let queue = &mut sc.queue;
            queue.clear();
            queue.push(cur);
            self.visit.resize(self.rays.len(), 0);
            self.visit[cur as usize] = self.epoch;
            while let Some(x) = queue.pop() {
                match self.sign_of(hu, x) {
                    Sign::Negative => neg.push(x),
                    Sign::Zero => zero.push(x),
                    Sign::Positive => continue,
                }
                for k in 0..self.adj[x as usize].len() {
                    let y = self.adj[x as usize][k];
                    if self.visit[y as usize] != self.epoch {
                        self.visit[y as usize] = self.epoch;
                        queue.push(y);
                    }
                }
            }
        }
        if neg.is_empty() {
            for &z in zero.iter() {
                insert_sorted(&mut self.rays[z as usize].tight, h);
            }
            return true;
        }
        if neg.len() == self.n_alive {
            return false;
        }
        // New rays on the cut edges (negative x, positive y).
        let d = self.space.d;
        let created = &mut sc.created; // (ray, positive end, negative end)
        created.clear();
        for &x in neg.iter() {
            for k in 0..self.adj[x as usize].len() {
                let y = self.adj[x as usize][k];
                if self.sign_of(hu, y) != Sign::Positive {
                    continue;
                }
                let (rp, rm) = (&self.rays[y as usize], &self.rays[x as usize]);
                let common = intersect(&rp.tight, &rm.tight);
                let basis = choose_basis(self.space, &common, h, d);
                let kref = *rp
                    .tight
                    .iter()
                    .find(|t| rm.tight.binary_search(t).is_err())
                    .expect("distinct extreme rays have incomparable tight sets");
                let mut tight = common;
                insert_sorted(&mut tight, h);
                let ray = match self.space.combine_ray(hu, rp, rm, &basis, kref, tight) {
                    Ok(r) => r,
                    Err(tight) => self.space.make_ray(&basis, kref, tight),
                };
                created.push((ray, y, x));
            }
        }
        // Remove the negative rays.
        let removed = &mut sc.removed;
        removed.resize(self.rays.len(), 0);
        for &x in neg.iter() {
            removed[x as usize] = self.epoch;
        }
        let epoch = self.epoch;
        for &z in zero.iter() {
            self.adj[z as usize].retain(|y| removed[*y as usize] != epoch);
            insert_sorted(&mut self.rays[z as usize].tight, h);
        }
        // Place the new rays and link them to their positive ends (slots
        // freed by this insertion are reused only by later ones).
        let on_h = &mut sc.on_h;
        on_h.clear();
        on_h.extend_from_slice(zero);
        for (ray, y, x) in created.drain(..) {
            let wv = dot6(&self.w, &ray.approx);
            let id = match self.free.pop() {
                Some(id) => {
                    self.rays[id as usize] = ray;
                    self.alive[id as usize] = true;
                    self.wval[id as usize] = wv;
                    id
                }
                None => {
                    self.rays.push(ray);
                    self.alive.push(true);
                    self.adj.push(SmallVec::new());
                    self.wval.push(wv);
                    self.sign.push(Sign::Zero);
                    self.stamp.push(0);
                    (self.rays.len() - 1) as u32
                }
            };
            self.stamp[id as usize] = self.epoch;
            self.sign[id as usize] = Sign::Zero;
            self.n_alive += 1;
            for e in self.adj[y as usize].iter_mut() {
                if *e == x {
                    *e = id;
                }
            }
            self.adj[id as usize].push(y);
            on_h.push(id);
            self.last = id;
        }
        for &x in neg.iter() {
            self.alive[x as usize] = false;
            self.adj[x as usize].clear();
            self.free.push(x);
            self.n_alive -= 1;
        }
        // Edges of the new facet: rays on h sharing d − 3 further constraints
        // are candidates; confirm with the combinatorial test.
        let t = d - 3;
        // (a fresh map: its iteration order, hence the edge order, is that of
        // a map of this capacity)
        let mut buckets: HashMap<[u32; 3], SmallVec<[u32; 2]>> =
            HashMap::with_capacity_and_hasher(on_h.len() * (d - 2), Default::default());
        let rest = &mut sc.rest;
        for &x in on_h.iter() {
            rest.clear();
            rest.extend(
                self.rays[x as usize]
                    .tight
                    .iter()
                    .copied()
                    .filter(|&c| c != h),
            );
            for_subsets(rest, t, &mut |s| {
                let mut key = [u32::MAX; 3];
                key[..t].copy_from_slice(s);
                buckets.entry(key).or_default().push(x);
            });
        }
        let seen = &mut sc.seen;
        seen.clear();
        for list in buckets.values() {
            if list.len() < 2 {
                continue;
            }
            for (i, &x) in list.iter().enumerate() {
                for &y in &list[i + 1..] {
                    let key = (x.min(y), x.max(y));
                    if list.len() > 2 && !seen.insert(key) {
                        continue;
                    }
                    if self.adj[x as usize].contains(&y) {
                        continue;
                    }
                    let common =
                        intersect(&self.rays[x as usize].tight, &self.rays[y as usize].tight);
                    if common.len() < d - 2 {
                        continue;
                    }
                    let blocked = list.iter().any(|&z| {
                        z != x && z != y && is_subset(&common, &self.rays[z as usize].tight)
                    });
                    if !blocked {
                        self.adj[x as usize].push(y);
                        self.adj[y as usize].push(x);
                    }
                }
            }
        }
        true
    }

    /// The surviving rays (compacted) and the edge list.
    fn finish(self) -> (Vec<Ray>, Vec<(usize, usize)>) {
        let mut map = vec![usize::MAX; self.rays.len()];
        let mut rays = Vec::with_capacity(self.n_alive);
        let mut ids = Vec::with_capacity(self.n_alive);
        for (i, a) in self.alive.iter().enumerate() {
            if *a {
                map[i] = ids.len();
                ids.push(i);
            }
        }
        // `map` is increasing on `ids`, so the pairs come grouped by their
        // first end in ascending order: sorting each group sorts the list
        let mut edges = Vec::new();
        for &i in &ids {
            let a = map[i];
            let from = edges.len();
            for &j in &self.adj[i] {
                let b = map[j as usize];
                if a < b {
                    edges.push((a, b));
                }
            }
            edges[from..].sort_unstable();
        }
        edges.dedup();
        let mut slab: Vec<Option<Ray>> = self.rays.into_iter().map(Some).collect();
        for &i in &ids {
            rays.push(slab[i].take().unwrap());
        }
        (rays, edges)
    }
}

fn dot6(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

/// A basis for a new ray on `h`: `d − 2` independent constraints of `common`
/// (which has rank exactly `d − 2`) plus `h`.
fn choose_basis(space: &Space, common: &[u32], h: u32, d: usize) -> SmallVec<[u32; 6]> {
    if common.len() == d - 2 {
        let mut b: SmallVec<[u32; 6]> = common.iter().copied().collect();
        b.push(h);
        return b;
    }
    // Degenerate: pick an independent subset, numerically guided, verified
    // exactly.
    let rows: Vec<[f64; 6]> = common.iter().map(|&c| space.rows[c as usize]).collect();
    let order = greedy_order(&rows);
    let mut b: SmallVec<[u32; 6]> = SmallVec::new();
    for &i in order.iter().take(6) {
        b.push(common[i]);
        if b.len() == d - 2 {
            break;
        }
    }
    b.push(h);
    if b.len() == d - 1 && cross_nonzero(space, &b) {
        return b;
    }
    let mut chosen: SmallVec<[u32; 6]> = SmallVec::new();
    chosen.push(h);
    for &c in common {
        chosen.push(c);
        if !space.independent(&chosen) {
            chosen.pop();
        }
        if chosen.len() == d - 1 {
            break;
        }
    }
    assert_eq!(chosen.len(), d - 1, "edge tight set has too small a rank");
    chosen.rotate_left(1);
    chosen
}

fn mix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The constraints tight at every vertex of `vs`.
fn closure(vertices: &[Vertex], vs: &[usize]) -> Vec<usize> {
    let mut t = vertices[vs[0]].tight.clone();
    for &v in &vs[1..] {
        let zv = &vertices[v].tight;
        t.retain(|c| zv.binary_search(c).is_ok());
    }
    t
}

/// The face lattice from vertex tight sets (see the module docs).
fn face_lattice(vertices: &[Vertex]) -> FaceLattice {
    if vertices.is_empty() {
        return FaceLattice::default();
    }
    let z: Vec<&[usize]> = vertices.iter().map(|v| v.tight.as_slice()).collect();
    let closure = |vs: &[usize]| -> Vec<usize> {
        let mut t = z[vs[0]].to_vec();
        for &v in &vs[1..] {
            let zv = z[v];
            t.retain(|c| zv.binary_search(c).is_ok());
        }
        t
    };
    let all: Vec<usize> = (0..vertices.len()).collect();
    let top = Face {
        tight: closure(&all),
        vertices: all,
        subfaces: Vec::new(),
    };
    // Vertex sets are compared through a fingerprint: the wrapping sum of a
    // random 64-bit key per vertex (lists are compared when fingerprints agree).
    let key: Vec<u64> = (0..vertices.len() as u64).map(mix64).collect();
    let fingerprint = |vs: &[usize]| vs.iter().fold(0u64, |a, &v| a.wrapping_add(key[v]));
    // levels from the top down
    let mut levels: Vec<Vec<Face>> = vec![vec![top]];
    loop {
        let cur = levels.last_mut().unwrap();
        if cur.iter().all(|f| f.vertices.len() <= 1) {
            break;
        }
        let mut next: Vec<Face> = Vec::new();
        let mut index: HashMap<u64, SmallVec<[usize; 1]>> = HashMap::default();
        for f in cur.iter_mut() {
            let mut buckets: HashMap<usize, Vec<usize>> = HashMap::default();
            for &v in &f.vertices {
                for &c in z[v] {
                    if f.tight.binary_search(&c).is_err() {
                        buckets.entry(c).or_default().push(v);
                    }
                }
            }
            // distinct candidate vertex sets with how many constraints give each
            let mut cands: Vec<(Vec<usize>, u64, usize)> = Vec::new();
            let mut by_fp: HashMap<u64, SmallVec<[usize; 1]>> = HashMap::default();
            for (_, vs) in buckets {
                let h = fingerprint(&vs);
                let slot = by_fp.entry(h).or_default();
                match slot.iter().find(|&&i| cands[i].0 == vs) {
                    Some(&i) => cands[i].2 += 1,
                    None => {
                        slot.push(cands.len());
                        cands.push((vs, h, 1));
                    }
                }
            }
            let mut subs = Vec::new();
            for (vs, h, count) in cands {
                let t = closure(&vs);
                if count != t.len() - f.tight.len() {
                    continue;
                }
                let slot = index.entry(h).or_default();
                let id = match slot.iter().find(|&&i| next[i].vertices == vs) {
                    Some(&i) => i,
                    None => {
                        next.push(Face {
                            vertices: vs,
                            tight: t,
                            subfaces: Vec::new(),
                        });
                        slot.push(next.len() - 1);
                        next.len() - 1
                    }
                };
                subs.push(id);
            }
            subs.sort_unstable();
            f.subfaces = subs;
        }
        levels.push(next);
    }
    // Canonical order within each level (by vertex list), so that the output
    // does not depend on hashing; renumber the subface references.
    for l in (1..levels.len()).rev() {
        let mut order: Vec<usize> = (0..levels[l].len()).collect();
        order.sort_by(|&a, &b| levels[l][a].vertices.cmp(&levels[l][b].vertices));
        let mut rank = vec![0; order.len()];
        for (r, &i) in order.iter().enumerate() {
            rank[i] = r;
        }
        let mut old = std::mem::take(&mut levels[l]);
        let mut sorted: Vec<Face> = Vec::with_capacity(old.len());
        for &i in &order {
            sorted.push(std::mem::replace(
                &mut old[i],
                Face {
                    vertices: Vec::new(),
                    tight: Vec::new(),
                    subfaces: Vec::new(),
                },
            ));
        }
        levels[l] = sorted;
        for f in levels[l - 1].iter_mut() {
            for s in f.subfaces.iter_mut() {
                *s = rank[*s];
            }
            f.subfaces.sort_unstable();
        }
    }
    // The bottom level holds single vertices in some order: renumber it to
    // vertex order.
    let bottom = levels.len() - 1;
    let perm: Vec<usize> = levels[bottom].iter().map(|f| f.vertices[0]).collect();
    if bottom > 0 {
        for f in levels[bottom - 1].iter_mut() {
            for s in f.subfaces.iter_mut() {
                *s = perm[*s];
            }
            f.subfaces.sort_unstable();
        }
    }
    let mut verts: Vec<Face> = (0..vertices.len())
        .map(|v| Face {
            vertices: vec![v],
            tight: z[v].to_vec(),
            subfaces: Vec::new(),
        })
        .collect();
    levels.pop();
    levels.reverse();
    let mut faces = vec![std::mem::take(&mut verts)];
    faces.extend(levels);
    FaceLattice { faces }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subsets_are_enumerated() {
        let mut got = Vec::new();
        for_subsets(&[1, 2, 3, 4], 2, &mut |s| got.push(s.to_vec()));
        assert_eq!(got.len(), 6);
        let mut got = Vec::new();
        for_subsets(&[1, 2, 3], 3, &mut |s| got.push(s.to_vec()));
        assert_eq!(got, vec![vec![1, 2, 3]]);
        let mut got = Vec::new();
        for_subsets(&[1, 2, 3], 0, &mut |s| got.push(s.to_vec()));
        assert_eq!(got.len(), 1);
    }

    /// Every vertex's tight set (found with the filters, the in-plane rule and
    /// the fixed-width fast path) equals the constraints whose sign the
    /// big-integer path finds zero there.
    #[test]
    fn tight_sets_agree_with_big_integer_signs() {
        use crate::generate;
        let mut scenes = vec![
            generate::scene_with_edges(39, 39),
            generate::nine_polygons(),
            generate::doorways_parallel(4, 0.5),
            generate::doorways_perpendicular(0.5),
        ];
        for seed in 0..40 {
            scenes.push(generate::random_scene(seed, 2 + (seed % 7) as usize, 6));
        }
        let mut checked = 0;
        for scene in &scenes {
            let p = Polytope::new(scene);
            let sp = &p.space;
            let rows = sp.exact_rows();
            for r in &p.rays {
                let e = sp.exact_cross(r).to_big();
                let zero: Vec<u32> = (0..sp.n())
                    .filter(|&k| exact::dot(&rows[k], &e, sp.d).is_zero())
                    .map(|k| k as u32)
                    .collect();
                assert_eq!(zero.as_slice(), r.tight.as_slice());
                checked += 1;
            }
        }
        assert!(checked > 1000, "{checked}");
    }

    #[test]
    fn set_helpers() {
        assert_eq!(intersect(&[1, 3, 5, 7], &[3, 4, 5]).to_vec(), vec![3, 5]);
        assert!(is_subset(&[3, 5], &[1, 3, 5]));
        assert!(!is_subset(&[3, 6], &[1, 3, 5]));
    }
}
