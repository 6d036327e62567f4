//! `aggpack.mixdesign`: Superpave volumetrics (vectorised over specimens), gyratory compaction-curve analysis
//! (gyrations and heights or %Gmm as arrays), OLS with ANOVA, Box-Cox and the seeded SOM.

use mixdesign::compaction::{CompactionCurve, CompactionParams, SpecimenProperties};
use mixdesign::design_loop::{self, DesignState, DesignTargets, TrialMeasurement, TrialSpecimen};
use mixdesign::stats;
use mixdesign::volumetrics::{VolumetricInput, Volumetrics};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{array1, value_error, vec_f64, with_overrides};
use crate::record::Record;

/// Broadcasts the inputs with numpy (`None` stays `None`), returning their common length and the columns.
fn broadcast(py: Python<'_>, cols: &[(&str, Option<&Bound<'_, PyAny>>)]) -> PyResult<(bool, Vec<Option<Vec<f64>>>)> {
    let np = py.import("numpy")?;
    let present: Vec<Bound<'_, PyAny>> = cols.iter().filter_map(|(_, c)| c.cloned()).collect();
    let scalar = present.iter().all(|c| c.extract::<f64>().is_ok());
    let arrays = np.call_method1("broadcast_arrays", pyo3::types::PyTuple::new(py, &present)?).map_err(|e| {
        let names: Vec<&str> = cols.iter().filter(|(_, c)| c.is_some()).map(|(n, _)| *n).collect();
        PyValueError::new_err(format!("{}: shapes do not broadcast together ({e})", names.join(", ")))
    })?;
    let mut it = arrays.try_iter()?;
    let mut out = Vec::new();
    for (name, c) in cols {
        match c {
            None => out.push(None),
            Some(_) => {
                let a = it.next().ok_or_else(|| crate::convert::internal("broadcast lost a column"))??;
                let flat = a.call_method0("ravel")?;
                out.push(Some(vec_f64(&flat, name)?));
            }
        }
    }
    Ok((scalar, out))
}

/// Superpave volumetrics (AASHTO R 35 / MS-2): Va, %Gmm, VMA, VFA, Gse, Pba, Pbe, Ps, Vbe and the dust
/// proportion. Each argument is a number or an array (broadcast together, one specimen per element); with
/// arrays every field of the result is an array (`dust_proportion` NaN where undefined) and `warnings` a list
/// per specimen. A bad specimen raises `ValueError` naming its index and the field.
#[pyfunction]
#[pyo3(signature = (gmb, gmm, pb_pct, gsb, gb, p200_pct=None))]
fn volumetrics<'py>(
    py: Python<'py>,
    gmb: &Bound<'py, PyAny>,
    gmm: &Bound<'py, PyAny>,
    pb_pct: &Bound<'py, PyAny>,
    gsb: &Bound<'py, PyAny>,
    gb: &Bound<'py, PyAny>,
    p200_pct: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, Record>> {
    // One specimen of plain numbers: no numpy round trip (a tenth of the cost of a call).
    let num = |x: &Bound<'py, PyAny>| x.extract::<f64>().ok();
    if let (Some(gmb), Some(gmm), Some(pb_pct), Some(gsb), Some(gb)) =
        (num(gmb), num(gmm), num(pb_pct), num(gsb), num(gb))
    {
        let p200 = match p200_pct {
            None => Some(None),
            Some(p) => num(p).map(Some),
        };
        if let Some(p200_pct) = p200 {
            let v = VolumetricInput { gmb, gmm, pb_pct, gsb, gb, p200_pct }.compute().map_err(value_error)?;
            return Record::from_serde(py, "Volumetrics", &v);
        }
    }
    let (scalar, cols) = broadcast(
        py,
        &[
            ("gmb", Some(gmb)),
            ("gmm", Some(gmm)),
            ("pb_pct", Some(pb_pct)),
            ("gsb", Some(gsb)),
            ("gb", Some(gb)),
            ("p200_pct", p200_pct),
        ],
    )?;
    let col = |k: usize| cols[k].as_deref().unwrap_or(&[]);
    let n = col(0).len();
    let mut rows: Vec<Volumetrics> = Vec::with_capacity(n);
    for i in 0..n {
        let input = VolumetricInput {
            gmb: col(0)[i],
            gmm: col(1)[i],
            pb_pct: col(2)[i],
            gsb: col(3)[i],
            gb: col(4)[i],
            p200_pct: cols[5].as_ref().map(|p| p[i]),
        };
        let v = input.compute().map_err(|e| {
            if scalar {
                value_error(e)
            } else {
                PyValueError::new_err(format!("specimen {i}: {e}"))
            }
        })?;
        rows.push(v);
    }
    if scalar {
        return Record::from_serde(py, "Volumetrics", &rows[0]);
    }
    let d = PyDict::new(py);
    type Field = (&'static str, fn(&Volumetrics) -> f64);
    let fields: [Field; 10] = [
        ("va_pct", |v| v.va_pct),
        ("pct_gmm", |v| v.pct_gmm),
        ("vma_pct", |v| v.vma_pct),
        ("vfa_pct", |v| v.vfa_pct),
        ("gse", |v| v.gse),
        ("pba_pct", |v| v.pba_pct),
        ("pbe_pct", |v| v.pbe_pct),
        ("ps_pct", |v| v.ps_pct),
        ("vbe_pct", |v| v.vbe_pct),
        ("dust_proportion", |v| v.dust_proportion.unwrap_or(f64::NAN)),
    ];
    for (name, f) in fields {
        d.set_item(name, array1(py, rows.iter().map(f).collect()))?;
    }
    d.set_item("warnings", PyList::new(py, rows.iter().map(|v| v.warnings.clone()))?)?;
    Bound::new(py, Record::new("Volumetrics", d))
}

/// Gyratory compaction-curve analysis (`mixdesign::compaction`, the same as `aggpack compaction --json`):
/// from a height log (`heights_mm` with `gmm` and `final_gmb` and/or `specimen_mass_g`) or from a %Gmm curve
/// (`pct_gmm`). `params` is a dict of the analysis parameters by their library names (`nini`, `ndes`, `nmax`,
/// `height_resolution_mm`, `locking_point_rule` as "two_one", ..., `cei_baseline_pct_gmm`, `cei_limit_pct_gmm`,
/// `tdi_limit_pct_gmm`, `area_rule` as "trapezoid" or "log_linear"); missing ones take the defaults
/// (N_ini 8, N_des 100, 0.1 mm, LP 2-1). Returns the report, with the curve's `pct_gmm` as an array.
#[pyfunction]
#[pyo3(signature = (gyrations, *, heights_mm=None, pct_gmm=None, gmm=None, final_gmb=None, specimen_mass_g=None,
    mould_diameter_mm=150.0, params=None))]
#[allow(clippy::too_many_arguments)]
fn compaction<'py>(
    py: Python<'py>,
    gyrations: &Bound<'py, PyAny>,
    heights_mm: Option<&Bound<'py, PyAny>>,
    pct_gmm: Option<&Bound<'py, PyAny>>,
    gmm: Option<f64>,
    final_gmb: Option<f64>,
    specimen_mass_g: Option<f64>,
    mould_diameter_mm: f64,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, Record>> {
    let g = vec_f64(gyrations, "gyrations")?;
    let gyr = g
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            if x >= 0.0 && x.fract() == 0.0 && x <= u32::MAX as f64 {
                Ok(x as u32)
            } else {
                Err(PyValueError::new_err(format!("gyrations[{i}] = {x} must be a whole number >= 0")))
            }
        })
        .collect::<PyResult<Vec<u32>>>()?;
    let curve = match (heights_mm, pct_gmm) {
        (Some(h), None) => {
            let gmm = gmm.ok_or_else(|| PyValueError::new_err("a height log needs gmm (AASHTO T 209)"))?;
            let spec = SpecimenProperties { specimen_mass_g, mould_diameter_mm, gmm, final_gmb };
            CompactionCurve::from_heights(gyr, vec_f64(h, "heights_mm")?, &spec).map_err(value_error)?
        }
        (None, Some(p)) => CompactionCurve::from_pct_gmm(gyr, vec_f64(p, "pct_gmm")?).map_err(value_error)?,
        _ => return Err(PyValueError::new_err("give exactly one of heights_mm or pct_gmm")),
    };
    let p: CompactionParams = with_overrides(py, &CompactionParams::default(), params, "params")?;
    let report = curve.analyse(&p).map_err(value_error)?;
    let rec = Record::from_serde(py, "CompactionReport", &report)?;
    rec.get().dict(py).set_item("pct_gmm", array1(py, curve.pct_gmm().to_vec()))?;
    Ok(rec)
}

/// Ordinary least squares with the ANOVA table: `columns` maps predictor names to arrays, `y` the response.
#[pyfunction]
fn ols<'py>(py: Python<'py>, columns: &Bound<'py, PyDict>, y: &Bound<'py, PyAny>) -> PyResult<Bound<'py, Record>> {
    let mut names = Vec::new();
    let mut cols = Vec::new();
    for (k, v) in columns.iter() {
        let name: String = k.extract()?;
        cols.push(vec_f64(&v, &name)?);
        names.push(name);
    }
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let fit = stats::ols::ols(&refs, &cols, &vec_f64(y, "y")?).map_err(value_error)?;
    Record::from_serde(py, "OlsFit", &fit)
}

/// The Box-Cox transform of `y` (a number or an array) with `lambda_` (the Box-Cox lambda).
#[pyfunction]
fn box_cox<'py>(py: Python<'py>, y: &Bound<'py, PyAny>, lambda_: f64) -> PyResult<Bound<'py, PyAny>> {
    if let Ok(x) = y.extract::<f64>() {
        return Ok(stats::transform::box_cox(x, lambda_).map_err(value_error)?.into_pyobject(py)?.into_any());
    }
    let v = vec_f64(y, "y")?;
    let out =
        v.iter().map(|&x| stats::transform::box_cox(x, lambda_)).collect::<Result<Vec<_>, _>>().map_err(value_error)?;
    Ok(array1(py, out))
}

/// The profile-likelihood search of the Box-Cox lambda for a regression of `y` on `columns` (a dict of
/// arrays) over the grid `lo, lo + step, ..., hi`.
#[pyfunction]
#[pyo3(signature = (columns, y, lo=-5.0, hi=5.0, step=0.25))]
fn box_cox_search<'py>(
    py: Python<'py>,
    columns: &Bound<'py, PyDict>,
    y: &Bound<'py, PyAny>,
    lo: f64,
    hi: f64,
    step: f64,
) -> PyResult<Bound<'py, Record>> {
    let cols = columns.iter().map(|(k, v)| vec_f64(&v, &k.extract::<String>()?)).collect::<PyResult<Vec<_>>>()?;
    let s = stats::transform::box_cox_search(&cols, &vec_f64(y, "y")?, lo, hi, step).map_err(value_error)?;
    Record::from_serde(py, "BoxCoxSearch", &s)
}

/// Trains the seeded self-organising map on `data` (rows are samples); `params` is a dict of
/// `mixdesign::stats::som::SomParams` (`rows`, `cols`, `epochs`, `lr_start`, `lr_end`, `sigma_start`,
/// `sigma_end`, `seed`). Returns the map (`params`, `weights`) and `classes`, each sample's node.
#[pyfunction]
fn som<'py>(py: Python<'py>, data: &Bound<'py, PyAny>, params: &Bound<'py, PyDict>) -> PyResult<Bound<'py, Record>> {
    let p: stats::som::SomParams =
        pythonize::depythonize(params.as_any()).map_err(|e| PyValueError::new_err(format!("params: {e}")))?;
    let rows: Vec<Vec<f64>> =
        data.try_iter()?.enumerate().map(|(i, r)| vec_f64(&r?, &format!("data[{i}]"))).collect::<PyResult<_>>()?;
    let m = stats::som::Som::train(&rows, &p).map_err(value_error)?;
    let classes: Vec<usize> = rows.iter().map(|r| m.classify(r)).collect();
    let rec = Record::from_serde(py, "Som", &m)?;
    rec.get().dict(py).set_item("classes", classes)?;
    Ok(rec)
}

/// A record's or dict's fields as a library struct (a record from this module passes back as it came).
fn from_py<T: serde::de::DeserializeOwned>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    let plain = crate::record::plain(obj.py(), obj)?;
    pythonize::depythonize(&plain).map_err(|e| PyValueError::new_err(format!("{what}: {e}")))
}

/// The design targets of the filler/binder loop (`vma_target_pct` 15, `va_target_pct` 4,
/// `filler_specific_gravity` 2.800, `water_density_g_cm3` 1, `eq_4_7` "Corrected") with `targets`' keys replaced.
fn targets(py: Python<'_>, t: Option<&Bound<'_, PyDict>>) -> PyResult<DesignTargets> {
    with_overrides(py, &DesignTargets::default(), t, "targets")
}

/// The first filler/binder estimate of the design loop (Eqs 4.3-4.9) from a trial specimen without filler:
/// `trial` a dict of `gmb`, `gmm`, `pb_pct`, `gsb`, `gb` and optional `total_volume_cm3`, `mass_g`, `vma_pct`,
/// `pba_pct`; `targets` overrides the design targets. Returns the columns of Table 4.4 (`percent_filler`,
/// `percent_binder`, masses and volumes).
#[pyfunction]
#[pyo3(signature = (trial, targets=None))]
fn design_first_estimate<'py>(
    py: Python<'py>,
    trial: &Bound<'py, PyAny>,
    targets: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, Record>> {
    let trial: TrialSpecimen = from_py(trial, "trial")?;
    let e = design_loop::first_estimate(&trial, &self::targets(py, targets)?).map_err(value_error)?;
    Record::from_serde(py, "FillerBinderEstimate", &e)
}

/// Runs the design loop from `start` (`percent_filler`, `percent_binder`: a dict or the first estimate):
/// `lab(state)` measures each design (`state.percent_filler`, `state.percent_binder`) and returns a dict with
/// `vma_pct` and `va_pct`; filler moves by the VMA excess, binder by the R 35 rule, until Va and VMA are within
/// `tol_pct` of the targets or `max_trials` are spent. Returns `trials` (each `design` and `measured`) and
/// `converged`. An exception raised by `lab` stops the loop and propagates.
#[pyfunction]
#[pyo3(signature = (start, lab, *, aggregate_mass_per_cm3, targets=None, tol_pct=0.2, max_trials=10))]
fn design_loop_run<'py>(
    py: Python<'py>,
    start: &Bound<'py, PyAny>,
    lab: &Bound<'py, PyAny>,
    aggregate_mass_per_cm3: f64,
    targets: Option<&Bound<'py, PyDict>>,
    tol_pct: f64,
    max_trials: usize,
) -> PyResult<Bound<'py, Record>> {
    let start: DesignState = {
        let d = PyDict::new(py);
        for k in ["percent_filler", "percent_binder"] {
            let v = start
                .get_item(k)
                .or_else(|_| start.getattr(k))
                .map_err(|_| PyValueError::new_err(format!("start: needs {k} (a dict or the first estimate)")))?;
            d.set_item(k, v)?;
        }
        from_py(d.as_any(), "start")?
    };
    let t = self::targets(py, targets)?;
    let mut py_err: Option<PyErr> = None;
    let res = design_loop::run(start, &t, aggregate_mass_per_cm3, tol_pct, max_trials, |s| {
        let out = Record::from_serde(py, "DesignState", s)
            .and_then(|rec| lab.call1((rec,)))
            .and_then(|m| from_py::<TrialMeasurement>(&m, "lab(state) result"));
        out.map_err(|e| {
            let msg = e.to_string();
            py_err = Some(e);
            mixdesign::MixDesignError::OutOfRange {
                field: "lab",
                value: f64::NAN,
                range: "a measurement",
                context: msg,
            }
        })
    });
    if let Some(e) = py_err {
        return Err(e);
    }
    let r = res.map_err(value_error)?;
    let d = PyDict::new(py);
    let trials = r
        .trials
        .iter()
        .map(|(s, m)| {
            let t = PyDict::new(py);
            t.set_item("design", Record::from_serde(py, "DesignState", s)?)?;
            t.set_item("measured", Record::from_serde(py, "TrialMeasurement", m)?)?;
            Bound::new(py, Record::new("Trial", t))
        })
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("trials", PyList::new(py, trials)?)?;
    d.set_item("converged", r.converged)?;
    Bound::new(py, Record::new("DesignLoopReport", d))
}

/// Adds the mix-design functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(volumetrics, m)?)?;
    m.add_function(wrap_pyfunction!(compaction, m)?)?;
    m.add_function(wrap_pyfunction!(ols, m)?)?;
    m.add_function(wrap_pyfunction!(box_cox, m)?)?;
    m.add_function(wrap_pyfunction!(box_cox_search, m)?)?;
    m.add_function(wrap_pyfunction!(som, m)?)?;
    m.add_function(wrap_pyfunction!(design_first_estimate, m)?)?;
    m.add_function(wrap_pyfunction!(design_loop_run, m)?)?;
    Ok(())
}
