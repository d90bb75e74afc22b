//! Range bands (selection, files), query resolution matching, and the evaluation's bookkeeping.

mod common;

use common::{coarse_build, small_sensor};
use objloc_mesh::DepthImage;
use objloc_mesh::png16::write_depth_png;
use objloc_pvhk::compute_descriptor;
use objloc_recognition::described_views::view_depth;
use objloc_recognition::view_sampling::ViewSampler;
use objloc_recognition::{
    BandSelection, EvalConfig, ModelBuildConfig, ObjectSource, SensorConfig, ViewPose, ViewSource,
    build_library, evaluate, load_library, save_library,
};
use objloc_render::NoiseModel;
use std::sync::Arc;

fn two_band_config() -> ModelBuildConfig {
    ModelBuildConfig {
        band_ranges_m: vec![1.8, 2.6],
        ..coarse_build()
    }
}

#[test]
fn all_bands_takes_the_smaller_rho_and_nearest_depth_the_matching_band() {
    let sources = [
        ObjectSource::builtin("chair_a").unwrap(),
        ObjectSource::builtin("sofa").unwrap(),
    ];
    let mut lib = build_library(&sources, &two_band_config(), &objloc_core::progress::Silent)
        .unwrap()
        .library;
    assert_eq!(lib.bands().len(), 2);
    let far = lib.bands()[1].view_depth_m[0];
    let near = lib.bands()[0].view_depth_m[0];
    assert!(far > near + 0.5, "band depths {near} {far}");
    let d = lib.bands()[1].library.models()[0].views[4]
        .descriptor
        .clone();
    let per_band: Vec<_> = lib
        .bands()
        .iter()
        .map(|b| b.library.likelihoods(&d).unwrap())
        .collect();
    lib.selection = BandSelection::AllBands;
    let all = lib.likelihoods(&d, None).unwrap();
    for k in 0..2 {
        for (i, r) in all.classes[k].rho.iter().enumerate() {
            let expected = per_band[0].classes[k].rho[i].min(per_band[1].classes[k].rho[i]);
            assert_eq!(*r, expected);
        }
    }
    assert_eq!(all.classes[0].rho[4], 0.0, "the stored view itself");
    lib.selection = BandSelection::NearestDepth;
    assert_eq!(lib.likelihoods(&d, Some(far * 1.05)).unwrap(), per_band[1]);
    assert_eq!(lib.likelihoods(&d, Some(near * 0.95)).unwrap(), per_band[0]);
}

#[test]
fn banded_and_plain_library_files_both_load() {
    let sources = [ObjectSource::builtin("trash_square").unwrap()];
    let lib = build_library(&sources, &two_band_config(), &objloc_core::progress::Silent)
        .unwrap()
        .library;
    let dir = tempfile::tempdir().unwrap();
    save_library(&lib, dir.path()).unwrap();
    let back = load_library(dir.path()).unwrap();
    assert_eq!(back.bands().len(), 2);
    assert_eq!(back.selection, lib.selection);
    assert_eq!(back.focal_px, Some(small_sensor().intrinsics().fx));
    for (a, b) in back.bands().iter().zip(lib.bands()) {
        assert_eq!(a.library.models(), b.library.models());
        assert_eq!(a.view_depth_m, b.view_depth_m);
    }
    let plain = dir.path().join("plain.json");
    lib.bands()[0].library.save(&plain).unwrap();
    let one = load_library(&plain).unwrap();
    assert_eq!(one.bands().len(), 1);
    assert_eq!(one.models(), lib.bands()[0].library.models());
}

#[test]
fn a_finer_depth_image_is_brought_to_the_library_resolution() {
    let chair = ObjectSource::builtin("chair_a").unwrap();
    let pose = ViewPose {
        view_angle: 0.6,
        range_m: 2.0,
        height_m: 0.8,
    };
    let render = |scale: f64| {
        let sensor = SensorConfig {
            resolution_scale: scale,
            noise: NoiseModel::noiseless(),
            ..SensorConfig::default()
        };
        ViewSampler::new(Arc::clone(&chair.mesh), &sensor)
            .unwrap()
            .render(pose, 1)
            .unwrap()
    };
    let (fine, coarse) = (render(0.5), render(0.25));
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("fine.png");
    let depth: Vec<f32> = fine
        .cloud
        .points
        .iter()
        .map(|p| p.map_or(0.0, |p| p[2] as f32))
        .collect();
    write_depth_png(&png, &DepthImage::from_data(320, 240, depth).unwrap()).unwrap();
    let src = ViewSource::from_path(&png).unwrap();
    let reduced = src.load_at(Some(small_sensor().intrinsics().fx)).unwrap();
    assert_eq!((reduced.width, reduced.height), (160, 120));
    let (n, m) = (
        reduced.valid_count() as f64,
        coarse.cloud.valid_count() as f64,
    );
    assert!(
        (n / m - 1.0).abs() < 0.1,
        "{n} pixels reduced vs {m} rendered at 160×120"
    );
    assert_eq!(src.load().unwrap().valid_count(), fine.pixels);
    // The same view at the same resolution: close descriptors, and about the same depth.
    let pvhk = objloc_pvhk::PvhkConfig::default();
    let rho = objloc_pvhk::rho(
        &compute_descriptor(&reduced, &pvhk).unwrap(),
        &compute_descriptor(&coarse.cloud, &pvhk).unwrap(),
        &Default::default(),
    );
    assert!(rho < 0.05, "ρ = {rho}");
    assert!((view_depth(&reduced).unwrap() - view_depth(&coarse.cloud).unwrap()).abs() < 0.02);
}

#[test]
fn the_evaluation_report_adds_up() {
    let sources = [
        ObjectSource::builtin("chair_a").unwrap(),
        ObjectSource::builtin("trash_square").unwrap(),
    ];
    let lib = build_library(&sources, &coarse_build(), &objloc_core::progress::Silent)
        .unwrap()
        .library;
    let cfg = EvalConfig {
        views_per_class: 6,
        sensor: small_sensor(),
        ..EvalConfig::default()
    };
    let report = evaluate(&lib, &sources, &cfg, &objloc_core::progress::Silent).unwrap();
    let c = &report.confusion;
    assert_eq!(c.counts.len(), 2);
    for (k, row) in c.counts.iter().enumerate() {
        let stats = &report.per_class[k];
        assert_eq!(row.iter().sum::<usize>(), stats.views);
        assert_eq!(stats.views + stats.rejected, 6);
        assert!((stats.class_accuracy - row[k] as f64 / stats.views as f64).abs() < 1e-12);
    }
    let diag: usize = (0..2).map(|k| c.counts[k][k]).sum();
    assert!(
        (report.overall.class_accuracy - diag as f64 / report.overall.views as f64).abs() < 1e-12
    );
    // The 4-fold bin: errors modulo 90° are at most 45° and never above the full-circle error.
    let bin = &report.per_class[1];
    assert_eq!(bin.symmetry_order, Some(4));
    assert!(bin.median_view_error_mod_symmetry_deg.unwrap() <= 45.0);
    assert!(bin.median_view_error_mod_symmetry_deg <= bin.median_view_error_deg);
    let json = serde_json::to_value(&report).unwrap();
    assert!(json["overall"]["median_view_error_mod_180_deg"].is_number());
    assert!(
        evaluate(
            &lib,
            &[ObjectSource::builtin("robot").unwrap()],
            &cfg,
            &objloc_core::progress::Silent
        )
        .is_err()
    );
    // Test views at another resolution than the library's are refused.
    let fine = EvalConfig {
        sensor: SensorConfig::default(),
        ..cfg.clone()
    };
    assert!(matches!(
        evaluate(&lib, &sources, &fine, &objloc_core::progress::Silent),
        Err(objloc_recognition::RecognitionError::InvalidConfig(_))
    ));
    // The sources of a library's classes, for `recognize-eval --models DIR`.
    let found = objloc_recognition::sources_for(&lib, None).unwrap();
    assert_eq!(
        found
            .iter()
            .map(|s| (s.class.as_str(), s.symmetry_order))
            .collect::<Vec<_>>(),
        [("chair_a", 1), ("trash_square", 4)]
    );
}
