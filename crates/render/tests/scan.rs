//! The horizontal scan against closed-form ranges in rectangular rooms.

use objloc_core::Se2;
use objloc_render::{ScanConfig, Scene, SceneObject, render_scan};
use std::f64::consts::TAU;
use std::sync::Arc;

/// The range from `(x, y)` along `phi` to the walls of the room `[-a, a] × [-b, b]`.
fn room_range(a: f64, b: f64, x: f64, y: f64, phi: f64) -> f64 {
    let (s, c) = phi.sin_cos();
    let tx = if c > 0.0 {
        (a - x) / c
    } else if c < 0.0 {
        (-a - x) / c
    } else {
        f64::INFINITY
    };
    let ty = if s > 0.0 {
        (b - y) / s
    } else if s < 0.0 {
        (-b - y) / s
    } else {
        f64::INFINITY
    };
    tx.min(ty)
}

#[test]
fn a_square_room_centred_on_the_robot_gives_the_analytic_ranges() {
    let a = 2.0;
    let scene = Scene::room(2.0 * a, 2.0 * a, 2.5);
    for theta in [0.0, 0.3, -2.0] {
        let scan = render_scan(&scene, Se2::new(0.0, 0.0, theta), &ScanConfig::default(), 1);
        assert_eq!(scan.ranges.len(), 360);
        for (bin, r) in scan.ranges.iter().enumerate() {
            let phi = theta + bin as f64 * TAU / 360.0;
            // The centred-square formula a / max(|cos φ|, |sin φ|).
            let expected = a / phi.cos().abs().max(phi.sin().abs());
            let r = r.expect("every bin sees a wall");
            assert!(
                (r - expected).abs() < 1e-9,
                "θ {theta} bin {bin}: {r} vs {expected}"
            );
        }
    }
}

#[test]
fn off_centre_in_a_rectangle_and_beyond_range() {
    let scene = Scene::room(10.0, 4.0, 2.5);
    let (x, y, theta) = (-1.5, 0.7, 1.0);
    let cfg = ScanConfig {
        max_range: 5.0,
        ..ScanConfig::default()
    };
    let scan = render_scan(&scene, Se2::new(x, y, theta), &cfg, 1);
    for (bin, r) in scan.ranges.iter().enumerate() {
        let expected = room_range(5.0, 2.0, x, y, theta + scan.angle(bin));
        match r {
            Some(r) => assert!((r - expected).abs() < 1e-9, "bin {bin}"),
            None => assert!(expected > 5.0, "bin {bin} missing at {expected} m"),
        }
    }
    assert!(scan.valid_count() < 360 && scan.valid_count() > 200);
    // Walls lower than the scan plane are not seen.
    let low = Scene::room(4.0, 4.0, 0.5);
    assert_eq!(
        render_scan(&low, Se2::IDENTITY, &ScanConfig::default(), 1).valid_count(),
        0
    );
}

#[test]
fn objects_are_cut_at_the_scan_height() {
    let mut scene = Scene::room(8.0, 8.0, 2.5);
    let bin = Arc::new(objloc_mesh::furniture::builtin("trash_round").unwrap());
    let table = Arc::new(objloc_mesh::furniture::builtin("table").unwrap());
    scene.add(SceneObject::on_floor(
        1,
        "trash",
        bin,
        Se2::new(2.0, 0.0, 0.0),
        0.0,
    ));
    scene.add(SceneObject::on_floor(
        2,
        "table",
        table,
        Se2::new(0.0, 2.0, 0.0),
        0.0,
    ));
    let at = |h: f64| {
        render_scan(
            &scene,
            Se2::IDENTITY,
            &ScanConfig {
                height: h,
                ..ScanConfig::default()
            },
            1,
        )
    };
    // The bin (radius 0.15, 0.35 tall): seen at 0.2 m, not at 0.8 m.
    assert!((at(0.2).ranges[0].unwrap() - 1.85).abs() < 1e-9);
    assert!((at(0.8).ranges[0].unwrap() - 4.0).abs() < 1e-9);
    // The table top (0.72–0.75 m, 0.8 deep, centred 2 m to the left): its edge at y = 1.6.
    assert!((at(0.73).ranges[90].unwrap() - 1.6).abs() < 1e-9);
    assert!((at(0.8).ranges[90].unwrap() - 4.0).abs() < 1e-9);
}

#[test]
fn textureless_drop_out_is_seeded_and_has_the_configured_rate() {
    let scene = Scene::room(4.0, 4.0, 2.5);
    let cfg = ScanConfig {
        dropout: 0.3,
        bins: 3600,
        ..ScanConfig::default()
    };
    let a = render_scan(&scene, Se2::IDENTITY, &cfg, 5);
    let b = render_scan(&scene, Se2::IDENTITY, &cfg, 5);
    let c = render_scan(&scene, Se2::IDENTITY, &cfg, 6);
    assert_eq!(a, b);
    assert_ne!(a, c);
    let dropped = 3600 - a.valid_count();
    // Binomial(3600, 0.3): mean 1080, sd 27.5.
    assert!((dropped as f64 - 1080.0).abs() < 110.0, "{dropped}");
}
