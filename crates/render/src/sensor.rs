//! Depth-sensor presets calibrated on published characteristics: what `--sensor kinect-v1 |
//! realsense-d435 | ideal` selects.
//!
//! A preset is a full [`NoiseModel`]: per-pixel axial noise, grazing-angle cut, depth-dependent
//! dropout and quantization, plus the image-space [`ImageEffects`] (shadows at depth
//! discontinuities, lateral noise, flying pixels, holes). The preset describes the sensor's
//! depth errors; the image size and field of view stay those of the [`crate::DepthCamera`] the
//! frame is rendered with (sizes in pixels are converted through the sensor's own focal
//! length).
//!
//! # Kinect v1 (structured light)
//!
//! - Axial noise σ(z) = 0.0012 + 0.0019·(z − 0.4)² m for incidence θ below 60°, plus
//!   `0.0001/√z · θ²/(π/2 − θ)²` beyond (Nguyen, Izadi & Lovell, "Modeling Kinect sensor noise
//!   for improved 3D reconstruction and tracking", 3DIMPVT 2012). It grows quadratically with
//!   depth to ≈ 4 cm at 5 m, as Khoshelham & Oude Elberink measured ("Accuracy and resolution
//!   of Kinect depth data for indoor mapping applications", *Sensors* 12:1437, 2012: random
//!   error σ_z = z²·σ_d/(f·b), "about 4 cm at the maximum range of 5 m").
//! - Disparity quantized to 1/8 pixel with f·b = 580 px × 0.075 m = 43.5 px·m (Khoshelham &
//!   Oude Elberink 2012): a depth step of z²/348 m, 2.6 cm at 3 m, 7 cm at 5 m.
//! - Lateral noise σ_L(θ) = 0.8 + 0.035·θ/(π/2 − θ) pixels (Nguyen et al. 2012), at the
//!   sensor's f = 580 px.
//! - Shadows: the IR projector sits 7.5 cm from the IR camera (the baseline above), on the
//!   camera's +x side: no data in a band f·b·(1/z_front − 1/z_back) px wide on the occluder's
//!   left (`shadow`).
//! - No return beyond 78° of incidence (as the default [`NoiseModel`]; Nguyen et al. fit their
//!   model up to 60–70° and report sparse, very noisy data beyond).
//! - Chosen, not taken from a measurement: flying pixels at half the pixels beside a disparity
//!   jump of more than 1 px, 30 holes of radius 1–3 px per million pixels, and dropout
//!   0.2 % + 0.2 %·z² (3.4 % at 4 m, 13 % at 8 m, where the pattern fades).
//!
//! # RealSense D435 (active stereo)
//!
//! - Axial RMS error z²·s/(f·b) with subpixel s = 0.08, baseline b = 50 mm and
//!   f = ½·848 px / tan(87°/2) = 447 px at the recommended 848×480 depth mode with the 87° HFOV
//!   of the datasheet (Grunnet-Jepsen, Sweetser & Woodfill, *Tuning depth cameras for best
//!   performance*, Intel white paper; *Intel RealSense D400 Series Product Family Datasheet*):
//!   σ(z) = 0.00358·z² m, 3.6 mm at 1 m, 14 mm at 2 m (0.7 %, inside the datasheet's ≤ 2 % at
//!   2 m), 32 mm at 3 m.
//! - Shadows: depth is in the left imager's frame and the right imager is 50 mm to its +x
//!   side, so occluded bands lie left of occluders and a band `u < f·b/z` at the image's left
//!   border has no data (the white paper's "invalid depth band").
//! - Depth is written in the TUM PNG's 0.2 mm steps (finer than the D435's default 1 mm unit;
//!   both are far below σ).
//! - Assumed like the Kinect v1 for want of a published fit: lateral noise, flying pixels,
//!   holes, dropout and the grazing cut.
//!
//! # Ideal
//!
//! [`NoiseModel::noiseless`]: the exact depth wherever a surface is in range.

use crate::image_effects::ImageEffects;
use crate::noise::{NoiseModel, Quantization};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A named depth sensor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SensorPreset {
    /// Microsoft Kinect v1 (PrimeSense structured light).
    KinectV1,
    /// Intel RealSense D435 (active infrared stereo).
    RealsenseD435,
    /// Exact depth: no noise, no missing data beyond the range limits.
    Ideal,
}

/// Kinect v1 focal length × projector baseline (px·m), Khoshelham & Oude Elberink 2012.
pub const KINECT_V1_FOCAL_PX: f64 = 580.0;
/// Kinect v1 projector–camera baseline (metres).
pub const KINECT_V1_BASELINE_M: f64 = 0.075;
/// D435 stereo baseline (metres).
pub const D435_BASELINE_M: f64 = 0.050;
/// D435 horizontal field of view of the depth imagers (degrees, datasheet).
pub const D435_HFOV_DEG: f64 = 87.0;
/// D435 recommended depth-image width (pixels).
pub const D435_WIDTH_PX: f64 = 848.0;
/// D435 RMS subpixel disparity error (pixels).
pub const D435_SUBPIXEL: f64 = 0.08;

impl SensorPreset {
    /// Every preset, in the order the CLI lists them.
    pub const ALL: [SensorPreset; 3] = [
        SensorPreset::KinectV1,
        SensorPreset::RealsenseD435,
        SensorPreset::Ideal,
    ];

    /// The CLI and file name: `kinect-v1`, `realsense-d435`, `ideal`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            SensorPreset::KinectV1 => "kinect-v1",
            SensorPreset::RealsenseD435 => "realsense-d435",
            SensorPreset::Ideal => "ideal",
        }
    }

    /// The D435's depth focal length at 848 px and 87° (pixels).
    #[must_use]
    pub fn d435_focal_px() -> f64 {
        0.5 * D435_WIDTH_PX / (0.5 * D435_HFOV_DEG).to_radians().tan()
    }

    /// The sensor's full model.
    #[must_use]
    pub fn noise_model(self) -> NoiseModel {
        let edges = ImageEffects {
            lateral_sigma_px: 0.8,
            lateral_sigma_angle: 0.035,
            edge_disparity_px: 1.0,
            flying_pixel_prob: 0.5,
            holes_per_mpx: 30.0,
            hole_radius_px: [1.0, 3.0],
            ..ImageEffects::none()
        };
        match self {
            SensorPreset::KinectV1 => NoiseModel {
                sigma_base: 0.0012,
                sigma_quad: 0.0019,
                sigma_z0: 0.4,
                sigma_angle: 0.0001,
                max_incidence_deg: 78.0,
                dropout: 0.002,
                dropout_quad: 0.002,
                quantization: Quantization::Disparity {
                    focal_baseline: KINECT_V1_FOCAL_PX * KINECT_V1_BASELINE_M,
                    subpixel: 8.0,
                },
                image: ImageEffects {
                    native_focal_px: KINECT_V1_FOCAL_PX,
                    baseline_m: KINECT_V1_BASELINE_M,
                    bounded_second_view: false,
                    ..edges
                },
            },
            SensorPreset::RealsenseD435 => {
                let f = Self::d435_focal_px();
                NoiseModel {
                    sigma_base: 0.0,
                    sigma_quad: D435_SUBPIXEL / (f * D435_BASELINE_M),
                    sigma_z0: 0.0,
                    sigma_angle: 0.0,
                    max_incidence_deg: 78.0,
                    dropout: 0.002,
                    dropout_quad: 0.002,
                    quantization: Quantization::TumStep,
                    image: ImageEffects {
                        native_focal_px: f,
                        baseline_m: D435_BASELINE_M,
                        bounded_second_view: true,
                        ..edges
                    },
                }
            }
            SensorPreset::Ideal => NoiseModel::noiseless(),
        }
    }
}

impl fmt::Display for SensorPreset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SensorPreset {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| {
                format!("unknown sensor `{s}` (expected kinect-v1, realsense-d435 or ideal)")
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_carry_the_published_numbers() {
        let k = SensorPreset::KinectV1.noise_model();
        // Khoshelham & Oude Elberink: ≈ 4 cm at 5 m.
        assert!((k.sigma(5.0) - 0.04).abs() < 0.003, "{}", k.sigma(5.0));
        // 1/8 px of disparity at f·b = 43.5: 2.6 cm at 3 m.
        assert!((k.quantization_step(3.0) - 0.0259).abs() < 0.0005);
        let d = SensorPreset::RealsenseD435.noise_model();
        assert!((SensorPreset::d435_focal_px() - 446.8).abs() < 0.2);
        // Inside the datasheet's 2 % at 2 m.
        assert!((d.sigma(2.0) - 0.0143).abs() < 0.0003 && d.sigma(2.0) < 0.04);
        assert_eq!(SensorPreset::Ideal.noise_model(), NoiseModel::noiseless());
    }

    #[test]
    fn names_round_trip() {
        for p in SensorPreset::ALL {
            assert_eq!(p.name().parse::<SensorPreset>(), Ok(p));
            assert_eq!(
                serde_json::to_string(&p).ok(),
                Some(format!("\"{}\"", p.name()))
            );
        }
        assert!("kinect".parse::<SensorPreset>().is_err());
    }
}
