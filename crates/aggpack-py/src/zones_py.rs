//! `aggpack.zones`: the binary aggregate-structure model (`structure_zones`): CDT, DFT(k), the zone of a fine
//! fraction, the inverse design (the k of a fine fraction, the fine fraction of a k), the void-ratio fit.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use structure_zones::calibrate::{fit_void_ratios as fit, Observation, Threshold};
use structure_zones::{BinaryBlend as LibBlend, SrfPolicy, Zone};

use crate::convert::{array1, value_error, vec_f64, vec_f64_len};
use crate::record::Record;

fn parse_zone(z: &str) -> PyResult<Zone> {
    match z {
        "CP" => Ok(Zone::CoarsePack),
        "CDP" => Ok(Zone::CoarseDensePack),
        "FDP" => Ok(Zone::FineDensePack),
        "FP" => Ok(Zone::FinePack),
        other => Err(PyValueError::new_err(format!("zone = {other:?}: use \"CP\", \"CDP\", \"FDP\" or \"FP\""))),
    }
}

/// A coarse/fine binary blend (chapter 3): void ratios `coarse_void_ratio` (e_c) and `fine_void_ratio` (e_f)
/// of each material alone, size ratio `size_ratio` = D_f / D_c in (0, 1), bulk specific gravities
/// `gsb_coarse`, `gsb_fine` (equal when not given: then MFF = VFF); `refuse_negative_srf` refuses a size ratio
/// whose SRF line is below 0 instead of clamping SRF to 0.
#[pyclass(module = "aggpack", name = "BinaryBlend", frozen)]
pub struct BinaryBlend {
    b: LibBlend,
}

#[pymethods]
impl BinaryBlend {
    #[new]
    #[pyo3(signature = (coarse_void_ratio, fine_void_ratio, size_ratio, *, gsb_coarse=None, gsb_fine=None,
        refuse_negative_srf=false))]
    fn new(
        coarse_void_ratio: f64,
        fine_void_ratio: f64,
        size_ratio: f64,
        gsb_coarse: Option<f64>,
        gsb_fine: Option<f64>,
        refuse_negative_srf: bool,
    ) -> PyResult<Self> {
        let mut b = LibBlend::new(coarse_void_ratio, fine_void_ratio, size_ratio).map_err(value_error)?;
        match (gsb_coarse, gsb_fine) {
            (Some(c), Some(f)) => b = b.with_specific_gravities(c, f).map_err(value_error)?,
            (None, None) => {}
            _ => return Err(PyValueError::new_err("give both gsb_coarse and gsb_fine, or neither")),
        }
        if refuse_negative_srf {
            b = b.with_srf_policy(SrfPolicy::Refuse);
        }
        Ok(BinaryBlend { b })
    }

    /// The blend's parameters as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.b).map_err(crate::convert::internal)
    }

    fn __repr__(&self) -> String {
        format!(
            "BinaryBlend(coarse_void_ratio={}, fine_void_ratio={}, size_ratio={}, gsb_coarse={}, gsb_fine={})",
            self.b.coarse_void_ratio, self.b.fine_void_ratio, self.b.size_ratio, self.b.gsb_coarse, self.b.gsb_fine
        )
    }

    /// Coarse coordination number CN_c (Eq 3.6).
    #[getter]
    fn coarse_cn(&self) -> f64 {
        self.b.coarse_cn()
    }

    /// The thresholds: `coarse_cn`, `srf`, `srf_clamped`, VFF and MFF (%) at CDT, DFT(1) and DFT(2).
    fn thresholds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, Record>> {
        Record::from_serde(py, "Thresholds", &self.b.thresholds().map_err(value_error)?)
    }

    /// MFF (%) at DFT(k) (Eq 3.11b) for any k >= 0; `k` a number or an array.
    fn mff_dft_pct<'py>(&self, py: Python<'py>, k: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.map(py, k, "k", |b, x| b.mff_dft_pct(x))
    }

    /// VFF (%) at DFT(k) (Eq 3.10); `k` a number or an array.
    fn vff_dft_pct<'py>(&self, py: Python<'py>, k: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.map(py, k, "k", |b, x| b.vff_dft_pct(x))
    }

    /// The inverse design: the k of Eq 3.11b that the fine fraction `mff_pct` (%, a number or an array)
    /// corresponds to.
    fn k_at<'py>(&self, py: Python<'py>, mff_pct: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.map(py, mff_pct, "mff_pct", |b, x| b.k_at(x))
    }

    /// The limit packing density of the blend at the fine fraction `mff_pct` (%, a number or an array).
    fn limit_packing_density<'py>(&self, py: Python<'py>, mff_pct: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.map(py, mff_pct, "mff_pct", |b, x| b.limit_packing_density(x))
    }

    /// The zone ("CP", "CDP", "FDP" or "FP") of the fine fraction `mff_pct` (%): a string, or a list of them
    /// for an array.
    fn zone<'py>(&self, py: Python<'py>, mff_pct: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        if let Ok(x) = mff_pct.extract::<f64>() {
            return Ok(self.b.zone(x).map_err(value_error)?.abbreviation().into_pyobject(py)?.into_any());
        }
        let v = vec_f64(mff_pct, "mff_pct")?;
        let z = v.iter().map(|&x| self.b.zone(x).map(|z| z.abbreviation())).collect::<Result<Vec<_>, _>>();
        Ok(z.map_err(value_error)?.into_pyobject(py)?.into_any())
    }

    /// The fine-fraction range (%) `(low, high)` of a zone ("CP", "CDP", "FDP", "FP").
    fn mff_range_pct(&self, zone: &str) -> PyResult<(f64, f64)> {
        self.b.mff_range_pct(parse_zone(zone)?).map_err(value_error)
    }
}

impl BinaryBlend {
    /// `f` on a number, or on each element of an array.
    fn map<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        name: &str,
        f: impl Fn(&LibBlend, f64) -> Result<f64, structure_zones::ZonesError>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if let Ok(v) = x.extract::<f64>() {
            return Ok(f(&self.b, v).map_err(value_error)?.into_pyobject(py)?.into_any());
        }
        let v = vec_f64(x, name)?;
        let out = v.iter().map(|&x| f(&self.b, x)).collect::<Result<Vec<_>, _>>().map_err(value_error)?;
        Ok(array1(py, out))
    }
}

/// Fits the void ratios (e_c, e_f) to observed thresholds (`structure_zones::calibrate`): `size_ratio` and
/// `mff_pct` arrays of the observations, `threshold` a list of "cdt" or a number k (DFT(k)) per observation,
/// the gravities, and the start `(e_c, e_f)`. Returns `coarse_void_ratio`, `fine_void_ratio`, `rms_pct`,
/// `max_abs_pct`, `iterations`.
#[pyfunction(name = "fit_void_ratios")]
#[pyo3(signature = (size_ratio, threshold, mff_pct, *, gsb_coarse, gsb_fine, start=(0.7, 0.4)))]
fn fit_void_ratios<'py>(
    py: Python<'py>,
    size_ratio: &Bound<'py, PyAny>,
    threshold: Vec<Bound<'py, PyAny>>,
    mff_pct: &Bound<'py, PyAny>,
    gsb_coarse: f64,
    gsb_fine: f64,
    start: (f64, f64),
) -> PyResult<Bound<'py, Record>> {
    let sr = vec_f64(size_ratio, "size_ratio")?;
    let n = sr.len();
    let mff = vec_f64_len(mff_pct, "mff_pct", n)?;
    if threshold.len() != n {
        return Err(PyValueError::new_err(format!("threshold: expected {n} values, got {}", threshold.len())));
    }
    let obs = threshold
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let threshold = match (t.extract::<String>(), t.extract::<f64>()) {
                (Ok(s), _) if s == "cdt" => Threshold::Cdt,
                (_, Ok(k)) => Threshold::Dft(k),
                _ => {
                    return Err(PyValueError::new_err(format!(
                        "threshold[{i}] = {}: use \"cdt\" or a number k for DFT(k)",
                        t.repr()?
                    )))
                }
            };
            Ok(Observation { size_ratio: sr[i], threshold, mff_pct: mff[i] })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let r = fit(&obs, gsb_coarse, gsb_fine, start).map_err(value_error)?;
    Record::from_serde(py, "VoidRatioFit", &r)
}

/// Adds the structure-zone class and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<BinaryBlend>()?;
    m.add_function(wrap_pyfunction!(fit_void_ratios, m)?)?;
    Ok(())
}
