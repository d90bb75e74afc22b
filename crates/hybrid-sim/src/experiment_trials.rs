//! The test positions of an experiment (Sec. 5.1.2, 5.2): random free places with random
//! headings, the dynamic scene at each (people as 1.75 m cylinders, landmarks removed), the
//! observation, and the localization with its errors.

use crate::environments::HybridWorld;
use crate::experiment::HybridExperimentConfig;
use crate::features::FeatureObject;
use crate::map_builder::BuildConfig;
use crate::observe::observe;
use nalgebra::Point3;
use objloc_core::Se2;
use objloc_core::rng::{Rng, label, splitmix64, stream};
use objloc_hybrid::observation::Observation;
use objloc_hybrid::topological_map::HybridMap;
use objloc_localizer::{Localizer, LocalizerConfig, LocalizerError, MapBundle};
use objloc_mesh::furniture::primitives;
use objloc_render::{Scene, SceneObject};
use rand::RngExt;
use serde::Serialize;
use std::f64::consts::PI;
use std::sync::Arc;
use std::time::Instant;

/// One test position and its outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialRecord {
    /// The true robot pose (world).
    pub truth: Se2,
    /// The chosen node, `None` when localization failed.
    pub node: Option<usize>,
    /// The estimate (world).
    pub estimate: Option<Se2>,
    /// Error in the chosen node's frame: x, y (mm), θ (deg).
    pub error: [f64; 3],
    /// Whether the chosen node's boundary contains the robot.
    pub correct_node: bool,
    /// Whether the coarse-pose fallback was used.
    pub fell_back: bool,
    /// Eq. 28.
    pub confidence: f64,
    /// Wall time of `localize` (ms) and of its stages.
    pub ms: f64,
    /// Recognition, coarse, fine (ms).
    pub stage_ms: [f64; 3],
    /// Number of candidate nodes.
    pub candidates: usize,
    /// SSM iterations.
    pub iterations: usize,
}

/// Footprints (world AABBs, metres) of the scene's objects.
fn footprints(scene: &Scene) -> Vec<[f64; 4]> {
    scene
        .objects
        .iter()
        .map(|o| {
            let mut b = [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ];
            for c in o.mesh.bounding_box().corners() {
                let p = o.pose * Point3::from(c);
                b = [b[0].min(p.x), b[1].min(p.y), b[2].max(p.x), b[3].max(p.y)];
            }
            b
        })
        .collect()
}

fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy).max(1e-12))
        .clamp(0.0, 1.0);
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// Whether a disc of radius `margin` at `p` is clear of walls and object footprints.
fn is_free(scene: &Scene, boxes: &[[f64; 4]], p: [f64; 2], margin: f64) -> bool {
    let walls_clear = scene.walls.iter().all(|w| {
        w.polyline
            .windows(2)
            .all(|s| segment_distance(p, s[0], s[1]) > margin)
    });
    let boxes_clear = boxes.iter().all(|b| {
        p[0] < b[0] - margin || p[0] > b[2] + margin || p[1] < b[1] - margin || p[1] > b[3] + margin
    });
    walls_clear && boxes_clear
}

/// A uniformly random free place in the bounds (up to 1000 draws).
fn free_place(w: &HybridWorld, boxes: &[[f64; 4]], margin: f64, rng: &mut Rng) -> [f64; 2] {
    let [min, max] = w.bounds;
    let mut p = [(min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0];
    for _ in 0..1000 {
        p = [
            min[0] + (max[0] - min[0]) * rng.random::<f64>(),
            min[1] + (max[1] - min[1]) * rng.random::<f64>(),
        ];
        if is_free(&w.scene, boxes, p, margin) {
            break;
        }
    }
    p
}

/// The scene and features at test time: landmarks removed and people added when dynamic.
fn test_scene(
    w: &HybridWorld,
    objects: &[FeatureObject],
    robot: Se2,
    cfg: &HybridExperimentConfig,
    rng: &mut Rng,
) -> (Scene, Vec<FeatureObject>) {
    if !cfg.dynamic {
        return (w.scene.clone(), objects.to_vec());
    }
    let removed: Vec<u16> = w
        .landmarks
        .iter()
        .copied()
        .filter(|_| rng.random::<f64>() < cfg.removal_probability)
        .collect();
    let mut scene = w.scene.clone();
    scene.objects.retain(|o| !removed.contains(&o.instance));
    let feats = objects
        .iter()
        .filter(|o| !removed.contains(&o.instance))
        .cloned()
        .collect();
    let boxes = footprints(&scene);
    let person = Arc::new(primitives::cylinder(0.0, 0.0, 0.0, 1.75, 0.22, 16));
    for k in 0..cfg.people {
        let mut p = free_place(w, &boxes, 0.25, rng);
        for _ in 0..100 {
            if (p[0] - robot.x).hypot(p[1] - robot.y) > 0.8 {
                break;
            }
            p = free_place(w, &boxes, 0.25, rng);
        }
        scene.add(SceneObject::on_floor(
            60_000 + k as u16,
            "person",
            Arc::clone(&person),
            Se2::new(p[0], p[1], 0.0),
            0.0,
        ));
    }
    (scene, feats)
}

/// Test position `t` of `cfg`: the true pose, what the robot perceives there, and the seed.
#[must_use]
pub fn trial_observation(
    w: &HybridWorld,
    objects: &[FeatureObject],
    build: &BuildConfig,
    cfg: &HybridExperimentConfig,
    t: usize,
) -> (Se2, Observation, u64) {
    let boxes = footprints(&w.scene);
    let mut rng = stream(cfg.seed, &[label::EXPERIMENT, 400, t as u64]);
    let p = free_place(w, &boxes, 0.35, &mut rng);
    let truth = Se2::new(p[0], p[1], PI * (2.0 * rng.random::<f64>() - 1.0));
    let (scene, feats) = test_scene(w, objects, truth, cfg, &mut rng);
    let trial_seed = splitmix64(cfg.seed ^ splitmix64(0x7472_6961_6c00 + t as u64));
    (
        truth,
        observe(&scene, &feats, truth, &build.sensor, trial_seed),
        trial_seed,
    )
}

/// What test position `t` localized from: the observation and the seed of its fine pose.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialInput {
    /// What the robot perceived there.
    pub observation: Observation,
    /// The seed `localize` was given.
    pub seed: u64,
}

/// Runs every test position of `cfg` (sequentially, so that the timings are not disturbed),
/// each a robot switched on there: a [`Localizer`] over the hybrid map, seeded with the
/// position's seed, given odometry at rest and the observation ([`Localizer::place`]).
/// Returns each one's record and what it localized from.
///
/// # Errors
/// [`LocalizerError`] when the Localizer refuses the map or an observation (a bug in the
/// simulation: its observations are valid).
///
/// Tells `progress` as each test position is done.
pub fn run_trials(
    w: &HybridWorld,
    map: &HybridMap,
    objects: &[FeatureObject],
    loc: &LocalizerConfig,
    build: &BuildConfig,
    cfg: &HybridExperimentConfig,
    progress: &dyn objloc_core::progress::Progress,
) -> Result<(Vec<TrialRecord>, Vec<TrialInput>), LocalizerError> {
    progress.start(cfg.positions, "test positions");
    let bundle = MapBundle::hybrid(map.clone());
    (0..cfg.positions)
        .map(|t| {
            let (truth, obs, trial_seed) = trial_observation(w, objects, build, cfg, t);
            // A robot switched on at the test position: odometry at rest, one place observation.
            let mut robot = Localizer::new(bundle.clone(), loc.clone(), trial_seed)?;
            robot.odometry(0.0, Se2::IDENTITY)?;
            let t0 = Instant::now();
            let out = robot.place(0.0, &obs)?.fix;
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            progress.advance(1);
            let input = TrialInput {
                observation: obs,
                seed: trial_seed,
            };
            let record = match out {
                Ok(r) => {
                    let node_pose = w.node_poses[r.node];
                    let rel = node_pose.between(&truth);
                    let e = rel.between(&r.pose_in_node);
                    TrialRecord {
                        truth,
                        node: Some(r.node),
                        estimate: Some(r.pose_in_world),
                        error: [
                            1e3 * (r.pose_in_node.x - rel.x),
                            1e3 * (r.pose_in_node.y - rel.y),
                            e.theta.to_degrees(),
                        ],
                        correct_node: rel.x.hypot(rel.y) <= map.node_radius_m,
                        fell_back: r.fell_back,
                        confidence: r.confidence,
                        ms,
                        stage_ms: [
                            r.timing.recognition_ms,
                            r.timing.coarse_ms,
                            r.timing.fine_ms,
                        ],
                        candidates: r.candidates.len(),
                        iterations: r.iterations,
                    }
                }
                Err(_) => TrialRecord {
                    truth,
                    node: None,
                    estimate: None,
                    error: [f64::NAN; 3],
                    correct_node: false,
                    fell_back: false,
                    confidence: 0.0,
                    ms,
                    stage_ms: [0.0; 3],
                    candidates: 0,
                    iterations: 0,
                },
            };
            Ok((record, input))
        })
        .collect::<Result<Vec<_>, LocalizerError>>()
        .map(|pairs| pairs.into_iter().unzip())
}
