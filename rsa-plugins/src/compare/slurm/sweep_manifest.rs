//! `sweep.json`: the cells of a Slurm sweep and every submission's job ids, written atomically
//! before and after each `sbatch` so that `rsa compare --status` can always read it.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::SlurmConfig;
use crate::PluginError;

/// File name of the manifest inside the sweep directory.
pub const MANIFEST_FILE: &str = "sweep.json";
/// Format version written into [`SweepManifest::format`].
pub const MANIFEST_FORMAT: u32 = 1;

/// One cell: an (algorithm, seed) run. Its array task id is its index in
/// [`SweepManifest::cells`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepCell {
    /// Algorithm name.
    pub algorithm: String,
    /// Run seed.
    pub seed: u64,
    /// Run directory, relative to the sweep directory (`<algorithm>/seed_<n>`).
    pub run: String,
    /// The resolved experiment `rsa train --config` reads, relative to the sweep directory.
    pub config: String,
    /// Env steps of a finished run (`train.steps`).
    pub steps: u64,
}

/// One `sbatch` of cells (the first submission or a `--resubmit`) and its aggregation job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Submission {
    /// Indices of the cells submitted (= their array task ids).
    pub cells: Vec<usize>,
    /// The cells' batch script, relative to the sweep directory (`None`: an aggregation job
    /// alone).
    pub script: Option<String>,
    /// Job id of the array; `None` until `sbatch` accepted it.
    pub array_job: Option<String>,
    /// The aggregation job's batch script, relative to the sweep directory.
    pub aggregate_script: Option<String>,
    /// Job id of the aggregation job; `None` until `sbatch` accepted it.
    pub aggregate_job: Option<String>,
    /// Why `sbatch` refused this submission's array or aggregation job (its message), if it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Seconds since the Unix epoch when it was written.
    pub submitted_unix: u64,
}

/// Everything `--status` and `--resubmit` need to know about a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepManifest {
    /// [`MANIFEST_FORMAT`].
    pub format: u32,
    /// Algorithms in the compare file's order (the summary's order).
    pub algorithms: Vec<String>,
    /// Title of the figure the aggregation job draws, if one was given.
    pub title: Option<String>,
    /// Job name of the cells' arrays (the aggregation jobs add `-aggregate`).
    pub job_name: String,
    /// The most `threads` of any cell (what `cpus_per_task = 0` resolves to).
    pub threads: usize,
    /// The `rsa` binary of the latest submission.
    pub rsa: PathBuf,
    /// The scheduler settings of the latest submission.
    pub slurm: SlurmConfig,
    /// Every cell of the sweep, in plan order.
    pub cells: Vec<SweepCell>,
    /// Every submission, oldest first.
    pub submissions: Vec<Submission>,
}

impl SweepManifest {
    /// Reads `dir/sweep.json`.
    pub fn load(dir: &Path) -> Result<Self, PluginError> {
        let p = dir.join(MANIFEST_FILE);
        let text = std::fs::read_to_string(&p).map_err(|e| {
            let hint = if e.kind() == std::io::ErrorKind::NotFound {
                " (not a sweep submitted with `rsa compare --backend slurm`)"
            } else {
                ""
            };
            PluginError::sweep(&p, format!("{e}{hint}"))
        })?;
        let m: Self = serde_json::from_str(&text).map_err(|e| PluginError::sweep(&p, e))?;
        if m.format != MANIFEST_FORMAT {
            return Err(PluginError::sweep(
                &p,
                format!("format {} (this rsa reads format {MANIFEST_FORMAT})", m.format),
            ));
        }
        if let Some(s) = m.submissions.iter().find(|s| s.cells.iter().any(|&c| c >= m.cells.len())) {
            let what = s.script.as_deref().unwrap_or("of an aggregation job");
            return Err(PluginError::sweep(&p, format!("submission {what} names a cell out of range")));
        }
        Ok(m)
    }

    /// Writes `dir/sweep.json` atomically: a temporary file, fsync, rename, fsync of `dir`. A
    /// reader sees the old manifest or the new one, never a torn one.
    pub fn save(&self, dir: &Path) -> Result<(), PluginError> {
        let p = dir.join(MANIFEST_FILE);
        let text = serde_json::to_string_pretty(self).map_err(|e| PluginError::sweep(&p, e))?;
        write_atomic(dir, MANIFEST_FILE, text.as_bytes()).map_err(|e| PluginError::sweep(&p, e))
    }

    /// The latest submission holding cell `i` and its position, if any.
    pub fn latest_submission(&self, i: usize) -> Option<(usize, &Submission)> {
        self.submissions.iter().enumerate().rev().find(|(_, s)| s.cells.contains(&i))
    }
}

/// Writes `dir/name` through `dir/name.tmp` (fsync, rename, fsync of `dir`).
pub(crate) fn write_atomic(dir: &Path, name: &str, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = dir.join(format!("{name}.tmp"));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, dir.join(name))?;
        std::fs::File::open(dir)?.sync_all()
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Seconds since the Unix epoch (0 if the clock is before it).
pub(crate) fn unix_now() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs())
}
