//! The gradation report printed by `aggpack gradation` (text and JSON; the JSON schema is
//! documented in `docs/json/gradation.md`).

use crate::bailey::{self, ControlSieveOptions, ControlSieves};
use crate::curve::Gradation;
use crate::error::GradationError;
use crate::rdpi::{self, DiffSign};
use crate::rrsb::{self, RrsbOptions, SieveSelection};
use crate::superpave::{self, ControlPointTable, MdlAnchor, BAILEY_NMAS_THRESHOLD_PCT, SUPERPAVE_NMAS_THRESHOLD_PCT};
use serde::Serialize;
use std::fmt::Write as _;
use units_and_materials::sieves::label_for_size;

/// Options of [`GradationReport::build`].
#[derive(Debug, Clone)]
pub struct ReportOptions {
    /// NMAS threshold for `nmas_mm` / `max_size_mm` (default 10 %, Superpave).
    pub nmas_threshold_pct: f64,
    /// NMAS threshold of the Bailey analysis (default 15 %).
    pub bailey_nmas_threshold_pct: f64,
    /// MDL anchor (default maximum size).
    pub mdl_anchor: MdlAnchor,
    /// `D` of the RDPI's maximum density line (Eq 4.13); `None` = the Bailey NMAS, as printed.
    pub rdpi_mdl_nmas_mm: Option<f64>,
    /// RRSB fit options.
    pub rrsb: RrsbOptions,
    /// Control-point table.
    pub control_points: ControlPointTable,
    /// Control sieve options.
    pub control_sieves: ControlSieveOptions,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            nmas_threshold_pct: SUPERPAVE_NMAS_THRESHOLD_PCT,
            bailey_nmas_threshold_pct: BAILEY_NMAS_THRESHOLD_PCT,
            mdl_anchor: MdlAnchor::MaximumSize,
            rdpi_mdl_nmas_mm: None,
            rrsb: RrsbOptions::default(),
            control_points: ControlPointTable::aashto_m323(),
            control_sieves: ControlSieveOptions::default(),
        }
    }
}

impl ReportOptions {
    /// Refuses thresholds outside [0, 100) and sizes that are not finite and > 0 (they would otherwise turn
    /// into notes and a report without its NMAS).
    pub fn validate(&self) -> Result<(), GradationError> {
        let thresholds = [
            ("nmas_threshold_pct", self.nmas_threshold_pct),
            ("bailey_nmas_threshold_pct", self.bailey_nmas_threshold_pct),
        ];
        for (field, v) in thresholds {
            if !(v.is_finite() && (0.0..100.0).contains(&v)) {
                return Err(GradationError::InvalidParameter { field, value: v, range: "[0, 100)" });
            }
        }
        let max_sieve = match self.rrsb.sieves {
            SieveSelection::AtMostMm(m) => Some(m),
            _ => None,
        };
        for (field, v) in [("rdpi_mdl_nmas_mm", self.rdpi_mdl_nmas_mm), ("rrsb max sieve (mm)", max_sieve)] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return Err(GradationError::InvalidParameter { field, value: v, range: "> 0 mm" });
                }
            }
        }
        Ok(())
    }
}

/// One line of the sieve table.
#[derive(Debug, Clone, Serialize)]
pub struct SieveRow {
    /// Sieve (mm).
    pub sieve_mm: f64,
    /// Label, e.g. `"#8 (2.36 mm)"`.
    pub label: String,
    /// Cumulative % passing.
    #[serde(rename = "passing_pct")]
    pub percent_passing: f64,
    /// % retained on this sieve alone.
    #[serde(rename = "retained_pct")]
    pub percent_retained: f64,
    /// MDL % passing (null when no anchor).
    #[serde(rename = "mdl_passing_pct")]
    pub mdl_percent_passing: Option<f64>,
    /// Control point lower limit at this sieve, if any.
    #[serde(rename = "control_min_pct")]
    pub control_min: Option<f64>,
    /// Control point upper limit, if any.
    #[serde(rename = "control_max_pct")]
    pub control_max: Option<f64>,
    /// Whether the passing satisfies the control point (null when none).
    pub control_pass: Option<bool>,
}

/// Bailey part of the report.
#[derive(Debug, Clone, Serialize)]
pub struct BaileyReport {
    /// NMAS by the Bailey threshold.
    pub nmas_mm: f64,
    /// Half sieve.
    pub hcs_mm: f64,
    /// Primary control sieve.
    pub pcs_mm: f64,
    /// Secondary control sieve.
    pub scs_mm: f64,
    /// Tertiary control sieve.
    pub tcs_mm: f64,
    /// CA ratio.
    pub ca_ratio: Option<f64>,
    /// FAc ratio.
    pub fac_ratio: Option<f64>,
    /// FAf ratio.
    pub faf_ratio: Option<f64>,
    /// Ratios of the minus-PCS fraction (fine-graded mixtures): `{hcs_mm,.., ca_ratio, ..}`.
    pub fine_graded: Option<FineGradedReport>,
    /// Recommended ranges of the three ratios for a coarse-graded dense mixture of this NMAS
    /// (E-C044, [`crate::bailey::recommended_ratios`]); null for an NMAS without a table row.
    pub recommended_ranges: Option<crate::bailey::RecommendedRatios>,
}

/// Fine-graded ("new") Bailey ratios.
#[derive(Debug, Clone, Serialize)]
pub struct FineGradedReport {
    /// Control sieves of the minus-PCS fraction.
    pub hcs_mm: f64,
    /// New PCS.
    pub pcs_mm: f64,
    /// New SCS.
    pub scs_mm: f64,
    /// New TCS.
    pub tcs_mm: f64,
    /// New CA ratio.
    pub ca_ratio: f64,
    /// New FAc ratio.
    pub fac_ratio: f64,
    /// New FAf ratio.
    pub faf_ratio: f64,
}

/// RRSB part.
#[derive(Debug, Clone, Serialize)]
pub struct RrsbReport {
    /// Size parameter (mm).
    pub dr_mm: f64,
    /// Spread.
    pub n: f64,
    /// RMS residual (percentage points).
    pub rms_residual_pct: f64,
    /// Sieves fitted.
    pub n_points: usize,
}

/// The full report.
#[derive(Debug, Clone, Serialize)]
pub struct GradationReport {
    /// Name of the gradation, if known.
    pub name: Option<String>,
    /// NMAS (mm) by `nmas_threshold_pct`.
    pub nmas_mm: Option<f64>,
    /// Maximum size (mm).
    pub max_size_mm: Option<f64>,
    /// The threshold used.
    pub nmas_threshold_pct: f64,
    /// MDL anchor size (mm).
    pub mdl_anchor_mm: Option<f64>,
    /// Control-point NMAS used (when the table has the NMAS).
    pub control_points_nmas_mm: Option<f64>,
    /// The control points of the NMAS on sieves the gradation does not have, checked on the interpolated
    /// passing (those outside its sieve range are listed in `notes`).
    pub control_points_interpolated: Vec<superpave::ControlPointCheck>,
    /// The sieves of the Superpave restricted zone (pre-2002 M 323, for the NMAS) at which the
    /// gradation lies inside the zone's bounds; empty when it stays clear, `None` when the shipped
    /// zone table has no entry for the NMAS (4.75 mm, or NMAS undefined).
    pub restricted_zone_inside_mm: Option<Vec<f64>>,
    /// M 323 coarse/fine classification at the primary control sieve of the NMAS (not the Bailey
    /// PCS); `None` for NMAS without an entry (4.75 mm) or when it cannot be computed (see `notes`).
    pub m323_classification: Option<superpave::Classification>,
    /// Sieve table.
    pub sieves: Vec<SieveRow>,
    /// Bailey analysis.
    pub bailey: Option<BaileyReport>,
    /// RRSB fit.
    pub rrsb: Option<RrsbReport>,
    /// RDPI (Eqs 4.11-4.13, corrected sign).
    pub rdpi: Option<f64>,
    /// MDL size used for the RDPI.
    pub rdpi_mdl_nmas_mm: Option<f64>,
    /// Why a section is missing (each an error message).
    pub notes: Vec<String>,
}

impl GradationReport {
    /// Builds the report; sections that cannot be computed are `None` with the reason in `notes`
    /// (a bad option value is an error).
    pub fn build(g: &Gradation, name: Option<String>, o: &ReportOptions) -> Result<GradationReport, GradationError> {
        o.validate()?;
        let mut notes = Vec::new();
        let mut keep = |r: Result<f64, GradationError>, what: &str| match r {
            Ok(v) => Some(v),
            Err(e) => {
                notes.push(format!("{what}: {e}"));
                None
            }
        };
        let nmas = keep(superpave::nmas_mm(g, o.nmas_threshold_pct), "NMAS");
        let max_size = keep(superpave::max_size_mm(g, o.nmas_threshold_pct), "maximum size");
        let anchor = match o.mdl_anchor {
            MdlAnchor::MaximumSize => max_size,
            MdlAnchor::Nmas => nmas,
        };
        let cp = nmas.and_then(|n| o.control_points.for_nmas(n));
        let mut control_points_interpolated = Vec::new();
        if let Some(c) = cp {
            control_points_interpolated =
                superpave::check_control_points(g, c).into_iter().filter(|k| k.interpolated).collect();
            for q in superpave::control_points_outside(g, c) {
                notes.push(format!(
                    "control point on {} not checked: outside the sieves of the gradation [{}, {}] mm",
                    label_for_size(q.sieve_mm),
                    g.finest_mm(),
                    g.coarsest_mm()
                ));
            }
        }
        let zone = nmas.and_then(|n| superpave::ControlPointTable::superpave_restricted_zone().for_nmas(n).cloned());
        let restricted_zone_inside_mm = match zone {
            None => None,
            Some(z) => {
                let checks = superpave::check_control_points(g, &z);
                let guessed: Vec<String> =
                    checks.iter().filter(|c| c.interpolated).map(|c| format!("{}", c.point.sieve_mm)).collect();
                if checks.is_empty() {
                    notes.push("restricted zone: none of its sieves is within the sieves of the gradation".into());
                    None
                } else {
                    if !guessed.is_empty() {
                        notes.push(format!(
                            "restricted zone: the passing at {} mm is interpolated (not sieves of the gradation)",
                            guessed.join(", ")
                        ));
                    }
                    if checks.len() < z.points.len() {
                        notes.push(format!(
                            "restricted zone: {} of its {} sieves are outside the sieves of the gradation",
                            z.points.len() - checks.len(),
                            z.points.len()
                        ));
                    }
                    Some(checks.iter().filter(|c| c.pass).map(|c| c.point.sieve_mm).collect())
                }
            }
        };
        let m323_classification = match nmas.map(|n| superpave::classify(g, n)) {
            Some(Ok(c)) => c,
            Some(Err(e)) => {
                notes.push(format!("M 323 classification: {e}"));
                None
            }
            None => None,
        };
        let mut sieves = Vec::new();
        for ((&s, &p), &r) in g.sieves_mm().iter().zip(g.percent_passing()).zip(&g.retained_per_fraction()) {
            let point = cp.and_then(|c| c.points.iter().find(|q| superpave::same_sieve(s, q.sieve_mm)));
            sieves.push(SieveRow {
                sieve_mm: s,
                label: label_for_size(s),
                percent_passing: p,
                percent_retained: r,
                mdl_percent_passing: anchor.map(|a| superpave::mdl_percent_passing(s, a)).transpose()?,
                control_min: point.and_then(|q| q.min),
                control_max: point.and_then(|q| q.max),
                control_pass: point.map(|q| q.contains(p)),
            });
        }
        let mut notes2 = Vec::new();
        let bailey_nmas = match superpave::nmas_mm(g, o.bailey_nmas_threshold_pct) {
            Ok(v) => Some(v),
            Err(e) => {
                notes2.push(format!("Bailey NMAS: {e}"));
                None
            }
        };
        let mut rdpi_value = None;
        let mut rdpi_d = None;
        let bailey = match bailey_nmas {
            None => None,
            Some(bn) => {
                let cs: ControlSieves = bailey::control_sieves(bn, o.control_sieves)?;
                // Each ratio on its own: one with a vanishing denominator does not take the others with it.
                let [ca, fac, faf]: [Option<f64>; 3] = match bailey::each_ratio(g, &cs) {
                    Ok((_, each)) => {
                        let mut out = [None; 3];
                        for (k, (r, name)) in each.into_iter().zip(["CA", "FAc", "FAf"]).enumerate() {
                            match r {
                                Ok(v) => out[k] = Some(v),
                                Err(e) => notes2.push(format!("Bailey {name} ratio: {e}")),
                            }
                        }
                        out
                    }
                    Err(e) => {
                        notes2.push(format!("Bailey ratios: {e}"));
                        [None; 3]
                    }
                };
                let fcs = bailey::fine_graded_control_sieves(&cs);
                let fine_graded = bailey::fine_graded_ratios(g, &fcs).ok().map(|r| FineGradedReport {
                    hcs_mm: fcs.hcs_mm,
                    pcs_mm: fcs.pcs_mm,
                    scs_mm: fcs.scs_mm,
                    tcs_mm: fcs.tcs_mm,
                    ca_ratio: r.ca_ratio,
                    fac_ratio: r.fac_ratio,
                    faf_ratio: r.faf_ratio,
                });
                let d = o.rdpi_mdl_nmas_mm.unwrap_or(bn);
                match rdpi::rdpi(g, &cs, d, DiffSign::Corrected) {
                    Ok(r) => {
                        rdpi_value = Some(r.rdpi);
                        rdpi_d = Some(d);
                    }
                    Err(e) => notes2.push(format!("RDPI: {e}")),
                }
                Some(BaileyReport {
                    nmas_mm: bn,
                    hcs_mm: cs.hcs_mm,
                    pcs_mm: cs.pcs_mm,
                    scs_mm: cs.scs_mm,
                    tcs_mm: cs.tcs_mm,
                    ca_ratio: ca,
                    fac_ratio: fac,
                    faf_ratio: faf,
                    fine_graded,
                    recommended_ranges: crate::bailey::recommended_ratios(bn),
                })
            }
        };
        let rrsb = match rrsb::fit(g, &o.rrsb) {
            Ok(f) => {
                Some(RrsbReport { dr_mm: f.d_r_mm, n: f.n, rms_residual_pct: f.rms_residual, n_points: f.n_points })
            }
            Err(e) => {
                notes2.push(format!("RRSB fit: {e}"));
                None
            }
        };
        notes.extend(notes2);
        Ok(GradationReport {
            name,
            nmas_mm: nmas,
            max_size_mm: max_size,
            nmas_threshold_pct: o.nmas_threshold_pct,
            mdl_anchor_mm: anchor,
            control_points_nmas_mm: cp.map(|c| c.nmas_mm),
            control_points_interpolated,
            restricted_zone_inside_mm,
            m323_classification,
            sieves,
            bailey,
            rrsb,
            rdpi: rdpi_value,
            rdpi_mdl_nmas_mm: rdpi_d,
            notes,
        })
    }

    /// Human-readable text.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let f = |v: Option<f64>, d: usize| v.map(|x| format!("{x:.d$}")).unwrap_or_else(|| "-".into());
        if let Some(n) = &self.name {
            let _ = writeln!(s, "Gradation: {n}");
        }
        let _ =
            writeln!(s, "{:<22} {:>9} {:>10} {:>8} {:>13}", "sieve", "passing %", "retained %", "MDL %", "control pts");
        for r in &self.sieves {
            let verdict = if r.control_pass == Some(true) { "ok" } else { "OUT" };
            let cp = match (r.control_min, r.control_max) {
                (None, None) => String::new(),
                (Some(a), Some(b)) if a == b => format!("{a:.0} {verdict}"),
                (Some(a), Some(b)) => format!("{a:.0}-{b:.0} {verdict}"),
                (Some(a), None) => format!(">={a:.0} {verdict}"),
                (None, Some(b)) => format!("<={b:.0} {verdict}"),
            };
            let _ = writeln!(
                s,
                "{:<22} {:>9.1} {:>10.1} {:>8} {:>13}",
                r.label,
                r.percent_passing,
                r.percent_retained,
                f(r.mdl_percent_passing, 1),
                cp
            );
        }
        for c in &self.control_points_interpolated {
            let lim = match (c.point.min, c.point.max) {
                (Some(a), Some(b)) => format!("{a:.0}-{b:.0}"),
                (Some(a), None) => format!(">={a:.0}"),
                (None, Some(b)) => format!("<={b:.0}"),
                (None, None) => "none".into(),
            };
            let _ = writeln!(
                s,
                "control point on {} (not a sieve of the gradation): {:.1} % interpolated, limits {lim}: {}",
                label_for_size(c.point.sieve_mm),
                c.percent_passing,
                if c.pass { "ok" } else { "OUT" }
            );
        }
        let _ = writeln!(
            s,
            "NMAS ({:.0} % rule): {} mm; maximum size: {} mm; MDL anchored at {} mm{}",
            self.nmas_threshold_pct,
            f(self.nmas_mm, 2),
            f(self.max_size_mm, 2),
            f(self.mdl_anchor_mm, 2),
            match self.control_points_nmas_mm {
                Some(n) => format!("; control points for NMAS {n} mm"),
                None => "; no control points for this NMAS".into(),
            }
        );
        if let Some(c) = &self.m323_classification {
            let _ = writeln!(
                s,
                "M 323: {}-graded ({:.1} % passing {} mm, limit {} %)",
                match c.class {
                    superpave::GradationClass::Coarse => "coarse",
                    superpave::GradationClass::Fine => "fine",
                },
                c.percent_passing,
                c.pcs_mm,
                c.limit_pct
            );
        }
        if let Some(z) = &self.restricted_zone_inside_mm {
            let at: Vec<String> = z.iter().map(|d| format!("{d}")).collect();
            let _ = writeln!(
                s,
                "Superpave restricted zone (pre-2002 M 323): {}",
                if at.is_empty() { "clear of it".to_string() } else { format!("inside it at {} mm", at.join(", ")) }
            );
        }
        if let Some(b) = &self.bailey {
            let _ = writeln!(
                s,
                "Bailey (NMAS {} mm): HCS {} PCS {} SCS {} TCS {} mm; CA {} FAc {} FAf {}",
                b.nmas_mm,
                b.hcs_mm,
                b.pcs_mm,
                b.scs_mm,
                b.tcs_mm,
                f(b.ca_ratio, 3),
                f(b.fac_ratio, 3),
                f(b.faf_ratio, 3)
            );
            if let Some(fg) = &b.fine_graded {
                let _ = writeln!(
                    s,
                    "  ratios for a fine-graded mix (minus-PCS fraction, {}/{}/{}/{} mm): CA {:.3} FAc {:.3} FAf {:.3}",
                    fg.hcs_mm, fg.pcs_mm, fg.scs_mm, fg.tcs_mm, fg.ca_ratio, fg.fac_ratio, fg.faf_ratio
                );
            }
        }
        if let Some(r) = &self.rrsb {
            let _ = writeln!(
                s,
                "RRSB fit: d_r = {:.4} mm, n = {:.4} (rms residual {:.2} % over {} sieves)",
                r.dr_mm, r.n, r.rms_residual_pct, r.n_points
            );
        }
        if let Some(r) = self.rdpi {
            let _ = writeln!(s, "RDPI (Eq 4.12, corrected sign, MDL D = {} mm): {:.2}", f(self.rdpi_mdl_nmas_mm, 2), r);
        }
        for n in &self.notes {
            let _ = writeln!(s, "note: {n}");
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::superpave::mdl_percent_passing;

    const SIEVES: [f64; 10] = [19.0, 12.5, 9.5, 4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075];

    /// 100 % down to 12.5 mm, 95 % at 9.5 mm (NMAS 9.5 mm), then `scale` times the MDL to 12.5 mm.
    fn scaled_mdl(scale: f64) -> Gradation {
        let p: Vec<f64> = SIEVES
            .iter()
            .map(|&d| match d {
                d if d >= 12.5 => 100.0,
                d if d >= 9.5 => 95.0,
                d => scale * mdl_percent_passing(d, 12.5).unwrap(),
            })
            .collect();
        Gradation::new(SIEVES.to_vec(), p).unwrap()
    }

    /// A 9.5 mm NMAS gradation on the MDL lies inside the restricted zone at every zone sieve with a
    /// band (1.18 and 0.6 mm; the 2.36 and 0.3 mm points have zero width and the MDL is rounded there);
    /// one at 80 % of the MDL is clear of it; a 4.75 mm NMAS has no zone.
    #[test]
    fn restricted_zone_in_the_report() {
        let o = ReportOptions::default();
        let on = GradationReport::build(&scaled_mdl(1.0), None, &o).unwrap();
        assert_eq!(on.nmas_mm, Some(9.5));
        let inside = on.restricted_zone_inside_mm.clone().unwrap();
        assert!(inside.contains(&1.18) && inside.contains(&0.6), "{inside:?}");
        assert!(on.to_text().contains("inside it at"));
        let below = GradationReport::build(&scaled_mdl(0.8), None, &o).unwrap();
        assert_eq!(below.restricted_zone_inside_mm, Some(vec![]));
        assert!(below.to_text().contains("clear of it"));
        // 80 % of the MDL passes 37.8 % at 2.36 mm: coarse-graded (limit 47 %); the MDL itself fine.
        assert_eq!(below.m323_classification.unwrap().class, superpave::GradationClass::Coarse);
        assert_eq!(on.m323_classification.unwrap().class, superpave::GradationClass::Fine);
        assert!(below.to_text().contains("M 323: coarse-graded"));
        let fine = Gradation::new(vec![9.5, 4.75, 2.36, 1.18, 0.075], vec![100.0, 92.0, 70.0, 45.0, 8.0]).unwrap();
        let r = GradationReport::build(&fine, None, &o).unwrap();
        assert_eq!(r.nmas_mm, Some(4.75));
        assert_eq!(r.restricted_zone_inside_mm, None);
    }

    /// Control points are checked on sieves written near their standard size (2.38, 0.08 mm), on the
    /// interpolated passing where the gradation lacks the sieve, and named in a note where it is out of range.
    #[test]
    fn every_control_point_of_the_nmas_is_checked_or_named() {
        let o = ReportOptions::default();
        let near = Gradation::new(
            vec![12.5, 9.5, 4.75, 2.38, 1.18, 0.6, 0.3, 0.15, 0.08],
            vec![100.0, 95.0, 45.0, 20.0, 12.0, 9.0, 7.0, 5.0, 1.0],
        )
        .unwrap();
        let r = GradationReport::build(&near, None, &o).unwrap();
        assert_eq!(r.control_points_nmas_mm, Some(9.5));
        let row = |mm: f64| r.sieves.iter().find(|s| s.sieve_mm == mm).unwrap();
        assert_eq!((row(2.38).control_min, row(2.38).control_pass), (Some(32.0), Some(false)));
        assert_eq!(row(0.08).control_pass, Some(false));
        assert!(r.control_points_interpolated.is_empty());
        let missing = Gradation::new(
            vec![12.5, 9.5, 4.75, 1.18, 0.6, 0.3, 0.15, 0.075],
            vec![100.0, 95.0, 45.0, 12.0, 9.0, 7.0, 5.0, 3.0],
        )
        .unwrap();
        let r = GradationReport::build(&missing, None, &o).unwrap();
        let c = &r.control_points_interpolated;
        assert_eq!(c.len(), 1, "{c:?}");
        assert!(c[0].interpolated && !c[0].pass && c[0].point.sieve_mm == 2.36, "{c:?}");
        assert!(r.to_text().contains("not a sieve of the gradation"), "{}", r.to_text());
        // A gradation that stops at 1.18 mm: the 0.075 mm point is named, not silently dropped.
        let short = Gradation::new(vec![12.5, 9.5, 4.75, 2.36, 1.18], vec![100.0, 95.0, 45.0, 35.0, 20.0]).unwrap();
        let r = GradationReport::build(&short, None, &o).unwrap();
        assert!(r.notes.iter().any(|n| n.contains("#200") && n.contains("not checked")), "{:?}", r.notes);
    }

    #[test]
    fn a_restricted_zone_with_none_of_its_sieves_in_range_is_unknown_not_clear() {
        let g = Gradation::new(vec![12.5, 9.5, 4.75], vec![100.0, 100.0, 20.0]).unwrap();
        let r = GradationReport::build(&g, None, &ReportOptions::default()).unwrap();
        assert_eq!(r.restricted_zone_inside_mm, None);
        assert!(r.notes.iter().any(|n| n.contains("restricted zone")), "{:?}", r.notes);
    }

    #[test]
    fn inch_sieves_are_the_standard_sieves() {
        let f = crate::io::from_toml_str(
            "sieve_unit = \"in\"\nsieves = [0.75, 0.5, 0.375, 0.187]\npercent_passing = [100, 95, 80, 55]\n",
            "in.toml",
        )
        .unwrap();
        assert_eq!(f.gradation.sieves_mm(), &[19.0, 12.5, 9.5, 4.75]);
        let r = GradationReport::build(&f.gradation, None, &ReportOptions::default()).unwrap();
        assert_eq!(r.control_points_nmas_mm, Some(12.5));
    }

    #[test]
    fn bad_options_are_errors_not_notes() {
        let g = Gradation::new(vec![12.5, 9.5, 4.75], vec![100.0, 90.0, 40.0]).unwrap();
        for t in [f64::NAN, 100.0, -1.0] {
            let o = ReportOptions { nmas_threshold_pct: t, ..ReportOptions::default() };
            let e = GradationReport::build(&g, None, &o).unwrap_err().to_string();
            assert!(e.contains("nmas_threshold_pct"), "{e}");
        }
        let o = ReportOptions { rdpi_mdl_nmas_mm: Some(0.0), ..ReportOptions::default() };
        assert!(GradationReport::build(&g, None, &o).unwrap_err().to_string().contains("rdpi_mdl_nmas_mm"));
    }
}
