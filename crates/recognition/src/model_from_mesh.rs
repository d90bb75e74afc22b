//! An object model `D_c` (Sec. IV-B of GLSOR-3D) from a mesh: PVHK descriptors of rendered
//! partial views every `step_deg` of view angle (Eq. 6), and λ of Eq. 7 by the chosen reading.
//! The same ring of views gives the model's visible-surface offsets
//! ([`crate::surface_offsets`]): each stored view's floor-projected centroid, relative to the
//! object's centre, per view-angle bin.
//!
//! GLSOR-3D acquired its models by walking around each object with a hand-held Kinect; here a
//! virtual Kinect circles the object at one range and height. DESIGN.md warns that a 0.8 m
//! camera sees a 0.8 m table top edge-on, so the height is a parameter (the evaluation measures
//! its effect).

use crate::described_views::{ViewRequest, class_key, derive_seed, describe_views, stream_label};
use crate::range_bands::BandSelection;
use crate::surface_offsets::{
    SURFACE_OFFSET_BINS, SurfaceOffsets, ViewOffset, object_frame_offset,
};
use crate::view_sampling::{SensorConfig, ViewPose, ring_angles};
use crate::{ObjectSource, RecognitionError};
use objloc_core::rng::{label, stream};
use objloc_pvhk::{DistanceConfig, LambdaRule, ModelLibrary, ObjectModel, Pvhk, PvhkConfig};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// How a model is built from a mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ModelBuildConfig {
    /// Angular step between stored views (degrees).
    pub step_deg: f64,
    /// Camera range of a single model (metres; grown per view if the object does not fit).
    pub range_m: f64,
    /// Camera ranges of the bands of a library ([`crate::build_library`]); empty: `[range_m]`.
    pub band_ranges_m: Vec<f64>,
    /// How a library's queries use its bands.
    pub band_selection: BandSelection,
    /// Camera height (metres).
    pub height_m: f64,
    /// The sensor: resolution, noise.
    pub sensor: SensorConfig,
    /// Seed of the sensor noise (and of the held-out view poses).
    pub seed: u64,
    /// The reading of λ in Eq. 7. [`LambdaRule::WholeLibrary`] is a property of a library:
    /// [`crate::build_library`] sets it over all models.
    pub lambda_rule: LambdaRule,
    /// In a library, give every class the mean of the classes' λ: the class posterior then ranks
    /// classes by their nearest stored view alone (see the crate's measurements).
    pub pool_lambda: bool,
    /// Views rendered at random angles and ranges to calibrate λ ([`LambdaRule::HeldOut`]).
    pub held_out_views: usize,
    /// Range interval of the held-out views (metres).
    pub held_out_range_m: [f64; 2],
    /// Calibration views rendered per instance (random angles, ranges in `held_out_range_m`,
    /// their own noise streams, never the λ views nor any evaluation's) that fit the
    /// temperature of the class posterior ([`crate::calibration`]); 0: no temperature (T = 1).
    pub calibration_views: usize,
    /// PVHK parameters (queries must be described with the same).
    pub pvhk: PvhkConfig,
    /// ρ of Eq. 7.
    pub distance: DistanceConfig,
}

impl Default for ModelBuildConfig {
    fn default() -> Self {
        Self {
            step_deg: 5.0,
            range_m: 2.0,
            band_ranges_m: vec![1.6, 2.1, 2.7],
            band_selection: BandSelection::AllBands,
            height_m: 0.8,
            sensor: SensorConfig::default(),
            seed: 0,
            lambda_rule: LambdaRule::HeldOut,
            pool_lambda: true,
            held_out_views: 24,
            held_out_range_m: [1.5, 3.0],
            calibration_views: 24,
            pvhk: PvhkConfig::default(),
            distance: DistanceConfig::default(),
        }
    }
}

/// What happened while building one model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelBuildReport {
    /// The class.
    pub class: String,
    /// The instance (= the class for a class of one instance).
    pub instance: String,
    /// Ring views requested.
    pub requested_views: usize,
    /// Ring views stored in the model.
    pub stored_views: usize,
    /// Held-out views that calibrated λ.
    pub held_out_views: usize,
    /// Why each left-out view failed.
    pub failures: Vec<String>,
    /// λ of the model.
    pub lambda: f64,
    /// Mean range actually used for the stored views (metres; above `range_m` when views had
    /// to move back to fit the object).
    pub mean_range_m: f64,
    /// Median over the stored views of their median depth (metres), for band selection.
    pub view_depth_m: f64,
}

/// A model and how it was built.
#[derive(Debug, Clone)]
pub struct BuiltModel {
    /// The model.
    pub model: ObjectModel,
    /// The build report.
    pub report: ModelBuildReport,
    /// The offset `δ(v)` of each stored ring view (the views PVHK rejected are not stored and
    /// not measured; held-out views are not ring views and are not used either).
    pub view_offsets: Vec<ViewOffset>,
    /// The visible-surface offsets of [`Self::view_offsets`] in [`SURFACE_OFFSET_BINS`] bins,
    /// with the mesh's footprint (`None` only without a stored view, which is an error anyway).
    pub surface_offsets: Option<SurfaceOffsets>,
}

/// Builds the model of `object` (see [`build_model_from_mesh_with_report`]).
pub fn build_model_from_mesh(
    object: &ObjectSource,
    cfg: &ModelBuildConfig,
) -> Result<ObjectModel, RecognitionError> {
    build_model_from_mesh_with_report(object, cfg).map(|b| b.model)
}

/// Renders the ring of views of `object` over one symmetry period, describes them, and sets λ.
/// Views PVHK rejects are left out and listed in the report; fewer than two stored views, or no
/// described held-out view when λ is calibrated on them, is an error. The stored views'
/// floor-projected centroids give [`BuiltModel::surface_offsets`] (the ring of this one range,
/// `cfg.range_m`, each view at the range it was actually rendered from).
pub fn build_model_from_mesh_with_report(
    object: &ObjectSource,
    cfg: &ModelBuildConfig,
) -> Result<BuiltModel, RecognitionError> {
    validate(cfg)?;
    let key = class_key(&object.instance);
    let ring: Vec<ViewRequest> = ring_angles(cfg.step_deg, object.symmetry_order)?
        .into_iter()
        .enumerate()
        .map(|(i, v)| ViewRequest {
            pose: ViewPose {
                view_angle: v,
                range_m: cfg.range_m,
                height_m: cfg.height_m,
            },
            seed: derive_seed(cfg.seed, &[stream_label::MODEL_VIEWS, key, i as u64]),
        })
        .collect();
    let mut failures = Vec::new();
    let (views, ranges, depths, view_offsets) = described(object, &ring, cfg, &mut failures)?;
    let surface_offsets = SurfaceOffsets::from_views(
        &view_offsets,
        object.symmetry_order,
        SURFACE_OFFSET_BINS,
        &[&object.mesh],
    );
    if views.is_empty() {
        let b = object.mesh.bounding_box();
        return Err(RecognitionError::NoViewDescribed {
            instance: object.instance.clone(),
            requested: ring.len(),
            range_m: cfg.range_m,
            size: std::array::from_fn(|k| b.max[k] - b.min[k]),
            first_refusal: failures.first().cloned().unwrap_or_default(),
        });
    }
    let mean_range_m = ranges.iter().sum::<f64>() / ranges.len().max(1) as f64;
    let mut model = ObjectModel::from_descriptors(
        &object.class,
        object.symmetry_order,
        views,
        cfg.pvhk.clone(),
        cfg.distance,
    )?;
    let mut held = 0;
    match cfg.lambda_rule {
        LambdaRule::NeighbourViews => {}
        LambdaRule::HeldOut => {
            let (pairs, ..) =
                described(object, &held_out_requests(object, cfg), cfg, &mut failures)?;
            held = pairs.len();
            model.calibrate_lambda(&pairs)?;
        }
        LambdaRule::WholeLibrary => {
            let mut lib = ModelLibrary::new(vec![model])?;
            lib.set_whole_library_lambda(WHOLE_LIBRARY_PAIRS);
            model = lib.models()[0].clone();
        }
    }
    let report = ModelBuildReport {
        class: object.class.clone(),
        instance: object.instance.clone(),
        requested_views: ring.len(),
        stored_views: model.views.len(),
        held_out_views: held,
        failures,
        lambda: model.lambda,
        mean_range_m,
        view_depth_m: crate::recognition_stats::median(depths).unwrap_or(f64::NAN),
    };
    Ok(BuiltModel {
        model,
        report,
        view_offsets,
        surface_offsets,
    })
}

/// Pairs of descriptors the whole-library λ is averaged over.
pub const WHOLE_LIBRARY_PAIRS: usize = 200_000;

/// Held-out views for λ: uniform random angles and ranges, the model's height, own seeds.
#[must_use]
pub fn held_out_requests(object: &ObjectSource, cfg: &ModelBuildConfig) -> Vec<ViewRequest> {
    random_requests(object, cfg, stream_label::HELD_OUT, cfg.held_out_views)
}

/// Calibration views for the temperature ([`ModelBuildConfig::calibration_views`]): as the
/// held-out views, from their own stream.
#[must_use]
pub fn calibration_requests(object: &ObjectSource, cfg: &ModelBuildConfig) -> Vec<ViewRequest> {
    random_requests(
        object,
        cfg,
        stream_label::CALIBRATION,
        cfg.calibration_views,
    )
}

fn random_requests(
    object: &ObjectSource,
    cfg: &ModelBuildConfig,
    stream_label: u64,
    n: usize,
) -> Vec<ViewRequest> {
    let key = class_key(&object.instance);
    let [lo, hi] = cfg.held_out_range_m;
    (0..n)
        .map(|i| {
            let mut rng = stream(cfg.seed, &[label::EXPERIMENT, stream_label, key, i as u64]);
            ViewRequest {
                pose: ViewPose {
                    view_angle: rng.random_range(0.0..TAU),
                    range_m: if hi > lo {
                        rng.random_range(lo..hi)
                    } else {
                        lo
                    },
                    height_m: cfg.height_m,
                },
                seed: rng.random(),
            }
        })
        .collect()
}

type Described = (Vec<(f64, Pvhk)>, Vec<f64>, Vec<f64>, Vec<ViewOffset>);

/// The described views as `(angle, descriptor)`, their ranges, their median depths and their
/// surface offsets (the object stands at the origin with heading 0, so the floor centroid is
/// `δ(v)`); failures are appended.
fn described(
    object: &ObjectSource,
    requests: &[ViewRequest],
    cfg: &ModelBuildConfig,
    failures: &mut Vec<String>,
) -> Result<Described, RecognitionError> {
    let (mut pairs, mut ranges, mut depths, mut offsets) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for r in describe_views(object, requests, &cfg.sensor, &cfg.pvhk)? {
        match r {
            Ok(v) => {
                ranges.push(v.pose.range_m);
                depths.push(v.view_depth_m);
                offsets.push(ViewOffset {
                    view_angle: v.pose.view_angle,
                    offset: object_frame_offset(v.floor_centroid, [0.0, 0.0], 0.0),
                });
                pairs.push((v.pose.view_angle, v.descriptor));
            }
            Err(e) => failures.push(e.to_string()),
        }
    }
    Ok((pairs, ranges, depths, offsets))
}

fn validate(cfg: &ModelBuildConfig) -> Result<(), RecognitionError> {
    let [lo, hi] = cfg.held_out_range_m;
    let ok = cfg.range_m > 0.0
        && cfg.range_m.is_finite()
        && cfg.height_m.is_finite()
        && lo > 0.0
        && hi >= lo
        && hi.is_finite();
    if !ok {
        return Err(RecognitionError::InvalidConfig(format!(
            "range_m = {}, height_m = {}, held_out_range_m = {:?}: ranges must be positive and finite",
            cfg.range_m, cfg.height_m, cfg.held_out_range_m
        )));
    }
    Ok(())
}
