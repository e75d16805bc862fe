//! The exact class of a *two-parameter family* of stabbing lines: a 2-face
//! `F` of the polytope lying entirely on the Plücker quadric (paper, section
//! 5, for the case its containment function does not cover).
//!
//! # Which families exist
//!
//! The span `W` of such a face is a 3-dimensional subspace on which `x ⊙ x`
//! vanishes identically (the exact inertia is `(0, 0)`), so every point of `W`
//! is a line and `W` is a maximal isotropic subspace of the Plücker form:
//! either all lines through one point `p`, or all lines in one plane `V`. Its
//! `⊙`-complement is `W` itself, and the constraints tight on `F` (the
//! generators) span that complement: **every generator edge's line belongs to
//! `W`**. Without a lineality line every real point of the polytope is a
//! genuine stabbing line (ARCHITECTURE.md, *which feasible real points are
//! genuine stabbing lines*), and that rules out the point type: a stabbing
//! line through `p` meeting a generator of polygon `k` (whose line passes
//! through `p`) crosses `k`'s plane at `p`, so `p` lies in the closed polygon
//! `k`; strict separation forbids a point common to two closed polygons, and
//! a point of one strictly convex polygon lies on at most two of its edge
//! lines, while a face needs three independent generators; `p` at infinity
//! would make every line of `F` parallel to a polygon's plane. So a family is
//! the set of stabbing lines in a plane `V` holding every generator edge, and
//! `V` is spanned by input points: a generator edge and an endpoint of another
//! generator off its line. No polygon lies in `V` (a line in a hole's plane
//! misses the light), so a polygon `k` with a generator edge has exactly that
//! one edge in `V` and lies on one closed side `s_k = ±1` of it (`orient3d`
//! on input points, exact).
//!
//! # The class
//!
//! Let `ℓ` be a line of `F` in its relative interior, away from the finitely
//! many pencils through crossings of two generator lines. Near `ℓ` the
//! non-generator constraints are strict, so a nearby line stabs the sequence
//! iff, for every polygon `k` with a generator, its crossing `c_k` of `k`'s
//! plane is on the polygon's side of the generator edge, i.e. the signed
//! distance `f` to `V` satisfies `s_k f(c_k) ≥ 0` (near the interior of that
//! edge the polygon's other edges are strict). Along a line, `f` is an affine
//! function of the line's parameter, and a small motion of `ℓ` off `V` (a
//! rotation about an axis in `V` and a translation normal to it) gives any
//! small affine function. The stabbing line crosses the polygons in order,
//! strictly for this `ℓ` (two crossings coincide only on one of the excluded
//! pencils), so a monotone `f` respects the signs exactly when the polygons
//! with `s_k = −1` all come before those with `s_k = +1` (`f` increasing,
//! vanishing between them) or after them (`f` decreasing). A point `X` just
//! off `V` beyond the last hole, at the foot of `ℓ`, is then seen by a nearby
//! stabbing line on the `+` side iff `f` can increase there, and on the `−`
//! side iff it can decrease (the zero of `f` may lie between the last polygon
//! and `X`, so `f ≡` one sign of all-`+` polygons lets both sides be lit). Lit
//! on both sides: **internal**; on one side, or neither (the stabbing lines
//! near `F` all lie in `V`): **penumbral** (the family bounds the lit set).
//! The criterion depends only on the polygons' indices and the exact signs
//! `s_k`, so it is the same for every such `ℓ`, and exact for the `f64` input.
//! It is the pencil criterion of [`crate::swath`] (`pencil_class`) with the
//! two-dimensional family's plane; unlike a pencil, no polygon can straddle
//! `V`.

use crate::kernel::predicates::orient3d;
use crate::kernel::Sign;
use crate::scene::Scene;
use crate::swath::SwathClass;

type V3 = [f64; 3];

/// Three input points spanning the plane `V` that holds every generator
/// edge, or `None` when the generators are not coplanar (not a plane
/// family; see the module documentation) or fewer than two are given.
pub(crate) fn family_plane(scene: &Scene, generators: &[usize]) -> Option<[V3; 3]> {
    let edges = scene.edges();
    let a = &edges[*generators.first()?];
    // every input point: a witness that a point is off the line of `a`
    let all: Vec<V3> = scene.polygons().iter().flatten().copied().collect();
    let off_line = |x: V3| {
        all.iter()
            .any(|&z| orient3d(a.from, a.to, x, z) != Sign::Zero)
    };
    let x = generators[1..]
        .iter()
        .flat_map(|&g| [edges[g].from, edges[g].to])
        .find(|&x| off_line(x))?;
    let plane = [a.from, a.to, x];
    let coplanar = generators.iter().all(|&g| {
        orient3d(plane[0], plane[1], plane[2], edges[g].from) == Sign::Zero
            && orient3d(plane[0], plane[1], plane[2], edges[g].to) == Sign::Zero
    });
    coplanar.then_some(plane)
}

/// The exact class of a two-parameter family with generator edges
/// `generators` (module documentation). `None` if the generators do not lie
/// in one plane `V` or a polygon with a generator is not on one closed side
/// of `V` (neither happens for a 2-face on the quadric of a valid scene
/// without a lineality line).
pub(crate) fn family_class(scene: &Scene, generators: &[usize]) -> Option<SwathClass> {
    let [a, b, c] = family_plane(scene, generators)?;
    let edges = scene.edges();
    let mut polys: Vec<usize> = generators.iter().map(|&g| edges[g].polygon).collect();
    polys.sort_unstable();
    polys.dedup();
    let (mut neg, mut pos) = (Vec::new(), Vec::new());
    for &k in &polys {
        let signs: Vec<Sign> = scene.polygons()[k]
            .iter()
            .map(|&x| orient3d(a, b, c, x))
            .collect();
        match (
            signs.contains(&Sign::Positive),
            signs.contains(&Sign::Negative),
        ) {
            (true, false) => pos.push(k),
            (false, true) => neg.push(k),
            _ => return None,
        }
    }
    Some(order_class(&neg, &pos))
}

/// The class from the polygons on the two sides of `V` (ascending polygon
/// indices): `f` can increase iff every `neg` polygon precedes every `pos`
/// one, decrease iff the reverse; both possible: internal, otherwise
/// penumbral.
fn order_class(neg: &[usize], pos: &[usize]) -> SwathClass {
    let before = |x: &[usize], y: &[usize]| x.iter().all(|&i| y.iter().all(|&j| i < j));
    if before(neg, pos) && before(pos, neg) {
        SwathClass::Internal
    } else {
        SwathClass::Penumbral
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_class_cases() {
        use SwathClass::*;
        // all on one side: the zero of f may lie beyond the last polygon
        assert_eq!(order_class(&[], &[0, 1, 2]), Internal);
        assert_eq!(order_class(&[0, 2], &[]), Internal);
        // one monotone direction only
        assert_eq!(order_class(&[0], &[1, 2]), Penumbral);
        assert_eq!(order_class(&[2], &[0, 1]), Penumbral);
        // alternating: only lines in V
        assert_eq!(order_class(&[1], &[0, 2]), Penumbral);
    }

    #[test]
    fn plane_of_coplanar_generators() {
        // three stacked unit squares: the edges in y = 0 are coplanar
        let sq = |z: f64| vec![[0.0, 0.0, z], [1.0, 0.0, z], [1.0, 1.0, z], [0.0, 1.0, z]];
        let scene = Scene::from_polygons(vec![sq(0.0), sq(1.0), sq(2.0)]).unwrap();
        let in_y0: Vec<usize> = scene
            .edges()
            .iter()
            .filter(|e| e.from[1] == 0.0 && e.to[1] == 0.0)
            .map(|e| e.id)
            .collect();
        assert_eq!(in_y0.len(), 3);
        let p = family_plane(&scene, &in_y0).expect("coplanar");
        assert!(p.iter().all(|x| x[1] == 0.0));
        // every square lies on the side y ≥ 0 of V: lines may cross V after
        // the last square either way, so both sides are lit
        assert_eq!(family_class(&scene, &in_y0), Some(SwathClass::Internal));
        // edges of two different planes are not a family
        let mixed: Vec<usize> = vec![in_y0[0], in_y0[1], scene.polygon_edges(2).start + 1];
        assert!(family_plane(&scene, &mixed).is_none());
        assert!(family_class(&scene, &mixed).is_none());
    }
}
