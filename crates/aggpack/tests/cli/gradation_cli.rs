//! CLI tests of `aggpack` (no args / demo), `gradation`, `blend`, `plot gradation`, and the
//! bad-input table `fixtures/examples/bad/cases.csv` through the binary: exit code 1 with the
//! message on stderr, 2 for usage errors, never a panic.

use crate::common;
use crate::common::{output, text};

#[test]
fn no_arguments_runs_the_demo() {
    let o = output(&[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let s = text(&o.stdout);
    assert!(s.contains("Vavrik Block 1"), "{s}");
    assert!(s.contains("RRSB fit: d_r = 4.4710 mm, n = 1.0007"), "{s}");
    assert!(s.contains("65.91 %"), "{s}");
}

#[test]
fn gradation_json_has_the_documented_keys() {
    let o = output(&["gradation", "fixtures/examples/gradation_block1_luw.csv", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in ["nmas_mm", "max_size_mm", "rdpi", "sieves"] {
        assert!(!v[k].is_null(), "{k} missing in {v}");
    }
    for k in ["hcs_mm", "pcs_mm", "scs_mm", "tcs_mm", "ca_ratio", "fac_ratio", "faf_ratio"] {
        assert!(v["bailey"][k].is_number(), "bailey.{k} missing");
    }
    assert!((v["rrsb"]["dr_mm"].as_f64().unwrap() - 4.471).abs() < 0.001);
    assert!(v["rrsb"]["n"].is_number());
    assert_eq!(v["nmas_mm"].as_f64(), Some(9.5));
    assert_eq!(v["bailey"]["pcs_mm"].as_f64(), Some(2.36));
    assert_eq!(v["restricted_zone_inside_mm"].as_array().map(|a| a.len()), Some(0), "clear of the zone");
}

#[test]
fn blend_by_mass_and_by_bailey_agree() {
    let m = output(&["blend", "fixtures/examples/blend_block1_luw.toml", "--json"]);
    assert_eq!(m.status.code(), Some(0), "{}", text(&m.stderr));
    let b = output(&["blend", "--bailey", "fixtures/examples/bailey_block1_luw.toml", "--json"]);
    assert_eq!(b.status.code(), Some(0), "{}", text(&b.stderr));
    let (m, b): (serde_json::Value, serde_json::Value) =
        (serde_json::from_slice(&m.stdout).unwrap(), serde_json::from_slice(&b.stdout).unwrap());
    // the mass file rounds the Bailey proportions to 0.1 %
    let d = (m["report"]["rrsb"]["dr_mm"].as_f64().unwrap() - b["report"]["rrsb"]["dr_mm"].as_f64().unwrap()).abs();
    assert!(d < 0.01, "{d}");
    assert_eq!(b["method"], "bailey");
    let s = output(&[
        "blend",
        "--stockpile",
        "fixtures/examples/vavrik_ca_medium.toml=60",
        "--stockpile",
        "fixtures/examples/vavrik_fa_medium.toml=40",
        "--csv",
    ]);
    assert_eq!(s.status.code(), Some(0), "{}", text(&s.stderr));
    assert!(text(&s.stdout).starts_with("sieve_mm,percent_passing"));
}

#[test]
fn plot_writes_svg_and_png() {
    let dir = common::temp_dir("plot");
    for ext in ["svg", "png"] {
        let out = dir.join(format!("chart.{ext}"));
        let o = output(&["plot", "gradation", "fixtures/examples/vavrik_ca_medium.toml", "-o", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
        assert!(std::fs::metadata(&out).unwrap().len() > 1000);
    }
    let svg = std::fs::read_to_string(dir.join("chart.svg")).unwrap();
    assert!(svg.contains("#8") && svg.contains("maximum density line"));
    let o = output(&["plot", "gradation", "fixtures/examples/vavrik_ca_medium.toml", "-o", "chart.gif"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("use a .svg or .png"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_table_through_the_cli() {
    let bad = common::fixture("fixtures/examples/bad");
    let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).from_path(bad.join("cases.csv")).unwrap();
    let mut n = 0;
    for rec in rdr.records() {
        let rec = rec.unwrap();
        let path = format!("fixtures/examples/bad/{}", &rec[0]);
        let o = match &rec[1] {
            "gradation" => output(&["gradation", &path]),
            "blend" => output(&["blend", &path]),
            other => panic!("unknown command {other}"),
        };
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{path}: {err}");
        assert!(err.contains(&rec[2]), "{path}: stderr {err:?} lacks {:?}", &rec[2]);
        assert!(err.contains(&rec[0]) || rec[1] == *"blend", "{path}: stderr {err:?} does not name the file");
        assert!(!err.contains("panicked"), "{path}: {err}");
        n += 1;
    }
    assert!(n >= 10);
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        &["gradation"][..],
        &["gradation", "x.toml", "--nmas-threshold", "ten"],
        &["plot", "gradation", "x.toml"],
        &["blend", "--cuw-pct", "100"],
    ] {
        let o = output(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o.stderr));
    }
    let o = output(&["gradation", "does-not-exist.toml"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("does-not-exist.toml"));
}

#[test]
fn extreme_cases_are_refused_or_reported() {
    // a one-size (step) gradation: the RRSB fit is refused with a note, the rest is reported
    let dir = common::temp_dir("step");
    let f = dir.join("step.toml");
    std::fs::write(&f, "sieves = [12.5, 9.5, 4.75]\npercent_passing = [100, 100, 0]\n").unwrap();
    let o = output(&["gradation", f.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["rrsb"].is_null());
    assert!(v["notes"].to_string().contains("RRSB fit"));
    // all 100 % (filler-like): NMAS undefined, reported as null with the reason
    std::fs::write(&f, "sieves = [0.6, 0.3]\npercent_passing = [100, 100]\n").unwrap();
    let o = output(&["gradation", f.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["nmas_mm"].is_null());
    assert!(!text(&o.stdout).contains("NaN"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn gradation_from_a_workbook_matches_the_csv() {
    let csv = output(&["gradation", "fixtures/examples/gradation_block1_luw.csv", "--json"]);
    let xlsx = output(&["gradation", "fixtures/examples/gradation_block1_luw.xlsx", "--json"]);
    assert_eq!(xlsx.status.code(), Some(0), "{}", text(&xlsx.stderr));
    assert_eq!(text(&xlsx.stdout), text(&csv.stdout));
    let bad = [
        (vec!["--sheet", "Bad cell"], "Bad cell!C6"),
        (vec!["--sheet", "Nope"], "\"Gradation\", \"Bad cell\", \"No header\""),
        (vec!["--sheet", "No header"], "no header row"),
    ];
    for (extra, want) in bad {
        let args = [&["gradation", "fixtures/examples/gradation_block1_luw.xlsx"][..], &extra].concat();
        let o = output(&args);
        assert_eq!(o.status.code(), Some(1), "{extra:?}");
        assert!(text(&o.stderr).contains(want), "{extra:?}: {}", text(&o.stderr));
    }
    let dir = common::temp_dir("plot-xlsx");
    let svg = dir.join("x.svg");
    let plot = ["plot", "gradation", "fixtures/examples/gradation_block1_luw.xlsx", "--sheet", "Gradation", "-o"];
    let o = output(&[&plot[..], &[svg.to_str().unwrap()]].concat());
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    std::fs::remove_dir_all(&dir).ok();
    let o = output(&["gradation", "fixtures/examples/gradation_block1_luw.csv", "--sheet", "Gradation"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("not a workbook"), "{}", text(&o.stderr));
}

/// `--restricted-zone` shades the Superpave zone of the gradation's NMAS (9.5 mm here): the SVG
/// polygon's corners sit on the sieve grid lines at the MDL (to the 12.5 mm maximum size, rounded
/// to 0.1) plus or minus 0, 3, 2, 0 points at 2.36, 1.18, 0.6, 0.3 mm.
#[test]
fn plot_gradation_restricted_zone_polygon() {
    let dir = common::temp_dir("plot-rz");
    let svg_path = dir.join("rz.svg");
    let f = "fixtures/examples/gradation_block1_luw.csv";
    let o = output(&["plot", "gradation", f, "--restricted-zone", "-o", svg_path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    // The `points="x,y x,y"` of every SVG element accepted by `keep`.
    let points = |keep: &dyn Fn(&str) -> bool| -> Vec<Vec<(f64, f64)>> {
        svg.split('<')
            .filter(|e| keep(e))
            .filter_map(|e| e.split("points=\"").nth(1).and_then(|r| r.split('"').next()))
            .map(|p| {
                p.split_whitespace()
                    .map(|xy| {
                        let (x, y) = xy.split_once(',').unwrap();
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect()
            })
            .collect()
    };
    // The sieve grid lines (light grey), coarse to fine: the gradation's own sieves.
    let grid = points(&|e| e.starts_with("polyline") && e.contains("#DCDCDC"));
    let sieves = [12.5, 9.5, 4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075];
    assert_eq!(grid.len(), sieves.len());
    let x_of = |d: f64| grid[sieves.iter().position(|&s| s == d).unwrap()][0].0;
    let (y0, y100) = (grid[0][0].1, grid[0][1].1);
    let zone = [(2.36, 0.0), (1.18, 3.0), (0.6, 2.0), (0.3, 0.0)];
    let mdl = |d: f64| (1000.0 * (d / 12.5f64).powf(0.45)).round() / 10.0;
    let expected: Vec<(f64, f64)> = zone
        .iter()
        .map(|&(d, w)| (d, mdl(d) - w))
        .chain(zone.iter().rev().map(|&(d, w)| (d, mdl(d) + w)))
        .map(|(d, p)| (x_of(d), y0 + (y100 - y0) * p / 100.0))
        .collect();
    let polys = points(&|e| e.starts_with("polygon"));
    assert_eq!(polys.len(), 1, "one restricted-zone polygon");
    assert_eq!(polys[0].len(), expected.len());
    for (got, want) in polys[0].iter().zip(&expected) {
        assert!((got.0 - want.0).abs() <= 1.0 && (got.1 - want.1).abs() <= 1.0, "{got:?} vs {want:?}");
    }
    assert!(svg.contains("Superpave restricted zone (NMAS 9.5 mm"));
    // Without the flag there is no zone.
    let o = output(&["plot", "gradation", f, "-o", svg_path.to_str().unwrap(), "--force"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(!std::fs::read_to_string(&svg_path).unwrap().contains("<polygon"));
    std::fs::remove_dir_all(&dir).ok();
}
