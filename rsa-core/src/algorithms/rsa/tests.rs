//! Unit tests of RSA's rules on the toy room, with stub estimator and successor features.

use super::owed::AbortedAction;
use super::*;
use crate::builtin::{CountExplorerConfig, UniformPolicyConfig};
use crate::testing::{PointRoom, PointRoomConfig};
use crate::{
    AgentEvent, Checkpoint, DataRequest, Env, ModelError, PairBatch, SfBatch, Stats, TransitionBatch,
};

/// `I(s, g) = exp(-||s - g|| / scale)`: a fixed, known reachability.
#[derive(Clone)]
struct DistanceSie {
    scale: f32,
}
impl Checkpoint for DistanceSie {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        Ok(vec![])
    }
    fn load_state(&mut self, _: &[u8]) -> Result<(), ModelError> {
        Ok(())
    }
}
impl ReachabilityEstimator for DistanceSie {
    fn state_dim(&self) -> usize {
        2
    }
    fn goal_dim(&self) -> usize {
        2
    }
    fn predict(&mut self, s: &[f32], g: &[f32], out: &mut [f32]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = (-crate::l2(&s[2 * i..2 * i + 2], &g[2 * i..2 * i + 2]) / self.scale).exp();
        }
    }
    fn fit(&mut self, _: PairBatch<'_>) -> Result<Stats, ModelError> {
        Ok(Stats::new())
    }
    fn data_request(&self) -> DataRequest {
        DataRequest::Minibatch { size: 8 }
    }
}

/// `psi = 0` for states with `x > x_trap`, else 1.
#[derive(Clone)]
struct RegionSf {
    x_trap: f32,
}
impl Checkpoint for RegionSf {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        Ok(vec![])
    }
    fn load_state(&mut self, _: &[u8]) -> Result<(), ModelError> {
        Ok(())
    }
}
impl SuccessorFeatures for RegionSf {
    fn state_dim(&self) -> usize {
        2
    }
    fn action_dim(&self) -> usize {
        2
    }
    fn predict(&mut self, s: &[f32], _a: &[f32], out: &mut [f32]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = if s[2 * i] > self.x_trap { 0.0 } else { 1.0 };
        }
    }
    fn update(&mut self, _: SfBatch<'_>) -> Result<Stats, ModelError> {
        Ok(Stats::new())
    }
    fn data_request(&self) -> DataRequest {
        DataRequest::Minibatch { size: 16 }
    }
}

fn rsa(cfg: RsaConfig, sie_scale: f32, x_trap: f32) -> (Rsa, PointRoom) {
    let room = PointRoom::new(PointRoomConfig::with_corner_trap()).unwrap();
    let task = TaskInfo::from_env(&room, 256, &mut stream(1, "pool"));
    let parts = RsaParts {
        forward: Box::new(UniformPolicyConfig::default().init(2, 2, 2, 1)),
        reset: Box::new(UniformPolicyConfig::default().init(2, 2, 2, 2)),
        estimator: Box::new(DistanceSie { scale: sie_scale }),
        successor_features: Box::new(RegionSf { x_trap }),
        explorer: Box::new(CountExplorerConfig::default().init(2).unwrap()),
    };
    (Rsa::new(cfg, task, parts, 3).unwrap(), room)
}

/// How a test's supervisor resets the agent.
#[derive(Clone, Copy)]
enum Supervisor {
    /// As the trainer's: a manual reset (`env.manual_reset`) once the agent has been irreversible
    /// for `patience` steps or a phase ends there (1: at once).
    Patience(u64),
    /// Every reset puts the agent at `start`: the manual one at once when irreversible, and the
    /// clock's whenever the agent asks for it (`Feedback::episode_reset`).
    Clock { start: [f32; 2] },
}

/// What a drive saw.
#[derive(Default)]
struct Drive {
    /// Every event, the feedback's and those left in the agent's outbox.
    events: Vec<AgentEvent>,
    /// The goal in force at each `act`.
    pursued: Vec<Vec<f32>>,
    /// Manual resets (the agent irreversible).
    manual: u64,
    /// Resets by the clock.
    clock: u64,
    /// Env steps the reset policy acted.
    reset_steps: u64,
}

/// Drives `agent` on `env` for `steps` env steps as the trainer does, `supervisor` resetting it.
fn drive_with(agent: &mut Rsa, env: &mut PointRoom, steps: u64, supervisor: Supervisor) -> Drive {
    let (mut d, mut stuck_for) = (Drive::default(), 0);
    let mut unit = [0.0; 2];
    for i in 0..steps {
        let obs = env.observe();
        agent.act(&obs, &mut unit).unwrap();
        d.pursued.push(agent.goal().to_vec());
        d.reset_steps += u64::from(agent.phase() == Phase::Reset);
        env.step(&unit).unwrap();
        let next = env.observe();
        let fb =
            agent.observe(StepRecord { obs: &obs, action: &unit, next_obs: &next, env_step: i + 1 }).unwrap();
        d.events.extend(fb.events);
        d.events.extend(agent.cur.out.take_events());
        stuck_for = if env.is_irreversible() { stuck_for + 1 } else { 0 };
        match supervisor {
            Supervisor::Patience(patience) => {
                if stuck_for > 0 && (stuck_for >= patience || fb.phase_ended) {
                    env.manual_reset(&mut stream(i, "r")).unwrap();
                    agent.on_manual_reset(&env.observe(), &ResetCause::Irreversible).unwrap();
                    d.manual += 1;
                    stuck_for = 0;
                }
            }
            Supervisor::Clock { start } => {
                let cause = if stuck_for > 0 {
                    d.manual += 1;
                    ResetCause::Irreversible
                } else if fb.episode_reset {
                    d.clock += 1;
                    ResetCause::EpisodeEnd
                } else {
                    continue;
                };
                env.set_state(&start).unwrap();
                agent.on_manual_reset(&env.observe(), &cause).unwrap();
                stuck_for = 0;
            }
        }
    }
    d
}

/// Drives `agent` for `steps`, a manual reset as soon as it is irreversible; returns all events.
fn drive(agent: &mut Rsa, env: &mut PointRoom, steps: u64) -> Vec<AgentEvent> {
    drive_with(agent, env, steps, Supervisor::Patience(1)).events
}

#[test]
fn selected_goal_is_in_the_band_whenever_a_candidate_is() {
    let cfg = RsaConfig { sf_warmup: u64::MAX, ..RsaConfig::default() };
    let (mut agent, mut env) = rsa(cfg, 0.3, 2.0);
    let mut unit = [0.0; 2];
    let obs = env.observe();
    agent.on_manual_reset(&obs, &ResetCause::Initial).unwrap();
    drive(&mut agent, &mut env, 400); // fill B_r and G
    let (l1, l2) = (agent.cfg.lambda1, agent.cfg.lambda2);
    let mut checked = 0;
    for _ in 0..300 {
        agent.cur.last = None;
        let s = env.observe().state;
        let (g, score, how) = agent.get_informative_goal(&s);
        // Re-score the very candidate list the selection saw.
        let cands = agent.scratch.candidates.clone();
        let states = agent.scratch.score_states.clone();
        let n_s = states.len() / 2;
        let mut cross = vec![0.0; n_s * cands.len() / 2];
        agent.sie.predict_cross(&states, &cands, &mut cross);
        let scores: Vec<f32> = cross.chunks_exact(n_s).map(|r| r.iter().sum::<f32>() / n_s as f32).collect();
        let any_informative = scores.iter().any(|s| (l1..=l2).contains(s));
        let score = score.unwrap();
        assert_eq!(any_informative, how == "informative", "how = {how}");
        if any_informative {
            assert!((l1..=l2).contains(&score), "picked {g:?} with score {score} outside the band");
            checked += 1;
        }
        agent.act(&env.observe(), &mut unit).unwrap();
    }
    assert!(checked > 100, "the band was rarely populated ({checked}); the test says little");
}

#[test]
fn forward_phase_aborts_when_psi_falls_below_lambda3() {
    let cfg = RsaConfig {
        sf_warmup: 0,
        lambda3: AbortThreshold::Absolute { value: 0.5 },
        lambda1: 0.0,
        lambda2: 1.0, // every state is informative: the forward phase starts at once
        ..RsaConfig::default()
    };
    let (mut agent, mut env) = rsa(cfg, 0.3, 0.6);
    agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
    // Start in the psi = 0 region: the first forward action must be aborted.
    env.set_state(&[0.65, 0.5]).unwrap();
    let mut unit = [0.0; 2];
    let obs = env.observe();
    agent.act(&obs, &mut unit).unwrap();
    assert_eq!(agent.phase(), Phase::Reset, "no abort in the psi = 0 region");
    let events = agent.cur.out.take_events();
    assert!(
        events
            .iter()
            .any(|e| matches!(e, AgentEvent::Abort { psi, lambda3, state } if *psi == 0.0 && *lambda3 == 0.5 && state[..] == [0.65, 0.5]))
    );
    // `act` decides, `observe` learns: the penalty transition goes to pi_f's buffer (as a
    // terminal transition) with the step, not before.
    assert_eq!(agent.pi_f.buffer().len(), 0, "act learned");
    assert_eq!(agent.b_f.len(), 0, "act labelled");
    agent.observe(StepRecord { obs: &obs, action: &unit, next_obs: &obs, env_step: 1 }).unwrap();
    assert_eq!(agent.pi_f.buffer().len(), 1);
    // Where psi = 1 there is no abort.
    env.set_state(&[0.2, 0.5]).unwrap();
    agent.act(&env.observe(), &mut unit).unwrap(); // reset phase ends at once (band = [0, 1])
    assert_eq!(agent.phase(), Phase::Forward);
}

#[test]
fn after_a_failure_the_next_goal_is_the_final_achieved_goal() {
    // Both RSA and RSA w/o SIE reuse the final state (the paper: both variants do).
    for use_sie in [true, false] {
        let cfg = RsaConfig {
            sf_warmup: u64::MAX,
            t_forward: 5,
            lambda1: 0.0,
            lambda2: 1.0,
            use_sie,
            ..RsaConfig::default()
        };
        let (mut agent, mut env) = rsa(cfg, 0.3, 2.0);
        agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
        let mut seen = 0;
        let mut unit = [0.0; 2];
        for i in 0..1500 {
            let obs = env.observe();
            let k = agent.iteration();
            agent.act(&obs, &mut unit).unwrap();
            if agent.iteration() > k && matches!(agent.cur.last, Some(Outcome::Failed { .. })) {
                assert_eq!(
                    agent.goal(),
                    &obs.achieved_goal[..],
                    "use_sie {use_sie}: next goal is not m(s_T)"
                );
                seen += 1;
            }
            env.step(&unit).unwrap();
            let next = env.observe();
            agent.observe(StepRecord { obs: &obs, action: &unit, next_obs: &next, env_step: i + 1 }).unwrap();
            if env.is_irreversible() {
                env.manual_reset(&mut stream(i, "r")).unwrap();
                agent.on_manual_reset(&env.observe(), &ResetCause::Irreversible).unwrap();
            }
        }
        assert!(seen > 5, "use_sie {use_sie}: too few failures observed: {seen}");
    }
}

#[test]
fn candidate_set_stays_bounded() {
    let cfg = RsaConfig { sf_warmup: u64::MAX, t_forward: 3, candidate_capacity: 16, ..RsaConfig::default() };
    let (mut agent, mut env) = rsa(cfg, 0.3, 2.0);
    agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
    drive(&mut agent, &mut env, 3000);
    assert!(agent.iteration() > 100, "only {} iterations", agent.iteration());
    assert_eq!(agent.candidates().len(), 16);
}

#[test]
fn save_and_load_restore_identical_behaviour() {
    let (mut a, mut env_a) = rsa(RsaConfig { sf_warmup: 100, ..RsaConfig::default() }, 0.3, 0.8);
    a.on_manual_reset(&env_a.observe(), &ResetCause::Initial).unwrap();
    drive(&mut a, &mut env_a, 700);
    let saved = a.save_state().unwrap();
    let state = env_a.observe().state;
    let (mut b, mut env_b) = rsa(RsaConfig { sf_warmup: 100, ..RsaConfig::default() }, 0.3, 0.8);
    b.load_state(&saved).unwrap();
    env_b.set_state(&state).unwrap();
    let ea = drive(&mut a, &mut env_a, 500);
    let eb = drive(&mut b, &mut env_b, 500);
    assert_eq!(ea, eb);
    assert_eq!(env_a.observe(), env_b.observe());
}

#[test]
fn checkpoints_from_before_reset_hindsight_load_and_mid_reset_rollouts_survive_a_save() {
    let cfg = || RsaConfig { sf_warmup: 100, sie_reset_hindsight: 1, ..RsaConfig::default() };
    let (mut a, mut env_a) = rsa(cfg(), 0.3, 0.8);
    a.on_manual_reset(&env_a.observe(), &ResetCause::Initial).unwrap();
    // Stop inside a reset rollout, so that its states are part of the saved state.
    let mut steps = 0;
    while steps < 700 || a.phase() != Phase::Reset || a.reset_rollout.states.is_empty() {
        drive(&mut a, &mut env_a, 1);
        steps += 1;
        assert!(steps < 5000, "no reset rollout under way after {steps} steps");
    }
    let saved = a.save_state().unwrap();
    let state = env_a.observe().state;
    let (mut b, mut env_b) = rsa(cfg(), 0.3, 0.8);
    b.load_state(&saved).unwrap();
    assert_eq!(b.reset_rollout, a.reset_rollout);
    env_b.set_state(&state).unwrap();
    assert_eq!(drive(&mut a, &mut env_a, 300), drive(&mut b, &mut env_b, 300));
    assert_eq!(a.b_f, b.b_f);

    // The layout before `reset_rollout` was that state without its last field; postcard writes an
    // empty `ResetRollout` as two zero lengths.
    let (mut c, _env) = rsa(RsaConfig { sf_warmup: 100, ..RsaConfig::default() }, 0.3, 0.8);
    c.on_manual_reset(&env_a.observe(), &ResetCause::Initial).unwrap();
    let now = c.save_state().unwrap();
    assert_eq!(&now[now.len() - 2..], &[0, 0]);
    let (mut d, _env) = rsa(RsaConfig { sf_warmup: 100, ..RsaConfig::default() }, 0.3, 0.8);
    d.load_state(&now[..now.len() - 2]).expect("a checkpoint of the old layout loads");
    assert_eq!(d.save_state().unwrap(), now);
}

#[test]
fn reset_actions_judged_irreversible_get_the_reset_penalty_when_set() {
    // RegionSf: psi = 0 beyond x = 0.6; I = exp(-d / 0.3) > 0.009 in the unit room, so with the
    // band [0, 0.001] nothing is informative and the agent stays in its reset phase; no explorer
    // bonus, so the reset reward is the penalty alone.
    for (reset_penalty, want) in [(None, -5.0), (Some(0.0), 0.0), (Some(2.5), -2.5)] {
        let cfg = RsaConfig {
            sf_warmup: 0,
            lambda3: AbortThreshold::Absolute { value: 0.5 },
            lambda1: 0.0,
            lambda2: 0.001,
            bonus_scale: 0.0,
            reset_penalty,
            ..RsaConfig::default()
        };
        let (mut agent, mut env) = rsa(cfg, 0.3, 0.6);
        agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
        env.set_state(&[0.65, 0.5]).unwrap();
        let mut unit = [0.0; 2];
        let obs = env.observe();
        agent.act(&obs, &mut unit).unwrap();
        assert_eq!(agent.phase(), Phase::Reset);
        let fb = agent.observe(StepRecord { obs: &obs, action: &unit, next_obs: &obs, env_step: 1 }).unwrap();
        assert_eq!(fb.stats.get("charts/reset_reward"), Some(want), "reset_penalty {reset_penalty:?}");
    }
}

#[test]
fn an_endpoint_the_supervisor_had_to_reset_is_never_a_goal() {
    // Short forward rollouts that often time out inside the corner trap, no abort (psi never
    // trusted): without the rule, the trap position becomes the next goal (failure endpoint)
    // and joins G.
    for use_sie in [true, false] {
        let cfg = RsaConfig {
            sf_warmup: u64::MAX,
            t_forward: 4,
            t_reset: 4,
            lambda1: 0.0,
            lambda2: 1.0,
            use_sie,
            ..RsaConfig::default()
        };
        let (mut agent, mut env) = rsa(cfg, 0.3, 2.0);
        agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
        let trap = PointRoomConfig::with_corner_trap().traps[0];
        let Drive { pursued, manual: resets, .. } =
            drive_with(&mut agent, &mut env, 6000, Supervisor::Patience(3));
        assert!(resets > 10, "the trap was rarely entered ({resets}); the test says little");
        // rho_g excludes the trap, so a goal inside it can only be an endpoint of a rollout.
        let in_trap = pursued.iter().filter(|g| trap.contains(g[0], g[1])).count();
        assert_eq!(in_trap, 0, "use_sie {use_sie}: a trap position was pursued for {in_trap} steps");
        let held = agent.candidates().goals().chunks_exact(2).filter(|g| trap.contains(g[0], g[1])).count();
        assert_eq!(held, 0, "use_sie {use_sie}: {held} trap positions in G");
    }
}

#[test]
fn every_forward_state_also_gets_a_hindsight_pair_reached_later_in_its_rollout() {
    for hindsight in [0usize, 1, 3] {
        let cfg = RsaConfig { sie_hindsight: hindsight, ..RsaConfig::default() };
        let (mut agent, _env) = rsa(cfg, 0.3, 2.0);
        // A failed 4-step rollout: states s_t = (t, 0), achieved goals m(s_{t+1}) = (t + 1, 0).
        agent.cur.g_k = vec![9.0, 9.0];
        agent.cur.rollout = (0..4).flat_map(|t| [t as f32, 0.0]).collect();
        agent.cur.rollout_ag = (0..4).flat_map(|t| [t as f32 + 1.0, 0.0]).collect();
        agent.end_forward(Outcome::Failed { final_achieved: vec![4.0, 0.0] }, Some(&[4.0, 0.0]), None);
        agent.pay_owed_learning();
        let n = agent.b_f.len();
        assert_eq!(n, 4 * (1 + hindsight));
        let b = agent.b_f.window(n);
        let (mut given, mut later) = (0, 0);
        for i in 0..n {
            let (s, g, e) = (&b.states[2 * i..2 * i + 2], &b.goals[2 * i..2 * i + 2], b.labels[i]);
            if g == [9.0, 9.0] {
                assert_eq!(e, 0.0, "the given goal of a failed rollout is a negative");
                given += 1;
            } else {
                assert_eq!(e, 1.0);
                assert!(g[0] > s[0] && g[0] <= 4.0 && g[1] == 0.0, "({s:?}, {g:?}) is not reached later");
                later += 1;
            }
        }
        assert_eq!((given, later), (4, 4 * hindsight));
    }
    // A rollout ended by a manual reset gives no hindsight pairs.
    let (mut agent, _env) = rsa(RsaConfig::default(), 0.3, 2.0);
    agent.cur.rollout = vec![0.0, 0.0, 1.0, 0.0];
    agent.cur.rollout_ag = vec![1.0, 0.0, 2.0, 0.0];
    agent.end_forward(Outcome::Aborted, None, None);
    agent.pay_owed_learning();
    assert_eq!(agent.b_f.len(), 2);
}

#[test]
fn a_hindsight_window_keeps_hindsight_goals_near_their_state() {
    let cfg = RsaConfig { sie_hindsight: 4, sie_hindsight_window: 2, ..RsaConfig::default() };
    let (mut agent, _env) = rsa(cfg, 0.3, 2.0);
    // A failed 12-step rollout: states s_t = (t, 0), achieved goals m(s_{t+1}) = (t + 1, 0).
    given_rollout(&mut agent, 12);
    agent.end_forward(Outcome::Failed { final_achieved: vec![12.0, 0.0] }, Some(&[12.0, 0.0]), None);
    agent.pay_owed_learning();
    let n = agent.b_f.len();
    assert_eq!(n, 12 * (1 + 4));
    let b = agent.b_f.window(n);
    let mut ahead = std::collections::BTreeSet::new();
    for i in 0..n {
        let (s, g) = (&b.states[2 * i..2 * i + 2], &b.goals[2 * i..2 * i + 2]);
        if g != [9.0, 9.0] {
            // m(s_{t'}) = t' + 1 with t <= t' <= t + 2.
            let k = g[0] - s[0];
            assert!((1.0..=3.0).contains(&k), "({s:?}, {g:?}) lies {k} steps ahead, beyond the window");
            ahead.insert(k as i32);
        }
    }
    assert_eq!(ahead.into_iter().collect::<Vec<_>>(), vec![1, 2, 3], "every offset in the window is drawn");
}

#[test]
fn reset_hindsight_labels_the_reset_rollouts_the_supervisor_did_not_end() {
    // Unit: a 3-step reset rollout that ended by Eq. 2 gives k pairs per state, reached later in it.
    let cfg = RsaConfig { sie_reset_hindsight: 2, ..RsaConfig::default() };
    let (mut agent, _env) = rsa(cfg, 0.3, 2.0);
    agent.reset_rollout.states = vec![0.0, 0.0, 1.0, 0.0, 2.0, 0.0];
    agent.reset_rollout.achieved = vec![1.0, 0.0, 2.0, 0.0, 3.0, 0.0];
    agent.owed.reset_rollout_ended = true;
    agent.pay_owed_learning();
    let b = agent.b_f.window(agent.b_f.len());
    assert_eq!(b.labels, vec![1.0; 6]);
    for i in 0..6 {
        let (s, g) = (&b.states[2 * i..2 * i + 2], &b.goals[2 * i..2 * i + 2]);
        assert!(g[0] > s[0] && g[0] <= 3.0 && g[1] == 0.0, "({s:?}, {g:?}) is not reached later");
    }
    assert!(agent.reset_rollout.states.is_empty() && agent.reset_rollout.achieved.is_empty());
    // A reset rollout the supervisor ended gives nothing, and nothing of it is left for the next.
    agent.cur.phase = Phase::Reset;
    agent.reset_rollout.states = vec![5.0, 0.0];
    agent.reset_rollout.achieved = vec![6.0, 0.0];
    let (env, n) = (PointRoom::new(PointRoomConfig::with_corner_trap()).unwrap(), agent.b_f.len());
    agent.on_manual_reset(&env.observe(), &ResetCause::Irreversible).unwrap();
    assert_eq!(agent.b_f.len(), n);
    assert!(agent.reset_rollout.states.is_empty());

    // Driven: with Eq. 3's labels only, every pair's goal is a pursued `g_k`; the option adds two
    // pairs per reset step (less the rollouts the supervisor ended and the one still running).
    let mut pairs_off_goal = vec![];
    for k in [0usize, 2] {
        let cfg = RsaConfig { sie_hindsight: 0, sie_reset_hindsight: k, ..RsaConfig::default() };
        let (mut agent, mut env) = rsa(cfg, 0.3, 2.0);
        agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
        let d = drive_with(&mut agent, &mut env, 3000, Supervisor::Patience(3));
        let goals: Vec<&Vec<f32>> = d.pursued.iter().collect();
        let b = agent.b_f.window(agent.b_f.len());
        let off = b.goals.chunks_exact(2).filter(|g| !goals.iter().any(|p| p.as_slice() == *g)).count();
        assert!(d.reset_steps > 100, "the reset policy acted {} steps; the test says little", d.reset_steps);
        pairs_off_goal.push((off, d.reset_steps));
    }
    assert_eq!(pairs_off_goal[0].0, 0, "without the option every pair has a pursued goal");
    let (off, reset_steps) = pairs_off_goal[1];
    assert!(
        off as u64 > reset_steps && off as u64 <= 2 * reset_steps,
        "{off} hindsight pairs from {reset_steps} reset steps"
    );
}

#[test]
fn random_negatives_pair_every_forward_state_with_goals_of_g_labelled_unreachable() {
    let cfg = RsaConfig { sie_hindsight: 0, sie_random_negatives: 2, ..RsaConfig::default() };
    let (mut agent, _env) = rsa(cfg, 0.3, 2.0);
    // With G empty there is nothing to draw from: Eq. 3's labels only.
    given_rollout(&mut agent, 3);
    agent.end_forward(Outcome::Reached, None, None);
    agent.pay_owed_learning();
    assert_eq!(agent.b_f.len(), 3);
    let mut rng = stream(5, "g");
    for g in [[7.0, 1.0], [8.0, 2.0]] {
        agent.candidates.offer(&g, &mut rng);
        agent.candidates.confirm_last();
    }
    given_rollout(&mut agent, 3);
    agent.end_forward(Outcome::Reached, None, None);
    agent.pay_owed_learning();
    let n = agent.b_f.len();
    assert_eq!(n, 3 + 3 * (1 + 2));
    let b = agent.b_f.window(n);
    let negatives: Vec<(&[f32], &[f32])> = (0..n)
        .filter(|&i| b.labels[i] == 0.0)
        .map(|i| (&b.states[2 * i..2 * i + 2], &b.goals[2 * i..2 * i + 2]))
        .collect();
    assert_eq!(negatives.len(), 6, "the reached rollout's own labels are positives");
    for (s, g) in &negatives {
        assert!(g == &[7.0, 1.0] || g == &[8.0, 2.0], "{g:?} is not in G");
        assert!(s[1] == 0.0 && s[0] < 3.0, "{s:?} is not a state of the rollout");
    }
}

/// A running forward rollout of `len` states `(t, 0)` towards the goal `(9, 9)`, each step
/// reaching `(t + 1, 0)`.
fn given_rollout(agent: &mut Rsa, len: usize) {
    agent.cur.g_k = vec![9.0, 9.0];
    agent.cur.rollout = (0..len).flat_map(|t| [t as f32, 0.0]).collect();
    agent.cur.rollout_ag = (0..len).flat_map(|t| [t as f32 + 1.0, 0.0]).collect();
}

#[test]
fn an_aborted_rollout_is_labelled_a_failure_unless_sie_label_aborts_is_off() {
    for (label_aborts, negatives) in [(true, 3), (false, 0)] {
        let cfg = RsaConfig { sie_hindsight: 0, sie_label_aborts: label_aborts, ..RsaConfig::default() };
        let (mut agent, _env) = rsa(cfg, 0.3, 2.0);
        given_rollout(&mut agent, 3);
        let by = AbortedAction { state: vec![2.0, 0.0], action: vec![0.0, 0.0], achieved: vec![3.0, 0.0] };
        agent.end_forward(Outcome::Aborted, Some(&[3.0, 0.0]), Some(by));
        agent.pay_owed_learning();
        assert_eq!(agent.b_f.len(), negatives, "sie_label_aborts = {label_aborts}");
        assert!(agent.b_f.window(negatives).labels.iter().all(|&e| e == 0.0));
        // A rollout ended by a manual reset (no abort) is a failure either way.
        given_rollout(&mut agent, 3);
        agent.end_forward(Outcome::Aborted, None, None);
        agent.pay_owed_learning();
        assert_eq!(agent.b_f.len(), negatives + 3, "sie_label_aborts = {label_aborts}");
    }
}

#[test]
fn a_failure_prefix_labels_only_the_start_of_a_timed_out_rollout() {
    let cfg = RsaConfig { sie_hindsight: 0, sie_failure_prefix: 0.5, ..RsaConfig::default() };
    let (mut agent, _env) = rsa(cfg, 0.3, 2.0);
    given_rollout(&mut agent, 5);
    agent.end_forward(Outcome::Failed { final_achieved: vec![5.0, 0.0] }, Some(&[5.0, 0.0]), None);
    agent.pay_owed_learning();
    let b = agent.b_f.window(agent.b_f.len());
    assert_eq!(b.labels, vec![0.0; 3], "ceil(0.5 x 5) negatives");
    assert_eq!(b.states, vec![0.0, 0.0, 1.0, 0.0, 2.0, 0.0], "from the rollout's start");
    // A reached rollout labels every state.
    given_rollout(&mut agent, 5);
    agent.end_forward(Outcome::Reached, Some(&[9.0, 9.0]), None);
    agent.pay_owed_learning();
    assert_eq!(agent.b_f.len(), 3 + 5);
    let bad = RsaConfig { sie_failure_prefix: 0.0, ..RsaConfig::default() };
    let err = bad.validate("algorithm").expect_err("0 labels nothing");
    assert!(err.to_string().contains("sie_failure_prefix"), "{err}");
}

#[test]
fn goal_exploration_draws_uniform_goals_pursued_from_where_the_agent_stands() {
    let cfg = RsaConfig { sf_warmup: u64::MAX, goal_exploration: 1.0, ..RsaConfig::default() };
    let (mut agent, mut env) = rsa(cfg, 0.3, 2.0);
    agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
    let events = drive(&mut agent, &mut env, 1500);
    let hows: Vec<&str> = events
        .iter()
        .filter_map(|e| match e {
            AgentEvent::GoalSelected { how, .. } => Some(how.as_str()),
            _ => None,
        })
        .collect();
    assert!(hows.len() > 10, "{} goal selections", hows.len());
    // Every selection is an exploration one, except right after a timed-out rollout.
    assert!(hows.iter().all(|h| *h == "explore" || *h == "failure_endpoint"), "{hows:?}");
    assert!(hows.contains(&"explore"));
    // An exploration iteration has no reset phase: the forward phase begins at its first step.
    let to_forward: Vec<&str> = events
        .iter()
        .filter_map(|e| match e {
            AgentEvent::PhaseSwitch { to: Phase::Forward, reason, .. } => Some(reason.as_str()),
            _ => None,
        })
        .collect();
    let explored = hows.iter().filter(|h| **h == "explore").count();
    assert!(
        to_forward.iter().filter(|r| **r == "reset_len").count() >= explored.saturating_sub(1),
        "{to_forward:?}"
    );
    let after_failures = hows.iter().filter(|h| **h == "failure_endpoint").count();
    let searched = to_forward.iter().filter(|r| **r == "informative_state").count();
    assert!(searched <= after_failures, "only a failure-endpoint goal has a reset phase: {to_forward:?}");

    // Off (the default), the same room never explores.
    let (mut agent, mut env) = rsa(RsaConfig { sf_warmup: u64::MAX, ..RsaConfig::default() }, 0.3, 2.0);
    agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
    let events = drive(&mut agent, &mut env, 1500);
    assert!(!events.iter().any(|e| matches!(e, AgentEvent::GoalSelected { how, .. } if how == "explore")));
}

#[test]
fn goal_exploration_outside_zero_to_one_is_refused_naming_the_field() {
    let cfg = RsaConfig { goal_exploration: 1.5, ..RsaConfig::default() };
    let err = cfg.validate("algorithm").unwrap_err().to_string();
    assert!(err.contains("algorithm.goal_exploration") && err.contains("[0, 1]"), "{err}");
}

#[test]
fn episodic_resets_start_every_rollout_where_the_clock_put_the_agent() {
    // psi = 0 beyond x = 0.3: forward rollouts heading there are aborted.
    let cfg = RsaConfig {
        episodic_resets: true,
        sf_warmup: 0,
        lambda3: AbortThreshold::Absolute { value: 0.5 },
        t_forward: 20,
        ..RsaConfig::default()
    };
    let (mut agent, mut env) = rsa(cfg.clone(), 0.3, 0.3);
    let start = [0.1, 0.1];
    env.set_state(&start).unwrap();
    agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
    let Drive { events, clock, manual, reset_steps, .. } =
        drive_with(&mut agent, &mut env, 3000, Supervisor::Clock { start });
    let (mut ended, mut aborts, mut starts) = (0, 0, 0);
    for e in &events {
        match e {
            AgentEvent::PhaseSwitch { to: Phase::Reset, reason, .. } => {
                ended += 1;
                aborts += u64::from(reason == "abort");
            }
            AgentEvent::PhaseSwitch { to: Phase::Forward, reason, state, .. } => {
                starts += 1;
                assert_eq!(reason, "reset_len", "a forward phase began after a reset phase");
                assert_eq!(state[..], start, "a forward phase began away from the clock's reset");
            }
            _ => {}
        }
    }
    assert!(aborts > 5 && ended - aborts > 5, "{aborts} aborts of {ended} rollouts: the test says little");
    // Every ended rollout was followed by one reset: the clock's, or a manual one that came first.
    assert!(
        clock + manual <= ended && clock + manual + 1 >= ended,
        "{clock} + {manual} resets, {ended} rollouts"
    );
    assert!(starts + 1 >= ended, "{starts} forward phases, {ended} rollouts");
    // The reset policy acts only the one step after each abort (the aborted action is never run).
    assert!(reset_steps <= aborts, "{reset_steps} reset-policy steps, {aborts} aborts");
    // Eq. 1 scores goals from the start, not over B_r (which holds only the states after aborts).
    assert!(!agent.pi_r.buffer().is_empty());
    let mut scored = 0;
    for e in &events {
        if let AgentEvent::GoalSelected { goal, score: Some(score), .. } = e {
            let mut i = [0.0];
            agent.estimator_mut().predict(&start, goal, &mut i);
            assert_eq!(i[0], *score, "the score is I(start, g): a mean over the start alone");
            scored += 1;
        }
    }
    assert!(scored > 10, "{scored} scored goals");

    // Off (the default), the clock never asks.
    let (mut agent, mut env) = rsa(RsaConfig { episodic_resets: false, ..cfg }, 0.3, 0.3);
    env.set_state(&start).unwrap();
    agent.on_manual_reset(&env.observe(), &ResetCause::Initial).unwrap();
    let Drive { clock, reset_steps, .. } =
        drive_with(&mut agent, &mut env, 3000, Supervisor::Clock { start });
    assert_eq!(clock, 0);
    assert!(reset_steps > 100, "{reset_steps} reset-policy steps without the control");
}

/// `psi`'s data: the displacement `||m(s') - m(s)||` of every recorded step, bounded by
/// `phi_clip` when it is set.
fn recorded_phi(phi_clip: Option<f32>) -> Vec<(f32, f32)> {
    let cfg = RsaConfig { sf_warmup: u64::MAX, phi_clip, ..RsaConfig::default() };
    let (mut agent, mut env) = rsa(cfg, 0.3, 2.0);
    drive(&mut agent, &mut env, 300);
    let mut batch = TransitionBatch::new(agent.sf_data.len(), agent.sf_data.dims());
    agent.sf_data.recent(&mut batch);
    (0..batch.n)
        .map(|i| {
            let moved = crate::l2(&batch.next_states[2 * i..2 * i + 2], &batch.states[2 * i..2 * i + 2]);
            (moved, batch.rewards[i])
        })
        .collect()
}

#[test]
fn phi_is_the_displacement_of_m_and_phi_clip_bounds_it() {
    let free = recorded_phi(None);
    assert_eq!(free.len(), 300);
    for (moved, phi) in &free {
        approx::assert_abs_diff_eq!(*phi, *moved, epsilon = 1e-6);
    }
    let clip = 0.02;
    assert!(
        free.iter().filter(|(m, _)| *m > clip).count() > 100,
        "the room's steps mostly move more than the clip"
    );
    let bounded = recorded_phi(Some(clip));
    for (moved, phi) in &bounded {
        approx::assert_abs_diff_eq!(*phi, moved.min(clip), epsilon = 1e-6);
    }
    assert!(bounded.iter().any(|(m, _)| *m < clip), "small steps keep their displacement");
}

#[test]
fn phi_clip_must_be_positive() {
    for c in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        let err = RsaConfig { phi_clip: Some(c), ..RsaConfig::default() }.validate("algorithm").unwrap_err();
        assert!(err.to_string().contains("algorithm.phi_clip"), "{err}");
    }
    assert!(RsaConfig { phi_clip: Some(0.01), ..RsaConfig::default() }.validate("algorithm").is_ok());
}
