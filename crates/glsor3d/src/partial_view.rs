//! Object observations from a depth frame: each labelled object's partial view (its pixels as
//! an organized point grid, for PVHK) and its position relative to the robot, `T̃` of GLSOR-3D.
//!
//! `T̃` is the centroid of the view's points projected on the floor, in the robot frame. It lies
//! on the visible surface, so it is biased towards the sensor by up to the object's half depth —
//! the bias a real depth sensor has, which σ_T = 0.15 m is there to absorb.

use nalgebra::Point3;
use objloc_mesh::{DepthImage, LabelImage};
use objloc_pvhk::OrganizedCloud;
use objloc_render::DepthCamera;

/// One object's partial view in a frame.
#[derive(Debug, Clone)]
pub struct PartialView {
    /// The instance label (the map object id in simulation).
    pub instance: u16,
    /// Pixels with a valid depth.
    pub pixels: usize,
    /// True when the view reaches the image border (it may be cut off).
    pub touches_border: bool,
    /// `T̃`: the view's floor-projected centroid in the robot frame (metres).
    pub position: [f64; 2],
    /// Range from the robot to `T̃` (metres).
    pub range: f64,
    /// The view's depth with every other pixel zeroed, in the frame's resolution.
    pub depth: DepthImage,
}

impl PartialView {
    /// The organized point grid of the view (optical frame) for PVHK.
    pub fn cloud(&self, camera: &DepthCamera) -> Result<OrganizedCloud, objloc_pvhk::PvhkError> {
        let k = camera
            .intrinsics
            .scaled(f64::from(self.depth.width) / f64::from(camera.intrinsics.width));
        OrganizedCloud::from_depth(
            &self.depth.data,
            self.depth.width as usize,
            self.depth.height as usize,
            k.fx,
            k.fy,
            k.cx,
            k.cy,
        )
    }
}

/// The partial views of every labelled instance with at least `min_pixels` valid pixels.
#[must_use]
pub fn partial_views(
    depth: &DepthImage,
    labels: &LabelImage,
    camera: &DepthCamera,
    min_pixels: usize,
) -> Vec<PartialView> {
    let (w, h) = (depth.width as usize, depth.height as usize);
    let k = camera
        .intrinsics
        .scaled(depth.width as f64 / f64::from(camera.intrinsics.width));
    let robot_from_camera = camera.robot_from_camera();
    let mut out = Vec::new();
    for id in labels.instances() {
        if id == objloc_render::NO_INSTANCE {
            continue;
        }
        let mut data = vec![0.0f32; w * h];
        let (mut n, mut sum, mut border) = (0usize, [0.0f64; 2], false);
        for v in 0..h {
            for u in 0..w {
                let i = v * w + u;
                let z = depth.data[i];
                if labels.data[i] != id || z <= 0.0 {
                    continue;
                }
                data[i] = z;
                n += 1;
                border |= u == 0 || v == 0 || u + 1 == w || v + 1 == h;
                let p = k.back_project(u as f64, v as f64, f64::from(z));
                let r = robot_from_camera * Point3::new(p[0], p[1], p[2]);
                sum[0] += r.x;
                sum[1] += r.y;
            }
        }
        if n < min_pixels.max(1) {
            continue;
        }
        let position = [sum[0] / n as f64, sum[1] / n as f64];
        out.push(PartialView {
            instance: id,
            pixels: n,
            touches_border: border,
            position,
            range: position[0].hypot(position[1]),
            depth: DepthImage::from_data(depth.width, depth.height, data)
                .expect("same size as the frame"),
        });
    }
    out
}
