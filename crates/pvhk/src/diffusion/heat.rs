//! Heat diffusion from a unit source at the reference vertex (Sec. IV-A of GLSOR-3D):
//! implicit Euler on `M u̇ = −L u` with one factorisation of `A = M + Δt·L` and repeated solves
//! `A u_n = M u_{n−1}`, `M u_0 = e_s` (unit heat at the source s, the discrete Dirac δ with
//! `Σ_i M_ii u_i = 1`, conserved by every step).
//!
//! Stopping rule (DESIGN.md): stop at the smallest t with `min_i u_i ≥ θ·mean_i(u_i)` (θ = 0.1).
//! The ratio is monitored after every step; between the two steps that bracket θ the solution is
//! interpolated linearly to the crossing, so that the stopping time, and hence the descriptor,
//! varies continuously with the view instead of jumping by whole steps.

pub use crate::heat_operator::HeatOperator;
use crate::{LaplaceBeltrami, PvhkError};
use serde::{Deserialize, Serialize};

/// When heat propagation stops.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopRule {
    /// The smallest t with `min u ≥ θ·mean u` ("temperature on all points above a threshold").
    MinOverMean {
        /// θ.
        theta: f64,
    },
    /// A fixed diffusion time `t` (m²), reached in `HeatConfig::fixed_steps` steps.
    FixedTime {
        /// t.
        t: f64,
    },
}

/// Parameters of the heat diffusion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HeatConfig {
    /// The stopping rule.
    pub stop: StopRule,
    /// Δt of the threshold rule as a fraction of the mesh area (scale-free step count). On the
    /// synthetic chair/box/can set, 0.0025 … 0.04 all classify alike (the crossing is
    /// interpolated); 0.01 needs 10–30 solves per view.
    pub dt_area_fraction: f64,
    /// At most this many steps for the threshold rule; the last one is kept if θ is not reached.
    pub max_steps: usize,
    /// Steps used to reach a fixed t.
    pub fixed_steps: usize,
    /// The mass lumping of `M`.
    pub mass: crate::MassLumping,
}

impl Default for HeatConfig {
    fn default() -> Self {
        Self {
            stop: StopRule::MinOverMean { theta: 0.1 },
            dt_area_fraction: 0.01,
            max_steps: 400,
            fixed_steps: 20,
            mass: crate::MassLumping::Barycentric,
        }
    }
}

/// The temperature field at the stopping time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeatSolution {
    /// Temperature per vertex (negatives clamped to 0).
    pub u: Vec<f64>,
    /// The diffusion time reached (m²).
    pub t: f64,
    /// Linear solves performed.
    pub steps: usize,
    /// Whether the threshold rule was met (always true for a fixed t).
    pub reached: bool,
}

/// Diffuses a unit source at `source` until the stopping rule of `cfg`.
pub fn diffuse(
    ops: &LaplaceBeltrami,
    area: f64,
    source: usize,
    cfg: &HeatConfig,
) -> Result<HeatSolution, PvhkError> {
    let n = ops.mass.len();
    if source >= n {
        return Err(PvhkError::InvalidConfig(format!(
            "source vertex {source} out of {n}"
        )));
    }
    match cfg.stop {
        StopRule::FixedTime { t } => {
            let steps = cfg.fixed_steps.max(1);
            let mut op = HeatOperator::new(ops, t / steps as f64)?;
            let mut u = op.first_step(source)?;
            for _ in 1..steps {
                op.step(&mut u)?;
            }
            Ok(finish(u, t, steps, true))
        }
        StopRule::MinOverMean { theta } => {
            if !(theta > 0.0 && theta < 1.0 && cfg.dt_area_fraction > 0.0) || cfg.max_steps == 0 {
                return Err(PvhkError::InvalidConfig(format!(
                    "θ = {theta} must be in (0, 1), dt_area_fraction = {} > 0, max_steps = {} ≥ 1",
                    cfg.dt_area_fraction, cfg.max_steps
                )));
            }
            diffuse_to_threshold(
                ops,
                cfg.dt_area_fraction * area,
                source,
                theta,
                cfg.max_steps,
            )
        }
    }
}

fn diffuse_to_threshold(
    ops: &LaplaceBeltrami,
    dt0: f64,
    source: usize,
    theta: f64,
    max_steps: usize,
) -> Result<HeatSolution, PvhkError> {
    let mut op = HeatOperator::new(ops, dt0)?;
    let mut solves = 0;
    let mut refinements = 0;
    loop {
        let mut prev = op.first_step(source)?;
        solves += 1;
        let mut r_prev = min_over_mean(&prev);
        // If one step already overshoots θ, shrink Δt (numeric refactorisation only) so that
        // the crossing is bracketed by two steps of the same chain.
        if r_prev >= theta && refinements < 3 {
            op.set_dt(op.dt() / 8.0)?;
            refinements += 1;
            continue;
        }
        let mut k = 1;
        while r_prev < theta && k < max_steps {
            let mut next = prev.clone();
            op.step(&mut next)?;
            solves += 1;
            k += 1;
            let r = min_over_mean(&next);
            if r >= theta {
                let w = ((theta - r_prev) / (r - r_prev)).clamp(0.0, 1.0);
                let u = prev
                    .iter()
                    .zip(&next)
                    .map(|(a, b)| (1.0 - w) * a + w * b)
                    .collect();
                return Ok(finish(u, op.dt() * ((k - 1) as f64 + w), solves, true));
            }
            (prev, r_prev) = (next, r);
        }
        let reached = r_prev >= theta;
        return Ok(finish(prev, op.dt() * k as f64, solves, reached));
    }
}

/// `min_i u_i / mean_i u_i`, the quantity of the stopping rule.
#[must_use]
pub fn min_over_mean(u: &[f64]) -> f64 {
    let mean = u.iter().sum::<f64>() / u.len().max(1) as f64;
    let min = u.iter().copied().fold(f64::INFINITY, f64::min);
    if mean > 0.0 { min / mean } else { 0.0 }
}

fn finish(mut u: Vec<f64>, t: f64, steps: usize, reached: bool) -> HeatSolution {
    // Obtuse triangles make M + Δt·L lose the M-matrix property: tiny negative ripples are clamped.
    u.iter_mut().for_each(|x| *x = x.max(0.0));
    HeatSolution {
        u,
        t,
        steps,
        reached,
    }
}
