//! The horizontal depth scan as both scan models read it: beams of bearing and range in the
//! robot frame, and the evenly spread subset of beams a particle update evaluates.
//!
//! Probabilistic Robotics (Sec. 6.3.4) treats beams as independent, which over-counts the
//! evidence of neighbouring beams; ROS AMCL's remedy, kept here, is to use a few tens of
//! evenly spaced beams (`max_beams`, 30 by default there).

use std::f64::consts::TAU;

/// One scan: `ranges[b]` along `bearings[b]` (radians, counter-clockwise from the robot's x
/// axis); `None` where nothing returned within the sensor's range.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BeamScan {
    /// Beam bearings (radians).
    pub bearings: Vec<f64>,
    /// Ranges (metres); `None` = no return.
    pub ranges: Vec<Option<f64>>,
}

impl BeamScan {
    /// A full-circle scan of `ranges.len()` evenly spaced bins, bin `b` at `b · 2π / n` (the
    /// layout of the hybrid-map paper's 360-bin depth map).
    #[must_use]
    pub fn full_circle(ranges: Vec<Option<f64>>) -> Self {
        let n = ranges.len().max(1) as f64;
        BeamScan {
            bearings: (0..ranges.len()).map(|b| TAU * b as f64 / n).collect(),
            ranges,
        }
    }

    /// Number of beams.
    #[must_use]
    pub fn len(&self) -> usize {
        self.ranges.len().min(self.bearings.len())
    }

    /// True when the scan has no beams.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Indices of at most `count` beams spread evenly over the scan; `with_misses` says
    /// whether beams without a return may be chosen (the beam model reads them, the likelihood
    /// field skips them). Non-finite ranges are never chosen.
    #[must_use]
    pub fn spread(&self, count: usize, with_misses: bool) -> Vec<usize> {
        let usable: Vec<usize> = (0..self.len())
            .filter(|&b| {
                self.bearings[b].is_finite()
                    && match self.ranges[b] {
                        Some(r) => r.is_finite() && r >= 0.0,
                        None => with_misses,
                    }
            })
            .collect();
        if usable.len() <= count {
            return usable;
        }
        (0..count)
            .map(|k| usable[k * usable.len() / count])
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_takes_evenly_spaced_returns() {
        let ranges = (0..360)
            .map(|b| (b % 3 != 0).then_some(2.0))
            .collect::<Vec<_>>();
        let s = BeamScan::full_circle(ranges);
        assert!((s.bearings[90] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let hits = s.spread(30, false);
        assert_eq!(hits.len(), 30);
        assert!(hits.iter().all(|&b| b % 3 != 0));
        assert!(hits.windows(2).all(|w| w[1] > w[0] && w[1] - w[0] <= 13));
        let all = s.spread(40, true);
        assert_eq!(all.len(), 40);
        assert!(all.iter().any(|&b| b % 3 == 0));
        assert_eq!(s.spread(1000, false).len(), 240);
    }
}
