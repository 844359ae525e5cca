//! What `rsa bench env` ([`rsa_core::bench_env`]) compares the Bullet tasks with: each factory's
//! [`BareLoop`] (the same scene looped in C++) and the Python/MuJoCo peer's figures.

use crate::Real;
use rsa_core::{BareLoop, EnvError, Peer};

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

/// A Bullet task's bare loop: its physics steps per env step, its peer and how to time `steps`
/// control steps of a fresh instance in C++ (`run(steps, seed)`, seconds).
pub(crate) struct BulletLoop<'a> {
    /// Physics steps per env step.
    pub(crate) frame_skip: u32,
    /// Physics time step in seconds.
    pub(crate) dt: f32,
    /// The GR figure compared with.
    pub(crate) peer: Peer,
    /// Times the C++ loop.
    pub(crate) run: Box<dyn Fn(u64, u64) -> Result<f64, EnvError> + 'a>,
}

impl BareLoop for BulletLoop<'_> {
    fn frame_skip(&self) -> u32 {
        self.frame_skip
    }
    fn dt(&self) -> f32 {
        self.dt
    }
    fn engine(&self) -> &'static str {
        "Bullet"
    }
    fn precision(&self) -> &'static str {
        if std::mem::size_of::<Real>() == 8 { "f64" } else { "f32" }
    }
    fn peer(&self) -> Option<Peer> {
        Some(self.peer)
    }
    fn bare_seconds(&self, steps: u64, seed: u64) -> Result<f64, EnvError> {
        (self.run)(steps, seed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        AntConfig, AntFactory, HandManipulateConfig, HandManipulateFactory, HandReachConfig,
        HandReachFactory, PointMazeConfig, PointMazeFactory,
    };
    use approx::assert_abs_diff_eq;
    use rsa_core::{EnvBenchOptions, bench_env};

    fn opts(steps: u64) -> EnvBenchOptions {
        EnvBenchOptions { steps, repeats: 1, seed: 3, episode: None }
    }

    #[test]
    fn bench_reports_consistent_rates_and_the_configs_frame_skip() {
        let f = PointMazeFactory::new("point-imaze-trap", PointMazeConfig::trap_default().with_frame_skip(1))
            .expect("factory");
        let r = bench_env(&f, &opts(2000)).expect("bench");
        assert_eq!((r.steps, r.frame_skip, r.task.as_str()), (2000, Some(1), "point-imaze-trap"));
        let (bare, over) = (r.bare_us_per_step.expect("bare"), r.overhead_pct.expect("overhead"));
        assert!(r.env_steps_per_sec > 0.0 && bare > 0.0 && r.reset_us > 0.0);
        assert_abs_diff_eq!(r.env_us_per_step * r.env_steps_per_sec, 1e6, epsilon = 1.0);
        assert_abs_diff_eq!(over, 100.0 * (r.env_us_per_step / bare - 1.0), epsilon = 1e-6);
        let text = r.to_string();
        assert!(
            text.contains("point-imaze-trap") && text.contains("bare") && text.contains("Bullet"),
            "{text}"
        );
        assert_eq!(r.peer, Some(GR_POINT_MAZE));
    }

    #[test]
    fn the_ant_bench_runs_both_loops() {
        let f = AntFactory::new("ant-open", AntConfig::default().with_cell_size(2.0)).expect("factory");
        let r = bench_env(&f, &opts(50)).expect("bench");
        assert_eq!((r.frame_skip, r.peer), (Some(5), Some(GR_ANT_MAZE)));
        assert!(r.env_steps_per_sec > 0.0 && r.bare_steps_per_sec.is_some_and(|b| b > 0.0));
        let vs = r.vs_peer_env.expect("vs peer");
        assert_abs_diff_eq!(vs * GR_ANT_MAZE.env_steps_per_sec, r.env_steps_per_sec, epsilon = 1e-6);
    }

    #[test]
    fn hand_benches_report_their_peer_and_substeps() {
        let mut cfg = HandReachConfig::default();
        cfg.hand.substeps = 4;
        let f = HandReachFactory::new("hand-reach", cfg).expect("reach");
        let r = bench_env(&f, &opts(50)).expect("reach");
        assert_eq!((r.frame_skip, r.peer, r.dt), (Some(4), Some(GR_HAND_REACH), Some(0.002)));
        assert!(r.env_steps_per_sec > 0.0 && r.bare_steps_per_sec.is_some() && r.reset_us > 0.0);
        let f = HandManipulateFactory::new("hand-manipulate", HandManipulateConfig::default()).expect("f");
        let r = bench_env(&f, &opts(50)).expect("manipulate");
        assert_eq!(r.peer, Some(GR_HAND_MANIPULATE));
        assert!(r.to_string().contains("HandManipulateBlock-v1"));
    }

    #[test]
    fn the_time_limit_protocol_resets_on_the_clock_not_on_drops() {
        // Random actions drop the cube within a few steps: the default protocol resets at each
        // drop, the TimeLimit one only every `episode` steps.
        let f = HandManipulateFactory::new("hand-manipulate", HandManipulateConfig::default()).expect("f");
        let base = EnvBenchOptions { steps: 60, repeats: 1, seed: 1, episode: None };
        let on_drop = bench_env(&f, &base).expect("on drop");
        let clock = bench_env(&f, &EnvBenchOptions { episode: Some(20), ..base }).expect("time limit");
        assert_eq!(clock.manual_resets, 3, "60 steps / 20");
        assert!(on_drop.manual_resets > clock.manual_resets, "{} drops", on_drop.manual_resets);
    }
}
