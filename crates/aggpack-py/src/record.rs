//! `Record`: a result with attributes, built from the library's serde serialisation (so its attribute names are
//! the library's field names, the same as the CLI's `--json`).

use pyo3::exceptions::PyAttributeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use serde::Serialize;

/// A result: its fields as attributes (nested results are `Record`s too), `to_dict()` for plain Python values.
#[pyclass(module = "aggpack", name = "Record", frozen)]
pub struct Record {
    kind: String,
    data: Py<PyDict>,
}

impl Record {
    /// A record of kind `kind` (its name in `repr`) holding `data`.
    pub fn new(kind: &str, data: Bound<'_, PyDict>) -> Record {
        Record { kind: kind.to_string(), data: data.unbind() }
    }

    /// The serde serialisation of `value` as a record.
    pub fn from_serde<'py, T: Serialize>(py: Python<'py>, kind: &str, value: &T) -> PyResult<Bound<'py, Record>> {
        let obj = pythonize::pythonize(py, value).map_err(crate::convert::internal)?;
        let dict = obj.cast_into::<PyDict>().map_err(|e| crate::convert::internal(e.to_string()))?;
        Bound::new(py, Record::new(kind, dict))
    }

    /// The fields (for the Rust side).
    pub fn dict<'py>(&self, py: Python<'py>) -> &Bound<'py, PyDict> {
        self.data.bind(py)
    }
}

/// A field's value as seen from Python: dicts become records, lists of dicts lists of records.
fn view<'py>(py: Python<'py>, key: &str, v: Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(Bound::new(py, Record::new(key, d.copy()?))?.into_any());
    }
    if let Ok(l) = v.cast::<PyList>() {
        let items = l.iter().map(|x| view(py, key, x)).collect::<PyResult<Vec<_>>>()?;
        return Ok(PyList::new(py, items)?.into_any());
    }
    Ok(v)
}

/// A deep copy made of plain Python values (records and objects with `to_dict` become dicts).
pub fn plain<'py>(py: Python<'py>, v: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    if let Ok(d) = v.cast::<PyDict>() {
        let out = PyDict::new(py);
        for (k, x) in d.iter() {
            out.set_item(k, plain(py, &x)?)?;
        }
        return Ok(out.into_any());
    }
    if let Ok(l) = v.cast::<PyList>() {
        let items = l.iter().map(|x| plain(py, &x)).collect::<PyResult<Vec<_>>>()?;
        return Ok(PyList::new(py, items)?.into_any());
    }
    if let Ok(t) = v.cast::<PyTuple>() {
        let items = t.iter().map(|x| plain(py, &x)).collect::<PyResult<Vec<_>>>()?;
        return Ok(PyTuple::new(py, items)?.into_any());
    }
    if let Ok(r) = v.cast::<Record>() {
        return plain(py, r.get().data.bind(py).as_any());
    }
    if v.hasattr("to_dict")? && !v.hasattr("dtype")? {
        return v.call_method0("to_dict");
    }
    if v.hasattr("copy")? && v.hasattr("dtype")? {
        return v.call_method0("copy");
    }
    Ok(v.clone())
}

#[pymethods]
impl Record {
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.data.bind(py).get_item(name)? {
            Some(v) => view(py, name, v),
            None => Err(PyAttributeError::new_err(format!("{} has no field {name:?}", self.kind))),
        }
    }

    /// The field names.
    fn __dir__(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        let mut keys: Vec<String> = self.data.bind(py).keys().extract()?;
        keys.push("to_dict".into());
        Ok(keys)
    }

    /// The fields as a plain dict (a deep copy; numpy arrays copied).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        plain(py, self.data.bind(py).as_any())
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let d = self.data.bind(py);
        let mut parts = Vec::new();
        for (k, v) in d.iter() {
            parts.push(format!("{}={}", k.str()?, v.repr()?));
        }
        Ok(format!("{}({})", self.kind, parts.join(", ")))
    }
}
