//! The kidnapped-robot experiment on a small configuration: it kidnaps, the filter recovers,
//! the flag rises, and the same seed gives the same figures.

use objloc_eval::kidnap::{KidnapConfig, run_kidnap};
use objloc_pf::FilterConfig;
use objloc_sim::World;

fn small(seed: u64) -> KidnapConfig {
    KidnapConfig {
        trials: 3,
        particles: 800,
        ..KidnapConfig::quick(seed)
    }
}

#[test]
fn kidnapped_runs_recover_and_raise_the_flag() {
    let world = World::default_world();
    let r = run_kidnap(
        &world,
        FilterConfig::default(),
        &small(3),
        None,
        &objloc_core::progress::Silent,
    )
    .unwrap();
    assert_eq!(r.trials, 3);
    assert!(r.kidnapped >= 2, "{r:?}");
    for t in r.runs.iter().filter(|t| t.kidnap_step.is_some()) {
        assert!(t.jump_m >= r.config.min_jump_m, "{t:?}");
        assert!(t.kidnap_step > t.converged_at, "{t:?}");
    }
    assert!(r.success_rate > 0.5, "{r:?}");
    assert!(r.detection_rate > 0.5, "{r:?}");
    assert!(r.median_steps_to_recover.is_some());
    assert!(r.false_alarm_rate < 0.2, "{r:?}");
    assert_eq!(
        r,
        run_kidnap(
            &world,
            FilterConfig::default(),
            &small(3),
            None,
            &objloc_core::progress::Silent
        )
        .unwrap()
    );
}

#[test]
fn without_recovery_the_filter_stays_lost_more_often() {
    let world = World::default_world();
    let with = run_kidnap(
        &world,
        FilterConfig::default(),
        &small(5),
        None,
        &objloc_core::progress::Silent,
    )
    .unwrap();
    let off = FilterConfig {
        recovery: None,
        ..FilterConfig::default()
    };
    let without = run_kidnap(&world, off, &small(5), None, &objloc_core::progress::Silent).unwrap();
    assert!(without.kidnapped > 0, "{without:?}");
    assert!(
        without.success_rate < with.success_rate,
        "with {} without {}",
        with.success_rate,
        without.success_rate
    );
}
