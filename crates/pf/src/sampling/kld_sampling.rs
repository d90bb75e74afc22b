//! KLD-sampling (Fox 2003, "Adapting the sample size in particle filters through
//! KLD-sampling"): at each resampling, as many particles as are needed for the
//! Kullback–Leibler divergence between the sample-based and the true posterior to stay below
//! `ε` with probability `1 − δ`, given the number `k` of histogram bins the posterior occupies:
//!
//! `n = (k − 1) / (2ε) · {1 − 2/(9(k − 1)) + √(2/(9(k − 1))) · z_{1−δ}}³` (Eq. 12 of Fox 2003).
//!
//! A filter spread over the map occupies thousands of bins and gets the maximum; a converged
//! one occupies a handful and shrinks to the minimum; after a kidnapping, recovery spreads
//! particles again, `k` grows and so does the set.
//!
//! `k` is counted on the particles that systematic resampling of the current set would keep
//! (Fox counts the bins of the new samples as they are drawn; the systematic comb keeps the same
//! particles, without drawing one by one); the set is then resampled with `n` teeth.

use crate::particles::Particles;
use crate::resampling::resample_systematic_count;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Settings of KLD-sampling.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KldConfig {
    /// ε, the bound on the K-L divergence (Fox 2003 uses 0.05 in his experiments).
    pub epsilon: f64,
    /// `z_{1−δ}`, the upper standard-normal quantile of the confidence (2.326: δ = 0.01).
    pub z: f64,
    /// Bin side in x and y (metres).
    pub bin_xy: f64,
    /// Bin side in heading (radians).
    pub bin_theta: f64,
    /// Never fewer particles than this.
    pub min_particles: usize,
    /// Never more particles than this.
    pub max_particles: usize,
}

impl Default for KldConfig {
    fn default() -> Self {
        KldConfig {
            epsilon: 0.05,
            z: 2.326,
            bin_xy: 0.5,
            bin_theta: 10f64.to_radians(),
            min_particles: 500,
            max_particles: 100_000,
        }
    }
}

impl KldConfig {
    /// The sample size of Eq. 12 of Fox 2003 for `k` occupied bins, within the bounds.
    #[must_use]
    pub fn sample_count(&self, k: usize) -> usize {
        let lo = self.min_particles.max(1);
        let hi = self.max_particles.max(lo);
        if k < 2 || !(self.epsilon > 0.0) {
            return lo;
        }
        let k1 = (k - 1) as f64;
        let a = 2.0 / (9.0 * k1);
        let n = k1 / (2.0 * self.epsilon) * (1.0 - a + a.sqrt() * self.z).powi(3);
        if n.is_finite() {
            (n.ceil() as usize).clamp(lo, hi)
        } else {
            hi
        }
    }

    /// The histogram bin of a pose.
    fn bin(&self, x: f64, y: f64, theta: f64) -> (i64, i64, i64) {
        (
            (x / self.bin_xy).floor() as i64,
            (y / self.bin_xy).floor() as i64,
            (theta.rem_euclid(std::f64::consts::TAU) / self.bin_theta).floor() as i64,
        )
    }
}

/// The number of histogram bins occupied by the particles a systematic resampling with
/// offset fraction `u ∈ [0, 1)` keeps (those with at least one tooth of the comb).
#[must_use]
pub fn occupied_bins(particles: &Particles, cfg: &KldConfig, u: f64) -> usize {
    let n = particles.len();
    let total: f64 = particles.weight.iter().sum();
    if n == 0 || !(total > 0.0 && total.is_finite()) {
        return n.min(1);
    }
    let stride = total / n as f64;
    let mut next = u * stride;
    let mut cumulative = 0.0;
    let mut bins = Vec::new();
    for j in 0..n {
        cumulative += particles.weight[j];
        if cumulative >= next {
            bins.push(cfg.bin(particles.x[j], particles.y[j], particles.theta[j]));
            next += stride * (((cumulative - next) / stride).floor() + 1.0);
        }
    }
    // The sorted keys are unique, so a parallel sort gives the same count on any thread count.
    bins.par_sort_unstable();
    bins.dedup();
    bins.len().max(1)
}

/// Resamples to the KLD sample size; returns the new particle count.
pub fn resample_kld(particles: &mut Particles, cfg: &KldConfig, seed: u64, step: u64) -> usize {
    let u = crate::resampling::comb_offset(seed, step);
    let k = occupied_bins(particles, cfg, u);
    let n = cfg.sample_count(k);
    resample_systematic_count(particles, n, u);
    n
}

/// After recovery has injected fresh poses into a resampled set: grows the set to the KLD
/// size of all its bins, injected ones included. This is how KLD-sampling grows the set after a
/// kidnapping (Fox 2003, and ROS AMCL with augmented MCL): random samples occupy many new bins,
/// so while recovery keeps injecting, the set keeps growing (up to the maximum). Returns the
/// new count.
pub fn grow_for_injections(
    particles: &mut Particles,
    cfg: &KldConfig,
    seed: u64,
    step: u64,
) -> usize {
    let u = crate::resampling::comb_offset(seed, step ^ (1 << 63));
    let n = cfg.sample_count(occupied_bins(particles, cfg, u));
    if n > particles.len() {
        resample_systematic_count(particles, n, u);
    }
    particles.len()
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::Se2;

    #[test]
    fn sample_size_follows_fox_eq_12() {
        let cfg = KldConfig {
            min_particles: 1,
            max_particles: usize::MAX,
            ..KldConfig::default()
        };
        // Fox 2003, Fig. 2 scale: ε = 0.05, δ = 0.01, k = 100 bins → about 1 350 samples.
        let n = cfg.sample_count(100);
        assert!((1300..1400).contains(&n), "{n}");
        assert!(cfg.sample_count(1000) > 10 * cfg.sample_count(50));
        assert_eq!(KldConfig::default().sample_count(1), 500);
        assert_eq!(KldConfig::default().sample_count(1_000_000), 100_000);
    }

    #[test]
    fn a_tight_set_shrinks_and_a_spread_one_grows() {
        let cfg = KldConfig::default();
        let mut tight = Particles::with_len(20_000);
        for j in 0..tight.len() {
            let f = j as f64 * 0.618;
            tight.set_pose(j, Se2::new(3.0 + 0.1 * f.sin(), 2.0 + 0.1 * f.cos(), 0.3));
        }
        assert_eq!(resample_kld(&mut tight, &cfg, 1, 0), cfg.min_particles);
        assert_eq!(tight.len(), cfg.min_particles);
        assert!((tight.weight.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        let mut spread = Particles::with_len(2_000);
        for j in 0..spread.len() {
            let f = j as f64;
            spread.set_pose(j, Se2::new((f * 0.37) % 40.0, (f * 0.91) % 30.0, f));
        }
        let n = resample_kld(&mut spread, &cfg, 1, 0);
        assert!(n > 10_000, "{n}");
        assert_eq!(spread.len(), n);
    }

    /// Particle counts of a KLD filter that converges on the synthetic scene, is then kidnapped
    /// to another place, and relocalizes.
    fn counts_over_a_kidnapping() -> (Vec<usize>, Vec<f64>) {
        use crate::synthetic_scene::{build_scene, observe};
        use crate::{FilterConfig, ParticleFilter};
        let scene = build_scene(60, 3, 2);
        let cfg = FilterConfig {
            particles: 8_000,
            kld: Some(KldConfig {
                min_particles: 200,
                max_particles: 8_000,
                ..KldConfig::default()
            }),
            ..FilterConfig::default()
        };
        let mut pf = ParticleFilter::new(&scene.map, cfg, 3).unwrap();
        let mut counts = Vec::new();
        for f in scene.frames.iter().take(25) {
            pf.step(f.pose, &f.positions, &f.view);
            counts.push(pf.particles().len());
        }
        // Kidnapped: the odometry says "still here", the robot sees another place.
        let odometry = scene.frames[24].pose;
        let elsewhere = observe(&scene.map, Se2::new(4.0, 18.0, 1.0), 3);
        for _ in 0..15 {
            pf.step(odometry, &elsewhere.positions, &elsewhere.view);
            counts.push(pf.particles().len());
        }
        (counts, pf.particles().x.clone())
    }

    #[test]
    fn the_filter_shrinks_when_converged_and_grows_after_a_kidnapping() {
        let (counts, x) = counts_over_a_kidnapping();
        println!("particle counts: {counts:?}");
        let converged = counts[24];
        assert!(converged < 1_000, "{counts:?}");
        let after = counts[25..].iter().copied().max().unwrap();
        assert!(after > 3 * converged, "{counts:?}");
        // Same seed, one thread: the same counts and particles, bit for bit.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let (again, x_again) = pool.install(counts_over_a_kidnapping);
        assert_eq!(counts, again);
        assert!(
            x.iter()
                .zip(&x_again)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }
}
