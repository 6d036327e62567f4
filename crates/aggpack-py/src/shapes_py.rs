//! `aggpack.shapes`: virtual aggregate particles from a spectrum (D2, D3, D8) with a seed, as vertex and face
//! arrays with their five descriptors; the inverse fit of the spectrum to target descriptors; ODEC clumps.

use numpy::ndarray::Array2;
use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use shape_gen::classes::{form_designation, roundness_class, sphericity_class, RoundnessScheme};
use shape_gen::clump::SeedOrder;
use shape_gen::inverse::{fit as fit_spectrum, summarize, DescriptorTargets, FitParams, DESCRIPTOR_NAMES};
use shape_gen::mesh::TriMesh;
use shape_gen::{odec as odec_clump, DecayReading, Generator, OdecParams, Spectrum};

use crate::convert::{array1, array_n3, indices_2d, internal, rows3, value_error};
use crate::record::Record;

/// The spectrum of the keyword arguments (the CLI's `--decay-a`, `--decay-b`, `--half-slope`, `--max-degree`).
fn spectrum(d2: f64, d3: f64, d8: f64, decay_a: f64, decay_b: f64, half_slope: bool, max_degree: usize) -> Spectrum {
    Spectrum {
        d2,
        d3,
        d8,
        decay_a,
        decay_b,
        reading: if half_slope { DecayReading::HalfSlope } else { DecayReading::AmplitudeSlope },
        max_degree,
    }
}

/// Faces as an `F x 3` int64 array.
fn faces_array<'py>(py: Python<'py>, faces: &[[u32; 3]]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<i64> = faces.iter().flatten().map(|&v| i64::from(v)).collect();
    Ok(Array2::from_shape_vec((faces.len(), 3), flat).map_err(internal)?.into_pyarray(py).into_any())
}

/// Generates `n` particles of the spectrum (D2, D3, D8) with `seed` (Mollon & Zhao 2014 random field, the fast
/// spherical-harmonic path, a geodesic mesh of `level`: 4 is the dissertation's 2562 vertices), as
/// `aggpack shapes generate --json` does. Returns `spectrum`, `seed`, `mesh_vertices`, `particles` (each with
/// `vertices` (V x 3), `faces` (F x 3, int64), the descriptors `flatness`, `elongation`, `roundness`,
/// `sphericity`, `regularity`, the other measures, `index`, `form_class`, `sphericity_class`,
/// `roundness_class_powers`), `mean` and `sd` of the five descriptors, and `regularity_at_clamp_below_hull`.
#[pyfunction(name = "shapes_generate")]
#[pyo3(signature = (d2=0.0, d3=0.0, d8=0.0, *, n=10, seed=1, decay_a=-2.0, decay_b=-2.0, half_slope=false,
    max_degree=24, level=4))]
#[allow(clippy::too_many_arguments)]
fn generate<'py>(
    py: Python<'py>,
    d2: f64,
    d3: f64,
    d8: f64,
    n: usize,
    seed: u64,
    decay_a: f64,
    decay_b: f64,
    half_slope: bool,
    max_degree: usize,
    level: u32,
) -> PyResult<Bound<'py, Record>> {
    if n == 0 {
        return Err(PyValueError::new_err("n = 0: must be at least 1"));
    }
    let s = spectrum(d2, d3, d8, decay_a, decay_b, half_slope, max_degree);
    let pop = py
        .detach(|| Generator::spherical_harmonic(&s, level).and_then(|g| g.population_with_descriptors(seed, n)))
        .map_err(value_error)?;
    let particles = PyList::empty(py);
    for (i, (p, d)) in pop.iter().enumerate() {
        let rec = Record::from_serde(py, "Particle", d)?;
        let dict = rec.get().dict(py);
        dict.set_item("index", i)?;
        dict.set_item("vertices", array_n3(py, &p.mesh.vertices)?)?;
        dict.set_item("faces", faces_array(py, &p.mesh.faces)?)?;
        dict.set_item("form_class", form_designation(d.elongation, d.flatness).ok())?;
        dict.set_item("sphericity_class", sphericity_class(d.sphericity).ok().map(|c| format!("S{c}")))?;
        dict.set_item(
            "roundness_class_powers",
            roundness_class(d.roundness, RoundnessScheme::Powers1953).ok().map(|c| format!("R{c}")),
        )?;
        particles.append(rec)?;
    }
    let descs: Vec<_> = pop.iter().map(|(_, d)| *d).collect();
    let stats = summarize(&descs);
    let (mean, sd) = (PyDict::new(py), PyDict::new(py));
    for ((name, m), spread) in DESCRIPTOR_NAMES.iter().zip(stats.mean).zip(stats.sd) {
        mean.set_item(*name, m)?;
        sd.set_item(*name, spread)?;
    }
    let d = PyDict::new(py);
    d.set_item("spectrum", pythonize::pythonize(py, &s).map_err(internal)?)?;
    d.set_item("seed", seed)?;
    d.set_item("mesh_vertices", pop.first().map_or(0, |(p, _)| p.mesh.vertices.len()))?;
    d.set_item("particles", particles)?;
    d.set_item("mean", mean)?;
    d.set_item("sd", sd)?;
    d.set_item("regularity_at_clamp_below_hull", descs.iter().filter(|d| d.area < d.hull_area).count())?;
    Bound::new(py, Record::new("ShapePopulation", d))
}

/// Finds (D2, D3, D8) whose particles have the given mean descriptors (any of `flatness`, `elongation`,
/// `roundness`, `sphericity`, `regularity`), as `aggpack shapes fit --json` does: `particles` per objective
/// evaluation, a validation population of `validation` with seed + 1. Returns `spectrum`, `targets`,
/// `achieved` (`mean`, `sd`, `n`), `residual`, `rms_residual`, `evaluations`.
#[pyfunction(name = "shapes_fit")]
#[pyo3(signature = (*, flatness=None, elongation=None, roundness=None, sphericity=None, regularity=None,
    particles=24, validation=200, seed=1, mesh_level=4, max_evaluations=80, decay_a=-2.0, decay_b=-2.0,
    half_slope=false, max_degree=24))]
#[allow(clippy::too_many_arguments)]
fn fit<'py>(
    py: Python<'py>,
    flatness: Option<f64>,
    elongation: Option<f64>,
    roundness: Option<f64>,
    sphericity: Option<f64>,
    regularity: Option<f64>,
    particles: usize,
    validation: usize,
    seed: u64,
    mesh_level: u32,
    max_evaluations: usize,
    decay_a: f64,
    decay_b: f64,
    half_slope: bool,
    max_degree: usize,
) -> PyResult<Bound<'py, Record>> {
    let targets = DescriptorTargets { flatness, elongation, roundness, sphericity, regularity };
    let params = FitParams {
        n_particles: particles,
        n_validation: validation,
        seed,
        level: mesh_level,
        template: spectrum(0.0, 0.0, 0.0, decay_a, decay_b, half_slope, max_degree),
        max_evaluations,
    };
    let r = py.detach(|| fit_spectrum(&targets, &params)).map_err(value_error)?;
    Record::from_serde(py, "ShapeFit", &r)
}

/// Packs a closed triangle mesh (`vertices` V x 3, `faces` F x 3 vertex indices, counter-clockwise from
/// outside) with overlapping spheres by ODEC (`shape_gen::clump::odec`): `dmax`, `rmin`, `pmax` as fractions
/// of the particle size, at most `max_spheres`, seeds in `order` ("random" or "largest_first") drawn with
/// `seed`. Returns `centres` (K x 3), `radii` (K) and `coverage`.
#[pyfunction(name = "shapes_odec")]
#[pyo3(signature = (vertices, faces, *, dmax=0.05, rmin=0.05, pmax=0.05, max_spheres=200, order="random", seed=1))]
#[allow(clippy::too_many_arguments)]
fn odec<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    faces: &Bound<'py, PyAny>,
    dmax: f64,
    rmin: f64,
    pmax: f64,
    max_spheres: usize,
    order: &str,
    seed: u64,
) -> PyResult<Bound<'py, Record>> {
    let vertices = rows3(vertices, "vertices", None)?;
    let limit = vertices.len();
    let faces: Vec<[u32; 3]> = indices_2d(faces, "faces", 3, limit)?
        .chunks_exact(3)
        .map(|c| [c[0] as u32, c[1] as u32, c[2] as u32])
        .collect();
    let order = match order {
        "random" => SeedOrder::Random,
        "largest_first" => SeedOrder::LargestFirst,
        other => return Err(PyValueError::new_err(format!("order = {other:?}: use \"random\" or \"largest_first\""))),
    };
    let mesh = TriMesh { vertices, faces };
    let params = OdecParams { dmax, rmin, pmax, max_spheres, order, seed };
    let c = py.detach(|| odec_clump(&mesh, &params)).map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("centres", array_n3(py, &c.spheres.iter().map(|s| s.centre).collect::<Vec<_>>())?)?;
    d.set_item("radii", array1(py, c.spheres.iter().map(|s| s.radius).collect()))?;
    d.set_item("coverage", c.coverage)?;
    Bound::new(py, Record::new("Clump", d))
}

/// Adds the shape functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(generate, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(odec, m)?)?;
    Ok(())
}
