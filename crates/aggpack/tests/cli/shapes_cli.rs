//! `aggpack shapes generate` and `aggpack shapes fit` end to end.

use crate::common;
use crate::common::aggpack;

#[test]
fn generate_json_has_the_five_descriptors_per_particle_and_writes_meshes() {
    let dir = common::temp_dir("shapes");
    let obj = dir.join("p.obj");
    let vtk = dir.join("p.vtp");
    let out = aggpack()
        .args(["shapes", "generate", "--d2", "0.1", "--d3", "0.05", "--d8", "0.01", "-n", "3", "--seed", "7", "--json"])
        .arg("--obj")
        .arg(&obj)
        .arg("--vtk")
        .arg(&vtk)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ps = v["particles"].as_array().unwrap();
    assert_eq!(ps.len(), 3);
    for p in ps {
        for k in ["flatness", "elongation", "roundness", "sphericity", "regularity"] {
            let x = p[k].as_f64().unwrap();
            assert!(x.is_finite() && x > 0.0, "{k} = {x}");
        }
    }
    let obj_text = std::fs::read_to_string(&obj).unwrap();
    assert_eq!(obj_text.lines().filter(|l| l.starts_with("v ")).count(), 3 * 2562);
    // 3 particles of 5120 triangles, each with its particle's id.
    let back = vtk_xml::read(&vtk).unwrap();
    assert_eq!(back.points.len(), 3 * 2562);
    let id = back.array("CellData", "particle_id").unwrap().i64s().unwrap();
    assert_eq!(id.len(), 15360);
    assert!((0..3).all(|k| id[5120 * k..5120 * (k + 1)].iter().all(|&i| i == k as i64)));
    // same seed, same output
    let again = aggpack()
        .args(["shapes", "generate", "--d2", "0.1", "--d3", "0.05", "--d8", "0.01", "-n", "3", "--seed", "7", "--json"])
        .output()
        .unwrap();
    assert_eq!(again.stdout, out.stdout);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Particles whose area is below their hull's (Eq 5.3 undefined) are counted and named, not passed off silently
/// as perfectly regular.
#[test]
fn particles_below_their_hull_area_are_counted() {
    let args = ["shapes", "generate", "--d2", "0.1", "--d3", "0.05", "--d8", "0", "-n", "4", "--seed", "1"];
    let out = aggpack().args(args).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let below = v["particles"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["area"].as_f64().unwrap() < p["hull_area"].as_f64().unwrap())
        .count();
    assert!(below > 0, "this smooth population has particles below their hull area");
    assert_eq!(v["regularity_at_clamp_below_hull"].as_u64(), Some(below as u64));
    let text = String::from_utf8(aggpack().args(args).output().unwrap().stdout).unwrap();
    assert!(text.contains(&format!("regularity: {below} of 4 particles")), "{text}");
}

#[test]
fn bad_spectra_are_refused_with_the_field_named() {
    let out = aggpack().args(["shapes", "generate", "--d2", "-0.1"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("d2") && err.contains("-0.1"), "{err}");
    let out = aggpack().args(["shapes", "generate", "--d2", "3", "--d3", "3", "-n", "1"]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("radius not positive"));
    let out = aggpack().args(["shapes", "fit"]).output().unwrap();
    assert!(!out.status.success());
}

#[test]
fn fit_reports_the_achieved_descriptors() {
    let out = aggpack()
        .args([
            "shapes",
            "fit",
            "--flatness",
            "0.8",
            "--elongation",
            "0.85",
            "--particles",
            "6",
            "--validation",
            "12",
            "--max-degree",
            "8",
            "--mesh-level",
            "2",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rms = v["rms_residual"].as_f64().unwrap();
    assert!(rms.is_finite() && rms < 0.1, "rms {rms}");
}
