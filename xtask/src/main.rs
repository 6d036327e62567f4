//! `cargo xtask`: developer tasks (the rust-analyzer xtask pattern).
//!
//! * `reproduce-tables [--only ID] [--json] [--check]`: every computable table of the
//!   dissertation, published vs ours, with error, tolerance, status and run time.
//! * `convergence <packing|dem|sgc>`: error against run time for a knob.
//! * further tasks are added by the crates that need them (bench-peers, bench-voronoi, ...).

use anyhow::Result;
use clap::{Parser, Subcommand};

mod bench_peers;
mod convergence;
mod convergence_dem;
mod convergence_packing;
mod convergence_sgc;
mod fixtures;
mod fuzz;
mod kill_test;
mod peer_compactor;
mod peer_export;
mod peer_trajectories;
mod plan_full_size;
mod screenshots;
mod sgc;
mod sgc_force_pdf;
mod shapes;
mod tables;
mod voronoi;

#[derive(Parser)]
#[command(name = "xtask")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Regenerate the dissertation's tables and compare them with the published values.
    ReproduceTables(tables::ReproduceArgs),
    /// Settle scene in LIGGGHTS, LAMMPS, YADE and dem-core: particle-steps/s, packing fraction, Z.
    BenchPeers(bench_peers::BenchPeersArgs),
    /// Error against run time as a knob is turned (packing, dem, sgc).
    Convergence(convergence::ConvergenceArgs),
    /// voro++ vs voronoi-cvt on 10k and 100k random seeds (times, ratios, agreement).
    BenchVoronoi(voronoi::BenchArgs),
    /// Regenerate the committed voro++ fixtures of fixtures/voronoi (needs the voro++ tool).
    VoronoiFixtures(voronoi::FixtureArgs),
    /// Binary mixtures of Table 3.1 in the virtual compactor: density, CN_c, contact probabilities vs thresholds.
    SgcBinary(sgc::BinaryArgs),
    /// Multi-size blends of the Table 3.4 stockpiles in the virtual compactor.
    SgcMultisize(sgc::MultisizeArgs),
    /// Contact-force PDF (Eq 5.14) and Eq 5.15 fit of compacted sphere specimens (linear and Burgers contacts).
    SgcForcePdf(sgc_force_pdf::ForcePdfArgs),
    /// What moves CN_c at the CDT: one binary case over seeds, one variable changed, several contact criteria.
    SgcCnProbe(sgc::ProbeArgs),
    /// shape-gen: descriptor map over (D2, D3, D8) like Figure 5.6, degree curve, clump error vs spheres.
    ShapeMap(shapes::ShapeMapArgs),
    /// Rerun LIGGGHTS on the small trajectory scenes and write fixtures/peers/liggghts (needs liggghts).
    PeerTrajectories(peer_trajectories::PeerTrajectoryArgs),
    /// Run the fuzzer on each parser target for a given time: executions, outcomes and crashes per target.
    Fuzz(fuzz::FuzzArgs),
    /// The kill tests with 20 SIGKILLs of an SGC run (the test suite runs 3): resumed bits, sweep shards.
    KillTest(kill_test::KillTestArgs),
    /// Scenes exported to LIGGGHTS and LAMMPS, run under mpirun, read back, beside dem-core (needs the peers).
    PeerExport(peer_export::PeerExportArgs),
    /// A compactor specimen exported to LIGGGHTS, run under mpirun, read back, beside dem-core (needs liggghts).
    PeerCompactor(peer_compactor::PeerCompactorArgs),
    /// Planning figures of a full-size 150 mm specimen: counts per cut, memory, dem-core and LIGGGHTS rates.
    PlanFullSize(plan_full_size::PlanArgs),
    /// Screenshots of the mix-design page (`aggpack serve`) in docs/screenshots (needs Node.js and Chromium).
    Screenshots(screenshots::ScreenshotArgs),
    // -- further tasks: one line per module --
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::ReproduceTables(a) => tables::reproduce(a),
        Command::BenchPeers(a) => bench_peers::bench_peers(a),
        Command::Convergence(a) => convergence::run(a),
        Command::BenchVoronoi(a) => voronoi::bench(a),
        Command::VoronoiFixtures(a) => voronoi::fixtures(a),
        Command::SgcBinary(a) => sgc::binary(a),
        Command::SgcMultisize(a) => sgc::multisize(a),
        Command::SgcForcePdf(a) => sgc_force_pdf::run(a),
        Command::SgcCnProbe(a) => sgc::cn_probe(a),
        Command::ShapeMap(a) => shapes::shape_map(a),
        Command::PeerTrajectories(a) => peer_trajectories::run(a),
        Command::Fuzz(a) => fuzz::run(a),
        Command::KillTest(a) => kill_test::run(a),
        Command::PeerExport(a) => peer_export::run(a),
        Command::PeerCompactor(a) => peer_compactor::run(a),
        Command::PlanFullSize(a) => plan_full_size::run(a),
        Command::Screenshots(a) => screenshots::run(a),
    }
}
