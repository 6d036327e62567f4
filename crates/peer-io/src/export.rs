//! A scene file to a peer's input deck, data file and mesh files, with what the peer does differently stated.

use crate::model::{Atom, PeerModel};
use crate::{Peer, PeerError};
use dem_core::{AnyScene, SceneFile};
use std::fmt::Write as _;
use std::path::Path;

/// Name of the input deck in the export folder.
pub const INPUT_FILE: &str = "in.aggpack";
/// Name of the data file.
pub const DATA_FILE: &str = "data.aggpack";
/// Name of the atoms dump the deck writes.
pub const ATOMS_DUMP: &str = "atoms.dump";
/// Name of the pair-contact dump the deck writes.
pub const PAIRS_DUMP: &str = "pairs.dump";
/// Name of the rigid-body file of a LAMMPS deck with clumps (`fix rigid/small ... infile`).
pub const BODIES_FILE: &str = "bodies.aggpack";

/// How to export.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExportOptions {
    /// The peer.
    pub peer: Peer,
    /// Dump every this many steps (atoms and pair contacts); at least 1.
    pub dump_every: u64,
}

/// The files of an exported scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Deck {
    /// The peer.
    pub peer: Peer,
    /// The input deck ([`INPUT_FILE`]).
    pub input: String,
    /// The data file ([`DATA_FILE`]).
    pub data: String,
    /// Further files (STL meshes of moving walls): name, text.
    pub extra: Vec<(String, String)>,
    /// What the peer does differently from dem-core on this scene (also in the deck's header).
    pub notes: Vec<String>,
}

impl Deck {
    /// Writes the files into `dir` (created).
    pub fn write(&self, dir: &Path) -> Result<(), PeerError> {
        let io = |p: &Path| {
            let p = p.display().to_string();
            move |source| PeerError::Io { path: p, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let mut files = vec![(INPUT_FILE.to_string(), &self.input), (DATA_FILE.to_string(), &self.data)];
        files.extend(self.extra.iter().map(|(n, t)| (n.clone(), t)));
        for (name, text) in files {
            let p = dir.join(name);
            std::fs::write(&p, text).map_err(io(&p))?;
        }
        Ok(())
    }

    /// The command line that runs the deck on `ranks` MPI ranks in the export folder.
    pub fn run_command(&self, ranks: usize) -> String {
        let bin = match self.peer {
            Peer::Liggghts => "liggghts",
            Peer::Lammps => "lmp",
        };
        format!("mpirun -np {ranks} {bin} -in {INPUT_FILE} -log log.txt")
    }
}

/// Exports a scene file (and its built scene, whose validation has run) to `opts.peer`.
pub fn export_scene(file: &SceneFile, scene: &AnyScene, opts: &ExportOptions) -> Result<Deck, PeerError> {
    if opts.dump_every == 0 {
        return Err(PeerError::Input { what: "dump_every".into(), message: "must be at least 1".into() });
    }
    let model = PeerModel::from_scene(file, scene, opts.peer)?;
    let mut notes = common_notes(file);
    let (input, extra) = match opts.peer {
        Peer::Liggghts => crate::liggghts::deck(&model, opts.dump_every, &mut notes)?,
        Peer::Lammps => crate::lammps::deck(&model, opts.dump_every, &mut notes)?,
    };
    let data = data_file(&model);
    let mut head = String::new();
    let _ = writeln!(
        head,
        "# aggpack export of {} to {}: {} spheres in {} atom types, {} walls, {} steps of {:e} s.",
        model.source,
        opts.peer.name(),
        model.atoms.len(),
        model.types.len(),
        model.walls.len(),
        model.steps,
        model.dt_s
    );
    let _ = writeln!(
        head,
        "# Run in this folder: {} (any rank count; the result does not depend on it beyond round-off).",
        Deck { peer: opts.peer, input: String::new(), data: String::new(), extra: vec![], notes: vec![] }
            .run_command(2)
    );
    let _ =
        writeln!(head, "# Dumps every {} steps: {ATOMS_DUMP} (atoms), {PAIRS_DUMP} (pair contacts).", opts.dump_every);
    for n in &notes {
        let _ = writeln!(head, "# Note: {n}");
    }
    Ok(Deck { peer: opts.peer, input: head + &input, data, extra, notes })
}

fn common_notes(file: &SceneFile) -> Vec<String> {
    let s = &file.simulation;
    let mut notes = Vec::new();
    if s.dt_safety.is_some() || s.allow_unsafe_dt {
        notes.push(
            "simulation.dt_safety / allow_unsafe_dt are dem-core's checks of dt; the peer runs dt as given".into(),
        );
    }
    if s.overlap_limit.is_some() {
        notes.push("simulation.overlap_limit is dem-core's stop on excessive overlap; the peer has none".into());
    }
    if s.track_dissipation {
        notes.push("simulation.track_dissipation is not exported (the peer tallies no dissipation)".into());
    }
    if s.threads.is_some() {
        notes.push("simulation.threads is replaced by the MPI rank count of the run".into());
    }
    if file.analysis.is_some() {
        notes.push("[analysis] is applied on import (`aggpack import`), not by the peer".into());
    }
    notes
}

/// The data file: atoms as `id type diameter density x y z` (LIGGGHTS `atom_style granular`, LAMMPS
/// `atom_style sphere`), or with clumps `id type x y z diameter density body` (LAMMPS
/// `atom_style hybrid sphere molecular`, the body as the molecule id, 0 for a free sphere), velocities as
/// `id vx vy vz wx wy wz`.
pub(crate) fn data_file(m: &PeerModel) -> String {
    let mut s = String::with_capacity(m.atoms.len() * 160);
    let _ = writeln!(s, "aggpack export of {}\n", m.source);
    let _ = writeln!(s, "{} atoms", m.atoms.len());
    let _ = writeln!(s, "{} atom types\n", m.types.len());
    for (c, axis) in ["x", "y", "z"].iter().enumerate() {
        let _ = writeln!(s, "{:e} {:e} {axis}lo {axis}hi", m.box_lo_m[c], m.box_hi_m[c]);
    }
    s.push_str("\nAtoms\n\n");
    let g = |x: f64| format!("{x:e}");
    for (i, a) in m.atoms.iter().enumerate() {
        let Atom { type_index, pos_m: p, radius_m, density_kg_m3, mol, .. } = *a;
        let (t, d, rho) = (type_index + 1, g(2.0 * radius_m), g(density_kg_m3));
        let _ = if m.bodies.is_empty() {
            writeln!(s, "{} {t} {d} {rho} {} {} {}", i + 1, g(p[0]), g(p[1]), g(p[2]))
        } else {
            // `atom_style hybrid sphere molecular`: the sub-styles' columns follow the position.
            writeln!(s, "{} {t} {} {} {} {d} {rho} {mol}", i + 1, g(p[0]), g(p[1]), g(p[2]))
        };
    }
    s.push_str("\nVelocities\n\n");
    for (i, a) in m.atoms.iter().enumerate() {
        let (v, w) = (a.vel_m_s, a.omega_rad_s);
        let _ = writeln!(s, "{} {} {} {} {} {} {}", i + 1, g(v[0]), g(v[1]), g(v[2]), g(w[0]), g(w[1]), g(w[2]));
    }
    s
}

/// `{:e}` of a number (Rust's shortest round-trip form: the peers read back the same f64).
pub(crate) fn num(x: f64) -> String {
    format!("{x:e}")
}

/// The dump format line of the atoms dump (17 significant digits: the peer's f64 read back exactly).
pub(crate) fn atoms_format() -> String {
    let mut f = String::from("%d %d");
    for _ in 0..13 {
        f.push_str(" %.17g");
    }
    f
}
