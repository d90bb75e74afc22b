//! Localize globally in a dataset with the particle filter, as `objloc localize` does, and
//! print how far the estimate ends from the ground truth.
//!
//! `cargo run --release -p objloc --example localize_dataset -- [DATASET_DIR]`
//!
//! Without an argument the embedded default world is simulated first. A dataset directory is
//! what `objloc simulate --out DIR` writes (dataset.json, map.json, odometry.tum,
//! observations.json, groundtruth.tum).

use objloc_core::dataset::Dataset;
use objloc_core::tum::StampedPose;
use objloc_eval::{SuccessBounds, trajectory_errors};
use objloc_pf::{Appearance, FilterConfig, run_dataset};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dataset = match std::env::args().nth(1) {
        Some(dir) => Dataset::load(dir.as_ref())?,
        None => objloc_sim::simulate(&objloc_sim::World::default_world(), 1)?,
    };
    // J = 2000 particles from a uniform start over the map's free space; the position-only
    // update (GLSOR-3D Sec. III-A) needs no object models.
    let cfg = FilterConfig {
        particles: 2000,
        ..FilterConfig::default()
    };
    let reports = run_dataset(
        &dataset,
        cfg,
        7,
        |_| Appearance::None,
        |t, _, r| {
            if t % 20 == 0 {
                let p = r.estimate.pose;
                println!(
                    "step {t:>3}: estimate ({:.2}, {:.2}, {:.1}°)",
                    p.x,
                    p.y,
                    p.theta.to_degrees()
                );
            }
        },
    )?;
    let estimate: Vec<StampedPose> = reports
        .iter()
        .zip(&dataset.frames)
        .map(|(r, f)| StampedPose {
            stamp: f.stamp,
            pose: r.estimate.pose,
        })
        .collect();
    let Some(truth) = &dataset.ground_truth else {
        println!("no ground truth in the dataset");
        return Ok(());
    };
    let e = trajectory_errors(truth, &estimate, 0.01, SuccessBounds::default())?;
    println!(
        "final error {:.3} m, {:.2}°; converged from step {:?}",
        e.final_position_error_m, e.final_heading_error_deg, e.steps_to_converge
    );
    Ok(())
}
