//! `p(z_n | s, o_k)` for one observation and one map object: the position term of Eq. 4 of
//! GLSOR-3D times an appearance term, `p(d_n | D_{c_k})` (Eq. 5, update `class`) or
//! `p(d_n | D_{c_k, v})` with the view angle `v` of Eq. 6 (update `glsor3d`).
//!
//! Appearance likelihoods are computed once per frame, outside the filter, from the object
//! models (descriptor against every class and stored view); here they are tables, so the
//! per-particle cost is a lookup.

use objloc_core::angle::{fast_atan2, wrap_2pi};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Which update of GLSOR-3D weighs the particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum UpdateModel {
    /// Sec. III-A: object positions only.
    #[default]
    Position,
    /// Sec. III-B, Eq. 5: positions and soft class recognition.
    Class,
    /// Sec. III-C: positions and soft recognition of class and view angle (Eq. 6, Eq. 7).
    Glsor3d,
}

impl std::str::FromStr for UpdateModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "position" => Ok(UpdateModel::Position),
            "class" => Ok(UpdateModel::Class),
            "glsor3d" => Ok(UpdateModel::Glsor3d),
            _ => Err(format!(
                "unknown update model `{s}`, expected position, class or glsor3d"
            )),
        }
    }
}

/// The appearance evidence of one frame, as log-likelihood tables.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Appearance {
    /// No appearance evidence (update `position`).
    #[default]
    None,
    /// `log p(d_n | D_c)`, row-major `N × C` (update `class`).
    Class {
        /// Number of classes `C`.
        classes: usize,
        /// The table.
        log_p: Vec<f64>,
    },
    /// `log p(d_n | D_{c, v})` on `bins` view angles equally spaced over `[0, 2π)`, row-major
    /// `N × C × bins`, interpolated linearly between bins (update `glsor3d`).
    View {
        /// Number of classes `C`.
        classes: usize,
        /// View-angle bins per class.
        bins: usize,
        /// The table.
        log_p: Vec<f64>,
    },
}

impl Appearance {
    /// The appearance log-likelihood of observation `n` against an object of class `class`
    /// seen from view angle `view` (radians, any range).
    #[inline]
    #[must_use]
    pub fn log_likelihood(&self, n: usize, class: usize, view: impl FnOnce() -> f64) -> f64 {
        match self.class_row(n, class) {
            ClassRow::Constant(c) => c,
            ClassRow::Views(row) => interpolate_circular(row, view()),
        }
    }

    /// What observation `n`'s table says about class `class`, for many view angles at once.
    #[inline]
    pub(crate) fn class_row(&self, n: usize, class: usize) -> ClassRow<'_> {
        match self {
            Appearance::None => ClassRow::Constant(0.0),
            Appearance::Class { classes, log_p } => ClassRow::Constant(log_p[n * classes + class]),
            Appearance::View {
                classes,
                bins,
                log_p,
            } => ClassRow::Views(
                &log_p[(n * classes + class) * bins..(n * classes + class + 1) * bins],
            ),
        }
    }
}

/// One observation's appearance evidence about one class ([`Appearance::class_row`]).
#[derive(Debug, Clone, Copy)]
pub(crate) enum ClassRow<'a> {
    /// The same for every view angle (no appearance, or Eq. 5).
    Constant(f64),
    /// One value per view-angle bin (Eq. 6–7).
    Views(&'a [f64]),
}

impl ClassRow<'_> {
    /// The log-likelihood from view angle `view`.
    #[inline]
    pub(crate) fn log_likelihood(self, view: f64) -> f64 {
        match self {
            ClassRow::Constant(c) => c,
            ClassRow::Views(row) => interpolate_circular(row, view),
        }
    }
}

impl Appearance {
    /// Observation `n`'s row of the table (every class, and every view bin for `glsor3d`);
    /// `None` without appearance or past the table's end.
    #[must_use]
    pub fn row(&self, n: usize) -> Option<&[f64]> {
        match self {
            Appearance::None => None,
            Appearance::Class { classes, log_p } => log_p.get(n * classes..(n + 1) * classes),
            Appearance::View {
                classes,
                bins,
                log_p,
            } => log_p.get(n * classes * bins..(n + 1) * classes * bins),
        }
    }

    /// True when observation `n` carries appearance evidence: its row is not flat. A view
    /// without a descriptor (cut by the image border, too few pixels) gets a flat row, and
    /// the update `position` has no rows at all.
    #[must_use]
    pub fn is_described(&self, n: usize) -> bool {
        self.row(n).is_some_and(|r| r.iter().any(|&v| v != r[0]))
    }

    /// The appearance log-likelihood of observation `n` if it is clutter: the log of its mean
    /// likelihood over all classes (and views), i.e. "some object, unknown which".
    #[must_use]
    pub fn clutter_log_likelihood(&self, n: usize) -> f64 {
        let row = match self {
            Appearance::None => return 0.0,
            _ => self.row(n).unwrap_or_default(),
        };
        let m = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if m == f64::NEG_INFINITY {
            return m;
        }
        m + (row.iter().map(|l| (l - m).exp()).sum::<f64>() / row.len() as f64).ln()
    }
}

/// Linear interpolation in a table of `row.len()` values equally spaced over `[0, 2π)`; the
/// per-particle fast path (`linear_update`) calls it with `angle` already in range, which
/// skips the wrap.
#[inline]
#[must_use]
pub fn interpolate_circular(row: &[f64], angle: f64) -> f64 {
    let b = row.len();
    let angle = if (0.0..std::f64::consts::TAU).contains(&angle) {
        angle
    } else {
        wrap_2pi(angle)
    };
    let f = angle * (b as f64 / std::f64::consts::TAU);
    let i = (f as usize).min(b - 1);
    let t = f - i as f64;
    let (a, c) = (row[i], row[if i + 1 == b { 0 } else { i + 1 }]);
    if t == 0.0 { a } else { a + t * (c - a) }
}

/// The view angle of Eq. 6 of GLSOR-3D, read as in DESIGN.md item 4: the direction from the
/// object to the robot, in the object's frame, in `[0, 2π)`.
#[must_use]
pub fn view_angle(
    robot_x: f64,
    robot_y: f64,
    object_x: f64,
    object_y: f64,
    object_theta: f64,
) -> f64 {
    wrap_2pi((robot_y - object_y).atan2(robot_x - object_x) - object_theta)
}

/// [`view_angle`] with [`fast_atan2`] (error below 2e-5 rad, far under the 1° bins), for the
/// per-particle path.
#[inline]
pub(crate) fn fast_view_angle(rx: f64, ry: f64, ox: f64, oy: f64, otheta: f64) -> f64 {
    let mut v = fast_atan2(ry - oy, rx - ox) - otheta;
    if !(-8.0 * PI..8.0 * PI).contains(&v) {
        return wrap_2pi(v);
    }
    while v < 0.0 {
        v += TAU;
    }
    while v >= TAU {
        v -= TAU;
    }
    v
}

/// Eq. 4 of GLSOR-3D as a normalized density:
/// `log N((x_s, y_s) + R(θ_s) T̃ ; (x_k, y_k), σ_T² I)`, given the squared distance.
#[must_use]
pub fn log_position_likelihood(squared_distance: f64, sigma: f64) -> f64 {
    -squared_distance / (2.0 * sigma * sigma) - (std::f64::consts::TAU * sigma * sigma).ln()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn only_rows_with_evidence_are_described() {
        let app = Appearance::Class {
            classes: 2,
            log_p: vec![0.0, 0.0, -1.0, -3.0],
        };
        assert!(!app.is_described(0));
        assert!(app.is_described(1));
        assert!(!app.is_described(2), "a row past the table");
        assert!(!Appearance::None.is_described(0));
    }

    #[test]
    fn view_angle_points_from_the_object_to_the_robot() {
        // Robot east of an object that faces north: the robot is at -90° in the object's frame.
        let v = view_angle(2.0, 0.0, 0.0, 0.0, FRAC_PI_2);
        assert!((v - 3.0 * FRAC_PI_2).abs() < 1e-12);
        assert!((view_angle(-1.0, 0.0, 0.0, 0.0, 0.0) - PI).abs() < 1e-12);
    }

    #[test]
    fn interpolation_wraps_around() {
        let row = [0.0, 1.0, 2.0, 3.0];
        assert!((interpolate_circular(&row, FRAC_PI_2) - 1.0).abs() < 1e-12);
        assert!((interpolate_circular(&row, 7.0 * PI / 4.0) - 1.5).abs() < 1e-12);
        assert!((interpolate_circular(&row, -PI / 4.0) - 1.5).abs() < 1e-12);
    }

    #[test]
    fn position_likelihood_integrates_to_one() {
        let sigma = 0.15;
        let h = 0.005;
        let mut total = 0.0;
        for i in -200..=200 {
            for j in -200..=200 {
                let (x, y) = (f64::from(i) * h, f64::from(j) * h);
                total += log_position_likelihood(x * x + y * y, sigma).exp() * h * h;
            }
        }
        assert!((total - 1.0).abs() < 1e-3, "{total}");
    }
}
