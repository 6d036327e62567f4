//! Superpave gradation rules: NMAS and maximum size, the 0.45-power maximum density line (MDL),
//! and the AASHTO M 323 control points and the (pre-2002) Superpave restricted zone kept as data.
//!
//! * NMAS: one sieve larger than the first sieve that retains more than `threshold_pct` of the
//!   aggregate (retained on that sieve alone). Superpave (AASHTO M 323) uses 10 %; the Bailey
//!   method since 2006 uses 15 % (Pine 2016, cited in the dissertation section 4.2;
//!   notes-standards section 2.5).
//! * Maximum size: one sieve larger than the NMAS (M 323).
//! * MDL: `P(d) = 100 (d / D)^0.45` (dissertation Eq 4.13 with `D` = NMAS; Superpave/FHWA draw it
//!   to the maximum size). The anchor `D` is a parameter ([`MdlAnchor`]), default the maximum size.

use crate::curve::{Gradation, PASSING_EPS_PCT};
use crate::error::GradationError;
use serde::{Deserialize, Serialize};
use units_and_materials::sieves::standard_sieve_near;

/// Whether two sizes name the same sieve: equal, or the same standard sieve within
/// [`units_and_materials::sieves::SIEVE_MATCH_REL_TOL`] (a sieve written 2.38 or 0.08 mm is labelled and checked
/// as #8 or #200, and 1/2 in given as 12.7 mm as the 12.5 mm sieve).
pub fn same_sieve(a_mm: f64, b_mm: f64) -> bool {
    if (a_mm - b_mm).abs() <= 1e-9 * b_mm.abs() {
        return true;
    }
    match (standard_sieve_near(a_mm), standard_sieve_near(b_mm)) {
        (Some(x), Some(y)) => x.size_mm == y.size_mm,
        _ => false,
    }
}

/// NMAS threshold of Superpave / AASHTO M 323 (percent retained on one sieve).
pub const SUPERPAVE_NMAS_THRESHOLD_PCT: f64 = 10.0;
/// NMAS threshold of the Bailey method since 2006 (Pine 2016).
pub const BAILEY_NMAS_THRESHOLD_PCT: f64 = 15.0;

/// The Superpave sieve series used when the maximum size lies above the gradation's top sieve.
pub const SUPERPAVE_SERIES_MM: [f64; 13] = [50.0, 37.5, 25.0, 19.0, 12.5, 9.5, 4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075];

fn check_threshold(threshold_pct: f64) -> Result<(), GradationError> {
    if !threshold_pct.is_finite() || !(0.0..100.0).contains(&threshold_pct) {
        return Err(GradationError::InvalidParameter {
            field: "nmas_threshold_pct",
            value: threshold_pct,
            range: "in [0, 100)",
        });
    }
    Ok(())
}

/// Index of the NMAS sieve in `g.sieves_mm()`.
fn nmas_index(g: &Gradation, threshold_pct: f64) -> Result<usize, GradationError> {
    check_threshold(threshold_pct)?;
    let r = g.retained_per_fraction();
    let first = r
        .iter()
        .position(|&x| x > threshold_pct + PASSING_EPS_PCT)
        .ok_or(GradationError::NmasUndefined { threshold_pct })?;
    if first == 0 {
        return Err(GradationError::NmasAboveTopSieve {
            sieve_mm: g.sieves_mm()[0],
            retained_pct: r[0],
            threshold_pct,
        });
    }
    Ok(first - 1)
}

/// Nominal maximum aggregate size (mm): one sieve larger than the first sieve retaining more
/// than `threshold_pct` % ([`SUPERPAVE_NMAS_THRESHOLD_PCT`] or [`BAILEY_NMAS_THRESHOLD_PCT`]).
/// "One sieve larger" is the next coarser sieve of the gradation itself.
pub fn nmas_mm(g: &Gradation, threshold_pct: f64) -> Result<f64, GradationError> {
    Ok(g.sieves_mm()[nmas_index(g, threshold_pct)?])
}

/// Maximum size (mm): one sieve larger than the NMAS, from the gradation's sieves or, when the
/// NMAS is its top sieve, from [`SUPERPAVE_SERIES_MM`].
pub fn max_size_mm(g: &Gradation, threshold_pct: f64) -> Result<f64, GradationError> {
    let i = nmas_index(g, threshold_pct)?;
    if i > 0 {
        return Ok(g.sieves_mm()[i - 1]);
    }
    let nmas = g.sieves_mm()[0];
    SUPERPAVE_SERIES_MM.iter().rev().copied().find(|&s| s > nmas * 1.0001).ok_or(GradationError::InvalidParameter {
        field: "nmas_mm",
        value: nmas,
        range: "below 50 mm",
    })
}

/// Where the 0.45-power maximum density line reaches 100 %.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MdlAnchor {
    /// At the maximum size (Superpave/FHWA practice; default).
    #[default]
    MaximumSize,
    /// At the NMAS (dissertation Eq 4.13).
    Nmas,
}

/// Percent passing of the maximum density line `100 (d / D)^0.45`, capped at 100 above `D`
/// (dissertation Eq 4.13; Fuller-Thompson with exponent 0.45, FHWA 1962).
pub fn mdl_percent_passing(size_mm: f64, anchor_mm: f64) -> Result<f64, GradationError> {
    for (field, v) in [("size_mm", size_mm), ("mdl_anchor_mm", anchor_mm)] {
        if !v.is_finite() || v <= 0.0 {
            return Err(GradationError::InvalidParameter { field, value: v, range: "finite and > 0" });
        }
    }
    Ok((100.0 * (size_mm / anchor_mm).powf(0.45)).min(100.0))
}

/// Resolves an [`MdlAnchor`] for a gradation (with the NMAS threshold used).
pub fn mdl_anchor_mm(g: &Gradation, anchor: MdlAnchor, threshold_pct: f64) -> Result<f64, GradationError> {
    match anchor {
        MdlAnchor::MaximumSize => max_size_mm(g, threshold_pct),
        MdlAnchor::Nmas => nmas_mm(g, threshold_pct),
    }
}

/// One control point: the passing on `sieve_mm` must lie in `[min, max]` (either may be open).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlPoint {
    /// Sieve in mm.
    pub sieve_mm: f64,
    /// Lower limit (% passing), if any.
    #[serde(default)]
    #[serde(rename(serialize = "min_pct"))]
    pub min: Option<f64>,
    /// Upper limit (% passing), if any.
    #[serde(default)]
    #[serde(rename(serialize = "max_pct"))]
    pub max: Option<f64>,
    /// Whether the number was checked against a public source (`false` = \[K\], unverified).
    #[serde(default)]
    pub verified: bool,
}

impl ControlPoint {
    /// Whether a passing value satisfies this point.
    pub fn contains(&self, percent_passing: f64) -> bool {
        let above_min = match self.min {
            Some(m) => percent_passing >= m - 1e-9,
            None => true,
        };
        let below_max = match self.max {
            Some(m) => percent_passing <= m + 1e-9,
            None => true,
        };
        above_min && below_max
    }
}

/// Control points for one NMAS.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NmasControlPoints {
    /// The NMAS in mm.
    pub nmas_mm: f64,
    /// The points, coarse to fine.
    pub points: Vec<ControlPoint>,
}

impl NmasControlPoints {
    /// The band between the points' lower and upper bounds as a closed polygon in
    /// (sieve mm, % passing): the lower bounds coarse to fine, then the upper bounds fine to coarse;
    /// a point without `min` uses 0, one without `max` 100. Used to draw the restricted zone.
    pub fn polygon(&self) -> Vec<(f64, f64)> {
        let lower = self.points.iter().map(|p| (p.sieve_mm, p.min.unwrap_or(0.0)));
        let upper = self.points.iter().rev().map(|p| (p.sieve_mm, p.max.unwrap_or(100.0)));
        lower.chain(upper).collect()
    }
}

/// A table of control points per NMAS, read from TOML (the format of
/// `data/aashto_m323_control_points.toml`, shipped with the crate).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlPointTable {
    /// Where the numbers come from.
    pub source: String,
    /// One entry per NMAS.
    pub nmas: Vec<NmasControlPoints>,
}

/// The shipped Superpave restricted-zone table, in the control-point format (see the file's
/// header for which numbers are unverified).
pub const RESTRICTED_ZONE_TOML: &str = include_str!("../data/superpave_restricted_zone.toml");

/// The shipped AASHTO M 323 table (see the file's header for which numbers are unverified).
pub const AASHTO_M323_TOML: &str = include_str!("../data/aashto_m323_control_points.toml");

impl ControlPointTable {
    /// The shipped AASHTO M 323 table.
    pub fn aashto_m323() -> ControlPointTable {
        // The shipped file is tested (`shipped_table_parses`); a failure here is a build defect.
        Self::from_toml_str(AASHTO_M323_TOML, "aashto_m323_control_points.toml")
            .unwrap_or_else(|e| panic!("shipped control-point table is invalid: {e}"))
    }

    /// The shipped Superpave restricted zone (removed from M 323 in 2002; an optional overlay).
    /// Each entry's points are the zone's bounds per sieve; [`check_control_points`] on it tells
    /// where a gradation passes *through* the zone (`pass = true` there).
    pub fn superpave_restricted_zone() -> ControlPointTable {
        // The shipped file is tested (`restricted_zone_is_the_mdl_band`); a failure is a build defect.
        Self::from_toml_str(RESTRICTED_ZONE_TOML, "superpave_restricted_zone.toml")
            .unwrap_or_else(|e| panic!("shipped restricted-zone table is invalid: {e}"))
    }

    /// Parses and validates a user table (`context` names the file in errors).
    pub fn from_toml_str(s: &str, context: &str) -> Result<ControlPointTable, GradationError> {
        let t: ControlPointTable =
            toml::from_str(s).map_err(|e| GradationError::Parse { context: context.into(), message: e.to_string() })?;
        for n in &t.nmas {
            if !n.nmas_mm.is_finite() || n.nmas_mm <= 0.0 {
                return Err(GradationError::Parse {
                    context: context.into(),
                    message: format!("nmas_mm must be > 0, got {}", n.nmas_mm),
                });
            }
            for p in &n.points {
                for v in [Some(p.sieve_mm), p.min, p.max].into_iter().flatten() {
                    if !v.is_finite() || v < 0.0 {
                        return Err(GradationError::Parse {
                            context: format!("{context}: NMAS {} mm, sieve {} mm", n.nmas_mm, p.sieve_mm),
                            message: format!("limit must be finite and >= 0, got {v}"),
                        });
                    }
                }
                if let Some(v) = [p.min, p.max].into_iter().flatten().find(|&v| v > 100.0) {
                    return Err(GradationError::Parse {
                        context: format!("{context}: NMAS {} mm, sieve {} mm", n.nmas_mm, p.sieve_mm),
                        message: format!("a limit on percent passing must be <= 100, got {v}"),
                    });
                }
                // By the rule the checks match sieves with: two points on 2.36 and 2.38 mm would both be #8.
                if n.points.iter().filter(|q| same_sieve(q.sieve_mm, p.sieve_mm)).count() > 1 {
                    return Err(GradationError::Parse {
                        context: format!("{context}: NMAS {} mm", n.nmas_mm),
                        message: format!("sieve {} mm has more than one control point", p.sieve_mm),
                    });
                }
                if let (Some(a), Some(b)) = (p.min, p.max) {
                    if a > b || b > 100.0 {
                        return Err(GradationError::Parse {
                            context: format!("{context}: NMAS {} mm, sieve {} mm", n.nmas_mm, p.sieve_mm),
                            message: format!("need min <= max <= 100, got min {a} max {b}"),
                        });
                    }
                }
            }
        }
        Ok(t)
    }

    /// The control points for an NMAS (the same sieve: [`same_sieve`]), if the table has them.
    pub fn for_nmas(&self, nmas_mm: f64) -> Option<&NmasControlPoints> {
        self.nmas.iter().find(|n| same_sieve(n.nmas_mm, nmas_mm))
    }
}

/// Coarse- or fine-graded by the AASHTO M 323 primary control sieve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum GradationClass {
    /// Passing below the PCS limit.
    Coarse,
    /// Passing at or above the PCS limit.
    Fine,
}

/// The M 323 coarse/fine classification of one gradation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Classification {
    /// Coarse or fine.
    pub class: GradationClass,
    /// The primary control sieve for the NMAS (mm); not the Bailey PCS.
    pub pcs_mm: f64,
    /// The limit there (% passing).
    pub limit_pct: f64,
    /// The gradation's passing at the PCS (interpolated if the sieve is missing).
    #[serde(rename = "passing_pct")]
    pub percent_passing: f64,
}

/// M 323 primary control sieve and limit per NMAS: (NMAS mm, PCS mm, % passing). Domain
/// knowledge (\[K\]) from notes-standards-and-tools section 2.2, not checked against the standard's text.
pub const M323_PRIMARY_CONTROL_SIEVES: [(f64, f64, f64); 5] =
    [(37.5, 9.5, 47.0), (25.0, 4.75, 40.0), (19.0, 4.75, 47.0), (12.5, 2.36, 39.0), (9.5, 2.36, 47.0)];

/// Coarse- or fine-graded by M 323: passing at the primary control sieve of the NMAS below its limit
/// is coarse-graded. `None` when the table has no entry for the NMAS (4.75 mm); errors only when the
/// gradation does not cover the PCS.
pub fn classify(g: &Gradation, nmas_mm: f64) -> Result<Option<Classification>, GradationError> {
    let Some(&(_, pcs_mm, limit_pct)) = M323_PRIMARY_CONTROL_SIEVES.iter().find(|(n, _, _)| same_sieve(*n, nmas_mm))
    else {
        return Ok(None);
    };
    let p = g.passing_at(pcs_mm)?;
    let class = if p < limit_pct { GradationClass::Coarse } else { GradationClass::Fine };
    Ok(Some(Classification { class, pcs_mm, limit_pct, percent_passing: p }))
}

/// Result of checking one control point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ControlPointCheck {
    /// The point.
    pub point: ControlPoint,
    /// The gradation's passing there (interpolated if the sieve is missing).
    #[serde(rename = "passing_pct")]
    pub percent_passing: f64,
    /// Whether it is inside the limits.
    pub pass: bool,
    /// Whether the passing is interpolated (no sieve of the gradation is the point's sieve).
    pub interpolated: bool,
}

/// Checks a gradation against control points (sizes outside its sieve range are skipped; see
/// [`control_points_outside`]). A point on a sieve of the gradation ([`same_sieve`]) takes that sieve's passing;
/// otherwise the passing is interpolated and the check says so.
pub fn check_control_points(g: &Gradation, points: &NmasControlPoints) -> Vec<ControlPointCheck> {
    points
        .points
        .iter()
        .filter_map(|p| {
            let on = g.sieves_mm().iter().position(|&s| same_sieve(s, p.sieve_mm));
            let pp = match on {
                Some(k) => Some(g.percent_passing()[k]),
                None => g.passing_at(p.sieve_mm).ok(),
            };
            pp.map(|pp| ControlPointCheck {
                point: *p,
                percent_passing: pp,
                pass: p.contains(pp),
                interpolated: on.is_none(),
            })
        })
        .collect()
}

/// The control points that cannot be checked: their sieve is outside the gradation's sieve range.
pub fn control_points_outside(g: &Gradation, points: &NmasControlPoints) -> Vec<ControlPoint> {
    points
        .points
        .iter()
        .filter(|p| !g.sieves_mm().iter().any(|&s| same_sieve(s, p.sieve_mm)) && g.passing_at(p.sieve_mm).is_err())
        .copied()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nmas_rules() {
        // 12.5 mm mix: 9.5 retains 8 %, 4.75 retains 30 %
        let g = Gradation::new(vec![19.0, 12.5, 9.5, 4.75, 2.36], vec![100.0, 96.0, 88.0, 58.0, 40.0]).unwrap();
        assert_eq!(nmas_mm(&g, 10.0).unwrap(), 9.5);
        assert_eq!(max_size_mm(&g, 10.0).unwrap(), 12.5);
        assert_eq!(nmas_mm(&g, 5.0).unwrap(), 12.5);
        assert_eq!(max_size_mm(&g, 5.0).unwrap(), 19.0);
        assert_eq!(nmas_mm(&g, 3.0).unwrap(), 19.0);
        let over = Gradation::new(vec![19.0, 12.5], vec![95.0, 60.0]).unwrap();
        assert!(matches!(nmas_mm(&over, 3.0), Err(GradationError::NmasAboveTopSieve { .. })));
        let top = Gradation::new(vec![12.5, 9.5, 4.75], vec![100.0, 97.0, 30.0]).unwrap();
        assert_eq!(nmas_mm(&top, 10.0).unwrap(), 9.5);
        let f = Gradation::new(vec![0.6, 0.3, 0.15, 0.075], vec![100.0, 99.4, 97.8, 94.6]).unwrap();
        assert!(matches!(nmas_mm(&f, 10.0), Err(GradationError::NmasUndefined { .. })));
        assert!(nmas_mm(&g, f64::NAN).is_err());
    }

    #[test]
    fn shipped_table_parses() {
        let t = ControlPointTable::aashto_m323();
        assert_eq!(t.nmas.len(), 6);
        let p = t.for_nmas(12.5).unwrap();
        assert!(p.points.iter().any(|p| p.sieve_mm == 2.36 && p.min == Some(28.0)));
        assert!(ControlPointTable::from_toml_str("source = 1", "x").is_err());
    }

    /// Every bound of the shipped restricted zone is the MDL to the maximum size (the Superpave
    /// sieve above the NMAS), rounded to 0.1, plus or minus 0, 2 or 3 points; the band is closed.
    #[test]
    fn restricted_zone_is_the_mdl_band() {
        let t = ControlPointTable::superpave_restricted_zone();
        assert_eq!(t.nmas.len(), 5);
        for n in &t.nmas {
            let k = SUPERPAVE_SERIES_MM.iter().position(|&s| s == n.nmas_mm).unwrap();
            let max_size = SUPERPAVE_SERIES_MM[k - 1];
            for p in &n.points {
                let mdl = (mdl_percent_passing(p.sieve_mm, max_size).unwrap() * 10.0).round() / 10.0;
                let (lo, hi) = (p.min.unwrap(), p.max.unwrap());
                let w = 0.5 * (hi - lo);
                assert!(
                    (0.5 * (lo + hi) - mdl).abs() < 0.051,
                    "NMAS {} sieve {}: {lo}-{hi} vs MDL {mdl}",
                    n.nmas_mm,
                    p.sieve_mm
                );
                assert!([0.0, 2.0, 3.0].iter().any(|&x| (w - x).abs() < 1e-9), "half-width {w}");
            }
            let poly = n.polygon();
            assert_eq!(poly.len(), 2 * n.points.len());
            assert_eq!(poly[0].0, poly[poly.len() - 1].0);
        }
        // A gradation on the MDL passes through the zone; one well below it does not.
        let zone = t.for_nmas(12.5).unwrap();
        let sieves = vec![19.0, 12.5, 9.5, 4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075];
        let on: Vec<f64> = sieves.iter().map(|&d| mdl_percent_passing(d, 19.0).unwrap()).collect();
        let below: Vec<f64> = on.iter().map(|p| p * 0.7).collect();
        let g_on = Gradation::new(sieves.clone(), on).unwrap();
        let g_below = Gradation::new(sieves, below).unwrap();
        assert!(check_control_points(&g_on, zone).iter().filter(|c| c.point.min < c.point.max).all(|c| c.pass));
        assert!(check_control_points(&g_below, zone).iter().all(|c| !c.pass));
    }

    #[test]
    fn m323_classification() {
        let g = Gradation::new(vec![12.5, 9.5, 4.75, 2.36, 0.075], vec![100.0, 95.0, 60.0, 40.0, 5.0]).unwrap();
        let c = classify(&g, 9.5).unwrap().unwrap();
        assert_eq!((c.class, c.pcs_mm, c.limit_pct, c.percent_passing), (GradationClass::Coarse, 2.36, 47.0, 40.0));
        let f = Gradation::new(vec![12.5, 9.5, 4.75, 2.36, 0.075], vec![100.0, 95.0, 75.0, 47.0, 5.0]).unwrap();
        assert_eq!(classify(&f, 9.5).unwrap().unwrap().class, GradationClass::Fine);
        assert_eq!(classify(&g, 4.75).unwrap(), None);
        let short = Gradation::new(vec![25.0, 19.0, 12.5], vec![100.0, 95.0, 80.0]).unwrap();
        assert!(classify(&short, 19.0).is_err());
    }

    #[test]
    fn mdl() {
        assert_eq!(mdl_percent_passing(12.5, 12.5).unwrap(), 100.0);
        assert!((mdl_percent_passing(2.36, 12.5).unwrap() - 100.0 * (2.36f64 / 12.5).powf(0.45)).abs() < 1e-12);
        assert!(mdl_percent_passing(1.0, 0.0).is_err());
    }

    #[test]
    fn a_user_control_point_table_with_a_misspelled_or_repeated_limit_is_refused() {
        let bad_key =
            "source = \"mine\"\n[[nmas]]\nnmas_mm = 9.5\npoints = [ { sieve_mm = 2.36, minimum = 32, max = 67 } ]\n";
        let e = ControlPointTable::from_toml_str(bad_key, "cp.toml").unwrap_err().to_string();
        assert!(e.contains("minimum"), "{e}");
        let twice = "source = \"mine\"\n[[nmas]]\nnmas_mm = 9.5\npoints = [ { sieve_mm = 2.36, min = 32, max = 67 }, \
            { sieve_mm = 2.36, min = 40, max = 45 } ]\n";
        let e = ControlPointTable::from_toml_str(twice, "cp.toml").unwrap_err().to_string();
        assert!(e.contains("2.36") && e.contains("more than one"), "{e}");
        let near = twice.replace("{ sieve_mm = 2.36, min = 40", "{ sieve_mm = 2.38, min = 40");
        let e = ControlPointTable::from_toml_str(&near, "cp.toml").unwrap_err().to_string();
        assert!(e.contains("more than one"), "{e}");
        let over = "source = \"mine\"\n[[nmas]]\nnmas_mm = 9.5\npoints = [ { sieve_mm = 0.075, max = 150 } ]\n";
        let e = ControlPointTable::from_toml_str(over, "cp.toml").unwrap_err().to_string();
        assert!(e.contains("150"), "{e}");
    }
}
