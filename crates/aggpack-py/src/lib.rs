//! # aggpack-py: the aggpack crates from Python
//!
//! The extension module `aggpack._native` behind the Python package `aggpack` (`python/aggpack/`). It is a thin
//! layer: it converts Python values and numpy arrays to the library's types, calls the library, and converts the
//! results back; every number comes from the library crates (`gradation`, `mixdesign`, `dem-core`).
//!
//! - Results are [`record::Record`]s: attributes named as the library's serde field names (the same names as
//!   the CLI's `--json`), `to_dict()` for a plain dict; sequences of numbers come back as numpy arrays.
//! - Errors: bad input raises `ValueError` with the library's message (naming the field and the value); a DEM
//!   run that stops (non-finite state, excessive overlap, energy blow-up) raises `RuntimeError` with the stop
//!   report (particle, step, a step to try). No panic reaches Python: PyO3 turns one into `PanicException`, and
//!   the library returns `Result` for user data.
//! - [`dem::Scene::run`] releases the GIL while it steps and checks for Ctrl-C between chunks of steps.
#![warn(missing_docs)]

use pyo3::prelude::*;

mod convert;
mod dem;
mod gradation_py;
mod mixdesign_py;
mod packing_py;
mod record;
mod sgc_py;
mod shapes_py;
mod voronoi_py;
mod zones_py;

/// The extension module `aggpack._native` (re-exported by the `aggpack` package and its submodules).
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<record::Record>()?;
    gradation_py::register(m)?;
    mixdesign_py::register(m)?;
    dem::register(m)?;
    sgc_py::register(m)?;
    shapes_py::register(m)?;
    voronoi_py::register(m)?;
    packing_py::register(m)?;
    zones_py::register(m)?;
    Ok(())
}
