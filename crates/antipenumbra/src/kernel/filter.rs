//! Floating-point filters with derived error bounds.
//!
//! # Rows
//! A Plücker hyperplane row of an edge through `f64` points is computed with
//! error-free transformations (`fma`), giving `ã` and a magnitude `M ≥ |ã|` with
//! `|ã − a| ≤ u·M` entrywise (`u = 2⁻⁵³`): for `a = p·q − r·s`,
//! `M = 2|ã|(1+4u) + 4u(|pq| + |rs|)` (see [`row`]); for `a = p − q`, `M = |ã|`.
//!
//! # Minors and the sign test
//! A ray is the generalised cross product of `d − 1` rows, computed by Laplace
//! expansion; alongside we compute the same expansion on the magnitudes (the
//! permanent `P`). By induction on the size `k` of a minor, its computed value is
//! within `θ_k · P` of the exact minor with `θ_1 = u` and
//! `θ_k = θ_{k−1} + u + γ_k (1 + θ_{k−1})`, `γ_k = k u / (1 − k u)`, so
//! `θ_6 < 27u`. A sign test `h · r` is one more Laplace level, so it is within
//! `θ_6 · Σ M_h,j P_j` of the exact value. [`sign_dot`] uses the bound
//! `K · Σ M_h,j P_j + 2⁻¹⁰⁰⁰` with `K = 2⁻⁴⁵ > 256u`, which also covers the
//! rounding of the bound itself and of `P`; the absolute term covers gradual
//! underflow (callers make sure no input is below `2⁻²⁰⁰` after scaling, so
//! products of inputs never underflow, and nothing overflows). When `|h · r|` is
//! not above the bound the filter declines and the caller decides exactly.
//!
//! # Balls
//! [`Ball`] is midpoint–radius arithmetic with every radius rounded outward, for
//! the secondary predicates (quadric forms at rays, discriminants).

use super::predicates::Sign;

const U: f64 = 1.0 / 9007199254740992.0; // 2^-53
/// Relative bound of a Laplace-expanded determinant of size ≤ 6 against its
/// permanent of magnitudes (with a wide margin).
pub const K: f64 = 1.0 / 35184372088832.0; // 2^-45
/// Absolute allowance for gradual underflow.
pub const TINY: f64 = 9.332636185032189e-302; // 2^-1000

/// `a·b − c·d` with a magnitude bound: returns `(ã, M)` with `|ã − exact| ≤ u·M`.
#[inline]
pub fn prod_diff(a: f64, b: f64, c: f64, d: f64) -> (f64, f64) {
    let p1 = a * b;
    let e1 = a.mul_add(b, -p1);
    let p2 = c * d;
    let e2 = c.mul_add(d, -p2);
    let v = (p1 - p2) + (e1 - e2);
    let m = 2.000_000_1 * v.abs() + 4.0 * U * (p1.abs() + p2.abs());
    (v, m)
}

/// The approximate hyperplane row `J Π(a→b)` and its magnitudes.
pub fn row(p: [f64; 3], q: [f64; 3]) -> ([f64; 6], [f64; 6]) {
    let (pi0, m0) = prod_diff(p[0], q[1], q[0], p[1]);
    let (pi1, m1) = prod_diff(p[0], q[2], q[0], p[2]);
    let (pi3, m3) = prod_diff(p[1], q[2], q[1], p[2]);
    let pi2 = p[0] - q[0];
    let pi4 = p[2] - q[2];
    let pi5 = q[1] - p[1];
    (
        [pi4, pi5, pi3, pi2, pi0, pi1],
        [pi4.abs(), pi5.abs(), m3, pi2.abs(), m0, m1],
    )
}

/// The generalised cross product of `d − 1` approximate rows (see
/// [`super::exact::cross`]) and the matching permanents of magnitudes.
pub fn cross(rows: &[&[f64; 6]], mags: &[&[f64; 6]], d: usize) -> ([f64; 6], [f64; 6]) {
    debug_assert!(rows.len() + 1 == d && (2..=6).contains(&d));
    // the two sizes the double description uses, with every loop bound a
    // constant (fully unrolled; the same operations in the same order)
    match d {
        6 => cross6(rows, mags),
        5 => cross5(rows, mags),
        _ => cross_tables(rows, mags, d),
    }
}

/// [`cross`] by the expansion tables, for any `d`.
fn cross_tables(rows: &[&[f64; 6]], mags: &[&[f64; 6]], d: usize) -> ([f64; 6], [f64; 6]) {
    let tab = &TABLES[d];
    let k = d - 1;
    // Dense minors of the bottom rows: level t holds all t-subsets of columns.
    let mut val = [[0.0f64; 20]; 2];
    let mut per = [[0.0f64; 20]; 2];
    val[1][..d].copy_from_slice(&rows[k - 1][..d]);
    per[1][..d].copy_from_slice(&mags[k - 1][..d]);
    for t in 2..=k {
        let (r, m) = (rows[k - t], mags[k - t]);
        let [a, b] = &mut val;
        let [pa, pb] = &mut per;
        let (cur, prev, pcur, pprev) = if t % 2 == 0 {
            (a, &*b, pa, &*pb)
        } else {
            (b, &*a, pb, &*pa)
        };
        let lv = &tab.levels[t];
        match t {
            2 => level::<2>(lv, r, m, prev, pprev, cur, pcur),
            3 => level::<3>(lv, r, m, prev, pprev, cur, pcur),
            4 => level::<4>(lv, r, m, prev, pprev, cur, pcur),
            _ => level::<5>(lv, r, m, prev, pprev, cur, pcur),
        }
    }
    // The last level holds the (d−1)-subsets; subset i omits column omit[i].
    let last = k % 2;
    let mut out = [0.0; 6];
    let mut perm = [0.0; 6];
    for i in 0..d {
        let j = tab.omit[i] as usize;
        let v = val[last][i];
        out[j] = if (d - 1 + j) % 2 == 0 { v } else { -v };
        perm[j] = per[last][i];
    }
    (out, perm)
}

/// [`cross`] for `d = 6`, written out (generated from the expansion
/// tables: the same operations in the same order as the general loop).
fn cross6(rows: &[&[f64; 6]], mags: &[&[f64; 6]]) -> ([f64; 6], [f64; 6]) {
    let (r, m) = (rows[4], mags[4]);
    let v1 = [r[0], r[1], r[2], r[3], r[4], r[5]];
    let p1 = [m[0], m[1], m[2], m[3], m[4], m[5]];
    let (r, m) = (rows[3], mags[3]);
    let v2 = [
        ((0.0 + r[0] * v1[1]) - r[1] * v1[0]),
        ((0.0 + r[0] * v1[2]) - r[2] * v1[0]),
        ((0.0 + r[1] * v1[2]) - r[2] * v1[1]),
        ((0.0 + r[0] * v1[3]) - r[3] * v1[0]),
        ((0.0 + r[1] * v1[3]) - r[3] * v1[1]),
        ((0.0 + r[2] * v1[3]) - r[3] * v1[2]),
        ((0.0 + r[0] * v1[4]) - r[4] * v1[0]),
        ((0.0 + r[1] * v1[4]) - r[4] * v1[1]),
        ((0.0 + r[2] * v1[4]) - r[4] * v1[2]),
        ((0.0 + r[3] * v1[4]) - r[4] * v1[3]),
        ((0.0 + r[0] * v1[5]) - r[5] * v1[0]),
        ((0.0 + r[1] * v1[5]) - r[5] * v1[1]),
        ((0.0 + r[2] * v1[5]) - r[5] * v1[2]),
        ((0.0 + r[3] * v1[5]) - r[5] * v1[3]),
        ((0.0 + r[4] * v1[5]) - r[5] * v1[4]),
    ];
    let p2 = [
        ((0.0 + m[0] * p1[1]) + m[1] * p1[0]),
        ((0.0 + m[0] * p1[2]) + m[2] * p1[0]),
        ((0.0 + m[1] * p1[2]) + m[2] * p1[1]),
        ((0.0 + m[0] * p1[3]) + m[3] * p1[0]),
        ((0.0 + m[1] * p1[3]) + m[3] * p1[1]),
        ((0.0 + m[2] * p1[3]) + m[3] * p1[2]),
        ((0.0 + m[0] * p1[4]) + m[4] * p1[0]),
        ((0.0 + m[1] * p1[4]) + m[4] * p1[1]),
        ((0.0 + m[2] * p1[4]) + m[4] * p1[2]),
        ((0.0 + m[3] * p1[4]) + m[4] * p1[3]),
        ((0.0 + m[0] * p1[5]) + m[5] * p1[0]),
        ((0.0 + m[1] * p1[5]) + m[5] * p1[1]),
        ((0.0 + m[2] * p1[5]) + m[5] * p1[2]),
        ((0.0 + m[3] * p1[5]) + m[5] * p1[3]),
        ((0.0 + m[4] * p1[5]) + m[5] * p1[4]),
    ];
    let (r, m) = (rows[2], mags[2]);
    let v3 = [
        (((0.0 + r[0] * v2[2]) - r[1] * v2[1]) + r[2] * v2[0]),
        (((0.0 + r[0] * v2[4]) - r[1] * v2[3]) + r[3] * v2[0]),
        (((0.0 + r[0] * v2[5]) - r[2] * v2[3]) + r[3] * v2[1]),
        (((0.0 + r[1] * v2[5]) - r[2] * v2[4]) + r[3] * v2[2]),
        (((0.0 + r[0] * v2[7]) - r[1] * v2[6]) + r[4] * v2[0]),
        (((0.0 + r[0] * v2[8]) - r[2] * v2[6]) + r[4] * v2[1]),
        (((0.0 + r[1] * v2[8]) - r[2] * v2[7]) + r[4] * v2[2]),
        (((0.0 + r[0] * v2[9]) - r[3] * v2[6]) + r[4] * v2[3]),
        (((0.0 + r[1] * v2[9]) - r[3] * v2[7]) + r[4] * v2[4]),
        (((0.0 + r[2] * v2[9]) - r[3] * v2[8]) + r[4] * v2[5]),
        (((0.0 + r[0] * v2[11]) - r[1] * v2[10]) + r[5] * v2[0]),
        (((0.0 + r[0] * v2[12]) - r[2] * v2[10]) + r[5] * v2[1]),
        (((0.0 + r[1] * v2[12]) - r[2] * v2[11]) + r[5] * v2[2]),
        (((0.0 + r[0] * v2[13]) - r[3] * v2[10]) + r[5] * v2[3]),
        (((0.0 + r[1] * v2[13]) - r[3] * v2[11]) + r[5] * v2[4]),
        (((0.0 + r[2] * v2[13]) - r[3] * v2[12]) + r[5] * v2[5]),
        (((0.0 + r[0] * v2[14]) - r[4] * v2[10]) + r[5] * v2[6]),
        (((0.0 + r[1] * v2[14]) - r[4] * v2[11]) + r[5] * v2[7]),
        (((0.0 + r[2] * v2[14]) - r[4] * v2[12]) + r[5] * v2[8]),
        (((0.0 + r[3] * v2[14]) - r[4] * v2[13]) + r[5] * v2[9]),
    ];
    let p3 = [
        (((0.0 + m[0] * p2[2]) + m[1] * p2[1]) + m[2] * p2[0]),
        (((0.0 + m[0] * p2[4]) + m[1] * p2[3]) + m[3] * p2[0]),
        (((0.0 + m[0] * p2[5]) + m[2] * p2[3]) + m[3] * p2[1]),
        (((0.0 + m[1] * p2[5]) + m[2] * p2[4]) + m[3] * p2[2]),
        (((0.0 + m[0] * p2[7]) + m[1] * p2[6]) + m[4] * p2[0]),
        (((0.0 + m[0] * p2[8]) + m[2] * p2[6]) + m[4] * p2[1]),
        (((0.0 + m[1] * p2[8]) + m[2] * p2[7]) + m[4] * p2[2]),
        (((0.0 + m[0] * p2[9]) + m[3] * p2[6]) + m[4] * p2[3]),
        (((0.0 + m[1] * p2[9]) + m[3] * p2[7]) + m[4] * p2[4]),
        (((0.0 + m[2] * p2[9]) + m[3] * p2[8]) + m[4] * p2[5]),
        (((0.0 + m[0] * p2[11]) + m[1] * p2[10]) + m[5] * p2[0]),
        (((0.0 + m[0] * p2[12]) + m[2] * p2[10]) + m[5] * p2[1]),
        (((0.0 + m[1] * p2[12]) + m[2] * p2[11]) + m[5] * p2[2]),
        (((0.0 + m[0] * p2[13]) + m[3] * p2[10]) + m[5] * p2[3]),
        (((0.0 + m[1] * p2[13]) + m[3] * p2[11]) + m[5] * p2[4]),
        (((0.0 + m[2] * p2[13]) + m[3] * p2[12]) + m[5] * p2[5]),
        (((0.0 + m[0] * p2[14]) + m[4] * p2[10]) + m[5] * p2[6]),
        (((0.0 + m[1] * p2[14]) + m[4] * p2[11]) + m[5] * p2[7]),
        (((0.0 + m[2] * p2[14]) + m[4] * p2[12]) + m[5] * p2[8]),
        (((0.0 + m[3] * p2[14]) + m[4] * p2[13]) + m[5] * p2[9]),
    ];
    let (r, m) = (rows[1], mags[1]);
    let v4 = [
        ((((0.0 + r[0] * v3[3]) - r[1] * v3[2]) + r[2] * v3[1]) - r[3] * v3[0]),
        ((((0.0 + r[0] * v3[6]) - r[1] * v3[5]) + r[2] * v3[4]) - r[4] * v3[0]),
        ((((0.0 + r[0] * v3[8]) - r[1] * v3[7]) + r[3] * v3[4]) - r[4] * v3[1]),
        ((((0.0 + r[0] * v3[9]) - r[2] * v3[7]) + r[3] * v3[5]) - r[4] * v3[2]),
        ((((0.0 + r[1] * v3[9]) - r[2] * v3[8]) + r[3] * v3[6]) - r[4] * v3[3]),
        ((((0.0 + r[0] * v3[12]) - r[1] * v3[11]) + r[2] * v3[10]) - r[5] * v3[0]),
        ((((0.0 + r[0] * v3[14]) - r[1] * v3[13]) + r[3] * v3[10]) - r[5] * v3[1]),
        ((((0.0 + r[0] * v3[15]) - r[2] * v3[13]) + r[3] * v3[11]) - r[5] * v3[2]),
        ((((0.0 + r[1] * v3[15]) - r[2] * v3[14]) + r[3] * v3[12]) - r[5] * v3[3]),
        ((((0.0 + r[0] * v3[17]) - r[1] * v3[16]) + r[4] * v3[10]) - r[5] * v3[4]),
        ((((0.0 + r[0] * v3[18]) - r[2] * v3[16]) + r[4] * v3[11]) - r[5] * v3[5]),
        ((((0.0 + r[1] * v3[18]) - r[2] * v3[17]) + r[4] * v3[12]) - r[5] * v3[6]),
        ((((0.0 + r[0] * v3[19]) - r[3] * v3[16]) + r[4] * v3[13]) - r[5] * v3[7]),
        ((((0.0 + r[1] * v3[19]) - r[3] * v3[17]) + r[4] * v3[14]) - r[5] * v3[8]),
        ((((0.0 + r[2] * v3[19]) - r[3] * v3[18]) + r[4] * v3[15]) - r[5] * v3[9]),
    ];
    let p4 = [
        ((((0.0 + m[0] * p3[3]) + m[1] * p3[2]) + m[2] * p3[1]) + m[3] * p3[0]),
        ((((0.0 + m[0] * p3[6]) + m[1] * p3[5]) + m[2] * p3[4]) + m[4] * p3[0]),
        ((((0.0 + m[0] * p3[8]) + m[1] * p3[7]) + m[3] * p3[4]) + m[4] * p3[1]),
        ((((0.0 + m[0] * p3[9]) + m[2] * p3[7]) + m[3] * p3[5]) + m[4] * p3[2]),
        ((((0.0 + m[1] * p3[9]) + m[2] * p3[8]) + m[3] * p3[6]) + m[4] * p3[3]),
        ((((0.0 + m[0] * p3[12]) + m[1] * p3[11]) + m[2] * p3[10]) + m[5] * p3[0]),
        ((((0.0 + m[0] * p3[14]) + m[1] * p3[13]) + m[3] * p3[10]) + m[5] * p3[1]),
        ((((0.0 + m[0] * p3[15]) + m[2] * p3[13]) + m[3] * p3[11]) + m[5] * p3[2]),
        ((((0.0 + m[1] * p3[15]) + m[2] * p3[14]) + m[3] * p3[12]) + m[5] * p3[3]),
        ((((0.0 + m[0] * p3[17]) + m[1] * p3[16]) + m[4] * p3[10]) + m[5] * p3[4]),
        ((((0.0 + m[0] * p3[18]) + m[2] * p3[16]) + m[4] * p3[11]) + m[5] * p3[5]),
        ((((0.0 + m[1] * p3[18]) + m[2] * p3[17]) + m[4] * p3[12]) + m[5] * p3[6]),
        ((((0.0 + m[0] * p3[19]) + m[3] * p3[16]) + m[4] * p3[13]) + m[5] * p3[7]),
        ((((0.0 + m[1] * p3[19]) + m[3] * p3[17]) + m[4] * p3[14]) + m[5] * p3[8]),
        ((((0.0 + m[2] * p3[19]) + m[3] * p3[18]) + m[4] * p3[15]) + m[5] * p3[9]),
    ];
    let (r, m) = (rows[0], mags[0]);
    let v5 = [
        (((((0.0 + r[0] * v4[4]) - r[1] * v4[3]) + r[2] * v4[2]) - r[3] * v4[1]) + r[4] * v4[0]),
        (((((0.0 + r[0] * v4[8]) - r[1] * v4[7]) + r[2] * v4[6]) - r[3] * v4[5]) + r[5] * v4[0]),
        (((((0.0 + r[0] * v4[11]) - r[1] * v4[10]) + r[2] * v4[9]) - r[4] * v4[5]) + r[5] * v4[1]),
        (((((0.0 + r[0] * v4[13]) - r[1] * v4[12]) + r[3] * v4[9]) - r[4] * v4[6]) + r[5] * v4[2]),
        (((((0.0 + r[0] * v4[14]) - r[2] * v4[12]) + r[3] * v4[10]) - r[4] * v4[7]) + r[5] * v4[3]),
        (((((0.0 + r[1] * v4[14]) - r[2] * v4[13]) + r[3] * v4[11]) - r[4] * v4[8]) + r[5] * v4[4]),
    ];
    let p5 = [
        (((((0.0 + m[0] * p4[4]) + m[1] * p4[3]) + m[2] * p4[2]) + m[3] * p4[1]) + m[4] * p4[0]),
        (((((0.0 + m[0] * p4[8]) + m[1] * p4[7]) + m[2] * p4[6]) + m[3] * p4[5]) + m[5] * p4[0]),
        (((((0.0 + m[0] * p4[11]) + m[1] * p4[10]) + m[2] * p4[9]) + m[4] * p4[5]) + m[5] * p4[1]),
        (((((0.0 + m[0] * p4[13]) + m[1] * p4[12]) + m[3] * p4[9]) + m[4] * p4[6]) + m[5] * p4[2]),
        (((((0.0 + m[0] * p4[14]) + m[2] * p4[12]) + m[3] * p4[10]) + m[4] * p4[7]) + m[5] * p4[3]),
        (((((0.0 + m[1] * p4[14]) + m[2] * p4[13]) + m[3] * p4[11]) + m[4] * p4[8]) + m[5] * p4[4]),
    ];
    (
        [-v5[5], v5[4], -v5[3], v5[2], -v5[1], v5[0]],
        [p5[5], p5[4], p5[3], p5[2], p5[1], p5[0]],
    )
}

/// [`cross`] for `d = 5`, written out (generated from the expansion
/// tables: the same operations in the same order as the general loop).
fn cross5(rows: &[&[f64; 6]], mags: &[&[f64; 6]]) -> ([f64; 6], [f64; 6]) {
    let (r, m) = (rows[3], mags[3]);
    let v1 = [r[0], r[1], r[2], r[3], r[4]];
    let p1 = [m[0], m[1], m[2], m[3], m[4]];
    let (r, m) = (rows[2], mags[2]);
    let v2 = [
        ((0.0 + r[0] * v1[1]) - r[1] * v1[0]),
        ((0.0 + r[0] * v1[2]) - r[2] * v1[0]),
        ((0.0 + r[1] * v1[2]) - r[2] * v1[1]),
        ((0.0 + r[0] * v1[3]) - r[3] * v1[0]),
        ((0.0 + r[1] * v1[3]) - r[3] * v1[1]),
        ((0.0 + r[2] * v1[3]) - r[3] * v1[2]),
        ((0.0 + r[0] * v1[4]) - r[4] * v1[0]),
        ((0.0 + r[1] * v1[4]) - r[4] * v1[1]),
        ((0.0 + r[2] * v1[4]) - r[4] * v1[2]),
        ((0.0 + r[3] * v1[4]) - r[4] * v1[3]),
    ];
    let p2 = [
        ((0.0 + m[0] * p1[1]) + m[1] * p1[0]),
        ((0.0 + m[0] * p1[2]) + m[2] * p1[0]),
        ((0.0 + m[1] * p1[2]) + m[2] * p1[1]),
        ((0.0 + m[0] * p1[3]) + m[3] * p1[0]),
        ((0.0 + m[1] * p1[3]) + m[3] * p1[1]),
        ((0.0 + m[2] * p1[3]) + m[3] * p1[2]),
        ((0.0 + m[0] * p1[4]) + m[4] * p1[0]),
        ((0.0 + m[1] * p1[4]) + m[4] * p1[1]),
        ((0.0 + m[2] * p1[4]) + m[4] * p1[2]),
        ((0.0 + m[3] * p1[4]) + m[4] * p1[3]),
    ];
    let (r, m) = (rows[1], mags[1]);
    let v3 = [
        (((0.0 + r[0] * v2[2]) - r[1] * v2[1]) + r[2] * v2[0]),
        (((0.0 + r[0] * v2[4]) - r[1] * v2[3]) + r[3] * v2[0]),
        (((0.0 + r[0] * v2[5]) - r[2] * v2[3]) + r[3] * v2[1]),
        (((0.0 + r[1] * v2[5]) - r[2] * v2[4]) + r[3] * v2[2]),
        (((0.0 + r[0] * v2[7]) - r[1] * v2[6]) + r[4] * v2[0]),
        (((0.0 + r[0] * v2[8]) - r[2] * v2[6]) + r[4] * v2[1]),
        (((0.0 + r[1] * v2[8]) - r[2] * v2[7]) + r[4] * v2[2]),
        (((0.0 + r[0] * v2[9]) - r[3] * v2[6]) + r[4] * v2[3]),
        (((0.0 + r[1] * v2[9]) - r[3] * v2[7]) + r[4] * v2[4]),
        (((0.0 + r[2] * v2[9]) - r[3] * v2[8]) + r[4] * v2[5]),
    ];
    let p3 = [
        (((0.0 + m[0] * p2[2]) + m[1] * p2[1]) + m[2] * p2[0]),
        (((0.0 + m[0] * p2[4]) + m[1] * p2[3]) + m[3] * p2[0]),
        (((0.0 + m[0] * p2[5]) + m[2] * p2[3]) + m[3] * p2[1]),
        (((0.0 + m[1] * p2[5]) + m[2] * p2[4]) + m[3] * p2[2]),
        (((0.0 + m[0] * p2[7]) + m[1] * p2[6]) + m[4] * p2[0]),
        (((0.0 + m[0] * p2[8]) + m[2] * p2[6]) + m[4] * p2[1]),
        (((0.0 + m[1] * p2[8]) + m[2] * p2[7]) + m[4] * p2[2]),
        (((0.0 + m[0] * p2[9]) + m[3] * p2[6]) + m[4] * p2[3]),
        (((0.0 + m[1] * p2[9]) + m[3] * p2[7]) + m[4] * p2[4]),
        (((0.0 + m[2] * p2[9]) + m[3] * p2[8]) + m[4] * p2[5]),
    ];
    let (r, m) = (rows[0], mags[0]);
    let v4 = [
        ((((0.0 + r[0] * v3[3]) - r[1] * v3[2]) + r[2] * v3[1]) - r[3] * v3[0]),
        ((((0.0 + r[0] * v3[6]) - r[1] * v3[5]) + r[2] * v3[4]) - r[4] * v3[0]),
        ((((0.0 + r[0] * v3[8]) - r[1] * v3[7]) + r[3] * v3[4]) - r[4] * v3[1]),
        ((((0.0 + r[0] * v3[9]) - r[2] * v3[7]) + r[3] * v3[5]) - r[4] * v3[2]),
        ((((0.0 + r[1] * v3[9]) - r[2] * v3[8]) + r[3] * v3[6]) - r[4] * v3[3]),
    ];
    let p4 = [
        ((((0.0 + m[0] * p3[3]) + m[1] * p3[2]) + m[2] * p3[1]) + m[3] * p3[0]),
        ((((0.0 + m[0] * p3[6]) + m[1] * p3[5]) + m[2] * p3[4]) + m[4] * p3[0]),
        ((((0.0 + m[0] * p3[8]) + m[1] * p3[7]) + m[3] * p3[4]) + m[4] * p3[1]),
        ((((0.0 + m[0] * p3[9]) + m[2] * p3[7]) + m[3] * p3[5]) + m[4] * p3[2]),
        ((((0.0 + m[1] * p3[9]) + m[2] * p3[8]) + m[3] * p3[6]) + m[4] * p3[3]),
    ];
    (
        [v4[4], -v4[3], v4[2], -v4[1], v4[0], 0.0],
        [p4[4], p4[3], p4[2], p4[1], p4[0], 0.0],
    )
}

#[inline(always)]
fn level<const T: usize>(
    lv: &Level,
    r: &[f64; 6],
    m: &[f64; 6],
    prev: &[f64; 20],
    pprev: &[f64; 20],
    cur: &mut [f64; 20],
    pcur: &mut [f64; 20],
) {
    for i in 0..lv.count.min(20) {
        let terms = &lv.terms[i];
        let mut acc = 0.0;
        let mut pacc = 0.0;
        for (p, &(c, sub)) in terms.iter().enumerate().take(T) {
            let (c, sub) = (c as usize % 6, sub as usize % 20);
            let term = r[c] * prev[sub];
            acc = if p % 2 == 0 { acc + term } else { acc - term };
            pacc += m[c] * pprev[sub];
        }
        cur[i] = acc;
        pcur[i] = pacc;
    }
}

/// Expansion tables for the minors of a `(d−1) × d` matrix.
struct Tables {
    levels: [Level; 7],
    omit: [u8; 6],
}

#[derive(Clone, Copy)]
struct Level {
    count: usize,
    /// For subset i (lexicographic by mask): (column, index of the subset
    /// without that column one level down), columns ascending.
    terms: [[(u8, u8); 6]; 20],
}

const fn subset_index(d: usize, mask: usize) -> usize {
    // position of `mask` among the masks of d bits with the same popcount,
    // in increasing order
    let t = mask.count_ones();
    let mut i = 0;
    let mut m = 0;
    while m < mask {
        if m.count_ones() == t {
            i += 1;
        }
        m += 1;
    }
    let _ = d;
    i
}

const fn tables(d: usize) -> Tables {
    let mut levels = [Level {
        count: 0,
        terms: [[(0, 0); 6]; 20],
    }; 7];
    let mut t = 1;
    while t <= d {
        let mut n = 0;
        let mut mask: usize = 0;
        while mask < (1 << d) {
            if mask.count_ones() as usize == t {
                let mut p = 0;
                let mut c = 0;
                while c < d {
                    if mask & (1 << c) != 0 {
                        levels[t].terms[n][p] = (c as u8, subset_index(d, mask & !(1 << c)) as u8);
                        p += 1;
                    }
                    c += 1;
                }
                n += 1;
            }
            mask += 1;
        }
        levels[t].count = n;
        t += 1;
    }
    let mut omit = [0u8; 6];
    if d >= 1 {
        let mut mask: usize = 0;
        let mut n = 0;
        while mask < (1 << d) {
            if mask.count_ones() as usize == d - 1 {
                let mut c = 0;
                while c < d {
                    if mask & (1 << c) == 0 {
                        omit[n] = c as u8;
                    }
                    c += 1;
                }
                n += 1;
            }
            mask += 1;
        }
    }
    Tables { levels, omit }
}

static TABLES: [Tables; 7] = [
    tables(0),
    tables(1),
    tables(2),
    tables(3),
    tables(4),
    tables(5),
    tables(6),
];

/// The sign of a computed value `v` known to within `bound` of the exact
/// one; `None` when `|v| ≤ bound`.
#[inline(always)]
pub(crate) fn beyond(v: f64, bound: f64) -> Option<Sign> {
    if v > bound {
        Some(Sign::Positive)
    } else if v < -bound {
        Some(Sign::Negative)
    } else {
        None
    }
}

/// The filtered sign of `h · r` for a row `h` (magnitudes `hm`) and a ray `r`
/// with permanents `rp`, over the first `d` coordinates. `None`: undecided.
#[inline]
pub fn sign_dot(
    h: &[f64; 6],
    hm: &[f64; 6],
    r: &[f64; 6],
    rp: &[f64; 6],
    d: usize,
) -> Option<Sign> {
    let mut v = 0.0;
    let mut b = 0.0;
    for j in 0..d {
        v += h[j] * r[j];
        b += hm[j] * rp[j];
    }
    let bound = K * b + TINY;
    beyond(v, bound)
}

/// The filtered sign of `h · r` for a row `(h̃, M)` (`|h̃ − c h| ≤ u·M`
/// entrywise for some `c > 0`, `M ≥ |h̃|`, no non-zero entry of `h̃` below
/// `2⁻²⁰⁰`) and the rounding `r̂` of an exact vector `r` scaled by a power
/// of two (`|r̂_j − s r_j| ≤ 2⁻⁵² |s r_j| + 2⁻¹⁰⁰⁰`, `s > 0`, every
/// `|r̂_j| ≤ 2`). `None`: undecided.
///
/// The computed sum differs from `c s (h · r)` by at most
/// `Σ (u M_j |s r_j| + |h̃_j| |s r_j − r̂_j|)` plus the rounding of six
/// products and five sums, `γ₆ Σ |h̃_j r̂_j|`; with `|s r_j| ≤ |r̂_j|(1 + 3u)
/// + 2⁻¹⁰⁰⁰` that is below `12u Σ M_j |r̂_j| + 2⁻⁹⁹⁹ Σ M_j`. The test uses
/// `2⁻⁴⁸ > 32u` for the factor (covering the rounding of the bound) and
/// `10⁻²⁹⁸ > 2⁻⁹⁹⁰` for the absolute term.
#[inline]
pub fn sign_dot_fine(h: &[f64; 6], hm: &[f64; 6], r: &[f64; 6]) -> Option<Sign> {
    const F: f64 = 1.0 / 281474976710656.0; // 2^-48
    const A: f64 = 1.0e-298; // about 2^-989.9
    let mut v = 0.0;
    let mut b = 0.0;
    let mut m = 0.0;
    for j in 0..6 {
        v += h[j] * r[j];
        b += hm[j] * r[j].abs();
        m += hm[j];
    }
    let bound = F * b + A * m;
    beyond(v, bound)
}

/// Double-double arithmetic for the second filter tier of the cone's
/// signs ([`cross6_dd`], [`sign_dot_dd`]).
///
/// A value is a pair `(hi, lo)` standing for `hi + lo`. The operations are
/// the accurate algorithms of Joldes, Muller and Popescu ("Tight and
/// rigorous error bounds for basic building blocks of double-word
/// arithmetic", ACM TOMS 2017): `add` (their Algorithm 6, relative error
/// below `3u²/(1 − 4u)`) and `mul` (Algorithm 12, below `5u²`); both are
/// within `ε = 2⁻¹⁰³` of the exact result in the absence of underflow.
mod dd {
    pub type Dd = (f64, f64);

    #[inline(always)]
    fn two_sum(a: f64, b: f64) -> Dd {
        let s = a + b;
        let bb = s - a;
        (s, (a - (s - bb)) + (b - bb))
    }

    #[inline(always)]
    fn fast_two_sum(a: f64, b: f64) -> Dd {
        let s = a + b;
        (s, b - (s - a))
    }

    #[inline(always)]
    pub fn add(x: Dd, y: Dd) -> Dd {
        let (sh, sl) = two_sum(x.0, y.0);
        let (th, tl) = two_sum(x.1, y.1);
        let c = sl + th;
        let (vh, vl) = fast_two_sum(sh, c);
        let w = tl + vl;
        fast_two_sum(vh, w)
    }

    #[inline(always)]
    pub fn neg(x: Dd) -> Dd {
        (-x.0, -x.1)
    }

    #[inline(always)]
    pub fn mul(x: Dd, y: Dd) -> Dd {
        let ch = x.0 * y.0;
        let cl1 = x.0.mul_add(y.0, -ch);
        let tl0 = x.1 * y.1;
        let tl1 = x.0.mul_add(y.1, tl0);
        let cl2 = x.1.mul_add(y.0, tl1);
        fast_two_sum(ch, cl1 + cl2)
    }
}

/// Relative bound of a double-double Laplace expansion of size ≤ 7 against
/// the permanent of magnitudes (see [`cross6_dd`]).
pub const K_DD: f64 = 1.0 / 1237940039285380274899124224.0; // 2^-90

/// Absolute allowance of the double-double tier for underflow.
pub const TINY_DD: f64 = 1.0e-270; // about 2^-897

/// The generalised cross product of five rows given as double-double
/// values `(hi, lo)` ([`cross`] for `d = 6`, by the same expansion).
///
/// If every input is within `2⁻¹⁰⁴ M` of an exact row scaled by a positive
/// factor (`M` the magnitudes given to [`cross`]), the induction of the
/// module documentation with `u` replaced by `ε = 2⁻¹⁰³` (each product
/// and each sum of the expansion is one double-double operation) puts every
/// computed minor of size `k` within `θ_k P` of the exact one, `θ_1 =
/// 2⁻¹⁰⁴`, `θ_k = θ_(k−1) + ε + γ_k (1 + θ_(k−1))`: `θ_6 < 27ε`, and one more
/// level for a sign test `θ_7 < 35ε < 2⁻⁹⁷`. [`sign_dot_dd`] uses
/// `K_DD = 2⁻⁹⁰`, which also covers the `f64` rounding of the permanents,
/// and `TINY_DD` for underflow (inputs are at least `2⁻²⁰⁰`, so only the
/// low words and products far below every input can underflow, each by at
/// most `2⁻¹⁰⁷⁴`).
pub fn cross6_dd(hi: &[&[f64; 6]; 5], lo: &[&[f64; 6]; 5]) -> [dd::Dd; 6] {
    with_fma(
        #[inline(always)]
        || cross6_dd_in(hi, lo),
    )
}

/// Runs `f` compiled with the FMA instructions when the processor has
/// them: `f64::mul_add` (the exact low word of a product, in [`dd`]) is
/// then one instruction instead of a call into the library's `fma`.
/// Correctly rounded either way, so both give the same bits. `f` should
/// be `#[inline(always)]` so that its body is compiled into each branch.
#[inline(always)]
fn with_fma<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        #[target_feature(enable = "fma")]
        unsafe fn run<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        // SAFETY: the processor has the FMA instructions.
        return unsafe { run(f) };
    }
    f()
}

/// The body of [`cross6_dd`].
#[inline(always)]
fn cross6_dd_in(hi: &[&[f64; 6]; 5], lo: &[&[f64; 6]; 5]) -> [dd::Dd; 6] {
    let tab = &TABLES[6];
    let mut val = [[(0.0f64, 0.0f64); 20]; 2];
    for c in 0..6 {
        val[1][c] = (hi[4][c], lo[4][c]);
    }
    for t in 2..=5 {
        let r = 5 - t;
        let [a, b] = &mut val;
        let (prev, cur) = if t % 2 == 0 { (&*b, a) } else { (&*a, b) };
        let lv = &tab.levels[t];
        match t {
            2 => level_dd::<2>(lv, hi[r], lo[r], prev, cur),
            3 => level_dd::<3>(lv, hi[r], lo[r], prev, cur),
            4 => level_dd::<4>(lv, hi[r], lo[r], prev, cur),
            _ => level_dd::<5>(lv, hi[r], lo[r], prev, cur),
        }
    }
    let mut out = [(0.0, 0.0); 6];
    for (&j, &v) in tab.omit.iter().zip(&val[1]) {
        let j = j as usize;
        out[j] = if (5 + j) % 2 == 0 { v } else { dd::neg(v) };
    }
    out
}

/// One level of [`cross6_dd`]: the minors of size `T` from those of size
/// `T − 1` and the row `(hi, lo)`.
#[inline(always)]
fn level_dd<const T: usize>(
    lv: &Level,
    hi: &[f64; 6],
    lo: &[f64; 6],
    prev: &[dd::Dd; 20],
    cur: &mut [dd::Dd; 20],
) {
    let n = lv.count.min(20);
    for (terms, out) in lv.terms.iter().zip(cur.iter_mut()).take(n) {
        let (c, sub) = (terms[0].0 as usize % 6, terms[0].1 as usize % 20);
        let mut acc = dd::mul((hi[c], lo[c]), prev[sub]);
        for (p, &(c, sub)) in terms.iter().enumerate().take(T).skip(1) {
            let (c, sub) = (c as usize % 6, sub as usize % 20);
            let term = dd::mul((hi[c], lo[c]), prev[sub]);
            acc = dd::add(acc, if p % 2 == 0 { term } else { dd::neg(term) });
        }
        *out = acc;
    }
}

/// The filtered sign of `h · r` in double-double: a row given as
/// `(hi, lo)` with magnitudes `hm` (within `2⁻¹⁰⁴ hm` of the exact row
/// scaled), and a ray from [`cross6_dd`] with the permanents `rp` that
/// [`cross`] computed for it. `None`: undecided.
pub fn sign_dot_dd(
    hh: &[f64; 6],
    hl: &[f64; 6],
    hm: &[f64; 6],
    r: &[(f64, f64); 6],
    rp: &[f64; 6],
) -> Option<Sign> {
    with_fma(
        #[inline(always)]
        || sign_dot_dd_in(hh, hl, hm, r, rp),
    )
}

/// The body of [`sign_dot_dd`].
#[inline(always)]
fn sign_dot_dd_in(
    hh: &[f64; 6],
    hl: &[f64; 6],
    hm: &[f64; 6],
    r: &[(f64, f64); 6],
    rp: &[f64; 6],
) -> Option<Sign> {
    let mut v = (0.0, 0.0);
    let mut b = 0.0;
    for j in 0..6 {
        v = dd::add(v, dd::mul((hh[j], hl[j]), r[j]));
        b += hm[j] * rp[j];
    }
    beyond(v.0, K_DD * b + TINY_DD)
}

/// The filtered sign of `x ⊙ y` for enclosures `(x̃, ρx)`, `(ỹ, ρy)` of two
/// six-vectors (`|x̃ − x| ≤ ρx` coordinatewise). `None`: undecided.
pub fn side_sign(x: &[f64; 6], rx: &[f64; 6], y: &[f64; 6], ry: &[f64; 6]) -> Option<Sign> {
    const P: [usize; 6] = [4, 5, 3, 2, 0, 1];
    let mut v = 0.0;
    let mut b = 0.0;
    let mut a = 0.0;
    for i in 0..6 {
        let j = P[i];
        v += x[i] * y[j];
        a += (x[i] * y[j]).abs();
        b += x[i].abs() * ry[j] + rx[i] * y[j].abs() + rx[i] * ry[j];
    }
    // rounding of six products and five sums, and of the bound itself
    beyond(v, (b + 8.0 * U * a) * (1.0 + 16.0 * U) + TINY)
}

/// A real number known to lie in `[m − r, m + r]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ball {
    /// Midpoint.
    pub m: f64,
    /// Radius (an upper bound on the error of `m`).
    pub r: f64,
}

const GROW: f64 = 1.0 + 1.0 / 281474976710656.0; // 1 + 2^-48

impl Ball {
    /// An exact value.
    pub fn exact(m: f64) -> Ball {
        Ball { m, r: 0.0 }
    }
    /// Product.
    #[inline]
    pub fn times(self, o: Ball) -> Ball {
        let m = self.m * o.m;
        let r =
            (self.m.abs() * o.r + o.m.abs() * self.r + self.r * o.r + U * m.abs()) * GROW + TINY;
        Ball { m, r }
    }
    /// Sum.
    #[inline]
    pub fn plus(self, o: Ball) -> Ball {
        let m = self.m + o.m;
        Ball {
            m,
            r: (self.r + o.r + U * m.abs()) * GROW + TINY,
        }
    }
    /// Difference.
    #[inline]
    pub fn minus(self, o: Ball) -> Ball {
        self.plus(Ball { m: -o.m, r: o.r })
    }
    /// The certain sign, or `None`.
    pub fn sign(self) -> Option<Sign> {
        if self.m > self.r {
            Some(Sign::Positive)
        } else if self.m < -self.r {
            Some(Sign::Negative)
        } else if self.r == 0.0 && self.m == 0.0 {
            Some(Sign::Zero)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_out_cross_products_equal_the_table_expansion() {
        let mut rng = crate::generate::SplitMix64::new(7);
        for trial in 0..2000 {
            let d = 5 + trial % 2;
            let rows: Vec<[f64; 6]> = (0..d - 1)
                .map(|_| std::array::from_fn(|_| rng.uniform(-4.0, 4.0)))
                .collect();
            let mags: Vec<[f64; 6]> = rows.iter().map(|r| r.map(|x| x.abs() * 1.5)).collect();
            let (r, m): (Vec<&[f64; 6]>, Vec<&[f64; 6]>) =
                (rows.iter().collect(), mags.iter().collect());
            let fast = cross(&r, &m, d);
            let slow = cross_tables(&r, &m, d);
            for j in 0..6 {
                assert_eq!(
                    fast.0[j].to_bits(),
                    slow.0[j].to_bits(),
                    "d = {d}, coordinate {j}"
                );
                assert_eq!(
                    fast.1[j].to_bits(),
                    slow.1[j].to_bits(),
                    "d = {d}, permanent {j}"
                );
            }
        }
    }

    #[test]
    fn the_error_constant_covers_the_derived_bound() {
        // θ_1 = u, θ_k = θ_{k−1} + u + γ_k (1 + θ_{k−1}); the sign test is θ_6.
        let u = U;
        let mut theta = u;
        for k in 2..=6 {
            let g = k as f64 * u / (1.0 - k as f64 * u);
            theta = theta + u + g * (1.0 + theta);
        }
        assert!(theta < 27.0 * u, "{theta}");
        assert!(K > 8.0 * theta);
    }

    #[test]
    fn prod_diff_bound_holds_under_cancellation() {
        // a·b − c·d with heavy cancellation: compare against exact integers.
        let a = 1.0 + f64::EPSILON;
        let b = 1.0 - f64::EPSILON;
        let (v, m) = prod_diff(a, b, 1.0, 1.0);
        let exact = -(f64::EPSILON * f64::EPSILON); // (1+e)(1−e) − 1
        assert!((v - exact).abs() <= U * m);
    }
}
