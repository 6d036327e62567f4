//! Fuzz targets: one function per input format the commands read, taking arbitrary bytes and running them
//! through the same parsers, checks and analyses as the command does (without printing). Each returns, on any
//! input, an [`Outcome`]: how far the input got, whether the parser accepted it or refused it with an error; a
//! panic, an abort, a hang or a huge allocation is a defect.
//!
//! The fuzzer of `crates/aggpack/tests/fuzz_targets.rs` drives them: a bounded, seeded run in `cargo test`,
//! and a run of a given time per target in `cargo xtask fuzz` (docs/fuzzing.md).

use std::fmt::Display;
use std::path::Path;

use dem_core::SceneFile;
use gradation::io::{self, GradationFile};
use gradation::report::{GradationReport, ReportOptions};
use gradation::GradationError;
use mixdesign::compaction::{CompactionCurve, CompactionParams, SpecimenProperties};
use sgc_sim::compactor::Gyrator;
use sgc_sim::SgcSpec;

/// How far an input got through a target: the stage it reached, or the stage that refused it and the error's
/// first line with its numbers and quoted values masked. The fuzzer keeps an input whose outcome no earlier
/// input had, so that it explores the paths of refusal and acceptance without coverage instrumentation.
pub type Outcome = String;

/// A fuzz target: bytes in, how far they got out.
pub type Target = fn(&[u8]) -> Outcome;

/// Every target by name (the names of the corpus folders `fixtures/fuzz/corpus/<target>/`).
pub const TARGETS: &[(&str, Target)] = &[
    ("gradation_csv", gradation_csv),
    ("gradation_toml", gradation_toml),
    ("gradation_xlsx", gradation_xlsx),
    ("blend_toml", blend_toml),
    ("bailey_toml", bailey_toml),
    ("packing_input", packing_input),
    ("zones_input", zones_input),
    ("dem_scene", dem_scene),
    ("dem_cloud", dem_cloud),
    ("sgc_spec", sgc_spec),
    ("sweep_manifest", sweep_manifest),
    ("dem_checkpoint", dem_checkpoint),
    ("sgc_checkpoint", sgc_checkpoint),
    ("compaction_csv", compaction_csv),
    ("compaction_xlsx", compaction_xlsx),
];

/// The target called `name`.
pub fn target(name: &str) -> Option<Target> {
    TARGETS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The first line of `message` with the values it quotes masked: a value in double quotes (Rust's `{:?}`,
/// escapes included) or in backticks becomes `".."`, and a word that is not a plain word of letters (a number,
/// a value echoed from the input) becomes `~`; at most 120 characters. Errors that differ only in the values
/// they quote are then one outcome.
pub fn mask(message: &str) -> String {
    let line = message.lines().next().unwrap_or("");
    let mut unquoted = String::new();
    // The quote open (`"` or a backtick) and whether the last character was a backslash inside it.
    let (mut open, mut escaped): (Option<char>, bool) = (None, false);
    for c in line.chars() {
        match open {
            Some(q) => {
                if escaped {
                    escaped = false;
                } else if c == '\\' && q == '"' {
                    escaped = true;
                } else if c == q {
                    open = None;
                    unquoted.push_str("\"..\"");
                }
            }
            None if c == '"' || c == '`' => open = Some(c),
            None => unquoted.push(c),
        }
    }
    if open.is_some() {
        unquoted.push_str("\"..\"");
    }
    let plain = |w: &str| w.len() <= 24 && w.chars().all(|c| c.is_ascii_alphabetic() || "_-%/".contains(c));
    let mut out = String::new();
    for word in unquoted.split_whitespace() {
        let core = word.trim_matches(|c: char| ",.:;()[]'\"".contains(c));
        if !out.is_empty() {
            out.push(' ');
        }
        if core.is_empty() || plain(core) {
            out.push_str(word);
        } else {
            out.push_str(&word.replacen(core, "~", 1));
        }
        if out.len() >= 120 {
            break;
        }
    }
    out
}

/// The outcome of a stage that refused the input.
fn refused(stage: &str, e: impl Display) -> Outcome {
    format!("{stage}: {}", mask(&e.to_string()))
}

/// The value of a stage's `Result`, or, from the enclosing target, the outcome of its refusal.
macro_rules! pass {
    ($stage:literal, $e:expr) => {
        match $e {
            Ok(v) => v,
            Err(e) => return refused($stage, e),
        }
    };
}

/// A file reference (`file = "..."`) is refused: a fuzz input reads nothing from disk.
fn no_files(f: &str) -> Result<GradationFile, GradationError> {
    Err(GradationError::Parse { context: f.to_string(), message: "file references are not followed here".into() })
}

/// The report `aggpack gradation` prints, with the default options.
fn report(f: &GradationFile) -> Outcome {
    pass!("report", GradationReport::build(&f.gradation, f.name.clone(), &ReportOptions::default()));
    "report".into()
}

/// A gradation CSV, then its report.
pub fn gradation_csv(data: &[u8]) -> Outcome {
    report(&pass!("parse", io::from_csv_str(&String::from_utf8_lossy(data), "fuzz.csv")))
}

/// A gradation TOML, then its report.
pub fn gradation_toml(data: &[u8]) -> Outcome {
    report(&pass!("parse", io::from_toml_str(&String::from_utf8_lossy(data), "fuzz.toml")))
}

/// A gradation workbook (`.xlsx`, `.xls`, `.ods`), then its report.
pub fn gradation_xlsx(data: &[u8]) -> Outcome {
    report(&pass!("parse", gradation::xlsx::from_xlsx_bytes(data, "fuzz.xlsx", None)))
}

/// A mass-blend file, then the blend and its report (what `aggpack blend FILE` does).
pub fn blend_toml(data: &[u8]) -> Outcome {
    let comps = pass!("parse", io::blend_from_toml_str(&String::from_utf8_lossy(data), "fuzz.toml", &mut no_files));
    let names: Vec<String> = (0..comps.len()).map(|k| format!("stockpile {}", k + 1)).collect();
    let parts: Vec<(&str, &gradation::Gradation, f64)> =
        comps.iter().zip(&names).map(|(c, n)| (n.as_str(), &c.stockpile.gradation, c.mass_pct)).collect();
    report(&GradationFile::bare(pass!("blend", gradation::blend_named(&parts))))
}

/// A Bailey design file, then the design and the blend's report (what `aggpack blend --bailey FILE` does).
pub fn bailey_toml(data: &[u8]) -> Outcome {
    let d = pass!("parse", io::bailey_from_toml_str(&String::from_utf8_lossy(data), "fuzz.toml", &mut no_files));
    let b = pass!("design", d.design());
    report(&GradationFile::bare(b.gradation.clone()))
}

/// A packing input file, then the packing analysis (what `aggpack packing FILE` does).
pub fn packing_input(data: &[u8]) -> Outcome {
    let input = pass!("parse", crate::cmd::packing::parse(&String::from_utf8_lossy(data), "fuzz.toml"));
    pass!("analyse", crate::cmd::packing::analyse(&input));
    "analyse".into()
}

/// The inputs of `aggpack zones`: four numbers (e_c, e_f, k, mff: the first 32 bytes as little-endian `f64`),
/// then a coarse and a fine stockpile gradation (TOML) separated by a line `---`; the representative sizes,
/// thresholds, DFT(k) and zone follow.
pub fn zones_input(data: &[u8]) -> Outcome {
    let num = |k: usize| {
        let mut w = [0u8; 8];
        for (i, b) in w.iter_mut().enumerate() {
            *b = data.get(8 * k + i).copied().unwrap_or(0);
        }
        f64::from_le_bytes(w)
    };
    let (e_c, e_f, k, mff) = (num(0), num(1), num(2), num(3));
    let text = String::from_utf8_lossy(data.get(32..).unwrap_or_default());
    let (coarse, fine) = text.split_once("\n---\n").unwrap_or((&text, ""));
    let rep = |t: &str| -> Result<(f64, Option<f64>), GradationError> {
        let f = io::from_toml_str(t, "fuzz.toml")?;
        let d = gradation::representative_size_mm(&f.gradation, &Default::default())?;
        Ok((d, f.bulk_specific_gravity))
    };
    let (dc, gc) = pass!("coarse", rep(coarse));
    let (df, gf) = pass!("fine", rep(fine));
    let pair = structure_zones::StockpilePair { coarse_representative_mm: dc, fine_representative_mm: df };
    let sr = pass!("size ratio", pair.size_ratio());
    let b = pass!("blend", structure_zones::BinaryBlend::new(e_c, e_f, sr));
    let b = pass!("gravities", b.with_specific_gravities(gc.unwrap_or(1.0), gf.unwrap_or(1.0)));
    pass!("thresholds", b.thresholds());
    pass!("dft", b.mff_dft_pct(k));
    pass!("zone", b.zone(mff));
    pass!("k", b.k_at(mff));
    "k".into()
}

/// Spheres a generated scene may have for [`dem_scene`] to build it: a larger valid scene is the DEM's
/// work, not the parser's, and would only slow the fuzzer (the refusal of a count too large to allocate is
/// checked by dem-core before anything is generated, whatever the count).
pub const SCENE_SPHERES_BUILT: usize = 2000;

/// A DEM scene file, then the scene it describes (particles generated; a cloud file named in it is not found,
/// since nothing is read from disk here).
pub fn dem_scene(data: &[u8]) -> Outcome {
    let f = pass!("parse", SceneFile::parse(&String::from_utf8_lossy(data), Path::new("fuzz-nothing-here/scene.toml")));
    if f.particles.generate.as_ref().is_some_and(|g| g.count > SCENE_SPHERES_BUILT) {
        pass!("size", f.particles.generate.as_ref().map_or(Ok(()), |g| g.check()));
        return "size".into();
    }
    pass!("build", f.build());
    "build".into()
}

/// An `x y z r` cloud file.
pub fn dem_cloud(data: &[u8]) -> Outcome {
    pass!("parse", dem_core::io::parse_cloud(&String::from_utf8_lossy(data), Path::new("fuzz.txt")));
    "parse".into()
}

/// An SGC SPEC.toml (parsed and validated as `aggpack sgc run` does before the run starts).
pub fn sgc_spec(data: &[u8]) -> Outcome {
    pass!("parse", SgcSpec::parse(&String::from_utf8_lossy(data), "fuzz.toml"));
    "parse".into()
}

/// A sweep manifest, expanded into its cases, each case's SPEC validated (what `aggpack sweep run` does before
/// the first case runs); a `spec = "..."` reference is not found.
pub fn sweep_manifest(data: &[u8]) -> Outcome {
    let text = String::from_utf8_lossy(data);
    let m = pass!("parse", sgc_sim::sweep::Manifest::parse(&text, Path::new("fuzz-nothing-here"), "fuzz.toml"));
    for c in m.cases.iter().take(64) {
        pass!("case", SgcSpec::from_value(c.spec.clone(), &c.id));
    }
    "cases".into()
}

/// The scene the checkpoint target restores into: `fixtures/fuzz/checkpoint-scene.toml`, 24 spheres settling in
/// a cylinder on a floor.
pub const CHECKPOINT_SCENE: &str = include_str!("../../../fixtures/fuzz/checkpoint-scene.toml");

/// The scene of [`CHECKPOINT_SCENE`], built.
pub fn checkpoint_scene() -> dem_core::AnyScene {
    SceneFile::parse(CHECKPOINT_SCENE, Path::new("checkpoint-scene.toml"))
        .and_then(|f| f.build())
        .expect("the checkpoint scene builds")
}

/// A dem-core checkpoint restored into [`CHECKPOINT_SCENE`], as given and with a valid trailer appended (so
/// that the fuzzer reaches the fields behind the checksum); a restored scene then takes a few steps.
pub fn dem_checkpoint(data: &[u8]) -> Outcome {
    let sealed = dem_core::checkpoint::seal(data.to_vec());
    let mut outcome = Vec::new();
    for bytes in [data, &sealed[..]] {
        let mut scene = checkpoint_scene();
        match scene.restore_checkpoint_bytes(bytes, Path::new("fuzz.checkpoint")) {
            Ok(()) => {
                scene.run(3);
                outcome.push("restored".to_string());
            }
            Err(e) => outcome.push(refused("restore", e)),
        }
    }
    outcome.join("; ")
}

/// The SPEC the SGC checkpoint target restores with: `fixtures/examples/sgc/tiny.toml`.
pub const CHECKPOINT_SPEC: &str = include_str!("../../../fixtures/examples/sgc/tiny.toml");

/// An sgc-sim checkpoint restored with [`CHECKPOINT_SPEC`], as given and with a valid outer trailer appended;
/// a restored run then takes a few steps.
pub fn sgc_checkpoint(data: &[u8]) -> Outcome {
    let spec = pass!("spec", SgcSpec::parse(CHECKPOINT_SPEC, "tiny.toml"));
    let sealed = dem_core::checkpoint::seal(data.to_vec());
    let mut outcome = Vec::new();
    for bytes in [data, &sealed[..]] {
        let r = Gyrator::<dem_core::law::LinearCoulomb>::from_checkpoint_bytes(
            &spec,
            bytes,
            Path::new("fuzz.sgc-checkpoint"),
        );
        match r {
            Ok(mut g) => {
                let steps = (0..3).map(|_| g.step()).find_map(Result::err);
                outcome.push(steps.map_or("restored".to_string(), |e| refused("step", e)));
            }
            Err(e) => outcome.push(refused("restore", e)),
        }
    }
    outcome.join("; ")
}

/// A gyratory compactor log (`name` tells a workbook from a CSV), then the curve and its analysis with
/// default parameters (150 mm mould, G_mm 2.5, specimen mass 4700 g: the fixture's specimen).
fn compaction(data: &[u8], name: &str) -> Outcome {
    let (g, h) = pass!("log", crate::cmd::compaction::log_from_bytes(name, data.to_vec(), None));
    let spec =
        SpecimenProperties { specimen_mass_g: Some(4700.0), mould_diameter_mm: 150.0, gmm: 2.5, final_gmb: None };
    let c = pass!("curve", CompactionCurve::from_heights(g, h, &spec));
    pass!("analyse", c.analyse(&CompactionParams::default()));
    "analyse".into()
}

/// A gyratory compactor log as CSV, then its analysis.
pub fn compaction_csv(data: &[u8]) -> Outcome {
    compaction(data, "fuzz.csv")
}

/// A gyratory compactor log as a workbook, then its analysis.
pub fn compaction_xlsx(data: &[u8]) -> Outcome {
    compaction(data, "fuzz.xlsx")
}
