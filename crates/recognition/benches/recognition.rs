//! Speed of the recognition pipeline per view: render one partial view of a built-in chair and
//! describe it (640×480 and 320×240, with and without PVHK's decimation to ≤ 6000 vertices),
//! and recognise one descriptor against the default 7-class library (3 range bands, 5°).
//! Run: `cargo bench -p objloc-recognition --bench recognition`.

use criterion::{Criterion, criterion_group, criterion_main};
use objloc_pvhk::{PvhkConfig, compute_descriptor};
use objloc_recognition::{
    ModelBuildConfig, ObjectSource, SensorConfig, ViewPose, ViewSampler, build_library,
    recognize_descriptor,
};
use std::hint::black_box;
use std::sync::Arc;

fn per_view(c: &mut Criterion) {
    let chair = ObjectSource::builtin("chair_a").unwrap();
    let pose = ViewPose {
        view_angle: 0.7,
        range_m: 2.0,
        height_m: 0.8,
    };
    let pvhk = PvhkConfig::default();
    let mut g = c.benchmark_group("view");
    g.sample_size(20);
    for scale in [1.0, 0.5] {
        let sensor = SensorConfig {
            resolution_scale: scale,
            ..SensorConfig::default()
        };
        let mut sampler = ViewSampler::new(Arc::clone(&chair.mesh), &sensor).unwrap();
        let name = format!("{}x{}", (640.0 * scale) as u32, (480.0 * scale) as u32);
        g.bench_function(format!("render_{name}"), |b| {
            b.iter(|| sampler.render(black_box(pose), 7).unwrap())
        });
        let view = sampler.render(pose, 7).unwrap();
        g.bench_function(format!("describe_{name}"), |b| {
            b.iter(|| compute_descriptor(black_box(&view.cloud), &pvhk).unwrap())
        });
        // Without PVHK's default decimation to ≤ 6000 vertices: the cost DESIGN.md compares.
        let full = PvhkConfig {
            mesh: objloc_pvhk::MeshConfig {
                max_vertices: None,
                ..pvhk.mesh.clone()
            },
            ..pvhk.clone()
        };
        g.bench_function(format!("describe_{name}_undecimated"), |b| {
            b.iter(|| compute_descriptor(black_box(&view.cloud), &full).unwrap())
        });
    }
    g.finish();
}

fn classify(c: &mut Criterion) {
    let sources = ObjectSource::all_builtins().unwrap();
    let cfg = ModelBuildConfig {
        step_deg: 5.0,
        sensor: SensorConfig {
            resolution_scale: 0.5,
            ..SensorConfig::default()
        },
        lambda_rule: objloc_pvhk::LambdaRule::NeighbourViews,
        ..ModelBuildConfig::default()
    };
    let lib = build_library(&sources, &cfg, &objloc_core::progress::Silent)
        .unwrap()
        .library;
    let d = lib.models()[0].views[3].descriptor.clone();
    c.bench_function("recognize_descriptor_7_classes_5deg", |b| {
        b.iter(|| recognize_descriptor(&lib, black_box(&d), None).unwrap())
    });
}

criterion_group!(benches, per_view, classify);
criterion_main!(benches);
