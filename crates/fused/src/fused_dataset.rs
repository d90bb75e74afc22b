//! A run of the fused experiment: GLSOR-3D's depth-camera dataset of a world (partial views
//! and PVHK descriptors of the furniture, walls occluding) plus, at every step, the horizontal
//! depth scan of the same scene from the true pose (furniture included: the map knows only the
//! walls, so chair legs and sofas are the scan model's unexpected obstacles).

use crate::FusedError;
use crate::fused_world::FusedWorld;
use objloc_core::dataset::Dataset;
use objloc_core::planar_scan::PlanarScan;
use objloc_glsor3d::{DepthSimConfig, simulate_depth};
use objloc_render::{ScanConfig, render_scan};
use objloc_sim::scene3d::build_scene;
use rayon::prelude::*;

/// How a run is simulated.
#[derive(Debug, Clone)]
pub struct RunSimConfig {
    /// The depth camera of the object observations.
    pub depth: DepthSimConfig,
    /// The horizontal scanner.
    pub scan: ScanConfig,
}

impl Default for RunSimConfig {
    /// GLSOR-3D experiment's hand-held camera (1.2 m, tilted 0.35 rad down, 320×240) and a
    /// 360-bin scanner at 0.3 m (a base laser's height), 0.1–8 m, σ = 2 cm, 5 % drop-outs.
    fn default() -> Self {
        RunSimConfig {
            depth: DepthSimConfig {
                camera_height: 1.2,
                camera_tilt: 0.35,
                ..DepthSimConfig::default()
            },
            scan: ScanConfig {
                bins: 360,
                height: 0.3,
                min_range: 0.1,
                max_range: 8.0,
                dropout: 0.05,
                range_sigma: 0.02,
            },
        }
    }
}

/// One simulated run.
#[derive(Debug, Clone)]
pub struct FusedRun {
    /// Odometry, object observations with descriptors, ground truth.
    pub dataset: Dataset,
    /// The scan of every step, taken at the robot's origin (a full circle of bins).
    pub scans: Vec<PlanarScan>,
}

impl FusedRun {
    /// Keeps the first `n` steps.
    pub fn truncate(&mut self, n: usize) {
        let ds = &mut self.dataset;
        ds.frames.truncate(n);
        ds.odometry.truncate(n);
        if let Some(g) = &mut ds.ground_truth {
            g.truncate(n);
        }
        self.scans.truncate(n);
    }
}

/// Simulates path `k` of `world` with `seed`.
pub fn simulate_run(
    world: &FusedWorld,
    k: usize,
    cfg: &RunSimConfig,
    seed: u64,
) -> Result<FusedRun, FusedError> {
    let sim = world.sim_world(k);
    let dataset = simulate_depth(&sim, &cfg.depth, seed)?;
    let scene = build_scene(&sim, &sim.base_dir)?;
    let truth: Vec<objloc_core::Se2> = dataset
        .ground_truth
        .as_ref()
        .map(|g| g.iter().map(|p| p.pose).collect())
        .unwrap_or_default();
    let scans = truth
        .par_iter()
        .enumerate()
        .map(|(t, pose)| {
            // Its own stream per step: the scan noise must not repeat from step to step.
            let s = objloc_core::rng::splitmix64(seed ^ (t as u64).wrapping_mul(0x9E37));
            PlanarScan::full_circle(
                &render_scan(&scene, *pose, &cfg.scan, s).ranges,
                cfg.scan.max_range,
            )
        })
        .collect();
    Ok(FusedRun { dataset, scans })
}
