//! `aggpack dem run`: the JSON summary of a small scene and a clear error on a bad file.

use crate::common;
use crate::common::aggpack;

#[test]
fn dem_run_json_summary() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/examples/dem/small_generated_cylinder.toml");
    let out = std::env::temp_dir().join(format!("aggpack-dem-cli-{}", std::process::id()));
    let run = |extra: &[&str]| {
        let o = aggpack()
            .args(["dem", "run", scene, "--json", "--steps", "400", "--out"])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let j = run(&[]);
    assert_eq!(j["spheres"], 200);
    assert_eq!(j["steps"], 400);
    assert!(j["particle_steps_per_s"].as_f64().unwrap() > 0.0);
    assert!(j["packing_fraction"].as_f64().is_some());
    assert!(j["energies"]["kinetic_j"].as_f64().unwrap() > 0.0);
    assert!(out.join("final.txt").exists());
    // The summary gives the threads the scene ran on: a request of 0 runs on 1.
    assert_eq!(j["threads"], 1);
    assert_eq!(run(&["--threads", "0", "--force"])["threads"], 1);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn dem_run_bad_scene_fails_with_message() {
    let dir = common::temp_dir("dem-bad");
    let p = dir.join("bad.toml");
    std::fs::write(&p, "[simulation]\ndt_s = -1.0\n").unwrap();
    let o = aggpack().args(["dem", "run"]).arg(&p).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.toml"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
