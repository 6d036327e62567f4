//! The Fourier spectrum of a particle shape (dissertation Eqs 5.6-5.8, after Mollon & Zhao 2014).
//!
//! The normalised spectrum has D0 = 1 (the mean radius), D1 = 0 (mode 1 only moves the centre),
//! three free descriptors D2, D3, D8, and log-log linear decay between them with slopes `a`
//! (modes 4..7) and `b` (modes 9..`max_degree`); Das (2007) proposed a = b = -2.
//!
//! ## Eq 5.8 and its stray "/2"
//! As printed, Eq 5.8 reads D_k = 2^{(a log2(k/3) + log2 D3)/2}, which is sqrt(D3) (k/3)^{a/2}: at
//! k = 3 it gives sqrt(D3), not D3, so the curve jumps. Two readings remove the jump:
//! * [`DecayReading::AmplitudeSlope`] (the default): D_k = D3 (k/3)^a and D_k = D8 (k/8)^b. This is
//!   the form of Mollon's Packing2D (`SpectrumDecay1 = -2` "n = 3 to 7") and of the public
//!   reimplementation jkpierce/mollon-zhao (notes-shape section 0): `a` is the slope of log D_k.
//! * [`DecayReading::HalfSlope`] (project ERRATA): D_k = D3 (k/3)^{a/2} and D_k = D8 (k/8)^{b/2},
//!   i.e. `a` is the slope of the power spectrum log D_k^2.
//!
//! Both are offered and tested; the default follows the two independent implementations.
//!
//! On the sphere the 2D mode k becomes the spherical-harmonic degree l = k, with angular power
//! w_l = 2 D_l^2 (Eq 5.6 corrected per ERRATA: the covariance is sum_k 2 D_k^2 cos(k alpha) in 2D
//! and sum_l 2 D_l^2 P_l(cos alpha) on the sphere; notes-shape section 1).

use crate::error::{Result, ShapeError};
use serde::{Deserialize, Serialize};

/// Which reading of the printed Eq 5.8 decay is used (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DecayReading {
    /// D_k = D3 (k/3)^a, D_k = D8 (k/8)^b (Packing2D, jkpierce; default).
    #[default]
    AmplitudeSlope,
    /// D_k = D3 (k/3)^(a/2), D_k = D8 (k/8)^(b/2) (ERRATA).
    HalfSlope,
}

/// The spectrum parameters of a particle family.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spectrum {
    /// D2: elongation/flatness mode (fraction of the mean radius).
    pub d2: f64,
    /// D3: the first "angularity" mode.
    pub d3: f64,
    /// D8: the roughness mode.
    pub d8: f64,
    /// Slope a of the decay for modes 4..7 (Das 2007: -2).
    pub decay_a: f64,
    /// Slope b of the decay for modes above 8 (Das 2007: -2).
    pub decay_b: f64,
    /// Reading of Eq 5.8.
    pub reading: DecayReading,
    /// Highest spherical-harmonic degree kept. The 2562-vertex mesh (mean edge 0.0755 rad)
    /// resolves degree ~ pi/0.0755 = 42; the dissertation's 64 2D modes cannot all be represented.
    /// Default 24: with a = b = -2 (amplitude reading) the degrees above 24 carry about 3 % of the
    /// point variance of the D8 band, and the fast path's cost grows as (L+1)^2 (the error/time
    /// curve over L is in docs/PERFORMANCE.md). Roundness depends on L, because the curvature
    /// variance of a k^-2 amplitude spectrum grows with every degree kept.
    pub max_degree: usize,
}

impl Default for Spectrum {
    fn default() -> Self {
        Spectrum {
            d2: 0.0,
            d3: 0.0,
            d8: 0.0,
            decay_a: -2.0,
            decay_b: -2.0,
            reading: DecayReading::default(),
            max_degree: 24,
        }
    }
}

impl Spectrum {
    /// A spectrum with the given D2, D3, D8 and the defaults a = b = -2, degree 24.
    pub fn new(d2: f64, d3: f64, d8: f64) -> Self {
        Spectrum { d2, d3, d8, ..Spectrum::default() }
    }

    /// Refuses NaN, infinite or negative descriptors, non-finite slopes and degrees outside 8..=64.
    pub fn validate(&self) -> Result<()> {
        for (field, value) in [("d2", self.d2), ("d3", self.d3), ("d8", self.d8)] {
            if !value.is_finite() {
                return Err(ShapeError::InvalidSpectrum { field, value, reason: "must be finite" });
            }
            if value < 0.0 {
                return Err(ShapeError::InvalidSpectrum { field, value, reason: "an amplitude cannot be negative" });
            }
        }
        for (field, value) in [("decay_a", self.decay_a), ("decay_b", self.decay_b)] {
            if !value.is_finite() {
                return Err(ShapeError::InvalidSpectrum { field, value, reason: "must be finite" });
            }
        }
        if !(8..=64).contains(&self.max_degree) {
            return Err(ShapeError::InvalidSpectrum {
                field: "max_degree",
                value: self.max_degree as f64,
                reason: "must be in 8..=64 (D8 must be represented; 64 is the dissertation's mode count)",
            });
        }
        Ok(())
    }

    /// The amplitudes D_0..=D_max_degree (Eq 5.8 in the chosen reading); D0 = 1, D1 = 0.
    pub fn amplitudes(&self) -> Vec<f64> {
        let (pa, pb) = match self.reading {
            DecayReading::AmplitudeSlope => (self.decay_a, self.decay_b),
            DecayReading::HalfSlope => (0.5 * self.decay_a, 0.5 * self.decay_b),
        };
        (0..=self.max_degree)
            .map(|k| match k {
                0 => 1.0,
                1 => 0.0,
                2 => self.d2,
                3 => self.d3,
                4..=7 => self.d3 * (k as f64 / 3.0).powf(pa),
                8 => self.d8,
                _ => self.d8 * (k as f64 / 8.0).powf(pb),
            })
            .collect()
    }

    /// Angular power w_l = 2 D_l^2 of the radius field for l = 0..=max_degree (w_0 = w_1 = 0:
    /// the mean is fixed to 1 and mode 1 is excluded).
    pub fn angular_power(&self) -> Vec<f64> {
        self.amplitudes().iter().enumerate().map(|(l, d)| if l < 2 { 0.0 } else { 2.0 * d * d }).collect()
    }

    /// Point standard deviation of the radius, sqrt(sum_l 2 D_l^2), relative to the mean radius.
    pub fn point_std(&self) -> f64 {
        self.angular_power().iter().sum::<f64>().sqrt()
    }

    /// The highest degree with non-zero power (0 for the sphere).
    pub fn effective_degree(&self) -> usize {
        self.angular_power().iter().rposition(|&w| w > 0.0).unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn amplitude_slope_reading_is_continuous_at_3_and_8() {
        let s = Spectrum::new(0.2, 0.1, 0.02);
        let d = s.amplitudes();
        assert_eq!(d[0], 1.0);
        assert_eq!(d[1], 0.0);
        assert_eq!(d[3], 0.1);
        assert_relative_eq!(d[6], 0.1 * 0.25, epsilon = 1e-15); // (6/3)^-2
        assert_relative_eq!(d[16], 0.02 * 0.25, epsilon = 1e-15); // (16/8)^-2
    }

    #[test]
    fn half_slope_reading_follows_errata() {
        let s = Spectrum { reading: DecayReading::HalfSlope, ..Spectrum::new(0.2, 0.1, 0.02) };
        let d = s.amplitudes();
        assert_eq!(d[3], 0.1);
        assert_relative_eq!(d[6], 0.1 * 0.5, epsilon = 1e-15); // (6/3)^-1
        assert_relative_eq!(d[16], 0.02 * 0.5, epsilon = 1e-15);
        // the half-slope spectrum decays slower, so it carries more point variance
        assert!(s.point_std() > Spectrum::new(0.2, 0.1, 0.02).point_std());
    }

    #[test]
    fn printed_form_is_discontinuous_which_is_why_it_is_corrected() {
        // As printed: D_k = 2^((a log2(k/3) + log2 D3)/2); at k = 3 this is sqrt(D3) != D3.
        let (a, d3) = (-2.0f64, 0.1f64);
        let printed = |k: f64| 2f64.powf((a * (k / 3.0).log2() + d3.log2()) / 2.0);
        assert_relative_eq!(printed(3.0), d3.sqrt(), epsilon = 1e-15);
        assert!((printed(3.0) - d3).abs() > 0.2);
    }

    #[test]
    fn invalid_spectra_are_refused_by_name() {
        let e = Spectrum::new(-0.1, 0.0, 0.0).validate().unwrap_err();
        assert!(matches!(e, ShapeError::InvalidSpectrum { field: "d2", .. }));
        assert!(Spectrum::new(0.1, f64::NAN, 0.0).validate().is_err());
        assert!(Spectrum { decay_b: f64::INFINITY, ..Spectrum::default() }.validate().is_err());
        assert!(Spectrum { max_degree: 3, ..Spectrum::default() }.validate().is_err());
        assert!(Spectrum::default().validate().is_ok());
        assert_eq!(Spectrum::default().point_std(), 0.0);
        assert_eq!(Spectrum::default().effective_degree(), 0);
    }
}
