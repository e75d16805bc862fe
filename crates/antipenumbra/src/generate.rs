//! Deterministic scene generators for tests, benchmarks and the example files.
//!
//! * [`random_scene`]: a light and holes along roughly the `+z` axis, random
//!   convex polygons in randomly tilted planes; generic (no accidental
//!   coplanarity), with stabbing lines usually but not always.
//! * [`scene_with_edges`]: a light and three holes with about `n` edges in all,
//!   always admitting stabbing lines (benchmarks).
//! * [`doorways_parallel`], [`doorways_perpendicular`]: axis-aligned rectangular
//!   doorways, degenerate on purpose.
//! * [`teller_fig16`], [`nine_polygons`]: hand-made scenes in the style of the
//!   paper's figures 16 (`n = 15`) and 9 (`n = 39`), with round coordinates.
//!
//! # Randomness
//!
//! The generators carry their own tiny PRNG, [`SplitMix64`], instead of a crate:
//! a scene is named by its seed in test failures, benchmarks and bug reports, so
//! the stream for a seed must never change, whatever version of a dependency or
//! platform is used. SplitMix64 is a dozen lines, fully specified here, fast and
//! statistically good enough for geometry.
//!
//! # Exact planarity
//!
//! [`crate::Scene`] checks planarity *exactly*, so the vertices of a tilted
//! polygon must be exactly coplanar `f64` points. The random generators place
//! each vertex at `o + s·u + t·v` with the in-plane coordinates `s, t` on a grid of
//! `2^-40` (`|s|, |t| < 4`), the frame vectors `u, v` on a grid of `2^-6`
//! (components at most 1 in magnitude) and the origin `o` on the `2^-40` grid
//! (`|o_i| < 32`). Every product and sum is then a multiple of `2^-46` below
//! `2^6` in magnitude, which `f64` represents exactly, so the computed points
//! lie exactly on one plane. The coordinates still carry 40 or more random bits:
//! for all practical purposes generic.

use crate::scene::Scene;
use crate::vec3::{cross, dot, sub};
use std::f64::consts::PI;

/// The SplitMix64 generator (Steele, Lea and Flood, 2014): a 64-bit counter
/// stepped by the golden-ratio increment, finalised by a variant of MurmurHash3's
/// mixer. See the [module documentation](self) for why the generators use it.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose stream is determined by `seed` alone.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform `f64` in `[0, 1)` with all 53 bits of the significand random.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform `f64` in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// A uniform integer in `lo..=hi` (multiply-shift; the bias is below
    /// `2^-50` for the small ranges used here).
    pub fn range_inclusive(&mut self, lo: usize, hi: usize) -> usize {
        assert!(lo <= hi, "empty range {lo}..={hi}");
        let n = (hi - lo) as u128 + 1;
        lo + ((self.next_u64() as u128 * n) >> 64) as usize
    }
}

/// Grid of the in-plane coordinates and plane origins (see the module docs).
const COORD_GRID: f64 = 1.0 / (1u64 << 40) as f64;
/// Grid of the frame vectors' components.
const FRAME_GRID: f64 = 1.0 / 64.0;

fn snap(x: f64, grid: f64) -> f64 {
    // grid is a power of two: the division and the multiplication are exact.
    (x / grid).round() * grid
}

/// An affine frame of a plane whose points `o + s·u + t·v` are computed exactly.
#[derive(Debug, Clone, Copy)]
struct Frame {
    o: [f64; 3],
    u: [f64; 3],
    v: [f64; 3],
}

impl Frame {
    /// A plane through (about) `o` whose normal is tilted by `tilt` radians from
    /// `+z` towards the azimuth `azimuth`.
    fn tilted(o: [f64; 3], tilt: f64, azimuth: f64) -> Frame {
        let (st, ct) = tilt.sin_cos();
        let (sa, ca) = azimuth.sin_cos();
        // n = (st ca, st sa, ct); u and v complete an orthonormal frame.
        let u = [ct * ca, ct * sa, -st];
        let v = [-sa, ca, 0.0];
        let frame = Frame {
            o: o.map(|x| snap(x, COORD_GRID)),
            u: u.map(|x| snap(x, FRAME_GRID)),
            v: v.map(|x| snap(x, FRAME_GRID)),
        };
        assert!(frame.o.iter().all(|x| x.abs() < 32.0));
        frame
    }

    /// The point `o + s·u + t·v`, exact after snapping `s, t` to the grid.
    fn point(&self, s: f64, t: f64) -> [f64; 3] {
        let (s, t) = (snap(s, COORD_GRID), snap(t, COORD_GRID));
        assert!(
            s.abs() < 4.0 && t.abs() < 4.0,
            "in-plane coordinate too large"
        );
        std::array::from_fn(|i| self.o[i] + (s * self.u[i] + t * self.v[i]))
    }

    /// The unit normal `u × v` (pointing towards `+z` for tilts below 90°).
    fn normal(&self) -> [f64; 3] {
        let n = cross(self.u, self.v);
        let l = dot(n, n).sqrt();
        n.map(|x| x / l)
    }
}

/// Shape parameters of a random convex polygon inscribed in an ellipse.
struct EllipseShape {
    /// Range of the semi-axes.
    axes: (f64, f64),
    /// Largest in-plane offset of the ellipse's centre from the frame origin.
    center_jitter: f64,
    /// Largest shift of a vertex angle, as a fraction of the even spacing
    /// (below 0.5 keeps the angles increasing).
    angle_jitter: f64,
}

/// `k` points on a random ellipse in `frame`, in angular order: a convex polygon
/// (points of a strictly convex curve in cyclic order), exactly planar.
fn ellipse_polygon(
    rng: &mut SplitMix64,
    frame: &Frame,
    k: usize,
    shape: &EllipseShape,
) -> Vec<[f64; 3]> {
    let a = rng.uniform(shape.axes.0, shape.axes.1);
    let b = rng.uniform(shape.axes.0, shape.axes.1);
    let (sr, cr) = rng.uniform(0.0, 2.0 * PI).sin_cos();
    let phase = rng.uniform(0.0, 2.0 * PI);
    let cs = rng.uniform(-shape.center_jitter, shape.center_jitter);
    let ct = rng.uniform(-shape.center_jitter, shape.center_jitter);
    (0..k)
        .map(|j| {
            let delta = rng.uniform(-shape.angle_jitter, shape.angle_jitter);
            let theta = phase + 2.0 * PI * (j as f64 + delta) / k as f64;
            let (ex, ey) = (a * theta.cos(), b * theta.sin());
            frame.point(cs + cr * ex - sr * ey, ct + sr * ex + cr * ey)
        })
        .collect()
}

/// Whether `poly` (to be appended after `placed`) is strictly separated from
/// every placed polygon with a margin: in front of each earlier plane, and every
/// earlier polygon behind its plane. This is stricter than what
/// [`Scene::from_polygons`] requires (the light behind every hole), so the
/// generated scenes are separated in the usual, pairwise sense.
fn separated(placed: &[(Frame, Vec<[f64; 3]>)], frame: &Frame, poly: &[[f64; 3]]) -> bool {
    const MARGIN: f64 = 1e-3;
    let n = frame.normal();
    placed.iter().all(|(f, p)| {
        let m = f.normal();
        poly.iter().all(|&x| dot(m, sub(x, f.o)) > MARGIN)
            && p.iter().all(|&x| dot(n, sub(x, frame.o)) < -MARGIN)
    })
}

/// One draw of the polygons of [`random_scene`] from `rng`.
fn draw_random_polygons(
    rng: &mut SplitMix64,
    polygons: usize,
    max_vertices: usize,
) -> Vec<Vec<[f64; 3]>> {
    let shape = EllipseShape {
        axes: (0.6, 1.2),
        center_jitter: 0.0,
        angle_jitter: 0.3,
    };
    let mut placed: Vec<(Frame, Vec<[f64; 3]>)> = Vec::with_capacity(polygons);
    let mut z = 0.0;
    for i in 0..polygons {
        let mut attempt = 0usize;
        loop {
            let gap = if i == 0 {
                0.0
            } else {
                rng.uniform(1.0, 2.0) + 0.05 * attempt.min(20) as f64
            };
            let o = [rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), z + gap];
            let frame = Frame::tilted(o, rng.uniform(0.0, 0.5), rng.uniform(0.0, 2.0 * PI));
            let k = rng.range_inclusive(3, max_vertices);
            let poly = ellipse_polygon(rng, &frame, k, &shape);
            if separated(&placed, &frame, &poly) {
                z = frame.o[2];
                placed.push((frame, poly));
                break;
            }
            attempt += 1;
        }
    }
    placed.into_iter().map(|(_, p)| p).collect()
}

/// A random generic scene: `polygons` convex polygons (the light first), each
/// with a uniformly random number of vertices in `3..=max_vertices`, inscribed
/// in a random ellipse (semi-axes 0.6–1.2) in a plane tilted up to about 29°
/// from `z = const`, the planes about 1–2 apart along `+z` and their centres
/// jittered by up to 0.6 sideways. Lines stabbing every polygon exist in most
/// but not all such scenes (fewer with more polygons).
///
/// The polygons are drawn until [`Scene::from_polygons`] accepts them (the
/// generator already keeps them separated, so the first draw is accepted in
/// practice). The same seed always gives the same scene.
///
/// # Panics
///
/// If `polygons < 2`, `max_vertices < 3`, or `polygons > 10` (the exact-planarity
/// construction needs the scene to stay within `|z| < 32`; gaps are at most 3).
pub fn random_scene(seed: u64, polygons: usize, max_vertices: usize) -> Scene {
    assert!(polygons >= 2, "a scene needs a light and a hole");
    assert!(polygons <= 10, "at most 10 polygons");
    assert!(max_vertices >= 3, "polygons have at least three vertices");
    let mut rng = SplitMix64::new(seed);
    for _ in 0..100 {
        if let Ok(scene) =
            Scene::from_polygons(draw_random_polygons(&mut rng, polygons, max_vertices))
        {
            return scene;
        }
    }
    panic!("random_scene({seed}, {polygons}, {max_vertices}): no valid draw in 100 tries");
}

/// A benchmark scene with about `n_edges` edges: a light and three holes, each a
/// convex polygon inscribed in a near-circle of radius about 1 in a plane tilted
/// by up to about 14°, at `z ≈ 0, 1.5, 3, 4.5`. The holes have `k =
/// round(n_edges / 4)` vertices each and the light the rest (`n_edges − 3k`, at
/// least 3), so the total is exactly `n_edges`: `n = 15` is a triangle and three
/// quadrilaterals, `n = 1000` a 250-gon light and three 250-gons. Every polygon
/// contains a disc around the `z` axis, so stabbing lines always exist.
///
/// # Panics
///
/// If `n_edges < 12` or `n_edges > 2000`.
pub fn scene_with_edges(seed: u64, n_edges: usize) -> Scene {
    assert!(
        (12..=2000).contains(&n_edges),
        "n_edges must be in 12..=2000"
    );
    let mut k = (n_edges as f64 / 4.0).round() as usize;
    if n_edges - 3 * k < 3 {
        k -= 1;
    }
    let counts = [n_edges - 3 * k, k, k, k];
    let shape = EllipseShape {
        axes: (0.9, 1.1),
        center_jitter: 0.05,
        angle_jitter: 0.15,
    };
    let mut rng = SplitMix64::new(seed);
    for _ in 0..100 {
        let mut placed: Vec<(Frame, Vec<[f64; 3]>)> = Vec::new();
        let mut ok = true;
        for (i, &count) in counts.iter().enumerate() {
            let o = [
                rng.uniform(-0.05, 0.05),
                rng.uniform(-0.05, 0.05),
                1.5 * i as f64,
            ];
            let frame = Frame::tilted(o, rng.uniform(0.0, 0.25), rng.uniform(0.0, 2.0 * PI));
            let poly = ellipse_polygon(&mut rng, &frame, count, &shape);
            ok &= separated(&placed, &frame, &poly);
            placed.push((frame, poly));
        }
        if !ok {
            continue;
        }
        let polys = placed.into_iter().map(|(_, p)| p).collect();
        if let Ok(scene) = Scene::from_polygons(polys) {
            return scene;
        }
    }
    panic!("scene_with_edges({seed}, {n_edges}): no valid draw in 100 tries");
}

/// An axis-aligned rectangle in the wall `x = x0`: `y ∈ [y0, y1]`, `z ∈ [z0, z1]`.
fn door_x(x0: f64, (y0, y1): (f64, f64), (z0, z1): (f64, f64)) -> Vec<[f64; 3]> {
    vec![[x0, y0, z0], [x0, y1, z0], [x0, y1, z1], [x0, y0, z1]]
}

/// An axis-aligned rectangle in the wall `y = y0`: `x ∈ [x0, x1]`, `z ∈ [z0, z1]`.
fn door_y(y0: f64, (x0, x1): (f64, f64), (z0, z1): (f64, f64)) -> Vec<[f64; 3]> {
    vec![[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]]
}

/// Sill and lintel heights shared by every doorway (degenerate on purpose).
const DOOR_HEIGHTS: (f64, f64) = (0.0, 2.0);

/// Doorways in parallel walls: the light is the rectangle `y ∈ [0, 1]`, `z ∈ [0, 2]`
/// in the wall `x = 0`, followed by `walls` doorways of the same size in the walls
/// `x = 1, 2, …, walls`; door `i` is shifted sideways by `shift` when `i` is odd
/// (`y ∈ [shift, shift + 1]`) and not when even. All sills and lintels are at the
/// same heights, so the scene is full of coplanar and parallel edges.
///
/// With `walls ≥ 2`, lines stab the sequence exactly when `|shift| ≤ 1`; at
/// `|shift| = 1` only grazing lines do (in the plane `y = 1` or `y = 0`).
///
/// # Panics
///
/// If `walls == 0` or `|shift| > 8`.
pub fn doorways_parallel(walls: usize, shift: f64) -> Scene {
    assert!(walls >= 1, "at least one doorway");
    assert!(shift.abs() <= 8.0, "|shift| at most 8");
    let mut polys = vec![door_x(0.0, (0.0, 1.0), DOOR_HEIGHTS)];
    for i in 1..=walls {
        let y0 = if i % 2 == 1 { shift } else { 0.0 };
        polys.push(door_x(i as f64, (y0, y0 + 1.0), DOOR_HEIGHTS));
    }
    Scene::from_polygons(polys).expect("doorways_parallel builds a valid scene")
}

/// Doorways along a corridor that turns: the light is the rectangle `y ∈ [0, 1]`,
/// `z ∈ [0, 2]` in the wall `x = 0`, then a doorway of the same size in the wall
/// `x = 1`; the corridor turns to `+y`, with a doorway `x ∈ [1.5, 2.5]` in the
/// wall `y = 2` and one at `x ∈ [2.5 + shift, 3.5 + shift]` in the wall `y = 3`.
/// All sills and lintels are at the same heights. Lines stab the sequence for
/// `shift` near 0 (for example `0` and `0.5`) but not for `shift = 2`.
///
/// # Panics
///
/// If `shift` is not in `[-1, 8]` (the walls would no longer be separated).
pub fn doorways_perpendicular(shift: f64) -> Scene {
    assert!((-1.0..=8.0).contains(&shift), "shift must be in [-1, 8]");
    let polys = vec![
        door_x(0.0, (0.0, 1.0), DOOR_HEIGHTS),
        door_x(1.0, (0.0, 1.0), DOOR_HEIGHTS),
        door_y(2.0, (1.5, 2.5), DOOR_HEIGHTS),
        door_y(3.0, (2.5 + shift, 3.5 + shift), DOOR_HEIGHTS),
    ];
    Scene::from_polygons(polys).expect("doorways_perpendicular builds a valid scene")
}

/// Random doorways with small integer coordinates, for degenerate-input tests:
/// 2 to 5 axis-aligned rectangles in the walls `x = 0, 1, …` (corners at
/// integers, `y` in `[0, 6]`, `z` in `[0, 5]`) and, half the time, one more in
/// the wall `y = 8` beyond them (`x ≥` the number of walls). Coplanar and
/// parallel edges everywhere, shared heights, polytopes of every dimension;
/// many of these scenes have no stabbing line.
pub fn random_doorways(rng: &mut SplitMix64) -> Scene {
    let walls = rng.range_inclusive(2, 5);
    let mut polys = Vec::new();
    for i in 0..walls {
        let y0 = rng.range_inclusive(0, 3) as f64;
        let y1 = y0 + rng.range_inclusive(1, 3) as f64;
        let z0 = rng.range_inclusive(0, 2) as f64;
        let z1 = z0 + rng.range_inclusive(1, 3) as f64;
        let x = i as f64;
        polys.push(vec![[x, y0, z0], [x, y1, z0], [x, y1, z1], [x, y0, z1]]);
    }
    if rng.range_inclusive(0, 1) == 1 {
        // separated from the walls by the plane x = walls - 1/2
        let a = walls as f64 + rng.range_inclusive(0, 2) as f64;
        let b = a + rng.range_inclusive(1, 3) as f64;
        let z0 = rng.range_inclusive(0, 2) as f64;
        let z1 = z0 + rng.range_inclusive(1, 3) as f64;
        polys.push(vec![[a, 8.0, z0], [b, 8.0, z0], [b, 8.0, z1], [a, 8.0, z1]]);
    }
    Scene::from_polygons(polys).expect("random_doorways builds a valid scene")
}

/// A polygon with round coordinates: vertices at the angles `degrees` on the
/// ellipse with centre `c` and semi-axes `r`, rounded to sixteenths, in the plane
/// `z = z0 + slope[0]·x + slope[1]·y` (slopes and `z0` multiples of 1/16, so `z`
/// is an exact multiple of 1/256 and the polygon exactly planar).
fn round_polygon(
    c: [f64; 2],
    r: [f64; 2],
    degrees: &[f64],
    z0: f64,
    slope: [f64; 2],
) -> Vec<[f64; 3]> {
    degrees
        .iter()
        .map(|&deg| {
            let t = deg.to_radians();
            let x = snap(c[0] + r[0] * t.cos(), 1.0 / 16.0);
            let y = snap(c[1] + r[1] * t.sin(), 1.0 / 16.0);
            [x, y, z0 + slope[0] * x + slope[1] * y]
        })
        .collect()
}

/// A triangular light shining through three quadrilateral holes, `n = 15`, in
/// the style of the paper's figure 16. Round coordinates (multiples of 1/256),
/// generic (no two edges of different polygons coplanar), with stabbing lines
/// (the `z` axis is one).
pub fn teller_fig16() -> Scene {
    let polys = vec![
        round_polygon(
            [0.0, 0.0],
            [1.0, 0.9],
            &[10.0, 130.0, 245.0],
            0.0,
            [0.0, 0.0],
        ),
        round_polygon(
            [0.1, -0.05],
            [0.95, 1.05],
            &[35.0, 118.0, 200.0, 292.0],
            1.5,
            [0.125, -0.0625],
        ),
        round_polygon(
            [-0.1, 0.1],
            [1.1, 0.85],
            &[-20.0, 75.0, 160.0, 250.0],
            3.0,
            [-0.0625, 0.1875],
        ),
        round_polygon(
            [0.05, 0.0],
            [0.9, 1.0],
            &[60.0, 140.0, 228.0, 325.0],
            4.5,
            [0.0625, 0.125],
        ),
    ];
    Scene::from_polygons(polys).expect("teller_fig16 builds a valid scene")
}

/// Nine polygons with `n = 39` edges (a triangular light, then holes with
/// 4, 5, 4, 4, 5, 4, 5 and 5 vertices), in the style of the paper's figure 9.
/// Round coordinates (multiples of 1/256), generic, with stabbing lines (the
/// `z` axis is one).
pub fn nine_polygons() -> Scene {
    // (vertex angles in degrees, centre, semi-axes, slopes)
    #[allow(clippy::type_complexity)]
    let specs: [(&[f64], [f64; 2], [f64; 2], [f64; 2]); 9] = [
        (&[15.0, 140.0, 250.0], [0.0, 0.0], [1.2, 1.0], [0.0, 0.0]),
        (
            &[5.0, 100.0, 190.0, 280.0],
            [0.1, 0.0],
            [1.0, 1.1],
            [0.0625, 0.0],
        ),
        (
            &[30.0, 105.0, 175.0, 250.0, 320.0],
            [0.0, 0.1],
            [1.1, 0.95],
            [0.0, -0.0625],
        ),
        (
            &[50.0, 130.0, 220.0, 310.0],
            [-0.1, 0.05],
            [0.95, 1.0],
            [-0.0625, 0.0625],
        ),
        (
            &[-10.0, 80.0, 165.0, 260.0],
            [0.05, -0.1],
            [1.05, 0.9],
            [0.125, 0.0],
        ),
        (
            &[0.0, 70.0, 150.0, 215.0, 290.0],
            [0.0, 0.0],
            [1.0, 1.05],
            [0.0, 0.125],
        ),
        (
            &[25.0, 120.0, 200.0, 295.0],
            [-0.05, -0.05],
            [1.1, 1.0],
            [-0.125, 0.0625],
        ),
        (
            &[40.0, 110.0, 185.0, 255.0, 330.0],
            [0.1, 0.05],
            [0.9, 1.1],
            [0.0625, -0.125],
        ),
        (
            &[-35.0, 45.0, 120.0, 200.0, 270.0],
            [0.0, -0.05],
            [1.0, 0.95],
            [-0.0625, -0.0625],
        ),
    ];
    let polys = specs
        .iter()
        .enumerate()
        .map(|(i, (deg, c, r, slope))| round_polygon(*c, *r, deg, i as f64, *slope))
        .collect();
    Scene::from_polygons(polys).expect("nine_polygons builds a valid scene")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::predicates::{orient3d, Sign};

    #[test]
    fn splitmix64_matches_the_reference_stream() {
        // Reference values of SplitMix64 seeded with 1234567 (from the
        // published algorithm; the stream must never change).
        let mut r = SplitMix64::new(1234567);
        let got: Vec<u64> = (0..3).map(|_| r.next_u64()).collect();
        assert_eq!(
            got,
            vec![
                6457827717110365317,
                3203168211198807973,
                9817491932198370423
            ]
        );
        let mut r = SplitMix64::new(7);
        for _ in 0..10_000 {
            let x = r.next_f64();
            assert!((0.0..1.0).contains(&x));
            let k = r.range_inclusive(3, 6);
            assert!((3..=6).contains(&k));
        }
    }

    #[test]
    fn random_scenes_are_valid_deterministic_and_exactly_planar() {
        for seed in 0..200u64 {
            let polygons = 2 + (seed % 8) as usize;
            let s = random_scene(seed, polygons, 6);
            assert_eq!(s.polygon_count(), polygons);
            let again = random_scene(seed, polygons, 6);
            assert_eq!(s.polygons(), again.polygons());
            for p in s.polygons() {
                assert!((3..=6).contains(&p.len()));
                for &x in &p[3..] {
                    assert_eq!(orient3d(p[0], p[1], p[2], x), Sign::Zero);
                }
            }
        }
        assert_ne!(
            random_scene(1, 4, 6).polygons(),
            random_scene(2, 4, 6).polygons()
        );
    }

    #[test]
    fn benchmark_scenes_have_the_requested_edge_counts() {
        for n in [15usize, 39, 100, 300, 1000] {
            let s = scene_with_edges(n as u64, n);
            assert_eq!(s.edge_count(), n);
            assert_eq!(s.polygon_count(), 4);
            // The z axis crosses every polygon strictly inside.
            assert!(s.stabs_closed([0.0, 0.0, -1.0], [0.0, 0.0, 1.0], 1e-9));
        }
        let counts: Vec<usize> = scene_with_edges(0, 15)
            .polygons()
            .iter()
            .map(|p| p.len())
            .collect();
        assert_eq!(counts, vec![3, 4, 4, 4]);
        let counts: Vec<usize> = scene_with_edges(0, 1000)
            .polygons()
            .iter()
            .map(|p| p.len())
            .collect();
        assert_eq!(counts, vec![250, 250, 250, 250]);
    }

    #[test]
    fn hand_made_scenes_have_the_advertised_sizes() {
        let f = teller_fig16();
        assert_eq!(f.edge_count(), 15);
        assert_eq!(f.polygon_count(), 4);
        assert_eq!(f.polygons()[0].len(), 3);
        let g = nine_polygons();
        assert_eq!(g.edge_count(), 39);
        assert_eq!(g.polygon_count(), 9);
        for s in [&f, &g] {
            assert!(s.stabs_closed([0.0, 0.0, -1.0], [0.0, 0.0, 1.0], 1e-9));
            // Round coordinates: multiples of 1/256.
            for x in s.polygons().iter().flatten().flatten() {
                assert_eq!((x * 256.0).fract(), 0.0);
            }
        }
    }

    #[test]
    fn hand_made_scenes_are_generic() {
        // No two edges of different polygons are coplanar (side ≠ 0, exactly).
        use crate::kernel::predicates::side_sign;
        for s in [teller_fig16(), nine_polygons()] {
            let e = s.edges();
            for a in e {
                for b in e.iter().filter(|b| b.polygon > a.polygon) {
                    assert_ne!(side_sign(a.from, a.to, b.from, b.to), Sign::Zero);
                }
            }
        }
    }

    #[test]
    fn doorway_scenes_are_valid() {
        for walls in 1..=5 {
            for shift in [0.0, 0.5, 1.0, 1.5, -0.75] {
                let s = doorways_parallel(walls, shift);
                assert_eq!(s.polygon_count(), walls + 1);
            }
        }
        for shift in [-1.0, 0.0, 0.5, 2.0, 8.0] {
            assert_eq!(doorways_perpendicular(shift).polygon_count(), 4);
        }
        // A line through all the aligned doorways.
        let s = doorways_parallel(3, 0.0);
        assert!(s.stabs_closed([0.0, 0.5, 1.0], [1.0, 0.0, 0.0], 1e-9));
    }
}
