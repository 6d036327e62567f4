//! `aggpack study`: a study file expands into a sweep manifest, the committed reduced study analyses into the
//! Table 5.5-5.6 models and its figures, and a bad study file is refused naming the field.

use crate::common;
use crate::common::aggpack;

#[test]
fn the_reduced_study_expands_into_its_cases() {
    let out = aggpack()
        .args(["study", "expand"])
        .arg(common::fixture("fixtures/examples/study/shape-reduced.toml"))
        .output()
        .expect("aggpack runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).expect("UTF-8");
    // 20 design points and 3 F&E ratios at 4 shares.
    assert_eq!(text.matches("[[case]]").count(), 32, "{text}");
    assert!(text.contains("study = \"shape\""), "{text}");
    // -o writes the same manifest, names it on stderr, and keeps it the next time unless --force.
    let dir = common::temp_dir("study-cli-expand");
    let m = dir.join("m.toml");
    let expand = |extra: &[&str]| {
        aggpack()
            .args(["study", "expand"])
            .arg(common::fixture("fixtures/examples/study/shape-reduced.toml"))
            .arg("-o")
            .arg(&m)
            .args(extra)
            .output()
            .expect("aggpack runs")
    };
    let first = expand(&[]);
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    assert!(String::from_utf8_lossy(&first.stderr).contains(&format!("wrote {}", m.display())));
    assert_eq!(std::fs::read_to_string(&m).expect("manifest"), text);
    let again = expand(&[]);
    assert_eq!(again.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"), "{}", String::from_utf8_lossy(&again.stderr));
    assert!(expand(&["--force"]).status.success());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_committed_300_2000_and_fe_manifests_are_their_study_files_expanded() {
    for name in ["shape-300", "shape-2000", "fe-300"] {
        let out = aggpack()
            .args(["study", "expand"])
            .arg(common::fixture(&format!("fixtures/examples/study/{name}.toml")))
            .output()
            .expect("aggpack runs");
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let committed = std::fs::read_to_string(common::fixture(&format!("fixtures/studies/{name}/manifest.toml")))
            .expect("manifest");
        assert_eq!(String::from_utf8(out.stdout).expect("UTF-8"), committed, "{name}");
        assert_eq!(committed.matches("[[case]]").count(), 20, "{name}");
    }
}

#[test]
fn the_committed_fe_study_analyses_into_four_curves_without_a_shape_map() {
    let out = aggpack()
        .args(["study", "analyse"])
        .arg(common::fixture("fixtures/studies/fe-300/manifest.toml"))
        .arg("--out")
        .arg(common::fixture("fixtures/studies/fe-300/out"))
        .output()
        .expect("aggpack runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).expect("UTF-8");
    assert!(text.contains("cases run to their end: 0 shape, 18 flat-and-elongated; failed: 2"), "{text}");
    // No shape-map cases: no correlation matrix of zeros, and no model fitted.
    assert!(text.contains("descriptor correlations (Figure 5.15): not computed, 0 shape-map cases"), "{text}");
    assert!(!text.contains("ID ~ F + E"), "{text}");
    for ratio in ["2:1", "3:1", "4:1", "5:1"] {
        assert!(text.contains(&format!("flat and elongated {ratio} (Figure 5.19)")), "{ratio}: {text}");
    }
}

#[test]
fn the_committed_study_analyses_into_the_three_models_and_draws_its_figures() {
    let dir = common::temp_dir("study-cli-figures");
    let out = aggpack()
        .args(["study", "analyse"])
        .arg(common::fixture("fixtures/studies/shape-reduced/manifest.toml"))
        .arg("--out")
        .arg(common::fixture("fixtures/studies/shape-reduced/out"))
        .arg("--json")
        .arg("--plots")
        .arg(&dir)
        .output()
        .expect("aggpack runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let ok = v["cases_ok"].as_array().expect("cases_ok");
    let failed = v["failed"].as_array().expect("failed").len() as u64;
    assert_eq!(ok[0].as_u64().unwrap() + ok[1].as_u64().unwrap() + failed, 32);
    let models = v["models"].as_array().expect("models");
    assert_eq!(models.len(), 4);
    for m in &models[..3] {
        let r2 = m["fit"]["r2"].as_f64().unwrap_or_else(|| panic!("{} not fitted", m["name"]));
        assert!((0.0..=1.0).contains(&r2), "{}", m["name"]);
    }
    for stem in
        ["fig-5-16-predicted-vs-actual", "fig-5-17-id-flatness-elongation", "fig-5-22-coordination-distributions"]
    {
        let p = dir.join(format!("{stem}.svg"));
        let svg = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(svg.starts_with("<svg") && svg.len() > 1000, "{}", p.display());
    }
}

#[test]
fn a_bad_study_file_is_refused_naming_the_field() {
    let dir = common::temp_dir("study-cli-bad");
    let p = dir.join("bad.toml");
    std::fs::write(&p, "name = \"bad\"\nparticles = 0\n[design]\nkind = \"list\"\nspectra = [[0.1, 0.05, 0.01]]\n")
        .unwrap();
    let out = aggpack().args(["study", "expand"]).arg(&p).output().expect("aggpack runs");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("particles"), "{err}");
}
