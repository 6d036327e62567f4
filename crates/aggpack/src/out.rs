//! Writing results: stdout whose write errors are reported (a full disk, `> /dev/full`) instead of
//! panicking in `println!`, JSON documents checked for non-finite numbers before they are printed, and
//! the guard itself ([`check_finite`]), which every command runs on its report in text mode too.

use anyhow::{bail, Result};
use serde::ser::{self, Serialize};
use std::fmt;
use std::io::Write as _;

/// `println!` that returns the write error (use in a function returning `anyhow::Result`).
macro_rules! outln {
    () => { $crate::out::text("\n")? };
    ($($t:tt)*) => { $crate::out::text(&format!("{}\n", format_args!($($t)*)))? };
}

/// `print!` that returns the write error (use in a function returning `anyhow::Result`).
macro_rules! out {
    ($($t:tt)*) => { $crate::out::text(&format!($($t)*))? };
}

/// The error of a failed write to stdout, naming it.
pub fn stdout_error(e: std::io::Error) -> anyhow::Error {
    anyhow::anyhow!("writing the output to stdout: {e}")
}

/// Writes text to stdout (and flushes it, so a full disk is noticed here, not at exit).
pub fn text(s: &str) -> Result<()> {
    let mut o = std::io::stdout().lock();
    o.write_all(s.as_bytes()).map_err(stdout_error)?;
    o.flush().map_err(stdout_error)
}

/// Prints `v` as pretty JSON on stdout, after [`check_finite`].
pub fn json<T: Serialize + ?Sized>(v: &T) -> Result<()> {
    check_finite(v)?;
    let mut s = serde_json::to_string_pretty(v)?;
    s.push('\n');
    text(&s)
}

/// Prints `v` as one line of JSON on stdout, after [`check_finite`].
pub fn json_line<T: Serialize + ?Sized>(v: &T) -> Result<()> {
    check_finite(v)?;
    let mut s = serde_json::to_string(v)?;
    s.push('\n');
    text(&s)
}

/// Refuses a report holding a NaN or infinite number, naming its key (`cells[3].volume`): such a
/// number comes from an input beyond the range the computation can represent, and would print as a
/// result (`NaN %`) or as a JSON `null` that reads as "not applicable".
pub fn check_finite<T: Serialize + ?Sized>(v: &T) -> Result<()> {
    let mut c = Checker { path: String::new(), marks: Vec::new(), index: Vec::new(), key: None };
    match v.serialize(&mut c) {
        Ok(()) => Ok(()),
        Err(Found::NonFinite { path, value }) => bail!(
            "the result `{path}` is {value}: an input is beyond the range this computation can represent \
             (a value too large or too small); no result is printed"
        ),
        Err(Found::Other(m)) => bail!("checking the result: {m}"),
    }
}

#[derive(Debug)]
enum Found {
    NonFinite { path: String, value: f64 },
    Other(String),
}

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Found::NonFinite { path, value } => write!(f, "{path}: {value}"),
            Found::Other(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for Found {}

impl ser::Error for Found {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Found::Other(msg.to_string())
    }
}

/// Walks a serialisable value, keeping the path of the current key.
struct Checker {
    path: String,
    /// Lengths of `path` to return to.
    marks: Vec<usize>,
    /// Element counters of the open sequences.
    index: Vec<usize>,
    /// The pending key of a map entry.
    key: Option<String>,
}

impl Checker {
    fn push(&mut self, part: &str, is_index: bool) {
        self.marks.push(self.path.len());
        if !is_index && !self.path.is_empty() {
            self.path.push('.');
        }
        self.path.push_str(part);
    }
    fn pop(&mut self) {
        let m = self.marks.pop().unwrap_or(0);
        self.path.truncate(m);
    }
    fn float(&self, v: f64) -> Result<(), Found> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(Found::NonFinite {
                path: if self.path.is_empty() { "value".into() } else { self.path.clone() },
                value: v,
            })
        }
    }
    fn element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        let i = self.index.last().copied().unwrap_or(0);
        self.push(&format!("[{i}]"), true);
        let r = v.serialize(&mut *self);
        self.pop();
        if let Some(last) = self.index.last_mut() {
            *last += 1;
        }
        r
    }
    fn field<T: Serialize + ?Sized>(&mut self, key: &str, v: &T) -> Result<(), Found> {
        self.push(key, false);
        let r = v.serialize(&mut *self);
        self.pop();
        r
    }
}

macro_rules! ok_scalars {
    ($($name:ident: $t:ty),*) => { $(fn $name(self, _v: $t) -> Result<(), Found> { Ok(()) })* };
}

impl ser::Serializer for &mut Checker {
    type Ok = ();
    type Error = Found;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = Self;
    type SerializeMap = Self;
    type SerializeStruct = Self;
    type SerializeStructVariant = Self;

    ok_scalars!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32, serialize_i64: i64,
        serialize_u8: u8, serialize_u16: u16, serialize_u32: u32, serialize_u64: u64, serialize_char: char,
        serialize_str: &str, serialize_bytes: &[u8]);

    fn serialize_f32(self, v: f32) -> Result<(), Found> {
        self.float(v as f64)
    }
    fn serialize_f64(self, v: f64) -> Result<(), Found> {
        self.float(v)
    }
    fn serialize_none(self) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<(), Found> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, v: &T) -> Result<(), Found> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<(), Found> {
        self.field(variant, v)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self, Found> {
        self.index.push(0);
        Ok(self)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self, Found> {
        self.index.push(0);
        Ok(self)
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self, Found> {
        self.index.push(0);
        Ok(self)
    }
    fn serialize_tuple_variant(self, _: &'static str, _: u32, v: &'static str, _: usize) -> Result<Self, Found> {
        self.push(v, false);
        self.index.push(0);
        Ok(self)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self, Found> {
        Ok(self)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, Found> {
        Ok(self)
    }
    fn serialize_struct_variant(self, _: &'static str, _: u32, v: &'static str, _: usize) -> Result<Self, Found> {
        self.push(v, false);
        Ok(self)
    }
}

impl ser::SerializeSeq for &mut Checker {
    type Ok = ();
    type Error = Found;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        self.element(v)
    }
    fn end(self) -> Result<(), Found> {
        self.index.pop();
        Ok(())
    }
}

impl ser::SerializeTuple for &mut Checker {
    type Ok = ();
    type Error = Found;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        self.element(v)
    }
    fn end(self) -> Result<(), Found> {
        self.index.pop();
        Ok(())
    }
}

impl ser::SerializeTupleStruct for &mut Checker {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        self.element(v)
    }
    fn end(self) -> Result<(), Found> {
        self.index.pop();
        Ok(())
    }
}

impl ser::SerializeTupleVariant for &mut Checker {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        self.element(v)
    }
    fn end(self) -> Result<(), Found> {
        self.index.pop();
        self.pop();
        Ok(())
    }
}

impl ser::SerializeMap for &mut Checker {
    type Ok = ();
    type Error = Found;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, k: &T) -> Result<(), Found> {
        self.key = Some(match serde_json::to_value(k) {
            Ok(serde_json::Value::String(s)) => s,
            Ok(other) => other.to_string(),
            Err(_) => "?".into(),
        });
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        let k = self.key.take().unwrap_or_else(|| "?".into());
        self.field(&k, v)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeStruct for &mut Checker {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, k: &'static str, v: &T) -> Result<(), Found> {
        self.field(k, v)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeStructVariant for &mut Checker {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, k: &'static str, v: &T) -> Result<(), Found> {
        self.field(k, v)
    }
    fn end(self) -> Result<(), Found> {
        self.pop();
        Ok(())
    }
}

/// `v` as a JSON value, after [`check_finite`] (`serde_json::to_value` would turn NaN into `null`).
pub fn value<T: Serialize + ?Sized>(v: &T) -> Result<serde_json::Value> {
    check_finite(v)?;
    Ok(serde_json::to_value(v)?)
}

/// Writes a 64-bit seed as a decimal string (docs/json.md, rule 6).
pub fn seed_string<S: serde::Serializer>(seed: &u64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&seed.to_string())
}

#[cfg(test)]
mod tests {
    use super::check_finite;

    #[derive(serde::Serialize)]
    struct Cell {
        volume: f64,
        centroid: [f64; 3],
    }

    #[test]
    fn names_the_key_of_a_non_finite_number() {
        let cells =
            vec![Cell { volume: 1.0, centroid: [0.0; 3] }, Cell { volume: 2.0, centroid: [0.0, f64::NAN, 0.0] }];
        let e = check_finite(&serde_json::json!({ "n": 2 })).and(check_finite(&cells)).unwrap_err().to_string();
        assert!(e.contains("`[1].centroid[1]` is NaN"), "{e}");
        let e = check_finite(&std::collections::BTreeMap::from([("gap", f64::INFINITY)])).unwrap_err().to_string();
        assert!(e.contains("`gap` is inf"), "{e}");
        assert!(check_finite(&cells[0]).is_ok());
        assert!(check_finite(&Some(f64::NEG_INFINITY)).is_err());
        assert!(check_finite(&None::<f64>).is_ok());
    }
}
