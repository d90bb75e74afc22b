//! The linear-domain likelihoods of [`crate::linear_update`] for a block of particles at once,
//! from the candidates [`BlockGate`] gathers: the gate and the scaled `p(z_n | s, o_k)` of
//! Eq. 4–7 are taken slot by slot over the block's particles, and each particle's joint
//! likelihood (Eq. 5 as a permanent) by the [`Plan`] of its hit pattern. The hits, their order
//! and their entries are the per-particle path's, so the likelihoods are its bits.

use crate::block_gating::{BlockGate, Slot};
use crate::block_plan::{Frame, Plan, Source};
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
        g.weigh(|n, k, slot| self.weigh_slot(index, n, k, slot));
        let frame = Frame {
            rows: self.positions.len(),
            slots: g.slots(),
            clutter: &self.clutter,
            association: self.cfg.association,
        };
        // Blocks of a converged cloud mostly gather the same candidates: their plans carry
        // over (a plan depends on the slots, the frame and the pattern only).
        if s.plan_slots != g.slots() {
            s.plans.clear();
            s.plan_slots.clear();
            s.plan_slots.extend_from_slice(g.slots());
        }
        for (j, l) in out.iter_mut().enumerate() {
            if g.is_outlier(j) {
                *l = self.likelihood_rotated(x[j], y[j], [g.sn[j], g.cs[j]], index, s);
                continue;
            }
            let (gated, positive) = g.pattern(j);
            let at = match s.plans.iter().position(|p| p.0 == gated && p.1 == positive) {
                Some(at) => at,
                None => {
                    s.plans
                        .push((gated, positive, Plan::new(&frame, gated, positive)));
                    s.plans.len() - 1
                }
            };
            let value = |src| match src {
                Source::Slot(slot) => g.entry_value(slot, j),
                Source::Clutter(n) => self.clutter[n],
            };
            *l = s.plans[at]
                .2
                .evaluate(value, self.cfg.association, &mut s.a, &mut s.dp);
        }
        true
    }

    /// The gate and the entries of one slot (observation `n`, object `k`) over the block, as
    /// [`FrameTables::gate`] and [`FrameTables::entry`] per particle, with the slot's appearance
    /// row looked up once.
    fn weigh_slot(&self, index: &LandmarkIndex, n: usize, k: usize, slot: Slot<'_>) {
        let o = &index.landmarks[k];
        let appearance = self.appearance.class_row(n, o.class);
        for j in 0..slot.d2.len() {
            if slot.d2[j] == f64::INFINITY {
                continue;
            }
            let view = if self.needs_view { slot.view[j] } else { 0.0 };
            let p = [slot.p[0][j], slot.p[1][j]];
            match self.gate(index, k, p, slot.d2[j], view) {
                Some(d2) => {
                    let log_a = self.offset[n] + appearance.log_likelihood(view);
                    slot.entry[j] = self.scaled(n, log_a, d2);
                }
                None => slot.d2[j] = f64::INFINITY,
            }
        }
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
        let mut scene = build_scene(300, 5, 4);
        // A tight cluster of four objects, seen from two poses: every observation gates every
        // one of them (one group of all rows).
        let c = scene.frames[0].pose;
        for i in 0..4 {
            let mut o = scene.map.objects[i].clone();
            (o.id, o.x, o.y) = (
                1000 + i as u32,
                c.x + 1.0 + 0.3 * i as f64,
                c.y + 0.2 * (i % 2) as f64,
            );
            scene.map.objects.push(o);
        }
        for dx in [0.0, 0.3] {
            let pose = objloc_core::Se2::new(c.x + dx, c.y, c.theta);
            scene
                .frames
                .push(crate::synthetic_scene::observe(&scene.map, pose, 5));
        }
        let index0 = LandmarkIndex::new(&scene.map, 0.9);
        let mut rng = stream(9, &[]);
        let bins = 36;
        let offsets: Vec<[f64; 2]> = (0..index0.classes.len() * bins)
            .map(|_| [0.3 * rng.random::<f64>() - 0.2, 0.1 * rng.random::<f64>()])
            .collect();
        let side = scene.map.bounds.max[0];
        let (mut compact, mut spread, mut compared) = (0, 0, 0);
        let mut kinds = [0usize; 6];
        let mut outliers = 0;
        use crate::assignment_permanent::Association;
        // σ_T = 0.3 m gates 1.8 m: more objects per observation (groups of three rows and
        // more); with the 0.9 m index, some of them are beyond the grid walk's reach.
        for (clutter, offsets, precise, association, sigma_position) in [
            (None, None, None, Association::Auto, 0.15),
            (
                None,
                Some(offsets.clone()),
                Some((0.03, 0.3)),
                Association::Auto,
                0.15,
            ),
            (
                Some((0.02, 0.9)),
                None,
                Some((0.05, 0.5)),
                Association::Auto,
                0.15,
            ),
            (
                Some((0.02, 0.9)),
                Some(offsets.clone()),
                None,
                Association::Auto,
                0.15,
            ),
            (None, None, None, Association::Auto, 0.3),
            (
                Some((0.02, 0.9)),
                None,
                None,
                Association::ColumnSweep,
                0.31,
            ),
            (None, None, None, Association::Auto, 0.31),
            (None, None, None, Association::Independent, 0.15),
            (
                Some((0.02, 0.9)),
                None,
                None,
                Association::Independent,
                0.15,
            ),
            (None, Some(offsets), None, Association::Enumerate, 0.15),
            (Some((0.02, 0.9)), None, None, Association::LiteralSum, 0.15),
        ] {
            // 0.31: an index as wide as the gate.
            let radius = if sigma_position == 0.31 { 1.86 } else { 0.9 };
            let mut index = LandmarkIndex::new(&scene.map, radius);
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
                association,
                sigma_position,
                ..ObjectUpdateConfig::default()
            };
            for f in scene.frames.iter().step_by(16).chain(&scene.frames[64..]) {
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
                        // Recovery's fresh poses, scattered over the map: outliers of their
                        // blocks.
                        for j in [20, 77, 90, 91, 100, 101] {
                            pose[0][j] = side * rng.random::<f64>();
                            pose[1][j] = side * rng.random::<f64>();
                        }
                        let (mut s, mut g) = (Scratch::default(), BlockGate::default());
                        let mut got = vec![0.0; n];
                        for (b, out) in got.chunks_mut(crate::block_gating::BLOCK).enumerate() {
                            let r = b * crate::block_gating::BLOCK
                                ..b * crate::block_gating::BLOCK + out.len();
                            let p = [&pose[0][r.clone()], &pose[1][r.clone()], &pose[2][r]];
                            if tables.block_likelihoods(p, &index, &mut g, &mut s, out) {
                                compact += 1;
                                outliers += (0..out.len()).filter(|&j| g.is_outlier(j)).count();
                                for (_, _, plan) in &s.plans {
                                    count_kinds(plan, &mut kinds);
                                }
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
        // Every kind of plan was exercised: zero, product, one-, two- and three-row groups, dense.
        assert!(kinds.iter().all(|&k| k > 0), "{kinds:?}");
        assert!(outliers > 100, "{outliers}");
        assert!(
            compact > 150 && spread > 150 && compared > 10_000,
            "{compact} {spread} {compared}"
        );
    }

    fn count_kinds(plan: &Plan, kinds: &mut [usize; 6]) {
        use crate::block_plan::Group;
        match plan {
            Plan::Zero => kinds[0] += 1,
            Plan::Product { .. } => kinds[1] += 1,
            Plan::Groups(groups) => {
                for g in groups {
                    match g {
                        Group::Sum(_) => kinds[2] += 1,
                        Group::Pair(_) => kinds[3] += 1,
                        Group::Sweep { .. } => kinds[4] += 1,
                    }
                }
            }
            Plan::Dense { .. } => kinds[5] += 1,
        }
    }
}
