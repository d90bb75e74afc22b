//! A partial view from files: a depth PNG (16-bit, TUM convention: metres × 5000, 0 = no data)
//! with an optional instance-label PNG and label id, or a mask PNG; or a PLY / PCD point cloud.
//! Every error names the file.
//!
//! **objloc's point-cloud frame**: a cloud file holds metres in the camera's *optical* frame —
//! x right, y down, z forward, the camera at the origin — as a depth-camera driver publishes
//! `sensor_msgs/PointCloud2` in `*_optical_frame`, and as `objloc segment --ply` writes its views.
//! A cloud in another frame is read with the transform that takes its points into the optical
//! frame ([`ViewSource::PointCloud::optical_from_cloud`]); [`optical_from_camera_link`] is the
//! one for a ROS body frame at the camera (`camera_link`: x forward, y left, z up, REP 103).

use crate::RecognitionError;
use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion};
use objloc_core::FormatError;
use objloc_mesh::CameraIntrinsics;
use objloc_mesh::png16::read_depth_png;
use objloc_mesh::png16::read_gray_png;
use objloc_pvhk::cloud_io::{read_pcd_cloud, read_ply_cloud};
use objloc_pvhk::{OrganizedCloud, Pvhk, PvhkConfig, compute_descriptor};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Which pixels of a depth image are the object.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PixelSelection {
    /// Every pixel with a depth (the image is already segmented).
    #[default]
    All,
    /// Pixels whose value in an instance-label PNG (8- or 16-bit grayscale) is `id`.
    Label {
        /// The label image.
        file: PathBuf,
        /// The object's instance id.
        id: u16,
    },
    /// Pixels whose value in a mask PNG (8- or 16-bit grayscale) is non-zero.
    Mask {
        /// The mask image.
        file: PathBuf,
    },
}

/// A partial view stored in files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViewSource {
    /// A 16-bit TUM depth PNG.
    DepthPng {
        /// The depth image.
        depth: PathBuf,
        /// Pinhole intrinsics; `None`: the Kinect's (640×480, f = 525) scaled to the image width.
        intrinsics: Option<CameraIntrinsics>,
        /// The object's pixels.
        selection: PixelSelection,
    },
    /// A PLY or PCD point cloud (by extension).
    PointCloud {
        /// The cloud file.
        path: PathBuf,
        /// The rigid transform `T` that takes the file's points into the camera's optical frame,
        /// `p_optical = T · p_file`; `None`: the file is in the optical frame already (objloc's
        /// convention, see the module documentation).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        optical_from_cloud: Option<Isometry3<f64>>,
    },
}

/// The transform from a ROS body frame at the camera (`camera_link`: x forward, y left, z up) to
/// the camera's optical frame (x right, y down, z forward): `x_o = −y_b`, `y_o = −z_b`,
/// `z_o = x_b`. Its inverse is the `rpy = (−π/2, 0, −π/2)` static transform that ROS camera
/// drivers publish from `camera_link` to `camera_optical_frame`.
#[must_use]
pub fn optical_from_camera_link() -> Isometry3<f64> {
    let m = nalgebra::Matrix3::new(0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0);
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m)),
    )
}

/// The transform `[x, y, z, roll, pitch, yaw]` (metres, radians; ROS's fixed-axis convention,
/// `R = Rz(yaw)·Ry(pitch)·Rx(roll)`) as an isometry, as `--optical-from-cloud` takes it.
#[must_use]
pub fn isometry_from_xyz_rpy(v: [f64; 6]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(v[0], v[1], v[2]),
        UnitQuaternion::from_euler_angles(v[3], v[4], v[5]),
    )
}

impl ViewSource {
    /// A view from one file by extension: `.png` is a depth image with every pixel selected,
    /// `.ply` / `.pcd` a point cloud.
    pub fn from_path(path: &Path) -> Result<Self, RecognitionError> {
        match extension(path).as_str() {
            "png" => Ok(Self::DepthPng {
                depth: path.to_path_buf(),
                intrinsics: None,
                selection: PixelSelection::All,
            }),
            "ply" | "pcd" => Ok(Self::PointCloud {
                path: path.to_path_buf(),
                optical_from_cloud: None,
            }),
            e => Err(FormatError::file(
                path,
                format!("unknown view extension `.{e}`: expected .png (depth), .ply or .pcd"),
            )
            .into()),
        }
    }

    /// The file holding the view (named in errors).
    #[must_use]
    pub fn file(&self) -> &Path {
        match self {
            Self::DepthPng { depth, .. } => depth,
            Self::PointCloud { path, .. } => path,
        }
    }

    /// Reads the view as an organized cloud at its own resolution.
    pub fn load(&self) -> Result<OrganizedCloud, RecognitionError> {
        self.load_at(None)
    }

    /// Reads the view as an organized cloud whose pixels are as close as possible to a camera of
    /// focal length `focal_px` (the resolution a library's views were taken at, since PVHK
    /// depends on the pixel footprint): a depth image `k` times finer is reduced by `k`
    /// (nearest depth per `k × k` block, as a coarser sensor would see it); a point cloud is
    /// gridded at `1 / focal_px` radians per pixel. `None`: the view's own resolution.
    pub fn load_at(&self, focal_px: Option<f64>) -> Result<OrganizedCloud, RecognitionError> {
        match self {
            Self::DepthPng {
                depth,
                intrinsics,
                selection,
            } => load_depth_view(depth, intrinsics.as_ref(), selection, focal_px),
            Self::PointCloud {
                path,
                optical_from_cloud,
            } => {
                let mut cloud = match extension(path).as_str() {
                    "pcd" => read_pcd_cloud(path)?,
                    _ => read_ply_cloud(path)?,
                };
                if let Some(t) = optical_from_cloud {
                    for p in &mut cloud.points {
                        let q = t * Point3::new(p[0], p[1], p[2]);
                        *p = [q.x, q.y, q.z];
                    }
                }
                cloud
                    .to_organized(
                        focal_px
                            .filter(|f| f.is_finite() && *f > 0.0)
                            .map(|f| 1.0 / f),
                    )
                    .map_err(|source| RecognitionError::Descriptor {
                        file: path.clone(),
                        source: Box::new(source),
                    })
            }
        }
    }

    /// Reads the view (see [`Self::load_at`]) and computes its PVHK descriptor with `pvhk`.
    pub fn describe(
        &self,
        pvhk: &PvhkConfig,
        focal_px: Option<f64>,
    ) -> Result<Pvhk, RecognitionError> {
        let cloud = self.load_at(focal_px)?;
        compute_descriptor(&cloud, pvhk).map_err(|source| RecognitionError::Descriptor {
            file: self.file().to_path_buf(),
            source: Box::new(source),
        })
    }
}

fn extension(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

fn load_depth_view(
    path: &Path,
    intrinsics: Option<&CameraIntrinsics>,
    selection: &PixelSelection,
    focal_px: Option<f64>,
) -> Result<OrganizedCloud, RecognitionError> {
    let image = read_depth_png(path)?;
    let k = match intrinsics {
        Some(k) => *k,
        None => kinect_for(path, image.width, image.height)?,
    };
    if (k.width, k.height) != (image.width, image.height) {
        return Err(FormatError::file(
            path,
            format!(
                "image is {}×{} but the intrinsics are for {}×{}",
                image.width, image.height, k.width, k.height
            ),
        )
        .into());
    }
    let mut depth = image.data;
    let (mask_file, id) = match selection {
        PixelSelection::All => (None, None),
        PixelSelection::Label { file, id } => (Some(file), Some(*id)),
        PixelSelection::Mask { file } => (Some(file), None),
    };
    if let Some(file) = mask_file {
        let (w, h, values) = read_gray_png(file)?;
        if (w, h) != (image.width, image.height) {
            return Err(RecognitionError::MaskSize {
                file: file.clone(),
                mask: (w, h),
                depth: (image.width, image.height),
            });
        }
        for (z, &m) in depth.iter_mut().zip(&values) {
            if !id.map_or(m != 0, |id| m == id) {
                *z = 0.0;
            }
        }
        if !depth.iter().any(|&z| z > 0.0) {
            return Err(RecognitionError::EmptyMask {
                file: file.clone(),
                label: id,
            });
        }
    }
    let (mut w, mut h) = (image.width as usize, image.height as usize);
    let mut k = k;
    let factor = focal_px.map_or(1.0, |f| k.fx / f).round();
    if (2.0..=16.0).contains(&factor) {
        let f = factor as usize;
        (depth, w, h) = reduce(&depth, w, h, f);
        k = k.scaled(1.0 / factor);
    }
    OrganizedCloud::from_depth(&depth, w, h, k.fx, k.fy, k.cx, k.cy).map_err(|source| {
        RecognitionError::Descriptor {
            file: path.to_path_buf(),
            source: Box::new(source),
        }
    })
}

/// The depth image `f` times coarser, as a coarser sensor's pixel would see its block: data
/// when at least half the block has data (so the outline neither grows nor shrinks), then the
/// nearest depth of the block (no depth averaged across a discontinuity).
fn reduce(depth: &[f32], w: usize, h: usize, f: usize) -> (Vec<f32>, usize, usize) {
    let (rw, rh) = (w / f, h / f);
    let mut out = vec![0f32; rw * rh];
    for (i, o) in out.iter_mut().enumerate() {
        let (bu, bv) = ((i % rw) * f, (i / rw) * f);
        let block = (bv..bv + f).flat_map(|v| (bu..bu + f).map(move |u| depth[v * w + u]));
        let (n, near) = block
            .filter(|&z| z > 0.0)
            .fold((0, f32::INFINITY), |(n, m), z| (n + 1, m.min(z)));
        if 2 * n >= f * f {
            *o = near;
        }
    }
    (out, rw, rh)
}

/// The Kinect intrinsics scaled to a 4:3 image of `width` columns.
fn kinect_for(path: &Path, width: u32, height: u32) -> Result<CameraIntrinsics, RecognitionError> {
    let k = CameraIntrinsics::default().scaled(f64::from(width) / 640.0);
    if (k.width, k.height) != (width, height) {
        return Err(FormatError::file(
            path,
            format!("{width}×{height} is not 4:3: give the intrinsics of this camera"),
        )
        .into());
    }
    Ok(k)
}
