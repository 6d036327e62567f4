//! Table 2.3: packing densities from the chosen unit weight and D_m, n of the Bailey blends.

use crate::common::*;
use gradation::rrsb::{fit, RrsbOptions};

#[test]
fn table_2_3_packing_densities_and_rrsb() {
    let v = vavrik();
    let rows = read_csv("table_2_3.csv");
    assert_eq!(rows.len(), 25);
    let (mut max_dm, mut max_n) = (0.0f64, 0.0f64);
    for r in &rows {
        let name = &r["mixture"];
        let block: usize = r["block"].parse().unwrap();
        let cuw: f64 = r["CUW_pct_of_LUW"].parse().unwrap();
        let b = vavrik_blend(&v, block, cuw, true, 5.0);
        // Packing densities (Eq 2.11 with the CUW), printed to 3 dp: blocks 1-2 to one printed digit
        // (0.5207 prints 0.520); Block1-5's 0.517 is a typo for 0.501; Blocks 3-5 are printed as
        // nominal values (0.470, 0.480, 0.500, 0.550, 0.580), at most 0.005 away.
        let cpd: f64 = r["coarse_packing_density"].parse().unwrap();
        let fpd: f64 = r["fine_packing_density"].parse().unwrap();
        let ours = b.coarse_packing_density;
        if name == "Block1-5" {
            assert!((ours - 0.5014).abs() < 1e-4 && (ours - cpd).abs() > 0.015, "{name} CPD {ours}");
        } else {
            let tol = if block >= 3 { 0.0051 } else { 0.001 };
            assert!((ours - cpd).abs() <= tol, "{name} CPD {ours} vs {cpd}");
        }
        assert!((b.fine_packing_density - fpd).abs() <= 0.0006, "{name} FPD {} vs {fpd}", b.fine_packing_density);
        let f = fit(&b.gradation, &RrsbOptions::default()).unwrap();
        let dm: f64 = r["Dm_mm"].parse().unwrap();
        let n: f64 = r["n"].parse().unwrap();
        if name == "Block3-10" {
            // misprinted D_m (3.1793; the fit gives about 3.74): asserted at its current value.
            assert!((f.d_r_mm - 3.74).abs() < 0.01, "{name} {f:?}");
            assert!((f.d_r_mm - dm).abs() > 0.5);
            assert!((f.n - n).abs() <= 0.03, "{name} n {} vs {n}", f.n);
            continue;
        }
        assert!((f.d_r_mm - dm).abs() <= 0.05, "{name} D_m {} vs {dm}", f.d_r_mm);
        assert!((f.n - n).abs() <= 0.03, "{name} n {} vs {n}", f.n);
        max_dm = max_dm.max((f.d_r_mm - dm).abs());
        max_n = max_n.max((f.n - n).abs());
    }
    eprintln!("Table 2.3 (24 mixtures): max |dD_m| = {max_dm:.4} mm, max |dn| = {max_n:.4}");
}

#[test]
fn block1_luw_blend_proportions() {
    // notes-ch2 section 2: Block1-LUW is 65.9 / 29.1 / 5 (CA/FA/MF)
    let v = vavrik();
    let b = vavrik_blend(&v, 1, 100.0, true, 5.0);
    assert!((b.coarse_pct - 65.9).abs() < 0.05, "{}", b.coarse_pct);
    assert!((b.fine_pct - 29.1).abs() < 0.05, "{}", b.fine_pct);
    assert_eq!(b.filler_pct, 5.0);
}

#[test]
fn block4_printed_ruw_is_inconsistent() {
    // Table 2.1's FA-coarse RUW 1616.3 gives FPD 0.628, not Table 2.3's 0.680 (notes-ch2 section 1).
    let v = vavrik();
    let b = vavrik_blend(&v, 4, 100.0, false, 5.0);
    assert!((b.fine_packing_density - 1616.3 / 2572.0).abs() < 1e-12);
    assert!((b.fine_packing_density - 0.680).abs() > 0.05);
}

/// Bailey inputs out of range are refused with the field named: the share list whose sum is off, and the filler
/// percentage with the fine aggregate % it must stay below.
#[test]
fn bailey_share_and_filler_errors_name_the_field() {
    use gradation::bailey::{self, BaileyDesign, FillerAddition, Stockpile};
    let v = vavrik();
    let (ci, fi) = block_stockpiles(1);
    let stock = |name, g, share_pct, uw, gsb| Stockpile {
        name,
        gradation: g,
        share_pct,
        unit_weight_kg_m3: uw,
        bulk_specific_gravity: gsb,
    };
    let design = |coarse_share: f64, filler_pct: f64| BaileyDesign {
        filler: (filler_pct > 0.0).then_some(FillerAddition { name: "MF", gradation: &v.filler, mass_pct: filler_pct }),
        ..BaileyDesign::new(
            100.0,
            vec![
                stock("CA", &v.ca[ci], coarse_share, v.luw[ci], v.gsb_ca),
                stock("CA2", &v.ca[ci], 30.0, v.luw[ci], v.gsb_ca),
            ],
            vec![stock("FA", &v.fa[fi], 100.0, v.ruw_fa[fi], v.gsb_fa)],
            2.36,
        )
    };
    let e = bailey::design_blend(&design(60.0, 0.0)).unwrap_err().to_string();
    assert!(e.contains("coarse share_pct") && e.contains("got 90"), "{e}");
    let e = bailey::design_blend(&design(70.0, 95.0)).unwrap_err().to_string();
    assert!(e.contains("filler mass_pct") && e.contains("the fine aggregate %"), "{e}");
}
