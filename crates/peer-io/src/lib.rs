//! # peer-io: aggpack scenes on LIGGGHTS and LAMMPS, and their results back
//!
//! dem-core runs a scene on one machine. A scene too large for one machine runs on LIGGGHTS or LAMMPS with MPI
//! domain decomposition; this crate writes what those engines need and reads what they write:
//! - [`export`]: a DEM scene file ([`dem_core::SceneFile`]) to an input deck and a data file in the peer's own
//!   definitions ([`model`] holds the atom types and the per-type-pair values both decks share; [`liggghts`] and
//!   [`lammps`] render them). What a peer cannot express is refused naming it ([`PeerError::Unsupported`]);
//!   what it expresses differently is stated in the deck's header and in [`Deck::notes`].
//! - [`dump`]: the peers' text dumps (`dump custom` atoms, `dump local` pair contacts) parsed into frames,
//!   a cut or malformed file refused naming its line.
//! - [`compactor`]: a loaded gyratory specimen of `sgc-sim` to LIGGGHTS (mould mesh with the no-spin gyration,
//!   servo ram, ram log) and the peer's run back as the compactor's report.
//! - [`report`]: aggpack's measurements on a frame: packing fraction and coordination in a box, the coarse
//!   coordination CN_c (Eq 3.12), the contact probability of section 3.3.3, the force PDF and its Eq 5.15 fit.
//!
//! ## The laws in the peers' definitions
//! - Hertz-Mindlin (`hertz_mindlin`, `frictionless_hertz`, `hertz_mindlin_rolling`): LIGGGHTS
//!   `model hertz tangential history [rolling_friction cdt]` is dem-core's law term for term (dem-core's
//!   `tests/engine/liggghts_trajectories.rs`); LAMMPS `pair granular hertz` with k_n = 4/3 Y*, Mindlin k_t = 8 G*
//!   and Tsuji damping, whose restitution approximates e (LAMMPS has no LIGGGHTS-form Hertz damping).
//! - Linear spring (`linear_coulomb`, `frictionless_linear`): dem-core's k_n = 2 E R* changes with R*, and the
//!   peers' linear springs take one k_n per pair of atom types, so every (material, radius) of the scene gets
//!   its own atom type and each type pair its exact k_n = 2 E R*, k_t = (k_t/k_n) k_n and dashpots
//!   gamma = 2 |beta| sqrt(k m*) (LIGGGHTS `model hooke/stiffness absolute_damping on`; LAMMPS `hooke` with
//!   `damping mass_velocity`).
//! - Burgers has no counterpart in either peer and is refused.

#![warn(missing_docs)]

pub mod compactor;
pub mod dump;
pub mod export;
pub mod lammps;
pub mod liggghts;
pub mod model;
pub mod report;

pub use dump::{parse_dump, read_dump, Frame};
pub use export::{export_scene, Deck, ExportOptions};

/// A peer DEM engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Peer {
    /// LIGGGHTS-PUBLIC 3.8 (`liggghts`).
    Liggghts,
    /// LAMMPS with the GRANULAR package (`lmp`).
    Lammps,
}

impl Peer {
    /// The name on the command line (`liggghts`, `lammps`).
    pub fn name(self) -> &'static str {
        match self {
            Peer::Liggghts => "liggghts",
            Peer::Lammps => "lammps",
        }
    }
    /// Parses `liggghts` or `lammps`.
    pub fn parse(s: &str) -> Result<Self, PeerError> {
        match s {
            "liggghts" => Ok(Peer::Liggghts),
            "lammps" => Ok(Peer::Lammps),
            other => {
                Err(PeerError::Input { what: "peer".into(), message: format!("{other:?} is not liggghts or lammps") })
            }
        }
    }
}

/// What can go wrong exporting a scene or reading a dump.
#[derive(Debug, thiserror::Error)]
pub enum PeerError {
    /// The scene uses something the peer cannot express.
    #[error("{peer} cannot express {what}: {why}")]
    Unsupported {
        /// The peer.
        peer: &'static str,
        /// The scene's item (law, wall, field) and its value.
        what: String,
        /// Why.
        why: String,
    },
    /// The scene itself is not valid.
    #[error(transparent)]
    Scene(#[from] dem_core::DemError),
    /// A bad value in an input (scene, option, frame).
    #[error("{what}: {message}")]
    Input {
        /// The input field.
        what: String,
        /// What is wrong.
        message: String,
    },
    /// A dump file that is cut or malformed.
    #[error("{path}, line {line}: {message}")]
    Dump {
        /// The file.
        path: String,
        /// The line (from 1).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A measurement refused its input.
    #[error(transparent)]
    Measure(#[from] sgc_sim::SgcError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}
