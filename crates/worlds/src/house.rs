//! Generated houses: `objloc world generate --seed N [--rooms R] [--meshes DIR] --out W.toml`.
//!
//! 1. **Rooms**: R rooms tile a rectangle in one row (R ≤ 2) or two; column widths 3.6–5.6 m,
//!    row depths 3.6–5.0 m; with an odd R in two rows the last column is one deep room.
//! 2. **Doors**, 1.0 m wide, on a random spanning tree of the rooms that share a wall (plus, with
//!    probability 0.3, one more door, so some houses have a loop); each door at least 0.3 m from
//!    a corner. The interior walls are the shared walls minus the doors; the outer walls are the
//!    map bounds. Both are in the world file (`[scene] walls`, `[map] bounds`), and
//!    `W-map.yaml` beside it is the house as a ROS map (walls and furniture outlines) for
//!    `localize --grid`.
//! 3. **Furniture**, from the meshes of a folder, classes recognized by file name
//!    ([`Kind::of_name`]): a bedroom has a bed with its back to a wall and night stands on both
//!    sides of it, a cabinet, a bin; a dining room a table with chairs around it facing it, a
//!    cabinet, a bin; a living room a sofa against a wall, a cabinet, a chair, a bin. Room kinds
//!    are drawn among those the folder can furnish. Each footprint is the mesh's
//!    ([`Footprint::of_mesh`]), turned by the heading; no two overlap (0.1 m apart), none stands
//!    in a door's 0.8 m × 1.0 m approach on either side.
//! 4. **A tour**: a depth-first walk of the door tree from a random room, through the middle of
//!    every door (a waypoint 0.6 m before and after it), between the doors by A* over the free
//!    cells inflated by the robot's radius plus 0.2 m, shortened by line of sight. The path is
//!    then driven as the simulator drives it and checked (`objloc_sim::path_check`); a piece of
//!    furniture that blocks it is taken out, a waypoint the robot would circle is dropped.
//!    The file sets `path.reversible` (odd simulation seeds drive the tour backwards) and a
//!    `path.jitter` of 0.05 m, checked for simulation seeds 0–7 (0 if any of them failed).
//!
//! Every draw comes from `stream(seed, [WORLD_GEN, …])`: the same seed writes the same file.

use crate::WorldsError;
use crate::footprint::{Footprint, Kind, convex_gap};
use crate::plan::Raster;
use crate::round4;
use objloc_core::Se2;
use objloc_core::object_map::{Bounds, MAP_VERSION, MapObject, ObjectMap};
use objloc_core::odometry::OdometryNoise;
use objloc_core::rng::{Rng, label, stream};
use objloc_sim::World;
use objloc_sim::path_check::{PathError, check_path, obstacles};
use objloc_sim::scene3d::{SceneSpec, WallSpec};
use objloc_sim::world::{PathSpec, SensorSettings, WORLD_VERSION};
use rand::RngExt;
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::{Path, PathBuf};

/// What to generate.
#[derive(Debug, Clone, PartialEq)]
pub struct HouseConfig {
    /// Seed of every draw.
    pub seed: u64,
    /// Number of rooms (1–12).
    pub rooms: usize,
    /// The mesh folder (`<name>.{ply,obj,off,stl}`, z up, origin at the bottom centre).
    pub meshes_dir: PathBuf,
    /// The robot's radius the tour keeps clear (metres).
    pub robot_radius: f64,
}

impl Default for HouseConfig {
    fn default() -> Self {
        HouseConfig {
            seed: 1,
            rooms: 4,
            meshes_dir: PathBuf::from("../shared/data/meshes"),
            robot_radius: objloc_sim::path_check::DEFAULT_ROBOT_RADIUS,
        }
    }
}

/// What a room is furnished as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoomKind {
    /// Bed, night stands, cabinet, bin.
    Bedroom,
    /// Table with chairs, cabinet, bin.
    Dining,
    /// Sofa, cabinet, chair, bin.
    Living,
    /// Whatever the folder has, against the walls.
    Other,
}

/// A rectangular room.
#[derive(Debug, Clone, PartialEq)]
pub struct Room {
    /// Lower-left corner.
    pub min: [f64; 2],
    /// Upper-right corner.
    pub max: [f64; 2],
    /// What it is furnished as.
    pub kind: RoomKind,
}

/// A door between two rooms.
#[derive(Debug, Clone, PartialEq)]
pub struct Door {
    /// The rooms it joins.
    pub rooms: (usize, usize),
    /// Its centre.
    pub centre: [f64; 2],
    /// Unit normal, from the first room into the second.
    pub normal: [f64; 2],
}

/// Door width (metres).
pub const DOOR_WIDTH: f64 = 1.0;

/// A generated house.
#[derive(Debug, Clone)]
pub struct House {
    /// The world (inline map, walls, path, meshes).
    pub world: World,
    /// The rooms.
    pub rooms: Vec<Room>,
    /// The doors.
    pub doors: Vec<Door>,
    /// The footprint polygon of each map object, in map order.
    pub footprints: Vec<Vec<[f64; 2]>>,
}

/// A furniture mesh of the folder.
#[derive(Debug, Clone)]
struct Piece {
    class: String,
    kind: Kind,
    fp: Footprint,
}

fn rng(seed: u64, purpose: u64, k: u64) -> Rng {
    stream(seed, &[label::WORLD_GEN, purpose, k])
}

/// The furniture meshes of `dir`, sorted by class.
fn pieces(dir: &Path) -> Result<Vec<Piece>, WorldsError> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| WorldsError::Format(objloc_core::FormatError::io(dir, e)))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            p.extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| ["ply", "obj", "off", "stl"].contains(&e.to_lowercase().as_str()))
        })
        .collect();
    files.sort();
    let mut out: Vec<Piece> = Vec::new();
    for f in files {
        let Some(class) = f.file_stem().and_then(|s| s.to_str()).map(str::to_string) else {
            continue;
        };
        let Some(kind) = Kind::of_name(&class) else {
            continue;
        };
        if out.iter().any(|p| p.class == class) {
            continue;
        }
        let mesh = objloc_mesh::load_mesh(&f)?;
        out.push(Piece {
            class,
            kind,
            fp: Footprint::of_mesh(&mesh),
        });
    }
    if out.is_empty() {
        return Err(WorldsError::NoFurniture(format!(
            "{}: no mesh named as furniture (bed, night stand, table, chair, sofa, cabinet, bin)",
            dir.display()
        )));
    }
    Ok(out)
}

/// A placed object.
#[derive(Debug, Clone)]
struct Placed {
    piece: usize,
    pose: Se2,
    poly: Vec<[f64; 2]>,
}

struct Furnisher<'a> {
    pieces: &'a [Piece],
    rooms: &'a [Room],
    keep_out: Vec<Vec<[f64; 2]>>,
    placed: Vec<Placed>,
}

impl Furnisher<'_> {
    fn fits(&self, room: usize, poly: &[[f64; 2]]) -> bool {
        let r = &self.rooms[room];
        let m = 0.05;
        poly.iter().all(|p| {
            p[0] >= r.min[0] + m
                && p[0] <= r.max[0] - m
                && p[1] >= r.min[1] + m
                && p[1] <= r.max[1] - m
        }) && self.placed.iter().all(|o| convex_gap(&o.poly, poly) >= 0.1)
            && self.keep_out.iter().all(|k| convex_gap(k, poly) >= 0.0)
    }

    fn add(&mut self, room: usize, piece: usize, pose: Se2) -> bool {
        let poly = self.pieces[piece].fp.at(pose);
        if !self.fits(room, &poly) {
            return false;
        }
        self.placed.push(Placed { piece, pose, poly });
        true
    }

    /// The pose of `piece` with its back to wall `side` of `room` (0: y = min, 1: x = max,
    /// 2: y = max, 3: x = min), its low end along the wall at `u_low`, `gap` from the wall.
    fn against(&self, room: usize, piece: usize, side: usize, u_low: f64, gap: f64) -> Se2 {
        let r = &self.rooms[room];
        let a = [-FRAC_PI_2, 0.0, FRAC_PI_2, PI][side];
        let wall = [-r.min[1], r.max[0], r.max[1], -r.min[0]][side];
        flush(&self.pieces[piece].fp, a, wall, u_low, gap)
    }

    /// The wall's extent along its tangent, for `side`.
    fn along(&self, room: usize, side: usize) -> (f64, f64) {
        let r = &self.rooms[room];
        match side {
            0 => (r.min[0], r.max[0]),
            1 => (r.min[1], r.max[1]),
            2 => (-r.max[0], -r.min[0]),
            _ => (-r.max[1], -r.min[1]),
        }
    }

    /// Tries `tries` seeded spots along the walls for `piece`.
    fn on_a_wall(&mut self, room: usize, piece: usize, g: &mut Rng, tries: usize) -> Option<usize> {
        for _ in 0..tries {
            let side = g.random_range(0..4usize);
            let (lo, hi) = self.along(room, side);
            let len = along_length(
                &self.pieces[piece].fp,
                [-FRAC_PI_2, 0.0, FRAC_PI_2, PI][side],
            );
            if hi - lo < len + 0.2 {
                continue;
            }
            let u = lo + 0.1 + g.random::<f64>() * (hi - lo - len - 0.2);
            let pose = self.against(room, piece, side, u, 0.05);
            if self.add(room, piece, pose) {
                return Some(side);
            }
        }
        None
    }
}

/// Length of a footprint along the tangent of a wall with outward normal angle `a`, its back
/// turned to the wall.
fn along_length(fp: &Footprint, a: f64) -> f64 {
    let theta = a - fp.back;
    let poly = fp.at(Se2::new(0.0, 0.0, theta));
    let t = [-a.sin(), a.cos()];
    let (lo, hi) = extent(&poly, t);
    hi - lo
}

fn extent(poly: &[[f64; 2]], dir: [f64; 2]) -> (f64, f64) {
    poly.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            let d = p[0] * dir[0] + p[1] * dir[1];
            (lo.min(d), hi.max(d))
        })
}

/// The pose of footprint `fp` with its back along the outward normal at angle `a`, against the
/// line `n·p = wall` (`gap` short of it), its low end along the tangent at `u_low`.
fn flush(fp: &Footprint, a: f64, wall: f64, u_low: f64, gap: f64) -> Se2 {
    let theta = a - fp.back;
    let poly = fp.at(Se2::new(0.0, 0.0, theta));
    let n = [a.cos(), a.sin()];
    let t = [-a.sin(), a.cos()];
    let (_, hn) = extent(&poly, n);
    let (lt, _) = extent(&poly, t);
    let cn = wall - gap - hn;
    let ct = u_low - lt;
    Se2::new(cn * n[0] + ct * t[0], cn * n[1] + ct * t[1], theta)
}

/// Generates a house (see the module docs). The world's paths are absolute, so the file can be
/// written anywhere; `base_dir` is the meshes' parent.
///
/// # Errors
/// [`WorldsError`] for an unreadable mesh folder, one without furniture, or a house in which
/// no tour could be planned.
pub fn generate(cfg: &HouseConfig) -> Result<House, WorldsError> {
    let seed = cfg.seed;
    let meshes_dir = std::path::absolute(&cfg.meshes_dir)
        .map_err(|e| WorldsError::Format(objloc_core::FormatError::io(&cfg.meshes_dir, e)))?;
    let pieces = pieces(&meshes_dir)?;
    let n_rooms = cfg.rooms.clamp(1, 12);
    // 1. Rooms.
    let rows = if n_rooms <= 2 { 1 } else { 2 };
    let cols = n_rooms.div_ceil(rows);
    let mut g = rng(seed, 1, 0);
    let widths: Vec<f64> = (0..cols)
        .map(|_| round4(3.6 + 2.0 * g.random::<f64>()))
        .collect();
    let depths: Vec<f64> = (0..rows)
        .map(|_| round4(3.6 + 1.4 * g.random::<f64>()))
        .collect();
    let xs: Vec<f64> = std::iter::once(0.0)
        .chain(widths.iter().scan(0.0, |s, w| {
            *s = round4(*s + w);
            Some(*s)
        }))
        .collect();
    let ys: Vec<f64> = std::iter::once(0.0)
        .chain(depths.iter().scan(0.0, |s, d| {
            *s = round4(*s + d);
            Some(*s)
        }))
        .collect();
    let mut rooms: Vec<Room> = Vec::new();
    for c in 0..cols {
        if rows == 2 && c == cols - 1 && n_rooms % 2 == 1 {
            rooms.push(Room {
                min: [xs[c], ys[0]],
                max: [xs[c + 1], ys[2]],
                kind: RoomKind::Other,
            });
            continue;
        }
        for r in 0..rows {
            rooms.push(Room {
                min: [xs[c], ys[r]],
                max: [xs[c + 1], ys[r + 1]],
                kind: RoomKind::Other,
            });
        }
    }
    // 2. Shared walls and doors.
    let mut shared: Vec<(usize, usize, [[f64; 2]; 2])> = Vec::new();
    for a in 0..rooms.len() {
        for b in a + 1..rooms.len() {
            let (ra, rb) = (&rooms[a], &rooms[b]);
            if (ra.max[0] - rb.min[0]).abs() < 1e-9 {
                let (lo, hi) = (ra.min[1].max(rb.min[1]), ra.max[1].min(rb.max[1]));
                if hi - lo > 1e-9 {
                    shared.push((a, b, [[ra.max[0], lo], [ra.max[0], hi]]));
                }
            } else if (ra.max[1] - rb.min[1]).abs() < 1e-9 {
                let (lo, hi) = (ra.min[0].max(rb.min[0]), ra.max[0].min(rb.max[0]));
                if hi - lo > 1e-9 {
                    shared.push((a, b, [[lo, ra.max[1]], [hi, ra.max[1]]]));
                }
            }
        }
    }
    let mut order: Vec<usize> = (0..shared.len()).collect();
    let mut g = rng(seed, 2, 0);
    for i in (1..order.len()).rev() {
        order.swap(i, g.random_range(0..=i));
    }
    let mut parent: Vec<usize> = (0..rooms.len()).collect();
    fn find(p: &mut [usize], x: usize) -> usize {
        let mut x = x;
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    let mut door_of = vec![None; shared.len()];
    let mut extra_done = false;
    for &k in &order {
        let (a, b, seg) = shared[k];
        let len = (seg[1][0] - seg[0][0]).hypot(seg[1][1] - seg[0][1]);
        if len < DOOR_WIDTH + 0.6 {
            continue;
        }
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        let loop_door = ra == rb;
        if loop_door && (extra_done || g.random::<f64>() >= 0.3) {
            continue;
        }
        if loop_door {
            extra_done = true;
        } else {
            parent[ra] = rb;
        }
        let t = round4(0.3 + DOOR_WIDTH / 2.0 + g.random::<f64>() * (len - DOOR_WIDTH - 0.6));
        door_of[k] = Some(t);
    }
    let mut doors: Vec<Door> = Vec::new();
    let mut walls: Vec<WallSpec> = Vec::new();
    for (k, &(a, b, seg)) in shared.iter().enumerate() {
        let len = (seg[1][0] - seg[0][0]).hypot(seg[1][1] - seg[0][1]);
        let dir = [(seg[1][0] - seg[0][0]) / len, (seg[1][1] - seg[0][1]) / len];
        let at = |s: f64| {
            [
                round4(seg[0][0] + s * dir[0]),
                round4(seg[0][1] + s * dir[1]),
            ]
        };
        match door_of[k] {
            None => walls.push(WallSpec {
                polyline: vec![seg[0], seg[1]],
                height: 2.5,
            }),
            Some(t) => {
                walls.push(WallSpec {
                    polyline: vec![seg[0], at(t - DOOR_WIDTH / 2.0)],
                    height: 2.5,
                });
                walls.push(WallSpec {
                    polyline: vec![at(t + DOOR_WIDTH / 2.0), seg[1]],
                    height: 2.5,
                });
                // The shared wall runs along y (a vertical wall) or x; a is left of or below b.
                let normal = if dir[0].abs() < 0.5 {
                    [1.0, 0.0]
                } else {
                    [0.0, 1.0]
                };
                doors.push(Door {
                    rooms: (a, b),
                    centre: at(t),
                    normal,
                });
            }
        }
    }
    // Room kinds, among those the folder can furnish.
    let has = |k: Kind| pieces.iter().any(|p| p.kind == k);
    let mut kinds: Vec<RoomKind> = Vec::new();
    if has(Kind::Bed) {
        kinds.push(RoomKind::Bedroom);
    }
    if has(Kind::Table) {
        kinds.push(RoomKind::Dining);
    }
    if has(Kind::Sofa) {
        kinds.push(RoomKind::Living);
    }
    if kinds.is_empty() {
        kinds.push(RoomKind::Other);
    }
    let mut g = rng(seed, 3, 0);
    let offset = g.random_range(0..kinds.len());
    for (i, r) in rooms.iter_mut().enumerate() {
        r.kind = kinds[(i + offset) % kinds.len()];
    }
    // 3. Furniture.
    let keep_out: Vec<Vec<[f64; 2]>> = doors
        .iter()
        .map(|d| {
            let t = [-d.normal[1], d.normal[0]];
            let (hw, depth) = (DOOR_WIDTH / 2.0 + 0.3, 1.0);
            [(-hw, -depth), (hw, -depth), (hw, depth), (-hw, depth)]
                .iter()
                .map(|&(u, v)| {
                    [
                        d.centre[0] + u * t[0] + v * d.normal[0],
                        d.centre[1] + u * t[1] + v * d.normal[1],
                    ]
                })
                .collect()
        })
        .collect();
    let mut f = Furnisher {
        pieces: &pieces,
        rooms: &rooms,
        keep_out,
        placed: Vec::new(),
    };
    for room in 0..rooms.len() {
        furnish(&mut f, room, &mut rng(seed, 4, room as u64));
    }
    let mut placed = f.placed;
    // 4. The tour, taking out furniture that blocks it.
    let bounds = Bounds {
        min: [0.0, 0.0],
        max: [xs[cols], ys[rows]],
    };
    let free_space: Vec<Vec<[f64; 2]>> = rooms
        .iter()
        .map(|r| {
            let m = 0.1;
            vec![
                [r.min[0] + m, r.min[1] + m],
                [r.max[0] - m, r.min[1] + m],
                [r.max[0] - m, r.max[1] - m],
                [r.min[0] + m, r.max[1] - m],
            ]
        })
        .chain(doors.iter().map(|d| {
            let t = [-d.normal[1], d.normal[0]];
            let (hw, depth) = (DOOR_WIDTH / 2.0 - 0.05, 0.2);
            [(-hw, -depth), (hw, -depth), (hw, depth), (-hw, depth)]
                .iter()
                .map(|&(u, v)| {
                    [
                        round4(d.centre[0] + u * t[0] + v * d.normal[0]),
                        round4(d.centre[1] + u * t[1] + v * d.normal[1]),
                    ]
                })
                .collect()
        }))
        .collect();
    let start_room = rng(seed, 5, 0).random_range(0..rooms.len());
    let tour = tour_order(&rooms, &doors, start_room, &mut rng(seed, 5, 1));
    for _attempt in 0..40 {
        let world = make_world(
            cfg,
            &meshes_dir,
            &pieces,
            &placed,
            &walls,
            bounds,
            &free_space,
            Vec::new(),
        );
        let mut raster = Raster::new(bounds.min, bounds.max, 0.05);
        for s in [
            [
                [bounds.min[0], bounds.min[1]],
                [bounds.max[0], bounds.min[1]],
            ],
            [
                [bounds.max[0], bounds.min[1]],
                [bounds.max[0], bounds.max[1]],
            ],
            [
                [bounds.max[0], bounds.max[1]],
                [bounds.min[0], bounds.max[1]],
            ],
            [
                [bounds.min[0], bounds.max[1]],
                [bounds.min[0], bounds.min[1]],
            ],
        ] {
            raster.block_segment(s[0], s[1]);
        }
        for w in &walls {
            raster.block_segment(w.polyline[0], w.polyline[1]);
        }
        for p in &placed {
            raster.block_polygon(&p.poly);
        }
        let free = raster.inflated(cfg.robot_radius + 0.2);
        let mut points: Vec<[f64; 2]> = Vec::new();
        let mut blocked_at: Option<[f64; 2]> = None;
        for stop in &tour {
            let target = match *stop {
                Stop::Room(r) => {
                    let c = [
                        (rooms[r].min[0] + rooms[r].max[0]) / 2.0,
                        (rooms[r].min[1] + rooms[r].max[1]) / 2.0,
                    ];
                    free.nearest_free(c, 2.0).unwrap_or(c)
                }
                Stop::Door(d, side) => {
                    let dr = &doors[d];
                    let s = if side { 0.6 } else { -0.6 };
                    [
                        dr.centre[0] + s * dr.normal[0],
                        dr.centre[1] + s * dr.normal[1],
                    ]
                }
            };
            match points.last() {
                None => points.push(target),
                Some(&from) => match free.plan(from, target) {
                    Some(leg) => points.extend(leg),
                    None => {
                        blocked_at = Some(target);
                        break;
                    }
                },
            }
        }
        if let Some(at) = blocked_at {
            // Take out the piece nearest to where the tour got stuck.
            if placed.is_empty() {
                return Err(WorldsError::NoPath(format!(
                    "seed {seed}: no tour through the empty house"
                )));
            }
            let k = nearest_piece(&placed, at);
            placed.remove(k);
            continue;
        }
        let points: Vec<[f64; 2]> = points
            .iter()
            .map(|p| [round4(p[0]), round4(p[1])])
            .collect();
        let mut path = PathSpec {
            waypoints: dedup(points),
            step_length: 0.2,
            max_turn_deg: 35.0,
            look_at: None,
            jitter: 0.0,
            reversible: true,
        };
        let mut world = world;
        let obs = obstacles(&world)?;
        let mut fixed = false;
        for _ in 0..200 {
            match check_path(&path, &obs, cfg.robot_radius)
                .and_then(|()| check_path(&path.for_seed(1), &obs, cfg.robot_radius))
            {
                Ok(()) => {
                    fixed = true;
                    break;
                }
                Err(PathError::Circles { waypoint, .. }) if path.waypoints.len() > 2 => {
                    path.waypoints.remove(waypoint);
                }
                Err(PathError::Collides { at, .. }) => {
                    // Cut corners on arcs: add the polyline's nearest vertex again, so the
                    // robot turns on the spot's approach more tightly; else remove a piece.
                    let k = nearest_piece(&placed, at);
                    placed.remove(k);
                    break;
                }
                Err(_) => break,
            }
        }
        if !fixed {
            continue;
        }
        // The jitter, if simulation seeds 0–7 drive clear with it.
        path.jitter = 0.05;
        if (0..8).any(|s| check_path(&path.for_seed(s), &obs, cfg.robot_radius).is_err()) {
            path.jitter = 0.0;
        }
        world.path = path;
        let footprints = placed.iter().map(|p| p.poly.clone()).collect();
        return Ok(House {
            world,
            rooms,
            doors,
            footprints,
        });
    }
    Err(WorldsError::NoPath(format!(
        "seed {seed}: no collision-free tour after 40 attempts"
    )))
}

fn nearest_piece(placed: &[Placed], at: [f64; 2]) -> usize {
    let d = |p: &Placed| (p.pose.x - at[0]).hypot(p.pose.y - at[1]);
    (0..placed.len())
        .min_by(|&a, &b| d(&placed[a]).total_cmp(&d(&placed[b])))
        .unwrap_or(0)
}

/// Drops waypoints closer than 0.3 m to the previous one.
fn dedup(points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    for p in points {
        if out
            .last()
            .is_none_or(|q| (q[0] - p[0]).hypot(q[1] - p[1]) >= 0.3)
        {
            out.push(p);
        }
    }
    out
}

/// A stop of the tour.
#[derive(Debug, Clone, Copy)]
enum Stop {
    Room(usize),
    /// Door, and whether the point is on its normal's side.
    Door(usize, bool),
}

/// Depth-first over the door tree from `start`: each new room's middle, through each door's
/// middle, and back.
fn tour_order(rooms: &[Room], doors: &[Door], start: usize, g: &mut Rng) -> Vec<Stop> {
    let mut seen = vec![false; rooms.len()];
    let mut out = vec![Stop::Room(start)];
    fn visit(r: usize, doors: &[Door], seen: &mut [bool], out: &mut Vec<Stop>, g: &mut Rng) {
        seen[r] = true;
        let mut next: Vec<(usize, usize, bool)> = doors
            .iter()
            .enumerate()
            .filter_map(|(d, door)| {
                if door.rooms.0 == r {
                    Some((d, door.rooms.1, true))
                } else if door.rooms.1 == r {
                    Some((d, door.rooms.0, false))
                } else {
                    None
                }
            })
            .collect();
        for i in (1..next.len()).rev() {
            next.swap(i, g.random_range(0..=i));
        }
        for (d, other, forward) in next {
            if seen[other] {
                continue;
            }
            out.push(Stop::Door(d, !forward));
            out.push(Stop::Door(d, forward));
            out.push(Stop::Room(other));
            visit(other, doors, seen, out, g);
            out.push(Stop::Door(d, forward));
            out.push(Stop::Door(d, !forward));
        }
    }
    visit(start, doors, &mut seen, &mut out, g);
    // The walk ends where the last room was left; drop the final way back to the start.
    while matches!(out.last(), Some(Stop::Door(..))) && out.len() > 1 {
        out.pop();
    }
    out
}

fn pick(pieces: &[Piece], kind: Kind, g: &mut Rng) -> Option<usize> {
    let of: Vec<usize> = (0..pieces.len())
        .filter(|&i| pieces[i].kind == kind)
        .collect();
    (!of.is_empty()).then(|| of[g.random_range(0..of.len())])
}

fn furnish(f: &mut Furnisher<'_>, room: usize, g: &mut Rng) {
    let kind = f.rooms[room].kind;
    match kind {
        RoomKind::Bedroom => {
            if let Some(bed) = pick(f.pieces, Kind::Bed, g)
                && let Some(side) = f.on_a_wall(room, bed, g, 30)
            {
                // Night stands on both sides of the bed, along the same wall.
                let bed_pose = f.placed.last().expect("just placed").pose;
                let a = [-FRAC_PI_2, 0.0, FRAC_PI_2, PI][side];
                let t = [-a.sin(), a.cos()];
                let bed_poly = f.pieces[bed].fp.at(bed_pose);
                let (lo, hi) = extent(&bed_poly, t);
                if let Some(ns) = pick(f.pieces, Kind::NightStand, g) {
                    let len = along_length(&f.pieces[ns].fp, a);
                    for u in [lo - 0.12 - len, hi + 0.12] {
                        let pose = f.against(room, ns, side, u, 0.05);
                        f.add(room, ns, pose);
                    }
                }
            }
            if let Some(c) = pick(f.pieces, Kind::Cabinet, g) {
                f.on_a_wall(room, c, g, 30);
            }
        }
        RoomKind::Dining => {
            if let Some(table) = pick(f.pieces, Kind::Table, g) {
                dining_set(f, room, table, g);
            }
            if let Some(c) = pick(f.pieces, Kind::Cabinet, g) {
                f.on_a_wall(room, c, g, 30);
            }
        }
        RoomKind::Living => {
            if let Some(s) = pick(f.pieces, Kind::Sofa, g) {
                f.on_a_wall(room, s, g, 30);
            }
            if let Some(c) = pick(f.pieces, Kind::Cabinet, g) {
                f.on_a_wall(room, c, g, 30);
            }
            if let Some(c) = pick(f.pieces, Kind::Chair, g) {
                f.on_a_wall(room, c, g, 30);
            }
        }
        RoomKind::Other => {
            for p in 0..f.pieces.len() {
                f.on_a_wall(room, p, g, 10);
            }
        }
    }
    if let Some(b) = pick(f.pieces, Kind::Bin, g) {
        f.on_a_wall(room, b, g, 30);
    }
}

/// A table well inside the room, axis-aligned, with chairs on its long sides facing it.
fn dining_set(f: &mut Furnisher<'_>, room: usize, table: usize, g: &mut Rng) {
    let r = f.rooms[room].clone();
    let chair = pick(f.pieces, Kind::Chair, g);
    for _ in 0..30 {
        let theta = if g.random::<f64>() < 0.5 {
            0.0
        } else {
            FRAC_PI_2
        };
        let m = 1.2;
        if r.max[0] - r.min[0] < 2.0 * m || r.max[1] - r.min[1] < 2.0 * m {
            return;
        }
        let x = r.min[0] + m + g.random::<f64>() * (r.max[0] - r.min[0] - 2.0 * m);
        let y = r.min[1] + m + g.random::<f64>() * (r.max[1] - r.min[1] - 2.0 * m);
        let pose = Se2::new(round4(x), round4(y), theta);
        if !f.add(room, table, pose) {
            continue;
        }
        let Some(chair) = chair else { return };
        let poly = f.pieces[table].fp.at(pose);
        // The table's long axis.
        let (ex, ey) = (extent(&poly, [1.0, 0.0]), extent(&poly, [0.0, 1.0]));
        let long_x = ex.1 - ex.0 >= ey.1 - ey.0;
        let (long_lo, long_hi) = if long_x { ex } else { ey };
        let length = long_hi - long_lo;
        let offsets: Vec<f64> = if length >= 1.3 {
            vec![-length / 4.0, length / 4.0]
        } else {
            vec![0.0]
        };
        let centre = if long_x {
            (ex.0 + ex.1) / 2.0
        } else {
            (ey.0 + ey.1) / 2.0
        };
        for side in [-1.0, 1.0] {
            // The chair sits outside the table's long edge, its back away from the table: the
            // "wall" it stands against is the table edge, seen from the chair, whose outward
            // normal points away from the table.
            let a = if long_x {
                if side > 0.0 { FRAC_PI_2 } else { -FRAC_PI_2 }
            } else if side > 0.0 {
                0.0
            } else {
                PI
            };
            let n = [a.cos(), a.sin()];
            let edge = extent(&poly, n).1;
            let chair_fp = f.pieces[chair].fp;
            let back_out = Se2::new(0.0, 0.0, a - chair_fp.back);
            let cpoly = chair_fp.at(back_out);
            let (ln, _) = extent(&cpoly, n);
            let t = [-a.sin(), a.cos()];
            let (lt, ht) = extent(&cpoly, t);
            for &o in &offsets {
                let along = centre + o;
                // Tangent coordinate of the table point `along` on the long axis.
                let tp = if long_x { [along, 0.0] } else { [0.0, along] };
                let u = tp[0] * t[0] + tp[1] * t[1];
                let cn = edge + 0.15 - ln;
                let ct = u - (lt + ht) / 2.0;
                let pose = Se2::new(cn * n[0] + ct * t[0], cn * n[1] + ct * t[1], back_out.theta);
                f.add(room, chair, pose);
            }
        }
        return;
    }
}

#[allow(clippy::too_many_arguments)]
fn make_world(
    cfg: &HouseConfig,
    meshes_dir: &Path,
    pieces: &[Piece],
    placed: &[Placed],
    walls: &[WallSpec],
    bounds: Bounds,
    free_space: &[Vec<[f64; 2]>],
    waypoints: Vec<[f64; 2]>,
) -> World {
    let objects = placed
        .iter()
        .enumerate()
        .map(|(k, p)| MapObject {
            id: k as u32 + 1,
            class: pieces[p.piece].class.clone(),
            x: round4(p.pose.x),
            y: round4(p.pose.y),
            theta: round4(objloc_core::angle::wrap_pi(p.pose.theta)),
            radius: Some(round4(pieces[p.piece].fp.inner_radius())),
        })
        .collect();
    World {
        version: WORLD_VERSION,
        name: format!("house-{}-{}rooms", cfg.seed, cfg.rooms.clamp(1, 12)),
        map: Some(ObjectMap {
            version: MAP_VERSION,
            bounds,
            free_space: Some(free_space.to_vec()),
            objects,
        }),
        map_file: None,
        path: PathSpec {
            waypoints: if waypoints.len() >= 2 {
                waypoints
            } else {
                vec![[0.0, 0.0], [1.0, 0.0]]
            },
            step_length: 0.2,
            max_turn_deg: 35.0,
            look_at: None,
            jitter: 0.0,
            reversible: true,
        },
        odometry: OdometryNoise {
            alpha1: 0.01,
            alpha2: 0.002,
            alpha3: 0.004,
            alpha4: 0.002,
        },
        sensor: SensorSettings::default(),
        scene: Some(SceneSpec {
            models_dir: Some(meshes_dir.to_string_lossy().into_owned()),
            walls: walls.to_vec(),
            ..SceneSpec::default()
        }),
        base_dir: PathBuf::from("."),
    }
}

/// The world file's text.
///
/// # Errors
/// [`WorldsError::Write`] if the world does not serialize (it always should).
pub fn to_toml(world: &World, header: &str) -> Result<String, WorldsError> {
    let body = toml::to_string(world).map_err(|e| WorldsError::Write(e.to_string()))?;
    Ok(format!("{header}{body}"))
}
