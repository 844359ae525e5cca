//! Config -> run -> files, on the toy trap room: metrics, events, manual resets, resume.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use rsa::core::testing::{PointRoom, PointRoomConfig};
use rsa::core::trainer::{Evaluator, RunDir, Supervisor, Trainer};
use rsa::core::{Env, EnvError, EnvSpec, Rng, TaskInfo, stream};
use rsa::plugins::{Experiment, ExperimentConfig, Registry};

mod common;
use common::fresh_dir;

const TOY_RSA: &str = r#"
seed = 3
[train]
steps = 1200
eval_every = 200
checkpoint_every = 600
[eval]
episodes = 10
horizon = 30
[task]
kind = "toy-room"
traps = [{ x0 = 0.75, y0 = 0.0, x1 = 1.0, y1 = 0.25 }]
[algorithm]
kind = "rsa"
t_forward = 30
t_reset = 30
sf_warmup = 300
sie_warmup = 100
forward = { warmup = 200 }
reset = { warmup = 200, relabel = { strategy = "none" } }
[forward_policy]
kind = "sac"
batch_size = 32
actor = { hidden = [16, 16] }
critic = { hidden = [16, 16] }
[reset_policy]
kind = "sac"
batch_size = 32
actor = { hidden = [16, 16] }
critic = { hidden = [16, 16] }
[estimator]
kind = "logistic-sie"
[successor_features]
kind = "linear-sf"
[explorer]
kind = "count"
"#;

fn load(sets: &[&str]) -> ExperimentConfig {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    ExperimentConfig::load(TOY_RSA, &sets, &Registry::with_builtins()).unwrap()
}

fn metrics_without_time(dir: &Path) -> Vec<(u64, String, u64, u64, u64)> {
    RunDir::read_metrics(dir)
        .unwrap()
        .into_iter()
        .map(|r| {
            (
                r.env_step,
                format!("{:.4}/{:.4}", r.success_rate, r.final_distance),
                r.manual_resets,
                r.iterations,
                r.aborts,
            )
        })
        .collect()
}

#[test]
fn a_run_writes_config_metrics_and_events() {
    let dir = fresh_dir("test", "files");
    let reg = Registry::with_builtins();
    let cfg = load(&["train.checkpoint_every=0"]);
    let mut exp = Experiment::build(&cfg, &reg, Some(&dir), false).unwrap();
    let summary = exp.trainer.run(&mut ()).unwrap();
    assert_eq!(summary.env_steps, 1200);
    let rows = RunDir::read_metrics(&dir).unwrap();
    assert_eq!(rows.iter().map(|r| r.env_step).collect::<Vec<_>>(), vec![200, 400, 600, 800, 1000, 1200]);
    assert!(rows.windows(2).all(|w| w[0].manual_resets <= w[1].manual_resets));
    // The resolved config reloads to the same experiment.
    let text = std::fs::read_to_string(dir.join("config.toml")).unwrap();
    assert_eq!(ExperimentConfig::load(&text, &[], &reg).unwrap(), cfg);
    // Every manual reset is an event with its cause.
    let events = std::fs::read_to_string(dir.join("events.jsonl")).unwrap();
    let resets = events.lines().filter(|l| l.contains("\"manual_reset\"")).count() as u64;
    assert_eq!(resets, summary.manual_resets);
    assert!(events.lines().all(|l| serde_json::from_str::<serde_json::Value>(l).is_ok()));
    assert!(events.contains("\"goal_selected\""));
}

#[test]
fn resumed_run_matches_an_uninterrupted_one() {
    let reg = Registry::with_builtins();
    let whole = fresh_dir("test", "whole");
    let cfg = load(&[]);
    Experiment::build(&cfg, &reg, Some(&whole), false).unwrap().trainer.run(&mut ()).unwrap();

    let split = fresh_dir("test", "split");
    let first = load(&["train.steps=600"]);
    Experiment::build(&first, &reg, Some(&split), false).unwrap().trainer.run(&mut ()).unwrap();
    let mut resumed = Experiment::build(&cfg, &reg, Some(&split), true).unwrap();
    assert_eq!(resumed.trainer.env_step(), 600);
    resumed.trainer.run(&mut ()).unwrap();
    assert_eq!(metrics_without_time(&whole), metrics_without_time(&split));
}

/// Wraps the toy room and counts calls of `manual_reset`.
struct CountingEnv {
    inner: PointRoom,
    resets: Arc<AtomicU64>,
}

impl Env for CountingEnv {
    fn spec(&self) -> &EnvSpec {
        self.inner.spec()
    }
    fn observe_into(&self, s: &mut [f32], g: &mut [f32]) {
        self.inner.observe_into(s, g)
    }
    fn step(&mut self, a: &[f32]) -> Result<(), EnvError> {
        self.inner.step(a)
    }
    fn manual_reset(&mut self, rng: &mut Rng) -> Result<(), EnvError> {
        self.resets.fetch_add(1, Ordering::Relaxed);
        self.inner.manual_reset(rng)
    }
    fn is_irreversible(&self) -> bool {
        self.inner.is_irreversible()
    }
    fn set_state(&mut self, s: &[f32]) -> Result<(), EnvError> {
        self.inner.set_state(s)
    }
    fn sample_initial_state(&self, rng: &mut Rng) -> Vec<f32> {
        self.inner.sample_initial_state(rng)
    }
    fn sample_goal(&self, rng: &mut Rng) -> Vec<f32> {
        self.inner.sample_goal(rng)
    }
    fn nominal_start(&self) -> Vec<f32> {
        self.inner.nominal_start()
    }
    fn achieved_goal_of(&self, s: &[f32], out: &mut [f32]) {
        self.inner.achieved_goal_of(s, out)
    }
}

#[test]
fn only_the_supervisor_resets_and_every_reset_is_counted() {
    let reg = Registry::with_builtins();
    let cfg = load(&["algorithm.kind=rsa-no-sf", "train.checkpoint_every=0"]);
    let room = PointRoom::new(PointRoomConfig::with_corner_trap()).unwrap();
    let resets = Arc::new(AtomicU64::new(0));
    let env = CountingEnv { inner: room.clone(), resets: resets.clone() };
    let task = TaskInfo::from_env(&room, 256, &mut stream(0, "pool"));
    let agent = reg.build_agent(&cfg, &task).unwrap();
    let sup = Supervisor::new(cfg.supervisor.clone(), stream(0, "supervisor"));
    let evaluator = Evaluator::new(Box::new(room), &cfg.eval);
    let mut trainer = Trainer::new(cfg.train.clone(), Box::new(env), agent, sup, evaluator, None);
    let summary = trainer.run(&mut ()).unwrap();
    assert!(summary.manual_resets > 0, "the trap was never entered; the test says nothing");
    // The initial placement plus one call per counted manual reset, and nothing else.
    assert_eq!(resets.load(Ordering::Relaxed), summary.manual_resets + 1);
}

#[test]
fn an_ablation_is_decided_by_its_name_whatever_the_printed_config_says() {
    let reg = Registry::with_builtins();
    let room = PointRoom::new(PointRoomConfig::with_corner_trap()).unwrap();
    let task = TaskInfo::from_env(&room, 64, &mut stream(0, "pool"));
    // What `rsa config` prints for full RSA, with only the kind changed afterwards.
    let printed = load(&[]).to_toml().unwrap();
    assert!(!printed.contains("use_sf") && !printed.contains("use_sie"), "{printed}");
    for (kind, name) in [("rsa", "rsa"), ("rsa-no-sf", "rsa-no-sf"), ("rsa-no-sie", "rsa-no-sie")] {
        let text = printed.replacen("kind = \"rsa\"", &format!("kind = \"{kind}\""), 1);
        let cfg = ExperimentConfig::load(&text, &[], &reg).unwrap();
        let agent = reg.build_agent(&cfg, &task).unwrap();
        assert_eq!(agent.name(), name, "kind = {kind}");
    }
    // A stale switch in a hand-written file is refused, never obeyed or ignored.
    let e = ExperimentConfig::load(TOY_RSA, &["algorithm.use_sf=true".into()], &reg).unwrap_err();
    assert!(e.to_string().contains("use_sf"), "{e}");
}

/// Ground truth of irreversibility reaches one algorithm only: LNT's privileged reset reward.
#[test]
fn only_lnt_asks_for_privileged_irreversibility() {
    let reg = Registry::with_builtins();
    let room = PointRoom::new(PointRoomConfig::with_corner_trap()).unwrap();
    let task = TaskInfo::from_env(&room, 64, &mut stream(0, "pool"));
    let with_algorithm = |table: &str| {
        let (head, rest) = TOY_RSA.split_once("[algorithm]").unwrap();
        let (_, tail) = rest.split_once("[forward_policy]").unwrap();
        format!("{head}[algorithm]\n{table}\n[forward_policy]{tail}")
    };
    for kind in ["rsa", "rsa-no-sie", "rsa-no-sf", "lnt", "lnt-mg", "r3l", "r3l-mg"] {
        let text = with_algorithm(&format!("kind = \"{kind}\""));
        let cfg = ExperimentConfig::load(&text, &[], &reg).unwrap_or_else(|e| panic!("{kind}: {e}"));
        let agent = reg.build_agent(&cfg, &task).unwrap_or_else(|e| panic!("{kind}: {e}"));
        assert_eq!(agent.uses_privileged_irreversibility(), kind.starts_with("lnt"), "{kind}");
    }
    let text = with_algorithm("kind = \"lnt\"\nprivileged_trap_penalty = 0.0");
    let cfg = ExperimentConfig::load(&text, &[], &reg).unwrap();
    assert!(
        !reg.build_agent(&cfg, &task).unwrap().uses_privileged_irreversibility(),
        "penalty 0: no privilege"
    );
}

/// The episodic oracle resets by the clock every `horizon` steps, counted apart from manual resets
/// (which still happen, counted, when it falls into a trap).
#[test]
fn the_episodic_oracle_resets_every_horizon_steps_and_counts_them_apart() {
    let reg = Registry::with_builtins();
    let (head, rest) = TOY_RSA.split_once("[algorithm]").unwrap();
    let (_, tail) = rest.split_once("[forward_policy]").unwrap();
    let text = format!("{head}[algorithm]\nkind = \"episodic\"\nhorizon = 20\n[forward_policy]{tail}");
    let cfg = ExperimentConfig::load(&text, &["train.checkpoint_every=0".into()], &reg).unwrap();
    let room = PointRoom::new(PointRoomConfig::with_corner_trap()).unwrap();
    let resets = Arc::new(AtomicU64::new(0));
    let env = CountingEnv { inner: room.clone(), resets: resets.clone() };
    let task = TaskInfo::from_env(&room, 256, &mut stream(0, "pool"));
    let agent = reg.build_agent(&cfg, &task).unwrap();
    assert_eq!(agent.name(), "episodic");
    let sup = Supervisor::new(cfg.supervisor.clone(), stream(0, "supervisor"));
    let evaluator = Evaluator::new(Box::new(room), &cfg.eval);
    let mut trainer = Trainer::new(cfg.train.clone(), Box::new(env), agent, sup, evaluator, None);
    let summary = trainer.run(&mut ()).unwrap();
    // 1200 steps: an episode of 20 ends at 20, 40, ..., unless a trap fall reset it earlier.
    assert!(summary.episode_resets >= 1200 / 20 - summary.manual_resets - 1, "{summary:?}");
    assert!(summary.episode_resets <= 1200 / 20, "{summary:?}");
    assert!(
        summary.resets_by_cause.iter().all(|(c, _)| c == "irreversible"),
        "{:?}",
        summary.resets_by_cause
    );
    assert_eq!(resets.load(Ordering::Relaxed), summary.manual_resets + summary.episode_resets + 1);
}
