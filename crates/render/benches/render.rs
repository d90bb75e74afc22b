//! Speed target: a 640×480 frame of a furnished room (10 objects + walls + floor) in under
//! 10 ms on one core. Measured with the built-in furniture and, when `../shared/data` is
//! present, with the real AWS small-house meshes (1–7 thousand triangles each).

use criterion::{Criterion, criterion_group, criterion_main};
use objloc_render::world::{builtin_room, furnished_room, room_viewpoint};
use objloc_render::{DepthCamera, NoiseModel, ScanConfig, render_frame, render_scan};
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;

fn real_room() -> Option<objloc_render::Scene> {
    let dir = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/meshes"
    ));
    if !dir.is_dir() {
        eprintln!("skipped real-mesh room: ../shared/data not present");
        return None;
    }
    let names = [
        "Sofa_01",
        "KitchenTable_01",
        "ChairA_01",
        "ChairA_01",
        "NightStand_01",
        "Trash_01",
        "Refrigerator_01",
        "Trash_01",
        "Bed_01",
        "ChairA_01",
    ];
    let models = names
        .iter()
        .map(|n| {
            Some((
                n.to_string(),
                Arc::new(objloc_mesh::load_mesh(&dir.join(format!("{n}.ply"))).ok()?),
            ))
        })
        .collect::<Option<Vec<_>>>()?;
    Some(furnished_room(&models))
}

fn bench(c: &mut Criterion) {
    let camera = DepthCamera::default();
    let pose = room_viewpoint();
    let noise = NoiseModel::default();
    let room = builtin_room();
    c.bench_function("frame_640x480_builtin_room", |b| {
        b.iter(|| render_frame(black_box(&room), &camera, pose, &noise, 7))
    });
    c.bench_function("frame_640x480_builtin_room_noiseless", |b| {
        b.iter(|| render_frame(black_box(&room), &camera, pose, &NoiseModel::noiseless(), 7))
    });
    c.bench_function("scan_360_builtin_room", |b| {
        b.iter(|| render_scan(black_box(&room), pose, &ScanConfig::default(), 7))
    });
    if let Some(real) = real_room() {
        let triangles: usize = real.objects.iter().map(|o| o.mesh.len()).sum();
        eprintln!("real-mesh room: {triangles} object triangles");
        c.bench_function("frame_640x480_real_mesh_room", |b| {
            b.iter(|| render_frame(black_box(&real), &camera, pose, &noise, 7))
        });
        c.bench_function("scan_360_real_mesh_room", |b| {
            b.iter(|| render_scan(black_box(&real), pose, &ScanConfig::default(), 7))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
