//! The similarity measure of stochastic scan matching, Eq. 20–22 of the hybrid-map paper, and
//! its confidence, Eq. 28.
//!
//! The current horizontal depth map z_s(h) is moved into the reference frame by a hypothesised
//! pose (Eq. 21), binned again by direction (keeping the nearest return per bin), and compared
//! bin by bin with the reference map z^(N_k). Following DESIGN.md, d_t is the **mean** |Δz| over
//! the bins valid in both maps (the printed Eq. 22 is a sum, but Eq. 23 and 28 only make sense
//! for a mean), in millimetres as in the paper.

use crate::depth_map::{BINS, DepthMap360, render};
use crate::polar_lookup::LookupComparator;
use crate::ssm_config::Comparison;
use objloc_core::Se2;
pub use objloc_core::angle::fast_atan2;

/// d_t for one hypothesis: mean |Δz| in mm over `valid_bins` bins valid in both maps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    /// Mean absolute range difference (mm); infinite when no bin overlaps.
    pub mean_abs_diff_mm: f64,
    /// Number of bins valid in both maps (M_t of Eq. 28).
    pub valid_bins: usize,
}

/// Eq. 28: 0 when fewer than `min_bins` bins overlap, else 1 / (1 + γ·d_min), γ per mm.
#[must_use]
pub fn confidence(best: &Similarity, gamma_per_mm: f64, min_bins: usize) -> f64 {
    if best.valid_bins < min_bins || !best.mean_abs_diff_mm.is_finite() {
        0.0
    } else {
        1.0 / (1.0 + gamma_per_mm * best.mean_abs_diff_mm)
    }
}

/// The reference side of the comparison, prepared once per alignment.
#[derive(Debug, Clone)]
pub struct DepthComparator {
    reference: [f64; BINS],
    cap_m: f64,
    current: Vec<[f64; 2]>,
}

impl DepthComparator {
    /// Prepares a reference map and the current map (as bin-centre points, Eq. 20).
    #[must_use]
    pub fn new(reference: &DepthMap360, current: &DepthMap360) -> Self {
        DepthComparator {
            cap_m: f64::INFINITY,
            reference: reference.to_dense(),
            current: current.to_polyline(),
        }
    }

    /// Caps each bin's |Δz| at `cap_m` metres (a truncated, robust mean; not in the paper,
    /// where the cap is infinite).
    #[must_use]
    pub fn with_cap(mut self, cap_m: f64) -> Self {
        self.cap_m = if cap_m > 0.0 { cap_m } else { f64::INFINITY };
        self
    }

    /// Number of valid bins of the current map.
    #[must_use]
    pub fn current_bins(&self) -> usize {
        self.current.len()
    }

    /// d_t of Eq. 22 (as a mean) for the current map placed at `pose` in the reference frame.
    #[must_use]
    pub fn similarity(&self, pose: &Se2) -> Similarity {
        let mut moved = [f64::INFINITY; BINS];
        let (s, c) = pose.theta.sin_cos();
        // Eq. 21, then back to polar coordinates z_st(h') in the reference frame, sampled at whole
        // degrees along the current map's polyline (nearest-bin re-binning would alias by up to
        // ½° and favour rotations by whole degrees).
        let moved_points = self
            .current
            .iter()
            .map(|p| [c * p[0] - s * p[1] + pose.x, s * p[0] + c * p[1] + pose.y]);
        render(moved_points, &mut moved);
        let (mut sum, mut count) = (0.0, 0usize);
        for (a, b) in self.reference.iter().zip(&moved) {
            if a.is_finite() && b.is_finite() {
                sum += (a - b).abs().min(self.cap_m);
                count += 1;
            }
        }
        let mean = if count == 0 {
            f64::INFINITY
        } else {
            1000.0 * sum / count as f64
        };
        Similarity {
            mean_abs_diff_mm: mean,
            valid_bins: count,
        }
    }
}

/// One candidate node's comparison, as [`Comparison`] chooses.
#[derive(Debug, Clone)]
pub enum Comparator {
    /// Re-rendered bins ([`DepthComparator`]).
    Rendered(Box<DepthComparator>),
    /// Fine polar table ([`LookupComparator`]).
    Lookup(LookupComparator),
}

impl Comparator {
    /// Prepares `reference` against `current`, |Δz| capped at `cap_m` (infinite: no cap).
    #[must_use]
    pub fn new(
        kind: Comparison,
        reference: &DepthMap360,
        current: &DepthMap360,
        cap_m: f64,
    ) -> Self {
        match kind {
            Comparison::Rendered => Comparator::Rendered(Box::new(
                DepthComparator::new(reference, current).with_cap(cap_m),
            )),
            Comparison::Lookup => {
                Comparator::Lookup(LookupComparator::new(reference, current).with_cap(cap_m))
            }
        }
    }

    /// d_t (Eq. 22 as a mean) of the current map at `pose` in the reference frame.
    #[must_use]
    pub fn similarity(&self, pose: &Se2) -> Similarity {
        match self {
            Comparator::Rendered(c) => c.similarity(pose),
            Comparator::Lookup(c) => c.similarity(pose),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_maps_have_zero_difference_and_a_shift_shows() {
        let pts: Vec<[f64; 2]> = (0..360)
            .map(|h| {
                let a = (h as f64).to_radians();
                let r = 2.5 + (3.0 * a).sin();
                [r * a.cos(), r * a.sin()]
            })
            .collect();
        let map = DepthMap360::from_points(&pts);
        let cmp = DepthComparator::new(&map, &map);
        let same = cmp.similarity(&Se2::IDENTITY);
        assert!(same.mean_abs_diff_mm < 1e-9 && same.valid_bins == 360);
        let moved = cmp.similarity(&Se2::new(0.2, 0.0, 0.0));
        assert!(moved.mean_abs_diff_mm > 50.0, "{moved:?}");
        assert!((confidence(&same, 0.005, 4) - 1.0).abs() < 1e-9);
        assert_eq!(
            confidence(
                &Similarity {
                    mean_abs_diff_mm: 1.0,
                    valid_bins: 3
                },
                0.005,
                4
            ),
            0.0
        );
        assert!(
            (confidence(
                &Similarity {
                    mean_abs_diff_mm: 200.0,
                    valid_bins: 9
                },
                0.005,
                4
            ) - 0.5)
                .abs()
                < 1e-12
        );
    }
}
