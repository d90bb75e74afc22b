//! Builds PVHK models of ray-cast synthetic objects (chair, box, trash can) every 5°, prints
//! the per-view cost and classification of off-grid test views, and writes Fig. 4(b)-like
//! figures. Run: `cargo run --release -p objloc-pvhk --example synthetic_model -- [out_dir]`.

use objloc_pvhk::synthetic::{SyntheticCamera, SyntheticObject};
use objloc_pvhk::{
    DistanceConfig, ModelLibrary, PvhkConfig, build_model, compute_descriptor, describe,
};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/pvhk-figures".into()),
    );
    std::fs::create_dir_all(&out)?;
    let cam = SyntheticCamera::default();
    let cfg = PvhkConfig::default();
    let dist = DistanceConfig::default();
    let objects = [
        ("chair", 1, SyntheticObject::chair()),
        ("box", 2, SyntheticObject::cuboid(0.8, 0.4, 0.5)),
        ("trash", 0, SyntheticObject::cylinder(0.15, 0.6)),
    ];
    let mut models = Vec::new();
    for (name, order, obj) in &objects {
        let views: Vec<(f64, _)> = (0..72)
            .map(|k| {
                let v = (k as f64 * 5.0).to_radians();
                (v, cam.render(obj, v))
            })
            .collect();
        let t0 = Instant::now();
        let model = build_model(name, *order, &views, &cfg, &dist)?;
        let per_view = t0.elapsed().as_secs_f64() * 1e3 / views.len() as f64;
        let info = describe(&views[7].1, &cfg)?;
        println!(
            "{name}: {} views, λ = {:.4}, {per_view:.2} ms/view; view 35°: {} vertices, stride {}, {} solves, t = {:.3e}, reached {}",
            model.views.len(),
            model.lambda,
            info.mesh.vertices.len(),
            info.mesh.stride,
            info.heat.steps,
            info.heat.t,
            info.heat.reached
        );
        objloc_pvhk::write_model_image(&model, &out.join(format!("{name}_descriptors.png")))?;
        objloc_pvhk::write_distance_matrix_image(
            &model,
            &out.join(format!("{name}_distances.png")),
        )?;
        models.push(model);
    }
    let library = ModelLibrary::new(models)?;
    let (mut correct, mut total, mut view_err) = (0, 0, Vec::new());
    for (name, _, obj) in &objects {
        for k in 0..24 {
            let v = (k as f64 * 15.0 + 2.5).to_radians();
            let mut test_cam = cam;
            test_cam.distance = 1.7 + 0.05 * (k % 7) as f64;
            let d = compute_descriptor(&test_cam.render(obj, v), &cfg)?;
            let post = library.class_posterior(&d, None)?;
            let best = post
                .iter()
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|p| p.0.clone())
                .unwrap_or_default();
            total += 1;
            if &best == name {
                correct += 1;
            }
            if *name == "chair" {
                let table = library.likelihoods(&d)?;
                let top = table.most_likely_views(0, 1)[0].0;
                view_err.push(objloc_core::angle::angle_diff(top, v).abs().to_degrees());
            }
        }
    }
    view_err.sort_by(f64::total_cmp);
    println!(
        "class accuracy {correct}/{total}; chair median view error {:.1}°",
        view_err[view_err.len() / 2]
    );
    Ok(())
}
