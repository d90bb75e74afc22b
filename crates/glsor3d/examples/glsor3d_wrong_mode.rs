//! Which observations pull the `glsor3d` update into a wrong mode. Runs the experiment's
//! filter (the same settings as `glsor3d_table`) on the layouts whose name starts with the
//! first argument, over the seeds `GLSOR_SEEDS` (`a-b`, default 1-5), and prints:
//!
//! - per class, over every described observation of every run: the view error of the peak of
//!   Eq. 7's row for the true class, the share of peaks more than 30° off, and how many nats
//!   Eq. 6–7 puts the true view below that peak (the filter's tables, after the calibration);
//! - per failed run (final error over 0.3 m or 10°), per class of the truly seen object, the
//!   appearance log-likelihood of the truth against the estimate summed over the run, with the
//!   view (`glsor3d`) and without it (the class-level max, Eq. 5): negative means the
//!   appearance favoured the wrong mode.
//!
//! `GLSOR_SEEDS=6-10 cargo run --release -p objloc-glsor3d --example glsor3d_wrong_mode -- all`
//! (`GLSOR_CLASS_BLEND=β`: the view-robust tables of `view_robust::blend_class_level`)

use objloc_core::Se2;
use objloc_glsor3d::appearance::dataset_appearance_banded;
use objloc_glsor3d::experiment::{
    Glsor3dExperimentConfig, build_models, calibrate_position_bias, layouts, run_filter_config,
    world,
};
use objloc_glsor3d::position_bias::run_corrected;
use objloc_glsor3d::simulate_depth;
use objloc_pf::landmark_index::LandmarkIndex;
use objloc_pf::landmark_likelihood::view_angle;
use objloc_pf::{Appearance, UpdateModel};
use std::collections::BTreeMap;

/// Observation `n`'s row of class `c`.
fn class_row(app: &Appearance, n: usize, c: usize) -> &[f64] {
    let Appearance::View {
        classes,
        bins,
        log_p,
    } = app
    else {
        return &[];
    };
    &log_p[(n * classes + c) * bins..(n * classes + c + 1) * bins]
}

fn at(row: &[f64], v: f64) -> f64 {
    let b = (v.to_degrees().rem_euclid(360.0) * row.len() as f64 / 360.0).round() as usize;
    row[b % row.len()]
}

fn peak(row: &[f64]) -> (usize, f64) {
    row.iter().copied().enumerate().fold(
        (0, f64::NEG_INFINITY),
        |a, (i, v)| if v > a.1 { (i, v) } else { a },
    )
}

#[derive(Default)]
struct ClassStats {
    n: usize,
    view_err: Vec<f64>,
    penalty: Vec<f64>,
}

#[derive(Default)]
struct Ratio {
    n: usize,
    view: f64,
    class: f64,
}

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let prefix = std::env::args().nth(1).unwrap_or_else(|| "all".into());
    let mut cfg = Glsor3dExperimentConfig::full();
    if let Ok(r) = std::env::var("GLSOR_SEEDS") {
        let (a, b) = r.split_once('-').ok_or("GLSOR_SEEDS is a range a-b")?;
        cfg.seeds = (a.parse()?..=b.parse()?).collect();
    }
    if let Some(b) = std::env::var("GLSOR_CLASS_BLEND")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        cfg.appearance.class_blend = b;
    }
    let library = build_models(&cfg)?;
    let bias = calibrate_position_bias(&cfg.sensor)?;
    let mut per_class: BTreeMap<String, ClassStats> = BTreeMap::new();
    for layout in layouts().iter().filter(|l| l.name.starts_with(&prefix)) {
        for (p, path) in layout.paths.iter().enumerate() {
            let w = world(layout, path);
            for &seed in &cfg.seeds {
                let ds = simulate_depth(&w, &cfg.sensor, seed)?;
                let truth: Vec<Se2> = ds.true_poses().ok_or("no truth")?;
                let tables = dataset_appearance_banded(
                    &ds,
                    &library,
                    UpdateModel::Glsor3d,
                    &cfg.appearance,
                )?;
                let fc = run_filter_config(&cfg, &w, Some(&bias));
                let index = LandmarkIndex::new(&ds.map, 1.0);
                let mut est = Vec::new();
                run_corrected(
                    &ds,
                    &tables,
                    fc,
                    seed,
                    Some((&bias, cfg.position_correction)),
                    |_, _, r| {
                        est.push(r.estimate.pose);
                    },
                )?;
                let mut ratios: BTreeMap<String, Ratio> = BTreeMap::new();
                let mut lines = Vec::new();
                for (t, f) in ds.frames.iter().enumerate() {
                    let (g, e) = (truth[t], est[t]);
                    for (n, o) in f.objects.iter().enumerate() {
                        let Some(id) = o.truth.as_ref().and_then(|x| x.object_id) else {
                            continue;
                        };
                        if !tables[t].is_described(n) {
                            continue;
                        }
                        let Some(k) = ds.map.objects.iter().position(|m| m.id == id) else {
                            continue;
                        };
                        let m = &ds.map.objects[k];
                        let c = index.landmarks[k].class;
                        let row = class_row(&tables[t], n, c);
                        let v = view_angle(g.x, g.y, m.x, m.y, m.theta);
                        let (b, top) = peak(row);
                        let err = ((b as f64 - v.to_degrees()).rem_euclid(360.0) + 180.0)
                            .rem_euclid(360.0)
                            - 180.0;
                        let range = o.position[0].hypot(o.position[1]);
                        let band = if range < 2.0 {
                            "<2 m"
                        } else if range < 3.0 {
                            "2-3 m"
                        } else {
                            ">3 m"
                        };
                        for key in [m.class.clone(), format!("range {band}")] {
                            let s = per_class.entry(key).or_default();
                            s.n += 1;
                            s.view_err.push(err.abs());
                            s.penalty.push(top - at(row, v));
                        }
                        let s = per_class.entry("(all)".into()).or_default();
                        s.n += 1;
                        s.view_err.push(err.abs());
                        s.penalty.push(top - at(row, v));
                        // The object the estimate explains this observation by: nearest to s ⊕ T̃.
                        let q = e.transform_point(o.position);
                        let k2 = (0..ds.map.objects.len())
                            .min_by(|&a, &b| {
                                let d = |i: usize| {
                                    (ds.map.objects[i].x - q[0]).hypot(ds.map.objects[i].y - q[1])
                                };
                                d(a).total_cmp(&d(b))
                            })
                            .unwrap_or(k);
                        let m2 = &ds.map.objects[k2];
                        let c2 = index.landmarks[k2].class;
                        let row2 = class_row(&tables[t], n, c2);
                        let v2 = view_angle(e.x, e.y, m2.x, m2.y, m2.theta);
                        let view = at(row, v) - at(row2, v2);
                        let class = peak(row).1 - peak(row2).1;
                        let r = ratios.entry(m.class.clone()).or_default();
                        r.n += 1;
                        r.view += view;
                        r.class += class;
                        lines.push(format!(
                            "  t{t:>2} {:<12} |T̃| {:.2} true v {:>5.1}° peak {:>3}° ({:+.1}°) penalty {:.2} | est sees {:<12} v {:>5.1}° | truth-est view {view:+.2} class {class:+.2}",
                            m.class,
                            o.position[0].hypot(o.position[1]),
                            v.to_degrees(),
                            b,
                            err,
                            top - at(row, v),
                            m2.class,
                            v2.to_degrees(),
                        ));
                    }
                }
                let end = *truth.last().ok_or("empty")?;
                let last = *est.last().ok_or("empty")?;
                let (de, dh) = (last.distance(&end), last.heading_error(&end).to_degrees());
                if de > 0.3 || dh > 10.0 {
                    println!(
                        "{} path {p} seed {seed}: final {de:.2} m {dh:.0}°",
                        layout.name
                    );
                    for (class, r) in &ratios {
                        println!(
                            "  {class:<12} {:>3} obs: truth-est log-likelihood view {:+7.2} class-level {:+7.2}",
                            r.n, r.view, r.class
                        );
                    }
                    if std::env::var_os("GLSOR_TRACE").is_some() {
                        lines.iter().for_each(|l| println!("{l}"));
                    }
                }
            }
        }
    }
    println!("class         obs  median view err  >30° off  mean penalty  p90 penalty (nats)");
    for (class, s) in &mut per_class {
        s.view_err.sort_by(f64::total_cmp);
        s.penalty.sort_by(f64::total_cmp);
        let off = s.view_err.iter().filter(|&&e| e > 30.0).count();
        println!(
            "{class:<12} {:>4} {:>14.1}° {:>8.0}% {:>13.2} {:>12.2}",
            s.n,
            s.view_err[s.n / 2],
            100.0 * off as f64 / s.n as f64,
            s.penalty.iter().sum::<f64>() / s.n as f64,
            s.penalty[(s.n * 9) / 10]
        );
    }
    Ok(())
}
