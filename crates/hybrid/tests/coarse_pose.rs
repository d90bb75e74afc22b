//! The SVD fit of Eq. 6–16 recovers known motions, RANSAC survives 30 % wrong matches.

use nalgebra::{Rotation3, Vector3};
use objloc_core::rng::stream;
use objloc_hybrid::coarse_pose::{CoarseConfig, CoarseFit, coarse_pose};
use objloc_hybrid::kabsch3d::fit_rigid_motion;
use objloc_hybrid::recognition::FeatureMatch;
use rand::RngExt;

fn cloud(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = stream(seed, &[1]);
    (0..n)
        .map(|_| {
            [
                4.0 * rng.random::<f64>() - 2.0,
                4.0 * rng.random::<f64>() - 2.0,
                1.5 * rng.random::<f64>(),
            ]
        })
        .collect()
}

#[test]
fn kabsch_recovers_a_known_3d_motion_and_its_eq16_angles() {
    let (tx, ty, tz) = (0.05f64, -0.08f64, 2.1f64);
    // Eq. 15–16 use R = Rz(θz)·Ry(θy)·Rx(θx).
    let r = Rotation3::from_euler_angles(tx, ty, tz);
    let q = Vector3::new(1.2, -0.7, 0.3);
    let p = cloud(20, 1);
    let v: Vec<[f64; 3]> = p
        .iter()
        .map(|x| (r * Vector3::from(*x) + q).into())
        .collect();
    let fit = fit_rigid_motion(&p, &v, None).expect("fits");
    assert!((fit.rotation - r.matrix()).norm() < 1e-9);
    assert!((fit.translation - q).norm() < 1e-9);
    let [ax, ay, az] = fit.euler_angles();
    assert!(
        (ax - tx).abs() < 1e-9 && (ay - ty).abs() < 1e-9 && (az - tz).abs() < 1e-9,
        "{ax} {ay} {az}"
    );
    // A mirrored cloud must still give a proper rotation (the det term of Eq. 13).
    let mirrored: Vec<[f64; 3]> = v.iter().map(|x| [x[0], -x[1], x[2]]).collect();
    let m = fit_rigid_motion(&p, &mirrored, None).expect("fits");
    assert!((m.rotation.determinant() - 1.0).abs() < 1e-9);
    assert!(fit_rigid_motion(&p[..2], &v[..2], None).is_none());
}

fn matches_with_outliers(outlier_fraction: f64) -> (Vec<FeatureMatch>, [f64; 3]) {
    let truth = [0.8, -1.1, 0.6];
    let r = Rotation3::from_euler_angles(0.0, 0.0, truth[2]);
    let t = Vector3::new(truth[0], truth[1], 0.0);
    let mut rng = stream(5, &[2]);
    let p = cloud(60, 2);
    let m = p
        .iter()
        .enumerate()
        .map(|(i, x)| {
            let mut v: [f64; 3] = (r * Vector3::from(*x) + t).into();
            if (i as f64) < outlier_fraction * 60.0 {
                v = [
                    6.0 * rng.random::<f64>() - 3.0,
                    6.0 * rng.random::<f64>() - 3.0,
                    2.0 * rng.random::<f64>(),
                ];
            } else {
                (0..3).for_each(|k| v[k] += 0.005 * (rng.random::<f64>() - 0.5));
            }
            FeatureMatch {
                observed: i,
                model: i,
                p: *x,
                v,
                sigma_m: 0.005,
            }
        })
        .collect();
    (m, truth)
}

#[test]
fn ransac_recovers_the_pose_with_30_percent_wrong_matches() {
    let (m, truth) = matches_with_outliers(0.3);
    for fit in [CoarseFit::Svd3d, CoarseFit::GroundPlane] {
        let cfg = CoarseConfig {
            fit,
            ..CoarseConfig::default()
        };
        let c = coarse_pose(&m, &cfg, &mut stream(1, &[3])).expect("a pose");
        assert!(
            (c.pose.x - truth[0]).abs() < 0.01 && (c.pose.y - truth[1]).abs() < 0.01,
            "{fit:?} {c:?}"
        );
        assert!((c.pose.theta - truth[2]).abs() < 0.01, "{fit:?} {c:?}");
        assert_eq!(c.inliers, 42, "{fit:?}: the 42 good matches and no outlier");
        assert!(c.z_m.abs() < 0.01 && c.theta_x.abs() < 0.01 && c.theta_y.abs() < 0.01);
    }
    // Plain least squares on all matches (no RANSAC) is far off: the test can fail.
    let p: Vec<[f64; 3]> = m.iter().map(|x| x.p).collect();
    let v: Vec<[f64; 3]> = m.iter().map(|x| x.v).collect();
    let ls = fit_rigid_motion(&p, &v, None).expect("fits");
    assert!((ls.translation.x - truth[0]).abs() + (ls.translation.y - truth[1]).abs() > 0.05);
}
