//! The depth camera on the robot: intrinsics, range limits, mounting height and tilt.
//!
//! Frames: the robot frame has x forward, y left, z up, origin on the floor. The camera sits
//! `height` above the robot origin and looks along robot x, pitched down by `tilt`. Its
//! optical frame is the standard one: z along the optical axis, x to the right in the image,
//! y down.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use objloc_core::Se2;
use objloc_mesh::CameraIntrinsics;
use serde::{Deserialize, Serialize};

/// A Kinect-like depth camera mounted on the robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DepthCamera {
    /// Pinhole intrinsics (default 640×480, f = 525).
    pub intrinsics: CameraIntrinsics,
    /// Nearest depth returned (metres); closer surfaces give no data but still occlude.
    pub min_range: f64,
    /// Farthest depth returned (metres).
    pub max_range: f64,
    /// Height of the optical centre above the floor (metres).
    pub height: f64,
    /// Downward pitch of the optical axis (radians; 0 = horizontal).
    pub tilt: f64,
}

impl Default for DepthCamera {
    /// Kinect v1: 640×480, f = 525, 0.4–8 m, 0.8 m above the floor, looking level.
    fn default() -> Self {
        DepthCamera {
            intrinsics: CameraIntrinsics::default(),
            min_range: 0.4,
            max_range: 8.0,
            height: 0.8,
            tilt: 0.0,
        }
    }
}

impl DepthCamera {
    /// The camera at another height.
    #[must_use]
    pub fn with_height(self, height: f64) -> Self {
        DepthCamera { height, ..self }
    }

    /// The camera pitched down by `tilt` radians.
    #[must_use]
    pub fn with_tilt(self, tilt: f64) -> Self {
        DepthCamera { tilt, ..self }
    }

    /// The optical frame in the robot frame: `robot_T_camera`.
    #[must_use]
    pub fn robot_from_camera(&self) -> Isometry3<f64> {
        // Columns: the optical x (right = −y), y (down = −z) and z (forward = +x) axes.
        let optical = Matrix3::new(0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0);
        let optical = Rotation3::from_matrix_unchecked(optical);
        // A positive rotation about robot y turns +x towards −z: looking down.
        let pitch = Rotation3::from_axis_angle(&Vector3::y_axis(), self.tilt);
        let rotation = UnitQuaternion::from_rotation_matrix(&(pitch * optical));
        Isometry3::from_parts(Translation3::new(0.0, 0.0, self.height), rotation)
    }

    /// The optical frame in the world for the robot at `robot` on the floor: `world_T_camera`.
    #[must_use]
    pub fn world_from_camera(&self, robot: Se2) -> Isometry3<f64> {
        floor_pose(robot, 0.0) * self.robot_from_camera()
    }
}

/// The 3D pose of something placed on the floor at planar pose `pose`, raised by `z`.
#[must_use]
pub fn floor_pose(pose: Se2, z: f64) -> Isometry3<f64> {
    Isometry3::new(Vector3::new(pose.x, pose.y, z), Vector3::z() * pose.theta)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn the_optical_axis_looks_along_robot_x_with_image_y_down() {
        let cam = DepthCamera::default();
        let t = cam.world_from_camera(Se2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2));
        // Robot at (1, 2) facing +y: a point 3 m ahead at camera height is at optical (0, 0, 3).
        let p = t.inverse() * Point3::new(1.0, 5.0, 0.8);
        assert!((p - Point3::new(0.0, 0.0, 3.0)).norm() < 1e-12, "{p}");
        // A point to the robot's right (+x in the world here) is at optical +x; above is −y.
        let right = t.inverse() * Point3::new(2.0, 5.0, 1.3);
        assert!(
            (right.x - 1.0).abs() < 1e-12 && (right.y + 0.5).abs() < 1e-12,
            "{right}"
        );
    }

    #[test]
    fn positive_tilt_looks_down() {
        let cam = DepthCamera::default().with_tilt(0.3);
        let axis = cam.robot_from_camera() * Vector3::z();
        assert!(
            (axis - Vector3::new(0.3f64.cos(), 0.0, -0.3f64.sin())).norm() < 1e-12,
            "{axis}"
        );
    }
}
