//! What an agent owes the trainer at its next `observe`: the events since the last one, whether a
//! phase (episode) ended, and a manual reset its own rule asks for. RSA, LNT and R3L keep one in
//! their serialised loop state and hand it over with [`Outbox::feedback`].

use serde::{Deserialize, Serialize};

use crate::{AgentEvent, Feedback, Phase, Stats};

/// Events, phase end and reset request pending for the next [`Feedback`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct Outbox {
    #[serde(with = "crate::checkpoint::as_json")]
    events: Vec<AgentEvent>,
    phase_ended: bool,
    request_reset: Option<String>,
    /// Set and handed over within one env step (checkpoints fall between steps), so it is never
    /// saved and older checkpoints keep their shape.
    #[serde(skip)]
    episode_reset: bool,
}

impl Outbox {
    /// Records an event.
    pub(crate) fn push(&mut self, event: AgentEvent) {
        self.events.push(event);
    }

    /// Records the choice of goal `goal` for iteration `iteration`.
    pub(crate) fn goal_selected(&mut self, iteration: u64, goal: &[f32], score: Option<f32>, how: &str) {
        self.push(AgentEvent::GoalSelected { iteration, goal: goal.to_vec(), score, how: how.into() });
    }

    /// Records an abort by the irreversibility test at `state` (`psi <= lambda3`; LNT logs its
    /// `Q_reset` and `q_min` in the same two fields).
    pub(crate) fn aborted(&mut self, psi: f32, lambda3: f32, state: &[f32]) {
        self.push(AgentEvent::Abort { psi, lambda3, state: state.to_vec() });
    }

    /// Switches `phase` to `to` (recorded with `reason`), restarts the phase clock `t` and marks
    /// the phase as ended.
    pub(crate) fn switch(&mut self, phase: &mut Phase, t: &mut u64, to: Phase, reason: &str) {
        self.push(AgentEvent::PhaseSwitch { from: *phase, to, reason: reason.into(), state: Vec::new() });
        *phase = to;
        *t = 0;
        self.phase_ended = true;
    }

    /// Switches `phase` at `state` like [`Outbox::switch`]; `reported` says the phase's end was
    /// already handed over with the step that ended it ([`Outbox::phase_over`]), so it is not
    /// marked ended twice.
    pub(crate) fn switch_at(
        &mut self,
        phase: &mut Phase,
        t: &mut u64,
        to: Phase,
        reason: &str,
        state: &[f32],
        reported: bool,
    ) {
        self.push(AgentEvent::PhaseSwitch { from: *phase, to, reason: reason.into(), state: state.to_vec() });
        *phase = to;
        *t = 0;
        self.phase_ended |= !reported;
    }

    /// Marks the phase as ended by the step just observed (the switch follows at the next `act`):
    /// the supervisor judges the end of a phase with the step that ended it.
    pub(crate) fn phase_over(&mut self) {
        self.phase_ended = true;
    }

    /// Asks the trainer for a manual reset by the agent's own rule `rule` (ends the phase).
    pub(crate) fn request_reset(&mut self, rule: &str) {
        self.request_reset = Some(rule.into());
        self.phase_ended = true;
    }

    /// Asks the trainer for a reset by the clock ([`crate::ResetCause::EpisodeEnd`]), not a
    /// manual one.
    pub(crate) fn end_episode(&mut self) {
        self.episode_reset = true;
    }

    /// Drops a pending reset request (a manual reset happened meanwhile).
    pub(crate) fn cancel_reset(&mut self) {
        self.request_reset = None;
    }

    /// The feedback of this step with `stats`; empties the outbox.
    pub(crate) fn feedback(&mut self, stats: Stats) -> Feedback {
        Feedback {
            phase_ended: std::mem::take(&mut self.phase_ended),
            request_reset: self.request_reset.take(),
            episode_reset: std::mem::take(&mut self.episode_reset),
            events: std::mem::take(&mut self.events),
            stats,
        }
    }

    /// Takes the pending events (tests inspect them between steps).
    #[cfg(test)]
    pub(crate) fn take_events(&mut self) -> Vec<AgentEvent> {
        std::mem::take(&mut self.events)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feedback_hands_over_once_and_empties() {
        let mut o = Outbox::default();
        let (mut phase, mut t) = (Phase::Reset, 7);
        o.goal_selected(1, &[0.5, 0.5], Some(0.4), "informative");
        o.switch(&mut phase, &mut t, Phase::Forward, "t_reset");
        assert_eq!((phase, t), (Phase::Forward, 0));
        o.request_reset("rule:x");
        let f = o.feedback(Stats::default());
        assert!(f.phase_ended);
        assert_eq!(f.request_reset.as_deref(), Some("rule:x"));
        assert_eq!(f.events.len(), 2);
        assert!(matches!(
            &f.events[1],
            AgentEvent::PhaseSwitch { from: Phase::Reset, to: Phase::Forward, .. }
        ));
        let again = o.feedback(Stats::default());
        assert!(!again.phase_ended && again.request_reset.is_none() && again.events.is_empty());
        o.request_reset("rule:y");
        o.cancel_reset();
        assert!(o.feedback(Stats::default()).request_reset.is_none());
    }
}
