//! `aggpack`: one binary, subcommands that grow with the crates.
//!
//! Exit codes: 0 success, 1 bad input or failed computation (message on stderr naming the
//! file, field and value), 2 usage error (clap). The binary never panics on user data.
//!
//! File arguments: `-` reads stdin (inputs) or writes stdout (`-o -`); an existing output file is
//! replaced only with `--force`; every file written is announced on stderr (`wrote PATH`).
//!
//! Each subcommand lives in its own module under `cmd/` with an `Args` struct and a
//! `run(args) -> anyhow::Result<()>`; this file only dispatches.

use aggpack::cmd;
use clap::{Parser, Subcommand};

/// aggpack: aggregate packing, gradation design and gyratory-compaction simulation for asphalt mixtures.
#[derive(Parser)]
#[command(name = "aggpack", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Replace output files that exist (without it an existing file is an error and is left as it is).
    #[arg(long, global = true)]
    force: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Run the main job on the embedded default mixture (also what `aggpack` with no arguments does).
    Demo(cmd::demo::Args),
    // -- subcommands: one line per module, keep this list sorted by crate layer --
    /// Bounded Voronoi cells of seeds (CSV x,y,z) in a box or prism: volume, centroid, neighbours.
    Voronoi(cmd::voronoi::Args),
    /// A constrained-Voronoi sample of shape-gen particles in a box or cylinder, as VTK.
    Pack(cmd::pack::Args),
    /// Virtual aggregate particles: `shapes generate` (descriptors from D2, D3, D8), `shapes fit` (the inverse).
    Shapes(cmd::shapes::Args),
    /// Superpave volumetrics of a specimen (Va, VMA, VFA, Gse, Pba, Pbe, DP) and the M 323 checks.
    Volumetrics(cmd::volumetrics::Args),
    /// Gyratory compaction log: initial density, compaction slope, locking points, CEI, TDI.
    Compaction(cmd::compaction::Args),
    /// Report on a gradation file: sieve table with MDL and control points, NMAS, Bailey, RRSB, RDPI.
    Gradation(cmd::gradation::Args),
    /// Blend stockpiles by mass, or by the Bailey method from a chosen unit weight.
    Blend(cmd::blend::Args),
    /// Charts: `aggpack plot gradation FILE -o chart.svg|png`.
    Plot(cmd::plot::Args),
    /// Linear-mixture packing model: VMA, controlling particle size, size ranges, DF, CN.
    Packing(cmd::packing::Args),
    /// Structure zones of a coarse/fine pair: CDT, DFT(k), zone (CP, CDP, FDP, FP).
    Zones(cmd::zones::Args),
    /// Discrete element runs: `dem run SCENE.toml [--json]` (dem-core; scenes in fixtures/examples/dem/).
    Dem(cmd::dem::Args),
    /// Virtual Superpave gyratory compactor: `sgc run SPEC.toml [--json]`.
    Sgc(cmd::sgc::Args),
    /// Sweeps of compactor runs in shards: `sweep run MANIFEST [--shard i/N]`, `sweep merge MANIFEST`.
    Sweep(cmd::sweep::Args),
    /// The chapter-5 shape study: `study expand STUDY.toml`, then `sweep run`, then `study analyse`.
    Study(cmd::study::Args),
    /// A DEM scene as a LIGGGHTS or LAMMPS deck for MPI runs: `export liggghts|lammps SCENE.toml -o DIR`.
    Export(cmd::export::Args),
    /// A LIGGGHTS or LAMMPS run read back into aggpack's measurements: `import ATOMS.dump [--pairs PAIRS.dump]`.
    Import(cmd::import::Args),
    /// A local web page for mix design (gradation, blend, zones, volumetrics, compaction): `serve [--port P]`.
    Serve(cmd::serve::Args),
}

/// Restores the default SIGPIPE action, so `aggpack ... | head` ends quietly like any Unix
/// tool instead of panicking in `println!` when the reader closes the pipe.
#[cfg(unix)]
fn reset_sigpipe() {
    // SAFETY: called once at start-up, before any thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

#[cfg(not(unix))]
fn reset_sigpipe() {}

fn main() {
    reset_sigpipe();
    let cli = parse_cli(std::env::args_os());
    aggpack::files::set_force(cli.force);
    let result = match cli.command {
        None => cmd::demo::run(cmd::demo::Args::default()),
        Some(Command::Demo(a)) => cmd::demo::run(a),
        Some(Command::Voronoi(a)) => cmd::voronoi::run(a),
        Some(Command::Pack(a)) => cmd::pack::run(a),
        Some(Command::Shapes(a)) => cmd::shapes::run(a),
        Some(Command::Volumetrics(a)) => cmd::volumetrics::run(a),
        Some(Command::Compaction(a)) => cmd::compaction::run(a),
        Some(Command::Gradation(a)) => cmd::gradation::run(a),
        Some(Command::Blend(a)) => cmd::blend::run(a),
        Some(Command::Plot(a)) => cmd::plot::run(a),
        Some(Command::Packing(a)) => cmd::packing::run(a),
        Some(Command::Zones(a)) => cmd::zones::run(a),
        Some(Command::Dem(a)) => cmd::dem::run(a),
        Some(Command::Sgc(a)) => cmd::sgc::run(a),
        Some(Command::Sweep(a)) => cmd::sweep::run(a),
        Some(Command::Study(a)) => cmd::study::run(a),
        Some(Command::Export(a)) => cmd::export::run(a),
        Some(Command::Import(a)) => cmd::import::run(a),
        Some(Command::Serve(a)) => cmd::serve::run(a),
    };
    if let Err(e) = result {
        eprintln!("error: {}", aggpack::error_chain(&e));
        std::process::exit(1);
    }
}

/// Parses the command line with negative numbers read as values in every subcommand (`--filler-pct -1` then
/// reaches the option's own range check instead of clap's "unexpected argument").
fn parse_cli(args: impl IntoIterator<Item = std::ffi::OsString>) -> Cli {
    use clap::{CommandFactory, FromArgMatches};
    fn negatives(c: clap::Command) -> clap::Command {
        c.allow_negative_numbers(true).mut_subcommands(negatives)
    }
    let matches = negatives(Cli::command()).get_matches_from(args);
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

#[cfg(test)]
mod tests {
    /// A negative number is an option's value, not an unknown flag.
    #[test]
    fn negative_numbers_are_values() {
        let args = ["aggpack", "shapes", "generate", "--d2", "-0.1"].map(std::ffi::OsString::from);
        let cli = super::parse_cli(args);
        assert!(cli.command.is_some());
    }
}
