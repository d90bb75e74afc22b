//! The kidnapped-robot experiment: localize from a uniform start until converged, then carry the
//! robot elsewhere along its path — ground truth and observations jump, odometry does not — and
//! measure whether and how fast the filter re-converges (augmented MCL with observation
//! seeding, `objloc_pf::augmented_mcl`), and whether its failure flag (`objloc_pf::health`)
//! rose while it was lost and stayed down while it was localized.
//!
//! Each trial is a thin loop over one `Localizer`. With an output directory, each trial's
//! inputs are written as a dataset (`datasets/trial-NN`: the odometry the filter was fed, the
//! frames it saw, the truth) with the trial's configuration (`configs/kidnap.toml`), and the
//! trial records the `objloc localize` command that replays it to the same final pose, bit
//! for bit (the filter is fed each odometry pose as the TUM file stores it).

use crate::summary::stats;
use crate::trajectory_error::{StepError, SuccessBounds};
use objloc_core::Se2;
use objloc_core::dataset::{Dataset, Frame};
use objloc_core::rng::{label, stream};
use objloc_core::tum::{StampedPose, as_read_back};
use objloc_localizer::{
    Evidence, Localizer, LocalizerConfig, LocalizerError, LocalizerEstimate, MapBundle,
    ObjectUpdate,
};
use objloc_pf::FilterConfig;
use objloc_sim::World;
use rand::RngExt;
use serde::Serialize;
use std::path::Path;

/// Settings of the experiment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KidnapConfig {
    /// Independent trials (a simulated run, a kidnap step and a jump each).
    pub trials: usize,
    /// Particles J.
    pub particles: usize,
    /// Seed of every draw.
    pub seed: u64,
    /// The world's path is driven this many times in a row, so there is road after the kidnap.
    pub laps: usize,
    /// N: the filter must re-converge within this many steps after the kidnap.
    pub recovery_window: usize,
    /// Converged means within the bounds for this many consecutive steps.
    pub settle_steps: usize,
    /// The kidnap happens this many steps (drawn uniformly in the range) after convergence.
    pub delay_steps: [usize; 2],
    /// The robot is carried at least this far (metres).
    pub min_jump_m: f64,
    /// What counts as localized: 0.3 m and 10°.
    pub bounds: SuccessBounds,
}

impl KidnapConfig {
    /// The full experiment: 40 trials of the filter's default J (2000) particles.
    #[must_use]
    pub fn full(seed: u64) -> Self {
        KidnapConfig {
            trials: 40,
            particles: FilterConfig::default().particles,
            seed,
            laps: 3,
            recovery_window: 60,
            settle_steps: 3,
            delay_steps: [5, 20],
            min_jump_m: 2.0,
            bounds: SuccessBounds::default(),
        }
    }

    /// Ten trials: well under a minute in a release build.
    #[must_use]
    pub fn quick(seed: u64) -> Self {
        KidnapConfig {
            trials: 10,
            ..KidnapConfig::full(seed)
        }
    }
}

/// One trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KidnapTrial {
    /// Step at which the filter first converged from its uniform start (`None`: never, and the
    /// trial was not kidnapped).
    pub converged_at: Option<usize>,
    /// Step of the kidnap.
    pub kidnap_step: Option<usize>,
    /// How far the robot was carried (metres) and turned (degrees).
    pub jump_m: f64,
    /// How far the robot was turned (degrees).
    pub jump_deg: f64,
    /// Steps from the kidnap until the start of the first converged stretch, if within N.
    pub steps_to_recover: Option<usize>,
    /// Steps from the kidnap until the failure flag first rose, if within N.
    pub steps_to_flag: Option<usize>,
    /// Steps after the first convergence at which the filter was localized.
    pub localized_steps: usize,
    /// Of those, steps with the failure flag up.
    pub false_alarms: usize,
    /// Steps after the kidnap at which the filter was not localized.
    pub lost_steps: usize,
    /// Of those, steps with the failure flag down.
    pub missed_alarms: usize,
    /// Steps the filter took in the trial.
    pub steps: usize,
    /// The estimate at the last step.
    pub final_pose: Se2,
    /// The `objloc localize` command that replays the trial to the same final pose, bit for
    /// bit, run in the output directory (with one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub command: Option<String>,
}

/// The experiment's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KidnapResult {
    /// The settings.
    pub config: KidnapConfig,
    /// Trials run.
    pub trials: usize,
    /// Trials that converged before the kidnap and were kidnapped.
    pub kidnapped: usize,
    /// Share of kidnapped trials that re-converged within N steps.
    pub success_rate: f64,
    /// Median steps to re-converge over the successful trials.
    pub median_steps_to_recover: Option<f64>,
    /// Median steps to the first convergence from the uniform start.
    pub median_steps_to_converge: Option<f64>,
    /// Share of kidnapped trials whose failure flag rose within N steps of the kidnap.
    pub detection_rate: f64,
    /// Median steps from the kidnap to the flag, over the detected kidnaps.
    pub median_steps_to_flag: Option<f64>,
    /// Share of localized steps with the flag up.
    pub false_alarm_rate: f64,
    /// Share of lost steps after a kidnap with the flag down.
    pub missed_alarm_rate: f64,
    /// Every trial.
    pub runs: Vec<KidnapTrial>,
}

/// Why the experiment cannot run.
#[derive(Debug, thiserror::Error)]
pub enum KidnapError {
    /// The world cannot be simulated.
    #[error(transparent)]
    Simulate(#[from] objloc_sim::simulate::SimulateError),
    /// The localizer refused the map (no free space for its uniform start) or an input.
    #[error(transparent)]
    Localizer(#[from] LocalizerError),
    /// A trial's dataset or configuration could not be written.
    #[error(transparent)]
    Write(#[from] objloc_core::FormatError),
}

/// Runs `cfg.trials` kidnaps in `world` with the filter settings `filter` (its `particles` is
/// replaced by `cfg.particles`); with `out`, writes what reproduces each trial there (module
/// docs).
///
/// Tells `progress` as each trial is done.
pub fn run_kidnap(
    world: &World,
    filter: FilterConfig,
    cfg: &KidnapConfig,
    out: Option<&Path>,
    progress: &dyn objloc_core::progress::Progress,
) -> Result<KidnapResult, KidnapError> {
    let mut looped = world.clone();
    looped.path.waypoints = world.path.waypoints.repeat(cfg.laps.max(1));
    let fc = FilterConfig {
        particles: cfg.particles,
        odometry: world.odometry,
        ..filter
    };
    if let Some(dir) = out {
        let path = dir.join(CONFIG_FILE);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| objloc_core::FormatError::io(parent, e))?;
        }
        objloc_core::error::write_atomic(&path, localizer_config(fc).to_toml().as_bytes())?;
    }
    progress.start(cfg.trials, "kidnap trials");
    let runs = (0..cfg.trials)
        .map(|t| {
            let mut rng = stream(cfg.seed, &[label::EXPERIMENT, t as u64]);
            let ds = objloc_sim::simulate(&looped, rng.random())?;
            let (mut trial, fed) = run_trial(&ds, fc, cfg, &mut rng)?;
            if let Some(dir) = out {
                let name = format!("trial-{t:02}");
                fed.dataset.save(&dir.join("datasets").join(&name))?;
                trial.command = Some(format!(
                    "objloc localize --dataset datasets/{name} --config {CONFIG_FILE} --seed {} \
                     --out {name}.tum",
                    fed.seed
                ));
            }
            progress.advance(1);
            Ok(trial)
        })
        .collect::<Result<Vec<_>, KidnapError>>()?;
    Ok(summarize(cfg, runs))
}

/// The error of the estimate against `truth`.
fn error_of(estimate: &LocalizerEstimate, truth: &Se2) -> StepError {
    StepError {
        stamp: 0.0,
        position_m: estimate.pose.distance(truth),
        heading_deg: estimate.pose.heading_error(truth).to_degrees(),
    }
}

/// The configuration every trial runs, relative to the output directory.
pub const CONFIG_FILE: &str = "configs/kidnap.toml";

/// What a trial fed its Localizer: the dataset `objloc localize` replays, and the seed.
struct Fed {
    dataset: Dataset,
    seed: u64,
}

/// The Localizer of a trial: the filter `fc`, the position-only update on object evidence.
fn localizer_config(fc: FilterConfig) -> LocalizerConfig {
    let mut lc = LocalizerConfig {
        evidence: Evidence::Objects,
        filter: fc,
        ..LocalizerConfig::default()
    };
    lc.objects.update = ObjectUpdate::Position;
    lc
}

/// One trial on a simulated run `ds`: converge, kidnap, recover; and what it fed the filter.
fn run_trial(
    ds: &Dataset,
    fc: FilterConfig,
    cfg: &KidnapConfig,
    rng: &mut objloc_core::rng::Rng,
) -> Result<(KidnapTrial, Fed), KidnapError> {
    let truth: Vec<Se2> = ds
        .ground_truth
        .as_ref()
        .map(|g| g.iter().map(|p| p.pose).collect())
        .unwrap_or_default();
    let map = MapBundle::objects(ds.map.clone());
    let seed = rng.random();
    let mut loc = Localizer::new(map, localizer_config(fc), seed)?;
    let mut fed = Fed {
        dataset: Dataset {
            frames: Vec::new(),
            odometry: Vec::new(),
            ground_truth: Some(Vec::new()),
            ..ds.clone()
        },
        seed,
    };
    // One step per frame on a clock of its own: the kidnap breaks the dataset's stamps.
    let mut clock = 0.0;
    let mut last_pose = None;
    let mut step = |loc: &mut Localizer, odometry: Se2, frame: usize| {
        clock += 1.0;
        let stamped = StampedPose {
            stamp: clock,
            pose: odometry,
        };
        let d = &mut fed.dataset;
        d.odometry.push(stamped);
        d.frames.push(Frame {
            stamp: clock,
            objects: ds.frames[frame].objects.clone(),
        });
        if let Some(g) = &mut d.ground_truth {
            g.push(StampedPose {
                stamp: clock,
                pose: truth[frame],
            });
        }
        // The pose as the trial's odometry.tum gives it back: `objloc localize` replays it.
        loc.odometry(clock, as_read_back(stamped).pose)?;
        let r = loc.observations(clock, &ds.frames[frame].objects);
        if let Ok(e) = &r {
            last_pose = Some(e.pose);
        }
        r
    };
    let mut trial = KidnapTrial {
        converged_at: None,
        kidnap_step: None,
        jump_m: 0.0,
        jump_deg: 0.0,
        steps_to_recover: None,
        steps_to_flag: None,
        localized_steps: 0,
        false_alarms: 0,
        lost_steps: 0,
        missed_alarms: 0,
        steps: 0,
        final_pose: Se2::default(),
        command: None,
    };
    let settle = cfg.settle_steps.max(1);
    let mut streak = 0;
    let mut kidnap_at = None;
    let mut t = 0;
    // Phase 1: from the uniform start to the kidnap.
    while t < truth.len() && kidnap_at.is_none_or(|k| t < k) {
        let r = step(&mut loc, ds.odometry[t].pose, t)?;
        let localized = cfg.bounds.holds(&error_of(&r, &truth[t]));
        streak = if localized { streak + 1 } else { 0 };
        if trial.converged_at.is_none() && streak == settle {
            trial.converged_at = Some(t + 1 - settle);
            let [lo, hi] = cfg.delay_steps;
            kidnap_at = Some(t + 1 + rng.random_range(lo..=hi.max(lo)));
        }
        if trial.converged_at.is_some() {
            count_alarm(&mut trial, localized, r.health.failure, false);
        }
        t += 1;
    }
    let Some(k) = kidnap_at.filter(|&k| k == t) else {
        return Ok(finish(trial, last_pose, fed));
    };
    // Phase 2: the robot is carried `d` steps ahead along its path.
    let last = truth.len().saturating_sub(cfg.recovery_window + settle);
    let jumps: Vec<usize> = (k + 1..last)
        .filter(|&i| truth[k].distance(&truth[i]) >= cfg.min_jump_m)
        .collect();
    if jumps.is_empty() {
        return Ok(finish(trial, last_pose, fed));
    }
    let src0 = jumps[rng.random_range(0..jumps.len())];
    trial.kidnap_step = Some(k);
    trial.jump_m = truth[k].distance(&truth[src0]);
    trial.jump_deg = truth[k].heading_error(&truth[src0]).to_degrees();
    // Odometry goes on as if the robot had driven its usual step k−1 → k, then the increments
    // of the road it is now on.
    let mut odometry = ds.odometry[k].pose;
    streak = 0;
    for s in 0..cfg.recovery_window + settle {
        let src = src0 + s;
        if s > 0 {
            odometry = odometry * ds.odometry[src - 1].pose.between(&ds.odometry[src].pose);
        }
        let r = step(&mut loc, odometry, src)?;
        let localized = cfg.bounds.holds(&error_of(&r, &truth[src]));
        if r.health.failure && trial.steps_to_flag.is_none() && s < cfg.recovery_window {
            trial.steps_to_flag = Some(s);
        }
        streak = if localized { streak + 1 } else { 0 };
        if trial.steps_to_recover.is_none()
            && streak == settle
            && s + 1 - settle < cfg.recovery_window
        {
            trial.steps_to_recover = Some(s + 1 - settle);
        }
        count_alarm(&mut trial, localized, r.health.failure, true);
    }
    Ok(finish(trial, last_pose, fed))
}

/// The trial with its last estimate and step count, and what it fed.
fn finish(mut trial: KidnapTrial, last: Option<Se2>, fed: Fed) -> (KidnapTrial, Fed) {
    trial.steps = fed.dataset.len();
    trial.final_pose = last.unwrap_or_default();
    (trial, fed)
}

/// Counts a false alarm (localized, flag up) or, after the kidnap, a missed one (lost, flag down).
fn count_alarm(trial: &mut KidnapTrial, localized: bool, flag: bool, after_kidnap: bool) {
    if localized {
        trial.localized_steps += 1;
        trial.false_alarms += usize::from(flag);
    } else if after_kidnap {
        trial.lost_steps += 1;
        trial.missed_alarms += usize::from(!flag);
    }
}

/// The experiment's figures from its trials.
fn summarize(cfg: &KidnapConfig, runs: Vec<KidnapTrial>) -> KidnapResult {
    let kidnapped: Vec<&KidnapTrial> = runs.iter().filter(|r| r.kidnap_step.is_some()).collect();
    let share = |n: usize, of: usize| if of == 0 { 0.0 } else { n as f64 / of as f64 };
    let median = |v: Vec<f64>| {
        let s = stats(&v);
        (s.count > 0).then_some(s.median)
    };
    let recovered: Vec<f64> = kidnapped
        .iter()
        .filter_map(|r| r.steps_to_recover.map(|s| s as f64))
        .collect();
    let flagged: Vec<f64> = kidnapped
        .iter()
        .filter_map(|r| r.steps_to_flag.map(|s| s as f64))
        .collect();
    let sum = |f: fn(&KidnapTrial) -> usize| runs.iter().map(f).sum::<usize>();
    KidnapResult {
        config: *cfg,
        trials: runs.len(),
        kidnapped: kidnapped.len(),
        success_rate: share(recovered.len(), kidnapped.len()),
        median_steps_to_recover: median(recovered),
        median_steps_to_converge: median(
            runs.iter()
                .filter_map(|r| r.converged_at.map(|s| s as f64))
                .collect(),
        ),
        detection_rate: share(flagged.len(), kidnapped.len()),
        median_steps_to_flag: median(flagged),
        false_alarm_rate: share(sum(|r| r.false_alarms), sum(|r| r.localized_steps)),
        missed_alarm_rate: share(sum(|r| r.missed_alarms), sum(|r| r.lost_steps)),
        runs,
    }
}
