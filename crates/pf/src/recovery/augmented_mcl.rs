//! Augmented MCL (Probabilistic Robotics, Table 8.3): short- and long-term averages of the
//! observation likelihood; when the short-term average falls below the long-term one, the
//! filter is likely wrong (kidnapped, or converged to a wrong mode) and a share
//! `max(0, 1 − w_fast / w_slow)` of the particles is replaced by fresh poses.
//!
//! The average likelihood of a frame of `N` observations scales like a density to the power
//! `N`, so the averages track the per-observation geometric mean `exp(log_evidence / N)`.

use serde::{Deserialize, Serialize};

/// Settings of the recovery.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecoveryConfig {
    /// Decay of the long-term average (0 < α_slow ≪ α_fast).
    pub alpha_slow: f64,
    /// Decay of the short-term average.
    pub alpha_fast: f64,
    /// Largest share of particles replaced in one step.
    pub max_injection: f64,
    /// Share of injected particles drawn from the current observations (the rest uniformly).
    pub from_observations: f64,
    /// Share of the particles re-drawn from the first frame that has observations.
    pub initial_seeding: f64,
    /// Also on steps weighed by a planar scan alone
    /// ([`crate::ParticleFilter::step_scan`]), driven by the scan's evidence. Off: on the
    /// tuning windows of `experiment carmen-global` it did not raise the success rate, and with
    /// a dense start every injection weighs as many candidates as the start drew.
    pub from_scans: bool,
}

impl Default for RecoveryConfig {
    fn default() -> Self {
        RecoveryConfig {
            alpha_slow: 0.01,
            alpha_fast: 0.2,
            max_injection: 0.25,
            from_observations: 0.9,
            initial_seeding: 0.5,
            from_scans: false,
        }
    }
}

/// The running averages `w_slow`, `w_fast`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct LikelihoodAverages {
    /// Long-term average.
    pub slow: f64,
    /// Short-term average.
    pub fast: f64,
}

impl LikelihoodAverages {
    /// Folds in a frame's evidence; returns the share of particles to replace.
    pub fn update(&mut self, cfg: &RecoveryConfig, log_evidence: f64, observations: usize) -> f64 {
        if observations == 0 {
            return 0.0;
        }
        let w = if log_evidence.is_finite() {
            (log_evidence / observations as f64).exp()
        } else {
            0.0
        };
        if self.slow == 0.0 && self.fast == 0.0 {
            self.slow = w;
            self.fast = w;
        } else {
            self.slow += cfg.alpha_slow * (w - self.slow);
            self.fast += cfg.alpha_fast * (w - self.fast);
        }
        if self.slow > 0.0 {
            (1.0 - self.fast / self.slow).clamp(0.0, cfg.max_injection)
        } else {
            cfg.max_injection
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_drop_in_likelihood_triggers_injection_and_steady_state_does_not() {
        let cfg = RecoveryConfig::default();
        let mut a = LikelihoodAverages::default();
        for _ in 0..50 {
            assert_eq!(a.update(&cfg, 2.0f64.ln() * 2.0, 2), 0.0);
        }
        let share = a.update(&cfg, f64::NEG_INFINITY, 3);
        assert!(share > 0.15 && share <= cfg.max_injection, "{share}");
        assert_eq!(a.update(&cfg, 0.0, 0), 0.0);
    }
}
