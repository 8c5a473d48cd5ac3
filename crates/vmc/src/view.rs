//! `vmc view`: the viewer page of a run directory.

use std::path::PathBuf;
use std::process::ExitCode;

use runs::files::write_bytes;

/// `vmc view`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The run directory (map.json, snapshots.json, learning_curve.csv).
    #[arg(long, value_name = "DIR")]
    pub run: PathBuf,
    /// The page to write (default: DIR/viewer.html).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Writes the page.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let html = runs::viewer::of_run_dir(&args.run)?;
    let path = args
        .out
        .unwrap_or_else(|| args.run.join(runs::viewer::FILE));
    write_bytes(&path, html.as_bytes())?;
    println!("wrote {}", path.display());
    Ok(ExitCode::SUCCESS)
}
