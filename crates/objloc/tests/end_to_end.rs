//! The `objloc` binary as a user runs it: simulate, localize, evaluate.

use std::path::Path;
use std::process::{Command, Output};

fn objloc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args(args)
        .output()
        .expect("the objloc binary runs")
}

fn objloc_with_threads(threads: &str, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_objloc"))
        .env("RAYON_NUM_THREADS", threads)
        .args(args)
        .output()
        .expect("the objloc binary runs")
}

/// Three objects in a scalene triangle (sides 2.2, 2.9, 3.7 m), seen together from the path.
const THREE_OBJECTS: &str = r#"
version = 1
name = "three-objects"
[map]
version = 1
bounds = { min = [0.0, 0.0], max = [8.0, 6.0] }
objects = [
  { id = 1, class = "chair_a", x = 5.0, y = 2.0 },
  { id = 2, class = "sofa", x = 6.0, y = 4.0 },
  { id = 3, class = "trash_square", x = 7.2, y = 1.6 },
]
[path]
waypoints = [[1.0, 3.0], [3.5, 2.6], [3.0, 3.8], [2.0, 3.0], [4.2, 2.8]]
step_length = 0.25
max_turn_deg = 20.0
"#;

fn final_error(gt: &Path, est: &Path) -> (f64, f64) {
    let out = objloc(&[
        "eval",
        "--gt",
        gt.to_str().unwrap(),
        "--est",
        est.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    (
        v["final_position_error_m"].as_f64().unwrap(),
        v["final_heading_error_deg"].as_f64().unwrap(),
    )
}

#[test]
fn converges_on_an_asymmetric_three_object_map_from_a_uniform_start() {
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path().join("world.toml");
    std::fs::write(&world, THREE_OBJECTS).unwrap();
    for seed in ["1", "2", "3"] {
        let ds = dir.path().join(format!("ds{seed}"));
        let est = dir.path().join(format!("est{seed}.tum"));
        let out = objloc(&[
            "simulate",
            "--world",
            world.to_str().unwrap(),
            "--seed",
            seed,
            "--out",
            ds.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let out = objloc(&[
            "localize",
            "--dataset",
            ds.to_str().unwrap(),
            "--update",
            "position",
            "--seed",
            seed,
            "--out",
            est.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let (pos, head) = final_error(&ds.join("groundtruth.tum"), &est);
        assert!(
            pos < 0.3 && head < 10.0,
            "seed {seed}: final error {pos:.3} m, {head:.2}°"
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_bytes_on_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let ds = dir.path().join("ds");
    assert!(
        objloc(&[
            "simulate",
            "--seed",
            "5",
            "--out",
            ds.to_str().unwrap(),
            "--quiet"
        ])
        .status
        .success()
    );
    let run = |threads: &str, seed: &str, name: &str| {
        let est = dir.path().join(name);
        let out = objloc_with_threads(
            threads,
            &[
                "localize",
                "--dataset",
                ds.to_str().unwrap(),
                "--particles",
                "9000",
                "--seed",
                seed,
                "--out",
                est.to_str().unwrap(),
            ],
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read(est).unwrap()
    };
    let a = run("1", "5", "a.tum");
    assert_eq!(a, run("2", "5", "b.tum"));
    assert_eq!(a, run("3", "5", "c.tum"));
    assert_ne!(a, run("2", "6", "d.tum"));
}

#[test]
fn demo_prints_the_promised_json() {
    let out = objloc(&["demo", "--json", "--particles", "1000"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let steps = v["steps"].as_u64().unwrap();
    assert!(steps > 10);
    assert_eq!(v["per_step"].as_array().unwrap().len() as u64, steps);
    assert!(v["final_position_error_m"].as_f64().unwrap() >= 0.0);
    assert!(v["final_heading_error_deg"].as_f64().unwrap() <= 180.0);
}

/// Runs a command that must fail on bad input: exit code 3, one line naming the file.
fn assert_input_error(args: &[&str], must_contain: &[&str]) {
    let out = objloc(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "args {args:?}: stderr {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line expected: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    for s in must_contain {
        assert!(err.contains(s), "`{s}` missing from: {err}");
    }
}

#[test]
fn malformed_inputs_give_one_clear_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let ds = p("ds");
    assert!(
        objloc(&["simulate", "--seed", "1", "--out", &ds, "--quiet"])
            .status
            .success()
    );

    std::fs::write(
        p("w.toml"),
        THREE_OBJECTS.replace("step_length = 0.25", "step_length = -0.25"),
    )
    .unwrap();
    assert_input_error(
        &["simulate", "--world", &p("w.toml"), "--out", &p("x")],
        &["w.toml", "path.step_length", "expected > 0"],
    );
    std::fs::write(p("w2.toml"), "version = 1\nname = [\n").unwrap();
    assert_input_error(
        &["simulate", "--world", &p("w2.toml"), "--out", &p("x")],
        &["w2.toml:"],
    );

    std::fs::write(p("map.json"), r#"{"version": 1, "bounds": {"min": [0,0], "max": [1,1]}, "objects": [{"id": 1, "class": "c", "x": "east", "y": 0}]}"#).unwrap();
    assert_input_error(
        &[
            "localize",
            "--dataset",
            &ds,
            "--map",
            &p("map.json"),
            "--out",
            &p("e.tum"),
        ],
        &["map.json: field `objects[0].x`", "expected f64"],
    );
    std::fs::write(
        p("map2.json"),
        r#"{"version": 3, "bounds": {"min": [0,0], "max": [1,1]}, "objects": []}"#,
    )
    .unwrap();
    assert_input_error(
        &[
            "localize",
            "--dataset",
            &ds,
            "--map",
            &p("map2.json"),
            "--out",
            &p("e.tum"),
        ],
        &["field `version`", "expected 1"],
    );

    std::fs::write(
        Path::new(&ds).join("odometry.tum"),
        "0 1 2 0 0 0 0 1\n1 1 2 zero 0 0 0 1\n",
    )
    .unwrap();
    assert_input_error(
        &["localize", "--dataset", &ds, "--out", &p("e.tum")],
        &["odometry.tum:2:", "expected a number"],
    );
    std::fs::write(Path::new(&ds).join("odometry.tum"), "").unwrap();
    assert_input_error(
        &["localize", "--dataset", &ds, "--out", &p("e.tum")],
        &["odometry.tum", "one pose per frame"],
    );
    std::fs::write(
        Path::new(&ds).join("observations.json"),
        "{\"version\": 1, \"frames\": [{\"stamp\": 0}]}",
    )
    .unwrap();
    assert_input_error(
        &["localize", "--dataset", &ds, "--out", &p("e.tum")],
        &[
            "observations.json: field `frames[0]`",
            "missing field `objects`",
        ],
    );
    assert_input_error(
        &["localize", "--dataset", &p("nowhere"), "--out", &p("e.tum")],
        &["nowhere", "not a dataset directory"],
    );
    assert_input_error(
        &["eval", "--gt", &p("w2.toml"), "--est", &p("w2.toml")],
        &["w2.toml:1:"],
    );
}
