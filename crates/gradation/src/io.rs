//! Reading gradations and stockpiles from TOML and CSV (formats documented with examples in
//! `fixtures/examples/`).
//!
//! TOML:
//! ```toml
//! name = "CA medium"                 # optional
//! sieve_unit = "mm"                  # optional: "mm" (default) or "in" (inch sizes snap to the standard sieve)
//! sieves = [12.5, 9.5, "#4", "#8"]   # numbers in sieve_unit, or designations ("#8", "3/8 in", "2.36 mm");
//!                                     # openings in [0.01, 500] mm
//! percent_passing = [100, 97, 30, 16]
//! bulk_specific_gravity = 2.692      # optional stockpile properties
//! loose_unit_weight_kg_m3 = 1420.8
//! rodded_unit_weight_kg_m3 = 1611.4
//! ```
//! CSV: a header with at least `sieve_mm,percent_passing` (other columns ignored); every row must have both
//! values. The sieve cell is a size in mm or a designation (`#4`, `3/8 in`), as in TOML. A line starting with
//! `#` is a comment unless its first cell is a sieve designation (`#4,55` is the #4 sieve, not a comment).

use crate::curve::Gradation;
use crate::error::GradationError;
use serde::Serialize;
use units_and_materials::sieves::{parse_sieve, standard_sieve_near};
use units_and_materials::units::{in_to_mm, lb_per_ft3_to_kg_per_m3};
use units_and_materials::{AggregateStockpile, SieveReading};

/// A gradation read from a file, with the optional stockpile properties.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GradationFile {
    /// Name, if given.
    pub name: Option<String>,
    /// The validated gradation.
    pub gradation: Gradation,
    /// Bulk specific gravity, if given.
    pub bulk_specific_gravity: Option<f64>,
    /// Loose unit weight (kg/m3), if given.
    pub loose_unit_weight_kg_m3: Option<f64>,
    /// Rodded unit weight (kg/m3), if given.
    pub rodded_unit_weight_kg_m3: Option<f64>,
}

impl GradationFile {
    /// A gradation without name or stockpile properties (what a CSV or a worksheet holds).
    pub fn bare(gradation: Gradation) -> GradationFile {
        GradationFile {
            name: None,
            gradation,
            bulk_specific_gravity: None,
            loose_unit_weight_kg_m3: None,
            rodded_unit_weight_kg_m3: None,
        }
    }

    /// The record as a [`AggregateStockpile`] of `units-and-materials` (validated there);
    /// a missing specific gravity is an error naming the field.
    pub fn to_stockpile(&self, context: &str) -> Result<AggregateStockpile, GradationError> {
        let g = self.bulk_specific_gravity.ok_or_else(|| GradationError::MissingField {
            context: context.into(),
            field: "bulk_specific_gravity".into(),
        })?;
        let s = AggregateStockpile {
            name: self.name.clone().unwrap_or_else(|| context.to_string()),
            gradation: self
                .gradation
                .sieves_mm()
                .iter()
                .zip(self.gradation.percent_passing())
                .map(|(&sieve_mm, &percent_passing)| SieveReading { sieve_mm, percent_passing })
                .collect(),
            bulk_specific_gravity: g,
            apparent_specific_gravity: None,
            absorption_pct: None,
            loose_unit_weight_kg_m3: self.loose_unit_weight_kg_m3,
            rodded_unit_weight_kg_m3: self.rodded_unit_weight_kg_m3,
        };
        s.validate()?;
        Ok(s)
    }
}

fn type_name(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("string \"{s}\""),
        toml::Value::Integer(i) => format!("integer {i}"),
        toml::Value::Float(f) => format!("float {f}"),
        toml::Value::Boolean(b) => format!("boolean {b}"),
        toml::Value::Datetime(d) => format!("datetime {d}"),
        toml::Value::Array(_) => "an array".into(),
        toml::Value::Table(_) => "a table".into(),
    }
}

fn as_number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn opt_number(t: &toml::Table, key: &str, context: &str) -> Result<Option<f64>, GradationError> {
    match t.get(key) {
        None => Ok(None),
        Some(v) => as_number(v).map(Some).ok_or_else(|| GradationError::WrongType {
            context: context.into(),
            field: key.into(),
            expected: "a number",
            found: type_name(v),
        }),
    }
}

/// Parses a gradation/stockpile TOML document; `context` (usually the file name) prefixes errors.
pub fn from_toml_str(s: &str, context: &str) -> Result<GradationFile, GradationError> {
    // Unknown keys are refused (`from_toml_table`): `sieve_units = "in"` would otherwise read inches as mm.
    let t: toml::Table = s
        .parse()
        .map_err(|e: toml::de::Error| GradationError::Parse { context: context.into(), message: e.to_string() })?;
    from_toml_table(&t, context)
}

/// Parses an already-read TOML table (see [`from_toml_str`]).
pub fn from_toml_table(t: &toml::Table, context: &str) -> Result<GradationFile, GradationError> {
    check_keys(t, GRADATION_KEYS, &[], context)?;
    gradation_from_table(t, context)
}

/// The keys of a gradation or stockpile table.
const GRADATION_KEYS: &[&str] = &[
    "name",
    "sieve_unit",
    "sieves",
    "percent_passing",
    "bulk_specific_gravity",
    "loose_unit_weight_kg_m3",
    "rodded_unit_weight_kg_m3",
    "unit_weight_unit",
];

/// Refuses a key outside `keys` and `more`, naming it and the accepted ones.
fn check_keys(t: &toml::Table, keys: &[&str], more: &[&str], context: &str) -> Result<(), GradationError> {
    match t.keys().find(|k| !keys.contains(&k.as_str()) && !more.contains(&k.as_str())) {
        None => Ok(()),
        Some(k) => Err(GradationError::UnknownField {
            context: context.into(),
            field: k.clone(),
            expected: keys.iter().chain(more).map(|k| format!("\"{k}\"")).collect::<Vec<_>>().join(", "),
        }),
    }
}

fn gradation_from_table(t: &toml::Table, context: &str) -> Result<GradationFile, GradationError> {
    let name = match t.get("name") {
        None => None,
        Some(toml::Value::String(s)) => Some(s.clone()),
        Some(v) => {
            return Err(GradationError::WrongType {
                context: context.into(),
                field: "name".into(),
                expected: "a string",
                found: type_name(v),
            })
        }
    };
    let unit = match t.get("sieve_unit") {
        None => "mm".to_string(),
        Some(toml::Value::String(s)) => s.trim().to_ascii_lowercase(),
        Some(v) => {
            return Err(GradationError::WrongType {
                context: context.into(),
                field: "sieve_unit".into(),
                expected: "a string",
                found: type_name(v),
            })
        }
    };
    let factor = match unit.as_str() {
        "mm" => 1.0,
        "in" | "inch" => in_to_mm(1.0),
        _ => {
            return Err(GradationError::UnknownUnit {
                context: context.into(),
                field: "sieve_unit",
                unit,
                expected: "\"mm\", \"in\"",
            })
        }
    };
    let array = |key: &str| -> Result<&Vec<toml::Value>, GradationError> {
        match t.get(key) {
            None => Err(GradationError::MissingField { context: context.into(), field: key.into() }),
            Some(toml::Value::Array(a)) => Ok(a),
            Some(v) => Err(GradationError::WrongType {
                context: context.into(),
                field: key.into(),
                expected: "an array",
                found: type_name(v),
            }),
        }
    };
    let sieves_raw = array("sieves")?;
    let passing_raw = array("percent_passing")?;
    let mut sieves = Vec::with_capacity(sieves_raw.len());
    for (i, v) in sieves_raw.iter().enumerate() {
        let mm = match v {
            toml::Value::String(s) => parse_sieve(s).map_err(|e| GradationError::Parse {
                context: format!("{context}: sieves[{i}]"),
                message: e.to_string(),
            })?,
            _ => {
                let x = as_number(v).ok_or_else(|| GradationError::WrongType {
                    context: context.into(),
                    field: format!("sieves[{i}]"),
                    expected: "a number or a sieve designation string",
                    found: type_name(v),
                })? * factor;
                // Inch sizes name nominal sieves: 1/2 in is the 12.5 mm sieve (ASTM E11), not 12.7 mm.
                if factor != 1.0 {
                    standard_sieve_near(x).map_or(x, |s| s.size_mm)
                } else {
                    x
                }
            }
        };
        sieves.push(mm);
    }
    let mut passing = Vec::with_capacity(passing_raw.len());
    for (i, v) in passing_raw.iter().enumerate() {
        passing.push(as_number(v).ok_or_else(|| GradationError::WrongType {
            context: context.into(),
            field: format!("percent_passing[{i}]"),
            expected: "a number",
            found: type_name(v),
        })?);
    }
    plausible_sieves(&sieves, context)?;
    let gradation = Gradation::new(sieves, passing)
        .map_err(|e| GradationError::Parse { context: context.into(), message: e.to_string() })?;
    let uw_factor = match t.get("unit_weight_unit") {
        None => 1.0,
        Some(toml::Value::String(s)) => match s.trim().to_ascii_lowercase().as_str() {
            "kg/m3" => 1.0,
            "lb/ft3" | "pcf" => lb_per_ft3_to_kg_per_m3(1.0),
            _ => {
                return Err(GradationError::UnknownUnit {
                    context: context.into(),
                    field: "unit_weight_unit",
                    unit: s.clone(),
                    expected: "\"kg/m3\", \"lb/ft3\"",
                })
            }
        },
        Some(v) => {
            return Err(GradationError::WrongType {
                context: context.into(),
                field: "unit_weight_unit".into(),
                expected: "a string",
                found: type_name(v),
            })
        }
    };
    let f = GradationFile {
        name,
        gradation,
        bulk_specific_gravity: opt_number(t, "bulk_specific_gravity", context)?,
        loose_unit_weight_kg_m3: opt_number(t, "loose_unit_weight_kg_m3", context)?.map(|v| v * uw_factor),
        rodded_unit_weight_kg_m3: opt_number(t, "rodded_unit_weight_kg_m3", context)?.map(|v| v * uw_factor),
    };
    for (field, v) in [
        ("bulk_specific_gravity", f.bulk_specific_gravity),
        ("loose_unit_weight_kg_m3", f.loose_unit_weight_kg_m3),
        ("rodded_unit_weight_kg_m3", f.rodded_unit_weight_kg_m3),
    ] {
        if let Some(v) = v {
            if !v.is_finite() || v <= 0.0 {
                return Err(GradationError::Parse {
                    context: format!("{context}: field \"{field}\""),
                    message: format!("must be finite and > 0, got {v}"),
                });
            }
        }
    }
    Ok(f)
}

/// Parses a CSV with columns `sieve_mm,percent_passing` (header required).
pub fn from_csv_str(s: &str, context: &str) -> Result<GradationFile, GradationError> {
    // Comment lines are blanked here (not by the CSV reader, whose comment character would swallow `#4,55`),
    // so line numbers in errors stay those of the file.
    let text: String = s
        .split_inclusive('\n')
        .map(|line| {
            if is_comment_line(line) {
                if line.ends_with('\n') {
                    "\n"
                } else {
                    ""
                }
            } else {
                line
            }
        })
        .collect();
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_bytes());
    let headers =
        rdr.headers().map_err(|e| GradationError::Parse { context: context.into(), message: e.to_string() })?.clone();
    let col = |name: &str| -> Result<usize, GradationError> {
        headers.iter().position(|h| h.eq_ignore_ascii_case(name)).ok_or_else(|| GradationError::MissingField {
            context: format!("{context}: CSV header"),
            field: name.into(),
        })
    };
    let (is, ip) = (col("sieve_mm")?, col("percent_passing")?);
    let (mut sieves, mut passing) = (Vec::new(), Vec::new());
    for (row, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| GradationError::Parse { context: context.into(), message: e.to_string() })?;
        let line = rec.position().map(|p| p.line()).unwrap_or(row as u64 + 2);
        for (idx, name, out) in [(is, "sieve_mm", &mut sieves), (ip, "percent_passing", &mut passing)] {
            let cell = rec.get(idx).unwrap_or("");
            if cell.is_empty() {
                return Err(GradationError::MissingField {
                    context: format!("{context}: line {line}"),
                    field: name.into(),
                });
            }
            let number = cell.parse::<f64>().ok();
            let v = match (number, name) {
                (Some(v), _) => v,
                // A sieve by designation, as in TOML.
                (None, "sieve_mm") => parse_sieve(cell).map_err(|_| GradationError::WrongType {
                    context: format!("{context}: line {line}"),
                    field: name.into(),
                    expected: "a size in mm or a sieve designation (\"#4\", \"3/8 in\")",
                    found: format!("\"{cell}\""),
                })?,
                (None, _) => {
                    return Err(GradationError::WrongType {
                        context: format!("{context}: line {line}"),
                        field: name.into(),
                        expected: "a number",
                        found: format!("\"{cell}\""),
                    })
                }
            };
            out.push(v);
        }
    }
    plausible_sieves(&sieves, context)?;
    let gradation = Gradation::new(sieves, passing)
        .map_err(|e| GradationError::Parse { context: context.into(), message: e.to_string() })?;
    Ok(GradationFile::bare(gradation))
}

/// The sieve openings a gradation file may hold, in mm: test sieves run from 0.020 mm (No. 635) to 125 mm (5 in), so
/// a size outside [0.01, 500] mm is a number in another unit (metres, microns), not a sieve.
pub const PLAUSIBLE_SIEVE_MM: (f64, f64) = (0.01, 500.0);

fn plausible_sieves(sieves: &[f64], context: &str) -> Result<(), GradationError> {
    let (lo, hi) = PLAUSIBLE_SIEVE_MM;
    match sieves.iter().position(|s| !(lo..=hi).contains(s)) {
        Some(i) => Err(GradationError::Parse {
            context: context.into(),
            message: format!(
                "sieves[{i}] = {} mm is outside [{lo}, {hi}] mm (test sieves run from 0.020 to 125 mm): a size in \
                 another unit? (sieve_unit is \"mm\" or \"in\")",
                sieves[i]
            ),
        }),
        None => Ok(()),
    }
}

/// Whether a CSV line is a comment: it starts with `#`, and its first cell is not a sieve number such as `#4`
/// (`#` and digits, followed by a comma: a data row, whose designation is then checked like any other).
fn is_comment_line(line: &str) -> bool {
    let t = line.trim_start_matches('\u{feff}').trim_start();
    let Some(rest) = t.strip_prefix('#') else {
        return false;
    };
    let Some((first, _)) = rest.split_once(',') else {
        return true;
    };
    let digits = first.trim();
    digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit())
}

/// Parses by file extension: `.csv` as CSV, `.toml` as TOML, any other name by its content
/// ([`looks_like_csv`]).
pub fn from_str_by_name(s: &str, file_name: &str) -> Result<GradationFile, GradationError> {
    let lower = file_name.to_ascii_lowercase();
    let csv = if lower.ends_with(".csv") {
        true
    } else if lower.ends_with(".toml") {
        false
    } else {
        looks_like_csv(s)
    };
    if csv {
        from_csv_str(s, file_name)
    } else {
        from_toml_str(s, file_name)
    }
}

/// Whether text reads as the CSV input rather than TOML: its first line that is neither blank nor a
/// `#` comment has a comma and no `=` and does not open a `[table]` (a TOML file's first such line is a
/// `key = value` or a `[table]` header; the CSV's is the header row `sieve_mm,percent_passing`).
pub fn looks_like_csv(s: &str) -> bool {
    let first = s.lines().map(str::trim).find(|l| !l.is_empty() && !l.starts_with('#'));
    match first {
        Some(l) => l.contains(',') && !l.contains('=') && !l.starts_with('['),
        None => false,
    }
}

/// One component of a blend file: a stockpile and its mass percentage.
#[derive(Debug, Clone, PartialEq)]
pub struct BlendComponent {
    /// The stockpile.
    pub stockpile: GradationFile,
    /// Mass % of the blend.
    pub mass_pct: f64,
}

fn get_table<'a>(v: &'a toml::Value, context: &str, field: &str) -> Result<&'a toml::Table, GradationError> {
    v.as_table().ok_or_else(|| GradationError::WrongType {
        context: context.into(),
        field: field.into(),
        expected: "a table",
        found: type_name(v),
    })
}

fn req_number(t: &toml::Table, key: &str, context: &str) -> Result<f64, GradationError> {
    opt_number(t, key, context)?
        .ok_or_else(|| GradationError::MissingField { context: context.into(), field: key.into() })
}

/// A stockpile given inline (`sieves`, `percent_passing`, ...) or by `file = "..."`, which
/// `load` resolves (the CLI reads it relative to the blend file).
fn stockpile_entry(
    t: &toml::Table,
    context: &str,
    more_keys: &[&str],
    load: &mut dyn FnMut(&str) -> Result<GradationFile, GradationError>,
) -> Result<GradationFile, GradationError> {
    check_keys(t, GRADATION_KEYS, &[more_keys, &["file"]].concat(), context)?;
    match t.get("file") {
        Some(toml::Value::String(f)) => {
            // A gradation both in a file and inline: which one is meant is not for us to guess.
            if let Some(k) = ["sieves", "percent_passing", "sieve_unit"].into_iter().find(|k| t.contains_key(*k)) {
                return Err(GradationError::Parse {
                    context: format!("{context}: field \"{k}\""),
                    message: format!("given together with file = \"{f}\"; give the gradation in one place"),
                });
            }
            let mut g = load(f)?;
            // properties given next to `file` override the file's
            for (key, slot) in [
                ("bulk_specific_gravity", &mut g.bulk_specific_gravity),
                ("loose_unit_weight_kg_m3", &mut g.loose_unit_weight_kg_m3),
                ("rodded_unit_weight_kg_m3", &mut g.rodded_unit_weight_kg_m3),
            ] {
                if let Some(v) = opt_number(t, key, context)? {
                    *slot = Some(v);
                }
            }
            if let Some(toml::Value::String(n)) = t.get("name") {
                g.name = Some(n.clone());
            }
            Ok(g)
        }
        Some(v) => Err(GradationError::WrongType {
            context: context.into(),
            field: "file".into(),
            expected: "a string",
            found: type_name(v),
        }),
        None => gradation_from_table(t, context),
    }
}

/// Parses a mass-blend file: `[[stockpile]]` entries with `mass_pct` and either `file` or an
/// inline gradation. The proportions are checked by [`crate::blend::blend`].
pub fn blend_from_toml_str(
    s: &str,
    context: &str,
    load: &mut dyn FnMut(&str) -> Result<GradationFile, GradationError>,
) -> Result<Vec<BlendComponent>, GradationError> {
    let t: toml::Table = s
        .parse()
        .map_err(|e: toml::de::Error| GradationError::Parse { context: context.into(), message: e.to_string() })?;
    check_keys(&t, &["stockpile"], &[], context)?;
    let arr = match t.get("stockpile") {
        None => return Err(GradationError::MissingField { context: context.into(), field: "stockpile".into() }),
        Some(toml::Value::Array(a)) => a,
        Some(v) => {
            return Err(GradationError::WrongType {
                context: context.into(),
                field: "stockpile".into(),
                expected: "an array of tables ([[stockpile]])",
                found: type_name(v),
            })
        }
    };
    let mut out = Vec::new();
    for (i, v) in arr.iter().enumerate() {
        let ctx = format!("{context}: stockpile[{i}]");
        let e = get_table(v, &ctx, "stockpile")?;
        let mass_pct = req_number(e, "mass_pct", &ctx)?;
        out.push(BlendComponent { stockpile: stockpile_entry(e, &ctx, &["mass_pct"], load)?, mass_pct });
    }
    Ok(out)
}

/// An owned Bailey design read from TOML (see `fixtures/examples/bailey_block1_luw.toml`).
#[derive(Debug, Clone, PartialEq)]
pub struct BaileyDesignFile {
    /// CUW in % of the coarse LUW.
    pub cuw_pct_of_luw: f64,
    /// PCS at which the correction is made; `None` = from the coarse blend's NMAS (Bailey 15 %).
    pub pcs_mm: Option<f64>,
    /// Correction.
    pub correction: crate::bailey::PcsCorrection,
    /// Water density (kg/m3).
    pub water_density_kg_m3: f64,
    /// Coarse stockpiles with their volume share (%).
    pub coarse: Vec<(GradationFile, f64)>,
    /// Fine stockpiles with their volume share (%).
    pub fine: Vec<(GradationFile, f64)>,
    /// Filler and its mass %.
    pub filler: Option<(GradationFile, f64)>,
}

/// Parses a Bailey design file.
pub fn bailey_from_toml_str(
    s: &str,
    context: &str,
    load: &mut dyn FnMut(&str) -> Result<GradationFile, GradationError>,
) -> Result<BaileyDesignFile, GradationError> {
    let t: toml::Table = s
        .parse()
        .map_err(|e: toml::de::Error| GradationError::Parse { context: context.into(), message: e.to_string() })?;
    check_keys(
        &t,
        &["name", "cuw_pct_of_luw", "pcs_mm", "correction", "water_density_kg_m3", "coarse", "fine", "filler"],
        &[],
        context,
    )?;
    let cuw = req_number(&t, "cuw_pct_of_luw", context)?;
    let pcs = opt_number(&t, "pcs_mm", context)?;
    let water = opt_number(&t, "water_density_kg_m3", context)?.unwrap_or(1000.0);
    let correction = match t.get("correction") {
        None => crate::bailey::PcsCorrection::Ec044,
        Some(toml::Value::String(c)) => match c.to_ascii_lowercase().as_str() {
            "ec044" | "e-c044" => crate::bailey::PcsCorrection::Ec044,
            "none" => crate::bailey::PcsCorrection::None,
            _ => {
                return Err(GradationError::Parse {
                    context: format!("{context}: field \"correction\""),
                    message: format!("expected \"ec044\" or \"none\", got \"{c}\""),
                })
            }
        },
        Some(v) => {
            return Err(GradationError::WrongType {
                context: context.into(),
                field: "correction".into(),
                expected: "a string",
                found: type_name(v),
            })
        }
    };
    let mut group = |key: &str, need: &'static str| -> Result<Vec<(GradationFile, f64)>, GradationError> {
        let arr = match t.get(key) {
            None => return Err(GradationError::MissingField { context: context.into(), field: key.into() }),
            Some(toml::Value::Array(a)) => a,
            Some(v) => {
                return Err(GradationError::WrongType {
                    context: context.into(),
                    field: key.into(),
                    expected: "an array of tables",
                    found: type_name(v),
                })
            }
        };
        let mut out = Vec::new();
        for (i, v) in arr.iter().enumerate() {
            let ctx = format!("{context}: {key}[{i}]");
            let e = get_table(v, &ctx, key)?;
            let share = opt_number(e, "share_pct", &ctx)?.unwrap_or(100.0);
            let g = stockpile_entry(e, &ctx, &["share_pct"], load)?;
            let missing = |f: &str| GradationError::MissingField { context: ctx.clone(), field: f.into() };
            if g.bulk_specific_gravity.is_none() {
                return Err(missing("bulk_specific_gravity"));
            }
            let uw = if need == "loose" { g.loose_unit_weight_kg_m3 } else { g.rodded_unit_weight_kg_m3 };
            if uw.is_none() {
                return Err(missing(if need == "loose" {
                    "loose_unit_weight_kg_m3"
                } else {
                    "rodded_unit_weight_kg_m3"
                }));
            }
            out.push((g, share));
        }
        Ok(out)
    };
    let coarse = group("coarse", "loose")?;
    let fine = group("fine", "rodded")?;
    let filler = match t.get("filler") {
        None => None,
        Some(v) => {
            let ctx = format!("{context}: filler");
            let e = get_table(v, &ctx, "filler")?;
            let pct = req_number(e, "mass_pct", &ctx)?;
            Some((stockpile_entry(e, &ctx, &["mass_pct"], load)?, pct))
        }
    };
    Ok(BaileyDesignFile {
        cuw_pct_of_luw: cuw,
        pcs_mm: pcs,
        correction,
        water_density_kg_m3: water,
        coarse,
        fine,
        filler,
    })
}

impl BaileyDesignFile {
    /// Runs [`crate::bailey::design_blend`] on this design. Without `pcs_mm`, the PCS is that of
    /// the coarse blend's NMAS (15 % rule).
    pub fn design(&self) -> Result<crate::bailey::BaileyBlend, GradationError> {
        use crate::bailey::*;
        let name = |g: &GradationFile, d: &str| g.name.clone().unwrap_or_else(|| d.to_string());
        let cn: Vec<String> =
            self.coarse.iter().enumerate().map(|(i, (g, _))| name(g, &format!("coarse {i}"))).collect();
        let fname: Vec<String> =
            self.fine.iter().enumerate().map(|(i, (g, _))| name(g, &format!("fine {i}"))).collect();
        let filler_name = self.filler.as_ref().map(|(g, _)| name(g, "filler")).unwrap_or_default();
        let pcs_mm = match self.pcs_mm {
            Some(p) => p,
            None => {
                let cg = crate::blend::blend(&self.coarse.iter().map(|(g, s)| (&g.gradation, *s)).collect::<Vec<_>>())?;
                let mix = cg; // the coarse blend defines the mixture's NMAS
                let nmas = crate::superpave::nmas_mm(&mix, crate::superpave::BAILEY_NMAS_THRESHOLD_PCT)?;
                control_sieves(nmas, ControlSieveOptions::default())?.pcs_mm
            }
        };
        let d = BaileyDesign {
            cuw_pct_of_luw: self.cuw_pct_of_luw,
            coarse: self
                .coarse
                .iter()
                .zip(&cn)
                .map(|((g, s), n)| Stockpile {
                    name: n,
                    gradation: &g.gradation,
                    share_pct: *s,
                    unit_weight_kg_m3: g.loose_unit_weight_kg_m3.unwrap_or(f64::NAN),
                    bulk_specific_gravity: g.bulk_specific_gravity.unwrap_or(f64::NAN),
                })
                .collect(),
            fine: self
                .fine
                .iter()
                .zip(&fname)
                .map(|((g, s), n)| Stockpile {
                    name: n,
                    gradation: &g.gradation,
                    share_pct: *s,
                    unit_weight_kg_m3: g.rodded_unit_weight_kg_m3.unwrap_or(f64::NAN),
                    bulk_specific_gravity: g.bulk_specific_gravity.unwrap_or(f64::NAN),
                })
                .collect(),
            filler: self.filler.as_ref().map(|(g, p)| FillerAddition {
                name: &filler_name,
                gradation: &g.gradation,
                mass_pct: *p,
            }),
            pcs_mm,
            correction: self.correction,
            water: units_and_materials::WaterDensity(self.water_density_kg_m3),
        };
        design_blend(&d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_rows_by_designation_are_data_and_hash_lines_otherwise_comments() {
        let text = "# lab sheet 12\nsieve_mm,percent_passing\n12.5,100\n9.5,90\n#4,55\n# a note\n#8,35\n3/8 in,90\n";
        // The 3/8 in row repeats 9.5 mm: refused as a duplicate, which shows it was read.
        assert!(from_csv_str(text, "lab.csv").is_err());
        let text =
            "# lab sheet 12\nsieve_mm,percent_passing\n12.5,100\n9.5,90\n#4,55\n# a note, dated\n#8,35\n0.075,5\n";
        let g = from_csv_str(text, "lab.csv").unwrap().gradation;
        assert_eq!(g.sieves_mm().len(), 5, "{g:?}");
        assert!((g.passing_at(2.36).unwrap() - 35.0).abs() < 1e-12);
        assert!((g.passing_at(4.75).unwrap() - 55.0).abs() < 1e-12);
        // Sizes that no sieve has (metres or microns read as mm) are refused by position and value.
        let e = from_toml_str("sieves = [1e6, 1.0]\npercent_passing = [100, 50]\n", "t").unwrap_err().to_string();
        assert!(e.contains("sieves[0] = 1000000 mm"), "{e}");
        let e = from_csv_str("sieve_mm,percent_passing\n0.0095,100\n0.00475,50\n", "c").unwrap_err().to_string();
        assert!(e.contains("sieves[0] = 0.0095 mm"), "{e}");
    }

    #[test]
    fn a_csv_sieve_that_is_neither_a_size_nor_a_designation_is_named_in_the_error() {
        let e = from_csv_str("sieve_mm,percent_passing\n12.5,100\n#77,50\n", "lab.csv").unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("sieve_mm") && e.contains("#77"), "{e}");
    }

    #[test]
    fn misspelled_keys_are_refused_by_name() {
        let e = from_toml_str("sieve_units = \"in\"\nsieves = [0.75, 0.5]\npercent_passing = [100, 90]\n", "g.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("g.toml") && e.contains("sieve_units") && e.contains("\"sieve_unit\""), "{e}");
        let mut none = |_: &str| -> Result<GradationFile, GradationError> { unreachable!("no file is named") };
        let blend = "[[stockpile]]\nmass_pct = 100\nsieves = [12.5, 4.75]\npercent_pasing = [100, 40]\n";
        let e = blend_from_toml_str(blend, "b.toml", &mut none).unwrap_err().to_string();
        assert!(e.contains("stockpile[0]") && e.contains("percent_pasing"), "{e}");
        let e = blend_from_toml_str("[[stockpiles]]\nmass_pct = 100\n", "b.toml", &mut none).unwrap_err().to_string();
        assert!(e.contains("stockpiles"), "{e}");
    }

    #[test]
    fn a_stockpile_given_both_by_file_and_inline_is_refused() {
        let mut load = |_: &str| from_toml_str("sieves = [12.5, 4.75]\npercent_passing = [100, 40]\n", "a.toml");
        let blend =
            "[[stockpile]]\nmass_pct = 100\nfile = \"a.toml\"\nsieves = [12.5, 4.75]\npercent_passing = [100, 60]\n";
        let e = blend_from_toml_str(blend, "b.toml", &mut load).unwrap_err().to_string();
        assert!(e.contains("stockpile[0]") && e.contains("sieves") && e.contains("a.toml"), "{e}");
        // By file alone, with a property beside it: accepted.
        let ok = "[[stockpile]]\nmass_pct = 100\nfile = \"a.toml\"\nbulk_specific_gravity = 2.6\n";
        let c = blend_from_toml_str(ok, "b.toml", &mut load).unwrap();
        assert_eq!(c[0].stockpile.bulk_specific_gravity, Some(2.6));
    }
}
