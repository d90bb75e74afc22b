//! The simulated object sensor: the objects inside the field of view and range, reported as
//! positions in the robot frame with Gaussian noise (σ_T = 0.15 m in GLSOR-3D), with optional
//! missed detections and clutter.

use crate::world::SensorSettings;
use objloc_core::Se2;
use objloc_core::angle::{angle_diff, wrap_2pi};
use objloc_core::dataset::{ObjectObservation, ObservationTruth};
use objloc_core::object_map::ObjectMap;
use objloc_core::odometry::standard_normal;
use rand::{Rng, RngExt};

/// True when a point at robot-frame `(x, y)` is inside the sensor's field of view and range.
#[must_use]
pub fn in_view(sensor: &SensorSettings, x: f64, y: f64) -> bool {
    let r = x.hypot(y);
    r >= sensor.min_range
        && r <= sensor.max_range
        && angle_diff(y.atan2(x), 0.0).abs() <= sensor.fov_deg.to_radians() / 2.0
}

/// The observations a robot at `pose` makes of `map`.
pub fn observe<R: Rng + ?Sized>(
    map: &ObjectMap,
    pose: &Se2,
    sensor: &SensorSettings,
    rng: &mut R,
) -> Vec<ObjectObservation> {
    let inv = pose.inverse();
    let mut out = Vec::new();
    for o in &map.objects {
        let [x, y] = inv.transform_point([o.x, o.y]);
        if !in_view(sensor, x, y) {
            continue;
        }
        if sensor.detection_probability < 1.0 && rng.random::<f64>() >= sensor.detection_probability
        {
            continue;
        }
        let noisy = [
            x + sensor.sigma_position * standard_normal(rng),
            y + sensor.sigma_position * standard_normal(rng),
        ];
        // Eq. 6 of GLSOR-3D: the direction from the object to the robot, in the object's frame.
        let view = wrap_2pi((pose.y - o.y).atan2(pose.x - o.x) - o.theta);
        out.push(ObjectObservation {
            position: noisy,
            class: None,
            descriptor: None,
            partial_view: None,
            covariance: None,
            ground_points: Vec::new(),
            truth: Some(ObservationTruth {
                object_id: Some(o.id),
                view_angle: Some(view),
            }),
        });
    }
    for _ in 0..poisson(sensor.clutter_per_frame, rng) {
        let half = sensor.fov_deg.to_radians() / 2.0;
        let bearing = (rng.random::<f64>() * 2.0 - 1.0) * half;
        // Uniform over the annular sector: r² uniform between the range limits.
        let (a, b) = (sensor.min_range.powi(2), sensor.max_range.powi(2));
        let r = (a + rng.random::<f64>() * (b - a)).sqrt();
        out.push(ObjectObservation {
            position: [r * bearing.cos(), r * bearing.sin()],
            class: None,
            descriptor: None,
            partial_view: None,
            covariance: None,
            ground_points: Vec::new(),
            truth: Some(ObservationTruth {
                object_id: None,
                view_angle: None,
            }),
        });
    }
    out
}

/// A Poisson draw by Knuth's product method (mean bounded by the world's validation).
fn poisson<R: Rng + ?Sized>(mean: f64, rng: &mut R) -> usize {
    if mean <= 0.0 {
        return 0;
    }
    let limit = (-mean).exp();
    let (mut k, mut p) = (0usize, rng.random::<f64>());
    while p > limit && k < 10_000 {
        k += 1;
        p *= rng.random::<f64>();
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::object_map::{Bounds, MAP_VERSION, MapObject};
    use objloc_core::rng::stream;

    fn map() -> ObjectMap {
        let obj = |id, x, y| MapObject {
            id,
            class: "c".into(),
            x,
            y,
            theta: 0.0,
            radius: None,
        };
        ObjectMap {
            version: MAP_VERSION,
            bounds: Bounds {
                min: [-10.0, -10.0],
                max: [10.0, 10.0],
            },
            free_space: None,
            objects: vec![
                obj(1, 2.0, 0.0),
                obj(2, 2.0, 2.0),
                obj(3, 0.2, 0.0),
                obj(4, 6.0, 0.0),
                obj(5, -2.0, 0.0),
            ],
        }
    }

    #[test]
    fn only_objects_in_the_field_of_view_are_seen() {
        let s = SensorSettings {
            sigma_position: 1e-9,
            ..SensorSettings::default()
        };
        let obs = observe(&map(), &Se2::IDENTITY, &s, &mut stream(1, &[]));
        let ids: Vec<_> = obs
            .iter()
            .map(|o| o.truth.as_ref().unwrap().object_id.unwrap())
            .collect();
        assert_eq!(ids, vec![1]);
        // Turned to face +y at (2, 0): object 2 is straight ahead, 2 m away.
        let obs = observe(
            &map(),
            &Se2::new(2.0, 0.0, std::f64::consts::FRAC_PI_2),
            &s,
            &mut stream(1, &[]),
        );
        assert_eq!(obs.len(), 1);
        assert!((obs[0].position[0] - 2.0).abs() < 1e-6 && obs[0].position[1].abs() < 1e-6);
        // Seen from (2, 0), object 2 at (2, 2) sees the robot straight below it: view angle 270°.
        let v = obs[0].truth.as_ref().unwrap().view_angle.unwrap();
        assert!((v - 1.5 * std::f64::consts::PI).abs() < 1e-9);
    }

    #[test]
    fn noise_has_the_configured_spread() {
        let s = SensorSettings::default();
        let mut rng = stream(2, &[]);
        let xs: Vec<f64> = (0..4000)
            .map(|_| observe(&map(), &Se2::IDENTITY, &s, &mut rng)[0].position[0] - 2.0)
            .collect();
        let sd = (xs.iter().map(|v| v * v).sum::<f64>() / xs.len() as f64).sqrt();
        assert!((sd - 0.15).abs() < 0.01, "{sd}");
    }

    #[test]
    fn clutter_arrives_at_the_configured_rate() {
        let s = SensorSettings {
            clutter_per_frame: 2.0,
            ..SensorSettings::default()
        };
        let mut rng = stream(3, &[]);
        let n: usize = (0..2000)
            .map(|_| observe(&map(), &Se2::new(0.0, 5.0, 0.0), &s, &mut rng).len())
            .sum();
        assert!((n as f64 / 2000.0 - 2.0).abs() < 0.1, "{n}");
    }
}
