//! Spectral matching (Leordeanu & Hebert, ICCV 2005), the geometric check of the hybrid-map
//! paper's object recognition (Sec. 4.1, ref. \[23\]).
//!
//! Candidate matches a = (observed feature i, model feature j) form the nodes of an assignment
//! graph. Two matches a, b are consistent when they preserve the distance between their
//! points: with Δ = | ‖p_a − p_b‖ − ‖v_a − v_b‖ | (3D distances are invariant to the unknown
//! rigid motion), M_ab = 4.5 − Δ² / (2σ_ab²) if Δ < 3σ_ab, else 0 (their pairwise score);
//! M_ab = 0 when a and b share a feature (one-to-one) and on the diagonal. The principal
//! eigenvector x* of M (power iteration; M is non-negative so x* is too) scores how strongly
//! each match belongs to the main consistent cluster. Greedy discretization: accept the match
//! with the largest x*, drop every match in conflict with it, repeat while x* > 0.
//!
//! Our addition: a match is accepted only if it is consistent (M_ab > 0) with at least
//! `min_support` of the matches accepted before it, so a wrong match with a small positive
//! x* (consistent with one or two others by chance) is rejected too.

use serde::{Deserialize, Serialize};

/// One candidate match for spectral matching.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Index of the observed feature.
    pub observed: usize,
    /// Index of the model feature.
    pub model: usize,
    /// The observed point (robot frame).
    pub p: [f64; 3],
    /// The model point (node frame).
    pub v: [f64; 3],
    /// Standard deviation of this match's points, combined (metres).
    pub sigma_m: f64,
}

/// Parameters of spectral matching.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpectralConfig {
    /// Floor on σ_ab (metres): model and observation are never exact.
    pub sigma_floor_m: f64,
    /// Power-iteration cap.
    pub power_iterations: usize,
    /// Fraction of the already accepted matches a new one must agree with.
    pub min_support: f64,
}

impl Default for SpectralConfig {
    fn default() -> Self {
        SpectralConfig {
            sigma_floor_m: 0.015,
            power_iterations: 60,
            min_support: 0.5,
        }
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The pairwise-consistency matrix M (row-major, n × n).
#[must_use]
pub fn consistency_matrix(c: &[Candidate], cfg: &SpectralConfig) -> Vec<f64> {
    let n = c.len();
    let mut m = vec![0.0; n * n];
    for a in 0..n {
        for b in (a + 1)..n {
            if c[a].observed == c[b].observed || c[a].model == c[b].model {
                continue;
            }
            let delta = (dist(c[a].p, c[b].p) - dist(c[a].v, c[b].v)).abs();
            let s2 = (c[a].sigma_m.powi(2) + c[b].sigma_m.powi(2)).max(cfg.sigma_floor_m.powi(2));
            if delta * delta < 9.0 * s2 {
                let score = 4.5 - delta * delta / (2.0 * s2);
                m[a * n + b] = score;
                m[b * n + a] = score;
            }
        }
    }
    m
}

/// The principal eigenvector of a non-negative symmetric matrix by power iteration.
#[must_use]
pub fn principal_eigenvector(m: &[f64], n: usize, iterations: usize) -> Vec<f64> {
    let mut x = vec![1.0 / (n.max(1) as f64).sqrt(); n];
    for _ in 0..iterations {
        let mut y: Vec<f64> = (0..n)
            .map(|a| (0..n).map(|b| m[a * n + b] * x[b]).sum())
            .collect();
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            return vec![0.0; n];
        }
        y.iter_mut().for_each(|v| *v /= norm);
        let change: f64 = y.iter().zip(&x).map(|(a, b)| (a - b).abs()).sum();
        x = y;
        if change < 1e-10 {
            break;
        }
    }
    x
}

/// The geometrically consistent one-to-one subset of `candidates` (indices into it, in the
/// order accepted).
#[must_use]
pub fn spectral_match(candidates: &[Candidate], cfg: &SpectralConfig) -> Vec<usize> {
    let n = candidates.len();
    if n == 0 {
        return Vec::new();
    }
    let m = consistency_matrix(candidates, cfg);
    let x = principal_eigenvector(&m, n, cfg.power_iterations);
    let mut alive = vec![true; n];
    let mut accepted: Vec<usize> = Vec::new();
    let floor = 1e-6 * x.iter().copied().fold(0.0, f64::max);
    loop {
        let best = (0..n)
            .filter(|&a| alive[a])
            .max_by(|&a, &b| x[a].total_cmp(&x[b]));
        let Some(a) = best.filter(|&a| x[a] > floor) else {
            break;
        };
        alive[a] = false;
        let support = accepted.iter().filter(|&&b| m[a * n + b] > 0.0).count();
        if (support as f64) < cfg.min_support * accepted.len() as f64 {
            continue;
        }
        accepted.push(a);
        let ca = candidates[a];
        for b in 0..n {
            if candidates[b].observed == ca.observed || candidates[b].model == ca.model {
                alive[b] = false;
            }
        }
    }
    accepted
}
