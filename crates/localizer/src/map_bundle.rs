//! [`MapBundle`]: everything the localizer knows of the building before it starts.

use objloc_core::object_map::ObjectMap;
use objloc_core::object_map::{Bounds, MAP_VERSION};
use objloc_core::occupancy_grid::OccupancyGrid;
use objloc_hybrid::HybridMap;
use objloc_pf::ObservationOffsets;
use objloc_recognition::BandedLibrary;

/// The map the localizer localizes in.
#[derive(Debug, Clone)]
pub struct MapBundle {
    /// The object map: each object's class, position and heading (GLSOR-3D Sec. III-A).
    pub objects: ObjectMap,
    /// An occupancy grid (a ROS map_server map or a floor plan): the scan's walls, and the free
    /// space particles are drawn in. Without it, particles are drawn over the object map's
    /// free space (its bounds, its `free_space` polygons, outside every footprint).
    pub grid: Option<OccupancyGrid>,
    /// Object models (`objloc model build`): PVHK descriptors by view angle in range bands,
    /// for the `class` and `glsor3d` updates.
    pub models: Option<BandedLibrary>,
    /// Where each class is observed, per view angle, in the order of the map's classes as the
    /// filter indexes them; overrides the offsets the models carry. `None`: the models'.
    pub surface_offsets: Option<ObservationOffsets>,
    /// A hybrid map (Park et al. 2009: nodes of 360-bin depth maps and object location maps),
    /// for place observations ([`crate::Localizer::place`]). Each node's `world_pose` places it
    /// in the map frame.
    pub hybrid: Option<HybridMap>,
}

impl MapBundle {
    /// A bundle of an object map alone.
    #[must_use]
    pub fn objects(objects: ObjectMap) -> Self {
        MapBundle {
            objects,
            grid: None,
            models: None,
            surface_offsets: None,
            hybrid: None,
        }
    }

    /// A bundle of a hybrid map alone: the object map holds no object, and its bounds are the
    /// nodes' boundaries (each node's position ± its radius), where the particles start.
    #[must_use]
    pub fn hybrid(map: HybridMap) -> Self {
        let r = map.node_radius_m;
        let (mut min, mut max) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for n in &map.nodes {
            let p = [n.world_pose.x, n.world_pose.y];
            for i in 0..2 {
                min[i] = min[i].min(p[i] - r);
                max[i] = max[i].max(p[i] + r);
            }
        }
        if map.nodes.is_empty() {
            (min, max) = ([0.0; 2], [1.0; 2]);
        }
        MapBundle::objects(ObjectMap {
            version: MAP_VERSION,
            bounds: Bounds { min, max },
            free_space: None,
            objects: Vec::new(),
        })
        .with_hybrid(map)
    }

    /// With a hybrid map.
    #[must_use]
    pub fn with_hybrid(mut self, map: HybridMap) -> Self {
        self.hybrid = Some(map);
        self
    }

    /// With an occupancy grid.
    #[must_use]
    pub fn with_grid(mut self, grid: OccupancyGrid) -> Self {
        self.grid = Some(grid);
        self
    }

    /// With object models.
    #[must_use]
    pub fn with_models(mut self, models: BandedLibrary) -> Self {
        self.models = Some(models);
        self
    }
}
