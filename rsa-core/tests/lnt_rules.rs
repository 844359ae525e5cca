//! LNT and LNT-MG: the early-abort rule on the reset critic, the N-attempt manual-reset rule, the
//! reset reward, and a short smoke training on the toy room with a save/load round trip.

use rsa_core::algorithms::lnt::{GoalSchedule, Lnt, LntConfig, LntParts, QMin, RESET_FAILED_RULE};
use rsa_core::builtin::UniformPolicyConfig;
use rsa_core::testing::{PointRoomConfig, PointRoomFactory};
use rsa_core::trainer::{Evaluator, EvaluatorConfig, Supervisor, SupervisorConfig, Trainer, TrainerConfig};
use rsa_core::{
    ActMode, Agent, AgentEvent, Checkpoint, Env, EnvFactory, Feedback, Learner, ModelError, Observation,
    Phase, Policy, ResetCause, Stats, StepRecord, TaskInfo, TransitionBatch, stream,
};

/// A scripted learner: heads for its goal at full speed (`seek`) or stands still, and reports
/// `Q = -100` right of `x = 0.7`, else 0.
#[derive(Clone)]
struct Scripted {
    seek: bool,
}

impl Checkpoint for Scripted {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        Ok(vec![])
    }
    fn load_state(&mut self, _: &[u8]) -> Result<(), ModelError> {
        Ok(())
    }
}
impl Policy for Scripted {
    fn state_dim(&self) -> usize {
        2
    }
    fn goal_dim(&self) -> usize {
        2
    }
    fn action_dim(&self) -> usize {
        2
    }
    fn act_batch(&mut self, s: &[f32], g: &[f32], _: ActMode, a: &mut [f32]) {
        for i in 0..a.len() {
            a[i] = if self.seek { ((g[i] - s[i]) / 0.1).clamp(-1.0, 1.0) } else { 0.0 };
        }
    }
}
/// As [`Scripted`], with `Q = -100` right of `x = 0.7` and `Q = q_left` elsewhere.
#[derive(Clone)]
struct ScriptedQ {
    q_left: f32,
}
impl Checkpoint for ScriptedQ {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        Ok(vec![])
    }
    fn load_state(&mut self, _: &[u8]) -> Result<(), ModelError> {
        Ok(())
    }
}
impl Policy for ScriptedQ {
    fn state_dim(&self) -> usize {
        2
    }
    fn goal_dim(&self) -> usize {
        2
    }
    fn action_dim(&self) -> usize {
        2
    }
    fn act_batch(&mut self, s: &[f32], g: &[f32], m: ActMode, a: &mut [f32]) {
        Scripted { seek: true }.act_batch(s, g, m, a)
    }
}
impl Learner for ScriptedQ {
    fn update(&mut self, _: &TransitionBatch) -> Result<Stats, ModelError> {
        Ok(Stats::new())
    }
    fn batch_size(&self) -> usize {
        1
    }
    fn q_value(&mut self, s: &[f32], _: &[f32], _: &[f32], out: &mut [f32]) -> Result<(), ModelError> {
        for (o, row) in out.iter_mut().zip(s.chunks_exact(2)) {
            *o = if row[0] > 0.7 { -100.0 } else { self.q_left };
        }
        Ok(())
    }
}

impl Learner for Scripted {
    fn update(&mut self, _: &TransitionBatch) -> Result<Stats, ModelError> {
        Ok(Stats::new())
    }
    fn batch_size(&self) -> usize {
        1
    }
    fn q_value(&mut self, s: &[f32], _: &[f32], _: &[f32], out: &mut [f32]) -> Result<(), ModelError> {
        for (o, row) in out.iter_mut().zip(s.chunks_exact(2)) {
            *o = if row[0] > 0.7 { -100.0 } else { 0.0 };
        }
        Ok(())
    }
}

fn room() -> Box<dyn Env> {
    PointRoomFactory::new(PointRoomConfig::default()).unwrap().make(0).unwrap()
}

fn task(env: &dyn Env) -> TaskInfo {
    TaskInfo::from_env(env, 64, &mut stream(0, "goals"))
}

fn cfg() -> LntConfig {
    LntConfig {
        q_warmup: 0,
        q_min: QMin::Absolute { value: -20.0 },
        goals: GoalSchedule::Single { goal: vec![0.95, 0.5] },
        forward: rsa_core::algorithms::GoalPolicyConfig { warmup: 1, ..Default::default() },
        reset: rsa_core::algorithms::GoalPolicyConfig { warmup: 1, ..Default::default() },
        ..LntConfig::default()
    }
}

/// Drives `agent` on `env` for `steps` env steps (the trainer's order of calls, without the
/// supervisor); returns each step's feedback and the state before it.
fn drive(agent: &mut dyn Agent, env: &mut dyn Env, steps: usize) -> Vec<(Vec<f32>, Phase, Feedback)> {
    let mut out = vec![];
    let mut a = vec![0.0; 2];
    for t in 0..steps {
        let obs = env.observe();
        agent.act(&obs, &mut a).unwrap();
        let acted = agent.phase();
        env.step(&a).unwrap();
        let next = env.observe();
        let fb = agent
            .observe(StepRecord { obs: &obs, action: &a, next_obs: &next, env_step: t as u64 + 1 })
            .unwrap();
        out.push((obs.state.clone(), acted, fb));
    }
    out
}

#[test]
fn forward_action_is_aborted_when_reset_value_falls_below_q_min() {
    let mut env = room();
    let t = task(env.as_ref());
    let parts =
        LntParts { forward: Box::new(Scripted { seek: true }), reset: Box::new(Scripted { seek: true }) };
    let mut agent = Lnt::new(cfg(), t, parts, 1).unwrap();
    agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
    let log = drive(&mut agent, env.as_mut(), 5);
    let first_abort = log
        .iter()
        .position(|(_, _, fb)| fb.events.iter().any(|e| matches!(e, AgentEvent::Abort { .. })))
        .expect("an abort");
    let (state, acted, fb) = &log[first_abort];
    assert!(state[0] > 0.7, "aborted at x = {} where Q_reset = 0 >= q_min", state[0]);
    assert!(log[..first_abort].iter().all(|(s, _, _)| s[0] <= 0.7), "no abort before the unsafe region");
    assert_eq!(*acted, Phase::Reset, "the reset policy acts in the aborted step");
    let abort = fb.events.iter().find_map(|e| match e {
        AgentEvent::Abort { psi, lambda3, state: at } => Some((*psi, *lambda3, at.clone())),
        _ => None,
    });
    assert_eq!(abort, Some((-100.0, -20.0, state.clone())), "the abort records the state it fired at");
    assert!(fb.phase_ended);
    assert_eq!(agent.aborts(), 1);
}

#[test]
fn no_abort_during_q_warmup() {
    let mut env = room();
    let t = task(env.as_ref());
    let parts =
        LntParts { forward: Box::new(Scripted { seek: true }), reset: Box::new(Scripted { seek: true }) };
    let mut agent = Lnt::new(LntConfig { q_warmup: 1000, ..cfg() }, t, parts, 1).unwrap();
    agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
    let log = drive(&mut agent, env.as_mut(), 8);
    assert!(log.iter().any(|(s, p, _)| s[0] > 0.7 && *p == Phase::Forward), "forward acted where Q < q_min");
    assert!(log.iter().all(|(_, _, fb)| !fb.events.iter().any(|e| matches!(e, AgentEvent::Abort { .. }))));
    assert_eq!(agent.aborts(), 0);
}

#[test]
fn n_failed_reset_attempts_ask_for_a_manual_reset() {
    let mut env = room();
    let t = task(env.as_ref());
    env.set_state(&[0.1, 0.1]).unwrap(); // far from the nominal start (0.5, 0.5)
    let cfg = LntConfig { t_forward: 3, t_reset: 5, max_reset_attempts: 3, q_warmup: u64::MAX, ..cfg() };
    // A reset policy that never moves cannot return: every attempt fails.
    let parts =
        LntParts { forward: Box::new(Scripted { seek: false }), reset: Box::new(Scripted { seek: false }) };
    let mut agent = Lnt::new(cfg, t, parts, 1).unwrap();
    agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
    let log = drive(&mut agent, env.as_mut(), 18);
    let requests: Vec<usize> =
        log.iter().enumerate().filter(|(_, (_, _, fb))| fb.request_reset.is_some()).map(|(i, _)| i).collect();
    assert_eq!(requests, vec![3 + 3 * 5 - 1], "one request, after 3 forward + 3 x 5 reset steps");
    assert_eq!(log[17].2.request_reset.as_deref(), Some(RESET_FAILED_RULE));
    let retries = log
        .iter()
        .flat_map(|(_, _, fb)| fb.events.iter())
        .filter(|e| matches!(e, AgentEvent::PhaseSwitch { reason, .. } if reason == "reset_retry"))
        .count();
    assert_eq!(retries, 2);
    assert_eq!(agent.failed_attempts(), 3);
    // The human resets: a fresh forward episode with the count cleared.
    agent.on_manual_reset(&env.observe(), &ResetCause::AlgorithmRule(RESET_FAILED_RULE.into())).unwrap();
    assert_eq!((agent.phase(), agent.failed_attempts()), (Phase::Forward, 0));
}

#[test]
fn a_reset_that_returns_starts_the_next_forward_episode() {
    let mut env = room();
    let t = task(env.as_ref());
    let cfg = LntConfig { t_forward: 3, t_reset: 20, max_reset_attempts: 1, q_warmup: u64::MAX, ..cfg() };
    let parts =
        LntParts { forward: Box::new(Scripted { seek: true }), reset: Box::new(Scripted { seek: true }) };
    let mut agent = Lnt::new(cfg, t, parts, 1).unwrap();
    agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
    let log = drive(&mut agent, env.as_mut(), 12);
    assert!(log.iter().all(|(_, _, fb)| fb.request_reset.is_none()), "the start was reached each time");
    let reasons: Vec<String> = log
        .iter()
        .flat_map(|(_, _, fb)| fb.events.iter())
        .filter_map(|e| match e {
            AgentEvent::PhaseSwitch { reason, .. } => Some(reason.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(&reasons[..2], ["t_forward", "returned"], "{reasons:?}");
}

#[test]
fn reset_reward_is_zero_at_the_start_and_bounded_elsewhere() {
    let env = room();
    let t = task(env.as_ref());
    let parts =
        LntParts { forward: Box::new(Scripted { seek: true }), reset: Box::new(Scripted { seek: true }) };
    let agent = Lnt::new(LntConfig { reset_reward_scale: 2.0, ..cfg() }, t, parts, 1).unwrap();
    assert_eq!(agent.reset_target(), &[0.5, 0.5]);
    assert_eq!(agent.reset_reward(&[0.52, 0.5]), (0.0, true));
    let (near, _) = agent.reset_reward(&[0.7, 0.5]);
    let (far, done) = agent.reset_reward(&[0.0, 0.0]);
    assert!(!done && far < near && near < 0.0, "near {near}, far {far}");
    assert!(far >= -2.0, "bounded by -scale: {far}");
}

#[test]
fn invalid_config_names_the_field() {
    let env = room();
    let t = task(env.as_ref());
    let parts =
        || LntParts { forward: Box::new(Scripted { seek: true }), reset: Box::new(Scripted { seek: true }) };
    let err = Lnt::new(LntConfig { max_reset_attempts: 0, ..cfg() }, t.clone(), parts(), 1).err().unwrap();
    assert!(err.to_string().contains("algorithm.max_reset_attempts"), "{err}");
    let bad_goal = LntConfig { goals: GoalSchedule::Single { goal: vec![1.0, 2.0, 3.0] }, ..cfg() };
    let err = Lnt::new(bad_goal, t, parts(), 1).err().unwrap();
    assert!(err.to_string().contains("algorithm.goals.goal"), "{err}");
}

fn smoke_agent(goals: &GoalSchedule, env: &dyn Env) -> Lnt {
    let u = UniformPolicyConfig::default();
    let parts = LntParts { forward: Box::new(u.init(2, 2, 2, 1)), reset: Box::new(u.init(2, 2, 2, 2)) };
    let cfg = LntConfig { t_forward: 20, t_reset: 20, goals: goals.clone(), ..LntConfig::default() };
    Lnt::new(cfg, task(env), parts, 3).unwrap()
}

#[test]
fn smoke_training_on_the_trap_room_with_save_load() {
    for (goals, name) in [(GoalSchedule::single(), "lnt"), (GoalSchedule::buffer(), "lnt-mg")] {
        let f = PointRoomFactory::new(PointRoomConfig::with_corner_trap()).unwrap();
        let env = f.make(0).unwrap();
        let agent = smoke_agent(&goals, env.as_ref());
        assert_eq!(agent.name(), name);
        let ev = Evaluator::new(f.make(1).unwrap(), &EvaluatorConfig { episodes: 5, horizon: 20, seed: 1 });
        let sup = Supervisor::new(SupervisorConfig::default(), stream(0, "sup"));
        let tc =
            TrainerConfig { steps: 2000, eval_every: 500, checkpoint_every: 0, ..TrainerConfig::default() };
        let mut tr = Trainer::new(tc, env, Box::new(agent), sup, ev, None);
        let s = tr.run(&mut ()).unwrap();
        assert_eq!(s.env_steps, 2000);
        assert!(s.final_success_rate.is_finite());
        // A uniform reset policy rarely returns to the start: the N-attempt rule must fire.
        assert!(
            s.resets_by_cause.iter().any(|(c, n)| c == "rule:lnt_reset_failed" && *n > 0),
            "{:?}",
            s.resets_by_cause
        );
        // Save / load round trip into a fresh agent of the same config.
        let bytes = tr.agent_mut().save_state().unwrap();
        let mut fresh = smoke_agent(&goals, f.make(0).unwrap().as_ref());
        fresh.load_state(&bytes).unwrap();
        assert_eq!(fresh.save_state().unwrap(), bytes);
        let obs = Observation { state: vec![0.3, 0.3], achieved_goal: vec![0.3, 0.3] };
        let mut a = [0.0; 2];
        fresh.act(&obs, &mut a).unwrap();
        assert!(a.iter().all(|v| v.is_finite() && v.abs() <= 1.0));
    }
}

/// The relative `q_min` calibrates itself: `2 x` the median `Q_reset` of the reset buffer. With
/// `Q = -10` on the left of the room (where the reset policy mostly is) the threshold is -20 and
/// the agent aborts right of `x = 0.7` (`Q = -100`); while no quantile exists, nothing is aborted.
#[test]
fn relative_q_min_is_twice_the_running_median_and_aborts_below_it() {
    let mut env = room();
    let t = task(env.as_ref());
    let parts = LntParts {
        forward: Box::new(ScriptedQ { q_left: -10.0 }),
        reset: Box::new(ScriptedQ { q_left: -10.0 }),
    };
    let cfg = LntConfig {
        q_min: QMin::Relative { factor: 2.0, quantile: 0.5 },
        q_quantile_every: 10,
        goals: GoalSchedule::Single { goal: vec![0.2, 0.5] },
        ..cfg()
    };
    let mut agent = Lnt::new(cfg, t, parts, 1).unwrap();
    agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
    assert_eq!(agent.q_min(), None, "no quantile yet");
    let log = drive(&mut agent, env.as_mut(), 400);
    assert_eq!(agent.q_min(), Some(-20.0), "2 x the median -10");
    assert!(
        log.iter().all(|(_, _, fb)| !fb.events.iter().any(|e| matches!(e, AgentEvent::Abort { .. }))),
        "aborted where Q_reset = -10 > q_min"
    );
    // A forward action right of x = 0.7 (Q_reset = -100 < -20) is aborted.
    let mut a = vec![0.0; 2];
    while agent.phase() != Phase::Forward {
        drive(&mut agent, env.as_mut(), 1);
    }
    env.set_state(&[0.8, 0.5]).unwrap();
    agent.act(&env.observe(), &mut a).unwrap();
    assert_eq!(agent.phase(), Phase::Reset, "no abort where Q_reset = -100 < q_min = -20");
    assert_eq!(agent.aborts(), 1);
}
