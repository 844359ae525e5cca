//! Handing a sweep to the scheduler: the first submission (every cell as one job array plus an
//! aggregation job after it) and `--resubmit` (the cells not done, plus a fresh aggregation job).
//!
//! Order of writes, so that `sweep.json` always describes what exists: configs and scripts
//! first, then the manifest naming the submission, then `sbatch`, then the manifest again with
//! the job id (or with `sbatch`'s refusal).

use std::path::{Path, PathBuf};

use super::batch_script::{SLURM_DIR, ScriptContext, aggregate_script, cells_script, check_sbatch_path};
use super::cell_status::{CellState, sweep_status};
use super::scheduler::{JobPhase, Scheduler};
use super::sweep_manifest::{MANIFEST_FORMAT, unix_now, write_atomic};
use super::{SlurmConfig, Submission, SweepCell, SweepManifest};
use crate::PluginError;
use crate::compare::ComparePlan;

/// Placeholder for the array's job id in a dry run's aggregation script.
pub const ARRAY_JOB_PLACEHOLDER: &str = "ARRAY_JOB_ID";

/// A batch script: its path relative to the sweep directory and its text.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchScript {
    /// Relative path, e.g. `slurm/cells.0.sh`.
    pub path: String,
    /// The script.
    pub text: String,
}

/// A new sweep for the scheduler: the plan and how to run it.
#[derive(Debug, Clone)]
pub struct SweepRequest<'a> {
    /// Every run, resolved and validated.
    pub plan: &'a ComparePlan,
    /// The compare file's text, saved as `compare.toml`.
    pub compare_text: &'a str,
    /// Site settings (validated).
    pub slurm: SlurmConfig,
    /// The `rsa` binary the jobs run.
    pub rsa: PathBuf,
    /// Title of the figure, if given.
    pub title: Option<String>,
    /// Job name of the array, e.g. `rsa-toy-room`.
    pub job_name: String,
}

/// What `submit` or `resubmit` did (or, in a dry run, would do).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SubmitReport {
    /// Cells submitted (array task ids).
    pub cells: Vec<usize>,
    /// Job id of the cells' array.
    pub array_job: Option<String>,
    /// Job id of the aggregation job.
    pub aggregate_job: Option<String>,
    /// What the aggregation job waits for (`afterok` ids).
    pub dependency: Vec<String>,
    /// An earlier aggregation job cancelled because the new one replaces it.
    pub cancelled_aggregation: Option<String>,
    /// The scripts written (or, in a dry run, that would be).
    pub scripts: Vec<BatchScript>,
}

/// `--cpus-per-task` of a cell: `slurm.cpus_per_task`, or the runs' `threads` when it is 0.
/// Fewer cpus than threads is refused, naming both.
pub fn resolve_cpus(slurm: &SlurmConfig, threads: usize) -> Result<usize, PluginError> {
    match slurm.cpus_per_task {
        0 => Ok(threads.max(1)),
        n if n < threads => Err(PluginError::invalid(
            "compare.slurm.cpus_per_task",
            n,
            format!("at least the runs' `threads` ({threads}), or 0 for that"),
        )),
        n => Ok(n),
    }
}

impl SweepRequest<'_> {
    fn threads(&self) -> usize {
        self.plan.runs.iter().map(|r| r.config.threads).max().unwrap_or(1)
    }

    /// The manifest of this sweep, whose plan was made for `out`, without submissions.
    fn manifest(&self, out: &Path) -> Result<SweepManifest, PluginError> {
        resolve_cpus(&self.slurm, self.threads())?;
        let mut cells = vec![];
        for r in &self.plan.runs {
            let run =
                r.dir.strip_prefix(out).ok().and_then(Path::to_str).map(str::to_string).ok_or_else(|| {
                    PluginError::invalid(
                        "--out",
                        r.dir.display(),
                        format!("a UTF-8 path under {}", out.display()),
                    )
                })?;
            let config = format!("{SLURM_DIR}/cells/{run}.toml");
            cells.push(SweepCell {
                algorithm: r.algorithm.clone(),
                seed: r.seed,
                run,
                config,
                steps: r.config.train.steps,
            });
        }
        Ok(SweepManifest {
            format: MANIFEST_FORMAT,
            algorithms: self.plan.algorithms.clone(),
            title: self.title.clone(),
            job_name: self.job_name.clone(),
            threads: self.threads(),
            rsa: self.rsa.clone(),
            slurm: self.slurm.clone(),
            cells,
            submissions: vec![],
        })
    }

    /// The two scripts a submission into `out` would write, without writing or submitting
    /// anything (the aggregation job's dependency reads [`ARRAY_JOB_PLACEHOLDER`]).
    pub fn dry_run(&self, out: &Path) -> Result<SubmitReport, PluginError> {
        let dir = std::path::absolute(out).map_err(|e| PluginError::sweep(out, e))?;
        check_sbatch_path("--out", &dir)?;
        let m = self.manifest(out)?;
        let ids: Vec<usize> = (0..m.cells.len()).collect();
        let ctx = context(&m, &dir)?;
        let dependency = vec![ARRAY_JOB_PLACEHOLDER.to_string()];
        Ok(SubmitReport {
            scripts: vec![
                BatchScript { path: cells_path(0), text: cells_script(&ctx, &m.cells, &ids, 0) },
                BatchScript {
                    path: aggregate_path(0),
                    text: aggregate_script(&ctx, Some(dependency.join(":").as_str()), m.title.as_deref(), 0),
                },
            ],
            cells: ids,
            dependency,
            ..SubmitReport::default()
        })
    }

    /// Writes the sweep directory `out` (`compare.toml`, `slurm/cells/...` configs, scripts,
    /// `sweep.json`) and submits every cell as one job array and the aggregation job after it.
    /// The caller has checked that `out` holds no earlier runs.
    pub fn submit(&self, out: &Path, scheduler: &dyn Scheduler) -> Result<SubmitReport, PluginError> {
        let abs = std::path::absolute(out).map_err(|e| PluginError::sweep(out, e))?;
        check_sbatch_path("--out", &abs)?;
        // Before anything is written: a machine without sbatch leaves no sweep directory.
        scheduler.check()?;
        let mut m = self.manifest(out)?;
        for d in [abs.clone(), abs.join(SLURM_DIR).join("logs")] {
            std::fs::create_dir_all(&d).map_err(|e| PluginError::sweep(&d, e))?;
        }
        let dir = abs.canonicalize().map_err(|e| PluginError::sweep(&abs, e))?;
        check_sbatch_path("--out", &dir)?;
        write_file(&dir, "compare.toml", self.compare_text)?;
        for (c, r) in m.cells.iter().zip(&self.plan.runs) {
            write_file(&dir, &c.config, &r.config.to_toml()?)?;
        }
        let ids: Vec<usize> = (0..m.cells.len()).collect();
        submit_cells(&dir, &mut m, &ids, vec![], scheduler)
    }
}

fn cells_path(k: usize) -> String {
    format!("{SLURM_DIR}/cells.{k}.sh")
}

fn aggregate_path(k: usize) -> String {
    format!("{SLURM_DIR}/aggregate.{k}.sh")
}

fn context<'a>(m: &'a SweepManifest, dir: &'a Path) -> Result<ScriptContext<'a>, PluginError> {
    Ok(ScriptContext {
        sweep: dir,
        rsa: &m.rsa,
        job_name: &m.job_name,
        slurm: &m.slurm,
        cpus_per_task: resolve_cpus(&m.slurm, m.threads)?,
    })
}

/// Writes `dir/rel` atomically, creating its directory.
fn write_file(dir: &Path, rel: &str, text: &str) -> Result<(), PluginError> {
    let p = dir.join(rel);
    let (parent, name) = match (p.parent(), p.file_name().and_then(|n| n.to_str())) {
        (Some(parent), Some(name)) => (parent.to_path_buf(), name.to_string()),
        _ => return Err(PluginError::sweep(&p, "not a file path")),
    };
    std::fs::create_dir_all(&parent).map_err(|e| PluginError::sweep(&parent, e))?;
    write_atomic(&parent, &name, text.as_bytes()).map_err(|e| PluginError::sweep(&p, e))
}

/// Submits the cells `ids` as submission `k = m.submissions.len()` (none: an aggregation job
/// alone) and an aggregation job after them and after `also_after`, recording each step in
/// `dir/sweep.json`.
fn submit_cells(
    dir: &Path,
    m: &mut SweepManifest,
    ids: &[usize],
    also_after: Vec<String>,
    scheduler: &dyn Scheduler,
) -> Result<SubmitReport, PluginError> {
    let k = m.submissions.len();
    let mut report = SubmitReport { cells: ids.to_vec(), ..SubmitReport::default() };
    let script = if ids.is_empty() {
        None
    } else {
        let text = cells_script(&context(m, dir)?, &m.cells, ids, k);
        let rel = cells_path(k);
        write_file(dir, &rel, &text)?;
        report.scripts.push(BatchScript { path: rel.clone(), text });
        Some(rel)
    };
    m.submissions.push(Submission {
        cells: ids.to_vec(),
        script: script.clone(),
        array_job: None,
        aggregate_script: None,
        aggregate_job: None,
        error: None,
        submitted_unix: unix_now(),
    });
    m.save(dir)?;
    let mut dependency = also_after;
    if let Some(rel) = &script {
        match scheduler.submit(&dir.join(rel), dir) {
            Ok(id) => {
                report.array_job = Some(id.clone());
                dependency.insert(0, id.clone());
                set_last(m, |s| s.array_job = Some(id));
                m.save(dir)?;
            }
            Err(e) => {
                set_last(m, |s| s.error = Some(e.to_string()));
                m.save(dir)?;
                return Err(e);
            }
        }
    }
    let dep = (!dependency.is_empty()).then(|| dependency.join(":"));
    let text = aggregate_script(&context(m, dir)?, dep.as_deref(), m.title.as_deref(), k);
    let rel = aggregate_path(k);
    write_file(dir, &rel, &text)?;
    report.scripts.push(BatchScript { path: rel.clone(), text });
    set_last(m, |s| s.aggregate_script = Some(rel.clone()));
    m.save(dir)?;
    report.dependency = dependency;
    match scheduler.submit(&dir.join(&rel), dir) {
        Ok(id) => {
            report.aggregate_job = Some(id.clone());
            set_last(m, |s| s.aggregate_job = Some(id));
            m.save(dir)?;
            Ok(report)
        }
        Err(e) => {
            set_last(m, |s| s.error = Some(format!("aggregation job: {e}")));
            m.save(dir)?;
            let cells = match &report.array_job {
                Some(id) => format!("the {} cells are submitted as job array {id}, but ", ids.len()),
                None => String::new(),
            };
            Err(PluginError::Scheduler {
                command: "sbatch".into(),
                detail: format!(
                    "{cells}the aggregation job was refused: {e}; `rsa compare --resubmit {}` submits a new one",
                    dir.display()
                ),
            })
        }
    }
}

fn set_last(m: &mut SweepManifest, f: impl FnOnce(&mut Submission)) {
    if let Some(s) = m.submissions.last_mut() {
        f(s);
    }
}

/// `--resubmit`: submits the cells of `dir` that are failed or missing (each resumes from its
/// checkpoint if it has one) and a new aggregation job after them and after the cells still
/// queued or running. An earlier aggregation job still queued is cancelled (the new one
/// replaces it). With every cell done and `summary.csv` written, nothing is submitted.
///
/// `slurm` and `rsa` replace the manifest's (say, a longer time limit for cells that timed out).
/// With `dry_run` the scripts are returned and nothing is written, cancelled or submitted.
pub fn resubmit(
    dir: &Path,
    slurm: SlurmConfig,
    rsa: PathBuf,
    scheduler: &dyn Scheduler,
    dry_run: bool,
) -> Result<SubmitReport, PluginError> {
    slurm.validate()?;
    let dir = dir.canonicalize().map_err(|e| PluginError::sweep(dir, e))?;
    check_sbatch_path("the sweep directory", &dir)?;
    let status = sweep_status(&dir, scheduler)?;
    let mut m = status.manifest.clone();
    m.slurm = slurm;
    m.rsa = rsa;
    let redo: Vec<usize> = status
        .cells
        .iter()
        .filter(|c| matches!(c.state, CellState::Failed | CellState::Missing))
        .map(|c| c.cell)
        .collect();
    for &i in &redo {
        let p = dir.join(&m.cells[i].config);
        if !p.is_file() {
            return Err(PluginError::sweep(&p, "the cell's config is gone; it cannot be resubmitted"));
        }
    }
    let active: Vec<String> =
        status.cells.iter().filter(|c| c.state.is_active()).filter_map(|c| c.job.clone()).collect();
    let aggregation_queued =
        status.aggregation.record.as_ref().is_some_and(|r| r.phase() == JobPhase::Queued);
    let nothing = if redo.is_empty() && active.is_empty() {
        status.aggregation.summary
    } else {
        redo.is_empty() && aggregation_queued
    };
    if nothing {
        return Ok(SubmitReport::default());
    }
    if dry_run {
        let k = m.submissions.len();
        let ctx = context(&m, &dir)?;
        let mut report = SubmitReport { cells: redo.clone(), ..SubmitReport::default() };
        let mut dependency = active;
        if !redo.is_empty() {
            report
                .scripts
                .push(BatchScript { path: cells_path(k), text: cells_script(&ctx, &m.cells, &redo, k) });
            dependency.insert(0, ARRAY_JOB_PLACEHOLDER.into());
        }
        let dep = (!dependency.is_empty()).then(|| dependency.join(":"));
        report.scripts.push(BatchScript {
            path: aggregate_path(k),
            text: aggregate_script(&ctx, dep.as_deref(), m.title.as_deref(), k),
        });
        report.dependency = dependency;
        return Ok(report);
    }
    scheduler.check()?;
    let mut cancelled = None;
    if aggregation_queued && let Some(id) = &status.aggregation.job {
        scheduler.cancel(id)?;
        cancelled = Some(id.clone());
    }
    let mut report = submit_cells(&dir, &mut m, &redo, active, scheduler)?;
    report.cancelled_aggregation = cancelled;
    Ok(report)
}
