//! The particle set `S_t = {s^[j], w^[j]}` of GLSOR-3D (Sec. II-B), stored as structure of
//! arrays so that each pass over the particles streams through memory.

use objloc_core::Se2;

/// Particles as parallel arrays; `weight` sums to one after every update.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    /// x coordinates (metres).
    pub x: Vec<f64>,
    /// y coordinates (metres).
    pub y: Vec<f64>,
    /// Headings (radians, wrapped to (-π, π]).
    pub theta: Vec<f64>,
    /// Normalized weights.
    pub weight: Vec<f64>,
}

impl Particles {
    /// `n` particles at the origin with uniform weights; callers overwrite the poses.
    #[must_use]
    pub fn with_len(n: usize) -> Self {
        let w = if n == 0 { 0.0 } else { 1.0 / n as f64 };
        Particles {
            x: vec![0.0; n],
            y: vec![0.0; n],
            theta: vec![0.0; n],
            weight: vec![w; n],
        }
    }

    /// Number of particles `J`.
    #[must_use]
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there are no particles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Particle `j` as a pose.
    #[must_use]
    pub fn pose(&self, j: usize) -> Se2 {
        Se2 {
            x: self.x[j],
            y: self.y[j],
            theta: self.theta[j],
        }
    }

    /// Writes pose `p` into particle `j`.
    pub fn set_pose(&mut self, j: usize, p: Se2) {
        self.x[j] = p.x;
        self.y[j] = p.y;
        self.theta[j] = p.theta;
    }

    /// Sets every weight to `1 / J`.
    pub fn reset_weights(&mut self) {
        let w = 1.0 / self.len().max(1) as f64;
        self.weight.iter_mut().for_each(|v| *v = w);
    }

    /// The effective sample size `1 / Σ w²` (weights normalized).
    #[must_use]
    pub fn effective_sample_size(&self) -> f64 {
        let s: f64 = self.weight.iter().map(|w| w * w).sum();
        if s > 0.0 { 1.0 / s } else { 0.0 }
    }
}
