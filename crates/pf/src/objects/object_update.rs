//! The update step `w^[j] ∝ p(Z_t | s^[j], m)` (Eq. 3 of GLSOR-3D) from a frame of object
//! observations, marginalized over injective assignments (Eq. 5, read as Σ_γ Π_n).

use crate::assignment_permanent::{Association, log_joint_likelihood};
use crate::block_gating::{BLOCK, BlockGate};
use crate::detection_covariance::{
    NO_COVARIANCE, PositionCovariance, gate_reach, log_position_term_cov,
};
use crate::footprint_likelihood::{FootprintTerm, ViewInMap};
use crate::global_initialization::CHUNK;
use crate::landmark_index::LandmarkIndex;
use crate::landmark_likelihood::{Appearance, log_position_likelihood, view_angle};
use crate::linear_update::{FrameTables, Scratch as LinearScratch};
use crate::particles::Particles;
use crate::scan_distance_field::DistanceField;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Optional false-detection model (DESIGN.md, GLSOR-3D reading 2; after Atanasov et al. 2014).
///
/// Each observation may be clutter with likelihood `density` per m² (times the observation's
/// mean appearance likelihood); each map-object assignment is weighted by `detection_probability`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Clutter {
    /// Spatial density of a clutter observation (1/m²), e.g. 1 / (area seen by the sensor).
    pub density: f64,
    /// Probability that an observation comes from a map object rather than clutter.
    pub detection_probability: f64,
}

/// Settings of the object update.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObjectUpdateConfig {
    /// σ_T of Eq. 4 (metres); 0.15 m in GLSOR-3D, Sec. V-A.
    pub sigma_position: f64,
    /// Objects farther than `gate_sigmas · σ_T` from a predicted observation are ignored
    /// (their Eq. 4 term is below e^{−gate²/2}).
    pub gate_sigmas: f64,
    /// How the marginal over assignments is computed.
    pub association: Association,
    /// Optional clutter and missed-detection terms.
    pub clutter: Option<Clutter>,
    /// Optional sharper component of Eq. 4 ([`PrecisePosition`]); `None` is Eq. 4 as printed.
    pub precise: Option<PrecisePosition>,
    /// `ε` of the footprint term ([`crate::footprint_likelihood`]): the share of a view's floor
    /// points that may lie off its object (used only for views with points, against objects
    /// with a footprint).
    pub footprint_outlier: f64,
    /// `ρ_w` (per m²): how densely the walls explain a view whose floor points lie on them
    /// ([`crate::footprint_likelihood`], "Views of the walls"); used only for views with points
    /// when the update is given walls.
    pub structure_density: f64,
}

/// Eq. 4 as a two-component mixture, `w·N(d; 0, σ_p² I) + (1 − w)·N(d; 0, σ_T² I)`, for the
/// observations with appearance evidence ([`Appearance::is_described`]); the others keep
/// Eq. 4's single σ_T.
///
/// Once the object models remove the visible-surface offset ([`crate::observation_offset`]),
/// an unoccluded partial view places `T̃` within a few centimetres of where it is expected
/// (1–12 cm RMS on the GLSOR-3D pairs, `examples/glsor3d_pairs_diagnose.rs`), far inside
/// σ_T = 0.15 m, while occluded or image-cut views stray by more than σ_T. One Gaussian of σ_T
/// throws the first kind's precision away (the estimate wanders along the poorly constrained
/// direction of a two-object scene); one of σ_p alone makes the second kind fatal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrecisePosition {
    /// σ_p (metres).
    pub sigma: f64,
    /// `w`, the weight of the precise component in `[0, 1]`.
    pub weight: f64,
}

impl Default for ObjectUpdateConfig {
    fn default() -> Self {
        ObjectUpdateConfig {
            sigma_position: 0.15,
            gate_sigmas: 6.0,
            association: Association::Auto,
            clutter: None,
            precise: None,
            footprint_outlier: 0.2,
            structure_density: 1.3,
        }
    }
}

/// `log p(d)` of the position term for a squared distance `d2`: Eq. 4, or its mixture with
/// [`PrecisePosition`] for a `described` observation.
#[must_use]
pub fn log_position_term(d2: f64, cfg: &ObjectUpdateConfig, described: bool) -> f64 {
    log_position_term_with(d2, cfg.sigma_position, cfg, described)
}

/// [`log_position_term`] with the broad component's σ given: σ_T, or for an object of
/// extent variance `e` (`LandmarkIndex::set_extent_variances`), Eq. 4 widened by its size,
///
/// `p(T̃_n | s, o_k) = N(s ⊕ T̃_n; o_k, (σ_T² + e_{c_k}) I)`, `e_c = E_v |δ_c(v)|²`,
///
/// `δ_c(v)` the offset of the visible surface's centroid from the centre of a class-`c`
/// object seen from view angle `v`, as its model measured it on its ring of views: a sofa
/// seen from the front is observed half its depth nearer the robot than its centre, a chair
/// a few centimetres, so a large object's observation is trusted less, by what its own mesh
/// says, instead of vetoing the true pose.
#[must_use]
pub fn log_position_term_with(
    d2: f64,
    sigma: f64,
    cfg: &ObjectUpdateConfig,
    described: bool,
) -> f64 {
    let broad = log_position_likelihood(d2, sigma);
    match cfg.precise {
        Some(p) if described => {
            let a = p.weight.ln() + log_position_likelihood(d2, p.sigma);
            let b = (1.0 - p.weight).ln() + broad;
            let m = a.max(b);
            if m == f64::NEG_INFINITY {
                return m;
            }
            m + ((a - m).exp() + (b - m).exp()).ln()
        }
        _ => broad,
    }
}

impl ObjectUpdateConfig {
    /// The gate radius in metres; also the radius the [`LandmarkIndex`] must be built for.
    #[must_use]
    pub fn gate_radius(&self) -> f64 {
        self.sigma_position * self.gate_sigmas
    }

    /// The footprint term's settings ([`crate::footprint_likelihood`]).
    #[must_use]
    pub fn footprint_term(&self) -> FootprintTerm {
        FootprintTerm {
            sigma: self.sigma_position,
            gate_sigmas: self.gate_sigmas,
            outlier: self.footprint_outlier,
        }
    }
}

/// What an update did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct UpdateOutcome {
    /// `log Σ_j w_j p(Z | s_j)`: the frame's evidence under the prior weights (for augmented MCL).
    pub log_evidence: f64,
    /// True when every particle got zero likelihood; the weights were then left unchanged.
    pub degenerate: bool,
}

/// Reweights `particles` by the frame `positions` (`T̃_n`, robot frame) and `appearance`.
pub fn update_weights(
    particles: &mut Particles,
    index: &LandmarkIndex,
    positions: &[[f64; 2]],
    appearance: &Appearance,
    cfg: &ObjectUpdateConfig,
) -> UpdateOutcome {
    update_weights_with_covariances(particles, index, positions, &[], appearance, cfg)
}

/// [`update_weights`] with each observation's own position covariance (robot frame;
/// [`crate::detection_covariance`]): `covariances` is empty (none has one) or one per
/// observation, [`NO_COVARIANCE`] where a detector gave none.
pub fn update_weights_with_covariances(
    particles: &mut Particles,
    index: &LandmarkIndex,
    positions: &[[f64; 2]],
    covariances: &[PositionCovariance],
    appearance: &Appearance,
    cfg: &ObjectUpdateConfig,
) -> UpdateOutcome {
    update_weights_observed(
        particles,
        index,
        Observed {
            positions,
            covariances,
            ground_points: &[],
            appearance,
            walls: None,
        },
        cfg,
    )
}

/// The update for a frame's observations with all they carry ([`Observed`]): positions,
/// covariances and the views' floor points, weighed against the footprints of the objects
/// that have one ([`crate::footprint_likelihood`]).
pub fn update_weights_observed(
    particles: &mut Particles,
    index: &LandmarkIndex,
    observed: Observed<'_>,
    cfg: &ObjectUpdateConfig,
) -> UpdateOutcome {
    let Observed {
        positions,
        covariances,
        ground_points,
        appearance,
        walls,
    } = observed;
    if positions.is_empty() || particles.is_empty() {
        return UpdateOutcome {
            log_evidence: 0.0,
            degenerate: false,
        };
    }
    assert!(
        covariances.is_empty() || covariances.len() == positions.len(),
        "one covariance per observation, or none"
    );
    assert!(
        ground_points.is_empty() || ground_points.len() == positions.len(),
        "one set of floor points per observation, or none"
    );
    let covariances = if covariances.iter().all(|c| *c == NO_COVARIANCE) {
        &[]
    } else {
        covariances
    };
    let ground_points = if index.has_footprints() && ground_points.iter().any(|g| !g.is_empty()) {
        ground_points
    } else {
        &[]
    };
    // The tables hold one σ for every observation; covariances and footprints take the
    // log-domain path.
    if covariances.is_empty()
        && ground_points.is_empty()
        && let Some(tables) = FrameTables::new(positions, appearance, cfg, index)
        && let Some(outcome) = update_linear(particles, index, &tables)
    {
        return outcome;
    }
    let observed = Observed {
        positions,
        covariances,
        ground_points,
        appearance,
        walls: walls.filter(|_| !ground_points.is_empty()),
    };
    let mut log_l = vec![0.0; particles.len()];
    log_l
        .par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(c, out)| {
            let mut scratch = Scratch::default();
            for (i, l) in out.iter_mut().enumerate() {
                let j = c * CHUNK + i;
                *l = log_likelihood(
                    particles.x[j],
                    particles.y[j],
                    particles.theta[j],
                    index,
                    observed,
                    cfg,
                    &mut scratch,
                );
            }
        });
    apply_log_likelihoods(particles, &log_l)
}

/// Particles per parallel task of the likelihood pass.
const LIKELIHOOD_CHUNK: usize = 512;

/// Below this, the best particle's scaled likelihood is too close to underflow for the linear
/// path to weigh the others faithfully; the log-domain path takes over.
const LINEAR_FLOOR: f64 = 1e-250;

/// The update by [`FrameTables`]; `None` when the likelihoods underflow (weights untouched).
fn update_linear(
    particles: &mut Particles,
    index: &LandmarkIndex,
    tables: &FrameTables<'_>,
) -> Option<UpdateOutcome> {
    let mut lin = vec![0.0; particles.len()];
    // Likelihoods draw nothing at random, so smaller chunks than the weights' keep the same
    // bits while letting a 2 000-particle filter use both cores.
    let best = lin
        .par_chunks_mut(LIKELIHOOD_CHUNK)
        .enumerate()
        .map(|(c, out)| {
            let (mut scratch, mut gate) = (LinearScratch::default(), BlockGate::default());
            for (b, block) in out.chunks_mut(BLOCK).enumerate() {
                let j = c * LIKELIHOOD_CHUNK + b * BLOCK;
                let r = j..j + block.len();
                let pose = [
                    &particles.x[r.clone()],
                    &particles.y[r.clone()],
                    &particles.theta[r],
                ];
                tables.block_likelihoods(pose, index, &mut gate, &mut scratch, block);
            }
            // NaN (non-finite particles or observations) counts as impossible.
            out.iter_mut().fold(0.0f64, |best, l| {
                *l = if *l >= 0.0 { *l } else { 0.0 };
                best.max(*l)
            })
        })
        .reduce(|| 0.0, f64::max);
    if !(best >= LINEAR_FLOOR && best.is_finite()) {
        return None;
    }
    // Chunk sums combined in chunk order: the same total on any number of threads.
    let sums: Vec<f64> = particles
        .weight
        .par_chunks_mut(CHUNK)
        .zip(lin.par_chunks(CHUNK))
        .map(|(w, l)| {
            w.iter_mut().zip(l).fold(0.0, |t, (w, l)| {
                *w *= l;
                t + *w
            })
        })
        .collect();
    let total: f64 = sums.iter().sum();
    if !(total > 0.0 && total.is_finite()) {
        // Prior weights all sat on impossible particles.
        particles.reset_weights();
        return Some(UpdateOutcome {
            log_evidence: f64::NEG_INFINITY,
            degenerate: true,
        });
    }
    let inv = 1.0 / total;
    particles
        .weight
        .par_chunks_mut(CHUNK)
        .for_each(|w| w.iter_mut().for_each(|v| *v *= inv));
    Some(UpdateOutcome {
        log_evidence: tables.log_shift + total.ln(),
        degenerate: false,
    })
}

/// Multiplies weights by `exp(log_l)` and renormalizes, in the log domain.
pub fn apply_log_likelihoods(particles: &mut Particles, log_l: &[f64]) -> UpdateOutcome {
    let m = log_l.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if m == f64::NEG_INFINITY || m.is_nan() {
        return UpdateOutcome {
            log_evidence: f64::NEG_INFINITY,
            degenerate: true,
        };
    }
    let mut total = 0.0;
    for (w, &l) in particles.weight.iter_mut().zip(log_l) {
        *w *= if l.is_nan() { 0.0 } else { (l - m).exp() };
        total += *w;
    }
    if total.is_nan() || total <= 0.0 {
        particles.reset_weights();
        return UpdateOutcome {
            log_evidence: f64::NEG_INFINITY,
            degenerate: true,
        };
    }
    particles.weight.iter_mut().for_each(|w| *w /= total);
    UpdateOutcome {
        log_evidence: m + total.ln(),
        degenerate: false,
    }
}

#[derive(Default)]
pub(crate) struct Scratch {
    candidates: Vec<usize>,
    log_a: Vec<f64>,
    perm: Vec<f64>,
    predicted: Vec<[f64; 2]>,
    /// Every view's floor points in the map frame, view `n`'s at
    /// `point_starts[n]..point_starts[n + 1]`.
    points: Vec<[f64; 2]>,
    point_starts: Vec<usize>,
}

/// A frame's observations as the update weighs them.
#[derive(Clone, Copy)]
pub struct Observed<'a> {
    /// `T̃_n` (robot frame, metres).
    pub positions: &'a [[f64; 2]],
    /// Their covariances ([`crate::detection_covariance`]): empty, or one each.
    pub covariances: &'a [PositionCovariance],
    /// Each view's floor points `g_{n,j}` (robot frame; [`crate::footprint_likelihood`]):
    /// empty, or one set each (an empty set where a view has none).
    pub ground_points: &'a [Vec<[f64; 2]>],
    /// Appearance evidence (Eq. 5 or Eq. 6–7).
    pub appearance: &'a Appearance,
    /// The map's walls, which may explain a view with floor points instead of an object
    /// ([`crate::footprint_likelihood`], "Views of the walls"); `None`: only objects (and
    /// clutter) do.
    pub walls: Option<&'a DistanceField>,
}

/// `log p(Z | s, m)` for one particle `s = (x, y, θ)`.
pub(crate) fn log_likelihood(
    x: f64,
    y: f64,
    theta: f64,
    index: &LandmarkIndex,
    observed: Observed<'_>,
    cfg: &ObjectUpdateConfig,
    s: &mut Scratch,
) -> f64 {
    let Observed {
        positions,
        covariances,
        ground_points,
        appearance,
        walls,
    } = observed;
    let (sn, cs) = theta.sin_cos();
    let to_map = |t: &[f64; 2]| [x + cs * t[0] - sn * t[1], y + sn * t[0] + cs * t[1]];
    let gate2 = cfg.gate_radius() * cfg.gate_radius();
    let offsets = index.observation_offsets().is_some();
    let offset_reach = index
        .observation_offsets()
        .map_or(0.0, crate::observation_offset::ObservationOffsets::max_norm);
    s.candidates.clear();
    s.predicted.clear();
    s.points.clear();
    s.point_starts.clear();
    for (n, t) in positions.iter().enumerate() {
        // Step 1 of Sec. III-A: the observation in global coordinates, (x_s, y_s) + R_s T̃.
        let p = to_map(t);
        s.predicted.push(p);
        s.point_starts.push(s.points.len());
        let mut add = |k| {
            if !s.candidates.contains(&k) {
                s.candidates.push(k);
            }
        };
        if let Some(g) = ground_points.get(n).filter(|g| !g.is_empty()) {
            // The view's floor points reach objects whose footprint comes within the gate.
            s.points.extend(g.iter().map(to_map));
            let reach = cfg.gate_radius() + index.footprint_reach();
            index.for_each_within(p[0], p[1], reach, &mut add);
        }
        match covariances.get(n) {
            // A wide covariance reaches farther than the index's radius.
            Some(c) if *c != NO_COVARIANCE => {
                let sigma = (cfg.sigma_position.powi(2) + index.max_extent_variance()).sqrt();
                let reach = gate_reach(c, sigma, cfg) + offset_reach;
                index.for_each_within(p[0], p[1], reach, &mut add);
            }
            _ => index.for_each_near(p[0], p[1], &mut add),
        }
    }
    let n_obs = positions.len();
    let clutter_cols = if cfg.clutter.is_some() || walls.is_some() {
        n_obs
    } else {
        0
    };
    let cols = s.candidates.len() + clutter_cols;
    if cols == 0 {
        return f64::NEG_INFINITY;
    }
    s.log_a.clear();
    s.log_a.resize(n_obs * cols, f64::NEG_INFINITY);
    let log_detect = cfg.clutter.map_or(0.0, |c| c.detection_probability.ln());
    s.point_starts.push(s.points.len());
    let footprint_term = cfg.footprint_term();
    for (n, p) in s.predicted.iter().enumerate() {
        let row = &mut s.log_a[n * cols..(n + 1) * cols];
        let described = cfg.precise.is_some() && appearance.is_described(n);
        let covariance = covariances.get(n).filter(|c| **c != NO_COVARIANCE);
        let points = &s.points[s.point_starts[n]..s.point_starts[n + 1]];
        for (col, &k) in s.candidates.iter().enumerate() {
            let o = &index.landmarks[k];
            let view = || view_angle(x, y, o.x, o.y, o.theta);
            if !points.is_empty()
                && let Some(footprint) = index.footprint(k)
            {
                // Eq. 4 for an object of any size: the view's points against its footprint.
                let in_map = ViewInMap {
                    position: *p,
                    points,
                };
                if let Some(pos) =
                    footprint_term.log_likelihood(in_map, o, index.heading(k), footprint)
                {
                    let app = appearance.log_likelihood(n, o.class, view);
                    row[col] = pos + app + log_detect;
                }
                continue;
            }
            // Eq. 4 against the object's centre, or where its visible surface is expected.
            let q = if offsets {
                index.predicted_position(k, view())
            } else {
                [o.x, o.y]
            };
            let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            let extent = index.extent_variance(k);
            if let Some(c) = covariance {
                // Eq. 4 with the detection's covariance, compared in the robot frame.
                let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
                let r = [cs * dx + sn * dy, -sn * dx + cs * dy];
                let sigma = (cfg.sigma_position * cfg.sigma_position + extent).sqrt();
                if let Some(pos) = log_position_term_cov(r, c, sigma, cfg, described) {
                    let app = appearance.log_likelihood(n, o.class, view);
                    row[col] = pos + app + log_detect;
                }
            } else if extent > 0.0 {
                // Eq. 4 widened by the object's extent, its gate with it.
                let sigma = (cfg.sigma_position * cfg.sigma_position + extent).sqrt();
                if d2 <= (cfg.gate_sigmas * sigma).powi(2) {
                    let app = appearance.log_likelihood(n, o.class, view);
                    row[col] = log_position_term_with(d2, sigma, cfg, described) + app + log_detect;
                }
            } else if d2 <= gate2 {
                // Eq. 4 times the appearance term (Eq. 5 or Eq. 6–7).
                let app = appearance.log_likelihood(n, o.class, view);
                row[col] = log_position_term(d2, cfg, described) + app + log_detect;
            }
        }
        if clutter_cols > 0 {
            // Clutter, or the walls ("Views of the walls" in `crate::footprint_likelihood`).
            // The walls are part of the map: seen, like its objects, with P_D.
            let (uniform, detect) = cfg.clutter.map_or((0.0, 1.0), |c| {
                (
                    c.density * (1.0 - c.detection_probability),
                    c.detection_probability,
                )
            });
            let on_walls = match walls {
                Some(w) if !points.is_empty() => {
                    detect * cfg.structure_density * footprint_term.log_wall_fit(points, w).exp()
                }
                _ => 0.0,
            };
            row[s.candidates.len() + n] =
                (uniform + on_walls).ln() + appearance.clutter_log_likelihood(n);
        }
    }
    log_joint_likelihood(&s.log_a, n_obs, cols, cfg.association, &mut s.perm)
}
