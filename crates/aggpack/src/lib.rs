//! The `aggpack` command line as a library: the subcommand modules (`cmd`), which the binary dispatches to,
//! the file-argument conventions they share (`files`: `-` for stdin and stdout, `--force`), and the fuzz targets
//! (`fuzz`), which feed every input format the commands read to the same parsers.

#[macro_use]
mod out;

pub mod cmd;
pub mod files;
pub mod fuzz;
pub mod paraview;
mod progress;
