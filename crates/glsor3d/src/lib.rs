//! GLSOR-3D end to end (Ribeiro, Brandão, Costeira, Veloso): from depth frames to a pose.
//!
//! - [`partial_view`]: each object's partial view in a frame and its position `T̃`.
//! - [`segmentation`] (with [`floor_plane`], [`wall_removal`]): partial views from depth alone;
//!   [`segmentation_score`]: against ground-truth labels; [`segmentation_eval`]: on rendered frames.
//! - [`simulate3d`]: datasets from a world rendered by a depth camera, with PVHK descriptors;
//!   [`frame_observations`]: frames datasets (depth PNGs) and their perception by the localizer.
//! - [`experiment`]: the paper's protocol (Tables I, II; Fig. 7).
//! - [`appearance`]: descriptors against the object models, once per frame, as the particle
//!   filter's appearance tables (updates `class`, Eq. 5, and `glsor3d`, Eq. 6–7);
//!   [`view_robust`]: Eq. 7 blended with the class level, so that a misrecognised view angle
//!   cannot lock the filter onto a wrong mode.
//!
//! # Example
//!
//! ```
//! use objloc_core::Se2;
//! use objloc_glsor3d::DepthSimConfig;
//! use objloc_glsor3d::partial_view::FrameCamera;
//! use objloc_glsor3d::segmentation::segment_frame;
//! use objloc_glsor3d::simulate3d::render_step;
//! use objloc_render::NoiseModel;
//! use objloc_sim::World;
//! use objloc_sim::scene3d::build_scene;
//!
//! // One 160 × 120 depth frame of the default world, cut into partial views without labels.
//! let world = World::default_world();
//! let scene = build_scene(&world, &world.base_dir).unwrap();
//! let cfg = DepthSimConfig { resolution_scale: 0.25, min_pixels: 40, ..DepthSimConfig::default() };
//! let camera = cfg.camera();
//! let pose = Se2::new(2.5, 1.2, 0.25);
//! let frame = render_step(&scene, &world, &camera, &NoiseModel::noiseless(), pose, 0, 1);
//! let fc = FrameCamera::from_depth_camera(&camera, frame.depth.width);
//! let seg = segment_frame(&frame.depth, &fc, &cfg.segmentation_config()).unwrap();
//! assert!(seg.views.len() >= 3, "{} views", seg.views.len());
//! // Some view's T̃ (robot frame) lies near the map's robot object at (6.8, 0.9): what the
//! // filter's Eq. 4 compares with the map.
//! let truth = pose.inverse().transform_point([6.8, 0.9]);
//! let nearest = seg
//!     .views
//!     .iter()
//!     .map(|v| (v.position[0] - truth[0]).hypot(v.position[1] - truth[1]))
//!     .fold(f64::INFINITY, f64::min);
//! assert!(nearest < 0.35, "nearest T̃ {nearest} m from the robot object");
//! ```

pub mod experiment;
pub mod frame_observations;
pub mod position_bias;
pub mod segmentation_eval;
pub mod segmentation_score;
pub mod simulate3d;

// Perception runs on a robot, so it lives in `objloc-perception`, below the simulator; these
// paths stay for the experiments and the examples that name them.
pub use objloc_perception::{
    appearance, class_models, floor_plane, frame_appearance, partial_view, segmentation,
    view_robust, wall_removal,
};
pub use simulate3d::{DepthSimConfig, simulate_depth};
