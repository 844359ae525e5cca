//! Ground truth for `psi`: state-action rows from the agent's replay buffers and from a grid
//! over the free cells, each labelled trap (with its kind, where the task names one) or reversible
//! by the env, and `psi` scored against the labels (AUC of `-psi`, recall and false-positive rate
//! of `psi <= lambda3`).

use rsa_core::algorithms::rsa::AbortThreshold;
use rsa_core::{AgentProbe, BufferRows, Env, ProbeBuffer, Rng, l2, uniform};
use serde::Serialize;

use super::psi_kind_score::{PsiKindScore, score_kinds};
use super::roc::{RuleRates, roc_auc};
use crate::viz::{Lambda3Source, StateGrid, quantile};

/// Most zero-action control steps a placed state is left to settle before it is judged (one
/// second at 20 Hz: a standing ant over a pit drops below the floor in about 0.4 s); settling
/// stops as soon as the env is irreversible.
pub const SETTLE_STEPS: usize = 20;

/// Where labelled rows come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PsiSource {
    /// The reset policy's buffer `B_r` with its recorded actions (`a ~ pi_r`, Eq. 4).
    ResetBuffer,
    /// The forward policy's buffer with its recorded actions (the pairs Alg. 1 line 18 tests).
    ForwardBuffer,
    /// The free cells of a grid, the agent placed at rest and settled, with action 0 and random
    /// actions.
    Grid,
}

impl PsiSource {
    /// Name in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            PsiSource::ResetBuffer => "reset_buffer",
            PsiSource::ForwardBuffer => "forward_buffer",
            PsiSource::Grid => "grid",
        }
    }
}

/// State-action rows with their ground-truth labels.
///
/// # Shapes
/// `states`: `n x S`; `actions`: `n x A`; `trap`, `kind`: `n`.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelledRows {
    /// Where the rows come from.
    pub source: PsiSource,
    /// States.
    pub states: Vec<f32>,
    /// Actions in policy units.
    pub actions: Vec<f32>,
    /// True for a state inside a trap.
    pub trap: Vec<bool>,
    /// The kind of irreversible state of a trap row (the ant's `"trap"` or `"flip"`); `None` for
    /// reversible rows and where the task names no kind.
    pub kind: Vec<Option<&'static str>>,
    /// Rows left out because the env could not be put into their state.
    pub skipped: usize,
}

impl LabelledRows {
    /// No rows yet.
    fn empty(source: PsiSource) -> Self {
        Self { source, states: vec![], actions: vec![], trap: vec![], kind: vec![], skipped: 0 }
    }
}

/// Puts `env` into `state` and runs zero-action steps until it is irreversible, the physics
/// blows up, or [`SETTLE_STEPS`] have passed; returns the state it ends in, or `None` if
/// `set_state` refuses `state`.
pub fn settle(env: &mut dyn Env, state: &[f32]) -> Option<Vec<f32>> {
    env.set_state(state).ok()?;
    let zero = vec![0.0; env.spec().action_dim];
    let mut action = zero.clone();
    env.spec().map_action(&zero, &mut action);
    for _ in 0..SETTLE_STEPS {
        if env.is_irreversible() || env.step(&action).is_err() {
            break;
        }
    }
    Some(env.observe().state)
}

/// The ground-truth label of one state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrapLabel {
    /// True for a state inside a trap.
    pub trap: bool,
    /// Its kind of irreversible state, where the task names one (`None` for a reversible state).
    pub kind: Option<&'static str>,
}

impl TrapLabel {
    /// The task's own label of `state` ([`Env::is_irreversible_state`], the kind from
    /// [`Env::irreversible_kind_of_state`]), where it has one.
    fn of_state(env: &dyn Env, state: &[f32]) -> Option<Self> {
        env.is_irreversible_state(state)
            .map(|trap| Self { trap, kind: env.irreversible_kind_of_state(state).filter(|_| trap) })
    }

    /// The label of the state `env` is in ([`Env::is_irreversible`], [`Env::irreversible_kind`]).
    fn of_env(env: &dyn Env) -> Self {
        let trap = env.is_irreversible();
        Self { trap, kind: env.irreversible_kind().filter(|_| trap) }
    }
}

/// Is `state` inside a trap, and of which kind? The task's own answer,
/// [`Env::is_irreversible_state`] and [`Env::irreversible_kind_of_state`], where it has one;
/// else the fallback: put the system there, [`settle`] it and ask [`Env::is_irreversible`] and
/// [`Env::irreversible_kind`]. `None` if the env cannot be put into `state`.
pub fn trap_label_and_kind(env: &mut dyn Env, state: &[f32]) -> Option<TrapLabel> {
    if let Some(label) = TrapLabel::of_state(env, state) {
        return Some(label);
    }
    settle(env, state).map(|_| TrapLabel::of_env(env))
}

/// Is `state` inside a trap? [`trap_label_and_kind`] without the kind.
pub fn trap_label(env: &mut dyn Env, state: &[f32]) -> Option<bool> {
    trap_label_and_kind(env, state).map(|l| l.trap)
}

/// Labels recorded rows of one buffer.
pub fn buffer_rows(env: &mut dyn Env, rows: &BufferRows, buffer: ProbeBuffer) -> LabelledRows {
    let spec = env.spec();
    let (sd, ad) = (spec.state_dim, spec.action_dim);
    let source = match buffer {
        ProbeBuffer::Reset => PsiSource::ResetBuffer,
        ProbeBuffer::Forward => PsiSource::ForwardBuffer,
    };
    let mut out = LabelledRows::empty(source);
    for (s, a) in rows.states.chunks_exact(sd).zip(rows.actions.chunks_exact(ad)) {
        match trap_label_and_kind(env, s) {
            Some(label) => {
                out.states.extend_from_slice(s);
                out.actions.extend_from_slice(a);
                out.trap.push(label.trap);
                out.kind.push(label.kind);
            }
            None => out.skipped += 1,
        }
    }
    out
}

/// Rows on the free cells of `grid` (trap cells included): `rest` moved to each centre and
/// [`settle`]d (so a centre over a pit is queried in the pit, as the agent would be), labelled
/// from the settled state, with action 0 and `random_actions` actions drawn uniformly from
/// `[-1, 1]^A` by `rng`. A centre the env refuses, or whose `m(s)` the contact solver moves by
/// more than `max_shift` while it settles (the agent placed overlapping a wall), is skipped.
pub fn grid_rows(
    env: &mut dyn Env,
    grid: &StateGrid,
    rest: &[f32],
    max_shift: f32,
    random_actions: usize,
    rng: &mut Rng,
) -> LabelledRows {
    let (ad, gd) = (env.spec().action_dim, env.spec().goal_dim);
    let (mut placed, mut moved) = (vec![0.0; gd], vec![0.0; gd]);
    let mut out = LabelledRows::empty(PsiSource::Grid);
    for s in grid.states(rest).chunks_exact(rest.len()) {
        let settled = settle(env, s).filter(|settled| {
            env.achieved_goal_of(s, &mut placed);
            env.achieved_goal_of(settled, &mut moved);
            l2(&placed, &moved) <= max_shift
        });
        let Some(settled) = settled else {
            out.skipped += 1 + random_actions;
            continue;
        };
        let label = TrapLabel::of_state(env, &settled).unwrap_or_else(|| TrapLabel::of_env(env));
        for k in 0..=random_actions {
            out.states.extend_from_slice(&settled);
            out.actions.extend((0..ad).map(|_| if k == 0 { 0.0 } else { uniform(rng, -1.0, 1.0) }));
            out.trap.push(label.trap);
            out.kind.push(label.kind);
        }
    }
    out
}

/// The `lambda3` to judge `psi <= lambda3` by: the agent's own where it has one in force;
/// else the config's rule, the relative one applied to `psi` on the reset buffer (what the
/// agent uses) or, without it, on the grid (as `rsa viz` does).
pub fn resolve_lambda3(
    agent: Option<f32>,
    rule: AbortThreshold,
    reset_psi: Option<&[f32]>,
    grid_psi: Option<&[f32]>,
) -> Option<(f32, Lambda3Source)> {
    if let Some(l) = agent {
        return Some((l, Lambda3Source::Agent));
    }
    match rule {
        AbortThreshold::Absolute { value } => Some((value, Lambda3Source::Absolute)),
        AbortThreshold::Relative { fraction, quantile: q } => {
            if let Some(v) = reset_psi.and_then(|p| quantile(p, q)) {
                return Some((fraction * v, Lambda3Source::ResetBufferQuantile));
            }
            grid_psi.and_then(|p| quantile(p, q)).map(|v| (fraction * v, Lambda3Source::GridQuantile))
        }
    }
}

/// `psi(s, a)` of the rows.
pub fn psi_of(probe: &mut dyn AgentProbe, rows: &LabelledRows) -> Vec<f32> {
    let mut out = vec![0.0; rows.trap.len()];
    if !out.is_empty() {
        probe.successor_features(&rows.states, &rows.actions, &mut out);
    }
    out
}

/// How `psi` separates trap from reversible rows of one source.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PsiSourceScore {
    /// `reset_buffer`, `forward_buffer` or `grid`.
    pub source: PsiSource,
    /// Rows inside a trap.
    pub n_trap: usize,
    /// Reversible rows (dead ends, corners and wall contacts included).
    pub n_reversible: usize,
    /// Rows the env could not be put into.
    pub skipped: usize,
    /// ROC AUC of `-psi` with trap rows positive (`None` without both classes).
    pub auc: Option<f64>,
    /// Recall and false-positive rate of `psi <= lambda3`.
    pub rule: Option<RuleRates>,
    /// The operating point the issue asks of the rule: the smallest threshold that flags 90 % of
    /// the trap rows (`None` without trap rows)...
    pub lambda3_for_recall_90: Option<f32>,
    /// ...and the share of reversible rows it flags too.
    pub fpr_at_recall_90: Option<f64>,
    /// Mean `psi` of the trap rows.
    pub psi_mean_trap: Option<f64>,
    /// Mean `psi` of the reversible rows.
    pub psi_mean_reversible: Option<f64>,
    /// Per kind of irreversible state the trap rows name (the ant's `"flip"` and `"trap"`, in
    /// name order): that kind's rows against all reversible rows. Empty (and left out of the
    /// JSON) when no trap row names a kind.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub by_kind: Vec<PsiKindScore>,
}

/// Scores `psi` (one value per row) against the labels; the rule only with a `lambda3`.
#[track_caller]
pub fn score_psi(rows: &LabelledRows, psi: &[f32], lambda3: Option<f32>) -> PsiSourceScore {
    assert_eq!(psi.len(), rows.trap.len(), "score_psi: one psi per row");
    let neg: Vec<f64> = psi.iter().map(|v| -f64::from(*v)).collect();
    let mean_of = |class: bool| {
        let v: Vec<f64> =
            psi.iter().zip(&rows.trap).filter(|(_, t)| **t == class).map(|(p, _)| f64::from(*p)).collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let n_trap = rows.trap.iter().filter(|t| **t).count();
    let mut trap_psi: Vec<f32> = psi.iter().zip(&rows.trap).filter(|(_, t)| **t).map(|(p, _)| *p).collect();
    trap_psi.sort_by(f32::total_cmp);
    let lambda3_for_recall_90 =
        (!trap_psi.is_empty()).then(|| trap_psi[(9 * trap_psi.len()).div_ceil(10) - 1]);
    let rates_at = |l: f32| {
        let flagged: Vec<bool> = psi.iter().map(|p| *p <= l).collect();
        RuleRates::of(&flagged, &rows.trap)
    };
    PsiSourceScore {
        source: rows.source,
        n_trap,
        n_reversible: rows.trap.len() - n_trap,
        skipped: rows.skipped,
        auc: roc_auc(&neg, &rows.trap),
        rule: lambda3.map(rates_at),
        lambda3_for_recall_90,
        fpr_at_recall_90: lambda3_for_recall_90.and_then(|l| rates_at(l).false_positive_rate),
        psi_mean_trap: mean_of(true),
        psi_mean_reversible: mean_of(false),
        by_kind: score_kinds(rows, psi, lambda3),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use rsa_core::builtin::{PointRoom, PointRoomConfig};
    use rsa_core::{EnvError, EnvSpec};

    fn rows(trap: Vec<bool>) -> LabelledRows {
        let n = trap.len();
        LabelledRows {
            source: PsiSource::Grid,
            states: vec![0.0; n],
            actions: vec![0.0; n],
            trap,
            kind: vec![None; n],
            skipped: 0,
        }
    }

    #[test]
    fn psi_scores_rank_low_psi_as_traps_and_find_the_90_percent_operating_point() {
        // Ten trap rows with psi 0.1..1.0, ten reversible rows with psi 0.55..1.45.
        let mut psi: Vec<f32> = (1..=10).map(|i| i as f32 / 10.0).collect();
        psi.extend((1..=10).map(|i| 0.45 + i as f32 / 10.0));
        let r = rows((0..20).map(|i| i < 10).collect());
        let s = score_psi(&r, &psi, Some(0.5));
        assert_eq!((s.n_trap, s.n_reversible), (10, 10));
        let rule = s.rule.expect("rule");
        assert_eq!((rule.recall, rule.false_positive_rate), (Some(0.5), Some(0.0)));
        assert_eq!(s.lambda3_for_recall_90, Some(0.9), "9 of 10 trap rows have psi <= 0.9");
        assert_eq!(s.fpr_at_recall_90, Some(0.4), "0.55, 0.65, 0.75, 0.85 of the reversible rows");
        // AUC of -psi against a brute-force count of the (trap, reversible) pairs in the right order.
        let auc = s.auc.expect("auc");
        let mut wins = 0.0;
        for t in &psi[..10] {
            for v in &psi[10..] {
                wins += if t < v {
                    1.0
                } else if t == v {
                    0.5
                } else {
                    0.0
                };
            }
        }
        assert_abs_diff_eq!(auc, wins / 100.0, epsilon = 1e-12);
        assert_abs_diff_eq!(s.psi_mean_trap.expect("mean"), 0.55, epsilon = 1e-6);
        assert_eq!(score_psi(&r, &psi, None).rule, None, "no rule without lambda3");
        assert!(s.by_kind.is_empty(), "no kind named, no per-kind scores");
        let json = serde_json::to_value(&s).expect("json");
        assert!(json.get("by_kind").is_none(), "and none in the JSON: {json}");
    }

    #[test]
    fn named_kinds_are_scored_per_kind_and_serialised() {
        let mut r = rows(vec![true, true, false, false]);
        r.kind = vec![Some("trap"), Some("flip"), None, None];
        let s = score_psi(&r, &[0.1, 3.0, 1.0, 2.0], Some(0.5));
        let kinds: Vec<(&str, Option<f64>)> = s.by_kind.iter().map(|k| (k.kind, k.auc)).collect();
        assert_eq!(kinds, [("flip", Some(0.0)), ("trap", Some(1.0))]);
        let json = serde_json::to_value(&s).expect("json");
        assert_eq!(json["by_kind"][1]["kind"], "trap");
        assert_eq!(json["by_kind"][1]["rule"]["recall"], 1.0);
        assert_eq!(json["by_kind"][0]["n"], 1);
    }

    /// The corner-trap room naming two kinds of trap state, `"low"` (y < 0.1) and `"high"`; with
    /// `own_labels` it labels arbitrary states, else only the state it is in.
    struct TwoKinds {
        room: PointRoom,
        own_labels: bool,
    }

    impl TwoKinds {
        fn kind_at(&self, s: &[f32]) -> Option<&'static str> {
            self.room.in_trap(s[0], s[1]).then_some(if s[1] < 0.1 { "low" } else { "high" })
        }
    }

    impl Env for TwoKinds {
        fn spec(&self) -> &EnvSpec {
            self.room.spec()
        }
        fn observe_into(&self, state: &mut [f32], achieved_goal: &mut [f32]) {
            self.room.observe_into(state, achieved_goal)
        }
        fn step(&mut self, action: &[f32]) -> Result<(), EnvError> {
            self.room.step(action)
        }
        fn manual_reset(&mut self, rng: &mut Rng) -> Result<(), EnvError> {
            self.room.manual_reset(rng)
        }
        fn is_irreversible(&self) -> bool {
            self.room.is_irreversible()
        }
        fn irreversible_kind(&self) -> Option<&'static str> {
            self.kind_at(&self.room.observe().state)
        }
        fn is_irreversible_state(&self, state: &[f32]) -> Option<bool> {
            self.own_labels.then(|| self.room.in_trap(state[0], state[1]))
        }
        fn irreversible_kind_of_state(&self, state: &[f32]) -> Option<&'static str> {
            self.kind_at(state).filter(|_| self.own_labels)
        }
        fn set_state(&mut self, state: &[f32]) -> Result<(), EnvError> {
            self.room.set_state(state)
        }
        fn sample_initial_state(&self, rng: &mut Rng) -> Vec<f32> {
            self.room.sample_initial_state(rng)
        }
        fn sample_goal(&self, rng: &mut Rng) -> Vec<f32> {
            self.room.sample_goal(rng)
        }
        fn nominal_start(&self) -> Vec<f32> {
            self.room.nominal_start()
        }
        fn achieved_goal_of(&self, state: &[f32], out: &mut [f32]) {
            self.room.achieved_goal_of(state, out)
        }
    }

    #[test]
    fn buffer_rows_carry_the_kind_from_the_state_or_from_the_settled_env() {
        let states = vec![0.9, 0.05, 0.9, 0.2, 0.2, 0.8];
        let buffer = BufferRows { n: 3, actions: vec![0.0; 6], next_states: states.clone(), states };
        for own_labels in [true, false] {
            let room = PointRoom::new(PointRoomConfig::with_corner_trap()).expect("room");
            let mut env = TwoKinds { room, own_labels };
            let r = buffer_rows(&mut env, &buffer, ProbeBuffer::Reset);
            assert_eq!(r.trap, [true, true, false], "own labels {own_labels}");
            assert_eq!(r.kind, [Some("low"), Some("high"), None], "own labels {own_labels}");
            let label = trap_label_and_kind(&mut env, &[0.2, 0.05]);
            assert_eq!(label, Some(TrapLabel { trap: false, kind: None }), "own labels {own_labels}");
        }
    }

    #[test]
    fn lambda3_comes_from_the_agent_then_the_config_rule() {
        let rel = AbortThreshold::Relative { fraction: 0.5, quantile: 0.5 };
        let (buf, grid) = ([1.0, 2.0, 3.0], [10.0, 20.0, 30.0]);
        assert_eq!(resolve_lambda3(Some(0.7), rel, Some(&buf), None), Some((0.7, Lambda3Source::Agent)));
        let abs = AbortThreshold::Absolute { value: 0.3 };
        assert_eq!(resolve_lambda3(None, abs, None, None), Some((0.3, Lambda3Source::Absolute)));
        assert_eq!(
            resolve_lambda3(None, rel, Some(&buf), Some(&grid)),
            Some((1.0, Lambda3Source::ResetBufferQuantile))
        );
        assert_eq!(resolve_lambda3(None, rel, None, Some(&grid)), Some((10.0, Lambda3Source::GridQuantile)));
        assert_eq!(resolve_lambda3(None, rel, None, None), None);
    }
}
