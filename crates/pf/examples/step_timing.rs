//! Times filter steps on the synthetic scene and says what each step did (recovery injections,
//! resampling), then times each stage alone, in wall and CPU milliseconds, for profiling:
//! `cargo run --release -p objloc-pf --example step_timing -- PARTICLES OBJECTS OBSERVATIONS
//! STEPS [STAGE REPS]`.
//!
//! With `STAGE` (`predict`, `update`, `ess`, `estimate` or `resample`) the steps are followed by
//! `REPS` calls of that stage alone, so that `perf record` sees mostly that stage.

use objloc_pf::synthetic_scene::{SceneFrame, build_scene};
use objloc_pf::{FilterConfig, ParticleFilter, Particles};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let counts: Vec<usize> = args
        .iter()
        .take(4)
        .map(|a| a.parse().expect("the first four arguments are counts"))
        .collect();
    let [particles, objects, obs, steps] = counts[..] else {
        eprintln!("usage: step_timing PARTICLES OBJECTS OBSERVATIONS STEPS [STAGE REPS]");
        std::process::exit(2);
    };
    let repeat = match &args[4..] {
        [] => None,
        [stage, reps] => Some((stage.clone(), reps.parse().expect("REPS is a count"))),
        _ => {
            eprintln!("usage: step_timing PARTICLES OBJECTS OBSERVATIONS STEPS [STAGE REPS]");
            std::process::exit(2);
        }
    };
    let scene = build_scene(objects, obs, 7);
    let cfg = FilterConfig {
        particles,
        resample_threshold: 1.0,
        ..FilterConfig::default()
    };
    let mut pf = ParticleFilter::new(&scene.map, cfg, 1).expect("free space");
    let mut times = Vec::new();
    for (t, f) in scene.frames.iter().cycle().take(20 + steps).enumerate() {
        let start = Instant::now();
        let r = pf.step(f.pose, &f.positions, &f.view);
        let ms = start.elapsed().as_secs_f64() * 1e3;
        if t >= 20 {
            times.push(ms);
        }
        println!(
            "step {t:3} {ms:9.3} ms  injected {:7}  ess {:9.0}  error {:.3} m",
            r.injected,
            r.effective_sample_size,
            r.estimate.pose.distance(&f.pose)
        );
    }
    let frame = &scene.frames[(20 + steps) % scene.frames.len()];
    times.sort_by(f64::total_cmp);
    if !times.is_empty() {
        println!(
            "median {:.3} ms over {} steps",
            times[times.len() / 2],
            times.len()
        );
    }
    match repeat {
        None => {
            let reps = (2_000_000 / pf.particles().len()).clamp(5, 2000);
            for stage in STAGES {
                time_stage(&pf, frame, stage, reps);
            }
        }
        Some((stage, reps)) => time_stage(&pf, frame, &stage, reps),
    }
}

/// The stages [`time_stage`] knows, in the order of a step.
const STAGES: [&str; 5] = ["predict", "update", "ess", "estimate", "resample"];

/// Prints the median wall and mean CPU milliseconds of `reps` calls of `stage`, each on a fresh
/// copy of the filter's particles (the copy is not timed).
fn time_stage(pf: &ParticleFilter, f: &SceneFrame, stage: &str, reps: usize) {
    use objloc_pf::{anchor_estimate, object_update, prediction, resampling};
    let cfg = *pf.config();
    let pose = f.pose;
    let moved = objloc_core::Se2::new(pose.x + 0.05, pose.y, pose.theta + 0.02);
    let run = |p: &mut Particles| match stage {
        "predict" => prediction::predict(p, &pose, &moved, &cfg.odometry, 1, 1),
        "update" => {
            object_update::update_weights(p, pf.index(), &f.positions, &f.view, &cfg.update);
        }
        "ess" => {
            std::hint::black_box(p.effective_sample_size());
        }
        "estimate" => {
            std::hint::black_box(anchor_estimate::estimate_pose(p, &cfg.estimate, 1, 1));
        }
        "resample" => resampling::resample_systematic(p, 1, 1),
        other => {
            eprintln!("unknown stage `{other}`; expected one of {STAGES:?}");
            std::process::exit(2);
        }
    };
    let (mut wall, mut cpu) = (Vec::with_capacity(reps), 0.0);
    for _ in 0..reps.max(1) {
        let mut p = pf.particles().clone();
        let (c0, t0) = (process_cpu_ms(), Instant::now());
        run(&mut p);
        wall.push(t0.elapsed().as_secs_f64() * 1e3);
        cpu += process_cpu_ms() - c0;
    }
    wall.sort_by(f64::total_cmp);
    println!(
        "{stage:>10}: {:9.3} wall ms (median), {:9.3} CPU ms (mean) per call, {} calls",
        wall[wall.len() / 2],
        cpu / wall.len() as f64,
        wall.len()
    );
}

/// CPU time of the whole process (all threads), in milliseconds, summed over the per-thread
/// nanosecond counters of `/proc/self/task/*/schedstat`; 0 where `/proc` is missing. Threads
/// that exited earlier are not counted, which is harmless here: rayon's workers live on.
fn process_cpu_ms() -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return 0.0;
    };
    tasks
        .flatten()
        .filter_map(|t| std::fs::read_to_string(t.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .sum::<f64>()
        / 1e6
}
