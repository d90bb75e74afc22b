//! Tables I and II of the GLSOR-3D protocol with settings from the environment, for measuring
//! one change at a time without the CLI: `GLSOR_FULL` (five seeds per path), `GLSOR_BLUR`
//! (σ of the view blur, degrees), `GLSOR_POSITIONS` (`raw`, `appearance`, `belief`, `converged`; default the
//! measurement-model offsets), `GLSOR_UPDATES` (comma-separated update models, e.g. `glsor3d`), `GLSOR_OUTLIER` (ε), `GLSOR_PRECISE`
//! (weight of Eq. 4's precise component; 0 for σ_T alone), `GLSOR_SIGMA_P` (its σ, metres), `GLSOR_SEEDS` (a range `a-b` of seeds),
//! `GLSOR_BANDS` (camera ranges of the model bands), `GLSOR_CLASS_BLEND` (β of the view-robust
//! likelihood, `view_robust::blend_class_level`; 0 for Eq. 7 as it is), `GLSOR_SETS`
//! (comma-separated object sets: `single`, `pairs`, `all`),
//! `GLSOR_NO_RECOVERY` (augmented MCL off), `GLSOR_TAU` (anchor radius, metres).
//!
//! `GLSOR_BLUR=10 cargo run --release -p objloc-glsor3d --example glsor3d_table`

use objloc_glsor3d::experiment::{Glsor3dExperimentConfig, build_models, run_experiment};
use objloc_glsor3d::position_bias::PositionCorrection;

fn env(name: &str) -> Option<f64> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let mut cfg = if std::env::var_os("GLSOR_FULL").is_some() {
        Glsor3dExperimentConfig::full()
    } else {
        Glsor3dExperimentConfig::quick()
    };
    if let Some(b) = env("GLSOR_BLUR") {
        cfg.appearance.view_blur_deg = b;
    }
    if let Some(w) = env("GLSOR_PRECISE") {
        cfg.precise_weight = (w > 0.0).then_some(w);
    }
    if let Some(sigma) = env("GLSOR_SIGMA_P") {
        cfg.precise_sigma = Some(sigma);
    }
    if let Ok(b) = std::env::var("GLSOR_BANDS") {
        // Comma-separated camera ranges of the model bands, e.g. `1.0,1.6,2.1,2.7`.
        cfg.band_ranges_m = b.split(',').map(str::parse).collect::<Result<_, _>>()?;
    }
    if let Ok(r) = std::env::var("GLSOR_SEEDS") {
        // `a-b`: held-out seeds, e.g. `6-10`.
        let (a, b) = r.split_once('-').ok_or("GLSOR_SEEDS is a range a-b")?;
        cfg.seeds = (a.parse()?..=b.parse()?).collect();
    }
    if let Some(b) = env("GLSOR_CLASS_BLEND") {
        cfg.appearance.class_blend = b;
    }
    if let Ok(s) = std::env::var("GLSOR_SETS") {
        cfg.sets = s
            .split(',')
            .map(|x| match x {
                "single" => Ok(objloc_glsor3d::experiment::ObjectSet::Single),
                "pairs" => Ok(objloc_glsor3d::experiment::ObjectSet::Pairs),
                "all" => Ok(objloc_glsor3d::experiment::ObjectSet::All),
                _ => Err(format!("GLSOR_SETS: unknown set `{x}`")),
            })
            .collect::<Result<_, _>>()?;
    }
    if let Some(e) = env("GLSOR_OUTLIER") {
        cfg.appearance.outlier = e;
    }
    match std::env::var("GLSOR_POSITIONS").as_deref() {
        Ok("raw") => cfg.position_correction = PositionCorrection::None,
        Ok("appearance") => cfg.position_correction = PositionCorrection::Appearance,
        Ok("belief") => cfg.position_correction = PositionCorrection::Belief,
        Ok("converged") => cfg.position_correction = PositionCorrection::ConvergedBelief,
        _ => {}
    }
    if let Ok(u) = std::env::var("GLSOR_UPDATES") {
        cfg.updates = u.split(',').map(str::parse).collect::<Result<_, _>>()?;
    }
    if std::env::var_os("GLSOR_NO_RECOVERY").is_some() {
        cfg.recovery = false;
    }
    if let Some(t) = env("GLSOR_TAU") {
        cfg.tau = t;
    }
    let library = build_models(&cfg)?;
    if cfg.precise_weight.is_some() {
        let b = objloc_glsor3d::experiment::calibrate_position_bias(&cfg.sensor)?;
        eprintln!("calibrated σ_p: {:.3} m", b.residual_rms);
    }
    let out = run_experiment(&library, &cfg, &objloc_core::progress::Silent)?;
    println!("{}", objloc_glsor3d::experiment::Row::HEADER);
    for r in &out.rows {
        println!("{r}");
    }
    // The failed runs (final error over 0.3 m or 10°), with their error per step.
    for r in out
        .runs
        .iter()
        .filter(|r| r.position_m > 0.3 || r.heading_deg > 10.0)
    {
        let steps: Vec<String> = r
            .per_step_position_m
            .iter()
            .map(|e| format!("{e:.2}"))
            .collect();
        println!(
            "failed: {} path {} seed {} {:?}: {:.2} m {:.0}° | {}",
            r.layout,
            r.path,
            r.seed,
            r.update,
            r.position_m,
            r.heading_deg,
            steps.join(" ")
        );
    }
    Ok(())
}
