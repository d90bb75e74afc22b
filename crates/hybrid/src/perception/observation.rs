//! What the robot perceives from one place (Sec. 4.1 of the hybrid-map paper): features of
//! omni-directional stereo images with their 3D positions in the robot frame {R}, and the
//! horizontal depth map (Eq. 20). A robot's own observation is read by
//! [`crate::observation_file`]; objloc-hybrid-sim simulates one (`observe`).

use crate::map_file::MAX_DESCRIPTOR_DIM;
use objloc_scanmatch::DepthMap360;
use serde::{Deserialize, Serialize};

/// One feature the robot perceived.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservedFeature {
    /// Its descriptor.
    pub descriptor: Vec<f32>,
    /// Its 3D position in the robot frame {R} (x forward, y left, z up, origin on the floor).
    pub point: [f64; 3],
    /// The range from the camera at which it was measured (metres).
    pub range_m: f64,
    /// Simulation truth: (instance, feature index); never used by the localizer (a real
    /// robot's observation file leaves it out).
    #[serde(default)]
    pub truth: (u16, u32),
}

/// Everything perceived from one place.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Observation {
    /// The features of all views.
    pub features: Vec<ObservedFeature>,
    /// The horizontal depth map (Eq. 20), robot frame: 360 ranges (metres, `null` for none).
    #[serde(
        serialize_with = "crate::node::write_depth",
        deserialize_with = "crate::node::read_depth"
    )]
    pub depth_map: DepthMap360,
}

impl Observation {
    /// The first field that is not what localization needs, and what was expected: every
    /// descriptor of 1–1024 values and as long as the first, finite descriptor values and point
    /// coordinates, and ranges ≥ 0 (a [`DepthMap360`] holds only finite, positive ranges).
    /// `None` when all is well.
    #[must_use]
    pub fn invalid_field(&self) -> Option<(String, String)> {
        let dim = self.features.first().map_or(0, |f| f.descriptor.len());
        for (i, f) in self.features.iter().enumerate() {
            let at = format!("features[{i}]");
            if f.descriptor.is_empty() || f.descriptor.len() > MAX_DESCRIPTOR_DIM {
                return Some((
                    format!("{at}.descriptor"),
                    format!("expected 1–{MAX_DESCRIPTOR_DIM} values"),
                ));
            }
            if f.descriptor.len() != dim {
                return Some((
                    format!("{at}.descriptor"),
                    format!(
                        "expected {dim} values as features[0] has, got {}",
                        f.descriptor.len()
                    ),
                ));
            }
            let finite = f.descriptor.iter().all(|x| x.is_finite())
                && f.point.iter().all(|x| x.is_finite())
                && f.range_m.is_finite()
                && f.range_m >= 0.0;
            if !finite {
                return Some((
                    at,
                    "expected finite descriptor values, point coordinates and a range ≥ 0".into(),
                ));
            }
        }
        None
    }
}
