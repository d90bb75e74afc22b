//! Builds PVHK models of ray-cast synthetic objects (chair, box, trash can) every 5°, writes
//! Fig. 4(b)-like figures, and classifies off-grid test views (other angles and ranges) with
//! λ from each of the three readings of Eq. 7 of GLSOR-3D.
//! Run: `cargo run --release -p objloc-pvhk --example synthetic_model -- [out_dir]`.

use objloc_core::angle::angle_diff;
use objloc_pvhk::synthetic::{SyntheticCamera, SyntheticObject};
use objloc_pvhk::{
    DistanceConfig, ModelLibrary, ObjectModel, Pvhk, PvhkConfig, build_model, compute_descriptor,
};
use std::time::Instant;

type Views = Vec<(usize, f64, Pvhk)>;

fn views_at(
    objects: &[(&str, u32, SyntheticObject)],
    cam: SyntheticCamera,
    cfg: &PvhkConfig,
    angles: &[f64],
    dists: &[f64],
) -> Views {
    let mut out = Vec::new();
    for (c, (_, _, obj)) in objects.iter().enumerate() {
        for (k, &v) in angles.iter().enumerate() {
            let cam = SyntheticCamera {
                distance: dists[k % dists.len()],
                ..cam
            };
            out.push((
                c,
                v,
                compute_descriptor(&cam.render(obj, v), cfg).expect("descriptor"),
            ));
        }
    }
    out
}

fn evaluate(label: &str, lib: &ModelLibrary, test: &Views) {
    let (mut correct, mut ratios) = (0, Vec::new());
    let mut errs: Vec<Vec<f64>> = vec![Vec::new(); lib.models().len()];
    for (c, v, d) in test {
        let table = lib.likelihoods(d).expect("table");
        let post = table.class_posterior(None);
        let best = (0..post.len())
            .max_by(|&a, &b| post[a].total_cmp(&post[b]))
            .unwrap_or(0);
        correct += usize::from(best == *c);
        let model = &lib.models()[*c];
        // Likelihood of the truth (true class, true angle) over the best wrong class (any angle).
        let wrong = (0..post.len())
            .filter(|k| k != c)
            .map(|k| table.best_log_likelihood(k))
            .fold(f64::NEG_INFINITY, f64::max);
        ratios.push((table.log_likelihood(*c, *v) - wrong).exp());
        if model.symmetry_order != 0 {
            let top = table.most_likely_views(*c, 1)[0].0;
            let p = model.period();
            let e = angle_diff(top, *v).abs() % p;
            errs[*c].push(e.min(p - e).to_degrees());
        }
    }
    ratios.sort_by(f64::total_cmp);
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let view_errs: Vec<String> = lib
        .models()
        .iter()
        .zip(errs.iter_mut())
        .map(|(m, e)| format!("{} {:.1}°", m.class, med(e)))
        .collect();
    println!(
        "{label:>15}: λ = {:?}; class accuracy {correct}/{}; median p(truth)/p(best wrong) = {:.3}; median view error (mod symmetry) {}",
        lib.models()
            .iter()
            .map(|m| (m.lambda * 1e4).round() / 1e4)
            .collect::<Vec<_>>(),
        test.len(),
        ratios[ratios.len() / 2],
        view_errs.join(", ")
    );
}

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
                (
                    (k as f64 * 5.0).to_radians(),
                    cam.render(obj, (k as f64 * 5.0).to_radians()),
                )
            })
            .collect();
        let t0 = Instant::now();
        let model = build_model(name, *order, &views, &cfg, &dist)?;
        println!(
            "{name}: {} views, {:.2} ms per descriptor",
            model.views.len(),
            t0.elapsed().as_secs_f64() * 1e3 / 72.0
        );
        objloc_pvhk::write_model_image(&model, &out.join(format!("{name}_descriptors.png")))?;
        objloc_pvhk::write_distance_matrix_image(
            &model,
            &out.join(format!("{name}_distances.png")),
        )?;
        models.push(model);
    }
    let test_angles: Vec<f64> = (0..24)
        .map(|k| (k as f64 * 15.0 + 2.5).to_radians())
        .collect();
    let test = views_at(
        &objects,
        cam,
        &cfg,
        &test_angles,
        &[1.7, 1.8, 1.9, 2.0, 2.1, 2.2, 2.3],
    );
    let held_angles: Vec<f64> = (0..12)
        .map(|k| (k as f64 * 30.0 + 11.0).to_radians())
        .collect();
    let held = views_at(&objects, cam, &cfg, &held_angles, &[1.75, 2.25, 1.95]);

    let neighbour = ModelLibrary::new(models.clone())?;
    evaluate("neighbour views", &neighbour, &test);
    let mut whole = ModelLibrary::new(models.clone())?;
    whole.set_whole_library_lambda(200_000);
    evaluate("whole library", &whole, &test);
    let calibrated: Vec<ObjectModel> = models
        .into_iter()
        .enumerate()
        .map(|(c, mut m)| {
            let own: Vec<(f64, Pvhk)> = held
                .iter()
                .filter(|h| h.0 == c)
                .map(|h| (h.1, h.2.clone()))
                .collect();
            m.calibrate_lambda(&own).map(|_| m)
        })
        .collect::<Result<_, _>>()?;
    evaluate("held out", &ModelLibrary::new(calibrated)?, &test);
    println!("figures in {}", out.display());
    Ok(())
}
