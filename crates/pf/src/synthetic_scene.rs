//! A synthetic scene for benchmarks and speed checks: a square map of `K` objects of five
//! classes, a robot driving a closed circle in it, the objects it sees as `T̃_n` and
//! `glsor3d` appearance tables (Eq. 6–7 of GLSOR-3D) that favour the true class and view angle.
//!
//! The density of objects is fixed (one per 9 m²), so a larger map is a larger building, not a
//! more cluttered room: the cost of an update should then not grow with `K`.

use crate::landmark_likelihood::{Appearance, view_angle};
use objloc_core::Se2;
use objloc_core::object_map::{Bounds, MAP_VERSION, MapObject, ObjectMap};
use objloc_core::rng::stream;
use rand::RngExt;

/// Classes of the synthetic map.
pub const CLASSES: usize = 5;
/// View-angle bins of the appearance tables (one degree, as in `objloc-glsor3d`).
pub const VIEW_BINS: usize = 360;
/// Frames per revolution of the robot's circle.
pub const FRAMES: usize = 64;

/// One frame: odometry pose, observed positions and their appearance tables.
#[derive(Debug, Clone)]
pub struct SceneFrame {
    /// True (and noise-free odometry) pose.
    pub pose: Se2,
    /// `T̃_n` in the robot frame.
    pub positions: Vec<[f64; 2]>,
    /// `log p(d_n | c, v)` tables (update `glsor3d`).
    pub view: Appearance,
    /// `log p(d_n | c)` tables (update `class`).
    pub class: Appearance,
}

/// The map and a closed loop of [`FRAMES`] frames.
#[derive(Debug, Clone)]
pub struct SyntheticScene {
    /// The object map.
    pub map: ObjectMap,
    /// The frames, to be replayed cyclically (the path is closed).
    pub frames: Vec<SceneFrame>,
}

/// A scene with `objects` map objects and up to `observations` objects seen per frame (the
/// nearest ones within 6 m of the robot).
#[must_use]
pub fn build_scene(objects: usize, observations: usize, seed: u64) -> SyntheticScene {
    let side = ((objects.max(1) as f64) * 9.0).sqrt().max(6.0);
    let mut rng = stream(seed, &[0x5CE7E]);
    let objs: Vec<MapObject> = (0..objects)
        .map(|i| MapObject {
            id: i as u32,
            class: format!("c{}", i % CLASSES),
            x: rng.random::<f64>() * side,
            y: rng.random::<f64>() * side,
            theta: rng.random::<f64>() * std::f64::consts::TAU,
            radius: None,
        })
        .collect();
    let map = ObjectMap {
        version: MAP_VERSION,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [side, side],
        },
        free_space: None,
        objects: objs,
    };
    let centre = side / 2.0;
    let frames = (0..FRAMES)
        .map(|f| {
            let a = f as f64 / FRAMES as f64 * std::f64::consts::TAU;
            let pose = Se2::new(
                centre + a.cos(),
                centre + a.sin(),
                a + std::f64::consts::FRAC_PI_2,
            );
            observe(&map, pose, observations)
        })
        .collect();
    SyntheticScene { map, frames }
}

/// What a robot at `pose` sees of `map`: the `observations` nearest objects within 6 m, and
/// appearance tables whose likelihood peaks at each object's class and view angle.
#[must_use]
pub fn observe(map: &ObjectMap, pose: Se2, observations: usize) -> SceneFrame {
    let classes = map.classes();
    let mut near: Vec<(f64, usize)> = map
        .objects
        .iter()
        .enumerate()
        .map(|(k, o)| ((o.x - pose.x).hypot(o.y - pose.y), k))
        .filter(|(d, _)| *d <= 6.0)
        .collect();
    near.sort_by(|a, b| a.0.total_cmp(&b.0));
    near.truncate(observations);
    let inv = pose.inverse();
    let positions = near
        .iter()
        .map(|&(_, k)| inv.transform_point([map.objects[k].x, map.objects[k].y]))
        .collect();
    let lambda: f64 = 0.1;
    let mut view = Vec::with_capacity(near.len() * CLASSES * VIEW_BINS);
    let mut class = Vec::with_capacity(near.len() * CLASSES);
    for &(_, k) in &near {
        let o = &map.objects[k];
        let true_class = classes.binary_search(&o.class).unwrap_or(0);
        let v = view_angle(pose.x, pose.y, o.x, o.y, o.theta);
        for c in 0..CLASSES {
            let off = if c == true_class { 0.0 } else { 0.3 };
            class.push(-lambda.ln() - (0.05 + off) / lambda);
            for b in 0..VIEW_BINS {
                let bin = b as f64 / VIEW_BINS as f64 * std::f64::consts::TAU;
                let rho = 0.05 + off + 0.1 * (1.0 - (bin - v).cos());
                view.push(-lambda.ln() - rho / lambda);
            }
        }
    }
    SceneFrame {
        pose,
        positions,
        view: Appearance::View {
            classes: CLASSES,
            bins: VIEW_BINS,
            log_p: view,
        },
        class: Appearance::Class {
            classes: CLASSES,
            log_p: class,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_see_map_objects_where_the_robot_is() {
        let s = build_scene(200, 3, 1);
        assert_eq!(s.frames.len(), FRAMES);
        for f in &s.frames {
            assert_eq!(f.positions.len(), 3);
            for t in &f.positions {
                let g = f.pose.transform_point(*t);
                let hit = s
                    .map
                    .objects
                    .iter()
                    .any(|o| (o.x - g[0]).hypot(o.y - g[1]) < 1e-9);
                assert!(hit, "{g:?} is no map object");
            }
            let Appearance::View { log_p, .. } = &f.view else {
                panic!("glsor3d tables expected");
            };
            assert_eq!(log_p.len(), 3 * CLASSES * VIEW_BINS);
        }
    }
}
