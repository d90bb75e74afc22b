//! An object model `D_c` of GLSOR-3D (Sec. III-C, IV-B): the PVHK descriptors of one object
//! indexed by view angle in the object's own frame, and the λ of Eq. 7.

use crate::distance::{DistanceConfig, rho};
use crate::{Pvhk, PvhkConfig, PvhkError};
use objloc_core::FormatError;
use objloc_core::angle::wrap_2pi;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use std::path::Path;

/// The version written into model files.
pub const MODEL_VERSION: u32 = 1;

/// One stored view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelView {
    /// View angle v (radians, object frame, Eq. 6), in `[0, 2π / symmetry_order)`.
    pub view_angle: f64,
    /// Its descriptor `d^{c,v}`.
    pub descriptor: Pvhk,
}

/// Which reading of "the average inner distance between descriptors" (Eq. 7) gave λ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LambdaRule {
    /// Mean ρ between neighbouring stored views of the same object (DESIGN.md's recommendation).
    #[default]
    NeighbourViews,
    /// Mean ρ over pairs of descriptors of the whole library (the literal reading; nearly flat).
    WholeLibrary,
    /// Mean ρ between held-out views and the model at their true angle: the maximum-likelihood
    /// λ of the exponential law of Eq. 7.
    HeldOut,
}

/// The model of one object class.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectModel {
    /// File format version ([`MODEL_VERSION`]).
    pub version: u32,
    /// The class name `c`.
    pub class: String,
    /// Rotational symmetry about the vertical axis: 1 none, n ≥ 2 n-fold (views repeat every
    /// 2π/n), 0 continuous (a trash can: the view angle is irrelevant).
    pub symmetry_order: u32,
    /// Stored views, sorted by angle.
    pub views: Vec<ModelView>,
    /// λ of Eq. 7.
    pub lambda: f64,
    /// How λ was obtained.
    pub lambda_rule: LambdaRule,
    /// ρ used for λ and for classification.
    pub distance: DistanceConfig,
    /// The PVHK parameters the descriptors were computed with (queries must use the same).
    pub pvhk: PvhkConfig,
}

/// λ is never below this, so that Eq. 7 stays finite for models whose views are identical.
pub const LAMBDA_FLOOR: f64 = 1e-9;

/// Floor of the neighbouring-views λ. Neighbouring views of a rotationally symmetric object are
/// identical (ρ ≈ 0), and a fine library step shrinks all neighbour distances, while a query
/// from another range or height is never closer than sensor noise allows: held-out λ on the real
/// furniture meshes and the synthetic set were 0.016–0.10. Without the floor a trash can's
/// λ ≈ 4·10⁻⁶ made its likelihood vanish for every view not rendered at the library's range.
pub const NEIGHBOUR_LAMBDA_FLOOR: f64 = 0.01;

impl ObjectModel {
    /// A model from computed descriptors; angles are wrapped into the symmetry period and sorted.
    pub fn from_descriptors(
        class: &str,
        symmetry_order: u32,
        views: Vec<(f64, Pvhk)>,
        pvhk: PvhkConfig,
        distance: DistanceConfig,
    ) -> Result<Self, PvhkError> {
        let period = period(symmetry_order);
        let mut views: Vec<ModelView> = views
            .into_iter()
            .map(|(a, d)| ModelView {
                view_angle: wrap_2pi(a) % period,
                descriptor: d,
            })
            .collect();
        views.sort_by(|a, b| a.view_angle.total_cmp(&b.view_angle));
        let mut model = Self {
            version: MODEL_VERSION,
            class: class.to_string(),
            symmetry_order,
            views,
            lambda: 1.0,
            lambda_rule: LambdaRule::NeighbourViews,
            distance,
            pvhk,
        };
        model.validate()?;
        model.lambda = model.neighbour_lambda()?;
        Ok(model)
    }

    /// The angular period of the views, `2π / symmetry_order` (2π when 0 or 1).
    #[must_use]
    pub fn period(&self) -> f64 {
        period(self.symmetry_order)
    }

    /// Mean ρ between cyclically neighbouring stored views ([`LambdaRule::NeighbourViews`]),
    /// at least [`NEIGHBOUR_LAMBDA_FLOOR`].
    pub fn neighbour_lambda(&self) -> Result<f64, PvhkError> {
        let n = self.views.len();
        if n < 2 {
            return Err(self.invalid("λ from neighbouring views needs at least 2 views"));
        }
        // Two views form one neighbouring pair; from three on the last wraps to the first.
        let pairs = if n == 2 { 1 } else { n };
        let sum: f64 = (0..pairs)
            .map(|i| {
                rho(
                    &self.views[i].descriptor,
                    &self.views[(i + 1) % n].descriptor,
                    &self.distance,
                )
            })
            .sum();
        Ok((sum / pairs as f64).max(NEIGHBOUR_LAMBDA_FLOOR))
    }

    /// Sets λ to the maximum-likelihood value on held-out `(true angle, descriptor)` pairs
    /// ([`LambdaRule::HeldOut`]): the mean of ρ to the model interpolated at the true angle.
    pub fn calibrate_lambda(&mut self, held_out: &[(f64, Pvhk)]) -> Result<f64, PvhkError> {
        if held_out.is_empty() {
            return Err(self.invalid("held-out calibration needs at least one view"));
        }
        let angles: Vec<f64> = self.views.iter().map(|v| v.view_angle).collect();
        let mut sum = 0.0;
        for (angle, d) in held_out {
            let r: Vec<f64> = self
                .views
                .iter()
                .map(|v| rho(d, &v.descriptor, &self.distance))
                .collect();
            sum += interpolate_view(&angles, &r, self.symmetry_order, *angle);
        }
        self.lambda = (sum / held_out.len() as f64).max(LAMBDA_FLOOR);
        self.lambda_rule = LambdaRule::HeldOut;
        Ok(self.lambda)
    }

    /// Checks sizes, ranges and order.
    pub fn validate(&self) -> Result<(), PvhkError> {
        let l = self
            .views
            .first()
            .map(|v| v.descriptor.values.len())
            .ok_or_else(|| self.invalid("no views"))?;
        if l == 0 || self.symmetry_order > 3600 || !(self.lambda.is_finite() && self.lambda > 0.0) {
            return Err(self.invalid("empty descriptors, symmetry order > 3600 or λ not positive"));
        }
        for (i, v) in self.views.iter().enumerate() {
            if v.descriptor.values.len() != l || v.descriptor.values.iter().any(|x| !x.is_finite())
            {
                return Err(self.invalid(&format!(
                    "view {i}: descriptor length ≠ {l} or non-finite values"
                )));
            }
            if !(v.view_angle >= 0.0 && v.view_angle < self.period())
                || (i > 0 && v.view_angle < self.views[i - 1].view_angle)
            {
                return Err(self.invalid(&format!(
                    "view {i}: angle {} outside [0, period) or unsorted",
                    v.view_angle
                )));
            }
        }
        Ok(())
    }

    /// Reads a model from JSON and validates it.
    pub fn load(path: &Path) -> Result<Self, PvhkError> {
        let text = objloc_core::error::read_text_limited(path, objloc_core::error::TEXT_LIMIT)?;
        let model: Self = objloc_core::error::from_json_str(&text, path)?;
        if model.version != MODEL_VERSION {
            return Err(FormatError::field(
                path,
                "version",
                format!("{} (expected {MODEL_VERSION})", model.version),
            )
            .into());
        }
        model
            .validate()
            .map_err(|e| FormatError::file(path, e.to_string()))?;
        Ok(model)
    }

    /// Writes the model as JSON (atomically).
    pub fn save(&self, path: &Path) -> Result<(), PvhkError> {
        let text = serde_json::to_string_pretty(self)
            .map_err(|e| FormatError::file(path, e.to_string()))?;
        Ok(objloc_core::error::write_atomic(path, text.as_bytes())?)
    }

    fn invalid(&self, problem: &str) -> PvhkError {
        PvhkError::InvalidModel {
            class: self.class.clone(),
            problem: problem.to_string(),
        }
    }
}

fn period(order: u32) -> f64 {
    if order <= 1 {
        TAU
    } else {
        TAU / f64::from(order)
    }
}

/// `values` (one per sorted stored angle) at view angle `v`, linear between the two stored
/// views that bracket `v` modulo the symmetry period (wrapping past the last view). For a
/// continuously symmetric object (order 0) the angle is irrelevant: the smallest value is used.
#[must_use]
pub fn interpolate_view(angles: &[f64], values: &[f64], symmetry_order: u32, v: f64) -> f64 {
    let n = angles.len().min(values.len());
    if n == 0 {
        return f64::NAN;
    }
    if symmetry_order == 0 {
        return values[..n].iter().copied().fold(f64::INFINITY, f64::min);
    }
    let p = period(symmetry_order);
    let v = wrap_2pi(v) % p;
    let hi = angles[..n].partition_point(|&a| a <= v);
    let (i, j) = if hi == 0 || hi == n {
        (n - 1, 0)
    } else {
        (hi - 1, hi)
    };
    let (a, mut b, mut x) = (angles[i], angles[j], v);
    if j <= i {
        b += p;
        if x < a {
            x += p;
        }
    }
    let w = if b > a {
        ((x - a) / (b - a)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (1.0 - w) * values[i] + w * values[j]
}
