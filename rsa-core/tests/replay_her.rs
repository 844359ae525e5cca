//! HER "future" relabelling draws goals from the same rollout's future and recomputes rewards.

use approx::assert_abs_diff_eq;
use rsa_core::{
    GoalReward, Relabel, ReplayBuffer, SuccessCriterion, Transition, TransitionBatch, TransitionDims, stream,
};

fn dims() -> TransitionDims {
    TransitionDims { state: 1, goal: 1, action: 1 }
}

/// Pushes rollouts whose achieved goals encode (rollout, step): ag = 100 * rollout + step.
fn filled(capacity: usize, rollouts: usize, len: usize) -> ReplayBuffer {
    let mut b = ReplayBuffer::new(capacity, dims());
    for r in 0..rollouts {
        for t in 0..len {
            let code = (100 * r + t) as f32;
            let ag = [code + 1.0];
            b.push(&Transition {
                state: &[code],
                action: &[0.0],
                reward: -1.0,
                extra_reward: 0.0,
                next_state: &[code + 1.0],
                goal: &[-1000.0],
                next_achieved: &ag,
                done: false,
                keep_done: false,
            });
        }
        b.end_rollout();
    }
    b
}

#[test]
fn future_goals_come_from_the_same_rollout_future() {
    let b = filled(10_000, 20, 30);
    let reward = GoalReward::sparse(SuccessCriterion::L2 { eps: 0.5 });
    let mut batch = TransitionBatch::new(4096, dims());
    b.sample(&mut stream(1, "t"), Relabel::Future { k: 4 }, &reward, &mut batch);
    let mut relabelled = 0;
    for i in 0..batch.n {
        let s = batch.states[i];
        let g = batch.goals[i];
        if g == -1000.0 {
            assert_eq!(batch.rewards[i], -1.0);
            continue;
        }
        relabelled += 1;
        let (r_s, r_g) = ((s / 100.0).floor(), ((g - 1.0) / 100.0).floor());
        assert_eq!(r_s, r_g, "goal {g} from another rollout than state {s}");
        assert!(g >= s + 1.0, "goal {g} is from the past of state {s}");
        let expect = if (batch.next_achieved[i] - g).abs() < 0.5 { 0.0 } else { -1.0 };
        assert_eq!(batch.rewards[i], expect, "reward not recomputed");
        assert_eq!(batch.dones[i], if expect == 0.0 { 1.0 } else { 0.0 });
    }
    let frac = relabelled as f64 / batch.n as f64;
    assert_abs_diff_eq!(frac, 0.8, epsilon = 0.04); // k / (k + 1)
    // Some relabelled goals are the transition's own achieved goal: reward 0 must occur.
    assert!(batch.rewards.contains(&0.0));
}

#[test]
fn wrapped_ring_keeps_rollouts_consistent() {
    let b = filled(257, 20, 30); // overwrites the oldest rollouts mid-way
    assert_eq!(b.len(), 257);
    let reward = GoalReward::sparse(SuccessCriterion::L2 { eps: 0.5 });
    let mut batch = TransitionBatch::new(2048, dims());
    b.sample(&mut stream(2, "t"), Relabel::Future { k: 4 }, &reward, &mut batch);
    for i in 0..batch.n {
        let (s, g) = (batch.states[i], batch.goals[i]);
        assert!(s >= 100.0 * 11.0, "state {s} should have been overwritten");
        if g != -1000.0 {
            assert_eq!((s / 100.0).floor(), ((g - 1.0) / 100.0).floor());
            assert!(g >= s + 1.0);
        }
    }
}

#[test]
fn open_rollout_future_is_bounded_by_newest() {
    let mut b = ReplayBuffer::new(100, dims());
    for t in 0..10 {
        let v = t as f32;
        b.push(&Transition {
            state: &[v],
            action: &[0.0],
            reward: -1.0,
            extra_reward: -5.0,
            next_state: &[v + 1.0],
            goal: &[-1000.0],
            next_achieved: &[v + 1.0],
            done: false,
            keep_done: false,
        });
    }
    let reward = GoalReward::sparse(SuccessCriterion::L2 { eps: 0.5 });
    let mut batch = TransitionBatch::new(512, dims());
    b.sample(&mut stream(3, "t"), Relabel::Future { k: 4 }, &reward, &mut batch);
    for i in 0..batch.n {
        if batch.goals[i] != -1000.0 {
            assert!(batch.goals[i] <= 10.0 && batch.goals[i] >= batch.states[i] + 1.0);
            // The goal-independent penalty survives relabelling.
            assert!(batch.rewards[i] == -5.0 || batch.rewards[i] == -6.0);
        }
    }
}

/// An abort is terminal under every relabelled goal, whatever its penalty (0 included: its extra
/// reward is then -0.0); a goal-dependent ending is terminal only where the new goal is reached.
#[test]
fn an_abort_stays_terminal_under_relabelling_even_without_penalty() {
    for (keep_done, penalty) in [(true, 0.0f32), (true, 5.0), (false, 0.0)] {
        let mut b = ReplayBuffer::new(100, dims());
        for t in 0..10 {
            let v = t as f32;
            b.push(&Transition {
                state: &[v],
                action: &[0.0],
                reward: -1.0 - penalty,
                extra_reward: -penalty,
                next_state: &[v + 1.0],
                goal: &[-1000.0],
                next_achieved: &[v + 1.0],
                done: true,
                keep_done,
            });
            b.end_rollout();
        }
        let reward = GoalReward::sparse(SuccessCriterion::L2 { eps: 0.5 });
        let mut batch = TransitionBatch::new(256, dims());
        b.sample(&mut stream(4, "t"), Relabel::Future { k: 4 }, &reward, &mut batch);
        let mut relabelled = 0;
        for i in 0..batch.n {
            // One-step rollouts: a relabelled goal is the transition's own achieved goal, which
            // counts as reached; so look at the stored-goal rows too.
            assert!(batch.dones[i] == 0.0 || batch.dones[i] == 1.0, "dones are 0/1 in a batch");
            if batch.goals[i] == -1000.0 {
                assert_eq!(batch.dones[i], 1.0, "the stored goal keeps the stored flag");
            } else {
                relabelled += 1;
            }
        }
        assert!(relabelled > 100);
        // Relabel to a goal the transition does not reach: only a goal-independent ending stays.
        let mut c = ReplayBuffer::new(100, dims());
        for t in 0..10 {
            let v = t as f32;
            c.push(&Transition {
                state: &[v],
                action: &[0.0],
                reward: -1.0 - penalty,
                extra_reward: -penalty,
                next_state: &[v + 1.0],
                goal: &[-1000.0],
                next_achieved: &[v + 1.0],
                done: t == 0,
                keep_done: keep_done && t == 0,
            });
        }
        c.end_rollout();
        c.sample(&mut stream(5, "t"), Relabel::Future { k: 4 }, &reward, &mut batch);
        let mut seen = 0;
        for i in 0..batch.n {
            if batch.states[i] == 0.0 && batch.goals[i] != -1000.0 && batch.goals[i] != 1.0 {
                seen += 1;
                let want = if keep_done { 1.0 } else { 0.0 };
                assert_eq!(batch.dones[i], want, "keep_done {keep_done}, penalty {penalty}");
            }
        }
        assert!(seen > 0, "no relabelled copy of the first transition to a goal it misses");
    }
}
