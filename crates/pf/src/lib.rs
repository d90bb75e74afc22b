//! The particle filter of GLSOR-3D (Ribeiro et al.), one step per module:
//!
//! | stage | module | paper |
//! |---|---|---|
//! | global initialization | [`global_initialization`], [`free_space`] | uniform over `S` |
//! | prediction | [`prediction`] | odometry motion model (Probabilistic Robotics, Table 5.6) |
//! | `p(z_n | s, o_k)` | [`landmark_likelihood`] | Eq. 4, Eq. 5, Eq. 6, Eq. 7 |
//! | where `T̃` is expected | [`observation_offset`] | Eq. 4 with the visible-surface offset |
//! | Σ_γ Π_n over assignments | [`assignment_permanent`] | Eq. 5 (DESIGN.md reading 1) |
//! | update | [`object_update`], fast path [`linear_update`] | Eq. 3 |
//! | resampling | [`resampling`] | systematic, ESS-gated |
//! | adaptive particle count | [`kld_sampling`] | KLD-sampling (Fox 2003) |
//! | estimate | [`anchor_estimate`] | Sec. V-A: 1 % anchors, τ = 0.30 m |
//! | recovery | [`augmented_mcl`], [`observation_seeding`] | augmented MCL, sensor resetting |
//! | failure flag | [`health`] | can the estimate be trusted? |
//! | horizontal scan | [`scan_likelihood_field`], [`scan_beam_model`] on a [`scan_distance_field`] | Probabilistic Robotics Tables 6.1, 6.3 |
//! | multi-hypothesis output | [`hypotheses`] | clusters in (x, y, θ) |
//! | the loop | [`filter`] | Sec. II-B |
//! | benchmark scene | [`synthetic_scene`] | |
//!
//! Every random draw comes from [`objloc_core::rng::stream`], one stream per fixed-size chunk of
//! particles, so a seed gives the same particles bit for bit on any number of threads.

pub mod anchor_estimate;
pub mod assignment_permanent;
pub mod augmented_mcl;
pub mod filter;
pub mod free_space;
pub mod global_initialization;
pub mod health;
pub mod hypotheses;
pub mod kld_sampling;
pub mod landmark_index;
pub mod landmark_likelihood;
pub mod linear_update;
pub mod object_update;
pub mod observation_offset;
pub mod observation_seeding;
pub mod particles;
pub mod prediction;
pub mod resampling;
pub mod scan_beam_model;
pub mod scan_beams;
pub mod scan_distance_field;
pub mod scan_likelihood_field;
pub mod synthetic_scene;

pub use anchor_estimate::{Estimate, EstimateConfig};
pub use assignment_permanent::Association;
pub use augmented_mcl::RecoveryConfig;
pub use filter::{FilterConfig, ParticleFilter, StepReport, run_dataset};
pub use health::{FailureCause, Health, HealthConfig};
pub use kld_sampling::KldConfig;
pub use landmark_likelihood::{Appearance, UpdateModel};
pub use object_update::{Clutter, ObjectUpdateConfig};
pub use observation_offset::ObservationOffsets;
pub use particles::Particles;
