//! `objloc.Localizer`: the one online localizer, over `objloc_localizer::Localizer`.

use crate::arrays::{array1, array2};
use crate::data::{Camera, CarmenLog, Dataset, Frame, ModelLibrary, ObjectMap, OccupancyGrid};
use crate::errors::{ConfigError, ObjlocError, format_error, localizer_error, one_line};
use crate::recordings::{self, TopicArgs};
use crate::types::{Estimate, particle_array};
use numpy::{PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use objloc_bag::DriveOptions;
use objloc_core::Se2;
use objloc_core::dataset::{Dataset as RsDataset, ObjectObservation};
use objloc_hybrid::{Observation, ObservedFeature};
use objloc_localizer::replay::{FramesOnDisk, ReplayError, replay_dataset};
use objloc_localizer::{
    DetectedClass, Detection, Localizer as RsLocalizer, LocalizerConfig, MapBundle, PlanarScan,
    Preset,
};
use objloc_mesh::DepthImage;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;
use std::sync::Arc;

/// The configuration `config` names: None (the `objloc` preset), a preset name (`objloc`,
/// `glsor3d-paper`, `scan`, `fused`) or a TOML file; whether it came from a file.
fn base_config(config: Option<&Bound<'_, PyAny>>) -> PyResult<(LocalizerConfig, bool)> {
    let Some(c) = config else {
        return Ok((LocalizerConfig::default(), false));
    };
    if let Ok(s) = c.cast::<PyString>() {
        let s = s.to_cow()?;
        let s: &str = &s;
        if let Ok(p) = s.parse::<Preset>() {
            return Ok((LocalizerConfig::preset(p), false));
        }
        let path = PathBuf::from(s);
        if !path.exists() && !s.ends_with(".toml") {
            let e: Result<Preset, String> = s.parse();
            return Err(ConfigError::new_err(format!(
                "configuration: {}, or a TOML file",
                e.err().unwrap_or_default()
            )));
        }
        return Ok((LocalizerConfig::load(&path).map_err(format_error)?, true));
    }
    let path: PathBuf = c.extract().map_err(|_| {
        PyTypeError::new_err("config must be None, a preset name or the path of a TOML file")
    })?;
    Ok((LocalizerConfig::load(&path).map_err(format_error)?, true))
}

fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// `cfg` with the nested `options` dict laid over it, validated as a TOML file would be
/// (unknown keys refused, errors naming the key).
fn with_options(
    cfg: LocalizerConfig,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<LocalizerConfig> {
    let Some(options) = options else {
        return Ok(cfg);
    };
    let over: toml::Table = pythonize::depythonize(options.as_any())
        .map_err(|e| ConfigError::new_err(format!("configuration: options: {e}")))?;
    let mut table: toml::Table = cfg
        .to_toml()
        .parse()
        .map_err(|e: toml::de::Error| ObjlocError::new_err(e.to_string()))?;
    merge(&mut table, over);
    let text = toml::to_string(&table).map_err(|e| ObjlocError::new_err(e.to_string()))?;
    LocalizerConfig::from_toml(&text).map_err(localizer_error)
}

fn object_map(
    py: Python<'_>,
    map: &Bound<'_, PyAny>,
) -> PyResult<Arc<objloc_core::object_map::ObjectMap>> {
    if let Ok(m) = map.cast::<ObjectMap>() {
        return Ok(m.get().inner.clone());
    }
    if let Ok(d) = map.cast::<Dataset>() {
        return Ok(Arc::new(d.get().inner.map.clone()));
    }
    if map.cast::<PyDict>().is_ok() {
        return Ok(ObjectMap::from_dict(map)?.inner);
    }
    let path: PathBuf = map.extract().map_err(|_| {
        PyTypeError::new_err("map must be an objloc.ObjectMap, a dict or the path of a map.json")
    })?;
    let m = py
        .detach(|| objloc_core::object_map::ObjectMap::load(&path))
        .map_err(format_error)?;
    Ok(Arc::new(m))
}

fn bundle(
    py: Python<'_>,
    map: Arc<objloc_core::object_map::ObjectMap>,
    models: Option<&Bound<'_, PyAny>>,
    grid: Option<&Bound<'_, PyAny>>,
) -> PyResult<MapBundle> {
    let mut b = MapBundle::objects((*map).clone());
    if let Some(m) = models {
        b.models = Some(match m.cast::<ModelLibrary>() {
            Ok(l) => (*l.get().inner).clone(),
            Err(_) => {
                let path: PathBuf = m.extract()?;
                (*ModelLibrary::load(py, path)?.inner).clone()
            }
        });
    }
    b.grid = grid_of(py, grid)?;
    Ok(b)
}

/// `grid`: an `objloc.OccupancyGrid` or the path of its YAML.
fn grid_of(
    py: Python<'_>,
    grid: Option<&Bound<'_, PyAny>>,
) -> PyResult<Option<objloc_core::occupancy_grid::OccupancyGrid>> {
    let Some(g) = grid else { return Ok(None) };
    Ok(Some(match g.cast::<OccupancyGrid>() {
        Ok(g) => (*g.get().inner).clone(),
        Err(_) => {
            let path: PathBuf = g.extract()?;
            py.detach(|| objloc_core::occupancy_grid::OccupancyGrid::load(&path))
                .map_err(format_error)?
        }
    }))
}

/// The online localizer: global localization of a robot in a known map by a particle filter
/// (GLSOR-3D), from odometry and any of depth frames, planar scans and object detections.
///
/// Inputs come one at a time, in stamp order, odometry first:
///
/// >>> loc = objloc.Localizer(objloc.World.default().map, seed=1)
/// >>> loc.odometry(0.0, 0.0, 0.0, 0.0)
/// >>> est = loc.detections(0.0, [[1.2, 0.3]])      # an object 1.2 m ahead, 0.3 m left
/// >>> est.pose, est.covariance.shape, est.health.failure
///
/// Each sensor input (`depth`, `scan`, `detections`, `observations`) is one filter step and
/// returns an `objloc.Estimate`: pose, (3, 3) covariance, hypotheses, health; with
/// `particles=True` also the particles as an (N, 4) array. An input it refuses (a stamp out of
/// order, a NaN, a scan without a grid) raises `objloc.LocalizerError` and leaves the state
/// as it was. The heavy work runs without the GIL: localizers in different threads run in
/// parallel (one localizer is used by one thread at a time).
///
/// Args:
///     map: an `objloc.ObjectMap`, the path of a `map.json`, its dict, or an `objloc.Dataset`
///         (its map).
///     config: None (the `objloc` preset), a preset name (`"objloc"`, `"glsor3d-paper"`,
///         `"scan"`, `"fused"`) or the path of a TOML file (`objloc config show` prints one).
///     options: a nested dict laid over the configuration, as its TOML keys:
///         `{"filter": {"particles": 5000}, "objects": {"update": "position"}}`.
///     models: an `objloc.ModelLibrary` or its path: the `class` / `glsor3d` updates.
///     grid: an `objloc.OccupancyGrid` or the path of its YAML: the scan's walls, and the
///         free space the particles start in.
///     seed: the seed of every random draw (same seed, same output, bit for bit).
#[pyclass(module = "objloc")]
pub struct Localizer {
    inner: RsLocalizer,
}

fn estimate(
    py: Python<'_>,
    loc: &RsLocalizer,
    e: Result<objloc_localizer::LocalizerEstimate, objloc_localizer::LocalizerError>,
    particles: bool,
) -> PyResult<Estimate> {
    let e = e.map_err(localizer_error)?;
    Estimate::new(py, &e, particles.then(|| loc.particles()))
}

/// A place observation: the path of an observation file, or a dict of arrays.
fn place_observation(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<Observation> {
    let Ok(d) = obj.cast::<PyDict>() else {
        let path: PathBuf = obj.extract().map_err(|_| {
            PyTypeError::new_err(
                "observation must be the path of an observation file or a dict of arrays",
            )
        })?;
        return py.detach(|| Observation::load(&path)).map_err(format_error);
    };
    let item = |key: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(key)?
            .ok_or_else(|| PyValueError::new_err(format!("observation: `{key}` is missing")))
    };
    let descriptors = item("descriptors")?;
    let descriptors = crate::arrays::as_float64(&descriptors)?
        .cast_into::<numpy::PyArray2<f64>>()
        .map_err(|_| PyValueError::new_err("observation: `descriptors` must be a (K, D) array"))?;
    let descriptors = descriptors.readonly();
    let descriptors = descriptors.as_array();
    let points = array2(&item("points")?, "observation: `points`", &[3])?;
    let points = points.as_array();
    let k = points.nrows();
    if descriptors.nrows() != k {
        return Err(PyValueError::new_err(format!(
            "observation: {} descriptors for {k} points",
            descriptors.nrows()
        )));
    }
    let ranges = match d.get_item("ranges")? {
        Some(r) => {
            let r = array1(&r, "observation: `ranges`")?.as_slice()?.to_vec();
            if r.len() != k {
                return Err(PyValueError::new_err(format!(
                    "observation: {} ranges for {k} points",
                    r.len()
                )));
            }
            r
        }
        None => points
            .rows()
            .into_iter()
            .map(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt())
            .collect(),
    };
    let depth = array1(&item("depth_map")?, "observation: `depth_map`")?
        .as_slice()?
        .to_vec();
    if depth.len() != 360 {
        return Err(PyValueError::new_err(format!(
            "observation: `depth_map` holds {} ranges, expected 360 (one per degree)",
            depth.len()
        )));
    }
    let features = (0..k)
        .map(|i| ObservedFeature {
            descriptor: descriptors.row(i).iter().map(|&v| v as f32).collect(),
            point: [points[[i, 0]], points[[i, 1]], points[[i, 2]]],
            range_m: ranges[i],
            truth: (0, 0),
        })
        .collect();
    let bins: Vec<Option<f64>> = depth.into_iter().map(Some).collect();
    Ok(Observation {
        features,
        depth_map: objloc_scanmatch::DepthMap360::from_ranges(&bins),
    })
}

/// `positions` (K×2 or K×3) as rows.
fn rows(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<[f64; 3]>> {
    let a = array2(obj, what, &[2, 3])?;
    let a = a.as_array();
    Ok(a.rows()
        .into_iter()
        .map(|r| [r[0], r[1], if r.len() > 2 { r[2] } else { 0.0 }])
        .collect())
}

/// One optional item per detection from `items` (a sequence of None or values read by
/// `read`), `n` of them; all None when `items` is absent.
fn optional_list<T: Clone>(
    items: Option<&Bound<'_, PyAny>>,
    n: usize,
    what: &str,
    read: impl Fn(&Bound<'_, PyAny>) -> PyResult<T>,
) -> PyResult<Vec<Option<T>>> {
    let Some(items) = items else {
        return Ok(vec![None; n]);
    };
    let mut out = Vec::with_capacity(n);
    for item in items.try_iter()? {
        let item = item?;
        out.push(if item.is_none() {
            None
        } else {
            Some(read(&item)?)
        });
    }
    if out.len() != n {
        return Err(PyValueError::new_err(format!(
            "{what}: {} given for {n} positions",
            out.len()
        )));
    }
    Ok(out)
}

fn descriptor_list(
    descriptors: Option<&Bound<'_, PyAny>>,
    n: usize,
) -> PyResult<Vec<Option<Vec<f64>>>> {
    optional_list(descriptors, n, "descriptors", |item| {
        Ok(array1(item, "a descriptor")?.as_slice()?.to_vec())
    })
}

fn covariance_list(
    covariances: Option<&Bound<'_, PyAny>>,
    n: usize,
) -> PyResult<Vec<Option<[f64; 4]>>> {
    optional_list(covariances, n, "covariances", |item| {
        let a = array2(item, "a covariance", &[2])?;
        let a = a.as_array();
        if a.nrows() != 2 {
            return Err(PyValueError::new_err(format!(
                "a covariance must be 2×2, got shape {:?}",
                a.shape()
            )));
        }
        Ok([a[[0, 0]], a[[0, 1]], a[[1, 0]], a[[1, 1]]])
    })
}

fn class_list(classes: Option<&Bound<'_, PyAny>>, n: usize) -> PyResult<Vec<DetectedClass>> {
    let Some(c) = classes else {
        return Ok(vec![DetectedClass::Unknown; n]);
    };
    let mut out = Vec::with_capacity(n);
    for item in c.try_iter()? {
        let item = item?;
        out.push(if item.is_none() {
            DetectedClass::Unknown
        } else if let Ok(s) = item.extract::<String>() {
            DetectedClass::Name(s)
        } else if let Ok(d) = item.cast::<PyDict>() {
            let mut scores = Vec::new();
            for (k, v) in d.iter() {
                scores.push((k.extract::<String>()?, v.extract::<f64>()?));
            }
            DetectedClass::Scores(scores)
        } else {
            return Err(PyTypeError::new_err(
                "each class must be None, a class name or a dict of class scores",
            ));
        });
    }
    if out.len() != n {
        return Err(PyValueError::new_err(format!(
            "classes: {} given for {n} positions",
            out.len()
        )));
    }
    Ok(out)
}

/// A depth image as metres: uint16 millimetres, or float32 / float64 metres.
fn depth_image(image: &Bound<'_, PyAny>) -> PyResult<DepthImage> {
    let shape_err = || PyValueError::new_err("image must be a 2-D (height, width) array");
    let (h, w, data): (usize, usize, Vec<f32>) = if let Ok(a) = image.cast::<PyArray2<u16>>() {
        let r = a.readonly();
        let v = r.as_array();
        let (h, w) = v.dim();
        (h, w, v.iter().map(|&mm| f32::from(mm) * 1e-3).collect())
    } else if let Ok(a) = image.cast::<PyArray2<f32>>() {
        let r = a.readonly();
        let (h, w) = (a.shape()[0], a.shape()[1]);
        let data = match r.as_slice() {
            Ok(s) => s.to_vec(),
            Err(_) => r.as_array().iter().copied().collect(),
        };
        (h, w, data)
    } else if let Ok(a) = image.cast::<PyArray2<f64>>() {
        let r = a.readonly();
        let v = r.as_array();
        let (h, w) = v.dim();
        (h, w, v.iter().map(|&m| m as f32).collect())
    } else {
        if image
            .getattr("ndim")
            .and_then(|n| n.extract::<usize>())
            .is_ok_and(|n| n != 2)
        {
            return Err(shape_err());
        }
        return Err(PyTypeError::new_err(
            "image must be a 2-D numpy array of uint16 (millimetres) or float32 (metres)",
        ));
    };
    let (w, h) = (
        u32::try_from(w).map_err(|_| shape_err())?,
        u32::try_from(h).map_err(|_| shape_err())?,
    );
    Ok(DepthImage {
        width: w,
        height: h,
        data,
    })
}

#[pymethods]
impl Localizer {
    #[new]
    #[pyo3(signature = (map, config=None, models=None, grid=None, seed=0, *, options=None, hybrid=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        map: Option<&Bound<'_, PyAny>>,
        config: Option<&Bound<'_, PyAny>>,
        models: Option<&Bound<'_, PyAny>>,
        grid: Option<&Bound<'_, PyAny>>,
        seed: u64,
        options: Option<&Bound<'_, PyDict>>,
        hybrid: Option<PathBuf>,
    ) -> PyResult<Self> {
        let (cfg, _) = base_config(config)?;
        let cfg = with_options(cfg, options)?;
        let hybrid = match hybrid {
            Some(path) => Some(
                py.detach(|| objloc_hybrid::HybridMap::load(&path))
                    .map_err(format_error)?,
            ),
            None => None,
        };
        let map = match (map, &hybrid) {
            (Some(map), _) => object_map(py, map)?,
            (None, Some(h)) if grid.is_none() => Arc::new(MapBundle::hybrid(h.clone()).objects),
            (None, _) => match grid_of(py, grid)? {
                Some(g) => Arc::new(objloc_core::object_map::ObjectMap::over_grid(&g)),
                None => {
                    return Err(PyTypeError::new_err(
                        "map may be None only with a grid (the map is then the grid's extent, with no objects) or a hybrid map (its nodes' extent)",
                    ));
                }
            },
        };
        let mut b = bundle(py, map, models, grid)?;
        b.hybrid = hybrid;
        let inner = py
            .detach(|| RsLocalizer::new(b, cfg, seed))
            .map_err(localizer_error)?;
        Ok(Localizer { inner })
    }

    /// A localizer for replaying `dataset`, configured as `objloc localize --dataset` does:
    /// its map, and unless `config` is a TOML file, the dataset's object sensor (σ of Eq. 4,
    /// field of view and range for the health check).
    #[staticmethod]
    #[pyo3(signature = (dataset, config=None, models=None, grid=None, seed=0, *, options=None))]
    fn for_dataset(
        py: Python<'_>,
        dataset: &Bound<'_, Dataset>,
        config: Option<&Bound<'_, PyAny>>,
        models: Option<&Bound<'_, PyAny>>,
        grid: Option<&Bound<'_, PyAny>>,
        seed: u64,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let ds: &RsDataset = &dataset.get().inner;
        let (mut cfg, from_file) = base_config(config)?;
        if !from_file {
            cfg.filter.update.sigma_position = ds.meta.sensor.sigma_position;
            cfg.filter.health.view.sensor = ds.meta.sensor;
        }
        let cfg = with_options(cfg, options)?;
        let b = bundle(py, Arc::new(ds.map.clone()), models, grid)?;
        let inner = py
            .detach(|| RsLocalizer::new(b, cfg, seed))
            .map_err(localizer_error)?;
        Ok(Localizer { inner })
    }

    /// Odometry: the robot's pose `(x, y, theta)` in its odometry frame at `stamp` (seconds).
    /// The filter predicts by the increment between the odometry of consecutive sensor steps.
    fn odometry(&mut self, stamp: f64, x: f64, y: f64, theta: f64) -> PyResult<()> {
        self.inner
            .odometry(stamp, Se2::new(x, y, theta))
            .map_err(localizer_error)
    }

    /// A depth frame: a (height, width) array of uint16 millimetres or float32 metres (0 = no
    /// data), and the `objloc.Camera` that took it. It is segmented into objects' partial views,
    /// each described by PVHK when the models need it, and weighed (one filter step).
    #[pyo3(signature = (stamp, image, camera, *, particles=false))]
    fn depth(
        &mut self,
        py: Python<'_>,
        stamp: f64,
        image: &Bound<'_, PyAny>,
        camera: &Camera,
        particles: bool,
    ) -> PyResult<Estimate> {
        let img = depth_image(image)?;
        let cam = camera.frame;
        let loc = &mut self.inner;
        let e = py.detach(|| loc.depth(stamp, &img, &cam));
        estimate(py, &self.inner, e, particles)
    }

    /// A planar range scan, as `sensor_msgs/LaserScan` carries it: beam `i` at bearing
    /// `angle_min + i·angle_increment` (radians, counter-clockwise, laser frame); ranges outside
    /// `[range_min, range_max)`, NaN or infinite mean no return (`range_max` defaults to the
    /// largest finite range). `laser_pose` is the laser's `(x, y, yaw)` on the robot. Needs a
    /// `grid`.
    #[pyo3(signature = (stamp, ranges, angle_min, angle_increment, range_min=0.0, range_max=None, laser_pose=(0.0, 0.0, 0.0), *, particles=false))]
    #[allow(clippy::too_many_arguments)]
    fn scan(
        &mut self,
        py: Python<'_>,
        stamp: f64,
        ranges: &Bound<'_, PyAny>,
        angle_min: f64,
        angle_increment: f64,
        range_min: f64,
        range_max: Option<f64>,
        laser_pose: (f64, f64, f64),
        particles: bool,
    ) -> PyResult<Estimate> {
        let ranges = array1(ranges, "ranges")?.as_slice()?.to_vec();
        let range_max = range_max.unwrap_or_else(|| {
            ranges
                .iter()
                .copied()
                .filter(|r| r.is_finite())
                .fold(range_min, f64::max)
                + 1e-9
        });
        let scan = PlanarScan {
            angle_min,
            angle_increment,
            ranges,
            range_min,
            range_max,
            robot_from_laser: Se2::new(laser_pose.0, laser_pose.1, laser_pose.2),
        };
        let loc = &mut self.inner;
        let e = py.detach(|| loc.scan(stamp, &scan));
        estimate(py, &self.inner, e, particles)
    }

    /// Detections from any external detector: `positions` an (K, 2) or (K, 3) array of the
    /// objects' positions in the robot frame (x forward, y left, z up; metres); `classes` per
    /// detection None, a class name or a dict of class scores; `descriptors` per detection
    /// None or a PVHK descriptor computed with the models' parameters; `covariances` per
    /// detection None or the 2×2 covariance (m², robot frame) of its x and y, which widens
    /// Eq. 4 by what the detector knows of its own error.
    #[pyo3(signature = (stamp, positions, classes=None, descriptors=None, covariances=None, *, particles=false))]
    #[allow(clippy::too_many_arguments)]
    fn detections(
        &mut self,
        py: Python<'_>,
        stamp: f64,
        positions: &Bound<'_, PyAny>,
        classes: Option<&Bound<'_, PyAny>>,
        descriptors: Option<&Bound<'_, PyAny>>,
        covariances: Option<&Bound<'_, PyAny>>,
        particles: bool,
    ) -> PyResult<Estimate> {
        let p = rows(positions, "positions")?;
        let c = class_list(classes, p.len())?;
        let d = descriptor_list(descriptors, p.len())?;
        let v = covariance_list(covariances, p.len())?;
        let dets: Vec<Detection> = p
            .into_iter()
            .zip(c)
            .zip(d)
            .zip(v)
            .map(|(((position, class), descriptor), covariance)| Detection {
                position,
                class,
                descriptor,
                covariance,
            })
            .collect();
        let loc = &mut self.inner;
        let e = py.detach(|| loc.detections(stamp, &dets));
        estimate(py, &self.inner, e, particles)
    }

    /// A place observation against the hybrid map given as `hybrid=` (Park et al. 2009
    /// Sec. 4): the path of an observation file (`objloc experiment hybrid --out` writes them)
    /// or a dict of `descriptors` (K, D), `points` (K, 3) in the robot frame (x forward, y left,
    /// z up; metres), optional `ranges` (K,) and `depth_map` (360,) ranges in metres at 1° steps
    /// counter-clockwise from x (NaN, 0 or inf = no depth). Returns `(estimate, fix)`: `fix` is
    /// the hybrid map's answer as a dict (`node`, `pose_in_world`, `confidence`, `fell_back`,
    /// `candidates`, …) and the filter's belief is reset around it, or None when nothing was
    /// recognized.
    #[pyo3(signature = (stamp, observation, *, particles=false))]
    fn place<'py>(
        &mut self,
        py: Python<'py>,
        stamp: f64,
        observation: &Bound<'py, PyAny>,
        particles: bool,
    ) -> PyResult<(Estimate, Option<Bound<'py, PyAny>>)> {
        let obs = place_observation(py, observation)?;
        let loc = &mut self.inner;
        let p = py
            .detach(|| loc.place(stamp, &obs))
            .map_err(localizer_error)?;
        let e = Estimate::new(py, &p.estimate, particles.then(|| self.inner.particles()))?;
        let fix = match &p.fix {
            Ok(r) => {
                let text =
                    serde_json::to_string(r).map_err(|e| PyValueError::new_err(e.to_string()))?;
                Some(py.import("json")?.call_method1("loads", (text,))?)
            }
            Err(_) => None,
        };
        Ok((e, fix))
    }

    /// Object observations perceived elsewhere, weighed as a depth frame's: an
    /// `objloc.Frame` of a dataset, or `positions` (K, 2) in the robot frame with optional
    /// PVHK `descriptors` and class labels. What `replay` feeds per step.
    #[pyo3(signature = (stamp, objects, descriptors=None, classes=None, *, particles=false))]
    fn observations(
        &mut self,
        py: Python<'_>,
        stamp: f64,
        objects: &Bound<'_, PyAny>,
        descriptors: Option<&Bound<'_, PyAny>>,
        classes: Option<Vec<Option<String>>>,
        particles: bool,
    ) -> PyResult<Estimate> {
        let loc = &mut self.inner;
        let e = if let Ok(f) = objects.cast::<Frame>() {
            let frame = &f.get().inner.objects;
            py.detach(|| loc.observations(stamp, frame))
        } else {
            let p = rows(objects, "positions")?;
            let d = descriptor_list(descriptors, p.len())?;
            let classes = classes.unwrap_or_else(|| vec![None; p.len()]);
            if classes.len() != p.len() {
                return Err(PyValueError::new_err("classes: one per position"));
            }
            let obs: Vec<ObjectObservation> = p
                .into_iter()
                .zip(d)
                .zip(classes)
                .map(|((p, descriptor), class)| ObjectObservation {
                    position: [p[0], p[1]],
                    class,
                    descriptor,
                    partial_view: None,
                    covariance: None,
                    ground_points: Vec::new(),
                    truth: None,
                })
                .collect();
            py.detach(|| loc.observations(stamp, &obs))
        };
        estimate(py, &self.inner, e, particles)
    }

    /// Replays a whole dataset, as `objloc localize` does: per step its odometry, then its
    /// observations (or its depth PNG, for a frames dataset). The loop runs in Rust without
    /// the GIL; returns one `Estimate` per step (with particles when asked for — each step's
    /// copy costs N × 32 bytes).
    #[pyo3(signature = (dataset, *, particles=false))]
    fn replay(
        &mut self,
        py: Python<'_>,
        dataset: &Bound<'_, Dataset>,
        particles: bool,
    ) -> PyResult<Vec<Estimate>> {
        let d = dataset.get();
        let ds = d.inner.clone();
        let frames = match (&d.frames, &d.dir) {
            (Some(f), Some(dir)) => Some((f.clone(), dir.clone())),
            _ => None,
        };
        let loc = &mut self.inner;
        let result = py.detach(|| {
            let on_disk = frames.as_ref().map(|(f, dir)| FramesOnDisk {
                frames: f,
                dir: dir.as_path(),
            });
            let mut clouds = Vec::new();
            replay_dataset(&ds, on_disk, None, loc, |_, l, _| {
                if particles {
                    clouds.push(l.particles().clone());
                }
                Ok(())
            })
            .map(|e| (e, clouds))
        });
        let (estimates, clouds) = result.map_err(|e| match e {
            ReplayError::Format(e) => format_error(e),
            ReplayError::Localizer(e) => localizer_error(e),
            e => ObjlocError::new_err(one_line(&e)),
        })?;
        estimates
            .iter()
            .enumerate()
            .map(|(t, e)| Estimate::new(py, e, clouds.get(t)))
            .collect()
    }

    /// Localizes from a robot recording, as `objloc localize --bag` does: a ROS 2 bag (MCAP) or
    /// a ROS 1 bag, its messages in stamp order through the one driver — odometry
    /// (`nav_msgs/Odometry`), scans (`sensor_msgs/LaserScan`, placed on the robot by `/tf_static`
    /// or `/tf`), detections (`vision_msgs/Detection3DArray`, when `detections_topic` is given),
    /// depth frames (`sensor_msgs/Image` 16UC1 or 32FC1 with the `sensor_msgs/CameraInfo` of
    /// `camera_info_topic`, when `depth_topic` is given: perceived as `depth` perceives them).
    /// `scan_topic=None` reads no scan. Returns `(estimates, summary)`: one `Estimate` per sensor
    /// step, and a dict of what was used and skipped (`odometry`, `scans`, `detections`,
    /// `depth_frames`, `transforms`, `skipped`, `gaps`, `span`). Raises `objloc.FormatError` for a damaged
    /// file, `objloc.RecordingError` for a missing topic or transform.
    #[pyo3(signature = (path, *, odom_topic="/odom".to_string(), scan_topic=Some("/scan".to_string()), detections_topic=None, depth_topic=None, camera_info_topic="/camera/depth/camera_info".to_string(), tf_topic="/tf".to_string(), tf_static_topic="/tf_static".to_string(), base_frame=None, laser_at_base=false, max_gap=5.0, particles=false))]
    #[allow(clippy::too_many_arguments)]
    fn replay_bag(
        &mut self,
        py: Python<'_>,
        path: PathBuf,
        odom_topic: String,
        scan_topic: Option<String>,
        detections_topic: Option<String>,
        depth_topic: Option<String>,
        camera_info_topic: String,
        tf_topic: String,
        tf_static_topic: String,
        base_frame: Option<String>,
        laser_at_base: bool,
        max_gap: f64,
        particles: bool,
    ) -> PyResult<(Vec<Estimate>, Py<PyDict>)> {
        let topics = TopicArgs {
            odom: odom_topic,
            scan: scan_topic,
            detections: detections_topic,
            camera_info: depth_topic.as_ref().map(|_| camera_info_topic),
            depth: depth_topic,
            tf: tf_topic,
            tf_static: tf_static_topic,
        };
        let options = DriveOptions {
            base_frame,
            laser_at_base,
        };
        recordings::replay_bag(
            py,
            &mut self.inner,
            path,
            topics,
            options,
            max_gap,
            particles,
        )
    }

    /// Localizes from a CARMEN log (an `objloc.CarmenLog` or its path), as `objloc localize
    /// --carmen` does: per FLASER line the last ODOM line before it, then the scan. Returns
    /// `(estimates, summary)` as `replay_bag`; the summary's `ground_truth` holds the log's
    /// corrected poses as rows `stamp, x, y, theta`, at the estimates' stamps.
    #[pyo3(signature = (log, *, max_gap=5.0, particles=false))]
    fn replay_carmen(
        &mut self,
        py: Python<'_>,
        log: &Bound<'_, PyAny>,
        max_gap: f64,
        particles: bool,
    ) -> PyResult<(Vec<Estimate>, Py<PyDict>)> {
        let loaded;
        let log = match log.cast::<CarmenLog>() {
            Ok(l) => l.get(),
            Err(_) => {
                let path: PathBuf = log.extract().map_err(|_| {
                    PyTypeError::new_err("log must be an objloc.CarmenLog or the path of a log")
                })?;
                loaded = CarmenLog::load(py, path, None)?;
                &loaded
            }
        };
        recordings::replay_carmen(py, &mut self.inner, log, max_gap, particles)
    }

    /// The particles now, as an (N, 4) array of rows `x, y, theta, weight`.
    fn particles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        particle_array(py, self.inner.particles())
    }

    /// The whole configuration as TOML (a file `config=` reads back).
    #[getter]
    fn config(&self) -> String {
        self.inner.config().to_toml()
    }

    /// The evidence weighed: `"objects"`, `"scan"` or `"fused"`.
    #[getter]
    fn evidence(&self) -> String {
        format!("{:?}", self.inner.evidence()).to_lowercase()
    }

    /// The object update: `"position"`, `"class"` or `"glsor3d"`.
    #[getter]
    fn object_update(&self) -> String {
        format!("{:?}", self.inner.object_update()).to_lowercase()
    }

    /// The number of particles.
    #[getter]
    fn num_particles(&self) -> usize {
        self.inner.particles().x.len()
    }

    fn __repr__(&self) -> String {
        let m = &self.inner.map();
        format!(
            "Localizer({} particles, {} evidence, {} update, map of {} objects{}{})",
            self.inner.particles().x.len(),
            self.evidence(),
            self.object_update(),
            m.objects.objects.len(),
            if m.grid.is_some() { ", grid" } else { "" },
            if m.models.is_some() { ", models" } else { "" }
        )
    }
}

/// Prints a whole configuration: a preset's (default `objloc`) or a TOML file's, with
/// `options` laid over it; what `objloc config show` prints.
#[pyfunction]
#[pyo3(signature = (config=None, *, options=None))]
pub fn config_toml(
    config: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<String> {
    let (cfg, _) = base_config(config)?;
    Ok(with_options(cfg, options)?.to_toml())
}
