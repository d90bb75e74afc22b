//! The real Gazebo building worlds of `../shared/data/worlds/<name>` as objloc world files:
//! `objloc world import-gazebo ../shared/data/worlds/bookstore --out bookstore.toml`.
//!
//! What is written beside `W.toml` (nothing of the shared data is changed):
//!
//! - `W-meshes/<class>.ply`: each class's mesh re-centred at its footprint's centre (the
//!   bounding box's x, y centre in the model frame) with its lowest vertex at the object's
//!   `base_z`, so that an object's map position is its footprint centre (`cx, cy`, or
//!   `map_cx, map_cy` in the laser map's frame where the world has one) and its heading the
//!   Gazebo yaw (`map_yaw`). Roll and pitch are below 0.004 rad in every world and ignored.
//! - `W-map.yaml` / `.pgm`: the world's occupancy grid as it is (the laser map of bookstore
//!   and warehouse, furniture included; hospital's wall map), for `objloc localize --grid`.
//! - `W-walls.yaml` / `.pgm`: the same grid with the **furniture cells recognized as the map's
//!   objects**: every occupied cell within 0.15 m of an object's footprint (the laser map is
//!   off by about 0.05 m, see each world's README) is made free. This is the `[scene]
//!   floor_plan` the renderer extrudes into 2.5 m walls, so the furniture is rendered as its
//!   mesh, not as a wall around it.
//!
//! The path: up to eight objects spread over the building (farthest-point order from the
//! first), a free point beside each (the free cell, in the largest region of the grid's free
//! cells inflated by the robot's radius plus 0.3 m — 0.2 or 0.15 m where no tour exists with
//! more — nearest to 1.0 m beyond the object's footprint), visited nearest-first, by A* and line-of-sight shortening, then checked as the
//! simulator drives it, at 35° per 0.2 m step, or 60°, 90°, 120° where the robot would swing
//! out of a sharp corner of a tight aisle into the furniture at the lower rate.

use crate::WorldsError;
use crate::footprint::Footprint;
use crate::plan::Raster;
use crate::round4;
use objloc_core::FormatError;
use objloc_core::Se2;
use objloc_core::object_map::{Bounds, MAP_VERSION, MapObject, ObjectMap};
use objloc_core::occupancy_grid::{Cell, OccupancyGrid};
use objloc_core::odometry::OdometryNoise;
use objloc_mesh::ply::{PlyEncoding, write_ply};
use objloc_sim::World;
use objloc_sim::path_check::{PathError, check_path, obstacles, segment_polygon};
use objloc_sim::scene3d::SceneSpec;
use objloc_sim::world::{PathSpec, SensorSettings, WORLD_VERSION};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One row of `objects.csv`, in the frame of the world's grid.
#[derive(Debug, Clone, PartialEq)]
pub struct GazeboObject {
    /// Instance name.
    pub instance: String,
    /// Class (`meshes/<class>.ply`).
    pub class: String,
    /// Footprint centre x, y and heading in the grid's frame.
    pub pose: Se2,
    /// World z of the lowest vertex.
    pub base_z: f64,
}

/// What an import produced.
#[derive(Debug, Clone)]
pub struct Imported {
    /// The world (paths relative to the world file's directory).
    pub world: World,
    /// Each object's footprint polygon, in map order.
    pub footprints: Vec<Vec<[f64; 2]>>,
    /// Occupied cells of the grid.
    pub occupied_cells: usize,
    /// Of those, the cells recognized as furniture (removed from the walls).
    pub furniture_cells: usize,
}

fn bad(path: &Path, problem: impl Into<String>) -> WorldsError {
    WorldsError::Format(FormatError::Invalid {
        path: path.to_path_buf(),
        location: objloc_core::error::Location::File,
        problem: problem.into(),
    })
}

/// Reads `objects.csv`: map-frame columns when present, else the world frame.
///
/// # Errors
/// A [`WorldsError::Format`] naming the line and column.
pub fn read_objects(csv: &Path) -> Result<Vec<GazeboObject>, WorldsError> {
    let text =
        std::fs::read_to_string(csv).map_err(|e| WorldsError::Format(FormatError::io(csv, e)))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(str::trim)
        .collect();
    let col = |name: &str| header.iter().position(|h| *h == name);
    let need = |name: &str| col(name).ok_or_else(|| bad(csv, format!("no column `{name}`")));
    let (ci, cc, cz) = (need("instance_name")?, need("class")?, need("base_z")?);
    let (cx, cy, cyaw) = match (col("map_cx"), col("map_cy"), col("map_yaw")) {
        (Some(a), Some(b), Some(c)) => (a, b, c),
        _ => (need("cx")?, need("cy")?, need("yaw")?),
    };
    let mut out = Vec::new();
    for (n, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let num = |k: usize| -> Result<f64, WorldsError> {
            f.get(k)
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    bad(
                        csv,
                        format!(
                            "line {}: column `{}` is not a finite number",
                            n + 2,
                            header[k]
                        ),
                    )
                })
        };
        let text_at = |k: usize| f.get(k).map(|s| s.to_string()).unwrap_or_default();
        out.push(GazeboObject {
            instance: text_at(ci),
            class: text_at(cc),
            pose: Se2::new(num(cx)?, num(cy)?, num(cyaw)?),
            base_z: num(cz)?,
        });
    }
    Ok(out)
}

/// The grid of a world folder: `map.yaml`, else `map_walls.yaml`.
fn grid_yaml(dir: &Path) -> Result<PathBuf, WorldsError> {
    ["map.yaml", "map_walls.yaml"]
        .iter()
        .map(|n| dir.join(n))
        .find(|p| p.is_file())
        .ok_or_else(|| bad(dir, "no map.yaml or map_walls.yaml"))
}

/// Imports the world folder `dir`, writing the meshes and grids beside `out` (see the module
/// docs); the returned world is not written yet.
///
/// # Errors
/// [`WorldsError`] for missing or malformed files, or no drivable path.
pub fn import(dir: &Path, out: &Path, robot_radius: f64) -> Result<Imported, WorldsError> {
    let name = dir
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("world")
        .to_string();
    let objects = read_objects(&dir.join("objects.csv"))?;
    let stem = out
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("world")
        .to_string();
    let out_dir = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let meshes_name = format!("{stem}-meshes");
    let meshes_out = out_dir.join(&meshes_name);
    std::fs::create_dir_all(&meshes_out)
        .map_err(|e| WorldsError::Format(FormatError::io(&meshes_out, e)))?;
    // Re-centred meshes, one per class (the lowest base_z of the class's instances).
    let mut footprints: BTreeMap<String, Footprint> = BTreeMap::new();
    for o in &objects {
        if footprints.contains_key(&o.class) {
            continue;
        }
        let mesh = objloc_mesh::load_mesh(&dir.join("meshes").join(format!("{}.ply", o.class)))?;
        let b = mesh.bounding_box();
        let c = b.center();
        let moved = mesh.translated([-c[0], -c[1], -b.min[2] + o.base_z.max(-0.5)]);
        write_ply(
            &meshes_out.join(format!("{}.ply", o.class)),
            &moved,
            PlyEncoding::BinaryLittleEndian,
        )?;
        footprints.insert(o.class.clone(), Footprint::of_mesh(&moved));
    }
    let yaml = grid_yaml(dir)?;
    let grid = OccupancyGrid::load(&yaml)?;
    let map_objects: Vec<MapObject> = objects
        .iter()
        .enumerate()
        .map(|(k, o)| MapObject {
            id: k as u32 + 1,
            class: o.class.clone(),
            x: round4(o.pose.x),
            y: round4(o.pose.y),
            theta: round4(objloc_core::angle::wrap_pi(o.pose.theta)),
            radius: Some(round4(footprints[&o.class].inner_radius())),
        })
        .collect();
    let polys: Vec<Vec<[f64; 2]>> = map_objects
        .iter()
        .map(|o| footprints[&o.class].at(Se2::new(o.x, o.y, o.theta)))
        .collect();
    // The furniture cells, taken out of the walls.
    let mut walls = grid.clone();
    let (mut occupied, mut furniture) = (0, 0);
    for j in 0..grid.height {
        for i in 0..grid.width {
            let k = j * grid.width + i;
            if grid.cells[k] != Cell::Occupied {
                continue;
            }
            occupied += 1;
            let c = grid.cell_center(i as i64, j as i64);
            if polys.iter().any(|p| segment_polygon(c, c, p).0 <= 0.15) {
                walls.cells[k] = Cell::Free;
                furniture += 1;
            }
        }
    }
    let map_yaml = format!("{stem}-map.yaml");
    let walls_yaml = format!("{stem}-walls.yaml");
    grid.save(&out_dir.join(&map_yaml))?;
    walls.save(&out_dir.join(&walls_yaml))?;
    let (w, h) = (
        grid.width as f64 * grid.resolution,
        grid.height as f64 * grid.resolution,
    );
    let bounds = Bounds {
        min: [round4(grid.origin[0]), round4(grid.origin[1])],
        max: [round4(grid.origin[0] + w), round4(grid.origin[1] + h)],
    };
    let mut world = World {
        version: WORLD_VERSION,
        name: name.clone(),
        map: Some(ObjectMap {
            version: MAP_VERSION,
            bounds,
            free_space: None,
            objects: map_objects,
        }),
        map_file: None,
        path: PathSpec {
            waypoints: vec![[0.0, 0.0], [1.0, 0.0]],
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
            models_dir: Some(meshes_name),
            floor_plan: Some(walls_yaml),
            ..SceneSpec::default()
        }),
        base_dir: out_dir.to_path_buf(),
    };
    // The widest margin a tour exists with.
    let mut last = None;
    for margin in [0.3, 0.2, 0.15] {
        match tour(&world, &grid, &polys, robot_radius, margin) {
            Ok(p) => {
                world.path = p;
                last = None;
                break;
            }
            Err(e) => last = Some(e),
        }
    }
    if let Some(e) = last {
        return Err(e);
    }
    Ok(Imported {
        world,
        footprints: polys,
        occupied_cells: occupied,
        furniture_cells: furniture,
    })
}

fn tour(
    world: &World,
    grid: &OccupancyGrid,
    polys: &[Vec<[f64; 2]>],
    radius: f64,
    margin: f64,
) -> Result<PathSpec, WorldsError> {
    let mut raster = Raster::from_grid(grid, true);
    for p in polys {
        raster.block_polygon(p);
    }
    let free = raster.inflated(radius + margin);
    let region = free.largest_region();
    if region.is_empty() {
        return Err(WorldsError::NoPath(format!(
            "{}: no free space",
            world.name
        )));
    }
    let mut reach = free.clone();
    reach.blocked.iter_mut().for_each(|b| *b = true);
    for &(i, j) in &region {
        reach.blocked[j * reach.width + i] = false;
    }
    let map = world.object_map().expect("inline map");
    // Up to eight objects, spread out: farthest-point order from the first.
    let mut chosen = vec![0usize];
    while chosen.len() < map.objects.len().min(8) {
        let d = |k: usize| {
            chosen
                .iter()
                .map(|&c| {
                    (map.objects[k].x - map.objects[c].x).hypot(map.objects[k].y - map.objects[c].y)
                })
                .fold(f64::INFINITY, f64::min)
        };
        let next = (0..map.objects.len())
            .max_by(|&a, &b| d(a).total_cmp(&d(b)))
            .expect("objects");
        if d(next) < 1.0 {
            break;
        }
        chosen.push(next);
    }
    // A free point beside each.
    let mut stops: Vec<[f64; 2]> = Vec::new();
    for &k in &chosen {
        let o = &map.objects[k];
        let poly = &polys[k];
        let mut best: Option<(f64, [f64; 2])> = None;
        for &(i, j) in &region {
            let c = reach.centre(i, j);
            if (c[0] - o.x).abs() > 6.0 || (c[1] - o.y).abs() > 6.0 {
                continue;
            }
            let d = segment_polygon(c, c, poly).0;
            let score = (d - 1.0).abs();
            if best.is_none_or(|(s, _)| score < s) {
                best = Some((score, c));
            }
        }
        if let Some((_, c)) = best {
            stops.push([round4(c[0]), round4(c[1])]);
        }
    }
    if stops.len() < 2 {
        return Err(WorldsError::NoPath(format!(
            "{}: fewer than two reachable places beside the objects",
            world.name
        )));
    }
    // Nearest-first from the first stop.
    let mut order = vec![stops[0]];
    let mut left: Vec<[f64; 2]> = stops[1..].to_vec();
    while !left.is_empty() {
        let last = *order.last().expect("non-empty");
        let k = (0..left.len())
            .min_by(|&a, &b| {
                let da = (left[a][0] - last[0]).hypot(left[a][1] - last[1]);
                let db = (left[b][0] - last[0]).hypot(left[b][1] - last[1]);
                da.total_cmp(&db)
            })
            .expect("non-empty");
        order.push(left.remove(k));
    }
    let mut points = vec![order[0]];
    for w in order.windows(2) {
        let leg = reach.plan(w[0], w[1]).ok_or_else(|| {
            WorldsError::NoPath(format!("{}: no path between tour stops", world.name))
        })?;
        points.extend(leg);
    }
    let path = PathSpec {
        waypoints: points.iter().map(|p| [round4(p[0]), round4(p[1])]).fold(
            Vec::new(),
            |mut acc: Vec<[f64; 2]>, p| {
                if acc
                    .last()
                    .is_none_or(|q| (q[0] - p[0]).hypot(q[1] - p[1]) >= 0.3)
                {
                    acc.push(p);
                }
                acc
            },
        ),
        ..world.path.clone()
    };
    let obs = obstacles(world)?;
    // Tight aisles: where the robot swings wide out of a sharp corner at one turn rate, a
    // higher one (a differential drive turning nearly on the spot) keeps it on the plan.
    let mut last = String::new();
    for max_turn in [35.0, 60.0, 90.0, 120.0] {
        let mut p = PathSpec {
            max_turn_deg: max_turn,
            ..path.clone()
        };
        for _ in 0..200 {
            match check_path(&p, &obs, radius)
                .and_then(|()| check_path(&p.for_seed(1), &obs, radius))
            {
                Ok(()) => return Ok(p),
                Err(PathError::Circles { waypoint, .. }) if p.waypoints.len() > 2 => {
                    p.waypoints.remove(waypoint);
                }
                Err(e) => {
                    last = e.to_string();
                    break;
                }
            }
        }
    }
    if !last.is_empty() {
        return Err(WorldsError::NoPath(format!("{}: {last}", world.name)));
    }
    Err(WorldsError::NoPath(format!(
        "{}: the tour keeps circling",
        world.name
    )))
}
