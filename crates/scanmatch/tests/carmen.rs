//! CARMEN reading: the real logs of `../shared/data/laser` (skipped when absent) and
//! malformed text.

use objloc_scanmatch::carmen::{beam_angle, parse_carmen};
use objloc_scanmatch::{CarmenOptions, read_carmen};
use std::path::{Path, PathBuf};

fn laser_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/laser");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipped: ../shared/data not present");
        None
    }
}

fn parse(text: &str) -> Result<objloc_scanmatch::CarmenLog, String> {
    parse_carmen(
        text.as_bytes(),
        Path::new("t.log"),
        &CarmenOptions::default(),
    )
    .map_err(|e| e.to_string())
}

#[test]
fn real_logs_have_the_documented_counts() {
    let Some(dir) = laser_dir() else { return };
    for (name, scans, beams, step_deg) in [
        ("intel-corrected.log.gz", 910, 180, 1.0f64),
        ("freiburg-079-corrected.log.gz", 4791, 360, 0.5),
    ] {
        let log = read_carmen(&dir.join(name), &CarmenOptions::default()).unwrap();
        assert_eq!(log.scans.len(), scans, "{name}");
        assert!(log.scans.iter().all(|s| s.ranges.len() == beams), "{name}");
        assert!(
            log.scans.iter().all(|s| s.odometry.is_some()),
            "{name}: every FLASER follows an ODOM"
        );
        let r = log.scans[0].to_range_scan(0.05, 30.0);
        assert!((r.angles[0] + 90f64.to_radians()).abs() < 1e-12);
        assert!((r.angles[1] - r.angles[0] - step_deg.to_radians()).abs() < 1e-12);
        // The "no return" codes (81.83, 81.91) are above the max range the reader settles on.
        let no_return = log
            .scans
            .iter()
            .flat_map(|s| &s.ranges)
            .filter(|r| **r >= log.max_range_m)
            .count();
        assert!(no_return > 1000, "{name}: {no_return}");
    }
}

#[test]
fn first_intel_scan_matches_the_file() {
    let Some(dir) = laser_dir() else { return };
    let log = read_carmen(
        &dir.join("intel-corrected.log.gz"),
        &CarmenOptions::default(),
    )
    .unwrap();
    let s = &log.scans[0];
    // FLASER 180 1.09 1.08 … 1.23 0.600266 -0.0320327 -0.354665 …, after line 5's ODOM.
    assert_eq!(
        (s.ranges[0], s.ranges[1], s.ranges[179]),
        (1.09, 1.08, 1.23)
    );
    assert!(
        (s.laser_pose.x - 0.600266).abs() < 1e-12 && (s.laser_pose.theta + 0.354665).abs() < 1e-12
    );
    assert!(s.line > 5 && log.odometry_records == 14541);
}

#[test]
fn pairs_with_the_last_odom_before_the_line() {
    let text = "ODOM 1 2 0.1 0 0 0 5.0 h 5.0\nFLASER 2 1.0 2.0 0 0 0 9 9 9 6.0 h 6.0\nODOM 3 4 0.2 0 0 0 4.0 h 4.0\n\
                FLASER 3 1 2 3 0 0 0 0 0 0 7 h 7\nFLASER 1 1.5 0 0 0 0 0 0 8 h 8\n";
    let log = parse(text).unwrap();
    assert_eq!(log.scans.len(), 3);
    assert_eq!(log.scans[0].odometry.unwrap().x, 1.0);
    // The ODOM with the older timestamp still pairs with the FLASER after it in the file.
    assert_eq!(log.scans[1].odometry.unwrap().x, 3.0);
    assert_eq!(log.scans[2].odometry.unwrap().x, 3.0);
    assert_eq!(log.scans[0].flaser_odom.x, 9.0);
    assert!(
        (beam_angle(2, 3) - 90f64.to_radians()).abs() < 1e-12,
        "odd n spans −90°…+90° inclusive"
    );
    assert!((beam_angle(1, 2)).abs() < 1e-12, "even n: step 180°/n");
    assert_eq!(log.max_range_m, CarmenOptions::DEFAULT_MAX_RANGE_M);
}

#[test]
fn malformed_lines_give_clear_errors_with_line_numbers() {
    let e = parse("ODOM 0 0 0\nFLASER 3 1.0 x 2.0 0 0 0 0 0 0 1 h 1\n").unwrap_err();
    assert!(
        e.starts_with("t.log:2:") && e.contains("`x` is not a finite number"),
        "{e}"
    );
    let e = parse("FLASER 3 1.0 2.0\n").unwrap_err();
    assert!(
        e.contains("t.log:1:") && e.contains("claims 3 beams but has only 2"),
        "{e}"
    );
    let e = parse("FLASER 1000000000 1.0\n").unwrap_err();
    assert!(
        e.contains("claims 1000000000 beams, more than the 100000 accepted"),
        "{e}"
    );
    let e = parse("FLASER 99999 1.0 2.0\n").unwrap_err();
    assert!(e.contains("claims 99999 beams but has only 2"), "{e}");
    let e = parse("FLASER -3 1.0\n").unwrap_err();
    assert!(e.contains("`-3` is not a non-negative integer"), "{e}");
    let e = parse("FLASER\n").unwrap_err();
    assert!(e.contains("missing the beam count"), "{e}");
    let e = parse("\n\nODOM 1 nan 0 0 0 0 1 h 1\n").unwrap_err();
    assert!(e.starts_with("t.log:3:") && e.contains("ODOM"), "{e}");
    let e = parse("ODOM 1 2\n").unwrap_err();
    assert!(e.contains("line ends after 2 of 3 numbers"), "{e}");
    let e = parse("FLASER 2 1.0 -2.0 0 0 0 0 0 0 1 h 1\n").unwrap_err();
    assert!(e.contains("range 2 is -2"), "{e}");
}

#[test]
fn limits_and_params_are_honoured() {
    let small = CarmenOptions {
        max_bytes: 10,
        ..CarmenOptions::default()
    };
    let e = parse_carmen(
        "ODOM 0 0 0 0 0 0 1 h 1\n".as_bytes(),
        Path::new("t.log"),
        &small,
    )
    .unwrap_err();
    assert!(e.to_string().contains("more than the 10 bytes"), "{e}");
    let log = parse("PARAM robot_front_laser_max 49.5 h 0\nFLASER 2 1.0 49.5 0 0 0 0 0 0 1 h 1\n")
        .unwrap();
    assert_eq!(log.max_range_m, 49.5);
    assert_eq!(
        log.scans[0].to_range_scan(0.05, log.max_range_m).valid,
        vec![true, false]
    );
}

#[test]
fn gzip_and_plain_files_read_alike() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let text = "ODOM 1 2 0 0 0 0 1 h 1\nFLASER 2 1.0 2.0 0.5 0 0 0 0 0 1 h 1\n";
    let plain = dir.path().join("a.log");
    std::fs::write(&plain, text).unwrap();
    let gz = dir.path().join("a.log.gz");
    let mut enc = flate2::write::GzEncoder::new(
        std::fs::File::create(&gz).unwrap(),
        flate2::Compression::default(),
    );
    enc.write_all(text.as_bytes()).unwrap();
    enc.finish().unwrap();
    let (a, b) = (
        read_carmen(&plain, &CarmenOptions::default()).unwrap(),
        read_carmen(&gz, &CarmenOptions::default()).unwrap(),
    );
    assert_eq!(a, b);
    assert_eq!(a.scans[0].laser_pose.x, 0.5);
    let missing = read_carmen(&dir.path().join("none.log"), &CarmenOptions::default())
        .unwrap_err()
        .to_string();
    assert!(missing.contains("none.log: cannot read"), "{missing}");
}
