//! End-to-end: build a hybrid map of a furnished room in simulation and localize in it.

use objloc_core::Se2;
use objloc_hybrid::{LocalizeConfig, localize};
use objloc_hybrid_sim::observe;

mod common;

#[test]
fn a_robot_in_a_small_home_lands_on_the_right_node_within_a_decimetre() {
    let (scene, objects, cfg, map) = common::room();
    let nodes = common::nodes();
    assert_eq!(map.nodes.len(), 2);
    assert!(
        map.nodes.iter().all(|n| n.objects.len() >= 2),
        "objects per node: {:?}",
        map.nodes
            .iter()
            .map(|n| n.objects.len())
            .collect::<Vec<_>>()
    );
    // The arc transform is the relative node pose, within a few centimetres and a degree.
    let truth = nodes[0].between(&nodes[1]);
    assert!(
        map.arcs[0].transform.distance(&truth) < 0.05
            && map.arcs[0].transform.heading_error(&truth) < 0.02,
        "{:?}",
        map.arcs[0]
    );
    let robot = Se2::new(-1.0, 0.1, 2.0);
    let obs = observe(&scene, &objects, robot, &cfg.sensor, 17);
    assert!(obs.features.len() > 50);
    let r = localize(&map, &obs, &LocalizeConfig::default(), 17).expect("localizes");
    assert_eq!(r.node, 0, "{r:?}");
    let rel = nodes[0].between(&robot);
    assert!(
        r.pose_in_node.distance(&rel) < 0.1,
        "{:?} vs {rel:?}",
        r.pose_in_node
    );
    assert!(
        r.pose_in_world.distance(&robot) < 0.1
            && r.pose_in_world.heading_error(&robot) < 2f64.to_radians()
    );
    assert!(!r.fell_back && r.confidence > 0.5);
    // Serializes for the CLI.
    let json = serde_json::to_string(&r).unwrap();
    assert!(json.contains("\"fell_back\":false") && json.contains("candidates"));
}
