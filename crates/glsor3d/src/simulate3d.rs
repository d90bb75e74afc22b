//! A simulated run with a depth camera: the robot of a world drives its path, and at every step
//! the camera's frame is rendered, cut into the partial views of the objects it shows, and each
//! view becomes an observation `z_n = (T̃_n, d_n)` with its PVHK descriptor (GLSOR-3D Sec. III-C).
//!
//! The views come from the ground-truth labels ([`ObservationSource::Labels`]) or from
//! segmenting the depth alone ([`ObservationSource::Segmentation`], [`crate::segmentation`]),
//! which gives the dataset real segmentation errors (merged, split, missed and spurious
//! views); the labels then serve only to fill each observation's `truth`.
//!
//! Ground truth and odometry are those of the 2D simulator ([`objloc_sim::simulate()`]), so a 3D
//! dataset and a 2D one of the same world and seed share the robot's path and odometry.

use crate::partial_view::{FrameCamera, PartialView, PositionEstimator, partial_views};
use crate::segmentation::{SegmentationConfig, segment_frame};
use crate::segmentation_score::score_frame;
use objloc_core::Se2;
use objloc_core::angle::wrap_2pi;
use objloc_core::dataset::{Dataset, Frame, ObjectObservation, ObservationTruth};
use objloc_core::object_map::ObjectMap;
pub use objloc_perception::frame_perception::{describe_view, in_sensor_range};
use objloc_pvhk::PvhkConfig;
use objloc_render::Scene;
use objloc_render::{DepthCamera, Frame as DepthFrame, NoiseModel, SensorPreset, render_frame};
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
    /// The preset `noise` came from, recorded with the data ([`Self::with_sensor`] sets both);
    /// `None`: the default noise model or a custom one.
    pub sensor: Option<SensorPreset>,
    /// The PVHK parameters (the object models must use the same).
    pub pvhk: PvhkConfig,
    /// Where the views come from: the labels, or segmentation of the depth alone.
    pub observe: ObservationSource,
    /// How `T̃` is estimated from a view's points.
    pub position: PositionEstimator,
    /// Segmentation settings (with [`ObservationSource::Segmentation`]); its `noise`,
    /// `min_points` and `estimator` are replaced by `noise`, `min_pixels` and `position`.
    pub segmentation: SegmentationConfig,
}

/// Where a simulated frame's object views come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ObservationSource {
    /// The renderer's instance labels: perfect segmentation.
    #[default]
    Labels,
    /// [`segment_frame`] on the depth alone; labels only fill `truth`.
    Segmentation,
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
            sensor: None,
            pvhk: PvhkConfig::default(),
            observe: ObservationSource::Labels,
            position: PositionEstimator::SurfaceCentroid,
            segmentation: SegmentationConfig::default(),
        }
    }
}

impl DepthSimConfig {
    /// These settings with the depth sensor `preset`: its noise model (which the segmentation
    /// thresholds follow), recorded as [`Self::sensor`].
    #[must_use]
    pub fn with_sensor(self, preset: SensorPreset) -> Self {
        DepthSimConfig {
            noise: preset.noise_model(),
            sensor: Some(preset),
            ..self
        }
    }

    /// ` --sensor NAME` when a preset is set, for the dataset's `source`.
    #[must_use]
    pub fn sensor_flag(&self) -> String {
        self.sensor
            .map_or_else(String::new, |p| format!(" --sensor {p}"))
    }

    /// The depth camera these settings describe.
    #[must_use]
    pub fn camera(&self) -> DepthCamera {
        let mut cam = DepthCamera::default()
            .with_height(self.camera_height)
            .with_tilt(self.camera_tilt);
        cam.intrinsics = cam.intrinsics.scaled(self.resolution_scale);
        cam
    }

    /// The segmentation settings in force: [`Self::segmentation`] with this config's noise,
    /// minimum view size and position estimator.
    #[must_use]
    pub fn segmentation_config(&self) -> SegmentationConfig {
        SegmentationConfig {
            noise: self.noise,
            min_points: self.min_pixels,
            estimator: self.position,
            ..self.segmentation.clone()
        }
    }
}

/// The frame the camera takes at step `t` from `pose`, with the world's people at step `t`.
#[must_use]
pub fn render_step(
    scene: &Scene,
    world: &World,
    camera: &DepthCamera,
    noise: &NoiseModel,
    pose: Se2,
    t: usize,
    seed: u64,
) -> DepthFrame {
    let mut scene = scene.clone();
    add_people(&mut scene, world, t);
    render_frame(&scene, camera, pose, noise, seed.wrapping_add(t as u64))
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
            let frame = render_step(&scene, world, &camera, &cfg.noise, *pose, t, seed);
            let objects = frame_observations(&frame, world, &map, pose, &camera, cfg);
            Frame {
                stamp: ds.frames[t].stamp,
                objects,
            }
        })
        .collect();
    ds.frames = frames;
    ds.meta.source = format!(
        "objloc simulate --depth-camera --world {} --seed {seed}{}",
        world.name,
        cfg.sensor_flag()
    );
    Ok(ds)
}

/// The observations of one rendered frame, from its labels or by segmentation.
fn frame_observations(
    frame: &DepthFrame,
    world: &World,
    map: &ObjectMap,
    pose: &Se2,
    camera: &DepthCamera,
    cfg: &DepthSimConfig,
) -> Vec<ObjectObservation> {
    let fc = FrameCamera::from_depth_camera(camera, frame.depth.width);
    let (views, truth_ids): (Vec<PartialView>, Vec<Option<u16>>) = match cfg.observe {
        ObservationSource::Labels => {
            let v = partial_views(
                &frame.depth,
                &frame.labels,
                &fc,
                cfg.min_pixels,
                cfg.position,
            );
            let ids = v.iter().map(|v| Some(v.instance)).collect();
            (v, ids)
        }
        ObservationSource::Segmentation => {
            let Ok(seg) = segment_frame(&frame.depth, &fc, &cfg.segmentation_config()) else {
                return Vec::new();
            };
            let (_, matches) = score_frame(&seg.segments, &frame.labels, 1);
            let ids = seg
                .views
                .iter()
                .map(|v| {
                    matches
                        .iter()
                        .find(|m| m.segment == v.instance)
                        .map(|m| m.object)
                })
                .collect();
            (seg.views, ids)
        }
    };
    views
        .iter()
        .zip(truth_ids)
        .filter(|(v, _)| in_sensor_range(&world.sensor.spec(), v))
        .filter_map(|(v, id)| observe(map, pose, v, id, cfg))
        .collect()
}

/// One view as an observation. With labels, people and other unmapped instances are skipped;
/// a segment that matches no map object is kept as clutter (`truth.object_id = None`).
fn observe(
    map: &ObjectMap,
    pose: &Se2,
    v: &PartialView,
    truth_id: Option<u16>,
    cfg: &DepthSimConfig,
) -> Option<ObjectObservation> {
    let object = truth_id.and_then(|id| map.objects.iter().find(|o| o.id == u32::from(id)));
    if object.is_none() && cfg.observe == ObservationSource::Labels {
        return None;
    }
    // Eq. 6 of GLSOR-3D: the direction from the object to the robot, in the object's frame.
    let view_angle = object.map(|o| wrap_2pi((pose.y - o.y).atan2(pose.x - o.x) - o.theta));
    Some(ObjectObservation {
        position: v.position,
        class: None,
        descriptor: describe_view(v, cfg.describe_border_views, &cfg.pvhk),
        partial_view: None,
        covariance: None,
        ground_points: v.ground_points.clone(),
        truth: Some(ObservationTruth {
            object_id: object.map(|o| o.id),
            view_angle,
        }),
    })
}
