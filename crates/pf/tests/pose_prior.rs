//! A pose prior replaces the belief ([`ParticleFilter::reset_around`]): ROS AMCL's
//! `initialpose`, or a global fix from another method.

use objloc_core::Se2;
use objloc_pf::global_initialization::InitError;
use objloc_pf::{FilterConfig, ParticleFilter};

#[allow(dead_code)] // each test uses some of the shared scenes
mod common;

fn filter(seed: u64) -> ParticleFilter {
    let cfg = FilterConfig {
        particles: 4000,
        ..FilterConfig::default()
    };
    ParticleFilter::new(&common::map(&[], 20.0, 10.0), cfg, seed).unwrap()
}

#[test]
fn the_particles_follow_the_prior_and_then_the_odometry() {
    let mut f = filter(3);
    let fix = Se2::new(12.0, 4.0, 3.1);
    let odom = Se2::new(100.0, -50.0, 0.5);
    let r = f.reset_around(odom, fix, [0.1, 0.2, 0.05]).unwrap();
    let p = f.particles();
    assert_eq!(p.len(), 4000);
    let n = p.len() as f64;
    let mean_x = p.x.iter().sum::<f64>() / n;
    let mean_y = p.y.iter().sum::<f64>() / n;
    let sd = |v: &[f64], m: f64| (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt();
    assert!((mean_x - 12.0).abs() < 0.01 && (mean_y - 4.0).abs() < 0.02);
    assert!(
        (sd(&p.x, mean_x) - 0.1).abs() < 0.01,
        "{}",
        sd(&p.x, mean_x)
    );
    assert!(
        (sd(&p.y, mean_y) - 0.2).abs() < 0.02,
        "{}",
        sd(&p.y, mean_y)
    );
    // Headings wrap at ±π around a prior at 3.1 rad.
    assert!(p.theta.iter().all(|t| t.abs() <= std::f64::consts::PI));
    assert!(
        r.estimate.pose.distance(&fix) < 0.05,
        "{:?}",
        r.estimate.pose
    );
    assert!(r.estimate.pose.heading_error(&fix) < 0.02);
    assert_eq!(r.injected, 4000);
    // The next step predicts from the odometry at the fix: 1 m forward in the odometry frame
    // is 1 m forward from the fix.
    let ahead = odom * Se2::new(1.0, 0.0, 0.0);
    let r = f.step(ahead, &[], &objloc_pf::Appearance::None);
    let want = fix * Se2::new(1.0, 0.0, 0.0);
    assert!(
        r.estimate.pose.distance(&want) < 0.05,
        "{:?}",
        r.estimate.pose
    );
}

#[test]
fn a_prior_is_reproducible_and_a_bad_one_changes_nothing() {
    let (mut a, mut b) = (filter(9), filter(9));
    let fix = Se2::new(5.0, 5.0, 0.0);
    a.reset_around(Se2::IDENTITY, fix, [0.3, 0.3, 0.1]).unwrap();
    b.reset_around(Se2::IDENTITY, fix, [0.3, 0.3, 0.1]).unwrap();
    assert_eq!(a.particles(), b.particles());
    let before = a.particles().clone();
    for (pose, std) in [
        (Se2::new(f64::NAN, 0.0, 0.0), [0.1; 3]),
        (fix, [0.1, -0.1, 0.1]),
        (fix, [0.1, 0.1, f64::INFINITY]),
    ] {
        assert!(matches!(
            a.reset_around(Se2::IDENTITY, pose, std),
            Err(InitError::BadPrior(_))
        ));
    }
    assert_eq!(a.particles(), &before);
}
