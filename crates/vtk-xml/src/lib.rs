//! # vtk-xml: the ParaView writer of aggpack
//!
//! One writer for every ParaView output of the workspace: particles, clumps, walls, meshes, Voronoi cells and
//! contact forces, as binary VTK XML files (the "appended raw" encoding with `UInt64` block headers, little
//! endian), which ParaView and VTK read without conversion:
//! - [`write_vtu`]: an unstructured grid (`.vtu`); particles are vertex cells with point data (radius, velocity,
//!   force, clump id, ...), what ParaView's Glyph filter turns into spheres;
//! - [`write_vtp`]: polydata (`.vtp`): vertices, lines (contact force chains) or polygons (walls, meshes, cells);
//! - [`write_vtu_to`], [`write_vtp_to`]: the same files written to any stream (stdout, a temporary file that
//!   is renamed when complete);
//! - [`Pvd`]: a `.pvd` collection that makes a numbered series of files one time series.
//!
//! [`read`] reads the files this crate writes back (the round trip the tests check, and what a user's script
//! can use); it does not read VTK files of other writers.
//!
//! Why binary XML: a legacy ASCII file spends 12-25 bytes per number and a `format!` per value; the appended
//! raw block is 8 bytes per `f64`, written with one copy (`cargo bench -p vtk-xml` writes 1e5 particles both
//! ways and prints the two sizes). Written by hand: the format is a short XML header and byte blocks, and a VTK
//! crate would bring an XML and compression tree for what is 300 lines.

#![warn(missing_docs)]

mod read;
mod write;

pub use read::{read, read_bytes, Array, Piece};
pub use write::{write_vtp, write_vtp_to, write_vtu, write_vtu_to, Cells, Field, Pvd, Topology, Values};

use std::path::PathBuf;

/// VTK cell type of a vertex.
pub const VTK_VERTEX: u8 = 1;
/// VTK cell type of a two-point line.
pub const VTK_LINE: u8 = 3;
/// VTK cell type of a polyline.
pub const VTK_POLY_LINE: u8 = 4;
/// VTK cell type of a triangle.
pub const VTK_TRIANGLE: u8 = 5;
/// VTK cell type of a polygon.
pub const VTK_POLYGON: u8 = 7;

/// What can go wrong writing or reading a VTK XML file.
#[derive(Debug, thiserror::Error)]
pub enum VtkError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Writing to a stream (not a named file) failed.
    #[error("writing the VTK XML output: {0}")]
    Write(std::io::Error),
    /// A field or cell list does not fit the points.
    #[error("{what}: {message}")]
    Shape {
        /// The field or list (its name).
        what: String,
        /// What does not fit.
        message: String,
    },
    /// A file that is not one this crate writes, or is cut short.
    #[error("{path}: {message}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the offset or tag.
        message: String,
    },
}
