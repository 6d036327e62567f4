//! `aggpack.dem`: a dem-core scene from numpy arrays (or a scene file), run with the GIL released, its state,
//! contacts and packing analysis back as arrays, checkpoint and restart.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use dem_core::math::{quat_normalize, quat_rotate};
use dem_core::scene_file::{AnalysisSection, ContactSection, OutputSection, ParticlesSection, SimulationSection};
use dem_core::{AnyScene, ClumpSpec, Material, PairOverride, SceneFile, SphereSpec, StepReport};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use serde::de::DeserializeOwned;

use crate::convert::{array1, array_n2_i64, array_n3, indices, rows3, value_error, vec_f64_len};
use crate::record::Record;

/// A section of the scene-file layout from a Python value; the error names the section.
fn section<T: DeserializeOwned>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<T> {
    pythonize::depythonize(obj).map_err(|e| PyValueError::new_err(format!("{name}: {e}")))
}

/// A dem-core scene: spheres (and clumps of spheres), materials, walls and a contact law, in SI units.
///
/// The keyword sections are those of the TOML scene file (`fixtures/examples/dem/`, `dem_core::scene_file`):
/// `simulation` (`dt_s`, `gravity_m_s2`, `cundall_damping`, optional `threads`, `skin_m`, `dt_safety`, ...),
/// `contact` (`law` and its parameters), `materials` (a list of material dicts), `walls`, `pairs`, `analysis`.
#[pyclass(module = "aggpack", name = "Scene", frozen)]
pub struct Scene {
    scene: Mutex<AnyScene>,
    analysis: Option<AnalysisSection>,
}

/// A clump's `(member_centres_m (K x 3), member_radii_m (K))` pair; the errors name `what`.
fn member_arrays(c: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<([f64; 3], f64)>> {
    let (centres, radii): (Bound<'_, PyAny>, Bound<'_, PyAny>) = c
        .extract()
        .map_err(|_| PyValueError::new_err(format!("{what}: expected (member_centres_m, member_radii_m)")))?;
    let centres = rows3(&centres, &format!("{what} member_centres_m"), None)?;
    let radii = vec_f64_len(&radii, &format!("{what} member_radii_m"), centres.len())?;
    Ok(centres.into_iter().zip(radii).collect())
}

/// The last step's summary as a record.
fn step_record<'py>(py: Python<'py>, r: &StepReport) -> PyResult<Bound<'py, Record>> {
    let d = PyDict::new(py);
    d.set_item("step", r.step)?;
    d.set_item("time_s", r.time_s)?;
    d.set_item("contacts", r.contacts)?;
    d.set_item("wall_contacts", r.wall_contacts)?;
    d.set_item("kinetic_j", r.kinetic_j)?;
    d.set_item("max_overlap_ratio", r.max_overlap_ratio)?;
    d.set_item("damping_w", r.damping_w)?;
    d.set_item("friction_w", r.friction_w)?;
    Bound::new(py, Record::new("StepReport", d))
}

impl Scene {
    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, AnyScene>> {
        self.scene.try_lock().map_err(|_| PyRuntimeError::new_err("the scene is running in another thread"))
    }

    fn from_file_struct(file: &SceneFile, b: dem_core::SceneBuilder) -> PyResult<Scene> {
        let scene = file.build_from(b).map_err(value_error)?;
        Ok(Scene { scene: Mutex::new(scene), analysis: file.analysis.clone() })
    }
}

#[pymethods]
impl Scene {
    /// A scene of spheres at `positions_m` (N x 3) with `radii_m` (N), each of material
    /// `material_index[i]` (default 0), moving at `velocities_m_s` (N x 3, default at rest), and of clumps:
    /// `clumps` is a list of `(member_centres_m (K x 3), member_radii_m (K))` in world coordinates, all of
    /// material `clump_material`. Clumps can also be given as bodies of templates: `clump_templates` a list of
    /// `(member_centres_m (K x 3), member_radii_m (K))` in the body frame, `clump_template_index` (C),
    /// `clump_positions_m` (C x 3, where each body's frame origin goes) and `clump_orientations` (C x 4 unit
    /// quaternions `w, x, y, z` from the body to the world frame; default the identity). The sections are the
    /// scene file's (see the class doc).
    #[new]
    #[pyo3(signature = (positions_m, radii_m, *, simulation, contact, materials, material_index=None,
        velocities_m_s=None, walls=None, pairs=None, analysis=None, clumps=None, clump_material=0,
        clump_templates=None, clump_template_index=None, clump_positions_m=None, clump_orientations=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        positions_m: &Bound<'_, PyAny>,
        radii_m: &Bound<'_, PyAny>,
        simulation: &Bound<'_, PyDict>,
        contact: &Bound<'_, PyAny>,
        materials: &Bound<'_, PyAny>,
        material_index: Option<&Bound<'_, PyAny>>,
        velocities_m_s: Option<&Bound<'_, PyAny>>,
        walls: Option<&Bound<'_, PyAny>>,
        pairs: Option<&Bound<'_, PyAny>>,
        analysis: Option<&Bound<'_, PyAny>>,
        clumps: Option<&Bound<'_, PyList>>,
        clump_material: u16,
        clump_templates: Option<&Bound<'_, PyList>>,
        clump_template_index: Option<&Bound<'_, PyAny>>,
        clump_positions_m: Option<&Bound<'_, PyAny>>,
        clump_orientations: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let sim = simulation.copy()?;
        if !sim.contains("steps")? {
            sim.set_item("steps", 0)?;
        }
        let materials: Vec<Material> = section(materials, "materials")?;
        let file = SceneFile {
            simulation: section::<SimulationSection>(sim.as_any(), "simulation")?,
            contact: section::<ContactSection>(contact, "contact")?,
            pairs: match pairs {
                Some(p) => section::<Vec<PairOverride>>(p, "pairs")?,
                None => Vec::new(),
            },
            particles: ParticlesSection { cloud: None, generate: None, material: 0 },
            clumps: None,
            walls: match walls {
                Some(w) => section(w, "walls")?,
                None => Vec::new(),
            },
            output: OutputSection::default(),
            analysis: match analysis {
                Some(a) => Some(section(a, "analysis")?),
                None => None,
            },
            base_dir: PathBuf::new(),
            path: PathBuf::from("scene"),
            materials,
        };
        let pos = rows3(positions_m, "positions_m", None)?;
        let n = pos.len();
        let radii = vec_f64_len(radii_m, "radii_m", n)?;
        let mat = match material_index {
            Some(m) => indices(m, "material_index", n, file.materials.len().max(1))?,
            None => vec![0; n],
        };
        let vel = match velocities_m_s {
            Some(v) => rows3(v, "velocities_m_s", Some(n))?,
            None => vec![[0.0; 3]; n],
        };
        let mut b = file.settings_builder().map_err(value_error)?;
        for i in 0..n {
            b.sphere(SphereSpec { pos_m: pos[i], vel_m_s: vel[i], radius_m: radii[i], material: mat[i] as u16 });
        }
        if let Some(cl) = clumps {
            for (k, c) in cl.iter().enumerate() {
                let members = member_arrays(&c, &format!("clumps[{k}]"))?;
                b.clump(ClumpSpec { members, vel_m_s: [0.0; 3], material: clump_material });
            }
        }
        if let Some(t) = clump_templates {
            let templates = t
                .iter()
                .enumerate()
                .map(|(k, c)| member_arrays(&c, &format!("clump_templates[{k}]")))
                .collect::<PyResult<Vec<_>>>()?;
            let (idx, pos) = match (clump_template_index, clump_positions_m) {
                (Some(i), Some(p)) => {
                    let pos = rows3(p, "clump_positions_m", None)?;
                    (indices(i, "clump_template_index", pos.len(), templates.len())?, pos)
                }
                _ => {
                    return Err(PyValueError::new_err(
                        "clump_templates needs clump_template_index and clump_positions_m",
                    ))
                }
            };
            let quats: Vec<[f64; 4]> = match clump_orientations {
                None => vec![[1.0, 0.0, 0.0, 0.0]; pos.len()],
                Some(q) => {
                    let (v, shape) = crate::convert::float_array(q, "clump_orientations", 2)?;
                    if shape != [pos.len(), 4] {
                        return Err(PyValueError::new_err(format!(
                            "clump_orientations: expected shape ({}, 4), got {}",
                            pos.len(),
                            crate::convert::shape_str(&shape)
                        )));
                    }
                    let mut out = Vec::with_capacity(pos.len());
                    for (c, q) in v.chunks_exact(4).enumerate() {
                        let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
                        if !(norm.is_finite() && (norm - 1.0).abs() <= 1e-6) {
                            return Err(PyValueError::new_err(format!(
                                "clump_orientations[{c}] = {q:?}: must be a unit quaternion (w, x, y, z), norm {norm}"
                            )));
                        }
                        out.push(quat_normalize([q[0], q[1], q[2], q[3]]));
                    }
                    out
                }
            };
            for c in 0..pos.len() {
                let members = templates[idx[c]]
                    .iter()
                    .map(|&(centre, r)| {
                        let w = quat_rotate(quats[c], centre);
                        ([pos[c][0] + w[0], pos[c][1] + w[1], pos[c][2] + w[2]], r)
                    })
                    .collect();
                b.clump(ClumpSpec { members, vel_m_s: [0.0; 3], material: clump_material });
            }
        } else if clump_template_index.is_some() || clump_positions_m.is_some() || clump_orientations.is_some() {
            return Err(PyValueError::new_err("clump bodies need clump_templates"));
        }
        Scene::from_file_struct(&file, b)
    }

    /// The scene of a TOML scene file, as `aggpack dem run FILE` builds it (`threads` overrides the file's).
    #[staticmethod]
    #[pyo3(signature = (path, threads=None))]
    fn from_file(path: PathBuf, threads: Option<usize>) -> PyResult<Self> {
        let mut file = SceneFile::load(&path).map_err(value_error)?;
        if threads.is_some() {
            file.simulation.threads = threads;
        }
        let b = file.builder().map_err(value_error)?;
        Scene::from_file_struct(&file, b)
    }

    /// Runs up to `steps` steps with the GIL released, `chunk` steps at a time, checking for Ctrl-C
    /// (`KeyboardInterrupt`) between chunks. Returns the last step's report; raises `RuntimeError` with the
    /// stop report (the particle, the step and a time step to try) if the run stops.
    #[pyo3(signature = (steps, chunk=1000))]
    fn run<'py>(&self, py: Python<'py>, steps: u64, chunk: u64) -> PyResult<Bound<'py, Record>> {
        if chunk == 0 {
            return Err(PyValueError::new_err("chunk = 0: must be at least 1"));
        }
        let mut left = steps;
        let mut last = self.lock()?.last_report();
        while left > 0 {
            let k = chunk.min(left);
            let scene = &self.scene;
            let rep = py.detach(|| scene.try_lock().map(|mut s| s.run(k)).ok());
            let rep = rep.ok_or_else(|| PyRuntimeError::new_err("the scene is running in another thread"))?;
            last = rep;
            if let Some(stop) = rep.stop {
                return Err(PyRuntimeError::new_err(format!("DEM run stopped: {stop}")));
            }
            left -= k;
            py.check_signals()?;
        }
        step_record(py, &last)
    }

    /// Sphere centres (N x 3, m), in the order they were added (free spheres, then clump members).
    #[getter]
    fn positions_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array_n3(py, &self.lock()?.spheres().pos)
    }

    /// Sphere velocities (N x 3, m/s).
    #[getter]
    fn velocities_m_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array_n3(py, &self.lock()?.spheres().vel)
    }

    /// Sphere angular velocities (N x 3, rad/s).
    #[getter]
    fn angular_velocities_rad_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array_n3(py, &self.lock()?.spheres().omega)
    }

    /// Sphere radii (N, m).
    #[getter]
    fn radii_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(array1(py, self.lock()?.spheres().radius.clone()))
    }

    /// Sphere masses (N, kg).
    #[getter]
    fn masses_kg<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(array1(py, self.lock()?.spheres().mass_kg.clone()))
    }

    /// Clump centres of mass (C x 3, m); empty without clumps.
    #[getter]
    fn clump_positions_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = self.lock()?;
        array_n3(py, s.clumps().map(|c| c.pos.as_slice()).unwrap_or(&[]))
    }

    /// Number of spheres.
    fn __len__(&self) -> PyResult<usize> {
        Ok(self.lock()?.spheres().len())
    }

    /// Steps done.
    #[getter]
    fn step_count(&self) -> PyResult<u64> {
        Ok(self.lock()?.step_count())
    }

    /// Simulated time (s).
    #[getter]
    fn time_s(&self) -> PyResult<f64> {
        Ok(self.lock()?.time_s())
    }

    /// Time step (s).
    #[getter]
    fn dt_s(&self) -> PyResult<f64> {
        Ok(self.lock()?.dt_s())
    }

    /// Worker threads (results do not depend on them).
    #[getter]
    fn threads(&self) -> PyResult<usize> {
        Ok(self.lock()?.threads())
    }

    /// The contact law's name as in the scene file.
    #[getter]
    fn law(&self) -> PyResult<&'static str> {
        Ok(self.lock()?.law_name())
    }

    /// Energies (J): `kinetic_j`, `potential_gravity_j`, `elastic_j`, `wall_work_j`, `damping_j`,
    /// `friction_j`, `dissipated_j`.
    fn energy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, Record>> {
        let e = self.lock()?.energy();
        let d = PyDict::new(py);
        d.set_item("kinetic_j", e.kinetic_j)?;
        d.set_item("potential_gravity_j", e.potential_gravity_j)?;
        d.set_item("elastic_j", e.elastic_j)?;
        d.set_item("wall_work_j", e.wall_work_j)?;
        d.set_item("damping_j", e.damping_j)?;
        d.set_item("friction_j", e.friction_j)?;
        d.set_item("dissipated_j", e.dissipated_j)?;
        Bound::new(py, Record::new("EnergyReport", d))
    }

    /// Sphere-sphere contacts of the last step: `pairs` (M x 2, int64, i < j in user order), `normal`
    /// (M x 3, from i to j), `overlap_m` (M), `normal_force_n` and `tangential_force_n` (M x 3, on j),
    /// `contact_point_m` (M x 3).
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, Record>> {
        let c = self.lock()?.contact_forces();
        let d = PyDict::new(py);
        d.set_item("pairs", array_n2_i64(py, &c.iter().map(|x| [x.i as i64, x.j as i64]).collect::<Vec<_>>())?)?;
        d.set_item("normal", array_n3(py, &c.iter().map(|x| x.normal).collect::<Vec<_>>())?)?;
        d.set_item("overlap_m", array1(py, c.iter().map(|x| x.overlap_m).collect()))?;
        d.set_item("normal_force_n", array_n3(py, &c.iter().map(|x| x.normal_force_n).collect::<Vec<_>>())?)?;
        d.set_item("tangential_force_n", array_n3(py, &c.iter().map(|x| x.tangential_force_n).collect::<Vec<_>>())?)?;
        d.set_item("contact_point_m", array_n3(py, &c.iter().map(|x| x.contact_point_m).collect::<Vec<_>>())?)?;
        Bound::new(py, Record::new("Contacts", d))
    }

    /// Contacts per sphere (N, int).
    fn contact_counts(&self) -> PyResult<Vec<u32>> {
        Ok(self.lock()?.contact_counts())
    }

    /// Packing fraction and coordination number in the box `[box_min_m, box_max_m]` (default the scene's
    /// `analysis` box), as `aggpack dem run --json` reports them (`dem_core::analysis::analyse_box`).
    #[pyo3(signature = (box_min_m=None, box_max_m=None))]
    fn analyse<'py>(
        &self,
        py: Python<'py>,
        box_min_m: Option<&Bound<'py, PyAny>>,
        box_max_m: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, Record>> {
        let corner = |v: &Bound<'py, PyAny>, name: &str| -> PyResult<[f64; 3]> {
            let x = vec_f64_len(v, name, 3)?;
            Ok([x[0], x[1], x[2]])
        };
        let (lo, hi) = match (box_min_m, box_max_m, &self.analysis) {
            (Some(a), Some(b), _) => (corner(a, "box_min_m")?, corner(b, "box_max_m")?),
            (None, None, Some(a)) => (a.box_min_m, a.box_max_m),
            _ => {
                return Err(PyValueError::new_err(
                    "analyse: give box_min_m and box_max_m (the scene has no analysis box)",
                ))
            }
        };
        if (0..3).any(|c| !(lo[c].is_finite() && hi[c].is_finite() && hi[c] > lo[c])) {
            return Err(PyValueError::new_err(format!(
                "analyse: box_min_m {lo:?} and box_max_m {hi:?} must be finite with max > min on every axis"
            )));
        }
        let s = self.lock()?;
        let z = s.contact_counts();
        let a = dem_core::analysis::analyse_box(s.spheres(), &z, lo, hi);
        Record::from_serde(py, "BoxAnalysis", &a)
    }

    /// Writes a checkpoint file (atomically); `restore` or `Scene.from_file(...).restore(path)` resumes it.
    fn checkpoint(&self, path: PathBuf) -> PyResult<()> {
        self.lock()?.write_checkpoint(&path).map_err(value_error)
    }

    /// Restores a checkpoint file written by a scene of the same particles, walls and law.
    fn restore(&self, path: PathBuf) -> PyResult<()> {
        self.lock()?.restore_checkpoint(&path).map_err(value_error)
    }

    /// The checkpoint as bytes.
    fn checkpoint_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.lock()?.checkpoint_bytes()))
    }

    /// Restores a checkpoint from bytes.
    fn restore_bytes(&self, data: &[u8]) -> PyResult<()> {
        self.lock()?.restore_checkpoint_bytes(data, Path::new("checkpoint bytes")).map_err(value_error)
    }
}

/// Adds the DEM classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scene>()?;
    Ok(())
}
