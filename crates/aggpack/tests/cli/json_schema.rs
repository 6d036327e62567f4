//! Each command's `--json` against its page under `docs/json/` (docs/json.md): every key printed is
//! in the page's tables, every key of the page is printed unless a parent is `null` or an empty array
//! for that input, and the naming rules hold (snake_case, `_pct` not `percent`, British spelling,
//! seeds as strings).
//!
//! A page lists keys in the first column of its tables, in backticks, several to a cell allowed
//! (`bailey.hcs_mm`, `bailey.pcs_mm`); a key of an array's objects is written `cells[].volume`, a key of
//! a top-level array `[].seed`; `KEY.*` stands for an object described on another page. A page with
//! several documents has a `## ` heading per document, which the runs below name.

use crate::common;
use crate::common::aggpack;
use serde_json::Value;
use std::collections::BTreeSet;

/// The keys of one page (or of one `## ` section of it).
fn documented(page: &str, section: Option<&str>) -> BTreeSet<String> {
    let path = common::fixture(&format!("docs/json/{page}"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut keys = BTreeSet::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        if let Some(h) = line.strip_prefix("## ") {
            current = Some(h.trim().to_string());
            continue;
        }
        if section.is_some() && current.as_deref() != section {
            continue;
        }
        let Some(rest) = line.strip_prefix("| `") else { continue };
        let first = rest.split(" |").next().unwrap_or("");
        for k in format!("`{first}").split(", ") {
            let k = k.trim().trim_matches('`');
            if !k.is_empty() {
                keys.insert(k.to_string());
            }
        }
    }
    assert!(!keys.is_empty(), "{page} {section:?}: no keys found");
    keys
}

/// The key paths of a document, and the paths whose value is null or an empty array (their children
/// need not be printed).
fn printed(v: &Value) -> (BTreeSet<String>, BTreeSet<String>) {
    fn walk(v: &Value, path: &str, keys: &mut BTreeSet<String>, empty: &mut BTreeSet<String>) {
        let join = |k: &str| if path.is_empty() { k.to_string() } else { format!("{path}.{k}") };
        match v {
            Value::Object(m) => {
                for (k, x) in m {
                    let p = join(k);
                    keys.insert(p.clone());
                    walk(x, &p, keys, empty);
                }
            }
            Value::Array(a) if a.is_empty() => {
                empty.insert(path.to_string());
            }
            Value::Array(a) => {
                let p = format!("{path}[]");
                for x in a.iter().filter(|x| x.is_object()) {
                    walk(x, &p, keys, empty);
                }
            }
            Value::Null => {
                empty.insert(path.to_string());
            }
            _ => {}
        }
    }
    let (mut keys, mut empty) = (BTreeSet::new(), BTreeSet::new());
    walk(v, "", &mut keys, &mut empty);
    (keys, empty)
}

/// The last key of a path (`cells[].volume` -> `volume`).
fn leaf(path: &str) -> &str {
    path.rsplit(['.', ']']).next().unwrap_or(path)
}

/// Checks one document against the page's keys.
fn check(what: &str, v: &Value, doc: &BTreeSet<String>) {
    let (keys, empty) = printed(v);
    let wild: Vec<&str> = doc.iter().filter_map(|k| k.strip_suffix(".*")).collect();
    let under_wild = |k: &str| wild.iter().any(|w| k.starts_with(&format!("{w}.")) || k.starts_with(&format!("{w}[]")));
    let undocumented: Vec<&String> =
        keys.iter().filter(|k| !doc.contains(*k) && !under_wild(k) && !wild.contains(&k.as_str())).collect();
    assert!(undocumented.is_empty(), "{what}: printed but not in the page: {undocumented:?}");
    let parent_empty =
        |k: &str| empty.iter().any(|e| k.starts_with(&format!("{e}.")) || k.starts_with(&format!("{e}[]")));
    let missing: Vec<&String> =
        doc.iter().filter(|k| !k.ends_with(".*") && !keys.contains(*k) && !parent_empty(k)).collect();
    assert!(missing.is_empty(), "{what}: in the page but not printed: {missing:?}");
    for k in &keys {
        let l = leaf(k);
        assert!(l.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_'), "{what}: key {k}");
        assert!(!l.contains("percent"), "{what}: {k}: percentages are _pct");
        for us in ["neighbor", "normaliz", "optimiz", "color"] {
            assert!(!l.contains(us), "{what}: {k}: British spelling");
        }
    }
    seeds_are_strings(what, v);
}

fn seeds_are_strings(what: &str, v: &Value) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                if k == "seed" || k.ends_with("_seed") {
                    assert!(x.is_string() || x.is_null(), "{what}: {k} = {x} is not a string");
                }
                seeds_are_strings(what, x);
            }
        }
        Value::Array(a) => a.iter().for_each(|x| seeds_are_strings(what, x)),
        _ => {}
    }
}

/// Runs `aggpack ARGS` and parses its stdout as one JSON document.
fn json_of(args: &[&str]) -> Value {
    let o = aggpack().args(args).output().expect("run aggpack");
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{args:?}: {e}"))
}

fn page(page: &str, runs: &[&[&str]]) {
    let doc = documented(page, None);
    for args in runs {
        check(&format!("{page} {args:?}"), &json_of(args), &doc);
    }
}

const GRADATION: &str = "fixtures/examples/gradation_block1_luw.csv";
const BAILEY: &str = "fixtures/examples/bailey_block1_luw.toml";

#[test]
fn gradation_blend_and_demo() {
    page(
        "gradation.md",
        &[&["gradation", GRADATION, "--json"], &["gradation", "fixtures/examples/vavrik_filler.toml", "--json"]],
    );
    page(
        "blend.md",
        &[&["blend", "--bailey", BAILEY, "--json"], &["blend", "fixtures/examples/blend_block1_luw.toml", "--json"]],
    );
    page("demo.md", &[&["demo", "--json"]]);
    // The sections of the demo and the report of a blend against the pages their `.*` keys name.
    let demo = json_of(&["demo", "--json"]);
    check("demo gradation", &demo["gradation"], &documented("gradation.md", None));
    check("demo packing", &demo["packing"], &documented("packing.md", None));
    check("demo zone", &demo["zone"], &documented("zones.md", None));
    check("demo shapes", &demo["shapes"], &documented("shapes-generate.md", None));
    check("demo compaction_simulation", &demo["compaction_simulation"], &documented("sgc-run.md", None));
    let bailey: BTreeSet<String> =
        documented("blend.md", None).iter().filter_map(|k| k.strip_prefix("bailey.")).map(String::from).collect();
    check("demo blend.bailey", &demo["blend"]["bailey"], &bailey);
    let blend = json_of(&["blend", "--bailey", BAILEY, "--json"]);
    check("blend report", &blend["report"], &documented("gradation.md", None));
    check("blend zone", &blend["zone"], &documented("zones.md", None));
    let compactability: BTreeSet<String> = documented("demo.md", None)
        .iter()
        .filter_map(|k| k.strip_prefix("compactability."))
        .map(String::from)
        .collect();
    check("blend compactability", &blend["compactability"], &compactability);
}

#[test]
fn volumetrics_compaction_packing_zones() {
    page(
        "volumetrics.md",
        &[
            &["volumetrics", "fixtures/examples/specimen_example.toml", "--json"],
            &[
                "volumetrics",
                "--gmb",
                "2.442",
                "--gmm",
                "2.535",
                "--pb",
                "5.3",
                "--gsb",
                "2.703",
                "--gb",
                "1.030",
                "--json",
            ],
        ],
    );
    page(
        "compaction.md",
        &[&[
            "compaction",
            "fixtures/examples/sgc_log_example.csv",
            "--gmm",
            "2.5",
            "--final-gmb",
            "2.428",
            "--mass",
            "4700",
            "--json",
        ]],
    );
    page(
        "packing.md",
        &[
            &["packing", "fixtures/examples/packing_block1_luw.toml", "--json"],
            &["packing", "fixtures/examples/packing_sieves_example.toml", "--json"],
        ],
    );
    let pair = ["zones", "--coarse-void-ratio", "0.69", "--fine-void-ratio", "0.42"];
    page(
        "zones.md",
        &[
            &[&pair[..], &["--size-ratio", "0.1435", "--json"]].concat(),
            &[
                &pair[..],
                &[
                    "--coarse-stockpile",
                    "fixtures/examples/vavrik_ca_medium.toml",
                    "--fine-stockpile",
                    "fixtures/examples/vavrik_fa_medium.toml",
                ],
                &["--k", "0.3", "--mff", "40", "--json"],
            ]
            .concat(),
        ],
    );
}

#[test]
fn voronoi_pack_shapes() {
    page("voronoi.md", &[&["voronoi", "fixtures/voronoi/random_50_cube.seeds.csv", "--box", "0,0,0,1,1,1", "--json"]]);
    let dir = common::temp_dir("json-schema-pack");
    let out = dir.join("p.vtp").display().to_string();
    page(
        "pack.md",
        &[&[
            "pack",
            "--box",
            "0,0,0,1,1,1",
            "-n",
            "8",
            "--optimise",
            "0",
            "--mesh-level",
            "2",
            "--force",
            "-o",
            &out,
            "--json",
        ]],
    );
    page("shapes-generate.md", &[&["shapes", "generate", "-n", "3", "--d2", "0.1", "--json"]]);
    page(
        "shapes-fit.md",
        &[&[
            "shapes",
            "fit",
            "--flatness",
            "0.7",
            "--particles",
            "4",
            "--validation",
            "6",
            "--mesh-level",
            "2",
            "--json",
            "--quiet",
        ]],
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn dem_sgc_sweep() {
    let dir = common::temp_dir("json-schema-runs");
    let out = dir.join("dem").display().to_string();
    page(
        "dem-run.md",
        &[&[
            "dem",
            "run",
            "fixtures/examples/dem/small_generated_cylinder.toml",
            "--steps",
            "50",
            "--quiet",
            "--out",
            &out,
            "--json",
        ]],
    );
    page("sgc-run.md", &[&["sgc", "run", "fixtures/examples/sgc/tiny.toml", "--quiet", "--json"]]);
    // A one-case sweep of the tiny spec.
    let spec = std::fs::read_to_string(common::fixture("fixtures/examples/sgc/tiny.toml")).unwrap();
    std::fs::write(dir.join("tiny.toml"), spec).unwrap();
    let manifest = dir.join("one.toml");
    let text = "name = \"one\"\nbase_seed = 9007199254740993\nspec = \"tiny.toml\"\n\n[grid]\n\
                \"specimen.size_ratio\" = [0.5]\n";
    std::fs::write(&manifest, text).unwrap();
    let m = manifest.display().to_string();
    let o = aggpack().args(["sweep", "run", &m]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run: Value = serde_json::from_slice(&o.stdout).unwrap();
    check("sweep run", &run, &documented("sweep.md", Some("sweep run")));
    let merged = json_of(&["sweep", "merge", &m]);
    check("sweep merge", &merged, &documented("sweep.md", Some("sweep merge")));
    check("sweep merge result", &merged[0]["result"], &documented("sgc-run.md", None));
    // The seed keeps its 64 bits: a string of the case's seed.
    let seed = merged[0]["seed"].as_str().expect("seed as a string");
    assert_eq!(seed, sgc_sim::sweep::case_seed(9007199254740993, merged[0]["id"].as_str().unwrap()).to_string());
    std::fs::remove_dir_all(&dir).ok();
}
