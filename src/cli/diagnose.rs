//! `rsa diagnose RUN_DIR`: `I` and `psi` of every checkpoint against the task's ground truth,
//! as a table (or `--json`), `diagnose.json` and `reliability.png`.

use std::path::PathBuf;

use clap::Args;
use rsa::diagnose::{DiagnoseOptions, diagnose_run};
use rsa::plugins::Registry;

use super::CliError;

/// Arguments of `rsa diagnose`.
#[derive(Debug, Args)]
pub struct DiagnoseArgs {
    /// Run directory written by `rsa train` with `train.checkpoint_every > 0`.
    pub run_dir: PathBuf,
    /// Print the report as one JSON document instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Output directory (default: RUN_DIR/diagnose).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// At most this many checkpoints, evenly spaced, first and last included (0 = all).
    #[arg(long, default_value_t = 0)]
    pub max_checkpoints: usize,
    /// (s, g) pairs from the task's start and goal distributions (the Fig. 5/6 panels come on top).
    #[arg(long, default_value_t = DiagnoseOptions::default().pairs)]
    pub pairs: usize,
    /// Most rows read from each replay buffer for psi.
    #[arg(long, default_value_t = DiagnoseOptions::default().buffer_rows)]
    pub buffer_rows: usize,
    /// Most rows per buffer when the task cannot label a state by itself (each is set and
    /// settled under the zero action, e.g. the hand: does the cube fall?).
    #[arg(long, default_value_t = DiagnoseOptions::default().settled_rows)]
    pub settled_rows: usize,
}

/// Runs the diagnosis and prints the table or the JSON.
pub fn diagnose(registry: &Registry, a: &DiagnoseArgs) -> Result<(), CliError> {
    let opts = DiagnoseOptions {
        out: a.out.clone(),
        max_checkpoints: a.max_checkpoints,
        pairs: a.pairs,
        buffer_rows: a.buffer_rows,
        settled_rows: a.settled_rows,
        ..DiagnoseOptions::default()
    };
    let out = diagnose_run(&a.run_dir, registry, &opts).map_err(|e| CliError::Render(e.to_string()))?;
    if a.json {
        let text = serde_json::to_string_pretty(&out.report).map_err(|e| CliError::Render(e.to_string()))?;
        println!("{text}");
    } else {
        print!("{}", out.report.table());
    }
    Ok(())
}
