//! Seeded random particles: the geodesic sphere with vertex radii drawn from a [`RadiusField`].

use crate::descriptors::{descriptors, ShapeDescriptors};
use crate::error::{Result, ShapeError};
use crate::field::{KlField, RadiusField, ShBasis, ShField};
use crate::mesh::{geodesic_sphere, TriMesh};
use crate::spectrum::Spectrum;
use rand_pcg::Pcg64;
use rayon::prelude::*;
use std::sync::Arc;

/// One star-shaped particle: the unit geodesic sphere with vertex i moved to r_i v_i.
#[derive(Debug, Clone, PartialEq)]
pub struct Particle {
    /// Radius of every vertex (mean radius 1 before any scaling).
    pub radii: Vec<f64>,
    /// The particle surface.
    pub mesh: TriMesh,
}

impl Particle {
    /// The star-shaped particle with the given vertex radii on the unit-sphere mesh `sphere`.
    pub fn from_radii(sphere: &TriMesh, radii: Vec<f64>) -> Particle {
        let vertices = sphere.vertices.iter().zip(&radii).map(|(v, &r)| [v[0] * r, v[1] * r, v[2] * r]).collect();
        Particle { mesh: TriMesh { vertices, faces: sphere.faces.clone() }, radii }
    }

    /// The five descriptors (and the quantities they come from).
    pub fn descriptors(&self) -> Result<ShapeDescriptors> {
        descriptors(&self.mesh)
    }
}

/// Draws particles from a radius field, with rejection of non-star-shaped draws.
///
/// A draw whose smallest vertex radius is <= `min_radius` (default 0: the radius went negative,
/// so the surface folds through the centre) is redrawn from the same random stream, up to
/// `max_attempts` times; then [`ShapeError::RadiusNotPositive`] is returned. Rejection slightly
/// biases the population towards smoother shapes when the point standard deviation of the radius
/// exceeds about 0.25; the attempt count per particle is reported by [`Generator::generate`].
pub struct Generator<F: RadiusField> {
    sphere: Arc<TriMesh>,
    field: F,
    point_std: f64,
    /// Smallest admissible vertex radius (relative to the mean radius 1).
    pub min_radius: f64,
    /// Draws tried per particle before giving up.
    pub max_attempts: usize,
}

/// Particles per matrix product in [`Generator::population`].
pub const POPULATION_BATCH: usize = 32;

/// The random stream of particle `index` of population `seed` (`Pcg64` stream `index`).
pub fn particle_rng(seed: u64, index: u64) -> Pcg64 {
    Pcg64::new(u128::from(seed) << 1 | 1, u128::from(index))
}

/// The mesh level of the dissertation (2562 vertices).
pub const DISSERTATION_MESH_LEVEL: u32 = 4;

/// Refuses geodesic-sphere levels outside 1..=6 (level 6 has 40962 vertices).
pub fn check_level(level: u32) -> Result<()> {
    if (1..=6).contains(&level) {
        Ok(())
    } else {
        Err(ShapeError::InvalidParameter { field: "mesh level", value: f64::from(level), reason: "must be in 1..=6" })
    }
}

impl Generator<ShField> {
    /// The fast spherical-harmonic generator on a geodesic sphere of `level` (4: 2562 vertices).
    pub fn spherical_harmonic(spectrum: &Spectrum, level: u32) -> Result<Self> {
        spectrum.validate()?;
        check_level(level)?;
        let sphere = Arc::new(geodesic_sphere(level));
        let basis = Arc::new(ShBasis::new(&sphere, spectrum.max_degree));
        Self::with_basis(sphere, basis, spectrum)
    }

    /// The fast generator reusing a mesh and basis (build them once, e.g. for a calibration grid).
    pub fn with_basis(sphere: Arc<TriMesh>, basis: Arc<ShBasis>, spectrum: &Spectrum) -> Result<Self> {
        let field = ShField::new(basis, spectrum)?;
        Ok(Generator { sphere, field, point_std: spectrum.point_std(), min_radius: 0.0, max_attempts: 100 })
    }
}

impl Generator<KlField> {
    /// The dissertation's Karhunen-Loeve generator (Eq 5.5); costs one n x n eigen-solve.
    pub fn karhunen_loeve(spectrum: &Spectrum, level: u32) -> Result<Self> {
        check_level(level)?;
        let sphere = Arc::new(geodesic_sphere(level));
        let field = KlField::new(&sphere, spectrum)?;
        Ok(Generator { sphere, field, point_std: spectrum.point_std(), min_radius: 0.0, max_attempts: 100 })
    }
}

impl<F: RadiusField> Generator<F> {
    /// The unit-sphere mesh the particles are built on.
    pub fn sphere(&self) -> &TriMesh {
        &self.sphere
    }

    /// Particle `index` of the population with seed `seed`: stream `index` of `Pcg64` seeded with
    /// `seed`, so populations are reproducible and can be generated in parallel.
    /// Returns the particle and the number of draws it took.
    pub fn generate(&self, seed: u64, index: u64) -> Result<(Particle, usize)> {
        let mut rng = particle_rng(seed, index);
        let mut min_radius = f64::NAN;
        for attempt in 1..=self.max_attempts {
            let r = self.field.sample(&mut rng);
            min_radius = r.iter().cloned().fold(f64::INFINITY, f64::min);
            if self.admissible(&r) {
                return Ok((Particle::from_radii(&self.sphere, r), attempt));
            }
        }
        Err(ShapeError::RadiusNotPositive {
            attempts: self.max_attempts,
            min_radius,
            min_allowed: self.min_radius,
            point_std: self.point_std,
        })
    }

    fn admissible(&self, r: &[f64]) -> bool {
        r.iter().cloned().fold(f64::INFINITY, f64::min) > self.min_radius && r.iter().all(|x| x.is_finite())
    }

    /// Particles `indices` of the population `seed`: the first draws of the whole batch in one
    /// [`RadiusField::sample_many`], then [`Generator::generate`] for any index whose first draw
    /// is rejected (it redraws the same stream, so the result is the same particle).
    fn batch(&self, seed: u64, indices: std::ops::Range<u64>) -> Result<Vec<Particle>> {
        let mut rngs: Vec<Pcg64> = indices.clone().map(|i| particle_rng(seed, i)).collect();
        let first = self.field.sample_many(&mut rngs);
        indices
            .zip(first)
            .map(|(i, r)| {
                if self.admissible(&r) {
                    Ok(Particle::from_radii(&self.sphere, r))
                } else {
                    self.generate(seed, i).map(|(p, _)| p)
                }
            })
            .collect()
    }

    /// `n` particles of the population `seed`, in index order: batches of [`POPULATION_BATCH`]
    /// consecutive indices in parallel (rayon), each drawn by one matrix product. Particle i is
    /// [`Generator::generate`]`(seed, i)` up to rounding of the summation order (1e-15 relative),
    /// whatever the thread count: same seed, same population.
    pub fn population(&self, seed: u64, n: usize) -> Result<Vec<Particle>> {
        let batches: Vec<Vec<Particle>> = (0..n.div_ceil(POPULATION_BATCH))
            .into_par_iter()
            .map(|b| {
                let lo = (b * POPULATION_BATCH) as u64;
                self.batch(seed, lo..(lo + POPULATION_BATCH as u64).min(n as u64))
            })
            .collect::<Result<_>>()?;
        Ok(batches.into_iter().flatten().collect())
    }

    /// `n` particles and their descriptors, in parallel, in index order (as [`Generator::population`]).
    pub fn population_with_descriptors(&self, seed: u64, n: usize) -> Result<Vec<(Particle, ShapeDescriptors)>> {
        let batches: Vec<Vec<(Particle, ShapeDescriptors)>> = (0..n.div_ceil(POPULATION_BATCH))
            .into_par_iter()
            .map(|b| {
                let lo = (b * POPULATION_BATCH) as u64;
                let ps = self.batch(seed, lo..(lo + POPULATION_BATCH as u64).min(n as u64))?;
                ps.into_par_iter()
                    .map(|p| {
                        let d = p.descriptors()?;
                        Ok((p, d))
                    })
                    .collect::<Result<Vec<_>>>()
            })
            .collect::<Result<_>>()?;
        Ok(batches.into_iter().flatten().collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_particle_bit_for_bit() {
        let g = Generator::spherical_harmonic(&Spectrum::new(0.1, 0.05, 0.02), 3).unwrap();
        let (a, _) = g.generate(42, 3).unwrap();
        let (b, _) = g.generate(42, 3).unwrap();
        assert!(a.radii.iter().zip(&b.radii).all(|(x, y)| x.to_bits() == y.to_bits()));
        let (c, _) = g.generate(42, 4).unwrap();
        assert_ne!(a.radii, c.radii);
    }

    #[test]
    fn population_equals_generate_up_to_rounding_and_repeats_bit_for_bit() {
        let g = Generator::spherical_harmonic(&Spectrum::new(0.1, 0.05, 0.02), 3).unwrap();
        let pop = g.population(9, 70).unwrap();
        assert_eq!(pop.len(), 70);
        for (i, p) in pop.iter().enumerate() {
            let (q, _) = g.generate(9, i as u64).unwrap();
            let worst = p.radii.iter().zip(&q.radii).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            // 621 products of size ~0.1 summed in another order: a few ulps of r ~ 1
            assert!(worst < 64.0 * f64::EPSILON, "particle {i}: {worst}");
        }
        let again = g.population(9, 70).unwrap();
        assert!(pop.iter().zip(&again).all(|(a, b)| a
            .radii
            .iter()
            .zip(&b.radii)
            .all(|(x, y)| x.to_bits() == y.to_bits())));
    }

    #[test]
    fn population_redraws_rejected_particles_like_generate() {
        // point sd ~0.5: many first draws have a negative radius and are redrawn from their stream
        let mut g = Generator::spherical_harmonic(&Spectrum::new(0.3, 0.15, 0.05), 2).unwrap();
        g.max_attempts = 1000;
        let pop = g.population(4, 40).unwrap();
        for (i, p) in pop.iter().enumerate() {
            let (q, _) = g.generate(4, i as u64).unwrap();
            assert!(p.radii.iter().all(|&r| r > 0.0));
            let worst = p.radii.iter().zip(&q.radii).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(worst < 64.0 * f64::EPSILON, "particle {i}: {worst}");
        }
    }

    #[test]
    fn huge_spectrum_is_refused_not_nan() {
        let mut g = Generator::spherical_harmonic(&Spectrum::new(2.0, 2.0, 1.0), 2).unwrap();
        g.max_attempts = 10;
        let e = g.generate(1, 0).unwrap_err();
        match e {
            ShapeError::RadiusNotPositive { attempts, min_radius, point_std, .. } => {
                assert_eq!(attempts, 10);
                assert!(min_radius <= 0.0);
                assert!(point_std > 2.0);
            }
            other => panic!("unexpected {other:?}"),
        }
        // the batched population path reports the same refusal
        assert!(matches!(g.population(1, 5), Err(ShapeError::RadiusNotPositive { attempts: 10, .. })));
    }
}
