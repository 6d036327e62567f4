//! Snapshots of the specimen during the gyrations, handed to the run's [`crate::Observer`]: the compactor writes
//! no file for ParaView (the CLI writes them with `vtk-xml`, the Python package and xtask read them from the
//! observer), so `sgc-sim` knows no visualisation format.

use dem_core::math::V3;

/// The spheres of the scene at the end of a gyration: every `output.vtk_every` gyrations the compactor calls
/// [`crate::Observer::snapshot`] with one. Every slice holds one entry per sphere, in the order the specimen
/// was built (clump members after the free spheres, as in the scene's user order).
#[derive(Debug, Clone, Copy)]
pub struct Snapshot<'a> {
    /// The spec's `name`.
    pub name: &'a str,
    /// The folder the spec asks for the snapshots in ([`crate::spec::OutputSpec::snapshot_dir`]).
    pub dir: &'a std::path::Path,
    /// The gyration just finished (1-based).
    pub gyration: u32,
    /// Simulated time since the start of the run, s.
    pub time_s: f64,
    /// Sphere centres, m.
    pub centres: &'a [V3],
    /// Sphere radii, m.
    pub radii: &'a [f64],
    /// Whether each sphere is (a member of) a coarse particle.
    pub coarse: &'a [bool],
    /// The particle (index into the specimen's particle set) each sphere belongs to, for a clump specimen;
    /// `None` where every sphere is its own particle (sphere `i` is particle `i`).
    pub particle_of_sphere: Option<&'a [usize]>,
}

impl Snapshot<'_> {
    /// The particle of each sphere: [`Snapshot::particle_of_sphere`], or the sphere's own index.
    pub fn particle_ids(&self) -> Vec<usize> {
        match self.particle_of_sphere {
            Some(p) => p.to_vec(),
            None => (0..self.centres.len()).collect(),
        }
    }
}
