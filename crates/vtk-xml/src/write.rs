//! The writers: one XML header, then every array as a `UInt64` byte count and its little-endian bytes.

use crate::{VtkError, VTK_LINE, VTK_POLYGON, VTK_POLY_LINE, VTK_TRIANGLE, VTK_VERTEX};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The numbers of one field.
#[derive(Debug, Clone, Copy)]
pub enum Values<'a> {
    /// `Float64`.
    F64(&'a [f64]),
    /// `Float32`.
    F32(&'a [f32]),
    /// `Int64`.
    I64(&'a [i64]),
    /// `Int32`.
    I32(&'a [i32]),
    /// `UInt8`.
    U8(&'a [u8]),
}

impl Values<'_> {
    fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::F32(v) => v.len(),
            Values::I64(v) => v.len(),
            Values::I32(v) => v.len(),
            Values::U8(v) => v.len(),
        }
    }
    fn type_name(&self) -> &'static str {
        match self {
            Values::F64(_) => "Float64",
            Values::F32(_) => "Float32",
            Values::I64(_) => "Int64",
            Values::I32(_) => "Int32",
            Values::U8(_) => "UInt8",
        }
    }
    fn byte_len(&self) -> usize {
        match self {
            Values::F64(v) => 8 * v.len(),
            Values::F32(v) => 4 * v.len(),
            Values::I64(v) => 8 * v.len(),
            Values::I32(v) => 4 * v.len(),
            Values::U8(v) => v.len(),
        }
    }
    fn append_to(&self, out: &mut Vec<u8>) {
        match self {
            Values::F64(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Values::F32(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Values::I64(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Values::I32(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Values::U8(v) => out.extend_from_slice(v),
        }
    }
}

/// A named field of point or cell data: `components` numbers per point (or cell), point after point.
#[derive(Debug, Clone, Copy)]
pub struct Field<'a> {
    /// Name shown in ParaView (`radius_m`, `velocity_m_s`, ...).
    pub name: &'a str,
    /// Numbers per point or cell (1 scalar, 3 vector).
    pub components: usize,
    /// The numbers.
    pub values: Values<'a>,
}

impl<'a> Field<'a> {
    /// A scalar `f64` field.
    pub fn scalar(name: &'a str, values: &'a [f64]) -> Self {
        Field { name, components: 1, values: Values::F64(values) }
    }
    /// A vector field of `[x, y, z]` rows.
    pub fn vector(name: &'a str, values: &'a [[f64; 3]]) -> Self {
        Field { name, components: 3, values: Values::F64(values.as_flattened()) }
    }
}

/// Cells as VTK stores them: the point indices of every cell one after another, and the end of each cell in
/// that list (`offsets[k]` is one past the last index of cell k).
#[derive(Debug, Clone, Copy)]
pub struct Cells<'a> {
    /// Point indices.
    pub connectivity: &'a [i64],
    /// One past the end of each cell.
    pub offsets: &'a [i64],
}

impl Cells<'_> {
    fn check(&self, what: &str, n_points: usize) -> Result<(), VtkError> {
        let bad = |message: String| Err(VtkError::Shape { what: what.to_string(), message });
        let mut start = 0i64;
        for (k, &end) in self.offsets.iter().enumerate() {
            if end <= start || end as usize > self.connectivity.len() {
                return bad(format!("offset {k} = {end} after {start}, with {} indices", self.connectivity.len()));
            }
            start = end;
        }
        if start as usize != self.connectivity.len() {
            return bad(format!("the offsets end at {start}, the connectivity holds {}", self.connectivity.len()));
        }
        if let Some((k, &i)) = self.connectivity.iter().enumerate().find(|(_, &i)| i < 0 || i as usize >= n_points) {
            return bad(format!("index {k} = {i} is outside the {n_points} points"));
        }
        Ok(())
    }
    fn sizes(&self) -> impl Iterator<Item = i64> + '_ {
        let mut start = 0;
        self.offsets.iter().map(move |&e| {
            let s = e - start;
            start = e;
            s
        })
    }
}

/// What the points form.
#[derive(Debug, Clone, Copy)]
pub enum Topology<'a> {
    /// Every point is a vertex cell (particles).
    Vertices,
    /// Lines or polylines through the points (contacts, chains).
    Lines(Cells<'a>),
    /// Polygons (walls, meshes, Voronoi faces).
    Polygons(Cells<'a>),
}

impl Topology<'_> {
    fn n_cells(&self, n_points: usize) -> usize {
        match self {
            Topology::Vertices => n_points,
            Topology::Lines(c) | Topology::Polygons(c) => c.offsets.len(),
        }
    }
}

/// The document being assembled: header text, appended bytes.
struct Doc {
    head: String,
    body: Vec<u8>,
}

impl Doc {
    fn new(kind: &str, capacity: usize) -> Self {
        let mut head = String::with_capacity(4096);
        head.push_str("<?xml version=\"1.0\"?>\n");
        let _ = writeln!(
            head,
            "<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
        );
        let _ = writeln!(head, "  <{kind}>");
        Doc { head, body: Vec::with_capacity(capacity) }
    }
    fn array(&mut self, name: &str, components: usize, values: Values) {
        let _ = writeln!(
            self.head,
            "        <DataArray type=\"{}\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"appended\" \
             offset=\"{}\"/>",
            values.type_name(),
            self.body.len()
        );
        self.body.extend_from_slice(&(values.byte_len() as u64).to_le_bytes());
        values.append_to(&mut self.body);
    }
    /// An `Int64` array from an iterator of `len` values (no intermediate vector).
    fn array_i64(&mut self, name: &str, len: usize, values: impl Iterator<Item = i64>) {
        let _ = writeln!(
            self.head,
            "        <DataArray type=\"Int64\" Name=\"{name}\" NumberOfComponents=\"1\" format=\"appended\" \
             offset=\"{}\"/>",
            self.body.len()
        );
        self.body.extend_from_slice(&(8 * len as u64).to_le_bytes());
        values.for_each(|v| self.body.extend_from_slice(&v.to_le_bytes()));
    }
    fn array_u8(&mut self, name: &str, len: usize, values: impl Iterator<Item = u8>) {
        let _ = writeln!(
            self.head,
            "        <DataArray type=\"UInt8\" Name=\"{name}\" NumberOfComponents=\"1\" format=\"appended\" \
             offset=\"{}\"/>",
            self.body.len()
        );
        self.body.extend_from_slice(&(len as u64).to_le_bytes());
        self.body.extend(values);
    }
    fn open(&mut self, tag: &str) {
        let _ = writeln!(self.head, "      <{tag}>");
    }
    fn close(&mut self, tag: &str) {
        let _ = writeln!(self.head, "      </{tag}>");
    }
    fn fields(&mut self, tag: &str, fields: &[Field]) {
        self.open(tag);
        for f in fields {
            self.array(f.name, f.components, f.values);
        }
        self.close(tag);
    }
    /// Closes the document and writes it to `w`; returns the bytes written.
    fn finish_to(mut self, kind: &str, w: &mut dyn std::io::Write) -> std::io::Result<u64> {
        self.head.push_str("    </Piece>\n");
        let _ = writeln!(self.head, "  </{kind}>");
        self.head.push_str("  <AppendedData encoding=\"raw\">\n   _");
        let tail = b"\n  </AppendedData>\n</VTKFile>\n";
        w.write_all(self.head.as_bytes())?;
        w.write_all(&self.body)?;
        w.write_all(tail)?;
        w.flush()?;
        Ok((self.head.len() + self.body.len() + tail.len()) as u64)
    }
    /// Closes the document and writes it to the file `path` (creating its folder).
    fn finish(self, kind: &str, path: &Path) -> Result<u64, VtkError> {
        let io = |source| VtkError::Io { path: path.to_path_buf(), source };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let mut f = std::fs::File::create(path).map_err(io)?;
        self.finish_to(kind, &mut f).map_err(io)
    }
}

fn check_fields(fields: &[Field], n: usize, of: &str) -> Result<usize, VtkError> {
    let mut bytes = 0;
    for f in fields {
        if f.components == 0 || f.values.len() != f.components * n {
            return Err(VtkError::Shape {
                what: f.name.to_string(),
                message: format!(
                    "{} values, expected {} components for each of {n} {of}",
                    f.values.len(),
                    f.components
                ),
            });
        }
        if f.name.is_empty() || f.name.contains(['"', '<', '>', '&']) {
            return Err(VtkError::Shape {
                what: f.name.to_string(),
                message: "a field name must be non-empty, without quotes, angle brackets or ampersands".into(),
            });
        }
        bytes += 8 + f.values.byte_len();
    }
    Ok(bytes)
}

fn check_topology(t: &Topology, n_points: usize) -> Result<(), VtkError> {
    match t {
        Topology::Vertices => Ok(()),
        Topology::Lines(c) => c.check("lines", n_points),
        Topology::Polygons(c) => c.check("polygons", n_points),
    }
}

/// Writes an unstructured grid (`.vtu`): the points, the cells of `topology` and their data. Returns the bytes
/// written.
pub fn write_vtu(
    path: &Path,
    points: &[[f64; 3]],
    topology: Topology,
    point_data: &[Field],
    cell_data: &[Field],
) -> Result<u64, VtkError> {
    vtu_doc(points, topology, point_data, cell_data)?.finish("UnstructuredGrid", path)
}

/// Writes the unstructured grid of [`write_vtu`] to `w` (a buffer, stdout, a temporary file); returns the bytes
/// written.
pub fn write_vtu_to(
    w: &mut dyn std::io::Write,
    points: &[[f64; 3]],
    topology: Topology,
    point_data: &[Field],
    cell_data: &[Field],
) -> Result<u64, VtkError> {
    vtu_doc(points, topology, point_data, cell_data)?.finish_to("UnstructuredGrid", w).map_err(VtkError::Write)
}

fn vtu_doc(
    points: &[[f64; 3]],
    topology: Topology,
    point_data: &[Field],
    cell_data: &[Field],
) -> Result<Doc, VtkError> {
    let n = points.len();
    check_topology(&topology, n)?;
    let nc = topology.n_cells(n);
    let data = check_fields(point_data, n, "points")? + check_fields(cell_data, nc, "cells")?;
    let conn_len = match topology {
        Topology::Vertices => n,
        Topology::Lines(c) | Topology::Polygons(c) => c.connectivity.len(),
    };
    let mut d = Doc::new("UnstructuredGrid", 64 + 24 * n + data + 8 * conn_len + 17 * nc);
    let _ = writeln!(d.head, "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{nc}\">");
    d.open("Points");
    d.array("Points", 3, Values::F64(points.as_flattened()));
    d.close("Points");
    d.open("Cells");
    match topology {
        Topology::Vertices => {
            d.array_i64("connectivity", n, 0..n as i64);
            d.array_i64("offsets", n, 1..=n as i64);
            d.array_u8("types", n, std::iter::repeat_n(VTK_VERTEX, n));
        }
        Topology::Lines(c) => {
            d.array("connectivity", 1, Values::I64(c.connectivity));
            d.array("offsets", 1, Values::I64(c.offsets));
            d.array_u8("types", nc, c.sizes().map(|s| if s == 2 { VTK_LINE } else { VTK_POLY_LINE }));
        }
        Topology::Polygons(c) => {
            d.array("connectivity", 1, Values::I64(c.connectivity));
            d.array("offsets", 1, Values::I64(c.offsets));
            d.array_u8("types", nc, c.sizes().map(|s| if s == 3 { VTK_TRIANGLE } else { VTK_POLYGON }));
        }
    }
    d.close("Cells");
    d.fields("PointData", point_data);
    d.fields("CellData", cell_data);
    Ok(d)
}

/// Writes polydata (`.vtp`): the points as vertices, lines or polygons, with their data. Returns the bytes
/// written.
pub fn write_vtp(
    path: &Path,
    points: &[[f64; 3]],
    topology: Topology,
    point_data: &[Field],
    cell_data: &[Field],
) -> Result<u64, VtkError> {
    vtp_doc(points, topology, point_data, cell_data)?.finish("PolyData", path)
}

/// Writes the polydata of [`write_vtp`] to `w` (a buffer, stdout, a temporary file); returns the bytes written.
pub fn write_vtp_to(
    w: &mut dyn std::io::Write,
    points: &[[f64; 3]],
    topology: Topology,
    point_data: &[Field],
    cell_data: &[Field],
) -> Result<u64, VtkError> {
    vtp_doc(points, topology, point_data, cell_data)?.finish_to("PolyData", w).map_err(VtkError::Write)
}

fn vtp_doc(
    points: &[[f64; 3]],
    topology: Topology,
    point_data: &[Field],
    cell_data: &[Field],
) -> Result<Doc, VtkError> {
    let n = points.len();
    check_topology(&topology, n)?;
    let nc = topology.n_cells(n);
    let data = check_fields(point_data, n, "points")? + check_fields(cell_data, nc, "cells")?;
    let mut d = Doc::new("PolyData", 64 + 40 * n + data);
    let (nv, nl, np) = match topology {
        Topology::Vertices => (n, 0, 0),
        Topology::Lines(c) => (0, c.offsets.len(), 0),
        Topology::Polygons(c) => (0, 0, c.offsets.len()),
    };
    let _ = writeln!(
        d.head,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{nv}\" NumberOfLines=\"{nl}\" NumberOfStrips=\"0\" \
         NumberOfPolys=\"{np}\">"
    );
    d.open("Points");
    d.array("Points", 3, Values::F64(points.as_flattened()));
    d.close("Points");
    match topology {
        Topology::Vertices => {
            d.open("Verts");
            d.array_i64("connectivity", n, 0..n as i64);
            d.array_i64("offsets", n, 1..=n as i64);
            d.close("Verts");
        }
        Topology::Lines(c) | Topology::Polygons(c) => {
            let tag = if matches!(topology, Topology::Lines(_)) { "Lines" } else { "Polys" };
            d.open(tag);
            d.array("connectivity", 1, Values::I64(c.connectivity));
            d.array("offsets", 1, Values::I64(c.offsets));
            d.close(tag);
        }
    }
    d.fields("PointData", point_data);
    d.fields("CellData", cell_data);
    Ok(d)
}

/// A `.pvd` collection: files at times, one time series in ParaView.
#[derive(Debug, Clone, Default)]
pub struct Pvd {
    entries: Vec<(f64, u32, PathBuf)>,
}

impl Pvd {
    /// An empty collection.
    pub fn new() -> Self {
        Self::default()
    }
    /// Adds `file` (relative to the `.pvd` file) at time `time_s` as part `part` (files of one time with
    /// different parts, such as particles and walls, are shown together).
    pub fn push(&mut self, time_s: f64, part: u32, file: impl Into<PathBuf>) {
        self.entries.push((time_s, part, file.into()));
    }
    /// The entries: time (s), part, file.
    pub fn entries(&self) -> &[(f64, u32, PathBuf)] {
        &self.entries
    }
    /// The collection's XML.
    pub fn text(&self) -> String {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  \
             <Collection>\n",
        );
        for (t, part, f) in &self.entries {
            let _ = writeln!(
                s,
                "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"{part}\" file=\"{}\"/>",
                f.display().to_string().replace('&', "&amp;").replace('"', "&quot;")
            );
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        s
    }
    /// Writes the collection to `path` (rewritten whole: call it after each `push` to keep a running series
    /// readable).
    pub fn write(&self, path: &Path) -> Result<(), VtkError> {
        std::fs::write(path, self.text()).map_err(|source| VtkError::Io { path: path.to_path_buf(), source })
    }
}
