//! The one "recording → Localizer" driver. A recording of any kind — an MCAP bag, a ROS 1
//! bag, a CARMEN log — becomes a list of [`Event`]s (a topic, a message of the model in
//! [`crate::msg`]) in stamp order; [`drive`] feeds them to a [`Localizer`] and reports what it
//! used and what it skipped.
//!
//! Order: messages are sorted by header stamp; at one stamp odometry comes before the sensor
//! inputs (the localizer takes the last odometry at or before each sensor input), and then
//! file order. `/tf_static` is taken whole before the first input (it is static).
//!
//! A message whose stamp goes backwards on its own topic (in file order) is skipped and
//! counted; a gap longer than `max_gap_s` (of [`bag_events`] and [`order`]) between two messages of one topic
//! is counted (the estimate carries on from odometry). Both appear in the [`Summary`].

use crate::error::BagError;
use crate::msg::{
    CameraInfo, Detection3DArray, Image, LaserScan, Message, MessageType, Time, Transform,
};
use crate::recording::Recording;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use objloc_core::Se2;
use objloc_core::camera::CameraIntrinsics;
use objloc_core::tum::yaw_from_quaternion;
use objloc_localizer::{
    DetectedClass, Detection, Localizer, LocalizerError, LocalizerEstimate, PlanarScan,
};
use objloc_mesh::DepthImage;
use objloc_perception::partial_view::FrameCamera;
use std::collections::{BTreeMap, HashMap};

/// One message of a recording, on its topic.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// The topic it came on.
    pub topic: String,
    /// The message.
    pub message: Message,
}

impl Event {
    /// Its stamp (the header's; a TF message's first transform's, or zero when empty).
    #[must_use]
    pub fn stamp(&self) -> Time {
        self.message.stamp().unwrap_or_default()
    }
}

/// Which topics carry what.
#[derive(Debug, Clone, PartialEq)]
pub struct Topics {
    /// `nav_msgs/Odometry` (required).
    pub odom: String,
    /// `sensor_msgs/LaserScan` (required when given).
    pub scan: Option<String>,
    /// `vision_msgs/Detection3DArray` (required when given).
    pub detections: Option<String>,
    /// `sensor_msgs/Image` depth frames, `16UC1` millimetres or `32FC1` metres (required when
    /// given), perceived by the localizer as a depth camera's frames.
    pub depth: Option<String>,
    /// `sensor_msgs/CameraInfo` of the depth frames (required with `depth`).
    pub camera_info: Option<String>,
    /// Dynamic transforms (optional).
    pub tf: String,
    /// Static transforms (optional).
    pub tf_static: String,
}

impl Default for Topics {
    fn default() -> Self {
        Topics {
            odom: "/odom".into(),
            scan: Some("/scan".into()),
            detections: None,
            depth: None,
            camera_info: None,
            tf: "/tf".into(),
            tf_static: "/tf_static".into(),
        }
    }
}

impl Topics {
    fn required(&self) -> Vec<(&str, MessageType)> {
        let mut out = vec![(self.odom.as_str(), MessageType::Odometry)];
        if let Some(s) = &self.scan {
            out.push((s, MessageType::LaserScan));
        }
        if let Some(d) = &self.detections {
            out.push((d, MessageType::Detections));
        }
        if let Some(d) = &self.depth {
            out.push((d, MessageType::Image));
        }
        if let Some(c) = &self.camera_info {
            out.push((c, MessageType::CameraInfo));
        }
        out
    }

    /// Whether `topic` is one of these.
    #[must_use]
    pub fn wants(&self, topic: &str) -> bool {
        topic == self.odom
            || topic == self.tf
            || topic == self.tf_static
            || self.scan.as_deref() == Some(topic)
            || self.detections.as_deref() == Some(topic)
            || self.depth.as_deref() == Some(topic)
            || self.camera_info.as_deref() == Some(topic)
    }
}

/// Skips and gaps found while ordering a recording's messages.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Ordering {
    /// Messages skipped, by reason (`"/scan: stamp went backwards"` → count).
    pub skipped: BTreeMap<String, usize>,
    /// Gaps longer than the limit, by topic.
    pub gaps: BTreeMap<String, usize>,
}

/// Decodes the messages of `topics` in `rec` and puts them in stamp order. Every topic asked
/// for must be present with the right type, and in an encoding objloc decodes.
pub fn bag_events(
    rec: &Recording,
    topics: &Topics,
    max_gap_s: f64,
) -> Result<(Vec<Event>, Ordering), BagError> {
    for (name, ty) in topics.required() {
        let Some(t) = rec.topic(name) else {
            return Err(BagError::MissingTopic {
                path: rec.path.clone(),
                topic: name.into(),
                expected: format!("{ty:?}"),
                available: rec.available(),
            });
        };
        if t.message_type() != Some(ty) {
            return Err(BagError::WrongType {
                path: rec.path.clone(),
                topic: name.into(),
                found: t.type_name.clone(),
                expected: format!("{ty:?}"),
            });
        }
    }
    for t in rec.topics.iter().filter(|t| topics.wants(&t.name)) {
        let is_tf = t.name == topics.tf || t.name == topics.tf_static;
        if t.message_type().is_none() || (is_tf && t.message_type() != Some(MessageType::Tf)) {
            return Err(BagError::WrongType {
                path: rec.path.clone(),
                topic: t.name.clone(),
                found: t.type_name.clone(),
                expected: "a type objloc reads".into(),
            });
        }
        if t.wire().is_none() {
            return Err(BagError::Unsupported {
                path: rec.path.clone(),
                what: format!(
                    "topic {} has message encoding `{}` (objloc decodes cdr and ros1)",
                    t.name, t.encoding
                ),
            });
        }
    }
    let mut events = Vec::with_capacity(rec.messages.len());
    for m in &rec.messages {
        let t = &rec.topics[m.topic];
        let (Some(ty), Some(wire)) = (t.message_type(), t.wire()) else {
            continue;
        };
        let message = Message::decode(ty, &m.data, wire).map_err(|e| BagError::Decode {
            path: rec.path.clone(),
            topic: t.name.clone(),
            type_name: t.type_name.clone(),
            stamp: m.log_ns as f64 * 1e-9,
            what: e.0,
        })?;
        events.push(Event {
            topic: t.name.clone(),
            message,
        });
    }
    Ok(order(events, max_gap_s))
}

/// Puts events in stamp order (odometry and transforms first at one stamp, then file order),
/// skipping what goes backwards on its own topic and counting long gaps.
#[must_use]
pub fn order(events: Vec<Event>, max_gap_s: f64) -> (Vec<Event>, Ordering) {
    let mut ordering = Ordering::default();
    let mut last: HashMap<String, Time> = HashMap::new();
    let mut kept = Vec::with_capacity(events.len());
    for e in events {
        let stamp = e.stamp();
        if !matches!(e.message, Message::Tf(_)) {
            if let Some(&prev) = last.get(&e.topic) {
                if stamp < prev {
                    *ordering
                        .skipped
                        .entry(format!("{}: stamp went backwards", e.topic))
                        .or_default() += 1;
                    continue;
                }
                if (stamp.as_nanos() - prev.as_nanos()) as f64 * 1e-9 > max_gap_s {
                    *ordering.gaps.entry(e.topic.clone()).or_default() += 1;
                }
            }
            last.insert(e.topic.clone(), stamp);
        }
        kept.push(e);
    }
    let rank = |m: &Message| match m {
        Message::Tf(_) => 0,
        Message::Odometry(_) => 1,
        _ => 2,
    };
    kept.sort_by_key(|e| (e.stamp(), rank(&e.message)));
    (kept, ordering)
}

/// How the driver treats frames and time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DriveOptions {
    /// The robot's frame; `None`: the odometry's `child_frame_id`.
    pub base_frame: Option<String>,
    /// Take a laser whose frame has no transform at the robot's origin, instead of an error.
    pub laser_at_base: bool,
}

/// What a run used and skipped.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    /// Odometry messages taken.
    pub odometry: usize,
    /// Scans weighed.
    pub scans: usize,
    /// Detection arrays weighed.
    pub detections: usize,
    /// Depth frames perceived and weighed.
    pub depth_frames: usize,
    /// Transform messages read.
    pub transforms: usize,
    /// Skipped inputs, by reason.
    pub skipped: BTreeMap<String, usize>,
    /// Gaps longer than the limit, by topic.
    pub gaps: BTreeMap<String, usize>,
    /// Stamps moved forward to keep them unique (CARMEN logs with too few digits).
    pub stamps_adjusted: usize,
    /// First and last stamp of the inputs (seconds).
    pub span: Option<(f64, f64)>,
}

impl Summary {
    /// Skipped inputs, all reasons.
    #[must_use]
    pub fn skipped_total(&self) -> usize {
        self.skipped.values().sum()
    }
}

/// One step of a run, given to the caller's callback.
#[derive(Debug)]
pub struct Step<'a> {
    /// The topic of the sensor input.
    pub topic: &'a str,
    /// Its stamp.
    pub stamp: Time,
    /// The localizer's answer.
    pub estimate: &'a LocalizerEstimate,
    /// The odometry frame and the robot's pose in it at this step.
    pub odometry: Option<(&'a str, Se2)>,
}

/// The yaw of a unit quaternion `(x, y, z, w)`, rounded to the nano-radian. Two writers that
/// compute a quaternion from one yaw with different math libraries (Python's `math.sin` and
/// Rust's differ by one ulp now and then) give the same yaw here, so a bag of a log localizes
/// bit for bit as the log; 1e-9 rad is far below any sensor's resolution.
#[must_use]
pub fn planar_yaw(q: [f64; 4]) -> f64 {
    (yaw_from_quaternion(q) * 1e9).round() / 1e9
}

/// Planar transforms between frames, from TF messages.
#[derive(Debug, Default)]
pub struct FrameTree {
    /// Per child frame: its parent, its planar pose and height there, and the same transform
    /// in full (roll and pitch kept, for cameras).
    parent: HashMap<String, (String, Se2, f64, Isometry3<f64>)>,
}

impl FrameTree {
    /// Takes the transforms of one TF message.
    pub fn add(&mut self, transforms: &[Transform]) {
        for t in transforms {
            let pose = Se2::new(t.translation[0], t.translation[1], planar_yaw(t.rotation));
            let [x, y, z, w] = t.rotation;
            self.parent.insert(
                t.child_frame_id.trim_start_matches('/').to_string(),
                (
                    t.header.frame_id.trim_start_matches('/').to_string(),
                    pose,
                    t.translation[2],
                    Isometry3::from_parts(
                        Translation3::new(t.translation[0], t.translation[1], t.translation[2]),
                        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
                    ),
                ),
            );
        }
    }

    /// `frame`'s planar pose in `base` (and its height), following parents; `None` when no
    /// chain of transforms links them.
    #[must_use]
    pub fn lookup(&self, base: &str, frame: &str) -> Option<(Se2, f64)> {
        let (base, mut f) = (base.trim_start_matches('/'), frame.trim_start_matches('/'));
        let (mut pose, mut z) = (Se2::default(), 0.0);
        for _ in 0..64 {
            if f == base {
                return Some((pose, z));
            }
            let (parent, t, tz, _) = self.parent.get(f)?;
            pose = *t * pose;
            z += tz;
            f = parent;
        }
        None
    }

    /// `frame` in `base` in full 3D (a camera's optical frame, tilted and rolled), following
    /// parents; `None` when no chain links them.
    #[must_use]
    pub fn lookup_3d(&self, base: &str, frame: &str) -> Option<Isometry3<f64>> {
        let (base, mut f) = (base.trim_start_matches('/'), frame.trim_start_matches('/'));
        let mut pose = Isometry3::identity();
        for _ in 0..64 {
            if f == base {
                return Some(pose);
            }
            let (parent, _, _, full) = self.parent.get(f)?;
            pose = full * pose;
            f = parent;
        }
        None
    }

    /// The error for a sensor message on `topic` at `stamp` whose `frame` has no transform to
    /// `base`, listing the frames the tree knows.
    fn missing(&self, topic: &str, stamp: f64, frame: &str, base: String) -> BagError {
        BagError::NoTransform {
            topic: topic.to_string(),
            stamp,
            frame: frame.to_string(),
            base,
            known: self.known(),
        }
    }

    fn known(&self) -> String {
        let mut k: Vec<&str> = self.parent.keys().map(String::as_str).collect();
        k.sort_unstable();
        if k.is_empty() {
            "none".into()
        } else {
            k.join(", ")
        }
    }
}

/// The scan as the localizer takes it, with the laser at `robot_from_laser`.
#[must_use]
pub fn planar_scan(m: &LaserScan, robot_from_laser: Se2) -> PlanarScan {
    PlanarScan {
        angle_min: f64::from(m.angle_min),
        angle_increment: f64::from(m.angle_increment),
        ranges: m.ranges.iter().map(|&r| f64::from(r)).collect(),
        range_min: f64::from(m.range_min),
        range_max: f64::from(m.range_max),
        robot_from_laser,
    }
}

/// The detections as the localizer takes them, moved into the robot frame by
/// `robot_from_frame`: the bounding box's centre, the hypotheses as class scores, and the
/// x–y block of the best hypothesis's pose covariance turned into the robot frame
/// (`R Σ Rᵀ`; none when it is all zeros, ROS's "not given").
#[must_use]
pub fn detections(m: &Detection3DArray, robot_from_frame: (Se2, f64)) -> Vec<Detection> {
    m.detections
        .iter()
        .map(|d| {
            let c = d.center.position;
            let p = robot_from_frame.0.transform_point([c[0], c[1]]);
            let covariance = d
                .results
                .iter()
                .max_by(|a, b| a.score.total_cmp(&b.score))
                .map(|h| {
                    [
                        h.covariance[0],
                        h.covariance[1],
                        h.covariance[6],
                        h.covariance[7],
                    ]
                })
                .filter(|c| c.iter().any(|v| *v != 0.0))
                .map(|c| rotate_covariance(&c, robot_from_frame.0.theta));
            Detection {
                position: [p[0], p[1], c[2] + robot_from_frame.1],
                class: if d.results.is_empty() {
                    DetectedClass::Unknown
                } else {
                    DetectedClass::Scores(
                        d.results
                            .iter()
                            .map(|h| (h.class_id.clone(), h.score))
                            .collect(),
                    )
                },
                descriptor: None,
                covariance,
            }
        })
        .collect()
}

/// `R(θ) Σ R(θ)ᵀ` of a row-major 2×2 `Σ`.
fn rotate_covariance(c: &[f64; 4], theta: f64) -> [f64; 4] {
    let r = nalgebra::Rotation2::new(theta);
    let m = r * nalgebra::Matrix2::new(c[0], c[1], c[2], c[3]) * r.transpose();
    [m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]]
}

/// A `sensor_msgs/Image` depth frame in metres (0 = no data): `16UC1` in millimetres (as
/// OpenNI and RealSense drivers publish it), `32FC1` in metres (NaN and ∞ become 0), either
/// byte order, rows `step` bytes apart.
///
/// # Errors
/// Another encoding, or fewer bytes than the size and step say, as what is wrong.
pub fn depth_image(m: &Image) -> Result<DepthImage, String> {
    let bytes = match m.encoding.as_str() {
        "16UC1" | "mono16" => 2,
        "32FC1" => 4,
        other => {
            return Err(format!(
                "depth encoding `{other}`, expected 16UC1 (millimetres) or 32FC1 (metres)"
            ));
        }
    };
    let (w, h) = (m.width as usize, m.height as usize);
    let step = m.step as usize;
    if w == 0 || h == 0 || step < w * bytes || m.data.len() < step * (h - 1) + w * bytes {
        return Err(format!(
            "{}×{} pixels of {bytes} bytes with a {step}-byte step need {} bytes, the message has {}",
            m.width,
            m.height,
            step * h.saturating_sub(1) + w * bytes,
            m.data.len()
        ));
    }
    let big = m.is_bigendian != 0;
    let mut out = DepthImage::new(m.width, m.height);
    for v in 0..h {
        let row = &m.data[v * step..v * step + w * bytes];
        for (u, px) in row.chunks_exact(bytes).enumerate() {
            let d = if bytes == 2 {
                let raw = [px[0], px[1]];
                let mm = if big {
                    u16::from_be_bytes(raw)
                } else {
                    u16::from_le_bytes(raw)
                };
                // Rounded once, from the exact millimetres: the f32 nearest mm / 1000.
                (f64::from(mm) / 1000.0) as f32
            } else {
                let raw = [px[0], px[1], px[2], px[3]];
                let m = if big {
                    f32::from_be_bytes(raw)
                } else {
                    f32::from_le_bytes(raw)
                };
                if m.is_finite() && m > 0.0 { m } else { 0.0 }
            };
            out.data[v * w + u] = d;
        }
    }
    Ok(out)
}

/// The pinhole intrinsics of a `sensor_msgs/CameraInfo` (its `K`), for its image size.
#[must_use]
pub fn camera_intrinsics(m: &CameraInfo) -> CameraIntrinsics {
    CameraIntrinsics {
        width: m.width,
        height: m.height,
        fx: m.k[0],
        fy: m.k[4],
        cx: m.k[2],
        cy: m.k[5],
    }
}

/// Feeds `events` (in stamp order, see [`order`]) to `localizer`, calling `each` after every
/// sensor step; an `Err` from it stops the run.
pub fn drive(
    events: &[Event],
    localizer: &mut Localizer,
    options: &DriveOptions,
    topics: &Topics,
    mut each: impl FnMut(&Localizer, &Step<'_>) -> Result<(), String>,
) -> Result<Summary, BagError> {
    let mut summary = Summary::default();
    let mut tree = FrameTree::default();
    for e in events.iter().filter(|e| e.topic == topics.tf_static) {
        if let Message::Tf(t) = &e.message {
            tree.add(t);
            summary.transforms += 1;
        }
    }
    let mut odom: Option<(String, String, Se2)> = None;
    let mut intrinsics: Option<CameraIntrinsics> = None;
    let skip = |summary: &mut Summary, why: String| *summary.skipped.entry(why).or_default() += 1;
    for e in events {
        let stamp = e.stamp();
        let s = stamp.as_secs_f64();
        let refused = |err: LocalizerError, summary: &mut Summary| -> Result<(), BagError> {
            match err {
                LocalizerError::OutOfOrder { .. } | LocalizerError::RepeatedStamp { .. } => {
                    skip(
                        summary,
                        format!("{}: stamp not after the previous input", e.topic),
                    );
                    Ok(())
                }
                LocalizerError::NoOdometry { .. } => {
                    skip(summary, format!("{}: before the first odometry", e.topic));
                    Ok(())
                }
                source => Err(BagError::Localizer {
                    topic: e.topic.clone(),
                    source,
                }),
            }
        };
        let (answer, weighed) = match &e.message {
            Message::Tf(t) if e.topic == topics.tf => {
                tree.add(t);
                summary.transforms += 1;
                continue;
            }
            Message::Odometry(m) if e.topic == topics.odom => {
                let p = &m.pose;
                let pose = Se2::new(p.position[0], p.position[1], planar_yaw(p.orientation));
                match localizer.odometry(s, pose) {
                    Ok(()) => {
                        summary.odometry += 1;
                        odom = Some((m.header.frame_id.clone(), m.child_frame_id.clone(), pose));
                    }
                    Err(err) => refused(err, &mut summary)?,
                }
                continue;
            }
            Message::LaserScan(m) if topics.scan.as_deref() == Some(e.topic.as_str()) => {
                let base = base_frame(options, odom.as_ref());
                let frame = &m.header.frame_id;
                let extrinsic = match tree.lookup(&base, frame) {
                    Some((t, _)) => t,
                    None if options.laser_at_base || frame.is_empty() => Se2::default(),
                    None => return Err(tree.missing(&e.topic, s, frame, base)),
                };
                (
                    localizer.scan(s, &planar_scan(m, extrinsic)),
                    &mut summary.scans,
                )
            }
            Message::CameraInfo(m) if topics.camera_info.as_deref() == Some(e.topic.as_str()) => {
                intrinsics = Some(camera_intrinsics(m));
                continue;
            }
            Message::Image(m) if topics.depth.as_deref() == Some(e.topic.as_str()) => {
                let Some(k) = intrinsics else {
                    skip(
                        &mut summary,
                        format!("{}: before the first camera info", e.topic),
                    );
                    continue;
                };
                let base = base_frame(options, odom.as_ref());
                let frame = &m.header.frame_id;
                let Some(robot_from_camera) = tree.lookup_3d(&base, frame) else {
                    return Err(tree.missing(&e.topic, s, frame, base));
                };
                let unusable = |what: String| BagError::Unusable {
                    topic: e.topic.clone(),
                    stamp: s,
                    what,
                };
                let depth = depth_image(m).map_err(unusable)?;
                if (depth.width, depth.height) != (k.width, k.height) {
                    return Err(unusable(format!(
                        "a {}×{} image, but the camera info is for {}×{}",
                        depth.width, depth.height, k.width, k.height
                    )));
                }
                let camera = FrameCamera {
                    intrinsics: k,
                    robot_from_camera,
                };
                (
                    localizer.depth(s, &depth, &camera),
                    &mut summary.depth_frames,
                )
            }
            Message::Detections(m) if topics.detections.as_deref() == Some(e.topic.as_str()) => {
                let base = base_frame(options, odom.as_ref());
                let frame = &m.header.frame_id;
                let Some(t) = tree.lookup(&base, frame) else {
                    return Err(tree.missing(&e.topic, s, frame, base));
                };
                (
                    localizer.detections(s, &detections(m, t)),
                    &mut summary.detections,
                )
            }
            _ => continue,
        };
        let estimate = match answer {
            Ok(est) => {
                *weighed += 1;
                est
            }
            Err(err) => {
                refused(err, &mut summary)?;
                continue;
            }
        };
        summary.span = Some(match summary.span {
            None => (s, s),
            Some((a, _)) => (a, s),
        });
        let step = Step {
            topic: &e.topic,
            stamp,
            estimate: &estimate,
            odometry: odom.as_ref().map(|(f, _, p)| (f.as_str(), *p)),
        };
        each(localizer, &step).map_err(BagError::Stopped)?;
    }
    Ok(summary)
}

fn base_frame(options: &DriveOptions, odom: Option<&(String, String, Se2)>) -> String {
    options
        .base_frame
        .clone()
        .or_else(|| odom.map(|o| o.1.clone()).filter(|c| !c.is_empty()))
        .unwrap_or_else(|| "base_link".into())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{Detection3D, Header, ObjectHypothesis, Pose};

    fn array(covariances: &[[f64; 36]]) -> Detection3DArray {
        Detection3DArray {
            header: Header::default(),
            detections: vec![Detection3D {
                results: covariances
                    .iter()
                    .enumerate()
                    .map(|(i, c)| ObjectHypothesis {
                        class_id: format!("c{i}"),
                        score: 0.2 + 0.5 * i as f64,
                        pose: Pose::default(),
                        covariance: *c,
                    })
                    .collect(),
                center: Pose {
                    position: [2.0, 0.0, 0.5],
                    orientation: [0.0, 0.0, 0.0, 1.0],
                },
                size: [0.5; 3],
                id: String::new(),
            }],
        }
    }

    /// The best hypothesis's x–y covariance, turned from the camera's frame into the robot's.
    #[test]
    fn a_detection_keeps_its_best_hypothesis_covariance_in_the_robot_frame() {
        let mut along_x = [0.0; 36];
        along_x[0] = 0.25; // σ_x 0.5 m in the detector's frame
        along_x[7] = 0.01;
        let mut other = [0.0; 36];
        other[0] = 9.0;
        other[7] = 9.0;
        // The detector's frame is turned 90° in the robot's: its x is the robot's y.
        let frame = (Se2::new(0.1, 0.0, std::f64::consts::FRAC_PI_2), 0.3);
        let d = detections(&array(&[other, along_x]), frame);
        let c = d[0].covariance.expect("a covariance");
        assert!(
            (c[0] - 0.01).abs() < 1e-12 && (c[3] - 0.25).abs() < 1e-12,
            "{c:?}"
        );
        assert!(c[1].abs() < 1e-12 && c[2].abs() < 1e-12, "{c:?}");
        assert!((d[0].position[1] - 2.0).abs() < 1e-12);
        // All zeros is ROS's "not given".
        assert_eq!(detections(&array(&[[0.0; 36]]), frame)[0].covariance, None);
    }
}
