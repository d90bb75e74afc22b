//! Range scans and the point sets every matcher aligns.
//!
//! - [`RangeScan`]: bearings and ranges as a sensor reports them, with a validity flag per beam.
//! - [`Scan`]: the valid returns as 2D points in the sensor frame (x ahead, y left), the input of
//!   [`crate::ScanMatcher::align`].
//!
//! The hybrid-map paper's 360-bin horizontal depth map is [`crate::DepthMap360`]; it converts to
//! and from [`Scan`].

use crate::depth_map::DepthMap360;

/// Bearings (radians, counter-clockwise from the sensor's x axis) and ranges (metres).
#[derive(Debug, Clone, PartialEq)]
pub struct RangeScan {
    /// Beam bearings.
    pub angles: Vec<f64>,
    /// Beam ranges; meaningful only where `valid`.
    pub ranges: Vec<f64>,
    /// Whether the beam returned a usable range.
    pub valid: Vec<bool>,
}

impl RangeScan {
    /// A scan whose beam `b` is valid when `min_range < ranges[b] < max_range` (finite). Extra
    /// entries of the longer of `angles`/`ranges` are dropped.
    #[must_use]
    pub fn new(mut angles: Vec<f64>, mut ranges: Vec<f64>, min_range: f64, max_range: f64) -> Self {
        let n = angles.len().min(ranges.len());
        angles.truncate(n);
        ranges.truncate(n);
        let valid = angles
            .iter()
            .zip(&ranges)
            .map(|(a, r)| a.is_finite() && r.is_finite() && *r > min_range && *r < max_range)
            .collect();
        RangeScan {
            angles,
            ranges,
            valid,
        }
    }

    /// Number of beams (valid or not).
    #[must_use]
    pub fn len(&self) -> usize {
        self.ranges.len()
    }

    /// True when the scan has no beams.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }

    /// Number of valid beams.
    #[must_use]
    pub fn valid_count(&self) -> usize {
        self.valid.iter().filter(|v| **v).count()
    }

    /// The valid returns as points `r·(cos a, sin a)`.
    #[must_use]
    pub fn to_points(&self) -> Vec<[f64; 2]> {
        (0..self.len())
            .filter(|&b| self.valid[b])
            .map(|b| {
                let (s, c) = self.angles[b].sin_cos();
                [self.ranges[b] * c, self.ranges[b] * s]
            })
            .collect()
    }
}

/// A 2D point set in the sensor frame: what the matchers align.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scan {
    /// The points (metres); all finite.
    pub points: Vec<[f64; 2]>,
}

impl Scan {
    /// A scan from points, dropping non-finite ones.
    #[must_use]
    pub fn new(points: Vec<[f64; 2]>) -> Self {
        Scan {
            points: points
                .into_iter()
                .filter(|p| p[0].is_finite() && p[1].is_finite())
                .collect(),
        }
    }

    /// The valid beams of a range scan.
    #[must_use]
    pub fn from_range_scan(scan: &RangeScan) -> Self {
        Scan::new(scan.to_points())
    }

    /// The valid bins of a horizontal depth map, each at its bin centre.
    #[must_use]
    pub fn from_depth_map(map: &DepthMap360) -> Self {
        Scan::new(map.to_points())
    }

    /// Number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when the scan has no points.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The points moved by `pose` (`pose.transform_point` on each).
    #[must_use]
    pub fn transformed(&self, pose: &objloc_core::Se2) -> Vec<[f64; 2]> {
        let (s, c) = pose.theta.sin_cos();
        self.points
            .iter()
            .map(|p| [c * p[0] - s * p[1] + pose.x, s * p[0] + c * p[1] + pose.y])
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validity_excludes_the_bounds_and_non_finite_ranges() {
        let s = RangeScan::new(
            vec![0.0, 0.1, 0.2, 0.3, 0.4],
            vec![0.05, 1.0, 30.0, f64::NAN, 2.0],
            0.05,
            30.0,
        );
        assert_eq!(s.valid, vec![false, true, false, false, true]);
        let p = s.to_points();
        assert_eq!(p.len(), 2);
        assert!((p[0][0] - 0.1f64.cos()).abs() < 1e-12 && (p[0][1] - 0.1f64.sin()).abs() < 1e-12);
    }

    #[test]
    fn transformed_matches_se2() {
        let scan = Scan::new(vec![[1.0, 2.0], [-3.0, 0.5]]);
        let pose = objloc_core::Se2::new(0.3, -0.2, 1.1);
        for (q, p) in scan.transformed(&pose).iter().zip(&scan.points) {
            let e = pose.transform_point(*p);
            assert!((q[0] - e[0]).abs() < 1e-12 && (q[1] - e[1]).abs() < 1e-12);
        }
    }
}
