//! Depth images, instance label images and pinhole intrinsics. Back-projection to an organized
//! cloud is `objloc_pvhk::OrganizedCloud::from_depth`, the one organized-cloud type.
//!
//! Pixel `(u, v)` is column `u` (to the right) and row `v` (down), stored row-major; its
//! centre sits at integer coordinates, so `cx = 319.5` puts the optical axis at the middle of
//! a 640-wide image. Depth is the z coordinate in the optical frame (metres, the Kinect/TUM
//! convention, not the ray length); `0` or NaN means no data.

/// A size or length that does not fit.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ImageError {
    /// The data vector does not have `width × height` values.
    #[error("a {width}×{height} image needs {} values, got {len}", *width as usize * *height as usize)]
    DataLength {
        /// Columns.
        width: u32,
        /// Rows.
        height: u32,
        /// Values given.
        len: usize,
    },
}

pub use objloc_core::camera::CameraIntrinsics;

/// A depth image in metres; `0` or NaN means no data.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthImage {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Row-major depths (metres).
    pub data: Vec<f32>,
}

impl DepthImage {
    /// An image with no data anywhere.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        DepthImage {
            width,
            height,
            data: vec![0.0; width as usize * height as usize],
        }
    }

    /// Wraps row-major data.
    ///
    /// # Errors
    /// [`ImageError::DataLength`] when `data` does not have `width × height` values.
    pub fn from_data(width: u32, height: u32, data: Vec<f32>) -> Result<Self, ImageError> {
        check_len(width, height, data.len())?;
        Ok(DepthImage {
            width,
            height,
            data,
        })
    }

    /// The depth at `(u, v)`, or `None` outside the image or where there is no data.
    #[must_use]
    pub fn depth(&self, u: u32, v: u32) -> Option<f32> {
        let z = *self.data.get(index(self.width, self.height, u, v)?)?;
        is_valid(z).then_some(z)
    }

    /// The number of pixels with data.
    #[must_use]
    pub fn valid_count(&self) -> usize {
        self.data.iter().filter(|&&z| is_valid(z)).count()
    }
}

/// A per-pixel instance id; `0` means no object.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LabelImage {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Row-major instance ids.
    pub data: Vec<u16>,
}

impl LabelImage {
    /// An image labelled 0 everywhere.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        LabelImage {
            width,
            height,
            data: vec![0; width as usize * height as usize],
        }
    }

    /// Wraps row-major data.
    ///
    /// # Errors
    /// [`ImageError::DataLength`] when `data` does not have `width × height` values.
    pub fn from_data(width: u32, height: u32, data: Vec<u16>) -> Result<Self, ImageError> {
        check_len(width, height, data.len())?;
        Ok(LabelImage {
            width,
            height,
            data,
        })
    }

    /// The label at `(u, v)` (0 outside the image).
    #[must_use]
    pub fn label(&self, u: u32, v: u32) -> u16 {
        index(self.width, self.height, u, v).map_or(0, |i| self.data[i])
    }

    /// The distinct non-zero labels, ascending.
    #[must_use]
    pub fn instances(&self) -> Vec<u16> {
        let mut seen = vec![false; usize::from(u16::MAX) + 1];
        self.data.iter().for_each(|&l| seen[usize::from(l)] = true);
        (1..=u16::MAX).filter(|&l| seen[usize::from(l)]).collect()
    }

    /// The number of pixels labelled `id`.
    #[must_use]
    pub fn count(&self, id: u16) -> usize {
        self.data.iter().filter(|&&l| l == id).count()
    }
}

/// True for a depth that carries data.
#[must_use]
pub fn is_valid(z: f32) -> bool {
    z.is_finite() && z > 0.0
}

fn index(width: u32, height: u32, u: u32, v: u32) -> Option<usize> {
    (u < width && v < height).then(|| v as usize * width as usize + u as usize)
}

fn check_len(width: u32, height: u32, len: usize) -> Result<(), ImageError> {
    if width as usize * height as usize != len {
        return Err(ImageError::DataLength { width, height, len });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn project_and_back_project_are_inverse() {
        let k = CameraIntrinsics::default();
        let p = [0.3, -0.2, 2.5];
        let [u, v] = k.project(p).unwrap();
        let q = k.back_project(u, v, p[2]);
        assert!((0..3).all(|i| (p[i] - q[i]).abs() < 1e-12));
        assert_eq!(k.project([0.0, 0.0, 1.0]), Some([319.5, 239.5]));
        assert!(k.project([0.0, 0.0, -1.0]).is_none());
        let half = k.scaled(0.5);
        assert_eq!(
            (half.width, half.height, half.cx, half.cy),
            (320, 240, 159.5, 119.5)
        );
        assert!((k.horizontal_fov().to_degrees() - 62.7).abs() < 0.1);
    }

    #[test]
    fn valid_pixels_are_counted_and_a_short_buffer_is_refused() {
        let mut d = DepthImage::new(4, 2);
        d.data[5] = 2.0; // u = 1, v = 1
        d.data[6] = f32::NAN;
        assert_eq!(d.depth(1, 1), Some(2.0));
        assert_eq!(d.depth(2, 1), None);
        assert_eq!(d.valid_count(), 1);
        assert!(DepthImage::from_data(2, 2, vec![0.0; 3]).is_err());
    }

    #[test]
    fn labels_list_instances() {
        let l = LabelImage::from_data(3, 1, vec![0, 7, 2]).unwrap();
        assert_eq!(l.instances(), vec![2, 7]);
        assert_eq!(l.count(7), 1);
        assert_eq!(l.label(9, 0), 0);
    }
}
