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
//! e_θ = 5° prediction noise), d_t read from a polar table ([`Comparison::Lookup`]) rather
//! than rendered, and `polish`, a final point-to-point ICP on the raw points. `pool_samples`
//! (off in both) shrinks the pooled sample set after the first weighting.
//!
//! [`StochasticScanMatching::align_candidates`] is the pooled SSM over candidate nodes of
//! Sec. 4.3.3, [`StochasticScanMatching::trace_candidates`] the same with every iteration's
//! samples (Fig. 16), [`StochasticScanMatching::align_depth_maps`] one pair of depth maps, and
//! [`ScanMatcher::align`] one pair of scans.
//!
//! Both scans become depth maps by [`DepthMap360::from_polyline`] (depth *at* each whole
//! degree), and the moved current map is sampled the same way (see [`crate::similarity`]).

use crate::depth_map::DepthMap360;
use crate::icp_point_to_point::IcpPointToPoint;
use crate::matcher::{MatchResult, ScanMatcher};
use crate::scan::Scan;
use crate::similarity::{Comparator, Similarity, confidence};
pub use crate::ssm_config::{Anneal, Comparison, InitialSpread, SsmConfig};
use crate::ssm_sampling::{Samples, spread, weighted_mean};
use objloc_core::Se2;
use objloc_core::rng::Rng;
use serde::Serialize;

/// The stochastic scan matcher.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StochasticScanMatching {
    /// Parameters.
    pub config: SsmConfig,
}

/// The outcome of SSM over several candidate nodes (Sec. 4.3.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CandidateMatch {
    /// Index of the node the samples converged into (the correct node).
    pub node: usize,
    /// The fine pose relative to that node, its d_min and confidence (Eq. 27, 28).
    pub result: MatchResult,
}

/// The samples of one iteration, kept by [`StochasticScanMatching::trace_candidates`] (the
/// hybrid-map paper's Fig. 16).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampleSet {
    /// Iteration (0 = the initial samples of Eq. 17).
    pub iteration: usize,
    /// Sample poses, each in the frame of its node.
    pub poses: Vec<Se2>,
    /// Index (into the candidates) of each sample's node.
    pub nodes: Vec<usize>,
}

impl StochasticScanMatching {
    /// Step 4: all samples in one node and Eq. 26 holds there.
    fn is_converged(&self, s: &Samples) -> bool {
        s.nodes.iter().all(|&k| k == s.nodes[0]) && spread(&s.poses) < self.config.d_threshold_m
    }

    /// SSM over candidate nodes, each a reference depth map with the coarse pose of the robot
    /// relative to it (Sec. 4.3): n_s samples per node (Eq. 17), pooled resampling until all
    /// samples converge into one node (Step 4). `None` when no candidate can be compared.
    pub fn align_candidates(
        &self,
        candidates: &[(&DepthMap360, Se2)],
        current: &DepthMap360,
        rng: &mut Rng,
    ) -> Option<CandidateMatch> {
        self.run(candidates, current, rng, None)
    }

    /// [`StochasticScanMatching::align_candidates`], also returning every iteration's samples
    /// (the same random draws, so the same result).
    pub fn trace_candidates(
        &self,
        candidates: &[(&DepthMap360, Se2)],
        current: &DepthMap360,
        rng: &mut Rng,
    ) -> Option<(CandidateMatch, Vec<SampleSet>)> {
        let mut sets = Vec::new();
        let m = self.run(candidates, current, rng, Some(&mut sets))?;
        Some((m, sets))
    }

    fn run(
        &self,
        candidates: &[(&DepthMap360, Se2)],
        current: &DepthMap360,
        rng: &mut Rng,
        mut trace: Option<&mut Vec<SampleSet>>,
    ) -> Option<CandidateMatch> {
        let cfg = &self.config;
        if current.valid_count() == 0 || candidates.iter().all(|(r, _)| r.valid_count() == 0) {
            return None;
        }
        let cap = cfg.max_bin_difference_m.unwrap_or(f64::INFINITY);
        let cmps: Vec<Comparator> = candidates
            .iter()
            .map(|(r, _)| Comparator::new(cfg.comparison, r, current, cap))
            .collect();
        let (mut poses, mut nodes) = (Vec::new(), Vec::new());
        for (k, (_, x0)) in candidates.iter().enumerate() {
            poses.extend(self.initial_samples(*x0, rng));
            nodes.resize(poses.len(), k);
        }
        let pool = cfg.pool_samples.unwrap_or(poses.len());
        let mut record = |iteration: usize, poses: &[Se2], nodes: &[usize]| {
            if let Some(sets) = trace.as_deref_mut() {
                sets.push(SampleSet {
                    iteration,
                    poses: poses.to_vec(),
                    nodes: nodes.to_vec(),
                });
            }
        };
        record(0, &poses, &nodes);
        let mut samples = self.weigh(&cmps, poses, nodes);
        let (mut iterations, mut converged) = (0, self.is_converged(&samples));
        let factor = cfg.anneal.map_or(1.0, |a| a.factor);
        // Eq. 26 decides when the paper's iteration ends; annealing steps follow with B scaled
        // by factor^k.
        let mut k = 0;
        loop {
            let scale = if !converged && iterations < cfg.max_iterations {
                1.0
            } else if k < cfg.anneal.map_or(0, |a| a.iterations) {
                k += 1;
                factor.powi(k as i32)
            } else {
                break;
            };
            let (poses, nodes) = self.resample(&samples, rng, scale, pool);
            record(iterations + 1, &poses, &nodes);
            samples = self.weigh(&cmps, poses, nodes);
            iterations += 1;
            if k == 0 {
                converged = self.is_converged(&samples);
            }
        }
        Some(self.estimate(&samples, candidates, iterations, converged))
    }

    /// Sec. 4.3.3: the node holding the most weight, Eq. 27 over its samples, Eq. 28.
    fn estimate(
        &self,
        s: &Samples,
        candidates: &[(&DepthMap360, Se2)],
        iterations: usize,
        converged: bool,
    ) -> CandidateMatch {
        let mut mass = vec![0.0f64; candidates.len()];
        s.nodes
            .iter()
            .zip(&s.weights)
            .for_each(|(&k, w)| mass[k] += w);
        let node = (0..mass.len())
            .max_by(|&a, &b| mass[a].total_cmp(&mass[b]))
            .unwrap_or(0);
        let mine: Vec<usize> = (0..s.poses.len()).filter(|&n| s.nodes[n] == node).collect();
        let poses: Vec<Se2> = mine.iter().map(|&n| s.poses[n]).collect();
        let weights: Vec<f64> = mine.iter().map(|&n| s.weights[n]).collect();
        let pose = weighted_mean(&poses, &weights).unwrap_or(candidates[node].1);
        // d_min of the chosen node (Eq. 28 is about the estimate's node).
        let best = if s.best.1 == node {
            s.best.0
        } else {
            Similarity {
                mean_abs_diff_mm: f64::INFINITY,
                valid_bins: 0,
            }
        };
        let confidence = confidence(&best, self.config.gamma_per_mm, self.config.min_valid_bins);
        let result = MatchResult {
            pose,
            score: best.mean_abs_diff_mm,
            confidence,
            iterations,
            converged,
        };
        CandidateMatch { node, result }
    }

    /// Aligns two horizontal depth maps (the paper's representation): one candidate node.
    pub fn align_depth_maps(
        &self,
        reference: &DepthMap360,
        current: &DepthMap360,
        initial: Se2,
        rng: &mut Rng,
    ) -> MatchResult {
        self.align_candidates(&[(reference, initial)], current, rng)
            .map_or(MatchResult::failed(initial), |m| m.result)
    }

    /// Whether a result passes the paper's acceptance threshold (confidence > 0.5).
    #[must_use]
    pub fn accepts(&self, result: &MatchResult) -> bool {
        result.confidence > self.config.accept_confidence
    }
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
