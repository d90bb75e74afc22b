//! The command line tells the truth: a closed pipe is a quiet success, `recognize` prints a
//! summary a person reads, `--observe` is refused where it cannot take effect, a malformed JSON
//! file is named down to its field, and `--particles 0` is a command-line error.

#[allow(dead_code)] // Only objloc_ok() is used here.
mod common;

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn objloc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args(args)
        .output()
        .expect("the objloc binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The shipped tiny dataset (the default world simulated with seed 1).
fn tiny_dataset() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny-dataset")
}

/// Runs `objloc ARGS` with standard output a pipe whose reader goes away after `read` bytes
/// (0: before the command prints anything), and returns its exit status and standard error.
fn with_closed_pipe(args: &[&str], read: usize) -> (std::process::ExitStatus, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the objloc binary runs");
    let mut stdout = child.stdout.take().unwrap();
    if read > 0 {
        let mut buf = vec![0u8; read];
        stdout.read_exact(&mut buf).unwrap();
    }
    drop(stdout);
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    (child.wait().unwrap(), err)
}

#[test]
fn a_closed_pipe_ends_quietly() {
    // `objloc demo | head -0`: demo computes before it prints, so the pipe is surely closed
    // when it writes its first line.
    for args in [
        &["demo", "--particles", "300", "--quiet"][..],
        &["demo", "--particles", "300", "--json", "--quiet"][..],
    ] {
        let (status, err) = with_closed_pipe(args, 0);
        assert!(!err.contains("panicked"), "objloc {args:?}: {err}");
        assert!(status.success(), "objloc {args:?}: {status:?}: {err}");
        assert!(err.is_empty(), "objloc {args:?} said: {err}");
    }
    // `objloc config show | head -c 16`.
    let (status, err) = with_closed_pipe(&["config", "show"], 16);
    assert!(status.success() && err.is_empty(), "{status:?}: {err}");
}

#[test]
fn a_full_disk_on_stdout_is_one_line_and_exit_1() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        return; // not Linux
    };
    let out = Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args(["config", "show"])
        .stdout(full)
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.starts_with("objloc: error: writing standard output:") && err.lines().count() == 1,
        "{err}"
    );
}

#[test]
fn recognize_prints_a_readable_summary() {
    let dir = tempfile::tempdir().unwrap();
    let p = |s: &str| dir.path().join(s).display().to_string();
    let world = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sim/worlds/default.toml");
    common::objloc_ok(&[
        "model",
        "build",
        "--builtin",
        "chair_a,sofa,table",
        "--step",
        "30",
        "--out",
        &p("models"),
        "--quiet",
    ]);
    // Three metres in front of the default world's chair_a #2 at (2.0, 6.5), looking at it.
    common::objloc_ok(&[
        "render",
        "--world",
        &world.display().to_string(),
        "--pose",
        "2.0,3.5,1.5708",
        "--out",
        &p("depth.png"),
        "--labels",
        &p("labels.png"),
        "--quiet",
    ]);
    let args = [
        "recognize",
        "--models",
        &p("models"),
        "--view",
        &p("depth.png"),
        "--labels",
        &p("labels.png"),
        "--label",
        "2",
    ];
    let text = String::from_utf8(common::objloc_ok(&args)).unwrap();
    assert!(!text.contains("RecognitionResult"), "a debug dump:\n{text}");
    assert!(!text.contains('{'), "not a summary:\n{text}");
    let mut lines = text.lines();
    let best = lines.next().unwrap();
    assert!(
        best.starts_with("best class: ") && best.contains("(p = ") && best.contains("view angle"),
        "{text}"
    );
    assert!(lines.next().unwrap().starts_with("class"), "{text}");
    let rows: Vec<(&str, f64)> = lines
        .map(|l| {
            let mut f = l.split_whitespace();
            (f.next().unwrap(), f.next().unwrap().parse().unwrap())
        })
        .collect();
    let classes: Vec<&str> = rows.iter().map(|r| r.0).collect();
    assert_eq!(classes.len(), 3, "{text}");
    for c in ["chair_a", "sofa", "table"] {
        assert!(classes.contains(&c), "{c} missing:\n{text}");
    }
    assert!(
        rows.windows(2).all(|w| w[0].1 >= w[1].1),
        "posterior not sorted:\n{text}"
    );
    assert!(
        best.contains(&format!("best class: {} ", rows[0].0)),
        "{text}"
    );
    let sum: f64 = rows.iter().map(|r| r.1).sum();
    assert!((sum - 1.0).abs() < 0.01, "posterior sums to {sum}:\n{text}");
    assert!(
        text.matches('°').count() >= 3,
        "no view angles in degrees:\n{text}"
    );

    // --json stays what it was: the full result.
    let mut json_args = args.to_vec();
    json_args.push("--json");
    let v: serde_json::Value = serde_json::from_slice(&common::objloc_ok(&json_args)).unwrap();
    assert!(
        v["best_class"].is_string() && v["class_posterior"].is_array(),
        "{v}"
    );
}

#[test]
fn observe_with_frames_is_refused_not_ignored() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("ds");
    for observe in ["segmentation", "labels"] {
        let out = objloc(&[
            "simulate",
            "--depth-camera",
            "--frames",
            "--observe",
            observe,
            "--out",
            &out_dir.display().to_string(),
        ]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "--observe {observe}: {err}");
        assert!(
            err.contains("--observe") && err.contains("--frames"),
            "--observe {observe}: {err}"
        );
        assert!(
            !out_dir.exists(),
            "a refused run wrote {}",
            out_dir.display()
        );
    }
    let help = String::from_utf8(common::objloc_ok(&["simulate", "--help"])).unwrap();
    assert!(help.contains("Not with `--frames`"), "{help}");
}

/// Copies the tiny dataset into `dir` and replaces `file` in it by `content`.
fn dataset_with(dir: &Path, file: &str, content: &str) -> PathBuf {
    let ds = dir.join("ds");
    std::fs::create_dir_all(&ds).unwrap();
    for e in std::fs::read_dir(tiny_dataset()).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), ds.join(e.file_name())).unwrap();
    }
    std::fs::write(ds.join(file), content).unwrap();
    ds
}

/// Asserts that `objloc ARGS` exits 3 with one line that contains `expected`.
fn assert_format_error(args: &[&str], expected: &str) {
    let out = objloc(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(3), "objloc {args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(expected), "expected `{expected}` in: {err}");
    assert!(
        !err.contains(" line "),
        "a line number instead of a field: {err}"
    );
}

#[test]
fn json_errors_name_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let est = d.join("est.tum").display().to_string();

    // --map: objects[1].theta is a string.
    let map = d.join("map.json");
    std::fs::write(
        &map,
        r#"{"version": 1, "bounds": {"min": [0.0, 0.0], "max": [4.0, 3.0]},
  "objects": [
    {"id": 1, "class": "chair_a", "x": 3.0, "y": 2.0, "theta": 0.5, "radius": 0.3},
    {"id": 2, "class": "table", "x": 1.0, "y": 2.5, "theta": "x", "radius": 0.4}
  ]}"#,
    )
    .unwrap();
    let ds = tiny_dataset().display().to_string();
    let map_s = map.display().to_string();
    assert_format_error(
        &["localize", "--dataset", &ds, "--map", &map_s, "--out", &est],
        "map.json: field `objects[1].theta`: invalid type: string \"x\", expected f64",
    );

    // dataset.json: sensor.fov_deg is a string.
    let ds = dataset_with(
        &d.join("a"),
        "dataset.json",
        r#"{"version": 1, "name": "tiny", "source": "test",
  "sensor": {"fov_deg": "wide", "min_range": 0.2, "max_range": 4.0, "sigma_position": 0.1}}"#,
    );
    assert_format_error(
        &[
            "localize",
            "--dataset",
            &ds.display().to_string(),
            "--out",
            &est,
        ],
        "dataset.json: field `sensor.fov_deg`: invalid type: string \"wide\", expected f64",
    );

    // observations.json: frames[1].objects[0].position has one coordinate.
    let ds = dataset_with(
        &d.join("b"),
        "observations.json",
        r#"{"version": 1, "frames": [
  {"stamp": 0.0, "objects": []},
  {"stamp": 1.0, "objects": [{"position": [2.0]}]}]}"#,
    );
    assert_format_error(
        &[
            "localize",
            "--dataset",
            &ds.display().to_string(),
            "--out",
            &est,
        ],
        "observations.json: field `frames[1].objects[0].position`",
    );

    // library.json (objloc model build): models[0].class is a number.
    let lib = d.join("library.json");
    std::fs::write(&lib, r#"{"version": 1, "models": [{"class": 5}]}"#).unwrap();
    assert_format_error(
        &[
            "recognize",
            "--models",
            &lib.display().to_string(),
            "--view",
            &d.join("none.ply").display().to_string(),
        ],
        "library.json: field `models[0].class`: invalid type: integer `5`, expected a string",
    );

    // A syntax error still says where: line and column.
    std::fs::write(&map, "{\n  \"version\": 1,\n  \"bounds\": }").unwrap();
    let out = objloc(&[
        "localize",
        "--dataset",
        &tiny_dataset().display().to_string(),
        "--map",
        &map_s,
        "--out",
        &est,
    ]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("map.json:3:"), "{err}");
}

#[test]
fn zero_particles_is_a_command_line_error() {
    for args in [
        &["experiment", "kidnap", "--quick", "--particles", "0"][..],
        &["experiment", "glsor3d", "--quick", "--particles", "0"][..],
        &["experiment", "fused", "--quick", "--particles", "0"][..],
        &[
            "localize",
            "--dataset",
            "x",
            "--out",
            "y",
            "--particles",
            "0",
        ][..],
    ] {
        let out = objloc(args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "objloc {args:?}: {err}");
        assert!(err.contains("--particles"), "objloc {args:?}: {err}");
    }
}
