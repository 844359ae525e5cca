//! The compare file: a base experiment (the usual schema, without `[algorithm]`) plus a
//! `[compare]` table naming the algorithms, the seeds and per-algorithm parameters.
//!
//! ```toml
//! [compare]
//! algorithms = ["rsa", "lnt", "r3l-mg"]
//! seeds = [0, 1, 2, 3, 4]
//! jobs = 2                      # parallel runs (default: the number of cores)
//! order = "seed"                # run the algorithms of seed 0 first, then seed 1 (default: "algorithm")
//! [compare.params.lnt]          # merged into `[algorithm]` of the lnt runs
//! q_min = -25.0
//! [task]
//! kind = "point-imaze-trap"
//! # ... forward_policy, reset_policy, estimator, successor_features, explorer
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::slurm::SlurmConfig;
use crate::{Experiment, ExperimentConfig, PluginError, PluginKind, Registry, apply_override, closest};

/// The `[compare]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompareSection {
    /// Registered algorithm names, each run with every seed (required, non-empty, distinct).
    pub algorithms: Vec<String>,
    /// Run seeds (default: `[0, 1, 2, 3, 4]`).
    #[serde(default = "five_seeds")]
    pub seeds: Vec<u64>,
    /// Runs in parallel; 0 = the number of cores (default: 0).
    #[serde(default)]
    pub jobs: usize,
    /// The order the runs start in (default: `algorithm`).
    #[serde(default)]
    pub order: RunOrder,
    /// Per-algorithm parameters, merged into that algorithm's `[algorithm]` section.
    #[serde(default)]
    pub params: BTreeMap<String, toml::Table>,
    /// Scheduler settings of `--backend slurm` (partition, account, time, ...; default: the
    /// site's defaults). Checked whatever the backend.
    #[serde(default)]
    pub slurm: SlurmConfig,
}

/// The order of a sweep's runs: which cells finish first when the sweep is cut short.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", try_from = "String")]
pub enum RunOrder {
    /// Every seed of the first algorithm, then of the next (the default).
    #[default]
    Algorithm,
    /// Every algorithm of the first seed, then of the next: the cells of one seed finish together,
    /// so a sweep stopped part-way (a session's end) leaves complete pairs by seed.
    Seed,
}

impl TryFrom<String> for RunOrder {
    type Error = String;
    fn try_from(name: String) -> Result<Self, String> {
        match name.as_str() {
            "algorithm" => Ok(RunOrder::Algorithm),
            "seed" => Ok(RunOrder::Seed),
            _ => Err(format!("compare.order = {name:?}: must be \"algorithm\" or \"seed\"")),
        }
    }
}

fn five_seeds() -> Vec<u64> {
    vec![0, 1, 2, 3, 4]
}

/// A parsed compare file: the section and the base experiment table.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareConfig {
    /// What to compare.
    pub compare: CompareSection,
    /// Everything else: the experiment every run shares.
    pub base: toml::Table,
}

/// One run of the plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedRun {
    /// Algorithm name.
    pub algorithm: String,
    /// Run seed.
    pub seed: u64,
    /// The resolved experiment.
    pub config: ExperimentConfig,
    /// Its run directory.
    pub dir: PathBuf,
    /// Go on from the newest checkpoint in `dir` instead of starting (`rsa compare --resume`;
    /// the plan sets `false`).
    pub resume: bool,
}

/// Every run, resolved and validated before anything starts.
#[derive(Debug, Clone, PartialEq)]
pub struct ComparePlan {
    /// Runs in `compare.order` (algorithm-major by default).
    pub runs: Vec<PlannedRun>,
    /// Parallel runs (resolved: never 0).
    pub jobs: usize,
    /// Algorithms in the order given.
    pub algorithms: Vec<String>,
}

impl ComparePlan {
    /// Builds the first run of each algorithm without a run directory, so that an error only
    /// construction finds (a goal of the wrong dimension, a network the task cannot feed) stops
    /// the sweep before a scheduler queues it, not hours later on a compute node.
    pub fn preflight(&self, registry: &Registry) -> Result<(), PluginError> {
        for a in &self.algorithms {
            if let Some(run) = self.runs.iter().find(|r| &r.algorithm == a) {
                Experiment::build(&run.config, registry, None, false).map_err(|e| PluginError::Build {
                    what: format!("{a} seed {}", run.seed),
                    detail: e.to_string(),
                })?;
            }
        }
        Ok(())
    }
}

impl CompareConfig {
    /// Parses the compare file and applies `key.path=value` overrides to the base experiment
    /// (`compare.*` keys override the `[compare]` table).
    pub fn parse(text: &str, overrides: &[String]) -> Result<Self, PluginError> {
        let mut table: toml::Table =
            text.parse().map_err(|e: toml::de::Error| PluginError::Parse(e.to_string()))?;
        for o in overrides {
            apply_override(&mut table, o)?;
        }
        let section = table.remove("compare").ok_or_else(|| {
            PluginError::invalid("compare", "missing", "a [compare] table with `algorithms = [...]`")
        })?;
        let compare: CompareSection = section
            .try_into()
            .map_err(|e: toml::de::Error| PluginError::Parse(format!("[compare]: {}", e.message())))?;
        if table.contains_key("algorithm") {
            return Err(PluginError::invalid(
                "algorithm",
                "a table",
                "not allowed in a compare file; put algorithm parameters under [compare.params.<name>]",
            ));
        }
        let cfg = Self { compare, base: table };
        cfg.validate()?;
        Ok(cfg)
    }

    /// The compare file as resolved (the overrides applied), as TOML text that [`Self::parse`]
    /// reads back to the same config.
    pub fn to_toml(&self) -> Result<String, PluginError> {
        let mut table = self.base.clone();
        let section = toml::Table::try_from(&self.compare)
            .map_err(|e| PluginError::Parse(format!("[compare]: {e}")))?;
        table.insert("compare".into(), toml::Value::Table(section));
        toml::to_string(&table).map_err(|e| PluginError::Parse(e.to_string()))
    }

    fn validate(&self) -> Result<(), PluginError> {
        let c = &self.compare;
        if c.algorithms.is_empty() {
            return Err(PluginError::invalid("compare.algorithms", "[]", "at least one algorithm name"));
        }
        if c.seeds.is_empty() {
            return Err(PluginError::invalid("compare.seeds", "[]", "at least one seed"));
        }
        for (i, a) in c.algorithms.iter().enumerate() {
            if c.algorithms[..i].contains(a) {
                return Err(PluginError::invalid("compare.algorithms", a, "distinct names"));
            }
        }
        for (i, s) in c.seeds.iter().enumerate() {
            if c.seeds[..i].contains(s) {
                return Err(PluginError::invalid("compare.seeds", s, "distinct seeds"));
            }
        }
        c.slurm.validate()
    }

    /// The experiment of one (algorithm, seed), resolved against `registry`.
    pub fn experiment(
        &self,
        algorithm: &str,
        seed: u64,
        registry: &Registry,
    ) -> Result<ExperimentConfig, PluginError> {
        let mut t = self.base.clone();
        let mut alg = self.compare.params.get(algorithm).cloned().unwrap_or_default();
        alg.insert("kind".into(), toml::Value::String(algorithm.into()));
        t.insert("algorithm".into(), toml::Value::Table(alg));
        t.insert("seed".into(), toml::Value::Integer(seed as i64));
        let text = toml::to_string(&t).map_err(|e| PluginError::Parse(e.to_string()))?;
        ExperimentConfig::load(&text, &[], registry)
    }

    /// Resolves every run (an error in any run's config stops everything before it starts).
    /// Run directories are `out/<algorithm>/seed_<seed>`.
    pub fn plan(&self, registry: &Registry, out: &Path) -> Result<ComparePlan, PluginError> {
        // Parameters of an algorithm left out of `algorithms` (say, narrowed with `--set`) are
        // kept and still checked, so that a typo in them never waits for the day they are used.
        for name in self.compare.params.keys().filter(|k| !self.compare.algorithms.contains(k)) {
            let known = registry.names(PluginKind::Algorithm);
            if !known.contains(name) {
                return Err(PluginError::UnknownPlugin {
                    field: format!("compare.params.{name}"),
                    kind: PluginKind::Algorithm.name(),
                    name: name.clone(),
                    suggestion: closest(name, &known),
                    known,
                });
            }
            let seed = self.compare.seeds.first().copied().unwrap_or_default();
            self.experiment(name, seed, registry)?;
        }
        let c = &self.compare;
        let cells: Vec<(&String, u64)> = match c.order {
            RunOrder::Algorithm => {
                c.algorithms.iter().flat_map(|a| c.seeds.iter().map(move |&s| (a, s))).collect()
            }
            RunOrder::Seed => {
                c.seeds.iter().flat_map(|&s| c.algorithms.iter().map(move |a| (a, s))).collect()
            }
        };
        let mut runs = Vec::with_capacity(cells.len());
        for (a, seed) in cells {
            let config = self.experiment(a, seed, registry)?;
            let dir = out.join(a).join(format!("seed_{seed}"));
            runs.push(PlannedRun { algorithm: a.clone(), seed, config, dir, resume: false });
        }
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let jobs = if self.compare.jobs == 0 { cores } else { self.compare.jobs };
        Ok(ComparePlan {
            jobs: jobs.min(runs.len()).max(1),
            runs,
            algorithms: self.compare.algorithms.clone(),
        })
    }
}
