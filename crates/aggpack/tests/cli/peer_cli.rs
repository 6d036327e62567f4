//! `aggpack export` / `aggpack import` and the ParaView output of `aggpack dem run`: a deck written for each
//! peer, refusals naming what a peer cannot express, committed dumps of real LIGGGHTS and LAMMPS runs read
//! back, and the binary VTK XML snapshots read back.

use crate::common::{aggpack, fixture, temp_dir};

#[test]
fn dem_run_writes_a_paraview_series_that_reads_back() {
    let dir = temp_dir("dem-vtu");
    let text = std::fs::read_to_string(fixture("fixtures/examples/dem/small_generated_cylinder.toml")).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, text.replace("[output]\n", "[output]\nvtk_every = 200\n")).unwrap();
    let o =
        aggpack().args(["dem", "run", "--quiet", "--steps", "400", "--out"]).arg(&dir).arg(&scene).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = vtk_xml::read(&dir.join("particles_000000400.vtu")).unwrap();
    assert_eq!(p.kind, "UnstructuredGrid");
    assert_eq!(p.points.len(), 200);
    let r = p.array("PointData", "radius_m").unwrap().f64s().unwrap();
    assert!(r.iter().all(|&x| x == 0.001));
    let body = p.array("PointData", "body").unwrap().i64s().unwrap();
    assert_eq!(body, (0..200).collect::<Vec<i64>>());
    assert!(p.points.iter().all(|q| q[2] > 0.0 && (q[0] * q[0] + q[1] * q[1]).sqrt() < 0.0105));
    let w = vtk_xml::read(&dir.join("walls_000000400.vtp")).unwrap();
    assert_eq!(w.kind, "PolyData");
    // The series lists both snapshots, particles and walls as parts 0 and 1.
    let pvd = std::fs::read_to_string(dir.join("dem.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 4);
    assert!(
        pvd.contains("file=\"particles_000000200.vtu\"") && pvd.contains("part=\"1\" file=\"walls_000000400.vtp\"")
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn export_writes_a_deck_per_peer_and_refuses_what_it_cannot_express() {
    let dir = temp_dir("export");
    for peer in ["liggghts", "lammps"] {
        let out = dir.join(peer);
        let o = aggpack()
            .args([
                "export",
                peer,
                "fixtures/examples/dem/steel_mould_pairs.toml",
                "--json",
                "--dump-every",
                "5000",
                "-o",
            ])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(j["spheres"], 150);
        assert_eq!(j["dump_every"], 5000);
        let deck = std::fs::read_to_string(out.join("in.aggpack")).unwrap();
        let golden =
            std::fs::read_to_string(fixture(&format!("fixtures/peers/export/steel_mould_pairs.{peer}.in"))).unwrap();
        assert_eq!(deck, golden, "the CLI writes the library's deck (its golden copy)");
        assert!(std::fs::read_to_string(out.join("data.aggpack")).unwrap().contains("\n150 atoms\n"));
    }
    // A compactor spec goes to LIGGGHTS (the library's golden deck) and is refused for LAMMPS, naming why.
    let o = aggpack()
        .args(["export", "liggghts", "fixtures/examples/sgc/tiny.toml", "--json", "-o"])
        .arg(dir.join("sgc"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["compactor"]["spheres"], 120);
    let deck = std::fs::read_to_string(dir.join("sgc/in.aggpack")).unwrap();
    let golden = std::fs::read_to_string(fixture("fixtures/peers/export/tiny.compactor.liggghts.in")).unwrap();
    assert_eq!(deck, golden);
    for f in ["compactor.toml", "mould.stl", "ram.stl", "data.aggpack"] {
        assert!(dir.join("sgc").join(f).exists(), "{f}");
    }
    let o = aggpack()
        .args(["export", "lammps", "fixtures/examples/sgc/tiny.toml", "-o"])
        .arg(dir.join("x"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("lammps cannot express a compactor specimen"), "{err}");
    let o = aggpack()
        .args(["export", "yade", "fixtures/examples/dem/steel_mould_pairs.toml", "-o"])
        .arg(dir.join("x"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("\"yade\": expected liggghts or lammps"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn import_of_a_compactor_export_gives_the_compactors_report() {
    let o =
        aggpack().args(["import", "fixtures/peers/export/runs/tiny.compactor.liggghts", "--json"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["gyrations"].as_array().unwrap().len(), 2);
    assert!(j["gyrations"][1]["pct_gmm"].as_f64().unwrap() > j["gyrations"][0]["pct_gmm"].as_f64().unwrap());
    assert!(j["measures"]["cn_c"].as_f64().is_some());
    let o = aggpack().args(["import", "fixtures/peers/export/runs/tiny.compactor.liggghts"]).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("2 of 2 gyrations") && text.contains("%Gmm"), "{text}");
    // A folder that is not a compactor export, and flags a compactor import does not take, are refused.
    let o = aggpack().args(["import", "fixtures/examples"]).output().unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("compactor.toml"), "{}", String::from_utf8_lossy(&o.stderr));
    let o = aggpack()
        .args(["import", "fixtures/peers/export/runs/tiny.compactor.liggghts", "--all-frames"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
}
