//! objloc's evaluation: how far an estimate is from the truth.
//!
//! - [`trajectory_error`]: per-step and final errors, RMSE, steps to converge (matched by time).
//! - [`figures`]: PNG figures: error per step (Fig. 7), particle snapshots (Fig. 6, 9).
//! - [`run_steps`], [`particle_file`]: a run's per-step record and particle snapshots.
//! - [`html_report`]: a self-contained HTML page of sections, tables and embedded figures.
//! - [`paper_comparison`]: the papers' printed numbers beside an experiment's, for its page.
//! - [`carmen_global`]: global localization on real CARMEN logs, tuning and held-out windows.
//! - [`kidnap`]: the kidnapped-robot experiment (recovery and the failure flag).
//! - [`summary`]: mean / median over many runs, the form of GLSOR-3D's Tables I and II.
//!
//! # Example
//!
//! ```
//! use objloc_core::Se2;
//! use objloc_core::tum::StampedPose;
//! use objloc_eval::{SuccessBounds, trajectory_errors};
//!
//! let at = |t: f64, x: f64| StampedPose { stamp: t, pose: Se2::new(x, 0.0, 0.0) };
//! let truth = vec![at(0.0, 0.0), at(1.0, 1.0), at(2.0, 2.0)];
//! let estimate = vec![at(0.0, 3.0), at(1.0, 1.1), at(2.0, 2.05)];
//! let e = trajectory_errors(&truth, &estimate, 0.01, SuccessBounds::default()).unwrap();
//! assert!((e.final_position_error_m - 0.05).abs() < 1e-9);
//! assert_eq!(e.steps_to_converge, Some(1)); // within 0.3 m and 10° from step 1 on
//! ```

pub mod carmen_global;
pub mod figures;
pub mod html_report;
pub mod kidnap;
pub mod paper_comparison;
pub mod particle_file;
pub mod run_steps;
pub mod summary;
pub mod trajectory_error;

pub use trajectory_error::{SuccessBounds, TrajectoryErrors, trajectory_errors};
