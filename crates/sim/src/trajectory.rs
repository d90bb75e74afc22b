//! The robot's true path: follow the waypoints at a fixed step length, turning at most
//! `max_turn_deg` per step, like a differential-drive robot steering towards each waypoint.

use crate::world::PathSpec;
use objloc_core::Se2;
use objloc_core::angle::angle_diff;

/// At most this many steps, so a path that cannot reach its waypoints still ends.
pub const MAX_STEPS: usize = 100_000;

/// The ground-truth poses, one per step, starting at the first waypoint facing the second.
#[must_use]
pub fn follow_waypoints(path: &PathSpec) -> Vec<Se2> {
    trace_waypoints(path).poses
}

/// The poses of [`follow_waypoints`] with, for each, the path segment (leg) it was driven on.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// One pose per step.
    pub poses: Vec<Se2>,
    /// `legs[i] = k`: pose `i` was reached driving from waypoint `k` towards waypoint `k + 1`
    /// (0 for the start pose).
    pub legs: Vec<usize>,
    /// Waypoints the robot gave up on after circling them (it could not turn tightly enough).
    pub abandoned: Vec<usize>,
}

/// [`follow_waypoints`], traced: which leg each pose belongs to and which waypoints were
/// abandoned.
#[must_use]
pub fn trace_waypoints(path: &PathSpec) -> Trace {
    let w = &path.waypoints;
    let max_turn = path.max_turn_deg.to_radians();
    let face =
        |x: f64, y: f64, travel: f64| path.look_at.map_or(travel, |t| (t[1] - y).atan2(t[0] - x));
    let heading = face(
        w[0][0],
        w[0][1],
        (w[1][1] - w[0][1]).atan2(w[1][0] - w[0][0]),
    );
    let mut pose = Se2::new(w[0][0], w[0][1], heading);
    let mut poses = vec![pose];
    let mut legs = vec![0];
    let mut abandoned = Vec::new();
    let mut next = 1;
    // A robot that keeps circling a waypoint it cannot hit gives up on it after this many steps
    // beyond the ones the leg's length needs (a long straight leg is not circling).
    let circle = 4 * (std::f64::consts::TAU / max_turn).ceil() as usize + 8;
    let leg_steps = |from: &Se2, to: [f64; 2]| {
        ((to[0] - from.x).hypot(to[1] - from.y) / path.step_length).ceil() as usize
    };
    let mut patience = circle + leg_steps(&pose, w[1]);
    let mut steps_on_target = 0;
    while next < w.len() && poses.len() < MAX_STEPS {
        let (dx, dy) = (w[next][0] - pose.x, w[next][1] - pose.y);
        let dist = dx.hypot(dy);
        if dist < 0.5 * path.step_length || steps_on_target > patience {
            if dist >= 0.5 * path.step_length {
                abandoned.push(next);
            }
            next += 1;
            steps_on_target = 0;
            if next < w.len() {
                patience = circle + leg_steps(&pose, w[next]);
            }
            continue;
        }
        let forward = path.step_length.min(dist);
        pose = match path.look_at {
            // Sideways motion straight to the waypoint, turning to keep the target in view.
            Some(_) => {
                let (x, y) = (pose.x + forward * dx / dist, pose.y + forward * dy / dist);
                let turn = angle_diff(face(x, y, 0.0), pose.theta).clamp(-max_turn, max_turn);
                Se2::new(x, y, pose.theta + turn)
            }
            None => {
                let turn = angle_diff(dy.atan2(dx), pose.theta).clamp(-max_turn, max_turn);
                let heading = pose.theta + turn;
                Se2::new(
                    pose.x + forward * heading.cos(),
                    pose.y + forward * heading.sin(),
                    heading,
                )
            }
        };
        poses.push(pose);
        legs.push(next - 1);
        steps_on_target += 1;
    }
    Trace {
        poses,
        legs,
        abandoned,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_straight_path_has_even_steps_and_reaches_its_end() {
        let p = PathSpec {
            waypoints: vec![[0.0, 0.0], [3.0, 0.0]],
            step_length: 0.5,
            max_turn_deg: 20.0,
            look_at: None,
            jitter: 0.0,
            reversible: false,
        };
        let poses = follow_waypoints(&p);
        assert_eq!(poses.len(), 7);
        for pair in poses.windows(2) {
            assert!((pair[0].distance(&pair[1]) - 0.5).abs() < 1e-12);
        }
        assert!(poses.last().unwrap().distance(&Se2::new(3.0, 0.0, 0.0)) < 1e-9);
    }

    #[test]
    fn look_at_keeps_the_target_ahead() {
        let p = PathSpec {
            waypoints: vec![[2.0, 0.0], [0.0, 2.0], [-2.0, 0.0]],
            step_length: 0.2,
            max_turn_deg: 30.0,
            look_at: Some([0.0, 0.0]),
            jitter: 0.0,
            reversible: false,
        };
        for pose in follow_waypoints(&p) {
            let bearing = angle_diff((-pose.y).atan2(-pose.x), pose.theta);
            assert!(
                bearing.abs() < 1e-9,
                "target at {bearing} rad from {pose:?}"
            );
        }
    }

    #[test]
    fn a_long_leg_at_a_high_turn_rate_is_driven_to_its_end() {
        // 30 m at 0.2 m per step is 150 steps, far more than the circling patience at 90°
        // (24 steps): the robot must not give the waypoint up half way.
        let p = PathSpec {
            waypoints: vec![[0.0, 0.0], [30.0, 0.0]],
            step_length: 0.2,
            max_turn_deg: 90.0,
            look_at: None,
            jitter: 0.0,
            reversible: false,
        };
        let t = trace_waypoints(&p);
        assert!(t.abandoned.is_empty());
        assert!(t.poses.last().unwrap().distance(&Se2::new(30.0, 0.0, 0.0)) < 1e-9);
    }

    #[test]
    fn turns_are_bounded() {
        let p = PathSpec {
            waypoints: vec![[0.0, 0.0], [2.0, 0.0], [2.0, -2.0], [0.0, 0.0]],
            step_length: 0.2,
            max_turn_deg: 15.0,
            look_at: None,
            jitter: 0.0,
            reversible: false,
        };
        let poses = follow_waypoints(&p);
        for pair in poses.windows(2) {
            assert!(pair[0].heading_error(&pair[1]) <= 15f64.to_radians() + 1e-9);
        }
        assert!(poses.len() < 200);
    }
}
