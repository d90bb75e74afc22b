//! The values the binding returns: poses, hypotheses, health, estimates.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyArrayMethods};
use objloc_core::Se2;
use objloc_localizer::LocalizerEstimate;
use objloc_pf::Particles;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// A planar pose in metres and radians: `x`, `y`, `theta` (counter-clockwise). Unpacks like a
/// tuple: `x, y, theta = pose`.
#[pyclass(module = "objloc", frozen, eq, from_py_object)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// x (metres).
    #[pyo3(get)]
    pub x: f64,
    /// y (metres).
    #[pyo3(get)]
    pub y: f64,
    /// Heading (radians).
    #[pyo3(get)]
    pub theta: f64,
}

impl From<Se2> for Pose {
    fn from(p: Se2) -> Self {
        Pose {
            x: p.x,
            y: p.y,
            theta: p.theta,
        }
    }
}

impl From<Pose> for Se2 {
    fn from(p: Pose) -> Self {
        Se2::new(p.x, p.y, p.theta)
    }
}

#[pymethods]
impl Pose {
    #[new]
    #[pyo3(signature = (x=0.0, y=0.0, theta=0.0))]
    fn new(x: f64, y: f64, theta: f64) -> Self {
        Pose { x, y, theta }
    }

    /// `(x, y, theta)`.
    fn as_tuple(&self) -> (f64, f64, f64) {
        (self.x, self.y, self.theta)
    }

    /// The composition `self ∘ other` (SE(2)).
    fn compose(&self, other: &Pose) -> Pose {
        (Se2::from(*self) * Se2::from(*other)).into()
    }

    /// The inverse pose.
    fn inverse(&self) -> Pose {
        Se2::from(*self).inverse().into()
    }

    /// `other` expressed in this pose's frame: `self⁻¹ ∘ other`.
    fn between(&self, other: &Pose) -> Pose {
        Se2::from(*self).between(&Se2::from(*other)).into()
    }

    /// Euclidean distance between the positions (metres).
    fn distance(&self, other: &Pose) -> f64 {
        Se2::from(*self).distance(&Se2::from(*other))
    }

    /// Absolute heading difference, wrapped to [0, π] (radians).
    fn heading_error(&self, other: &Pose) -> f64 {
        Se2::from(*self).heading_error(&Se2::from(*other))
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        PyTuple::new(py, [self.x, self.y, self.theta])?
            .as_any()
            .try_iter()
            .map(Bound::into_any)
    }

    fn __len__(&self) -> usize {
        3
    }

    fn __getitem__(&self, i: isize) -> PyResult<f64> {
        match i {
            0 | -3 => Ok(self.x),
            1 | -2 => Ok(self.y),
            2 | -1 => Ok(self.theta),
            _ => Err(pyo3::exceptions::PyIndexError::new_err(
                "Pose index out of range",
            )),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Pose(x={:.3}, y={:.3}, theta={:.4})  # {:.1}°",
            self.x,
            self.y,
            self.theta,
            self.theta.to_degrees()
        )
    }
}

/// A (3, 3) numpy array from a row-major covariance.
pub fn matrix3<'py>(py: Python<'py>, c: &[f64; 9]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_vec((3, 3), c.to_vec())
        .expect("9 values make a 3×3 matrix")
        .into_pyarray(py)
}

/// The particles as an (N, 4) array of rows `x, y, theta, weight`.
pub fn particle_array<'py>(py: Python<'py>, p: &Particles) -> Bound<'py, PyArray2<f64>> {
    let n = p.x.len();
    let mut v = Vec::with_capacity(n * 4);
    for i in 0..n {
        v.extend_from_slice(&[p.x[i], p.y[i], p.theta[i], p.weight[i]]);
    }
    Array2::from_shape_vec((n, 4), v)
        .expect("4 values a particle")
        .into_pyarray(py)
}

/// One place the robot may be: a cluster of particles.
#[pyclass(module = "objloc", frozen)]
pub struct Hypothesis {
    /// Share of the total weight, in [0, 1].
    #[pyo3(get)]
    pub weight: f64,
    /// Weighted mean pose (circular mean heading).
    #[pyo3(get)]
    pub pose: Pose,
    /// (3, 3) covariance of (x, y, theta), heading deviations wrapped.
    #[pyo3(get)]
    pub covariance: Py<PyArray2<f64>>,
    /// Particles in the cluster.
    #[pyo3(get)]
    pub particles: usize,
}

#[pymethods]
impl Hypothesis {
    fn __repr__(&self) -> String {
        format!(
            "Hypothesis(weight={:.3}, pose=({:.3}, {:.3}, {:.1}°), particles={})",
            self.weight,
            self.pose.x,
            self.pose.y,
            self.pose.theta.to_degrees(),
            self.particles
        )
    }
}

/// Whether an estimate can be trusted (the failure flag), with the readings behind it.
#[pyclass(module = "objloc", frozen, from_py_object)]
#[derive(Debug, Clone)]
pub struct Health {
    /// True when the estimate should not be trusted.
    #[pyo3(get)]
    pub failure: bool,
    /// The first sign found when `failure`: "degenerate", "surprised", "dispersed",
    /// "uncertain" or "blind"; None otherwise.
    #[pyo3(get)]
    pub cause: Option<String>,
    /// Long-term minus short-term average of the per-observation log evidence (nats; > 0 is
    /// worse).
    #[pyo3(get)]
    pub likelihood_drop: f64,
    /// sqrt(σx² + σy²) of the estimate (metres).
    #[pyo3(get)]
    pub position_std: f64,
    /// Heading standard deviation of the estimate (degrees).
    #[pyo3(get)]
    pub heading_std_deg: f64,
    /// Effective sample size after the update as a share of the particles.
    #[pyo3(get)]
    pub ess_share: f64,
    /// Map objects the estimate puts in the sensor's view.
    #[pyo3(get)]
    pub expected_in_view: usize,
    /// Consecutive frames with objects expected in view and none observed.
    #[pyo3(get)]
    pub blind_steps: usize,
}

impl From<&objloc_pf::Health> for Health {
    fn from(h: &objloc_pf::Health) -> Self {
        Health {
            failure: h.failure,
            cause: h.cause.map(|c| {
                format!("{c:?}").to_lowercase() // the serde (snake_case) names
            }),
            likelihood_drop: h.likelihood_drop,
            position_std: h.position_std,
            heading_std_deg: h.heading_std_deg,
            ess_share: h.ess_share,
            expected_in_view: h.expected_in_view,
            blind_steps: h.blind_steps,
        }
    }
}

#[pymethods]
impl Health {
    fn __bool__(&self) -> bool {
        !self.failure
    }

    fn __repr__(&self) -> String {
        let verdict = match (&self.failure, &self.cause) {
            (false, _) => "ok".to_string(),
            (true, Some(c)) => format!("failure: {c}"),
            (true, None) => "failure".to_string(),
        };
        format!(
            "Health({verdict}, position_std={:.3} m, heading_std={:.1}°, ess_share={:.3})",
            self.position_std, self.heading_std_deg, self.ess_share
        )
    }
}

/// The localizer's answer to one sensor input.
#[pyclass(module = "objloc", frozen)]
pub struct Estimate {
    /// The input's stamp (seconds).
    #[pyo3(get)]
    pub stamp: f64,
    /// The pose reported (the anchor estimate, or with fused evidence the heaviest refined
    /// hypothesis).
    #[pyo3(get)]
    pub pose: Pose,
    /// (3, 3) covariance of (x, y, theta) around the estimate.
    #[pyo3(get)]
    pub covariance: Py<PyArray2<f64>>,
    /// Every place still possible, heaviest first.
    #[pyo3(get)]
    pub hypotheses: Vec<Py<Hypothesis>>,
    /// Weight in sparse bins or in clusters too light to report.
    #[pyo3(get)]
    pub unclustered_weight: f64,
    /// Whether the estimate can be trusted.
    #[pyo3(get)]
    pub health: Health,
    /// Filter step index (0 = the first sensor input).
    #[pyo3(get)]
    pub step: usize,
    /// Share of the weight within τ = 0.30 m of the estimate.
    #[pyo3(get)]
    pub weight_near: f64,
    /// Object observations weighed at this step.
    #[pyo3(get)]
    pub objects_used: usize,
    /// Whether the scan weighed the particles at this step.
    #[pyo3(get)]
    pub scan_used: bool,
    /// Effective sample size after the update, before resampling.
    #[pyo3(get)]
    pub effective_sample_size: f64,
    /// Whether the particles were resampled.
    #[pyo3(get)]
    pub resampled: bool,
    /// Particles replaced by recovery (augmented MCL) at this step.
    #[pyo3(get)]
    pub injected: usize,
    /// The particles after the step as an (N, 4) array `x, y, theta, weight`, when asked
    /// for (`particles=True`); None otherwise.
    #[pyo3(get)]
    pub particles: Option<Py<PyArray2<f64>>>,
}

impl Estimate {
    /// The Python estimate of `e`, with the particles when given.
    pub fn new(
        py: Python<'_>,
        e: &LocalizerEstimate,
        particles: Option<&Particles>,
    ) -> PyResult<Self> {
        let hypotheses = e
            .hypotheses
            .clusters
            .iter()
            .map(|h| {
                Py::new(
                    py,
                    Hypothesis {
                        weight: h.weight,
                        pose: h.mean.into(),
                        covariance: matrix3(py, &h.covariance).unbind(),
                        particles: h.particles,
                    },
                )
            })
            .collect::<PyResult<_>>()?;
        Ok(Estimate {
            stamp: e.stamp,
            pose: e.pose.into(),
            covariance: matrix3(py, &e.covariance).unbind(),
            hypotheses,
            unclustered_weight: e.hypotheses.unclustered_weight,
            health: (&e.health).into(),
            step: e.step.step,
            weight_near: e.step.estimate.weight_near,
            objects_used: e.objects_used,
            scan_used: e.scan_used,
            effective_sample_size: e.step.effective_sample_size,
            resampled: e.step.resampled,
            injected: e.step.injected,
            particles: particles.map(|p| particle_array(py, p).unbind()),
        })
    }
}

#[pymethods]
impl Estimate {
    fn __repr__(&self, py: Python<'_>) -> String {
        let c = self.covariance.bind(py).readonly();
        let c = c.as_array();
        let (pos_std, th_std) = (
            c[[0, 0]].max(0.0).sqrt(),
            c[[2, 2]].max(0.0).sqrt().to_degrees(),
        );
        format!(
            "Estimate(stamp={}, pose=({:.3}, {:.3}, {:.1}°), σx={:.3} m, σθ={:.1}°, hypotheses={}, health={}, step={}{})",
            self.stamp,
            self.pose.x,
            self.pose.y,
            self.pose.theta.to_degrees(),
            pos_std,
            th_std,
            self.hypotheses.len(),
            if self.health.failure {
                format!("failure:{}", self.health.cause.as_deref().unwrap_or("?"))
            } else {
                "ok".into()
            },
            self.step,
            if self.particles.is_some() {
                ", particles=…"
            } else {
                ""
            }
        )
    }
}
