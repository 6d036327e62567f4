//! The `aggpack` command line as a library: the subcommand modules (`cmd`), which the binary dispatches to,
//! the file-argument conventions they share (`files`: `-` for stdin and stdout, `--force`), and the fuzz targets
//! (`fuzz`), which feed every input format the commands read to the same parsers, and the one form of an error
//! the binary prints and `serve` answers with ([`error_chain`]).

#[macro_use]
mod out;

pub mod cmd;
pub mod files;
pub mod fuzz;
pub mod paraview;
mod progress;

/// The error and its causes joined by ": ", leaving out a cause whose text the message already holds (errors
/// that name their source in their own message would otherwise print it twice).
pub fn error_chain(e: &anyhow::Error) -> String {
    let mut msg = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !msg.contains(&c) {
            msg.push_str(": ");
            msg.push_str(&c);
        }
    }
    msg
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_cause_already_in_the_message_is_not_repeated() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file or directory (os error 2)");
        let e = anyhow::Error::new(dem_core::DemError::io(std::path::Path::new("nope.txt"), io));
        assert_eq!(super::error_chain(&e), "nope.txt: No such file or directory (os error 2)");
        let e = anyhow::anyhow!("inner").context("reading x.toml");
        assert_eq!(super::error_chain(&e), "reading x.toml: inner");
    }
}
