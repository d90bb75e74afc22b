//! The one driver: a recording's messages through the Localizer — frames, extrinsics,
//! skips, and the estimate MCAP.

use objloc_bag::BagError;
use objloc_bag::driver::{DriveOptions, Event, FrameTree, Topics, drive, order};
use objloc_bag::estimates::{EstimateOptions, EstimateWriter};
use objloc_bag::msg::{Header, LaserScan, Message, Odometry, Pose, Time, Transform};
use objloc_bag::recording::{ReadOptions, read};
use objloc_core::Se2;
use objloc_core::object_map::{Bounds, ObjectMap};
use objloc_core::occupancy_grid::{Cell, OccupancyGrid};
use objloc_localizer::{Localizer, LocalizerConfig, MapBundle, Preset};

/// A 6 × 4 m room: walls on the border cells, free inside.
fn room() -> OccupancyGrid {
    let (w, h) = (60, 40);
    let cells = (0..w * h)
        .map(|k| {
            let (i, j) = (k % w, k / w);
            if i == 0 || j == 0 || i == w - 1 || j == h - 1 {
                Cell::Occupied
            } else {
                Cell::Free
            }
        })
        .collect();
    OccupancyGrid {
        width: w,
        height: h,
        resolution: 0.1,
        origin: [0.0, 0.0, 0.0],
        cells,
    }
}

fn localizer() -> Localizer {
    let map = ObjectMap {
        version: 1,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [6.0, 4.0],
        },
        free_space: None,
        objects: Vec::new(),
    };
    let mut cfg = LocalizerConfig::preset(Preset::Scan);
    cfg.filter.particles = 300;
    Localizer::new(MapBundle::objects(map).with_grid(room()), cfg, 3).unwrap()
}

fn header(ns: i64, frame: &str) -> Header {
    Header {
        stamp: Time::from_nanos(ns),
        frame_id: frame.into(),
    }
}

/// What a laser at `pose` in the room sees (ray-marched), 37 beams over 180°.
fn scan_at(pose: Se2, ns: i64, frame: &str) -> Event {
    let grid = room();
    let n = 37;
    let ranges = (0..n)
        .map(|b| {
            let a =
                pose.theta - std::f64::consts::FRAC_PI_2 + b as f64 * std::f64::consts::PI / 36.0;
            let mut r = 0.0;
            while r < 10.0 {
                r += 0.01;
                if grid.at(pose.x + r * a.cos(), pose.y + r * a.sin()) == Cell::Occupied {
                    break;
                }
            }
            r as f32
        })
        .collect();
    Event {
        topic: "/scan".into(),
        message: Message::LaserScan(LaserScan {
            header: header(ns, frame),
            angle_min: -std::f32::consts::FRAC_PI_2,
            angle_max: std::f32::consts::FRAC_PI_2,
            angle_increment: std::f32::consts::PI / 36.0,
            range_min: 0.05,
            range_max: 20.0,
            ranges,
            ..LaserScan::default()
        }),
    }
}

fn odom(pose: Se2, ns: i64) -> Event {
    Event {
        topic: "/odom".into(),
        message: Message::Odometry(Odometry {
            header: header(ns, "odom"),
            child_frame_id: "base_link".into(),
            pose: Pose {
                position: [pose.x, pose.y, 0.0],
                orientation: objloc_core::tum::quaternion_from_yaw(pose.theta),
            },
            covariance: [0.0; 36],
        }),
    }
}

fn tf_static() -> Event {
    Event {
        topic: "/tf_static".into(),
        message: Message::Tf(vec![Transform {
            header: header(0, "base_link"),
            child_frame_id: "laser".into(),
            translation: [0.0; 3],
            rotation: [0.0, 0.0, 0.0, 1.0],
        }]),
    }
}

fn run(with_tf: bool) -> Vec<Event> {
    let mut events = Vec::new();
    if with_tf {
        events.push(tf_static());
    }
    for k in 0..20 {
        let ns = 1_000_000_000 + k * 100_000_000;
        let truth = Se2::new(1.5 + 0.1 * k as f64, 1.2, 0.3);
        events.push(odom(truth, ns));
        events.push(scan_at(truth, ns, "laser"));
    }
    events
}

#[test]
fn a_laser_frame_without_a_transform_is_an_error_naming_it() {
    let (events, _) = order(run(false), 5.0);
    let mut loc = localizer();
    let e = drive(
        &events,
        &mut loc,
        &DriveOptions::default(),
        &Topics::default(),
        |_, _| Ok(()),
    )
    .unwrap_err();
    let s = e.to_string();
    assert!(matches!(e, BagError::NoTransform { .. }), "{s}");
    assert!(
        s.contains("frame `laser` has no transform to `base_link`"),
        "{s}"
    );
    assert!(s.contains("topic /scan at stamp 1"), "{s}");
    // --laser-at-base takes it at the origin instead.
    let mut loc = localizer();
    let options = DriveOptions {
        laser_at_base: true,
        ..DriveOptions::default()
    };
    let summary = drive(&events, &mut loc, &options, &Topics::default(), |_, _| {
        Ok(())
    })
    .unwrap();
    assert_eq!(summary.scans, 20);
}

#[test]
fn frames_chain_through_the_tree() {
    let mut tree = FrameTree::default();
    let t = |parent: &str, child: &str, x: f64, yaw: f64| Transform {
        header: header(0, parent),
        child_frame_id: child.into(),
        translation: [x, 0.0, 0.1],
        rotation: objloc_core::tum::quaternion_from_yaw(yaw),
    };
    tree.add(&[
        t("base_link", "mount", 0.5, std::f64::consts::FRAC_PI_2),
        t("mount", "laser", 0.2, 0.0),
    ]);
    let (p, z) = tree.lookup("base_link", "/laser").unwrap();
    assert!(
        (p.x - 0.5).abs() < 1e-9 && (p.y - 0.2).abs() < 1e-9,
        "{p:?}"
    );
    assert!((z - 0.2).abs() < 1e-12);
    assert!(tree.lookup("base_link", "camera").is_none());
}

#[test]
fn repeated_and_early_stamps_are_counted_skips() {
    let mut events = run(true);
    // A scan before any odometry, and a second scan at the stamp of the one before it.
    events.insert(1, scan_at(Se2::new(1.5, 1.2, 0.3), 500_000_000, "laser"));
    let dup = events[3].clone();
    events.insert(4, dup);
    let (events, _) = order(events, 5.0);
    let mut loc = localizer();
    let summary = drive(
        &events,
        &mut loc,
        &DriveOptions::default(),
        &Topics::default(),
        |_, _| Ok(()),
    )
    .unwrap();
    assert_eq!(summary.scans, 20);
    assert_eq!(summary.skipped["/scan: before the first odometry"], 1);
    assert_eq!(
        summary.skipped["/scan: stamp not after the previous input"],
        1
    );
}

#[test]
fn the_estimate_mcap_holds_every_topic_and_reads_back() {
    let (events, _) = order(run(true), 5.0);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("est.mcap");
    let mut writer = EstimateWriter::new(&out, Some(room()), EstimateOptions::default()).unwrap();
    let mut loc = localizer();
    let mut last = None;
    let summary = drive(
        &events,
        &mut loc,
        &DriveOptions::default(),
        &Topics::default(),
        |l, step| {
            last = Some(step.estimate.pose);
            writer.step(step, l.particles()).map_err(|e| e.to_string())
        },
    )
    .unwrap();
    writer.finish().unwrap();
    assert_eq!(summary.scans, 20);
    let truth = Se2::new(1.5 + 1.9, 1.2, 0.3);
    // The empty 6 × 4 m room looks the same turned by 180° about its centre: the scans cannot
    // tell the truth from its twin, and which one the filter settles on is the seed's draw.
    let twin = Se2::new(
        6.0 - truth.x,
        4.0 - truth.y,
        truth.theta - std::f64::consts::PI,
    );
    let est = last.unwrap();
    assert!(
        est.distance(&truth) < 0.3 || est.distance(&twin) < 0.3,
        "{est:?} vs {truth:?} or {twin:?}"
    );
    let rec = read(&out, &|_| true, &ReadOptions::default()).unwrap();
    let count = |t: &str| rec.topic(t).map_or(0, |t| t.count);
    assert_eq!(count("/objloc/pose"), 20);
    assert_eq!(count("/objloc/particles"), 20);
    assert_eq!(count("/objloc/hypotheses"), 20);
    assert_eq!(count("/map"), 1);
    assert_eq!(count("/tf"), 20);
    // The map→odom transforms decode as TF messages from map to odom.
    let tf = rec.topics.iter().position(|t| t.name == "/tf").unwrap();
    let m = rec.messages.iter().find(|m| m.topic == tf).unwrap();
    let Message::Tf(t) = Message::decode(
        objloc_bag::msg::MessageType::Tf,
        &m.data,
        objloc_bag::wire::Encoding::Cdr,
    )
    .unwrap() else {
        panic!()
    };
    assert_eq!(
        (t[0].header.frame_id.as_str(), t[0].child_frame_id.as_str()),
        ("map", "odom")
    );
    // No temporary file is left beside it.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}
