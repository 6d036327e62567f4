//! The dissertation's prediction models, as published (the coefficients *are* the model definitions).
//!
//! * Table 4.10: normalised initial density and compaction slope of mixtures **without** filler from the
//!   gradation parameters RDPI (Eq 4.12), d_r and n (Eq 4.10).
//! * Table 4.13: the same **with** filler (the designed mixtures of Table 4.6).
//! * Eq 4.14, corrected (ERRATA): CS_norm - ID_norm of the Table 4.13 models, whose exact difference is
//!   0.0516 RDPI + 0.54272 d_r + 6.22092 n - 7.25173. The printed RDPI coefficient 0.062 is a typo of
//!   0.052; [`Eq414Reading::Printed`] keeps it selectable.
//! * Table 5.5: initial density (%Gmm at N_ini = 6 of the DEM runs) from particle shape, inverted
//!   Box-Cox models (lambda = 3 and 2.75): ID = (1 + lambda (b0 + sum b_i x_i))^(1/lambda) with the ANOVA
//!   estimates b (the printed equation coefficients are lambda b, intercept lambda b0 + 1).
//! * Table 5.6: compaction slope = 2.699 - 1.575 roundness - 0.059 regularity.
//!
//! Normalised values are min-max over the dissertation's 15 mixtures (Tables 4.9 and 4.12), so the
//! models predict a position within that set (0 = lowest, 1 = highest), not a %Gmm. The models were
//! fitted on RDPI -10.2..13.8, d_r 2.24..5.91 mm, n 0.71..0.90 (Table 4.8): predictions outside that box
//! are extrapolations and are flagged.

use crate::error::{finite, MixDesignError};
use crate::stats::box_cox_inverse;
use serde::{Deserialize, Serialize};

/// Gradation parameters of a mixture (Table 4.8 columns).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GradationParams {
    /// RDPI (Eq 4.12, with the corrected sign of Eq 4.11).
    pub rdpi: f64,
    /// Representative size d_r of Eq 4.10 (mm).
    pub dr_mm: f64,
    /// Uniformity n of Eq 4.10.
    pub n: f64,
}

/// A linear model y = b0 + b_rdpi RDPI + b_dr d_r + b_n n.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GradationModel {
    /// Name.
    pub name: &'static str,
    /// Source in the dissertation.
    pub source: &'static str,
    /// Intercept.
    pub intercept: f64,
    /// RDPI coefficient.
    pub rdpi: f64,
    /// d_r coefficient (1/mm).
    pub dr: f64,
    /// n coefficient.
    pub n: f64,
}

impl GradationModel {
    /// The prediction.
    pub fn predict(&self, g: &GradationParams) -> f64 {
        self.intercept + self.rdpi * g.rdpi + self.dr * g.dr_mm + self.n * g.n
    }
}

/// Table 4.10, normalised initial density without filler (exact estimates of the ANOVA table).
pub const TABLE_4_10_ID: GradationModel = GradationModel {
    name: "normalised initial density, no filler",
    source: "Table 4.10",
    intercept: 2.14262,
    rdpi: -0.03943,
    dr: -0.31517,
    n: -0.41555,
};
/// Table 4.10, normalised compaction slope without filler (the ANOVA estimates; the printed rounded
/// equation omits n and prints 0.623 for d_r).
pub const TABLE_4_10_CS: GradationModel = GradationModel {
    name: "normalised compaction slope, no filler",
    source: "Table 4.10",
    intercept: -1.60681,
    rdpi: 0.05505,
    dr: 0.61004,
    n: 0.05268,
};
/// Table 4.13, normalised initial density with filler.
pub const TABLE_4_13_ID: GradationModel = GradationModel {
    name: "normalised initial density, with filler",
    source: "Table 4.13",
    intercept: 3.75499,
    rdpi: -0.02186,
    dr: -0.26609,
    n: -2.68853,
};
/// Table 4.13, normalised compaction slope with filler.
pub const TABLE_4_13_CS: GradationModel = GradationModel {
    name: "normalised compaction slope, with filler",
    source: "Table 4.13",
    intercept: -3.49674,
    rdpi: 0.02974,
    dr: 0.27663,
    n: 3.53239,
};

/// Reading of Eq 4.14.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Eq414Reading {
    /// CS_norm - ID_norm of the Table 4.13 models (RDPI coefficient 0.0516).
    #[default]
    Corrected,
    /// As printed: 0.062 RDPI + 0.54 d_r + 6.22 n - 7.25.
    Printed,
}

/// Eq 4.14's left-hand side: positive where the mixture's normalised compaction slope exceeds its
/// normalised initial density (stronger skeleton than packing), negative the other way; zero is the
/// dissertation's recommended balance.
pub fn eq_4_14(g: &GradationParams, reading: Eq414Reading) -> f64 {
    match reading {
        Eq414Reading::Corrected => TABLE_4_13_CS.predict(g) - TABLE_4_13_ID.predict(g),
        Eq414Reading::Printed => 0.062 * g.rdpi + 0.54 * g.dr_mm + 6.22 * g.n - 7.25,
    }
}

/// The coefficients (intercept, RDPI, d_r, n) of the corrected Eq 4.14, derived from Table 4.13.
pub fn eq_4_14_coefficients() -> [f64; 4] {
    let (c, i) = (TABLE_4_13_CS, TABLE_4_13_ID);
    [c.intercept - i.intercept, c.rdpi - i.rdpi, c.dr - i.dr, c.n - i.n]
}

/// Predicted compactability of a gradation (Tables 4.10 and 4.13, Eq 4.14).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Compactability {
    /// Table 4.10 normalised initial density (no filler).
    pub id_norm_no_filler: f64,
    /// Table 4.10 normalised compaction slope (no filler).
    pub cs_norm_no_filler: f64,
    /// Table 4.13 normalised initial density (with filler).
    pub id_norm_with_filler: f64,
    /// Table 4.13 normalised compaction slope (with filler).
    pub cs_norm_with_filler: f64,
    /// Corrected Eq 4.14 (CS_norm - ID_norm with filler).
    pub eq_4_14_balance: f64,
    /// Outside the fitted range of Table 4.8.
    pub extrapolated: bool,
}

/// The models of Tables 4.10 and 4.13 at one gradation.
pub fn predict_compactability(g: &GradationParams) -> Result<Compactability, MixDesignError> {
    finite("rdpi", g.rdpi, "gradation parameters")?;
    finite("dr_mm", g.dr_mm, "gradation parameters")?;
    finite("n", g.n, "gradation parameters")?;
    let extrapolated =
        !(-10.2..=13.8).contains(&g.rdpi) || !(2.24..=5.91).contains(&g.dr_mm) || !(0.71..=0.90).contains(&g.n);
    Ok(Compactability {
        id_norm_no_filler: TABLE_4_10_ID.predict(g),
        cs_norm_no_filler: TABLE_4_10_CS.predict(g),
        id_norm_with_filler: TABLE_4_13_ID.predict(g),
        cs_norm_with_filler: TABLE_4_13_CS.predict(g),
        eq_4_14_balance: eq_4_14(g, Eq414Reading::Corrected),
        extrapolated,
    })
}

/// Table 5.5 ANOVA estimates of the form model: (ID^3 - 1)/3 = b0 + b_F flatness + b_E elongation.
pub const TABLE_5_5_FORM: (f64, [f64; 3]) = (3.0, [18145.0, 20255.0, 26196.0]);
/// Table 5.5 ANOVA estimates of the angularity model: (ID^2.75 - 1)/2.75 = b0 + b_R roundness +
/// b_S sphericity + b_Reg regularity.
pub const TABLE_5_5_ANGULARITY: (f64, [f64; 4]) = (2.75, [6925.7, 19900.0, 4945.26, -961.72]);

/// Table 5.5, first model: initial density (%) from flatness S/I and elongation I/L (each in (0, 1]).
pub fn table_5_5_initial_density_form(flatness: f64, elongation: f64) -> Result<f64, MixDesignError> {
    crate::error::in_range("flatness", flatness, 0.0, 1.0, true, "(0, 1]", "Table 5.5")?;
    crate::error::in_range("elongation", elongation, 0.0, 1.0, true, "(0, 1]", "Table 5.5")?;
    let (l, b) = TABLE_5_5_FORM;
    box_cox_inverse(b[0] + b[1] * flatness + b[2] * elongation, l)
}

/// Table 5.5, second model: initial density (%) from roundness, sphericity (each in (0, 1]) and
/// regularity (log10 P/(P - P_convex), >= 0).
pub fn table_5_5_initial_density_angularity(
    roundness: f64,
    sphericity: f64,
    regularity: f64,
) -> Result<f64, MixDesignError> {
    crate::error::in_range("roundness", roundness, 0.0, 1.0, true, "(0, 1]", "Table 5.5")?;
    crate::error::in_range("sphericity", sphericity, 0.0, 1.0, true, "(0, 1]", "Table 5.5")?;
    crate::error::in_range("regularity", regularity, 0.0, 20.0, false, "[0, 20]", "Table 5.5")?;
    let (l, b) = TABLE_5_5_ANGULARITY;
    box_cox_inverse(b[0] + b[1] * roundness + b[2] * sphericity + b[3] * regularity, l)
}

/// Table 5.6: compaction slope = 2.699 - 1.575 roundness - 0.059 regularity.
pub fn table_5_6_compaction_slope(roundness: f64, regularity: f64) -> Result<f64, MixDesignError> {
    crate::error::in_range("roundness", roundness, 0.0, 1.0, true, "(0, 1]", "Table 5.6")?;
    crate::error::in_range("regularity", regularity, 0.0, 20.0, false, "[0, 20]", "Table 5.6")?;
    Ok(2.699 - 1.575 * roundness - 0.059 * regularity)
}

/// Root of f(k) between two bracketing points by bisection on the linear interpolation of the
/// gradation parameters: the k at which a gradation between `a` (at `ka`) and `b` (at `kb`) has Eq 4.14
/// = 0. The parameters vary smoothly with k between neighbouring CDP mixtures; linear interpolation
/// is an assumption, stated.
pub fn eq_4_14_root_between(
    ka: f64,
    a: &GradationParams,
    kb: f64,
    b: &GradationParams,
    reading: Eq414Reading,
) -> Result<f64, MixDesignError> {
    let fa = eq_4_14(a, reading);
    let fb = eq_4_14(b, reading);
    if fa.is_nan() || fb.is_nan() || fa * fb > 0.0 {
        return Err(MixDesignError::NoRoot { what: "Eq 4.14".into(), lo: ka, hi: kb, f_lo: fa, f_hi: fb });
    }
    // Eq 4.14 is linear in the parameters, so along the interpolation it is linear in k.
    let t = fa / (fa - fb);
    Ok(ka + t * (kb - ka))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_4_14_is_the_table_4_13_difference() {
        let c = eq_4_14_coefficients();
        assert!((c[0] - (-7.25173)).abs() < 1e-12);
        assert!((c[1] - 0.0516).abs() < 1e-12);
        assert!((c[2] - 0.54272).abs() < 1e-12);
        assert!((c[3] - 6.22092).abs() < 1e-12);
        // Table 4.8 CDP-8 (k = 0.150) and (k = 0.300): the balance changes sign. By hand:
        // -7.25173 + 0.0516 (-9.9) + 0.54272 (4.95) + 6.22092 (0.85) = +0.211676,
        // -7.25173 + 0.0516 (-8.4) + 0.54272 (4.55) + 6.22092 (0.82) = -0.1146396
        // (notes-ch3-5 quote +0.195 / -0.129 from rounded coefficients).
        let k150 = GradationParams { rdpi: -9.9, dr_mm: 4.95, n: 0.85 };
        let k300 = GradationParams { rdpi: -8.4, dr_mm: 4.55, n: 0.82 };
        let a = eq_4_14(&k150, Eq414Reading::Corrected);
        let b = eq_4_14(&k300, Eq414Reading::Corrected);
        assert!((a - 0.211676).abs() < 1e-12 && (b + 0.1146396).abs() < 1e-12, "{a} {b}");
        let k = eq_4_14_root_between(0.150, &k150, 0.300, &k300, Eq414Reading::Corrected).unwrap();
        assert!(k > 0.150 && k < 0.300);
        assert!(eq_4_14_root_between(0.150, &k150, 0.150, &k150, Eq414Reading::Corrected).is_err());
    }

    #[test]
    fn shape_models_invert_box_cox() {
        // (1 + 3 (18145 + 20255 F + 26196 E))^(1/3) = (54436 + 60765 F + 78588 E)^(1/3).
        let id = table_5_5_initial_density_form(0.6, 0.7).unwrap();
        assert!((id - (54436.0 + 60765.0 * 0.6 + 78588.0 * 0.7f64).cbrt()).abs() < 1e-9);
        assert!(table_5_5_initial_density_form(0.0, 0.7).is_err());
        assert!(table_5_5_initial_density_angularity(0.5, 0.8, 3.0).unwrap() > 0.0);
        assert!(table_5_5_initial_density_angularity(f64::NAN, 0.8, 3.0).is_err());
        assert!((table_5_6_compaction_slope(0.5, 2.0).unwrap() - (2.699 - 0.7875 - 0.118)).abs() < 1e-12);
    }

    #[test]
    fn compactability_flags_extrapolation() {
        let c = predict_compactability(&GradationParams { rdpi: -8.4, dr_mm: 4.55, n: 0.82 }).unwrap();
        assert!(!c.extrapolated);
        let c = predict_compactability(&GradationParams { rdpi: 30.0, dr_mm: 4.55, n: 0.82 }).unwrap();
        assert!(c.extrapolated);
        assert!(predict_compactability(&GradationParams { rdpi: f64::NAN, dr_mm: 4.55, n: 0.82 }).is_err());
    }
}
