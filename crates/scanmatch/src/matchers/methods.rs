//! The named matcher configurations that tables, benches and the CLI choose from.

use crate::correlative::Correlative;
use crate::icp_point_to_line::IcpPointToLine;
use crate::icp_point_to_point::{IcpConfig, IcpPointToPoint};
use crate::matcher::ScanMatcher;
use crate::stochastic_scan_matching::{SsmConfig, StochasticScanMatching};
use serde::Serialize;

/// The matchers the benchmark knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Method {
    /// Point-to-point ICP.
    IcpPointToPoint,
    /// Point-to-line ICP.
    IcpPointToLine,
    /// Branch-and-bound correlative search, then ICP.
    CorrelativeIcp,
    /// SSM exactly as the paper.
    Ssm,
    /// The paper's SSM, then an ICP polish.
    SsmIcp,
    /// SSM with a uniform start and annealing ([`SsmConfig::tuned`]).
    SsmTuned,
    /// Tuned SSM, then an ICP polish.
    SsmTunedIcp,
    /// Point-to-point ICP ([`IcpConfig::local`]) started at the reference: the ceiling the logs
    /// allow.
    IcpAtReference,
}

impl Method {
    /// Every method, in table order.
    pub const ALL: [Method; 8] = [
        Method::IcpPointToPoint,
        Method::IcpPointToLine,
        Method::CorrelativeIcp,
        Method::Ssm,
        Method::SsmIcp,
        Method::SsmTuned,
        Method::SsmTunedIcp,
        Method::IcpAtReference,
    ];

    /// The matcher this method runs.
    #[must_use]
    pub fn matcher(&self) -> Box<dyn ScanMatcher> {
        let ssm = |config: SsmConfig| Box::new(StochasticScanMatching { config });
        match self {
            Method::IcpPointToPoint => Box::new(IcpPointToPoint::default()),
            Method::IcpAtReference => Box::new(IcpPointToPoint {
                config: IcpConfig::local(),
            }),
            Method::IcpPointToLine => Box::new(IcpPointToLine::default()),
            Method::CorrelativeIcp => Box::new(Correlative::default()),
            Method::Ssm => ssm(SsmConfig::paper()),
            Method::SsmIcp => ssm(SsmConfig {
                polish: Some(IcpConfig::polish()),
                ..SsmConfig::paper()
            }),
            Method::SsmTuned => ssm(SsmConfig::tuned()),
            Method::SsmTunedIcp => ssm(SsmConfig {
                polish: Some(IcpConfig::polish()),
                ..SsmConfig::tuned()
            }),
        }
    }

    /// The name used in tables and on the command line.
    #[must_use]
    pub fn name(&self) -> String {
        match self {
            Method::IcpAtReference => "icp-p2p@reference".into(),
            m => m.matcher().name(),
        }
    }

    /// The method named `name` (as [`Method::name`] prints it).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
}
