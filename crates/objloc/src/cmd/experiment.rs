//! `objloc experiment`: the papers' experiments, end to end, with tables, JSON and figures.

use objloc_eval::figures::{MapView, Series, belief_panel, error_per_step};
use objloc_glsor3d::experiment::{
    ExperimentOutput, Glsor3dExperimentConfig, build_models, run_experiment,
};
use std::path::{Path, PathBuf};

/// Run one of the papers' experiments (figures and JSON go to --out; see `objloc report`).
///
/// Example: `objloc experiment kidnap --quick --json`
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub which: Which,
}

/// The experiments.
#[derive(clap::Subcommand)]
pub enum Which {
    /// GLSOR-3D's Tables I and II and Fig. 7: single objects, pairs and all five objects, each
    /// localized from a uniform start with the position, class and glsor3d updates.
    ///
    /// Example: `objloc experiment glsor3d --quick --json --out results/glsor3d`
    Glsor3d(Glsor3dArgs),
    /// The hybrid-map paper's Sec. 5: global localization at random test positions of the
    /// home-like or office-like environment, static or dynamic (people, removed objects).
    ///
    /// Example: `objloc experiment hybrid --env home --quick --json`
    Hybrid(HybridArgs),
    /// Objects only, scan only and both in one filter (coarse to fine, multi-hypothesis), in
    /// rooms of the real Willow Garage floor plan furnished with real meshes.
    ///
    /// Example: `objloc experiment fused --quick --json`
    Fused(super::experiment_fused::Args),
    /// Kidnapped robot: converge, teleport the robot (odometry does not see it), and measure the
    /// re-convergence and the failure flag.
    ///
    /// Example: `objloc experiment kidnap --quick --json`
    Kidnap(super::experiment_kidnap::KidnapArgs),
    /// Global localization on the real CARMEN logs (intel, freiburg-079): windows of scans from
    /// a uniform start over the log's own map, the `scan` preset, tuning and held-out windows.
    ///
    /// Example: `objloc experiment carmen-global --log ../shared/data/laser/intel-corrected.log.gz --quick --windows 2 --window-scans 10 --particles 200 --model likelihood-field`
    CarmenGlobal(super::experiment_carmen::Args),
    /// Worlds nobody tuned for: generated houses and the real Gazebo buildings, each localized
    /// globally with position, glsor3d, scan (the depth frame's) and fused evidence.
    ///
    /// Example: `objloc experiment worlds --quick --modes scan --real-worlds none --meshes ../shared/data/meshes --out results/worlds`
    Worlds(super::experiment_worlds::Args),
}

/// Options of `experiment hybrid`.
#[derive(clap::Args)]
pub struct HybridArgs {
    /// home (10 × 5 m, 5 nodes, 14 objects, 150 positions) or office (17 × 7 m, 22 nodes,
    /// 45 objects, 220 positions).
    #[arg(long, default_value = "home")]
    pub env: String,
    /// People walking and a quarter of the objects removed at test time.
    #[arg(long)]
    pub dynamic: bool,
    /// 30 test positions instead of the paper's count.
    #[arg(long)]
    pub quick: bool,
    /// This many test positions (instead of the paper's count or --quick's 30).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub positions: Option<u32>,
    /// The fine pose's SSM: tuned (default), paper or fast.
    #[arg(long, default_value = "tuned", value_parser = super::hybrid::parse_preset)]
    pub ssm: objloc_hybrid::SsmPreset,
    /// Seed of everything.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Directory for the figures (Fig. 13, 16, 20), `hybrid.json` (the summary and every
    /// trial), the map built (`map.json`), each test position's observation
    /// (`observations/position-NNN.json`) and `runs.json` (each position with the `objloc
    /// hybrid localize` command that replays it bit for bit, run in this directory), in a
    /// subdirectory `ENV-static` or `ENV-dynamic`; `objloc report --experiment DIR` sets them
    /// beside the paper's.
    #[arg(long, default_value = "results/hybrid")]
    pub out: PathBuf,
}

/// Options of `experiment glsor3d`.
#[derive(clap::Args)]
pub struct Glsor3dArgs {
    /// One seed per path instead of five (under two minutes).
    #[arg(long)]
    pub quick: bool,
    /// The seeds, `A..B` inclusive (e.g. `6..10`, seeds no parameter was chosen on); the
    /// protocol's 1..5 (`--quick`: 1) when omitted.
    #[arg(long, value_parser = parse_seed_range)]
    pub seeds: Option<SeedRange>,
    /// The object sets to run, comma-separated: single, pairs, all.
    #[arg(long, value_delimiter = ',', value_parser = parse_object_set)]
    pub sets: Option<Vec<objloc_glsor3d::experiment::ObjectSet>>,
    /// Particles J (the objloc preset's, 2000, when omitted).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    pub particles: Option<u64>,
    /// ε: mix each appearance likelihood with its mean, (1 − ε)·p + ε·mean (0 = Eq. 7 as is);
    /// default the protocol's 0.3.
    #[arg(long, value_parser = super::localize::parse_probability)]
    pub appearance_outlier: Option<f64>,
    /// σ (degrees) of the blur of p(d | c, v) over the view angle (0 = Eq. 7 as is).
    #[arg(long, default_value_t = 0.0)]
    pub view_blur_deg: f64,
    /// β: blend Eq. 7 with the class level, (1 − β)·p(d | c, v) + β·p(d | c), so a
    /// misrecognised view cannot lock a wrong mode (0 = Eq. 7 as is); default the protocol's 0.3.
    #[arg(long, value_parser = super::localize::parse_probability)]
    pub class_blend: Option<f64>,
    /// Use T̃ as the partial views give it, without removing its calibrated bias
    /// (the same as `--position-correction none`).
    #[arg(long)]
    pub raw_positions: bool,
    /// How the visible-surface bias of T̃ is handled: `model` (each particle expects the
    /// object's calibrated offset for its own view angle), `converged-belief`, `belief`,
    /// `appearance` (T̃ moved before the update) or `none`.
    #[arg(long, default_value = "model")]
    pub position_correction: objloc_glsor3d::position_bias::PositionCorrection,
    /// With `--position-correction model`: the weight of Eq. 4's precise component for
    /// described views (0 = Eq. 4's single σ_T); default the protocol's.
    #[arg(long)]
    pub precise_weight: Option<f64>,
    /// σ_p (metres) of that component; default the protocol's 0.03 (twice the calibration
    /// rings' residual: in situ, views are partly occluded).
    #[arg(long)]
    pub precise_sigma: Option<f64>,
    /// Print the table rows as JSON.
    #[arg(long)]
    pub json: bool,
    /// Directory for the figures and the full JSON (every run).
    #[arg(long, default_value = "results/glsor3d")]
    pub out: PathBuf,
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    match &a.which {
        Which::Glsor3d(g) => glsor3d(g),
        Which::Hybrid(h) => hybrid(h),
        Which::Fused(f) => super::experiment_fused::run(f),
        Which::Kidnap(k) => super::experiment_kidnap::run(k),
        Which::CarmenGlobal(c) => super::experiment_carmen::run(c),
        Which::Worlds(w) => super::experiment_worlds::run(w),
    }
}

/// Seeds `A..B`, inclusive.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SeedRange(pub Vec<u64>);

/// Parses `A..B` (inclusive) or a single seed.
pub fn parse_seed_range(s: &str) -> Result<SeedRange, String> {
    let bad = || format!("`{s}` is not a seed range `A..B` (inclusive, A ≤ B) or a seed");
    match s.split_once("..") {
        Some((a, b)) => {
            let (a, b): (u64, u64) = (a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?);
            if a > b || b - a >= 10_000 {
                return Err(bad());
            }
            Ok(SeedRange((a..=b).collect()))
        }
        None => s.parse().map(|v| SeedRange(vec![v])).map_err(|_| bad()),
    }
}

/// Parses an object set name.
pub fn parse_object_set(s: &str) -> Result<objloc_glsor3d::experiment::ObjectSet, String> {
    use objloc_glsor3d::experiment::ObjectSet;
    match s {
        "single" => Ok(ObjectSet::Single),
        "pairs" => Ok(ObjectSet::Pairs),
        "all" => Ok(ObjectSet::All),
        _ => Err(format!(
            "unknown object set `{s}`, expected single, pairs or all"
        )),
    }
}

fn glsor3d(a: &Glsor3dArgs) -> anyhow::Result<()> {
    let mut cfg = if a.quick {
        Glsor3dExperimentConfig::quick()
    } else {
        Glsor3dExperimentConfig::full()
    };
    if let Some(j) = a.particles {
        cfg.particles = usize::try_from(j)?;
    }
    if let Some(seeds) = &a.seeds {
        cfg.seeds.clone_from(&seeds.0);
    }
    if let Some(sets) = &a.sets {
        cfg.sets.clone_from(sets);
    }
    // Every run reproducible by `objloc localize`: models, datasets, configurations under --out.
    cfg.artifacts = Some(a.out.clone());
    cfg.appearance.outlier = a.appearance_outlier.unwrap_or(cfg.appearance.outlier);
    cfg.appearance.view_blur_deg = a.view_blur_deg;
    cfg.appearance.class_blend = a.class_blend.unwrap_or(cfg.appearance.class_blend);
    cfg.position_correction = a.position_correction;
    if let Some(w) = a.precise_weight {
        cfg.precise_weight = (w > 0.0).then_some(w);
    }
    cfg.precise_sigma = a.precise_sigma.or(cfg.precise_sigma);
    if a.raw_positions {
        cfg.position_correction = objloc_glsor3d::position_bias::PositionCorrection::None;
    }
    let library = build_models(&cfg)?;
    let out = run_experiment(&library, &cfg, &super::progress::Bar::new())
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    std::fs::create_dir_all(&a.out)?;
    write_figures(&out, &a.out)?;
    objloc_core::error::write_atomic(
        &a.out.join("runs.json"),
        serde_json::to_string_pretty(&out)?.as_bytes(),
    )?;
    if a.json {
        return super::print_json(&out.rows);
    }
    outln!(
        "GLSOR-3D experiment ({} particles, {} seed(s) per path); figures in {}",
        cfg.particles,
        cfg.seeds.len(),
        a.out.display()
    );
    outln!("{}", objloc_glsor3d::experiment::Row::HEADER);
    for r in &out.rows {
        outln!("{r}");
    }
    Ok(())
}

fn hybrid(a: &HybridArgs) -> anyhow::Result<()> {
    let env = match a.env.as_str() {
        "home" => objloc_hybrid_sim::Environment::Home,
        "office" => objloc_hybrid_sim::Environment::Office,
        other => anyhow::bail!("--env is `{other}`, expected home or office"),
    };
    let mut cfg = objloc_hybrid_sim::HybridExperimentConfig::new(env, a.dynamic, a.quick, a.seed);
    cfg.ssm = a.ssm;
    if let Some(n) = a.positions {
        cfg.positions = n as usize;
    }
    let (result, artifacts) =
        objloc_hybrid_sim::experiment::run_experiment(&cfg, &super::progress::Bar::new())?;
    let dir = a.out.join(format!(
        "{}-{}",
        a.env,
        if a.dynamic { "dynamic" } else { "static" }
    ));
    let figures = objloc_eval::figures::hybrid_figures(&result, &artifacts, &dir)?;
    write_hybrid_runs(&dir, &result, &artifacts, a.ssm)?;
    // The summary and every trial, which `objloc report --experiment` sets against the paper.
    objloc_core::error::write_atomic(
        &dir.join("hybrid.json"),
        serde_json::to_string_pretty(&result)?.as_bytes(),
    )?;
    if a.json {
        return super::print_json(&result);
    }
    outln!(
        "hybrid maps, {} environment ({}), {} test positions, SSM {:?}",
        a.env,
        if a.dynamic { "dynamic" } else { "static" },
        result.trials,
        a.ssm
    );
    outln!(
        "mean   |Δx| {:6.1} mm  |Δy| {:6.1} mm  |Δθ| {:5.2}°",
        result.mean_abs_x_mm,
        result.mean_abs_y_mm,
        result.mean_abs_theta_deg
    );
    outln!(
        "median |Δx| {:6.1} mm  |Δy| {:6.1} mm  |Δθ| {:5.2}°",
        result.median_abs_x_mm,
        result.median_abs_y_mm,
        result.median_abs_theta_deg
    );
    outln!(
        "success {:.1} %; figures: {}",
        100.0 * result.success_rate,
        figures
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// One hybrid test position as `runs.json` records it.
#[derive(serde::Serialize)]
struct HybridRun<'a> {
    position: usize,
    truth: objloc_core::Se2,
    /// `None` when localization failed.
    estimate: Option<objloc_core::Se2>,
    node: Option<usize>,
    /// Error in the chosen node's frame: x, y (mm), θ (degrees).
    error: [f64; 3],
    observation: String,
    command: &'a str,
}

/// The map, every test position's observation, and `runs.json` with the command that replays
/// each position through `objloc hybrid localize`.
fn write_hybrid_runs(
    dir: &Path,
    result: &objloc_hybrid_sim::ExperimentResult,
    art: &objloc_hybrid_sim::ExperimentArtifacts,
    ssm: objloc_hybrid::SsmPreset,
) -> anyhow::Result<()> {
    art.map.save(&dir.join("map.json"))?;
    let obs_dir = dir.join("observations");
    std::fs::create_dir_all(&obs_dir).map_err(|e| anyhow::anyhow!("{}: {e}", obs_dir.display()))?;
    let ssm = serde_json::to_value(ssm)?;
    let ssm = ssm.as_str().unwrap_or("tuned");
    let commands: Vec<(String, String)> = art
        .inputs
        .iter()
        .enumerate()
        .map(|(t, input)| {
            let file = format!("observations/position-{t:03}.json");
            input.observation.save(&dir.join(&file))?;
            let command = format!(
                "objloc hybrid localize --map map.json --observation {file} --seed {} --ssm {ssm} --min-inlier-share {}",
                input.seed, result.config.min_inlier_share
            );
            Ok((file, command))
        })
        .collect::<anyhow::Result<_>>()?;
    let runs: Vec<HybridRun> = result
        .per_trial
        .iter()
        .zip(&commands)
        .enumerate()
        .map(|(t, (r, (file, command)))| HybridRun {
            position: t,
            truth: r.truth,
            estimate: r.estimate,
            node: r.node,
            error: r.error,
            observation: file.clone(),
            command,
        })
        .collect();
    let json = serde_json::json!({ "version": 1, "runs": runs });
    objloc_core::error::write_atomic(
        &dir.join("runs.json"),
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;
    Ok(())
}

/// Fig. 7 (mean error per step of each update over all runs) and the particle snapshots.
fn write_figures(out: &ExperimentOutput, dir: &Path) -> anyhow::Result<()> {
    let mut position = Vec::new();
    let mut heading = Vec::new();
    for update in ["position", "class", "glsor3d"] {
        let runs: Vec<_> = out
            .runs
            .iter()
            .filter(|r| format!("{:?}", r.update).to_lowercase() == update)
            .collect();
        if runs.is_empty() {
            continue;
        }
        // Paths differ in length: average only over the steps every run has.
        let steps = runs
            .iter()
            .map(|r| r.per_step_position_m.len())
            .min()
            .unwrap_or(0);
        let mean = |f: &dyn Fn(&objloc_glsor3d::experiment::Run) -> &Vec<f64>| -> Vec<f64> {
            (0..steps)
                .map(|t| {
                    let v: Vec<f64> = runs.iter().filter_map(|r| f(r).get(t).copied()).collect();
                    v.iter().sum::<f64>() / v.len().max(1) as f64
                })
                .collect()
        };
        position.push(Series {
            name: update.into(),
            values: mean(&|r| &r.per_step_position_m),
        });
        heading.push(Series {
            name: update.into(),
            values: mean(&|r| &r.per_step_heading_deg),
        });
    }
    error_per_step(
        &dir.join("fig7_error_per_step.png"),
        "mean error per step over all runs (GLSOR-3D Fig. 7)",
        &position,
        &heading,
    )?;
    for s in &out.snapshots {
        let name =
            format!("particles_{}_{:?}_step{}.png", s.layout, s.update, s.step).to_lowercase();
        let title = format!("{} map, {:?} update, step {}", s.layout, s.update, s.step);
        // The experiment keeps positions only: every particle is drawn with the same weight.
        let particles = objloc_pf::Particles {
            x: s.particles.iter().map(|p| p[0]).collect(),
            y: s.particles.iter().map(|p| p[1]).collect(),
            theta: vec![0.0; s.particles.len()],
            weight: vec![1.0; s.particles.len()],
        };
        belief_panel(
            &dir.join(name),
            &title,
            &MapView::new(&s.map),
            &particles,
            &[],
            Some(s.truth),
            Some(s.estimate),
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{SeedRange, parse_seed_range};

    #[test]
    fn seed_ranges_are_inclusive_and_bad_ones_refused() {
        assert_eq!(
            parse_seed_range("6..10").unwrap(),
            SeedRange(vec![6, 7, 8, 9, 10])
        );
        assert_eq!(parse_seed_range("3").unwrap(), SeedRange(vec![3]));
        for bad in ["10..6", "a..b", "1..", "", "0..100000"] {
            assert!(parse_seed_range(bad).is_err(), "{bad}");
        }
    }
}
