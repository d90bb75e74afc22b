//! objloc's typed errors as Python exceptions, with the CLI's one-line messages.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    objloc,
    ObjlocError,
    PyException,
    "The base of every error objloc raises; its message is the CLI's one line."
);
create_exception!(
    objloc,
    FormatError,
    ObjlocError,
    "A file could not be read, or its content is wrong: the message names the file, the line or field, what is wrong and what was expected (the CLI's exit code 3)."
);
create_exception!(
    objloc,
    LocalizerError,
    ObjlocError,
    "The localizer refused its map, its configuration or an input; a refused input leaves its state as it was."
);
create_exception!(
    objloc,
    ConfigError,
    LocalizerError,
    "A localizer configuration (preset name, TOML file or options) is invalid; the message names the key."
);
create_exception!(
    objloc,
    PvhkError,
    ObjlocError,
    "A PVHK descriptor could not be computed (an empty view, too few vertices, a view touching the image border, …)."
);
create_exception!(
    objloc,
    RecognitionError,
    ObjlocError,
    "A partial view could not be recognized against a model library."
);
create_exception!(
    objloc,
    RecordingError,
    ObjlocError,
    "A recording lacks what a run needs: a topic (or one of another type), or the transform from a sensor's frame to the robot's; the message names topic and stamp."
);
create_exception!(
    objloc,
    SimulationError,
    ObjlocError,
    "A world could not be simulated."
);

/// The error and its sources as one line, as the CLI prints it: each cause once.
pub fn one_line(e: &(dyn std::error::Error + 'static)) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut cause: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(c) = cause {
        let s = c.to_string();
        if !parts.last().is_some_and(|p| p.contains(&s)) {
            parts.push(s);
        }
        cause = c.source();
    }
    parts.join(": ").replace('\n', " ")
}

/// A `objloc_core::FormatError` as `objloc.FormatError`.
pub fn format_error(e: objloc_core::FormatError) -> PyErr {
    FormatError::new_err(one_line(&e))
}

/// A `LocalizerError` as `objloc.LocalizerError` (`objloc.ConfigError` for a configuration).
pub fn localizer_error(e: objloc_localizer::LocalizerError) -> PyErr {
    match e {
        objloc_localizer::LocalizerError::Config(_) => ConfigError::new_err(one_line(&e)),
        e => LocalizerError::new_err(one_line(&e)),
    }
}

/// A `PvhkError` as `objloc.PvhkError`, or `objloc.FormatError` when a file was at fault.
pub fn pvhk_error(e: objloc_pvhk::PvhkError) -> PyErr {
    if has_format_error(&e) {
        FormatError::new_err(one_line(&e))
    } else {
        PvhkError::new_err(one_line(&e))
    }
}

/// A `RecognitionError` as `objloc.RecognitionError`, or `objloc.FormatError` when a file was
/// at fault.
pub fn recognition_error(e: objloc_recognition::RecognitionError) -> PyErr {
    if has_format_error(&e) {
        FormatError::new_err(one_line(&e))
    } else {
        RecognitionError::new_err(one_line(&e))
    }
}

fn has_format_error(e: &(dyn std::error::Error + 'static)) -> bool {
    let mut cause: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(c) = cause {
        if c.downcast_ref::<objloc_core::FormatError>().is_some() {
            return true;
        }
        cause = c.source();
    }
    false
}

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ObjlocError", py.get_type::<ObjlocError>())?;
    m.add("FormatError", py.get_type::<FormatError>())?;
    m.add("LocalizerError", py.get_type::<LocalizerError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("PvhkError", py.get_type::<PvhkError>())?;
    m.add("RecognitionError", py.get_type::<RecognitionError>())?;
    m.add("RecordingError", py.get_type::<RecordingError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    Ok(())
}
