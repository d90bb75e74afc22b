//! The Python binding of objloc: `import objloc`. The native module `objloc._objloc` holds
//! the classes and functions; `python/objloc/__init__.py` re-exports them with `objloc.pvhk`
//! and `objloc.scanmatch` as submodules.

mod algorithms;
mod arrays;
mod data;
mod errors;
mod localizer;
mod recordings;
mod types;

use pyo3::prelude::*;

/// objloc's native module; import `objloc` instead.
#[pymodule]
fn _objloc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<types::Pose>()?;
    m.add_class::<types::Hypothesis>()?;
    m.add_class::<types::Health>()?;
    m.add_class::<types::Estimate>()?;
    m.add_class::<data::ObjectMap>()?;
    m.add_class::<data::OccupancyGrid>()?;
    m.add_class::<data::World>()?;
    m.add_class::<data::Frame>()?;
    m.add_class::<data::Dataset>()?;
    m.add_class::<data::ModelLibrary>()?;
    m.add_class::<data::CarmenLog>()?;
    m.add_class::<data::CarmenScan>()?;
    m.add_class::<data::Camera>()?;
    m.add_class::<recordings::Bag>()?;
    m.add_class::<localizer::Localizer>()?;
    m.add_class::<algorithms::Recognition>()?;
    m.add_class::<algorithms::Match>()?;
    m.add_function(wrap_pyfunction!(localizer::config_toml, m)?)?;
    m.add_function(wrap_pyfunction!(algorithms::recognize, m)?)?;
    m.add_function(wrap_pyfunction!(algorithms::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(algorithms::describe, m)?)?;
    m.add_function(wrap_pyfunction!(algorithms::distance, m)?)?;
    m.add_function(wrap_pyfunction!(algorithms::default_config, m)?)?;
    m.add_function(wrap_pyfunction!(algorithms::align, m)?)?;
    m.add_function(wrap_pyfunction!(algorithms::methods, m)?)?;
    m.add_function(wrap_pyfunction!(algorithms::scan_to_points, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
