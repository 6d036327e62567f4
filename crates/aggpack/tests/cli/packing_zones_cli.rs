//! `aggpack packing`, `aggpack zones` and `aggpack plot zones` end to end: JSON keys the issue names,
//! the examples in `fixtures/examples/`, and bad input (exit 1, a message naming the field, no panic).

use crate::common;
use crate::common::run;

/// The binary blend of the zone tests: void ratios and size ratio.
const BLEND: [&str; 6] = ["--coarse-void-ratio", "0.69", "--fine-void-ratio", "0.42", "--size-ratio", "0.1435"];

#[test]
fn packing_json() {
    for f in ["fixtures/examples/packing_block1_luw.toml", "fixtures/examples/packing_sieves_example.toml"] {
        let (rc, out, err) = run(&["packing", f, "--json"]);
        assert_eq!(rc, 0, "{f}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        for k in ["vma_pct", "predictive_cps_mm", "cps_mm", "coordination_number"] {
            assert!(v.get(k).and_then(|x| x.as_f64()).is_some(), "{f}: missing {k}");
        }
        assert!(v["calibrated"]["cps_mm"].as_f64().is_some(), "{f}: no calibrated CPS");
        assert!(v["size_ranges"]["mpsr_lower_mm"].as_f64().is_some());
        // The ranges as [lower, upper] pairs (null where empty); these blends have all three or no LUMR.
        assert_eq!(v["size_ranges"]["mpsr_mm"].as_array().map(|a| a.len()), Some(2), "{f}");
        assert_eq!(v["size_ranges"]["sumr_mm"].as_array().map(|a| a.len()), Some(2), "{f}");
        assert!(v["disruption"]["disruption_factor"].as_f64().is_some());
    }
    let (rc, out, _) = run(&["packing", "fixtures/examples/packing_block1_luw.toml"]);
    assert_eq!(rc, 0);
    assert!(out.contains("VMA") && out.contains("CPS") && out.contains("DF") && out.contains("CN"));
    assert!(out.contains("MPSR ") && out.contains("SUMR ") && out.contains("LUMR "), "{out}");
}

#[test]
fn zones_json_keys() {
    let base = [&["zones"][..], &BLEND, &["--gsb-coarse", "2.556", "--gsb-fine", "2.612", "--json"]].concat();
    let (rc, out, err) = run(&base);
    assert_eq!(rc, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["mff_cdt_pct", "mff_dft_k1_pct", "mff_dft_k2_pct"] {
        assert!(v.get(k).and_then(|x| x.as_f64()).is_some(), "missing {k}");
    }
    assert!(v["mff_dft_k_pct"].is_null(), "without --k: {out}");
    let mut with_k = base.to_vec();
    with_k.extend(["--k", "0.3", "--mff", "40"]);
    let (rc, out, _) = run(&with_k);
    assert_eq!(rc, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["mff_dft_k_pct"].as_f64().is_some());
    assert_eq!(v["zone"].as_str(), Some("CDP"));
}

#[test]
fn zones_from_stockpile_files() {
    let (rc, out, err) = run(&[
        "zones",
        "--coarse-void-ratio",
        "0.9",
        "--fine-void-ratio",
        "0.42",
        "--coarse-stockpile",
        "fixtures/examples/vavrik_ca_medium.toml",
        "--fine-stockpile",
        "fixtures/examples/vavrik_fa_medium.toml",
        "--json",
    ]);
    assert_eq!(rc, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let sr = v["size_ratio"].as_f64().unwrap();
    assert!(sr > 0.1 && sr < 0.3, "{sr}");
}

#[test]
fn plot_zones_writes_a_chart() {
    let dir = common::temp_dir("plot-zones");
    let p = dir.join("zones.svg");
    let ps = p.to_str().unwrap();
    let (rc, _, err) = run(&[&["plot", "zones"][..], &BLEND, &["-o", ps]].concat());
    assert_eq!(rc, 0, "{err}");
    assert!(std::fs::read_to_string(&p).unwrap().contains("<svg"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_is_a_clear_error() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["zones", "--coarse-void-ratio", "0.6", "--fine-void-ratio", "0.5", "--size-ratio", "0.999"],
            "CDT is undefined",
        ),
        (
            &["zones", "--coarse-void-ratio", "0.6", "--fine-void-ratio", "0.5", "--size-ratio", "1.5"],
            "--size-ratio 1.5",
        ),
        (
            &["zones", "--coarse-void-ratio", "NaN", "--fine-void-ratio", "0.5", "--size-ratio", "0.2"],
            "coarse_void_ratio",
        ),
        (&["zones", "--coarse-void-ratio", "0.6", "--fine-void-ratio", "0.5"], "--size-ratio"),
        (&["packing", "no/such/file.toml"], "no/such/file.toml"),
    ];
    for (args, needle) in cases {
        let (rc, _, err) = run(args);
        assert_eq!(rc, 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    let dir = common::temp_dir("bad-packing");
    for (text, needle) in [
        ("coarse_packing_density = 0.5\nrrsb = { size_mm = 4.0, n = 1.0 }", "fine_packing_density"),
        ("coarse_packing_density = 0.5\nfine_packing_density = 0.7\nrrsb = { size_mm = -4.0, n = 1.0 }", "size_mm"),
        ("coarse_packing_density = 0.5\nfine_packing_density = 0.7\nrrsb = { size_mm = 4.0, n = 1.0 }\nlab_vma_pct = \
            150", "lab_vma_pct"),
        ("coarse_packing_density = 0.5\nfine_packing_density = 0.7\nsieves_mm = [12.5, 9.5]\npercent_passing = [100, \
            120]", "percent"),
        ("coarse_packing_density = \"x\"\nfine_packing_density = 0.7", "coarse_packing_density"),
    ] {
        let p = dir.join("bad.toml");
        std::fs::write(&p, text).unwrap();
        let (rc, _, err) = run(&["packing", p.to_str().unwrap()]);
        assert_eq!(rc, 1, "{text}: {err}");
        assert!(err.contains(needle), "{text}: {err}");
        assert!(!err.contains("panicked"), "{text}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
