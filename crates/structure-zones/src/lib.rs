//! # structure-zones
//!
//! The binary aggregate-structure model of chapter 3 of the dissertation: for a coarse and a fine
//! material with void ratios `e_c`, `e_f`, a size ratio `sr = D_f / D_c` and bulk specific
//! gravities `G_c`, `G_f`, the fine fractions that separate the structure zones.
//!
//! | quantity | equation | source |
//! |---|---|---|
//! | coarse coordination number | `CN_c = 15.75 - 10.74 e_c` | Eq 3.6 (Ueda et al. 2011) |
//! | size ratio function | `SRF = (0.3087 sr - 0.0207) CN_c` | the "average" line of Fig 3.4, printed under Eq 4.2 |
//! | VFF at CDT | `100 (e_c - SRF) / (1 + e_c + e_f - SRF)` | Eq 3.5 (heading "CMT" is CDT) |
//! | VFF at DFT(k) | `100 [(1+e_c)(1+k sr)^3 - 1] / [(1+e_c)(1+k sr)^3 + e_f]` | Eq 3.10 (ERRATA: Eq 3.9b reads `Vs_c [(1+e_c)(1+k sr)^3 - 1]`) |
//! | MFF | `100 G_f X / (G_c (1 + e_f) + G_f X)`, X the numerator above | Eqs 3.11a/b = 4.1/4.2 |
//!
//! Zones by the mass of fine fraction (section 3.4): CP `[0, CDT]`, CDP `(CDT, DFT(1)]`, FDP
//! `(DFT(1), DFT(2)]`, FP `(DFT(2), 100]`. The inverse ([`BinaryBlend::k_at`]) gives the k of
//! Eq 3.11b that a fine fraction corresponds to; [`BinaryBlend::mff_dft_pct`] gives the fine
//! fraction for any `k >= 0` (chapter 4 uses 0.15, 0.3, 0.6).
//!
//! Multi-sized stockpiles enter through representative sizes (section 3.5): the RRSB size
//! parameter (63.2 % passing) of each stockpile ([`StockpilePair`]).
//!
//! ## Validity and what it refuses
//! * Where the CDT numerator `e_c - SRF` is negative (large size ratios: SRF exceeds e_c near
//!   sr >= 0.5 for CN_c ~ 9) the CDT has no meaning: [`ZonesError::CdtNumeratorNegative`].
//! * The SRF line crosses zero at sr = 0.0671; below it the fitted line would give a negative air
//!   volume. By default SRF is clamped to its physical limit 0 (fines fill every void as sr -> 0)
//!   and the report says so; [`SrfPolicy::Refuse`] makes it an error.
//! * Size ratios outside (0, 1), void ratios <= 0, specific gravities <= 0, NaN anywhere.
//! * The chapter says the model is meaningful for sr < 0.25 (DEM check); it computes above that.
//!
//! ## Accuracy
//! Closed-form expressions, exact to rounding. Against the dissertation: Table 3.2 CDT and DFT(1)
//! within 2 points with one fitted pair of void ratios; Table 4.2 within 2 points after the
//! documented column fixes; Table 3.2 DFT(2) does not follow from the text (see
//! `docs/REPRODUCTION.md`).
//!
//! # Example
//! ```
//! use structure_zones::{BinaryBlend, Zone};
//! let b = BinaryBlend::new(0.69, 0.42, 7.361f64.recip() * 1.056)?.with_specific_gravities(2.556, 2.612)?;
//! let t = b.thresholds()?;
//! assert!(t.mff_cdt_pct < t.mff_dft_k1_pct && t.mff_dft_k1_pct < t.mff_dft_k2_pct);
//! assert_eq!(b.zone(t.mff_cdt_pct + 1.0)?, Zone::CoarseDensePack);
//! # Ok::<(), structure_zones::ZonesError>(())
//! ```
#![warn(missing_docs)]

pub mod calibrate;

use serde::{Deserialize, Serialize};
use thiserror::Error;
use units_and_materials::materials::{self, BlendWeights};

/// Errors of the structure-zone model; each names the quantity and its value.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ZonesError {
    /// A quantity is NaN or infinite.
    #[error("{field} must be a finite number, got {value}")]
    NotFinite {
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// A quantity outside its admissible range.
    #[error("{field} must be in {range}, got {value}")]
    OutOfRange {
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
        /// The admissible range in words.
        range: &'static str,
    },
    /// The CDT numerator `e_c - SRF(sr)` is negative: the size ratio is too large for the model.
    #[error(
        "the CDT is undefined at size ratio {size_ratio}: SRF = {srf:.4} exceeds the coarse void ratio \
         {coarse_void_ratio} (e_c - SRF < 0); the model of chapter 3 holds for small size ratios (sr < 0.25 per its \
         DEM check)"
    )]
    CdtNumeratorNegative {
        /// The size ratio D_f / D_c.
        size_ratio: f64,
        /// The size ratio function value.
        srf: f64,
        /// The coarse void ratio.
        coarse_void_ratio: f64,
    },
    /// SRF < 0 below sr = 0.0671 and the policy refuses to clamp it.
    #[error("SRF = {srf:.4} < 0 at size ratio {size_ratio} (the Fig 3.4 line is fitted above sr = 0.0671)")]
    SrfNegative {
        /// The size ratio.
        size_ratio: f64,
        /// The unclamped SRF.
        srf: f64,
    },
    /// A fine fraction below the k = 0 dense-fine threshold has no k.
    #[error("mass of fine fraction {mff_pct} % is below DFT(k=0) = {mff_k0_pct:.3} %: no k >= 0 puts the blend there")]
    BelowDftK0 {
        /// The fine fraction asked.
        mff_pct: f64,
        /// DFT(k=0).
        mff_k0_pct: f64,
    },
    /// A calibration did not converge or had no data.
    #[error("calibration failed: {why}")]
    Calibration {
        /// Why.
        why: String,
    },
}

fn finite(field: &'static str, v: f64) -> Result<f64, ZonesError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ZonesError::NotFinite { field, value: v })
    }
}

fn positive(field: &'static str, v: f64) -> Result<f64, ZonesError> {
    finite(field, v)?;
    if v <= 0.0 {
        return Err(ZonesError::OutOfRange { field, value: v, range: "(0, inf)" });
    }
    Ok(v)
}

/// Coarse coordination number from the coarse void ratio, `CN_c = 15.75 - 10.74 e_c` (Eq 3.6;
/// Ueda et al. 2011). It is negative above e_c = 1.466, where the correlation has no meaning.
pub fn coarse_coordination_number(coarse_void_ratio: f64) -> f64 {
    15.75 - 10.74 * coarse_void_ratio
}

/// The size ratio function `SRF(sr) = (0.3087 sr - 0.0207) CN_c` (Fig 3.4's average line, the
/// only one printed: under Eq 4.2). Unclamped.
pub fn size_ratio_function(size_ratio: f64, coarse_cn: f64) -> f64 {
    (0.3087 * size_ratio - 0.0207) * coarse_cn
}

/// Size ratio at which the SRF line crosses zero.
pub const SRF_ZERO_SIZE_RATIO: f64 = 0.0207 / 0.3087;

/// What to do with the negative SRF of the fitted line below [`SRF_ZERO_SIZE_RATIO`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum SrfPolicy {
    /// Use the physical limit SRF = 0 (fines fill every void as sr -> 0) and flag it. Default.
    #[default]
    ClampToZero,
    /// Refuse with [`ZonesError::SrfNegative`].
    Refuse,
}

/// The four structure zones of section 3.4.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Zone {
    /// CP: stone-on-stone coarse skeleton, fines fill its voids (MFF <= CDT).
    CoarsePack,
    /// CDP: coarse and fine share the skeleton, coarse dominant (CDT < MFF <= DFT(1)).
    CoarseDensePack,
    /// FDP: fine dominant transition (DFT(1) < MFF <= DFT(2)).
    FineDensePack,
    /// FP: coarse particles float in the fines (MFF > DFT(2)).
    FinePack,
}

impl Zone {
    /// The dissertation's abbreviation.
    pub fn abbreviation(&self) -> &'static str {
        match self {
            Zone::CoarsePack => "CP",
            Zone::CoarseDensePack => "CDP",
            Zone::FineDensePack => "FDP",
            Zone::FinePack => "FP",
        }
    }
}

impl std::fmt::Display for Zone {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.abbreviation())
    }
}

/// A coarse/fine binary blend.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BinaryBlend {
    /// Void ratio of the coarse material alone, e_c = V_void / V_solid (Eq 3.1).
    pub coarse_void_ratio: f64,
    /// Void ratio of the fine material alone, e_f.
    pub fine_void_ratio: f64,
    /// Size ratio sr = D_f / D_c of the representative sizes, in (0, 1).
    pub size_ratio: f64,
    /// Bulk specific gravity of the coarse material G_sbc.
    pub gsb_coarse: f64,
    /// Bulk specific gravity of the fine material G_sbf.
    pub gsb_fine: f64,
    /// Policy for SRF < 0.
    pub srf_policy: SrfPolicy,
}

/// Thresholds of one blend.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Thresholds {
    /// Coarse coordination number CN_c (Eq 3.6).
    pub coarse_cn: f64,
    /// SRF used (after the policy).
    pub srf: f64,
    /// Whether SRF was clamped to 0.
    pub srf_clamped: bool,
    /// VFF at CDT (%), Eq 3.5.
    pub vff_cdt_pct: f64,
    /// MFF at CDT (%), Eq 3.11a.
    pub mff_cdt_pct: f64,
    /// VFF at DFT(k=1) (%), Eq 3.10.
    pub vff_dft_k1_pct: f64,
    /// MFF at DFT(k=1) (%), Eq 3.11b.
    pub mff_dft_k1_pct: f64,
    /// VFF at DFT(k=2) (%).
    pub vff_dft_k2_pct: f64,
    /// MFF at DFT(k=2) (%).
    pub mff_dft_k2_pct: f64,
}

impl BinaryBlend {
    /// A blend with equal specific gravities (then MFF = VFF).
    pub fn new(coarse_void_ratio: f64, fine_void_ratio: f64, size_ratio: f64) -> Result<Self, ZonesError> {
        positive("coarse_void_ratio", coarse_void_ratio)?;
        positive("fine_void_ratio", fine_void_ratio)?;
        positive("size_ratio", size_ratio)?;
        if coarse_coordination_number(coarse_void_ratio) <= 0.0 {
            return Err(ZonesError::OutOfRange {
                field: "coarse_void_ratio",
                value: coarse_void_ratio,
                range: "(0, 1.4665): Eq 3.6 gives CN_c = 15.75 - 10.74 e_c <= 0 above 15.75 / 10.74",
            });
        }
        if size_ratio >= 1.0 {
            return Err(ZonesError::OutOfRange { field: "size_ratio", value: size_ratio, range: "(0, 1): D_f < D_c" });
        }
        Ok(BinaryBlend {
            coarse_void_ratio,
            fine_void_ratio,
            size_ratio,
            gsb_coarse: 1.0,
            gsb_fine: 1.0,
            srf_policy: SrfPolicy::ClampToZero,
        })
    }

    /// Sets the bulk specific gravities, each in [1, 5] (the bounds of the volumetrics; aggregates lie near
    /// 2.4-3.2, so a value such as 27 is a typo, not a material).
    pub fn with_specific_gravities(mut self, gsb_coarse: f64, gsb_fine: f64) -> Result<Self, ZonesError> {
        for (field, v) in [("gsb_coarse", gsb_coarse), ("gsb_fine", gsb_fine)] {
            finite(field, v)?;
            if !(1.0..=5.0).contains(&v) {
                return Err(ZonesError::OutOfRange { field, value: v, range: "[1, 5]" });
            }
        }
        self.gsb_coarse = gsb_coarse;
        self.gsb_fine = gsb_fine;
        Ok(self)
    }

    /// Sets the SRF policy.
    pub fn with_srf_policy(mut self, p: SrfPolicy) -> Self {
        self.srf_policy = p;
        self
    }

    /// CN_c of the coarse material (Eq 3.6).
    pub fn coarse_cn(&self) -> f64 {
        coarse_coordination_number(self.coarse_void_ratio)
    }

    /// SRF after the policy, and whether it was clamped.
    pub fn srf(&self) -> Result<(f64, bool), ZonesError> {
        let s = size_ratio_function(self.size_ratio, self.coarse_cn());
        if s < 0.0 {
            return match self.srf_policy {
                SrfPolicy::ClampToZero => Ok((0.0, true)),
                SrfPolicy::Refuse => Err(ZonesError::SrfNegative { size_ratio: self.size_ratio, srf: s }),
            };
        }
        Ok((s, false))
    }

    fn vff(&self, x: f64) -> f64 {
        100.0 * x / (1.0 + self.fine_void_ratio + x)
    }

    fn mff(&self, x: f64) -> f64 {
        100.0 * self.gsb_fine * x / (self.gsb_coarse * (1.0 + self.fine_void_ratio) + self.gsb_fine * x)
    }

    /// The numerator X of the CDT, `e_c - SRF`, or the error where it is negative.
    fn x_cdt(&self) -> Result<f64, ZonesError> {
        let (srf, _) = self.srf()?;
        let x = self.coarse_void_ratio - srf;
        if x < 0.0 {
            return Err(ZonesError::CdtNumeratorNegative {
                size_ratio: self.size_ratio,
                srf,
                coarse_void_ratio: self.coarse_void_ratio,
            });
        }
        Ok(x)
    }

    fn x_dft(&self, k: f64) -> Result<f64, ZonesError> {
        finite("k", k)?;
        if k < 0.0 {
            return Err(ZonesError::OutOfRange { field: "k", value: k, range: "[0, inf)" });
        }
        Ok((1.0 + self.coarse_void_ratio) * (1.0 + k * self.size_ratio).powi(3) - 1.0)
    }

    /// Volume of fine fraction at the CDT (%), Eq 3.5.
    pub fn vff_cdt_pct(&self) -> Result<f64, ZonesError> {
        Ok(self.vff(self.x_cdt()?))
    }

    /// Mass of fine fraction at the CDT (%), Eq 3.11a.
    pub fn mff_cdt_pct(&self) -> Result<f64, ZonesError> {
        Ok(self.mff(self.x_cdt()?))
    }

    /// Volume of fine fraction at DFT(k) (%), Eq 3.10, any k >= 0.
    pub fn vff_dft_pct(&self, k: f64) -> Result<f64, ZonesError> {
        Ok(self.vff(self.x_dft(k)?))
    }

    /// Mass of fine fraction at DFT(k) (%), Eq 3.11b, any k >= 0.
    pub fn mff_dft_pct(&self, k: f64) -> Result<f64, ZonesError> {
        Ok(self.mff(self.x_dft(k)?))
    }

    /// CDT, DFT(1) and DFT(2).
    pub fn thresholds(&self) -> Result<Thresholds, ZonesError> {
        let (srf, srf_clamped) = self.srf()?;
        Ok(Thresholds {
            coarse_cn: self.coarse_cn(),
            srf,
            srf_clamped,
            vff_cdt_pct: self.vff_cdt_pct()?,
            mff_cdt_pct: self.mff_cdt_pct()?,
            vff_dft_k1_pct: self.vff_dft_pct(1.0)?,
            mff_dft_k1_pct: self.mff_dft_pct(1.0)?,
            vff_dft_k2_pct: self.vff_dft_pct(2.0)?,
            mff_dft_k2_pct: self.mff_dft_pct(2.0)?,
        })
    }

    /// The zone of a blend with `mff_pct` % fine by mass.
    pub fn zone(&self, mff_pct: f64) -> Result<Zone, ZonesError> {
        check_pct("mff_pct", mff_pct)?;
        let t = self.thresholds()?;
        Ok(if mff_pct <= t.mff_cdt_pct {
            Zone::CoarsePack
        } else if mff_pct <= t.mff_dft_k1_pct {
            Zone::CoarseDensePack
        } else if mff_pct <= t.mff_dft_k2_pct {
            Zone::FineDensePack
        } else {
            Zone::FinePack
        })
    }

    /// The range of fine fraction (% by mass, lower exclusive except for CP) of a zone.
    pub fn mff_range_pct(&self, zone: Zone) -> Result<(f64, f64), ZonesError> {
        let t = self.thresholds()?;
        Ok(match zone {
            Zone::CoarsePack => (0.0, t.mff_cdt_pct),
            Zone::CoarseDensePack => (t.mff_cdt_pct, t.mff_dft_k1_pct),
            Zone::FineDensePack => (t.mff_dft_k1_pct, t.mff_dft_k2_pct),
            Zone::FinePack => (t.mff_dft_k2_pct, 100.0),
        })
    }

    /// The inverse of Eq 3.11b: the k at which `mff_pct` is the dense-fine threshold,
    /// `k = ((1 + X)/(1 + e_c))^(1/3) - 1) / sr` with `X = MFF G_c (1+e_f) / (G_f (100 - MFF))`.
    pub fn k_at(&self, mff_pct: f64) -> Result<f64, ZonesError> {
        check_pct("mff_pct", mff_pct)?;
        if mff_pct >= 100.0 {
            return Err(ZonesError::OutOfRange { field: "mff_pct", value: mff_pct, range: "[0, 100)" });
        }
        let x = mff_pct * self.gsb_coarse * (1.0 + self.fine_void_ratio) / (self.gsb_fine * (100.0 - mff_pct));
        let k = (((1.0 + x) / (1.0 + self.coarse_void_ratio)).cbrt() - 1.0) / self.size_ratio;
        if k < 0.0 {
            return Err(ZonesError::BelowDftK0 { mff_pct, mff_k0_pct: self.mff_dft_pct(0.0)? });
        }
        Ok(k)
    }

    /// Packing density (solid fraction) of the blend in the size-ratio -> 0 limit (Furnas lines:
    /// fines filling the coarse voids, or coarse immersed in the fines), at `mff_pct` % fine.
    /// The chapter's model defines thresholds, not a density curve; this is the reference curve
    /// drawn under them (Fig 3.12).
    pub fn limit_packing_density(&self, mff_pct: f64) -> Result<f64, ZonesError> {
        check_pct("mff_pct", mff_pct)?;
        let m = mff_pct / 100.0;
        // Solid volumes per unit mass.
        let vc = (1.0 - m) / self.gsb_coarse;
        let vf = m / self.gsb_fine;
        let total = vc + vf;
        let (xc, xf) = (vc / total, vf / total);
        let v = (xc * (1.0 + self.coarse_void_ratio)).max(xc + xf * (1.0 + self.fine_void_ratio));
        Ok(1.0 / v)
    }
}

fn check_pct(field: &'static str, v: f64) -> Result<f64, ZonesError> {
    finite(field, v)?;
    if !(0.0..=100.0).contains(&v) {
        return Err(ZonesError::OutOfRange { field, value: v, range: "[0, 100]" });
    }
    Ok(v)
}

/// Two stockpiles through their representative sizes (section 3.5): the RRSB size parameter
/// `s_rp` (63.2 % passing; Eq 3.13 corrected to `P = 100 [1 - exp(-(s/s_rp)^n)]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StockpilePair {
    /// Representative size of the coarse stockpile (mm).
    pub coarse_representative_mm: f64,
    /// Representative size of the fine stockpile (mm).
    pub fine_representative_mm: f64,
}

impl StockpilePair {
    /// The size ratio D_f / D_c.
    pub fn size_ratio(&self) -> Result<f64, ZonesError> {
        let c = positive("coarse_representative_mm", self.coarse_representative_mm)?;
        let f = positive("fine_representative_mm", self.fine_representative_mm)?;
        if f >= c {
            return Err(ZonesError::OutOfRange {
                field: "fine_representative_mm",
                value: f,
                range: "(0, coarse_representative_mm)",
            });
        }
        Ok(f / c)
    }

    /// The binary blend of the pair.
    pub fn blend(&self, coarse_void_ratio: f64, fine_void_ratio: f64) -> Result<BinaryBlend, ZonesError> {
        BinaryBlend::new(coarse_void_ratio, fine_void_ratio, self.size_ratio()?)
    }
}

/// Harmonic (mass-weighted) mean specific gravity of a blend of stockpiles: `1 / sum(w_i / G_i)`,
/// `parts` being `(mass fraction w_i, specific gravity G_i)` with the fractions summing to 1 within 1e-6 and taken
/// as given, not normalised (e.g. 50/50 limestone and slag of Table 4.1: 2.556). The mass-fraction convention
/// ([`BlendWeights::UnitSum`]) of [`units_and_materials::materials::blend_specific_gravity`], which computes it.
pub fn blend_specific_gravity(parts: &[(f64, f64)]) -> Result<f64, ZonesError> {
    let mut wsum = 0.0;
    for &(w, g) in parts {
        finite("mass fraction", w)?;
        if w < 0.0 {
            return Err(ZonesError::OutOfRange { field: "mass fraction", value: w, range: "[0, 1]" });
        }
        positive("specific gravity", g)?;
        wsum += w;
    }
    if (wsum - 1.0).abs() > 1e-6 {
        return Err(ZonesError::OutOfRange { field: "sum of mass fractions", value: wsum, range: "1 within 1e-6" });
    }
    Ok(materials::blend_specific_gravity(parts.iter().copied(), BlendWeights::UnitSum))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    #[test]
    fn equations_by_hand() {
        let b = BinaryBlend::new(0.6, 0.5, 0.2).unwrap();
        let cn = 15.75 - 10.74 * 0.6;
        let srf = (0.3087 * 0.2 - 0.0207) * cn;
        assert_abs_diff_eq!(b.vff_cdt_pct().unwrap(), 100.0 * (0.6 - srf) / (1.0 + 0.6 + 0.5 - srf), epsilon = 1e-12);
        let x = 1.6 * 1.2f64.powi(3) - 1.0;
        assert_abs_diff_eq!(b.vff_dft_pct(1.0).unwrap(), 100.0 * x / (1.6 * 1.2f64.powi(3) + 0.5), epsilon = 1e-12);
        // Equal gravities: MFF = VFF.
        assert_abs_diff_eq!(b.mff_dft_pct(1.0).unwrap(), b.vff_dft_pct(1.0).unwrap(), epsilon = 1e-12);
        let g = b.with_specific_gravities(2.7, 2.5).unwrap();
        // A gravity outside [1, 5] (a typo such as 27) is refused by name.
        assert!(b.with_specific_gravities(27.0, 2.5).unwrap_err().to_string().contains("gsb_coarse"));
        assert!(b.with_specific_gravities(2.7, 0.5).unwrap_err().to_string().contains("gsb_fine"));
        let m = 100.0 * 2.5 * x / (2.7 * 1.5 + 2.5 * x);
        assert_abs_diff_eq!(g.mff_dft_pct(1.0).unwrap(), m, epsilon = 1e-12);
    }

    #[test]
    fn zones_and_inverse() {
        let b = BinaryBlend::new(0.69, 0.42, 0.1435).unwrap().with_specific_gravities(2.556, 2.612).unwrap();
        let t = b.thresholds().unwrap();
        assert_eq!(b.zone(0.0).unwrap(), Zone::CoarsePack);
        assert_eq!(b.zone(t.mff_cdt_pct).unwrap(), Zone::CoarsePack);
        assert_eq!(b.zone(0.5 * (t.mff_cdt_pct + t.mff_dft_k1_pct)).unwrap(), Zone::CoarseDensePack);
        assert_eq!(b.zone(0.5 * (t.mff_dft_k1_pct + t.mff_dft_k2_pct)).unwrap(), Zone::FineDensePack);
        assert_eq!(b.zone(100.0).unwrap(), Zone::FinePack);
        for k in [0.0, 0.15, 0.3, 0.6, 1.0, 2.0, 5.0] {
            assert_abs_diff_eq!(b.k_at(b.mff_dft_pct(k).unwrap()).unwrap(), k, epsilon = 1e-10);
        }
        assert!(matches!(b.k_at(t.mff_cdt_pct), Err(ZonesError::BelowDftK0 { .. })));
        let (lo, hi) = b.mff_range_pct(Zone::FineDensePack).unwrap();
        assert_eq!((lo, hi), (t.mff_dft_k1_pct, t.mff_dft_k2_pct));
        assert_eq!(Zone::FineDensePack.to_string(), "FDP");
    }

    /// Extreme size ratios: 0.01 clamps SRF to its limit 0 (or refuses); 0.999 has no CDT.
    #[test]
    fn extreme_size_ratios() {
        let b = BinaryBlend::new(0.7, 0.5, 0.01).unwrap();
        let t = b.thresholds().unwrap();
        assert!(t.srf_clamped && t.srf == 0.0);
        // sr -> 0 with SRF = 0: the CDT is the fines exactly filling the voids, VFF = e_c / (1 + e_c + e_f).
        assert_abs_diff_eq!(t.vff_cdt_pct, 100.0 * 0.7 / 2.2, epsilon = 1e-12);
        assert!(t.mff_dft_k2_pct.is_finite());
        let r = b.with_srf_policy(SrfPolicy::Refuse);
        assert!(matches!(r.thresholds(), Err(ZonesError::SrfNegative { .. })));
        let b = BinaryBlend::new(0.6, 0.5, 0.999).unwrap();
        match b.mff_cdt_pct() {
            Err(ZonesError::CdtNumeratorNegative { srf, .. }) => assert!(srf > 0.6),
            other => panic!("{other:?}"),
        }
        // DFT alone is still defined there.
        assert!(b.mff_dft_pct(1.0).unwrap() < 100.0);
        assert!(BinaryBlend::new(0.6, 0.5, 1.0).is_err());
        assert!(BinaryBlend::new(f64::NAN, 0.5, 0.2).is_err());
        assert!(BinaryBlend::new(0.6, -0.5, 0.2).is_err());
        assert!(BinaryBlend::new(0.6, 0.5, 0.2).unwrap().zone(101.0).is_err());
        assert!(BinaryBlend::new(0.6, 0.5, 0.2).unwrap().mff_dft_pct(-1.0).is_err());
    }

    #[test]
    fn representative_sizes_and_gravity() {
        let p = StockpilePair { coarse_representative_mm: 6.54, fine_representative_mm: 1.11 };
        assert_abs_diff_eq!(p.size_ratio().unwrap(), 1.11 / 6.54, epsilon = 1e-15);
        assert!(StockpilePair { coarse_representative_mm: 1.0, fine_representative_mm: 2.0 }.size_ratio().is_err());
        assert_abs_diff_eq!(blend_specific_gravity(&[(0.5, 2.681), (0.5, 2.442)]).unwrap(), 2.556, epsilon = 5e-4);
        assert!(blend_specific_gravity(&[(0.5, 2.681)]).is_err());
    }

    proptest! {
        /// CDT <= DFT(1) <= DFT(2) <= 100 wherever the CDT is defined, and MFF rises with k.
        #[test]
        fn thresholds_ordered(
            ec in 0.2f64..1.4,
            ef in 0.2f64..1.4,
            sr in 0.001f64..0.999,
            gc in 2.0f64..3.2,
            gf in 2.0f64..3.2,
        ) {
            let b = BinaryBlend::new(ec, ef, sr).unwrap().with_specific_gravities(gc, gf).unwrap();
            match b.thresholds() {
                Ok(t) => {
                    prop_assert!(0.0 <= t.mff_cdt_pct && t.mff_cdt_pct <= t.mff_dft_k1_pct);
                    prop_assert!(t.mff_dft_k1_pct <= t.mff_dft_k2_pct && t.mff_dft_k2_pct < 100.0);
                    let p = b.limit_packing_density(t.mff_cdt_pct).unwrap();
                    prop_assert!(p > 0.0 && p < 1.0);
                }
                Err(ZonesError::CdtNumeratorNegative { srf, .. }) => prop_assert!(srf > ec),
                Err(e) => prop_assert!(false, "{e}"),
            }
        }
    }

    /// Eq 3.6 turns negative above e_c = 15.75 / 10.74: such a coarse void ratio is refused by name, not
    /// carried into a negative coordination number (and an SRF clamped for the wrong reason).
    #[test]
    fn a_coarse_void_ratio_with_no_coordination_is_refused() {
        for ec in [1.5, 5.0] {
            let e = BinaryBlend::new(ec, 0.6, 0.1).unwrap_err().to_string();
            assert!(e.contains("coarse_void_ratio") && e.contains("CN_c"), "{e}");
        }
        assert!(BinaryBlend::new(1.46, 0.6, 0.1).unwrap().coarse_cn() > 0.0);
    }
}

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
