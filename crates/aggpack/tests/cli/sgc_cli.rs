//! `aggpack sgc run SPEC --json` on the tiny example: the promised keys, one value per gyration.

use crate::common;
use crate::common::aggpack;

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

/// `output.vtk_every` writes a `.vtu` snapshot per gyration and the `.pvd` series; a resumed run's series starts
/// with the snapshots written before its checkpoint.
#[test]
fn sgc_run_writes_paraview_snapshots_and_their_series() {
    let dir = common::temp_dir("sgc-cli-vtk");
    let snaps = dir.join("snaps");
    let tiny = std::fs::read_to_string(common::fixture("fixtures/examples/sgc/tiny.toml")).unwrap();
    let output = format!("\n[output]\nvtk_every = 1\nvtk_dir = {:?}\n", snaps.display().to_string());
    let (one, two) = (dir.join("one.toml"), dir.join("two.toml"));
    std::fs::write(&one, tiny.replace("gyrations = 2", "gyrations = 1") + &output).unwrap();
    std::fs::write(&two, tiny.clone() + &output).unwrap();
    let ckpt = dir.join("tiny.ckpt");
    let first = aggpack()
        .args(["sgc", "run", "--quiet", "--checkpoint-every", "1", "--checkpoint-file"])
        .arg(&ckpt)
        .arg(&one)
        .output()
        .unwrap();
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    assert!(String::from_utf8_lossy(&first.stderr).contains("tiny.pvd"));
    let again = aggpack().args(["sgc", "run", "--quiet", "--resume"]).arg(&ckpt).arg(&two).output().unwrap();
    assert!(again.status.success(), "{}", String::from_utf8_lossy(&again.stderr));
    for g in ["0001", "0002"] {
        let back = vtk_xml::read(&snaps.join(format!("tiny_{g}.vtu"))).unwrap();
        assert_eq!(back.kind, "UnstructuredGrid");
        assert_eq!(back.points.len(), 120);
        let r = back.array("PointData", "radius_m").unwrap().f64s().unwrap();
        // 2 mm coarse and 1 mm fine spheres, the coarse ones flagged.
        let near = |x: f64, y: f64| (x / y - 1.0).abs() < 1e-12;
        assert!(r.iter().all(|&r| near(r, 1e-3) || near(r, 5e-4)), "{r:?}");
        let coarse = back.array("PointData", "coarse").unwrap().i64s().unwrap();
        assert!(coarse.iter().zip(&r).all(|(&c, &r)| (c == 1) == near(r, 1e-3)));
        assert!(coarse.contains(&0) && coarse.contains(&1));
        let id = back.array("PointData", "particle_id").unwrap().i64s().unwrap();
        assert_eq!(id, (0..120).collect::<Vec<i64>>());
        // Every sphere lies in the 9 mm mould.
        assert!(back.points.iter().all(|p| (p[0] * p[0] + p[1] * p[1]).sqrt() < 4.5e-3 && p[2] > 0.0));
    }
    let pvd = std::fs::read_to_string(snaps.join("tiny.pvd")).unwrap();
    let sets: Vec<&str> = pvd.lines().filter(|l| l.contains("<DataSet")).collect();
    assert_eq!(sets.len(), 2, "{pvd}");
    assert!(sets[0].contains("timestep=\"1e0\"") && sets[0].contains("file=\"tiny_0001.vtu\""), "{pvd}");
    assert!(sets[1].contains("timestep=\"2e0\"") && sets[1].contains("file=\"tiny_0002.vtu\""), "{pvd}");
    let _ = std::fs::remove_dir_all(&dir);
}
