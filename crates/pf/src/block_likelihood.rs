//! The linear-domain likelihoods of [`crate::linear_update`] for a block of particles at once,
//! from the candidates [`BlockGate`] gathers: the gate and the scaled `p(z_n | s, o_k)` of
//! Eq. 4–7 are taken slot by slot over the block's particles, and each particle's joint
//! likelihood (Eq. 5 as a permanent) from its own hits. The hits, their order and their
//! entries are the per-particle path's, so the likelihoods are its bits.

use crate::block_gating::BlockGate;
use crate::landmark_index::LandmarkIndex;
use crate::linear_update::{FrameTables, Scratch};

impl FrameTables<'_> {
    /// The likelihoods of the block of particles `(x, y, θ)` into `out`; through the block's
    /// candidates when it is compact enough (true), else particle by particle (false).
    pub(crate) fn block_likelihoods(
        &self,
        [x, y, theta]: [&[f64]; 3],
        index: &LandmarkIndex,
        g: &mut BlockGate,
        s: &mut Scratch,
        out: &mut [f64],
    ) -> bool {
        let compact = g.gather(
            x,
            y,
            theta,
            self.positions,
            index,
            self.centre_gate2,
            self.needs_view,
        );
        if !compact {
            for (j, l) in out.iter_mut().enumerate() {
                *l = self.likelihood_rotated(x[j], y[j], [g.sn[j], g.cs[j]], index, s);
            }
            return false;
        }
        g.weigh(|n, k, p, d2, view| {
            let view = if self.needs_view { view } else { 0.0 };
            let d2 = self.gate(index, k, p, d2, view)?;
            Some(self.entry(n, &index.landmarks[k], d2, view))
        });
        for (j, l) in out.iter_mut().enumerate() {
            *l = self.gathered_likelihood(j, g, s);
        }
        true
    }

    /// Particle `j`'s likelihood from the block's weighed candidates.
    fn gathered_likelihood(&self, j: usize, g: &BlockGate, s: &mut Scratch) -> f64 {
        s.hits.clear();
        let mut rows_hit = 0;
        for n in 0..self.positions.len() {
            let before = s.hits.len();
            for (slot, k) in g.candidates(n) {
                if let Some(e) = g.entry(slot, j) {
                    s.hits.push((n, k, e));
                }
            }
            if !self.row_explained(s.hits.len() > before, &mut rows_hit) {
                return 0.0;
            }
        }
        self.joint(s, rows_hit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::landmark_likelihood::Appearance;
    use crate::object_update::ObjectUpdateConfig;
    use std::f64::consts::TAU;

    /// Blocks of particles gathered at once give every particle the bits of the per-particle
    /// path: converged and spread clouds, particles off the map and not finite, with and
    /// without appearance, clutter, the precise mixture and observation offsets.
    #[test]
    fn block_gating_gives_the_per_particle_bits() {
        use crate::object_update::Clutter;
        use crate::synthetic_scene::build_scene;
        use objloc_core::rng::stream;
        use rand::RngExt;
        let scene = build_scene(300, 5, 4);
        let mut index = LandmarkIndex::new(&scene.map, 0.9);
        let mut rng = stream(9, &[]);
        let bins = 36;
        let offsets: Vec<[f64; 2]> = (0..index.classes.len() * bins)
            .map(|_| [0.3 * rng.random::<f64>() - 0.2, 0.1 * rng.random::<f64>()])
            .collect();
        let side = scene.map.bounds.max[0];
        let (mut compact, mut spread, mut compared) = (0, 0, 0);
        for (clutter, offsets, precise) in [
            (None, None, None),
            (None, Some(offsets.clone()), Some((0.03, 0.3))),
            (Some((0.02, 0.9)), None, Some((0.05, 0.5))),
            (Some((0.02, 0.9)), Some(offsets), None),
        ] {
            index
                .set_observation_offsets(
                    offsets.map(|offsets| crate::ObservationOffsets { bins, offsets }),
                )
                .unwrap();
            let cfg = ObjectUpdateConfig {
                clutter: clutter.map(|(density, detection_probability)| Clutter {
                    density,
                    detection_probability,
                }),
                precise: precise
                    .map(|(sigma, weight)| crate::object_update::PrecisePosition { sigma, weight }),
                ..ObjectUpdateConfig::default()
            };
            for f in scene.frames.iter().step_by(16) {
                for app in [&Appearance::None, &f.class, &f.view] {
                    let tables = FrameTables::new(&f.positions, app, &cfg, &index).unwrap();
                    for spread_m in [0.05, 0.4, side] {
                        let n = 2 * crate::block_gating::BLOCK + 7;
                        let mut pose: [Vec<f64>; 3] = Default::default();
                        for _ in 0..n {
                            pose[0].push(f.pose.x + spread_m * (rng.random::<f64>() - 0.5));
                            pose[1].push(f.pose.y + spread_m * (rng.random::<f64>() - 0.5));
                            pose[2].push(
                                f.pose.theta + spread_m.min(1.0) * (rng.random::<f64>() - 0.5),
                            );
                        }
                        pose[0][3] = f64::NAN;
                        pose[1][5] = 1e300;
                        pose[0][9] = -3.0;
                        pose[2][70] += 3.0 * TAU;
                        let (mut s, mut g) = (Scratch::default(), BlockGate::default());
                        let mut got = vec![0.0; n];
                        for (b, out) in got.chunks_mut(crate::block_gating::BLOCK).enumerate() {
                            let r = b * crate::block_gating::BLOCK
                                ..b * crate::block_gating::BLOCK + out.len();
                            let p = [&pose[0][r.clone()], &pose[1][r.clone()], &pose[2][r]];
                            if tables.block_likelihoods(p, &index, &mut g, &mut s, out) {
                                compact += 1;
                            } else {
                                spread += 1;
                            }
                        }
                        for j in 0..n {
                            let want = tables
                                .likelihood(pose[0][j], pose[1][j], pose[2][j], &index, &mut s);
                            assert_eq!(
                                got[j].to_bits(),
                                want.to_bits(),
                                "particle {j}: {} vs {want}",
                                got[j]
                            );
                            compared += usize::from(want > 0.0);
                        }
                    }
                }
            }
        }
        assert!(
            compact > 150 && spread > 150 && compared > 10_000,
            "{compact} {spread} {compared}"
        );
    }
}
