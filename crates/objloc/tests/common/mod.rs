//! What the CLI tests share: running the objloc binary and simulating a localized run.

use std::path::Path;
use std::process::Command;

/// Runs `objloc ARGS`, asserts it succeeded, and returns its standard output.
pub fn objloc_ok(args: &[&str]) -> Vec<u8> {
    let out = Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args(args)
        .output()
        .expect("the objloc binary runs");
    assert!(
        out.status.success(),
        "objloc {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// [`objloc_ok`] run in the directory `dir`.
#[allow(dead_code)] // Not every test binary that shares this module runs a command in a directory.
pub fn objloc_ok_in(dir: &Path, args: &[&str]) -> Vec<u8> {
    let out = Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the objloc binary runs");
    assert!(
        out.status.success(),
        "objloc {args:?} in {}: {}",
        dir.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// Simulates the default world with `seed` into `dir/ds` and localizes it with 500 particles
/// into `dir/est.tum`, passing `extra` to `localize`.
pub fn simulate_and_localize(dir: &Path, seed: &str, extra: &[&str]) {
    let p = |s: &str| dir.join(s).display().to_string();
    objloc_ok(&["simulate", "--seed", seed, "--out", &p("ds"), "--quiet"]);
    let (ds, est) = (p("ds"), p("est.tum"));
    let mut args = vec![
        "localize",
        "--dataset",
        &ds,
        "--particles",
        "500",
        "--out",
        &est,
    ];
    args.extend_from_slice(extra);
    objloc_ok(&args);
}
