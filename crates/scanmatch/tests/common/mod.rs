//! A tiny ray caster for synthetic scans of polygonal rooms.

use objloc_core::Se2;
use objloc_scanmatch::Scan;

/// Wall segments of a 10 × 6 m room with a box, a pillar and a slanted wall: no symmetry.
pub fn room() -> Vec<[[f64; 2]; 2]> {
    let mut walls = polygon(&[
        [-5.0, -3.0],
        [5.0, -3.0],
        [5.0, 1.0],
        [3.5, 3.0],
        [-5.0, 3.0],
    ]);
    walls.extend(polygon(&[[1.5, 0.8], [2.5, 0.8], [2.5, 1.4], [1.5, 1.4]]));
    walls.extend(polygon(&[
        [-2.0, -1.5],
        [-1.7, -1.5],
        [-1.7, -1.2],
        [-2.0, -1.2],
    ]));
    walls
}

/// A 2 m wide, 20 m long corridor: nothing like [`room`].
pub fn corridor() -> Vec<[[f64; 2]; 2]> {
    polygon(&[[-10.0, -1.0], [10.0, -1.0], [10.0, 1.0], [-10.0, 1.0]])
}

fn polygon(v: &[[f64; 2]]) -> Vec<[[f64; 2]; 2]> {
    (0..v.len()).map(|k| [v[k], v[(k + 1) % v.len()]]).collect()
}

/// The scan seen from `pose`: `beams` beams over `fov_deg` centred ahead, points in the
/// sensor frame, deterministic range noise of amplitude `noise` metres.
pub fn scan(walls: &[[[f64; 2]; 2]], pose: Se2, beams: usize, fov_deg: f64, noise: f64) -> Scan {
    let points = (0..beams)
        .filter_map(|b| {
            let local = (-fov_deg / 2.0 + b as f64 * fov_deg / beams as f64).to_radians();
            let a = pose.theta + local;
            let (dx, dy) = (a.cos(), a.sin());
            let r = walls
                .iter()
                .filter_map(|w| hit([pose.x, pose.y], [dx, dy], w))
                .fold(f64::INFINITY, f64::min);
            let r = r + noise * ((b as f64 * 12.9898).sin() * 43758.5453).fract();
            (r.is_finite() && r < 30.0).then(|| [r * local.cos(), r * local.sin()])
        })
        .collect();
    Scan::new(points)
}

/// Distance along the ray `o + t·d` to segment `w`, if it hits.
fn hit(o: [f64; 2], d: [f64; 2], w: &[[f64; 2]; 2]) -> Option<f64> {
    let e = [w[1][0] - w[0][0], w[1][1] - w[0][1]];
    let den = d[0] * e[1] - d[1] * e[0];
    if den.abs() < 1e-12 {
        return None;
    }
    let f = [w[0][0] - o[0], w[0][1] - o[1]];
    let t = (f[0] * e[1] - f[1] * e[0]) / den;
    let u = (f[0] * d[1] - f[1] * d[0]) / den;
    (t > 1e-9 && (0.0..=1.0).contains(&u)).then_some(t)
}
