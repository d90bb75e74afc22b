//! A robot recording's run is reported like a dataset's: `objloc localize --carmen` and
//! `--bag` write the step file beside their trajectory (one record per TUM line, same stamps),
//! and `objloc report --recording` draws the grid, the estimate, the truth and the timeline.

#[allow(dead_code)] // Only objloc_ok() is used here.
mod common;

use common::objloc_ok as objloc;
use objloc_eval::run_steps::{read_steps, steps_path};
use std::path::Path;

fn fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../bag/tests/data")
        .join(name)
        .display()
        .to_string()
}

/// The stamps of a TUM file, one a line.
fn tum_stamps(path: &Path) -> Vec<f64> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| l.split_whitespace().next().unwrap().parse().unwrap())
        .collect()
}

fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

#[test]
fn carmen_and_bag_runs_write_steps_and_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let p = |s: &str| dir.path().join(s).display().to_string();
    objloc(&["export-map", "--out", &p("map.yaml")]);
    objloc(&[
        "localize",
        "--carmen",
        &fixture("tiny.log"),
        "--grid",
        &p("map.yaml"),
        "--out",
        &p("carmen.tum"),
        "--gt-out",
        &p("gt.tum"),
        "--particles-ply",
        &p("carmen-particles"),
        "--snapshot-every",
        "4",
    ]);
    objloc(&[
        "localize",
        "--bag",
        &fixture("tiny.mcap"),
        "--grid",
        &p("map.yaml"),
        "--out",
        &p("bag.tum"),
        "--particles-ply",
        &p("bag-particles"),
    ]);
    // Snapshots of a recording's particles: every 4th step and the last; by default five
    // spread over the run, the first and the last among them.
    let snapshots = |d: &str| -> Vec<usize> {
        let mut s: Vec<usize> = std::fs::read_dir(dir.path().join(d))
            .unwrap()
            .map(|e| {
                let name = e.unwrap().file_name().into_string().unwrap();
                name["particles_step".len()..name.len() - 4]
                    .parse()
                    .unwrap()
            })
            .collect();
        s.sort_unstable();
        s
    };
    let carmen_steps = tum_stamps(&dir.path().join("carmen.tum")).len();
    let mut every: Vec<usize> = (0..carmen_steps).step_by(4).collect();
    if !(carmen_steps - 1).is_multiple_of(4) {
        every.push(carmen_steps - 1);
    }
    assert_eq!(snapshots("carmen-particles"), every);
    let bag_steps = tum_stamps(&dir.path().join("bag.tum")).len();
    let spread = snapshots("bag-particles");
    assert!(spread.len() >= 2 && spread.len() <= 5, "{spread:?}");
    assert_eq!((spread[0], *spread.last().unwrap()), (0, bag_steps - 1));
    for run in ["carmen.tum", "bag.tum"] {
        let tum = dir.path().join(run);
        let steps = read_steps(&steps_path(&tum)).unwrap();
        let stamps = tum_stamps(&tum);
        assert!(!steps.is_empty(), "{run}: no steps");
        assert_eq!(steps.len(), stamps.len(), "{run}: one step per pose");
        for (k, (s, t)) in steps.iter().zip(&stamps).enumerate() {
            assert_eq!(s.step, k, "{run}: steps in order");
            assert!(
                (s.stamp - t).abs() < 1e-6,
                "{run}: step {k} at {} vs {t}",
                s.stamp
            );
        }
    }

    objloc(&[
        "report",
        "--recording",
        &p("carmen.tum"),
        "--truth",
        &p("gt.tum"),
        "--grid",
        &p("map.yaml"),
        "--out",
        &p("carmen-report"),
    ]);
    let html = std::fs::read_to_string(dir.path().join("carmen-report/index.html")).unwrap();
    for heading in ["Errors", "Map and trajectories", "Timeline"] {
        assert!(html.contains(&format!("<h2>{heading}</h2>")), "{heading}");
    }
    assert!(html.contains("data-figures=\"2\""));
    let (w, h) = png_size(&dir.path().join("carmen-report/timeline.png"));
    assert!(w > 400 && h > 300, "timeline {w}×{h}");

    // Without reference poses: no error table, the timeline all the same.
    objloc(&[
        "report",
        "--recording",
        &p("bag.tum"),
        "--grid",
        &p("map.yaml"),
        "--out",
        &p("bag-report"),
    ]);
    let html = std::fs::read_to_string(dir.path().join("bag-report/index.html")).unwrap();
    assert!(!html.contains("<h2>Errors</h2>"));
    assert!(html.contains("<h2>Timeline</h2>"));
}
