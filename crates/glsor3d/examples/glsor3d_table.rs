//! Tables I and II of the GLSOR-3D protocol with settings from the environment, for measuring
//! one change at a time without the CLI: `GLSOR_FULL` (five seeds per path), `GLSOR_BLUR`
//! (σ of the view blur, degrees), `GLSOR_POSITIONS` (`raw`, `appearance`, `belief`; default the converged-belief correction), `GLSOR_OUTLIER` (ε),
//! `GLSOR_NO_RECOVERY` (augmented MCL off), `GLSOR_TAU` (anchor radius, metres).
//!
//! `GLSOR_BLUR=10 cargo run --release -p objloc-glsor3d --example glsor3d_table`

use objloc_glsor3d::experiment::{ExperimentConfig, build_models, run_experiment};
use objloc_glsor3d::position_bias::PositionCorrection;

fn env(name: &str) -> Option<f64> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let mut cfg = if std::env::var_os("GLSOR_FULL").is_some() {
        ExperimentConfig::full()
    } else {
        ExperimentConfig::quick()
    };
    if let Some(b) = env("GLSOR_BLUR") {
        cfg.appearance.view_blur_deg = b;
    }
    if let Some(e) = env("GLSOR_OUTLIER") {
        cfg.appearance.outlier = e;
    }
    match std::env::var("GLSOR_POSITIONS").as_deref() {
        Ok("raw") => cfg.position_correction = PositionCorrection::None,
        Ok("appearance") => cfg.position_correction = PositionCorrection::Appearance,
        Ok("belief") => cfg.position_correction = PositionCorrection::Belief,
        _ => {}
    }
    if std::env::var_os("GLSOR_NO_RECOVERY").is_some() {
        cfg.recovery = false;
    }
    if let Some(t) = env("GLSOR_TAU") {
        cfg.tau = t;
    }
    let library = build_models(&cfg)?;
    let out = run_experiment(&library, &cfg)?;
    println!("{}", objloc_glsor3d::experiment::Row::HEADER);
    for r in &out.rows {
        println!("{r}");
    }
    Ok(())
}
