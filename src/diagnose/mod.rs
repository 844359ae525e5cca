//! `rsa diagnose`: RSA's estimators measured against the task's ground truth per checkpoint
//! (`I` against greedy rollouts, `psi` against trap labels, overall and per kind of irreversible
//! state, aborts near traps, Fig. 5/6 movement).

mod aborts;
mod calibration;
mod csv_text;
mod diagnose_run;
mod estimator_pairs;
mod informative_sets;
mod pair_outcomes;
mod psi_kind_score;
mod psi_rows;
mod psi_truth;
mod reachability_truth;
mod reliability_figure;
mod report;
mod roc;

pub use aborts::{AbortRecord, AbortReport, read_aborts, score_aborts, step_reach};
pub use calibration::{RELIABILITY_BINS, ReliabilityBin, brier_score, reliability};
pub use diagnose_run::{DiagnoseOptions, DiagnoseOutput, diagnose_run};
pub use estimator_pairs::estimator_pairs_csv;
pub use informative_sets::{InformativeSet, chosen_informative_sets, informative_sets};
pub use pair_outcomes::{CheckpointPairs, pair_outcomes_csv};
pub use psi_kind_score::{PsiKindScore, score_kinds};
pub use psi_rows::psi_rows_csv;
pub use psi_truth::{
    LabelledRows, PsiSource, PsiSourceScore, SETTLE_STEPS, TrapLabel, buffer_rows, grid_rows, psi_of,
    resolve_lambda3, score_psi, settle, trap_label, trap_label_and_kind,
};
pub use reachability_truth::{
    PairSet, PairSetScore, ReachabilityReport, TruthPairs, rollout_outcomes, score_reachability,
};
pub use reliability_figure::{RELIABILITY_FIGURE_SIZE, draw_reliability};
pub use report::{CheckpointDiagnosis, DiagnoseReport, DiagnoseSettings, PsiReport};
pub use roc::{RuleRates, roc_auc};
