//! Section 3.5 and Table 4.1 representative sizes (RRSB d_r of each stockpile).

use crate::common::*;
use gradation::representative::{representative_size_mm, RepresentativeSizeMethod};

fn rrsb(g: &gradation::Gradation) -> f64 {
    representative_size_mm(g, &RepresentativeSizeMethod::RrsbDefault).unwrap()
}

#[test]
fn section_3_5_coarse_reproduces_fine_is_a_gap() {
    let rows = read_csv("table_3_4_stockpiles.csv");
    let coarse = rrsb(&column(&rows, "coarse_pct_passing"));
    // printed in section 3.5 as 6.54 mm (2 decimals)
    assert!((coarse - 6.54).abs() < 0.005, "coarse {coarse}");
    let fine = column(&rows, "fine_pct_passing");
    let fine_rrsb = rrsb(&fine);
    // printed 1.11 mm: does not reproduce (the fit gives about 1.187, +7 %); asserted at its current value
    assert!((fine_rrsb - 1.187).abs() < 0.001, "fine {fine_rrsb}");
    // 63.2 % interpolation happens to give 1.110 for the fine stockpile but not the coarse one
    let fine_i = representative_size_mm(&fine, &RepresentativeSizeMethod::Interpolated632).unwrap();
    assert!((fine_i - 1.11).abs() < 0.005, "fine interp {fine_i}");
    let coarse_i =
        representative_size_mm(&column(&rows, "coarse_pct_passing"), &RepresentativeSizeMethod::Interpolated632)
            .unwrap();
    assert!((coarse_i - 6.54).abs() > 0.1, "coarse interp {coarse_i}");
}

#[test]
fn table_4_1_coarse_reproduce_sand_is_a_gap() {
    let rows = read_csv("table_4_1_stockpiles.csv");
    let published = rows.iter().find(|r| r["sieve_mm"] == "representative_size_mm").unwrap();
    for col in ["limestone_pct_passing", "bf_slag_pct_passing"] {
        let ours = rrsb(&column(&rows, col));
        let p: f64 = published[col].parse().unwrap();
        // one unit in the last printed digit: the slag fit gives 7.2945 (prints 7.294 against 7.295)
        assert!((ours - p).abs() <= 0.001, "{col}: {ours} vs {p}");
    }
    let sand = rrsb(&column(&rows, "natural_sand_pct_passing"));
    // printed 1.056: the fit gives about 1.005 (-5 %); asserted at its current value
    assert!((sand - 1.005).abs() < 0.001, "sand {sand}");
}
