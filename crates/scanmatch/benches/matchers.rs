//! Cost of one alignment per matcher, on a real consecutive pair of the Intel log when
//! `../shared/data` is present, else on a simulated room scan pair.
//!
//! Run: `cargo bench -p objloc-scanmatch --bench matchers`.

use criterion::{Criterion, criterion_group, criterion_main};
use objloc_core::Se2;
use objloc_core::rng::stream;
use objloc_scanmatch::benchmark::{Method, scans_of};
use objloc_scanmatch::{CarmenOptions, Scan, read_carmen};
use std::hint::black_box;
use std::path::Path;

/// A rectangular 8 × 5 m room seen by a 180-beam, 180° scanner from `pose`.
fn room_scan(pose: Se2) -> Scan {
    let (hx, hy) = (4.0, 2.5);
    let points = (0..180)
        .filter_map(|b| {
            let a = pose.theta + (-90.0 + b as f64).to_radians();
            let (dx, dy) = (a.cos(), a.sin());
            let tx = if dx > 0.0 {
                (hx - pose.x) / dx
            } else if dx < 0.0 {
                (-hx - pose.x) / dx
            } else {
                f64::INFINITY
            };
            let ty = if dy > 0.0 {
                (hy - pose.y) / dy
            } else if dy < 0.0 {
                (-hy - pose.y) / dy
            } else {
                f64::INFINITY
            };
            let r = tx.min(ty);
            r.is_finite().then(|| {
                pose.inverse()
                    .transform_point([pose.x + r * dx, pose.y + r * dy])
            })
        })
        .collect();
    Scan::new(points)
}

/// (reference, current, reference relative pose, start) for the benchmark.
fn pair() -> (Scan, Scan, Se2, String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/laser/intel-corrected.log.gz");
    if let Ok(log) = read_carmen(&path, &CarmenOptions::default()) {
        let (scans, poses) = scans_of(&log);
        let (i, j) = (400, 401);
        return (
            scans[i].clone(),
            scans[j].clone(),
            poses[i].between(&poses[j]),
            "intel 400-401".into(),
        );
    }
    eprintln!("../shared/data not present: benchmarking a simulated room pair");
    let (a, b) = (Se2::new(0.3, 0.2, 0.1), Se2::new(0.5, 0.1, 0.25));
    (
        room_scan(a),
        room_scan(b),
        a.between(&b),
        "simulated room".into(),
    )
}

fn bench(c: &mut Criterion) {
    let (reference, current, truth, what) = pair();
    // A start 0.3 m and 30° off, inside the Table 4 window.
    let start = truth * Se2::new(0.3, -0.3, 30f64.to_radians());
    let mut group = c.benchmark_group(format!("align ({what}, start 0.42 m / 30° off)"));
    group.sample_size(20);
    for method in [
        Method::Ssm,
        Method::SsmTuned,
        Method::IcpPointToPoint,
        Method::IcpPointToLine,
        Method::CorrelativeIcp,
    ] {
        let matcher = method.matcher();
        group.bench_function(method.name(), |b| {
            let mut rng = stream(7, &[9]);
            b.iter(|| black_box(matcher.align(&reference, &current, start, &mut rng)));
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
