//! Gyratory compaction-curve analysis (AASHTO T 312 logs; dissertation Sec 4.4.1).
//!
//! A [`CompactionCurve`] is %Gmm against gyration N, built either from a compactor's height log
//! ([`CompactionCurve::from_heights`]) or from %Gmm directly ([`CompactionCurve::from_pct_gmm`], e.g. a
//! DEM run). [`CompactionCurve::analyse`] gives the indices of Sec 4.4.1:
//!
//! * **Initial density**: %Gmm at N_ini (8 for N_des = 100 in Ch. 4; 6 for N_des = 75 in Ch. 5).
//!   Where N_ini is not logged it is interpolated linearly in log10 N (flagged in the report).
//! * **Compaction slope (CS)**: least-squares slope of %Gmm against log10 N over the logged points with
//!   N_ini <= N <= N_des (Leiva and West 2008; the dissertation does not state the base of the logarithm,
//!   Superpave practice and the magnitude of Table 4.9 say log10). Unit: %Gmm per decade of gyrations.
//! * **Locking point**, four definitions of Sec 4.4.1 on heights rounded to the compactor's resolution
//!   (`height_resolution_mm`, 0.1 mm typical). A *flat run* is a maximal run of consecutive logged
//!   gyrations whose rounded heights are equal; its gyration number is the first gyration of the run.
//!   - LP 2-1 (Leiva and West 2008; the dissertation's choice and the default): first run of length >= 2.
//!   - LP 2-2, LP 2-3: the second and third runs of length >= 2 (each plateau counts once; overlapping
//!     pairs inside one plateau do not count again, which would make LP 2-2 = LP 2-1 + 1 always).
//!   - Original (Vavrik and Carpenter 1998) as worded in the dissertation: first run of length >= 3 that
//!     is immediately preceded by a run of length >= 2 ("three gyrations with the same height preceded
//!     by two gyrations of the same height").
//!   - Original 3-2-2 (Anderson et al. 2002's wording): first run of length >= 3 preceded by two runs of
//!     length >= 2.
//! * **CEI** (compaction energy index, Bahia et al. 1998): area under %Gmm(N) from N_ini to the gyration
//!   at which the curve first reaches 92 %Gmm. The baseline is stated in the report
//!   (`cei_baseline_pct_gmm`): 0 %Gmm by default, i.e. the whole area under the curve as Bahia and the
//!   dissertation define it; some labs measure the area above 88 %Gmm instead: set the baseline.
//! * **TDI** (traffic densification index, Bahia et al. 1998): the same area from 92 to 98 %Gmm.
//!
//! Areas are integrated by [`AreaRule::Trapezoid`] (linear in N between logged gyrations, the usual
//! spreadsheet practice) or [`AreaRule::LogLinear`] (linear in log10 N, exact for a curve that is a
//! straight line on the semi-log plot). The crossing gyration of 92 or 98 %Gmm is interpolated with the
//! same rule. Error of the trapezoid rule on a curve a + b log10 N sampled every gyration:
//! |E| <= (N2 - N1) b / (12 ln 10 N1^2), below 1e-3 %Gmm-gyrations from N = 8.
//!
//! What is refused, with a [`MixDesignError`]: fewer than two points, unsorted or repeated gyrations,
//! non-finite or out-of-range heights and densities, a log that does not cover N_ini or N_des, N_ini >=
//! N_des. CEI and TDI of a curve that never reaches 92 (98) %Gmm are not zero: they are `None` in the
//! report with the reason in `warnings`, and [`CompactionCurve::cei`] returns
//! [`MixDesignError::NeverReaches`].

use crate::error::{finite, in_range, MixDesignError};
use serde::{Deserialize, Serialize};

/// The locking-point definitions of Sec 4.4.1 of the dissertation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LockingPointRule {
    /// Vavrik and Carpenter (1998) as worded in the dissertation: first run of >= 3 equal heights
    /// immediately preceded by a run of >= 2.
    Original,
    /// Anderson et al. (2002): first run of >= 3 equal heights preceded by two runs of >= 2.
    Original322,
    /// Leiva and West (2008) LP 2-1: first run of >= 2 equal heights (default; used by the dissertation).
    #[default]
    TwoOne,
    /// LP 2-2: second run of >= 2 equal heights.
    TwoTwo,
    /// LP 2-3: third run of >= 2 equal heights.
    TwoThree,
}

impl LockingPointRule {
    /// Parses `original`, `3-2-2`, `2-1`, `2-2`, `2-3` (as typed on a command line).
    pub fn parse(s: &str) -> Result<Self, MixDesignError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "original" | "orig" => Ok(Self::Original),
            "3-2-2" | "original-3-2-2" | "original322" => Ok(Self::Original322),
            "2-1" | "lp2-1" | "two_one" => Ok(Self::TwoOne),
            "2-2" | "lp2-2" | "two_two" => Ok(Self::TwoTwo),
            "2-3" | "lp2-3" | "two_three" => Ok(Self::TwoThree),
            other => Err(MixDesignError::InvalidParams(format!(
                "unknown locking-point rule \"{other}\"; use original, 3-2-2, 2-1, 2-2 or 2-3"
            ))),
        }
    }
}

/// The rule as it is written in the field (and accepted by [`LockingPointRule::parse`]): `2-1`, `3-2-2`, ...
impl std::fmt::Display for LockingPointRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Original => "original",
            Self::Original322 => "3-2-2",
            Self::TwoOne => "2-1",
            Self::TwoTwo => "2-2",
            Self::TwoThree => "2-3",
        })
    }
}

/// How areas under the curve (CEI, TDI) and crossing gyrations are integrated and interpolated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AreaRule {
    /// Linear in N between logged gyrations (trapezoids).
    #[default]
    Trapezoid,
    /// Linear in log10 N between logged gyrations (exact for a semi-log straight line).
    LogLinear,
}

/// Parameters of the analysis. `Default` is the dissertation's Ch. 4 setting: N_ini 8, N_des 100,
/// 0.1 mm height resolution, LP 2-1, CEI baseline 0 %Gmm, trapezoids.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompactionParams {
    /// Initial gyration level N_ini.
    pub nini: u32,
    /// Design gyration level N_des.
    pub ndes: u32,
    /// Maximum gyration level N_max, when the density there should be reported.
    pub nmax: Option<u32>,
    /// Height resolution of the compactor in mm (heights are rounded to it before comparing).
    pub height_resolution_mm: f64,
    /// Locking-point definition reported as `locking_point`.
    pub locking_point_rule: LockingPointRule,
    /// Baseline of the CEI and TDI areas in %Gmm (0 = whole area under the curve, Bahia et al. 1998).
    pub cei_baseline_pct_gmm: f64,
    /// Upper density of the CEI area (92 %Gmm, Bahia et al. 1998).
    pub cei_limit_pct_gmm: f64,
    /// Upper density of the TDI area (98 %Gmm).
    pub tdi_limit_pct_gmm: f64,
    /// Integration and interpolation rule.
    pub area_rule: AreaRule,
}

impl Default for CompactionParams {
    fn default() -> Self {
        CompactionParams {
            nini: 8,
            ndes: 100,
            nmax: None,
            height_resolution_mm: 0.1,
            locking_point_rule: LockingPointRule::TwoOne,
            cei_baseline_pct_gmm: 0.0,
            cei_limit_pct_gmm: 92.0,
            tdi_limit_pct_gmm: 98.0,
            area_rule: AreaRule::Trapezoid,
        }
    }
}

impl CompactionParams {
    /// The default parameters with other gyration levels.
    pub fn with_levels(nini: u32, ndes: u32) -> Self {
        CompactionParams { nini, ndes, ..Default::default() }
    }

    fn validate(&self) -> Result<(), MixDesignError> {
        if self.nini == 0 {
            return Err(MixDesignError::InvalidParams("nini must be >= 1 (log10 of gyration 0 is undefined)".into()));
        }
        if self.nini >= self.ndes {
            return Err(MixDesignError::InvalidParams(format!(
                "nini ({}) must be smaller than ndes ({})",
                self.nini, self.ndes
            )));
        }
        if let Some(m) = self.nmax {
            if m < self.ndes {
                return Err(MixDesignError::InvalidParams(format!("nmax ({m}) must be >= ndes ({})", self.ndes)));
            }
        }
        in_range("height_resolution_mm", self.height_resolution_mm, 0.0, 10.0, true, "(0, 10]", "compaction params")?;
        in_range(
            "cei_baseline_pct_gmm",
            self.cei_baseline_pct_gmm,
            0.0,
            100.0,
            false,
            "[0, 100]",
            "compaction params",
        )?;
        in_range("cei_limit_pct_gmm", self.cei_limit_pct_gmm, 0.0, 100.0, true, "(0, 100]", "compaction params")?;
        in_range("tdi_limit_pct_gmm", self.tdi_limit_pct_gmm, 0.0, 100.0, true, "(0, 100]", "compaction params")?;
        if self.cei_baseline_pct_gmm >= self.cei_limit_pct_gmm || self.cei_limit_pct_gmm >= self.tdi_limit_pct_gmm {
            return Err(MixDesignError::InvalidParams(format!(
                "need cei_baseline_pct_gmm < cei_limit_pct_gmm < tdi_limit_pct_gmm, got {} / {} / {}",
                self.cei_baseline_pct_gmm, self.cei_limit_pct_gmm, self.tdi_limit_pct_gmm
            )));
        }
        Ok(())
    }
}

/// What is known of the specimen behind a height log (AASHTO T 312).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecimenProperties {
    /// Specimen mass in g (W_m of T 312), when known.
    pub specimen_mass_g: Option<f64>,
    /// Mould diameter in mm (150 mm standard, 100 mm small).
    pub mould_diameter_mm: f64,
    /// Theoretical maximum specific gravity G_mm (AASHTO T 209).
    pub gmm: f64,
    /// Measured bulk specific gravity of the specimen after the last logged gyration (AASHTO T 166),
    /// when measured.
    pub final_gmb: Option<f64>,
}

/// The flat-run locking points of one curve (gyration numbers; `None` where the pattern never occurs).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LockingPoints {
    /// Original definition, the dissertation's wording.
    pub original: Option<u32>,
    /// Original definition, Anderson et al. (2002) 3-2-2 wording.
    pub original_3_2_2: Option<u32>,
    /// LP 2-1.
    pub lp_2_1: Option<u32>,
    /// LP 2-2.
    pub lp_2_2: Option<u32>,
    /// LP 2-3.
    pub lp_2_3: Option<u32>,
}

impl LockingPoints {
    /// The locking point of one rule.
    pub fn get(&self, rule: LockingPointRule) -> Option<u32> {
        match rule {
            LockingPointRule::Original => self.original,
            LockingPointRule::Original322 => self.original_3_2_2,
            LockingPointRule::TwoOne => self.lp_2_1,
            LockingPointRule::TwoTwo => self.lp_2_2,
            LockingPointRule::TwoThree => self.lp_2_3,
        }
    }
}

/// The indices of one compaction curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompactionReport {
    /// N_ini used.
    pub nini: u32,
    /// N_des used.
    pub ndes: u32,
    /// %Gmm at N_ini (initial density).
    pub initial_density_pct_gmm: f64,
    /// True when N_ini was not logged and %Gmm there was interpolated in log10 N.
    pub initial_density_interpolated: bool,
    /// %Gmm at N_des.
    pub pct_gmm_at_ndes: f64,
    /// %Gmm at N_max, when N_max was given and is covered by the log.
    pub pct_gmm_at_nmax: Option<f64>,
    /// Compaction slope: least-squares slope of %Gmm against log10 N from N_ini to N_des (%Gmm/decade).
    pub compaction_slope: f64,
    /// Intercept of that fit (%Gmm at N = 1).
    pub compaction_slope_intercept: f64,
    /// Coefficient of determination of that fit.
    pub compaction_slope_r2: f64,
    /// Number of logged points in the fit.
    pub compaction_slope_points: usize,
    /// Locking point of the chosen rule (gyration), `None` without heights or when never reached.
    pub locking_point: Option<u32>,
    /// The rule of `locking_point`.
    pub locking_point_rule: LockingPointRule,
    /// Every locking-point definition.
    pub locking_points: Option<LockingPoints>,
    /// Height resolution used for the locking points (mm).
    pub height_resolution_mm: f64,
    /// CEI in %Gmm x gyrations, `None` when the curve never reaches `cei_limit_pct_gmm`.
    pub cei: Option<f64>,
    /// TDI in %Gmm x gyrations, `None` when the curve never reaches `tdi_limit_pct_gmm`.
    pub tdi: Option<f64>,
    /// Gyration (interpolated) at which the curve first reaches the CEI limit.
    pub n_at_cei_limit: Option<f64>,
    /// Gyration (interpolated) at which the curve first reaches the TDI limit.
    pub n_at_tdi_limit: Option<f64>,
    /// Baseline of CEI and TDI (%Gmm).
    pub cei_baseline_pct_gmm: f64,
    /// Upper limit of the CEI area (%Gmm).
    pub cei_limit_pct_gmm: f64,
    /// Upper limit of the TDI area (%Gmm).
    pub tdi_limit_pct_gmm: f64,
    /// Integration rule of the areas.
    pub area_rule: AreaRule,
    /// T 312 correction factor C = Gmb(measured) / Gmb(estimated at the last gyration), when the specimen
    /// mass and the measured Gmb were both given.
    pub correction_factor: Option<f64>,
    /// Why an index is missing or how it was obtained.
    pub warnings: Vec<String>,
}

/// %Gmm against gyration, with the heights when the curve came from a height log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompactionCurve {
    gyrations: Vec<u32>,
    pct_gmm: Vec<f64>,
    heights_mm: Option<Vec<f64>>,
    correction_factor: Option<f64>,
}

fn check_gyrations(gyrations: &[u32]) -> Result<(), MixDesignError> {
    if gyrations.len() < 2 {
        return Err(MixDesignError::TooFewPoints {
            what: "a compaction curve".into(),
            needed: 2,
            found: gyrations.len(),
        });
    }
    for i in 1..gyrations.len() {
        if gyrations[i] <= gyrations[i - 1] {
            return Err(MixDesignError::NotIncreasing {
                field: "gyration",
                index: i,
                previous: gyrations[i - 1] as f64,
                value: gyrations[i] as f64,
            });
        }
    }
    Ok(())
}

impl CompactionCurve {
    /// A curve from %Gmm at each gyration (a DEM run, or a lab sheet that already reports %Gmm).
    /// Locking points need heights and are not available for such a curve.
    pub fn from_pct_gmm(gyrations: Vec<u32>, pct_gmm: Vec<f64>) -> Result<Self, MixDesignError> {
        if gyrations.len() != pct_gmm.len() {
            return Err(MixDesignError::LengthMismatch {
                what: "compaction curve",
                left_name: "gyrations",
                left: gyrations.len(),
                right_name: "pct_gmm",
                right: pct_gmm.len(),
            });
        }
        check_gyrations(&gyrations)?;
        for (g, &p) in gyrations.iter().zip(&pct_gmm) {
            in_range("pct_gmm", p, 0.0, 100.0, true, "(0, 100]", &format!("gyration {g}"))?;
        }
        Ok(CompactionCurve { gyrations, pct_gmm, heights_mm: None, correction_factor: None })
    }

    /// A curve from a compactor's height log (AASHTO T 312).
    ///
    /// With the measured final Gmb: %Gmm(N) = 100 Gmb_final h_last / (h_N Gmm) (the height ratio: mass and
    /// diameter cancel). Without it, the specimen mass is needed and the uncorrected estimate is used:
    /// Gmb_est(N) = W_m / (pi/4 d^2 h_N) (T 312), %Gmm(N) = 100 Gmb_est(N) / Gmm. When both are known the
    /// T 312 correction factor C = Gmb_final / Gmb_est(last) is reported.
    pub fn from_heights(
        gyrations: Vec<u32>,
        heights_mm: Vec<f64>,
        specimen: &SpecimenProperties,
    ) -> Result<Self, MixDesignError> {
        if gyrations.len() != heights_mm.len() {
            return Err(MixDesignError::LengthMismatch {
                what: "height log",
                left_name: "gyrations",
                left: gyrations.len(),
                right_name: "heights_mm",
                right: heights_mm.len(),
            });
        }
        check_gyrations(&gyrations)?;
        for (g, &h) in gyrations.iter().zip(&heights_mm) {
            in_range("height_mm", h, 0.0, 1000.0, true, "(0, 1000]", &format!("gyration {g}"))?;
        }
        let ctx = "specimen";
        in_range("gmm", specimen.gmm, 1.0, 5.0, false, "[1, 5]", ctx)?;
        in_range("mould_diameter_mm", specimen.mould_diameter_mm, 0.0, 1000.0, true, "(0, 1000]", ctx)?;
        let area_mm2 = std::f64::consts::PI / 4.0 * specimen.mould_diameter_mm * specimen.mould_diameter_mm;
        let h_last = heights_mm[heights_mm.len() - 1];
        let gmb_est = |mass_g: f64, h_mm: f64| mass_g / (area_mm2 * h_mm) * 1000.0; // g/mm3 -> g/cm3
        let (pct, correction) = match (specimen.final_gmb, specimen.specimen_mass_g) {
            (Some(gmb), mass) => {
                in_range("final_gmb", gmb, 0.0, specimen.gmm, true, "(0, gmm]", ctx)?;
                let c = match mass {
                    Some(m) => {
                        in_range("specimen_mass_g", m, 0.0, 1e6, true, "(0, 1e6]", ctx)?;
                        Some(gmb / gmb_est(m, h_last))
                    }
                    None => None,
                };
                (heights_mm.iter().map(|&h| 100.0 * gmb * h_last / (h * specimen.gmm)).collect::<Vec<_>>(), c)
            }
            (None, Some(m)) => {
                in_range("specimen_mass_g", m, 0.0, 1e6, true, "(0, 1e6]", ctx)?;
                (heights_mm.iter().map(|&h| 100.0 * gmb_est(m, h) / specimen.gmm).collect(), None)
            }
            (None, None) => {
                return Err(MixDesignError::InvalidParams(
                    "a height log needs the measured final Gmb or the specimen mass to give %Gmm".into(),
                ))
            }
        };
        for (g, &p) in gyrations.iter().zip(&pct) {
            in_range("pct_gmm (from heights)", p, 0.0, 100.0, true, "(0, 100]", &format!("gyration {g}"))?;
        }
        Ok(CompactionCurve { gyrations, pct_gmm: pct, heights_mm: Some(heights_mm), correction_factor: correction })
    }

    /// Logged gyrations.
    pub fn gyrations(&self) -> &[u32] {
        &self.gyrations
    }
    /// %Gmm at each logged gyration.
    pub fn pct_gmm(&self) -> &[f64] {
        &self.pct_gmm
    }
    /// Heights in mm, when the curve came from a height log.
    pub fn heights_mm(&self) -> Option<&[f64]> {
        self.heights_mm.as_deref()
    }

    fn first(&self) -> u32 {
        self.gyrations[0]
    }
    fn last(&self) -> u32 {
        self.gyrations[self.gyrations.len() - 1]
    }

    /// %Gmm at gyration `n`: the logged value, or linear interpolation in log10 N between the
    /// neighbouring logged gyrations. Returns whether it was interpolated.
    pub fn pct_gmm_at(&self, n: u32, what: &'static str) -> Result<(f64, bool), MixDesignError> {
        if n < self.first() || n > self.last() || n == 0 {
            return Err(MixDesignError::GyrationNotCovered {
                what,
                gyration: n,
                first: self.first(),
                last: self.last(),
            });
        }
        match self.gyrations.binary_search(&n) {
            Ok(i) => Ok((self.pct_gmm[i], false)),
            Err(i) => {
                let (n1, n2) = (self.gyrations[i - 1], self.gyrations[i]);
                let (f1, f2) = (self.pct_gmm[i - 1], self.pct_gmm[i]);
                if n1 == 0 {
                    // Linear in N where log10 0 is undefined.
                    let t = n as f64 / n2 as f64;
                    return Ok((f1 + t * (f2 - f1), true));
                }
                let t = (n as f64 / n1 as f64).log10() / (n2 as f64 / n1 as f64).log10();
                Ok((f1 + t * (f2 - f1), true))
            }
        }
    }

    /// Compaction slope: OLS of %Gmm on log10 N over the logged points with `nini <= N <= ndes`.
    /// Returns (slope, intercept, R^2, number of points).
    pub fn compaction_slope(&self, nini: u32, ndes: u32) -> Result<(f64, f64, f64, usize), MixDesignError> {
        if nini == 0 || nini >= ndes {
            return Err(MixDesignError::InvalidParams(format!("need 1 <= nini < ndes, got {nini} and {ndes}")));
        }
        if self.first() > nini {
            return Err(MixDesignError::GyrationNotCovered {
                what: "compaction slope (from Nini)",
                gyration: nini,
                first: self.first(),
                last: self.last(),
            });
        }
        if self.last() < ndes {
            return Err(MixDesignError::GyrationNotCovered {
                what: "compaction slope (to Ndes)",
                gyration: ndes,
                first: self.first(),
                last: self.last(),
            });
        }
        let pts: Vec<(f64, f64)> = self
            .gyrations
            .iter()
            .zip(&self.pct_gmm)
            .filter(|(&g, _)| g >= nini && g <= ndes)
            .map(|(&g, &p)| ((g as f64).log10(), p))
            .collect();
        if pts.len() < 2 {
            return Err(MixDesignError::TooFewPoints {
                what: format!("compaction slope between Nini {nini} and Ndes {ndes}"),
                needed: 2,
                found: pts.len(),
            });
        }
        let n = pts.len() as f64;
        let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
        let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
        let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
        let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let syy: f64 = pts.iter().map(|p| (p.1 - my) * (p.1 - my)).sum();
        let slope = sxy / sxx;
        let intercept = my - slope * mx;
        let sse: f64 = pts.iter().map(|p| (p.1 - intercept - slope * p.0).powi(2)).sum();
        let r2 = if syy > 0.0 { 1.0 - sse / syy } else { 1.0 };
        Ok((slope, intercept, r2, pts.len()))
    }

    /// The gyration (interpolated with `rule`) at which the curve first reaches `level` at or after
    /// `from`, or `None` when it never does.
    fn crossing(&self, from: u32, level: f64, rule: AreaRule) -> Result<Option<f64>, MixDesignError> {
        let (f0, _) = self.pct_gmm_at(from, "crossing search start")?;
        if f0 >= level {
            return Ok(Some(from as f64));
        }
        let mut prev = (from as f64, f0);
        for (&g, &p) in self.gyrations.iter().zip(&self.pct_gmm) {
            if g <= from {
                continue;
            }
            if p >= level {
                let (n1, f1) = prev;
                let n2 = g as f64;
                let t = (level - f1) / (p - f1);
                let n = match rule {
                    AreaRule::Trapezoid => n1 + t * (n2 - n1),
                    AreaRule::LogLinear => (n1.ln() + t * (n2 / n1).ln()).exp(),
                };
                return Ok(Some(n));
            }
            prev = (g as f64, p);
        }
        Ok(None)
    }

    /// Area of (%Gmm - baseline) from gyration `a` to `b` (real numbers inside the log), by `rule`.
    fn area(&self, a: f64, b: f64, baseline: f64, rule: AreaRule) -> f64 {
        if b <= a {
            return 0.0;
        }
        let value_at = |x: f64| -> f64 {
            // Interpolation consistent with the rule.
            let i = self.gyrations.partition_point(|&g| (g as f64) < x);
            if i < self.gyrations.len() && self.gyrations[i] as f64 == x {
                return self.pct_gmm[i];
            }
            let i = i.clamp(1, self.gyrations.len() - 1);
            let (n1, n2) = (self.gyrations[i - 1] as f64, self.gyrations[i] as f64);
            let (f1, f2) = (self.pct_gmm[i - 1], self.pct_gmm[i]);
            let t = match rule {
                AreaRule::Trapezoid => (x - n1) / (n2 - n1),
                AreaRule::LogLinear if n1 > 0.0 => (x / n1).ln() / (n2 / n1).ln(),
                AreaRule::LogLinear => (x - n1) / (n2 - n1),
            };
            f1 + t * (f2 - f1)
        };
        let mut knots = vec![(a, value_at(a))];
        for (&g, &p) in self.gyrations.iter().zip(&self.pct_gmm) {
            let x = g as f64;
            if x > a && x < b {
                knots.push((x, p));
            }
        }
        knots.push((b, value_at(b)));
        let mut s = 0.0;
        for w in knots.windows(2) {
            let ((n1, f1), (n2, f2)) = (w[0], w[1]);
            let dn = n2 - n1;
            let seg = match rule {
                AreaRule::Trapezoid => 0.5 * (f1 + f2) * dn,
                AreaRule::LogLinear if n1 > 0.0 => {
                    // Integral of f1 + (f2 - f1) ln(N/n1)/ln(n2/n1) dN from n1 to n2.
                    let l = (n2 / n1).ln();
                    f1 * dn + (f2 - f1) * (n2 * l - dn) / l
                }
                AreaRule::LogLinear => 0.5 * (f1 + f2) * dn,
            };
            s += seg - baseline * dn;
        }
        s
    }

    fn max_point(&self) -> (f64, u32) {
        let mut best = (f64::NEG_INFINITY, 0);
        for (&g, &p) in self.gyrations.iter().zip(&self.pct_gmm) {
            if p > best.0 {
                best = (p, g);
            }
        }
        best
    }

    /// CEI: area of (%Gmm - baseline) from `nini` to the first gyration at `limit_pct_gmm` (Bahia et al.
    /// 1998). Errors when the curve never reaches the limit.
    pub fn cei(
        &self,
        nini: u32,
        baseline_pct_gmm: f64,
        limit_pct_gmm: f64,
        rule: AreaRule,
    ) -> Result<f64, MixDesignError> {
        match self.crossing(nini, limit_pct_gmm, rule)? {
            Some(n) => Ok(self.area(nini as f64, n, baseline_pct_gmm, rule)),
            None => {
                let (m, g) = self.max_point();
                Err(MixDesignError::NeverReaches {
                    what: "CEI",
                    target_pct_gmm: limit_pct_gmm,
                    max_pct_gmm: m,
                    at_gyration: g,
                })
            }
        }
    }

    /// The flat-run locking points on heights rounded to `height_resolution_mm`, or `None` without heights.
    pub fn locking_points(&self, height_resolution_mm: f64) -> Result<Option<LockingPoints>, MixDesignError> {
        in_range("height_resolution_mm", height_resolution_mm, 0.0, 10.0, true, "(0, 10]", "locking point")?;
        let Some(h) = &self.heights_mm else { return Ok(None) };
        let q: Vec<i64> = h.iter().map(|&x| (x / height_resolution_mm).round() as i64).collect();
        // Maximal runs of consecutive gyrations with equal rounded heights: (first gyration, length).
        let mut runs: Vec<(u32, usize)> = Vec::new();
        let mut start = 0usize;
        for i in 1..=q.len() {
            let breaks = i == q.len() || q[i] != q[i - 1] || self.gyrations[i] != self.gyrations[i - 1] + 1;
            if breaks {
                runs.push((self.gyrations[start], i - start));
                start = i;
            }
        }
        let flat: Vec<u32> = runs.iter().filter(|r| r.1 >= 2).map(|r| r.0).collect();
        let mut lp = LockingPoints {
            lp_2_1: flat.first().copied(),
            lp_2_2: flat.get(1).copied(),
            lp_2_3: flat.get(2).copied(),
            ..Default::default()
        };
        // Runs adjacent in gyration number (no gap in the log between them).
        let adjacent = |a: &(u32, usize), b: &(u32, usize)| a.0 + a.1 as u32 == b.0;
        for r in 1..runs.len() {
            if runs[r].1 >= 3 && runs[r - 1].1 >= 2 && adjacent(&runs[r - 1], &runs[r]) {
                if lp.original.is_none() {
                    lp.original = Some(runs[r].0);
                }
                if lp.original_3_2_2.is_none() && r >= 2 && runs[r - 2].1 >= 2 && adjacent(&runs[r - 2], &runs[r - 1]) {
                    lp.original_3_2_2 = Some(runs[r].0);
                }
            }
        }
        Ok(Some(lp))
    }

    /// Every index of Sec 4.4.1 (see the module docs).
    pub fn analyse(&self, params: &CompactionParams) -> Result<CompactionReport, MixDesignError> {
        params.validate()?;
        let mut warnings = Vec::new();
        let (initial, interpolated) = self.pct_gmm_at(params.nini, "initial density at Nini")?;
        if interpolated {
            warnings.push(format!("Nini = {} is not logged: %Gmm there interpolated in log10 N", params.nini));
        }
        let (at_ndes, _) = self.pct_gmm_at(params.ndes, "%Gmm at Ndes")?;
        let at_nmax = match params.nmax {
            Some(m) => match self.pct_gmm_at(m, "%Gmm at Nmax") {
                Ok((v, _)) => Some(v),
                Err(e) => {
                    warnings.push(format!("{e}"));
                    None
                }
            },
            None => None,
        };
        let (slope, intercept, r2, npts) = self.compaction_slope(params.nini, params.ndes)?;
        // A specimen only densifies under the gyrations: a rise beyond the reading resolution is a logging or
        // unit error (or a spring-back), and a falling density gives a negative slope.
        if let Some(h) = &self.heights_mm {
            let rises: Vec<String> = h
                .windows(2)
                .zip(self.gyrations.windows(2))
                .filter(|(w, _)| w[1] > w[0] + params.height_resolution_mm)
                .map(|(w, g)| format!("{} -> {} mm at N = {} -> {}", w[0], w[1], g[0], g[1]))
                .collect();
            if !rises.is_empty() {
                warnings.push(format!(
                    "the height rises between gyrations ({}{}): a specimen only densifies; check the log",
                    rises.iter().take(3).cloned().collect::<Vec<_>>().join(", "),
                    if rises.len() > 3 { format!(" and {} more", rises.len() - 3) } else { String::new() }
                ));
            }
        }
        if slope < 0.0 {
            warnings.push(format!("negative compaction slope ({slope:.3}): the density falls between Nini and Ndes"));
        }
        if let Some(c) = self.correction_factor {
            if !(0.9..=1.1).contains(&c) {
                warnings.push(format!(
                    "T 312 correction factor {c:.4} is far from 1: check the specimen mass, the final Gmb and the \
                        mould diameter"
                ));
            }
        }
        let lps = self.locking_points(params.height_resolution_mm)?;
        let locking_point = lps.and_then(|l| l.get(params.locking_point_rule));
        match (&lps, locking_point) {
            (None, _) => warnings.push("no heights in the log: locking points need heights".into()),
            (Some(_), None) => warnings.push(format!(
                "locking point ({}) not reached at {} mm height resolution",
                params.locking_point_rule, params.height_resolution_mm
            )),
            _ => {}
        }
        let rule = params.area_rule;
        let n_cei = self.crossing(params.nini, params.cei_limit_pct_gmm, rule)?;
        let n_tdi = self.crossing(params.nini, params.tdi_limit_pct_gmm, rule)?;
        let (maxp, maxg) = self.max_point();
        let cei = match n_cei {
            Some(n) => {
                if n <= params.nini as f64 {
                    warnings.push(format!(
                        "%Gmm at Nini is already >= {}: CEI is 0 by definition",
                        params.cei_limit_pct_gmm
                    ));
                }
                Some(self.area(params.nini as f64, n, params.cei_baseline_pct_gmm, rule))
            }
            None => {
                warnings.push(format!(
                    "CEI undefined: the curve never reaches {} %Gmm (highest {maxp:.2} at N = {maxg})",
                    params.cei_limit_pct_gmm
                ));
                None
            }
        };
        let tdi = match (n_cei, n_tdi) {
            (Some(a), Some(b)) => Some(self.area(a, b, params.cei_baseline_pct_gmm, rule)),
            _ => {
                warnings.push(format!(
                    "TDI undefined: the curve never reaches {} %Gmm (highest {maxp:.2} at N = {maxg})",
                    params.tdi_limit_pct_gmm
                ));
                None
            }
        };
        let _ = finite("compaction_slope", slope, "fit")?;
        Ok(CompactionReport {
            nini: params.nini,
            ndes: params.ndes,
            initial_density_pct_gmm: initial,
            initial_density_interpolated: interpolated,
            pct_gmm_at_ndes: at_ndes,
            pct_gmm_at_nmax: at_nmax,
            compaction_slope: slope,
            compaction_slope_intercept: intercept,
            compaction_slope_r2: r2,
            compaction_slope_points: npts,
            locking_point,
            locking_point_rule: params.locking_point_rule,
            locking_points: lps,
            height_resolution_mm: params.height_resolution_mm,
            cei,
            tdi,
            n_at_cei_limit: n_cei,
            n_at_tdi_limit: n_tdi,
            cei_baseline_pct_gmm: params.cei_baseline_pct_gmm,
            cei_limit_pct_gmm: params.cei_limit_pct_gmm,
            tdi_limit_pct_gmm: params.tdi_limit_pct_gmm,
            area_rule: rule,
            correction_factor: self.correction_factor,
            warnings,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A rule prints as it is typed, and reads back.
    #[test]
    fn locking_point_rules_print_as_typed() {
        for r in [
            LockingPointRule::Original,
            LockingPointRule::Original322,
            LockingPointRule::TwoOne,
            LockingPointRule::TwoTwo,
            LockingPointRule::TwoThree,
        ] {
            assert_eq!(LockingPointRule::parse(&r.to_string()).unwrap(), r);
        }
        assert_eq!(LockingPointRule::TwoOne.to_string(), "2-1");
    }

    /// %Gmm = a + b log10 N exactly, every gyration 1..=160.
    fn semilog(a: f64, b: f64) -> CompactionCurve {
        semilog_to(a, b, 160)
    }

    fn semilog_to(a: f64, b: f64, last: u32) -> CompactionCurve {
        let g: Vec<u32> = (1..=last).collect();
        let p = g.iter().map(|&n| a + b * (n as f64).log10()).collect();
        CompactionCurve::from_pct_gmm(g, p).unwrap()
    }

    /// Analytic integral of a + b log10 N dN.
    fn semilog_area(a: f64, b: f64, n1: f64, n2: f64) -> f64 {
        let prim = |n: f64| a * n + b * (n * n.ln() - n) / std::f64::consts::LN_10;
        prim(n2) - prim(n1)
    }

    #[test]
    fn slope_of_exact_semilog_curve() {
        let c = semilog(84.0, 5.5);
        let r = c.analyse(&CompactionParams::default()).unwrap();
        // Least squares on exact data: the slope is exact to rounding (1e-12).
        assert!((r.compaction_slope - 5.5).abs() < 1e-12, "{}", r.compaction_slope);
        assert!((r.compaction_slope_intercept - 84.0).abs() < 1e-11);
        assert_eq!(r.compaction_slope_points, 93);
        assert_relative_eq!(r.initial_density_pct_gmm, 84.0 + 5.5 * 8f64.log10(), epsilon = 1e-12);
    }

    /// A log whose height rises (the specimen swelled, or a unit slip) analyses, but says so, and a correction
    /// factor far from 1 is flagged.
    #[test]
    fn a_rising_height_and_a_far_correction_factor_are_warned() {
        let spec =
            SpecimenProperties { specimen_mass_g: Some(4700.0), mould_diameter_mm: 150.0, gmm: 2.5, final_gmb: None };
        let up = CompactionCurve::from_heights(vec![1, 2, 3, 4, 10], vec![115.2, 117.8, 121.4, 125.5, 130.0], &spec)
            .unwrap();
        let r = up.analyse(&CompactionParams::with_levels(1, 2)).unwrap();
        assert!(r.warnings.iter().any(|w| w.contains("height rises")), "{:?}", r.warnings);
        assert!(r.warnings.iter().any(|w| w.contains("negative compaction slope")), "{:?}", r.warnings);
        let heights: Vec<f64> = (1..=100).map(|n| 130.0 - 10.0 * (n as f64).log10()).collect();
        let far = SpecimenProperties { final_gmb: Some(1.2), ..spec };
        let c = CompactionCurve::from_heights((1..=100).collect(), heights.clone(), &far).unwrap();
        let r = c.analyse(&CompactionParams::with_levels(8, 100)).unwrap();
        assert!(r.warnings.iter().any(|w| w.contains("correction factor")), "{:?}", r.warnings);
        let fine = CompactionCurve::from_heights((1..=100).collect(), heights, &spec).unwrap();
        let r = fine.analyse(&CompactionParams::with_levels(8, 100)).unwrap();
        assert!(!r.warnings.iter().any(|w| w.contains("height rises") || w.contains("negative")), "{:?}", r.warnings);
    }

    #[test]
    fn cei_against_analytic_area() {
        let (a, b) = (82.0, 6.5);
        // 92 %Gmm is reached at N = 10^((92 - 82)/6.5) = 34.6, 98 %Gmm at 10^(16/6.5) = 290.
        let n92 = 10f64.powf(10.0 / 6.5);
        let n98 = 10f64.powf(16.0 / 6.5);
        let exact_cei = semilog_area(a, b, 8.0, n92);
        let exact_tdi = semilog_area(a, b, n92, n98);
        let c = semilog_to(a, b, 400);
        let p = CompactionParams { area_rule: AreaRule::LogLinear, ..Default::default() };
        let r = c.analyse(&p).unwrap();
        // Log-linear interpolation is exact for this curve: only rounding remains.
        assert_relative_eq!(r.n_at_cei_limit.unwrap(), n92, max_relative = 1e-12);
        assert_relative_eq!(r.cei.unwrap(), exact_cei, max_relative = 1e-12);
        assert_relative_eq!(r.tdi.unwrap(), exact_tdi, max_relative = 1e-12);
        // Trapezoids: error bound sum over gyrations of b/(12 ln10 N^2) plus the linear interpolation of the
        // crossing (|f''| h^2/8 per end in N, times 1/f' to turn it into a gyration shift, times f).
        let r = c.analyse(&CompactionParams::default()).unwrap();
        let f2 = |n: f64| b / (std::f64::consts::LN_10 * n * n);
        let quad_bound: f64 = (8..(n92.ceil() as u32)).map(|n| f2(n as f64) / 12.0).sum();
        let slope_at = b / (std::f64::consts::LN_10 * n92);
        let cross_shift = f2(n92.floor()) / 8.0 / slope_at;
        let bound = quad_bound + cross_shift * 92.0;
        let err = (r.cei.unwrap() - exact_cei).abs();
        assert!(err <= bound, "trapezoid CEI error {err} > bound {bound}");
        assert!(err > 0.0);
    }

    #[test]
    fn cei_baseline_shifts_by_rectangle() {
        let c = semilog(84.0, 5.5);
        let p0 = CompactionParams::default();
        let p88 = CompactionParams { cei_baseline_pct_gmm: 88.0, ..Default::default() };
        let r0 = c.analyse(&p0).unwrap();
        let r88 = c.analyse(&p88).unwrap();
        let width = r0.n_at_cei_limit.unwrap() - 8.0;
        assert_relative_eq!(r0.cei.unwrap() - r88.cei.unwrap(), 88.0 * width, max_relative = 1e-12);
    }

    /// Heights that fall 0.3 mm per gyration to gyration 20, then step down 0.1 mm with plateaus of
    /// prescribed lengths: the flat runs are where we put them.
    fn stepped_log(plateaus: &[usize]) -> (Vec<u32>, Vec<f64>) {
        let mut g = Vec::new();
        let mut h = Vec::new();
        let mut height = 130.0f64;
        let mut n = 1u32;
        while n <= 20 {
            g.push(n);
            h.push(height);
            height -= 0.3;
            n += 1;
        }
        for &len in plateaus {
            for _ in 0..len {
                g.push(n);
                h.push(height);
                n += 1;
            }
            height -= 0.1;
        }
        while n <= 100 {
            g.push(n);
            h.push(height);
            n += 1;
        }
        // Round to the 0.1 mm the compactor prints.
        let h = h.into_iter().map(|x| (x * 10.0).round() / 10.0).collect();
        (g, h)
    }

    fn spec() -> SpecimenProperties {
        SpecimenProperties { specimen_mass_g: Some(4700.0), mould_diameter_mm: 150.0, gmm: 2.5, final_gmb: Some(2.3) }
    }

    #[test]
    fn locking_points_exact() {
        // Runs after gyration 20: 1,1,2 (gyr 23-24),1,2 (26-27),3 (28-30),2 (31-32),3 (33-35),1...
        let (g, h) = stepped_log(&[1, 1, 2, 1, 2, 3, 2, 3, 1, 1, 1]);
        let c = CompactionCurve::from_heights(g, h, &spec()).unwrap();
        let lp = c.locking_points(0.1).unwrap().unwrap();
        assert_eq!(lp.lp_2_1, Some(23));
        assert_eq!(lp.lp_2_2, Some(26));
        assert_eq!(lp.lp_2_3, Some(28));
        // Original: first run of 3 preceded by a run of >= 2: gyrations 28-30 after 26-27.
        assert_eq!(lp.original, Some(28));
        // 3-2-2: first run of 3 preceded by two runs of >= 2: 33-35 after 31-32 and 28-30.
        assert_eq!(lp.original_3_2_2, Some(33));
        let r = c.analyse(&CompactionParams::default()).unwrap();
        assert_eq!(r.locking_point, Some(23));
        let r = c
            .analyse(&CompactionParams { locking_point_rule: LockingPointRule::TwoThree, ..Default::default() })
            .unwrap();
        assert_eq!(r.locking_point, Some(28));
    }

    #[test]
    fn height_ratio_and_correction_factor() {
        let (g, h) = stepped_log(&[2]);
        let last = *h.last().unwrap();
        let c = CompactionCurve::from_heights(g, h.clone(), &spec()).unwrap();
        assert_relative_eq!(*c.pct_gmm().last().unwrap(), 100.0 * 2.3 / 2.5, max_relative = 1e-14);
        assert_relative_eq!(c.pct_gmm()[0], 100.0 * 2.3 * last / (h[0] * 2.5), max_relative = 1e-14);
        let r = c.analyse(&CompactionParams::default()).unwrap();
        let est = 4700.0 / (std::f64::consts::PI / 4.0 * 150.0f64.powi(2) * last) * 1000.0;
        assert_relative_eq!(r.correction_factor.unwrap(), 2.3 / est, max_relative = 1e-14);
    }

    #[test]
    fn never_reaching_92_is_an_error_not_zero() {
        let c = semilog(70.0, 3.0);
        let r = c.analyse(&CompactionParams::default()).unwrap();
        assert_eq!(r.cei, None);
        assert!(r.warnings.iter().any(|w| w.contains("never reaches 92")));
        let e = c.cei(8, 0.0, 92.0, AreaRule::Trapezoid).unwrap_err();
        assert!(matches!(e, MixDesignError::NeverReaches { .. }), "{e}");
    }

    #[test]
    fn bad_curves_are_refused() {
        assert!(matches!(CompactionCurve::from_pct_gmm(vec![1], vec![80.0]), Err(MixDesignError::TooFewPoints { .. })));
        assert!(matches!(
            CompactionCurve::from_pct_gmm(vec![1, 1], vec![80.0, 81.0]),
            Err(MixDesignError::NotIncreasing { .. })
        ));
        assert!(matches!(
            CompactionCurve::from_pct_gmm(vec![1, 2], vec![80.0, f64::NAN]),
            Err(MixDesignError::NotFinite { .. })
        ));
        assert!(CompactionCurve::from_pct_gmm(vec![1, 2], vec![80.0, 101.0]).is_err());
        assert!(CompactionCurve::from_pct_gmm(vec![1, 2, 3], vec![80.0, 81.0]).is_err());
        let c = CompactionCurve::from_pct_gmm((10..=50).collect(), vec![85.0; 41]).unwrap();
        let e = c.analyse(&CompactionParams::default()).unwrap_err();
        assert!(e.to_string().contains("gyration 8"), "{e}");
        let c = semilog(84.0, 5.5);
        assert!(c.analyse(&CompactionParams::with_levels(100, 8)).is_err());
        assert!(c.analyse(&CompactionParams { height_resolution_mm: 0.0, ..Default::default() }).is_err());
        let s = SpecimenProperties { final_gmb: None, specimen_mass_g: None, ..spec() };
        assert!(CompactionCurve::from_heights(vec![1, 2], vec![120.0, 119.0], &s).is_err());
        let s = SpecimenProperties { final_gmb: Some(2.6), ..spec() };
        assert!(CompactionCurve::from_heights(vec![1, 2], vec![120.0, 119.0], &s).is_err());
        assert!(CompactionCurve::from_heights(vec![1, 2], vec![120.0, -1.0], &spec()).is_err());
    }

    #[test]
    fn sparse_log_interpolates_nini_and_has_no_flat_runs_across_gaps() {
        let g = vec![1, 5, 10, 20, 50, 100];
        let h = vec![130.0, 125.0, 125.0, 120.0, 118.0, 117.0];
        let c = CompactionCurve::from_heights(g, h, &spec()).unwrap();
        let r = c.analyse(&CompactionParams::default()).unwrap();
        assert!(r.initial_density_interpolated);
        assert_eq!(r.locking_point, None);
    }

    proptest::proptest! {
        /// The compaction slope of a + b log10 N is b for any a, b and levels.
        #[test]
        fn slope_invariant(a in 50.0f64..90.0, b in 0.0f64..6.0, nini in 5u32..10, ndes in 50u32..150) {
            let g: Vec<u32> = (1..=160).collect();
            let p: Vec<f64> = g.iter().map(|&n| (a + b * (n as f64).log10()).min(100.0)).collect();
            let c = CompactionCurve::from_pct_gmm(g, p.clone()).unwrap();
            if p[ndes as usize - 1] < 100.0 {
                let (s, _, _, _) = c.compaction_slope(nini, ndes).unwrap();
                proptest::prop_assert!((s - b).abs() < 1e-10 * (1.0 + a));
            }
        }
    }
}
