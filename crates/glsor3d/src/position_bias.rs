//! The bias of `T̃` (GLSOR-3D Sec. III-A) and its removal with the object models.
//!
//! A partial view's floor-projected centroid lies on the *visible surface*, not at the object's
//! centre, which is what the map stores: it sits nearer the sensor by up to the object's half
//! depth (0.2–0.25 m on average for a sofa with a chair, measured by
//! `examples/glsor3d_pairs_diagnose.rs`), and to one side for asymmetric objects. With
//! σ_T = 0.15 m that bias, not the descriptor, was what kept most pair runs from converging
//! within 0.3 m: the true pose explained the positions ~5 nats worse than a pose 0.5 m off.
//!
//! The offset depends on the class and on the view angle `v` of Eq. 6, so it is part of the
//! object model: [`PositionBias::calibrate`] measures it, per class and view-angle bin, on
//! rendered rings around each object alone (the way the models themselves are built, with
//! their own seed; nothing from the test paths). [`PositionBias::correct`] then moves each
//! observed `T̃` by the offset expected under the observation's appearance evidence,
//! `E[offset | d] = Σ_{c,v} p(c, v | d)·offset_c(v)` (the `glsor3d` tables of
//! [`crate::appearance`]), or the mean offset over the map's classes without a descriptor.
//!
//! The experiment's default, [`PositionCorrection::Model`], moves nothing: the calibrated
//! offsets go into the filter's measurement model ([`objloc_pf::observation_offset`]), where
//! each particle expects each object at its centre plus the offset for its own view angle.
//! Moving `T̃` under the belief (`ConvergedBelief`, the previous default) let a wrong early
//! mode pull the correction towards itself (all objects: 0.303 m against 0.089 m without).

use crate::simulate3d::{DepthSimConfig, simulate_depth};
use objloc_core::dataset::Dataset;
use objloc_pf::global_initialization::InitError;
use objloc_pf::landmark_index::LandmarkIndex;
use objloc_pf::landmark_likelihood::view_angle;
use objloc_pf::{
    Appearance, FilterConfig, ObservationOffsets, ParticleFilter, Particles, StepReport,
};
use objloc_sim::World;
use objloc_sim::scene3d::SceneError;
use serde::Serialize;
use std::f64::consts::TAU;

/// How the experiment removes the bias of `T̃`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PositionCorrection {
    /// `T̃` as the partial views give it.
    None,
    /// By the observation's appearance alone ([`PositionBias::correct`]).
    Appearance,
    /// By the filter's belief and the appearance ([`PositionBias::correct_by_belief`]).
    Belief,
    /// By the belief once the filter has converged (over half the weight within τ of the
    /// previous estimate), by the appearance alone before: a belief still split between modes
    /// would pull each observation towards the offset of the wrong mode's object.
    ConvergedBelief,
    /// In the measurement model: each particle expects each object at its centre plus the
    /// offset for its own view angle ([`objloc_pf::observation_offset`]); `T̃` is left as seen.
    Model,
}

impl std::str::FromStr for PositionCorrection {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(PositionCorrection::None),
            "appearance" => Ok(PositionCorrection::Appearance),
            "belief" => Ok(PositionCorrection::Belief),
            "converged-belief" => Ok(PositionCorrection::ConvergedBelief),
            "model" => Ok(PositionCorrection::Model),
            _ => Err(format!(
                "unknown position correction `{s}`, expected none, appearance, belief, \
                 converged-belief or model"
            )),
        }
    }
}

/// Runs a filter through `ds` as [`objloc_pf::run_dataset`] does, removing the bias of each
/// frame's `T̃` by `correction` first (`bias` calibrated by [`PositionBias::calibrate`]).
pub fn run_corrected(
    ds: &Dataset,
    tables: &[Appearance],
    cfg: FilterConfig,
    seed: u64,
    correction: Option<(&PositionBias, PositionCorrection)>,
    mut observe: impl FnMut(usize, &ParticleFilter, &StepReport),
) -> Result<Vec<StepReport>, InitError> {
    let mut owned = None;
    if let Some((b, PositionCorrection::Appearance)) = correction {
        let mut c = ds.clone();
        let index = LandmarkIndex::new(&ds.map, cfg.update.gate_radius());
        b.correct(&mut c, tables, &index.classes);
        owned = Some(c);
    }
    let ds = owned.as_ref().unwrap_or(ds);
    let mut pf = ParticleFilter::new(&ds.map, cfg, seed)?;
    if let Some((b, PositionCorrection::Model)) = correction {
        // The table is built for the filter's own classes, so its shape always fits.
        let table = b.observation_offsets(&pf.index().classes);
        pf.set_observation_offsets(Some(table))
            .expect("an offset table built for the filter's classes");
    }
    let mut reports: Vec<StepReport> = Vec::with_capacity(ds.len());
    let gate = cfg.update.gate_radius();
    for (t, frame) in ds.frames.iter().enumerate() {
        let mut positions: Vec<[f64; 2]> = frame.objects.iter().map(|o| o.position).collect();
        let converged = reports.last().is_some_and(|r| r.estimate.weight_near > 0.5);
        match correction {
            Some((b, PositionCorrection::Belief)) => {
                b.correct_by_belief(&mut positions, pf.particles(), pf.index(), &tables[t], gate);
            }
            Some((b, PositionCorrection::ConvergedBelief)) if converged => {
                b.correct_by_belief(&mut positions, pf.particles(), pf.index(), &tables[t], gate);
            }
            Some((b, PositionCorrection::ConvergedBelief)) => {
                b.correct_frame(&mut positions, &tables[t], &pf.index().classes);
            }
            _ => {}
        }
        let report = pf.step(ds.odometry[t].pose, &positions, &tables[t]);
        observe(t, &pf, &report);
        reports.push(report);
    }
    Ok(reports)
}

/// View-angle bins of a calibrated offset table.
pub const OFFSET_BINS: usize = 36;

/// Mean offset of `T̃` from the object centre, in the ray frame (radial: away from the sensor;
/// lateral: to the sensor's left), per class and view-angle bin.
#[derive(Debug, Clone, PartialEq)]
pub struct PositionBias {
    /// Class names.
    pub classes: Vec<String>,
    /// `[radial, lateral]` (metres), row-major `classes × OFFSET_BINS`.
    pub offsets: Vec<[f64; 2]>,
    /// The same offsets in the object's frame (metres), for the measurement model.
    pub object_frame: Vec<[f64; 2]>,
    /// RMS distance (metres) of the calibration views' `T̃` from their bin's offset: how
    /// precisely an unoccluded view places an object once its offset is removed.
    pub residual_rms: f64,
}

impl PositionBias {
    /// Measures the offsets of `classes` with the camera `sensor`: for each class, a world
    /// made by `world_of(class)` (one object, a ring path facing it) is rendered with `seed`.
    pub fn calibrate(
        classes: &[&str],
        sensor: &DepthSimConfig,
        seed: u64,
        world_of: impl Fn(&str) -> World,
    ) -> Result<Self, SceneError> {
        let mut offsets = Vec::with_capacity(classes.len() * OFFSET_BINS);
        let mut object_frame = Vec::with_capacity(classes.len() * OFFSET_BINS);
        let (mut squares, mut count) = (0.0, 0usize);
        for class in classes {
            let mut seen_in_bins: Vec<(usize, [f64; 2])> = Vec::new();
            let w = world_of(class);
            let ds = simulate_depth(&w, sensor, seed)?;
            let mut sum = vec![[0.0, 0.0, 0.0]; OFFSET_BINS];
            let mut sum_object = vec![[0.0, 0.0, 0.0]; OFFSET_BINS];
            for (f, gt) in ds
                .frames
                .iter()
                .zip(ds.ground_truth.as_deref().unwrap_or_default())
            {
                for o in &f.objects {
                    let truth = o.truth.as_ref();
                    let id = truth.and_then(|t| t.object_id);
                    let (Some(m), Some(v)) = (
                        ds.map.objects.iter().find(|m| Some(m.id) == id),
                        truth.and_then(|t| t.view_angle),
                    ) else {
                        continue;
                    };
                    let centre = gt.pose.inverse().transform_point([m.x, m.y]);
                    let b = bin_of(v);
                    let d = to_ray_frame(
                        centre,
                        [o.position[0] - centre[0], o.position[1] - centre[1]],
                    );
                    sum[b] = [sum[b][0] + d[0], sum[b][1] + d[1], sum[b][2] + 1.0];
                    let seen = gt.pose.transform_point(o.position);
                    let (sn, cs) = m.theta.sin_cos();
                    let g = [seen[0] - m.x, seen[1] - m.y];
                    let e = [cs * g[0] + sn * g[1], -sn * g[0] + cs * g[1]];
                    let acc = &mut sum_object[b];
                    *acc = [acc[0] + e[0], acc[1] + e[1], acc[2] + 1.0];
                    seen_in_bins.push((b, e));
                }
            }
            offsets.extend(fill_bins(&sum));
            let means = fill_bins(&sum_object);
            for (b, e) in &seen_in_bins {
                squares += (e[0] - means[*b][0]).powi(2) + (e[1] - means[*b][1]).powi(2);
                count += 1;
            }
            object_frame.extend(means);
        }
        Ok(PositionBias {
            classes: classes.iter().map(|c| (*c).to_string()).collect(),
            offsets,
            object_frame,
            residual_rms: (squares / count.max(1) as f64).sqrt(),
        })
    }

    /// The offset of class `class` (by name) seen from view angle `v` (radians, object frame).
    #[must_use]
    pub fn offset(&self, class: usize, v: f64) -> [f64; 2] {
        self.offsets[class * OFFSET_BINS + bin_of(v)]
    }

    /// The calibrated offsets of `class` in the form a model library stores them, the
    /// footprint taken from the model's own table `model` (zero without one); `None` for a
    /// class the calibration does not know.
    #[must_use]
    pub fn surface_offsets(
        &self,
        class: &str,
        model: Option<&objloc_recognition::SurfaceOffsets>,
    ) -> Option<objloc_recognition::SurfaceOffsets> {
        let c = self.classes.iter().position(|k| k == class)?;
        Some(objloc_recognition::SurfaceOffsets {
            bins: OFFSET_BINS,
            offsets: self.object_frame[c * OFFSET_BINS..(c + 1) * OFFSET_BINS].to_vec(),
            residual_rms: self.residual_rms,
            views: model.map_or(0, |m| m.views),
            footprint_center: model.map_or([0.0, 0.0], |m| m.footprint_center),
            footprint_half_extents: model.map_or([0.0, 0.0], |m| m.footprint_half_extents),
            footprint_radius: model.map_or(0.0, |m| m.footprint_radius),
        })
    }

    /// The object-frame table for a filter whose classes are `map_classes` (in its order);
    /// classes without a calibration expect their objects at the centre.
    #[must_use]
    pub fn observation_offsets(&self, map_classes: &[String]) -> ObservationOffsets {
        let mut offsets = Vec::with_capacity(map_classes.len() * OFFSET_BINS);
        for c in self.known(map_classes) {
            match c {
                Some(c) => offsets
                    .extend_from_slice(&self.object_frame[c * OFFSET_BINS..(c + 1) * OFFSET_BINS]),
                None => offsets.extend([[0.0, 0.0]; OFFSET_BINS]),
            }
        }
        ObservationOffsets {
            bins: OFFSET_BINS,
            offsets,
        }
    }

    /// Removes the expected offset from every observation of `ds`; `tables[t]` are frame `t`'s
    /// appearance tables over the classes `map_classes` (in the filter's order).
    /// Classes without a calibration are left out of the expectation.
    pub fn correct(&self, ds: &mut Dataset, tables: &[Appearance], map_classes: &[String]) {
        for (f, app) in ds.frames.iter_mut().zip(tables) {
            let mut positions: Vec<[f64; 2]> = f.objects.iter().map(|o| o.position).collect();
            self.correct_frame(&mut positions, app, map_classes);
            for (o, p) in f.objects.iter_mut().zip(positions) {
                o.position = p;
            }
        }
    }

    /// [`Self::correct`] for one frame's `positions` and appearance tables.
    pub fn correct_frame(
        &self,
        positions: &mut [[f64; 2]],
        app: &Appearance,
        map_classes: &[String],
    ) {
        let known = self.known(map_classes);
        for (n, t) in positions.iter_mut().enumerate() {
            shift(t, self.expected_offset(app, n, &known));
        }
    }

    fn known(&self, map_classes: &[String]) -> Vec<Option<usize>> {
        map_classes
            .iter()
            .map(|c| self.classes.iter().position(|k| k == c))
            .collect()
    }

    /// Removes from each of a frame's `positions` the offset expected under the filter's belief
    /// before the frame: for each particle `s_j`, the map object nearest to `s_j ⊕ T̃_n` (within
    /// `gate` metres) and its view angle (Eq. 6) give `offset_{c_k}(v)`, weighed by `w_j` times
    /// the appearance likelihood `p(d_n | c_k, v)`. Once the filter has converged this is the
    /// offset of the object it believes it sees, from where it believes it is — which a
    /// descriptor-less view (e.g. one cut by the image border) cannot tell by itself.
    /// Observations no particle explains fall back to [`Self::correct`]'s expectation.
    pub fn correct_by_belief(
        &self,
        positions: &mut [[f64; 2]],
        particles: &Particles,
        index: &LandmarkIndex,
        app: &Appearance,
        gate: f64,
    ) {
        let known = self.known(&index.classes);
        // A fixed stride over the particles: the offset is a smooth mean, 250 terms suffice.
        let stride = (particles.len() / 250).max(1);
        let mut terms: Vec<(f64, [f64; 2])> = Vec::new();
        for (n, t) in positions.iter_mut().enumerate() {
            terms.clear();
            for j in (0..particles.len()).step_by(stride) {
                let s = particles.pose(j);
                let p = s.transform_point(*t);
                let mut best = (gate * gate, None);
                index.for_each_near(p[0], p[1], |k| {
                    let o = &index.landmarks[k];
                    let d2 = (p[0] - o.x).powi(2) + (p[1] - o.y).powi(2);
                    if d2 < best.0 {
                        best = (d2, Some(k));
                    }
                });
                let Some(k) = best.1 else { continue };
                let o = &index.landmarks[k];
                let Some(c) = known[o.class] else { continue };
                let v = view_angle(s.x, s.y, o.x, o.y, o.theta);
                let lw = particles.weight[j].ln() + app.log_likelihood(n, o.class, || v);
                terms.push((lw, self.offset(c, v)));
            }
            let m = terms.iter().map(|t| t.0).fold(f64::NEG_INFINITY, f64::max);
            let (mut acc, mut total) = ([0.0, 0.0], 0.0);
            for (lw, off) in &terms {
                let w = (lw - m).exp();
                acc = [acc[0] + w * off[0], acc[1] + w * off[1]];
                total += w;
            }
            let e = if total > 0.0 && total.is_finite() {
                [acc[0] / total, acc[1] / total]
            } else {
                self.expected_offset(app, n, &known)
            };
            shift(t, e);
        }
    }

    /// `E[offset | d_n]` under the appearance row of observation `n` (uniform without one).
    fn expected_offset(&self, app: &Appearance, n: usize, known: &[Option<usize>]) -> [f64; 2] {
        let classes = known.len();
        let bins = match app {
            Appearance::View { bins, .. } => *bins,
            _ => OFFSET_BINS,
        };
        // The class update's table weighs all views of a class alike.
        let logl = |c: usize, b: usize| match app {
            Appearance::View { bins, log_p, .. } => log_p[(n * classes + c) * bins + b],
            Appearance::Class { log_p, .. } => log_p[n * classes + c],
            Appearance::None => 0.0,
        };
        let mut m = f64::NEG_INFINITY;
        for (c, k) in known.iter().enumerate() {
            if k.is_some() {
                (0..bins).for_each(|b| m = m.max(logl(c, b)));
            }
        }
        if !m.is_finite() {
            return [0.0, 0.0];
        }
        let (mut acc, mut total) = ([0.0, 0.0], 0.0);
        for (c, k) in known.iter().enumerate() {
            let Some(k) = *k else { continue };
            for b in 0..bins {
                let w = (logl(c, b) - m).exp();
                let off = self.offset(k, (b as f64 + 0.5) * TAU / bins as f64);
                acc = [acc[0] + w * off[0], acc[1] + w * off[1]];
                total += w;
            }
        }
        [acc[0] / total, acc[1] / total]
    }
}

/// Removes the ray-frame offset `e` from the observed position `t`.
fn shift(t: &mut [f64; 2], e: [f64; 2]) {
    let r = t[0].hypot(t[1]);
    if r > f64::EPSILON {
        let u = [t[0] / r, t[1] / r];
        t[0] -= e[0] * u[0] - e[1] * u[1];
        t[1] -= e[0] * u[1] + e[1] * u[0];
    }
}

fn bin_of(v: f64) -> usize {
    ((v.rem_euclid(TAU) / TAU * OFFSET_BINS as f64) as usize).min(OFFSET_BINS - 1)
}

/// `d` in the frame of the ray from the sensor to `centre`: `[along, to the left]`.
fn to_ray_frame(centre: [f64; 2], d: [f64; 2]) -> [f64; 2] {
    let r = centre[0].hypot(centre[1]).max(f64::EPSILON);
    let u = [centre[0] / r, centre[1] / r];
    [d[0] * u[0] + d[1] * u[1], -d[0] * u[1] + d[1] * u[0]]
}

/// Bin means; empty bins take the nearest measured bin on the circle (zero if none is).
fn fill_bins(sum: &[[f64; 3]]) -> Vec<[f64; 2]> {
    let n = sum.len();
    (0..n)
        .map(|b| {
            (0..=n / 2)
                .flat_map(|k| [(b + k) % n, (b + n - k) % n])
                .find(|&i| sum[i][2] > 0.0)
                .map_or([0.0, 0.0], |i| {
                    [sum[i][0] / sum[i][2], sum[i][1] / sum[i][2]]
                })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_frame_splits_along_and_across() {
        // Object straight ahead at 2 m: an offset towards the sensor is negative along the ray.
        assert_eq!(to_ray_frame([2.0, 0.0], [-0.2, 0.1]), [-0.2, 0.1]);
        // Object to the left: moving it further left is "along", moving it forward is "right".
        let d = to_ray_frame([0.0, 2.0], [0.1, 0.3]);
        assert!(
            (d[0] - 0.3).abs() < 1e-12 && (d[1] + 0.1).abs() < 1e-12,
            "{d:?}"
        );
    }

    #[test]
    fn the_measurement_model_table_follows_the_filter_classes() {
        let bias = PositionBias {
            classes: vec!["sofa".into()],
            offsets: vec![[-0.25, 0.0]; OFFSET_BINS],
            object_frame: (0..OFFSET_BINS).map(|b| [b as f64, -1.0]).collect(),
            residual_rms: 0.01,
        };
        let t = bias.observation_offsets(&["chair".to_string(), "sofa".to_string()]);
        assert_eq!(t.bins, OFFSET_BINS);
        assert_eq!(t.offsets.len(), 2 * OFFSET_BINS);
        assert!(t.offsets[..OFFSET_BINS].iter().all(|o| *o == [0.0, 0.0]));
        assert_eq!(t.offsets[OFFSET_BINS + 3], [3.0, -1.0]);
        assert_eq!(t.validate(2), Ok(()));
        assert_eq!("model".parse(), Ok(PositionCorrection::Model));
        assert!("sideways".parse::<PositionCorrection>().is_err());
    }

    #[test]
    fn empty_bins_take_the_nearest_measured_one() {
        let mut sum = vec![[0.0, 0.0, 0.0]; 6];
        sum[1] = [0.4, 0.2, 2.0];
        sum[4] = [-0.3, 0.0, 1.0];
        let f = fill_bins(&sum);
        assert_eq!(f[0], [0.2, 0.1]);
        assert_eq!(f[2], [0.2, 0.1]);
        assert_eq!(f[5], [-0.3, 0.0]);
    }

    #[test]
    fn correction_removes_a_known_offset_without_appearance() {
        let bias = PositionBias {
            classes: vec!["a".into()],
            offsets: vec![[-0.25, 0.0]; OFFSET_BINS],
            object_frame: vec![[0.0, 0.0]; OFFSET_BINS],
            residual_rms: 0.0,
        };
        let mut positions = [[1.75, 0.0], [0.0, -1.0]];
        bias.correct_frame(&mut positions, &Appearance::None, &["a".to_string()]);
        assert!((positions[0][0] - 2.0).abs() < 1e-12 && positions[0][1].abs() < 1e-12);
        assert!(positions[1][0].abs() < 1e-12 && (positions[1][1] + 1.25).abs() < 1e-12);
    }
}
