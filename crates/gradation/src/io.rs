//! Reading gradations and stockpiles from TOML and CSV (formats documented with examples in
//! `fixtures/examples/`).
//!
//! TOML:
//! ```toml
//! name = "CA medium"                 # optional
//! sieve_unit = "mm"                  # optional: "mm" (default) or "in"
//! sieves = [12.5, 9.5, "#4", "#8"]   # numbers in sieve_unit, or designations ("#8", "3/8 in", "2.36 mm")
//! percent_passing = [100, 97, 30, 16]
//! bulk_specific_gravity = 2.692      # optional stockpile properties
//! loose_unit_weight_kg_m3 = 1420.8
//! rodded_unit_weight_kg_m3 = 1611.4
//! ```
//! CSV: a header with at least `sieve_mm,percent_passing` (other columns ignored, `#` starts a
//! comment line); every row must have both values.

use crate::curve::Gradation;
use crate::error::GradationError;
use serde::Serialize;
use units_and_materials::sieves::parse_sieve;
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
    let t: toml::Table = s
        .parse()
        .map_err(|e: toml::de::Error| GradationError::Parse { context: context.into(), message: e.to_string() })?;
    from_toml_table(&t, context)
}

/// Parses an already-read TOML table (see [`from_toml_str`]).
pub fn from_toml_table(t: &toml::Table, context: &str) -> Result<GradationFile, GradationError> {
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
                as_number(v).ok_or_else(|| GradationError::WrongType {
                    context: context.into(),
                    field: format!("sieves[{i}]"),
                    expected: "a number or a sieve designation string",
                    found: type_name(v),
                })? * factor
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
    let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_reader(s.as_bytes());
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
            let v: f64 = cell.parse().map_err(|_| GradationError::WrongType {
                context: format!("{context}: line {line}"),
                field: name.into(),
                expected: "a number",
                found: format!("\"{cell}\""),
            })?;
            out.push(v);
        }
    }
    let gradation = Gradation::new(sieves, passing)
        .map_err(|e| GradationError::Parse { context: context.into(), message: e.to_string() })?;
    Ok(GradationFile::bare(gradation))
}

/// Parses by file extension: `.csv` as CSV, anything else as TOML.
pub fn from_str_by_name(s: &str, file_name: &str) -> Result<GradationFile, GradationError> {
    if file_name.to_ascii_lowercase().ends_with(".csv") {
        from_csv_str(s, file_name)
    } else {
        from_toml_str(s, file_name)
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
    load: &mut dyn FnMut(&str) -> Result<GradationFile, GradationError>,
) -> Result<GradationFile, GradationError> {
    match t.get("file") {
        Some(toml::Value::String(f)) => {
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
        None => from_toml_table(t, context),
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
        out.push(BlendComponent { stockpile: stockpile_entry(e, &ctx, load)?, mass_pct });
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
            let g = stockpile_entry(e, &ctx, load)?;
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
            Some((stockpile_entry(e, &ctx, load)?, pct))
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
