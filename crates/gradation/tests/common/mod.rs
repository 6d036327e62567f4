//! Shared loaders of the dissertation fixtures (`fixtures/published/`) for the table tests.
#![allow(dead_code)]

use gradation::bailey::{self, BaileyBlend, BaileyDesign, CoarseStockpile, FillerAddition, FineStockpile};
use gradation::Gradation;
use std::collections::BTreeMap;
use std::path::PathBuf;
use units_and_materials::WaterDensity;

pub type Rows = Vec<BTreeMap<String, String>>;

pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/published").join(name)
}

pub fn read_csv(name: &str) -> Rows {
    let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_path(fixture(name)).unwrap();
    let h = rdr.headers().unwrap().clone();
    rdr.records().map(|r| h.iter().zip(r.unwrap().iter()).map(|(a, b)| (a.to_string(), b.to_string())).collect()).collect()
}

/// Printed 2.38 and 0.08 mm are the standard 2.36 and 0.075 mm sieves (tables/NOTES.md).
pub fn standard_sieve(printed: f64) -> f64 {
    if (printed - 2.38).abs() < 1e-9 {
        2.36
    } else if (printed - 0.08).abs() < 1e-9 {
        0.075
    } else {
        printed
    }
}

/// A column of a gradation table; blank cells are `blank` (0 below, 100 above the data).
pub fn column(rows: &Rows, col: &str) -> Gradation {
    let mut s = Vec::new();
    let mut p = Vec::new();
    for r in rows {
        let Ok(size) = r["sieve_mm"].parse::<f64>() else { continue };
        s.push(standard_sieve(size));
        let v = r[col].as_str();
        p.push(if v.is_empty() {
            if p.is_empty() {
                100.0
            } else {
                0.0
            }
        } else {
            v.parse().unwrap()
        });
    }
    Gradation::new(s, p).unwrap()
}

pub struct Vavrik {
    pub ca: [Gradation; 3],
    pub fa: [Gradation; 3],
    pub luw: [f64; 3],
    pub ruw_fa: [f64; 3],
    pub gsb_ca: f64,
    pub gsb_fa: f64,
    pub filler: Gradation,
}

pub fn vavrik() -> Vavrik {
    let g = read_csv("table_2_1_gradation.csv");
    let p = read_csv("table_2_1_properties.csv");
    let prop = |name: &str, col: &str| -> f64 {
        p.iter().find(|r| r["property"] == name).unwrap()[col].parse().unwrap()
    };
    let names = ["coarse", "medium", "fine"];
    let f = read_csv("suppl_table_4_14_filler.csv");
    Vavrik {
        ca: names.map(|n| column(&g, &format!("CA_{n}_pct_passing"))),
        fa: names.map(|n| column(&g, &format!("FA_{n}_pct_passing"))),
        luw: names.map(|n| prop("LUW_kg_m3", &format!("CA_{n}"))),
        ruw_fa: names.map(|n| prop("RUW_kg_m3", &format!("FA_{n}"))),
        gsb_ca: prop("Gsb", "CA_medium"),
        gsb_fa: prop("Gsb", "FA_medium"),
        filler: column(&f, "MF_pct_passing"),
    }
}

/// Block k of Table 2.2: (CA index, FA index) with 0 coarse, 1 medium, 2 fine.
pub fn block_stockpiles(block: usize) -> (usize, usize) {
    match block {
        1 => (1, 1),
        2 => (0, 1),
        3 => (2, 1),
        4 => (1, 0),
        _ => (1, 2),
    }
}

/// The fine-coarse RUW implied by Table 2.3's FPD of Block 4 (0.680 x 2572), replacing the
/// suspect 1616.3 of Table 2.1 (notes-ch2 section 1).
pub const BLOCK4_RUW_KG_M3: f64 = 1749.0;

/// The Bailey blend of one Vavrik mixture (notes-ch2 section 2).
pub fn vavrik_blend(v: &Vavrik, block: usize, cuw_pct: f64, fix_block4_ruw: bool, filler_pct: f64) -> BaileyBlend {
    let (ci, fi) = block_stockpiles(block);
    let ruw = if block == 4 && fix_block4_ruw { BLOCK4_RUW_KG_M3 } else { v.ruw_fa[fi] };
    let d = BaileyDesign {
        cuw_pct_of_luw: cuw_pct,
        coarse: vec![CoarseStockpile {
            name: "CA",
            gradation: &v.ca[ci],
            share_pct: 100.0,
            loose_unit_weight_kg_m3: v.luw[ci],
            bulk_specific_gravity: v.gsb_ca,
        }],
        fine: vec![FineStockpile {
            name: "FA",
            gradation: &v.fa[fi],
            share_pct: 100.0,
            rodded_unit_weight_kg_m3: ruw,
            bulk_specific_gravity: v.gsb_fa,
        }],
        filler: (filler_pct > 0.0).then_some(FillerAddition { name: "MF", gradation: &v.filler, mass_pct: filler_pct }),
        pcs_mm: 2.36,
        correction: bailey::PcsCorrection::Ec044,
        water: WaterDensity::DISSERTATION,
    };
    bailey::design_blend(&d).unwrap()
}
