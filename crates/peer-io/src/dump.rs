//! The peers' text dumps: `dump custom` (`ITEM: ATOMS` columns) and `dump local` (`ITEM: ENTRIES` columns),
//! as LIGGGHTS and LAMMPS write them, frame after frame. A cut or malformed file is refused naming its line.

use crate::PeerError;
use dem_core::math::V3;
use std::path::Path;

/// What a frame lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameKind {
    /// `ITEM: NUMBER OF ATOMS` / `ITEM: ATOMS ...`.
    Atoms,
    /// `ITEM: NUMBER OF ENTRIES` / `ITEM: ENTRIES ...` (pair contacts).
    Entries,
}

/// One frame of a dump: its step, box, column names and rows of numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The step (`ITEM: TIMESTEP`).
    pub timestep: u64,
    /// Atoms or local entries.
    pub kind: FrameKind,
    /// Box bounds per axis (m).
    pub box_m: [[f64; 2]; 3],
    /// Column names.
    pub columns: Vec<String>,
    /// The rows, `columns.len()` numbers each, one after another.
    pub values: Vec<f64>,
    /// Line of the frame's `ITEM: TIMESTEP` (from 1).
    pub line: usize,
}

impl Frame {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        if self.columns.is_empty() {
            0
        } else {
            self.values.len() / self.columns.len()
        }
    }
    /// Index of the column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
    /// Row `r`.
    pub fn row(&self, r: usize) -> &[f64] {
        let n = self.columns.len();
        &self.values[r * n..(r + 1) * n]
    }
}

struct Lines<'a> {
    it: std::iter::Enumerate<std::str::Lines<'a>>,
    path: &'a str,
    last: usize,
}

impl<'a> Lines<'a> {
    fn err(&self, line: usize, message: String) -> PeerError {
        PeerError::Dump { path: self.path.to_string(), line, message }
    }
    /// The next line, or an error naming what was expected.
    fn next(&mut self, expected: &str) -> Result<(usize, &'a str), PeerError> {
        match self.it.next() {
            Some((i, l)) => {
                self.last = i + 1;
                Ok((i + 1, l.trim_end()))
            }
            None => Err(self.err(self.last + 1, format!("the file ends where {expected} was expected (cut short?)"))),
        }
    }
    fn item(&mut self, name: &str) -> Result<(usize, &'a str), PeerError> {
        let (n, l) = self.next(&format!("ITEM: {name}"))?;
        let rest = l
            .strip_prefix("ITEM: ")
            .and_then(|r| r.strip_prefix(name))
            .ok_or_else(|| self.err(n, format!("expected \"ITEM: {name}\", found {l:?}")))?;
        Ok((n, rest))
    }
    fn count(&mut self, what: &str) -> Result<u64, PeerError> {
        let (n, l) = self.next(what)?;
        l.trim().parse().map_err(|_| self.err(n, format!("{what} is not a whole number: {l:?}")))
    }
}

/// Reads and parses a dump file.
pub fn read_dump(path: &Path) -> Result<Vec<Frame>, PeerError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| PeerError::Io { path: path.display().to_string(), source })?;
    parse_dump(&text, &path.display().to_string())
}

/// Parses dump text; `path` names it in errors. Frames hold at most `MAX_ROWS` rows (a corrupt count is
/// refused before anything is allocated for it).
pub fn parse_dump(text: &str, path: &str) -> Result<Vec<Frame>, PeerError> {
    let mut ls = Lines { it: text.lines().enumerate(), path, last: 0 };
    let mut frames = Vec::new();
    loop {
        // Skip blank lines between frames; stop at the end.
        let (first, l) = loop {
            match ls.it.next() {
                None => return finish(frames, &ls),
                Some((i, l)) if l.trim().is_empty() => ls.last = i + 1,
                Some((i, l)) => {
                    ls.last = i + 1;
                    break (i + 1, l.trim_end());
                }
            }
        };
        if l != "ITEM: TIMESTEP" {
            return Err(ls.err(first, format!("expected \"ITEM: TIMESTEP\", found {l:?}")));
        }
        let timestep = ls.count("the step")?;
        let (n, l) = ls.next("ITEM: NUMBER OF ATOMS or ENTRIES")?;
        let kind = match l {
            "ITEM: NUMBER OF ATOMS" => FrameKind::Atoms,
            "ITEM: NUMBER OF ENTRIES" => FrameKind::Entries,
            other => {
                return Err(ls.err(n, format!("expected \"ITEM: NUMBER OF ATOMS\" or \"ENTRIES\", found {other:?}")))
            }
        };
        let rows = ls.count("the number of rows")?;
        if rows > MAX_ROWS {
            return Err(ls.err(ls.last, format!("{rows} rows exceed the {MAX_ROWS} a frame may hold")));
        }
        ls.item("BOX BOUNDS")?;
        let mut box_m = [[0.0; 2]; 3];
        for (c, b) in box_m.iter_mut().enumerate() {
            let (n, l) = ls.next("a box bound line")?;
            let v: Vec<f64> =
                l.split_whitespace().map(str::parse).collect::<Result<_, _>>().map_err(|_| {
                    ls.err(n, format!("box bound of axis {} is not numbers: {l:?}", ["x", "y", "z"][c]))
                })?;
            if v.len() < 2 {
                return Err(ls.err(n, format!("box bound needs lo and hi, found {l:?}")));
            }
            *b = [v[0], v[1]];
        }
        let (header_line, cols) = ls.item(match kind {
            FrameKind::Atoms => "ATOMS",
            FrameKind::Entries => "ENTRIES",
        })?;
        let columns: Vec<String> = cols.split_whitespace().map(str::to_string).collect();
        if columns.is_empty() {
            return Err(ls.err(header_line, "the frame names no columns".into()));
        }
        let nc = columns.len();
        let mut values = Vec::with_capacity(rows as usize * nc);
        for r in 0..rows {
            let (n, l) = ls.next(&format!("row {} of {rows} of the frame at step {timestep} (line {first})", r + 1))?;
            let before = values.len();
            for (k, w) in l.split_whitespace().enumerate() {
                let x: f64 = w.parse().map_err(|_| {
                    ls.err(
                        n,
                        format!("column {} ({}) = {w:?} is not a number", k + 1, columns.get(k).map_or("?", |s| s)),
                    )
                })?;
                values.push(x);
            }
            if values.len() - before != nc {
                return Err(ls.err(n, format!("{} numbers, the frame has {nc} columns", values.len() - before)));
            }
        }
        frames.push(Frame { timestep, kind, box_m, columns, values, line: first });
    }
}

fn finish(frames: Vec<Frame>, ls: &Lines) -> Result<Vec<Frame>, PeerError> {
    if frames.is_empty() {
        return Err(ls.err(ls.last.max(1), "no frame in the file (not a LIGGGHTS/LAMMPS text dump?)".into()));
    }
    Ok(frames)
}

/// Most rows a frame may hold.
pub const MAX_ROWS: u64 = 1 << 31;

/// The atoms of a frame, sorted by id.
#[derive(Debug, Clone, PartialEq)]
pub struct Atoms {
    /// Step.
    pub timestep: u64,
    /// Atom ids.
    pub id: Vec<u64>,
    /// Atom types (1 if the dump has no `type` column).
    pub type_id: Vec<u32>,
    /// Centres (m).
    pub pos_m: Vec<V3>,
    /// Radii (m).
    pub radius_m: Vec<f64>,
    /// Total forces (N), if dumped.
    pub force_n: Option<Vec<V3>>,
}

impl Atoms {
    /// The atoms of an `ATOMS` frame: needs `id`, `x`, `y`, `z`, `radius` columns.
    pub fn from_frame(f: &Frame, path: &str) -> Result<Self, PeerError> {
        let bad = |message: String| PeerError::Dump { path: path.to_string(), line: f.line, message };
        if f.kind != FrameKind::Atoms {
            return Err(bad(format!("the frame at step {} lists pair entries, not atoms", f.timestep)));
        }
        let col = |n: &str| f.column(n).ok_or_else(|| bad(format!("the frame has no {n:?} column ({:?})", f.columns)));
        let (ci, cx, cy, cz, cr) = (col("id")?, col("x")?, col("y")?, col("z")?, col("radius")?);
        let ct = f.column("type");
        let cf = match (f.column("fx"), f.column("fy"), f.column("fz")) {
            (Some(a), Some(b), Some(c)) => Some([a, b, c]),
            _ => None,
        };
        let mut order: Vec<usize> = (0..f.rows()).collect();
        order.sort_by(|&a, &b| f.row(a)[ci].total_cmp(&f.row(b)[ci]));
        let mut out = Atoms {
            timestep: f.timestep,
            id: Vec::with_capacity(order.len()),
            type_id: Vec::with_capacity(order.len()),
            pos_m: Vec::with_capacity(order.len()),
            radius_m: Vec::with_capacity(order.len()),
            force_n: cf.map(|_| Vec::with_capacity(order.len())),
        };
        for r in order {
            let row = f.row(r);
            let id = row[ci];
            if !(id >= 1.0 && id.fract() == 0.0) {
                return Err(bad(format!("atom id {id} is not a positive whole number")));
            }
            if out.id.last() == Some(&(id as u64)) {
                return Err(bad(format!("atom id {id} appears twice in the frame at step {}", f.timestep)));
            }
            let r_m = row[cr];
            if !(r_m.is_finite() && r_m > 0.0) {
                return Err(bad(format!("atom {id}: radius = {r_m} must be > 0")));
            }
            out.id.push(id as u64);
            out.type_id.push(ct.map_or(1, |c| row[c] as u32));
            out.pos_m.push([row[cx], row[cy], row[cz]]);
            out.radius_m.push(r_m);
            if let (Some(v), Some([a, b, c])) = (out.force_n.as_mut(), cf) {
                v.push([row[a], row[b], row[c]]);
            }
        }
        Ok(out)
    }

    /// The index of atom `id`.
    pub fn index_of(&self, id: u64) -> Option<usize> {
        self.id.binary_search(&id).ok()
    }
}

/// One pair contact of a local frame: the two atom ids and the total contact force on the first (N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairContact {
    /// First atom id.
    pub id_i: u64,
    /// Second atom id.
    pub id_j: u64,
    /// Total (normal + tangential) contact force on the first atom (N).
    pub force_on_i_n: V3,
}

/// The pair contacts of an `ENTRIES` frame written by an exported deck: LIGGGHTS's twelve columns of
/// `compute pair/gran/local pos id force` (x_i, x_j, id_i, id_j, periodic flag, force on i) or LAMMPS's nine of
/// `property/local patom1 patom2` and `pair/local dist fx fy fz p1 p2 p3` (ids, distance, central force and
/// tangential force on i). LAMMPS lists every neighbour pair within the cut-off: rows with no force are
/// pairs not in touch and are left out.
pub fn pair_contacts(f: &Frame, path: &str) -> Result<Vec<PairContact>, PeerError> {
    let bad = |message: String| PeerError::Dump { path: path.to_string(), line: f.line, message };
    if f.kind != FrameKind::Entries {
        return Err(bad(format!("the frame at step {} lists atoms, not pair entries", f.timestep)));
    }
    let id = |x: f64| -> Result<u64, PeerError> {
        if x >= 1.0 && x.fract() == 0.0 {
            Ok(x as u64)
        } else {
            Err(bad(format!("atom id {x} in a pair entry is not a positive whole number")))
        }
    };
    let mut out = Vec::with_capacity(f.rows());
    match f.columns.len() {
        12 => {
            for r in 0..f.rows() {
                let v = f.row(r);
                out.push(PairContact { id_i: id(v[6])?, id_j: id(v[7])?, force_on_i_n: [v[9], v[10], v[11]] });
            }
        }
        9 => {
            for r in 0..f.rows() {
                let v = f.row(r);
                let force = [v[3] + v[6], v[4] + v[7], v[5] + v[8]];
                if force.iter().all(|&c| c == 0.0) {
                    continue;
                }
                out.push(PairContact { id_i: id(v[0])?, id_j: id(v[1])?, force_on_i_n: force });
            }
        }
        n => {
            return Err(bad(format!(
                "{n} columns {:?}: expected the 12 of LIGGGHTS's pair/gran/local pos id force or the 9 of an exported \
                 LAMMPS deck",
                f.columns
            )))
        }
    }
    Ok(out)
}

/// A sphere list as YADE's `yade.export.text` / `textExt(format="x_y_z_r")` writes it (and as aggpack's cloud
/// files hold it): one sphere per line, `x y z r` in metres and any further columns ignored (textExt's
/// attributes), `#` lines comments. The spheres get ids 1, 2, ... in file order and step 0. A line with fewer
/// than four numbers, a word that is not a number or a radius not > 0 is refused naming its line.
pub fn parse_xyzr(text: &str, path: &str) -> Result<Atoms, PeerError> {
    let err = |line: usize, message: String| PeerError::Dump { path: path.to_string(), line, message };
    let mut out = Atoms { timestep: 0, id: vec![], type_id: vec![], pos_m: vec![], radius_m: vec![], force_n: None };
    for (i, raw) in text.lines().enumerate() {
        let l = raw.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let mut v = [0.0f64; 4];
        let mut words = l.split_whitespace();
        for (k, name) in ["x", "y", "z", "r"].iter().enumerate() {
            let w = words.next().ok_or_else(|| err(i + 1, format!("{k} numbers, expected x y z r: {l:?}")))?;
            v[k] = w.parse().map_err(|_| err(i + 1, format!("{name} = {w:?} is not a number")))?;
            if !v[k].is_finite() {
                return Err(err(i + 1, format!("{name} = {w} is not finite")));
            }
        }
        if v[3] <= 0.0 {
            return Err(err(i + 1, format!("r = {} must be > 0", v[3])));
        }
        out.id.push(out.id.len() as u64 + 1);
        out.type_id.push(1);
        out.pos_m.push([v[0], v[1], v[2]]);
        out.radius_m.push(v[3]);
    }
    if out.id.is_empty() {
        return Err(err(text.lines().count().max(1), "no sphere in the file".into()));
    }
    Ok(out)
}

/// Whether `text` is a LIGGGHTS/LAMMPS dump (its first line that is not blank is `ITEM: TIMESTEP`) rather than
/// an `x y z r` sphere list.
pub fn is_peer_dump(text: &str) -> bool {
    text.lines().map(str::trim).find(|l| !l.is_empty()).is_some_and(|l| l == "ITEM: TIMESTEP")
}
