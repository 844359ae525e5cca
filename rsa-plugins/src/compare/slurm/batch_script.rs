//! The two batch scripts of a submission: the cells' job array (one task per cell, each an
//! `rsa train` into its run directory, resumed when it has a checkpoint) and the aggregation job.

use std::fmt::Write as _;
use std::path::Path;

use super::scheduler::compress_tasks;
use super::{SlurmConfig, SweepCell};
use crate::PluginError;

/// Directory of the batch scripts, cell configs and job logs inside the sweep directory.
pub const SLURM_DIR: &str = "slurm";

/// What both scripts share.
#[derive(Debug, Clone, Copy)]
pub struct ScriptContext<'a> {
    /// The sweep directory, absolute (on the shared filesystem).
    pub sweep: &'a Path,
    /// The `rsa` binary the jobs run.
    pub rsa: &'a Path,
    /// Job name of the array; the aggregation job adds `-aggregate`.
    pub job_name: &'a str,
    /// Site settings.
    pub slurm: &'a SlurmConfig,
    /// `--cpus-per-task` of a cell (resolved: never 0).
    pub cpus_per_task: usize,
}

/// The log of cell `cell` run by array job `job`, relative to the sweep directory (the
/// cells' `--output` pattern; Slurm creates it when the task starts).
pub fn cell_log(cell: usize, job: &str) -> String {
    format!("{SLURM_DIR}/logs/cell_{cell}.job_{job}.out")
}

/// [`cell_log`] as an sbatch `--output` pattern (`%a` the task id, `%A` the array's job id).
fn cell_log_pattern() -> String {
    format!("{SLURM_DIR}/logs/cell_%a.job_%A.out")
}

/// `s` as one single-quoted shell word.
pub fn sh_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// Checks that `p` can stand unquoted in an `#SBATCH` line (sbatch does not unquote them) and
/// in a `--output` pattern (where `%` is special).
pub fn check_sbatch_path(what: &str, p: &Path) -> Result<(), PluginError> {
    let ok = p.to_str().is_some_and(|s| !s.chars().any(|c| c.is_whitespace() || "'\"\\%".contains(c)));
    if ok {
        Ok(())
    } else {
        Err(PluginError::invalid(
            what,
            p.display(),
            "a path without spaces, quotes, backslashes or % (it goes into #SBATCH lines); pick another --out",
        ))
    }
}

fn site_lines(s: &mut String, slurm: &SlurmConfig, time: Option<&str>, cpus: usize, name: &str) {
    let _ = writeln!(s, "#SBATCH --job-name={name}");
    if let Some(p) = &slurm.partition {
        let _ = writeln!(s, "#SBATCH --partition={p}");
    }
    if let Some(a) = &slurm.account {
        let _ = writeln!(s, "#SBATCH --account={a}");
    }
    if let Some(t) = time {
        let _ = writeln!(s, "#SBATCH --time={t}");
    }
    let _ = writeln!(s, "#SBATCH --ntasks=1");
    let _ = writeln!(s, "#SBATCH --cpus-per-task={cpus}");
    if let Some(m) = &slurm.mem {
        let _ = writeln!(s, "#SBATCH --mem={m}");
    }
    for o in slurm.extra_options() {
        let _ = writeln!(s, "#SBATCH {o}");
    }
}

/// The job array of the cells `ids` (indices into `cells`, = array task ids): task `i` runs
/// `rsa train` for cell `i`, with `--resume` when its run directory holds a checkpoint (a cell
/// cancelled, timed out or requeued goes on from where it stopped), else from its config.
pub fn cells_script(ctx: &ScriptContext, cells: &[SweepCell], ids: &[usize], submission: usize) -> String {
    let sweep = ctx.sweep.display().to_string();
    let mut s = String::from("#!/bin/bash\n");
    let n = if ids.len() == 1 { "1 cell".to_string() } else { format!("{} cells", ids.len()) };
    let _ = writeln!(s, "# rsa compare: {n} of the sweep {sweep} (submission {submission}).");
    let _ = writeln!(s, "# One array task per cell; the task id is the cell's index in sweep.json.");
    let throttle =
        if ctx.slurm.max_parallel > 0 { format!("%{}", ctx.slurm.max_parallel) } else { String::new() };
    let _ = writeln!(s, "#SBATCH --array={}{throttle}", compress_tasks(ids));
    let _ = writeln!(s, "#SBATCH --output={sweep}/{}", cell_log_pattern());
    site_lines(&mut s, ctx.slurm, ctx.slurm.time.as_deref(), ctx.cpus_per_task, ctx.job_name);
    let _ = writeln!(s, "\nset -u");
    let _ = writeln!(s, "RSA={}", sh_quote(&ctx.rsa.display().to_string()));
    let _ = writeln!(s, "SWEEP={}", sh_quote(&sweep));
    let _ = writeln!(s, "case \"${{SLURM_ARRAY_TASK_ID:-}}\" in");
    for &i in ids {
        if let Some(c) = cells.get(i) {
            let _ = writeln!(s, "  {i}) RUN={}; CONFIG={} ;;", sh_quote(&c.run), sh_quote(&c.config));
        }
    }
    let _ = writeln!(
        s,
        "  *) echo \"rsa compare: no cell ${{SLURM_ARRAY_TASK_ID:-(unset)}} in this script\" >&2; exit 2 ;;"
    );
    s.push_str("esac\n");
    s.push_str(
        "# A checkpoint means the cell ran before (cancelled, timed out, preempted): go on from it.\n\
         if compgen -G \"$SWEEP/$RUN/checkpoints/*.ckpt\" > /dev/null; then\n  \
         exec \"$RSA\" train --quiet --resume \"$SWEEP/$RUN\"\n\
         fi\n\
         exec \"$RSA\" train --quiet --config \"$SWEEP/$CONFIG\" --out \"$SWEEP/$RUN\" --force\n",
    );
    s
}

/// The aggregation job: after every job in `dependency` (`afterok` ids joined by `:`; `None`:
/// at once) ended well, `rsa compare --aggregate` writes `summary.csv`, `summary.md` and
/// `summary.png`. If one failed, Slurm cancels it (`--kill-on-invalid-dep=yes`) instead of
/// keeping it pending forever.
pub fn aggregate_script(
    ctx: &ScriptContext,
    dependency: Option<&str>,
    title: Option<&str>,
    submission: usize,
) -> String {
    let sweep = ctx.sweep.display().to_string();
    let mut s = String::from("#!/bin/bash\n");
    let _ = writeln!(s, "# rsa compare: aggregation of the sweep {sweep} (submission {submission}).");
    if let Some(d) = dependency {
        let _ = writeln!(s, "#SBATCH --dependency=afterok:{d}");
        let _ = writeln!(s, "#SBATCH --kill-on-invalid-dep=yes");
    }
    let _ = writeln!(s, "#SBATCH --output={sweep}/{SLURM_DIR}/logs/aggregate.job_%j.out");
    let name = format!("{}-aggregate", ctx.job_name);
    let slurm = SlurmConfig { mem: None, ..ctx.slurm.clone() };
    site_lines(&mut s, &slurm, Some(&ctx.slurm.aggregate_time), 1, &name);
    let title = title.map(|t| format!(" --title {}", sh_quote(t))).unwrap_or_default();
    let _ = writeln!(
        s,
        "\nexec {} compare --aggregate {}{title}",
        sh_quote(&ctx.rsa.display().to_string()),
        sh_quote(&sweep)
    );
    s
}
