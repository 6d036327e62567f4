//! The Bailey method (Vavrik, Pine, Carpenter, TRB Circular E-C044, 2002; Pine 2016), as used
//! in the dissertation (sections 2.2.3, 4.2; Eqs 2.12-2.13, 3.15; Table 4.7).
//!
//! * Control sieves: half sieve (HCS) closest to `0.5 NMAS`, primary (PCS) closest to
//!   `0.22 NMAS`, secondary (SCS) closest to `0.22 PCS`, tertiary (TCS) closest to `0.22 SCS`.
//!   By default each factor applies to the sieve found before it ([`ControlSieveChain::FromSieve`],
//!   which reproduces Table 4.7 for every NMAS); the literal reading `0.22^2 NMAS`,
//!   `0.22^3 NMAS` is [`ControlSieveChain::FromNmas`] (it differs at NMAS 37.5: TCS 0.3 instead of 0.6).
//!   The HCS may be the quarter-inch sieve, whose size is a parameter (6.25 mm as Table 4.7
//!   prints, 6.3 in ASTM E11, 6.35 exact); PCS/SCS/TCS come from the Superpave series.
//! * Ratios (coarse-graded): `CA = (P_HCS - P_PCS) / (100 - P_HCS)`, `FAc = P_SCS / P_PCS`,
//!   `FAf = P_TCS / P_SCS`. Fine-graded mixtures use the same ratios on the minus-PCS fraction:
//!   the PCS becomes the new "NMAS" (notes-standards section 2.5).
//! * Volumetric blend design from a chosen unit weight (CUW, % of the coarse aggregate's loose
//!   unit weight), the fine aggregate's rodded unit weight, and mineral filler, with the PCS
//!   correction of E-C044 (notes-ch2 section 2; reproduces Table 2.3): see [`design_blend`].

use crate::blend::{blend, BLEND_SUM_TOL_PCT};
use crate::curve::Gradation;
use crate::error::GradationError;
use crate::superpave::SUPERPAVE_SERIES_MM;
use serde::Serialize;
use units_and_materials::WaterDensity;

/// The Bailey ratio factor (average 2-D void-size factor, E-C044).
pub const BAILEY_FACTOR: f64 = 0.22;

/// The four Bailey control sieves, in mm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ControlSieves {
    /// The NMAS they derive from.
    pub nmas_mm: f64,
    /// Half sieve, closest to `0.5 NMAS`.
    pub hcs_mm: f64,
    /// Primary control sieve, closest to `0.22 NMAS`.
    pub pcs_mm: f64,
    /// Secondary control sieve, closest to `0.22 PCS`.
    pub scs_mm: f64,
    /// Tertiary control sieve, closest to `0.22 SCS`.
    pub tcs_mm: f64,
}

/// How SCS and TCS are derived.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
pub enum ControlSieveChain {
    /// `SCS ~ 0.22 PCS`, `TCS ~ 0.22 SCS` from the sieves found (Pine; Table 4.7).
    #[default]
    FromSieve,
    /// `SCS ~ 0.22^2 NMAS`, `TCS ~ 0.22^3 NMAS`.
    FromNmas,
}

/// Options for [`control_sieves`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ControlSieveOptions {
    /// Size used for the quarter-inch sieve in the half-sieve search (Table 4.7: 6.25 mm).
    pub quarter_inch_mm: f64,
    /// Derivation of SCS and TCS.
    pub chain: ControlSieveChain,
}

impl Default for ControlSieveOptions {
    fn default() -> Self {
        Self { quarter_inch_mm: 6.25, chain: ControlSieveChain::FromSieve }
    }
}

fn closest(series: &[f64], target: f64) -> f64 {
    let mut best = series[0];
    for &s in series {
        if (s - target).abs() < (best - target).abs() {
            best = s;
        }
    }
    best
}

/// Bailey control sieves for an NMAS (closest sieve in absolute size; ties to the larger).
pub fn control_sieves(nmas_mm: f64, opts: ControlSieveOptions) -> Result<ControlSieves, GradationError> {
    if !nmas_mm.is_finite() || nmas_mm <= 0.0 {
        return Err(GradationError::InvalidParameter { field: "nmas_mm", value: nmas_mm, range: "finite and > 0" });
    }
    if !opts.quarter_inch_mm.is_finite() || !(6.0..=6.5).contains(&opts.quarter_inch_mm) {
        return Err(GradationError::InvalidParameter {
            field: "quarter_inch_mm",
            value: opts.quarter_inch_mm,
            range: "in [6.0, 6.5]",
        });
    }
    let mut half_series: Vec<f64> = SUPERPAVE_SERIES_MM.to_vec();
    half_series.push(opts.quarter_inch_mm);
    half_series.sort_by(|a, b| b.total_cmp(a));
    let hcs_mm = closest(&half_series, 0.5 * nmas_mm);
    let pcs_mm = closest(&SUPERPAVE_SERIES_MM, BAILEY_FACTOR * nmas_mm);
    let (scs_mm, tcs_mm) = match opts.chain {
        ControlSieveChain::FromSieve => {
            let scs = closest(&SUPERPAVE_SERIES_MM, BAILEY_FACTOR * pcs_mm);
            (scs, closest(&SUPERPAVE_SERIES_MM, BAILEY_FACTOR * scs))
        }
        ControlSieveChain::FromNmas => (
            closest(&SUPERPAVE_SERIES_MM, BAILEY_FACTOR.powi(2) * nmas_mm),
            closest(&SUPERPAVE_SERIES_MM, BAILEY_FACTOR.powi(3) * nmas_mm),
        ),
    };
    Ok(ControlSieves { nmas_mm, hcs_mm, pcs_mm, scs_mm, tcs_mm })
}

/// Control sieves of a fine-graded mixture: the PCS plays the role of the NMAS, so the new half
/// sieve is closest to `0.5 PCS`, the new PCS is the SCS, the new SCS the TCS and the new TCS is
/// closest to `0.22 TCS` (notes-standards section 2.5; for 12.5 mm: 1.18, 0.6, 0.15, 0.075).
pub fn fine_graded_control_sieves(cs: &ControlSieves) -> ControlSieves {
    let hcs = closest(&SUPERPAVE_SERIES_MM, 0.5 * cs.pcs_mm);
    ControlSieves {
        nmas_mm: cs.pcs_mm,
        hcs_mm: hcs,
        pcs_mm: cs.scs_mm,
        scs_mm: cs.tcs_mm,
        tcs_mm: closest(&SUPERPAVE_SERIES_MM, BAILEY_FACTOR * cs.tcs_mm),
    }
}

/// The three Bailey ratios.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BaileyRatios {
    /// Percent passing on HCS, PCS, SCS, TCS (interpolated where the sieve is missing).
    pub passing_at_control_sieves: [f64; 4],
    /// Coarse-aggregate ratio `(P_HCS - P_PCS) / (100 - P_HCS)`.
    pub ca_ratio: f64,
    /// Coarse portion of the fine aggregate `P_SCS / P_PCS`.
    pub fac_ratio: f64,
    /// Fine portion of the fine aggregate `P_TCS / P_SCS`.
    pub faf_ratio: f64,
}

/// Bailey ratios of a gradation on the given control sieves, on its own percent passing (TRB E-C044:
/// `CA = (P_HCS - P_PCS)/(100 - P_HCS)`, `FAc = P_SCS/P_PCS`, `FAf = P_TCS/P_SCS`).
pub fn ratios(g: &Gradation, cs: &ControlSieves) -> Result<BaileyRatios, GradationError> {
    ratios_scaled(g, cs, 1.0)
}

/// Bailey ratios of the minus-PCS fraction of a fine-graded mixture, on [`fine_graded_control_sieves`]: the
/// passing renormalised to `P / P_PCS * 100` (E-C044's fine-graded analysis; the factor cancels in FAc and
/// FAf, not in CA). `fcs.nmas_mm` is the original PCS.
pub fn fine_graded_ratios(g: &Gradation, fcs: &ControlSieves) -> Result<BaileyRatios, GradationError> {
    let top = if fcs.nmas_mm < g.coarsest_mm() { g.passing_at(fcs.nmas_mm)? } else { 100.0 };
    if top <= 1e-12 {
        return Err(GradationError::InvalidParameter {
            field: "P_PCS",
            value: top,
            range: "> 0 (nothing passes the PCS)",
        });
    }
    ratios_scaled(g, fcs, 100.0 / top)
}

fn ratios_scaled(g: &Gradation, cs: &ControlSieves, scale: f64) -> Result<BaileyRatios, GradationError> {
    let (passing, [ca, fac, faf]) = each_ratio_scaled(g, cs, scale)?;
    Ok(BaileyRatios { passing_at_control_sieves: passing, ca_ratio: ca?, fac_ratio: fac?, faf_ratio: faf? })
}

/// The three ratios of [`ratios`] each on its own: CA, FAc, FAf, each an error only where its own denominator
/// vanishes (100 % passing the HCS for CA, nothing passing the PCS for FAc, nothing passing the SCS for FAf), so
/// that a mixture with nothing passing the PCS still has its CA ratio. Also returns the passing at the four control
/// sieves (HCS, PCS, SCS, TCS).
#[allow(clippy::type_complexity)]
pub fn each_ratio(
    g: &Gradation,
    cs: &ControlSieves,
) -> Result<([f64; 4], [Result<f64, GradationError>; 3]), GradationError> {
    each_ratio_scaled(g, cs, 1.0)
}

#[allow(clippy::type_complexity)]
fn each_ratio_scaled(
    g: &Gradation,
    cs: &ControlSieves,
    scale: f64,
) -> Result<([f64; 4], [Result<f64, GradationError>; 3]), GradationError> {
    let p = |s: f64| g.passing_at(s).map(|v| v * scale);
    let (h, pc, sc, tc) = (p(cs.hcs_mm)?, p(cs.pcs_mm)?, p(cs.scs_mm)?, p(cs.tcs_mm)?);
    let div = |num: f64, den: f64, field: &'static str| -> Result<f64, GradationError> {
        if den <= 1e-12 {
            Err(GradationError::InvalidParameter { field, value: den, range: "> 0 (ratio denominator)" })
        } else {
            Ok(num / den)
        }
    };
    Ok(([h, pc, sc, tc], [div(h - pc, 100.0 - h, "100 - P_HCS"), div(sc, pc, "P_PCS"), div(tc, sc, "P_SCS")]))
}

/// A stockpile in a Bailey blend, coarse or fine. The unit weight is the one the method places
/// it at: the loose unit weight (AASHTO T 19 shovelling) for a coarse stockpile, the dry-rodded
/// unit weight for a fine one ([`BaileyDesign::coarse`], [`BaileyDesign::fine`]).
#[derive(Debug, Clone, Copy)]
pub struct Stockpile<'a> {
    /// Name (for reports).
    pub name: &'a str,
    /// Gradation.
    pub gradation: &'a Gradation,
    /// Share of its group (coarse or fine), % by volume (the shares of a group sum to 100).
    pub share_pct: f64,
    /// Loose (coarse) or dry-rodded (fine) unit weight, kg/m3.
    pub unit_weight_kg_m3: f64,
    /// Bulk specific gravity.
    pub bulk_specific_gravity: f64,
}

/// Mineral filler added to a Bailey blend.
#[derive(Debug, Clone, Copy)]
pub struct FillerAddition<'a> {
    /// Name.
    pub name: &'a str,
    /// Gradation.
    pub gradation: &'a Gradation,
    /// Filler in % of the total aggregate mass, taken from the fine aggregate.
    pub mass_pct: f64,
}

/// The correction at the PCS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
pub enum PcsCorrection {
    /// TRB E-C044: `FA <- FA - CA P_CA(PCS)/100 + FA (100 - P_FA(PCS))/100`, `CA = 100 - FA`
    /// (the fine material in the coarse stockpile counts as fine aggregate and vice versa;
    /// notes-ch2 section 2, reproduces Table 2.3).
    #[default]
    Ec044,
    /// No correction (the proportions from the unit weights alone).
    None,
}

/// Inputs of the Bailey volumetric blend design.
#[derive(Debug, Clone)]
pub struct BaileyDesign<'a> {
    /// Chosen unit weight in % of the coarse loose unit weight (90-110 in the dissertation;
    /// < 90 is a fine-graded mixture).
    pub cuw_pct_of_luw: f64,
    /// Coarse stockpiles, each with its loose unit weight.
    pub coarse: Vec<Stockpile<'a>>,
    /// Fine stockpiles, each with its dry-rodded unit weight.
    pub fine: Vec<Stockpile<'a>>,
    /// Optional mineral filler.
    pub filler: Option<FillerAddition<'a>>,
    /// The primary control sieve at which the correction is made (2.36 mm for the Vavrik mixes).
    pub pcs_mm: f64,
    /// PCS correction.
    pub correction: PcsCorrection,
    /// Water density (the dissertation: 1000 kg/m3).
    pub water: WaterDensity,
}

impl<'a> BaileyDesign<'a> {
    /// A design without filler, with the E-C044 PCS correction and the dissertation's water
    /// density (1000 kg/m3); set [`BaileyDesign::filler`] and the other fields to change them.
    pub fn new(cuw_pct_of_luw: f64, coarse: Vec<Stockpile<'a>>, fine: Vec<Stockpile<'a>>, pcs_mm: f64) -> Self {
        BaileyDesign {
            cuw_pct_of_luw,
            coarse,
            fine,
            filler: None,
            pcs_mm,
            correction: PcsCorrection::Ec044,
            water: WaterDensity::DISSERTATION,
        }
    }
}

/// Result of the Bailey volumetric blend design.
#[derive(Debug, Clone, Serialize)]
pub struct BaileyBlend {
    /// Coarse aggregate, % of aggregate mass (after correction and filler).
    pub coarse_pct: f64,
    /// Fine aggregate, % of aggregate mass.
    pub fine_pct: f64,
    /// Filler, % of aggregate mass.
    pub filler_pct: f64,
    /// Coarse % before the PCS correction.
    pub coarse_pct_uncorrected: f64,
    /// Mass % of each stockpile, in the order coarse..., fine..., filler (JSON: `[{ name, mass_pct }]`).
    #[serde(rename = "stockpiles", serialize_with = "named_mass_pct")]
    pub stockpile_mass_pct: Vec<(String, f64)>,
    /// Coarse packing density `CUW / (G_sb rho_w)` (Eq 2.11a with the CUW, Table 2.3).
    pub coarse_packing_density: f64,
    /// Fine packing density `RUW / (G_sb rho_w)` (Eq 2.11b).
    pub fine_packing_density: f64,
    /// Voids in the coarse aggregate at the CUW, fraction.
    pub voids_in_coarse: f64,
    /// The blended gradation (mass basis).
    pub gradation: Gradation,
}

/// Writes `(name, mass %)` pairs as objects `{ "name": .., "mass_pct": .. }`.
pub fn named_mass_pct<S: serde::Serializer>(pairs: &[(String, f64)], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    #[derive(Serialize)]
    struct Share<'a> {
        name: &'a str,
        mass_pct: f64,
    }
    let mut seq = s.serialize_seq(Some(pairs.len()))?;
    for (name, mass_pct) in pairs {
        seq.serialize_element(&Share { name, mass_pct: *mass_pct })?;
    }
    seq.end()
}

fn check_shares(shares: &[f64], what: &'static str) -> Result<(), GradationError> {
    let s: f64 = shares.iter().sum();
    for (index, &v) in shares.iter().enumerate() {
        if !v.is_finite() || !(0.0..=100.0 + BLEND_SUM_TOL_PCT).contains(&v) {
            return Err(GradationError::BlendProportion { index, name: what.into(), value: v });
        }
    }
    if shares.is_empty() {
        return Err(GradationError::EmptyBlend);
    }
    if (s - 100.0).abs() > crate::blend::BLEND_SUM_TOL_PCT {
        // Named: a Bailey file has two share lists, coarse and fine.
        return Err(GradationError::Parse {
            context: what.into(),
            message: format!("the shares must sum to 100 % (tolerance {}), got {s}", crate::blend::BLEND_SUM_TOL_PCT),
        });
    }
    Ok(())
}

/// Bailey volumetric blend design (E-C044; dissertation section 2.2.3, Eq 2.11; procedure of
/// notes-ch2 section 2):
/// 1. `CUW_i = cuw% LUW_i`; coarse mass per unit volume `M_c = sum s_i CUW_i`; voids in the
///    coarse aggregate `VCA = 1 - sum s_i CUW_i / (G_i rho_w)`.
/// 2. The fine aggregate fills the voids at its rodded unit weight: `M_f = VCA sum t_j RUW_j`.
///    `CA% = 100 M_c / (M_c + M_f)`.
/// 3. PCS correction ([`PcsCorrection`]).
/// 4. Filler: `FA% <- FA% - filler%`.
///
/// Errors: shares not summing to 100, non-positive unit weights or gravities, a CUW leaving no
/// voids, filler exceeding the fine aggregate.
pub fn design_blend(d: &BaileyDesign<'_>) -> Result<BaileyBlend, GradationError> {
    if !d.cuw_pct_of_luw.is_finite() || d.cuw_pct_of_luw <= 0.0 || d.cuw_pct_of_luw > 200.0 {
        return Err(GradationError::InvalidParameter {
            field: "cuw_pct_of_luw",
            value: d.cuw_pct_of_luw,
            range: "in (0, 200]",
        });
    }
    check_shares(&d.coarse.iter().map(|c| c.share_pct).collect::<Vec<_>>(), "coarse share_pct")?;
    check_shares(&d.fine.iter().map(|c| c.share_pct).collect::<Vec<_>>(), "fine share_pct")?;
    let rho_w = d.water.kg_per_m3();
    let pos = |field: &'static str, v: f64| -> Result<f64, GradationError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(GradationError::InvalidParameter { field, value: v, range: "finite and > 0" })
        }
    };
    pos("water_density_kg_m3", rho_w)?;
    pos("pcs_mm", d.pcs_mm)?;
    // Mass per unit volume of each stockpile at its unit weight (times `factor`), and the solid
    // volume fraction they fill.
    let placed = |group: &[Stockpile<'_>], factor: f64, uw_field: &'static str| -> Result<_, GradationError> {
        let mut mass = Vec::with_capacity(group.len());
        let mut solid = 0.0;
        for s in group {
            let m = s.share_pct / 100.0 * (factor * pos(uw_field, s.unit_weight_kg_m3)?);
            solid += m / (pos("bulk_specific_gravity", s.bulk_specific_gravity)? * rho_w);
            mass.push(m);
        }
        Ok((mass, solid))
    };
    let (coarse_mass, solid) = placed(&d.coarse, d.cuw_pct_of_luw / 100.0, "loose_unit_weight_kg_m3")?;
    let vca = 1.0 - solid;
    if vca <= 0.0 {
        return Err(GradationError::InvalidParameter {
            field: "cuw_pct_of_luw",
            value: d.cuw_pct_of_luw,
            range: "low enough to leave voids in the coarse aggregate",
        });
    }
    // The fine aggregate fills the coarse voids at its rodded unit weight.
    let (rodded_mass, fine_solid) = placed(&d.fine, 1.0, "rodded_unit_weight_kg_m3")?;
    let fine_mass: Vec<f64> = rodded_mass.iter().map(|m| vca * m).collect();
    let mc: f64 = coarse_mass.iter().sum();
    let mf: f64 = fine_mass.iter().sum();
    let ca0 = 100.0 * mc / (mc + mf);
    let fa0 = 100.0 - ca0;
    // combined coarse and fine gradations (mass-weighted within each group)
    let cg = blend(&d.coarse.iter().zip(&coarse_mass).map(|(c, m)| (c.gradation, 100.0 * m / mc)).collect::<Vec<_>>())?;
    let fg = blend(&d.fine.iter().zip(&fine_mass).map(|(f, m)| (f.gradation, 100.0 * m / mf)).collect::<Vec<_>>())?;
    let mut fa = match d.correction {
        PcsCorrection::Ec044 => {
            let pc = cg.passing_at(d.pcs_mm)?;
            let pf = fg.passing_at(d.pcs_mm)?;
            fa0 - ca0 * pc / 100.0 + fa0 * (100.0 - pf) / 100.0
        }
        PcsCorrection::None => fa0,
    };
    let ca = 100.0 - fa;
    let filler_pct = match &d.filler {
        Some(f) => {
            if !f.mass_pct.is_finite() || f.mass_pct < 0.0 || f.mass_pct >= fa {
                return Err(GradationError::Parse {
                    context: "filler mass_pct".into(),
                    message: format!(
                        "must be in [0, {fa:.2}) (the fine aggregate % of this blend, which it replaces), got {}",
                        f.mass_pct
                    ),
                });
            }
            f.mass_pct
        }
        None => 0.0,
    };
    fa -= filler_pct;
    let weighted: Vec<(&str, &Gradation, f64)> = d
        .coarse
        .iter()
        .zip(&coarse_mass)
        .map(|(c, m)| (c, ca * m / mc))
        .chain(d.fine.iter().zip(&fine_mass).map(|(f, m)| (f, fa * m / mf)))
        .map(|(s, w)| (s.name, s.gradation, w))
        .chain(d.filler.iter().map(|f| (f.name, f.gradation, filler_pct)))
        .collect();
    let parts: Vec<(String, f64)> = weighted.iter().map(|(n, _, w)| (n.to_string(), *w)).collect();
    let comps: Vec<(&Gradation, f64)> = weighted.iter().map(|(_, g, w)| (*g, *w)).collect();
    let gradation = blend(&comps)?;
    Ok(BaileyBlend {
        coarse_pct: ca,
        fine_pct: fa,
        filler_pct,
        coarse_pct_uncorrected: ca0,
        stockpile_mass_pct: parts,
        coarse_packing_density: solid,
        fine_packing_density: fine_solid,
        voids_in_coarse: vca,
        gradation,
    })
}

/// The shipped table of recommended Bailey ratio ranges (`data/bailey_ratio_ranges.toml`).
pub const RATIO_RANGES_TOML: &str = include_str!("../data/bailey_ratio_ranges.toml");

/// An inclusive range `[min, max]` of a ratio.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RatioRange {
    /// Lower end.
    pub min: f64,
    /// Upper end.
    pub max: f64,
}

impl RatioRange {
    /// Whether `v` lies in the range (ends included).
    pub fn contains(&self, v: f64) -> bool {
        v >= self.min && v <= self.max
    }
}

/// The recommended ranges of the three Bailey ratios of a coarse-graded dense mixture of one NMAS
/// (TRB Circular E-C044, Vavrik, Pine and Carpenter 2002; the table is `data/bailey_ratio_ranges.toml`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RecommendedRatios {
    /// The NMAS of the table row, mm.
    pub nmas_mm: f64,
    /// CA ratio.
    pub ca_ratio: RatioRange,
    /// FAc ratio.
    pub fac_ratio: RatioRange,
    /// FAf ratio.
    pub faf_ratio: RatioRange,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeTable {
    #[allow(dead_code)] // the provenance line of the file
    source: String,
    fac_ratio: [f64; 2],
    faf_ratio: [f64; 2],
    nmas: Vec<RangeRow>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeRow {
    nmas_mm: f64,
    ca_ratio: [f64; 2],
}

fn range(field: &'static str, r: [f64; 2]) -> Result<RatioRange, GradationError> {
    if !(r[0].is_finite() && r[1].is_finite() && 0.0 <= r[0] && r[0] <= r[1]) {
        return Err(GradationError::InvalidParameter { field, value: r[0], range: "finite, >= 0 and <= max" });
    }
    Ok(RatioRange { min: r[0], max: r[1] })
}

/// Parses a table of recommended ratio ranges in the format of `data/bailey_ratio_ranges.toml`
/// (`context` names the file in errors).
pub fn ratio_ranges_from_toml_str(s: &str, context: &str) -> Result<Vec<RecommendedRatios>, GradationError> {
    let t: RangeTable =
        toml::from_str(s).map_err(|e| GradationError::Parse { context: context.into(), message: e.to_string() })?;
    let fac = range("fac_ratio", t.fac_ratio)?;
    let faf = range("faf_ratio", t.faf_ratio)?;
    t.nmas
        .iter()
        .map(|row| {
            if !(row.nmas_mm.is_finite() && row.nmas_mm > 0.0) {
                return Err(GradationError::InvalidParameter {
                    field: "nmas_mm",
                    value: row.nmas_mm,
                    range: "finite and > 0",
                });
            }
            Ok(RecommendedRatios {
                nmas_mm: row.nmas_mm,
                ca_ratio: range("ca_ratio", row.ca_ratio)?,
                fac_ratio: fac,
                faf_ratio: faf,
            })
        })
        .collect()
}

/// The recommended ratio ranges for a coarse-graded dense mixture of NMAS `nmas_mm` from the shipped
/// table (E-C044); `None` for an NMAS the table has no row for (within 0.01 mm).
pub fn recommended_ratios(nmas_mm: f64) -> Option<RecommendedRatios> {
    // The shipped table is tested (`the_shipped_ratio_ranges_parse`); a parse failure gives `None`.
    let rows = ratio_ranges_from_toml_str(RATIO_RANGES_TOML, "bailey_ratio_ranges.toml").ok()?;
    rows.into_iter().find(|r| (r.nmas_mm - nmas_mm).abs() < 0.01)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_ratio_ranges_parse() {
        let rows = ratio_ranges_from_toml_str(RATIO_RANGES_TOML, "bailey_ratio_ranges.toml").unwrap();
        let nmas: Vec<f64> = rows.iter().map(|r| r.nmas_mm).collect();
        assert_eq!(nmas, [37.5, 25.0, 19.0, 12.5, 9.5, 4.75]);
        let r = recommended_ratios(9.5).unwrap();
        assert_eq!((r.ca_ratio.min, r.ca_ratio.max), (0.40, 0.55));
        assert_eq!((r.fac_ratio.min, r.fac_ratio.max, r.faf_ratio.min, r.faf_ratio.max), (0.35, 0.50, 0.35, 0.50));
        assert!(r.ca_ratio.contains(0.40) && r.ca_ratio.contains(0.55) && !r.ca_ratio.contains(0.286));
        assert_eq!(recommended_ratios(6.3), None);
        // The recommended CA ratio falls with the NMAS.
        for w in rows.windows(2) {
            assert!(w[0].ca_ratio.min > w[1].ca_ratio.min, "{:?}", w);
        }
        let bad = "source = \"x\"\nfac_ratio = [0.5, 0.35]\nfaf_ratio = [0.35, 0.5]\nnmas = []\n";
        assert!(matches!(
            ratio_ranges_from_toml_str(bad, "bad.toml"),
            Err(GradationError::InvalidParameter { field: "fac_ratio", .. })
        ));
    }

    #[test]
    fn table_4_7_nmas_12_5() {
        let cs = control_sieves(12.5, ControlSieveOptions::default()).unwrap();
        assert_eq!((cs.hcs_mm, cs.pcs_mm, cs.scs_mm, cs.tcs_mm), (6.25, 2.36, 0.6, 0.15));
        let f = fine_graded_control_sieves(&cs);
        assert_eq!((f.hcs_mm, f.pcs_mm, f.scs_mm, f.tcs_mm), (1.18, 0.6, 0.15, 0.075));
        let lit =
            control_sieves(37.5, ControlSieveOptions { chain: ControlSieveChain::FromNmas, ..Default::default() })
                .unwrap();
        assert_eq!(lit.tcs_mm, 0.3);
        assert!(control_sieves(-1.0, ControlSieveOptions::default()).is_err());
    }

    /// E-C044's CA ratio is on the blend's own passing: (45 - 30) / (100 - 45), not on the passing renormalised
    /// to the NMAS sieve (which gave 0.600 here before).
    #[test]
    fn ca_ratio_is_on_the_blends_own_passing() {
        let g = Gradation::new(
            vec![25.0, 19.0, 12.5, 9.5, 4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075],
            vec![100.0, 95.0, 80.0, 70.0, 45.0, 30.0, 20.0, 14.0, 9.0, 6.0, 4.0],
        )
        .unwrap();
        let cs = control_sieves(9.5, ControlSieveOptions::default()).unwrap();
        assert_eq!((cs.hcs_mm, cs.pcs_mm), (4.75, 2.36));
        let r = ratios(&g, &cs).unwrap();
        assert!((r.ca_ratio - 15.0 / 55.0).abs() < 1e-12, "{r:?}");
        assert!((r.fac_ratio - 14.0 / 30.0).abs() < 1e-12 && (r.faf_ratio - 6.0 / 14.0).abs() < 1e-12);
        // The minus-PCS fraction of a fine-graded analysis is renormalised to P_PCS = 100.
        let f = fine_graded_ratios(&g, &fine_graded_control_sieves(&cs)).unwrap();
        let fcs = fine_graded_control_sieves(&cs);
        let p = |s: f64| g.passing_at(s).unwrap() * 100.0 / 30.0;
        assert!((f.ca_ratio - (p(fcs.hcs_mm) - p(fcs.pcs_mm)) / (100.0 - p(fcs.hcs_mm))).abs() < 1e-12);
    }

    /// Nothing passing the PCS leaves FAc and FAf undefined, not the CA ratio: (40 - 0) / (100 - 40).
    #[test]
    fn each_ratio_stands_on_its_own_denominator() {
        let g = Gradation::new(vec![12.5, 9.5, 4.75, 2.36, 1.18], vec![100.0, 90.0, 40.0, 0.0, 0.0]).unwrap();
        let cs = control_sieves(9.5, ControlSieveOptions::default()).unwrap();
        assert!(ratios(&g, &cs).is_err());
        let (passing, [ca, fac, faf]) = each_ratio(&g, &cs).unwrap();
        assert_eq!(passing[..2], [40.0, 0.0]);
        assert!((ca.unwrap() - 40.0 / 60.0).abs() < 1e-12);
        assert!(fac.unwrap_err().to_string().contains("P_PCS"));
        assert!(faf.unwrap_err().to_string().contains("P_SCS"));
    }
}
