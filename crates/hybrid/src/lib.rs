//! The hybrid-map localizer of Park et al. 2009 ("Vision-based global localization for mobile
//! robots with hybrid maps of objects and spatial layouts"), read as `shared/DESIGN.md` says.
//!
//! - Map (Sec. 3): [`node`] (Eq. 1–2: horizontal depth map + object location map),
//!   [`topological_map`] (Eq. 3: arcs, adjacency matrix, Dijkstra), [`map_file`] (JSON),
//!   [`node_alignment`] (Sec. 3.2).
//! - Perception (Sec. 4.1): [`observation`] (what the robot perceived from one place),
//!   [`observation_file`] (a robot's own, JSON), [`stereo`] (the camera's noise, σ_z ∝ z²),
//!   [`recognition`] + [`spectral`] (ratio test, spectral matching).
//! - Localization (Sec. 4): [`candidate_nodes`] (Eq. 4–5), [`kabsch3d`] + [`coarse_pose`]
//!   (Eq. 6–16 with RANSAC), the fine pose by objloc-scanmatch's pooled SSM over all candidates
//!   (Eq. 17–28), [`localize()`](localize::localize).
//!
//! This is the runtime: it depends on no simulator. The simulated stereo camera, feature
//! objects on meshes, map building in a simulated scene and the paper's Sec. 5 experiments are
//! objloc-hybrid-sim's; `objloc_localizer::Localizer::place` runs [`localize()`] online.
//!
//! # Example
//!
//! ```
//! use objloc_core::Se2;
//! use objloc_core::rng::splitmix64;
//! use objloc_hybrid::topological_map::MAP_FORMAT_VERSION;
//! use objloc_hybrid::{HybridMap, LocalizeConfig, ModelFeature, Node, NodeObject, Observation, ObservedFeature, localize};
//! use objloc_scanmatch::DepthMap360;
//!
//! // The horizontal depth map (Eq. 1) of a 6 m × 4 m room, seen from `pose` in the room frame.
//! let room = |pose: Se2| {
//!     let ranges: Vec<Option<f64>> = (0..360)
//!         .map(|k| {
//!             let a = f64::from(k).to_radians() + pose.theta;
//!             let tx = if a.cos() > 0.0 { 3.0 - pose.x } else { -3.0 - pose.x } / a.cos();
//!             let ty = if a.sin() > 0.0 { 2.0 - pose.y } else { -2.0 - pose.y } / a.sin();
//!             Some(tx.abs().min(ty.abs()))
//!         })
//!         .collect();
//!     DepthMap360::from_ranges(&ranges)
//! };
//! // One object of 24 features with distinct unit descriptors, on a cabinet by the far wall.
//! let descriptor = |k: u64| {
//!     let d: Vec<f32> = (0..32).map(|i| (splitmix64(k * 32 + i) % 1000) as f32 - 500.0).collect();
//!     let n = d.iter().map(|x| x * x).sum::<f32>().sqrt();
//!     d.into_iter().map(|x| x / n).collect::<Vec<f32>>()
//! };
//! let points: Vec<[f64; 3]> = (0..24u32)
//!     .map(|k| [2.2 + 0.05 * f64::from(k % 3), -0.6 + 0.1 * f64::from(k % 8), 0.3 + 0.2 * f64::from(k / 8)])
//!     .collect();
//! let features = points.iter().enumerate().map(|(k, p)| ModelFeature { descriptor: descriptor(k as u64), point: *p });
//! let node = Node {
//!     id: 1,
//!     name: "room".into(),
//!     world_pose: Se2::IDENTITY,
//!     aligned_pose: Se2::IDENTITY,
//!     depth_map: room(Se2::IDENTITY),
//!     objects: vec![NodeObject { id: 1, class: "cabinet".into(), features: features.collect() }],
//! };
//! let map = HybridMap { version: MAP_FORMAT_VERSION, descriptor_dim: 32, node_radius_m: 3.5, nodes: vec![node], arcs: vec![] };
//! // The robot stands 0.3 m from the node, turned 0.2 rad, and sees the features and the walls.
//! let robot = Se2::new(0.3, -0.2, 0.2);
//! let seen = Observation {
//!     features: points
//!         .iter()
//!         .enumerate()
//!         .map(|(k, p)| {
//!             let q = robot.inverse().transform_point([p[0], p[1]]);
//!             let point = [q[0], q[1], p[2]];
//!             ObservedFeature { descriptor: descriptor(k as u64), point, range_m: q[0].hypot(q[1]), truth: (0, 0) }
//!         })
//!         .collect(),
//!     depth_map: room(robot),
//! };
//! let r = localize(&map, &seen, &LocalizeConfig::default(), 7).unwrap();
//! assert!(r.pose_in_world.distance(&robot) < 0.05, "{:?}", r.pose_in_world);
//! assert!(r.pose_in_world.heading_error(&robot).to_degrees() < 1.0);
//! ```

/// What the robot perceives at a place, the camera's noise, and object recognition with its
/// spectral geometric check (Sec. 4.1).
pub mod perception {
    pub mod observation;
    pub mod observation_file;
    pub mod recognition;
    pub mod spectral;
    pub mod stereo;
}

/// The hybrid map: nodes with their depth maps and object models, aligned by odometry, built and
/// stored (Sec. 3).
pub mod map {
    pub mod map_file;
    pub mod node;
    pub mod node_alignment;
    pub mod topological_map;
}

/// Localization in the map (Sec. 4): candidate nodes, the coarse pose by SVD, the 3D rigid fit,
/// and the whole pipeline.
pub mod localization {
    pub mod candidate_nodes;
    pub mod coarse_pose;
    pub mod kabsch3d;
    pub mod localize;
}

pub use localization::{candidate_nodes, coarse_pose, kabsch3d, localize};
pub use map::{map_file, node, node_alignment, topological_map};
pub use perception::{observation, observation_file, recognition, spectral, stereo};

pub use localize::{HybridResult, LocalizeConfig, LocalizeError, SsmPreset, localize};
pub use node::{ModelFeature, Node, NodeObject};
pub use observation::{Observation, ObservedFeature};
pub use topological_map::{HybridMap, MapArc, Route};
