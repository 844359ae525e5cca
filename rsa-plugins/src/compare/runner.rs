//! Runs a [`ComparePlan`]: a fixed pool of worker threads takes runs from a shared queue; each run
//! executes inside its own rayon pool of `threads` threads ([`crate::in_run_threads`]), one by
//! default, so numeric libraries use one core per run.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use rsa_core::trainer::Summary;

use super::{ComparePlan, PlannedRun};
use crate::{Experiment, PluginError, Registry};

/// How one run ended.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// Algorithm name.
    pub algorithm: String,
    /// Run seed.
    pub seed: u64,
    /// Run directory.
    pub dir: std::path::PathBuf,
    /// The trainer's summary, or the error message.
    pub result: Result<Summary, String>,
}

fn run_one(
    run: &PlannedRun,
    registry: &Registry,
    stop: Option<&Arc<AtomicBool>>,
) -> Result<Summary, PluginError> {
    crate::in_run_threads(run.config.threads, || {
        let mut exp = if run.resume {
            Experiment::resume(&run.config, registry, &run.dir)?.0
        } else {
            Experiment::build(&run.config, registry, Some(&run.dir), false)?
        };
        if let Some(flag) = stop {
            exp.trainer.set_stop_flag(Arc::clone(flag));
        }
        exp.trainer.run(&mut ()).map_err(|e| PluginError::build(format!("run {}", run.dir.display()), e))
    })?
}

/// Runs every planned run with `plan.jobs` in parallel; `on_done` is called as each finishes.
/// A failed run does not stop the others; its error is in its [`RunOutcome`].
pub fn run_plan(
    plan: &ComparePlan,
    registry: &Registry,
    on_done: &(dyn Fn(&RunOutcome, usize, usize) + Sync),
) -> Vec<RunOutcome> {
    run_plan_until(plan, registry, None, on_done)
}

/// [`run_plan`], stoppable: once `stop` is set, every running cell ends after its current env
/// step with a checkpoint (its summary says `interrupted`) and no further cell starts; `rsa
/// compare --resume` goes on from there ([`super::resume_plan`]).
pub fn run_plan_until(
    plan: &ComparePlan,
    registry: &Registry,
    stop: Option<Arc<AtomicBool>>,
    on_done: &(dyn Fn(&RunOutcome, usize, usize) + Sync),
) -> Vec<RunOutcome> {
    let stopped = || stop.as_ref().is_some_and(|s| s.load(Ordering::SeqCst));
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let outcomes: Mutex<Vec<(usize, RunOutcome)>> = Mutex::new(Vec::with_capacity(plan.runs.len()));
    std::thread::scope(|scope| {
        for _ in 0..plan.jobs {
            scope.spawn(|| {
                loop {
                    if stopped() {
                        break;
                    }
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(run) = plan.runs.get(i) else { break };
                    let result = run_one(run, registry, stop.as_ref()).map_err(|e| e.to_string());
                    let outcome = RunOutcome {
                        algorithm: run.algorithm.clone(),
                        seed: run.seed,
                        dir: run.dir.clone(),
                        result,
                    };
                    let n = done.fetch_add(1, Ordering::SeqCst) + 1;
                    on_done(&outcome, n, plan.runs.len());
                    if let Ok(mut v) = outcomes.lock() {
                        v.push((i, outcome));
                    }
                }
            });
        }
    });
    let mut v = outcomes.into_inner().unwrap_or_else(|p| p.into_inner());
    v.sort_by_key(|(i, _)| *i);
    v.into_iter().map(|(_, o)| o).collect()
}
