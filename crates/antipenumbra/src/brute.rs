//! Brute-force reference for the extremal stabbing lines: every 4-subset of edge
//! lines.
//!
//! **A test oracle only.** It is `O(n^5)` for `n` edges (`C(n, 4)` subsets, each
//! candidate checked against all `n` edge lines), works in floating point with
//! tolerances, and shares nothing with [`crate::polytope`] or
//! [`crate::stabbing`]: its only dependencies are [`crate::scene`] (the oriented
//! edges) and the transversal construction [`lines_through_four`].
//!
//! # Method
//!
//! The scene is first translated and scaled to fit the cube `[-1, 1]^3` (signs of
//! side products are invariant under that), and every directed edge line is
//! turned into unit-norm Plücker coordinates `ê_k`. For each 4-subset of edge
//! lines, [`lines_through_four`] gives its real transversals; each candidate `x`
//! (unit norm) is oriented so that it crosses the light's plane forward and
//! [classified](Verdict):
//!
//! * [`Verdict::Misses`] if it is parallel to some polygon's plane or crosses one
//!   backwards (then it cannot stab the sequence, see below), or if some normalised
//!   side value `x ⊙ ê_k < −`[`CLEAR_TOL`];
//! * [`Verdict::Ambiguous`] if not, but some `|x ⊙ ê_k|` lies in
//!   `(`[`TIGHT_TOL`]`, `[`CLEAR_TOL`]`]` (neither clearly met nor clearly passed),
//!   or a generating edge is not met within [`TIGHT_TOL`];
//! * [`Verdict::Stabs`] otherwise. Its tight set is every edge `k` with
//!   `|x ⊙ ê_k| ≤ TIGHT_TOL`; a line found from several subsets is kept once.
//!
//! The band between the tolerances is about `10^-6` wide; a random generic scene
//! has hundreds of near-stabbing candidates with tens of side values each, so it
//! is ambiguous with probability around `10^-4`.
//!
//! Why parallel or backward lines are rejected: in a separated scene every
//! polygon has another polygon strictly on one side of its plane, so no line in
//! (or parallel to) a polygon's plane stabs the sequence, and a stabbing line
//! directed from the light crosses every plane forward. Lines in a polygon's plane
//! do satisfy all of that polygon's side constraints, though (they meet every
//! edge line), as do lines at infinity of parallel planes: they are points of the
//! polytope `∩ h_k⁺` on the Plücker quadric that stab nothing (for two polygons,
//! the intersection line of their planes is such a point).
//!
//! # Families
//!
//! In degenerate scenes four edge lines can have infinitely many transversals
//! ([`FourLines::Family`]). When the family is a linear space of real lines (a
//! pencil, all lines through a point or all lines in a plane), its boundary
//! members, where a further side constraint becomes tight, are classified like
//! any other candidate ([`BruteLine::in_family`]): a family that contains a
//! stabbing line has such a boundary member (or is tight on every edge). Any
//! other family (for example a regulus, from four lines of one ruling) is counted
//! in [`BruteResult::unresolved_families`] and makes the result unreliable.
//! Families in a polygon's plane (three edges of one polygon) are resolved like
//! the others and rejected as above.

use std::collections::HashSet;

use crate::plucker::{lines_through_four, FourLines, Plucker};
use crate::scene::Scene;
use crate::vec3::{cross, dot, norm};

/// Side values `|x ⊙ ê| ≤ TIGHT_TOL` (unit-norm lines, scene scaled into
/// `[-1, 1]^3`) count as meeting.
pub const TIGHT_TOL: f64 = 1e-9;

/// Side values `x ⊙ ê < −CLEAR_TOL` count as clearly passing on the wrong side;
/// values between [`TIGHT_TOL`] and `CLEAR_TOL` in magnitude are ambiguous.
pub const CLEAR_TOL: f64 = 1e-6;

/// A candidate whose unit direction has a dot product below this with some
/// polygon's forward unit normal is parallel to that plane or crosses it
/// backwards: it stabs nothing.
pub const DIRECTION_TOL: f64 = 1e-9;

/// Two unit-norm oriented candidates closer than this (max-norm, scaled scene)
/// are the same line.
const SAME_LINE_TOL: f64 = 1e-7;

/// Largest `|b_i ⊙ b_j|` over an orthonormal family basis for the family to be
/// a linear space of real lines.
const FAMILY_QUADRIC_TOL: f64 = 1e-10;

/// The classification of one candidate line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Stabs every polygon and meets its generating edge lines (within the
    /// tolerances).
    Stabs,
    /// Clearly misses some polygon.
    Misses,
    /// Too close to a tolerance to tell.
    Ambiguous,
}

/// One extremal stabbing line found by brute force.
#[derive(Debug, Clone, PartialEq)]
pub struct BruteLine {
    /// Plücker coordinates in scene units, unit Euclidean norm, oriented from
    /// the light.
    pub plucker: Plucker,
    /// Where it crosses the plane of the first polygon and of the last one.
    pub through: [[f64; 3]; 2],
    /// Global ids of every edge whose line it meets within [`TIGHT_TOL`],
    /// ascending (at least the four of any subset that generated it).
    pub edges: Vec<usize>,
    /// Whether it was found as a boundary member of a continuous family of
    /// transversals (degenerate input).
    pub in_family: bool,
}

/// Everything [`extremal_lines`] finds.
#[derive(Debug, Clone, Default)]
pub struct BruteResult {
    /// The extremal stabbing lines, sorted by their edge sets.
    pub lines: Vec<BruteLine>,
    /// Distinct candidate lines classified [`Verdict::Ambiguous`].
    pub ambiguous: usize,
    /// Distinct continuous families of transversals met.
    pub families: usize,
    /// Families that are not linear spaces of real lines (not resolved).
    pub unresolved_families: usize,
    /// How many 4-subsets were examined.
    pub subsets: usize,
}

impl BruteResult {
    /// Whether the result can be trusted: no ambiguous candidate and no
    /// unresolved family.
    pub fn is_reliable(&self) -> bool {
        self.ambiguous == 0 && self.unresolved_families == 0
    }
}

/// The verdict on one given line, from [`check_line`].
#[derive(Debug, Clone, PartialEq)]
pub struct LineCheck {
    /// [`Verdict::Stabs`] if every normalised side value is `≥ −TIGHT_TOL` and it
    /// crosses every plane forward, [`Verdict::Misses`] if some value is
    /// `< −CLEAR_TOL` or it crosses some plane backwards (or not at all),
    /// [`Verdict::Ambiguous`] otherwise.
    pub verdict: Verdict,
    /// Edges whose lines it meets within [`TIGHT_TOL`], ascending.
    pub tight: Vec<usize>,
    /// Normalised side value with every edge line, by global id.
    pub sides: Vec<f64>,
}

/// All extremal stabbing lines of `scene` by brute force, `O(n^5)`; see the
/// [module documentation](self). A test oracle only.
pub fn extremal_lines(scene: &Scene) -> BruteResult {
    Prepared::new(scene).run(false)
}

/// Whether any line stabs the sequence, by brute force: `Some(true)` as soon as
/// one extremal stabbing line is found, `Some(false)` if none is and the search
/// was [reliable](BruteResult::is_reliable), `None` otherwise. `O(n^5)` in the
/// worst case; a test oracle only.
pub fn stabs(scene: &Scene) -> Option<bool> {
    let r = Prepared::new(scene).run(true);
    if !r.lines.is_empty() {
        Some(true)
    } else if r.is_reliable() {
        Some(false)
    } else {
        None
    }
}

/// Checks one directed line (for example one reported by another algorithm)
/// with the brute force's criteria, in its given orientation.
pub fn check_line(scene: &Scene, line: &Plucker) -> LineCheck {
    let prep = Prepared::new(scene);
    let n = prep.lines.len();
    let Some(x) = prep.to_local(line) else {
        return LineCheck {
            verdict: Verdict::Misses,
            tight: Vec::new(),
            sides: vec![f64::NAN; n],
        };
    };
    let sides: Vec<f64> = prep.lines.iter().map(|l| Plucker(x).side(l)).collect();
    let tight = (0..n).filter(|&k| sides[k].abs() <= TIGHT_TOL).collect();
    let forward = prep.crosses_forward(&x);
    let min = sides.iter().copied().fold(f64::INFINITY, f64::min);
    let verdict = if !forward || min < -CLEAR_TOL {
        Verdict::Misses
    } else if min < -TIGHT_TOL {
        Verdict::Ambiguous
    } else {
        Verdict::Stabs
    };
    LineCheck {
        verdict,
        tight,
        sides,
    }
}

/// The scene in local coordinates (translated and scaled into `[-1, 1]^3`).
struct Prepared {
    center: [f64; 3],
    scale: f64,
    /// Unit-norm Plücker coordinates of the directed edge lines, by global id.
    lines: Vec<Plucker>,
    /// Unit forward normal of each polygon's plane.
    normals: Vec<[f64; 3]>,
    /// A point of each polygon's plane.
    origins: Vec<[f64; 3]>,
}

/// Lines collected so far.
#[derive(Default)]
struct Found {
    /// Oriented unit-norm local coordinates and whether from a family.
    lines: Vec<([f64; 6], bool)>,
    ambiguous: Vec<[f64; 6]>,
    families: HashSet<Vec<usize>>,
    unresolved: usize,
    subsets: usize,
    /// The edge that most recently rejected a candidate (checked first).
    hint: usize,
}

fn same_line(a: &[f64; 6], b: &[f64; 6]) -> bool {
    (0..6).all(|i| (a[i] - b[i]).abs() < SAME_LINE_TOL)
}

fn unit6(x: [f64; 6]) -> Option<[f64; 6]> {
    let n = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    (n > 0.0 && n.is_finite()).then(|| x.map(|v| v / n))
}

impl Prepared {
    fn new(scene: &Scene) -> Prepared {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for v in scene.polygons().iter().flatten() {
            for i in 0..3 {
                lo[i] = lo[i].min(v[i]);
                hi[i] = hi[i].max(v[i]);
            }
        }
        let center: [f64; 3] = std::array::from_fn(|i| 0.5 * (lo[i] + hi[i]));
        let scale = (0..3)
            .map(|i| 0.5 * (hi[i] - lo[i]))
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let local =
            |p: [f64; 3]| -> [f64; 3] { std::array::from_fn(|i| (p[i] - center[i]) / scale) };
        let lines: Vec<Plucker> = scene
            .edges()
            .iter()
            .map(|e| Plucker::from_points(local(e.from), local(e.to)).normalized())
            .collect();
        let m = scene.polygon_count();
        let mut normals = Vec::with_capacity(m);
        let mut origins = Vec::with_capacity(m);
        for p in 0..m {
            let ids = scene.polygon_edges(p);
            let k = ids.len() as f64;
            // Newell normal of the oriented loop and its centroid.
            let mut nrm = [0.0; 3];
            let mut g = [0.0; 3];
            for e in &scene.edges()[ids.clone()] {
                let (a, b) = (local(e.from), local(e.to));
                let c = cross(a, b);
                for i in 0..3 {
                    nrm[i] += c[i];
                    g[i] += a[i] / k;
                }
            }
            let l = norm(nrm);
            let mut nrm = nrm.map(|v| v / l);
            // Forward is the direction in which a line through the centroid has
            // positive side products with the oriented edge lines.
            let probe = Plucker::from_points(
                std::array::from_fn(|i| g[i] - nrm[i]),
                std::array::from_fn(|i| g[i] + nrm[i]),
            );
            let total: f64 = ids.map(|k| probe.side(&lines[k])).sum();
            if total < 0.0 {
                nrm = nrm.map(|v| -v);
            }
            normals.push(nrm);
            origins.push(g);
        }
        Prepared {
            center,
            scale,
            lines,
            normals,
            origins,
        }
    }

    /// A directed line in scene units as unit-norm local coordinates.
    fn to_local(&self, line: &Plucker) -> Option<[f64; 6]> {
        let (p, d) = line.to_line()?;
        let q: [f64; 3] = std::array::from_fn(|i| p[i] + d[i]);
        let f = |x: [f64; 3]| -> [f64; 3] {
            std::array::from_fn(|i| (x[i] - self.center[i]) / self.scale)
        };
        unit6(Plucker::from_points(f(p), f(q)).0)
    }

    /// Whether the local line `x` crosses every polygon's plane forward, by
    /// more than [`DIRECTION_TOL`].
    fn crosses_forward(&self, x: &[f64; 6]) -> bool {
        let d = Plucker(*x).direction();
        let l = norm(d);
        l > 1e-9 && self.normals.iter().all(|&n| dot(d, n) > DIRECTION_TOL * l)
    }

    /// Runs the search; with `stop_at_first`, returns as soon as one stabbing
    /// line is found.
    fn run(&self, stop_at_first: bool) -> BruteResult {
        let n = self.lines.len();
        let mut found = Found::default();
        'search: for a in 0..n {
            for b in a + 1..n {
                for c in b + 1..n {
                    for d in c + 1..n {
                        found.subsets += 1;
                        let gens = [a, b, c, d];
                        let quad = gens.map(|k| &self.lines[k]);
                        match lines_through_four(quad) {
                            FourLines::None => {}
                            FourLines::Lines(xs) => {
                                for x in xs {
                                    self.consider(x.0, &gens, false, &mut found);
                                }
                            }
                            FourLines::Family(basis) => {
                                self.family(&basis, &gens, &mut found);
                            }
                        }
                        if stop_at_first && !found.lines.is_empty() {
                            break 'search;
                        }
                    }
                }
            }
        }
        self.result(found)
    }

    /// Classifies one candidate (local coordinates, any norm and orientation)
    /// generated by the edges `gens`; returns the verdict and the oriented unit
    /// candidate.
    fn classify(&self, x: [f64; 6], gens: &[usize], hint: &mut usize) -> (Verdict, [f64; 6]) {
        let Some(mut x) = unit6(x) else {
            return (Verdict::Misses, x);
        };
        let d = Plucker(x).direction();
        if dot(d, self.normals[0]) < 0.0 {
            x = x.map(|v| -v);
        }
        if !self.crosses_forward(&x) {
            return (Verdict::Misses, x);
        }
        let p = Plucker(x);
        if p.side(&self.lines[*hint]) < -CLEAR_TOL {
            return (Verdict::Misses, x);
        }
        let mut ambiguous = false;
        for (k, l) in self.lines.iter().enumerate() {
            let s = p.side(l);
            if s < -CLEAR_TOL {
                *hint = k;
                return (Verdict::Misses, x);
            }
            let a = s.abs();
            if a > TIGHT_TOL && a <= CLEAR_TOL {
                ambiguous = true;
            }
        }
        if gens
            .iter()
            .any(|&k| p.side(&self.lines[k]).abs() > TIGHT_TOL)
        {
            ambiguous = true;
        }
        let verdict = if ambiguous {
            Verdict::Ambiguous
        } else {
            Verdict::Stabs
        };
        (verdict, x)
    }

    /// Classifies a candidate and records it.
    fn consider(&self, x: [f64; 6], gens: &[usize], in_family: bool, found: &mut Found) {
        let (verdict, x) = self.classify(x, gens, &mut found.hint);
        match verdict {
            Verdict::Misses => {}
            Verdict::Stabs => {
                if let Some(entry) = found.lines.iter_mut().find(|(y, _)| same_line(y, &x)) {
                    entry.1 |= in_family;
                } else {
                    found.lines.push((x, in_family));
                }
            }
            Verdict::Ambiguous => {
                if !found.ambiguous.iter().any(|y| same_line(y, &x)) {
                    found.ambiguous.push(x);
                }
            }
        }
    }

    /// Resolves a continuous family of transversals of the edges `gens` spanned
    /// by the orthonormal `basis`: classifies its boundary members.
    fn family(&self, basis: &[Plucker], gens: &[usize], found: &mut Found) {
        let tight: Vec<usize> = (0..self.lines.len())
            .filter(|&j| {
                basis
                    .iter()
                    .all(|b| b.side(&self.lines[j]).abs() <= TIGHT_TOL)
            })
            .collect();
        if !found.families.insert(tight) {
            return;
        }
        let basis: Vec<[f64; 6]> = basis.iter().map(|b| b.0).collect();
        self.resolve(&basis, gens, found);
    }

    /// The real lines of the span of the orthonormal `basis` are the zeros of the
    /// restricted quadric `Q`. Splits them into linear spaces of real lines (or a
    /// proper conic) and classifies the boundary members of each.
    fn resolve(&self, basis: &[[f64; 6]], gens: &[usize], found: &mut Found) {
        let k = basis.len();
        if k == 0 || k > 6 {
            found.unresolved += 1;
            return;
        }
        let mut q = [[0.0; 6]; 6];
        for i in 0..k {
            for j in 0..k {
                q[i][j] = crate::plucker::side(&basis[i], &basis[j]);
            }
        }
        let (vals, vecs) = symmetric_eigen(q, k);
        // Eigenpairs by decreasing |λ|; the eigenvectors are orthonormal in R^k.
        let mut order: Vec<usize> = (0..k).collect();
        order.sort_by(|&a, &b| vals[b].abs().total_cmp(&vals[a].abs()));
        let lam: Vec<f64> = order.iter().map(|&i| vals[i]).collect();
        let vec_k: Vec<Vec<f64>> = order.iter().map(|&i| vecs[i][..k].to_vec()).collect();
        let rank = lam.iter().filter(|l| l.abs() > FAMILY_QUADRIC_TOL).count();
        // A vector of the span from coordinates in R^k.
        let lift = |y: &[f64]| -> [f64; 6] {
            std::array::from_fn(|i| (0..k).map(|j| y[j] * basis[j][i]).sum())
        };
        let sub =
            |from: usize| -> Vec<[f64; 6]> { vec_k[from..].iter().map(|v| lift(v)).collect() };
        match rank {
            0 => self.linear_family(basis, gens, found),
            1 => self.resolve(&sub(1), gens, found),
            2 if lam[0] * lam[1] > 0.0 => self.resolve(&sub(2), gens, found),
            2 => {
                // Q = λ0 w0² + λ1 w1² with opposite signs vanishes on the two
                // hyperplanes √|λ0| w0 = ±√|λ1| w1: each is spanned by
                // u± ∝ √|λ1| v0 ± √|λ0| v1 and the remaining eigenvectors.
                let (a0, a1) = (lam[0].abs().sqrt(), lam[1].abs().sqrt());
                let r = a0.hypot(a1);
                for sign in [1.0, -1.0] {
                    let u: Vec<f64> = (0..k)
                        .map(|i| (a1 * vec_k[0][i] + sign * a0 * vec_k[1][i]) / r)
                        .collect();
                    let mut b = vec![lift(&u)];
                    b.extend(sub(2));
                    self.resolve(&b, gens, found);
                }
            }
            3 if k == 3 => {
                // A proper conic: real points only when Q is indefinite.
                let pos = lam.iter().filter(|&&l| l > 0.0).count();
                if pos == 0 || pos == 3 {
                    return;
                }
                // The eigenvalue of the minority sign goes last.
                let odd = if pos == 1 {
                    (0..3).find(|&i| lam[i] > 0.0)
                } else {
                    (0..3).find(|&i| lam[i] < 0.0)
                }
                .unwrap_or(2);
                let rest: Vec<usize> = (0..3).filter(|&i| i != odd).collect();
                let axis =
                    |i: usize| -> [f64; 6] { lift(&vec_k[i]).map(|v| v / lam[i].abs().sqrt()) };
                let (e0, e1, e2) = (axis(rest[0]), axis(rest[1]), axis(odd));
                // Members y(θ) = cos θ e0 + sin θ e1 + e2, the whole conic.
                let at = |t: f64| -> [f64; 6] {
                    std::array::from_fn(|i| t.cos() * e0[i] + t.sin() * e1[i] + e2[i])
                };
                let mut gens_ext = gens.to_vec();
                let n0 = gens_ext.len();
                let mut any = false;
                for (j, l) in self.lines.iter().enumerate() {
                    let (a, b, c) = (
                        Plucker(e0).side(l),
                        Plucker(e1).side(l),
                        Plucker(e2).side(l),
                    );
                    let r = a.hypot(b);
                    if r <= TIGHT_TOL && c.abs() <= TIGHT_TOL {
                        continue; // tight on the whole conic
                    }
                    if r < c.abs() || r == 0.0 {
                        continue; // never zero on the conic
                    }
                    any = true;
                    let t0 = b.atan2(a);
                    let phi = (-c / r).clamp(-1.0, 1.0).acos();
                    gens_ext.truncate(n0);
                    gens_ext.push(j);
                    for t in [t0 + phi, t0 - phi] {
                        self.consider(at(t), &gens_ext, true, found);
                    }
                }
                if !any {
                    gens_ext.truncate(n0);
                    self.consider(at(0.0), &gens_ext, true, found);
                }
            }
            _ => found.unresolved += 1,
        }
    }

    /// A linear space of real lines (a single line, a pencil, or a plane of
    /// lines: all through a point or all in a plane), spanned by the orthonormal
    /// `basis`: classifies its boundary members.
    fn linear_family(&self, basis: &[[f64; 6]], gens: &[usize], found: &mut Found) {
        let k = basis.len();
        if k == 1 {
            self.consider(basis[0], gens, true, found);
            return;
        }
        if k > 3 {
            // Linear spaces on the Plücker quadric have dimension at most 3.
            found.unresolved += 1;
            return;
        }
        // Coefficients of each edge's side constraint on the family.
        let coef: Vec<[f64; 3]> = self
            .lines
            .iter()
            .map(|l| {
                std::array::from_fn(|i| {
                    if i < k {
                        Plucker(basis[i]).side(l)
                    } else {
                        0.0
                    }
                })
            })
            .collect();
        let others: Vec<usize> = (0..coef.len())
            .filter(|&j| coef[j].iter().any(|c| c.abs() > TIGHT_TOL))
            .collect();
        let member = |y: [f64; 3]| -> [f64; 6] {
            std::array::from_fn(|i| (0..k).map(|j| y[j] * basis[j][i]).sum())
        };
        let mut gens_ext = gens.to_vec();
        let n0 = gens_ext.len();
        if others.is_empty() {
            self.consider(basis[0], &gens_ext, true, found);
            return;
        }
        if k == 2 {
            // Members y(θ); the boundary of the feasible arc is where some
            // constraint vanishes. (±y is the same undirected line.)
            for &j in &others {
                gens_ext.truncate(n0);
                gens_ext.push(j);
                self.consider(
                    member([-coef[j][1], coef[j][0], 0.0]),
                    &gens_ext,
                    true,
                    found,
                );
            }
            return;
        }
        // A plane of lines: the feasible cone's extreme rays lie on two
        // constraint planes; a cone bounded by one constraint direction only has
        // every vector orthogonal to it on its boundary.
        for (oi, &i) in others.iter().enumerate() {
            for &j in &others[oi + 1..] {
                let y = cross(coef[i], coef[j]);
                if norm(y) <= 1e-12 * norm(coef[i]) * norm(coef[j]) {
                    continue;
                }
                gens_ext.truncate(n0);
                gens_ext.extend([i, j]);
                self.consider(member(y), &gens_ext, true, found);
            }
            let ci = coef[i];
            let axis = (0..3)
                .min_by(|&a, &b| ci[a].abs().total_cmp(&ci[b].abs()))
                .unwrap_or(0);
            let mut e = [0.0; 3];
            e[axis] = 1.0;
            gens_ext.truncate(n0);
            gens_ext.push(i);
            self.consider(member(cross(ci, e)), &gens_ext, true, found);
        }
    }

    /// Converts what was found into scene units.
    fn result(&self, found: Found) -> BruteResult {
        let m = self.normals.len();
        let back = |p: [f64; 3]| -> [f64; 3] {
            std::array::from_fn(|i| self.center[i] + self.scale * p[i])
        };
        let mut lines: Vec<BruteLine> = found
            .lines
            .iter()
            .map(|&(x, in_family)| {
                let p = Plucker(x);
                let edges = (0..self.lines.len())
                    .filter(|&k| p.side(&self.lines[k]).abs() <= TIGHT_TOL)
                    .collect();
                // Both crossings exist: the line crosses every plane forward.
                let first = p
                    .cross_plane(self.origins[0], self.normals[0])
                    .expect("a forward line crosses the light's plane");
                let last = p
                    .cross_plane(self.origins[m - 1], self.normals[m - 1])
                    .expect("a forward line crosses the last plane");
                let through = [back(first), back(last)];
                BruteLine {
                    plucker: Plucker::from_points(through[0], through[1]).normalized(),
                    through,
                    edges,
                    in_family,
                }
            })
            .collect();
        lines.sort_by(|a, b| {
            a.edges.cmp(&b.edges).then_with(|| {
                a.plucker
                    .0
                    .partial_cmp(&b.plucker.0)
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
        });
        BruteResult {
            lines,
            ambiguous: found.ambiguous.len(),
            families: found.families.len(),
            unresolved_families: found.unresolved,
            subsets: found.subsets,
        }
    }
}

/// Eigen-decomposition of the leading `k×k` block of a symmetric matrix by
/// cyclic Jacobi rotations: the eigenvalues and the orthonormal eigenvectors
/// (`vecs[i]` belongs to `vals[i]`).
fn symmetric_eigen(mut a: [[f64; 6]; 6], k: usize) -> ([f64; 6], [[f64; 6]; 6]) {
    let mut v = [[0.0; 6]; 6];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _sweep in 0..100 {
        let off: f64 = (0..k)
            .flat_map(|i| (0..k).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        if off < 1e-300 {
            break;
        }
        for p in 0..k {
            for r in p + 1..k {
                if a[p][r] == 0.0 {
                    continue;
                }
                let theta = (a[r][r] - a[p][p]) / (2.0 * a[p][r]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in a.iter_mut().take(k) {
                    let (x, y) = (row[p], row[r]);
                    row[p] = c * x - s * y;
                    row[r] = s * x + c * y;
                }
                let (rp, rr) = (a[p], a[r]);
                a[p] = std::array::from_fn(|j| c * rp[j] - s * rr[j]);
                a[r] = std::array::from_fn(|j| s * rp[j] + c * rr[j]);
                for row in v.iter_mut().take(k) {
                    let (x, y) = (row[p], row[r]);
                    row[p] = c * x - s * y;
                    row[r] = s * x + c * y;
                }
            }
        }
    }
    let mut vals = [0.0; 6];
    let mut vecs = [[0.0; 6]; 6];
    for i in 0..k {
        vals[i] = a[i][i];
        for j in 0..k {
            vecs[i][j] = v[j][i];
        }
    }
    (vals, vecs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{
        doorways_parallel, doorways_perpendicular, nine_polygons, random_scene, teller_fig16,
        SplitMix64,
    };

    fn assert_lines_stab_and_meet(scene: &Scene, r: &BruteResult) {
        for l in &r.lines {
            let [a, b] = l.through;
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            assert!(scene.stabs_closed(a, d, 1e-9), "{l:?} does not stab");
            let c = check_line(scene, &l.plucker);
            assert_eq!(c.verdict, Verdict::Stabs, "{l:?}");
            assert_eq!(c.tight, l.edges);
            assert!(l.edges.len() >= 4, "{l:?}");
        }
    }

    #[test]
    fn aligned_squares_behind_a_triangle_are_stabbed() {
        let scene = Scene::from_polygons(vec![
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![
                [0.0, 0.0, 1.0],
                [1.0, 0.0, 1.0],
                [1.0, 1.0, 1.0],
                [0.0, 1.0, 1.0],
            ],
            vec![
                [0.0, 0.0, 2.0],
                [1.0, 0.0, 2.0],
                [1.0, 1.0, 2.0],
                [0.0, 1.0, 2.0],
            ],
        ])
        .unwrap();
        let r = extremal_lines(&scene);
        assert!(!r.lines.is_empty());
        assert_lines_stab_and_meet(&scene, &r);
        assert_eq!(stabs(&scene), Some(true));
    }

    #[test]
    fn lines_of_random_scenes_stab_and_meet_exactly_four_edges() {
        let mut total = 0;
        for seed in 0..40u64 {
            let scene = random_scene(seed, 2 + (seed % 5) as usize, 5);
            let r = extremal_lines(&scene);
            assert!(r.is_reliable(), "seed {seed}: {r:?}");
            assert_lines_stab_and_meet(&scene, &r);
            for l in &r.lines {
                assert_eq!(l.edges.len(), 4, "seed {seed}: {l:?}");
                assert!(!l.in_family);
            }
            total += r.lines.len();
            assert_eq!(stabs(&scene), Some(!r.lines.is_empty()), "seed {seed}");
        }
        assert!(total > 100);
    }

    #[test]
    fn the_intersection_line_of_two_planes_is_not_a_stabbing_line() {
        // For two polygons, the line where their planes meet lies on every
        // constraint hyperplane (it meets every edge line) but stabs nothing.
        for seed in 0..20u64 {
            let scene = random_scene(seed, 2, 4);
            let n = scene.edge_count();
            let r = extremal_lines(&scene);
            assert!(r.lines.iter().all(|l| l.edges.len() < n), "seed {seed}");
        }
    }

    #[test]
    fn every_stabbing_vertex_vertex_line_is_found() {
        for seed in 100..130u64 {
            let scene = random_scene(seed, 3 + (seed % 3) as usize, 4);
            let r = extremal_lines(&scene);
            let polys: Vec<Vec<[f64; 3]>> = (0..scene.polygon_count())
                .map(|p| scene.oriented_vertices(p))
                .collect();
            let mut vv = 0;
            for (i, pi) in polys.iter().enumerate() {
                for pj in &polys[i + 1..] {
                    for &v in pi {
                        for &w in pj {
                            let c = check_line(&scene, &Plucker::from_points(v, w));
                            if c.verdict != Verdict::Stabs {
                                continue;
                            }
                            vv += 1;
                            assert!(
                                r.lines.iter().any(|l| l.edges == c.tight),
                                "seed {seed}: VV line {v:?} {w:?} ({:?}) not found",
                                c.tight
                            );
                        }
                    }
                }
            }
            // Lines through a vertex of the light and one of the last polygon
            // that stab exist in most of these scenes.
            let _ = vv;
        }
    }

    #[test]
    fn sampled_stabbing_lines_imply_a_brute_force_line() {
        let mut rng = SplitMix64::new(99);
        let mut stabbed = 0;
        for seed in 200..260u64 {
            let scene = random_scene(seed, 2 + (seed % 6) as usize, 6);
            let answer = stabs(&scene).expect("unambiguous");
            let first = scene.oriented_vertices(0);
            let last = scene.oriented_vertices(scene.polygon_count() - 1);
            // Random points of the first and last polygon (convex combinations).
            let sample = |rng: &mut SplitMix64, p: &[[f64; 3]]| -> [f64; 3] {
                let w: Vec<f64> = p.iter().map(|_| rng.next_f64().powi(3)).collect();
                let t: f64 = w.iter().sum();
                std::array::from_fn(|i| p.iter().zip(&w).map(|(v, w)| v[i] * w).sum::<f64>() / t)
            };
            let mut hit = false;
            for _ in 0..2000 {
                let (a, b) = (sample(&mut rng, &first), sample(&mut rng, &last));
                if check_line(&scene, &Plucker::from_points(a, b)).verdict == Verdict::Stabs {
                    hit = true;
                    break;
                }
            }
            if hit {
                stabbed += 1;
                assert!(
                    answer,
                    "seed {seed}: a sampled line stabs, brute force says no"
                );
            }
        }
        assert!(stabbed > 10);
    }

    #[test]
    fn parallel_doorways_are_stabbed_exactly_up_to_a_shift_of_one() {
        for walls in [2usize, 3, 4] {
            for (shift, expect) in [
                (0.0, true),
                (0.5, true),
                (0.875, true),
                (1.0, true),
                (1.125, false),
                (1.5, false),
                (-1.25, false),
            ] {
                let scene = doorways_parallel(walls, shift);
                let r = extremal_lines(&scene);
                assert!(r.is_reliable(), "walls {walls}, shift {shift}: {r:?}");
                assert_eq!(!r.lines.is_empty(), expect, "walls {walls}, shift {shift}");
                assert_lines_stab_and_meet(&scene, &r);
                assert_eq!(stabs(&scene), Some(expect));
            }
        }
    }

    #[test]
    fn the_turning_corridor_is_stabbed_for_small_shifts_only() {
        for (shift, expect) in [(0.0, true), (0.5, true), (2.0, false)] {
            let scene = doorways_perpendicular(shift);
            let r = extremal_lines(&scene);
            assert!(r.is_reliable(), "shift {shift}: {r:?}");
            assert_eq!(!r.lines.is_empty(), expect, "shift {shift}");
            assert_lines_stab_and_meet(&scene, &r);
        }
    }

    #[test]
    fn hand_made_scenes_have_generic_extremal_lines() {
        for scene in [teller_fig16(), nine_polygons()] {
            let r = extremal_lines(&scene);
            assert!(r.is_reliable());
            assert!(!r.lines.is_empty());
            assert_lines_stab_and_meet(&scene, &r);
            assert!(r.lines.iter().all(|l| l.edges.len() == 4));
        }
    }

    #[test]
    fn jacobi_diagonalises_a_symmetric_matrix() {
        let mut a = [[0.0; 6]; 6];
        let m = [
            [2.0, 1.0, -0.5, 0.25],
            [1.0, -1.0, 0.0, 0.75],
            [-0.5, 0.0, 0.5, 1.5],
            [0.25, 0.75, 1.5, 0.0],
        ];
        for i in 0..4 {
            for j in 0..4 {
                a[i][j] = m[i][j];
            }
        }
        let (vals, vecs) = symmetric_eigen(a, 4);
        for i in 0..4 {
            // A v = λ v and |v| = 1
            for r in 0..4 {
                let av: f64 = (0..4).map(|c| m[r][c] * vecs[i][c]).sum();
                assert!((av - vals[i] * vecs[i][r]).abs() < 1e-12);
            }
            let n: f64 = (0..4).map(|c| vecs[i][c] * vecs[i][c]).sum();
            assert!((n - 1.0).abs() < 1e-12);
        }
    }
}
