//! [`LocalizerConfig`]: every setting of the [`crate::Localizer`] in one TOML file
//! (`version = 1`, unknown keys refused), and the named presets to start from.
//!
//! Each default is written once, where its type is defined: the filter's in
//! `objloc_pf::FilterConfig`, the segmentation's in
//! `objloc_perception::segmentation::SegmentationConfig`, the scan models' in `objloc_pf`; the
//! presets only say where they depart from those.

use crate::depth_scan::DepthScanConfig;
use crate::error::LocalizerError;
use crate::scan_refinement::RefineConfig;
use objloc_core::FormatError;
use objloc_hybrid::{LocalizeConfig, SsmPreset};
use objloc_perception::appearance::Calibration;
use objloc_perception::segmentation::SegmentationConfig;
use objloc_pf::hypotheses::HypothesisConfig;
use objloc_pf::object_update::PrecisePosition;
use objloc_pf::scan_beam_model::BeamModelConfig;
use objloc_pf::scan_likelihood_field::LikelihoodFieldConfig;
use objloc_pf::{Clutter, FilterConfig};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The version of the configuration file this build reads and writes.
pub const CONFIG_VERSION: u32 = 1;

/// The evidence the localizer weighs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Evidence {
    /// All the evidence the map and the inputs hold: objects, plus the scan when the map has an
    /// occupancy grid (then as [`Evidence::Fused`]).
    #[default]
    Auto,
    /// Objects only (depth frames and detections); scans are ignored.
    Objects,
    /// Planar scans only, against the occupancy grid: Monte Carlo localization as ROS AMCL
    /// does it; depth frames and detections are ignored.
    Scan,
    /// Objects propose, the scan refines (coarse to fine, [`ScanGate`],
    /// [`crate::scan_refinement`]).
    Fused,
}

impl std::str::FromStr for Evidence {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(Evidence::Auto),
            "objects" => Ok(Evidence::Objects),
            "scan" => Ok(Evidence::Scan),
            "fused" => Ok(Evidence::Fused),
            _ => Err(format!(
                "unknown evidence `{s}`, expected auto, objects, scan or fused"
            )),
        }
    }
}

/// Which GLSOR-3D update weighs the object observations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ObjectUpdate {
    /// `glsor3d` when object models are given, `position` otherwise.
    #[default]
    Auto,
    /// Sec. III-A: positions only.
    Position,
    /// Sec. III-B, Eq. 5: positions and soft class recognition.
    Class,
    /// Sec. III-C, Eq. 6–7: positions and soft recognition of class and view angle.
    Glsor3d,
}

impl std::str::FromStr for ObjectUpdate {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(ObjectUpdate::Auto),
            "position" => Ok(ObjectUpdate::Position),
            "class" => Ok(ObjectUpdate::Class),
            "glsor3d" => Ok(ObjectUpdate::Glsor3d),
            _ => Err(format!(
                "unknown update `{s}`, expected auto, position, class or glsor3d"
            )),
        }
    }
}

/// How object observations are weighed; the defaults are the `objloc` preset's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObjectEvidenceConfig {
    /// The update (Sec. III-A, B or C).
    pub update: ObjectUpdate,
    /// How Eq. 7's likelihoods are adjusted, in this order: view blur, class-level blend β
    /// (`(1 − β)·p(d | c, v) + β·p(d | c)`), outlier mixture ε (`(1 − ε)·p + ε·mean`).
    pub appearance: Calibration,
    /// Expect each object where its visible surface is: Eq. 4 compares `s ⊕ T̃` with the
    /// object's centre plus the offset its model calibrated for the particle's own view angle
    /// (`objloc_pf::observation_offset`). Takes effect when the model library carries offsets.
    pub surface_offsets: bool,
    /// Eq. 4 as a mixture `w·N(σ_p) + (1 − w)·N(σ_T)` for described views; applied only with
    /// surface offsets (without them `T̃` is biased by more than σ_p); `weight = 0` turns it
    /// off.
    pub precise: PrecisePosition,
    /// Eq. 4 widened by each object's size where the surface offsets are not applied: an
    /// object of class `c` is compared with variance `σ_T² + E_v |δ_c(v)|²`, the mean square
    /// offset of its visible surface's centroid that its model measured
    /// (`objloc_pf::object_update::log_position_term_with`). Takes effect with a model library.
    pub size_aware: bool,
    /// Eq. 4 against each object's footprint for a depth frame's views: the view's floor
    /// points are compared with the rectangle of the object's mesh
    /// (`objloc_pf::footprint_likelihood`), so that a sofa's or a bed's partial view, whose
    /// centroid lies up to a metre from the object's centre, is weighed by where its points
    /// are. Takes effect with a model library (which measures each class's footprint); views
    /// without points and objects without a footprint keep Eq. 4.
    pub footprints: bool,
}

impl Default for ObjectEvidenceConfig {
    fn default() -> Self {
        ObjectEvidenceConfig {
            update: ObjectUpdate::Auto,
            appearance: OBJLOC_APPEARANCE,
            // Off: with objects segmented from a robot's level camera the offsets left the
            // final estimate 0.17–0.35 m off on simulate seeds 1–7 of the default world,
            // against 0.10–0.21 m without (one run lost); they do bring each segmented `T̃`
            // nearer its prediction (`examples/offsets_in_situ.rs`), and the GLSOR-3D
            // experiment, on labelled views from a hand-held camera, turns them on.
            surface_offsets: false,
            precise: OBJLOC_PRECISE,
            size_aware: false,
            footprints: false,
        }
    }
}

/// How a depth frame becomes observations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct PerceptionConfig {
    /// The segmentation (floor, walls, regions, `T̃`). Its `min_points` is for a 320 × 240
    /// image: a frame of `w × h` pixels keeps segments of at least
    /// `min_points · w·h / (320·240)` pixels (at least [`MIN_SEGMENT_PIXELS`]).
    pub segmentation: SegmentationConfig,
    /// Describe views that touch the image border (they may be cut off).
    pub describe_border_views: bool,
    /// The planar scan taken from each depth frame, weighed against the grid's walls when the
    /// evidence weighs scans ([`crate::depth_scan`]).
    pub depth_scan: DepthScanConfig,
}

impl PerceptionConfig {
    /// The segmentation for a `width × height` frame: `min_points` scaled from 320 × 240 to
    /// its pixel count, at least [`MIN_SEGMENT_PIXELS`].
    #[must_use]
    pub fn segmentation_for(&self, width: u32, height: u32) -> SegmentationConfig {
        let pixels = f64::from(width) * f64::from(height);
        let mut segmentation = self.segmentation.clone();
        segmentation.min_points =
            ((self.segmentation.min_points as f64 * pixels / REFERENCE_PIXELS).round() as usize)
                .max(MIN_SEGMENT_PIXELS);
        segmentation
    }
}

/// The fewest pixels a segment keeps at any resolution.
pub const MIN_SEGMENT_PIXELS: usize = 10;

/// The pixel count `segmentation.min_points` refers to (320 × 240).
pub const REFERENCE_PIXELS: f64 = 320.0 * 240.0;

/// Which scan model weighs the particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ScanModel {
    /// Probabilistic Robotics Table 6.3 (ROS AMCL's `likelihood_field`).
    #[default]
    LikelihoodField,
    /// Probabilistic Robotics Table 6.1 (ROS AMCL's `beam`).
    Beam,
}

/// When fused evidence starts weighing by the scan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScanGate {
    /// From the first scan.
    Always,
    /// From the first scan at which the posterior has at most `max_hypotheses` hypotheses
    /// holding at least `min_clustered` of the weight; it stays on after.
    Narrowed {
        /// Most hypotheses.
        max_hypotheses: usize,
        /// Least clustered weight.
        min_clustered: f64,
    },
}

impl Default for ScanGate {
    fn default() -> Self {
        ScanGate::Narrowed {
            max_hypotheses: 4,
            min_clustered: 0.5,
        }
    }
}

/// How planar scans are weighed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScanEvidenceConfig {
    /// The scan model.
    pub model: ScanModel,
    /// The likelihood field.
    pub likelihood_field: LikelihoodFieldConfig,
    /// The beam model.
    pub beam: BeamModelConfig,
    /// The exponent β of the scan's likelihood, `w ← w · p(z | s, m)^β`
    /// ([`objloc_pf::scan_likelihood_field::reweight_in_chunks`]; MRPT's `powFactor`): 1 is
    /// the product over independent beams of Probabilistic Robotics; below 1 flattens an
    /// over-confident product, so that one scan cannot rule out the true pose before the
    /// next scans can tell it from a look-alike. In (0, 1].
    pub exponent: f64,
    /// Scans alone: at the first scan of a dense start (`filter.start_density`: more particles
    /// than `filter.particles`), this many of the heaviest candidates are climbed to their
    /// local maximum of the scan's likelihood before the set shrinks
    /// ([`objloc_pf::scan_hill_climb`]); 0 turns it off.
    pub start_climb: usize,
    /// Fused evidence: when the scan starts to weigh.
    pub gate: ScanGate,
    /// Fused evidence: each hypothesis refined by ICP against the walls
    /// (`max_hypotheses = 0` turns it off).
    pub refine: RefineConfig,
    /// Fused evidence: an object observation the update cannot associate is explained as
    /// clutter (GLSOR-3D reading 2 of DESIGN.md) instead of ruling the pose out, so that next to
    /// the scan an object seen 1 m off (a partial view's centroid, a twin piece) cannot veto
    /// the pose the walls agree on. `density = 0` turns it off.
    pub fused_clutter: Clutter,
}

impl Default for ScanEvidenceConfig {
    fn default() -> Self {
        ScanEvidenceConfig {
            model: ScanModel::default(),
            likelihood_field: LikelihoodFieldConfig::default(),
            beam: BeamModelConfig::default(),
            exponent: 1.0,
            start_climb: 0,
            gate: ScanGate::default(),
            refine: RefineConfig::default(),
            // About one clutter observation per field of view (57°, 4.5 m: ~10 m²).
            fused_clutter: Clutter {
                density: 0.1,
                detection_probability: 0.9,
            },
        }
    }
}

/// How a place observation ([`crate::Localizer::place`]: the hybrid map's, Park et al. 2009
/// Sec. 4) is localized and what its fix does to the filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlaceConfig {
    /// The SSM settings of the fine pose (Sec. 4.3): `tuned`, `paper` or `fast`
    /// ([`objloc_hybrid::SsmPreset`]).
    pub ssm: SsmPreset,
    /// Candidates whose coarse pose has fewer inliers than this share of the best candidate's
    /// do not enter the fine pose ([`objloc_hybrid::LocalizeConfig::min_inlier_share`]).
    pub min_inlier_share: f64,
    /// A fix replaces the filter's belief by `N(fix, diag(σ², σ², σ_θ²))`
    /// ([`objloc_pf::ParticleFilter::reset_around`]): σ in metres. The hybrid fine pose is
    /// good to millimetres in the paper's worlds; 5 cm leaves the filter room for odometry
    /// and a map a little off.
    pub reset_std_m: f64,
    /// σ_θ of the reset (degrees).
    pub reset_std_deg: f64,
}

impl Default for PlaceConfig {
    fn default() -> Self {
        let hybrid = LocalizeConfig::default();
        PlaceConfig {
            ssm: SsmPreset::Tuned,
            min_inlier_share: hybrid.min_inlier_share,
            reset_std_m: 0.05,
            reset_std_deg: 2.0,
        }
    }
}

impl PlaceConfig {
    /// The hybrid localizer's parameters.
    #[must_use]
    pub fn localize_config(&self) -> LocalizeConfig {
        LocalizeConfig {
            min_inlier_share: self.min_inlier_share,
            ..LocalizeConfig::with_preset(self.ssm)
        }
    }
}

/// Every setting of the [`crate::Localizer`].
///
/// ```
/// use objloc_localizer::{LocalizerConfig, Preset};
///
/// let cfg = LocalizerConfig::preset(Preset::Objloc);
/// let text = cfg.to_toml();
/// assert!(text.starts_with("version = 1"));
/// assert_eq!(LocalizerConfig::from_toml(&text).unwrap(), cfg);
/// // Unknown keys are refused, with the key named.
/// let e = LocalizerConfig::from_toml("version = 1\nparticels = 10\n").unwrap_err();
/// assert!(e.to_string().contains("particels"), "{e}");
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocalizerConfig {
    /// The file format's version ([`CONFIG_VERSION`]).
    pub version: u32,
    /// The evidence weighed.
    #[serde(default)]
    pub evidence: Evidence,
    /// The particle filter (particles, motion model, Eq. 4's σ_T and association, recovery,
    /// the failure flag, KLD sampling).
    #[serde(default)]
    pub filter: FilterConfig,
    /// Object observations.
    #[serde(default)]
    pub objects: ObjectEvidenceConfig,
    /// Depth frames to observations.
    #[serde(default)]
    pub perception: PerceptionConfig,
    /// Planar scans.
    #[serde(default)]
    pub scan: ScanEvidenceConfig,
    /// The clustering of the particles into hypotheses.
    #[serde(default)]
    pub hypotheses: HypothesisConfig,
    /// Place observations against a hybrid map.
    #[serde(default)]
    pub place: PlaceConfig,
}

/// The named starting points of a configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// GLSOR-3D's Eq. 4–7 as printed: no appearance adjustment, no surface offsets, one
    /// Gaussian in Eq. 4, objects only.
    Glsor3dPaper,
    /// What the README's figures use: Eq. 7 blended with the class level (β = 0.3), appearance
    /// outliers (ε = 0.3), each observation against the model band nearest its range, and every
    /// kind of evidence the map and the inputs hold. The models' surface offsets (with Eq. 4's
    /// precise component, w = 0.2, σ_p = 3 cm) are one key away: `objects.surface_offsets`.
    Objloc,
    /// Planar scans against the occupancy grid alone (ROS AMCL's global localization).
    Scan,
    /// Objects propose, the scan refines.
    Fused,
}

impl Preset {
    /// Every preset, with its name.
    pub const ALL: [(Preset, &'static str); 4] = [
        (Preset::Glsor3dPaper, "glsor3d-paper"),
        (Preset::Objloc, "objloc"),
        (Preset::Scan, "scan"),
        (Preset::Fused, "fused"),
    ];

    /// The preset's name.
    #[must_use]
    pub fn name(self) -> &'static str {
        Preset::ALL
            .iter()
            .find(|(p, _)| *p == self)
            .map_or("objloc", |(_, n)| n)
    }
}

impl std::str::FromStr for Preset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Preset::ALL
            .iter()
            .find(|(_, n)| *n == s)
            .map(|(p, _)| *p)
            .ok_or_else(|| {
                let names: Vec<&str> = Preset::ALL.iter().map(|(_, n)| *n).collect();
                format!("unknown preset `{s}`, expected one of {}", names.join(", "))
            })
    }
}

/// The appearance adjustments of the `objloc` preset (chosen on the GLSOR-3D experiment's
/// seeds 1–5; README, "Held-out seeds").
const OBJLOC_APPEARANCE: Calibration = Calibration {
    outlier: 0.3,
    view_blur_deg: 0.0,
    class_blend: 0.3,
};

/// Eq. 4's precise component of the `objloc` preset (the GLSOR-3D experiment's).
const OBJLOC_PRECISE: PrecisePosition = PrecisePosition {
    sigma: 0.03,
    weight: 0.2,
};

/// Particles per m² of free space at the `scan` preset's uniform start
/// ([`FilterConfig::start_density`]; 325 000 over the intel map's 650 m²): with 2000 the
/// first scan of a real log picks the truth out in 1–4 of 10 windows. Chosen on the tuning
/// windows of `experiment carmen-global` (500, 1000 and 1500 tried; README, "Global
/// localization on real laser logs").
pub const SCAN_START_DENSITY: f64 = 500.0;

/// The `scan` preset's exponent of the scan likelihood ([`ScanEvidenceConfig::exponent`]):
/// with 1, one scan of a real log often scores a look-alike place above the truth and the
/// first resampling keeps only the look-alike. Chosen with [`SCAN_START_CLIMB`] on the tuning
/// windows of `experiment carmen-global` at seeds 1 and 101 (beam model: 13 of 20 tuning runs
/// with 1 and no climb, 20 of 20 with 0.3 and 20 000 climbs; README, "Global localization on
/// real laser logs").
pub const SCAN_EXPONENT: f64 = 0.3;

/// The heaviest candidates of the `scan` preset's dense start climbed to their scan
/// likelihood's peak ([`ScanEvidenceConfig::start_climb`]; chosen with [`SCAN_EXPONENT`]).
pub const SCAN_START_CLIMB: usize = 20_000;

impl Default for LocalizerConfig {
    /// The `objloc` preset.
    fn default() -> Self {
        LocalizerConfig::preset(Preset::Objloc)
    }
}

impl LocalizerConfig {
    /// A preset's configuration.
    #[must_use]
    pub fn preset(preset: Preset) -> Self {
        let base = LocalizerConfig {
            version: CONFIG_VERSION,
            evidence: Evidence::Auto,
            filter: FilterConfig::default(),
            objects: ObjectEvidenceConfig::default(),
            perception: PerceptionConfig::default(),
            scan: ScanEvidenceConfig::default(),
            hypotheses: HypothesisConfig::default(),
            place: PlaceConfig::default(),
        };
        match preset {
            Preset::Objloc => base,
            Preset::Glsor3dPaper => LocalizerConfig {
                evidence: Evidence::Objects,
                objects: ObjectEvidenceConfig {
                    update: ObjectUpdate::Auto,
                    appearance: Calibration::default(),
                    surface_offsets: false,
                    precise: PrecisePosition {
                        weight: 0.0,
                        ..OBJLOC_PRECISE
                    },
                    size_aware: false,
                    footprints: false,
                },
                ..base
            },
            Preset::Scan => LocalizerConfig {
                evidence: Evidence::Scan,
                filter: FilterConfig {
                    start_density: Some(SCAN_START_DENSITY),
                    ..base.filter
                },
                scan: ScanEvidenceConfig {
                    exponent: SCAN_EXPONENT,
                    start_climb: SCAN_START_CLIMB,
                    ..base.scan
                },
                ..base
            },
            Preset::Fused => LocalizerConfig {
                evidence: Evidence::Fused,
                ..base
            },
        }
    }

    /// Parses a TOML configuration and checks it ([`Self::validate`]).
    pub fn from_toml(text: &str) -> Result<Self, LocalizerError> {
        let cfg: LocalizerConfig =
            toml::from_str(text).map_err(|e| LocalizerError::Config(one_line_toml(text, &e)))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Reads a TOML configuration file; errors name the file and the key.
    pub fn load(path: &Path) -> Result<Self, FormatError> {
        let text = std::fs::read_to_string(path).map_err(|e| FormatError::io(path, e))?;
        LocalizerConfig::from_toml(&text).map_err(|e| FormatError::file(path, e.to_string()))
    }

    /// The whole configuration as TOML, every key written, `version` first.
    #[must_use]
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("every field of the configuration serializes to TOML")
    }

    /// Checks every number the localizer relies on; the error names the key.
    pub fn validate(&self) -> Result<(), LocalizerError> {
        let bad = |key: &str, what: &str| Err(LocalizerError::Config(format!("`{key}`: {what}")));
        if self.version != CONFIG_VERSION {
            return bad(
                "version",
                &format!(
                    "is {}, this objloc reads version {CONFIG_VERSION}",
                    self.version
                ),
            );
        }
        if let Some((key, what)) = self.perception.depth_scan.invalid_field() {
            return bad(key, what);
        }
        let f = &self.filter;
        if f.particles == 0 {
            return bad("filter.particles", "must be at least 1");
        }
        if f.particles > MAX_PARTICLES {
            return bad(
                "filter.particles",
                &format!("must be at most {MAX_PARTICLES}"),
            );
        }
        if let Some(d) = f.start_density
            && !(d.is_finite() && d > 0.0)
        {
            return bad(
                "filter.start_density",
                "must be a positive density (particles per m²)",
            );
        }
        if !(f.update.sigma_position.is_finite() && f.update.sigma_position > 0.0) {
            return bad(
                "filter.update.sigma_position",
                "must be a positive distance",
            );
        }
        if !(f.update.gate_sigmas.is_finite() && f.update.gate_sigmas > 0.0) {
            return bad("filter.update.gate_sigmas", "must be positive");
        }
        if !(0.0..1.0).contains(&f.update.footprint_outlier) {
            return bad("filter.update.footprint_outlier", "must lie in [0, 1)");
        }
        if !(f.update.structure_density.is_finite() && f.update.structure_density >= 0.0) {
            return bad(
                "filter.update.structure_density",
                "must be a non-negative density (per m²)",
            );
        }
        if !(0.0..=1.0).contains(&f.outside_free_space) {
            return bad("filter.outside_free_space", "must lie in [0, 1]");
        }
        if !(0.0..=1.0).contains(&f.resample_threshold) {
            return bad("filter.resample_threshold", "must lie in [0, 1]");
        }
        let a = &self.objects.appearance;
        for (key, v) in [
            ("objects.appearance.outlier", a.outlier),
            ("objects.appearance.class_blend", a.class_blend),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return bad(key, "must lie in [0, 1]");
            }
        }
        if !(a.view_blur_deg.is_finite() && a.view_blur_deg >= 0.0) {
            return bad(
                "objects.appearance.view_blur_deg",
                "must be a non-negative angle",
            );
        }
        let p = &self.objects.precise;
        if !(p.sigma.is_finite() && p.sigma > 0.0) {
            return bad("objects.precise.sigma", "must be a positive distance");
        }
        if !(0.0..=1.0).contains(&p.weight) {
            return bad("objects.precise.weight", "must lie in [0, 1]");
        }
        if !(self.scan.exponent > 0.0 && self.scan.exponent <= 1.0) {
            return bad("scan.exponent", "must lie in (0, 1]");
        }
        let c = &self.scan.fused_clutter;
        if !(c.density.is_finite() && c.density >= 0.0) {
            return bad("scan.fused_clutter.density", "must be non-negative");
        }
        if !(c.detection_probability > 0.0 && c.detection_probability <= 1.0) {
            return bad(
                "scan.fused_clutter.detection_probability",
                "must lie in (0, 1]",
            );
        }
        let pl = &self.place;
        if !(0.0..=1.0).contains(&pl.min_inlier_share) {
            return bad("place.min_inlier_share", "must lie in [0, 1]");
        }
        if !(pl.reset_std_m.is_finite() && pl.reset_std_m >= 0.0) {
            return bad("place.reset_std_m", "must be a non-negative distance");
        }
        if !(pl.reset_std_deg.is_finite() && pl.reset_std_deg >= 0.0) {
            return bad("place.reset_std_deg", "must be a non-negative angle");
        }
        if let ScanGate::Narrowed { min_clustered, .. } = self.scan.gate
            && !(0.0..=1.0).contains(&min_clustered)
        {
            return bad("scan.gate.narrowed.min_clustered", "must lie in [0, 1]");
        }
        Ok(())
    }
}

/// The most particles a configuration may ask for (the filter is measured up to 10⁶).
pub const MAX_PARTICLES: usize = 10_000_000;

/// A TOML error on one line: the key path and what is wrong.
/// A TOML error as one line that names the key, as `` `filter.particles`: invalid value … ``:
/// the key is the one written on the line the error points at, inside the nearest `[table]`
/// header above it (every file `to_toml` writes, and any hand-written one in that layout).
fn one_line_toml(text: &str, e: &toml::de::Error) -> String {
    let msg = e.message().trim().replace('\n', " ");
    let Some(span) = e.span() else { return msg };
    let start = span.start.min(text.len());
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let line_no = text[..line_start].matches('\n').count() + 1;
    let line = text[line_start..].lines().next().unwrap_or("");
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"'))
        .filter(|k| !k.is_empty() && !k.starts_with('['));
    let table = text[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && l.ends_with(']'))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim());
    match (table, key) {
        (Some(t), Some(k)) => format!("`{t}.{k}`: {msg} (line {line_no})"),
        (None, Some(k)) => format!("`{k}`: {msg} (line {line_no})"),
        _ => format!("{msg} (line {line_no})"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_toml_type_error_names_its_key_and_line() {
        let text = LocalizerConfig::default()
            .to_toml()
            .replace("particles = 2000", "particles = -3");
        assert!(
            text.contains("particles = -3"),
            "the default has 2000 particles"
        );
        let e = LocalizerConfig::from_toml(&text).unwrap_err().to_string();
        let line = text
            .lines()
            .position(|l| l.starts_with("particles = -3"))
            .unwrap()
            + 1;
        assert!(e.contains("`filter.particles`"), "{e}");
        assert!(e.contains(&format!("(line {line})")), "{e}");
        let e = LocalizerConfig::from_toml("version = \"one\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("`version`") && e.contains("(line 1)"), "{e}");
    }

    #[test]
    fn every_preset_round_trips_through_toml() {
        for (p, name) in Preset::ALL {
            let cfg = LocalizerConfig::preset(p);
            let text = cfg.to_toml();
            let back = LocalizerConfig::from_toml(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(back, cfg, "{name}");
            assert_eq!(name.parse::<Preset>().unwrap(), p);
        }
    }

    #[test]
    fn presets_differ_where_they_say() {
        let paper = LocalizerConfig::preset(Preset::Glsor3dPaper);
        let ours = LocalizerConfig::preset(Preset::Objloc);
        assert_eq!(paper.objects.appearance, Calibration::default());
        assert!(!paper.objects.surface_offsets && paper.objects.precise.weight == 0.0);
        assert_eq!(ours.objects.appearance.class_blend, 0.3);
        assert_eq!(ours.filter, FilterConfig::default());
        let scan = LocalizerConfig::preset(Preset::Scan);
        assert_eq!(scan.evidence, Evidence::Scan);
        assert_eq!(scan.filter.start_density, Some(SCAN_START_DENSITY));
        assert_eq!(ours.filter.start_density, None);
    }

    #[test]
    fn a_minimal_file_is_the_defaults_of_each_section() {
        let cfg = LocalizerConfig::from_toml("version = 1\n").unwrap();
        assert_eq!(cfg, LocalizerConfig::preset(Preset::Objloc));
        let cfg = LocalizerConfig::from_toml("version = 1\n[filter]\nparticles = 500\n").unwrap();
        assert_eq!(cfg.filter.particles, 500);
    }

    #[test]
    fn bad_files_are_refused_with_the_key_named() {
        for (text, key) in [
            ("", "version"),
            ("version = 2\n", "version"),
            ("version = 1\n[filter]\nparticles = 0\n", "filter.particles"),
            ("version = 1\n[filter]\nparticels = 10\n", "particels"),
            ("version = 1\nevidence = \"laser\"\n", "laser"),
            (
                "version = 1\n[objects.appearance]\nclass_blend = 2.0\n",
                "objects.appearance.class_blend",
            ),
            (
                "version = 1\n[objects.precise]\nsigma = -1.0\nweight = 0.2\n",
                "objects.precise.sigma",
            ),
            (
                "version = 1\n[filter.update]\nfootprint_outlier = 1.0\n",
                "filter.update.footprint_outlier",
            ),
            (
                "version = 1\n[filter.update]\nstructure_density = -1.0\n",
                "filter.update.structure_density",
            ),
            (
                "version = 1\n[filter]\noutside_free_space = 1.5\n",
                "filter.outside_free_space",
            ),
            (
                "version = 1\n[place]\nreset_std_m = -0.1\n",
                "place.reset_std_m",
            ),
            (
                "version = 1\n[place]\nmin_inlier_share = 2.0\n",
                "place.min_inlier_share",
            ),
            ("version = 1\n[place]\nssm = \"slow\"\n", "slow"),
            ("version = 1\n[scan]\nexponent = 0.0\n", "scan.exponent"),
            ("version = 1\n[scan]\nexponent = 1.5\n", "scan.exponent"),
            ("version = 1\n[scan]\nstart_climb = -1\n", "start_climb"),
        ] {
            let e = LocalizerConfig::from_toml(text).unwrap_err().to_string();
            assert!(e.contains(key), "{text:?}: {e}");
        }
    }
}
