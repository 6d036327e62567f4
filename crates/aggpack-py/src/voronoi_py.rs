//! `aggpack.voronoi`: the bounded Voronoi cells of seeds in a box or a cylinder (volumes, centroids, neighbour
//! lists, as `aggpack voronoi --json`), and the constrained tessellation to target cell volumes.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use voronoi_cvt::cvt::{power_newton, random_moves, PowerNewtonParams, RandomMoveParams, TargetVolumes, Wasserstein};
use voronoi_cvt::{tessellate, Cell, CellSummary, Domain, TessellationParams};

use crate::convert::{array1, array_n3, rows3, value_error, vec_f64, vec_f64_len};
use crate::record::Record;

/// The domain of `box` (x0, y0, z0, x1, y1, z1) or `cylinder` (cx, cy, r, z0, z1; the inscribed prism of
/// `sides` sides), as the CLI's `--box` and `--cylinder`.
fn domain(bounds: Option<&Bound<'_, PyAny>>, cylinder: Option<&Bound<'_, PyAny>>, sides: usize) -> PyResult<Domain> {
    match (bounds, cylinder) {
        (Some(b), None) => {
            let b = vec_f64_len(b, "box (x0, y0, z0, x1, y1, z1)", 6)?;
            Domain::cuboid([b[0], b[1], b[2]], [b[3], b[4], b[5]]).map_err(|e| value_error(format!("box: {e}")))
        }
        (None, Some(c)) => {
            let c = vec_f64_len(c, "cylinder (cx, cy, r, z0, z1)", 5)?;
            Domain::prism([c[0], c[1]], c[2], c[3], c[4], sides).map_err(|e| value_error(format!("cylinder: {e}")))
        }
        _ => Err(PyValueError::new_err(
            "give the domain as box=(x0, y0, z0, x1, y1, z1) or cylinder=(cx, cy, r, z0, z1)",
        )),
    }
}

/// The cells of seeds as arrays: `volumes` (N), `centroids` (N x 3), `neighbours` (a list of N int64 arrays
/// of 0-based seed indices, walls left out), and the domain and total volumes.
fn cells_record<'py>(
    py: Python<'py>,
    kind: &str,
    domain: &Domain,
    volumes: Vec<f64>,
    centroids: Vec<[f64; 3]>,
    neighbours: Vec<Vec<usize>>,
) -> PyResult<Bound<'py, Record>> {
    let d = PyDict::new(py);
    d.set_item("domain_volume", domain.volume())?;
    d.set_item("total_volume", volumes.iter().sum::<f64>())?;
    d.set_item("volumes", array1(py, volumes))?;
    d.set_item("centroids", array_n3(py, &centroids)?)?;
    let nb = neighbours
        .into_iter()
        .map(|n| numpy::IntoPyArray::into_pyarray(n.into_iter().map(|j| j as i64).collect::<Vec<_>>(), py))
        .collect::<Vec<_>>();
    d.set_item("neighbours", PyList::new(py, nb)?)?;
    Bound::new(py, Record::new(kind, d))
}

/// The bounded Voronoi cells of `seeds` (N x 3) in `box` or `cylinder` (the CLI's `--box`, `--cylinder`,
/// `--sides`), one per seed in seed order, as `aggpack voronoi --json`: `volumes`, `centroids`, `neighbours`,
/// `faces` (faces per cell, walls included), `domain_volume`, `total_volume`. Lengths are in the seeds' unit.
#[pyfunction(name = "voronoi_cells")]
#[pyo3(signature = (seeds, *, r#box=None, cylinder=None, sides=32))]
fn cells<'py>(
    py: Python<'py>,
    seeds: &Bound<'py, PyAny>,
    r#box: Option<&Bound<'py, PyAny>>,
    cylinder: Option<&Bound<'py, PyAny>>,
    sides: usize,
) -> PyResult<Bound<'py, Record>> {
    let dom = domain(r#box, cylinder, sides)?;
    let seeds = rows3(seeds, "seeds", None)?;
    let cells: Vec<Cell> =
        py.detach(|| tessellate(&dom, &seeds, &TessellationParams::default())).map_err(value_error)?;
    let faces: Vec<usize> = cells.iter().map(|c| c.faces.len()).collect();
    let rec = cells_record(
        py,
        "VoronoiCells",
        &dom,
        cells.iter().map(|c| c.volume).collect(),
        cells.iter().map(|c| c.centroid).collect(),
        cells.iter().map(Cell::neighbours).collect(),
    )?;
    rec.get().dict(py).set_item("faces", faces)?;
    Ok(rec)
}

/// The constrained tessellation: moves `seeds` (N x 3) in `box` or `cylinder` until the cell volumes follow
/// `target_volumes` (N, any scale: rescaled to the domain volume), the error measured as the Wasserstein
/// distance of the sorted volumes. `method` "power_newton" (power weights by Newton steps with
/// `lloyd_steps`, to `volume_tolerance_rel`) or "random_moves" (the dissertation's random moves with `seed`,
/// to `target_error` or `max_iterations`). Returns `seeds` (N x 3), `weights` (N), the cells (`volumes`,
/// `centroids`, `neighbours`), `error`, `iterations`, `accepted`, `converged`.
#[pyfunction(name = "voronoi_cvt")]
#[pyo3(signature = (seeds, target_volumes, *, r#box=None, cylinder=None, sides=32, method="power_newton",
    volume_tolerance_rel=1e-6, max_newton_steps=50, lloyd_steps=2, target_error=0.1, max_iterations=10_000, seed=0))]
#[allow(clippy::too_many_arguments)]
fn cvt<'py>(
    py: Python<'py>,
    seeds: &Bound<'py, PyAny>,
    target_volumes: &Bound<'py, PyAny>,
    r#box: Option<&Bound<'py, PyAny>>,
    cylinder: Option<&Bound<'py, PyAny>>,
    sides: usize,
    method: &str,
    volume_tolerance_rel: f64,
    max_newton_steps: usize,
    lloyd_steps: usize,
    target_error: f64,
    max_iterations: usize,
    seed: u64,
) -> PyResult<Bound<'py, Record>> {
    let dom = domain(r#box, cylinder, sides)?;
    let seeds = rows3(seeds, "seeds", None)?;
    let target = TargetVolumes::from_volumes(&vec_f64(target_volumes, "target_volumes")?, dom.volume())
        .map_err(|e| value_error(format!("target_volumes: {e}")))?;
    let tp = TessellationParams::default();
    let r = match method {
        "power_newton" => {
            let p = PowerNewtonParams { volume_tolerance_rel, max_newton_steps, lloyd_steps };
            py.detach(|| power_newton(&dom, &seeds, &target, &Wasserstein, &p, &tp))
        }
        "random_moves" => {
            let p = RandomMoveParams { target_error, max_iterations, seed, record_every: 100 };
            py.detach(|| random_moves(&dom, &seeds, &target, &Wasserstein, &p, &tp))
        }
        other => {
            return Err(PyValueError::new_err(format!("method = {other:?}: use \"power_newton\" or \"random_moves\"")))
        }
    }
    .map_err(value_error)?;
    let rec = cells_record(
        py,
        "CvtReport",
        &dom,
        r.cells.iter().map(|c| c.volume).collect(),
        r.cells.iter().map(|c| c.centroid).collect(),
        r.cells.iter().map(CellSummary::neighbours).collect(),
    )?;
    let d = rec.get().dict(py);
    d.set_item("seeds", array_n3(py, &r.seeds)?)?;
    d.set_item("weights", array1(py, r.weights.clone()))?;
    d.set_item("error", r.error)?;
    d.set_item("iterations", r.iterations)?;
    d.set_item("accepted", r.accepted)?;
    d.set_item("converged", r.converged)?;
    Ok(rec)
}

/// Adds the tessellation functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cells, m)?)?;
    m.add_function(wrap_pyfunction!(cvt, m)?)?;
    Ok(())
}
