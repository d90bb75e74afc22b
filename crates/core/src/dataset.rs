//! A dataset directory: what a robot recorded, and (in simulation) where it really was.
//!
//! ```text
//! DIR/dataset.json       metadata: version, name, sensor settings, how it was made
//! DIR/map.json           the object map the data was recorded in (see object_map)
//! DIR/odometry.tum       one odometry pose per step (TUM), the robot's own dead reckoning
//! DIR/groundtruth.tum    one true pose per step (TUM), optional
//! DIR/observations.json  one frame per step: the objects seen, positions in the robot frame
//! DIR/grid.yaml          the building's occupancy grid or floor plan (map_server YAML + PGM), optional
//! DIR/scans.json         one planar range scan per step (`{"version": 1, "scans": [...]}`), optional
//! ```
//!
//! The grid ([`Dataset::load_grid`]) is what the localizer draws its uniform start in (free
//! cells only) and weighs scans against; `objloc simulate` writes the world's. The scans
//! ([`Dataset::load_scans`], [`PlanarScan`] each, `null` for a beam without return) are taken at
//! the frames' stamps. Datasets without either load as before.
//!
//! Step `t` pairs odometry pose `t`, ground-truth pose `t` and frame `t`; the localizer moves
//! its particles by the odometry increment from step `t − 1` to `t`, then weighs frame `t`.
//!
//! # Frames datasets: depth images instead of objects
//!
//! A dataset can instead carry what a depth camera recorded, and leave perception to the
//! localizer (`objloc localize` segments each frame, describes each view by PVHK and estimates
//! its `T̃` itself). Then `dataset.json` has a `camera` — the intrinsics of the frames and the
//! camera's mounting on the robot — and each frame of `observations.json` names its depth PNG
//! (16-bit, TUM convention: metres × 5000, 0 = no data; the z depth along the optical axis),
//! relative to the dataset directory, with `objects` empty:
//!
//! ```json
//! "camera": {
//!   "intrinsics": { "width": 320, "height": 240, "fx": 262.5, "fy": 262.5, "cx": 159.5, "cy": 119.5 },
//!   "mounting": { "height": 1.2, "tilt": 0.35 }
//! }
//! ```
//!
//! ```json
//! { "version": 1, "frames": [ { "stamp": 0.0, "objects": [], "depth": "frames/000000.png",
//!                                "labels": "labels/000000.png" }, … ] }
//! ```
//!
//! The mounting is either `height` (metres, optical centre above the floor) with an optional
//! `tilt` (radians, positive looks down; the optical axis otherwise along robot x), or a full
//! extrinsic `robot_from_camera`: the 4×4 row-major homogeneous transform taking points of the
//! optical frame (x right, y down, z forward) to the robot frame (x forward, y left, z up, origin
//! on the floor under the robot's reference point). `labels` (optional, 16-bit instance ids,
//! 0 = nothing) is ground truth for scoring the segmentation; the localizer never reads it.
//! [`Dataset::load_with_frames`] reads both kinds; [`Dataset::load`] returns the stored
//! observations only (empty for a frames dataset).

use crate::error::{FormatError, TEXT_LIMIT, from_json_str, read_text_limited, write_atomic};
use crate::object_map::ObjectMap;
use crate::occupancy_grid::OccupancyGrid;
use crate::planar_scan::PlanarScan;
use crate::tum::{StampedPose, read_tum, write_tum};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

mod frames;
pub use frames::{CameraMounting, DepthCameraSpec, DepthFrames, FrameFiles};
use frames::{check_camera, frame_files};

/// The dataset format version this build reads and writes.
pub const DATASET_VERSION: u32 = 1;

/// The object sensor's field of view and noise, as recorded with the data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSensorSpec {
    /// Horizontal field of view (degrees).
    pub fov_deg: f64,
    /// Closest range at which objects are reported (metres).
    pub min_range: f64,
    /// Farthest range at which objects are reported (metres).
    pub max_range: f64,
    /// Standard deviation of the reported position, per axis (metres); σ_T of Eq. 4.
    pub sigma_position: f64,
}

impl Default for ObjectSensorSpec {
    /// A Kinect-like sensor: 57°, 0.5–4.5 m, σ = 0.15 m (GLSOR-3D, Sec. V-A).
    fn default() -> Self {
        ObjectSensorSpec {
            fov_deg: 57.0,
            min_range: 0.5,
            max_range: 4.5,
            sigma_position: 0.15,
        }
    }
}

/// `dataset.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetMeta {
    /// Format version, [`DATASET_VERSION`].
    pub version: u32,
    /// A human-readable name.
    pub name: String,
    /// The object sensor's settings.
    pub sensor: ObjectSensorSpec,
    /// What made the data (e.g. `objloc simulate --world default --seed 1`).
    #[serde(default)]
    pub source: String,
}

/// What the simulator knows about an observation and a localizer must not use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservationTruth {
    /// The map object that produced the observation; `None` for clutter.
    pub object_id: Option<u32>,
    /// The true view angle (Eq. 6 of GLSOR-3D), radians in `[0, 2π)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub view_angle: Option<f64>,
}

/// One observed object `z_n = (T̃_n, d_n)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectObservation {
    /// `T̃_n`: the object's position in the robot frame (metres, x forward, y left).
    pub position: [f64; 2],
    /// A hard class label from a detector, if it gave one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub class: Option<String>,
    /// `d_n`: the partial-view descriptor (PVHK, L values), if computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub descriptor: Option<Vec<f64>>,
    /// A partial view file (depth PNG or point cloud), relative to the dataset directory.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub partial_view: Option<String>,
    /// The detector's covariance of `position` in the robot frame, row-major 2×2 (m²); it
    /// widens Eq. 4 (`objloc_pf::detection_covariance`). `None`: Eq. 4's σ_T alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub covariance: Option<[f64; 4]>,
    /// A few of the view's points projected on the floor (robot frame, metres, spread over
    /// the view), which Eq. 4 weighs against the object's footprint
    /// (`objloc_pf::footprint_likelihood`); empty when the view gave none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ground_points: Vec<[f64; 2]>,
    /// Ground truth, for evaluation only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<ObservationTruth>,
}

/// The observations of one step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Frame {
    /// Time stamp (seconds), equal to the odometry stamp of the same step.
    pub stamp: f64,
    /// The objects seen.
    pub objects: Vec<ObjectObservation>,
}

/// `dataset.json` as stored: [`DatasetMeta`] and a frames dataset's camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MetaFile {
    version: u32,
    name: String,
    sensor: ObjectSensorSpec,
    #[serde(default)]
    source: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    camera: Option<DepthCameraSpec>,
}

/// A frame of `observations.json` as stored: [`Frame`] and a frames dataset's files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FrameRecord {
    stamp: f64,
    objects: Vec<ObjectObservation>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) depth: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) labels: Option<String>,
}

/// `observations.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObservationsFile {
    version: u32,
    frames: Vec<FrameRecord>,
}

/// A whole dataset in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// `dataset.json`.
    pub meta: DatasetMeta,
    /// `map.json`.
    pub map: ObjectMap,
    /// `odometry.tum`.
    pub odometry: Vec<StampedPose>,
    /// `groundtruth.tum`, when known.
    pub ground_truth: Option<Vec<StampedPose>>,
    /// `observations.json`.
    pub frames: Vec<Frame>,
}

/// The file names inside a dataset directory.
pub mod files {
    /// Metadata.
    pub const META: &str = "dataset.json";
    /// Object map.
    pub const MAP: &str = "map.json";
    /// Odometry trajectory.
    pub const ODOMETRY: &str = "odometry.tum";
    /// Ground-truth trajectory.
    pub const GROUND_TRUTH: &str = "groundtruth.tum";
    /// Observations.
    pub const OBSERVATIONS: &str = "observations.json";
    /// Occupancy grid or floor plan (map_server YAML; its image beside it, `grid.pgm`).
    pub const GRID: &str = "grid.yaml";
    /// Planar scans, one per step.
    pub const SCANS: &str = "scans.json";
}

/// `scans.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScansFile {
    version: u32,
    scans: Vec<PlanarScan>,
}

impl Dataset {
    /// Number of steps.
    #[must_use]
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// True when the dataset has no steps.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// The true pose of every step, if the dataset has ground truth.
    #[must_use]
    pub fn true_poses(&self) -> Option<Vec<crate::se2::Se2>> {
        self.ground_truth
            .as_ref()
            .map(|g| g.iter().map(|p| p.pose).collect())
    }

    /// Writes the dataset into `dir` (created if needed); each file is written atomically.
    pub fn save(&self, dir: &Path) -> Result<(), FormatError> {
        self.save_with_frames(dir, None)
    }

    /// Writes the dataset, and with `frames` the camera and each step's image files (which the
    /// caller writes), as a frames dataset (see the [module docs](self)).
    pub fn save_with_frames(
        &self,
        dir: &Path,
        frames: Option<&DepthFrames>,
    ) -> Result<(), FormatError> {
        std::fs::create_dir_all(dir).map_err(|e| FormatError::io(dir, e))?;
        let m = &self.meta;
        let meta = MetaFile {
            version: m.version,
            name: m.name.clone(),
            sensor: m.sensor,
            source: m.source.clone(),
            camera: frames.map(|f| f.camera.clone()),
        };
        let meta = serde_json::to_string_pretty(&meta).expect("metadata serializes");
        write_atomic(&dir.join(files::META), meta.as_bytes())?;
        self.map.save(&dir.join(files::MAP))?;
        write_tum(&dir.join(files::ODOMETRY), &self.odometry)?;
        if let Some(gt) = &self.ground_truth {
            write_tum(&dir.join(files::GROUND_TRUTH), gt)?;
        }
        let records = self
            .frames
            .iter()
            .enumerate()
            .map(|(t, f)| {
                let files = frames.and_then(|d| d.files.get(t));
                FrameRecord {
                    stamp: f.stamp,
                    objects: f.objects.clone(),
                    depth: files.map(|x| x.depth.clone()),
                    labels: files.and_then(|x| x.labels.clone()),
                }
            })
            .collect();
        let obs = ObservationsFile {
            version: DATASET_VERSION,
            frames: records,
        };
        let text = serde_json::to_string(&obs).expect("observations serialize");
        write_atomic(&dir.join(files::OBSERVATIONS), text.as_bytes())
    }

    /// Reads and cross-checks a dataset directory; a frames dataset's observations are the
    /// stored ones (empty), see [`Dataset::load_with_frames`].
    pub fn load(dir: &Path) -> Result<Self, FormatError> {
        Ok(Self::load_with_frames(dir)?.0)
    }

    /// Reads and cross-checks a dataset directory, and for a frames dataset its camera and
    /// frame files (each checked to be a relative path inside `dir` to an existing file).
    pub fn load_with_frames(dir: &Path) -> Result<(Self, Option<DepthFrames>), FormatError> {
        if !dir.is_dir() {
            return Err(FormatError::file(
                dir,
                "is not a dataset directory (expected dataset.json, odometry.tum, observations.json inside)",
            ));
        }
        let meta_path = dir.join(files::META);
        let stored: MetaFile =
            from_json_str(&read_text_limited(&meta_path, TEXT_LIMIT)?, &meta_path)?;
        let camera = stored.camera;
        let meta = DatasetMeta {
            version: stored.version,
            name: stored.name,
            sensor: stored.sensor,
            source: stored.source,
        };
        if meta.version != DATASET_VERSION {
            return Err(FormatError::field(
                &meta_path,
                "version",
                format!("is {}, expected {DATASET_VERSION}", meta.version),
            ));
        }
        let s = meta.sensor;
        if !(s.fov_deg > 0.0 && s.fov_deg <= 360.0) {
            return Err(FormatError::field(
                &meta_path,
                "sensor.fov_deg",
                format!("is {}, expected (0, 360]", s.fov_deg),
            ));
        }
        if !(s.min_range >= 0.0 && s.max_range > s.min_range && s.max_range.is_finite()) {
            return Err(FormatError::field(
                &meta_path,
                "sensor.max_range",
                "expected 0 ≤ min_range < max_range < ∞",
            ));
        }
        if !(s.sigma_position > 0.0 && s.sigma_position.is_finite()) {
            return Err(FormatError::field(
                &meta_path,
                "sensor.sigma_position",
                format!("is {}, expected > 0", s.sigma_position),
            ));
        }
        let map = ObjectMap::load(&dir.join(files::MAP))?;
        let odometry = read_tum(&dir.join(files::ODOMETRY))?;
        let gt_path = dir.join(files::GROUND_TRUTH);
        let ground_truth = if gt_path.exists() {
            Some(read_tum(&gt_path)?)
        } else {
            None
        };
        let obs_path = dir.join(files::OBSERVATIONS);
        let obs: ObservationsFile =
            from_json_str(&read_text_limited(&obs_path, TEXT_LIMIT * 4)?, &obs_path)?;
        if obs.version != DATASET_VERSION {
            return Err(FormatError::field(
                &obs_path,
                "version",
                format!("is {}, expected {DATASET_VERSION}", obs.version),
            ));
        }
        let depth_frames = frame_files(dir, &obs_path, camera, &obs.frames)?;
        let ds = Dataset {
            meta,
            map,
            odometry,
            ground_truth,
            frames: obs
                .frames
                .into_iter()
                .map(|f| Frame {
                    stamp: f.stamp,
                    objects: f.objects,
                })
                .collect(),
        };
        ds.check_consistency(dir)?;
        if let Some(c) = &depth_frames {
            check_camera(&meta_path, &c.camera)?;
        }
        Ok((ds, depth_frames))
    }

    /// The dataset's occupancy grid or floor plan (`grid.yaml` + `grid.pgm`), `None` when it
    /// has none (datasets written before grids were).
    pub fn load_grid(dir: &Path) -> Result<Option<OccupancyGrid>, FormatError> {
        let path = dir.join(files::GRID);
        if path.exists() {
            OccupancyGrid::load(&path).map(Some)
        } else {
            Ok(None)
        }
    }

    /// Writes `grid` as the dataset's occupancy grid (`grid.yaml` + `grid.pgm`, atomically).
    pub fn save_grid(dir: &Path, grid: &OccupancyGrid) -> Result<(), FormatError> {
        std::fs::create_dir_all(dir).map_err(|e| FormatError::io(dir, e))?;
        grid.save(&dir.join(files::GRID))
    }

    /// The dataset's planar scans (`scans.json`), one per step, `None` when it has none; the
    /// count must match `steps` and every field be valid.
    pub fn load_scans(dir: &Path, steps: usize) -> Result<Option<Vec<PlanarScan>>, FormatError> {
        let path = dir.join(files::SCANS);
        if !path.exists() {
            return Ok(None);
        }
        let file: ScansFile = from_json_str(&read_text_limited(&path, TEXT_LIMIT * 4)?, &path)?;
        if file.version != DATASET_VERSION {
            return Err(FormatError::field(
                &path,
                "version",
                format!("is {}, expected {DATASET_VERSION}", file.version),
            ));
        }
        if file.scans.len() != steps {
            return Err(FormatError::file(
                &path,
                format!(
                    "has {} scans but observations.json has {steps} frames, expected one scan per frame",
                    file.scans.len()
                ),
            ));
        }
        for (t, scan) in file.scans.iter().enumerate() {
            if let Some((field, what)) = scan.invalid_field() {
                return Err(FormatError::field(
                    &path,
                    format!("scans[{t}].{field}"),
                    what,
                ));
            }
        }
        Ok(Some(file.scans))
    }

    /// Writes the dataset's planar scans (`scans.json`, one per step, atomically).
    pub fn save_scans(dir: &Path, scans: &[PlanarScan]) -> Result<(), FormatError> {
        std::fs::create_dir_all(dir).map_err(|e| FormatError::io(dir, e))?;
        let file = ScansFile {
            version: DATASET_VERSION,
            scans: scans.to_vec(),
        };
        let text = serde_json::to_string(&file).expect("scans serialize");
        write_atomic(&dir.join(files::SCANS), text.as_bytes())
    }

    fn check_consistency(&self, dir: &Path) -> Result<(), FormatError> {
        let obs_path: PathBuf = dir.join(files::OBSERVATIONS);
        if self.odometry.len() != self.frames.len() {
            return Err(FormatError::file(
                &dir.join(files::ODOMETRY),
                format!(
                    "has {} poses but observations.json has {} frames, expected one pose per frame",
                    self.odometry.len(),
                    self.frames.len()
                ),
            ));
        }
        if let Some(gt) = &self.ground_truth
            && gt.len() != self.frames.len()
        {
            return Err(FormatError::file(
                &dir.join(files::GROUND_TRUTH),
                format!(
                    "has {} poses but observations.json has {} frames, expected one pose per frame",
                    gt.len(),
                    self.frames.len()
                ),
            ));
        }
        for (t, f) in self.frames.iter().enumerate() {
            for (n, o) in f.objects.iter().enumerate() {
                if !o.position.iter().all(|v| v.is_finite()) {
                    return Err(FormatError::field(
                        &obs_path,
                        format!("frames[{t}].objects[{n}].position"),
                        "is not finite",
                    ));
                }
                if let Some(d) = &o.descriptor
                    && d.iter().any(|v| !v.is_finite())
                {
                    return Err(FormatError::field(
                        &obs_path,
                        format!("frames[{t}].objects[{n}].descriptor"),
                        "has a non-finite value",
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::object_map::{Bounds, MAP_VERSION, MapObject};
    use crate::se2::Se2;

    pub(super) fn sample() -> Dataset {
        let map = ObjectMap {
            version: MAP_VERSION,
            bounds: Bounds {
                min: [0.0, 0.0],
                max: [5.0, 5.0],
            },
            free_space: None,
            objects: vec![MapObject {
                id: 3,
                class: "sofa".into(),
                x: 1.0,
                y: 2.0,
                theta: 0.0,
                radius: None,
            }],
        };
        let odometry: Vec<_> = (0..3)
            .map(|i| StampedPose {
                stamp: f64::from(i),
                pose: Se2::new(f64::from(i), 0.0, 0.0),
            })
            .collect();
        let frames = (0..3)
            .map(|i| Frame {
                stamp: f64::from(i),
                objects: vec![ObjectObservation {
                    position: [1.0, 0.5],
                    class: None,
                    descriptor: None,
                    partial_view: None,
                    covariance: None,
                    ground_points: Vec::new(),
                    truth: Some(ObservationTruth {
                        object_id: Some(3),
                        view_angle: None,
                    }),
                }],
            })
            .collect();
        Dataset {
            meta: DatasetMeta {
                version: 1,
                name: "t".into(),
                sensor: ObjectSensorSpec::default(),
                source: String::new(),
            },
            map,
            ground_truth: Some(odometry.clone()),
            odometry,
            frames,
        }
    }

    #[test]
    fn save_then_load_is_identity_up_to_text_precision() {
        let dir = tempfile::tempdir().unwrap();
        let ds = sample();
        ds.save(dir.path()).unwrap();
        let back = Dataset::load(dir.path()).unwrap();
        assert_eq!(back.frames, ds.frames);
        assert_eq!(back.map, ds.map);
        assert_eq!(back.odometry.len(), 3);
    }

    #[test]
    fn grid_and_scans_round_trip_and_old_datasets_have_neither() {
        use crate::occupancy_grid::Cell;
        let dir = tempfile::tempdir().unwrap();
        let ds = sample();
        ds.save(dir.path()).unwrap();
        assert_eq!(Dataset::load_grid(dir.path()).unwrap(), None);
        assert_eq!(Dataset::load_scans(dir.path(), ds.len()).unwrap(), None);
        let grid = OccupancyGrid {
            width: 3,
            height: 2,
            resolution: 0.5,
            origin: [-0.5, -0.5, 0.0],
            cells: vec![
                Cell::Free,
                Cell::Occupied,
                Cell::Unknown,
                Cell::Free,
                Cell::Free,
                Cell::Occupied,
            ],
        };
        Dataset::save_grid(dir.path(), &grid).unwrap();
        assert_eq!(Dataset::load_grid(dir.path()).unwrap(), Some(grid));
        let scans: Vec<PlanarScan> = (0..ds.len())
            .map(|t| PlanarScan::full_circle(&[Some(1.0 + t as f64 / 3.0), None], 4.0))
            .collect();
        Dataset::save_scans(dir.path(), &scans).unwrap();
        let back = Dataset::load_scans(dir.path(), ds.len()).unwrap().unwrap();
        assert_eq!(back[2].ranges[0].to_bits(), scans[2].ranges[0].to_bits());
        assert!(back[0].ranges[1].is_infinite());
        // One scan per frame, or a one-line error naming the file.
        let e = Dataset::load_scans(dir.path(), ds.len() + 1)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("scans.json") && e.contains("one scan per frame"),
            "{e}"
        );
        let mut bad = scans.clone();
        bad[1].range_max = -1.0;
        Dataset::save_scans(dir.path(), &bad).unwrap();
        let e = Dataset::load_scans(dir.path(), ds.len())
            .unwrap_err()
            .to_string();
        assert!(e.contains("scans[1]"), "{e}");
    }

    #[test]
    fn inconsistent_lengths_are_reported() {
        let dir = tempfile::tempdir().unwrap();
        let mut ds = sample();
        ds.odometry.pop();
        ds.save(dir.path()).unwrap();
        let e = Dataset::load(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("odometry.tum") && e.contains("has 2 poses"),
            "{e}"
        );
    }

    #[test]
    fn missing_directory_is_a_clear_error() {
        let e = Dataset::load(Path::new("/nonexistent/ds"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a dataset directory"), "{e}");
    }
}
