use super::*;
use crate::topology::edge_report;
use nalgebra::{Isometry3, Vector3};

/// True when every vertex of `mesh` turned by `angle` lands on some vertex of `mesh`.
fn maps_onto_itself(mesh: &TriMesh, angle: f64) -> bool {
    let turned = mesh.transformed(&Isometry3::rotation(Vector3::z() * angle));
    turned.vertices.iter().all(|p| {
        mesh.vertices
            .iter()
            .any(|q| (0..3).all(|i| (p[i] - q[i]).abs() < 1e-9))
    })
}

#[test]
fn every_builtin_is_closed_oriented_and_bottom_centred() {
    for name in builtin_names() {
        let m = builtin(name).unwrap();
        let report = edge_report(&m);
        assert!(report.is_closed_and_oriented(), "{name}: {report:?}");
        assert!(m.signed_volume() > 0.0, "{name} faces inwards");
        let b = m.bounding_box();
        assert!(b.min[2].abs() < 1e-12, "{name} does not stand on z = 0");
        assert!(
            b.center()[0].abs() < 1e-12 && b.center()[1].abs() < 1e-12,
            "{name} is off-centre"
        );
    }
    assert!(builtin("wardrobe").is_none());
}

#[test]
fn sizes_are_realistic() {
    let size = |n: &str| builtin(n).unwrap().bounding_box().size();
    let close = |a: [f64; 3], b: [f64; 3], tol: f64| (0..3).all(|i| (a[i] - b[i]).abs() < tol);
    assert!(
        close(size("chair_a"), [0.47, 0.44, 0.91], 0.03),
        "{:?}",
        size("chair_a")
    );
    assert!(close(size("trash_square"), [0.28, 0.28, 0.34], 1e-9));
    assert!(close(size("trash_round"), [0.30, 0.30, 0.35], 1e-9));
    assert!(close(size("table"), [1.20, 0.80, 0.75], 1e-9));
    assert!(close(size("sofa"), [0.88, 1.90, 0.85], 1e-9));
    let chair_b = size("chair_b");
    assert!(
        chair_b[2] > 0.95 && chair_b[2] < 1.05 && chair_b[0] < 0.7,
        "{chair_b:?}"
    );
    let robot = size("robot");
    assert!(
        robot[2] > 1.1 && robot[2] < 1.25 && (robot[0] - 0.5).abs() < 1e-9,
        "{robot:?}"
    );
}

#[test]
fn symmetry_orders_match_the_geometry() {
    use std::f64::consts::{FRAC_PI_2, PI, TAU};
    for info in CATALOG {
        let m = builtin(info.name).unwrap();
        match info.symmetry_order {
            1 => {
                assert!(
                    !maps_onto_itself(&m, PI),
                    "{} has a half-turn symmetry",
                    info.name
                );
                assert!(
                    !maps_onto_itself(&m, FRAC_PI_2),
                    "{} has a quarter-turn symmetry",
                    info.name
                );
            }
            0 => {
                // A polygonal cylinder of `ROUND` sides: symmetric under 2π/48, 15° and 90°.
                for a in [TAU / 48.0, 15f64.to_radians(), FRAC_PI_2] {
                    assert!(
                        maps_onto_itself(&m, a),
                        "{} not symmetric under {a}",
                        info.name
                    );
                }
            }
            k => {
                let a = TAU / f64::from(k);
                assert!(
                    maps_onto_itself(&m, a),
                    "{} not {k}-fold symmetric",
                    info.name
                );
                assert!(
                    !maps_onto_itself(&m, a / 2.0),
                    "{} is more than {k}-fold symmetric",
                    info.name
                );
            }
        }
    }
}

#[test]
fn the_square_bin_is_open_at_the_top() {
    // No triangle covers the centre of the opening at the rim height.
    let m = builtin("trash_square").unwrap();
    let top = m.bounding_box().max[2];
    let covers_centre = m.triangles.iter().enumerate().any(|(t, _)| {
        let c = m.corners(t);
        c.iter().all(|p| (p[2] - top).abs() < 1e-9)
            && c.iter().any(|p| p[0].abs() < 0.1 && p[1].abs() < 0.1)
    });
    assert!(!covers_centre);
    // And its inside is hollow: the enclosed volume is that of the walls and bottom only.
    let walls = 4.0 * 0.01 * 0.27 * 0.33 + 0.28 * 0.28 * 0.01;
    assert!(
        (m.signed_volume() - walls).abs() < 1e-9,
        "{}",
        m.signed_volume()
    );
}
