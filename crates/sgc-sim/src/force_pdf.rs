//! The normalised contact-force distribution (Eq 5.14) and its fit (Eq 5.15).
//!
//! * Eq 5.14a/b: `F_norm,i = F_t,i / mean(F_t)`, `F_t,i = |F_n,i + F_s,i|`, per contact `i`
//!   (the text says "of particle i" while describing "the total force of each contact"; contact
//!   forces are what Marketos and Bolton 2007 and Dondi et al. 2012 normalise, and what Table 5.7's
//!   fits describe, so we read it per contact).
//! * Eq 5.15: `PDF(F) = (F + P1)^P2 exp(P3 F + P4)`.
//!
//! # The fit
//! For fixed `P1` the logarithm `ln PDF = P2 ln(F + P1) + P3 F + P4` is linear in `(P2, P3, P4)`,
//! so the fit is a one-dimensional search over `P1` (a grid, then golden section) with a weighted
//! linear least-squares solve inside (variable projection). The weights are the bin counts: the
//! variance of the log of a histogram density is about `1/count` (Poisson), so this is the
//! maximum-likelihood weighting for the log-space fit, and empty bins are left out. `R^2` is
//! reported on the densities themselves, as Table 5.7 does. Written by hand because the problem
//! is four parameters with a closed-form inner solve; a general Levenberg-Marquardt crate would
//! need starting values and could stop in the wrong basin of `P1`.
//!
//! Accuracy: on 2e5 samples of the Gamma(3, 1/3) law (`13.5 F^2 e^{-3F}`, which is Eq 5.15 with
//! `P1 = 0, P2 = 2, P3 = -3, P4 = ln 13.5`) the fitted density is within 3 % of the exact one over
//! `0.2 < F < 3` (test below).

use crate::error::SgcError;
use dem_core::math::{add, norm, V3};
use dem_core::{ContactLaw, Scene};

/// Binning of [`of_scene_with`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ForcePdfOptions {
    /// Histogram range `[0, max)` in units of the mean force (default 5: Figure 5.23 shows 0-5).
    pub max_normalised: f64,
    /// Number of bins (default 50: width 0.1 mean forces).
    pub bins: usize,
    /// Count the sphere-wall contacts too (default false: the packing's own contacts, as Eq 5.14 reads).
    pub include_walls: bool,
}

impl Default for ForcePdfOptions {
    fn default() -> Self {
        ForcePdfOptions { max_normalised: 5.0, bins: 50, include_walls: false }
    }
}

/// The normalised contact-force distribution of one state and its Eq 5.15 fit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ForcePdf {
    /// Contacts counted.
    pub contacts: usize,
    /// Mean total contact force `mean(F_t)`, N (Eq 5.14a's denominator).
    pub mean_force_n: f64,
    /// Largest normalised force.
    pub max_normalised_force: f64,
    /// Histogram of `F_norm` (Eq 5.14a).
    pub histogram: Histogram,
    /// Eq 5.15 fitted to the histogram.
    pub fit: ForcePdfFit,
}

/// [`ForcePdf`] of total contact forces `F_t,i` (N): normalisation (Eq 5.14a), histogram, fit (Eq 5.15).
pub fn of_total_forces(total_n: &[f64], opts: &ForcePdfOptions) -> Result<ForcePdf, SgcError> {
    let f = normalised_forces(total_n)?;
    let h = histogram(&f, opts.max_normalised, opts.bins)?;
    let fit = fit_eq_5_15(&h)?;
    Ok(ForcePdf {
        contacts: f.len(),
        mean_force_n: total_n.iter().sum::<f64>() / total_n.len() as f64,
        max_normalised_force: f.iter().cloned().fold(0.0, f64::max),
        histogram: h,
        fit,
    })
}

/// The total force `F_t,i = |F_n,i + F_s,i|` (Eq 5.14b) of every contact in touch in the last step of any
/// `dem-core` scene (`Scene::contact_forces`, and `Scene::wall_contact_forces` with `include_walls`), N.
pub fn scene_total_forces<L: ContactLaw>(scene: &Scene<L>, include_walls: bool) -> Vec<f64> {
    let mut out: Vec<f64> = scene.contact_forces().iter().map(|c| norm(c.force_on_i_n())).collect();
    if include_walls {
        out.extend(scene.wall_contact_forces().iter().map(|c| norm(c.force_on_sphere_n())));
    }
    out
}

/// [`ForcePdf`] of any `dem-core` state with the default binning ([`ForcePdfOptions`]).
pub fn of_scene<L: ContactLaw>(scene: &Scene<L>) -> Result<ForcePdf, SgcError> {
    of_scene_with(scene, &ForcePdfOptions::default())
}

/// [`ForcePdf`] of any `dem-core` state (the contacts of its last step).
pub fn of_scene_with<L: ContactLaw>(scene: &Scene<L>, opts: &ForcePdfOptions) -> Result<ForcePdf, SgcError> {
    of_total_forces(&scene_total_forces(scene, opts.include_walls), opts)
}

/// `F_t,i = |F_n,i + F_s,i|` per contact (Eq 5.14b), N.
pub fn total_force_magnitudes(normal_n: &[V3], shear_n: &[V3]) -> Result<Vec<f64>, SgcError> {
    if normal_n.len() != shear_n.len() {
        return Err(SgcError::Data {
            what: "contact forces",
            detail: format!("{} normal but {} shear forces", normal_n.len(), shear_n.len()),
        });
    }
    Ok(normal_n.iter().zip(shear_n).map(|(a, b)| norm(add(*a, *b))).collect())
}

/// `F_norm,i = F_t,i / mean(F_t)` (Eq 5.14a). Refuses an empty set, a non-finite or negative
/// force and an all-zero set (the mean is then 0).
pub fn normalised_forces(total_n: &[f64]) -> Result<Vec<f64>, SgcError> {
    if total_n.is_empty() {
        return Err(SgcError::Data { what: "contact forces", detail: "no contact".into() });
    }
    if let Some((i, f)) = total_n.iter().enumerate().find(|(_, f)| !(f.is_finite() && **f >= 0.0)) {
        return Err(SgcError::Data {
            what: "contact forces",
            detail: format!("contact {i}: force {f} (must be finite, >= 0)"),
        });
    }
    let mean = total_n.iter().sum::<f64>() / total_n.len() as f64;
    if mean <= 0.0 {
        return Err(SgcError::Data { what: "contact forces", detail: "all forces are zero".into() });
    }
    Ok(total_n.iter().map(|f| f / mean).collect())
}

/// A histogram estimate of a probability density.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Histogram {
    /// Bin centres.
    pub centres: Vec<f64>,
    /// Density per bin (count / (n bin_width)); integrates to the fraction inside the range.
    pub density: Vec<f64>,
    /// Counts per bin.
    pub counts: Vec<u64>,
    /// Bin width.
    pub bin_width: f64,
}

/// Histogram of `values` on `[0, max)` with `bins` bins.
pub fn histogram(values: &[f64], max: f64, bins: usize) -> Result<Histogram, SgcError> {
    if !(max.is_finite() && max > 0.0) || bins == 0 {
        return Err(SgcError::Param { field: "histogram.max", value: max, expected: "> 0 with bins > 0" });
    }
    if values.is_empty() {
        return Err(SgcError::Data { what: "histogram", detail: "no values".into() });
    }
    let w = max / bins as f64;
    let mut counts = vec![0u64; bins];
    for &v in values {
        if v.is_finite() && v >= 0.0 && v < max {
            counts[((v / w) as usize).min(bins - 1)] += 1;
        }
    }
    let n = values.len() as f64;
    Ok(Histogram {
        centres: (0..bins).map(|k| (k as f64 + 0.5) * w).collect(),
        density: counts.iter().map(|&c| c as f64 / (n * w)).collect(),
        counts,
        bin_width: w,
    })
}

/// The fitted parameters of Eq 5.15 and the goodness of fit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ForcePdfFit {
    /// P1.
    pub p1: f64,
    /// P2.
    pub p2: f64,
    /// P3.
    pub p3: f64,
    /// P4.
    pub p4: f64,
    /// Coefficient of determination on the densities.
    pub r_squared: f64,
}

impl ForcePdfFit {
    /// Eq 5.15 at `f`.
    pub fn pdf(&self, f: f64) -> f64 {
        let base = f + self.p1;
        if base <= 0.0 {
            return 0.0;
        }
        base.powf(self.p2) * (self.p3 * f + self.p4).exp()
    }
}

/// Solves the 3x3 system by nalgebra's LU decomposition with partial pivoting (Golub & Van Loan
/// 2013, algorithm 3.4.1); `None` if singular (a pivot at most 1e-12 of the largest entry).
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let scale = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let lu = nalgebra::Matrix3::from_fn(|i, j| a[i][j]).lu();
    if lu.u().diagonal().iter().any(|p| p.abs() <= 1e-12 * scale) {
        return None;
    }
    lu.solve(&nalgebra::Vector3::from(b)).map(Into::into)
}

/// Weighted log-space fit for a fixed P1: returns (P2, P3, P4, weighted SSE).
fn inner_fit(pts: &[(f64, f64, f64)], p1: f64) -> Option<(f64, f64, f64, f64)> {
    let mut a = [[0.0; 3]; 3];
    let mut b = [0.0; 3];
    for &(f, y, w) in pts {
        let row = [(f + p1).ln(), f, 1.0];
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] += w * row[i] * row[j];
            }
            b[i] += w * row[i] * y.ln();
        }
    }
    let x = solve3(a, b)?;
    let sse = pts.iter().map(|&(f, y, w)| w * (x[0] * (f + p1).ln() + x[1] * f + x[2] - y.ln()).powi(2)).sum();
    Some((x[0], x[1], x[2], sse))
}

/// Fits Eq 5.15 to a histogram (see the module docs). Needs at least five non-empty bins.
pub fn fit_eq_5_15(h: &Histogram) -> Result<ForcePdfFit, SgcError> {
    let pts: Vec<(f64, f64, f64)> = h
        .centres
        .iter()
        .zip(&h.density)
        .zip(&h.counts)
        .filter(|(_, &c)| c > 0)
        .map(|((&f, &y), &c)| (f, y, c as f64))
        .collect();
    if pts.len() < 5 {
        return Err(SgcError::Data {
            what: "force histogram",
            detail: format!("{} non-empty bins; the fit needs 5", pts.len()),
        });
    }
    let f_min = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    // P1 must keep F + P1 > 0 on every bin; search (-f_min, 5] on a grid, then golden section.
    let lo = -f_min + 1e-6 * h.bin_width.max(1e-12);
    let hi = 5.0;
    let obj = |p1: f64| inner_fit(&pts, p1).map_or(f64::INFINITY, |r| r.3);
    let n_grid = 200;
    let grid: Vec<f64> = (0..=n_grid).map(|k| lo + (hi - lo) * (k as f64 / n_grid as f64).powi(2)).collect();
    let best = (0..grid.len()).min_by(|&i, &j| obj(grid[i]).total_cmp(&obj(grid[j]))).unwrap_or(0);
    let (a, b) = (grid[best.saturating_sub(1)], grid[(best + 1).min(grid.len() - 1)]);
    let p1 = numerics::golden_section::golden_section_min(a, b, 1e-12 * (hi - lo), obj);
    let (p2, p3, p4, _) = inner_fit(&pts, p1)
        .ok_or_else(|| SgcError::Data { what: "force histogram", detail: "the Eq 5.15 fit is singular".into() })?;
    let mut fit = ForcePdfFit { p1, p2, p3, p4, r_squared: 0.0 };
    let mean = h.density.iter().sum::<f64>() / h.density.len() as f64;
    let ss_tot: f64 = h.density.iter().map(|y| (y - mean).powi(2)).sum();
    let ss_res: f64 = h.centres.iter().zip(&h.density).map(|(&f, &y)| (y - fit.pdf(f)).powi(2)).sum();
    fit.r_squared = if ss_tot > 0.0 { 1.0 - ss_res / ss_tot } else { 0.0 };
    Ok(fit)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Gamma};

    #[test]
    fn recovers_the_gamma_law() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let law = Gamma::new(3.0, 1.0 / 3.0).unwrap();
        let raw: Vec<f64> = (0..200_000).map(|_| law.sample(&mut rng)).collect();
        let f = normalised_forces(&raw).unwrap();
        let h = histogram(&f, 4.0, 80).unwrap();
        let fit = fit_eq_5_15(&h).unwrap();
        let exact = |x: f64| 13.5 * x * x * (-3.0 * x).exp();
        for k in 0..=28 {
            let x = 0.2 + 0.1 * f64::from(k);
            assert!((fit.pdf(x) / exact(x) - 1.0).abs() < 0.03, "F = {x}: {} vs {}", fit.pdf(x), exact(x));
        }
        assert!(fit.r_squared > 0.995, "{fit:?}");
        assert!((fit.p3 + 3.0).abs() < 0.25, "{fit:?}");
    }

    /// On a plain dem-core state (no compactor): a jittered lattice of 216 spheres pressed against a floor,
    /// one step. The counted forces are exactly dem-core's contact list, walls on request.
    #[test]
    fn of_scene_works_on_any_dem_core_state() {
        use dem_core::law::LinearCoulomb;
        use dem_core::{Material, SceneBuilder, SphereSpec, Wall};
        use rand::Rng;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let m = Material::settle_benchmark();
        let mut b = SceneBuilder::new();
        let mid = b.material(m);
        let (r, a) = (1e-3, 1.96e-3);
        for i in 0..6 {
            for j in 0..6 {
                for k in 0..6 {
                    let jit: [f64; 3] = std::array::from_fn(|_| (rng.random::<f64>() - 0.5) * 0.03e-3);
                    let pos = [i as f64 * a + jit[0], j as f64 * a + jit[1], 0.99e-3 + k as f64 * a + jit[2]];
                    b.sphere(SphereSpec { pos_m: pos, vel_m_s: [0.0; 3], radius_m: r, material: mid });
                }
            }
        }
        b.wall(Wall::plane([0.0; 3], [0.0, 0.0, 1.0]));
        b.gravity_m_s2([0.0, 0.0, -9.81]).cundall_damping(0.0).dt_s(1e-6);
        let mut scene = b.build(LinearCoulomb::from_materials(&[m], 0.25)).unwrap();
        scene.step();
        let list = scene.contact_forces();
        let pdf = of_scene(&scene).unwrap();
        assert_eq!(pdf.contacts, list.len());
        let mean = list.iter().map(|c| norm(c.force_on_i_n())).sum::<f64>() / list.len() as f64;
        assert!((pdf.mean_force_n - mean).abs() <= 1e-12 * mean && mean > 0.0);
        assert_eq!(pdf.histogram.counts.iter().sum::<u64>() as usize, pdf.contacts);
        assert!(pdf.fit.r_squared.is_finite() && pdf.fit.pdf(1.0).is_finite());
        let with_walls = of_scene_with(&scene, &ForcePdfOptions { include_walls: true, ..Default::default() }).unwrap();
        assert_eq!(with_walls.contacts, list.len() + scene.wall_contact_forces().len());
        // A state without contacts is refused, not reported as a distribution.
        let mut lone = SceneBuilder::new();
        let lm = lone.material(m);
        lone.sphere(SphereSpec { pos_m: [0.0, 0.0, 0.01], vel_m_s: [0.0; 3], radius_m: r, material: lm })
            .dt_s(1e-6)
            .gravity_m_s2([0.0; 3])
            .cundall_damping(0.0);
        let mut lone = lone.build(LinearCoulomb::from_materials(&[m], 0.25)).unwrap();
        lone.step();
        assert!(of_scene(&lone).is_err());
    }

    #[test]
    fn normalisation_and_refusals() {
        let f = normalised_forces(&[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(f, vec![0.5, 1.0, 1.5]);
        assert!(normalised_forces(&[]).is_err());
        assert!(normalised_forces(&[0.0, 0.0]).is_err());
        assert!(normalised_forces(&[1.0, f64::NAN]).is_err());
        assert!(normalised_forces(&[1.0, -1.0]).is_err());
        let t = total_force_magnitudes(&[[3.0, 0.0, 0.0]], &[[0.0, 4.0, 0.0]]).unwrap();
        assert_eq!(t, vec![5.0]);
        assert!(total_force_magnitudes(&[[0.0; 3]], &[]).is_err());
        let h = histogram(&[0.5, 0.6], 4.0, 80).unwrap();
        assert!(fit_eq_5_15(&h).is_err());
    }
}
