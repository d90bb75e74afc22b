//! Stochastic scan matching (SSM), Sec. 4.3 of the hybrid-map paper (Eq. 17–28), read as
//! DESIGN.md says, on 360-bin horizontal depth maps ([`DepthMap360`]).
//!
//! 1. Initialisation (Eq. 17): n_s samples s₀ = x̂₀ + q·B·w, B = diag(e_x, e_y, e_θ), w standard
//!    normal; or, as the option [`InitialSpread::Uniform`], uniform over a window around x̂₀.
//! 2. Weights (Eq. 19–24): d_t from [`crate::similarity`]; p = 1 / (1 + d_t) (Eq. 23, d_t in mm),
//!    sharpened p' ∝ exp(−G·(p_max − p)) with G = K / p_max (Eq. 24). A sample overlapping the
//!    reference in fewer than `min_valid_bins` bins has no d_t and gets weight 0 (our choice,
//!    Eq. 28's rule carried over).
//! 3. Iteration: select by binary search in the cumulative weights (Step 1, Eq. 25), predict
//!    s = s' + B·w (Eq. 18), weigh (Step 3), until the samples' mean distance to their mean is
//!    under D_threshold (Eq. 26) or `max_iterations` (our cap: the paper has none).
//! 4. Estimate (Eq. 27): the weighted mean of the samples (circular mean for θ); confidence
//!    (Eq. 28) from the sample with the smallest d_t.
//!
//! Options beyond the paper, off in [`SsmConfig::paper`] and on in [`SsmConfig::tuned`]: a
//! uniform initial spread, a cap on each bin's |Δz| (a truncated mean), `anneal` (after
//! convergence, B shrunk by a factor per iteration, so the estimate is not blurred by the
//! e_θ = 5° prediction noise), and `polish`, a final point-to-point ICP on the raw points.
//!
//! Both scans become depth maps by [`DepthMap360::from_polyline`] (depth *at* each whole
//! degree), and the moved current map is sampled the same way (see [`crate::similarity`]).

use crate::depth_map::DepthMap360;
use crate::icp_point_to_point::IcpPointToPoint;
use crate::matcher::{MatchResult, ScanMatcher};
use crate::scan::Scan;
use crate::similarity::{DepthComparator, Similarity, confidence};
pub use crate::ssm_config::{Anneal, InitialSpread, SsmConfig};
use objloc_core::Se2;
use objloc_core::angle::circular_mean;
use objloc_core::rng::Rng;
use rand::RngExt;
use rand_distr::StandardNormal;

/// The stochastic scan matcher.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StochasticScanMatching {
    /// Parameters.
    pub config: SsmConfig,
}

/// The sample set of one iteration.
struct Samples {
    poses: Vec<Se2>,
    weights: Vec<f64>,
    best: Similarity,
}

impl StochasticScanMatching {
    /// One normal draw of B·w scaled by `scale`.
    fn noise(&self, rng: &mut Rng, scale: f64) -> Se2 {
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

    /// Eq. 17 (or the uniform option).
    fn initial_samples(&self, x0: Se2, rng: &mut Rng) -> Vec<Se2> {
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

    /// Eq. 19–24: sharpened, normalised weights and the best similarity.
    fn weigh(&self, cmp: &DepthComparator, poses: Vec<Se2>) -> Samples {
        let sims: Vec<Similarity> = poses.iter().map(|p| cmp.similarity(p)).collect();
        let p: Vec<f64> = sims
            .iter()
            .map(|s| {
                if s.valid_bins >= self.config.min_valid_bins {
                    1.0 / (1.0 + s.mean_abs_diff_mm)
                } else {
                    0.0
                }
            })
            .collect();
        let p_max = p.iter().copied().fold(0.0, f64::max);
        let best = *sims
            .iter()
            .filter(|s| s.valid_bins >= self.config.min_valid_bins)
            .min_by(|a, b| a.mean_abs_diff_mm.total_cmp(&b.mean_abs_diff_mm))
            .unwrap_or(&Similarity {
                mean_abs_diff_mm: f64::INFINITY,
                valid_bins: 0,
            });
        let mut weights: Vec<f64> = if p_max > 0.0 {
            // Eq. 24 with G = K / p_max: exp(−K·(1 − p/p_max)); zero-overlap samples stay at 0.
            p.iter()
                .map(|&pn| {
                    if pn > 0.0 {
                        (-self.config.sharpening_k * (1.0 - pn / p_max)).exp()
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
            weights,
            best,
        }
    }

    /// Steps 1–2 (Eq. 25, 18): resample by binary subdivision of the cumulative weights, predict.
    fn resample(&self, s: &Samples, rng: &mut Rng, scale: f64) -> Vec<Se2> {
        let mut cumulative = Vec::with_capacity(s.weights.len());
        let mut c = 0.0;
        for w in &s.weights {
            c += w;
            cumulative.push(c);
        }
        let last = s.poses.len() - 1;
        (0..s.poses.len())
            .map(|_| {
                let r: f64 = rng.random::<f64>() * c;
                let j = cumulative.partition_point(|&cj| cj < r).min(last);
                add(s.poses[j], self.noise(rng, scale))
            })
            .collect()
    }

    /// Aligns two horizontal depth maps (the paper's representation).
    pub fn align_depth_maps(
        &self,
        reference: &DepthMap360,
        current: &DepthMap360,
        initial: Se2,
        rng: &mut Rng,
    ) -> MatchResult {
        let cfg = &self.config;
        let cmp = DepthComparator::new(reference, current)
            .with_cap(cfg.max_bin_difference_m.unwrap_or(f64::INFINITY));
        if cmp.current_bins() == 0 || reference.valid_count() == 0 {
            return MatchResult::failed(initial);
        }
        let mut samples = self.weigh(&cmp, self.initial_samples(initial, rng));
        let (mut iterations, mut converged) = (0, spread(&samples.poses) < cfg.d_threshold_m);
        while !converged && iterations < cfg.max_iterations {
            samples = self.weigh(&cmp, self.resample(&samples, rng, 1.0));
            iterations += 1;
            converged = spread(&samples.poses) < cfg.d_threshold_m;
        }
        if let Some(a) = cfg.anneal {
            for k in 1..=a.iterations {
                samples = self.weigh(&cmp, self.resample(&samples, rng, a.factor.powi(k as i32)));
                iterations += 1;
            }
        }
        let pose = weighted_mean(&samples.poses, &samples.weights).unwrap_or(initial);
        let best = samples.best;
        MatchResult {
            pose,
            score: best.mean_abs_diff_mm,
            confidence: confidence(&best, cfg.gamma_per_mm, cfg.min_valid_bins),
            iterations,
            converged,
        }
    }

    /// Whether a result passes the paper's acceptance threshold (confidence > 0.5).
    #[must_use]
    pub fn accepts(&self, result: &MatchResult) -> bool {
        result.confidence > self.config.accept_confidence
    }
}

/// Adds a perturbation componentwise in the reference frame (as Eq. 17 and 18 add vectors).
fn add(a: Se2, d: Se2) -> Se2 {
    Se2::new(a.x + d.x, a.y + d.y, a.theta + d.theta)
}

/// Eq. 26: mean distance of the sample positions to their mean (metres).
fn spread(poses: &[Se2]) -> f64 {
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

/// Eq. 27 with a circular mean for θ.
fn weighted_mean(poses: &[Se2], weights: &[f64]) -> Option<Se2> {
    let x = poses.iter().zip(weights).map(|(p, w)| p.x * w).sum::<f64>();
    let y = poses.iter().zip(weights).map(|(p, w)| p.y * w).sum::<f64>();
    let thetas: Vec<f64> = poses.iter().map(|p| p.theta).collect();
    Some(Se2::new(x, y, circular_mean(&thetas, weights)?))
}

impl ScanMatcher for StochasticScanMatching {
    fn name(&self) -> String {
        let c = &self.config;
        let mut name = String::from("ssm");
        if (SsmConfig { polish: None, ..*c }) != SsmConfig::paper() {
            name.push_str("-tuned");
        }
        if c.polish.is_some() {
            name.push_str("+icp");
        }
        name
    }

    /// Samples both scans (points in scan order) into 360-bin depth maps with
    /// [`DepthMap360::from_polyline`] (bins outside a 180° field of view stay missing)
    /// and runs [`StochasticScanMatching::align_depth_maps`]; `score` is d_min (mm) and
    /// `confidence` Eq. 28 (of the SSM estimate, before any polish).
    fn align(&self, reference: &Scan, current: &Scan, initial: Se2, rng: &mut Rng) -> MatchResult {
        let (r, c) = (
            DepthMap360::from_polyline(&reference.points),
            DepthMap360::from_polyline(&current.points),
        );
        let mut result = self.align_depth_maps(&r, &c, initial, rng);
        if let Some(config) = self.config.polish
            && result.confidence > 0.0
        {
            let icp = IcpPointToPoint { config }.align(reference, current, result.pose, rng);
            result.pose = icp.pose;
            result.iterations += icp.iterations;
        }
        result
    }
}
