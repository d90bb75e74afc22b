//! Building a hybrid map in simulation (Sec. 3 and 5.1.1 of the hybrid-map paper): the robot
//! is brought to each node, perceives from its origin, registers as members of the node's
//! object location map the objects inside the node boundary (a 3.5 m circle) with the
//! features it saw of them (the supervised training of the paper), keeps its horizontal depth
//! map, and aligns each pair of neighbouring nodes by SSM seeded with odometry.
//!
//! Neighbours (arcs) are given, or else every pair of nodes within one boundary radius of
//! each other that see each other's centre (the condition of Fig. 5).

use crate::features::{DESCRIPTOR_DIM, FeatureObject};
use crate::observe::{SensorConfig, observe};
use crate::stereo_depth_map::horizontal_depth_map;
use objloc_core::Se2;
use objloc_core::rng::{label, splitmix64, stream};
use objloc_hybrid::localize::SsmPreset;
use objloc_hybrid::node::{ModelFeature, Node, NodeObject, mean_point};
use objloc_hybrid::node_alignment::{NodeOdometryNoise, align_nodes};
use objloc_hybrid::topological_map::{HybridMap, MAP_FORMAT_VERSION, MapArc};
use objloc_render::Scene;
use objloc_scanmatch::stochastic_scan_matching::SsmConfig;
use std::collections::BTreeMap;

/// Parameters of [`build_hybrid_map`].
#[derive(Debug, Clone, PartialEq)]
pub struct BuildConfig {
    /// The robot's perception.
    pub sensor: SensorConfig,
    /// Node boundary radius (metres; 3.5 in the paper).
    pub node_radius_m: f64,
    /// Fewest features seen of an object for it to join a node.
    pub min_object_features: usize,
    /// Arcs as node index pairs; `None` for the automatic rule.
    pub arcs: Option<Vec<(usize, usize)>>,
    /// Odometry error between nodes.
    pub odometry: NodeOdometryNoise,
    /// SSM of the node alignment.
    pub ssm: SsmConfig,
}

impl Default for BuildConfig {
    fn default() -> Self {
        BuildConfig {
            sensor: SensorConfig::default(),
            node_radius_m: 3.5,
            min_object_features: 8,
            arcs: None,
            odometry: NodeOdometryNoise::default(),
            ssm: SsmPreset::Tuned.config(),
        }
    }
}

/// The seed of everything perceived at node `k`.
#[must_use]
pub fn node_seed(seed: u64, k: usize) -> u64 {
    splitmix64(seed ^ splitmix64(0x4e4f_4445 + k as u64))
}

/// One node from what the robot perceives at `pose`.
fn build_node(
    scene: &Scene,
    objects: &[FeatureObject],
    pose: Se2,
    k: usize,
    cfg: &BuildConfig,
    seed: u64,
) -> Node {
    let obs = observe(scene, objects, pose, &cfg.sensor, node_seed(seed, k));
    let mut by_object: BTreeMap<u16, Vec<ModelFeature>> = BTreeMap::new();
    for f in obs.features.into_iter().filter(|f| f.truth.0 != 0) {
        by_object.entry(f.truth.0).or_default().push(ModelFeature {
            descriptor: f.descriptor,
            point: f.point,
        });
    }
    let class_of = |id: u16| {
        objects
            .iter()
            .find(|o| o.instance == id)
            .map_or_else(String::new, |o| o.class.clone())
    };
    let members = by_object
        .into_iter()
        .filter(|(_, fs)| fs.len() >= cfg.min_object_features)
        .filter(|(_, fs)| {
            let c = mean_point(fs.iter().map(|f| f.point));
            c[0].hypot(c[1]) <= cfg.node_radius_m
        })
        .map(|(id, features)| NodeObject {
            id: u32::from(id),
            class: class_of(id),
            features,
        })
        .collect();
    Node {
        id: k as u32,
        name: format!("node {}", k + 1),
        world_pose: pose,
        aligned_pose: pose,
        depth_map: obs.depth_map,
        objects: members,
    }
}

/// The automatic arcs: node pairs within one radius that see each other's centre.
fn automatic_arcs(scene: &Scene, poses: &[Se2], cfg: &BuildConfig) -> Vec<(usize, usize)> {
    let exact = objloc_hybrid::stereo::StereoConfig {
        max_range_m: f64::INFINITY,
        min_range_m: 0.0,
        ..cfg.sensor.stereo.noiseless()
    };
    let maps: Vec<_> = poses
        .iter()
        .map(|p| horizontal_depth_map(scene, *p, &exact, 0))
        .collect();
    let mut arcs = Vec::new();
    for a in 0..poses.len() {
        for b in (a + 1)..poses.len() {
            let rel = poses[a].between(&poses[b]);
            let d = rel.x.hypot(rel.y);
            let bin = objloc_scanmatch::depth_map::bin_of(rel.y.atan2(rel.x));
            let clear = (0..3).all(|o| maps[a].get(bin + 359 + o).is_none_or(|r| r > d - 0.1));
            if d <= cfg.node_radius_m && clear {
                arcs.push((a, b));
            }
        }
    }
    arcs
}

/// Builds the hybrid map of `scene` with nodes at `node_poses` (world) and the landmark
/// features `feature_objects` (instance 0 is background clutter, seen but never registered).
#[must_use]
pub fn build_hybrid_map(
    scene: &Scene,
    node_poses: &[Se2],
    feature_objects: &[FeatureObject],
    cfg: &BuildConfig,
    seed: u64,
) -> HybridMap {
    let nodes: Vec<Node> = node_poses
        .iter()
        .enumerate()
        .map(|(k, p)| build_node(scene, feature_objects, *p, k, cfg, seed))
        .collect();
    let pairs = cfg
        .arcs
        .clone()
        .unwrap_or_else(|| automatic_arcs(scene, node_poses, cfg));
    let arcs = pairs
        .into_iter()
        .filter(|&(a, b)| a < nodes.len() && b < nodes.len() && a != b)
        .map(|(a, b)| {
            let mut rng = stream(seed, &[label::MATCHER, 3, a as u64, b as u64]);
            let odometry = cfg
                .odometry
                .measure(node_poses[a].between(&node_poses[b]), &mut rng);
            let aligned = align_nodes(
                &nodes[a].depth_map,
                &nodes[b].depth_map,
                odometry,
                &cfg.ssm,
                &mut rng,
            );
            MapArc {
                from: a,
                to: b,
                distance_m: aligned.pose.x.hypot(aligned.pose.y),
                transform: aligned.pose,
            }
        })
        .collect();
    let mut map = HybridMap {
        version: MAP_FORMAT_VERSION,
        descriptor_dim: DESCRIPTOR_DIM,
        node_radius_m: cfg.node_radius_m,
        nodes,
        arcs,
    };
    map.chain_alignment(0);
    map
}
