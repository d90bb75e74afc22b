//! `objloc recognize-eval --models DIR --views-csv CSV`: recognition measured on views a user
//! recorded, listed in a CSV with their class (and view angle when known), reported with the
//! same `overall` block as the rendered evaluation, plus calibration.

#[allow(dead_code)] // Only objloc_ok() is used here.
mod common;

use objloc_recognition::{ObjectSource, SensorConfig, ViewPose, ViewSampler};
use std::path::Path;
use std::process::Command;

/// Writes `points` as an ASCII PLY cloud.
fn write_ply(path: &Path, points: &[[f64; 3]]) {
    let mut s = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
        points.len()
    );
    for p in points {
        s.push_str(&format!("{:.5} {:.5} {:.5}\n", p[0], p[1], p[2]));
    }
    std::fs::write(path, s).unwrap();
}

const CLASSES: [&str; 3] = ["sofa", "chair_a", "trash_square"];
/// Angles between the library's 10° ring.
const ANGLES_DEG: [f64; 4] = [25.0, 113.0, 207.0, 301.0];

/// Renders views of the built-in classes as a depth camera would record them (the sampler's
/// noise, a seed the library never used), writes them as PLY clouds in the optical frame and
/// lists them in `views.csv` — one row without a view angle, one cloud of three points that
/// PVHK must reject, and a column the reader must ignore.
fn write_views(dir: &Path) -> usize {
    let sensor = SensorConfig::default();
    let mut csv = String::from("file,notes,class,view_angle_deg\n");
    let mut n = 0;
    for class in CLASSES {
        let src = ObjectSource::builtin(class).unwrap();
        let mut sampler = ViewSampler::new(src.mesh.clone(), &sensor).unwrap();
        for (i, a) in ANGLES_DEG.iter().enumerate() {
            let pose = ViewPose {
                view_angle: a.to_radians(),
                range_m: 2.3,
                height_m: 0.8,
            };
            let view = sampler.render(pose, 9000 + i as u64).unwrap();
            let points: Vec<[f64; 3]> = view.cloud.points.iter().flatten().copied().collect();
            let name = format!("{class}_{i}.ply");
            write_ply(&dir.join("views").join(&name), &points);
            let angle = if i == 3 { String::new() } else { a.to_string() };
            csv.push_str(&format!(
                "views/{name},\"kitchen, run 2\",{class},{angle}\n"
            ));
            n += 1;
        }
    }
    write_ply(
        &dir.join("views/speck.ply"),
        &[[0.0, 0.0, 2.0], [0.01, 0.0, 2.0], [0.0, 0.01, 2.0]],
    );
    csv.push_str("views/speck.ply,,sofa,10\n");
    std::fs::write(dir.join("views.csv"), csv).unwrap();
    n
}

#[test]
fn recorded_views_listed_in_a_csv_are_evaluated_like_rendered_ones() {
    let dir = tempfile::tempdir().unwrap();
    let p = |s: &str| dir.path().join(s).display().to_string();
    std::fs::create_dir(dir.path().join("views")).unwrap();
    let described = write_views(dir.path());
    common::objloc_ok(&[
        "model",
        "build",
        "--builtin",
        &CLASSES.join(","),
        "--step",
        "10",
        "--out",
        &p("models"),
        "--quiet",
    ]);
    let out = common::objloc_ok(&[
        "recognize-eval",
        "--models",
        &p("models"),
        "--views-csv",
        &p("views.csv"),
        "--json",
        "--out",
        &p("eval"),
        "--quiet",
    ]);
    let r: serde_json::Value = serde_json::from_slice(&out).unwrap();
    let overall = &r["overall"];
    assert_eq!(overall["views"], described, "{overall}");
    assert_eq!(overall["rejected"], 1, "the three-point cloud");
    assert!(
        r["rejection_examples"][0]
            .as_str()
            .unwrap()
            .starts_with("line 14:"),
        "{}",
        r["rejection_examples"]
    );
    assert!(r["config"].is_null(), "no rendering protocol");
    let accuracy = overall["class_accuracy"].as_f64().unwrap();
    assert!(accuracy >= 0.75, "class accuracy {accuracy}");
    // View errors only where the CSV gave an angle: 3 of 4 views per class.
    assert!(overall["median_view_error_mod_symmetry_deg"].is_f64());
    let ece = overall["expected_calibration_error"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&ece), "{ece}");
    let bins = r["reliability"].as_array().unwrap();
    assert_eq!(bins.len(), 10);
    let in_bins: u64 = bins.iter().map(|b| b["views"].as_u64().unwrap()).sum();
    assert_eq!(in_bins as usize, described);
    let confusion: u64 = r["confusion"]["counts"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|row| row.as_array().unwrap().iter().map(|c| c.as_u64().unwrap()))
        .sum();
    assert_eq!(confusion as usize, described);
    let classes: Vec<&str> = r["per_class"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["class"].as_str().unwrap())
        .collect();
    assert_eq!(classes, CLASSES, "per class, in the CSV's order");
    for png in ["confusion_matrix.png", "reliability_diagram.png"] {
        let bytes = std::fs::read(dir.path().join("eval").join(png)).unwrap();
        assert!(
            bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 2000,
            "{png}"
        );
    }
    let saved: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("eval/recognition.json")).unwrap())
            .unwrap();
    assert_eq!(saved["overall"], r["overall"]);

    // A class the library lacks names its line; no --models is a command-line error.
    let mut csv = std::fs::read_to_string(dir.path().join("views.csv")).unwrap();
    csv.push_str("views/sofa_0.ply,,bed,0\n");
    std::fs::write(dir.path().join("bad.csv"), csv).unwrap();
    let bad = Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args(["recognize-eval", "--models", &p("models"), "--views-csv"])
        .arg(p("bad.csv"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(3));
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert!(
        msg.contains("bad.csv:15") && msg.contains("class `bed` is not in the model library"),
        "{msg}"
    );
    let no_models = Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args(["recognize-eval", "--views-csv", &p("views.csv")])
        .output()
        .unwrap();
    assert_eq!(no_models.status.code(), Some(2));
}
