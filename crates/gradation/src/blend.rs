//! Blending stockpiles by mass, blend specific gravity, and mass/volume basis conversion.
//!
//! The combined gradation is the mass-weighted mean of the components' percent passing
//! (AI MS-2 / SP-2 blending: `P_blend(d) = sum_i w_i P_i(d) / 100`, `w_i` in % of aggregate mass).
//! The combined bulk specific gravity is the harmonic mean `G = 100 / sum_i (w_i / G_i)`
//! (AASHTO R 35; notes-standards section 2.4), computed by the workspace's one home of that formula,
//! [`units_and_materials::materials::blend_specific_gravity`].

use crate::curve::Gradation;
use crate::error::GradationError;
use units_and_materials::materials::{self, BlendWeights};

/// Blend proportions must add to 100 % within this many percentage points.
pub const BLEND_SUM_TOL_PCT: f64 = 0.05;

fn check_proportions(pcts: &[f64], names: &dyn Fn(usize) -> String) -> Result<(), GradationError> {
    if pcts.is_empty() {
        return Err(GradationError::EmptyBlend);
    }
    for (index, &v) in pcts.iter().enumerate() {
        if !v.is_finite() || !(0.0..=100.0 + BLEND_SUM_TOL_PCT).contains(&v) {
            return Err(GradationError::BlendProportion { index, name: names(index), value: v });
        }
    }
    let sum: f64 = pcts.iter().sum();
    if (sum - 100.0).abs() > BLEND_SUM_TOL_PCT {
        return Err(GradationError::BlendSum { sum_pct: sum, tolerance_pct: BLEND_SUM_TOL_PCT });
    }
    Ok(())
}

/// Blends gradations by mass: `components` are `(gradation, mass percent of the blend)`; the
/// percentages must sum to 100 within [`BLEND_SUM_TOL_PCT`] (they are then used as given,
/// divided by their sum). The blend is evaluated on the union of the components' sieves; a
/// component lacking a sieve is interpolated ([`Gradation::passing_at`]), so a coarse stockpile
/// that stops at 0 % on 1.18 mm contributes 0 below it, while a size a component cannot answer
/// is an error.
pub fn blend(components: &[(&Gradation, f64)]) -> Result<Gradation, GradationError> {
    let names: Vec<String> = (0..components.len()).map(|i| format!("component {i}")).collect();
    let named: Vec<(&str, &Gradation, f64)> =
        components.iter().zip(&names).map(|((g, w), n)| (n.as_str(), *g, *w)).collect();
    blend_named(&named)
}

/// [`blend`] with a name per component (`(name, gradation, mass percent)`), which errors then give. A component
/// at 0 % takes no part: its sieves are not added and it is not asked for its passing.
pub fn blend_named(components: &[(&str, &Gradation, f64)]) -> Result<Gradation, GradationError> {
    let pcts: Vec<f64> = components.iter().map(|c| c.2).collect();
    check_proportions(&pcts, &|i| components[i].0.to_string())?;
    let sum: f64 = pcts.iter().sum();
    let used: Vec<&(&str, &Gradation, f64)> = components.iter().filter(|c| c.2 > 0.0).collect();
    let mut sieves: Vec<f64> = used.iter().flat_map(|c| c.1.sieves_mm().iter().copied()).collect();
    sieves.sort_by(|a, b| b.total_cmp(a));
    sieves.dedup();
    let mut passing = vec![0.0; sieves.len()];
    for (name, g, w) in used {
        for (k, &s) in sieves.iter().enumerate() {
            let p = g
                .passing_at(s)
                .map_err(|e| GradationError::InComponent { name: name.to_string(), source: Box::new(e) })?;
            passing[k] += w / sum * p;
        }
    }
    for p in &mut passing {
        *p = p.clamp(0.0, 100.0);
    }
    // Rounding can make a mathematically equal neighbour exceed by 1 ulp: enforce monotone.
    for k in 1..passing.len() {
        if passing[k] > passing[k - 1] {
            passing[k] = passing[k - 1];
        }
    }
    Gradation::new(sieves, passing)
}

fn check_gravities(components: &[(f64, f64)]) -> Result<(), GradationError> {
    for &(_, g) in components {
        if !g.is_finite() || g <= 0.0 {
            return Err(GradationError::InvalidParameter {
                field: "specific_gravity",
                value: g,
                range: "finite and > 0",
            });
        }
    }
    Ok(())
}

/// Combined bulk specific gravity of a blend, `components` being `(mass percent w_i, specific gravity G_i)`:
/// the percents must sum to 100 within [`BLEND_SUM_TOL_PCT`] and are divided by their sum,
/// `G = sum w_i / sum (w_i / G_i)`, i.e. `100 / sum (w_i / G_i)` (AASHTO R 35; the mass-percent convention of
/// [`units_and_materials::materials::blend_specific_gravity`], which computes it).
pub fn blend_specific_gravity(components: &[(f64, f64)]) -> Result<f64, GradationError> {
    let pcts: Vec<f64> = components.iter().map(|c| c.0).collect();
    check_proportions(&pcts, &|i| format!("component {i}"))?;
    check_gravities(components)?;
    Ok(materials::blend_specific_gravity(components.iter().copied(), BlendWeights::Normalised))
}

/// Converts mass percentages to volume percentages with the specific gravities:
/// `v_i = (w_i / G_i) / sum_j (w_j / G_j) * 100`. Input `(mass_pct, specific_gravity)`.
pub fn mass_to_volume_pct(components: &[(f64, f64)]) -> Result<Vec<f64>, GradationError> {
    convert(components, |w, g| w / g)
}

/// Converts volume percentages to mass percentages: `w_i = v_i G_i / sum_j v_j G_j * 100`.
/// Input `(volume_pct, specific_gravity)`.
pub fn volume_to_mass_pct(components: &[(f64, f64)]) -> Result<Vec<f64>, GradationError> {
    convert(components, |v, g| v * g)
}

fn convert(components: &[(f64, f64)], f: impl Fn(f64, f64) -> f64) -> Result<Vec<f64>, GradationError> {
    let pcts: Vec<f64> = components.iter().map(|c| c.0).collect();
    check_proportions(&pcts, &|i| format!("component {i}"))?;
    check_gravities(components)?;
    let raw: Vec<f64> = components.iter().map(|&(x, g)| f(x, g)).collect();
    let s: f64 = raw.iter().sum();
    Ok(raw.iter().map(|r| 100.0 * r / s).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blend_of_two() {
        let a = Gradation::new(vec![12.5, 4.75, 1.18], vec![100.0, 30.0, 0.0]).unwrap();
        let b = Gradation::new(vec![4.75, 0.6, 0.075], vec![100.0, 50.0, 5.0]).unwrap();
        let m = blend(&[(&a, 60.0), (&b, 40.0)]).unwrap();
        assert_eq!(m.sieves_mm(), &[12.5, 4.75, 1.18, 0.6, 0.075]);
        assert!((m.percent_passing()[1] - (18.0 + 40.0)).abs() < 1e-12);
        assert!(blend(&[(&a, 60.0), (&b, 30.0)]).is_err());
        assert!(blend(&[]).is_err());
        assert!(blend(&[(&a, f64::NAN), (&b, 40.0)]).is_err());
    }

    /// Errors name the component; a component at 0 % takes no part (its sieves would otherwise be asked of the
    /// others).
    #[test]
    fn named_components_and_zero_shares() {
        let a = Gradation::new(vec![4.75, 2.36], vec![100.0, 10.0]).unwrap();
        let b = Gradation::new(vec![4.75, 2.36], vec![100.0, 60.0]).unwrap();
        let c = Gradation::new(vec![2.36, 1.18], vec![100.0, 40.0]).unwrap();
        let m = blend_named(&[("CA", &a, 50.0), ("FA", &b, 50.0), ("sand", &c, 0.0)]).unwrap();
        assert_eq!(m.sieves_mm(), &[4.75, 2.36]);
        let e = blend_named(&[("CA", &a, 50.0), ("sand", &c, 50.0)]).unwrap_err().to_string();
        assert!(e.contains("CA of the blend") || e.contains("sand of the blend"), "{e}");
        let e = blend_named(&[("CA", &a, 130.0), ("FA", &b, -30.0)]).unwrap_err().to_string();
        assert!(e.contains("(CA)"), "{e}");
    }

    #[test]
    fn gravity_and_basis() {
        let g = blend_specific_gravity(&[(50.0, 2.681), (50.0, 2.442)]).unwrap();
        assert!((g - 2.5559).abs() < 1e-4);
        let v = mass_to_volume_pct(&[(50.0, 2.0), (50.0, 3.0)]).unwrap();
        assert!((v[0] - 60.0).abs() < 1e-12);
        let w = volume_to_mass_pct(&[(60.0, 2.0), (40.0, 3.0)]).unwrap();
        assert!((w[0] - 50.0).abs() < 1e-12);
    }
}
