//! Specimen preparation: the particles of a binary mixture or a gradation, and a non-overlapping
//! seeded cloud in a bin above the mould.
//!
//! * Binary (section 3.3): for a wanted total count `N` and fine mass fraction `m` (one density,
//!   so mass and volume fractions agree), the solid volume is `V = N / ((1-m)/v_c + m/v_f)`;
//!   the class counts are `round((1-m) V / v_c)` and `round(m V / v_f)`. The realised fine mass
//!   fraction after rounding is reported.
//! * Gradation (section 3.5): Eq 3.14 corrected (ERRATA: the particle volume of the fraction's mean
//!   diameter), through `gradation::particle_counts`, for the fractions above `cutoff_mm`, scaled
//!   so that the total is the wanted count, each count rounded.
//! * Cloud: random sequential addition, largest particles first, uniform in a cylinder of the
//!   mould's radius and of height `V / (A f_cloud)`; a uniform grid checks overlaps. Seeded
//!   (`Pcg64`): same seed, same cloud. Refused when a particle cannot be placed in 10^4 tries.

use crate::error::SgcError;
use crate::spec::SpecimenSpec;
use dem_core::math::V3;
use rand::{Rng, SeedableRng};
use std::collections::HashMap;
use std::f64::consts::PI;

/// The particles of a specimen (before placement).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ParticleSet {
    /// Radii, m, largest first.
    pub radii_m: Vec<f64>,
    /// Coarse flag per particle (for CN_c and the contact probabilities).
    pub is_coarse: Vec<bool>,
    /// Realised fine mass fraction, % (by volume = by mass at one density).
    pub fine_mass_percent: f64,
    /// Diameter of the coarse particles (binary) or the largest fraction (gradation), m.
    pub coarse_diameter_m: f64,
}

impl ParticleSet {
    /// Total solid volume, m3.
    pub fn solid_volume_m3(&self) -> f64 {
        self.radii_m.iter().map(|r| 4.0 / 3.0 * PI * r.powi(3)).sum()
    }
    /// Number of coarse particles.
    pub fn coarse_count(&self) -> usize {
        self.is_coarse.iter().filter(|&&c| c).count()
    }
}

/// The particles of `spec`.
pub fn particles(spec: &SpecimenSpec) -> Result<ParticleSet, SgcError> {
    match spec {
        SpecimenSpec::Binary { particles, coarse_diameter_mm, size_ratio, fine_mass_percent } => {
            let dc = coarse_diameter_mm * 1e-3;
            let df = dc * size_ratio;
            let (vc, vf) = (PI / 6.0 * dc.powi(3), PI / 6.0 * df.powi(3));
            let m = fine_mass_percent / 100.0;
            let v = *particles as f64 / ((1.0 - m) / vc + m / vf);
            let nc = ((1.0 - m) * v / vc).round() as usize;
            let nf = (m * v / vf).round() as usize;
            if nc + nf == 0 {
                return Err(SgcError::Data { what: "specimen", detail: "no particle after rounding".into() });
            }
            let mut radii_m = vec![0.5 * dc; nc];
            radii_m.resize(nc + nf, 0.5 * df);
            let mut is_coarse = vec![true; nc];
            is_coarse.resize(nc + nf, false);
            let vol_f = nf as f64 * vf;
            let realised = 100.0 * vol_f / (vol_f + nc as f64 * vc);
            Ok(ParticleSet { radii_m, is_coarse, fine_mass_percent: realised, coarse_diameter_m: dc })
        }
        SpecimenSpec::Gradation { particles, sieves_mm, percent_passing, cutoff_mm, coarse_threshold_mm } => {
            let g = gradation::Gradation::new(sieves_mm.clone(), percent_passing.clone())
                .map_err(|e| SgcError::Data { what: "specimen gradation", detail: e.to_string() })?;
            let unit = gradation::particle_counts(&g, 1.0, *cutoff_mm)
                .map_err(|e| SgcError::Data { what: "specimen gradation", detail: e.to_string() })?;
            let total: f64 = unit.iter().map(|f| f.count).sum();
            if total <= 0.0 || total.is_nan() {
                return Err(SgcError::Data {
                    what: "specimen gradation",
                    detail: format!("no material above the cut-off {cutoff_mm} mm"),
                });
            }
            let scale = *particles as f64 / total;
            let mut fr: Vec<(f64, usize)> =
                unit.iter().map(|f| (f.mean_diameter_mm * 1e-3, (f.count * scale).round() as usize)).collect();
            fr.sort_by(|a, b| b.0.total_cmp(&a.0));
            let mut radii_m = Vec::new();
            let mut is_coarse = Vec::new();
            let (mut vc, mut vf) = (0.0, 0.0);
            for (d, n) in fr {
                let coarse = d * 1e3 >= *coarse_threshold_mm;
                radii_m.resize(radii_m.len() + n, 0.5 * d);
                is_coarse.resize(is_coarse.len() + n, coarse);
                let v = n as f64 * PI / 6.0 * d.powi(3);
                if coarse {
                    vc += v;
                } else {
                    vf += v;
                }
            }
            if radii_m.is_empty() {
                return Err(SgcError::Data { what: "specimen gradation", detail: "no particle after rounding".into() });
            }
            let dmax = 2.0 * radii_m[0];
            Ok(ParticleSet { radii_m, is_coarse, fine_mass_percent: 100.0 * vf / (vc + vf), coarse_diameter_m: dmax })
        }
        SpecimenSpec::Sizes { diameters_mm, coarse_threshold_mm } => {
            let mut d: Vec<f64> = diameters_mm.clone();
            if d.is_empty() || d.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(SgcError::Data {
                    what: "specimen.diameters_mm",
                    detail: "every diameter must be finite and > 0".into(),
                });
            }
            d.sort_by(|a, b| b.total_cmp(a));
            let is_coarse: Vec<bool> = d.iter().map(|x| *x >= *coarse_threshold_mm).collect();
            let (mut vc, mut vf) = (0.0, 0.0);
            for (x, c) in d.iter().zip(&is_coarse) {
                if *c {
                    vc += x.powi(3);
                } else {
                    vf += x.powi(3);
                }
            }
            let radii_m = d.iter().map(|x| 0.5e-3 * x).collect();
            Ok(ParticleSet {
                radii_m,
                is_coarse,
                fine_mass_percent: 100.0 * vf / (vc + vf),
                coarse_diameter_m: 1e-3 * d[0],
            })
        }
    }
}

/// A non-overlapping cloud of the particles in a vertical cylinder of radius `radius_m`
/// (centred on the z axis) from `z = 0` up to `height_m`. Returns the centres in the order of
/// `set.radii_m`.
pub fn cloud(set: &ParticleSet, radius_m: f64, height_m: f64, seed: u64) -> Result<Vec<V3>, SgcError> {
    let r_max = set.radii_m.iter().cloned().fold(0.0, f64::max);
    if !(radius_m > r_max && height_m > 2.0 * r_max) {
        return Err(SgcError::Data {
            what: "cloud",
            detail: format!(
                "bin radius {radius_m} m / height {height_m} m too small for particles of radius {r_max} m"
            ),
        });
    }
    let cell = 2.0 * r_max;
    let key = |x: &V3| [(x[0] / cell).floor() as i64, (x[1] / cell).floor() as i64, (x[2] / cell).floor() as i64];
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut pos: Vec<V3> = Vec::with_capacity(set.radii_m.len());
    for (i, &r) in set.radii_m.iter().enumerate() {
        let rr = radius_m - r;
        let mut placed = None;
        for _ in 0..10_000 {
            // Uniform in the disc by the square root of a uniform radius.
            let rho = rr * rng.random::<f64>().sqrt();
            let phi = 2.0 * PI * rng.random::<f64>();
            let z = r + (height_m - 2.0 * r) * rng.random::<f64>();
            let x = [rho * phi.cos(), rho * phi.sin(), z];
            let k = key(&x);
            let mut ok = true;
            'search: for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if let Some(list) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                            for &j in list {
                                let d2: f64 = (0..3).map(|a| (pos[j][a] - x[a]).powi(2)).sum();
                                let reach = r + set.radii_m[j];
                                if d2 < reach * reach {
                                    ok = false;
                                    break 'search;
                                }
                            }
                        }
                    }
                }
            }
            if ok {
                placed = Some(x);
                break;
            }
        }
        let x = placed.ok_or_else(|| SgcError::Data {
            what: "cloud",
            detail: format!(
                "particle {i} (radius {r} m) could not be placed in 10^4 tries: lower preparation.cloud_solid_fraction"
            ),
        })?;
        grid.entry(key(&x)).or_default().push(i);
        pos.push(x);
    }
    Ok(pos)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_counts_follow_the_mass_fraction() {
        let s =
            SpecimenSpec::Binary { particles: 1000, coarse_diameter_mm: 2.0, size_ratio: 0.5, fine_mass_percent: 30.0 };
        let p = particles(&s).unwrap();
        let n = p.radii_m.len();
        assert!((n as i64 - 1000).abs() <= 1);
        assert!((p.fine_mass_percent - 30.0).abs() < 0.5, "{}", p.fine_mass_percent);
        // 30 % fines by mass at sr 0.5: N_f / N_c = 8 * 0.3 / 0.7.
        let nc = p.coarse_count();
        assert!(((n - nc) as f64 / nc as f64 - 8.0 * 0.3 / 0.7).abs() < 0.05);
        let all_coarse = particles(&SpecimenSpec::Binary {
            particles: 10,
            coarse_diameter_mm: 2.0,
            size_ratio: 0.1,
            fine_mass_percent: 0.0,
        })
        .unwrap();
        assert_eq!(all_coarse.coarse_count(), 10);
        let all_fine = particles(&SpecimenSpec::Binary {
            particles: 10,
            coarse_diameter_mm: 2.0,
            size_ratio: 0.1,
            fine_mass_percent: 100.0,
        })
        .unwrap();
        assert_eq!(all_fine.coarse_count(), 0);
        assert_eq!(all_fine.fine_mass_percent, 100.0);
    }

    #[test]
    fn gradation_counts_and_cutoff() {
        let s = SpecimenSpec::Gradation {
            particles: 500,
            sieves_mm: vec![12.5, 9.5, 4.75, 2.36, 1.18],
            percent_passing: vec![100.0, 90.0, 40.0, 10.0, 0.0],
            cutoff_mm: 2.36,
            coarse_threshold_mm: 4.0,
        };
        let p = particles(&s).unwrap();
        assert!((p.radii_m.len() as i64 - 500).abs() <= 2);
        assert!(p.radii_m.windows(2).all(|w| w[0] >= w[1]));
        assert!((p.coarse_diameter_m - 0.011).abs() < 1e-12);
        let none = SpecimenSpec::Gradation {
            particles: 500,
            sieves_mm: vec![12.5, 9.5, 4.75],
            percent_passing: vec![100.0, 90.0, 40.0],
            cutoff_mm: 20.0,
            coarse_threshold_mm: 4.0,
        };
        assert!(particles(&none).is_err());
    }

    #[test]
    fn cloud_is_seeded_and_free_of_overlap() {
        let s =
            SpecimenSpec::Binary { particles: 400, coarse_diameter_mm: 2.0, size_ratio: 0.5, fine_mass_percent: 50.0 };
        let p = particles(&s).unwrap();
        let v = p.solid_volume_m3();
        let (r, h) = (0.008, v / (PI * 0.008 * 0.008 * 0.2));
        let a = cloud(&p, r, h, 3).unwrap();
        let b = cloud(&p, r, h, 3).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, cloud(&p, r, h, 4).unwrap());
        for i in 0..a.len() {
            let rho = (a[i][0].powi(2) + a[i][1].powi(2)).sqrt();
            assert!(rho + p.radii_m[i] <= r + 1e-15 && a[i][2] >= p.radii_m[i] && a[i][2] <= h - p.radii_m[i] + 1e-15);
            for j in 0..i {
                let d: f64 = (0..3).map(|k| (a[i][k] - a[j][k]).powi(2)).sum::<f64>().sqrt();
                assert!(d >= p.radii_m[i] + p.radii_m[j]);
            }
        }
        assert!(cloud(&p, 0.0005, h, 1).is_err());
    }
}
