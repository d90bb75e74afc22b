//! The prediction step: every particle moves by the odometry increment, perturbed by
//! `sample_motion_model_odometry` (Probabilistic Robotics, Table 5.6).
//!
//! The noise's standard deviations depend on the increment only, so they are computed once per
//! step rather than per particle, and the normal draws use the ziggurat method (`rand_distr`),
//! a few times cheaper than the polar method; with a million particles the prediction is one
//! of the largest costs of a step.

use crate::global_initialization::CHUNK;
use crate::particles::Particles;
use objloc_core::Se2;
use objloc_core::angle::wrap_pi;
use objloc_core::odometry::{OdometryIncrement, OdometryNoise};
use objloc_core::rng::{label, stream};
use rand::RngExt;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use std::f64::consts::{PI, TAU};

/// Moves every particle by a noisy copy of the motion from odometry pose `from` to `to`.
/// `step` names the random stream, so that each step draws fresh, reproducible noise.
pub fn predict(
    particles: &mut Particles,
    from: &Se2,
    to: &Se2,
    noise: &OdometryNoise,
    seed: u64,
    step: u64,
) {
    let inc = OdometryIncrement::between(from, to);
    let sd = deviations(&inc, noise);
    particles
        .x
        .par_chunks_mut(CHUNK)
        .zip(particles.y.par_chunks_mut(CHUNK))
        .zip(particles.theta.par_chunks_mut(CHUNK))
        .enumerate()
        .for_each(|(c, ((xs, ys), ts))| {
            let mut rng = stream(seed, &[label::MOTION, step, c as u64]);
            for ((x, y), t) in xs.iter_mut().zip(ys.iter_mut()).zip(ts.iter_mut()) {
                let n: [f64; 3] = [
                    rng.sample(StandardNormal),
                    rng.sample(StandardNormal),
                    rng.sample(StandardNormal),
                ];
                let heading = *t + inc.rot1 - sd[0] * n[0];
                let trans = inc.trans - sd[1] * n[1];
                let (sn, cs) = heading.sin_cos();
                *x += trans * cs;
                *y += trans * sn;
                *t = wrap_near(heading + inc.rot2 - sd[2] * n[2]);
            }
        });
}

/// The standard deviations of `δrot1`, `δtrans`, `δrot2` in Table 5.6 of Probabilistic
/// Robotics. A backwards motion appears as `δrot1 ≈ ±π`; as in ROS AMCL (and
/// [`OdometryIncrement::sample`]) the rotation noise uses the smaller of `δrot` and `δrot − π`.
#[must_use]
pub fn deviations(inc: &OdometryIncrement, noise: &OdometryNoise) -> [f64; 3] {
    let r1 = inc.rot1.abs().min(wrap_pi(inc.rot1 + PI).abs());
    let r2 = inc.rot2.abs().min(wrap_pi(inc.rot2 + PI).abs());
    let t2 = inc.trans * inc.trans;
    [
        (noise.alpha1 * r1 * r1 + noise.alpha2 * t2).sqrt(),
        (noise.alpha3 * t2 + noise.alpha4 * (r1 * r1 + r2 * r2)).sqrt(),
        (noise.alpha1 * r2 * r2 + noise.alpha2 * t2).sqrt(),
    ]
}

/// [`wrap_pi`] for an angle a few turns from the range, by adding or removing whole turns.
#[inline]
pub(crate) fn wrap_near(a: f64) -> f64 {
    if !(-4.0 * PI..=4.0 * PI).contains(&a) {
        return wrap_pi(a);
    }
    let mut a = a;
    while a > PI {
        a -= TAU;
    }
    while a <= -PI {
        a += TAU;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noiseless_prediction_applies_the_relative_motion() {
        let mut p = Particles::with_len(3);
        p.set_pose(1, Se2::new(2.0, 0.0, std::f64::consts::FRAC_PI_2));
        let zero = OdometryNoise {
            alpha1: 0.0,
            alpha2: 0.0,
            alpha3: 0.0,
            alpha4: 0.0,
        };
        predict(
            &mut p,
            &Se2::new(5.0, 5.0, 0.0),
            &Se2::new(6.0, 5.0, 0.1),
            &zero,
            1,
            1,
        );
        // The particle heading north moves one metre north, then turns by 0.1.
        let q = p.pose(1);
        assert!((q.x - 2.0).abs() < 1e-12 && (q.y - 1.0).abs() < 1e-12);
        assert!((q.theta - (std::f64::consts::FRAC_PI_2 + 0.1)).abs() < 1e-12);
    }

    #[test]
    fn noise_has_the_motion_models_spread_and_wraps_headings() {
        let mut p = Particles::with_len(20_000);
        p.theta.iter_mut().for_each(|t| *t = 3.1);
        let noise = OdometryNoise::default();
        let (from, to) = (Se2::new(0.0, 0.0, 0.0), Se2::new(1.0, 0.0, 0.3));
        predict(&mut p, &from, &to, &noise, 4, 0);
        let inc = OdometryIncrement::between(&from, &to);
        let sd = deviations(&inc, &noise);
        let mean_theta = p.theta.iter().map(|t| t.rem_euclid(TAU)).sum::<f64>() / 20_000.0;
        let var_theta = p
            .theta
            .iter()
            .map(|t| (t.rem_euclid(TAU) - mean_theta).powi(2))
            .sum::<f64>()
            / 20_000.0;
        assert!(p.theta.iter().all(|t| *t > -PI && *t <= PI));
        assert!((mean_theta - (3.1 + 0.3)).abs() < 0.01, "{mean_theta}");
        let want = sd[0] * sd[0] + sd[2] * sd[2];
        assert!(
            (var_theta - want).abs() < 0.1 * want,
            "{var_theta} vs {want}"
        );
    }
}
