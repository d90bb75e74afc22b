//! The world file (TOML, `version` 1): a map, a robot path as waypoints, and sensor and noise
//! settings. The embedded default world is `worlds/default.toml`.
//!
//! ```toml
//! version = 1
//! name = "my-lab"
//! map_file = "map.json"            # or an inline [map] table in the map.json schema
//! [path]
//! waypoints = [[1.0, 1.0], [6.0, 1.0], [6.0, 4.0]]
//! step_length = 0.3                # metres per step
//! max_turn_deg = 25.0              # heading change per step
//! jitter = 0.1                     # optional: each seed moves every waypoint ≤ 0.1 m
//! reversible = true                # optional: odd seeds drive the tour backwards
//! [odometry]                       # α1..α4 of the odometry motion model (variances)
//! alpha1 = 0.02
//! [sensor]                         # object sensor: Kinect-like defaults
//! fov_deg = 57.0
//! min_range = 0.5
//! max_range = 4.5
//! sigma_position = 0.15
//! detection_probability = 1.0
//! clutter_per_frame = 0.0
//! ```

use crate::scene3d::SceneSpec;
use objloc_core::FormatError;
use objloc_core::dataset::ObjectSensorSpec;
use objloc_core::error::{Location, TEXT_LIMIT, read_text_limited};
use objloc_core::object_map::ObjectMap;
use objloc_core::odometry::OdometryNoise;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The world file version this build reads.
pub const WORLD_VERSION: u32 = 1;

/// The embedded default world.
pub const DEFAULT_WORLD: &str = include_str!("../worlds/default.toml");

/// How the robot moves: waypoints followed at a fixed step length and a bounded turn rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// Waypoints `[x, y]` (metres), visited in order; the robot starts at the first.
    pub waypoints: Vec<[f64; 2]>,
    /// Distance travelled per step (metres).
    #[serde(default = "default_step")]
    pub step_length: f64,
    /// Largest heading change per step (degrees).
    #[serde(default = "default_turn")]
    pub max_turn_deg: f64,
    /// If set, the robot keeps facing this point `[x, y]` while it moves (a hand-held camera
    /// pointed at the objects, as in GLSOR-3D's experiments); otherwise it faces where it goes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub look_at: Option<[f64; 2]>,
    /// How far (metres) the simulation seed moves each waypoint: every waypoint is shifted by
    /// a seeded draw, uniform in a disc of this radius, so that each seed drives a different
    /// path through the same world ([`PathSpec::for_seed`]). 0 (the default): the seed changes
    /// only the noise.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub jitter: f64,
    /// Whether odd seeds drive the tour backwards (last waypoint first). A tour that is
    /// collision-free one way is so the other way, so a generated world sets it.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub reversible: bool,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl PathSpec {
    /// The path seed `seed` drives: reversed for odd seeds when [`PathSpec::reversible`], each
    /// waypoint moved by up to [`PathSpec::jitter`] metres (stream `[SIM_PATH, k]` of `seed`).
    /// Without either setting it is the path itself, for every seed.
    #[must_use]
    pub fn for_seed(&self, seed: u64) -> PathSpec {
        use rand::RngExt;
        let mut p = self.clone();
        if p.reversible && seed % 2 == 1 {
            p.waypoints.reverse();
        }
        if p.jitter > 0.0 {
            for (k, w) in p.waypoints.iter_mut().enumerate() {
                let mut rng =
                    objloc_core::rng::stream(seed, &[objloc_core::rng::label::SIM_PATH, k as u64]);
                let r = p.jitter * rng.random::<f64>().sqrt();
                let a = std::f64::consts::TAU * rng.random::<f64>();
                w[0] += r * a.cos();
                w[1] += r * a.sin();
            }
        }
        p
    }
}

fn default_step() -> f64 {
    0.3
}
fn default_turn() -> f64 {
    25.0
}

/// The object sensor of the simulator: what a dataset records, plus how often it errs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSettings {
    /// Field of view (degrees).
    pub fov_deg: f64,
    /// Closest reported range (metres).
    pub min_range: f64,
    /// Farthest reported range (metres).
    pub max_range: f64,
    /// Position noise σ per axis (metres).
    pub sigma_position: f64,
    /// Probability that a visible object is reported.
    pub detection_probability: f64,
    /// Mean number of false detections per frame (Poisson), uniform in the field of view.
    pub clutter_per_frame: f64,
}

impl Default for SensorSettings {
    fn default() -> Self {
        let s = ObjectSensorSpec::default();
        SensorSettings {
            fov_deg: s.fov_deg,
            min_range: s.min_range,
            max_range: s.max_range,
            sigma_position: s.sigma_position,
            detection_probability: 1.0,
            clutter_per_frame: 0.0,
        }
    }
}

impl SensorSettings {
    /// The part a dataset records.
    #[must_use]
    pub fn spec(&self) -> ObjectSensorSpec {
        ObjectSensorSpec {
            fov_deg: self.fov_deg,
            min_range: self.min_range,
            max_range: self.max_range,
            sigma_position: self.sigma_position,
        }
    }
}

/// A parsed world file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct World {
    /// Format version, [`WORLD_VERSION`].
    pub version: u32,
    /// Name, recorded in datasets.
    pub name: String,
    /// An inline map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<ObjectMap>,
    /// A map file, relative to the world file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map_file: Option<String>,
    /// The robot's path.
    pub path: PathSpec,
    /// Odometry noise α1..α4.
    #[serde(default)]
    pub odometry: OdometryNoise,
    /// The object sensor.
    #[serde(default)]
    pub sensor: SensorSettings,
    /// The 3D scene: meshes, walls, people (see [`crate::scene3d`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<SceneSpec>,
    /// The directory relative paths in the file are resolved against.
    #[serde(skip)]
    pub base_dir: PathBuf,
}

impl World {
    /// The embedded default world.
    #[must_use]
    pub fn default_world() -> World {
        World::from_toml(DEFAULT_WORLD, Path::new("<default world>"))
            .expect("the embedded default world is valid")
    }

    /// Reads a world file; a `map_file` is resolved relative to it and loaded.
    pub fn load(path: &Path) -> Result<World, FormatError> {
        let mut w = World::from_toml(&read_text_limited(path, TEXT_LIMIT)?, path)?;
        w.base_dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        if let Some(file) = w.map_file.clone() {
            w.map = Some(ObjectMap::load(&w.base_dir.join(file))?);
        }
        Ok(w)
    }

    /// Parses and validates world TOML; a `map_file` is not loaded (see [`World::load`]).
    pub fn from_toml(text: &str, path: &Path) -> Result<World, FormatError> {
        let w: World = toml::from_str(text).map_err(|e| toml_error(text, path, &e))?;
        w.validate(path)?;
        Ok(w)
    }

    /// The map (inline or loaded from `map_file`).
    #[must_use]
    pub fn object_map(&self) -> Option<&ObjectMap> {
        self.map.as_ref()
    }

    fn validate(&self, path: &Path) -> Result<(), FormatError> {
        if self.version != WORLD_VERSION {
            return Err(FormatError::field(
                path,
                "version",
                format!("is {}, expected {WORLD_VERSION}", self.version),
            ));
        }
        match (&self.map, &self.map_file) {
            (Some(m), None) => m.validate(path)?,
            (None, Some(_)) => {}
            _ => {
                return Err(FormatError::field(
                    path,
                    "map",
                    "expected exactly one of an inline [map] table or map_file",
                ));
            }
        }
        let p = &self.path;
        if p.waypoints.len() < 2 {
            return Err(FormatError::field(
                path,
                "path.waypoints",
                format!("has {} points, expected at least 2", p.waypoints.len()),
            ));
        }
        if p.waypoints.iter().flatten().any(|v| !v.is_finite()) {
            return Err(FormatError::field(
                path,
                "path.waypoints",
                "has a non-finite coordinate",
            ));
        }
        if !(p.step_length > 0.0 && p.step_length.is_finite()) {
            return Err(FormatError::field(
                path,
                "path.step_length",
                format!("is {}, expected > 0", p.step_length),
            ));
        }
        if !(p.jitter >= 0.0 && p.jitter <= 5.0) {
            return Err(FormatError::field(
                path,
                "path.jitter",
                format!("is {}, expected [0, 5] metres", p.jitter),
            ));
        }
        if !(p.max_turn_deg > 0.0 && p.max_turn_deg <= 180.0) {
            return Err(FormatError::field(
                path,
                "path.max_turn_deg",
                format!("is {}, expected (0, 180]", p.max_turn_deg),
            ));
        }
        if !self.odometry.is_valid() {
            return Err(FormatError::field(
                path,
                "odometry",
                "expected finite, non-negative alpha1..alpha4",
            ));
        }
        let s = &self.sensor;
        let checks = [
            (
                "sensor.fov_deg",
                s.fov_deg > 0.0 && s.fov_deg <= 360.0,
                "(0, 360]",
            ),
            (
                "sensor.min_range",
                s.min_range >= 0.0 && s.min_range < s.max_range,
                "0 ≤ min_range < max_range",
            ),
            (
                "sensor.max_range",
                s.max_range.is_finite(),
                "a finite range",
            ),
            (
                "sensor.sigma_position",
                s.sigma_position > 0.0 && s.sigma_position.is_finite(),
                "> 0",
            ),
            (
                "sensor.detection_probability",
                (0.0..=1.0).contains(&s.detection_probability),
                "[0, 1]",
            ),
            (
                "sensor.clutter_per_frame",
                (0.0..=100.0).contains(&s.clutter_per_frame),
                "[0, 100]",
            ),
        ];
        for (field, ok, want) in checks {
            if !ok {
                return Err(FormatError::field(
                    path,
                    field,
                    format!("is out of range, expected {want}"),
                ));
            }
        }
        if let Some(sc) = &self.scene {
            if !(sc.wall_height > 0.0 && sc.wall_height.is_finite()) {
                return Err(FormatError::field(
                    path,
                    "scene.wall_height",
                    "expected a positive height",
                ));
            }
            for (i, p) in sc.people.iter().enumerate() {
                if p.waypoints.is_empty() || !(p.radius > 0.0 && p.height > 0.0 && p.speed >= 0.0) {
                    return Err(FormatError::field(
                        path,
                        format!("scene.people[{i}]"),
                        "expected waypoints, radius > 0, height > 0, speed ≥ 0",
                    ));
                }
            }
            for (i, w) in sc.walls.iter().enumerate() {
                if w.polyline.len() < 2 || !(w.height > 0.0) {
                    return Err(FormatError::field(
                        path,
                        format!("scene.walls[{i}]"),
                        "expected at least 2 corners and a positive height",
                    ));
                }
            }
        }
        Ok(())
    }
}

/// A TOML error as `file:line:column: message`.
pub fn toml_error(text: &str, path: &Path, e: &toml::de::Error) -> FormatError {
    let location = match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            Location::Line(line, Some(col))
        }
        None => Location::File,
    };
    FormatError::Invalid {
        path: path.to_path_buf(),
        location,
        problem: e.message().trim().to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        World::from_toml(text, Path::new("w.toml"))
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn the_default_world_parses() {
        let w = World::default_world();
        assert_eq!(w.object_map().unwrap().objects.len(), 9);
        assert!(w.path.waypoints.len() >= 2);
    }

    #[test]
    fn errors_name_the_field_or_line() {
        assert!(
            err(&DEFAULT_WORLD.replace("version = 1\nname", "version = 2\nname"))
                .contains("field `version`")
        );
        assert!(
            err(&DEFAULT_WORLD.replace("step_length = 0.3", "step_length = -1"))
                .contains("path.step_length")
        );
        assert!(
            err(&DEFAULT_WORLD.replace("fov_deg = 57.0", "fov_deg = 400.0"))
                .contains("sensor.fov_deg")
        );
        let e = err(&DEFAULT_WORLD.replace("step_length = 0.3", "step_length = \"far\""));
        assert!(
            e.starts_with("w.toml:") && e.contains("invalid type"),
            "{e}"
        );
        let e = err(&DEFAULT_WORLD.replace("max_turn_deg = 25.0", "max_turn = 25.0"));
        assert!(e.contains("unknown field `max_turn`"), "{e}");
        assert!(
            err("version = 1\nname = \"x\"\n[path]\nwaypoints = [[0,0],[1,1]]\n")
                .contains("field `map`")
        );
    }
}
