//! Python values and numpy arrays to plain vectors, library errors to Python exceptions.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// Bad input: a `ValueError` with the library's message.
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A conversion that cannot fail on valid data failed (a bug of the binding, not of the input).
pub fn internal(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(format!("aggpack internal conversion error: {e}"))
}

/// A shape as numpy prints it: `(2, 3)`, `(4,)`, `()`.
pub fn shape_str(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")),
    }
}

/// `obj` as a C-contiguous float64 array of `ndim` dimensions (lists, tuples, integer arrays accepted);
/// the error names `name`, the dtype and the shape.
pub fn float_array<'py>(obj: &Bound<'py, PyAny>, name: &str, ndim: usize) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let np = obj.py().import("numpy")?;
    let a = np
        .call_method1("asarray", (obj,))
        .map_err(|e| PyValueError::new_err(format!("{name}: not an array of numbers ({e})")))?;
    let dtype = a.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u" | "b") {
        return Err(PyValueError::new_err(format!(
            "{name}: expected real numbers (float64), got dtype {} with shape {}",
            dtype.str()?,
            shape_str(&shape)
        )));
    }
    if shape.len() != ndim {
        return Err(PyValueError::new_err(format!(
            "{name}: expected a {ndim}-D array, got shape {} (dtype {})",
            shape_str(&shape),
            dtype.str()?
        )));
    }
    let kwargs = pyo3::types::PyDict::new(obj.py());
    kwargs.set_item("dtype", "float64")?;
    let a = np.call_method("ascontiguousarray", (a,), Some(&kwargs))?;
    let arr = a.cast_into::<PyArrayDyn<f64>>().map_err(|e| internal(e.to_string()))?;
    let ro = arr.readonly();
    Ok((ro.as_slice().map_err(internal)?.to_vec(), shape))
}

/// A 1-D array of numbers.
pub fn vec_f64(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    Ok(float_array(obj, name, 1)?.0)
}

/// A 1-D array of numbers of length `n`.
pub fn vec_f64_len(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<f64>> {
    let v = vec_f64(obj, name)?;
    if v.len() != n {
        return Err(PyValueError::new_err(format!("{name}: expected {n} values, got {}", v.len())));
    }
    Ok(v)
}

/// An `n x 3` array (`n` = `None`: any number of rows).
pub fn rows3(obj: &Bound<'_, PyAny>, name: &str, n: Option<usize>) -> PyResult<Vec<[f64; 3]>> {
    let (v, shape) = float_array(obj, name, 2)?;
    if shape[1] != 3 || n.is_some_and(|n| shape[0] != n) {
        let rows = n.map(|n| n.to_string()).unwrap_or_else(|| "N".into());
        return Err(PyValueError::new_err(format!("{name}: expected shape ({rows}, 3), got {}", shape_str(&shape))));
    }
    Ok(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// A 1-D array of non-negative integers below `limit` (material or template indices); the error names the row.
pub fn indices(obj: &Bound<'_, PyAny>, name: &str, n: usize, limit: usize) -> PyResult<Vec<usize>> {
    let v = vec_f64_len(obj, name, n)?;
    v.iter()
        .enumerate()
        .map(|(i, &x)| {
            if x >= 0.0 && x.fract() == 0.0 && (x as usize) < limit {
                Ok(x as usize)
            } else {
                Err(PyValueError::new_err(format!("{name}[{i}] = {x} must be an integer in [0, {limit})")))
            }
        })
        .collect()
}

/// An `N x cols` array of non-negative integers below `limit` (face vertex indices), flattened row by row;
/// the error names the row and column.
pub fn indices_2d(obj: &Bound<'_, PyAny>, name: &str, cols: usize, limit: usize) -> PyResult<Vec<usize>> {
    let (v, shape) = float_array(obj, name, 2)?;
    if shape[1] != cols {
        return Err(PyValueError::new_err(format!("{name}: expected shape (N, {cols}), got {}", shape_str(&shape))));
    }
    v.iter()
        .enumerate()
        .map(|(k, &x)| {
            if x >= 0.0 && x.fract() == 0.0 && (x as usize) < limit {
                Ok(x as usize)
            } else {
                Err(PyValueError::new_err(format!(
                    "{name}[{}, {}] = {x} must be an integer in [0, {limit})",
                    k / cols,
                    k % cols
                )))
            }
        })
        .collect()
}

/// A float64 numpy array of a vector.
pub fn array1<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyAny> {
    v.into_pyarray(py).into_any()
}

/// An `n x 3` float64 numpy array.
pub fn array_n3<'py>(py: Python<'py>, rows: &[[f64; 3]]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    let a = Array2::from_shape_vec((rows.len(), 3), flat).map_err(internal)?;
    Ok(a.into_pyarray(py).into_any())
}

/// An `n x 2` int64 numpy array.
pub fn array_n2_i64<'py>(py: Python<'py>, rows: &[[i64; 2]]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<i64> = rows.iter().flatten().copied().collect();
    let a = Array2::from_shape_vec((rows.len(), 2), flat).map_err(internal)?;
    let arr = a.into_pyarray(py);
    debug_assert_eq!(arr.ndim(), 2);
    Ok(arr.into_any())
}

/// `defaults` with the keys of `overrides` replaced (the library's serde names); an unknown key or a value of the
/// wrong type is a `ValueError` naming `what` and the key.
pub fn with_overrides<T: serde::Serialize + serde::de::DeserializeOwned>(
    py: Python<'_>,
    defaults: &T,
    overrides: Option<&Bound<'_, pyo3::types::PyDict>>,
    what: &str,
) -> PyResult<T> {
    let merged = pythonize::pythonize(py, defaults)
        .map_err(internal)?
        .cast_into::<pyo3::types::PyDict>()
        .map_err(|e| internal(e.to_string()))?;
    if let Some(d) = overrides {
        for (k, v) in d.iter() {
            let key: String =
                k.extract().map_err(|_| PyValueError::new_err(format!("{what}: keys must be strings")))?;
            if !merged.contains(&key)? {
                return Err(PyValueError::new_err(format!("{what}: unknown key {key:?}")));
            }
            merged.set_item(key, v)?;
        }
    }
    pythonize::depythonize(merged.as_any()).map_err(|e| PyValueError::new_err(format!("{what}: {e}")))
}
