//! Node alignment (Sec. 3.2 of the hybrid-map paper): the coordinate transformation (R, t)
//! between neighbouring nodes N_{k−1}, N_k is found by aligning their horizontal depth maps
//! with the same stochastic scan matching as the fine pose, its samples spread around the
//! relative pose that odometry measured while the robot was driven from one node to the
//! other. All depth information is used, unpruned by the node boundary (Sec. 5.1.1).

use objloc_core::Se2;
use objloc_core::rng::Rng;
use objloc_scanmatch::DepthMap360;
use objloc_scanmatch::matcher::MatchResult;
use objloc_scanmatch::stochastic_scan_matching::{SsmConfig, StochasticScanMatching};
use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// How odometry between two nodes errs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NodeOdometryNoise {
    /// Standard deviation of x and y (metres).
    pub xy_sigma_m: f64,
    /// Standard deviation of θ (degrees).
    pub theta_sigma_deg: f64,
}

impl Default for NodeOdometryNoise {
    fn default() -> Self {
        NodeOdometryNoise {
            xy_sigma_m: 0.1,
            theta_sigma_deg: 3.0,
        }
    }
}

impl NodeOdometryNoise {
    /// The relative pose `truth` as odometry would report it.
    pub fn measure(&self, truth: Se2, rng: &mut Rng) -> Se2 {
        let w: [f64; 3] = std::array::from_fn(|_| rng.sample(StandardNormal));
        Se2::new(
            truth.x + self.xy_sigma_m * w[0],
            truth.y + self.xy_sigma_m * w[1],
            truth.theta + self.theta_sigma_deg.to_radians() * w[2],
        )
    }
}

/// The pose of node `to` in the frame of node `from`, aligning `to`'s depth map onto
/// `from`'s by SSM seeded with `odometry`.
pub fn align_nodes(
    from: &DepthMap360,
    to: &DepthMap360,
    odometry: Se2,
    ssm: &SsmConfig,
    rng: &mut Rng,
) -> MatchResult {
    StochasticScanMatching { config: *ssm }.align_depth_maps(from, to, odometry, rng)
}
