//! A deterministic generator of axis-aligned buildings: rooms on floors,
//! doors, courtyards with windows, and stairwells.
//!
//! # Layout
//!
//! Every floor uses the same grid of *modules*: columns of integer widths
//! 8 to 16 and rows of integer depths 8 to 16 (so walls line up across the
//! floor and between floors). Modules at column and row `≡ 1, 2 (mod 5)` form
//! 2×2 *courtyards*, open cells as tall as the building. Each floor fills
//! the other modules in row-major order until it has its share of the rooms:
//! a module becomes one room, or is split in two at an integer offset (both
//! parts at least 4 wide), or is merged with the module to its right. Module
//! (0, 0) is never split, so every floor has a room covering it.
//!
//! Rooms are boxes `[x0, x1] × [y0, y1] × [12 f, 12 f + 12]` on floor `f`;
//! courtyards are boxes `[x0, x1] × [y0, y1] × [0, 12 F]`. Boxes meet only
//! on their boundaries.
//!
//! # Portals
//!
//! * **Doors**: rectangles `2..=4` wide, from `z = 12 f + 1` to `12 f + 9`,
//!   strictly inside the wall two rooms of a floor share (at least 1 from each
//!   end of the shared wall; shared walls shorter than 4 get none). The doors
//!   of a random spanning tree of each floor's rooms are always made, others
//!   with probability 0.4, so each floor is connected (every piece of a
//!   module touches a neighbouring module along at least 4 units, which the
//!   row-major fill keeps connected).
//! * **Windows**: rectangles `2..=6` wide from `z = 12 f + 4` to `12 f + 9`
//!   (the door lintel) strictly inside the wall between a room and a
//!   courtyard, with probability 0.6, and at least one per courtyard.
//! * **Stairwells**: 2×2 squares in the floor/ceiling plane `z = 12 (f + 1)`,
//!   strictly inside the footprints of a room below and a room above: always
//!   one over module (0, 0), and others over one module in 16.
//!
//! Coordinates are small integers, so every architectural degeneracy is
//! there: coplanar portals, shared sill and lintel heights, parallel edges.
//! Windings are oriented the Quake way (normal into the first cell). The
//! generator uses [`SplitMix64`]: the building of a seed never changes.

use std::fmt;

use super::{Model, Portal};
use crate::generate::SplitMix64;

/// The height of a floor.
pub const FLOOR_HEIGHT: i64 = 12;
/// Door bottom and top above the floor.
const DOOR_Z: (i64, i64) = (1, 9);
/// Window sill and lintel above the floor.
const WINDOW_Z: (i64, i64) = (4, 9);
/// Module sizes.
const MODULE_MIN: i64 = 8;
const MODULE_MAX: i64 = 16;
/// Smallest part of a split module.
const SPLIT_MIN: i64 = 4;
const P_SPLIT: f64 = 0.3;
const P_MERGE: f64 = 0.2;
const P_EXTRA_DOOR: f64 = 0.4;
const P_WINDOW: f64 = 0.6;
const STAIR_ONE_IN: u64 = 16;
/// The most rooms [`generate`] accepts.
pub const MAX_ROOMS: usize = 1_000_000;

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BuildingOptions {
    /// The number of rooms (`1..=MAX_ROOMS`); courtyards come on top.
    pub rooms: usize,
    /// The number of floors (`1..=rooms`); rooms are shared out evenly.
    pub floors: usize,
    /// The seed.
    pub seed: u64,
}

/// What a cell of a building is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellKind {
    /// A room on a floor (0 is the ground floor).
    Room {
        /// The floor.
        floor: usize,
    },
    /// A courtyard, open over all floors.
    Courtyard,
}

/// What a portal of a building is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PortalKind {
    /// A door between two rooms of a floor.
    Door,
    /// A window between a room and a courtyard.
    Window,
    /// A stairwell opening between a room and the room above it.
    Stairwell,
}

/// A generated building: the model plus the geometry of its cells.
#[derive(Debug, Clone)]
pub struct Building {
    /// The cell/portal model: rooms are cells `0..rooms`, courtyards follow.
    pub model: Model,
    /// Every cell's box, `[min, max]`.
    pub boxes: Vec<[[f64; 3]; 2]>,
    /// Every cell's kind.
    pub kinds: Vec<CellKind>,
    /// Every portal's kind.
    pub portal_kinds: Vec<PortalKind>,
    /// The number of rooms.
    pub rooms: usize,
    /// The number of floors.
    pub floors: usize,
}

/// Options out of range.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BuildingError(pub String);

impl fmt::Display for BuildingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BuildingError {}

impl Building {
    /// The model as JSON plus informational `"boxes"` (every cell's
    /// `[[x0, y0, z0], [x1, y1, z1]]`) and `"kinds"` (`"room"` or
    /// `"courtyard"`), which [`Model::from_json`] ignores.
    pub fn to_json(&self) -> String {
        #[derive(serde::Serialize)]
        struct Out<'a> {
            cells: usize,
            portals: Vec<OutPortal<'a>>,
            boxes: &'a [[[f64; 3]; 2]],
            kinds: Vec<&'static str>,
        }
        #[derive(serde::Serialize)]
        struct OutPortal<'a> {
            cells: [usize; 2],
            polygon: &'a [[f64; 3]],
        }
        let out = Out {
            cells: self.model.cells,
            portals: self
                .model
                .portals
                .iter()
                .map(|p| OutPortal {
                    cells: p.cells,
                    polygon: &p.polygon,
                })
                .collect(),
            boxes: &self.boxes,
            kinds: self
                .kinds
                .iter()
                .map(|k| match k {
                    CellKind::Room { .. } => "room",
                    CellKind::Courtyard => "courtyard",
                })
                .collect(),
        };
        serde_json::to_string(&out).expect("a building serialises")
    }
}

#[derive(Debug, Clone, Copy)]
struct Rect {
    x0: i64,
    y0: i64,
    x1: i64,
    y1: i64,
}

/// An edge of a footprint on a grid line: `at` is the line's coordinate,
/// `[lo, hi]` the extent along it, `low_side` whether the owner lies on the
/// lower-coordinate side of the line.
#[derive(Debug, Clone, Copy)]
struct Edge {
    at: i64,
    lo: i64,
    hi: i64,
    owner: Owner,
    low_side: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Owner {
    Room(u32),
    Court(u32),
}

/// Generates a building (see the [module documentation](self)).
pub fn generate(opts: &BuildingOptions) -> Result<Building, BuildingError> {
    let BuildingOptions {
        rooms,
        floors,
        seed,
    } = *opts;
    if rooms == 0 || rooms > MAX_ROOMS {
        return Err(BuildingError(format!(
            "rooms must be in 1..={MAX_ROOMS}, not {rooms}"
        )));
    }
    if floors == 0 || floors > rooms {
        return Err(BuildingError(format!(
            "floors must be in 1..=rooms ({rooms}), not {floors}"
        )));
    }
    let mut rng = SplitMix64::new(seed);
    let per_floor_max = rooms.div_ceil(floors);
    let columns = ((per_floor_max as f64).sqrt().ceil() as usize).max(4);
    let mut colx = vec![0i64];
    for _ in 0..columns {
        let w = MODULE_MIN + rng.range_inclusive(0, (MODULE_MAX - MODULE_MIN) as usize) as i64;
        colx.push(colx.last().unwrap() + w);
    }
    let mut rowy = vec![0i64];
    let is_court = |i: usize, j: usize| {
        let (ci, cj) = (i % 5, j % 5);
        (ci == 1 || ci == 2) && (cj == 1 || cj == 2) && (i / 5) * 5 + 2 < columns
    };

    let mut boxes: Vec<[[f64; 3]; 2]> = Vec::with_capacity(rooms + rooms / 8);
    let mut kinds: Vec<CellKind> = Vec::with_capacity(rooms + rooms / 8);
    let mut rects: Vec<Rect> = Vec::with_capacity(rooms);
    // Per floor: the rooms covering each module (row-major id), up to two.
    let mut module_rooms: Vec<Vec<[u32; 2]>> = Vec::with_capacity(floors);
    const NO: u32 = u32::MAX;

    for f in 0..floors {
        let quota = rooms / floors + usize::from(f < rooms % floors);
        let mut left = quota;
        let mut cover: Vec<[u32; 2]> = Vec::new();
        let mut j = 0usize;
        'fill: loop {
            while rowy.len() < j + 2 {
                let h =
                    MODULE_MIN + rng.range_inclusive(0, (MODULE_MAX - MODULE_MIN) as usize) as i64;
                rowy.push(rowy.last().unwrap() + h);
            }
            if cover.len() < (j + 1) * columns {
                cover.resize((j + 1) * columns, [NO, NO]);
            }
            let mut i = 0usize;
            while i < columns {
                if left == 0 {
                    break 'fill;
                }
                if is_court(i, j) || cover[j * columns + i][0] != NO {
                    i += 1;
                    continue;
                }
                let m = Rect {
                    x0: colx[i],
                    x1: colx[i + 1],
                    y0: rowy[j],
                    y1: rowy[j + 1],
                };
                let r = rng.next_f64();
                let mut add = |rect: Rect, rects: &mut Vec<Rect>| -> u32 {
                    let id = rects.len() as u32;
                    rects.push(rect);
                    boxes.push([
                        [
                            rect.x0 as f64,
                            rect.y0 as f64,
                            (FLOOR_HEIGHT * f as i64) as f64,
                        ],
                        [
                            rect.x1 as f64,
                            rect.y1 as f64,
                            (FLOOR_HEIGHT * (f as i64 + 1)) as f64,
                        ],
                    ]);
                    kinds.push(CellKind::Room { floor: f });
                    id
                };
                if (i, j) != (0, 0) && r < P_SPLIT && left >= 2 {
                    let along_x = rng.next_u64() & 1 == 0;
                    let (lo, hi) = if along_x { (m.x0, m.x1) } else { (m.y0, m.y1) };
                    let s = lo
                        + SPLIT_MIN
                        + rng.range_inclusive(0, (hi - lo - 2 * SPLIT_MIN) as usize) as i64;
                    let (a, b) = if along_x {
                        (Rect { x1: s, ..m }, Rect { x0: s, ..m })
                    } else {
                        (Rect { y1: s, ..m }, Rect { y0: s, ..m })
                    };
                    let ia = add(a, &mut rects);
                    let ib = add(b, &mut rects);
                    cover[j * columns + i] = [ia, ib];
                    left -= 2;
                    i += 1;
                } else if r < P_SPLIT + P_MERGE && i + 1 < columns && !is_court(i + 1, j) {
                    let id = add(
                        Rect {
                            x1: colx[i + 2],
                            ..m
                        },
                        &mut rects,
                    );
                    cover[j * columns + i] = [id, NO];
                    cover[j * columns + i + 1] = [id, NO];
                    left -= 1;
                    i += 2;
                } else {
                    let id = add(m, &mut rects);
                    cover[j * columns + i] = [id, NO];
                    left -= 1;
                    i += 1;
                }
            }
            j += 1;
        }
        module_rooms.push(cover);
    }
    debug_assert_eq!(rects.len(), rooms);

    let mut portals: Vec<Portal> = Vec::with_capacity(rooms * 3);
    let mut portal_kinds: Vec<PortalKind> = Vec::with_capacity(rooms * 3);
    let total_rows = rowy.len() - 1;
    // Courtyard blocks that fit in the generated rows.
    let mut courts: Vec<Rect> = Vec::new();
    for bj in 0.. {
        if bj * 5 + 3 > total_rows {
            break;
        }
        for bi in 0..columns / 5 + 1 {
            if bi * 5 + 2 < columns {
                courts.push(Rect {
                    x0: colx[bi * 5 + 1],
                    x1: colx[bi * 5 + 3],
                    y0: rowy[bj * 5 + 1],
                    y1: rowy[bj * 5 + 3],
                });
            }
        }
    }
    let mut court_cell: Vec<Option<usize>> = vec![None; courts.len()];
    let mut court_windows: Vec<usize> = vec![0; courts.len()];
    let mut court_first: Vec<Option<(usize, usize, Wall)>> = vec![None; courts.len()];

    // Rooms of each floor, in id order.
    let mut floor_start = Vec::with_capacity(floors + 1);
    {
        let mut acc = 0;
        for f in 0..floors {
            floor_start.push(acc);
            acc += rooms / floors + usize::from(f < rooms % floors);
        }
        floor_start.push(acc);
    }

    for f in 0..floors {
        let z0 = FLOOR_HEIGHT * f as i64;
        let ids = floor_start[f]..floor_start[f + 1];
        let mut walls = shared_walls(&rects, ids.clone(), &courts);
        // Doors: a random spanning tree plus extra doors.
        let mut door_walls: Vec<Wall> = walls
            .iter()
            .filter(|w| matches!(w.b, Owner::Room(_)) && w.hi - w.lo >= 4)
            .copied()
            .collect();
        for k in (1..door_walls.len()).rev() {
            let r = rng.range_inclusive(0, k);
            door_walls.swap(k, r);
        }
        let mut uf = UnionFind::new(ids.len());
        let base = ids.start;
        for w in &door_walls {
            let (Owner::Room(a), Owner::Room(b)) = (w.a, w.b) else {
                unreachable!()
            };
            let joined = uf.union(a as usize - base, b as usize - base);
            if joined || rng.next_f64() < P_EXTRA_DOOR {
                let width = 2 + rng.range_inclusive(0, (w.hi - w.lo - 4).min(2) as usize) as i64;
                let d0 =
                    w.lo + 1 + rng.range_inclusive(0, (w.hi - w.lo - 2 - width) as usize) as i64;
                portals.push(wall_portal(
                    w,
                    [a as usize, b as usize],
                    d0,
                    d0 + width,
                    z0 + DOOR_Z.0,
                    z0 + DOOR_Z.1,
                ));
                portal_kinds.push(PortalKind::Door);
            }
        }
        // Windows.
        walls.retain(|w| matches!(w.b, Owner::Court(_)) && w.hi - w.lo >= 4);
        for w in &walls {
            let (Owner::Room(a), Owner::Court(c)) = (w.a, w.b) else {
                unreachable!()
            };
            let c = c as usize;
            if court_first[c].is_none() {
                court_first[c] = Some((a as usize, f, *w));
            }
            if rng.next_f64() < P_WINDOW {
                let cell = *court_cell[c].get_or_insert_with(|| {
                    let id = boxes.len();
                    push_court(&mut boxes, &mut kinds, courts[c], floors);
                    id
                });
                push_window(
                    &mut portals,
                    &mut portal_kinds,
                    &mut rng,
                    w,
                    a as usize,
                    cell,
                    f,
                );
                court_windows[c] += 1;
            }
        }
    }
    // At least one window for every courtyard next to a room.
    for c in 0..courts.len() {
        if court_windows[c] == 0 {
            if let Some((a, f, w)) = court_first[c] {
                let cell = *court_cell[c].get_or_insert_with(|| {
                    let id = boxes.len();
                    push_court(&mut boxes, &mut kinds, courts[c], floors);
                    id
                });
                push_window(&mut portals, &mut portal_kinds, &mut rng, &w, a, cell, f);
            }
        }
    }
    // Stairwells.
    for f in 0..floors.saturating_sub(1) {
        let below = &module_rooms[f];
        let above = &module_rooms[f + 1];
        let n = below.len().min(above.len());
        let z = FLOOR_HEIGHT * (f as i64 + 1);
        for m in 0..n {
            if below[m][0] == NO || above[m][0] == NO {
                continue;
            }
            let (i, j) = (m % columns, m / columns);
            let (mx0, mx1, my0, my1) = (colx[i], colx[i + 1], rowy[j], rowy[j + 1]);
            let (ox, oy) = if m == 0 {
                ((mx0 + mx1) / 2 - 1, (my0 + my1) / 2 - 1)
            } else {
                if rng.next_u64() % STAIR_ONE_IN != 0 {
                    continue;
                }
                (
                    mx0 + 1 + rng.range_inclusive(0, (mx1 - mx0 - 4) as usize) as i64,
                    my0 + 1 + rng.range_inclusive(0, (my1 - my0 - 4) as usize) as i64,
                )
            };
            let inside = |r: &Rect| ox > r.x0 && ox + 2 < r.x1 && oy > r.y0 && oy + 2 < r.y1;
            let pick = |cov: [u32; 2]| {
                cov.iter()
                    .copied()
                    .find(|&id| id != NO && inside(&rects[id as usize]))
            };
            let (Some(a), Some(b)) = (pick(below[m]), pick(above[m])) else {
                continue;
            };
            let (x0, x1, y0, y1, zf) = (
                ox as f64,
                (ox + 2) as f64,
                oy as f64,
                (oy + 2) as f64,
                z as f64,
            );
            let poly = vec![[x0, y0, zf], [x1, y0, zf], [x1, y1, zf], [x0, y1, zf]];
            // Normal into the room below: −z.
            portals.push(Portal::new(
                [a as usize, b as usize],
                orient(poly, 2, false),
            ));
            portal_kinds.push(PortalKind::Stairwell);
        }
    }
    let cells = boxes.len();
    let model = Model::new(cells, portals, None)
        .map_err(|e| BuildingError(format!("internal error: generated an invalid model: {e}")))?;
    Ok(Building {
        model,
        boxes,
        kinds,
        portal_kinds,
        rooms,
        floors,
    })
}

fn push_court(boxes: &mut Vec<[[f64; 3]; 2]>, kinds: &mut Vec<CellKind>, r: Rect, floors: usize) {
    boxes.push([
        [r.x0 as f64, r.y0 as f64, 0.0],
        [
            r.x1 as f64,
            r.y1 as f64,
            (FLOOR_HEIGHT * floors as i64) as f64,
        ],
    ]);
    kinds.push(CellKind::Courtyard);
}

#[allow(clippy::too_many_arguments)]
fn push_window(
    portals: &mut Vec<Portal>,
    kinds: &mut Vec<PortalKind>,
    rng: &mut SplitMix64,
    w: &Wall,
    room: usize,
    court: usize,
    floor: usize,
) {
    let z0 = FLOOR_HEIGHT * floor as i64;
    let width = 2 + rng.range_inclusive(0, (w.hi - w.lo - 4).min(4) as usize) as i64;
    let d0 = w.lo + 1 + rng.range_inclusive(0, (w.hi - w.lo - 2 - width) as usize) as i64;
    portals.push(wall_portal(
        w,
        [room, court],
        d0,
        d0 + width,
        z0 + WINDOW_Z.0,
        z0 + WINDOW_Z.1,
    ));
    kinds.push(PortalKind::Window);
}

/// A wall shared by `a` (a room) and `b` (a room or a courtyard): the plane
/// `axis = at` (axis 0: x, 1: y) and the extent `[lo, hi]` along the other
/// horizontal axis; `a_low` whether `a` lies on the lower side.
#[derive(Debug, Clone, Copy)]
struct Wall {
    axis: usize,
    at: i64,
    lo: i64,
    hi: i64,
    a: Owner,
    b: Owner,
    a_low: bool,
}

/// The walls the rooms `ids` share with each other and with courtyards, in a
/// deterministic order.
fn shared_walls(rects: &[Rect], ids: std::ops::Range<usize>, courts: &[Rect]) -> Vec<Wall> {
    let mut out = Vec::new();
    for axis in 0..2 {
        let mut edges: Vec<Edge> = Vec::with_capacity(2 * (ids.len() + courts.len()));
        let mut push = |r: &Rect, owner: Owner| {
            let (a0, a1, lo, hi) = if axis == 0 {
                (r.x0, r.x1, r.y0, r.y1)
            } else {
                (r.y0, r.y1, r.x0, r.x1)
            };
            // The owner's high edge has it on the low side.
            edges.push(Edge {
                at: a1,
                lo,
                hi,
                owner,
                low_side: true,
            });
            edges.push(Edge {
                at: a0,
                lo,
                hi,
                owner,
                low_side: false,
            });
        };
        for id in ids.clone() {
            push(&rects[id], Owner::Room(id as u32));
        }
        for (c, r) in courts.iter().enumerate() {
            push(r, Owner::Court(c as u32));
        }
        edges.sort_by_key(|e| (e.at, e.low_side, e.lo));
        let mut k = 0;
        while k < edges.len() {
            let at = edges[k].at;
            let mut end = k;
            while end < edges.len() && edges[end].at == at {
                end += 1;
            }
            let group = &edges[k..end];
            let split = group.iter().position(|e| e.low_side).unwrap_or(group.len());
            let (highs, lows) = group.split_at(split); // highs: owner above the line
            let (mut p, mut q) = (0, 0);
            while p < lows.len() && q < highs.len() {
                let (l, h) = (&lows[p], &highs[q]);
                let lo = l.lo.max(h.lo);
                let hi = l.hi.min(h.hi);
                if hi > lo {
                    // Orient so that `a` is a room.
                    let (a, b, a_low) = match (l.owner, h.owner) {
                        (Owner::Court(_), Owner::Court(_)) => (None, None, true),
                        (Owner::Court(_), room) => (Some(room), Some(l.owner), false),
                        (room, other) => (Some(room), Some(other), true),
                    };
                    if let (Some(a), Some(b)) = (a, b) {
                        out.push(Wall {
                            axis,
                            at,
                            lo,
                            hi,
                            a,
                            b,
                            a_low,
                        });
                    }
                }
                if l.hi < h.hi {
                    p += 1;
                } else {
                    q += 1;
                }
            }
            k = end;
        }
    }
    out
}

/// The rectangle `[d0, d1] × [z0, z1]` in a wall, oriented with its normal
/// into `cells[0]` (the wall's `a`).
fn wall_portal(w: &Wall, cells: [usize; 2], d0: i64, d1: i64, z0: i64, z1: i64) -> Portal {
    let at = w.at as f64;
    let (d0, d1, z0, z1) = (d0 as f64, d1 as f64, z0 as f64, z1 as f64);
    let poly = if w.axis == 0 {
        vec![[at, d0, z0], [at, d1, z0], [at, d1, z1], [at, d0, z1]]
    } else {
        vec![[d0, at, z0], [d1, at, z0], [d1, at, z1], [d0, at, z1]]
    };
    // `a` on the low side: the normal must point towards −axis.
    Portal::new(cells, orient(poly, w.axis, !w.a_low))
}

/// Orients an axis-aligned rectangle so that its Quake normal
/// `(p0 − p1) × (p2 − p1)` points towards `+axis` if `positive`, else `−axis`.
fn orient(mut poly: Vec<[f64; 3]>, axis: usize, positive: bool) -> Vec<[f64; 3]> {
    let (p0, p1, p2) = (poly[0], poly[1], poly[2]);
    let u = [p0[0] - p1[0], p0[1] - p1[1], p0[2] - p1[2]];
    let v = [p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]];
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    if (n[axis] > 0.0) != positive {
        poly.reverse();
    }
    poly
}

struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    fn new(n: usize) -> UnionFind {
        UnionFind {
            parent: (0..n as u32).collect(),
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] as usize != x {
            let p = self.parent[x] as usize;
            self.parent[x] = self.parent[p];
            x = p;
        }
        x
    }

    /// Joins the sets of `a` and `b`; whether they were apart.
    fn union(&mut self, a: usize, b: usize) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        self.parent[ra] = rb as u32;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_building_is_valid() {
        for (rooms, floors) in [(1, 1), (10, 1), (10, 3), (57, 2), (200, 4)] {
            let b = generate(&BuildingOptions {
                rooms,
                floors,
                seed: 7,
            })
            .unwrap();
            assert_eq!(b.rooms, rooms);
            assert!(b.model.is_connected(), "{rooms} rooms, {floors} floors");
            assert_eq!(b.boxes.len(), b.model.cells);
            assert!(b.model.portals.iter().all(|p| p.convex));
        }
    }
}
