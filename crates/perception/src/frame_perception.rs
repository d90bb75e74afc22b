//! One depth frame to observations `z_n = (T̃_n, d_n)` (GLSOR-3D Sec. III-C), without labels:
//! segmentation ([`crate::segmentation`]), the object sensor's range and field of view, and a
//! PVHK descriptor per complete view. This is what the localizer does with every depth frame
//! it is given, and what a frames dataset's perception does with each of its PNGs.

use crate::partial_view::{FrameCamera, PartialView};
use crate::segmentation::{SegmentationConfig, SegmentationError, segment_frame};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};
use objloc_core::angle::angle_diff;
use objloc_core::dataset::{CameraMounting, DepthCameraSpec, ObjectObservation, ObjectSensorSpec};
use objloc_mesh::DepthImage;
use objloc_pvhk::{PvhkConfig, compute_descriptor};
use objloc_render::DepthCamera;
use serde::{Deserialize, Serialize};

/// What [`perceive_frame`] does with a frame.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FramePerceptionConfig {
    /// The segmentation (floor, walls, regions, `T̃`).
    pub segmentation: SegmentationConfig,
    /// PVHK parameters of the object models; `None` computes no descriptors (the `position`
    /// update needs none).
    #[serde(skip)]
    pub pvhk: Option<PvhkConfig>,
    /// Describe views that touch the image border (they may be cut off).
    pub describe_border_views: bool,
}

/// True when a view's `T̃` is within the object sensor's range and field of view (with a
/// 0.2 rad margin: an object's centre can lie outside the image while its view is inside).
#[must_use]
pub fn in_sensor_range(s: &ObjectSensorSpec, v: &PartialView) -> bool {
    v.range >= s.min_range
        && v.range <= s.max_range
        && angle_diff(v.position[1].atan2(v.position[0]), 0.0).abs()
            <= s.fov_deg.to_radians() / 2.0 + 0.2
}

/// The PVHK descriptor of a view, unless it touches the border and `describe_border` is off
/// (or PVHK cannot describe it).
#[must_use]
pub fn describe_view(
    v: &PartialView,
    describe_border: bool,
    pvhk: &PvhkConfig,
) -> Option<Vec<f64>> {
    if v.touches_border && !describe_border {
        return None;
    }
    v.cloud()
        .ok()
        .and_then(|c| compute_descriptor(&c, pvhk).ok())
        .map(|d| d.values)
}

/// The observations of one depth frame: its segments within the sensor's range and field of
/// view, each with `T̃` in the robot frame and (when `cfg.pvhk` is set) its descriptor.
pub fn perceive_frame(
    depth: &DepthImage,
    camera: &FrameCamera,
    sensor: &ObjectSensorSpec,
    cfg: &FramePerceptionConfig,
) -> Result<Vec<ObjectObservation>, SegmentationError> {
    let seg = segment_frame(depth, camera, &cfg.segmentation)?;
    Ok(seg
        .views
        .iter()
        .filter(|v| in_sensor_range(sensor, v))
        .map(|v| ObjectObservation {
            position: v.position,
            class: None,
            descriptor: cfg
                .pvhk
                .as_ref()
                .and_then(|p| describe_view(v, cfg.describe_border_views, p)),
            partial_view: None,
            covariance: None,
            ground_points: v.ground_points.clone(),
            truth: None,
        })
        .collect())
}

/// The `camera` entry of a dataset for a simulated camera.
#[must_use]
pub fn camera_spec(camera: &DepthCamera) -> DepthCameraSpec {
    DepthCameraSpec {
        sensor: None,
        intrinsics: camera.intrinsics,
        mounting: CameraMounting {
            height: Some(camera.height),
            tilt: Some(camera.tilt),
            robot_from_camera: None,
        },
    }
}

/// The camera a dataset's `camera` entry describes (checked by
/// `objloc_core::dataset::Dataset::load_with_frames`): its intrinsics and the robot-from-camera
/// transform, given as a 4×4 matrix or as a mounting height and tilt.
#[must_use]
pub fn frame_camera(spec: &DepthCameraSpec) -> FrameCamera {
    let intrinsics = spec.intrinsics;
    let m = spec.mounting;
    let robot_from_camera = match (m.robot_from_camera, m.height) {
        (Some(t), _) => robot_from_matrix(&t),
        (None, h) => DepthCamera::default()
            .with_height(h.unwrap_or(DepthCamera::default().height))
            .with_tilt(m.tilt.unwrap_or(0.0))
            .robot_from_camera(),
    };
    FrameCamera {
        intrinsics,
        robot_from_camera,
    }
}

/// A rigid transform from a 4×4 row-major matrix (its rotation block re-orthonormalized).
#[must_use]
pub fn robot_from_matrix(t: &[[f64; 4]; 4]) -> Isometry3<f64> {
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_fn(|i, j| t[i][j]));
    Isometry3::from_parts(
        Translation3::new(t[0][3], t[1][3], t[2][3]),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}
