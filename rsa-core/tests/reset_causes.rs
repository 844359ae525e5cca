//! Manual resets are counted by cause the same way for every algorithm: a reset an agent asks for
//! by its own rule while it sits in a trap is a trap fall; the same rule in free space is the
//! agent's own. Phase switches are logged with the state they happened in.

use rsa_core::testing::{PointRoomConfig, PointRoomFactory};
use rsa_core::trainer::{
    Evaluator, EvaluatorConfig, RunDir, Supervisor, SupervisorConfig, Trainer, TrainerConfig,
};
use rsa_core::{
    Agent, AgentEvent, EnvFactory, Error, Feedback, Observation, Phase, ResetCause, StepRecord, stream,
};

/// Walks right along the bottom (into the corner trap at x >= 0.75), asks for a manual reset by
/// its own rule every `every` steps, and reports a phase switch at each request.
struct RuleEvery {
    every: u64,
    t: u64,
    heading: f32,
}

impl Agent for RuleEvery {
    fn name(&self) -> &str {
        "rule-every"
    }
    fn phase(&self) -> Phase {
        Phase::Reset
    }
    fn act(&mut self, _obs: &Observation, action: &mut [f32]) -> Result<(), Error> {
        action.copy_from_slice(&[self.heading, -1.0]);
        Ok(())
    }
    fn observe(&mut self, _step: StepRecord<'_>) -> Result<Feedback, Error> {
        self.t += 1;
        let mut fb = Feedback::default();
        if self.t.is_multiple_of(self.every) {
            fb.request_reset = Some("test_rule".into());
            fb.phase_ended = true;
            fb.events.push(AgentEvent::PhaseSwitch {
                from: Phase::Reset,
                to: Phase::Forward,
                reason: "test_rule".into(),
                state: vec![],
            });
        }
        Ok(fb)
    }
    fn on_manual_reset(&mut self, _obs: &Observation, _cause: &ResetCause) -> Result<(), Error> {
        // Alternate: the next stretch heads left (free space), the one after right (the trap).
        self.heading = -self.heading;
        Ok(())
    }
    fn act_greedy(&mut self, _s: &[f32], _g: &[f32], action: &mut [f32]) -> Result<(), Error> {
        action.fill(0.0);
        Ok(())
    }
    fn save_state(&self) -> Result<Vec<u8>, Error> {
        Ok(vec![])
    }
    fn load_state(&mut self, _bytes: &[u8]) -> Result<(), Error> {
        Ok(())
    }
}

#[test]
fn a_rule_reset_inside_a_trap_counts_as_a_trap_fall() {
    let f = PointRoomFactory::new(PointRoomConfig::with_corner_trap()).expect("room");
    let env = f.make(0).expect("env");
    let dir = std::env::temp_dir().join(format!("rsa_reset_causes_{}", std::process::id()));
    let run_dir = RunDir::create(&dir, "", false).expect("run dir");
    let ev =
        Evaluator::new(f.make(1).expect("eval env"), &EvaluatorConfig { episodes: 1, horizon: 2, seed: 1 });
    // Patience beyond the rule's period: only the rule ever resets.
    let sup = Supervisor::new(SupervisorConfig { patience: 1000 }, stream(0, "sup"));
    let tc = TrainerConfig { steps: 80, eval_every: 80, checkpoint_every: 0, ..TrainerConfig::default() };
    // 20 steps of 0.1 m from anywhere in the 1 m room reach a wall: the right stretches end in the
    // trap corner, the left ones at the left wall.
    // (The initial placement flips the heading too: the first stretch heads right.)
    let agent = RuleEvery { every: 20, t: 0, heading: -1.0 };
    let mut tr = Trainer::new(tc, env, Box::new(agent), sup, ev, Some(run_dir));
    let summary = tr.run(&mut ()).expect("run");
    let mut by_cause = summary.resets_by_cause.clone();
    by_cause.sort();
    assert_eq!(
        by_cause,
        vec![("irreversible".to_string(), 2), ("rule:test_rule".to_string(), 2)],
        "stretches 1 and 3 end in the trap, 2 and 4 at the left wall"
    );
    let text = std::fs::read_to_string(dir.join("events.jsonl")).expect("events");
    let switches: Vec<serde_json::Value> = text
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|e| e["event"] == "phase_switch")
        .collect();
    assert_eq!(switches.len(), 4);
    for s in &switches {
        let st = s["state"].as_array().expect("a state on every switch");
        assert_eq!(st.len(), 2, "the room's state (x, y)");
    }
    let x0 = switches[0]["state"][0].as_f64().expect("x");
    assert!(x0 >= 0.75, "the first stretch ends in the trap corner (x = {x0})");
    let _ = std::fs::remove_dir_all(&dir);
}
