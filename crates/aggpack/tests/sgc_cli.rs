//! `aggpack sgc run SPEC --json` on the tiny example: the promised keys, one value per gyration.

mod common;
use common::aggpack;

#[test]
fn sgc_run_json_has_the_promised_keys() {
    let out = aggpack()
        .args(["sgc", "run"])
        .arg(common::fixture("fixtures/examples/sgc/tiny.toml"))
        .arg("--json")
        .output()
        .expect("aggpack runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let n = v["gyrations"].as_array().expect("gyrations").len();
    assert_eq!(n, 2);
    assert_eq!(v["height_mm"].as_array().unwrap().len(), n);
    assert_eq!(v["pct_gmm"].as_array().unwrap().len(), n);
    assert!(v["wall_time_s"].as_f64().unwrap() > 0.0);
    assert_eq!(v["speedup"].as_f64(), Some(100.0));
}

#[test]
fn sgc_run_refuses_a_bad_spec_naming_the_field() {
    let dir = common::temp_dir("sgc-cli");
    let p = dir.join("bad.toml");
    std::fs::write(&p, "[mould]\ndiameter_mm = 9.0\n[specimen]\nkind = \"binary\"\nparticles = 10\ncoarse_diameter_mm = 2.0\nsize_ratio = 0.001\nfine_mass_percent = 30.0\n").unwrap();
    let out = aggpack().args(["sgc", "run"]).arg(&p).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("specimen.size_ratio"));
    let _ = std::fs::remove_dir_all(&dir);
}
