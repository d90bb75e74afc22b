//! Robot recordings from Python: `objloc.load_bag` (a ROS 2 MCAP bag or a ROS 1 bag: its
//! topics) and the streams `Localizer.replay_bag` / `Localizer.replay_carmen` feed through
//! objloc-bag's one driver, as `objloc localize --bag` / `--carmen` do.

use crate::data::{CarmenLog, trajectory_array};
use crate::errors::{FormatError, RecordingError, localizer_error, one_line};
use crate::types::Estimate;
use numpy::PyArray2;
use objloc_bag::BagError;
use objloc_bag::carmen::carmen_events;
use objloc_bag::driver::{self, DriveOptions, Event, Ordering, Summary, Topics};
use objloc_bag::recording::{self, Format, ReadOptions, Topic};
use objloc_localizer::{Localizer, LocalizerEstimate};
use objloc_pf::Particles;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A `BagError` as `objloc.FormatError` (the file is damaged, undecodable or of another
/// format), `objloc.LocalizerError` (the localizer refused an input) or
/// `objloc.RecordingError` (a topic or transform the run needs is missing).
pub fn bag_error(e: BagError) -> PyErr {
    match e {
        BagError::Localizer { source, .. } => localizer_error(source),
        e if e.is_malformed() => FormatError::new_err(one_line(&e)),
        e => RecordingError::new_err(one_line(&e)),
    }
}

/// A robot recording: a ROS 2 bag (MCAP) or a ROS 1 bag (v2.0), told apart by their magic
/// bytes. `objloc.load_bag(path)` reads its topics; `Localizer.replay_bag(path)` localizes
/// from it.
#[pyclass(module = "objloc", frozen)]
pub struct Bag {
    path: PathBuf,
    format: Format,
    topics: Vec<Topic>,
}

#[pymethods]
impl Bag {
    /// Reads the topics of the recording at `path` (every message is counted, none kept).
    /// Raises `objloc.FormatError` for a damaged file or another format.
    #[staticmethod]
    pub fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let rec = py
            .detach(|| recording::read(&path, &|_: &str| false, &ReadOptions::default()))
            .map_err(bag_error)?;
        Ok(Bag {
            path,
            format: rec.format,
            topics: rec.topics,
        })
    }

    /// The file.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// `"MCAP"` or `"ROS 1 bag v2.0"`.
    #[getter]
    fn format(&self) -> &'static str {
        self.format.name()
    }

    /// One dict per topic, in order of first appearance: `name`, `type`, `encoding`, `count`,
    /// `rate_hz`, `first` and `last` (log times, seconds) and `use`: what objloc does with it
    /// (None: not read).
    #[getter]
    fn topics<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.topics
            .iter()
            .map(|t| {
                let d = PyDict::new(py);
                d.set_item("name", &t.name)?;
                d.set_item("type", &t.type_name)?;
                d.set_item("encoding", &t.encoding)?;
                d.set_item("count", t.count)?;
                d.set_item("rate_hz", t.rate_hz())?;
                d.set_item("first", t.first_ns as f64 * 1e-9)?;
                d.set_item("last", t.last_ns as f64 * 1e-9)?;
                let used = match (t.message_type(), t.wire()) {
                    (Some(ty), Some(_)) => Some(ty.use_in_objloc()),
                    _ => None,
                };
                d.set_item("use", used)?;
                Ok(d)
            })
            .collect()
    }

    /// Messages over all topics.
    fn __len__(&self) -> usize {
        self.topics
            .iter()
            .map(|t| usize::try_from(t.count).unwrap_or(usize::MAX))
            .sum()
    }

    fn __repr__(&self) -> String {
        format!(
            "Bag({}, {}, {} topics, {} messages)",
            self.path.display(),
            self.format.name(),
            self.topics.len(),
            self.__len__()
        )
    }
}

/// The topics of `replay_bag`'s keyword arguments.
pub struct TopicArgs {
    pub odom: String,
    pub scan: Option<String>,
    pub detections: Option<String>,
    pub depth: Option<String>,
    pub camera_info: Option<String>,
    pub tf: String,
    pub tf_static: String,
}

impl TopicArgs {
    fn topics(self) -> Topics {
        Topics {
            odom: self.odom,
            scan: self.scan,
            detections: self.detections,
            depth: self.depth,
            camera_info: self.camera_info,
            tf: self.tf,
            tf_static: self.tf_static,
        }
    }
}

/// What a replay gave: one estimate per sensor step (with its particles when asked for),
/// and what the driver used and skipped.
struct Run {
    estimates: Vec<LocalizerEstimate>,
    clouds: Vec<Particles>,
    summary: Summary,
}

fn drive(
    loc: &mut Localizer,
    events: &[Event],
    ordering: Ordering,
    topics: &Topics,
    options: &DriveOptions,
    particles: bool,
) -> Result<Run, BagError> {
    let mut estimates = Vec::new();
    let mut clouds = Vec::new();
    let mut summary = driver::drive(events, loc, options, topics, |l, step| {
        estimates.push(step.estimate.clone());
        if particles {
            clouds.push(l.particles().clone());
        }
        Ok(())
    })?;
    for (k, v) in ordering.skipped {
        *summary.skipped.entry(k).or_default() += v;
    }
    summary.gaps = ordering.gaps;
    Ok(Run {
        estimates,
        clouds,
        summary,
    })
}

/// Streams the recording at `path` through `loc` (topics as given), as
/// `objloc localize --bag` does.
pub fn replay_bag(
    py: Python<'_>,
    loc: &mut Localizer,
    path: PathBuf,
    topics: TopicArgs,
    options: DriveOptions,
    max_gap: f64,
    particles: bool,
) -> PyResult<(Vec<Estimate>, Py<PyDict>)> {
    let topics = topics.topics();
    let run = py
        .detach(|| {
            let rec = recording::read(&path, &|t: &str| topics.wants(t), &ReadOptions::default())?;
            let (events, ordering) = driver::bag_events(&rec, &topics, max_gap)?;
            drive(loc, &events, ordering, &topics, &options, particles)
        })
        .map_err(bag_error)?;
    finish(py, run, None)
}

/// Streams a CARMEN log through `loc` (scans and the odometry before each), as
/// `objloc localize --carmen` does; the summary carries the log's corrected poses as
/// `ground_truth`.
pub fn replay_carmen(
    py: Python<'_>,
    loc: &mut Localizer,
    log: &CarmenLog,
    max_gap: f64,
    particles: bool,
) -> PyResult<(Vec<Estimate>, Py<PyDict>)> {
    let log = log.inner.clone();
    let topics = Topics::default();
    let (run, rec) = py
        .detach(|| {
            let rec = carmen_events(&log);
            let (events, ordering) = driver::order(rec.events.clone(), max_gap);
            drive(
                loc,
                &events,
                ordering,
                &topics,
                &DriveOptions::default(),
                particles,
            )
            .map(|mut run| {
                run.summary.stamps_adjusted = rec.stamps_adjusted;
                (run, rec)
            })
        })
        .map_err(bag_error)?;
    let gt = trajectory_array(py, &rec.ground_truth);
    let (estimates, summary) = finish(py, run, Some(gt))?;
    summary
        .bind(py)
        .set_item("scans_without_odometry", rec.scans_without_odometry)?;
    Ok((estimates, summary))
}

fn finish(
    py: Python<'_>,
    run: Run,
    ground_truth: Option<Bound<'_, PyArray2<f64>>>,
) -> PyResult<(Vec<Estimate>, Py<PyDict>)> {
    let estimates = run
        .estimates
        .iter()
        .enumerate()
        .map(|(t, e)| Estimate::new(py, e, run.clouds.get(t)))
        .collect::<PyResult<Vec<_>>>()?;
    let s = &run.summary;
    let d = PyDict::new(py);
    d.set_item("odometry", s.odometry)?;
    d.set_item("scans", s.scans)?;
    d.set_item("detections", s.detections)?;
    d.set_item("depth_frames", s.depth_frames)?;
    d.set_item("transforms", s.transforms)?;
    d.set_item("skipped", s.skipped.clone())?;
    d.set_item("gaps", s.gaps.clone())?;
    d.set_item("stamps_adjusted", s.stamps_adjusted)?;
    d.set_item("span", s.span)?;
    if let Some(gt) = ground_truth {
        d.set_item("ground_truth", gt)?;
    }
    Ok((estimates, d.unbind()))
}
