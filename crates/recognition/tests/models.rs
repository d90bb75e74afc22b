//! Models from built-in meshes and from depth folders, and library files.

mod common;

use common::{coarse_build, small_sensor};
use objloc_mesh::png16::{write_depth_png, write_label_png};
use objloc_mesh::{DepthImage, LabelImage};
use objloc_pvhk::LambdaRule;
use objloc_recognition::view_sampling::{OBJECT_INSTANCE, ViewSampler};
use objloc_recognition::{
    FolderModelConfig, ModelBuildConfig, ObjectSource, ViewPose, build_library,
    build_model_from_folder, build_model_from_mesh, build_model_from_mesh_with_report,
    load_library, save_library,
};
use std::f64::consts::PI;
use std::path::Path;
use std::sync::Arc;

#[test]
fn a_builtin_model_has_one_view_per_step_over_its_symmetry_period() {
    let chair = ObjectSource::builtin("chair_a").unwrap();
    let m = build_model_from_mesh(&chair, &coarse_build()).unwrap();
    assert_eq!(m.views.len(), 12);
    for (i, v) in m.views.iter().enumerate() {
        assert!((v.view_angle - (30.0 * i as f64).to_radians()).abs() < 1e-12);
        assert_eq!(v.descriptor.values.len(), 80);
    }
    assert!(m.lambda > 0.0 && m.lambda_rule == LambdaRule::NeighbourViews);
    // The 2-fold table stores half a ring, the 4-fold bin a quarter.
    let table =
        build_model_from_mesh(&ObjectSource::builtin("table").unwrap(), &coarse_build()).unwrap();
    assert_eq!(table.views.len(), 6);
    assert!(table.views.iter().all(|v| v.view_angle < PI));
    let bin = build_model_from_mesh(
        &ObjectSource::builtin("trash_square").unwrap(),
        &coarse_build(),
    )
    .unwrap();
    assert_eq!(bin.views.len(), 3);
}

#[test]
fn held_out_calibration_sets_lambda_to_the_mean_distance_at_the_true_angle() {
    let sofa = ObjectSource::builtin("sofa").unwrap();
    let cfg = ModelBuildConfig {
        lambda_rule: LambdaRule::HeldOut,
        held_out_views: 4,
        ..coarse_build()
    };
    let built = build_model_from_mesh_with_report(&sofa, &cfg).unwrap();
    assert_eq!(built.report.held_out_views, 4);
    assert_eq!(built.model.lambda_rule, LambdaRule::HeldOut);
    // Recompute by hand from the same held-out views.
    let held: Vec<_> = objloc_recognition::described_views::describe_views(
        &sofa,
        &objloc_recognition::model_from_mesh::held_out_requests(&sofa, &cfg),
        &cfg.sensor,
        &cfg.pvhk,
    )
    .unwrap()
    .into_iter()
    .map(|v| v.unwrap())
    .collect();
    let angles: Vec<f64> = built.model.views.iter().map(|v| v.view_angle).collect();
    let mean = held
        .iter()
        .map(|h| {
            let r: Vec<f64> = built
                .model
                .views
                .iter()
                .map(|v| objloc_pvhk::rho(&h.descriptor, &v.descriptor, &built.model.distance))
                .collect();
            objloc_pvhk::object_model::interpolate_view(&angles, &r, 1, h.pose.view_angle)
        })
        .sum::<f64>()
        / held.len() as f64;
    assert!(
        (built.model.lambda - mean).abs() < 1e-12,
        "{} vs {mean}",
        built.model.lambda
    );
}

#[test]
fn a_library_round_trips_through_its_directory_with_one_figure_per_model() {
    let sources = [
        ObjectSource::builtin("chair_a").unwrap(),
        ObjectSource::builtin("trash_square").unwrap(),
    ];
    let built = build_library(&sources, &coarse_build(), &objloc_core::progress::Silent).unwrap();
    assert_eq!(built.reports.len(), 2);
    let dir = tempfile::tempdir().unwrap();
    let saved = save_library(&built.library, dir.path()).unwrap();
    assert_eq!(saved.figures.len(), 2);
    assert!(saved.figures.iter().all(|f| f.is_file()));
    let back = load_library(dir.path()).unwrap();
    assert_eq!(back.models(), built.library.models());
    assert_eq!(
        load_library(&saved.library).unwrap().models(),
        built.library.models()
    );
}

/// Renders `angles_deg` of a built-in into `dir` as depth + label PNGs; returns the file names.
pub fn write_views(dir: &Path, name: &str, angles_deg: &[f64]) -> Vec<(String, String, f64)> {
    let src = ObjectSource::builtin(name).unwrap();
    let mut sampler = ViewSampler::new(Arc::clone(&src.mesh), &small_sensor()).unwrap();
    angles_deg
        .iter()
        .enumerate()
        .map(|(i, &a)| {
            let pose = ViewPose {
                view_angle: a.to_radians(),
                range_m: 2.0,
                height_m: 0.8,
            };
            let view = sampler.render(pose, 11 + i as u64).unwrap();
            let (w, h) = (view.cloud.width as u32, view.cloud.height as u32);
            let depth: Vec<f32> = view
                .cloud
                .points
                .iter()
                .map(|p| p.map_or(0.0, |p| p[2] as f32))
                .collect();
            // Labels: the object's pixels plus a stripe of "floor" (label 0 with depth) under it.
            let labels: Vec<u16> = depth
                .iter()
                .map(|&z| if z > 0.0 { OBJECT_INSTANCE } else { 0 })
                .collect();
            let (d, l) = (format!("d{i}.png"), format!("l{i}.png"));
            let mut with_floor = depth.clone();
            for u in 0..w as usize {
                with_floor[(h as usize - 2) * w as usize + u] = 1.5;
            }
            write_depth_png(
                &dir.join(&d),
                &DepthImage::from_data(w, h, with_floor).unwrap(),
            )
            .unwrap();
            write_label_png(&dir.join(&l), &LabelImage::from_data(w, h, labels).unwrap()).unwrap();
            (d, l, a)
        })
        .collect()
}

#[test]
fn a_depth_folder_with_labels_becomes_a_model_json_or_csv() {
    let dir = tempfile::tempdir().unwrap();
    let files = write_views(dir.path(), "chair_a", &[270.0, 0.0, 90.0, 180.0]);
    let views: Vec<serde_json::Value> = files
        .iter()
        .map(|(d, l, a)| serde_json::json!({ "file": d, "view_angle_deg": a, "label": l, "label_id": OBJECT_INSTANCE }))
        .collect();
    let listing = serde_json::json!({ "version": 1, "class": "chair", "views": views });
    std::fs::write(dir.path().join("views.json"), listing.to_string()).unwrap();
    let m = build_model_from_folder(dir.path(), &FolderModelConfig::default()).unwrap();
    assert_eq!(m.class, "chair");
    let deg: Vec<f64> = m
        .views
        .iter()
        .map(|v| v.view_angle.to_degrees().round())
        .collect();
    assert_eq!(deg, [0.0, 90.0, 180.0, 270.0]);
    assert_eq!(m.lambda_rule, LambdaRule::NeighbourViews);
    // The same views as CSV give the same descriptors (class from the config).
    std::fs::remove_file(dir.path().join("views.json")).unwrap();
    let mut csv = String::from("file,view_angle_deg,label,label_id\n");
    for (d, l, a) in &files {
        csv += &format!("{d},{a},{l},{OBJECT_INSTANCE}\n");
    }
    std::fs::write(dir.path().join("views.csv"), csv).unwrap();
    let cfg = FolderModelConfig {
        class: Some("chair".into()),
        ..FolderModelConfig::default()
    };
    let m2 = build_model_from_folder(dir.path(), &cfg).unwrap();
    assert_eq!(m2.views, m.views);
}

#[test]
fn views_are_the_same_for_any_number_of_threads() {
    let sofa = ObjectSource::builtin("sofa").unwrap();
    let cfg = coarse_build();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| build_model_from_mesh(&sofa, &cfg).unwrap())
    };
    assert_eq!(run(1), run(3));
}

#[test]
fn a_large_object_is_viewed_from_further_back_to_fit_the_image() {
    // The 1.9 m sofa does not fit a 62° field of view from 1.5 m; the 0.3 m bin does.
    let cfg = ModelBuildConfig {
        range_m: 1.5,
        ..coarse_build()
    };
    let sofa =
        build_model_from_mesh_with_report(&ObjectSource::builtin("sofa").unwrap(), &cfg).unwrap();
    let bin =
        build_model_from_mesh_with_report(&ObjectSource::builtin("trash_round").unwrap(), &cfg)
            .unwrap();
    assert!(
        sofa.report.mean_range_m > 1.6,
        "{}",
        sofa.report.mean_range_m
    );
    assert_eq!(bin.report.mean_range_m, 1.5);
    assert!(sofa.report.failures.is_empty() && sofa.report.stored_views == 12);
}

#[test]
fn the_shared_furniture_meshes_load_with_their_symmetry_orders() {
    let dir = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/meshes"
    ));
    if !dir.is_dir() {
        eprintln!("skipped: ../shared/data not present");
        return;
    }
    let sources = ObjectSource::from_mesh_dir(dir, objloc_recognition::PROTOTYPE_MESHES).unwrap();
    let orders: Vec<(&str, u32)> = sources
        .iter()
        .map(|s| (s.class.as_str(), s.symmetry_order))
        .collect();
    assert_eq!(
        orders,
        [
            ("ChairA_01", 1),
            ("Sofa_01", 1),
            ("Trash_01", 0),
            ("KitchenTable_01", 2),
            ("NightStand_01", 1)
        ]
    );
    // The chair's size as the data README states it (0.44 × 0.47 × 0.91 m).
    let size = sources[0].mesh.bounding_box().size();
    assert!((size[2] - 0.91).abs() < 0.01, "{size:?}");
    let missing = ObjectSource::from_mesh_dir(dir, &["NoSuchMesh_01"]).unwrap_err();
    assert!(
        missing.to_string().contains("NoSuchMesh_01.ply"),
        "{missing}"
    );
}
