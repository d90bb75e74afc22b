//! The prediction step: every particle moves by the odometry increment, perturbed by
//! `sample_motion_model_odometry` (Probabilistic Robotics, Table 5.6).

use crate::global_initialization::CHUNK;
use crate::particles::Particles;
use objloc_core::Se2;
use objloc_core::odometry::{OdometryIncrement, OdometryNoise};
use objloc_core::rng::{label, stream};
use rayon::prelude::*;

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
    particles
        .x
        .par_chunks_mut(CHUNK)
        .zip(particles.y.par_chunks_mut(CHUNK))
        .zip(particles.theta.par_chunks_mut(CHUNK))
        .enumerate()
        .for_each(|(c, ((xs, ys), ts))| {
            let mut rng = stream(seed, &[label::MOTION, step, c as u64]);
            for j in 0..xs.len() {
                let p = inc.sample(noise, &mut rng).apply(&Se2 {
                    x: xs[j],
                    y: ys[j],
                    theta: ts[j],
                });
                xs[j] = p.x;
                ys[j] = p.y;
                ts[j] = p.theta;
            }
        });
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
}
