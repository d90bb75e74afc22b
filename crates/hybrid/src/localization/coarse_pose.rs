//! The coarse pose relative to a candidate node (Sec. 4.2 of the hybrid-map paper): SVD point
//! cloud fitting of the matched features (Eq. 6–16, [`crate::kabsch3d`]), made robust to wrong
//! matches by RANSAC.
//!
//! RANSAC draws minimal samples of three non-collinear pairs, fits Eq. 8–14, and counts the
//! pairs whose residual ‖R p + q − v‖ is under `inlier_threshold_m` plus `inlier_sigmas` times
//! their stereo σ; the largest consensus is refitted by weighted least squares (weights
//! 1/σ², ours; the paper weighs all points alike) and its inliers re-selected, `refine_rounds`
//! times. The 6-DOF pose is reported with z, θx, θy as the residual of the ground constraint
//! z = θx = θy = 0 (Table 2) and reduced to the 2D coarse pose (x, y, θz) that seeds the fine
//! pose (Eq. 17). [`CoarseFit::GroundPlane`] instead fits only (x, y, z, θz).

use crate::kabsch3d::{RigidMotion, fit_ground_motion, fit_rigid_motion};
use crate::recognition::FeatureMatch;
use objloc_core::Se2;
use objloc_core::rng::Rng;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// Which motion the fit estimates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CoarseFit {
    /// Eq. 6–16: a full 3D rigid motion, then reduced to (x, y, θz).
    Svd3d,
    /// Rotation about z only (ground constraint in the fit).
    GroundPlane,
}

/// Parameters of the coarse pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CoarseConfig {
    /// The motion model.
    pub fit: CoarseFit,
    /// RANSAC minimal samples drawn.
    pub ransac_iterations: usize,
    /// Fixed part of the inlier threshold (metres).
    pub inlier_threshold_m: f64,
    /// Stereo-σ part of the inlier threshold.
    pub inlier_sigmas: f64,
    /// Least-squares refits on the inliers.
    pub refine_rounds: usize,
    /// Fewest inliers for a coarse pose.
    pub min_inliers: usize,
}

impl Default for CoarseConfig {
    fn default() -> Self {
        CoarseConfig {
            fit: CoarseFit::Svd3d,
            ransac_iterations: 200,
            inlier_threshold_m: 0.05,
            inlier_sigmas: 3.0,
            refine_rounds: 2,
            min_inliers: 4,
        }
    }
}

/// A coarse pose (Sec. 4.2, Table 2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CoarsePose {
    /// (x, y, θz): the robot in the node frame, the seed of Eq. 17.
    pub pose: Se2,
    /// z of Eq. 15 (metres; 0 on a flat floor).
    pub z_m: f64,
    /// θx of Eq. 16 (radians).
    pub theta_x: f64,
    /// θy of Eq. 16 (radians).
    pub theta_y: f64,
    /// Matches consistent with the pose.
    pub inliers: usize,
    /// Matches offered.
    pub matches: usize,
    /// RMS residual of the inliers (metres).
    pub rms_m: f64,
}

fn fit(
    cfg: &CoarseConfig,
    p: &[[f64; 3]],
    v: &[[f64; 3]],
    w: Option<&[f64]>,
) -> Option<RigidMotion> {
    match cfg.fit {
        CoarseFit::Svd3d => fit_rigid_motion(p, v, w),
        CoarseFit::GroundPlane => fit_ground_motion(p, v, w),
    }
}

fn residual(t: &RigidMotion, m: &FeatureMatch) -> f64 {
    let q = t.apply(m.p);
    ((q[0] - m.v[0]).powi(2) + (q[1] - m.v[1]).powi(2) + (q[2] - m.v[2]).powi(2)).sqrt()
}

fn inliers(t: &RigidMotion, matches: &[FeatureMatch], cfg: &CoarseConfig) -> Vec<usize> {
    (0..matches.len())
        .filter(|&i| {
            residual(t, &matches[i])
                < cfg.inlier_threshold_m + cfg.inlier_sigmas * matches[i].sigma_m
        })
        .collect()
}

/// Whether three points span a triangle of at least 1 cm².
fn non_collinear(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    let (u, v) = (
        nalgebra::Vector3::from(b) - nalgebra::Vector3::from(a),
        nalgebra::Vector3::from(c) - nalgebra::Vector3::from(a),
    );
    u.cross(&v).norm() / 2.0 > 1e-4
}

/// Least squares on the pairs `idx`, weighted 1/σ².
fn refit(cfg: &CoarseConfig, matches: &[FeatureMatch], idx: &[usize]) -> Option<RigidMotion> {
    let p: Vec<[f64; 3]> = idx.iter().map(|&i| matches[i].p).collect();
    let v: Vec<[f64; 3]> = idx.iter().map(|&i| matches[i].v).collect();
    let w: Vec<f64> = idx
        .iter()
        .map(|&i| 1.0 / matches[i].sigma_m.max(1e-3).powi(2))
        .collect();
    fit(cfg, &p, &v, Some(&w))
}

/// The coarse pose from matched features, or `None` when no fit has `min_inliers` inliers.
#[must_use]
pub fn coarse_pose(
    matches: &[FeatureMatch],
    cfg: &CoarseConfig,
    rng: &mut Rng,
) -> Option<CoarsePose> {
    let n = matches.len();
    if n < 3 {
        return None;
    }
    let mut best: Vec<usize> = Vec::new();
    for _ in 0..cfg.ransac_iterations {
        let (a, b, c) = (
            rng.random_range(0..n),
            rng.random_range(0..n),
            rng.random_range(0..n),
        );
        if a == b || b == c || a == c || !non_collinear(matches[a].p, matches[b].p, matches[c].p) {
            continue;
        }
        let sample = [a, b, c].map(|i| matches[i]);
        let Some(t) = fit(cfg, &sample.map(|m| m.p), &sample.map(|m| m.v), None) else {
            continue;
        };
        let ins = inliers(&t, matches, cfg);
        if ins.len() > best.len() {
            best = ins;
        }
        if best.len() == n {
            break;
        }
    }
    if best.len() < cfg.min_inliers.max(3) {
        return None;
    }
    let mut t = refit(cfg, matches, &best)?;
    for _ in 0..cfg.refine_rounds {
        let ins = inliers(&t, matches, cfg);
        if ins.len() < cfg.min_inliers.max(3) {
            break;
        }
        t = refit(cfg, matches, &ins)?;
        best = ins;
    }
    let rms = (best
        .iter()
        .map(|&i| residual(&t, &matches[i]).powi(2))
        .sum::<f64>()
        / best.len() as f64)
        .sqrt();
    // The ground-constraint residual is that of the unconstrained 3D fit on the same inliers.
    let full = refit(
        &CoarseConfig {
            fit: CoarseFit::Svd3d,
            ..*cfg
        },
        matches,
        &best,
    )
    .unwrap_or(t);
    let [theta_x, theta_y, _] = full.euler_angles();
    let [_, _, theta_z] = t.euler_angles();
    Some(CoarsePose {
        pose: Se2::new(t.translation.x, t.translation.y, theta_z),
        z_m: full.translation.z,
        theta_x,
        theta_y,
        inliers: best.len(),
        matches: n,
        rms_m: rms,
    })
}
