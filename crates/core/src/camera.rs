//! Pinhole camera intrinsics: the one type for a depth camera's projection, used by the
//! renderer, perception, the model builder and the datasets' `camera.intrinsics`.

use serde::{Deserialize, Serialize};

/// Pinhole camera intrinsics (pixels).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraIntrinsics {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Focal length along image x.
    pub fx: f64,
    /// Focal length along image y.
    pub fy: f64,
    /// Principal point, image x.
    pub cx: f64,
    /// Principal point, image y.
    pub cy: f64,
}

impl Default for CameraIntrinsics {
    /// The Kinect / TUM RGB-D default: 640×480, f = 525, c = (319.5, 239.5).
    fn default() -> Self {
        CameraIntrinsics {
            width: 640,
            height: 480,
            fx: 525.0,
            fy: 525.0,
            cx: 319.5,
            cy: 239.5,
        }
    }
}

impl CameraIntrinsics {
    /// The same camera at `factor` times the resolution (e.g. 0.5 for 320×240); pixel
    /// centres stay at integer coordinates.
    #[must_use]
    pub fn scaled(&self, factor: f64) -> Self {
        let dim = |d: u32| ((f64::from(d) * factor).round().max(1.0)) as u32;
        CameraIntrinsics {
            width: dim(self.width),
            height: dim(self.height),
            fx: self.fx * factor,
            fy: self.fy * factor,
            cx: (self.cx + 0.5) * factor - 0.5,
            cy: (self.cy + 0.5) * factor - 0.5,
        }
    }

    /// The pixel where a point of the optical frame projects, if it is in front (z > 0).
    #[must_use]
    pub fn project(&self, p: [f64; 3]) -> Option<[f64; 2]> {
        (p[2] > 0.0).then(|| {
            [
                self.fx * p[0] / p[2] + self.cx,
                self.fy * p[1] / p[2] + self.cy,
            ]
        })
    }

    /// The point of the optical frame seen at pixel `(u, v)` with depth `z`.
    #[must_use]
    pub fn back_project(&self, u: f64, v: f64, z: f64) -> [f64; 3] {
        [(u - self.cx) / self.fx * z, (v - self.cy) / self.fy * z, z]
    }

    /// The horizontal field of view (radians).
    #[must_use]
    pub fn horizontal_fov(&self) -> f64 {
        2.0 * (f64::from(self.width) / (2.0 * self.fx)).atan()
    }
}
