//! The shape classes of dissertation Tables 5.1-5.3.
//!
//! The class boundaries are definitions, written here once and tested against
//! `fixtures/published/table_5_{1,2,3}_*.csv`. Intervals are lower-inclusive (a value on a
//! boundary belongs to the class above it), and the top interval includes 1.0.

use crate::error::{Result, ShapeError};
use serde::Serialize;

fn check_unit(field: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && (0.0..=1.0 + 1e-12).contains(&value) {
        Ok(())
    } else {
        Err(ShapeError::InvalidParameter { field, value, reason: "a shape ratio must be in [0, 1]" })
    }
}

/// Form class 1 (not elongate/flat) .. 5 (extremely) of Table 5.1 (Blott & Pye 2008), for either
/// elongation or flatness.
pub fn form_class(ratio: f64) -> Result<u8> {
    check_unit("form ratio", ratio)?;
    Ok(match ratio {
        r if r < 0.2 => 5,
        r if r < 0.4 => 4,
        r if r < 0.6 => 3,
        r if r < 0.8 => 2,
        _ => 1,
    })
}

/// Table 5.1 terms for elongation classes 1..=5.
pub const ELONGATION_TERMS: [&str; 5] =
    ["Not elongate", "Slightly elongate", "Moderately elongate", "Very elongate", "Extremely elongate"];
/// Table 5.1 terms for flatness classes 1..=5.
pub const FLATNESS_TERMS: [&str; 5] = ["Not flat", "Slightly flat", "Moderately flat", "Very flat", "Extremely flat"];

/// The "ExFy" designation of Figure 5.2 (elongation class x, flatness class y).
pub fn form_designation(elongation: f64, flatness: f64) -> Result<String> {
    Ok(format!("E{}F{}", form_class(elongation)?, form_class(flatness)?))
}

/// Roundness classification schemes of Table 5.2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum RoundnessScheme {
    /// Russell and Taylor (1937).
    RussellTaylor1937,
    /// Pettijohn (1949).
    Pettijohn1949,
    /// Powers (1953).
    Powers1953,
    /// Blott and Pye (2008).
    BlottPye2008,
}

impl RoundnessScheme {
    /// All schemes, in the table's order.
    pub const ALL: [RoundnessScheme; 4] = [
        RoundnessScheme::RussellTaylor1937,
        RoundnessScheme::Pettijohn1949,
        RoundnessScheme::Powers1953,
        RoundnessScheme::BlottPye2008,
    ];

    /// Lower bounds of the classes, from the most angular present class upward, with its number
    /// (6 = very angular .. 1 = well rounded).
    pub fn lower_bounds(self) -> &'static [(u8, f64)] {
        match self {
            RoundnessScheme::RussellTaylor1937 => &[(5, 0.0), (4, 0.15), (3, 0.30), (2, 0.50), (1, 0.70)],
            RoundnessScheme::Pettijohn1949 => &[(5, 0.0), (4, 0.15), (3, 0.25), (2, 0.40), (1, 0.60)],
            RoundnessScheme::Powers1953 => &[(6, 0.12), (5, 0.17), (4, 0.25), (3, 0.35), (2, 0.49), (1, 0.70)],
            RoundnessScheme::BlottPye2008 => &[(5, 0.0), (4, 0.13), (3, 0.25), (2, 0.50)],
        }
    }

    /// The source as printed in Table 5.2.
    pub fn source(self) -> &'static str {
        match self {
            RoundnessScheme::RussellTaylor1937 => "Russell and Taylor (1937)",
            RoundnessScheme::Pettijohn1949 => "Pettijohn (1949)",
            RoundnessScheme::Powers1953 => "Powers (1953)",
            RoundnessScheme::BlottPye2008 => "Blott and Pye (2008)",
        }
    }
}

/// Roundness class terms R1..R6.
pub const ROUNDNESS_TERMS: [&str; 6] =
    ["Well rounded", "Rounded", "Sub-rounded", "Subangular", "Angular", "Very angular"];

/// Roundness class (1 = well rounded .. 6 = very angular) under a Table 5.2 scheme.
pub fn roundness_class(roundness: f64, scheme: RoundnessScheme) -> Result<u8> {
    check_unit("roundness", roundness)?;
    let b = scheme.lower_bounds();
    if roundness < b[0].1 {
        return Err(ShapeError::InvalidParameter {
            field: "roundness",
            value: roundness,
            reason: "below the scheme's lowest class",
        });
    }
    Ok(b.iter().rev().find(|(_, lo)| roundness >= *lo).map_or(b[0].0, |(c, _)| *c))
}

/// Sphericity class S1 (very high) .. S5 (very low) of Table 5.3 (Riley 1941), as 1..=5.
pub fn sphericity_class(sphericity: f64) -> Result<u8> {
    check_unit("sphericity", sphericity)?;
    Ok(match sphericity {
        s if s < 0.447 => 5,
        s if s < 0.632 => 4,
        s if s < 0.775 => 3,
        s if s < 0.894 => 2,
        _ => 1,
    })
}

/// Table 5.3 descriptions S1..S5.
pub const SPHERICITY_TERMS: [&str; 5] = ["Very High", "High", "Moderate", "Low", "Very Low"];

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn published(name: &str) -> Vec<HashMap<String, String>> {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/published").join(name);
        let mut r = csv::Reader::from_path(&path).unwrap();
        let h = r.headers().unwrap().clone();
        r.records()
            .map(|rec| h.iter().zip(rec.unwrap().iter()).map(|(a, b)| (a.to_string(), b.to_string())).collect())
            .collect()
    }

    fn f(s: &str) -> f64 {
        s.parse().unwrap()
    }

    #[test]
    fn table_5_1_boundaries_and_terms() {
        for row in published("table_5_1_form_classes.csv") {
            let (lo, hi, class) = (f(&row["range_low"]), f(&row["range_high"]), row["class"].parse::<u8>().unwrap());
            assert_eq!(form_class(lo).unwrap(), class, "{row:?}");
            assert_eq!(form_class(0.5 * (lo + hi)).unwrap(), class);
            assert_eq!(form_class(hi - 1e-9).unwrap(), class);
            let terms = if row["quantity"] == "elongation" { ELONGATION_TERMS } else { FLATNESS_TERMS };
            assert_eq!(terms[class as usize - 1], row["term"]);
        }
        assert_eq!(form_designation(0.85, 0.3).unwrap(), "E1F4");
        assert!(form_class(f64::NAN).is_err());
        assert!(form_class(1.5).is_err());
    }

    #[test]
    fn table_5_2_boundaries() {
        let cols = ["R6_very_angular", "R5_angular", "R4_subangular", "R3_subrounded", "R2_rounded", "R1_well_rounded"];
        let rows = published("table_5_2_roundness_classes.csv");
        for scheme in RoundnessScheme::ALL {
            let row = rows.iter().find(|r| r["source"] == scheme.source()).unwrap();
            let mut n = 0;
            for (k, col) in cols.iter().enumerate() {
                let cell = &row[*col];
                if cell.is_empty() {
                    continue;
                }
                let (lo, hi) = cell.split_once('-').unwrap();
                let class = 6 - k as u8;
                assert_eq!(roundness_class(0.5 * (f(lo) + f(hi)), scheme).unwrap(), class, "{scheme:?} {cell}");
                assert_eq!(roundness_class(f(lo), scheme).unwrap(), class);
                n += 1;
            }
            assert_eq!(n, scheme.lower_bounds().len());
        }
        assert!(roundness_class(0.05, RoundnessScheme::Powers1953).is_err());
    }

    #[test]
    fn table_5_3_boundaries() {
        for row in published("table_5_3_sphericity_classes.csv") {
            let class: u8 = row["code"][1..].parse().unwrap();
            let (lo, hi) = (f(&row["sphericity_low"]), f(&row["sphericity_high"]));
            assert_eq!(sphericity_class(lo).unwrap(), class);
            assert_eq!(sphericity_class(0.5 * (lo + hi)).unwrap(), class);
            assert_eq!(SPHERICITY_TERMS[class as usize - 1], row["description"]);
        }
    }
}
