//! Correlative scan matching (Olson 2009) searched by branch and bound over a max-pooled
//! likelihood pyramid (Hess et al. 2016, Cartographer's fast correlative scan matcher), then
//! refined by point-to-point ICP.
//!
//! The search is exhaustive in the window `initial ± (window_xy_m, window_theta_deg)`: for every
//! rotation step the translations are scored at the coarsest pyramid level, and a block is only
//! split when its upper bound beats the best full-resolution score found so far, so the result is
//! the grid optimum, found without visiting most of the grid.
//!
//! Choices: the rotation step follows Cartographer, `δθ = acos(1 − r²/2d²)` for the grid
//! resolution r and the 95th-percentile range d of the current scan (a far point then moves by
//! at most one cell), clamped to [0.1°, 1°]; the score is the mean likelihood per current point.

use crate::icp_point_to_point::{IcpConfig, IcpPointToPoint};
use crate::likelihood_grid::LikelihoodGrid;
use crate::matcher::{MatchResult, ScanMatcher};
use crate::scan::Scan;
use objloc_core::Se2;
use objloc_core::rng::Rng;

/// Parameters of the correlative matcher.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrelativeConfig {
    /// Half-width of the translation window (metres).
    pub window_xy_m: f64,
    /// Half-width of the rotation window (degrees).
    pub window_theta_deg: f64,
    /// Grid resolution (metres per cell).
    pub resolution_m: f64,
    /// Blur of the reference points (metres).
    pub sigma_m: f64,
    /// Pooled pyramid levels above the full-resolution grid.
    pub depth: usize,
    /// Fixed rotation step (degrees); `None` for the rule in the module docs.
    pub angular_step_deg: Option<f64>,
    /// ICP refinement of the grid optimum; `None` returns the grid optimum.
    pub refine: Option<IcpConfig>,
}

impl Default for CorrelativeConfig {
    fn default() -> Self {
        CorrelativeConfig {
            window_xy_m: 0.5,
            window_theta_deg: 50.0,
            resolution_m: 0.05,
            sigma_m: 0.1,
            depth: 4,
            angular_step_deg: None,
            refine: Some(IcpConfig::polish()),
        }
    }
}

/// The correlative matcher.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Correlative {
    /// Parameters.
    pub config: CorrelativeConfig,
}

/// A branch-and-bound node: rotation index, translation offset in cells, level, bound.
#[derive(Clone, Copy)]
struct Candidate {
    rotation: usize,
    dx: i64,
    dy: i64,
    level: usize,
    score: f32,
}

impl Correlative {
    /// The rotation step (radians) for `current`.
    fn angular_step(&self, current: &Scan, resolution: f64) -> f64 {
        if let Some(step) = self.config.angular_step_deg {
            return step.to_radians().max(1e-4);
        }
        let mut ranges: Vec<f64> = current.points.iter().map(|p| p[0].hypot(p[1])).collect();
        ranges.sort_by(f64::total_cmp);
        let d = ranges[(ranges.len() * 95 / 100).min(ranges.len() - 1)].max(resolution);
        (1.0 - resolution * resolution / (2.0 * d * d))
            .clamp(-1.0, 1.0)
            .acos()
            .clamp(0.1f64.to_radians(), 1f64.to_radians())
    }

    /// Sum of level-`h` values of the rotated cells shifted by (dx, dy).
    fn score(grid: &LikelihoodGrid, cells: &[(i64, i64)], c: &Candidate) -> f32 {
        cells
            .iter()
            .map(|&(i, j)| grid.value(c.level, i + c.dx, j + c.dy))
            .sum()
    }

    /// The grid optimum: (pose, mean likelihood, nodes scored).
    pub fn search(&self, reference: &Scan, current: &Scan, initial: Se2) -> (Se2, f64, usize) {
        let cfg = &self.config;
        let grid = LikelihoodGrid::new(&reference.points, cfg.resolution_m, cfg.sigma_m, cfg.depth);
        let res = grid.resolution();
        let step = self.angular_step(current, res);
        let k = (cfg.window_theta_deg.to_radians() / step).ceil() as i64;
        let w = (cfg.window_xy_m / res).ceil() as i64;
        let top = grid.levels() - 1;
        let rotations: Vec<f64> = (-k..=k).map(|r| initial.theta + r as f64 * step).collect();
        let cells: Vec<Vec<(i64, i64)>> = rotations
            .iter()
            .map(|&th| {
                Scan::transformed(
                    current,
                    &Se2 {
                        x: initial.x,
                        y: initial.y,
                        theta: th,
                    },
                )
                .into_iter()
                .map(|p| grid.cell(p))
                .collect()
            })
            .collect();
        let block = 1i64 << top;
        let mut stack = Vec::new();
        for (rotation, rotated) in cells.iter().enumerate() {
            for dx in (-w..=w).step_by(block as usize) {
                for dy in (-w..=w).step_by(block as usize) {
                    let mut c = Candidate {
                        rotation,
                        dx,
                        dy,
                        level: top,
                        score: 0.0,
                    };
                    c.score = Self::score(&grid, rotated, &c);
                    stack.push(c);
                }
            }
        }
        // Ascending order: the best candidate is popped first.
        stack.sort_by(|a, b| a.score.total_cmp(&b.score));
        let (mut best, mut best_score, mut scored) = (None, 0.0f32, stack.len());
        while let Some(c) = stack.pop() {
            if c.score <= best_score {
                continue;
            }
            if c.level == 0 {
                (best, best_score) = (Some(c), c.score);
                continue;
            }
            let half = 1i64 << (c.level - 1);
            let mut children: Vec<Candidate> = [(0, 0), (half, 0), (0, half), (half, half)]
                .iter()
                .filter(|(a, b)| c.dx + a <= w && c.dy + b <= w)
                .map(|(a, b)| {
                    let mut child = Candidate {
                        dx: c.dx + a,
                        dy: c.dy + b,
                        level: c.level - 1,
                        ..c
                    };
                    child.score = Self::score(&grid, &cells[c.rotation], &child);
                    child
                })
                .collect();
            scored += children.len();
            children.sort_by(|a, b| a.score.total_cmp(&b.score));
            stack.extend(children);
        }
        let n = current.len().max(1) as f64;
        match best {
            Some(c) => {
                let pose = Se2::new(
                    initial.x + c.dx as f64 * res,
                    initial.y + c.dy as f64 * res,
                    rotations[c.rotation],
                );
                (pose, f64::from(best_score) / n, scored)
            }
            None => (initial, 0.0, scored),
        }
    }
}

impl ScanMatcher for Correlative {
    fn name(&self) -> String {
        if self.config.refine.is_some() {
            "correlative+icp".into()
        } else {
            "correlative".into()
        }
    }

    /// `score` and `confidence`: the grid optimum's mean likelihood per current point (0…1);
    /// `iterations`: branch-and-bound nodes scored (plus the ICP iterations when refined).
    fn align(&self, reference: &Scan, current: &Scan, initial: Se2, rng: &mut Rng) -> MatchResult {
        if reference.is_empty() || current.is_empty() {
            return MatchResult::failed(initial);
        }
        let (pose, likelihood, scored) = self.search(reference, current, initial);
        let mut result = MatchResult {
            pose,
            score: likelihood,
            confidence: likelihood,
            iterations: scored,
            converged: likelihood > 0.0,
        };
        if let Some(config) = self.config.refine {
            let icp = IcpPointToPoint { config }.align(reference, current, pose, rng);
            result.pose = icp.pose;
            result.iterations += icp.iterations;
        }
        result
    }
}
