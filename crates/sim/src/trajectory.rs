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
    let mut next = 1;
    // A robot that keeps circling a waypoint it cannot hit gives up on it after this many steps.
    let patience = 4 * (std::f64::consts::TAU / max_turn).ceil() as usize + 8;
    let mut steps_on_target = 0;
    while next < w.len() && poses.len() < MAX_STEPS {
        let (dx, dy) = (w[next][0] - pose.x, w[next][1] - pose.y);
        let dist = dx.hypot(dy);
        if dist < 0.5 * path.step_length || steps_on_target > patience {
            next += 1;
            steps_on_target = 0;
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
        steps_on_target += 1;
    }
    poses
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
    fn turns_are_bounded() {
        let p = PathSpec {
            waypoints: vec![[0.0, 0.0], [2.0, 0.0], [2.0, -2.0], [0.0, 0.0]],
            step_length: 0.2,
            max_turn_deg: 15.0,
            look_at: None,
        };
        let poses = follow_waypoints(&p);
        for pair in poses.windows(2) {
            assert!(pair[0].heading_error(&pair[1]) <= 15f64.to_radians() + 1e-9);
        }
        assert!(poses.len() < 200);
    }
}
