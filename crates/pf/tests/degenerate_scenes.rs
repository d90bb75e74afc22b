//! Degenerate scenes: a long stretch with nothing in view, one class for every object, a
//! perfectly symmetric map, observations of objects the map does not have, and updates that
//! give every particle zero likelihood. The filter must stay finite and normalized, never
//! collapse to nonsense, and raise its failure flag where the estimate cannot be trusted.

mod common;

use common::{loop_pose, map, observe_within};
use objloc_core::Se2;
use objloc_core::object_map::ObjectMap;
use objloc_pf::{Appearance, FailureCause, FilterConfig, ParticleFilter, StepReport};

/// An asymmetric room: four objects at no symmetric arrangement.
fn asymmetric() -> ObjectMap {
    map(&[(1.0, 1.2), (6.5, 1.0), (5.0, 4.8), (2.2, 4.0)], 8.0, 6.0)
}

/// The robot's true pose at step `t`: a loop around `centre`, facing along the path.
fn truth(t: usize, centre: [f64; 2], r: f64) -> Se2 {
    loop_pose(t, centre, r)
}

/// Noise-free observations: every map object within 4 m, in the robot's frame.
fn observe(m: &ObjectMap, pose: &Se2) -> Vec<[f64; 2]> {
    observe_within(m, pose, 4.0)
}

fn filter(m: &ObjectMap, seed: u64) -> ParticleFilter {
    let cfg = FilterConfig {
        particles: 1500,
        ..FilterConfig::default()
    };
    ParticleFilter::new(m, cfg, seed).unwrap()
}

/// Every particle and weight finite, weights normalized, the estimate finite.
fn assert_sane(pf: &ParticleFilter, r: &StepReport) {
    let p = pf.particles();
    assert!(
        p.x.iter()
            .chain(&p.y)
            .chain(&p.theta)
            .all(|v| v.is_finite())
    );
    assert!(p.weight.iter().all(|w| w.is_finite() && *w >= 0.0));
    let total: f64 = p.weight.iter().sum();
    assert!((total - 1.0).abs() < 1e-9, "weights sum to {total}");
    assert!(r.estimate.pose.is_finite(), "{r:?}");
    assert!(r.estimate.covariance.iter().all(|c| c.is_finite()), "{r:?}");
    assert!(r.health.likelihood_drop.is_finite(), "{r:?}");
}

fn localized(r: &StepReport, truth: &Se2) -> bool {
    r.estimate.pose.distance(truth) < 0.3
        && r.estimate.pose.heading_error(truth) < 10f64.to_radians()
}

/// Runs steps `from..to` on the loop; `frame(t, pose)` gives each step's observations.
fn drive(
    pf: &mut ParticleFilter,
    range: std::ops::Range<usize>,
    mut frame: impl FnMut(usize, &Se2) -> (Vec<[f64; 2]>, Appearance),
) -> Vec<(StepReport, Se2)> {
    range
        .map(|t| {
            let pose = truth(t, [4.0, 3.0], 1.5);
            let (z, app) = frame(t, &pose);
            let r = pf.step(pose, &z, &app);
            assert_sane(pf, &r);
            (r, pose)
        })
        .collect()
}

#[test]
fn a_long_blind_stretch_raises_the_flag_and_the_filter_relocalizes_after_it() {
    let m = asymmetric();
    let mut pf = filter(&m, 1);
    let seen = drive(&mut pf, 0..30, |_, p| (observe(&m, p), Appearance::None));
    let (last, pose) = seen.last().unwrap();
    assert!(localized(last, pose) && !last.health.failure, "{last:?}");
    let blind = drive(&mut pf, 30..130, |_, _| (Vec::new(), Appearance::None));
    let end = &blind.last().unwrap().0;
    assert!(
        end.health.failure,
        "100 blind steps and still trusted: {end:?}"
    );
    let again = drive(&mut pf, 130..170, |_, p| (observe(&m, p), Appearance::None));
    let (r, pose) = again.last().unwrap();
    assert!(localized(r, pose), "{r:?} vs {pose:?}");
}

#[test]
fn one_class_for_every_object_behaves_like_the_position_update() {
    let m = asymmetric();
    let mut pf = filter(&m, 2);
    let runs = drive(&mut pf, 0..40, |_, p| {
        let z = observe(&m, p);
        let app = Appearance::Class {
            classes: 1,
            log_p: vec![-1.5; z.len()],
        };
        (z, app)
    });
    let (r, pose) = runs.last().unwrap();
    assert!(localized(r, pose), "{r:?} vs {pose:?}");
}

#[test]
fn a_symmetric_map_never_gives_a_confident_pose_off_every_symmetric_truth() {
    // Four identical objects on a square in a square room: every pose has three twins, turned
    // by a multiple of 90° about the centre.
    let m = map(&[(1.5, 1.5), (4.5, 1.5), (4.5, 4.5), (1.5, 4.5)], 6.0, 6.0);
    let mut pf = filter(&m, 3);
    let twins = |p: &Se2| -> Vec<Se2> {
        (0..4)
            .map(|k| {
                let a = k as f64 * std::f64::consts::FRAC_PI_2;
                let (s, c) = a.sin_cos();
                let (dx, dy) = (p.x - 3.0, p.y - 3.0);
                Se2::new(3.0 + c * dx - s * dy, 3.0 + s * dx + c * dy, p.theta + a)
            })
            .collect()
    };
    let mut flagged = 0;
    for t in 0..60 {
        let pose = Se2::new(
            3.0 + 1.0 * (0.1 * t as f64).cos(),
            3.0 + 0.5 * (0.1 * t as f64).sin(),
            0.3 + 0.05 * t as f64,
        );
        let r = pf.step(pose, &observe(&m, &pose), &Appearance::None);
        assert_sane(&pf, &r);
        flagged += usize::from(r.health.failure);
        if t >= 20 && !r.health.failure {
            assert!(
                twins(&pose).iter().any(|tw| localized(&r, tw)),
                "step {t}: trusted estimate {:?} is none of the twins of {pose:?}",
                r.estimate.pose
            );
        }
    }
    assert!(flagged > 0, "the symmetric map never raised the flag");
}

#[test]
fn objects_the_map_does_not_have_are_flagged_and_do_not_break_the_filter() {
    let m = asymmetric();
    let mut pf = filter(&m, 4);
    drive(&mut pf, 0..30, |_, p| (observe(&m, p), Appearance::None));
    // Objects 2 m to the side of anything in the map: no particle near the truth explains them.
    let ghosts = drive(&mut pf, 30..34, |_, _| {
        (vec![[0.4, 0.1], [1.0, -0.2]], Appearance::None)
    });
    assert!(
        ghosts.iter().any(|(r, _)| r.health.failure),
        "ghost objects never raised the flag"
    );
    let back = drive(&mut pf, 34..60, |_, p| (observe(&m, p), Appearance::None));
    let (r, pose) = back.last().unwrap();
    assert!(localized(r, pose), "{r:?} vs {pose:?}");
    assert!(!r.health.failure, "{r:?}");
}

#[test]
fn an_update_that_zeroes_every_particle_is_degenerate_not_nan() {
    let m = asymmetric();
    let mut pf = filter(&m, 5);
    drive(&mut pf, 0..25, |_, p| (observe(&m, p), Appearance::None));
    for bad in [f64::NEG_INFINITY, f64::NAN] {
        let reports = drive(&mut pf, 25..27, |_, p| {
            let z = observe(&m, p);
            let app = Appearance::Class {
                classes: 1,
                log_p: vec![bad; z.len()],
            };
            (z, app)
        });
        for (r, _) in &reports {
            if r.observations > 0 {
                assert!(r.update.degenerate, "{r:?}");
                assert_eq!(r.health.cause, Some(FailureCause::Degenerate));
            }
        }
    }
    let back = drive(&mut pf, 27..50, |_, p| (observe(&m, p), Appearance::None));
    let (r, pose) = back.last().unwrap();
    assert!(localized(r, pose), "{r:?} vs {pose:?}");
}
