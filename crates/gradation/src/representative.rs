//! Representative size of a stockpile (dissertation section 3.5, Table 4.1): the RRSB size
//! parameter `d_r` of the stockpile's gradation, the size ratio of the binary-mixture model
//! being `sr = D_f / D_c`.
//!
//! The dissertation does not state its fit convention. Unweighted nonlinear least squares on %
//! passing over all sieves (including the 0 and 100 % points) reproduces the published coarse
//! sizes to their printed digits but misses the fine ones by 5-7 %; log-linear interpolation at
//! 63.2 % passing matches the section 3.5 fine stockpile but not the coarse one. Both are
//! offered; the figures and the gap are in docs/REPRODUCTION.md (`cargo xtask reproduce-tables`).

use crate::curve::Gradation;
use crate::error::GradationError;
use crate::rrsb::{fit, RrsbOptions};

/// The 63.2 % passing point of the RRSB curve (`1 - 1/e`).
pub const RRSB_SCALE_PASSING_PCT: f64 = 100.0 * (1.0 - 1.0 / std::f64::consts::E);

/// How the representative size is obtained.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum RepresentativeSizeMethod {
    /// `d_r` of an RRSB fit (default: % passing, all sieves).
    Rrsb(RrsbOptions),
    /// `d_r` of the default RRSB fit (% passing, all sieves): reproduces the coarse sizes.
    #[default]
    RrsbDefault,
    /// The size at 63.2 % passing by log-linear interpolation of the sieve data.
    Interpolated632,
}

/// Representative size (mm) of a gradation.
pub fn representative_size_mm(g: &Gradation, method: &RepresentativeSizeMethod) -> Result<f64, GradationError> {
    match method {
        RepresentativeSizeMethod::Rrsb(o) => Ok(fit(g, o)?.d_r_mm),
        RepresentativeSizeMethod::RrsbDefault => Ok(fit(g, &RrsbOptions::default())?.d_r_mm),
        RepresentativeSizeMethod::Interpolated632 => {
            g.size_at_passing(RRSB_SCALE_PASSING_PCT).ok_or(GradationError::FitDegenerate {
                reason: "the measured curve does not cross 63.2 % passing inside the sieve range".into(),
            })
        }
    }
}
