//! The fine pose (Sec. 4.3 of the hybrid-map paper): stochastic scan matching (SSM, Eq. 17–27)
//! over all candidate nodes at once, each seeded by its coarse pose, with the confidence of
//! Eq. 28.
//!
//! This is the pooled SSM of `objloc_scanmatch::StochasticScanMatching::align_candidates`
//! (n_s samples per candidate node, Eq. 17; resampled as one pool until all samples are in one
//! node and Eq. 26 holds; Eq. 27 in that node), drawing the same random numbers in the same
//! order, so for one seed it gives the same result (tested; the weighted mean is normalised
//! within the chosen node, which matters only when the samples did not converge). Two things are added:
//! the similarity of every sample (Eq. 20–22, the costly part) is computed in parallel, which
//! does not change the result (it draws no random numbers), and the sample sets can be traced
//! for the convergence figure (Fig. 16).

use objloc_core::Se2;
use objloc_core::angle::circular_mean;
use objloc_core::rng::Rng;
use objloc_scanmatch::DepthMap360;
use objloc_scanmatch::matcher::MatchResult;
use objloc_scanmatch::similarity::{DepthComparator, Similarity, confidence};
use objloc_scanmatch::stochastic_scan_matching::{InitialSpread, SsmConfig};
use rand::RngExt;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::Serialize;

/// Options of [`fine_pose`] beyond the SSM parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct FineOptions {
    /// Keep every iteration's samples (Fig. 16).
    pub trace: bool,
    /// Resample the pool down to this many samples after the first weighting (ours: the
    /// paper keeps n_s per candidate node throughout; once the pool has mostly moved into one
    /// node, n_s samples in all suffice). `None` keeps the pool size, as objloc-scanmatch does.
    pub pool_samples: Option<usize>,
}

/// The samples of one iteration, for Fig. 16.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampleSet {
    /// Iteration (0 = the initial samples of Eq. 17).
    pub iteration: usize,
    /// Sample poses, each in the frame of its node.
    pub poses: Vec<Se2>,
    /// Index (into the candidates) of each sample's node.
    pub nodes: Vec<usize>,
}

/// What the fine pose returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FinePose {
    /// Index (into the candidates) of the node the samples converged into.
    pub candidate: usize,
    /// Eq. 27 pose in that node, d_min (mm), Eq. 28 confidence, iterations, convergence.
    pub result: MatchResult,
    /// The sample sets of every iteration when tracing was asked for.
    pub trace: Vec<SampleSet>,
}

struct Samples {
    poses: Vec<Se2>,
    nodes: Vec<usize>,
    weights: Vec<f64>,
    best: (Similarity, usize),
}

fn noise(cfg: &SsmConfig, rng: &mut Rng, scale: f64) -> Se2 {
    let (wx, wy, wt): (f64, f64, f64) = (
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
    );
    Se2 {
        x: scale * cfg.e_x_m * wx,
        y: scale * cfg.e_y_m * wy,
        theta: scale * cfg.e_theta_deg.to_radians() * wt,
    }
}

fn add(a: Se2, d: Se2) -> Se2 {
    Se2::new(a.x + d.x, a.y + d.y, a.theta + d.theta)
}

/// Eq. 17 (or the uniform window of the tuned variant) around one coarse pose.
fn initial_samples(cfg: &SsmConfig, x0: Se2, rng: &mut Rng) -> Vec<Se2> {
    (0..cfg.n_samples.max(1))
        .map(|_| match cfg.initial_spread {
            InitialSpread::Gaussian => add(x0, noise(cfg, rng, cfg.q)),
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

/// Eq. 19–24, the similarities in parallel.
fn weigh(cfg: &SsmConfig, cmps: &[DepthComparator], poses: Vec<Se2>, nodes: Vec<usize>) -> Samples {
    let min_bins = cfg.min_valid_bins;
    let sims: Vec<Similarity> = poses
        .par_iter()
        .zip(nodes.par_iter())
        .with_min_len(16)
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
    let k = cfg.sharpening_k;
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

/// Steps 1–2 (Eq. 25, 18).
fn resample(
    cfg: &SsmConfig,
    s: &Samples,
    rng: &mut Rng,
    scale: f64,
    count: Option<usize>,
) -> (Vec<Se2>, Vec<usize>) {
    let mut cumulative = Vec::with_capacity(s.weights.len());
    let mut c = 0.0;
    for w in &s.weights {
        c += w;
        cumulative.push(c);
    }
    let last = s.poses.len() - 1;
    (0..count.unwrap_or(s.poses.len()).max(1))
        .map(|_| {
            let r: f64 = rng.random::<f64>() * c;
            let j = cumulative.partition_point(|&cj| cj < r).min(last);
            (add(s.poses[j], noise(cfg, rng, scale)), s.nodes[j])
        })
        .unzip()
}

/// Eq. 26: mean distance of the sample positions to their mean.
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

fn converged(cfg: &SsmConfig, s: &Samples) -> bool {
    s.nodes.iter().all(|&k| k == s.nodes[0]) && spread(&s.poses) < cfg.d_threshold_m
}

/// SSM over the candidate nodes `(reference depth map, coarse pose)` for the robot's depth map
/// `current`; `None` when nothing can be compared.
pub fn fine_pose(
    candidates: &[(&DepthMap360, Se2)],
    current: &DepthMap360,
    cfg: &SsmConfig,
    rng: &mut Rng,
    options: FineOptions,
) -> Option<FinePose> {
    let (trace, pool) = (options.trace, options.pool_samples);
    let cap = cfg.max_bin_difference_m.unwrap_or(f64::INFINITY);
    let cmps: Vec<DepthComparator> = candidates
        .iter()
        .map(|(r, _)| DepthComparator::new(r, current).with_cap(cap))
        .collect();
    if current.valid_count() == 0 || candidates.iter().all(|(r, _)| r.valid_count() == 0) {
        return None;
    }
    let (mut poses, mut nodes) = (Vec::new(), Vec::new());
    for (k, (_, x0)) in candidates.iter().enumerate() {
        poses.extend(initial_samples(cfg, *x0, rng));
        nodes.resize(poses.len(), k);
    }
    let mut sets = Vec::new();
    let mut record = |it: usize, p: &[Se2], n: &[usize]| {
        if trace {
            sets.push(SampleSet {
                iteration: it,
                poses: p.to_vec(),
                nodes: n.to_vec(),
            });
        }
    };
    record(0, &poses, &nodes);
    let mut samples = weigh(cfg, &cmps, poses, nodes);
    let (mut iterations, mut done) = (0, converged(cfg, &samples));
    let anneal = cfg.anneal.map_or(0, |a| a.iterations);
    while !done && iterations < cfg.max_iterations {
        let (poses, nodes) = resample(cfg, &samples, rng, 1.0, pool);
        record(iterations + 1, &poses, &nodes);
        samples = weigh(cfg, &cmps, poses, nodes);
        iterations += 1;
        done = converged(cfg, &samples);
    }
    for k in 1..=anneal {
        let scale = cfg.anneal.map_or(1.0, |a| a.factor).powi(k as i32);
        let (poses, nodes) = resample(cfg, &samples, rng, scale, pool);
        record(iterations + 1, &poses, &nodes);
        samples = weigh(cfg, &cmps, poses, nodes);
        iterations += 1;
    }
    let (candidate, result) = estimate(cfg, &samples, candidates, iterations, done);
    Some(FinePose {
        candidate,
        result,
        trace: sets,
    })
}

/// Sec. 4.3.3: the node with the most weight, Eq. 27 over its samples, Eq. 28.
fn estimate(
    cfg: &SsmConfig,
    s: &Samples,
    candidates: &[(&DepthMap360, Se2)],
    iterations: usize,
    converged: bool,
) -> (usize, MatchResult) {
    let mut mass = vec![0.0f64; candidates.len()];
    s.nodes
        .iter()
        .zip(&s.weights)
        .for_each(|(&k, w)| mass[k] += w);
    let node = (0..mass.len())
        .max_by(|&a, &b| mass[a].total_cmp(&mass[b]))
        .unwrap_or(0);
    let mine: Vec<usize> = (0..s.poses.len()).filter(|&n| s.nodes[n] == node).collect();
    let weights: Vec<f64> = mine.iter().map(|&n| s.weights[n]).collect();
    // Normalised within the node: scanmatch's estimate leaves the weights unnormalised, which
    // shrinks x, y towards 0 when the samples did not all converge into the node.
    let total = weights.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    let x = mine
        .iter()
        .map(|&n| s.poses[n].x * s.weights[n])
        .sum::<f64>()
        / total;
    let y = mine
        .iter()
        .map(|&n| s.poses[n].y * s.weights[n])
        .sum::<f64>()
        / total;
    let thetas: Vec<f64> = mine.iter().map(|&n| s.poses[n].theta).collect();
    let pose = circular_mean(&thetas, &weights).map_or(candidates[node].1, |t| Se2::new(x, y, t));
    let best = if s.best.1 == node {
        s.best.0
    } else {
        Similarity {
            mean_abs_diff_mm: f64::INFINITY,
            valid_bins: 0,
        }
    };
    let result = MatchResult {
        pose,
        score: best.mean_abs_diff_mm,
        confidence: confidence(&best, cfg.gamma_per_mm, cfg.min_valid_bins),
        iterations,
        converged,
    };
    (node, result)
}
