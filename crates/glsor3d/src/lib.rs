//! GLSOR-3D end to end (Ribeiro, Brandão, Costeira, Veloso): from depth frames to a pose.
//!
//! - [`partial_view`]: each object's partial view in a frame and its position `T̃`.
//! - [`segmentation`] (with [`floor_plane`], [`wall_removal`]): partial views from depth alone;
//!   [`segmentation_score`]: against ground-truth labels; [`segmentation_eval`]: on rendered frames.
//! - [`simulate3d`]: datasets from a world rendered by a depth camera, with PVHK descriptors;
//!   [`frame_observations`]: frames datasets (depth PNGs) and their perception by the localizer.
//! - [`experiment`]: the paper's protocol (Tables I, II; Fig. 7).
//! - [`appearance`]: descriptors against the object models, once per frame, as the particle
//!   filter's appearance tables (updates `class`, Eq. 5, and `glsor3d`, Eq. 6–7).

pub mod appearance;
pub mod experiment;
pub mod floor_plane;
pub mod frame_observations;
pub mod partial_view;
pub mod position_bias;
pub mod segmentation;
pub mod segmentation_eval;
pub mod segmentation_score;
pub mod simulate3d;
pub mod wall_removal;

pub use appearance::{class_models, frame_appearance};
pub use simulate3d::{DepthSimConfig, simulate_depth};
