//! Subcommand modules, one per command.

pub mod demo;
