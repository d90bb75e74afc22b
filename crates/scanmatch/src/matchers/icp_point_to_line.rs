//! Point-to-line ICP (Chen & Medioni; Censi's PL-ICP without its exact solver): the residual of
//! a pair is the distance from the moved current point to the reference point's tangent line,
//! `rᵢ = nᵢ · (T·pᵢ − qᵢ)`, minimised by Gauss–Newton over a left increment (dx, dy, dθ).
//!
//! Choices: the normal of a reference point is the least-variance direction of its
//! `normal_neighbors` nearest points within `normal_radius_m` (points with fewer than three such
//! neighbours get none and never match); the normal equations get a tiny Levenberg damping so a
//! corridor (unconstrained along its axis) does not blow up; the gate schedule is
//! [`IcpConfig`]'s.

use crate::icp_point_to_point::{IcpConfig, inlier_fit};
use crate::matcher::{MatchResult, ScanMatcher};
use crate::nearest::{KdTree2, NearestNeighbors};
use crate::scan::Scan;
use objloc_core::Se2;
use objloc_core::rng::Rng;

/// Point-to-line ICP.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpPointToLine {
    /// Gates, iteration cap and tolerances.
    pub config: IcpConfig,
    /// Neighbours used to fit a normal (including the point itself).
    pub normal_neighbors: usize,
    /// Neighbours farther than this do not count for the normal (metres).
    pub normal_radius_m: f64,
}

impl Default for IcpPointToLine {
    fn default() -> Self {
        IcpPointToLine {
            config: IcpConfig::default(),
            normal_neighbors: 5,
            normal_radius_m: 0.5,
        }
    }
}

/// Unit normals of `points` from their neighbourhoods (`None` where too few neighbours).
#[must_use]
pub fn estimate_normals(
    tree: &impl NearestNeighbors,
    points: &[[f64; 2]],
    k: usize,
    radius: f64,
) -> Vec<Option<[f64; 2]>> {
    points
        .iter()
        .map(|p| {
            let near: Vec<[f64; 2]> = tree
                .k_nearest(*p, k)
                .into_iter()
                .filter(|(_, d2)| *d2 <= radius * radius)
                .map(|(i, _)| points[i])
                .collect();
            if near.len() < 3 {
                return None;
            }
            let n = near.len() as f64;
            let (mx, my) = (
                near.iter().map(|q| q[0]).sum::<f64>() / n,
                near.iter().map(|q| q[1]).sum::<f64>() / n,
            );
            let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
            for q in &near {
                let (dx, dy) = (q[0] - mx, q[1] - my);
                sxx += dx * dx;
                sxy += dx * dy;
                syy += dy * dy;
            }
            // The principal axis of the 2×2 covariance is at φ = ½·atan2(2 sxy, sxx − syy);
            // the normal is perpendicular to it.
            let phi = 0.5 * (2.0 * sxy).atan2(sxx - syy);
            Some([-phi.sin(), phi.cos()])
        })
        .collect()
}

/// Solves the 3×3 system `a·x = b` by Gaussian elimination with partial pivoting.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for col in 0..3 {
        let pivot = (col..3).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..3 {
            let f = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (x, p) in a[row].iter_mut().zip(pivot_row).skip(col) {
                *x -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let s: f64 = (row + 1..3).map(|c| a[row][c] * x[c]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    Some(x)
}

impl IcpPointToLine {
    /// One Gauss–Newton step from `pose`, or `None` when too few pairs or a singular system.
    fn step(
        &self,
        tree: &KdTree2,
        reference: &Scan,
        normals: &[Option<[f64; 2]>],
        current: &Scan,
        pose: &Se2,
        gate: f64,
    ) -> Option<Se2> {
        let (mut h, mut g, mut pairs) = ([[0.0; 3]; 3], [0.0; 3], 0usize);
        for p in current.transformed(pose) {
            let Some((i, _)) = tree.nearest(p).filter(|(_, d2)| *d2 <= gate * gate) else {
                continue;
            };
            let Some(n) = normals[i] else { continue };
            let q = reference.points[i];
            let r = n[0] * (p[0] - q[0]) + n[1] * (p[1] - q[1]);
            // ∂r/∂(dx, dy, dθ) for p ↦ R(dθ)·p + (dx, dy) at zero.
            let j = [n[0], n[1], n[1] * p[0] - n[0] * p[1]];
            for a in 0..3 {
                g[a] -= j[a] * r;
                for b in 0..3 {
                    h[a][b] += j[a] * j[b];
                }
            }
            pairs += 1;
        }
        if pairs < self.config.min_pairs {
            return None;
        }
        let damping = 1e-9 * (h[0][0] + h[1][1] + h[2][2]) + 1e-12;
        (0..3).for_each(|a| h[a][a] += damping);
        let [dx, dy, dt] = solve3(h, g)?;
        Some(Se2::new(dx, dy, dt))
    }
}

impl ScanMatcher for IcpPointToLine {
    fn name(&self) -> String {
        "icp-p2l".into()
    }

    /// `score`: point-to-point inlier RMS (m) at the final gate; `confidence`: inlier fraction.
    fn align(&self, reference: &Scan, current: &Scan, initial: Se2, _rng: &mut Rng) -> MatchResult {
        if reference.len() < 3 || current.is_empty() {
            return MatchResult::failed(initial);
        }
        let tree = KdTree2::new(&reference.points);
        let normals = estimate_normals(
            &tree,
            &reference.points,
            self.normal_neighbors,
            self.normal_radius_m,
        );
        let (mut pose, mut iterations, mut converged) = (initial, 0, false);
        for k in 0..self.config.max_iterations {
            iterations = k + 1;
            let Some(step) = self.step(
                &tree,
                reference,
                &normals,
                current,
                &pose,
                self.config.gate(k),
            ) else {
                break;
            };
            pose = step * pose;
            if self.config.is_converged(&step, k) {
                converged = true;
                break;
            }
        }
        let (rms, inliers) = inlier_fit(&tree, current, &pose, self.config.min_correspondence_m);
        MatchResult {
            pose,
            score: rms,
            confidence: inliers,
            iterations,
            converged,
        }
    }
}
