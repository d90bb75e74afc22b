//! The depth camera against closed-form geometry: walls at known distances, several camera
//! heights and tilts, the floor's grazing-angle cut, noise statistics and range limits.

use nalgebra::{Point3, Vector3};
use objloc_core::Se2;
use objloc_render::{DepthCamera, NoiseModel, Scene, Wall, render_frame};

/// A wall across the robot's view at x = `d`, 20 m wide and 3 m high.
fn wall_at(d: f64) -> Scene {
    let mut s = Scene::new();
    s.walls.push(Wall::new(vec![[d, -10.0], [d, 10.0]], 3.0));
    s
}

/// Where pixel (u, v) sees the plane x = d, by intersecting its ray in the robot frame:
/// `Some(depth)` (the ray's optical z is 1), `None` when it misses the wall, and
/// `Some(NAN)` when its centre falls within 1 µm of the wall's top or bottom edge (a tie).
fn expected_wall_depth(cam: &DepthCamera, u: u32, v: u32, d: f64) -> Option<f64> {
    let k = cam.intrinsics;
    let ray = Vector3::new(
        (f64::from(u) - k.cx) / k.fx,
        (f64::from(v) - k.cy) / k.fy,
        1.0,
    );
    let pose = cam.robot_from_camera();
    let r = pose.rotation * ray;
    let t = d / r.x;
    let hit = pose * Point3::from(ray * t);
    if hit.z.abs() < 1e-6 || (hit.z - 3.0).abs() < 1e-6 {
        return Some(f64::NAN);
    }
    (t > 0.0 && hit.z >= 0.0 && hit.z <= 3.0).then_some(t)
}

#[test]
fn a_wall_renders_at_its_distance_for_several_heights_and_tilts() {
    for (height, tilt) in [(0.8, 0.0), (0.4, 0.0), (1.2, 0.0), (0.8, 0.25), (1.0, -0.1)] {
        let cam = DepthCamera::default().with_height(height).with_tilt(tilt);
        for d in [1.0, 2.5, 6.0] {
            let f = render_frame(
                &wall_at(d),
                &cam,
                Se2::IDENTITY,
                &NoiseModel::noiseless(),
                1,
            );
            let (mut worst, mut mismatched) = (0.0f64, 0);
            for v in 0..480 {
                for u in 0..640 {
                    let got = f.depth.depth(u, v).map(f64::from);
                    match (got, expected_wall_depth(&cam, u, v, d)) {
                        (_, Some(e)) if e.is_nan() => {}
                        (Some(g), Some(e)) => worst = worst.max((g - e).abs()),
                        (None, None) => {}
                        _ => mismatched += 1,
                    }
                }
            }
            assert!(
                worst < 1e-4,
                "h {height} tilt {tilt} d {d}: worst error {worst}"
            );
            assert!(
                mismatched == 0,
                "h {height} tilt {tilt} d {d}: {mismatched} pixels disagree on coverage"
            );
            assert!(
                f.labels.instances().is_empty(),
                "walls carry no instance label"
            );
        }
    }
}

#[test]
fn the_wall_seen_level_is_flat_and_ends_at_the_floor_line() {
    let cam = DepthCamera::default();
    let f = render_frame(
        &wall_at(2.0),
        &cam,
        Se2::IDENTITY,
        &NoiseModel::noiseless(),
        1,
    );
    // Row v sees height 0.8 − (v − 239.5)·2/525: the wall base (z = 0) is at v = 449.5.
    for u in [0, 320, 639] {
        assert!((f.depth.depth(u, 449).unwrap() - 2.0).abs() < 1e-6);
        assert_eq!(f.depth.depth(u, 450), None);
        assert!((f.depth.depth(u, 0).unwrap() - 2.0).abs() < 1e-6);
    }
}

#[test]
fn noise_has_the_nguyen_spread_and_is_seeded() {
    let d = 3.0;
    let cam = DepthCamera::default();
    let f = render_frame(&wall_at(d), &cam, Se2::IDENTITY, &NoiseModel::default(), 11);
    let err: Vec<f64> = f
        .depth
        .data
        .iter()
        .filter(|&&z| z > 0.0)
        .map(|&z| f64::from(z) - d)
        .collect();
    let n = err.len() as f64;
    let mean = err.iter().sum::<f64>() / n;
    let sd = (err.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt();
    let sigma = 0.0012 + 0.0019 * (d - 0.4f64).powi(2);
    assert!(n > 200_000.0, "{n}");
    assert!(mean.abs() < 4.0 * sigma / n.sqrt(), "mean error {mean}");
    assert!((sd / sigma - 1.0).abs() < 0.02, "sd {sd} vs σ(z) {sigma}");
    // Quantized to the TUM step.
    assert!(
        f.depth
            .data
            .iter()
            .filter(|&&z| z > 0.0)
            .all(|&z| (f64::from(z) * 5000.0 - (f64::from(z) * 5000.0).round()).abs() < 1e-3)
    );
    let again = render_frame(&wall_at(d), &cam, Se2::IDENTITY, &NoiseModel::default(), 11);
    let other = render_frame(&wall_at(d), &cam, Se2::IDENTITY, &NoiseModel::default(), 12);
    assert_eq!(f, again);
    assert_ne!(f.depth, other.depth);
}

#[test]
fn nothing_returns_outside_the_range_limits() {
    let cam = DepthCamera::default();
    for d in [0.3, 8.5] {
        let f = render_frame(
            &wall_at(d),
            &cam,
            Se2::IDENTITY,
            &NoiseModel::noiseless(),
            1,
        );
        assert_eq!(f.depth.valid_count(), 0, "wall at {d} m");
    }
    // Depth is the optical z, the same at every pixel of a wall facing the camera, so a wall
    // just inside the range is seen whole.
    let f = render_frame(
        &wall_at(7.9),
        &cam,
        Se2::IDENTITY,
        &NoiseModel::noiseless(),
        1,
    );
    // Row v sees height 0.8 − (v − 239.5)·7.9/525, which must lie in [0, 3].
    let rows = (0..480)
        .filter(|&v| (0.0..=3.0).contains(&(0.8 - (f64::from(v) - 239.5) * 7.9 / 525.0)))
        .count();
    assert_eq!(f.depth.valid_count(), 640 * rows);
    assert!(
        f.depth
            .data
            .iter()
            .all(|&z| z == 0.0 || (z - 7.9).abs() < 1e-5)
    );
}

#[test]
fn the_floor_is_lost_at_grazing_angles() {
    let mut s = Scene::new();
    s.floor = Some([[-20.0, -20.0], [20.0, 20.0]]);
    let cam = DepthCamera::default();
    let noise = NoiseModel {
        sigma_base: 0.0,
        sigma_quad: 0.0,
        ..NoiseModel::default()
    };
    let f = render_frame(&s, &cam, Se2::IDENTITY, &noise, 1);
    let k = cam.intrinsics;
    let (mut checked, mut wrong) = (0, 0);
    for v in 240..480 {
        for u in (0..640).step_by(7) {
            let ray = Vector3::new(
                (f64::from(u) - k.cx) / k.fx,
                (f64::from(v) - k.cy) / k.fy,
                1.0,
            );
            // The floor normal is the optical −y axis for a level camera.
            let incidence = (ray.y / ray.norm()).acos().to_degrees();
            let depth = 0.8 / ray.y;
            if (incidence - 78.0).abs() < 0.5 || !(0.4..=8.0).contains(&depth) {
                continue;
            }
            checked += 1;
            let valid = f.depth.depth(u, v).is_some();
            if valid != (incidence < 78.0) {
                wrong += 1;
            }
        }
    }
    assert!(
        checked > 5000 && wrong == 0,
        "{wrong} of {checked} pixels disagree with the 78° cut"
    );
}

/// The optical depth at which pixel (u, v) first meets the box room `[-a, a] × [-b, b] ×
/// [0, top]` (walls and floor, no ceiling) from inside, or `Some(NAN)` near an edge.
fn expected_room_depth(
    cam: &DepthCamera,
    robot: Se2,
    u: u32,
    v: u32,
    (a, b, top): (f64, f64, f64),
) -> Option<f64> {
    let k = cam.intrinsics;
    let ray = Vector3::new(
        (f64::from(u) - k.cx) / k.fx,
        (f64::from(v) - k.cy) / k.fy,
        1.0,
    );
    let pose = cam.world_from_camera(robot);
    let (o, r) = (pose.translation.vector, pose.rotation * ray);
    let planes = [(0, a), (0, -a), (1, b), (1, -b), (2, 0.0)];
    let t = planes
        .iter()
        .filter(|(axis, _)| r[*axis] != 0.0)
        .map(|&(axis, c)| (c - o[axis]) / r[axis])
        .filter(|&t| t > 0.0)
        .fold(f64::INFINITY, f64::min);
    let hit = o + r * t;
    let near_edge = |x: f64, lim: f64| (x.abs() - lim).abs() < 1e-6;
    if near_edge(hit.x, a) as u8 + near_edge(hit.y, b) as u8 + (hit.z.abs() < 1e-6) as u8 > 1
        || (hit.z - top).abs() < 1e-6
    {
        return Some(f64::NAN);
    }
    (hit.z <= top).then_some(t)
}

#[test]
fn a_room_around_the_camera_is_clipped_and_covered_exactly() {
    let dims = (2.0, 1.5, 2.5);
    let scene = Scene::room(2.0 * dims.0, 2.0 * dims.1, dims.2);
    let cam = DepthCamera {
        min_range: 0.0,
        max_range: 100.0,
        ..DepthCamera::default()
    };
    for (robot, tilt) in [
        (Se2::new(0.0, 0.0, 0.0), 0.0),
        (Se2::new(1.2, -0.9, 2.2), 0.3),
        (Se2::new(-1.7, 1.2, -0.8), -0.2),
    ] {
        let cam = cam.with_tilt(tilt);
        let f = render_frame(&scene, &cam, robot, &NoiseModel::noiseless(), 1);
        let (mut worst, mut mismatched) = (0.0f64, 0);
        for v in 0..480 {
            for u in 0..640 {
                match (
                    f.depth.depth(u, v).map(f64::from),
                    expected_room_depth(&cam, robot, u, v, dims),
                ) {
                    (_, Some(e)) if e.is_nan() => {}
                    (Some(g), Some(e)) => worst = worst.max((g - e).abs() / e),
                    (None, None) => {}
                    _ => mismatched += 1,
                }
            }
        }
        assert!(worst < 1e-6, "{robot:?}: worst relative error {worst}");
        assert_eq!(mismatched, 0, "{robot:?}");
    }
}
