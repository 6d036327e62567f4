//! The Yu-Standish models on discrete size classes: linear (Eqs 2.2-2.4), mixture (Eqs 2.5-2.6)
//! and linear-mixture (Eqs 2.7-2.10).

use crate::classes::{Mixture, SizeClass};
use crate::error::PackingError;
use crate::interaction::{filling_b, mixing_c, mixing_d, occupation_a, CCoefficients, YU_STANDISH_LIMIT_RATIO};
use serde::{Deserialize, Serialize};

/// Relative slack on zone edges, so that a class exactly at `limit * d` is inside despite rounding.
const EDGE_SLACK: f64 = 1e-12;

/// Range of average initial packing density `rho0` treated as inside the fit of Eq 2.6.
///
/// Assumption (stated, not from the dissertation): Yu and Standish fitted C and D on binary
/// packings of initial porosity about 0.3-0.55; outside this range the coefficients are
/// extrapolated. The reports flag it, and [`FitRangePolicy::Refuse`] turns it into an error.
pub const MIXTURE_FIT_RANGE_RHO0: (f64, f64) = (0.45, 0.70);

/// Which specific volume multiplies the interaction terms of the linear model (Eq 2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum LinearSums {
    /// Each component's own V_j (Yu, Zou and Standish 1996; equals the de Larrard/Stovall form and
    /// reduces exactly to the Furnas lines). The default.
    #[default]
    OwnComponent,
    /// The dominant component's V_i in both sums, as Eq 2.2 is printed.
    DominantAsPrinted,
}

/// Result of the linear packing model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinearReport {
    /// Overall specific volume V = max_i V_i^T (Eq 2.4).
    pub specific_volume: f64,
    /// Porosity (V - 1)/V (Eq 2.10).
    pub porosity: f64,
    /// Index (coarse to fine) of the dominant component, the argmax of Eq 2.4.
    pub dominant_index: usize,
    /// V_i^T for every component i (Eq 2.2).
    pub per_component: Vec<f64>,
}

/// The linear packing model (Eqs 2.2-2.4) with the ERRATA reading: the ratio in A and B is
/// always small/large (`A(d_i/d_j)` for larger j, `B(d_j/d_i)` for smaller j).
///
/// `V_i^T = sum_{j<i} [V_j - (V_j - 1) A(d_i/d_j)] X_j + V_i X_i + sum_{j>i} V_j [1 - B(d_j/d_i)] X_j`
/// (with `V_j -> V_i` under [`LinearSums::DominantAsPrinted`]).
pub fn linear_model(mix: &Mixture, sums: LinearSums) -> LinearReport {
    let c = mix.classes();
    let per: Vec<f64> = (0..c.len())
        .map(|i| {
            let vi = c[i].specific_volume();
            let mut v = vi * c[i].volume_fraction;
            for (j, cj) in c.iter().enumerate() {
                let vj = match sums {
                    LinearSums::OwnComponent => cj.specific_volume(),
                    LinearSums::DominantAsPrinted => vi,
                };
                if j < i {
                    v += (vj - (vj - 1.0) * occupation_a(c[i].diameter_mm / cj.diameter_mm)) * cj.volume_fraction;
                } else if j > i {
                    v += vj * (1.0 - filling_b(cj.diameter_mm / c[i].diameter_mm)) * cj.volume_fraction;
                }
            }
            v
        })
        .collect();
    let (dominant_index, specific_volume) = argmax(&per);
    LinearReport {
        specific_volume,
        porosity: (specific_volume - 1.0) / specific_volume,
        dominant_index,
        per_component: per,
    }
}

fn argmax(v: &[f64]) -> (usize, f64) {
    let mut best = (0, f64::NEG_INFINITY);
    for (i, &x) in v.iter().enumerate() {
        if x > best.1 {
            best = (i, x);
        }
    }
    best
}

/// Options of the mixture model (Eqs 2.5-2.6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MixtureOptions {
    /// Include the cubic D term of Eq 2.5 (the continuous form, Eq 2.15, has none).
    pub include_d_term: bool,
    /// Digits of the C polynomial.
    pub c_digits: CCoefficients,
}

impl Default for MixtureOptions {
    fn default() -> Self {
        MixtureOptions { include_d_term: true, c_digits: CCoefficients::FullPrecision }
    }
}

/// Result of the mixture model on one set of classes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MixtureReport {
    /// Ideal-mixing specific volume V0 = sum x_j V_j (the corrected first term of Eq 2.5).
    pub v0: f64,
    /// Average initial packing density rho0 = 1/V0.
    pub rho0: f64,
    /// The pair term sum C_hl x_h x_l.
    pub c_term: f64,
    /// The cubic term sum D_hl x_h x_l (x_h - x_l) (0 when disabled).
    pub d_term: f64,
    /// V = V0 + C term + D term.
    pub specific_volume: f64,
}

/// The mixture packing model (Eq 2.5, with the ERRATA: first term `V_i X_i`, not `C_ij X_i`;
/// coefficients Eq 2.6 with `10.97 r^2`). Fractions are renormalised over `classes` (the zone);
/// `classes` must be ordered coarse to fine and carry a positive total fraction.
pub fn mixture_model(classes: &[SizeClass], opts: MixtureOptions) -> MixtureReport {
    let w: f64 = classes.iter().map(|c| c.volume_fraction).sum();
    let x: Vec<f64> = classes.iter().map(|c| c.volume_fraction / w).collect();
    let v0: f64 = classes.iter().zip(&x).map(|(c, &xi)| xi * c.specific_volume()).sum();
    let rho0 = 1.0 / v0;
    let (c_term, d_term) = pair_terms(classes, &x, rho0, opts);
    MixtureReport { v0, rho0, c_term, d_term, specific_volume: v0 + c_term + d_term }
}

fn pair_terms(classes: &[SizeClass], x: &[f64], rho0: f64, opts: MixtureOptions) -> (f64, f64) {
    let mut c_term = 0.0;
    let mut d_term = 0.0;
    for h in 0..classes.len() {
        for l in (h + 1)..classes.len() {
            let r = classes[l].diameter_mm / classes[h].diameter_mm;
            let xx = x[h] * x[l];
            c_term += mixing_c(r, rho0, opts.c_digits) * xx;
            if opts.include_d_term {
                d_term += mixing_d(r, rho0) * xx * (x[h] - x[l]);
            }
        }
    }
    (c_term, d_term)
}

/// How V0 of a mixing zone is formed (Eq 2.15 versus the Yu-Standish model).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum V0Reading {
    /// V0 = sum_zone X_j V_j / W: the Yu-Standish model (zone fractions renormalised). Default.
    #[default]
    Normalised,
    /// V0 = sum_zone X_j V_j without /W, as Eq 2.15 is printed (the C term keeps its /W^2).
    /// Not the published Yu-Standish model; kept to test the dissertation's numbers.
    LiteralEq215,
}

/// Which specific volume the un-mixed (SUMR, LUMR) terms use (Eq 2.8's V2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum UnmixedVolume {
    /// The mixing zone's V_mix, as the Yu-Standish LMPM and Eq 2.15 do. Default.
    #[default]
    ZoneMixture,
    /// Each un-mixed component's own initial V_j.
    OwnComponent,
}

/// What to do when a zone's rho0 lies outside [`MIXTURE_FIT_RANGE_RHO0`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum FitRangePolicy {
    /// Extrapolate Eq 2.6 and flag it in the report. Default.
    #[default]
    Extrapolate,
    /// Return [`PackingError::OutsideFitRange`].
    Refuse,
}

/// Options of the linear-mixture model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearMixtureOptions {
    /// Mixing-zone ratio: zone of d is `[limit d, d / limit]` (Eq 2.7: 0.154; Eq 2.13 prints 0.22).
    pub limit_ratio: f64,
    /// Mixture-model options inside the zone.
    pub mixture: MixtureOptions,
    /// V0 reading.
    pub v0: V0Reading,
    /// Specific volume of the un-mixed terms.
    pub unmixed: UnmixedVolume,
    /// Fit-range policy for Eq 2.6.
    pub fit_range: FitRangePolicy,
}

impl Default for LinearMixtureOptions {
    fn default() -> Self {
        LinearMixtureOptions {
            limit_ratio: YU_STANDISH_LIMIT_RATIO,
            mixture: MixtureOptions::default(),
            v0: V0Reading::Normalised,
            unmixed: UnmixedVolume::ZoneMixture,
            fit_range: FitRangePolicy::Extrapolate,
        }
    }
}

impl LinearMixtureOptions {
    pub(crate) fn validate(&self) -> Result<(), PackingError> {
        crate::error::in_range(
            "limit_ratio",
            || "linear-mixture options".into(),
            self.limit_ratio,
            0.0,
            1.0,
            true,
            "(0, 1)",
        )?;
        if self.limit_ratio >= 1.0 {
            return Err(PackingError::OutOfRange {
                field: "limit_ratio",
                context: "linear-mixture options".into(),
                value: self.limit_ratio,
                range: "(0, 1)",
            });
        }
        Ok(())
    }
}

/// One controlling component of the linear-mixture model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ZoneReport {
    /// Index of the controlling component (coarse to fine).
    pub controlling_index: usize,
    /// Its diameter in mm.
    pub controlling_size_mm: f64,
    /// Lower edge of the mixing zone, `limit * d` (mm).
    pub lower_mm: f64,
    /// Upper edge of the mixing zone, `d / limit` (mm).
    pub upper_mm: f64,
    /// Solid fraction W of the zone.
    pub zone_fraction: f64,
    /// The zone's mixture report (V0, rho0, C and D terms, V_mix).
    pub mixture: MixtureReport,
    /// V1 = V_mix W (Eq 2.8).
    pub v1: f64,
    /// V2 = the linear terms of the un-mixed components (Eq 2.8).
    pub v2: f64,
    /// V_i^T = V1 + V2 (Eq 2.8).
    pub specific_volume: f64,
}

/// Result of the linear-mixture model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinearMixtureReport {
    /// V = max_i V_i^T (Eq 2.9).
    pub specific_volume: f64,
    /// Porosity (V - 1)/V (Eq 2.10); VMA for an asphalt aggregate.
    pub porosity: f64,
    /// Index of the controlling component (argmax of Eq 2.9).
    pub controlling_index: usize,
    /// One report per component.
    pub zones: Vec<ZoneReport>,
    /// Whether any zone's rho0 was outside [`MIXTURE_FIT_RANGE_RHO0`] (extrapolated).
    pub extrapolated: bool,
}

impl LinearMixtureReport {
    /// The controlling zone.
    pub fn controlling(&self) -> &ZoneReport {
        &self.zones[self.controlling_index]
    }
    /// Porosity in percent (VMA %).
    pub fn vma_pct(&self) -> f64 {
        100.0 * self.porosity
    }
}

/// The linear-mixture model (Eqs 2.7-2.10) on discrete classes.
///
/// For each component i: the mixing zone is the classes with `limit d_i <= d_j <= d_i / limit`
/// (Eq 2.7; edges inclusive), V_mix is the mixture model on the zone (Eq 2.5 with renormalised
/// fractions, or V0 not divided by W under [`V0Reading::LiteralEq215`]), and
/// `V_i^T = V_mix W + sum_large [V_u - (V_u - 1) A(d_i/d_j)] X_j + sum_small V_u [1 - B(d_j/d_i)] X_j`
/// with `V_u = V_mix` (or each class's own V_j). V = max_i V_i^T.
///
/// Errors: invalid options; [`PackingError::OutsideFitRange`] under [`FitRangePolicy::Refuse`];
/// [`PackingError::SpecificVolumeBelowOne`] when a normalised zone's V_mix or the final V is
/// below 1 (Eq 2.6 extrapolated beyond physical sense). Never returns NaN.
pub fn linear_mixture_model(mix: &Mixture, opts: &LinearMixtureOptions) -> Result<LinearMixtureReport, PackingError> {
    opts.validate()?;
    let c = mix.classes();
    let lim = opts.limit_ratio;
    let mut zones = Vec::with_capacity(c.len());
    let mut extrapolated = false;
    for (i, ci) in c.iter().enumerate() {
        let d = ci.diameter_mm;
        let lo = lim * d * (1.0 - EDGE_SLACK);
        let hi = d / lim * (1.0 + EDGE_SLACK);
        // Classes are sorted descending: the zone is a contiguous index range.
        let start = c.iter().position(|cj| cj.diameter_mm <= hi).unwrap_or(i);
        let end = c.iter().rposition(|cj| cj.diameter_mm >= lo).map(|e| e + 1).unwrap_or(i + 1);
        let zone = &c[start..end];
        let w: f64 = zone.iter().map(|z| z.volume_fraction).sum();
        let mut m = mixture_model(zone, opts.mixture);
        if opts.v0 == V0Reading::LiteralEq215 {
            // Same C (and D) terms, V0 not divided by W, rho0 = 1/V0 of that V0.
            let v0 = m.v0 * w;
            let rho0 = 1.0 / v0;
            let x: Vec<f64> = zone.iter().map(|z| z.volume_fraction / w).collect();
            let (ct, dt) = pair_terms(zone, &x, rho0, opts.mixture);
            m = MixtureReport { v0, rho0, c_term: ct, d_term: dt, specific_volume: v0 + ct + dt };
        }
        let (flo, fhi) = MIXTURE_FIT_RANGE_RHO0;
        if zone.len() > 1 && (m.rho0 < flo || m.rho0 > fhi) {
            if opts.fit_range == FitRangePolicy::Refuse {
                return Err(PackingError::OutsideFitRange { rho0: m.rho0, lo: flo, hi: fhi });
            }
            extrapolated = true;
        }
        if opts.v0 == V0Reading::Normalised && m.specific_volume < 1.0 {
            return Err(PackingError::SpecificVolumeBelowOne {
                specific_volume: m.specific_volume,
                rho0: m.rho0,
                controlling_size_mm: d,
            });
        }
        let vmix = m.specific_volume;
        let mut v2 = 0.0;
        for cj in c[..start].iter() {
            let vu = unmixed_volume(opts.unmixed, vmix, cj);
            v2 += (vu - (vu - 1.0) * occupation_a(d / cj.diameter_mm)) * cj.volume_fraction;
        }
        for cj in c[end..].iter() {
            let vu = unmixed_volume(opts.unmixed, vmix, cj);
            v2 += vu * (1.0 - filling_b(cj.diameter_mm / d)) * cj.volume_fraction;
        }
        let v1 = vmix * w;
        zones.push(ZoneReport {
            controlling_index: i,
            controlling_size_mm: d,
            lower_mm: lim * d,
            upper_mm: d / lim,
            zone_fraction: w,
            mixture: m,
            v1,
            v2,
            specific_volume: v1 + v2,
        });
    }
    let per: Vec<f64> = zones.iter().map(|z| z.specific_volume).collect();
    let (controlling_index, v) = argmax(&per);
    if !v.is_finite() || v < 1.0 {
        let z = &zones[controlling_index];
        return Err(PackingError::SpecificVolumeBelowOne {
            specific_volume: v,
            rho0: z.mixture.rho0,
            controlling_size_mm: z.controlling_size_mm,
        });
    }
    Ok(LinearMixtureReport { specific_volume: v, porosity: (v - 1.0) / v, controlling_index, zones, extrapolated })
}

#[inline]
fn unmixed_volume(u: UnmixedVolume, vmix: f64, c: &SizeClass) -> f64 {
    match u {
        UnmixedVolume::ZoneMixture => vmix,
        UnmixedVolume::OwnComponent => c.specific_volume(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::furnas;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    use crate::classes::binary_for_tests as binary;

    /// Exact limit: ratio -> 0, the linear model is the Furnas/Westman two-line closed form.
    /// A(r) = 1 - 2r + O(r), B(r) = 1 - 0.5r + O(r^2), so the error is O(r) with a unit constant.
    #[test]
    fn linear_model_tends_to_furnas() {
        for &r in &[1e-3, 1e-6, 1e-9] {
            for &x in &[0.1, 0.3, 0.5, 0.7, 0.9] {
                let m = binary(r, x, 0.6, 0.55);
                let lin = linear_model(&m, LinearSums::OwnComponent);
                let fur = furnas::binary_specific_volume(x, 1.0 / 0.6, 1.0 / 0.55);
                assert_relative_eq!(lin.specific_volume, fur, max_relative = 5.0 * r);
            }
        }
    }

    /// Exact limit: equal sizes give ideal volume mixing sum V_j X_j (A(1) = B(1) = 0).
    #[test]
    fn equal_sizes_give_ideal_mixing_and_mono_size() {
        let m = binary(1.0, 0.4, 0.6, 0.5);
        let lin = linear_model(&m, LinearSums::OwnComponent);
        assert_relative_eq!(lin.specific_volume, 0.4 / 0.6 + 0.6 / 0.5, max_relative = 1e-14);
        // Same size, same density: the mono-size packing in every model.
        let m = binary(1.0, 0.4, 0.6, 0.6);
        let lmpm = linear_mixture_model(&m, &LinearMixtureOptions::default()).unwrap();
        assert_relative_eq!(lmpm.specific_volume, 1.0 / 0.6, max_relative = 1e-14);
        assert_relative_eq!(linear_model(&m, LinearSums::DominantAsPrinted).specific_volume, 1.0 / 0.6);
        let one = Mixture::new(&[SizeClass { diameter_mm: 3.0, volume_fraction: 1.0, initial_packing_density: 0.62 }])
            .unwrap();
        assert_relative_eq!(linear_mixture_model(&one, &LinearMixtureOptions::default()).unwrap().porosity, 0.38);
    }

    /// A binary with a ratio below the zone limit has no mixing: the LMPM is the linear model.
    #[test]
    fn lmpm_is_linear_below_limit() {
        let m = binary(0.1, 0.6, 0.6, 0.6);
        let lmpm = linear_mixture_model(&m, &LinearMixtureOptions::default()).unwrap();
        let lin = linear_model(&m, LinearSums::OwnComponent);
        assert_relative_eq!(lmpm.specific_volume, lin.specific_volume, max_relative = 1e-14);
    }

    /// 50/50 binary, r -> 0 inside one zone (limit tiny): V_mix = 1.3228 vs the Furnas 1.3333
    /// (notes-packing-models 1.3).
    #[test]
    fn mixture_model_binary_small_ratio() {
        let m = binary(1e-6, 0.5, 0.6, 0.6);
        let rep = mixture_model(m.classes(), MixtureOptions::default());
        assert_relative_eq!(rep.specific_volume, 1.3228, epsilon = 2e-4);
    }

    #[test]
    fn extreme_ratios_are_finite() {
        for &r in &[0.01, 0.999] {
            for &x in &[0.0f64, 1e-12, 0.5, 1.0 - 1e-12] {
                let m = binary(r, x.max(1e-300), 0.55, 0.65);
                let rep = linear_mixture_model(&m, &LinearMixtureOptions::default()).unwrap();
                assert!(rep.specific_volume.is_finite() && rep.specific_volume >= 1.0);
            }
        }
    }

    #[test]
    fn fit_range_policy() {
        let m = binary(0.3, 0.5, 0.85, 0.85);
        let rep = linear_mixture_model(&m, &LinearMixtureOptions::default()).unwrap();
        assert!(rep.extrapolated);
        let opts = LinearMixtureOptions { fit_range: FitRangePolicy::Refuse, ..Default::default() };
        assert!(matches!(linear_mixture_model(&m, &opts), Err(PackingError::OutsideFitRange { .. })));
        let m = binary(0.3, 0.5, 0.6, 0.6);
        assert!(!linear_mixture_model(&m, &opts).unwrap().extrapolated);
        let bad = LinearMixtureOptions { limit_ratio: 1.5, ..Default::default() };
        assert!(linear_mixture_model(&m, &bad).is_err());
    }

    /// Very dense initial packings push Eq 2.6 below V = 1: a clear error, not a number.
    #[test]
    fn below_one_is_an_error() {
        let m = binary(0.2, 0.5, 0.99, 0.99);
        match linear_mixture_model(&m, &LinearMixtureOptions::default()) {
            Err(PackingError::SpecificVolumeBelowOne { specific_volume, .. }) => assert!(specific_volume < 1.0),
            other => panic!("expected SpecificVolumeBelowOne, got {other:?}"),
        }
    }

    fn arb_classes() -> impl Strategy<Value = Vec<SizeClass>> {
        prop::collection::vec((0.05f64..20.0, 0.0f64..1.0, 0.45f64..0.70), 1..12).prop_map(|v| {
            v.into_iter()
                .map(|(d, x, rho)| SizeClass { diameter_mm: d, volume_fraction: x, initial_packing_density: rho })
                .collect()
        })
    }

    proptest! {
        /// Specific volume >= 1 always (or a clear error), never NaN, for packing densities in the fit range.
        #[test]
        fn specific_volume_at_least_one(classes in arb_classes()) {
            let Ok(m) = Mixture::normalised(&classes) else { return Ok(()) };
            let lin = linear_model(&m, LinearSums::OwnComponent);
            prop_assert!(lin.specific_volume >= 1.0 && lin.specific_volume.is_finite());
            match linear_mixture_model(&m, &LinearMixtureOptions::default()) {
                Ok(r) => prop_assert!(r.specific_volume >= 1.0 && r.porosity.is_finite()),
                Err(PackingError::SpecificVolumeBelowOne { .. }) => {}
                Err(e) => prop_assert!(false, "unexpected error {e}"),
            }
        }

        /// The linear model never packs looser than the loosest class alone would allow in the
        /// Furnas sense: V <= max_j V_j (every term is a convex combination bounded by V_j).
        #[test]
        fn linear_bounded_by_loosest(classes in arb_classes()) {
            let Ok(m) = Mixture::normalised(&classes) else { return Ok(()) };
            let vmax = m.classes().iter().map(|c| c.specific_volume()).fold(0.0, f64::max);
            prop_assert!(linear_model(&m, LinearSums::OwnComponent).specific_volume <= vmax * (1.0 + 1e-12));
        }
    }
}
