//! The hybrid-map paper's Table 4 protocol on real scan pairs: align scan j onto scan i from a
//! start perturbed uniformly within ±max_init_xy_m and ±max_init_theta_deg of the reference
//! relative pose (inverse(corrected_i) ∘ corrected_j); error = inverse(reference) ∘ estimate;
//! success = error under 0.1 m and 2° (the criterion of `shared/data/laser/README.md`).

use crate::carmen::CarmenLog;
use crate::scan::Scan;
use crate::trials::Trial;
use objloc_core::Se2;
use objloc_core::rng::{label, stream};
use rand::RngExt;
use serde::Serialize;
use std::time::Instant;

pub use crate::methods::Method;

/// How scan pairs are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Pairs {
    /// (i, i + 1) with i uniform.
    Consecutive,
}

/// Parameters of [`run_table4`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table4Config {
    /// Number of trials (the paper: 500; the README's reference: 200).
    pub trials: usize,
    /// Largest initial translation error per axis (metres).
    pub max_init_xy_m: f64,
    /// Largest initial rotation error (degrees).
    pub max_init_theta_deg: f64,
    /// Matchers to run.
    pub methods: Vec<Method>,
    /// Seed of the trial and matcher streams.
    pub seed: u64,
    /// Pair selection.
    pub pairs: Pairs,
}

impl Default for Table4Config {
    fn default() -> Self {
        Table4Config {
            trials: 200,
            max_init_xy_m: 0.4,
            max_init_theta_deg: 45.0,
            methods: Method::ALL.to_vec(),
            seed: 1,
            pairs: Pairs::Consecutive,
        }
    }
}

/// One table row: a method on a log.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Log name.
    pub log: String,
    /// Method name.
    pub method: String,
    /// Trials run.
    pub trials: usize,
    /// Share of trials with error under 0.1 m and 2°.
    pub success_rate: f64,
    /// Median translation error (metres).
    pub median_translation_m: f64,
    /// Median rotation error (degrees).
    pub median_rotation_deg: f64,
    /// Mean error in x, y (metres) and θ (degrees), the paper's μ.
    pub mean_x_m: f64,
    /// See `mean_x_m`.
    pub mean_y_m: f64,
    /// See `mean_x_m`.
    pub mean_theta_deg: f64,
    /// Standard deviation of the x error (metres), the paper's σ.
    pub std_x_m: f64,
    /// Standard deviation of the y error (metres).
    pub std_y_m: f64,
    /// Standard deviation of the θ error (degrees).
    pub std_theta_deg: f64,
    /// σ of x, y (metres) and θ (degrees) over the successful trials only: the spread of a
    /// converged match, which the σ over all trials hides under a few gross failures (one
    /// 180° flip adds ~13° to σθ at 200 trials). NaN without successes.
    pub success_std: [f64; 3],
    /// Mean wall time per alignment (milliseconds, one thread).
    pub ms_per_match: f64,
}

impl std::fmt::Display for Row {
    /// One line: log, method, trials, success, medians, σ, ms per match.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:6} {:20} {:4} ok {:5.1} %  median {:6.3} m {:6.2}°  σ ({:.3} m, {:.3} m, {:.2}°), successes ({:.3} m, {:.3} m, {:.2}°)  {:7.2} ms",
            self.log,
            self.method,
            self.trials,
            100.0 * self.success_rate,
            self.median_translation_m,
            self.median_rotation_deg,
            self.std_x_m,
            self.std_y_m,
            self.std_theta_deg,
            self.success_std[0],
            self.success_std[1],
            self.success_std[2],
            self.ms_per_match
        )
    }
}

/// The scans of a log kept as the README says (0.05 m < r < 30 m), and their laser poses.
#[must_use]
pub fn scans_of(log: &CarmenLog) -> (Vec<Scan>, Vec<Se2>) {
    let max = 30.0f64.min(log.max_range_m);
    log.scans
        .iter()
        .map(|s| {
            (
                Scan::from_range_scan(&s.to_range_scan(0.05, max)),
                s.laser_pose,
            )
        })
        .unzip()
}

/// Random consecutive-pair trials with uniform perturbations, as in the README's reference.
#[must_use]
pub fn generate_trials(log: &str, poses: &[Se2], config: &Table4Config) -> Vec<Trial> {
    if poses.len() < 2 {
        return Vec::new();
    }
    (0..config.trials)
        .map(|t| {
            let mut rng = stream(config.seed, &[label::EXPERIMENT, t as u64]);
            let i = rng.random_range(0..poses.len() - 1);
            let (xy, th) = (config.max_init_xy_m, config.max_init_theta_deg.to_radians());
            let perturbation = Se2::new(
                rng.random_range(-xy..=xy),
                rng.random_range(-xy..=xy),
                rng.random_range(-th..=th),
            );
            let reference = poses[i].between(&poses[i + 1]);
            Trial {
                log: log.into(),
                k: 1,
                trial: t,
                i,
                j: i + 1,
                reference,
                perturbation,
                initial: reference * perturbation,
            }
        })
        .collect()
}

/// Runs the paper's Table 4 protocol on `config.trials` random pairs of one log.
#[must_use]
pub fn run_table4(log: &str, scans: &[Scan], poses: &[Se2], config: &Table4Config) -> Vec<Row> {
    run_table4_with(log, scans, poses, config, &objloc_core::progress::Silent)
}

/// [`run_table4`], telling `progress` as each (method, trial) alignment is done.
#[must_use]
pub fn run_table4_with(
    log: &str,
    scans: &[Scan],
    poses: &[Se2],
    config: &Table4Config,
    progress: &dyn objloc_core::progress::Progress,
) -> Vec<Row> {
    run_trials(
        log,
        scans,
        &generate_trials(log, poses, config),
        &config.methods,
        config.seed,
        progress,
    )
}

/// Runs given trials (e.g. from [`crate::trials::load_trials`], filtered to one log); trials
/// whose indices fall outside `scans` are skipped.
///
/// Tells `progress` as each (method, trial) alignment is done.
#[must_use]
pub fn run_trials(
    log: &str,
    scans: &[Scan],
    trials: &[Trial],
    methods: &[Method],
    seed: u64,
    progress: &dyn objloc_core::progress::Progress,
) -> Vec<Row> {
    let valid = trials
        .iter()
        .filter(|t| t.i < scans.len() && t.j < scans.len());
    progress.start(methods.len() * valid.count(), "alignments (method × trial)");
    methods
        .iter()
        .map(|m| run_method(log, scans, trials, *m, seed, progress))
        .collect()
}

/// One method over all trials.
fn run_method(
    log: &str,
    scans: &[Scan],
    trials: &[Trial],
    method: Method,
    seed: u64,
    progress: &dyn objloc_core::progress::Progress,
) -> Row {
    let matcher = method.matcher();
    let (mut errors, mut seconds) = (Vec::new(), 0.0);
    for t in trials
        .iter()
        .filter(|t| t.i < scans.len() && t.j < scans.len())
    {
        let mut rng = stream(seed, &[label::MATCHER, t.trial as u64]);
        let start = if method == Method::IcpAtReference {
            t.reference
        } else {
            t.initial
        };
        let clock = Instant::now();
        let result = matcher.align(&scans[t.i], &scans[t.j], start, &mut rng);
        seconds += clock.elapsed().as_secs_f64();
        errors.push(t.reference.between(&result.pose));
        progress.advance(1);
    }
    summarize(log, &method.name(), &errors, seconds)
}

/// Table 4's success: error under 0.1 m and 2°.
fn is_success(e: &Se2) -> bool {
    e.x.hypot(e.y) < 0.1 && e.theta.abs().to_degrees() < 2.0
}

/// Row statistics of error poses.
fn summarize(log: &str, method: &str, errors: &[Se2], seconds: f64) -> Row {
    let n = errors.len().max(1) as f64;
    let ok = errors.iter().filter(|e| is_success(e)).count();
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            f64::NAN
        } else if v.len() % 2 == 1 {
            v[v.len() / 2]
        } else {
            0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2])
        }
    };
    let mean_std = |v: Vec<f64>| {
        let m = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        (m, var.sqrt())
    };
    let (mx, sx) = mean_std(errors.iter().map(|e| e.x).collect());
    let (my, sy) = mean_std(errors.iter().map(|e| e.y).collect());
    let (mt, st) = mean_std(errors.iter().map(|e| e.theta.to_degrees()).collect());
    let good: Vec<&Se2> = errors.iter().filter(|e| is_success(e)).collect();
    let std_of = |f: &dyn Fn(&Se2) -> f64| {
        let k = good.len() as f64;
        let m = good.iter().map(|e| f(e)).sum::<f64>() / k;
        (good.iter().map(|e| (f(e) - m).powi(2)).sum::<f64>() / (k - 1.0).max(1.0)).sqrt()
    };
    let success_std = [
        std_of(&|e| e.x),
        std_of(&|e| e.y),
        std_of(&|e| e.theta.to_degrees()),
    ];
    Row {
        log: log.into(),
        method: method.into(),
        trials: errors.len(),
        success_rate: ok as f64 / n,
        median_translation_m: median(errors.iter().map(|e| e.x.hypot(e.y)).collect()),
        median_rotation_deg: median(errors.iter().map(|e| e.theta.abs().to_degrees()).collect()),
        mean_x_m: mx,
        mean_y_m: my,
        mean_theta_deg: mt,
        std_x_m: sx,
        std_y_m: sy,
        std_theta_deg: st,
        success_std,
        ms_per_match: 1000.0 * seconds / n,
    }
}
