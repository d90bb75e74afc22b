//! Depth frames from a bag: `sensor_msgs/Image` (32FC1 metres, 16UC1 millimetres) with its
//! `sensor_msgs/CameraInfo` and the camera's optical frame on `/tf_static`, written to an MCAP,
//! read back and driven into the Localizer — the same estimates, bit for bit, as the frames
//! fed to `Localizer::depth` directly, and a robot with only a depth camera localized in a grid
//! by the frames' planar scan.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use objloc_bag::driver::{DriveOptions, Event, Topics, bag_events, depth_image, drive};
use objloc_bag::msg::{CameraInfo, Header, Image, Message, Odometry, Pose, Time, Transform};
use objloc_bag::recording::{ReadOptions, read};
use objloc_bag::writer::write_mcap_events;
use objloc_core::Se2;
use objloc_core::camera::CameraIntrinsics;
use objloc_core::object_map::{Bounds, ObjectMap};
use objloc_core::occupancy_grid::{Cell, OccupancyGrid};
use objloc_localizer::{Evidence, Localizer, LocalizerConfig, MapBundle};
use objloc_mesh::DepthImage;
use objloc_perception::partial_view::FrameCamera;
use objloc_pf::scan_distance_field::DistanceField;

/// A 6 × 4.5 m L-shaped room with a wall stub.
fn room() -> OccupancyGrid {
    let (w, h) = (120usize, 90usize);
    let cells = (0..w * h)
        .map(|k| {
            let (i, j) = (k % w, k / w);
            let border = i < 2 || j < 2 || i >= w - 2 || j >= h - 2;
            let stub = (60..64).contains(&i) && j < 50;
            if border || stub {
                Cell::Occupied
            } else if i >= 90 && j >= 60 {
                Cell::Unknown
            } else {
                Cell::Free
            }
        })
        .collect();
    OccupancyGrid {
        width: w,
        height: h,
        resolution: 0.05,
        origin: [0.0, 0.0, 0.0],
        cells,
    }
}

const K: CameraIntrinsics = CameraIntrinsics {
    width: 320,
    height: 60,
    fx: 100.0,
    fy: 100.0,
    cx: 160.0,
    cy: 30.0,
};

/// The optical frame (x right, y down, z forward) 0.5 m up, looking along the robot's x: the
/// quaternion `(x, y, z, w)` a URDF's `camera_depth_optical_frame` has.
const OPTICAL: [f64; 4] = [-0.5, 0.5, -0.5, 0.5];

fn robot_from_camera() -> Isometry3<f64> {
    let [x, y, z, w] = OPTICAL;
    Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.5),
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
    )
}

fn pose(t: usize) -> Se2 {
    Se2::new(
        1.0 + 0.08 * t as f64,
        1.2 + 0.03 * t as f64,
        0.2 + 0.1 * t as f64,
    )
}

/// What the camera sees of the room's walls from `pose` (walls as high as the image).
fn depth_at(field: &DistanceField, pose: Se2) -> DepthImage {
    let mut depth = DepthImage::new(K.width, K.height);
    for u in 0..K.width as usize {
        let bearing = -((u as f64 + 0.5 - K.cx) / K.fx).atan();
        let r = field.cast_ray(pose.x, pose.y, pose.theta + bearing, 8.0);
        if r >= 8.0 {
            continue;
        }
        // Millimetre-exact, so that 16UC1 and 32FC1 carry the same depths.
        let z = ((r * bearing.cos() * 1000.0).round() / 1000.0) as f32;
        for v in 0..K.height as usize {
            depth.data[v * K.width as usize + u] = z;
        }
    }
    depth
}

fn header(ns: i64, frame: &str) -> Header {
    Header {
        stamp: Time::from_nanos(ns),
        frame_id: frame.into(),
    }
}

fn image(depth: &DepthImage, ns: i64, millimetres: bool) -> Image {
    let data: Vec<u8> = if millimetres {
        depth
            .data
            .iter()
            .flat_map(|&d| ((d * 1000.0).round() as u16).to_le_bytes())
            .collect()
    } else {
        depth.data.iter().flat_map(|d| d.to_le_bytes()).collect()
    };
    Image {
        header: header(ns, "camera_depth_optical_frame"),
        height: depth.height,
        width: depth.width,
        encoding: if millimetres { "16UC1" } else { "32FC1" }.into(),
        is_bigendian: 0,
        step: depth.width * if millimetres { 2 } else { 4 },
        data,
    }
}

fn events(millimetres: bool) -> (Vec<Event>, Vec<DepthImage>) {
    let field = DistanceField::from_occupancy(&room(), 2.0).unwrap();
    let mut events = vec![Event {
        topic: "/tf_static".into(),
        message: Message::Tf(vec![Transform {
            header: header(0, "base_link"),
            child_frame_id: "camera_depth_optical_frame".into(),
            translation: [0.0, 0.0, 0.5],
            rotation: OPTICAL,
        }]),
    }];
    let mut frames = Vec::new();
    for t in 0..30 {
        let ns = 1_000_000_000 + t as i64 * 100_000_000;
        let p = pose(t);
        events.push(Event {
            topic: "/odom".into(),
            message: Message::Odometry(Odometry {
                header: header(ns, "odom"),
                child_frame_id: "base_link".into(),
                pose: Pose {
                    position: [p.x, p.y, 0.0],
                    orientation: objloc_core::tum::quaternion_from_yaw(p.theta),
                },
                covariance: [0.0; 36],
            }),
        });
        let mut k = [0.0; 9];
        (k[0], k[2], k[4], k[5], k[8]) = (K.fx, K.cx, K.fy, K.cy, 1.0);
        events.push(Event {
            topic: "/camera/depth/camera_info".into(),
            message: Message::CameraInfo(CameraInfo {
                header: header(ns, "camera_depth_optical_frame"),
                height: K.height,
                width: K.width,
                k,
                ..CameraInfo::default()
            }),
        });
        let depth = depth_at(&field, p);
        events.push(Event {
            topic: "/camera/depth/image_raw".into(),
            message: Message::Image(image(&depth, ns, millimetres)),
        });
        frames.push(depth);
    }
    (events, frames)
}

fn localizer() -> Localizer {
    let map = ObjectMap {
        version: 1,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [6.0, 4.5],
        },
        free_space: None,
        objects: vec![],
    };
    let mut cfg = LocalizerConfig {
        evidence: Evidence::Scan,
        ..LocalizerConfig::default()
    };
    cfg.perception.depth_scan.range_max = 8.0;
    Localizer::new(MapBundle::objects(map).with_grid(room()), cfg, 5).unwrap()
}

fn topics() -> Topics {
    Topics {
        scan: None,
        depth: Some("/camera/depth/image_raw".into()),
        camera_info: Some("/camera/depth/camera_info".into()),
        ..Topics::default()
    }
}

#[test]
fn depth_frames_from_an_mcap_localize_as_the_frames_themselves() {
    for millimetres in [false, true] {
        let (written, frames) = events(millimetres);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("depth.mcap");
        write_mcap_events(&path, &written).unwrap();
        let topics = topics();
        let rec = read(&path, &|t| topics.wants(t), &ReadOptions::default()).unwrap();
        let (events, _) = bag_events(&rec, &topics, 5.0).unwrap();
        let mut from_bag = Vec::new();
        let mut loc = localizer();
        let summary = drive(
            &events,
            &mut loc,
            &DriveOptions::default(),
            &topics,
            |_, s| {
                from_bag.push(s.estimate.pose);
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(summary.depth_frames, 30, "{summary:?}");
        // The same frames straight into the Localizer.
        let camera = FrameCamera {
            intrinsics: K,
            robot_from_camera: robot_from_camera(),
        };
        let mut direct = localizer();
        for (t, depth) in frames.iter().enumerate() {
            let s = 1.0 + t as f64 * 0.1;
            // The odometry's yaw as the driver reads it back from its quaternion.
            let p = pose(t);
            let yaw =
                objloc_bag::driver::planar_yaw(objloc_core::tum::quaternion_from_yaw(p.theta));
            direct.odometry(s, Se2::new(p.x, p.y, yaw)).unwrap();
            let e = direct.depth(s, depth, &camera).unwrap();
            let b = from_bag[t];
            assert_eq!(
                [
                    e.pose.x.to_bits(),
                    e.pose.y.to_bits(),
                    e.pose.theta.to_bits()
                ],
                [b.x.to_bits(), b.y.to_bits(), b.theta.to_bits()],
                "step {t} ({})",
                if millimetres { "16UC1" } else { "32FC1" }
            );
        }
        let last = *from_bag.last().unwrap();
        assert!(last.distance(&pose(29)) < 0.2, "{last:?}");
        assert!(last.heading_error(&pose(29)).to_degrees() < 5.0);
    }
}

#[test]
fn a_depth_image_of_another_encoding_or_too_short_is_refused() {
    let depth = DepthImage::new(4, 2);
    let mut m = image(&depth, 0, true);
    assert_eq!(depth_image(&m).unwrap().data.len(), 8);
    m.encoding = "rgb8".into();
    assert!(depth_image(&m).unwrap_err().contains("rgb8"));
    let mut m = image(&depth, 0, false);
    m.data.truncate(10);
    assert!(depth_image(&m).unwrap_err().contains("bytes"));
    // Big-endian millimetres and NaN metres.
    let m = Image {
        header: header(0, "c"),
        height: 1,
        width: 2,
        encoding: "16UC1".into(),
        is_bigendian: 1,
        step: 4,
        data: vec![0x03, 0xE8, 0, 0],
    };
    assert_eq!(depth_image(&m).unwrap().data, vec![1.0, 0.0]);
    let m = Image {
        encoding: "32FC1".into(),
        is_bigendian: 0,
        step: 8,
        data: [f32::NAN.to_le_bytes(), 2.5f32.to_le_bytes()].concat(),
        ..m
    };
    assert_eq!(depth_image(&m).unwrap().data, vec![0.0, 2.5]);
}
