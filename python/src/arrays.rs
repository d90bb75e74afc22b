//! Array arguments: anything numpy can read as float64, checked for shape.

use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// `obj` as a C-contiguous float64 array: no copy when it already is one.
pub(crate) fn as_float64<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let np = obj.py().import("numpy")?;
    np.call_method1("ascontiguousarray", (obj, "float64"))
}

/// A 2-D float64 array (any array-like), with `cols` columns when given.
pub fn array2<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
    cols: &[usize],
) -> PyResult<PyReadonlyArray2<'py, f64>> {
    let a = match obj.cast::<PyArray2<f64>>() {
        Ok(a) if a.is_c_contiguous() => a.clone(),
        _ => {
            let a = as_float64(obj)?;
            if a.cast::<PyArray1<f64>>().is_ok_and(|a| a.len() == 0) {
                // An empty list: no rows.
                let np = obj.py().import("numpy")?;
                let cols = cols.first().copied().unwrap_or(0);
                np.call_method1("zeros", ((0usize, cols),))?
                    .cast_into::<PyArray2<f64>>()?
            } else {
                a.cast_into::<PyArray2<f64>>()
                    .map_err(|_| PyValueError::new_err(format!("{what} must be a 2-D array")))?
            }
        }
    };
    let shape = a.shape();
    if !cols.is_empty() && !cols.contains(&shape[1]) {
        let want: Vec<String> = cols.iter().map(|c| c.to_string()).collect();
        return Err(PyValueError::new_err(format!(
            "{what} must have {} columns, got shape {:?}",
            want.join(" or "),
            shape
        )));
    }
    Ok(a.readonly())
}

/// A 1-D float64 array (any array-like).
pub fn array1<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<PyReadonlyArray1<'py, f64>> {
    let a = match obj.cast::<PyArray1<f64>>() {
        Ok(a) if a.is_c_contiguous() => a.clone(),
        _ => as_float64(obj)?
            .cast_into::<PyArray1<f64>>()
            .map_err(|_| PyValueError::new_err(format!("{what} must be a 1-D array")))?,
    };
    Ok(a.readonly())
}
