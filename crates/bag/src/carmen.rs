//! A CARMEN log as the messages a bag of it would hold, so that it goes through the same
//! driver ([`crate::driver::drive`]) as a bag: per `FLASER` line, a `nav_msgs/Odometry` on
//! `/odom` (the last `ODOM` line before it, at the scan's stamp) and a `sensor_msgs/LaserScan`
//! on `/scan` in frame `laser`, with one identity `base_link → laser` transform on
//! `/tf_static` (the corrected logs' poses are the laser's).
//!
//! The values are those a bag stores: ranges and angles as `float32`, yaw as a quaternion,
//! stamps as ROS times. A bag written from this log (as `.ci/bag-checks` does with Python
//! `rosbags`) localizes bit for bit as the log does.
//!
//! **Stamps.** Each line's timestamp becomes the nearest nanosecond
//! ([`Time::from_secs_f64`]). Logs that print too few digits repeat a timestamp, or even step
//! back; such a stamp is moved to 1 µs after the previous one (so it stays distinct in a TUM
//! file's six decimals), and [`CarmenRecording::stamps_adjusted`] counts them.

use crate::driver::Event;
use crate::msg::{Header, LaserScan, Message, Odometry, Pose, Time, Transform};
use objloc_core::tum::StampedPose;
use objloc_scanmatch::carmen::{CarmenLog, beam_angle};

/// A CARMEN log turned into events.
#[derive(Debug, Clone, PartialEq)]
pub struct CarmenRecording {
    /// `/tf_static`, then `/odom` and `/scan` per scan, in stamp order.
    pub events: Vec<Event>,
    /// The corrected laser pose of every scan used, at its stamp.
    pub ground_truth: Vec<StampedPose>,
    /// Stamps moved forward to keep them strictly increasing.
    pub stamps_adjusted: usize,
    /// Scans before the first `ODOM` line, left out.
    pub scans_without_odometry: usize,
}

/// The stamps of a log's scans, strictly increasing: each timestamp to the nearest
/// nanosecond, one that is not after the previous moved to 1 µs past it. Returns the stamps
/// and how many were moved.
#[must_use]
pub fn unique_stamps(timestamps: impl IntoIterator<Item = f64>) -> (Vec<Time>, usize) {
    let (mut out, mut moved) = (Vec::new(), 0);
    let mut prev: Option<i64> = None;
    for ts in timestamps {
        let mut ns = if ts.is_finite() {
            Time::from_secs_f64(ts).as_nanos()
        } else {
            i64::MIN
        };
        if let Some(p) = prev
            && ns <= p
        {
            ns = p + 1_000;
            moved += 1;
        }
        if ns == i64::MIN {
            ns = 0;
        }
        prev = Some(ns);
        out.push(Time::from_nanos(ns));
    }
    (out, moved)
}

/// The messages of a CARMEN log.
#[must_use]
pub fn carmen_events(log: &CarmenLog) -> CarmenRecording {
    let scans: Vec<_> = log.scans.iter().filter(|s| s.odometry.is_some()).collect();
    let (stamps, stamps_adjusted) = unique_stamps(scans.iter().map(|s| s.timestamp));
    let mut events = Vec::with_capacity(2 * scans.len() + 1);
    let mut ground_truth = Vec::with_capacity(scans.len());
    let header = |stamp, frame: &str| Header {
        stamp,
        frame_id: frame.into(),
    };
    if let Some(&first) = stamps.first() {
        events.push(Event {
            topic: "/tf_static".into(),
            message: Message::Tf(vec![Transform {
                header: header(first, "base_link"),
                child_frame_id: "laser".into(),
                translation: [0.0; 3],
                rotation: [0.0, 0.0, 0.0, 1.0],
            }]),
        });
    }
    for (scan, &stamp) in scans.iter().zip(&stamps) {
        let Some(o) = scan.odometry else { continue };
        events.push(Event {
            topic: "/odom".into(),
            message: Message::Odometry(Odometry {
                header: header(stamp, "odom"),
                child_frame_id: "base_link".into(),
                pose: Pose {
                    position: [o.x, o.y, 0.0],
                    // sin and cos apart (not sin_cos), as a Python or C++ writer computes them.
                    orientation: [0.0, 0.0, (o.theta / 2.0).sin(), (o.theta / 2.0).cos()],
                },
                covariance: [0.0; 36],
            }),
        });
        let n = scan.ranges.len();
        let angle_min = beam_angle(0, n);
        let step = if n >= 2 {
            beam_angle(1, n) - angle_min
        } else {
            std::f64::consts::PI
        };
        events.push(Event {
            topic: "/scan".into(),
            message: Message::LaserScan(LaserScan {
                header: header(stamp, "laser"),
                angle_min: angle_min as f32,
                angle_max: beam_angle(n.saturating_sub(1), n) as f32,
                angle_increment: step as f32,
                time_increment: 0.0,
                scan_time: 0.0,
                range_min: 0.0,
                range_max: log.max_range_m as f32,
                ranges: scan.ranges.iter().map(|&r| r as f32).collect(),
                intensities: Vec::new(),
            }),
        });
        ground_truth.push(StampedPose {
            stamp: stamp.as_secs_f64(),
            pose: scan.laser_pose,
        });
    }
    CarmenRecording {
        events,
        ground_truth,
        stamps_adjusted,
        scans_without_odometry: log.scans.len() - scans.len(),
    }
}
