//! The hybrid-map localizer of Park et al. 2009 ("Vision-based global localization for mobile
//! robots with hybrid maps of objects and spatial layouts"), read as `shared/DESIGN.md` says.
//!
//! - Map (Sec. 3): [`node`] (Eq. 1–2: horizontal depth map + object location map),
//!   [`topological_map`] (Eq. 3: arcs, adjacency matrix, Dijkstra), [`map_file`] (JSON),
//!   [`node_alignment`] (Sec. 3.2), [`map_builder`] ([`build_hybrid_map`]).
//! - Perception in simulation: [`stereo`] (σ_z ∝ z²), [`features`] (feature points and
//!   descriptors on object meshes), [`observation`] (visibility against rendered depth).
//! - Localization (Sec. 4): [`recognition`] + [`spectral`] (ratio test, spectral matching),
//!   [`candidate_nodes`] (Eq. 4–5), [`kabsch3d`] + [`coarse_pose`] (Eq. 6–16 with RANSAC),
//!   the fine pose by objloc-scanmatch's pooled SSM over all candidates (Eq. 17–28),
//!   [`localize()`](localize::localize).
//! - Experiments (Sec. 5): [`environments`] (home, office), [`experiment`] and
//!   [`experiment_trials`]
//!   ([`run_experiment`]), [`figures`] (Fig. 13, 16, 20 as PNG) on [`raster`].

pub mod candidate_nodes;
pub mod coarse_pose;
pub mod environments;
pub mod experiment;
pub mod experiment_trials;
pub mod features;
pub mod figures;
pub mod kabsch3d;
pub mod localize;
pub mod map_builder;
pub mod map_file;
pub mod node;
pub mod node_alignment;
pub mod observation;
pub mod raster;
pub mod recognition;
pub mod spectral;
pub mod stereo;
pub mod topological_map;

pub use environments::Environment;
pub use experiment::{
    ExperimentArtifacts, ExperimentConfig, ExperimentResult, run_experiment, run_experiment_with,
    write_figures,
};
pub use experiment_trials::TrialRecord;
pub use localize::{HybridResult, LocalizeConfig, LocalizeError, SsmPreset, localize};
pub use map_builder::{BuildConfig, build_hybrid_map};
pub use node::{ModelFeature, Node, ObjectModel};
pub use observation::{Observation, SensorConfig, observe};
pub use topological_map::{HybridMap, MapArc, Route};
