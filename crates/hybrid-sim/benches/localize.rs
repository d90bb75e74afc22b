//! Cost of one hybrid-map localization in the home environment (Sec. 5.1): the whole
//! `localize`, and the fine pose alone (SSM over all candidate nodes) per SSM preset.
//!
//! Run: `cargo bench -p objloc-hybrid --bench localize`.

use criterion::{Criterion, criterion_group, criterion_main};
use objloc_core::Se2;
use objloc_core::rng::stream;
use objloc_hybrid::localize::{LocalizeConfig, SsmPreset, localize};
use objloc_hybrid_sim::environments::home;
use objloc_hybrid_sim::features::{FeatureConfig, sample_feature_objects, wall_clutter};
use objloc_hybrid_sim::map_builder::{BuildConfig, build_hybrid_map};
use objloc_hybrid_sim::observe;
use objloc_scanmatch::{DepthMap360, StochasticScanMatching};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let w = home();
    let mut objects = sample_feature_objects(&w.scene, &w.landmarks, &FeatureConfig::default(), 1);
    objects.push(wall_clutter(&w.scene, 200, 1));
    let build = BuildConfig {
        arcs: Some(w.arcs.clone()),
        ..BuildConfig::default()
    };
    let map = build_hybrid_map(&w.scene, &w.node_poses, &objects, &build, 1);
    // Between nodes 2 and 3 (indices 1, 2): four candidate nodes.
    let obs = observe(
        &w.scene,
        &objects,
        Se2::new(5.0, 2.6, 0.9),
        &build.sensor,
        7,
    );
    for preset in [SsmPreset::Tuned, SsmPreset::Fast, SsmPreset::Paper] {
        let cfg = LocalizeConfig::with_preset(preset);
        let r = localize(&map, &obs, &cfg, 3).expect("localizes");
        let refs: Vec<(&DepthMap360, Se2)> = r
            .candidates
            .iter()
            .filter_map(|k| Some((&map.nodes[k.node].depth_map, k.coarse?.pose)))
            .collect();
        eprintln!(
            "{preset:?}: {} candidates in the fine pose, {} iterations",
            refs.len(),
            r.iterations
        );
        let ssm = StochasticScanMatching { config: cfg.ssm };
        c.bench_function(&format!("fine_pose_all_candidates_{preset:?}"), |b| {
            b.iter(|| {
                let mut rng = stream(3, &[9, 2]);
                black_box(ssm.align_candidates(&refs, &obs.depth_map, &mut rng))
            })
        });
        c.bench_function(&format!("localize_{preset:?}"), |b| {
            b.iter(|| black_box(localize(&map, &obs, &cfg, 3)))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
