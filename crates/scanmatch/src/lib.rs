//! 2D scan matching for objloc: the fine-pose stage of the hybrid-map paper (Park et al. 2009,
//! Sec. 3.2 node alignment and Sec. 4.3 stochastic scan matching) and the matchers it is
//! compared with.
//!
//! - Input: [`carmen`] reads CARMEN laser logs; [`scan`] holds range scans and the point sets
//!   matchers align; [`depth_map`] is the paper's 360-bin horizontal depth map.
//! - Matchers, all behind [`ScanMatcher`]: [`icp_point_to_point`], [`icp_point_to_line`],
//!   [`correlative`] (branch and bound over a [`likelihood_grid`], then ICP) and
//!   [`stochastic_scan_matching`] (Eq. 17–28, similarity in [`similarity`]).
//! - Maps: [`occupancy_mapping`] ray-casts a map_server occupancy grid from a log's corrected
//!   poses (log-odds mapping with known poses).
//! - Evaluation: [`benchmark`] runs the paper's Table 4 protocol on real scan pairs, and the
//!   fixed trials of `shared/data/laser/table4-trials-k1.csv` ([`trials`]).
//!
//! Pose convention: an alignment returns the current scan's frame expressed in the reference
//! frame, i.e. the motion mapping current points into the reference frame.
//!
//! # Example
//!
//! ```
//! use objloc_core::Se2;
//! use objloc_core::rng::stream;
//! use objloc_scanmatch::Scan;
//! use objloc_scanmatch::benchmark::Method;
//!
//! // Points every 5 cm along the walls of an irregular room; `phase` shifts the samples, so
//! // the two scans never hit the walls at the same places (as two real scans do not).
//! let corners: [[f64; 2]; 6] = [[-3.0, -2.0], [4.0, -2.0], [4.0, 1.0], [2.5, 2.5], [-3.0, 2.5], [-3.0, 0.5]];
//! let walls = |phase: f64| -> Vec<[f64; 2]> {
//!     (0..corners.len())
//!         .flat_map(|k| {
//!             let (a, b) = (corners[k], corners[(k + 1) % corners.len()]);
//!             let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / 0.05) as usize;
//!             (0..n).map(move |i| {
//!                 let s = (i as f64 + phase) / n as f64;
//!                 [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]
//!             })
//!         })
//!         .collect()
//! };
//! // The robot moved by `truth`: the same walls, seen from there.
//! let truth = Se2::new(0.3, -0.2, 0.15);
//! let seen: Vec<[f64; 2]> = walls(0.5).iter().map(|p| truth.inverse().transform_point(*p)).collect();
//! let (reference, current) = (Scan::new(walls(0.0)), Scan::new(seen));
//! // Point-to-line ICP from a start 0.25 m and 8° off (current frame in the reference frame),
//! // and the paper's stochastic scan matching (tuned) from Table 4's corner, 0.46 m and 40° off.
//! let near = truth * Se2::new(0.2, -0.15, 8f64.to_radians());
//! let far = truth * Se2::new(0.35, -0.3, 40f64.to_radians());
//! for (method, start) in [(Method::IcpPointToLine, near), (Method::SsmTuned, far)] {
//!     let r = method.matcher().align(&reference, &current, start, &mut stream(1, &[1]));
//!     let e = truth.between(&r.pose);
//!     assert!(e.x.hypot(e.y) < 0.02 && e.theta.abs().to_degrees() < 0.5, "{r:?}");
//! }
//! ```

/// Scans as sensors give them: bearings and ranges, point sets, the 360-bin depth map,
/// sampling a polyline at whole degrees, CARMEN logs.
pub mod scans {
    pub mod carmen;
    pub mod depth_map;
    pub mod render;
    pub mod scan;
}

/// What the matchers share: nearest neighbours, the closed-form rigid fit, the likelihood grid.
pub mod correspondence {
    pub mod kabsch;
    pub mod likelihood_grid;
    pub mod nearest;
}

/// The scan matchers behind one trait: ICP point-to-point and point-to-line, correlative
/// search, and the named configurations.
pub mod matchers {
    pub mod correlative;
    pub mod icp_point_to_line;
    pub mod icp_point_to_point;
    pub mod matcher;
    pub mod methods;
}

/// Stochastic scan matching of the hybrid-map paper: the similarity of Eq. 20–22 and 28, its
/// polar lookup, the sampling and the search.
pub mod ssm {
    pub mod polar_lookup;
    pub mod similarity;
    pub mod ssm_config;
    pub(crate) mod ssm_sampling;
    pub mod stochastic_scan_matching;
}

/// Maps from logs: an occupancy grid ray-cast from known poses.
pub mod mapping {
    pub mod occupancy_mapping;
}

/// The Table 4 protocol on real logs: trials and their runner.
pub mod evaluation {
    pub mod benchmark;
    pub mod trials;
}

pub use correspondence::{kabsch, likelihood_grid, nearest};
pub use evaluation::{benchmark, trials};
pub use mapping::occupancy_mapping;
pub use matchers::{correlative, icp_point_to_line, icp_point_to_point, matcher, methods};
pub use scans::{carmen, depth_map, render, scan};
pub(crate) use ssm::ssm_sampling;
pub use ssm::{polar_lookup, similarity, ssm_config, stochastic_scan_matching};

pub use carmen::{CarmenLog, CarmenOptions, CarmenScan, read_carmen};
pub use correlative::{Correlative, CorrelativeConfig};
pub use depth_map::DepthMap360;
pub use icp_point_to_line::IcpPointToLine;
pub use icp_point_to_point::{IcpConfig, IcpPointToPoint};
pub use matcher::{MatchResult, ScanMatcher};
pub use scan::{RangeScan, Scan};
pub use stochastic_scan_matching::{
    CandidateMatch, Comparison, SampleSet, SsmConfig, StochasticScanMatching,
};
