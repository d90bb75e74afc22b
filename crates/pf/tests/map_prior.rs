//! The map prior ([`FilterConfig::outside_free_space`]): particles that odometry carries where
//! the robot cannot stand lose their weight.

use objloc_core::Se2;
use objloc_core::object_map::ObjectMap;
use objloc_pf::{Appearance, FilterConfig, ParticleFilter};

#[allow(dead_code)] // each test uses some of the shared scenes
mod common;

/// A 10 × 10 m room with a 2 m-radius object in the middle.
fn room() -> ObjectMap {
    let mut m = common::map(&[(5.0, 5.0)], 10.0, 10.0);
    m.objects[0].radius = Some(2.0);
    m
}

/// The weights after one step 1 m forward that sees nothing, and which particles stand inside
/// the object or outside the room.
fn after_a_step(factor: f64) -> (Vec<f64>, Vec<bool>) {
    let cfg = FilterConfig {
        particles: 3000,
        outside_free_space: factor,
        recovery: None,
        ..FilterConfig::default()
    };
    let mut f = ParticleFilter::new(&room(), cfg, 5).unwrap();
    f.step(Se2::IDENTITY, &[], &Appearance::None);
    let r = f.step(Se2::new(1.0, 0.0, 0.0), &[], &Appearance::None);
    assert!(
        !r.resampled,
        "the test reads the weights before any resampling"
    );
    let p = f.particles();
    let blocked = (0..p.len())
        .map(|j| {
            let (x, y) = (p.x[j], p.y[j]);
            (x - 5.0).hypot(y - 5.0) <= 2.0
                || !(0.0..=10.0).contains(&x)
                || !(0.0..=10.0).contains(&y)
        })
        .collect();
    (p.weight.clone(), blocked)
}

#[test]
fn particles_carried_into_an_object_or_out_of_the_map_lose_their_weight() {
    let (w, blocked) = after_a_step(0.0);
    let n = blocked.iter().filter(|&&b| b).count();
    assert!(n > 50 && n < 1500, "{n} particles blocked");
    let free_weight = 1.0 / (w.len() - n) as f64;
    for (w, b) in w.iter().zip(&blocked) {
        if *b {
            assert_eq!(*w, 0.0);
        } else {
            assert!((w - free_weight).abs() < 1e-12, "{w} vs {free_weight}");
        }
    }
    // Off (the default): every particle keeps its weight.
    let (w, _) = after_a_step(1.0);
    assert!(w.iter().all(|v| (v - w[0]).abs() < 1e-15));
    assert_eq!(FilterConfig::default().outside_free_space, 1.0);
}
