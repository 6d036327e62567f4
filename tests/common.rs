//! Helpers shared by the cross-crate tests in this folder (`tests/`).
//!
//! The tests beside each crate (`crates/*/tests`, and unit tests in the sources) check one crate alone;
//! the tests here check the crates used together, as the CLI and other teams combine them:
//! - `architecture`: the dependency rules of `ARCHITECTURE.md`, read from the manifests;
//! - `zones_and_packing`: structure-zones' thresholds against packing-analytic's models in the limit where
//!   both are exact;
//! - `shapes_in_dem`: a shape-gen clump in a dem-core scene (two independent mass-property integrals, and the
//!   clump's weight on a floor).
#![warn(missing_docs)]

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The workspace root (the folder above this package).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().map(Path::to_path_buf).unwrap_or_default()
}

/// A package's name and the names of its normal (`[dependencies]`) dependencies.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Manifest {
    /// `package.name`.
    pub name: String,
    /// The keys of `[dependencies]`.
    pub dependencies: BTreeSet<String>,
}

/// Reads `Cargo.toml` at `path`; the error names the file and what is missing.
pub fn read_manifest(path: &Path) -> Result<Manifest, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let table: toml::Table = text.parse().map_err(|e| format!("{}: {e}", path.display()))?;
    let name = table
        .get("package")
        .and_then(|p| p.get("name"))
        .and_then(|n| n.as_str())
        .ok_or_else(|| format!("{}: no package.name", path.display()))?
        .to_string();
    let dependencies =
        table.get("dependencies").and_then(|d| d.as_table()).map(|d| d.keys().cloned().collect()).unwrap_or_default();
    Ok(Manifest { name, dependencies })
}

/// The manifests of every package under `crates/`, and of `xtask/` and this folder.
pub fn workspace_manifests() -> Result<Vec<Manifest>, String> {
    let root = workspace_root();
    let crates = root.join("crates");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&crates)
        .map_err(|e| format!("{}: {e}", crates.display()))?
        .filter_map(|e| e.ok().map(|e| e.path().join("Cargo.toml")))
        .filter(|p| p.is_file())
        .collect();
    paths.sort();
    paths.push(root.join("xtask").join("Cargo.toml"));
    paths.push(root.join("tests").join("Cargo.toml"));
    paths.push(root.join("workspace-hack").join("Cargo.toml"));
    paths.iter().map(|p| read_manifest(p)).collect()
}
