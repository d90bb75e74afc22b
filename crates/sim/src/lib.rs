//! objloc's simulator: from a [`world::World`] (map, path, sensor and noise settings) to a
//! [`objloc_core::dataset::Dataset`] a localizer reads back.
//!
//! - [`world`]: the world file (TOML) and the embedded default world.
//! - [`trajectory`]: the robot's true path along the waypoints.
//! - [`object_sensor`]: object observations in the field of view, with noise, misses, clutter.
//! - [`scene3d`]: the 3D scene: meshes, walls, floor plans, people.
//! - [`occupancy_export`]: the world as a ROS map_server occupancy grid.
//! - [`path_check`]: is a path drivable: collisions with walls and footprints, circling.
//! - [`simulate`](mod@simulate): the whole run, with noisy odometry from the odometry motion model.
//!
//! # Example
//!
//! ```
//! use objloc_sim::{World, simulate};
//!
//! // The embedded default world: a 10 × 8 m room with nine pieces of furniture.
//! let world = World::default_world();
//! let dataset = simulate(&world, 7).unwrap();
//! assert_eq!(dataset.frames.len(), dataset.odometry.len());
//! // The same seed gives the same dataset, bit for bit.
//! assert_eq!(simulate(&world, 7).unwrap().odometry, dataset.odometry);
//! ```

pub mod object_sensor;
pub mod occupancy_export;
pub mod path_check;
pub mod scene3d;
pub mod simulate;
pub mod trajectory;
pub mod world;

pub use simulate::simulate;
pub use world::World;
