//! The standard sieve series (AASHTO M 92 / ASTM E11 wire cloth) in mm, with US names.
//!
//! Source: AASHTO M 92 / ASTM E11 (the ladder of notes-standards-and-tools section 2.1).
//! The quarter-inch sieve is 6.3 mm in E11 (exact 1/4 in is 6.35 mm; the dissertation's
//! Table 4.7 prints 6.25). Other national series (EN 933-2, AS 1152) are user data: build
//! them with [`SieveSeries::new`].

use crate::error::MaterialError;
use serde::{Deserialize, Serialize};

/// One sieve: opening in mm and its US designation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sieve {
    /// Nominal opening in mm.
    pub size_mm: f64,
    /// US designation, e.g. `"#8"` or `"3/8 in"`.
    pub us_name: &'static str,
}

impl Sieve {
    /// The label engineers read: `"#8 (2.36 mm)"`, `"3/8 in (9.5 mm)"`.
    pub fn label(&self) -> String {
        format!("{} ({} mm)", self.us_name, trim_mm(self.size_mm))
    }
}

/// Formats a sieve size without trailing zeros: 2.36 -> "2.36", 25.0 -> "25", 0.075 -> "0.075".
pub fn trim_mm(mm: f64) -> String {
    let s = format!("{mm:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// AASHTO M 92 / ASTM E11 series used in US asphalt practice, coarse to fine.
pub const STANDARD_SIEVES: [Sieve; 16] = [
    Sieve { size_mm: 75.0, us_name: "3 in" },
    Sieve { size_mm: 63.0, us_name: "2 1/2 in" },
    Sieve { size_mm: 50.0, us_name: "2 in" },
    Sieve { size_mm: 37.5, us_name: "1 1/2 in" },
    Sieve { size_mm: 25.0, us_name: "1 in" },
    Sieve { size_mm: 19.0, us_name: "3/4 in" },
    Sieve { size_mm: 12.5, us_name: "1/2 in" },
    Sieve { size_mm: 9.5, us_name: "3/8 in" },
    Sieve { size_mm: 6.3, us_name: "1/4 in" },
    Sieve { size_mm: 4.75, us_name: "#4" },
    Sieve { size_mm: 2.36, us_name: "#8" },
    Sieve { size_mm: 1.18, us_name: "#16" },
    Sieve { size_mm: 0.6, us_name: "#30" },
    Sieve { size_mm: 0.3, us_name: "#50" },
    Sieve { size_mm: 0.15, us_name: "#100" },
    Sieve { size_mm: 0.075, us_name: "#200" },
];

/// Relative tolerance under which a size is taken to be a given nominal sieve
/// (2.38 mm in older tables is the #8 sieve; 0.08 is #200; 6.25/6.35 are 1/4 in).
pub const SIEVE_MATCH_REL_TOL: f64 = 0.07;

/// An ordered sieve series (coarse to fine), standard or user-defined.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SieveSeries {
    sizes_mm: Vec<f64>,
}

impl SieveSeries {
    /// The US standard series of [`STANDARD_SIEVES`].
    pub fn standard() -> Self {
        Self { sizes_mm: STANDARD_SIEVES.iter().map(|s| s.size_mm).collect() }
    }
    /// The standard series without the 1/4 in (6.3 mm) sieve, which many labs do not own.
    pub fn standard_without_quarter_inch() -> Self {
        Self { sizes_mm: STANDARD_SIEVES.iter().map(|s| s.size_mm).filter(|&s| s != 6.3).collect() }
    }
    /// A user series; sizes must be finite, positive and strictly decreasing.
    pub fn new(sizes_mm: Vec<f64>) -> Result<Self, MaterialError> {
        if sizes_mm.is_empty() {
            return Err(MaterialError::MissingField { field: "sieve_mm", context: "sieve series".into() });
        }
        for (i, &s) in sizes_mm.iter().enumerate() {
            crate::error::require_positive("sieve_mm", "sieve series", s)?;
            if i > 0 && s >= sizes_mm[i - 1] {
                return Err(MaterialError::OutOfRange {
                    field: "sieve_mm",
                    context: format!("sieve series after {} mm", sizes_mm[i - 1]),
                    value: s,
                    range: "strictly decreasing sizes",
                });
            }
        }
        Ok(Self { sizes_mm })
    }
    /// Sizes in mm, coarse to fine.
    pub fn sizes_mm(&self) -> &[f64] {
        &self.sizes_mm
    }
    /// The sieve of this series closest to `target_mm` in absolute size (the Bailey
    /// method's "closest sieve"); ties go to the larger sieve.
    pub fn closest_to(&self, target_mm: f64) -> f64 {
        let mut best = self.sizes_mm[0];
        for &s in &self.sizes_mm {
            if (s - target_mm).abs() < (best - target_mm).abs() {
                best = s;
            }
        }
        best
    }
    /// The sieve of this series closest to `target_mm` in log size.
    pub fn closest_to_log(&self, target_mm: f64) -> f64 {
        let lt = target_mm.ln();
        let mut best = self.sizes_mm[0];
        for &s in &self.sizes_mm {
            if (s.ln() - lt).abs() < (best.ln() - lt).abs() {
                best = s;
            }
        }
        best
    }
}

/// Looks up a sieve by size: the standard sieve within [`SIEVE_MATCH_REL_TOL`] of `size_mm`.
pub fn standard_sieve_near(size_mm: f64) -> Option<Sieve> {
    STANDARD_SIEVES.iter().copied().find(|s| ((s.size_mm - size_mm) / s.size_mm).abs() <= SIEVE_MATCH_REL_TOL)
}

/// US label of a size: `"#8 (2.36 mm)"` when it is a standard sieve, else `"2.2 mm"`.
pub fn label_for_size(size_mm: f64) -> String {
    match standard_sieve_near(size_mm) {
        Some(s) if (s.size_mm - size_mm).abs() < 1e-9 => s.label(),
        Some(s) => format!("{} ({} mm)", s.us_name, trim_mm(size_mm)),
        None => format!("{} mm", trim_mm(size_mm)),
    }
}

/// Parses a sieve designation: a number of mm (`"2.36"`, `"2.36 mm"`), a US number
/// (`"#8"`, `"No. 8"`), or inches (`"3/8 in"`, `"1/2\""`, `"1 1/2 in"`).
pub fn parse_sieve(name: &str) -> Result<f64, MaterialError> {
    let t = name.trim();
    let unknown = || MaterialError::UnknownSieve { name: name.to_string() };
    let norm = t.to_ascii_lowercase().replace("no.", "#").replace("no ", "#").replace(' ', "");
    if let Some(num) = norm.strip_prefix('#') {
        let want = format!("#{num}");
        return STANDARD_SIEVES.iter().find(|s| s.us_name == want).map(|s| s.size_mm).ok_or_else(unknown);
    }
    if let Some(body) = norm.strip_suffix("mm") {
        let v: f64 = body.parse().map_err(|_| unknown())?;
        return if v.is_finite() && v > 0.0 { Ok(v) } else { Err(unknown()) };
    }
    let inch_body = norm.strip_suffix("in").or_else(|| norm.strip_suffix('"'));
    if let Some(body) = inch_body {
        for s in STANDARD_SIEVES.iter() {
            if s.us_name.ends_with(" in") && s.us_name.replace(' ', "").trim_end_matches("in") == body {
                return Ok(s.size_mm);
            }
        }
        return Err(unknown());
    }
    let v: f64 = norm.parse().map_err(|_| unknown())?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(unknown())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_and_parsing() {
        assert_eq!(label_for_size(2.36), "#8 (2.36 mm)");
        assert_eq!(label_for_size(9.5), "3/8 in (9.5 mm)");
        assert_eq!(label_for_size(2.38), "#8 (2.38 mm)");
        assert_eq!(parse_sieve("#8").unwrap(), 2.36);
        assert_eq!(parse_sieve("No. 200").unwrap(), 0.075);
        assert_eq!(parse_sieve("3/8 in").unwrap(), 9.5);
        assert_eq!(parse_sieve("1 1/2 in").unwrap(), 37.5);
        assert_eq!(parse_sieve("12.5 mm").unwrap(), 12.5);
        assert!(parse_sieve("#7").is_err());
        assert!(parse_sieve("NaN").is_err());
        assert!(parse_sieve("-3").is_err());
    }

    #[test]
    fn series_validation_and_closest() {
        assert!(SieveSeries::new(vec![4.75, 9.5]).is_err());
        assert!(SieveSeries::new(vec![]).is_err());
        let s = SieveSeries::standard();
        assert_eq!(s.closest_to(0.22 * 12.5), 2.36);
        assert_eq!(s.closest_to(0.5 * 19.0), 9.5);
        for w in STANDARD_SIEVES.windows(2) {
            assert!(w[0].size_mm > w[1].size_mm);
        }
    }
}
