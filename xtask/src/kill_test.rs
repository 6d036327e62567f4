//! `cargo xtask kill-test [--kills K]`: the kill tests of `crates/aggpack/tests/kill_resume.rs` with `K` kills of
//! the SGC run (20 by default; the test suite runs 3), one test at a time, their counts printed.

use anyhow::{bail, Result};
use std::process::Command;

/// Options of `cargo xtask kill-test`.
#[derive(clap::Args)]
pub struct KillTestArgs {
    /// SIGKILLs of the SGC run (at least one of them during a checkpoint write).
    #[arg(long, default_value_t = 20)]
    kills: usize,
}

/// Runs `cargo xtask kill-test`.
pub fn run(a: KillTestArgs) -> Result<()> {
    let status = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
        .args(["test", "-p", "aggpack", "--test", "kill_resume", "--", "--nocapture"])
        .args(["--test-threads", "1"])
        .env("AGGPACK_KILLS", a.kills.to_string())
        .status()?;
    if !status.success() {
        bail!("the kill tests failed");
    }
    Ok(())
}
