//! objloc's backbone: the plain data types every stage reads and writes.
//!
//! - [`se2`]: planar poses (SE(2)) and their group laws; [`angle`]: wrapping and circular means.
//! - [`object_map`]: the object map `m = (S, O)` of GLSOR-3D.
//! - [`occupancy_grid`]: ROS map_server YAML + PGM floor plans.
//! - [`dataset`]: a recorded or simulated run (odometry, observations, ground truth).
//! - [`tum`]: TUM trajectory files, read by `evo`.
//! - [`odometry`]: the odometry motion model (Probabilistic Robotics, Table 5.6).
//! - [`rng`]: the seeded random streams all randomness comes from.
//! - [`error`]: the typed error of every reader, with file, place and expectation.

pub mod angle;
pub mod dataset;
pub mod error;
pub mod object_map;
pub mod occupancy_grid;
pub mod odometry;
pub mod rng;
pub mod se2;
pub mod tum;

pub use error::FormatError;
pub use se2::Se2;
