//! gradation's integration tests, one module per subject, in one binary.

mod bad_input;
#[path = "../common/mod.rs"]
mod common;
mod properties;
mod representative_sizes;
mod table_2_3;
mod table_4_8;
