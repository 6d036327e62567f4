//! Unit conversions used at the edges (I/O), the water-density convention, and newtypes.
//!
//! Exact definitions: 1 in = 25.4 mm; 1 lb = 0.453 592 37 kg; 1 ft = 0.3048 m;
//! 1 lbf = 4.448 221 615 260 5 N (standard gravity 9.806 65 m/s2).

use serde::{Deserialize, Serialize};

/// Millimetres per inch (exact).
pub const MM_PER_IN: f64 = 25.4;
/// Kilograms per pound (exact, international avoirdupois pound).
pub const KG_PER_LB: f64 = 0.453_592_37;
/// Metres per foot (exact).
pub const M_PER_FT: f64 = 0.3048;
/// Newtons per pound-force (exact with standard gravity).
pub const N_PER_LBF: f64 = 4.448_221_615_260_5;

/// Converts inches to millimetres.
pub fn in_to_mm(inches: f64) -> f64 {
    inches * MM_PER_IN
}
/// Converts millimetres to inches.
pub fn mm_to_in(mm: f64) -> f64 {
    mm / MM_PER_IN
}
/// Converts a density in lb/ft3 to kg/m3 (1 lb/ft3 = 16.018 463 kg/m3).
pub fn lb_per_ft3_to_kg_per_m3(v: f64) -> f64 {
    v * KG_PER_LB / (M_PER_FT * M_PER_FT * M_PER_FT)
}
/// Converts a density in kg/m3 to lb/ft3.
pub fn kg_per_m3_to_lb_per_ft3(v: f64) -> f64 {
    v / lb_per_ft3_to_kg_per_m3(1.0)
}
/// Converts psi (lbf/in2) to kPa (1 psi = 6.894 757 kPa).
pub fn psi_to_kpa(psi: f64) -> f64 {
    psi * N_PER_LBF / (MM_PER_IN * MM_PER_IN * 1e-6) / 1000.0
}
/// Converts kPa to psi.
pub fn kpa_to_psi(kpa: f64) -> f64 {
    kpa / psi_to_kpa(1.0)
}

/// Density of water used to turn specific gravities into densities.
///
/// The dissertation's tables use 1000 kg/m3 (so `G_sb = 2.692` means 2692 kg/m3), which
/// is the default. AASHTO T 166/T 209 use water at 25 C (997.0 kg/m3); pass that
/// explicitly when reproducing lab sheets that do.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WaterDensity(pub f64);

impl WaterDensity {
    /// The dissertation's convention: 1000 kg/m3.
    pub const DISSERTATION: WaterDensity = WaterDensity(1000.0);
    /// Water at 25 C (AASHTO T 166 / T 209 reference temperature): 997.0 kg/m3.
    pub const AT_25C: WaterDensity = WaterDensity(997.0);

    /// Density in kg/m3.
    pub fn kg_per_m3(self) -> f64 {
        self.0
    }
    /// Density in kg/m3 of a material of specific gravity `g`.
    pub fn density_of(self, specific_gravity: f64) -> f64 {
        specific_gravity * self.0
    }
}

impl Default for WaterDensity {
    fn default() -> Self {
        Self::DISSERTATION
    }
}

/// A sieve opening in millimetres (newtype: sieve sizes are mm at the API surface, m inside DEM).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Serialize, Deserialize)]
pub struct SieveMm(pub f64);

impl SieveMm {
    /// Opening in metres.
    pub fn metres(self) -> f64 {
        self.0 * 1e-3
    }
}

/// A percentage in 0..=100 (newtype: percent vs fraction is the commonest mix-up in mix design).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Serialize, Deserialize)]
pub struct Percent(pub f64);

impl Percent {
    /// As a fraction in 0..=1.
    pub fn fraction(self) -> f64 {
        self.0 / 100.0
    }
    /// From a fraction in 0..=1.
    pub fn from_fraction(f: f64) -> Self {
        Percent(f * 100.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn known_conversions() {
        assert_relative_eq!(in_to_mm(0.375), 9.525, max_relative = 1e-15);
        assert_relative_eq!(lb_per_ft3_to_kg_per_m3(1.0), 16.018_463_373_960_14, max_relative = 1e-12);
        assert_relative_eq!(psi_to_kpa(1.0), 6.894_757_293_168_361, max_relative = 1e-12);
        assert_relative_eq!(kpa_to_psi(psi_to_kpa(87.0)), 87.0, max_relative = 1e-14);
        assert_relative_eq!(mm_to_in(in_to_mm(1.5)), 1.5, max_relative = 1e-15);
        assert_relative_eq!(kg_per_m3_to_lb_per_ft3(lb_per_ft3_to_kg_per_m3(100.0)), 100.0, max_relative = 1e-14);
        assert_eq!(WaterDensity::default().density_of(2.692), 2692.0);
    }
}
