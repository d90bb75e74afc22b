//! What the localizer is fed, besides odometry: a planar range scan as a laser driver publishes
//! it (`sensor_msgs/LaserScan`), and object detections from any external detector
//! (`vision_msgs/Detection3D`-like). Depth frames come as an `objloc_mesh::DepthImage` with its
//! `objloc_perception::partial_view::FrameCamera`.

use objloc_core::Se2;
use objloc_pf::scan_beams::BeamScan;
use serde::{Deserialize, Serialize};

/// One planar range scan, as `sensor_msgs/LaserScan` carries it: beam `i` at bearing
/// `angle_min + i·angle_increment` in the laser's frame, counter-clockwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanarScan {
    /// Bearing of the first beam (radians).
    pub angle_min: f64,
    /// Bearing step between beams (radians, may be negative).
    pub angle_increment: f64,
    /// Ranges (metres); values outside `[range_min, range_max]`, NaN or infinite mean no return.
    pub ranges: Vec<f64>,
    /// Shortest valid range (metres).
    pub range_min: f64,
    /// Longest valid range (metres).
    pub range_max: f64,
    /// The laser's pose in the robot frame (planar: x, y, yaw).
    pub robot_from_laser: Se2,
}

impl PlanarScan {
    /// A full-circle scan of `ranges.len()` evenly spaced bins at the robot's origin, bin `b` at
    /// `b·2π/n` (the layout of the hybrid-map paper's 360-bin depth map); `None` = no return.
    #[must_use]
    pub fn full_circle(ranges: &[Option<f64>], range_max: f64) -> Self {
        let n = ranges.len().max(1) as f64;
        PlanarScan {
            angle_min: 0.0,
            angle_increment: std::f64::consts::TAU / n,
            ranges: ranges.iter().map(|r| r.unwrap_or(f64::INFINITY)).collect(),
            range_min: 0.0,
            range_max,
            robot_from_laser: Se2::default(),
        }
    }

    /// The beams in the robot frame, as the scan models read them: each return moved from the
    /// laser's frame to the robot's, its bearing and range taken from the robot's origin.
    #[must_use]
    pub fn beams(&self) -> BeamScan {
        let t = self.robot_from_laser;
        let mut scan = BeamScan::default();
        for (i, &r) in self.ranges.iter().enumerate() {
            let a = self.angle_min + i as f64 * self.angle_increment;
            let valid = r.is_finite() && r >= self.range_min && r <= self.range_max;
            if t == Se2::default() {
                scan.bearings.push(a);
                scan.ranges.push(valid.then_some(r));
                continue;
            }
            let reach = if valid { r } else { self.range_max };
            let p = t.transform_point([reach * a.cos(), reach * a.sin()]);
            let bearing = p[1].atan2(p[0]);
            scan.bearings
                .push(if valid { bearing } else { t.theta + a });
            scan.ranges.push(valid.then(|| p[0].hypot(p[1])));
        }
        scan
    }

    /// The first field that is not a finite number or is out of range, with what is wrong.
    #[must_use]
    pub fn invalid_field(&self) -> Option<(&'static str, &'static str)> {
        if !self.angle_min.is_finite() {
            return Some(("angle_min", "is not a finite number"));
        }
        if !(self.angle_increment.is_finite() && self.angle_increment != 0.0) {
            return Some(("angle_increment", "is not a finite, non-zero number"));
        }
        if !(self.range_min.is_finite() && self.range_min >= 0.0) {
            return Some(("range_min", "is not a finite, non-negative distance"));
        }
        if !(self.range_max.is_finite() && self.range_max > self.range_min) {
            return Some(("range_max", "is not a finite distance above range_min"));
        }
        if !self.robot_from_laser.is_finite() {
            return Some(("robot_from_laser", "is not a finite pose"));
        }
        None
    }
}

/// What a detector says of an object's class.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DetectedClass {
    /// Nothing: the detection informs through its position alone.
    Unknown,
    /// One class, taken as certain up to the configuration's appearance outlier share ε.
    Name(String),
    /// Class hypotheses with their scores (`vision_msgs/ObjectHypothesis`), normalized here;
    /// classes of the map the detector does not name share nothing.
    Scores(Vec<(String, f64)>),
}

/// One object seen by an external detector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// The object's position in the robot frame (x forward, y left, z up; metres): `T̃` of
    /// Eq. 4 (z is not used).
    pub position: [f64; 3],
    /// Its class.
    pub class: DetectedClass,
    /// Its PVHK descriptor, when the detector computed one with the models' parameters; with
    /// object models it is recognized in class and view angle (Eq. 7) and takes precedence
    /// over `class`.
    pub descriptor: Option<Vec<f64>>,
}
