//! From a resolved config to a ready [`Trainer`]: task, envs, agent, supervisor, evaluator, run dir.

use std::path::Path;

use rsa_core::trainer::{ConfigChange, Evaluator, Resumed, RunDir, Supervisor, Trainer};
use rsa_core::{EnvFactory, TaskInfo, stream};

use crate::{ExperimentConfig, PluginError, Registry};

/// Goals drawn from rho_g for the algorithms' goal pool.
const GOAL_POOL: usize = 4096;

/// A built experiment.
pub struct Experiment {
    /// The loop, ready to `run`.
    pub trainer: Trainer,
    /// The task factory (e.g. for rendering).
    pub factory: Box<dyn EnvFactory>,
    /// What the algorithm was told about the task.
    pub task: TaskInfo,
    /// How the run was resumed (with `resume`): the checkpoint, the ones skipped and why.
    pub resumed: Option<Resumed>,
}

impl Experiment {
    /// Builds everything. With `out`, writes `config.toml` there and logs metrics and events;
    /// with `resume`, reopens `out`, restores its newest checkpoint that verifies and cuts its
    /// logs back to that step (the caller writes a changed `config.toml`, see
    /// [`ExperimentConfig::resume_changes`]).
    pub fn build(
        config: &ExperimentConfig,
        registry: &Registry,
        out: Option<&Path>,
        resume: bool,
    ) -> Result<Self, PluginError> {
        let factory = registry.build_task(&config.task)?;
        let seed = config.seed;
        let env = factory.make(seed).map_err(|e| PluginError::build("the task", e))?;
        let eval_env =
            factory.make(seed ^ 0x5eed).map_err(|e| PluginError::build("the evaluation task", e))?;
        let task = TaskInfo::from_factory(
            factory.as_ref(),
            env.as_ref(),
            GOAL_POOL,
            &mut stream(seed, "task/goal_pool"),
        )
        .map_err(|e| PluginError::build("the task's achieved-goal map", e))?;
        let agent = registry.build_agent(config, &task)?;
        let supervisor = Supervisor::new(config.supervisor.clone(), stream(seed, "supervisor"));
        let evaluator = Evaluator::new(eval_env, &config.eval);
        let run_dir = match out {
            Some(p) => Some(
                RunDir::create(p, &config.to_toml()?, resume)
                    .map_err(|e| PluginError::build("the run directory", e))?,
            ),
            None => None,
        };
        let mut trainer = Trainer::new(config.train.clone(), env, agent, supervisor, evaluator, run_dir);
        let mut resumed = None;
        if resume && let Some(p) = out {
            resumed = Some(trainer.resume_from(p).map_err(|e| PluginError::build("the resumed run", e))?);
        }
        Ok(Self { trainer, factory, task, resumed })
    }

    /// Reopens the run in `dir` to go on with `config`: the run's own `config.toml` with at most
    /// the changes [`ExperimentConfig::resume_changes`] allows (more `train.steps`, say). Restores
    /// the newest checkpoint that verifies (see [`Experiment::build`]), then writes the changed
    /// `config.toml` and logs the changes as an event. Returns them too, for the caller to report.
    pub fn resume(
        config: &ExperimentConfig,
        registry: &Registry,
        dir: &Path,
    ) -> Result<(Self, Vec<ConfigChange>), PluginError> {
        let old = Self::saved_config(registry, dir)?;
        let changes = config.resume_changes(&old)?;
        let mut exp = Self::build(config, registry, Some(dir), true)?;
        if let Some(r) = &exp.resumed
            && config.train.steps <= r.env_step
            && !changes.is_empty()
        {
            return Err(PluginError::invalid(
                "train.steps",
                config.train.steps,
                format!("more than the checkpoint's env step {} to train on", r.env_step),
            ));
        }
        if !changes.is_empty() {
            RunDir::write_config(dir, &config.to_toml()?)
                .map_err(|e| PluginError::build("the run's config.toml", e))?;
            exp.trainer
                .log_config_changes(changes.clone())
                .map_err(|e| PluginError::build("the run's events.jsonl", e))?;
        }
        Ok((exp, changes))
    }

    /// The config a run directory was trained with (its `config.toml`).
    pub fn saved_config(registry: &Registry, dir: &Path) -> Result<ExperimentConfig, PluginError> {
        let p = dir.join("config.toml");
        let text = std::fs::read_to_string(&p).map_err(|e| PluginError::build(p.display().to_string(), e))?;
        ExperimentConfig::load(&text, &[], registry)
    }
}
