//! Hostile input through the CLI: every command that reads a file answers a malformed,
//! truncated, wrong-type or oversized one with exit code 3 and one line naming the file, fast
//! and without a panic. The files are the fuzz seed corpus's `invalid_*` entries.

#[allow(dead_code)] // Only parse() and parts_of() are used here.
#[path = "../../../fuzz/parsers.rs"]
mod parsers;

use std::path::{Path, PathBuf};
use std::process::Command;

fn corpus(target: &str, name: &str) -> Vec<u8> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/corpus")
        .join(target)
        .join(name);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Lays out a corpus entry's files in a fresh directory `dir/<target>` and returns it.
fn lay_out(dir: &Path, target: &str, name: &str) -> PathBuf {
    let d = dir.join(format!("{target}-{name}"));
    std::fs::create_dir_all(&d).unwrap();
    // The parse result does not matter here: only the files it writes.
    let _ = parsers::parse(target, &corpus(target, name), &d);
    d
}

fn assert_exit_3_one_line(args: &[&str], names: &str) {
    let out = Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(names), "`{names}` missing from: {err}");
}

#[test]
fn every_reader_behind_the_cli_refuses_hostile_files_with_exit_3() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let out = s(&dir.join("out"));

    for bad in ["invalid_toml", "invalid_step", "invalid_one_waypoint"] {
        let w = lay_out(dir, "world", bad).join("world.toml");
        assert_exit_3_one_line(
            &["simulate", "--world", &s(&w), "--out", &out],
            "world.toml",
        );
    }
    let good = lay_out(dir, "dataset", "valid");
    for bad in [
        "invalid_version",
        "invalid_odometry",
        "invalid_missing_files",
    ] {
        let ds = lay_out(dir, "dataset", bad);
        let tum = s(&dir.join("e.tum"));
        assert_exit_3_one_line(&["localize", "--dataset", &s(&ds), "--out", &tum], "");
    }
    for bad in [
        "invalid_nested.json",
        "invalid_type.json",
        "invalid_bounds.json",
    ] {
        let m = lay_out(dir, "object_map", bad).join("map.json");
        let tum = s(&dir.join("e.tum"));
        let args = [
            "localize",
            "--dataset",
            &s(&good),
            "--map",
            &s(&m),
            "--out",
            &tum,
        ];
        assert_exit_3_one_line(&args, "map.json");
    }
    // 100 MB of nothing (a sparse file): refused by its size before it is read.
    let huge = dir.join("huge.json");
    std::fs::File::create(&huge)
        .unwrap()
        .set_len(100 << 20)
        .unwrap();
    let tum = s(&dir.join("e.tum"));
    let args = [
        "localize",
        "--dataset",
        &s(&good),
        "--map",
        &s(&huge),
        "--out",
        &tum,
    ];
    assert_exit_3_one_line(&args, "huge.json");
    for bad in ["invalid_beams.clf", "invalid_number.clf"] {
        let log = lay_out(dir, "carmen", bad).join("log.clf");
        assert_exit_3_one_line(&["scanmatch-bench", "--log", &s(&log)], "log.clf");
    }
    for bad in [
        "invalid_truncated.json",
        "invalid_version.json",
        "invalid_empty.json",
    ] {
        let lib = lay_out(dir, "object_model", bad).join("library.json");
        let view = s(&dir.join("view.png"));
        let args = ["recognize", "--models", &s(&lib), "--view", &view];
        assert_exit_3_one_line(&args, "library.json");
    }
}
