//! The fused experiment: global localization in rooms of a real building, furnished with real
//! meshes, by objects only, scan only and both; each row next to the papers' figures.
//!
//! Protocol: the Willow Garage rooms of [`crate::fused_world::willow_rooms`], its paths, a few
//! seeds per path (one dataset per path and seed, shared by the three modes), J particles from
//! a uniform start. Errors at the last step; success = within 0.3 m and 10° (as the GLSOR-3D
//! experiment); steps to converge = the first step from which the error stays within those.
//!
//! Under the work directory (`--out`) the experiment writes what reproduces every run with
//! `objloc localize`: the object models (`models/`), each (path, seed) as a dataset with its
//! scans and the rooms' grid (`datasets/path{k}-seed{s}/`), and each run's configuration
//! (`configs/…toml`); each run localizes its dataset as written and read back, and `runs.json`
//! records the command that gives the same final pose, bit for bit.

use crate::FusedError;
use crate::fused_dataset::{RunSimConfig, simulate_run};
use crate::fused_world::{FusedWorld, build_world, path_prefix, willow_rooms};
use crate::localizer::{Mode, localize_run, mode_config};
use objloc_core::Se2;
use objloc_core::dataset::Dataset;
use objloc_core::tum::StampedPose;
use objloc_eval::summary::stats;
use objloc_eval::{SuccessBounds, trajectory_errors};
use objloc_localizer::{LocalizerConfig, Preset};
use objloc_recognition::{ModelBuildConfig, ObjectSource, build_library};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Settings of the experiment.
#[derive(Debug, Clone)]
pub struct FusedExperimentConfig {
    /// `../shared/data` (maps/ and meshes/ inside).
    pub data_dir: PathBuf,
    /// Where the rooms' map_server files are written.
    pub work_dir: PathBuf,
    /// Seeds per path (dataset noise and filter draws).
    pub seeds: Vec<u64>,
    /// Paths of the world to drive (indices).
    pub paths: Vec<usize>,
    /// Seed of the furniture placement.
    pub world_seed: u64,
    /// The localizer (particles, scan model, gate, refinement): the `fused` preset, whose
    /// evidence each mode replaces.
    pub localizer: LocalizerConfig,
    /// The simulation.
    pub sim: RunSimConfig,
    /// Drive only the first steps of each path (tests); `None` drives all of it.
    pub max_steps: Option<usize>,
    /// Angular step of the object models' stored views (degrees).
    pub model_step_deg: f64,
}

impl FusedExperimentConfig {
    /// Three paths × three seeds, 2000 particles.
    #[must_use]
    pub fn full(data_dir: &Path, work_dir: &Path, seed: u64) -> Self {
        FusedExperimentConfig {
            data_dir: data_dir.to_path_buf(),
            work_dir: work_dir.to_path_buf(),
            seeds: (seed..seed + 3).collect(),
            paths: vec![0, 1, 2],
            world_seed: 1,
            localizer: LocalizerConfig::preset(Preset::Fused),
            sim: RunSimConfig::default(),
            max_steps: None,
            model_step_deg: 5.0,
        }
    }

    /// Two paths, one seed.
    #[must_use]
    pub fn quick(data_dir: &Path, work_dir: &Path, seed: u64) -> Self {
        FusedExperimentConfig {
            seeds: vec![seed],
            paths: vec![0, 1],
            ..FusedExperimentConfig::full(data_dir, work_dir, seed)
        }
    }
}

/// One localization run.
#[derive(Debug, Clone, Serialize)]
pub struct Run {
    /// Path index.
    pub path: usize,
    /// Seed.
    pub seed: u64,
    /// Mode.
    pub mode: Mode,
    /// Final position error (metres).
    pub final_position_m: f64,
    /// Final heading error (degrees).
    pub final_heading_deg: f64,
    /// First step from which the error stays within 0.3 m and 10°.
    pub steps_to_converge: Option<usize>,
    /// Steps in the run.
    pub steps: usize,
    /// Hypotheses reported at the last step.
    pub final_hypotheses: usize,
    /// The estimate at the last step.
    pub final_pose: Se2,
    /// The `objloc localize` command that reproduces this run bit for bit, run in the work
    /// directory (paths relative to it).
    pub command: String,
}

/// One row of the table.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Mode.
    pub mode: Mode,
    /// Runs.
    pub runs: usize,
    /// Share ending within 0.3 m and 10°.
    pub success_rate: f64,
    /// Median steps to converge over the runs that converged.
    pub median_steps_to_converge: Option<f64>,
    /// Median final position error (metres).
    pub median_final_position_m: f64,
    /// Median final heading error (degrees).
    pub median_final_heading_deg: f64,
    /// Mean final position error (metres).
    pub mean_final_position_m: f64,
    /// Mean final heading error (degrees).
    pub mean_final_heading_deg: f64,
}

/// A published figure to read the rows against.
#[derive(Debug, Clone, Serialize)]
pub struct PaperFigure {
    /// Where it is from.
    pub source: &'static str,
    /// Mean position error (metres), or per axis `[x, y]`.
    pub position_m: Vec<f64>,
    /// Mean heading error (degrees).
    pub heading_deg: f64,
}

/// The papers' figures the issue compares against.
#[must_use]
pub fn paper_figures() -> Vec<PaperFigure> {
    vec![
        PaperFigure {
            source: "GLSOR-3D, all objects, glsor3d update (Table I): mean 0.185 m, 5.01°",
            position_m: vec![0.185],
            heading_deg: 5.01,
        },
        PaperFigure {
            source: "hybrid maps, home (Fig. 20): mean |Δx| 38.6 mm, |Δy| 40.0 mm, |Δθ| 2.91°",
            position_m: vec![0.0386, 0.0400],
            heading_deg: 2.91,
        },
    ]
}

/// Everything the experiment produced.
#[derive(Debug, Clone, Serialize)]
pub struct ExperimentOutput {
    /// The table.
    pub rows: Vec<Row>,
    /// The papers' figures.
    pub papers: Vec<PaperFigure>,
    /// Every run.
    pub runs: Vec<Run>,
    /// Objects placed in the world.
    pub objects: usize,
}

/// The five prototype meshes as object models, seen as the experiment's camera sees them,
/// in one range band (2.1 m, the middle of the default bands), saved and loaded as
/// `objloc model build` writes it.
pub fn build_models(
    cfg: &FusedExperimentConfig,
    world: &FusedWorld,
) -> Result<objloc_recognition::BandedLibrary, FusedError> {
    let mut names: Vec<&str> = world.map.objects.iter().map(|o| o.class.as_str()).collect();
    names.sort_unstable();
    names.dedup();
    let sources = ObjectSource::from_mesh_dir(&world.meshes_dir, &names)?;
    let build = ModelBuildConfig {
        band_ranges_m: vec![2.1],
        step_deg: cfg.model_step_deg,
        height_m: cfg.sim.depth.camera_height,
        pvhk: cfg.sim.depth.pvhk.clone(),
        ..ModelBuildConfig::default()
    };
    let mut build = build;
    build.sensor.resolution_scale = cfg.sim.depth.resolution_scale;
    // The built library (one band, with its view depths), as `objloc model build` saves it.
    Ok(build_library(&sources, &build, &objloc_core::progress::Silent)?.library)
}

/// Runs the protocol.
///
/// Tells `progress` as each (path, seed, mode) run is done.
pub fn run_experiment(
    cfg: &FusedExperimentConfig,
    progress: &dyn objloc_core::progress::Progress,
) -> Result<ExperimentOutput, FusedError> {
    let spec = willow_rooms(&cfg.data_dir);
    if !spec.map_yaml.is_file() || !spec.meshes_dir.is_dir() {
        return Err(FusedError::MissingData(format!(
            "{} and {} are needed (the shared real data)",
            spec.map_yaml.display(),
            spec.meshes_dir.display()
        )));
    }
    let mut world = build_world(&spec, &cfg.work_dir, cfg.world_seed)?;
    if let Some(n) = cfg.max_steps {
        for p in &mut world.paths {
            // One step more than asked: the path's end may fall short of the n-th step.
            *p = path_prefix(p, p.step_length * (n + 1) as f64);
        }
    }
    let models_dir = cfg.work_dir.join("models");
    objloc_recognition::save_library(&build_models(cfg, &world)?, &models_dir)?;
    // What `objloc localize --models models` reads.
    let models = objloc_recognition::load_library(&models_dir)?;
    progress.start(
        cfg.paths.len() * cfg.seeds.len() * Mode::ALL.len(),
        "runs (path × seed × mode)",
    );
    let mut runs = Vec::new();
    for &k in &cfg.paths {
        for &seed in &cfg.seeds {
            let mut run = simulate_run(&world, k, &cfg.sim, seed)?;
            if let Some(n) = cfg.max_steps {
                run.truncate(n);
            }
            let name = format!("path{k}-seed{seed}");
            let dir = cfg.work_dir.join("datasets").join(&name);
            run.dataset.save(&dir)?;
            Dataset::save_scans(&dir, &run.scans)?;
            Dataset::save_grid(&dir, &world.grid)?;
            // Each run localizes the dataset as written and read back: what the command reads.
            let ds = Dataset::load(&dir)?;
            let scans = Dataset::load_scans(&dir, ds.len())?.unwrap_or_default();
            let grid = Dataset::load_grid(&dir)?.unwrap_or_else(|| world.grid.clone());
            let truth: &[StampedPose] = ds.ground_truth.as_deref().unwrap_or_default();
            for mode in Mode::ALL {
                let mut lc = cfg.localizer.clone();
                lc.filter.odometry = world.sim_world(k).odometry;
                let run_name = format!("{name}-{}", mode.name());
                let configs = cfg.work_dir.join("configs");
                std::fs::create_dir_all(&configs)
                    .map_err(|e| objloc_core::FormatError::io(&configs, e))?;
                objloc_core::error::write_atomic(
                    &configs.join(format!("{run_name}.toml")),
                    mode_config(&lc, mode).to_toml().as_bytes(),
                )?;
                let command = format!(
                    "objloc localize --dataset datasets/{name} --models models \
                     --config configs/{run_name}.toml --seed {seed} --out {run_name}.tum"
                );
                let steps = localize_run(&ds, &scans, &models, &grid, mode, &lc, seed)?;
                let est: Vec<StampedPose> = steps
                    .iter()
                    .zip(&ds.frames)
                    .map(|(s, f)| StampedPose {
                        stamp: f.stamp,
                        pose: s.estimate,
                    })
                    .collect();
                let e = trajectory_errors(truth, &est, 0.01, SuccessBounds::default())?;
                runs.push(Run {
                    path: k,
                    seed,
                    mode,
                    final_position_m: e.final_position_error_m,
                    final_heading_deg: e.final_heading_error_deg,
                    steps_to_converge: e.steps_to_converge,
                    steps: steps.len(),
                    final_hypotheses: steps.last().map_or(0, |s| s.hypotheses.clusters.len()),
                    final_pose: est.last().map(|s| s.pose).unwrap_or_default(),
                    command,
                });
                progress.advance(1);
            }
        }
    }
    Ok(ExperimentOutput {
        rows: summarize(&runs),
        papers: paper_figures(),
        runs,
        objects: world.map.objects.len(),
    })
}

/// One row per mode.
#[must_use]
pub fn summarize(runs: &[Run]) -> Vec<Row> {
    Mode::ALL
        .iter()
        .filter_map(|&mode| {
            let rs: Vec<&Run> = runs.iter().filter(|r| r.mode == mode).collect();
            if rs.is_empty() {
                return None;
            }
            let pos = stats(&rs.iter().map(|r| r.final_position_m).collect::<Vec<_>>());
            let head = stats(&rs.iter().map(|r| r.final_heading_deg).collect::<Vec<_>>());
            let ok = rs
                .iter()
                .filter(|r| r.final_position_m <= 0.3 && r.final_heading_deg <= 10.0)
                .count();
            let conv: Vec<f64> = rs
                .iter()
                .filter_map(|r| r.steps_to_converge.map(|s| s as f64))
                .collect();
            Some(Row {
                mode,
                runs: rs.len(),
                success_rate: ok as f64 / rs.len() as f64,
                median_steps_to_converge: (!conv.is_empty()).then(|| stats(&conv).median),
                median_final_position_m: pos.median,
                median_final_heading_deg: head.median,
                mean_final_position_m: pos.mean,
                mean_final_heading_deg: head.mean,
            })
        })
        .collect()
}
