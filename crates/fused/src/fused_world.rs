//! The evaluation worlds: a few rooms cut from a real floor plan, furnished with real meshes.
//!
//! The rooms are a window of the Willow Garage map; the furniture is the five prototype meshes
//! of `../shared/data/meshes` (chair, sofa, trash can, kitchen table, night stand), each class
//! several times, so that single objects are ambiguous and only their arrangement or the walls
//! tell the rooms apart. Pieces stand with their back to a wall (placed by a seeded draw among
//! the cells at the right distance from a wall and from the robot's path, facing away from the
//! wall), because that is where furniture stands and where a path's camera sees it.

use crate::FusedError;
use crate::floor_plan::{CropWindow, crop, free_rectangles};
use objloc_core::object_map::{Bounds, MAP_VERSION, MapObject, ObjectMap};
use objloc_core::occupancy_grid::{Cell, OccupancyGrid};
use objloc_core::rng::{label, stream};
use objloc_pf::scan_distance_field::DistanceField;
use objloc_sim::World;
use objloc_sim::scene3d::SceneSpec;
use objloc_sim::world::{PathSpec, SensorSettings, WORLD_VERSION};
use rand::RngExt;
use std::path::{Path, PathBuf};

/// What a world is made of.
#[derive(Debug, Clone)]
pub struct WorldSpec {
    /// Name in datasets and tables.
    pub name: String,
    /// The ROS map_server YAML of the building.
    pub map_yaml: PathBuf,
    /// The rooms to keep.
    pub window: CropWindow,
    /// Directory of `<class>.ply` meshes.
    pub meshes_dir: PathBuf,
    /// Classes (mesh names) and footprint radii (metres), cycled through as objects are placed.
    pub classes: Vec<(String, f64)>,
    /// Objects to place.
    pub objects: usize,
    /// Robot paths (waypoints in the window's frame).
    pub paths: Vec<Vec<[f64; 2]>>,
}

/// The few rooms of the Willow Garage map the experiment uses: 15 × 11 m (columns 140–439,
/// rows 625–844 of the 0.05 m grid), a hall and four rooms, with three paths through them.
#[must_use]
pub fn willow_rooms(data_dir: &Path) -> WorldSpec {
    let classes = [
        ("ChairA_01", 0.35),
        ("Sofa_01", 0.6),
        ("Trash_01", 0.25),
        ("KitchenTable_01", 0.55),
        ("NightStand_01", 0.3),
    ];
    WorldSpec {
        name: "willow-rooms".into(),
        map_yaml: data_dir.join("maps/willow-full-0.05.yaml"),
        window: CropWindow {
            col: 140,
            row: 625,
            width: 300,
            height: 220,
        },
        meshes_dir: data_dir.join("meshes"),
        classes: classes.iter().map(|(c, r)| (c.to_string(), *r)).collect(),
        objects: 12,
        paths: vec![
            vec![[3.0, 5.0], [4.6, 6.0], [4.6, 8.4], [9.0, 8.4], [13.5, 8.4]],
            vec![[14.0, 8.6], [9.5, 8.6], [9.4, 5.5], [11.2, 5.0]],
            vec![[12.5, 9.2], [4.6, 9.0], [4.6, 6.0], [3.5, 4.5]],
        ],
    }
}

/// A world ready to simulate.
#[derive(Debug, Clone)]
pub struct FusedWorld {
    /// Name.
    pub name: String,
    /// The rooms (origin at the window's lower-left corner).
    pub grid: OccupancyGrid,
    /// The object map, with the free space as rectangles of known-free cells.
    pub map: ObjectMap,
    /// The robot paths.
    pub paths: Vec<PathSpec>,
    /// Where the rooms were written as a map_server YAML (the simulator's walls come from it).
    pub floor_plan: PathBuf,
    /// The meshes.
    pub meshes_dir: PathBuf,
}

/// Least clearance between a path and a wall (metres): the robot's radius.
pub const PATH_CLEARANCE_M: f64 = 0.25;

/// Cuts the rooms, checks the paths, places the furniture (seeded by `seed`) and writes the
/// rooms to `dir/<name>.yaml`.
pub fn build_world(spec: &WorldSpec, dir: &Path, seed: u64) -> Result<FusedWorld, FusedError> {
    let building = OccupancyGrid::load(&spec.map_yaml)?;
    let grid = crop(&building, spec.window)?;
    let field = DistanceField::from_occupancy(&grid, 3.0)?;
    let paths: Vec<PathSpec> = spec
        .paths
        .iter()
        .map(|w| PathSpec {
            waypoints: w.clone(),
            step_length: 0.25,
            max_turn_deg: 30.0,
            look_at: None,
            jitter: 0.0,
            reversible: false,
        })
        .collect();
    for (k, p) in spec.paths.iter().enumerate() {
        check_path(&grid, &field, p).map_err(|at| FusedError::PathBlocked { path: k, at })?;
    }
    let objects = place_objects(spec, &grid, &field, seed);
    let (w, h) = (
        grid.width as f64 * grid.resolution,
        grid.height as f64 * grid.resolution,
    );
    let map = ObjectMap {
        version: MAP_VERSION,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [w, h],
        },
        free_space: Some(free_rectangles(&grid, 10, 4)),
        objects,
    };
    std::fs::create_dir_all(dir).map_err(|e| objloc_core::FormatError::io(dir, e))?;
    let floor_plan = dir.join(format!("{}.yaml", spec.name));
    grid.save(&floor_plan)?;
    Ok(FusedWorld {
        name: spec.name.clone(),
        grid,
        map,
        paths,
        floor_plan,
        // The scene resolves the meshes against the floor plan's directory: make them absolute.
        meshes_dir: std::path::absolute(&spec.meshes_dir)
            .map_err(|e| objloc_core::FormatError::io(&spec.meshes_dir, e))?,
    })
}

impl FusedWorld {
    /// The simulator's world for path `k`: the rooms' walls and real meshes as the 3D scene,
    /// GLSOR-3D's odometry noise and the Kinect-like object sensor.
    #[must_use]
    pub fn sim_world(&self, k: usize) -> World {
        let base = self
            .floor_plan
            .parent()
            .unwrap_or(Path::new("."))
            .to_path_buf();
        World {
            version: WORLD_VERSION,
            name: format!("{}-path{k}", self.name),
            map: Some(self.map.clone()),
            map_file: None,
            path: self.paths[k].clone(),
            odometry: objloc_core::odometry::OdometryNoise {
                alpha1: 0.01,
                alpha2: 0.002,
                alpha3: 0.004,
                alpha4: 0.002,
            },
            sensor: SensorSettings::default(),
            scene: Some(SceneSpec {
                models_dir: Some(self.meshes_dir.to_string_lossy().into_owned()),
                floor_plan: self
                    .floor_plan
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned()),
                ..SceneSpec::default()
            }),
            base_dir: base,
        }
    }
}

/// The first `length` metres of `path` (a test drives only the start of a path).
#[must_use]
pub fn path_prefix(path: &PathSpec, length: f64) -> PathSpec {
    let mut left = length;
    let mut waypoints = vec![path.waypoints[0]];
    for w in path.waypoints.windows(2) {
        let seg = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        if seg >= left {
            let s = if seg > 0.0 { left / seg } else { 0.0 };
            waypoints.push([
                w[0][0] + s * (w[1][0] - w[0][0]),
                w[0][1] + s * (w[1][1] - w[0][1]),
            ]);
            break;
        }
        left -= seg;
        waypoints.push(w[1]);
    }
    PathSpec {
        waypoints,
        ..path.clone()
    }
}

/// `Err(point)` at the first point of the path (sampled every 5 cm) that is not known-free or
/// lies closer than [`PATH_CLEARANCE_M`] to a wall.
fn check_path(
    grid: &OccupancyGrid,
    field: &DistanceField,
    waypoints: &[[f64; 2]],
) -> Result<(), [f64; 2]> {
    for w in waypoints.windows(2) {
        let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        let n = (len / 0.05).ceil().max(1.0) as usize;
        for k in 0..=n {
            let s = k as f64 / n as f64;
            let p = [
                w[0][0] + s * (w[1][0] - w[0][0]),
                w[0][1] + s * (w[1][1] - w[0][1]),
            ];
            if grid.at(p[0], p[1]) != Cell::Free || field.distance_at(p[0], p[1]) < PATH_CLEARANCE_M
            {
                return Err(p);
            }
        }
    }
    Ok(())
}

/// Distance from `p` to the nearest path segment.
fn distance_to_paths(paths: &[Vec<[f64; 2]>], p: [f64; 2]) -> f64 {
    let mut best = f64::INFINITY;
    for path in paths {
        for w in path.windows(2) {
            let (a, b) = (w[0], w[1]);
            let e = [b[0] - a[0], b[1] - a[1]];
            let l2 = (e[0] * e[0] + e[1] * e[1]).max(1e-12);
            let t = (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / l2).clamp(0.0, 1.0);
            best = best.min((p[0] - a[0] - t * e[0]).hypot(p[1] - a[1] - t * e[1]));
        }
    }
    best
}

/// Seeded furniture placement (see the module docs): each object, in class order, takes a
/// random free cell whose wall distance is its radius plus 0.05–0.35 m, 0.9–2.5 m from a path,
/// and 1.5 m from every object placed before; it faces down the distance gradient's ascent.
fn place_objects(
    spec: &WorldSpec,
    grid: &OccupancyGrid,
    field: &DistanceField,
    seed: u64,
) -> Vec<MapObject> {
    let mut rng = stream(seed, &[label::EXPERIMENT, 10]);
    let mut placed: Vec<MapObject> = Vec::new();
    let mut cells: Vec<[f64; 2]> = (0..grid.height as i64)
        .flat_map(|j| (0..grid.width as i64).map(move |i| (i, j)))
        .filter(|&(i, j)| (i + j) % 2 == 0 && grid.cell(i, j) == Cell::Free)
        .map(|(i, j)| grid.cell_center(i, j))
        .collect();
    for k in 0..spec.objects {
        let Some((class, radius)) = spec.classes.get(k % spec.classes.len().max(1)) else {
            break;
        };
        let ok = |p: &[f64; 2], placed: &[MapObject]| {
            let d = field.distance_at(p[0], p[1]);
            let to_path = distance_to_paths(&spec.paths, *p);
            d >= radius + 0.05
                && d <= radius + 0.35
                && (0.9..=2.5).contains(&to_path)
                && placed.iter().all(|o| (o.x - p[0]).hypot(o.y - p[1]) >= 1.5)
        };
        let candidates: Vec<[f64; 2]> = cells.iter().filter(|p| ok(p, &placed)).copied().collect();
        if candidates.is_empty() {
            continue;
        }
        let p = candidates[rng.random_range(0..candidates.len())];
        let h = grid.resolution;
        let gx = field.distance_at(p[0] + h, p[1]) - field.distance_at(p[0] - h, p[1]);
        let gy = field.distance_at(p[0], p[1] + h) - field.distance_at(p[0], p[1] - h);
        placed.push(MapObject {
            id: k as u32 + 1,
            class: class.clone(),
            x: p[0],
            y: p[1],
            theta: gy.atan2(gx),
            radius: Some(*radius),
        });
        cells.retain(|c| (c[0] - p[0]).hypot(c[1] - p[1]) >= 1.5);
    }
    placed
}
