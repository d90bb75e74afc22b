//! d_t of Eq. 22 by table lookup: the reference depth map is resampled once into a fine polar
//! table, and each hypothesis moves the current map's points (Eq. 21) and reads the reference
//! range in each point's own direction. A hypothesis then costs one transform, one square root,
//! one division and one table read per point, with no re-rendering.
//!
//! The table is indexed by the *diamond angle* of a direction (x, y) — in the first quadrant
//! y / (x + y), continued through the four quadrants to [0, 4) — which is monotonic in the
//! angle and needs no arctangent. With [`STEPS_PER_QUADRANT`] steps the table is finer than
//! 0.064° everywhere (dφ/dt ≤ 2 rad per unit).
//!
//! Between two whole-degree bins of the reference the range is interpolated linearly when the
//! two bins lie on one surface ([`connected`]); across a depth jump the nearer bin's range is
//! used, as nearest-bin binning would. Per whole-degree bin only the nearest moved point
//! counts (a z-buffer, as in the rendered comparison), so d_t is a mean over bins.

use crate::depth_map::{BINS, DepthMap360};
use crate::render::{connected, floor_i};
use crate::similarity::Similarity;
use objloc_core::Se2;
use std::f64::consts::FRAC_PI_2;
use std::sync::LazyLock;

/// Table steps per quarter turn of the diamond angle.
pub const STEPS_PER_QUADRANT: usize = 1800;
const STEPS: usize = 4 * STEPS_PER_QUADRANT;

/// The diamond angle of (x, y) in [0, 4), times [`STEPS_PER_QUADRANT`].
#[inline]
fn diamond_steps(x: f64, y: f64) -> f64 {
    let m = STEPS_PER_QUADRANT as f64;
    let d = if y >= 0.0 {
        if x >= 0.0 {
            y / (x + y)
        } else {
            1.0 - x / (y - x)
        }
    } else if x < 0.0 {
        2.0 - y / (-x - y)
    } else {
        3.0 + x / (x - y)
    };
    // (0, 0) gives NaN; the caller's index clamp sends it to step 0.
    d * m
}

/// The direction (degrees in [0, 360)) of every table step.
static STEP_DEGREES: LazyLock<Vec<f64>> = LazyLock::new(|| {
    (0..STEPS)
        .map(|k| {
            let (q, t) = (
                k / STEPS_PER_QUADRANT,
                (k % STEPS_PER_QUADRANT) as f64 / STEPS_PER_QUADRANT as f64,
            );
            (q as f64 * FRAC_PI_2 + t.atan2(1.0 - t)).to_degrees()
        })
        .collect()
});

/// The whole-degree bin (0…359) of every table step, for the per-bin z-buffer.
static STEP_BINS: LazyLock<Vec<u16>> = LazyLock::new(|| {
    STEP_DEGREES
        .iter()
        .map(|&d| (floor_i(d + 0.5) as usize % BINS) as u16)
        .collect()
});

/// The reference side of the lookup comparison, prepared once per alignment.
#[derive(Debug, Clone)]
pub struct LookupComparator {
    /// Reference range per diamond-angle step (`INFINITY` = missing), step 0 repeated last.
    table: Vec<f32>,
    /// The current map's valid bins as points (current frame).
    current: Vec<[f64; 2]>,
    cap_m: f64,
}

/// Resamples a whole-degree map at the table's steps.
fn resample(reference: &DepthMap360) -> Vec<f32> {
    let dense = reference.to_dense();
    let arc = 1f64.to_radians();
    let linked: Vec<bool> = (0..BINS)
        .map(|h| {
            let (a, b) = (dense[h], dense[(h + 1) % BINS]);
            a.is_finite() && b.is_finite() && connected(a, b, chord(a, b, arc))
        })
        .collect();
    STEP_DEGREES
        .iter()
        .chain(STEP_DEGREES.first())
        .map(|&deg| {
            let h0 = (deg as usize).min(BINS - 1);
            let f = deg - h0 as f64;
            let (a, b) = (dense[h0], dense[(h0 + 1) % BINS]);
            let z = if linked[h0] {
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
    /// |z_ref(φ) − r| (mm) over the whole-degree bins whose nearest moved point (direction φ,
    /// range r) has a reference range; `valid_bins` counts those bins.
    #[must_use]
    pub fn similarity(&self, pose: &Se2) -> Similarity {
        let (s, c) = pose.theta.sin_cos();
        let bins = &*STEP_BINS;
        // Per whole-degree bin the nearest moved point and its |Δz| (NaN: no reference range
        // in its direction), so that points hidden behind others from the reference's origin
        // are not compared, as the z-buffer of the rendered comparison would hide them.
        let (mut nearest, mut diff) = ([f64::INFINITY; BINS], [f64::NAN; BINS]);
        for p in &self.current {
            let (x, y) = (c * p[0] - s * p[1] + pose.x, s * p[0] + c * p[1] + pose.y);
            // Linear between the two steps around the direction; the table repeats step 0 at
            // the end, and a missing step on either side leaves z undefined (NaN or ∞).
            let t = diamond_steps(x, y);
            let k = floor_i(t).clamp(0, STEPS as i64 - 1) as usize;
            let (a, b) = (f64::from(self.table[k]), f64::from(self.table[k + 1]));
            let z = a + (t - k as f64) * (b - a);
            let r = (x * x + y * y).sqrt();
            let h = usize::from(bins[k]);
            if r < nearest[h] {
                nearest[h] = r;
                diff[h] = if z.is_finite() {
                    (r - z).abs().min(self.cap_m)
                } else {
                    f64::NAN
                };
            }
        }
        let (mut sum, mut count) = (0.0, 0usize);
        for d in diff {
            if !d.is_nan() {
                sum += d;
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
            same.mean_abs_diff_mm < 0.05 && same.valid_bins == 360,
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
    fn diamond_steps_find_the_step_of_a_direction() {
        let mut worst = 0.0f64;
        for i in 0..36_000 {
            let deg = i as f64 * 0.01;
            let (s, c) = deg.to_radians().sin_cos();
            let k = floor_i(diamond_steps(3.0 * c, 3.0 * s) + 0.5) as usize % STEPS;
            let mut err = (STEP_DEGREES[k] - deg).abs();
            err = err.min(360.0 - err);
            worst = worst.max(err);
        }
        assert!(worst < 0.033, "worst {worst}°");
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
