//! Seeded random streams: every random draw in objloc comes from one of these.
//!
//! A stream is named by the user's seed and a path of integers (e.g. `[step, chunk]`), mixed by
//! SplitMix64 into the state of a PCG-64 generator. Parallel code gives each fixed-size chunk of
//! work its own stream, so the output is bit-identical for any number of threads.

use rand_pcg::Pcg64Mcg;

/// The generator type used throughout objloc.
pub type Rng = Pcg64Mcg;

/// Well-known stream labels, so that unrelated consumers of one seed never share a stream.
pub mod label {
    /// Global initialization of a particle set.
    pub const INIT: u64 = 1;
    /// Motion-model sampling.
    pub const MOTION: u64 = 2;
    /// Resampling.
    pub const RESAMPLE: u64 = 3;
    /// Anchor selection of the estimate.
    pub const ESTIMATE: u64 = 4;
    /// The simulator's odometry noise.
    pub const SIM_ODOMETRY: u64 = 5;
    /// The simulator's observation noise.
    pub const SIM_OBSERVATION: u64 = 6;
    /// Random-particle injection (augmented MCL).
    pub const INJECT: u64 = 7;
    /// Sensor rendering noise.
    pub const SENSOR: u64 = 8;
    /// Scan-matcher sampling.
    pub const MATCHER: u64 = 9;
    /// Experiment-level draws (layouts, trial perturbations).
    pub const EXPERIMENT: u64 = 10;
    /// The simulator's path variation (waypoint jitter).
    pub const SIM_PATH: u64 = 11;
    /// World generation (rooms, doors, furniture, tours).
    pub const WORLD_GEN: u64 = 12;
}

/// One SplitMix64 step: a bijective 64-bit mixer with good avalanche.
#[must_use]
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The generator for `seed` and the stream path `path`.
#[must_use]
pub fn stream(seed: u64, path: &[u64]) -> Rng {
    let mut h = splitmix64(seed);
    for &p in path {
        h = splitmix64(h ^ splitmix64(p.wrapping_add(0x632B_E59B_D9B4_E019)));
    }
    let lo = splitmix64(h ^ 0xA076_1D64_78BD_642F);
    let state = (u128::from(h) << 64) | u128::from(lo);
    Pcg64Mcg::new(state | 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn same_path_same_numbers_other_path_other_numbers() {
        let a: Vec<u64> = (0..4)
            .map({
                let mut r = stream(7, &[1, 2]);
                move |_| r.random()
            })
            .collect();
        let b: Vec<u64> = (0..4)
            .map({
                let mut r = stream(7, &[1, 2]);
                move |_| r.random()
            })
            .collect();
        let c: Vec<u64> = (0..4)
            .map({
                let mut r = stream(7, &[2, 1]);
                move |_| r.random()
            })
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
