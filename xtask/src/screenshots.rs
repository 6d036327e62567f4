//! `cargo xtask screenshots`: regenerates `docs/screenshots/*.png`, the views of the mix-design page
//! (`aggpack serve`), by running the browser tests (`browser-tests/`, headless Chromium through
//! playwright-core) with their screenshot folder set to `docs/screenshots`, and writes
//! `docs/screenshots/README.md` with the command, the commit and the CPU that made them.
//!
//! Needs Node.js with npm and Chromium (`apt-get install chromium`; `--chromium` names another binary).

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Options of `cargo xtask screenshots`.
#[derive(clap::Args, Debug)]
pub struct ScreenshotArgs {
    /// Where the PNG files go (relative to the workspace root).
    #[arg(long, default_value = "docs/screenshots")]
    pub out: PathBuf,
    /// The Chromium binary.
    #[arg(long, default_value = "/usr/bin/chromium")]
    pub chromium: PathBuf,
}

/// The views the browser tests photograph, in the order of the page's tabs, with a caption each.
const VIEWS: &[(&str, &str)] = &[
    ("blend", "Stockpiles and blend: the Block 1 stockpiles designed by the Bailey method (100 % LUW, 5 % filler)"),
    ("bad-gradation", "A pasted gradation the library refuses, its message beside the field"),
    ("zones", "Structure zone of the blend and its predicted compactability"),
    ("volumetrics", "Volumetrics of the example specimen with the M 323 checks"),
    ("compaction", "The example gyratory log: compaction curve, slope, locking points, CEI and TDI"),
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn status(cmd: &mut Command, what: &str) -> Result<()> {
    let s = cmd.status().with_context(|| format!("starting {what}"))?;
    if !s.success() {
        bail!("{what} failed ({s})");
    }
    Ok(())
}

/// The commit of the work tree (`git rev-parse --short HEAD`, `+dirty` when it has changes).
fn commit(root: &Path) -> String {
    let run = |args: &[&str]| {
        Command::new("git")
            .current_dir(root)
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let head = run(&["rev-parse", "--short", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let dirty = run(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    if dirty {
        format!("{head}+dirty")
    } else {
        head
    }
}

/// The CPU model (`model name` of `/proc/cpuinfo`, as `lscpu | grep 'Model name'` prints it).
fn cpu() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().into())
        })
        .unwrap_or_else(|| "unknown".into())
}

/// The README of the screenshot folder.
fn readme(commit: &str, cpu: &str) -> String {
    let mut s = String::from(
        "# Screenshots of the mix-design page\n\n\
         The views of the page that `aggpack serve` opens, taken in headless Chromium (1400 x 1000 viewport,\n\
         full page) by the browser tests in `browser-tests/`, which drive the page through the same steps\n\
         they check against the CLI. Regenerate them with\n\n\
         ```sh\ncargo xtask screenshots\n```\n\n\
         (needs Node.js with npm and Chromium: `apt-get install chromium`). This file is written by that\n\
         command.\n\n",
    );
    for (name, caption) in VIEWS {
        s.push_str(&format!("## {caption}\n\n![{name}]({name}.png)\n\n"));
    }
    s.push_str(&format!("Made at commit `{commit}`; CPU: {cpu}.\n"));
    s
}

/// Runs `cargo xtask screenshots`.
pub fn run(a: ScreenshotArgs) -> Result<()> {
    let root = root();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    status(Command::new(&cargo).current_dir(&root).args(["build", "-p", "aggpack"]), "cargo build -p aggpack")?;
    let tests = root.join("browser-tests");
    if !tests.join("node_modules").is_dir() {
        status(Command::new("npm").current_dir(&tests).args(["ci", "--no-audit", "--no-fund"]), "npm ci")?;
    }
    let out = root.join(&a.out);
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    status(
        Command::new("node")
            .current_dir(&tests)
            .args(["--test", "page.test.mjs"])
            .env("AGGPACK_BIN", root.join("target/debug/aggpack"))
            .env("CHROMIUM", &a.chromium)
            .env("SCREENSHOT_DIR", &out),
        "the browser tests",
    )?;
    for (name, _) in VIEWS {
        let p = out.join(format!("{name}.png"));
        if !p.is_file() {
            bail!("the browser tests wrote no {}", p.display());
        }
    }
    let md = out.join("README.md");
    std::fs::write(&md, readme(&commit(&root), &cpu())).with_context(|| format!("writing {}", md.display()))?;
    eprintln!("screenshots and {} written", md.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_readme_names_every_view_the_command_and_the_provenance() {
        let s = readme("abc1234", "Example CPU");
        for (name, _) in VIEWS {
            assert!(s.contains(&format!("({name}.png)")), "{name}");
        }
        assert!(s.contains("cargo xtask screenshots"));
        assert!(s.contains("commit `abc1234`; CPU: Example CPU."));
        assert!(s.lines().all(|l| l.chars().count() <= 120), "{s}");
    }
}
