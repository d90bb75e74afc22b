//! `objloc eval`: errors of an estimated trajectory against ground truth.

use objloc_core::tum::read_tum;
use objloc_eval::{SuccessBounds, trajectory_errors};
use std::path::PathBuf;

/// Compare an estimated trajectory with ground truth (both TUM files, matched by time stamp).
///
/// Example: `objloc eval --gt crates/objloc/tests/data/tiny-dataset/groundtruth.tum --est est.tum --json`
/// (`est.tum`: `objloc localize`'s example)
#[derive(clap::Args)]
pub struct Args {
    /// Ground-truth trajectory (TUM).
    #[arg(long)]
    pub gt: PathBuf,
    /// Estimated trajectory (TUM).
    #[arg(long)]
    pub est: PathBuf,
    /// Largest time difference (seconds) for two poses to be matched.
    #[arg(long, default_value_t = 0.01)]
    pub max_dt: f64,
    /// Print the full result, per-step errors included, as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let e = trajectory_errors(
        &read_tum(&a.gt)?,
        &read_tum(&a.est)?,
        a.max_dt,
        SuccessBounds::default(),
    )?;
    if a.json {
        return super::print_json(&e);
    }
    outln!("matched steps          {}", e.steps);
    outln!("final position error   {:.3} m", e.final_position_error_m);
    outln!("final heading error    {:.2}°", e.final_heading_error_deg);
    outln!("RMSE position          {:.3} m", e.rmse_position_m);
    outln!("RMSE heading           {:.2}°", e.rmse_heading_deg);
    match e.steps_to_converge {
        Some(s) => outln!("converged from step    {s} (within 0.3 m and 10° from then on)"),
        None => outln!("converged from step    never (not within 0.3 m and 10° at the end)"),
    }
    Ok(())
}
