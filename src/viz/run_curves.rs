//! `rsa plot RUN_DIR...` (paper Fig. 4 layout): success rate (top) and cumulative manual resets
//! (bottom) against env steps, one line per run labelled by its directory name; drawn by the same
//! figure as `rsa compare` ([`crate::plot::compare_figure`]), each run a series of its own.

use std::path::Path;

use rsa_core::trainer::{MetricsRow, RunDir};
use rsa_plugins::compare::{CompareSummary, SummaryRow};

use super::VizError;
use crate::plot::{PlotError, compare_figure};
use crate::render::RenderError;

/// The runs' labels: directory names, or whole paths when two names coincide (`seed_0` of two
/// algorithms), so that no two runs merge into one line.
pub fn run_labels(dirs: &[&Path]) -> Vec<String> {
    let name = |d: &Path| {
        d.file_name().map_or_else(|| d.display().to_string(), |n| n.to_string_lossy().into_owned())
    };
    let names: Vec<String> = dirs.iter().map(|d| name(d)).collect();
    let distinct = names.iter().enumerate().all(|(i, n)| !names[..i].contains(n));
    if distinct { names } else { dirs.iter().map(|d| d.display().to_string()).collect() }
}

/// One series point per evaluation row (a single run: std 0).
fn row(label: &str, m: &MetricsRow) -> SummaryRow {
    SummaryRow {
        algorithm: label.to_string(),
        env_step: m.env_step,
        runs: 1,
        success_mean: m.success_rate,
        success_std: 0.0,
        resets_mean: m.manual_resets as f64,
        resets_std: 0.0,
        distance_mean: m.final_distance,
        distance_std: 0.0,
        aborts_mean: m.aborts as f64,
        // A single run's curve: the causes are not drawn.
        irreversible_resets_mean: f64::NAN,
        other_resets_mean: f64::NAN,
    }
}

/// Reads every run's `metrics.csv` and draws both panels into `out` (PNG).
pub fn plot_runs(run_dirs: &[&Path], out: &Path) -> Result<(), VizError> {
    if run_dirs.is_empty() {
        return Err(VizError::Unsupported("rsa plot: give at least one run directory".into()));
    }
    let algorithms = run_labels(run_dirs);
    let mut rows = vec![];
    for (dir, label) in run_dirs.iter().zip(&algorithms) {
        rows.extend(RunDir::read_metrics(dir)?.iter().map(|m| row(label, m)));
    }
    let title = if run_dirs.len() == 1 { algorithms[0].clone() } else { format!("{} runs", run_dirs.len()) };
    let summary = CompareSummary { algorithms, rows, finals: vec![] };
    compare_figure(&summary, &title, out).map_err(|e| match e {
        PlotError::NoFont(m) => VizError::Font(m),
        PlotError::Draw { path, detail } => VizError::Render(RenderError::Draw { path, detail }),
    })
}
