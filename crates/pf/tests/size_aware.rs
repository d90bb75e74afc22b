//! Eq. 4 widened by each object's size (`LandmarkIndex::set_extent_variances`): a large object
//! seen a metre from its centre — its visible surface, not its centre — still supports the
//! true pose, while a small one's observation stays sharp; without extents the update is the
//! one it always was.

use objloc_core::Se2;
use objloc_core::object_map::{Bounds, MapObject, ObjectMap};
use objloc_pf::landmark_index::LandmarkIndex;
use objloc_pf::landmark_likelihood::Appearance;
use objloc_pf::object_update::{ObjectUpdateConfig, update_weights};
use objloc_pf::particles::Particles;

fn map() -> ObjectMap {
    let object = |id, class: &str, x, y| MapObject {
        id,
        class: class.into(),
        x,
        y,
        theta: 0.0,
        radius: None,
    };
    ObjectMap {
        version: 1,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [10.0, 10.0],
        },
        free_space: None,
        objects: vec![object(1, "sofa", 5.0, 5.0), object(2, "trash", 2.0, 8.0)],
    }
}

/// Weights of two particles after one observation `t` (robot frame): one at the true pose,
/// one 0.6 m beside it.
fn weights(index: &LandmarkIndex, t: [f64; 2]) -> [f64; 2] {
    let mut p = Particles::with_len(2);
    p.set_pose(0, Se2::new(3.0, 5.0, 0.0));
    p.set_pose(1, Se2::new(3.0, 5.6, 0.0));
    p.reset_weights();
    update_weights(
        &mut p,
        index,
        &[t],
        &Appearance::None,
        &ObjectUpdateConfig::default(),
    );
    [p.weight[0], p.weight[1]]
}

#[test]
fn a_large_object_seen_at_its_surface_still_supports_the_true_pose() {
    let cfg = ObjectUpdateConfig::default();
    // The sofa's front, 1 m nearer the robot than its centre: T̃ = (1, 0) from (3, 5).
    let seen = [1.0, 0.0];
    let plain = LandmarkIndex::new(&map(), cfg.gate_radius());
    // Classes sort as [sofa, trash]: the sofa's visible surface lies 0.9 m (RMS) from its
    // centre, the trash can's 5 cm.
    let mut sized = plain.clone();
    let extra = cfg.gate_sigmas * ((0.15f64.powi(2) + 0.81).sqrt() - 0.15);
    assert!(sized.set_extent_variances(Some(vec![0.81, 0.0025]), extra));
    // σ_T alone: the observation is 1 m from every object, beyond the 0.9 m gate: the update
    // leaves no particle possible and the weights are kept (degenerate).
    let w = weights(&plain, seen);
    assert_eq!(w[0], w[1], "{w:?}");
    // Widened by the sofa's size, both particles are possible, the true one more so.
    let w = weights(&sized, seen);
    assert!(w[0] > 0.0 && w[1] > 0.0, "{w:?}");
    assert!(w[0] > w[1], "{w:?}");
    // A small object keeps a sharp Eq. 4: the trash can seen where it stands separates the
    // particles as strongly as without extents.
    let trash = [-1.0, 3.0];
    let (a, b) = (weights(&plain, trash), weights(&sized, trash));
    assert!(a[0] / a[1] > 1e3 && b[0] / b[1] > 1e3, "{a:?} {b:?}");
}

#[test]
fn bad_extent_tables_are_refused() {
    let mut index = LandmarkIndex::new(&map(), 0.9);
    assert!(!index.set_extent_variances(Some(vec![0.1]), 0.0));
    assert!(!index.set_extent_variances(Some(vec![0.1, f64::NAN]), 0.0));
    assert!(!index.set_extent_variances(Some(vec![0.1, -1.0]), 0.0));
    assert!(!index.has_extents());
    assert!(index.set_extent_variances(Some(vec![0.1, 0.0]), 1.0));
    assert!(index.has_extents());
    assert!(index.set_extent_variances(None, 0.0));
    assert!(!index.has_extents());
}
