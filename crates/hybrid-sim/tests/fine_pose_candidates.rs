//! The fine pose over candidate nodes (objloc-scanmatch's pooled SSM) on rendered horizontal
//! depth maps: tracing does not change the result, and the samples settle in the right node.

use objloc_core::Se2;
use objloc_core::rng::stream;
use objloc_hybrid::stereo::StereoConfig;
use objloc_hybrid_sim::stereo_depth_map::horizontal_depth_map;
use objloc_render::Scene;
use objloc_scanmatch::stochastic_scan_matching::{SsmConfig, StochasticScanMatching};

#[test]
fn fine_pose_is_traced_faithfully_and_finds_the_right_node() {
    let mut scene = Scene::room(7.0, 4.0, 2.5);
    scene
        .walls
        .push(objloc_render::Wall::new(vec![[1.0, -2.0], [1.0, 0.5]], 2.5));
    let stereo = StereoConfig::default();
    let (node_a, node_b, robot) = (
        Se2::new(-2.0, 0.0, 0.0),
        Se2::new(2.2, 1.0, 1.0),
        Se2::new(-1.6, 0.3, 0.4),
    );
    let map_a = horizontal_depth_map(&scene, node_a, &stereo, 1);
    let map_b = horizontal_depth_map(&scene, node_b, &stereo, 2);
    let current = horizontal_depth_map(&scene, robot, &stereo, 3);
    let truth = node_a.between(&robot);
    let coarse_a = Se2::new(truth.x + 0.08, truth.y - 0.05, truth.theta + 0.04);
    let coarse_b = node_b.between(&robot);
    let cands = [(&map_a, coarse_a), (&map_b, coarse_b)];
    for cfg in [SsmConfig::tuned(), SsmConfig::paper()] {
        let ssm = StochasticScanMatching { config: cfg };
        let (traced, sets) = ssm
            .trace_candidates(&cands, &current, &mut stream(5, &[1]))
            .unwrap();
        let plain = ssm
            .align_candidates(&cands, &current, &mut stream(5, &[1]))
            .unwrap();
        assert_eq!(traced, plain, "tracing draws the same numbers");
        assert_eq!(sets.len(), plain.result.iterations + 1);
        assert_eq!(sets[0].poses.len(), 2 * cfg.n_samples);
    }
    let best = StochasticScanMatching {
        config: SsmConfig::tuned(),
    }
    .align_candidates(&cands, &current, &mut stream(5, &[1]))
    .unwrap();
    assert_eq!(best.node, 0, "node A is the one the robot is in");
    assert!(
        best.result.pose.distance(&truth) < 0.05 && best.result.pose.heading_error(&truth) < 0.02,
        "{:?} vs {truth:?}",
        best.result.pose
    );
}
