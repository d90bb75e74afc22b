//! Object observations from a depth frame: each object's partial view (its pixels as an
//! organized point grid, for PVHK) and its position relative to the robot, `T̃` of GLSOR-3D.
//!
//! The pixels come from ground-truth labels ([`partial_views`]) or from segmentation
//! ([`crate::segmentation`]); both end in [`view_from_pixels`].
//!
//! **Position estimators** ([`PositionEstimator`]). The view's points are projected on the
//! floor, in the robot frame. Their centroid lies on the *visible surface*, so it is biased
//! towards the sensor by about the object's half depth (a box seen face-on: exactly half its
//! depth; a cylinder of radius r: π·r/4 ≈ 0.79·r). Two corrections push it away from the camera
//! along the ray through it: by a fixed distance, or by a multiple of the view's half width
//! across the ray (the width one sees is a proxy for the depth one does not). The bias of
//! each, on rendered frames of the default world, is measured by
//! `objloc_glsor3d::segmentation_eval` (`objloc segment --evaluate`), a crate above this one.

use nalgebra::{Isometry3, Point3};
use objloc_mesh::{CameraIntrinsics, DepthImage, LabelImage};
use objloc_pvhk::OrganizedCloud;
use objloc_render::DepthCamera;
use serde::{Deserialize, Serialize};

/// Where the camera that took a frame was, and how it projects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameCamera {
    /// Pinhole intrinsics, for the frame's resolution.
    pub intrinsics: CameraIntrinsics,
    /// The optical frame (x right, y down, z forward) in the robot frame (x forward, y left,
    /// z up, origin on the floor).
    pub robot_from_camera: Isometry3<f64>,
}

impl FrameCamera {
    /// A simulated camera's mounting, with its intrinsics scaled to a `width`-pixel image.
    #[must_use]
    pub fn from_depth_camera(camera: &DepthCamera, width: u32) -> Self {
        FrameCamera {
            intrinsics: camera
                .intrinsics
                .scaled(f64::from(width) / f64::from(camera.intrinsics.width)),
            robot_from_camera: camera.robot_from_camera(),
        }
    }
}

/// How `T̃` is estimated from a view's floor-projected points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PositionEstimator {
    /// The centroid of the visible surface (biased towards the sensor).
    SurfaceCentroid,
    /// The centroid pushed away from the sensor along its ray by a fixed distance (metres).
    RayOffset(f64),
    /// The centroid pushed along its ray by this multiple of the view's half width across it.
    ExtentOffset(f64),
}

impl PositionEstimator {
    /// `T̃` from a view's surface centroid and its width across the ray (metres).
    #[must_use]
    pub fn apply(&self, centroid: [f64; 2], lateral_extent: f64) -> [f64; 2] {
        let offset = match *self {
            PositionEstimator::SurfaceCentroid => 0.0,
            PositionEstimator::RayOffset(d) => d,
            PositionEstimator::ExtentOffset(f) => f * lateral_extent / 2.0,
        };
        let r = centroid[0].hypot(centroid[1]);
        if r <= f64::EPSILON {
            return centroid;
        }
        [
            centroid[0] * (1.0 + offset / r),
            centroid[1] * (1.0 + offset / r),
        ]
    }
}

/// One object's partial view in a frame.
#[derive(Debug, Clone)]
pub struct PartialView {
    /// The instance label (the map object id for labelled views, the segment number for
    /// segmented ones).
    pub instance: u16,
    /// Pixels with a valid depth.
    pub pixels: usize,
    /// True when the view reaches the image border (it may be cut off).
    pub touches_border: bool,
    /// `T̃`: the view's position in the robot frame by the chosen estimator (metres).
    pub position: [f64; 2],
    /// The floor-projected centroid of the visible surface (metres, robot frame).
    pub centroid: [f64; 2],
    /// The view's width across the ray through its centroid (metres).
    pub lateral_extent: f64,
    /// Up to [`GROUND_POINTS`] of the view's points projected on the floor (robot frame,
    /// metres), spread over the view ([`ground_points`]): what Eq. 4 against an object's
    /// footprint weighs (`objloc_pf::footprint_likelihood`).
    pub ground_points: Vec<[f64; 2]>,
    /// Range from the robot to `T̃` (metres).
    pub range: f64,
    /// The view's depth with every other pixel zeroed, in the frame's resolution.
    pub depth: DepthImage,
    /// The intrinsics of `depth`.
    pub intrinsics: CameraIntrinsics,
}

impl PartialView {
    /// The organized point grid of the view (optical frame) for PVHK.
    pub fn cloud(&self) -> Result<OrganizedCloud, objloc_pvhk::PvhkError> {
        let k = &self.intrinsics;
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

    /// True for the pixel index `i` being part of the view.
    #[must_use]
    pub fn contains(&self, i: usize) -> bool {
        self.depth.data.get(i).is_some_and(|&z| z > 0.0)
    }
}

/// Every pixel back-projected into the robot frame (`None` where the depth has no data).
#[must_use]
pub fn robot_points(depth: &DepthImage, camera: &FrameCamera) -> Vec<Option<[f64; 3]>> {
    let w = depth.width as usize;
    let k = &camera.intrinsics;
    depth
        .data
        .iter()
        .enumerate()
        .map(|(i, &z)| {
            objloc_mesh::depth_image::is_valid(z).then(|| {
                let p = k.back_project((i % w) as f64, (i / w) as f64, f64::from(z));
                let r = camera.robot_from_camera * Point3::new(p[0], p[1], p[2]);
                [r.x, r.y, r.z]
            })
        })
        .collect()
}

/// At most this many floor points per view ([`ground_points`]).
pub const GROUND_POINTS: usize = 12;

/// Side of the floor cells a view's points are pooled in (metres).
pub const GROUND_CELL: f64 = 0.1;

/// A cell holds at least this share of a view's points to count (stray pixels do not).
pub const GROUND_CELL_SHARE: f64 = 0.005;

/// Up to [`GROUND_POINTS`] floor points that cover a view: its points pooled in
/// [`GROUND_CELL`] cells (each cell's mean), cells with fewer than 2 points or
/// [`GROUND_CELL_SHARE`] of the view dropped (flying pixels, a stray neighbour's edge), then
/// chosen by farthest-point sampling from the cell nearest `centroid`, so that they span the
/// view's extent at any resolution. Deterministic: cells are visited in coordinate order.
#[must_use]
pub fn ground_points(points: &[[f64; 2]], centroid: [f64; 2]) -> Vec<[f64; 2]> {
    let mut cells: std::collections::BTreeMap<(i64, i64), ([f64; 2], usize)> =
        std::collections::BTreeMap::new();
    for p in points {
        if !(p[0].is_finite() && p[1].is_finite()) {
            continue;
        }
        let key = (
            (p[0] / GROUND_CELL).floor() as i64,
            (p[1] / GROUND_CELL).floor() as i64,
        );
        let e = cells.entry(key).or_insert(([0.0; 2], 0));
        e.0[0] += p[0];
        e.0[1] += p[1];
        e.1 += 1;
    }
    let min_count = ((points.len() as f64 * GROUND_CELL_SHARE).ceil() as usize).max(2);
    let means: Vec<[f64; 2]> = cells
        .values()
        .filter(|(_, n)| *n >= min_count)
        .map(|(s, n)| [s[0] / *n as f64, s[1] / *n as f64])
        .collect();
    let d2 = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
    let Some(first) =
        (0..means.len()).min_by(|&a, &b| d2(means[a], centroid).total_cmp(&d2(means[b], centroid)))
    else {
        return Vec::new();
    };
    let mut chosen = vec![means[first]];
    let mut nearest: Vec<f64> = means.iter().map(|&m| d2(m, means[first])).collect();
    while chosen.len() < GROUND_POINTS.min(means.len()) {
        let (far, _) =
            nearest.iter().enumerate().fold(
                (0, -1.0),
                |best, (i, &d)| if d > best.1 { (i, d) } else { best },
            );
        chosen.push(means[far]);
        for (d, &m) in nearest.iter_mut().zip(&means) {
            *d = d.min(d2(m, means[far]));
        }
    }
    chosen
}

/// The partial view made of `pixels` (indices into the frame, each with a point in `points`).
#[must_use]
pub fn view_from_pixels(
    instance: u16,
    depth: &DepthImage,
    pixels: &[usize],
    points: &[Option<[f64; 3]>],
    camera: &FrameCamera,
    estimator: PositionEstimator,
) -> PartialView {
    let (w, h) = (depth.width as usize, depth.height as usize);
    let mut data = vec![0.0f32; w * h];
    let (mut sum, mut border, mut n) = ([0.0f64; 2], false, 0usize);
    for &i in pixels {
        let Some(p) = points[i] else { continue };
        data[i] = depth.data[i];
        let (u, v) = (i % w, i / w);
        border |= u == 0 || v == 0 || u + 1 == w || v + 1 == h;
        sum[0] += p[0];
        sum[1] += p[1];
        n += 1;
    }
    let n_f = n.max(1) as f64;
    let centroid = [sum[0] / n_f, sum[1] / n_f];
    let r = centroid[0].hypot(centroid[1]).max(f64::EPSILON);
    let across = [-centroid[1] / r, centroid[0] / r];
    let (lo, hi) = pixels
        .iter()
        .filter_map(|&i| points[i])
        .map(|p| across[0] * p[0] + across[1] * p[1])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            (a.min(s), b.max(s))
        });
    let lateral_extent = if n > 0 { hi - lo } else { 0.0 };
    let position = estimator.apply(centroid, lateral_extent);
    let floor: Vec<[f64; 2]> = pixels
        .iter()
        .filter_map(|&i| points[i])
        .map(|p| [p[0], p[1]])
        .collect();
    PartialView {
        instance,
        pixels: n,
        touches_border: border,
        position,
        centroid,
        lateral_extent,
        ground_points: ground_points(&floor, centroid),
        range: position[0].hypot(position[1]),
        depth: DepthImage::from_data(depth.width, depth.height, data)
            .expect("same size as the frame"),
        intrinsics: camera.intrinsics,
    }
}

/// The partial views of every labelled instance with at least `min_pixels` valid pixels.
#[must_use]
pub fn partial_views(
    depth: &DepthImage,
    labels: &LabelImage,
    camera: &FrameCamera,
    min_pixels: usize,
    estimator: PositionEstimator,
) -> Vec<PartialView> {
    let points = robot_points(depth, camera);
    let mut by_label: Vec<Vec<usize>> = vec![Vec::new(); usize::from(u16::MAX) + 1];
    for (i, &l) in labels.data.iter().enumerate() {
        if l != objloc_render::NO_INSTANCE && points.get(i).is_some_and(Option::is_some) {
            by_label[usize::from(l)].push(i);
        }
    }
    by_label
        .iter()
        .enumerate()
        .filter(|(_, px)| px.len() >= min_pixels.max(1))
        .map(|(l, px)| view_from_pixels(l as u16, depth, px, &points, camera, estimator))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ground_points_span_the_view_and_skip_stray_pixels() {
        // A 2 m × 0.4 m patch of 4 000 points (a sofa's front and seat) and three stray ones.
        let mut pts: Vec<[f64; 2]> = (0..4000)
            .map(|i| {
                let (a, b) = (f64::from(i % 200) / 200.0, f64::from(i / 200) / 20.0);
                [2.0 + 0.4 * b, -1.0 + 2.0 * a]
            })
            .collect();
        pts.extend([[5.0, 5.0], [5.01, 5.0], [-3.0, 0.0]]);
        let g = ground_points(&pts, [2.2, 0.0]);
        assert_eq!(g.len(), GROUND_POINTS);
        // Within the patch (cell means), and reaching both of its ends.
        assert!(
            g.iter()
                .all(|p| (1.99..=2.41).contains(&p[0]) && p[1].abs() <= 1.0),
            "{g:?}"
        );
        let (lo, hi) = g
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p[1]), b.max(p[1]))
            });
        assert!(lo < -0.9 && hi > 0.9, "{lo} {hi}");
        // The same input gives the same points; a tiny view gives what it has.
        assert_eq!(g, ground_points(&pts, [2.2, 0.0]));
        let few = ground_points(&pts[..40], [2.0, -1.0]);
        assert!(!few.is_empty() && few.len() <= GROUND_POINTS);
        assert!(ground_points(&[], [0.0, 0.0]).is_empty());
        assert!(ground_points(&[[f64::NAN, 1.0]], [0.0, 0.0]).is_empty());
    }

    #[test]
    fn offsets_push_along_the_ray() {
        let c = [3.0, 4.0];
        assert_eq!(PositionEstimator::SurfaceCentroid.apply(c, 1.0), c);
        let p = PositionEstimator::RayOffset(0.5).apply(c, 1.0);
        assert!(
            (p[0] - 3.3).abs() < 1e-12 && (p[1] - 4.4).abs() < 1e-12,
            "{p:?}"
        );
        let q = PositionEstimator::ExtentOffset(0.8).apply(c, 2.0);
        assert!((q[0].hypot(q[1]) - 5.8).abs() < 1e-12, "{q:?}");
    }
}
