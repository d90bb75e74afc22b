//! The particle filter of GLSOR-3D (Sec. II-B): predict by odometry, update by the objects seen,
//! resample, estimate.

use crate::anchor_estimate::{Estimate, EstimateConfig, estimate_pose};
use crate::augmented_mcl::{LikelihoodAverages, RecoveryConfig};
use crate::detection_covariance::PositionCovariance;
use crate::free_space::FreeSpace;
use crate::global_initialization::{InitError, draw_free_pose, draw_uniform, initialize_uniform};
use crate::health::{Health, HealthConfig, HealthMonitor};
use crate::kld_sampling::{KldConfig, grow_for_injections, resample_kld};
use crate::landmark_index::LandmarkIndex;
use crate::landmark_likelihood::Appearance;
use crate::object_update::{ObjectUpdateConfig, Observed, UpdateOutcome, update_weights_observed};
use crate::observation_seeding::seed_from_observations;
use crate::particles::Particles;
use crate::prediction::predict;
use crate::resampling::{comb_offset, resample_if_needed, resample_systematic_count};
use objloc_core::Se2;
use objloc_core::dataset::Dataset;
use objloc_core::object_map::ObjectMap;
use objloc_core::odometry::OdometryNoise;
use objloc_core::rng::{label, stream};
use rand::RngExt;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A step with no object observations (another sensor's).
const NOTHING_OBSERVED: Observed<'static> = Observed {
    positions: &[],
    covariances: &[],
    ground_points: &[],
    appearance: &Appearance::None,
    walls: None,
};

/// Every setting of the filter, with the paper's values as defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FilterConfig {
    /// Number of particles J (2000 in GLSOR-3D).
    pub particles: usize,
    /// Particles per m² of free space at the uniform start, when global localization needs
    /// more than `J` to begin with: the first scan can only pick the truth out if some
    /// particle starts near it, which 2000 particles over hundreds of m² and 2π rarely do
    /// (Fox 2003 and ROS AMCL start with their maximum count and shrink). The start draws
    /// `max(J, density · area)` particles (at most [`MAX_START_PARTICLES`]) and the first
    /// resampling draws `J` of them (or the KLD sample size); `None`: start with `J`.
    pub start_density: Option<f64>,
    /// The motion model's α1..α4.
    pub odometry: OdometryNoise,
    /// The object update.
    pub update: ObjectUpdateConfig,
    /// Resample when the effective sample size is below this share of J.
    pub resample_threshold: f64,
    /// The anchor estimate.
    pub estimate: EstimateConfig,
    /// Augmented-MCL recovery with observation-seeded particles; `None` turns it off.
    pub recovery: Option<RecoveryConfig>,
    /// Thresholds of the failure flag.
    pub health: HealthConfig,
    /// KLD-adaptive particle count (Fox 2003): resample every step to the KLD sample size,
    /// starting from `particles`; `None` keeps `J` fixed.
    pub kld: Option<KldConfig>,
    /// The map prior `p(x | m)` (Probabilistic Robotics Sec. 8.3.5): after each update, a
    /// particle where the robot cannot stand — outside the free space `S` (a wall or unknown
    /// cell of the grid, an object's footprint, outside the bounds) — has its weight multiplied
    /// by this factor. 1 turns it off (GLSOR-3D); 0 rules such poses out (unless every particle
    /// is outside, when the weights are left as they are). Odometry carries particles through
    /// walls and furniture where the objects alone cannot tell.
    pub outside_free_space: f64,
}

impl Default for FilterConfig {
    fn default() -> Self {
        FilterConfig {
            particles: 2000,
            start_density: None,
            odometry: OdometryNoise::default(),
            update: ObjectUpdateConfig::default(),
            resample_threshold: 0.5,
            estimate: EstimateConfig::default(),
            recovery: Some(RecoveryConfig::default()),
            health: HealthConfig::default(),
            kld: None,
            outside_free_space: 1.0,
        }
    }
}

/// The most particles a dense start ([`FilterConfig::start_density`]) draws.
pub const MAX_START_PARTICLES: usize = 4_000_000;

/// The particles the uniform start draws: `J`, or with a start density
/// `max(J, density · area)` up to [`MAX_START_PARTICLES`].
#[must_use]
pub fn start_count(cfg: &FilterConfig, free: &FreeSpace) -> usize {
    match cfg.start_density {
        Some(d) if d.is_finite() && d > 0.0 => {
            let n = (d * free.area()).ceil().min(MAX_START_PARTICLES as f64) as usize;
            n.max(cfg.particles)
        }
        _ => cfg.particles,
    }
}

/// What one step did and concluded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepReport {
    /// Step index (0 = the first frame).
    pub step: usize,
    /// The estimate after the update.
    pub estimate: Estimate,
    /// Observations used.
    pub observations: usize,
    /// The update's evidence and degeneracy flag.
    pub update: UpdateOutcome,
    /// Effective sample size after the update, before resampling.
    pub effective_sample_size: f64,
    /// Whether the set was resampled.
    pub resampled: bool,
    /// Particles replaced by recovery (augmented MCL) in this step.
    pub injected: usize,
    /// Whether the estimate can be trusted (the failure flag).
    pub health: Health,
}

/// A running filter over one map.
#[derive(Debug, Clone)]
pub struct ParticleFilter {
    cfg: FilterConfig,
    seed: u64,
    step: usize,
    particles: Particles,
    index: LandmarkIndex,
    free: FreeSpace,
    averages: LikelihoodAverages,
    health: HealthMonitor,
    seeded_initially: bool,
    last_odometry: Option<Se2>,
}

impl ParticleFilter {
    /// A filter with particles spread uniformly over the map's free space.
    pub fn new(map: &ObjectMap, cfg: FilterConfig, seed: u64) -> Result<Self, InitError> {
        Self::with_free_space(map, FreeSpace::new(map), cfg, seed)
    }

    /// A filter with particles spread uniformly over `free` (e.g. [`FreeSpace::with_grid`]),
    /// which recovery also draws its fresh poses from.
    pub fn with_free_space(
        map: &ObjectMap,
        free: FreeSpace,
        cfg: FilterConfig,
        seed: u64,
    ) -> Result<Self, InitError> {
        let particles = initialize_uniform(&free, start_count(&cfg, &free), seed)?;
        let index = LandmarkIndex::new(map, cfg.update.gate_radius());
        Ok(ParticleFilter {
            cfg,
            seed,
            step: 0,
            particles,
            index,
            free,
            averages: LikelihoodAverages::default(),
            health: HealthMonitor::new(cfg.health),
            seeded_initially: false,
            last_odometry: None,
        })
    }

    /// The particles.
    #[must_use]
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// Mutable access, e.g. to inject particles (augmented MCL) or seed them from observations.
    pub fn particles_mut(&mut self) -> &mut Particles {
        &mut self.particles
    }

    /// Makes the position term of Eq. 4 expect each object where its visible surface is
    /// ([`crate::observation_offset`]); `None` goes back to the object centres.
    pub fn set_observation_offsets(
        &mut self,
        offsets: Option<crate::ObservationOffsets>,
    ) -> Result<(), crate::observation_offset::OffsetError> {
        self.index.set_observation_offsets(offsets)
    }

    /// Widens Eq. 4 per object by its extent: `variances[c]` (m², one per class in
    /// `index().classes` order, e.g. `ObservationOffsets::second_moments` of the models'
    /// visible-surface offsets) is added to σ_T² for every object of class `c`
    /// (`object_update::log_position_term_with`). `None` goes back to σ_T alone. Returns false
    /// (and changes nothing) for a table of the wrong length or with a negative or non-finite
    /// variance.
    pub fn set_extent_variances(&mut self, variances: Option<Vec<f64>>) -> bool {
        let u = self.cfg.update;
        let widest = variances
            .as_ref()
            .map_or(0.0, |v| v.iter().copied().fold(0.0, f64::max));
        let extra = u.gate_sigmas
            * ((u.sigma_position * u.sigma_position + widest).sqrt() - u.sigma_position);
        self.index.set_extent_variances(variances, extra)
    }

    /// The map objects as the filter indexes them (class indices follow `index().classes`).
    #[must_use]
    pub fn index(&self) -> &LandmarkIndex {
        &self.index
    }

    /// The free space `S` the filter initializes and recovers in.
    #[must_use]
    pub fn free_space(&self) -> &FreeSpace {
        &self.free
    }

    /// Steps taken so far.
    #[must_use]
    pub fn steps(&self) -> usize {
        self.step
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &FilterConfig {
        &self.cfg
    }

    /// One step: predict by the odometry increment since the previous step (none on the first),
    /// weigh by the observed object positions `T̃_n` and their appearance evidence, estimate,
    /// then resample if the effective sample size is low.
    pub fn step(
        &mut self,
        odometry: Se2,
        positions: &[[f64; 2]],
        appearance: &Appearance,
    ) -> StepReport {
        self.step_with(odometry, positions, appearance, |_| {})
    }

    /// [`Self::step`] with a further measurement update `extra` (e.g. the horizontal scan's,
    /// `scan_likelihood_field`) applied to the weights after the object update, before the
    /// estimate and resampling; recovery still follows the object evidence alone.
    pub fn step_with(
        &mut self,
        odometry: Se2,
        positions: &[[f64; 2]],
        appearance: &Appearance,
        extra: impl FnOnce(&mut Particles),
    ) -> StepReport {
        self.step_with_covariances(odometry, positions, &[], appearance, extra)
    }

    /// [`Self::step_with`] for observations with their own position covariances (robot
    /// frame, one per observation or none; [`crate::detection_covariance`]).
    pub fn step_with_covariances(
        &mut self,
        odometry: Se2,
        positions: &[[f64; 2]],
        covariances: &[PositionCovariance],
        appearance: &Appearance,
        extra: impl FnOnce(&mut Particles),
    ) -> StepReport {
        let observed = Observed {
            positions,
            covariances,
            ground_points: &[],
            appearance,
            walls: None,
        };
        self.step_inner(odometry, observed, extra, true)
    }

    /// [`Self::step_with`] for observations with all they carry ([`Observed`]): covariances,
    /// and the views' floor points weighed against the objects' footprints
    /// ([`Self::set_footprints`], [`crate::footprint_likelihood`]).
    pub fn step_observed(
        &mut self,
        odometry: Se2,
        observed: Observed<'_>,
        extra: impl FnOnce(&mut Particles),
    ) -> StepReport {
        self.step_inner(odometry, observed, extra, true)
    }

    /// Gives each class its footprint (one per class in `index().classes` order, `None` where
    /// a class has none) for Eq. 4 against the footprint ([`crate::footprint_likelihood`]);
    /// `None` goes back to Eq. 4 for every view. Returns false (and changes nothing) for a
    /// table of the wrong length or with a footprint that is not finite.
    pub fn set_footprints(
        &mut self,
        footprints: Option<Vec<Option<crate::footprint_likelihood::Footprint>>>,
    ) -> bool {
        self.index.set_footprints(footprints)
    }

    /// A step on another sensor than the object sensor (a planar scan, say): predict, weigh by
    /// `update` alone, estimate, resample. Since the object sensor did not look, the failure
    /// flag takes no negative evidence from objects the estimate expects in view.
    pub fn step_other_sensor(
        &mut self,
        odometry: Se2,
        update: impl FnOnce(&mut Particles),
    ) -> StepReport {
        self.step_inner(odometry, NOTHING_OBSERVED, update, false)
    }

    /// A step on a planar scan: [`Self::step_other_sensor`] with `weigh` as the update, and
    /// with [`RecoveryConfig::from_scans`] augmented-MCL recovery (Probabilistic Robotics
    /// Table 8.3) driven by the scan's own evidence. `weigh` reweights any particle set by the scan and returns the outcome and the
    /// beams it weighed (the averages track the per-beam geometric mean likelihood).
    ///
    /// With a [`FilterConfig::start_density`], recovery is sensor resetting (Lenser and Veloso
    /// 2000) by importance sampling: as many uniform poses as the dense start drew are weighed
    /// by the scan, and the injected particles are drawn from them by those weights, so they
    /// land where the scan fits the map rather than anywhere; without one they are uniform.
    pub fn step_scan(
        &mut self,
        odometry: Se2,
        weigh: impl Fn(&mut Particles) -> (UpdateOutcome, usize),
    ) -> StepReport {
        let mut outcome = None;
        let mut report = self.step_inner(
            odometry,
            NOTHING_OBSERVED,
            |p| outcome = Some(weigh(p)),
            false,
        );
        if let Some((update, beams)) = outcome {
            report.update = update;
            let t = report.step as u64;
            report.injected = self.recover_by_scan(&update, beams, &weigh, t);
            if let Some(kld) = &self.cfg.kld
                && report.injected > 0
            {
                grow_for_injections(&mut self.particles, kld, self.seed, t);
            }
        }
        report
    }

    /// A pose prior replaces the belief — ROS AMCL's `initialpose`, or a global fix from
    /// another method (the hybrid map's coarse-to-fine pose): the J particles are drawn from
    /// `N(pose, diag(σ_x², σ_y², σ_θ²))` (random stream `(seed, INJECT, step, 3)`), with uniform
    /// weights; recovery's averages and the failure flag's history start over, and the next step
    /// predicts from `odometry`, the robot's odometry pose at the fix. Counts as a step.
    ///
    /// # Errors
    /// [`InitError::BadPrior`] when a pose is not finite or a standard deviation is negative or
    /// not finite (the belief is then unchanged).
    pub fn reset_around(
        &mut self,
        odometry: Se2,
        pose: Se2,
        std: [f64; 3],
    ) -> Result<StepReport, InitError> {
        let finite = [
            pose.x,
            pose.y,
            pose.theta,
            odometry.x,
            odometry.y,
            odometry.theta,
        ]
        .iter()
        .all(|v| v.is_finite());
        if !finite {
            return Err(InitError::BadPrior(
                "the pose or the odometry is not finite",
            ));
        }
        if !std.iter().all(|s| s.is_finite() && *s >= 0.0) {
            return Err(InitError::BadPrior(
                "a standard deviation is negative or not finite",
            ));
        }
        let t = self.step as u64;
        let mut rng = stream(self.seed, &[label::INJECT, t, 3]);
        let mut particles = Particles::with_len(self.cfg.particles.max(1));
        for j in 0..particles.len() {
            let [a, b, c]: [f64; 3] = std::array::from_fn(|_| rng.sample(StandardNormal));
            particles.set_pose(
                j,
                Se2::new(
                    pose.x + std[0] * a,
                    pose.y + std[1] * b,
                    objloc_core::angle::wrap_pi(pose.theta + std[2] * c),
                ),
            );
        }
        particles.reset_weights();
        self.particles = particles;
        self.last_odometry = Some(odometry);
        self.averages = LikelihoodAverages::default();
        self.health = HealthMonitor::new(self.cfg.health);
        self.seeded_initially = true;
        let update = UpdateOutcome {
            log_evidence: 0.0,
            degenerate: false,
        };
        let effective_sample_size = self.particles.effective_sample_size();
        let estimate = estimate_pose(&self.particles, &self.cfg.estimate, self.seed, t)
            .expect("the filter always has particles");
        let health = self.health.assess(
            &estimate,
            &update,
            effective_sample_size,
            self.particles.len(),
            0,
        );
        let report = StepReport {
            step: self.step,
            estimate,
            observations: 0,
            update,
            effective_sample_size,
            resampled: false,
            injected: self.particles.len(),
            health,
        };
        self.step += 1;
        Ok(report)
    }

    fn step_inner(
        &mut self,
        odometry: Se2,
        observed: Observed<'_>,
        extra: impl FnOnce(&mut Particles),
        objects_sensed: bool,
    ) -> StepReport {
        let Observed {
            positions,
            appearance,
            ..
        } = observed;
        let t = self.step as u64;
        if let Some(prev) = self.last_odometry {
            predict(
                &mut self.particles,
                &prev,
                &odometry,
                &self.cfg.odometry,
                self.seed,
                t,
            );
        }
        self.last_odometry = Some(odometry);
        let update =
            update_weights_observed(&mut self.particles, &self.index, observed, &self.cfg.update);
        extra(&mut self.particles);
        apply_map_prior(&mut self.particles, &self.free, self.cfg.outside_free_space);
        let effective_sample_size = self.particles.effective_sample_size();
        let estimate = estimate_pose(&self.particles, &self.cfg.estimate, self.seed, t)
            .expect("the filter always has particles");
        let health = if objects_sensed {
            self.health.assess_in_view(
                &estimate,
                &update,
                effective_sample_size,
                self.particles.len(),
                positions.len(),
                (&self.free, &self.index),
            )
        } else {
            self.health.assess(
                &estimate,
                &update,
                effective_sample_size,
                self.particles.len(),
                0,
            )
        };
        let resampled = match &self.cfg.kld {
            Some(kld) => resample_kld(&mut self.particles, kld, self.seed, t) > 0,
            // The start's larger set goes down to J at the first step, whatever its ESS.
            None if self.particles.len() != self.cfg.particles => {
                let u = comb_offset(self.seed, t);
                resample_systematic_count(&mut self.particles, self.cfg.particles, u);
                true
            }
            None => resample_if_needed(
                &mut self.particles,
                self.cfg.resample_threshold,
                self.seed,
                t,
            ),
        };
        let injected = self.recover(positions, appearance, &update);
        if let Some(kld) = &self.cfg.kld
            && injected > 0
        {
            grow_for_injections(&mut self.particles, kld, self.seed, t);
        }
        let report = StepReport {
            step: self.step,
            estimate,
            observations: positions.len(),
            update,
            effective_sample_size,
            resampled,
            injected,
            health,
        };
        self.step += 1;
        report
    }
}

/// The map prior: weights of particles outside `free` multiplied by `factor` (1: nothing to
/// do), then normalized; left as they were when that would leave no weight.
fn apply_map_prior(particles: &mut Particles, free: &FreeSpace, factor: f64) {
    if factor >= 1.0 {
        return;
    }
    let outside: Vec<bool> = (0..particles.len())
        .into_par_iter()
        .map(|j| !free.contains(particles.x[j], particles.y[j]))
        .collect();
    let kept: f64 = particles
        .weight
        .iter()
        .zip(&outside)
        .map(|(w, &out)| if out { w * factor } else { *w })
        .sum();
    if !(kept > 0.0 && kept.is_finite()) {
        return;
    }
    for (w, &out) in particles.weight.iter_mut().zip(&outside) {
        if out {
            *w *= factor;
        }
        *w /= kept;
    }
}

impl ParticleFilter {
    /// Augmented MCL: replaces a share of the particles, chosen at random, by poses seeded from
    /// the current observations (or uniform ones); a degenerate update always triggers it.
    fn recover(
        &mut self,
        positions: &[[f64; 2]],
        appearance: &Appearance,
        update: &UpdateOutcome,
    ) -> usize {
        let Some(rc) = self.cfg.recovery else {
            return 0;
        };
        let mut share = self
            .averages
            .update(&rc, update.log_evidence, positions.len());
        if update.degenerate {
            share = rc.max_injection;
        }
        // Sensor resetting at the first frame with observations: J uniform particles rarely put
        // one within τ and a few degrees of the truth (3.7e-4 of them in a 7 × 6 m room), so
        // part of the set is drawn from what the robot sees.
        if !self.seeded_initially && !positions.is_empty() {
            self.seeded_initially = true;
            share = share.max(rc.initial_seeding);
        }
        let n = (share * self.particles.len() as f64).round() as usize;
        if n == 0 {
            return 0;
        }
        let mut rng = stream(self.seed, &[label::INJECT, self.step as u64]);
        let seeded = (n as f64 * rc.from_observations).round() as usize;
        let mut poses = seed_from_observations(
            &self.free,
            &self.index,
            positions,
            appearance,
            self.cfg.update.sigma_position,
            seeded,
            &mut rng,
        );
        while poses.len() < n {
            match draw_free_pose(&self.free, &mut rng).0 {
                Some(p) => poses.push(p),
                None => break,
            }
        }
        let w = 1.0 / self.particles.len() as f64;
        for p in &poses {
            let j = rng.random_range(0..self.particles.len());
            self.particles.set_pose(j, *p);
            self.particles.weight[j] = w;
        }
        let total: f64 = self.particles.weight.iter().sum();
        self.particles.weight.iter_mut().for_each(|v| *v /= total);
        poses.len()
    }
}

impl ParticleFilter {
    /// Augmented MCL on a scan's evidence; returns the particles replaced.
    fn recover_by_scan(
        &mut self,
        update: &UpdateOutcome,
        beams: usize,
        weigh: &impl Fn(&mut Particles) -> (UpdateOutcome, usize),
        t: u64,
    ) -> usize {
        let Some(rc) = self.cfg.recovery.filter(|rc| rc.from_scans) else {
            return 0;
        };
        let mut share = self.averages.update(&rc, update.log_evidence, beams);
        if update.degenerate {
            share = rc.max_injection;
        }
        let n = (share * self.particles.len() as f64).round() as usize;
        if n == 0 {
            return 0;
        }
        let drawn = match self.cfg.start_density {
            Some(_) => draw_uniform(
                &self.free,
                start_count(&self.cfg, &self.free),
                self.seed,
                &[label::INJECT, t, 1],
            )
            .map(|mut candidates| {
                weigh(&mut candidates);
                let u = stream(self.seed, &[label::INJECT, t, 2]).random::<f64>();
                resample_systematic_count(&mut candidates, n, u);
                candidates
            }),
            None => draw_uniform(&self.free, n, self.seed, &[label::INJECT, t, 1]),
        };
        let Ok(poses) = drawn else { return 0 };
        let mut rng = stream(self.seed, &[label::INJECT, t]);
        let w = 1.0 / self.particles.len() as f64;
        for k in 0..poses.len() {
            let j = rng.random_range(0..self.particles.len());
            self.particles.set_pose(j, poses.pose(k));
            self.particles.weight[j] = w;
        }
        let total: f64 = self.particles.weight.iter().sum();
        self.particles.weight.iter_mut().for_each(|v| *v /= total);
        poses.len()
    }
}

/// Runs a filter through a whole dataset; `appearance(t)` gives frame `t`'s appearance tables
/// (use `|_| Appearance::None` for the position-only update). `observe(t, &filter, &report)` is
/// called after every step, e.g. to record particles for figures.
pub fn run_dataset(
    dataset: &Dataset,
    cfg: FilterConfig,
    seed: u64,
    mut appearance: impl FnMut(usize) -> Appearance,
    mut observe: impl FnMut(usize, &ParticleFilter, &StepReport),
) -> Result<Vec<StepReport>, InitError> {
    let mut pf = ParticleFilter::new(&dataset.map, cfg, seed)?;
    let mut reports = Vec::with_capacity(dataset.len());
    for (t, frame) in dataset.frames.iter().enumerate() {
        let positions: Vec<[f64; 2]> = frame.objects.iter().map(|o| o.position).collect();
        let report = pf.step(dataset.odometry[t].pose, &positions, &appearance(t));
        observe(t, &pf, &report);
        reports.push(report);
    }
    Ok(reports)
}
