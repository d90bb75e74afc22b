//! The state space `S` of GLSOR-3D's map as a fast membership test: inside the bounds, inside a
//! free-space polygon (if any), outside every object's footprint. Footprints are looked up in a
//! grid, so the test costs the same for 5 objects or 5 000 (the map's own
//! [`ObjectMap::is_free`] scans them all).

use crate::landmark_index::LandmarkIndex;
use objloc_core::object_map::{ObjectMap, point_in_polygon};
use objloc_core::occupancy_grid::{Cell, OccupancyGrid};

/// A precomputed free-space test for one map.
#[derive(Debug, Clone)]
pub struct FreeSpace {
    map: ObjectMap,
    footprints: LandmarkIndex,
    grid: Option<OccupancyGrid>,
}

impl FreeSpace {
    /// Indexes `map`'s footprints.
    #[must_use]
    pub fn new(map: &ObjectMap) -> Self {
        let largest = map
            .objects
            .iter()
            .filter_map(|o| o.radius)
            .fold(0.0, f64::max);
        FreeSpace {
            map: map.clone(),
            footprints: LandmarkIndex::new(map, largest.max(0.05)),
            grid: None,
        }
    }

    /// [`Self::new`], further restricted to the cells an occupancy grid knows to be free: a
    /// floor plan or laser map keeps particles out of walls and out of the unknown space
    /// around the building, which the map's bounds rectangle includes.
    #[must_use]
    pub fn with_grid(map: &ObjectMap, grid: &OccupancyGrid) -> Self {
        FreeSpace {
            grid: Some(grid.clone()),
            ..FreeSpace::new(map)
        }
    }

    /// The occupancy grid the free space is restricted to, if any.
    #[must_use]
    pub fn grid(&self) -> Option<&OccupancyGrid> {
        self.grid.as_ref()
    }

    /// The map.
    #[must_use]
    pub fn map(&self) -> &ObjectMap {
        &self.map
    }

    /// The area of `S` (m²): with a grid, its cells whose centre is in `S`; without, the
    /// bounds rectangle (footprints and polygons aside).
    #[must_use]
    pub fn area(&self) -> f64 {
        match &self.grid {
            Some(g) => {
                let mut cells = 0usize;
                for j in 0..g.height as i64 {
                    for i in 0..g.width as i64 {
                        let [x, y] = g.cell_center(i, j);
                        cells += usize::from(g.cell(i, j) == Cell::Free && self.contains(x, y));
                    }
                }
                cells as f64 * g.resolution * g.resolution
            }
            None => {
                let b = &self.map.bounds;
                (b.max[0] - b.min[0]).max(0.0) * (b.max[1] - b.min[1]).max(0.0)
            }
        }
    }

    /// True when a robot at `(x, y)` is in `S`; agrees with [`ObjectMap::is_free`].
    #[must_use]
    pub fn contains(&self, x: f64, y: f64) -> bool {
        if !self.map.bounds.contains(x, y) {
            return false;
        }
        if let Some(polys) = &self.map.free_space
            && !polys.iter().any(|p| point_in_polygon(p, x, y))
        {
            return false;
        }
        if let Some(grid) = &self.grid
            && grid.at(x, y) != Cell::Free
        {
            return false;
        }
        let mut free = true;
        self.footprints.for_each_near(x, y, |k| {
            let o = &self.footprints.landmarks[k];
            if o.radius > 0.0 && (o.x - x).hypot(o.y - y) <= o.radius {
                free = false;
            }
        });
        free
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::object_map::{Bounds, MAP_VERSION, MapObject};
    use objloc_core::rng::stream;
    use rand::RngExt;

    #[test]
    fn agrees_with_the_maps_own_test() {
        let mut rng = stream(4, &[]);
        let objects = (0..300)
            .map(|i| MapObject {
                id: i,
                class: "c".into(),
                x: rng.random::<f64>() * 30.0,
                y: rng.random::<f64>() * 30.0,
                theta: 0.0,
                radius: if i % 3 == 0 {
                    None
                } else {
                    Some(rng.random::<f64>() * 1.5)
                },
            })
            .collect();
        let map = ObjectMap {
            version: MAP_VERSION,
            bounds: Bounds {
                min: [0.0, 0.0],
                max: [30.0, 30.0],
            },
            free_space: Some(vec![vec![[0.0, 0.0], [30.0, 0.0], [0.0, 30.0]]]),
            objects,
        };
        let fs = FreeSpace::new(&map);
        for _ in 0..20_000 {
            let (x, y) = (
                rng.random::<f64>() * 34.0 - 2.0,
                rng.random::<f64>() * 34.0 - 2.0,
            );
            assert_eq!(fs.contains(x, y), map.is_free(x, y), "at ({x}, {y})");
        }
    }
}
