//! `objloc localize --models DIR` reads what `objloc model build` writes: models of the small
//! world's three classes, then global localization with the glsor3d update (Eq. 6–7) on a
//! depth-camera dataset of that world, which must end within GLSOR-3D's success bounds
//! (0.3 m, 10°). Checked by hand that the bound can fail: the same library with its classes
//! permuted (sofa → chair_a → trash_square → sofa) ends 3.35 m and 127° off, and a library of
//! other classes is refused ("no map class has an object model in the library").

#[allow(dead_code)] // Only objloc_ok() is used here.
mod common;
mod small_world;

use std::path::Path;

/// `objloc localize` of `dir/ds` with the glsor3d update and `models`, seed 1, into
/// `dir/est.tum`.
fn localize_args(dir: &Path, models: &str, particles: &str) -> Vec<String> {
    let p = |s: &str| dir.join(s).display().to_string();
    [
        "localize",
        "--dataset",
        &p("ds"),
        "--update",
        "glsor3d",
        "--models",
        models,
        "--particles",
        particles,
        "--seed",
        "1",
        "--out",
        &p("est.tum"),
        "--quiet",
    ]
    .map(String::from)
    .to_vec()
}

/// Final position (m) and heading (°) error of `localize --models models` on `dir/ds`.
fn final_error(dir: &Path, models: &str) -> (f64, f64) {
    let p = |s: &str| dir.join(s).display().to_string();
    let args = localize_args(dir, models, "1500");
    common::objloc_ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let eval = common::objloc_ok(&[
        "eval",
        "--gt",
        &p("ds/groundtruth.tum"),
        "--est",
        &p("est.tum"),
        "--json",
    ]);
    let e: serde_json::Value = serde_json::from_slice(&eval).unwrap();
    (
        e["final_position_error_m"].as_f64().unwrap(),
        e["final_heading_error_deg"].as_f64().unwrap(),
    )
}

/// The small world, written into `dir` and simulated with a depth camera (seed 3) into
/// `dir/ds`.
fn simulate_small_world(dir: &Path) {
    let p = |s: &str| dir.join(s).display().to_string();
    let world = small_world::write_world(dir).display().to_string();
    common::objloc_ok(&[
        "simulate",
        "--world",
        &world,
        "--depth-camera",
        "--seed",
        "3",
        "--out",
        &p("ds"),
        "--quiet",
    ]);
}

#[test]
fn localize_with_models_from_model_build_converges() {
    let dir = tempfile::tempdir().unwrap();
    let p = |s: &str| dir.path().join(s).display().to_string();
    simulate_small_world(dir.path());
    common::objloc_ok(&[
        "model",
        "build",
        "--builtin",
        small_world::CLASSES,
        "--step",
        "30",
        "--out",
        &p("models"),
        "--quiet",
    ]);
    let (position, heading) = final_error(dir.path(), &p("models"));
    assert!(
        position.is_finite() && heading.is_finite() && position < 0.3 && heading < 10.0,
        "final error {position:.3} m, {heading:.1}°"
    );
}

/// `objloc localize` on `dir/ds` with `models`: exit status and standard error.
fn localize_stderr(dir: &Path, models: &str) -> (bool, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args(localize_args(dir, models, "500"))
        .output()
        .expect("the objloc binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_map_class_without_a_model_is_neutral_and_said_and_no_modelled_class_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = |s: &str| dir.path().join(s).display().to_string();
    simulate_small_world(dir.path());
    for (out, classes) in [("two", "sofa,chair_a"), ("other", "table")] {
        common::objloc_ok(&[
            "model",
            "build",
            "--builtin",
            classes,
            "--step",
            "60",
            "--out",
            &p(out),
            "--quiet",
        ]);
    }
    // Two of the map's three classes: localizes, and says which class weighs by position alone.
    let (ok, err) = localize_stderr(dir.path(), &p("two"));
    assert!(ok, "{err}");
    assert!(
        err.contains("no model of map class trash_square") && err.contains("neutral"),
        "{err}"
    );
    // None of them: refused, naming the map's classes and the library's.
    let (ok, err) = localize_stderr(dir.path(), &p("other"));
    assert!(!ok);
    assert!(
        err.contains("no map class has an object model") && err.contains("table"),
        "{err}"
    );
}
