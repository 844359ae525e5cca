//! The experiment config schema: one TOML file, `deny_unknown_fields` everywhere, defaults for
//! everything but the plugin names, validation that names the field and the allowed values.

use rsa_core::trainer::{ConfigChange, EvaluatorConfig, SupervisorConfig, TrainerConfig};
use serde::{Deserialize, Serialize};

use crate::{PluginError, PluginKind, Registry};

/// A plugin section: `kind = "name"` plus that plugin's own parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PluginSection {
    /// Registered plugin name.
    pub kind: String,
    /// The plugin's parameters (merged over its defaults when resolved).
    #[serde(flatten)]
    pub params: toml::Table,
}

impl PluginSection {
    /// A section with default parameters.
    pub fn named(kind: &str) -> Self {
        Self { kind: kind.into(), params: toml::Table::new() }
    }
}

/// A whole experiment: task, algorithm, its components, and the loop's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Run seed; every component derives its own stream from it (default: 0).
    #[serde(default)]
    pub seed: u64,
    /// Threads of one run: the size of the rayon pool the run is built and trained in (faer's
    /// products and the models' rayon work), for `rsa train` and each run of `rsa compare`
    /// alike; a Slurm cell asks for that many cpus (default: 1; runs parallelise across cores).
    #[serde(default = "one")]
    pub threads: usize,
    /// The loop: steps, evaluation and checkpoint intervals.
    #[serde(default)]
    pub train: TrainerConfig,
    /// The human stand-in: when to reset an irreversible agent.
    #[serde(default)]
    pub supervisor: SupervisorConfig,
    /// The fixed evaluation episodes.
    #[serde(default)]
    pub eval: EvaluatorConfig,
    /// The task (`kind` = task name).
    pub task: PluginSection,
    /// The algorithm (`kind` = algorithm name) and its parameters.
    pub algorithm: PluginSection,
    /// The forward (task) policy's learner.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub forward_policy: Option<PluginSection>,
    /// The reset policy's learner.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reset_policy: Option<PluginSection>,
    /// The state information estimator `I(s, g)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator: Option<PluginSection>,
    /// The successor features `psi(s, a)` of the reset policy.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub successor_features: Option<PluginSection>,
    /// The exploration bonus of the reset (or perturbation) policy.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub explorer: Option<PluginSection>,
}

fn one() -> usize {
    1
}

/// Largest config text accepted (bytes): a config is a page of settings, not data.
pub const MAX_CONFIG_BYTES: usize = 1 << 20;

/// Keys `--set` may change on `--resume`: the loop's schedule, not what was learned or how.
pub const RESUMABLE_KEYS: [&str; 6] = [
    "train.steps",
    "train.eval_every",
    "train.checkpoint_every",
    "train.keep_checkpoints",
    "train.stats_every",
    "threads",
];

/// The default experiment (RSA on PointIMaze-Trap), embedded in the binary.
pub const DEFAULT_CONFIG: &str = include_str!("../../configs/default.toml");

impl ExperimentConfig {
    /// A component section by its config name (`forward_policy`, `estimator`, ...).
    pub fn component(&self, name: &str) -> Option<&crate::PluginSection> {
        match name {
            "forward_policy" => self.forward_policy.as_ref(),
            "reset_policy" => self.reset_policy.as_ref(),
            "estimator" => self.estimator.as_ref(),
            "successor_features" => self.successor_features.as_ref(),
            "explorer" => self.explorer.as_ref(),
            _ => None,
        }
    }

    /// Parses TOML text, applies `key.path=value` overrides, checks the schema and ranges, and
    /// resolves every plugin section against `registry` (defaults merged, names checked).
    /// Texts over [`MAX_CONFIG_BYTES`] and non-finite numbers (`nan`, `inf`) anywhere are refused.
    pub fn load(text: &str, overrides: &[String], registry: &Registry) -> Result<Self, PluginError> {
        if text.len() > MAX_CONFIG_BYTES {
            return Err(PluginError::TooLarge { what: "the config".into(), limit: MAX_CONFIG_BYTES });
        }
        let mut table: toml::Table =
            text.parse().map_err(|e: toml::de::Error| PluginError::Parse(e.to_string()))?;
        for o in overrides {
            apply_override(&mut table, o)?;
        }
        reject_non_finite(&toml::Value::Table(table.clone()), "")?;
        let mut cfg: ExperimentConfig =
            table.try_into().map_err(|e: toml::de::Error| PluginError::Parse(e.message().to_string()))?;
        cfg.validate()?;
        cfg.resolve(registry)?;
        Ok(cfg)
    }

    /// The default experiment, resolved.
    pub fn default_resolved(registry: &Registry) -> Result<Self, PluginError> {
        Self::load(DEFAULT_CONFIG, &[], registry)
    }

    /// Range checks of the loop's own settings.
    pub fn validate(&self) -> Result<(), PluginError> {
        let positive = |field: &str, v: u64| {
            if v == 0 { Err(PluginError::invalid(field, v, "must be a positive integer")) } else { Ok(()) }
        };
        positive("train.eval_every", self.train.eval_every)?;
        positive("eval.episodes", self.eval.episodes as u64)?;
        positive("eval.horizon", self.eval.horizon as u64)?;
        positive("supervisor.patience", self.supervisor.patience)?;
        positive("threads", self.threads as u64)?;
        Ok(())
    }

    /// The changes from `old` (a run's `config.toml`) to `self` (it with `--set` overrides) for
    /// `--resume`: only [`RESUMABLE_KEYS`] may change; any other change is refused, naming it.
    pub fn resume_changes(&self, old: &Self) -> Result<Vec<ConfigChange>, PluginError> {
        let flat = |c: &Self| -> Result<Vec<(String, String)>, PluginError> {
            let v = toml::Value::try_from(c).map_err(|e| PluginError::Parse(e.to_string()))?;
            let mut out = vec![];
            flatten("", &v, &mut out);
            Ok(out)
        };
        let (before, after) = (flat(old)?, flat(self)?);
        let get =
            |v: &[(String, String)], k: &str| v.iter().find(|(key, _)| key == k).map(|(_, x)| x.clone());
        let mut keys: Vec<&String> = before.iter().chain(after.iter()).map(|(k, _)| k).collect();
        keys.sort();
        keys.dedup();
        let mut changes = vec![];
        for k in keys {
            let (from, to) = (get(&before, k), get(&after, k));
            if from == to {
                continue;
            }
            let (from, to) =
                (from.unwrap_or_else(|| "(unset)".into()), to.unwrap_or_else(|| "(unset)".into()));
            if !RESUMABLE_KEYS.contains(&k.as_str()) {
                return Err(PluginError::invalid(
                    k.clone(),
                    format!("{from} -> {to}"),
                    format!(
                        "cannot change on --resume (the checkpoint was trained with {from}); only {} may; \
                         start a new run with --out for other values",
                        RESUMABLE_KEYS.join(", ")
                    ),
                ));
            }
            changes.push(ConfigChange { key: k.clone(), from, to });
        }
        Ok(changes)
    }

    fn sections_mut(&mut self) -> Vec<(PluginKind, &'static str, &mut PluginSection)> {
        let mut v = vec![
            (PluginKind::Task, "task", &mut self.task),
            (PluginKind::Algorithm, "algorithm", &mut self.algorithm),
        ];
        let opt = [
            (PluginKind::Learner, "forward_policy", self.forward_policy.as_mut()),
            (PluginKind::Learner, "reset_policy", self.reset_policy.as_mut()),
            (PluginKind::Estimator, "estimator", self.estimator.as_mut()),
            (PluginKind::SuccessorFeatures, "successor_features", self.successor_features.as_mut()),
            (PluginKind::Explorer, "explorer", self.explorer.as_mut()),
        ];
        for (k, n, s) in opt {
            if let Some(s) = s {
                v.push((k, n, s));
            }
        }
        v
    }

    fn resolve(&mut self, registry: &Registry) -> Result<(), PluginError> {
        for (kind, field, section) in self.sections_mut() {
            section.params = registry.resolve(kind, field, section)?;
        }
        Ok(())
    }

    /// The resolved config as TOML (what `config.toml` in a run directory holds).
    pub fn to_toml(&self) -> Result<String, PluginError> {
        let mut v = toml::Value::try_from(self)
            .map_err(|e| PluginError::Parse(format!("serialising the config: {e}")))?;
        shortest_floats(&mut v);
        toml::to_string(&v).map_err(|e| PluginError::Parse(format!("serialising the config: {e}")))
    }
}

/// Dotted keys and TOML texts of every leaf of `v` (arrays are leaves).
fn flatten(prefix: &str, v: &toml::Value, out: &mut Vec<(String, String)>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                flatten(&key, v, out);
            }
        }
        other => out.push((prefix.to_string(), other.to_string())),
    }
}

/// Refuses NaN and infinite floats anywhere in the config, naming the dotted key.
fn reject_non_finite(v: &toml::Value, path: &str) -> Result<(), PluginError> {
    match v {
        toml::Value::Float(f) if !f.is_finite() => {
            Err(PluginError::invalid(path, f, "a finite number (nan and inf are not allowed)"))
        }
        toml::Value::Table(t) => t.iter().try_for_each(|(k, v)| {
            reject_non_finite(v, &if path.is_empty() { k.clone() } else { format!("{path}.{k}") })
        }),
        toml::Value::Array(a) => {
            a.iter().enumerate().try_for_each(|(i, v)| reject_non_finite(v, &format!("{path}[{i}]")))
        }
        _ => Ok(()),
    }
}

/// Writes floats that are exactly `f32` values with their shortest `f32` digits (`0.1`, not
/// `0.10000000149011612`); parsing them back gives the same `f32`.
/// `--set a.b.c=null`: removes `c` from the table at `a.b`.
fn remove_key(table: &mut toml::Table, keys: &[&str], spec: &str) -> Result<(), PluginError> {
    let missing = || {
        PluginError::invalid(
            "--set",
            format!("\"{spec}\""),
            format!(
                "`{}` is not in the config, so there is nothing to remove (an absent key takes its default)",
                keys.join(".")
            ),
        )
    };
    let (last, parents) = keys.split_last().ok_or_else(missing)?;
    let mut cur = table;
    for k in parents {
        cur = match cur.get_mut(*k) {
            Some(toml::Value::Table(t)) => t,
            _ => return Err(missing()),
        };
    }
    cur.remove(*last).map(|_| ()).ok_or_else(missing)
}

pub(crate) fn shortest_floats(v: &mut toml::Value) {
    match v {
        toml::Value::Float(f) => {
            let g = *f as f32;
            if f64::from(g) == *f
                && let Ok(short) = g.to_string().parse::<f64>()
            {
                *f = short;
            }
        }
        toml::Value::Table(t) => t.iter_mut().for_each(|(_, v)| shortest_floats(v)),
        toml::Value::Array(a) => a.iter_mut().for_each(shortest_floats),
        _ => {}
    }
}

/// Sets `a.b.c=value` in a TOML table. The value is parsed as a TOML literal (`3`, `0.5`, `true`,
/// `"text"`, `[1, 2]`); anything that is not a literal is taken as a bare string (`kind=rnd`).
/// The bare value `null` removes the key instead (TOML has no null), so that it takes its type's
/// default: `estimator.features.difference=null` drops the default config's difference block.
/// Removing a key that is not there is an error (it already takes its default).
pub fn apply_override(table: &mut toml::Table, spec: &str) -> Result<(), PluginError> {
    let (path, raw) = spec.split_once('=').ok_or_else(|| {
        PluginError::invalid("--set", format!("\"{spec}\""), "key.path=value, e.g. train.steps=1000")
    })?;
    let keys: Vec<&str> = path.trim().split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(PluginError::invalid(
            "--set",
            format!("\"{spec}\""),
            "a dotted key path without empty parts",
        ));
    }
    let raw = raw.trim();
    if raw == "null" {
        return remove_key(table, &keys, spec);
    }
    let value = match format!("v = {raw}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(raw.into())),
        Err(_) => toml::Value::String(raw.into()),
    };
    let mut cur = table;
    for (i, k) in keys.iter().enumerate() {
        if i + 1 == keys.len() {
            cur.insert((*k).into(), value);
            return Ok(());
        }
        let entry = cur.entry(k.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        cur = match entry {
            toml::Value::Table(t) => t,
            other => {
                return Err(PluginError::invalid(
                    keys[..=i].join("."),
                    other.to_string(),
                    "a table, to set a key inside it",
                ));
            }
        };
    }
    Ok(())
}
