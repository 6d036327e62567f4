//! `cargo xtask convergence <packing|dem|sgc>`: error against run time as a knob is turned.
//!
//! Each study is one subcommand, implemented in its own module (`convergence_<study>.rs`), and
//! prints, for every knob value, the error of chosen outputs against a converged reference next
//! to the wall time it took (standing demand 1 of the project).

use anyhow::Result;
use clap::{Args, Subcommand};

/// Arguments of `cargo xtask convergence`.
#[derive(Args, Debug)]
pub struct ConvergenceArgs {
    /// Which study.
    #[command(subcommand)]
    pub study: Study,
}

/// The convergence studies.
#[derive(Subcommand, Debug)]
pub enum Study {
    /// DEM time step: impact and small settle, error vs a dt/64 reference and wall time up to the stability limit.
    Dem(crate::convergence_dem::DemArgs),
    /// Continuous linear-mixture model: VMA error vs a converged quadrature and run time, as the points grow.
    Packing(crate::convergence_packing::PackingArgs),
    /// Gyratory compactor: h(N) error against the slowest gyration speed, and wall time, per speed-up.
    Sgc(crate::convergence_sgc::SgcConvergenceArgs),
    // -- convergence studies: one variant per study --
}

/// Entry point of `cargo xtask convergence`.
pub fn run(a: ConvergenceArgs) -> Result<()> {
    match a.study {
        Study::Dem(x) => crate::convergence_dem::run(x),
        Study::Packing(x) => crate::convergence_packing::run(x),
        Study::Sgc(x) => crate::convergence_sgc::run(x),
        // -- convergence dispatch: one arm per study --
    }
}
