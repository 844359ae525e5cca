//! `rsa plot RUN_DIR...`: success rate and cumulative manual resets against env steps (Fig. 4),
//! or with `--scalar NAME` the named learner statistics of `stats.csv`.

use std::path::PathBuf;

use clap::Args;
use rsa::viz::{plot_runs, plot_scalars, run_labels};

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
    /// Draw this statistic of each run's `stats.csv` instead (e.g. `forward/losses/critic`,
    /// `losses/sie_bce`); repeat for one panel each.
    #[arg(long = "scalar", value_name = "NAME")]
    pub scalars: Vec<String>,
}

/// Draws the curves.
pub fn plot(a: &PlotArgs) -> Result<(), CliError> {
    let dirs: Vec<&std::path::Path> = a.run_dirs.iter().map(PathBuf::as_path).collect();
    if a.scalars.is_empty() {
        plot_runs(&dirs, &a.out).map_err(|e| CliError::Render(e.to_string()))?;
    } else {
        plot_scalars(&dirs, &run_labels(&dirs), &a.scalars, &a.out)
            .map_err(|e| CliError::Render(e.to_string()))?;
    }
    outln!("wrote {}", a.out.display());
    Ok(())
}
