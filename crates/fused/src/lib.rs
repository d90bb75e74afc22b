//! Beyond both papers: one particle filter that uses the objects (GLSOR-3D) and the room's
//! layout (the horizontal depth scan, as the hybrid-map paper's fine pose does) together, and
//! says "two places are possible" when it cannot yet tell.
//!
//! - [`floor_plan`]: a few rooms cut from a ROS map_server floor plan, its free space and walls.
//! - [`fused_world`]: those rooms furnished with real meshes, and the robot's paths.
//! - [`fused_dataset`]: depth-camera object observations plus the horizontal scan per step.
//!   The experiment writes each as a dataset (`scans.json`, the rooms' `grid.yaml`) and
//!   localizes it as read back, so `objloc localize --dataset` reproduces every run.
//! - [`scan_refinement`]: the scan models of a floor plan and the scan-matching refinement of
//!   hypotheses (the fine stage of coarse-to-fine).
//! - [`localizer`]: the modes `objects`, `scan` and `fused` over one filter
//!   (`objloc_pf::ParticleFilter::step_with`), with multi-hypothesis output.
//! - [`experiment`]: `objloc experiment fused`, next to the papers' figures.
//!
//! The scan updates themselves (likelihood field, beam model) and the clustering live in
//! objloc-pf (`scan_likelihood_field`, `scan_beam_model`, `hypotheses`).
//!
//! # Example
//!
//! ```
//! use objloc_core::Se2;
//! use objloc_core::occupancy_grid::{Cell, OccupancyGrid};
//! use objloc_fused::scan_refinement::ScanMap;
//! use objloc_pf::scan_beams::BeamScan;
//! use objloc_pf::scan_distance_field::DistanceField;
//! use objloc_scanmatch::IcpConfig;
//!
//! // An L-shaped 8 × 6 m room at 5 cm: walls around it and a block cut from one corner.
//! let (w, h) = (160, 120);
//! let wall = |i: usize, j: usize| i < 2 || j < 2 || i >= w - 2 || j >= h - 2 || (i >= 100 && j >= 70);
//! let grid = OccupancyGrid {
//!     width: w,
//!     height: h,
//!     resolution: 0.05,
//!     origin: [0.0, 0.0, 0.0],
//!     cells: (0..w * h)
//!         .map(|k| if wall(k % w, k / w) { Cell::Occupied } else { Cell::Free })
//!         .collect(),
//! };
//! let map = ScanMap::new(&grid, Default::default(), Default::default()).unwrap();
//! // The 360-bin horizontal scan the robot takes at `truth`.
//! let truth = Se2::new(2.0, 2.0, 0.4);
//! let field = DistanceField::from_occupancy(&grid, 2.0).unwrap();
//! let ranges = (0..360)
//!     .map(|b| Some(field.cast_ray(truth.x, truth.y, truth.theta + f64::from(b).to_radians(), 10.0)))
//!     .collect();
//! let scan = BeamScan::full_circle(ranges);
//! // A hypothesis the objects proposed, 0.25 m and 6° off: the scan refines it.
//! let proposed = truth * Se2::new(0.2, -0.15, 6f64.to_radians());
//! let refined = map.match_scan(&scan, proposed, &IcpConfig::local()).unwrap();
//! assert!(refined.distance(&truth) < 0.05, "{refined:?}");
//! assert!(refined.heading_error(&truth).to_degrees() < 1.0);
//! assert!(map.score(&scan, refined) > map.score(&scan, proposed));
//! ```

pub mod experiment;
pub mod floor_plan;
pub mod fused_dataset;
pub mod fused_world;
pub mod localizer;
/// The scan's fine stage lives with the runtime localizer.
pub use objloc_localizer::scan_refinement;

pub use experiment::{ExperimentOutput, FusedExperimentConfig, Row, run_experiment};
pub use localizer::{LocalizedStep, Mode, localize_run, mode_config};
pub use objloc_localizer::config::{ScanGate, ScanModel};

/// Why a fused run could not be set up or completed.
#[derive(Debug, thiserror::Error)]
pub enum FusedError {
    /// A map, mesh or world file is malformed or missing.
    #[error("{0}")]
    Format(#[from] objloc_core::FormatError),
    /// The rooms do not fit the building map.
    #[error("{0}")]
    Crop(#[from] floor_plan::CropError),
    /// The distance field could not be built.
    #[error("{0}")]
    Field(#[from] objloc_pf::scan_distance_field::FieldError),
    /// A scan model's settings are invalid.
    #[error("{0}")]
    ScanModel(#[from] objloc_pf::scan_likelihood_field::ScanModelError),
    /// A path runs through a wall.
    #[error("path {path} passes through or within 0.25 m of a wall at ({:.2}, {:.2})", at[0], at[1])]
    PathBlocked {
        /// Path index.
        path: usize,
        /// The first blocked point.
        at: [f64; 2],
    },
    /// The 3D scene could not be built.
    #[error("{0}")]
    Scene(#[from] objloc_sim::scene3d::SceneError),
    /// The object models could not be built.
    #[error("{0}")]
    Recognition(#[from] objloc_recognition::RecognitionError),
    /// The appearance tables could not be computed.
    #[error("{0}")]
    Appearance(#[from] objloc_glsor3d::appearance::AppearanceError),
    /// The filter could not start.
    #[error("{0}")]
    Init(#[from] objloc_pf::global_initialization::InitError),
    /// The localizer refused its map or an input.
    #[error("{0}")]
    Localizer(#[from] objloc_localizer::LocalizerError),
    /// A run's replay stopped.
    #[error("{0}")]
    Replay(#[from] objloc_localizer::replay::ReplayError),
    /// Errors could not be measured.
    #[error("{0}")]
    Eval(#[from] objloc_eval::trajectory_error::EvalError),
    /// The real data is not there.
    #[error("real data missing: {0}")]
    MissingData(String),
}
