//! Speed targets of issue #4: one descriptor from a ~20 000-vertex partial view (< 15 ms), and
//! one descriptor against a 5 classes × 360 views library (< 2 ms). Single-threaded.
//! Run: `cargo bench -p objloc-pvhk --bench pvhk`.
//!
//! **The 20 000-vertex target is met by the default decimation only.** At full resolution
//! (20 567 vertices) the CPU time per descriptor, measured on the loaded 2-core machine, went
//! 72 → 52 ms with the grid nested-dissection order (factorisation 41 → 15 ms). What remains:
//! meshing 6.5, boundary 0.8, Laplacian 3 + ordering 1.5, factorisation 15, and the 11
//! implicit-Euler solves the stopping rule needs at Δt = 0.01·area, 2 ms each: the solves alone
//! exceed 15 ms. Fewer, longer steps change the descriptor (and every stored model). The
//! decimated default (stride 2, ~5 100 vertices: 9.4 ms quiet, 12.5 ms CPU loaded) costs no
//! class accuracy: `recognition_eval --set builtin --scale 1.0 --views 60 --no-lambda --bands
//! 2.1 --ranges 1.8,2.4` gave 0.898 decimated against 0.860 at full resolution (7 classes,
//! 420 views), median view error 6.8° / 4.8° (2.8° / 3.0° modulo symmetry).
//! `pairwise` is the reference path the library scan must equal bit for bit.

use criterion::{Criterion, criterion_group, criterion_main};
use objloc_pvhk::distance::{MhdScratch, mhd_values_with};
use objloc_pvhk::synthetic::{SyntheticCamera, SyntheticObject, benchmark_library};
use objloc_pvhk::{PvhkConfig, compute_descriptor};
use std::hint::black_box;

fn descriptor(c: &mut Criterion) {
    // A chair filling a 640×480 Kinect frame at 2 m: 20 567 vertices at full resolution.
    let cam = SyntheticCamera {
        width: 640,
        height: 480,
        focal: 525.0,
        ..SyntheticCamera::default()
    };
    let cloud = cam.render(&SyntheticObject::chair(), 0.6);
    let full = PvhkConfig {
        mesh: objloc_pvhk::MeshConfig {
            max_vertices: None,
            ..Default::default()
        },
        ..Default::default()
    };
    let default = PvhkConfig::default();
    let mut g = c.benchmark_group("descriptor");
    g.sample_size(20);
    g.bench_function("chair_640x480_20k_vertices_full_resolution", |b| {
        b.iter(|| compute_descriptor(black_box(&cloud), &full).unwrap())
    });
    g.bench_function("chair_640x480_default_decimation", |b| {
        b.iter(|| compute_descriptor(black_box(&cloud), &default).unwrap())
    });
    let small = SyntheticCamera::default().render(&SyntheticObject::chair(), 0.6);
    g.bench_function("chair_320x240_5k_vertices", |b| {
        b.iter(|| compute_descriptor(black_box(&small), &default).unwrap())
    });
    g.finish();
}

fn library(c: &mut Criterion) {
    let (lib, query) = benchmark_library(&PvhkConfig::default()).unwrap();
    let mut g = c.benchmark_group("library");
    g.bench_function("one_descriptor_vs_5x360_views", |b| {
        b.iter(|| lib.likelihoods(black_box(&query)).unwrap())
    });
    // The same ρ one stored view at a time (the reference path the interleaved scan equals).
    let mut scratch = MhdScratch::default();
    g.bench_function("one_descriptor_vs_5x360_views_pairwise", |b| {
        b.iter(|| {
            lib.models()
                .iter()
                .flat_map(|m| m.views.iter().map(move |v| (m, v)))
                .map(|(m, v)| {
                    mhd_values_with(
                        black_box(&query.values),
                        &v.descriptor.values,
                        &m.distance,
                        f64::INFINITY,
                        &mut scratch,
                    )
                })
                .sum::<f64>()
        })
    });
    let table = lib.likelihoods(&query).unwrap();
    g.bench_function("lookup_2000_particles", |b| {
        b.iter(|| {
            (0..2000)
                .map(|i| table.log_likelihood(i % 5, i as f64 * 0.0031))
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(benches, descriptor, library);
criterion_main!(benches);
