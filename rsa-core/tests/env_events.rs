//! Events a task reports (`Env::drain_events`) reach `events.jsonl` through the trainer.

use rsa_core::algorithms::r3l::{R3l, R3lConfig, R3lParts};
use rsa_core::builtin::{CountExplorerConfig, UniformPolicyConfig};
use rsa_core::testing::{PointRoomConfig, PointRoomFactory};
use rsa_core::trainer::{
    Evaluator, EvaluatorConfig, RunDir, Supervisor, SupervisorConfig, Trainer, TrainerConfig,
};
use rsa_core::{Env, EnvError, EnvEvent, EnvFactory, EnvSpec, Rng, TaskInfo, stream};

/// The point room, reporting a `Flipped` event every 10th step.
struct Flipping {
    inner: Box<dyn Env>,
    steps: u64,
    pending: Vec<EnvEvent>,
}

impl Env for Flipping {
    fn spec(&self) -> &EnvSpec {
        self.inner.spec()
    }
    fn observe_into(&self, state: &mut [f32], achieved_goal: &mut [f32]) {
        self.inner.observe_into(state, achieved_goal)
    }
    fn step(&mut self, action: &[f32]) -> Result<(), EnvError> {
        self.steps += 1;
        if self.steps.is_multiple_of(10) {
            self.pending.push(EnvEvent::Flipped { up_z: -0.5 });
        }
        self.inner.step(action)
    }
    fn manual_reset(&mut self, rng: &mut Rng) -> Result<(), EnvError> {
        self.inner.manual_reset(rng)
    }
    fn is_irreversible(&self) -> bool {
        self.inner.is_irreversible()
    }
    fn set_state(&mut self, state: &[f32]) -> Result<(), EnvError> {
        self.inner.set_state(state)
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
    fn achieved_goal_of(&self, state: &[f32], out: &mut [f32]) {
        self.inner.achieved_goal_of(state, out)
    }
    fn drain_events(&mut self, out: &mut Vec<EnvEvent>) {
        out.append(&mut self.pending);
    }
}

#[test]
fn env_events_are_logged_once_each_with_their_step() {
    let f = PointRoomFactory::new(PointRoomConfig::default()).expect("room");
    let env = Box::new(Flipping { inner: f.make(0).expect("env"), steps: 0, pending: Vec::new() });
    let u = UniformPolicyConfig::default();
    let parts = R3lParts {
        forward: Box::new(u.init(2, 2, 2, 1)),
        perturb: Box::new(u.init(2, 2, 2, 2)),
        explorer: Box::new(CountExplorerConfig::default().init(2).expect("explorer")),
    };
    let task = TaskInfo::from_env(env.as_ref(), 16, &mut stream(0, "goals"));
    let agent = R3l::new(R3lConfig::default(), task, parts, 5).expect("agent");
    let dir = std::env::temp_dir().join(format!("rsa_env_events_{}", std::process::id()));
    let run_dir = RunDir::create(&dir, "", false).expect("run dir");
    let ev =
        Evaluator::new(f.make(1).expect("eval env"), &EvaluatorConfig { episodes: 2, horizon: 5, seed: 1 });
    let sup = Supervisor::new(SupervisorConfig { patience: 10 }, stream(0, "sup"));
    let tc = TrainerConfig { steps: 100, eval_every: 100, checkpoint_every: 0, ..TrainerConfig::default() };
    Trainer::new(tc, env, Box::new(agent), sup, ev, Some(run_dir)).run(&mut ()).expect("run");
    let text = std::fs::read_to_string(dir.join("events.jsonl")).expect("events");
    let env_lines: Vec<&str> = text.lines().filter(|l| l.contains(r#""event":"env""#)).collect();
    assert_eq!(env_lines.len(), 10, "one line per reported event");
    assert!(
        env_lines[0].starts_with(r#"{"step":10,"event":"env","env_event":{"flipped":{"up_z":-0.5}}}"#),
        "{}",
        env_lines[0]
    );
    let _ = std::fs::remove_dir_all(&dir);
}
