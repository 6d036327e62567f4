//! `aggpack.gradation`: gradations from arrays, files or dicts; NMAS, M 323 control points, Bailey sieves and
//! ratios, RRSB, RDPI, the full report (the CLI's `gradation --json`), blends by mass and the Bailey design.

use std::path::Path;

use gradation::bailey::{self, ControlSieveOptions};
use gradation::io::{self, GradationFile};
use gradation::rdpi::DiffSign;
use gradation::report::{GradationReport, ReportOptions};
use gradation::rrsb::{self, FitBasis, RrsbOptions, SieveSelection};
use gradation::superpave::{self, ControlPointTable, MdlAnchor};
use gradation::{Gradation as LibGradation, GradationError};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{array1, internal, value_error, vec_f64};
use crate::record::Record;

/// Reads a gradation file as the CLI does: a workbook by extension, else CSV (`.csv`) or TOML.
fn read_any(path: &Path, sheet: Option<&str>) -> Result<GradationFile, GradationError> {
    let ps = path.display().to_string();
    let lower = ps.to_ascii_lowercase();
    if [".xlsx", ".xlsm", ".xls", ".ods"].iter().any(|e| lower.ends_with(e)) {
        return gradation::xlsx::from_xlsx_path(path, sheet);
    }
    if let Some(s) = sheet {
        return Err(GradationError::Parse {
            context: ps,
            message: format!("sheet \"{s}\" given, but this is not a workbook (.xlsx, .xls, .ods)"),
        });
    }
    let s = std::fs::read_to_string(path)
        .map_err(|e| GradationError::Parse { context: ps.clone(), message: e.to_string() })?;
    io::from_str_by_name(&s, &ps)
}

/// `file = "..."` references resolved against the directory of `base`.
fn loader(base: &Path) -> impl FnMut(&str) -> Result<GradationFile, GradationError> + '_ {
    move |f: &str| read_any(&base.parent().unwrap_or(Path::new(".")).join(f), None)
}

/// A Python dict as a TOML table (the layout of the gradation and design files).
fn toml_table(d: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Table> {
    pythonize::depythonize::<toml::Table>(d).map_err(|e| PyValueError::new_err(format!("{what}: {e}")))
}

/// An aggregate gradation: sieve sizes (mm, coarse to fine) with cumulative percent passing, and the
/// stockpile properties a file may carry (name, bulk specific gravity, unit weights).
#[pyclass(module = "aggpack", name = "Gradation", frozen)]
#[derive(Clone)]
pub struct Gradation {
    pub(crate) file: GradationFile,
}

impl Gradation {
    fn g(&self) -> &LibGradation {
        &self.file.gradation
    }
}

fn parse_basis(basis: &str) -> PyResult<FitBasis> {
    match basis {
        "passing" => Ok(FitBasis::PercentPassing),
        "retained" => Ok(FitBasis::PercentRetained),
        other => Err(PyValueError::new_err(format!("rrsb basis = {other:?}: use \"passing\" or \"retained\""))),
    }
}

fn parse_anchor(anchor: &str) -> PyResult<MdlAnchor> {
    match anchor {
        "max_size" => Ok(MdlAnchor::MaximumSize),
        "nmas" => Ok(MdlAnchor::Nmas),
        other => Err(PyValueError::new_err(format!("mdl_anchor = {other:?}: use \"max_size\" or \"nmas\""))),
    }
}

fn control_table(control_points: Option<&str>) -> PyResult<ControlPointTable> {
    match control_points {
        None => Ok(ControlPointTable::aashto_m323()),
        Some(p) => {
            let s = std::fs::read_to_string(p)
                .map_err(|e| PyValueError::new_err(format!("reading control-point table {p}: {e}")))?;
            ControlPointTable::from_toml_str(&s, p).map_err(value_error)
        }
    }
}

fn merge<'py>(py: Python<'py>, kind: &str, parts: &[Bound<'py, Record>]) -> PyResult<Bound<'py, Record>> {
    let d = PyDict::new(py);
    for p in parts {
        d.update(p.get().dict(py).as_mapping())?;
    }
    Bound::new(py, Record::new(kind, d))
}

#[pymethods]
impl Gradation {
    /// A gradation from sieve sizes (mm, strictly decreasing) and cumulative percent passing (0-100,
    /// non-increasing); optional name, bulk specific gravity and unit weights (kg/m3) for blends and designs.
    #[new]
    #[pyo3(signature = (sieves_mm, percent_passing, *, name=None, bulk_specific_gravity=None,
        loose_unit_weight_kg_m3=None, rodded_unit_weight_kg_m3=None))]
    fn new(
        sieves_mm: &Bound<'_, PyAny>,
        percent_passing: &Bound<'_, PyAny>,
        name: Option<String>,
        bulk_specific_gravity: Option<f64>,
        loose_unit_weight_kg_m3: Option<f64>,
        rodded_unit_weight_kg_m3: Option<f64>,
    ) -> PyResult<Self> {
        let g = LibGradation::new(vec_f64(sieves_mm, "sieves_mm")?, vec_f64(percent_passing, "percent_passing")?)
            .map_err(value_error)?;
        Ok(Gradation {
            file: GradationFile {
                name,
                gradation: g,
                bulk_specific_gravity,
                loose_unit_weight_kg_m3,
                rodded_unit_weight_kg_m3,
            },
        })
    }

    /// Reads a gradation file as `aggpack gradation FILE` does: TOML (`sieves`, `percent_passing`, sieves in mm
    /// or by name), CSV (`sieve_mm,percent_passing`) or a workbook (`.xlsx`, `.xls`, `.ods`; `sheet` names the
    /// worksheet, default the first).
    #[staticmethod]
    #[pyo3(signature = (path, sheet=None))]
    fn from_file(path: std::path::PathBuf, sheet: Option<&str>) -> PyResult<Self> {
        Ok(Gradation { file: read_any(&path, sheet).map_err(value_error)? })
    }

    /// A gradation from a dict in the layout of the TOML file (`sieves`, `percent_passing`, optional `name`,
    /// `sieve_unit`, `bulk_specific_gravity`, ...), or with the CSV's column names (`sieve_mm`,
    /// `percent_passing`), as `pandas.DataFrame.to_dict("list")` gives them.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyAny>) -> PyResult<Self> {
        let mut t = toml_table(d, "gradation dict")?;
        if let Some(v) = t.remove("sieve_mm") {
            if t.contains_key("sieves") {
                return Err(PyValueError::new_err("gradation dict: give either `sieves` or `sieve_mm`, not both"));
            }
            t.insert("sieves".into(), v);
        }
        Ok(Gradation { file: io::from_toml_table(&t, "gradation dict").map_err(value_error)? })
    }

    /// Name, if given.
    #[getter]
    fn name(&self) -> Option<String> {
        self.file.name.clone()
    }

    /// Sieve sizes (mm), coarse to fine.
    #[getter]
    fn sieves_mm<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, self.g().sieves_mm().to_vec())
    }

    /// Cumulative percent passing on each sieve.
    #[getter]
    fn percent_passing<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, self.g().percent_passing().to_vec())
    }

    /// Cumulative percent retained on each sieve.
    #[getter]
    fn percent_retained<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, self.g().percent_retained())
    }

    /// Percent retained on each sieve and not on the one above it.
    #[getter]
    fn retained_per_fraction<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, self.g().retained_per_fraction())
    }

    /// Bulk specific gravity, if given.
    #[getter]
    fn bulk_specific_gravity(&self) -> Option<f64> {
        self.file.bulk_specific_gravity
    }

    /// Loose unit weight (kg/m3), if given.
    #[getter]
    fn loose_unit_weight_kg_m3(&self) -> Option<f64> {
        self.file.loose_unit_weight_kg_m3
    }

    /// Dry-rodded unit weight (kg/m3), if given.
    #[getter]
    fn rodded_unit_weight_kg_m3(&self) -> Option<f64> {
        self.file.rodded_unit_weight_kg_m3
    }

    fn __len__(&self) -> usize {
        self.g().len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Gradation(name={:?}, sieves_mm={:?}, percent_passing={:?})",
            self.file.name,
            self.g().sieves_mm(),
            self.g().percent_passing()
        )
    }

    /// Percent passing at a size (mm; a number or an array), log-linear between sieves.
    fn passing_at<'py>(&self, py: Python<'py>, size_mm: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        if let Ok(x) = size_mm.extract::<f64>() {
            return Ok(self.g().passing_at(x).map_err(value_error)?.into_pyobject(py)?.into_any());
        }
        let v = vec_f64(size_mm, "size_mm")?;
        let out = v.iter().map(|&x| self.g().passing_at(x)).collect::<Result<Vec<_>, _>>().map_err(value_error)?;
        Ok(array1(py, out))
    }

    /// Nominal maximum aggregate size (mm): one sieve larger than the first retaining more than `threshold_pct`
    /// (10 Superpave, 15 Bailey).
    #[pyo3(signature = (threshold_pct=superpave::SUPERPAVE_NMAS_THRESHOLD_PCT))]
    fn nmas_mm(&self, threshold_pct: f64) -> PyResult<f64> {
        superpave::nmas_mm(self.g(), threshold_pct).map_err(value_error)
    }

    /// Maximum aggregate size (mm): one sieve larger than the NMAS.
    #[pyo3(signature = (threshold_pct=superpave::SUPERPAVE_NMAS_THRESHOLD_PCT))]
    fn max_size_mm(&self, threshold_pct: f64) -> PyResult<f64> {
        superpave::max_size_mm(self.g(), threshold_pct).map_err(value_error)
    }

    /// The AASHTO M 323 control points of the gradation's NMAS (or of `nmas_mm`) checked: a list of records
    /// (`point`, `percent_passing`, `pass`, `interpolated`). `control_points` names another table (TOML).
    #[pyo3(signature = (nmas_mm=None, control_points=None))]
    fn control_points<'py>(
        &self,
        py: Python<'py>,
        nmas_mm: Option<f64>,
        control_points: Option<&str>,
    ) -> PyResult<Bound<'py, PyList>> {
        let table = control_table(control_points)?;
        let nmas = match nmas_mm {
            Some(n) => n,
            None => superpave::nmas_mm(self.g(), superpave::SUPERPAVE_NMAS_THRESHOLD_PCT).map_err(value_error)?,
        };
        let pts = table.for_nmas(nmas).ok_or_else(|| {
            PyValueError::new_err(format!("nmas_mm = {nmas}: no control points for this NMAS in {}", table.source))
        })?;
        let checks = superpave::check_control_points(self.g(), pts);
        let items =
            checks.iter().map(|c| Record::from_serde(py, "ControlPointCheck", c)).collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, items)
    }

    /// Bailey control sieves (NMAS by `threshold_pct`, default 15 %) and the CA, FAc and FAf ratios.
    #[pyo3(signature = (threshold_pct=superpave::BAILEY_NMAS_THRESHOLD_PCT, quarter_inch_mm=6.25))]
    fn bailey<'py>(&self, py: Python<'py>, threshold_pct: f64, quarter_inch_mm: f64) -> PyResult<Bound<'py, Record>> {
        let nmas = superpave::nmas_mm(self.g(), threshold_pct).map_err(value_error)?;
        let cs = bailey::control_sieves(nmas, ControlSieveOptions { quarter_inch_mm, ..Default::default() })
            .map_err(value_error)?;
        let r = bailey::ratios(self.g(), &cs).map_err(value_error)?;
        merge(
            py,
            "Bailey",
            &[Record::from_serde(py, "ControlSieves", &cs)?, Record::from_serde(py, "BaileyRatios", &r)?],
        )
    }

    /// RRSB fit (`d_r_mm`, `n`, `rms_residual`, `n_points`, `iterations`) on the `basis` ("passing", Eq 2.16, or
    /// "retained", Eq 4.10), on every sieve, the sieves up to `max_sieve_mm`, or exactly `sieves_mm`.
    #[pyo3(signature = (basis="passing", max_sieve_mm=None, sieves_mm=None))]
    fn rrsb<'py>(
        &self,
        py: Python<'py>,
        basis: &str,
        max_sieve_mm: Option<f64>,
        sieves_mm: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, Record>> {
        let sieves = match (max_sieve_mm, sieves_mm) {
            (None, None) => SieveSelection::All,
            (Some(m), None) => SieveSelection::AtMostMm(m),
            (None, Some(s)) => SieveSelection::Only(vec_f64(s, "sieves_mm")?),
            (Some(_), Some(_)) => return Err(PyValueError::new_err("rrsb: give max_sieve_mm or sieves_mm, not both")),
        };
        let fit = rrsb::fit(self.g(), &RrsbOptions { basis: parse_basis(basis)?, sieves }).map_err(value_error)?;
        Record::from_serde(py, "RrsbFit", &fit)
    }

    /// RDPI (Eqs 4.11-4.13, corrected sign unless `as_printed`) on the Bailey control sieves (NMAS by
    /// `threshold_pct`), the MDL anchored at `mdl_nmas_mm` (default the Bailey NMAS).
    #[pyo3(signature = (mdl_nmas_mm=None, threshold_pct=superpave::BAILEY_NMAS_THRESHOLD_PCT, as_printed=false))]
    fn rdpi<'py>(
        &self,
        py: Python<'py>,
        mdl_nmas_mm: Option<f64>,
        threshold_pct: f64,
        as_printed: bool,
    ) -> PyResult<Bound<'py, Record>> {
        let nmas = superpave::nmas_mm(self.g(), threshold_pct).map_err(value_error)?;
        let cs = bailey::control_sieves(nmas, ControlSieveOptions::default()).map_err(value_error)?;
        let sign = if as_printed { DiffSign::AsPrinted } else { DiffSign::Corrected };
        let r = gradation::rdpi::rdpi(self.g(), &cs, mdl_nmas_mm.unwrap_or(nmas), sign).map_err(value_error)?;
        Record::from_serde(py, "Rdpi", &r)
    }

    /// The full report, the same as `aggpack gradation FILE --json` with the same options (the CLI's flags
    /// with `_pct`/`_mm` names): sieve table with MDL and control points, NMAS, Bailey, RRSB, RDPI, notes.
    #[pyo3(signature = (*, nmas_threshold_pct=10.0, bailey_threshold_pct=15.0, mdl_anchor="max_size",
        rdpi_mdl_nmas_mm=None, rrsb_basis="passing", rrsb_max_sieve_mm=None, control_points=None,
        quarter_inch_mm=6.25))]
    #[allow(clippy::too_many_arguments)]
    fn report<'py>(
        &self,
        py: Python<'py>,
        nmas_threshold_pct: f64,
        bailey_threshold_pct: f64,
        mdl_anchor: &str,
        rdpi_mdl_nmas_mm: Option<f64>,
        rrsb_basis: &str,
        rrsb_max_sieve_mm: Option<f64>,
        control_points: Option<&str>,
        quarter_inch_mm: f64,
    ) -> PyResult<Bound<'py, Record>> {
        let o = ReportOptions {
            nmas_threshold_pct,
            bailey_nmas_threshold_pct: bailey_threshold_pct,
            mdl_anchor: parse_anchor(mdl_anchor)?,
            rdpi_mdl_nmas_mm,
            rrsb: RrsbOptions {
                basis: parse_basis(rrsb_basis)?,
                sieves: match rrsb_max_sieve_mm {
                    None => SieveSelection::All,
                    Some(m) => SieveSelection::AtMostMm(m),
                },
            },
            control_points: control_table(control_points)?,
            control_sieves: ControlSieveOptions { quarter_inch_mm, ..Default::default() },
        };
        let r = GradationReport::build(self.g(), self.file.name.clone(), &o).map_err(value_error)?;
        Record::from_serde(py, "GradationReport", &r)
    }

    /// The gradation and its stockpile properties as a dict (`name`, `gradation` with `sieves_mm` and
    /// `percent_passing`, `bulk_specific_gravity`, unit weights).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.file).map_err(internal)
    }
}

/// Percent passing of the 0.45-power maximum density line at `size_mm` (a number or an array) for a line
/// reaching 100 % at `anchor_mm`.
#[pyfunction]
fn mdl_percent_passing<'py>(
    py: Python<'py>,
    size_mm: &Bound<'py, PyAny>,
    anchor_mm: f64,
) -> PyResult<Bound<'py, PyAny>> {
    if let Ok(x) = size_mm.extract::<f64>() {
        return Ok(superpave::mdl_percent_passing(x, anchor_mm).map_err(value_error)?.into_pyobject(py)?.into_any());
    }
    let v = vec_f64(size_mm, "size_mm")?;
    let out = v
        .iter()
        .map(|&x| superpave::mdl_percent_passing(x, anchor_mm))
        .collect::<Result<Vec<_>, _>>()
        .map_err(value_error)?;
    Ok(array1(py, out))
}

/// Blends stockpiles by mass: `components` is a list of `(Gradation, mass_pct)` (the percentages sum to 100);
/// the stockpiles must share their sieves, or the coarser ones pass 100 % above the finer ones' range.
#[pyfunction]
fn blend(components: &Bound<'_, PyList>) -> PyResult<Gradation> {
    let mut parts: Vec<(String, Gradation, f64)> = Vec::new();
    for (i, c) in components.iter().enumerate() {
        let (g, pct): (Bound<'_, Gradation>, f64) = c
            .extract()
            .map_err(|_| PyValueError::new_err(format!("components[{i}]: expected a (Gradation, mass_pct) pair")))?;
        let g = g.get().clone();
        let name = g.file.name.clone().unwrap_or_else(|| format!("stockpile {}", i + 1));
        parts.push((name, g, pct));
    }
    let refs: Vec<(&str, &LibGradation, f64)> = parts.iter().map(|(n, g, p)| (n.as_str(), g.g(), *p)).collect();
    Ok(Gradation { file: GradationFile::bare(gradation::blend_named(&refs).map_err(value_error)?) })
}

/// Blends the stockpiles of a blend file (`[[stockpile]]` with `mass_pct` and `file` or an inline gradation),
/// as `aggpack blend FILE` does.
#[pyfunction]
fn blend_file(path: std::path::PathBuf) -> PyResult<Gradation> {
    let ps = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| PyValueError::new_err(format!("reading {ps}: {e}")))?;
    let comps = io::blend_from_toml_str(&text, &ps, &mut loader(&path)).map_err(value_error)?;
    let names: Vec<String> = comps
        .iter()
        .enumerate()
        .map(|(i, c)| c.stockpile.name.clone().unwrap_or_else(|| format!("stockpile {}", i + 1)))
        .collect();
    let refs: Vec<(&str, &LibGradation, f64)> =
        comps.iter().zip(&names).map(|(c, n)| (n.as_str(), &c.stockpile.gradation, c.mass_pct)).collect();
    Ok(Gradation { file: GradationFile::bare(gradation::blend_named(&refs).map_err(value_error)?) })
}

/// The Bailey volumetric blend design (TRB E-C044) of a design file or of a dict in its layout
/// (`cuw_pct_of_luw`, `[[coarse]]`, `[[fine]]`, optional `[filler]`, `pcs_mm`, `correction`); `cuw_pct_of_luw`
/// here overrides the file's. Returns a record: `coarse_pct`, `fine_pct`, `filler_pct`, `stockpile_mass_pct`,
/// packing densities, `voids_in_coarse`, and `gradation` (a `Gradation`).
#[pyfunction]
#[pyo3(signature = (design, cuw_pct_of_luw=None))]
fn bailey_design<'py>(
    py: Python<'py>,
    design: &Bound<'py, PyAny>,
    cuw_pct_of_luw: Option<f64>,
) -> PyResult<Bound<'py, Record>> {
    let (text, path) = if design.cast::<PyDict>().is_ok() {
        let t = toml_table(design, "Bailey design dict")?;
        (toml::to_string(&t).map_err(internal)?, std::path::PathBuf::from("Bailey design dict"))
    } else {
        let path: std::path::PathBuf = design.extract()?;
        let text = std::fs::read_to_string(&path)
            .map_err(|e| PyValueError::new_err(format!("reading {}: {e}", path.display())))?;
        (text, path)
    };
    let ps = path.display().to_string();
    let mut d = io::bailey_from_toml_str(&text, &ps, &mut loader(&path)).map_err(value_error)?;
    if let Some(c) = cuw_pct_of_luw {
        d.cuw_pct_of_luw = c;
    }
    let b = d.design().map_err(|e| PyValueError::new_err(format!("Bailey design of {ps}: {e}")))?;
    let rec = Record::from_serde(py, "BaileyBlend", &b)?;
    let g = Bound::new(py, Gradation { file: GradationFile::bare(b.gradation.clone()) })?;
    rec.get().dict(py).set_item("gradation", g)?;
    Ok(rec)
}

/// Adds the gradation classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Gradation>()?;
    m.add_function(wrap_pyfunction!(mdl_percent_passing, m)?)?;
    m.add_function(wrap_pyfunction!(blend, m)?)?;
    m.add_function(wrap_pyfunction!(blend_file, m)?)?;
    m.add_function(wrap_pyfunction!(bailey_design, m)?)?;
    Ok(())
}
