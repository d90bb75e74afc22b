//! Each stage of a filter step on its own, on the converged particles of the synthetic scene:
//! prediction, the three update models (position, class, glsor3d), systematic resampling, the
//! effective sample size and the anchor estimate (on the converged and on a uniform cloud),
//! swept over particles (10³–10⁶), map objects (5–5 000) and observations
//! per frame (1–10). Run: `cargo bench -p objloc-pf --bench stages`.

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use objloc_pf::synthetic_scene::{SyntheticScene, build_scene};
use objloc_pf::{
    Appearance, FilterConfig, ParticleFilter, Particles, anchor_estimate, object_update,
    prediction, resampling,
};
use std::hint::black_box;
use std::time::Duration;

/// The particles of a filter converged on `scene`, and the filter (for its index and config).
fn converged(scene: &SyntheticScene, particles: usize) -> ParticleFilter {
    let cfg = FilterConfig {
        particles,
        ..FilterConfig::default()
    };
    let mut pf = ParticleFilter::new(&scene.map, cfg, 1).expect("free space");
    // As many frames as the step benchmark warms up: fewer leave a million particles spread
    // over the map, where most die at the first observation and the update looks cheap.
    for f in scene.frames.iter().take(20) {
        pf.step(f.pose, &f.positions, &f.view);
    }
    pf
}

type Group<'a> = criterion::BenchmarkGroup<'a, criterion::measurement::WallTime>;

fn timed(g: &mut Group<'_>, particles: usize) {
    let t = if particles >= 1_000_000 { 3 } else { 1 };
    g.measurement_time(Duration::from_secs(t));
}

fn stages(c: &mut Criterion) {
    let mut g = c.benchmark_group("pf_stage");
    g.sample_size(10).warm_up_time(Duration::from_millis(300));
    let scene = build_scene(1_000, 3, 7);
    for particles in [1_000usize, 10_000, 100_000, 1_000_000] {
        timed(&mut g, particles);
        let pf = converged(&scene, particles);
        let cfg = *pf.config();
        let f = &scene.frames[20];
        let p0 = pf.particles().clone();
        let id = |s: &str| BenchmarkId::new(s, format!("{particles}p_1000o_3obs"));
        let (from, to) = (scene.frames[19].pose, f.pose);
        g.bench_function(id("predict"), |b| {
            b.iter_batched_ref(
                || p0.clone(),
                |p| prediction::predict(p, &from, &to, &cfg.odometry, 1, 1),
                BatchSize::LargeInput,
            )
        });
        for (name, app) in [
            ("update_position", &Appearance::None),
            ("update_class", &f.class),
            ("update_glsor3d", &f.view),
        ] {
            g.bench_function(id(name), |b| {
                b.iter_batched_ref(
                    || p0.clone(),
                    |p| {
                        object_update::update_weights(p, pf.index(), &f.positions, app, &cfg.update)
                    },
                    BatchSize::LargeInput,
                )
            });
        }
        g.bench_function(id("resample"), |b| {
            b.iter_batched_ref(
                || p0.clone(),
                |p| resampling::resample_systematic(p, 1, 1),
                BatchSize::LargeInput,
            )
        });
        g.bench_function(id("estimate"), |b| {
            b.iter(|| anchor_estimate::estimate_pose(black_box(&p0), &cfg.estimate, 1, 1))
        });
        // The estimate's other extreme: the uniform cloud of global localization, spread over
        // the whole map (a sparse grid for few particles, a large dense one for many).
        let spread = ParticleFilter::new(&scene.map, cfg, 2).expect("free space");
        g.bench_function(id("estimate_uniform"), |b| {
            b.iter(|| {
                anchor_estimate::estimate_pose(black_box(spread.particles()), &cfg.estimate, 1, 1)
            })
        });
        g.bench_function(id("effective_sample_size"), |b| {
            b.iter(|| black_box(&p0).effective_sample_size())
        });
    }
    g.measurement_time(Duration::from_secs(1));
    let update = |g: &mut Group<'_>, objects: usize, obs: usize| {
        let scene = build_scene(objects, obs, 7);
        let pf = converged(&scene, 2_000);
        let f = &scene.frames[20];
        let p0: Particles = pf.particles().clone();
        let cfg = *pf.config();
        g.bench_function(
            BenchmarkId::new("update_glsor3d", format!("2000p_{objects}o_{obs}obs")),
            |b| {
                b.iter_batched_ref(
                    || p0.clone(),
                    |p| {
                        object_update::update_weights(
                            p,
                            pf.index(),
                            &f.positions,
                            &f.view,
                            &cfg.update,
                        )
                    },
                    BatchSize::SmallInput,
                )
            },
        );
    };
    for objects in [5usize, 100, 5_000] {
        update(&mut g, objects, 3);
    }
    for obs in [1usize, 5, 10] {
        update(&mut g, 1_000, obs);
    }
    g.finish();
}

criterion_group!(benches, stages);
criterion_main!(benches);
