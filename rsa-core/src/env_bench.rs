//! `rsa bench env`: env steps per second through [`Env`] with random actions, for any task, beside
//! the engine's own step rate and a peer's figures where the task offers them ([`crate::BareLoop`]).

use std::time::Instant;

use rand::RngExt;
use serde::Serialize;

use crate::{Env, EnvError, EnvFactory, Peer};

/// What to measure.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvBenchOptions {
    /// Env steps per timed run (default: 200_000).
    pub steps: u64,
    /// Timed runs of each loop, env and bare alternating; the report gives the medians (default: 5).
    pub repeats: usize,
    /// Seed of the random actions and resets (default: 0).
    pub seed: u64,
    /// When to reset. `None` (default): on irreversibility (a pit, a dropped cube), as our
    /// supervisor does. `Some(n)`: every `n` env steps whatever the state, as a gymnasium
    /// `TimeLimit` does (the peers' protocol: GR's hand tasks reset every 50 steps and have no
    /// drop detector, so a dropped cube keeps falling until then).
    pub episode: Option<u64>,
}

impl Default for EnvBenchOptions {
    fn default() -> Self {
        Self { steps: 200_000, repeats: 5, seed: 0, episode: None }
    }
}

/// The result of [`bench_env`] (serialised by `rsa bench env --json`). The bare, peer and
/// physics fields are `None` for a task without a [`crate::BareLoop`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvBenchReport {
    /// Task name.
    pub task: String,
    /// Env steps per timed run.
    pub steps: u64,
    /// Physics steps per env step.
    pub frame_skip: Option<u32>,
    /// Physics time step in seconds.
    pub dt: Option<f32>,
    /// The engine stepped by the bare loop (e.g. `Bullet`).
    pub engine: Option<&'static str>,
    /// Scalar type of the engine build (`f32` or `f64`).
    pub precision: Option<&'static str>,
    /// Env steps per second through `dyn Env::step` with uniform random actions (median of the runs),
    /// manual resets (when the agent falls into a pit) included.
    pub env_steps_per_sec: f64,
    /// Microseconds per env step.
    pub env_us_per_step: f64,
    /// The same scene's control steps per second looped inside the engine (its own limit).
    pub bare_steps_per_sec: Option<f64>,
    /// Microseconds per bare control step.
    pub bare_us_per_step: Option<f64>,
    /// Env overhead over bare stepping: `100 * (env_us / bare_us - 1)`.
    pub overhead_pct: Option<f64>,
    /// Manual resets (irreversible states and blow-ups) during the timed env runs (all runs together).
    pub manual_resets: u64,
    /// Microseconds per `manual_reset`, timed over 1000 resets.
    pub reset_us: f64,
    /// The peer figures compared with.
    pub peer: Option<Peer>,
    /// Env steps/s over the peer's env steps/s.
    pub vs_peer_env: Option<f64>,
    /// Env steps/s over the peer engine's bare steps/s.
    pub vs_peer_bare: Option<f64>,
}

/// Measures the task of `factory`: `opts.repeats` timed runs of `opts.steps` random-action env
/// steps through `dyn Env` (a manual reset whenever the agent is irreversible or the physics blew
/// up, as a supervisor would), alternating with as many runs of the task's [`crate::BareLoop`] if it has
/// one; medians. Single-threaded.
pub fn bench_env(factory: &dyn EnvFactory, opts: &EnvBenchOptions) -> Result<EnvBenchReport, EnvError> {
    let bare = factory.bare_loop();
    let bare = bare.as_deref();
    let repeats = opts.repeats.max(1);
    let mut env_secs = Vec::with_capacity(repeats);
    let mut bare_secs = Vec::with_capacity(repeats);
    let mut manual_resets = 0;
    let dim = factory.spec().action_dim;
    for rep in 0..repeats {
        let mut env = factory.make(opts.seed)?;
        let mut rng = crate::stream(opts.seed.wrapping_add(rep as u64), "bench-env");
        let mut action = vec![0.0f32; dim];
        let t0 = Instant::now();
        for i in 1..=opts.steps {
            for a in action.iter_mut() {
                *a = rng.random_range(-1.0..=1.0);
            }
            let stepped = env.step(&action);
            let due = match opts.episode {
                Some(n) => i % n.max(1) == 0,
                None => env.is_irreversible(),
            };
            // A blow-up is recovered as the supervisor does: a counted manual reset.
            if matches!(stepped, Err(EnvError::PhysicsBlowUp { .. })) || due {
                env.manual_reset(&mut rng)?;
                manual_resets += 1;
            } else {
                stepped?;
            }
        }
        env_secs.push(t0.elapsed().as_secs_f64());
        if let Some(b) = bare {
            bare_secs.push(b.bare_seconds(opts.steps, opts.seed.wrapping_add(rep as u64))?);
        }
    }
    let reset_us = time_resets(factory.make(opts.seed)?.as_mut(), opts.seed);
    let env_s = median(&mut env_secs);
    let bare_s = (!bare_secs.is_empty()).then(|| median(&mut bare_secs));
    let n = opts.steps.max(1) as f64;
    let peer = bare.and_then(|b| b.peer());
    Ok(EnvBenchReport {
        task: factory.spec().name.clone(),
        steps: opts.steps,
        frame_skip: bare.map(|b| b.frame_skip()),
        dt: bare.map(|b| b.dt()),
        engine: bare.map(|b| b.engine()),
        precision: bare.map(|b| b.precision()),
        env_steps_per_sec: n / env_s,
        env_us_per_step: 1e6 * env_s / n,
        bare_steps_per_sec: bare_s.map(|b| n / b),
        bare_us_per_step: bare_s.map(|b| 1e6 * b / n),
        overhead_pct: bare_s.map(|b| 100.0 * (env_s / b - 1.0)),
        manual_resets,
        reset_us,
        peer,
        vs_peer_env: peer.map(|p| n / env_s / p.env_steps_per_sec),
        vs_peer_bare: peer.map(|p| n / env_s / p.bare_steps_per_sec),
    })
}

/// Microseconds per successful `manual_reset` over [`RESETS_TIMED`] attempts.
fn time_resets(env: &mut dyn Env, seed: u64) -> f64 {
    let mut rng = crate::stream(seed, "bench-reset");
    let t0 = Instant::now();
    let mut done = 0u32;
    for _ in 0..RESETS_TIMED {
        if env.manual_reset(&mut rng).is_ok() {
            done += 1;
        }
    }
    1e6 * t0.elapsed().as_secs_f64() / f64::from(done.max(1))
}

/// Manual resets timed for [`EnvBenchReport::reset_us`].
const RESETS_TIMED: u32 = 1000;

impl std::fmt::Display for EnvBenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {} steps", self.task, self.steps)?;
        if let (Some(dt), Some(k), Some(e), Some(p)) = (self.dt, self.frame_skip, self.engine, self.precision)
        {
            write!(f, ", dt {dt} x frame_skip {k}, {e} {p}")?;
        }
        writeln!(f, ", {} manual resets ({:.1} us each)", self.manual_resets, self.reset_us)?;
        write!(f, "  env   {:>12.0} steps/s  {:>7.2} us/step", self.env_steps_per_sec, self.env_us_per_step)?;
        if let (Some(p), Some(e), Some(b)) = (self.peer, self.vs_peer_env, self.vs_peer_bare) {
            write!(
                f,
                "  ({e:.2}x {}'s {:.0} steps/s, {b:.2}x its bare MuJoCo {:.0})",
                p.name, p.env_steps_per_sec, p.bare_steps_per_sec
            )?;
        }
        if let (Some(s), Some(us), Some(o)) =
            (self.bare_steps_per_sec, self.bare_us_per_step, self.overhead_pct)
        {
            write!(f, "\n  bare  {s:>12.0} steps/s  {us:>7.2} us/step  (env overhead {o:+.1}%)")?;
        }
        Ok(())
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builtin::{PointRoomConfig, PointRoomFactory};
    use approx::assert_abs_diff_eq;

    #[test]
    fn any_task_is_measured_through_env_and_without_a_bare_loop_reports_none() {
        let f = PointRoomFactory::new(PointRoomConfig::with_corner_trap()).expect("room");
        let opts = EnvBenchOptions { steps: 500, repeats: 1, seed: 2, episode: Some(100) };
        let r = bench_env(&f, &opts).expect("bench");
        assert_eq!((r.steps, r.manual_resets), (500, 5), "a reset every 100 steps");
        assert!(r.env_steps_per_sec > 0.0 && r.reset_us > 0.0);
        assert_abs_diff_eq!(r.env_us_per_step * r.env_steps_per_sec, 1e6, epsilon = 1e-3);
        assert_eq!((r.bare_steps_per_sec, r.peer, r.frame_skip), (None, None, None));
        let text = r.to_string();
        assert!(text.contains("manual resets") && !text.contains("bare"), "{text}");
    }
}
