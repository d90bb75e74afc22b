//! Candidate nodes and their vicinity probability (Sec. 4.1, Eq. 4–5 of the hybrid-map paper,
//! read as DESIGN.md says).
//!
//! A candidate node holds one or more objects identical to those the robot recognized. Its
//! vicinity probability (Eq. 4) is p(z | N, m) = 1 / (1 + k·z) with k = exp(−n_c / 2), n_c the
//! number of common objects (the printed "exp(n_c)−0.5" does not reproduce Table 2; this
//! reading does). Eq. 5: z = a·Σ|l_i − l'_i| + b·Σ|θ_i − θ'_i| compares the spatial
//! relationships of the recognized objects (robot frame) with those of the identical objects
//! (node frame), a = b = 0.005 for millimetres and degrees; for n_c = 2, a = 0.01 and b = 0;
//! for n_c = 1 nothing can be compared and the node stays a candidate (p undefined). Nodes with
//! p below the threshold (0.5) are dropped.
//!
//! "Each object has distance relationships l_i and angular relationships θ_i with only two
//! neighbouring objects" (Fig. 6): we order the recognized objects by bearing around the robot
//! and take, cyclically, l_i = ‖e_i − e_{i+1}‖ and θ_i the angle at e_i between e_{i−1} and
//! e_{i+1}; the identical objects use the same order. Both are invariant to the unknown pose.

use crate::recognition::RecognizedObject;
use serde::{Deserialize, Serialize};

/// Parameters of Eq. 4–5.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VicinityConfig {
    /// a of Eq. 5 for n_c ≥ 3 (per mm).
    pub a_per_mm: f64,
    /// b of Eq. 5 for n_c ≥ 3 (per degree).
    pub b_per_deg: f64,
    /// a for n_c = 2 (per mm; b is then 0).
    pub a_pair_per_mm: f64,
    /// Nodes below this probability are dropped.
    pub threshold: f64,
}

impl Default for VicinityConfig {
    fn default() -> Self {
        VicinityConfig {
            a_per_mm: 0.005,
            b_per_deg: 0.005,
            a_pair_per_mm: 0.01,
            threshold: 0.5,
        }
    }
}

/// k of Eq. 4: exp(−n_c / 2).
#[must_use]
pub fn weighting_factor(n_common: usize) -> f64 {
    (-(n_common as f64) / 2.0).exp()
}

/// Eq. 4 from n_c and z.
#[must_use]
pub fn vicinity_from_z(n_common: usize, z: f64) -> f64 {
    1.0 / (1.0 + weighting_factor(n_common) * z)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// The angle at `at` between the directions to `a` and `b` (degrees).
fn angle_deg(at: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let (u, v) = (sub(a, at), sub(b, at));
    let dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    (dot / (norm(u) * norm(v)).max(1e-12))
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

/// The relationships (l_i in mm, θ_i in degrees) of points in a fixed cyclic order.
fn relationships(points: &[[f64; 3]]) -> Vec<(f64, f64)> {
    let n = points.len();
    (0..n)
        .map(|i| {
            let (prev, next) = (points[(i + n - 1) % n], points[(i + 1) % n]);
            (
                1000.0 * norm(sub(points[i], next)),
                angle_deg(points[i], prev, next),
            )
        })
        .collect()
}

/// z of Eq. 5 for corresponding object positions `observed` (robot frame) and `model` (node
/// frame), or `None` for fewer than two objects. Objects are ordered by bearing seen from the
/// robot.
#[must_use]
pub fn similarity_z(
    observed: &[[f64; 3]],
    model: &[[f64; 3]],
    cfg: &VicinityConfig,
) -> Option<f64> {
    let n = observed.len().min(model.len());
    if n < 2 {
        return None;
    }
    if n == 2 {
        let (l, l2) = (
            norm(sub(observed[0], observed[1])),
            norm(sub(model[0], model[1])),
        );
        return Some(cfg.a_pair_per_mm * 1000.0 * (l - l2).abs());
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| {
        observed[i][1]
            .atan2(observed[i][0])
            .total_cmp(&observed[j][1].atan2(observed[j][0]))
    });
    let (o, m): (Vec<_>, Vec<_>) = order.iter().map(|&i| (observed[i], model[i])).unzip();
    let z = relationships(&o)
        .iter()
        .zip(relationships(&m))
        .map(|((l, t), (l2, t2))| cfg.a_per_mm * (l - l2).abs() + cfg.b_per_deg * (t - t2).abs())
        .sum();
    Some(z)
}

/// Eq. 4 for the objects of one node recognized by the robot; `None` when n_c < 2.
#[must_use]
pub fn vicinity_probability(objects: &[RecognizedObject], cfg: &VicinityConfig) -> Option<f64> {
    let observed: Vec<[f64; 3]> = objects.iter().map(|o| o.observed_location).collect();
    let model: Vec<[f64; 3]> = objects.iter().map(|o| o.model_location).collect();
    similarity_z(&observed, &model, cfg).map(|z| vicinity_from_z(objects.len(), z))
}

/// A node that holds objects the robot recognized.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CandidateNode {
    /// Index of the node in the map.
    pub node: usize,
    /// The identical objects and their matches.
    pub objects: Vec<RecognizedObject>,
    /// p(z | N, m) of Eq. 4; `None` for a single common object.
    pub vicinity: Option<f64>,
}

impl CandidateNode {
    /// n_c, the number of common objects.
    #[must_use]
    pub fn common_objects(&self) -> usize {
        self.objects.len()
    }

    /// Whether Eq. 4 keeps the node: n_c = 1, or p at or above the threshold.
    #[must_use]
    pub fn is_kept(&self, cfg: &VicinityConfig) -> bool {
        self.vicinity.is_none_or(|p| p >= cfg.threshold)
    }

    /// The ranking used to pick "the candidate with the largest vicinity probability" (the
    /// fallback of Sec. 4.3.3): p (a lone object counts as the threshold), then the number of
    /// matched features.
    #[must_use]
    pub fn rank_key(&self, cfg: &VicinityConfig) -> (f64, usize) {
        let features = self.objects.iter().map(|o| o.matches.len()).sum();
        (self.vicinity.unwrap_or(cfg.threshold), features)
    }
}
