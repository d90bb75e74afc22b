//! The stereo camera of the hybrid-map paper (Sec. 5: a Videre STH-MDI-C on a pan mount): its
//! geometry and depth noise, which weigh the feature matches (recognition, coarse pose). The
//! horizontal depth map it measures in simulation is objloc-hybrid-sim's.
//!
//! Stereo depth comes from disparity `d = f·b / z`; a disparity error σ_d gives a depth error
//! σ_z = z²·σ_d / (f·b), growing with the square of the depth. With the defaults (baseline
//! 12 cm, f = 500 px, σ_d = 0.3 px) σ_z is 5 mm at 1 m, 4.5 cm at 3 m, 12.5 cm at 5 m.
//! Pixels without texture give no depth ("null data", Sec. 3.1.1): a seeded drop-out.

use serde::{Deserialize, Serialize};

/// The stereo camera's geometry and noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StereoConfig {
    /// Baseline (metres).
    pub baseline_m: f64,
    /// Focal length (pixels).
    pub focal_px: f64,
    /// Standard deviation of the disparity (pixels).
    pub disparity_sigma_px: f64,
    /// Standard deviation of a feature's image position (pixels).
    pub pixel_sigma_px: f64,
    /// Nearest depth stereo returns (metres).
    pub min_range_m: f64,
    /// Farthest depth stereo returns (metres).
    pub max_range_m: f64,
    /// Height of the optical centre, and so of the horizontal depth map (metres).
    pub height_m: f64,
    /// Probability that a bin of the horizontal depth map has no texture (null data).
    pub scan_dropout: f64,
}

impl Default for StereoConfig {
    fn default() -> Self {
        StereoConfig {
            baseline_m: 0.12,
            focal_px: 500.0,
            disparity_sigma_px: 0.3,
            pixel_sigma_px: 0.5,
            min_range_m: 0.5,
            max_range_m: 7.0,
            height_m: 1.0,
            scan_dropout: 0.1,
        }
    }
}

impl StereoConfig {
    /// σ_z = z²·σ_d / (f·b): the depth standard deviation at depth `z` (metres).
    #[must_use]
    pub fn depth_sigma(&self, z: f64) -> f64 {
        z * z * self.disparity_sigma_px / (self.focal_px * self.baseline_m)
    }

    /// The lateral standard deviation at depth `z`: z·σ_px / f (metres).
    #[must_use]
    pub fn lateral_sigma(&self, z: f64) -> f64 {
        z * self.pixel_sigma_px / self.focal_px
    }

    /// A noiseless copy (for tests that need exact geometry).
    #[must_use]
    pub fn noiseless(self) -> Self {
        StereoConfig {
            disparity_sigma_px: 0.0,
            pixel_sigma_px: 0.0,
            scan_dropout: 0.0,
            ..self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_noise_grows_with_the_square_of_depth() {
        let s = StereoConfig::default();
        assert!((s.depth_sigma(1.0) - 0.005).abs() < 1e-12);
        assert!((s.depth_sigma(3.0) - 0.045).abs() < 1e-12);
        assert!((s.lateral_sigma(2.0) - 0.002).abs() < 1e-12);
    }
}
