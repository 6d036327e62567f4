//! The CLI as a Unix tool, through the binary: a stdout that cannot be written is an error (exit 1,
//! no panic), sizes beyond a stated limit and inputs that make a result non-finite are refused naming
//! the flag or field, `-` reads stdin and writes stdout, output files are not replaced without
//! `--force` and are announced, errors name the flag typed, and long runs report progress on stderr
//! when it is not a terminal.

use crate::common;
use crate::common::{aggpack, run, text};
use std::io::Write as _;
use std::process::{Output, Stdio};

const GRADATION: &str = "fixtures/examples/gradation_block1_luw.csv";
const TINY_SGC: &str = "fixtures/examples/sgc/tiny.toml";
const DEM_SCENE: &str = "fixtures/examples/dem/small_generated_cylinder.toml";

/// Runs `aggpack ARGS` with `input` on stdin. A command that refuses its arguments before reading stdin may
/// exit before the input is written: the broken pipe is then not an error of the test.
fn with_stdin(args: &[&str], input: &[u8]) -> Output {
    let mut child = aggpack()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run aggpack");
    if let Err(e) = child.stdin.take().expect("stdin").write_all(input) {
        assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "write stdin: {e}");
    }
    child.wait_with_output().expect("aggpack ends")
}

/// Asserts exit status 1, no panic, and a message holding every one of `needles`.
fn refused(o: &Output, needles: &[&str]) {
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}\nstdout: {}", text(&o.stdout));
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "no {n:?} in: {err}");
    }
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_stdout_is_an_error_not_a_panic() {
    let dir = common::temp_dir("unix-full");
    let dem_out = dir.display().to_string();
    let pack_out = dir.join("p.vtp").display().to_string();
    let cases: Vec<Vec<&str>> = vec![
        vec!["gradation", GRADATION],
        vec!["gradation", GRADATION, "--json"],
        vec!["blend", "--bailey", "fixtures/examples/bailey_block1_luw.toml"],
        vec!["blend", "--bailey", "fixtures/examples/bailey_block1_luw.toml", "--csv"],
        vec!["volumetrics", "fixtures/examples/specimen_example.toml"],
        vec![
            "compaction",
            "fixtures/examples/sgc_log_example.csv",
            "--gmm",
            "2.5",
            "--final-gmb",
            "2.428",
            "--mass",
            "4700",
        ],
        vec!["packing", "fixtures/examples/packing_block1_luw.toml"],
        vec!["zones", "--coarse-void-ratio", "0.69", "--fine-void-ratio", "0.42", "--size-ratio", "0.1435"],
        vec!["voronoi", "fixtures/voronoi/random_50_cube.seeds.csv", "--box", "0,0,0,1,1,1"],
        vec!["shapes", "generate", "-n", "2"],
        vec!["dem", "run", DEM_SCENE, "--steps", "10", "--force", "--out", &dem_out],
        vec!["sgc", "run", TINY_SGC, "--json", "--quiet"],
        vec!["demo"],
        vec![
            "pack",
            "--box",
            "0,0,0,1,1,1",
            "-n",
            "4",
            "--optimise",
            "0",
            "--mesh-level",
            "1",
            "--force",
            "-o",
            &pack_out,
        ],
        vec![
            "shapes",
            "fit",
            "--flatness",
            "0.7",
            "--particles",
            "2",
            "--validation",
            "2",
            "--mesh-level",
            "1",
            "--quiet",
        ],
        vec!["plot", "gradation", GRADATION, "-o", "-"],
    ];
    for args in cases {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").expect("/dev/full");
        let o = aggpack().args(&args).stdout(full).output().expect("run aggpack");
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("stdout"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sizes_beyond_the_limits_are_refused_before_allocating() {
    let dir = common::temp_dir("unix-sizes");
    let scene =
        std::fs::read_to_string(common::fixture(DEM_SCENE)).unwrap().replace("count = 200", "count = 1000000000");
    let p = dir.join("huge.toml");
    std::fs::write(&p, scene).unwrap();
    let o = aggpack().args(["dem", "run"]).arg(&p).arg("--quiet").output().unwrap();
    refused(&o, &["count = 1000000000", "--max-spheres"]);
    // Under the limit but more than random sequential addition can place in the box.
    let o = aggpack().args(["dem", "run"]).arg(&p).args(["--max-spheres", "2000000000"]).output().unwrap();
    refused(&o, &["random sequential addition"]);

    let spec = std::fs::read_to_string(common::fixture(TINY_SGC))
        .unwrap()
        .replace("particles = 120", "particles = 10000000000000");
    let p = dir.join("huge-sgc.toml");
    std::fs::write(&p, spec).unwrap();
    let o = aggpack().args(["sgc", "run"]).arg(&p).output().unwrap();
    // Beyond what the specimen generator takes at all: the spec itself is refused, with the range.
    refused(&o, &["specimen.particles = 10000000000000", "2 ..= 10000000"]);
    // Within the generator's range but above the CLI's default limit, which the flag raises.
    let spec =
        std::fs::read_to_string(common::fixture(TINY_SGC)).unwrap().replace("particles = 120", "particles = 5000000");
    std::fs::write(&p, spec).unwrap();
    let o = aggpack().args(["sgc", "run"]).arg(&p).output().unwrap();
    refused(&o, &["specimen.particles = 5000000", "--max-particles"]);

    let o = aggpack()
        .args(["pack", "--box", "0,0,0,1,1,1", "-n", "1000000000000", "-o"])
        .arg(dir.join("p.vtp"))
        .output()
        .unwrap();
    refused(&o, &["-n 1000000000000", "--max-cells"]);
    assert!(!dir.join("p.vtp").exists());
    let o = aggpack()
        .args([
            "voronoi",
            "fixtures/voronoi/random_50_cube.seeds.csv",
            "--cylinder",
            "0.5,0.5,0.5,0,1",
            "--sides",
            "100000000000",
        ])
        .output()
        .unwrap();
    refused(&o, &["--sides 100000000000"]);
    let o = aggpack().args(["shapes", "generate", "-n", "1000000000000"]).output().unwrap();
    refused(&o, &["--max-particles"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn inputs_that_make_a_result_non_finite_are_refused() {
    let o = aggpack()
        .args(["voronoi", "fixtures/voronoi/random_50_cube.seeds.csv", "--box", "0,0,0,1e308,1e308,1e308"])
        .output()
        .unwrap();
    refused(&o, &["--box"]);
    let o = aggpack().args(["gradation", GRADATION, "--rdpi-mdl-nmas", "1e308"]).output().unwrap();
    refused(&o, &["--rdpi-mdl-nmas"]);
    let o = aggpack()
        .args([
            "zones",
            "--coarse-void-ratio",
            "0.69",
            "--fine-void-ratio",
            "0.42",
            "--size-ratio",
            "0.1435",
            "--k",
            "1e308",
        ])
        .output()
        .unwrap();
    refused(&o, &["--k"]);
    let dir = common::temp_dir("unix-nonfinite");
    let v = dir.join("volumes.csv");
    std::fs::write(&v, "volume\n1e308\n1e308\n1\n").unwrap();
    let o = aggpack()
        .args(["pack", "--box", "0,0,0,1,1,1", "--volumes"])
        .arg(&v)
        .arg("-o")
        .arg(dir.join("p.vtp"))
        .output()
        .unwrap();
    refused(&o, &["volume"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_dash_reads_stdin_and_the_format_comes_from_the_content() {
    let blend =
        aggpack().args(["blend", "--bailey", "fixtures/examples/bailey_block1_luw.toml", "--csv"]).output().unwrap();
    assert!(blend.status.success(), "{}", text(&blend.stderr));
    let from_file = run(&["gradation", GRADATION, "--json"]);
    assert_eq!(from_file.0, 0, "{}", from_file.2);
    for name in ["-", "/dev/stdin"] {
        let o = with_stdin(&["gradation", name, "--json"], &blend.stdout);
        assert!(o.status.success(), "{name}: {}", text(&o.stderr));
        let a: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let b: serde_json::Value = serde_json::from_str(&from_file.1).unwrap();
        assert_eq!(a["nmas_mm"], b["nmas_mm"], "{name}");
        assert_eq!(a["sieves"].as_array().map(Vec::len), b["sieves"].as_array().map(Vec::len), "{name}");
    }
    // A TOML gradation on stdin, and --format overriding the detection.
    let toml = std::fs::read(common::fixture("fixtures/examples/vavrik_ca_medium.toml")).unwrap();
    let o = with_stdin(&["gradation", "-", "--json"], &toml);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = with_stdin(&["gradation", "-", "--format", "csv"], &toml);
    refused(&o, &["stdin"]);
    // A workbook on stdin is known by its bytes.
    let xlsx = std::fs::read(common::fixture("fixtures/examples/gradation_block1_luw.xlsx")).unwrap();
    let o = with_stdin(&["gradation", "-", "--json"], &xlsx);
    assert!(o.status.success(), "{}", text(&o.stderr));
    // Seeds and a compaction log from stdin.
    let seeds = std::fs::read(common::fixture("fixtures/voronoi/random_50_cube.seeds.csv")).unwrap();
    let o = with_stdin(&["voronoi", "-", "--box", "0,0,0,1,1,1", "--json"], &seeds);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let log = std::fs::read(common::fixture("fixtures/examples/sgc_log_example.csv")).unwrap();
    let o = with_stdin(&["compaction", "-", "--gmm", "2.5", "--final-gmb", "2.428", "--mass", "4700", "--json"], &log);
    assert!(o.status.success(), "{}", text(&o.stderr));
    // An SGC spec and a DEM scene from stdin run as from their files.
    let spec = std::fs::read(common::fixture(TINY_SGC)).unwrap();
    let o = with_stdin(&["sgc", "run", "-", "--json", "--quiet"], &spec);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let (_, from_file, _) = run(&["sgc", "run", TINY_SGC, "--json", "--quiet"]);
    let (a, b): (serde_json::Value, serde_json::Value) =
        (serde_json::from_slice(&o.stdout).unwrap(), serde_json::from_str(&from_file).unwrap());
    assert_eq!(a["height_mm"], b["height_mm"]);
    let dir = common::temp_dir("unix-stdin-dem");
    let scene = std::fs::read(common::fixture(DEM_SCENE)).unwrap();
    let out = dir.display().to_string();
    let o = with_stdin(&["dem", "run", "-", "--steps", "10", "--quiet", "--json", "--out", &out], &scene);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["scene"], "stdin");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn output_files_are_kept_without_force_and_announced() {
    let dir = common::temp_dir("unix-outputs");
    let chart = dir.join("chart.svg");
    let plot = |extra: &[&str]| {
        aggpack().args(["plot", "gradation", GRADATION, "-o"]).arg(&chart).args(extra).output().unwrap()
    };
    let first = plot(&[]);
    assert!(first.status.success(), "{}", text(&first.stderr));
    assert!(text(&first.stderr).contains(&format!("wrote {}", chart.display())), "{}", text(&first.stderr));
    let before = std::fs::read(&chart).unwrap();
    std::fs::write(&chart, "mine").unwrap();
    refused(&plot(&[]), &["exists", "--force"]);
    assert_eq!(std::fs::read_to_string(&chart).unwrap(), "mine", "the existing file is left as it was");
    let forced = plot(&["--force"]);
    assert!(forced.status.success(), "{}", text(&forced.stderr));
    assert_eq!(std::fs::read(&chart).unwrap(), before);
    // `-o -` writes the chart to stdout and creates no file named `-`.
    let o = aggpack()
        .args(["plot", "gradation"])
        .arg(common::fixture(GRADATION))
        .args(["-o", "-"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).starts_with("<svg"), "{}", &text(&o.stdout)[..60.min(o.stdout.len())]);
    assert!(!dir.join("-").exists());
    // A missing output directory is named.
    let missing = dir.join("no-such-dir").join("chart.png");
    let o = aggpack().args(["plot", "gradation", GRADATION, "-o"]).arg(&missing).output().unwrap();
    refused(&o, &[&format!("the directory {} does not exist", dir.join("no-such-dir").display())]);
    // dem run says where its output goes, and does not mix its files with an earlier run's.
    let out = dir.join("dem-out");
    let dem = |extra: &[&str]| {
        aggpack()
            .args(["dem", "run", DEM_SCENE, "--steps", "20", "--quiet", "--out"])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap()
    };
    let o = dem(&[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(err.contains(&format!("output files go to {}", out.display())), "{err}");
    assert!(err.contains(&format!("wrote {}", out.join("final.txt").display())), "{err}");
    refused(&dem(&[]), &["earlier run", "--force"]);
    assert!(dem(&["--force"]).status.success());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn flags_that_did_nothing_are_gone() {
    let log = ["fixtures/examples/sgc_log_example.csv", "--gmm", "2.5", "-o", "x.svg"];
    for extra in [&["--plot", "y.svg"][..], &["--json"]] {
        let (rc, _, err) = run(&[&["plot", "compaction"][..], &log, extra].concat());
        assert_eq!(rc, 2, "plot compaction {extra:?}: {err}");
    }
    let pair = ["--coarse-void-ratio", "0.69", "--fine-void-ratio", "0.42", "--size-ratio", "0.1435", "-o", "x.svg"];
    for extra in [&["--plot", "y.svg"][..], &["--json"]] {
        let (rc, _, err) = run(&[&["plot", "zones"][..], &pair, extra].concat());
        assert_eq!(rc, 2, "plot zones {extra:?}: {err}");
    }
}

#[test]
fn errors_name_the_flag_and_count_rows_from_one() {
    let (rc, _, err) = run(&["gradation", GRADATION, "--nmas-threshold", "200"]);
    assert_eq!(rc, 1);
    assert!(err.contains("--nmas-threshold 200"), "{err}");
    assert!(!err.contains("nmas_threshold_pct"), "{err}");
    let (rc, _, err) = run(&["gradation", GRADATION, "--quarter-inch-mm", "9"]);
    assert_eq!(rc, 1);
    assert!(err.contains("--quarter-inch-mm 9"), "{err}");
    // A swapped coarse/fine pair gets a hint.
    let (rc, _, err) = run(&[
        "zones",
        "--coarse-void-ratio",
        "0.69",
        "--fine-void-ratio",
        "0.42",
        "--coarse-stockpile",
        "fixtures/examples/vavrik_fa_medium.toml",
        "--fine-stockpile",
        "fixtures/examples/vavrik_ca_medium.toml",
    ]);
    assert_eq!(rc, 1);
    assert!(err.contains("swapped"), "{err}");
    let (rc, _, err) =
        run(&["zones", "--coarse-void-ratio", "0.69", "--fine-void-ratio", "0.42", "--size-ratio", "6.97"]);
    assert_eq!(rc, 1);
    assert!(err.contains("the other way round"), "{err}");
    // Rows count from 1 at the first data row, and the message says so.
    let o = with_stdin(&["voronoi", "-", "--box", "0,0,0,1,1,1"], b"x,y,z\n0.1,0.1,0.1\n0.2,abc,0.2\n");
    refused(&o, &["stdin: data row 2 (1-based), column y"]);
}

#[test]
fn a_compaction_log_in_inches_is_read_in_inches() {
    let dir = common::temp_dir("unix-inches");
    let mm = std::fs::read_to_string(common::fixture("fixtures/examples/sgc_log_example.csv")).unwrap();
    let mut inches = String::from("gyration,height_in\n");
    for line in mm.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let mut c = line.split(',');
        let (g, h) = (c.next().unwrap(), c.next().unwrap().parse::<f64>().unwrap());
        inches.push_str(&format!("{g},{}\n", h / 25.4));
    }
    let p = dir.join("log_in.csv");
    std::fs::write(&p, inches).unwrap();
    let args = ["--gmm", "2.5", "--final-gmb", "2.428", "--mass", "4700", "--json"];
    let a = aggpack().arg("compaction").arg(&p).args(args).output().unwrap();
    assert!(a.status.success(), "{}", text(&a.stderr));
    let b = aggpack().args(["compaction", "fixtures/examples/sgc_log_example.csv"]).args(args).output().unwrap();
    let (a, b): (serde_json::Value, serde_json::Value) =
        (serde_json::from_slice(&a.stdout).unwrap(), serde_json::from_slice(&b.stdout).unwrap());
    let (sa, sb) = (a["compaction_slope"].as_f64().unwrap(), b["compaction_slope"].as_f64().unwrap());
    assert!((sa - sb).abs() < 1e-9 * sb.abs(), "{sa} vs {sb}");
    std::fs::write(&p, "gyration,height_ft\n1,0.4\n2,0.39\n").unwrap();
    let o = aggpack().arg("compaction").arg(&p).args(args).output().unwrap();
    refused(&o, &["height_ft", "unknown"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn progress_lines_go_to_stderr_when_it_is_not_a_terminal() {
    let dir = common::temp_dir("unix-progress");
    let o = aggpack()
        .args(["dem", "run", DEM_SCENE, "--steps", "300", "--out"])
        .arg(&dir)
        .env("AGGPACK_PROGRESS_S", "0")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(err.contains("dem run: step 100/300 steps (33.3 %)"), "{err}");
    assert!(err.contains("steps/s"), "{err}");
    assert!(err.contains("left in the run"), "a run of one phase estimates the run: {err}");
    let o = aggpack()
        .args(["dem", "run", DEM_SCENE, "--steps", "300", "--quiet", "--force", "--out"])
        .arg(&dir)
        .env("AGGPACK_PROGRESS_S", "0")
        .output()
        .unwrap();
    assert!(!text(&o.stderr).contains("steps/s"), "--quiet: {}", text(&o.stderr));
    let o = aggpack().args(["sgc", "run", TINY_SGC]).env("AGGPACK_PROGRESS_S", "0").output().unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(err.contains("sgc run: phase gyrate"), "{err}");
    assert!(err.contains("for the rest of the run at the"), "the gyrations' estimate: {err}");
    assert!(err.contains("settle, load, then"), "{err}");
    assert!(err.contains("sgc run: settle"), "{err}");
    // The estimate of the run from its plan and the rate of its first steps, before the gyrations start.
    let plan = err.find("sgc run: dt = ").unwrap_or_else(|| panic!("no estimate of the run: {err}"));
    assert!(plan < err.find("sgc run: phase gyrate").unwrap(), "{err}");
    assert!(err[plan..].contains("steps: settle ") && err[plan..].contains("gyrate "), "{err}");
    assert!(err[plan..].contains("the settle and the gyrations take about"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_sweep_manifest_from_stdin_runs_as_from_its_file() {
    let dir = common::temp_dir("unix-stdin-sweep");
    let spec = common::fixture(TINY_SGC);
    let manifest = format!(
        "name = \"one\"\nbase_seed = 7\nspec = {:?}\n\n[grid]\n\"specimen.size_ratio\" = [0.5]\n",
        spec.display().to_string()
    );
    // Without --out a manifest from stdin has no folder for its results.
    let o = with_stdin(&["sweep", "run", "-"], manifest.as_bytes());
    refused(&o, &["stdin", "--out"]);
    let from_stdin = dir.join("stdin.out").display().to_string();
    let o = with_stdin(&["sweep", "run", "-", "--out", &from_stdin], manifest.as_bytes());
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = with_stdin(&["sweep", "merge", "-", "--out", &from_stdin], manifest.as_bytes());
    assert!(o.status.success(), "{}", text(&o.stderr));
    let a: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // The same manifest as a file.
    let file = dir.join("one.toml");
    std::fs::write(&file, &manifest).unwrap();
    let f = file.display().to_string();
    assert!(aggpack().args(["sweep", "run", &f]).output().unwrap().status.success());
    let o = aggpack().args(["sweep", "merge", &f]).output().unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    let b: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(a.as_array().map(Vec::len), Some(1));
    assert_eq!(a[0]["seed"], b[0]["seed"]);
    assert_eq!(a[0]["result"]["height_mm"], b[0]["result"]["height_mm"]);
    std::fs::remove_dir_all(&dir).ok();
}
