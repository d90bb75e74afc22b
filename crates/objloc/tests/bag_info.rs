//! `objloc bag info` on the bag crate's fixtures (a ROS 2 MCAP and a ROS 1 bag written by
//! Python `rosbags` from `tiny.log`). The expected topics, counts and times were read from the
//! same files with Python's `mcap` and `rosbags` readers, not with objloc.

#[allow(dead_code)] // Only objloc_ok is used here.
mod common;

use common::objloc_ok;
use std::path::PathBuf;
use std::process::Command;

fn fixture(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../bag/tests/data")
        .join(name)
        .display()
        .to_string()
}

/// (topic, type as the ROS 2 MCAP names it, count).
const TOPICS: [(&str, &str, u64); 3] = [
    ("/tf_static", "tf2_msgs/msg/TFMessage", 1),
    ("/odom", "nav_msgs/msg/Odometry", 6),
    ("/scan", "sensor_msgs/msg/LaserScan", 6),
];
const FIRST_S: f64 = 1000.25;
const LAST_S: f64 = 1000.75;

#[test]
fn text_lists_every_topic_with_type_count_rate_and_use() {
    for (name, format, ros1) in [
        ("tiny.mcap", "MCAP", false),
        ("tiny.bag", "ROS 1 bag v2.0", true),
    ] {
        let out = String::from_utf8(objloc_ok(&["bag", "info", &fixture(name)])).unwrap();
        let lines: Vec<&str> = out.lines().collect();
        assert!(lines[0].ends_with(&format!("{name}: {format}")), "{out}");
        assert_eq!(lines[1], "3 topics, 13 messages, 0.500 s", "{out}");
        assert!(lines[2].starts_with("topic"), "{out}");
        for (k, (topic, ty, count)) in TOPICS.iter().enumerate() {
            let ty = if ros1 {
                ty.replace("/msg/", "/")
            } else {
                ty.to_string()
            };
            let cols: Vec<&str> = lines[3 + k].split_whitespace().collect();
            assert_eq!(cols[0], *topic, "{out}");
            assert_eq!(cols[1], ty, "{out}");
            assert_eq!(cols[2], if ros1 { "ros1" } else { "cdr" }, "{out}");
            assert_eq!(cols[3], count.to_string(), "{out}");
            let rate = if *count > 1 { "10.00" } else { "0.00" };
            assert_eq!(cols[4], rate, "{out}");
        }
        assert!(lines[3].contains("transforms (sensor extrinsics)"), "{out}");
        assert!(lines[4].contains("odometry (motion)"), "{out}");
        assert!(lines[5].contains("scan evidence"), "{out}");
        assert_eq!(lines.len(), 6, "{out}");
    }
}

#[test]
fn json_holds_the_same_as_the_text() {
    for (name, format) in [("tiny.mcap", "MCAP"), ("tiny.bag", "ROS 1 bag v2.0")] {
        let out = objloc_ok(&["bag", "info", &fixture(name), "--json"]);
        let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
        assert_eq!(v["format"], format);
        assert_eq!(v["messages"], 13);
        assert!((v["span_s"].as_f64().unwrap() - 0.5).abs() < 1e-9, "{v}");
        let topics = v["topics"].as_array().unwrap();
        assert_eq!(topics.len(), 3);
        for (t, (topic, ty, count)) in topics.iter().zip(TOPICS) {
            assert_eq!(t["name"], topic);
            assert_eq!(
                t["type"].as_str().unwrap().replace("/msg/", "/"),
                ty.replace("/msg/", "/")
            );
            assert_eq!(t["count"], count);
            assert!(
                (t["first_s"].as_f64().unwrap() - FIRST_S).abs() < 1e-6,
                "{t}"
            );
            let last = if count > 1 { LAST_S } else { FIRST_S };
            assert!((t["last_s"].as_f64().unwrap() - last).abs() < 1e-6, "{t}");
            let rate = if count > 1 { 10.0 } else { 0.0 };
            assert!((t["rate_hz"].as_f64().unwrap() - rate).abs() < 1e-9, "{t}");
            assert!(t["objloc"].is_string(), "{t}");
        }
    }
}

#[test]
fn a_damaged_or_foreign_file_is_one_line_and_exit_status_3() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(fixture("tiny.mcap")).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let text = dir.path().join("notes.txt");
    std::fs::write(&text, "not a recording\n").unwrap();
    for (file, needle) in [
        (&cut, "truncated MCAP"),
        (&text, "not a recording objloc reads"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_objloc"))
            .args(["bag", "info", &file.display().to_string()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{err}");
        assert!(err.contains(needle), "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(out.stdout.is_empty());
    }
}
