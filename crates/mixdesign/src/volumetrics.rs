//! Superpave volumetrics of a compacted specimen.
//!
//! The standard equations, as in AASHTO R 35 (Superpave volumetric design) and the Asphalt Institute
//! MS-2 (7th ed.) / SP-2; each function names its source. Percentages: `pb_pct`, `pbe_pct` and P200 are
//! by total mix mass; `pba_pct` is by aggregate mass; VMA, VFA and Va are by volume of the compacted mix.
//! Specific gravities are relative to water at the test temperature (so the water density never enters).
//!
//! Refused with a [`MixDesignError`]: non-finite values, gravities outside [1, 5] (binder [0.8, 1.5]), percentages
//! outside their ranges, Gmb >= Gmm, a Gsb that makes VMA <= 0. Physically suspicious but computable results (negative
//! absorption, Gse < Gsb, VMA <= Va) are returned with a warning.

use crate::error::{in_range, MixDesignError};
use serde::{Deserialize, Serialize};
use units_and_materials::materials::{self, BlendWeights};

/// Bulk specific gravity of a compacted specimen by AASHTO T 166 (SSD): Gmb = A / (B - C),
/// A dry mass in air, B saturated-surface-dry mass in air, C mass in water (g).
pub fn gmb_t166(dry_mass_g: f64, ssd_mass_g: f64, mass_in_water_g: f64) -> Result<f64, MixDesignError> {
    let ctx = "AASHTO T 166";
    in_range("dry_mass_g", dry_mass_g, 0.0, 1e6, true, "(0, 1e6]", ctx)?;
    in_range("ssd_mass_g", ssd_mass_g, dry_mass_g, 1e6, false, "[dry_mass_g, 1e6]", ctx)?;
    in_range("mass_in_water_g", mass_in_water_g, 0.0, ssd_mass_g, false, "[0, ssd_mass_g)", ctx)?;
    if ssd_mass_g <= mass_in_water_g {
        return Err(MixDesignError::OutOfRange {
            field: "mass_in_water_g",
            value: mass_in_water_g,
            range: "[0, ssd_mass_g)",
            context: ctx.into(),
        });
    }
    Ok(dry_mass_g / (ssd_mass_g - mass_in_water_g))
}

/// Maximum specific gravity by AASHTO T 209 (bowl or flask): Gmm = A / (A + D - E), A dry sample mass,
/// D container filled with water, E container with sample and water (g).
pub fn gmm_t209(dry_mass_g: f64, container_water_g: f64, container_sample_water_g: f64) -> Result<f64, MixDesignError> {
    let ctx = "AASHTO T 209";
    in_range("dry_mass_g", dry_mass_g, 0.0, 1e6, true, "(0, 1e6]", ctx)?;
    in_range("container_water_g", container_water_g, 0.0, 1e6, true, "(0, 1e6]", ctx)?;
    in_range("container_sample_water_g", container_sample_water_g, 0.0, 1e7, true, "(0, 1e7]", ctx)?;
    let denom = dry_mass_g + container_water_g - container_sample_water_g;
    if denom <= 0.0 || denom >= dry_mass_g {
        return Err(MixDesignError::OutOfRange {
            field: "container_sample_water_g",
            value: container_sample_water_g,
            range: "(container_water_g, container_water_g + dry_mass_g)",
            context: ctx.into(),
        });
    }
    Ok(dry_mass_g / denom)
}

/// Combined bulk specific gravity of a blend (AASHTO R 35; MS-2): Gsb = sum P_i / sum (P_i / G_i), with
/// P_i the blend percentages by aggregate mass (they need not add up to 100: they are normalised, the convention
/// of [`units_and_materials::materials::blend_specific_gravity`], which computes it after the checks here).
pub fn blend_gsb(percents: &[f64], gravities: &[f64]) -> Result<f64, MixDesignError> {
    if percents.len() != gravities.len() {
        return Err(MixDesignError::LengthMismatch {
            what: "blend Gsb",
            left_name: "percents",
            left: percents.len(),
            right_name: "gravities",
            right: gravities.len(),
        });
    }
    if percents.is_empty() {
        return Err(MixDesignError::TooFewPoints { what: "blend Gsb".into(), needed: 1, found: 0 });
    }
    let mut sp = 0.0;
    for (i, (&p, &g)) in percents.iter().zip(gravities).enumerate() {
        let ctx = format!("blend component {i}");
        in_range("percent", p, 0.0, 100.0, false, "[0, 100]", &ctx)?;
        in_range("specific_gravity", g, 1.0, 5.0, false, "[1, 5]", &ctx)?;
        sp += p;
    }
    if sp <= 0.0 {
        return Err(MixDesignError::OutOfRange {
            field: "percents",
            value: sp,
            range: "sum > 0",
            context: "blend Gsb".into(),
        });
    }
    let parts = percents.iter().copied().zip(gravities.iter().copied());
    Ok(materials::blend_specific_gravity(parts, BlendWeights::Normalised))
}

/// Air voids (R 35; MS-2): Va = 100 (Gmm - Gmb) / Gmm (% of the compacted mix volume).
pub fn air_voids_pct(gmb: f64, gmm: f64) -> f64 {
    100.0 * (gmm - gmb) / gmm
}

/// Voids in the mineral aggregate (R 35; MS-2; dissertation Eq 4.4 with the printed `G_cb` read as
/// G_sb, ERRATA): VMA = 100 - Gmb Ps / Gsb, Ps = 100 - Pb (% by total mix).
pub fn vma_pct(gmb: f64, ps_pct: f64, gsb: f64) -> f64 {
    100.0 - gmb * ps_pct / gsb
}

/// Voids filled with asphalt (R 35; MS-2): VFA = 100 (VMA - Va) / VMA.
pub fn vfa_pct(vma_pct: f64, va_pct: f64) -> f64 {
    100.0 * (vma_pct - va_pct) / vma_pct
}

/// Effective specific gravity of the aggregate (R 35; MS-2; dissertation Eq 4.6):
/// Gse = (100 - Pb) / (100/Gmm - Pb/Gb).
pub fn gse(gmm: f64, pb_pct: f64, gb: f64) -> f64 {
    (100.0 - pb_pct) / (100.0 / gmm - pb_pct / gb)
}

/// Absorbed binder, % by aggregate mass (R 35; MS-2; dissertation Eq 4.6):
/// Pba = 100 Gb (Gse - Gsb) / (Gsb Gse).
pub fn pba_pct(gse: f64, gsb: f64, gb: f64) -> f64 {
    100.0 * gb * (gse - gsb) / (gsb * gse)
}

/// Effective binder, % by total mix (R 35; MS-2): Pbe = Pb - Pba Ps / 100.
pub fn pbe_pct(pb_pct: f64, pba_pct: f64, ps_pct: f64) -> f64 {
    pb_pct - pba_pct * ps_pct / 100.0
}

/// Maximum specific gravity at another binder content (R 35; MS-2), Gse held constant:
/// Gmm = 100 / (Ps/Gse + Pb/Gb).
pub fn gmm_at_binder(pb_pct: f64, gse: f64, gb: f64) -> Result<f64, MixDesignError> {
    in_range("pb_pct", pb_pct, 0.0, 100.0, false, "[0, 100)", "Gmm at another binder content")?;
    in_range("gse", gse, 1.0, 5.0, false, "[1, 5]", "Gmm at another binder content")?;
    in_range("gb", gb, 0.8, 1.5, false, "[0.8, 1.5]", "Gmm at another binder content")?;
    Ok(100.0 / ((100.0 - pb_pct) / gse + pb_pct / gb))
}

/// The measurements of one compacted specimen (or the average of replicates).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VolumetricInput {
    /// Bulk specific gravity of the compacted mix (T 166).
    pub gmb: f64,
    /// Maximum specific gravity of the loose mix (T 209).
    pub gmm: f64,
    /// Binder content, % by total mix.
    pub pb_pct: f64,
    /// Bulk specific gravity of the aggregate blend.
    pub gsb: f64,
    /// Binder specific gravity.
    pub gb: f64,
    /// Percent passing 0.075 mm of the aggregate blend (by aggregate mass, as MS-2 defines the dust
    /// proportion), when known.
    #[serde(default)]
    pub p200_pct: Option<f64>,
}

/// Volumetric properties of one specimen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Volumetrics {
    /// Air voids Va (%).
    pub va_pct: f64,
    /// Density in %Gmm (= 100 - Va).
    pub pct_gmm: f64,
    /// Voids in the mineral aggregate VMA (%).
    pub vma_pct: f64,
    /// Voids filled with asphalt VFA (%).
    pub vfa_pct: f64,
    /// Effective specific gravity of the aggregate.
    pub gse: f64,
    /// Absorbed binder, % by aggregate mass.
    pub pba_pct: f64,
    /// Effective binder, % by total mix.
    pub pbe_pct: f64,
    /// Aggregate content Ps = 100 - Pb, % by total mix.
    pub ps_pct: f64,
    /// Effective binder volume Vbe = VMA - Va (% of mix volume).
    pub vbe_pct: f64,
    /// Dust proportion DP = P0.075 / Pbe, when P0.075 was given.
    pub dust_proportion: Option<f64>,
    /// Physically suspicious results.
    pub warnings: Vec<String>,
}

impl VolumetricInput {
    /// Checks every field; names the failing one.
    pub fn validate(&self) -> Result<(), MixDesignError> {
        let ctx = "volumetric input";
        in_range("gmb", self.gmb, 1.0, 5.0, false, "[1, 5]", ctx)?;
        in_range("gmm", self.gmm, 1.0, 5.0, false, "[1, 5]", ctx)?;
        in_range("pb_pct", self.pb_pct, 0.0, 30.0, true, "(0, 30]", ctx)?;
        in_range("gsb", self.gsb, 1.0, 5.0, false, "[1, 5]", ctx)?;
        in_range("gb", self.gb, 0.8, 1.5, false, "[0.8, 1.5]", ctx)?;
        if let Some(p) = self.p200_pct {
            in_range("p200_pct", p, 0.0, 100.0, false, "[0, 100]", ctx)?;
        }
        if self.gmb >= self.gmm {
            return Err(MixDesignError::OutOfRange {
                field: "gmb",
                value: self.gmb,
                range: "[1, gmm)",
                context: ctx.into(),
            });
        }
        // VMA = 100 - Gmb Ps / Gsb must be positive: the aggregate cannot fill more than the specimen.
        if self.gmb * (100.0 - self.pb_pct) / self.gsb >= 100.0 {
            return Err(MixDesignError::OutOfRange {
                field: "gsb",
                value: self.gsb,
                range: "> Gmb Ps / 100 (otherwise VMA <= 0: the aggregate would fill more than the specimen)",
                context: ctx.into(),
            });
        }
        // 100/Gmm - Pb/Gb must be positive for Gse to exist.
        if 100.0 / self.gmm - self.pb_pct / self.gb <= 0.0 {
            return Err(MixDesignError::OutOfRange {
                field: "pb_pct",
                value: self.pb_pct,
                range: "(0, 100 Gb / Gmm) (otherwise Gse is undefined)",
                context: ctx.into(),
            });
        }
        Ok(())
    }

    /// Every volumetric property (the equations of the module's functions).
    pub fn compute(&self) -> Result<Volumetrics, MixDesignError> {
        self.validate()?;
        let ps = 100.0 - self.pb_pct;
        let va = air_voids_pct(self.gmb, self.gmm);
        let vma = vma_pct(self.gmb, ps, self.gsb);
        let vfa = vfa_pct(vma, va);
        let gse = gse(self.gmm, self.pb_pct, self.gb);
        let pba = pba_pct(gse, self.gsb, self.gb);
        let pbe = pbe_pct(self.pb_pct, pba, ps);
        let mut warnings = Vec::new();
        if pba < 0.0 {
            warnings.push(format!(
                "negative absorbed binder (Pba = {pba:.3} %): Gse {gse:.4} < Gsb {:.4}; check Gsb and Gmm",
                self.gsb
            ));
        }
        if vma <= va {
            warnings.push(format!("VMA ({vma:.2} %) <= Va ({va:.2} %): no room for effective binder; check Gsb"));
        }
        let dust = match self.p200_pct {
            Some(p) if pbe > 0.0 => Some(p / pbe),
            Some(_) => {
                warnings.push(format!("effective binder Pbe = {pbe:.3} % <= 0: dust proportion undefined"));
                None
            }
            None => None,
        };
        Ok(Volumetrics {
            va_pct: va,
            pct_gmm: 100.0 - va,
            vma_pct: vma,
            vfa_pct: vfa,
            gse,
            pba_pct: pba,
            pbe_pct: pbe,
            ps_pct: ps,
            vbe_pct: vma - va,
            dust_proportion: dust,
            warnings,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A worked specimen: Gmb 2.442, Gmm 2.535, Pb 5.3 %, Gsb 2.703, Gb 1.030, P200 5.9 %.
    ///
    /// By hand (each step to more digits than needed):
    /// * Ps = 100 - 5.3 = 94.7
    /// * Va = 100 (2.535 - 2.442) / 2.535 = 9.3 / 2.535 = 3.668639053254437
    /// * Gmb Ps = 2.442 x 94.7 = 231.2574; / 2.703 = 85.55582685904551; VMA = 14.44417314095449
    /// * VFA = 100 (14.44417314095449 - 3.668639053254437) / 14.44417314095449 = 74.60125257808973
    /// * 100/Gmm = 39.44773175542406; Pb/Gb = 5.145631067961165; difference 34.30210068746290;
    ///   Gse = 94.7 / 34.3021006874629 = 2.760763862914436
    /// * Pba = 100 x 1.030 x (2.760763862914436 - 2.703) / (2.703 x 2.760763862914436)
    ///   = 5.949678880187 / 7.462344721457 = 0.7972933578207458
    /// * Pbe = 5.3 - 0.7972933578207458 x 0.947 = 4.544963190143753
    /// * DP = 5.9 / 4.544963190143753 = 1.298140326591597
    #[test]
    fn worked_example_by_hand() {
        let v = VolumetricInput { gmb: 2.442, gmm: 2.535, pb_pct: 5.3, gsb: 2.703, gb: 1.030, p200_pct: Some(5.9) }
            .compute()
            .unwrap();
        let tol = 1e-9;
        assert!((v.va_pct - 3.668639053254437).abs() < tol);
        assert!((v.vma_pct - 14.44417314095449).abs() < tol);
        assert!((v.vfa_pct - 74.60125257808973).abs() < tol);
        assert!((v.gse - 2.760763862914436).abs() < tol);
        assert!((v.pba_pct - 0.7972933578207458).abs() < tol);
        assert!((v.pbe_pct - 4.544963190143753).abs() < tol);
        assert!((v.dust_proportion.unwrap() - 1.298140326591597).abs() < tol);
        assert!(v.warnings.is_empty());
        // Gmm at 6.0 % binder with the same Gse: 100 / (94.0/2.760763862914436 + 6.0/1.030).
        let g = gmm_at_binder(6.0, v.gse, 1.030).unwrap();
        let hand = 100.0 / (94.0 / 2.760763862914436 + 6.0 / 1.030);
        assert!((g - hand).abs() < tol);
        // Round trip: Gmm at the specimen's own binder content is the measured Gmm.
        assert!((gmm_at_binder(5.3, v.gse, 1.030).unwrap() - 2.535).abs() < 1e-12);
    }

    #[test]
    fn lab_test_forms() {
        // T 166: 4800 / (4820 - 2850) = 2.436548223350254.
        assert!((gmb_t166(4800.0, 4820.0, 2850.0).unwrap() - 2.436548223350254).abs() < 1e-12);
        // T 209: 1500 / (1500 + 7000 - 7908) = 1500/592 = 2.533783783783784.
        assert!((gmm_t209(1500.0, 7000.0, 7908.0).unwrap() - 2.533783783783784).abs() < 1e-12);
        // Blend: 50/50 of 2.681 and 2.442 is the harmonic mean 2.5559...
        let g = blend_gsb(&[50.0, 50.0], &[2.681, 2.442]).unwrap();
        assert!((g - 2.0 / (1.0 / 2.681 + 1.0 / 2.442)).abs() < 1e-14);
    }

    #[test]
    fn bad_input_names_the_field() {
        let ok = VolumetricInput { gmb: 2.442, gmm: 2.535, pb_pct: 5.3, gsb: 2.703, gb: 1.030, p200_pct: None };
        for (bad, field) in [
            (VolumetricInput { gmb: f64::NAN, ..ok.clone() }, "gmb"),
            (VolumetricInput { gmb: 2.6, ..ok.clone() }, "gmb"),
            (VolumetricInput { pb_pct: -1.0, ..ok.clone() }, "pb_pct"),
            (VolumetricInput { gb: 3.0, ..ok.clone() }, "gb"),
            (VolumetricInput { p200_pct: Some(120.0), ..ok.clone() }, "p200_pct"),
        ] {
            let e = bad.compute().unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
        assert!(gmb_t166(4800.0, 2000.0, 2850.0).is_err());
        assert!(gmm_t209(1500.0, 7000.0, 9000.0).is_err());
        assert!(blend_gsb(&[50.0], &[2.6, 2.7]).is_err());
        assert!(blend_gsb(&[0.0, 0.0], &[2.6, 2.7]).is_err());
        // Gse < Gsb is computed but flagged.
        let v = VolumetricInput { gsb: 2.9, ..ok }.compute().unwrap();
        assert!(v.warnings.iter().any(|w| w.contains("negative absorbed")));
    }

    /// A Gsb so low that the aggregate would fill more than the specimen (VMA <= 0) is refused by name.
    #[test]
    fn a_gsb_that_makes_vma_negative_is_refused() {
        let v = VolumetricInput { gmb: 2.442, gmm: 2.535, pb_pct: 5.3, gsb: 2.0, gb: 1.03, p200_pct: None };
        let e = v.compute().unwrap_err().to_string();
        assert!(e.contains("gsb") && e.contains("VMA"), "{e}");
    }
}
