//! The state estimate of GLSOR-3D (Sec. V-A; DESIGN.md item 7): 1 % of the particles are drawn
//! at random as anchors; the anchor whose `τ = 0.30 m` neighbourhood holds the most weight wins,
//! and is refined to the weighted mean of that neighbourhood (circular mean for θ). A covariance
//! and the share of weight near the estimate say how much to trust it.
//!
//! With a million particles the estimate must stay a few milliseconds: anchors are scored on
//! per-cell weights (`cell_weights`), and the winner's neighbourhood is gathered in two
//! streaming passes over the particles, in parallel over fixed chunks whose partial sums are
//! added in chunk order (the same bits on any number of threads), with no per-particle lists.

mod cell_weights;
mod chunk_sums;
mod small_angle;

use crate::particles::Particles;
use crate::prediction::wrap_near;
use cell_weights::CellWeights;
use chunk_sums::sum_over_chunks;
use objloc_core::Se2;
use objloc_core::rng::{label, stream};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use small_angle::{sin_cos_near_zero, wrap_difference};

/// Settings of the anchor estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimateConfig {
    /// Share of particles drawn as anchors (0.01 in the paper).
    pub anchor_fraction: f64,
    /// Neighbourhood radius τ (metres; 0.30 in the paper).
    pub tau: f64,
    /// At most this many anchors (bounds the cost with a million particles).
    pub max_anchors: usize,
}

impl Default for EstimateConfig {
    fn default() -> Self {
        EstimateConfig {
            anchor_fraction: 0.01,
            tau: 0.30,
            max_anchors: 2000,
        }
    }
}

/// The filter's answer at one step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The estimated pose.
    pub pose: Se2,
    /// Row-major 3×3 covariance of (x, y, θ) over the winning neighbourhood (θ deviations wrapped).
    pub covariance: [f64; 9],
    /// Share of the total weight within τ of the estimate, in `[0, 1]`.
    pub weight_near: f64,
}

/// Cells per τ in the estimate's grid: the anchor's neighbourhood is the set of cells whose
/// centres lie within τ of the anchor's cell centre, a disc discretized at τ/4 (7.5 cm).
const CELLS_PER_TAU: f64 = 4.0;

/// The anchor estimate of the weighted particle set; `None` for an empty set.
///
/// Anchors are scored by the weight (not the count, as in the paper: the two agree after
/// resampling) in their discretized τ-disc; the winner's neighbourhood (the particles within
/// exactly τ) is then gathered exactly. At most `max_anchors` anchors are drawn, which departs
/// from "1 %" only above 200 000 particles.
#[must_use]
pub fn estimate_pose(
    p: &Particles,
    cfg: &EstimateConfig,
    seed: u64,
    step: u64,
) -> Option<Estimate> {
    if p.is_empty() {
        return None;
    }
    let best = choose_anchor(p, cfg, seed, step);
    Some(gather_neighbourhood(p, best, cfg.tau))
}

/// The anchor (a particle index) whose discretized τ-disc holds the most weight, among
/// `⌈anchor_fraction · J⌉` (at most `max_anchors`) drawn uniformly at random.
fn choose_anchor(p: &Particles, cfg: &EstimateConfig, seed: u64, step: u64) -> usize {
    let grid = CellWeights::new(p, cfg.tau / CELLS_PER_TAU);
    let anchors =
        ((p.len() as f64 * cfg.anchor_fraction).ceil() as usize).clamp(1, cfg.max_anchors);
    let mut rng = stream(seed, &[label::ESTIMATE, step]);
    let (mut best, mut best_weight) = (0usize, f64::NEG_INFINITY);
    for _ in 0..anchors {
        let a = rng.random_range(0..p.len());
        let w = grid.disc_weight(p.x[a], p.y[a], cfg.tau);
        if w > best_weight {
            (best, best_weight) = (a, w);
        }
    }
    best
}

/// The estimate from the particles within `tau` of particle `best`: their weighted mean, its
/// covariance, and the share of the weight within `tau` of the mean.
fn gather_neighbourhood(p: &Particles, best: usize, tau: f64) -> Estimate {
    let anchor = p.pose(best);
    let r2 = tau * tau;
    let within = |x: f64, y: f64, c: &Se2| (x - c.x).powi(2) + (y - c.y).powi(2) <= r2;
    // Pass 1: the weighted mean of the anchor's neighbourhood. Positions are summed as offsets
    // from the anchor and headings as unit vectors rotated by −θ_anchor (the circular mean is
    // rotation-equivariant), so the sums stay well conditioned and sin/cos see small angles.
    let m = sum_over_chunks(p, |chunk| {
        let mut acc = [0.0; 5];
        for (x, y, t, w) in chunk.iter() {
            if within(x, y, &anchor) {
                let (s, c) = sin_cos_near_zero(wrap_difference(t - anchor.theta));
                acc[0] += w;
                acc[1] += w * (x - anchor.x);
                acc[2] += w * (y - anchor.y);
                acc[3] += w * s;
                acc[4] += w * c;
            }
        }
        acc
    });
    let total = m[0];
    let mean = if total > 0.0 {
        // `circular_mean`'s test for a vanishing resultant.
        let theta = if (m[3] * m[3] + m[4] * m[4]).sqrt() <= 1e-12 * total {
            anchor.theta
        } else {
            wrap_near(anchor.theta + m[3].atan2(m[4]))
        };
        Se2::new(anchor.x + m[1] / total, anchor.y + m[2] / total, theta)
    } else {
        anchor
    };
    // Pass 2: the covariance of the neighbourhood about its mean, the weight within τ of the
    // mean, and the total weight.
    let s = sum_over_chunks(p, |chunk| {
        let mut acc = [0.0; 8];
        for (x, y, t, w) in chunk.iter() {
            if within(x, y, &anchor) {
                let d = [x - mean.x, y - mean.y, wrap_difference(t - mean.theta)];
                acc[0] += w * d[0] * d[0];
                acc[1] += w * d[0] * d[1];
                acc[2] += w * d[0] * d[2];
                acc[3] += w * d[1] * d[1];
                acc[4] += w * d[1] * d[2];
                acc[5] += w * d[2] * d[2];
            }
            if within(x, y, &mean) {
                acc[6] += w;
            }
            acc[7] += w;
        }
        acc
    });
    let covariance = if total > 0.0 {
        let c = s.map(|v| v / total);
        [c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5]]
    } else {
        [0.0; 9]
    };
    Estimate {
        pose: mean,
        covariance,
        weight_near: if s[7] > 0.0 { s[6] / s[7] } else { 0.0 },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::angle::{angle_diff, circular_mean};

    /// The neighbourhood gathered the straightforward way: members listed, then means, the
    /// circular mean of `objloc_core` and the covariance as in the paper's definition.
    fn reference(p: &Particles, best: usize, tau: f64) -> Estimate {
        let (ax, ay) = (p.x[best], p.y[best]);
        let near =
            |x: f64, y: f64, cx: f64, cy: f64| (x - cx).powi(2) + (y - cy).powi(2) <= tau * tau;
        let members: Vec<usize> = (0..p.len())
            .filter(|&m| near(p.x[m], p.y[m], ax, ay))
            .collect();
        let total: f64 = members.iter().map(|&m| p.weight[m]).sum();
        let mx = members.iter().map(|&m| p.weight[m] * p.x[m]).sum::<f64>() / total;
        let my = members.iter().map(|&m| p.weight[m] * p.y[m]).sum::<f64>() / total;
        let ts: Vec<f64> = members.iter().map(|&m| p.theta[m]).collect();
        let ws: Vec<f64> = members.iter().map(|&m| p.weight[m]).collect();
        let theta = circular_mean(&ts, &ws).unwrap_or(p.theta[best]);
        let mut cov = [0.0; 9];
        for &m in &members {
            let d = [p.x[m] - mx, p.y[m] - my, angle_diff(p.theta[m], theta)];
            for r in 0..3 {
                for c in 0..3 {
                    cov[r * 3 + c] += p.weight[m] * d[r] * d[c] / total;
                }
            }
        }
        let close: f64 = (0..p.len())
            .filter(|&m| near(p.x[m], p.y[m], mx, my))
            .map(|m| p.weight[m])
            .sum();
        Estimate {
            pose: Se2::new(mx, my, theta),
            covariance: cov,
            weight_near: close / p.weight.iter().sum::<f64>(),
        }
    }

    /// A cloud of `n` particles: a tight cluster straddling θ = ±π far from the origin, a wider
    /// one, and stragglers over a large area (which makes the grid sparse for small `n`).
    fn cloud(n: usize, seed: u64) -> Particles {
        let mut rng = stream(seed, &[]);
        let mut p = Particles::with_len(n);
        for j in 0..n {
            let (u, v, t): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
            let pose = match j % 10 {
                0..=5 => Se2::new(
                    1000.0 + 0.2 * (u - 0.5),
                    -500.0 + 0.2 * (v - 0.5),
                    std::f64::consts::PI + 0.3 * (t - 0.5),
                ),
                6..=8 => Se2::new(1001.0 + 2.0 * u, -500.0 + 2.0 * v, 1.0 + t),
                _ => Se2::new(800.0 + 400.0 * u, -700.0 + 400.0 * v, 6.0 * t),
            };
            p.set_pose(j, pose);
            p.weight[j] = 0.5 + rng.random::<f64>();
        }
        let total: f64 = p.weight.iter().sum();
        p.weight.iter_mut().for_each(|w| *w /= total);
        p
    }

    #[test]
    fn the_streaming_neighbourhood_matches_the_reference() {
        for (n, seed) in [(300, 1), (5_000, 2), (20_000, 3)] {
            let p = cloud(n, seed);
            let cfg = EstimateConfig::default();
            let best = choose_anchor(&p, &cfg, seed, 0);
            let (got, want) = (
                gather_neighbourhood(&p, best, 0.3),
                reference(&p, best, 0.3),
            );
            assert!(got.pose.distance(&want.pose) < 1e-9, "{got:?} vs {want:?}");
            assert!(angle_diff(got.pose.theta, want.pose.theta).abs() < 1e-9);
            for (a, b) in got.covariance.iter().zip(&want.covariance) {
                assert!((a - b).abs() < 1e-12, "{got:?} vs {want:?}");
            }
            assert!((got.weight_near - want.weight_near).abs() < 1e-12);
            // The winner is in the tight cluster, whose mean heading is π.
            assert!(
                angle_diff(got.pose.theta, std::f64::consts::PI).abs() < 0.05,
                "{got:?}"
            );
        }
    }

    #[test]
    fn the_estimate_does_not_depend_on_the_thread_count() {
        let p = cloud(50_000, 4);
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| estimate_pose(&p, &EstimateConfig::default(), 4, 9).unwrap())
        };
        let one = run(1);
        for threads in [2, 3] {
            let e = run(threads);
            let bits = |e: &Estimate| {
                let mut v = vec![e.pose.x, e.pose.y, e.pose.theta, e.weight_near];
                v.extend(e.covariance);
                v.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            };
            assert_eq!(bits(&one), bits(&e), "{threads} threads");
        }
    }

    #[test]
    fn the_densest_cluster_wins_over_a_wider_one() {
        // 700 particles tight at (1, 1, 3.1 ≈ π), 300 spread around (5, 5).
        let mut p = Particles::with_len(1000);
        for j in 0..1000 {
            let f = j as f64 / 1000.0;
            if j < 700 {
                p.set_pose(
                    j,
                    Se2::new(
                        1.0 + 0.05 * (f * 50.0).sin(),
                        1.0 + 0.05 * (f * 70.0).cos(),
                        std::f64::consts::PI + 0.1 * (f * 30.0).sin(),
                    ),
                );
            } else {
                p.set_pose(
                    j,
                    Se2::new(
                        5.0 + 2.0 * (f * 11.0).sin(),
                        5.0 + 2.0 * (f * 13.0).cos(),
                        0.0,
                    ),
                );
            }
        }
        let e = estimate_pose(&p, &EstimateConfig::default(), 1, 0).unwrap();
        assert!(
            e.pose.distance(&Se2::new(1.0, 1.0, 0.0)) < 0.02,
            "{:?}",
            e.pose
        );
        assert!(angle_diff(e.pose.theta, std::f64::consts::PI).abs() < 0.02);
        assert!((e.weight_near - 0.7).abs() < 0.01, "{}", e.weight_near);
        assert!(e.covariance[0] > 0.0 && e.covariance[0] < 0.01 && e.covariance[8] < 0.01);
    }
}
