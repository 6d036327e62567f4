//! Material records: aggregate stockpile, asphalt binder, mineral filler; the blend specific gravity.
//!
//! Records are plain data with a `validate` that names the failing field; the gradation of
//! a stockpile is kept here as raw sieve readings so that this crate needs no numerical
//! code (the `gradation` crate validates and analyses it).

use crate::error::{require_in_range, require_positive, MaterialError};
use crate::units::WaterDensity;
use serde::{Deserialize, Serialize};

/// One line of a sieve analysis: opening (mm) and cumulative percent passing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SieveReading {
    /// Sieve opening in mm.
    pub sieve_mm: f64,
    /// Cumulative percent passing (0..=100).
    pub percent_passing: f64,
}

/// An aggregate stockpile as a lab characterises it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AggregateStockpile {
    /// Stockpile name, e.g. `"CA coarse"`.
    pub name: String,
    /// Sieve analysis, coarse to fine.
    pub gradation: Vec<SieveReading>,
    /// Bulk (oven-dry) specific gravity G_sb (AASHTO T 85 / T 84).
    pub bulk_specific_gravity: f64,
    /// Apparent specific gravity G_sa, when measured.
    #[serde(default)]
    pub apparent_specific_gravity: Option<f64>,
    /// Water absorption in percent, when measured.
    #[serde(default)]
    pub absorption_pct: Option<f64>,
    /// Loose unit weight (AASHTO T 19 shoveling) in kg/m3.
    #[serde(default)]
    pub loose_unit_weight_kg_m3: Option<f64>,
    /// Dry-rodded unit weight (AASHTO T 19 rodding) in kg/m3.
    #[serde(default)]
    pub rodded_unit_weight_kg_m3: Option<f64>,
}

impl AggregateStockpile {
    /// Checks every physical field (the gradation itself is validated by `gradation`).
    pub fn validate(&self) -> Result<(), MaterialError> {
        let ctx = format!("stockpile \"{}\"", self.name);
        require_in_range("bulk_specific_gravity", &ctx, self.bulk_specific_gravity, 1.0, 5.0, "[1, 5]")?;
        if let Some(g) = self.apparent_specific_gravity {
            require_in_range("apparent_specific_gravity", &ctx, g, 1.0, 5.0, "[1, 5]")?;
            if g < self.bulk_specific_gravity {
                return Err(MaterialError::OutOfRange {
                    field: "apparent_specific_gravity",
                    context: ctx,
                    value: g,
                    range: ">= bulk_specific_gravity",
                });
            }
        }
        if let Some(a) = self.absorption_pct {
            require_in_range("absorption_pct", &ctx, a, 0.0, 20.0, "[0, 20]")?;
        }
        if let Some(u) = self.loose_unit_weight_kg_m3 {
            require_positive("loose_unit_weight_kg_m3", &ctx, u)?;
        }
        if let Some(u) = self.rodded_unit_weight_kg_m3 {
            require_positive("rodded_unit_weight_kg_m3", &ctx, u)?;
        }
        for r in &self.gradation {
            require_positive("sieve_mm", &ctx, r.sieve_mm)?;
            require_in_range("percent_passing", &ctx, r.percent_passing, 0.0, 100.0, "[0, 100]")?;
        }
        Ok(())
    }

    /// Packing density (solid volume fraction) at a unit weight: `UW / (G_sb rho_w)`
    /// (Eq 2.11 of the dissertation with the unit weight given in kg/m3).
    pub fn packing_density_at(&self, unit_weight_kg_m3: f64, water: WaterDensity) -> f64 {
        unit_weight_kg_m3 / water.density_of(self.bulk_specific_gravity)
    }
}

/// An asphalt binder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Binder {
    /// Grade, e.g. `"PG 64-22"`.
    pub grade: String,
    /// Specific gravity G_b at 25 C (typically 1.01-1.04).
    pub specific_gravity: f64,
}

impl Binder {
    /// Checks the specific gravity.
    pub fn validate(&self) -> Result<(), MaterialError> {
        require_in_range(
            "specific_gravity",
            &format!("binder \"{}\"", self.grade),
            self.specific_gravity,
            0.8,
            1.5,
            "[0.8, 1.5]",
        )
        .map(|_| ())
    }
}

/// A mineral filler (passing 0.075 mm).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MineralFiller {
    /// Name, e.g. `"limestone dust"`.
    pub name: String,
    /// Specific gravity (the dissertation's filler: 2.800).
    pub specific_gravity: f64,
    /// Dry-rodded unit weight in kg/m3, when measured.
    #[serde(default)]
    pub rodded_unit_weight_kg_m3: Option<f64>,
}

impl MineralFiller {
    /// Checks the specific gravity and unit weight.
    pub fn validate(&self) -> Result<(), MaterialError> {
        let ctx = format!("filler \"{}\"", self.name);
        require_in_range("specific_gravity", &ctx, self.specific_gravity, 1.0, 5.0, "[1, 5]")?;
        if let Some(u) = self.rodded_unit_weight_kg_m3 {
            require_positive("rodded_unit_weight_kg_m3", &ctx, u)?;
        }
        Ok(())
    }
}

/// How [`blend_specific_gravity`] takes the weights of the components.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlendWeights {
    /// Masses or mass percents of any total, divided by their sum: `G = sum w_i / sum (w_i / G_i)`
    /// (AASHTO R 35, MS-2 with the blend percents).
    Normalised,
    /// Mass fractions that add up to 1 already: `G = 1 / sum (w_i / G_i)`. Their sum is not formed, so a sum
    /// a little off 1 is not corrected; with fractions summing to exactly 1 this equals [`BlendWeights::Normalised`].
    UnitSum,
}

/// Combined specific gravity of a blend of components by mass, the mass-weighted harmonic mean
/// `G = sum w_i / sum (w_i / G_i)`: `parts` are `(w_i, G_i)`, the mass share `w_i` in the units `weights` names
/// and `G_i` the component's specific gravity (bulk Gsb for the blend's Gsb). Source: AASHTO R 35 (Superpave
/// volumetric design) and the Asphalt Institute MS-2, the combined bulk specific gravity of the aggregate
/// `Gsb = (P_1 + ... + P_n) / (P_1 / G_1 + ... + P_n / G_n)`.
///
/// The one home of this formula: `gradation::blend_specific_gravity` (mass percents summing to 100),
/// `mixdesign::volumetrics::blend_gsb` (R 35 percents, any sum) and `structure_zones::blend_specific_gravity`
/// (mass fractions summing to 1) validate their inputs and call it. It checks nothing itself: with `w_i >= 0`,
/// `G_i > 0`, all finite and `sum w_i > 0` the result is finite and positive; otherwise it may be NaN or infinite
/// (never a panic). The sums run in the order of `parts`.
pub fn blend_specific_gravity(parts: impl IntoIterator<Item = (f64, f64)>, weights: BlendWeights) -> f64 {
    let (mut mass, mut volume) = (0.0, 0.0);
    for (w, g) in parts {
        mass += w;
        volume += w / g;
    }
    match weights {
        BlendWeights::Normalised => mass / volume,
        BlendWeights::UnitSum => 1.0 / volume,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ca() -> AggregateStockpile {
        AggregateStockpile {
            name: "CA".into(),
            gradation: vec![SieveReading { sieve_mm: 12.5, percent_passing: 100.0 }],
            bulk_specific_gravity: 2.692,
            apparent_specific_gravity: None,
            absorption_pct: Some(1.0),
            loose_unit_weight_kg_m3: Some(1400.0),
            rodded_unit_weight_kg_m3: None,
        }
    }

    #[test]
    fn validation_names_field() {
        assert!(ca().validate().is_ok());
        let mut bad = ca();
        bad.bulk_specific_gravity = f64::NAN;
        assert!(bad.validate().unwrap_err().to_string().contains("bulk_specific_gravity"));
        let mut bad = ca();
        bad.gradation[0].percent_passing = 101.0;
        assert!(bad.validate().unwrap_err().to_string().contains("percent_passing"));
        let mut bad = ca();
        bad.apparent_specific_gravity = Some(2.5);
        assert!(bad.validate().is_err());
    }

    #[test]
    fn blend_gravity_is_the_mass_weighted_harmonic_mean() {
        let parts = [(50.0, 2.681), (50.0, 2.442)];
        let g = blend_specific_gravity(parts, BlendWeights::Normalised);
        assert_eq!(g, 100.0 / (50.0 / 2.681 + 50.0 / 2.442));
        // Fractions summing to exactly 1: the two conventions agree to the bit.
        let f = [(0.5, 2.681), (0.5, 2.442)];
        assert_eq!(
            blend_specific_gravity(f, BlendWeights::UnitSum),
            blend_specific_gravity(f, BlendWeights::Normalised)
        );
        // Percents of any total are normalised; fractions off 1 are taken as given.
        let g = blend_specific_gravity([(30.0, 2.6), (30.0, 2.6)], BlendWeights::Normalised);
        assert!((g - 2.6).abs() <= 4.0 * f64::EPSILON * 2.6, "{g}");
        assert!(blend_specific_gravity([(0.4, 2.6), (0.4, 2.6)], BlendWeights::UnitSum) > 2.6);
    }

    #[test]
    fn packing_density() {
        let d = ca().packing_density_at(1346.0, WaterDensity::default());
        assert!((d - 0.5).abs() < 1e-12);
    }
}
