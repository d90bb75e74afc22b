//! End to end from depth PNGs: `objloc simulate --depth-camera --frames` writes a frames
//! dataset of the default world, `objloc localize --update glsor3d` segments each frame,
//! describes the views by PVHK and localizes from a uniform start; once with Eq. 4 at the
//! views' centroids, once against the footprints the models measured (`objects.footprints`).

use objloc_core::dataset::Dataset;
use objloc_core::tum::read_tum;
use objloc_recognition::{ModelBuildConfig, ObjectSource, build_library, save_library};
use std::path::Path;
use std::process::Command;

/// The small camera of the test: 160×120, hand-held at 1.2 m, tilted down 0.35 rad. The
/// localizer scales its smallest segment (150 pixels at 320 × 240) to the frames' size.
const SCALE: &str = "0.25";

fn objloc(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args(args)
        .env("RAYON_NUM_THREADS", "2")
        .output()
        .expect("objloc runs");
    assert!(
        out.status.success(),
        "objloc {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Object models of the default world's classes at the test's resolution, every 15°: the
/// band's library as one file at `path`, and the whole library (with each class's surface
/// offsets and footprint) in the folder `dir`.
fn build_models(path: &Path, dir: &Path) {
    let classes = [
        "sofa",
        "chair_a",
        "trash_square",
        "table",
        "chair_b",
        "robot",
        "trash_round",
    ];
    let sources: Vec<ObjectSource> = classes
        .iter()
        .map(|c| ObjectSource::builtin(c).unwrap())
        .collect();
    let mut cfg = ModelBuildConfig {
        step_deg: 15.0,
        band_ranges_m: vec![2.0],
        height_m: 1.2,
        held_out_views: 8,
        ..ModelBuildConfig::default()
    };
    cfg.sensor.resolution_scale = 0.25;
    let built = build_library(&sources, &cfg, &objloc_core::progress::Silent).unwrap();
    built.library.bands()[0].library.save(path).unwrap();
    save_library(&built.library, dir).unwrap();
}

/// The final position (m) and heading (°) error of `est` against the dataset's truth.
fn final_error(est: &Path, ds: &Dataset) -> (f64, f64) {
    let est = read_tum(est).unwrap();
    let gt = ds.ground_truth.as_ref().unwrap();
    assert_eq!(est.len(), gt.len());
    let (e, g) = (est.last().unwrap().pose, gt.last().unwrap().pose);
    let head = objloc_core::angle::angle_diff(e.theta, g.theta)
        .abs()
        .to_degrees();
    ((e.x - g.x).hypot(e.y - g.y), head)
}

#[test]
fn localizes_from_depth_pngs_on_the_default_world() {
    let dir = tempfile::tempdir().unwrap();
    let keep = std::path::PathBuf::from("/tmp/e2e_keep");
    let dir_path: &Path = if std::env::var("KEEP").is_ok() {
        std::fs::create_dir_all(&keep).unwrap();
        &keep
    } else {
        dir.path()
    };
    let data = dir_path.join("frames");
    let (data_s, models_s, est_s) = (
        data.to_str().unwrap().to_string(),
        dir_path.join("models.json"),
        dir_path.join("est.tum"),
    );
    objloc(&[
        "simulate",
        "--depth-camera",
        "--frames",
        "--scale",
        SCALE,
        "--camera-height",
        "1.2",
        "--camera-tilt",
        "0.35",
        "--seed",
        "3",
        "--out",
        &data_s,
        "--quiet",
    ]);
    // The dataset holds PNGs and no objects: perception is the localizer's.
    let (ds, frames) = Dataset::load_with_frames(&data).unwrap();
    let frames = frames.expect("a frames dataset");
    assert_eq!(frames.files.len(), ds.len());
    assert!(ds.frames.iter().all(|f| f.objects.is_empty()));
    assert!(data.join(&frames.files[0].depth).is_file());
    let library = dir_path.join("models");
    build_models(&models_s, &library);
    objloc(&[
        "localize",
        "--dataset",
        &data_s,
        "--update",
        "glsor3d",
        "--models",
        models_s.to_str().unwrap(),
        "--particles",
        "2000",
        "--seed",
        "1",
        "--out",
        est_s.to_str().unwrap(),
    ]);
    let (pos, head) = final_error(&est_s, &ds);
    assert!(
        pos < 0.3 && head < 10.0,
        "final error {pos:.3} m, {head:.1}°"
    );
    // Against the footprints the models measured.
    let config = dir_path.join("footprints.toml");
    std::fs::write(&config, "version = 1\n[objects]\nfootprints = true\n").unwrap();
    let est_fp = dir_path.join("est-footprints.tum");
    objloc(&[
        "localize",
        "--dataset",
        &data_s,
        "--config",
        config.to_str().unwrap(),
        "--update",
        "glsor3d",
        "--models",
        library.to_str().unwrap(),
        "--particles",
        "2000",
        "--seed",
        "1",
        "--out",
        est_fp.to_str().unwrap(),
    ]);
    let (pos, head) = final_error(&est_fp, &ds);
    assert!(
        pos < 0.3 && head < 10.0,
        "with footprints: final error {pos:.3} m, {head:.1}°"
    );
}
