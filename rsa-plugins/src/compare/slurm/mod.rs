//! The Slurm backend of `rsa compare`: one job array per sweep (one task per cell), an
//! aggregation job after it, `sweep.json` for `--status` and `--resubmit`.

mod batch_script;
mod cell_status;
mod scheduler;
mod slurm_config;
mod submit;
mod sweep_manifest;

pub use batch_script::{
    SLURM_DIR, ScriptContext, aggregate_script, cell_log, cells_script, check_sbatch_path, sh_quote,
};
pub use cell_status::{
    AggregationStatus, CellState, CellStatus, RunProgress, SchedulerView, SweepStatus, classify, sweep_status,
};
pub use scheduler::{
    JobPhase, Scheduler, Slurm, TaskRecord, compress_tasks, expand_tasks, parse_job_id, parse_scontrol,
};
pub use slurm_config::SlurmConfig;
pub use submit::{ARRAY_JOB_PLACEHOLDER, BatchScript, SubmitReport, SweepRequest, resolve_cpus, resubmit};
pub use sweep_manifest::{MANIFEST_FILE, MANIFEST_FORMAT, Submission, SweepCell, SweepManifest};
