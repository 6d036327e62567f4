//! The dependency rules of `ARCHITECTURE.md`, checked on the manifests: each library crate may depend only
//! on the workspace crates listed here, nothing depends on the CLI, xtask or this test package, and the
//! rules a user relies on hold transitively (a gradation analysis never links the DEM). A scan of the
//! sources checks that the small shared numerical methods have their one home (`numerics`, nalgebra).

use aggpack_integration_tests::{workspace_manifests, Manifest};
use std::collections::{BTreeMap, BTreeSet};

/// The workspace crates each library crate may use (`ARCHITECTURE.md`, "Architecture Invariants").
/// A crate missing here fails the test: a new crate states its place in the layers.
const ALLOWED: &[(&str, &[&str])] = &[
    ("units-and-materials", &[]),
    ("numerics", &[]),
    ("gradation", &["units-and-materials"]),
    ("mixdesign", &["units-and-materials"]),
    ("packing-analytic", &["numerics"]),
    ("structure-zones", &["units-and-materials", "numerics"]),
    ("voronoi-cvt", &["numerics"]),
    ("shape-gen", &["numerics"]),
    ("dem-core", &["numerics"]),
    ("sgc-sim", &["units-and-materials", "dem-core", "gradation", "mixdesign", "voronoi-cvt", "numerics"]),
    ("shape-study", &["shape-gen", "sgc-sim", "mixdesign", "gradation"]),
    ("vtk-xml", &[]),
    ("peer-io", &["dem-core", "sgc-sim"]),
];

/// The top: they may use any library crate, and no crate may use them (the CLI, the Python package, xtask, these
/// tests).
const TOP: &[&str] = &["aggpack", "aggpack-py", "xtask", "aggpack-integration-tests"];

/// The package that only unifies dependency features (`workspace-hack/`): the CLI and the Python package use it,
/// no library crate does, and it uses no workspace crate.
const HACK: &str = "aggpack-workspace-hack";

fn graph() -> (BTreeMap<String, BTreeSet<String>>, BTreeSet<String>) {
    let manifests: Vec<Manifest> = workspace_manifests().unwrap_or_else(|e| panic!("reading the manifests: {e}"));
    let names: BTreeSet<String> = manifests.iter().map(|m| m.name.clone()).collect();
    let edges = manifests
        .into_iter()
        .map(|m| {
            let local = m.dependencies.intersection(&names).cloned().collect();
            (m.name, local)
        })
        .collect();
    (edges, names)
}

fn reach(edges: &BTreeMap<String, BTreeSet<String>>, from: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut todo = vec![from.to_string()];
    while let Some(c) = todo.pop() {
        for d in edges.get(&c).into_iter().flatten() {
            if seen.insert(d.clone()) {
                todo.push(d.clone());
            }
        }
    }
    seen
}

#[test]
fn every_library_crate_uses_only_the_layers_below_it() {
    let (edges, names) = graph();
    let allowed: BTreeMap<&str, BTreeSet<&str>> =
        ALLOWED.iter().map(|(c, a)| (*c, a.iter().copied().collect())).collect();
    // The workspace is what the rules talk about: the library crates and the four at the top.
    assert_eq!(names.len(), ALLOWED.len() + TOP.len() + 1, "crates without a rule here: {names:?}");
    for (name, deps) in &edges {
        if TOP.contains(&name.as_str()) {
            continue;
        }
        if name == HACK {
            assert!(deps.is_empty(), "{HACK} depends on {deps:?}");
            continue;
        }
        let ok =
            allowed.get(name.as_str()).unwrap_or_else(|| panic!("{name}: no rule in ALLOWED (tests/architecture.rs)"));
        let extra: Vec<&String> = deps.iter().filter(|d| !ok.contains(d.as_str())).collect();
        assert!(extra.is_empty(), "{name} depends on {extra:?}; ARCHITECTURE.md allows only {ok:?}");
    }
}

#[test]
fn nothing_depends_on_the_cli_xtask_or_the_tests() {
    let (edges, _) = graph();
    for (name, deps) in &edges {
        for top in TOP {
            assert!(!deps.contains(*top), "{name} depends on {top}");
        }
    }
}

#[test]
fn the_rules_hold_through_every_path() {
    let (edges, _) = graph();
    // A gradation analysis, a packing model, a zone or a volumetric check links no simulation code.
    for c in ["gradation", "packing-analytic", "structure-zones", "mixdesign", "units-and-materials"] {
        let r = reach(&edges, c);
        for sim in ["dem-core", "sgc-sim", "voronoi-cvt", "shape-gen"] {
            assert!(!r.contains(sim), "{c} reaches {sim} through {r:?}");
        }
    }
    // dem-core stands on numerics alone (SI numbers only), and the compactor never reaches the zone model.
    let dem = reach(&edges, "dem-core");
    assert!(dem.iter().all(|c| c == "numerics"), "dem-core reaches {dem:?}");
    assert!(!reach(&edges, "sgc-sim").contains("structure-zones"));
    // The shape study joins shapes and the compactor; neither of them knows of it.
    for c in ["shape-gen", "sgc-sim"] {
        assert!(!reach(&edges, c).contains("shape-study"), "{c} reaches shape-study");
    }
    // No cycles: no crate reaches itself.
    for c in edges.keys() {
        assert!(!reach(&edges, c).contains(c), "{c} is on a dependency cycle");
    }
}

#[test]
fn the_python_package_is_a_thin_layer() {
    // Its dependencies are the binding tools and the library crates: no numerical crate of its own.
    let path = aggpack_integration_tests::workspace_root().join("crates").join("aggpack-py").join("Cargo.toml");
    let m = aggpack_integration_tests::read_manifest(&path).unwrap_or_else(|e| panic!("{e}"));
    let (_, names) = graph();
    let tools = ["pyo3", "numpy", "pythonize", "serde", "serde_json", "toml"];
    for d in &m.dependencies {
        assert!(tools.contains(&d.as_str()) || names.contains(d), "aggpack-py depends on {d}, not a binding tool");
    }
}

/// Each package `cargo tree` lists for the selection `args`, with the features it is built with (a package built
/// twice, for the host and the target, has both sets).
fn feature_sets(args: &[&str]) -> BTreeMap<String, BTreeSet<String>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let out = std::process::Command::new(cargo)
        .current_dir(aggpack_integration_tests::workspace_root())
        .args(["tree", "--locked", "--prefix", "none", "--format", "{p}|{f}"])
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("running cargo tree: {e}"));
    assert!(out.status.success(), "cargo tree {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    let mut sets: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let line = line.trim_end_matches(" (*)");
        if let Some((package, features)) = line.split_once('|') {
            sets.entry(package.to_string()).or_default().insert(features.to_string());
        }
    }
    sets
}

#[test]
fn the_cli_and_the_tests_build_each_dependency_once() {
    // The README's two commands, `cargo run -p aggpack` and `cargo test --workspace`, share every dependency's
    // build only if each gets the same features in both; so does maturin's build of the Python package.
    let workspace = feature_sets(&["--workspace", "--edges", "normal,build,dev"]);
    for top in ["aggpack", "aggpack-py"] {
        let own = feature_sets(&["--package", top, "--edges", "normal,build"]);
        assert!(own.len() > 50, "cargo tree listed {} packages for {top}", own.len());
        let drift: Vec<String> = own
            .iter()
            .filter_map(|(p, f)| {
                let w = workspace.get(p)?;
                (w != f).then(|| format!("{p}: {f:?} for {top}, {w:?} for the workspace"))
            })
            .collect();
        assert!(drift.is_empty(), "features differ (ask for them in workspace-hack/Cargo.toml): {drift:#?}");
    }
}

/// The `.rs` files under `dir`, recursively (`target` and hidden folders skipped).
fn rust_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for p in entries.filter_map(|e| e.ok().map(|e| e.path())) {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name.starts_with('.') || name == "target" {
            continue;
        }
        if p.is_dir() {
            rust_files(&p, out);
        } else if name.ends_with(".rs") {
            out.push(p);
        }
    }
}

#[test]
fn small_numerical_methods_have_one_home() {
    // ARCHITECTURE.md: Nelder-Mead, the simplex LP, golden-section search and the 3-vector and quaternion helpers
    // live in `numerics`, small dense solves in nalgebra's LU. The marks of a copy: the definition's name, the
    // tableau's pivot row, an elimination's row swap, the golden ratio of a section search.
    let marks = [
        ("fn nelder_mead", "a Nelder-Mead minimiser"),
        ("pivot_row", "a simplex tableau"),
        ("Gaussian elimination", "a hand-written Gaussian elimination"),
        ("swap(col, piv)", "a hand-written Gaussian elimination"),
        ("fn cross(", "a 3-vector helper (numerics::vec3)"),
        ("fn dot(", "a 3-vector helper (numerics::vec3)"),
        ("fn norm(", "a 3-vector helper (numerics::vec3)"),
        ("fn quat_rotate(", "a quaternion helper (numerics::quat)"),
        ("(5f64.sqrt() - 1.0)", "a golden-section search (numerics::golden_section)"),
    ];
    let root = aggpack_integration_tests::workspace_root();
    let mut files = Vec::new();
    for dir in ["crates", "xtask", "tests"] {
        rust_files(&root.join(dir), &mut files);
    }
    let home = root.join("crates").join("numerics");
    let this = root.join("tests").join("architecture.rs");
    let mut copies = Vec::new();
    for f in files.iter().filter(|f| !f.starts_with(&home) && **f != this) {
        let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        for (k, line) in text.lines().enumerate() {
            for (mark, what) in marks {
                if line.contains(mark) {
                    copies.push(format!(
                        "{}:{}: {what} (`{mark}`)",
                        f.strip_prefix(&root).unwrap_or(f).display(),
                        k + 1
                    ));
                }
            }
        }
    }
    assert!(copies.is_empty(), "use numerics or nalgebra (ARCHITECTURE.md) instead of:\n{}", copies.join("\n"));
    assert!(files.iter().any(|f| f.starts_with(&home)), "the scan found no file of crates/numerics");
}
