//! Property tests of the rigid fits (Eq. 8–14 of the hybrid-map paper): the SVD fit recovers a
//! random SE(3) motion from noiseless pairs, is invariant to the order of the pairs, respects
//! the group laws (the fit of the inverse pairs is the inverse motion, fits compose), and the
//! planar fit of scanmatch recovers a random SE(2) motion.

use nalgebra::{Matrix3, Rotation3, Vector3};
use objloc_core::Se2;
use objloc_hybrid::kabsch3d::{RigidMotion, fit_rigid_motion};
use objloc_scanmatch::kabsch::rigid_motion;
use proptest::prelude::*;

fn motion() -> impl Strategy<Value = RigidMotion> {
    (
        prop::array::uniform3(-3.0..3.0f64),
        prop::array::uniform3(-5.0..5.0f64),
    )
        .prop_map(|(axis_angle, t)| RigidMotion {
            rotation: *Rotation3::new(Vector3::from(axis_angle)).matrix(),
            translation: Vector3::from(t),
        })
}

/// At least four points, not all on a line or in a plane (a random cloud almost never is).
fn cloud() -> impl Strategy<Value = Vec<[f64; 3]>> {
    prop::collection::vec(prop::array::uniform3(-2.0..2.0f64), 4..20).prop_filter(
        "spread in 3D",
        |p| {
            let n = p.len() as f64;
            let c: Vector3<f64> = p.iter().map(|q| Vector3::from(*q)).sum::<Vector3<f64>>() / n;
            let mut s = Matrix3::zeros();
            for q in p {
                let d = Vector3::from(*q) - c;
                s += d * d.transpose();
            }
            s.symmetric_eigenvalues().min() > 0.05 * n
        },
    )
}

fn close(a: &RigidMotion, b: &RigidMotion) -> bool {
    (a.rotation - b.rotation).amax() < 1e-8 && (a.translation - b.translation).amax() < 1e-8
}

fn apply_all(m: &RigidMotion, p: &[[f64; 3]]) -> Vec<[f64; 3]> {
    p.iter().map(|q| m.apply(*q)).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn the_fit_recovers_a_random_rigid_motion(m in motion(), p in cloud()) {
        let v = apply_all(&m, &p);
        let fit = fit_rigid_motion(&p, &v, None).expect("enough pairs");
        prop_assert!(close(&fit, &m), "{fit:?} vs {m:?}");
        prop_assert!((fit.rotation.determinant() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn the_fit_ignores_the_order_of_the_pairs(m in motion(), p in cloud(), shift in 1usize..20) {
        let v = apply_all(&m, &p);
        let k = shift % p.len();
        let (mut p2, mut v2) = (p.clone(), v.clone());
        p2.rotate_left(k);
        v2.rotate_left(k);
        p2.swap(0, p.len() - 1);
        v2.swap(0, p.len() - 1);
        let a = fit_rigid_motion(&p, &v, None).unwrap();
        let b = fit_rigid_motion(&p2, &v2, None).unwrap();
        prop_assert!(close(&a, &b), "{a:?} vs {b:?}");
    }

    #[test]
    fn inverse_and_composition_laws_hold(m in motion(), n in motion(), p in cloud()) {
        let v = apply_all(&m, &p);
        let w = apply_all(&n, &v);
        let inverse = fit_rigid_motion(&v, &p, None).unwrap();
        let want_inv = RigidMotion {
            rotation: m.rotation.transpose(),
            translation: -(m.rotation.transpose() * m.translation),
        };
        prop_assert!(close(&inverse, &want_inv), "{inverse:?} vs {want_inv:?}");
        let composed = fit_rigid_motion(&p, &w, None).unwrap();
        let want = RigidMotion {
            rotation: n.rotation * m.rotation,
            translation: n.rotation * m.translation + n.translation,
        };
        prop_assert!(close(&composed, &want), "{composed:?} vs {want:?}");
    }

    #[test]
    fn the_planar_fit_recovers_a_random_se2_motion(
        x in -5.0..5.0f64, y in -5.0..5.0f64, theta in -3.1..3.1f64,
        pts in prop::collection::vec(prop::array::uniform2(-3.0..3.0f64), 3..15),
    ) {
        let spread = pts.iter().map(|p| (p[0] - pts[0][0]).hypot(p[1] - pts[0][1])).fold(0.0, f64::max);
        prop_assume!(spread > 0.5);
        let t = Se2::new(x, y, theta);
        let pairs: Vec<_> = pts.iter().map(|p| (*p, t.transform_point(*p))).collect();
        let fit = rigid_motion(&pairs).expect("non-degenerate");
        prop_assert!(fit.distance(&t) < 1e-9 && fit.heading_error(&t) < 1e-9, "{fit:?} vs {t:?}");
        let mut reversed = pairs.clone();
        reversed.reverse();
        let again = rigid_motion(&reversed).unwrap();
        prop_assert!(again.distance(&fit) < 1e-9 && again.heading_error(&fit) < 1e-9);
    }
}
