//! The filler/binder design loop at constant air voids and effective binder (dissertation Sec 4.3.1,
//! Figure 4.3, Eqs 4.3-4.9).
//!
//! From trial specimens compacted *without filler* (4-5 % binder), [`first_estimate`] gives the filler
//! and binder for the target VMA and air voids:
//!
//! * Eq 4.3: V_T = W_T / (G_mb gamma_w) (gamma_w = 1 g/cm3: the text's 9.807 kN/m3 is a weight density).
//! * Eq 4.4: VMA_m = 100 - G_mb P_s / G_sb (the printed `G_cb` is G_sb; ERRATA).
//! * Eq 4.5: V_f = (VMA_m - VMA_t) V_T / 100; W_f = V_f G_f gamma_w; W_s = P_s W_T / 100;
//!   %filler = 100 W_f / (W_f + W_s). G_f is the filler's (apparent) specific gravity, 2.800 in Ch. 4.
//! * Eq 4.6: G_se = (100 - P_b) / (100/G_mm - P_b/G_b); P_ba = 100 G_b (G_se - G_sb) / (G_se G_sb), or
//!   the lab's measured P_ba when given.
//! * Eq 4.7, **corrected** (ERRATA; notes-ch3-5 reproduce Table 4.4 to 0.05 cm3 only this way):
//!   V_be = (VMA_t - V_a)/100 V_T (1 - %filler/100); M_be = V_be G_b gamma_w. The printed form divides
//!   by (1 - %filler/100) and omits the /100 of the voids; [`Eq47Reading::Printed`] keeps the division
//!   (with the /100 restored so the units are a volume) for users who want to test it.
//! * Eq 4.8 as printed: M_ba = P_ba/100 (W_s + W_f) (1 - %filler/100).
//! * Eq 4.9: M_obc = M_be + M_ba; P_obc = 100 M_obc / (W_s + W_f + M_obc).
//!
//! Then trial specimens with filler and binder are made and measured; [`adjust`] moves the filler by the
//! remaining VMA excess (Eq 4.5 applied to the new measurement) and the binder by the AASHTO R 35 rule
//! of thumb P_b,new = P_b - 0.4 (V_a,target - V_a) [K: notes-standards section 2.3, unverified against
//! the standard's text]. [`run`] iterates with any source of measurements (a lab, or a model) until Va
//! and VMA are within tolerance.
//!
//! What the text does not give (notes-ch3-5, Table 4.4): the batch masses W_s of the specimens, so
//! %filler, M_ba and P_obc of Table 4.4 cannot be reproduced from the printed data; the trial binder
//! content is "4-5 %" only.

use crate::error::{in_range, MixDesignError};
use serde::{Deserialize, Serialize};

/// Which form of Eq 4.7 to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Eq47Reading {
    /// Multiply by (1 - %filler/100) (ERRATA; reproduces Table 4.4).
    #[default]
    Corrected,
    /// Divide by (1 - %filler/100), as printed.
    Printed,
}

/// Targets of the loop (Ch. 4: VMA 15 % for 9.5 mm NMAS, Va 4 %, filler G 2.800, binder G 1.030).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignTargets {
    /// Target VMA (%), the minimum allowed for the NMAS.
    pub vma_target_pct: f64,
    /// Design air voids (%).
    pub va_target_pct: f64,
    /// Specific gravity of the filler.
    pub filler_specific_gravity: f64,
    /// Density of water in g/cm3 (gamma_w of Eqs 4.3, 4.5, 4.7).
    pub water_density_g_cm3: f64,
    /// Reading of Eq 4.7.
    pub eq_4_7: Eq47Reading,
}

impl Default for DesignTargets {
    fn default() -> Self {
        DesignTargets {
            vma_target_pct: 15.0,
            va_target_pct: 4.0,
            filler_specific_gravity: 2.800,
            water_density_g_cm3: 1.0,
            eq_4_7: Eq47Reading::Corrected,
        }
    }
}

/// A compacted trial specimen (or the mean of replicates) without filler.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialSpecimen {
    /// Total volume V_T (cm3), when measured; else from the mass (Eq 4.3).
    pub total_volume_cm3: Option<f64>,
    /// Specimen mass W_T (g), when known; else V_T G_mb gamma_w.
    pub mass_g: Option<f64>,
    /// Bulk specific gravity.
    pub gmb: f64,
    /// Maximum specific gravity.
    pub gmm: f64,
    /// Binder content of the trial, % by total mix.
    pub pb_pct: f64,
    /// Bulk specific gravity of the aggregate blend.
    pub gsb: f64,
    /// Binder specific gravity.
    pub gb: f64,
    /// Measured VMA (%), when the lab reports it; else Eq 4.4.
    pub vma_pct: Option<f64>,
    /// Measured absorbed binder (% by aggregate), when the lab reports it; else Eq 4.6.
    pub pba_pct: Option<f64>,
}

/// The estimate of one pass of Figure 4.3 (the columns of Table 4.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FillerBinderEstimate {
    /// V_T (cm3).
    pub total_volume_cm3: f64,
    /// W_T (g).
    pub mass_g: f64,
    /// VMA of the specimen the estimate starts from (%).
    pub vma_pct: f64,
    /// V_f (cm3).
    pub filler_volume_cm3: f64,
    /// W_f (g).
    pub filler_mass_g: f64,
    /// W_s (g).
    pub aggregate_mass_g: f64,
    /// %filler = 100 W_f / (W_f + W_s).
    pub percent_filler: f64,
    /// G_se.
    pub gse: f64,
    /// P_ba (% by aggregate).
    pub pba_pct: f64,
    /// V_be (cm3).
    pub eff_binder_volume_cm3: f64,
    /// M_be (g).
    pub eff_binder_mass_g: f64,
    /// M_ba (g).
    pub absorbed_binder_mass_g: f64,
    /// M_obc (g).
    pub total_binder_mass_g: f64,
    /// P_obc (% by total mix).
    pub percent_binder: f64,
    /// Remarks (filler clamped at 0, ...).
    pub warnings: Vec<String>,
}

fn validate_targets(t: &DesignTargets) -> Result<(), MixDesignError> {
    let c = "design targets";
    in_range("vma_target_pct", t.vma_target_pct, 0.0, 50.0, true, "(0, 50]", c)?;
    in_range("va_target_pct", t.va_target_pct, 0.0, t.vma_target_pct, true, "(0, vma_target_pct)", c)?;
    in_range("filler_specific_gravity", t.filler_specific_gravity, 1.0, 5.0, false, "[1, 5]", c)?;
    in_range("water_density_g_cm3", t.water_density_g_cm3, 0.9, 1.1, false, "[0.9, 1.1]", c)?;
    Ok(())
}

/// One pass of Figure 4.3 from a trial without filler (Eqs 4.3-4.9).
pub fn first_estimate(trial: &TrialSpecimen, t: &DesignTargets) -> Result<FillerBinderEstimate, MixDesignError> {
    validate_targets(t)?;
    let c = "trial specimen";
    in_range("gmb", trial.gmb, 1.0, 5.0, false, "[1, 5]", c)?;
    in_range("gmm", trial.gmm, trial.gmb, 5.0, true, "(gmb, 5]", c)?;
    in_range("pb_pct", trial.pb_pct, 0.0, 30.0, true, "(0, 30]", c)?;
    in_range("gsb", trial.gsb, 1.0, 5.0, false, "[1, 5]", c)?;
    in_range("gb", trial.gb, 0.8, 1.5, false, "[0.8, 1.5]", c)?;
    let gw = t.water_density_g_cm3;
    let (vt, wt) = match (trial.total_volume_cm3, trial.mass_g) {
        (Some(v), Some(m)) => (
            in_range("total_volume_cm3", v, 0.0, 1e7, true, "(0, 1e7]", c)?,
            in_range("mass_g", m, 0.0, 1e8, true, "(0, 1e8]", c)?,
        ),
        (Some(v), None) => {
            in_range("total_volume_cm3", v, 0.0, 1e7, true, "(0, 1e7]", c)?;
            (v, v * trial.gmb * gw)
        }
        (None, Some(m)) => {
            in_range("mass_g", m, 0.0, 1e8, true, "(0, 1e8]", c)?;
            (m / (trial.gmb * gw), m) // Eq 4.3
        }
        (None, None) => {
            return Err(MixDesignError::InvalidParams("a trial specimen needs total_volume_cm3 or mass_g".into()))
        }
    };
    let ps = 100.0 - trial.pb_pct;
    let vma = match trial.vma_pct {
        Some(v) => in_range("vma_pct", v, 0.0, 60.0, true, "(0, 60]", c)?,
        None => crate::volumetrics::vma_pct(trial.gmb, ps, trial.gsb), // Eq 4.4
    };
    let gse = crate::volumetrics::gse(trial.gmm, trial.pb_pct, trial.gb); // Eq 4.6
    let pba = match trial.pba_pct {
        Some(p) => in_range("pba_pct", p, -5.0, 10.0, false, "[-5, 10]", c)?,
        None => crate::volumetrics::pba_pct(gse, trial.gsb, trial.gb),
    };
    let ws = ps / 100.0 * wt;
    let mut warnings = Vec::new();
    let mut vf = (vma - t.vma_target_pct) * vt / 100.0; // Eq 4.5
    if vf < 0.0 {
        warnings.push(format!(
            "VMA {vma:.2} % is already below the target {:.2} %: no filler can be removed, filler set to 0",
            t.vma_target_pct
        ));
        vf = 0.0;
    }
    Ok(binder_for(vt, wt, vma, vf, ws, gse, pba, trial.gb, t, warnings))
}

#[allow(clippy::too_many_arguments)]
fn binder_for(
    vt: f64,
    wt: f64,
    vma: f64,
    vf: f64,
    ws: f64,
    gse: f64,
    pba: f64,
    gb: f64,
    t: &DesignTargets,
    warnings: Vec<String>,
) -> FillerBinderEstimate {
    let gw = t.water_density_g_cm3;
    let wf = vf * t.filler_specific_gravity * gw; // Eq 4.5
    let pf = 100.0 * wf / (wf + ws);
    let factor = 1.0 - pf / 100.0;
    let vbe = match t.eq_4_7 {
        Eq47Reading::Corrected => (t.vma_target_pct - t.va_target_pct) / 100.0 * vt * factor,
        Eq47Reading::Printed => (t.vma_target_pct - t.va_target_pct) / 100.0 * vt / factor,
    };
    let mbe = vbe * gb * gw; // Eq 4.7
    let mba = pba / 100.0 * (ws + wf) * factor; // Eq 4.8 as printed
    let mobc = mbe + mba;
    let pobc = 100.0 * mobc / (ws + wf + mobc); // Eq 4.9
    FillerBinderEstimate {
        total_volume_cm3: vt,
        mass_g: wt,
        vma_pct: vma,
        filler_volume_cm3: vf,
        filler_mass_g: wf,
        aggregate_mass_g: ws,
        percent_filler: pf,
        gse,
        pba_pct: pba,
        eff_binder_volume_cm3: vbe,
        eff_binder_mass_g: mbe,
        absorbed_binder_mass_g: mba,
        total_binder_mass_g: mobc,
        percent_binder: pobc,
        warnings,
    }
}

/// What the lab measures on a trial with filler and binder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialMeasurement {
    /// VMA (%).
    pub vma_pct: f64,
    /// Air voids (%).
    pub va_pct: f64,
}

/// A design: the filler and binder to batch, and how the last trial measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignState {
    /// Filler, % of total aggregate (filler included).
    pub percent_filler: f64,
    /// Binder, % by total mix.
    pub percent_binder: f64,
}

/// The next design from the previous one and its measurement: filler moves by the VMA excess
/// (Eq 4.5 on the measurement, as a share of the aggregate mass), binder by the R 35 rule
/// P_b,new = P_b - 0.4 (V_a,target - V_a). `aggregate_volume_ratio` is W_s+W_f per cm3 of specimen
/// (about G_mb P_s / 100) used to turn the filler volume into a percentage.
pub fn adjust(
    previous: &DesignState,
    measured: &TrialMeasurement,
    t: &DesignTargets,
    aggregate_mass_per_cm3: f64,
) -> Result<DesignState, MixDesignError> {
    validate_targets(t)?;
    let c = "trial measurement";
    in_range("vma_pct", measured.vma_pct, 0.0, 60.0, true, "(0, 60]", c)?;
    in_range("va_pct", measured.va_pct, 0.0, measured.vma_pct, false, "[0, vma_pct]", c)?;
    in_range("aggregate_mass_per_cm3", aggregate_mass_per_cm3, 0.5, 5.0, false, "[0.5, 5]", "adjust")?;
    let dvf_per_cm3 = (measured.vma_pct - t.vma_target_pct) / 100.0;
    let dwf_pct = 100.0 * dvf_per_cm3 * t.filler_specific_gravity * t.water_density_g_cm3 / aggregate_mass_per_cm3;
    let pf = (previous.percent_filler + dwf_pct).clamp(0.0, 100.0);
    let pb = previous.percent_binder - 0.4 * (t.va_target_pct - measured.va_pct);
    if pb <= 0.0 {
        return Err(MixDesignError::OutOfRange {
            field: "percent_binder",
            value: pb,
            range: "(0, 100)",
            context: "binder adjustment (Va far above target?)".into(),
        });
    }
    Ok(DesignState { percent_filler: pf, percent_binder: pb })
}

/// The history of [`run`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignLoopReport {
    /// Each trial: design batched and its measurement.
    pub trials: Vec<(DesignState, TrialMeasurement)>,
    /// Va and VMA within tolerance at the last trial.
    pub converged: bool,
}

/// Iterates trials until |Va - target| <= `tol_pct` and |VMA - target| <= `tol_pct` (the dissertation
/// accepted 4 +- 0.2 and 15 +- 0.2), or `max_trials` are spent. `lab` measures a design.
pub fn run(
    start: DesignState,
    t: &DesignTargets,
    aggregate_mass_per_cm3: f64,
    tol_pct: f64,
    max_trials: usize,
    mut lab: impl FnMut(&DesignState) -> Result<TrialMeasurement, MixDesignError>,
) -> Result<DesignLoopReport, MixDesignError> {
    in_range("tol_pct", tol_pct, 0.0, 10.0, true, "(0, 10]", "design loop")?;
    let mut state = start;
    let mut trials = Vec::new();
    for _ in 0..max_trials {
        let m = lab(&state)?;
        let ok = (m.va_pct - t.va_target_pct).abs() <= tol_pct && (m.vma_pct - t.vma_target_pct).abs() <= tol_pct;
        trials.push((state.clone(), m.clone()));
        if ok {
            return Ok(DesignLoopReport { trials, converged: true });
        }
        state = adjust(&state, &m, t, aggregate_mass_per_cm3)?;
    }
    Ok(DesignLoopReport { trials, converged: false })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cp15() -> TrialSpecimen {
        // Table 4.3, CP-15: V_T 2204.54 cm3, Gmb 2.091, Gmm 2.543, VMA 22.8, Pba 1.68.
        TrialSpecimen {
            total_volume_cm3: Some(2204.54),
            mass_g: None,
            gmb: 2.091,
            gmm: 2.543,
            pb_pct: 4.5,
            gsb: 2.6,
            gb: 1.030,
            vma_pct: Some(22.8),
            pba_pct: Some(1.68),
        }
    }

    #[test]
    fn table_4_4_row_by_hand() {
        let e = first_estimate(&cp15(), &DesignTargets::default()).unwrap();
        // V_f = (22.8 - 15) x 2204.54 / 100 = 171.95412 cm3 (Table 4.4: 172.10).
        assert!((e.filler_volume_cm3 - 171.95412).abs() < 1e-9);
        // W_f = 2.8 V_f = 481.471536 g.
        assert!((e.filler_mass_g - 481.471536).abs() < 1e-9);
        // W_T = 2204.54 x 2.091 = 4609.69314 g; W_s = 0.955 W_T = 4402.2569487 g.
        assert!((e.aggregate_mass_g - 4402.2569487).abs() < 1e-6);
        // V_be = 0.11 x 2204.54 x (1 - f), f = W_f / (W_f + W_s).
        let f = 481.471536 / (481.471536 + 4402.2569487);
        assert!((e.eff_binder_volume_cm3 - 0.11 * 2204.54 * (1.0 - f)).abs() < 1e-9);
        assert!((e.eff_binder_mass_g - 1.03 * e.eff_binder_volume_cm3).abs() < 1e-9);
        let m_obc = e.eff_binder_mass_g + e.absorbed_binder_mass_g;
        assert!((e.percent_binder - 100.0 * m_obc / (4402.2569487 + 481.471536 + m_obc)).abs() < 1e-9);
        let p = first_estimate(&cp15(), &DesignTargets { eq_4_7: Eq47Reading::Printed, ..Default::default() }).unwrap();
        assert!(p.eff_binder_volume_cm3 > e.eff_binder_volume_cm3);
    }

    #[test]
    fn loop_converges_on_a_model_lab() {
        // A linear "lab": filler fills 80 % of its volume of VMA; air voids fall 2.3 points per % binder.
        let t = DesignTargets::default();
        let lab = |s: &DesignState| {
            let vma = 19.0 - 0.8 * s.percent_filler * 2.0 / 2.8 * 100.0 / 100.0;
            Ok(TrialMeasurement { vma_pct: vma, va_pct: vma - 2.3 * (s.percent_binder - 1.0) })
        };
        let r = run(DesignState { percent_filler: 4.0, percent_binder: 5.5 }, &t, 2.0, 0.2, 10, lab).unwrap();
        assert!(r.converged, "{r:?}");
        assert!(r.trials.len() <= 6);
    }

    #[test]
    fn bad_trials() {
        let t = DesignTargets::default();
        assert!(first_estimate(&TrialSpecimen { gmb: f64::NAN, ..cp15() }, &t).is_err());
        assert!(first_estimate(&TrialSpecimen { gmm: 2.0, ..cp15() }, &t).is_err());
        assert!(first_estimate(&TrialSpecimen { total_volume_cm3: None, ..cp15() }, &t).is_err());
        assert!(first_estimate(&cp15(), &DesignTargets { va_target_pct: 20.0, ..Default::default() }).is_err());
        let low = first_estimate(&TrialSpecimen { vma_pct: Some(14.0), ..cp15() }, &t).unwrap();
        assert_eq!(low.filler_volume_cm3, 0.0);
        assert!(!low.warnings.is_empty());
        let s = DesignState { percent_filler: 4.0, percent_binder: 0.5 };
        assert!(adjust(&s, &TrialMeasurement { vma_pct: 15.0, va_pct: 0.5 }, &t, 2.0).is_err());
    }
}
