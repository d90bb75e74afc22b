//! GLSOR-3D's evaluation (Sec. V; Tables I and II; Fig. 7): maps with a single object, pairs of
//! objects in several layouts and all five objects; several hand-held-camera paths per map; each
//! run localizes globally from a uniform start with J = 2000 particles and each update model.
//!
//! The five objects are the paper's kinds: two different chairs, a sofa, a (square) trash can
//! and a robot. Each path circles the objects at about 2 m with the camera pointed at them, as
//! the paper's hand-held Kinect was. Errors are taken at the last step of each path.

use crate::appearance::{Calibration, dataset_appearance_banded};
use crate::position_bias::{PositionBias, PositionCorrection, run_corrected};
use crate::simulate3d::{DepthSimConfig, simulate_depth};
use objloc_core::dataset::Dataset;
use objloc_core::object_map::{Bounds, MAP_VERSION, MapObject, ObjectMap};
use objloc_core::tum::StampedPose;
use objloc_eval::summary::stats;
use objloc_eval::{SuccessBounds, trajectory_errors};
use objloc_localizer::replay::replay_dataset;
use objloc_localizer::{
    Evidence, Localizer, LocalizerConfig, LocalizerEstimate, MapBundle, ObjectUpdate, Preset,
};
use objloc_pf::object_update::PrecisePosition;
use objloc_pf::{FilterConfig, UpdateModel};
use objloc_recognition::{BandedLibrary, ModelBuildConfig, ObjectSource, build_library};
use objloc_sim::World;
use objloc_sim::scene3d::SceneError;
use objloc_sim::world::{PathSpec, SensorSettings};
use serde::Serialize;

/// The paper's five object classes, as built-in furniture names.
pub const CLASSES: [&str; 5] = ["chair_a", "chair_b", "sofa", "trash_square", "robot"];

/// Which object sets a map holds (the rows of Tables I and II).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectSet {
    /// One object.
    Single,
    /// Two objects.
    Pairs,
    /// All five objects.
    All,
}

/// A map and the paths driven in it.
#[derive(Debug, Clone)]
pub struct Layout {
    /// Name, e.g. `pair-1`.
    pub name: String,
    /// Row of the tables.
    pub set: ObjectSet,
    /// The objects.
    pub objects: Vec<MapObject>,
    /// Paths, each a hand-held camera pointed at `look_at`.
    pub paths: Vec<PathSpec>,
}

pub(crate) fn object(id: u32, class: &str, x: f64, y: f64, theta: f64) -> MapObject {
    MapObject {
        id,
        class: class.to_string(),
        x,
        y,
        theta,
        radius: Some(0.35),
    }
}

/// An arc of radius `r` around `c` from `a0` to `a1` (degrees), facing `c`.
pub(crate) fn arc(c: [f64; 2], r: f64, a0: f64, a1: f64) -> PathSpec {
    let n = 12;
    let waypoints = (0..=n)
        .map(|i| {
            let a = (a0 + (a1 - a0) * f64::from(i) / f64::from(n)).to_radians();
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        })
        .collect();
    PathSpec {
        waypoints,
        step_length: 0.2,
        max_turn_deg: 30.0,
        look_at: Some(c),
        jitter: 0.0,
        reversible: false,
    }
}

/// The maps of the protocol: five single-object maps, three pair layouts, one map with all five.
#[must_use]
pub fn layouts() -> Vec<Layout> {
    let c = [3.5, 3.0];
    let mut out: Vec<Layout> = CLASSES
        .iter()
        .enumerate()
        .map(|(i, class)| Layout {
            name: format!("single-{class}"),
            set: ObjectSet::Single,
            objects: vec![object(1, class, c[0], c[1], 0.4 * i as f64)],
            paths: vec![arc(c, 2.0, -150.0, -30.0), arc(c, 2.2, 20.0, 140.0)],
        })
        .collect();
    let pairs = [
        (("chair_a", 0.3), ("sofa", -1.2)),
        (("trash_square", 0.0), ("robot", 2.0)),
        (("chair_b", 1.0), ("chair_a", -0.5)),
    ];
    for (i, ((a, ta), (b, tb))) in pairs.iter().enumerate() {
        out.push(Layout {
            name: format!("pair-{}", i + 1),
            set: ObjectSet::Pairs,
            objects: vec![object(1, a, 2.8, 3.0, *ta), object(2, b, 4.3, 3.4, *tb)],
            paths: vec![arc(c, 2.4, -160.0, -20.0), arc(c, 2.4, 30.0, 150.0)],
        });
    }
    out.push(Layout {
        name: "all".into(),
        set: ObjectSet::All,
        objects: vec![
            object(1, "trash_square", 1.6, 1.5, 0.2),
            object(2, "robot", 5.6, 1.4, 2.5),
            object(3, "chair_a", 2.2, 4.6, -0.6),
            object(4, "chair_b", 3.6, 3.1, 1.1),
            object(5, "sofa", 5.4, 4.7, -1.9),
        ],
        paths: vec![
            arc(c, 1.2, -170.0, 10.0),
            arc(c, 1.2, 10.0, 190.0),
            arc([3.6, 2.4], 0.8, 200.0, 340.0),
        ],
    });
    out
}

/// The world of one layout and path.
#[must_use]
pub fn world(layout: &Layout, path: &PathSpec) -> World {
    let map = ObjectMap {
        version: MAP_VERSION,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [7.0, 6.0],
        },
        free_space: None,
        objects: layout.objects.clone(),
    };
    World {
        version: objloc_sim::world::WORLD_VERSION,
        name: layout.name.clone(),
        map: Some(map),
        map_file: None,
        path: path.clone(),
        odometry: objloc_core::odometry::OdometryNoise {
            alpha1: 0.01,
            alpha2: 0.002,
            alpha3: 0.004,
            alpha4: 0.002,
        },
        sensor: SensorSettings::default(),
        scene: None,
        base_dir: std::path::PathBuf::from("."),
    }
}

/// Settings of the experiment.
#[derive(Debug, Clone, Serialize)]
pub struct Glsor3dExperimentConfig {
    /// Seeds per path.
    pub seeds: Vec<u64>,
    /// Particles J.
    pub particles: usize,
    /// The depth camera.
    #[serde(skip)]
    pub sensor: DepthSimConfig,
    /// Update models to compare.
    pub updates: Vec<UpdateModel>,
    /// The object sets (rows) whose maps are run.
    pub sets: Vec<ObjectSet>,
    /// How the bias of `T̃` is removed, with offsets calibrated on the object models
    /// ([`crate::position_bias`]).
    pub position_correction: PositionCorrection,
    /// With [`PositionCorrection::Model`]: the weight `w` of Eq. 4's precise component, whose
    /// σ_p is the calibration's residual ([`objloc_pf::object_update::PrecisePosition`]);
    /// `None` keeps Eq. 4's single σ_T.
    pub precise_weight: Option<f64>,
    /// σ_p of that component (metres) if set (the protocol: 0.03, twice the calibration rings'
    /// 1.5 cm residual, as views in situ are partly occluded); otherwise the residual, at least
    /// [`MIN_PRECISE_SIGMA`].
    pub precise_sigma: Option<f64>,
    /// Camera ranges (metres) of the object models' bands.
    pub band_ranges_m: Vec<f64>,
    /// Augmented-MCL recovery (observation-seeded injections) on.
    pub recovery: bool,
    /// τ of the anchor estimate (metres; GLSOR-3D Sec. V-A: 0.30).
    pub tau: f64,
    /// How Eq. 7's likelihoods are adjusted ([`crate::appearance::Calibration`]).
    pub appearance: Calibration,
    /// Where to write what reproduces every run with `objloc localize`: the models (with the
    /// calibrated surface offsets), each run's dataset and configuration. Each run then
    /// localizes the dataset as written and read back, exactly what the command reads.
    #[serde(skip)]
    pub artifacts: Option<std::path::PathBuf>,
}

impl Glsor3dExperimentConfig {
    /// The full protocol: 5 seeds per path.
    ///
    /// The camera is hand-held at 1.2 m and tilted 0.35 rad down towards the objects, as the
    /// paper's Kinect was: at a robot's 0.8 m, level, furniture is cut by the image border or
    /// seen edge-on, and in-situ class accuracy drops from 78 % to 62 % (median view error
    /// from 9° to 37°; `cargo run --release -p objloc --example glsor3d_diagnose`).
    #[must_use]
    pub fn full() -> Self {
        let sensor = DepthSimConfig {
            camera_height: 1.2,
            camera_tilt: 0.35,
            ..DepthSimConfig::default()
        };
        let preset = LocalizerConfig::preset(Preset::Objloc);
        Glsor3dExperimentConfig {
            seeds: (1..=5).collect(),
            particles: preset.filter.particles,
            sensor,
            updates: vec![
                UpdateModel::Position,
                UpdateModel::Class,
                UpdateModel::Glsor3d,
            ],
            sets: vec![ObjectSet::Single, ObjectSet::Pairs, ObjectSet::All],
            // The objloc preset's appearance adjustments and precise component: the
            // experiment measures what `objloc localize` runs.
            appearance: preset.objects.appearance,
            position_correction: PositionCorrection::Model,
            precise_weight: Some(preset.objects.precise.weight),
            precise_sigma: Some(preset.objects.precise.sigma),
            band_ranges_m: vec![1.6],
            recovery: true,
            tau: 0.3,
            artifacts: None,
        }
    }

    /// The quick protocol: one seed per path.
    #[must_use]
    pub fn quick() -> Self {
        Glsor3dExperimentConfig {
            seeds: vec![1],
            ..Glsor3dExperimentConfig::full()
        }
    }
}

/// One localization run.
#[derive(Debug, Clone, Serialize)]
pub struct Run {
    /// Layout name.
    pub layout: String,
    /// Object set.
    pub objects: ObjectSet,
    /// Path index in the layout.
    pub path: usize,
    /// Seed.
    pub seed: u64,
    /// Update model.
    pub update: UpdateModel,
    /// Final position error (metres).
    pub position_m: f64,
    /// Final heading error (degrees).
    pub heading_deg: f64,
    /// First step from which the error stays within 0.3 m and 10°.
    pub steps_to_converge: Option<usize>,
    /// The estimate at the last step.
    pub final_pose: objloc_core::Se2,
    /// The `objloc localize` command that reproduces this run bit for bit (with
    /// [`Glsor3dExperimentConfig::artifacts`]; paths relative to that directory).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub command: Option<String>,
    /// Position error per step (metres), for Fig. 7.
    pub per_step_position_m: Vec<f64>,
    /// Heading error per step (degrees), for Fig. 7.
    pub per_step_heading_deg: Vec<f64>,
}

/// One row of Tables I / II.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Object set.
    pub objects: ObjectSet,
    /// Update model.
    pub update: UpdateModel,
    /// Runs in the row.
    pub runs: usize,
    /// Mean final position error (metres).
    pub mean_position_m: f64,
    /// Median final position error (metres).
    pub median_position_m: f64,
    /// Mean final heading error (degrees).
    pub mean_heading_deg: f64,
    /// Median final heading error (degrees).
    pub median_heading_deg: f64,
    /// Share of runs ending within 0.3 m and 10°.
    pub success_rate: f64,
    /// Median steps to converge over the runs that converged.
    pub median_steps_to_converge: Option<f64>,
}

impl Row {
    /// The column names of [`Row`]'s `Display`, aligned with it.
    pub const HEADER: &'static str =
        "objects update     runs    mean m  median m    mean °  median °  success   steps";
}

impl std::fmt::Display for Row {
    /// One line of Tables I / II, as `objloc experiment glsor3d` prints it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let steps = self
            .median_steps_to_converge
            .map_or("-".to_string(), |s| format!("{s:.0}"));
        write!(
            f,
            "{:<7} {:<9} {:>5} {:>9.3} {:>9.3} {:>9.2} {:>9.2} {:>7.0}% {:>7}",
            format!("{:?}", self.objects).to_lowercase(),
            format!("{:?}", self.update).to_lowercase(),
            self.runs,
            self.mean_position_m,
            self.median_position_m,
            self.mean_heading_deg,
            self.median_heading_deg,
            100.0 * self.success_rate,
            steps
        )
    }
}

/// The particles of one run at one step, for Fig. 6 and Fig. 9.
#[derive(Debug, Clone, Serialize)]
pub struct Snapshot {
    /// Layout name.
    pub layout: String,
    /// Update model.
    pub update: UpdateModel,
    /// Step.
    pub step: usize,
    /// Particle positions.
    #[serde(skip)]
    pub particles: Vec<[f64; 2]>,
    /// The true pose.
    pub truth: objloc_core::Se2,
    /// The estimate.
    pub estimate: objloc_core::Se2,
    /// The map.
    #[serde(skip)]
    pub map: ObjectMap,
}

/// The object models of the protocol's five classes, built as the experiment's camera sees
/// them (resolution, height, PVHK parameters), one band per range of `cfg.band_ranges_m`
/// (each observation is compared with the band nearest its range; one band: every descriptor
/// against one model per class).
pub fn build_models(
    cfg: &Glsor3dExperimentConfig,
) -> Result<BandedLibrary, objloc_recognition::RecognitionError> {
    let sources = CLASSES
        .iter()
        .map(|c| ObjectSource::builtin(c))
        .collect::<Result<Vec<_>, _>>()?;
    let mut build = ModelBuildConfig::default();
    build.sensor.resolution_scale = cfg.sensor.resolution_scale;
    build.height_m = cfg.sensor.camera_height;
    build.pvhk = cfg.sensor.pvhk.clone();
    build.band_ranges_m.clone_from(&cfg.band_ranges_m);
    Ok(build_library(&sources, &build, &objloc_core::progress::Silent)?.library)
}

/// The filter of one run: J particles, the world's odometry noise, recovery and τ as `cfg`
/// says, the rest as [`FilterConfig::default`].
#[must_use]
pub fn filter_config(cfg: &Glsor3dExperimentConfig, w: &World) -> FilterConfig {
    let mut fc = FilterConfig {
        particles: cfg.particles,
        odometry: w.odometry,
        ..FilterConfig::default()
    };
    if !cfg.recovery {
        fc.recovery = None;
    }
    fc.estimate.tau = cfg.tau;
    fc
}

/// [`filter_config`] with Eq. 4's precise component when `cfg` asks for it (offsets in the
/// measurement model and a weight), its σ_p from `cfg` or from the calibration `bias`: the
/// filter of every run of [`run_experiment`].
#[must_use]
pub fn run_filter_config(
    cfg: &Glsor3dExperimentConfig,
    w: &World,
    bias: Option<&PositionBias>,
) -> FilterConfig {
    let mut fc = filter_config(cfg, w);
    if let (Some(b), Some(weight), PositionCorrection::Model) =
        (bias, cfg.precise_weight, cfg.position_correction)
    {
        fc.update.precise = Some(PrecisePosition {
            sigma: cfg
                .precise_sigma
                .unwrap_or(b.residual_rms.max(MIN_PRECISE_SIGMA)),
            weight,
        });
    }
    fc
}

/// The smallest σ_p the experiment uses (metres): below the sensor's depth noise at range.
pub const MIN_PRECISE_SIGMA: f64 = 0.02;

/// Seed of the position-bias calibration rings (apart from every test seed).
pub const CALIBRATION_SEED: u64 = 1_000_003;

/// The offsets of `T̃` of the five classes, each alone at the centre of the room, seen from a
/// full ring at 2 m (the ranges of the protocol's paths) by the experiment's camera.
pub fn calibrate_position_bias(sensor: &DepthSimConfig) -> Result<PositionBias, SceneError> {
    let c = [3.5, 3.0];
    PositionBias::calibrate(&CLASSES, sensor, CALIBRATION_SEED, |class| {
        let layout = Layout {
            name: format!("calibration-{class}"),
            set: ObjectSet::Single,
            objects: vec![object(1, class, c[0], c[1], 0.0)],
            paths: vec![arc(c, 2.0, 0.0, 360.0)],
        };
        world(&layout, &layout.paths[0])
    })
}

/// Everything an experiment produced.
#[derive(Debug, Clone, Serialize)]
pub struct ExperimentOutput {
    /// Tables I and II.
    pub rows: Vec<Row>,
    /// Every run.
    pub runs: Vec<Run>,
    /// Particle snapshots of the first path of the all-objects map, first seed, at
    /// [`SNAPSHOT_STEPS`].
    pub snapshots: Vec<Snapshot>,
}

/// Saves the models as `objloc localize --models` reads them, each class carrying the offsets
/// `bias` calibrated for it (the models' own are replaced, so the command expects what the
/// experiment's filter expects).
pub fn save_models(
    library: &BandedLibrary,
    bias: Option<&PositionBias>,
    dir: &std::path::Path,
) -> Result<(), ExperimentError> {
    let mut lib = library.clone();
    let classes: Vec<String> = lib.models().iter().map(|m| m.class.clone()).collect();
    for class in &classes {
        let table = bias.and_then(|b| b.surface_offsets(class, lib.surface_offsets(class)));
        lib.set_surface_offsets(class, table)?;
    }
    objloc_recognition::save_library(&lib, dir)?;
    Ok(())
}

/// The Localizer's configuration of one run: the objloc preset with the protocol's filter
/// ([`filter_config`]), update, appearance adjustments and Eq. 4's precise component.
#[must_use]
pub fn localizer_config(
    cfg: &Glsor3dExperimentConfig,
    w: &World,
    update: UpdateModel,
    bias: Option<&PositionBias>,
) -> LocalizerConfig {
    let mut lc = LocalizerConfig::preset(Preset::Objloc);
    lc.evidence = Evidence::Objects;
    lc.filter = filter_config(cfg, w);
    lc.objects.update = match update {
        UpdateModel::Position => ObjectUpdate::Position,
        UpdateModel::Class => ObjectUpdate::Class,
        UpdateModel::Glsor3d => ObjectUpdate::Glsor3d,
    };
    lc.objects.appearance = cfg.appearance;
    lc.objects.surface_offsets = cfg.position_correction == PositionCorrection::Model;
    lc.objects.precise = match (bias, cfg.precise_weight) {
        (Some(b), Some(weight)) => PrecisePosition {
            sigma: cfg
                .precise_sigma
                .unwrap_or(b.residual_rms.max(MIN_PRECISE_SIGMA)),
            weight,
        },
        _ => PrecisePosition {
            weight: 0.0,
            ..lc.objects.precise
        },
    };
    lc
}

/// The map of one run: the dataset's objects, the models, and (with
/// [`PositionCorrection::Model`]) the offsets calibrated by [`calibrate_position_bias`].
#[must_use]
pub fn map_bundle(
    ds: &Dataset,
    library: &BandedLibrary,
    cfg: &Glsor3dExperimentConfig,
    bias: Option<&PositionBias>,
) -> MapBundle {
    let mut bundle = MapBundle::objects(ds.map.clone()).with_models(library.clone());
    if let (Some(b), PositionCorrection::Model) = (bias, cfg.position_correction) {
        let classes = objloc_pf::landmark_index::LandmarkIndex::new(&ds.map, 1.0).classes;
        bundle.surface_offsets = Some(b.observation_offsets(&classes));
    }
    bundle
}

/// Replays `ds` through one [`Localizer`], calling `observe(t, &localizer, &estimate)` after
/// every step.
pub fn localize_dataset(
    ds: &Dataset,
    bundle: MapBundle,
    lc: LocalizerConfig,
    seed: u64,
    mut observe: impl FnMut(usize, &Localizer, &LocalizerEstimate),
) -> Result<Vec<LocalizerEstimate>, ExperimentError> {
    let mut loc = Localizer::new(bundle, lc, seed)?;
    Ok(replay_dataset(ds, None, None, &mut loc, |t, l, e| {
        observe(t, l, e);
        Ok(())
    })?)
}

/// Steps at which snapshots are taken (Fig. 9 compares the particles after 5 iterations).
pub const SNAPSHOT_STEPS: [usize; 3] = [1, 5, 15];

type ExperimentError = Box<dyn std::error::Error + Send + Sync>;

/// Runs the protocol with the object models `library`.
///
/// Tells `progress` as each (map, path, seed) is done with every update.
pub fn run_experiment(
    library: &BandedLibrary,
    cfg: &Glsor3dExperimentConfig,
    progress: &dyn objloc_core::progress::Progress,
) -> Result<ExperimentOutput, ExperimentError> {
    let chosen = layouts().into_iter().filter(|l| cfg.sets.contains(&l.set));
    progress.start(
        chosen.map(|l| l.paths.len() * cfg.seeds.len()).sum(),
        "paths × seeds",
    );
    let mut runs = Vec::new();
    let mut snapshots = Vec::new();
    let bias = (cfg.position_correction != PositionCorrection::None)
        .then(|| calibrate_position_bias(&cfg.sensor))
        .transpose()?;
    if let Some(dir) = &cfg.artifacts {
        save_models(library, bias.as_ref(), &dir.join("models"))?;
    }
    for layout in layouts().into_iter().filter(|l| cfg.sets.contains(&l.set)) {
        for (p, path) in layout.paths.iter().enumerate() {
            let w = world(&layout, path);
            for &seed in &cfg.seeds {
                let mut ds = simulate_depth(&w, &cfg.sensor, seed)?;
                let name = format!("{}-p{p}-s{seed}", layout.name);
                if let Some(dir) = &cfg.artifacts {
                    let path = dir.join("datasets").join(&name);
                    ds.save(&path)?;
                    ds = Dataset::load(&path)?;
                }
                let truth: &[StampedPose] = ds.ground_truth.as_deref().unwrap_or_default();
                for &update in &cfg.updates {
                    if update == UpdateModel::Position && layout.set == ObjectSet::Single {
                        continue; // Table II: a single object's position cannot fix a pose.
                    }
                    let capture = layout.set == ObjectSet::All && p == 0 && seed == cfg.seeds[0];
                    let mut snapshot = |t: usize, particles: &objloc_pf::Particles, estimate| {
                        if capture && SNAPSHOT_STEPS.contains(&t) {
                            snapshots.push(Snapshot {
                                layout: layout.name.clone(),
                                update,
                                step: t,
                                particles: (0..particles.len())
                                    .map(|j| [particles.x[j], particles.y[j]])
                                    .collect(),
                                truth: truth[t].pose,
                                estimate,
                                map: ds.map.clone(),
                            });
                        }
                    };
                    let mut command = None;
                    let est: Vec<StampedPose> = match cfg.position_correction {
                        // What `objloc localize` runs: the one Localizer.
                        PositionCorrection::Model | PositionCorrection::None => {
                            let lc = localizer_config(cfg, &w, update, bias.as_ref());
                            if let Some(dir) = &cfg.artifacts {
                                let run =
                                    format!("{name}-{}", format!("{update:?}").to_lowercase());
                                std::fs::create_dir_all(dir.join("configs"))?;
                                objloc_core::error::write_atomic(
                                    &dir.join("configs").join(format!("{run}.toml")),
                                    lc.to_toml().as_bytes(),
                                )?;
                                command = Some(format!(
                                    "objloc localize --dataset datasets/{name} --models models \
                                     --config configs/{run}.toml --seed {seed} --out {run}.tum"
                                ));
                            }
                            let bundle = map_bundle(&ds, library, cfg, bias.as_ref());
                            localize_dataset(&ds, bundle, lc, seed, |t, loc, e| {
                                snapshot(t, loc.particles(), e.pose);
                            })?
                            .iter()
                            .map(|e| StampedPose {
                                stamp: e.stamp,
                                pose: e.pose,
                            })
                            .collect()
                        }
                        // The variants that move `T̃` under the belief run the filter directly.
                        _ => {
                            let tables =
                                dataset_appearance_banded(&ds, library, update, &cfg.appearance)?;
                            let fc = run_filter_config(cfg, &w, bias.as_ref());
                            let reports = run_corrected(
                                &ds,
                                &tables,
                                fc,
                                seed,
                                bias.as_ref().map(|b| (b, cfg.position_correction)),
                                |t, pf, r| snapshot(t, pf.particles(), r.estimate.pose),
                            )?;
                            reports
                                .iter()
                                .zip(&ds.frames)
                                .map(|(r, f)| StampedPose {
                                    stamp: f.stamp,
                                    pose: r.estimate.pose,
                                })
                                .collect()
                        }
                    };
                    let e = trajectory_errors(truth, &est, 0.01, SuccessBounds::default())?;
                    runs.push(Run {
                        layout: layout.name.clone(),
                        objects: layout.set,
                        path: p,
                        seed,
                        update,
                        position_m: e.final_position_error_m,
                        heading_deg: e.final_heading_error_deg,
                        steps_to_converge: e.steps_to_converge,
                        final_pose: est.last().map(|s| s.pose).unwrap_or_default(),
                        command,
                        per_step_position_m: e.per_step.iter().map(|s| s.position_m).collect(),
                        per_step_heading_deg: e.per_step.iter().map(|s| s.heading_deg).collect(),
                    });
                }
                progress.advance(1);
            }
        }
    }
    Ok(ExperimentOutput {
        rows: summarize(&runs),
        runs,
        snapshots,
    })
}

/// Tables I and II from the runs: one row per object set and update model.
#[must_use]
pub fn summarize(runs: &[Run]) -> Vec<Row> {
    let mut rows = Vec::new();
    for set in [ObjectSet::Single, ObjectSet::Pairs, ObjectSet::All] {
        for update in [
            UpdateModel::Position,
            UpdateModel::Class,
            UpdateModel::Glsor3d,
        ] {
            let rs: Vec<&Run> = runs
                .iter()
                .filter(|r| r.objects == set && r.update == update)
                .collect();
            if rs.is_empty() {
                continue;
            }
            let pos = stats(&rs.iter().map(|r| r.position_m).collect::<Vec<_>>());
            let head = stats(&rs.iter().map(|r| r.heading_deg).collect::<Vec<_>>());
            let ok = rs
                .iter()
                .filter(|r| r.position_m <= 0.3 && r.heading_deg <= 10.0)
                .count();
            let conv: Vec<f64> = rs
                .iter()
                .filter_map(|r| r.steps_to_converge.map(|s| s as f64))
                .collect();
            rows.push(Row {
                objects: set,
                update,
                runs: rs.len(),
                mean_position_m: pos.mean,
                median_position_m: pos.median,
                mean_heading_deg: head.mean,
                median_heading_deg: head.median,
                success_rate: ok as f64 / rs.len() as f64,
                median_steps_to_converge: (!conv.is_empty()).then(|| stats(&conv).median),
            });
        }
    }
    rows
}
