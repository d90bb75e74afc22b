//! Is a world's path drivable? The robot, a disc of a given radius, is driven along the path
//! exactly as the simulator drives it ([`crate::trajectory::trace_waypoints`]: bounded turn rate,
//! corners cut on arcs), and every step is checked against
//!
//! - the walls: the map bounds, the `[scene]` wall strips and the occupied cells of a
//!   `[scene] floor_plan`;
//! - the objects' footprints: the outline of each object's mesh (its bounding rectangle in the
//!   mesh frame, turned by the object's heading; the `[scene] models_dir` mesh or the built-in
//!   the renderer would use), or the object's `radius` circle when no mesh has its class;
//! - circling: a leg that takes more steps than its length, a half turn and two spare steps
//!   need, which is what a waypoint inside the robot's turning circle (radius
//!   `step_length / (2 sin(max_turn / 2))`) causes, or a waypoint the robot gave up on.
//!
//! `objloc simulate` runs the check on the path its seed drives and refuses a failing one with
//! the one-line [`PathError`].

use crate::scene3d::{SceneError, SceneSpec};

use crate::trajectory::trace_waypoints;
use crate::world::{PathSpec, World};
use objloc_core::Se2;
use objloc_core::object_map::point_in_polygon;
use objloc_core::occupancy_grid::{Cell, OccupancyGrid};
use objloc_render::ClassMeshes;
use std::fmt;

/// The default robot radius (metres): a TurtleBot-sized base.
pub const DEFAULT_ROBOT_RADIUS: f64 = 0.2;

/// Something the robot must not touch.
#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle {
    /// A wall segment, named for messages (`the map bounds`, `scene.walls[2]`).
    Wall {
        /// Name in messages.
        name: String,
        /// End points.
        segment: [[f64; 2]; 2],
    },
    /// An object's footprint polygon (map frame).
    Footprint {
        /// Map object id.
        id: u32,
        /// Its class.
        class: String,
        /// Corners.
        polygon: Vec<[f64; 2]>,
    },
}

/// Everything a world's path is checked against.
#[derive(Debug, Clone, Default)]
pub struct Obstacles {
    /// Walls and footprints.
    pub items: Vec<Obstacle>,
    /// The floor plan (its occupied cells are walls), with its file name.
    pub grid: Option<(String, OccupancyGrid)>,
}

/// Why a path is refused.
#[derive(Debug, Clone, PartialEq)]
pub enum PathError {
    /// The robot comes closer than its radius to an obstacle.
    Collides {
        /// Path segment: from waypoint `leg` to waypoint `leg + 1`.
        leg: usize,
        /// Its waypoints.
        from: [f64; 2],
        /// Its waypoints.
        to: [f64; 2],
        /// Where the robot was.
        at: [f64; 2],
        /// What it hits.
        what: String,
        /// Distance from the robot's centre to it (metres).
        distance: f64,
        /// The robot's radius (metres).
        radius: f64,
    },
    /// The robot circles a waypoint it cannot turn onto.
    Circles {
        /// The waypoint circled.
        waypoint: usize,
        /// Its position.
        at: [f64; 2],
        /// Steps the leg took.
        steps: usize,
        /// Steps a drivable leg needs at most.
        expected: usize,
        /// The robot's turning radius (metres).
        turning_radius: f64,
    },
}

impl fmt::Display for PathError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PathError::Collides {
                leg,
                from,
                to,
                at,
                what,
                distance,
                radius,
            } => write!(
                f,
                "path segment {leg} (waypoint {leg} ({:.2}, {:.2}) → waypoint {} ({:.2}, {:.2})) \
                 collides with {what}: at ({:.2}, {:.2}) the robot's centre is {distance:.2} m \
                 from it, less than the robot's radius {radius:.2} m",
                from[0],
                from[1],
                leg + 1,
                to[0],
                to[1],
                at[0],
                at[1],
            ),
            PathError::Circles {
                waypoint,
                at,
                steps,
                expected,
                turning_radius,
            } => write!(
                f,
                "waypoint {waypoint} ({:.2}, {:.2}) lies inside the robot's turning circle \
                 (radius {turning_radius:.2} m at this step_length and max_turn_deg): the robot \
                 circles it for {steps} steps (a drivable segment takes at most {expected}); move \
                 it farther from the previous waypoint, or raise path.max_turn_deg",
                at[0], at[1],
            ),
        }
    }
}

impl std::error::Error for PathError {}

/// The obstacles of `world`: bounds, wall strips, floor plan, and the objects' footprints (from
/// their meshes when the world has a scene, else their radius).
///
/// # Errors
/// [`SceneError`] when the map is missing or a mesh or the floor plan cannot be read.
pub fn obstacles(world: &World) -> Result<Obstacles, SceneError> {
    let map = world
        .object_map()
        .ok_or_else(|| SceneError::NoMap(world.name.clone()))?;
    let mut items = Vec::new();
    let [x0, y0] = map.bounds.min;
    let [x1, y1] = map.bounds.max;
    for segment in [
        [[x0, y0], [x1, y0]],
        [[x1, y0], [x1, y1]],
        [[x1, y1], [x0, y1]],
        [[x0, y1], [x0, y0]],
    ] {
        items.push(Obstacle::Wall {
            name: "the wall along the map bounds".into(),
            segment,
        });
    }
    let mut grid = None;
    let spec = world.scene.clone().unwrap_or_default();
    push_scene_walls(&mut items, &spec);
    if let Some(plan) = &spec.floor_plan {
        let g = OccupancyGrid::load(&world.base_dir.join(plan))?;
        grid = Some((plan.clone(), g));
    }
    // The meshes the renderer would stand there (the built-ins without a models_dir).
    let mut models = match &spec.models_dir {
        Some(dir) => ClassMeshes::with_dir(world.base_dir.join(dir)),
        None => ClassMeshes::builtin(),
    };
    for o in &map.objects {
        let polygon = if let Some(mesh) = models.get(&o.class)? {
            let b = mesh.bounding_box();
            let rect = [
                [b.min[0], b.min[1]],
                [b.max[0], b.min[1]],
                [b.max[0], b.max[1]],
                [b.min[0], b.max[1]],
            ];
            place(&rect, Se2::new(o.x, o.y, o.theta))
        } else if let Some(r) = o.radius.filter(|&r| r > 0.0) {
            (0..24)
                .map(|k| {
                    let a = std::f64::consts::TAU * f64::from(k) / 24.0;
                    [o.x + r * a.cos(), o.y + r * a.sin()]
                })
                .collect()
        } else {
            continue;
        };
        items.push(Obstacle::Footprint {
            id: o.id,
            class: o.class.clone(),
            polygon,
        });
    }
    Ok(Obstacles { items, grid })
}

fn push_scene_walls(items: &mut Vec<Obstacle>, spec: &SceneSpec) {
    for (i, w) in spec.walls.iter().enumerate() {
        for s in w.polyline.windows(2) {
            items.push(Obstacle::Wall {
                name: format!("scene.walls[{i}]"),
                segment: [s[0], s[1]],
            });
        }
    }
}

/// `corners` (object frame) placed at `pose`.
#[must_use]
pub fn place(corners: &[[f64; 2]], pose: Se2) -> Vec<[f64; 2]> {
    let (s, c) = pose.theta.sin_cos();
    corners
        .iter()
        .map(|p| [pose.x + c * p[0] - s * p[1], pose.y + s * p[0] + c * p[1]])
        .collect()
}

/// Checks the path seed `seed` drives in `world` (see [`PathSpec::for_seed`]).
///
/// # Errors
/// The first collision or circling, as a [`PathError`].
pub fn check_path(path: &PathSpec, obstacles: &Obstacles, radius: f64) -> Result<(), PathError> {
    let trace = trace_waypoints(path);
    let turn = path.max_turn_deg.to_radians();
    let turning_radius = path.step_length / (2.0 * (turn / 2.0).sin());
    // Circling: steps per leg against what a drivable leg needs.
    let w = &path.waypoints;
    // Poses before leg `leg` (the start pose belongs to leg 0 as its origin).
    let mut start = 1;
    for leg in 0..w.len() - 1 {
        let steps = trace.legs[1..].iter().filter(|&&l| l == leg).count();
        let from = trace.poses[start - 1];
        let dist = (w[leg + 1][0] - from.x).hypot(w[leg + 1][1] - from.y);
        let expected = (dist / path.step_length).ceil() as usize
            + (std::f64::consts::PI / turn).ceil() as usize
            + 2;
        if path.look_at.is_none() && (steps > expected || trace.abandoned.contains(&(leg + 1))) {
            return Err(PathError::Circles {
                waypoint: leg + 1,
                at: w[leg + 1],
                steps,
                expected,
                turning_radius,
            });
        }
        start += steps;
    }
    for i in 1..trace.poses.len() {
        let (a, b) = (trace.poses[i - 1], trace.poses[i]);
        let (p, q) = ([a.x, a.y], [b.x, b.y]);
        let leg = trace.legs[i];
        let collide = |what: String, at: [f64; 2], distance: f64| PathError::Collides {
            leg,
            from: w[leg],
            to: w[(leg + 1).min(w.len() - 1)],
            at,
            what,
            distance,
            radius,
        };
        for o in &obstacles.items {
            let (d, at, what) = match o {
                Obstacle::Wall { name, segment } => {
                    let (d, at) = segment_segment(p, q, segment[0], segment[1]);
                    (d, at, name.clone())
                }
                Obstacle::Footprint { id, class, polygon } => {
                    let (d, at) = segment_polygon(p, q, polygon);
                    (d, at, format!("object {id} ({class})"))
                }
            };
            if d < radius {
                return Err(collide(what, at, d));
            }
        }
        if let Some((name, g)) = &obstacles.grid
            && let Some((d, at)) = grid_hit(g, p, q, radius)
        {
            return Err(collide(
                format!("an occupied cell of the floor plan {name}"),
                at,
                d,
            ));
        }
    }
    Ok(())
}

/// Checks `world`'s path as seed `seed` drives it, with a robot of `radius` metres.
///
/// # Errors
/// A one-line message: the scene could not be read, or the [`PathError`].
pub fn check_world(world: &World, seed: u64, radius: f64) -> Result<(), String> {
    let obstacles = obstacles(world).map_err(|e| e.to_string())?;
    check_path(&world.path.for_seed(seed), &obstacles, radius).map_err(|e| e.to_string())
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// Distance from `p` to segment `ab`, and the closest point.
fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, [f64; 2]) {
    let ab = sub(b, a);
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let c = [a[0] + t * ab[0], a[1] + t * ab[1]];
    ((p[0] - c[0]).hypot(p[1] - c[1]), c)
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Distance between segments `pq` and `ab`, and the point of `pq` closest to `ab`.
#[must_use]
pub fn segment_segment(p: [f64; 2], q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, [f64; 2]) {
    let (d1, d2) = (cross(p, q, a), cross(p, q, b));
    let (d3, d4) = (cross(a, b, p), cross(a, b, q));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        let t = d3 / (d3 - d4);
        return (0.0, [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
    }
    let candidates = [
        (point_segment(p, a, b).0, p),
        (point_segment(q, a, b).0, q),
        {
            let (d, _) = point_segment(a, p, q);
            (d, point_segment(a, p, q).1)
        },
        {
            let (d, _) = point_segment(b, p, q);
            (d, point_segment(b, p, q).1)
        },
    ];
    candidates
        .into_iter()
        .min_by(|x, y| x.0.total_cmp(&y.0))
        .expect("four candidates")
}

/// Distance from segment `pq` to a polygon (0 inside it), and the point of `pq` closest to it.
#[must_use]
pub fn segment_polygon(p: [f64; 2], q: [f64; 2], poly: &[[f64; 2]]) -> (f64, [f64; 2]) {
    if point_in_polygon(poly, p[0], p[1]) {
        return (0.0, p);
    }
    let n = poly.len();
    (0..n)
        .map(|i| segment_segment(p, q, poly[i], poly[(i + 1) % n]))
        .min_by(|x, y| x.0.total_cmp(&y.0))
        .unwrap_or((f64::INFINITY, p))
}

/// The first point along `pq` (every quarter cell) within `radius` of an occupied cell.
fn grid_hit(g: &OccupancyGrid, p: [f64; 2], q: [f64; 2], radius: f64) -> Option<(f64, [f64; 2])> {
    let len = (q[0] - p[0]).hypot(q[1] - p[1]);
    let n = (len / (g.resolution / 4.0)).ceil().max(1.0) as usize;
    let reach = (radius / g.resolution).ceil() as i64 + 1;
    let h = g.resolution / 2.0;
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let at = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
        let (ci, cj) = g.cell_of(at[0], at[1]);
        for j in cj - reach..=cj + reach {
            for i in ci - reach..=ci + reach {
                if g.cell(i, j) != Cell::Occupied {
                    continue;
                }
                // Distance to the cell's square (axis-aligned in the grid frame).
                let c = g.cell_center(i, j);
                let (s, co) = g.origin[2].sin_cos();
                let (dx, dy) = (at[0] - c[0], at[1] - c[1]);
                let (u, v) = (co * dx + s * dy, -s * dx + co * dy);
                let d = (u.abs() - h).max(0.0).hypot((v.abs() - h).max(0.0));
                if d < radius {
                    return Some((d, at));
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world(waypoints: &str) -> World {
        let text = crate::world::DEFAULT_WORLD.replace(
            "waypoints = [[2.5, 1.2], [7.5, 2.5], [8.0, 5.5], [4.0, 6.6], [2.8, 3.6], [6.5, 3.0], [6.0, 6.0]]",
            &format!("waypoints = {waypoints}"),
        );
        World::from_toml(&text, std::path::Path::new("w.toml")).unwrap()
    }

    #[test]
    fn a_path_through_a_table_is_refused_naming_segment_and_object() {
        // Object 4 is a table of radius 0.5 at (5.0, 4.4).
        let w = world("[[2.0, 4.4], [8.0, 4.4]]");
        let e = check_world(&w, 1, 0.2).unwrap_err();
        assert!(
            e.contains("path segment 0") && e.contains("object 4 (table)"),
            "{e}"
        );
        assert!(!e.contains('\n'));
    }

    #[test]
    fn a_path_through_the_bounds_wall_is_refused() {
        let w = world("[[2.0, 1.0], [2.0, -1.0]]");
        let e = check_world(&w, 1, 0.2).unwrap_err();
        assert!(e.contains("map bounds"), "{e}");
    }

    #[test]
    fn a_clear_path_passes() {
        let w = world("[[1.0, 1.0], [5.0, 1.0], [5.0, 2.5]]");
        check_world(&w, 1, 0.2).unwrap();
    }

    #[test]
    fn a_waypoint_inside_the_turning_circle_is_refused() {
        // At 0.3 m steps and 25° per step the turning radius is 0.69 m: a waypoint 0.4 m to the
        // side of the robot's heading cannot be reached without circling.
        let w = world("[[1.0, 3.0], [4.0, 3.0], [4.0, 3.4], [1.2, 3.4]]");
        let e = check_world(&w, 1, 0.2).unwrap_err();
        assert!(
            e.contains("turning circle") && e.contains("waypoint 2"),
            "{e}"
        );
    }

    #[test]
    fn the_default_world_grazes_one_chair() {
        // Known: the embedded default world's path cuts the corner of chair_b (object 9) on
        // segment 2. `objloc simulate` only warns about it for that world, because every figure
        // of the README was measured on this path; a world file is refused.
        let e = check_world(&World::default_world(), 1, DEFAULT_ROBOT_RADIUS).unwrap_err();
        assert!(
            e.contains("path segment 2") && e.contains("object 9 (chair_b)"),
            "{e}"
        );
    }

    #[test]
    fn floor_plan_cells_are_walls() {
        let mut cells = vec![Cell::Free; 100];
        cells[55] = Cell::Occupied;
        let g = OccupancyGrid {
            width: 10,
            height: 10,
            resolution: 1.0,
            origin: [0.0, 0.0, 0.0],
            cells,
        };
        assert!(grid_hit(&g, [0.5, 5.5], [9.5, 5.5], 0.2).is_some());
        assert!(grid_hit(&g, [0.5, 7.5], [9.5, 7.5], 0.2).is_none());
    }
}
