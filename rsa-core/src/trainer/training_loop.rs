//! The trainer: the only place that calls `Env::step`; it hands each step to the agent, lets the
//! supervisor intervene, evaluates, logs and checkpoints.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::run_dir::{EventKind, LoopEvent};
use super::supervisor::cause_key;
use super::{Evaluator, MetricsRow, Progress, ProgressInfo, RunDir, Summary, Supervisor, TrainerEvent};
use crate::{Agent, AgentEvent, Env, EnvError, EnvEvent, Error, Observation, ResetCause, StepRecord};

/// Configuration of the [`Trainer`] loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainerConfig {
    /// Env steps to train (default: 100000).
    pub steps: u64,
    /// Env steps between evaluations (default: 5000).
    pub eval_every: u64,
    /// Env steps between checkpoints; 0 = never (default: 0).
    pub checkpoint_every: u64,
}

impl Default for TrainerConfig {
    fn default() -> Self {
        Self { steps: 100_000, eval_every: 5_000, checkpoint_every: 0 }
    }
}

/// What a checkpoint stores besides the agent's own bytes.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct LoopState {
    env_step: u64,
    env_state: Vec<f32>,
    supervisor: Supervisor,
    iterations: u64,
    aborts: u64,
    last_success: Option<f64>,
    wall_time_s: f64,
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
            env_state: vec![],
            supervisor: supervisor.clone(),
            iterations: 0,
            aborts: 0,
            last_success: None,
            wall_time_s: 0.0,
        };
        Self { cfg, task, env, agent, supervisor, evaluator, run_dir, state, env_events: Vec::new() }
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
        self.supervisor.manual_reset(self.env.as_mut(), &cause)?;
        if cause != ResetCause::Initial {
            let total = self.supervisor.manual_resets();
            self.log(EventKind::Loop(LoopEvent::ManualReset {
                cause: cause_key(&cause),
                total,
                state: before,
            }))?;
        }
        let obs = self.env.observe();
        self.agent.on_manual_reset(&obs, &cause)
    }

    /// Trains until `cfg.steps` env steps, evaluating every `eval_every` steps (and at the end).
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
        while self.state.env_step < self.cfg.steps {
            self.env.observe_into(&mut obs.state, &mut obs.achieved_goal);
            self.agent.act(&obs, &mut unit)?;
            spec.map_action(&unit, &mut action);
            match self.env.step(&action) {
                Ok(()) => {}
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
            let fb = self.agent.observe(StepRecord {
                obs: &obs,
                action: &unit,
                next_obs: &next,
                env_step: self.state.env_step,
            })?;
            for e in fb.events {
                match e {
                    AgentEvent::GoalSelected { .. } => self.state.iterations += 1,
                    AgentEvent::Abort { .. } => self.state.aborts += 1,
                    AgentEvent::PhaseSwitch { .. } => {}
                }
                self.log(EventKind::Agent(e))?;
            }
            if let Some(rule) = fb.request_reset {
                self.manual_reset(ResetCause::AlgorithmRule(rule))?;
            } else if self.supervisor.needs_reset(self.env.as_ref(), fb.phase_ended) {
                self.manual_reset(ResetCause::Irreversible)?;
            }
            let t = self.state.env_step;
            if t.is_multiple_of(200) {
                progress.update(&info(self, &started));
            }
            if t.is_multiple_of(self.cfg.eval_every) || t == self.cfg.steps {
                self.evaluate(wall0 + started.elapsed().as_secs_f64())?;
                progress.evaluated(&info(self, &started));
            }
            if self.cfg.checkpoint_every > 0 && t.is_multiple_of(self.cfg.checkpoint_every) {
                self.state.wall_time_s = wall0 + started.elapsed().as_secs_f64();
                self.save_checkpoint()?;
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
            wall_time_s: wall0 + started.elapsed().as_secs_f64(),
            run_dir: self.run_dir.as_ref().map(|r| r.path().display().to_string()),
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

    /// Writes `checkpoints/step_<N>/{loop.json, agent.bin}` and returns its directory.
    pub fn save_checkpoint(&mut self) -> Result<Option<PathBuf>, Error> {
        let Some(root) = self.run_dir.as_ref().map(|r| r.path().join("checkpoints")) else {
            return Ok(None);
        };
        let dir = root.join(format!("step_{:010}", self.state.env_step));
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        self.state.env_state = self.env.observe().state;
        self.state.supervisor = self.supervisor.clone();
        let loop_json = serde_json::to_vec(&self.state).map_err(|e| Error::Checkpoint(e.to_string()))?;
        let p = dir.join("loop.json");
        std::fs::write(&p, loop_json).map_err(|e| Error::io(&p, e))?;
        let p = dir.join("agent.bin");
        std::fs::write(&p, self.agent.save_state()?).map_err(|e| Error::io(&p, e))?;
        let path = dir.display().to_string();
        self.log(EventKind::Loop(LoopEvent::Checkpoint { path }))?;
        if let Some(rd) = self.run_dir.as_mut() {
            rd.flush()?;
        }
        Ok(Some(dir))
    }

    /// Restores the latest checkpoint under `run_dir/checkpoints`; returns its env step.
    pub fn resume_from(&mut self, run_dir: &Path) -> Result<u64, Error> {
        let latest = Self::checkpoints(run_dir)?.pop().ok_or_else(|| {
            Error::Checkpoint(format!("no checkpoint under {}", run_dir.join("checkpoints").display()))
        })?;
        self.load_checkpoint(&latest)
    }

    /// The complete checkpoint directories (`loop.json` and `agent.bin` present) under
    /// `run_dir/checkpoints`, oldest first (their names sort by env step).
    pub fn checkpoints(run_dir: &Path) -> Result<Vec<PathBuf>, Error> {
        let root = run_dir.join("checkpoints");
        let mut dirs: Vec<PathBuf> = std::fs::read_dir(&root)
            .map_err(|e| Error::io(&root, e))?
            .filter_map(|e| e.ok())
            .map(|e| e.path())
            .filter(|p| p.join("loop.json").exists() && p.join("agent.bin").exists())
            .collect();
        dirs.sort();
        Ok(dirs)
    }

    /// Restores one checkpoint directory (`checkpoints/step_<N>`, as written by
    /// [`Trainer::save_checkpoint`]): agent, env state, supervisor and counters; returns its env step.
    pub fn load_checkpoint(&mut self, dir: &Path) -> Result<u64, Error> {
        let p = dir.join("loop.json");
        let bytes = std::fs::read(&p).map_err(|e| Error::io(&p, e))?;
        let state: LoopState =
            serde_json::from_slice(&bytes).map_err(|e| Error::Checkpoint(e.to_string()))?;
        let p = dir.join("agent.bin");
        let agent = std::fs::read(&p).map_err(|e| Error::io(&p, e))?;
        self.agent.load_state(&agent)?;
        self.env.set_state(&state.env_state)?;
        self.supervisor = state.supervisor.clone();
        self.state = state;
        Ok(self.state.env_step)
    }
}
