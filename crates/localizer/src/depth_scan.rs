//! A planar scan taken from a depth frame, as ROS's `pointcloud_to_laserscan` takes one from a
//! depth camera's point cloud: the layout evidence a robot with only a depth camera has.
//!
//! Each pixel `(u, v)` of depth `z` is back-projected through the pinhole intrinsics,
//! `p_c = ((u − c_x)·z / f_x, (v − c_y)·z / f_y, z)` in the optical frame, and moved to the
//! robot frame, `p_r = T_robot←camera · p_c`. Points whose height `p_r.z` lies in
//! `[min_height, max_height]` — above the floor, below what a 2D map holds — vote for the
//! bearing bin of `atan2(p_r.y, p_r.x)`; each bin keeps its nearest range
//! `‖(p_r.x, p_r.y)‖` in `[range_min, range_max)`, a bin with none is no return. The bins cover
//! the camera's horizontal field of view, `ψ ± atan(max(c_x, w − c_x) / f_x)` about the
//! optical axis's bearing `ψ`, `angle_increment` apart.
//!
//! Unlike `depthimage_to_laserscan`, which reads one row band of the image and so needs a
//! level camera, the height band works at any tilt: a camera looking down at the floor still
//! sees the walls and furniture that the occupancy grid holds.

use objloc_mesh::DepthImage;
use objloc_perception::partial_view::FrameCamera;
use objloc_pf::scan_beams::BeamScan;
use serde::{Deserialize, Serialize};

/// How a depth frame becomes a planar scan (`perception.depth_scan` of the configuration).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DepthScanConfig {
    /// Weigh depth frames as a scan too, when the evidence weighs scans and the map has a grid.
    pub enabled: bool,
    /// Lowest point kept, metres above the floor (the floor and its noise stay out).
    pub min_height: f64,
    /// Highest point kept: an occupancy grid holds what stands up to this height (the height
    /// `objloc export-map` draws objects to).
    pub max_height: f64,
    /// Bearing bin width (radians).
    pub angle_increment: f64,
    /// Nearest range kept (metres).
    pub range_min: f64,
    /// Ranges at or beyond this are no return (metres); a depth camera's noise grows with the
    /// square of the range, so the far wall is left out.
    pub range_max: f64,
    /// Every `pixel_step`-th pixel of every `pixel_step`-th row is read.
    pub pixel_step: u32,
}

impl Default for DepthScanConfig {
    fn default() -> Self {
        DepthScanConfig {
            enabled: true,
            min_height: 0.15,
            max_height: 2.0,
            // 1°, about what `depthimage_to_laserscan` gives a 640-pixel Kinect at 1/8 scale.
            angle_increment: std::f64::consts::PI / 180.0,
            range_min: 0.3,
            range_max: 4.0,
            pixel_step: 2,
        }
    }
}

impl DepthScanConfig {
    /// The first setting that cannot make a scan, as (key, what is wrong).
    #[must_use]
    pub fn invalid_field(&self) -> Option<(&'static str, &'static str)> {
        if !(self.min_height.is_finite() && self.max_height.is_finite())
            || self.min_height >= self.max_height
        {
            return Some((
                "perception.depth_scan.min_height",
                "must be finite and below max_height",
            ));
        }
        if !(self.angle_increment.is_finite() && self.angle_increment > 1e-4) {
            return Some((
                "perception.depth_scan.angle_increment",
                "must be a finite angle above 1e-4 rad",
            ));
        }
        if !(self.range_min.is_finite() && self.range_min >= 0.0 && self.range_max > self.range_min)
        {
            return Some((
                "perception.depth_scan.range_min",
                "must be finite, non-negative and below range_max",
            ));
        }
        if self.pixel_step == 0 {
            return Some(("perception.depth_scan.pixel_step", "must be at least 1"));
        }
        None
    }
}

/// The planar scan of `depth` (metres, 0 = no data) taken by `camera`, in the robot frame:
/// bearings and ranges from the robot's origin, as the scan models read them. The frame must
/// match the camera's intrinsics (checked by the caller).
#[must_use]
pub fn depth_scan(depth: &DepthImage, camera: &FrameCamera, cfg: &DepthScanConfig) -> BeamScan {
    let k = camera.intrinsics;
    let t = camera.robot_from_camera;
    // The optical axis's bearing in the robot frame, and the half field of view about it.
    let axis = t.rotation * nalgebra::Vector3::z();
    let psi = axis.y.atan2(axis.x);
    let half_fov = (k.cx.max(f64::from(k.width) - k.cx) / k.fx).atan();
    let bins = ((2.0 * half_fov / cfg.angle_increment).ceil() as usize).clamp(1, 3600);
    let start = psi - 0.5 * bins as f64 * cfg.angle_increment;
    let mut nearest = vec![f64::INFINITY; bins];
    let step = cfg.pixel_step as usize;
    let width = depth.width as usize;
    for v in (0..depth.height as usize).step_by(step) {
        let row = &depth.data[v * width..(v + 1) * width];
        let y_over_z = (v as f64 - k.cy) / k.fy;
        for u in (0..width).step_by(step) {
            let z = f64::from(row[u]);
            if !(z > 0.0 && z.is_finite()) {
                continue;
            }
            let p_c = nalgebra::Point3::new((u as f64 - k.cx) / k.fx * z, y_over_z * z, z);
            let p = t * p_c;
            if p.z < cfg.min_height || p.z > cfg.max_height {
                continue;
            }
            let r = p.x.hypot(p.y);
            if r < cfg.range_min || r >= cfg.range_max {
                continue;
            }
            let off = objloc_core::angle::wrap_2pi(p.y.atan2(p.x) - start);
            let b = (off / cfg.angle_increment).floor();
            if b >= 0.0 && (b as usize) < bins {
                let n = &mut nearest[b as usize];
                *n = n.min(r);
            }
        }
    }
    BeamScan {
        bearings: (0..bins)
            .map(|b| start + (b as f64 + 0.5) * cfg.angle_increment)
            .collect(),
        ranges: nearest
            .into_iter()
            .map(|r| r.is_finite().then_some(r))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
    use objloc_core::camera::CameraIntrinsics;

    /// A level camera at height 0.5 m looking along the robot's x axis.
    fn level_camera(width: u32, height: u32) -> FrameCamera {
        // Optical (x right, y down, z forward) to robot (x forward, y left, z up).
        let r = nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(
            0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0,
        ));
        FrameCamera {
            intrinsics: CameraIntrinsics {
                width,
                height,
                fx: 100.0,
                fy: 100.0,
                cx: f64::from(width) / 2.0,
                cy: f64::from(height) / 2.0,
            },
            robot_from_camera: Isometry3::from_parts(
                Translation3::new(0.0, 0.0, 0.5),
                UnitQuaternion::from_rotation_matrix(&r),
            ),
        }
    }

    #[test]
    fn a_wall_ahead_gives_its_distance_over_the_cosine_of_each_bearing() {
        let cam = level_camera(160, 120);
        // A wall 2 m ahead: every pixel's optical depth is 2 m.
        let depth = DepthImage {
            width: 160,
            height: 120,
            data: vec![2.0; 160 * 120],
        };
        let scan = depth_scan(&depth, &cam, &DepthScanConfig::default());
        let fov = 2.0 * (80.0f64 / 100.0).atan();
        assert!((scan.bearings.len() as f64 - fov.to_degrees()).abs() <= 1.0);
        let mut hits = 0;
        for (b, r) in scan.bearings.iter().zip(&scan.ranges) {
            if let Some(r) = r {
                hits += 1;
                // The nearest point of a 1° bin lies at most half a bin from its centre.
                let expected = 2.0 / b.cos();
                assert!(
                    (r - expected).abs() <= expected * 0.02,
                    "bearing {b}: {r} against {expected}"
                );
            }
        }
        assert!(hits as f64 >= 0.9 * scan.bearings.len() as f64, "{hits}");
    }

    #[test]
    fn points_outside_the_height_band_or_range_are_no_return() {
        let cam = level_camera(80, 60);
        let far = DepthImage {
            width: 80,
            height: 60,
            data: vec![9.0; 80 * 60],
        };
        assert!(
            depth_scan(&far, &cam, &DepthScanConfig::default())
                .ranges
                .iter()
                .all(Option::is_none)
        );
        // Only the image's bottom rows, which look down at the floor within the band's range,
        // hold data; a band above 1 m keeps none of them.
        let mut low = DepthImage::new(80, 60);
        for v in 55..60 {
            for u in 0..80 {
                low.data[v * 80 + u] = 1.0;
            }
        }
        let cfg = DepthScanConfig {
            min_height: 1.0,
            ..DepthScanConfig::default()
        };
        assert!(
            depth_scan(&low, &cam, &cfg)
                .ranges
                .iter()
                .all(Option::is_none)
        );
    }

    #[test]
    fn a_camera_turned_left_scans_to_the_left() {
        let mut cam = level_camera(80, 60);
        cam.robot_from_camera.rotation =
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2)
                * cam.robot_from_camera.rotation;
        let depth = DepthImage {
            width: 80,
            height: 60,
            data: vec![1.5; 80 * 60],
        };
        let scan = depth_scan(&depth, &cam, &DepthScanConfig::default());
        let mid = scan.bearings[scan.bearings.len() / 2];
        assert!((mid - std::f64::consts::FRAC_PI_2).abs() < 0.02, "{mid}");
        let r = scan.ranges[scan.bearings.len() / 2].unwrap();
        assert!((r - 1.5).abs() < 0.01, "{r}");
    }

    #[test]
    fn bad_settings_are_named() {
        let cfg = DepthScanConfig {
            pixel_step: 0,
            ..DepthScanConfig::default()
        };
        assert_eq!(
            cfg.invalid_field().map(|f| f.0),
            Some("perception.depth_scan.pixel_step")
        );
        let cfg = DepthScanConfig {
            min_height: 2.5,
            ..DepthScanConfig::default()
        };
        assert!(cfg.invalid_field().is_some());
    }
}
