//! Instance labels agree with the geometry: every labelled pixel's back-projected point lies
//! on the surface of the object it is labelled with.

use nalgebra::{Point3, Vector3};
use objloc_core::Se2;
use objloc_mesh::TriMesh;
use objloc_render::world::{builtin_room, room_viewpoint};
use objloc_render::{DepthCamera, NoiseModel, Scene, SceneObject, render_frame};

/// Distance from `p` to triangle `t` of `mesh` (Ericson, Real-Time Collision Detection 5.1.5).
fn distance_to_triangle(mesh: &TriMesh, t: usize, p: Vector3<f64>) -> f64 {
    let [a, b, c] = mesh.corners(t).map(Vector3::from);
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (p - a).norm();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (p - b).norm();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (p - c).norm();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (p - (a + ab * (d1 / (d1 - d3)))).norm();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (p - (a + ac * (d2 / (d2 - d6)))).norm();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
    }
    let denom = 1.0 / (va + vb + vc);
    (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm()
}

/// Checks every labelled pixel of a noiseless frame; returns the labelled pixel count per id.
fn check_labels(scene: &Scene, cam: &DepthCamera, pose: Se2) -> Vec<(u16, usize)> {
    let f = render_frame(scene, cam, pose, &NoiseModel::noiseless(), 3);
    // The optical-frame point of each pixel (the back-projection of the depth).
    let k = cam.intrinsics;
    let w = f.depth.width as usize;
    let point =
        |i: usize| k.back_project((i % w) as f64, (i / w) as f64, f64::from(f.depth.data[i]));
    let world_from_camera = cam.world_from_camera(pose);
    let mut counts = Vec::new();
    for id in f.labels.instances() {
        let o = scene.object(id).expect("labels name scene objects");
        let bbox = o.mesh.bounding_box();
        let mut n = 0;
        for (i, &l) in f.labels.data.iter().enumerate() {
            if l != id {
                continue;
            }
            n += 1;
            let p = point(i);
            assert!(p[2] > 0.0, "labelled pixel {i} has no depth");
            let local = o.pose.inverse() * (world_from_camera * Point3::from(p));
            assert!(
                bbox.contains(local.coords.into(), 1e-3),
                "pixel {i} of {id} lies outside its box: {local}"
            );
            // The exact test on every 5th pixel: within 1 mm of one of the object's triangles.
            if n % 5 == 0 {
                let d = (0..o.mesh.len())
                    .map(|t| distance_to_triangle(&o.mesh, t, local.coords))
                    .fold(f64::INFINITY, f64::min);
                assert!(d < 1e-3, "pixel {i} of {id} is {d} m from its surface");
            }
        }
        counts.push((id, n));
    }
    counts
}

#[test]
fn labelled_pixels_lie_on_their_objects() {
    let room = builtin_room();
    let cam = DepthCamera::default();
    let counts = check_labels(&room, &cam, room_viewpoint());
    let ids: Vec<u16> = counts.iter().map(|c| c.0).collect();
    let summary =
        render_frame(&room, &cam, room_viewpoint(), &NoiseModel::noiseless(), 3).summary(&room);
    let listed: Vec<(u16, usize)> = summary
        .instances
        .iter()
        .map(|i| (i.instance, i.pixels))
        .collect();
    assert_eq!(listed, counts);
    assert_eq!(summary.instances[0].class.as_deref(), Some("table"));
    assert_eq!(ids, vec![2, 3, 4, 6, 8], "{counts:?}");
    assert!(counts.iter().all(|&(_, n)| n > 500), "{counts:?}");
    // Other places, heights and a downward tilt.
    for (pose, height, tilt) in [
        (Se2::new(1.5, 1.0, -2.0), 0.5, 0.0),
        (Se2::new(0.0, -1.0, 2.8), 1.2, 0.3),
        (Se2::new(-0.5, 1.5, -0.6), 0.8, 0.1),
    ] {
        let counts = check_labels(&room, &cam.with_height(height).with_tilt(tilt), pose);
        assert!(counts.len() >= 2, "{pose:?}: {counts:?}");
    }
}

#[test]
fn labels_need_depth_and_occluders_win() {
    let room = builtin_room();
    let cam = DepthCamera::default();
    let f = render_frame(&room, &cam, room_viewpoint(), &NoiseModel::default(), 5);
    assert!(
        f.labels
            .data
            .iter()
            .zip(&f.depth.data)
            .all(|(&l, &z)| l == 0 || z > 0.0)
    );
    // A 0.4 m cube 2 m ahead in front of a 2 m cube 4 m ahead, both centred on the axis.
    let cube = |s: f64| {
        std::sync::Arc::new(objloc_mesh::furniture::primitives::block(
            0.0,
            0.0,
            0.0,
            [s, s, s],
        ))
    };
    let mut scene = Scene::new();
    scene.add(SceneObject::on_floor(
        7,
        "box",
        cube(0.4),
        Se2::new(2.0, 0.0, 0.0),
        0.6,
    ));
    scene.add(SceneObject::on_floor(
        9,
        "box",
        cube(2.0),
        Se2::new(5.0, 0.0, 0.0),
        -0.2,
    ));
    let f = render_frame(&scene, &cam, Se2::IDENTITY, &NoiseModel::noiseless(), 5);
    // The small cube's front face at x = 1.8 covers ±0.2 m: ±58 pixels about the centre.
    assert_eq!(f.labels.label(320, 240), 7);
    assert!((f.depth.depth(320, 240).unwrap() - 1.8).abs() < 1e-5);
    assert_eq!(f.labels.label(320 + 62, 240), 9);
    assert!((f.depth.depth(320 + 62, 240).unwrap() - 4.0).abs() < 1e-5);
    let small = f.labels.count(7) as f64;
    let expected = (0.4 * 525.0 / 1.8f64).powi(2);
    assert!(
        (small / expected - 1.0).abs() < 0.03,
        "{small} pixels, expected about {expected}"
    );
}

#[test]
fn the_image_is_not_mirrored_or_flipped() {
    // A cube ahead and to the robot's left appears in the left half; a high one in the top half.
    let cube = std::sync::Arc::new(objloc_mesh::furniture::primitives::block(
        0.0, 0.0, 0.0, [0.2; 3],
    ));
    let mut scene = Scene::new();
    scene.add(SceneObject::on_floor(
        1,
        "box",
        cube.clone(),
        Se2::new(3.0, 0.8, 0.0),
        0.7,
    ));
    scene.add(SceneObject::on_floor(
        2,
        "box",
        cube,
        Se2::new(3.0, -0.8, 0.0),
        1.3,
    ));
    let f = render_frame(
        &scene,
        &DepthCamera::default(),
        Se2::IDENTITY,
        &NoiseModel::noiseless(),
        1,
    );
    let centroid = |id: u16| {
        let px: Vec<(f64, f64)> = (0..f.labels.data.len())
            .filter(|&i| f.labels.data[i] == id)
            .map(|i| ((i % 640) as f64, (i / 640) as f64))
            .collect();
        let n = px.len() as f64;
        (
            px.iter().map(|p| p.0).sum::<f64>() / n,
            px.iter().map(|p| p.1).sum::<f64>() / n,
        )
    };
    let (left, high) = (centroid(1), centroid(2));
    assert!(left.0 < 200.0 && (left.1 - 239.5).abs() < 20.0, "{left:?}");
    assert!(high.0 > 440.0 && high.1 < 160.0, "{high:?}");
}
