//! The core conformance kit on both point maze tasks, at 20 Hz (default) and GR's 100 Hz.

use rsa_core::testing::{EnvCheck, check_env};
use rsa_envs_bullet::{PointMazeConfig, PointMazeFactory};

#[test]
fn point_imaze_passes_check_env() {
    for k in [5, 1] {
        let f = PointMazeFactory::new("point-imaze", PointMazeConfig::default().with_frame_skip(k))
            .expect("factory");
        check_env(&f, &EnvCheck::default()).unwrap_or_else(|e| panic!("frame_skip {k}: {e}"));
    }
}

#[test]
fn point_imaze_trap_passes_check_env() {
    for k in [5, 1] {
        let f = PointMazeFactory::new("point-imaze-trap", PointMazeConfig::trap_default().with_frame_skip(k))
            .expect("factory");
        check_env(&f, &EnvCheck { steps: 3000, ..EnvCheck::default() })
            .unwrap_or_else(|e| panic!("frame_skip {k}: {e}"));
    }
}

#[test]
fn hand_tasks_pass_check_env() {
    use rsa_envs_bullet::{
        GoalMode, HandManipulateConfig, HandManipulateFactory, HandReachConfig, HandReachFactory,
    };
    let f = HandReachFactory::new("hand-reach", HandReachConfig::default()).expect("reach");
    check_env(&f, &EnvCheck { steps: 600, ..EnvCheck::default() })
        .unwrap_or_else(|e| panic!("hand-reach: {e}"));
    for mode in [GoalMode::RotateZ, GoalMode::RotateXyz, GoalMode::Full] {
        let cfg = HandManipulateConfig { goal_mode: mode, ..HandManipulateConfig::default() };
        let f = HandManipulateFactory::new("hand-manipulate", cfg).expect("manipulate");
        check_env(&f, &EnvCheck { steps: 600, ..EnvCheck::default() })
            .unwrap_or_else(|e| panic!("hand-manipulate {mode:?}: {e}"));
    }
}

#[test]
fn ant_tasks_pass_check_env() {
    use rsa_envs_bullet::{AntConfig, AntFactory};
    for (name, cfg) in [("ant-open", AntConfig::default()), ("ant-open-trap", AntConfig::trap_default())] {
        for cell in [4.0, 2.0] {
            let f = AntFactory::new(name, cfg.clone().with_cell_size(cell)).expect("factory");
            check_env(&f, &EnvCheck::default()).unwrap_or_else(|e| panic!("{name}, cell {cell}: {e}"));
        }
    }
}
