//! Scenes shared by the filter's integration tests.

use objloc_core::Se2;
use objloc_core::object_map::{Bounds, MapObject, ObjectMap};

/// A `w` × `h` m map of chairs at `objects`, ids from 1.
pub fn map(objects: &[(f64, f64)], w: f64, h: f64) -> ObjectMap {
    ObjectMap {
        version: 1,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [w, h],
        },
        free_space: None,
        objects: objects
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| MapObject {
                id: i as u32 + 1,
                class: "chair".into(),
                x,
                y,
                theta: 0.0,
                radius: None,
            })
            .collect(),
    }
}

/// The pose at step `t` on a loop of radius `r` around `centre`, facing along the path.
pub fn loop_pose(t: usize, centre: [f64; 2], r: f64) -> Se2 {
    let a = 0.12 * t as f64;
    Se2::new(
        centre[0] + r * a.cos(),
        centre[1] + r * a.sin(),
        a + std::f64::consts::FRAC_PI_2,
    )
}

/// Noise-free observations from a 360° sensor: every map object strictly within `range`
/// metres, in the robot frame.
pub fn observe_within(m: &ObjectMap, pose: &Se2, range: f64) -> Vec<[f64; 2]> {
    let inv = pose.inverse();
    m.objects
        .iter()
        .map(|o| inv.transform_point([o.x, o.y]))
        .filter(|p| p[0].hypot(p[1]) < range)
        .collect()
}
