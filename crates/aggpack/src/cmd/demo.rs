//! `aggpack demo`: the whole chain on the embedded default mixture.

/// Options of the demo.
#[derive(clap::Args, Default)]
pub struct Args {
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs the demo.
pub fn run(args: Args) -> anyhow::Result<()> {
    let _ = args.json;
    println!("aggpack demo: the workspace foundation is being built; see README.md");
    Ok(())
}
