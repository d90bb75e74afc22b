//! The sampling steps of stochastic scan matching (Sec. 4.3 of the hybrid-map paper): initial
//! samples (Eq. 17), weights (Eq. 19–24), selection and prediction (Eq. 25, 18), the spread of
//! Eq. 26 and the weighted mean of Eq. 27. Samples carry the index of their candidate node.
//!
//! The similarities of a sample set (the costly part) are computed in parallel: they draw no
//! random numbers, so the result does not depend on the thread count.

use crate::similarity::{Comparator, Similarity};
use crate::ssm_config::InitialSpread;
use crate::stochastic_scan_matching::StochasticScanMatching;
use objloc_core::Se2;
use objloc_core::angle::circular_mean;
use objloc_core::rng::Rng;
use rand::RngExt;
use rand_distr::StandardNormal;
use rayon::prelude::*;

/// The sample set of one iteration; sample n hypothesises pose `poses[n]` in node `nodes[n]`.
pub(crate) struct Samples {
    pub(crate) poses: Vec<Se2>,
    pub(crate) nodes: Vec<usize>,
    pub(crate) weights: Vec<f64>,
    /// The smallest d_t and its node.
    pub(crate) best: (Similarity, usize),
}

impl StochasticScanMatching {
    /// One normal draw of B·w scaled by `scale`.
    pub(crate) fn noise(&self, rng: &mut Rng, scale: f64) -> Se2 {
        let c = &self.config;
        let (wx, wy, wt): (f64, f64, f64) = (
            rng.sample(StandardNormal),
            rng.sample(StandardNormal),
            rng.sample(StandardNormal),
        );
        Se2 {
            x: scale * c.e_x_m * wx,
            y: scale * c.e_y_m * wy,
            theta: scale * c.e_theta_deg.to_radians() * wt,
        }
    }

    /// Eq. 17 (or the uniform option) around one coarse pose.
    pub(crate) fn initial_samples(&self, x0: Se2, rng: &mut Rng) -> Vec<Se2> {
        (0..self.config.n_samples.max(1))
            .map(|_| match self.config.initial_spread {
                InitialSpread::Gaussian => add(x0, self.noise(rng, self.config.q)),
                InitialSpread::Uniform { xy_m, theta_deg } => {
                    let mut u = || 2.0 * rng.random::<f64>() - 1.0;
                    add(
                        x0,
                        Se2 {
                            x: xy_m * u(),
                            y: xy_m * u(),
                            theta: theta_deg.to_radians() * u(),
                        },
                    )
                }
            })
            .collect()
    }

    /// Eq. 19–24: sharpened, normalised weights (one p_max over all candidate nodes).
    pub(crate) fn weigh(&self, cmps: &[Comparator], poses: Vec<Se2>, nodes: Vec<usize>) -> Samples {
        let min_bins = self.config.min_valid_bins;
        let sims: Vec<Similarity> = poses
            .par_iter()
            .zip(nodes.par_iter())
            .with_min_len(64)
            .map(|(p, &k)| cmps[k].similarity(p))
            .collect();
        let p: Vec<f64> = sims
            .iter()
            .map(|s| {
                if s.valid_bins >= min_bins {
                    1.0 / (1.0 + s.mean_abs_diff_mm)
                } else {
                    0.0
                }
            })
            .collect();
        let p_max = p.iter().copied().fold(0.0, f64::max);
        let none = (
            Similarity {
                mean_abs_diff_mm: f64::INFINITY,
                valid_bins: 0,
            },
            0,
        );
        let best = sims
            .iter()
            .zip(&nodes)
            .filter(|(s, _)| s.valid_bins >= min_bins)
            .min_by(|a, b| a.0.mean_abs_diff_mm.total_cmp(&b.0.mean_abs_diff_mm))
            .map_or(none, |(s, &k)| (*s, k));
        // Eq. 24 with G = K / p_max: exp(−K·(1 − p/p_max)); zero-overlap samples stay at 0.
        let k = self.config.sharpening_k;
        let mut weights: Vec<f64> = if p_max > 0.0 {
            p.iter()
                .map(|&pn| {
                    if pn > 0.0 {
                        (-k * (1.0 - pn / p_max)).exp()
                    } else {
                        0.0
                    }
                })
                .collect()
        } else {
            vec![1.0; p.len()]
        };
        let total: f64 = weights.iter().sum();
        weights.iter_mut().for_each(|w| *w /= total);
        Samples {
            poses,
            nodes,
            weights,
            best,
        }
    }

    /// Steps 1–2 (Eq. 25, 18): `count` draws by binary subdivision of the cumulative weights,
    /// each predicted with B scaled by `scale`.
    pub(crate) fn resample(
        &self,
        s: &Samples,
        rng: &mut Rng,
        scale: f64,
        count: usize,
    ) -> (Vec<Se2>, Vec<usize>) {
        let mut cumulative = Vec::with_capacity(s.weights.len());
        let mut c = 0.0;
        for w in &s.weights {
            c += w;
            cumulative.push(c);
        }
        let last = s.poses.len() - 1;
        (0..count.max(1))
            .map(|_| {
                let r: f64 = rng.random::<f64>() * c;
                let j = cumulative.partition_point(|&cj| cj < r).min(last);
                (add(s.poses[j], self.noise(rng, scale)), s.nodes[j])
            })
            .unzip()
    }
}

/// Adds a perturbation componentwise in the reference frame (as Eq. 17 and 18 add vectors).
pub(crate) fn add(a: Se2, d: Se2) -> Se2 {
    Se2::new(a.x + d.x, a.y + d.y, a.theta + d.theta)
}

/// Eq. 26: mean distance of the sample positions to their mean (metres).
pub(crate) fn spread(poses: &[Se2]) -> f64 {
    let n = poses.len() as f64;
    let (mx, my) = (
        poses.iter().map(|p| p.x).sum::<f64>() / n,
        poses.iter().map(|p| p.y).sum::<f64>() / n,
    );
    poses
        .iter()
        .map(|p| (p.x - mx).hypot(p.y - my))
        .sum::<f64>()
        / n
}

/// Eq. 27 with a circular mean for θ; the weights are normalised here, so a subset of a
/// sample set (one node's samples) is averaged correctly.
pub(crate) fn weighted_mean(poses: &[Se2], weights: &[f64]) -> Option<Se2> {
    let total = weights.iter().sum::<f64>();
    if total.is_nan() || total <= 0.0 {
        return None;
    }
    let x = poses.iter().zip(weights).map(|(p, w)| p.x * w).sum::<f64>() / total;
    let y = poses.iter().zip(weights).map(|(p, w)| p.y * w).sum::<f64>() / total;
    let thetas: Vec<f64> = poses.iter().map(|p| p.theta).collect();
    Some(Se2::new(x, y, circular_mean(&thetas, weights)?))
}
