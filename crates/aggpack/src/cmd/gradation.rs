//! `aggpack gradation FILE [--sheet NAME] [--json]`: the gradation report (sieve table with passing, MDL and
//! control points, NMAS, Bailey sieves and ratios, RRSB fit, RDPI). JSON schema:
//! `docs/json/gradation.md`.

use anyhow::{bail, Context, Result};
use gradation::io::{self, GradationFile};
use gradation::report::{GradationReport, ReportOptions};
use gradation::rrsb::{FitBasis, RrsbOptions, SieveSelection};
use gradation::superpave::{ControlPointTable, MdlAnchor};
use std::path::Path;

/// MDL anchor on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum AnchorArg {
    /// Maximum size (Superpave/FHWA; default).
    MaxSize,
    /// NMAS (dissertation Eq 4.13).
    Nmas,
}

/// RRSB basis on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum BasisArg {
    /// Cumulative % passing.
    Passing,
    /// Cumulative % retained.
    Retained,
}

/// Analysis options shared by `gradation`, `blend` and `plot`.
#[derive(clap::Args, Debug, Clone)]
pub struct AnalysisArgs {
    /// NMAS threshold in % retained on one sieve (10 Superpave, 15 Bailey).
    #[arg(long, default_value_t = 10.0)]
    pub nmas_threshold: f64,
    /// NMAS threshold of the Bailey analysis.
    #[arg(long, default_value_t = 15.0)]
    pub bailey_threshold: f64,
    /// Where the 0.45-power maximum density line reaches 100 %.
    #[arg(long, value_enum, default_value_t = AnchorArg::MaxSize)]
    pub mdl_anchor: AnchorArg,
    /// Size D (mm) of the RDPI's maximum density line (default: the Bailey NMAS, Eq 4.13).
    #[arg(long)]
    pub rdpi_mdl_nmas: Option<f64>,
    /// RRSB residual basis.
    #[arg(long, value_enum, default_value_t = BasisArg::Passing)]
    pub rrsb_basis: BasisArg,
    /// Fit the RRSB curve only on sieves no larger than this (mm); default all sieves.
    #[arg(long)]
    pub rrsb_max_sieve: Option<f64>,
    /// Control-point table (TOML, the format of the shipped AASHTO M 323 file).
    #[arg(long)]
    pub control_points: Option<String>,
    /// Size of the quarter-inch sieve in the Bailey half-sieve search (mm).
    #[arg(long, default_value_t = 6.25)]
    pub quarter_inch_mm: f64,
}

impl Default for AnalysisArgs {
    fn default() -> Self {
        Self {
            nmas_threshold: 10.0,
            bailey_threshold: 15.0,
            mdl_anchor: AnchorArg::MaxSize,
            rdpi_mdl_nmas: None,
            rrsb_basis: BasisArg::Passing,
            rrsb_max_sieve: None,
            control_points: None,
            quarter_inch_mm: 6.25,
        }
    }
}

impl AnalysisArgs {
    /// The library options.
    pub fn options(&self) -> Result<ReportOptions> {
        let control_points = match &self.control_points {
            None => ControlPointTable::aashto_m323(),
            Some(p) => {
                let s = crate::files::read_text(std::path::Path::new(p)).context("--control-points")?;
                ControlPointTable::from_toml_str(&s, p)?
            }
        };
        let q = self.quarter_inch_mm;
        if !(q.is_finite() && (6.0..=6.5).contains(&q)) {
            bail!("--quarter-inch-mm {q}: the quarter-inch sieve must be 6.0 to 6.5 mm");
        }
        let opts = ReportOptions {
            nmas_threshold_pct: self.nmas_threshold,
            bailey_nmas_threshold_pct: self.bailey_threshold,
            mdl_anchor: match self.mdl_anchor {
                AnchorArg::MaxSize => MdlAnchor::MaximumSize,
                AnchorArg::Nmas => MdlAnchor::Nmas,
            },
            rdpi_mdl_nmas_mm: self.rdpi_mdl_nmas,
            rrsb: RrsbOptions {
                basis: match self.rrsb_basis {
                    BasisArg::Passing => FitBasis::PercentPassing,
                    BasisArg::Retained => FitBasis::PercentRetained,
                },
                sieves: match self.rrsb_max_sieve {
                    None => SieveSelection::All,
                    Some(m) => SieveSelection::AtMostMm(m),
                },
            },
            control_points,
            control_sieves: gradation::bailey::ControlSieveOptions {
                quarter_inch_mm: self.quarter_inch_mm,
                ..Default::default()
            },
        };
        opts.validate().map_err(flag_error)?;
        Ok(opts)
    }
}

/// The flag of a [`ReportOptions`] field, so that an error names what the user typed.
fn flag_of(field: &str) -> Option<&'static str> {
    Some(match field {
        "nmas_threshold_pct" => "--nmas-threshold",
        "bailey_nmas_threshold_pct" => "--bailey-threshold",
        "rdpi_mdl_nmas_mm" => "--rdpi-mdl-nmas",
        "rrsb max sieve (mm)" => "--rrsb-max-sieve",
        "quarter_inch_mm" => "--quarter-inch-mm",
        _ => return None,
    })
}

/// An options error with the flag in place of the library's field name.
fn flag_error(e: gradation::GradationError) -> anyhow::Error {
    match e {
        gradation::GradationError::InvalidParameter { field, value, range } => match flag_of(field) {
            Some(flag) => {
                let within = if range.starts_with(['[', '(']) { "in " } else { "" };
                anyhow::anyhow!("{flag} {value}: must be {within}{range}")
            }
            None => e.into(),
        },
        e => e.into(),
    }
}

/// Options of `aggpack gradation`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Gradation file: TOML (`sieves`, `percent_passing`), CSV (`sieve_mm,percent_passing`) or a
    /// workbook (`.xlsx`, `.xls`, `.ods`: the CSV's columns under a header row on one sheet); `-` reads
    /// stdin. The format comes from `--format`, else the extension, else the content.
    pub file: String,
    /// The file's format (default: from the extension, else detected from the content).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// Worksheet of a workbook (default: the first).
    #[arg(long)]
    pub sheet: Option<String>,
    /// Print the report as JSON (keys: docs/json/gradation.md).
    #[arg(long)]
    pub json: bool,
    /// Analysis options.
    #[command(flatten)]
    pub analysis: AnalysisArgs,
}

/// The format of a gradation file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    /// TOML: `sieves` (or `sieves_mm`) and `percent_passing`.
    Toml,
    /// CSV with a header `sieve_mm,percent_passing`.
    Csv,
    /// A workbook (`.xlsx`, `.xlsm`, `.xls`, `.ods`).
    Xlsx,
}

/// Whether a path names a workbook (`.xlsx`, `.xlsm`, `.xls`, `.ods`).
pub fn is_workbook(path: &str) -> bool {
    let p = path.to_ascii_lowercase();
    [".xlsx", ".xlsm", ".xls", ".ods"].iter().any(|e| p.ends_with(e))
}

/// Whether bytes start as a workbook does: a zip archive (`.xlsx`, `.ods`) or an OLE2 compound file (`.xls`).
fn workbook_magic(b: &[u8]) -> bool {
    b.starts_with(b"PK\x03\x04") || b.starts_with(&[0xD0, 0xCF, 0x11, 0xE0, 0xA1, 0xB1, 0x1A, 0xE1])
}

/// Reads a gradation file (TOML, CSV or the first sheet of a workbook, by extension or content; `-`
/// reads stdin); errors name the file.
pub fn read_gradation_file(path: &str) -> Result<GradationFile> {
    read_gradation_sheet(path, None)
}

/// As [`read_gradation_file`], with the worksheet of a workbook (refused for other files).
pub fn read_gradation_sheet(path: &str, sheet: Option<&str>) -> Result<GradationFile> {
    read_gradation_as(path, sheet, None)
}

/// As [`read_gradation_sheet`], in the format given (`None`: by extension, else by content).
pub fn read_gradation_as(path: &str, sheet: Option<&str>, format: Option<FormatArg>) -> Result<GradationFile> {
    Ok(read_any(Path::new(path), sheet, format)?)
}

fn read_any(
    path: &Path,
    sheet: Option<&str>,
    format: Option<FormatArg>,
) -> Result<GradationFile, gradation::GradationError> {
    let ps = crate::files::name(path);
    let parse = |message: String| gradation::GradationError::Parse { context: ps.clone(), message };
    let bytes = crate::files::read_bytes(path).map_err(|e| parse(format!("{:#}", e.root_cause())))?;
    let format = format.unwrap_or_else(|| {
        if is_workbook(&ps) || workbook_magic(&bytes) {
            FormatArg::Xlsx
        } else if ps.to_ascii_lowercase().ends_with(".csv") {
            FormatArg::Csv
        } else if ps.to_ascii_lowercase().ends_with(".toml") {
            FormatArg::Toml
        } else if std::str::from_utf8(&bytes).is_ok_and(io::looks_like_csv) {
            FormatArg::Csv
        } else {
            FormatArg::Toml
        }
    });
    if format == FormatArg::Xlsx {
        return gradation::xlsx::from_xlsx_bytes(&bytes, &ps, sheet);
    }
    if let Some(s) = sheet {
        return Err(parse(format!("--sheet \"{s}\" given, but this is not a workbook (.xlsx, .xls, .ods)")));
    }
    let s = String::from_utf8(bytes).map_err(|e| {
        parse(format!(
            "not a text file (invalid UTF-8 at byte {}); give --format xlsx for a workbook",
            e.utf8_error().valid_up_to()
        ))
    })?;
    match format {
        FormatArg::Csv => io::from_csv_str(&s, &ps),
        _ => io::from_toml_str(&s, &ps),
    }
}

/// A loader for `file = "..."` references, relative to the directory of `base`.
pub fn loader(base: &str) -> impl FnMut(&str) -> Result<GradationFile, gradation::GradationError> + '_ {
    move |f: &str| {
        let dir = Path::new(base).parent().unwrap_or(Path::new("."));
        read_any(&dir.join(f), None, None)
    }
}

/// Reads the file of `args` and builds its report (docs/json/gradation.md).
pub fn report(args: &Args) -> Result<GradationReport> {
    let f = read_gradation_as(&args.file, args.sheet.as_deref(), args.format)?;
    let opts = args.analysis.options()?;
    if let Some(d) = args.analysis.rdpi_mdl_nmas {
        if !(d.is_finite() && d > 0.0 && d <= 1000.0) {
            bail!("--rdpi-mdl-nmas {d}: the size D of the RDPI's maximum density line must lie in (0, 1000] mm");
        }
    }
    let report = GradationReport::build(&f.gradation, f.name.clone(), &opts)?;
    crate::out::check_finite(&report).with_context(|| args.file.clone())?;
    Ok(report)
}

/// Runs `aggpack gradation`.
pub fn run(args: Args) -> Result<()> {
    let report = report(&args)?;
    if args.json {
        crate::out::json(&report)?;
    } else {
        out!("{}", report.to_text());
    }
    Ok(())
}
