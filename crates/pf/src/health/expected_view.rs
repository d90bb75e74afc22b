//! Negative evidence for the failure flag: the map objects that the estimate says the object
//! sensor should be seeing. The likelihood averages only judge the observations that arrive, so
//! a filter carried (or drifted) to a wrong pose that sees nothing stays unsurprised; but if
//! the wrong pose has map objects in front of it and frame after frame reports none, the
//! estimate is contradicted by what is *not* seen.
//!
//! An object is expected when its centre, seen from the estimate, lies inside the sensor's
//! range and field of view shrunk by margins (a localized estimate is off by up to τ and a few
//! degrees), and the line of sight to it crosses only the map's free space `S` — inside the
//! bounds and free-space polygons, clear of every other object's footprint.

use crate::free_space::FreeSpace;
use crate::landmark_index::LandmarkIndex;
use objloc_core::Se2;
use objloc_core::angle::angle_diff;
use objloc_core::dataset::ObjectSensorSpec;
use serde::{Deserialize, Serialize};

/// Settings of the negative evidence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ViewEvidenceConfig {
    /// The object sensor's field of view and range: the simulator's (57°, 0.5–4.5 m) unless
    /// set, e.g. from a dataset's `sensor`. Its `sigma_position` is not used.
    pub sensor: ObjectSensorSpec,
    /// An object is expected only this far inside the range limits (metres; τ of GLSOR-3D).
    pub range_margin: f64,
    /// An object is expected only this far inside the edges of the field of view (degrees).
    pub angle_margin_deg: f64,
    /// The line of sight is not tested over this last stretch before the object's footprint
    /// (metres): an object may stand against a wall, just outside the free-space polygon.
    pub sight_tolerance: f64,
    /// Flag after this many consecutive frames with objects expected and none observed; 0
    /// turns the negative evidence off. 2 forgives one missed detection: in the kidnap
    /// experiment with detection probability 0.8, 1 flagged 8.5 % of the localized steps
    /// and 2 flagged 1.4 % (0.8 % without negative evidence).
    pub max_blind_steps: usize,
}

impl Default for ViewEvidenceConfig {
    fn default() -> Self {
        ViewEvidenceConfig {
            sensor: ObjectSensorSpec::default(),
            range_margin: 0.3,
            angle_margin_deg: 5.0,
            sight_tolerance: 0.3,
            max_blind_steps: 2,
        }
    }
}

/// Line-of-sight samples per object at most, so a huge configured range stays cheap.
const MAX_SIGHT_SAMPLES: usize = 64;

/// The number of map objects in `free`'s map that a robot at `pose` should see (module docs).
#[must_use]
pub fn count_expected_in_view(pose: &Se2, free: &FreeSpace, cfg: &ViewEvidenceConfig) -> usize {
    let objects = free.map().objects.iter();
    count_among(
        pose,
        free,
        cfg,
        objects.map(|o| [o.x, o.y, o.radius.unwrap_or(0.0)]),
    )
}

/// [`count_expected_in_view`] looking only at the objects of `index` (built from `free`'s map)
/// within sensor range, from its grid: the cost grows with the objects near the estimate, not
/// with the size of the map. The same count.
#[must_use]
pub fn count_expected_in_view_near(
    pose: &Se2,
    free: &FreeSpace,
    index: &LandmarkIndex,
    cfg: &ViewEvidenceConfig,
) -> usize {
    let r = cfg.sensor.max_range.max(0.0);
    let corners = [
        index.cell_of(pose.x - r, pose.y - r),
        index.cell_of(pose.x + r, pose.y + r),
    ];
    let [Some(lo), Some(hi)] = corners else {
        return count_expected_in_view(pose, free, cfg);
    };
    // One cell more each way: the grid files an object by division, `cell_of` by multiplication.
    let mut near = Vec::new();
    index.for_each_in_cells([lo.0 - 1, hi.0 + 1], [lo.1 - 1, hi.1 + 1], |k, _| {
        let o = &index.landmarks[k];
        near.push([o.x, o.y, o.radius]);
    });
    count_among(pose, free, cfg, near.into_iter())
}

/// How many of `objects` (`[x, y, footprint radius]`) a robot at `pose` should see.
fn count_among(
    pose: &Se2,
    free: &FreeSpace,
    cfg: &ViewEvidenceConfig,
    objects: impl Iterator<Item = [f64; 3]>,
) -> usize {
    if !pose.is_finite() {
        return 0;
    }
    let s = &cfg.sensor;
    let (near, far) = (
        s.min_range + cfg.range_margin,
        s.max_range - cfg.range_margin,
    );
    let half_fov = (s.fov_deg / 2.0 - cfg.angle_margin_deg).to_radians();
    let inv = pose.inverse();
    objects
        .filter(|o| {
            let [x, y] = inv.transform_point([o[0], o[1]]);
            let r = x.hypot(y);
            r >= near && r <= far && angle_diff(y.atan2(x), 0.0).abs() <= half_fov
        })
        .filter(|o| {
            let unseen = o[2] + cfg.sight_tolerance;
            in_sight(free, [pose.x, pose.y], [o[0], o[1]], unseen)
        })
        .count()
}

/// True when the segment from `from` towards `to`, up to `unseen` metres before `to`, stays in
/// the free space (sampled at most [`MAX_SIGHT_SAMPLES`] times, about every 0.1 m).
fn in_sight(free: &FreeSpace, from: [f64; 2], to: [f64; 2], unseen: f64) -> bool {
    let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
    let d = dx.hypot(dy);
    let reach = d - unseen;
    if reach <= 0.0 {
        return true;
    }
    let n = ((reach / 0.1).ceil() as usize).clamp(1, MAX_SIGHT_SAMPLES);
    (1..=n).all(|i| {
        let f = reach * i as f64 / (n as f64 * d);
        free.contains(from[0] + f * dx, from[1] + f * dy)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::object_map::{Bounds, MapObject, ObjectMap};

    fn object(id: u32, x: f64, y: f64, radius: Option<f64>) -> MapObject {
        MapObject {
            id,
            class: "chair".into(),
            x,
            y,
            theta: 0.0,
            radius,
        }
    }

    fn free(objects: Vec<MapObject>, free_space: Option<Vec<Vec<[f64; 2]>>>) -> FreeSpace {
        FreeSpace::new(&ObjectMap {
            version: 1,
            bounds: Bounds {
                min: [-10.0, -10.0],
                max: [10.0, 10.0],
            },
            free_space,
            objects,
        })
    }

    fn count(objects: Vec<MapObject>) -> usize {
        let f = free(objects, None);
        count_expected_in_view(&Se2::IDENTITY, &f, &ViewEvidenceConfig::default())
    }

    /// The grid's count is the full scan's, on a large map at poses inside, at its edge and
    /// outside it, and with a range too large for the grid.
    #[test]
    fn the_indexed_count_is_the_full_count() {
        use objloc_core::rng::stream;
        use rand::RngExt;
        let mut rng = stream(4, &[]);
        let objects = (0..3000)
            .map(|i| {
                let (x, y) = (rng.random::<f64>() * 150.0, rng.random::<f64>() * 150.0);
                let r = (i % 3 == 0).then_some(0.3);
                object(i, x, y, r)
            })
            .collect();
        let f = FreeSpace::new(&ObjectMap {
            version: 1,
            bounds: Bounds {
                min: [0.0, 0.0],
                max: [150.0, 150.0],
            },
            free_space: None,
            objects,
        });
        let index = LandmarkIndex::new(f.map(), 0.9);
        let mut seen = 0;
        for (i, max_range) in [4.5, 9.0, 1e12].into_iter().enumerate() {
            let mut cfg = ViewEvidenceConfig::default();
            cfg.sensor.max_range = max_range;
            cfg.sensor.fov_deg = 90.0;
            for _ in 0..[200, 200, 5][i] {
                let (x, y) = (
                    rng.random::<f64>() * 170.0 - 10.0,
                    rng.random::<f64>() * 170.0 - 10.0,
                );
                let pose = Se2::new(x, y, rng.random::<f64>() * 7.0);
                let want = count_expected_in_view(&pose, &f, &cfg);
                assert_eq!(count_expected_in_view_near(&pose, &f, &index, &cfg), want);
                seen += want;
            }
        }
        assert!(seen > 200, "{seen}");
        let nan = Se2::new(f64::NAN, 50.0, 0.0);
        let cfg = ViewEvidenceConfig::default();
        assert_eq!(count_expected_in_view_near(&nan, &f, &index, &cfg), 0);
    }

    #[test]
    fn only_objects_well_inside_the_range_and_field_of_view_are_expected() {
        assert_eq!(count(vec![object(1, 2.0, 0.0, None)]), 1);
        // Behind, too close, too far, and at the edge of the 57° field of view.
        assert_eq!(count(vec![object(1, -2.0, 0.0, None)]), 0);
        assert_eq!(count(vec![object(1, 0.6, 0.0, None)]), 0);
        assert_eq!(count(vec![object(1, 4.4, 0.0, None)]), 0);
        let edge = 27.0f64.to_radians();
        assert_eq!(
            count(vec![object(1, 2.0 * edge.cos(), 2.0 * edge.sin(), None)]),
            0
        );
        let inside = 20.0f64.to_radians();
        assert_eq!(
            count(vec![object(
                1,
                2.0 * inside.cos(),
                2.0 * inside.sin(),
                None
            )]),
            1
        );
        // A pose that is not finite expects nothing.
        let f = free(vec![object(1, 2.0, 0.0, None)], None);
        let nan = Se2::new(f64::NAN, 0.0, 0.0);
        assert_eq!(
            count_expected_in_view(&nan, &f, &ViewEvidenceConfig::default()),
            0
        );
    }

    #[test]
    fn an_object_behind_another_footprint_or_a_wall_is_not_expected() {
        // The far object is hidden by the near one's 0.4 m footprint; the near one is seen.
        let hidden = vec![object(1, 1.5, 0.0, Some(0.4)), object(2, 3.5, 0.0, None)];
        assert_eq!(count(hidden), 1);
        // A free-space polygon ending at x = 2 m: the object at 3.5 m is behind its wall, the
        // one at 2.1 m stands against it (within the sight tolerance).
        let room = vec![vec![[-5.0, -5.0], [2.0, -5.0], [2.0, 5.0], [-5.0, 5.0]]];
        let f = free(
            vec![object(1, 3.5, 0.0, None), object(2, 2.1, 0.5, None)],
            Some(room),
        );
        let n = count_expected_in_view(&Se2::IDENTITY, &f, &ViewEvidenceConfig::default());
        assert_eq!(n, 1);
    }

    #[test]
    fn a_huge_configured_range_stays_bounded() {
        let f = free(vec![object(1, 9.0, 0.0, None)], None);
        let cfg = ViewEvidenceConfig {
            sensor: ObjectSensorSpec {
                max_range: 1e12,
                ..ObjectSensorSpec::default()
            },
            ..ViewEvidenceConfig::default()
        };
        assert_eq!(count_expected_in_view(&Se2::IDENTITY, &f, &cfg), 1);
    }
}
