//! `cargo xtask convergence dem`: the DEM time step against accuracy and wall time.

use anyhow::{bail, Result};
use clap::Args;

/// Arguments of `cargo xtask convergence dem`.
#[derive(Args, Debug)]
pub struct DemArgs {
    /// Print JSON instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// Entry point.
pub fn run(_a: DemArgs) -> Result<()> {
    bail!("convergence dem: waiting for the dem-core API (see /work/notes/dem-requests.md)")
}
