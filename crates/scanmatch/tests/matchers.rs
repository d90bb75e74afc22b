//! Every matcher recovers a known motion between two synthetic scans of one room.

mod common;

use objloc_core::Se2;
use objloc_core::rng::stream;
use objloc_scanmatch::benchmark::Method;
use objloc_scanmatch::{DepthMap360, ScanMatcher, SsmConfig, StochasticScanMatching};

/// (reference, current, truth): the robot moved 0.35 m and turned 12° between the scans.
fn pair(beams: usize, fov: f64) -> (objloc_scanmatch::Scan, objloc_scanmatch::Scan, Se2) {
    let (a, b) = (Se2::new(-0.5, 0.2, 0.3), Se2::new(-0.2, 0.4, 0.5));
    let walls = common::room();
    (
        common::scan(&walls, a, beams, fov, 0.01),
        common::scan(&walls, b, beams, fov, 0.01),
        a.between(&b),
    )
}

fn error(truth: &Se2, estimate: &Se2) -> (f64, f64) {
    let e = truth.between(estimate);
    (e.x.hypot(e.y), e.theta.abs().to_degrees())
}

#[test]
fn icps_recover_the_motion_from_a_moderate_start() {
    let (reference, current, truth) = pair(180, 180.0);
    let start = truth * Se2::new(0.15, -0.1, 8f64.to_radians());
    for method in [Method::IcpPointToPoint, Method::IcpPointToLine] {
        let r = method
            .matcher()
            .align(&reference, &current, start, &mut stream(1, &[1]));
        let (t, th) = error(&truth, &r.pose);
        assert!(
            t < 0.02 && th < 0.5,
            "{}: {t} m, {th}° ({r:?})",
            method.name()
        );
        assert!(
            r.converged && r.confidence > 0.8,
            "{}: {r:?}",
            method.name()
        );
    }
}

#[test]
fn global_matchers_recover_the_motion_from_a_table4_start() {
    let (reference, current, truth) = pair(180, 180.0);
    // 0.35 m / 0.3 m and 40° off: the corner of the Table 4 window.
    let start = truth * Se2::new(0.35, -0.3, 40f64.to_radians());
    for method in [Method::CorrelativeIcp, Method::SsmTunedIcp, Method::SsmIcp] {
        let r = method
            .matcher()
            .align(&reference, &current, start, &mut stream(1, &[2]));
        let (t, th) = error(&truth, &r.pose);
        assert!(
            t < 0.02 && th < 0.5,
            "{}: {t} m, {th}° ({r:?})",
            method.name()
        );
    }
    // Without the polish, the paper's SSM is within its own accuracy (Table 4: σ of tens of mm).
    for method in [Method::Ssm, Method::SsmTuned] {
        let r = method
            .matcher()
            .align(&reference, &current, start, &mut stream(1, &[3]));
        let (t, th) = error(&truth, &r.pose);
        assert!(
            t < 0.1 && th < 2.0,
            "{}: {t} m, {th}° ({r:?})",
            method.name()
        );
        assert!(r.confidence > 0.5, "{}: {r:?}", method.name());
    }
}

#[test]
fn ssm_on_full_360_bin_depth_maps() {
    let (reference, current, truth) = pair(360, 360.0);
    let (r, c) = (
        DepthMap360::from_points(&reference.points),
        DepthMap360::from_points(&current.points),
    );
    assert_eq!(r.valid_count(), 360);
    let ssm = StochasticScanMatching {
        config: SsmConfig::paper(),
    };
    let start = truth * Se2::new(-0.3, 0.3, -35f64.to_radians());
    let result = ssm.align_depth_maps(&r, &c, start, &mut stream(4, &[1]));
    let (t, th) = error(&truth, &result.pose);
    assert!(t < 0.1 && th < 2.0, "{t} m, {th}° ({result:?})");
    assert!(result.converged && ssm.accepts(&result), "{result:?}");
}

#[test]
fn ssm_confidence_is_low_on_mismatched_scans() {
    let (reference, _, _) = pair(360, 360.0);
    let other = common::scan(
        &common::corridor(),
        Se2::new(3.0, 0.2, 0.0),
        360,
        360.0,
        0.01,
    );
    let ssm = StochasticScanMatching {
        config: SsmConfig::paper(),
    };
    let r = ssm.align(&reference, &other, Se2::IDENTITY, &mut stream(5, &[1]));
    assert!(r.confidence < 0.5 && !ssm.accepts(&r), "{r:?}");
    let empty = ssm.align(
        &reference,
        &objloc_scanmatch::Scan::default(),
        Se2::IDENTITY,
        &mut stream(5, &[2]),
    );
    assert_eq!(empty.confidence, 0.0);
}

#[test]
fn ssm_is_reproducible_from_its_stream() {
    let (reference, current, truth) = pair(180, 180.0);
    let ssm = StochasticScanMatching {
        config: SsmConfig::tuned(),
    };
    let a = ssm.align(&reference, &current, truth, &mut stream(6, &[1]));
    let b = ssm.align(&reference, &current, truth, &mut stream(6, &[1]));
    assert_eq!(a, b);
}

#[test]
fn ssm_over_candidate_nodes_picks_the_right_node() {
    let walls = common::room();
    let node = Se2::new(-1.0, 0.0, 0.0);
    let robot = Se2::new(-0.6, 0.3, 0.4);
    let map = |walls: &[[[f64; 2]; 2]], pose| {
        DepthMap360::from_polyline(&common::scan(walls, pose, 360, 360.0, 0.01).points)
    };
    let (right, wrong, current) = (
        map(&walls, node),
        map(&common::corridor(), Se2::IDENTITY),
        map(&walls, robot),
    );
    let truth = node.between(&robot);
    let coarse = truth * Se2::new(0.2, -0.25, 20f64.to_radians());
    let ssm = StochasticScanMatching {
        config: SsmConfig::tuned(),
    };
    for order in [[0usize, 1], [1, 0]] {
        let nodes = [(&wrong, coarse), (&right, coarse)];
        let candidates = [nodes[order[0]], nodes[order[1]]];
        let m = ssm
            .align_candidates(&candidates, &current, &mut stream(8, &[1]))
            .unwrap();
        assert_eq!(m.node, order.iter().position(|&k| k == 1).unwrap(), "{m:?}");
        let (t, th) = error(&truth, &m.result.pose);
        assert!(
            t < 0.1 && th < 2.0 && ssm.accepts(&m.result),
            "{t} m {th}° {m:?}"
        );
    }
}
