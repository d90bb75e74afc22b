//! `objloc demo`: simulate the embedded default world and localize in it, end to end.

use super::localize::{apply_sensor, replay, trajectory};
use objloc_eval::{SuccessBounds, trajectory_errors};
use objloc_localizer::{Localizer, LocalizerConfig, MapBundle, ObjectUpdate};
use objloc_pf::UpdateModel;
use objloc_sim::World;
use serde::Serialize;

/// Simulate the embedded default world and localize globally in it, printing the error per step.
///
/// Example: `objloc demo --seed 3 --json`
#[derive(clap::Args)]
pub struct Args {
    /// Seed of every random draw (simulation and filter).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Number of particles J (the configuration's, 2000, when omitted).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    pub particles: Option<u64>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct DemoResult {
    world: String,
    update: UpdateModel,
    particles: usize,
    seed: u64,
    steps: usize,
    final_position_error_m: f64,
    final_heading_error_deg: f64,
    rmse_position_m: f64,
    steps_to_converge: Option<usize>,
    per_step: Vec<DemoStep>,
}

#[derive(Serialize)]
struct DemoStep {
    step: usize,
    observations: usize,
    x: f64,
    y: f64,
    theta_deg: f64,
    position_error_m: f64,
    heading_error_deg: f64,
    weight_near: f64,
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let world = World::default_world();
    let ds = objloc_sim::simulate(&world, a.seed)?;
    // The objloc preset with the position-only update: the world has no object models.
    let mut cfg = LocalizerConfig::default();
    cfg.objects.update = ObjectUpdate::Position;
    apply_sensor(&mut cfg, &ds);
    if let Some(j) = a.particles {
        cfg.filter.particles = usize::try_from(j)?;
    }
    let particles = cfg.filter.particles;
    let mut localizer = Localizer::new(MapBundle::objects(ds.map.clone()), cfg, a.seed)?;
    let estimates = replay(&ds, None, None, &mut localizer, |_, _| Ok(()))?;
    let truth = ds.ground_truth.as_deref().unwrap_or_default();
    let errors = trajectory_errors(
        truth,
        &trajectory(&estimates),
        0.01,
        SuccessBounds::default(),
    )?;
    let per_step: Vec<DemoStep> = estimates
        .iter()
        .zip(&errors.per_step)
        .map(|(r, e)| DemoStep {
            step: r.step.step,
            observations: r.step.observations,
            x: r.pose.x,
            y: r.pose.y,
            theta_deg: r.pose.theta.to_degrees(),
            position_error_m: e.position_m,
            heading_error_deg: e.heading_deg,
            weight_near: r.step.estimate.weight_near,
        })
        .collect();
    let result = DemoResult {
        world: world.name.clone(),
        update: UpdateModel::Position,
        particles,
        seed: a.seed,
        steps: errors.steps,
        final_position_error_m: errors.final_position_error_m,
        final_heading_error_deg: errors.final_heading_error_deg,
        rmse_position_m: errors.rmse_position_m,
        steps_to_converge: errors.steps_to_converge,
        per_step,
    };
    if a.json {
        return super::print_json(&result);
    }
    println!(
        "objloc demo: world `{}`, {} particles, position-only update (GLSOR-3D Sec. III-A), seed {}",
        result.world, particles, a.seed
    );
    println!(
        "{:>4} {:>4} {:>8} {:>8} {:>8} {:>9} {:>9} {:>7}",
        "step", "obs", "x", "y", "θ°", "err m", "err °", "near"
    );
    for s in &result.per_step {
        println!(
            "{:>4} {:>4} {:>8.2} {:>8.2} {:>8.1} {:>9.3} {:>9.2} {:>7.2}",
            s.step,
            s.observations,
            s.x,
            s.y,
            s.theta_deg,
            s.position_error_m,
            s.heading_error_deg,
            s.weight_near
        );
    }
    println!(
        "final error: {:.3} m, {:.2}°; converged from step {}",
        result.final_position_error_m,
        result.final_heading_error_deg,
        result
            .steps_to_converge
            .map_or("never".to_string(), |s| s.to_string())
    );
    Ok(())
}
