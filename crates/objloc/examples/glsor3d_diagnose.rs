//! Recognition quality inside GLSOR-3D's experiment: for every described observation of the
//! protocol's first seed, the class posterior's argmax and the view-angle error of the true
//! class's most likely view, against the simulator's truth.
//!
//! `cargo run --release -p objloc --example glsor3d_diagnose`

use objloc_glsor3d::experiment::{Glsor3dExperimentConfig, build_models, layouts, world};
use objloc_glsor3d::simulate_depth;
use objloc_pvhk::Pvhk;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut cfg = Glsor3dExperimentConfig::quick();
    let arg = |i: usize| std::env::args().nth(i);
    if let Some(h) = arg(1) {
        cfg.sensor.camera_height = h.parse()?;
    }
    if let Some(s) = arg(2) {
        cfg.sensor.resolution_scale = s.parse()?;
    }
    if let Some(t) = arg(4) {
        cfg.sensor.camera_tilt = t.parse()?;
    }
    if let Some(floor) = arg(3).filter(|f| f != "max") {
        cfg.sensor.pvhk.normalisation = objloc_pvhk::Normalisation::LogMax {
            floor: floor.parse()?,
        };
    }
    let library = build_models(&cfg)?;
    for m in library.models() {
        println!(
            "model {:<13} views {:>3} λ {:.4} symmetry {}",
            m.class,
            m.views.len(),
            m.lambda,
            m.symmetry_order
        );
    }
    let (mut total, mut right, mut described, mut seen) = (0, 0, 0, 0);
    let mut view_errors = Vec::new();
    for layout in layouts() {
        for path in &layout.paths {
            let ds = simulate_depth(&world(&layout, path), &cfg.sensor, 1)?;
            for f in &ds.frames {
                for o in &f.objects {
                    seen += 1;
                    let Some(values) = &o.descriptor else {
                        continue;
                    };
                    described += 1;
                    let truth = o.truth.as_ref().unwrap();
                    let obj = ds
                        .map
                        .objects
                        .iter()
                        .find(|m| Some(m.id) == truth.object_id)
                        .unwrap();
                    let table = library.bands()[0].library.likelihoods(&Pvhk {
                        values: values.clone(),
                    })?;
                    let post = table.class_posterior(None);
                    let best = (0..post.len())
                        .max_by(|&a, &b| post[a].total_cmp(&post[b]))
                        .unwrap();
                    let k = table.class_index(&obj.class).unwrap();
                    total += 1;
                    right += usize::from(best == k);
                    let v = table.most_likely_views(k, 1)[0].0;
                    let err = objloc_core::angle::angle_diff(v, truth.view_angle.unwrap())
                        .abs()
                        .to_degrees();
                    view_errors.push(err);
                }
            }
        }
    }
    view_errors.sort_by(f64::total_cmp);
    println!(
        "observations {seen}, described {described}, class accuracy {:.3}, median view error {:.1}°",
        right as f64 / total.max(1) as f64,
        view_errors
            .get(view_errors.len() / 2)
            .copied()
            .unwrap_or(f64::NAN)
    );
    Ok(())
}
