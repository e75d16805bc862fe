//! The outline of the lit region of a shadow image (the receiver's points
//! that see some of the light), for the SVG.
//!
//! Marching squares over the pixel centres, whose regions the renderer has
//! already decided exactly, on a grid padded by a ring of unlit nodes (so
//! every contour closes; where the lit region reaches the image border the
//! outline follows the border). Each crossing of the boundary between two
//! pixel centres is placed by bisection on the exact region of
//! [`crate::view::view_from`] (24 halvings: to 2⁻²⁴ of a pixel); a crossing
//! towards the padding ring lies on the image border. A saddle cell is
//! resolved by the exact region at its centre. The outline is thus within a
//! pixel of the true boundary wherever the boundary is resolved by the pixel
//! grid, and its vertices on the true boundary up to the bisection's
//! precision. A lit feature thinner than a pixel can be missed.

use rayon::prelude::*;
use rustc_hash::FxHashMap;

use crate::scene::Scene;
use crate::view::{view_from, Region};

use super::{pixel_uv, ShadowImage};

/// Number of halvings placing each crossing.
const BISECTIONS: usize = 24;

/// Closed loops (plane coordinates) bounding the lit region within the
/// image's extent. Use the even-odd rule to fill them.
pub fn lit_outline(scene: &Scene, image: &ShadowImage) -> Vec<Vec<[f64; 2]>> {
    let (w, h) = (image.width() as i64, image.height() as i64);
    let s = &image.settings;
    let lit_at = |x: f64, y: f64| -> bool {
        let p = s.receiver.at(pixel_uv(s, x, y));
        view_from(scene, p).is_ok_and(|v| v.region != Region::Umbra)
    };
    let node = |c: i64, r: i64| -> bool {
        (0..w).contains(&c)
            && (0..h).contains(&r)
            && image.regions[(r * w + c) as usize] != Region::Umbra
    };
    // Edge keys: (0, c, r) joins nodes (c, r)-(c+1, r); (1, c, r) joins
    // (c, r)-(c, r+1).
    type Key = (u8, i64, i64);
    let mut segments: Vec<[Key; 2]> = Vec::new();
    for r in -1..h {
        for c in -1..w {
            let n00 = node(c, r);
            let n10 = node(c + 1, r);
            let n11 = node(c + 1, r + 1);
            let n01 = node(c, r + 1);
            let top = (0u8, c, r);
            let bottom = (0u8, c, r + 1);
            let left = (1u8, c, r);
            let right = (1u8, c + 1, r);
            let mut cross = Vec::with_capacity(4);
            if n00 != n10 {
                cross.push(top);
            }
            if n10 != n11 {
                cross.push(right);
            }
            if n01 != n11 {
                cross.push(bottom);
            }
            if n00 != n01 {
                cross.push(left);
            }
            match cross.len() {
                0 => {}
                2 => segments.push([cross[0], cross[1]]),
                4 => {
                    let centre = lit_at(c as f64 + 1.0, r as f64 + 1.0);
                    if centre == n00 {
                        // The diagonal n00–n11 is connected through the centre.
                        segments.push([top, right]);
                        segments.push([bottom, left]);
                    } else {
                        segments.push([left, top]);
                        segments.push([right, bottom]);
                    }
                }
                _ => unreachable!("a square has an even number of sign changes"),
            }
        }
    }
    // Place every crossing.
    let mut keys: Vec<Key> = segments.iter().flatten().copied().collect();
    keys.sort_unstable();
    keys.dedup();
    let clamp = |c: i64, r: i64| -> [f64; 2] {
        [
            (c as f64 + 0.5).clamp(0.0, w as f64),
            (r as f64 + 0.5).clamp(0.0, h as f64),
        ]
    };
    let points: Vec<[f64; 2]> = keys
        .par_iter()
        .map(|&(dir, c, r)| {
            let (c2, r2) = if dir == 0 { (c + 1, r) } else { (c, r + 1) };
            let real = |c: i64, r: i64| (0..w).contains(&c) && (0..h).contains(&r);
            let px = if !real(c, r) {
                clamp(c, r)
            } else if !real(c2, r2) {
                clamp(c2, r2)
            } else {
                let (a, b) = (clamp(c, r), clamp(c2, r2));
                let (mut lo, mut hi) = if node(c, r) { (a, b) } else { (b, a) };
                for _ in 0..BISECTIONS {
                    let m = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
                    if lit_at(m[0], m[1]) {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
                [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])]
            };
            pixel_uv(s, px[0], px[1])
        })
        .collect();
    let index: FxHashMap<Key, usize> = keys.iter().enumerate().map(|(i, &k)| (k, i)).collect();
    // Link: every crossing edge is shared by exactly two cells.
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); keys.len()];
    for [a, b] in &segments {
        let (ia, ib) = (index[a], index[b]);
        adj[ia].push(ib);
        adj[ib].push(ia);
    }
    let mut seen = vec![false; keys.len()];
    let mut loops = Vec::new();
    for start in 0..keys.len() {
        if seen[start] {
            continue;
        }
        let mut ring = vec![points[start]];
        seen[start] = true;
        let (mut prev, mut cur) = (start, adj[start][0]);
        while cur != start && !seen[cur] {
            seen[cur] = true;
            ring.push(points[cur]);
            let next = if adj[cur][0] == prev {
                adj[cur][1]
            } else {
                adj[cur][0]
            };
            prev = cur;
            cur = next;
        }
        loops.push(ring);
    }
    loops
}
