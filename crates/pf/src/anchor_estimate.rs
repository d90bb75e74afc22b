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

/// Cells per τ in the estimate's grid: the anchor's neighbourhood is the set of cells whose
/// centres lie within τ of the anchor's cell centre, a disc discretized at τ/4 (7.5 cm).
const CELLS_PER_TAU: f64 = 4.0;

/// A uniform grid over the particles (compressed rows) with the weight held by each cell, so
/// that an anchor's neighbourhood weight costs ~50 cell reads however dense the cloud is.
///
/// Cells are stored densely while the cloud's bounding box holds at most a few cells per
/// particle; a sparse cloud (few particles spread over a large map) keeps only its occupied
/// cells, sorted by key, so memory and time stay O(J) either way.
struct Grid {
    origin: [f64; 2],
    cell: f64,
    dims: [usize; 2],
    /// Occupied cell keys (`j·dims[0] + i`), sorted; empty when the grid is dense.
    sparse_keys: Vec<u64>,
    starts: Vec<u32>,
    members: Vec<u32>,
    weight: Vec<f64>,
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
        // Keys must fit in u64 and cell indices in i64: coarsen absurdly large extents.
        while dims_for(cell)[0].saturating_mul(dims_for(cell)[1]) > (1usize << 40) {
            cell *= 2.0;
        }
        let dims = dims_for(cell);
        let mut g = Grid {
            origin: lo,
            cell,
            dims,
            sparse_keys: Vec::new(),
            starts: Vec::new(),
            members: vec![0u32; p.len()],
            weight: Vec::new(),
        };
        let cells = dims[0] * dims[1];
        let keys: Vec<u64> = (0..p.len()).map(|j| g.key(p.x[j], p.y[j])).collect();
        let slot: Vec<usize> = if cells <= 4 * p.len() + 65_536 {
            keys.iter().map(|&k| k as usize).collect()
        } else {
            let mut sorted = keys.clone();
            sorted.sort_unstable();
            sorted.dedup();
            g.sparse_keys = sorted;
            keys.iter()
                .map(|k| {
                    g.sparse_keys
                        .binary_search(k)
                        .expect("every key is present")
                })
                .collect()
        };
        let slots = if g.sparse_keys.is_empty() {
            cells
        } else {
            g.sparse_keys.len()
        };
        g.starts = vec![0u32; slots + 1];
        g.weight = vec![0.0; slots];
        for (j, &c) in slot.iter().enumerate() {
            g.starts[c + 1] += 1;
            g.weight[c] += p.weight[j];
        }
        for c in 1..g.starts.len() {
            g.starts[c] += g.starts[c - 1];
        }
        let mut fill = g.starts.clone();
        for (j, &c) in slot.iter().enumerate() {
            g.members[fill[c] as usize] = j as u32;
            fill[c] += 1;
        }
        g
    }

    fn cell_of(&self, x: f64, y: f64) -> (i64, i64) {
        (
            ((x - self.origin[0]) / self.cell) as i64,
            ((y - self.origin[1]) / self.cell) as i64,
        )
    }

    fn key(&self, x: f64, y: f64) -> u64 {
        let (i, j) = self.cell_of(x, y);
        (j.clamp(0, self.dims[1] as i64 - 1) as u64) * self.dims[0] as u64
            + i.clamp(0, self.dims[0] as i64 - 1) as u64
    }

    /// The storage slot of cell `(i, j)`, if it holds particles.
    fn slot(&self, i: i64, j: i64) -> Option<usize> {
        let key = j as u64 * self.dims[0] as u64 + i as u64;
        if self.sparse_keys.is_empty() {
            Some(key as usize)
        } else {
            self.sparse_keys.binary_search(&key).ok()
        }
    }

    /// Calls `f(di, dj, slot)` for the occupied cells within `reach` cells of `(ci, cj)`.
    fn for_each_cell(&self, (ci, cj): (i64, i64), reach: i64, mut f: impl FnMut(i64, i64, usize)) {
        for j in (cj - reach).max(0)..=(cj + reach).min(self.dims[1] as i64 - 1) {
            for i in (ci - reach).max(0)..=(ci + reach).min(self.dims[0] as i64 - 1) {
                if let Some(c) = self.slot(i, j) {
                    f(i - ci, j - cj, c);
                }
            }
        }
    }

    /// The weight in the cells whose centres are within `r` of the centre of `(x, y)`'s cell.
    fn disc_weight(&self, x: f64, y: f64, r: f64) -> f64 {
        let reach = (r / self.cell).floor() as i64;
        let r2 = (r / self.cell).powi(2);
        let mut w = 0.0;
        self.for_each_cell(self.cell_of(x, y), reach, |di, dj, c| {
            if ((di * di + dj * dj) as f64) <= r2 {
                w += self.weight[c];
            }
        });
        w
    }

    /// Calls `f(j)` for every particle within exactly `r` of `(x, y)`.
    fn for_each_within(&self, p: &Particles, x: f64, y: f64, r: f64, mut f: impl FnMut(usize)) {
        let reach = (r / self.cell).ceil() as i64 + 1;
        self.for_each_cell(self.cell_of(x, y), reach, |_, _, c| {
            for &m in &self.members[self.starts[c] as usize..self.starts[c + 1] as usize] {
                let m = m as usize;
                if (p.x[m] - x).powi(2) + (p.y[m] - y).powi(2) <= r * r {
                    f(m);
                }
            }
        });
    }
}

/// The anchor estimate of the weighted particle set; `None` for an empty set.
///
/// Anchors are scored by the weight (not the count, as in the paper: the two agree after
/// resampling) in their discretized τ-disc; the winner's neighbourhood is then gathered exactly.
/// At most `max_anchors` anchors are drawn, which departs from "1 %" only above 200 000 particles.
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
    let grid = Grid::new(p, cfg.tau / CELLS_PER_TAU);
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
    fn sparse_and_dense_grids_find_the_same_neighbours() {
        // Two tight clusters 500 m apart force the sparse layout.
        let mut p = Particles::with_len(400);
        for j in 0..400 {
            let f = j as f64;
            let base = if j % 2 == 0 { 0.0 } else { 500.0 };
            p.set_pose(
                j,
                Se2::new(
                    base + 0.3 * (f * 0.37).sin(),
                    base + 0.3 * (f * 0.71).cos(),
                    0.0,
                ),
            );
        }
        let g = Grid::new(&p, 0.075);
        assert!(!g.sparse_keys.is_empty());
        for j in 0..400 {
            let mut got = 0;
            g.for_each_within(&p, p.x[j], p.y[j], 0.3, |_| got += 1);
            let want = (0..400)
                .filter(|&m| (p.x[m] - p.x[j]).hypot(p.y[m] - p.y[j]) <= 0.3)
                .count();
            assert_eq!(got, want);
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
