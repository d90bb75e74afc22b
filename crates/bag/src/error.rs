//! [`BagError`]: why a recording could not be read or localized. Each names the file, and
//! where it can the topic and the stamp.

use std::path::PathBuf;

/// Why a recording could not be read, decoded or localized.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    /// The file could not be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is neither MCAP nor a ROS 1 bag v2.0 (nor a CARMEN log, where one is accepted).
    #[error("{path}: not a recording objloc reads ({what})")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// What its first bytes are.
        what: String,
    },
    /// The container is damaged: truncated, a bad CRC, a record longer than the file.
    #[error("{path}: {what}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong, and where.
        what: String,
    },
    /// The container holds something objloc does not read (a compression, an encoding).
    #[error("{path}: {what}")]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What.
        what: String,
    },
    /// A message could not be decoded.
    #[error("{path}: topic {topic} ({type_name}) at stamp {stamp}: {what}")]
    Decode {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Its message type.
        type_name: String,
        /// The message's log time (seconds).
        stamp: f64,
        /// What went wrong.
        what: String,
    },
    /// A topic asked for is not in the recording.
    #[error("{path}: no topic {topic}{}; the recording holds: {}", if .expected.is_empty() { String::new() } else { format!(" ({})", .expected) }, .available.join(", "))]
    MissingTopic {
        /// The file.
        path: PathBuf,
        /// The topic asked for.
        topic: String,
        /// The type it should carry.
        expected: String,
        /// Every topic of the recording, with its type.
        available: Vec<String>,
    },
    /// A topic carries another type than the one it is used for.
    #[error("{path}: topic {topic} carries {found}, expected {expected}")]
    WrongType {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// What it carries.
        found: String,
        /// What it should carry.
        expected: String,
    },
    /// A frame has no transform to the robot's frame.
    #[error(
        "topic {topic} at stamp {stamp}: frame `{frame}` has no transform to `{base}` on /tf_static or /tf (known child frames: {known}); pass --laser-at-base to take it at the robot's origin"
    )]
    NoTransform {
        /// The topic whose frame is missing.
        topic: String,
        /// The stamp.
        stamp: f64,
        /// The frame.
        frame: String,
        /// The robot's frame.
        base: String,
        /// Child frames that do have transforms.
        known: String,
    },
    /// A message's content cannot be used (a depth image of an unknown encoding, …).
    #[error("topic {topic} at stamp {stamp}: {what}")]
    Unusable {
        /// The topic.
        topic: String,
        /// The stamp.
        stamp: f64,
        /// What is wrong.
        what: String,
    },
    /// The localizer refused an input.
    #[error("topic {topic}: {source}")]
    Localizer {
        /// The topic of the input.
        topic: String,
        /// Why.
        source: objloc_localizer::LocalizerError,
    },
    /// A CARMEN log could not be read.
    #[error(transparent)]
    Format(#[from] objloc_core::FormatError),
    /// The caller's callback stopped the run.
    #[error("{0}")]
    Stopped(String),
}

impl BagError {
    /// Whether the input file is at fault (damaged, undecodable, of another format), which
    /// the CLI reports with exit status 3.
    #[must_use]
    pub fn is_malformed(&self) -> bool {
        match self {
            BagError::UnknownFormat { .. }
            | BagError::Corrupt { .. }
            | BagError::Unsupported { .. }
            | BagError::Decode { .. }
            | BagError::Format(_) => true,
            BagError::Io { .. }
            | BagError::MissingTopic { .. }
            | BagError::WrongType { .. }
            | BagError::NoTransform { .. }
            | BagError::Unusable { .. }
            | BagError::Localizer { .. }
            | BagError::Stopped(_) => false,
        }
    }

    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        BagError::Io {
            path: path.into(),
            source,
        }
    }
    pub(crate) fn corrupt(path: &std::path::Path, what: impl Into<String>) -> Self {
        BagError::Corrupt {
            path: path.into(),
            what: what.into(),
        }
    }
}
