//! `rsa compare`: algorithms x seeds from one config, run in parallel across the cores (one
//! numeric thread per run) or as a Slurm job array ([`slurm`]), aggregated into `summary.csv`
//! and a Markdown table.

mod aggregate;
mod compare_config;
mod local_status;
mod reset_causes;
mod resume_plan;
mod runner;
pub mod slurm;

pub use aggregate::{AlgorithmSummary, CompareSummary, SUMMARY_HEADER, SummaryRow, aggregate_dir};
pub use compare_config::{CompareConfig, ComparePlan, CompareSection, PlannedRun, RunOrder};
pub use local_status::{LocalCell, LocalCellState, local_status};
pub use reset_causes::{ResetCauses, causes_until, manual_resets};
pub use resume_plan::{ResumeReport, resume_plan};
pub use runner::{RunOutcome, run_plan, run_plan_until};
