//! One full filter step (predict + update + estimate + resample) swept over particle counts,
//! map sizes and observations per frame.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use objloc_core::Se2;
use objloc_core::object_map::{Bounds, MAP_VERSION, MapObject, ObjectMap};
use objloc_core::rng::stream;
use objloc_pf::{Appearance, FilterConfig, ParticleFilter};
use rand::RngExt;

fn map(objects: usize) -> ObjectMap {
    let side = (objects as f64).sqrt() * 3.0;
    let mut rng = stream(1, &[]);
    let objects = (0..objects)
        .map(|i| MapObject {
            id: i as u32,
            class: format!("c{}", i % 5),
            x: rng.random::<f64>() * side,
            y: rng.random::<f64>() * side,
            theta: 0.0,
            radius: None,
        })
        .collect();
    ObjectMap {
        version: MAP_VERSION,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [side, side],
        },
        free_space: None,
        objects,
    }
}

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("pf_step_position");
    g.sample_size(10);
    for (particles, objects) in [
        (2_000usize, 5usize),
        (2_000, 1_000),
        (100_000, 1_000),
        (1_000_000, 1_000),
    ] {
        let m = map(objects);
        let cfg = FilterConfig {
            particles,
            ..FilterConfig::default()
        };
        let mut pf = ParticleFilter::new(&m, cfg, 1).unwrap();
        let obs = [[1.5, 0.2], [2.5, -0.4], [3.0, 0.8]];
        let mut x = 0.0;
        g.bench_with_input(
            BenchmarkId::from_parameter(format!("{particles}p_{objects}o_3obs")),
            &particles,
            |b, _| {
                b.iter(|| {
                    x += 0.1;
                    pf.step(Se2::new(x, 0.0, 0.0), &obs, &Appearance::None)
                });
            },
        );
    }
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
