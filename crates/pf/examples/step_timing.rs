//! Times filter steps on the synthetic scene and says what each step did (recovery injections,
//! resampling), for profiling: `cargo run --release -p objloc-pf --example step_timing --
//! PARTICLES OBJECTS OBSERVATIONS STEPS`.

use objloc_pf::synthetic_scene::build_scene;
use objloc_pf::{FilterConfig, ParticleFilter};
use std::time::Instant;

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("arguments are counts"))
        .collect();
    let [particles, objects, obs, steps] = args[..] else {
        eprintln!("usage: step_timing PARTICLES OBJECTS OBSERVATIONS STEPS");
        std::process::exit(2);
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
    stages(&pf, &scene.frames[0]);
    times.sort_by(f64::total_cmp);
    if !times.is_empty() {
        println!(
            "median {:.3} ms over {} steps",
            times[times.len() / 2],
            times.len()
        );
    }
}

/// CPU milliseconds per call of each stage, on copies of the filter's particles.
fn stages(pf: &ParticleFilter, f: &objloc_pf::synthetic_scene::SceneFrame) {
    use objloc_pf::{anchor_estimate, object_update, prediction, resampling};
    let reps = (2_000_000 / pf.particles().len()).clamp(3, 2000);
    let cfg = *pf.config();
    let mut p = pf.particles().clone();
    let mut time = |name: &str, f: &mut dyn FnMut(&mut objloc_pf::Particles)| {
        let t0 = process_cpu_ms().unwrap_or(0.0);
        for _ in 0..reps {
            f(&mut p);
        }
        let t1 = process_cpu_ms().unwrap_or(0.0);
        println!(
            "{name:>10}: {:8.3} CPU ms per call",
            (t1 - t0) / reps as f64
        );
    };
    let pose = f.pose;
    time("predict", &mut |p| {
        prediction::predict(p, &pose, &pose, &cfg.odometry, 1, 1)
    });
    time("update", &mut |p| {
        object_update::update_weights(p, pf.index(), &f.positions, &f.view, &cfg.update);
    });
    time("estimate", &mut |p| {
        std::hint::black_box(anchor_estimate::estimate_pose(p, &cfg.estimate, 1, 1));
    });
    time("resample", &mut |p| {
        resampling::resample_systematic(p, 1, 1)
    });
}

/// CPU time of the whole process (all threads), in milliseconds, from `/proc/self/stat`
/// (10 ms resolution: time many repetitions). `None` where `/proc` is missing.
fn process_cpu_ms() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks * 10.0)
}
