//! The beam range-finder model (Probabilistic Robotics, Table 6.1, Eq. 6.2–6.12) as a particle
//! update: each beam's expected range `z*` is ray-cast from the particle's pose through the
//! map ([`DistanceField::cast_ray`]), and the measured range `z` is scored by the mixture
//!
//! `p(z | z*) = z_hit·p_hit + z_short·p_short + z_max·p_max + z_rand·p_rand`
//!
//! with `p_hit = N(z; z*, σ_hit²)` on `[0, z_max]`, `p_short = η λ e^{−λz}` for `z ≤ z*`
//! (η = 1 / (1 − e^{−λz*})), `p_max = 1` at `z = z_max` (a beam without a return), and
//! `p_rand = 1 / z_max`. Unlike the likelihood field, a beam without a return is evidence:
//! it says the way is free up to `z_max`.
//!
//! The hit term's normalizer over `[0, z_max]` is taken as 1 (the Gaussian is narrow next to
//! the range, as in ROS AMCL).

use crate::object_update::UpdateOutcome;
use crate::particles::Particles;
use crate::scan_beams::BeamScan;
use crate::scan_distance_field::{DistanceField, PoseInCells};
use crate::scan_likelihood_field::{ScanModelError, reweight_in_chunks};
use serde::{Deserialize, Serialize};

/// Parameters of the beam model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BeamModelConfig {
    /// Weight of the Gaussian hit term.
    pub z_hit: f64,
    /// Weight of the unexpected-obstacle term.
    pub z_short: f64,
    /// Weight of the max-range term.
    pub z_max: f64,
    /// Weight of the uniform term.
    pub z_rand: f64,
    /// σ_hit (metres).
    pub sigma_hit: f64,
    /// λ_short (1/m).
    pub lambda_short: f64,
    /// The sensor's maximum range (metres).
    pub max_range: f64,
    /// Beams evaluated per scan (ray casts per particle).
    pub beams: usize,
}

impl Default for BeamModelConfig {
    /// ROS AMCL's beam-model defaults (z_hit 0.95, z_short 0.1, z_max 0.05, z_rand 0.05,
    /// σ_hit 0.2 m, λ_short 0.1), 8 m range, 30 beams.
    fn default() -> Self {
        BeamModelConfig {
            z_hit: 0.95,
            z_short: 0.1,
            z_max: 0.05,
            z_rand: 0.05,
            sigma_hit: 0.2,
            lambda_short: 0.1,
            max_range: 8.0,
            beams: 30,
        }
    }
}

impl BeamModelConfig {
    /// `log p(z | z*)` of one beam; `None` is a beam without a return.
    #[must_use]
    pub fn log_beam(&self, z: Option<f64>, expected: f64) -> f64 {
        let zmax = self.max_range;
        let z = z.map_or(zmax, |z| z.min(zmax));
        let mut p = 0.0;
        let s = self.sigma_hit;
        p += self.z_hit * (-(z - expected).powi(2) / (2.0 * s * s)).exp()
            / (s * std::f64::consts::TAU.sqrt());
        if z <= expected {
            let eta = 1.0 / (1.0 - (-self.lambda_short * expected).exp()).max(1e-12);
            p += self.z_short * eta * self.lambda_short * (-self.lambda_short * z).exp();
        }
        if z >= zmax {
            p += self.z_max;
        } else {
            p += self.z_rand / zmax;
        }
        p.max(f64::MIN_POSITIVE).ln()
    }
}

/// The beam model over one map.
#[derive(Debug, Clone)]
pub struct BeamModel {
    field: DistanceField,
    cfg: BeamModelConfig,
}

impl BeamModel {
    /// The model of `field` with `cfg`.
    pub fn new(field: DistanceField, cfg: BeamModelConfig) -> Result<Self, ScanModelError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        let weights = [cfg.z_hit, cfg.z_short, cfg.z_max, cfg.z_rand];
        if !(ok(cfg.sigma_hit)
            && ok(cfg.max_range)
            && ok(cfg.lambda_short)
            && ok(cfg.z_rand)
            && weights.iter().all(|w| *w >= 0.0 && w.is_finite()))
        {
            return Err(ScanModelError(format!(
                "σ_hit, λ_short, z_max and z_rand must be positive and the weights non-negative, got {cfg:?}"
            )));
        }
        Ok(BeamModel { field, cfg })
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &BeamModelConfig {
        &self.cfg
    }

    /// `log p(z | s, m)` of a pose over the beams `beams` of `scan`.
    #[must_use]
    pub fn log_likelihood(
        &self,
        x: f64,
        y: f64,
        theta: f64,
        scan: &BeamScan,
        beams: &[usize],
    ) -> f64 {
        let pose = self.field.pose_in_cells(x, y, theta);
        beams
            .iter()
            .map(|&b| {
                let (s, c) = scan.bearings[b].sin_cos();
                self.log_beam_from(&pose, [c, s], scan.ranges[b])
            })
            .sum()
    }

    /// One beam's `log p(z_k | s, m)` from the pose in cells along the robot-frame unit
    /// direction `u`.
    #[inline]
    fn log_beam_from(&self, pose: &PoseInCells, u: [f64; 2], range: Option<f64>) -> f64 {
        let expected = self.field.cast_ray_in_cells(pose, u, self.cfg.max_range);
        self.cfg.log_beam(range, expected)
    }

    /// Reweights `particles` by the scan (Table 6.1), in parallel over particle chunks.
    pub fn update(&self, particles: &mut Particles, scan: &BeamScan) -> UpdateOutcome {
        self.update_tempered(particles, scan, 1.0)
    }

    /// Reweights `particles` by the scan's likelihood raised to `exponent`
    /// ([`reweight_in_chunks`]).
    pub fn update_tempered(
        &self,
        particles: &mut Particles,
        scan: &BeamScan,
        exponent: f64,
    ) -> UpdateOutcome {
        let beams = scan.spread(self.cfg.beams, true);
        if beams.is_empty() || particles.is_empty() {
            return UpdateOutcome {
                log_evidence: 0.0,
                degenerate: false,
            };
        }
        // The beams' directions in the robot frame, once per scan.
        let dirs: Vec<([f64; 2], Option<f64>)> = beams
            .iter()
            .map(|&b| {
                let (s, c) = scan.bearings[b].sin_cos();
                ([c, s], scan.ranges[b])
            })
            .collect();
        reweight_in_chunks(particles, exponent, |x, y, theta| {
            let pose = self.field.pose_in_cells(x, y, theta);
            dirs.iter()
                .map(|&(u, range)| self.log_beam_from(&pose, u, range))
                .sum()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scan_likelihood_field::tests::{room, scan_from};
    use objloc_core::Se2;

    #[test]
    fn the_mixture_prefers_the_expected_range_and_short_readings_over_long_ones() {
        let m = BeamModelConfig::default();
        assert!(m.log_beam(Some(3.0), 3.0) > m.log_beam(Some(3.5), 3.0) + 1.0);
        // An unexpected obstacle (person) in front is likelier than a wall seen through.
        assert!(m.log_beam(Some(1.0), 3.0) > m.log_beam(Some(5.0), 3.0));
        // No return when a wall is expected at 3 m: only the max-range term explains it.
        assert!(m.log_beam(None, 8.0) > m.log_beam(None, 3.0) + 1.0);
    }

    #[test]
    fn the_true_pose_gets_the_weight() {
        let (f, _) = room();
        let truth = Se2::new(4.5, 1.0, -2.0);
        let scan = scan_from(&f, truth);
        let model = BeamModel::new(f, BeamModelConfig::default()).unwrap();
        let mut p = Particles::with_len(600);
        for j in 0..p.len() {
            let k = j as f64;
            p.set_pose(
                j,
                Se2::new(0.2 + (k * 0.37) % 5.6, 0.2 + (k * 0.71) % 3.6, k),
            );
        }
        p.set_pose(77, truth);
        p.set_pose(78, Se2::new(4.5, 1.2, -2.0));
        let out = model.update(&mut p, &scan);
        assert!(!out.degenerate);
        assert!(p.weight[77] > 0.5, "{}", p.weight[77]);
        assert!(p.weight[78] < p.weight[77]);
        let bad = BeamModelConfig {
            lambda_short: -1.0,
            ..BeamModelConfig::default()
        };
        assert!(BeamModel::new(model.field.clone(), bad).is_err());
    }
}
