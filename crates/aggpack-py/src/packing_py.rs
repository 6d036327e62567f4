//! `aggpack.packing`: the packing models of chapter 2 (`packing_analytic`): the linear-mixture model on size
//! classes, de Larrard's CPM, sieve classes of a gradation, and the continuous RRSB model with its predictive
//! and calibrated CPS, size ranges, disruption factor and coordination number.

use packing_analytic::cpm::{calibrate_compaction_index, compressible_packing_model};
use packing_analytic::skeleton::{
    coordination_number, disruption_factor, size_ranges, CoordinationOptions, DisruptionOptions, MonoPorosity,
    NeighbourSet, VoidReading,
};
use packing_analytic::{
    linear_mixture_model, sieve_classes as lib_sieve_classes, ContinuousModel as LibModel, ContinuousOptions, Grading,
    InitialPacking, LinearMixtureOptions, Mixture, Rrsb, SizeClass, V0Reading,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{array1, value_error, vec_f64, vec_f64_len};
use crate::record::Record;

/// Size classes from three arrays of one length (coarse to fine); `normalise` rescales the fractions to sum 1.
fn mixture(
    d: &Bound<'_, PyAny>,
    x: &Bound<'_, PyAny>,
    rho: &Bound<'_, PyAny>,
    rho_name: &str,
    normalise: bool,
) -> PyResult<Mixture> {
    let d = vec_f64(d, "diameter_mm")?;
    let x = vec_f64_len(x, "volume_fraction", d.len())?;
    let rho = vec_f64_len(rho, rho_name, d.len())?;
    let classes: Vec<SizeClass> = (0..d.len())
        .map(|i| SizeClass { diameter_mm: d[i], volume_fraction: x[i], initial_packing_density: rho[i] })
        .collect();
    if normalise { Mixture::normalised(&classes) } else { Mixture::new(&classes) }.map_err(value_error)
}

fn parse_v0(v0: &str) -> PyResult<V0Reading> {
    match v0 {
        "normalised" => Ok(V0Reading::Normalised),
        "literal" => Ok(V0Reading::LiteralEq215),
        other => Err(PyValueError::new_err(format!("v0 = {other:?}: use \"normalised\" or \"literal\""))),
    }
}

/// The linear-mixture model (Eqs 2.2-2.10) on size classes: `diameter_mm`, `volume_fraction` (summing to 1,
/// or `normalise=True`), `initial_packing_density` (one per class, coarse to fine), with the mixing-zone
/// `limit_ratio` (0.154 of Eq 2.7) and the `v0` reading ("normalised", Yu-Standish, or "literal", Eq 2.15
/// as printed). Returns `specific_volume`, `porosity`, `vma_pct`, `controlling_index`, `zones` (each zone's
/// controlling size, limits, mixture and specific volumes) and `extrapolated`.
#[pyfunction]
#[pyo3(signature = (diameter_mm, volume_fraction, initial_packing_density, *, normalise=false,
    limit_ratio=None, v0="normalised"))]
fn linear_mixture<'py>(
    py: Python<'py>,
    diameter_mm: &Bound<'py, PyAny>,
    volume_fraction: &Bound<'py, PyAny>,
    initial_packing_density: &Bound<'py, PyAny>,
    normalise: bool,
    limit_ratio: Option<f64>,
    v0: &str,
) -> PyResult<Bound<'py, Record>> {
    let mix = mixture(diameter_mm, volume_fraction, initial_packing_density, "initial_packing_density", normalise)?;
    let d = LinearMixtureOptions::default();
    let opts = LinearMixtureOptions { limit_ratio: limit_ratio.unwrap_or(d.limit_ratio), v0: parse_v0(v0)?, ..d };
    let r = linear_mixture_model(&mix, &opts).map_err(value_error)?;
    let rec = Record::from_serde(py, "LinearMixtureReport", &r)?;
    rec.get().dict(py).set_item("vma_pct", r.vma_pct())?;
    Ok(rec)
}

/// De Larrard's compressible packing model on size classes: `diameter_mm`, `volume_fraction`,
/// `residual_packing_density` (beta per class) and the compaction index K; with `target_porosity` instead of
/// `compaction_index`, K is calibrated to it first. Returns `virtual_packing_density`, `dominant_index`,
/// `per_class`, `compaction_index`, `packing_density`, `porosity`.
#[pyfunction]
#[pyo3(signature = (diameter_mm, volume_fraction, residual_packing_density, *, compaction_index=None,
    target_porosity=None, normalise=false))]
fn cpm<'py>(
    py: Python<'py>,
    diameter_mm: &Bound<'py, PyAny>,
    volume_fraction: &Bound<'py, PyAny>,
    residual_packing_density: &Bound<'py, PyAny>,
    compaction_index: Option<f64>,
    target_porosity: Option<f64>,
    normalise: bool,
) -> PyResult<Bound<'py, Record>> {
    let mix = mixture(diameter_mm, volume_fraction, residual_packing_density, "residual_packing_density", normalise)?;
    let k = match (compaction_index, target_porosity) {
        (Some(k), None) => k,
        (None, Some(p)) => calibrate_compaction_index(&mix, p).map_err(value_error)?,
        _ => return Err(PyValueError::new_err("give exactly one of compaction_index or target_porosity")),
    };
    Record::from_serde(py, "CpmReport", &compressible_packing_model(&mix, k).map_err(value_error)?)
}

/// The size classes of a gradation (`sieves_mm` strictly decreasing, cumulative `percent_passing`): the
/// geometric-mean diameter and fraction between two sieves, the material passing the finest sieve as a pan
/// class of `pan_diameter_mm` (dropped when None), each class with the coarse or fine packing density by the
/// `split_mm` sieve. Returns `diameter_mm`, `volume_fraction`, `initial_packing_density` arrays.
#[pyfunction]
#[pyo3(signature = (sieves_mm, percent_passing, *, coarse_packing_density, fine_packing_density, split_mm=2.36,
    pan_diameter_mm=None))]
fn sieve_classes<'py>(
    py: Python<'py>,
    sieves_mm: &Bound<'py, PyAny>,
    percent_passing: &Bound<'py, PyAny>,
    coarse_packing_density: f64,
    fine_packing_density: f64,
    split_mm: f64,
    pan_diameter_mm: Option<f64>,
) -> PyResult<Bound<'py, Record>> {
    let packing = InitialPacking::CoarseFine { split_mm, coarse: coarse_packing_density, fine: fine_packing_density };
    let s = vec_f64(sieves_mm, "sieves_mm")?;
    let p = vec_f64(percent_passing, "percent_passing")?;
    let c = lib_sieve_classes(&s, &p, pan_diameter_mm, |d| packing.at(d)).map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("diameter_mm", array1(py, c.iter().map(|c| c.diameter_mm).collect()))?;
    d.set_item("volume_fraction", array1(py, c.iter().map(|c| c.volume_fraction).collect()))?;
    d.set_item("initial_packing_density", array1(py, c.iter().map(|c| c.initial_packing_density).collect()))?;
    Bound::new(py, Record::new("SizeClasses", d))
}

/// The continuous linear-mixture model (Eqs 2.14-2.16) on an RRSB distribution (`size_mm`, the 63.2 %
/// passing size, and spread `n`) with the coarse and fine packing densities split at `split_mm`, and the
/// options of a packing file's `[options]` (`limit_ratio`, `v0`, `d_min_mm`, `d_max_mm`, `points_per_panel`).
#[pyclass(module = "aggpack", name = "ContinuousModel", frozen)]
pub struct ContinuousModel {
    m: LibModel,
}

#[pymethods]
impl ContinuousModel {
    #[new]
    #[pyo3(signature = (size_mm, n, *, coarse_packing_density, fine_packing_density, split_mm=2.36,
        limit_ratio=None, v0="normalised", d_min_mm=None, d_max_mm=None, points_per_panel=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        size_mm: f64,
        n: f64,
        coarse_packing_density: f64,
        fine_packing_density: f64,
        split_mm: f64,
        limit_ratio: Option<f64>,
        v0: &str,
        d_min_mm: Option<f64>,
        d_max_mm: Option<f64>,
        points_per_panel: Option<usize>,
    ) -> PyResult<Self> {
        let d = ContinuousOptions::default();
        let opts = ContinuousOptions {
            limit_ratio: limit_ratio.unwrap_or(d.limit_ratio),
            v0: parse_v0(v0)?,
            d_min_mm: d_min_mm.unwrap_or(d.d_min_mm),
            d_max_mm: d_max_mm.unwrap_or(d.d_max_mm),
            points_per_panel: points_per_panel.unwrap_or(d.points_per_panel),
            ..d
        };
        let packing =
            InitialPacking::CoarseFine { split_mm, coarse: coarse_packing_density, fine: fine_packing_density };
        let dist = Rrsb::new(size_mm, n).map_err(value_error)?;
        Ok(ContinuousModel { m: LibModel::new(dist, packing, opts).map_err(value_error)? })
    }

    /// The model at the predictive CPS (the size maximising V^T): `size_mm`, `porosity` (the model's VMA as a
    /// fraction), the specific volumes and their parts.
    fn predictive<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, Record>> {
        Record::from_serde(py, "ControlPoint", &self.m.predictive().map_err(value_error)?)
    }

    /// The model at the controlling size `cps_mm`.
    fn evaluate<'py>(&self, py: Python<'py>, cps_mm: f64) -> PyResult<Bound<'py, Record>> {
        Record::from_serde(py, "ControlPoint", &self.m.evaluate(cps_mm).map_err(value_error)?)
    }

    /// The calibrated CPS (section 2.2.3): the size whose porosity equals `lab_vma_pct` / 100, on the side the
    /// Bailey grading rule picks for the chosen unit weight `cuw_pct_of_luw` (% of the coarse LUW).
    #[pyo3(signature = (lab_vma_pct, cuw_pct_of_luw=100.0))]
    fn calibrated<'py>(&self, py: Python<'py>, lab_vma_pct: f64, cuw_pct_of_luw: f64) -> PyResult<Bound<'py, Record>> {
        if !(lab_vma_pct.is_finite() && lab_vma_pct > 0.0 && lab_vma_pct < 100.0) {
            return Err(PyValueError::new_err(format!(
                "lab_vma_pct must be a percentage in (0, 100), got {lab_vma_pct}"
            )));
        }
        let c = self
            .m
            .calibrated(lab_vma_pct / 100.0, Grading::from_cuw_pct_of_luw(cuw_pct_of_luw))
            .map_err(value_error)?;
        Record::from_serde(py, "CalibratedCps", &c)
    }

    /// The size ranges (SUMR, MPSR, LUMR limits) around the controlling size `cps_mm` (Eq 2.13).
    fn size_ranges<'py>(&self, py: Python<'py>, cps_mm: f64) -> PyResult<Bound<'py, Record>> {
        let o = self.m.options();
        let r = size_ranges(cps_mm, o.limit_ratio, o.d_min_mm, o.d_max_mm).map_err(value_error)?;
        Record::from_serde(py, "SizeRanges", &r)
    }

    /// The disruption factor at `cps_mm` (Eqs 2.17-2.18): `void_reading` "porosity", "void_volume" or
    /// "printed" (Eq 2.18b, refused), the disruptive part `[disruptive_ratio N, N)` of the SUMR.
    #[pyo3(signature = (cps_mm, void_reading="porosity", disruptive_ratio=None))]
    fn disruption<'py>(
        &self,
        py: Python<'py>,
        cps_mm: f64,
        void_reading: &str,
        disruptive_ratio: Option<f64>,
    ) -> PyResult<Bound<'py, Record>> {
        let void_reading = match void_reading {
            "porosity" => VoidReading::MpsrPorosity,
            "void_volume" => VoidReading::MpsrVoidVolume,
            "printed" => VoidReading::PrintedEq218b,
            other => {
                return Err(PyValueError::new_err(format!(
                    "void_reading = {other:?}: use \"porosity\", \"void_volume\" or \"printed\""
                )))
            }
        };
        let d = DisruptionOptions::default();
        let o = DisruptionOptions { void_reading, disruptive_ratio: disruptive_ratio.unwrap_or(d.disruptive_ratio) };
        Record::from_serde(py, "Disruption", &disruption_factor(&self.m, cps_mm, o).map_err(value_error)?)
    }

    /// The Suzuki-Oshima coordination number of the controlling size `cps_mm` (Eqs 2.19-2.24): `neighbours`
    /// "mpsr", "mpsr_at_least_central" or "all"; `mono_porosity` "central", "coarse", "fine" or a number.
    #[pyo3(signature = (cps_mm, neighbours="mpsr", mono_porosity=None))]
    fn coordination_number(
        &self,
        cps_mm: f64,
        neighbours: &str,
        mono_porosity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        let neighbours = match neighbours {
            "mpsr" => NeighbourSet::Mpsr,
            "mpsr_at_least_central" => NeighbourSet::MpsrAtLeastCentral,
            "all" => NeighbourSet::All,
            other => {
                return Err(PyValueError::new_err(format!(
                    "neighbours = {other:?}: use \"mpsr\", \"mpsr_at_least_central\" or \"all\""
                )))
            }
        };
        let mono_porosity = match mono_porosity {
            None => MonoPorosity::CentralSize,
            Some(v) => match (v.extract::<String>(), v.extract::<f64>()) {
                (Ok(s), _) if s == "central" => MonoPorosity::CentralSize,
                (Ok(s), _) if s == "coarse" => MonoPorosity::Coarse,
                (Ok(s), _) if s == "fine" => MonoPorosity::Fine,
                (_, Ok(p)) => MonoPorosity::Given(p),
                _ => {
                    return Err(PyValueError::new_err(format!(
                        "mono_porosity = {}: use \"central\", \"coarse\", \"fine\" or a porosity",
                        v.repr()?
                    )))
                }
            },
        };
        coordination_number(&self.m, cps_mm, CoordinationOptions { neighbours, mono_porosity }).map_err(value_error)
    }
}

/// Adds the packing functions and the continuous model to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ContinuousModel>()?;
    m.add_function(wrap_pyfunction!(linear_mixture, m)?)?;
    m.add_function(wrap_pyfunction!(cpm, m)?)?;
    m.add_function(wrap_pyfunction!(sieve_classes, m)?)?;
    Ok(())
}
