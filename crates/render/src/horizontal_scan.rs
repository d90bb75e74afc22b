//! The hybrid-map paper's horizontal depth map: 360 one-degree bins at sensor height.
//!
//! Sec. 3.1.1 of the hybrid-map paper takes, for every degree around the robot, the depth at
//! the horizon line of a panning stereo camera; bins where stereo finds no texture are null.
//! Here the scene is sliced by the horizontal plane at sensor height (each triangle crossing
//! it gives a 2D segment) and every bin's ray is intersected with those segments exactly.
//! Bin `b` looks `b · 360°/bins` counter-clockwise from the robot's x axis; its value is the
//! horizontal range in metres (the paper uses millimetres), `None` beyond range, where
//! nothing is hit, or where the seeded textureless drop-out removed it.

use crate::scene::Scene;
use nalgebra::Point3;
use objloc_core::Se2;
use objloc_core::rng::{label, stream};
use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Sub-stream of [`label::SENSOR`] used for horizontal scans.
const SCAN_STREAM: u64 = 1;

/// How a horizontal scan is taken.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ScanConfig {
    /// Number of bins around the robot (360: one per degree).
    pub bins: u32,
    /// Height of the scan plane above the floor (metres).
    pub height: f64,
    /// Nearest range returned (metres).
    pub min_range: f64,
    /// Farthest range returned (metres).
    pub max_range: f64,
    /// Probability that a bin is null for lack of texture (0 = off).
    pub dropout: f64,
    /// Standard deviation of Gaussian range noise (metres; 0 = off).
    pub range_sigma: f64,
}

impl Default for ScanConfig {
    /// 360 bins at 0.8 m, 0.4–8 m, no drop-out, no noise.
    fn default() -> Self {
        ScanConfig {
            bins: 360,
            height: 0.8,
            min_range: 0.4,
            max_range: 8.0,
            dropout: 0.0,
            range_sigma: 0.0,
        }
    }
}

/// A horizontal depth map `Z = {z(θ)}` around the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HorizontalScan {
    /// Range per bin (metres), `None` where there is no data.
    pub ranges: Vec<Option<f64>>,
}

impl HorizontalScan {
    /// The direction of bin `b` in the robot frame (radians, counter-clockwise from x).
    #[must_use]
    pub fn angle(&self, b: usize) -> f64 {
        TAU * b as f64 / self.ranges.len() as f64
    }

    /// The scan points in the robot frame (x forward, y left), `None` for null bins.
    #[must_use]
    pub fn points(&self) -> Vec<Option<[f64; 2]>> {
        let angle = |b| self.angle(b);
        self.ranges
            .iter()
            .enumerate()
            .map(|(b, r)| r.map(|r| [r * angle(b).cos(), r * angle(b).sin()]))
            .collect()
    }

    /// The number of non-null bins.
    #[must_use]
    pub fn valid_count(&self) -> usize {
        self.ranges.iter().filter(|r| r.is_some()).count()
    }
}

/// Takes the horizontal scan of `scene` from the robot at `robot`, drop-out and noise drawn
/// from the seeded stream `(seed, SENSOR, 1)`.
#[must_use]
pub fn render_scan(scene: &Scene, robot: Se2, config: &ScanConfig, seed: u64) -> HorizontalScan {
    let bins = config.bins.max(1) as usize;
    let mut nearest = vec![f64::INFINITY; bins];
    let robot_from_world = crate::camera::floor_pose(robot, 0.0).inverse();
    let mut cast = |seg: [[f64; 2]; 2]| cast_segment(seg, &mut nearest);
    for (_, mesh) in scene.structure() {
        slice(
            &mesh.vertices,
            &mesh.triangles,
            &robot_from_world,
            config.height,
            &mut cast,
        );
    }
    for o in &scene.objects {
        slice(
            &o.mesh.vertices,
            &o.mesh.triangles,
            &(robot_from_world * o.pose),
            config.height,
            &mut cast,
        );
    }
    let mut rng = stream(seed, &[label::SENSOR, SCAN_STREAM]);
    let ranges = nearest
        .into_iter()
        .map(|r| {
            let dropped = config.dropout > 0.0 && rng.random::<f64>() < config.dropout;
            let noise = if config.range_sigma > 0.0 {
                config.range_sigma * rng.sample::<f64, _>(StandardNormal)
            } else {
                0.0
            };
            let r = r + noise;
            (!dropped && r >= config.min_range && r <= config.max_range).then_some(r)
        })
        .collect();
    HorizontalScan { ranges }
}

/// Cuts every triangle (moved by `pose` into the robot frame) with the plane z = `height`
/// and hands each 2D crossing segment to `emit`.
fn slice(
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
    pose: &nalgebra::Isometry3<f64>,
    height: f64,
    emit: &mut impl FnMut([[f64; 2]; 2]),
) {
    let moved: Vec<[f64; 3]> = vertices
        .iter()
        .map(|&v| (pose * Point3::from(v)).coords.into())
        .collect();
    for t in triangles {
        let p = t.map(|i| moved[i as usize]);
        // A vertex exactly on the plane counts as above, so shared edges cut consistently.
        let above = p.map(|q| q[2] >= height);
        if above[0] == above[1] && above[1] == above[2] {
            continue;
        }
        let mut cut = [[0.0; 2]; 2];
        let mut n = 0;
        for k in 0..3 {
            let (a, b) = (p[k], p[(k + 1) % 3]);
            if above[k] != above[(k + 1) % 3] && n < 2 {
                let s = (height - a[2]) / (b[2] - a[2]);
                cut[n] = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
                n += 1;
            }
        }
        emit(cut);
    }
}

/// Lowers `nearest[b]` to the distance at which bin `b`'s ray from the origin meets the
/// segment, for every bin whose direction the segment subtends.
fn cast_segment([p, q]: [[f64; 2]; 2], nearest: &mut [f64]) {
    let bins = nearest.len();
    let step = TAU / bins as f64;
    let (ap, aq) = (p[1].atan2(p[0]), q[1].atan2(q[0]));
    let sweep = objloc_core::angle::wrap_pi(aq - ap);
    // A segment through the robot (sweep ±π) has no defined side; the robot is inside it.
    if sweep.abs() > std::f64::consts::PI - 1e-12 {
        return;
    }
    let start = objloc_core::angle::wrap_2pi(if sweep >= 0.0 { ap } else { aq });
    let e = [q[0] - p[0], q[1] - p[1]];
    let cross_pe = p[0] * e[1] - p[1] * e[0];
    let first = (start / step).ceil() as usize;
    let last = ((start + sweep.abs()) / step).floor() as usize;
    for b in first..=last {
        let theta = b as f64 * step;
        let (s, c) = theta.sin_cos();
        let denom = c * e[1] - s * e[0];
        if denom.abs() < 1e-15 {
            continue;
        }
        let t = cross_pe / denom;
        let slot = &mut nearest[b % bins];
        if t > 0.0 && t < *slot {
            *slot = t;
        }
    }
}
