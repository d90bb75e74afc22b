//! [`MapBundle`]: everything the localizer knows of the building before it starts.

use objloc_core::object_map::ObjectMap;
use objloc_core::occupancy_grid::OccupancyGrid;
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
        }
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
