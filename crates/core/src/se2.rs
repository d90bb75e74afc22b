//! SE(2): planar rigid motions, the pose of a robot or an object on the floor.
//!
//! A pose `T = (x, y, θ)` maps a point `p` in its own frame to the parent frame:
//! `T·p = R(θ)·p + t`. Composition `A * B` first applies `B`, then `A`, so
//! `world_T_sensor = world_T_robot * robot_T_sensor`.

use crate::angle::{angle_diff, wrap_pi};
use serde::{Deserialize, Serialize};
use std::ops::Mul;

/// A planar rigid motion with heading wrapped to `(-π, π]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Se2 {
    /// Translation along x (metres).
    pub x: f64,
    /// Translation along y (metres).
    pub y: f64,
    /// Rotation (radians, counter-clockwise).
    pub theta: f64,
}

impl Se2 {
    /// The identity motion.
    pub const IDENTITY: Se2 = Se2 {
        x: 0.0,
        y: 0.0,
        theta: 0.0,
    };

    /// Builds a pose, wrapping `theta` into `(-π, π]`.
    #[must_use]
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Se2 {
            x,
            y,
            theta: wrap_pi(theta),
        }
    }

    /// The inverse `T⁻¹ = (−R(θ)ᵀ t, −θ)`, so that `T * T⁻¹ = I`.
    #[must_use]
    pub fn inverse(&self) -> Se2 {
        let (s, c) = self.theta.sin_cos();
        Se2::new(
            -(c * self.x + s * self.y),
            s * self.x - c * self.y,
            -self.theta,
        )
    }

    /// The action on a point: `R(θ)·p + t`.
    #[must_use]
    pub fn transform_point(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.theta.sin_cos();
        [c * p[0] - s * p[1] + self.x, s * p[0] + c * p[1] + self.y]
    }

    /// The rotation alone applied to a vector: `R(θ)·v`.
    #[must_use]
    pub fn rotate_vector(&self, v: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.theta.sin_cos();
        [c * v[0] - s * v[1], s * v[0] + c * v[1]]
    }

    /// The relative motion `self⁻¹ * other`: where `other` is, seen from `self`.
    #[must_use]
    pub fn between(&self, other: &Se2) -> Se2 {
        self.inverse() * *other
    }

    /// The exponential map from the tangent vector `(v_x, v_y, ω)` (twist over unit time).
    ///
    /// `exp(v, ω) = (V(ω)·v, ω)` with `V(ω) = [[sin ω/ω, −(1−cos ω)/ω], [(1−cos ω)/ω, sin ω/ω]]`,
    /// using the series limits near `ω = 0`.
    #[must_use]
    pub fn exp(tangent: [f64; 3]) -> Se2 {
        let [vx, vy, w] = tangent;
        let (a, b) = if w.abs() < 1e-9 {
            (1.0 - w * w / 6.0, w / 2.0)
        } else {
            (w.sin() / w, (1.0 - w.cos()) / w)
        };
        Se2::new(a * vx - b * vy, b * vx + a * vy, w)
    }

    /// The logarithm, inverse of [`Se2::exp`] for `θ ∈ (-π, π]`.
    #[must_use]
    pub fn log(&self) -> [f64; 3] {
        let w = self.theta;
        let (a, b) = if w.abs() < 1e-9 {
            (1.0 - w * w / 6.0, w / 2.0)
        } else {
            (w.sin() / w, (1.0 - w.cos()) / w)
        };
        // V⁻¹ = 1/(a² + b²) · [[a, b], [−b, a]].
        let det = a * a + b * b;
        [
            (a * self.x + b * self.y) / det,
            (-b * self.x + a * self.y) / det,
            w,
        ]
    }

    /// Euclidean distance between the translations of two poses.
    #[must_use]
    pub fn distance(&self, other: &Se2) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }

    /// Absolute heading difference in `[0, π]`.
    #[must_use]
    pub fn heading_error(&self, other: &Se2) -> f64 {
        angle_diff(self.theta, other.theta).abs()
    }

    /// The 3×3 homogeneous matrix `[[R, t], [0, 1]]`.
    #[must_use]
    pub fn to_matrix(&self) -> nalgebra::Matrix3<f64> {
        let (s, c) = self.theta.sin_cos();
        nalgebra::Matrix3::new(c, -s, self.x, s, c, self.y, 0.0, 0.0, 1.0)
    }

    /// True when every component is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }
}

impl Mul for Se2 {
    type Output = Se2;

    /// Composition `A * B = (R_A t_B + t_A, θ_A + θ_B)`.
    #[allow(clippy::suspicious_arithmetic_impl)] // rotations compose by adding angles
    fn mul(self, rhs: Se2) -> Se2 {
        let [x, y] = self.transform_point([rhs.x, rhs.y]);
        Se2::new(x, y, self.theta + rhs.theta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn pose() -> impl Strategy<Value = Se2> {
        (-50.0..50.0f64, -50.0..50.0f64, -10.0..10.0f64).prop_map(|(x, y, t)| Se2::new(x, y, t))
    }

    fn close(a: &Se2, b: &Se2) -> bool {
        a.distance(b) < 1e-9 && a.heading_error(b) < 1e-9
    }

    proptest! {
        #[test]
        fn identity_is_neutral(a in pose()) {
            prop_assert!(close(&(a * Se2::IDENTITY), &a));
            prop_assert!(close(&(Se2::IDENTITY * a), &a));
        }

        #[test]
        fn inverse_cancels(a in pose()) {
            prop_assert!(close(&(a * a.inverse()), &Se2::IDENTITY));
            prop_assert!(close(&(a.inverse() * a), &Se2::IDENTITY));
        }

        #[test]
        fn composition_is_associative(a in pose(), b in pose(), c in pose()) {
            prop_assert!(close(&((a * b) * c), &(a * (b * c))));
        }

        #[test]
        fn action_respects_composition(a in pose(), b in pose(), px in -10.0..10.0f64, py in -10.0..10.0f64) {
            let lhs = (a * b).transform_point([px, py]);
            let rhs = a.transform_point(b.transform_point([px, py]));
            prop_assert!((lhs[0] - rhs[0]).abs() < 1e-9 && (lhs[1] - rhs[1]).abs() < 1e-9);
        }

        #[test]
        fn action_matches_the_matrix(a in pose(), px in -10.0..10.0f64, py in -10.0..10.0f64) {
            let p = a.to_matrix() * nalgebra::Vector3::new(px, py, 1.0);
            let q = a.transform_point([px, py]);
            prop_assert!((p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9);
        }

        #[test]
        fn exp_log_round_trip(a in pose()) {
            prop_assert!(close(&Se2::exp(a.log()), &a));
        }

        #[test]
        fn between_recovers_the_second(a in pose(), b in pose()) {
            prop_assert!(close(&(a * a.between(&b)), &b));
        }

        #[test]
        fn heading_is_always_wrapped(a in pose(), b in pose()) {
            let c = a * b;
            prop_assert!(c.theta > -std::f64::consts::PI && c.theta <= std::f64::consts::PI);
        }
    }

    #[test]
    fn a_quarter_turn_moves_x_onto_y() {
        let t = Se2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
        let p = t.transform_point([1.0, 0.0]);
        assert!((p[0] - 1.0).abs() < 1e-12 && (p[1] - 3.0).abs() < 1e-12);
    }
}
