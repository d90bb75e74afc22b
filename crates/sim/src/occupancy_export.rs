//! A world as a ROS map_server occupancy grid, the map AMCL, Beluga, nav2 and objloc's own
//! scan update read: the world's walls (bounds, wall strips, floor plan) and the outlines of
//! its objects' meshes between the floor and a height cap, rasterized at a given resolution.
//!
//! Cells inside the map bounds are free unless something stands in them; cells outside are
//! unknown. Object outlines are what a horizontal scanner would see, so a grid of them is
//! what a SLAM system would have built in the same room.

use crate::scene3d::{SceneError, build_scene};
use crate::world::World;
use objloc_core::occupancy_grid::{Cell, MAX_CELLS, OccupancyGrid};
use objloc_render::Scene;

/// Why a world cannot be rasterized.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The resolution is not a positive number of metres.
    #[error("resolution {0} m: expected a positive cell size")]
    Resolution(f64),
    /// The grid would have more cells than [`MAX_CELLS`].
    #[error("a {width} × {height} grid at this resolution exceeds {MAX_CELLS} cells")]
    TooLarge {
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
    },
    /// The world's scene could not be built.
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// What counts as an obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExportConfig {
    /// Cell side (metres).
    pub resolution: f64,
    /// Parts of object meshes above this height are ignored (metres), like a table top seen
    /// by no 2D scanner mounted lower; the default is a typical robot's scanner-to-head band.
    pub max_height: f64,
    /// Whether object outlines are drawn, or only the walls.
    pub objects: bool,
}

impl Default for ExportConfig {
    fn default() -> Self {
        ExportConfig {
            resolution: 0.05,
            max_height: 2.0,
            objects: true,
        }
    }
}

/// Rasterizes `world` (its scene built as the renderer sees it) into an occupancy grid.
///
/// # Errors
/// [`ExportError`] for a bad resolution, an oversized grid or an unreadable scene.
pub fn occupancy_grid(world: &World, cfg: &ExportConfig) -> Result<OccupancyGrid, ExportError> {
    let scene = build_scene(world, &world.base_dir)?;
    let map = world
        .object_map()
        .ok_or_else(|| SceneError::NoMap(world.name.clone()))?;
    let mut grid = empty_grid(map.bounds.min, map.bounds.max, cfg.resolution)?;
    draw_scene(&mut grid, &scene, cfg);
    Ok(grid)
}

/// A grid over `[min, max]` plus one cell of margin, free inside the bounds, unknown outside.
fn empty_grid(min: [f64; 2], max: [f64; 2], res: f64) -> Result<OccupancyGrid, ExportError> {
    if !(res > 0.0 && res.is_finite()) {
        return Err(ExportError::Resolution(res));
    }
    let cells = |extent: f64| (extent / res).ceil().max(0.0) + 2.0;
    let (w, h) = (cells(max[0] - min[0]), cells(max[1] - min[1]));
    if w * h > MAX_CELLS as f64 {
        return Err(ExportError::TooLarge {
            width: w as usize,
            height: h as usize,
        });
    }
    let (width, height) = (w as usize, h as usize);
    let mut grid = OccupancyGrid {
        width,
        height,
        resolution: res,
        origin: [min[0] - res, min[1] - res, 0.0],
        cells: vec![Cell::Unknown; width * height],
    };
    for j in 1..height - 1 {
        for i in 1..width - 1 {
            grid.cells[j * width + i] = Cell::Free;
        }
    }
    Ok(grid)
}

fn draw_scene(grid: &mut OccupancyGrid, scene: &Scene, cfg: &ExportConfig) {
    for wall in &scene.walls {
        for seg in wall.polyline.windows(2) {
            draw_segment(grid, seg[0], seg[1]);
        }
    }
    if !cfg.objects {
        return;
    }
    for o in &scene.objects {
        let world: Vec<[f64; 3]> = o
            .mesh
            .vertices
            .iter()
            .map(|v| {
                let p = o.pose * nalgebra::Point3::new(v[0], v[1], v[2]);
                [p.x, p.y, p.z]
            })
            .collect();
        for t in &o.mesh.triangles {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                let (pa, pb) = (world[a as usize], world[b as usize]);
                // Edges wholly above the cap are invisible to the scanner; partly above are
                // drawn whole, which errs on the side of an obstacle.
                if pa[2].min(pb[2]) <= cfg.max_height {
                    draw_segment(grid, [pa[0], pa[1]], [pb[0], pb[1]]);
                }
            }
        }
    }
}

/// Marks every cell the segment passes through, sampled at a quarter cell.
fn draw_segment(grid: &mut OccupancyGrid, a: [f64; 2], b: [f64; 2]) {
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    if !len.is_finite() {
        return;
    }
    let n = ((len / (0.25 * grid.resolution)).ceil() as usize).clamp(1, 1 << 20);
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let (i, j) = grid.cell_of(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
        if i >= 0 && j >= 0 && (i as usize) < grid.width && (j as usize) < grid.height {
            grid.cells[j as usize * grid.width + i as usize] = Cell::Occupied;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_world_has_walls_objects_and_free_floor() {
        let world = World::default_world();
        let grid = occupancy_grid(&world, &ExportConfig::default()).unwrap();
        let map = world.object_map().unwrap();
        // A 10 × 8 m room at 5 cm: 200 × 160 cells plus the margin.
        assert_eq!((grid.width, grid.height), (202, 162));
        let wall = grid.at(map.bounds.min[0] + 0.01, 4.0);
        assert_eq!(wall, Cell::Occupied, "the bounds are walls");
        assert_eq!(grid.at(-1.0, -1.0), Cell::Unknown);
        let occupied_near = |x: f64, y: f64| {
            (-8..=8).any(|di| {
                (-8..=8).any(|dj| {
                    grid.at(x + 0.05 * f64::from(di), y + 0.05 * f64::from(dj)) == Cell::Occupied
                })
            })
        };
        for o in &map.objects {
            assert!(occupied_near(o.x, o.y), "object {} is drawn", o.id);
        }
        let free = grid.cells.iter().filter(|c| **c == Cell::Free).count();
        assert!(
            free > grid.cells.len() * 3 / 4,
            "the floor is mostly free: {free}"
        );
        let walls_only = occupancy_grid(
            &world,
            &ExportConfig {
                objects: false,
                ..ExportConfig::default()
            },
        )
        .unwrap();
        let o = &map.objects[0];
        assert!(!(-2..=2).any(|d| walls_only.at(o.x + 0.05 * f64::from(d), o.y) == Cell::Occupied));
    }

    #[test]
    fn bad_resolutions_are_refused() {
        let world = World::default_world();
        for r in [0.0, -0.1, f64::NAN, 1e-7] {
            let cfg = ExportConfig {
                resolution: r,
                ..ExportConfig::default()
            };
            assert!(occupancy_grid(&world, &cfg).is_err(), "{r}");
        }
    }
}
