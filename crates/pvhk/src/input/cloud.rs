//! The input of PVHK: a partial view as an organized point cloud in the camera frame
//! (x right, y down, z forward), or an unorganized one projected onto a virtual image grid.

use crate::PvhkError;

/// An organized point cloud: one optional 3D point (camera frame, metres) per pixel,
/// row-major (`points[v * width + u]`); `None` is "no data".
#[derive(Debug, Clone, PartialEq)]
pub struct OrganizedCloud {
    /// Image columns.
    pub width: usize,
    /// Image rows.
    pub height: usize,
    /// `width × height` points, row-major.
    pub points: Vec<Option<[f64; 3]>>,
}

impl OrganizedCloud {
    /// Back-projects a depth image (metres along +z; `0` or negative = no data) with the pinhole
    /// intrinsics `fx, fy, cx, cy` (pixels). A NaN or infinite depth is an error, not "no data":
    /// sensors that mark holes with NaN must map them to 0 first, so that corrupt frames are seen.
    pub fn from_depth(
        depth: &[f32],
        width: usize,
        height: usize,
        fx: f64,
        fy: f64,
        cx: f64,
        cy: f64,
    ) -> Result<Self, PvhkError> {
        check_len(depth.len(), width, height)?;
        if !(fx.is_finite()
            && fy.is_finite()
            && fx > 0.0
            && fy > 0.0
            && cx.is_finite()
            && cy.is_finite())
        {
            return Err(PvhkError::InvalidConfig(format!(
                "bad intrinsics fx={fx} fy={fy} cx={cx} cy={cy}"
            )));
        }
        let mut points = Vec::with_capacity(depth.len());
        for (i, &d) in depth.iter().enumerate() {
            let (u, v) = (i % width, i / width);
            if !d.is_finite() {
                return Err(PvhkError::NonFiniteDepth { u, v });
            }
            let z = f64::from(d);
            points.push((z > 0.0).then(|| [(u as f64 - cx) * z / fx, (v as f64 - cy) * z / fy, z]));
        }
        Ok(Self {
            width,
            height,
            points,
        })
    }

    /// Wraps given points, checking the size and that every point is finite and in front of the sensor.
    pub fn from_points(
        points: Vec<Option<[f64; 3]>>,
        width: usize,
        height: usize,
    ) -> Result<Self, PvhkError> {
        let cloud = Self {
            width,
            height,
            points,
        };
        cloud.validate()?;
        Ok(cloud)
    }

    /// Checks the size and that every point is finite with `z > 0`.
    pub fn validate(&self) -> Result<(), PvhkError> {
        check_len(self.points.len(), self.width, self.height)?;
        for (i, p) in self.points.iter().enumerate() {
            if let Some(p) = p
                && !(p.iter().all(|c| c.is_finite()) && p[2] > 0.0)
            {
                return Err(PvhkError::NonFiniteDepth {
                    u: i % self.width,
                    v: i / self.width,
                });
            }
        }
        Ok(())
    }

    /// The point at pixel `(u, v)`, if any.
    #[must_use]
    pub fn at(&self, u: usize, v: usize) -> Option<[f64; 3]> {
        if u < self.width && v < self.height {
            self.points[v * self.width + u]
        } else {
            None
        }
    }

    /// Number of pixels with data.
    #[must_use]
    pub fn valid_count(&self) -> usize {
        self.points.iter().filter(|p| p.is_some()).count()
    }
}

fn check_len(len: usize, width: usize, height: usize) -> Result<(), PvhkError> {
    let expected = width
        .checked_mul(height)
        .ok_or(PvhkError::DimensionMismatch {
            len,
            expected: usize::MAX,
        })?;
    if len != expected {
        return Err(PvhkError::DimensionMismatch { len, expected });
    }
    Ok(())
}

/// An unorganized partial view: points in the sensor frame (the sensor at the origin looking along +z).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UnorganizedCloud {
    /// The points (metres).
    pub points: Vec<[f64; 3]>,
}

/// Largest virtual image side [`UnorganizedCloud::to_organized`] builds, to bound memory.
pub const MAX_GRID_SIDE: usize = 4096;

impl UnorganizedCloud {
    /// Projects the points onto a virtual pinhole image whose pixels subtend `pixel_angle`
    /// radians (`None`: estimated from the data, see below) with an empty margin (2 pixels plus an
    /// eighth of the view's extent, so no mesh stride reaches the virtual border), keeping
    /// the nearest point per pixel (a z-buffer), so the grid mesher of
    /// [`crate::partial_view_mesh`] applies unchanged.
    ///
    /// The estimate: a first pass at spacing √(A/N) over the bounding box A of the tangent-plane
    /// coordinates (x/z, y/z) counts the occupied pixels K; the covered area K·s² gives the mean
    /// point spacing √(K·s²/N), and pixels are made `1.5×` that, so that a sensor's regular sampling
    /// leaves few empty pixels.
    pub fn to_organized(&self, pixel_angle: Option<f64>) -> Result<OrganizedCloud, PvhkError> {
        let tangents = self.tangent_coordinates()?;
        let (lo, hi) = bounding_box(&tangents);
        let pixel = match pixel_angle {
            Some(p) if p.is_finite() && p > 0.0 => p,
            Some(p) => return Err(PvhkError::InvalidConfig(format!("pixel_angle = {p}"))),
            None => estimate_pixel(&tangents, lo, hi),
        };
        // The margin keeps the view clear of the virtual border at any mesh stride: a mesher that
        // keeps every s-th pixel may stop s − 1 pixels short of the border, and it chooses
        // s ≈ √(pixels / max_vertices), which stays below a side / 8 for any budget of 64
        // vertices or more. (A 2-pixel margin refused every large cloud as "touching the border".)
        let span_px = ((hi[0] - lo[0]).max(hi[1] - lo[1]) / pixel).floor();
        let margin = 2.0 + (span_px / 8.0).ceil();
        let side = |span: f64| (span / pixel).floor() + 1.0 + 2.0 * margin;
        let (w, h) = (side(hi[0] - lo[0]), side(hi[1] - lo[1]));
        if !(w <= MAX_GRID_SIDE as f64 && h <= MAX_GRID_SIDE as f64) {
            return Err(PvhkError::InvalidConfig(format!(
                "virtual grid {w}×{h} exceeds {MAX_GRID_SIDE}² pixels; give a larger pixel_angle"
            )));
        }
        let (w, h) = (w as usize, h as usize);
        let mut points: Vec<Option<[f64; 3]>> = vec![None; w * h];
        for (p, t) in self.points.iter().zip(&tangents) {
            let u = ((t[0] - lo[0]) / pixel).round() as usize + margin as usize;
            let v = ((t[1] - lo[1]) / pixel).round() as usize + margin as usize;
            let slot = &mut points[v * w + u];
            if slot.is_none_or(|q| p[2] < q[2]) {
                *slot = Some(*p);
            }
        }
        Ok(OrganizedCloud {
            width: w,
            height: h,
            points,
        })
    }

    fn tangent_coordinates(&self) -> Result<Vec<[f64; 2]>, PvhkError> {
        if self.points.is_empty() {
            return Err(PvhkError::EmptyView);
        }
        self.points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                if p.iter().all(|c| c.is_finite()) && p[2] > 0.0 {
                    Ok([p[0] / p[2], p[1] / p[2]])
                } else {
                    Err(PvhkError::NonFinitePoint { index: i })
                }
            })
            .collect()
    }
}

fn bounding_box(t: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in t {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

fn estimate_pixel(t: &[[f64; 2]], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let n = t.len() as f64;
    let area = ((hi[0] - lo[0]) * (hi[1] - lo[1])).max(1e-12);
    // Never finer than MAX_GRID_SIDE cells along the longer side: bounds memory on degenerate input.
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let s = (area / n).sqrt().max(span / MAX_GRID_SIDE as f64).max(1e-9);
    let (w, h) = (
        ((hi[0] - lo[0]) / s) as usize + 1,
        ((hi[1] - lo[1]) / s) as usize + 1,
    );
    let mut occupied = vec![false; w * h];
    for p in t {
        occupied[((p[1] - lo[1]) / s) as usize * w + ((p[0] - lo[0]) / s) as usize] = true;
    }
    let k = occupied.iter().filter(|&&o| o).count() as f64;
    1.5 * (k * s * s / n).sqrt()
}
