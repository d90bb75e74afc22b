//! Errors of an estimated trajectory against ground truth, per step and summarized: the final
//! position and heading errors of GLSOR-3D's Table I and Table II, RMSEs, and steps to converge.
//!
//! Poses are matched by time stamp (the nearest ground-truth stamp within `max_dt`), as `evo`
//! does, so an estimate that skips frames is still evaluated correctly.

use objloc_core::tum::StampedPose;
use serde::Serialize;

/// The errors at one matched step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepError {
    /// Time stamp of the estimate.
    pub stamp: f64,
    /// Euclidean position error (metres).
    pub position_m: f64,
    /// Absolute heading error (degrees, in [0, 180]).
    pub heading_deg: f64,
}

/// A summary of a whole trajectory's errors.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrajectoryErrors {
    /// Matched steps.
    pub steps: usize,
    /// Position error at the last matched step (metres).
    pub final_position_error_m: f64,
    /// Heading error at the last matched step (degrees).
    pub final_heading_error_deg: f64,
    /// Root mean square position error over all matched steps (metres).
    pub rmse_position_m: f64,
    /// Root mean square heading error over all matched steps (degrees).
    pub rmse_heading_deg: f64,
    /// The first step from which every later step is within the success bounds; `None` if the
    /// estimate never settles.
    pub steps_to_converge: Option<usize>,
    /// Every matched step.
    pub per_step: Vec<StepError>,
}

/// Bounds on the final error that count as a successful localization: 0.3 m and 10°.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SuccessBounds {
    /// Position bound (metres).
    pub position_m: f64,
    /// Heading bound (degrees).
    pub heading_deg: f64,
}

impl Default for SuccessBounds {
    fn default() -> Self {
        SuccessBounds {
            position_m: 0.3,
            heading_deg: 10.0,
        }
    }
}

impl SuccessBounds {
    /// True when an error is within both bounds.
    #[must_use]
    pub fn holds(&self, e: &StepError) -> bool {
        e.position_m <= self.position_m && e.heading_deg <= self.heading_deg
    }
}

/// Why two trajectories cannot be compared.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EvalError {
    /// No estimate had a ground-truth pose within `max_dt`.
    #[error("no estimated pose has a ground-truth pose within {0} s: do the time stamps match?")]
    NoMatches(f64),
}

/// Matches `estimate` to `truth` by nearest time stamp and measures the errors.
pub fn trajectory_errors(
    truth: &[StampedPose],
    estimate: &[StampedPose],
    max_dt: f64,
    bounds: SuccessBounds,
) -> Result<TrajectoryErrors, EvalError> {
    let mut per_step = Vec::with_capacity(estimate.len());
    for e in estimate {
        // Truth is sorted by stamp (the TUM reader checks): binary search the neighbours.
        let i = truth.partition_point(|g| g.stamp < e.stamp);
        let best = [i.wrapping_sub(1), i]
            .into_iter()
            .filter(|&k| k < truth.len())
            .min_by(|&a, &b| {
                (truth[a].stamp - e.stamp)
                    .abs()
                    .total_cmp(&(truth[b].stamp - e.stamp).abs())
            });
        if let Some(k) = best
            && (truth[k].stamp - e.stamp).abs() <= max_dt
        {
            per_step.push(StepError {
                stamp: e.stamp,
                position_m: truth[k].pose.distance(&e.pose),
                heading_deg: truth[k].pose.heading_error(&e.pose).to_degrees(),
            });
        }
    }
    let last = *per_step.last().ok_or(EvalError::NoMatches(max_dt))?;
    let n = per_step.len() as f64;
    let rmse_position_m = (per_step.iter().map(|e| e.position_m.powi(2)).sum::<f64>() / n).sqrt();
    let rmse_heading_deg = (per_step.iter().map(|e| e.heading_deg.powi(2)).sum::<f64>() / n).sqrt();
    let steps_to_converge = match per_step.iter().rposition(|e| !bounds.holds(e)) {
        None => Some(0),
        Some(i) if i + 1 < per_step.len() => Some(i + 1),
        Some(_) => None,
    };
    Ok(TrajectoryErrors {
        steps: per_step.len(),
        final_position_error_m: last.position_m,
        final_heading_error_deg: last.heading_deg,
        rmse_position_m,
        rmse_heading_deg,
        steps_to_converge,
        per_step,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::Se2;

    fn traj(offsets: &[(f64, f64)]) -> Vec<StampedPose> {
        offsets
            .iter()
            .enumerate()
            .map(|(i, &(dx, dt))| StampedPose {
                stamp: i as f64,
                pose: Se2::new(i as f64 + dx, 0.0, dt),
            })
            .collect()
    }

    #[test]
    fn errors_and_convergence_are_measured() {
        let truth = traj(&[(0.0, 0.0); 5]);
        let est = traj(&[(3.0, 0.0), (0.5, 0.0), (0.1, 0.0), (0.0, 0.1), (0.2, -0.05)]);
        let e = trajectory_errors(&truth, &est, 0.01, SuccessBounds::default()).unwrap();
        assert_eq!(e.steps, 5);
        assert!((e.final_position_error_m - 0.2).abs() < 1e-12);
        assert!((e.final_heading_error_deg - 0.05f64.to_degrees()).abs() < 1e-9);
        assert_eq!(e.steps_to_converge, Some(2));
        let want = ((9.0 + 0.25 + 0.01 + 0.0 + 0.04) / 5.0f64).sqrt();
        assert!((e.rmse_position_m - want).abs() < 1e-12);
    }

    #[test]
    fn stamps_are_matched_not_indices() {
        let truth = traj(&[(0.0, 0.0); 5]);
        let est = vec![StampedPose {
            stamp: 3.004,
            pose: Se2::new(3.0, 0.0, 0.0),
        }];
        let e = trajectory_errors(&truth, &est, 0.01, SuccessBounds::default()).unwrap();
        assert_eq!(e.steps, 1);
        assert!(e.final_position_error_m < 1e-12);
        assert_eq!(
            trajectory_errors(
                &truth,
                &[StampedPose {
                    stamp: 9.0,
                    pose: Se2::IDENTITY
                }],
                0.01,
                SuccessBounds::default()
            ),
            Err(EvalError::NoMatches(0.01))
        );
    }

    #[test]
    fn never_settling_is_reported() {
        let truth = traj(&[(0.0, 0.0); 3]);
        let est = traj(&[(0.0, 0.0), (0.0, 0.0), (1.0, 0.0)]);
        assert_eq!(
            trajectory_errors(&truth, &est, 0.01, SuccessBounds::default())
                .unwrap()
                .steps_to_converge,
            None
        );
    }
}
