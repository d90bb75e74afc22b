//! objloc's TUM trajectories and errors against the `evo` tool (PyPI `evo`), the ecosystem's
//! trajectory evaluator: `evo_ape` must read the files objloc writes and find the same
//! position and heading RMSE as `objloc eval`. Without `evo_ape` on PATH the test says so and
//! passes, unless `OBJLOC_REQUIRE_EVO=1` (set by `.ci/run`, which installs it from
//! `.ci/reference-requirements.txt`).

mod common;

use common::{objloc_ok, simulate_and_localize};
use std::process::Command;

/// The `rmse` line of `evo_ape tum GT EST -r RELATION`, or None when evo is not installed.
fn evo_rmse(gt: &str, est: &str, relation: &str) -> Option<f64> {
    let out = Command::new("evo_ape")
        .args(["tum", gt, est, "-r", relation, "--no_warnings"])
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "evo_ape failed: {text} {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("rmse"))
        .unwrap_or_else(|| panic!("no rmse line in evo_ape's output: {text}"));
    Some(line.split_whitespace().nth(1).unwrap().parse().unwrap())
}

#[test]
fn evo_reads_our_trajectories_and_agrees_on_the_errors() {
    let dir = tempfile::tempdir().unwrap();
    let p = |s: &str| dir.path().join(s).display().to_string();
    simulate_and_localize(dir.path(), "3", &[]);
    let gt = p("ds/groundtruth.tum");
    let Some(evo_position) = evo_rmse(&gt, &p("est.tum"), "trans_part") else {
        assert!(
            std::env::var("OBJLOC_REQUIRE_EVO").as_deref() != Ok("1"),
            "OBJLOC_REQUIRE_EVO=1 but evo_ape is not on PATH"
        );
        eprintln!("skipped: evo_ape not found (pip install evo)");
        return;
    };
    let evo_heading = evo_rmse(&gt, &p("est.tum"), "angle_deg").unwrap();
    let ours: serde_json::Value = serde_json::from_slice(&objloc_ok(&[
        "eval",
        "--gt",
        &gt,
        "--est",
        &p("est.tum"),
        "--json",
    ]))
    .unwrap();
    let position = ours["rmse_position_m"].as_f64().unwrap();
    let heading = ours["rmse_heading_deg"].as_f64().unwrap();
    // evo prints six decimals.
    assert!(
        (evo_position - position).abs() < 2e-6,
        "evo {evo_position} m, objloc {position} m"
    );
    assert!(
        (evo_heading - heading).abs() < 2e-6,
        "evo {evo_heading}°, objloc {heading}°"
    );
    println!("evo and objloc agree: RMSE {position:.6} m, {heading:.6}°");
}
