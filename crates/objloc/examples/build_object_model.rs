//! Build object models (PVHK descriptors indexed by view angle, GLSOR-3D Sec. IV) for two
//! built-in furniture meshes, save them, load them back, and measure recognition of class and
//! view angle on held-out noisy views.
//!
//! `cargo run --release -p objloc --example build_object_model -- [OUT_DIR]`
//!
//! With your own meshes, use `ObjectSource::from_mesh_dir(dir, &["chair", "bin"])` (files
//! `<class>.{ply,obj,off,stl}`, z up, metres) instead of `ObjectSource::builtin`.

use objloc_recognition::{
    EvalConfig, ModelBuildConfig, ObjectSource, build_library, evaluate, load_library, save_library,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .map_or_else(|| std::env::temp_dir().join("objloc-models"), Into::into);
    let sources = vec![
        ObjectSource::builtin("chair_a")?,
        ObjectSource::builtin("trash_square")?,
    ];
    // One view every 10° (36 per class) at the default range and camera height, with the
    // Kinect noise model.
    let cfg = ModelBuildConfig {
        step_deg: 10.0,
        ..ModelBuildConfig::default()
    };
    let built = build_library(&sources, &cfg, &objloc_core::progress::Silent)?;
    let saved = save_library(&built.library, &out)?;
    println!(
        "saved {} ({} figures)",
        saved.library.display(),
        saved.figures.len()
    );

    let library = load_library(&out)?;
    for m in library.models() {
        println!(
            "{:<13} {:>3} views, λ = {:.4}, symmetry order {}",
            m.class,
            m.views.len(),
            m.lambda,
            m.symmetry_order
        );
    }
    let eval = EvalConfig {
        views_per_class: 20,
        ..EvalConfig::default()
    };
    let report = evaluate(&library, &sources, &eval, &objloc_core::progress::Silent)?;
    println!(
        "held-out views: class accuracy {:.1} %, median view error {:?}°",
        100.0 * report.overall.class_accuracy,
        report.overall.median_view_error_deg
    );
    Ok(())
}
