//! The per-particle likelihood `p(Z | s, m)` of the object update (Eq. 3–7 of GLSOR-3D) in the
//! linear domain, for speed.
//!
//! Every entry `p(z_n | s, o_k)` of row `n` is divided by a constant of the frame, `e^{shift_n}`
//! (the largest value the row's Eq. 4 normalisation and appearance table can take), so entries
//! are at most 1 and one `exp` per gated (observation, object) pair gives them; the permanent
//! is then taken directly ([`joint_likelihood`]) and multiplies the weight, with no `ln`/`exp`
//! per particle. The caller falls back to the log-domain path when every particle underflows.
//!
//! The view angle of Eq. 6 is computed with a polynomial `atan2` (error below 2e-5 rad, far
//! under the 1° bins).
//!
//! The update weighs particles a block at a time (`block_likelihood`: candidates
//! gathered once per block, distances and view angles in SIMD lanes, one plan per hit pattern);
//! the per-particle path here serves blocks spread over the map and is the reference those
//! blocks reproduce bit for bit.

use crate::assignment_permanent::{is_row_product, joint_likelihood};
use crate::block_plan::Plan;
use crate::landmark_index::{Landmark, LandmarkIndex};
use crate::landmark_likelihood::{Appearance, fast_view_angle};
use crate::object_update::ObjectUpdateConfig;
use std::f64::consts::TAU;

/// The constants of one frame.
pub(crate) struct FrameTables<'a> {
    pub(crate) positions: &'a [[f64; 2]],
    pub(crate) appearance: &'a Appearance,
    pub(crate) cfg: &'a ObjectUpdateConfig,
    inv_2s2: f64,
    /// With [`crate::object_update::PrecisePosition`]: `(share, 1/2σ²)` of each component,
    /// the shares summing to 1 (the peak density is in `offset`), per row; `None` for the
    /// rows that keep Eq. 4's single σ_T.
    mixture: Vec<Option<[(f64, f64); 2]>>,
    gate2: f64,
    /// The squared gate on an object's centre: wider than `gate2` by the largest observation
    /// offset ([`crate::observation_offset`]), if the index has any.
    pub(crate) centre_gate2: f64,
    /// Whether hits need the view angle of Eq. 6 (for the appearance table or the offsets).
    pub(crate) needs_view: bool,
    /// Added to `−d²/2σ² + log p(d_n | ·)` to give the scaled log entry of row `n`.
    pub(crate) offset: Vec<f64>,
    /// The scaled clutter entry of each row (linear), if the clutter model is on.
    pub(crate) clutter: Vec<f64>,
    /// `Σ_n shift_n`: the log of the factor the linear likelihood is divided by.
    pub(crate) log_shift: f64,
}

/// Per-particle scratch, reused across the particles of a chunk.
#[derive(Default)]
pub(crate) struct Scratch {
    /// `(observation n, object k, scaled p(z_n | s, o_k))` of each gated pair, by observation.
    pub(crate) hits: Vec<(usize, usize, f64)>,
    cols: Vec<usize>,
    pub(crate) a: Vec<f64>,
    pub(crate) dp: Vec<f64>,
    /// The plans of the current candidate slots, by `(gated, positive)` pattern; valid for
    /// one frame's tables (a scratch serves one frame).
    pub(crate) plans: Vec<(u64, u64, Plan)>,
    /// The slots `plans` were made for.
    pub(crate) plan_slots: Vec<(usize, usize)>,
}

impl<'a> FrameTables<'a> {
    /// The frame's constants, or `None` when a row's scale is not finite (an impossible or
    /// malformed appearance table), which the log-domain path handles.
    pub(crate) fn new(
        positions: &'a [[f64; 2]],
        appearance: &'a Appearance,
        cfg: &'a ObjectUpdateConfig,
        index: &LandmarkIndex,
    ) -> Option<Self> {
        // One σ_T for every object is what the tables are made of; per-object extents take the
        // log-domain path.
        if index.has_extents() {
            return None;
        }
        let s2 = cfg.sigma_position * cfg.sigma_position;
        // The position term's peak density `log p(0)`, by row.
        let broad = (-(TAU * s2).ln(), None);
        let precise = cfg.precise.map_or(broad, |p| {
            let sp2 = p.sigma * p.sigma;
            let (cp, cb) = (p.weight / (TAU * sp2), (1.0 - p.weight) / (TAU * s2));
            let peak = cp + cb;
            (
                peak.ln(),
                Some([(cp / peak, 0.5 / sp2), (cb / peak, 0.5 / s2)]),
            )
        });
        let mut mixture = Vec::with_capacity(positions.len());
        let log_detect = cfg.clutter.map_or(0.0, |c| c.detection_probability.ln());
        let (mut offset, mut clutter) = (Vec::new(), Vec::new());
        let mut log_shift = 0.0;
        for n in 0..positions.len() {
            let (log_norm, m) = if cfg.precise.is_some() && appearance.is_described(n) {
                precise
            } else {
                broad
            };
            mixture.push(m);
            let base = log_norm + log_detect;
            let mut shift = base + max_appearance(appearance, n);
            let clutter_log = cfg.clutter.map(|c| {
                (c.density * (1.0 - c.detection_probability)).ln()
                    + appearance.clutter_log_likelihood(n)
            });
            if let Some(c) = clutter_log {
                shift = shift.max(c);
            }
            if !shift.is_finite() {
                return None;
            }
            offset.push(base - shift);
            if let Some(c) = clutter_log {
                clutter.push((c - shift).exp());
            }
            log_shift += shift;
        }
        Some(FrameTables {
            positions,
            appearance,
            cfg,
            inv_2s2: 1.0 / (2.0 * s2),
            mixture,
            gate2: cfg.gate_radius() * cfg.gate_radius(),
            centre_gate2: (cfg.gate_radius()
                + index.observation_offsets().map_or(0.0, |o| o.max_norm()))
            .powi(2),
            needs_view: matches!(appearance, Appearance::View { .. })
                || index.observation_offsets().is_some(),
            offset,
            clutter,
            log_shift,
        })
    }

    /// `p(Z | s, m) / e^{log_shift}` for the particle `s = (x, y, θ)`.
    #[cfg(test)]
    pub(crate) fn likelihood(
        &self,
        x: f64,
        y: f64,
        theta: f64,
        index: &LandmarkIndex,
        s: &mut Scratch,
    ) -> f64 {
        let (sn, cs) = theta.sin_cos();
        self.likelihood_rotated(x, y, [sn, cs], index, s)
    }

    /// [`Self::likelihood`] with `(sin θ, cos θ)` given, walking the grid per observation.
    pub(crate) fn likelihood_rotated(
        &self,
        x: f64,
        y: f64,
        [sn, cs]: [f64; 2],
        index: &LandmarkIndex,
        s: &mut Scratch,
    ) -> f64 {
        s.hits.clear();
        let mut rows_hit = 0;
        for (n, t) in self.positions.iter().enumerate() {
            // Step 1 of Sec. III-A: the observation in global coordinates, (x_s, y_s) + R_s T̃.
            let p = [x + cs * t[0] - sn * t[1], y + sn * t[0] + cs * t[1]];
            let before = s.hits.len();
            index.for_each_near(p[0], p[1], |k| {
                let o = &index.landmarks[k];
                let d2 = (p[0] - o.x) * (p[0] - o.x) + (p[1] - o.y) * (p[1] - o.y);
                if d2 > self.centre_gate2 {
                    return;
                }
                let view = if self.needs_view {
                    fast_view_angle(x, y, o.x, o.y, o.theta)
                } else {
                    0.0
                };
                if let Some(d2) = self.gate(index, k, p, d2, view) {
                    s.hits.push((n, k, self.entry(n, o, d2, view)));
                }
            });
            if !self.row_explained(s.hits.len() > before, &mut rows_hit) {
                return 0.0;
            }
        }
        self.joint(s, rows_hit)
    }

    /// The squared distance by which object `k` passes the gate for an observation at global
    /// position `p` (`d2` from the object's centre), or `None`: against the centre, or with
    /// observation offsets against where its visible surface is expected from `view` (Eq. 4).
    #[inline]
    pub(crate) fn gate(
        &self,
        index: &LandmarkIndex,
        k: usize,
        p: [f64; 2],
        mut d2: f64,
        view: f64,
    ) -> Option<f64> {
        if index.observation_offsets().is_some() {
            let q = index.predicted_position(k, view);
            d2 = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]);
        }
        (d2 <= self.gate2).then_some(d2)
    }

    /// Counts a row with hits; false when a row without any leaves the particle impossible (an
    /// observation no object explains, and no clutter model: the permanent is zero).
    #[inline]
    pub(crate) fn row_explained(&self, hit: bool, rows_hit: &mut usize) -> bool {
        *rows_hit += usize::from(hit);
        hit || !self.clutter.is_empty()
    }

    /// The joint likelihood of the gathered hits (Eq. 5 read as a permanent).
    pub(crate) fn joint(&self, s: &mut Scratch, rows_hit: usize) -> f64 {
        if rows_hit == 0 && self.clutter.is_empty() {
            return 0.0;
        }
        let clutter = !self.clutter.is_empty();
        if is_row_product(clutter, self.cfg.association, || shares_objects(&s.hits)) {
            return product_of_row_sums(&s.hits);
        }
        self.permanent(s)
    }

    /// The scaled `p(z_n | s, o_k)` for a hit at squared distance `d2` and view angle `view`.
    #[inline]
    pub(crate) fn entry(&self, n: usize, o: &Landmark, d2: f64, view: f64) -> f64 {
        let log_a = self.offset[n] + self.appearance.log_likelihood(n, o.class, || view);
        self.scaled(n, log_a, d2)
    }

    /// The scaled entry of row `n` from its log appearance term (offset included) `log_a` and
    /// squared distance `d2`: Eq. 4, or its mixture with the precise component.
    #[inline]
    pub(crate) fn scaled(&self, n: usize, log_a: f64, d2: f64) -> f64 {
        match &self.mixture[n] {
            None => (log_a - d2 * self.inv_2s2).exp(),
            Some([(wp, ap), (wb, ab)]) => {
                wp * (log_a - d2 * ap).exp() + wb * (log_a - d2 * ab).exp()
            }
        }
    }

    /// The general case: the matrix of scaled entries (plus the clutter columns) and its
    /// permanent by [`joint_likelihood`].
    fn permanent(&self, s: &mut Scratch) -> f64 {
        let rows = self.positions.len();
        s.cols.clear();
        for &(_, k, _) in &s.hits {
            if !s.cols.contains(&k) {
                s.cols.push(k);
            }
        }
        let cols = s.cols.len() + self.clutter.len();
        s.a.clear();
        s.a.resize(rows * cols, 0.0);
        for &(n, k, e) in &s.hits {
            let c = s.cols.iter().position(|&q| q == k).unwrap_or(0);
            s.a[n * cols + c] = e;
        }
        for (n, &c) in self.clutter.iter().enumerate() {
            s.a[n * cols + s.cols.len() + n] = c;
        }
        joint_likelihood(&s.a, rows, cols, self.cfg.association, &mut s.dp)
    }
}

/// `Π_n Σ_k p(z_n | s, o_k)` over the gated hits (sorted by observation).
fn product_of_row_sums(hits: &[(usize, usize, f64)]) -> f64 {
    let (mut product, mut row_sum, mut row) = (1.0, 0.0, usize::MAX);
    for &(n, _, e) in hits {
        if n != row {
            if row != usize::MAX {
                product *= row_sum;
            }
            (row, row_sum) = (n, 0.0);
        }
        row_sum += e;
    }
    product * row_sum
}

/// True when one object is gated by two different observations.
fn shares_objects(hits: &[(usize, usize, f64)]) -> bool {
    hits.iter()
        .enumerate()
        .any(|(i, &(n, k, _))| hits[i + 1..].iter().any(|&(m, q, _)| q == k && m != n))
}

/// The largest appearance log-likelihood of observation `n` (0 without appearance).
fn max_appearance(appearance: &Appearance, n: usize) -> f64 {
    let row = match appearance {
        Appearance::None => return 0.0,
        _ => appearance.row(n),
    };
    // NaN propagates through the fold as "not finite", sending the frame to the log path.
    row.map_or(f64::NAN, |r| {
        r.iter().copied().fold(
            f64::NEG_INFINITY,
            |m, v| if v.is_nan() { v } else { m.max(v) },
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The linear path agrees with the log-domain reference for every appearance model, with
    /// and without clutter and observation offsets, on particles near and far from the truth.
    #[test]
    fn linear_likelihoods_match_the_log_domain_reference() {
        use crate::object_update::{Clutter, Observed, Scratch as LogScratch, log_likelihood};
        use crate::synthetic_scene::build_scene;
        use objloc_core::rng::stream;
        use rand::RngExt;
        let scene = build_scene(60, 4, 3);
        let mut index = LandmarkIndex::new(&scene.map, 0.9);
        let mut rng = stream(5, &[]);
        let mut compared = 0;
        let bins = 12;
        let offsets: Vec<[f64; 2]> = (0..index.classes.len() * bins)
            .map(|_| {
                [
                    0.4 * rng.random::<f64>() - 0.3,
                    0.2 * rng.random::<f64>() - 0.1,
                ]
            })
            .collect();
        for (clutter, offsets) in [
            (None, None),
            (
                Some(Clutter {
                    density: 0.02,
                    detection_probability: 0.9,
                }),
                None,
            ),
            (None, Some(offsets.clone())),
            (
                Some(Clutter {
                    density: 0.02,
                    detection_probability: 0.9,
                }),
                Some(offsets),
            ),
        ] {
            index
                .set_observation_offsets(
                    offsets.map(|offsets| crate::ObservationOffsets { bins, offsets }),
                )
                .unwrap();
            for precise in [
                None,
                Some(crate::object_update::PrecisePosition {
                    sigma: 0.03,
                    weight: 0.6,
                }),
            ] {
                let cfg = ObjectUpdateConfig {
                    clutter,
                    precise,
                    ..ObjectUpdateConfig::default()
                };
                for f in scene.frames.iter().step_by(8) {
                    for app in [&Appearance::None, &f.class, &f.view] {
                        let tables = FrameTables::new(&f.positions, app, &cfg, &index).unwrap();
                        let (mut s, mut r) = (Scratch::default(), LogScratch::default());
                        for _ in 0..40 {
                            let (x, y, t) = (
                                f.pose.x + 0.3 * (rng.random::<f64>() - 0.5),
                                f.pose.y + 0.3 * (rng.random::<f64>() - 0.5),
                                f.pose.theta + 0.2 * (rng.random::<f64>() - 0.5),
                            );
                            let want = log_likelihood(
                                x,
                                y,
                                t,
                                &index,
                                Observed {
                                    positions: &f.positions,
                                    covariances: &[],
                                    ground_points: &[],
                                    appearance: app,
                                    walls: None,
                                },
                                &cfg,
                                &mut r,
                            );
                            let got =
                                tables.likelihood(x, y, t, &index, &mut s).ln() + tables.log_shift;
                            if want.is_finite() {
                                assert!(
                                    (got - want).abs() < 1e-3 * want.abs().max(1.0),
                                    "{got} vs {want}"
                                );
                                compared += 1;
                            } else {
                                assert_eq!(got, f64::NEG_INFINITY);
                            }
                        }
                    }
                }
            }
        }
        assert!(compared > 1200, "{compared}");
    }
}
