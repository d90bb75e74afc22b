//! Global localization with the hybrid map, coarse to fine (Sec. 4 of the hybrid-map paper):
//! recognition and candidate nodes (Sec. 4.1, Eq. 4–5), coarse pose per candidate (Sec. 4.2,
//! Eq. 6–16), fine pose by SSM over all candidates (Sec. 4.3, Eq. 17–28), and the fallback of
//! Sec. 4.3.3: when the confidence is not above the threshold, the coarse pose of the
//! candidate with the largest vicinity probability.
//!
//! Choices where the paper is silent: when Eq. 4 drops every candidate, the best-ranked one is
//! kept (a robot that recognized objects should still answer); candidates whose matches admit
//! no coarse pose do not enter the fine pose.

use crate::candidate_nodes::{CandidateNode, VicinityConfig, vicinity_probability};
use crate::coarse_pose::{CoarseConfig, CoarsePose, coarse_pose};
use crate::observation::Observation;
use crate::recognition::{RecognitionConfig, recognize_in_node};
use crate::stereo::StereoConfig;
use crate::topological_map::HybridMap;
use objloc_core::Se2;
use objloc_core::rng::{label, stream};
use objloc_scanmatch::DepthMap360;
use objloc_scanmatch::stochastic_scan_matching::{
    Anneal, InitialSpread, SampleSet, SsmConfig, StochasticScanMatching,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Named SSM settings for the fine pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SsmPreset {
    /// The paper's SSM exactly ([`SsmConfig::paper`]).
    Paper,
    /// objloc-scanmatch's tuned SSM ([`SsmConfig::tuned`]), for starts up to ±0.4 m / ±45°.
    Tuned,
    /// The tuned SSM narrowed to the coarse pose's accuracy (typically within a few cm and
    /// 1–2°): 60 samples per node in ±0.25 m / ±15°, a pool of 80 after the first weighting
    /// ([`SsmConfig::pool_samples`]), B halved to 50 mm / 2.5°, sharper weights (K = 20) and
    /// 6 annealing steps: about a twentieth of [`SsmPreset::Tuned`]'s similarity evaluations.
    /// Measured on the home experiment (150 positions, seed 1): mean 3.9, 5.9 mm, 0.17°, all
    /// successes (tuned: 2.9, 4.5 mm, 0.15°).
    Fast,
}

impl SsmPreset {
    /// The SSM parameters of the preset.
    #[must_use]
    pub fn config(self) -> SsmConfig {
        match self {
            SsmPreset::Paper => SsmConfig::paper(),
            SsmPreset::Tuned => SsmConfig::tuned(),
            SsmPreset::Fast => SsmConfig {
                n_samples: 60,
                initial_spread: InitialSpread::Uniform {
                    xy_m: 0.25,
                    theta_deg: 15.0,
                },
                pool_samples: Some(80),
                e_x_m: 0.05,
                e_y_m: 0.05,
                e_theta_deg: 2.5,
                sharpening_k: 20.0,
                anneal: Some(Anneal {
                    iterations: 6,
                    factor: 0.5,
                }),
                ..SsmConfig::tuned()
            },
        }
    }
}

/// Parameters of [`localize`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalizeConfig {
    /// Recognition.
    pub recognition: RecognitionConfig,
    /// Eq. 4–5.
    pub vicinity: VicinityConfig,
    /// Coarse pose.
    pub coarse: CoarseConfig,
    /// Fine pose (SSM).
    pub ssm: SsmConfig,
    /// The stereo camera (its noise model weighs the matches).
    pub stereo: StereoConfig,
    /// Keep the SSM sample sets (Fig. 16).
    pub trace: bool,
    /// Candidates whose coarse pose has fewer inliers than this share of the best candidate's
    /// do not enter the fine pose (ours; 0 is the paper, where every candidate enters). In
    /// look-alike places (similar cubicles) a node reached only through shared descriptors
    /// can have a depth map as good as the right one's; its few inliers give it away.
    pub min_inlier_share: f64,
}

impl Default for LocalizeConfig {
    fn default() -> Self {
        LocalizeConfig::with_preset(SsmPreset::Tuned)
    }
}

impl LocalizeConfig {
    /// The defaults with the SSM of `preset`.
    #[must_use]
    pub fn with_preset(preset: SsmPreset) -> Self {
        LocalizeConfig {
            recognition: RecognitionConfig::default(),
            vicinity: VicinityConfig::default(),
            coarse: CoarseConfig::default(),
            ssm: preset.config(),
            stereo: StereoConfig::default(),
            trace: false,
            min_inlier_share: 0.3,
        }
    }
}

/// One candidate node as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CandidateReport {
    /// Node index.
    pub node: usize,
    /// Node id.
    pub node_id: u32,
    /// Ids of the common objects.
    pub common_objects: Vec<u32>,
    /// Matched features over those objects.
    pub matched_features: usize,
    /// Eq. 4 (`null` for one common object).
    pub vicinity: Option<f64>,
    /// Whether Eq. 4 kept it.
    pub kept: bool,
    /// Its coarse pose, if computed.
    pub coarse: Option<CoarsePose>,
}

/// Wall time of each stage (milliseconds).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct StageTimes {
    /// Recognition and candidate nodes.
    pub recognition_ms: f64,
    /// Coarse poses.
    pub coarse_ms: f64,
    /// Fine pose.
    pub fine_ms: f64,
}

/// The outcome of [`localize`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HybridResult {
    /// Index of the node the robot is in.
    pub node: usize,
    /// Its id.
    pub node_id: u32,
    /// The robot in the node frame.
    pub pose_in_node: Se2,
    /// The robot in the map's world frame (node world pose ∘ pose in node).
    pub pose_in_world: Se2,
    /// Eq. 28 of the fine pose (0 when it could not run).
    pub confidence: f64,
    /// Whether the coarse pose of the best candidate was returned instead (Sec. 4.3.3).
    pub fell_back: bool,
    /// Whether SSM met Eq. 26 with all samples in one node.
    pub converged: bool,
    /// SSM iterations.
    pub iterations: usize,
    /// d_min of the fine pose (mm).
    pub d_min_mm: f64,
    /// Every node with a recognized object.
    pub candidates: Vec<CandidateReport>,
    /// Time per stage.
    pub timing: StageTimes,
    /// The SSM sample sets (when traced) and the node index of each candidate in them.
    #[serde(skip)]
    pub trace: (Vec<SampleSet>, Vec<usize>),
}

/// Why no pose could be given.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error, Serialize)]
pub enum LocalizeError {
    /// The map has no nodes.
    #[error("the hybrid map has no nodes")]
    EmptyMap,
    /// No object of any node was recognized.
    #[error("no object of the map was recognized ({0} features perceived)")]
    NoObjectsRecognized(usize),
    /// Objects were recognized but no candidate admitted a coarse pose.
    #[error("objects were recognized but their matches admit no coarse pose")]
    NoCoarsePose,
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Sec. 4.1: candidate nodes (every node with a recognized object) and Eq. 4.
#[must_use]
pub fn find_candidates(
    map: &HybridMap,
    obs: &Observation,
    cfg: &LocalizeConfig,
) -> Vec<CandidateNode> {
    (0..map.nodes.len())
        .into_par_iter()
        .filter_map(|k| {
            let objects = recognize_in_node(&map.nodes[k], obs, &cfg.recognition, &cfg.stereo);
            (!objects.is_empty()).then(|| CandidateNode {
                node: k,
                vicinity: vicinity_probability(&objects, &cfg.vicinity),
                objects,
            })
        })
        .collect()
}

/// Localizes the robot from what it perceives, `obs`, in `map`; random draws from `seed`.
///
/// # Errors
/// [`LocalizeError`] when the map is empty, nothing is recognized, or no coarse pose exists.
pub fn localize(
    map: &HybridMap,
    obs: &Observation,
    cfg: &LocalizeConfig,
    seed: u64,
) -> Result<HybridResult, LocalizeError> {
    if map.nodes.is_empty() {
        return Err(LocalizeError::EmptyMap);
    }
    let t0 = Instant::now();
    let candidates = find_candidates(map, obs, cfg);
    let mut kept: Vec<bool> = candidates
        .iter()
        .map(|c| c.is_kept(&cfg.vicinity))
        .collect();
    let rank = |c: &CandidateNode| c.rank_key(&cfg.vicinity);
    let best_ranked = (0..candidates.len()).max_by(|&a, &b| {
        rank(&candidates[a])
            .partial_cmp(&rank(&candidates[b]))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let Some(best_ranked) = best_ranked else {
        return Err(LocalizeError::NoObjectsRecognized(obs.features.len()));
    };
    if !kept.iter().any(|&k| k) {
        kept[best_ranked] = true;
    }
    let recognition_ms = ms(t0);
    let t1 = Instant::now();
    let coarse: Vec<Option<CoarsePose>> = candidates
        .iter()
        .zip(&kept)
        .map(|(c, &keep)| {
            let matches: Vec<_> = c
                .objects
                .iter()
                .flat_map(|o| o.matches.iter().copied())
                .collect();
            let mut rng = stream(seed, &[label::MATCHER, 1, c.node as u64]);
            keep.then(|| coarse_pose(&matches, &cfg.coarse, &mut rng))
                .flatten()
        })
        .collect();
    let coarse_ms = ms(t1);
    let t2 = Instant::now();
    let most = coarse
        .iter()
        .flatten()
        .map(|c| c.inliers)
        .max()
        .unwrap_or(0) as f64;
    let entered: Vec<usize> = (0..candidates.len())
        .filter(|&i| coarse[i].is_some_and(|c| c.inliers as f64 >= cfg.min_inlier_share * most))
        .collect();
    if entered.is_empty() {
        return Err(LocalizeError::NoCoarsePose);
    }
    let refs: Vec<(&DepthMap360, Se2)> = entered
        .iter()
        .filter_map(|&i| Some((&map.nodes[candidates[i].node].depth_map, coarse[i]?.pose)))
        .collect();
    let mut rng = stream(seed, &[label::MATCHER, 2]);
    let ssm = StochasticScanMatching { config: cfg.ssm };
    let (fine, trace) = if cfg.trace {
        ssm.trace_candidates(&refs, &obs.depth_map, &mut rng)
            .map_or((None, Vec::new()), |(m, t)| (Some(m), t))
    } else {
        (
            ssm.align_candidates(&refs, &obs.depth_map, &mut rng),
            Vec::new(),
        )
    };
    let fine_ms = ms(t2);
    let fallback = *entered
        .iter()
        .max_by(|&&a, &&b| {
            rank(&candidates[a])
                .partial_cmp(&rank(&candidates[b]))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .unwrap_or(&entered[0]);
    let accepted = fine
        .as_ref()
        .filter(|f| f.result.confidence > cfg.ssm.accept_confidence);
    let (chosen, pose) = match accepted {
        Some(f) => (entered[f.node], f.result.pose),
        None => (fallback, coarse[fallback].map_or(Se2::IDENTITY, |c| c.pose)),
    };
    let node = candidates[chosen].node;
    let reports = candidates
        .iter()
        .enumerate()
        .map(|(i, c)| CandidateReport {
            node: c.node,
            node_id: map.nodes[c.node].id,
            common_objects: c.objects.iter().map(|o| o.id).collect(),
            matched_features: c.objects.iter().map(|o| o.matches.len()).sum(),
            vicinity: c.vicinity,
            kept: kept[i],
            coarse: coarse[i],
        })
        .collect();
    let trace_nodes = entered.iter().map(|&i| candidates[i].node).collect();
    Ok(HybridResult {
        node,
        node_id: map.nodes[node].id,
        pose_in_node: pose,
        pose_in_world: map.nodes[node].world_pose * pose,
        confidence: fine.as_ref().map_or(0.0, |f| f.result.confidence),
        fell_back: accepted.is_none(),
        converged: fine.as_ref().is_some_and(|f| f.result.converged),
        iterations: fine.as_ref().map_or(0, |f| f.result.iterations),
        d_min_mm: fine.as_ref().map_or(f64::INFINITY, |f| f.result.score),
        candidates: reports,
        timing: StageTimes {
            recognition_ms,
            coarse_ms,
            fine_ms,
        },
        trace: (trace, trace_nodes),
    })
}
