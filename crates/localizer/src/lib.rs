//! The online localizer of objloc: one [`Localizer`] that every driver runs — `objloc
//! localize`, the experiments, a ROS node, the Python binding — built from a [`MapBundle`], one
//! [`LocalizerConfig`] and a seed.
//!
//! | stage | module | paper |
//! |---|---|---|
//! | configuration and presets (TOML, `version = 1`) | [`config`] | |
//! | the map: objects, grid, models | [`map_bundle`] | GLSOR-3D Sec. III-A |
//! | inputs: scans, detections | [`inputs`] | |
//! | a planar scan from a depth frame (`pointcloud_to_laserscan`) | [`depth_scan`] | |
//! | the loop: perceive, weigh, estimate | [`localizer`] | GLSOR-3D Sec. II-B, III; Eq. 3–7 |
//! | a recorded dataset, replayed | [`replay`] | |
//! | the models' surface offsets and footprints | [`surface_offsets`] | Eq. 4 with the visible surface, against the footprint |
//! | the scan's fine stage | [`scan_refinement`] | hybrid maps Sec. 4.3 |
//! | a place observation against a hybrid map | [`Localizer::place`] (`objloc_hybrid`) | hybrid maps Sec. 4 |
//! | why an input was refused | [`error`] | |
//!
//! The runtime stands alone: this crate depends on no simulator, evaluation or plotting code.
//!
//! Inputs come one at a time, in stamp order: [`Localizer::odometry`], then any of
//! [`Localizer::depth`], [`Localizer::scan`], [`Localizer::detections`] (or
//! [`Localizer::observations`] for objects perceived elsewhere), or [`Localizer::place`] for a
//! place observation against a hybrid map (Park et al. 2009: a global fix the filter is reset
//! around). Each sensor input is one filter step, and returns a [`LocalizerEstimate`]: stamp,
//! pose, covariance, hypotheses, health.

pub mod config;
pub mod depth_scan;
pub mod error;
pub mod inputs;
pub mod localizer;
pub mod map_bundle;
pub mod replay;
pub mod scan_refinement;
pub mod surface_offsets;

pub use config::{Evidence, LocalizerConfig, ObjectUpdate, Preset};
pub use error::LocalizerError;
pub use inputs::{DetectedClass, Detection, PlanarScan};
pub use localizer::{Localizer, LocalizerEstimate, PlaceEstimate};
pub use map_bundle::MapBundle;
