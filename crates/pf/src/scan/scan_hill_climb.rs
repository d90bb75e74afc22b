//! The dense start's candidates moved to the peaks of the scan's likelihood.
//!
//! A uniform start of hundreds of thousands of particles over a building still leaves the
//! true pose between them: at 500 per m² over 2π of heading, on average 0.2 particles lie
//! within 0.1 m and 2° of it (500 · 0.2² · 4/360), so 60 beams score its nearest particles
//! far below its peak, while some particle happens to sit on the peak of a look-alike place. The first resampling
//! then keeps the look-alike and drops the truth, which later scans would have told apart.
//! Climbing the heaviest candidates to their local maxima first lets every place compete at
//! its peak — the scan-matched proposal of Grisetti et al. (2007) applied to the start.
//!
//! Each climb is coordinate ascent on `ln p(z | s, m)` over `(x, y, θ)`: a move of one step
//! along ±x, ±y or ±θ is taken when it raises the score, and the steps halve when none does,
//! from 0.2 m and 4° down to 1.25 cm and 0.25°. A climbed particle's weight is multiplied by
//! `exp(β (ln p(z | s*) − ln p(z | s)))` for the exponent `β` its update used, so the weights
//! stay `p(z | s)^β` at the poses the particles now hold.

use crate::particles::Particles;
use rayon::prelude::*;

/// Largest and smallest steps of a climb (metres, radians).
const START_STEP: (f64, f64) = (0.2, 4.0 * std::f64::consts::PI / 180.0);
const END_STEP: (f64, f64) = (0.0125, 0.25 * std::f64::consts::PI / 180.0);

/// The pose of the local maximum of `score` reached from `(x, y, θ)`, with its score.
#[must_use]
pub fn climb(pose: [f64; 3], score: &impl Fn(f64, f64, f64) -> f64) -> ([f64; 3], f64) {
    let mut p = pose;
    let mut best = score(p[0], p[1], p[2]);
    let (mut d, mut a) = START_STEP;
    while d >= END_STEP.0 && a >= END_STEP.1 {
        let mut moved = false;
        for (axis, step) in [(0, d), (0, -d), (1, d), (1, -d), (2, a), (2, -a)] {
            let mut q = p;
            q[axis] += step;
            let s = score(q[0], q[1], q[2]);
            if s > best {
                (p, best, moved) = (q, s, true);
            }
        }
        if !moved {
            (d, a) = (d / 2.0, a / 2.0);
        }
    }
    p[2] = objloc_core::angle::wrap_pi(p[2]);
    (p, best)
}

/// Climbs the `count` heaviest particles (ties by index) to their local maxima of `score`
/// and reweights them by `exp(exponent · gain)`, then normalizes. Deterministic: no random
/// draws, and the result does not depend on the thread count.
pub fn climb_heaviest(
    particles: &mut Particles,
    count: usize,
    exponent: f64,
    score: impl Fn(f64, f64, f64) -> f64 + Sync,
) {
    let mut order: Vec<usize> = (0..particles.len())
        .filter(|&j| particles.weight[j] > 0.0)
        .collect();
    let count = count.min(order.len());
    if count == 0 {
        return;
    }
    order.select_nth_unstable_by(count - 1, |&a, &b| {
        particles.weight[b]
            .total_cmp(&particles.weight[a])
            .then(a.cmp(&b))
    });
    order.truncate(count);
    let climbed: Vec<([f64; 3], f64)> = order
        .par_iter()
        .map(|&j| {
            let start = [particles.x[j], particles.y[j], particles.theta[j]];
            let before = score(start[0], start[1], start[2]);
            let (p, after) = climb(start, &score);
            (p, after - before)
        })
        .collect();
    let top = climbed
        .iter()
        .zip(&order)
        .map(|((_, gain), &j)| particles.weight[j].ln() + exponent * gain)
        .fold(f64::NEG_INFINITY, f64::max);
    let w_max = particles.weight.iter().copied().fold(0.0, f64::max).ln();
    // Rescale everything by the largest new weight so the gains cannot overflow.
    let shift = top.max(w_max);
    for w in &mut particles.weight {
        *w = (w.ln() - shift).exp();
    }
    for ((p, gain), &j) in climbed.iter().zip(&order) {
        particles.x[j] = p[0];
        particles.y[j] = p[1];
        particles.theta[j] = p[2];
        particles.weight[j] *= (exponent * gain).exp();
    }
    let total: f64 = particles.weight.iter().sum();
    if total > 0.0 && total.is_finite() {
        particles.weight.iter_mut().for_each(|w| *w /= total);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scan_likelihood_field::tests::{room, scan_from};
    use crate::scan_likelihood_field::{LikelihoodField, LikelihoodFieldConfig};
    use objloc_core::Se2;
    use objloc_core::angle::angle_diff;

    #[test]
    fn a_climb_ends_on_the_peak_of_a_smooth_score() {
        let peak = [1.03, -0.52, 0.2];
        let score = |x: f64, y: f64, t: f64| {
            -((x - peak[0]).powi(2) + 2.0 * (y - peak[1]).powi(2) + 3.0 * (t - peak[2]).powi(2))
        };
        let (p, s) = climb([1.3, -0.2, 0.05], &score);
        assert!((p[0] - peak[0]).abs() < 0.013 && (p[1] - peak[1]).abs() < 0.013);
        assert!((p[2] - peak[2]).abs() < 0.005, "{p:?}");
        assert!(s > score(1.3, -0.2, 0.05) && s <= 0.0);
    }

    #[test]
    fn the_heaviest_particles_climb_to_the_true_pose_and_gain_weight() {
        let (f, _) = room();
        let truth = Se2::new(4.0, 2.5, 0.7);
        let scan = scan_from(&f, truth);
        let lf = LikelihoodField::new(f, LikelihoodFieldConfig::default()).unwrap();
        let ends = lf.end_points(&scan);
        // Two near misses of the truth and a spread of others, weighed by the scan.
        let mut p = Particles::with_len(200);
        for j in 0..p.len() {
            let k = j as f64;
            p.set_pose(
                j,
                Se2::new(0.3 + (k * 0.37) % 5.4, 0.3 + (k * 0.71) % 3.4, k),
            );
        }
        p.set_pose(10, Se2::new(4.09, 2.44, 0.55));
        p.set_pose(11, Se2::new(3.93, 2.57, 0.82));
        lf.update(&mut p, &scan);
        let before = p.clone();
        let score = |x: f64, y: f64, t: f64| lf.log_likelihood(x, y, t, &ends);
        climb_heaviest(&mut p, 2, 1.0, score);
        // The others keep their poses and their weights' ratios; the weights still sum to one.
        let k = (12..200)
            .max_by(|&a, &b| before.weight[a].total_cmp(&before.weight[b]))
            .unwrap();
        for j in [10, 11] {
            let q = p.pose(j);
            assert!(q.distance(&truth) < 0.04, "{j}: {q:?}");
            assert!(
                angle_diff(q.theta, truth.theta).abs() < 1.5_f64.to_radians(),
                "{q:?}"
            );
            assert!(p.weight[j] / p.weight[k] > before.weight[j] / before.weight[k]);
        }
        assert_eq!(p.pose(k), before.pose(k));
        let ratio = |q: &Particles| q.weight[k] / q.weight[k + 1 - usize::from(k == 199) * 2];
        assert!((ratio(&p) / ratio(&before) - 1.0).abs() < 1e-9);
        assert!((p.weight.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // A tempered climb gains the exponent's share of the log-weight a full one gains.
        let mut t = before.clone();
        climb_heaviest(&mut t, 2, 0.3, score);
        assert_eq!(t.pose(10), p.pose(10));
        let gain = |q: &Particles| {
            (q.weight[10] / q.weight[k]).ln() - (before.weight[10] / before.weight[k]).ln()
        };
        assert!(gain(&p) > 1.0, "{}", gain(&p));
        assert!((gain(&t) - 0.3 * gain(&p)).abs() < 1e-6 * gain(&p));
    }
}
