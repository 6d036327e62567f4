//! Subcommand modules, one per command.

pub mod blend;
pub mod compaction;
pub mod dem;
pub mod demo;
pub mod export;
pub mod gradation;
pub mod import;
pub mod pack;
pub mod packing;
pub mod plot;
pub mod serve;
pub mod sgc;
pub mod shapes;
pub mod study;
pub mod study_plots;
pub mod sweep;
pub mod volumetrics;
pub mod voronoi;
pub mod zones;
