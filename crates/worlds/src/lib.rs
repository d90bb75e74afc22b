//! objloc's worlds beyond the hand-written ones, as ordinary world files (`objloc_sim::World`):
//!
//! - [`house`]: generated houses: rooms joined by doors, furniture from a mesh folder placed as
//!   people furnish rooms, and a collision-free tour of the rooms through the doors
//!   (`objloc world generate`).
//! - [`gazebo`]: the real Gazebo building worlds of `../shared/data/worlds` (bookstore,
//!   warehouse, hospital) as world files, the laser map's furniture cells recognized as the
//!   map's objects (`objloc world import-gazebo`).
//! - [`experiment`]: `objloc experiment worlds`, localization in those worlds with each kind of
//!   evidence.
//! - [`footprint`]: an object's footprint and its back, from its mesh.
//! - [`plan`]: occupancy rasters, inflation, A* and line-of-sight shortening for the paths.
//!
//! Every random draw comes from `objloc_core::rng::stream(seed, [WORLD_GEN, …])`, so the same
//! seed writes the same file, bit for bit.

pub mod experiment;
pub mod footprint;
pub mod gazebo;
pub mod house;
pub mod plan;

/// Why a world could not be made.
#[derive(Debug, thiserror::Error)]
pub enum WorldsError {
    /// A mesh, map or CSV file is missing or malformed.
    #[error("{0}")]
    Format(#[from] objloc_core::FormatError),
    /// The world's scene could not be built for the path check.
    #[error("{0}")]
    Scene(#[from] objloc_sim::scene3d::SceneError),
    /// The mesh folder holds no furniture the generator recognizes.
    #[error("{0}")]
    NoFurniture(String),
    /// No collision-free path could be planned.
    #[error("{0}")]
    NoPath(String),
    /// The world could not be written.
    #[error("{0}")]
    Write(String),
}

/// Rounds to 0.1 mm, so that the world files are readable and the checks see what is written.
#[must_use]
pub fn round4(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}
