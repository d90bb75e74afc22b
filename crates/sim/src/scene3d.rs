//! The 3D side of a world: the map's objects as meshes standing on the floor, walls (along the
//! map bounds, given as polylines, or extruded from a ROS map_server floor plan), and people
//! walking along waypoints as moving occluders.
//!
//! ```toml
//! [scene]
//! models_dir = "../shared/data/meshes"   # <class>.{ply,obj,off,stl}; else the built-ins
//! wall_height = 2.5
//! floor_plan = "willow.yaml"             # optional: occupied cells become walls
//! walls = [{ polyline = [[0, 3], [4, 3]], height = 1.0 }]
//! people = [{ waypoints = [[1, 1], [6, 1]], speed = 0.2, radius = 0.25, height = 1.7 }]
//! ```

use crate::world::World;
use objloc_core::FormatError;
use objloc_core::Se2;
use objloc_core::occupancy_grid::{Cell, OccupancyGrid};
use objloc_mesh::furniture::primitives::cylinder;
use objloc_render::{ClassMeshes, Scene, SceneObject, Wall, WorldError, scene_from_map};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;

/// A wall strip given in the world file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Corners `[x, y]` (metres).
    pub polyline: Vec<[f64; 2]>,
    /// Height (metres).
    #[serde(default = "default_wall_height")]
    pub height: f64,
}

/// A person: a cylinder walking back and forth along waypoints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PersonSpec {
    /// The walk, `[x, y]` (metres), traversed forwards then backwards.
    pub waypoints: Vec<[f64; 2]>,
    /// Distance walked per simulation step (metres).
    #[serde(default = "default_speed")]
    pub speed: f64,
    /// Body radius (metres).
    #[serde(default = "default_radius")]
    pub radius: f64,
    /// Body height (metres).
    #[serde(default = "default_person_height")]
    pub height: f64,
}

/// The `[scene]` table of a world file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// Directory of `<class>.{ply,obj,off,stl}` meshes, relative to the world file.
    #[serde(default)]
    pub models_dir: Option<String>,
    /// Height of the walls along the map bounds and of floor-plan walls (metres).
    #[serde(default = "default_wall_height")]
    pub wall_height: f64,
    /// A ROS map_server YAML whose occupied cells become walls, relative to the world file.
    #[serde(default)]
    pub floor_plan: Option<String>,
    /// Extra wall strips.
    #[serde(default)]
    pub walls: Vec<WallSpec>,
    /// People walking through the scene.
    #[serde(default)]
    pub people: Vec<PersonSpec>,
}

impl Default for SceneSpec {
    fn default() -> Self {
        SceneSpec {
            models_dir: None,
            wall_height: default_wall_height(),
            floor_plan: None,
            walls: Vec::new(),
            people: Vec::new(),
        }
    }
}

fn default_wall_height() -> f64 {
    2.5
}
fn default_speed() -> f64 {
    0.2
}
fn default_radius() -> f64 {
    0.25
}
fn default_person_height() -> f64 {
    1.7
}

/// First instance label used for people (object ids must stay below it).
pub const FIRST_PERSON_LABEL: u16 = 60_000;

/// Why a world's scene could not be built.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The world has no map.
    #[error("world `{0}` has no map loaded")]
    NoMap(String),
    /// An object model or the map could not be turned into a scene.
    #[error(transparent)]
    World(#[from] WorldError),
    /// The floor plan could not be read.
    // Not transparent: the FormatError must stay in the source chain (CLI exit code 3).
    #[error("{0}")]
    Format(#[from] FormatError),
}

/// The static scene of `world` (objects, walls; no people), with paths relative to `base`.
pub fn build_scene(world: &World, base: &Path) -> Result<Scene, SceneError> {
    let map = world
        .object_map()
        .ok_or_else(|| SceneError::NoMap(world.name.clone()))?;
    let spec = world.scene.clone().unwrap_or_default();
    let mut models = match &spec.models_dir {
        Some(dir) => ClassMeshes::with_dir(base.join(dir)),
        None => ClassMeshes::builtin(),
    };
    let mut scene = scene_from_map(map, &mut models, spec.wall_height)?;
    for w in &spec.walls {
        scene.walls.push(Wall::new(w.polyline.clone(), w.height));
    }
    if let Some(plan) = &spec.floor_plan {
        let grid = OccupancyGrid::load(&base.join(plan))?;
        scene
            .walls
            .extend(floor_plan_walls(&grid, spec.wall_height));
    }
    Ok(scene)
}

/// Adds the people of `world` at simulation step `step` to `scene`.
pub fn add_people(scene: &mut Scene, world: &World, step: usize) {
    let Some(spec) = &world.scene else { return };
    for (i, p) in spec.people.iter().enumerate() {
        let [x, y] = person_position(p, step);
        let body = Arc::new(cylinder(0.0, 0.0, 0.0, p.height, p.radius, 16));
        let label = FIRST_PERSON_LABEL.saturating_add(i as u16);
        scene.add(SceneObject::on_floor(
            label,
            "person",
            body,
            Se2::new(x, y, 0.0),
            0.0,
        ));
    }
}

/// Where a person is at `step`: `speed · step` metres along the walk, bouncing at its ends.
#[must_use]
pub fn person_position(p: &PersonSpec, step: usize) -> [f64; 2] {
    let lengths: Vec<f64> = p
        .waypoints
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .collect();
    let total: f64 = lengths.iter().sum();
    if p.waypoints.len() < 2 || total <= 0.0 {
        return p.waypoints.first().copied().unwrap_or([0.0, 0.0]);
    }
    let mut s = (p.speed * step as f64).rem_euclid(2.0 * total);
    if s > total {
        s = 2.0 * total - s;
    }
    for (w, len) in p.waypoints.windows(2).zip(&lengths) {
        if s <= *len {
            let t = if *len > 0.0 { s / len } else { 0.0 };
            return [
                w[0][0] + t * (w[1][0] - w[0][0]),
                w[0][1] + t * (w[1][1] - w[0][1]),
            ];
        }
        s -= len;
    }
    *p.waypoints.last().unwrap_or(&[0.0, 0.0])
}

/// Wall strips along the boundary between occupied and other cells, merged into maximal
/// straight runs so that a building map gives thousands of strips, not millions.
#[must_use]
pub fn floor_plan_walls(grid: &OccupancyGrid, height: f64) -> Vec<Wall> {
    let occ = |i: i64, j: i64| grid.cell(i, j) == Cell::Occupied;
    let corner = |i: i64, j: i64| {
        let c = grid.cell_center(i, j);
        let h = grid.resolution / 2.0;
        // The lower-left corner of cell (i, j), in the map frame (rotation by the origin yaw).
        let (s, co) = grid.origin[2].sin_cos();
        [c[0] - co * h + s * h, c[1] - s * h - co * h]
    };
    let mut walls = Vec::new();
    let (w, h) = (grid.width as i64, grid.height as i64);
    // Horizontal edges: between rows j − 1 and j.
    for j in 0..=h {
        let mut i = 0;
        while i < w {
            let edge = |i| occ(i, j) != occ(i, j - 1);
            if !edge(i) {
                i += 1;
                continue;
            }
            let start = i;
            while i < w && edge(i) {
                i += 1;
            }
            walls.push(Wall::new(vec![corner(start, j), corner(i, j)], height));
        }
    }
    // Vertical edges: between columns i − 1 and i.
    for i in 0..=w {
        let mut j = 0;
        while j < h {
            let edge = |j| occ(i, j) != occ(i - 1, j);
            if !edge(j) {
                j += 1;
                continue;
            }
            let start = j;
            while j < h && edge(j) {
                j += 1;
            }
            walls.push(Wall::new(vec![corner(i, start), corner(i, j)], height));
        }
    }
    walls
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn people_bounce_along_their_walk() {
        let p = PersonSpec {
            waypoints: vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]],
            speed: 0.5,
            radius: 0.25,
            height: 1.7,
        };
        assert_eq!(person_position(&p, 0), [0.0, 0.0]);
        assert_eq!(person_position(&p, 5), [2.0, 0.5]);
        assert_eq!(person_position(&p, 6), [2.0, 1.0]);
        assert_eq!(person_position(&p, 7), [2.0, 0.5]);
        assert_eq!(person_position(&p, 12), [0.0, 0.0]);
    }

    #[test]
    fn a_single_occupied_cell_gives_four_walls_on_its_sides() {
        let mut cells = vec![Cell::Free; 9];
        cells[4] = Cell::Occupied;
        let g = OccupancyGrid {
            width: 3,
            height: 3,
            resolution: 1.0,
            origin: [0.0, 0.0, 0.0],
            cells,
        };
        let walls = floor_plan_walls(&g, 2.0);
        assert_eq!(walls.len(), 4);
        let mut ends: Vec<[f64; 2]> = walls.iter().flat_map(|w| w.polyline.clone()).collect();
        ends.sort_by(|a, b| a.partial_cmp(b).unwrap());
        ends.dedup();
        assert_eq!(ends, vec![[1.0, 1.0], [1.0, 2.0], [2.0, 1.0], [2.0, 2.0]]);
    }

    #[test]
    fn a_wall_run_is_merged() {
        let mut cells = vec![Cell::Free; 12];
        for c in &mut cells[4..8] {
            *c = Cell::Occupied;
        }
        let g = OccupancyGrid {
            width: 4,
            height: 3,
            resolution: 0.5,
            origin: [0.0, 0.0, 0.0],
            cells,
        };
        // A 4-cell bar: two long walls and two end caps.
        assert_eq!(floor_plan_walls(&g, 2.0).len(), 4);
    }
}
