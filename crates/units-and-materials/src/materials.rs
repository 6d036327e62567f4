//! Material records: aggregate stockpile, asphalt binder, mineral filler.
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
    fn packing_density() {
        let d = ca().packing_density_at(1346.0, WaterDensity::default());
        assert!((d - 0.5).abs() < 1e-12);
    }
}
