//! Object recognition for GLSOR-3D (Sec. IV–V): object models `D_c` built from meshes or from
//! captured depth folders, the soft classifier `p(d | c, v)` of Eq. 7 as a file-level API, and
//! the recognition evaluation (class accuracy, view-angle error).
//!
//! - [`view_sampling`]: a virtual Kinect circling one object (view angle v of Eq. 6), the
//!   object's pixels as a PVHK partial view; [`described_views`] renders and describes many in
//!   parallel, deterministically.
//! - [`object_source`]: a class, its mesh and symmetry order (built-ins or mesh files).
//! - [`model_from_mesh`], [`model_from_depth_folder`] (listed by [`view_listing`]): models from
//!   either; [`library`]: several models as one JSON file plus Fig. 4(b)-like PNGs;
//!   [`range_bands`]: one library per camera range (PVHK depends on the pixel footprint).
//! - [`surface_offsets`]: where a partial view's floor-projected centroid `T̃` lies relative to
//!   the object's centre, per view angle, measured on the model's own ring views and kept in
//!   the library ([`BandedLibrary::surface_offsets`]).
//! - [`view_input`]: a partial view from a depth PNG (+ labels or a mask, read by `objloc_mesh::png16::read_gray_png`) or a
//!   PLY / PCD cloud, brought to the library's resolution.
//! - [`mod@recognize`]: class posterior, best class, most likely views; [`view_angle`]: the view
//!   angle refined between stored views, and angular errors.
//! - [`recognition_eval`], [`recognition_stats`]: accuracy, view errors (full circle, modulo
//!   symmetry, modulo 180°), mirror flips, confusion matrix, expected calibration error;
//!   [`lambda_readings`]: the readings of λ compared; [`leave_one_out`](mod@leave_one_out): category-level
//!   models judged on instances they were not built from.
//! - [`calibration`]: the temperature of the class posterior (Guo et al. 2017), fitted on
//!   calibration views at build time and stored in the library.
//!
//! Entry points for the CLI: [`build_library`] + [`save_library`] (`objloc model build`),
//! [`load_library`] + [`recognize()`] (`objloc recognize`), [`evaluate`] (`objloc
//! recognize-eval`). The defaults ([`ModelBuildConfig`]: 320×240, 5°, bands at 1.6 / 2.1 /
//! 2.7 m, held-out λ pooled per band) are the best of the variants measured by
//! `examples/recognition_eval.rs` and `examples/recognition_tuning.rs`.
//!
//! # Example
//!
//! ```no_run
//! use objloc_recognition::{
//!     ModelBuildConfig, ObjectSource, ViewSource, build_library, recognize, save_library,
//! };
//! use std::path::Path;
//!
//! // Models of two built-ins, one view every 10°, saved as JSON with a Fig. 4(b) per class.
//! let sources = vec![ObjectSource::builtin("chair_a")?, ObjectSource::builtin("sofa")?];
//! let cfg = ModelBuildConfig { step_deg: 10.0, ..ModelBuildConfig::default() };
//! let built = build_library(&sources, &cfg, &objloc_core::progress::Silent)?;
//! save_library(&built.library, Path::new("models"))?;
//! // Recognize a partial view from a point cloud (PLY/PCD) or a depth PNG.
//! let view = ViewSource::from_path(Path::new("view.ply"))?;
//! let r = recognize(&built.library, &view)?;
//! println!("{} ({:?})", r.best_class, r.class_posterior);
//! # Ok::<(), objloc_recognition::RecognitionError>(())
//! ```

pub mod calibration;
pub mod described_views;
pub mod error;
pub mod labelled_views;
pub mod lambda_readings;
pub mod leave_one_out;
pub mod library;
pub mod model_from_depth_folder;
pub mod model_from_mesh;
pub mod object_source;
pub mod range_bands;
pub mod recognition_eval;
pub mod recognition_stats;
pub mod recognize;
pub mod surface_offsets;
pub mod view_angle;
pub mod view_input;
pub mod view_listing;
pub mod view_sampling;

pub use calibration::{TemperatureFit, fit_temperature};
pub use error::RecognitionError;
pub use labelled_views::{LabelledView, evaluate_labelled_views, read_views_csv};
pub use lambda_readings::{LambdaComparison, LambdaReading, compare_lambda_readings};
pub use leave_one_out::{HeldOutInstance, LeaveOneOutReport, leave_one_out};
pub use library::{
    BuiltLibrary, CalibrationView, InstanceBuild, LIBRARY_FILE, SavedLibrary, assemble_library,
    build_instances, build_library, library_of, load_library, save_library,
};
pub use model_from_depth_folder::{FolderModelConfig, build_model_from_folder};
pub use model_from_mesh::{
    BuiltModel, ModelBuildConfig, ModelBuildReport, build_model_from_mesh,
    build_model_from_mesh_with_report,
};
pub use object_source::{
    ClassSpec, ObjectSource, PROTOTYPE_MESHES, SHARED_MESH_SYMMETRY, sources_for, sources_for_dirs,
};
pub use range_bands::{BandSelection, BandedLibrary, RangeBand};
pub use recognition_eval::{
    ConfusionMatrix, EvalConfig, EvalReport, ScoredView, TestSet, evaluate, sample_test_views,
    score,
};
pub use recognition_stats::{ClassStats, ReliabilityBin};
pub use recognize::{
    ClassProbability, ClassViews, RecognitionResult, ViewLikelihood, recognize,
    recognize_descriptor,
};
pub use surface_offsets::{SURFACE_OFFSET_BINS, SurfaceOffsets, ViewOffset};
pub use view_input::{PixelSelection, ViewSource};
pub use view_listing::{ViewEntry, ViewListing};
pub use view_sampling::{PartialView, SensorConfig, ViewPose, ViewSampler};
