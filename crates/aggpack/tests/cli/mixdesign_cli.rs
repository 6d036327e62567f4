//! The `volumetrics`, `compaction` and `plot compaction` commands on the fixtures and on bad input:
//! every bad input exits 1 with a message naming the field or file, never a panic.

use crate::common;
use crate::common::run;

#[test]
fn volumetrics_flags_json_keys() {
    // The worked example of the crate's volumetrics test (Gmb 2.442, Gmm 2.535, Pb 5.3 %, Gsb 2.703, Gb 1.030).
    let example = ["volumetrics", "--gmb", "2.442", "--gmm", "2.535", "--pb", "5.3", "--gsb", "2.703", "--gb", "1.030"];
    let (rc, out, err) = run(&[&example[..], &["--p200", "5.9", "--json"]].concat());
    assert_eq!(rc, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["va_pct", "vma_pct", "vfa_pct", "gse", "pba_pct", "pbe_pct", "dust_proportion"] {
        assert!(v.get(k).and_then(|x| x.as_f64()).is_some(), "missing {k}: {out}");
    }
    assert!((v["vma_pct"].as_f64().unwrap() - 14.44417314095449).abs() < 1e-9);
    // Without P200 the dust proportion is null (docs/json.md: keys are always present).
    let (_, out, _) = run(&[&example[..], &["--json"]].concat());
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["dust_proportion"].is_null(), "{out}");
}

#[test]
fn volumetrics_file_with_spec_checks() {
    let (rc, out, err) = run(&["volumetrics", "fixtures/examples/specimen_example.toml", "--json"]);
    assert_eq!(rc, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["spec"]["pass"], serde_json::Value::Bool(false));
    assert!(v["spec"]["checks"].as_array().unwrap().len() >= 5);
}

#[test]
fn compaction_csv_and_xlsx_agree() {
    let args =
        |f: &'static str| vec!["compaction", f, "--gmm", "2.500", "--final-gmb", "2.428", "--mass", "4700", "--json"];
    let (rc, csv, err) = run(&args("fixtures/examples/sgc_log_example.csv"));
    assert_eq!(rc, 0, "{err}");
    let (rc, xlsx, err) = run(&args("fixtures/examples/sgc_log_example.xlsx"));
    assert_eq!(rc, 0, "{err}");
    let a: serde_json::Value = serde_json::from_str(&csv).unwrap();
    let b: serde_json::Value = serde_json::from_str(&xlsx).unwrap();
    for k in ["initial_density_pct_gmm", "compaction_slope", "locking_point", "cei", "tdi"] {
        assert!(a.get(k).is_some(), "missing {k}");
        assert_eq!(a[k], b[k], "{k}");
    }
    // The log is %Gmm = 85 + 5.5 log10 N rounded to 0.1 mm heights: the slope is 5.5 to the rounding.
    assert!((a["compaction_slope"].as_f64().unwrap() - 5.5).abs() < 0.02);
    assert!(a["tdi"].is_null(), "the log never reaches 98 %Gmm");
}

#[test]
fn plot_compaction_writes_svg() {
    let out = std::env::temp_dir().join(format!("aggpack_curve_{}.svg", std::process::id()));
    let o = out.to_string_lossy().to_string();
    let (rc, _, err) = run(&[
        "plot",
        "compaction",
        "fixtures/examples/sgc_log_example.csv",
        "--gmm",
        "2.5",
        "--final-gmb",
        "2.428",
        "-o",
        &o,
    ]);
    assert_eq!(rc, 0, "{err}");
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.contains("<svg") && svg.contains("Ndes"));
    let _ = std::fs::remove_file(&out);
}

#[test]
fn bad_input_is_a_clear_error() {
    let log = "fixtures/examples/sgc_log_example.csv";
    // A valid `volumetrics` call (Gmb 2.4, Pb 5 %) with extra flags.
    let vol = |extra: &[&'static str]| -> Vec<&'static str> {
        let mut v =
            vec!["volumetrics", "--gmb", "2.4", "--gmm", "2.535", "--pb", "5", "--gsb", "2.703", "--gb", "1.03"];
        v.extend_from_slice(extra);
        v
    };
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["volumetrics"], "--gmb"),
        (vec!["volumetrics", "--gmb", "2.6", "--gmm", "2.535", "--pb", "5.3", "--gsb", "2.703", "--gb", "1.03"], "gmb"),
        (vec!["volumetrics", "--gmb", "NaN", "--gmm", "2.535", "--pb", "5.3", "--gsb", "2.703", "--gb", "1.03"], "gmb"),
        (
            vec!["volumetrics", "--gmb", "2.4", "--gmm", "2.535", "--pb", "120", "--gsb", "2.703", "--gb", "1.03"],
            "pb_pct",
        ),
        (vol(&["--p200=-3"]), "p200_pct"),
        (vol(&["--nmas", "11"]), "NMAS"),
        (vec!["volumetrics", "/nonexistent/specimen.toml"], "nonexistent"),
        (vec!["volumetrics", log], "not a specimen file"),
        (vec!["compaction", "fixtures/examples/specimen_example.toml", "--gmm", "2.5", "--final-gmb", "2.4"], "header"),
        (vec!["compaction", log, "--gmm", "2.5"], "final Gmb"),
        (vec!["compaction", log, "--gmm", "2.5", "--final-gmb", "2.6"], "final_gmb"),
        (vec!["compaction", log, "--gmm", "9", "--final-gmb", "2.4"], "gmm"),
        (vec!["compaction", log, "--gmm", "2.5", "--final-gmb", "2.428", "--nini", "8"], "--ndes"),
        (vec!["compaction", log, "--gmm", "2.5", "--final-gmb", "2.428", "--nini", "8", "--ndes", "500"], "500"),
        (vec!["compaction", log, "--gmm", "2.5", "--final-gmb", "2.428", "--lp-rule", "9-9"], "locking-point"),
        (vec!["compaction", log, "--gmm", "2.5", "--final-gmb", "2.428", "--resolution", "0"], "height_resolution_mm"),
        (vec!["compaction", log, "--gmm", "2.5", "--final-gmb", "2.428", "--area", "simpson"], "--area"),
        (vec!["compaction", "/nonexistent/log.csv", "--gmm", "2.5", "--final-gmb", "2.4"], "nonexistent"),
        (vec!["compaction", "/nonexistent/log.xlsx", "--gmm", "2.5", "--final-gmb", "2.4"], "nonexistent"),
        (vec!["plot", "compaction", log, "--gmm", "2.5", "--final-gmb", "2.428", "-o", "/tmp/x.pdf"], ".svg"),
    ];
    for (args, needle) in cases {
        let (rc, _, err) = run(&args);
        assert_eq!(rc, 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: expected '{needle}' in: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn malformed_logs() {
    let dir = common::temp_dir("md");
    let cases = [
        ("gyration,height_mm\n1,120\n2,abc\n", "abc"),
        ("gyration,height_mm\n1,120\n1,119\n", "increase"),
        ("gyration,height_mm\n1,120\n2,-119\n", "height_mm"),
        ("gyration,height_mm\n1.5,120\n2,119\n", "whole"),
        ("gyration,height_mm\n", "no data"),
        ("gyration,height_mm\n1,120\n", "at least 2"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let p = dir.join(format!("log{i}.csv"));
        std::fs::write(&p, text).unwrap();
        let (rc, _, err) = run(&["compaction", p.to_str().unwrap(), "--gmm", "2.5", "--final-gmb", "2.3"]);
        assert_eq!(rc, 1, "{text}: {err}");
        assert!(err.contains(needle), "{text}: expected '{needle}' in {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
