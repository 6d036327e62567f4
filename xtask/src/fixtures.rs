//! Paths to the workspace's shared inputs (`fixtures/`) and generated docs (`docs/tables`).

use std::path::PathBuf;

/// The workspace root (parent of `xtask/`).
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the workspace root").to_path_buf()
}

/// `fixtures/published/<name>`: the dissertation's tables, used only to compare against.
pub fn published(name: &str) -> PathBuf {
    workspace_root().join("fixtures").join("published").join(name)
}

/// Reads a published CSV table into records keyed by header.
pub fn read_published_csv(name: &str) -> anyhow::Result<Vec<std::collections::BTreeMap<String, String>>> {
    let path = published(name);
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_path(&path)
        .map_err(|e| anyhow::anyhow!("reading {}: {e}", path.display()))?;
    let headers = rdr.headers()?.clone();
    let mut out = Vec::new();
    for rec in rdr.records() {
        let rec = rec?;
        out.push(headers.iter().zip(rec.iter()).map(|(h, v)| (h.to_string(), v.to_string())).collect());
    }
    Ok(out)
}
