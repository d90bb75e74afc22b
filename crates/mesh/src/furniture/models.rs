//! The parametric models. Sizes follow common furniture (and the AWS small-house meshes).

use super::primitives::{block, cylinder, tilted_about_y, tube, turned};
use crate::trimesh::TriMesh;
use std::f64::consts::{FRAC_PI_2, TAU};

/// Sides of round parts: fine enough that a round bin looks round to a 640×480 camera.
const ROUND: u32 = 48;

/// Four square legs at (±x, ±y), from the floor to `top`.
fn legs(x: f64, y: f64, side: f64, top: f64) -> Vec<TriMesh> {
    [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .map(|(sx, sy)| block(sx * x, sy * y, 0.0, [side, side, top]))
        .to_vec()
}

pub(super) fn chair_a() -> TriMesh {
    let (depth, width, seat_top, height) = (0.47, 0.44, 0.47, 0.91);
    let leg = 0.035;
    let (lx, ly) = (depth / 2.0 - leg / 2.0, width / 2.0 - leg / 2.0);
    let mut parts = legs(lx, ly, leg, seat_top - 0.04);
    parts.push(block(0.0, 0.0, seat_top - 0.04, [depth, width, 0.04]));
    // Back posts continue the back legs; the backrest panel leans back 8°.
    for sy in [1.0, -1.0] {
        parts.push(block(-lx, sy * ly, seat_top, [leg, leg, height - seat_top]));
    }
    let panel_x = -lx + 0.03;
    let panel = block(panel_x, 0.0, 0.60, [0.02, width - 2.0 * leg, 0.28]);
    parts.push(tilted_about_y(&panel, -8f64.to_radians(), panel_x, 0.60));
    TriMesh::merged(&parts)
}

pub(super) fn chair_b() -> TriMesh {
    let mut parts = Vec::new();
    // Five-star base with casters: five-fold alone, but seat, back and arms break it.
    for k in 0..5 {
        let a = TAU * f64::from(k) / 5.0;
        parts.push(turned(&block(0.15, 0.0, 0.05, [0.30, 0.045, 0.03]), a));
        parts.push(cylinder(
            0.29 * a.cos(),
            0.29 * a.sin(),
            0.0,
            0.05,
            0.025,
            16,
        ));
    }
    parts.push(cylinder(0.0, 0.0, 0.05, 0.10, 0.05, 24));
    parts.push(cylinder(0.0, 0.0, 0.10, 0.42, 0.025, 24));
    parts.push(block(0.0, 0.0, 0.42, [0.48, 0.48, 0.07]));
    parts.push(block(-0.22, 0.0, 0.45, [0.04, 0.06, 0.15]));
    let back = block(-0.24, 0.0, 0.58, [0.05, 0.44, 0.42]);
    parts.push(tilted_about_y(&back, -10f64.to_radians(), -0.24, 0.58));
    for sy in [1.0, -1.0] {
        parts.push(block(-0.02, sy * 0.22, 0.49, [0.03, 0.03, 0.18]));
        parts.push(block(0.0, sy * 0.22, 0.67, [0.26, 0.07, 0.03]));
    }
    TriMesh::merged(&parts)
}

pub(super) fn sofa() -> TriMesh {
    let (depth, width) = (0.88, 1.90);
    let mut parts = Vec::new();
    for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        parts.push(cylinder(sx * 0.38, sy * 0.88, 0.0, 0.10, 0.03, 16));
    }
    parts.push(block(0.0, 0.0, 0.10, [depth, width, 0.30]));
    // Three seat cushions between the arms, a back, two arms.
    let arm = 0.18;
    let seat_w = (width - 2.0 * arm) / 3.0;
    for k in [-1.0, 0.0, 1.0] {
        parts.push(block(0.09, k * seat_w, 0.40, [0.62, seat_w - 0.01, 0.12]));
    }
    parts.push(block(-0.33, 0.0, 0.40, [0.22, width - 2.0 * arm, 0.45]));
    for sy in [1.0, -1.0] {
        parts.push(block(
            0.0,
            sy * (width - arm) / 2.0,
            0.40,
            [depth, arm, 0.25],
        ));
    }
    TriMesh::merged(&parts)
}

pub(super) fn trash_square() -> TriMesh {
    let (half, wall, height) = (0.14, 0.01, 0.34);
    let mut parts = vec![block(0.0, 0.0, 0.0, [2.0 * half, 2.0 * half, wall])];
    // Four walls in a pinwheel: each maps onto the next under a quarter turn, so the whole
    // can is exactly 4-fold symmetric.
    let side = block(
        half - wall / 2.0,
        -wall / 2.0,
        wall,
        [wall, 2.0 * half - wall, height - wall],
    );
    parts.extend((0..4).map(|k| turned(&side, f64::from(k) * FRAC_PI_2)));
    TriMesh::merged(&parts)
}

pub(super) fn trash_round() -> TriMesh {
    let (r, wall, height) = (0.15, 0.006, 0.35);
    let bottom = cylinder(0.0, 0.0, 0.0, 0.01, r, ROUND);
    let side = tube(0.0, 0.0, 0.01, height, r - wall, r, ROUND);
    TriMesh::merged([&bottom, &side])
}

pub(super) fn table() -> TriMesh {
    let (length, width, height, top) = (1.20, 0.80, 0.75, 0.03);
    let leg = 0.05;
    let mut parts = legs(length / 2.0 - 0.08, width / 2.0 - 0.08, leg, height - top);
    parts.push(block(0.0, 0.0, height - top, [length, width, top]));
    TriMesh::merged(&parts)
}

pub(super) fn robot() -> TriMesh {
    let parts = [
        cylinder(0.0, 0.0, 0.02, 0.32, 0.25, ROUND),
        // Drive wheels at the sides and a laser at the front break the base's symmetry.
        block(0.0, 0.22, 0.0, [0.16, 0.05, 0.10]),
        block(0.0, -0.22, 0.0, [0.16, 0.05, 0.10]),
        cylinder(0.20, 0.0, 0.32, 0.38, 0.04, 16),
        block(-0.06, 0.0, 0.32, [0.06, 0.06, 0.74]),
        block(-0.02, 0.0, 1.06, [0.14, 0.26, 0.12]),
        block(0.07, 0.0, 1.09, [0.04, 0.18, 0.05]),
    ];
    TriMesh::merged(&parts)
}
