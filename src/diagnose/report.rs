//! What `rsa diagnose` reports: one [`CheckpointDiagnosis`] per checkpoint inside a
//! [`DiagnoseReport`] (serialised as `diagnose.json`), and its table for the terminal.

use std::fmt::Write as _;

use serde::Serialize;

use super::{AbortReport, InformativeSet, PsiSource, PsiSourceScore, ReachabilityReport};
use crate::viz::Lambda3Source;

/// The whole diagnosis of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiagnoseReport {
    /// The run directory.
    pub run_dir: String,
    /// Task name.
    pub task: String,
    /// Algorithm name.
    pub algorithm: String,
    /// How the truth was computed.
    pub settings: DiagnoseSettings,
    /// What could not be measured on this run, and why.
    pub notes: Vec<String>,
    /// One entry per checkpoint diagnosed, oldest first.
    pub checkpoints: Vec<CheckpointDiagnosis>,
    /// Files written.
    pub files: Vec<String>,
}

/// The settings of a diagnosis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiagnoseSettings {
    /// Pairs from the task's start and goal distributions.
    pub task_pairs: usize,
    /// Pairs of the Fig. 5/6 panels (0 for tasks that are not 2-D mazes).
    pub panel_pairs: usize,
    /// Pairs dropped because the env refused their start state.
    pub dropped_pairs: usize,
    /// Greedy rollout horizon (the run's `t_forward`).
    pub horizon: usize,
    /// Side of the coarse grid of the Fig. 5/6 truth pairs, in metres.
    pub truth_grid_resolution: Option<f32>,
    /// Side of the grid of the psi rows and the informative sets, in metres.
    pub grid_resolution: Option<f32>,
    /// Most rows read from each replay buffer.
    pub buffer_rows: usize,
    /// Random actions per grid state besides action 0.
    pub random_actions: usize,
    /// Most zero-action steps a placed state is settled for.
    pub settle_steps: usize,
    /// Seed of the pairs and random actions.
    pub seed: u64,
}

/// `psi` against the trap labels at one checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PsiReport {
    /// The threshold of the rule `psi <= lambda3` (`None`: the agent has none and the config
    /// rule could not be applied).
    pub lambda3: Option<f32>,
    /// Where it came from.
    pub lambda3_source: Option<Lambda3Source>,
    /// One score per source of rows.
    pub sources: Vec<PsiSourceScore>,
}

/// The diagnosis of one checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckpointDiagnosis {
    /// Env step of the checkpoint.
    pub env_step: u64,
    /// `I` against Monte-Carlo truth.
    pub reachability: ReachabilityReport,
    /// `psi` against the env's irreversibility.
    pub psi: PsiReport,
    /// The aborts since the previous checkpoint diagnosed.
    pub aborts: AbortReport,
    /// The Fig. 5/6 informative sets (`None` for tasks that are not 2-D mazes).
    pub informative: Option<Vec<InformativeSet>>,
    /// Wall time of this checkpoint's diagnosis in seconds.
    pub seconds: f64,
}

fn num(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{v:.2}"))
}

impl CheckpointDiagnosis {
    fn psi_column(&self, f: impl Fn(&PsiSourceScore) -> Option<f64>) -> String {
        [PsiSource::Grid, PsiSource::ResetBuffer, PsiSource::ForwardBuffer]
            .iter()
            .map(|s| num(self.psi.sources.iter().find(|p| p.source == *s).and_then(&f)))
            .collect::<Vec<_>>()
            .join("/")
    }

    /// Mean distances of the informative sets from their anchors, `g1/g2/s0`, over the grid
    /// (`chosen = false`) or over what the agent chooses from (`B_r` for g1/g2, `G` for s0).
    fn distances(&self, chosen: bool) -> String {
        let Some(sets) = &self.informative else { return "-".into() };
        let d = |name: &str| {
            sets.iter()
                .find(|s| s.map == name && (s.pool == "grid") != chosen)
                .and_then(|s| s.mean_distance)
                .map_or_else(|| "-".into(), |d| format!("{d:.2}"))
        };
        ["fig5_goal1", "fig5_goal2", "fig6_start"].map(d).join("/")
    }
}

impl DiagnoseReport {
    /// The human-readable table: one row per checkpoint, then the notes.
    pub fn table(&self) -> String {
        let mut t = String::new();
        let _ =
            writeln!(t, "rsa diagnose {}  (task {}, algorithm {})", self.run_dir, self.task, self.algorithm);
        let s = &self.settings;
        let _ = writeln!(
            t,
            "I: {} task + {} panel pairs, greedy rollouts of {} steps.  psi: grid/reset buffer/forward buffer.",
            s.task_pairs, s.panel_pairs, s.horizon
        );
        let row = |t: &mut String, c: [&str; 11]| {
            let _ = writeln!(
                t,
                "{:>8} {:>5} {:>5} {:>5} | {:>15} {:>14} {:>14} {:>8} | {:>12} | {:>17} {:>17}",
                c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10]
            );
        };
        row(
            &mut t,
            [
                "step",
                "I AUC",
                "Brier",
                "truth",
                "AUC(-psi) g/r/f",
                "recall g/r/f",
                "FPR g/r/f",
                "lambda3",
                "aborts near/n",
                "inf.dist g1/g2/s0",
                "B_r g1/g2, G s0",
            ],
        );
        for c in &self.checkpoints {
            let r = &c.reachability.all;
            let a = &c.aborts;
            // A task without a pit layout (the hand) has no `near`; its aborts show the ones whose
            // state settles into a trap instead, marked `t`.
            let near = match (a.within_reach, a.in_trap) {
                (Some(k), _) => k.to_string(),
                (None, Some(k)) => format!("t{k}"),
                (None, None) => "-".into(),
            };
            row(
                &mut t,
                [
                    &c.env_step.to_string(),
                    &num(r.auc),
                    &num(r.brier),
                    &num(r.truth_success_rate),
                    &c.psi_column(|p| p.auc),
                    &c.psi_column(|p| p.rule.and_then(|r| r.recall)),
                    &c.psi_column(|p| p.rule.and_then(|r| r.false_positive_rate)),
                    &c.psi.lambda3.map_or_else(|| "-".into(), |l| format!("{l:.4}")),
                    &format!("{near}/{}", a.aborts),
                    &c.distances(false),
                    &c.distances(true),
                ],
            );
        }
        if let Some(c) = self.checkpoints.last() {
            let _ = writeln!(t, "per pair set at step {}:", c.env_step);
            for p in &c.reachability.sets {
                let _ = writeln!(
                    t,
                    "  {:<11} n {:>4}  truth {:>5}  mean I {:>5}  AUC {:>5}  Brier {:>5}",
                    p.set,
                    p.n,
                    num(p.truth_success_rate),
                    num(p.mean_predicted),
                    num(p.auc),
                    num(p.brier)
                );
            }
            for p in &c.psi.sources {
                let _ = writeln!(
                    t,
                    "  psi {:<15} trap {:>5}  reversible {:>6}  mean psi trap {:>5} / reversible {:>5}  \
                     90 % recall at psi <= {:>5} (FPR {})",
                    p.source.name(),
                    p.n_trap,
                    p.n_reversible,
                    num(p.psi_mean_trap),
                    num(p.psi_mean_reversible),
                    p.lambda3_for_recall_90.map_or_else(|| "-".into(), |l| format!("{l:.2}")),
                    num(p.fpr_at_recall_90)
                );
                for k in &p.by_kind {
                    let _ = writeln!(
                        t,
                        "      kind {:<10} n {:>5}  mean psi {:>5}  AUC(-psi) vs reversible {:>5}  recall at lambda3 {:>5}",
                        k.kind,
                        k.n,
                        num(Some(k.psi_mean)),
                        num(k.auc),
                        num(k.rule.and_then(|r| r.recall))
                    );
                }
            }
            if let Some(src) = c.psi.lambda3_source {
                let _ = writeln!(t, "  lambda3 from {}", serde_json::to_string(&src).unwrap_or_default());
            }
            if let (Some(r), Some(src), Some(_)) =
                (c.aborts.reach, c.aborts.reach_source, c.aborts.within_reach)
            {
                let _ = writeln!(
                    t,
                    "  aborts near/n: since the previous row, m(s) within {r:.3} ({src}) of a pit opening / all"
                );
            } else if c.aborts.in_trap.is_some() {
                let _ = writeln!(
                    t,
                    "  aborts tK/n: since the previous row, K whose state is a trap state (set, settled under the zero \
                     action, judged) / all"
                );
            }
            if c.informative.is_some() {
                let _ = writeln!(
                    t,
                    "  inf.dist: mean distance (m) of the informative set from its goal (g1, g2; Fig. 5) or from s0 \
                     (Fig. 6), over the grid's free cells, then over the reset buffer's states (g1, g2) and the \
                     curriculum's candidate goals G (s0), the pools the agent chooses from"
                );
            }
        }
        for n in &self.notes {
            let _ = writeln!(t, "note: {n}");
        }
        for f in &self.files {
            let _ = writeln!(t, "wrote {f}");
        }
        t
    }
}
