//! The run directory: `config.toml` as resolved, `metrics.csv` (one row per evaluation),
//! `events.jsonl` (phase switches, aborts, manual resets), `stats.csv` (learner statistics per
//! window of env steps, long form: `env_step,name,value`) and `checkpoints/`.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::{AgentEvent, Error};

/// One row of `metrics.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetricsRow {
    /// Env steps done.
    pub env_step: u64,
    /// Wall time since the start of the run, seconds.
    pub wall_time_s: f64,
    /// Evaluation success rate.
    pub success_rate: f64,
    /// Mean final distance to the goal in evaluation.
    pub final_distance: f64,
    /// Cumulative manual resets.
    pub manual_resets: u64,
    /// Iterations (goals) begun so far.
    pub iterations: u64,
    /// Forward-phase aborts so far.
    pub aborts: u64,
}

/// CSV header of [`MetricsRow`].
pub const METRICS_HEADER: &str =
    "env_step,wall_time_s,success_rate,final_distance,manual_resets,iterations,aborts";

/// A line of `events.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainerEvent {
    /// Env step at which it happened.
    pub step: u64,
    /// What happened.
    #[serde(flatten)]
    pub kind: EventKind,
}

/// The kinds of logged events.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum EventKind {
    /// From the agent.
    Agent(AgentEvent),
    /// From the trainer and supervisor.
    Loop(LoopEvent),
}

/// Events of the loop itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum LoopEvent {
    /// The supervisor reset the task.
    ManualReset {
        /// Why (`irreversible`, `physics_blow_up`, `rule:...`).
        cause: String,
        /// Cumulative count after this reset.
        total: u64,
        /// State before the reset.
        state: Vec<f32>,
    },
    /// The physics blew up.
    PhysicsBlowUp {
        /// The env's report.
        detail: String,
    },
    /// The task reported an event of its physics (e.g. the ant flipped over).
    Env {
        /// What happened.
        env_event: crate::EnvEvent,
    },
    /// An evaluation ran.
    Evaluation {
        /// Success rate.
        success_rate: f64,
    },
    /// A checkpoint was written.
    Checkpoint {
        /// Path.
        path: String,
    },
    /// The run was resumed from a checkpoint (logged at the checkpoint's step).
    Resumed {
        /// The checkpoint file.
        checkpoint: String,
        /// Newer checkpoint files that failed verification, each with the reason.
        skipped: Vec<String>,
        /// Whether the env was restored bit-exactly (replay verified against the saved state).
        env_exact: bool,
    },
    /// `--set` on resume changed config values from this step on.
    ConfigChanged {
        /// One entry per changed key.
        changes: Vec<ConfigChange>,
    },
    /// SIGINT or SIGTERM: the run stopped after this step and wrote a final checkpoint.
    Interrupted {
        /// The final checkpoint.
        checkpoint: String,
    },
}

/// A config value changed on resume.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConfigChange {
    /// Dotted key, e.g. `train.steps`.
    pub key: String,
    /// The value before (TOML text).
    pub from: String,
    /// The value from now on (TOML text).
    pub to: String,
}

/// CSV header of `stats.csv`: one row per statistic and window (long form, as pandas reads it).
pub const STATS_HEADER: &str = "env_step,name,value";

/// What [`RunDir::truncate_to`] cut from the logs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Truncated {
    /// Rows of `metrics.csv` dropped (after the step, or a torn last line).
    pub metrics_rows: usize,
    /// Lines of `events.jsonl` dropped (after the step, or a torn or unreadable line).
    pub event_lines: usize,
    /// Rows of `stats.csv` dropped (after the step, or a torn last line).
    pub stats_rows: usize,
}

/// Names whose presence marks a directory as a run directory.
const RUN_FILES: [&str; 5] = ["config.toml", "metrics.csv", "events.jsonl", "stats.csv", "checkpoints"];

/// The lock file of a run directory (see [`RunDir::create`]).
pub const LOCK_FILE: &str = ".lock";

/// Attempts (20 ms apart) to take a run directory's lock before it counts as held.
const LOCK_TRIES: u32 = 10;

/// What the lock file at `p` says of its holder (`pid N`), or `unknown`.
fn holder_of(p: &Path) -> String {
    let text = std::fs::read_to_string(p).unwrap_or_default();
    if text.trim().is_empty() { "unknown".into() } else { text.trim().to_string() }
}

/// Writers of a run directory. While one exists it holds an exclusive lock on `.lock` in the
/// directory, so that no second process trains there (a second `--resume` of a running run).
pub struct RunDir {
    path: PathBuf,
    metrics: BufWriter<File>,
    events: BufWriter<File>,
    stats: BufWriter<File>,
    /// The locked `.lock`; the lock goes with the file (when the value is dropped or the process
    /// dies, crashes included).
    _lock: Option<File>,
}

impl RunDir {
    /// Creates (or, with `resume`, reopens for appending) the run directory at `path` and writes
    /// the resolved config (atomically). A resumed run's logs are cut back with
    /// [`RunDir::truncate_to`] once its checkpoint is known.
    ///
    /// First takes the directory's lock ([`LOCK_FILE`], an advisory exclusive file lock that the
    /// OS releases when the process ends, however it ends): [`Error::RunDirInUse`] when another
    /// process holds it. Where the file system cannot lock (some network file systems) it goes on
    /// without and warns.
    pub fn create(path: &Path, resolved_config: &str, resume: bool) -> Result<Self, Error> {
        std::fs::create_dir_all(path.join("checkpoints")).map_err(|e| Error::io(path, e))?;
        let lock = Self::lock(path)?;
        if !resume {
            Self::write_config(path, resolved_config)?;
        }
        let open = |name: &str| -> Result<File, Error> {
            let p = path.join(name);
            OpenOptions::new()
                .create(true)
                .append(resume)
                .write(true)
                .truncate(!resume)
                .open(&p)
                .map_err(|e| Error::io(&p, e))
        };
        let mut metrics = BufWriter::new(open("metrics.csv")?);
        if !resume {
            writeln!(metrics, "{METRICS_HEADER}").map_err(|e| Error::io(path.join("metrics.csv"), e))?;
        }
        let events = BufWriter::new(open("events.jsonl")?);
        let mut stats = BufWriter::new(open("stats.csv")?);
        if !resume {
            writeln!(stats, "{STATS_HEADER}").map_err(|e| Error::io(path.join("stats.csv"), e))?;
        }
        Ok(Self { path: path.to_path_buf(), metrics, events, stats, _lock: lock })
    }

    /// What holds the lock of the run directory at `path` (the `pid N` its `.lock` names), or
    /// `None` when no process trains there (no lock file, or nobody holds it). A read-only probe:
    /// it takes a shared lock for an instant, which [`RunDir::create`] waits out.
    pub fn lock_holder(path: &Path) -> Option<String> {
        let p = path.join(LOCK_FILE);
        let f = File::open(&p).ok()?;
        match f.try_lock_shared() {
            Ok(()) => None,
            Err(TryLockError::WouldBlock) => Some(holder_of(&p)),
            Err(TryLockError::Error(_)) => None,
        }
    }

    /// [`Error::RunDirInUse`] when another process trains in `path` (see [`RunDir::lock_holder`]):
    /// for whatever would delete or rewrite a run directory (`--force`, a cell started over).
    pub fn refuse_if_in_use(path: &Path) -> Result<(), Error> {
        match Self::lock_holder(path) {
            Some(holder) => Err(Error::RunDirInUse { path: path.display().to_string(), holder }),
            None => Ok(()),
        }
    }

    /// Takes the exclusive lock on `path/.lock` and writes this process's id into it.
    fn lock(path: &Path) -> Result<Option<File>, Error> {
        let p = path.join(LOCK_FILE);
        let mut f = OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(&p)
            .map_err(|e| Error::io(&p, e))?;
        // A status probe (`lock_holder`) holds a shared lock for an instant: wait that out.
        let mut tries = 0;
        let got = loop {
            match f.try_lock() {
                Err(TryLockError::WouldBlock) if tries < LOCK_TRIES => {
                    tries += 1;
                    std::thread::sleep(std::time::Duration::from_millis(20));
                }
                other => break other,
            }
        };
        match got {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(Error::RunDirInUse { path: path.display().to_string(), holder: holder_of(&p) });
            }
            Err(TryLockError::Error(e)) if e.kind() == std::io::ErrorKind::Unsupported => {
                tracing::warn!(
                    "{}: this file system cannot lock files; nothing stops a second process from training here",
                    p.display()
                );
                return Ok(None);
            }
            Err(TryLockError::Error(e)) => return Err(Error::io(&p, e)),
        }
        let write = |f: &mut File| -> std::io::Result<()> {
            f.set_len(0)?;
            f.write_all(format!("pid {}\n", std::process::id()).as_bytes())?;
            f.flush()
        };
        write(&mut f).map_err(|e| Error::io(&p, e))?;
        Ok(Some(f))
    }

    /// Whether `path` holds files of a run (`config.toml`, `metrics.csv`, `events.jsonl` or a
    /// non-empty `checkpoints/`): such a directory must be resumed or cleared, never reused.
    pub fn holds_a_run(path: &Path) -> bool {
        RUN_FILES.iter().any(|n| {
            let p = path.join(n);
            if *n == "checkpoints" {
                std::fs::read_dir(&p).map(|mut d| d.next().is_some()).unwrap_or(false)
            } else {
                p.exists()
            }
        })
    }

    /// Replaces `config.toml` atomically (temporary file, fsync, rename, fsync of the directory).
    pub fn write_config(path: &Path, text: &str) -> Result<(), Error> {
        let cfg = path.join("config.toml");
        let tmp = path.join("config.toml.tmp");
        let write = || -> std::io::Result<()> {
            let mut f = File::create(&tmp)?;
            f.write_all(text.as_bytes())?;
            f.sync_all()?;
            std::fs::rename(&tmp, &cfg)
        };
        write().map_err(|e| Error::io(&cfg, e))?;
        super::checkpoint_file::sync_dir(path)
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends a metrics row and flushes.
    pub fn write_metrics(&mut self, r: &MetricsRow) -> Result<(), Error> {
        let p = self.path.join("metrics.csv");
        writeln!(
            self.metrics,
            "{},{:.3},{:.4},{:.4},{},{},{}",
            r.env_step,
            r.wall_time_s,
            r.success_rate,
            r.final_distance,
            r.manual_resets,
            r.iterations,
            r.aborts
        )
        .and_then(|()| self.metrics.flush())
        .map_err(|e| Error::io(&p, e))
    }

    /// Appends the window's statistics at `env_step`, one row each (`NaN`/`inf` written as such).
    /// Names are written as given: keep commas and quotes out of them.
    pub fn write_stats(&mut self, env_step: u64, means: &[(String, f64)]) -> Result<(), Error> {
        let p = self.path.join("stats.csv");
        for (name, v) in means {
            writeln!(self.stats, "{env_step},{name},{v}").map_err(|e| Error::io(&p, e))?;
        }
        Ok(())
    }

    /// Appends an event line.
    pub fn write_event(&mut self, e: &TrainerEvent) -> Result<(), Error> {
        let p = self.path.join("events.jsonl");
        let line = serde_json::to_string(e).map_err(|err| Error::Checkpoint(err.to_string()))?;
        writeln!(self.events, "{line}").map_err(|err| Error::io(&p, err))
    }

    /// Flushes the event log.
    pub fn flush(&mut self) -> Result<(), Error> {
        let p = self.path.clone();
        self.events
            .flush()
            .and_then(|()| self.metrics.flush())
            .and_then(|()| self.stats.flush())
            .map_err(|e| Error::io(p, e))
    }

    /// Flushes both logs and fsyncs them: what they hold survives a crash from here on.
    pub fn sync(&mut self) -> Result<(), Error> {
        self.flush()?;
        let sync = |w: &BufWriter<File>, name: &str| {
            w.get_ref().sync_data().map_err(|e| Error::io(self.path.join(name), e))
        };
        sync(&self.metrics, "metrics.csv")?;
        sync(&self.stats, "stats.csv")?;
        sync(&self.events, "events.jsonl")
    }

    /// Cuts `metrics.csv`, `events.jsonl` and `stats.csv` back to the rows and events of env steps
    /// `<= step` (the state of a checkpoint at `step`), dropping a torn last line (no final newline)
    /// and anything after a line that does not parse; restores a missing CSV header.
    pub fn truncate_to(&mut self, step: u64) -> Result<Truncated, Error> {
        self.flush()?;
        let metrics_rows = cut_csv(&self.path.join("metrics.csv"), &mut self.metrics, METRICS_HEADER, step)?;
        let event_lines = cut_log(&self.path.join("events.jsonl"), step, |line, _| {
            serde_json::from_str::<serde_json::Value>(line).ok()?.get("step")?.as_u64()
        })?;
        let stats_rows = cut_csv(&self.path.join("stats.csv"), &mut self.stats, STATS_HEADER, step)?;
        Ok(Truncated { metrics_rows, event_lines, stats_rows })
    }

    /// Reads `metrics.csv` of a run directory.
    pub fn read_metrics(path: &Path) -> Result<Vec<MetricsRow>, Error> {
        let p = path.join("metrics.csv");
        let text = std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?;
        let mut rows = vec![];
        for (i, line) in text.lines().enumerate().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            let bad = || Error::Checkpoint(format!("{}: line {} is malformed", p.display(), i + 1));
            if f.len() != 7 {
                return Err(bad());
            }
            rows.push(MetricsRow {
                env_step: f[0].parse().map_err(|_| bad())?,
                wall_time_s: f[1].parse().map_err(|_| bad())?,
                success_rate: f[2].parse().map_err(|_| bad())?,
                final_distance: f[3].parse().map_err(|_| bad())?,
                manual_resets: f[4].parse().map_err(|_| bad())?,
                iterations: f[5].parse().map_err(|_| bad())?,
                aborts: f[6].parse().map_err(|_| bad())?,
            });
        }
        Ok(rows)
    }
}

/// [`cut_log`] for a CSV whose first column is the env step under `header`; writes the header
/// through `w` (appending to `path`) when nothing is left of the file.
fn cut_csv(path: &Path, w: &mut BufWriter<File>, header: &str, step: u64) -> Result<usize, Error> {
    let dropped = cut_log(path, step, |line, i| {
        if i == 0 {
            return (line == header).then_some(0);
        }
        line.split(',').next()?.parse::<u64>().ok()
    })?;
    if std::fs::metadata(path).map(|m| m.len() == 0).unwrap_or(true) {
        writeln!(w, "{header}").and_then(|()| w.flush()).map_err(|e| Error::io(path, e))?;
    }
    Ok(dropped)
}

/// Keeps the longest prefix of complete lines of `path` whose `step_of(line, index)` is `<= step`
/// and truncates the rest; returns how many lines (torn ones included) were dropped.
fn cut_log(path: &Path, step: u64, step_of: impl Fn(&str, usize) -> Option<u64>) -> Result<usize, Error> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(Error::io(path, e)),
    };
    let mut keep = 0usize;
    let mut kept_lines = 0usize;
    let mut total = 0usize;
    let mut cutting = false;
    for (i, chunk) in bytes.split_inclusive(|b| *b == b'\n').enumerate() {
        total += 1;
        if cutting {
            continue;
        }
        let complete = chunk.last() == Some(&b'\n');
        let line = std::str::from_utf8(&chunk[..chunk.len() - usize::from(complete)]).ok();
        match line.filter(|_| complete).and_then(|l| step_of(l, i)) {
            Some(s) if s <= step => {
                keep += chunk.len();
                kept_lines += 1;
            }
            _ => cutting = true,
        }
    }
    if keep < bytes.len() {
        let f = OpenOptions::new().write(true).open(path).map_err(|e| Error::io(path, e))?;
        f.set_len(keep as u64).and_then(|()| f.sync_data()).map_err(|e| Error::io(path, e))?;
    }
    Ok(total - kept_lines)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_directory_is_locked_while_its_writers_live() {
        let dir = std::env::temp_dir().join(format!("rsa-run-dir-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let first = RunDir::create(&dir, "", false).expect("first");
        let text = std::fs::read_to_string(dir.join(LOCK_FILE)).expect("lock file");
        assert_eq!(text, format!("pid {}\n", std::process::id()));
        match RunDir::create(&dir, "", true) {
            Err(Error::RunDirInUse { path, holder }) => {
                assert_eq!(
                    (path, holder),
                    (dir.display().to_string(), format!("pid {}", std::process::id()))
                );
            }
            Err(e) => panic!("expected RunDirInUse, got {e}"),
            Ok(_) => panic!("a second writer got the directory"),
        }
        let bare = dir.join("only-a-lock");
        std::fs::create_dir_all(&bare).expect("bare dir");
        std::fs::write(bare.join(LOCK_FILE), "pid 1\n").expect("a stale lock file");
        assert!(!RunDir::holds_a_run(&bare), "a lock file alone is not a run");
        assert_eq!(RunDir::lock_holder(&dir), Some(format!("pid {}", std::process::id())));
        assert!(matches!(RunDir::refuse_if_in_use(&dir), Err(Error::RunDirInUse { .. })));
        drop(first);
        assert_eq!(RunDir::lock_holder(&dir), None, "released with the writers");
        RunDir::refuse_if_in_use(&dir).expect("nobody trains there now");
        let again = RunDir::create(&dir, "", true).expect("free once the first is dropped");
        drop(again);
        std::fs::remove_dir_all(&dir).expect("clean up");
    }
}
