//! Kinect-like depth noise: what a structured-light sensor returns for a true depth.
//!
//! Axial noise is Gaussian with σ(z) = 0.0012 + 0.0019·(z − 0.4)² m (Nguyen, Izadi & Lovell,
//! "Modeling Kinect sensor noise for improved 3D reconstruction and tracking", 3DIMPVT 2012;
//! their axial model, fitted for incidence angles below ~60°). Surfaces seen at grazing angles return
//! nothing, as do depths outside the camera's range. The result is then quantized: by default
//! to the 1/5000 m step of the TUM depth PNG (the format every frame is written in), or
//! optionally in disparity, as the Kinect v1 itself does (`z = fb / d`, d in 1/8 pixel).
//! All randomness comes from the caller's seeded stream.

use objloc_mesh::png16::TUM_DEPTH_SCALE;
use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// How measured depths are rounded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Quantization {
    /// Not at all.
    None,
    /// To the TUM PNG step, 1/5000 m.
    TumStep,
    /// In disparity `d = focal_baseline / z`, rounded to `1 / subpixel` pixel.
    Disparity {
        /// Focal length × baseline (pixel·metres); 580 × 0.075 = 43.5 for the Kinect v1.
        focal_baseline: f64,
        /// Disparity steps per pixel (8 for the Kinect v1).
        subpixel: f64,
    },
}

/// The sensor noise configuration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct NoiseModel {
    /// Constant term of σ(z) (metres).
    pub sigma_base: f64,
    /// Quadratic coefficient of σ(z) (1/metre).
    pub sigma_quad: f64,
    /// Depth at which σ(z) is smallest (metres).
    pub sigma_z0: f64,
    /// Largest angle between the viewing ray and the surface normal that still returns
    /// (degrees); 90 disables the cut.
    pub max_incidence_deg: f64,
    /// Probability that any pixel returns nothing (0 = off).
    pub dropout: f64,
    /// Rounding of the measured depth.
    pub quantization: Quantization,
}

impl Default for NoiseModel {
    /// Nguyen et al. 2012 axial noise, no return beyond 78° incidence, TUM quantization.
    fn default() -> Self {
        NoiseModel {
            sigma_base: 0.0012,
            sigma_quad: 0.0019,
            sigma_z0: 0.4,
            max_incidence_deg: 78.0,
            dropout: 0.0,
            quantization: Quantization::TumStep,
        }
    }
}

impl NoiseModel {
    /// An ideal sensor: exact depth wherever a surface is in range.
    #[must_use]
    pub fn noiseless() -> Self {
        NoiseModel {
            sigma_base: 0.0,
            sigma_quad: 0.0,
            max_incidence_deg: 90.0,
            dropout: 0.0,
            quantization: Quantization::None,
            ..Self::default()
        }
    }

    /// The axial standard deviation σ(z) at true depth `z` (Nguyen et al. 2012).
    #[must_use]
    pub fn sigma(&self, z: f64) -> f64 {
        self.sigma_base + self.sigma_quad * (z - self.sigma_z0).powi(2)
    }

    /// `z` rounded as the sensor and file format would.
    #[must_use]
    pub fn quantize(&self, z: f64) -> f64 {
        match self.quantization {
            Quantization::None => z,
            // Multiplying by the step is much cheaper than dividing by the scale, per pixel.
            Quantization::TumStep => round_positive(z * TUM_DEPTH_SCALE) * (1.0 / TUM_DEPTH_SCALE),
            Quantization::Disparity {
                focal_baseline,
                subpixel,
            } => {
                let d = round_positive(focal_baseline / z * subpixel) / subpixel;
                if d > 0.0 {
                    focal_baseline / d
                } else {
                    f64::INFINITY
                }
            }
        }
    }

    /// The measured depth for a surface at true depth `z` seen at incidence `cos_incidence`
    /// (cosine of the angle between ray and normal), or `None` when nothing returns.
    pub fn measure(&self, z: f64, cos_incidence: f64, rng: &mut impl rand::Rng) -> Option<f64> {
        let cos_max = self.cos_max_incidence();
        (cos_incidence >= cos_max || cos_max <= 0.0)
            .then(|| self.measure_returned(z, rng))
            .flatten()
    }

    /// The cosine below which a surface is too oblique to return (≤ 0: no cut).
    pub(crate) fn cos_max_incidence(&self) -> f64 {
        if self.max_incidence_deg >= 90.0 {
            0.0
        } else {
            self.max_incidence_deg.to_radians().cos()
        }
    }

    /// [`NoiseModel::measure`] for a surface already known to be seen at a returning angle.
    pub(crate) fn measure_returned(&self, z: f64, rng: &mut impl rand::Rng) -> Option<f64> {
        if self.dropout > 0.0 && rng.random::<f64>() < self.dropout {
            return None;
        }
        let sigma = self.sigma(z);
        let noisy = if sigma > 0.0 {
            z + sigma * rng.sample::<f64, _>(StandardNormal)
        } else {
            z
        };
        Some(self.quantize(noisy))
    }
}

/// `x.round()` for `x ≥ 0` without a libm call (no SSE4.1 rounding on baseline x86-64).
fn round_positive(x: f64) -> f64 {
    if (0.0..4.0e15).contains(&x) {
        (x + 0.5) as i64 as f64
    } else {
        x.round()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigma_follows_nguyen() {
        let n = NoiseModel::default();
        assert!((n.sigma(0.4) - 0.0012).abs() < 1e-15);
        assert!((n.sigma(3.0) - (0.0012 + 0.0019 * 6.76)).abs() < 1e-15);
    }

    #[test]
    fn quantization_steps() {
        let tum = NoiseModel::default();
        assert!((tum.quantize(1.23456) - 1.2346).abs() < 1e-12);
        let kinect = NoiseModel {
            quantization: Quantization::Disparity {
                focal_baseline: 43.5,
                subpixel: 8.0,
            },
            ..tum
        };
        // At 3 m one disparity step is z² / (fb · 8) ≈ 2.6 cm.
        let (a, b) = (kinect.quantize(3.0), kinect.quantize(3.03));
        assert!(
            (a - 3.0).abs() < 0.014 && (b - a - 0.026).abs() < 0.002,
            "{a} {b}"
        );
        assert_eq!(NoiseModel::noiseless().quantize(1.23456), 1.23456);
    }

    #[test]
    fn grazing_surfaces_return_nothing() {
        let n = NoiseModel::default();
        let mut rng = objloc_core::rng::stream(1, &[0]);
        assert!(n.measure(2.0, 80f64.to_radians().cos(), &mut rng).is_none());
        assert!(n.measure(2.0, 70f64.to_radians().cos(), &mut rng).is_some());
        assert_eq!(
            NoiseModel::noiseless().measure(2.0, 0.01, &mut rng),
            Some(2.0)
        );
    }
}
