//! objloc's backbone: the plain data types every stage reads and writes.
//!
//! - [`se2`]: planar poses (SE(2)) and their group laws; [`angle`]: wrapping and circular means.
//! - [`object_map`]: the object map `m = (S, O)` of GLSOR-3D.
//! - [`occupancy_grid`]: ROS map_server YAML + PGM floor plans.
//! - [`dataset`]: a recorded or simulated run (odometry, observations, ground truth).
//! - [`tum`]: TUM trajectory files, read by `evo`.
//! - [`planar_scan`]: a planar range scan (`sensor_msgs/LaserScan`), as datasets store it.
//! - [`odometry`]: the odometry motion model (Probabilistic Robotics, Table 5.6).
//! - [`rng`]: the seeded random streams all randomness comes from.
//! - [`progress`]: how long library calls report progress to the CLI.
//! - [`error`]: the typed error of every reader, with file, place and expectation.
//!
//! # Example
//!
//! ```
//! use objloc_core::Se2;
//! use objloc_core::object_map::ObjectMap;
//! use std::path::Path;
//!
//! // The robot at (1, 2) facing +y sees an object 1.5 m ahead: where is it in the map?
//! let robot = Se2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
//! let [x, y] = robot.transform_point([1.5, 0.0]);
//! assert!((x - 1.0).abs() < 1e-12 && (y - 3.5).abs() < 1e-12);
//!
//! let map = ObjectMap::from_json(
//!     r#"{"version": 1, "bounds": {"min": [0, 0], "max": [5, 4]},
//!         "objects": [{"id": 1, "class": "sofa", "x": 1.0, "y": 3.5, "theta": 0.0}]}"#,
//!     Path::new("inline.json"),
//! )
//! .unwrap();
//! assert_eq!(map.objects[0].class, "sofa");
//! // A malformed map names the field that is wrong.
//! let bad = ObjectMap::from_json(r#"{"version": 1}"#, Path::new("bad.json"));
//! assert!(bad.unwrap_err().to_string().contains("bad.json"));
//! ```

pub mod angle;
pub mod camera;
pub mod dataset;
pub mod error;
pub mod object_map;
pub mod occupancy_grid;
pub mod odometry;
pub mod planar_scan;
pub mod progress;
pub mod rng;
pub mod se2;
pub mod tum;

pub use error::FormatError;
pub use se2::Se2;
