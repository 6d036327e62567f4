//! Invariants (proptest): one-stockpile blends, monotone blends, RRSB recovery, exact interpolation.

use gradation::rrsb::{fit_points, rrsb_passing, FitBasis};
use gradation::{blend, Gradation};
use proptest::prelude::*;

const SIEVES: [f64; 9] = [12.5, 9.5, 4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075];

/// A random valid gradation on the standard sieves (passing non-increasing, top 100).
fn gradation_strategy() -> impl Strategy<Value = Gradation> {
    proptest::collection::vec(0.0f64..=1.0, SIEVES.len() - 1).prop_map(|fr| {
        let mut p = vec![100.0];
        for f in fr {
            let last = *p.last().unwrap();
            p.push(last * f);
        }
        Gradation::new(SIEVES.to_vec(), p).unwrap()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn blend_of_one_is_itself(g in gradation_strategy()) {
        let b = blend(&[(&g, 100.0)]).unwrap();
        prop_assert_eq!(b.sieves_mm(), g.sieves_mm());
        for (x, y) in b.percent_passing().iter().zip(g.percent_passing()) {
            prop_assert!((x - y).abs() <= 1e-12 * 100.0);
        }
    }

    #[test]
    fn blends_stay_monotone(a in gradation_strategy(), b in gradation_strategy(), w in 0.0f64..=100.0) {
        let m = blend(&[(&a, w), (&b, 100.0 - w)]).unwrap();
        for k in 1..m.len() {
            prop_assert!(m.percent_passing()[k] <= m.percent_passing()[k - 1]);
        }
    }

    #[test]
    fn interpolation_is_exact_at_sieves(g in gradation_strategy()) {
        for (s, p) in g.sieves_mm().iter().zip(g.percent_passing()) {
            prop_assert_eq!(g.passing_at(*s).unwrap(), *p);
        }
    }

    #[test]
    fn rrsb_recovers_synthetic(d_r in 0.3f64..8.0, n in 0.5f64..3.0) {
        let pts: Vec<(f64, f64)> = SIEVES.iter().map(|&s| (s, rrsb_passing(s, d_r, n))).collect();
        // enough interior points for the parameters to be determined
        let interior = pts.iter().filter(|p| p.1 > 1e-6 && p.1 < 100.0 - 1e-6).count();
        prop_assume!(interior >= 3);
        let f = fit_points(&pts, FitBasis::PercentPassing).unwrap();
        prop_assert!((f.d_r_mm - d_r).abs() <= 1e-6 * d_r, "{:?} vs {} {}", f, d_r, n);
        prop_assert!((f.n - n).abs() <= 1e-6 * n, "{:?} vs {} {}", f, d_r, n);
    }
}
