//! 2D scan matching for objloc: the fine-pose stage of the hybrid-map paper (Park et al. 2009,
//! Sec. 3.2 node alignment and Sec. 4.3 stochastic scan matching) and the matchers it is
//! compared with.
//!
//! - Input: [`carmen`] reads CARMEN laser logs; [`scan`] holds range scans and the point sets
//!   matchers align; [`depth_map`] is the paper's 360-bin horizontal depth map.
//! - Matchers, all behind [`ScanMatcher`]: [`icp_point_to_point`], [`icp_point_to_line`],
//!   [`correlative`] (branch and bound over a [`likelihood_grid`], then ICP) and
//!   [`stochastic_scan_matching`] (Eq. 17–28, similarity in [`similarity`]).
//! - Evaluation: [`benchmark`] runs the paper's Table 4 protocol on real scan pairs, and the
//!   fixed trials of `shared/data/laser/table4-trials-k1.csv` ([`trials`]).
//!
//! Pose convention: an alignment returns the current scan's frame expressed in the reference
//! frame, i.e. the motion mapping current points into the reference frame.

pub mod benchmark;
pub mod carmen;
pub mod correlative;
pub mod depth_map;
pub mod icp_point_to_line;
pub mod icp_point_to_point;
pub mod kabsch;
pub mod likelihood_grid;
pub mod matcher;
pub mod methods;
pub mod nearest;
pub mod polar_lookup;
pub mod render;
pub mod scan;
pub mod similarity;
pub mod ssm_config;
mod ssm_sampling;
pub mod stochastic_scan_matching;
pub mod trials;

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
