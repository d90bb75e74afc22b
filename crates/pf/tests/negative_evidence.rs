//! The failure flag's negative evidence on a real filter: a robot localized among objects is
//! carried to an empty stretch of the map while its odometry goes on as before. Its estimate
//! still faces the objects and nothing is observed: no observation is surprising, so only the
//! missing detections ([`HealthMonitor::assess_in_view`]) can tell that the estimate is wrong.

mod common;

use common::{loop_pose, map, observe_within};
use objloc_core::Se2;
use objloc_core::object_map::ObjectMap;
use objloc_pf::free_space::FreeSpace;
use objloc_pf::health::HealthMonitor;
use objloc_pf::{Appearance, FailureCause, FilterConfig, HealthConfig, ParticleFilter};

/// A 16 × 6 m corridor with four objects in its left half, none in the right.
fn corridor() -> ObjectMap {
    map(&[(1.0, 1.2), (6.5, 1.0), (5.0, 4.8), (2.2, 4.0)], 16.0, 6.0)
}

/// A loop around (4, 3) in the left half, facing along the path.
fn on_loop(t: usize) -> Se2 {
    loop_pose(t, [4.0, 3.0], 1.5)
}

/// A 360° sensor reaching 4.5 m, noise-free: the map objects in range, in the robot frame.
fn observe(m: &ObjectMap, pose: &Se2) -> Vec<[f64; 2]> {
    observe_within(m, pose, 4.5 + 1e-9)
}

#[test]
fn a_robot_carried_out_of_sight_of_every_object_is_flagged_by_what_it_does_not_see() {
    let m = corridor();
    let free = FreeSpace::new(&m);
    let index = objloc_pf::landmark_index::LandmarkIndex::new(&m, 0.9);
    let mut health = HealthConfig::default();
    health.view.sensor.fov_deg = 360.0;
    let cfg = FilterConfig {
        particles: 1500,
        health,
        ..FilterConfig::default()
    };
    let mut pf = ParticleFilter::new(&m, cfg, 11).unwrap();
    let mut with_view = HealthMonitor::new(health);
    let mut without = HealthMonitor::new(health);
    let mut judge = |pf: &ParticleFilter, r: &objloc_pf::StepReport| {
        let (ess, n) = (r.effective_sample_size, pf.particles().len());
        let a = with_view.assess_in_view(
            &r.estimate,
            &r.update,
            ess,
            n,
            r.observations,
            (&free, &index),
        );
        let b = without.assess(&r.estimate, &r.update, ess, n, r.observations);
        (a, b)
    };
    for t in 0..40 {
        let pose = on_loop(t);
        let r = pf.step(pose, &observe(&m, &pose), &Appearance::None);
        let (h, _) = judge(&pf, &r);
        if t >= 20 {
            assert!(h.cause != Some(FailureCause::Blind), "step {t}: {h:?}");
            assert!(h.expected_in_view > 0, "step {t}: {h:?}");
        }
    }
    // Carried 10 m to the right, out of range of every object; odometry does not know.
    let steps = health.view.max_blind_steps;
    for t in 40..40 + steps {
        let odometry = on_loop(t);
        let truth = Se2::new(odometry.x + 10.0, odometry.y, odometry.theta);
        let z = observe(&m, &truth);
        assert!(z.is_empty());
        let r = pf.step(odometry, &z, &Appearance::None);
        assert!(r.estimate.pose.distance(&truth) > 5.0, "{r:?}");
        let (h, plain) = judge(&pf, &r);
        if t + 1 < 40 + steps {
            assert!(!h.failure, "flag up after {} blind frames: {h:?}", t - 39);
        } else {
            assert_eq!(h.cause, Some(FailureCause::Blind), "{h:?}");
            // What was observed alone does not show it: the other signs are still clear.
            assert!(!plain.failure, "{plain:?}");
        }
    }
}
