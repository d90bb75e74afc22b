//! `objloc experiment kidnap`: the kidnapped-robot experiment (recovery and the failure flag).

use objloc_eval::kidnap::{KidnapConfig, KidnapResult, run_kidnap};
use objloc_pf::FilterConfig;
use objloc_sim::World;
use std::path::PathBuf;

/// Options of `experiment kidnap`.
#[derive(clap::Args)]
pub struct KidnapArgs {
    /// 10 trials instead of 40 (well under a minute).
    #[arg(long)]
    pub quick: bool,
    /// Particles J (the filter's default, 2000, when omitted).
    #[arg(long, value_parser = super::particle_count())]
    pub particles: Option<usize>,
    /// World file (TOML); the embedded default world when omitted.
    #[arg(long)]
    pub world: Option<PathBuf>,
    /// Seed of everything.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print the result (every trial included) as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write runs.json (the result, each trial with the `objloc localize` command that replays
    /// it, run in this directory), each trial's dataset and the configuration here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs the experiment and prints its figures.
pub fn run(a: &KidnapArgs) -> anyhow::Result<()> {
    let world = match &a.world {
        Some(p) => World::load(p)?,
        None => World::default_world(),
    };
    let mut cfg = if a.quick {
        KidnapConfig::quick(a.seed)
    } else {
        KidnapConfig::full(a.seed)
    };
    if let Some(j) = a.particles {
        cfg.particles = j;
    }
    let mut filter = FilterConfig {
        update: objloc_pf::ObjectUpdateConfig {
            sigma_position: world.sensor.sigma_position,
            ..Default::default()
        },
        ..FilterConfig::default()
    };
    // The failure flag's negative evidence judges what should be in view by this world's sensor.
    filter.health.view.sensor = world.sensor.spec();
    let result = run_kidnap(
        &world,
        filter,
        &cfg,
        a.out.as_deref(),
        &super::progress::Bar::new(),
    )?;
    if let Some(dir) = &a.out {
        objloc_core::error::write_atomic(
            &dir.join("runs.json"),
            serde_json::to_string_pretty(&result)?.as_bytes(),
        )?;
    }
    if a.json {
        return super::print_json(&result);
    }
    print_table(&world.name, &result);
    Ok(())
}

fn print_table(world: &str, r: &KidnapResult) {
    let steps = |v: Option<f64>| v.map_or("-".to_string(), |s| format!("{s:.1}"));
    outln!(
        "kidnapped robot, world `{world}`, {} particles: {} trials, {} kidnapped (jump ≥ {} m)",
        r.config.particles,
        r.trials,
        r.kidnapped,
        r.config.min_jump_m
    );
    outln!(
        "success rate (re-converged within {} steps to {} m / {}°): {:.0} %",
        r.config.recovery_window,
        r.config.bounds.position_m,
        r.config.bounds.heading_deg,
        100.0 * r.success_rate
    );
    outln!(
        "median steps to recover {}, to first converge {}",
        steps(r.median_steps_to_recover),
        steps(r.median_steps_to_converge)
    );
    outln!(
        "failure flag: detection rate {:.0} % (median {} steps), false alarms {:.1} % of localized steps, missed {:.1} % of lost steps",
        100.0 * r.detection_rate,
        steps(r.median_steps_to_flag),
        100.0 * r.false_alarm_rate,
        100.0 * r.missed_alarm_rate
    );
}
