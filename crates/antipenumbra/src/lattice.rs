//! The face lattice built bottom-up where `compute` needs speed.
//!
//! The reference construction ([`crate::polytope::Polytope::face_lattice_full`])
//! goes top down through every level. This one builds the levels that the
//! extremal swaths walk (vertices, edges, 2-faces) from the vertices and the
//! edge graph of the double description, and only the few faces of dimension
//! three and more top down:
//!
//! * **1-faces** are the double description's edges; the tight set of `[u, w]`
//!   is `Z(u) ∩ Z(w)`.
//! * **2-faces.** Every 2-face is a polygon, so at each of its vertices `u` it
//!   contains exactly two edges `[u, w]`, `[u, x]`. Conversely, for two edges at
//!   `u`, `T = Z(u) ∩ Z(w) ∩ Z(x)` is the tight set of the smallest face `G`
//!   containing both, whose vertices are those tight on all of `T`. `G` contains
//!   every polytope edge between its vertices, and every vertex of a face of
//!   dimension three or more has at least three edges in it; so `G` is a 2-face
//!   exactly when no third neighbour `y` of `u` is tight on all of `T`. Each
//!   vertex of a 2-face finds it exactly once, from the pair of its two edges
//!   there. At a vertex with exactly `D` edges (`D` the polytope's
//!   dimension) the vertex figure is a simplex and every pair of edges spans a
//!   2-face, so the test is skipped; for a simple vertex (tight on `d − 1`
//!   constraints) these are just the `(d − 3)`-subsets of its tight set.
//! * **Faces of dimension ≥ 3** (facets, and the ridges of a 5-polytope): top
//!   down, the facets of a face `H` are the inclusion-maximal sets `H ∩ V(c)`
//!   over the constraints `c` not tight on `H`, found with dense buckets per
//!   constraint. A 2-face `F` lies in a 3-face `G` exactly when `T(G) ⊆ T(F)`.
//!
//! Every level is put in the reference's canonical order (by vertex list), so
//! both constructions give equal lattices; the tests compare them.

use rustc_hash::FxHashMap as HashMap;
use smallvec::SmallVec;

use crate::polytope::{Face, FaceLattice, Vertex};
use crate::sorted::{intersect_with, is_subset};

/// What the bottom-up lattice is built from, kept so that the lattice can
/// be built on demand: the vertex tight sets (flat), the graph edges, the
/// constraint count, the dimension, the constraints tight everywhere, and the
/// 1- and 2-faces already found ([`Skeleton`]), which the swaths use.
#[derive(Debug, Clone)]
pub(crate) struct Plan {
    zoff: Vec<usize>,
    z: Vec<usize>,
    edges: Vec<(usize, usize)>,
    n: usize,
    dim: usize,
    top_tight: Vec<usize>,
    skel: Skeleton,
}

impl Plan {
    /// The plan of a polytope of projective dimension `dim ≥ 3` with these
    /// vertices, graph edges (`(a, b)`, `a < b`, ascending: the 1-faces) and
    /// `n` constraints, tight on all vertices exactly on `top_tight`; finds
    /// its 1- and 2-faces.
    pub(crate) fn new(
        vertices: &[Vertex],
        edges: &[(usize, usize)],
        n: usize,
        dim: usize,
        top_tight: Vec<usize>,
    ) -> Plan {
        debug_assert!(dim >= 3);
        let mut zoff = Vec::with_capacity(vertices.len() + 1);
        zoff.push(0);
        let mut z = Vec::with_capacity(vertices.iter().map(|v| v.tight.len()).sum());
        for v in vertices {
            z.extend_from_slice(&v.tight);
            zoff.push(z.len());
        }
        let mut plan = Plan {
            zoff,
            z,
            edges: edges.to_vec(),
            n,
            dim,
            top_tight,
            skel: Skeleton::default(),
        };
        let zs = plan.zs();
        let skel = Skeleton::new(&zs, edges, dim);
        plan.skel = skel;
        plan
    }

    fn zs(&self) -> Vec<&[usize]> {
        self.zoff.windows(2).map(|w| &self.z[w[0]..w[1]]).collect()
    }

    /// The f-vector of the lattice [`Plan::build`] gives, without building
    /// the faces of dimension at most two as [`Face`]s (the levels of three
    /// and more are found top down as there, and counted).
    pub(crate) fn f_vector(&self) -> Vec<usize> {
        let zs = self.zs();
        let nv = zs.len();
        let mut f = vec![nv, self.edges.len(), self.skel.count()];
        let top = Face {
            vertices: (0..nv).collect(),
            tight: self.top_tight.clone(),
            subfaces: Vec::new(),
        };
        let mut high: Vec<Vec<Face>> = vec![vec![top]];
        let mut tops = TopDown::new(self.n, nv);
        for _ in 3..self.dim {
            let parents = high.last_mut().expect("non-empty");
            let next = tops.facets(&zs, parents);
            high.push(next);
        }
        // high[1..] holds the levels dim − 1 down to 3
        f.extend(high[1..].iter().rev().map(|l| l.len()));
        f
    }

    /// The projective dimension of the polytope.
    pub(crate) fn dim(&self) -> usize {
        self.dim
    }

    /// The whole face lattice.
    pub(crate) fn build(&self) -> FaceLattice {
        let zs = self.zs();
        bottom_up(
            &zs,
            &self.edges,
            &self.skel,
            self.n,
            self.dim,
            self.top_tight.clone(),
        )
    }
}

/// One 2-face as slices (vertices, tight set and edges, as in [`Face`]).
pub(crate) struct Face2<'a> {
    pub(crate) vertices: &'a [usize],
    pub(crate) tight: &'a [usize],
    pub(crate) subfaces: &'a [usize],
}

/// The 1- and 2-faces of a face lattice, as the swaths read them: from a
/// whole [`FaceLattice`] or from a [`Plan`] (which has them without the rest).
pub(crate) trait Faces2 {
    /// The number of 2-faces (`None` when the polytope has none).
    fn two_face_count(&self) -> Option<usize>;
    /// 2-face `f` (canonical order).
    fn two_face(&self, f: usize) -> Face2<'_>;
    /// The number of 1-faces.
    fn edge_count(&self) -> usize;
    /// The two vertices of 1-face `s`.
    fn edge_vertices(&self, s: usize) -> [usize; 2];
    /// The tight set of 1-face `s`.
    fn edge_tight(&self, s: usize) -> &[usize];
}

impl Faces2 for FaceLattice {
    fn two_face_count(&self) -> Option<usize> {
        self.faces.get(2).map(|l| l.len())
    }
    fn two_face(&self, f: usize) -> Face2<'_> {
        let x = &self.faces[2][f];
        Face2 {
            vertices: &x.vertices,
            tight: &x.tight,
            subfaces: &x.subfaces,
        }
    }
    fn edge_count(&self) -> usize {
        self.faces[1].len()
    }
    fn edge_vertices(&self, s: usize) -> [usize; 2] {
        let v = &self.faces[1][s].vertices;
        [v[0], v[1]]
    }
    fn edge_tight(&self, s: usize) -> &[usize] {
        &self.faces[1][s].tight
    }
}

impl Faces2 for Plan {
    fn two_face_count(&self) -> Option<usize> {
        Some(self.skel.count())
    }
    fn two_face(&self, f: usize) -> Face2<'_> {
        self.skel.face(f)
    }
    fn edge_count(&self) -> usize {
        self.edges.len()
    }
    fn edge_vertices(&self, s: usize) -> [usize; 2] {
        [self.edges[s].0, self.edges[s].1]
    }
    fn edge_tight(&self, s: usize) -> &[usize] {
        self.skel.edge_tight(s)
    }
}

/// The 1-faces' tight sets and the 2-faces (see the module docs) in flat
/// arrays, the 2-faces in canonical order.
#[derive(Debug, Clone, Default)]
pub(crate) struct Skeleton {
    eoff: Vec<usize>,
    etight: Vec<usize>,
    /// Per 2-face: where its vertices, tight set and edges start.
    voff: Vec<usize>,
    verts: Vec<usize>,
    toff: Vec<usize>,
    tight: Vec<usize>,
    soff: Vec<usize>,
    subs: Vec<usize>,
}

impl Skeleton {
    fn new(z: &[&[usize]], edges: &[(usize, usize)], dim: usize) -> Skeleton {
        let mut eoff = Vec::with_capacity(edges.len() + 1);
        eoff.push(0);
        let mut etight = Vec::with_capacity(4 * edges.len());
        for &(a, b) in edges {
            intersect_into(z[a], z[b], &mut etight);
            eoff.push(etight.len());
        }
        let mut sk = Skeleton {
            eoff,
            etight,
            ..Skeleton::default()
        };
        two_faces(z, edges, dim, &mut sk);
        sk
    }

    fn count(&self) -> usize {
        self.voff.len().saturating_sub(1)
    }

    fn edge_tight(&self, s: usize) -> &[usize] {
        &self.etight[self.eoff[s]..self.eoff[s + 1]]
    }

    fn face(&self, f: usize) -> Face2<'_> {
        Face2 {
            vertices: &self.verts[self.voff[f]..self.voff[f + 1]],
            tight: &self.tight[self.toff[f]..self.toff[f + 1]],
            subfaces: &self.subs[self.soff[f]..self.soff[f + 1]],
        }
    }
}

/// The face lattice of a polytope of projective dimension `dim ≥ 3` with
/// these vertex tight sets, graph edges (`(a, b)`, `a < b`, ascending: the
/// 1-faces), 1- and 2-faces `skel` and `n` constraints, tight on all vertices
/// exactly on `top_tight`.
fn bottom_up(
    z: &[&[usize]],
    edges: &[(usize, usize)],
    skel: &Skeleton,
    n: usize,
    dim: usize,
    top_tight: Vec<usize>,
) -> FaceLattice {
    debug_assert!(dim >= 3);
    let nv = z.len();
    let level0: Vec<Face> = (0..nv)
        .map(|v| Face {
            vertices: vec![v],
            tight: z[v].to_vec(),
            subfaces: Vec::new(),
        })
        .collect();
    let level1: Vec<Face> = edges
        .iter()
        .enumerate()
        .map(|(s, &(a, b))| Face {
            vertices: vec![a, b],
            tight: skel.edge_tight(s).to_vec(),
            subfaces: vec![a, b],
        })
        .collect();
    let level2: Vec<Face> = (0..skel.count())
        .map(|f| {
            let x = skel.face(f);
            Face {
                vertices: x.vertices.to_vec(),
                tight: x.tight.to_vec(),
                subfaces: x.subfaces.to_vec(),
            }
        })
        .collect();
    let mut faces = vec![level0, level1, level2];
    // Levels dim − 1 down to 3, top down.
    let top = Face {
        vertices: (0..nv).collect(),
        tight: top_tight,
        subfaces: Vec::new(),
    };
    let mut high: Vec<Vec<Face>> = vec![vec![top]];
    let mut tops = TopDown::new(n, nv);
    for _ in 3..dim {
        let parents = high.last_mut().expect("non-empty");
        let next = tops.facets(z, parents);
        high.push(next);
    }
    // Canonical order of the levels made top down (parents renumbered).
    for l in (1..high.len()).rev() {
        let (up, down) = high.split_at_mut(l);
        canonical_order(&mut down[0], &mut up[l - 1]);
    }
    high.reverse(); // now levels 3 ..= dim
    {
        let twos = &faces[2];
        let threes = &mut high[0];
        if dim == 3 {
            threes[0].subfaces = (0..twos.len()).collect();
        } else {
            // which 3-faces contain each vertex
            let mut at: Vec<SmallVec<[u32; 12]>> = vec![SmallVec::new(); nv];
            for (g, face) in threes.iter().enumerate() {
                for &v in &face.vertices {
                    at[v].push(g as u32);
                }
            }
            // (g, f) incidences, counted first so each list is allocated once
            let mut hits: Vec<(u32, u32)> = Vec::with_capacity(3 * twos.len());
            let mut count = vec![0usize; threes.len()];
            for (fi, f) in twos.iter().enumerate() {
                for &g in &at[f.vertices[0]] {
                    if is_subset(&threes[g as usize].tight, &f.tight) {
                        hits.push((g, fi as u32));
                        count[g as usize] += 1;
                    }
                }
            }
            for (g, c) in threes.iter_mut().zip(&count) {
                g.subfaces.reserve_exact(*c);
            }
            for (g, fi) in hits {
                threes[g as usize].subfaces.push(fi as usize);
            }
            // (2-faces are visited in order, so the lists come out ascending)
        }
    }
    faces.extend(high);
    FaceLattice { faces }
}

/// The 2-faces (see the module docs), in canonical order, with their edges as
/// subfaces, into `sk` (whose edge tight sets are filled in).
#[inline(never)]
fn two_faces(z: &[&[usize]], edges: &[(usize, usize)], dim: usize, sk: &mut Skeleton) {
    let nv = z.len();
    // adjacency (neighbour, edge index) in compressed rows
    let mut start = vec![0usize; nv + 1];
    for &(a, b) in edges {
        start[a + 1] += 1;
        start[b + 1] += 1;
    }
    for v in 0..nv {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut adj = vec![0usize; 2 * edges.len()];
    for (e, &(a, b)) in edges.iter().enumerate() {
        adj[fill[a]] = e;
        fill[a] += 1;
        adj[fill[b]] = e;
        fill[b] += 1;
    }
    // the hash key of each constraint, tabulated
    let nc = z
        .iter()
        .filter_map(|t| t.last())
        .max()
        .map_or(0, |&c| c + 1);
    let keys: Vec<u64> = (0..nc).map(|c| mix64(c as u64 ^ 0x2FACE)).collect();
    let key = |c: usize| keys[c];
    // tight sets of the 2-faces found so far, and one record (face, vertex,
    // its two edges) per vertex of each
    // (flat, in the order found: face k's is tflat[toff[k]..toff[k + 1]])
    let mut tflat: Vec<usize> = Vec::new();
    let mut toff: Vec<usize> = vec![0];
    let mut recs: Vec<[u32; 4]> = Vec::with_capacity(10 * nv);
    let mut index: HashMap<u64, SmallVec<[u32; 1]>> =
        HashMap::with_capacity_and_hasher(3 * nv, Default::default());
    let mut t: Vec<usize> = Vec::new();
    for u in 0..nv {
        let inc = &adj[start[u]..start[u + 1]];
        // A vertex with exactly `dim` edges has a simplex as vertex figure:
        // every pair of its edges spans a 2-face.
        let simple = inc.len() == dim;
        for i in 0..inc.len() {
            let ei = inc[i];
            for j in i + 1..inc.len() {
                let ej = inc[j];
                let (a, b) = edges[ej];
                let x = if a == u { b } else { a };
                t.clear();
                intersect_into(sk.edge_tight(ei), z[x], &mut t);
                let third = !simple
                    && inc
                        .iter()
                        .enumerate()
                        .any(|(k, &ek)| k != i && k != j && is_subset(&t, sk.edge_tight(ek)));
                if third {
                    continue;
                }
                let h = t.iter().fold(0u64, |s, &c| s.wrapping_add(key(c)));
                let slot = index.entry(h).or_default();
                let id = match slot
                    .iter()
                    .find(|&&k| tflat[toff[k as usize]..toff[k as usize + 1]] == t[..])
                {
                    Some(&k) => k,
                    None => {
                        let k = (toff.len() - 1) as u32;
                        slot.push(k);
                        tflat.extend_from_slice(&t);
                        toff.push(tflat.len());
                        k
                    }
                };
                recs.push([id, u as u32, ei as u32, ej as u32]);
            }
        }
    }
    // group the records by face (stable: each face's vertices stay ascending)
    let nf = toff.len() - 1;
    let mut first = vec![0usize; nf + 1];
    for r in &recs {
        first[r[0] as usize + 1] += 1;
    }
    for f in 0..nf {
        first[f + 1] += first[f];
    }
    let mut put = first.clone();
    let mut sorted = vec![[0u32; 4]; recs.len()];
    for r in &recs {
        let p = &mut put[r[0] as usize];
        sorted[*p] = *r;
        *p += 1;
    }
    // Canonical order by vertex list. Two distinct 2-faces share at most an
    // edge, so their first three vertices already tell them apart.
    let mut order: Vec<(u32, u32, u32, u32)> = (0..nf)
        .map(|f| {
            let rs = &sorted[first[f]..first[f + 1]];
            (rs[0][1], rs[1][1], rs[2][1], f as u32)
        })
        .collect();
    order.sort_unstable();
    sk.voff = Vec::with_capacity(nf + 1);
    sk.toff = Vec::with_capacity(nf + 1);
    sk.soff = Vec::with_capacity(nf + 1);
    sk.verts = Vec::with_capacity(recs.len());
    sk.tight = Vec::with_capacity(tflat.len());
    sk.subs = Vec::with_capacity(recs.len());
    sk.voff.push(0);
    sk.toff.push(0);
    sk.soff.push(0);
    let mut buf: Vec<usize> = Vec::new();
    for &(_, _, _, f) in &order {
        let f = f as usize;
        let rs = &sorted[first[f]..first[f + 1]];
        buf.clear();
        for r in rs {
            buf.push(r[2] as usize);
            buf.push(r[3] as usize);
        }
        buf.sort_unstable();
        buf.dedup();
        sk.verts.extend(rs.iter().map(|r| r[1] as usize));
        sk.voff.push(sk.verts.len());
        sk.tight.extend_from_slice(&tflat[toff[f]..toff[f + 1]]);
        sk.toff.push(sk.tight.len());
        sk.subs.extend_from_slice(&buf);
        sk.soff.push(sk.subs.len());
    }
}

/// Sorts `level` by vertex list and renumbers the subface references of the
/// level above.
fn canonical_order(level: &mut Vec<Face>, above: &mut [Face]) {
    let mut order: Vec<usize> = (0..level.len()).collect();
    order.sort_unstable_by(|&a, &b| level[a].vertices.cmp(&level[b].vertices));
    let mut rank = vec![0; order.len()];
    for (r, &i) in order.iter().enumerate() {
        rank[i] = r;
    }
    let mut old: Vec<Option<Face>> = std::mem::take(level).into_iter().map(Some).collect();
    *level = order
        .iter()
        .map(|&i| old[i].take().expect("a permutation"))
        .collect();
    for f in above.iter_mut() {
        for s in f.subfaces.iter_mut() {
            *s = rank[*s];
        }
        f.subfaces.sort_unstable();
    }
}

/// Scratch space for the top-down steps: a bucket of vertices per constraint.
struct TopDown {
    bucket: Vec<Vec<usize>>,
    fp: Vec<u64>,
    mark: Vec<u32>,
    stamp: u32,
    key: Vec<u64>,
}

impl TopDown {
    fn new(n: usize, nv: usize) -> TopDown {
        TopDown {
            bucket: vec![Vec::new(); n],
            fp: vec![0; n],
            mark: vec![0; n],
            stamp: 0,
            key: (0..nv as u64).map(mix64).collect(),
        }
    }

    /// The facets of every face of `parents` (one level down), filling in the
    /// parents' subfaces (indices into the returned level, not yet in
    /// canonical order).
    #[inline(never)]
    fn facets(&mut self, z: &[&[usize]], parents: &mut [Face]) -> Vec<Face> {
        let mut next: Vec<Face> = Vec::new();
        let mut index: HashMap<u64, SmallVec<[u32; 1]>> = HashMap::default();
        let mut touched: Vec<usize> = Vec::new();
        let mut extra: Vec<usize> = Vec::new();
        let mut subs: Vec<usize> = Vec::new();
        for h in parents.iter_mut() {
            self.stamp += 1;
            let stamp = self.stamp;
            for &c in &h.tight {
                self.mark[c] = stamp;
            }
            touched.clear();
            for &v in &h.vertices {
                let kv = self.key[v];
                for &c in z[v] {
                    if self.mark[c] == stamp {
                        continue;
                    }
                    let b = &mut self.bucket[c];
                    if b.is_empty() {
                        touched.push(c);
                        self.fp[c] = 0;
                    }
                    b.push(v);
                    self.fp[c] = self.fp[c].wrapping_add(kv);
                }
            }
            // group constraints with equal vertex sets
            {
                let (bucket, fp) = (&self.bucket, &self.fp);
                touched.sort_unstable_by(|&a, &b| {
                    fp[a]
                        .cmp(&fp[b])
                        .then_with(|| bucket[a].cmp(&bucket[b]))
                        .then(a.cmp(&b))
                });
            }
            subs.clear();
            let mut i = 0;
            while i < touched.len() {
                let c0 = touched[i];
                let mut j = i + 1;
                while j < touched.len()
                    && self.fp[touched[j]] == self.fp[c0]
                    && self.bucket[touched[j]] == self.bucket[c0]
                {
                    j += 1;
                }
                let g = &self.bucket[c0];
                // maximal: no bucket strictly contains g (such a bucket is one
                // of a constraint tight at any vertex of g)
                let v0 = *g
                    .iter()
                    .min_by_key(|&&v| z[v].len())
                    .expect("buckets are non-empty");
                let maximal = z[v0].iter().all(|&c| {
                    self.mark[c] == stamp
                        || self.bucket[c].len() <= g.len()
                        || !is_subset(g, &self.bucket[c])
                });
                if maximal {
                    let fpv = self.fp[c0];
                    let slot = index.entry(fpv).or_default();
                    let id = match slot.iter().find(|&&k| next[k as usize].vertices == *g) {
                        Some(&k) => k as usize,
                        None => {
                            extra.clear();
                            extra.extend_from_slice(&touched[i..j]);
                            extra.sort_unstable();
                            let tight = merge(&h.tight, &extra);
                            slot.push(next.len() as u32);
                            next.push(Face {
                                vertices: g.clone(),
                                tight,
                                subfaces: Vec::new(),
                            });
                            next.len() - 1
                        }
                    };
                    subs.push(id);
                }
                i = j;
            }
            for &c in &touched {
                self.bucket[c].clear();
            }
            subs.sort_unstable();
            h.subfaces = subs.clone();
        }
        next
    }
}

pub(crate) fn mix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
fn intersect(a: &[usize], b: &[usize]) -> Vec<usize> {
    let mut out = Vec::with_capacity(a.len().min(b.len()));
    intersect_into(a, b, &mut out);
    out
}

fn intersect_into(a: &[usize], b: &[usize], out: &mut Vec<usize>) {
    intersect_with(a, b, |x| out.push(x));
}

fn merge(a: &[usize], b: &[usize]) -> Vec<usize> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        if j == b.len() || (i < a.len() && a[i] < b[j]) {
            out.push(a[i]);
            i += 1;
        } else {
            out.push(b[j]);
            j += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merge_and_subsets() {
        assert_eq!(merge(&[1, 4, 9], &[2, 3, 10]), vec![1, 2, 3, 4, 9, 10]);
        assert!(is_subset(&[2, 9], &[1, 2, 5, 9]));
        assert!(!is_subset(&[2, 8], &[1, 2, 5, 9]));
        assert_eq!(intersect(&[1, 2, 5, 9], &[2, 3, 9]), vec![2, 9]);
    }
}
