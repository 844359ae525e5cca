//! One rule for every multi-goal algorithm: achieved goals from a stretch that ended in a manual
//! reset are never offered as goals (issue #15). Uniform random policies in the toy room with a
//! corner trap, driven like the trainer's supervisor does (reset after `patience` steps in the trap
//! or when a phase ends there).

use rsa_core::algorithms::lnt::{Lnt, LntConfig, LntParts};
use rsa_core::algorithms::r3l::{R3l, R3lConfig, R3lParts};
use rsa_core::builtin::{CountExplorerConfig, UniformPolicyConfig};
use rsa_core::testing::{PointRoomConfig, PointRoomFactory, Rect};
use rsa_core::{Agent, AgentEvent, Env, EnvFactory, ResetCause, StepRecord, TaskInfo, stream};

/// Drives `agent` for `steps`; returns the goals selected from the buffers and the manual resets.
fn drive(agent: &mut impl Agent, env: &mut dyn Env, steps: u64, patience: u64) -> (Vec<Vec<f32>>, u64) {
    let (mut goals, mut resets, mut stuck) = (vec![], 0, 0);
    let mut a = vec![0.0; 2];
    agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
    for t in 0..steps {
        let obs = env.observe();
        agent.act(&obs, &mut a).unwrap();
        env.step(&a).unwrap();
        let next = env.observe();
        let fb =
            agent.observe(StepRecord { obs: &obs, action: &a, next_obs: &next, env_step: t + 1 }).unwrap();
        for e in &fb.events {
            if let AgentEvent::GoalSelected { goal, how, .. } = e
                && how == "buffer"
            {
                goals.push(goal.clone());
            }
        }
        stuck = if env.is_irreversible() { stuck + 1 } else { 0 };
        if stuck > 0 && (stuck >= patience || fb.phase_ended) {
            env.manual_reset(&mut stream(t, "reset")).unwrap();
            agent.on_manual_reset(&env.observe(), &ResetCause::Irreversible).unwrap();
            resets += 1;
            stuck = 0;
        }
    }
    (goals, resets)
}

fn check<A: Agent>(name: &str, agent: &mut A, reservoir: impl Fn(&A) -> Vec<f32>, trap: Rect) {
    let f = PointRoomFactory::new(PointRoomConfig::with_corner_trap()).unwrap();
    let mut env = f.make(0).unwrap();
    let (goals, resets) = drive(agent, env.as_mut(), 6000, 5);
    assert!(resets > 10, "{name}: the trap was rarely entered ({resets}); the test says little");
    assert!(goals.len() > 20, "{name}: few buffer goals ({})", goals.len());
    let bad = goals.iter().filter(|g| trap.contains(g[0], g[1])).count();
    assert_eq!(bad, 0, "{name}: {bad} of {} buffer goals inside the trap ({resets} resets)", goals.len());
    let held = reservoir(agent);
    let in_trap = held.chunks_exact(2).filter(|g| trap.contains(g[0], g[1])).count();
    assert_eq!(in_trap, 0, "{name}: {in_trap} trap positions in the reservoir");
}

#[test]
fn no_multi_goal_baseline_offers_a_goal_from_a_stretch_that_ended_in_a_manual_reset() {
    let f = PointRoomFactory::new(PointRoomConfig::with_corner_trap()).unwrap();
    let env = f.make(0).unwrap();
    let task = TaskInfo::from_env(env.as_ref(), 64, &mut stream(0, "goals"));
    let trap = PointRoomConfig::with_corner_trap().traps[0];
    let u = UniformPolicyConfig::default();
    let mut r3l = R3l::new(
        R3lConfig { t_forward: 10, t_perturb: 10, ..R3lConfig::multi_goal() },
        task.clone(),
        R3lParts {
            forward: Box::new(u.init(2, 2, 2, 1)),
            perturb: Box::new(u.init(2, 2, 2, 2)),
            explorer: Box::new(CountExplorerConfig::default().init(2).unwrap()),
        },
        5,
    )
    .unwrap();
    check("r3l-mg", &mut r3l, |a| a.goal_reservoir().to_vec(), trap);
    let mut lnt = Lnt::new(
        LntConfig { t_forward: 10, t_reset: 10, ..LntConfig::multi_goal() },
        task,
        LntParts { forward: Box::new(u.init(2, 2, 2, 3)), reset: Box::new(u.init(2, 2, 2, 4)) },
        6,
    )
    .unwrap();
    check("lnt-mg", &mut lnt, |a| a.goal_reservoir().to_vec(), trap);
}
