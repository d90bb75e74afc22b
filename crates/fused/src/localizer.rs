//! One particle filter, three ways of feeding it:
//!
//! - `objects`: GLSOR-3D as objloc runs it (Eq. 4–7 with PVHK appearance, observation seeding,
//!   augmented MCL); the anchor estimate.
//! - `scan`: Monte Carlo localization from the horizontal scan alone (likelihood field or beam
//!   model), uniform start, the anchor estimate: ROS AMCL's global localization.
//! - `fused`, coarse to fine: the object update and observation seeding propose hypotheses;
//!   the scan update is switched on once they have narrowed the posterior to a few clusters
//!   ([`ScanGate`]), and each hypothesis is refined by scan matching against the walls
//!   ([`crate::scan_refinement`]). The answer is the heaviest refined hypothesis; all of them
//!   are reported.

use crate::fused_dataset::FusedRun;
use crate::scan_refinement::{RefineConfig, ScanMap, refine_hypotheses};
use objloc_core::Se2;
use objloc_pf::global_initialization::InitError;
use objloc_pf::hypotheses::{Hypotheses, HypothesisConfig, cluster_particles};
use objloc_pf::{Appearance, Clutter, FilterConfig, ParticleFilter};
use serde::{Deserialize, Serialize};

/// What the filter is fed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Objects only.
    Objects,
    /// Scan only.
    Scan,
    /// Objects, then scan, coarse to fine.
    Fused,
}

impl Mode {
    /// Every mode, in table order.
    pub const ALL: [Mode; 3] = [Mode::Objects, Mode::Scan, Mode::Fused];
}

/// Which scan model weighs the particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScanModel {
    /// Probabilistic Robotics Table 6.3.
    LikelihoodField,
    /// Probabilistic Robotics Table 6.1.
    Beam,
}

/// When the fused mode starts weighing by the scan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScanGate {
    /// From the first step.
    Always,
    /// From the first step at which the posterior has at most this many hypotheses holding at
    /// least `min_clustered` of the weight; it stays on after.
    Narrowed {
        /// Most hypotheses.
        max_hypotheses: usize,
        /// Least clustered weight.
        min_clustered: f64,
    },
}

/// Settings of a localization run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalizerConfig {
    /// The particle filter.
    pub filter: FilterConfig,
    /// The scan model.
    pub scan_model: ScanModel,
    /// The fused mode's gate.
    pub gate: ScanGate,
    /// The fused mode's refinement; `None` reports the filter's estimate.
    pub refine: Option<RefineConfig>,
    /// The clustering of the hypotheses.
    pub hypotheses: HypothesisConfig,
    /// The fused mode's object update explains an observation it cannot associate as clutter
    /// (GLSOR-3D reading 2 of DESIGN.md) instead of ruling the pose out: next to the scan, an
    /// object seen 1 m off (a partial view's centroid, a twin piece) must not veto the pose the
    /// walls agree on.
    pub fused_clutter: Option<Clutter>,
}

impl Default for LocalizerConfig {
    fn default() -> Self {
        LocalizerConfig {
            filter: FilterConfig::default(),
            scan_model: ScanModel::LikelihoodField,
            gate: ScanGate::Narrowed {
                max_hypotheses: 4,
                min_clustered: 0.5,
            },
            refine: Some(RefineConfig::default()),
            hypotheses: HypothesisConfig::default(),
            // About one clutter observation per field of view (57°, 4.5 m: ~10 m²).
            fused_clutter: Some(Clutter {
                density: 0.1,
                detection_probability: 0.9,
            }),
        }
    }
}

/// The answer at one step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LocalizedStep {
    /// The pose reported.
    pub estimate: Se2,
    /// Every place still possible, heaviest first.
    pub hypotheses: Hypotheses,
    /// Whether the scan weighed the particles at this step.
    pub scan_used: bool,
}

/// Runs `mode` over `run`; `appearance[t]` are frame `t`'s appearance tables.
pub fn localize_run(
    run: &FusedRun,
    appearance: &[Appearance],
    map: &ScanMap,
    mode: Mode,
    cfg: &LocalizerConfig,
    seed: u64,
) -> Result<Vec<LocalizedStep>, InitError> {
    let ds = &run.dataset;
    let mut filter = cfg.filter;
    if mode == Mode::Fused && cfg.fused_clutter.is_some() {
        filter.update.clutter = cfg.fused_clutter;
    }
    let mut pf = ParticleFilter::new(&ds.map, filter, seed)?;
    let mut gate_open = matches!(cfg.gate, ScanGate::Always);
    let mut out = Vec::with_capacity(ds.len());
    for (t, frame) in ds.frames.iter().enumerate() {
        let scan = &run.scans[t];
        let positions: Vec<[f64; 2]> = match mode {
            Mode::Scan => Vec::new(),
            _ => frame.objects.iter().map(|o| o.position).collect(),
        };
        let none = Appearance::None;
        let app = match mode {
            Mode::Scan => &none,
            _ => appearance.get(t).unwrap_or(&none),
        };
        let mut scan_used = false;
        let report = pf.step_with(ds.odometry[t].pose, &positions, app, |p| {
            let use_scan = match mode {
                Mode::Objects => false,
                Mode::Scan => true,
                Mode::Fused => {
                    if let ScanGate::Narrowed {
                        max_hypotheses,
                        min_clustered,
                    } = cfg.gate
                        && !gate_open
                    {
                        let h = cluster_particles(p, &cfg.hypotheses);
                        gate_open = !h.clusters.is_empty()
                            && h.clusters.len() <= max_hypotheses
                            && 1.0 - h.unclustered_weight >= min_clustered;
                    }
                    gate_open
                }
            };
            if use_scan {
                scan_used = true;
                match cfg.scan_model {
                    ScanModel::LikelihoodField => map.field.update(p, scan),
                    ScanModel::Beam => map.beam.update(p, scan),
                };
            }
        });
        let hypotheses = cluster_particles(pf.particles(), &cfg.hypotheses);
        let (estimate, hypotheses) = match (mode, cfg.refine) {
            (Mode::Fused, Some(rc)) if scan_used && !hypotheses.clusters.is_empty() => {
                let refined = refine_hypotheses(map, scan, pf.particles_mut(), &hypotheses, &rc);
                (refined.clusters[0].mean, refined)
            }
            _ => (report.estimate.pose, hypotheses),
        };
        out.push(LocalizedStep {
            estimate,
            hypotheses,
            scan_used,
        });
    }
    Ok(out)
}
