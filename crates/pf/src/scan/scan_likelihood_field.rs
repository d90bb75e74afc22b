//! The likelihood field range-finder model (Probabilistic Robotics, Table 6.3) as a particle
//! update: each beam's end point, projected from the particle's pose into the map, is scored by
//! its distance `d` to the nearest obstacle,
//!
//! `p(z_k | s, m) = z_hit · N(d; 0, σ_hit²) + z_rand / z_max`,
//!
//! and a scan's likelihood is the product over a subset of beams ([`BeamScan::spread`]).
//! Beams without a return are skipped, as in the book and ROS AMCL. The per-cell
//! `log p` is precomputed once per map, so a beam costs one table look-up.

use crate::global_initialization::CHUNK;
use crate::object_update::{UpdateOutcome, apply_log_likelihoods};
use crate::particles::Particles;
use crate::scan_beams::BeamScan;
use crate::scan_distance_field::DistanceField;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Particles scored per rayon task: a scan update costs ~30 look-ups per particle, far more
/// than the object update, so its chunks are smaller than [`CHUNK`] (no random draws here, so
/// the chunk size cannot change the result).
pub const SCAN_CHUNK: usize = CHUNK / 16;

/// Parameters of the likelihood field model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LikelihoodFieldConfig {
    /// Weight of the Gaussian hit term.
    pub z_hit: f64,
    /// Weight of the uniform random term.
    pub z_rand: f64,
    /// σ_hit (metres).
    pub sigma_hit: f64,
    /// The sensor's maximum range z_max (metres); the uniform term's support.
    pub max_range: f64,
    /// Beams evaluated per scan.
    pub beams: usize,
}

impl Default for LikelihoodFieldConfig {
    /// ROS AMCL's defaults (z_hit 0.95, z_rand 0.05, σ_hit 0.2 m, 30 beams); z_max 8 m, the
    /// range of objloc-render's default horizontal scan.
    fn default() -> Self {
        LikelihoodFieldConfig {
            z_hit: 0.95,
            z_rand: 0.05,
            sigma_hit: 0.2,
            max_range: 8.0,
            beams: 30,
        }
    }
}

/// Why a model configuration cannot be used.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("scan model: {0}")]
pub struct ScanModelError(pub String);

/// A map's likelihood field for one configuration: `log p(z_k | s, m)` per cell.
#[derive(Debug, Clone)]
pub struct LikelihoodField {
    field: DistanceField,
    log_p: Vec<f32>,
    log_p_far: f64,
    cfg: LikelihoodFieldConfig,
}

/// `ln(z_hit · N(d; 0, σ²) + z_rand / z_max)`.
fn log_beam(d: f64, cfg: &LikelihoodFieldConfig) -> f64 {
    let s = cfg.sigma_hit;
    let hit = (-d * d / (2.0 * s * s)).exp() / (s * (std::f64::consts::TAU).sqrt());
    (cfg.z_hit * hit + cfg.z_rand / cfg.max_range).ln()
}

impl LikelihoodField {
    /// Precomputes the table of `field` for `cfg`.
    pub fn new(field: DistanceField, cfg: LikelihoodFieldConfig) -> Result<Self, ScanModelError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !(ok(cfg.sigma_hit) && ok(cfg.max_range) && ok(cfg.z_rand) && cfg.z_hit >= 0.0) {
            return Err(ScanModelError(format!(
                "σ_hit, z_max and z_rand must be positive and z_hit non-negative, got {cfg:?}"
            )));
        }
        // Distances are to cell centres, but a wall's surface is an occupied cell's edge, half
        // a cell nearer: without the half cell, points just outside a wall (d = one cell)
        // would score as if they missed it, and the best pose would be pulled into the walls.
        let half = field.resolution() / 2.0;
        let log_p = field
            .distances()
            .iter()
            .map(|&d| log_beam((f64::from(d) - half).max(0.0), &cfg) as f32)
            .collect();
        let log_p_far = log_beam(field.max_distance(), &cfg);
        Ok(LikelihoodField {
            field,
            log_p,
            log_p_far,
            cfg,
        })
    }

    /// The distance field underneath.
    #[must_use]
    pub fn field(&self) -> &DistanceField {
        &self.field
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &LikelihoodFieldConfig {
        &self.cfg
    }

    /// The end points (robot frame) of the beams the update uses.
    #[must_use]
    pub fn end_points(&self, scan: &BeamScan) -> Vec<[f64; 2]> {
        scan.spread(self.cfg.beams, false)
            .into_iter()
            .filter_map(|b| {
                let r = scan.ranges[b]?;
                (r < self.cfg.max_range).then(|| {
                    let (s, c) = scan.bearings[b].sin_cos();
                    [r * c, r * s]
                })
            })
            .collect()
    }

    /// `log p(z | s, m)` of a pose for precomputed beam end points.
    #[must_use]
    pub fn log_likelihood(&self, x: f64, y: f64, theta: f64, end_points: &[[f64; 2]]) -> f64 {
        let pose = self.field.pose_in_cells(x, y, theta);
        end_points
            .iter()
            .map(|e| {
                pose.cell_of(*e)
                    .map_or(self.log_p_far, |k| f64::from(self.log_p[k]))
            })
            .sum()
    }

    /// Reweights `particles` by the scan (Table 6.3), in parallel over particle chunks.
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
        let ends = self.end_points(scan);
        if ends.is_empty() || particles.is_empty() {
            return UpdateOutcome {
                log_evidence: 0.0,
                degenerate: false,
            };
        }
        reweight_in_chunks(particles, exponent, |x, y, theta| {
            self.log_likelihood(x, y, theta, &ends)
        })
    }
}

/// Multiplies every particle's weight by the scan's likelihood raised to `β = exponent`,
///
/// `w_j ← w_j · p(z | s_j, m)^β = w_j · exp(β Σ_k ln p(z_k | s_j, m))`,
///
/// evaluated in parallel over fixed chunks of [`SCAN_CHUNK`] particles (no random draws, so the
/// result does not depend on the thread count); both scan models' updates end here. `β = 1` is
/// the product over beams of Table 6.3 / 6.1, which treats the beams as independent; they are
/// not (neighbouring beams see the same wall, and the map's errors are shared), so the product
/// is over-confident. `β < 1` flattens it, as MRPT's particle filter does with its `powFactor`
/// (`weight *= likelihood^powFactor`).
pub fn reweight_in_chunks(
    particles: &mut Particles,
    exponent: f64,
    log_likelihood: impl Fn(f64, f64, f64) -> f64 + Sync,
) -> UpdateOutcome {
    let mut log_l = vec![0.0; particles.len()];
    log_l
        .par_chunks_mut(SCAN_CHUNK)
        .enumerate()
        .for_each(|(c, out)| {
            for (i, l) in out.iter_mut().enumerate() {
                let j = c * SCAN_CHUNK + i;
                *l = exponent * log_likelihood(particles.x[j], particles.y[j], particles.theta[j]);
            }
        });
    apply_log_likelihoods(particles, &log_l)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use objloc_core::Se2;

    /// A 6 × 4 m room with an inner wall stub, and the exact scan from `pose`.
    pub(crate) fn room() -> (DistanceField, Vec<[[f64; 2]; 2]>) {
        let walls = vec![
            [[0.0, 0.0], [6.0, 0.0]],
            [[6.0, 0.0], [6.0, 4.0]],
            [[6.0, 4.0], [0.0, 4.0]],
            [[0.0, 4.0], [0.0, 0.0]],
            [[2.0, 0.0], [2.0, 1.5]],
        ];
        let f = DistanceField::from_segments(&walls, [-0.5, -0.5], [6.5, 4.5], 0.05, 2.0).unwrap();
        (f, walls)
    }

    pub(crate) fn scan_from(f: &DistanceField, pose: Se2) -> BeamScan {
        let ranges = (0..360)
            .map(|b| {
                let a = pose.theta + (b as f64).to_radians();
                let r = f.cast_ray(pose.x, pose.y, a, 8.0);
                (r < 8.0).then_some(r)
            })
            .collect();
        BeamScan::full_circle(ranges)
    }

    #[test]
    fn the_true_pose_outscores_shifted_and_turned_ones() {
        let (f, _) = room();
        let truth = Se2::new(4.0, 2.5, 0.7);
        let scan = scan_from(&f, truth);
        let lf = LikelihoodField::new(f, LikelihoodFieldConfig::default()).unwrap();
        let ends = lf.end_points(&scan);
        assert_eq!(ends.len(), 30);
        let at = |p: Se2| lf.log_likelihood(p.x, p.y, p.theta, &ends);
        let best = at(truth);
        for wrong in [
            Se2::new(4.3, 2.5, 0.7),
            Se2::new(4.0, 2.2, 0.7),
            Se2::new(4.0, 2.5, 0.9),
            Se2::new(1.0, 2.5, 0.7),
        ] {
            assert!(at(wrong) < best - 1.0, "{wrong:?}: {} vs {best}", at(wrong));
        }
    }

    #[test]
    fn the_update_moves_weight_to_the_true_pose_and_is_thread_independent() {
        let (f, _) = room();
        let truth = Se2::new(4.0, 2.5, 0.7);
        let scan = scan_from(&f, truth);
        let lf = LikelihoodField::new(f, LikelihoodFieldConfig::default()).unwrap();
        let mut p = Particles::with_len(3000);
        for j in 0..p.len() {
            let k = j as f64;
            p.set_pose(
                j,
                Se2::new(0.2 + (k * 0.37) % 5.6, 0.2 + (k * 0.71) % 3.6, k),
            );
        }
        p.set_pose(1234, truth);
        let mut q = p.clone();
        let out = lf.update(&mut p, &scan);
        assert!(!out.degenerate && out.log_evidence.is_finite());
        let best = (0..p.len())
            .max_by(|&a, &b| p.weight[a].total_cmp(&p.weight[b]))
            .unwrap();
        assert_eq!(best, 1234);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        pool.install(|| lf.update(&mut q, &scan));
        assert_eq!(p, q);
    }

    #[test]
    fn an_empty_scan_leaves_the_weights_and_bad_settings_are_refused() {
        let (f, _) = room();
        let lf = LikelihoodField::new(f.clone(), LikelihoodFieldConfig::default()).unwrap();
        let mut p = Particles::with_len(10);
        let before = p.clone();
        let out = lf.update(&mut p, &BeamScan::full_circle(vec![None; 360]));
        assert_eq!((p, out.degenerate), (before, false));
        let bad = LikelihoodFieldConfig {
            sigma_hit: 0.0,
            ..LikelihoodFieldConfig::default()
        };
        assert!(LikelihoodField::new(f, bad).is_err());
    }

    #[test]
    fn a_tempered_update_weighs_by_the_likelihood_to_the_exponent() {
        let (f, _) = room();
        let scan = scan_from(&f, Se2::new(4.0, 2.5, 0.7));
        let lf = LikelihoodField::new(f, LikelihoodFieldConfig::default()).unwrap();
        let mut p = Particles::with_len(50);
        for j in 0..p.len() {
            let k = j as f64;
            p.set_pose(j, Se2::new(3.5 + 0.02 * k, 2.0 + 0.01 * k, 0.5 + 0.01 * k));
        }
        let (mut full, mut half) = (p.clone(), p.clone());
        lf.update(&mut full, &scan);
        lf.update_tempered(&mut half, &scan, 0.5);
        // w_half ∝ sqrt(w_full): the same order, and the ratios' logarithms halved.
        let (a, b) = (3, 40);
        let full_ratio = (full.weight[a] / full.weight[b]).ln();
        let half_ratio = (half.weight[a] / half.weight[b]).ln();
        assert!(full_ratio.abs() > 1.0, "{full_ratio}");
        assert!(
            (half_ratio - full_ratio / 2.0).abs() < 1e-9,
            "{half_ratio} vs {full_ratio}"
        );
        assert!(half.effective_sample_size() > full.effective_sample_size());
        // β = 1 is the plain update, bit for bit.
        let mut one = p.clone();
        lf.update_tempered(&mut one, &scan, 1.0);
        assert_eq!(one, full);
    }
}
