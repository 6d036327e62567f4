//! The aggregate skeleton around a controlling particle size: size ranges (Eq 2.13 / Table 2.6),
//! disruption factor (Eqs 2.17-2.18) and the Suzuki-Oshima coordination number (Eqs 2.19-2.24).
//!
//! Every reading the dissertation leaves open is an explicit option: the limit ratio (0.154 of
//! Eq 2.7 reproduces Table 2.6, 0.22 is Eq 2.13's), the meaning of V_v^MPSR (Eq 2.18b is
//! impossible as printed), the neighbour set and the mono-size porosity of the coordination number.

use crate::continuous::ContinuousModel;
use crate::error::{in_range, positive, PackingError};
use crate::interaction::BAILEY_LIMIT_RATIO;
use serde::{Deserialize, Serialize};

/// The three size ranges of section 2.2.3 around a controlling particle size.
///
/// `mpsr_lower_mm` / `mpsr_upper_mm` are Eq 2.13's limits as computed (Table 2.6 prints them). The ranges
/// themselves lie within the distribution's `[d_min, d_max]`: where a limit falls outside it (a controlling size
/// so small that N < d_min, or so large that N > d_max), the range that would be empty or inverted is `None`
/// (printed "N/A"), not a range with its bounds the wrong way round.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SizeRanges {
    /// The controlling particle size (mm).
    pub controlling_particle_size_mm: f64,
    /// Lower limit N of the main particle size range: `limit * CPS` (mm).
    pub mpsr_lower_mm: f64,
    /// Upper limit M: `min(CPS / limit, d_max)` (mm).
    pub mpsr_upper_mm: f64,
    /// The small un-mixing range is `[d_min, N)`; its lower bound (mm).
    pub sumr_lower_mm: f64,
    /// The main particle size range `[N, M]` within `[d_min, d_max]` (mm), `None` when empty.
    pub mpsr_mm: Option<(f64, f64)>,
    /// The small un-mixing range `[d_min, N)` (mm), `None` when N <= d_min (nothing is smaller than N).
    pub sumr_mm: Option<(f64, f64)>,
    /// The large un-mixing range `(M, d_max]`, `None` when M reaches d_max (Table 2.6's "N/A").
    pub lumr_mm: Option<(f64, f64)>,
}

/// Size ranges of Eq 2.13 with the limit ratio as a parameter (0.154 reproduces Table 2.6).
pub fn size_ranges(cps_mm: f64, limit_ratio: f64, d_min_mm: f64, d_max_mm: f64) -> Result<SizeRanges, PackingError> {
    positive("controlling_particle_size_mm", || "size ranges".into(), cps_mm)?;
    in_range("limit_ratio", || "size ranges".into(), limit_ratio, 0.0, 0.999, true, "(0, 0.999]")?;
    in_range("d_min_mm", || "size ranges".into(), d_min_mm, 0.0, d_max_mm, false, "[0, d_max_mm]")?;
    let n = limit_ratio * cps_mm;
    let m_raw = cps_mm / limit_ratio;
    let m = m_raw.min(d_max_mm);
    let (mpsr_lo, mpsr_hi) = (n.max(d_min_mm), m);
    let sumr_hi = n.min(d_max_mm);
    Ok(SizeRanges {
        controlling_particle_size_mm: cps_mm,
        mpsr_lower_mm: n,
        mpsr_upper_mm: m,
        sumr_lower_mm: d_min_mm,
        mpsr_mm: (mpsr_lo < mpsr_hi).then_some((mpsr_lo, mpsr_hi)),
        sumr_mm: (d_min_mm < sumr_hi).then_some((d_min_mm, sumr_hi)),
        lumr_mm: if m_raw < d_max_mm { Some((m_raw.max(d_min_mm), d_max_mm)) } else { None },
    })
}

/// Reading of the MPSR void volume V_v^MPSR (Eq 2.18b).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum VoidReading {
    /// MPSR porosity `1 - 1/V^MPSR`. Default.
    #[default]
    MpsrPorosity,
    /// Void volume of the MPSR per unit solid of the blend, `(V^MPSR - 1) W`.
    MpsrVoidVolume,
    /// `1/(1 - V^MPSR)` as printed: negative for every V > 1, always refused.
    PrintedEq218b,
}

/// Options of the disruption factor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DisruptionOptions {
    /// Void reading of Eq 2.18b.
    pub void_reading: VoidReading,
    /// Ratio defining the potentially disruptive part of the SUMR, `[ratio N, N)` (0.22 in the text).
    pub disruptive_ratio: f64,
}

impl Default for DisruptionOptions {
    fn default() -> Self {
        DisruptionOptions { void_reading: VoidReading::MpsrPorosity, disruptive_ratio: BAILEY_LIMIT_RATIO }
    }
}

/// Disruption factor and its parts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Disruption {
    /// V_dp: LUMR fraction plus the SUMR fraction in `[ratio N, N)` (Eq 2.17).
    pub disruptive_volume: f64,
    /// V_v^MPSR under the chosen reading (Eq 2.18).
    pub mpsr_voids: f64,
    /// DF = V_dp / V_v^MPSR (Eq 2.17).
    pub disruption_factor: f64,
}

/// Disruption factor at a controlling size of the continuous model (Eqs 2.17-2.18; V^MPSR from
/// Eq 2.15, which has no D term).
pub fn disruption_factor(
    model: &ContinuousModel,
    cps_mm: f64,
    opts: DisruptionOptions,
) -> Result<Disruption, PackingError> {
    in_range("disruptive_ratio", || "disruption options".into(), opts.disruptive_ratio, 0.0, 1.0, false, "[0, 1]")?;
    let p = model.evaluate(cps_mm)?;
    let o = model.options();
    let (n, m) = (p.lower_mm, p.upper_mm);
    let v_dp = model.fraction_between(opts.disruptive_ratio * n, n) + model.fraction_between(m, o.d_max_mm);
    let vv = match opts.void_reading {
        VoidReading::MpsrPorosity => 1.0 - 1.0 / p.v_mix,
        VoidReading::MpsrVoidVolume => (p.v_mix - 1.0) * p.zone_fraction,
        VoidReading::PrintedEq218b => {
            return Err(PackingError::ImpossibleReading {
                reading: "Eq 2.18b as printed, 1/(1 - V^MPSR)",
                why: format!("V^MPSR = {:.4} > 1 gives a negative void volume {:.4}", p.v_mix, 1.0 / (1.0 - p.v_mix)),
            })
        }
    };
    if vv.is_nan() || vv <= 0.0 {
        return Err(PackingError::ImpossibleReading {
            reading: "disruption factor",
            why: format!("MPSR void volume {vv} is not positive (V^MPSR = {})", p.v_mix),
        });
    }
    Ok(Disruption { disruptive_volume: v_dp, mpsr_voids: vv, disruption_factor: v_dp / vv })
}

/// Mono-size coordination number N_c (Eqs 2.23-2.24; Suzuki, Makino, Yamada and Iinoya 1981):
/// `N_c = 2.812 (1 - eps)^(-1/3) / (b^2 (1 + b^2))`, `b = 0.07318 + 2.193 eps - 3.357 eps^2 + 3.194 eps^3`.
pub fn mono_size_coordination_number(porosity: f64) -> Result<f64, PackingError> {
    in_range("porosity", || "Eq 2.23".into(), porosity, 0.0, 1.0, true, "(0, 1)")?;
    if porosity >= 1.0 {
        return Err(PackingError::OutOfRange {
            field: "porosity",
            context: "Eq 2.23".into(),
            value: porosity,
            range: "(0, 1)",
        });
    }
    let e = porosity;
    let b = 0.07318 + e * (2.193 + e * (-3.357 + e * 3.194));
    Ok(2.812 * (1.0 - e).powf(-1.0 / 3.0) / (b * b * (1.0 + b * b)))
}

/// Contacts of a sphere of diameter D_i with spheres of diameter D_k (Eq 2.21, corrected reading):
/// `N_ik = 2 alpha (x + 1) / (1 + x - sqrt(x (x + 2)))`, `x = D_i/D_k`, `alpha = (2 - sqrt 3) N_c / 4`
/// (Eq 2.22). The denominator is evaluated as `1 / (1 + x + sqrt(x (x + 2)))` to avoid
/// cancellation for large x. At x = 1 it gives N_c.
pub fn contacts_with(mono_size_cn: f64, d_central_mm: f64, d_neighbour_mm: f64) -> f64 {
    let alpha = (2.0 - 3f64.sqrt()) * mono_size_cn / 4.0;
    let x = d_central_mm / d_neighbour_mm;
    2.0 * alpha * (x + 1.0) * (1.0 + x + (x * (x + 2.0)).sqrt())
}

/// Which neighbours enter the coordination number of the controlling size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum NeighbourSet {
    /// Every size of the main particle size range [N, M]. Default.
    #[default]
    Mpsr,
    /// Only MPSR sizes at least as large as the central particle, [CPS, M].
    MpsrAtLeastCentral,
    /// The whole distribution.
    All,
}

/// Which porosity defines the mono-size coordination number of the central size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub enum MonoPorosity {
    /// `1 - packing density` of the central size's own class (CPD above the PCS, FPD below). Default.
    #[default]
    CentralSize,
    /// `1 - CPD` (the coarse stockpile's packing density).
    Coarse,
    /// `1 - FPD`.
    Fine,
    /// A given porosity.
    Given(f64),
}

/// Options of the coordination number.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CoordinationOptions {
    /// Neighbour set.
    pub neighbours: NeighbourSet,
    /// Mono-size porosity.
    pub mono_porosity: MonoPorosity,
}

/// Coordination number of a central size among weighted neighbours (Eqs 2.19-2.20):
/// `CN_i = sum_k S_k N_ik`, `S_k = (X_k/D_k) / sum_j (X_j/D_j)` (surface-area fractions).
/// `neighbours` are (diameter mm, volume weight) pairs; weights need not be normalised.
pub fn coordination_number_discrete(
    mono_size_cn: f64,
    d_central_mm: f64,
    neighbours: &[(f64, f64)],
) -> Result<f64, PackingError> {
    positive("central diameter", || "coordination number".into(), d_central_mm)?;
    let mut s_sum = 0.0;
    let mut cn = 0.0;
    for (i, &(d, x)) in neighbours.iter().enumerate() {
        positive("neighbour diameter_mm", || format!("neighbour {i}"), d)?;
        in_range("neighbour volume weight", || format!("neighbour {i}"), x, 0.0, f64::MAX, false, "[0, inf)")?;
        let s = x / d;
        s_sum += s;
        cn += s * contacts_with(mono_size_cn, d_central_mm, d);
    }
    if s_sum.is_nan() || s_sum <= 0.0 {
        return Err(PackingError::EmptyMixture { classes: neighbours.len(), total: s_sum });
    }
    Ok(cn / s_sum)
}

/// Coordination number of the controlling size in the continuous model.
pub fn coordination_number(
    model: &ContinuousModel,
    cps_mm: f64,
    opts: CoordinationOptions,
) -> Result<f64, PackingError> {
    let o = model.options();
    let (n, m) = model.limits(cps_mm);
    let (a, b) = match opts.neighbours {
        NeighbourSet::Mpsr => (n, m),
        NeighbourSet::MpsrAtLeastCentral => (cps_mm, m),
        NeighbourSet::All => (o.d_min_mm, o.d_max_mm),
    };
    let pk = model.initial_packing();
    let eps = match opts.mono_porosity {
        MonoPorosity::CentralSize => 1.0 - pk.at(cps_mm),
        MonoPorosity::Coarse => match pk {
            crate::continuous::InitialPacking::CoarseFine { coarse, .. } => 1.0 - coarse,
            crate::continuous::InitialPacking::Uniform { packing_density } => 1.0 - packing_density,
        },
        MonoPorosity::Fine => match pk {
            crate::continuous::InitialPacking::CoarseFine { fine, .. } => 1.0 - fine,
            crate::continuous::InitialPacking::Uniform { packing_density } => 1.0 - packing_density,
        },
        MonoPorosity::Given(e) => e,
    };
    let nc = mono_size_coordination_number(eps)?;
    let nodes = model.nodes_between(a, b);
    coordination_number_discrete(nc, cps_mm, &nodes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::continuous::{ContinuousOptions, InitialPacking, Rrsb};
    use approx::assert_abs_diff_eq;

    #[test]
    fn ranges_reproduce_the_table_2_6_rule() {
        let r = size_ranges(5.5, 0.154, 0.0, 12.5).unwrap();
        assert_abs_diff_eq!(r.mpsr_lower_mm, 0.847, epsilon = 1e-12);
        assert_eq!(r.mpsr_upper_mm, 12.5);
        assert!(r.lumr_mm.is_none());
        // With Eq 2.13's 0.22 a small CPS has a large un-mixing range.
        let r = size_ranges(2.5, 0.22, 0.0, 12.5).unwrap();
        let (lo, hi) = r.lumr_mm.unwrap();
        assert_abs_diff_eq!(lo, 2.5 / 0.22, epsilon = 1e-12);
        assert_eq!(hi, 12.5);
        assert!(size_ranges(-1.0, 0.154, 0.0, 12.5).is_err());
        // Table 2.6's case: all three ranges inside [d_min, d_max].
        let r = size_ranges(5.5, 0.154, 0.0, 12.5).unwrap();
        assert_eq!(r.sumr_mm, Some((0.0, r.mpsr_lower_mm)));
        assert_eq!(r.mpsr_mm, Some((r.mpsr_lower_mm, r.mpsr_upper_mm)));
        // A controlling size so small that N < d_min: no SUMR, and the MPSR starts at d_min.
        let r = size_ranges(0.013, 0.154, 0.01, 12.5).unwrap();
        assert!(r.mpsr_lower_mm < 0.01);
        assert_eq!(r.sumr_mm, None);
        assert_eq!(r.mpsr_mm, Some((0.01, 0.013 / 0.154)));
        // So small that even M < d_min: every sphere of the distribution is in the LUMR.
        let r = size_ranges(0.001, 0.154, 0.01, 12.5).unwrap();
        assert_eq!((r.sumr_mm, r.mpsr_mm), (None, None));
        assert_eq!(r.lumr_mm, Some((0.01, 12.5)));
        // So large that N > d_max: the whole distribution is the SUMR.
        let r = size_ranges(100.0, 0.154, 0.0, 12.5).unwrap();
        assert_eq!((r.mpsr_mm, r.lumr_mm), (None, None));
        assert_eq!(r.sumr_mm, Some((0.0, 12.5)));
        assert!(size_ranges(1.0, 0.0, 0.0, 12.5).is_err());
    }

    /// Check values of Eq 2.23 (notes-packing-models 3.3) and N_ii = N_c (Eq 2.22).
    #[test]
    fn suzuki_oshima() {
        for &(e, nc) in &[(0.26, 11.38), (0.36, 7.37), (0.40, 6.33), (0.45, 5.25), (0.50, 4.34)] {
            assert_abs_diff_eq!(mono_size_coordination_number(e).unwrap(), nc, epsilon = 0.01);
        }
        assert_abs_diff_eq!(contacts_with(6.0, 2.0, 2.0), 6.0, epsilon = 1e-12);
        // Cancellation-free form: equals the printed-order form where that is accurate.
        let x: f64 = 3.0;
        let naive = 2.0 * 0.25 * (x + 1.0) / (1.0 + x - (x * (x + 2.0)).sqrt());
        assert_abs_diff_eq!(contacts_with(1.0 / (2.0 - 3f64.sqrt()), 3.0, 1.0), naive, epsilon = 1e-10);
        assert!(contacts_with(6.0, 1e6, 1.0).is_finite());
        assert!(mono_size_coordination_number(1.0).is_err());
        assert!(mono_size_coordination_number(f64::NAN).is_err());
        // Mono-size neighbours give back N_c.
        assert_abs_diff_eq!(coordination_number_discrete(6.0, 2.0, &[(2.0, 1.0)]).unwrap(), 6.0, epsilon = 1e-12);
        assert!(coordination_number_discrete(6.0, 2.0, &[]).is_err());
    }

    #[test]
    fn df_and_cn_readings() {
        let m = ContinuousModel::new(
            Rrsb { size_mm: 4.4641, n: 0.9926 },
            InitialPacking::CoarseFine { split_mm: 2.36, coarse: 0.528, fine: 0.703 },
            ContinuousOptions::default(),
        )
        .unwrap();
        let a = disruption_factor(&m, 4.1, DisruptionOptions::default()).unwrap();
        let b = disruption_factor(
            &m,
            4.1,
            DisruptionOptions { void_reading: VoidReading::MpsrVoidVolume, ..Default::default() },
        )
        .unwrap();
        assert!(a.disruption_factor > 0.0 && b.disruption_factor > 0.0);
        assert_eq!(a.disruptive_volume, b.disruptive_volume);
        let e = disruption_factor(
            &m,
            4.1,
            DisruptionOptions { void_reading: VoidReading::PrintedEq218b, ..Default::default() },
        )
        .unwrap_err();
        assert!(matches!(e, PackingError::ImpossibleReading { .. }));
        let all = coordination_number(&m, 4.1, CoordinationOptions::default()).unwrap();
        let big = coordination_number(
            &m,
            4.1,
            CoordinationOptions { neighbours: NeighbourSet::MpsrAtLeastCentral, ..Default::default() },
        )
        .unwrap();
        // Small neighbours carry more area and more contacts per neighbour: the MPSR set counts more.
        assert!(all > big && big > 0.0, "{all} {big}");
    }
}
