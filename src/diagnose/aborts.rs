//! The run's aborts (`events.jsonl` lines `{"event": "abort", ...}`) and how many happened
//! within one control step's reach of a trap.

use std::path::Path;

use rsa_core::scene::TopDownLayout;
use rsa_core::{AgentEvent, BufferRows, Env};
use serde::Serialize;

use super::trap_label;
use crate::viz::VizError;

/// One abort of the forward phase, as logged.
#[derive(Debug, Clone, PartialEq)]
pub struct AbortRecord {
    /// Env step of the abort.
    pub step: u64,
    /// `psi(s_t, a_t)` (LNT: its `Q_reset`).
    pub psi: f32,
    /// The threshold in force.
    pub lambda3: f32,
    /// The state `s_t` (empty in runs logged before the state was recorded).
    pub state: Vec<f32>,
}

/// The aborts logged in `run_dir/events.jsonl`, oldest first (none if the file is missing).
pub fn read_aborts(run_dir: &Path) -> Result<Vec<AbortRecord>, VizError> {
    let p = run_dir.join("events.jsonl");
    let text = match std::fs::read_to_string(&p) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(vec![]),
        Err(e) => return Err(VizError::io(&p, e)),
    };
    let mut out = vec![];
    for (i, line) in text.lines().enumerate() {
        if !line.contains("\"abort\"") {
            continue;
        }
        let bad = |why: String| VizError::Unsupported(format!("{}: line {}: {why}", p.display(), i + 1));
        let v: serde_json::Value = serde_json::from_str(line).map_err(|e| bad(e.to_string()))?;
        if v.get("event").and_then(|e| e.as_str()) != Some("abort") {
            continue;
        }
        let step =
            v.get("step").and_then(serde_json::Value::as_u64).ok_or_else(|| bad("no \"step\"".into()))?;
        match serde_json::from_value::<AgentEvent>(v).map_err(|e| bad(e.to_string()))? {
            AgentEvent::Abort { psi, lambda3, state } => out.push(AbortRecord { step, psi, lambda3, state }),
            _ => continue,
        }
    }
    Ok(out)
}

/// How far `m(s)` moves in one control step: the task's speed bound where it has one, else the
/// 99th percentile of `||m(s') - m(s)||` over recorded transitions (`None` without any).
pub fn step_reach(
    geometry: &TopDownLayout,
    env: &dyn Env,
    rows: &[&BufferRows],
) -> Option<(f32, &'static str)> {
    if let Some(r) = geometry.step_reach {
        return Some((r, "speed_bound"));
    }
    let spec = env.spec();
    let (sd, gd) = (spec.state_dim, spec.goal_dim);
    let (mut a, mut b) = (vec![0.0; gd], vec![0.0; gd]);
    let mut d: Vec<f32> = vec![];
    for r in rows {
        for (s, s2) in r.states.chunks_exact(sd).zip(r.next_states.chunks_exact(sd)) {
            env.achieved_goal_of(s, &mut a);
            env.achieved_goal_of(s2, &mut b);
            d.push(rsa_core::l2(&a, &b));
        }
    }
    crate::viz::quantile(&d, 0.99).map(|q| (q, "buffer_p99"))
}

/// The aborts of one stretch of the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AbortReport {
    /// First env step of the stretch (exclusive).
    pub after_step: u64,
    /// Last env step of the stretch (inclusive): the checkpoint's.
    pub to_step: u64,
    /// Aborts in the stretch.
    pub aborts: usize,
    /// Of those, with a logged state.
    pub with_state: usize,
    /// Of those, whose state is itself inside a trap (too late to avoid it): the task's own label
    /// where it has one, else the state set and settled ([`trap_label`]); on the hand "the cube
    /// falls when the hand lets go", i.e. how many aborts stopped a rollout about to drop it.
    pub in_trap: Option<usize>,
    /// Of those, whose `m(s)` lies within `reach` of a pit opening (`in_trap` included).
    pub within_reach: Option<usize>,
    /// `within_reach / with_state`.
    pub share_within_reach: Option<f64>,
    /// One control step's reach in goal units.
    pub reach: Option<f32>,
    /// `speed_bound` or `buffer_p99` (see [`step_reach`]).
    pub reach_source: Option<&'static str>,
}

/// Counts the aborts in `(after_step, to_step]`; `in_trap` labels each located abort with
/// [`trap_label`] (`None` if the env refuses one of the states), `within_reach` needs a layout with
/// pits and a reach.
pub fn score_aborts(
    aborts: &[AbortRecord],
    after_step: u64,
    to_step: u64,
    env: &mut dyn Env,
    geometry: Option<&TopDownLayout>,
    reach: Option<(f32, &'static str)>,
) -> AbortReport {
    let (state_dim, goal_dim) = (env.spec().state_dim, env.spec().goal_dim);
    let window: Vec<&AbortRecord> =
        aborts.iter().filter(|a| a.step > after_step && a.step <= to_step).collect();
    let located: Vec<&AbortRecord> = window.iter().copied().filter(|a| a.state.len() == state_dim).collect();
    let in_trap = located.iter().map(|a| trap_label(env, &a.state)).collect::<Option<Vec<bool>>>();
    let mut m = vec![0.0; goal_dim];
    let within = match (geometry, reach) {
        (Some(g), Some((r, _))) if !g.pits.is_empty() && goal_dim == 2 => located
            .iter()
            .map(|a| {
                env.achieved_goal_of(&a.state, &mut m);
                g.distance_to_pit(m[0], m[1]).map(|d| d <= r)
            })
            .collect::<Option<Vec<bool>>>(),
        _ => None,
    };
    let count = |v: &Vec<bool>| v.iter().filter(|b| **b).count();
    let within_reach = within.as_ref().map(count);
    AbortReport {
        after_step,
        to_step,
        aborts: window.len(),
        with_state: located.len(),
        in_trap: in_trap.as_ref().map(count),
        within_reach,
        share_within_reach: within_reach
            .filter(|_| !located.is_empty())
            .map(|k| k as f64 / located.len() as f64),
        reach: reach.map(|r| r.0),
        reach_source: reach.map(|r| r.1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rsa_core::builtin::{PointRoom, PointRoomConfig};

    fn abort_at(step: u64, state: Vec<f32>) -> AbortRecord {
        AbortRecord { step, psi: 0.0, lambda3: 1.0, state }
    }

    #[test]
    fn a_task_that_cannot_label_a_state_gets_its_aborts_labelled_by_settling_them() {
        // The room's trap is the bottom-right corner; the room has no is_irreversible_state, so
        // each abort state is set, settled and judged by is_irreversible.
        let mut env = PointRoom::new(PointRoomConfig::with_corner_trap()).expect("room");
        assert_eq!(env.is_irreversible_state(&[0.9, 0.1]), None, "the fallback is what is tested");
        let aborts = [
            abort_at(5, vec![0.9, 0.1]),  // in the trap
            abort_at(6, vec![0.2, 0.8]),  // free
            abort_at(7, vec![0.8, 0.05]), // in the trap
            abort_at(8, vec![]),          // logged without a state
            abort_at(20, vec![0.9, 0.1]), // after the checkpoint
        ];
        let r = score_aborts(&aborts, 0, 10, &mut env, None, None);
        assert_eq!((r.aborts, r.with_state, r.in_trap), (4, 3, Some(2)));
        assert_eq!((r.within_reach, r.share_within_reach), (None, None), "no pit layout, no reach");
        let later = score_aborts(&aborts, 10, 30, &mut env, None, None);
        assert_eq!((later.aborts, later.in_trap), (1, Some(1)));
    }
}
