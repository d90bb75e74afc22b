//! Segmentation of small rendered frames of the default world, scored against their labels.

use objloc_core::Se2;
use objloc_glsor3d::DepthSimConfig;
use objloc_glsor3d::partial_view::{FrameCamera, PositionEstimator};
use objloc_glsor3d::segmentation::segment_frame;
use objloc_glsor3d::segmentation_eval::{ESTIMATORS, evaluate_segmentation};
use objloc_glsor3d::segmentation_score::score_frame;
use objloc_glsor3d::simulate3d::render_step;
use objloc_render::NoiseModel;
use objloc_sim::World;
use objloc_sim::scene3d::build_scene;

fn small() -> DepthSimConfig {
    DepthSimConfig {
        resolution_scale: 0.25,
        min_pixels: 40,
        ..DepthSimConfig::default()
    }
}

#[test]
fn a_default_world_frame_segments_into_its_objects() {
    let world = World::default_world();
    let scene = build_scene(&world, &world.base_dir).unwrap();
    let cfg = small();
    let camera = cfg.camera();
    let pose = Se2::new(2.5, 1.2, 0.25);
    let frame = render_step(
        &scene,
        &world,
        &camera,
        &NoiseModel::noiseless(),
        pose,
        0,
        1,
    );
    let fc = FrameCamera::from_depth_camera(&camera, frame.depth.width);
    let seg = segment_frame(&frame.depth, &fc, &cfg.segmentation_config()).unwrap();
    assert!(
        seg.floor.fitted && seg.floor.c.abs() < 0.01,
        "{:?}",
        seg.floor
    );
    assert!(!seg.walls.is_empty(), "the far walls are in view");
    let (score, matches) = score_frame(&seg.segments, &frame.labels, cfg.min_pixels);
    assert!(score.objects >= 4, "{score:?}");
    assert!(
        score.recall() >= 0.75 && score.mean_iou() >= 0.7,
        "{score:?}"
    );
    // Found views sit near their objects: the robot (id 6) is at (6.8, 0.9).
    let robot = matches.iter().find(|m| m.object == 6).expect("robot found");
    let v = seg
        .views
        .iter()
        .find(|v| v.instance == robot.segment)
        .unwrap();
    let truth = pose.inverse().transform_point([6.8, 0.9]);
    let err = (v.position[0] - truth[0]).hypot(v.position[1] - truth[1]);
    assert!(err < 0.35, "robot T̃ {:?} vs {truth:?}", v.position);
}

#[test]
fn a_frame_of_another_size_than_the_intrinsics_is_an_error() {
    let cfg = small();
    let camera = cfg.camera();
    let fc = FrameCamera::from_depth_camera(&camera, 160);
    let depth = objloc_mesh::DepthImage::new(100, 100);
    assert!(segment_frame(&depth, &fc, &cfg.segmentation_config()).is_err());
}

#[test]
fn the_evaluation_finds_most_objects_and_measures_the_surface_bias() {
    let ev = evaluate_segmentation(&World::default_world(), &small(), 8, 1, &ESTIMATORS).unwrap();
    assert_eq!(ev.frames, 8);
    assert!(ev.recall >= 0.7 && ev.precision >= 0.5, "{ev:?}");
    let centroid = ev
        .position
        .iter()
        .find(|p| p.views == "labels" && p.estimator == PositionEstimator::SurfaceCentroid)
        .unwrap();
    // The visible surface is nearer the sensor than the object's centre.
    assert!(
        centroid.count > 0 && centroid.mean_range_bias_m > 0.0,
        "{centroid:?}"
    );
}
