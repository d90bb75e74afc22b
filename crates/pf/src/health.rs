//! The failure flag: whether the filter's estimate can be trusted at this step.
//!
//! A particle filter always returns *some* pose; after a kidnapping, a long stretch without
//! objects, or a converge-to-the-wrong-mode in a symmetric map it returns a confident-looking
//! wrong one. Five signs, each from the filter's own state, say the estimate should not be used:
//!
//! | cause | sign |
//! |---|---|
//! | [`FailureCause::Degenerate`] | the update gave every particle zero likelihood (Eq. 3 undefined) |
//! | [`FailureCause::Surprised`] | the short-term average of the per-observation log evidence fell well below its long-term average (the quantity augmented MCL watches, Probabilistic Robotics Table 8.3, in the log domain) |
//! | [`FailureCause::Dispersed`] | little weight within τ of the anchor estimate (Sec. V-A of GLSOR-3D) |
//! | [`FailureCause::Uncertain`] | the estimate's covariance is wide, or the effective sample size collapsed |
//! | [`FailureCause::Blind`] | for several frames the estimate put map objects in the sensor's view and none was observed ([`expected_view`]) |
//!
//! The log domain keeps the averages finite when a frame's evidence is `−∞` (floored), and
//! compares frames with different numbers of observations through the per-observation mean.
//! The first four judge what was observed; only the last judges what was not, so only it sees a
//! filter lost where nothing is in view ([`HealthMonitor::assess_in_view`]).

pub mod expected_view;

use crate::anchor_estimate::Estimate;
use crate::free_space::FreeSpace;
use crate::landmark_index::LandmarkIndex;
use crate::object_update::UpdateOutcome;
use expected_view::{ViewEvidenceConfig, count_expected_in_view_near};
use serde::{Deserialize, Serialize};

/// Thresholds of the failure flag.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HealthConfig {
    /// Decay of the long-term average of the per-observation log evidence.
    pub alpha_slow: f64,
    /// Decay of the short-term average.
    pub alpha_fast: f64,
    /// Flag when the short-term average is this many nats below the long-term one.
    pub max_likelihood_drop: f64,
    /// Floor of a frame's per-observation log evidence (a degenerate frame's `−∞`).
    pub log_evidence_floor: f64,
    /// Flag when less than this share of the weight lies within τ of the estimate.
    pub min_weight_near: f64,
    /// Flag when `√(σ_x² + σ_y²)` of the estimate exceeds this (metres).
    pub max_position_std: f64,
    /// Flag when the estimate's heading standard deviation exceeds this (degrees).
    pub max_heading_std_deg: f64,
    /// Flag when the effective sample size after the update is below this share of J.
    pub min_ess_share: f64,
    /// The negative evidence: the sensor's view and how many blind frames are tolerated.
    pub view: ViewEvidenceConfig,
}

impl Default for HealthConfig {
    fn default() -> Self {
        HealthConfig {
            alpha_slow: 0.02,
            alpha_fast: 0.3,
            max_likelihood_drop: 2.0,
            log_evidence_floor: -20.0,
            min_weight_near: 0.5,
            max_position_std: 0.2,
            max_heading_std_deg: 10.0,
            min_ess_share: 0.002,
            view: ViewEvidenceConfig::default(),
        }
    }
}

/// Why the estimate is not trusted (the first sign found, in the order of the table above).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureCause {
    /// Every particle got zero likelihood.
    Degenerate,
    /// The observations are much less likely than they have been.
    Surprised,
    /// The weight is spread far from the estimate.
    Dispersed,
    /// The estimate's covariance is wide or the sample collapsed to a few particles.
    Uncertain,
    /// Map objects the estimate puts in view went unobserved for several frames.
    Blind,
}

/// The verdict at one step, with the readings it came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Health {
    /// True when the estimate should not be trusted.
    pub failure: bool,
    /// The first sign found, when `failure`.
    pub cause: Option<FailureCause>,
    /// Long-term minus short-term average of the per-observation log evidence (nats; > 0 is worse).
    pub likelihood_drop: f64,
    /// `√(σ_x² + σ_y²)` of the estimate (metres).
    pub position_std: f64,
    /// Heading standard deviation of the estimate (degrees).
    pub heading_std_deg: f64,
    /// Effective sample size after the update as a share of J.
    pub ess_share: f64,
    /// Map objects the estimate puts in the sensor's view at this step.
    pub expected_in_view: usize,
    /// Consecutive frames, up to this one, with objects expected and none observed.
    pub blind_steps: usize,
}

/// The running averages behind [`FailureCause::Surprised`] and the blind-frame count behind
/// [`FailureCause::Blind`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HealthMonitor {
    cfg: HealthConfig,
    averages: Option<(f64, f64)>,
    blind_steps: usize,
}

impl HealthMonitor {
    /// A monitor with no history.
    #[must_use]
    pub fn new(cfg: HealthConfig) -> Self {
        HealthMonitor {
            cfg,
            averages: None,
            blind_steps: 0,
        }
    }

    /// Folds in one step and judges its estimate on what was observed only (no negative
    /// evidence: [`Self::assess_in_view`] adds it). `effective_sample_size` is after the
    /// update, before resampling; frames without observations leave the likelihood averages
    /// unchanged.
    pub fn assess(
        &mut self,
        estimate: &Estimate,
        update: &UpdateOutcome,
        effective_sample_size: f64,
        particles: usize,
        observations: usize,
    ) -> Health {
        self.assess_expecting(
            estimate,
            update,
            effective_sample_size,
            particles,
            observations,
            0,
        )
    }

    /// [`Self::assess`] with the negative evidence: the objects of `free`'s map (indexed by
    /// `index`) that the estimate puts in the sensor's view ([`expected_view`]).
    pub fn assess_in_view(
        &mut self,
        estimate: &Estimate,
        update: &UpdateOutcome,
        effective_sample_size: f64,
        particles: usize,
        observations: usize,
        (free, index): (&FreeSpace, &LandmarkIndex),
    ) -> Health {
        let expected = count_expected_in_view_near(&estimate.pose, free, index, &self.cfg.view);
        let (ess, n) = (effective_sample_size, particles);
        self.assess_expecting(estimate, update, ess, n, observations, expected)
    }

    /// [`Self::assess`] given how many map objects the estimate puts in view. A frame with an
    /// observation ends a blind stretch; one with nothing expected and nothing seen neither
    /// lengthens nor ends it, since it neither contradicts nor confirms the estimate.
    pub fn assess_expecting(
        &mut self,
        estimate: &Estimate,
        update: &UpdateOutcome,
        effective_sample_size: f64,
        particles: usize,
        observations: usize,
        expected_in_view: usize,
    ) -> Health {
        if observations > 0 {
            self.blind_steps = 0;
        } else if expected_in_view > 0 {
            self.blind_steps += 1;
        }
        let c = &self.cfg;
        if observations > 0 {
            let per_obs = update.log_evidence / observations as f64;
            // NaN as well as −∞ falls to the floor: max() returns the non-NaN operand.
            let l = per_obs.max(c.log_evidence_floor);
            self.averages = Some(match self.averages {
                None => (l, l),
                Some((slow, fast)) => (
                    slow + c.alpha_slow * (l - slow),
                    fast + c.alpha_fast * (l - fast),
                ),
            });
        }
        let likelihood_drop = self.averages.map_or(0.0, |(slow, fast)| slow - fast);
        let cov = &estimate.covariance;
        let position_std = (cov[0] + cov[4]).max(0.0).sqrt();
        let heading_std_deg = cov[8].max(0.0).sqrt().to_degrees();
        let ess_share = effective_sample_size / particles.max(1) as f64;
        // Each test is written so that a NaN reading fails it.
        let cause = if update.degenerate {
            Some(FailureCause::Degenerate)
        } else if !(likelihood_drop <= c.max_likelihood_drop) {
            Some(FailureCause::Surprised)
        } else if !(estimate.weight_near >= c.min_weight_near) {
            Some(FailureCause::Dispersed)
        } else if !(position_std <= c.max_position_std)
            || !(heading_std_deg <= c.max_heading_std_deg)
            || !(ess_share >= c.min_ess_share)
        {
            Some(FailureCause::Uncertain)
        } else if c.view.max_blind_steps > 0 && self.blind_steps >= c.view.max_blind_steps {
            Some(FailureCause::Blind)
        } else {
            None
        };
        Health {
            failure: cause.is_some(),
            cause,
            likelihood_drop,
            position_std,
            heading_std_deg,
            ess_share,
            expected_in_view,
            blind_steps: self.blind_steps,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::Se2;

    fn estimate(weight_near: f64, var: f64) -> Estimate {
        Estimate {
            pose: Se2::IDENTITY,
            covariance: [var, 0.0, 0.0, 0.0, var, 0.0, 0.0, 0.0, var * 1e-3],
            weight_near,
        }
    }

    fn outcome(log_evidence: f64) -> UpdateOutcome {
        UpdateOutcome {
            log_evidence,
            degenerate: !log_evidence.is_finite(),
        }
    }

    #[test]
    fn a_tight_well_explained_estimate_is_trusted() {
        let mut m = HealthMonitor::new(HealthConfig::default());
        for _ in 0..30 {
            let h = m.assess(&estimate(0.9, 0.003), &outcome(1.0), 500.0, 1000, 2);
            assert!(!h.failure, "{h:?}");
        }
    }

    #[test]
    fn a_sudden_drop_in_evidence_raises_the_flag_and_recovery_lowers_it() {
        let mut m = HealthMonitor::new(HealthConfig::default());
        for _ in 0..50 {
            m.assess(&estimate(0.9, 0.003), &outcome(2.0), 500.0, 1000, 2);
        }
        let h = m.assess(&estimate(0.9, 0.003), &outcome(-40.0), 500.0, 1000, 2);
        assert_eq!(h.cause, Some(FailureCause::Surprised), "{h:?}");
        let mut last = h;
        for _ in 0..20 {
            last = m.assess(&estimate(0.9, 0.003), &outcome(2.0), 500.0, 1000, 2);
        }
        assert!(!last.failure, "{last:?}");
    }

    #[test]
    fn map_objects_in_view_that_stay_unobserved_raise_the_flag() {
        use objloc_core::object_map::{Bounds, MapObject, ObjectMap};
        // One object 2 m straight ahead of the estimate (identity pose): it should be seen.
        let map = ObjectMap {
            version: 1,
            bounds: Bounds {
                min: [-5.0, -5.0],
                max: [5.0, 5.0],
            },
            free_space: None,
            objects: vec![MapObject {
                id: 1,
                class: "chair".into(),
                x: 2.0,
                y: 0.0,
                theta: 0.0,
                radius: None,
            }],
        };
        let free = FreeSpace::new(&map);
        let index = LandmarkIndex::new(&map, 0.9);
        let free = (&free, &index);
        let good = estimate(0.9, 0.003);
        let blind =
            |m: &mut HealthMonitor| m.assess_in_view(&good, &outcome(0.0), 500.0, 1000, 0, free);
        let mut m = HealthMonitor::new(HealthConfig::default());
        for _ in 0..10 {
            assert!(
                !m.assess_in_view(&good, &outcome(1.0), 500.0, 1000, 1, free)
                    .failure
            );
        }
        let steps = HealthConfig::default().view.max_blind_steps;
        for k in 1..steps {
            let h = blind(&mut m);
            assert_eq!(
                (h.failure, h.expected_in_view, h.blind_steps),
                (false, 1, k),
                "{h:?}"
            );
        }
        let h = blind(&mut m);
        assert_eq!(h.cause, Some(FailureCause::Blind), "{h:?}");
        // An observation ends the blind stretch.
        let h = m.assess_in_view(&good, &outcome(1.0), 500.0, 1000, 1, free);
        assert!(!h.failure && h.blind_steps == 0, "{h:?}");
        // Without negative evidence the same blind frames pass, and so they do with nothing in
        // view of the estimate (turned around).
        let mut m = HealthMonitor::new(HealthConfig::default());
        let back = Estimate {
            pose: Se2::new(0.0, 0.0, std::f64::consts::PI),
            ..good
        };
        for _ in 0..20 {
            assert!(!m.assess(&good, &outcome(0.0), 500.0, 1000, 0).failure);
            let h = m.assess_in_view(&back, &outcome(0.0), 500.0, 1000, 0, free);
            assert!(!h.failure && h.expected_in_view == 0, "{h:?}");
        }
        // max_blind_steps = 0 turns it off.
        let mut cfg = HealthConfig::default();
        cfg.view.max_blind_steps = 0;
        let mut m = HealthMonitor::new(cfg);
        assert!((0..20).all(|_| !blind(&mut m).failure));
    }

    #[test]
    fn each_sign_has_its_cause_and_nan_never_passes() {
        let mut m = HealthMonitor::new(HealthConfig::default());
        let deg = m.assess(
            &estimate(0.9, 0.003),
            &outcome(f64::NEG_INFINITY),
            500.0,
            1000,
            1,
        );
        assert_eq!(deg.cause, Some(FailureCause::Degenerate));
        assert!(deg.likelihood_drop.is_finite());
        let mut m = HealthMonitor::new(HealthConfig::default());
        let spread = m.assess(&estimate(0.1, 0.003), &outcome(0.0), 500.0, 1000, 0);
        assert_eq!(spread.cause, Some(FailureCause::Dispersed));
        let wide = m.assess(&estimate(0.9, 0.2), &outcome(0.0), 500.0, 1000, 0);
        assert_eq!(wide.cause, Some(FailureCause::Uncertain));
        let few = m.assess(&estimate(0.9, 0.003), &outcome(0.0), 1.0, 1000, 0);
        assert_eq!(few.cause, Some(FailureCause::Uncertain));
        let nan = m.assess(
            &estimate(f64::NAN, f64::NAN),
            &outcome(0.0),
            f64::NAN,
            1000,
            0,
        );
        assert!(nan.failure);
    }
}
