//! The trainer: the only place that calls `Env::step`; it hands each step to the agent, lets the
//! supervisor intervene, evaluates, logs and checkpoints.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::checkpoint_file::{self as file, WriteFault};
use super::run_dir::{ConfigChange, EventKind, LoopEvent, Truncated};
use super::{
    Evaluator, MetricsRow, Progress, ProgressInfo, RunDir, StatWindow, Summary, Supervisor, TrainerEvent,
};
use crate::{Agent, AgentEvent, Env, EnvError, EnvEvent, Error, Observation, ResetCause, StepRecord};

/// Configuration of the [`Trainer`] loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainerConfig {
    /// Env steps to train (default: 100000).
    pub steps: u64,
    /// Env steps between evaluations (default: 5000).
    pub eval_every: u64,
    /// Env steps between checkpoints; 0 = never, except the final one of an interrupted run
    /// (default: 0).
    pub checkpoint_every: u64,
    /// Checkpoints kept in `checkpoints/`: older ones are deleted after each write; 0 = keep all
    /// (default: 5).
    pub keep_checkpoints: usize,
    /// Env steps per window of learner statistics: the mean of every `Stats` value the agent
    /// reported in the window is written to `stats.csv` at its end; 0 = none (default: 1000).
    /// Windows end at multiples of it; after a resume from a checkpoint between two window
    /// ends, the first window covers the steps since the checkpoint only.
    pub stats_every: u64,
}

impl Default for TrainerConfig {
    fn default() -> Self {
        Self {
            steps: 100_000,
            eval_every: 5_000,
            checkpoint_every: 0,
            keep_checkpoints: 5,
            stats_every: 1000,
        }
    }
}

/// What a checkpoint stores besides the agent's own bytes.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct LoopState {
    env_step: u64,
    supervisor: Supervisor,
    iterations: u64,
    aborts: u64,
    last_success: Option<f64>,
    wall_time_s: f64,
    /// The env's observed state at the checkpoint (checks the replay; the fallback without one).
    env_state: Vec<f32>,
    /// The env's observed state right after the last manual reset (which rebuilt its world).
    env_origin: Vec<f32>,
    /// The actions (env units, `action_dim` each) stepped since that reset: replayed from
    /// `env_origin` on load, they rebuild the physics exactly (contacts, solver caches, hidden
    /// coordinates such as the height), which no observed state can.
    env_actions: Vec<f32>,
}

/// The payload of a checkpoint file.
#[derive(Serialize, Deserialize)]
struct CheckpointPayload {
    task: String,
    algorithm: String,
    state: LoopState,
    #[serde(with = "crate::checkpoint::bytes_b64")]
    agent: Vec<u8>,
}

/// How [`Trainer::resume_from`] restored a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Resumed {
    /// The checkpoint file used.
    pub checkpoint: PathBuf,
    /// Its env step.
    pub env_step: u64,
    /// Newer checkpoint files that failed verification (renamed to `*.ckpt.bad`), with why.
    pub skipped: Vec<(PathBuf, String)>,
    /// Whether the env's replay reproduced the saved state bit for bit.
    pub env_exact: bool,
    /// What was cut from the logs.
    pub truncated: Truncated,
}

/// The reset-free training loop.
pub struct Trainer {
    cfg: TrainerConfig,
    task: String,
    env: Box<dyn Env>,
    agent: Box<dyn Agent>,
    supervisor: Supervisor,
    evaluator: Evaluator,
    run_dir: Option<RunDir>,
    state: LoopState,
    /// Scratch for [`Env::drain_events`] (events of the training env only).
    env_events: Vec<EnvEvent>,
    /// Set by a signal handler: finish the step, write a final checkpoint, return.
    stop: Option<Arc<AtomicBool>>,
    /// Env step of the last checkpoint written by this process.
    last_checkpoint: Option<(u64, PathBuf)>,
    /// A kill to simulate while writing the next checkpoint (tests).
    fault: Option<WriteFault>,
    /// The learner statistics of the current `stats_every` window.
    stats: StatWindow,
}

impl Trainer {
    /// A trainer at env step 0. `run_dir` = `None` writes nothing (tests).
    pub fn new(
        cfg: TrainerConfig,
        env: Box<dyn Env>,
        agent: Box<dyn Agent>,
        supervisor: Supervisor,
        evaluator: Evaluator,
        run_dir: Option<RunDir>,
    ) -> Self {
        let task = env.spec().name.clone();
        let state = LoopState {
            env_step: 0,
            supervisor: supervisor.clone(),
            iterations: 0,
            aborts: 0,
            last_success: None,
            wall_time_s: 0.0,
            env_state: vec![],
            env_origin: vec![],
            env_actions: vec![],
        };
        Self {
            cfg,
            task,
            env,
            agent,
            supervisor,
            evaluator,
            run_dir,
            state,
            env_events: Vec::new(),
            stop: None,
            last_checkpoint: None,
            fault: None,
            stats: StatWindow::new(),
        }
    }

    /// A flag that, once set (by a SIGINT/SIGTERM handler), makes [`Trainer::run`] finish the
    /// current env step, write a final checkpoint and return a summary marked `interrupted`.
    pub fn set_stop_flag(&mut self, flag: Arc<AtomicBool>) {
        self.stop = Some(flag);
    }

    /// Simulates a kill at write point `fault` of the next checkpoint (tests of crash safety):
    /// [`Trainer::run`] then fails as a killed process would stop, leaving the files as they are.
    #[cfg(feature = "testing")]
    pub fn inject_checkpoint_fault(&mut self, fault: Option<WriteFault>) {
        self.fault = fault;
    }

    /// Logs config values changed on resume (at the current env step) and flushes the log.
    pub fn log_config_changes(&mut self, changes: Vec<ConfigChange>) -> Result<(), Error> {
        if changes.is_empty() {
            return Ok(());
        }
        self.log(EventKind::Loop(LoopEvent::ConfigChanged { changes }))?;
        match self.run_dir.as_mut() {
            Some(rd) => rd.flush(),
            None => Ok(()),
        }
    }

    /// Env steps done.
    pub fn env_step(&self) -> u64 {
        self.state.env_step
    }

    /// Manual resets so far.
    pub fn manual_resets(&self) -> u64 {
        self.supervisor.manual_resets()
    }

    /// The agent (e.g. for inspection after training).
    pub fn agent_mut(&mut self) -> &mut dyn Agent {
        self.agent.as_mut()
    }

    fn log(&mut self, kind: EventKind) -> Result<(), Error> {
        if let Some(rd) = self.run_dir.as_mut() {
            rd.write_event(&TrainerEvent { step: self.state.env_step, kind })?;
        }
        Ok(())
    }

    fn manual_reset(&mut self, cause: ResetCause) -> Result<(), Error> {
        let before = self.env.observe().state;
        let key = self.supervisor.manual_reset(self.env.as_mut(), &cause)?;
        if cause != ResetCause::Initial && cause != ResetCause::EpisodeEnd {
            let total = self.supervisor.manual_resets();
            self.log(EventKind::Loop(LoopEvent::ManualReset { cause: key, total, state: before }))?;
        }
        let obs = self.env.observe();
        // A reset rebuilds the env's world: from here its state is `obs` plus the actions since.
        self.state.env_origin.clone_from(&obs.state);
        self.state.env_actions.clear();
        self.agent.on_manual_reset(&obs, &cause)
    }

    /// Trains until `cfg.steps` env steps, evaluating every `eval_every` steps (and at the end).
    /// With a stop flag set (see [`Trainer::set_stop_flag`]) it stops after the current step,
    /// writes a final checkpoint and returns a summary with `interrupted` set.
    pub fn run(&mut self, progress: &mut dyn Progress) -> Result<Summary, Error> {
        let spec = self.env.spec().clone();
        let started = Instant::now();
        let wall0 = self.state.wall_time_s;
        let step0 = self.state.env_step;
        if self.state.env_step == 0 {
            self.manual_reset(ResetCause::Initial)?;
        }
        let mut obs = Observation::zeros(&spec);
        let mut next = Observation::zeros(&spec);
        let (mut unit, mut action) = (vec![0.0; spec.action_dim], vec![0.0; spec.action_dim]);
        let info = |s: &Self, t: &Instant| ProgressInfo {
            env_step: s.state.env_step,
            total_steps: s.cfg.steps,
            steps_per_s: (s.state.env_step - step0) as f64 / t.elapsed().as_secs_f64().max(1e-9),
            success_rate: s.state.last_success,
            manual_resets: s.supervisor.manual_resets(),
        };
        let mut interrupted = false;
        while self.state.env_step < self.cfg.steps {
            self.env.observe_into(&mut obs.state, &mut obs.achieved_goal);
            self.agent.act(&obs, &mut unit)?;
            spec.map_action(&unit, &mut action);
            match self.env.step(&action) {
                Ok(()) => self.state.env_actions.extend_from_slice(&action),
                Err(EnvError::PhysicsBlowUp { detail }) => {
                    self.state.env_step += 1;
                    self.log(EventKind::Loop(LoopEvent::PhysicsBlowUp { detail }))?;
                    self.manual_reset(ResetCause::PhysicsBlowUp)?;
                    continue;
                }
                Err(e) => return Err(e.into()),
            }
            self.state.env_step += 1;
            self.env.drain_events(&mut self.env_events);
            if !self.env_events.is_empty() {
                let mut events = std::mem::take(&mut self.env_events);
                for env_event in events.drain(..) {
                    self.log(EventKind::Loop(LoopEvent::Env { env_event }))?;
                }
                self.env_events = events;
            }
            self.env.observe_into(&mut next.state, &mut next.achieved_goal);
            if self.agent.uses_privileged_irreversibility() {
                // LNT's privileged reset reward only (see `Agent::uses_privileged_irreversibility`).
                self.agent.privileged_irreversible(self.env.is_irreversible());
            }
            let fb = self.agent.observe(StepRecord {
                obs: &obs,
                action: &unit,
                next_obs: &next,
                env_step: self.state.env_step,
            })?;
            self.stats.add(&fb.stats);
            for mut e in fb.events {
                match &mut e {
                    AgentEvent::GoalSelected { .. } => self.state.iterations += 1,
                    AgentEvent::Abort { .. } => self.state.aborts += 1,
                    AgentEvent::PhaseSwitch { state, .. } => {
                        if state.is_empty() {
                            state.clone_from(&next.state);
                        }
                    }
                }
                self.log(EventKind::Agent(e))?;
            }
            if let Some(rule) = fb.request_reset {
                let cause = self.supervisor.cause_of_rule(self.env.as_ref(), rule);
                self.manual_reset(cause)?;
            } else if self.supervisor.needs_reset(self.env.as_ref(), fb.phase_ended) {
                self.manual_reset(ResetCause::Irreversible)?;
            } else if fb.episode_reset {
                // The episodic oracle's clock: not a manual reset, and not logged as one.
                self.manual_reset(ResetCause::EpisodeEnd)?;
            }
            let t = self.state.env_step;
            if t.is_multiple_of(200) {
                progress.update(&info(self, &started));
            }
            if t.is_multiple_of(self.cfg.eval_every) || t == self.cfg.steps {
                self.evaluate(wall0 + started.elapsed().as_secs_f64())?;
                progress.evaluated(&info(self, &started));
            }
            if self.cfg.stats_every > 0 && t.is_multiple_of(self.cfg.stats_every) {
                let means = self.stats.take_means();
                if let Some(rd) = self.run_dir.as_mut() {
                    rd.write_stats(t, &means)?;
                }
            }
            if self.cfg.checkpoint_every > 0 && t.is_multiple_of(self.cfg.checkpoint_every) {
                self.state.wall_time_s = wall0 + started.elapsed().as_secs_f64();
                self.save_checkpoint()?;
            }
            // A signal during the last step changes nothing: the run is complete.
            if self.state.env_step < self.cfg.steps
                && self.stop.as_ref().is_some_and(|f| f.load(Ordering::SeqCst))
            {
                interrupted = true;
                break;
            }
        }
        if interrupted {
            let step = self.state.env_step;
            let path = match &self.last_checkpoint {
                Some((s, p)) if *s == step => Some(p.clone()),
                _ => {
                    self.state.wall_time_s = wall0 + started.elapsed().as_secs_f64();
                    self.save_checkpoint()?
                }
            };
            if let Some(p) = path {
                self.log(EventKind::Loop(LoopEvent::Interrupted { checkpoint: p.display().to_string() }))?;
            }
        }
        if let Some(rd) = self.run_dir.as_mut() {
            rd.flush()?;
        }
        let summary = Summary {
            algorithm: self.agent.name().to_string(),
            task: self.task.clone(),
            env_steps: self.state.env_step,
            final_success_rate: self.state.last_success.unwrap_or(0.0),
            manual_resets: self.supervisor.manual_resets(),
            resets_by_cause: self.supervisor.by_cause().to_vec(),
            episode_resets: self.supervisor.episode_resets(),
            wall_time_s: wall0 + started.elapsed().as_secs_f64(),
            run_dir: self.run_dir.as_ref().map(|r| r.path().display().to_string()),
            interrupted,
            last_checkpoint: self.last_checkpoint.as_ref().map(|(_, p)| p.display().to_string()),
        };
        progress.finish(&summary);
        Ok(summary)
    }

    fn evaluate(&mut self, wall_time_s: f64) -> Result<(), Error> {
        let r = self.evaluator.evaluate(self.agent.as_mut())?;
        self.state.last_success = Some(r.success_rate);
        self.log(EventKind::Loop(LoopEvent::Evaluation { success_rate: r.success_rate }))?;
        let row = MetricsRow {
            env_step: self.state.env_step,
            wall_time_s,
            success_rate: r.success_rate,
            final_distance: r.final_distance,
            manual_resets: self.supervisor.manual_resets(),
            iterations: self.state.iterations,
            aborts: self.state.aborts,
        };
        tracing::debug!(
            step = row.env_step,
            success = row.success_rate,
            resets = row.manual_resets,
            "evaluation"
        );
        if let Some(rd) = self.run_dir.as_mut() {
            rd.write_metrics(&row)?;
        }
        Ok(())
    }

    /// Writes `checkpoints/step_<N>.ckpt` atomically (after syncing the logs, so they hold at
    /// least what the checkpoint knows), deletes checkpoints beyond `keep_checkpoints` and returns
    /// the file (`None` without a run directory).
    pub fn save_checkpoint(&mut self) -> Result<Option<PathBuf>, Error> {
        let Some(rd) = self.run_dir.as_mut() else {
            return Ok(None);
        };
        rd.sync()?;
        let root = rd.path().join("checkpoints");
        self.state.env_state = self.env.observe().state;
        self.state.supervisor = self.supervisor.clone();
        let payload = CheckpointPayload {
            task: self.task.clone(),
            algorithm: self.agent.name().to_string(),
            state: self.state.clone(),
            agent: self.agent.save_state()?,
        };
        let bytes = crate::to_bytes(&payload)?;
        let path = file::write_atomic(&root, self.state.env_step, &bytes, self.fault)?;
        self.last_checkpoint = Some((self.state.env_step, path.clone()));
        self.log(EventKind::Loop(LoopEvent::Checkpoint { path: path.display().to_string() }))?;
        self.prune(&root)?;
        if let Some(rd) = self.run_dir.as_mut() {
            rd.flush()?;
        }
        Ok(Some(path))
    }

    /// Deletes the oldest checkpoint files beyond `keep_checkpoints` (0 keeps all).
    fn prune(&self, root: &Path) -> Result<(), Error> {
        let keep = self.cfg.keep_checkpoints;
        if keep == 0 {
            return Ok(());
        }
        let all = list_checkpoints(root)?;
        for old in all.iter().take(all.len().saturating_sub(keep)) {
            std::fs::remove_file(old).map_err(|e| Error::io(old, e))?;
        }
        Ok(())
    }

    /// Restores the newest checkpoint under `run_dir/checkpoints` that verifies (header,
    /// checksums, task and algorithm), renaming newer ones that do not to `*.ckpt.bad`; cuts the
    /// run directory's logs back to its step and logs a `resumed` event.
    pub fn resume_from(&mut self, run_dir: &Path) -> Result<Resumed, Error> {
        let root = run_dir.join("checkpoints");
        file::remove_temporaries(&root);
        let all = Self::checkpoints(run_dir)?;
        let mut skipped: Vec<(PathBuf, String)> = vec![];
        for path in all.iter().rev() {
            match self.restore(path) {
                Ok(env_exact) => {
                    for (bad, why) in &skipped {
                        let name = bad.file_name().and_then(|n| n.to_str()).unwrap_or_default();
                        let to = bad.with_file_name(name.replace(file::SUFFIX, file::BAD_SUFFIX));
                        tracing::warn!("skipped checkpoint {}: {why}", bad.display());
                        let _ = std::fs::rename(bad, &to);
                    }
                    let env_step = self.state.env_step;
                    let truncated = match self.run_dir.as_mut() {
                        Some(rd) => rd.truncate_to(env_step)?,
                        None => Truncated::default(),
                    };
                    self.log(EventKind::Loop(LoopEvent::Resumed {
                        checkpoint: path.display().to_string(),
                        skipped: skipped.iter().map(|(p, w)| format!("{}: {w}", p.display())).collect(),
                        env_exact,
                    }))?;
                    if let Some(rd) = self.run_dir.as_mut() {
                        rd.flush()?;
                    }
                    self.last_checkpoint = Some((env_step, path.clone()));
                    return Ok(Resumed { checkpoint: path.clone(), env_step, skipped, env_exact, truncated });
                }
                Err(why) => skipped.push((path.clone(), why)),
            }
        }
        let mut msg = format!("no usable checkpoint under {}", root.display());
        if skipped.is_empty() {
            msg.push_str(" (none written: train with train.checkpoint_every > 0)");
        }
        for (p, why) in &skipped {
            msg.push_str(&format!("; {}: {why}", p.display()));
        }
        if has_old_format(&root) {
            msg.push_str("; the step_<N>/ directories there are checkpoints of an older rsa (JSON), which this one cannot read");
        }
        Err(Error::Checkpoint(msg))
    }

    /// The checkpoint files (`step_<N>.ckpt`) under `run_dir/checkpoints`, oldest first. They are
    /// verified only when loaded.
    pub fn checkpoints(run_dir: &Path) -> Result<Vec<PathBuf>, Error> {
        list_checkpoints(&run_dir.join("checkpoints"))
    }

    /// Restores one checkpoint file (as written by [`Trainer::save_checkpoint`]): agent, env,
    /// supervisor and counters; returns its env step. The error names the file and the reason.
    pub fn load_checkpoint(&mut self, path: &Path) -> Result<u64, Error> {
        self.restore(path).map_err(|why| Error::Checkpoint(format!("{}: {why}", path.display())))?;
        Ok(self.state.env_step)
    }

    /// Verifies and loads `path`; `Ok(env_exact)`, or why it cannot be used.
    fn restore(&mut self, path: &Path) -> Result<bool, String> {
        let (step, bytes) = file::read_verified(path)?;
        let p: CheckpointPayload =
            crate::from_bytes(&bytes).map_err(|e| format!("unreadable payload: {e}"))?;
        if p.state.env_step != step {
            return Err(format!("header says step {step}, payload {}", p.state.env_step));
        }
        if p.task != self.task || p.algorithm != self.agent.name() {
            return Err(format!(
                "written by {} on {}, this run is {} on {}",
                p.algorithm,
                p.task,
                self.agent.name(),
                self.task
            ));
        }
        self.agent.load_state(&p.agent).map_err(|e| format!("the agent's state does not load: {e}"))?;
        let env_exact =
            self.restore_env(&p.state).map_err(|e| format!("the env's state does not load: {e}"))?;
        self.supervisor = p.state.supervisor.clone();
        self.state = p.state;
        Ok(env_exact)
    }

    /// Replays the actions since the last reset from its state and checks the result against the
    /// saved observation; if they differ (an env whose `set_state` of an observed state does not
    /// rebuild it exactly), falls back to `set_state` of the saved observation. Returns whether
    /// the replay was exact.
    fn restore_env(&mut self, s: &LoopState) -> Result<bool, Error> {
        let n = self.env.spec().action_dim;
        let replayed = !s.env_origin.is_empty()
            && self.env.set_state(&s.env_origin).is_ok()
            && s.env_actions.chunks_exact(n).all(|a| {
                let ok = self.env.step(a).is_ok();
                self.env.drain_events(&mut self.env_events);
                self.env_events.clear();
                ok
            });
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let exact = replayed && bits(&self.env.observe().state) == bits(&s.env_state);
        if !exact {
            tracing::warn!(
                "the env's replay did not reproduce its saved state; set from the saved observation"
            );
            self.env.set_state(&s.env_state)?;
        }
        Ok(exact)
    }
}

/// `step_<N>.ckpt` files in `root`, oldest first.
fn list_checkpoints(root: &Path) -> Result<Vec<PathBuf>, Error> {
    let mut files: Vec<(u64, PathBuf)> = std::fs::read_dir(root)
        .map_err(|e| Error::io(root, e))?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter_map(|p| file::step_of(&p).map(|s| (s, p)))
        .collect();
    files.sort();
    Ok(files.into_iter().map(|(_, p)| p).collect())
}

/// Whether `root` holds checkpoint directories of the JSON format (`step_<N>/loop.json`).
fn has_old_format(root: &Path) -> bool {
    std::fs::read_dir(root).map(|d| d.flatten().any(|e| e.path().join("loop.json").exists())).unwrap_or(false)
}
