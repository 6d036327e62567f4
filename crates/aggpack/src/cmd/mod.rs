//! Subcommand modules, one per command.

pub mod blend;
pub mod compaction;
pub mod dem;
pub mod demo;
pub mod gradation;
pub mod plot;
pub mod packing;
pub mod zones;
pub mod volumetrics;
pub mod voronoi;
pub mod pack;
pub mod shapes;
pub mod sgc;
pub mod sweep;
