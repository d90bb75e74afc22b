//! Sums over the particles in fixed chunks: each chunk's partial sums in parallel, then the
//! partials added in chunk order, so a sum has the same bits on any number of threads.

use crate::global_initialization::CHUNK;
use crate::particles::Particles;
use rayon::prelude::*;

/// One fixed chunk of the particle arrays.
#[derive(Clone, Copy)]
pub(super) struct Chunk<'a> {
    x: &'a [f64],
    y: &'a [f64],
    theta: &'a [f64],
    weight: &'a [f64],
}

impl<'a> Chunk<'a> {
    /// The chunk's particles as `(x, y, θ, w)`.
    pub(super) fn iter(self) -> impl Iterator<Item = (f64, f64, f64, f64)> + 'a {
        let Chunk {
            x,
            y,
            theta,
            weight,
        } = self;
        x.iter()
            .zip(y)
            .zip(theta)
            .zip(weight)
            .map(|(((&x, &y), &t), &w)| (x, y, t, w))
    }
}

/// The sums `f(chunk)` of every fixed chunk of particles, computed in parallel and added chunk
/// by chunk in order, so the result has the same bits on any number of threads.
pub(super) fn sum_over_chunks<const N: usize>(
    p: &Particles,
    f: impl Fn(Chunk<'_>) -> [f64; N] + Sync,
) -> [f64; N] {
    let partial: Vec<[f64; N]> =
        p.x.par_chunks(CHUNK)
            .zip(p.y.par_chunks(CHUNK))
            .zip(p.theta.par_chunks(CHUNK))
            .zip(p.weight.par_chunks(CHUNK))
            .map(|(((x, y), theta), weight)| {
                f(Chunk {
                    x,
                    y,
                    theta,
                    weight,
                })
            })
            .collect();
    partial.iter().fold([0.0; N], |mut t, a| {
        t.iter_mut().zip(a).for_each(|(t, a)| *t += a);
        t
    })
}
