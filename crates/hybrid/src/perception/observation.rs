//! What the robot perceives from one place (Sec. 4.1 of the hybrid-map paper): features of
//! omni-directional stereo images with their 3D positions in the robot frame {R}, and the
//! horizontal depth map (Eq. 20). A robot's own observation is read by
//! [`crate::observation_file`]; objloc-hybrid-sim simulates one (`observe`).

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
