//! Aggregation of a compare directory: every run's `metrics.csv` grouped per algorithm into mean
//! and standard deviation per evaluation step (`summary.csv`) and a Markdown table of final values.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rsa_core::trainer::{MetricsRow, RunDir};

use super::{ResetCauses, causes_until, manual_resets};
use crate::PluginError;

/// CSV header of `summary.csv`.
pub const SUMMARY_HEADER: &str = "algorithm,env_step,runs,success_mean,success_std,manual_resets_mean,\
manual_resets_std,final_distance_mean,final_distance_std,aborts_mean,irreversible_resets_mean,\
other_resets_mean";

/// One `(algorithm, evaluation step)` of `summary.csv`. Standard deviations are the sample
/// standard deviation over runs (0 for a single run).
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    /// Algorithm name.
    pub algorithm: String,
    /// Env steps at this evaluation.
    pub env_step: u64,
    /// Runs that reported this evaluation.
    pub runs: usize,
    /// Mean success rate.
    pub success_mean: f64,
    /// Standard deviation of the success rate.
    pub success_std: f64,
    /// Mean cumulative manual resets.
    pub resets_mean: f64,
    /// Standard deviation of the cumulative manual resets.
    pub resets_std: f64,
    /// Mean final distance to the goal.
    pub distance_mean: f64,
    /// Standard deviation of the final distance.
    pub distance_std: f64,
    /// Mean cumulative aborts.
    pub aborts_mean: f64,
    /// Mean cumulative manual resets for irreversible states (trap falls, drops), from
    /// `events.jsonl`.
    pub irreversible_resets_mean: f64,
    /// Mean cumulative manual resets by an algorithm's own rule or after a blow-up.
    pub other_resets_mean: f64,
}

/// Final values of one algorithm over its runs (the Markdown table's row).
#[derive(Debug, Clone, PartialEq)]
pub struct AlgorithmSummary {
    /// Algorithm name.
    pub algorithm: String,
    /// Runs found.
    pub runs: usize,
    /// Env steps of the last evaluation (the minimum over runs).
    pub env_steps: u64,
    /// Final success rate: mean and std over runs.
    pub final_success: (f64, f64),
    /// Success rate averaged over all evaluations (area under the curve): mean and std over runs.
    pub mean_success: (f64, f64),
    /// Final cumulative manual resets: mean and std over runs.
    pub manual_resets: (f64, f64),
    /// Of those, resets for irreversible states (trap falls, drops): mean and std over runs.
    pub irreversible_resets: (f64, f64),
    /// Of those, resets by the algorithm's own rule or after a physics blow-up: mean and std.
    pub other_resets: (f64, f64),
    /// Mean wall time of a run, seconds.
    pub wall_time_s: f64,
}

/// Everything aggregated from one compare directory.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareSummary {
    /// Algorithms in order.
    pub algorithms: Vec<String>,
    /// Per-step rows, algorithm-major, steps ascending.
    pub rows: Vec<SummaryRow>,
    /// Per-algorithm final values.
    pub finals: Vec<AlgorithmSummary>,
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (m, 0.0);
    }
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
    (m, var.sqrt())
}

/// The run directories `out/<algorithm>/seed_*` holding a `metrics.csv`, sorted.
fn run_dirs(out: &Path, algorithm: &str) -> Result<Vec<PathBuf>, PluginError> {
    let dir = out.join(algorithm);
    let rd =
        std::fs::read_dir(&dir).map_err(|e| PluginError::build(format!("reading {}", dir.display()), e))?;
    let mut v: Vec<PathBuf> =
        rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.join("metrics.csv").is_file()).collect();
    v.sort();
    Ok(v)
}

/// Algorithms under `out`: subdirectories holding at least one run, sorted by name.
fn discover(out: &Path) -> Result<Vec<String>, PluginError> {
    let rd =
        std::fs::read_dir(out).map_err(|e| PluginError::build(format!("reading {}", out.display()), e))?;
    let mut v: Vec<String> = rd
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|a| run_dirs(out, a).is_ok_and(|d| !d.is_empty()))
        .collect();
    v.sort();
    Ok(v)
}

/// Reads every run under `out` of `algorithms` (empty: every algorithm directory found) and
/// aggregates them. Algorithms without a finished evaluation are reported with zero runs.
pub fn aggregate_dir(out: &Path, algorithms: &[String]) -> Result<CompareSummary, PluginError> {
    let algorithms = if algorithms.is_empty() { discover(out)? } else { algorithms.to_vec() };
    let mut rows = vec![];
    let mut finals = vec![];
    for a in &algorithms {
        let mut runs: Vec<Vec<MetricsRow>> = vec![];
        let mut resets: Vec<Vec<(u64, bool)>> = vec![];
        for d in run_dirs(out, a).unwrap_or_default() {
            let m = RunDir::read_metrics(&d).map_err(|e| PluginError::build("reading metrics", e))?;
            if !m.is_empty() {
                runs.push(m);
                resets.push(manual_resets(&d));
            }
        }
        let mut steps: Vec<u64> = runs.iter().flat_map(|r| r.iter().map(|m| m.env_step)).collect();
        steps.sort_unstable();
        steps.dedup();
        for &s in &steps {
            let at: Vec<&MetricsRow> =
                runs.iter().filter_map(|r| r.iter().find(|m| m.env_step == s)).collect();
            let causes: Vec<ResetCauses> = runs
                .iter()
                .zip(&resets)
                .filter(|(r, _)| r.iter().any(|m| m.env_step == s))
                .map(|(_, c)| causes_until(c, s))
                .collect();
            let (irreversible_resets_mean, _) =
                mean_std(&causes.iter().map(|c| c.irreversible as f64).collect::<Vec<_>>());
            let (other_resets_mean, _) = mean_std(&causes.iter().map(|c| c.other as f64).collect::<Vec<_>>());
            let col = |f: fn(&MetricsRow) -> f64| at.iter().map(|m| f(m)).collect::<Vec<f64>>();
            let (success_mean, success_std) = mean_std(&col(|m| m.success_rate));
            let (resets_mean, resets_std) = mean_std(&col(|m| m.manual_resets as f64));
            let (distance_mean, distance_std) = mean_std(&col(|m| m.final_distance));
            let (aborts_mean, _) = mean_std(&col(|m| m.aborts as f64));
            rows.push(SummaryRow {
                algorithm: a.clone(),
                env_step: s,
                runs: at.len(),
                success_mean,
                success_std,
                resets_mean,
                resets_std,
                distance_mean,
                distance_std,
                aborts_mean,
                irreversible_resets_mean,
                other_resets_mean,
            });
        }
        let last: Vec<&MetricsRow> = runs.iter().filter_map(|r| r.last()).collect();
        let final_causes: Vec<ResetCauses> = runs
            .iter()
            .zip(&resets)
            .filter_map(|(r, c)| r.last().map(|m| causes_until(c, m.env_step)))
            .collect();
        let per_run_mean: Vec<f64> =
            runs.iter().map(|r| r.iter().map(|m| m.success_rate).sum::<f64>() / r.len() as f64).collect();
        finals.push(AlgorithmSummary {
            algorithm: a.clone(),
            runs: runs.len(),
            env_steps: last.iter().map(|m| m.env_step).min().unwrap_or(0),
            final_success: mean_std(&last.iter().map(|m| m.success_rate).collect::<Vec<_>>()),
            mean_success: mean_std(&per_run_mean),
            manual_resets: mean_std(&last.iter().map(|m| m.manual_resets as f64).collect::<Vec<_>>()),
            irreversible_resets: mean_std(
                &final_causes.iter().map(|c| c.irreversible as f64).collect::<Vec<_>>(),
            ),
            other_resets: mean_std(&final_causes.iter().map(|c| c.other as f64).collect::<Vec<_>>()),
            wall_time_s: mean_std(&last.iter().map(|m| m.wall_time_s).collect::<Vec<_>>()).0,
        });
    }
    Ok(CompareSummary { algorithms, rows, finals })
}

impl CompareSummary {
    /// `summary.csv`: [`SUMMARY_HEADER`] then one line per [`SummaryRow`].
    pub fn to_csv(&self) -> String {
        let mut s = format!("{SUMMARY_HEADER}\n");
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{},{},{},{:.4},{:.4},{:.3},{:.3},{:.4},{:.4},{:.3},{:.3},{:.3}",
                r.algorithm,
                r.env_step,
                r.runs,
                r.success_mean,
                r.success_std,
                r.resets_mean,
                r.resets_std,
                r.distance_mean,
                r.distance_std,
                r.aborts_mean,
                r.irreversible_resets_mean,
                r.other_resets_mean
            );
        }
        s
    }

    /// The Markdown table of final values, one row per algorithm.
    pub fn to_markdown(&self) -> String {
        let mut s = String::from(
            "| algorithm | runs | env steps | final success | mean success (all evals) | manual resets | \
             irreversible / own rule | wall time / run |\n\
             |---|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        let pct = |(m, sd): (f64, f64)| format!("{:.1} ± {:.1} %", 100.0 * m, 100.0 * sd);
        for f in &self.finals {
            if f.runs == 0 {
                let _ = writeln!(s, "| {} | 0 | - | - | - | - | - | - |", f.algorithm);
                continue;
            }
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {:.1} ± {:.1} | {:.1} / {:.1} | {:.0} s |",
                f.algorithm,
                f.runs,
                f.env_steps,
                pct(f.final_success),
                pct(f.mean_success),
                f.manual_resets.0,
                f.manual_resets.1,
                f.irreversible_resets.0,
                f.other_resets.0,
                f.wall_time_s
            );
        }
        s
    }

    /// Writes `summary.csv` and `summary.md` into `out`.
    pub fn write(&self, out: &Path) -> Result<(), PluginError> {
        for (name, text) in [("summary.csv", self.to_csv()), ("summary.md", self.to_markdown())] {
            let p = out.join(name);
            std::fs::write(&p, text)
                .map_err(|e| PluginError::build(format!("writing {}", p.display()), e))?;
        }
        Ok(())
    }
}
