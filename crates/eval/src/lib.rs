//! objloc's evaluation: how far an estimate is from the truth.
//!
//! - [`trajectory_error`]: per-step and final errors, RMSE, steps to converge (matched by time).
//! - [`figures`]: PNG figures: error per step (Fig. 7), particle snapshots (Fig. 6, 9).
//! - [`html_report`]: a self-contained HTML page of sections, tables and embedded figures.
//! - [`kidnap`]: the kidnapped-robot experiment (recovery and the failure flag).
//! - [`summary`]: mean / median over many runs, the form of GLSOR-3D's Tables I and II.

pub mod figures;
pub mod html_report;
pub mod kidnap;
pub mod summary;
pub mod trajectory_error;

pub use trajectory_error::{SuccessBounds, TrajectoryErrors, trajectory_errors};
