//! dem-core on the settle scene.

use super::scene::SettleScene;
use anyhow::{bail, Result};

/// Runs dem-core; returns (settle loop s, dense loop s, final spheres).
pub fn run(_sc: &SettleScene, _threads: usize, _s1: u64, _s2: u64) -> Result<(f64, f64, Vec<[f64; 4]>)> {
    bail!("dem-core is not linked into xtask yet")
}
