//! Shared loaders of the dissertation fixtures (`fixtures/published/`) for the table tests.
#![allow(dead_code)]

use gradation::bailey::{self, BaileyBlend, BaileyDesign, FillerAddition, Stockpile};
use gradation::Gradation;
use std::collections::BTreeMap;
use std::path::PathBuf;

pub type Rows = Vec<BTreeMap<String, String>>;

pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/published").join(name)
}

pub fn read_csv(name: &str) -> Rows {
    let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_path(fixture(name)).unwrap();
    let h = rdr.headers().unwrap().clone();
    rdr.records()
        .map(|r| h.iter().zip(r.unwrap().iter()).map(|(a, b)| (a.to_string(), b.to_string())).collect())
        .collect()
}

/// The standard sieve of a printed size (tables/NOTES.md: printed 2.38 and 0.08 mm are the 2.36
/// and 0.075 mm sieves); a size that is no standard sieve stays as printed.
pub fn standard_sieve(printed: f64) -> f64 {
    units_and_materials::sieves::standard_sieve_near(printed).map_or(printed, |s| s.size_mm)
}

/// A column of a gradation table; blank cells are `blank` (0 below, 100 above the data).
pub fn column(rows: &Rows, col: &str) -> Gradation {
    let mut s = Vec::new();
    let mut p = Vec::new();
    let mut seen_value = false;
    for r in rows {
        let Ok(size) = r["sieve_mm"].parse::<f64>() else { continue };
        s.push(standard_sieve(size));
        let v = r[col].as_str();
        p.push(if v.is_empty() {
            if seen_value {
                0.0
            } else {
                100.0
            }
        } else {
            seen_value = true;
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
    let prop =
        |name: &str, col: &str| -> f64 { p.iter().find(|r| r["property"] == name).unwrap()[col].parse().unwrap() };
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
        filler: (filler_pct > 0.0).then_some(FillerAddition { name: "MF", gradation: &v.filler, mass_pct: filler_pct }),
        ..BaileyDesign::new(
            cuw_pct,
            vec![Stockpile {
                name: "CA",
                gradation: &v.ca[ci],
                share_pct: 100.0,
                unit_weight_kg_m3: v.luw[ci],
                bulk_specific_gravity: v.gsb_ca,
            }],
            vec![Stockpile {
                name: "FA",
                gradation: &v.fa[fi],
                share_pct: 100.0,
                unit_weight_kg_m3: ruw,
                bulk_specific_gravity: v.gsb_fa,
            }],
            2.36,
        )
    };
    bailey::design_blend(&d).unwrap()
}

/// The chapter-4 blends of Table 4.8 (notes-ch3-5 section 2):
/// `(1-f) [(1-p_f) 0.5 (LS + slag) + p_f sand] + f filler`, `p_f` the % fine of the corrected
/// Table 4.2 and `f` the % filler of Table 4.6 (whose CDP k labels are reversed, as Table 4.2's).
pub fn chapter4_blends() -> Vec<(String, gradation::Gradation)> {
    let t41 = read_csv("table_4_1_stockpiles.csv");
    let ls = column(&t41, "limestone_pct_passing");
    let sl = column(&t41, "bf_slag_pct_passing");
    let sand = column(&t41, "natural_sand_pct_passing");
    let mf = column(&t41, "mineral_filler_pct_passing");
    let coarse = gradation::blend(&[(&ls, 50.0), (&sl, 50.0)]).unwrap();
    let t42 = read_csv("table_4_2_gradation_info.csv");
    let t46 = read_csv("table_4_6_final_design.csv");
    let t48 = read_csv("table_4_8_gradation_parameters.csv");
    let mut out = Vec::new();
    for r in &t48 {
        let name = r["mixture"].clone();
        // CDP: Table 4.8 carries the true k; Tables 4.2/4.6 print the reversed label.
        let (pf, filler) = if let Some(k) = name.strip_prefix("CDP-8 (k=").and_then(|x| x.strip_suffix(')')) {
            let printed = match k {
                "0.150" => "0.600",
                "0.600" => "0.150",
                other => other,
            };
            let r42 = t42.iter().find(|x| x["mixture_id"] == format!("CDP-8 (k={printed})")).unwrap();
            let r46 = t46.iter().find(|x| x["mixture"] == format!("CDP (k={printed})")).unwrap();
            (r42["pct_fine"].parse::<f64>().unwrap(), r46["percent_filler"].parse::<f64>().unwrap())
        } else {
            let r42 = t42.iter().find(|x| x["mixture_id"] == name).unwrap();
            let r46 =
                t46.iter().find(|x| x["mixture"] == name || x["mixture"].ends_with(&format!("(={name})"))).unwrap();
            (r42["pct_fine"].parse::<f64>().unwrap(), r46["percent_filler"].parse::<f64>().unwrap())
        };
        let agg = 100.0 - filler;
        let g = gradation::blend(&[(&coarse, agg * (100.0 - pf) / 100.0), (&sand, agg * pf / 100.0), (&mf, filler)])
            .unwrap();
        out.push((name, g));
    }
    out
}
