//! Where a map object's observed position `T̃` is expected: its centre plus an offset that
//! depends on the object's class and on the view angle `v` of Eq. 6 of GLSOR-3D.
//!
//! Eq. 4 compares `s ⊕ T̃_n` with the object's centre, but a partial view only sees the
//! surface turned to the sensor, so its centroid lies nearer the sensor than the centre (by up
//! to half the object's depth) and to one side for asymmetric objects. The offset is a
//! property of the object model, so it belongs in the measurement model: with a table of
//! offsets the position term of Eq. 4 compares `s ⊕ T̃_n` with `o_k + R(θ_k)·δ_{c_k}(v)` for
//! each particle's own view angle. Unlike moving `T̃_n` before the update, by the appearance
//! evidence or by the belief, this gives each particle's hypothesis its own prediction, so a
//! wrong early mode cannot pull the correction towards itself.

use objloc_core::angle::interpolate_circular_bins;

/// Offsets `δ_c(v)` in the object's frame (metres), tabulated per class on `bins` view angles
/// at the bin centres `(b + ½)·2π/bins`, interpolated linearly on the circle between them.
#[derive(Debug, Clone, PartialEq)]
pub struct ObservationOffsets {
    /// View-angle bins per class.
    pub bins: usize,
    /// `[x, y]` in the object frame, row-major `classes × bins`, in the order of
    /// [`crate::landmark_index::LandmarkIndex::classes`].
    pub offsets: Vec<[f64; 2]>,
}

/// What is wrong with an offset table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OffsetError {
    /// The table has no bins.
    #[error("an observation offset table needs at least one view-angle bin")]
    NoBins,
    /// The table's length is not `classes × bins`.
    #[error("observation offset table has {got} entries, expected {classes} classes × {bins} bins")]
    Shape {
        /// Entries found.
        got: usize,
        /// Classes of the map.
        classes: usize,
        /// Bins per class.
        bins: usize,
    },
    /// An offset is NaN or infinite.
    #[error("observation offset {index} is not finite")]
    NotFinite {
        /// Its position in the table.
        index: usize,
    },
}

impl ObservationOffsets {
    /// Checks the table against a map of `classes` classes.
    pub fn validate(&self, classes: usize) -> Result<(), OffsetError> {
        if self.bins == 0 {
            return Err(OffsetError::NoBins);
        }
        if self.offsets.len() != classes * self.bins {
            return Err(OffsetError::Shape {
                got: self.offsets.len(),
                classes,
                bins: self.bins,
            });
        }
        match self
            .offsets
            .iter()
            .position(|o| !(o[0].is_finite() && o[1].is_finite()))
        {
            Some(index) => Err(OffsetError::NotFinite { index }),
            None => Ok(()),
        }
    }

    /// Per class, the mean square offset length over the view angles, `E_v |δ_c(v)|²`: how far
    /// (squared) a partial view's `T̃` lies from the object's centre on average, which
    /// [`crate::landmark_index::LandmarkIndex::set_extent_variances`] adds to Eq. 4's σ_T² when the
    /// offsets themselves are not applied.
    #[must_use]
    pub fn second_moments(&self) -> Vec<f64> {
        let bins = self.bins.max(1);
        self.offsets
            .chunks(bins)
            .map(|c| c.iter().map(|o| o[0] * o[0] + o[1] * o[1]).sum::<f64>() / bins as f64)
            .collect()
    }

    /// The largest offset's length: the gate must reach this much farther.
    #[must_use]
    pub fn max_norm(&self) -> f64 {
        self.offsets
            .iter()
            .map(|o| o[0].hypot(o[1]))
            .fold(0.0, f64::max)
    }

    /// `δ_c(v)` in the object frame; `view` in `[0, 2π)` (other values are wrapped).
    #[inline]
    #[must_use]
    pub fn offset(&self, class: usize, view: f64) -> [f64; 2] {
        let b = self.bins;
        interpolate_circular_bins(&self.offsets[class * b..(class + 1) * b], view)
    }

    /// The expected observed position of an object at `(x, y)` with heading `theta` and class
    /// `class`, seen from view angle `view`: `o_k + R(θ_k)·δ_c(v)`.
    #[inline]
    #[must_use]
    pub fn predicted_position(
        &self,
        x: f64,
        y: f64,
        theta_cos_sin: (f64, f64),
        class: usize,
        view: f64,
    ) -> [f64; 2] {
        let d = self.offset(class, view);
        let (c, s) = theta_cos_sin;
        [x + c * d[0] - s * d[1], y + s * d[0] + c * d[1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn table() -> ObservationOffsets {
        ObservationOffsets {
            bins: 4,
            offsets: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        }
    }

    #[test]
    fn bin_centres_give_the_table_and_between_them_it_interpolates() {
        let t = table();
        let centre = |b: f64| (b + 0.5) * TAU / 4.0;
        for b in 0..4 {
            assert_eq!(t.offset(0, centre(b as f64)), t.offsets[b]);
        }
        let mid = t.offset(0, centre(1.5));
        assert!((mid[0] - 1.0).abs() < 1e-12 && (mid[1] - 0.5).abs() < 1e-12);
        // Across the wrap, between the last bin and the first.
        let wrap = t.offset(0, 0.0);
        assert!(
            (wrap[0]).abs() < 1e-12 && (wrap[1] - 0.5).abs() < 1e-12,
            "{wrap:?}"
        );
        assert_eq!(t.offset(0, -TAU + centre(2.0)), t.offsets[2]);
    }

    #[test]
    fn predicted_position_rotates_the_offset_by_the_object_heading() {
        let t = ObservationOffsets {
            bins: 1,
            offsets: vec![[-0.2, 0.0]],
        };
        let h = std::f64::consts::FRAC_PI_2;
        let p = t.predicted_position(1.0, 2.0, (h.cos(), h.sin()), 0, 1.0);
        assert!(
            (p[0] - 1.0).abs() < 1e-12 && (p[1] - 1.8).abs() < 1e-12,
            "{p:?}"
        );
        assert!((t.max_norm() - 0.2).abs() < 1e-12);
    }

    #[test]
    fn malformed_tables_are_rejected() {
        let mut t = table();
        assert_eq!(t.validate(1), Ok(()));
        assert!(matches!(t.validate(2), Err(OffsetError::Shape { .. })));
        t.offsets[2][1] = f64::NAN;
        assert_eq!(t.validate(1), Err(OffsetError::NotFinite { index: 2 }));
        t.bins = 0;
        assert_eq!(t.validate(1), Err(OffsetError::NoBins));
    }
}
