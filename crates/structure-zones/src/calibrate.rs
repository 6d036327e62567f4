//! Fitting the void ratios (e_c, e_f) to observed thresholds, for example DEM or lab results at
//! several size ratios (Table 3.2 states thresholds but not the void ratios behind them).
//!
//! Least squares on the MFF residuals by Nelder-Mead on (ln e_c, ln e_f), which keeps both
//! positive; a threshold that is undefined at a trial point (CDT numerator negative) costs a
//! fixed 100 points. The minimiser is the workspace's shared one ([`numerics::nelder_mead`],
//! Nelder & Mead 1965): initial steps 0.2 in both logarithms, stopped when the simplex is within
//! 1e-10 of its best vertex or after 2000 iterations.

use crate::{BinaryBlend, ZonesError};
use numerics::nelder_mead::{nelder_mead, NelderMead};
use serde::Serialize;

/// Which threshold an observation is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Threshold {
    /// The coarse-dense threshold.
    Cdt,
    /// The dense-fine threshold with this k.
    Dft(f64),
}

/// One observed threshold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Observation {
    /// Size ratio D_f / D_c.
    pub size_ratio: f64,
    /// Which threshold.
    pub threshold: Threshold,
    /// Observed mass of fine fraction (%).
    pub mff_pct: f64,
}

/// Result of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct VoidRatioFit {
    /// Fitted coarse void ratio.
    pub coarse_void_ratio: f64,
    /// Fitted fine void ratio.
    pub fine_void_ratio: f64,
    /// Root-mean-square MFF residual (points).
    pub rms_pct: f64,
    /// Largest absolute residual (points).
    pub max_abs_pct: f64,
    /// Nelder-Mead iterations used.
    pub iterations: usize,
}

/// The model's MFF for an observation.
pub fn predicted_mff(b: &BinaryBlend, t: Threshold) -> Result<f64, ZonesError> {
    match t {
        Threshold::Cdt => b.mff_cdt_pct(),
        Threshold::Dft(k) => b.mff_dft_pct(k),
    }
}

fn residuals(obs: &[Observation], ec: f64, ef: f64, gc: f64, gf: f64) -> Vec<f64> {
    obs.iter()
        .map(|o| {
            BinaryBlend::new(ec, ef, o.size_ratio)
                .and_then(|b| b.with_specific_gravities(gc, gf))
                .and_then(|b| predicted_mff(&b, o.threshold))
                .map(|m| m - o.mff_pct)
                .unwrap_or(100.0)
        })
        .collect()
}

/// Fits (e_c, e_f) to `obs` with gravities `gsb_coarse`, `gsb_fine`, starting from `start`.
pub fn fit_void_ratios(
    obs: &[Observation],
    gsb_coarse: f64,
    gsb_fine: f64,
    start: (f64, f64),
) -> Result<VoidRatioFit, ZonesError> {
    if obs.is_empty() {
        return Err(ZonesError::Calibration { why: "no observations".into() });
    }
    // Refused here, by name: inside the fit a bad gravity would only show as the residual penalty of every point.
    BinaryBlend::new(0.5, 0.5, 0.5)?.with_specific_gravities(gsb_coarse, gsb_fine)?;
    let cost = |p: [f64; 2]| -> f64 {
        residuals(obs, p[0].exp(), p[1].exp(), gsb_coarse, gsb_fine).iter().map(|r| r * r).sum()
    };
    let p0 = [start.0.max(1e-3).ln(), start.1.max(1e-3).ln()];
    let settings = NelderMead { x_tol: 1e-10, max_iterations: 2000, ..NelderMead::new([0.2, 0.2], usize::MAX) };
    let m = nelder_mead(|p: &[f64; 2]| cost(*p), p0, &settings);
    let (best, it) = (m.x, m.iterations);
    let (ec, ef) = (best[0].exp(), best[1].exp());
    let res = residuals(obs, ec, ef, gsb_coarse, gsb_fine);
    let rms = (res.iter().map(|r| r * r).sum::<f64>() / res.len() as f64).sqrt();
    let max = res.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    if !rms.is_finite() || max >= 100.0 {
        return Err(ZonesError::Calibration { why: format!("no valid fit (rms {rms})") });
    }
    Ok(VoidRatioFit { coarse_void_ratio: ec, fine_void_ratio: ef, rms_pct: rms, max_abs_pct: max, iterations: it })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Synthetic thresholds from known void ratios are recovered.
    #[test]
    fn recovers_synthetic_void_ratios() {
        let (ec, ef) = (0.7, 0.45);
        let mut obs = Vec::new();
        for sr in [0.1, 0.15, 0.2, 0.3] {
            let b = BinaryBlend::new(ec, ef, sr).unwrap();
            obs.push(Observation { size_ratio: sr, threshold: Threshold::Cdt, mff_pct: b.mff_cdt_pct().unwrap() });
            obs.push(Observation {
                size_ratio: sr,
                threshold: Threshold::Dft(1.0),
                mff_pct: b.mff_dft_pct(1.0).unwrap(),
            });
        }
        let fit = fit_void_ratios(&obs, 1.0, 1.0, (1.0, 1.0)).unwrap();
        assert!((fit.coarse_void_ratio - ec).abs() < 1e-6, "{fit:?}");
        assert!((fit.fine_void_ratio - ef).abs() < 1e-6, "{fit:?}");
        assert!(fit.rms_pct < 1e-6);
        assert!(fit_void_ratios(&[], 1.0, 1.0, (1.0, 1.0)).is_err());
    }
}
