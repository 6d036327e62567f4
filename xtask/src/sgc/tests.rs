use super::*;

#[test]
fn speedup_gives_the_asked_inertial_number() {
    let s = speedup_for(3e-3, 2.0);
    let i = THETA_RAD * OMEGA_RAD_S * s * 2e-3 * (RHO_KG_M3 / PRESSURE_PA).sqrt();
    assert!((i - 3e-3).abs() < 3e-3 * 0.01, "S {s}, I {i}");
    assert_eq!(speedup_for(1.0, 2.0), 400.0);
    assert_eq!(speedup_for(1e-9, 2.0), 10.0);
}

#[test]
fn specimen_counts_fill_the_specimen_volume() {
    // Solid volume 0.62 (pi/4) 7^2 5 d_c^3 = 0.62 * 1.5 * 49 * 5 coarse-particle volumes.
    let full = 0.62 * 1.5 * 49.0 * 5.0;
    let (nc, nf) = specimen_counts(5.0, 60, 0.5, 0.0);
    assert!((nc - full).abs() < 1e-9 && nf == 0.0);
    let (nc, nf) = specimen_counts(5.0, 60, 0.5, 23.0);
    assert!((nc + nf * 0.125 - full).abs() < 1e-9, "{nc} {nf}");
    assert!((nf * 0.125 / (nc + nf * 0.125) - 0.23).abs() < 1e-12);
    // Few coarse particles at high fine fractions: the specimen grows to the minimum count.
    let (nc, _) = specimen_counts(5.0, 60, 0.5, 89.5);
    assert_eq!(nc, 60.0);
}

#[test]
fn cn_c_criteria_count_by_overlap_and_force() {
    // Three coarse spheres (r = 1 mm) in a row, A-B overlapping by 1.5 % of r, B-C by 3 %, and a fine sphere
    // far away; all centres in the zone.
    let r = 1e-3;
    let pos = [[0.0, 0.0, 0.0], [2.0 * r - 0.015 * r, 0.0, 0.0], [4.0 * r - 0.045 * r, 0.0, 0.0], [0.0, 0.0, 0.05]];
    let radii = [r, r, r, 0.25 * r];
    let coarse = [true, true, true, false];
    let zone = CentralZone { axis_xy_m: [0.0, 0.0], radius_m: 1.0, z_lo_m: -1.0, z_hi_m: 1.0 };
    let (o, f) = cn_c_criteria(&pos, &radii, &coarse, &zone, 5e7, &[0.0, 0.02, 0.05], &[0.5, 1.0]).unwrap();
    let at = |v: &[(f64, Option<f64>)], x: f64| v.iter().find(|p| p.0 == x).unwrap().1.unwrap();
    assert!((at(&o, 0.0) - 4.0 / 3.0).abs() < 1e-12, "{o:?}");
    assert!((at(&o, 0.02) - 2.0 / 3.0).abs() < 1e-12, "{o:?}");
    assert_eq!(at(&o, 0.05), 0.0);
    // Equal radii: forces in proportion to the overlaps, mean 2.25 % r: both above half the mean, one above it.
    assert!((at(&f, 0.5) - 4.0 / 3.0).abs() < 1e-12, "{f:?}");
    assert!((at(&f, 1.0) - 2.0 / 3.0).abs() < 1e-12, "{f:?}");
    // No coarse particle in the zone: no CN_c.
    let empty = CentralZone { axis_xy_m: [5.0, 5.0], radius_m: 0.1, z_lo_m: -1.0, z_hi_m: 1.0 };
    let (o, _) = cn_c_criteria(&pos, &radii, &coarse, &empty, 5e7, &[0.0], &[1.0]).unwrap();
    assert_eq!(o[0].1, None);
}

#[test]
fn mean_and_standard_error() {
    let (m, se) = mean_se(&[1.0, 2.0, 3.0, 4.0]);
    assert!((m - 2.5).abs() < 1e-12);
    assert!((se - (5.0f64 / 12.0).sqrt()).abs() < 1e-12);
    assert!(mean_se(&[1.0]).1.is_nan());
}

#[test]
fn snapshot_reads_back() {
    let dir = std::env::temp_dir().join(format!("xtask-sgc-vtu-{}", std::process::id()));
    let c = [[0.0, 1.0, 2.0], [1e-3, -2.5e-4, 3.0]];
    let (r, coarse, id) = ([5e-4, 2.5e-4], [1u8, 0], [0i64, 1]);
    let fields = [
        vtk_xml::Field::scalar("radius_m", &r),
        vtk_xml::Field { name: "coarse", components: 1, values: vtk_xml::Values::U8(&coarse) },
        vtk_xml::Field { name: "particle_id", components: 1, values: vtk_xml::Values::I64(&id) },
    ];
    let p = dir.join("case_0005.vtu");
    vtk_xml::write_vtu(&p, &c, vtk_xml::Topology::Vertices, &fields, &[]).unwrap();
    let st = read_snapshot(&p).unwrap();
    assert_eq!(st.pos, c.to_vec());
    assert_eq!(st.radii, r.to_vec());
    assert_eq!(st.is_coarse, vec![true, false]);
    // A file without the coarse flags is refused, naming the array.
    let q = dir.join("bare.vtu");
    vtk_xml::write_vtu(&q, &c, vtk_xml::Topology::Vertices, &fields[..1], &[]).unwrap();
    let e = read_snapshot(&q).err().unwrap().to_string();
    assert!(e.contains("coarse"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
