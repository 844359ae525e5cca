//! R3L and R3L-MG: forward episodes alternate with perturbation phases of `T_perturb` steps
//! rewarded by novelty; the optional episodes rule; goal schedules; a smoke training.

use rsa_core::algorithms::lnt::GoalSchedule;
use rsa_core::algorithms::r3l::{EPISODES_RULE, R3l, R3lConfig, R3lParts};
use rsa_core::builtin::{CountExplorerConfig, UniformPolicyConfig};
use rsa_core::testing::{PointRoomConfig, PointRoomFactory};
use rsa_core::trainer::{Evaluator, EvaluatorConfig, Supervisor, SupervisorConfig, Trainer, TrainerConfig};
use rsa_core::{
    Agent, AgentEvent, Env, EnvFactory, Feedback, Phase, ResetCause, StepRecord, TaskInfo, stream,
};

fn room(traps: bool) -> PointRoomFactory {
    let c = if traps { PointRoomConfig::with_corner_trap() } else { PointRoomConfig::default() };
    PointRoomFactory::new(c).unwrap()
}

fn agent(cfg: R3lConfig, env: &dyn Env) -> R3l {
    let u = UniformPolicyConfig::default();
    let parts = R3lParts {
        forward: Box::new(u.init(2, 2, 2, 1)),
        perturb: Box::new(u.init(2, 2, 2, 2)),
        explorer: Box::new(CountExplorerConfig::default().init(2).unwrap()),
    };
    let task = TaskInfo::from_env(env, 64, &mut stream(0, "goals"));
    R3l::new(cfg, task, parts, 5).unwrap()
}

fn cfg(t_forward: u64, t_perturb: u64) -> R3lConfig {
    // An unreachable goal (outside the room), so forward episodes always run to T_forward.
    R3lConfig {
        t_forward,
        t_perturb,
        goals: GoalSchedule::Single { goal: vec![5.0, 5.0] },
        ..R3lConfig::default()
    }
}

/// The phase that acted at each step, and each step's feedback.
fn drive(agent: &mut dyn Agent, env: &mut dyn Env, steps: usize) -> (Vec<Phase>, Vec<Feedback>) {
    let (mut phases, mut fbs) = (vec![], vec![]);
    let mut a = vec![0.0; 2];
    agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
    for t in 0..steps {
        let obs = env.observe();
        agent.act(&obs, &mut a).unwrap();
        phases.push(agent.phase());
        env.step(&a).unwrap();
        let next = env.observe();
        fbs.push(
            agent
                .observe(StepRecord { obs: &obs, action: &a, next_obs: &next, env_step: t as u64 + 1 })
                .unwrap(),
        );
    }
    (phases, fbs)
}

#[test]
fn forward_and_perturbation_alternate_with_their_horizons() {
    let f = room(false);
    let mut env = f.make(0).unwrap();
    let mut r3l = agent(cfg(7, 3), env.as_ref());
    let (phases, fbs) = drive(&mut r3l, env.as_mut(), 30);
    let expected: Vec<Phase> =
        (0..30).map(|t| if t % 10 < 7 { Phase::Forward } else { Phase::Perturb }).collect();
    assert_eq!(phases, expected);
    for (t, fb) in fbs.iter().enumerate() {
        assert_eq!(fb.phase_ended, t % 10 == 6 || t % 10 == 9, "step {t}");
        let r = fb.stats.get("charts/perturb_reward");
        if phases[t] == Phase::Perturb {
            assert!(r.is_some_and(|r| r > 0.0), "novelty reward at step {t}: {r:?}");
        } else {
            assert!(r.is_none());
        }
    }
}

#[test]
fn several_forward_episodes_per_perturbation() {
    let f = room(false);
    let mut env = f.make(0).unwrap();
    let mut r3l = agent(R3lConfig { forward_episodes_per_perturb: 2, ..cfg(4, 2) }, env.as_ref());
    let (phases, fbs) = drive(&mut r3l, env.as_mut(), 20);
    let expected: Vec<Phase> =
        (0..20).map(|t| if t % 10 < 8 { Phase::Forward } else { Phase::Perturb }).collect();
    assert_eq!(phases, expected);
    let goals =
        fbs.iter().flat_map(|f| &f.events).filter(|e| matches!(e, AgentEvent::GoalSelected { .. })).count();
    assert_eq!(goals, 5, "the initial goal and one per later forward episode");
}

#[test]
fn the_episodes_rule_asks_for_a_manual_reset() {
    let f = room(false);
    let mut env = f.make(0).unwrap();
    let mut r3l = agent(R3lConfig { manual_reset_every: 2, ..cfg(5, 5) }, env.as_ref());
    let (_, fbs) = drive(&mut r3l, env.as_mut(), 15);
    let at: Vec<usize> =
        fbs.iter().enumerate().filter(|(_, f)| f.request_reset.is_some()).map(|(i, _)| i).collect();
    assert_eq!(at, vec![14], "after 2 forward episodes and one perturbation");
    assert_eq!(fbs[14].request_reset.as_deref(), Some(EPISODES_RULE));
}

#[test]
fn single_goal_stays_and_buffer_goals_vary() {
    let f = room(false);
    let goals_of = |schedule: GoalSchedule| {
        let mut env = f.make(0).unwrap();
        let mut r3l = agent(
            R3lConfig { goals: schedule, t_forward: 5, t_perturb: 5, ..R3lConfig::default() },
            env.as_ref(),
        );
        let (_, fbs) = drive(&mut r3l, env.as_mut(), 200);
        let v: Vec<(Vec<f32>, String)> = fbs
            .iter()
            .flat_map(|f| &f.events)
            .filter_map(|e| match e {
                AgentEvent::GoalSelected { goal, how, .. } => Some((goal.clone(), how.clone())),
                _ => None,
            })
            .collect();
        (r3l.name().to_string(), v)
    };
    let (name, single) = goals_of(GoalSchedule::Single { goal: vec![0.9, 0.9] });
    assert_eq!(name, "r3l");
    assert!(single.len() > 10 && single.iter().all(|(g, how)| g == &[0.9, 0.9] && how == "single"));
    let (name, multi) = goals_of(GoalSchedule::Buffer { period: 2, reservoir: 64, task_goals: 0.2 });
    assert_eq!(name, "r3l-mg");
    assert!(multi.iter().skip(1).any(|(_, how)| how == "buffer"));
    assert!(multi.iter().any(|(_, how)| how == "keep"), "period 2 keeps every other goal");
    let distinct: std::collections::HashSet<String> = multi.iter().map(|(g, _)| format!("{g:?}")).collect();
    assert!(distinct.len() > 5, "goals vary: {}", distinct.len());
}

#[test]
fn smoke_training_on_the_trap_room_with_save_load() {
    let f = room(true);
    let env = f.make(0).unwrap();
    let a = agent(R3lConfig { t_forward: 20, t_perturb: 20, ..R3lConfig::multi_goal() }, env.as_ref());
    let ev = Evaluator::new(f.make(1).unwrap(), &EvaluatorConfig { episodes: 5, horizon: 20, seed: 1 });
    let sup = Supervisor::new(SupervisorConfig { patience: 10 }, stream(0, "sup"));
    let tc = TrainerConfig { steps: 3000, eval_every: 1000, checkpoint_every: 0, ..TrainerConfig::default() };
    let mut tr = Trainer::new(tc, env, Box::new(a), sup, ev, None);
    let s = tr.run(&mut ()).unwrap();
    assert_eq!(s.env_steps, 3000);
    assert!(s.final_success_rate.is_finite());
    assert!(s.manual_resets > 0, "random actions fall into the trap and R3L cannot tell");
    assert!(s.resets_by_cause.iter().all(|(c, _)| c == "irreversible"), "{:?}", s.resets_by_cause);
    let bytes = tr.agent_mut().save_state().unwrap();
    let mut fresh = agent(
        R3lConfig { t_forward: 20, t_perturb: 20, ..R3lConfig::multi_goal() },
        f.make(0).unwrap().as_ref(),
    );
    fresh.load_state(&bytes).unwrap();
    assert_eq!(fresh.save_state().unwrap(), bytes);
}
