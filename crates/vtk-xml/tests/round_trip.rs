//! Files written by the writers and read back: every number and every cell returns bit for bit, bad shapes
//! are refused naming the field, and a cut file names what is missing.

use std::path::PathBuf;
use vtk_xml::{read, read_bytes, write_vtp, write_vtu, Cells, Field, Pvd, Topology, Values, VtkError};

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("vtk-xml-{}-{name}", std::process::id()))
}

/// Centres, radii, forces and clump ids of a test cloud.
type Cloud = (Vec<[f64; 3]>, Vec<f64>, Vec<[f64; 3]>, Vec<i32>);

fn cloud(n: usize) -> Cloud {
    let pts: Vec<[f64; 3]> = (0..n).map(|i| [i as f64 * 1e-3, -(i as f64).sqrt(), 1.0 / (i as f64 + 3.0)]).collect();
    let r: Vec<f64> = (0..n).map(|i| 1e-4 * (1.0 + (i % 7) as f64 / 3.0)).collect();
    let f: Vec<[f64; 3]> = (0..n).map(|i| [(i as f64).sin(), f64::MIN_POSITIVE, -1e300 * i as f64]).collect();
    let id: Vec<i32> = (0..n as i32).map(|i| i / 3 - 1).collect();
    (pts, r, f, id)
}

#[test]
fn particles_come_back_bit_for_bit() {
    let (pts, r, f, id) = cloud(257);
    let p = tmp("p.vtu");
    let fields = [
        Field::scalar("radius_m", &r),
        Field::vector("force_n", &f),
        Field { name: "clump_id", components: 1, values: Values::I32(&id) },
    ];
    let bytes = write_vtu(&p, &pts, Topology::Vertices, &fields, &[]).unwrap();
    assert_eq!(bytes, std::fs::metadata(&p).unwrap().len());
    let back = read(&p).unwrap();
    assert_eq!(back.kind, "UnstructuredGrid");
    assert_eq!(back.points, pts);
    assert_eq!(back.array("PointData", "radius_m").unwrap().f64s().unwrap(), r);
    let fb = back.array("PointData", "force_n").unwrap();
    assert_eq!(fb.components, 3);
    assert_eq!(fb.f64s().unwrap(), f.as_flattened());
    assert_eq!(
        back.array("PointData", "clump_id").unwrap().i64s().unwrap(),
        id.iter().map(|&i| i as i64).collect::<Vec<_>>()
    );
    // Every point is one vertex cell.
    let conn = back.array("Cells", "connectivity").unwrap().i64s().unwrap();
    let off = back.array("Cells", "offsets").unwrap().i64s().unwrap();
    let types = back.array("Cells", "types").unwrap().i64s().unwrap();
    assert_eq!(conn, (0..257).collect::<Vec<i64>>());
    assert_eq!(off, (1..=257).collect::<Vec<i64>>());
    assert!(types.iter().all(|&t| t == vtk_xml::VTK_VERTEX as i64) && types.len() == 257);
    let _ = std::fs::remove_file(&p);
}

#[test]
fn polygons_and_lines_come_back() {
    // A square and a triangle sharing an edge.
    let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [2.0, 0.5, 0.0]];
    let conn = [0, 1, 2, 3, 1, 4, 2];
    let off = [4, 7];
    let wall = [0i32, 1];
    let p = tmp("w.vtp");
    let cells = Cells { connectivity: &conn, offsets: &off };
    let cd = [Field { name: "wall", components: 1, values: Values::I32(&wall) }];
    write_vtp(&p, &pts, Topology::Polygons(cells), &[], &cd).unwrap();
    let back = read(&p).unwrap();
    assert_eq!(back.kind, "PolyData");
    assert_eq!(back.points, pts.to_vec());
    assert_eq!(back.array("Polys", "connectivity").unwrap().i64s().unwrap(), conn.to_vec());
    assert_eq!(back.array("Polys", "offsets").unwrap().i64s().unwrap(), off.to_vec());
    assert_eq!(back.array("CellData", "wall").unwrap().i64s().unwrap(), vec![0, 1]);
    // The same cells in a grid get polygon and triangle types.
    let q = tmp("w.vtu");
    write_vtu(&q, &pts, Topology::Polygons(cells), &[], &cd).unwrap();
    let types = read(&q).unwrap().array("Cells", "types").unwrap().i64s().unwrap();
    assert_eq!(types, vec![vtk_xml::VTK_POLYGON as i64, vtk_xml::VTK_TRIANGLE as i64]);
    // Contact lines with a force per line.
    let l = tmp("c.vtp");
    let lc = [0, 1, 1, 2];
    let lo = [2, 4];
    let fl = [3.5, 0.25];
    write_vtp(
        &l,
        &pts[..3],
        Topology::Lines(Cells { connectivity: &lc, offsets: &lo }),
        &[],
        &[Field::scalar("force_n", &fl)],
    )
    .unwrap();
    let back = read(&l).unwrap();
    assert_eq!(back.array("Lines", "connectivity").unwrap().i64s().unwrap(), lc.to_vec());
    assert_eq!(back.array("CellData", "force_n").unwrap().f64s().unwrap(), fl.to_vec());
    for f in [p, q, l] {
        let _ = std::fs::remove_file(f);
    }
}

#[test]
fn bad_shapes_are_refused_naming_the_field() {
    let pts = [[0.0; 3], [1.0; 3]];
    let r = [1.0];
    let e = write_vtu(&tmp("x.vtu"), &pts, Topology::Vertices, &[Field::scalar("radius_m", &r)], &[]).unwrap_err();
    assert!(matches!(&e, VtkError::Shape { what, .. } if what == "radius_m"), "{e}");
    assert!(e.to_string().contains("1 values") && e.to_string().contains("2 points"), "{e}");
    let conn = [0, 5];
    let off = [2];
    let e = write_vtp(&tmp("x.vtp"), &pts, Topology::Lines(Cells { connectivity: &conn, offsets: &off }), &[], &[])
        .unwrap_err();
    assert!(e.to_string().contains("lines") && e.to_string().contains("index 1 = 5"), "{e}");
    let conn = [0, 1];
    let off = [3];
    let e = write_vtp(&tmp("x.vtp"), &pts, Topology::Polygons(Cells { connectivity: &conn, offsets: &off }), &[], &[])
        .unwrap_err();
    assert!(e.to_string().contains("polygons") && e.to_string().contains("offset 0 = 3"), "{e}");
    let two = [1.0, 2.0];
    let e = write_vtu(&tmp("x.vtu"), &pts, Topology::Vertices, &[Field::scalar("a\"b", &two)], &[]).unwrap_err();
    assert!(e.to_string().contains("field name"), "{e}");
}

#[test]
fn a_cut_file_names_the_array_that_is_missing() {
    let (pts, r, _, _) = cloud(50);
    let p = tmp("cut.vtu");
    write_vtu(&p, &pts, Topology::Vertices, &[Field::scalar("radius_m", &r)], &[]).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    let e = read_bytes(&bytes[..bytes.len() - 200], &p).unwrap_err().to_string();
    assert!(e.contains("radius_m") && e.contains("the block holds"), "{e}");
    let e = read_bytes(b"# vtk DataFile Version 3.0\nASCII\n", &p).unwrap_err().to_string();
    assert!(e.contains("AppendedData"), "{e}");
    let _ = std::fs::remove_file(&p);
}

#[test]
fn a_series_lists_its_files_in_order() {
    let mut s = Pvd::new();
    s.push(0.0, 0, "particles_000000000.vtu");
    s.push(0.0, 1, "walls_000000000.vtp");
    s.push(1.5e-3, 0, "particles_000000100.vtu");
    let t = s.text();
    let lines: Vec<&str> = t.lines().filter(|l| l.contains("<DataSet")).collect();
    assert_eq!(lines.len(), 3);
    assert!(lines[0].contains("timestep=\"0e0\"") && lines[0].contains("part=\"0\""));
    assert!(lines[1].contains("walls_000000000.vtp") && lines[1].contains("part=\"1\""));
    assert!(lines[2].contains("timestep=\"1.5e-3\""));
    assert!(t.contains("type=\"Collection\"") && t.trim_end().ends_with("</VTKFile>"));
}

#[test]
fn a_stream_gets_the_bytes_of_the_file() {
    let (pts, r, _, _) = cloud(40);
    let fields = [Field::scalar("radius_m", &r)];
    let p = tmp("stream.vtu");
    let n = write_vtu(&p, &pts, Topology::Vertices, &fields, &[]).unwrap();
    let mut buf = Vec::new();
    assert_eq!(vtk_xml::write_vtu_to(&mut buf, &pts, Topology::Vertices, &fields, &[]).unwrap(), n);
    assert_eq!(buf, std::fs::read(&p).unwrap());
    assert_eq!(read_bytes(&buf, &p).unwrap().array("PointData", "radius_m").unwrap().f64s().unwrap(), r);
    let conn = [0, 1, 2];
    let off = [3];
    let tri = Topology::Polygons(Cells { connectivity: &conn, offsets: &off });
    let q = tmp("stream.vtp");
    let n = write_vtp(&q, &pts, tri, &[], &[]).unwrap();
    let mut buf = Vec::new();
    assert_eq!(vtk_xml::write_vtp_to(&mut buf, &pts, tri, &[], &[]).unwrap(), n);
    assert_eq!(buf, std::fs::read(&q).unwrap());
    // A bad shape is refused before anything is written.
    let mut buf = Vec::new();
    assert!(vtk_xml::write_vtp_to(&mut buf, &pts[..2], tri, &[], &[]).is_err() && buf.is_empty());
    for f in [p, q] {
        let _ = std::fs::remove_file(f);
    }
}
