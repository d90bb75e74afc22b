//! The one interface every scan matcher implements.

use crate::scan::Scan;
use objloc_core::Se2;
use objloc_core::rng::Rng;
use serde::Serialize;

/// What an alignment returns.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MatchResult {
    /// The current scan's frame expressed in the reference frame: it maps current points into
    /// the reference frame (`reference_point ≈ pose.transform_point(current_point)`).
    pub pose: Se2,
    /// The matcher's own objective at `pose` (documented per matcher; e.g. inlier RMS in metres
    /// for ICP, mean likelihood for the correlative search, `d_min` in mm for SSM).
    pub score: f64,
    /// How much to trust `pose`, in `[0, 1]` (documented per matcher).
    pub confidence: f64,
    /// Iterations run.
    pub iterations: usize,
    /// Whether the matcher's own stopping rule was met (rather than an iteration cap or a
    /// degenerate input).
    pub converged: bool,
}

impl MatchResult {
    /// The result for inputs that cannot be aligned: the initial guess, zero confidence.
    #[must_use]
    pub fn failed(initial: Se2) -> Self {
        MatchResult {
            pose: initial,
            score: f64::INFINITY,
            confidence: 0.0,
            iterations: 0,
            converged: false,
        }
    }
}

/// A 2D scan matcher.
pub trait ScanMatcher {
    /// A short stable name for tables ("icp-p2p", "ssm", …).
    fn name(&self) -> String;

    /// Aligns `current` onto `reference` starting from `initial` (current frame in reference
    /// frame). Randomised matchers draw only from `rng`; deterministic ones ignore it.
    fn align(&self, reference: &Scan, current: &Scan, initial: Se2, rng: &mut Rng) -> MatchResult;
}
