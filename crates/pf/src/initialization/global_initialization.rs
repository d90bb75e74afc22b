//! Uniform global initialization over the free space `S` of the map: the robot may be anywhere,
//! with any heading (the global localization problem of GLSOR-3D).

use crate::free_space::FreeSpace;
use crate::particles::Particles;
use objloc_core::Se2;
use objloc_core::rng::{label, stream};
use rand::RngExt;
use rayon::prelude::*;

/// Poses drawn per rayon chunk; fixed so that the result does not depend on the thread count.
pub const CHUNK: usize = 4096;

/// Why a particle set could not be initialized.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum InitError {
    /// Rejection sampling found too few free poses: the free space is (nearly) empty.
    #[error(
        "free space covers too little of the map bounds: {accepted} of {tried} uniform draws were free"
    )]
    NoFreeSpace {
        /// Draws that landed in free space.
        accepted: usize,
        /// Draws tried.
        tried: usize,
    },
    /// A pose prior is not finite, or a standard deviation is negative or not finite
    /// (`ParticleFilter::reset_around`).
    #[error("pose prior: {0}")]
    BadPrior(&'static str),
    /// Zero particles were asked for.
    #[error("the particle count must be at least 1")]
    NoParticles,
}

/// Draws `count` poses uniformly over `map`'s free space and uniformly in heading, by
/// rejection sampling within the bounds ([`draw_free_pose`]), so a map whose free space is empty
/// fails instead of looping.
pub fn initialize_uniform(
    free: &FreeSpace,
    count: usize,
    seed: u64,
) -> Result<Particles, InitError> {
    draw_uniform(free, count, seed, &[label::INIT])
}

/// [`initialize_uniform`] with chunk `c`'s draws from the random stream `(seed, path…, c)`,
/// for uniform sets drawn after the start (recovery's candidates).
pub fn draw_uniform(
    free: &FreeSpace,
    count: usize,
    seed: u64,
    path: &[u64],
) -> Result<Particles, InitError> {
    if count == 0 {
        return Err(InitError::NoParticles);
    }
    let mut p = Particles::with_len(count);
    let failures: Vec<(usize, usize)> =
        p.x.par_chunks_mut(CHUNK)
            .zip(p.y.par_chunks_mut(CHUNK))
            .zip(p.theta.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, ((xs, ys), ts))| {
                let mut key = path.to_vec();
                key.push(c as u64);
                let mut rng = stream(seed, &key);
                let mut tried = 0usize;
                for j in 0..xs.len() {
                    let (pose, draws) = draw_free_pose(free, &mut rng);
                    tried += draws;
                    let Some(p) = pose else { return (j, tried) };
                    (xs[j], ys[j], ts[j]) = (p.x, p.y, p.theta);
                }
                (xs.len(), tried)
            })
            .collect();
    let accepted: usize = failures.iter().map(|f| f.0).sum();
    if accepted < count {
        return Err(InitError::NoFreeSpace {
            accepted,
            tried: failures.iter().map(|f| f.1).sum(),
        });
    }
    Ok(p)
}

/// Draws at most this many positions in the bounds per free pose.
pub const MAX_DRAWS: usize = 1000;

/// One pose uniform over the free space (position) and the circle (heading), by rejection within
/// the bounds; `None` after [`MAX_DRAWS`] draws fell outside. Also returns the draws used.
pub fn draw_free_pose<R: rand::Rng + ?Sized>(
    free: &FreeSpace,
    rng: &mut R,
) -> (Option<Se2>, usize) {
    let b = free.map().bounds;
    for draws in 1..=MAX_DRAWS {
        let x = b.min[0] + rng.random::<f64>() * (b.max[0] - b.min[0]);
        let y = b.min[1] + rng.random::<f64>() * (b.max[1] - b.min[1]);
        if free.contains(x, y) {
            return (
                Some(Se2::new(x, y, rng.random::<f64>() * std::f64::consts::TAU)),
                draws,
            );
        }
    }
    (None, MAX_DRAWS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::object_map::{Bounds, MAP_VERSION, MapObject, ObjectMap};

    fn map() -> ObjectMap {
        ObjectMap {
            version: MAP_VERSION,
            bounds: Bounds {
                min: [0.0, 0.0],
                max: [4.0, 2.0],
            },
            free_space: None,
            objects: vec![MapObject {
                id: 1,
                class: "c".into(),
                x: 1.0,
                y: 1.0,
                theta: 0.0,
                radius: Some(0.5),
            }],
        }
    }

    #[test]
    fn particles_are_free_and_cover_the_bounds() {
        let p = initialize_uniform(&FreeSpace::new(&map()), 10_000, 1).unwrap();
        let m = map();
        assert!((0..p.len()).all(|j| m.is_free(p.x[j], p.y[j])));
        let right = p.x.iter().filter(|&&x| x > 2.0).count() as f64 / p.len() as f64;
        // Free area left of x = 2 is 4 − π/4, right of it 4: the share on the right is 4/(8 − π/4).
        let expected = 4.0 / (8.0 - std::f64::consts::FRAC_PI_4);
        assert!((right - expected).abs() < 0.02, "{right} vs {expected}");
    }

    #[test]
    fn same_seed_same_particles() {
        assert_eq!(
            initialize_uniform(&FreeSpace::new(&map()), 9000, 5).unwrap(),
            initialize_uniform(&FreeSpace::new(&map()), 9000, 5).unwrap()
        );
        assert_ne!(
            initialize_uniform(&FreeSpace::new(&map()), 100, 5).unwrap(),
            initialize_uniform(&FreeSpace::new(&map()), 100, 6).unwrap()
        );
    }

    #[test]
    fn an_occupied_map_fails_instead_of_looping() {
        let mut m = map();
        m.objects[0].radius = Some(100.0);
        assert!(matches!(
            initialize_uniform(&FreeSpace::new(&m), 10, 1),
            Err(InitError::NoFreeSpace { .. })
        ));
    }
}
