//! The dump parsers on text as LIGGGHTS and LAMMPS write it: frames, columns and rows read back, and a cut or
//! malformed file refused naming its line.

use peer_io::dump::{pair_contacts, parse_dump, Atoms, FrameKind};
use peer_io::PeerError;

const TWO_FRAMES: &str = "ITEM: TIMESTEP
0
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ff ff ff
-1e-2 1e-2
-1e-2 1e-2
0 3e-2
ITEM: ATOMS id type x y z radius fx fy fz
2 1 0.001 0.002 0.003 0.0005 0 0 -1e-3
1 1 -0.001 0 0.001 0.0005 0 0 2.5e-3
ITEM: TIMESTEP
100
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ff ff ff
-1e-2 1e-2
-1e-2 1e-2
0 3e-2
ITEM: ATOMS id type x y z radius fx fy fz
1 1 -0.001 0 0.0009 0.0005 0 0 0
2 1 0.001 0.002 0.0029 0.0005 0 0 0
";

#[test]
fn frames_come_back_with_their_columns_and_rows() {
    let f = parse_dump(TWO_FRAMES, "atoms.dump").unwrap();
    assert_eq!(f.len(), 2);
    assert_eq!((f[0].timestep, f[1].timestep), (0, 100));
    assert_eq!(f[0].kind, FrameKind::Atoms);
    assert_eq!(f[0].rows(), 2);
    assert_eq!(f[0].box_m[2], [0.0, 3e-2]);
    assert_eq!(f[1].line, 12);
    let a = Atoms::from_frame(&f[0], "atoms.dump").unwrap();
    // Sorted by id, whatever order the ranks wrote.
    assert_eq!(a.id, vec![1, 2]);
    assert_eq!(a.pos_m[0], [-0.001, 0.0, 0.001]);
    assert_eq!(a.force_n.as_ref().unwrap()[1], [0.0, 0.0, -1e-3]);
    assert_eq!(a.index_of(2), Some(1));
}

fn dump_err(text: &str) -> (usize, String) {
    match parse_dump(text, "atoms.dump") {
        Err(PeerError::Dump { line, message, .. }) => (line, message),
        other => panic!("not a dump error: {other:?}"),
    }
}

#[test]
fn a_cut_or_malformed_dump_names_its_line() {
    // Cut in the middle of the second frame's rows.
    let cut: String = TWO_FRAMES.lines().take(21).map(|l| format!("{l}\n")).collect();
    let (line, m) = dump_err(&cut);
    assert_eq!(line, 22, "{m}");
    assert!(m.contains("row 2 of 2") && m.contains("cut short"), "{m}");
    // A word where a number belongs.
    let (line, m) = dump_err(&TWO_FRAMES.replace("0.002 0.003", "0.002 abc"));
    assert_eq!(line, 10);
    assert!(m.contains("column 5 (z) = \"abc\""), "{m}");
    // A row with a column missing.
    let (line, m) =
        dump_err(&TWO_FRAMES.replace("1 1 -0.001 0 0.001 0.0005 0 0 2.5e-3", "1 1 -0.001 0 0.001 0.0005 0 0"));
    assert_eq!(line, 11);
    assert!(m.contains("8 numbers, the frame has 9 columns"), "{m}");
    // A count that is not a number, and one too large to allocate.
    let (line, m) = dump_err(&TWO_FRAMES.replacen("\n2\n", "\ntwo\n", 1));
    assert_eq!(line, 4);
    assert!(m.contains("not a whole number"), "{m}");
    let (line, m) = dump_err(&TWO_FRAMES.replacen("\n2\n", "\n99999999999999\n", 1));
    assert_eq!(line, 4);
    assert!(m.contains("exceed"), "{m}");
    // Not a dump at all.
    let (line, m) = dump_err("x y z r\n0 0 0 1\n");
    assert_eq!(line, 1);
    assert!(m.contains("ITEM: TIMESTEP"), "{m}");
    let (_, m) = dump_err("\n\n");
    assert!(m.contains("no frame"), "{m}");
}

#[test]
fn bad_atoms_are_refused_naming_the_atom() {
    let f =
        parse_dump(&TWO_FRAMES.replace("2 1 0.001 0.002 0.003 0.0005", "1 1 0.001 0.002 0.003 0.0005"), "a").unwrap();
    let e = Atoms::from_frame(&f[0], "a").unwrap_err().to_string();
    assert!(e.contains("atom id 1 appears twice"), "{e}");
    let f = parse_dump(&TWO_FRAMES.replace("0.003 0.0005", "0.003 -0.0005"), "a").unwrap();
    let e = Atoms::from_frame(&f[0], "a").unwrap_err().to_string();
    assert!(e.contains("atom 2: radius = -0.0005"), "{e}");
    let f = parse_dump(&TWO_FRAMES.replace("x y z radius", "x y z diameter"), "a").unwrap();
    let e = Atoms::from_frame(&f[0], "a").unwrap_err().to_string();
    assert!(e.contains("no \"radius\" column"), "{e}");
    assert!(pair_contacts(&f[0], "a").unwrap_err().to_string().contains("lists atoms, not pair entries"));
}

#[test]
fn yade_text_exports_are_read_as_sphere_lists() {
    use peer_io::dump::{is_peer_dump, parse_xyzr};
    let text = "#format x_y_z_r_attrs\n0.001 0.002 0.003 0.0005 7\n-1e-3 0 5e-4 4e-4\n";
    assert!(!is_peer_dump(text) && is_peer_dump(TWO_FRAMES));
    let a = parse_xyzr(text, "yade.txt").unwrap();
    assert_eq!(a.id, vec![1, 2]);
    assert_eq!(a.pos_m[1], [-1e-3, 0.0, 5e-4]);
    assert_eq!(a.radius_m, vec![0.0005, 0.0004]);
    let e = parse_xyzr("#format x_y_z_r\n0 0 0 1e-3\n0 0 1e-3\n", "yade.txt").unwrap_err().to_string();
    assert!(e.contains("yade.txt, line 3") && e.contains("3 numbers"), "{e}");
    let e = parse_xyzr("0 0 0 0\n", "yade.txt").unwrap_err().to_string();
    assert!(e.contains("line 1") && e.contains("r = 0"), "{e}");
    let e = parse_xyzr("0 0 nan 1e-3\n", "yade.txt").unwrap_err().to_string();
    assert!(e.contains("z = nan is not finite"), "{e}");
}

/// The dumps of the Hertz steel-mould example run by each peer on 2 MPI ranks (`fixtures/peers/export/runs/`,
/// written by `cargo xtask peer-export --commit-dumps`): frames at steps 0 and 20000.
#[test]
fn dumps_of_real_peer_runs_read_back() {
    use peer_io::read_dump;
    use sgc_sim::measure::contacts_by_overlap;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scene = dem_core::SceneFile::load(&root.join("fixtures/examples/dem/steel_mould_pairs.toml")).unwrap();
    let built = scene.build().unwrap();
    let sp = built.spheres();
    for peer in ["liggghts", "lammps"] {
        let dir = root.join(format!("fixtures/peers/export/runs/steel_mould_pairs.{peer}"));
        let (ap, pp) = (dir.join("atoms.dump"), dir.join("pairs.dump"));
        let frames = read_dump(&ap).unwrap();
        assert_eq!(frames.iter().map(|f| f.timestep).collect::<Vec<_>>(), vec![0, 20000], "{peer}");
        // Step 0 is the exported data file read back: every centre and radius to the last bit (the data file
        // holds shortest round-trip decimals, the dump 17 significant digits), in the scene's order.
        let a0 = Atoms::from_frame(&frames[0], "atoms.dump").unwrap();
        assert_eq!(a0.id, (1..=sp.len() as u64).collect::<Vec<_>>(), "{peer}");
        assert_eq!(a0.pos_m, sp.pos, "{peer}");
        assert_eq!(a0.radius_m, sp.radius, "{peer}");
        // At the end the pair dump lists exactly the pairs that overlap in the atoms frame of the same step.
        let last = Atoms::from_frame(&frames[1], "atoms.dump").unwrap();
        let pf = read_dump(&pp).unwrap();
        let p_last = pf.iter().find(|f| f.timestep == 20000).unwrap();
        let pairs = pair_contacts(p_last, "pairs.dump").unwrap();
        let mut listed: Vec<(usize, usize)> = pairs
            .iter()
            .map(|c| {
                let (i, j) = (last.index_of(c.id_i).unwrap(), last.index_of(c.id_j).unwrap());
                (i.min(j), i.max(j))
            })
            .collect();
        listed.sort_unstable();
        let mut touching = contacts_by_overlap(&last.pos_m, &last.radius_m, 0.0).unwrap();
        touching.iter_mut().for_each(|p| *p = (p.0.min(p.1), p.0.max(p.1)));
        touching.sort_unstable();
        assert!(!listed.is_empty(), "{peer}");
        assert_eq!(listed, touching, "{peer}");
    }
}

/// The last frame of the clump scene run by LAMMPS on 2 ranks (`fix rigid/small`,
/// `fixtures/peers/export/runs/clumps_in_a_box_settled.lammps`): its atoms dump carries each member's clump (`mol`),
/// the clumps kept their members' layout (every member at its template distance from its clump's other
/// members), and the pair dump lists exactly the overlapping pairs of spheres of different clumps.
#[test]
fn a_lammps_clump_run_reads_back_rigid() {
    use peer_io::read_dump;
    use sgc_sim::measure::contacts_by_overlap;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scene = dem_core::SceneFile::load(&root.join("fixtures/examples/dem/clumps_in_a_box_settled.toml")).unwrap();
    let built = scene.build().unwrap();
    let (sp, c) = (built.spheres(), built.clumps().unwrap());
    let dir = root.join("fixtures/peers/export/runs/clumps_in_a_box_settled.lammps");
    let frame = read_dump(&dir.join("atoms.dump")).unwrap().pop().unwrap();
    assert_eq!(frame.timestep, 150_000);
    let atoms = Atoms::from_frame(&frame, "atoms.dump").unwrap();
    let mol_col = frame.column("mol").unwrap();
    let mol: Vec<u32> = (0..frame.rows()).map(|r| frame.row(r)[mol_col] as u32).collect();
    for k in 0..c.len() {
        let members = &c.members[c.member_start[k] as usize..c.member_start[k + 1] as usize];
        for (a, &i) in members.iter().enumerate() {
            let i = atoms.index_of(i as u64 + 1).unwrap();
            assert_eq!(mol[i], k as u32 + 1);
            for &j in &members[a + 1..] {
                let j = atoms.index_of(j as u64 + 1).unwrap();
                let d = |p: &[[f64; 3]], x: usize, y: usize| {
                    ((0..3).map(|e| (p[x][e] - p[y][e]).powi(2)).sum::<f64>()).sqrt()
                };
                let (now, then) = (d(&atoms.pos_m, i, j), d(&sp.pos, i, j));
                assert!((now - then).abs() < 1e-9 * then, "clump {k}: member distance {then} -> {now}");
            }
        }
    }
    let pf = read_dump(&dir.join("pairs.dump")).unwrap();
    let pairs = pair_contacts(pf.iter().find(|f| f.timestep == 150_000).unwrap(), "pairs.dump").unwrap();
    let mut listed: Vec<(usize, usize)> = pairs
        .iter()
        .map(|p| {
            let (i, j) = (atoms.index_of(p.id_i).unwrap(), atoms.index_of(p.id_j).unwrap());
            (i.min(j), i.max(j))
        })
        .collect();
    listed.sort_unstable();
    let mut touching: Vec<(usize, usize)> = contacts_by_overlap(&atoms.pos_m, &atoms.radius_m, 0.0)
        .unwrap()
        .into_iter()
        .filter(|&(i, j)| mol[i] != mol[j] || mol[i] == 0)
        .map(|(i, j)| (i.min(j), i.max(j)))
        .collect();
    touching.sort_unstable();
    assert!(!listed.is_empty());
    assert_eq!(listed, touching);
}
