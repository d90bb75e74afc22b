//! The hybrid-map paper's horizontal depth map (Eq. 1 and Eq. 20): one range per degree,
//! `z(h), h = 0, 1, …, 359`, with "null data" where no depth could be measured.
//!
//! Choices (the paper is silent): bin `h` holds the directions within ±0.5° of `h` degrees
//! (counter-clockwise from the frame's x axis), so bin 0 is centred straight ahead; when several
//! points fall into one bin the nearest wins, as a z-buffer would see it. A 180° laser scan
//! fills bins 270…359 and 0…90 and leaves the others missing.

pub use crate::render::render;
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

    /// Samples the polyline through `points` (in scan order) at every whole degree: the range
    /// where the ray at h degrees crosses the segment between two consecutive points (see
    /// [`render`]). This is the paper's reading of a depth map, depth *at* h degrees, and avoids
    /// the up-to-½° aliasing of [`DepthMap360::from_points`].
    #[must_use]
    pub fn from_polyline(points: &[[f64; 2]]) -> Self {
        let mut dense = [f64::INFINITY; BINS];
        render(points.iter().copied(), &mut dense);
        let mut map = DepthMap360::default();
        for (slot, r) in map.bins.iter_mut().zip(dense) {
            *slot = r.is_finite().then_some(r);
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

    /// The valid bins as points in bin order, starting just after a missing bin so that the
    /// sequence does not break inside a run across 359° → 0°; a full map repeats its first point
    /// at the end to close the loop. The input [`render`] expects.
    #[must_use]
    pub fn to_polyline(&self) -> Vec<[f64; 2]> {
        let start = (0..BINS)
            .find(|&h| self.bins[h].is_some() && self.bins[(h + BINS - 1) % BINS].is_none());
        let points = self.to_points();
        let Some(start) = start else {
            let mut closed = points.clone();
            closed.extend(points.first());
            return closed;
        };
        let mut order: Vec<usize> = (0..BINS)
            .map(|k| (start + k) % BINS)
            .filter(|&h| self.bins[h].is_some())
            .collect();
        order.dedup();
        order
            .iter()
            .map(|&h| {
                let (s, c) = (h as f64).to_radians().sin_cos();
                let r = self.bins[h].unwrap_or(0.0);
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
    fn polyline_samples_a_wall_at_whole_degrees() {
        // A wall at x = 2 sampled by beams at half-degree offsets: the polyline gives the exact
        // range at each whole degree, 2 / cos h.
        let pts: Vec<[f64; 2]> = (0..40)
            .map(|k| (-10.25 + 0.5 * k as f64).to_radians())
            .map(|a| [2.0, 2.0 * a.tan()])
            .collect();
        let map = DepthMap360::from_polyline(&pts);
        for h in [350usize, 355, 0, 5, 9] {
            let want = 2.0 / (h as f64).to_radians().cos();
            assert!(
                (map.get(h).unwrap() - want).abs() < 1e-4,
                "bin {h}: {:?} vs {want}",
                map.get(h)
            );
        }
        assert_eq!(map.get(11), None);
        assert_eq!(map.get(180), None);
        // A depth jump is not bridged: the far wall's bins stay far, the gap stays empty.
        let jump = [[2.0, -0.1], [2.0, 0.0], [5.0, 0.2], [5.0, 0.3]];
        let m = DepthMap360::from_polyline(&jump);
        assert!((m.get(0).unwrap() - 2.0).abs() < 1e-9);
        assert!(m.get(2).is_none() || m.get(2).unwrap() > 4.9);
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
