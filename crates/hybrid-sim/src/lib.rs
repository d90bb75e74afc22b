//! The hybrid-map paper (Park et al. 2009) in simulation, above the runtime `objloc-hybrid`:
//!
//! - the simulated stereo camera: [`stereo_depth_map`] (the horizontal depth map, Eq. 1 and
//!   Eq. 20, with σ_z ∝ z²), [`features`] (feature points and view-dependent descriptors on
//!   object meshes), [`observe`](mod@observe) (what the robot perceives from one place, with visibility
//!   against rendered depth);
//! - map building in a simulated scene: [`map_builder`] ([`build_hybrid_map`]: a node's depth
//!   map and object location map observed at each node pose, arcs by node alignment);
//! - the paper's Sec. 5 experiments: [`environments`] (home, office), [`experiment`] and
//!   [`experiment_trials`] ([`run_experiment`], [`traced_trial`] for Fig. 16), each test
//!   position a robot switched on there and localized through
//!   [`objloc_localizer::Localizer::place`]; objloc-eval draws Fig. 13, 16 and 20.
//!
//! # Example
//!
//! ```
//! use objloc_core::Se2;
//! use objloc_hybrid::{LocalizeConfig, SsmPreset, localize};
//! use objloc_hybrid_sim::features::{FeatureConfig, sample_feature_objects, wall_clutter};
//! use objloc_hybrid_sim::{BuildConfig, build_hybrid_map, observe};
//! use objloc_render::world::builtin_room;
//!
//! // A furnished room, its objects' feature points, and a map of two nodes joined by an arc.
//! let scene = builtin_room();
//! let mut objects = sample_feature_objects(&scene, &[], &FeatureConfig::default(), 3);
//! objects.push(wall_clutter(&scene, 80, 3));
//! let nodes = [Se2::new(-1.3, 0.6, 0.0), Se2::new(1.5, 0.6, 0.3)];
//! let cfg = BuildConfig { arcs: Some(vec![(0, 1)]), ..BuildConfig::default() };
//! let map = build_hybrid_map(&scene, &nodes, &objects, &cfg, 3);
//! // Global localization: recognition → candidate nodes → SVD coarse pose → SSM fine pose.
//! let robot = Se2::new(-1.0, 0.1, 2.0);
//! let seen = observe(&scene, &objects, robot, &cfg.sensor, 17);
//! let r = localize(&map, &seen, &LocalizeConfig::with_preset(SsmPreset::Fast), 17).unwrap();
//! assert_eq!(r.node, 0);
//! assert!(r.pose_in_world.distance(&robot) < 0.1, "{:?}", r.pose_in_world);
//! assert!(r.pose_in_world.heading_error(&robot).to_degrees() < 2.0);
//! ```

pub mod environments;
pub mod experiment;
pub mod experiment_trials;
pub mod features;
pub mod map_builder;
pub mod observe;
pub mod stereo_depth_map;

pub use environments::Environment;
pub use experiment::{
    ExperimentArtifacts, ExperimentResult, HybridExperimentConfig, run_experiment, traced_trial,
};
pub use experiment_trials::TrialRecord;
pub use map_builder::{BuildConfig, build_hybrid_map};
pub use observe::{SensorConfig, observe};
