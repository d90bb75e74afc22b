//! [`PlanarScan`]: one planar range scan, as a laser driver publishes it
//! (`sensor_msgs/LaserScan`) and as a dataset's `scans.json` stores it. The one type for a
//! recorded scan across objloc: the localizer's input, the bag and CARMEN readers' output, the
//! simulator's horizontal scanner written to a dataset.
//!
//! Two other scan types remain because they are other concepts: `objloc_pf::scan_beams::BeamScan`
//! is a scan already moved into the robot frame (each beam's bearing and range taken from the
//! robot's origin, what the scan models read per particle), and `objloc_scanmatch::Scan` is a
//! point set (no beams, no limits) that the scan matchers align.

use crate::se2::Se2;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// One planar range scan, as `sensor_msgs/LaserScan` carries it: beam `i` at bearing
/// `angle_min + i·angle_increment` in the laser's frame, counter-clockwise.
///
/// In JSON a range that is not a finite number (no return) is written `null` and read back as
/// `+∞`, which means no return as well.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarScan {
    /// Bearing of the first beam (radians).
    pub angle_min: f64,
    /// Bearing step between beams (radians, may be negative).
    pub angle_increment: f64,
    /// Ranges (metres); values below `range_min`, at or beyond `range_max`, NaN or infinite
    /// mean no return.
    #[serde(serialize_with = "ranges_out", deserialize_with = "ranges_in")]
    pub ranges: Vec<f64>,
    /// Shortest valid range (metres).
    pub range_min: f64,
    /// The sensor's maximum range (metres): a reading at or beyond it is no return. Drivers and
    /// CARMEN logs write a beam that saw nothing as `range_max` itself (REP 117 asks for +∞;
    /// both are read alike), and AMCL's likelihood field skips such readings the same way
    /// (`obs_range >= range_max`).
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

    /// The bearing of beam `i` in the laser's frame.
    #[must_use]
    pub fn bearing(&self, i: usize) -> f64 {
        self.angle_min + i as f64 * self.angle_increment
    }

    /// Whether beam `i`'s range is a return: finite, at least `range_min`, below `range_max`.
    #[must_use]
    pub fn is_return(&self, i: usize) -> bool {
        self.ranges
            .get(i)
            .is_some_and(|&r| r.is_finite() && r >= self.range_min && r < self.range_max)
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

fn ranges_out<S: Serializer>(ranges: &[f64], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(ranges.iter().map(|r| r.is_finite().then_some(*r)))
}

fn ranges_in<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v: Vec<Option<f64>> = Deserialize::deserialize(d)?;
    Ok(v.into_iter().map(|r| r.unwrap_or(f64::INFINITY)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_return_survives_json_as_null() {
        let mut scan = PlanarScan::full_circle(&[Some(1.25), None, Some(0.1 + 0.2)], 8.0);
        scan.ranges.push(f64::NAN);
        let text = serde_json::to_string(&scan).unwrap();
        assert!(text.contains("null,"), "{text}");
        let back: PlanarScan = serde_json::from_str(&text).unwrap();
        assert_eq!(back.ranges[0].to_bits(), 1.25f64.to_bits());
        assert_eq!(back.ranges[2].to_bits(), (0.1f64 + 0.2).to_bits());
        assert!(back.ranges[1].is_infinite() && back.ranges[3].is_infinite());
        assert!(!back.is_return(1) && back.is_return(0));
        assert_eq!(
            back.angle_increment.to_bits(),
            scan.angle_increment.to_bits()
        );
    }
}
