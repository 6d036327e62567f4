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
    // The contact-force distribution of the final state (Eq 5.14) with its Eq 5.15 fit.
    assert!(v["force_pdf"]["contacts"].as_u64().unwrap() > 50, "{}", v["force_pdf"]);
    assert!(v["force_pdf"]["fit"]["p2"].as_f64().unwrap().is_finite());
}

#[test]
fn sgc_run_checkpoints_and_resumes() {
    let dir = common::temp_dir("sgc-cli-ckpt");
    let ckpt = dir.join("tiny.ckpt");
    let spec = common::fixture("fixtures/examples/sgc/tiny.toml");
    let first = aggpack()
        .args(["sgc", "run"])
        .arg(&spec)
        .args(["--json", "--checkpoint-every", "1", "--checkpoint-file"])
        .arg(&ckpt)
        .output()
        .unwrap();
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    assert!(ckpt.exists());
    // The checkpoint after the last gyration: resuming gyrates no further and measures the same state.
    let again = aggpack().args(["sgc", "run"]).arg(&spec).arg("--json").arg("--resume").arg(&ckpt).output().unwrap();
    assert!(again.status.success(), "{}", String::from_utf8_lossy(&again.stderr));
    let a: serde_json::Value = serde_json::from_slice(&first.stdout).unwrap();
    let b: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    for key in ["height_mm", "pct_gmm", "measures", "force_pdf", "steps"] {
        assert_eq!(a[key], b[key], "{key}");
    }
    let bad = aggpack().args(["sgc", "run"]).arg(&spec).arg("--resume").arg(dir.join("missing")).output().unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("missing"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sgc_run_refuses_a_bad_spec_naming_the_field() {
    let dir = common::temp_dir("sgc-cli");
    let p = dir.join("bad.toml");
    std::fs::write(
        &p,
        "[mould]\ndiameter_mm = 9.0\n[specimen]\nkind = \"binary\"\nparticles = 10\ncoarse_diameter_mm \
        = 2.0\nsize_ratio = 0.001\nfine_mass_percent = 30.0\n",
    )
    .unwrap();
    let out = aggpack().args(["sgc", "run"]).arg(&p).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("specimen.size_ratio"));
    let _ = std::fs::remove_dir_all(&dir);
}
