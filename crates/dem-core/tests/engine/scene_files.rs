//! Scene files: the examples parse and build; bad files give clear errors naming the key and value, never a panic.

use dem_core::SceneFile;
use std::path::{Path, PathBuf};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/examples/dem")
}

#[test]
fn generated_example_builds_and_runs() {
    let f = SceneFile::load(&examples().join("small_generated_cylinder.toml")).unwrap();
    let mut s = f.build().unwrap();
    assert_eq!(s.spheres().len(), 200);
    let r = s.run(200);
    assert!(r.stop.is_none());
    assert_eq!(s.law_name(), "linear_coulomb");
}

#[test]
fn every_example_builds_and_runs() {
    let mut names = Vec::new();
    for e in std::fs::read_dir(examples()).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "toml") {
            let f = SceneFile::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            // `settle_1000_hertz.toml` reads the shared settle cloud beside the repository, which a clone
            // elsewhere does not have.
            if let Some(c) = &f.particles.cloud {
                if !f.base_dir.join(c).exists() {
                    println!("{}: cloud {} not present, not run", path.display(), c.display());
                    continue;
                }
            }
            let mut s = f.build().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(s.run(100).stop.is_none(), "{}", path.display());
            names.push(path.file_name().unwrap().to_string_lossy().into_owned());
        }
    }
    for must in ["steel_mould_pairs.toml", "small_generated_cylinder.toml"] {
        assert!(names.iter().any(|n| n == must), "{names:?}");
    }
}

fn err_of(text: &str) -> String {
    let p = Path::new("bad.toml");
    match SceneFile::parse(text, p).and_then(|f| f.build().map(|_| ())) {
        Ok(()) => panic!("accepted a bad scene:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const GOOD: &str = r#"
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
box_min_m = [0.0, 0.0, 0.0]
box_max_m = [0.01, 0.01, 0.01]
seed = 1
"#;

#[test]
fn good_inline_scene_builds() {
    let f = SceneFile::parse(GOOD, Path::new("good.toml")).unwrap();
    assert_eq!(f.build().unwrap().spheres().len(), 5);
}

#[test]
fn the_wall_radius_convention_is_read() {
    let floor = "[[walls]]\ntype = \"plane\"\npoint_m = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n";
    let run = |convention: &str| {
        let text = GOOD.replace("[simulation]", &format!("[simulation]{convention}")) + floor;
        let f = SceneFile::parse(&text, Path::new("walls.toml")).unwrap();
        let mut s = f.build().unwrap();
        assert!(s.run(10).stop.is_none());
        f.simulation.wall_radius
    };
    assert_eq!(run(""), dem_core::WallRadius::HalfSpace);
    assert_eq!(run("\nwall_radius = \"half_space\""), dem_core::WallRadius::HalfSpace);
    assert_eq!(run("\nwall_radius = \"equal_sphere\""), dem_core::WallRadius::EqualSphere);
}

#[test]
fn pair_values_in_a_scene_file_build() {
    // Two materials; the pair (0, 1) gets its own restitution and friction, and (0, 0) its own friction.
    let second = "[[materials]]\ndensity_kg_m3 = 7800.0\nyoungs_modulus_pa = 2e8\npoisson_ratio = 0.25\n\
                  friction_coefficient = 0.2\nrestitution = 0.8\n";
    let pairs = "[[pairs]]\nmaterials = [1, 0]\nrestitution = 0.45\nfriction_coefficient = 0.1\n\
                 [[pairs]]\nmaterials = [0, 0]\nfriction_coefficient = 0.4\n";
    let text = GOOD.replace("[particles]", &format!("{second}{pairs}[particles]"));
    let f = SceneFile::parse(&text, Path::new("pairs.toml")).unwrap();
    assert_eq!(f.pairs.len(), 2);
    assert_eq!(f.pairs[0].materials, [1, 0]);
    assert_eq!(f.pairs[0].restitution, Some(0.45));
    assert_eq!(f.pairs[1].rolling_friction, None);
    let mut s = f.build().unwrap();
    assert!(s.run(5).stop.is_none());
}

#[test]
fn bad_scene_files_are_refused_clearly() {
    let cases: Vec<(String, &str)> = vec![
        (GOOD.replace("dt_s = 1e-6\n", ""), "dt_s"),
        (GOOD.replace("cundall_damping = 0.0\n", ""), "cundall_damping"),
        (GOOD.replace("dt_s = 1e-6", "dt_s = -1e-6"), "dt_s = -0.000001"),
        (GOOD.replace("dt_s = 1e-6", "dt_s = 1e-3"), "exceeds"),
        (GOOD.replace("dt_s = 1e-6", "dt_s = nan"), "dt_s = NaN"),
        (GOOD.replace("restitution = 0.5", "restitution = 1.5"), "restitution = 1.5"),
        (GOOD.replace("poisson_ratio = 0.3", "poisson_ratio = 0.7"), "poisson_ratio = 0.7"),
        (GOOD.replace("youngs_modulus_pa = 5e7", "youngs_modulus_pa = 0.0"), "youngs_modulus_pa = 0"),
        (GOOD.replace("hertz_mindlin", "hertz_mindlim"), "hertz_mindlim"),
        (GOOD.replace("material = 0", "material = 3"), "material 3"),
        (GOOD.replace("count = 5", "count = 5000"), "too full"),
        // Refused before anything is allocated (a thousand million spheres would take some 300 GB).
        (GOOD.replace("count = 5", "count = 1000000000"), "count = 1000000000 is more than the 10000000"),
        (GOOD.replace("count = 5", "count = 18446744073709551615"), "count = 18446744073709551615"),
        (GOOD.replace("radius_m = 0.001", "radius_m = 1e-300"), "10^15 sphere diameters"),
        // Fits by volume (half the box) but not by random sequential addition, which jams near 38 %: it gives
        // up after a million tries in a row without room rather than after 1000 per sphere.
        (GOOD.replace("count = 5", "count = 119"), "in a row without room"),
        (GOOD.replace("radius_m = 0.001", "radius_m = -0.001"), "radius_m = -0.001"),
        (GOOD.replace("steps = 10", "steps = \"ten\""), "steps"),
        (GOOD.replace("[contact]", "[contact]\nkt_over_kn = 0.3"), "kt_over_kn"),
        (GOOD.replace("law = \"hertz_mindlin\"", "law = \"linear_coulomb\""), "kt_over_kn is required"),
        (GOOD.replace("law = \"hertz_mindlin\"", "law = \"burgers\""), "contact.burgers"),
        (
            GOOD.to_string()
                + "[[walls]]\ntype = \"plane\"\npoint_m = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, \
            0.0]\n",
            "walls[0].normal",
        ),
        (
            GOOD.to_string()
                + "[[walls]]\ntype = \"cylinder\"\nbase_m = [0.0, 0.0, 0.0]\naxis = [0.0, 0.0, \
            1.0]\nradius_m = 0.0005\nlength_m = 1.0\n",
            "cylinder radius",
        ),
        (GOOD.to_string() + "[[walls]]\ntype = \"cone\"\n", "cone"),
        (GOOD.replace("[particles]", "[particles]\ncloud = \"nope.txt\""), "exactly one"),
        (GOOD.replace("seed = 1", "seed = 1\nextra = 2"), "extra"),
        ("not toml at all [".to_string(), "bad.toml"),
        (GOOD.to_string() + "[analysis]\nbox_min_m = [0.01, 0.0, 0.0]\nbox_max_m = [0.0, 0.01, 0.01]\n", "max > min"),
        (GOOD.to_string() + "[analysis]\nbox_min_m = [0.0, 0.0, 0.0]\nbox_max_m = [nan, 0.01, 0.01]\n", "analysis"),
        (GOOD.replace("[simulation]", "[simulation]\nthreads = 100000"), "threads"),
        // A safety fraction above 1 would pass steps beyond the critical estimate (allow_unsafe_dt does that).
        (GOOD.replace("[simulation]", "[simulation]\ndt_safety = 1e6"), "dt_safety = 1000000"),
        (GOOD.replace("[simulation]", "[simulation]\noverlap_limit = 50.0"), "overlap_limit = 50"),
        (GOOD.replace("law = \"hertz_mindlin\"", "law = \"linear_coulomb\"\nkt_over_kn = 100.0"), "kt_over_kn = 100"),
        (GOOD.to_string() + "[[pairs]]\nmaterials = [0, 2]\nfriction_coefficient = 0.3\n", "pairs[0].materials[1] = 2"),
        (GOOD.to_string() + "[[pairs]]\nmaterials = [0, 0]\nrestitution = 0.0\n", "pairs[0].restitution = 0"),
        (
            GOOD.to_string() + "[[pairs]]\nmaterials = [0, 0]\nfriction_coefficient = -0.1\n",
            "pairs[0].friction_coefficient = -0.1",
        ),
        (
            GOOD.to_string() + "[[pairs]]\nmaterials = [0, 0]\nfriction_coefficient = nan\n",
            "pairs[0].friction_coefficient = NaN",
        ),
        (
            GOOD.to_string()
                + "[[pairs]]\nmaterials = [0, 0]\nfriction_coefficient = 0.3\n[[pairs]]\nmaterials = [0, \
                    0]\nrestitution = 0.4\nfriction_coefficient = 0.2\n",
            "pairs[1].friction_coefficient = 0.2",
        ),
        (GOOD.to_string() + "[[pairs]]\nmaterials = [0, 0]\nrolling_friction = 0.1\n", "not used by this contact law"),
        (GOOD.to_string() + "[[pairs]]\nmaterials = [0, 0]\nfrction = 0.1\n", "frction"),
        (GOOD.to_string() + "[[pairs]]\nmaterials = [0]\nrestitution = 0.4\n", "an array of length 2"),
        (GOOD.replace("[simulation]", "[simulation]\nwall_radius = \"yade\""), "unknown variant `yade`"),
    ];
    for (text, needle) in cases {
        let e = err_of(&text);
        assert!(e.contains(needle), "expected {needle:?} in error: {e}");
        assert!(e.len() < 2000);
    }
}

/// A cylinder 1e307 m from the spheres: the overlap overflows to infinity, and the scene is refused with the
/// non-finite initial forces (not a panic in the contact law).
#[test]
fn a_wall_so_far_that_the_overlap_overflows_is_refused() {
    let text = GOOD.to_string()
        + "[[walls]]\ntype = \"cylinder\"\nbase_m = [0.0, 1e307, 0.0]\naxis = [0.0, 0.0, 1.0]\n\
           radius_m = 0.01\nlength_m = 0.05\nmaterial = 0\n";
    let f = SceneFile::parse(&text, Path::new("far.toml")).unwrap();
    let e = f.build().err().expect("a cylinder 1e307 m away is refused").to_string();
    assert!(e.contains("not finite"), "{e}");
}

/// A few spheres far apart in a box half a million diameters across: the generator's grid is sparse, so this takes
/// the memory of the spheres, not of the box.
#[test]
fn few_small_spheres_in_a_large_box_build() {
    let text = GOOD
        .replace("radius_m = 0.001", "radius_m = 1e-6")
        .replace("dt_s = 1e-6", "dt_s = 1e-10")
        .replace("box_max_m = [0.01, 0.01, 0.01]", "box_max_m = [1.0, 1.0, 1.0]");
    let f = SceneFile::parse(&text, Path::new("sparse.toml")).unwrap();
    assert_eq!(f.build().unwrap().spheres().len(), 5);
}

#[test]
fn missing_cloud_file_names_the_path() {
    let text = GOOD
        .replace(
            "[particles.generate]\ncount = 5\nradius_m = 0.001\nbox_min_m = [0.0, 0.0, \
        0.0]\nbox_max_m = [0.01, 0.01, 0.01]\nseed = 1\n",
            "",
        )
        .replace("[particles]", "[particles]\ncloud = \"does_not_exist.txt\"");
    let e = err_of(&text);
    assert!(e.contains("does_not_exist.txt"), "{e}");
}

#[test]
fn clumps_come_from_their_two_files() {
    let f = SceneFile::load(&examples().join("clumps_in_a_box.toml")).unwrap();
    let mut s = f.build().unwrap();
    // 27 bodies alternating template 0 (two members) and 1 (three members): 14 dimers, 13 trimers.
    assert_eq!(s.spheres().len(), 14 * 2 + 13 * 3);
    // Body 0 is template 0 at (1.5, 1.5, 2) mm unturned: its members sit at x = 1.5 -+ 0.4 mm.
    let sp = s.spheres();
    for want in [[0.0011, 0.0015, 0.002], [0.0019, 0.0015, 0.002]] {
        let hit =
            sp.pos.iter().zip(&sp.radius).any(|(p, &r)| (0..3).all(|c| (p[c] - want[c]).abs() < 1e-12) && r == 0.0006);
        assert!(hit, "no member at {want:?}");
    }
    // Body 1 (template 1 turned by its quaternion): every member keeps its distance from the body's origin.
    let q = dem_core::math::quat_normalize([0.939373, 0.258077, 0.165709, 0.153349]);
    for (x, r) in [([0.0, 0.0, 0.0], 0.0006), ([0.0006, 0.0002, 0.0], 0.00045), ([-0.0002, 0.0006, 0.0], 0.0004)] {
        let w = dem_core::math::add([0.0045, 0.0015, 0.002], dem_core::math::quat_rotate(q, x));
        let hit = sp.pos.iter().zip(&sp.radius).any(|(p, &rr)| (0..3).all(|c| (p[c] - w[c]).abs() < 1e-12) && rr == r);
        assert!(hit, "no member at {w:?}");
    }
    assert!(s.run(200).stop.is_none());
}

#[test]
fn bad_clump_files_name_the_line_and_value() {
    use dem_core::scene_file::{parse_clump_bodies, parse_clump_templates};
    let p = Path::new("t.txt");
    let e = parse_clump_templates("0 0 0 0 0.001\n0 1e-3 0 0\n", p).unwrap_err().to_string();
    assert!(e.contains("line 2") && e.contains("4 numbers, expected 5"), "{e}");
    let e = parse_clump_templates("0 0 0 0 -0.001\n", p).unwrap_err().to_string();
    assert!(e.contains("line 1") && e.contains("r = -0.001"), "{e}");
    let e = parse_clump_templates("1.5 0 0 0 0.001\n", p).unwrap_err().to_string();
    assert!(e.contains("template = 1.5"), "{e}");
    let e = parse_clump_templates("# only a comment\n", p).unwrap_err().to_string();
    assert!(e.contains("no template member"), "{e}");
    let e = parse_clump_bodies("0 0 0 0 1 0 0 0\n0 0 0 x 1 0 0 0\n", p).unwrap_err().to_string();
    assert!(e.contains("line 2") && e.contains("z = \"x\""), "{e}");
    let e = parse_clump_bodies("0 0 0 0 0 0 0 0\n", p).unwrap_err().to_string();
    assert!(e.contains("quaternion") && e.contains("no direction"), "{e}");
    // A quaternion is normalised on reading.
    let b = parse_clump_bodies("3, 1e-3, 0, 0, 2, 0, 0, 0 # a comment\n", p).unwrap();
    assert_eq!(b[0].template, 3);
    assert_eq!(b[0].orientation, [1.0, 0.0, 0.0, 0.0]);
}

#[test]
fn a_body_naming_a_missing_template_is_refused() {
    let dir = std::env::temp_dir().join(format!("dem-clump-files-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("t.txt"), "0 0 0 0 0.001\n").unwrap();
    std::fs::write(dir.join("b.txt"), "0 0.005 0.005 0.005 1 0 0 0\n7 0.005 0.005 0.008 1 0 0 0\n").unwrap();
    let gen = "[particles.generate]\ncount = 5\nradius_m = 0.001\nbox_min_m = [0.0, 0.0, 0.0]\n\
               box_max_m = [0.01, 0.01, 0.01]\nseed = 1\n";
    let text = GOOD.replace(gen, "").replace("[particles]\nmaterial = 0\n", "")
        + "[clumps]\ntemplates = \"t.txt\"\nbodies = \"b.txt\"\n";
    let f = SceneFile::parse(&text, &dir.join("s.toml")).unwrap();
    let e = f.build().map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("body 1 names template 7") && e.contains("t.txt"), "{e}");
    // Without [clumps] the scene has no particle at all.
    let e = err_of(&GOOD.replace(gen, ""));
    assert!(e.contains("exactly one of `cloud`"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn clump_r_ave_is_read_from_the_contact_section() {
    let path = examples().join("clumps_in_a_box.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace(
            "law = \"hertz_mindlin\"",
            "law = \"burgers\"\nclump_r_ave = \"clump\"\n[contact.burgers]\ne_agg_pa = 55e9\nnu_agg = 0.3\n\
             nu_mastic = 0.5\ne_m_pa = 22.973e6\neta_m_pa_s = 1389.33e6\ne_k_pa = 21.84e6\neta_k_pa_s = 9.69e6",
        )
        .replace("dt_s = 4e-6", "dt_s = 1e-7");
    let f = SceneFile::parse(&text, &path).unwrap();
    assert_eq!(f.contact.clump_r_ave, dem_core::ClumpRAve::Clump);
    let s = f.build().unwrap();
    let sp = s.spheres();
    // Every member brings its clump's equivalent radius, larger than the member's own (the members overlap
    // but each clump's union is larger than its largest member).
    assert_eq!(sp.r_ave_radius.len(), sp.len());
    assert!(sp.r_ave_radius.iter().zip(&sp.radius).all(|(ra, r)| ra > r), "{:?}", sp.r_ave_radius);
    let bad = text.replace("clump_r_ave = \"clump\"", "clump_r_ave = \"spheres\"");
    let e = SceneFile::parse(&bad, &path).unwrap_err().to_string();
    assert!(e.contains("clump_r_ave") && e.contains("spheres"), "{e}");
}
