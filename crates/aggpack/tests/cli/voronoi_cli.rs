//! `aggpack voronoi` and `aggpack pack` end to end, against the committed voro++ fixture.

use crate::common;
use crate::common::aggpack;

fn fixture(name: &str) -> std::path::PathBuf {
    common::fixture("fixtures/voronoi").join(name)
}

#[test]
fn voronoi_json_gives_voro_plus_plus_neighbours_in_seed_order() {
    let out = aggpack()
        .args(["voronoi"])
        .arg(fixture("random_50_cube.seeds.csv"))
        .args(["--box", "0,0,0,1,1,1", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cells = v["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 50);
    let voro = std::fs::read_to_string(fixture("random_50_cube.voro.txt")).unwrap();
    let mut total = 0.0;
    for (i, (cell, line)) in cells.iter().zip(voro.lines()).enumerate() {
        let mut it = line.split_whitespace();
        assert_eq!(it.next().unwrap().parse::<usize>().unwrap(), i);
        let vol: f64 = it.next().unwrap().parse().unwrap();
        let mut nb: Vec<u64> = it.map(|t| t.parse::<i64>().unwrap()).filter(|&j| j >= 0).map(|j| j as u64).collect();
        nb.sort_unstable();
        let ours: Vec<u64> = cell["neighbours"].as_array().unwrap().iter().map(|x| x.as_u64().unwrap()).collect();
        assert_eq!(ours, nb, "cell {i}");
        let v = cell["volume"].as_f64().unwrap();
        assert!((v - vol).abs() <= 1e-5 * vol, "cell {i}: {v} vs voro++ {vol}");
        total += v;
    }
    assert!((total - 1.0).abs() < 1e-12);
}

#[test]
fn voronoi_refuses_bad_input_with_a_message() {
    let dir = common::temp_dir("voronoi-cli");
    let cases = [
        ("x,y,z\n0.5,0.5,0.5\n0.5,0.5,0.5\n", "coincide"),
        ("x,y,z\n0.5,nope,0.5\n", "column y"),
        ("x,y\n0.5,0.5\n", "no column `z`"),
        ("x,y,z\n0.5,0.5,1.5\n", "outside the domain"),
    ];
    for (k, (text, needle)) in cases.iter().enumerate() {
        let p = dir.join(format!("case{k}.csv"));
        std::fs::write(&p, text).unwrap();
        let out = aggpack().arg("voronoi").arg(&p).args(["--box", "0,0,0,1,1,1"]).output().unwrap();
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "case {k}: {err}");
    }
    let out = aggpack().arg("voronoi").arg(dir.join("case0.csv")).args(["--box", "0,0,0,1,1,0"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pack_writes_contained_particles() {
    let dir = common::temp_dir("pack-cli");
    let vtk = dir.join("pack.vtp");
    let cells = dir.join("cells.vtp");
    let out = aggpack()
        .args(["pack", "-n", "30", "--box", "0,0,0,1,1,1", "--mesh-level", "2", "--json", "-o"])
        .arg(&vtk)
        .arg("--cells-vtk")
        .arg(&cells)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["cells"], 30);
    assert!(v["distribution_error"].as_f64().unwrap() < 1e-6);
    assert!(v["worst_containment_violation"].as_f64().unwrap() <= 1e-12);
    let phi = v["solid_fraction"].as_f64().unwrap();
    assert!(phi > 0.0 && phi <= 0.5 + 1e-12);
    // The particles: 30 meshes of 162 vertices and 320 triangles, each triangle with its particle's id.
    let back = vtk_xml::read(&vtk).unwrap();
    assert_eq!(back.kind, "PolyData");
    assert_eq!(back.points.len(), 30 * 162);
    assert!(back.points.iter().all(|p| p.iter().all(|x| (-1e-9..=1.0 + 1e-9).contains(x))));
    let off = back.array("Polys", "offsets").unwrap().i64s().unwrap();
    assert_eq!(off, (1..=30 * 320).map(|k| 3 * k).collect::<Vec<i64>>());
    let id = back.array("CellData", "particle_id").unwrap().i64s().unwrap();
    assert!((0..30).all(|k| id[320 * k..320 * (k + 1)].iter().all(|&i| i == k as i64)));
    // The cells: every face a polygon of at least 3 points inside the box, with its cell's id; every cell has
    // faces.
    let back = vtk_xml::read(&cells).unwrap();
    let conn = back.array("Polys", "connectivity").unwrap().i64s().unwrap();
    let off = back.array("Polys", "offsets").unwrap().i64s().unwrap();
    assert!(off.windows(2).all(|w| w[1] - w[0] >= 3) && off[0] >= 3 && *off.last().unwrap() == conn.len() as i64);
    assert!(back.points.iter().all(|p| p.iter().all(|x| (-1e-9..=1.0 + 1e-9).contains(x))));
    let id = back.array("CellData", "cell_id").unwrap().i64s().unwrap();
    assert_eq!(id.len(), off.len());
    assert!((0..30).all(|k| id.contains(&k)));
    // A legacy .vtk name is refused, naming the flag and the name to give.
    let out = aggpack()
        .args(["pack", "-n", "3", "--box", "0,0,0,1,1,1", "--mesh-level", "1", "-o"])
        .arg(dir.join("old.vtk"))
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && e.contains("-o") && e.contains("old.vtp") && e.contains("legacy"), "{e}");
    assert!(!dir.join("old.vtk").exists() && !dir.join("old.vtp").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn demo_shows_the_constrained_tessellation() {
    let out = aggpack().arg("demo").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let section = &text[text.find("== voronoi-cvt").expect("voronoi section")..];
    let power = section.lines().find(|l| l.starts_with("power diagram")).expect("power row");
    let cols: Vec<&str> = power.split_whitespace().rev().collect();
    // columns from the right: time, iterations, W1 error, volume CV
    let (error, cv): (f64, f64) = (cols[2].parse().unwrap(), cols[3].parse().unwrap());
    assert!(error < 1e-6, "power Newton error {error}");
    assert!((cv - 0.676).abs() < 0.01, "volume CV {cv}");
    let moves = section.lines().find(|l| l.starts_with("random moves")).expect("moves row");
    let e: f64 = moves.split_whitespace().rev().nth(2).unwrap().parse().unwrap();
    assert!(e <= 0.1, "random-moves error {e}");
}
