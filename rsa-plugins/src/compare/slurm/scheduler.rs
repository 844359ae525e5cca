//! The scheduler a sweep talks to: a small trait (submit, look up, cancel) and its Slurm
//! implementation over the `sbatch`, `scontrol` and `scancel` commands (no accounting needed).

use std::ffi::OsString;
use std::io::ErrorKind;
use std::path::Path;
use std::process::{Command, Output};

use crate::PluginError;

/// One job, or one task of a job array, as the scheduler reports it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TaskRecord {
    /// Array task id (`None` for a job that is not an array).
    pub task: Option<usize>,
    /// Slurm's state name: `PENDING`, `RUNNING`, `COMPLETED`, `FAILED`, `CANCELLED`, ...
    pub state: String,
    /// `ExitCode` as `code:signal`.
    pub exit_code: String,
    /// Why it waits or ended, e.g. `Dependency`, `NonZeroExitCode` (`None` is left out).
    pub reason: Option<String>,
}

/// Where a job is in its life, from its [`TaskRecord::state`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobPhase {
    /// Waiting for resources, a dependency, or requeued.
    Queued,
    /// Started and not yet ended (running, completing, suspended).
    Running,
    /// Ended: `ok` only for `COMPLETED`.
    Ended {
        /// Whether it completed with exit code 0.
        ok: bool,
    },
}

impl TaskRecord {
    /// The phase of this record.
    pub fn phase(&self) -> JobPhase {
        match self.state.as_str() {
            "PENDING" | "REQUEUED" | "REQUEUE_HOLD" | "REQUEUE_FED" | "RESV_DEL_HOLD" => JobPhase::Queued,
            "RUNNING" | "COMPLETING" | "CONFIGURING" | "SUSPENDED" | "STOPPED" | "RESIZING" | "SIGNALING"
            | "STAGE_OUT" | "POWER_UP_NODE" | "UPDATE_DB" => JobPhase::Running,
            "COMPLETED" => JobPhase::Ended { ok: true },
            _ => JobPhase::Ended { ok: false },
        }
    }

    /// `STATE (exit code:signal, reason)` for a person.
    pub fn describe(&self) -> String {
        match &self.reason {
            Some(r) => format!("{} (exit {}, {r})", self.state, self.exit_code),
            None => format!("{} (exit {})", self.state, self.exit_code),
        }
    }
}

/// What a sweep needs from a batch scheduler.
pub trait Scheduler {
    /// Submits the batch script `script` (its `#SBATCH` lines say everything) from `workdir`;
    /// returns the job id. A refusal is an error carrying the scheduler's message.
    fn submit(&self, script: &Path, workdir: &Path) -> Result<String, PluginError>;
    /// Every record of job `id` (one per array task, pending tasks expanded), or `None` once the
    /// scheduler has forgotten it (Slurm keeps ended jobs for `MinJobAge` seconds).
    fn job(&self, id: &str) -> Result<Option<Vec<TaskRecord>>, PluginError>;
    /// Cancels job `id` (a whole array, or one task as `<array>_<task>`).
    fn cancel(&self, id: &str) -> Result<(), PluginError>;
    /// Whether submitting can work at all (the commands exist), checked before a sweep directory
    /// is written. Default: nothing to check.
    fn check(&self) -> Result<(), PluginError> {
        Ok(())
    }
}

/// Slurm through its client commands, found on `PATH`; they read `SLURM_CONF` like any client.
#[derive(Debug, Clone, Default)]
pub struct Slurm;

/// What to do when a Slurm command is missing.
const INSTALL_HINT: &str = "not found on PATH; the Slurm backend needs the Slurm client commands \
(sbatch, scontrol, scancel) on the machine that submits (Debian: apt-get install slurm-client; \
`make deps` in this repository installs them), or use the local backend (--backend local)";

fn run(command: &str, args: &[OsString], workdir: Option<&Path>) -> Result<Output, PluginError> {
    let mut c = Command::new(command);
    c.args(args);
    if let Some(w) = workdir {
        c.current_dir(w);
    }
    c.output().map_err(|e| {
        let detail = if e.kind() == ErrorKind::NotFound { INSTALL_HINT.to_string() } else { e.to_string() };
        PluginError::Scheduler { command: command.into(), detail }
    })
}

/// The command's stderr (else stdout), trimmed, and its exit status.
fn failure(command: &str, o: &Output) -> PluginError {
    let err = String::from_utf8_lossy(&o.stderr);
    let out = String::from_utf8_lossy(&o.stdout);
    let msg = if err.trim().is_empty() { out.trim() } else { err.trim() };
    // `sbatch: error: ...` reads `sbatch: error: ...`, not `sbatch: sbatch: error: ...`.
    let msg = msg.strip_prefix(command).and_then(|m| m.strip_prefix(": ")).unwrap_or(msg);
    let status =
        o.status.code().map_or_else(|| "killed by a signal".to_string(), |c| format!("exit code {c}"));
    PluginError::Scheduler { command: command.into(), detail: format!("{msg} ({status})") }
}

impl Scheduler for Slurm {
    fn submit(&self, script: &Path, workdir: &Path) -> Result<String, PluginError> {
        let o = run("sbatch", &["--parsable".into(), script.as_os_str().to_owned()], Some(workdir))?;
        if !o.status.success() {
            return Err(failure("sbatch", &o));
        }
        parse_job_id(&String::from_utf8_lossy(&o.stdout)).ok_or_else(|| PluginError::Scheduler {
            command: "sbatch".into(),
            detail: format!(
                "accepted the job but printed no job id: {:?}",
                String::from_utf8_lossy(&o.stdout).trim()
            ),
        })
    }

    fn job(&self, id: &str) -> Result<Option<Vec<TaskRecord>>, PluginError> {
        let o = run("scontrol", &["-o".into(), "show".into(), "job".into(), id.into()], None)?;
        if !o.status.success() {
            if String::from_utf8_lossy(&o.stderr).contains("Invalid job id") {
                return Ok(None);
            }
            return Err(failure("scontrol", &o));
        }
        Ok(Some(parse_scontrol(&String::from_utf8_lossy(&o.stdout))))
    }

    fn cancel(&self, id: &str) -> Result<(), PluginError> {
        let o = run("scancel", &[id.into()], None)?;
        if o.status.success() { Ok(()) } else { Err(failure("scancel", &o)) }
    }

    fn check(&self) -> Result<(), PluginError> {
        let o = run("sbatch", &["--version".into()], None)?;
        if o.status.success() { Ok(()) } else { Err(failure("sbatch", &o)) }
    }
}

/// The job id of `sbatch --parsable` output: `123` or `123;cluster`.
pub fn parse_job_id(stdout: &str) -> Option<String> {
    let id = stdout.lines().next()?.split(';').next()?.trim();
    (!id.is_empty() && id.bytes().all(|b| b.is_ascii_digit())).then(|| id.to_string())
}

/// The records of `scontrol -o show job` output, one line per job or array task; a line of
/// pending tasks not yet split (`ArrayTaskId=2-5%2`) gives one record per task.
pub fn parse_scontrol(stdout: &str) -> Vec<TaskRecord> {
    let mut v = vec![];
    for line in stdout.lines().filter(|l| l.contains("JobState=")) {
        let field = |key: &str| {
            line.split_whitespace().find_map(|w| w.strip_prefix(key).and_then(|r| r.strip_prefix('=')))
        };
        let state = field("JobState").unwrap_or("UNKNOWN").to_string();
        let exit_code = field("ExitCode").unwrap_or("?").to_string();
        let reason = field("Reason").filter(|r| *r != "None").map(str::to_string);
        let record = |task| TaskRecord {
            task,
            state: state.clone(),
            exit_code: exit_code.clone(),
            reason: reason.clone(),
        };
        match field("ArrayTaskId") {
            None => v.push(record(None)),
            Some(spec) => v.extend(expand_tasks(spec).into_iter().map(|t| record(Some(t)))),
        }
    }
    v
}

/// Largest array task id expanded (Slurm's `MaxArraySize` is at most 4000001).
const MAX_TASK_ID: usize = 4_000_001;

/// Task ids of an array spec: `3`, `0-3`, `1,4-6`, `0-9:2`, with an optional `%N` throttle.
pub fn expand_tasks(spec: &str) -> Vec<usize> {
    let spec = spec.split('%').next().unwrap_or(spec);
    let mut v = vec![];
    for part in spec.split(',') {
        let (range, step) = match part.split_once(':') {
            Some((r, s)) => (r, s.parse::<usize>().unwrap_or(1).max(1)),
            None => (part, 1),
        };
        let (a, b) = match range.split_once('-') {
            Some((a, b)) => (a.parse::<usize>(), b.parse::<usize>()),
            None => (range.parse::<usize>(), range.parse::<usize>()),
        };
        if let (Ok(a), Ok(b)) = (a, b) {
            v.extend((a..=b.min(MAX_TASK_ID)).step_by(step));
        }
    }
    v
}

/// The shortest array spec of sorted, distinct ids: `0-3`, `1,4-6`.
pub fn compress_tasks(ids: &[usize]) -> String {
    let mut parts: Vec<String> = vec![];
    let mut i = 0;
    while i < ids.len() {
        let mut j = i;
        while j + 1 < ids.len() && ids[j + 1] == ids[j] + 1 {
            j += 1;
        }
        parts.push(if j == i { ids[i].to_string() } else { format!("{}-{}", ids[i], ids[j]) });
        i = j + 1;
    }
    parts.join(",")
}
