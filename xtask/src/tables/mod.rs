//! `cargo xtask reproduce-tables`: regenerates every computable table of the dissertation.
//!
//! Each table is a [`TableSpec`] in [`registry`]: an id ("2.3"), a title, and a function that
//! computes our values and pairs them with the published ones read from `fixtures/published/`.
//! Published values are never inputs of the computation. A cell is PASS when
//! `|ours - published| <= tol`, FAIL otherwise, or GAP when the published value is known not
//! to follow from the text (the reason is printed and explained in `docs/REPRODUCTION.md`).
//! Tables that need a crate not yet written are listed as PENDING, never omitted.
//!
//! `--check` compares the freshly computed cells (not the run times) with the committed
//! `docs/tables/<id>.csv`; it runs inside `cargo test -p xtask`, so the committed
//! results cannot drift from the code. `--write` refreshes those files.

use crate::fixtures::workspace_root;
use anyhow::{bail, Result};
use serde::Serialize;
use std::time::Instant;

// Table modules, one per chapter group: each exposes `specs() -> Vec<TableSpec>`.
// -- table modules: one line per module --
pub mod gradation;
pub mod mixdesign;
pub mod packing;
pub mod sgc;
pub mod shape_study;

/// Outcome of one cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "UPPERCASE")]
pub enum Status {
    /// Within tolerance.
    Pass,
    /// Outside tolerance although the value should follow from the text.
    Fail,
    /// The published value does not follow from the text; the reason is given.
    Gap,
}

/// One compared value.
#[derive(Debug, Clone, Serialize)]
pub struct Cell {
    /// Row and column, e.g. `"Block1-100 / D_m (mm)"`.
    pub label: String,
    /// The published value (from `fixtures/published/`).
    pub published: f64,
    /// Our computed value.
    pub ours: f64,
    /// Absolute tolerance.
    pub tol: f64,
    /// PASS / FAIL / GAP.
    pub status: Status,
    /// Reason of a GAP (or a remark).
    pub note: String,
}

impl Cell {
    /// A cell that should reproduce: PASS within `tol`, else FAIL.
    pub fn compare(label: impl Into<String>, published: f64, ours: f64, tol: f64) -> Self {
        let ok = ours.is_finite() && (ours - published).abs() <= tol;
        Cell {
            label: label.into(),
            published,
            ours,
            tol,
            status: if ok { Status::Pass } else { Status::Fail },
            note: String::new(),
        }
    }
    /// A cell known not to reproduce from the text: PASS if it happens to be within `tol`,
    /// otherwise GAP with `reason`.
    pub fn gap(label: impl Into<String>, published: f64, ours: f64, tol: f64, reason: impl Into<String>) -> Self {
        let mut c = Cell::compare(label, published, ours, tol);
        if c.status == Status::Fail {
            c.status = Status::Gap;
        }
        c.note = reason.into();
        c
    }
    /// Absolute error.
    pub fn abs_err(&self) -> f64 {
        (self.ours - self.published).abs()
    }
    /// Relative error (absolute error over |published|; infinite when published is 0 and ours is not).
    pub fn rel_err(&self) -> f64 {
        if self.published == 0.0 {
            if self.ours == 0.0 {
                0.0
            } else {
                f64::INFINITY
            }
        } else {
            self.abs_err() / self.published.abs()
        }
    }
}

/// A table that can be reproduced (or is pending on a crate).
pub struct TableSpec {
    /// Dissertation id, e.g. `"2.3"` or `"3.5-repr"`.
    pub id: &'static str,
    /// Short title.
    pub title: &'static str,
    /// Computes the cells; `None` while the table is pending.
    pub run: Option<fn() -> Result<Vec<Cell>>>,
    /// Why it is pending (which crate or issue), when `run` is `None`.
    pub pending: &'static str,
}

/// Every table, in dissertation order. Tables computed by a module come from its `specs()`;
/// those not yet implemented are listed as pending.
pub fn registry() -> Vec<TableSpec> {
    #[allow(unused_mut)]
    let mut v: Vec<TableSpec> = Vec::new();
    // -- registered modules: one line per module, e.g. v.extend(ch2::specs()); --
    v.extend(gradation::specs());
    v.extend(mixdesign::specs());
    v.extend(packing::specs());
    v.extend(sgc::specs());
    v.extend(shape_study::specs());
    let pending: &[(&str, &str, &str)] = &[
        ("2.3", "Bailey blends: packing densities, D_m and n", "gradation"),
        ("2.4", "Estimated VMA (linear-mixture model)", "packing-analytic"),
        ("2.5-refit", "VMA regression refit", "mixdesign"),
        ("2.6", "Controlling particle size and size-range limits", "packing-analytic"),
        ("2.7-refit", "CPS regression refit", "packing-analytic / mixdesign"),
        ("2.8", "Disruption factor and coordination number", "packing-analytic"),
        ("2.9-refit", "ANOVA refit", "mixdesign"),
        ("2.10-refit", "ANOVA refit", "mixdesign"),
        ("3.2", "MFF at CDT and DFT", "structure-zones"),
        ("3.3", "Contact probability (DEM)", "sgc-sim"),
        ("3.5-repr", "Section 3.5 representative sizes", "gradation"),
        ("4.1", "Representative sizes of stockpiles", "gradation"),
        ("4.2", "Gradation info: % fine at zone thresholds", "structure-zones"),
        ("4.4", "Filler and binder design loop", "mixdesign"),
        ("4.7", "Bailey control sieves per NMAS", "gradation"),
        ("4.8", "Gradation parameters d_r, n, RDPI", "gradation"),
        ("4.10", "Compaction models without filler (refit)", "mixdesign"),
        ("4.13", "Compaction models with filler (refit)", "mixdesign"),
        ("4.14-root", "Eq 4.14 root between CDP k", "mixdesign"),
        ("5.5", "Shape regressions (inverted Box-Cox)", "mixdesign"),
        ("5.7", "Contact-force PDF fits (DEM)", "sgc-sim"),
    ];
    for &(id, title, who) in pending {
        if !v.iter().any(|t| t.id == id) {
            v.push(TableSpec { id, title, run: None, pending: who });
        }
    }
    v.sort_by(|a, b| table_order(a.id).partial_cmp(&table_order(b.id)).unwrap_or(std::cmp::Ordering::Equal));
    v
}

fn table_order(id: &str) -> (u32, u32, String) {
    let mut it = id.split(['.', '-']);
    let a = it.next().and_then(|s| s.parse().ok()).unwrap_or(99);
    let b = it.next().and_then(|s| s.parse().ok()).unwrap_or(99);
    (a, b, id.to_string())
}

/// Arguments of `reproduce-tables`.
#[derive(clap::Args, Default)]
pub struct ReproduceArgs {
    /// Only the table with this id (e.g. `2.3`).
    #[arg(long)]
    pub only: Option<String>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Compare with the committed `docs/tables/` and fail on any difference.
    #[arg(long)]
    pub check: bool,
    /// Rewrite the committed `docs/tables/` from this run.
    #[arg(long)]
    pub write: bool,
}

/// Summary of one table, as printed by `--json`.
#[derive(Debug, Serialize)]
pub struct TableReport {
    /// Table id.
    pub id: String,
    /// Title.
    pub title: String,
    /// PASS when every cell passes or is an explained GAP, FAIL when a cell fails,
    /// PENDING when not implemented, ERROR when the computation failed.
    pub status: String,
    /// Cells that pass.
    pub n_pass: usize,
    /// Cells that are GAP.
    pub n_gap: usize,
    /// All cells.
    pub n: usize,
    /// Largest absolute error over all cells.
    pub max_abs_err: f64,
    /// Mean absolute error.
    pub mean_abs_err: f64,
    /// Wall time of the computation.
    pub seconds: f64,
    /// Pending reason or error message.
    pub note: String,
    /// The cells.
    pub cells: Vec<Cell>,
}

/// Runs every table (or `--only`), then prints, writes or checks.
pub fn run_tables(only: Option<&str>) -> Result<Vec<TableReport>> {
    let mut out = Vec::new();
    for spec in registry() {
        if let Some(o) = only {
            if spec.id != o {
                continue;
            }
        }
        let Some(f) = spec.run else {
            out.push(TableReport {
                id: spec.id.into(),
                title: spec.title.into(),
                status: "PENDING".into(),
                n_pass: 0,
                n_gap: 0,
                n: 0,
                max_abs_err: 0.0,
                mean_abs_err: 0.0,
                seconds: 0.0,
                note: format!("needs {}", spec.pending),
                cells: vec![],
            });
            continue;
        };
        let t0 = Instant::now();
        let res = f();
        let seconds = t0.elapsed().as_secs_f64();
        match res {
            Ok(cells) => {
                let n = cells.len();
                let n_pass = cells.iter().filter(|c| c.status == Status::Pass).count();
                let n_gap = cells.iter().filter(|c| c.status == Status::Gap).count();
                let errs: Vec<f64> = cells.iter().map(|c| c.abs_err()).collect();
                let max_abs_err = errs.iter().cloned().fold(0.0, f64::max);
                let mean_abs_err = if n > 0 { errs.iter().sum::<f64>() / n as f64 } else { 0.0 };
                let status = if n_pass + n_gap == n { "PASS" } else { "FAIL" };
                out.push(TableReport {
                    id: spec.id.into(),
                    title: spec.title.into(),
                    status: status.into(),
                    n_pass,
                    n_gap,
                    n,
                    max_abs_err,
                    mean_abs_err,
                    seconds,
                    note: String::new(),
                    cells,
                });
            }
            Err(e) => out.push(TableReport {
                id: spec.id.into(),
                title: spec.title.into(),
                status: "ERROR".into(),
                n_pass: 0,
                n_gap: 0,
                n: 0,
                max_abs_err: 0.0,
                mean_abs_err: 0.0,
                seconds,
                note: format!("{e:#}"),
                cells: vec![],
            }),
        }
    }
    if let Some(o) = only {
        if out.is_empty() {
            bail!("no table with id {o}; ids: {}", registry().iter().map(|t| t.id).collect::<Vec<_>>().join(", "));
        }
    }
    Ok(out)
}

fn fmt_num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1e4 || x.abs() < 1e-3 {
        format!("{x:.4e}")
    } else {
        format!("{x:.5}")
    }
}

/// The committed, time-free form of a table's cells (`docs/tables/<id>.csv`).
pub fn cells_csv(t: &TableReport) -> String {
    let mut s = String::from("label,published,ours,abs_err,tol,status,note\n");
    for c in &t.cells {
        let status =
            serde_json::to_value(&c.status).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default();
        s.push_str(&format!(
            "\"{}\",{},{},{},{},{},\"{}\"\n",
            c.label.replace('"', "'"),
            fmt_num(c.published),
            fmt_num(c.ours),
            fmt_num(c.abs_err()),
            fmt_num(c.tol),
            status,
            c.note.replace('"', "'")
        ));
    }
    s
}

fn print_text(reports: &[TableReport]) {
    for t in reports {
        println!(
            "== Table {} - {} : {} ({} / {} pass, {} gap) max |err| {} mean |err| {}  [{:.3} s]",
            t.id,
            t.title,
            t.status,
            t.n_pass,
            t.n,
            t.n_gap,
            fmt_num(t.max_abs_err),
            fmt_num(t.mean_abs_err),
            t.seconds
        );
        if !t.note.is_empty() {
            println!("   {}", t.note);
        }
        if !t.cells.is_empty() {
            println!(
                "   {:<44} {:>12} {:>12} {:>11} {:>9} {:>9}  status",
                "cell", "published", "ours", "abs err", "rel err", "tol"
            );
        }
        for c in &t.cells {
            let st = match c.status {
                Status::Pass => "PASS",
                Status::Fail => "FAIL",
                Status::Gap => "GAP",
            };
            println!(
                "   {:<44} {:>12} {:>12} {:>11} {:>8.2}% {:>9}  {} {}",
                c.label,
                fmt_num(c.published),
                fmt_num(c.ours),
                fmt_num(c.abs_err()),
                100.0 * c.rel_err(),
                fmt_num(c.tol),
                st,
                c.note
            );
        }
    }
    let total: usize = reports.iter().map(|t| t.n).sum();
    let pass: usize = reports.iter().map(|t| t.n_pass).sum();
    let gap: usize = reports.iter().map(|t| t.n_gap).sum();
    let secs: f64 = reports.iter().map(|t| t.seconds).sum();
    let pending = reports.iter().filter(|t| t.status == "PENDING").count();
    println!("\nTOTAL: {pass} / {total} cells pass, {gap} GAP, {pending} tables pending, {secs:.3} s");
}

/// Entry point of `cargo xtask reproduce-tables`.
pub fn reproduce(a: ReproduceArgs) -> Result<()> {
    let reports = run_tables(a.only.as_deref())?;
    let dir = workspace_root().join("docs").join("tables");
    if a.write {
        std::fs::create_dir_all(&dir)?;
        for t in reports.iter().filter(|t| !t.cells.is_empty()) {
            std::fs::write(dir.join(format!("{}.csv", t.id)), cells_csv(t))?;
        }
    }
    if a.check {
        let drift = check_against_committed(&reports)?;
        if !drift.is_empty() {
            bail!(
                "docs/tables drifted from the code (run `cargo xtask reproduce-tables --write`):\n{}",
                drift.join("\n")
            );
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&reports)?);
    } else {
        print_text(&reports);
    }
    if reports.iter().any(|t| t.status == "ERROR") {
        bail!("some tables failed to compute");
    }
    Ok(())
}

/// Lists the tables whose computed cells differ from `docs/tables/<id>.csv`.
pub fn check_against_committed(reports: &[TableReport]) -> Result<Vec<String>> {
    let dir = workspace_root().join("docs").join("tables");
    let mut drift = Vec::new();
    for t in reports.iter().filter(|t| !t.cells.is_empty()) {
        let path = dir.join(format!("{}.csv", t.id));
        match std::fs::read_to_string(&path) {
            Ok(s) if s == cells_csv(t) => {}
            Ok(_) => drift.push(format!("  {} differs", path.display())),
            Err(_) => drift.push(format!("  {} missing", path.display())),
        }
    }
    Ok(drift)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The committed `docs/tables/*.csv` match what the code computes now.
    #[test]
    fn committed_tables_match_code() {
        let reports = run_tables(None).expect("tables compute");
        for t in &reports {
            assert_ne!(t.status, "ERROR", "table {} failed: {}", t.id, t.note);
        }
        let drift = check_against_committed(&reports).unwrap();
        assert!(
            drift.is_empty(),
            "docs/tables drifted; run `cargo xtask reproduce-tables --write`:\n{}",
            drift.join("\n")
        );
    }

    #[test]
    fn cell_status_rules() {
        assert_eq!(Cell::compare("a", 1.0, 1.04, 0.05).status, Status::Pass);
        assert_eq!(Cell::compare("a", 1.0, 1.06, 0.05).status, Status::Fail);
        assert_eq!(Cell::compare("a", 1.0, f64::NAN, 0.05).status, Status::Fail);
        assert_eq!(Cell::gap("a", 1.0, 2.0, 0.05, "typo").status, Status::Gap);
    }
}
