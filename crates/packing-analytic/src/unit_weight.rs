//! Initial packing densities from unit weights (Eq 2.11).

use crate::error::{in_range, positive, PackingError};

/// Water density used by the dissertation's tables (kg/m3; 997 would change Table 2.3 in the third decimal).
pub const WATER_DENSITY_KG_M3: f64 = 1000.0;

/// Coarse packing density (Eq 2.11a) at the chosen unit weight, as Table 2.3 uses it:
/// `CPD = (CUW% / 100) LUW / (G_sb rho_w)`. Eq 2.11a prints the LUW; the table uses the chosen
/// unit weight, 90-110 % of the LUW.
pub fn coarse_packing_density(
    loose_unit_weight_kg_m3: f64,
    chosen_unit_weight_pct_of_luw: f64,
    bulk_specific_gravity: f64,
    water_density_kg_m3: f64,
) -> Result<f64, PackingError> {
    let ctx = || "coarse packing density (Eq 2.11a)".to_string();
    positive("loose_unit_weight_kg_m3", ctx, loose_unit_weight_kg_m3)?;
    in_range("chosen_unit_weight_pct_of_luw", ctx, chosen_unit_weight_pct_of_luw, 0.0, 200.0, true, "(0, 200]")?;
    positive("bulk_specific_gravity", ctx, bulk_specific_gravity)?;
    positive("water_density_kg_m3", ctx, water_density_kg_m3)?;
    packing_density(
        chosen_unit_weight_pct_of_luw / 100.0 * loose_unit_weight_kg_m3,
        bulk_specific_gravity,
        water_density_kg_m3,
    )
}

/// Fine packing density (Eq 2.11b): `FPD = RUW / (G_sb rho_w)`.
pub fn fine_packing_density(
    rodded_unit_weight_kg_m3: f64,
    bulk_specific_gravity: f64,
    water_density_kg_m3: f64,
) -> Result<f64, PackingError> {
    let ctx = || "fine packing density (Eq 2.11b)".to_string();
    positive("rodded_unit_weight_kg_m3", ctx, rodded_unit_weight_kg_m3)?;
    positive("bulk_specific_gravity", ctx, bulk_specific_gravity)?;
    packing_density(rodded_unit_weight_kg_m3, bulk_specific_gravity, water_density_kg_m3)
}

fn packing_density(uw: f64, gsb: f64, rho_w: f64) -> Result<f64, PackingError> {
    let d = uw / (gsb * rho_w);
    if !(d > 0.0 && d <= 1.0) {
        return Err(PackingError::OutOfRange {
            field: "packing density",
            context: format!("unit weight {uw} kg/m3 over G_sb {gsb} x {rho_w} kg/m3: denser than the solid"),
            value: d,
            range: "(0, 1]",
        });
    }
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    /// Table 2.3 Block1-LUW: 1420.8 / 2692 = 0.528; FA medium 1806.9 / 2572 = 0.7025 (printed 0.703).
    #[test]
    fn eq_2_11() {
        assert_abs_diff_eq!(coarse_packing_density(1420.8, 100.0, 2.692, 1000.0).unwrap(), 0.5278, epsilon = 1e-4);
        assert_abs_diff_eq!(coarse_packing_density(1420.8, 90.0, 2.692, 1000.0).unwrap(), 0.4750, epsilon = 1e-4);
        assert_abs_diff_eq!(fine_packing_density(1806.9, 2.572, 1000.0).unwrap(), 0.7025, epsilon = 1e-4);
        assert!(fine_packing_density(3000.0, 2.5, 1000.0).is_err());
        assert!(coarse_packing_density(f64::NAN, 100.0, 2.692, 1000.0).is_err());
    }
}
