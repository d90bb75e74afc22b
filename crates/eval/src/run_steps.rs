//! What a localization run did at each step, beside its TUM trajectory: the health flag and
//! its cause, particles injected, the effective sample share, the objects used and the
//! hypotheses (weight, mean, covariance). `objloc localize` writes it as JSON Lines
//! ([`steps_path`] of the `--out` file); `objloc report` draws the timeline, the belief
//! panels and the animation from it.

use objloc_core::Se2;
use objloc_localizer::LocalizerEstimate;
use objloc_pf::FailureCause;
use objloc_pf::hypotheses::Hypothesis;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One step of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepRecord {
    /// Step index (0 = the first frame).
    pub step: usize,
    /// The input's stamp (seconds).
    pub stamp: f64,
    /// The pose reported.
    pub pose: Se2,
    /// True when the estimate should not be trusted (the failure flag).
    pub failure: bool,
    /// The first sign found, when `failure`.
    pub cause: Option<FailureCause>,
    /// Particles replaced by recovery in this step.
    pub injected: usize,
    /// Effective sample size after the update as a share of J.
    pub ess_share: f64,
    /// Object observations weighed at this step.
    pub objects_used: usize,
    /// Every place still possible, heaviest first.
    pub hypotheses: Vec<Hypothesis>,
}

impl From<&LocalizerEstimate> for StepRecord {
    fn from(e: &LocalizerEstimate) -> StepRecord {
        StepRecord {
            step: e.step.step,
            stamp: e.stamp,
            pose: e.pose,
            failure: e.health.failure,
            cause: e.health.cause,
            injected: e.step.injected,
            ess_share: e.health.ess_share,
            objects_used: e.objects_used,
            hypotheses: e.hypotheses.clusters.clone(),
        }
    }
}

/// Why the step file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum StepsError {
    /// Reading or writing failed.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// A line is not a step record.
    #[error("{path}:{line}: not a step record: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The 1-based line.
        line: usize,
        /// The parser's message.
        message: String,
    },
}

/// The step file of the trajectory `tum`: `est.tum` → `est.steps.jsonl`.
#[must_use]
pub fn steps_path(tum: &Path) -> PathBuf {
    let stem = tum.file_stem().map_or_else(
        || "estimate".to_string(),
        |s| s.to_string_lossy().to_string(),
    );
    tum.with_file_name(format!("{stem}.steps.jsonl"))
}

/// Writes one JSON object a line, atomically.
pub fn write_steps(path: &Path, steps: &[StepRecord]) -> Result<(), StepsError> {
    let io = |message: String| StepsError::Io {
        path: path.display().to_string(),
        message,
    };
    let mut text = String::new();
    for s in steps {
        text.push_str(&serde_json::to_string(s).map_err(|e| io(e.to_string()))?);
        text.push('\n');
    }
    objloc_core::error::write_atomic(path, text.as_bytes()).map_err(|e| io(e.to_string()))
}

/// Reads a file of [`write_steps`].
pub fn read_steps(path: &Path) -> Result<Vec<StepRecord>, StepsError> {
    let text =
        objloc_core::error::read_text_limited(path, 1 << 30).map_err(|e| StepsError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l).map_err(|e| StepsError::Parse {
                path: path.display().to_string(),
                line: i + 1,
                message: e.to_string(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_round_trip_and_bad_lines_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let tum = dir.path().join("est.tum");
        let path = steps_path(&tum);
        assert_eq!(path, dir.path().join("est.steps.jsonl"));
        let s = StepRecord {
            step: 3,
            stamp: 0.3,
            pose: Se2::new(1.0, 2.0, 0.5),
            failure: true,
            cause: Some(FailureCause::Dispersed),
            injected: 12,
            ess_share: 0.25,
            objects_used: 2,
            hypotheses: vec![Hypothesis {
                weight: 0.7,
                mean: Se2::new(1.0, 2.0, 0.5),
                covariance: [0.01, 0.0, 0.0, 0.0, 0.02, 0.0, 0.0, 0.0, 0.001],
                particles: 40,
            }],
        };
        write_steps(&path, &[s.clone(), s.clone()]).unwrap();
        assert_eq!(read_steps(&path).unwrap(), vec![s.clone(), s]);
        std::fs::write(&path, "{\"step\": 1}\n").unwrap();
        let e = read_steps(&path).unwrap_err().to_string();
        assert!(e.contains("est.steps.jsonl:1: not a step record"), "{e}");
    }
}
