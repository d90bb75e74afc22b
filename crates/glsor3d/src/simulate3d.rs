//! A simulated run with a depth camera: the robot of a world drives its path, and at every step
//! the camera's frame is rendered, cut into the partial views of the objects it shows, and each
//! view becomes an observation `z_n = (T̃_n, d_n)` with its PVHK descriptor (GLSOR-3D Sec. III-C).
//!
//! Ground truth and odometry are those of the 2D simulator ([`objloc_sim::simulate`]), so a 3D
//! dataset and a 2D one of the same world and seed share the robot's path and odometry.

use crate::partial_view::{PartialView, partial_views};
use objloc_core::Se2;
use objloc_core::angle::{angle_diff, wrap_2pi};
use objloc_core::dataset::{Dataset, Frame, ObjectObservation, ObservationTruth};
use objloc_core::object_map::ObjectMap;
use objloc_pvhk::{PvhkConfig, compute_descriptor};
use objloc_render::{DepthCamera, NoiseModel, render_frame};
use objloc_sim::World;
use objloc_sim::scene3d::{SceneError, add_people, build_scene};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Settings of the depth-camera simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DepthSimConfig {
    /// Image size as a share of 640×480 (0.5 = 320×240, which DESIGN.md found recognises as
    /// well as full resolution at a fraction of the cost).
    pub resolution_scale: f64,
    /// Camera height (metres).
    pub camera_height: f64,
    /// Camera tilt (radians, positive looks down), as a hand-held camera pointed at objects.
    pub camera_tilt: f64,
    /// Views with fewer valid pixels are not reported.
    pub min_pixels: usize,
    /// Views touching the image border are reported without a descriptor (they may be cut).
    pub describe_border_views: bool,
    /// Sensor noise.
    pub noise: NoiseModel,
    /// The PVHK parameters (the object models must use the same).
    pub pvhk: PvhkConfig,
}

impl Default for DepthSimConfig {
    fn default() -> Self {
        DepthSimConfig {
            resolution_scale: 0.5,
            camera_height: 0.8,
            camera_tilt: 0.0,
            min_pixels: 150,
            describe_border_views: false,
            noise: NoiseModel::default(),
            pvhk: PvhkConfig::default(),
        }
    }
}

impl DepthSimConfig {
    /// The depth camera these settings describe.
    #[must_use]
    pub fn camera(&self) -> DepthCamera {
        let mut cam = DepthCamera::default()
            .with_height(self.camera_height)
            .with_tilt(self.camera_tilt);
        cam.intrinsics = cam.intrinsics.scaled(self.resolution_scale);
        cam
    }
}

/// Simulates `world` with a depth camera; observations carry descriptors and ground truth.
pub fn simulate_depth(
    world: &World,
    cfg: &DepthSimConfig,
    seed: u64,
) -> Result<Dataset, SceneError> {
    let mut ds =
        objloc_sim::simulate(world, seed).map_err(|_| SceneError::NoMap(world.name.clone()))?;
    let scene = build_scene(world, &world.base_dir)?;
    let camera = cfg.camera();
    let truth: Vec<Se2> = ds
        .ground_truth
        .as_ref()
        .map(|g| g.iter().map(|p| p.pose).collect())
        .unwrap_or_default();
    let map = ds.map.clone();
    let frames: Vec<Frame> = truth
        .par_iter()
        .enumerate()
        .map(|(t, pose)| {
            let mut scene = scene.clone();
            add_people(&mut scene, world, t);
            let frame = render_frame(
                &scene,
                &camera,
                *pose,
                &cfg.noise,
                seed.wrapping_add(t as u64),
            );
            let views = partial_views(&frame.depth, &frame.labels, &camera, cfg.min_pixels);
            let objects = views
                .iter()
                .filter(|v| in_sensor_range(world, v))
                .filter_map(|v| observe(&map, pose, v, &camera, cfg))
                .collect();
            Frame {
                stamp: ds.frames[t].stamp,
                objects,
            }
        })
        .collect();
    ds.frames = frames;
    ds.meta.source = format!(
        "objloc simulate --depth-camera --world {} --seed {seed}",
        world.name
    );
    Ok(ds)
}

fn in_sensor_range(world: &World, v: &PartialView) -> bool {
    let s = &world.sensor;
    v.range >= s.min_range
        && v.range <= s.max_range
        && angle_diff(v.position[1].atan2(v.position[0]), 0.0).abs()
            <= s.fov_deg.to_radians() / 2.0 + 0.2
}

/// One view as an observation; people and other unmapped instances are skipped.
fn observe(
    map: &ObjectMap,
    pose: &Se2,
    v: &PartialView,
    camera: &DepthCamera,
    cfg: &DepthSimConfig,
) -> Option<ObjectObservation> {
    let object = map.objects.iter().find(|o| o.id == u32::from(v.instance))?;
    let descriptor = if v.touches_border && !cfg.describe_border_views {
        None
    } else {
        v.cloud(camera)
            .ok()
            .and_then(|c| compute_descriptor(&c, &cfg.pvhk).ok())
            .map(|d| d.values)
    };
    // Eq. 6 of GLSOR-3D: the direction from the object to the robot, in the object's frame.
    let view_angle = wrap_2pi((pose.y - object.y).atan2(pose.x - object.x) - object.theta);
    Some(ObjectObservation {
        position: v.position,
        class: None,
        descriptor,
        partial_view: None,
        truth: Some(ObservationTruth {
            object_id: Some(object.id),
            view_angle: Some(view_angle),
        }),
    })
}
