//! The typed error every PVHK stage returns: bad input never panics.

use objloc_core::FormatError;

/// Why a PVHK descriptor, model or library could not be computed, read or written.
#[derive(Debug, thiserror::Error)]
pub enum PvhkError {
    /// The buffer length does not match `width × height`.
    #[error("depth buffer has {len} values, expected width × height = {expected}")]
    DimensionMismatch {
        /// The buffer's length.
        len: usize,
        /// `width × height`.
        expected: usize,
    },
    /// A depth or coordinate is NaN or infinite (map sensor NaNs to 0 = "no data" first).
    #[error("non-finite depth or coordinate at pixel ({u}, {v})")]
    NonFiniteDepth {
        /// Column.
        u: usize,
        /// Row.
        v: usize,
    },
    /// Point `index` of an unorganized cloud is non-finite or not in front of the sensor (z ≤ 0).
    #[error("point {index} is non-finite or not in front of the sensor")]
    NonFinitePoint {
        /// Its index.
        index: usize,
    },
    /// The view holds no valid point.
    #[error("empty view: no valid depth pixel")]
    EmptyView,
    /// The largest connected piece of the partial-view mesh is too small to diffuse heat on.
    #[error(
        "partial view has only {vertices} vertices in its largest piece (at least {min} needed)"
    )]
    TooFewVertices {
        /// Vertices in the largest connected component.
        vertices: usize,
        /// The configured minimum.
        min: usize,
    },
    /// The partial-view mesh has no closed outer boundary loop.
    #[error("partial view has no boundary loop")]
    NoBoundary,
    /// The view touches the image border, so its outline is cut by the frame, not by the object.
    #[error("view touches the image border (pixel ({u}, {v}))")]
    TouchesBorder {
        /// Column of a pixel on the border.
        u: usize,
        /// Row of a pixel on the border.
        v: usize,
    },
    /// The heat operator `M + Δt·L` could not be factorised.
    #[error("sparse Cholesky factorisation failed: {0}")]
    Factorization(String),
    /// A configuration value is out of range.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// Two descriptors (or a descriptor and a library) have different lengths L.
    #[error("descriptor length {got} does not match the expected L = {expected}")]
    LengthMismatch {
        /// The length found.
        got: usize,
        /// The length expected.
        expected: usize,
    },
    /// An object model or library is malformed.
    #[error("invalid object model `{class}`: {problem}")]
    InvalidModel {
        /// The model's class.
        class: String,
        /// What is wrong.
        problem: String,
    },
    /// Computing the descriptor of view `index` of a model failed.
    #[error("view {index} (angle {angle:.4} rad): {source}")]
    View {
        /// The view's index in the input.
        index: usize,
        /// Its view angle.
        angle: f64,
        /// What went wrong.
        #[source]
        source: Box<PvhkError>,
    },
    /// Reading or writing a file failed.
    // Not transparent: the FormatError must stay in the source chain (CLI exit code 3).
    #[error("{0}")]
    Format(#[from] FormatError),
}
