//! The CLI's integration tests, one module per command family, in one binary (one link for all;
//! the fuzz and kill tests stay binaries of their own, as `cargo xtask fuzz` and `kill-test` run them alone).

#[path = "../common/mod.rs"]
mod common;
mod dem_cli;
mod gradation_cli;
mod json_schema;
mod mixdesign_cli;
mod packing_zones_cli;
mod peer_cli;
mod serve_cli;
mod sgc_cli;
mod shapes_cli;
mod study_cli;
mod unix_cli;
mod voronoi_cli;
