//! The exported decks against their reviewed golden copies (`fixtures/peers/export/*.in`; rewrite them with
//! `AGGPACK_BLESS=1 cargo test -p peer-io --test decks` after a deliberate change, and review the diff), the
//! data files against the scene, and the refusals of what a peer cannot express.

use dem_core::SceneFile;
use peer_io::{export_scene, ExportOptions, Peer, PeerError};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn export(scene: &Path, peer: Peer, every: u64) -> Result<peer_io::Deck, PeerError> {
    let f = SceneFile::load(scene)?;
    let s = f.build()?;
    export_scene(&f, &s, &ExportOptions { peer, dump_every: every })
}

#[test]
fn decks_match_their_golden_copies() {
    let bless = std::env::var_os("AGGPACK_BLESS").is_some();
    for stem in ["small_generated_cylinder", "steel_mould_pairs"] {
        for peer in [Peer::Liggghts, Peer::Lammps] {
            let scene = root().join(format!("fixtures/examples/dem/{stem}.toml"));
            let deck = export(&scene, peer, 5000).unwrap();
            let golden = root().join(format!("fixtures/peers/export/{stem}.{}.in", peer.name()));
            if bless {
                std::fs::write(&golden, &deck.input).unwrap();
                continue;
            }
            let want = std::fs::read_to_string(&golden).unwrap_or_else(|e| panic!("{}: {e}", golden.display()));
            assert_eq!(deck.input, want, "{} differs from the export (AGGPACK_BLESS=1 rewrites it)", golden.display());
        }
    }
}

#[test]
fn the_data_file_lists_every_sphere_as_the_scene_holds_it() {
    let scene = root().join("fixtures/examples/dem/small_generated_cylinder.toml");
    let f = SceneFile::load(&scene).unwrap();
    let s = f.build().unwrap();
    let deck = export_scene(&f, &s, &ExportOptions { peer: Peer::Liggghts, dump_every: 100 }).unwrap();
    let sp = s.spheres();
    assert!(deck.data.contains(&format!("\n{} atoms\n", sp.len())));
    // Linear law, one radius, one material: one sphere type and one wall type.
    assert!(deck.data.contains("\n2 atom types\n"), "{}", &deck.data[..200]);
    let atoms: Vec<Vec<f64>> = deck
        .data
        .split("\nAtoms\n\n")
        .nth(1)
        .unwrap()
        .split("\n\nVelocities")
        .next()
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|w| w.parse().unwrap()).collect())
        .collect();
    assert_eq!(atoms.len(), sp.len());
    for (i, a) in atoms.iter().enumerate() {
        // id type diameter density x y z, every number read back to the same f64.
        assert_eq!(a[0] as usize, i + 1);
        assert_eq!(a[1], 1.0);
        assert_eq!(a[2], 2.0 * sp.radius[i]);
        assert_eq!(a[3], 2600.0);
        assert_eq!([a[4], a[5], a[6]], sp.pos[i]);
    }
    // The box holds every sphere and wall.
    assert!(deck.input.contains("zcylinder 1.05e-2 0e0 0e0"));
    assert!(deck.input.contains("zplane 0e0"));
}

#[test]
fn linear_pairs_carry_dem_cores_stiffness_and_dashpot() {
    // One sphere type of r = 1 mm against itself and against the wall: k_n = 2 E R* with R* = r/2 and r.
    let scene = root().join("fixtures/examples/dem/small_generated_cylinder.toml");
    let f = SceneFile::load(&scene).unwrap();
    let s = f.build().unwrap();
    let m = peer_io::model::PeerModel::from_scene(&f, &s, Peer::Liggghts).unwrap();
    let e = 5.0e7;
    let (r, rho) = (1e-3, 2600.0);
    let mass = rho * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let ss = m.linear_pair(0, 0).unwrap();
    let sw = m.linear_pair(0, 1).unwrap();
    let tol = 4.0 * f64::EPSILON;
    assert!((ss.kn_n_m / (2.0 * e * r / 2.0) - 1.0).abs() < tol, "{ss:?}");
    assert!((sw.kn_n_m / (2.0 * e * r) - 1.0).abs() < tol, "{sw:?}");
    assert!((ss.kt_n_m / (0.3 * ss.kn_n_m) - 1.0).abs() < tol);
    assert!((ss.m_eff_kg / (mass / 2.0) - 1.0).abs() < tol && (sw.m_eff_kg / mass - 1.0).abs() < tol);
    // gamma = 2 |beta| sqrt(k m*) with beta of e = 0.5.
    let l = 0.5f64.ln();
    let beta = -l / (l * l + std::f64::consts::PI.powi(2)).sqrt();
    assert!((ss.gamma_n_n_s_m / (2.0 * beta * (ss.kn_n_m * ss.m_eff_kg).sqrt()) - 1.0).abs() < tol);
    assert!((sw.gamma_t_n_s_m / (2.0 * beta * (sw.kt_n_m * sw.m_eff_kg).sqrt()) - 1.0).abs() < tol);
    assert!(m.linear_pair(1, 1).is_none(), "two wall types never touch");
}

const SCENE: &str = r#"
[simulation]
dt_s = 1e-6
steps = 10
gravity_m_s2 = [0.0, 0.0, -9.81]
cundall_damping = 0.0
[contact]
law = "hertz_mindlin"
[[materials]]
density_kg_m3 = 2600.0
youngs_modulus_pa = 5e7
poisson_ratio = 0.3
friction_coefficient = 0.7
restitution = 0.5
[particles]
material = 0
[particles.generate]
count = 5
radius_m = 0.001
box_min_m = [-0.004, -0.004, 0.0]
box_max_m = [0.004, 0.004, 0.01]
seed = 1
"#;

fn refusal(text: &str, peer: Peer) -> String {
    let f = SceneFile::parse(text, Path::new("scene.toml")).unwrap();
    let s = f.build().unwrap();
    match export_scene(&f, &s, &ExportOptions { peer, dump_every: 1 }) {
        Ok(_) => panic!("{} exported a scene it cannot express:\n{text}", peer.name()),
        Err(e @ PeerError::Unsupported { .. }) => e.to_string(),
        Err(e) => panic!("not an Unsupported error: {e}"),
    }
}

#[test]
fn what_a_peer_cannot_express_is_refused_naming_it() {
    let burgers = SCENE.replace(
        "law = \"hertz_mindlin\"",
        "law = \"burgers\"\n[contact.burgers]\ne_agg_pa = 5e7\nnu_agg = 0.3\nnu_mastic = 0.35\ne_m_pa = 1e6\n\
         eta_m_pa_s = 1e4\ne_k_pa = 1e6\neta_k_pa_s = 1e3",
    );
    let tilted = SCENE.to_string()
        + "[[walls]]\ntype = \"cylinder\"\nbase_m = [0.0, 0.0, -0.001]\naxis = [0.6, 0.0, 0.8]\nradius_m = 0.02\n\
           length_m = 0.05\n";
    let spinning = SCENE.to_string()
        + "[[walls]]\ntype = \"cylinder\"\nbase_m = [0.0, 0.0, -0.001]\naxis = [0.0, 0.0, 1.0]\nradius_m = 0.0105\n\
           length_m = 0.05\nangular_velocity_rad_s = [0.0, 0.0, 1.0]\n";
    let both = SCENE.to_string()
        + "[[walls]]\ntype = \"plane\"\npoint_m = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n\
           velocity_m_s = [0.0, 0.0, 0.01]\nangular_velocity_rad_s = [0.1, 0.0, 0.0]\n";
    let cases: Vec<(String, Peer, &str)> = vec![
        (burgers.clone(), Peer::Liggghts, "contact.law = \"burgers\""),
        (burgers, Peer::Lammps, "contact.law = \"burgers\""),
        (SCENE.replace("cundall_damping = 0.0", "cundall_damping = 0.2"), Peer::Liggghts, "cundall_damping = 0.2"),
        (SCENE.replace("\"hertz_mindlin\"", "\"hertz_mindlin_rolling\""), Peer::Lammps, "hertz_mindlin_rolling"),
        (
            SCENE.replace("[simulation]", "[simulation]\nwall_radius = \"equal_sphere\""),
            Peer::Liggghts,
            "wall_radius = \"equal_sphere\"",
        ),
        (tilted.clone(), Peer::Liggghts, "walls[0] (a cylinder with axis"),
        (tilted, Peer::Lammps, "walls[0] (a cylinder with axis"),
        (spinning, Peer::Liggghts, "walls[0] (a cylinder moving other than along its axis)"),
        (both, Peer::Liggghts, "walls[0] (a plane) with both"),
    ];
    for (text, peer, needle) in cases {
        let e = refusal(&text, peer);
        assert!(e.starts_with(&format!("{} cannot express", peer.name())) && e.contains(needle), "{needle:?}: {e}");
    }
}

#[test]
fn clumps_go_to_lammps_rigid_bodies_with_dem_cores_mass_properties_and_are_refused_by_liggghts() {
    let scene = root().join("fixtures/examples/dem/clumps_in_a_box.toml");
    let e = export(&scene, Peer::Liggghts, 10).unwrap_err().to_string();
    assert!(e.contains("[clumps]") && e.contains("fix rigid/small"), "{e}");
    let deck = export(&scene, Peer::Lammps, 5000).unwrap();
    let golden = root().join("fixtures/peers/export/clumps_in_a_box.lammps.in");
    if std::env::var_os("AGGPACK_BLESS").is_some() {
        std::fs::write(&golden, &deck.input).unwrap();
    } else {
        assert_eq!(deck.input, std::fs::read_to_string(&golden).unwrap(), "AGGPACK_BLESS=1 rewrites it");
    }
    let f = SceneFile::load(&scene).unwrap();
    let s = f.build().unwrap();
    let c = s.clumps().unwrap();
    let bodies = &deck.extra.iter().find(|(n, _)| n == peer_io::export::BODIES_FILE).unwrap().1;
    let rows: Vec<Vec<f64>> = bodies
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), c.len());
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), 20);
        assert_eq!(r[0] as usize, k + 1);
        assert_eq!(r[1].to_bits(), c.mass_kg[k].to_bits());
        // The inertia tensor's trace and determinant are the principal moments' (rotation invariants).
        let (i, p) = (&r[5..11], c.principal_kg_m2[k]);
        let trace = i[0] + i[1] + i[2];
        let det = i[0] * (i[1] * i[2] - i[5] * i[5]) - i[3] * (i[3] * i[2] - i[5] * i[4])
            + i[4] * (i[3] * i[5] - i[1] * i[4]);
        assert!((trace / (p[0] + p[1] + p[2]) - 1.0).abs() < 1e-12);
        assert!((det / (p[0] * p[1] * p[2]) - 1.0).abs() < 1e-9, "{det} {p:?}");
    }
    // Each member's atom names its clump, and the members' masses sum to the clump's.
    let atoms: Vec<Vec<f64>> = deck
        .data
        .split("\nAtoms\n\n")
        .nth(1)
        .unwrap()
        .split("\n\n")
        .next()
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    for k in 0..c.len() {
        let members = &c.members[c.member_start[k] as usize..c.member_start[k + 1] as usize];
        let mass: f64 = members
            .iter()
            .map(|&i| {
                let a = &atoms[i as usize];
                assert_eq!(a[7] as usize, k + 1);
                a[6] * std::f64::consts::PI / 6.0 * a[5].powi(3)
            })
            .sum();
        assert!((mass / c.mass_kg[k] - 1.0).abs() < 1e-12);
    }
}

#[test]
fn moving_planes_become_meshes_and_regions() {
    let text = SCENE.to_string()
        + "[[walls]]\ntype = \"plane\"\npoint_m = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n\
           velocity_m_s = [0.0, 0.0, 0.01]\n\
           [[walls]]\ntype = \"plane\"\npoint_m = [0.0, 0.0, 0.02]\nnormal = [0.0, 0.0, -1.0]\n\
           angular_velocity_rad_s = [0.0, 0.5, 0.0]\npivot_m = [0.0, 0.0, 0.02]\n";
    let f = SceneFile::parse(&text, Path::new("moving.toml")).unwrap();
    let s = f.build().unwrap();
    let l = export_scene(&f, &s, &ExportOptions { peer: Peer::Liggghts, dump_every: 5 }).unwrap();
    assert_eq!(l.extra.len(), 2);
    assert!(l.extra[0].1.starts_with("solid wall0\n") && l.extra[0].1.matches("facet normal 0e0 0e0 1e0").count() == 2);
    assert!(l.input.contains("fix move0 all move/mesh mesh mesh0 linear 0e0 0e0 1e-2"));
    let period = 2.0 * std::f64::consts::PI / 0.5;
    assert!(l.input.contains(&format!("rotate origin 0e0 0e0 2e-2 axis 0e0 1e0 0e0 period {period:e}")), "{}", l.input);
    let m = export_scene(&f, &s, &ExportOptions { peer: Peer::Lammps, dump_every: 5 }).unwrap();
    assert!(m.input.contains("variable        w0dz equal 1e-2*time"));
    assert!(m
        .input
        .contains("region          w0 plane 0e0 0e0 0e0 0e0 0e0 1e0 side in move v_w0dx v_w0dy v_w0dz units box"));
    assert!(m.input.contains("rotate v_w1th 0e0 0e0 2e-2 0e0 1e0 0e0 units box"));
}
