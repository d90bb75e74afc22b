//! Parameters of stochastic scan matching ([`crate::stochastic_scan_matching`]): the paper's
//! values (Sec. 4.3 of the hybrid-map paper, as DESIGN.md reads them) and our tuned variant.

use crate::icp_point_to_point::IcpConfig;

/// How the initial samples are spread around x̂₀.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialSpread {
    /// Eq. 17: Gaussian with standard deviations q·(e_x, e_y, e_θ).
    Gaussian,
    /// Uniform in x̂₀ ± (xy_m, xy_m, theta_deg), composed in the reference frame.
    Uniform {
        /// Half-width in x and y (metres).
        xy_m: f64,
        /// Half-width in θ (degrees).
        theta_deg: f64,
    },
}

/// How d_t of Eq. 22 is evaluated for a hypothesis (see [`crate::similarity`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Comparison {
    /// The moved current map is rendered again into whole-degree bins (a z-buffer, nearest
    /// return per bin) and compared bin by bin: Eq. 21–22 as printed.
    #[default]
    Rendered,
    /// Each moved current point is compared with the reference's range in its own direction,
    /// read from a 0.1° table of the reference map ([`crate::polar_lookup`]): no re-rendering,
    /// O(points) table reads per hypothesis. Current points hidden behind others after the
    /// move are compared too (the cap bounds their share).
    Lookup,
}

/// Extra iterations after Eq. 26 holds, with B scaled by `factor`ᵏ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anneal {
    /// Number of extra iterations.
    pub iterations: usize,
    /// Per-iteration factor on B (0 < factor ≤ 1).
    pub factor: f64,
}

/// Parameters of SSM; defaults are the paper's (Sec. 4.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SsmConfig {
    /// e_x (metres; the paper's 100 mm).
    pub e_x_m: f64,
    /// e_y (metres; 100 mm).
    pub e_y_m: f64,
    /// e_θ (degrees; 5°).
    pub e_theta_deg: f64,
    /// Initial noise scale q (10).
    pub q: f64,
    /// Samples n_s (300).
    pub n_samples: usize,
    /// Sharpening K of Eq. 24 (10).
    pub sharpening_k: f64,
    /// D_threshold of Eq. 26 (metres; 150 mm).
    pub d_threshold_m: f64,
    /// γ of Eq. 28 (per mm; 0.005).
    pub gamma_per_mm: f64,
    /// Confidence above which the estimate is accepted (0.5).
    pub accept_confidence: f64,
    /// Fewest overlapping bins for a defined d_t (4, Eq. 28).
    pub min_valid_bins: usize,
    /// Iteration cap (ours: 60).
    pub max_iterations: usize,
    /// Cap on each bin's |Δz| in d_t (metres); `None` is the paper's plain mean.
    pub max_bin_difference_m: Option<f64>,
    /// Initial spread (Eq. 17 or uniform).
    pub initial_spread: InitialSpread,
    /// Annealing after convergence (not in the paper).
    pub anneal: Option<Anneal>,
    /// ICP polish of the estimate (not in the paper).
    pub polish: Option<IcpConfig>,
    /// How each hypothesis is scored (Eq. 22 rendered as printed, or the lookup table).
    pub comparison: Comparison,
    /// Resample the pool down to this many samples after the first weighting (ours: the paper
    /// keeps n_s per candidate node throughout; once the pool has mostly moved into one node,
    /// fewer suffice). `None` keeps the pool size.
    pub pool_samples: Option<usize>,
}

impl SsmConfig {
    /// The paper's SSM exactly (Gaussian start, no annealing, no polish).
    #[must_use]
    pub fn paper() -> Self {
        SsmConfig {
            e_x_m: 0.1,
            e_y_m: 0.1,
            e_theta_deg: 5.0,
            q: 10.0,
            n_samples: 300,
            sharpening_k: 10.0,
            d_threshold_m: 0.15,
            gamma_per_mm: 0.005,
            accept_confidence: 0.5,
            min_valid_bins: 4,
            max_iterations: 60,
            max_bin_difference_m: None,
            initial_spread: InitialSpread::Gaussian,
            anneal: None,
            polish: None,
            comparison: Comparison::Rendered,
            pool_samples: None,
        }
    }

    /// Our variant for ±0.4 m / ±45° starts, measured on the Table 4 trials of the real logs:
    /// a uniform start over ±0.5 m / ±50° (Eq. 17's σ = 1 m / 50° mostly lands outside the
    /// window, and its few samples near the truth are lost), |Δz| capped at 0.5 m per bin (one
    /// doorway seen through or occluded no longer outweighs a hundred agreeing bins), then the
    /// paper's iteration, then 4 annealing iterations with B halved each time; d_t by the
    /// lookup table ([`Comparison::Lookup`]: on the fixed trials 93.5 % / 97.5 % against
    /// 92.0 % / 97.5 % rendered, at about a tenth of the instructions per hypothesis).
    #[must_use]
    pub fn tuned() -> Self {
        SsmConfig {
            initial_spread: InitialSpread::Uniform {
                xy_m: 0.5,
                theta_deg: 50.0,
            },
            max_bin_difference_m: Some(0.5),
            anneal: Some(Anneal {
                iterations: 4,
                factor: 0.5,
            }),
            comparison: Comparison::Lookup,
            ..SsmConfig::paper()
        }
    }
}

impl Default for SsmConfig {
    fn default() -> Self {
        SsmConfig::paper()
    }
}
