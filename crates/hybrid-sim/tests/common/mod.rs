//! The scene the hybrid tests share.

use objloc_core::Se2;
use objloc_hybrid::HybridMap;
use objloc_hybrid_sim::features::{
    FeatureConfig, FeatureObject, sample_feature_objects, wall_clutter,
};
use objloc_hybrid_sim::map_builder::{BuildConfig, build_hybrid_map};
use objloc_render::Scene;
use objloc_render::world::builtin_room;

/// The node poses of [`room`]'s map.
pub fn nodes() -> [Se2; 2] {
    [Se2::new(-1.3, 0.6, 0.0), Se2::new(1.5, 0.6, 0.3)]
}

/// The built-in furnished room, its feature objects (with wall clutter), the build settings
/// (one arc, 0–1) and a two-node hybrid map of it, all from seed 3.
pub fn room() -> (Scene, Vec<FeatureObject>, BuildConfig, HybridMap) {
    let scene = builtin_room();
    let mut objects = sample_feature_objects(&scene, &[], &FeatureConfig::default(), 3);
    objects.push(wall_clutter(&scene, 80, 3));
    let cfg = BuildConfig {
        arcs: Some(vec![(0, 1)]),
        ..BuildConfig::default()
    };
    let map = build_hybrid_map(&scene, &nodes(), &objects, &cfg, 3);
    (scene, objects, cfg, map)
}
