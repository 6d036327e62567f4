//! Relative density-packing index (RDPI), dissertation Eqs 4.11-4.13.
//!
//! `Diff(d) = P_Dens(d) - P(d)` (Eq 4.11 **corrected**: the printed `P(d) - P_Dens(d)` gives the
//! opposite of the published trend, negative for coarse packings; ERRATA),
//! `RDPI = Diff(HCS) - [Diff(PCS) + Diff(SCS) + Diff(TCS)]` (Eq 4.12), with
//! `P_Dens(d) = 100 (d / D)^0.45` (Eq 4.13). The text sets `D` = NMAS = 9.5 mm for the chapter-4
//! mixtures, which leaves a constant offset of about -2.5 against Table 4.8; `D` = 12.5 mm fits
//! to about +0.4 (notes-ch3-5 section 2). `D` is therefore the explicit parameter `mdl_nmas_mm`.

use crate::bailey::ControlSieves;
use crate::curve::Gradation;
use crate::error::GradationError;
use crate::superpave::mdl_percent_passing;
use serde::Serialize;

/// Sign convention of Eq 4.11.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
pub enum DiffSign {
    /// `P_Dens - P` (corrected; reproduces the published trend).
    #[default]
    Corrected,
    /// `P - P_Dens` (as printed).
    AsPrinted,
}

/// RDPI and its four differences.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rdpi {
    /// The index.
    pub rdpi: f64,
    /// `Diff` at HCS, PCS, SCS, TCS (percentage points).
    pub diffs: [f64; 4],
    /// The MDL size `D` used (mm).
    pub mdl_nmas_mm: f64,
}

/// RDPI of a gradation on Bailey control sieves, with the MDL anchored at `mdl_nmas_mm`.
pub fn rdpi(g: &Gradation, cs: &ControlSieves, mdl_nmas_mm: f64, sign: DiffSign) -> Result<Rdpi, GradationError> {
    let mut diffs = [0.0; 4];
    for (k, s) in [cs.hcs_mm, cs.pcs_mm, cs.scs_mm, cs.tcs_mm].into_iter().enumerate() {
        let d = mdl_percent_passing(s, mdl_nmas_mm)? - g.passing_at(s)?;
        diffs[k] = match sign {
            DiffSign::Corrected => d,
            DiffSign::AsPrinted => -d,
        };
    }
    Ok(Rdpi { rdpi: diffs[0] - (diffs[1] + diffs[2] + diffs[3]), diffs, mdl_nmas_mm })
}
