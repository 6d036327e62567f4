//! Table 4.8: d_r and n of the 15 chapter-4 blends (Eq 4.10 on % retained, 12.5 mm dropped).

use crate::common::*;
use gradation::bailey::{control_sieves, ControlSieveOptions};
use gradation::rdpi::{rdpi, DiffSign};
use gradation::rrsb::{fit, FitBasis, RrsbOptions, SieveSelection};

#[test]
fn table_4_8_dr_n() {
    let t48 = read_csv("table_4_8_gradation_parameters.csv");
    let blends = chapter4_blends();
    assert_eq!(blends.len(), 15);
    let opts = RrsbOptions { basis: FitBasis::PercentRetained, sieves: SieveSelection::AtMostMm(9.5) };
    let (mut sdr, mut sn) = (0.0, 0.0);
    for ((name, g), r) in blends.iter().zip(&t48) {
        let f = fit(g, &opts).unwrap();
        let dr: f64 = r["dr_mm"].parse().unwrap();
        let n: f64 = r["n"].parse().unwrap();
        eprintln!("{name}: d_r {:.3} ({dr}) n {:.3} ({n})", f.d_r_mm, f.n);
        // per-cell bound: twice the rms target plus the printed half digit
        assert!((f.d_r_mm - dr).abs() <= 0.1, "{name} d_r {} vs {dr}", f.d_r_mm);
        assert!((f.n - n).abs() <= 0.05, "{name} n {} vs {n}", f.n);
        sdr += (f.d_r_mm - dr).powi(2);
        sn += (f.n - n).powi(2);
    }
    let (rdr, rn) = ((sdr / 15.0).sqrt(), (sn / 15.0).sqrt());
    eprintln!("Table 4.8: rms d_r {rdr:.4} mm, rms n {rn:.4}");
    assert!(rdr <= 0.03, "rms d_r {rdr}");
    assert!(rn <= 0.02, "rms n {rn}");
}

#[test]
fn table_4_8_including_12_5_is_worse() {
    // ERRATA: the sieve set matters; with the 12.5 mm sieve the rms grows (about 0.28 mm / 0.075).
    let t48 = read_csv("table_4_8_gradation_parameters.csv");
    let mut s = 0.0;
    for ((_, g), r) in chapter4_blends().iter().zip(&t48) {
        let f = fit(g, &RrsbOptions::default()).unwrap();
        s += (f.d_r_mm - r["dr_mm"].parse::<f64>().unwrap()).powi(2);
    }
    assert!((s / 15.0).sqrt() > 0.1);
}

#[test]
fn table_4_8_rdpi_trend() {
    // RDPI (corrected sign) follows the published trend: negative for CP, positive for FP.
    let t48 = read_csv("table_4_8_gradation_parameters.csv");
    let cs = control_sieves(9.5, ControlSieveOptions::default()).unwrap();
    let mut err2 = 0.0;
    for ((name, g), r) in chapter4_blends().iter().zip(&t48) {
        let ours = rdpi(g, &cs, 12.5, DiffSign::Corrected).unwrap().rdpi;
        let p: f64 = r["RDPI"].parse().unwrap();
        eprintln!("{name}: RDPI {ours:.2} ({p})");
        if name.starts_with("CP") {
            assert!(ours < 0.0);
        }
        if name.starts_with("FP") {
            assert!(ours > 0.0);
        }
        err2 += (ours - p).powi(2);
        let printed = rdpi(g, &cs, 12.5, DiffSign::AsPrinted).unwrap().rdpi;
        assert!((printed + ours).abs() < 1e-12);
    }
    let rms = (err2 / 15.0).sqrt();
    eprintln!("Table 4.8 RDPI rms {rms:.3}");
    assert!(rms < 3.0, "RDPI rms {rms}");
}
