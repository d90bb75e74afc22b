//! The hybrid-map paper's horizontal depth map (Eq. 1 and Eq. 20): one range per degree,
//! `z(h), h = 0, 1, …, 359`, with "null data" where no depth could be measured.
//!
//! Choices (the paper is silent): bin `h` holds the directions within ±0.5° of `h` degrees
//! (counter-clockwise from the frame's x axis), so bin 0 is centred straight ahead; when several
//! points fall into one bin the nearest wins, as a z-buffer would see it. A 180° laser scan
//! fills bins 270…359 and 0…90 and leaves the others missing.

use std::f64::consts::TAU;

/// Number of bins: one per degree.
pub const BINS: usize = 360;

/// A 360-bin horizontal depth map; ranges in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthMap360 {
    bins: Vec<Option<f64>>,
}

impl Default for DepthMap360 {
    fn default() -> Self {
        DepthMap360 {
            bins: vec![None; BINS],
        }
    }
}

/// The bin of a direction (radians, any range; NaN maps to bin 0 and callers filter it).
#[must_use]
pub fn bin_of(angle: f64) -> usize {
    let deg = (angle.rem_euclid(TAU)).to_degrees();
    // round() puts ±0.5° around h into bin h; 359.5°…360° wraps to bin 0.
    (deg.round() as usize) % BINS
}

impl DepthMap360 {
    /// A map from per-degree ranges; `None`, non-finite or non-positive entries are missing.
    /// Entries past 360 are ignored, missing entries at the end stay missing.
    #[must_use]
    pub fn from_ranges(ranges: &[Option<f64>]) -> Self {
        let mut map = DepthMap360::default();
        for (h, r) in ranges.iter().take(BINS).enumerate() {
            map.bins[h] = r.filter(|r| r.is_finite() && *r > 0.0);
        }
        map
    }

    /// Bins points (sensor frame, metres) by direction, keeping the nearest per bin.
    #[must_use]
    pub fn from_points(points: &[[f64; 2]]) -> Self {
        let mut map = DepthMap360::default();
        for p in points {
            let r = p[0].hypot(p[1]);
            if !r.is_finite() || r <= 0.0 {
                continue;
            }
            let slot = &mut map.bins[bin_of(p[1].atan2(p[0]))];
            if slot.is_none_or(|old| r < old) {
                *slot = Some(r);
            }
        }
        map
    }

    /// The range in bin `h` (degrees, taken modulo 360), or `None` when missing.
    #[must_use]
    pub fn get(&self, h: usize) -> Option<f64> {
        self.bins[h % BINS]
    }

    /// All bins, index = degrees.
    #[must_use]
    pub fn bins(&self) -> &[Option<f64>] {
        &self.bins
    }

    /// Number of bins with a range.
    #[must_use]
    pub fn valid_count(&self) -> usize {
        self.bins.iter().filter(|b| b.is_some()).count()
    }

    /// Each valid bin as a point at its centre direction.
    #[must_use]
    pub fn to_points(&self) -> Vec<[f64; 2]> {
        self.bins
            .iter()
            .enumerate()
            .filter_map(|(h, r)| r.map(|r| (h, r)))
            .map(|(h, r)| {
                let (s, c) = (h as f64).to_radians().sin_cos();
                [r * c, r * s]
            })
            .collect()
    }

    /// The ranges as a dense array with `f64::INFINITY` for missing bins (the form the
    /// stochastic scan matcher's inner loop uses).
    #[must_use]
    pub fn to_dense(&self) -> [f64; BINS] {
        let mut out = [f64::INFINITY; BINS];
        for (o, b) in out.iter_mut().zip(&self.bins) {
            if let Some(r) = b {
                *o = *r;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_are_centred_on_whole_degrees() {
        assert_eq!(bin_of(0.0), 0);
        assert_eq!(bin_of(0.49f64.to_radians()), 0);
        assert_eq!(bin_of(0.51f64.to_radians()), 1);
        assert_eq!(bin_of((-0.4f64).to_radians()), 0);
        assert_eq!(bin_of((-1.0f64).to_radians()), 359);
        assert_eq!(bin_of(90f64.to_radians()), 90);
        assert_eq!(bin_of(-90f64.to_radians()), 270);
    }

    #[test]
    fn from_points_keeps_the_nearest_and_marks_the_rest_missing() {
        let map = DepthMap360::from_points(&[[2.0, 0.0], [1.0, 0.001], [0.0, 3.0]]);
        assert!((map.get(0).unwrap() - 1.0).abs() < 1e-5);
        assert!((map.get(90).unwrap() - 3.0).abs() < 1e-12);
        assert_eq!(map.valid_count(), 2);
        assert_eq!(map.get(180), None);
        let back = DepthMap360::from_points(&map.to_points());
        assert!((back.get(90).unwrap() - 3.0).abs() < 1e-9);
    }
}
