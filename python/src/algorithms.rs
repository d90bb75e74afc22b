//! The main algorithms as functions: PVHK, recognition, scan matching, simulation.

use crate::arrays::{array1, array2};
use crate::data::{CarmenScan, Dataset, ModelLibrary, points_array, simulate_world, world_arg};
use crate::errors::{ObjlocError, pvhk_error, recognition_error};
use crate::types::Pose;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use objloc_core::Se2;
use objloc_pvhk::{DistanceConfig, OrganizedCloud, Pvhk, PvhkConfig, UnorganizedCloud};
use objloc_recognition::{RecognitionResult, ViewSource};
use objloc_scanmatch::Scan;
use objloc_scanmatch::methods::Method;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;

/// PVHK parameters: the defaults with `config` (a dict of `PvhkConfig` keys, e.g.
/// `{"boundary_points": 80, "heat": {...}}`) laid over them.
fn pvhk_config(config: Option<&Bound<'_, PyAny>>) -> PyResult<PvhkConfig> {
    match config {
        None => Ok(PvhkConfig::default()),
        Some(c) => pythonize::depythonize(c)
            .map_err(|e| PyValueError::new_err(format!("PVHK configuration: {e}"))),
    }
}

/// A partial view as an organized cloud: a depth image (H, W) with intrinsics, an organized
/// cloud (H, W, 3) with NaN rows for "no data", or an unorganized (N, 3) cloud.
fn view_cloud(
    view: &Bound<'_, PyAny>,
    intrinsics: Option<(f64, f64, f64, f64)>,
    pixel_angle: Option<f64>,
) -> PyResult<OrganizedCloud> {
    let np = view.py().import("numpy")?;
    let ndim: usize = np.call_method1("ndim", (view,))?.extract()?;
    match ndim {
        2 => {
            let shape: (usize, usize) = np.call_method1("shape", (view,))?.extract()?;
            if shape.1 == 3 && intrinsics.is_none() {
                let a = array2(view, "points", &[3])?;
                let pts: Vec<[f64; 3]> = a
                    .as_array()
                    .rows()
                    .into_iter()
                    .map(|r| [r[0], r[1], r[2]])
                    .collect();
                return UnorganizedCloud { points: pts }
                    .to_organized(pixel_angle)
                    .map_err(pvhk_error);
            }
            let Some((fx, fy, cx, cy)) = intrinsics else {
                return Err(PyValueError::new_err(
                    "a depth image needs intrinsics=(fx, fy, cx, cy); an (N, 3) array is read as points",
                ));
            };
            let is_u16 = view
                .getattr("dtype")
                .and_then(|d| d.str())
                .is_ok_and(|s| s.to_string_lossy() == "uint16");
            let a = array2(view, "depth", &[])?;
            let scale = if is_u16 { 1e-3 } else { 1.0 };
            let depth: Vec<f32> = a.as_array().iter().map(|&d| (d * scale) as f32).collect();
            OrganizedCloud::from_depth(&depth, shape.1, shape.0, fx, fy, cx, cy).map_err(pvhk_error)
        }
        3 => {
            let a = np.call_method1("ascontiguousarray", (view, "float64"))?;
            let a = a.cast_into::<numpy::PyArray3<f64>>()?;
            let r = a.readonly();
            let v = r.as_array();
            let (h, w, c) = v.dim();
            if c != 3 {
                return Err(PyValueError::new_err(
                    "an organized cloud is an (H, W, 3) array",
                ));
            }
            let mut pts = Vec::with_capacity(h * w);
            for i in 0..h {
                for j in 0..w {
                    let p = [v[[i, j, 0]], v[[i, j, 1]], v[[i, j, 2]]];
                    pts.push((!p[2].is_nan() && p[2] > 0.0).then_some(p));
                }
            }
            OrganizedCloud::from_points(pts, w, h).map_err(pvhk_error)
        }
        _ => Err(PyValueError::new_err(
            "a view is a depth image (H, W), an organized cloud (H, W, 3) or points (N, 3)",
        )),
    }
}

/// The PVHK descriptor of one partial view (GLSOR-3D Sec. IV): the temperatures of heat
/// diffused from the view's reference point, sampled at L points along its outer boundary.
///
/// Args:
///     view: a depth image (H, W) of the object's pixels alone (uint16 millimetres or float
///         metres, 0 = no data) with `intrinsics`; an organized cloud (H, W, 3) in the camera
///         frame (x right, y down, z forward; NaN or z ≤ 0 = no data); or an unorganized
///         (N, 3) cloud, projected onto a virtual image of `pixel_angle` radians per pixel
///         (estimated from the points when None).
///     intrinsics: `(fx, fy, cx, cy)` in pixels, for a depth image.
///     config: a dict of PVHK parameters over the defaults (a library's `pvhk_config`).
///
/// Returns: the descriptor, an (L,) float64 array (L = 80 by default).
///
/// Raises: `objloc.PvhkError` (an empty view, too few vertices, a view touching the border).
#[pyfunction]
#[pyo3(signature = (view, intrinsics=None, *, config=None, pixel_angle=None))]
pub fn describe<'py>(
    py: Python<'py>,
    view: &Bound<'py, PyAny>,
    intrinsics: Option<(f64, f64, f64, f64)>,
    config: Option<&Bound<'py, PyAny>>,
    pixel_angle: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let cfg = pvhk_config(config)?;
    let cloud = view_cloud(view, intrinsics, pixel_angle)?;
    let d = py
        .detach(|| objloc_pvhk::compute_descriptor(&cloud, &cfg))
        .map_err(pvhk_error)?;
    Ok(PyArray1::from_vec(py, d.values))
}

/// ρ, the Modified Hausdorff distance (Dubuisson–Jain) between two PVHK descriptors, as the
/// classifier of Eq. 7 compares them.
#[pyfunction]
pub fn distance(a: &Bound<'_, PyAny>, b: &Bound<'_, PyAny>) -> PyResult<f64> {
    let a = Pvhk {
        values: array1(a, "a")?.as_slice()?.to_vec(),
    };
    let b = Pvhk {
        values: array1(b, "b")?.as_slice()?.to_vec(),
    };
    if a.values.len() != b.values.len() {
        return Err(PyValueError::new_err(format!(
            "descriptors of different lengths: {} and {}",
            a.values.len(),
            b.values.len()
        )));
    }
    Ok(objloc_pvhk::rho(&a, &b, &DistanceConfig::default()))
}

/// The default PVHK parameters, as a dict.
#[pyfunction]
pub fn default_config<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, &PvhkConfig::default())
        .map_err(|e| ObjlocError::new_err(e.to_string()))
}

/// What a partial view is and from where it was seen.
#[pyclass(module = "objloc", frozen)]
pub struct Recognition {
    /// The class of highest posterior.
    #[pyo3(get)]
    best_class: String,
    /// p(class | descriptor) per class, in library order (uniform priors).
    #[pyo3(get)]
    class_posterior: Py<PyDict>,
    inner: RecognitionResult,
}

#[pymethods]
impl Recognition {
    /// Per class, the most likely stored views (`angle_deg`, `likelihood`) and the view angle
    /// refined between them (`view_angle_deg`, None for a rotationally symmetric class).
    #[getter]
    fn most_likely_views<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.inner.most_likely_views)
            .map_err(|e| ObjlocError::new_err(e.to_string()))
    }

    /// The refined view angle (degrees) of the best class, if it has one.
    #[getter]
    fn view_angle_deg(&self) -> Option<f64> {
        self.inner
            .most_likely_views
            .iter()
            .find(|c| c.class == self.best_class)
            .and_then(|c| c.view_angle_deg)
    }

    /// The whole result as the dict `objloc recognize --json` prints.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.inner).map_err(|e| ObjlocError::new_err(e.to_string()))
    }

    fn __repr__(&self) -> String {
        let p = self
            .inner
            .class_posterior
            .iter()
            .find(|c| c.class == self.best_class)
            .map_or(0.0, |c| c.p);
        format!(
            "Recognition(best_class={:?}, p={:.3}, view_angle={})",
            self.best_class,
            p,
            self.view_angle_deg()
                .map_or("None".to_string(), |a| format!("{a:.1}°"))
        )
    }
}

/// Recognizes one partial view against a model library (GLSOR-3D Sec. IV-B): the class
/// posterior by the max over views of Eq. 7, and the most likely view angles.
///
/// Args:
///     library: an `objloc.ModelLibrary` or its path.
///     view: a file (depth PNG of the object's pixels, or a PLY / PCD cloud); a descriptor
///         (1-D array of the library's L); or a view array as `objloc.pvhk.describe` takes
///         (with `intrinsics` for a depth image).
///     view_depth: for a descriptor, the view's median depth (metres), which picks the range
///         band (None: the first band).
#[pyfunction]
#[pyo3(signature = (library, view, *, intrinsics=None, view_depth=None))]
pub fn recognize(
    py: Python<'_>,
    library: &Bound<'_, PyAny>,
    view: &Bound<'_, PyAny>,
    intrinsics: Option<(f64, f64, f64, f64)>,
    view_depth: Option<f64>,
) -> PyResult<Recognition> {
    let lib = match library.cast::<ModelLibrary>() {
        Ok(l) => l.get().inner.clone(),
        Err(_) => ModelLibrary::load(py, library.extract::<PathBuf>()?)?.inner,
    };
    let result = if view.cast::<PyString>().is_ok() || view.hasattr("__fspath__")? {
        let path: PathBuf = view.extract()?;
        let source = ViewSource::from_path(&path).map_err(recognition_error)?;
        py.detach(|| objloc_recognition::recognize(&lib, &source))
    } else {
        let np = py.import("numpy")?;
        let ndim: usize = np.call_method1("ndim", (view,))?.extract()?;
        if ndim == 1 {
            let d = Pvhk {
                values: array1(view, "descriptor")?.as_slice()?.to_vec(),
            };
            py.detach(|| objloc_recognition::recognize_descriptor(&lib, &d, view_depth))
        } else {
            let cloud = view_cloud(view, intrinsics, None)?;
            let pvhk = objloc_recognition::recognize::library_pvhk(&lib)
                .map_err(recognition_error)?
                .clone();
            py.detach(|| {
                let d = objloc_pvhk::compute_descriptor(&cloud, &pvhk)?;
                let depth = objloc_recognition::described_views::view_depth(&cloud);
                objloc_recognition::recognize_descriptor(&lib, &d, view_depth.or(depth))
            })
        }
    }
    .map_err(recognition_error)?;
    Ok(Recognition {
        best_class: result.best_class.clone(),
        class_posterior: {
            let d = PyDict::new(py);
            for c in &result.class_posterior {
                d.set_item(&c.class, c.p)?;
            }
            d.unbind()
        },
        inner: result,
    })
}

/// The result of a scan alignment.
#[pyclass(module = "objloc", frozen)]
pub struct Match {
    /// The current scan's frame in the reference frame: it maps current points into the
    /// reference frame.
    #[pyo3(get)]
    pose: Pose,
    /// The matcher's own objective at `pose` (inlier RMS in metres for ICP, mean likelihood
    /// for the correlative search, d_min in mm for SSM).
    #[pyo3(get)]
    score: f64,
    /// How much to trust `pose`, in [0, 1].
    #[pyo3(get)]
    confidence: f64,
    /// Iterations run.
    #[pyo3(get)]
    iterations: usize,
    /// Whether the matcher's own stopping rule was met.
    #[pyo3(get)]
    converged: bool,
    /// The method's name.
    #[pyo3(get)]
    method: String,
}

#[pymethods]
impl Match {
    fn __repr__(&self) -> String {
        format!(
            "Match({}: pose=({:.3}, {:.3}, {:.2}°), score={:.4}, confidence={:.2}, iterations={}, converged={})",
            self.method,
            self.pose.x,
            self.pose.y,
            self.pose.theta.to_degrees(),
            self.score,
            self.confidence,
            self.iterations,
            if self.converged { "True" } else { "False" }
        )
    }
}

fn scan_points(s: &Bound<'_, PyAny>, what: &str) -> PyResult<Scan> {
    if let Ok(c) = s.cast::<CarmenScan>() {
        return Ok(c.get().to_scan(0.05, None));
    }
    let a = array2(s, what, &[2])?;
    Ok(Scan::new(
        a.as_array()
            .rows()
            .into_iter()
            .map(|r| [r[0], r[1]])
            .collect(),
    ))
}

/// The method names `align` takes.
#[pyfunction]
pub fn methods() -> Vec<String> {
    Method::ALL.iter().map(Method::name).collect()
}

/// Aligns two planar scans (hybrid maps Sec. 3.2, 4.3): the pose of `current`'s frame in
/// `reference`'s frame.
///
/// Args:
///     reference, current: (N, 2) arrays of points (metres) or `objloc.CarmenScan`s.
///     method: one of `objloc.scanmatch.methods()`: `"icp-p2p"`, `"icp-p2l"`,
///         `"correlative+icp"`, `"ssm"` (the paper's stochastic scan matching), `"ssm-tuned"`, …
///     initial: the initial guess `(x, y, theta)` (or an `objloc.Pose`).
///     seed: the seed of SSM's random draws.
#[pyfunction]
#[pyo3(signature = (reference, current, method="icp-p2l", initial=None, seed=0))]
pub fn align(
    py: Python<'_>,
    reference: &Bound<'_, PyAny>,
    current: &Bound<'_, PyAny>,
    method: &str,
    initial: Option<&Bound<'_, PyAny>>,
    seed: u64,
) -> PyResult<Match> {
    let m = Method::from_name(method).ok_or_else(|| {
        PyValueError::new_err(format!(
            "unknown method `{method}`, expected one of {}",
            methods().join(", ")
        ))
    })?;
    let initial = match initial {
        None => Se2::default(),
        Some(p) => match p.cast::<Pose>() {
            Ok(p) => Se2::from(*p.get()),
            Err(_) => {
                let (x, y, t): (f64, f64, f64) = p.extract().map_err(|_| {
                    PyTypeError::new_err("initial must be (x, y, theta) or an objloc.Pose")
                })?;
                Se2::new(x, y, t)
            }
        },
    };
    let (r, c) = (
        scan_points(reference, "reference")?,
        scan_points(current, "current")?,
    );
    let result = py.detach(|| {
        let mut rng = objloc_core::rng::stream(seed, &[0]);
        m.matcher().align(&r, &c, initial, &mut rng)
    });
    Ok(Match {
        pose: result.pose.into(),
        score: result.score,
        confidence: result.confidence,
        iterations: result.iterations,
        converged: result.converged,
        method: m.name(),
    })
}

/// Points of a planar scan: beam `i` at bearing `angle_min + i·angle_increment`, the valid
/// ranges (`range_min < r < range_max`, finite) as an (M, 2) array in the laser frame.
#[pyfunction]
#[pyo3(signature = (ranges, angle_min, angle_increment, range_min=0.0, range_max=f64::INFINITY))]
pub fn scan_to_points<'py>(
    py: Python<'py>,
    ranges: &Bound<'py, PyAny>,
    angle_min: f64,
    angle_increment: f64,
    range_min: f64,
    range_max: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let r = array1(ranges, "ranges")?;
    let pts: Vec<[f64; 2]> = r
        .as_array()
        .iter()
        .enumerate()
        .filter(|(_, r)| r.is_finite() && **r > range_min && **r < range_max)
        .map(|(i, &r)| {
            let a = angle_min + i as f64 * angle_increment;
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    Ok(points_array(py, &pts))
}

/// Simulates a robot in a world: noisy odometry and object observations along the world's
/// path, with ground truth (what `objloc simulate --seed SEED` writes).
///
/// Args:
///     world: an `objloc.World`, the path of a world TOML, or None (the embedded default world).
///     seed: the seed of every random draw.
#[pyfunction]
#[pyo3(signature = (world=None, seed=1))]
pub fn simulate(py: Python<'_>, world: Option<&Bound<'_, PyAny>>, seed: u64) -> PyResult<Dataset> {
    let w = world_arg(py, world)?;
    simulate_world(py, &w, seed)
}
