//! The reader of the files [`crate::write_vtu`] and [`crate::write_vtp`] write (appended raw, `UInt64` headers).

use crate::VtkError;
use std::path::Path;

/// One data array as stored: its section (`Points`, `Cells`, `Verts`, `Lines`, `Polys`, `PointData`,
/// `CellData`), name, VTK type, components and little-endian bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    /// Enclosing section.
    pub section: String,
    /// `Name` attribute.
    pub name: String,
    /// `type` attribute (`Float64`, `Int64`, `UInt8`, ...).
    pub type_name: String,
    /// `NumberOfComponents`.
    pub components: usize,
    /// The raw bytes.
    pub bytes: Vec<u8>,
}

impl Array {
    /// The values as `f64` (`Float64` and `Float32` arrays; `None` otherwise).
    pub fn f64s(&self) -> Option<Vec<f64>> {
        match self.type_name.as_str() {
            "Float64" => Some(self.bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect()),
            "Float32" => {
                Some(self.bytes.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap()) as f64).collect())
            }
            _ => None,
        }
    }
    /// The values as `i64` (integer arrays; `None` for floats).
    pub fn i64s(&self) -> Option<Vec<i64>> {
        match self.type_name.as_str() {
            "Int64" => Some(self.bytes.chunks_exact(8).map(|c| i64::from_le_bytes(c.try_into().unwrap())).collect()),
            "Int32" => {
                Some(self.bytes.chunks_exact(4).map(|c| i32::from_le_bytes(c.try_into().unwrap()) as i64).collect())
            }
            "UInt8" => Some(self.bytes.iter().map(|&b| b as i64).collect()),
            _ => None,
        }
    }
}

/// A file read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// `UnstructuredGrid` or `PolyData`.
    pub kind: String,
    /// The points.
    pub points: Vec<[f64; 3]>,
    /// Every array, in file order (the points' array included).
    pub arrays: Vec<Array>,
}

impl Piece {
    /// The array `name` of `section`.
    pub fn array(&self, section: &str, name: &str) -> Option<&Array> {
        self.arrays.iter().find(|a| a.section == section && a.name == name)
    }
}

/// Reads a file written by this crate.
pub fn read(path: &Path) -> Result<Piece, VtkError> {
    let bytes = std::fs::read(path).map_err(|source| VtkError::Io { path: path.to_path_buf(), source })?;
    read_bytes(&bytes, path)
}

fn attr<'a>(tag: &'a str, key: &str) -> Option<&'a str> {
    let pat = format!(" {key}=\"");
    let i = tag.find(&pat)? + pat.len();
    let j = tag[i..].find('"')? + i;
    Some(&tag[i..j])
}

/// Reads the bytes of a file written by this crate; `path` names it in errors.
pub fn read_bytes(bytes: &[u8], path: &Path) -> Result<Piece, VtkError> {
    let bad = |message: String| VtkError::Malformed { path: path.to_path_buf(), message };
    let marker = b"<AppendedData encoding=\"raw\">";
    let at = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .ok_or_else(|| bad("no <AppendedData encoding=\"raw\"> block (not a file of aggpack's writer)".into()))?;
    let head = std::str::from_utf8(&bytes[..at]).map_err(|_| bad("the XML header is not UTF-8".into()))?;
    let underscore = bytes[at..]
        .iter()
        .position(|&b| b == b'_')
        .ok_or_else(|| bad("the appended block has no '_' start mark".into()))?;
    let data = &bytes[at + underscore + 1..];
    if !head.contains("header_type=\"UInt64\"") || !head.contains("byte_order=\"LittleEndian\"") {
        return Err(bad("only little-endian files with UInt64 block headers are read".into()));
    }
    let kind = ["UnstructuredGrid", "PolyData"]
        .into_iter()
        .find(|k| head.contains(&format!("type=\"{k}\"")))
        .ok_or_else(|| bad("the VTKFile type is neither UnstructuredGrid nor PolyData".into()))?
        .to_string();
    let mut section = String::new();
    let mut arrays = Vec::new();
    for raw in head.split('<').skip(1) {
        let tag = raw.split('>').next().unwrap_or("").trim();
        let name = tag.split_whitespace().next().unwrap_or("");
        match name {
            "Points" | "Cells" | "Verts" | "Lines" | "Strips" | "Polys" | "PointData" | "CellData" => {
                section = name.to_string()
            }
            "DataArray" => {
                let get = |k: &str| attr(tag, k).ok_or_else(|| bad(format!("DataArray without {k}: <{tag}>")));
                let offset: usize =
                    get("offset")?.parse().map_err(|_| bad(format!("DataArray offset is not a number: <{tag}>")))?;
                let components: usize = get("NumberOfComponents")?
                    .parse()
                    .map_err(|_| bad(format!("NumberOfComponents is not a number: <{tag}>")))?;
                let size = data.get(offset..offset + 8).ok_or_else(|| {
                    bad(format!("array {} at offset {offset} is past the end", get("Name").unwrap_or("?")))
                })?;
                let len = u64::from_le_bytes(size.try_into().unwrap()) as usize;
                let start = offset + 8;
                let body = data.get(start..start.saturating_add(len)).ok_or_else(|| {
                    bad(format!(
                        "array {} needs {len} bytes at offset {start}, the block holds {}",
                        get("Name").unwrap_or("?"),
                        data.len()
                    ))
                })?;
                arrays.push(Array {
                    section: section.clone(),
                    name: get("Name")?.to_string(),
                    type_name: get("type")?.to_string(),
                    components,
                    bytes: body.to_vec(),
                });
            }
            _ => {}
        }
    }
    let pts = arrays
        .iter()
        .find(|a| a.section == "Points")
        .and_then(Array::f64s)
        .ok_or_else(|| bad("no Float64 or Float32 Points array".into()))?;
    if pts.len() % 3 != 0 {
        return Err(bad(format!("the Points array holds {} numbers, not a multiple of 3", pts.len())));
    }
    let points = pts.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    Ok(Piece { kind, points, arrays })
}
