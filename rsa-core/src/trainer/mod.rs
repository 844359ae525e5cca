//! The reset-free training loop and its parts.
//!
//! Words used throughout rsa:
//! - **env step**: one call of `Env::step` (one control step, `frame_skip` physics steps).
//! - **phase**: a stretch of env steps under one policy (forward, reset, perturb); RSA's reset phase
//!   ends at an informative initial state or `T_reset`, its forward phase at success, `T_forward` or
//!   an abort.
//! - **iteration** `k`: one goal `g_k` and the reset phase + forward phase that pursue it (Alg. 1).
//! - **update step**: one gradient step / refit of a learner, estimator, SF or explorer.
//! - **manual reset**: a human intervention, performed and counted only by the [`Supervisor`].
//! - **evaluation**: the fixed, seeded set of `(initial state, goal)` episodes run greedily by the
//!   [`Evaluator`] on its own env instance every `eval_every` env steps.

mod checkpoint_file;
mod evaluator;
mod progress;
mod run_dir;
mod stat_window;
mod supervisor;
mod training_loop;

pub use checkpoint_file::{WRITE_POINTS, WriteFault};
pub use evaluator::{EpisodeEnd, EvalResult, Evaluator, EvaluatorConfig, greedy_episode};
pub use progress::{Progress, ProgressInfo, Summary};
pub use run_dir::{
    ConfigChange, EventKind, LoopEvent, MetricsRow, RunDir, STATS_HEADER, TrainerEvent, Truncated,
};
pub use stat_window::StatWindow;
pub use supervisor::{Supervisor, SupervisorConfig, cause_key, is_irreversible_cause};
pub use training_loop::{Resumed, Trainer, TrainerConfig};
