//! CPU time (not wall time) per call of the two benchmarked operations, read from
//! /proc/self/stat, so that the figure does not depend on how loaded a shared machine is.
//! Linux only. Run: `cargo run --release -p objloc-pvhk --example cpu_time`.

use objloc_pvhk::synthetic::{SyntheticCamera, SyntheticObject};
use objloc_pvhk::{
    DistanceConfig, MeshConfig, ModelLibrary, PvhkConfig, build_model, compute_descriptor,
};
use std::hint::black_box;
use std::time::Instant;

/// User + system CPU seconds of this process.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = stat.rsplit_once(')').map_or("", |r| r.1);
    let f: Vec<f64> = rest
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    // rest starts at field 3 (state, not numeric, skipped by the parse filter): utime = field 14.
    f.get(10).copied().unwrap_or(0.0) / 100.0 + f.get(11).copied().unwrap_or(0.0) / 100.0
}

fn measure(label: &str, reps: usize, mut f: impl FnMut()) {
    let (c0, t0) = (cpu_seconds(), Instant::now());
    for _ in 0..reps {
        f();
    }
    let (cpu, wall) = (cpu_seconds() - c0, t0.elapsed().as_secs_f64());
    println!(
        "{label:>48}: {:7.3} ms CPU, {:7.3} ms wall per call",
        cpu * 1e3 / reps as f64,
        wall * 1e3 / reps as f64
    );
}

fn main() {
    let cam = SyntheticCamera {
        width: 640,
        height: 480,
        focal: 525.0,
        ..SyntheticCamera::default()
    };
    let cloud = cam.render(&SyntheticObject::chair(), 0.6);
    let full = PvhkConfig {
        mesh: MeshConfig {
            max_vertices: None,
            ..Default::default()
        },
        ..Default::default()
    };
    let cfg = PvhkConfig::default();
    measure(
        "descriptor 640×480 chair, 20k vertices, full res",
        20,
        || drop(black_box(compute_descriptor(&cloud, &full))),
    );
    measure("descriptor 640×480 chair, default decimation", 100, || {
        drop(black_box(compute_descriptor(&cloud, &cfg)))
    });
    let small = SyntheticCamera {
        width: 160,
        height: 120,
        focal: 131.25,
        ..SyntheticCamera::default()
    };
    let objects = [
        SyntheticObject::chair(),
        SyntheticObject::table(),
        SyntheticObject::cuboid(0.8, 0.4, 0.5),
        SyntheticObject::cuboid(0.45, 0.45, 0.6),
        SyntheticObject::cylinder(0.15, 0.6),
    ];
    let models = objects
        .iter()
        .enumerate()
        .map(|(c, obj)| {
            let views: Vec<(f64, _)> = (0..360)
                .map(|k| {
                    (
                        (k as f64).to_radians(),
                        small.render(obj, (k as f64).to_radians()),
                    )
                })
                .collect();
            build_model(
                &format!("class{c}"),
                1,
                &views,
                &cfg,
                &DistanceConfig::default(),
            )
            .expect("model")
        })
        .collect();
    let lib = ModelLibrary::new(models).expect("library");
    let query = compute_descriptor(
        &SyntheticCamera {
            distance: 1.8,
            ..small
        }
        .render(&SyntheticObject::chair(), 1.1),
        &cfg,
    )
    .expect("query");
    measure("one descriptor vs 5 × 360 views", 300, || {
        drop(black_box(lib.likelihoods(&query)))
    });
}
