//! The odometry motion model of Probabilistic Robotics (Thrun, Burgard, Fox 2005, Sec. 5.4),
//! used by the particle filter's prediction and by the simulator's odometry noise alike.
//!
//! A motion between two odometry poses is decomposed into a first rotation `δrot1`, a translation
//! `δtrans` and a second rotation `δrot2` (Table 5.5). `sample_motion_model_odometry` (Table 5.6)
//! perturbs each with zero-mean Gaussian noise of variance
//! `α1·δrot1² + α2·δtrans²`, `α3·δtrans² + α4·(δrot1² + δrot2²)`, `α1·δrot2² + α2·δtrans²`.

use crate::angle::{angle_diff, wrap_pi};
use crate::se2::Se2;
use rand::Rng;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// The four noise parameters α1..α4 of the odometry motion model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OdometryNoise {
    /// α1: rotation noise from rotation (rad²/rad²).
    pub alpha1: f64,
    /// α2: rotation noise from translation (rad²/m²).
    pub alpha2: f64,
    /// α3: translation noise from translation (m²/m²).
    pub alpha3: f64,
    /// α4: translation noise from rotation (m²/rad²).
    pub alpha4: f64,
}

impl Default for OdometryNoise {
    /// Moderate wheel-odometry noise, close to ROS AMCL's defaults (0.2 as standard-deviation
    /// factors there; here variances, so 0.04 ≈ 0.2²).
    fn default() -> Self {
        OdometryNoise {
            alpha1: 0.04,
            alpha2: 0.01,
            alpha3: 0.01,
            alpha4: 0.01,
        }
    }
}

impl OdometryNoise {
    /// True when all four parameters are finite and non-negative.
    #[must_use]
    pub fn is_valid(&self) -> bool {
        [self.alpha1, self.alpha2, self.alpha3, self.alpha4]
            .iter()
            .all(|a| a.is_finite() && *a >= 0.0)
    }
}

/// A motion as (δrot1, δtrans, δrot2), Table 5.5 of Probabilistic Robotics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometryIncrement {
    /// First rotation, towards the direction of travel (radians).
    pub rot1: f64,
    /// Translation (metres).
    pub trans: f64,
    /// Second rotation, to the final heading (radians).
    pub rot2: f64,
}

/// Below this translation (metres) the direction of travel is undefined and `δrot1 = 0`.
const MIN_TRANSLATION: f64 = 1e-6;

impl OdometryIncrement {
    /// Decomposes the motion from odometry pose `from` to odometry pose `to`.
    #[must_use]
    pub fn between(from: &Se2, to: &Se2) -> Self {
        let (dx, dy) = (to.x - from.x, to.y - from.y);
        let trans = dx.hypot(dy);
        let rot1 = if trans < MIN_TRANSLATION {
            0.0
        } else {
            angle_diff(dy.atan2(dx), from.theta)
        };
        let rot2 = angle_diff(to.theta - from.theta, rot1);
        OdometryIncrement { rot1, trans, rot2 }
    }

    /// Applies the increment to a pose: rotate by `rot1`, move `trans`, rotate by `rot2`.
    #[must_use]
    pub fn apply(&self, pose: &Se2) -> Se2 {
        let heading = pose.theta + self.rot1;
        Se2::new(
            pose.x + self.trans * heading.cos(),
            pose.y + self.trans * heading.sin(),
            heading + self.rot2,
        )
    }

    /// Draws a noisy version of this increment (Table 5.6). A backwards motion appears as
    /// `δrot1 ≈ ±π`; as in ROS AMCL the rotation noise uses the smaller of `δrot1` and `δrot1 − π`,
    /// so that driving backwards is not penalised as a half turn.
    pub fn sample<R: Rng + ?Sized>(&self, noise: &OdometryNoise, rng: &mut R) -> OdometryIncrement {
        let r1 = self
            .rot1
            .abs()
            .min(wrap_pi(self.rot1 + std::f64::consts::PI).abs());
        let r2 = self
            .rot2
            .abs()
            .min(wrap_pi(self.rot2 + std::f64::consts::PI).abs());
        let t = self.trans;
        let sd_rot1 = (noise.alpha1 * r1 * r1 + noise.alpha2 * t * t).sqrt();
        let sd_trans = (noise.alpha3 * t * t + noise.alpha4 * (r1 * r1 + r2 * r2)).sqrt();
        let sd_rot2 = (noise.alpha1 * r2 * r2 + noise.alpha2 * t * t).sqrt();
        OdometryIncrement {
            rot1: self.rot1 - sd_rot1 * standard_normal(rng),
            trans: self.trans - sd_trans * standard_normal(rng),
            rot2: self.rot2 - sd_rot2 * standard_normal(rng),
        }
    }
}

/// One standard normal draw by the polar Box–Muller method: deterministic given the stream,
/// and independent of any distribution crate's internal algorithm changes.
pub fn standard_normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    loop {
        let u: f64 = rng.random::<f64>() * 2.0 - 1.0;
        let v: f64 = rng.random::<f64>() * 2.0 - 1.0;
        let s = u * u + v * v;
        // Accepts with probability π/4; the expected number of rounds is 1.27.
        if s > 0.0 && s < 1.0 {
            return u * (-2.0 * s.ln() / s).sqrt();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::stream;

    #[test]
    fn decomposition_then_application_is_exact() {
        let a = Se2::new(1.0, 2.0, 0.3);
        for b in [
            Se2::new(2.0, 2.5, -1.0),
            Se2::new(1.0, 2.0, 2.0),
            Se2::new(0.0, 1.0, 0.3),
        ] {
            let back = OdometryIncrement::between(&a, &b).apply(&a);
            assert!(
                back.distance(&b) < 1e-12 && back.heading_error(&b) < 1e-12,
                "{b:?} -> {back:?}"
            );
        }
    }

    #[test]
    fn the_increment_is_frame_independent() {
        let (a, b) = (Se2::new(1.0, 2.0, 0.3), Se2::new(2.0, 2.5, -1.0));
        let g = Se2::new(-4.0, 7.0, 2.2);
        let i1 = OdometryIncrement::between(&a, &b);
        let i2 = OdometryIncrement::between(&(g * a), &(g * b));
        assert!(
            (i1.rot1 - i2.rot1).abs() < 1e-9
                && (i1.trans - i2.trans).abs() < 1e-9
                && (i1.rot2 - i2.rot2).abs() < 1e-9
        );
    }

    #[test]
    fn sampled_translation_has_the_model_variance() {
        let inc = OdometryIncrement {
            rot1: 0.0,
            trans: 1.0,
            rot2: 0.0,
        };
        let noise = OdometryNoise {
            alpha1: 0.0,
            alpha2: 0.0,
            alpha3: 0.04,
            alpha4: 0.0,
        };
        let mut rng = stream(3, &[1]);
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| inc.sample(&noise, &mut rng).trans).collect();
        let mean = xs.iter().sum::<f64>() / f64::from(n);
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / f64::from(n - 1);
        assert!((mean - 1.0).abs() < 0.005, "mean {mean}");
        assert!((var - 0.04).abs() < 0.002, "var {var}");
    }

    #[test]
    fn standard_normal_moments() {
        let mut rng = stream(11, &[]);
        let n = 50_000;
        let xs: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / f64::from(n);
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / f64::from(n);
        assert!(
            mean.abs() < 0.02 && (var - 1.0).abs() < 0.03,
            "{mean} {var}"
        );
    }
}
