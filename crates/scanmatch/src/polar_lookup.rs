//! d_t of Eq. 22 by table lookup: the reference depth map is resampled once into a fine polar
//! table (0.1° steps), and each hypothesis moves the current map's points (Eq. 21) and reads
//! the reference range in each point's own direction. A hypothesis then costs one transform,
//! one square root, one [`fast_atan2`] and one table read per point, with no re-rendering.
//!
//! Between two whole-degree bins of the reference the range is interpolated linearly when the
//! two bins lie on one surface ([`connected`]); across a depth jump the nearer bin's range is
//! used, as nearest-bin binning would.

use crate::depth_map::{BINS, DepthMap360};
use crate::render::{connected, floor_i};
use crate::similarity::{Similarity, fast_atan2};
use objloc_core::Se2;
use std::f64::consts::TAU;

/// Table steps per degree.
pub const STEPS_PER_DEGREE: usize = 10;
const STEPS: usize = BINS * STEPS_PER_DEGREE;

/// The reference side of the lookup comparison, prepared once per alignment.
#[derive(Debug, Clone)]
pub struct LookupComparator {
    /// Reference range per 0.1° step (`INFINITY` = missing).
    table: Vec<f32>,
    /// The current map's valid bins as points (current frame).
    current: Vec<[f64; 2]>,
    cap_m: f64,
}

/// Resamples a whole-degree map at [`STEPS_PER_DEGREE`] steps per degree.
fn resample(reference: &DepthMap360) -> Vec<f32> {
    let dense = reference.to_dense();
    let arc = 1f64.to_radians();
    (0..STEPS)
        .map(|k| {
            let (h0, step) = (k / STEPS_PER_DEGREE, k % STEPS_PER_DEGREE);
            let (a, b) = (dense[h0], dense[(h0 + 1) % BINS]);
            let f = step as f64 / STEPS_PER_DEGREE as f64;
            let z = if step == 0 {
                a
            } else if a.is_finite() && b.is_finite() && connected(a, b, chord(a, b, arc)) {
                a + f * (b - a)
            } else if f <= 0.5 {
                a
            } else {
                b
            };
            z as f32
        })
        .collect()
}

/// Distance between points at ranges `a`, `b` and directions `arc` apart (law of cosines).
fn chord(a: f64, b: f64, arc: f64) -> f64 {
    (a * a + b * b - 2.0 * a * b * arc.cos()).max(0.0).sqrt()
}

impl LookupComparator {
    /// Prepares the reference table and the current map's points.
    #[must_use]
    pub fn new(reference: &DepthMap360, current: &DepthMap360) -> Self {
        LookupComparator {
            table: resample(reference),
            current: current.to_points(),
            cap_m: f64::INFINITY,
        }
    }

    /// Caps each point's |Δz| at `cap_m` metres (non-positive: no cap).
    #[must_use]
    pub fn with_cap(mut self, cap_m: f64) -> Self {
        self.cap_m = if cap_m > 0.0 { cap_m } else { f64::INFINITY };
        self
    }

    /// d_t for the current map placed at `pose` in the reference frame: the mean capped
    /// |z_ref(φ) − r| (mm) over the moved points whose direction φ has a reference range;
    /// `valid_bins` counts those points.
    #[must_use]
    pub fn similarity(&self, pose: &Se2) -> Similarity {
        let (s, c) = pose.theta.sin_cos();
        let scale = STEPS as f64 / TAU;
        let (mut sum, mut count) = (0.0, 0usize);
        for p in &self.current {
            let (x, y) = (c * p[0] - s * p[1] + pose.x, s * p[0] + c * p[1] + pose.y);
            let mut k = floor_i(fast_atan2(y, x) * scale + 0.5);
            if k < 0 {
                k += STEPS as i64;
            }
            let z = f64::from(self.table[(k as usize) % STEPS]);
            if z.is_finite() {
                sum += ((x * x + y * y).sqrt() - z).abs().min(self.cap_m);
                count += 1;
            }
        }
        Similarity {
            mean_abs_diff_mm: if count == 0 {
                f64::INFINITY
            } else {
                1000.0 * sum / count as f64
            },
            valid_bins: count,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::similarity::DepthComparator;

    fn room() -> DepthMap360 {
        let ranges: Vec<Option<f64>> = (0..BINS)
            .map(|h| {
                let a = (h as f64).to_radians();
                // A 6 × 4 m box seen from (0.5, 0.3).
                let tx = if a.cos() > 0.0 { 2.5 } else { 3.5 } / a.cos().abs();
                let ty = if a.sin() > 0.0 { 1.7 } else { 2.3 } / a.sin().abs().max(1e-12);
                Some(tx.min(ty))
            })
            .collect();
        DepthMap360::from_ranges(&ranges)
    }

    #[test]
    fn agrees_with_the_rendered_comparison_near_the_truth() {
        let map = room();
        let (lookup, rendered) = (
            LookupComparator::new(&map, &map),
            DepthComparator::new(&map, &map),
        );
        let same = lookup.similarity(&Se2::IDENTITY);
        assert!(
            same.mean_abs_diff_mm < 1e-3 && same.valid_bins == 360,
            "{same:?}"
        );
        for pose in [Se2::new(0.1, 0.0, 0.0), Se2::new(0.0, -0.05, 0.03)] {
            let (a, b) = (lookup.similarity(&pose), rendered.similarity(&pose));
            assert!(
                (a.mean_abs_diff_mm - b.mean_abs_diff_mm).abs() < 0.25 * b.mean_abs_diff_mm,
                "{a:?} vs {b:?}"
            );
        }
        let capped = LookupComparator::new(&map, &map).with_cap(0.01);
        assert!(capped.similarity(&Se2::new(0.5, 0.0, 0.0)).mean_abs_diff_mm <= 10.0 + 1e-9);
    }

    #[test]
    fn missing_reference_bins_are_not_compared() {
        let half: Vec<Option<f64>> = (0..BINS).map(|h| (h < 90).then_some(2.0)).collect();
        let full = DepthMap360::from_ranges(&vec![Some(2.0); BINS]);
        let s = LookupComparator::new(&DepthMap360::from_ranges(&half), &full)
            .similarity(&Se2::IDENTITY);
        assert!((89..=91).contains(&s.valid_bins), "{s:?}");
        assert!(s.mean_abs_diff_mm < 1e-3);
    }
}
