//! Systematic (low-variance) resampling (Probabilistic Robotics, Table 4.4), gated by the
//! effective sample size: resample only when `ESS < threshold · J`.

use crate::particles::Particles;
use objloc_core::rng::{label, stream};
use rand::RngExt;
use rayon::prelude::*;

/// Draws `J` particles with one uniform offset `r ∈ [0, 1/J)` and the comb `r + m/J`: O(J), one
/// random number, and the lowest variance of the standard schemes. The cumulative weights are
/// walked once (ROS AMCL scans them per draw, O(J²)).
pub fn resample_systematic(particles: &mut Particles, seed: u64, step: u64) {
    let n = particles.len();
    resample_systematic_count(particles, n, comb_offset(seed, step));
}

/// The comb's offset, as a fraction `u ∈ [0, 1)` of the stride, for resampling at `step`.
#[must_use]
pub fn comb_offset(seed: u64, step: u64) -> f64 {
    stream(seed, &[label::RESAMPLE, step]).random::<f64>()
}

/// Systematic resampling to `count` particles (teeth at `(u + m) · W / count`), which may
/// differ from the current count (KLD-sampling); weights become uniform.
///
/// The comb's running sums (of the weights and of the teeth) must be rounded the same way
/// whatever the thread count, so both run once, in order; from 65 536 particles on,
/// they only record their values at chunk boundaries, and the walk and the copy then run in
/// parallel, each output chunk resuming both sums from the boundaries: the same particles, bit
/// for bit, as the one sequential walk smaller sets take.
pub fn resample_systematic_count(particles: &mut Particles, count: usize, u: f64) {
    let n = particles.len();
    if n == 0 || count == 0 {
        return;
    }
    // The running sum of the weights ends at their total, rounded as `Iterator::sum` rounds.
    let bounds = (n >= PARALLEL_FROM)
        .then(|| cumulative_bounds(&particles.weight))
        .flatten();
    let total: f64 = match &bounds {
        Some(b) => b[b.len() - 1],
        None => particles.weight.iter().sum(),
    };
    if !(total > 0.0 && total.is_finite()) {
        particles.reset_weights();
        return;
    }
    let stride = total / count as f64;
    let (mut x, mut y, mut theta) = (vec![0.0; count], vec![0.0; count], vec![0.0; count]);
    let p = &*particles;
    let walk = Walk {
        weight: &p.weight,
        stride,
    };
    match bounds {
        Some(bounds) => {
            let starts = teeth_starts(u * stride, stride, count);
            x.par_chunks_mut(COMB_CHUNK)
                .zip(y.par_chunks_mut(COMB_CHUNK))
                .zip(theta.par_chunks_mut(COMB_CHUNK))
                .zip(starts)
                .for_each(|(((x, y), theta), target)| {
                    let (i, cumulative) = walk.resume(&bounds, target);
                    walk.copy(p, [x, y, theta], (i, cumulative, target));
                });
        }
        None => walk.copy(
            p,
            [&mut x, &mut y, &mut theta],
            (0, p.weight[0], u * stride),
        ),
    }
    (particles.x, particles.y, particles.theta) = (x, y, theta);
    let uniform = 1.0 / count as f64;
    particles.weight.resize(count, uniform);
    particles
        .weight
        .par_chunks_mut(COMB_CHUNK)
        .for_each(|w| w.fill(uniform));
}

/// From this many particles on, the walk and the copy run in parallel.
const PARALLEL_FROM: usize = 1 << 16;
/// Particles (and teeth) per chunk of the parallel walk.
const COMB_CHUNK: usize = 1 << 14;

/// The running sum of the weights at the end of each chunk of [`COMB_CHUNK`], as the
/// sequential walk forms it; `None` if a weight is negative or NaN (the sums would not grow,
/// and the sequential walk takes over).
fn cumulative_bounds(weight: &[f64]) -> Option<Vec<f64>> {
    let mut bounds = Vec::with_capacity(weight.len() / COMB_CHUNK + 1);
    let mut cumulative = weight[0];
    let mut valid = true;
    for (b, chunk) in weight.chunks(COMB_CHUNK).enumerate() {
        valid &= chunk.iter().fold(true, |v, &w| v & (w >= 0.0));
        for &w in &chunk[usize::from(b == 0)..] {
            cumulative += w;
        }
        bounds.push(cumulative);
    }
    valid.then_some(bounds)
}

/// The teeth `target` at the start of each chunk of [`COMB_CHUNK`], as the sequential walk
/// forms them (`target += stride` per tooth).
fn teeth_starts(first: f64, stride: f64, count: usize) -> Vec<f64> {
    let mut starts = Vec::with_capacity(count / COMB_CHUNK + 1);
    let mut target = first;
    for m in (0..count).step_by(COMB_CHUNK) {
        starts.push(target);
        for _ in m..(m + COMB_CHUNK).min(count) {
            target += stride;
        }
    }
    starts
}

/// The comb over one set of weights.
struct Walk<'a> {
    weight: &'a [f64],
    stride: f64,
}

impl Walk<'_> {
    /// The walk's state `(i, running sum at i)` when it reaches the tooth `target`: the first
    /// particle whose running sum reaches it (the last if none does), found from the chunk
    /// bounds and then walked to as the sequential walk does.
    fn resume(&self, bounds: &[f64], target: f64) -> (usize, f64) {
        let n = self.weight.len();
        let b = bounds
            .partition_point(|&c| c < target)
            .min(bounds.len() - 1);
        let mut i = b * COMB_CHUNK;
        let mut cumulative = if b == 0 {
            self.weight[0]
        } else {
            bounds[b - 1] + self.weight[i]
        };
        while cumulative < target && i + 1 < n {
            i += 1;
            cumulative += self.weight[i];
        }
        (i, cumulative)
    }

    /// Copies the particle under each tooth from `state = (i, running sum, target)` on.
    fn copy(&self, p: &Particles, [x, y, theta]: [&mut [f64]; 3], state: (usize, f64, f64)) {
        let n = self.weight.len();
        let (mut i, mut cumulative, mut target) = state;
        for ((x, y), t) in x.iter_mut().zip(y.iter_mut()).zip(theta.iter_mut()) {
            while cumulative < target && i + 1 < n {
                i += 1;
                cumulative += self.weight[i];
            }
            (*x, *y, *t) = (p.x[i], p.y[i], p.theta[i]);
            target += self.stride;
        }
    }
}

/// Resamples when the effective sample size falls below `threshold · J`; returns whether it did.
pub fn resample_if_needed(particles: &mut Particles, threshold: f64, seed: u64, step: u64) -> bool {
    if particles.effective_sample_size() < threshold * particles.len() as f64 {
        resample_systematic(particles, seed, step);
        true
    } else {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Each particle is copied ⌊J wᵢ⌋ or ⌈J wᵢ⌉ times: systematic resampling is unbiased
        /// with the smallest possible spread.
        #[test]
        fn copies_follow_the_weights(ws in proptest::collection::vec(0.0..1.0f64, 1..60), seed in 0u64..1000) {
            let total: f64 = ws.iter().sum();
            prop_assume!(total > 1e-6);
            let n = ws.len();
            let mut p = Particles::with_len(n);
            for (j, w) in ws.iter().enumerate() {
                p.x[j] = j as f64;
                p.weight[j] = w / total;
            }
            let expected: Vec<f64> = p.weight.iter().map(|w| w * n as f64).collect();
            resample_systematic(&mut p, seed, 0);
            for j in 0..n {
                let copies = p.x.iter().filter(|&&x| x == j as f64).count() as f64;
                prop_assert!(copies >= expected[j].floor() - 1e-9 - 1.0 && copies <= expected[j].ceil() + 1.0 + 1e-9,
                    "particle {j}: {copies} copies, expected about {}", expected[j]);
            }
            prop_assert!((p.weight.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        }
    }

    /// The comb walked and copied one particle at a time, as in Table 4.4 of Probabilistic
    /// Robotics.
    fn reference(p: &Particles, count: usize, u: f64) -> Particles {
        let total: f64 = p.weight.iter().sum();
        let stride = total / count as f64;
        let mut target = u * stride;
        let mut out = Particles::with_len(count);
        let (mut i, mut cumulative) = (0usize, p.weight[0]);
        for m in 0..count {
            while cumulative < target && i + 1 < p.len() {
                i += 1;
                cumulative += p.weight[i];
            }
            out.set_pose(m, p.pose(i));
            target += stride;
        }
        out
    }

    #[test]
    fn resampling_matches_the_one_at_a_time_comb_on_any_thread_count() {
        let mut rng = stream(3, &[]);
        let mut p = Particles::with_len(100_000);
        for j in 0..p.len() {
            let pose = objloc_core::Se2::new(rng.random(), rng.random(), rng.random());
            p.set_pose(j, pose);
            // Many zero weights: long runs the comb skips.
            p.weight[j] = if j % 7 < 3 { 0.0 } else { rng.random() };
        }
        // Equal weights and u = 0: every tooth lands exactly on a running sum, where any
        // other rounding of either sum picks a different particle.
        let mut ties = p.clone();
        ties.weight.iter_mut().for_each(|w| *w = 1.0);
        for (p, u, count) in [
            (&p, 0.37, 100_000),
            (&p, 0.37, 12_345),
            (&p, 0.37, 150_001),
            (&p, 0.37, 30_000),
            (&ties, 0.0, 100_000),
            (&ties, 0.0, 50_000),
        ] {
            let want = reference(p, count, u);
            for threads in [1, 2, 3] {
                let mut got = p.clone();
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| resample_systematic_count(&mut got, count, u));
                assert_eq!(got, want, "{count} teeth on {threads} threads");
            }
        }
    }

    #[test]
    fn mean_copy_count_is_unbiased() {
        let n = 7;
        let w = [0.05, 0.1, 0.3, 0.05, 0.2, 0.25, 0.05];
        let mut counts = [0.0; 7];
        let trials = 4000;
        for s in 0..trials {
            let mut p = Particles::with_len(n);
            for j in 0..n {
                p.x[j] = j as f64;
                p.weight[j] = w[j];
            }
            resample_systematic(&mut p, 9, s);
            for x in &p.x {
                counts[*x as usize] += 1.0;
            }
        }
        for j in 0..n {
            let mean = counts[j] / f64::from(trials as u32);
            assert!(
                (mean - w[j] * n as f64).abs() < 0.03,
                "particle {j}: {mean}"
            );
        }
    }
}
