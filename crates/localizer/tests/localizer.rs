//! The Localizer as a ROS node or a Python binding holds it: stamped inputs one at a time.
//! Refused inputs leave the state as it was; same seed, same answer; each kind of evidence
//! localizes from a uniform start.

use objloc_core::Se2;
use objloc_core::object_map::{Bounds, MapObject, ObjectMap};
use objloc_core::occupancy_grid::{Cell, OccupancyGrid};
use objloc_localizer::{
    DetectedClass, Detection, Evidence, Localizer, LocalizerConfig, LocalizerError, MapBundle,
    PlanarScan,
};
use objloc_pf::scan_distance_field::DistanceField;

fn object(id: u32, class: &str, x: f64, y: f64) -> MapObject {
    MapObject {
        id,
        class: class.into(),
        x,
        y,
        theta: 0.0,
        radius: None,
    }
}

/// A 6 × 5 m room with four objects in no symmetric arrangement.
fn room() -> ObjectMap {
    ObjectMap {
        version: 1,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [6.0, 5.0],
        },
        free_space: None,
        objects: vec![
            object(1, "chair", 0.8, 1.0),
            object(2, "sofa", 5.2, 0.7),
            object(3, "table", 4.1, 4.2),
            object(4, "chair", 1.6, 3.5),
        ],
    }
}

fn config(particles: usize) -> LocalizerConfig {
    let mut cfg = LocalizerConfig::default();
    cfg.filter.particles = particles;
    cfg
}

/// The robot's pose at step `t` of a circle in the room.
fn truth(t: usize) -> Se2 {
    let a = 0.1 * t as f64;
    Se2::new(
        3.0 + a.cos(),
        2.5 + a.sin(),
        a + std::f64::consts::FRAC_PI_2,
    )
}

/// Every map object as a detection from `pose`, with its class when `classes`.
fn seen(map: &ObjectMap, pose: Se2, classes: bool) -> Vec<Detection> {
    map.objects
        .iter()
        .map(|o| {
            let p = pose.inverse().transform_point([o.x, o.y]);
            Detection {
                position: [p[0], p[1], 0.4],
                class: if classes {
                    DetectedClass::Name(o.class.clone())
                } else {
                    DetectedClass::Unknown
                },
                descriptor: None,
                covariance: None,
            }
        })
        .collect()
}

#[test]
fn detections_localize_from_a_uniform_start() {
    let map = room();
    let mut loc = Localizer::new(MapBundle::objects(map.clone()), config(1000), 3).unwrap();
    let mut last = None;
    for t in 0..30 {
        loc.odometry(t as f64, truth(t)).unwrap();
        last = Some(
            loc.detections(t as f64, &seen(&map, truth(t), true))
                .unwrap(),
        );
    }
    let e = last.unwrap();
    assert!(e.pose.distance(&truth(29)) < 0.2, "{:?}", e.pose);
    assert!(e.pose.heading_error(&truth(29)).to_degrees() < 5.0);
    assert!(!e.hypotheses.clusters.is_empty());
    assert!(e.hypotheses.clusters[0].mean.theta.abs() <= std::f64::consts::PI);
    assert_eq!(e.objects_used, 4);
}

#[test]
fn inputs_out_of_order_repeated_or_before_odometry_are_refused() {
    let map = room();
    let mut loc = Localizer::new(MapBundle::objects(map.clone()), config(200), 1).unwrap();
    let d = seen(&map, truth(0), false);
    assert!(matches!(
        loc.detections(0.0, &d),
        Err(LocalizerError::NoOdometry { .. })
    ));
    loc.odometry(1.0, truth(0)).unwrap();
    assert!(matches!(
        loc.odometry(1.0, truth(0)),
        Err(LocalizerError::RepeatedStamp { .. })
    ));
    assert!(matches!(
        loc.odometry(0.5, truth(0)),
        Err(LocalizerError::OutOfOrder { .. })
    ));
    // A sensor input older than the odometry it would be predicted with.
    assert!(matches!(
        loc.detections(0.9, &d),
        Err(LocalizerError::OutOfOrder { .. })
    ));
    loc.detections(1.0, &d).unwrap();
    assert!(matches!(
        loc.detections(1.0, &d),
        Err(LocalizerError::RepeatedStamp { .. })
    ));
    let e = loc.odometry(0.95, truth(1)).unwrap_err();
    assert!(e.to_string().contains("stamp order"), "{e}");
}

#[test]
fn non_finite_values_are_refused_with_the_field_named() {
    let map = room();
    let mut loc = Localizer::new(MapBundle::objects(map.clone()), config(200), 1).unwrap();
    let e = loc.odometry(0.0, Se2::new(f64::NAN, 0.0, 0.0)).unwrap_err();
    assert!(e.to_string().contains("`x`"), "{e}");
    assert!(loc.odometry(f64::INFINITY, truth(0)).is_err());
    loc.odometry(0.0, truth(0)).unwrap();
    let mut d = seen(&map, truth(0), false);
    d[2].position[1] = f64::NAN;
    let e = loc.detections(0.0, &d).unwrap_err();
    assert!(e.to_string().contains("[2].position"), "{e}");
    d[2].position[1] = 0.0;
    d[1].class = DetectedClass::Scores(vec![("chair".into(), -1.0)]);
    assert!(loc.detections(0.0, &d).is_err());
}

#[test]
fn a_detection_covariance_that_is_not_one_is_refused_with_the_field_named() {
    let map = room();
    let mut loc = Localizer::new(MapBundle::objects(map.clone()), config(200), 1).unwrap();
    loc.odometry(0.0, truth(0)).unwrap();
    let mut d = seen(&map, truth(0), false);
    for bad in [
        [0.1, 0.2, 0.0, 0.1],       // not symmetric
        [0.01, 0.1, 0.1, 0.01],     // not positive semi-definite
        [-0.01, 0.0, 0.0, 0.01],    // a negative variance
        [f64::NAN, 0.0, 0.0, 0.01], // not finite
    ] {
        d[1].covariance = Some(bad);
        let e = loc.detections(0.0, &d).unwrap_err();
        assert!(e.to_string().contains("[1].covariance"), "{e}");
    }
    d[1].covariance = Some([0.04, 0.01, 0.01, 0.09]);
    loc.detections(0.0, &d).unwrap();
    // A dataset's observations are checked alike.
    let o = objloc_core::dataset::ObjectObservation {
        position: [1.0, 0.5],
        class: None,
        descriptor: None,
        partial_view: None,
        covariance: Some([0.1, 0.2, 0.0, 0.1]),
        ground_points: Vec::new(),
        truth: None,
    };
    let e = loc.observations(1.0, std::slice::from_ref(&o)).unwrap_err();
    assert!(e.to_string().contains("[0].covariance"), "{e}");
    // So are a view's floor points.
    let o = objloc_core::dataset::ObjectObservation {
        covariance: None,
        ground_points: vec![[1.0, 0.5], [f64::NAN, 0.5]],
        ..o
    };
    let e = loc.observations(1.0, std::slice::from_ref(&o)).unwrap_err();
    assert!(e.to_string().contains("[0].ground_points"), "{e}");
    let o = objloc_core::dataset::ObjectObservation {
        ground_points: vec![[1.0, 0.5]; 257],
        ..o
    };
    let e = loc.observations(1.0, &[o]).unwrap_err();
    assert!(e.to_string().contains("at most 256"), "{e}");
}

/// A detector that places objects well across its ray and badly along it (a box fitted to a
/// distant object's front), and says so in its covariance: with the covariance the filter
/// localizes; with σ_T alone the same detections pull it off.
#[test]
fn detections_uncertain_along_their_ray_localize_with_their_covariance() {
    let map = room();
    let run = |with_covariance: bool, seed: u64| {
        let mut loc = Localizer::new(MapBundle::objects(map.clone()), config(2000), seed).unwrap();
        let mut e = None;
        for t in 0..40 {
            loc.odometry(t as f64, truth(t)).unwrap();
            let mut d = seen(&map, truth(t), true);
            for (k, det) in d.iter_mut().enumerate() {
                let (x, y) = (det.position[0], det.position[1]);
                let r = x.hypot(y);
                let u = [x / r, y / r];
                // Up to ±1.5 m along the ray (beyond σ_T's 6σ gate), deterministic and different per object and step.
                let along = 1.5 * (1.7 * t as f64 + 2.3 * k as f64).sin();
                det.position[0] += along * u[0];
                det.position[1] += along * u[1];
                let (va, vc) = (1.0, 0.02f64.powi(2));
                det.covariance = with_covariance.then(|| {
                    let b = (va - vc) * u[0] * u[1];
                    [
                        vc + (va - vc) * u[0] * u[0],
                        b,
                        b,
                        vc + (va - vc) * u[1] * u[1],
                    ]
                });
            }
            e = Some(loc.detections(t as f64, &d).unwrap());
        }
        let e = e.unwrap();
        (
            e.pose.distance(&truth(39)),
            e.pose.heading_error(&truth(39)).to_degrees(),
        )
    };
    let mut without = Vec::new();
    for seed in 1..=3 {
        let (with, with_deg) = run(true, seed);
        assert!(
            with < 0.15 && with_deg < 3.0,
            "seed {seed}: {with} m, {with_deg}°"
        );
        without.push(run(false, seed).0);
    }
    // Measured: 0.05, 0.02, 0.03 m with the covariance; 1.50, 1.41, 1.66 m without.
    assert!(without.iter().all(|e| *e > 0.5), "{without:?}");
}

/// Two localizers of one seed, one of them sent refused inputs in between: the same answers,
/// bit for bit.
#[test]
fn a_refused_input_changes_nothing_and_a_seed_repeats_bit_for_bit() {
    let map = room();
    let run = |with_bad_inputs: bool| {
        let mut loc = Localizer::new(MapBundle::objects(map.clone()), config(500), 9).unwrap();
        let mut out = Vec::new();
        for t in 0..12 {
            let stamp = t as f64 * 0.1;
            loc.odometry(stamp, truth(t)).unwrap();
            if with_bad_inputs {
                let mut bad = seen(&map, truth(t), false);
                bad[0].position[0] = f64::INFINITY;
                assert!(loc.detections(stamp, &bad).is_err());
                assert!(loc.odometry(stamp - 1.0, truth(t)).is_err());
            }
            out.push(loc.detections(stamp, &seen(&map, truth(t), false)).unwrap());
        }
        (out, loc.particles().x.clone())
    };
    let (a, pa) = run(false);
    let (b, pb) = run(true);
    assert_eq!(pa, pb);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.pose, y.pose);
        assert_eq!(x.covariance, y.covariance);
    }
}

/// Classes break a symmetry that positions alone cannot: two objects mirrored about the room's
/// centre, of different classes.
#[test]
fn detected_classes_break_a_positional_symmetry() {
    let map = ObjectMap {
        version: 1,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [6.0, 4.0],
        },
        free_space: None,
        objects: vec![object(1, "chair", 1.5, 2.0), object(2, "sofa", 4.5, 2.0)],
    };
    let pose = |t: usize| Se2::new(2.2 + 0.02 * t as f64, 1.6, 0.3);
    let final_error = |classes: bool, seed: u64| {
        let mut loc = Localizer::new(MapBundle::objects(map.clone()), config(2000), seed).unwrap();
        let mut e = None;
        for t in 0..25 {
            loc.odometry(t as f64, pose(t)).unwrap();
            e = Some(
                loc.detections(t as f64, &seen(&map, pose(t), classes))
                    .unwrap(),
            );
        }
        e.unwrap().pose.distance(&pose(24))
    };
    for seed in 1..=3 {
        let with = final_error(true, seed);
        assert!(with < 0.3, "seed {seed}: {with} m with classes");
    }
    // Without classes the mirrored pose explains the positions as well: some seed ends there.
    let without: Vec<f64> = (1..=6).map(|s| final_error(false, s)).collect();
    assert!(without.iter().any(|e| *e > 1.0), "{without:?}");
}

/// An L-shaped room as an occupancy grid: walls around, a wall stub inside, free elsewhere.
fn l_room() -> OccupancyGrid {
    let (w, h, res) = (120usize, 90usize, 0.05);
    let mut cells = vec![Cell::Free; w * h];
    for j in 0..h {
        for i in 0..w {
            let border = i < 2 || j < 2 || i >= w - 2 || j >= h - 2;
            let stub = (60..64).contains(&i) && j < 50;
            let notch = i >= 90 && j >= 60;
            if border || stub {
                cells[j * w + i] = Cell::Occupied;
            } else if notch {
                cells[j * w + i] = Cell::Unknown;
            }
        }
    }
    OccupancyGrid {
        width: w,
        height: h,
        resolution: res,
        origin: [0.0, 0.0, 0.0],
        cells,
    }
}

fn scan_at(field: &DistanceField, pose: Se2) -> PlanarScan {
    let beams = 90;
    let inc = std::f64::consts::TAU / beams as f64;
    PlanarScan {
        angle_min: -std::f64::consts::PI,
        angle_increment: inc,
        ranges: (0..beams)
            .map(|b| {
                let a = pose.theta - std::f64::consts::PI + b as f64 * inc;
                field.cast_ray(pose.x, pose.y, a, 8.0)
            })
            .collect(),
        range_min: 0.1,
        range_max: 8.0,
        robot_from_laser: Se2::default(),
    }
}

#[test]
fn scans_alone_localize_in_a_grid_and_particles_start_in_its_free_cells() {
    let grid = l_room();
    let map = ObjectMap {
        version: 1,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [6.0, 4.5],
        },
        free_space: None,
        objects: vec![],
    };
    let field = DistanceField::from_occupancy(&grid, 2.0).unwrap();
    let mut cfg = config(2000);
    cfg.evidence = Evidence::Scan;
    let bundle = MapBundle::objects(map.clone()).with_grid(grid.clone());
    let mut loc = Localizer::new(bundle, cfg.clone(), 5).unwrap();
    let p = loc.particles();
    assert!((0..p.len()).all(|j| grid.at(p.x[j], p.y[j]) == Cell::Free));
    let pose = |t: usize| Se2::new(1.0 + 0.08 * t as f64, 1.2 + 0.03 * t as f64, 0.2);
    let mut last = None;
    for t in 0..30 {
        loc.odometry(t as f64, pose(t)).unwrap();
        last = Some(loc.scan(t as f64, &scan_at(&field, pose(t))).unwrap());
    }
    let e = last.unwrap();
    assert!(e.scan_used);
    assert!(
        e.pose.distance(&pose(29)) < 0.2,
        "{:?} vs {:?}",
        e.pose,
        pose(29)
    );
    assert!(e.pose.heading_error(&pose(29)).to_degrees() < 5.0);
    // Scan evidence needs a grid; objects-only evidence ignores scans.
    cfg.evidence = Evidence::Scan;
    assert!(matches!(
        Localizer::new(MapBundle::objects(map.clone()), cfg.clone(), 5),
        Err(LocalizerError::Map(_))
    ));
    cfg.evidence = Evidence::Objects;
    let mut loc = Localizer::new(MapBundle::objects(map), cfg, 5).unwrap();
    loc.odometry(0.0, pose(0)).unwrap();
    assert!(!loc.scan(0.0, &scan_at(&field, pose(0))).unwrap().scan_used);
}

/// What a level depth camera 0.5 m above the floor, looking along the robot's heading, sees
/// of the grid's walls from `pose` (walls are as high as the image: every row of a column has
/// the wall's optical depth).
fn depth_at(
    field: &DistanceField,
    pose: Se2,
    camera: &objloc_perception::partial_view::FrameCamera,
) -> objloc_mesh::DepthImage {
    let k = camera.intrinsics;
    let mut depth = objloc_mesh::DepthImage::new(k.width, k.height);
    for u in 0..k.width as usize {
        // Optical x is to the robot's right.
        let bearing = -((u as f64 + 0.5 - k.cx) / k.fx).atan();
        let r = field.cast_ray(pose.x, pose.y, pose.theta + bearing, 8.0);
        if r >= 8.0 {
            continue;
        }
        let z = (r * bearing.cos()) as f32;
        for v in 0..k.height as usize {
            depth.data[v * k.width as usize + u] = z;
        }
    }
    depth
}

#[test]
fn depth_frames_alone_localize_by_their_planar_scan_in_a_grid() {
    use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};
    let grid = l_room();
    let map = ObjectMap {
        version: 1,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [6.0, 4.5],
        },
        free_space: None,
        objects: vec![],
    };
    let field = DistanceField::from_occupancy(&grid, 2.0).unwrap();
    // Optical (x right, y down, z forward) in the robot frame (x forward, y left, z up).
    let optical = Rotation3::from_matrix_unchecked(Matrix3::new(
        0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0,
    ));
    let camera = objloc_perception::partial_view::FrameCamera {
        intrinsics: objloc_core::camera::CameraIntrinsics {
            width: 320,
            height: 60,
            fx: 100.0,
            fy: 100.0,
            cx: 160.0,
            cy: 30.0,
        },
        robot_from_camera: Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.5),
            UnitQuaternion::from_rotation_matrix(&optical),
        ),
    };
    let mut cfg = config(2000);
    cfg.evidence = Evidence::Scan;
    cfg.perception.depth_scan.range_max = 8.0;
    let pose = |t: usize| {
        Se2::new(
            1.0 + 0.08 * t as f64,
            1.2 + 0.03 * t as f64,
            0.2 + 0.1 * t as f64,
        )
    };
    let run = |cfg: &LocalizerConfig| {
        let bundle = MapBundle::objects(map.clone()).with_grid(grid.clone());
        let mut loc = Localizer::new(bundle, cfg.clone(), 5).unwrap();
        let mut last = None;
        for t in 0..30 {
            loc.odometry(t as f64, pose(t)).unwrap();
            let depth = depth_at(&field, pose(t), &camera);
            last = Some(loc.depth(t as f64, &depth, &camera).unwrap());
        }
        last.unwrap()
    };
    let e = run(&cfg);
    assert!(e.scan_used);
    assert!(
        e.pose.distance(&pose(29)) < 0.2,
        "{:?} vs {:?}",
        e.pose,
        pose(29)
    );
    assert!(e.pose.heading_error(&pose(29)).to_degrees() < 5.0);
    // Turned off, the frame holds no evidence a scan-only localizer weighs.
    cfg.perception.depth_scan.enabled = false;
    assert!(!run(&cfg).scan_used);
}
