//! Segmentation of a depth frame without labels into object partial views (issue #3 item 4).
//!
//! 0. Drop flying pixels ([`crate::flying_pixels`]) when the sensor makes them.
//! 1. Back-project every pixel with the intrinsics and the camera mounting into the robot
//!    frame ([`robot_points`]).
//! 2. Fit and remove the floor ([`crate::floor_plane`]: least squares seeded by the mounting).
//! 3. Remove walls ([`crate::wall_removal`]: Hough lines of the footprints, long or tall).
//! 4. Cluster what is left by **organized-neighbour region growing**: two pixels at most
//!    [`SegmentationConfig::window`] apart in the image join when their 3D points are closer than
//!    `join_distance + join_sigmas·σ(z) + join_spacing·k·z/f` (k = their pixel distance, z/f the
//!    pixel footprint). Working on the image grid is O(pixels), needs no spatial index, and
//!    the window bridges the one- or two-pixel holes of missing returns; the σ(z) term follows
//!    the sensor's depth noise (Nguyen et al. 2012), which grows to centimetres at 4 m.
//! 5. Keep clusters with `min_points ≤ n`, a footprint no wider than `max_extent` and a top above
//!    `min_top` (floor remnants are flat); each becomes a [`PartialView`] with its `T̃`.

use crate::floor_plane::{FloorConfig, FloorPlane, fit_floor, floor_tolerances};
use crate::flying_pixels::{FlyingPixelConfig, remove_flying_pixels};
use crate::partial_view::{
    FrameCamera, PartialView, PositionEstimator, robot_points, view_from_pixels,
};
use crate::wall_removal::{WallConfig, WallLine, remove_walls};
use objloc_mesh::{DepthImage, LabelImage};
use objloc_render::NoiseModel;
use serde::{Deserialize, Serialize};

/// Settings of the segmentation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SegmentationConfig {
    /// The sensor's depth noise, which scales every tolerance.
    pub noise: NoiseModel,
    /// Floor fit.
    pub floor: FloorConfig,
    /// Wall removal.
    pub walls: WallConfig,
    /// Flying-pixel removal (by default when `noise` makes flying pixels).
    pub flying_pixels: FlyingPixelConfig,
    /// Neighbourhood half-size of region growing (pixels).
    pub window: usize,
    /// Fixed part of the join distance (metres).
    pub join_distance: f64,
    /// Depth-noise part of the join distance, in σ(z).
    pub join_sigmas: f64,
    /// Pixel-spacing part of the join distance, in pixel footprints per pixel of separation.
    pub join_spacing: f64,
    /// Smallest cluster reported (pixels).
    pub min_points: usize,
    /// Widest footprint of a cluster (metres).
    pub max_extent: f64,
    /// Lowest top of a cluster above the floor (metres).
    pub min_top: f64,
    /// How `T̃` is estimated from a cluster.
    pub estimator: PositionEstimator,
}

impl Default for SegmentationConfig {
    fn default() -> Self {
        SegmentationConfig {
            noise: NoiseModel::default(),
            floor: FloorConfig::default(),
            walls: WallConfig::default(),
            flying_pixels: FlyingPixelConfig::default(),
            window: 2,
            join_distance: 0.02,
            join_sigmas: 4.0,
            join_spacing: 3.0,
            min_points: 150,
            max_extent: 2.5,
            min_top: 0.08,
            estimator: PositionEstimator::SurfaceCentroid,
        }
    }
}

impl SegmentationConfig {
    /// The largest distance at which two points join one cluster, for neighbours `step` pixels
    /// apart at depth `z` (the farther of the two) with focal length `fx` (pixels):
    /// `join_distance + join_sigmas·σ(z) + join_spacing·step·z/fx`.
    #[must_use]
    pub fn join_threshold(&self, z: f64, step: f64, fx: f64) -> f64 {
        self.join_distance
            + self.join_sigmas * self.noise.spread(z)
            + self.join_spacing * step * z / fx
    }
}

/// Why a frame could not be segmented.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SegmentationError {
    /// The depth image and the intrinsics differ in size.
    #[error("depth image is {image:?} pixels but the camera intrinsics are for {camera:?}")]
    SizeMismatch {
        /// Image width, height.
        image: (u32, u32),
        /// Intrinsics width, height.
        camera: (u32, u32),
    },
}

/// What the segmentation found in one frame.
#[derive(Debug, Clone)]
pub struct Segmentation {
    /// The floor it removed.
    pub floor: FloorPlane,
    /// The walls it removed.
    pub walls: Vec<WallLine>,
    /// One partial view per kept cluster, numbered 1, 2, … in image scan order.
    pub views: Vec<PartialView>,
    /// The kept clusters as a label image (0 = floor, wall, rejected or no data).
    pub segments: LabelImage,
    /// Clusters rejected by size, extent or height.
    pub rejected: usize,
}

/// Segments `depth`, taken by `camera`, into object partial views.
pub fn segment_frame(
    depth: &DepthImage,
    camera: &FrameCamera,
    cfg: &SegmentationConfig,
) -> Result<Segmentation, SegmentationError> {
    let k = &camera.intrinsics;
    if (k.width, k.height) != (depth.width, depth.height) {
        return Err(SegmentationError::SizeMismatch {
            image: (depth.width, depth.height),
            camera: (k.width, k.height),
        });
    }
    let filtered;
    let depth = if cfg.flying_pixels.applies(&cfg.noise) {
        filtered = remove_flying_pixels(depth, k.fx, &cfg.noise, &cfg.flying_pixels, cfg.window).0;
        &filtered
    } else {
        depth
    };
    let points = robot_points(depth, camera);
    let depths: Vec<f64> = depth.data.iter().map(|&z| f64::from(z)).collect();
    let t = camera.robot_from_camera.translation.vector;
    let tolerances = floor_tolerances(&points, &depths, [t.x, t.y, t.z], &cfg.floor, &cfg.noise);
    let floor = fit_floor(&points, &depths, &tolerances, &cfg.floor);
    let heights: Vec<f64> = points
        .iter()
        .map(|p| p.map_or(f64::NAN, |p| floor.height_of(p)))
        .collect();
    let mut candidate: Vec<bool> = (0..points.len())
        .map(|i| heights[i] > tolerances[i])
        .collect();
    let walls = remove_walls(
        &points,
        &heights,
        &depths,
        &mut candidate,
        &cfg.walls,
        &cfg.noise,
    );
    let clusters = grow_regions(
        &points,
        &depths,
        &candidate,
        depth.width as usize,
        k.fx,
        cfg,
    );
    let mut segments = LabelImage::new(depth.width, depth.height);
    let mut views = Vec::new();
    let mut rejected = 0;
    for pixels in clusters {
        if !keep(&points, &heights, &pixels, cfg) || views.len() >= usize::from(u16::MAX) {
            rejected += 1;
            continue;
        }
        let id = views.len() as u16 + 1;
        pixels.iter().for_each(|&i| segments.data[i] = id);
        views.push(view_from_pixels(
            id,
            depth,
            &pixels,
            &points,
            camera,
            cfg.estimator,
        ));
    }
    Ok(Segmentation {
        floor,
        walls,
        views,
        segments,
        rejected,
    })
}

/// Region growing on the pixel grid by union–find; clusters in scan order of their first pixel.
fn grow_regions(
    points: &[Option<[f64; 3]>],
    depths: &[f64],
    candidate: &[bool],
    width: usize,
    fx: f64,
    cfg: &SegmentationConfig,
) -> Vec<Vec<usize>> {
    let n = points.len();
    let height = n / width.max(1);
    let mut parent: Vec<usize> = (0..n).collect();
    let w = cfg.window.max(1) as i64;
    for i in 0..n {
        if !candidate[i] {
            continue;
        }
        let (u, v) = ((i % width) as i64, (i / width) as i64);
        let p = points[i].expect("candidates have points");
        // The forward half of the window, so that each pair is examined once.
        for dv in 0..=w {
            for du in -w..=w {
                if (dv == 0 && du <= 0) || v + dv >= height as i64 || u + du < 0 {
                    continue;
                }
                if u + du >= width as i64 {
                    continue;
                }
                let j = ((v + dv) as usize) * width + (u + du) as usize;
                if !candidate[j] {
                    continue;
                }
                let q = points[j].expect("candidates have points");
                let z = depths[i].max(depths[j]);
                let step = du.abs().max(dv) as f64;
                let join = cfg.join_threshold(z, step, fx);
                let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
                if d2 <= join * join {
                    union(&mut parent, i, j);
                }
            }
        }
    }
    let mut slot = vec![usize::MAX; n];
    let mut clusters: Vec<Vec<usize>> = Vec::new();
    for i in 0..n {
        if !candidate[i] {
            continue;
        }
        let r = find(&mut parent, i);
        if slot[r] == usize::MAX {
            slot[r] = clusters.len();
            clusters.push(Vec::new());
        }
        clusters[slot[r]].push(i);
    }
    clusters
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // The smaller index is the root, so roots do not depend on the order of unions.
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        parent[hi] = lo;
    }
}

/// The size, extent and height tests of a cluster.
fn keep(
    points: &[Option<[f64; 3]>],
    heights: &[f64],
    pixels: &[usize],
    cfg: &SegmentationConfig,
) -> bool {
    if pixels.len() < cfg.min_points.max(1) {
        return false;
    }
    let top = pixels
        .iter()
        .map(|&i| heights[i])
        .fold(f64::NEG_INFINITY, f64::max);
    top >= cfg.min_top && footprint_diameter(points, pixels) <= cfg.max_extent
}

/// The footprint's largest span over eight directions (within 2 % of its diameter).
fn footprint_diameter(points: &[Option<[f64; 3]>], pixels: &[usize]) -> f64 {
    (0..8)
        .map(|k| {
            let (s, c) = (f64::from(k) * std::f64::consts::PI / 8.0).sin_cos();
            let (lo, hi) = pixels
                .iter()
                .filter_map(|&i| points[i])
                .map(|p| c * p[0] + s * p[1])
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                    (a.min(x), b.max(x))
                });
            hi - lo
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_render::{DepthCamera, SensorPreset};

    /// A 320 × 240 frame from the level camera: a box face at 2.6 m (columns 100–131) in front
    /// of another at 3.0 m (columns 132–180), rows 90–149, no floor or wall. Across their edge
    /// a chain of flying pixels, each within the Kinect's join distance of the next:
    /// 2.6 → 2.69 (box side) → 2.79 (back side) → 2.89 (one row down) → 3.0.
    fn bridged_frame() -> (DepthImage, FrameCamera) {
        let fc = FrameCamera::from_depth_camera(&DepthCamera::default(), 320);
        let (w, h) = (fc.intrinsics.width as usize, fc.intrinsics.height as usize);
        let mut d = DepthImage::new(w as u32, h as u32);
        for v in 90..150 {
            for u in 100..=180 {
                d.data[v * w + u] = if u <= 131 { 2.6 } else { 3.0 };
            }
        }
        let r0 = 120;
        d.data[r0 * w + 131] = 2.69;
        d.data[r0 * w + 132] = 2.79;
        d.data[(r0 + 1) * w + 132] = 2.89;
        (d, fc)
    }

    #[test]
    fn a_flying_pixel_chain_does_not_merge_an_object_with_the_one_behind_it() {
        let (depth, fc) = bridged_frame();
        let mut cfg = SegmentationConfig {
            noise: SensorPreset::KinectV1.noise_model(),
            ..SegmentationConfig::default()
        };
        // Without the filter the chain joins the two faces into one segment.
        cfg.flying_pixels.enabled = Some(false);
        let merged = segment_frame(&depth, &fc, &cfg).expect("sizes match");
        assert_eq!(
            merged.views.len(),
            1,
            "the chain bridges: {}",
            merged.views.len()
        );
        // The filter drops the chain's middle pixel, which jumps from both faces (nearer and
        // farther) within the region-growing window, though it is joined to two of its
        // 4-neighbours; the faces come out apart.
        cfg.flying_pixels.enabled = None;
        let seg = segment_frame(&depth, &fc, &cfg).expect("sizes match");
        assert_eq!(seg.views.len(), 2, "{} segments", seg.views.len());
        let w = fc.intrinsics.width as usize;
        let (front, back) = (
            seg.segments.data[120 * w + 110],
            seg.segments.data[120 * w + 170],
        );
        assert!(front != 0 && back != 0 && front != back);
        assert_eq!(
            seg.segments.data[120 * w + 132],
            0,
            "the middle pixel is dropped"
        );
    }

    #[test]
    fn a_frame_of_the_wrong_size_is_an_error() {
        let (depth, _) = bridged_frame();
        let fc = FrameCamera::from_depth_camera(&DepthCamera::default(), 640);
        assert!(matches!(
            segment_frame(&depth, &fc, &SegmentationConfig::default()),
            Err(SegmentationError::SizeMismatch { .. })
        ));
    }
}
