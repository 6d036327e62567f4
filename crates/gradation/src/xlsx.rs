//! Gradations from an Excel workbook (`.xlsx`, also `.xlsm`, `.xls`, `.ods` through calamine),
//! with the columns of the CSV input (feature `xlsx`, on in the CLI; calamine reads the formats,
//! nothing here is written by hand but the column lookup).
//!
//! Layout: one worksheet (the first, or the one named); the **header row** is the first row that
//! has a cell `sieve_mm` and a cell `percent_passing` (case-insensitive, surrounding spaces
//! ignored), anywhere in the row; rows above it (titles, notes) and other columns are ignored.
//! Every row below it is a sieve: both cells must hold numbers (a number stored as text, such as
//! `"9.5"`, is accepted). A row whose `sieve_mm` and `percent_passing` cells are both empty is
//! skipped (a note in another column is fine; there is no `#` comment row as in the CSV, since
//! sieve designations such as `#4` start with `#`). Formulas count with their cached values.
//!
//! Errors name the file, the sheet and the cell in A1 notation: a missing sheet (with the names
//! there are), a missing header, a non-numeric or empty cell (`Gradation!C6: field
//! "percent_passing" must be a number, got "n/a"`), and then the [`Gradation`] validation itself.

use crate::curve::Gradation;
use crate::error::GradationError;
use crate::io::GradationFile;
use calamine::{open_workbook_auto, open_workbook_auto_from_rs, Cell, Data, Range, Reader, Sheets, XlsxError};
use std::path::Path;

/// Cells a worksheet's used extent may span (rows times columns, the empty cells between included), and
/// cells it may list, for it to be read. calamine holds a sheet as a dense grid of 32-byte cells, so a sheet
/// with one cell in `A1` and one in `XFD1048576` (both legal) would take 550 GB; this limit keeps the grid
/// under 128 MiB and is checked before the grid is allocated.
pub const MAX_SHEET_CELLS: u64 = 1 << 22;

/// The used cells of a streamed worksheet, refused once their extent or count passes [`MAX_SHEET_CELLS`].
#[derive(Default)]
struct Extent {
    cells: Vec<Cell<Data>>,
    /// First and last row and column so far.
    rows: Option<(u32, u32)>,
    cols: Option<(u32, u32)>,
}

impl Extent {
    fn push(&mut self, (r, c): (u32, u32), value: Data) -> Result<(), String> {
        if matches!(value, Data::Empty) {
            return Ok(());
        }
        let widen = |span: Option<(u32, u32)>, v: u32| span.map_or((v, v), |(a, b)| (a.min(v), b.max(v)));
        let (rows, cols) = (widen(self.rows, r), widen(self.cols, c));
        let extent = (u64::from(rows.1 - rows.0) + 1) * (u64::from(cols.1 - cols.0) + 1);
        if extent > MAX_SHEET_CELLS || self.cells.len() as u64 >= MAX_SHEET_CELLS {
            return Err(format!(
                "the sheet's cells span rows {}..={} and columns {}..={} (counting from 1), more than the \
                 {MAX_SHEET_CELLS} cells a sheet may span or list",
                rows.0 + 1,
                rows.1 + 1,
                cols.0 + 1,
                cols.1 + 1
            ));
        }
        (self.rows, self.cols) = (Some(rows), Some(cols));
        self.cells.push(Cell::new((r, c), value));
        Ok(())
    }
}

/// The used cells of worksheet `name` as calamine's dense [`Range`], refused (with the extent in the message)
/// before the range is allocated when they span more than [`MAX_SHEET_CELLS`]. `.xlsx` and `.xlsb` sheets are
/// streamed cell by cell for the check; `.xls` sheets are bounded by their format (65536 rows of 256 columns)
/// and `.ods` sheets are read by calamine as they are.
pub fn worksheet_cells<RS: std::io::Read + std::io::Seek>(
    wb: &mut Sheets<RS>,
    name: &str,
) -> Result<Range<Data>, String> {
    let mut ext = Extent::default();
    match wb {
        Sheets::Xlsx(x) => {
            let mut r = match x.worksheet_cells_reader(name) {
                Ok(r) => r,
                Err(XlsxError::NotAWorksheet(_)) => return Ok(Range::empty()),
                Err(e) => return Err(e.to_string()),
            };
            while let Some(c) = r.next_cell().map_err(|e| e.to_string())? {
                ext.push(c.get_position(), Data::from(c.get_value().clone()))?;
            }
        }
        Sheets::Xlsb(x) => {
            let mut r = x.worksheet_cells_reader(name).map_err(|e| e.to_string())?;
            while let Some(c) = r.next_cell().map_err(|e| e.to_string())? {
                ext.push(c.get_position(), Data::from(c.get_value().clone()))?;
            }
        }
        other => return other.worksheet_range(name).map_err(|e| e.to_string()),
    }
    Ok(Range::from_sparse(ext.cells))
}

/// Reads the gradation on `sheet` (default: the first sheet) of the workbook at `path`.
pub fn from_xlsx_path(path: &Path, sheet: Option<&str>) -> Result<GradationFile, GradationError> {
    let context = path.display().to_string();
    let wb = open_workbook_auto(path)
        .map_err(|e| GradationError::Parse { context: context.clone(), message: format!("not a workbook: {e}") })?;
    from_workbook(wb, &context, sheet)
}

/// Reads the gradation on `sheet` (default: the first sheet) of a workbook held in memory (a file
/// read from stdin); `context` names it in errors.
pub fn from_xlsx_bytes(bytes: &[u8], context: &str, sheet: Option<&str>) -> Result<GradationFile, GradationError> {
    let wb = open_workbook_auto_from_rs(std::io::Cursor::new(bytes))
        .map_err(|e| GradationError::Parse { context: context.to_string(), message: format!("not a workbook: {e}") })?;
    from_workbook(wb, context, sheet)
}

fn from_workbook<RS: std::io::Read + std::io::Seek>(
    mut wb: Sheets<RS>,
    context: &str,
    sheet: Option<&str>,
) -> Result<GradationFile, GradationError> {
    let names = wb.sheet_names();
    let name = match sheet {
        Some(s) => names.iter().find(|n| n.as_str() == s).cloned().ok_or_else(|| GradationError::MissingSheet {
            context: context.to_string(),
            sheet: s.to_string(),
            available: names.iter().map(|n| format!("\"{n}\"")).collect::<Vec<_>>().join(", "),
        })?,
        None => names.first().cloned().ok_or_else(|| GradationError::Parse {
            context: context.to_string(),
            message: "the workbook has no worksheets".into(),
        })?,
    };
    let range = worksheet_cells(&mut wb, &name)
        .map_err(|message| GradationError::Parse { context: format!("{context} [{name}]"), message })?;
    from_range(&range, &format!("{context} [{name}]"), &name)
}

/// The gradation in a worksheet's cells; `context` names the file and `sheet` prefixes the cell
/// references of the errors.
pub fn from_range(range: &Range<Data>, context: &str, sheet: &str) -> Result<GradationFile, GradationError> {
    let (row0, col0) = range.start().unwrap_or((0, 0));
    let cell_ref =
        |r: usize, c: usize| format!("{sheet}!{}{}", column_letters(col0 as usize + c), row0 as usize + r + 1);
    let is = |d: &Data, name: &str| matches!(d, Data::String(s) if s.trim().eq_ignore_ascii_case(name));
    let rows: Vec<&[Data]> = range.rows().collect();
    let (header, is_col, ip_col) = rows
        .iter()
        .enumerate()
        .find_map(|(k, r)| {
            let a = r.iter().position(|d| is(d, "sieve_mm"))?;
            let b = r.iter().position(|d| is(d, "percent_passing"))?;
            Some((k, a, b))
        })
        .ok_or_else(|| GradationError::MissingField {
            context: format!("{context}: no header row with the cells \"sieve_mm\" and \"percent_passing\""),
            field: "sieve_mm".into(),
        })?;
    let (mut sieves, mut passing) = (Vec::new(), Vec::new());
    for (k, r) in rows.iter().enumerate().skip(header + 1) {
        let empty = |c: usize| matches!(r.get(c), None | Some(Data::Empty));
        if empty(is_col) && empty(ip_col) {
            continue;
        }
        for (c, field, out) in [(is_col, "sieve_mm", &mut sieves), (ip_col, "percent_passing", &mut passing)] {
            let d = r.get(c).unwrap_or(&Data::Empty);
            let v = match d {
                Data::Float(f) => *f,
                Data::Int(i) => *i as f64,
                Data::String(s) if s.trim().parse::<f64>().is_ok() => s.trim().parse::<f64>().unwrap_or(f64::NAN),
                Data::Empty => {
                    return Err(GradationError::MissingField {
                        context: format!("{context}: {} (empty cell)", cell_ref(k, c)),
                        field: field.into(),
                    })
                }
                other => {
                    return Err(GradationError::WrongType {
                        context: format!("{context}: {}", cell_ref(k, c)),
                        field: field.into(),
                        expected: "a number",
                        found: format!("\"{other}\""),
                    })
                }
            };
            out.push(v);
        }
    }
    let gradation = Gradation::new(sieves, passing).map_err(|e| GradationError::Parse {
        context: format!("{context}: rows below the header {}", cell_ref(header, is_col)),
        message: e.to_string(),
    })?;
    Ok(GradationFile::bare(gradation))
}

/// `0 -> A`, `25 -> Z`, `26 -> AA`.
fn column_letters(mut c: usize) -> String {
    let mut s = Vec::new();
    loop {
        s.push(b'A' + (c % 26) as u8);
        if c < 26 {
            break;
        }
        c = c / 26 - 1;
    }
    s.reverse();
    String::from_utf8(s).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn fixture() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/examples/gradation_block1_luw.xlsx")
    }

    /// The workbook's first sheet holds the same gradation as `gradation_block1_luw.csv`, below a
    /// title row, with a text column before and a note column after.
    #[test]
    fn reads_the_same_gradation_as_the_csv() {
        let x = from_xlsx_path(&fixture(), None).unwrap();
        let csv_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/examples/gradation_block1_luw.csv");
        let c = crate::io::from_csv_str(&std::fs::read_to_string(csv_path).unwrap(), "csv").unwrap();
        assert_eq!(x.gradation, c.gradation);
        assert_eq!(from_xlsx_path(&fixture(), Some("Gradation")).unwrap().gradation, c.gradation);
    }

    #[test]
    fn errors_name_the_sheet_and_the_cell() {
        let e = from_xlsx_path(&fixture(), Some("Bad cell")).unwrap_err().to_string();
        assert!(e.contains("Bad cell!C6") && e.contains("percent_passing") && e.contains("n/a"), "{e}");
        let e = from_xlsx_path(&fixture(), Some("Sheet9")).unwrap_err().to_string();
        assert!(e.contains("Sheet9") && e.contains("\"Gradation\", \"Bad cell\", \"No header\""), "{e}");
        let e = from_xlsx_path(&fixture(), Some("No header")).unwrap_err().to_string();
        assert!(e.contains("no header row"), "{e}");
        let e = from_xlsx_path(Path::new("/nonexistent/g.xlsx"), None).unwrap_err().to_string();
        assert!(e.contains("/nonexistent/g.xlsx"), "{e}");
    }

    /// A sheet with a cell in `XFD1048576` besides the gradation spans 17 thousand million cells: it is
    /// refused, naming its extent and the limit, before calamine allocates the grid; so is a column of eight
    /// letters (past `XFD`), whose number calamine computes with wrapping arithmetic.
    #[test]
    fn a_sheet_spanning_too_many_cells_is_refused() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/fuzz/regressions/gradation_xlsx");
        let e = from_xlsx_path(&dir.join("far-cell.xlsx"), None).unwrap_err().to_string();
        let limit = MAX_SHEET_CELLS.to_string();
        assert!(e.contains("rows 1..=1048576") && e.contains("columns 1..=16384") && e.contains(&limit), "{e}");
        let e = from_xlsx_path(&dir.join("eight-letter-column.xlsx"), None).unwrap_err().to_string();
        assert!(e.contains("rows 1..=13") && e.contains(&limit), "{e}");
    }

    /// Cells built in memory: an empty cell, numbers as text, a note-only row, a passing > 100.
    #[test]
    fn cells_in_memory() {
        let mut r: Range<Data> = Range::new((0, 0), (3, 2));
        r.set_value((0, 0), Data::String("Percent_Passing ".into()));
        r.set_value((0, 1), Data::String("SIEVE_MM".into()));
        r.set_value((1, 0), Data::String("100".into()));
        r.set_value((1, 1), Data::Int(10));
        r.set_value((2, 2), Data::String("a note, skipped".into()));
        r.set_value((3, 0), Data::Float(40.0));
        r.set_value((3, 1), Data::Float(2.36));
        let g = from_range(&r, "mem", "S").unwrap().gradation;
        assert_eq!(g.sieves_mm(), &[10.0, 2.36]);
        assert_eq!(g.percent_passing(), &[100.0, 40.0]);
        r.set_value((3, 1), Data::Empty);
        let e = from_range(&r, "mem", "S").unwrap_err().to_string();
        assert!(e.contains("S!B4") && e.contains("sieve_mm") && e.contains("empty"), "{e}");
        r.set_value((3, 1), Data::Float(2.36));
        r.set_value((3, 0), Data::Float(140.0));
        let e = from_range(&r, "mem", "S").unwrap_err().to_string();
        assert!(e.contains("140"), "{e}");
        assert_eq!(
            (column_letters(0), column_letters(25), column_letters(26), column_letters(701)),
            ("A".into(), "Z".into(), "AA".into(), "ZZ".into())
        );
    }
}
