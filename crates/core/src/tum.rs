//! TUM trajectory files (`timestamp tx ty tz qx qy qz qw`, one pose a line, `#` comments), the
//! format `evo` and the TUM RGB-D tools read. Planar poses are written with `tz = 0` and a
//! yaw-only quaternion; reading keeps the yaw of any quaternion.

use crate::error::{FormatError, TEXT_LIMIT, read_text_limited, write_atomic};
use crate::se2::Se2;
use std::fmt::Write as _;
use std::path::Path;

/// A pose at a time (seconds).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StampedPose {
    /// Time stamp (seconds).
    pub stamp: f64,
    /// The pose.
    pub pose: Se2,
}

/// Yaw of a unit quaternion `(x, y, z, w)`: `atan2(2(wz + xy), 1 − 2(y² + z²))`.
#[must_use]
pub fn yaw_from_quaternion(q: [f64; 4]) -> f64 {
    let [x, y, z, w] = q;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

/// The yaw-only unit quaternion `(0, 0, sin θ/2, cos θ/2)`.
#[must_use]
pub fn quaternion_from_yaw(theta: f64) -> [f64; 4] {
    let (s, c) = (theta / 2.0).sin_cos();
    [0.0, 0.0, s, c]
}

/// Formats a trajectory as TUM text.
#[must_use]
pub fn to_tum_string(poses: &[StampedPose]) -> String {
    let mut out = String::with_capacity(poses.len() * 64);
    out.push_str("# timestamp tx ty tz qx qy qz qw\n");
    for p in poses {
        let q = quaternion_from_yaw(p.pose.theta);
        let _ = writeln!(
            out,
            "{:.6} {:.6} {:.6} 0 {:.9} {:.9} {:.9} {:.9}",
            p.stamp, p.pose.x, p.pose.y, q[0], q[1], q[2], q[3]
        );
    }
    out
}

/// `pose` as a TUM file stores it and [`read_tum`] reads it back (positions to 1 µm, the
/// quaternion to 10⁻⁹): what a driver feeds when the run must be reproduced, bit for bit, from
/// the TUM file it writes of the unrounded poses.
#[must_use]
pub fn as_read_back(pose: StampedPose) -> StampedPose {
    parse_tum(&to_tum_string(&[pose]), Path::new("<pose>"))
        .ok()
        .and_then(|p| p.first().copied())
        .unwrap_or(pose)
}

/// Writes a TUM trajectory file atomically.
pub fn write_tum(path: &Path, poses: &[StampedPose]) -> Result<(), FormatError> {
    write_atomic(path, to_tum_string(poses).as_bytes())
}

/// Reads a TUM trajectory file.
pub fn read_tum(path: &Path) -> Result<Vec<StampedPose>, FormatError> {
    parse_tum(&read_text_limited(path, TEXT_LIMIT)?, path)
}

/// Parses TUM text; `path` is only used in error messages.
pub fn parse_tum(text: &str, path: &Path) -> Result<Vec<StampedPose>, FormatError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut v = [0.0f64; 8];
        let mut n = 0;
        for tok in line.split_whitespace() {
            if n == 8 {
                return Err(FormatError::line(
                    path,
                    i + 1,
                    "has more than 8 fields, expected `timestamp tx ty tz qx qy qz qw`",
                ));
            }
            v[n] = tok.parse().map_err(|_| {
                FormatError::line(
                    path,
                    i + 1,
                    format!("field {} is `{tok}`, expected a number", n + 1),
                )
            })?;
            if !v[n].is_finite() {
                return Err(FormatError::line(
                    path,
                    i + 1,
                    format!("field {} is not finite", n + 1),
                ));
            }
            n += 1;
        }
        if n != 8 {
            return Err(FormatError::line(
                path,
                i + 1,
                format!("has {n} fields, expected 8: `timestamp tx ty tz qx qy qz qw`"),
            ));
        }
        let q = [v[4], v[5], v[6], v[7]];
        let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-3 {
            return Err(FormatError::line(
                path,
                i + 1,
                format!("quaternion has norm {norm:.4}, expected 1"),
            ));
        }
        if let Some(prev) = out.last().map(|p: &StampedPose| p.stamp)
            && v[0] < prev
        {
            return Err(FormatError::line(
                path,
                i + 1,
                format!("time stamp {} is before the previous one {prev}", v[0]),
            ));
        }
        out.push(StampedPose {
            stamp: v[0],
            pose: Se2::new(v[1], v[2], yaw_from_quaternion(q)),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_keeps_poses() {
        let poses: Vec<_> = (0..5)
            .map(|i| StampedPose {
                stamp: f64::from(i) * 0.5,
                pose: Se2::new(f64::from(i), -1.0, 3.0 - f64::from(i)),
            })
            .collect();
        let back = parse_tum(&to_tum_string(&poses), Path::new("t.tum")).unwrap();
        for (a, b) in poses.iter().zip(&back) {
            assert!(a.pose.distance(&b.pose) < 1e-5 && a.pose.heading_error(&b.pose) < 1e-6);
            assert!((a.stamp - b.stamp).abs() < 1e-6);
        }
    }

    #[test]
    fn bad_lines_are_named() {
        let e = parse_tum("0 1 2 0 0 0 0 1\n1 1 2 0 0 0 x 1\n", Path::new("t.tum"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.tum:2:") && e.contains("field 7"), "{e}");
        let e = parse_tum("0 1 2 0 0 0 0\n", Path::new("t.tum"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("has 7 fields"), "{e}");
        let e = parse_tum("0 1 2 0 0 0 0 2\n", Path::new("t.tum"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("norm"), "{e}");
        let e = parse_tum("2 1 2 0 0 0 0 1\n1 1 2 0 0 0 0 1\n", Path::new("t.tum"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("before"), "{e}");
    }

    #[test]
    fn yaw_survives_a_full_quaternion() {
        for t in [-3.0, -1.0, 0.0, 0.7, 3.1] {
            assert!((yaw_from_quaternion(quaternion_from_yaw(t)) - t).abs() < 1e-12);
        }
    }
}
