//! The one Localizer takes the hybrid method's place observations ([`Localizer::place`]): a
//! global fix from the hybrid map, and the particle filter reset around it.

use common::room;
use objloc_core::Se2;
use objloc_hybrid::{LocalizeError, Observation, localize};
use objloc_hybrid_sim::observe;
use objloc_localizer::{Localizer, LocalizerConfig, LocalizerError, MapBundle};

mod common;

#[test]
fn a_place_fix_is_the_hybrid_pose_and_the_filter_tracks_from_it() {
    let (scene, objects, build, map) = room();
    let robot = Se2::new(-1.0, 0.1, 2.0);
    let obs = observe(&scene, &objects, robot, &build.sensor, 17);
    let cfg = LocalizerConfig::default();
    let mut loc = Localizer::new(MapBundle::hybrid(map.clone()), cfg.clone(), 17).unwrap();
    loc.odometry(0.0, Se2::new(10.0, 20.0, 1.0)).unwrap();
    let place = loc.place(0.0, &obs).unwrap();
    // The first place observation is localized with the Localizer's seed: the same fix as
    // `objloc_hybrid::localize` with seed 17, bit for bit (stage times aside).
    let direct = localize(&map, &obs, &cfg.place.localize_config(), 17).unwrap();
    let fix = place.fix.clone().unwrap();
    assert_eq!(fix.pose_in_world, direct.pose_in_world);
    assert_eq!((fix.node, fix.confidence), (direct.node, direct.confidence));
    assert_eq!(place.estimate.pose, fix.pose_in_world);
    assert!(fix.pose_in_world.distance(&robot) < 0.1, "{fix:?}");
    // The belief is one hypothesis around the fix, as wide as `[place]` says.
    let h = &place.estimate.hypotheses.clusters;
    assert_eq!(h.len(), 1, "{h:?}");
    assert!(h[0].mean.distance(&fix.pose_in_world) < 0.02);
    let sx = place.estimate.covariance[0].sqrt();
    assert!((sx - cfg.place.reset_std_m).abs() < 0.01, "σ_x {sx}");
    // Half a metre forward by odometry: the filter follows from the fix.
    loc.odometry(1.0, Se2::new(10.0, 20.0, 1.0) * Se2::new(0.5, 0.0, 0.0))
        .unwrap();
    let moved = robot * Se2::new(0.5, 0.0, 0.0);
    let obs2 = observe(&scene, &objects, moved, &build.sensor, 18);
    let second = loc.place(1.0, &obs2).unwrap();
    let fix2 = second.fix.unwrap();
    assert!(fix2.pose_in_world.distance(&moved) < 0.1, "{fix2:?}");
    // The second is localized with seed + 1.
    let direct2 = localize(&map, &obs2, &cfg.place.localize_config(), 18).unwrap();
    assert_eq!(fix2.pose_in_world, direct2.pose_in_world);
}

#[test]
fn without_a_fix_the_filter_carries_on() {
    let (_, _, _, map) = room();
    let mut loc = Localizer::new(MapBundle::hybrid(map), LocalizerConfig::default(), 1).unwrap();
    loc.odometry(0.0, Se2::IDENTITY).unwrap();
    let blind = Observation {
        features: Vec::new(),
        depth_map: objloc_scanmatch::DepthMap360::from_ranges(&[None; 360]),
    };
    let p = loc.place(0.0, &blind).unwrap();
    assert_eq!(p.fix, Err(LocalizeError::NoObjectsRecognized(0)));
    // The filter predicted and kept its uniform start: nothing injected, still spread out.
    assert_eq!(p.estimate.step.injected, 0);
    let x = &loc.particles().x;
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
    assert!(sd > 1.0, "σ_x of the particles {sd}");
}

#[test]
fn bad_place_observations_are_refused_and_change_nothing() {
    let (scene, objects, build, map) = room();
    let obs = observe(
        &scene,
        &objects,
        Se2::new(-1.0, 0.1, 2.0),
        &build.sensor,
        17,
    );
    let mut loc = Localizer::new(
        MapBundle::hybrid(map.clone()),
        LocalizerConfig::default(),
        1,
    )
    .unwrap();
    // Before any odometry.
    assert!(matches!(
        loc.place(0.0, &obs),
        Err(LocalizerError::NoOdometry { .. })
    ));
    loc.odometry(0.0, Se2::IDENTITY).unwrap();
    let before = loc.particles().clone();
    let field = |e: LocalizerError| match e {
        LocalizerError::BadValue { field, .. } => field,
        other => panic!("expected a bad value, got {other}"),
    };
    let mut short = obs.clone();
    short.features[0].descriptor.pop();
    assert_eq!(
        field(loc.place(0.0, &short).unwrap_err()),
        "features[1].descriptor"
    );
    let mut short = obs.clone();
    short.features.iter_mut().for_each(|f| {
        f.descriptor.pop();
    });
    assert_eq!(
        field(loc.place(0.0, &short).unwrap_err()),
        "features[0].descriptor"
    );
    let mut nan = obs.clone();
    nan.features[3].point[2] = f64::NAN;
    assert_eq!(field(loc.place(0.0, &nan).unwrap_err()), "features[3]");
    assert_eq!(loc.particles(), &before, "a refused input changes nothing");
    // A bundle without a hybrid map cannot use one.
    let objects_only = MapBundle::objects(MapBundle::hybrid(map).objects);
    let mut plain = Localizer::new(objects_only, LocalizerConfig::default(), 1).unwrap();
    plain.odometry(0.0, Se2::IDENTITY).unwrap();
    assert!(matches!(
        plain.place(0.0, &obs),
        Err(LocalizerError::Unusable { .. })
    ));
    // One per stamp.
    loc.place(0.0, &obs).unwrap();
    assert!(matches!(
        loc.place(0.0, &obs),
        Err(LocalizerError::RepeatedStamp { .. })
    ));
}
