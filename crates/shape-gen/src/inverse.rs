//! The inverse problem: find (D2, D3, D8) whose population has given mean descriptors.
//!
//! The objective is the sum over the targeted descriptors of (population mean - target)^2, the
//! population being `n_particles` particles of the fast generator with a fixed seed. Because every
//! evaluation uses the same random numbers (see [`crate::field`]), the objective is a smooth
//! function of the spectrum and a simplex search converges. The search starts from the best
//! point of a coarse 3 x 3 x 3 grid and runs Nelder-Mead on sqrt(D) (so D stays >= 0); a spectrum
//! that cannot be drawn (radius negative) costs a large penalty. The report gives the achieved
//! means, their standard deviations over the population and the residual per descriptor, on a
//! fresh validation population (another seed) so the closeness is not the fit's own sample.

use crate::descriptors::ShapeDescriptors;
use crate::error::{Result, ShapeError};
use crate::field::ShBasis;
use crate::mesh::{geodesic_sphere, TriMesh};
use crate::particle::Generator;
use crate::spectrum::Spectrum;
use numerics::nelder_mead::{nelder_mead, NelderMead};
use serde::Serialize;
use std::sync::Arc;

/// Descriptor names in the order used by [`DescriptorStats`].
pub const DESCRIPTOR_NAMES: [&str; 5] = ["flatness", "elongation", "roundness", "sphericity", "regularity"];

/// Target mean descriptors; `None` means "not constrained".
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct DescriptorTargets {
    /// Target mean flatness.
    pub flatness: Option<f64>,
    /// Target mean elongation.
    pub elongation: Option<f64>,
    /// Target mean roundness.
    pub roundness: Option<f64>,
    /// Target mean sphericity.
    pub sphericity: Option<f64>,
    /// Target mean regularity.
    pub regularity: Option<f64>,
}

impl DescriptorTargets {
    fn as_array(&self) -> [Option<f64>; 5] {
        [self.flatness, self.elongation, self.roundness, self.sphericity, self.regularity]
    }
}

/// Mean and standard deviation of the five descriptors over a population.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DescriptorStats {
    /// Means, in [`DESCRIPTOR_NAMES`] order (JSON: an object keyed by the names).
    #[serde(serialize_with = "by_name")]
    pub mean: [f64; 5],
    /// Sample standard deviations.
    #[serde(serialize_with = "by_name")]
    pub sd: [f64; 5],
    /// Population size.
    pub n: usize,
}

/// Writes five values in [`DESCRIPTOR_NAMES`] order as an object keyed by the names.
fn by_name<T: Serialize, S: serde::Serializer>(v: &[T; 5], s: S) -> std::result::Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut m = s.serialize_map(Some(5))?;
    for (k, x) in DESCRIPTOR_NAMES.iter().zip(v) {
        m.serialize_entry(k, x)?;
    }
    m.end()
}

/// The five values of a descriptor record, in [`DESCRIPTOR_NAMES`] order.
pub fn values(d: &ShapeDescriptors) -> [f64; 5] {
    [d.flatness, d.elongation, d.roundness, d.sphericity, d.regularity]
}

/// Mean and standard deviation of a population's descriptors.
pub fn summarize(ds: &[ShapeDescriptors]) -> DescriptorStats {
    let n = ds.len();
    let mut mean = [0.0; 5];
    let mut sd = [0.0; 5];
    for d in ds {
        for (m, v) in mean.iter_mut().zip(values(d)) {
            *m += v / n as f64;
        }
    }
    if n > 1 {
        for d in ds {
            for k in 0..5 {
                sd[k] += (values(d)[k] - mean[k]).powi(2) / (n - 1) as f64;
            }
        }
    }
    DescriptorStats { mean, sd: sd.map(f64::sqrt), n }
}

/// Settings of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FitParams {
    /// Particles per objective evaluation.
    pub n_particles: usize,
    /// Particles in the validation population.
    pub n_validation: usize,
    /// Seed of the fit population (the validation uses seed + 1).
    pub seed: u64,
    /// Mesh level (4: 2562 vertices).
    pub level: u32,
    /// Decay slopes, reading and degree are taken from this spectrum; D2, D3, D8 are fitted.
    pub template: Spectrum,
    /// Objective evaluations of the simplex stage.
    pub max_evaluations: usize,
}

impl Default for FitParams {
    fn default() -> Self {
        FitParams {
            n_particles: 24,
            n_validation: 200,
            seed: 1,
            level: 4,
            template: Spectrum::default(),
            max_evaluations: 80,
        }
    }
}

/// Result of the fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitReport {
    /// The fitted spectrum.
    pub spectrum: Spectrum,
    /// The targets.
    pub targets: DescriptorTargets,
    /// Descriptors of the validation population.
    pub achieved: DescriptorStats,
    /// achieved mean - target per targeted descriptor (None where not targeted; JSON: keyed by name).
    #[serde(serialize_with = "by_name")]
    pub residual: [Option<f64>; 5],
    /// Root-mean-square residual over the targeted descriptors.
    pub rms_residual: f64,
    /// Objective evaluations used.
    pub evaluations: usize,
}

/// Population statistics of `n` particles of `spectrum` (fast path) with seed `seed`.
pub fn population_stats(
    sphere: &Arc<TriMesh>,
    basis: &Arc<ShBasis>,
    spectrum: &Spectrum,
    seed: u64,
    n: usize,
) -> Result<DescriptorStats> {
    let g = Generator::with_basis(sphere.clone(), basis.clone(), spectrum)?;
    let ds: Vec<ShapeDescriptors> = g.population_with_descriptors(seed, n)?.into_iter().map(|(_, d)| d).collect();
    Ok(summarize(&ds))
}

/// Fits (D2, D3, D8) to the targets.
pub fn fit(targets: &DescriptorTargets, params: &FitParams) -> Result<FitReport> {
    fit_observed(targets, params, &mut |_, _| {})
}

/// The evaluations [`fit`] makes at most: a 27-point start grid, then `params.max_evaluations` of the
/// Nelder-Mead search (and one validation population).
pub fn max_fit_evaluations(params: &FitParams) -> usize {
    27 + params.max_evaluations
}

/// As [`fit`], calling `progress(evaluations, best objective)` after each objective evaluation (each one
/// generates a population of `params.n_particles`).
pub fn fit_observed(
    targets: &DescriptorTargets,
    params: &FitParams,
    progress: &mut dyn FnMut(usize, f64),
) -> Result<FitReport> {
    let t = targets.as_array();
    if t.iter().all(Option::is_none) {
        return Err(ShapeError::InvalidParameter {
            field: "targets",
            value: 0.0,
            reason: "at least one descriptor target is needed",
        });
    }
    for (name, v) in DESCRIPTOR_NAMES.iter().zip(t) {
        if let Some(v) = v {
            let hi = if *name == "regularity" { crate::descriptors::REGULARITY_CLAMP } else { 1.0 };
            if !(v.is_finite() && v > 0.0 && v <= hi) {
                return Err(ShapeError::InvalidParameter {
                    field: name,
                    value: v,
                    reason: "descriptor targets must be in (0, 1] (regularity (0, 6])",
                });
            }
        }
    }
    if params.n_particles == 0 || params.n_validation == 0 {
        return Err(ShapeError::InvalidParameter { field: "n_particles", value: 0.0, reason: "must be >= 1" });
    }
    params.template.validate()?;
    crate::particle::check_level(params.level)?;
    let sphere = Arc::new(geodesic_sphere(params.level));
    let basis = Arc::new(ShBasis::new(&sphere, params.template.max_degree));
    let spectrum_at = |x: &[f64; 3]| Spectrum { d2: x[0] * x[0], d3: x[1] * x[1], d8: x[2] * x[2], ..params.template };
    let (mut calls, mut best_seen) = (0usize, f64::INFINITY);
    let mut objective = |x: &[f64; 3]| -> f64 {
        let v = match population_stats(&sphere, &basis, &spectrum_at(x), params.seed, params.n_particles) {
            Ok(s) => t.iter().zip(s.mean).filter_map(|(t, m)| t.map(|t| (m - t).powi(2))).sum(),
            Err(_) => 1e3,
        };
        calls += 1;
        best_seen = best_seen.min(v);
        progress(calls, best_seen);
        v
    };
    let mut evaluations = 0;
    let mut best = ([0.0; 3], f64::INFINITY);
    for d2 in [0.0, 0.1, 0.2] {
        for d3 in [0.0, 0.05, 0.1] {
            for d8 in [0.0, 0.01, 0.03] {
                let x = [f64::sqrt(d2), f64::sqrt(d3), f64::sqrt(d8)];
                let v = objective(&x);
                evaluations += 1;
                if v < best.1 {
                    best = (x, v);
                }
            }
        }
    }
    let settings =
        NelderMead { x_tol: 1e-4, f_tol: Some(1e-8), ..NelderMead::new([0.08, 0.06, 0.04], params.max_evaluations) };
    let m = nelder_mead(&mut objective, best.0, &settings);
    evaluations += m.evaluations;
    let spectrum = spectrum_at(&m.x);
    let achieved = population_stats(&sphere, &basis, &spectrum, params.seed.wrapping_add(1), params.n_validation)?;
    let residual: [Option<f64>; 5] = std::array::from_fn(|k| t[k].map(|tv| achieved.mean[k] - tv));
    let targeted: Vec<f64> = residual.iter().flatten().copied().collect();
    let rms_residual = (targeted.iter().map(|r| r * r).sum::<f64>() / targeted.len() as f64).sqrt();
    Ok(FitReport { spectrum, targets: *targets, achieved, residual, rms_residual, evaluations })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_recovers_the_descriptors_of_a_known_spectrum() {
        // Small and coarse so the test takes about a second: level-2 mesh, degree 8.
        let template = Spectrum { max_degree: 8, ..Spectrum::default() };
        let truth = Spectrum { d2: 0.15, d3: 0.04, d8: 0.0, ..template };
        let sphere = Arc::new(geodesic_sphere(2));
        let basis = Arc::new(ShBasis::new(&sphere, 8));
        let s = population_stats(&sphere, &basis, &truth, 99, 40).unwrap();
        let targets = DescriptorTargets {
            flatness: Some(s.mean[0]),
            elongation: Some(s.mean[1]),
            sphericity: Some(s.mean[3]),
            ..Default::default()
        };
        let p = FitParams { n_particles: 12, n_validation: 40, level: 2, template, max_evaluations: 40, seed: 5 };
        let r = fit(&targets, &p).unwrap();
        // Two populations of 40 differ by ~sd/sqrt(40) ~ 0.015 in the mean; allow 3 of those.
        assert!(r.rms_residual < 0.045, "{r:?}");
        assert!(r.spectrum.d2 > 0.05, "{r:?}");
    }

    #[test]
    fn fit_refuses_empty_or_out_of_range_targets() {
        assert!(fit(&DescriptorTargets::default(), &FitParams::default()).is_err());
        // The refusal names the descriptor, not a generic "target".
        let bad = DescriptorTargets { flatness: Some(1.5), ..Default::default() };
        assert!(fit(&bad, &FitParams::default()).unwrap_err().to_string().contains("flatness"));
        let zero = DescriptorTargets { flatness: Some(0.0), ..Default::default() };
        assert!(fit(&zero, &FitParams::default()).unwrap_err().to_string().contains("flatness"));
        let nan = DescriptorTargets { elongation: Some(f64::NAN), ..Default::default() };
        assert!(fit(&nan, &FitParams::default()).unwrap_err().to_string().contains("elongation"));
    }
}
