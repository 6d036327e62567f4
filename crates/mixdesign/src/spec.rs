//! Superpave specification checks as data (AASHTO M 323 criteria, R 35 gyration levels).
//!
//! The numbers are not constants of the code: [`SpecData::default`] parses the embedded
//! `data/superpave_m323_r35.toml` (its comments give the source of every value and how sure it is), and a
//! user or agency passes its own file with [`SpecData::from_toml_str`]. Every check in a [`SpecReport`]
//! carries its value, limits, pass/fail and margin (distance to the nearest limit, positive inside).

use crate::error::{in_range, MixDesignError};
use crate::volumetrics::Volumetrics;
use serde::{Deserialize, Serialize};

/// The embedded default specification file.
pub const DEFAULT_SPEC_TOML: &str = include_str!("../data/superpave_m323_r35.toml");

/// Minimum VMA for one nominal maximum aggregate size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MinVma {
    /// NMAS in mm.
    pub nmas_mm: f64,
    /// Minimum VMA in % at the design air voids.
    pub min_vma_pct: f64,
}

/// Criteria of one traffic level (design ESALs in millions, `[esals_min, esals_max)`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrafficLevel {
    /// Lower bound of design ESALs (millions), inclusive.
    pub esals_min: f64,
    /// Upper bound, exclusive.
    pub esals_max: f64,
    /// Minimum VFA (%).
    pub vfa_min_pct: f64,
    /// Maximum VFA (%).
    pub vfa_max_pct: f64,
    /// Maximum %Gmm at N_ini.
    pub nini_max_pct_gmm: f64,
    /// %Gmm at N_des (100 - design air voids).
    pub ndes_pct_gmm: f64,
    /// Maximum %Gmm at N_max.
    pub nmax_max_pct_gmm: f64,
    /// N_ini.
    pub nini: u32,
    /// N_des.
    pub ndes: u32,
    /// N_max.
    pub nmax: u32,
}

/// A full specification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecData {
    /// Name and edition.
    pub name: String,
    /// Design air voids (%).
    pub design_air_voids_pct: f64,
    /// Accepted deviation of Va from the design value (%).
    pub air_voids_tolerance_pct: f64,
    /// Minimum dust proportion.
    pub dust_proportion_min: f64,
    /// Maximum dust proportion.
    pub dust_proportion_max: f64,
    /// Minimum VMA per NMAS.
    pub min_vma: Vec<MinVma>,
    /// Traffic levels.
    pub traffic: Vec<TrafficLevel>,
}

impl Default for SpecData {
    fn default() -> Self {
        // The embedded file is tested to parse and validate (`default_spec_parses`).
        Self::from_toml_str(DEFAULT_SPEC_TOML).unwrap_or_else(|e| panic!("embedded spec file is invalid: {e}"))
    }
}

impl SpecData {
    /// Parses and validates a specification file.
    pub fn from_toml_str(s: &str) -> Result<Self, MixDesignError> {
        let d: SpecData = toml::from_str(s).map_err(|e| MixDesignError::Spec(e.to_string()))?;
        d.validate()?;
        Ok(d)
    }

    fn validate(&self) -> Result<(), MixDesignError> {
        let ctx = "specification";
        in_range("design_air_voids_pct", self.design_air_voids_pct, 0.0, 20.0, true, "(0, 20]", ctx)?;
        in_range("air_voids_tolerance_pct", self.air_voids_tolerance_pct, 0.0, 5.0, false, "[0, 5]", ctx)?;
        in_range("dust_proportion_min", self.dust_proportion_min, 0.0, 10.0, false, "[0, 10]", ctx)?;
        in_range(
            "dust_proportion_max",
            self.dust_proportion_max,
            self.dust_proportion_min,
            10.0,
            false,
            "[min, 10]",
            ctx,
        )?;
        if self.min_vma.is_empty() || self.traffic.is_empty() {
            return Err(MixDesignError::Spec("min_vma and traffic tables must not be empty".into()));
        }
        for m in &self.min_vma {
            in_range("min_vma.nmas_mm", m.nmas_mm, 0.0, 100.0, true, "(0, 100]", ctx)?;
            in_range("min_vma.min_vma_pct", m.min_vma_pct, 0.0, 50.0, true, "(0, 50]", ctx)?;
        }
        for t in &self.traffic {
            let c = format!("traffic level from {} M ESALs", t.esals_min);
            if t.esals_min.is_nan() || t.esals_max.is_nan() || t.esals_min >= t.esals_max {
                return Err(MixDesignError::Spec(format!("{c}: esals_min must be < esals_max")));
            }
            in_range("vfa_min_pct", t.vfa_min_pct, 0.0, 100.0, false, "[0, 100]", &c)?;
            in_range("vfa_max_pct", t.vfa_max_pct, t.vfa_min_pct, 100.0, false, "[vfa_min_pct, 100]", &c)?;
            if !(t.nini < t.ndes && t.ndes <= t.nmax) || t.nini == 0 {
                return Err(MixDesignError::Spec(format!("{c}: need 1 <= nini < ndes <= nmax")));
            }
        }
        Ok(())
    }

    /// Minimum VMA for an NMAS (exact table entry within 1 %, else an error naming the sizes known).
    pub fn min_vma_pct(&self, nmas_mm: f64) -> Result<f64, MixDesignError> {
        self.min_vma.iter().find(|m| (m.nmas_mm - nmas_mm).abs() <= 0.01 * m.nmas_mm).map(|m| m.min_vma_pct).ok_or_else(
            || {
                MixDesignError::Spec(format!(
                    "no minimum VMA for NMAS {nmas_mm} mm; the table has {:?}",
                    self.min_vma.iter().map(|m| m.nmas_mm).collect::<Vec<_>>()
                ))
            },
        )
    }

    /// The traffic level of a design traffic in millions of ESALs.
    pub fn traffic_level(&self, esals_millions: f64) -> Result<&TrafficLevel, MixDesignError> {
        in_range("design_esals_millions", esals_millions, 0.0, 1e12, false, "[0, 1e12]", "specification")?;
        self.traffic
            .iter()
            .find(|t| esals_millions >= t.esals_min && esals_millions < t.esals_max)
            .ok_or_else(|| MixDesignError::Spec(format!("no traffic level covers {esals_millions} M ESALs")))
    }
}

/// One check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecCheck {
    /// What is checked, e.g. `"VMA (%)"`.
    pub name: String,
    /// The mixture's value.
    pub value: f64,
    /// Lower limit, when there is one.
    pub min: Option<f64>,
    /// Upper limit, when there is one.
    pub max: Option<f64>,
    /// Within the limits.
    pub pass: bool,
    /// Distance to the nearest limit, positive inside, negative outside.
    pub margin: f64,
}

impl SpecCheck {
    fn new(name: &str, value: f64, min: Option<f64>, max: Option<f64>) -> Self {
        let lo = min.map(|m| value - m).unwrap_or(f64::INFINITY);
        let hi = max.map(|m| m - value).unwrap_or(f64::INFINITY);
        let margin = lo.min(hi);
        SpecCheck { name: name.into(), value, min, max, pass: margin >= 0.0, margin }
    }
}

/// The mixture data the checks need besides its volumetrics.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SpecContext {
    /// NMAS (mm).
    pub nmas_mm: f64,
    /// Design traffic in millions of ESALs.
    pub design_esals_millions: f64,
    /// %Gmm at N_ini, when measured.
    pub pct_gmm_at_nini: Option<f64>,
    /// %Gmm at N_max, when measured.
    pub pct_gmm_at_nmax: Option<f64>,
}

/// Results of every applicable check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecReport {
    /// Specification used.
    pub spec_name: String,
    /// Gyration levels of the traffic level (N_ini, N_des, N_max).
    #[serde(with = "levels")]
    pub gyration_levels: (u32, u32, u32),
    /// The checks.
    pub checks: Vec<SpecCheck>,
    /// All checks pass.
    pub pass: bool,
}

/// Checks a mixture against a specification. Missing data (no P200, no %Gmm at Nini) skips that check.
pub fn check(spec: &SpecData, v: &Volumetrics, ctx: &SpecContext) -> Result<SpecReport, MixDesignError> {
    let t = spec.traffic_level(ctx.design_esals_millions)?;
    // The density grows with the gyrations: %Gmm(Nini) <= %Gmm(Ndes) = 100 - Va <= %Gmm(Nmax) <= 100.
    let at_ndes = v.pct_gmm;
    for (field, p, lo, hi, range) in [
        ("pct_gmm_at_nini", ctx.pct_gmm_at_nini, 0.0, at_ndes, "(0, %Gmm at Ndes]"),
        ("pct_gmm_at_nmax", ctx.pct_gmm_at_nmax, at_ndes, 100.0, "[%Gmm at Ndes, 100]"),
    ] {
        if let Some(p) = p {
            if !(p.is_finite() && p > lo.max(0.0) - 1e-9 && p <= hi + 1e-9 && p > 0.0) {
                return Err(MixDesignError::OutOfRange {
                    field,
                    value: p,
                    range,
                    context: format!("specification check (%Gmm at Ndes {at_ndes:.2})"),
                });
            }
        }
    }
    let mut checks = vec![
        SpecCheck::new(
            "air voids at Ndes (%)",
            v.va_pct,
            Some(spec.design_air_voids_pct - spec.air_voids_tolerance_pct),
            Some(spec.design_air_voids_pct + spec.air_voids_tolerance_pct),
        ),
        SpecCheck::new("VMA (%)", v.vma_pct, Some(spec.min_vma_pct(ctx.nmas_mm)?), None),
        SpecCheck::new("VFA (%)", v.vfa_pct, Some(t.vfa_min_pct), Some(t.vfa_max_pct)),
    ];
    if let Some(dp) = v.dust_proportion {
        checks.push(SpecCheck::new(
            "dust proportion",
            dp,
            Some(spec.dust_proportion_min),
            Some(spec.dust_proportion_max),
        ));
    }
    if let Some(p) = ctx.pct_gmm_at_nini {
        checks.push(SpecCheck::new("%Gmm at Nini", p, None, Some(t.nini_max_pct_gmm)));
    }
    if let Some(p) = ctx.pct_gmm_at_nmax {
        checks.push(SpecCheck::new("%Gmm at Nmax", p, None, Some(t.nmax_max_pct_gmm)));
    }
    let pass = checks.iter().all(|c| c.pass);
    Ok(SpecReport { spec_name: spec.name.clone(), gyration_levels: (t.nini, t.ndes, t.nmax), checks, pass })
}

/// `(Nini, Ndes, Nmax)` as the object `{ "nini", "ndes", "nmax" }` in JSON.
mod levels {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct Levels {
        nini: u32,
        ndes: u32,
        nmax: u32,
    }

    /// Writes `(nini, ndes, nmax)` as an object with those three keys.
    pub fn serialize<S: Serializer>(l: &(u32, u32, u32), s: S) -> Result<S::Ok, S::Error> {
        Levels { nini: l.0, ndes: l.1, nmax: l.2 }.serialize(s)
    }

    /// Reads the object of [`serialize`] back into `(nini, ndes, nmax)`.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<(u32, u32, u32), D::Error> {
        let l = Levels::deserialize(d)?;
        Ok((l.nini, l.ndes, l.nmax))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volumetrics::VolumetricInput;

    #[test]
    fn default_spec_parses() {
        let s = SpecData::default();
        // The public tool of notes-standards section 1.1 shifts this table by one sieve: guard it.
        assert_eq!(s.min_vma_pct(9.5).unwrap(), 15.0);
        assert_eq!(s.min_vma_pct(12.5).unwrap(), 14.0);
        assert_eq!(s.min_vma_pct(19.0).unwrap(), 13.0);
        let t = s.traffic_level(10.0).unwrap();
        assert_eq!((t.nini, t.ndes, t.nmax), (8, 100, 160));
        assert_eq!(s.traffic_level(0.3).unwrap().ndes, 75);
        assert!(s.min_vma_pct(11.0).is_err());
    }

    #[test]
    fn checks_and_margins() {
        let v = VolumetricInput { gmb: 2.442, gmm: 2.535, pb_pct: 5.3, gsb: 2.703, gb: 1.030, p200_pct: Some(5.9) }
            .compute()
            .unwrap();
        let r = check(
            &SpecData::default(),
            &v,
            &SpecContext {
                nmas_mm: 12.5,
                design_esals_millions: 10.0,
                pct_gmm_at_nini: Some(88.0),
                ..Default::default()
            },
        )
        .unwrap();
        let by = |n: &str| r.checks.iter().find(|c| c.name.starts_with(n)).unwrap().clone();
        // Va 3.669 is outside 4.0 +- 0.2 by 0.131.
        assert!(!by("air voids").pass);
        assert!((by("air voids").margin - (3.668639053254437 - 3.8)).abs() < 1e-12);
        assert!(by("VMA").pass && (by("VMA").margin - (14.44417314095449 - 14.0)).abs() < 1e-12);
        assert!(!by("dust").pass);
        assert!(by("%Gmm at Nini").pass);
        assert!(!r.pass);
    }

    #[test]
    fn bad_spec_files() {
        assert!(SpecData::from_toml_str("name = 1").is_err());
        let bad = DEFAULT_SPEC_TOML.replace("dust_proportion_max = 1.2", "dust_proportion_max = 0.1");
        assert!(SpecData::from_toml_str(&bad).unwrap_err().to_string().contains("dust_proportion_max"));
        let bad = DEFAULT_SPEC_TOML.replace("nini = 8", "nini = 800");
        assert!(SpecData::from_toml_str(&bad).is_err());
    }

    /// %Gmm above 100, or out of order with the gyrations, is refused by name.
    #[test]
    fn impossible_densities_at_nini_and_nmax_are_refused() {
        let spec = SpecData::default();
        let v = VolumetricInput { gmb: 2.442, gmm: 2.535, pb_pct: 5.3, gsb: 2.703, gb: 1.03, p200_pct: Some(5.9) }
            .compute()
            .unwrap();
        let ctx = |nini, nmax| SpecContext {
            nmas_mm: 12.5,
            design_esals_millions: 10.0,
            pct_gmm_at_nini: nini,
            pct_gmm_at_nmax: nmax,
        };
        for (nini, nmax, field) in [
            (Some(120.0), None, "pct_gmm_at_nini"),
            (Some(97.0), None, "pct_gmm_at_nini"),
            (None, Some(90.0), "pct_gmm_at_nmax"),
            (None, Some(101.0), "pct_gmm_at_nmax"),
        ] {
            let e = check(&spec, &v, &ctx(nini, nmax)).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
        assert!(check(&spec, &v, &ctx(Some(88.0), Some(97.0))).is_ok());
    }
}
