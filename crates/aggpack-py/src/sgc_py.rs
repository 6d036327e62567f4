//! `aggpack.sgc`: a virtual gyratory compaction (`sgc_sim::run`) of a spec given as a dict or a TOML path, with an
//! optional progress callback, and the expansion of a sweep manifest into its cases.

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use sgc_sim::compactor::{GyrationRecord, Observer, SgcReport};
use sgc_sim::sweep::Manifest;
use sgc_sim::SgcSpec;

use crate::convert::{array1, value_error};
use crate::record::Record;

/// Calls the Python callback after each gyration (re-acquiring the GIL); the first exception it raises is kept
/// and re-raised when the run returns, and later gyrations no longer call it. Writes the snapshots the spec asks
/// for (`output.vtk_every`) as `aggpack sgc run` does: `<vtk_dir>/<name>_<gyration>.vtu` (vertices with
/// `radius_m`, `coarse`, `particle_id`) and the series `<vtk_dir>/<name>.pvd` (time: the gyration).
struct Progress {
    callback: Option<Py<PyAny>>,
    error: Option<PyErr>,
    series: vtk_xml::Pvd,
}

impl Observer for Progress {
    fn gyration(&mut self, r: &GyrationRecord) {
        let Some(cb) = &self.callback else { return };
        if self.error.is_some() {
            return;
        }
        let res = Python::attach(|py| -> PyResult<()> {
            let rec = Record::from_serde(py, "GyrationRecord", r)?;
            cb.call1(py, (rec,))?;
            Ok(())
        });
        if let Err(e) = res {
            self.error = Some(e);
        }
    }
    fn snapshot(&mut self, f: &sgc_sim::Snapshot) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        use vtk_xml::{Field, Topology, Values};
        let coarse: Vec<u8> = f.coarse.iter().map(|&c| u8::from(c)).collect();
        let ids: Vec<i64> = f.particle_ids().into_iter().map(|i| i as i64).collect();
        let fields = [
            Field::scalar("radius_m", f.radii),
            Field { name: "coarse", components: 1, values: Values::U8(&coarse) },
            Field { name: "particle_id", components: 1, values: Values::I64(&ids) },
        ];
        let file = format!("{}_{:04}.vtu", f.name, f.gyration);
        vtk_xml::write_vtu(&f.dir.join(&file), f.centres, Topology::Vertices, &fields, &[])?;
        self.series.push(f64::from(f.gyration), 0, file);
        self.series.write(&f.dir.join(format!("{}.pvd", f.name)))?;
        Ok(())
    }
}

/// The spec from a dict in the layout of the TOML file, or from a TOML path.
fn load_spec(spec: &Bound<'_, PyAny>) -> PyResult<SgcSpec> {
    if spec.cast::<PyDict>().is_ok() {
        let v: toml::Value = pythonize::depythonize(spec).map_err(|e| PyValueError::new_err(format!("spec: {e}")))?;
        return SgcSpec::from_value(v, "spec dict").map_err(value_error);
    }
    let path: PathBuf = spec
        .extract()
        .map_err(|_| PyValueError::new_err("spec: expected a dict in the SPEC.toml layout or a path to one"))?;
    SgcSpec::load(&path).map_err(value_error)
}

/// The run's summary: the keys of `aggpack sgc run --json` (per-gyration numbers as numpy arrays) and `records`,
/// the full record of each gyration.
fn summary<'py>(py: Python<'py>, r: &SgcReport) -> PyResult<Bound<'py, Record>> {
    let d = PyDict::new(py);
    let col = |f: fn(&GyrationRecord) -> f64| array1(py, r.gyrations.iter().map(f).collect());
    d.set_item("name", &r.name)?;
    d.set_item("seed", r.seed)?;
    d.set_item("gyrations", r.gyrations.iter().map(|g| g.gyration).collect::<Vec<u32>>())?;
    d.set_item("height_mm", col(|g| g.height_mm))?;
    d.set_item("pct_gmm", col(|g| g.pct_gmm))?;
    d.set_item("servo_mean_error", col(|g| g.servo_mean_error))?;
    d.set_item("ram_force_n", array1(py, r.ram_force_n()))?;
    d.set_item("target_ram_force_n", r.target_ram_force_n)?;
    d.set_item("inertial_number", col(|g| g.inertial_number_gyration))?;
    d.set_item("wall_time_s", r.wall_time_s)?;
    d.set_item("speedup", r.speedup)?;
    d.set_item("particles", r.particles)?;
    d.set_item("fine_mass_pct", r.fine_mass_percent)?;
    d.set_item("dt_s", r.dt_s)?;
    d.set_item("steps", r.steps)?;
    d.set_item("particle_steps_per_s", r.particle_steps_per_s)?;
    d.set_item("loaded_height_mm", r.loaded_height_mm)?;
    d.set_item("mould_diameter_mm", r.mould_diameter_mm)?;
    for (key, value) in [
        ("measures", pythonize::pythonize(py, &r.measures)),
        ("phase_times", pythonize::pythonize(py, &r.phase_times)),
        ("force_pdf", pythonize::pythonize(py, &r.force_pdf)),
        ("records", pythonize::pythonize(py, &r.gyrations)),
    ] {
        d.set_item(key, value.map_err(crate::convert::internal)?)?;
    }
    Bound::new(py, Record::new("SgcReport", d))
}

/// Runs the compactor of `spec` (a dict in the SPEC.toml layout, or the path of one; see
/// `fixtures/examples/sgc/`) as `aggpack sgc run SPEC --json` does, with the GIL released. `threads` overrides
/// the spec's (the results do not depend on it); `seed` and `name` override the spec's. `progress`, if given,
/// is called after each gyration with its record (`gyration`, `height_mm`, `pct_gmm`, ...). With
/// `output.vtk_every` the snapshots are written for ParaView as `aggpack sgc run` writes them. Returns the
/// summary: `gyrations`, `height_mm`, `pct_gmm`, `servo_mean_error`, `ram_force_n` (N) and `inertial_number`
/// per gyration (arrays), `target_ram_force_n`, `measures`, `force_pdf`, timings, `records`.
#[pyfunction(name = "sgc_run")]
#[pyo3(signature = (spec, *, threads=None, seed=None, name=None, progress=None))]
fn run<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyAny>,
    threads: Option<usize>,
    seed: Option<u64>,
    name: Option<String>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, Record>> {
    let mut spec = load_spec(spec)?;
    if let Some(t) = threads {
        spec.threads = t;
    }
    if let Some(s) = seed {
        spec.seed = s;
    }
    if let Some(n) = name {
        spec.name = n;
    }
    spec.validate().map_err(value_error)?;
    let mut obs = Progress { callback: progress, error: None, series: vtk_xml::Pvd::new() };
    let report = py.detach(|| sgc_sim::run(&spec, &mut obs));
    if let Some(e) = obs.error {
        return Err(e);
    }
    summary(py, &report.map_err(value_error)?)
}

/// Expands a sweep manifest (TOML path; `[grid]` and `[[case]]` over a base spec) as `aggpack sweep run` does,
/// without running it: `name`, `hash`, and `cases` (records with `index`, `id`, `seed`, `spec`, the full spec
/// of the case as a dict); `run(case.spec, seed=case.seed, name=case.id)` runs a case as the sweep does.
#[pyfunction]
fn sweep_cases<'py>(py: Python<'py>, manifest: PathBuf) -> PyResult<Bound<'py, Record>> {
    let m = Manifest::load(&manifest).map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("name", &m.name)?;
    d.set_item("hash", &m.hash)?;
    let cases = m.cases.iter().map(|c| Record::from_serde(py, "SweepCase", c)).collect::<PyResult<Vec<_>>>()?;
    d.set_item("cases", PyList::new(py, cases)?)?;
    Bound::new(py, Record::new("SweepManifest", d))
}

/// Adds the compactor functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_cases, m)?)?;
    Ok(())
}
