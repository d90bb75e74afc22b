//! ρ, the distance between two PVHK descriptors (Sec. IV-B of GLSOR-3D): the Modified
//! Hausdorff distance between the curves `η = {(i/L, d_i)}`.
//!
//! The printed formula is garbled (DESIGN.md, reading 6). The default is Dubuisson–Jain:
//! `H(η, η') = max(h(η, η'), h(η', η))`, `h(A, B) = (1/|A|) Σ_{a∈A} min_{b∈B} ‖a − b‖` (Euclidean,
//! not squared); the "min of the two directed means" is an option.
//!
//! **Axes.** The abscissa `i/L` spans (0, 1]; the ordinate is the normalised descriptor, in
//! [0, 1] for both normalisations of [`crate::Normalisation`], so both axes have unit range and
//! neither dominates. `value_scale` multiplies the ordinate when one wants to weight them
//! differently. With `cyclic`, abscissae are compared on the circle (`|Δx|` wraps at 1), since
//! a boundary is a closed loop; the paper compares open curves, the default.
//!
//! **Band search.** Since `(i/L, d_i)` and `(i/L, d'_i)` share an abscissa, `min_b ‖a − b‖ ≤
//! |d_i − d'_i|`, and no `b_j` with `|i − j|/L` beyond the best distance so far can be nearer:
//! the search grows outwards from `j = i` and stops there. It is exact, and O(L·w) for
//! curves whose typical gap spans w samples, instead of O(L²).

use crate::Pvhk;
use serde::{Deserialize, Serialize};

/// Which combination of the two directed means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MhdVariant {
    /// Dubuisson–Jain: the larger directed mean (a metric-like, symmetric distance).
    #[default]
    MaxOfMeans,
    /// The smaller directed mean (more tolerant of partial matches).
    MinOfMeans,
}

/// Parameters of ρ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DistanceConfig {
    /// The MHD variant.
    pub variant: MhdVariant,
    /// Weight of the ordinate (descriptor value) against the abscissa (i/L).
    pub value_scale: f64,
    /// Compare abscissae on the circle.
    pub cyclic: bool,
}

impl Default for DistanceConfig {
    fn default() -> Self {
        Self {
            variant: MhdVariant::MaxOfMeans,
            value_scale: 1.0,
            cyclic: false,
        }
    }
}

/// The directed mean `h(a, b)` of the module docs, giving up (returning a value ≥ `cutoff`)
/// as soon as the partial sum proves that the mean exceeds `cutoff`.
#[must_use]
pub fn directed_mean(a: &[f64], b: &[f64], cfg: &DistanceConfig, cutoff: f64) -> f64 {
    let l = a.len().min(b.len());
    if l == 0 {
        return 0.0;
    }
    let dx = 1.0 / l as f64;
    let ys = cfg.value_scale;
    let limit = cutoff * l as f64;
    let mut sum = 0.0;
    for i in 0..l {
        let ai = a[i] * ys;
        let mut best2 = (ai - b[i] * ys).powi(2);
        let mut k = 1;
        let reach = if cfg.cyclic { l / 2 } else { l - 1 };
        while k <= reach && (k as f64 * dx).powi(2) < best2 {
            let gx2 = (k as f64 * dx).powi(2);
            for j in neighbours(i, k, l, cfg.cyclic).into_iter().flatten() {
                best2 = best2.min(gx2 + (ai - b[j] * ys).powi(2));
            }
            k += 1;
        }
        sum += best2.sqrt();
        if sum > limit {
            return sum / l as f64;
        }
    }
    sum / l as f64
}

fn neighbours(i: usize, k: usize, l: usize, cyclic: bool) -> [Option<usize>; 2] {
    if cyclic {
        [Some((i + k) % l), Some((i + l - k) % l)]
    } else {
        [(i + k < l).then_some(i + k), i.checked_sub(k)]
    }
}

/// ρ(a, b) on raw value slices, exact below `cutoff` (a value ≥ `cutoff` means "at least cutoff").
#[must_use]
pub fn mhd_values(a: &[f64], b: &[f64], cfg: &DistanceConfig, cutoff: f64) -> f64 {
    match cfg.variant {
        MhdVariant::MaxOfMeans => {
            let ab = directed_mean(a, b, cfg, cutoff);
            if ab >= cutoff {
                return ab;
            }
            ab.max(directed_mean(b, a, cfg, cutoff))
        }
        MhdVariant::MinOfMeans => {
            let ab = directed_mean(a, b, cfg, cutoff);
            ab.min(directed_mean(b, a, cfg, ab.min(cutoff)))
        }
    }
}

/// ρ(d, d′) = H(η, η′), the distance of Eq. 7 of GLSOR-3D.
#[must_use]
pub fn rho(a: &Pvhk, b: &Pvhk, cfg: &DistanceConfig) -> f64 {
    mhd_values(&a.values, &b.values, cfg, f64::INFINITY)
}
