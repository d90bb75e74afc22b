//! Eq. 4 with a detection's own covariance (`objloc_pf::detection_covariance`): an observation
//! uncertain along the robot's x axis forgives a particle displaced along that axis and not
//! one displaced across it; the covariance turns with each particle's heading; a covariance
//! wider than the index's radius still finds its object; zeros are Eq. 4 as printed, bit for bit.

use objloc_core::Se2;
use objloc_core::object_map::ObjectMap;
use objloc_pf::detection_covariance::NO_COVARIANCE;
use objloc_pf::landmark_index::LandmarkIndex;
use objloc_pf::landmark_likelihood::Appearance;
use objloc_pf::object_update::{
    ObjectUpdateConfig, update_weights, update_weights_with_covariances,
};
use objloc_pf::particles::Particles;

#[allow(dead_code)] // each test uses some of the shared scenes
mod common;

/// A 10 × 10 m map with one chair in the middle.
fn map() -> ObjectMap {
    common::map(&[(5.0, 5.0)], 10.0, 10.0)
}

/// The weights of `poses` after one observation `t` (robot frame) with covariance `c`.
fn weights(poses: &[Se2], t: [f64; 2], c: Option<[f64; 4]>) -> Vec<f64> {
    let cfg = ObjectUpdateConfig::default();
    let index = LandmarkIndex::new(&map(), cfg.gate_radius());
    let mut p = Particles::with_len(poses.len());
    for (j, pose) in poses.iter().enumerate() {
        p.set_pose(j, *pose);
    }
    p.reset_weights();
    let covs: Vec<[f64; 4]> = c.into_iter().collect();
    update_weights_with_covariances(&mut p, &index, &[t], &covs, &Appearance::None, &cfg);
    p.weight.clone()
}

#[test]
fn an_observation_uncertain_along_x_forgives_x_errors_not_y_errors() {
    // Seen 2 m ahead from (3, 5) facing +x; σ along the robot's x 0.6 m, across it 0.
    let c = [0.36, 0.0, 0.0, 0.0];
    let poses = [
        Se2::new(3.0, 5.0, 0.0),
        Se2::new(3.5, 5.0, 0.0), // 0.5 m along the ray
        Se2::new(3.0, 5.5, 0.0), // 0.5 m across it
    ];
    let w = weights(&poses, [2.0, 0.0], Some(c));
    assert!(w[1] / w[0] > 0.6, "along the ray: {w:?}");
    assert!(w[2] / w[0] < 0.01, "across the ray: {w:?}");
    // Without the covariance both displacements cost the same.
    let plain = weights(&poses, [2.0, 0.0], None);
    assert!((plain[1] - plain[2]).abs() < 1e-12 * plain[0], "{plain:?}");
    assert!(plain[1] / plain[0] < 1e-2);
}

#[test]
fn the_covariance_turns_with_the_particle() {
    // The same uncertain observation from a robot facing +y at (5, 3): the ray is now along
    // the world's y, so a y error is forgiven and an x error is not.
    let c = [0.36, 0.0, 0.0, 0.0];
    let h = std::f64::consts::FRAC_PI_2;
    let poses = [
        Se2::new(5.0, 3.0, h),
        Se2::new(5.0, 3.5, h),
        Se2::new(5.5, 3.0, h),
    ];
    let w = weights(&poses, [2.0, 0.0], Some(c));
    assert!(w[1] / w[0] > 0.6, "{w:?}");
    assert!(w[2] / w[0] < 0.01, "{w:?}");
}

#[test]
fn a_wide_covariance_reaches_beyond_the_index_radius() {
    // 2.5 m off: beyond σ_T's 6σ gate (0.9 m), inside the gate of σ = 1 m.
    let poses = [Se2::new(3.0, 5.0, 0.0), Se2::new(0.5, 5.0, 0.0)];
    let w = weights(&poses, [2.0, 0.0], Some([1.0, 0.0, 0.0, 1.0]));
    assert!(w[1] > 0.01 && w[0] > w[1], "{w:?}");
    // Without it, the far particle is impossible.
    let plain = weights(&poses, [2.0, 0.0], None);
    assert_eq!(plain[1], 0.0, "{plain:?}");
}

#[test]
fn zero_covariances_are_eq4_as_printed_bit_for_bit() {
    let cfg = ObjectUpdateConfig::default();
    let index = LandmarkIndex::new(&map(), cfg.gate_radius());
    let mut a = Particles::with_len(50);
    for j in 0..50 {
        let f = j as f64 / 50.0;
        a.set_pose(j, Se2::new(2.5 + f, 4.6 + 0.8 * f, 0.3 * f - 0.1));
    }
    a.reset_weights();
    let mut b = a.clone();
    let t = [[2.0, 0.1]];
    update_weights(&mut a, &index, &t, &Appearance::None, &cfg);
    update_weights_with_covariances(
        &mut b,
        &index,
        &t,
        &[NO_COVARIANCE],
        &Appearance::None,
        &cfg,
    );
    assert_eq!(a.weight, b.weight);
}
