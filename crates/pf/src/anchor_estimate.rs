//! The state estimate of GLSOR-3D (Sec. V-A; DESIGN.md item 7): 1 % of the particles are drawn
//! at random as anchors; the anchor whose `τ = 0.30 m` neighbourhood holds the most weight wins,
//! and is refined to the weighted mean of that neighbourhood (circular mean for θ). A covariance
//! and the share of weight near the estimate say how much to trust it.

use crate::particles::Particles;
use objloc_core::Se2;
use objloc_core::angle::{angle_diff, circular_mean};
use objloc_core::rng::{label, stream};
use rand::RngExt;
use serde::{Deserialize, Serialize};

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

/// A uniform grid of cell `τ` over the particles, so that neighbourhood sums are O(local density).
struct Grid {
    origin: [f64; 2],
    inv: f64,
    dims: [usize; 2],
    starts: Vec<u32>,
    members: Vec<u32>,
}

impl Grid {
    fn new(p: &Particles, cell: f64) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for j in 0..p.len() {
            lo = [lo[0].min(p.x[j]), lo[1].min(p.y[j])];
            hi = [hi[0].max(p.x[j]), hi[1].max(p.y[j])];
        }
        let mut cell = cell;
        let dims_for = |c: f64| {
            [
                ((hi[0] - lo[0]) / c) as usize + 1,
                ((hi[1] - lo[1]) / c) as usize + 1,
            ]
        };
        while dims_for(cell)[0].saturating_mul(dims_for(cell)[1]) > (1 << 22) {
            cell *= 2.0;
        }
        let dims = dims_for(cell);
        let inv = 1.0 / cell;
        let key = |x: f64, y: f64| {
            (((y - lo[1]) * inv) as usize).min(dims[1] - 1) * dims[0]
                + (((x - lo[0]) * inv) as usize).min(dims[0] - 1)
        };
        let mut starts = vec![0u32; dims[0] * dims[1] + 1];
        for j in 0..p.len() {
            starts[key(p.x[j], p.y[j]) + 1] += 1;
        }
        for c in 1..starts.len() {
            starts[c] += starts[c - 1];
        }
        let mut fill = starts.clone();
        let mut members = vec![0u32; p.len()];
        for j in 0..p.len() {
            let c = key(p.x[j], p.y[j]);
            members[fill[c] as usize] = j as u32;
            fill[c] += 1;
        }
        Grid {
            origin: lo,
            inv,
            dims,
            starts,
            members,
        }
    }

    fn for_each_within(&self, p: &Particles, x: f64, y: f64, r: f64, mut f: impl FnMut(usize)) {
        let ci = ((x - self.origin[0]) * self.inv) as i64;
        let cj = ((y - self.origin[1]) * self.inv) as i64;
        let reach = (r * self.inv).ceil() as i64;
        for j in (cj - reach).max(0)..=(cj + reach).min(self.dims[1] as i64 - 1) {
            for i in (ci - reach).max(0)..=(ci + reach).min(self.dims[0] as i64 - 1) {
                let c = j as usize * self.dims[0] + i as usize;
                for &m in &self.members[self.starts[c] as usize..self.starts[c + 1] as usize] {
                    let m = m as usize;
                    if (p.x[m] - x).powi(2) + (p.y[m] - y).powi(2) <= r * r {
                        f(m);
                    }
                }
            }
        }
    }
}

/// The anchor estimate of the weighted particle set; `None` for an empty set.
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
    let grid = Grid::new(p, cfg.tau);
    let anchors =
        ((p.len() as f64 * cfg.anchor_fraction).ceil() as usize).clamp(1, cfg.max_anchors);
    let mut rng = stream(seed, &[label::ESTIMATE, step]);
    let (mut best, mut best_weight) = (0usize, f64::NEG_INFINITY);
    for _ in 0..anchors {
        let a = rng.random_range(0..p.len());
        let mut w = 0.0;
        grid.for_each_within(p, p.x[a], p.y[a], cfg.tau, |m| w += p.weight[m]);
        if w > best_weight {
            (best, best_weight) = (a, w);
        }
    }
    let mut members = Vec::new();
    grid.for_each_within(p, p.x[best], p.y[best], cfg.tau, |m| members.push(m));
    let total: f64 = members.iter().map(|&m| p.weight[m]).sum();
    let (mx, my, theta) = if total > 0.0 {
        let mx = members.iter().map(|&m| p.weight[m] * p.x[m]).sum::<f64>() / total;
        let my = members.iter().map(|&m| p.weight[m] * p.y[m]).sum::<f64>() / total;
        let ts: Vec<f64> = members.iter().map(|&m| p.theta[m]).collect();
        let ws: Vec<f64> = members.iter().map(|&m| p.weight[m]).collect();
        (mx, my, circular_mean(&ts, &ws).unwrap_or(p.theta[best]))
    } else {
        (p.x[best], p.y[best], p.theta[best])
    };
    let mut cov = [0.0; 9];
    if total > 0.0 {
        for &m in &members {
            let d = [p.x[m] - mx, p.y[m] - my, angle_diff(p.theta[m], theta)];
            for r in 0..3 {
                for c in 0..3 {
                    cov[r * 3 + c] += p.weight[m] * d[r] * d[c] / total;
                }
            }
        }
    }
    let mut near = 0.0;
    grid.for_each_within(p, mx, my, cfg.tau, |m| near += p.weight[m]);
    let all: f64 = p.weight.iter().sum();
    Some(Estimate {
        pose: Se2::new(mx, my, theta),
        covariance: cov,
        weight_near: if all > 0.0 { near / all } else { 0.0 },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
