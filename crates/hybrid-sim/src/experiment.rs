//! The experiments of Sec. 5 of the hybrid-map paper in simulation: build the map of the home
//! or office environment, then localize from random test positions (static scenes, or dynamic
//! ones with people walking around and some objects removed), and measure the errors of the
//! pose relative to the chosen node, as Fig. 20 and 26 do.
//!
//! Success is ours to define (the paper reports only errors): **strict** = the chosen node's
//! boundary (3.5 m) contains the robot and the error is under 0.1 m and 2°; **loose** = the
//! same node condition with 0.25 m and 5°. Errors are |Δx|, |Δy| (mm) and |Δθ| (deg) in the
//! chosen node's frame, over every test position that got a pose; positions where nothing
//! was recognized count as failures of both rates.

use crate::environments::{Environment, HybridWorld, world};
use crate::experiment_trials::trial_observation;
use crate::experiment_trials::{TrialInput, TrialRecord, run_trials};
use crate::features::{FeatureConfig, FeatureObject, sample_feature_objects, wall_clutter};
use crate::map_builder::{BuildConfig, build_hybrid_map};
use objloc_core::Se2;
use objloc_hybrid::localize::{HybridResult, localize};
use objloc_hybrid::localize::{LocalizeConfig, SsmPreset};
use objloc_hybrid::topological_map::HybridMap;
use objloc_localizer::{LocalizerConfig, LocalizerError};
use serde::Serialize;

/// Everything an experiment run depends on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HybridExperimentConfig {
    /// Home or office.
    pub env: Environment,
    /// People and removed objects at test time.
    pub dynamic: bool,
    /// Test positions (the paper: 150 home, 220 office).
    pub positions: usize,
    /// Seed of everything.
    pub seed: u64,
    /// The fine pose's SSM.
    pub ssm: SsmPreset,
    /// People walking around in dynamic scenes.
    pub people: usize,
    /// Probability that a landmark is removed at test time in dynamic scenes.
    pub removal_probability: f64,
    /// Background clutter features on the walls.
    pub clutter_features: usize,
    /// [`LocalizeConfig::min_inlier_share`].
    pub min_inlier_share: f64,
}

impl HybridExperimentConfig {
    /// The Localizer's configuration each test position runs with: the `objloc` preset with
    /// this experiment's fine-pose settings in `[place]`.
    #[must_use]
    pub fn localizer_config(&self) -> LocalizerConfig {
        let mut loc = LocalizerConfig::default();
        loc.place.ssm = self.ssm;
        loc.place.min_inlier_share = self.min_inlier_share;
        loc
    }

    /// The defaults for `env`; `quick` uses 30 positions instead of the paper's count.
    #[must_use]
    pub fn new(env: Environment, dynamic: bool, quick: bool, seed: u64) -> Self {
        HybridExperimentConfig {
            env,
            dynamic,
            positions: if quick { 30 } else { env.paper_positions() },
            seed,
            ssm: SsmPreset::Tuned,
            people: match env {
                Environment::Home => 4,
                Environment::Office => 8,
            },
            removal_probability: 0.25,
            clutter_features: 200,
            min_inlier_share: 0.3,
        }
    }
}

/// Error of one arc's alignment against the truth (Table 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AlignmentError {
    /// Node indices.
    pub from: usize,
    /// Node indices.
    pub to: usize,
    /// Error in x, y (mm) and θ (deg).
    pub error: [f64; 3],
}

/// The summary of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExperimentResult {
    /// The configuration.
    pub config: HybridExperimentConfig,
    /// Test positions.
    pub trials: usize,
    /// Positions that got a pose.
    pub localized: usize,
    /// Mean |Δx| (mm).
    pub mean_abs_x_mm: f64,
    /// Mean |Δy| (mm).
    pub mean_abs_y_mm: f64,
    /// Mean |Δθ| (deg).
    pub mean_abs_theta_deg: f64,
    /// Median |Δx| (mm).
    pub median_abs_x_mm: f64,
    /// Median |Δy| (mm).
    pub median_abs_y_mm: f64,
    /// Median |Δθ| (deg).
    pub median_abs_theta_deg: f64,
    /// Strict success (right node, < 0.1 m and < 2°).
    pub success_rate: f64,
    /// Loose success (right node, < 0.25 m and < 5°).
    pub success_rate_loose: f64,
    /// Share of positions where the chosen node's boundary contains the robot.
    pub correct_node_rate: f64,
    /// Share of localized positions that fell back to a coarse pose.
    pub fallback_rate: f64,
    /// Mean wall time of `localize` (ms).
    pub ms_per_localization: f64,
    /// Mean time per stage (ms): recognition, coarse, fine.
    pub ms_per_stage: [f64; 3],
    /// Node alignment errors.
    pub alignment: Vec<AlignmentError>,
    /// Every trial.
    pub per_trial: Vec<TrialRecord>,
}

/// What the figures need besides the summary.
#[derive(Debug, Clone)]
pub struct ExperimentArtifacts {
    /// The environment.
    pub world: HybridWorld,
    /// The map built.
    pub map: HybridMap,
    /// The landmark features (and clutter).
    pub objects: Vec<FeatureObject>,
    /// How the map was built (its sensor is the test sensor too).
    pub build: BuildConfig,
    /// What each test position localized from, in trial order.
    pub inputs: Vec<TrialInput>,
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    match s.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => s[n / 2],
        n => 0.5 * (s[n / 2 - 1] + s[n / 2]),
    }
}

/// Builds the map of `cfg.env` and localizes from `cfg.positions` random test positions
/// ([`HybridExperimentConfig::new`] gives the paper's protocol). Tells `progress` as each test position
/// is localized.
///
/// # Errors
/// [`LocalizerError`] when the Localizer refuses the map or an observation.
pub fn run_experiment(
    cfg: &HybridExperimentConfig,
    progress: &dyn objloc_core::progress::Progress,
) -> Result<(ExperimentResult, ExperimentArtifacts), LocalizerError> {
    let w = world(cfg.env);
    let mut objects =
        sample_feature_objects(&w.scene, &w.landmarks, &FeatureConfig::default(), cfg.seed);
    objects.push(wall_clutter(&w.scene, cfg.clutter_features, cfg.seed));
    let build = BuildConfig {
        arcs: Some(w.arcs.clone()),
        ..BuildConfig::default()
    };
    let map = build_hybrid_map(&w.scene, &w.node_poses, &objects, &build, cfg.seed);
    let alignment = map
        .arcs
        .iter()
        .map(|a| {
            let truth = w.node_poses[a.from].between(&w.node_poses[a.to]);
            let e = truth.between(&a.transform);
            AlignmentError {
                from: a.from,
                to: a.to,
                error: [
                    1e3 * (a.transform.x - truth.x),
                    1e3 * (a.transform.y - truth.y),
                    e.theta.to_degrees(),
                ],
            }
        })
        .collect();
    let (records, inputs) = run_trials(
        &w,
        &map,
        &objects,
        &cfg.localizer_config(),
        &build,
        cfg,
        progress,
    )?;
    let result = summarize(cfg, records, alignment);
    Ok((
        result,
        ExperimentArtifacts {
            world: w,
            map,
            objects,
            build,
            inputs,
        },
    ))
}

fn summarize(
    cfg: &HybridExperimentConfig,
    records: Vec<TrialRecord>,
    alignment: Vec<AlignmentError>,
) -> ExperimentResult {
    let got: Vec<&TrialRecord> = records.iter().filter(|r| r.node.is_some()).collect();
    let col = |f: &dyn Fn(&TrialRecord) -> f64| got.iter().map(|r| f(r)).collect::<Vec<f64>>();
    let (ex, ey, et) = (
        col(&|r| r.error[0].abs()),
        col(&|r| r.error[1].abs()),
        col(&|r| r.error[2].abs()),
    );
    let n = records.len().max(1) as f64;
    let share =
        |f: &dyn Fn(&TrialRecord) -> bool| records.iter().filter(|r| f(r)).count() as f64 / n;
    let ok = |r: &TrialRecord, m: f64, d: f64| {
        r.correct_node && r.error[0].hypot(r.error[1]) < m && r.error[2].abs() < d
    };
    let stage = |i: usize| mean(&col(&|r| r.stage_ms[i]));
    ExperimentResult {
        config: *cfg,
        trials: records.len(),
        localized: got.len(),
        mean_abs_x_mm: mean(&ex),
        mean_abs_y_mm: mean(&ey),
        mean_abs_theta_deg: mean(&et),
        median_abs_x_mm: median(&ex),
        median_abs_y_mm: median(&ey),
        median_abs_theta_deg: median(&et),
        success_rate: share(&|r| ok(r, 100.0, 2.0)),
        success_rate_loose: share(&|r| ok(r, 250.0, 5.0)),
        correct_node_rate: share(&|r| r.correct_node),
        fallback_rate: got.iter().filter(|r| r.fell_back).count() as f64 / got.len().max(1) as f64,
        ms_per_localization: mean(&col(&|r| r.ms)),
        ms_per_stage: [stage(0), stage(1), stage(2)],
        alignment,
        per_trial: records,
    }
}

/// The localization Fig. 16 shows: the first test position with the most candidate nodes
/// among the first ten, localized again with its samples traced. Returns the true pose and the
/// traced result, or `None` when that position gets no pose.
#[must_use]
pub fn traced_trial(
    result: &ExperimentResult,
    art: &ExperimentArtifacts,
) -> Option<(Se2, HybridResult)> {
    let pick = (0..result.per_trial.len().min(10))
        .max_by_key(|&t| (result.per_trial[t].candidates, usize::MAX - t))
        .unwrap_or(0);
    let (truth, obs, seed) =
        trial_observation(&art.world, &art.objects, &art.build, &result.config, pick);
    let loc = LocalizeConfig {
        trace: true,
        min_inlier_share: result.config.min_inlier_share,
        ..LocalizeConfig::with_preset(result.config.ssm)
    };
    localize(&art.map, &obs, &loc, seed)
        .ok()
        .map(|traced| (truth, traced))
}
