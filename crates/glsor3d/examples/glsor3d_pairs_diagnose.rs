//! Why GLSOR-3D runs fail on a map: for every path and seed of the layouts whose name starts
//! with the first argument (default `pair`), the final error, how far the estimate is from the
//! pair's twin pose (the half-turn about the two objects' midpoint, which swaps them), the bias
//! of the observed `T̃` against the true object centre, and — per step of the failing runs —
//! the weight and particle count near the truth and the log-likelihood of the truth against
//! the estimate (position term and appearance term apart).
//!
//! `cargo run --release -p objloc-glsor3d --example glsor3d_pairs_diagnose -- pair 5`
//! (`GLSOR_MODEL=1`: the offsets in the measurement model; `GLSOR_TRACE_ALL=1`: every run's steps)

use objloc_core::Se2;
use objloc_glsor3d::appearance::dataset_appearance_banded;
use objloc_glsor3d::experiment::{
    Glsor3dExperimentConfig, build_models, calibrate_position_bias, filter_config, layouts, world,
};
use objloc_glsor3d::simulate_depth;
use objloc_pf::landmark_index::LandmarkIndex;
use objloc_pf::object_update::update_weights;
use objloc_pf::{Appearance, ParticleFilter, Particles, UpdateModel};

fn log_lik(pose: Se2, index: &LandmarkIndex, t: &[[f64; 2]], app: &Appearance) -> f64 {
    let mut p = Particles::with_len(1);
    p.set_pose(0, pose);
    p.weight[0] = 1.0;
    update_weights(&mut p, index, t, app, &Default::default()).log_evidence
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let prefix = std::env::args().nth(1).unwrap_or_else(|| "pair".into());
    let seeds: u64 = std::env::args().nth(2).map_or(Ok(5), |s| s.parse())?;
    let oracle = std::env::args().nth(3).is_some_and(|a| a == "oracle");
    let mut cfg = Glsor3dExperimentConfig::full();
    if let Ok(b) = std::env::var("GLSOR_BLUR") {
        cfg.appearance.view_blur_deg = b.parse()?;
    }
    let library = build_models(&cfg)?;
    let offsets = (std::env::var_os("GLSOR_NO_BIAS").is_none())
        .then(|| calibrate_position_bias(&cfg.sensor))
        .transpose()?;
    for layout in layouts().iter().filter(|l| l.name.starts_with(&prefix)) {
        for (p, path) in layout.paths.iter().enumerate() {
            let w = world(layout, path);
            for seed in 1..=seeds {
                let ds = simulate_depth(&w, &cfg.sensor, seed)?;
                let truth: Vec<Se2> = ds
                    .true_poses()
                    .expect("simulated datasets have ground truth");
                let tables = dataset_appearance_banded(
                    &ds,
                    &library,
                    UpdateModel::Glsor3d,
                    &cfg.appearance,
                )?;
                let mut ds = ds;
                if oracle {
                    // The ceiling: T̃ replaced by the true centre (what a bias-free sensor gives).
                    let map = ds.map.clone();
                    for (f, g) in ds.frames.iter_mut().zip(&truth) {
                        for o in &mut f.objects {
                            let id = o.truth.as_ref().and_then(|x| x.object_id);
                            if let Some(m) = map.objects.iter().find(|m| Some(m.id) == id) {
                                o.position = g.inverse().transform_point([m.x, m.y]);
                            }
                        }
                    }
                }
                let fc = filter_config(&cfg, &w);
                let mut pf = ParticleFilter::new(&ds.map, fc, seed)?;
                let mut index = LandmarkIndex::new(&ds.map, fc.update.gate_radius());
                // GLSOR_MODEL: the offsets in the measurement model instead of moving T̃.
                let model = std::env::var_os("GLSOR_MODEL").is_some();
                if let (true, Some(b)) = (model, &offsets) {
                    let table = b.observation_offsets(&index.classes);
                    pf.set_observation_offsets(Some(table.clone()))?;
                    index.set_observation_offsets(Some(table))?;
                }
                let mut trace = Vec::new();
                let (mut bias, mut nb, mut sq) = ([0.0, 0.0], 0usize, 0.0);
                let (mut sq_cut, mut nd) = (0.0, 0usize);
                let mut last = Se2::new(0.0, 0.0, 0.0);
                for (t, f) in ds.frames.iter().enumerate() {
                    let mut pos: Vec<[f64; 2]> = f.objects.iter().map(|o| o.position).collect();
                    if let (false, Some(b)) = (model, &offsets) {
                        let gate = fc.update.gate_radius();
                        b.correct_by_belief(&mut pos, pf.particles(), pf.index(), &tables[t], gate);
                    }
                    for (o, position) in f.objects.iter().zip(&pos) {
                        let id = o.truth.as_ref().and_then(|x| x.object_id);
                        if let Some(m) = ds.map.objects.iter().find(|m| Some(m.id) == id) {
                            let rel = truth[t].inverse().transform_point([m.x, m.y]);
                            // Radial (along the ray) and lateral bias of T̃.
                            let r = rel[0].hypot(rel[1]);
                            let u = [rel[0] / r, rel[1] / r];
                            // Against the measurement model's expected position, if any.
                            let k = ds.map.objects.iter().position(|q| q.id == m.id).unwrap();
                            let v = objloc_pf::landmark_likelihood::view_angle(
                                truth[t].x, truth[t].y, m.x, m.y, m.theta,
                            );
                            let rel = truth[t]
                                .inverse()
                                .transform_point(index.predicted_position(k, v));
                            let d = [position[0] - rel[0], position[1] - rel[1]];
                            bias[0] += d[0] * u[0] + d[1] * u[1];
                            bias[1] += (-d[0] * u[1] + d[1] * u[0]).abs();
                            let e2 = d[0] * d[0] + d[1] * d[1];
                            if o.descriptor.is_some() {
                                sq += e2;
                                nd += 1;
                            } else {
                                sq_cut += e2;
                            }
                            nb += 1;
                        }
                    }
                    let r = pf.step(ds.odometry[t].pose, &pos, &tables[t]);
                    last = r.estimate.pose;
                    let q = pf.particles();
                    let (mut wn, mut cn) = (0.0, 0);
                    for j in 0..q.len() {
                        let s = q.pose(j);
                        if s.distance(&truth[t]) < 0.3
                            && s.heading_error(&truth[t]) < 10f64.to_radians()
                        {
                            wn += q.weight[j];
                            cn += 1;
                        }
                    }
                    let descr = f.objects.iter().filter(|o| o.descriptor.is_some()).count();
                    let lt = log_lik(truth[t], &index, &pos, &tables[t]);
                    let le = log_lik(last, &index, &pos, &tables[t]);
                    let pt = log_lik(truth[t], &index, &pos, &Appearance::None);
                    let pe = log_lik(last, &index, &pos, &Appearance::None);
                    trace.push(format!(
                        "  t{t:>2} obs {}/{descr} err {:.2} m {:5.1}° near-truth w {:.3} n {:>4} | truth-est logL pos {:+7.2} app {:+7.2} inj {}",
                        pos.len(),
                        last.distance(&truth[t]),
                        last.heading_error(&truth[t]).to_degrees(),
                        wn,
                        cn,
                        pt - pe,
                        (lt - pt) - (le - pe),
                        r.injected
                    ));
                }
                let end = *truth.last().unwrap();
                let (a, b) = (&ds.map.objects[0], &ds.map.objects[1]);
                let mid = [(a.x + b.x) / 2.0, (a.y + b.y) / 2.0];
                let twin = Se2::new(
                    2.0 * mid[0] - end.x,
                    2.0 * mid[1] - end.y,
                    end.theta + std::f64::consts::PI,
                );
                let (e, h) = (last.distance(&end), last.heading_error(&end).to_degrees());
                println!(
                    "{} path {p} seed {seed}: final {e:.3} m {h:.1}° | to twin {:.2} m {:.0}° | T̃ bias radial {:+.3} lateral {:.3} m rms {:.3} m ({nd} with a descriptor), {:.3} m ({} without)",
                    layout.name,
                    last.distance(&twin),
                    last.heading_error(&twin).to_degrees(),
                    bias[0] / nb.max(1) as f64,
                    bias[1] / nb.max(1) as f64,
                    (sq / nd.max(1) as f64).sqrt(),
                    (sq_cut / (nb - nd).max(1) as f64).sqrt(),
                    nb - nd
                );
                if e > 0.3 || h > 10.0 || std::env::var_os("GLSOR_TRACE_ALL").is_some() {
                    trace.iter().for_each(|l| println!("{l}"));
                }
            }
        }
    }
    Ok(())
}
