//! A whole simulated run: ground truth along the path, noisy odometry from the odometry motion
//! model, and object observations at every step, packed as a [`Dataset`].

use crate::object_sensor::observe;
use crate::trajectory::follow_waypoints;
use crate::world::World;
use objloc_core::Se2;
use objloc_core::dataset::{DATASET_VERSION, Dataset, DatasetMeta, Frame};
use objloc_core::odometry::OdometryIncrement;
use objloc_core::rng::{label, stream};
use objloc_core::tum::StampedPose;

/// Seconds between steps in the simulated time stamps.
pub const STEP_SECONDS: f64 = 1.0;

/// Why a world cannot be simulated.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    /// The world names a map file that was not loaded (use `World::load`).
    #[error("world `{0}` has no map loaded")]
    NoMap(String),
}

/// Simulates `world` with `seed`. Odometry starts at the identity: only its increments carry
/// information, exactly as with a real robot's wheel odometry.
pub fn simulate(world: &World, seed: u64) -> Result<Dataset, SimulateError> {
    let map = world
        .object_map()
        .ok_or_else(|| SimulateError::NoMap(world.name.clone()))?
        .clone();
    // The seed may vary the path itself (`path.jitter`, `path.reversible`).
    let truth = follow_waypoints(&world.path.for_seed(seed));
    let mut odom = Se2::IDENTITY;
    let mut odometry = Vec::with_capacity(truth.len());
    let mut frames = Vec::with_capacity(truth.len());
    for (t, pose) in truth.iter().enumerate() {
        let stamp = t as f64 * STEP_SECONDS;
        if t > 0 {
            let mut rng = stream(seed, &[label::SIM_ODOMETRY, t as u64]);
            odom = OdometryIncrement::between(&truth[t - 1], pose)
                .sample(&world.odometry, &mut rng)
                .apply(&odom);
        }
        odometry.push(StampedPose { stamp, pose: odom });
        let mut rng = stream(seed, &[label::SIM_OBSERVATION, t as u64]);
        frames.push(Frame {
            stamp,
            objects: observe(&map, pose, &world.sensor, &mut rng),
        });
    }
    let ground_truth = truth
        .iter()
        .enumerate()
        .map(|(t, &pose)| StampedPose {
            stamp: t as f64 * STEP_SECONDS,
            pose,
        })
        .collect();
    Ok(Dataset {
        meta: DatasetMeta {
            version: DATASET_VERSION,
            name: world.name.clone(),
            sensor: world.sensor.spec(),
            source: format!("objloc simulate --world {} --seed {seed}", world.name),
        },
        map,
        odometry,
        ground_truth: Some(ground_truth),
        frames,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_dataset_other_seed_other_noise() {
        let w = World::default_world();
        let a = simulate(&w, 4).unwrap();
        assert_eq!(a, simulate(&w, 4).unwrap());
        let b = simulate(&w, 5).unwrap();
        assert_eq!(a.ground_truth, b.ground_truth);
        assert_ne!(a.odometry, b.odometry);
    }

    #[test]
    fn odometry_increments_track_the_truth() {
        let w = World::default_world();
        let ds = simulate(&w, 1).unwrap();
        let gt = ds.ground_truth.as_ref().unwrap();
        let mut worst: f64 = 0.0;
        for t in 1..ds.len() {
            let true_inc = gt[t - 1].pose.between(&gt[t].pose);
            let odo_inc = ds.odometry[t - 1].pose.between(&ds.odometry[t].pose);
            worst = worst.max(true_inc.distance(&odo_inc));
        }
        // Per-step error of a 0.3 m step with α3 = 0.005: σ ≈ 2 cm; 20 cm would be 10σ.
        assert!(worst > 0.0 && worst < 0.2, "{worst}");
        assert!(ds.frames.iter().filter(|f| !f.objects.is_empty()).count() > ds.len() / 2);
    }

    #[test]
    fn the_dataset_round_trips_through_disk() {
        let ds = simulate(&World::default_world(), 2).unwrap();
        let dir = tempfile::tempdir().unwrap();
        ds.save(dir.path()).unwrap();
        let back = Dataset::load(dir.path()).unwrap();
        assert_eq!(back.frames, ds.frames);
        assert_eq!(back.len(), ds.len());
    }
}
