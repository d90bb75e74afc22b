//! [`Localizer`]: the one online localizer every driver runs (the CLI, the experiments, a ROS
//! node, the Python binding). It holds the particle filter and everything the update needs,
//! and takes stamped inputs one at a time.
//!
//! Per sensor input, in this order:
//! 1. check the stamp (inputs in stamp order, odometry first) and every value (finite);
//! 2. a depth frame is perceived ([`objloc_perception::frame_perception`]): segmentation with
//!    the minimum segment size scaled to the frame's resolution, `T̃` per view, the views
//!    within the object sensor's range and field of view, a PVHK descriptor per complete view;
//! 3. each descriptor is compared with the model band nearest its range, and the appearance
//!    rows adjusted in the documented order (view blur, class-level blend β, outliers ε;
//!    [`objloc_perception::appearance::frame_appearance_banded`]);
//! 4. one filter step (GLSOR-3D Sec. II-B): predict by the odometry since the last step,
//!    weigh by Eq. 3–7 (with the models' surface offsets and Eq. 4's precise component when
//!    configured), and, with fused evidence once the gate opened, by the scan; estimate;
//!    resample; recover (augmented MCL, observation seeding);
//! 5. with fused evidence, each hypothesis is refined by ICP against the walls
//!    ([`crate::scan_refinement`]); the answer is the heaviest.

use crate::config::{Evidence, LocalizerConfig, ObjectUpdate, ScanGate, ScanModel};
use crate::error::LocalizerError;
use crate::inputs::{DetectedClass, Detection, PlanarScan, robot_frame_beams};
use crate::map_bundle::MapBundle;
use crate::scan_refinement::{ScanMap, refine_hypotheses};
use crate::surface_offsets::{library_footprints, library_offsets};
use objloc_core::Se2;
use objloc_core::dataset::ObjectObservation;
use objloc_hybrid::{HybridResult, LocalizeError, Observation};
use objloc_mesh::DepthImage;
use objloc_perception::appearance::{class_models, frame_appearance_banded};
use objloc_perception::frame_perception::{FramePerceptionConfig, perceive_frame};
use objloc_perception::partial_view::FrameCamera;
use objloc_pf::detection_covariance::{NO_COVARIANCE, is_valid_covariance};
use objloc_pf::free_space::FreeSpace;
use objloc_pf::hypotheses::{Hypotheses, cluster_particles};
use objloc_pf::object_update::Observed;
use objloc_pf::scan_beams::BeamScan;
use objloc_pf::scan_distance_field::DistanceField;
use objloc_pf::scan_hill_climb::climb_heaviest;
use objloc_pf::{
    Appearance, FilterConfig, Health, ParticleFilter, Particles, StepReport, UpdateModel,
};
use serde::Serialize;

/// The localizer's answer after a sensor input.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LocalizerEstimate {
    /// The input's stamp (seconds).
    pub stamp: f64,
    /// The pose reported: the anchor estimate, or with fused evidence the heaviest refined
    /// hypothesis.
    pub pose: Se2,
    /// Row-major 3×3 covariance of (x, y, θ) around the estimate (θ deviations wrapped).
    pub covariance: [f64; 9],
    /// Every place still possible, heaviest first (weight, mean with wrapped yaw, covariance).
    pub hypotheses: Hypotheses,
    /// Whether the estimate can be trusted (the failure flag); also in `step`, where JSON
    /// carries it.
    #[serde(skip)]
    pub health: Health,
    /// The filter step: evidence, effective sample size, resampling, injected particles.
    #[serde(flatten)]
    pub step: StepReport,
    /// Object observations weighed at this step.
    pub objects_used: usize,
    /// Whether the scan weighed the particles at this step.
    pub scan_used: bool,
}

/// The online localizer.
///
/// ```
/// use objloc_core::Se2;
/// use objloc_core::object_map::{Bounds, MapObject, ObjectMap};
/// use objloc_localizer::{Detection, DetectedClass, Localizer, LocalizerConfig, MapBundle};
///
/// let object = |id, x, y| MapObject { id, class: "chair".into(), x, y, theta: 0.0, radius: None };
/// let map = ObjectMap {
///     version: 1,
///     bounds: Bounds { min: [0.0, 0.0], max: [6.0, 5.0] },
///     free_space: None,
///     objects: vec![object(1, 0.8, 1.0), object(2, 5.2, 0.7), object(3, 4.1, 4.2), object(4, 1.6, 3.5)],
/// };
/// let mut cfg = LocalizerConfig::default();
/// cfg.filter.particles = 1000;
/// let mut loc = Localizer::new(MapBundle::objects(map.clone()), cfg, 7).unwrap();
/// let mut last = None;
/// for t in 0..30 {
///     let a = 0.1 * t as f64;
///     let truth = Se2::new(3.0 + a.cos(), 2.5 + a.sin(), a + std::f64::consts::FRAC_PI_2);
///     let stamp = f64::from(t);
///     loc.odometry(stamp, truth).unwrap(); // exact odometry here
///     let seen: Vec<Detection> = map.objects.iter().map(|o| {
///         let p = truth.inverse().transform_point([o.x, o.y]);
///         Detection { position: [p[0], p[1], 0.0], class: DetectedClass::Unknown, descriptor: None, covariance: None }
///     }).collect();
///     last = Some((loc.detections(stamp, &seen).unwrap(), truth));
/// }
/// let (estimate, truth) = last.unwrap();
/// assert!(estimate.pose.distance(&truth) < 0.3, "{estimate:?}");
/// // Inputs must come in stamp order.
/// assert!(loc.detections(3.0, &[]).is_err());
/// ```
#[derive(Debug)]
pub struct Localizer {
    cfg: LocalizerConfig,
    map: MapBundle,
    filter: ParticleFilter,
    evidence: Evidence,
    /// For each map class (the filter's order), its model's index (`None`: a class the
    /// library has no model of, whose appearance is neutral).
    class_models: Option<Vec<Option<usize>>>,
    scan_map: Option<ScanMap>,
    /// The grid's walls, which explain views that are pieces of the building (with footprints;
    /// `objloc_pf::footprint_likelihood`, "Views of the walls").
    walls: Option<DistanceField>,
    gate_open: bool,
    odometry: Option<(f64, Se2)>,
    last_input: Option<(&'static str, f64)>,
    last_of_kind: [Option<f64>; 4],
    seed: u64,
    /// Place observations localized so far (the next one's seed is `seed + places`).
    places: u64,
}

const DEPTH: usize = 0;
const SCAN: usize = 1;
const DETECTIONS: usize = 2;
const PLACE: usize = 3;
const KIND_NAMES: [&str; 4] = ["depth frame", "scan", "detections", "place observation"];

/// What a place observation gave ([`Localizer::place`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PlaceEstimate {
    /// The localizer's answer: with a fix, its pose, and the filter's belief reset around it;
    /// without one, the filter's prediction (as after a sensor that saw nothing).
    pub estimate: LocalizerEstimate,
    /// The hybrid map's answer (Sec. 4: node, pose in node and in the map, Eq. 28's
    /// confidence, whether it fell back to the coarse pose, candidates, stage times), or why
    /// it gave none.
    pub fix: Result<HybridResult, LocalizeError>,
}

impl Localizer {
    /// A localizer over `map` with particles spread uniformly over its free space (the
    /// grid's free cells when the bundle has a grid).
    pub fn new(map: MapBundle, cfg: LocalizerConfig, seed: u64) -> Result<Self, LocalizerError> {
        cfg.validate()?;
        let evidence = match (cfg.evidence, map.grid.is_some()) {
            (Evidence::Auto, true) => Evidence::Fused,
            (Evidence::Auto, false) => Evidence::Objects,
            (e @ (Evidence::Scan | Evidence::Fused), false) => {
                return Err(LocalizerError::Map(format!(
                    "evidence `{}` needs an occupancy grid (a map_server YAML) in the map bundle",
                    if e == Evidence::Scan { "scan" } else { "fused" }
                )));
            }
            (e, _) => e,
        };
        let mut filter_cfg = cfg.filter;
        if evidence == Evidence::Fused && cfg.scan.fused_clutter.density > 0.0 {
            filter_cfg.update.clutter = Some(cfg.scan.fused_clutter);
        }
        let class_models = match &map.models {
            Some(lib) => {
                let index = objloc_pf::landmark_index::LandmarkIndex::new(&map.objects, 1.0);
                Some(class_models(&lib.bands()[0].library, &index.classes)?)
            }
            None => None,
        };
        let offsets = match (
            &map.surface_offsets,
            &map.models,
            cfg.objects.surface_offsets,
        ) {
            (Some(o), _, _) => Some(o.clone()),
            (None, Some(lib), true) => library_offsets(lib, &map.objects),
            _ => None,
        };
        if offsets.is_some() && cfg.objects.precise.weight > 0.0 {
            filter_cfg.update.precise = Some(cfg.objects.precise);
        }
        let free = match &map.grid {
            Some(grid) => FreeSpace::with_grid(&map.objects, grid),
            None => FreeSpace::new(&map.objects),
        };
        let mut filter = ParticleFilter::with_free_space(&map.objects, free, filter_cfg, seed)?;
        if offsets.is_some() {
            filter.set_observation_offsets(offsets)?;
        } else if cfg.objects.size_aware
            && let Some(table) = map
                .models
                .as_ref()
                .and_then(|lib| library_offsets(lib, &map.objects))
        {
            // Where the offsets are not applied, the objects' sizes widen Eq. 4 instead.
            filter.set_extent_variances(Some(table.second_moments()));
        }
        if cfg.objects.footprints
            && let Some(footprints) = map
                .models
                .as_ref()
                .and_then(|lib| library_footprints(lib, &map.objects))
            && !filter.set_footprints(Some(footprints))
        {
            return Err(LocalizerError::Map(
                "the model library holds a footprint that is not finite".into(),
            ));
        }
        let walls = match &map.grid {
            Some(grid) if cfg.objects.footprints => Some(DistanceField::from_occupancy(
                grid,
                filter_cfg.update.gate_radius(),
            )?),
            _ => None,
        };
        let scan_map = match (&map.grid, evidence) {
            (Some(grid), Evidence::Scan | Evidence::Fused) => Some(ScanMap::new(
                grid,
                cfg.scan.likelihood_field,
                cfg.scan.beam,
            )?),
            _ => None,
        };
        Ok(Localizer {
            gate_open: evidence == Evidence::Scan || matches!(cfg.scan.gate, ScanGate::Always),
            cfg,
            map,
            filter,
            evidence,
            class_models,
            scan_map,
            walls,
            odometry: None,
            last_input: None,
            last_of_kind: [None; 4],
            seed,
            places: 0,
        })
    }

    /// The map classes the model library has no model of (their appearance is neutral:
    /// `objloc_perception::appearance::neutral_log`); empty without a library.
    #[must_use]
    pub fn unmodelled_classes(&self) -> Vec<&str> {
        let Some(models) = &self.class_models else {
            return Vec::new();
        };
        self.filter
            .index()
            .classes
            .iter()
            .zip(models)
            .filter(|(_, m)| m.is_none())
            .map(|(c, _)| c.as_str())
            .collect()
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &LocalizerConfig {
        &self.cfg
    }

    /// The evidence weighed (`auto` resolved).
    #[must_use]
    pub fn evidence(&self) -> Evidence {
        self.evidence
    }

    /// The map bundle.
    #[must_use]
    pub fn map(&self) -> &MapBundle {
        &self.map
    }

    /// The filter's configuration as it runs (with the fused clutter and precise component
    /// applied).
    #[must_use]
    pub fn filter_config(&self) -> &FilterConfig {
        self.filter.config()
    }

    /// Whether the filter expects objects where their models' surface offsets say.
    #[must_use]
    pub fn uses_surface_offsets(&self) -> bool {
        self.filter.index().observation_offsets().is_some()
    }

    /// True when views with floor points are weighed against the objects' footprints
    /// (`objects.footprints` with a model library that measured them).
    #[must_use]
    pub fn uses_footprints(&self) -> bool {
        self.filter.index().has_footprints()
    }

    /// The particles (x, y, θ, weight).
    #[must_use]
    pub fn particles(&self) -> &Particles {
        self.filter.particles()
    }

    /// The update a depth frame or a detection list with descriptors is weighed by.
    #[must_use]
    pub fn object_update(&self) -> UpdateModel {
        match (self.cfg.objects.update, self.class_models.is_some()) {
            (ObjectUpdate::Auto, true) | (ObjectUpdate::Glsor3d, _) => UpdateModel::Glsor3d,
            (ObjectUpdate::Auto, false) | (ObjectUpdate::Position, _) => UpdateModel::Position,
            (ObjectUpdate::Class, _) => UpdateModel::Class,
        }
    }

    /// Odometry: the robot's pose in its odometry frame at `stamp`. The filter predicts by
    /// the increment between the odometry poses of consecutive sensor steps (the last
    /// odometry at or before each sensor input).
    pub fn odometry(&mut self, stamp: f64, pose: Se2) -> Result<(), LocalizerError> {
        const INPUT: &str = "odometry";
        check_stamp(INPUT, stamp)?;
        if let Some((last, _)) = self.odometry
            && stamp <= last
        {
            return Err(if stamp == last {
                LocalizerError::RepeatedStamp {
                    input: INPUT,
                    stamp,
                }
            } else {
                LocalizerError::OutOfOrder {
                    input: INPUT,
                    stamp,
                    last_input: INPUT,
                    last,
                }
            });
        }
        if let Some((last_input, last)) = self.last_input
            && stamp < last
        {
            return Err(LocalizerError::OutOfOrder {
                input: INPUT,
                stamp,
                last_input,
                last,
            });
        }
        for (field, v) in [("x", pose.x), ("y", pose.y), ("theta", pose.theta)] {
            if !v.is_finite() {
                return Err(bad(INPUT, stamp, field, "is not a finite number"));
            }
        }
        self.odometry = Some((stamp, pose));
        Ok(())
    }

    /// A depth frame (`objloc_mesh::DepthImage`, metres, 0 = no data) and the camera that took
    /// it: perceived, then weighed as objects — and, when the evidence weighs scans and the map
    /// has a grid, as the planar scan it holds ([`Self::depth_beams`]), in the same step.
    pub fn depth(
        &mut self,
        stamp: f64,
        depth: &DepthImage,
        camera: &FrameCamera,
    ) -> Result<LocalizerEstimate, LocalizerError> {
        self.admit(DEPTH, stamp)?;
        let objects = self.perceive(stamp, depth, camera)?;
        let beams = self.depth_beams(depth, camera);
        self.step(DEPTH, stamp, Some(&objects), None, beams.as_ref())
    }

    /// The planar scan a depth frame gives ([`crate::depth_scan`]), when the evidence weighs
    /// scans, the map has a grid and `perception.depth_scan` is enabled.
    #[must_use]
    pub fn depth_beams(&self, depth: &DepthImage, camera: &FrameCamera) -> Option<BeamScan> {
        let cfg = &self.cfg.perception.depth_scan;
        (cfg.enabled && self.scan_map.is_some() && self.evidence != Evidence::Objects)
            .then(|| crate::depth_scan::depth_scan(depth, camera, cfg))
    }

    /// The observations `objloc` perceives in one depth frame (no filter step): what
    /// [`Self::depth`] weighs, and what a caller weighs together with a scan
    /// ([`Self::observations_and_scan`]). The frame must match its camera (size, a finite
    /// transform).
    pub fn perceive(
        &self,
        stamp: f64,
        depth: &DepthImage,
        camera: &FrameCamera,
    ) -> Result<Vec<ObjectObservation>, LocalizerError> {
        let k = camera.intrinsics;
        if (depth.width, depth.height) != (k.width, k.height) {
            return Err(bad(
                KIND_NAMES[DEPTH],
                stamp,
                "image",
                &format!(
                    "is {}×{} pixels but the camera's intrinsics are for {}×{}",
                    depth.width, depth.height, k.width, k.height
                ),
            ));
        }
        if !camera
            .robot_from_camera
            .translation
            .vector
            .iter()
            .all(|v| v.is_finite())
            || !camera
                .robot_from_camera
                .rotation
                .coords
                .iter()
                .all(|v| v.is_finite())
        {
            return Err(bad(
                KIND_NAMES[DEPTH],
                stamp,
                "robot_from_camera",
                "is not a finite transform",
            ));
        }
        let p = &self.cfg.perception;
        let segmentation = p.segmentation_for(depth.width, depth.height);
        let pvhk = match (self.object_update(), &self.map.models) {
            (UpdateModel::Position, _) | (_, None) => None,
            (_, Some(lib)) => lib.models().first().map(|m| m.pvhk.clone()),
        };
        let cfg = FramePerceptionConfig {
            segmentation,
            pvhk,
            describe_border_views: p.describe_border_views,
        };
        perceive_frame(depth, camera, &self.cfg.filter.health.view.sensor, &cfg)
            .map_err(|source| LocalizerError::Segmentation { stamp, source })
    }

    /// Object observations perceived elsewhere (`T̃` in the robot frame, optional PVHK
    /// descriptor), weighed as a depth frame's: what a dataset of observations holds.
    pub fn observations(
        &mut self,
        stamp: f64,
        objects: &[ObjectObservation],
    ) -> Result<LocalizerEstimate, LocalizerError> {
        self.admit(DEPTH, stamp)?;
        check_positions(KIND_NAMES[DEPTH], stamp, objects.iter().map(|o| o.position))?;
        check_ground_points(KIND_NAMES[DEPTH], stamp, objects)?;
        check_covariances(
            KIND_NAMES[DEPTH],
            stamp,
            objects.iter().map(|o| o.covariance.as_ref()),
        )?;
        self.step(DEPTH, stamp, Some(objects), None, None)
    }

    /// A planar range scan, weighed against the occupancy grid's walls.
    pub fn scan(
        &mut self,
        stamp: f64,
        scan: &PlanarScan,
    ) -> Result<LocalizerEstimate, LocalizerError> {
        self.admit(SCAN, stamp)?;
        let beams = self.check_scan(stamp, scan)?;
        self.step(SCAN, stamp, None, None, Some(&beams))
    }

    /// A depth frame's observations and a scan taken together (one filter step weighs both):
    /// what a synchronized camera and laser, or a dataset with both, give.
    pub fn observations_and_scan(
        &mut self,
        stamp: f64,
        objects: &[ObjectObservation],
        scan: &PlanarScan,
    ) -> Result<LocalizerEstimate, LocalizerError> {
        let beams = self.check_scan(stamp, scan)?;
        self.observations_and_beams(stamp, objects, &beams)
    }

    /// [`Self::observations_and_scan`] with the scan's beams already in the robot frame
    /// (bearing and range from the robot's origin; `None` = no return), as a simulator or a
    /// scan already transformed gives them.
    pub fn observations_and_beams(
        &mut self,
        stamp: f64,
        objects: &[ObjectObservation],
        beams: &BeamScan,
    ) -> Result<LocalizerEstimate, LocalizerError> {
        self.admit(DEPTH, stamp)?;
        check_positions(KIND_NAMES[DEPTH], stamp, objects.iter().map(|o| o.position))?;
        check_ground_points(KIND_NAMES[DEPTH], stamp, objects)?;
        check_covariances(
            KIND_NAMES[DEPTH],
            stamp,
            objects.iter().map(|o| o.covariance.as_ref()),
        )?;
        self.admit(SCAN, stamp)?;
        for (b, r) in beams.bearings.iter().zip(&beams.ranges) {
            if !b.is_finite() || r.is_some_and(|r| !(r.is_finite() && r >= 0.0)) {
                return Err(bad(
                    KIND_NAMES[SCAN],
                    stamp,
                    "beams",
                    "holds a bearing or range that is not finite",
                ));
            }
        }
        self.require_grid(stamp)?;
        self.step(DEPTH, stamp, Some(objects), None, Some(beams))
            .inspect(|_| self.last_of_kind[SCAN] = Some(stamp))
    }

    /// Detections from an external detector: positions in the robot frame, classes or class
    /// scores, optional PVHK descriptors.
    pub fn detections(
        &mut self,
        stamp: f64,
        detections: &[Detection],
    ) -> Result<LocalizerEstimate, LocalizerError> {
        const INPUT: &str = "detections";
        self.admit(DETECTIONS, stamp)?;
        check_positions(
            INPUT,
            stamp,
            detections.iter().map(|d| [d.position[0], d.position[1]]),
        )?;
        for (n, d) in detections.iter().enumerate() {
            if !d.position[2].is_finite() {
                return Err(bad(
                    INPUT,
                    stamp,
                    &format!("[{n}].position.z"),
                    "is not a finite number",
                ));
            }
            if let DetectedClass::Scores(s) = &d.class
                && let Some((c, _)) = s.iter().find(|(_, p)| !(p.is_finite() && *p >= 0.0))
            {
                return Err(bad(
                    INPUT,
                    stamp,
                    &format!("[{n}].class.{c}"),
                    "is not a finite, non-negative score",
                ));
            }
            if let Some(v) = &d.descriptor
                && v.iter().any(|x| !x.is_finite())
            {
                return Err(bad(
                    INPUT,
                    stamp,
                    &format!("[{n}].descriptor"),
                    "holds a value that is not finite",
                ));
            }
        }
        check_covariances(
            INPUT,
            stamp,
            detections.iter().map(|d| d.covariance.as_ref()),
        )?;
        let objects: Vec<ObjectObservation> = detections
            .iter()
            .map(|d| ObjectObservation {
                position: [d.position[0], d.position[1]],
                class: None,
                descriptor: d.descriptor.clone(),
                partial_view: None,
                covariance: d.covariance,
                ground_points: Vec::new(),
                truth: None,
            })
            .collect();
        let appearance = self.detection_appearance(detections, &objects)?;
        self.step(DETECTIONS, stamp, Some(&objects), Some(appearance), None)
    }

    /// A place observation against the map bundle's hybrid map (Park et al. 2009 Sec. 4):
    /// the features the robot perceived with their 3D points in the robot frame, and the
    /// 360-bin horizontal depth map (`objloc_hybrid::Observation`; a robot's own is read by
    /// `Observation::load`). Recognition, candidate nodes, the RANSAC SVD coarse pose and the
    /// SSM fine pose over all candidates ([`objloc_hybrid::localize()`], `[place]` settings) give
    /// a global fix; the filter's belief is then replaced by particles around it
    /// ([`objloc_pf::ParticleFilter::reset_around`]), so that odometry, scans and objects track
    /// from there. When the map gives no fix (nothing recognized), the filter predicts and
    /// carries on.
    ///
    /// The first place observation is localized with the localizer's seed, the k-th (from 0)
    /// with seed + k: a localizer seeded S answers its first place observation exactly as
    /// `objloc hybrid localize --seed S` does.
    pub fn place(
        &mut self,
        stamp: f64,
        observation: &Observation,
    ) -> Result<PlaceEstimate, LocalizerError> {
        self.admit(PLACE, stamp)?;
        if let Some((field, what)) = observation.invalid_field() {
            return Err(bad(KIND_NAMES[PLACE], stamp, &field, &what));
        }
        let Some(map) = self.map.hybrid.as_ref() else {
            return Err(LocalizerError::Unusable {
                input: KIND_NAMES[PLACE],
                stamp,
                what: "the map bundle has no hybrid map to localize it in".into(),
            });
        };
        if let Some(f) = observation.features.first()
            && f.descriptor.len() != map.descriptor_dim
        {
            return Err(bad(
                KIND_NAMES[PLACE],
                stamp,
                "features[0].descriptor",
                &format!(
                    "has {} values but the hybrid map's descriptors have {}",
                    f.descriptor.len(),
                    map.descriptor_dim
                ),
            ));
        }
        let fix = objloc_hybrid::localize(
            map,
            observation,
            &self.cfg.place.localize_config(),
            self.seed.wrapping_add(self.places),
        );
        let odometry = self.odometry.map(|(_, p)| p).expect("admit checked it");
        let estimate = match &fix {
            Ok(r) => {
                let pl = &self.cfg.place;
                let std = [
                    pl.reset_std_m,
                    pl.reset_std_m,
                    pl.reset_std_deg.to_radians(),
                ];
                let report = self
                    .filter
                    .reset_around(odometry, r.pose_in_world, std)
                    .map_err(|e| bad(KIND_NAMES[PLACE], stamp, "fix", &e.to_string()))?;
                self.place_answer(stamp, r.pose_in_world, report)
            }
            Err(_) => {
                let report = self.filter.step_other_sensor(odometry, |_| {});
                self.place_answer(stamp, report.estimate.pose, report)
            }
        };
        // Taken: the next place observation has the next seed.
        self.places += 1;
        self.last_of_kind[PLACE] = Some(stamp);
        self.last_input = Some((KIND_NAMES[PLACE], stamp));
        Ok(PlaceEstimate { estimate, fix })
    }

    /// The answer to a place observation: `pose`, and the particles as `report` left them
    /// (no object or scan weighed).
    fn place_answer(&self, stamp: f64, pose: Se2, report: StepReport) -> LocalizerEstimate {
        LocalizerEstimate {
            stamp,
            pose,
            covariance: report.estimate.covariance,
            hypotheses: cluster_particles(self.filter.particles(), &self.cfg.hypotheses),
            health: report.health,
            step: report,
            objects_used: 0,
            scan_used: false,
        }
    }

    /// Checks a sensor input's stamp against the inputs taken (recorded by [`Self::step`] once
    /// every check has passed, so a refused input changes nothing).
    fn admit(&mut self, kind: usize, stamp: f64) -> Result<(), LocalizerError> {
        let input = KIND_NAMES[kind];
        check_stamp(input, stamp)?;
        if self.odometry.is_none() {
            return Err(LocalizerError::NoOdometry { input, stamp });
        }
        if let Some(last) = self.last_of_kind[kind]
            && stamp == last
        {
            return Err(LocalizerError::RepeatedStamp { input, stamp });
        }
        if let Some((last_input, last)) = self.last_input
            && stamp < last
        {
            return Err(LocalizerError::OutOfOrder {
                input,
                stamp,
                last_input,
                last,
            });
        }
        if let Some((odom, _)) = self.odometry
            && stamp < odom
        {
            return Err(LocalizerError::OutOfOrder {
                input,
                stamp,
                last_input: "odometry",
                last: odom,
            });
        }
        Ok(())
    }

    fn check_scan(&self, stamp: f64, scan: &PlanarScan) -> Result<BeamScan, LocalizerError> {
        if let Some((field, what)) = scan.invalid_field() {
            return Err(bad(KIND_NAMES[SCAN], stamp, field, what));
        }
        self.require_grid(stamp)?;
        Ok(robot_frame_beams(scan))
    }

    /// A scan needs a grid to weigh it against, unless the evidence ignores scans.
    fn require_grid(&self, stamp: f64) -> Result<(), LocalizerError> {
        if self.scan_map.is_none() && self.evidence != Evidence::Objects {
            return Err(LocalizerError::Unusable {
                input: KIND_NAMES[SCAN],
                stamp,
                what: "the map bundle has no occupancy grid to weigh it against".into(),
            });
        }
        Ok(())
    }

    /// The appearance rows of a detection list: descriptors through the models (Eq. 7), class
    /// names and scores as `log p(c | detection)` per map class.
    fn detection_appearance(
        &self,
        detections: &[Detection],
        objects: &[ObjectObservation],
    ) -> Result<Appearance, LocalizerError> {
        let classes = self.filter.index().classes.clone();
        let any_class = detections.iter().any(|d| d.class != DetectedClass::Unknown);
        let with_descriptors =
            self.class_models.is_some() && objects.iter().any(|o| o.descriptor.is_some());
        let update = match self.cfg.objects.update {
            ObjectUpdate::Position => return Ok(Appearance::None),
            ObjectUpdate::Auto if with_descriptors => UpdateModel::Glsor3d,
            ObjectUpdate::Auto if any_class => UpdateModel::Class,
            ObjectUpdate::Auto => return Ok(Appearance::None),
            ObjectUpdate::Class => UpdateModel::Class,
            ObjectUpdate::Glsor3d => UpdateModel::Glsor3d,
        };
        let cal = self.cfg.objects.appearance;
        let mut app = match (&self.map.models, &self.class_models) {
            (Some(lib), Some(models)) if with_descriptors => {
                // The outlier mixture comes last, once class rows are in.
                let before_outliers = objloc_perception::appearance::Calibration {
                    outlier: 0.0,
                    ..cal
                };
                frame_appearance_banded(lib, models, objects, update, &before_outliers)?
            }
            _ => flat_appearance(update, objects.len(), classes.len()),
        };
        for (n, d) in detections.iter().enumerate() {
            if objects[n].descriptor.is_some() && with_descriptors {
                continue;
            }
            let Some(row) = class_log_probabilities(&d.class, &classes) else {
                continue;
            };
            set_class_row(&mut app, n, &row);
        }
        objloc_perception::appearance::robustify(&mut app, cal.outlier);
        Ok(app)
    }

    /// One filter step on what the input gave and the evidence admits.
    fn step(
        &mut self,
        kind: usize,
        stamp: f64,
        objects: Option<&[ObjectObservation]>,
        appearance: Option<Appearance>,
        scan: Option<&BeamScan>,
    ) -> Result<LocalizerEstimate, LocalizerError> {
        let objects = objects.filter(|_| self.evidence != Evidence::Scan);
        let scan = scan.filter(|_| self.evidence != Evidence::Objects);
        let odometry = self.odometry.map(|(_, p)| p).expect("admit checked it");
        let update = self.object_update();
        let appearance = match (appearance, objects, &self.map.models, &self.class_models) {
            (Some(a), _, _, _) => a,
            (None, Some(obs), Some(lib), Some(models)) if update != UpdateModel::Position => {
                frame_appearance_banded(lib, models, obs, update, &self.cfg.objects.appearance)?
            }
            (None, Some(_), None, _) if update != UpdateModel::Position => {
                return Err(LocalizerError::Map(format!(
                    "update `{update:?}` needs object models: give the map bundle a model library"
                )));
            }
            _ => Appearance::None,
        };
        let positions: Vec<[f64; 2]> = objects
            .unwrap_or_default()
            .iter()
            .map(|o| o.position)
            .collect();
        // One covariance per observation where any has one, else none.
        let covariances: Vec<[f64; 4]> = match objects {
            Some(obs) if obs.iter().any(|o| o.covariance.is_some()) => obs
                .iter()
                .map(|o| o.covariance.unwrap_or(NO_COVARIANCE))
                .collect(),
            _ => Vec::new(),
        };
        // Every check has passed: from here on the input is taken.
        self.last_of_kind[kind] = Some(stamp);
        self.last_input = Some((KIND_NAMES[kind], stamp));
        let mut scan_used = false;
        let (evidence, gate, hypotheses_cfg) =
            (self.evidence, self.cfg.scan.gate, self.cfg.hypotheses);
        let (model, exponent) = (self.cfg.scan.model, self.cfg.scan.exponent);
        let gate_open = &mut self.gate_open;
        let scan_map = self.scan_map.as_ref();
        let mut weigh_scan = |p: &mut Particles, used: &mut bool| {
            let (Some(beams), Some(map)) = (scan, scan_map) else {
                return;
            };
            if evidence == Evidence::Fused
                && !*gate_open
                && let ScanGate::Narrowed {
                    max_hypotheses,
                    min_clustered,
                } = gate
            {
                let h = cluster_particles(p, &hypotheses_cfg);
                *gate_open = !h.clusters.is_empty()
                    && h.clusters.len() <= max_hypotheses
                    && 1.0 - h.unclustered_weight >= min_clustered;
            }
            if *gate_open {
                *used = true;
                match model {
                    ScanModel::LikelihoodField => map.field.update_tempered(p, beams, exponent),
                    ScanModel::Beam => map.beam.update_tempered(p, beams, exponent),
                };
            }
        };
        let report = if let (Evidence::Scan, None, Some(beams), Some(map)) =
            (evidence, objects, scan, scan_map)
        {
            // Scans alone: the scan's own evidence drives recovery.
            scan_used = true;
            let (j, climb) = (self.cfg.filter.particles, self.cfg.scan.start_climb);
            // The dense start's first scan only (not KLD's larger sets, nor recovery's
            // candidates).
            let first = self.filter.steps() == 0;
            self.filter.step_scan(odometry, |p| {
                let dense = first && p.len() > j && climb > 0;
                match model {
                    ScanModel::LikelihoodField => {
                        let out = map.field.update_tempered(p, beams, exponent);
                        let ends = map.field.end_points(beams);
                        if dense {
                            climb_heaviest(p, climb, exponent, |x, y, t| {
                                map.field.log_likelihood(x, y, t, &ends)
                            });
                        }
                        (out, ends.len())
                    }
                    ScanModel::Beam => {
                        let out = map.beam.update_tempered(p, beams, exponent);
                        let used = beams.spread(map.beam.config().beams, true);
                        if dense {
                            climb_heaviest(p, climb, exponent, |x, y, t| {
                                map.beam.log_likelihood(x, y, t, beams, &used)
                            });
                        }
                        (out, used.len())
                    }
                }
            })
        } else if let Some(obs) = objects {
            // Each view's floor points, where any has them, for the footprint term (the
            // filter reads them only against footprints).
            let ground_points: Vec<Vec<[f64; 2]>> = if self.filter.index().has_footprints()
                && obs.iter().any(|o| !o.ground_points.is_empty())
            {
                obs.iter().map(|o| o.ground_points.clone()).collect()
            } else {
                Vec::new()
            };
            let observed = Observed {
                positions: &positions,
                covariances: &covariances,
                ground_points: &ground_points,
                appearance: &appearance,
                walls: self.walls.as_ref(),
            };
            self.filter
                .step_observed(odometry, observed, |p| weigh_scan(p, &mut scan_used))
        } else {
            self.filter
                .step_other_sensor(odometry, |p| weigh_scan(p, &mut scan_used))
        };
        let hypotheses = cluster_particles(self.filter.particles(), &self.cfg.hypotheses);
        let refine = self.cfg.scan.refine;
        let (pose, hypotheses) = match (scan, &self.scan_map) {
            (Some(beams), Some(map))
                if self.evidence == Evidence::Fused
                    && scan_used
                    && refine.max_hypotheses > 0
                    && !hypotheses.clusters.is_empty() =>
            {
                let refined = refine_hypotheses(
                    map,
                    beams,
                    self.filter.particles_mut(),
                    &hypotheses,
                    &refine,
                );
                (refined.clusters[0].mean, refined)
            }
            _ => (report.estimate.pose, hypotheses),
        };
        Ok(LocalizerEstimate {
            stamp,
            pose,
            covariance: report.estimate.covariance,
            hypotheses,
            health: report.health,
            step: report,
            objects_used: positions.len(),
            scan_used,
        })
    }
}

fn check_stamp(input: &'static str, stamp: f64) -> Result<(), LocalizerError> {
    if stamp.is_finite() {
        Ok(())
    } else {
        Err(bad(input, stamp, "stamp", "is not a finite number"))
    }
}

/// Every floor point of every observation finite, and no more than the footprint term reads.
fn check_ground_points(
    input: &'static str,
    stamp: f64,
    objects: &[ObjectObservation],
) -> Result<(), LocalizerError> {
    for (n, o) in objects.iter().enumerate() {
        if o.ground_points.len() > MAX_GROUND_POINTS {
            return Err(bad(
                input,
                stamp,
                &format!("[{n}].ground_points"),
                &format!(
                    "holds {} points, expected at most {MAX_GROUND_POINTS}",
                    o.ground_points.len()
                ),
            ));
        }
        if o.ground_points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(bad(
                input,
                stamp,
                &format!("[{n}].ground_points"),
                "holds a point that is not finite",
            ));
        }
    }
    Ok(())
}

/// The most floor points one observation may carry (each is weighed against every candidate
/// object by every particle).
const MAX_GROUND_POINTS: usize = 256;

fn check_positions(
    input: &'static str,
    stamp: f64,
    positions: impl Iterator<Item = [f64; 2]>,
) -> Result<(), LocalizerError> {
    for (n, p) in positions.enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(bad(
                input,
                stamp,
                &format!("[{n}].position"),
                "is not a finite point",
            ));
        }
    }
    Ok(())
}

/// Every given covariance is a covariance ([`is_valid_covariance`]).
fn check_covariances<'a>(
    input: &'static str,
    stamp: f64,
    covariances: impl Iterator<Item = Option<&'a [f64; 4]>>,
) -> Result<(), LocalizerError> {
    for (n, c) in covariances.enumerate() {
        if let Some(c) = c
            && !is_valid_covariance(c)
        {
            return Err(bad(
                input,
                stamp,
                &format!("[{n}].covariance"),
                "is not a finite, symmetric, positive semi-definite 2×2 matrix",
            ));
        }
    }
    Ok(())
}

fn bad(input: &'static str, stamp: f64, field: &str, what: &str) -> LocalizerError {
    LocalizerError::BadValue {
        input,
        stamp,
        field: field.to_string(),
        what: what.to_string(),
    }
}

/// Rows that say nothing, for `update`.
fn flat_appearance(update: UpdateModel, observations: usize, classes: usize) -> Appearance {
    match update {
        UpdateModel::Position => Appearance::None,
        UpdateModel::Class => Appearance::Class {
            classes,
            log_p: vec![0.0; observations * classes],
        },
        UpdateModel::Glsor3d => {
            let bins = objloc_perception::appearance::VIEW_BINS;
            Appearance::View {
                classes,
                bins,
                log_p: vec![0.0; observations * classes * bins],
            }
        }
    }
}

/// `log p(c | detection)` for each map class, normalized over the map's classes; `None` when
/// the detection names no class (or none the map has).
fn class_log_probabilities(class: &DetectedClass, classes: &[String]) -> Option<Vec<f64>> {
    let scores: Vec<f64> = match class {
        DetectedClass::Unknown => return None,
        DetectedClass::Name(name) => classes
            .iter()
            .map(|c| f64::from(u8::from(c == name)))
            .collect(),
        DetectedClass::Scores(s) => classes
            .iter()
            .map(|c| s.iter().filter(|(n, _)| n == c).map(|(_, p)| p).sum())
            .collect(),
    };
    let total: f64 = scores.iter().sum();
    (total > 0.0).then(|| scores.iter().map(|p| (p / total).ln()).collect())
}

/// Sets observation `n`'s rows to one log-probability per class (the same for every view bin).
fn set_class_row(app: &mut Appearance, n: usize, row: &[f64]) {
    match app {
        Appearance::None => {}
        Appearance::Class { classes, log_p } => {
            log_p[n * *classes..(n + 1) * *classes].copy_from_slice(row);
        }
        Appearance::View {
            classes,
            bins,
            log_p,
        } => {
            for (c, &l) in row.iter().enumerate() {
                let start = (n * *classes + c) * *bins;
                log_p[start..start + *bins].fill(l);
            }
        }
    }
}
