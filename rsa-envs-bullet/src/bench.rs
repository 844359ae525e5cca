//! `rsa bench env`: env steps per second with random actions beside the bare Bullet step rate and
//! the Python/MuJoCo peer's figures.

use crate::{
    AntConfig, AntFactory, HandManipulateConfig, HandManipulateFactory, HandReachConfig, HandReachFactory,
    PointMazeConfig, PointMazeFactory, Real,
};
use rand::RngExt;
use rsa_core::{Env, EnvError, EnvFactory};
use serde::Serialize;
use std::time::Instant;

/// What to measure.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchOptions {
    /// Env steps per timed run (default: 200_000).
    pub steps: u64,
    /// Overrides the task's frame skip (physics steps per env step) when set.
    pub frame_skip: Option<u32>,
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

impl Default for BenchOptions {
    fn default() -> Self {
        Self { steps: 200_000, frame_skip: None, repeats: 5, seed: 0, episode: None }
    }
}

/// The result of [`bench_env`] (serialised by `rsa bench env --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvBenchReport {
    /// Task name.
    pub task: String,
    /// Env steps per timed run.
    pub steps: u64,
    /// Physics steps per env step.
    pub frame_skip: u32,
    /// Physics time step in seconds.
    pub dt: f32,
    /// Scalar type of the linked Bullet build (`f32` or `f64`).
    pub precision: &'static str,
    /// Env steps per second through `dyn Env::step` with uniform random actions (median of the runs),
    /// manual resets (when the agent falls into a pit) included.
    pub env_steps_per_sec: f64,
    /// Microseconds per env step.
    pub env_us_per_step: f64,
    /// The same scene's control steps per second looped inside C++ (the engine's own limit).
    pub bare_steps_per_sec: f64,
    /// Microseconds per bare control step.
    pub bare_us_per_step: f64,
    /// Env overhead over bare stepping: `100 * (env_us / bare_us - 1)`.
    pub overhead_pct: f64,
    /// Manual resets (irreversible states and blow-ups) during the timed env runs (all runs together).
    pub manual_resets: u64,
    /// Microseconds per `manual_reset` (a world rebuild), timed over 1000 resets.
    pub reset_us: f64,
    /// The peer figures compared with (../shared/PEERS.md).
    pub peer: Peer,
    /// Env steps/s over the peer's env steps/s.
    pub vs_peer_env: f64,
    /// Env steps/s over bare MuJoCo's steps/s on the peer's model.
    pub vs_peer_bare: f64,
}

/// A Python/MuJoCo figure of ../shared/PEERS.md to compare with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peer {
    /// The peer task.
    pub name: &'static str,
    /// Its env steps per second (Gymnasium-Robotics on MuJoCo, random actions).
    pub env_steps_per_sec: f64,
    /// Bare MuJoCo stepping of the same model (the best peer engine's ceiling), steps per second.
    pub bare_steps_per_sec: f64,
}

/// GR PointMaze_UMaze-v3: 40,698 env steps/s, bare MuJoCo 2.5 us per step.
pub const GR_POINT_MAZE: Peer =
    Peer { name: "GR PointMaze_UMaze-v3", env_steps_per_sec: 40_698.0, bare_steps_per_sec: 1e6 / 2.5 };

/// GR AntMaze_Open-v5: 3,169 env steps/s, bare MuJoCo 265 us per step.
pub const GR_ANT_MAZE: Peer =
    Peer { name: "GR AntMaze_Open-v5", env_steps_per_sec: 3_169.0, bare_steps_per_sec: 1e6 / 265.0 };

/// GR HandReach-v3: 1,304 env steps/s, bare MuJoCo 420 us per env step.
pub const GR_HAND_REACH: Peer =
    Peer { name: "GR HandReach-v3", env_steps_per_sec: 1_304.0, bare_steps_per_sec: 1e6 / 420.0 };

/// GR HandManipulateBlock-v1: 845 env steps/s, bare MuJoCo 640 us per env step.
pub const GR_HAND_MANIPULATE: Peer =
    Peer { name: "GR HandManipulateBlock-v1", env_steps_per_sec: 845.0, bare_steps_per_sec: 1e6 / 640.0 };

/// Gymnasium-Robotics PointMaze_UMaze-v3 env steps/s on this machine kind (../shared/PEERS.md).
pub const GR_POINT_MAZE_STEPS_PER_SEC: f64 = GR_POINT_MAZE.env_steps_per_sec;

/// Measures point maze task `name` built from `cfg`: `opts.repeats` timed runs of `opts.steps`
/// random-action env steps (a manual reset whenever the agent is irreversible, as a supervisor
/// would), and as many runs of the bare C++ loop on a fresh world of the same scene. Single-threaded.
pub fn bench_env(name: &str, cfg: &PointMazeConfig, opts: &BenchOptions) -> Result<EnvBenchReport, EnvError> {
    let cfg = match opts.frame_skip {
        Some(k) => cfg.clone().with_frame_skip(k),
        None => cfg.clone(),
    };
    let factory = PointMazeFactory::new(name, cfg.clone())?;
    let bare = |rep: u64| factory.make_maze()?.bench_bare(opts.steps, opts.seed.wrapping_add(rep));
    measure(name, &factory, bare, opts, (cfg.frame_skip, cfg.dt), GR_POINT_MAZE)
}

/// Measures ant task `name` built from `cfg` as [`bench_env`] does (the bare loop applies fresh
/// random torques every control step in C++). Single-threaded.
pub fn bench_ant_env(name: &str, cfg: &AntConfig, opts: &BenchOptions) -> Result<EnvBenchReport, EnvError> {
    let cfg = match opts.frame_skip {
        Some(k) => cfg.clone().with_frame_skip(k),
        None => cfg.clone(),
    };
    let factory = AntFactory::new(name, cfg.clone())?;
    let bare = |rep: u64| factory.make_ant()?.bench_bare(opts.steps, opts.seed.wrapping_add(rep));
    measure(name, &factory, bare, opts, (cfg.frame_skip, cfg.dt), GR_ANT_MAZE)
}

/// Measures HandReach task `name` built from `cfg` as [`bench_env`] does (`opts.frame_skip`
/// overrides `hand.substeps`; the bare loop steps the hand multibody in C++ with random joint
/// targets). Single-threaded.
pub fn bench_hand_reach(
    name: &str,
    cfg: &HandReachConfig,
    opts: &BenchOptions,
) -> Result<EnvBenchReport, EnvError> {
    let mut cfg = cfg.clone();
    if let Some(k) = opts.frame_skip {
        cfg.hand.substeps = k;
    }
    let factory = HandReachFactory::new(name, cfg.clone())?;
    let bare = |rep: u64| factory.make_reach()?.bench_bare(opts.steps, opts.seed.wrapping_add(rep));
    measure(name, &factory, bare, opts, (cfg.hand.substeps, cfg.hand.dt), GR_HAND_REACH)
}

/// Measures HandManipulate task `name` built from `cfg` as [`bench_hand_reach`] does (the bare
/// loop steps the same scene: hand, cube, floor). Single-threaded.
pub fn bench_hand_manipulate(
    name: &str,
    cfg: &HandManipulateConfig,
    opts: &BenchOptions,
) -> Result<EnvBenchReport, EnvError> {
    let mut cfg = cfg.clone();
    if let Some(k) = opts.frame_skip {
        cfg.hand.substeps = k;
    }
    let factory = HandManipulateFactory::new(name, cfg.clone())?;
    let bare = |rep: u64| factory.make_manipulate()?.bench_bare(opts.steps, opts.seed.wrapping_add(rep));
    measure(name, &factory, bare, opts, (cfg.hand.substeps, cfg.hand.dt), GR_HAND_MANIPULATE)
}

/// The shared timing loop: env runs through `dyn Env` (uniform random actions, a manual reset
/// whenever irreversible or blown up), alternating with `bare(rep)` runs; medians.
fn measure(
    name: &str,
    factory: &dyn EnvFactory,
    mut bare: impl FnMut(u64) -> Result<f64, EnvError>,
    opts: &BenchOptions,
    (frame_skip, dt): (u32, f32),
    peer: Peer,
) -> Result<EnvBenchReport, EnvError> {
    let repeats = opts.repeats.max(1);
    let mut env_secs = Vec::with_capacity(repeats);
    let mut bare_secs = Vec::with_capacity(repeats);
    let mut manual_resets = 0;
    let dim = factory.spec().action_dim;
    for rep in 0..repeats {
        let mut env = factory.make(opts.seed)?;
        let mut rng = rsa_core::stream(opts.seed.wrapping_add(rep as u64), "bench-env");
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
        bare_secs.push(bare(rep as u64)?);
    }
    let reset_us = time_resets(factory.make(opts.seed)?.as_mut(), opts.seed);
    let env_s = median(&mut env_secs);
    let bare_s = median(&mut bare_secs);
    let n = opts.steps.max(1) as f64;
    Ok(EnvBenchReport {
        task: name.to_string(),
        steps: opts.steps,
        frame_skip,
        dt,
        precision: if std::mem::size_of::<Real>() == 8 { "f64" } else { "f32" },
        env_steps_per_sec: n / env_s,
        env_us_per_step: 1e6 * env_s / n,
        bare_steps_per_sec: n / bare_s,
        bare_us_per_step: 1e6 * bare_s / n,
        overhead_pct: 100.0 * (env_s / bare_s - 1.0),
        manual_resets,
        reset_us,
        peer,
        vs_peer_env: n / env_s / peer.env_steps_per_sec,
        vs_peer_bare: n / env_s / peer.bare_steps_per_sec,
    })
}

/// Microseconds per successful `manual_reset` over [`RESETS_TIMED`] attempts.
fn time_resets(env: &mut dyn Env, seed: u64) -> f64 {
    let mut rng = rsa_core::stream(seed, "bench-reset");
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
        writeln!(
            f,
            "{}: {} steps, dt {} x frame_skip {}, Bullet {}, {} manual resets ({:.1} us each)",
            self.task,
            self.steps,
            self.dt,
            self.frame_skip,
            self.precision,
            self.manual_resets,
            self.reset_us
        )?;
        writeln!(
            f,
            "  env   {:>12.0} steps/s  {:>7.2} us/step  ({:.2}x {}'s {:.0} steps/s, {:.2}x its bare MuJoCo {:.0})",
            self.env_steps_per_sec,
            self.env_us_per_step,
            self.vs_peer_env,
            self.peer.name,
            self.peer.env_steps_per_sec,
            self.vs_peer_bare,
            self.peer.bare_steps_per_sec
        )?;
        write!(
            f,
            "  bare  {:>12.0} steps/s  {:>7.2} us/step  (env overhead {:+.1}%)",
            self.bare_steps_per_sec, self.bare_us_per_step, self.overhead_pct
        )
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bench_reports_consistent_rates_and_applies_the_frame_skip() {
        let opts = BenchOptions { steps: 2000, frame_skip: Some(1), repeats: 1, seed: 3, episode: None };
        let r = bench_env("point-imaze-trap", &PointMazeConfig::trap_default(), &opts).expect("bench");
        assert_eq!((r.steps, r.frame_skip, r.task.as_str()), (2000, 1, "point-imaze-trap"));
        assert!(r.env_steps_per_sec > 0.0 && r.bare_steps_per_sec > 0.0 && r.reset_us > 0.0);
        assert!((r.env_us_per_step * r.env_steps_per_sec - 1e6).abs() < 1.0);
        assert!((r.overhead_pct - 100.0 * (r.env_us_per_step / r.bare_us_per_step - 1.0)).abs() < 1e-6);
        let text = r.to_string();
        assert!(text.contains("point-imaze-trap") && text.contains("bare"), "{text}");
        assert_eq!(r.peer, GR_POINT_MAZE);
    }

    #[test]
    fn the_ant_bench_runs_both_loops() {
        let opts = BenchOptions { steps: 50, frame_skip: None, repeats: 1, seed: 1, episode: None };
        let r = bench_ant_env("ant-open", &AntConfig::default().with_cell_size(2.0), &opts).expect("bench");
        assert_eq!((r.frame_skip, r.peer), (5, GR_ANT_MAZE));
        assert!(r.env_steps_per_sec > 0.0 && r.bare_steps_per_sec > 0.0);
        assert!((r.vs_peer_env * GR_ANT_MAZE.env_steps_per_sec - r.env_steps_per_sec).abs() < 1e-6);
    }

    #[test]
    fn hand_benches_report_their_peer_and_substeps() {
        let opts = BenchOptions { steps: 50, frame_skip: Some(4), repeats: 1, seed: 1, episode: None };
        let r = bench_hand_reach("hand-reach", &HandReachConfig::default(), &opts).expect("reach");
        assert_eq!((r.frame_skip, r.peer, r.dt), (4, GR_HAND_REACH, 0.002));
        assert!(r.env_steps_per_sec > 0.0 && r.bare_steps_per_sec > 0.0 && r.reset_us > 0.0);
        let r = bench_hand_manipulate("hand-manipulate", &HandManipulateConfig::default(), &opts)
            .expect("manipulate");
        assert_eq!(r.peer, GR_HAND_MANIPULATE);
        assert!(r.to_string().contains("HandManipulateBlock-v1"));
    }

    #[test]
    fn the_time_limit_protocol_resets_on_the_clock_not_on_drops() {
        // Random actions drop the cube within a few steps: the default protocol resets at each
        // drop, the TimeLimit one only every `episode` steps.
        let cfg = HandManipulateConfig::default();
        let base = BenchOptions { steps: 60, frame_skip: None, repeats: 1, seed: 1, episode: None };
        let on_drop = bench_hand_manipulate("hand-manipulate", &cfg, &base).expect("on drop");
        let timed = BenchOptions { episode: Some(20), ..base };
        let clock = bench_hand_manipulate("hand-manipulate", &cfg, &timed).expect("time limit");
        assert_eq!(clock.manual_resets, 3, "60 steps / 20");
        assert!(on_drop.manual_resets > clock.manual_resets, "{} drops", on_drop.manual_resets);
    }
}
