//! The Table 4 trials file and a short run of the protocol on the real Intel log (skipped when
//! `../shared/data` is absent).

use objloc_scanmatch::benchmark::{Method, Table4Config, generate_trials, run_trials, scans_of};
use objloc_scanmatch::trials::load_trials;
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

#[test]
fn trials_file_is_consistent_with_the_logs() {
    let Some(dir) = laser_dir() else { return };
    let trials = load_trials(&dir.join("table4-trials-k1.csv")).unwrap();
    assert_eq!(trials.len(), 400);
    assert_eq!(trials.iter().filter(|t| t.log == "intel").count(), 200);
    let log = read_carmen(
        &dir.join("intel-corrected.log.gz"),
        &CarmenOptions::default(),
    )
    .unwrap();
    let (_, poses) = scans_of(&log);
    for t in trials.iter().filter(|t| t.log == "intel") {
        assert_eq!(t.j, t.i + 1);
        // ref = inverse(corrected_i) ∘ corrected_j from the log itself, init = ref ∘ pert.
        let reference = poses[t.i].between(&poses[t.j]);
        assert!(
            reference.distance(&t.reference) < 1e-6 && reference.heading_error(&t.reference) < 1e-6,
            "trial {}",
            t.trial
        );
        let init = t.reference * t.perturbation;
        assert!(init.distance(&t.initial) < 1e-6 && init.heading_error(&t.initial) < 1e-6);
        assert!(
            t.perturbation.x.abs() <= 0.4
                && t.perturbation.theta.abs() <= 45f64.to_radians() + 1e-9
        );
    }
}

#[test]
fn correlative_search_nears_the_ceiling_on_real_pairs() {
    let Some(dir) = laser_dir() else { return };
    let log = read_carmen(
        &dir.join("intel-corrected.log.gz"),
        &CarmenOptions::default(),
    )
    .unwrap();
    let (scans, poses) = scans_of(&log);
    let config = Table4Config {
        trials: 30,
        seed: 11,
        ..Table4Config::default()
    };
    let trials = generate_trials("intel", &poses, &config);
    assert_eq!(trials.len(), 30);
    let rows = run_trials(
        "intel",
        &scans,
        &trials,
        &[Method::IcpAtReference, Method::CorrelativeIcp],
        11,
        &objloc_core::progress::Silent,
    );
    let (ceiling, correlative) = (&rows[0], &rows[1]);
    assert_eq!(
        (ceiling.trials, correlative.method.as_str()),
        (30, "correlative+icp")
    );
    assert!(ceiling.success_rate >= 0.85, "{ceiling:?}");
    assert!(
        correlative.success_rate >= ceiling.success_rate - 0.1,
        "{correlative:?}"
    );
    assert!(
        correlative.median_translation_m < 0.05 && correlative.median_rotation_deg < 1.0,
        "{correlative:?}"
    );
}
