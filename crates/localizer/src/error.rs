//! [`LocalizerError`]: why the localizer refused its map, its configuration or an input.

/// Why the localizer refused its map, its configuration or an input. An input it refuses
/// leaves its state as it was: the next valid input carries on.
#[derive(Debug, thiserror::Error)]
pub enum LocalizerError {
    /// The configuration is invalid (the message names the key).
    #[error("configuration: {0}")]
    Config(String),
    /// The map bundle cannot serve the configuration (e.g. a class without a model).
    #[error("map: {0}")]
    Map(String),
    /// An input's stamp is older than an input already taken.
    #[error(
        "{input} at stamp {stamp}: older than the last {last_input} at stamp {last}; inputs must come in stamp order"
    )]
    OutOfOrder {
        /// The input refused.
        input: &'static str,
        /// Its stamp (seconds).
        stamp: f64,
        /// The input it is older than.
        last_input: &'static str,
        /// That input's stamp.
        last: f64,
    },
    /// A second input of one kind at the stamp of the previous one.
    #[error("{input} at stamp {stamp}: repeats the stamp of the previous {input}")]
    RepeatedStamp {
        /// The input refused.
        input: &'static str,
        /// Its stamp.
        stamp: f64,
    },
    /// A sensor input came before any odometry: the filter cannot place it in time.
    #[error(
        "{input} at stamp {stamp}: no odometry yet; send odometry at or before the first sensor input"
    )]
    NoOdometry {
        /// The input refused.
        input: &'static str,
        /// Its stamp.
        stamp: f64,
    },
    /// A value is NaN or infinite, or out of its range.
    #[error("{input} at stamp {stamp}: `{field}` {what}")]
    BadValue {
        /// The input refused.
        input: &'static str,
        /// Its stamp.
        stamp: f64,
        /// The field.
        field: String,
        /// What is wrong with it.
        what: String,
    },
    /// The input needs something the map bundle lacks (a scan without an occupancy grid).
    #[error("{input} at stamp {stamp}: {what}")]
    Unusable {
        /// The input refused.
        input: &'static str,
        /// Its stamp.
        stamp: f64,
        /// What is missing.
        what: String,
    },
    /// A depth frame could not be segmented.
    #[error("depth frame at stamp {stamp}: {source}")]
    Segmentation {
        /// Its stamp.
        stamp: f64,
        /// Why.
        source: objloc_perception::segmentation::SegmentationError,
    },
    /// A descriptor could not be compared with the models.
    #[error("{0}")]
    Appearance(#[from] objloc_perception::appearance::AppearanceError),
    /// The particles could not be initialized.
    #[error("{0}")]
    Init(#[from] objloc_pf::global_initialization::InitError),
    /// The occupancy grid's distance field could not be built.
    #[error("{0}")]
    Field(#[from] objloc_pf::scan_distance_field::FieldError),
    /// A scan model refused its settings.
    #[error("{0}")]
    ScanModel(#[from] objloc_pf::scan_likelihood_field::ScanModelError),
    /// The surface offsets do not fit the map.
    #[error("{0}")]
    Offsets(#[from] objloc_pf::observation_offset::OffsetError),
}
