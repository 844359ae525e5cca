//! `rsa plot RUN_DIR...`: success rate and cumulative manual resets against env steps (Fig. 4).

use std::path::PathBuf;

use clap::Args;
use rsa::viz::plot_runs;

use super::CliError;

/// Arguments of `rsa plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Run directories (each with a metrics.csv); lines are labelled by directory name.
    #[arg(required = true)]
    pub run_dirs: Vec<PathBuf>,
    /// Output PNG.
    #[arg(long, default_value = "curves.png")]
    pub out: PathBuf,
}

/// Draws the curves.
pub fn plot(a: &PlotArgs) -> Result<(), CliError> {
    let dirs: Vec<&std::path::Path> = a.run_dirs.iter().map(PathBuf::as_path).collect();
    plot_runs(&dirs, &a.out).map_err(|e| CliError::Render(e.to_string()))?;
    outln!("wrote {}", a.out.display());
    Ok(())
}
