//! `objloc experiment worlds` (issue #17): global localization in worlds nobody tuned for —
//! generated houses and the real Gazebo buildings — with each kind of evidence.
//!
//! For every world: the world file is written under `out/worlds/`, a frames dataset simulated
//! (`objloc simulate --depth-camera --frames`, the world's grid in it) under `out/datasets/`,
//! and the dataset localized from a uniform start over the grid's free cells through the one
//! `objloc_localizer::Localizer`, as `objloc localize --dataset` does, once per mode:
//!
//! | mode | evidence | object update |
//! |---|---|---|
//! | `position` | objects | Sec. III-A, positions only |
//! | `glsor3d` | objects | Sec. III-C, class and view angle (the world's models) |
//! | `scan` | the depth frame's planar scan against the grid (`depth_scan`) | none |
//! | `fused` | objects and the depth frame's scan | glsor3d |
//!
//! A run succeeds when its error stays under 0.3 m and 10° over its last 10 steps
//! ([`SUCCESS_HELD_STEPS`]); it converged at the first step from which the error stays under
//! those bounds to the end. Generated houses share one model library, built once from every
//! furniture mesh of the folder (so the other classes are distractors); each real world has its
//! own, from its meshes. Every run records the `objloc localize` command that reproduces it
//! from the files written under `out`.

use crate::WorldsError;
use crate::gazebo;
use crate::house::{self, HouseConfig};
use objloc_core::Se2;
use objloc_core::dataset::Dataset;
use objloc_core::occupancy_grid::OccupancyGrid;
use objloc_core::progress::Progress;
use objloc_core::tum::StampedPose;
use objloc_eval::summary::stats;
use objloc_eval::trajectory_error::{SuccessBounds, trajectory_errors};
use objloc_glsor3d::DepthSimConfig;
use objloc_glsor3d::frame_observations::write_frames_dataset;
use objloc_localizer::replay::{FramesOnDisk, replay_dataset};
use objloc_localizer::{Evidence, Localizer, LocalizerConfig, MapBundle, ObjectUpdate};
use objloc_recognition::{
    BandedLibrary, ModelBuildConfig, ObjectSource, RecognitionError, assemble_library,
    build_instances,
};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The last steps over which a run's error must stay within the bounds to count as a success.
pub const SUCCESS_HELD_STEPS: usize = 10;

/// The evidence a run weighs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Object positions only.
    Position,
    /// Objects with class and view-angle recognition.
    Glsor3d,
    /// The depth frame's planar scan against the grid.
    Scan,
    /// Objects (glsor3d) and the depth frame's scan.
    Fused,
}

impl Mode {
    /// Every mode, in table order.
    pub const ALL: [Mode; 4] = [Mode::Position, Mode::Glsor3d, Mode::Scan, Mode::Fused];

    /// The mode's name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Mode::Position => "position",
            Mode::Glsor3d => "glsor3d",
            Mode::Scan => "scan",
            Mode::Fused => "fused",
        }
    }

    fn evidence(self) -> Evidence {
        match self {
            Mode::Position | Mode::Glsor3d => Evidence::Objects,
            Mode::Scan => Evidence::Scan,
            Mode::Fused => Evidence::Fused,
        }
    }

    fn update(self) -> ObjectUpdate {
        match self {
            Mode::Position | Mode::Scan => ObjectUpdate::Position,
            Mode::Glsor3d | Mode::Fused => ObjectUpdate::Glsor3d,
        }
    }

    fn needs_models(self) -> bool {
        self.update() == ObjectUpdate::Glsor3d
    }
}

/// What to run.
#[derive(Debug, Clone)]
pub struct WorldsConfig {
    /// The generated houses' seeds (also their simulation and localization seeds).
    pub house_seeds: Vec<u64>,
    /// Rooms per generated house.
    pub rooms: usize,
    /// The furniture mesh folder the houses are furnished from.
    pub meshes_dir: PathBuf,
    /// Real Gazebo world folders (`../shared/data/worlds/<name>`).
    pub real_worlds: Vec<PathBuf>,
    /// Simulation seeds of each real world.
    pub real_seeds: Vec<u64>,
    /// The modes.
    pub modes: Vec<Mode>,
    /// The configuration each mode starts from (its evidence and object update are the mode's;
    /// the object sensor is the dataset's, as `objloc localize --dataset` takes it; each run's is
    /// written as `configs/<world>-seed<seed>-<mode>.toml`).
    pub base: LocalizerConfig,
    /// Where the worlds, datasets, models, figures and `runs.json` go.
    pub out: PathBuf,
}

/// One localization run.
#[derive(Debug, Clone, Serialize)]
pub struct WorldRun {
    /// `generated`, or the real world's name.
    pub kind: String,
    /// The world's name (`house-<seed>` or the real world's).
    pub world: String,
    /// The simulation and localization seed.
    pub seed: u64,
    /// The mode.
    pub mode: Mode,
    /// Steps localized.
    pub steps: usize,
    /// Final position error (metres).
    pub final_position_m: f64,
    /// Final heading error (degrees).
    pub final_heading_deg: f64,
    /// The last estimate.
    pub final_pose: Se2,
    /// The first step from which the error stays within the bounds to the end.
    pub steps_to_converge: Option<usize>,
    /// Within the bounds over the last [`SUCCESS_HELD_STEPS`] steps.
    pub success: bool,
    /// The command that reproduces the run from the files under `out`.
    pub command: String,
}

/// A run that could not be made, and why.
#[derive(Debug, Clone, Serialize)]
pub struct SkippedRun {
    /// The world.
    pub world: String,
    /// The mode, when one mode alone was skipped.
    pub mode: Option<Mode>,
    /// Why.
    pub reason: String,
}

/// One row of the table: a world kind and a mode.
#[derive(Debug, Clone, Serialize)]
pub struct WorldsRow {
    /// `generated`, or the real world's name.
    pub kind: String,
    /// The mode.
    pub mode: Mode,
    /// Runs.
    pub runs: usize,
    /// Share of runs that succeeded.
    pub success_rate: f64,
    /// Median step of convergence over the converged runs (`None` when none converged).
    pub median_steps_to_converge: Option<f64>,
    /// Median final position error (metres).
    pub median_final_position_m: f64,
    /// Median final heading error (degrees).
    pub median_final_heading_deg: f64,
}

/// What the experiment measured.
#[derive(Debug, Clone, Serialize)]
pub struct WorldsReport {
    /// The rows, generated houses first, then each real world, modes in [`Mode::ALL`] order.
    pub rows: Vec<WorldsRow>,
    /// Every run.
    pub runs: Vec<WorldRun>,
    /// What could not be run.
    pub skipped: Vec<SkippedRun>,
    /// What ran with less than it might have: objects no model could be built of (their
    /// class's appearance is neutral).
    pub notes: Vec<String>,
}

/// Why the experiment stopped.
#[derive(Debug, thiserror::Error)]
pub enum WorldsExperimentError {
    /// A world could not be made.
    #[error(transparent)]
    World(#[from] WorldsError),
    /// A file could not be read or written.
    #[error(transparent)]
    Format(#[from] objloc_core::FormatError),
    /// Anything else along the way (simulation, models, localization), with its context.
    #[error("{0}")]
    Run(String),
}

fn run_err(context: &str, e: impl std::fmt::Display) -> WorldsExperimentError {
    WorldsExperimentError::Run(format!("{context}: {e}"))
}

/// A world ready to simulate: its file, grid for localization and models.
struct PreparedWorld {
    kind: String,
    name: String,
    world: objloc_sim::World,
    /// The grid `localize --grid` takes (relative to `out`).
    grid_file: PathBuf,
    grid: OccupancyGrid,
    /// The model library directory (relative to `out`), or why there is none.
    models: Result<(PathBuf, BandedLibrary), String>,
}

/// Runs the experiment.
///
/// # Errors
/// [`WorldsExperimentError`] when a world, dataset or file cannot be made; a mode that cannot
/// run in one world (no models for its classes) is reported in [`WorldsReport::skipped`].
pub fn run_worlds(
    cfg: &WorldsConfig,
    progress: &dyn Progress,
) -> Result<WorldsReport, WorldsExperimentError> {
    let out = &cfg.out;
    for sub in ["worlds", "datasets", "models", "figures", "runs", "configs"] {
        std::fs::create_dir_all(out.join(sub))
            .map_err(|e| objloc_core::FormatError::io(&out.join(sub), e))?;
    }
    let mut report = WorldsReport {
        rows: Vec::new(),
        runs: Vec::new(),
        skipped: Vec::new(),
        notes: Vec::new(),
    };
    let total = cfg.house_seeds.len() + cfg.real_worlds.len() * cfg.real_seeds.len();
    progress.start(total * cfg.modes.len(), "worlds");
    let mut house_models: Option<Result<(PathBuf, BandedLibrary), String>> = None;
    for &seed in &cfg.house_seeds {
        let mut w = prepare_house(cfg, seed)?;
        if needs_models(cfg) {
            let models = house_models.get_or_insert_with(|| {
                build_models(
                    out,
                    "houses",
                    &cfg.meshes_dir,
                    &furniture_classes(&cfg.meshes_dir),
                    &mut report.notes,
                )
            });
            w.models = models.clone();
        }
        run_world(cfg, &w, seed, progress, &mut report)?;
    }
    for dir in &cfg.real_worlds {
        let w = prepare_real(cfg, dir, &mut report.notes)?;
        for &seed in &cfg.real_seeds {
            run_world(cfg, &w, seed, progress, &mut report)?;
        }
    }
    report.rows = rows(&report.runs, &cfg.modes);
    let json = serde_json::to_vec_pretty(&report).map_err(|e| run_err("runs.json", e))?;
    objloc_core::error::write_atomic(&out.join("runs.json"), &json)?;
    Ok(report)
}

fn needs_models(cfg: &WorldsConfig) -> bool {
    cfg.modes.iter().any(|&m| mode_needs_models(cfg, m))
}

/// The object updates that compare appearance need the models; with footprints
/// (`objects.footprints`) every mode that weighs objects needs their measured footprints too.
fn mode_needs_models(cfg: &WorldsConfig, mode: Mode) -> bool {
    mode.needs_models() || (cfg.base.objects.footprints && mode.evidence() != Evidence::Scan)
}

/// The furniture classes (mesh file stems) of a mesh folder, as the generator furnishes from.
fn furniture_classes(dir: &Path) -> Vec<String> {
    let mut classes: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let p = e.path();
            let ext = p.extension()?.to_str()?.to_ascii_lowercase();
            if !["ply", "obj", "off", "stl"].contains(&ext.as_str()) {
                return None;
            }
            let stem = p.file_stem()?.to_str()?.to_string();
            crate::footprint::Kind::of_name(&stem).map(|_| stem)
        })
        .collect();
    classes.sort();
    classes.dedup();
    classes
}

/// Builds (at `objloc model build`'s defaults) and saves the models of `classes` from the
/// meshes in `dir`, under `out/models/<name>`; an error is kept as the reason the object
/// modes cannot run.
fn build_models(
    out: &Path,
    name: &str,
    dir: &Path,
    classes: &[String],
    notes: &mut Vec<String>,
) -> Result<(PathBuf, BandedLibrary), String> {
    let names: Vec<&str> = classes.iter().map(String::as_str).collect();
    let sources = ObjectSource::from_mesh_dir(dir, &names).map_err(|e| e.to_string())?;
    let cfg = ModelBuildConfig::default();
    // Instance by instance (each is built on its own either way): an object PVHK cannot
    // describe (an 18 m rack) is left out, and the Localizer gives its class a neutral
    // appearance, instead of the world's object modes not running at all.
    let mut builds = Vec::new();
    let mut refused = Vec::new();
    for source in &sources {
        match build_instances(
            std::slice::from_ref(source),
            &cfg,
            &objloc_core::progress::Silent,
        ) {
            Ok(b) => builds.extend(b),
            Err(e @ RecognitionError::NoViewDescribed { .. }) => refused.push(e.to_string()),
            Err(e) => return Err(e.to_string()),
        }
    }
    if builds.is_empty() {
        return Err(refused.join("; "));
    }
    for r in refused {
        notes.push(format!(
            "{name}: no model: {r}; its class's appearance is neutral"
        ));
    }
    let built =
        assemble_library(&builds.iter().collect::<Vec<_>>(), &cfg).map_err(|e| e.to_string())?;
    let rel = PathBuf::from("models").join(name);
    objloc_recognition::save_library(&built.library, &out.join(&rel)).map_err(|e| e.to_string())?;
    Ok((rel, built.library))
}

fn prepare_house(cfg: &WorldsConfig, seed: u64) -> Result<PreparedWorld, WorldsExperimentError> {
    let name = format!("house-{seed}");
    let h = house::generate(&HouseConfig {
        seed,
        rooms: cfg.rooms,
        meshes_dir: cfg.meshes_dir.clone(),
        ..HouseConfig::default()
    })?;
    let file = cfg.out.join("worlds").join(format!("{name}.toml"));
    let header = format!(
        "# objloc experiment worlds: objloc world generate --seed {seed} --rooms {}\n",
        cfg.rooms
    );
    objloc_core::error::write_atomic(&file, house::to_toml(&h.world, &header)?.as_bytes())?;
    let grid = objloc_sim::occupancy_export::occupancy_grid(
        &h.world,
        &objloc_sim::occupancy_export::ExportConfig::default(),
    )
    .map_err(|e| run_err(&name, e))?;
    let grid_file = PathBuf::from("worlds").join(format!("{name}-map.yaml"));
    grid.save(&cfg.out.join(&grid_file))?;
    Ok(PreparedWorld {
        kind: "generated".into(),
        name,
        world: h.world,
        grid_file,
        grid,
        models: Err("not built".into()),
    })
}

fn prepare_real(
    cfg: &WorldsConfig,
    dir: &Path,
    notes: &mut Vec<String>,
) -> Result<PreparedWorld, WorldsExperimentError> {
    let name = dir
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("world")
        .to_string();
    let file = cfg.out.join("worlds").join(format!("{name}.toml"));
    let imp = gazebo::import(dir, &file, objloc_sim::path_check::DEFAULT_ROBOT_RADIUS)?;
    let header = format!("# objloc experiment worlds: objloc world import-gazebo {name}\n");
    objloc_core::error::write_atomic(&file, house::to_toml(&imp.world, &header)?.as_bytes())?;
    // Read back, as `simulate --world` would: the paths in it are relative to its folder.
    let world = objloc_sim::World::load(&file).map_err(|e| run_err(&name, e))?;
    let grid_file = PathBuf::from("worlds").join(format!("{name}-map.yaml"));
    let grid = OccupancyGrid::load(&cfg.out.join(&grid_file))?;
    let mut classes: Vec<String> = world
        .map
        .iter()
        .flat_map(|m| m.objects.iter().map(|o| o.class.clone()))
        .collect();
    classes.sort();
    classes.dedup();
    let meshes = cfg.out.join("worlds").join(format!("{name}-meshes"));
    let models = if needs_models(cfg) {
        build_models(&cfg.out, &name, &meshes, &classes, notes)
    } else {
        Err("not built: no mode needs them".into())
    };
    Ok(PreparedWorld {
        kind: name.clone(),
        name,
        world,
        grid_file,
        grid,
        models,
    })
}

/// Simulates `w` with `seed` and localizes it in every mode.
fn run_world(
    cfg: &WorldsConfig,
    w: &PreparedWorld,
    seed: u64,
    progress: &dyn Progress,
    report: &mut WorldsReport,
) -> Result<(), WorldsExperimentError> {
    let rel = PathBuf::from("datasets").join(format!("{}-seed{seed}", w.name));
    let dir = cfg.out.join(&rel);
    let sim = DepthSimConfig::default();
    if let Err(e) = write_frames_dataset(&w.world, &sim, seed, &dir) {
        report.skipped.push(SkippedRun {
            world: w.name.clone(),
            mode: None,
            reason: format!("simulation seed {seed}: {e}"),
        });
        progress.advance(cfg.modes.len());
        return Ok(());
    }
    Dataset::save_grid(&dir, &w.grid)?;
    let (ds, frames) = Dataset::load_with_frames(&dir)?;
    let frames = frames.ok_or_else(|| run_err(&w.name, "the dataset has no depth frames"))?;
    let truth = ds.ground_truth.clone().unwrap_or_default();
    let mut fused_estimate = None;
    for &mode in &cfg.modes {
        progress.advance(1);
        let models = match (&w.models, mode_needs_models(cfg, mode)) {
            (Ok(m), true) => Some(m),
            // Footprints only: the mode runs without them (Eq. 4 at the views' centroids).
            (Err(_), true) if !mode.needs_models() => None,
            (Err(reason), true) => {
                report.skipped.push(SkippedRun {
                    world: w.name.clone(),
                    mode: Some(mode),
                    reason: format!("no object models: {reason}"),
                });
                continue;
            }
            (_, false) => None,
        };
        let mut lc = cfg.base.clone();
        lc.evidence = mode.evidence();
        lc.objects.update = mode.update();
        // `objloc localize --dataset` takes the dataset's object sensor.
        lc.filter.update.sigma_position = ds.meta.sensor.sigma_position;
        lc.filter.health.view.sensor = ds.meta.sensor;
        let config_file =
            PathBuf::from("configs").join(format!("{}-seed{seed}-{}.toml", w.name, mode.name()));
        objloc_core::error::write_atomic(&cfg.out.join(&config_file), lc.to_toml().as_bytes())?;
        let mut bundle = MapBundle::objects(ds.map.clone()).with_grid(w.grid.clone());
        if let Some((_, lib)) = models {
            bundle = bundle.with_models(lib.clone());
        }
        let mut loc = Localizer::new(bundle, lc, seed).map_err(|e| run_err(&w.name, e))?;
        let on_disk = FramesOnDisk {
            frames: &frames,
            dir: &dir,
        };
        let estimates = replay_dataset(&ds, Some(on_disk), None, &mut loc, |_, _, _| Ok(()))
            .map_err(|e| run_err(&format!("{} seed {seed} {}", w.name, mode.name()), e))?;
        let est: Vec<StampedPose> = estimates
            .iter()
            .map(|e| StampedPose {
                stamp: e.stamp,
                pose: e.pose,
            })
            .collect();
        let errors = trajectory_errors(&truth, &est, 0.05, SuccessBounds::default())
            .map_err(|e| run_err(&w.name, e))?;
        let held = errors.steps.saturating_sub(SUCCESS_HELD_STEPS);
        let mut command = format!(
            "objloc localize --dataset {} --grid {} --config {} --seed {seed} --out runs/{}-seed{seed}-{}.tum",
            rel.display(),
            w.grid_file.display(),
            config_file.display(),
            w.name,
            mode.name()
        );
        if let Some((m, _)) = models {
            command.push_str(&format!(" --models {}", m.display()));
        }
        objloc_core::tum::write_tum(
            &cfg.out
                .join("runs")
                .join(format!("{}-seed{seed}-{}.tum", w.name, mode.name())),
            &est,
        )?;
        if mode == Mode::Fused || fused_estimate.is_none() {
            fused_estimate = Some((mode, est.iter().map(|p| p.pose).collect::<Vec<Se2>>()));
        }
        report.runs.push(WorldRun {
            kind: w.kind.clone(),
            world: w.name.clone(),
            seed,
            mode,
            steps: errors.steps,
            final_position_m: errors.final_position_error_m,
            final_heading_deg: errors.final_heading_error_deg,
            final_pose: est.last().map_or(Se2::default(), |p| p.pose),
            steps_to_converge: errors.steps_to_converge,
            success: errors.steps > 0 && errors.steps_to_converge.is_some_and(|s| s <= held),
            command,
        });
    }
    if let Some((mode, estimate)) = fused_estimate {
        draw_world(cfg, w, seed, mode, &ds, &truth, &estimate)?;
    }
    Ok(())
}

/// The world's figure: its map, objects, grid, the true path and one run's estimate.
fn draw_world(
    cfg: &WorldsConfig,
    w: &PreparedWorld,
    seed: u64,
    mode: Mode,
    ds: &Dataset,
    truth: &[StampedPose],
    estimate: &[Se2],
) -> Result<(), WorldsExperimentError> {
    use objloc_eval::figures::MapView;
    let meshes_dir = w.world.scene.as_ref().and_then(|s| s.models_dir.as_ref());
    let mut meshes = match meshes_dir {
        Some(d) => objloc_render::ClassMeshes::with_dir(w.world.base_dir.join(d)),
        None => objloc_render::ClassMeshes::builtin(),
    };
    let view = MapView::with_meshes(&ds.map, &mut meshes)?.with_grid(&w.grid);
    let truth: Vec<Se2> = truth.iter().map(|p| p.pose).collect();
    objloc_eval::figures::trajectory_map(
        &cfg.out
            .join("figures")
            .join(format!("{}-seed{seed}.png", w.name)),
        &format!("{} (seed {seed}): {} estimate", w.name, mode.name()),
        &view,
        &truth,
        estimate,
    )
    .map_err(|e| run_err(&w.name, e))
}

/// The table: per world kind (in the order first run) and mode.
fn rows(runs: &[WorldRun], modes: &[Mode]) -> Vec<WorldsRow> {
    let mut kinds: Vec<&str> = Vec::new();
    for r in runs {
        if !kinds.contains(&r.kind.as_str()) {
            kinds.push(&r.kind);
        }
    }
    let mut out = Vec::new();
    for kind in kinds {
        for &mode in modes {
            let sel: Vec<&WorldRun> = runs
                .iter()
                .filter(|r| r.kind == kind && r.mode == mode)
                .collect();
            if sel.is_empty() {
                continue;
            }
            let position: Vec<f64> = sel.iter().map(|r| r.final_position_m).collect();
            let heading: Vec<f64> = sel.iter().map(|r| r.final_heading_deg).collect();
            out.push(WorldsRow {
                kind: kind.to_string(),
                mode,
                runs: sel.len(),
                success_rate: sel.iter().filter(|r| r.success).count() as f64 / sel.len() as f64,
                median_steps_to_converge: {
                    let converged: Vec<f64> = sel
                        .iter()
                        .filter_map(|r| r.steps_to_converge.map(|s| s as f64))
                        .collect();
                    let s = stats(&converged);
                    (s.count > 0).then_some(s.median)
                },
                median_final_position_m: stats(&position).median,
                median_final_heading_deg: stats(&heading).median,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(kind: &str, mode: Mode, pos: f64, conv: Option<usize>, success: bool) -> WorldRun {
        WorldRun {
            kind: kind.into(),
            world: kind.into(),
            seed: 1,
            mode,
            steps: 50,
            final_position_m: pos,
            final_heading_deg: 1.0,
            final_pose: Se2::default(),
            steps_to_converge: conv,
            success,
            command: String::new(),
        }
    }

    #[test]
    fn rows_summarize_each_kind_and_mode() {
        let runs = vec![
            run("generated", Mode::Fused, 0.02, Some(10), true),
            run("generated", Mode::Fused, 3.0, None, false),
            run("generated", Mode::Fused, 0.04, Some(20), true),
            run("bookstore", Mode::Scan, 0.1, Some(5), true),
        ];
        let r = rows(&runs, &Mode::ALL);
        assert_eq!(r.len(), 2);
        assert_eq!(r[0].kind, "generated");
        assert_eq!(r[0].runs, 3);
        assert!((r[0].success_rate - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(r[0].median_steps_to_converge, Some(15.0));
        assert!((r[0].median_final_position_m - 0.04).abs() < 1e-12);
        assert_eq!(r[1].mode, Mode::Scan);
    }
}
