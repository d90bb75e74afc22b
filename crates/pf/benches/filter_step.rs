//! One full filter step (predict + `glsor3d` update + resample + estimate + recovery) on the
//! synthetic scene, swept over particle counts, map sizes and observations per frame.
//! Run: `cargo bench -p objloc-pf --bench filter_step`. The targets of issue #8: 1 000 000
//! particles, 1 000 objects, 3 observations < 100 ms; 2 000 particles < 0.5 ms.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use objloc_pf::synthetic_scene::{SyntheticScene, build_scene};
use objloc_pf::{FilterConfig, ParticleFilter};
use std::time::Duration;

/// A filter on `scene` that always resamples (the worst case of a step), driven through
/// `warmup` frames so that it has converged.
fn warm_filter(scene: &SyntheticScene, particles: usize, warmup: usize) -> ParticleFilter {
    let cfg = FilterConfig {
        particles,
        resample_threshold: 1.0,
        ..FilterConfig::default()
    };
    let mut pf = ParticleFilter::new(&scene.map, cfg, 1).expect("the scene has free space");
    for f in scene.frames.iter().cycle().take(warmup) {
        pf.step(f.pose, &f.positions, &f.view);
    }
    pf
}

fn bench_step(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    particles: usize,
    objects: usize,
    obs: usize,
) {
    let scene = build_scene(objects, obs, 7);
    let mut pf = warm_filter(&scene, particles, 20);
    let mut frames = scene.frames.iter().cycle().skip(20);
    g.bench_function(
        BenchmarkId::from_parameter(format!("{particles}p_{objects}o_{obs}obs")),
        |b| {
            b.iter(|| {
                let f = frames.next().expect("cycle");
                pf.step(f.pose, &f.positions, &f.view)
            });
        },
    );
}

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("pf_step_glsor3d");
    g.sample_size(10).warm_up_time(Duration::from_millis(500));
    for particles in [1_000usize, 2_000, 10_000, 100_000] {
        g.measurement_time(Duration::from_secs(2));
        bench_step(&mut g, particles, 1_000, 3);
    }
    g.measurement_time(Duration::from_secs(4));
    bench_step(&mut g, 1_000_000, 1_000, 3);
    g.measurement_time(Duration::from_secs(2));
    for objects in [5usize, 100, 5_000] {
        bench_step(&mut g, 2_000, objects, 3);
    }
    for obs in [1usize, 5, 10] {
        bench_step(&mut g, 2_000, 1_000, obs);
    }
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
