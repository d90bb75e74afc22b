//! What the robot perceives from one place, simulated (Sec. 4.1 of the hybrid-map paper): the
//! [`Observation`] of features of omni-directional stereo images with their 3D positions in
//! the robot frame {R}, and the horizontal depth map (Eq. 20).
//!
//! The omni-directional images are `views` camera headings evenly spaced around the robot.
//! A feature is seen when it lies in a view's frustum, within stereo range, faces the camera
//! at less than `max_incidence_deg`, is not occluded (its depth agrees with the depth image
//! rendered by objloc-render for that view), and its detector fires (`detection_probability`).
//! Its descriptor is the view-dependent d(v) of [`crate::features`] plus N(0, σ²) per
//! dimension; its position gets the stereo noise of [`StereoConfig`]: along the ray with
//! σ_z(z) = z²·σ_d/(f·b), across it with z·σ_px/f.

use crate::features::{FeatureObject, normalize};
use crate::stereo_depth_map::horizontal_depth_map;
use nalgebra::{Point3, Vector3};
use objloc_core::Se2;
use objloc_core::rng::{label, stream};
use objloc_hybrid::observation::{Observation, ObservedFeature};
use objloc_hybrid::stereo::StereoConfig;
use objloc_mesh::CameraIntrinsics;
use objloc_render::{DepthCamera, Frame, NoiseModel, Renderer, Scene};
use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Sub-stream of [`label::SIM_OBSERVATION`] for feature noise.
const FEATURE_STREAM: u64 = 301;

/// How the robot perceives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensorConfig {
    /// The stereo camera.
    pub stereo: StereoConfig,
    /// Number of camera headings around the robot (the paper took 7 images).
    pub views: usize,
    /// Intrinsics of the depth images used for the occlusion test.
    pub occlusion_image: CameraIntrinsics,
    /// Largest angle between the viewing ray and the surface normal (degrees).
    pub max_incidence_deg: f64,
    /// Probability that a visible feature is detected.
    pub detection_probability: f64,
    /// Standard deviation of descriptor noise per dimension.
    pub descriptor_sigma: f64,
    /// κ of the view-dependent descriptor.
    pub view_distortion: f64,
    /// Occlusion tolerance: a feature is hidden when the rendered surface is nearer by more
    /// than this (metres) plus 1 % of the depth.
    pub occlusion_tolerance_m: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        SensorConfig {
            stereo: StereoConfig::default(),
            views: 8,
            occlusion_image: CameraIntrinsics::default().scaled(0.5),
            max_incidence_deg: 70.0,
            detection_probability: 0.85,
            descriptor_sigma: 0.04,
            view_distortion: 0.6,
            occlusion_tolerance_m: 0.03,
        }
    }
}

/// The camera pose of view `k` for the robot at `pose`.
fn view_pose(pose: Se2, k: usize, views: usize) -> Se2 {
    Se2::new(pose.x, pose.y, pose.theta + TAU * k as f64 / views as f64)
}

/// The depth images of all views, noiseless, rendered without a near limit so that
/// every surface occludes.
fn render_views(scene: &Scene, pose: Se2, cfg: &SensorConfig) -> (DepthCamera, Vec<(Se2, Frame)>) {
    let camera = DepthCamera {
        intrinsics: cfg.occlusion_image,
        min_range: 1e-3,
        max_range: 1e3,
        height: cfg.stereo.height_m,
        tilt: 0.0,
    };
    let mut renderer = Renderer::new(camera);
    let frames = (0..cfg.views.max(1))
        .map(|k| {
            let vp = view_pose(pose, k, cfg.views.max(1));
            (vp, renderer.render(scene, vp, &NoiseModel::noiseless(), 0))
        })
        .collect();
    (camera, frames)
}

/// Whether the feature at optical-frame point `p` is the surface seen at its pixel.
fn unoccluded(frame: &Frame, k: &CameraIntrinsics, p: [f64; 3], tol: f64) -> bool {
    let Some([u, v]) = k.project(p) else {
        return false;
    };
    let (u, v) = (u.round(), v.round());
    if u < 0.0 || v < 0.0 || u >= f64::from(k.width) || v >= f64::from(k.height) {
        return false;
    }
    let seen = frame.depth.data[v as usize * k.width as usize + u as usize];
    seen > 0.0 && f64::from(seen) >= p[2] - tol - 0.01 * p[2]
}

/// Perceives from the robot at `pose` (world): the features of `objects` and the horizontal
/// depth map of `scene`, all noise from streams of `seed`.
#[must_use]
pub fn observe(
    scene: &Scene,
    objects: &[FeatureObject],
    pose: Se2,
    cfg: &SensorConfig,
    seed: u64,
) -> Observation {
    let (camera, frames) = render_views(scene, pose, cfg);
    let views = frames.len();
    let eye = [pose.x, pose.y, cfg.stereo.height_m];
    let robot_from_world = objloc_render::floor_pose(pose, 0.0).inverse();
    let cos_max = cfg.max_incidence_deg.to_radians().cos();
    let mut features = Vec::new();
    for o in objects {
        let mut rng = stream(
            seed,
            &[
                label::SIM_OBSERVATION,
                FEATURE_STREAM,
                u64::from(o.instance),
            ],
        );
        for (j, f) in o.features.iter().enumerate() {
            // Draw every number whether or not the feature is seen, so that the noise of one
            // feature does not depend on the visibility of the others.
            let draws: [f64; 3] = std::array::from_fn(|_| rng.sample(StandardNormal));
            let detect: f64 = rng.random();
            let ray = Point3::from(f.point) - Point3::from(eye);
            let range = ray.norm();
            let facing = -ray.dot(&Vector3::from(f.normal)) / range.max(1e-12);
            if range < cfg.stereo.min_range_m
                || range > cfg.stereo.max_range_m
                || facing < cos_max
                || detect >= cfg.detection_probability
            {
                continue;
            }
            let bearing = (ray.y.atan2(ray.x) - pose.theta).rem_euclid(TAU);
            let k = ((bearing / TAU * views as f64).round() as usize) % views;
            let (vp, frame) = &frames[k];
            let optical = camera.world_from_camera(*vp).inverse() * Point3::from(f.point);
            if !unoccluded(
                frame,
                &camera.intrinsics,
                optical.coords.into(),
                cfg.occlusion_tolerance_m,
            ) {
                continue;
            }
            let noisy = perturb(&ray, range, &cfg.stereo, &draws);
            let world = Point3::from(eye) + noisy;
            let point = (robot_from_world * world).coords.into();
            let mut descriptor = f.descriptor_from(eye, cfg.view_distortion);
            let mut drng = stream(
                seed,
                &[
                    label::SIM_OBSERVATION,
                    FEATURE_STREAM,
                    u64::from(o.instance),
                    j as u64 + 1,
                ],
            );
            descriptor.iter_mut().for_each(|x| {
                *x += (cfg.descriptor_sigma * drng.sample::<f64, _>(StandardNormal)) as f32
            });
            normalize(&mut descriptor);
            features.push(ObservedFeature {
                descriptor,
                point,
                range_m: range,
                truth: (o.instance, j as u32),
            });
        }
    }
    let depth_map = horizontal_depth_map(scene, pose, &cfg.stereo, seed);
    Observation {
        features,
        depth_map,
    }
}

/// Stereo noise on a ray of length `range`: along it σ_z(range), across it the lateral σ.
fn perturb(ray: &Vector3<f64>, range: f64, stereo: &StereoConfig, w: &[f64]) -> Vector3<f64> {
    let dir = ray / range;
    let helper = if dir.z.abs() < 0.9 {
        Vector3::z()
    } else {
        Vector3::x()
    };
    let a = dir.cross(&helper).normalize();
    let b = dir.cross(&a);
    let lateral = stereo.lateral_sigma(range);
    ray + dir * (stereo.depth_sigma(range) * w[0]) + a * (lateral * w[1]) + b * (lateral * w[2])
}
