//! The object map `m = (S, O)` of GLSOR-3D (Sec. III-A, III-C): the state space the robot may
//! occupy and the map objects `o_k = (c_k, [x_k, y_k], θ_k)`.
//!
//! File format (JSON, `version` 1):
//!
//! ```json
//! {
//!   "version": 1,
//!   "bounds": { "min": [0, 0], "max": [8, 6] },
//!   "free_space": [ [[0,0], [8,0], [8,6], [0,6]] ],
//!   "objects": [ { "id": 1, "class": "chair_a", "x": 2.0, "y": 1.5, "theta": 0.3, "radius": 0.3 } ]
//! }
//! ```
//!
//! `free_space` is optional: a list of polygons whose union is `S`; without it `S` is `bounds`.
//! Each object's optional `radius` (metres) is a footprint that no robot pose can be inside.

use crate::error::{FormatError, TEXT_LIMIT, read_text_limited};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The map file version this build reads and writes.
pub const MAP_VERSION: u32 = 1;

/// An axis-aligned rectangle in the map frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    /// Lower-left corner `[x, y]` (metres).
    pub min: [f64; 2],
    /// Upper-right corner `[x, y]` (metres).
    pub max: [f64; 2],
}

impl Bounds {
    /// True when `(x, y)` lies inside (boundary included).
    #[must_use]
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.min[0] && x <= self.max[0] && y >= self.min[1] && y <= self.max[1]
    }

    /// Area in m².
    #[must_use]
    pub fn area(&self) -> f64 {
        (self.max[0] - self.min[0]) * (self.max[1] - self.min[1])
    }
}

/// One map object `o_k`: class, position and orientation in the map frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapObject {
    /// Identifier, unique within the map.
    pub id: u32,
    /// Class name, matching an object model's class (e.g. `chair_a`).
    pub class: String,
    /// Position x (metres).
    pub x: f64,
    /// Position y (metres).
    pub y: f64,
    /// Orientation `θ_k` (radians): the object's frame, in which view angles are measured.
    #[serde(default)]
    pub theta: f64,
    /// Footprint radius (metres) the robot cannot be inside; `None` means a point object.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
}

/// The map `m = (S, O)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectMap {
    /// File format version, [`MAP_VERSION`].
    pub version: u32,
    /// The rectangle that holds `S`.
    pub bounds: Bounds,
    /// Optional polygons (counter-clockwise or not) whose union is `S`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_space: Option<Vec<Vec<[f64; 2]>>>,
    /// The objects `O`.
    pub objects: Vec<MapObject>,
}

impl ObjectMap {
    /// A map with no objects whose bounds are the extent of `grid` (its four corners through the
    /// grid's origin pose, `p = o + R(θ₀)·(i·r, j·r)`): what scan-only localization in a laser map
    /// starts from.
    #[must_use]
    pub fn over_grid(grid: &crate::occupancy_grid::OccupancyGrid) -> Self {
        let (w, h) = (
            grid.width as f64 * grid.resolution,
            grid.height as f64 * grid.resolution,
        );
        let (s, c) = grid.origin[2].sin_cos();
        let corners = [[0.0, 0.0], [w, 0.0], [0.0, h], [w, h]].map(|[i, j]| {
            [
                grid.origin[0] + c * i - s * j,
                grid.origin[1] + s * i + c * j,
            ]
        });
        let fold = |k: usize, f: fn(f64, f64) -> f64, start: f64| {
            corners.iter().map(|p| p[k]).fold(start, f)
        };
        ObjectMap {
            version: MAP_VERSION,
            bounds: Bounds {
                min: [
                    fold(0, f64::min, f64::INFINITY),
                    fold(1, f64::min, f64::INFINITY),
                ],
                max: [
                    fold(0, f64::max, f64::NEG_INFINITY),
                    fold(1, f64::max, f64::NEG_INFINITY),
                ],
            },
            free_space: None,
            objects: Vec::new(),
        }
    }

    /// Reads and validates a map file.
    pub fn load(path: &Path) -> Result<Self, FormatError> {
        let text = read_text_limited(path, TEXT_LIMIT)?;
        Self::from_json(&text, path)
    }

    /// Parses and validates map JSON; `path` is only used in error messages.
    pub fn from_json(text: &str, path: &Path) -> Result<Self, FormatError> {
        let map: ObjectMap = crate::error::from_json_str(text, path)?;
        map.validate(path)?;
        Ok(map)
    }

    /// Writes the map as pretty JSON, atomically.
    pub fn save(&self, path: &Path) -> Result<(), FormatError> {
        let text = serde_json::to_string_pretty(self).expect("maps always serialize");
        crate::error::write_atomic(path, text.as_bytes())
    }

    /// Checks everything serde cannot: version, finiteness, ranges, unique ids.
    pub fn validate(&self, path: &Path) -> Result<(), FormatError> {
        if self.version != MAP_VERSION {
            return Err(FormatError::field(
                path,
                "version",
                format!("is {}, expected {MAP_VERSION}", self.version),
            ));
        }
        let b = &self.bounds;
        if !(b.min.iter().chain(&b.max).all(|v| v.is_finite())) {
            return Err(FormatError::field(
                path,
                "bounds",
                "has a non-finite coordinate",
            ));
        }
        if b.min[0] >= b.max[0] || b.min[1] >= b.max[1] {
            return Err(FormatError::field(
                path,
                "bounds",
                "min must be below max on both axes",
            ));
        }
        if let Some(polys) = &self.free_space {
            for (i, poly) in polys.iter().enumerate() {
                if poly.len() < 3 {
                    return Err(FormatError::field(
                        path,
                        format!("free_space[{i}]"),
                        format!("has {} vertices, expected at least 3", poly.len()),
                    ));
                }
                if poly.iter().flatten().any(|v| !v.is_finite()) {
                    return Err(FormatError::field(
                        path,
                        format!("free_space[{i}]"),
                        "has a non-finite vertex",
                    ));
                }
            }
        }
        let mut ids = std::collections::BTreeSet::new();
        for (i, o) in self.objects.iter().enumerate() {
            let f = |name: &str| format!("objects[{i}].{name}");
            if !ids.insert(o.id) {
                return Err(FormatError::field(
                    path,
                    f("id"),
                    format!("{} is used twice, expected unique ids", o.id),
                ));
            }
            if o.class.trim().is_empty() {
                return Err(FormatError::field(
                    path,
                    f("class"),
                    "is empty, expected a class name",
                ));
            }
            for (name, v) in [("x", o.x), ("y", o.y), ("theta", o.theta)] {
                if !v.is_finite() {
                    return Err(FormatError::field(path, f(name), "is not a finite number"));
                }
            }
            if let Some(r) = o.radius
                && !(r.is_finite() && r >= 0.0)
            {
                return Err(FormatError::field(
                    path,
                    f("radius"),
                    format!("is {r}, expected a finite radius ≥ 0"),
                ));
            }
        }
        Ok(())
    }

    /// True when a robot at `(x, y)` is in the state space `S`: inside the bounds, inside some
    /// free-space polygon (if any are given) and outside every object's footprint.
    #[must_use]
    pub fn is_free(&self, x: f64, y: f64) -> bool {
        if !self.bounds.contains(x, y) {
            return false;
        }
        if let Some(polys) = &self.free_space
            && !polys.iter().any(|p| point_in_polygon(p, x, y))
        {
            return false;
        }
        self.objects
            .iter()
            .all(|o| o.radius.is_none_or(|r| (o.x - x).hypot(o.y - y) > r))
    }

    /// The distinct classes of the map objects, sorted.
    #[must_use]
    pub fn classes(&self) -> Vec<String> {
        let set: std::collections::BTreeSet<_> =
            self.objects.iter().map(|o| o.class.clone()).collect();
        set.into_iter().collect()
    }
}

/// Even-odd point-in-polygon test.
#[must_use]
pub fn point_in_polygon(poly: &[[f64; 2]], x: f64, y: f64) -> bool {
    let mut inside = false;
    let n = poly.len();
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (xi, yi) = (poly[i][0], poly[i][1]);
        let (xj, yj) = (poly[j][0], poly[j][1]);
        if (yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi {
            inside = !inside;
        }
        j = i;
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_map_over_a_grid_spans_its_turned_corners() {
        use crate::occupancy_grid::{Cell, OccupancyGrid};
        let grid = |yaw: f64| OccupancyGrid {
            width: 40,
            height: 20,
            resolution: 0.05,
            origin: [1.0, -2.0, yaw],
            cells: vec![Cell::Free; 800],
        };
        let m = ObjectMap::over_grid(&grid(0.0));
        assert_eq!(m.bounds.min, [1.0, -2.0]);
        assert_eq!(m.bounds.max, [3.0, -1.0]);
        assert!(m.objects.is_empty() && m.version == MAP_VERSION);
        // A quarter turn: the 2 m side now runs along y, the 1 m side towards −x.
        let m = ObjectMap::over_grid(&grid(std::f64::consts::FRAC_PI_2));
        let close =
            |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12;
        assert!(close(m.bounds.min, [0.0, -2.0]), "{:?}", m.bounds);
        assert!(close(m.bounds.max, [1.0, 0.0]), "{:?}", m.bounds);
    }

    const GOOD: &str = r#"{ "version": 1, "bounds": {"min": [0,0], "max": [4,3]},
        "objects": [ {"id": 1, "class": "sofa", "x": 1, "y": 1, "theta": 0.5, "radius": 0.4},
                     {"id": 2, "class": "chair_a", "x": 3, "y": 2} ] }"#;

    fn err(text: &str) -> String {
        ObjectMap::from_json(text, Path::new("m.json"))
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn reads_a_good_map_and_round_trips() {
        let m = ObjectMap::from_json(GOOD, Path::new("m.json")).unwrap();
        assert_eq!(m.objects.len(), 2);
        assert_eq!(m.objects[1].theta, 0.0);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.json");
        m.save(&p).unwrap();
        assert_eq!(ObjectMap::load(&p).unwrap(), m);
        assert_eq!(m.classes(), vec!["chair_a".to_string(), "sofa".to_string()]);
    }

    #[test]
    fn errors_name_the_field() {
        assert!(
            err(&GOOD.replace("\"version\": 1", "\"version\": 7"))
                .contains("field `version`: is 7, expected 1")
        );
        assert!(err(&GOOD.replace("\"id\": 2", "\"id\": 1")).contains("objects[1].id"));
        assert!(err(&GOOD.replace("[4,3]", "[-1,3]")).contains("field `bounds`"));
        assert!(
            err(&GOOD.replace("\"radius\": 0.4", "\"radius\": -1")).contains("objects[0].radius")
        );
        assert!(
            err(&GOOD.replace("\"class\": \"sofa\"", "\"class\": \"\""))
                .contains("objects[0].class")
        );
        let missing = err(&GOOD.replace("\"class\": \"sofa\",", ""));
        assert!(
            missing.contains("missing field `class`") && missing.starts_with("m.json:"),
            "{missing}"
        );
        let e = err("[1, 2]");
        assert!(
            e.starts_with("m.json:1:") && e.contains("invalid type"),
            "{e}"
        );
        assert!(
            err(&GOOD.replace("\"theta\": 0.5", "\"theta\": \"north\"")).contains("expected f64")
        );
    }

    #[test]
    fn free_space_excludes_footprints_and_outside() {
        let mut m = ObjectMap::from_json(GOOD, Path::new("m.json")).unwrap();
        assert!(!m.is_free(1.1, 1.1));
        assert!(m.is_free(2.0, 2.0));
        assert!(!m.is_free(5.0, 1.0));
        m.free_space = Some(vec![vec![[0.0, 0.0], [2.0, 0.0], [2.0, 3.0], [0.0, 3.0]]]);
        assert!(!m.is_free(3.0, 1.0));
        assert!(m.is_free(1.8, 2.5));
    }
}
