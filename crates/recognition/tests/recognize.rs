//! Recognition of held-out views, in memory and through depth PNG / PLY files.

mod common;

use common::{asymmetric_object, medium_build, medium_sensor};
use objloc_mesh::png16::{write_depth_png, write_label_png};
use objloc_mesh::{DepthImage, LabelImage};
use objloc_pvhk::compute_descriptor;
use objloc_recognition::BandedLibrary;
use objloc_recognition::described_views::view_depth;
use objloc_recognition::view_angle::view_error_deg;
use objloc_recognition::view_sampling::{OBJECT_INSTANCE, PartialView, ViewSampler};
use objloc_recognition::{
    ObjectSource, PixelSelection, ViewPose, ViewSource, build_library, recognize,
    recognize_descriptor,
};
use std::sync::{Arc, OnceLock};

fn library() -> &'static BandedLibrary {
    static LIB: OnceLock<BandedLibrary> = OnceLock::new();
    LIB.get_or_init(|| {
        let mut sources: Vec<ObjectSource> = ["sofa", "chair_a", "trash_round"]
            .iter()
            .map(|n| ObjectSource::builtin(n).unwrap())
            .collect();
        sources.push(asymmetric_object());
        build_library(&sources, &medium_build(), &objloc_core::progress::Silent)
            .unwrap()
            .library
    })
}

/// A view of `name` the library has not stored: another angle, range and noise seed.
fn held_out_view(name: &str, angle_deg: f64) -> PartialView {
    let src = if name == "asymmetric" {
        asymmetric_object()
    } else {
        ObjectSource::builtin(name).unwrap()
    };
    let mut s = ViewSampler::new(Arc::clone(&src.mesh), &medium_sensor()).unwrap();
    let pose = ViewPose {
        view_angle: angle_deg.to_radians(),
        range_m: 2.0,
        height_m: 0.8,
    };
    s.render(pose, 987 + angle_deg as u64).unwrap()
}

#[test]
fn held_out_views_of_an_asymmetric_object_give_its_class_and_view_angle() {
    let lib = library();
    let pvhk = &lib.models()[0].pvhk;
    // Midway between stored views (the hardest angles to interpolate), other noise seeds.
    let (mut correct, mut errors) = (0, Vec::new());
    for angle in (0..18).map(|i| 20.0 * f64::from(i) + 5.0) {
        let view = held_out_view("asymmetric", angle);
        let d = compute_descriptor(&view.cloud, pvhk).unwrap();
        let r = recognize_descriptor(lib, &d, view_depth(&view.cloud)).unwrap();
        let p: f64 = r.class_posterior.iter().map(|c| c.p).sum();
        assert!((p - 1.0).abs() < 1e-12);
        correct += usize::from(r.best_class == "asymmetric");
        let views = &r.most_likely_views[3];
        assert_eq!((views.class.as_str(), views.views.len()), ("asymmetric", 3));
        assert!(
            views
                .views
                .windows(2)
                .all(|w| w[0].likelihood >= w[1].likelihood)
        );
        let est = views.view_angle_deg.unwrap();
        errors.push(view_error_deg(est.to_radians(), angle.to_radians()));
        // The round bin has no view angle.
        assert!(r.most_likely_views[2].view_angle_deg.is_none());
    }
    errors.sort_by(f64::total_cmp);
    // Four classes: chance is 25 %; stored views are 10° apart.
    assert!(
        correct >= 13,
        "{correct}/18 classified as the asymmetric object"
    );
    assert!(
        errors[9] < 8.0,
        "median view error {:.1}° ({errors:?})",
        errors[9]
    );
}

fn write_pngs(
    dir: &std::path::Path,
    view: &PartialView,
) -> (std::path::PathBuf, std::path::PathBuf) {
    let (w, h) = (view.cloud.width as u32, view.cloud.height as u32);
    let mut depth: Vec<f32> = view
        .cloud
        .points
        .iter()
        .map(|p| p.map_or(0.0, |p| p[2] as f32))
        .collect();
    let labels: Vec<u16> = depth
        .iter()
        .map(|&z| if z > 0.0 { OBJECT_INSTANCE } else { 0 })
        .collect();
    // A wall behind the object (label 0): only the label selects the object.
    for z in depth.iter_mut().filter(|z| **z == 0.0) {
        *z = 4.0;
    }
    let (d, l) = (dir.join("depth.png"), dir.join("labels.png"));
    write_depth_png(&d, &DepthImage::from_data(w, h, depth).unwrap()).unwrap();
    write_label_png(&l, &LabelImage::from_data(w, h, labels).unwrap()).unwrap();
    (d, l)
}

#[test]
fn recognition_of_a_depth_png_round_trips_through_the_files() {
    let lib = library();
    let view = held_out_view("sofa", 140.0);
    let d = compute_descriptor(&view.cloud, &lib.models()[0].pvhk).unwrap();
    let in_memory = recognize_descriptor(lib, &d, view_depth(&view.cloud)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (depth, labels) = write_pngs(dir.path(), &view);
    let src = ViewSource::DepthPng {
        depth,
        intrinsics: None,
        selection: PixelSelection::Label {
            file: labels,
            id: OBJECT_INSTANCE,
        },
    };
    let from_file = recognize(lib, &src).unwrap();
    // The renderer already quantizes to the PNG's 0.2 mm step: the same view, the same answer.
    assert_eq!(from_file, in_memory);
    let json = serde_json::to_value(&from_file).unwrap();
    assert_eq!(json["best_class"], "sofa");
    assert_eq!(json["class_posterior"].as_array().unwrap().len(), 4);
}

#[test]
fn a_ply_point_cloud_of_the_view_is_recognised_too() {
    let lib = library();
    let view = held_out_view("sofa", 60.0);
    let pts: Vec<[f64; 3]> = view.cloud.points.iter().flatten().copied().collect();
    let mut ply = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
        pts.len()
    );
    for p in &pts {
        ply += &format!("{} {} {}\n", p[0], p[1], p[2]);
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("view.ply");
    std::fs::write(&path, ply).unwrap();
    let r = recognize(lib, &ViewSource::from_path(&path).unwrap()).unwrap();
    assert_eq!(r.best_class, "sofa", "{r:?}");
}
