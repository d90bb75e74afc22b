//! The particle filter of GLSOR-3D (Ribeiro et al.), one step per module:
//!
//! | stage | module | paper |
//! |---|---|---|
//! | global initialization | [`global_initialization`], [`free_space`] | uniform over `S` |
//! | prediction | [`prediction`] | odometry motion model (Probabilistic Robotics, Table 5.6) |
//! | `p(z_n | s, o_k)` | [`landmark_likelihood`] | Eq. 4, Eq. 5, Eq. 6, Eq. 7 |
//! | where `T̃` is expected | [`observation_offset`] | Eq. 4 with the visible-surface offset |
//! | objects of any size; views of the walls | [`footprint_likelihood`] | Eq. 4 against the footprint |
//! | Σ_γ Π_n over assignments | [`assignment_permanent`] | Eq. 5 (DESIGN.md reading 1) |
//! | update | [`object_update`], fast path [`linear_update`] (weighed by blocks of particles) | Eq. 3 |
//! | resampling | [`resampling`] | systematic, ESS-gated |
//! | adaptive particle count | [`kld_sampling`] | KLD-sampling (Fox 2003) |
//! | estimate | [`anchor_estimate`] | Sec. V-A: 1 % anchors, τ = 0.30 m |
//! | recovery | [`augmented_mcl`], [`observation_seeding`] | augmented MCL, sensor resetting |
//! | failure flag | [`health`] | can the estimate be trusted? |
//! | horizontal scan | [`scan_likelihood_field`], [`scan_beam_model`] on a [`scan_distance_field`] | Probabilistic Robotics Tables 6.1, 6.3; `p(z \| s, m)^β` |
//! | a dense start's candidates to their peaks | [`scan_hill_climb`] | coordinate ascent on `ln p(z \| s, m)` |
//! | multi-hypothesis output | [`hypotheses`] | clusters in (x, y, θ) |
//! | the loop | [`filter`] | Sec. II-B |
//! | benchmark scene | [`synthetic_scene`] | |
//!
//! Every random draw comes from [`objloc_core::rng::stream`], one stream per fixed-size chunk of
//! particles, so a seed gives the same particles bit for bit on any number of threads.
//!
//! # Example
//!
//! ```
//! use objloc_core::Se2;
//! use objloc_core::object_map::{Bounds, MapObject, ObjectMap};
//! use objloc_pf::{Appearance, FilterConfig, ParticleFilter};
//!
//! // A 6 × 5 m room with four objects in no symmetric arrangement.
//! let object = |id, x, y| MapObject { id, class: "chair".into(), x, y, theta: 0.0, radius: None };
//! let map = ObjectMap {
//!     version: 1,
//!     bounds: Bounds { min: [0.0, 0.0], max: [6.0, 5.0] },
//!     free_space: None,
//!     objects: vec![object(1, 0.8, 1.0), object(2, 5.2, 0.7), object(3, 4.1, 4.2), object(4, 1.6, 3.5)],
//! };
//! // A uniform start: the filter has no idea where the robot is.
//! let cfg = FilterConfig { particles: 1000, ..FilterConfig::default() };
//! let mut pf = ParticleFilter::new(&map, cfg, 7).unwrap();
//! let first = pf.particles().x.clone();
//! let mut last = None;
//! for t in 0..30 {
//!     // The robot drives a circle (exact odometry here) and sees every object's position in
//!     // its own frame: the position-only update of Sec. III-A.
//!     let a = 0.1 * t as f64;
//!     let truth = Se2::new(3.0 + a.cos(), 2.5 + a.sin(), a + std::f64::consts::FRAC_PI_2);
//!     let seen: Vec<[f64; 2]> =
//!         map.objects.iter().map(|o| truth.inverse().transform_point([o.x, o.y])).collect();
//!     last = Some((pf.step(truth, &seen, &Appearance::None), truth));
//! }
//! let (report, truth) = last.unwrap();
//! assert!(report.estimate.pose.distance(&truth) < 0.3, "{report:?}");
//! assert!(report.estimate.pose.heading_error(&truth).to_degrees() < 10.0);
//! // The same seed starts from the same particles, bit for bit.
//! assert_eq!(ParticleFilter::new(&map, cfg, 7).unwrap().particles().x, first);
//! ```

// The source is grouped by stage of the filter (one folder each); every module is also
// reachable at the crate root, where the table above names it.

/// Global initialization: the state space `S` and the uniform start.
pub mod initialization {
    pub mod free_space;
    pub mod global_initialization;
}
/// Prediction by the odometry motion model.
pub mod motion {
    pub mod prediction;
}
/// The object update, Eq. 3–7 (the block fast path private inside).
pub mod objects {
    pub mod assignment_permanent;
    pub(crate) mod block_gating;
    pub(crate) mod block_lanes;
    pub(crate) mod block_likelihood;
    pub(crate) mod block_plan;
    pub mod detection_covariance;
    pub mod footprint_likelihood;
    pub mod landmark_index;
    pub mod landmark_likelihood;
    pub mod linear_update;
    pub mod object_update;
    pub mod observation_offset;
}
/// The planar scan's measurement models.
pub mod scan {
    pub mod scan_beam_model;
    pub mod scan_beams;
    pub mod scan_distance_field;
    pub mod scan_hill_climb;
    pub mod scan_likelihood_field;
}
/// Resampling and the adaptive particle count.
pub mod sampling {
    pub mod kld_sampling;
    pub mod resampling;
}
/// Recovery from a lost pose: augmented MCL and observation seeding.
pub mod recovery {
    pub mod augmented_mcl;
    pub mod observation_seeding;
}
/// The estimate and the hypotheses.
pub mod estimate {
    pub mod anchor_estimate;
    pub mod hypotheses;
}
pub mod filter;
pub mod health;
pub mod particles;
pub mod synthetic_scene;

pub use estimate::{anchor_estimate, hypotheses};
pub use initialization::{free_space, global_initialization};
pub use motion::prediction;
pub use objects::{
    assignment_permanent, detection_covariance, footprint_likelihood, landmark_index,
    landmark_likelihood, linear_update, object_update, observation_offset,
};
use objects::{block_gating, block_lanes, block_plan};
pub use recovery::{augmented_mcl, observation_seeding};
pub use sampling::{kld_sampling, resampling};
pub use scan::{
    scan_beam_model, scan_beams, scan_distance_field, scan_hill_climb, scan_likelihood_field,
};

pub use anchor_estimate::{Estimate, EstimateConfig};
pub use assignment_permanent::Association;
pub use augmented_mcl::RecoveryConfig;
pub use filter::{FilterConfig, MAX_START_PARTICLES, ParticleFilter, StepReport, run_dataset};
pub use health::{FailureCause, Health, HealthConfig};
pub use kld_sampling::KldConfig;
pub use landmark_likelihood::{Appearance, UpdateModel};
pub use object_update::{Clutter, ObjectUpdateConfig};
pub use observation_offset::ObservationOffsets;
pub use particles::Particles;
