//! A dense uniform start ([`FilterConfig::start_density`]) and augmented MCL driven by a
//! scan's evidence ([`ParticleFilter::step_scan`]).

use objloc_core::Se2;
use objloc_core::object_map::{Bounds, ObjectMap};
use objloc_pf::object_update::apply_log_likelihoods;
use objloc_pf::{FilterConfig, ParticleFilter, Particles, RecoveryConfig};

/// A 20 × 10 m empty room (200 m²).
fn room() -> ObjectMap {
    ObjectMap {
        version: 1,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [20.0, 10.0],
        },
        free_space: None,
        objects: Vec::new(),
    }
}

/// A "scan" of 30 beams whose likelihood peaks sharply at `at` (σ 0.1 m and 3° per beam).
fn weigh_at(
    at: Se2,
) -> impl Fn(&mut Particles) -> (objloc_pf::object_update::UpdateOutcome, usize) {
    move |p: &mut Particles| {
        let log_l: Vec<f64> = (0..p.len())
            .map(|j| {
                let d = p.pose(j).between(&at);
                let e = (d.x * d.x + d.y * d.y) / (2.0 * 0.01)
                    + objloc_core::angle::wrap_pi(d.theta).powi(2) / (2.0 * 0.05f64.powi(2));
                -30.0 * e.min(50.0)
            })
            .collect();
        (apply_log_likelihoods(p, &log_l), 30)
    }
}

fn near(p: &Particles, at: Se2) -> usize {
    (0..p.len())
        .filter(|&j| {
            let d = p.pose(j).between(&at);
            d.x.hypot(d.y) < 0.3 && objloc_core::angle::wrap_pi(d.theta).abs() < 0.1
        })
        .count()
}

#[test]
fn a_dense_start_draws_density_times_area_and_keeps_j_after_the_first_step() {
    let cfg = FilterConfig {
        particles: 500,
        start_density: Some(100.0),
        ..FilterConfig::default()
    };
    let mut pf = ParticleFilter::new(&room(), cfg, 3).unwrap();
    assert_eq!(pf.particles().len(), 20_000);
    let truth = Se2::new(12.3, 4.4, 0.8);
    let r = pf.step_scan(Se2::default(), weigh_at(truth));
    assert!(r.resampled);
    assert_eq!(pf.particles().len(), 500);
    // A sparse density never starts below J.
    let sparse = FilterConfig {
        start_density: Some(1.0),
        ..cfg
    };
    assert_eq!(
        ParticleFilter::new(&room(), sparse, 3)
            .unwrap()
            .particles()
            .len(),
        500
    );
    // Same seed, same particles.
    let again = ParticleFilter::new(&room(), cfg, 3).unwrap();
    assert_eq!(
        again.particles().x,
        ParticleFilter::new(&room(), cfg, 3).unwrap().particles().x
    );
}

/// After a kidnapping the scan's evidence drops, and recovery injects particles where the scan
/// fits (the dense candidates' importance sampling): they land at the new pose, where without
/// recovery no particle gets to.
#[test]
fn scan_recovery_puts_injected_particles_where_the_scan_fits() {
    let (a, b) = (Se2::new(4.0, 3.0, 0.2), Se2::new(15.0, 7.0, -2.0));
    let run = |recovery: bool| {
        let cfg = FilterConfig {
            particles: 1000,
            start_density: Some(1000.0),
            recovery: recovery.then_some(RecoveryConfig {
                alpha_slow: 0.001,
                alpha_fast: 0.1,
                from_scans: true,
                ..RecoveryConfig::default()
            }),
            ..FilterConfig::default()
        };
        let mut pf = ParticleFilter::new(&room(), cfg, 5).unwrap();
        for _ in 0..15 {
            pf.step_scan(Se2::default(), weigh_at(a));
        }
        let before = near(pf.particles(), b);
        let mut injected = 0;
        for _ in 0..5 {
            injected += pf.step_scan(Se2::default(), weigh_at(b)).injected;
        }
        (
            before,
            injected,
            near(pf.particles(), b),
            pf.particles().len(),
        )
    };
    let (before, injected, after, len) = run(true);
    assert_eq!((before, len), (0, 1000));
    assert!(injected > 0);
    assert!(after > 500, "{after} of 1000 particles near the new pose");
    assert_eq!(run(false), (0, 0, 0, 1000));
}
