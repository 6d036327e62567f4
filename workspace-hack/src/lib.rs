//! No code. The manifest of this package asks for the dependency features that `cargo test --workspace` turns
//! on beside those of the CLI, so that the README's two commands (`cargo run -p aggpack`, then
//! `cargo test --workspace`) build every dependency once. The CLI and the Python package depend on it; no
//! library crate does (each is reused alone and keeps its own lean feature set).
